/*
 * encode_ref.c - the encoder with its previous change scan, for
 * `w3d-bench encode` (tests/lib/encode_ref.h): terminal/encode.c compiled
 * again, as tests/lib/encode_ref.c does for the tests.
 */
#define ENCODE_SCAN_REF 1
#include "../terminal/encode.c"

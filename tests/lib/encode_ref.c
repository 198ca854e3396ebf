/*
 * encode_ref.c - the encoder with its previous change scan, under the names
 * of encode_ref.h: terminal/encode.c compiled again (see there).
 */
#define ENCODE_SCAN_REF 1
#include "../../terminal/encode.c"

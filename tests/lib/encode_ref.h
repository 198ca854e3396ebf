/*
 * encode_ref.h - terminal/encode.c with its previous change scan, under
 * other names, for the tests and the benchmark that compare the two (same
 * bytes, side by side times).  Same contracts as encode.h.
 *
 * tests/lib/encode_ref.c (every test program) and bench/encode_ref.c
 * (w3d-bench) are terminal/encode.c compiled again with ENCODE_SCAN_REF.
 */
#ifndef W3D_TEST_ENCODE_REF_H
#define W3D_TEST_ENCODE_REF_H

#include "encode.h"

void encode_term_init_ref(struct term *t, struct encode_caps caps);
int encode_enter_ref(struct term *t, struct buf *out);
int encode_diff_ref(struct term *t, const struct frame *prev,
                    const struct frame *next, struct buf *out);
int encode_full_ref(struct term *t, const struct frame *next,
                    bool sgr_every_cell, struct buf *out);

#endif

/*
 * fmt.h - numbers into text without the printf family, for the HUD.
 *
 * The stats line is formatted for every frame of every client, and
 * snprintf() with "%.2f" was half of the HUD's time in the server's
 * profile (docs/benchmarks.md, section 6).  These functions write the
 * same characters as snprintf() with "%s", "%c", "%d" and "%.Nf" (N = 0 to
 * 3) for every value, finite or not: the fixed-point rounding is decided
 * exactly, on the double's own bits, with ties to even as glibc does in
 * the default rounding mode.
 *
 * A struct fmt is a caller-owned character buffer being filled: like
 * snprintf() it keeps the text NUL-terminated, truncates at cap - 1
 * characters, and counts in `len` the length the whole text would have
 * (so len >= cap means it was cut).
 */
#ifndef W3D_FMT_H
#define W3D_FMT_H

#include <stddef.h>

struct fmt {
    char *s;    /* the buffer, cap bytes, owned by the caller */
    size_t cap;
    size_t len; /* the untruncated length so far */
};

enum { FMT_DECIMALS_MAX = 3 };

/* Start an empty text in s (cap bytes; cap 0 writes nothing). */
void fmt_init(struct fmt *f, char *s, size_t cap);

/* Append: a string ("%s"), a character ("%c"), an int ("%d"), and v with
 * `decimals` digits after the point ("%.*f", decimals 0..FMT_DECIMALS_MAX;
 * others are taken as the nearest of these). */
void fmt_str(struct fmt *f, const char *s);
void fmt_char(struct fmt *f, char c);
void fmt_int(struct fmt *f, int v);
void fmt_fixed(struct fmt *f, double v, int decimals);

#endif

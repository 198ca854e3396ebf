/*
 * fmt.c - the HUD's numbers as snprintf() would write them, without it.
 *
 * Why by hand: libc has no number formatter but the printf family, whose
 * "%f" path (locale, flags, a multi-precision conversion for every value)
 * cost the server more than the rest of the stats line together.
 *
 * How "%.Nf" stays exact: a finite double is m * 2^k with an integer m
 * below 2^53.  Scaled by 10^N (N <= 3) that is P * 2^k with P = m * 10^N
 * below 2^63, so for k < 0 the rounded value is P >> -k plus one if the
 * bits shifted out are more than half (or exactly half and the result is
 * odd: ties to even, what glibc does in the default rounding mode), all in
 * 64-bit integers.  For k >= 0 the value is an integer; when it does not
 * fit in 64 bits (2^63 and up) its digits come from a small multi-limb
 * number in base 10^9, shifted left by k.
 */
#include "w3d/fmt.h"

#include <stdint.h>
#include <string.h>

enum {
    LIMB = 1000000000,  /* base of the big integers' limbs */
    LIMB_DIGITS = 9,
    LIMBS = 36,         /* 2^1024 < 10^309: 35 limbs and a spare */
    DIGITS_MAX = LIMBS * LIMB_DIGITS + 2 + FMT_DECIMALS_MAX
};

void fmt_init(struct fmt *f, char *s, size_t cap)
{
    f->s = s;
    f->cap = cap;
    f->len = 0;
    if (cap > 0)
        s[0] = '\0';
}

/* Append n bytes of p, cut where the buffer ends. */
static void put(struct fmt *f, const char *p, size_t n)
{
    if (f->len + 1 < f->cap) {
        size_t room = f->cap - 1 - f->len;
        size_t k = n < room ? n : room;
        memcpy(f->s + f->len, p, k);
        f->s[f->len + k] = '\0';
    }
    f->len += n;
}

void fmt_str(struct fmt *f, const char *s)
{
    put(f, s, strlen(s));
}

void fmt_char(struct fmt *f, char c)
{
    put(f, &c, 1);
}

/* The decimal digits of v, at least `width` of them (zeros in front),
 * written to end just before `end`; returns where they start. */
static char *digits(char *end, uint64_t v, int width)
{
    do {
        *--end = (char)('0' + v % 10);
        v /= 10;
        width--;
    } while (v || width > 0);
    return end;
}

void fmt_int(struct fmt *f, int v)
{
    char b[16], *end = b + sizeof b;
    uint64_t u = v < 0 ? 0 - (uint64_t)(int64_t)v : (uint64_t)v;
    char *p = digits(end, u, 1);
    if (v < 0)
        *--p = '-';
    put(f, p, (size_t)(end - p));
}

/* The digits of m * 2^k (k > 0), a whole number of up to 309 digits,
 * ending just before `end`; returns where they start. */
static char *big_digits(char *end, uint64_t m, int k)
{
    uint32_t limb[LIMBS];
    int n = 0;
    for (; m; m /= LIMB)
        limb[n++] = (uint32_t)(m % LIMB);
    while (k > 0) {
        int s = k < 29 ? k : 29; /* limb << 29 + carry fits 64 bits */
        uint64_t carry = 0;
        for (int i = 0; i < n; i++) {
            uint64_t t = ((uint64_t)limb[i] << s) + carry;
            limb[i] = (uint32_t)(t % LIMB);
            carry = t / LIMB;
        }
        for (; carry; carry /= LIMB)
            limb[n++] = (uint32_t)(carry % LIMB);
        k -= s;
    }
    for (int i = 0; i < n - 1; i++)
        end = digits(end, limb[i], LIMB_DIGITS);
    return digits(end, limb[n - 1], 1);
}

void fmt_fixed(struct fmt *f, double v, int decimals)
{
    static const uint64_t pow10[] = {1, 10, 100, 1000};
    int dec = decimals < 0                  ? 0
              : decimals > FMT_DECIMALS_MAX ? FMT_DECIMALS_MAX
                                            : decimals;
    uint64_t bits;
    memcpy(&bits, &v, sizeof bits);
    int neg = (int)(bits >> 63);
    int e = (int)(bits >> 52 & 0x7ff);
    uint64_t m = bits & (((uint64_t)1 << 52) - 1);
    if (e == 0x7ff) {
        fmt_str(f, m ? (neg ? "-nan" : "nan") : (neg ? "-inf" : "inf"));
        return;
    }
    int k = e ? e - 1075 : -1074; /* v = +-m * 2^k */
    if (e)
        m |= (uint64_t)1 << 52;

    char b[DIGITS_MAX], *end = b + sizeof b, *p;
    if (k >= 0) { /* a whole number: the decimals are zeros */
        p = end;
        for (int i = 0; i < dec; i++)
            *--p = '0';
        if (dec)
            *--p = '.';
        p = k < 11 ? digits(p, m << k, 1) : big_digits(p, m, k);
    } else {
        uint64_t q = 0, scaled = m * pow10[dec];
        int s = -k;
        if (s < 64) { /* else below a half: rounds to 0 */
            uint64_t half = (uint64_t)1 << (s - 1);
            uint64_t r = scaled & (half * 2 - 1);
            q = scaled >> s;
            if (r > half || (r == half && (q & 1)))
                q++;
        }
        if (dec) {
            p = digits(end, q % pow10[dec], dec);
            *--p = '.';
            p = digits(p, q / pow10[dec], 1);
        } else {
            p = digits(end, q, 1);
        }
    }
    if (neg)
        *--p = '-';
    put(f, p, (size_t)(end - p));
}

/*
 * test_fmt.c - the HUD's number formatter against snprintf(), and the
 * stats line against the snprintf() code it replaced.
 *
 * snprintf() is the reference here: every value is formatted by both and
 * the texts (and the untruncated lengths) must be equal.  The values are
 * the ones where a hand-written "%.Nf" goes wrong: exact ties in binary
 * (x.125, x.5), decimal "ties" that are not exact (1.005, 359.95), every
 * heading the world can have and its neighbours, negative zero, the ends
 * of the double range, and random bit patterns of every exponent.
 */
#include <criterion/criterion.h>
#include <float.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../lib/hud_ref.h"
#include "../lib/rng.h"
#include "w3d/angle.h"
#include "w3d/fmt.h"
#include "w3d/frame.h"
#include "w3d/look.h"
#include "w3d/map.h"
#include "w3d/render.h"

/* Formats v with d decimals both ways; fails with the value's bits. */
static void same_fixed(double v, int d)
{
    char want[400], got[400];
    int n = snprintf(want, sizeof want, "%.*f", d, v);
    struct fmt f;
    fmt_init(&f, got, sizeof got);
    fmt_fixed(&f, v, d);
    uint64_t bits;
    memcpy(&bits, &v, sizeof bits);
    cr_assert_str_eq(got, want, "%%.%df of %a (bits %016llx)", d, v,
                     (unsigned long long)bits);
    cr_assert_eq(f.len, (size_t)n, "length of %%.%df of %a", d, v);
}

static void same_all(double v)
{
    for (int d = 0; d <= FMT_DECIMALS_MAX; d++) {
        same_fixed(v, d);
        same_fixed(-v, d);
    }
}

Test(fmt, fixed_special_values)
{
    const double v[] = {0.0, 0.5, 1.5, 2.5, 0.25, 0.125, 0.375, 0.0625,
                        1.005, 2.675, 0.05, 0.15, 0.005, 0.045, 359.95,
                        359.949999, 359.99, 359.96, 0.049999, 9.995, 99.5,
                        999.5, 1e6, 1e15, 4503599627370495.5,
                        9007199254740991.0, 9007199254740992.0,
                        9223372036854775808.0, 18446744073709551616.0,
                        1.8446744073709552e19, 1e20, 1e22, 1e23, 1e100,
                        1e300, DBL_MAX, DBL_MIN, DBL_MIN / 3, 4.9e-324,
                        0.49999999999999994, 0.5000000000000001, INFINITY,
                        NAN, 29.6, 30.0, 4095.995, 4096.0};
    for (size_t i = 0; i < sizeof v / sizeof v[0]; i++)
        same_all(v[i]);
}

Test(fmt, fixed_every_heading_and_neighbours)
{
    for (int u = 0; u < ANGLE_UNITS; u++) {
        double h = angle_degrees(u);
        same_all(h);
        same_all(nextafter(h, 0));
        same_all(nextafter(h, 400));
    }
}

Test(fmt, fixed_exact_ties_and_map_coordinates)
{
    /* k/2^j: for j <= 3 many are exact ties at one of the precisions. */
    for (int j = 0; j <= 10; j++)
        for (int k = -5000; k <= 5000; k++)
            same_all(ldexp(k, -j));
    /* positions on a 4096 map, in hundredths and thousandths and between */
    for (int k = 0; k <= 409600; k += 7) {
        same_all(k / 100.0);
        same_all(k / 1000.0 + 0.005);
        same_all(nextafter(k / 100.0 + 0.005, 0));
        same_all(nextafter(k / 100.0 + 0.005, 1e9));
    }
}

Test(fmt, fixed_random_values)
{
    uint64_t s = 16;
    for (int i = 0; i < 200000; i++) {
        uint64_t bits = rng_splitmix64(&s);
        double v;
        memcpy(&v, &bits, sizeof v);
        same_fixed(v, i % (FMT_DECIMALS_MAX + 1));
        /* and ordinary magnitudes, where the HUD's values live */
        double r = (double)(bits >> 11) / 9007199254740992.0;
        same_all(r * 10000 - 5000);
        same_all(r * 1e6);
    }
}

Test(fmt, int_and_strings_and_truncation)
{
    const int v[] = {0, 1, -1, 9, 10, -10, 999, 1000, 123456789, INT_MAX,
                     INT_MIN, INT_MIN + 1};
    char want[64], got[64];
    for (size_t i = 0; i < sizeof v / sizeof v[0]; i++) {
        snprintf(want, sizeof want, "%d", v[i]);
        struct fmt f;
        fmt_init(&f, got, sizeof got);
        fmt_int(&f, v[i]);
        cr_assert_str_eq(got, want);
    }
    /* Cut like snprintf at every buffer size, the full length counted. */
    for (size_t cap = 1; cap < 24; cap++) {
        int n = snprintf(want, cap, "X=%.2f %s%c%d", -3.14159, "abc", 'Z',
                         -42);
        struct fmt f;
        fmt_init(&f, got, cap);
        fmt_str(&f, "X=");
        fmt_fixed(&f, -3.14159, 2);
        fmt_char(&f, ' ');
        fmt_str(&f, "abc");
        fmt_char(&f, 'Z');
        fmt_int(&f, -42);
        cr_assert_str_eq(got, want, "cap %zu", cap);
        cr_assert_eq(f.len, (size_t)n);
    }
}

/* --- the stats line ---------------------------------------------------- */

/* Row y of f from column x0, n characters, as ASCII. */
static void row_chars(const struct frame *f, int x0, int y, int n, char *out)
{
    for (int i = 0; i < n; i++) {
        uint32_t c = cell_ch(frame_at((struct frame *)f, x0 + i, y));
        out[i] = c < 0x80 ? (char)c : '?';
    }
    out[n] = 0;
}

Test(fmt, stats_line_as_before)
{
    static char cells[] = "#####"
                          "#...#"
                          "#...#"
                          "#...#"
                          "#####";
    struct map m = {.w = 5, .h = 5, .cells = (unsigned char *)cells};
    for (int i = 0; i < 25; i++) {
        cells[i] = cells[i] == '#' ? MAP_WALL : MAP_FLOOR;
        m.floor_count += cells[i] == MAP_FLOOR;
    }
    const struct style seed = {LOOK_SEED, false, true};
    struct render_opts o;
    render_opts_default(&o);
    const char *texts[] = {
        NULL, "Score=3", "Deaths=12", "R2 4m", "",
        "a very long score field that goes on past the field's own room"};
    const double fps[] = {-1, 0, 0.5, 1.5, 29.6, 30, 2.5e6, 1e300};
    const double rtt[] = {0, -3, 0.4, 0.5, 12.5, 13.5, 999.49, 1e9};
    const int online[] = {-1, 0, 7, 1000, INT_MAX};
    const int widths[] = {20, 41, 63, 80, 120, 200};
    uint64_t s = 6;
    struct frame f;
    cr_assert_eq(frame_init(&f, 200, 10), 0);
    for (int i = 0; i < 4000; i++) {
        uint64_t r = rng_splitmix64(&s);
        double u = (double)(rng_splitmix64(&s) >> 11) / 9007199254740992.0;
        struct hud h = {
            .x = u * 9000 - 4500,
            .y = (double)(r % 409600) / 100 + (r & 1 ? 0.005 : 0),
            .heading_deg = angle_degrees((int)(r >> 8) % ANGLE_UNITS -
                                         (int)(r >> 40 & 1)),
            .letter = r >> 20 & 1 ? (char)('A' + r % 26) : 0,
            .fps = fps[(r >> 12) % 8],
            .online = online[(r >> 16) % 5],
            .rtt_ms = rtt[(r >> 24) % 8],
            .score = texts[(r >> 28) % 6],
            .deaths = texts[(r >> 32) % 6],
            .round = texts[(r >> 36) % 6],
            .pointer = true,
            .pointer_letter = (char)('A' + (r >> 44) % 26),
            .pointer_dist = u * 12000 - 1000,
        };
        if (i % 3 == 0) /* a tie of "%.2f" or "%.1f" in binary */
            h.x = ldexp((double)(r % 100000) - 50000, -3);
        int w = widths[(r >> 48) % 6];
        cr_assert_eq(frame_resize(&f, w, 10), 0);
        render_hud(&o, &seed, &m, &h, NULL, 0, &f);
        char want[160], got[201];
        hud_stats_ref(&h, w, want, sizeof want);
        size_t len = render_stats_text(&h, w, got, 160);
        cr_assert_eq(len < 160 ? len : 159, strlen(want));
        cr_assert_str_eq(got, want, "stats text at width %d", w);
        int n = (int)strlen(want);
        if (n > w - 1)
            n = w - 1;
        want[n] = 0;
        row_chars(&f, 1, 0, n, got);
        cr_assert_str_eq(got, want, "stats line at width %d", w);
        /* the pointer, right of row 1 */
        char pw[32], pg[32];
        double d = h.pointer_dist;
        snprintf(pw, sizeof pw, " %c %.0f ", h.pointer_letter,
                 d < 0 ? 0 : d > 9999 ? 9999 : d);
        int pn = (int)strlen(pw);
        row_chars(&f, w - pn - 2, 1, pn, pg);
        cr_assert_str_eq(pg, pw, "pointer at width %d", w);
    }
    frame_free(&f);
}

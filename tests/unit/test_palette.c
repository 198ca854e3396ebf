/*
 * test_palette.c - the 256 look keeps the hues of the truecolor look.
 *
 * The 256 look's tables hold, entry for entry, the palette index chosen
 * for the RGB colour the truecolor look's tables hold (look.c makes both
 * from the same recipe), so the two tables side by side give every wall,
 * floor and ceiling colour and what 256 colours make of it.  The palette
 * and the distance are written here again from their definitions (xterm's
 * 256-colour palette; the opponent-colour distance of frame.c's comment),
 * and the nearest entry is found by searching all of 16..255.
 */
#include <criterion/criterion.h>
#include <math.h>
#include <stdlib.h>

#include "w3d/frame.h"
#include "w3d/look.h"

enum {
    CHROMA_MIN = 22 /* max - min channel: from here on a colour has a hue */
};

struct rgb {
    int r, g, b;
};

/* xterm's palette entry i, 16..255: the 6x6x6 cube, then 24 greys. */
static struct rgb xterm(int i)
{
    static const int level[6] = {0, 95, 135, 175, 215, 255};
    if (i >= 232) {
        int v = 8 + 10 * (i - 232);
        return (struct rgb){v, v, v};
    }
    i -= 16;
    return (struct rgb){level[i / 36], level[i / 6 % 6], level[i % 6]};
}

static struct rgb of(uint32_t c)
{
    return (struct rgb){color_r(c), color_g(c), color_b(c)};
}

static int max3(int a, int b, int c)
{
    return a > b ? (a > c ? a : c) : (b > c ? b : c);
}

static int min3(int a, int b, int c)
{
    return a < b ? (a < c ? a : c) : (b < c ? b : c);
}

static int chroma(struct rgb c)
{
    return max3(c.r, c.g, c.b) - min3(c.r, c.g, c.b);
}

static double lightness(struct rgb c)
{
    return (3 * c.r + 4 * c.g + 2 * c.b) / 9.0;
}

/* The distance of frame.c, from its comment: keeping the hue (walls),
 * lightness weighs 1, hue 2, and chroma 16 when lost and 1 when gained;
 * keeping the lightness (floor, ceiling), lightness weighs 3 and lost
 * chroma 8. */
static double dist(struct rgb x, struct rgb y, bool keep_light)
{
    double xa = x.r - x.g, xb = (x.r + x.g) / 2.0 - x.b;
    double ya = y.r - y.g, yb = (y.r + y.g) / 2.0 - y.b;
    double dl = lightness(x) - lightness(y);
    double dc = hypot(xa, xb) - hypot(ya, yb);
    double dh2 = (xa - ya) * (xa - ya) + (xb - yb) * (xb - yb) - dc * dc;
    return (keep_light ? 3.0 : 1.0) * dl * dl + 2 * fmax(dh2, 0.0) +
           (dc > 0 ? (keep_light ? 8.0 : 16.0) : 1.0) * dc * dc;
}

enum { PAIRS_MAX = 1024 };

/* Every wall colour (and with floors, every floor and ceiling colour
 * after them): the truecolor look's RGB in rgb[], the 256 look's entry for
 * it in idx[]; how many.  *walls: how many of them are walls'. */
static size_t surfaces(uint32_t *rgb, uint32_t *idx, size_t *walls)
{
    struct looks *l = malloc(sizeof *l);
    cr_assert(l);
    look_build(l);
    const struct look_colors *t = &l->c[LOOK_TRUECOLOR], *p = &l->c[LOOK_256];
    const struct {
        const uint32_t *t, *p;
        size_t n;
    } part[] = {
        {&t->wall[0][0][0][0], &p->wall[0][0][0][0], sizeof t->wall},
        {&t->flat[0][0][0], &p->flat[0][0][0], sizeof t->flat},
        {t->floor, p->floor, sizeof t->floor},
        {t->ceiling, p->ceiling, sizeof t->ceiling},
    };
    size_t n = 0;
    for (size_t i = 0; i < sizeof part / sizeof part[0]; i++) {
        if (i == 2)
            *walls = n;
        for (size_t k = 0; k < part[i].n / sizeof(uint32_t); k++) {
            cr_assert_lt(n, PAIRS_MAX);
            rgb[n] = part[i].t[k];
            idx[n++] = part[i].p[k];
        }
    }
    free(l);
    return n;
}

/* The 256 entry chosen for every surface colour is the nearest by the
 * distance (keeping the hue of walls, the lightness of floor and
 * ceiling), searched over the whole palette. */
Test(palette, nearest_by_exhaustive_search)
{
    uint32_t rgb[PAIRS_MAX], idx[PAIRS_MAX];
    size_t walls, n = surfaces(rgb, idx, &walls);
    cr_assert_gt(n, 600u);
    for (size_t k = 0; k < n; k++) {
        struct rgb c = of(rgb[k]);
        int got = color_index(idx[k]);
        cr_assert(got >= 16, "colour %zu: entry %d", k, got);
        double best = INFINITY;
        bool light = k >= walls;
        for (int i = 16; i < 256; i++)
            best = fmin(best, dist(c, xterm(i), light));
        cr_assert_eq(dist(c, xterm(got), light), best,
                     "(%d,%d,%d): entry %d is not the nearest", c.r, c.g, c.b,
                     got);
    }
}

/* A wall colour with a hue keeps it: never a grey (of the ramp or the
 * cube), and its strongest channel stays the strongest. */
Test(palette, hue_kept)
{
    uint32_t rgb[PAIRS_MAX], idx[PAIRS_MAX];
    size_t walls, hued = 0;
    surfaces(rgb, idx, &walls);
    size_t n = walls;
    for (size_t k = 0; k < n; k++) {
        struct rgb c = of(rgb[k]), p = xterm(color_index(idx[k]));
        if (chroma(c) < CHROMA_MIN)
            continue;
        hued++;
        cr_assert_gt(chroma(p), 0, "(%d,%d,%d) turned grey %d", c.r, c.g, c.b,
                     p.r);
        int top = max3(c.r, c.g, c.b), ptop = max3(p.r, p.g, p.b);
        int ch = c.r == top ? p.r : c.g == top ? p.g : p.b;
        cr_assert_eq(ch, ptop, "(%d,%d,%d) became (%d,%d,%d)", c.r, c.g, c.b,
                     p.r, p.g, p.b);
    }
    cr_assert_gt(hued, n / 2, "only %zu of %zu colours have a hue", hued, n);
}

/* Red brick (material 2) is red in every face and band: its red tones
 * (1..3; tone 0 is the mortar) map to entries with R above G and B. */
Test(palette, brick_stays_red)
{
    struct looks *l = malloc(sizeof *l);
    cr_assert(l);
    look_build(l);
    const struct look_colors *p = &l->c[LOOK_256];
    for (int f = 0; f < 2; f++)
        for (int b = 0; b < LOOK_BANDS; b++)
            for (int t = 1; t < LOOK_TONES; t++) {
                struct rgb c = xterm(color_index(p->wall[1][f][b][t]));
                cr_assert(c.r > c.g && c.r > c.b,
                          "face %d band %d tone %d: (%d,%d,%d)", f, b, t, c.r,
                          c.g, c.b);
            }
    free(l);
}

/* The floor and the ceiling fill half the screen: their entries stay
 * near their lightness (within LIGHT_SLACK), not lifted to a bright
 * pastel for the sake of a hue they barely have. */
Test(palette, floor_and_ceiling_keep_their_lightness)
{
    enum { LIGHT_SLACK = 25 };
    uint32_t rgb[PAIRS_MAX], idx[PAIRS_MAX];
    size_t walls, n = surfaces(rgb, idx, &walls);
    cr_assert_gt(n, walls);
    for (size_t k = walls; k < n; k++) {
        struct rgb c = of(rgb[k]), e = xterm(color_index(idx[k]));
        cr_assert_leq(fabs(lightness(c) - lightness(e)), LIGHT_SLACK,
                      "(%d,%d,%d) became (%d,%d,%d)", c.r, c.g, c.b, e.r, e.g,
                      e.b);
    }
}

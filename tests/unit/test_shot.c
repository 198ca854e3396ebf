/*
 * test_shot.c - shots against the exact reference (tests/lib/ref_shot.c,
 * GMP rationals, entry parameters with square roots compared exactly).
 *
 *   - the predicates of shot.h on hand-made exact cases (a tangent, a
 *     disc entered exactly at the segment's end, one behind, the shooter
 *     inside) and on random cases built to sit on the edge of the answer
 *     (lines tangent to the disc, discs through the segment's end or its
 *     start, moved by a few ulps), where a plain double evaluation is
 *     often wrong;
 *   - "farther along the ray" against the entry order, for pairs of discs
 *     that touch or nearly do;
 *   - game_shot_target() on seeded random layouts (random maps and the
 *     built-in one with doors half open, players at random, some out or
 *     protected; shots at random, aimed, and grazing a body placed on the
 *     edge), including players behind walls and behind other players;
 *   - the tie rules: a body tangent to the shot exactly where the shot
 *     meets a door (at the wall distance), two bodies grazed at the same
 *     point (the lower slot wins).
 */
#include <criterion/criterion.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../lib/ref_shot.h"
#include "../lib/rng.h"
#include "w3d/angle.h"
#include "w3d/game.h"
#include "w3d/map.h"
#include "w3d/raycast.h"
#include "w3d/shot.h"
#include "w3d/world.h"

/* --- helpers ------------------------------------------------------------------ */

static const double pi = 3.14159265358979323846;

static double urand(uint64_t *s)
{
    return (double)(rng_splitmix64(s) >> 11) * 0x1p-53;
}

static long irand(uint64_t *s, long n)
{
    return (long)(rng_splitmix64(s) % (uint64_t)n);
}

/* v moved by k ulps (either way). */
static double ulps(double v, int k)
{
    for (; k > 0; k--)
        v = nextafter(v, INFINITY);
    for (; k < 0; k++)
        v = nextafter(v, -INFINITY);
    return v;
}

/* The plain double answer the engine does NOT use: the squared distance
 * from c to the segment against r^2, for counting how often it is wrong. */
static bool naive_meets(double px, double py, double dx, double dy, double T,
                        double cx, double cy, double r)
{
    double ux = cx - px, uy = cy - py, a = dx * dx + dy * dy;
    double t = (dx * ux + dy * uy) / a;
    t = t < 0 ? 0 : t > T ? T : t;
    double ex = ux - t * dx, ey = uy - t * dy;
    return ex * ex + ey * ey <= r * r;
}

static void parse(struct map *m, const char *text)
{
    char err[MAP_ERR_MAX];
    cr_assert_eq(map_parse(m, "test", text, strlen(text), err, sizeof err),
                 0, "%s", err);
}

/* A world for shots: no protection after joining, so that a layout can be
 * shot at before any tick; rounds never end. */
static void init(struct world *w, const struct map *m, int capacity,
                 double radius, uint64_t seed)
{
    struct world_config c;
    world_config_default(&c);
    c.capacity = capacity;
    c.radius = radius;
    c.seed = seed;
    c.game.protect_time = 0;
    c.game.round_time = 0;
    cr_assert_eq(world_init(w, m, &c), 0);
}

/* --- the predicates ------------------------------------------------------------ */

/* shot_meets_disc() and the reference agree, and say `want`. */
static void meets(double px, double py, double dx, double dy, double T,
                  double cx, double cy, double r, bool want)
{
    bool ref = ref_shot_meets(px, py, dx, dy, T, cx, cy, r);
    bool got = shot_meets_disc(px, py, dx, dy, T, cx, cy, r);
    cr_assert_eq(ref, want, "reference: (%.17g, %.17g) d (%.17g, %.17g) T "
                            "%.17g c (%.17g, %.17g) r %.17g",
                 px, py, dx, dy, T, cx, cy, r);
    cr_assert_eq(got, want, "engine: (%.17g, %.17g) d (%.17g, %.17g) T "
                            "%.17g c (%.17g, %.17g) r %.17g",
                 px, py, dx, dy, T, cx, cy, r);
}

Test(shot, exact_cases)
{
    const double r = 0.25;
    /* tangent: the line y = 0 touches the disc at (5, 0) */
    meets(0, 0, 1, 0, 10, 5, r, r, true);
    meets(0, 0, 1, 0, 10, 5, -r, r, true);
    meets(0, 0, 1, 0, 10, 5, ulps(r, 1), r, false);
    meets(0, 0, 1, 0, 10, 5, ulps(r, -1), r, true);
    /* entered exactly at the segment's end: 3-4-5, r = 5/16, the disc
     * centred (3 + 4/16, 3/16) meets y = 0 first at x = 3 */
    const double r5 = 0.3125, c5x = 3.25, c5y = 0.1875;
    meets(0, 0, 1, 0, 3, c5x, c5y, r5, true);
    meets(0, 0, 1, 0, ulps(3, -1), c5x, c5y, r5, false);
    meets(0, 0, 1, 0, ulps(3, 1), c5x, c5y, r5, true);
    /* the same along y, and backwards */
    meets(0, 0, 0, 1, 3, c5y, c5x, r5, true);
    meets(0, 0, 0, 1, ulps(3, -1), c5y, c5x, r5, false);
    meets(0, 0, -1, 0, 3, -c5x, c5y, r5, true);
    meets(0, 0, -1, 0, ulps(3, -1), -c5x, c5y, r5, false);
    /* the segment's end on the disc's edge, the line passing beside */
    meets(0, 0, 1, 0, 4, 4, r, r, true);
    meets(0, 0, 1, 0, ulps(4, -1), 4, r, r, false);
    meets(0, 0, 1, 0, 4, 4 + r, 0, r, true);
    meets(0, 0, 1, 0, 4, ulps(4 + r, 1), 0, r, false);
    /* behind, beside the start, the start inside or on the edge */
    meets(0, 0, 1, 0, 10, -5, 0, r, false);
    meets(0, 0, 1, 0, 10, -r, 0, r, true);
    meets(0, 0, 1, 0, 10, ulps(-r, -1), 0, r, false);
    meets(0, 0, 1, 0, 10, 0.1, 0.1, r, true);
    meets(0, 0, 1, 0, 0, 0.1, 0.1, r, true);
    meets(0, 0, 1, 0, 0, 1, 0, r, false);
    /* 3-4-5 on a diagonal: d = (0.6, 0.8) is not exact in binary, so only
     * the reference can say; the engine must agree */
    for (int k = -3; k <= 3; k++) {
        double cx = ulps(5 * 0.6 - r * 0.8, k), cy = 5 * 0.8 + r * 0.6;
        bool ref = ref_shot_meets(0, 0, 0.6, 0.8, 10, cx, cy, r);
        cr_assert_eq(shot_meets_disc(0, 0, 0.6, 0.8, 10, cx, cy, r), ref,
                     "diagonal, %d ulps", k);
    }
    /* shot_in_disc */
    cr_assert(shot_in_disc(0, 0, r, 0, r));
    cr_assert_not(shot_in_disc(0, 0, ulps(r, 1), 0, r));
    cr_assert(shot_in_disc(0, 0, 0.1875, 0.25, 0.3125));
    cr_assert_not(shot_in_disc(0, 0, 0.1875, ulps(0.25, 1), 0.3125));
}

/* A random case near the edge of the answer; kind 0: a line tangent to
 * the disc, 1: the disc through the segment's end, 2: through its start,
 * 3: anywhere near the ray. */
static void edge_case(uint64_t *s, int kind, double *p, double *d, double *T,
                      double *c, double *r)
{
    static const double radii[] = {0.2, 0.25, 0.3125, 0.1};
    *r = irand(s, 5) == 4 ? 0.05 + 0.4 * urand(s) : radii[irand(s, 4)];
    p[0] = 1 + 38 * urand(s);
    p[1] = 1 + 26 * urand(s);
    if (irand(s, 3) == 0) { /* sometimes exactly on a grid line */
        p[0] = floor(p[0]);
        p[1] = floor(p[1]) + 0.5;
    }
    angle_dir((int)irand(s, ANGLE_UNITS), &d[0], &d[1]);
    *T = 16 * urand(s);
    double along = -2 + 20 * urand(s);
    double side = irand(s, 2) ? 1 : -1;
    double phi = 2 * pi * urand(s);
    switch (kind) {
    case 0: /* c = p + along d + r n, n the normal */
        c[0] = p[0] + along * d[0] - side * *r * d[1];
        c[1] = p[1] + along * d[1] + side * *r * d[0];
        break;
    case 1:
        c[0] = p[0] + *T * d[0] + *r * cos(phi);
        c[1] = p[1] + *T * d[1] + *r * sin(phi);
        break;
    case 2:
        c[0] = p[0] + *r * cos(phi);
        c[1] = p[1] + *r * sin(phi);
        break;
    default:
        c[0] = p[0] + along * d[0] + (urand(s) - 0.5) * 3 * *r;
        c[1] = p[1] + along * d[1] + (urand(s) - 0.5) * 3 * *r;
        break;
    }
    c[0] = ulps(c[0], (int)irand(s, 9) - 4);
    c[1] = ulps(c[1], (int)irand(s, 9) - 4);
}

Test(shot, random_edges_against_the_reference)
{
    uint64_t s = 0x5407;
    const long n = 200000;
    long hits = 0, naive_wrong = 0, kinds[4] = {0}, kind_hits[4] = {0};
    for (long i = 0; i < n; i++) {
        int kind = (int)(i % 4);
        double p[2], d[2], T, c[2], r;
        edge_case(&s, kind, p, d, &T, c, &r);
        bool ref = ref_shot_meets(p[0], p[1], d[0], d[1], T, c[0], c[1], r);
        bool got = shot_meets_disc(p[0], p[1], d[0], d[1], T, c[0], c[1], r);
        if (got != ref)
            cr_assert_fail("case %ld (kind %d): engine %d, reference %d: p "
                           "(%a, %a) d (%a, %a) T %a c (%a, %a) r %a",
                           i, kind, got, ref, p[0], p[1], d[0], d[1], T,
                           c[0], c[1], r);
        kinds[kind]++;
        kind_hits[kind] += ref;
        hits += ref;
        naive_wrong += naive_meets(p[0], p[1], d[0], d[1], T, c[0], c[1],
                                   r) != ref;
        if (kind == 2) /* the start on the edge: shot_in_disc too */
            cr_assert_eq(shot_in_disc(p[0], p[1], c[0], c[1], r),
                         ref_shot_meets(p[0], p[1], d[0], d[1], 0, c[0],
                                        c[1], r),
                         "in_disc, case %ld", i);
    }
    fprintf(stderr, "shot: %ld edge cases against the reference (tangent "
                    "%ld with %ld hits, through the end %ld/%ld, through "
                    "the start %ld/%ld, near %ld/%ld): 0 mismatches; a plain "
                    "double test would get %ld wrong\n",
            n, kinds[0], kind_hits[0], kinds[1], kind_hits[1], kinds[2],
            kind_hits[2], kinds[3], kind_hits[3], naive_wrong);
    cr_assert_gt(naive_wrong, 100, "the cases are not close enough to the "
                                   "edge to test anything");
    cr_assert_gt(hits, n / 8);
    cr_assert_lt(hits, n - n / 8);
}

/* --- the order along the ray ----------------------------------------------------- */

Test(shot, entry_order_against_the_reference)
{
    uint64_t s = 0x0a1;
    long pairs = 0, touching = 0, ties = 0, overlapping = 0;
    long along_differs = 0;
    for (long i = 0; i < 100000; i++) {
        double p[2], d[2], T, c[2], r;
        edge_case(&s, 0, p, d, &T, c, &r);
        /* b touches a (or nearly, or overlaps it by a few ulps) at a
         * random angle */
        double psi = 2 * pi * urand(&s);
        double gap = irand(&s, 3) == 0 ? 0 : irand(&s, 2) ? 1e-12 : urand(&s);
        double bx = c[0] + (2 * r + gap) * cos(psi);
        double by = c[1] + (2 * r + gap) * sin(psi);
        if (irand(&s, 4) == 0) { /* touching at the tangent point itself */
            double nx = -d[1], ny = d[0];
            double h = (c[0] - p[0]) * nx + (c[1] - p[1]) * ny;
            double sg = h > 0 ? -1 : 1;
            bx = c[0] + sg * 2 * r * nx;
            by = c[1] + sg * 2 * r * ny;
        }
        bx = ulps(bx, (int)irand(&s, 5) - 2);
        by = ulps(by, (int)irand(&s, 5) - 2);
        /* both crossed by the line ahead (T far) */
        if (!ref_shot_meets(p[0], p[1], d[0], d[1], 1e3, c[0], c[1], r) ||
            !ref_shot_meets(p[0], p[1], d[0], d[1], 1e3, bx, by, r))
            continue;
        int want = ref_shot_cmp_entry(p[0], p[1], d[0], d[1], c[0], c[1], bx,
                                      by, r);
        int got = shot_cmp_entry(p[0], p[1], d[0], d[1], c[0], c[1], bx, by,
                                 r);
        if (got != want)
            cr_assert_fail("pair %ld: engine %d, reference %d: p (%a, %a) d "
                           "(%a, %a) a (%a, %a) b (%a, %a) r %a",
                           i, got, want, p[0], p[1], d[0], d[1], c[0], c[1],
                           bx, by, r);
        bool disjoint = ref_shot_disjoint(c[0], c[1], bx, by, r);
        cr_assert_eq(shot_discs_overlap(c[0], c[1], bx, by, r), !disjoint,
                     "pair %ld", i);
        int along = shot_cmp_along(d[0], d[1], c[0], c[1], bx, by);
        bool inside = ref_shot_meets(p[0], p[1], d[0], d[1], 0, c[0], c[1],
                                     r) ||
                      ref_shot_meets(p[0], p[1], d[0], d[1], 0, bx, by, r);
        if (disjoint && !inside) /* the theorem: along is the entry order */
            cr_assert_eq(along, want, "pair %ld: along %d, entry %d", i,
                         along, want);
        if (!disjoint) {
            overlapping++;
            along_differs += along != want;
        }
        pairs++;
        touching += gap == 0;
        ties += want == 0;
    }
    /* two discs grazed where they touch: equal entries, exactly */
    cr_assert_eq(ref_shot_cmp_entry(2, 5.5, 1, 0, 5, 5.25, 5, 5.75, 0.25), 0);
    cr_assert_eq(shot_cmp_entry(2, 5.5, 1, 0, 5, 5.25, 5, 5.75, 0.25), 0);
    cr_assert_eq(shot_cmp_along(1, 0, 5, 5.25, 5, 5.75), 0);
    fprintf(stderr, "shot: %ld pairs of discs crossed by one line (%ld "
                    "touching, %ld equal entries, %ld overlapping by a few "
                    "ulps) against the reference: 0 mismatches; the order "
                    "along the ray is the entry order for all disjoint "
                    "pairs, and differs from it in %ld of the overlapping "
                    "ones\n",
            pairs, touching, ties, overlapping, along_differs);
    cr_assert_gt(pairs, 5000);
    cr_assert_gt(overlapping, 1000);
}

/* --- world layouts ---------------------------------------------------------------- */

struct figures {
    long shots, hits, grazes, walled, behind, out;
};

/* Put player id somewhere free at random (up to 500 tries). */
static bool place_random(struct world *w, uint64_t *s, int id)
{
    const struct map *m = w->map;
    for (int k = 0; k < 500; k++) {
        double x = m->x0 + m->w * urand(s), y = m->y0 + m->h * urand(s);
        if (world_place(w, id, x, y, (int)irand(s, ANGLE_UNITS)) == 0)
            return true;
    }
    return false;
}

/* Whether j is a body for shots, worked out from the documented fields. */
static bool body(const struct world *w, int j)
{
    const struct game_player *g = &w->game.players[j];
    return w->players[j].active && !g->dead && w->tick + 1 >= g->protect_until;
}

/* One shot of `id` checked against the reference. */
static void check_shot(struct world *w, int id, struct figures *f)
{
    const struct player *p = &w->players[id];
    const double r = w->cfg.radius, range = w->game.cfg.shot_range;
    double dx, dy;
    angle_dir(p->heading, &dx, &dy);
    struct ray_hit hit;
    cr_assert_eq(ray_cast_dda(w->map, w->doors, p->x, p->y, dx, dy, range,
                              &hit), 0);
    double T = hit.hit ? hit.dist : range;
    static double cx[1024], cy[1024];
    static int ids[1024];
    int n = 0, met = 0, met_far = 0;
    for (int j = 0; j < w->cfg.capacity; j++) {
        if (j == id || !body(w, j)) {
            if (j != id && w->players[j].active)
                f->out++;
            continue;
        }
        cx[n] = w->players[j].x;
        cy[n] = w->players[j].y;
        ids[n] = j;
        met += ref_shot_meets(p->x, p->y, dx, dy, T, cx[n], cy[n], r);
        met_far += ref_shot_meets(p->x, p->y, dx, dy, range, cx[n], cy[n], r);
        /* a graze: the line passes within 1e-9 of the body's edge */
        double h = fabs((cx[n] - p->x) * dy - (cy[n] - p->y) * dx);
        double ahead = (cx[n] - p->x) * dx + (cy[n] - p->y) * dy;
        if (fabs(h - r) < 1e-9 && ahead > 0)
            f->grazes++;
        n++;
    }
    int k = ref_shot_first(p->x, p->y, dx, dy, T, cx, cy, n, r);
    int want = k >= 0 ? ids[k] : -1;
    double wall = -1;
    int got = game_shot_target(w, id, &wall);
    cr_assert_eq(wall, T, "wall distance %.17g, the DDA says %.17g", wall, T);
    if (got != want)
        cr_assert_fail("shot by %d at (%a, %a) heading %d: engine %d, "
                       "reference %d (T %a)",
                       id, p->x, p->y, p->heading, got, want, T);
    f->shots++;
    f->hits += want >= 0;
    f->walled += met_far > met;
    f->behind += met >= 2;
}

/* Move some other player onto the edge of id's shot: its centre r from
 * the line, a few ulps either way, at a random distance ahead. */
static void graze_someone(struct world *w, uint64_t *s, int id)
{
    const struct player *p = &w->players[id];
    int j = (int)irand(s, w->cfg.capacity);
    if (j == id || !w->players[j].active)
        return;
    double dx, dy, r = w->cfg.radius;
    angle_dir(p->heading, &dx, &dy);
    double along = 0.5 + 10 * urand(s), side = irand(s, 2) ? 1 : -1;
    double x = ulps(p->x + along * dx - side * r * dy, (int)irand(s, 7) - 3);
    double y = ulps(p->y + along * dy + side * r * dx, (int)irand(s, 7) - 3);
    world_place(w, j, x, y, w->players[j].heading); /* may be refused */
}

/* Aim id at some other player, give or take up to `spread` angle units;
 * returns that player or -1. */
static int aim_at_someone(struct world *w, uint64_t *s, int id, int spread)
{
    int j = (int)irand(s, w->cfg.capacity);
    const struct player *p = &w->players[id], *q = &w->players[j];
    if (j == id || !q->active)
        return -1;
    double a = atan2(q->y - p->y, q->x - p->x) * ANGLE_UNITS / (2 * pi);
    int h = angle_wrap(lround(a) + irand(s, 2 * spread + 1) - spread);
    cr_assert_eq(world_place(w, id, p->x, p->y, h), 0);
    return j;
}

/* Put two other players ahead of id along its heading, one behind the
 * other, on the line or nearly. */
static void line_up(struct world *w, uint64_t *s, int id)
{
    int j = (int)irand(s, w->cfg.capacity), k = (int)irand(s, w->cfg.capacity);
    if (j == id || k == id || j == k || !w->players[j].active ||
        !w->players[k].active)
        return;
    const struct player *p = &w->players[id];
    double dx, dy, r = w->cfg.radius;
    angle_dir(p->heading, &dx, &dy);
    double a1 = 2 * r + 0.01 + 2 * urand(s);
    double a2 = a1 + 2 * r + 0.01 + 2 * urand(s);
    double s1 = (urand(s) - 0.5) * 2 * r, s2 = (urand(s) - 0.5) * 2 * r;
    world_place(w, j, p->x + a1 * dx - s1 * dy, p->y + a1 * dy + s1 * dx,
                w->players[j].heading);
    world_place(w, k, p->x + a2 * dx - s2 * dy, p->y + a2 * dy + s2 * dx,
                w->players[k].heading);
}

static void layouts(struct world *w, uint64_t *s, int layouts_n, int players,
                    struct figures *f)
{
    for (int l = 0; l < layouts_n; l++) {
        for (int i = 0; i < w->cfg.capacity; i++)
            if (w->players[i].active)
                world_leave(w, i);
        for (int d = 0; d < w->map->door_count; d++) {
            static const int pos[] = {0, DOOR_STEPS / 2, DOOR_STEPS,
                                      DOOR_STEPS / 3};
            w->doors[d].pos = pos[irand(s, 4)];
        }
        int n = 2 + (int)irand(s, players - 1);
        for (int i = 0; i < n; i++) {
            int id = world_join(w);
            if (id < 0)
                break;
            if (!place_random(w, s, id))
                world_leave(w, id);
        }
        /* some are out, some protected: neither is a body */
        for (int i = 0; i < w->cfg.capacity; i++) {
            if (!w->players[i].active)
                continue;
            long k = irand(s, 10);
            w->game.players[i].dead = k == 0;
            w->game.players[i].protect_until = k == 1 ? w->tick + 100 : 0;
        }
        for (int k = 0; k < 4 * n; k++) {
            int id = (int)irand(s, w->cfg.capacity);
            if (!w->players[id].active)
                continue;
            switch (k % 4) {
            case 0: break; /* the heading it has: random */
            case 1: aim_at_someone(w, s, id, 10); break;
            case 2: graze_someone(w, s, id); break;
            default: line_up(w, s, id); break;
            }
            check_shot(w, id, f);
        }
    }
}

Test(shot, world_layouts_against_the_reference)
{
    struct figures f = {0};
    uint64_t s = 0x1a7;
    /* the built-in map, its doors shut, half and fully open */
    struct map m = {0};
    char err[MAP_ERR_MAX];
    cr_assert_eq(map_load_default(&m, err, sizeof err), 0, "%s", err);
    struct world w;
    init(&w, &m, 64, 0.2, 7);
    layouts(&w, &s, 200, 40, &f);
    world_free(&w);
    map_free(&m);
    /* random maps, and a larger radius */
    for (int k = 0; k < 8; k++) {
        char text[40 * 41 + 32];
        int n = snprintf(text, sizeof text, "40 30\n");
        for (int y = 0; y < 30; y++) {
            for (int x = 0; x < 40; x++)
                text[n++] = x == 0 || y == 0 || x == 39 || y == 29 ||
                                    irand(&s, 100) < 15
                                ? '#'
                                : '.';
            text[n++] = '\n';
        }
        text[n] = '\0';
        struct map rm = {0};
        parse(&rm, text);
        init(&w, &rm, 64, k % 2 ? 0.25 : 0.2, (uint64_t)k);
        layouts(&w, &s, 50, 40, &f);
        world_free(&w);
        map_free(&rm);
    }
    fprintf(stderr, "shot: %ld shots on %d layouts against the reference: "
                    "%ld hits, %ld grazes within 1e-9 of a body's edge, %ld "
                    "with a body behind the wall, %ld with two or more "
                    "bodies in line, %ld bodies out or protected passed "
                    "over: 0 mismatches\n",
            f.shots, 200 + 8 * 50, f.hits, f.grazes, f.walled, f.behind,
            f.out);
    cr_assert_gt(f.grazes, 1000);
    cr_assert_gt(f.walled, 1000);
    cr_assert_gt(f.behind, 500);
}

/* --- the tie rules -------------------------------------------------------------------- */

static const char *door_room =
    "7 7\n"
    "#######\n"
    "#.....#\n"
    "###D###\n"
    "#.....#\n"
    "#.....#\n"
    "#.....#\n"
    "#######\n";

Test(shot, tangent_at_the_wall_distance)
{
    /* The door (3, 2) between walls west and east, half open: its closed
     * part is x in [3.5, 4] on y = 2.5.  The shooter at (3.5, 5.5) faces
     * north; its shot runs along x = 3.5 and stops on the door's leading
     * edge at t = 3.  A body at (3.25, 2.5), r = 1/4, touches that edge
     * and the shot's line at the same point: tangent, at exactly the wall
     * distance.  Both tie rules say hit. */
    struct map m = {0};
    parse(&m, door_room);
    struct world w;
    init(&w, &m, 4, 0.25, 1);
    int a = world_join(&w), b = world_join(&w);
    w.doors[0].pos = DOOR_STEPS / 2;
    cr_assert_eq(world_place(&w, a, 3.5, 5.5, 3 * ANGLE_QUARTER), 0);
    cr_assert_eq(world_place(&w, b, 3.25, 2.5, 0), 0);
    double wall;
    cr_assert_eq(game_shot_target(&w, a, &wall), b);
    cr_assert_eq(wall, 3.0);
    cr_assert(ref_shot_meets(3.5, 5.5, 0, -1, 3.0, 3.25, 2.5, 0.25));
    /* the body cannot move an ulp either way (the jamb, the door), the
     * shooter can: an ulp east its shot misses the body, still stopping
     * on the door at t = 3; an ulp west it passes through the door's open
     * part, through the body */
    cr_assert_eq(world_place(&w, a, ulps(3.5, 1), 5.5, 3 * ANGLE_QUARTER), 0);
    cr_assert_eq(game_shot_target(&w, a, &wall), -1);
    cr_assert_eq(wall, 3.0);
    cr_assert_not(ref_shot_meets(ulps(3.5, 1), 5.5, 0, -1, 3.0, 3.25, 2.5,
                                 0.25));
    cr_assert_eq(world_place(&w, a, ulps(3.5, -1), 5.5, 3 * ANGLE_QUARTER), 0);
    cr_assert_eq(game_shot_target(&w, a, &wall), b);
    cr_assert_eq(wall, 4.5);
    /* one step more open: the shot goes through beside the door's edge,
     * still grazing the body on the way */
    cr_assert_eq(world_place(&w, a, 3.5, 5.5, 3 * ANGLE_QUARTER), 0);
    w.doors[0].pos = DOOR_STEPS / 2 + 1;
    cr_assert_eq(game_shot_target(&w, a, &wall), b);
    cr_assert_eq(wall, 5.5 - 1); /* the north wall, y = 1 */
    /* shut: the shot stops at the door, the body is beyond it */
    w.doors[0].pos = 0;
    cr_assert_eq(world_place(&w, b, 3.5, 1.5, 0), 0);
    cr_assert_eq(game_shot_target(&w, a, &wall), -1);
    cr_assert_eq(wall, 3.0);
    world_free(&w);
    map_free(&m);
}

Test(shot, equal_entries_go_to_the_lower_slot)
{
    /* Two bodies of r = 1/4 touching at (5, 5.5); a shot along y = 5.5
     * grazes both at that point: equal entries, t = 3. */
    struct map m = {0};
    parse(&m, "12 10\n############\n#..........#\n#..........#\n"
              "#..........#\n#..........#\n#..........#\n#..........#\n"
              "#..........#\n#..........#\n############\n");
    struct world w;
    init(&w, &m, 4, 0.25, 1);
    int s = world_join(&w), a = world_join(&w), b = world_join(&w);
    int c = world_join(&w);
    cr_assert_eq(world_place(&w, s, 2, 5.5, 0), 0);
    cr_assert_eq(world_place(&w, c, 8, 5.5, 0), 0); /* behind both */
    cr_assert_eq(world_place(&w, a, 5, 5.25, 0), 0);
    cr_assert_eq(world_place(&w, b, 5, 5.75, 0), 0);
    cr_assert_lt(a, b);
    cr_assert_eq(game_shot_target(&w, s, NULL), a);
    cr_assert_eq(world_place(&w, a, 5, 6.25, 0), 0);
    cr_assert_eq(world_place(&w, b, 5, 5.25, 0), 0);
    cr_assert_eq(world_place(&w, a, 5, 5.75, 0), 0);
    cr_assert_eq(game_shot_target(&w, s, NULL), a);
    /* one ulp nearer wins, either of them */
    cr_assert_eq(world_place(&w, b, ulps(5, -1), 5.25, 0), 0);
    cr_assert_eq(game_shot_target(&w, s, NULL), b);
    /* out of the way: the one behind */
    cr_assert_eq(world_place(&w, a, 5, 3, 0), 0);
    cr_assert_eq(world_place(&w, b, 5, 8, 0), 0);
    cr_assert_eq(game_shot_target(&w, s, NULL), c);
    double ex[] = {8, 5, 5}, ey[] = {5.5, 5.25, 5.75};
    cr_assert_eq(ref_shot_first(2, 5.5, 1, 0, 9, ex, ey, 3, 0.25), 1);
    world_free(&w);
    map_free(&m);
}

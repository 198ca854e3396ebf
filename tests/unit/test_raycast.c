/*
 * test_raycast.c - the exact DDA against an independent exact reference,
 * and the seed's march.
 *
 * Every DDA answer is checked against tests/lib/ref_ray.c, which orders the
 * ray's grid crossings by their t in long double and settles near-ties with
 * exact GMP rationals.  A ray passes when the engine and the reference agree
 * on hit or no hit, on the wall cell and on the side, and the distance and
 * the offset are within 1e-9 (the distance in map units: |dt| * |r| for a
 * short direction r, |dt| for |r| >= 1), and no output is NaN or infinite.
 *
 * Rays: over a million seeded random ones (splitmix64, fixed seeds) on a
 * 40x28 map with rooms and walls that touch only at corners, on random maps
 * with 30% walls and on 4096x4096 maps, then adversarial sets: axis rays and
 * one ulp either side of each component, cameras on grid lines and corners,
 * rays aimed at corner gaps and at every corner near the camera, long rays
 * across a 4096x4096 map, and the map origin shifted to 1e5 and 1e6.  Each
 * test prints a one-line summary.
 */
#include <criterion/criterion.h>
#include <float.h>
#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "../lib/ref_ray.h"
#include "../lib/rng.h"
#include "w3d/door.h"
#include "w3d/map.h"
#include "w3d/raycast.h"

/* --- a small seeded generator --------------------------------------------- */

/* Uniform in [0, 1), 53 random bits. */
static double rng_unit(uint64_t *s)
{
    return (double)(rng_splitmix64(s) >> 11) * 0x1p-53;
}

/* Uniform integer in lo..hi. */
static long rng_range(uint64_t *s, long lo, long hi)
{
    return lo + (long)(rng_splitmix64(s) % (uint64_t)(hi - lo + 1));
}

/* --- maps built by hand (no parser involved) ------------------------------ */

static void map_new(struct map *m, int w, int h, int x0, int y0)
{
    *m = (struct map){.w = w, .h = h, .x0 = x0, .y0 = y0};
    m->cells = calloc((size_t)w * (size_t)h, 1);
    cr_assert_not_null(m->cells);
}

static void map_done(struct map *m)
{
    map_free(m); /* cells and door table */
}

static void set_wall(struct map *m, long gx, long gy)
{
    m->cells[(size_t)gy * (size_t)m->w + (size_t)gx] = MAP_WALL;
}

static void map_set_floor(struct map *m, long gx, long gy)
{
    m->cells[(size_t)gy * (size_t)m->w + (size_t)gx] = MAP_FLOOR;
}

static void count_floor(struct map *m)
{
    m->floor_count = 0;
    for (size_t i = 0; i < (size_t)m->w * (size_t)m->h; i++)
        m->floor_count += map_cell_is_floor(m->cells[i]);
}

/* Rooms with doors, a checkerboard patch and isolated pairs of walls that
 * meet only at a corner, pillars, a diagonal staircase. */
static const char *const ROOMS[28] = {
    "########################################",
    "#...........#..........................#",
    "#...........#.....................#....#",
    "#...........#..#.........#.........#...#",
    "#...........#...#.........#............#",
    "#..............................#.......#",
    "#...........#....#......#.....#........#",
    "#...........#...#...................#..#",
    "#...........#..........................#",
    "#...........#..........................#",
    "#...........#.......########..##########",
    "#...........#.......#..................#",
    "######.#####........#..................#",
    "#...................#..#.........#.....#",
    "#...............#...#...##.............#",
    "#..#.#.#.#..........#....##............#",
    "#...#.#.#.#.........#.....#........#...#",
    "#..#.#.#.#..........#......#......#....#",
    "#...#.#.#.#............................#",
    "#..#.#.#.#..........#..................#",
    "#...#.#.#.#...#.....#.........#........#",
    "#..#.#.#.#.....#....#..........#.......#",
    "#...#.#.#.#.........#..................#",
    "#...................#......#...........#",
    "#...............#...#..................#",
    "#..............#....#..................#",
    "#...................#..................#",
    "########################################",
};

static void rooms_map(struct map *m, int x0, int y0)
{
    map_new(m, 40, 28, x0, y0);
    for (int y = 0; y < 28; y++) {
        cr_assert_eq(strlen(ROOMS[y]), 40u);
        for (int x = 0; x < 40; x++)
            if (ROOMS[y][x] == '#')
                set_wall(m, x, y);
    }
    count_floor(m);
}

static void random_map(struct map *m, int w, int h, int x0, int y0,
                       double wall_frac, uint64_t seed)
{
    map_new(m, w, h, x0, y0);
    for (size_t i = 0; i < (size_t)w * (size_t)h; i++)
        if (rng_unit(&seed) < wall_frac)
            m->cells[i] = MAP_WALL;
    count_floor(m);
}

static bool wall_at(const struct map *m, long cx, long cy)
{
    return map_is_wall(m, cx, cy);
}

/* The point lies in the grid, in a floor cell. */
static bool in_floor(const struct map *m, double x, double y)
{
    return x >= m->x0 && x < (double)m->x0 + m->w && y >= m->y0 &&
           y < (double)m->y0 + m->h && !wall_at(m, (long)floor(x), (long)floor(y));
}

/* --- checking one ray ------------------------------------------------------ */

struct checker {
    struct ref_ray ref;
    const char *what;
    const struct door *doors; /* the door positions the rays see (NULL: all
                               * closed) */
    long rays, hits, fails;
    long door_hits, jamb_hits; /* of the hits, on a door, on a jamb */
    long door_fails;           /* of the fails, a wrong door or jamb flag */
    double max_dist_err; /* in map units, see the file comment */
    double max_off_err;
    double max_dt_unit;  /* raw |dt| over rays with 0.5 <= |r| <= 2 */
    clock_t start;
};

static void checker_init(struct checker *c, const char *what)
{
    memset(c, 0, sizeof *c);
    ref_ray_init(&c->ref);
    c->what = what;
    c->start = clock();
}

static void print_hit(const char *who, int ret, const struct ray_hit *h)
{
    fprintf(stderr, "  %s: ret %d hit %d cell (%d,%d) side %d dist %.17g "
                    "offset %.17g steps %d door %d jamb %d\n",
            who, ret, h->hit, h->cell_x, h->cell_y, (int)h->side, h->dist,
            h->offset, h->steps, h->door, h->jamb);
}

static bool check(struct checker *c, const struct map *m, double px,
                  double py, double rdx, double rdy, double md)
{
    struct ray_hit e, r;
    memset(&e, 0x55, sizeof e); /* no stale field may pass for an answer */
    int re = ray_cast_dda(m, c->doors, px, py, rdx, rdy, md, &e);
    int rr = ref_ray_cast(&c->ref, m, c->doors, px, py, rdx, rdy, md, &r);
    c->rays++;
    double len = hypot(rdx, rdy);
    bool ok = re == rr && rr != -2 && isfinite(e.dist) &&
              isfinite(e.offset) && e.hit == r.hit;
    if (ok && re == 0 && e.hit) {
        double dt, oerr;
        ref_ray_errors(&c->ref, e.dist, e.offset, &dt, &oerr);
        double derr = dt * (len < 1 ? len : 1);
        if (e.door != r.door || e.jamb != r.jamb)
            c->door_fails++;
        c->door_hits += r.door;
        c->jamb_hits += r.jamb;
        if (e.door) { /* a door's offset stays on its closed part */
            int id = map_door_index(m, e.cell_x, e.cell_y);
            double f = c->doors && id >= 0 ? door_fraction(c->doors[id].pos)
                                           : 0;
            ok = ok && e.offset <= 1 - f;
        }
        ok = ok && e.cell_x == r.cell_x && e.cell_y == r.cell_y &&
             e.side == r.side && e.door == r.door && e.jamb == r.jamb &&
             derr <= 1e-9 && oerr <= 1e-9 &&
             e.dist >= 0 && e.dist <= md && e.offset >= 0 &&
             e.offset <= 1 && e.steps >= 1 &&
             e.steps <= 3 * (m->w + m->h + 4) + 1;
        if (derr > c->max_dist_err)
            c->max_dist_err = derr;
        if (oerr > c->max_off_err)
            c->max_off_err = oerr;
        if (len >= 0.5 && len <= 2 && dt > c->max_dt_unit)
            c->max_dt_unit = dt;
        c->hits++;
    } else if (ok && re == 0) {
        ok = e.dist == md && e.cell_x == 0 && e.cell_y == 0 &&
             e.offset == 0 && e.steps == 0 && !e.door && !e.jamb;
    } else if (ok) {
        ok = !e.hit && isfinite(e.dist) && !e.door && !e.jamb;
    }
    if (!ok && ++c->fails <= 8) {
        fprintf(stderr,
                "MISMATCH [%s] map %dx%d at (%d,%d): p=(%a, %a) r=(%a, %a) "
                "max_depth=%a\n",
                c->what, m->w, m->h, m->x0, m->y0, px, py, rdx, rdy, md);
        print_hit("engine", re, &e);
        print_hit("ref   ", rr, &r);
    }
    return ok;
}

/* One line per test: rays checked, hits, max errors, GMP fallbacks, time. */
static void checker_done(struct checker *c)
{
    double secs = (double)(clock() - c->start) / CLOCKS_PER_SEC;
    fprintf(stderr,
            "raycast [%s]: %ld rays (%ld hits, %ld on doors, %ld on jambs), "
            "%ld wrong (%ld door decisions); max dist err %.3g, "
            "max |dt| (|r|~1) %.3g, max offset err %.3g; %ld exact "
            "(GMP) comparisons in the reference; %.2f s\n",
            c->what, c->rays, c->hits, c->door_hits, c->jamb_hits, c->fails,
            c->door_fails, c->max_dist_err, c->max_dt_unit, c->max_off_err,
            c->ref.exact_cmps, secs);
    ref_ray_free(&c->ref);
    cr_assert_eq(c->fails, 0, "[%s] %ld of %ld rays wrong", c->what, c->fails,
                 c->rays);
}

/* --- random rays ----------------------------------------------------------- */

/* A random camera: any cell of the grid or the ring just outside (floor
 * cells preferred), a random point in it, sometimes exactly on a grid line,
 * a corner or a dyadic point. */
static void random_camera(uint64_t *s, const struct map *m, double *px,
                          double *py)
{
    long cx = 0, cy = 0;
    for (int tries = 0; tries < 4; tries++) {
        cx = rng_range(s, m->x0 - 1, (long)m->x0 + m->w);
        cy = rng_range(s, m->y0 - 1, (long)m->y0 + m->h);
        if (!wall_at(m, cx, cy))
            break;
    }
    double fx = rng_unit(s), fy = rng_unit(s);
    switch (rng_splitmix64(s) % 16) {
    case 0: fx = 0; break;
    case 1: fy = 0; break;
    case 2: fx = fy = 0; break;
    case 3: fx = (double)rng_range(s, 0, 7) / 8;
            fy = (double)rng_range(s, 0, 7) / 8; break;
    case 4: fx = nextafter(1.0, 0.0); break;
    default: break;
    }
    *px = (double)cx + fx;
    *py = (double)cy + fy;
}

/* A random direction: unit, camera-like (d + u*e, |u| <= tan 30deg), small
 * integer vectors (through grid corners from corner cameras), scaled by
 * 2^-40..2^40, or aimed at a grid corner near the camera. */
static void random_dir(uint64_t *s, double px, double py, double *rdx,
                       double *rdy)
{
    double a = rng_unit(s) * 6.283185307179586;
    switch (rng_splitmix64(s) % 8) {
    case 0:
    case 1:
    case 2:
        *rdx = cos(a), *rdy = sin(a);
        break;
    case 3:
    case 4: {
        double u = (2 * rng_unit(s) - 1) * 0.57735026918962573;
        *rdx = cos(a) - u * sin(a), *rdy = sin(a) + u * cos(a);
        break;
    }
    case 5:
        do {
            *rdx = (double)rng_range(s, -6, 6);
            *rdy = (double)rng_range(s, -6, 6);
        } while (*rdx == 0 && *rdy == 0);
        break;
    case 6: {
        double k = ldexp(1.0, (int)rng_range(s, -40, 40));
        *rdx = cos(a) * k, *rdy = sin(a) * k;
        break;
    }
    default:
        do {
            *rdx = floor(px) + (double)rng_range(s, -5, 6) - px;
            *rdy = floor(py) + (double)rng_range(s, -5, 6) - py;
        } while (*rdx == 0 && *rdy == 0);
        break;
    }
}

/* max_depth for a Euclidean reach L: short, room-sized, or the whole map. */
static double random_depth(uint64_t *s, double rdx, double rdy, double far)
{
    double len = hypot(rdx, rdy), L;
    uint64_t k = rng_splitmix64(s) % 10;
    if (k < 2)
        L = 0.01 + 3 * rng_unit(s);
    else if (k < 8)
        L = 0.01 + 64 * rng_unit(s);
    else
        L = far;
    return L / len;
}

static void random_rays(struct checker *c, const struct map *m, long n,
                        uint64_t seed, double far)
{
    for (long i = 0; i < n; i++) {
        double px, py, rdx, rdy;
        random_camera(&seed, m, &px, &py);
        random_dir(&seed, px, py, &rdx, &rdy);
        check(c, m, px, py, rdx, rdy, random_depth(&seed, rdx, rdy, far));
    }
}

Test(raycast, random_rooms)
{
    struct checker c;
    checker_init(&c, "random, 40x28 rooms at 0, -20, 1e5, 1e6");
    static const int origin[][2] = {
        {0, 0}, {-20, -7}, {100000, 100000}, {1000000, 1000000}, {3, 1000000}};
    static const long count[] = {250000, 60000, 100000, 100000, 40000};
    for (int i = 0; i < 5; i++) {
        struct map m;
        rooms_map(&m, origin[i][0], origin[i][1]);
        random_rays(&c, &m, count[i], 0x5eed0001u + (uint64_t)i, 200);
        map_done(&m);
    }
    checker_done(&c);
}

Test(raycast, random_maps)
{
    struct checker c;
    checker_init(&c, "random, 64x48 maps with 30% walls");
    static const int origin[][2] = {{0, 0},           {-30, -30},
                                    {100000, 0},      {0, 100000},
                                    {1000000, 1000000}, {-1000000, 1000000}};
    for (int i = 0; i < 6; i++) {
        struct map m;
        random_map(&m, 64, 48, origin[i][0], origin[i][1], 0.3,
                   0xabcd00u + (uint64_t)i);
        random_rays(&c, &m, 60000, 0x5eed0100u + (uint64_t)i, 200);
        map_done(&m);
    }
    checker_done(&c);
}

Test(raycast, random_big)
{
    struct checker c;
    checker_init(&c, "random, 4096x4096 maps with 20% and 0.1% walls");
    struct map m;
    random_map(&m, 4096, 4096, 0, 0, 0.2, 0x600dull);
    random_rays(&c, &m, 100000, 0x5eed0200u, 100);
    map_done(&m);
    random_map(&m, 4096, 4096, 1000000, 100000, 0.2, 0x600eull);
    random_rays(&c, &m, 60000, 0x5eed0201u, 100);
    map_done(&m);
    random_map(&m, 4096, 4096, 0, 0, 0.001, 0x600full);
    random_rays(&c, &m, 20000, 0x5eed0202u, 8192);
    map_done(&m);
    checker_done(&c);
}

/* max_depth a hair either side of the exact t of the first wall (and the
 * exact t rounded down, which is just short of it unless t is a double):
 * hit or no hit must still come out exactly. */
Test(raycast, max_depth_at_the_wall)
{
    struct checker c;
    checker_init(&c, "max_depth within an ulp of the wall's t");
    static const int origin[][2] = {{0, 0}, {1000000, 1000000}};
    uint64_t s = 0xde97u;
    for (int o = 0; o < 2; o++) {
        struct map m;
        rooms_map(&m, origin[o][0], origin[o][1]);
        for (int i = 0; i < 40000; i++) {
            double px, py, rdx, rdy;
            random_camera(&s, &m, &px, &py);
            random_dir(&s, px, py, &rdx, &rdy);
            struct ray_hit r;
            if (ref_ray_cast(&c.ref, &m, NULL, px, py, rdx, rdy, 1e6, &r) != 0 ||
                !r.hit || r.dist == 0)
                continue;
            check(&c, &m, px, py, rdx, rdy, r.dist);
            check(&c, &m, px, py, rdx, rdy, nextafter(r.dist, INFINITY));
            check(&c, &m, px, py, rdx, rdy, nextafter(r.dist, 0));
        }
        map_done(&m);
    }
    checker_done(&c);
}

/* --- adversarial sets ------------------------------------------------------ */

/* Components of nearly axis-parallel directions: the axis value v and one
 * ulp either side, and 0 with the tiniest nonzero values either side. */
static const double TINY[] = {0,        DBL_TRUE_MIN, -DBL_TRUE_MIN,
                              DBL_MIN,  -DBL_MIN,     1e-300,
                              -1e-300,  DBL_EPSILON,  -DBL_EPSILON};
enum { NTINY = sizeof TINY / sizeof TINY[0] };

/* Cameras around cell (cx, cy): centre, on its left line, on its top line,
 * on its corner, one ulp either side of a line and of a corner, random. */
static int cameras_around(uint64_t *s, long cx, long cy, double out[][2])
{
    double x = (double)cx, y = (double)cy;
    int n = 0;
    out[n][0] = x + 0.5, out[n++][1] = y + 0.5;
    out[n][0] = x, out[n++][1] = y + 0.5;
    out[n][0] = x + 0.5, out[n++][1] = y;
    out[n][0] = x, out[n++][1] = y;
    out[n][0] = nextafter(x + 1, 0), out[n++][1] = y + 0.25;
    out[n][0] = nextafter(x, x + 1), out[n++][1] = nextafter(y, y + 1);
    out[n][0] = nextafter(x + 1, 0), out[n++][1] = nextafter(y + 1, 0);
    out[n][0] = x + rng_unit(s), out[n++][1] = y + rng_unit(s);
    return n;
}

Test(raycast, axis_rays_and_ulps)
{
    struct checker c;
    checker_init(&c, "axis and diagonal rays, +-1 ulp, subnormal components");
    static const int origin[][2] = {{0, 0}, {100000, 100000}, {1000000, 7}};
    uint64_t s = 0xa715u;
    for (int o = 0; o < 3; o++) {
        struct map m;
        rooms_map(&m, origin[o][0], origin[o][1]);
        for (int cell = 0; cell < 40; cell++) {
            long cx, cy;
            do {
                cx = m.x0 + rng_range(&s, 1, m.w - 2);
                cy = m.y0 + rng_range(&s, 1, m.h - 2);
            } while (wall_at(&m, cx, cy));
            double cam[8][2];
            int nc = cameras_around(&s, cx, cy, cam);
            for (int k = 0; k < nc; k++)
                for (int sgn = -1; sgn <= 1; sgn += 2)
                    for (int major = -1; major <= 1; major++) {
                        double v = sgn;
                        if (major < 0)
                            v = nextafter(v, 0);
                        else if (major > 0)
                            v = nextafter(v, 2.0 * sgn);
                        for (int t = 0; t < NTINY; t++)
                            for (int depth = 0; depth < 2; depth++) {
                                double md = depth ? 8192 : 20;
                                double x = cam[k][0], y = cam[k][1];
                                check(&c, &m, x, y, v, TINY[t], md);
                                check(&c, &m, x, y, TINY[t], v, md);
                                /* diagonals, one component nudged */
                                check(&c, &m, x, y, v, sgn + TINY[t], md);
                                check(&c, &m, x, y, -v, sgn + TINY[t], md);
                            }
                    }
        }
        map_done(&m);
    }
    checker_done(&c);
}

Test(raycast, cameras_on_grid_lines_and_corners)
{
    struct checker c;
    checker_init(&c, "cameras exactly on grid lines and corners");
    static const int origin[][2] = {{0, 0}, {100000, 100000}, {1000000, 1000000}};
    uint64_t s = 0xc0a1u;
    for (int o = 0; o < 3; o++) {
        struct map m;
        rooms_map(&m, origin[o][0], origin[o][1]);
        for (int i = 0; i < 60000; i++) {
            double px = (double)rng_range(&s, m.x0, (long)m.x0 + m.w);
            double py = (double)rng_range(&s, m.y0, (long)m.y0 + m.h);
            uint64_t kind = rng_splitmix64(&s) % 3;
            if (kind == 1)
                px += rng_unit(&s);
            else if (kind == 2)
                py += rng_unit(&s);
            double rdx, rdy;
            random_dir(&s, px, py, &rdx, &rdy);
            check(&c, &m, px, py, rdx, rdy, random_depth(&s, rdx, rdy, 100));
        }
        map_done(&m);
    }
    checker_done(&c);
}

/* The corners where exactly two walls meet diagonally: (X, Y) with walls at
 * (X-1, Y-1) and (X, Y) and floor at (X, Y-1) and (X-1, Y), or the other
 * diagonal.  A ray through such a corner must not pass. */
static int gap_corners(const struct map *m, long (*out)[2], int max)
{
    int n = 0;
    for (long Y = m->y0 + 1; Y < (long)m->y0 + m->h; Y++)
        for (long X = m->x0 + 1; X < (long)m->x0 + m->w; X++)
            if (ref_gap_corner(m, X, Y) && n < max) {
                out[n][0] = X;
                out[n++][1] = Y;
            }
    return n;
}

Test(raycast, corner_gaps)
{
    struct checker c;
    checker_init(&c, "rays aimed at corner gaps, exactly and +-1 ulp");
    static const int origin[][2] = {{0, 0}, {100000, 100000}, {1000000, 1000000}};
    uint64_t s = 0x9a95u;
    long leaks = 0, exact_rays = 0;
    for (int o = 0; o < 3; o++) {
        struct map m;
        rooms_map(&m, origin[o][0], origin[o][1]);
        long corners[256][2];
        int nk = gap_corners(&m, corners, 256);
        cr_assert_gt(nk, 40, "the rooms map has corner gaps");
        for (int k = 0; k < nk; k++) {
            double X = (double)corners[k][0], Y = (double)corners[k][1];
            for (int i = 0; i < 60; i++) {
                /* A floor camera within 8 cells; on even i a dyadic one, so
                 * that the direction corner - camera is exact and the ray
                 * passes exactly through the corner at t = 1. */
                double px, py;
                do {
                    px = X + (double)rng_range(&s, -8, 7);
                    py = Y + (double)rng_range(&s, -8, 7);
                    if (i % 2 == 0) {
                        px += (double)rng_range(&s, 0, 15) / 16;
                        py += (double)rng_range(&s, 0, 15) / 16;
                    } else {
                        px += rng_unit(&s);
                        py += rng_unit(&s);
                    }
                } while (wall_at(&m, (long)floor(px), (long)floor(py)) ||
                         (px == X && py == Y));
                double rdx = X - px, rdy = Y - py;
                for (int jx = -1; jx <= 1; jx++)
                    for (int jy = -1; jy <= 1; jy++) {
                        double dx = jx ? nextafter(rdx, jx * INFINITY) : rdx;
                        double dy = jy ? nextafter(rdy, jy * INFINITY) : rdy;
                        check(&c, &m, px, py, dx, dy, 40);
                    }
                if (i % 2 == 0) {
                    /* Exactly through the corner: it never gets past it. */
                    struct ray_hit h;
                    ray_cast_dda(&m, NULL, px, py, rdx, rdy, 40, &h);
                    exact_rays++;
                    if (!h.hit || h.dist > 1)
                        leaks++;
                }
            }
        }
        map_done(&m);
    }
    fprintf(stderr, "raycast [corner gaps]: %ld rays exactly through a gap "
                    "corner, %ld got past it\n",
            exact_rays, leaks);
    cr_expect_eq(leaks, 0);
    checker_done(&c);
}

Test(raycast, every_corner_near_the_camera)
{
    struct checker c;
    checker_init(&c, "rays at every grid corner within 6 cells");
    static const int origin[][2] = {{0, 0}, {1000000, 1000000}};
    uint64_t s = 0xe7e4u;
    for (int o = 0; o < 2; o++) {
        struct map m;
        rooms_map(&m, origin[o][0], origin[o][1]);
        for (int i = 0; i < 400; i++) {
            double px, py;
            random_camera(&s, &m, &px, &py);
            double bx = floor(px), by = floor(py);
            for (int j = -6; j <= 7; j++)
                for (int k = -6; k <= 7; k++) {
                    double rdx = bx + j - px, rdy = by + k - py;
                    if (rdx == 0 && rdy == 0)
                        continue;
                    check(&c, &m, px, py, rdx, rdy, 30);
                    check(&c, &m, px, py, nextafter(rdx, INFINITY), rdy, 30);
                    check(&c, &m, px, py, rdx, nextafter(rdy, -INFINITY), 30);
                }
        }
        map_done(&m);
    }
    checker_done(&c);
}

Test(raycast, far_coordinates_4096)
{
    struct checker c;
    checker_init(&c, "4096x4096, cameras at the far edge, rays across");
    static const int origin[][2] = {{0, 0}, {100000, 100000}, {1000000, 1000000}};
    uint64_t s = 0xfa4u;
    for (int o = 0; o < 3; o++) {
        struct map m;
        random_map(&m, 4096, 4096, origin[o][0], origin[o][1], 0.0002,
                   0xb16u + (uint64_t)o);
        double x0 = m.x0, y0 = m.y0;
        for (int i = 0; i < 250; i++) {
            /* near the far corner (4095.99...), near the near corner, and
             * the largest double below the map's far edge */
            double px, py;
            switch (i % 3) {
            case 0:
                px = x0 + 4095.99 + 0.009 * rng_unit(&s);
                py = y0 + 4095.99 + 0.009 * rng_unit(&s);
                break;
            case 1:
                px = x0 + 0.01 * rng_unit(&s);
                py = y0 + 0.01 * rng_unit(&s);
                break;
            default:
                px = nextafter(x0 + 4096, 0);
                py = y0 + 4096 * rng_unit(&s);
                break;
            }
            double rdx, rdy;
            random_dir(&s, px, py, &rdx, &rdy);
            check(&c, &m, px, py, rdx, rdy, 8192 / hypot(rdx, rdy));
            /* and straight across, towards the opposite corner */
            double tx = (i % 3 == 1 ? x0 + 4096 : x0), ty = (i % 3 == 1 ? y0 + 4096 : y0);
            check(&c, &m, px, py, tx - px, ty - py, 8192);
            check(&c, &m, px, py, (tx - px) / 4096, (ty - py) / 4096, 8192);
        }
        map_done(&m);
    }
    checker_done(&c);
}

/* --- the predicate needs more than long double ------------------------------ */

/* The textbook comparison: each crossing's t in plain double, x first when
 * tx < ty, equal t values taken as a corner. */
static int naive_first(double px, double py, double rdx, double rdy, double X,
                       double Y)
{
    double tx = (X - px) / rdx, ty = (Y - py) / rdy;
    return tx < ty ? 1 : tx > ty ? -1 : 0;
}

/* Sign of the orientation D = |rdx| |Y - py| - |rdy| |X - px| evaluated in
 * long double (64-bit significand): close, but not exact. */
static int ld_first(double px, double py, double rdx, double rdy, double X,
                    double Y)
{
    long double d = fabsl((long double)rdx) * fabsl((long double)Y - py) -
                    fabsl((long double)rdy) * fabsl((long double)X - px);
    return d > 0 ? 1 : d < 0 ? -1 : 0;
}

struct hair {
    mpq_t q, a, b, best;
    long rays, ties, ld_wrong, naive_wrong;
};

/* |D| = |rx (Y - py) - ry (X - px)| exactly, into h->q. */
static void exact_abs_orient(struct hair *h, double px, double py, double rx,
                             double ry, long X, long Y)
{
    mpq_set_si(h->a, Y, 1), mpq_set_d(h->b, py), mpq_sub(h->a, h->a, h->b);
    mpq_set_d(h->b, rx), mpq_mul(h->a, h->a, h->b);
    mpq_set_si(h->q, X, 1), mpq_set_d(h->b, px), mpq_sub(h->q, h->q, h->b);
    mpq_set_d(h->b, ry), mpq_mul(h->q, h->q, h->b);
    mpq_sub(h->q, h->a, h->q), mpq_abs(h->q, h->q);
}

/*
 * One ray that passes the grid corner (X, Y) by a hair.  Start from the
 * direction corner - camera rounded to double; of the directions within K
 * ulps of it per component, take the one whose exact orientation |D| is the
 * smallest nonzero one (GMP).  The corner's x neighbour and y neighbour are
 * made walls for the cast, so the hit cell shows which line the engine
 * crossed first.  Both that ray and the rounded one are checked, and we
 * count how often long double and plain double get the order wrong.
 */
static void hair_ray(struct checker *c, struct hair *h, struct map *m,
                     double px, double py, long X, long Y, int K)
{
    double r0x = (double)X - px, r0y = (double)Y - py;
    int sx = r0x > 0 ? 1 : -1, sy = r0y > 0 ? 1 : -1;
    long xn = sx > 0 ? X : X - 1, yn = sy > 0 ? Y : Y - 1;
    long xb = sx > 0 ? X - 1 : X, yb = sy > 0 ? Y - 1 : Y;
    double bx = r0x, by = r0y;
    bool found = false;
    for (int j = -K; j <= K; j++)
        for (int k = -K; k <= K; k++) {
            double rx = r0x, ry = r0y;
            for (int u = 0; u < abs(j); u++)
                rx = nextafter(rx, j * INFINITY);
            for (int u = 0; u < abs(k); u++)
                ry = nextafter(ry, k * INFINITY);
            exact_abs_orient(h, px, py, rx, ry, X, Y);
            if (mpq_sgn(h->q) != 0 && (!found || mpq_cmp(h->q, h->best) < 0)) {
                mpq_set(h->best, h->q);
                bx = rx, by = ry, found = true;
            }
        }
    size_t ixn = (size_t)(yb - m->y0) * (size_t)m->w + (size_t)(xn - m->x0);
    size_t iyn = (size_t)(yn - m->y0) * (size_t)m->w + (size_t)(xb - m->x0);
    m->cells[ixn] = m->cells[iyn] = MAP_WALL;
    check(c, m, px, py, bx, by, 8192);
    check(c, m, px, py, r0x, r0y, 8192);
    m->cells[ixn] = m->cells[iyn] = MAP_FLOOR;
    int exact = -ref_ray_cmp_t(&c->ref, X, px, bx, Y, py, by);
    h->rays++;
    h->ties += exact == 0;
    h->ld_wrong += ld_first(px, py, bx, by, (double)X, (double)Y) != exact;
    h->naive_wrong +=
        naive_first(px, py, bx, by, (double)X, (double)Y) != exact;
}

/* Near the origin of map coordinates (a map straddling 0, cameras with
 * coordinates down to subnormal size) the differences corner - camera are
 * not exact in double and the best directions pass a corner closer than
 * 2^-64 of the products in D: long double gets some wrong. */
Test(raycast, orientation_beyond_long_double)
{
    struct checker c;
    checker_init(&c, "rays within a hair of corners, near the origin");
    struct hair h = {0};
    mpq_inits(h.q, h.a, h.b, h.best, NULL);
    uint64_t s = 0x1d0u;
    struct map m;
    map_new(&m, 4096, 4096, -2048, -2048);
    count_floor(&m);
    for (int i = 0; i < 400; i++) {
        double px = ldexp(rng_unit(&s), -(int)rng_range(&s, 0, 1080));
        double py = ldexp(rng_unit(&s), -(int)rng_range(&s, 0, 60));
        px = rng_splitmix64(&s) & 1 ? px : -px;
        py = rng_splitmix64(&s) & 1 ? py : -py;
        long X = rng_range(&s, 300, 1800), Y = rng_range(&s, 300, 1800);
        X = rng_splitmix64(&s) & 1 ? X : -X;
        Y = rng_splitmix64(&s) & 1 ? Y : -Y;
        hair_ray(&c, &h, &m, px, py, X, Y, 12);
    }
    map_done(&m);
    mpq_clears(h.q, h.a, h.b, h.best, NULL);
    fprintf(stderr, "raycast [hair's breadth, origin]: %ld rays; long double "
                    "orders %ld of them wrong, plain double %ld\n",
            h.rays, h.ld_wrong, h.naive_wrong);
    cr_expect_gt(h.ld_wrong, 0, "these rays should need more than long double");
    checker_done(&c);
}

/* Far from the origin (map at 1e5 and 1e6) every difference of a corner
 * and a camera in the map is exact, so corner - camera aims exactly through
 * the corner (the corner rule at 1e6), and the nearest misses are one
 * lattice step of ulps away. */
Test(raycast, hair_breadth_far_corners)
{
    struct checker c;
    checker_init(&c, "rays through and a hair past far corners, 1e5 and 1e6");
    struct hair h = {0};
    mpq_inits(h.q, h.a, h.b, h.best, NULL);
    uint64_t s = 0xfa7u;
    static const int origin[][2] = {{100000, 100000}, {1000000, 1000000}};
    for (int o = 0; o < 2; o++) {
        struct map m;
        map_new(&m, 4096, 4096, origin[o][0], origin[o][1]);
        count_floor(&m);
        for (int i = 0; i < 150; i++) {
            long X = m.x0 + rng_range(&s, 1000, 3000);
            long Y = m.y0 + rng_range(&s, 1000, 3000);
            double px = m.x0 + 4096 * rng_unit(&s);
            double py = m.y0 + 4096 * rng_unit(&s);
            if (fabs(px - X) < 2 || fabs(py - Y) < 2)
                continue;
            hair_ray(&c, &h, &m, px, py, X, Y, 6);
        }
        map_done(&m);
    }
    mpq_clears(h.q, h.a, h.b, h.best, NULL);
    fprintf(stderr, "raycast [hair's breadth, far]: %ld near misses; long "
                    "double orders %ld wrong, plain double %ld\n",
            h.rays, h.ld_wrong, h.naive_wrong);
    checker_done(&c);
}

/* --- a naive comparison picks the wrong cell ------------------------------- */

/*
 *       x=1   x=2   x=3   x=4   x=5
 *   y=1  +-----+-----+-----+-----+     The camera C at about (1.18, 1.59)
 *        |  C  |     |     |     |     looks at the corner K = (4, 4)
 *   y=2  +---\-+-----+-----+-----+     between the walls (4,3) and (3,4),
 *        |     \     |     |     |     which touch only there.  The ray
 *   y=3  +-----+-\---+-----+-----+     misses K by a hair on the side of
 *        |     |   \ |     |#####|     (3,4): exactly, it crosses y = 4
 *   y=4  +-----+-----\-----K-----+     just before x = 4.  In plain double
 *        |     |     |#####|           the two crossing times round the
 *        |     |     |#####|           other way (tx < ty strictly), and a
 *   y=5  +-----+-----+-----+           DDA that compares them (no
 *                                      accumulation, just tx < ty) reports
 * the wall (4,3) instead.  (Found by searching random rays near K with the
 * reference; the picture is not to scale.)
 */
Test(raycast, naive_double_picks_the_wrong_cell)
{
    static const char *const rows[8] = {
        "########", "#......#", "#......#", "#...#..#",
        "#..#...#", "#......#", "#......#", "########",
    };
    struct map m;
    map_new(&m, 8, 8, 0, 0);
    for (int y = 0; y < 8; y++)
        for (int x = 0; x < 8; x++)
            if (rows[y][x] == '#')
                set_wall(&m, x, y);
    double px = 0x1.2cf8b9622653cp+0, py = 0x1.96cd209dc2a3dp+0;
    double rdx = 0x1.6983a34eecd6p+1, rdy = 0x1.34996fb11eaep+1;

    /* exactly (GMP): the y line comes first; in double: the x line */
    struct ref_ray ref;
    ref_ray_init(&ref);
    cr_assert_gt(ref_ray_cmp_t(&ref, 4, px, rdx, 4, py, rdy), 0);
    cr_assert_eq(naive_first(px, py, rdx, rdy, 4, 4), 1);

    struct ray_hit h, r;
    cr_assert_eq(ray_cast_dda(&m, NULL, px, py, rdx, rdy, 20, &h), 0);
    cr_assert_eq(ref_ray_cast(&ref, &m, NULL, px, py, rdx, rdy, 20, &r), 0);
    cr_assert(h.hit && h.cell_x == 3 && h.cell_y == 4 && h.side == SIDE_Y,
              "engine: (%d,%d) side %d", h.cell_x, h.cell_y, (int)h.side);
    cr_assert(r.cell_x == 3 && r.cell_y == 4 && r.side == SIDE_Y);
    double derr, oerr;
    ref_ray_errors(&ref, h.dist, h.offset, &derr, &oerr);
    cr_assert(derr <= 1e-15 && oerr <= 1e-15);
    /* the offset along the y face: the hit is a hair left of x = 4 */
    cr_assert(h.offset > 1 - 1e-12 && h.offset <= 1);
    ref_ray_free(&ref);
    map_done(&m);
}

/* --- contract details ------------------------------------------------------- */

static bool hit_finite(const struct ray_hit *h)
{
    return isfinite(h->dist) && isfinite(h->offset);
}

Test(raycast, bad_input_is_refused)
{
    struct map m;
    rooms_map(&m, 0, 0);
    const double bad[] = {NAN, INFINITY, -INFINITY};
    struct ray_hit h;
    for (int i = 0; i < 3; i++) {
        double v = bad[i];
        double args[5][5] = {{v, 2.5, 1, 0, 10}, {2.5, v, 1, 0, 10},
                             {2.5, 2.5, v, 0, 10}, {2.5, 2.5, 1, v, 10},
                             {2.5, 2.5, 1, 0, v}};
        for (int k = 0; k < 5; k++) {
            double *a = args[k];
            cr_assert_eq(ray_cast_dda(&m, NULL, a[0], a[1], a[2], a[3], a[4], &h), -1);
            cr_assert(!h.hit && hit_finite(&h));
            cr_assert_eq(ray_cast_march(&m, NULL, a[0], a[1], a[2], a[3], a[4], 0.1, &h), -1);
            cr_assert(!h.hit && hit_finite(&h));
        }
        cr_assert_eq(ray_cast_march(&m, NULL, 2.5, 2.5, 1, 0, 10, v, &h), -1);
    }
    cr_assert_eq(ray_cast_dda(&m, NULL, 2.5, 2.5, 0, 0, 10, &h), -1);
    cr_assert_eq(ray_cast_dda(&m, NULL, 2.5, 2.5, 0.0, -0.0, 10, &h), -1);
    cr_assert_eq(ray_cast_dda(&m, NULL, 2.5, 2.5, 1, 0, 0, &h), -1);
    cr_assert_eq(ray_cast_dda(&m, NULL, 2.5, 2.5, 1, 0, -1, &h), -1);
    cr_assert_eq(ray_cast_dda(NULL, NULL, 2.5, 2.5, 1, 0, 10, &h), -1);
    cr_assert_eq(ray_cast_dda(&m, NULL, 2.5, 2.5, 1, 0, 10, NULL), -1);
    cr_assert_eq(ray_cast_march(&m, NULL, 2.5, 2.5, 1, 0, 10, 0, &h), -1);
    cr_assert_eq(ray_cast_march(&m, NULL, 2.5, 2.5, 1, 0, 10, -0.1, &h), -1);
    cr_assert_eq(ray_cast_march(&m, NULL, 2.5, 2.5, 0, 0, 10, 0.1, &h), -1);
    cr_assert_eq(ray_cast((enum ray_algo)7, &m, NULL, 2.5, 2.5, 1, 0, 10, 0.1, &h), -1);
    cr_assert(!h.hit);
    /* dispatch */
    struct ray_hit a, b;
    cr_assert_eq(ray_cast(RAY_DDA, &m, NULL, 2.5, 2.25, 1, 0.3, 50, 0.1, &a), 0);
    cr_assert_eq(ray_cast_dda(&m, NULL, 2.5, 2.25, 1, 0.3, 50, &b), 0);
    cr_assert(memcmp(&a, &b, sizeof a) == 0 || (a.dist == b.dist && a.cell_x == b.cell_x));
    cr_assert_eq(ray_cast(RAY_MARCH, &m, NULL, 2.5, 2.25, 1, 0.3, 50, 0.1, &a), 0);
    cr_assert_eq(ray_cast_march(&m, NULL, 2.5, 2.25, 1, 0.3, 50, 0.1, &b), 0);
    cr_assert(a.dist == b.dist && a.cell_x == b.cell_x && a.steps == b.steps);
    map_done(&m);
}

Test(raycast, camera_in_a_wall_or_outside)
{
    struct map m;
    rooms_map(&m, 0, 0);
    struct ray_hit h;
    const struct { double x, y; int cx, cy; } cams[] = {
        {0.5, 0.25, 0, 0},       /* in the border wall */
        {12.0, 3.5, 12, 3},      /* on the face of a wall cell: inside it */
        {-5.5, 3.25, -6, 3},     /* outside the grid */
        {40.0, 1.5, 40, 1},      /* x = w: outside */
        {1e300, -1e300, INT_MAX, INT_MIN}, /* far away: saturated */
        {-0x1p-1074, 2.5, -1, 2},
    };
    for (size_t i = 0; i < sizeof cams / sizeof cams[0]; i++) {
        for (int algo = 0; algo < 2; algo++) {
            cr_assert_eq(ray_cast((enum ray_algo)algo, &m, NULL, cams[i].x, cams[i].y,
                                  -0.6, 0.8, 30, 0.1, &h), 0);
            cr_assert(h.hit && h.dist == 0 && h.cell_x == cams[i].cx &&
                          h.cell_y == cams[i].cy && h.side == SIDE_X &&
                          h.offset >= 0 && h.offset <= 1 && h.steps == 1,
                      "camera %zu algo %d: (%d,%d) dist %g", i, algo, h.cell_x,
                      h.cell_y, h.dist);
        }
    }
    cr_assert_eq(ray_cast_dda(&m, NULL, 12.0, 3.5, -1, 0, 30, &h), 0);
    cr_assert_float_eq(h.offset, 0.5, 1e-15);
    map_done(&m);
}

Test(raycast, cameras_on_grid_lines)
{
    /* Column 2 is a wall.  A camera at x = 3.0 is in cell 3; moving -x it
     * crosses x = 3 at t = 0 and hits (2, y) there; moving +x it first
     * crosses x = 4 at t = 1. */
    struct map m;
    map_new(&m, 8, 6, 0, 0);
    for (int y = 0; y < 6; y++)
        set_wall(&m, 2, y), set_wall(&m, 7, y);
    struct ray_hit h;
    cr_assert_eq(ray_cast_dda(&m, NULL, 3.0, 2.5, -1, 0, 10, &h), 0);
    cr_assert(h.hit && h.cell_x == 2 && h.cell_y == 2 && h.side == SIDE_X &&
              h.dist == 0 && h.offset == 0.5 && h.steps == 2);
    cr_assert_eq(ray_cast_dda(&m, NULL, 3.0, 2.5, -1, 0.5, 10, &h), 0);
    cr_assert(h.hit && h.cell_x == 2 && h.dist == 0 && h.offset == 0.5);
    cr_assert_eq(ray_cast_dda(&m, NULL, 3.0, 2.5, 1, 0, 10, &h), 0);
    cr_assert(h.hit && h.cell_x == 7 && h.dist == 4.0 && h.steps == 5);
    /* on a corner, moving (-1, -1): x neighbour (2, 1) is a wall, t = 0 */
    cr_assert_eq(ray_cast_dda(&m, NULL, 3.0, 2.0, -1, -1, 10, &h), 0);
    cr_assert(h.hit && h.cell_x == 2 && h.cell_y == 2 && h.side == SIDE_X &&
              h.dist == 0 && h.offset == 0);
    /* on the corner (3, 3) moving (-1, -1) with the x neighbour (2, 3)
     * open and the y neighbour (3, 2) floor: the diagonal (2, 2), t = 0 */
    map_set_floor(&m, 2, 3);
    cr_assert_eq(ray_cast_dda(&m, NULL, 3.0, 3.0, -1, -1, 10, &h), 0);
    cr_assert(h.hit && h.cell_x == 2 && h.cell_y == 2 && h.side == SIDE_X &&
              h.dist == 0 && h.offset == 1.0 && h.steps == 4,
              "(%d,%d) side %d off %g", h.cell_x, h.cell_y, (int)h.side,
              h.offset);
    /* along the grid line y = 2.0 exactly: stays in row 2, no NaN */
    cr_assert_eq(ray_cast_dda(&m, NULL, 3.0, 2.0, 1, 0, 10, &h), 0);
    cr_assert(h.hit && h.cell_x == 7 && h.cell_y == 2 && h.offset == 0);
    cr_assert_eq(ray_cast_dda(&m, NULL, 3.5, 2.0, 1, -0.0, 10, &h), 0);
    cr_assert(h.hit && h.cell_x == 7 && h.cell_y == 2 && h.dist == 3.5);
    map_done(&m);
}

Test(raycast, max_depth_is_inclusive_and_exact)
{
    struct map m;
    rooms_map(&m, 0, 0);
    struct ray_hit h;
    /* from (1.25, 1.5) east, the wall (12, 1) is entered at t = 10.75 */
    cr_assert_eq(ray_cast_dda(&m, NULL, 1.25, 1.5, 1, 0, 10.75, &h), 0);
    cr_assert(h.hit && h.cell_x == 12 && h.dist == 10.75);
    cr_assert_eq(ray_cast_dda(&m, NULL, 1.25, 1.5, 1, 0, nextafter(10.75, 0), &h), 0);
    cr_assert(!h.hit && h.dist == nextafter(10.75, 0) && h.steps == 0);
    /* a long t: direction scaled down by 2^-1000 (t ~ 2^1000) */
    cr_assert_eq(ray_cast_dda(&m, NULL, 1.25, 1.5, 0x1p-1000, 0, 0x1p1010, &h), 0);
    cr_assert(h.hit && h.cell_x == 12 && h.dist == 10.75 * 0x1p1000);
    /* subnormal direction: the t of the wall overflows double, no inf */
    cr_assert_eq(ray_cast_dda(&m, NULL, 1.25, 1.5, 0x1p-1074, 0, DBL_MAX, &h), 0);
    cr_assert(!h.hit && h.dist == DBL_MAX);
    /* a huge max_depth still stops at the map's edge */
    struct map big;
    map_new(&big, 4096, 4096, 1000000, 1000000);
    cr_assert_eq(ray_cast_dda(&big, NULL, 1000000.5, 1000000.5, 1, 0.999, 1e300, &h), 0);
    cr_assert(h.hit && h.cell_x == 1004096 && h.side == SIDE_X && hit_finite(&h));
    cr_assert(h.steps <= 4096 + 4096 + 4);
    map_done(&big);
    map_done(&m);
}

/* --- the seed's march --------------------------------------------------------- */

Test(raycast, march_finds_walls_and_overshoots_by_less_than_a_step)
{
    struct map m;
    rooms_map(&m, 0, 0);
    struct ray_hit h, d;
    /* east from (1.25, 1.5): the wall face is at t = 10.75; with step 0.1
     * the first sample inside is k = 108, t = 10.8 */
    cr_assert_eq(ray_cast_march(&m, NULL, 1.25, 1.5, 1, 0, 30, 0.1, &h), 0);
    cr_assert(h.hit && h.cell_x == 12 && h.cell_y == 1 && h.side == SIDE_X &&
              h.steps == 108);
    cr_assert_float_eq(h.dist, 10.8, 1e-12);
    cr_assert_float_eq(h.offset, 0.5, 1e-12);
    /* step 0.25: sample 43 lands exactly on the face x = 12, which belongs
     * to the wall cell: t = 10.75, no overshoot */
    cr_assert_eq(ray_cast_march(&m, NULL, 1.25, 1.5, 1, 0, 30, 0.25, &h), 0);
    cr_assert(h.hit && h.cell_x == 12 && h.dist == 10.75 && h.steps == 43);
    /* step 0.3: sample 36, t = 10.8 */
    cr_assert_eq(ray_cast_march(&m, NULL, 1.25, 1.5, 1, 0, 30, 0.3, &h), 0);
    cr_assert(h.hit && h.cell_x == 12 && h.steps == 36);
    cr_assert_float_eq(h.dist, 10.8, 1e-12);
    /* the step is Euclidean: a direction of length 2 halves t */
    cr_assert_eq(ray_cast_march(&m, NULL, 1.25, 1.5, 2, 0, 30, 0.25, &h), 0);
    cr_assert(h.hit && h.cell_x == 12 && h.dist == 5.375 && h.steps == 43);
    /* south: a y face */
    cr_assert_eq(ray_cast_march(&m, NULL, 6.5, 1.5, 0, 1, 30, 0.1, &h), 0);
    cr_assert_eq(ray_cast_dda(&m, NULL, 6.5, 1.5, 0, 1, 30, &d), 0);
    cr_assert(h.hit && h.cell_x == d.cell_x && h.cell_y == d.cell_y &&
              h.side == SIDE_Y && d.side == SIDE_Y);
    cr_assert_float_eq(h.offset, 0.5, 1e-12);

    /* Random rays: the march never reports a wall before the exact first
     * one, and when it finds the same cell it is late by less than a step. */
    uint64_t s = 0x3a7cu;
    long same = 0, n = 0;
    const double steps[] = {0.1, 0.05, 0.3};
    for (int i = 0; i < 30000; i++) {
        double px, py, rdx, rdy;
        do
            random_camera(&s, &m, &px, &py);
        while (!in_floor(&m, px, py));
        random_dir(&s, px, py, &rdx, &rdy);
        double step = steps[i % 3], len = hypot(rdx, rdy);
        ray_cast_dda(&m, NULL, px, py, rdx, rdy, 100 / len, &d);
        ray_cast_march(&m, NULL, px, py, rdx, rdy, 100 / len, step, &h);
        cr_assert(hit_finite(&h) && h.offset >= 0 && h.offset <= 1);
        cr_assert(h.hit && d.hit);
        cr_assert_geq(h.dist * len, d.dist * len - 1e-9, "march before the wall");
        n++;
        if (h.cell_x == d.cell_x && h.cell_y == d.cell_y) {
            same++;
            cr_assert_leq((h.dist - d.dist) * len, step + 1e-9);
        }
    }
    fprintf(stderr, "raycast [march]: %ld of %ld random rays hit the exact "
                    "first wall cell\n", same, n);
    cr_assert_gt(same, n * 9 / 10);
    map_done(&m);
}

/*
 *        x=4   x=5   x=6       Walls (5,4) and (4,5) touch only at K = (5,5).
 *    y=4  +-----+-----+        A ray along the diagonal x = y passes exactly
 *         | .   |#####|        through K.  The DDA's corner rule hits (5,4)
 *         |   . |#####|        there, at t = 3.5.  Every march sample on the
 *    y=5  +-----K-----+        line x = y lies in a cell (i, i), never in
 *         |#####| .   |        either wall: the march slips through the gap
 *         |#####|   . |        and reports the far wall.
 *    y=6  +-----+-----+
 */
Test(raycast, march_slips_through_a_corner_gap)
{
    struct map m;
    map_new(&m, 12, 12, 0, 0);
    for (int i = 0; i < 12; i++) {
        set_wall(&m, i, 0), set_wall(&m, i, 11);
        set_wall(&m, 0, i), set_wall(&m, 11, i);
    }
    set_wall(&m, 5, 4);
    set_wall(&m, 4, 5);
    struct ray_hit d, h;
    cr_assert_eq(ray_cast_dda(&m, NULL, 1.5, 1.5, 1, 1, 30, &d), 0);
    cr_assert(d.hit && d.cell_x == 5 && d.cell_y == 4 && d.side == SIDE_X &&
              d.dist == 3.5 && d.offset == 1.0);
    const double steps[] = {0.1, 0.05, 0.01, 0.3};
    for (int i = 0; i < 4; i++) {
        cr_assert_eq(ray_cast_march(&m, NULL, 1.5, 1.5, 1, 1, 30, steps[i], &h), 0);
        cr_assert(h.hit && h.dist > 8, "step %g: (%d,%d) at %g", steps[i],
                  h.cell_x, h.cell_y, h.dist);
    }
    /* a unit diagonal direction, as a camera would have, slips too */
    double u = sqrt(0.5);
    cr_assert_eq(ray_cast_dda(&m, NULL, 1.5, 1.5, u, u, 30, &d), 0);
    cr_assert(d.hit && d.cell_x == 5 && d.cell_y == 4);
    cr_assert_eq(ray_cast_march(&m, NULL, 1.5, 1.5, u, u, 30, 0.1, &h), 0);
    cr_assert(h.hit && h.dist > 8);
    map_done(&m);
}

Test(raycast, march_is_bounded_for_tiny_and_huge_steps)
{
    struct map m;
    rooms_map(&m, 0, 0);
    struct ray_hit h;
    clock_t t0 = clock();
    /* 10.75 / 1e-12 samples would be 1e13: the cap (1e8) stops it, no hit */
    cr_assert_eq(ray_cast_march(&m, NULL, 1.25, 1.5, 1, 0, 30, 1e-12, &h), 0);
    cr_assert(!h.hit && h.dist == 30);
    double secs = (double)(clock() - t0) / CLOCKS_PER_SEC;
    fprintf(stderr, "raycast [march cap]: a capped march (1e8 samples) took "
                    "%.2f s\n", secs);
    /* a step past the map: the first sample is outside, a wall */
    cr_assert_eq(ray_cast_march(&m, NULL, 1.25, 1.5, 1, 0, DBL_MAX, 1e300, &h), 0);
    cr_assert(h.hit && h.cell_x == INT_MAX && h.cell_y == 1 && h.dist == 1e300);
    /* a step longer than max_depth: nothing sampled, no hit */
    cr_assert_eq(ray_cast_march(&m, NULL, 1.25, 1.5, 1, 0, 5, 6, &h), 0);
    cr_assert(!h.hit && h.dist == 5);
    /* subnormal direction: t of the first sample overflows, no hit, no inf */
    cr_assert_eq(ray_cast_march(&m, NULL, 1.25, 1.5, 0x1p-1074, 0, DBL_MAX, 0.1, &h), 0);
    cr_assert(!h.hit && h.dist == DBL_MAX);
    map_done(&m);
}

/* --- doors ------------------------------------------------------------------ */

/* Whether the floor cell (cx, cy) could be a door: walls on two opposite
 * sides. */
static bool door_site(const struct map *m, long cx, long cy)
{
    return map_get(m, cx, cy) == MAP_FLOOR &&
           ((wall_at(m, cx - 1, cy) && wall_at(m, cx + 1, cy)) ||
            (wall_at(m, cx, cy - 1) && wall_at(m, cx, cy + 1)));
}

/* Make a fraction `frac` of m's door sites doors (seeded) and number them.
 * (A door is not a wall, so making one never spoils another site.) */
static void add_doors(struct map *m, double frac, uint64_t seed)
{
    for (long y = 0; y < m->h; y++)
        for (long x = 0; x < m->w; x++)
            if (door_site(m, m->x0 + x, m->y0 + y) && rng_unit(&seed) < frac)
                m->cells[y * m->w + x] = MAP_DOOR;
    count_floor(m);
    cr_assert_eq(map_index_doors(m, NULL, NULL), 0);
}

/* The door table for m's doors, closed. */
static struct door *doors_new(const struct map *m)
{
    struct door *d = calloc((size_t)m->door_count + 1, sizeof *d);
    cr_assert_not_null(d);
    return d;
}

/* Random positions: closed, open, half, one step either end, any. */
static void random_positions(struct door *d, int n, uint64_t *s)
{
    for (int i = 0; i < n; i++) {
        switch (rng_splitmix64(s) % 8) {
        case 0: d[i].pos = 0; break;
        case 1: d[i].pos = DOOR_STEPS; break;
        case 2: d[i].pos = DOOR_STEPS / 2; break;
        case 3: d[i].pos = 1; break;
        case 4: d[i].pos = DOOR_STEPS - 1; break;
        default: d[i].pos = (int)rng_range(s, 0, DOOR_STEPS); break;
        }
    }
}

/* The door cell of number i, in map coordinates. */
static void door_cell(const struct map *m, int i, long *cx, long *cy)
{
    *cx = m->x0 + (long)(m->doors[i] % (uint32_t)m->w);
    *cy = m->y0 + (long)(m->doors[i] / (uint32_t)m->w);
}

Test(raycast_doors, random_rooms_with_doors)
{
    struct checker c;
    checker_init(&c, "doors: random, 40x28 rooms with doors at 0, -20, 1e5, "
                     "1e6");
    static const int origin[][2] = {
        {0, 0}, {-20, -7}, {100000, 100000}, {1000000, 1000000}};
    uint64_t s = 0xd0025u;
    for (int o = 0; o < 4; o++) {
        struct map m;
        rooms_map(&m, origin[o][0], origin[o][1]);
        add_doors(&m, 0.8, 0xd00u + (uint64_t)o);
        cr_assert_gt(m.door_count, 15, "%d doors", m.door_count);
        struct door *d = doors_new(&m);
        c.doors = d;
        for (int batch = 0; batch < 5; batch++) {
            random_positions(d, m.door_count, &s);
            random_rays(&c, &m, 25000, 0x5eed0d00u + (uint64_t)(o * 8 + batch),
                        200);
        }
        free(d);
        map_done(&m);
    }
    long doors = c.door_hits, jambs = c.jamb_hits, hits = c.hits;
    checker_done(&c);
    cr_assert_gt(doors, hits / 100, "the rays do meet doors");
    cr_assert_gt(jambs, 1000, "and jambs");
}

Test(raycast_doors, random_maps_with_doors)
{
    struct checker c;
    checker_init(&c, "doors: random, 64x48 maps with 35% walls and doors");
    static const int origin[][2] = {{0, 0}, {-30, -30}, {100000, 0},
                                    {0, 100000}, {1000000, 1000000},
                                    {-1000000, 1000000}};
    uint64_t s = 0xd0026u;
    for (int o = 0; o < 6; o++) {
        struct map m;
        random_map(&m, 64, 48, origin[o][0], origin[o][1], 0.35,
                   0xabd000u + (uint64_t)o);
        add_doors(&m, 0.7, 0xd01u + (uint64_t)o);
        cr_assert_gt(m.door_count, 200, "%d doors", m.door_count);
        struct door *d = doors_new(&m);
        c.doors = d;
        for (int batch = 0; batch < 3; batch++) {
            random_positions(d, m.door_count, &s);
            random_rays(&c, &m, 20000, 0x5eed0e00u + (uint64_t)(o * 8 + batch),
                        200);
        }
        free(d);
        map_done(&m);
    }
    checker_done(&c);
}

/* The three points of a door's plane where a decision flips: the end at
 * the cell's first face (u = 0), the leading edge of the closed part
 * (u = f) and its end in the wall (u = 1), in map coordinates. */
static void door_points(const struct map *m, const struct door *d, int i,
                        double pt[3][2])
{
    long cx, cy;
    door_cell(m, i, &cx, &cy);
    double f = door_fraction(d[i].pos);
    const double u[3] = {0, f, 1};
    bool we = map_door_we(m, cx, cy);
    for (int k = 0; k < 3; k++) {
        pt[k][0] = we ? (double)cx + u[k] : (double)cx + 0.5;
        pt[k][1] = we ? (double)cy + 0.5 : (double)cy + u[k];
    }
}

/*
 * Rays aimed exactly at those points (from dyadic cameras, so that the
 * direction point - camera is exact and the ray gets there at t = 1) and
 * one ulp either side of each component.  Exactly at the leading edge or
 * the far end, a ray that crosses the plane there must stop by t = 1: the
 * closed part includes both ends (a fully open door leaves the wall's face
 * at the far end).  Everything is also checked against the reference.
 */
Test(raycast_doors, rays_at_door_edges_and_ulps)
{
    struct checker c;
    checker_init(&c, "doors: rays at door edges, exactly and +-1 ulp");
    static const int origin[][2] = {{0, 0}, {100000, 100000},
                                    {1000000, 1000000}};
    uint64_t s = 0xed9e5u;
    long exact = 0, leaks = 0, edge_hits = 0;
    for (int o = 0; o < 3; o++) {
        struct map m;
        rooms_map(&m, origin[o][0], origin[o][1]);
        add_doors(&m, 0.6, 0xd02u + (uint64_t)o);
        struct door *d = doors_new(&m);
        c.doors = d;
        for (int batch = 0; batch < 3; batch++) {
            random_positions(d, m.door_count, &s);
            for (int i = 0; i < m.door_count; i++) {
                double pt[3][2];
                door_points(&m, d, i, pt);
                long cx, cy;
                door_cell(&m, i, &cx, &cy);
                bool we = map_door_we(&m, cx, cy);
                for (int k = 0; k < 3; k++)
                    for (int j = 0; j < 12; j++) {
                        double px, py;
                        do { /* mostly up or down the passage */
                            double du = (double)rng_range(&s, -2, 2);
                            double dv = (double)rng_range(&s, -4, 4);
                            px = (double)cx + (we ? du : dv);
                            py = (double)cy + (we ? dv : du);
                            if (j % 3 != 2) { /* dyadic: exact aim */
                                px += (double)rng_range(&s, 0, 15) / 16;
                                py += (double)rng_range(&s, 0, 15) / 16;
                            } else {
                                px += rng_unit(&s);
                                py += rng_unit(&s);
                            }
                        } while (wall_at(&m, (long)floor(px),
                                         (long)floor(py)) ||
                                 (px == pt[k][0] && py == pt[k][1]));
                        double rdx = pt[k][0] - px, rdy = pt[k][1] - py;
                        for (int jx = -1; jx <= 1; jx++)
                            for (int jy = -1; jy <= 1; jy++) {
                                double dx = jx ? nextafter(rdx, jx * INFINITY)
                                               : rdx;
                                double dy = jy ? nextafter(rdy, jy * INFINITY)
                                               : rdy;
                                check(&c, &m, px, py, dx, dy, 30);
                            }
                        /* exactly at u = f or u = 1, not along the plane */
                        bool along = we ? rdy == 0 : rdx == 0;
                        if (j % 3 == 2 || k == 0 || along)
                            continue;
                        struct ray_hit h;
                        ray_cast_dda(&m, d, px, py, rdx, rdy, 30, &h);
                        exact++;
                        if (!h.hit || h.dist > 1)
                            leaks++;
                        edge_hits += h.door && h.cell_x == cx &&
                                     h.cell_y == cy && h.dist == 1;
                    }
            }
        }
        free(d);
        map_done(&m);
    }
    fprintf(stderr, "raycast [door edges]: %ld rays exactly at a door's "
                    "leading edge or far end, %ld hit that door there, %ld "
                    "got past it\n",
            exact, edge_hits, leaks);
    cr_expect_eq(leaks, 0);
    cr_expect_gt(edge_hits, exact / 8);
    checker_done(&c);
}

/* Cameras standing in door cells: anywhere, on the plane (in the closed or
 * the open part, at the leading edge), on the jamb faces and corners. */
Test(raycast_doors, cameras_in_door_cells)
{
    struct checker c;
    checker_init(&c, "doors: cameras in door cells, on planes and jambs");
    static const int origin[][2] = {{0, 0}, {1000000, 1000000}};
    uint64_t s = 0xca3e7u;
    for (int o = 0; o < 2; o++) {
        struct map m;
        random_map(&m, 64, 48, origin[o][0], origin[o][1], 0.35,
                   0xabd100u + (uint64_t)o);
        add_doors(&m, 0.7, 0xd03u + (uint64_t)o);
        struct door *d = doors_new(&m);
        c.doors = d;
        for (int batch = 0; batch < 4; batch++) {
            random_positions(d, m.door_count, &s);
            for (int i = 0; i < m.door_count; i++) {
                long cx, cy;
                door_cell(&m, i, &cx, &cy);
                bool we = map_door_we(&m, cx, cy);
                double f = door_fraction(d[i].pos);
                /* (u along the door, v across it), cell-relative */
                double cam[8][2] = {
                    {0.5, 0.5},               /* on the plane */
                    {rng_unit(&s), 0.5},      /* on the plane, anywhere */
                    {f, 0.5},                 /* at the leading edge */
                    {0, rng_unit(&s)},        /* on the first jamb face */
                    {rng_unit(&s), rng_unit(&s)},
                    {0, 0},                   /* a corner */
                    {nextafter(1.0, 0), nextafter(0.5, 1)},
                    {(double)rng_range(&s, 0, 15) / 16,
                     (double)rng_range(&s, 0, 15) / 16},
                };
                for (int k = 0; k < 8; k++) {
                    if (cam[k][0] >= 1)
                        cam[k][0] = nextafter(1.0, 0);
                    double px = (double)cx + (we ? cam[k][0] : cam[k][1]);
                    double py = (double)cy + (we ? cam[k][1] : cam[k][0]);
                    for (int j = 0; j < 6; j++) {
                        double rdx, rdy;
                        random_dir(&s, px, py, &rdx, &rdy);
                        check(&c, &m, px, py, rdx, rdy,
                              random_depth(&s, rdx, rdy, 100));
                    }
                    /* along the plane and across it, both ways */
                    check(&c, &m, px, py, 1, 0, 20);
                    check(&c, &m, px, py, -1, 0, 20);
                    check(&c, &m, px, py, 0, 1, 20);
                    check(&c, &m, px, py, 0, -1, 20);
                }
            }
        }
        free(d);
        map_done(&m);
    }
    checker_done(&c);
}

/*
 * The worked example of docs/raycasting.md: a door between walls west and
 * east at (3, 2), half open (its closed part is x in [3.5, 4] on y = 2.5).
 *
 *          x=2   x=3   x=4
 *     y=1   +-----+-----+-----+
 *           |     |  ^  |     |      A (3.25, 3.5) looking north passes
 *     y=2   +-----+--|--+-----+      through the open half and hits the
 *           |#####|  | ====|##|      wall (3, 0) at t = 2.5; B (3.75, 3.5)
 *           |#####|  A  B  |##|      hits the door at t = 1, offset 0.25;
 *     y=3   +-----+-----+-----+      A looking north-east meets the jamb
 *
 * (not to scale: A and B stand in the cell below the door)
 */
Test(raycast_doors, worked_example)
{
    static const char *const rows[5] = {"########", "#......#", "###D####",
                                        "#......#", "########"};
    struct map m;
    map_new(&m, 8, 5, 0, 0);
    for (int y = 0; y < 5; y++)
        for (int x = 0; x < 8; x++)
            m.cells[y * 8 + x] = rows[y][x] == '#'   ? MAP_WALL
                                 : rows[y][x] == 'D' ? MAP_DOOR
                                                     : MAP_FLOOR;
    cr_assert_eq(map_index_doors(&m, NULL, NULL), 0);
    struct door d[1] = {{.pos = DOOR_STEPS / 2}};
    struct ray_hit h;
    /* A, north: through the open half */
    cr_assert_eq(ray_cast_dda(&m, d, 3.25, 3.5, 0, -1, 20, &h), 0);
    cr_assert(h.hit && !h.door && !h.jamb && h.cell_x == 3 && h.cell_y == 0 &&
              h.side == SIDE_Y && h.dist == 2.5 && h.offset == 0.25);
    /* B, north: the door, its texture shifted with it */
    cr_assert_eq(ray_cast_dda(&m, d, 3.75, 3.5, 0, -1, 20, &h), 0);
    cr_assert(h.hit && h.door && !h.jamb && h.cell_x == 3 && h.cell_y == 2 &&
              h.side == SIDE_Y && h.dist == 1 && h.offset == 0.25,
              "door %d (%d,%d) dist %g offset %g", h.door, h.cell_x,
              h.cell_y, h.dist, h.offset);
    /* closed (NULL): B's ray and A's both hit it */
    cr_assert_eq(ray_cast_dda(&m, NULL, 3.25, 3.5, 0, -1, 20, &h), 0);
    cr_assert(h.door && h.dist == 1 && h.offset == 0.25);
    /* max_depth just short of the door: no hit; at it: the door */
    cr_assert_eq(ray_cast_dda(&m, d, 3.75, 3.5, 0, -1, nextafter(1, 0), &h),
                 0);
    cr_assert(!h.hit && !h.door);
    cr_assert_eq(ray_cast_dda(&m, d, 3.75, 3.5, 0, -1, 1, &h), 0);
    cr_assert(h.hit && h.door);
    /* A, north-east: into the door cell at (3.75, 3), out through the face
     * x = 4 of the wall (4, 2) at t = 0.75, before the plane: a jamb */
    cr_assert_eq(ray_cast_dda(&m, d, 3.25, 3.5, 1, -1, 20, &h), 0);
    cr_assert(h.hit && h.jamb && !h.door && h.cell_x == 4 && h.cell_y == 2 &&
              h.side == SIDE_X && h.dist == 0.75 && h.offset == 0.75);
    /* exactly at the leading edge (3.5, 2.5): the door, offset 0 */
    cr_assert_eq(ray_cast_dda(&m, d, 3.25, 3.5, 0.25, -1, 20, &h), 0);
    cr_assert(h.hit && h.door && h.dist == 1 && h.offset == 0);
    /* a hair west of it: through, and on to the wall (4, 0)... or (3, 0) */
    cr_assert_eq(ray_cast_dda(&m, d, 3.25, 3.5, nextafter(0.25, 0), -1, 20,
                              &h), 0);
    cr_assert(h.hit && !h.door && h.cell_y == 0);
    /* a camera on the plane in the closed part hits it at t = 0, unless it
     * looks along it: then the jamb (4, 2) */
    cr_assert_eq(ray_cast_dda(&m, d, 3.75, 2.5, 0.3, 1, 20, &h), 0);
    cr_assert(h.hit && h.door && h.dist == 0 && h.offset == 0.25);
    cr_assert_eq(ray_cast_dda(&m, d, 3.75, 2.5, 1, 0, 20, &h), 0);
    cr_assert(h.hit && h.jamb && h.cell_x == 4 && h.dist == 0.25);
    /* fully open: nothing left, A north-east still meets the jamb */
    d[0].pos = DOOR_STEPS;
    cr_assert_eq(ray_cast_dda(&m, d, 3.75, 3.5, 0, -1, 20, &h), 0);
    cr_assert(h.hit && !h.door && h.cell_y == 0 && h.dist == 2.5);
    cr_assert_eq(ray_cast_dda(&m, d, 3.25, 3.5, 1, -1, 20, &h), 0);
    cr_assert(h.jamb && h.cell_x == 4 && h.dist == 0.75);
    /* the march: a door cell whose door is not fully open is a hit */
    cr_assert_eq(ray_cast_march(&m, d, 3.25, 3.5, 0, -1, 20, 0.1, &h), 0);
    cr_assert(h.hit && !h.door && h.cell_y == 0);
    d[0].pos = DOOR_STEPS - 1;
    cr_assert_eq(ray_cast_march(&m, d, 3.25, 3.5, 0, -1, 20, 0.1, &h), 0);
    cr_assert(h.hit && h.door && h.cell_x == 3 && h.cell_y == 2);
    map_done(&m);
}

/* NULL doors are closed doors; open doors are floor (but for the jamb
 * flag): the same answers, bit for bit. */
Test(raycast_doors, null_is_closed_and_open_is_floor)
{
    struct map m, f;
    random_map(&m, 64, 48, 0, 0, 0.35, 0xabd200u);
    add_doors(&m, 0.7, 0xd04u);
    map_new(&f, 64, 48, 0, 0);
    for (size_t i = 0; i < 64 * 48; i++)
        f.cells[i] = m.cells[i] == MAP_DOOR ? MAP_FLOOR : m.cells[i];
    struct door *closed = doors_new(&m), *open = doors_new(&m);
    for (int i = 0; i < m.door_count; i++)
        open[i].pos = DOOR_STEPS;
    uint64_t s = 0x0e11u;
    long n = 0, doors_hit = 0, jambs = 0;
    for (int i = 0; i < 100000; i++) {
        double px, py, rdx, rdy;
        random_camera(&s, &m, &px, &py);
        random_dir(&s, px, py, &rdx, &rdy);
        double md = random_depth(&s, rdx, rdy, 200);
        struct ray_hit a, b;
        ray_cast_dda(&m, NULL, px, py, rdx, rdy, md, &a);
        ray_cast_dda(&m, closed, px, py, rdx, rdy, md, &b);
        cr_assert(a.hit == b.hit && a.cell_x == b.cell_x &&
                  a.cell_y == b.cell_y && a.side == b.side &&
                  a.dist == b.dist && a.offset == b.offset &&
                  a.door == b.door && a.jamb == b.jamb);
        doors_hit += a.door;
        ray_cast_dda(&m, open, px, py, rdx, rdy, md, &a);
        ray_cast_dda(&f, NULL, px, py, rdx, rdy, md, &b);
        cr_assert(a.hit == b.hit && a.cell_x == b.cell_x &&
                      a.cell_y == b.cell_y && a.side == b.side &&
                      a.dist == b.dist && a.offset == b.offset && !a.door &&
                      !b.jamb,
                  "ray %d", i);
        jambs += a.jamb;
        n++;
    }
    fprintf(stderr, "raycast [doors NULL/closed, open/floor]: %ld rays, "
                    "%ld on closed doors, %ld on jambs of open ones: "
                    "identical\n",
            n, doors_hit, jambs);
    cr_assert_gt(doors_hit, 1000);
    cr_assert_gt(jambs, 1000);
    free(closed);
    free(open);
    map_done(&f);
    map_done(&m);
}

/* --- the step filter against the unfiltered DDA ---------------------------- */

/*
 * ray_cast_dda() decides its steps by a running sum and asks the full
 * orientation test only near ties (engine/raycast.c, "The step filter");
 * ray_cast_dda_unfiltered() asks it at every step, as the engine did before.
 * The two must give the same answers bit for bit: return value, hit, cell,
 * side, the bits of dist and offset, steps, door and jamb.  (The answers
 * themselves are checked against the exact reference by every test above.)
 */
struct twin {
    const char *what;
    const struct door *doors;
    long rays, hits, corner_rays, fails;
};

static bool same_hit(int ra, const struct ray_hit *a, int rb,
                     const struct ray_hit *b)
{
    uint64_t da, db, oa, ob;
    memcpy(&da, &a->dist, sizeof da);
    memcpy(&db, &b->dist, sizeof db);
    memcpy(&oa, &a->offset, sizeof oa);
    memcpy(&ob, &b->offset, sizeof ob);
    return ra == rb && a->hit == b->hit && a->cell_x == b->cell_x &&
           a->cell_y == b->cell_y && a->side == b->side && da == db &&
           oa == ob && a->steps == b->steps && a->door == b->door &&
           a->jamb == b->jamb;
}

static void twin_check(struct twin *t, const struct map *m, double px,
                       double py, double rdx, double rdy, double md)
{
    struct ray_hit a, b;
    memset(&a, 0x55, sizeof a);
    memset(&b, 0xaa, sizeof b);
    int ra = ray_cast_dda(m, t->doors, px, py, rdx, rdy, md, &a);
    int rb = ray_cast_dda_unfiltered(m, t->doors, px, py, rdx, rdy, md, &b);
    t->rays++;
    t->hits += a.hit;
    if (!same_hit(ra, &a, rb, &b) && ++t->fails <= 8) {
        fprintf(stderr,
                "FILTER MISMATCH [%s] map %dx%d at (%d,%d): p=(%a, %a) "
                "r=(%a, %a) max_depth=%a\n",
                t->what, m->w, m->h, m->x0, m->y0, px, py, rdx, rdy, md);
        print_hit("filtered  ", ra, &a);
        print_hit("unfiltered", rb, &b);
    }
}

static void twin_done(struct twin *t)
{
    fprintf(stderr,
            "raycast [filter = unfiltered, %s]: %ld rays (%ld hits, %ld "
            "aimed at corners), %ld different\n",
            t->what, t->rays, t->hits, t->corner_rays, t->fails);
    cr_assert_eq(t->fails, 0, "[%s] %ld of %ld rays differ", t->what,
                 t->fails, t->rays);
}

/* Random rays (random_camera, random_dir, random_depth), then, from a few
 * cameras per cell sampled, the adversarial directions: axis-parallel and
 * +-1 ulp, tiny components, exactly through every grid corner within 6
 * cells and 1 and 4 ulps either side of it, and scaled by 2^-1060 (subnormal)
 * and 2^1010 (past the filter's range). */
static void twin_rays(struct twin *t, const struct map *m, long n_random,
                      int n_cells, uint64_t seed, double far)
{
    for (long i = 0; i < n_random; i++) {
        double px, py, rdx, rdy;
        random_camera(&seed, m, &px, &py);
        random_dir(&seed, px, py, &rdx, &rdy);
        twin_check(t, m, px, py, rdx, rdy, random_depth(&seed, rdx, rdy, far));
    }
    static const double scale[] = {1, 0x1p-1060, 0x1p-600, 0x1p600,
                                   0x1p1010};
    for (int cell = 0; cell < n_cells; cell++) {
        long cx = m->x0 + rng_range(&seed, 0, m->w - 1);
        long cy = m->y0 + rng_range(&seed, 0, m->h - 1);
        double cam[8][2];
        int nc = cameras_around(&seed, cx, cy, cam);
        for (int k = 0; k < nc; k++) {
            double x = cam[k][0], y = cam[k][1];
            for (int sgn = -1; sgn <= 1; sgn += 2)
                for (int j = 0; j < NTINY; j++) {
                    double v = sgn, w = nextafter(v, 0);
                    twin_check(t, m, x, y, v, TINY[j], far);
                    twin_check(t, m, x, y, TINY[j], v, far);
                    twin_check(t, m, x, y, w, sgn + TINY[j], far);
                    twin_check(t, m, x, y, -w, sgn + TINY[j], 20);
                }
            for (long X = (long)floor(x) - 6; X <= (long)floor(x) + 7; X++)
                for (long Y = (long)floor(y) - 6; Y <= (long)floor(y) + 7;
                     Y++) {
                    double rx = (double)X - x, ry = (double)Y - y;
                    if (rx == 0 && ry == 0)
                        continue;
                    t->corner_rays++;
                    const double dx[5] = {rx, nextafter(rx, -INFINITY),
                                          nextafter(rx, INFINITY), rx, rx};
                    const double dy[5] = {ry, ry, ry,
                                          nextafter(ry, -INFINITY),
                                          nextafter(ry, INFINITY)};
                    for (int e = 0; e < 5; e++)
                        for (int sc = 0; sc < 5; sc++) {
                            double md = far / scale[sc];
                            if (!isfinite(md))
                                md = DBL_MAX;
                            twin_check(t, m, x, y, dx[e] * scale[sc],
                                       dy[e] * scale[sc], md);
                        }
                    double r4x = rx, r4y = ry;
                    for (int u = 0; u < 4; u++) {
                        r4x = nextafter(r4x, INFINITY);
                        r4y = nextafter(r4y, -INFINITY);
                    }
                    twin_check(t, m, x, y, r4x, ry, far);
                    twin_check(t, m, x, y, rx, r4y, far);
                }
        }
    }
}

/* Rays across a nearly empty 4096x4096 map aimed exactly at grid corners
 * thousands of cells away, and a few ulps of the direction either side: the
 * running sum has taken thousands of steps when it meets that corner's
 * near-tie. */
static void twin_long_rays(struct twin *t, const struct map *m, int n,
                           uint64_t seed)
{
    for (int i = 0; i < n; i++) {
        double px = m->x0 + 1 + (double)rng_range(&seed, 0, 40) +
                    (i % 2 ? rng_unit(&seed) : 0.5);
        double py = m->y0 + 1 + (double)rng_range(&seed, 0, m->h - 3) +
                    (i % 3 ? rng_unit(&seed) : 0);
        long X = m->x0 + m->w - 1 - rng_range(&seed, 0, 1000);
        long Y = m->y0 + 1 + rng_range(&seed, 0, m->h - 2);
        double rx = (double)X - px, ry = (double)Y - py;
        for (int k = -8; k <= 8; k++) {
            double dx = rx, dy = ry;
            for (int u = 0; u < (k < 0 ? -k : k); u++)
                dy = nextafter(dy, k < 0 ? -INFINITY : INFINITY);
            t->corner_rays += k == 0;
            twin_check(t, m, px, py, dx, dy, 1e9);
            twin_check(t, m, px, py, -dx, -dy, 1e9);
            twin_check(t, m, px, py, dx * 0x1p-30, dy * 0x1p-30, 1e18);
        }
    }
}

Test(raycast_filter, rooms_random_maps_and_far_origins)
{
    struct twin t = {.what = "rooms and random maps at 0, -20, 1e5, 1e6"};
    static const int origin[][2] = {{0, 0},
                                    {-20, -7},
                                    {100000, 100000},
                                    {1000000, 1000000},
                                    {-1000000, 3}};
    for (int o = 0; o < 5; o++) {
        struct map m;
        rooms_map(&m, origin[o][0], origin[o][1]);
        twin_rays(&t, &m, 60000, 24, 0xf11e0000u + (uint64_t)o, 200);
        map_done(&m);
        random_map(&m, 64, 48, origin[o][0], origin[o][1], 0.3,
                   0xf11e0100u + (uint64_t)o);
        twin_rays(&t, &m, 40000, 12, 0xf11e0200u + (uint64_t)o, 200);
        map_done(&m);
    }
    twin_done(&t);
}

Test(raycast_filter, doors)
{
    struct twin t = {.what = "rooms and random maps with doors"};
    static const int origin[][2] = {{0, 0}, {100000, 100000},
                                    {1000000, 1000000}};
    uint64_t s = 0xf11ed00u;
    for (int o = 0; o < 3; o++) {
        struct map m;
        rooms_map(&m, origin[o][0], origin[o][1]);
        add_doors(&m, 0.8, 0xf11u + (uint64_t)o);
        struct door *d = doors_new(&m);
        t.doors = d;
        for (int batch = 0; batch < 4; batch++) {
            random_positions(d, m.door_count, &s);
            twin_rays(&t, &m, 25000, 6, 0xf11e0300u + (uint64_t)(o * 8 + batch),
                      200);
        }
        /* cameras in door cells */
        for (int i = 0; i < m.door_count; i++) {
            long cx, cy;
            door_cell(&m, i, &cx, &cy);
            double cam[8][2];
            int nc = cameras_around(&s, cx, cy, cam);
            for (int k = 0; k < nc; k++)
                for (int j = 0; j < 200; j++) {
                    double rdx, rdy;
                    random_dir(&s, cam[k][0], cam[k][1], &rdx, &rdy);
                    twin_check(&t, &m, cam[k][0], cam[k][1], rdx, rdy,
                               random_depth(&s, rdx, rdy, 200));
                }
        }
        free(d);
        t.doors = NULL;
        map_done(&m);
        random_map(&m, 64, 48, origin[o][0], origin[o][1], 0.35,
                   0xf11e0400u + (uint64_t)o);
        add_doors(&m, 0.7, 0xf12u + (uint64_t)o);
        d = doors_new(&m);
        t.doors = d;
        for (int batch = 0; batch < 3; batch++) {
            random_positions(d, m.door_count, &s);
            twin_rays(&t, &m, 20000, 4, 0xf11e0500u + (uint64_t)(o * 8 + batch),
                      200);
        }
        free(d);
        t.doors = NULL;
        map_done(&m);
    }
    twin_done(&t);
}

Test(raycast_filter, long_rays_on_4096_maps)
{
    struct twin t = {.what = "4096x4096, long rays, corners far away"};
    struct map m;
    random_map(&m, 4096, 4096, 0, 0, 0.0002, 0xf11e0600u);
    twin_long_rays(&t, &m, 400, 0xf11e0700u);
    twin_rays(&t, &m, 20000, 2, 0xf11e0800u, 8192);
    map_done(&m);
    random_map(&m, 4096, 4096, 1000000, 100000, 0.0002, 0xf11e0900u);
    twin_long_rays(&t, &m, 300, 0xf11e0a00u);
    map_done(&m);
    random_map(&m, 4096, 4096, 0, 0, 0.2, 0xf11e0b00u);
    twin_rays(&t, &m, 40000, 4, 0xf11e0c00u, 100);
    map_done(&m);
    twin_done(&t);
}

/* The maps that ship (maps/, run from the repository root as make does)
 * and the integration tests' room, with their doors at random positions. */
Test(raycast_filter, shipped_maps)
{
    static const char *const files[] = {
        "maps/default.map", "maps/arena.map", "maps/big.map",
        "maps/maze.map",    "maps/small.map", "tests/integration/maps/room.map"};
    struct twin t = {.what = "maps/*.map and room.map"};
    uint64_t s = 0xf11e0d00u;
    for (size_t f = 0; f < sizeof files / sizeof files[0]; f++) {
        struct map m;
        char err[256];
        cr_assert_eq(map_load(&m, files[f], err, sizeof err), 0, "%s: %s",
                     files[f], err);
        struct door *d = doors_new(&m);
        random_positions(d, m.door_count, &s);
        t.doors = f % 2 ? d : NULL;
        twin_rays(&t, &m, 40000, 16, 0xf11e0e00u + (uint64_t)f, 200);
        free(d);
        t.doors = NULL;
        map_free(&m);
    }
    twin_done(&t);
}

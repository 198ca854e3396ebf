/*
 * rays.c - `w3d-bench rays`: run time against error of the ray casters.
 *
 * Every caster casts the same seeded set of rays on four maps, and every
 * answer is compared with the exact reference of tests/lib/ref_ray (long
 * double with exact GMP rationals for near-ties; it shares no code with the
 * engine's casters).  The casters:
 *
 *   march S        the seed's fixed-step march (engine ray_cast_march) at
 *                  steps 1 .. 0.001; 0.1 is the seed's
 *   march 0.1+bis  the march, then its last step bisected to 1e-9
 *                  (bench/casters.c)
 *   DDA float      the textbook DDA in single precision (bench/casters.c)
 *   DDA double     the engine's exact DDA (ray_cast_dda), what w3d uses
 *
 * The maps: the built-in map, a random 1024x1024 map (10% walls), and the
 * built-in map moved to far coordinates (map origin x0 = y0 = 1e5 and 1e6,
 * camera positions moved with it, so the geometry is the same and only the
 * floating-point magnitudes change).
 *
 * The rays are the screen columns of a 120x40 view (60 degree FOV, the
 * renderer's planar camera and max depth 16) from POSES seeded random
 * poses on floor cells, so that "wrong columns" means exactly that: a
 * column of a 120x40 frame whose wall rows (render_wall_rows()) differ from
 * those of the exact distance.  Distances are the ray parameter t, which for
 * these rays is the perpendicular distance in map units; the error of each
 * is computed against the exact rational t of the true hit.
 *
 * Corner gaps: a wall that touches another wall only at a corner (the two
 * other cells at that corner are floor).  A ray "leaks" when its exact hit
 * is such a wall but the caster reports a cell farther along the ray that is
 * neither that wall nor its diagonal partner (or no hit at all).  Counted
 * over the camera rays whose exact hit is a corner-gap wall plus a set of
 * rays aimed exactly at corner gaps (and one ulp off), from cameras within
 * 8 cells.
 *
 * Timing: CPU ns per ray over the camera rays, median of `reps` repetitions;
 * in each repetition the rays are cast in chunks of 3840, every caster on
 * each chunk in turn, so that noise hits all of them alike.  The march at 0.001 takes up to 16000 samples a
 * ray: it is timed and scored on every SLOW_STRIDE-th ray only (the table
 * says how many rays each row used).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../tests/lib/ref_ray.h"
#include "bench.h"
#include "casters.h"
#include "w3d/map.h"
#include "w3d/raycast.h"
#include "w3d/render.h"

enum {
    VIEW_W = 120,        /* the screen the rays are the columns of */
    VIEW_H = 40,
    POSES_FULL = 256,    /* camera poses per map (x VIEW_W rays) */
    POSES_SMOKE = 4,
    AIMED_FULL = 2000,   /* rays aimed at corner gaps per map, about */
    AIMED_SMOKE = 60,
    REPS_FULL = 7,
    CHUNK_RAYS = 32 * 120, /* rays timed in one go, see timed_rep() */
    RANDOM_SIDE = 1024,  /* the random map */
    SLOW_STRIDE = 4,     /* the slowest march uses every 4th ray */
    AIM_RADIUS = 8       /* cameras this many cells from the aimed corner */
};
static const double random_walls = 0.10; /* share of wall cells */
static const double bisect_tol = 1e-9;   /* Euclidean length of the last
                                          * bisected interval */

enum kind { K_MARCH, K_BISECT, K_FLOAT, K_DDA };

struct algo {
    const char *name;
    enum kind kind;
    double step;
    int stride;
};

static const struct algo algos[] = {
    {"march 1", K_MARCH, 1, 1},
    {"march 0.5", K_MARCH, 0.5, 1},
    {"march 0.25", K_MARCH, 0.25, 1},
    {"march 0.1 (seed)", K_MARCH, 0.1, 1},
    {"march 0.05", K_MARCH, 0.05, 1},
    {"march 0.02", K_MARCH, 0.02, 1},
    {"march 0.01", K_MARCH, 0.01, 1},
    {"march 0.001", K_MARCH, 0.001, SLOW_STRIDE},
    {"march 0.1 + bisection", K_BISECT, 0.1, 1},
    {"DDA float", K_FLOAT, 0, 1},
    {"DDA double (engine)", K_DDA, 0, 1},
};
enum {
    NALGO = sizeof algos / sizeof algos[0],
    SEED_ALGO = 3,   /* march 0.1 */
    FINEST_ALGO = 7, /* march 0.001 */
    DDA_ALGO = 10
};

/* What one caster scored on one map. */
struct score {
    long rays;           /* camera rays it cast (after the stride) */
    double ns[BENCH_REPS_MAX];
    double ns_median;
    double steps;        /* mean cells or samples per ray */
    double mean_err, max_err;
    long wrong_cells, wrong_cols;
    long corner_rays, leaks;
};

/* The rays of one map: the camera rays [0, n_cam) then the aimed ones. */
struct rayset {
    long n, n_cam, cap;
    double *px, *py, *dx, *dy, *md;
    struct ray_hit *ref;   /* the exact answers */
    int *top, *bottom;     /* exact wall rows (camera rays) */
};

/* ---------------------------------------------------------------------------
 * Maps.
 */

static int random_map(struct map *m, int side, uint64_t seed)
{
    *m = (struct map){.w = side, .h = side};
    m->cells = malloc((size_t)side * (size_t)side);
    if (!m->cells)
        return -1;
    for (long i = 0; i < (long)side * side; i++) {
        bool wall = bench_unit(&seed) < random_walls;
        m->cells[i] = wall ? MAP_WALL : MAP_FLOOR;
        m->floor_count += !wall;
    }
    return 0;
}

static int shifted_copy(struct map *dst, const struct map *src, int origin)
{
    *dst = *src;
    size_t n = (size_t)src->w * (size_t)src->h;
    dst->cells = malloc(n);
    if (!dst->cells)
        return -1;
    memcpy(dst->cells, src->cells, n);
    dst->x0 = dst->y0 = origin;
    /* its own door table (the copy must not share src's) */
    dst->doors = NULL;
    dst->door_count = 0;
    return map_index_doors(dst, NULL, NULL);
}

/* The casters compared here know walls only (the textbook DDA and the
 * bisection have no doors), so the built-in map's doors become floor: the
 * figures stay those of wall casting. */
static void doors_to_floor(struct map *m)
{
    for (size_t i = 0; i < (size_t)m->w * (size_t)m->h; i++)
        if (m->cells[i] == MAP_DOOR) {
            m->cells[i] = MAP_FLOOR;
            m->floor_count++;
        }
    map_index_doors(m, NULL, NULL); /* no doors left: frees the table */
}

/* The walls that touch wall (cx, cy) only at a corner: diagonal neighbours
 * that are walls while both cells between them are not.  Returns how many
 * (0..4), their cells in out. */
static int gap_partners(const struct map *m, long cx, long cy, long out[4][2])
{
    int n = 0;
    for (int sy = -1; sy <= 1; sy += 2)
        for (int sx = -1; sx <= 1; sx += 2)
            if (map_is_wall(m, cx + sx, cy + sy) &&
                !map_is_wall(m, cx + sx, cy) && !map_is_wall(m, cx, cy + sy)) {
                out[n][0] = cx + sx;
                out[n++][1] = cy + sy;
            }
    return n;
}

/* Does hit h leak past the corner-gap wall (cx, cy) that the exact hit r
 * found?  h must report a cell that is neither the wall nor a partner, and
 * farther along the ray (or nothing). */
static bool leaks(const struct map *m, const struct ray_hit *r,
                  const struct ray_hit *h)
{
    long p[4][2];
    int np = gap_partners(m, r->cell_x, r->cell_y, p);
    if (!h->hit)
        return true;
    if (h->cell_x == r->cell_x && h->cell_y == r->cell_y)
        return false;
    for (int i = 0; i < np; i++)
        if (h->cell_x == p[i][0] && h->cell_y == p[i][1])
            return false;
    return h->dist > r->dist;
}

/* ---------------------------------------------------------------------------
 * Rays.
 */

static int rayset_alloc(struct rayset *s, long cap)
{
    *s = (struct rayset){.cap = cap};
    s->px = malloc((size_t)cap * sizeof *s->px);
    s->py = malloc((size_t)cap * sizeof *s->py);
    s->dx = malloc((size_t)cap * sizeof *s->dx);
    s->dy = malloc((size_t)cap * sizeof *s->dy);
    s->md = malloc((size_t)cap * sizeof *s->md);
    s->ref = malloc((size_t)cap * sizeof *s->ref);
    s->top = malloc((size_t)cap * sizeof *s->top);
    s->bottom = malloc((size_t)cap * sizeof *s->bottom);
    return s->px && s->py && s->dx && s->dy && s->md && s->ref && s->top &&
                   s->bottom
               ? 0
               : -1;
}

static void rayset_free(struct rayset *s)
{
    free(s->px);
    free(s->py);
    free(s->dx);
    free(s->dy);
    free(s->md);
    free(s->ref);
    free(s->top);
    free(s->bottom);
}

static void add_ray(struct rayset *s, double px, double py, double dx,
                    double dy, double md)
{
    if (s->n >= s->cap)
        return;
    s->px[s->n] = px;
    s->py[s->n] = py;
    s->dx[s->n] = dx;
    s->dy[s->n] = dy;
    s->md[s->n] = md;
    s->n++;
}

/* A point uniformly on the floor of m, in map coordinates. */
static void floor_point(const struct map *m, uint64_t *s, double *x,
                        double *y)
{
    do {
        *x = m->x0 + m->w * bench_unit(s);
        *y = m->y0 + m->h * bench_unit(s);
    } while (map_is_wall(m, (long)floor(*x), (long)floor(*y)));
}

/* The VIEW_W column rays of `poses` random poses, as render_cast() makes
 * them (camera_ray).  Poses are drawn on `pose_map` (origin 0) and moved by
 * `origin`, so shifted maps get the same views. */
static void camera_rays(struct rayset *s, const struct map *pose_map,
                        int origin, int poses, uint64_t seed,
                        const struct render_opts *o)
{
    for (int p = 0; p < poses; p++) {
        double x, y;
        floor_point(pose_map, &seed, &x, &y);
        double h = 2 * 3.14159265358979323846 * bench_unit(&seed);
        struct camera cam;
        camera_init(&cam, x + origin, y + origin, cos(h), sin(h), o->fov_deg);
        for (int c = 0; c < VIEW_W; c++) {
            double dx, dy;
            camera_ray(&cam, c, VIEW_W, &dx, &dy);
            add_ray(s, cam.x, cam.y, dx, dy, o->max_depth);
        }
    }
    s->n_cam = s->n;
}

/* Rays aimed at the corner gaps of m: up to about `want` of them, from floor
 * cameras within AIM_RADIUS cells, half of them on a 1/16 grid so that the
 * direction is exact and the ray passes exactly through the corner, each
 * also with one component one ulp off either way.  Only rays whose exact
 * hit is one of the corner's two walls are kept (others are blocked
 * earlier). */
static void aimed_rays(struct rayset *s, const struct map *m, long want,
                       uint64_t seed, struct ref_ray *ref,
                       const struct render_opts *o)
{
    /* Corners (X, Y) between cells X-1, X and Y-1, Y with exactly one
     * diagonal pair of walls. */
    long ngap = 0;
    for (long Y = m->y0 + 1; Y < (long)m->y0 + m->h; Y++)
        for (long X = m->x0 + 1; X < (long)m->x0 + m->w; X++)
            ngap += ref_gap_corner(m, X, Y);
    if (ngap == 0)
        return;
    long per = (want + ngap * 5 - 1) / (ngap * 5); /* cameras per corner */
    long every = ngap * 5 > want ? ngap * 5 / want : 1; /* corners used */
    long k = 0;
    for (long Y = m->y0 + 1; Y < (long)m->y0 + m->h; Y++)
        for (long X = m->x0 + 1; X < (long)m->x0 + m->w; X++) {
            if (!ref_gap_corner(m, X, Y))
                continue;
            if (k++ % every != 0)
                continue;
            for (long i = 0; i < per; i++) {
                double px, py;
                int tries = 0;
                do {
                    px = (double)X + (double)((long)(bench_rng(&seed) %
                                                     (2 * AIM_RADIUS)) -
                                              AIM_RADIUS);
                    py = (double)Y + (double)((long)(bench_rng(&seed) %
                                                     (2 * AIM_RADIUS)) -
                                              AIM_RADIUS);
                    if (i % 2 == 0) {
                        px += (double)(bench_rng(&seed) % 16) / 16;
                        py += (double)(bench_rng(&seed) % 16) / 16;
                    } else {
                        px += bench_unit(&seed);
                        py += bench_unit(&seed);
                    }
                } while ((map_is_wall(m, (long)floor(px), (long)floor(py)) ||
                          (px == X && py == Y)) &&
                         ++tries < 100);
                if (tries >= 100)
                    continue;
                double rx = X - px, ry = Y - py;
                double md = o->max_depth / hypot(rx, ry);
                const double jx[5] = {rx, nextafter(rx, -INFINITY),
                                      nextafter(rx, INFINITY), rx, rx};
                const double jy[5] = {ry, ry, ry, nextafter(ry, -INFINITY),
                                      nextafter(ry, INFINITY)};
                for (int j = 0; j < 5; j++) {
                    struct ray_hit r;
                    if (ref_ray_cast(ref, m, NULL, px, py, jx[j], jy[j], md,
                                     &r) != 0 ||
                        !r.hit)
                        continue;
                    /* keep it if the exact hit is a wall at this corner */
                    bool at = (r.cell_x == X || r.cell_x == X - 1) &&
                              (r.cell_y == Y || r.cell_y == Y - 1);
                    if (at)
                        add_ray(s, px, py, jx[j], jy[j], md);
                }
            }
        }
}

/* ---------------------------------------------------------------------------
 * Casting.
 */

/* Cast the rays i in [lo, hi) with i % st == 0 into out[] and return the
 * CPU seconds taken.  One loop per kind, so the dispatch is not timed. */
static double timed_range(const struct algo *a, const struct map *m,
                          const struct rayset *s, long lo, long hi, long st,
                          struct ray_hit *out)
{
    long i0 = (lo + st - 1) / st * st;
    double t0 = bench_cpu();
    switch (a->kind) {
    case K_MARCH:
        for (long i = i0; i < hi; i += st)
            ray_cast_march(m, NULL, s->px[i], s->py[i], s->dx[i], s->dy[i],
                           s->md[i], a->step, &out[i]);
        break;
    case K_BISECT:
        for (long i = i0; i < hi; i += st)
            ray_cast_bisect(m, s->px[i], s->py[i], s->dx[i], s->dy[i],
                            s->md[i], a->step, bisect_tol, &out[i]);
        break;
    case K_FLOAT:
        for (long i = i0; i < hi; i += st)
            ray_cast_dda_float(m, s->px[i], s->py[i], s->dx[i], s->dy[i],
                               s->md[i], &out[i]);
        break;
    case K_DDA:
        for (long i = i0; i < hi; i += st)
            ray_cast_dda(m, NULL, s->px[i], s->py[i], s->dx[i], s->dy[i],
                         s->md[i], &out[i]);
        break;
    }
    return bench_cpu() - t0;
}

/* One timed repetition: the camera rays in chunks of CHUNK_RAYS, every
 * caster on each chunk in turn, so that a noisy stretch of time on a shared
 * machine falls on all casters alike.  (A chunk takes 100 us or more: the
 * CPU-time clock costs about 1.5 us a read in this VM.)  Stores ns per ray
 * in ns[a]. */
static void timed_rep(const struct map *m, const struct rayset *s,
                      struct ray_hit *out[NALGO], double ns[NALGO])
{
    double sum[NALGO] = {0};
    for (long lo = 0; lo < s->n_cam; lo += CHUNK_RAYS) {
        long hi = lo + CHUNK_RAYS < s->n_cam ? lo + CHUNK_RAYS : s->n_cam;
        for (int a = 0; a < NALGO; a++)
            sum[a] += timed_range(&algos[a], m, s, lo, hi, algos[a].stride,
                                  out[a]);
    }
    for (int a = 0; a < NALGO; a++) {
        long st = algos[a].stride;
        ns[a] = sum[a] * 1e9 / (double)((s->n_cam + st - 1) / st);
    }
}

/* ---------------------------------------------------------------------------
 * One map.
 */

static bool is_gap_wall(const struct map *m, const struct ray_hit *r)
{
    long p[4][2];
    return r->hit && gap_partners(m, r->cell_x, r->cell_y, p) > 0;
}

static void wall_rows(const struct render_opts *o, const struct ray_hit *h,
                      int *top, int *bottom)
{
    if (h->hit) {
        render_wall_rows(o, VIEW_W, VIEW_H, h->dist, top, bottom);
    } else {
        *top = VIEW_H;
        *bottom = -1;
    }
}

static int run_map(const struct map *m, struct rayset *s, int reps,
                   struct ref_ray *ref, const struct render_opts *o,
                   struct score sc[NALGO])
{
    for (long i = 0; i < s->n; i++) {
        if (ref_ray_cast(ref, m, NULL, s->px[i], s->py[i], s->dx[i],
                         s->dy[i], s->md[i], &s->ref[i]) != 0) {
            fprintf(stderr, "rays: the reference failed on ray %ld\n", i);
            return -1;
        }
        wall_rows(o, &s->ref[i], &s->top[i], &s->bottom[i]);
    }
    struct ray_hit *out[NALGO];
    for (int a = 0; a < NALGO; a++) {
        out[a] = calloc((size_t)s->n, sizeof *out[a]);
        if (!out[a]) {
            while (a-- > 0)
                free(out[a]);
            return -1;
        }
        sc[a] = (struct score){0};
    }
    /* Timed, after one untimed round that warms the caches and the branch
     * predictors. */
    double ns[NALGO];
    timed_rep(m, s, out, ns);
    for (int r = 0; r < reps; r++) {
        timed_rep(m, s, out, ns);
        for (int a = 0; a < NALGO; a++)
            sc[a].ns[r] = ns[a];
    }
    /* Aimed rays, every one, untimed. */
    for (int a = 0; a < NALGO; a++)
        timed_range(&algos[a], m, s, s->n_cam, s->n, 1, out[a]);

    /* Scores: errors against the exact t of the true hit. */
    for (long i = 0; i < s->n; i++) {
        const struct ray_hit *r = &s->ref[i];
        bool cam = i < s->n_cam;
        if (cam && r->hit)
            ref_ray_cast(ref, m, NULL, s->px[i], s->py[i], s->dx[i],
                         s->dy[i], s->md[i], &s->ref[i]); /* exact t */
        bool gap = is_gap_wall(m, r);
        for (int a = 0; a < NALGO; a++) {
            if (cam && i % algos[a].stride != 0)
                continue;
            const struct ray_hit *h = &out[a][i];
            struct score *c = &sc[a];
            if (gap) {
                c->corner_rays++;
                c->leaks += leaks(m, r, h);
            }
            if (!cam)
                continue;
            c->rays++;
            c->steps += h->steps;
            double err, off_err;
            if (r->hit)
                ref_ray_errors(ref, h->hit ? h->dist : s->md[i], h->offset,
                               &err, &off_err);
            else
                err = fabs((h->hit ? h->dist : s->md[i]) - s->md[i]);
            c->mean_err += err;
            if (err > c->max_err)
                c->max_err = err;
            c->wrong_cells += h->hit != r->hit ||
                              (r->hit && (h->cell_x != r->cell_x ||
                                          h->cell_y != r->cell_y));
            int top, bottom;
            wall_rows(o, h, &top, &bottom);
            c->wrong_cols += top != s->top[i] || bottom != s->bottom[i];
        }
    }
    for (int a = 0; a < NALGO; a++) {
        struct score *c = &sc[a];
        c->ns_median = bench_median(c->ns, reps);
        if (c->rays > 0) {
            c->steps /= (double)c->rays;
            c->mean_err /= (double)c->rays;
        }
        free(out[a]);
    }
    return 0;
}

/* ---------------------------------------------------------------------------
 * Report.
 */

static void print_table(const char *name, const struct map *m,
                        const struct rayset *s, const struct score sc[NALGO],
                        int reps)
{
    printf("\n### %s (%dx%d, origin %d)\n\n", name, m->w, m->h, m->x0);
    printf("%ld camera rays (%ld poses x %d columns), %ld aimed at corner "
           "gaps; ns: median of %d runs\n\n",
           s->n_cam, s->n_cam / VIEW_W, VIEW_W, s->n - s->n_cam, reps);
    printf("| caster | rays | ns/ray | x DDA | cells or samples/ray | mean "
           "err | max err | wrong cells | wrong columns | gap leaks |\n");
    printf("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    double dda = sc[DDA_ALGO].ns_median;
    for (int a = 0; a < NALGO; a++) {
        const struct score *c = &sc[a];
        printf("| %s | %ld | %.0f | %.1f | %.1f | %.2g | %.2g | %.3f%% | "
               "%.3f%% | %ld of %ld |\n",
               algos[a].name, c->rays, c->ns_median, c->ns_median / dda,
               c->steps, c->mean_err, c->max_err,
               100.0 * (double)c->wrong_cells / (double)c->rays,
               100.0 * (double)c->wrong_cols / (double)c->rays, c->leaks,
               c->corner_rays);
    }
}

static void print_csv(FILE *f, const char *name, const struct score sc[NALGO])
{
    double dda = sc[DDA_ALGO].ns_median;
    for (int a = 0; a < NALGO; a++) {
        const struct score *c = &sc[a];
        fprintf(f, "%s,%s,%s,%g,%ld,%.2f,%.3f,%.3f,%.6g,%.6g,%.6f,%.6f,%ld,%ld\n",
                name, algos[a].name,
                algos[a].kind == K_MARCH    ? "march"
                : algos[a].kind == K_BISECT ? "bisect"
                : algos[a].kind == K_FLOAT  ? "float"
                                            : "dda",
                algos[a].step, c->rays, c->ns_median, c->ns_median / dda,
                c->steps, c->mean_err, c->max_err,
                (double)c->wrong_cells / (double)c->rays,
                (double)c->wrong_cols / (double)c->rays, c->corner_rays,
                c->leaks);
    }
}

/* The targets of issue 5 for one map; returns the number missed. */
static int print_targets(const char *name, const struct score sc[NALGO])
{
    const struct score *d = &sc[DDA_ALGO];
    int missed = 0;
    bool exact = d->wrong_cells == 0 && d->wrong_cols == 0 && d->leaks == 0;
    double seed_ratio = sc[SEED_ALGO].ns_median / d->ns_median;
    /* The coarsest march step that is as right as the DDA (no wrong cell,
     * no wrong column), or the finest tested if none is. */
    int same = -1;
    for (int a = 0; a < NALGO; a++)
        if (algos[a].kind == K_MARCH && sc[a].wrong_cells == 0 &&
            sc[a].wrong_cols == 0) {
            same = a;
            break;
        }
    int cmp = same >= 0 ? same : FINEST_ALGO;
    double same_ratio = sc[cmp].ns_median / d->ns_median;
    printf("\n%s: DDA double %s (%ld wrong cells, %ld wrong columns, %ld "
           "leaks): %s\n",
           name, exact ? "exact" : "NOT exact", d->wrong_cells, d->wrong_cols,
           d->leaks, exact ? "met" : "MISSED");
    printf("%s: DDA double %.1fx faster than the seed's march 0.1 (target "
           ">= 5x): %s\n",
           name, seed_ratio, seed_ratio >= 5 ? "met" : "MISSED");
    if (same >= 0)
        printf("%s: the march is as right as the DDA from step %g; the DDA "
               "is %.0fx faster than that (target >= 100x): %s\n",
               name, algos[same].step, same_ratio,
               same_ratio >= 100 ? "met" : "MISSED");
    else
        printf("%s: no march step tested is as right as the DDA (at 0.001: "
               "%ld wrong cells, %ld wrong columns); the DDA is %.0fx faster "
               "than march 0.001, a lower bound for the step needed (target "
               ">= 100x): %s\n",
               name, sc[cmp].wrong_cells, sc[cmp].wrong_cols, same_ratio,
               same_ratio >= 100 ? "met" : "MISSED");
    missed += !exact + (seed_ratio < 5) + (same_ratio < 100);
    return missed;
}

int bench_rays(const struct bench_args *args)
{
    int reps = args->reps ? args->reps : args->smoke ? 1 : REPS_FULL;
    int poses = args->smoke ? POSES_SMOKE : POSES_FULL;
    long aimed = args->smoke ? AIMED_SMOKE : AIMED_FULL;
    char err[MAP_ERR_MAX];
    struct map maps[4];
    const char *names[4] = {"default", "random 1024", "default at 1e5",
                            "default at 1e6"};
    if (map_load_default(&maps[0], err, sizeof err) != 0) {
        fprintf(stderr, "rays: %s\n", err);
        return 1;
    }
    doors_to_floor(&maps[0]);
    if (random_map(&maps[1], RANDOM_SIDE, 0x5eed1024u) != 0 ||
        shifted_copy(&maps[2], &maps[0], 100000) != 0 ||
        shifted_copy(&maps[3], &maps[0], 1000000) != 0) {
        fprintf(stderr, "rays: cannot set up the maps\n");
        return 1;
    }
    struct render_opts o;
    render_opts_default(&o);
    struct ref_ray ref;
    ref_ray_init(&ref);
    FILE *csv = bench_csv_open(args);
    if (csv)
        fprintf(csv, "map,algo,kind,step,rays,ns_per_ray,x_dda,steps_per_ray,"
                     "mean_err,max_err,wrong_cells,wrong_cols,corner_rays,"
                     "leaks\n");

    printf("## w3d-bench rays%s\n\n", args->smoke ? " (smoke)" : "");
    bench_machine(stdout);
    int status = 0, missed = 0;
    static struct score sc[4][NALGO];
    for (int k = 0; k < 4 && status == 0; k++) {
        struct rayset s;
        if (rayset_alloc(&s, (long)poses * VIEW_W + aimed * 2) != 0) {
            status = 1;
            break;
        }
        /* The shifted maps reuse the default map's poses, moved. */
        const struct map *pose_map = k == 1 ? &maps[1] : &maps[0];
        camera_rays(&s, pose_map, maps[k].x0, poses, 0xca3e7au + (k == 1),
                    &o);
        aimed_rays(&s, &maps[k], aimed, 0xa1ed, &ref, &o);
        double t0 = bench_now();
        if (run_map(&maps[k], &s, reps, &ref, &o, sc[k]) != 0)
            status = 1;
        else {
            print_table(names[k], &maps[k], &s, sc[k], reps);
            printf("\n(%.1f s for this map)\n", bench_now() - t0);
            if (csv)
                print_csv(csv, names[k], sc[k]);
        }
        rayset_free(&s);
    }
    if (status == 0) {
        printf("\n### Targets\n\n");
        for (int k = 0; k < 4; k++)
            missed += print_targets(names[k], sc[k]);
        printf("\n%d target checks missed\n", missed);
    }
    if (csv)
        fclose(csv);
    ref_ray_free(&ref);
    for (int k = 0; k < 4; k++)
        map_free(&maps[k]);
    fflush(stdout);
    return status;
}

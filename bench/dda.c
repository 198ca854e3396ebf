/*
 * dda.c - `w3d-bench dda`: the exact DDA with its step filter against the
 * same DDA without it, on the same rays, side by side.
 *
 * ray_cast_dda() decides each step by a running difference of the side
 * distances and asks the full orientation test only near ties;
 * ray_cast_dda_unfiltered() asks it at every step, as the engine did
 * before (engine/raycast.c, "The step filter").  Both must give the same
 * answers bit for bit: every ray is cast by both first and compared (cell,
 * side, the bits of dist and offset, steps, door, jamb); one difference
 * fails the run.
 *
 * The rays are what the server casts: the 80 screen columns of an 80x24
 * view (60 degree FOV, the planar camera of render_cast(), max depth
 * render_view_depth() of the map, as the server sets it, doors closed)
 * from POSES seeded random poses on floor cells, on the maps of maps/, the
 * integration tests' room, and the built-in map moved to 1e6.  The
 * textbook float DDA of bench/casters.c is timed on the same rays for
 * scale only (it knows no doors and is not exact: its answers are not
 * compared).
 *
 * Timing: CPU ns per ray, median of `reps` repetitions; in each repetition
 * the rays are cast in chunks of CHUNK_RAYS, the three casters on each chunk
 * in turn, the order rotating from chunk to chunk, so that noise and any
 * cache warming fall on all of them alike.  The ratio is filtered /
 * unfiltered of the medians, and the median of the per-repetition ratios.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench.h"
#include "casters.h"
#include "w3d/map.h"
#include "w3d/raycast.h"
#include "w3d/render.h"

enum {
    VIEW_W = 80,           /* the load test's screen width */
    POSES_FULL = 512,      /* camera poses per map (x VIEW_W rays) */
    POSES_SMOKE = 8,
    REPS_FULL = 15,
    REPS_SMOKE = 2,
    CHUNK_RAYS = 48 * VIEW_W, /* rays timed in one go (>= 100 us) */
    NSIDE = 3
};
static const double fov_deg = 60.0;
static const int far_origin = 1000000;

static const char *const side_name[NSIDE] = {"unfiltered", "filtered",
                                             "float"};

struct mapdef {
    const char *label, *path;
    int origin;
};

static const struct mapdef maps[] = {
    {"default (40x28)", "maps/default.map", 0},
    {"arena (48x32)", "maps/arena.map", 0},
    {"big (256x256)", "maps/big.map", 0},
    {"maze (41x25)", "maps/maze.map", 0},
    {"small (3x3)", "maps/small.map", 0},
    {"room (16x12)", "tests/integration/maps/room.map", 0},
    {"default at 1e6", "maps/default.map", 1},
};
enum { NMAPS = sizeof maps / sizeof maps[0] };

struct rays {
    long n;
    double *px, *py, *dx, *dy;
    double md;
    struct ray_hit *out[NSIDE];
};

static void rays_free(struct rays *r)
{
    free(r->px);
    free(r->py);
    free(r->dx);
    free(r->dy);
    for (int s = 0; s < NSIDE; s++)
        free(r->out[s]);
}

static int rays_alloc(struct rays *r, long n)
{
    *r = (struct rays){.n = n};
    r->px = malloc((size_t)n * sizeof *r->px);
    r->py = malloc((size_t)n * sizeof *r->py);
    r->dx = malloc((size_t)n * sizeof *r->dx);
    r->dy = malloc((size_t)n * sizeof *r->dy);
    bool ok = r->px && r->py && r->dx && r->dy;
    for (int s = 0; s < NSIDE; s++)
        ok = (r->out[s] = malloc((size_t)n * sizeof *r->out[s])) && ok;
    if (!ok)
        rays_free(r);
    return ok ? 0 : -1;
}

/* The map of d, moved to far_origin if asked (its own door table). */
static int load(const struct mapdef *d, struct map *m)
{
    char err[256];
    if (map_load(m, d->path, err, sizeof err) != 0) {
        fprintf(stderr, "w3d-bench dda: %s (run from the repository root)\n",
                err);
        return -1;
    }
    if (d->origin) {
        m->x0 = m->y0 = far_origin;
        free(m->doors);
        m->doors = NULL;
        m->door_count = 0;
        if (map_index_doors(m, NULL, NULL) != 0)
            return -1;
    }
    return 0;
}

/* The VIEW_W column rays of `poses` seeded random floor poses. */
static void camera_rays(struct rays *r, const struct map *m, int poses,
                        uint64_t seed)
{
    long n = 0;
    for (int p = 0; p < poses; p++) {
        double x, y;
        do {
            x = m->x0 + m->w * bench_unit(&seed);
            y = m->y0 + m->h * bench_unit(&seed);
        } while (map_get(m, (long)floor(x), (long)floor(y)) != MAP_FLOOR &&
                 map_get(m, (long)floor(x), (long)floor(y)) != MAP_SPAWN);
        double h = 2 * 3.14159265358979323846 * bench_unit(&seed);
        struct camera cam;
        camera_init(&cam, x, y, cos(h), sin(h), fov_deg);
        for (int c = 0; c < VIEW_W; c++, n++) {
            r->px[n] = cam.x;
            r->py[n] = cam.y;
            camera_ray(&cam, c, VIEW_W, &r->dx[n], &r->dy[n]);
        }
    }
}

/* Cast rays [lo, hi) with side s; CPU seconds.  One loop per side. */
static double cast_range(int s, const struct map *m, struct rays *r, long lo,
                         long hi)
{
    struct ray_hit *o = r->out[s];
    double t0 = bench_cpu();
    switch (s) {
    case 0:
        for (long i = lo; i < hi; i++)
            ray_cast_dda_unfiltered(m, NULL, r->px[i], r->py[i], r->dx[i],
                                    r->dy[i], r->md, &o[i]);
        break;
    case 1:
        for (long i = lo; i < hi; i++)
            ray_cast_dda(m, NULL, r->px[i], r->py[i], r->dx[i], r->dy[i],
                         r->md, &o[i]);
        break;
    default:
        for (long i = lo; i < hi; i++)
            ray_cast_dda_float(m, r->px[i], r->py[i], r->dx[i], r->dy[i],
                               r->md, &o[i]);
        break;
    }
    return bench_cpu() - t0;
}

static bool same_hit(const struct ray_hit *a, const struct ray_hit *b)
{
    uint64_t da, db, oa, ob;
    memcpy(&da, &a->dist, sizeof da);
    memcpy(&db, &b->dist, sizeof db);
    memcpy(&oa, &a->offset, sizeof oa);
    memcpy(&ob, &b->offset, sizeof ob);
    return a->hit == b->hit && a->cell_x == b->cell_x &&
           a->cell_y == b->cell_y && a->side == b->side && da == db &&
           oa == ob && a->steps == b->steps && a->door == b->door &&
           a->jamb == b->jamb;
}

struct result {
    long rays, different;
    double cells;                 /* mean cells visited per ray */
    double ns[NSIDE][BENCH_REPS_MAX];
    double ratio[BENCH_REPS_MAX]; /* filtered / unfiltered, per rep */
    double med[NSIDE], ratio_med;
};

static int run_map(const struct mapdef *d, int poses, int reps,
                   uint64_t seed, struct result *res)
{
    struct map m;
    if (load(d, &m) != 0)
        return -1;
    struct rays r;
    if (rays_alloc(&r, (long)poses * VIEW_W) != 0) {
        map_free(&m);
        return -1;
    }
    r.md = render_view_depth(&m);
    camera_rays(&r, &m, poses, seed);
    *res = (struct result){.rays = r.n};

    /* Verification: the same answers, bit for bit, before any timing. */
    cast_range(0, &m, &r, 0, r.n);
    cast_range(1, &m, &r, 0, r.n);
    long cells = 0;
    for (long i = 0; i < r.n; i++) {
        res->different += !same_hit(&r.out[0][i], &r.out[1][i]);
        cells += r.out[1][i].steps;
    }
    res->cells = (double)cells / (double)r.n;

    long turn = 0;
    for (int k = 0; k < reps; k++) {
        double sum[NSIDE] = {0};
        for (long lo = 0; lo < r.n; lo += CHUNK_RAYS, turn++) {
            long hi = lo + CHUNK_RAYS < r.n ? lo + CHUNK_RAYS : r.n;
            for (int j = 0; j < NSIDE; j++) {
                int s = (int)((turn + j) % NSIDE);
                sum[s] += cast_range(s, &m, &r, lo, hi);
            }
        }
        for (int s = 0; s < NSIDE; s++)
            res->ns[s][k] = sum[s] * 1e9 / (double)r.n;
        res->ratio[k] = res->ns[1][k] / res->ns[0][k];
    }
    for (int s = 0; s < NSIDE; s++)
        res->med[s] = bench_median(res->ns[s], reps);
    res->ratio_med = bench_median(res->ratio, reps);
    rays_free(&r);
    map_free(&m);
    return 0;
}

int bench_dda(const struct bench_args *args)
{
    int poses = args->smoke ? POSES_SMOKE : POSES_FULL;
    int reps = args->reps ? args->reps : args->smoke ? REPS_SMOKE : REPS_FULL;
    printf("# w3d-bench dda: the DDA's step filter, side by side\n\n");
    bench_machine(stdout);
    printf("- %d poses x %d columns per map (80x24 view, %.0f degree FOV, "
           "max depth render_view_depth(), doors closed); %d repetitions, "
           "chunks of %d rays, the casters in turn\n\n",
           poses, VIEW_W, fov_deg, reps, CHUNK_RAYS);
    printf("| map | rays | cells/ray | unfiltered ns/ray | filtered ns/ray "
           "| filtered / unfiltered | median of per-rep ratios | float DDA "
           "ns/ray (scale) | answers different |\n");
    printf("|---|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    FILE *csv = bench_csv_open(args);
    if (csv)
        fprintf(csv, "map,rays,cells_per_ray,side,rep,ns_per_ray\n");
    int status = 0;
    for (int i = 0; i < NMAPS; i++) {
        struct result res;
        if (run_map(&maps[i], poses, reps, 0xdda0000u + (uint64_t)i, &res) !=
            0)
            return 1;
        printf("| %s | %ld | %.2f | %.1f | %.1f | %.3f | %.3f | %.1f | %ld |\n",
               maps[i].label, res.rays, res.cells, res.med[0], res.med[1],
               res.med[1] / res.med[0], res.ratio_med, res.med[2],
               res.different);
        fflush(stdout);
        if (csv)
            for (int s = 0; s < NSIDE; s++)
                for (int k = 0; k < reps; k++)
                    fprintf(csv, "%s,%ld,%.3f,%s,%d,%.3f\n", maps[i].label,
                            res.rays, res.cells, side_name[s], k,
                            res.ns[s][k]);
        if (res.different) {
            fprintf(stderr,
                    "w3d-bench dda: %s: %ld of %ld rays differ between the "
                    "filtered and the unfiltered DDA\n",
                    maps[i].label, res.different, res.rays);
            status = 1;
        }
    }
    if (csv)
        fclose(csv);
    printf("\nfiltered / unfiltered below 1 means the filter is faster; "
           "\"answers different\" must be 0 (verified before timing).\n");
    return status;
}

/*
 * frame.c - `w3d-bench frame`: what one frame costs to render, by stage.
 *
 * For each frame size (80x24, 120x40, 200x60, 400x120) and each caster (the
 * exact DDA, and the seed's march at 0.1), POSES seeded poses on the
 * built-in map are rendered stage by stage, each stage over all poses in a
 * row so that the clock is read twice per stage, not per call:
 *
 *   rays     render_cast(): one ray per column, plus its wall rows
 *   fill     render_fill(): ceiling, shaded walls with tile edges, floor
 *   sprites  render_others() (the players within reach, as
 *            render_player() and so the server find them), then
 *            render_sprites(): OTHERS other players placed 2-4 cells ahead
 *            of the camera, as billboards with per-column occlusion
 *   HUD      render_hud(): stats line, minimap with the same players,
 *            message and help lines
 *
 * A second table has the same stages per look at 120x40 (seed, ansi16,
 * 256 and truecolor textured, 256 flat-shaded), on the same poses.
 *
 * A third table shows what the other players on the map cost per frame,
 * wherever they are: the sprite and HUD stages at 80x24 on maps/big.map
 * (256x256) with 0, 10, 100 and 1000 players spread over it by world_join(),
 * each frame seen by one of them.  render_others() takes the players near
 * the viewer from the world's near grid, so the far ones should cost
 * nothing: this table shows whether they do.
 *
 * Times are microseconds per frame, the median of `reps` repetitions; in a
 * repetition every size and caster runs once, so noise hits all alike.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "bench.h"
#include "keys.h"
#include "w3d/angle.h"
#include "w3d/map.h"
#include "w3d/render.h"
#include "w3d/world.h"

enum {
    POSES_FULL = 64,
    POSES_SMOKE = 2,
    REPS_FULL = 7,
    OTHERS = 4,     /* other players in view of every pose */
    NSIZE = 4,
    NCASTER = 2,
    NLOOK = 5,      /* the look table: */
    LOOK_W = 120,
    LOOK_H = 40,
    NSTAGE = 4,     /* rays, fill, sprites, HUD */
    NCROWD = 4,     /* the crowd table: */
    CROWD_VIEWERS_FULL = 50,
    CROWD_VIEWERS_SMOKE = 2,
    CROWD_PASSES = 20  /* passes over the viewers per timed run */
};

static const int crowds[NCROWD] = {0, 10, 100, 1000};

static const int sizes[NSIZE][2] = {{80, 24}, {120, 40}, {200, 60}, {400, 120}};
static const char *const caster_names[NCASTER] = {"DDA", "march 0.1"};

/* The looks, as the byte benchmark (bench/wire.c) draws them. */
static const struct {
    const char *name;
    struct style st;
} looks[NLOOK] = {
    {"seed", {LOOK_SEED, false, false}},
    {"ansi16", {LOOK_ANSI16, false, false}},
    {"256", {LOOK_256, true, true}},
    {"truecolor", {LOOK_TRUECOLOR, true, true}},
    {"256 flat", {LOOK_256, true, false}},
};

struct pose {
    struct camera cam;
    struct hud hud;
    double others[OTHERS][2]; /* where the other players stand */
};

/* Seeded poses on floor cells, with the other players placed on floor
 * cells ahead of the camera where there is room (else left where they
 * are: then they may be off the minimap). */
static void make_poses(const struct map *m, struct pose *p, int n,
                       uint64_t seed)
{
    for (int i = 0; i < n; i++) {
        double x, y;
        do {
            x = m->w * bench_unit(&seed);
            y = m->h * bench_unit(&seed);
        } while (map_is_wall(m, (long)floor(x), (long)floor(y)));
        double h = 360 * bench_unit(&seed);
        double dx = cos(h * 3.14159265358979323846 / 180);
        double dy = sin(h * 3.14159265358979323846 / 180);
        camera_init(&p[i].cam, x, y, dx, dy, 60.0);
        p[i].hud = (struct hud){.x = x, .y = y, .heading_deg = h,
                                .letter = 'A', .fps = 30, .online = OTHERS + 1,
                                .message = "B joined", .help = KEYS_HELP};
        for (int k = 0; k < OTHERS; k++) {
            double ox = x, oy = y;
            for (int tries = 0; tries < 8; tries++) {
                double d = 2 + 2 * bench_unit(&seed), s = bench_unit(&seed) - 0.5;
                double cx = x + d * dx - s * d * dy, cy = y + d * dy + s * d * dx;
                if (!map_is_wall(m, (long)floor(cx), (long)floor(cy))) {
                    ox = cx;
                    oy = cy;
                    break;
                }
            }
            p[i].others[k][0] = ox;
            p[i].others[k][1] = oy;
        }
    }
}

struct job {
    int w, h;
    struct style st;
    struct render_opts o;
    struct frame f;
    struct column *cols; /* npose * w */
    double t[NSTAGE][BENCH_REPS_MAX];
};

/* Put the other players where pose p wants them (by hand: a pose need not
 * be a place the world would allow), and tell the world's near grid. */
static void place_others(struct world *world, const struct pose *p)
{
    for (int k = 0; k < OTHERS; k++) {
        world->players[k + 1].x = p->others[k][0];
        world->players[k + 1].y = p->others[k][1];
    }
    world_reindex(world);
}

/* One repetition of one job: each stage over all poses, timed. */
static void run_job(struct job *j, const struct map *m, struct world *world,
                    const struct pose *p, int np, int rep)
{
    struct sprite spr[POSES_FULL][OTHERS];
    int nspr[POSES_FULL];
    double t0 = bench_cpu();
    for (int i = 0; i < np; i++)
        render_cast(&j->o, m, &p[i].cam, j->w, j->h, j->cols + (size_t)i * j->w);
    double t1 = bench_cpu();
    for (int i = 0; i < np; i++)
        render_fill(&j->o, &j->st, j->cols + (size_t)i * j->w, &j->f);
    double t2 = bench_cpu();
    for (int i = 0; i < np; i++) {
        place_others(world, &p[i]);
        nspr[i] = render_others(&j->o, world, 0, j->w, j->h,
                                HUD_MINIMAP_SMALL, p[i].cam.x, p[i].cam.y,
                                spr[i]);
        double depth[FRAME_SIDE_MAX];
        render_depth(j->cols + (size_t)i * j->w, j->w, depth);
        render_sprites(&j->o, &j->st, &p[i].cam, depth, spr[i], nspr[i],
                       &j->f);
    }
    double t3 = bench_cpu();
    for (int i = 0; i < np; i++)
        render_hud(&j->o, &j->st, m, &p[i].hud, spr[i], nspr[i], &j->f);
    double t4 = bench_cpu();
    j->t[0][rep] = (t1 - t0) * 1e6 / np;
    j->t[1][rep] = (t2 - t1) * 1e6 / np;
    j->t[2][rep] = (t3 - t2) * 1e6 / np;
    j->t[3][rep] = (t4 - t3) * 1e6 / np;
}

/* The crowd table: sprites and HUD at 80x24 with n players on big.map.
 * Prints one row; returns 0 or -1. */
static int crowd_row(const struct map *big, int n, int viewers, int reps,
                     FILE *csv)
{
    struct world w;
    struct world_config wc;
    world_config_default(&wc);
    wc.capacity = n + 1;
    if (world_init(&w, big, &wc) != 0)
        return -1;
    for (int i = 0; i <= n; i++)
        world_join(&w);
    if (viewers > n + 1)
        viewers = n + 1;
    struct render_opts o;
    render_opts_default(&o);
    const struct style st = {LOOK_SEED, false, false};
    struct frame f;
    struct column *cols = malloc((size_t)viewers * 80 * sizeof *cols);
    double *depth = malloc((size_t)viewers * 80 * sizeof *depth);
    struct camera *cam = malloc((size_t)viewers * sizeof *cam);
    struct hud *hud = malloc((size_t)viewers * sizeof *hud);
    struct sprite *spr = malloc((size_t)viewers * (size_t)(n + 1) *
                                sizeof *spr);
    int *nspr = malloc((size_t)viewers * sizeof *nspr);
    if (!cols || !depth || !cam || !hud || !spr || !nspr ||
        frame_init(&f, 80, 24) != 0) {
        free(cols), free(depth), free(cam), free(hud), free(spr), free(nspr);
        world_free(&w);
        return -1;
    }
    for (int v = 0; v < viewers; v++) {
        const struct player *p = world_player(&w, v);
        double dx, dy;
        angle_dir(p->heading, &dx, &dy);
        camera_init(&cam[v], p->x, p->y, dx, dy, o.fov_deg);
        render_cast(&o, big, &cam[v], 80, 24, cols + (size_t)v * 80);
        render_depth(cols + (size_t)v * 80, 80, depth + (size_t)v * 80);
        hud[v] = (struct hud){.x = p->x, .y = p->y,
                              .heading_deg = angle_degrees(p->heading),
                              .letter = p->letter, .fps = 30,
                              .online = w.count, .help = KEYS_HELP};
    }
    double ts[BENCH_REPS_MAX], th[BENCH_REPS_MAX];
    long drawn = 0;
    for (int r = -1; r < reps; r++) {
        double t0 = bench_cpu();
        for (int p = 0; p < CROWD_PASSES; p++)
            for (int v = 0; v < viewers; v++) {
                struct sprite *sv = spr + (size_t)v * (size_t)(n + 1);
                nspr[v] = render_others(&o, &w, v, 80, 24, HUD_MINIMAP_SMALL,
                                        cam[v].x, cam[v].y, sv);
                drawn += render_sprites(&o, &st, &cam[v],
                                        depth + (size_t)v * 80, sv, nspr[v],
                                        &f);
            }
        double t1 = bench_cpu();
        for (int p = 0; p < CROWD_PASSES; p++)
            for (int v = 0; v < viewers; v++)
                render_hud(&o, &st, big, &hud[v],
                           spr + (size_t)v * (size_t)(n + 1), nspr[v], &f);
        double t2 = bench_cpu();
        if (r >= 0) {
            ts[r] = (t1 - t0) * 1e6 / viewers / CROWD_PASSES;
            th[r] = (t2 - t1) * 1e6 / viewers / CROWD_PASSES;
        }
    }
    double ms = bench_median(ts, reps), mh = bench_median(th, reps);
    printf("| %d | %.2f | %.1f | %.1f | %.1f |\n", n,
           (double)drawn / (reps + 1) / viewers / CROWD_PASSES, ms, mh,
           ms + mh);
    if (csv)
        fprintf(csv, "crowd,%d,80x24,%.3f,%.3f\n", n, ms, mh);
    free(cols), free(depth), free(cam), free(hud), free(spr), free(nspr);
    frame_free(&f);
    world_free(&w);
    return 0;
}

int bench_frame(const struct bench_args *args)
{
    int reps = args->reps ? args->reps : args->smoke ? 1 : REPS_FULL;
    int np = args->smoke ? POSES_SMOKE : POSES_FULL;
    char err[MAP_ERR_MAX];
    struct map m;
    if (map_load_default(&m, err, sizeof err) != 0) {
        fprintf(stderr, "frame: %s\n", err);
        return 1;
    }
    struct world world;
    struct world_config wc;
    world_config_default(&wc);
    wc.capacity = OTHERS + 1;
    struct pose *poses = calloc((size_t)np, sizeof *poses);
    if (world_init(&world, &m, &wc) != 0 || !poses) {
        fprintf(stderr, "frame: out of memory\n");
        return 1;
    }
    for (int k = 0; k <= OTHERS; k++)
        world_join(&world);
    make_poses(&m, poses, np, 0xf4a3e);

    struct job jobs[NSIZE][NCASTER];
    struct job ljobs[NLOOK];
    int status = 0;
    for (int l = 0; l < NLOOK; l++) {
        struct job *j = &ljobs[l];
        j->w = LOOK_W;
        j->h = LOOK_H;
        render_opts_default(&j->o);
        j->st = looks[l].st;
        j->cols = malloc((size_t)np * (size_t)j->w * sizeof *j->cols);
        if (!j->cols || frame_init(&j->f, j->w, j->h) != 0)
            status = 1;
    }
    for (int s = 0; s < NSIZE; s++)
        for (int c = 0; c < NCASTER; c++) {
            struct job *j = &jobs[s][c];
            j->w = sizes[s][0];
            j->h = sizes[s][1];
            render_opts_default(&j->o);
            j->st = (struct style){LOOK_SEED, false, false};
            j->o.algo = c == 0 ? RAY_DDA : RAY_MARCH;
            j->o.march_step = 0.1;
            j->cols = malloc((size_t)np * (size_t)j->w * sizeof *j->cols);
            if (!j->cols || frame_init(&j->f, j->w, j->h) != 0)
                status = 1;
        }
    if (status) {
        fprintf(stderr, "frame: out of memory\n");
        return 1;
    }
    /* One untimed warm-up round, then the timed ones. */
    for (int r = -1; r < reps; r++) {
        for (int s = 0; s < NSIZE; s++)
            for (int c = 0; c < NCASTER; c++)
                run_job(&jobs[s][c], &m, &world, poses, np, r < 0 ? 0 : r);
        for (int l = 0; l < NLOOK; l++)
            run_job(&ljobs[l], &m, &world, poses, np, r < 0 ? 0 : r);
    }

    printf("## w3d-bench frame%s\n\n", args->smoke ? " (smoke)" : "");
    bench_machine(stdout);
    printf("\nMicroseconds per frame, median of %d runs over %d poses of the "
           "built-in map, %d other players placed in view.\n\n",
           reps, np, OTHERS);
    printf("| size | caster | rays | fill | sprites | HUD | total | frames/s "
           "(one core) | total / DDA total |\n");
    printf("|---|---|---:|---:|---:|---:|---:|---:|---:|\n");
    FILE *csv = bench_csv_open(args);
    if (csv)
        fprintf(csv, "table,players,size,caster_or_sprites_us,rays_or_hud_us,"
                     "fill_us,sprites_us,hud_us,total_us\n");
    for (int s = 0; s < NSIZE; s++) {
        double dda_total = 0;
        for (int c = 0; c < NCASTER; c++) {
            struct job *j = &jobs[s][c];
            double med[NSTAGE], total = 0;
            for (int k = 0; k < NSTAGE; k++) {
                med[k] = bench_median(j->t[k], reps);
                total += med[k];
            }
            if (c == 0)
                dda_total = total;
            printf("| %dx%d | %s | %.1f | %.1f | %.1f | %.1f | %.1f | %.0f | "
                   "%.2f |\n",
                   j->w, j->h, caster_names[c], med[0], med[1], med[2], med[3],
                   total, 1e6 / total, total / dda_total);
            if (csv)
                fprintf(csv, "view,%d,%dx%d,%s,%.3f,%.3f,%.3f,%.3f,%.3f\n",
                        OTHERS, j->w, j->h, caster_names[c], med[0], med[1],
                        med[2], med[3], total);
        }
    }
    printf("\nPer look at %dx%d (the exact DDA), microseconds per frame, "
           "median of %d runs over the same poses; the half-block looks "
           "draw two pixels per cell (%d rows of pixels), the textured ones "
           "look up a texel per pixel.\n\n", LOOK_W, LOOK_H, reps,
           2 * LOOK_H);
    printf("| look | rays | fill | sprites | HUD | total | total / seed "
           "total |\n|---|---:|---:|---:|---:|---:|---:|\n");
    double seed_total = 0, look_total[NLOOK];
    for (int l = 0; l < NLOOK; l++) {
        struct job *j = &ljobs[l];
        double med[NSTAGE], total = 0;
        for (int k = 0; k < NSTAGE; k++) {
            med[k] = bench_median(j->t[k], reps);
            total += med[k];
        }
        if (l == 0)
            seed_total = total;
        look_total[l] = total;
        printf("| %s | %.1f | %.1f | %.1f | %.1f | %.1f | %.2f |\n",
               looks[l].name, med[0], med[1], med[2], med[3], total,
               total / seed_total);
        if (csv)
            fprintf(csv, "look,%d,%dx%d,%s,%.3f,%.3f,%.3f,%.3f,%.3f\n",
                    OTHERS, LOOK_W, LOOK_H, looks[l].name, med[0], med[1],
                    med[2], med[3], total);
    }
    double q = look_total[3] / seed_total;
    printf("\ntruecolor textured: %.1f us against the seed look's %.1f = "
           "%.2fx (target <= 4): %s\n", look_total[3], seed_total, q,
           q <= 4 ? "met" : "MISSED");
    int viewers = args->smoke ? CROWD_VIEWERS_SMOKE : CROWD_VIEWERS_FULL;
    struct map big;
    if (map_load(&big, "maps/big.map", err, sizeof err) != 0) {
        fprintf(stderr, "frame: %s (run from the top of the tree)\n", err);
        status = 1;
    } else {
        printf("\nOther players on the map, wherever they are: sprite and HUD "
               "stages at 80x24 on maps/big.map (256x256), microseconds per "
               "frame, median of %d runs of %d passes over %d viewers.\n\n",
               reps, CROWD_PASSES, viewers);
        printf("| players | sprites drawn/frame | sprites | HUD | sprites + "
               "HUD |\n|---:|---:|---:|---:|---:|\n");
        for (int k = 0; k < NCROWD && status == 0; k++)
            if (crowd_row(&big, args->smoke ? crowds[k] / 10 : crowds[k],
                          viewers, reps, csv) != 0)
                status = 1;
        map_free(&big);
    }
    if (csv)
        fclose(csv);
    for (int s = 0; s < NSIZE; s++)
        for (int c = 0; c < NCASTER; c++) {
            free(jobs[s][c].cols);
            frame_free(&jobs[s][c].f);
        }
    for (int l = 0; l < NLOOK; l++) {
        free(ljobs[l].cols);
        frame_free(&ljobs[l].f);
    }
    free(poses);
    world_free(&world);
    map_free(&m);
    return status;
}

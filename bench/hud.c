/*
 * hud.c - `w3d-bench hud`: the stats line's text by include/w3d/fmt.h
 * against the snprintf() code it replaced, side by side, and the whole HUD
 * for scale.
 *
 * The stats line is written for every frame a client gets.  The inputs
 * are what a player of the load test sees: a position on maps/big.map
 * (256x256), any heading the world allows, FPS 30, 1000 players online
 * and a round trip of some milliseconds, at 80 and 120 columns.  Every
 * input is formatted by both first and the texts compared (one difference
 * fails the run).
 *
 * Timing: CPU ns per stats line, median of `reps` repetitions; in each
 * repetition the two sides take turns on chunks of CHUNK lines, the order
 * alternating, so that noise falls on both alike.  Then render_hud() (the
 * HUD of the seed look with its minimap, at 80x24, as `w3d-bench frame`
 * times it), for the share the stats line has of it.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../tests/lib/hud_ref.h"
#include "bench.h"
#include "w3d/angle.h"
#include "w3d/map.h"
#include "w3d/render.h"

enum {
    INPUTS = 4096,
    INPUTS_SMOKE = 64,
    REPS_FULL = 15,
    REPS_SMOKE = 2,
    CHUNK = 512, /* lines timed in one go (well over 100 us) */
    LINE_MAX = 160
};

static const int widths[] = {80, 120};
enum { NWIDTH = sizeof widths / sizeof widths[0] };

/* Time `which` (0: snprintf, 1: fmt.h) on huds[from .. from+n), ns. */
static double time_side(int which, const struct hud *huds, int from, int n,
                        int w)
{
    char line[LINE_MAX];
    volatile size_t sink = 0;
    double t0 = bench_cpu();
    for (int i = from; i < from + n; i++) {
        if (which == 0)
            hud_stats_ref(&huds[i], w, line, sizeof line);
        else
            render_stats_text(&huds[i], w, line, sizeof line);
        sink += (unsigned char)line[0];
    }
    (void)sink;
    return (bench_cpu() - t0) * 1e9;
}

int bench_hud(const struct bench_args *args)
{
    int reps = args->reps ? args->reps : args->smoke ? REPS_SMOKE : REPS_FULL;
    int n = args->smoke ? INPUTS_SMOKE : INPUTS;
    if (reps > BENCH_REPS_MAX)
        reps = BENCH_REPS_MAX;
    struct hud *huds = calloc((size_t)n, sizeof *huds);
    char err[MAP_ERR_MAX];
    struct map m;
    struct frame f;
    if (!huds || map_load_default(&m, err, sizeof err) != 0 ||
        frame_init(&f, 80, 24) != 0) {
        fprintf(stderr, "hud: out of memory or no map\n");
        free(huds);
        return 1;
    }
    uint64_t seed = 0x4d5;
    for (int i = 0; i < n; i++)
        huds[i] = (struct hud){
            .x = 256 * bench_unit(&seed),
            .y = 256 * bench_unit(&seed),
            .heading_deg = angle_degrees((int)(bench_rng(&seed) % ANGLE_UNITS)),
            .letter = (char)('A' + i % 26),
            .fps = 30,
            .online = 1000,
            .rtt_ms = (double)(1 + bench_rng(&seed) % 40),
            .message = "B joined",
            .help = "W/S move  A/D turn  Q quit",
        };
    int status = 0, diff = 0;
    for (int k = 0; k < NWIDTH; k++)
        for (int i = 0; i < n; i++) {
            char a[LINE_MAX], b[LINE_MAX];
            hud_stats_ref(&huds[i], widths[k], a, sizeof a);
            render_stats_text(&huds[i], widths[k], b, sizeof b);
            diff += strcmp(a, b) != 0;
        }
    if (diff)
        status = 1;

    double t[NWIDTH][2][BENCH_REPS_MAX], ratio[NWIDTH][BENCH_REPS_MAX];
    double hud_ns[BENCH_REPS_MAX];
    int chunk = n < CHUNK ? n : CHUNK;
    for (int r = -1; r < reps; r++) { /* r = -1: warm-up */
        int rr = r < 0 ? 0 : r;
        for (int k = 0; k < NWIDTH; k++) {
            double sum[2] = {0, 0};
            for (int from = 0, c = 0; from < n; from += chunk, c++)
                for (int s = 0; s < 2; s++) {
                    int side = (s + c + r) & 1;
                    sum[side] += time_side(side, huds, from, chunk, widths[k]);
                }
            t[k][0][rr] = sum[0] / n;
            t[k][1][rr] = sum[1] / n;
            ratio[k][rr] = sum[1] / sum[0];
        }
        struct render_opts o;
        render_opts_default(&o);
        const struct style st = {LOOK_SEED, false, false};
        double t0 = bench_cpu();
        for (int i = 0; i < n; i++)
            render_hud(&o, &st, &m, &huds[i], NULL, 0, &f);
        hud_ns[rr] = (bench_cpu() - t0) * 1e9 / n;
    }

    printf("## w3d-bench hud%s\n\n", args->smoke ? " (smoke)" : "");
    bench_machine(stdout);
    printf("\nCPU ns per stats line, median of %d repetitions over %d "
           "inputs; texts different: %d.\n\n", reps, n, diff);
    printf("| width | snprintf (before) | fmt.h (now) | now / before "
           "(median of ratios) |\n|---:|---:|---:|---:|\n");
    for (int k = 0; k < NWIDTH; k++)
        printf("| %d | %.0f | %.0f | %.3f (%.3f) |\n", widths[k],
               bench_median(t[k][0], reps), bench_median(t[k][1], reps),
               bench_median(t[k][1], reps) / bench_median(t[k][0], reps),
               bench_median(ratio[k], reps));
    printf("\nrender_hud() at 80x24 (seed look, minimap, now): %.0f ns a "
           "frame.\n", bench_median(hud_ns, reps));
    frame_free(&f);
    map_free(&m);
    free(huds);
    return status;
}

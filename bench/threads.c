/*
 * threads.c - `w3d-bench threads`: how the frame work of one tick scales
 * with the frame workers of w3d-server's --threads, without sockets.
 *
 * Two crowds of the same seed (tests/lib/crowd.h: CLIENTS players at 80x24
 * of a 256-colour terminal, each holding a turn key, so every one of them gets a
 * frame every tick), one stepped with a pool of 1 worker (a plain loop,
 * as --threads 1), one with a pool of 2.  A repetition steps each crowd
 * TICKS ticks, the two in turn (which goes first alternates), and takes
 * the wall-clock time of each: frames are made on two threads, so the
 * time of one thread would not say what the tick takes.  A step is the
 * server's tick minus its sockets: keys, world_step(), the dirty checks on
 * the calling thread, then render + encode of every frame on the pool.
 * Quoted: microseconds per frame and frames per second, medians of the
 * repetitions, the median of the per-repetition speedups, and the CPU
 * time of the process per frame (all threads: what the threads cost on
 * top), and how much of the wall time was the part before the frames
 * (keys, world step, dirty checks), which the calling thread does alone:
 * the serial share of Amdahl's law.  Verification: at the end both crowds' frames, byte for byte
 * (a digest), and both worlds are the same.
 */
#include <stdio.h>
#include <sys/resource.h>

#include "../tests/lib/crowd.h"
#include "bench.h"

enum {
    CLIENTS_FULL = 200,
    CLIENTS_SMOKE = 8,
    TICKS_FULL = 30,
    TICKS_SMOKE = 3,
    REPS_FULL = 15,
    REPS_SMOKE = 2,
    NSIDE = 2,
    BOTS = 5
};

static const int side_threads[NSIDE] = {1, 2};

/* CPU seconds of the whole process (every thread). */
static double process_cpu(void)
{
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    return (double)ru.ru_utime.tv_sec + ru.ru_utime.tv_usec * 1e-6 +
           (double)ru.ru_stime.tv_sec + ru.ru_stime.tv_usec * 1e-6;
}

int bench_threads(const struct bench_args *args)
{
    int clients = args->smoke ? CLIENTS_SMOKE : CLIENTS_FULL;
    int ticks = args->smoke ? TICKS_SMOKE : TICKS_FULL;
    int reps = args->reps ? args->reps : args->smoke ? REPS_SMOKE : REPS_FULL;
    printf("# w3d-bench threads: one tick's frames on 1 and 2 frame "
           "workers\n\n");
    bench_machine(stdout);
    printf("- %d clients at 80x24 (look 256, each turning: a frame each "
           "every tick) and %d bots on the built-in map; %d repetitions of "
           "%d ticks per side, the sides in turn; wall-clock time\n\n",
           clients, BOTS, reps, ticks);
    struct crowd c[NSIDE];
    struct pool *p[NSIDE];
    for (int s = 0; s < NSIDE; s++) {
        p[s] = pool_open(side_threads[s]);
        if (!p[s] || crowd_open(&c[s], clients, BOTS, 80, 24, 1, CROWD_TURN,
                                side_threads[s]) != 0) {
            fprintf(stderr, "w3d-bench threads: out of memory\n");
            return 1;
        }
        crowd_step(&c[s], p[s]); /* the first frames: whole screens */
    }
    double us[NSIDE][BENCH_REPS_MAX], cpu[NSIDE][BENCH_REPS_MAX];
    double serial[NSIDE][BENCH_REPS_MAX];
    double speedup[BENCH_REPS_MAX];
    for (int k = 0; k < reps; k++) {
        for (int j = 0; j < NSIDE; j++) {
            int s = (k + j) % NSIDE;
            uint64_t f0 = c[s].frames;
            double t0 = bench_now(), c0 = process_cpu(), alone = 0;
            for (int t = 0; t < ticks; t++) {
                double a = bench_now();
                crowd_prepare(&c[s]);
                alone += bench_now() - a;
                crowd_frames(&c[s], p[s]);
            }
            double n = (double)(c[s].frames - f0);
            us[s][k] = (bench_now() - t0) * 1e6 / n;
            cpu[s][k] = (process_cpu() - c0) * 1e6 / n;
            serial[s][k] = alone * 1e6 / n;
        }
        speedup[k] = us[0][k] / us[1][k];
    }
    bool same = crowd_frames_digest(&c[0]) == crowd_frames_digest(&c[1]) &&
                crowd_world_digest(&c[0]) == crowd_world_digest(&c[1]) &&
                c[0].frames == c[1].frames;
    printf("| threads | us/frame (wall) | frames/s | CPU us/frame (all "
           "threads) | of it alone on the calling thread, us/frame |\n"
           "|---:|---:|---:|---:|---:|\n");
    FILE *csv = bench_csv_open(args);
    if (csv)
        fprintf(csv, "threads,rep,us_per_frame,cpu_us_per_frame,"
                "serial_us_per_frame\n");
    for (int s = 0; s < NSIDE; s++) {
        double m = bench_median(us[s], reps);
        printf("| %d | %.2f | %.0f | %.2f | %.2f |\n", side_threads[s], m,
               1e6 / m, bench_median(cpu[s], reps),
               bench_median(serial[s], reps));
        for (int k = 0; csv && k < reps; k++)
            fprintf(csv, "%d,%d,%.3f,%.3f,%.3f\n", side_threads[s], k,
                    us[s][k], cpu[s][k], serial[s][k]);
    }
    if (csv)
        fclose(csv);
    double m0 = bench_median(us[0], reps), m1 = bench_median(us[1], reps);
    double lo = speedup[0], hi = speedup[0];
    for (int k = 1; k < reps; k++) {
        lo = speedup[k] < lo ? speedup[k] : lo;
        hi = speedup[k] > hi ? speedup[k] : hi;
    }
    printf("\nspeedup 1 -> 2 threads: %.2fx (ratio of medians), %.2fx "
           "(median of per-repetition ratios; min %.2f, max %.2f)\n",
           m0 / m1, bench_median(speedup, reps), lo, hi);
    printf("frames and worlds of the two sides: %s\n",
           same ? "the same (verified)" : "DIFFERENT");
    for (int s = 0; s < NSIDE; s++) {
        crowd_close(&c[s]);
        pool_close(p[s]);
    }
    if (!same) {
        fprintf(stderr, "w3d-bench threads: the sides' frames differ\n");
        return 1;
    }
    return 0;
}

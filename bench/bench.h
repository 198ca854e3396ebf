/*
 * bench.h - what the parts of w3d-bench (and w3d-loadgen) share: a clock, a
 * seeded generator, medians, the machine description, and the argument
 * conventions.
 *
 * w3d-bench is a set of measuring programs, not tests: each part prints
 * tables (Markdown, so that docs/benchmarks.md can quote them as they are)
 * and writes a CSV file for the plots.  Every comparison runs all its sides
 * in the same process, on the same inputs, interleaved repetition by
 * repetition so that a noisy neighbour on a shared machine slows every side
 * alike, and quotes medians of those repetitions.
 *
 * Memory: nothing here allocates; bench_median() sorts a copy on the stack
 * (n <= BENCH_REPS_MAX).
 */
#ifndef W3D_BENCH_H
#define W3D_BENCH_H

#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>

enum {
    BENCH_REPS_MAX = 64 /* timed repetitions of one measurement, at most */
};

/* Options every part understands. */
struct bench_args {
    bool smoke;          /* tiny sizes: check that it runs, not how fast */
    int reps;            /* timed repetitions (0: the part's default) */
    const char *csv;     /* write the CSV here (NULL: none) */
};

/* Seconds on a monotonic clock. */
double bench_now(void);

/* Seconds of CPU time used by the calling thread: what the timings use, so
 * that on a shared machine the time other processes run is not counted
 * (their effect on the caches still is). */
double bench_cpu(void);

/* splitmix64: the next 64 random bits of state *s. */
uint64_t bench_rng(uint64_t *s);

/* Uniform in [0, 1) with 53 random bits. */
double bench_unit(uint64_t *s);

/* Median of v[0..n-1] (n in 1..BENCH_REPS_MAX; v is not changed). */
double bench_median(const double *v, int n);

/* The same for any n, sorting v in place (0 for n < 1). */
double bench_median_sorting(double *v, int n);

/* Sort v[0..n-1] ascending. */
void bench_sort(double *v, size_t n);

/* Print the machine (CPU model, cores, kernel, compiler, flags) as a few
 * "- key: value" lines, for the top of every report. */
void bench_machine(FILE *out);

/* Open the CSV file of args for writing (NULL if none was asked for or it
 * cannot be opened; then a message went to stderr). */
FILE *bench_csv_open(const struct bench_args *args);

/* The parts.  Each returns the exit status: 0, or 1 when a verification
 * failed or a resource was missing. */
int bench_rays(const struct bench_args *args);
int bench_frame(const struct bench_args *args);
int bench_wire(const struct bench_args *args);
int bench_hold(const struct bench_args *args);
int bench_dda(const struct bench_args *args);
int bench_encode(const struct bench_args *args);
int bench_bots(const struct bench_args *args);
int bench_hud(const struct bench_args *args);
int bench_threads(const struct bench_args *args);

#endif

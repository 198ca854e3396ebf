/*
 * common.c - the clock, generator, median and machine description that the
 * parts of w3d-bench share (see bench.h).
 */
#include "bench.h"
#include "../tests/lib/rng.h"

#include <stdlib.h>
#include <string.h>
#include <sys/utsname.h>
#include <time.h>
#include <unistd.h>

double bench_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

double bench_cpu(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

uint64_t bench_rng(uint64_t *s)
{
    return rng_splitmix64(s);
}

double bench_unit(uint64_t *s)
{
    return (double)(bench_rng(s) >> 11) * 0x1p-53;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

void bench_sort(double *v, size_t n)
{
    qsort(v, n, sizeof *v, cmp_double);
}

double bench_median_sorting(double *v, int n)
{
    if (n < 1)
        return 0;
    bench_sort(v, (size_t)n);
    return n % 2 ? v[n / 2] : (v[n / 2 - 1] + v[n / 2]) / 2;
}

double bench_median(const double *v, int n)
{
    double c[BENCH_REPS_MAX];
    if (n > BENCH_REPS_MAX)
        n = BENCH_REPS_MAX;
    if (n > 0)
        memcpy(c, v, (size_t)n * sizeof *c);
    return bench_median_sorting(c, n);
}

/* The value of the first "key<spaces>: value" line of /proc/cpuinfo. */
static void cpu_model(char *out, size_t n)
{
    snprintf(out, n, "unknown");
    FILE *f = fopen("/proc/cpuinfo", "r");
    if (!f)
        return;
    char line[512];
    while (fgets(line, sizeof line, f)) {
        if (strncmp(line, "model name", 10) != 0)
            continue;
        char *v = strchr(line, ':');
        if (v) {
            v += 1 + (v[1] == ' ');
            v[strcspn(v, "\n")] = 0;
            snprintf(out, n, "%s", v);
        }
        break;
    }
    fclose(f);
}

void bench_machine(FILE *out)
{
    char model[256];
    cpu_model(model, sizeof model);
    struct utsname u;
    if (uname(&u) != 0)
        snprintf(u.release, sizeof u.release, "unknown");
    fprintf(out, "- CPU: %s, %ld cores online\n", model,
            sysconf(_SC_NPROCESSORS_ONLN));
    fprintf(out, "- kernel: %s %s\n", u.sysname, u.release);
#ifdef __VERSION__
    fprintf(out, "- compiler: cc %s, %s\n", __VERSION__,
#ifdef __OPTIMIZE__
            "optimised (the Makefile's default CFLAGS are -O2 -g)"
#else
            "NOT optimised: times are not representative"
#endif
    );
#endif
    FILE *la = fopen("/proc/loadavg", "r");
    char load[128] = "?";
    if (la) {
        if (fgets(load, sizeof load, la))
            load[strcspn(load, "\n")] = 0;
        fclose(la);
    }
    fprintf(out, "- load average at the start (1, 5, 15 min, tasks): %s\n",
            load);
    fprintf(out, "- times are this thread's CPU time "
                 "(CLOCK_THREAD_CPUTIME_ID), so time the scheduler gives to "
                 "other processes on this shared machine is not counted\n");
#if defined(__SANITIZE_ADDRESS__)
    fprintf(out, "- NOTE: built with AddressSanitizer: times are not "
                 "representative\n");
#endif
}

FILE *bench_csv_open(const struct bench_args *args)
{
    if (!args->csv)
        return NULL;
    FILE *f = fopen(args->csv, "w");
    if (!f)
        perror(args->csv);
    return f;
}

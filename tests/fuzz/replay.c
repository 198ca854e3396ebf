/*
 * replay.c - run fuzz inputs through a fuzz target without libFuzzer.
 *
 *     replay-NAME [-r COUNT] [-s SEED] PATH...
 *
 * Every PATH is an input file or a directory of them (read in name order);
 * each is passed once to the target's LLVMFuzzerTestOneInput(), exactly as
 * libFuzzer would.  `-r COUNT` adds COUNT pseudo-random inputs from a fixed
 * xorshift generator (seed -s, default 1): random bytes, and corpus inputs
 * with random bytes changed, so that a plain `make test` also explores a
 * little beyond the stored inputs, the same way on every run.
 *
 * A broken invariant aborts inside the target (tests/fuzz/fuzz.h); a
 * SIGABRT handler (and, in a sanitizer build, the sanitizers' death
 * callback) then prints the name of the input that was running, so a
 * failure names its file (`-v` prints every name as it goes).  Exit status
 * 0 when every input passed.
 */
#include <dirent.h>
#include <errno.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "fuzz.h"
#include "../lib/rng.h"

enum { RANDOM_MAX_LEN = 4096 };

struct input {
    unsigned char *p;
    size_t n;
};

static struct input *inputs;
static size_t ninputs, cap_inputs;
static char current[4096] = "(none)"; /* the input being run */
static int verbose;

/* Provided by the sanitizer runtimes; absent (NULL) in a plain build. */
void __sanitizer_set_death_callback(void (*callback)(void))
    __attribute__((weak));

static void say_current(void)
{
    static const char pre[] = "replay: failed on input ";
    ssize_t r = write(2, pre, sizeof pre - 1);
    r = write(2, current, strlen(current));
    r = write(2, "\n", 1);
    (void)r;
}

static void on_abort(int sig)
{
    say_current();
    signal(sig, SIG_DFL);
    raise(sig);
}

static void run(const char *name, const unsigned char *p, size_t n)
{
    snprintf(current, sizeof current, "%s", name);
    if (verbose)
        fprintf(stderr, "replay: %s (%zu bytes)\n", name, n);
    LLVMFuzzerTestOneInput(p, n);
}

static int read_file(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f) {
        fprintf(stderr, "replay: %s: %s\n", path, strerror(errno));
        return -1;
    }
    unsigned char *p = NULL;
    size_t n = 0, cap = 0;
    for (;;) {
        if (n == cap) {
            cap = cap ? cap * 2 : 4096;
            unsigned char *q = realloc(p, cap);
            if (!q) {
                free(p);
                fclose(f);
                return -1;
            }
            p = q;
        }
        size_t k = fread(p + n, 1, cap - n, f);
        n += k;
        if (k == 0)
            break;
    }
    fclose(f);
    if (ninputs == cap_inputs) {
        cap_inputs = cap_inputs ? cap_inputs * 2 : 64;
        inputs = realloc(inputs, cap_inputs * sizeof *inputs);
        if (!inputs)
            return -1;
    }
    inputs[ninputs++] = (struct input){p, n};
    run(path, p, n);
    return 0;
}

static int by_name(const struct dirent **a, const struct dirent **b)
{
    return strcmp((*a)->d_name, (*b)->d_name);
}

static int read_path(const char *path)
{
    struct stat st;
    if (stat(path, &st) < 0) {
        fprintf(stderr, "replay: %s: %s\n", path, strerror(errno));
        return -1;
    }
    if (!S_ISDIR(st.st_mode))
        return read_file(path);
    struct dirent **names;
    int n = scandir(path, &names, NULL, by_name);
    if (n < 0) {
        fprintf(stderr, "replay: %s: %s\n", path, strerror(errno));
        return -1;
    }
    int r = 0;
    for (int i = 0; i < n; i++) {
        if (names[i]->d_name[0] != '.' && r == 0) {
            char full[4096];
            snprintf(full, sizeof full, "%s/%s", path, names[i]->d_name);
            r = read_path(full);
        }
        free(names[i]);
    }
    free(names);
    return r;
}

static uint64_t rng = 1, seed = 1;

static uint64_t next_random(void)
{
    return rng_xorshift64(&rng);
}

int main(int argc, char **argv)
{
    long count = 0;
    signal(SIGABRT, on_abort);
    if (__sanitizer_set_death_callback)
        __sanitizer_set_death_callback(say_current);
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "-v") == 0) {
            verbose = 1;
        } else if (strcmp(argv[i], "-r") == 0 && i + 1 < argc) {
            count = strtol(argv[++i], NULL, 10);
        } else if (strcmp(argv[i], "-s") == 0 && i + 1 < argc) {
            seed = strtoull(argv[++i], NULL, 10);
            rng = seed | 1;
        } else {
            if (read_path(argv[i]) < 0)
                return 1;
        }
    }
    size_t before = ninputs;
    unsigned char *buf = malloc(RANDOM_MAX_LEN);
    if (!buf)
        return 1;
    for (long k = 0; k < count; k++) {
        size_t n;
        if (before > 0 && (k & 1)) {
            /* A stored input with a few bytes changed. */
            const struct input *in = &inputs[next_random() % before];
            n = in->n < RANDOM_MAX_LEN ? in->n : RANDOM_MAX_LEN;
            memcpy(buf, in->p, n);
            for (int m = 0; n && m < 1 + (int)(next_random() % 8); m++)
                buf[next_random() % n] = (unsigned char)next_random();
        } else {
            n = next_random() % (k % 16 == 0 ? RANDOM_MAX_LEN : 256);
            for (size_t j = 0; j < n; j++)
                buf[j] = (unsigned char)(next_random() >> 24);
        }
        char name[64];
        snprintf(name, sizeof name, "random #%ld of -s %llu", k,
                 (unsigned long long)seed);
        run(name, buf, n);
    }
    fprintf(stderr, "replay: %zu stored inputs and %ld random ones passed\n",
            before, count);
    for (size_t i = 0; i < ninputs; i++)
        free(inputs[i].p);
    free(inputs);
    free(buf);
    return 0;
}

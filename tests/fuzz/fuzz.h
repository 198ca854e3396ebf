/*
 * fuzz.h - what the fuzz targets of tests/fuzz/ share.
 *
 * Each fuzz_NAME.c defines LLVMFuzzerTestOneInput() and nothing else that
 * is visible.  It is linked two ways (see the Makefile):
 *
 *  - with libFuzzer (clang -fsanitize=fuzzer,address,undefined) by
 *    `make fuzz`, which mutates inputs for FUZZ_SECONDS per target;
 *  - with replay.c and the normal compiler by `make test`, which runs every
 *    input of tests/fuzz/corpus/NAME/ and tests/fuzz/regress/NAME/ (and a
 *    batch of deterministic pseudo-random ones) through the same function,
 *    so a crash once found stays fixed without needing a fuzzer in CI.
 *
 * A broken invariant is reported with CHECK(), which prints what failed and
 * aborts: libFuzzer then saves the input as a crash artifact, and the replay
 * driver fails.
 */
#ifndef W3D_FUZZ_H
#define W3D_FUZZ_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/*
 * The oracle code of a target (an interpreter, the comparisons of whole
 * frames) is marked NO_COVERAGE: libFuzzer's comparison tracing in those
 * loops costs several times the code under test, and their branches say
 * nothing about the code under test.  Only clang knows the attribute.
 */
#if defined(__clang__)
#define NO_COVERAGE __attribute__((no_sanitize("coverage")))
#else
#define NO_COVERAGE
#endif

#define CHECK(cond, ...)                                                     \
    do {                                                                     \
        if (!(cond)) {                                                       \
            fprintf(stderr, "%s:%d: invariant broken: %s: ", __FILE__,      \
                    __LINE__, #cond);                                        \
            fprintf(stderr, __VA_ARGS__);                                    \
            fputc('\n', stderr);                                             \
            abort();                                                         \
        }                                                                    \
    } while (0)

#endif

/*
 * attack.h - the measuring side of the hostile tests (test_hostile.c,
 * test_ssh_hostile.c): an ordinary telnet player A joins a running
 * w3d-server and turns continuously while the test counts the frames it
 * receives, first alone (the baseline), then while an attack runs; A must
 * keep at least 70% of its baseline rate, and afterwards the server's
 * descriptors must be back to the count before the attack, its resident
 * memory too (within ATTACK_RSS_SLACK_KIB; not under ASan, whose
 * quarantine holds freed memory on purpose: LeakSanitizer checks for
 * leaks at exit instead).
 *
 * The attack itself is the test's: a step function that A's loop calls
 * between its pumps, so that one thread of the test plays everyone and
 * each run does the same things in the same order.  Every wait is bounded
 * in time.  A failed check is a Criterion assertion: these helpers are for
 * Criterion tests only.
 *
 * Memory: nothing is allocated; the structs are the caller's.
 *
 * From tests/integration, include it as "../lib/attack.h" (files in
 * tests/lib use "attack.h").
 */
#ifndef W3D_TESTS_ATTACK_H
#define W3D_TESTS_ATTACK_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "tclient.h"

enum {
    ATTACK_MEASURE_MS = 1500,    /* each measurement of A's frame rate */
    ATTACK_RSS_SLACK_KIB = 4096  /* RSS may stay this much above the
                                  * baseline */
};

/* What one hostile step does; called between A's pumps, about every
 * 33 ms, with the time (tclient_now_ms()). */
typedef void attack_step_fn(void *ctx, int64_t ms);

/* The frames A receives over ms milliseconds while it turns (one key per
 * 33 ms, a tick's worth), with step(ctx, now) run between its pumps (step
 * may be NULL).  Fails if the server closed A. */
uint64_t attack_frames_while(struct tclient *a, int ms, attack_step_fn *step,
                             void *ctx);

/* A alone, then under attack (frames over the same time): the baseline
 * must be more than 10 frames and the attacked rate at least 70% of it;
 * `what` names the attack in the failure. */
void attack_assert_rate_held(uint64_t alone, uint64_t attacked,
                             const char *what);

/* The server's resources, before the attack and after it. */
struct attack_usage {
    int fds;                  /* open descriptors (tserver_fds()) */
    long rss;                 /* resident memory, KiB (tserver_rss_kib()) */
};

struct attack_usage attack_usage_now(const struct tserver *s);

/* Wait up to 8 s (keeping A busy) until the server's descriptors are back
 * to u0.fds, then compare the memory: fails if either is not back. */
void attack_assert_recovered(const struct tserver *s, struct tclient *a,
                             struct attack_usage u0);

/* A joins over telnet with an 80x24 screen and must get a frame that
 * shows it alone ("Online=1") within 5 s. */
void attack_join(const struct tserver *s, struct tclient *a);

/* Every attack scenario begins the same way: A joins (attack_join()), the
 * server's resources are noted in *u0, and A's frames are counted over
 * ATTACK_MEASURE_MS with nobody attacking (the return value, for
 * attack_assert_rate_held()).  The server's log is not read. */
uint64_t attack_join_and_measure(const struct tserver *s, struct tclient *a,
                                 struct attack_usage *u0);

/* ... and ends the same way: the server back to u0
 * (attack_assert_recovered()), A leaves, and stop() (the test's own) stops
 * the server and checks that it exited cleanly. */
void attack_leave_recovered(const struct tserver *s, struct tclient *a,
                            struct attack_usage u0, void (*stop)(void));

/* Wait (A turning) until the log holds `want` occurrences of needle after
 * byte `from`; true if it does within timeout_ms. */
bool attack_wait_log_count(struct tserver *s, struct tclient *a,
                           const char *needle, size_t from, int want,
                           int timeout_ms);

#endif

/*
 * test_threads.c - the frame pool (server/pool.h) and what w3d-server's
 * --threads rests on: frames made on any number of workers leave the world
 * bit for bit as one thread leaves it, and every client gets the same
 * bytes.  The reference is the pool of one worker, which is a plain loop
 * on the calling thread (no thread is created).
 */
#include <criterion/criterion.h>
#include <ev.h>
#include <pthread.h>
#include <stdatomic.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "../lib/crowd.h"
#include "pool.h"

enum { ITEMS = 1000, BATCHES = 50, WORKERS = 4 };

struct count {
    int runs[ITEMS];
    atomic_int bad_worker;
    atomic_int by_worker[WORKERS];
};

static void count_job(void *ctx, int worker, int item)
{
    struct count *c = ctx;
    c->runs[item]++; /* each item is one job's alone */
    if (worker < 0 || worker >= WORKERS)
        atomic_fetch_add(&c->bad_worker, 1);
    else
        atomic_fetch_add(&c->by_worker[worker], 1);
}

Test(pool, runs_every_job_exactly_once_per_batch)
{
    struct pool *p = pool_open(WORKERS);
    cr_assert_not_null(p);
    cr_assert_eq(pool_threads(p), WORKERS);
    static struct count c;
    for (int b = 0; b < BATCHES; b++)
        pool_run(p, b % 2 ? ITEMS : b % 7, count_job, &c);
    pool_close(p);
    int want_small[ITEMS] = {0};
    for (int b = 0; b < BATCHES; b += 2)
        for (int i = 0; i < b % 7; i++)
            want_small[i]++;
    for (int i = 0; i < ITEMS; i++)
        cr_assert_eq(c.runs[i], BATCHES / 2 + want_small[i],
                     "item %d ran %d times", i, c.runs[i]);
    cr_assert_eq(atomic_load(&c.bad_worker), 0);
}

Test(pool, one_thread_is_the_caller)
{
    struct pool *p = pool_open(1);
    cr_assert_not_null(p);
    static struct count c;
    pool_run(p, ITEMS, count_job, &c);
    pool_close(p);
    cr_assert_eq(atomic_load(&c.by_worker[0]), ITEMS);
    cr_assert_null(pool_open(0));
}

/* A read watcher on a worker's loop: what the server's connections are. */
struct watch {
    ev_io w;
    int fd;
    atomic_int reads;
    pthread_t on;     /* the thread it ran on */
};

static void on_pipe(struct ev_loop *loop, ev_io *w, int revents)
{
    (void)loop, (void)revents;
    struct watch *x = w->data;
    char b[16];
    if (read(x->fd, b, sizeof b) > 0) {
        x->on = pthread_self();
        atomic_fetch_add(&x->reads, 1);
    }
}

static void nap(int ms)
{
    struct timespec t = {0, ms * 1000000L};
    nanosleep(&t, NULL);
}

/* A watcher started on worker 1's loop while the workers are parked runs
 * on that worker once they go on, and never while they are parked (a
 * parked worker touches nothing). */
Test(pool, a_worker_loop_runs_its_watchers_between_stops_only)
{
    struct pool *p = pool_open(3);
    cr_assert_not_null(p);
    cr_assert_null(pool_loop(p, 0));
    cr_assert_null(pool_loop(p, 3));
    int fds[2];
    cr_assert_eq(pipe(fds), 0);
    static struct watch x;
    x.fd = fds[0];
    ev_io_init(&x.w, on_pipe, fds[0], EV_READ);
    x.w.data = &x;
    pool_stop(p);
    pool_stop(p); /* (already parked: nothing) */
    ev_io_start(pool_loop(p, 1), &x.w);
    cr_assert_eq(write(fds[1], "a", 1), 1);
    nap(50);
    cr_assert_eq(atomic_load(&x.reads), 0, "a parked worker ran a watcher");
    pool_go(p);
    for (int i = 0; i < 200 && atomic_load(&x.reads) == 0; i++)
        nap(5);
    cr_assert_eq(atomic_load(&x.reads), 1);
    /* Many stops and goes in a row, with batches between: none lost. */
    static struct count c;
    for (int k = 0; k < 200; k++) {
        pool_stop(p);
        pool_run(p, 10, count_job, &c);
        pool_go(p);
    }
    for (int i = 0; i < 10; i++)
        cr_assert_eq(c.runs[i], 200);
    pool_stop(p);
    cr_assert(!pthread_equal(x.on, pthread_self()));
    ev_io_stop(pool_loop(p, 1), &x.w);
    pool_go(p);
    pool_close(p);
    close(fds[0]);
    close(fds[1]);
}

enum { CLIENTS = 12, BOTS = 5, TICKS = 240, SEED = 7 };

/* TICKS ticks of a crowd (CLIENTS scripted players, BOTS bots) with its
 * frames on `threads` workers: the world's digest after every tick, and
 * the digest of every frame byte at the end. */
static uint64_t run(int threads, uint64_t world[TICKS], uint64_t *frames)
{
    struct crowd c;
    cr_assert_eq(crowd_open(&c, CLIENTS, BOTS, 80, 24, SEED, CROWD_MIX,
                            threads), 0);
    struct pool *p = pool_open(threads);
    cr_assert_not_null(p);
    for (int t = 0; t < TICKS; t++) {
        crowd_step(&c, p);
        world[t] = crowd_world_digest(&c);
    }
    *frames = crowd_frames_digest(&c);
    uint64_t made = c.frames;
    pool_close(p);
    crowd_close(&c);
    return made;
}

Test(threads, the_world_and_the_frames_are_the_same_for_any_thread_count)
{
    static uint64_t ref[TICKS], got[TICKS];
    uint64_t ref_frames, got_frames;
    uint64_t ref_made = run(1, ref, &ref_frames);
    cr_assert_gt(ref_made, (uint64_t)CLIENTS * TICKS / 4,
                 "the script hardly made frames: %llu",
                 (unsigned long long)ref_made);
    /* The world moved (bots and players): a digest that stood still would
     * compare nothing. */
    cr_assert_neq(ref[0], ref[TICKS - 1]);
    for (int threads = 2; threads <= 4; threads++) {
        uint64_t made = run(threads, got, &got_frames);
        for (int t = 0; t < TICKS; t++)
            cr_assert_eq(got[t], ref[t], "threads=%d: the world differs "
                         "after tick %d", threads, t + 1);
        cr_assert_eq(made, ref_made, "threads=%d: %llu frames, not %llu",
                     threads, (unsigned long long)made,
                     (unsigned long long)ref_made);
        cr_assert_eq(got_frames, ref_frames,
                     "threads=%d: the frames' bytes differ", threads);
    }
}

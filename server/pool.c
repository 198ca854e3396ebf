/*
 * pool.c - the worker threads of pool.h.
 *
 * Each worker runs ev_run() on its own loop, which has one ev_async
 * watcher besides whatever the caller puts there.  pool_stop() raises the
 * stop generation and wakes every loop's ev_async; each worker, in that
 * watcher's callback, counts itself parked and waits on a condition
 * variable: for a batch (a new job generation: it takes items from the
 * atomic counter until none are left, and the last one to finish
 * signals the caller, which has been taking items as well) or for
 * pool_go(), which sets the go generation to the stop generation it
 * releases.  A worker released while a newer stop is already asked for
 * parks again in the same callback, so a wake-up that libev folds into
 * one (ev_async coalesces) is never lost.  The mutex at every step is
 * what makes the callers' changes visible to the workers and theirs to
 * the caller.  Why not a POSIX barrier: it cannot be woken for shutdown,
 * and its waiters spin or sleep no better than a condition variable.
 */
#include "pool.h"

#include <ev.h>
#include <pthread.h>
#include <signal.h>
#include <stdatomic.h>
#include <stdbool.h>
#include <stdlib.h>

struct seat {
    struct pool *pool;
    int worker;
    struct ev_loop *loop;
    ev_async wake;
    unsigned long stop_seen; /* the stop generation it parked for */
    unsigned long job_seen;  /* the last batch it took part in */
};

struct pool {
    int threads;
    int started;             /* threads created */
    pthread_t *tids;
    struct seat *seats;
    pthread_mutex_t mu;
    pthread_cond_t go, done;
    unsigned long stop_gen;  /* pool_stop() calls */
    unsigned long go_gen;    /* the stop generation released last */
    unsigned long job_gen;   /* batches published */
    int parked;              /* workers parked for the current stop */
    int busy;                /* workers still in the current batch */
    bool stopped;            /* (the caller's own flag: parked now) */
    bool quit;
    pool_job *job;
    void *ctx;
    int n;
    atomic_int next;         /* the next item to hand out */
};

static void drain(struct pool *p, int worker)
{
    for (int i; (i = atomic_fetch_add_explicit(&p->next, 1,
                                               memory_order_relaxed)) < p->n;)
        p->job(p->ctx, worker, i);
}

/* The worker's ev_async: park while a stop is asked for, running the
 * batches published meanwhile; with the mutex held, returns it held. */
static void park(struct seat *s)
{
    struct pool *p = s->pool;
    while (!p->quit && s->stop_seen != p->stop_gen) {
        s->stop_seen = p->stop_gen;
        p->parked++;
        pthread_cond_signal(&p->done);
        while (!p->quit && p->go_gen != s->stop_seen) {
            if (s->job_seen != p->job_gen) {
                s->job_seen = p->job_gen;
                pthread_mutex_unlock(&p->mu);
                drain(p, s->worker);
                pthread_mutex_lock(&p->mu);
                if (--p->busy == 0)
                    pthread_cond_signal(&p->done);
                continue;
            }
            pthread_cond_wait(&p->go, &p->mu);
        }
    }
}

static void on_wake(struct ev_loop *loop, ev_async *w, int revents)
{
    (void)revents;
    struct seat *s = w->data;
    struct pool *p = s->pool;
    pthread_mutex_lock(&p->mu);
    park(s);
    bool quit = p->quit;
    pthread_mutex_unlock(&p->mu);
    if (quit)
        ev_break(loop, EVBREAK_ALL);
}

static void *work(void *arg)
{
    struct seat *s = arg;
    ev_run(s->loop, 0);
    return NULL;
}

struct pool *pool_open(int threads)
{
    if (threads < 1)
        return NULL;
    struct pool *p = calloc(1, sizeof *p);
    if (!p)
        return NULL;
    p->threads = threads;
    atomic_init(&p->next, 0);
    if (threads == 1)
        return p;
    p->tids = calloc((size_t)threads, sizeof *p->tids);
    p->seats = calloc((size_t)threads, sizeof *p->seats);
    if (!p->tids || !p->seats || pthread_mutex_init(&p->mu, NULL) != 0) {
        free(p->tids);
        free(p->seats);
        free(p);
        return NULL;
    }
    pthread_cond_init(&p->go, NULL);
    pthread_cond_init(&p->done, NULL);
    /* Signals stay with the main thread (libev's watchers): the workers
     * inherit a mask that blocks them all. */
    sigset_t all, old;
    sigfillset(&all);
    pthread_sigmask(SIG_SETMASK, &all, &old);
    for (int i = 1; i < threads; i++) {
        struct seat *s = &p->seats[i];
        *s = (struct seat){.pool = p, .worker = i};
        /* (no signal handling of its own: EVFLAG_NOSIGMASK) */
        s->loop = ev_loop_new(EVFLAG_AUTO | EVFLAG_NOSIGMASK);
        if (!s->loop)
            break;
        ev_async_init(&s->wake, on_wake);
        s->wake.data = s;
        ev_async_start(s->loop, &s->wake);
        if (pthread_create(&p->tids[i], NULL, work, s) != 0) {
            ev_loop_destroy(s->loop);
            s->loop = NULL;
            break;
        }
        p->started++;
    }
    pthread_sigmask(SIG_SETMASK, &old, NULL);
    if (p->started < threads - 1) {
        pool_close(p);
        return NULL;
    }
    return p;
}

struct ev_loop *pool_loop(const struct pool *p, int i)
{
    return i >= 1 && i < p->threads ? p->seats[i].loop : NULL;
}

void pool_stop(struct pool *p)
{
    if (p->threads == 1 || p->stopped)
        return;
    pthread_mutex_lock(&p->mu);
    p->stop_gen++;
    p->parked = 0;
    pthread_mutex_unlock(&p->mu);
    for (int i = 1; i < p->threads; i++)
        ev_async_send(p->seats[i].loop, &p->seats[i].wake);
    pthread_mutex_lock(&p->mu);
    while (p->parked < p->threads - 1)
        pthread_cond_wait(&p->done, &p->mu);
    pthread_mutex_unlock(&p->mu);
    p->stopped = true;
}

void pool_go(struct pool *p)
{
    if (!p->stopped)
        return;
    pthread_mutex_lock(&p->mu);
    p->go_gen = p->stop_gen;
    pthread_cond_broadcast(&p->go);
    pthread_mutex_unlock(&p->mu);
    p->stopped = false;
}

void pool_run(struct pool *p, int n, pool_job *job, void *ctx)
{
    if (p->threads == 1 || n <= 1) {
        for (int i = 0; i < n; i++)
            job(ctx, 0, i);
        return;
    }
    bool was_stopped = p->stopped;
    pool_stop(p);
    pthread_mutex_lock(&p->mu);
    p->job = job;
    p->ctx = ctx;
    p->n = n;
    atomic_store_explicit(&p->next, 0, memory_order_relaxed);
    p->busy = p->threads - 1;
    p->job_gen++;
    pthread_cond_broadcast(&p->go);
    pthread_mutex_unlock(&p->mu);
    drain(p, 0);
    pthread_mutex_lock(&p->mu);
    while (p->busy > 0)
        pthread_cond_wait(&p->done, &p->mu);
    pthread_mutex_unlock(&p->mu);
    if (!was_stopped)
        pool_go(p);
}

int pool_threads(const struct pool *p)
{
    return p->threads;
}

void pool_close(struct pool *p)
{
    if (!p)
        return;
    if (p->threads > 1) {
        pthread_mutex_lock(&p->mu);
        p->quit = true;
        pthread_cond_broadcast(&p->go);
        pthread_mutex_unlock(&p->mu);
        for (int i = 1; i <= p->started; i++)
            ev_async_send(p->seats[i].loop, &p->seats[i].wake);
        for (int i = 1; i <= p->started; i++) {
            pthread_join(p->tids[i], NULL);
            ev_loop_destroy(p->seats[i].loop);
        }
        pthread_cond_destroy(&p->go);
        pthread_cond_destroy(&p->done);
        pthread_mutex_destroy(&p->mu);
    }
    free(p->tids);
    free(p->seats);
    free(p);
}

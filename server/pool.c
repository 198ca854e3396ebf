/*
 * pool.c - the worker threads of pool.h.
 *
 * A batch is published under the mutex (job, ctx, n, the next item back
 * to 0) with a new generation number, and the sleeping workers are woken
 * with one broadcast; each then takes items from the atomic counter until
 * none are left, and the last one to finish signals the caller, which has
 * been taking items as well.  The mutex at both ends is what makes the
 * batch's inputs visible to the workers and their results to the caller.
 * Why not a POSIX barrier: it cannot be woken for shutdown, and its
 * waiters spin or sleep no better than a condition variable.
 */
#include "pool.h"

#include <pthread.h>
#include <signal.h>
#include <stdatomic.h>
#include <stdbool.h>
#include <stdlib.h>

struct seat {
    struct pool *pool;
    int worker;
};

struct pool {
    int threads;
    int started;             /* threads created */
    pthread_t *tids;
    struct seat *seats;
    pthread_mutex_t mu;
    pthread_cond_t go, done;
    unsigned long gen;       /* batches published */
    int busy;                /* workers still in the current batch */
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

static void *work(void *arg)
{
    struct seat *s = arg;
    struct pool *p = s->pool;
    unsigned long seen = 0;
    pthread_mutex_lock(&p->mu);
    for (;;) {
        while (p->gen == seen && !p->quit)
            pthread_cond_wait(&p->go, &p->mu);
        if (p->quit)
            break;
        seen = p->gen;
        pthread_mutex_unlock(&p->mu);
        drain(p, s->worker);
        pthread_mutex_lock(&p->mu);
        if (--p->busy == 0)
            pthread_cond_signal(&p->done);
    }
    pthread_mutex_unlock(&p->mu);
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
        p->seats[i] = (struct seat){.pool = p, .worker = i};
        if (pthread_create(&p->tids[i], NULL, work, &p->seats[i]) != 0)
            break;
        p->started++;
    }
    pthread_sigmask(SIG_SETMASK, &old, NULL);
    if (p->started < threads - 1) {
        pool_close(p);
        return NULL;
    }
    return p;
}

void pool_run(struct pool *p, int n, pool_job *job, void *ctx)
{
    if (p->threads == 1 || n <= 1) {
        for (int i = 0; i < n; i++)
            job(ctx, 0, i);
        return;
    }
    pthread_mutex_lock(&p->mu);
    p->job = job;
    p->ctx = ctx;
    p->n = n;
    atomic_store_explicit(&p->next, 0, memory_order_relaxed);
    p->busy = p->threads - 1;
    p->gen++;
    pthread_cond_broadcast(&p->go);
    pthread_mutex_unlock(&p->mu);
    drain(p, 0);
    pthread_mutex_lock(&p->mu);
    while (p->busy > 0)
        pthread_cond_wait(&p->done, &p->mu);
    pthread_mutex_unlock(&p->mu);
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
            pthread_join(p->tids[i], NULL);
        pthread_cond_destroy(&p->go);
        pthread_cond_destroy(&p->done);
        pthread_mutex_destroy(&p->mu);
    }
    free(p->tids);
    free(p->seats);
    free(p);
}

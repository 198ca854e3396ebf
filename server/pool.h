/*
 * pool.h - a fixed set of threads, each with its own libev loop, that run
 * one batch of independent jobs at a time when asked: w3d-server's
 * connections (each owned by one loop, which reads and writes it between
 * ticks) and frames of one tick (render, encode, send, one client each),
 * w3d-bench's threads figure and the tests of both.
 *
 * The caller is worker 0 (its own loop is its business) and takes jobs
 * too; the other threads-1 workers run their loops, pool_loop(p, i),
 * until pool_stop() parks them: each then sits in a callback of its loop,
 * touching nothing, so the caller may use every loop and everything the
 * loops' watchers own, as if it were single-threaded, until pool_go()
 * lets them run on.  pool_run() hands a batch out while they are parked.
 * Jobs are handed out one at a time, in order, to whichever worker is
 * free (an atomic counter), so a slow job does not hold back the rest.  A
 * job must touch only its own item's state and what every job only
 * reads; which worker runs which job varies from run to run, so anything
 * a job needs per worker (a scratch buffer) is indexed by the worker
 * number it is given.  The only locks are taken when the workers park,
 * run a batch and go on, never one per job or per watcher callback.
 *
 * With one thread nothing is created, pool_stop() and pool_go() do
 * nothing and pool_run() is a plain loop.
 */
#ifndef W3D_POOL_H
#define W3D_POOL_H

struct pool;
struct ev_loop;

/* Job `item` of a batch, run on worker `worker` (0..threads-1). */
typedef void pool_job(void *ctx, int worker, int item);

/* Start a pool of `threads` workers (1..: the caller and threads-1 new
 * threads, each running a new libev loop, which block every signal).
 * Returns it, or NULL (out of memory or threads; nothing left running). */
struct pool *pool_open(int threads);

/* Worker i's loop (1 <= i < threads).  Only while the workers are parked
 * may another thread start or stop its watchers. */
struct ev_loop *pool_loop(const struct pool *p, int i);

/* Park the workers: returns once each sits in its loop's callback, its
 * watchers' work and memory visible to the caller.  Nothing if parked. */
void pool_stop(struct pool *p);

/* Let the parked workers' loops run again (what the caller changed is
 * then visible to them).  Nothing if not parked. */
void pool_go(struct pool *p);

/* Run job(ctx, worker, i) for every i in [0, n), each exactly once, and
 * return when all have finished: what they wrote is then visible to the
 * caller.  Parks the workers for it unless they are parked already (then
 * they stay so).  Not reentrant. */
void pool_run(struct pool *p, int n, pool_job *job, void *ctx);

/* Its number of workers. */
int pool_threads(const struct pool *p);

/* Stop and join the threads, destroy their loops (watchers still on them
 * are simply dropped) and free the pool (NULL: nothing). */
void pool_close(struct pool *p);

#endif

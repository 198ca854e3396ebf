/*
 * pool.h - a fixed set of threads that run one batch of independent jobs
 * at a time: w3d-server's frames of one tick (render, encode, send, one
 * client each), w3d-bench's threads figure and the tests of both.
 *
 * The caller is worker 0 and takes jobs too; the other threads-1 workers
 * are threads that sleep between batches.  Jobs are handed out one at a
 * time, in order, to whichever worker is free (an atomic counter), so a
 * slow job does not hold back the rest.  A job must touch only its own
 * item's state and what every job only reads; which worker runs which job
 * varies from run to run, so anything a job needs per worker (a scratch
 * buffer) is indexed by the worker number it is given.  The only locks
 * are the batch's start and end, never one per job.
 *
 * With one thread nothing is created and pool_run() is a plain loop.
 */
#ifndef W3D_POOL_H
#define W3D_POOL_H

struct pool;

/* Job `item` of a batch, run on worker `worker` (0..threads-1). */
typedef void pool_job(void *ctx, int worker, int item);

/* Start a pool of `threads` workers (1..: the caller and threads-1 new
 * threads, which block every signal).  Returns it, or NULL (out of memory
 * or threads; nothing left running). */
struct pool *pool_open(int threads);

/* Run job(ctx, worker, i) for every i in [0, n), each exactly once, and
 * return when all have finished: what they wrote is then visible to the
 * caller.  Not reentrant. */
void pool_run(struct pool *p, int n, pool_job *job, void *ctx);

/* Its number of workers. */
int pool_threads(const struct pool *p);

/* Stop and join the threads and free the pool (NULL: nothing). */
void pool_close(struct pool *p);

#endif

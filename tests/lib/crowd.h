/*
 * crowd.h - a world with many sessions in one process, their frames made
 * on a frame pool (pool.h) as w3d-server's tick makes them, without
 * sockets: what tests/unit/test_threads.c checks for determinism across
 * thread counts and `w3d-bench threads` times.
 *
 * Each step: every client's scripted keys for the tick (session_input()),
 * session_tick(), world_step(), then on the calling thread the dirty
 * checks (session_dirty()), then the frames of the dirty clients on the
 * pool (session_frame() into the worker's own scratch, with its own sprite
 * scratch, and an FNV-1a hash of the bytes into the client's running
 * hash), then session_sent() for each, in client order.
 *
 * Memory: crowd_open() allocates everything; crowd_close() frees it.
 */
#ifndef W3D_TESTS_CROWD_H
#define W3D_TESTS_CROWD_H

#include <stdint.h>

#include "pool.h"
#include "session.h"

/* What the scripted players do. */
enum crowd_script {
    CROWD_TURN,   /* every client holds a turn key (all dirty every tick) */
    CROWD_MIX     /* turning, walking, strafing and idle clients, keys
                   * pressed and let go on a fixed schedule */
};

struct crowd_seat {
    struct sprite *sprites;
    struct session_scratch draw;
    unsigned char *scratch;
};

struct crowd {
    struct map map;
    struct world world;
    struct render_opts ropts;
    enum crowd_script script;
    int n;                    /* clients */
    struct session *s;        /* n sessions */
    uint64_t *hash;           /* n running hashes of their frames' bytes */
    int *batch, nbatch;       /* this step's dirty clients */
    struct crowd_seat *seats; /* one per worker of the pool */
    int nseats;
    size_t cap;               /* bytes of a seat's scratch */
    struct session_env env;
    uint64_t frames, bytes;   /* made so far */
};

/* A crowd on the built-in map: n clients of w x h of a 256-colour
 * terminal (TTYPE XTERM-256COLOR, no answer to the UTF-8 probe) and `bots`
 * bots, world seed `seed`, frames for pools of up to `threads` workers,
 * stepped one second (30 ticks) on one thread past the start.  Returns 0, or -1 (out of memory, no room: nothing left
 * allocated). */
int crowd_open(struct crowd *c, int n, int bots, int w, int h,
               uint64_t seed, enum crowd_script script, int threads);

/* One tick as above, the frames on pool p (pool_threads(p) <= threads):
 * crowd_prepare() (the keys, the world step, the dirty checks: what the
 * server's main thread does alone), then crowd_frames(). */
void crowd_step(struct crowd *c, struct pool *p);
void crowd_prepare(struct crowd *c);
void crowd_frames(struct crowd *c, struct pool *p);

/* A digest of the world's state: every player's place, heading, keys'
 * effect and score, the tick, the generator and the doors. */
uint64_t crowd_world_digest(const struct crowd *c);

/* A digest of every frame byte each client got so far, in client order. */
uint64_t crowd_frames_digest(const struct crowd *c);

void crowd_close(struct crowd *c);

#endif

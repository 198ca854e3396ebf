/*
 * holdsim.h - scripted key timings through the key tracker and the world,
 * tick by tick, as the server runs them: for the hold-model tests and the
 * `w3d-bench hold` figures (docs/world.md "Held keys").
 *
 * One player stands in the middle of an open 64 x 64 room facing east.  Its
 * key events, each at its own time in seconds, go to a tracker (hold_key());
 * after each one the tracker's state at that time goes to the world
 * (hold_input(), world_input()), as session_input() does.  The world steps
 * at k / tick_hz, k = 1, 2, ...; events at a tick's time come before it.
 *
 * Memory: nothing is kept between calls; holdsim_run() allocates the map
 * and the world and frees them before it returns.
 */
#ifndef W3D_TEST_HOLDSIM_H
#define W3D_TEST_HOLDSIM_H

#include <stdbool.h>

#include "w3d/hold.h"
#include "w3d/world.h"

struct holdsim_event {
    double t;          /* seconds */
    enum cmd c;
    enum hold_event e;
};

struct holdsim {
    const struct world_config *world; /* NULL: the defaults */
    const struct hold_config *hold;   /* NULL: the defaults */
    double seconds;    /* ticks up to this time (0: the last event + 2 s) */
    bool every_tick;   /* also give the world the tracker's state before
                        * every tick, not only after events */
    /* Called after every tick with the player and the heading change of
     * that tick (angle units, -1800..1799), or NULL. */
    void (*tick)(void *ctx, const struct player *p, int turned);
    void *ctx;
};

struct holdsim_out {
    double dx, dy;     /* where the player ended, from where it started */
    long turned;       /* sum of the heading changes, angle units (+ right) */
    long ticks;        /* ticks stepped */
    long moving;       /* ticks in which it walked */
    struct player end; /* the player at the end, for bit-for-bit checks */
};

/* Run the events ev[0..n-1] (in time order) through the tracker and the
 * world.  Returns 0, or -1 if the setup failed or an event was refused. */
int holdsim_run(const struct holdsim *sim, const struct holdsim_event *ev,
                int n, struct holdsim_out *out);

/*
 * Append to ev[*n..cap) the events of one key held from t0 for `hold`
 * seconds on a terminal without releases: a byte at t0, then one at
 * t0 + delay + k / rate for every k >= 0 before t0 + hold.  Returns 0, or
 * -1 if ev is full.
 */
int holdsim_typed(struct holdsim_event *ev, int *n, int cap, enum cmd c,
                  double t0, double hold, double delay, double rate);

/* The same with the kitty keyboard protocol: HOLD_PRESS at t0, HOLD_REPEAT
 * where the bytes would be, HOLD_RELEASE at t0 + hold. */
int holdsim_kitty(struct holdsim_event *ev, int *n, int cap, enum cmd c,
                  double t0, double hold, double delay, double rate);

/* `count` bytes of c from t0, `spacing` seconds apart (a burst). */
int holdsim_burst(struct holdsim_event *ev, int *n, int cap, enum cmd c,
                  double t0, int count, double spacing);

/* Sort ev[0..n-1] by time, keeping the order of equal times. */
void holdsim_sort(struct holdsim_event *ev, int n);

#endif

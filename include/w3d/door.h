/*
 * door.h - doors: walls that slide aside, on the world's fixed tick.
 *
 * A door cell (MAP_DOOR, map.h) sits between two walls on opposite sides.
 * Its door is a thin plane through the middle of the cell, in line with
 * those two walls, that slides sideways into one of them as it opens
 * (docs/raycasting.md has the picture, docs/world.md the rules):
 *
 *   - walls west and east (map_door_we()): the plane y = cy + 1/2; the door
 *     covers x in [cx + f, cx + 1] and slides east, into the wall (cx+1, cy);
 *   - walls north and south: the plane x = cx + 1/2; the door covers y in
 *     [cy + f, cy + 1] and slides south, into the wall (cx, cy+1);
 *
 * where f = pos / DOOR_STEPS is how far open it is, 0 closed, 1 open.  The
 * covered part is the door's "closed part"; a fully open door (f = 1) has
 * none, not even the point at the wall.  Positions are integers, so every
 * f and every cx + f is exact in double.
 *
 * The map is immutable and shared; the door positions are state of the
 * world (world.h), passed to the ray cast (raycast.h) and to the collision
 * helpers below as an array indexed by door number (map_door_index()), or
 * NULL for "every door closed".
 *
 * State machine (door_step() once per tick, door_open() on demand):
 *
 *   CLOSED  --door_open()------------------------------------>  OPENING
 *   OPENING --pos reaches DOOR_STEPS------------------------->  OPEN
 *   OPEN    --wait ticks over, nobody in the cell------------>  CLOSING
 *   CLOSING --pos reaches 0---------------------------------->  CLOSED
 *   CLOSING --someone in the cell, or door_open()------------>  OPENING
 *   OPEN    --door_open(): waits its full time again
 *
 * All functions are pure and allocation-free.
 */
#ifndef W3D_DOOR_H
#define W3D_DOOR_H

#include <stdbool.h>
#include <stdint.h>

#include "w3d/map.h"

enum {
    /* Positions of a door from closed (0) to open (DOOR_STEPS).  A power of
     * two, so pos / DOOR_STEPS is exact; large enough that a travel of n
     * ticks takes exactly n ticks for every n <= 1024 (door_timing_init). */
    DOOR_STEPS = 1 << 20
};

/* The longest travel or wait accepted, seconds. */
#define DOOR_SECONDS_MAX 3600.0

enum door_state { DOOR_CLOSED, DOOR_OPENING, DOOR_OPEN, DOOR_CLOSING };

struct door {
    enum door_state state;
    int pos;          /* 0 (closed) .. DOOR_STEPS (open) */
    int wait;         /* while DOOR_OPEN: ticks left before it may close */
    uint64_t changed; /* last tick at which pos changed (0: never) */
};

/* A door's speeds and wait, in ticks, from times in seconds. */
struct door_timing {
    int open_speed;  /* steps per tick while opening */
    int close_speed; /* steps per tick while closing */
    int wait_ticks;  /* ticks a door stays fully open before closing */
};

/*
 * Work out the timing for a world ticking tick_hz times a second: a door
 * opens in open_s seconds, stays open wait_s seconds (then closes as soon
 * as nobody is in its cell) and closes in close_s seconds.  Each time is
 * rounded to whole ticks, travels to at least one tick; a travel of n ticks
 * moves ceil(DOOR_STEPS / n) steps a tick, which takes exactly n ticks for
 * n <= 1024 (and at most n^2 / DOOR_STEPS ticks fewer beyond).
 * Returns 0, or -1 (t untouched) if tick_hz < 1, a travel time is not in
 * (0, DOOR_SECONDS_MAX] or the wait not in [0, DOOR_SECONDS_MAX].
 */
int door_timing_init(struct door_timing *t, int tick_hz, double open_s,
                     double wait_s, double close_s);

/* Ask the door to open (a player used it or walked into it): a closed or
 * closing door starts opening, an open one waits its full time again, an
 * opening one goes on.  Returns true if the door was closed before. */
bool door_open(struct door *d, const struct door_timing *t);

/* Advance the door one tick (the world's tick number `tick`, recorded in
 * d->changed when the position changes).  `occupied`: some player's body
 * overlaps the door's cell; then an open door does not start closing and
 * a closing one opens again. */
void door_step(struct door *d, const struct door_timing *t, bool occupied,
               uint64_t tick);

/* How far open a position is, pos / DOOR_STEPS, exactly. */
static inline double door_fraction(int pos)
{
    return (double)pos / DOOR_STEPS;
}

/* The closed part of a door, as a segment. */
struct door_span {
    int plane_axis; /* 1: the plane is y = at (walls west and east), the
                     * closed part x in [lo, hi]; 0: the plane is x = at,
                     * the closed part y in [lo, hi] */
    double at;      /* cell + 1/2 */
    double lo, hi;  /* cell + pos / DOOR_STEPS .. cell + 1 */
    int id;         /* the door's number */
};

/* The closed part of the door at (cx, cy) (doors: the positions by door
 * number, NULL = all closed).  False when the cell is not a door or the
 * door is fully open. */
bool door_span_at(const struct map *m, const struct door *doors, long cx,
                  long cy, struct door_span *s);

/*
 * Collision: a player's body is the square [x - r, x + r] x [y - r, y + r];
 * it overlaps a closed part when it reaches strictly over the plane
 * (y - r < at < y + r for a plane y = at) and strictly into [lo, hi] on the
 * other axis.  The closed part has no thickness: touching it is allowed,
 * as with walls.
 */

/* Whether the square overlaps the closed part of any door. */
bool door_blocks(const struct map *m, const struct door *doors, double x,
                 double y, double r);

/*
 * The square at `a` on `axis` (0: x, 1: y) and `b` on the other, moving to
 * `na` along the axis: the first closed part its front edge would reach
 * over.  Returns true and sets *edge to the coordinate along the axis at
 * which the front edge meets it (the square stops with a + r at most *edge
 * moving up, a - r at least *edge moving down) and *id to the door number;
 * false when the move meets no door.  A closed part the square already
 * overlaps is ignored.
 */
bool door_first_edge(const struct map *m, const struct door *doors, int axis,
                     double a, double b, double na, double r, double *edge,
                     int *id);

#endif

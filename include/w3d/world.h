/*
 * world.h - the shared world: players on one map, moved by commands on a
 * fixed simulation tick.
 *
 * Input is data.  A connection turns key presses into commands with
 * world_command(); world_step() applies them, one tick at a time, never
 * according to wall-clock time, so a stalled server cannot make a player
 * tunnel through a wall, and the same commands from the same start give the
 * same world bit for bit.
 *
 * A player is an axis-aligned square of half-side `radius` (its "radius")
 * centred on (x, y).  It never overlaps a wall cell, never leaves the map and
 * never overlaps another player: a move that would is shortened to touch, and
 * the part of it along the other axis still happens (sliding along walls).
 *
 * Doors (door.h): the world keeps the position of every door of the map and
 * moves them on the tick.  A player opens a door with world_use() or by
 * walking into it; an open door closes by itself after a while, never onto
 * a player.  Its closed part blocks like a wall, so a player slides along a
 * closed door and passes a half-open one where it is open.
 *
 * Memory: world_init() allocates the player table (cfg.capacity entries)
 * and the door table (map->door_count entries), world_free() releases
 * them.  The world borrows the map: it must outlive the world and must not
 * change.
 */
#ifndef W3D_WORLD_H
#define W3D_WORLD_H

#include <stdbool.h>
#include <stdint.h>

#include "w3d/door.h"
#include "w3d/map.h"

/* A command is one key press worth of intent. */
enum cmd {
    CMD_FORWARD,
    CMD_BACK,
    CMD_STRAFE_LEFT,
    CMD_STRAFE_RIGHT,
    CMD_TURN_LEFT,
    CMD_TURN_RIGHT,
    CMD_COUNT
};

enum {
    WORLD_CAPACITY_MIN = 1,
    WORLD_CAPACITY_DEFAULT = 64,
    WORLD_CAPACITY_MAX = 65536,
    WORLD_TICK_HZ_DEFAULT = 30, /* ticks per second (the server's --tick-hz) */
    WORLD_TICK_HZ_MAX = 1000
};

/* The farthest a player may reach to use a door (world_use()), map units. */
#define WORLD_USE_REACH_MAX 16.0

/* Symbols players are known by, in slot order: slot i shows
 * WORLD_LETTERS[i % (sizeof WORLD_LETTERS - 1)]. */
#define WORLD_LETTERS "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789"

struct world_config {
    int capacity;     /* most players at once (WORLD_CAPACITY_MIN..MAX) */
    double radius;    /* half side of a player's square, map units (0.2) */
    double move_step; /* distance of one move command, map units (0.15);
                       * must be below 1 - 2*radius */
    int turn_step;    /* angle units of one turn command (40 = 4 degrees) */
    int queue_max;    /* presses of one command that may wait for later
                       * ticks; more are dropped (3) */
    uint64_t seed;    /* seeds spawn tie-breaks and initial headings */
    int tick_hz;      /* ticks per second, to turn the times below into
                       * ticks (30; 1..WORLD_TICK_HZ_MAX) */
    double door_open_time;  /* seconds a door takes to open (1.0) */
    double door_wait_time;  /* seconds it stays open before closing, when
                             * nobody is in its cell (4.0; may be 0) */
    double door_close_time; /* seconds it takes to close (1.0) */
    double use_reach; /* how far ahead world_use() finds a door's plane,
                       * from the player's centre, map units (1.5; at most
                       * WORLD_USE_REACH_MAX) */
};

struct player {
    bool active;      /* slot in use */
    char letter;      /* from WORLD_LETTERS, by slot */
    double x, y;      /* centre, map coordinates */
    int heading;      /* angle units, see angle.h */
    unsigned char pending[CMD_COUNT]; /* queued presses per command */
    uint64_t joined;  /* tick at which the player joined */
    uint64_t moved;   /* last tick at which x, y or heading changed */
    uint64_t walked;  /* last tick at which x or y changed (what others
                       * can see of a player: it faces no one) */
};

struct world {
    const struct map *map;   /* borrowed */
    struct world_config cfg;
    struct player *players;  /* cfg.capacity slots, owned */
    int count;               /* active players */
    uint64_t tick;           /* ticks stepped so far */
    uint64_t rng;            /* private generator state (no global rand) */
    struct door *doors;      /* map->door_count doors by door number
                              * (door.h), all closed at first; owned, NULL
                              * for a map without doors.  Pass it to
                              * ray_cast_dda() for what players see. */
    struct door_timing door_timing; /* cfg's door times in ticks */
    uint64_t doors_changed;  /* last tick at which some door's pos changed
                              * (0: never); each door's own is its
                              * `changed` */
};

/* Fill *c with the defaults above. */
void world_config_default(struct world_config *c);

/* Set up an empty world on map m.  Returns 0, or negative if cfg is out of
 * range (nothing allocated) or memory runs out. */
int world_init(struct world *w, const struct map *m,
               const struct world_config *cfg);

/* Release the player table and zero *w. */
void world_free(struct world *w);

/*
 * Add a player.  It takes the lowest free slot (so letters are reused after a
 * leave) and spawns on an `S` cell if the map has any, else on any floor
 * cell: the candidate farthest from every other player where it does not
 * overlap anyone.  Returns the slot (>= 0), or -1 when the world is full or no
 * free place exists.
 */
int world_join(struct world *w);

/* Remove the player in slot id (no-op for an inactive slot). */
void world_leave(struct world *w, int id);

/* Queue one press of command c for player id; applied by world_step().
 * Returns 0, or -1 if it was dropped (queue full, bad id or command). */
int world_command(struct world *w, int id, enum cmd c);

/* Advance one tick: every active player, in slot order, applies at most one
 * queued press of each command (turns, then moves with collision; walking
 * into a door's closed part asks it to open); then every door that is not
 * closed moves one tick (door_step(), "occupied" when some player's square
 * overlaps its cell). */
void world_step(struct world *w);

/*
 * Player id uses the door it faces: the first door plane straight ahead
 * along its heading, within cfg.use_reach of its centre, whatever the
 * door's position (a ray cast as if every door were closed), is asked to
 * open now (door_open(): closed or closing doors start opening, an open one
 * waits its full time again).  Returns 0, or -1 if id is not active or no
 * door is within reach ahead.  The front end calls it for the E key.
 */
int world_use(struct world *w, int id);

/* The door at (cx, cy), or NULL if that cell is not a door. */
const struct door *world_door_at(const struct world *w, long cx, long cy);

/* The player in slot id, or NULL if out of range or inactive. */
const struct player *world_player(const struct world *w, int id);

/*
 * Put player id at (x, y) facing `heading` (angle units), as if it had
 * walked there: for tests, benchmarks and tools that set up a scene.
 * Returns 0, or -1 (nothing changed) if id is not active or the place is
 * off the map, overlaps a wall, a door's closed part or another player.
 */
int world_place(struct world *w, int id, double x, double y, int heading);

/* After setting players' x and y by hand (benchmarks that pose impossible
 * scenes do): make world_near_begin() see them where they now are.
 * world_step() does the same at the end of every tick. */
void world_reindex(struct world *w);

/*
 * The players near a point, without looking at the others: an iterator
 * over the active players whose centre lies within r on both axes of
 * (x, y), from a grid of the map the world keeps (as of the last
 * world_step(), world_join(), world_leave() or world_place()).  Any order.
 *
 *     struct world_near it;
 *     world_near_begin(w, x, y, r, &it);
 *     for (int id; (id = world_near_next(&it)) >= 0;)
 *         ...
 *
 * The world must not change while an iterator is in use.
 */
struct world_near {           /* iterator state, private */
    const struct world *w;
    double x, y, r;
    int gx0, gx1, gy0, gy1;   /* grid squares of the query box */
    int gx, gy, next;         /* current square, next player in it */
};
void world_near_begin(const struct world *w, double x, double y, double r,
                      struct world_near *it);
/* The next player's slot, or -1 when there are no more. */
int world_near_next(struct world_near *it);

#endif

/*
 * world.h - the shared world: players on one map, moved by their held keys
 * on a fixed simulation tick.
 *
 * Input is data.  A connection tells the world, with world_input(), which
 * commands a player holds and for how long that stays true without news
 * (struct player_input, made from key events by hold.h); world_step()
 * moves every player one tick at the configured speeds (units per second,
 * turned into a distance per tick with cfg.tick_hz), never according to
 * wall-clock time, so a stalled server cannot make a player tunnel through
 * a wall, and the same inputs from the same start give the same world bit
 * for bit.  docs/world.md "Held keys" describes the model.
 *
 * A player is an axis-aligned square of half-side `radius` (its "radius")
 * centred on (x, y).  It never overlaps a wall cell, never leaves the map and
 * never overlaps another player: a move that would is shortened to touch, and
 * the part of it along the other axis still happens (sliding along walls).
 *
 * Headings are integer angle units (angle.h).  Every turn of a tick is a
 * multiple of cfg.turn_grain, and a turn that ends settles on a multiple of
 * cfg.turn_tap, which divides the spacing of spawn headings (45 degrees):
 * every axis heading can be reached, exactly, from every spawn heading.
 *
 * Doors (door.h): the world keeps the position of every door of the map and
 * moves them on the tick.  A player opens a door with world_use() or by
 * walking into it; an open door closes by itself after a while, never onto
 * a player.  Its closed part blocks like a wall, so a player slides along a
 * closed door and passes a half-open one where it is open.
 *
 * The game (game.h): names, shots, scores, respawns, rounds and bots run
 * on the same tick, in w->game; world_step() runs its rules before the
 * players move, and a player that is out (hit, waiting to respawn) does
 * not move or use doors.
 *
 * Memory: world_init() allocates the player table (cfg.capacity entries),
 * the door table (map->door_count entries) and the game's table of
 * players, world_free() releases them.  The world borrows the map: it
 * must outlive the world and must not change.
 */
#ifndef W3D_WORLD_H
#define W3D_WORLD_H

#include <stdbool.h>
#include <stdint.h>

#include "w3d/door.h"
#include "w3d/game.h"
#include "w3d/map.h"

/* What a player can hold a key for. */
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
    WORLD_TICK_HZ_MIN = 1,
    WORLD_TICK_HZ_DEFAULT = 30,
    WORLD_TICK_HZ_MAX = 1000
};

/* How a command is held, as the key tracker (hold.h) sees it. */
enum input_state {
    INPUT_OFF,       /* not held */
    INPUT_TENTATIVE, /* pressed once, no repeat yet: a tap or the start of a
                      * hold, nobody can tell yet */
    INPUT_HELD       /* repeats are arriving, or the terminal reported the
                      * key down (kitty keyboard protocol) */
};

/* One player's input: for every command, its state and how long that state
 * lasts without another world_input() (then the command is off). */
struct player_input {
    unsigned char state[CMD_COUNT]; /* enum input_state */
    double lasts[CMD_COUNT];        /* seconds from now, > 0; INFINITY: until
                                     * the next world_input().  Ignored for
                                     * INPUT_OFF */
};

/* The farthest a player may reach to use a door (world_use()), map units. */
#define WORLD_USE_REACH_MAX 16.0

/* Symbols players are known by, in slot order: slot i shows
 * WORLD_LETTERS[i % (sizeof WORLD_LETTERS - 1)]. */
#define WORLD_LETTERS "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789"

struct world_config {
    int capacity;     /* most players at once (WORLD_CAPACITY_MIN..MAX) */
    double radius;    /* half side of a player's square, map units (0.2) */
    int tick_hz;      /* world_step() calls per second (30), WORLD_TICK_HZ_MIN..
                       * MAX; turns the speeds below into steps per tick */
    double walk_speed;   /* forward and back, map units per second (3.0) */
    double strafe_speed; /* sideways, map units per second (2.5) */
    double turn_speed;   /* degrees per second (120) */
    /* The fastest a player moves in a tick, (1 + catch_up) * the larger of
     * walk_speed and strafe_speed / tick_hz, must be below 1 - 2 * radius. */
    int turn_tap;     /* angle units one tap turns (30 = 3 degrees); a turn
                       * that ends settles on a multiple of it.  Must divide
                       * ANGLE_UNITS / 8 (the spacing of spawn headings) */
    int turn_grain;   /* angle units every tick's turn is a multiple of (10 =
                       * 1 degree); must divide turn_tap */
    double nudge;     /* seconds: every press moves at least this long, at
                       * full speed for walking, turn_tap's worth for turning
                       * (0.1); rounded to whole ticks, at least one */
    double ramp_up;   /* seconds from standing to full speed (0.1) */
    double ramp_down; /* seconds from full speed to standing (0.1) */
    double creep;     /* fraction of full speed while a press is tentative,
                       * after its nudge (0), 0..1 */
    double catch_up;  /* once a hold is confirmed, up to this much more than
                       * full speed (a fraction of it, 0.5) until the hold has
                       * gone as far as if it had moved at full speed from its
                       * press; 0..1 */
    uint64_t seed;    /* seeds spawn tie-breaks and initial headings */
    /* Doors, timed in seconds (tick_hz turns them into ticks). */
    double door_open_time;  /* seconds a door takes to open (1.0) */
    double door_wait_time;  /* seconds it stays open before closing, when
                             * nobody is in its cell (4.0; may be 0) */
    double door_close_time; /* seconds it takes to close (1.0) */
    double use_reach; /* how far ahead world_use() finds a door's plane,
                       * from the player's centre, map units (1.5; at most
                       * WORLD_USE_REACH_MAX) */
    struct game_config game; /* the game's rules (game.h) */
};

/* player_action.lease of an input that lasts until the next world_input() */
#define WORLD_LEASE_FOREVER UINT32_MAX

/* The world's state of one command of one player, kept by world_step()
 * (docs/world.md "Held keys"). */
struct player_action {
    unsigned char input; /* enum input_state in force */
    bool active;         /* moving on it: from the tick it came on until its
                          * ramp down has ended */
    uint16_t age;        /* ticks since it came on (saturates) */
    uint32_t lease;      /* ticks `input` still holds, or WORLD_LEASE_FOREVER */
    double level;        /* speed, a fraction of full speed, ramped */
    double owed;         /* ticks at full speed this press is behind a hold
                          * that moved from its first tick on */
};

struct player {
    bool active;      /* slot in use */
    char letter;      /* from WORLD_LETTERS, by slot */
    double x, y;      /* centre, map coordinates */
    int heading;      /* angle units, see angle.h */
    struct player_action act[CMD_COUNT]; /* what its keys are doing */
    double turn_rest; /* angle units turned but not yet applied: below the
                       * grain, carried to the next tick */
    signed char turn_dir; /* +1 right, -1 left: the way it last turned */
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
    struct game game;        /* the game (game.h) */
};

/* Fill *c with the defaults above. */
void world_config_default(struct world_config *c);

/* Set up an empty world on map m.  Returns 0, or negative if cfg is out of
 * range (nothing allocated) or memory runs out. */
int world_init(struct world *w, const struct map *m,
               const struct world_config *cfg);

/* Release the player, door and game tables and zero *w. */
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

/*
 * Move player id to a new place chosen by world_join()'s spawn rules, the
 * other players as they stand (itself left out), as if it had just
 * joined there: its spawn heading, nothing held.  The game respawns a
 * player that was hit this way.  Returns 0, or -1 (nothing changed) if id
 * is not active or no place is free.
 */
int world_respawn(struct world *w, int id);

/*
 * Set what player id holds, from the next world_step() on: in->state[c] for
 * in->lasts[c] seconds (rounded up to whole ticks), then off, unless another
 * call comes first.  The world keeps no copy of *in.  Call it whenever the
 * input changes (after each key event), or every tick.  Returns 0, or -1
 * (nothing changed) for a bad id, a state out of range or a NaN duration.
 */
int world_input(struct world *w, int id, const struct player_input *in);

/* Advance one tick: first the game's rules (game.h: rounds, respawns,
 * bots, shots); then every active player that is in, in slot order, turns
 * and then moves (with collision; walking into a door's closed part asks
 * it to open) by what its held commands give this tick; then every door
 * that is not closed moves one tick (door_step(), "occupied" when some
 * player's square overlaps its cell). */
void world_step(struct world *w);

/*
 * Player id uses the door it faces: the first door plane straight ahead
 * along its heading, within cfg.use_reach of its centre, whatever the
 * door's position (a ray cast as if every door were closed), is asked to
 * open now (door_open(): closed or closing doors start opening, an open one
 * waits its full time again).  Returns 0, or -1 if id is not active, is
 * out (game.h) or no door is within reach ahead.  The front end calls it
 * for the E key.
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

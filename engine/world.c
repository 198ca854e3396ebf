/*
 * world.c - players on a map, moved by their held keys on a fixed tick.
 *
 * Everything here is pure: no I/O, no clock, no rand(), no globals.  The
 * only randomness is the world's own splitmix64 generator (w->rng, seeded
 * from cfg.seed), used for spawn tie-breaks, initial headings and sampling
 * spawn candidates on huge maps, so the same config and the same inputs
 * give the same world bit for bit.  Time enters only as the tick rate of
 * the config: a speed in units per second becomes a step per tick.
 * docs/world.md explains the rules with diagrams; the comments below
 * explain the how.
 *
 * Memory.  world_init() makes ONE allocation, w->players, laid out as
 *
 *     struct player[capacity] | struct index | head[] | next[] | active[]
 *     | near_head[] | near_next[] | near_cell[] | pools
 *
 * The part after the player table is private to this file (the header has
 * no field for it, and keeping it in the same block means world_free()
 * stays "free the player table"):
 *
 *   - a bucket grid for player-player collision, rebuilt at the start of
 *     every tick from the players' positions (so a caller that moves a
 *     player by hand between ticks, as the tests do, cannot make it stale):
 *     the plane is cut into BUCKET_SIZE x BUCKET_SIZE squares hashed into
 *     `head` (a power of two of lists, linked through `next`);
 *   - the "near" grid for world_near_begin()/_next(): the map cut into
 *     NEAR_CELL-sized squares, a list of players per square (near_head,
 *     linked through near_next), each player's square remembered in
 *     near_cell so that leaving never depends on where the player stands
 *     now.  Rebuilt at the
 *     end of every tick; joins, leaves and world_place() keep it true in
 *     between;
 *   - the spawn candidate pools: the cells of the map players may appear on
 *     ('S' cells, and all floor cells), or a uniform random sample of at
 *     most SPAWN_POOL_MAX of them on huge maps, so that world_join() never
 *     scans a 4096 x 4096 map.
 *
 * Doors.  w->doors is a second allocation: map->door_count struct door, then
 * as many ints, the list of the doors that are not closed (in struct
 * index: door_active, door_nactive), so that a tick costs nothing for the
 * doors nobody opened.  The rules of one door are in door.c; here are the
 * world's parts: who is in a door's cell (the near grid), using a door
 * (world_use()), walking into one (slide()), and its closed part in
 * collision (door_first_edge(), door_blocks()).
 *
 * The game.  Its rules are in game.c and bot.c (game_int.h); the world
 * only calls them at fixed points: game_init()/game_free() with the
 * world, game_joined()/game_leaving() with a slot, game_tick() at the
 * start of world_step(), and it skips the players game_frozen() says are
 * out.  world_respawn() is the spawn rules of world_join() for a player
 * already in.
 */
#include "w3d/world.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "game_int.h"
#include "w3d/angle.h"
#include "w3d/raycast.h"

/* --- configuration constants ------------------------------------------------ */

static const double default_radius = 0.2;       /* map units */
static const double default_walk_speed = 3.0;   /* map units per second */
static const double default_strafe_speed = 2.5; /* map units per second */
static const double default_turn_speed = 120.0; /* degrees per second */
static const double default_nudge = 0.1;        /* seconds */
static const double default_ramp_up = 0.1;      /* seconds */
static const double default_ramp_down = 0.1;    /* seconds */
static const double default_creep = 0.0;        /* of full speed */
static const double default_catch_up = 0.5;     /* of full speed */
static const double catch_up_max = 1.0;         /* of full speed */
enum {
    DEFAULT_TURN_TAP = 30,   /* angle units (3 degrees) */
    DEFAULT_TURN_GRAIN = 10, /* angle units (1 degree) */
    UNITS_PER_DEGREE = ANGLE_UNITS / 360,
    SPAWN_SPACING = ANGLE_UNITS / 8, /* spawn headings: every 45 degrees */
    DEFAULT_SEED = 0x5eed,

    SPAWN_POOL_MAX = 65536,  /* spawn candidate cells kept, per kind */
    SPAWN_EVAL_MAX = 4096,   /* candidates scored by one join, at most */
    SPAWN_EVAL_MIN = 64,     /* ... and at least (if the pool has them) */
    SPAWN_WORK = 1 << 18,    /* candidate x player pairs one join may
                              * score; more players => fewer candidates */
    SPAWN_HEADINGS = ANGLE_UNITS / SPAWN_SPACING, /* initial headings */
    BUCKETS_MIN = 16,        /* smallest bucket table */
    NEAR_CELL = 8            /* side of a near-grid square, map units: a
                              * view query (about 20 units each way) looks
                              * at a few dozen squares */
};
/* A spawn candidate is "in sight" of a player when it lies within this
 * distance (map units) ... */
static const double spawn_view_dist = 16.0;
/* ... inside the player's 60-degree field of view, i.e. within 30 degrees
 * of its heading: cos^2(30 degrees) = 3/4 exactly ... */
static const double spawn_view_cos2 = 0.75;
/* ... and nothing blocks the line between them (ray_cast_dda). */

/* Bucket side, map units.  It must be at least the reach of one move plus
 * a player's width so that a query looks at few buckets; 2 is a power of
 * two, so x / BUCKET_SIZE is exact. */
static const double bucket_size = 2.0;
/* Slack added to bucket queries, map units, for the rounding of positions
 * (a few ulps of map coordinates below 2^30). */
static const double bucket_slack = 1e-6;

static const double sqrt2 = 1.41421356237309504880;

/* Slack when a lease in seconds becomes whole ticks: 0.1 s at 30 Hz is 3
 * ticks, not the 4 that ceil(3.0000000000000004) would give. */
static const double lease_slack = 1e-9;

/* Door times, seconds (door.h, WL_ACT1.C's 64 tics to open and 300 open
 * at 70 Hz, rounded), and how far ahead a player reaches to use one, map
 * units: a door one cell ahead, from the middle of its cell. */
static const double default_door_open_time = 1.0;
static const double default_door_wait_time = 4.0;
static const double default_door_close_time = 1.0;
static const double default_use_reach = 1.5;

/* --- the private part of the allocation -------------------------------------- */

struct index {
    unsigned nbuckets;     /* power of two */
    int *head;             /* nbuckets list heads, -1 = empty */
    int *next;             /* capacity links, -1 = end */
    int *active;           /* capacity: the active slots, in order, as
                            * listed by world_join() for scoring */
    int nactive;
    int *near_head;        /* near_w * near_h list heads, -1 = empty */
    int *near_next;        /* capacity links, -1 = end */
    int *near_cell;        /* capacity: the square a player is listed in,
                            * -1 = not listed */
    int near_w, near_h;    /* squares across and down */
    uint32_t *spawn_pool;  /* cell indices (y*w + x) of 'S' cells */
    int spawn_n;
    uint32_t *floor_pool;  /* cell indices of every floor cell */
    int floor_n;
    /* The motion rules of the config, per tick (world_init) */
    double walk_tick;      /* map units a full-speed walk covers in a tick */
    double strafe_tick;    /* the same sideways */
    double turn_tick;      /* angle units a full-speed turn covers in a tick */
    double reach;          /* the farthest a player moves in a tick */
    double up, down;       /* level change per tick ramping up and down */
    double turn_nudge;     /* a turn's level during its nudge: turn_tap
                            * over nudge_ticks */
    int nudge_ticks;       /* ticks a press moves at least */
    int *door_active;      /* the numbers of the doors that are not closed,
                            * any order (in the door allocation) */
    int door_nactive;
};

static struct index *index_of(const struct world *w)
{
    return (struct index *)(void *)(w->players + w->cfg.capacity);
}

/* --- the generator ------------------------------------------------------------ */

/* splitmix64 (Steele, Lea, Flood 2014): one 64-bit add and a mix. */
static uint64_t rng_next(uint64_t *s)
{
    uint64_t z = (*s += 0x9E3779B97F4A7C15u);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9u;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBu;
    return z ^ (z >> 31);
}

/* A number in [0, n), n >= 1 (the modulo bias is below 2^-32 here). */
static uint64_t rng_below(uint64_t *s, uint64_t n)
{
    return rng_next(s) % n;
}

/* --- config --------------------------------------------------------------------- */

void world_config_default(struct world_config *c)
{
    c->capacity = WORLD_CAPACITY_DEFAULT;
    c->radius = default_radius;
    c->tick_hz = WORLD_TICK_HZ_DEFAULT;
    c->walk_speed = default_walk_speed;
    c->strafe_speed = default_strafe_speed;
    c->turn_speed = default_turn_speed;
    c->turn_tap = DEFAULT_TURN_TAP;
    c->turn_grain = DEFAULT_TURN_GRAIN;
    c->nudge = default_nudge;
    c->ramp_up = default_ramp_up;
    c->ramp_down = default_ramp_down;
    c->creep = default_creep;
    c->catch_up = default_catch_up;
    c->seed = DEFAULT_SEED;
    c->door_open_time = default_door_open_time;
    c->door_wait_time = default_door_wait_time;
    c->door_close_time = default_door_close_time;
    c->use_reach = default_use_reach;
    game_config_default(&c->game);
}

/* The farthest a player moves in one tick: at the faster of walking and
 * strafing (a diagonal is never faster, see player_step), caught up. */
static double reach_of(const struct world_config *c)
{
    return fmax(c->walk_speed, c->strafe_speed) * (1 + c->catch_up) /
           c->tick_hz;
}

static bool config_ok(const struct world_config *c)
{
    const double t[] = {c->radius,  c->walk_speed, c->strafe_speed,
                        c->turn_speed, c->nudge,   c->ramp_up,
                        c->ramp_down,  c->creep,   c->catch_up};
    for (size_t i = 0; i < sizeof t / sizeof t[0]; i++)
        if (!isfinite(t[i]))
            return false;
    if (c->capacity < WORLD_CAPACITY_MIN || c->capacity > WORLD_CAPACITY_MAX ||
        c->radius <= 0 || c->radius >= 0.5 || c->tick_hz < WORLD_TICK_HZ_MIN ||
        c->tick_hz > WORLD_TICK_HZ_MAX)
        return false;
    if (c->walk_speed <= 0 || c->strafe_speed <= 0 || c->turn_speed <= 0 ||
        c->nudge < 0 || c->ramp_up < 0 || c->ramp_down < 0 || c->creep < 0 ||
        c->creep > 1 || c->catch_up < 0 || c->catch_up > catch_up_max)
        return false;
    /* Turns: grain | tap | spawn spacing, and a tick turns less than half
     * a turn (so that which way it went is never in doubt). */
    if (c->turn_grain < 1 || c->turn_tap < c->turn_grain ||
        c->turn_tap % c->turn_grain != 0 || SPAWN_SPACING % c->turn_tap != 0 ||
        c->turn_speed * UNITS_PER_DEGREE * (1 + c->catch_up) / c->tick_hz >=
            ANGLE_UNITS / 2)
        return false;
    struct door_timing dt;
    if (door_timing_init(&dt, c->tick_hz, c->door_open_time,
                         c->door_wait_time, c->door_close_time) != 0 ||
        !isfinite(c->use_reach) || c->use_reach <= 0 ||
        c->use_reach > WORLD_USE_REACH_MAX)
        return false;
    if (!game_config_ok(&c->game))
        return false;
    /* A tick's move stays below 1 - 2r: what slide() and the buckets rely
     * on (docs/world.md "Collision and sliding"). */
    return reach_of(c) < 1 - 2 * c->radius;
}

/* The per-tick form of the motion rules. */
static void motion_setup(const struct world_config *c, struct index *ix)
{
    const double hz = c->tick_hz;
    ix->walk_tick = c->walk_speed / hz;
    ix->strafe_tick = c->strafe_speed / hz;
    ix->turn_tick = c->turn_speed * UNITS_PER_DEGREE / hz;
    ix->reach = reach_of(c);
    ix->up = c->ramp_up * hz > 1 ? 1 / (c->ramp_up * hz) : 1;
    ix->down = c->ramp_down * hz > 1 ? 1 / (c->ramp_down * hz) : 1;
    long n = lround(c->nudge * hz);
    ix->nudge_ticks = n < 1 ? 1 : n > UINT16_MAX ? UINT16_MAX : (int)n;
    ix->turn_nudge = fmin(1, c->turn_tap / (ix->turn_tick * ix->nudge_ticks));
}

static bool map_ok(const struct map *m)
{
    return m && m->cells && m->w >= 1 && m->h >= 1 && m->w <= MAP_SIDE_MAX &&
           m->h <= MAP_SIDE_MAX;
}

/* Fill pool[0..cap-1] with the cells of the given kind: all of them when
 * there are at most cap, else a uniform random sample (reservoir sampling,
 * Algorithm R).  `spawn_only` picks 'S' cells, else every floor cell ('.'
 * and 'S': never a door, where a player would keep the door from closing). */
static void pool_fill(const struct map *m, bool spawn_only, uint32_t *pool,
                      int cap, uint64_t *rng)
{
    uint64_t seen = 0;
    size_t n = (size_t)m->w * (size_t)m->h;
    for (size_t i = 0; i < n; i++) {
        unsigned char c = m->cells[i];
        if (spawn_only ? c != MAP_SPAWN : !map_cell_is_floor(c))
            continue;
        if (seen < (uint64_t)cap) {
            pool[seen] = (uint32_t)i;
        } else {
            uint64_t j = rng_below(rng, seen + 1);
            if (j < (uint64_t)cap)
                pool[j] = (uint32_t)i;
        }
        seen++;
    }
}

static unsigned buckets_for(int capacity)
{
    unsigned n = BUCKETS_MIN;
    while (n < 2u * (unsigned)capacity)
        n *= 2;
    return n;
}

int world_init(struct world *w, const struct map *m,
               const struct world_config *cfg)
{
    struct world_config c;
    if (!w)
        return -1;
    memset(w, 0, sizeof *w);
    if (cfg)
        c = *cfg;
    else
        world_config_default(&c);
    if (!config_ok(&c) || !map_ok(m))
        return -1;

    /* count the candidate cells ourselves rather than trusting the counts */
    long spawns = 0, floors = 0;
    size_t ncells = (size_t)m->w * (size_t)m->h;
    for (size_t i = 0; i < ncells; i++) {
        spawns += m->cells[i] == MAP_SPAWN;
        floors += map_cell_is_floor(m->cells[i]);
    }
    if (floors == 0)
        return -1;
    int spawn_n = spawns < SPAWN_POOL_MAX ? (int)spawns : SPAWN_POOL_MAX;
    int floor_n = floors < SPAWN_POOL_MAX ? (int)floors : SPAWN_POOL_MAX;
    unsigned nb = buckets_for(c.capacity);
    int near_w = (m->w + NEAR_CELL - 1) / NEAR_CELL;
    int near_h = (m->h + NEAR_CELL - 1) / NEAR_CELL;
    size_t near_n = (size_t)near_w * (size_t)near_h;

    size_t size = (size_t)c.capacity * sizeof(struct player) +
                  sizeof(struct index) + nb * sizeof(int) +
                  4 * (size_t)c.capacity * sizeof(int) + near_n * sizeof(int) +
                  (size_t)(spawn_n + floor_n) * sizeof(uint32_t);
    struct player *players = calloc(1, size);
    /* the doors, all closed (pos 0), then the list of moving ones */
    size_t ndoors = m->doors ? (size_t)m->door_count : 0;
    struct door *doors =
        ndoors ? calloc(1, ndoors * (sizeof(struct door) + sizeof(int)))
               : NULL;
    if (!players || (ndoors && !doors)) {
        free(players);
        free(doors);
        return -1;
    }

    w->map = m;
    w->cfg = c;
    w->players = players;
    w->count = 0;
    w->tick = 0;
    w->rng = c.seed;
    w->doors = doors;
    w->doors_changed = 0;
    door_timing_init(&w->door_timing, c.tick_hz, c.door_open_time,
                     c.door_wait_time, c.door_close_time);

    /* struct player holds a uint64_t, so the index after the table is
     * aligned; the int and uint32_t arrays after it are too. */
    struct index *ix = index_of(w);
    ix->nbuckets = nb;
    ix->head = (int *)(void *)(ix + 1);
    ix->next = ix->head + nb;
    ix->active = ix->next + c.capacity;
    ix->near_head = ix->active + c.capacity;
    ix->near_next = ix->near_head + near_n;
    ix->near_cell = ix->near_next + c.capacity;
    ix->near_w = near_w;
    ix->near_h = near_h;
    for (size_t i = 0; i < near_n; i++)
        ix->near_head[i] = -1;
    for (int i = 0; i < c.capacity; i++)
        ix->near_cell[i] = -1;
    ix->spawn_pool = (uint32_t *)(void *)(ix->near_cell + c.capacity);
    ix->spawn_n = spawn_n;
    ix->floor_pool = ix->spawn_pool + spawn_n;
    ix->floor_n = floor_n;
    /* struct door holds a uint64_t: the ints after the table are aligned */
    ix->door_active = doors ? (int *)(void *)(doors + ndoors) : NULL;
    ix->door_nactive = 0;
    pool_fill(m, true, ix->spawn_pool, spawn_n, &w->rng);
    pool_fill(m, false, ix->floor_pool, floor_n, &w->rng);
    motion_setup(&c, ix);
    if (game_init(w) < 0) { /* last: it may add bots */
        world_free(w);
        return -1;
    }
    return 0;
}

void world_free(struct world *w)
{
    if (!w)
        return;
    game_free(w);
    free(w->players);
    free(w->doors);
    memset(w, 0, sizeof *w);
}

const struct player *world_player(const struct world *w, int id)
{
    if (!w || !w->players || id < 0 || id >= w->cfg.capacity ||
        !w->players[id].active)
        return NULL;
    return &w->players[id];
}

/* --- spawning ------------------------------------------------------------------- */

/* Whether nothing blocks the segment from (ax, ay) to (bx, by): no wall and
 * no door's closed part as the doors stand now. */
static bool line_clear(const struct world *w, double ax, double ay,
                       double bx, double by)
{
    double vx = bx - ax, vy = by - ay;
    double len = sqrt(vx * vx + vy * vy);
    if (len == 0)
        return !map_is_wall(w->map, (long)floor(ax), (long)floor(ay));
    struct ray_hit hit;
    if (ray_cast_dda(w->map, w->doors, ax, ay, vx / len, vy / len, len,
                     &hit) < 0)
        return false;
    return !(hit.hit && hit.dist < len);
}

/* Whether the point (x, y) is "in sight right in front of" some player:
 * within spawn_view_dist, inside its 60-degree view, line of sight clear. */
static bool in_sight(const struct world *w, const struct index *ix, double x,
                     double y)
{
    const double far2 = spawn_view_dist * spawn_view_dist;
    for (int k = 0; k < ix->nactive; k++) {
        const struct player *p = &w->players[ix->active[k]];
        double vx = x - p->x, vy = y - p->y;
        double d2 = vx * vx + vy * vy;
        if (d2 >= far2)
            continue;
        double hx, hy;
        angle_dir(p->heading, &hx, &hy);
        double dot = hx * vx + hy * vy;
        if (dot <= 0 || dot * dot < spawn_view_cos2 * d2)
            continue;
        if (line_clear(w, p->x, p->y, x, y))
            return true;
    }
    return false;
}

/* The best candidate so far. */
struct best {
    bool found;
    bool seen;     /* in sight of someone */
    double d2;     /* squared distance to the nearest player */
    uint64_t ties; /* candidates equal to it so far (reservoir sampling) */
    double x, y;
};

/*
 * Score the cell centre (x, y) against every player and keep it in *b if
 * it is better: free of overlap first, then not in sight, then farther from
 * its nearest player, ties broken uniformly at random.  Once the best is
 * out of sight, a candidate is dropped as soon as one player is closer to
 * it than the best's nearest, which keeps big joins cheap.
 */
static void spawn_consider(struct world *w, const struct index *ix,
                           struct best *b, double x, double y)
{
    const double d = 2 * w->cfg.radius;
    double d2min = INFINITY;
    bool prune = b->found && !b->seen;
    for (int k = 0; k < ix->nactive; k++) {
        const struct player *p = &w->players[ix->active[k]];
        double dx = p->x - x, dy = p->y - y;
        if (fabs(dx) < d && fabs(dy) < d)
            return; /* would overlap */
        double d2 = dx * dx + dy * dy;
        if (d2 < d2min) {
            d2min = d2;
            if (prune && d2min < b->d2)
                return; /* cannot beat the best any more */
        }
    }
    bool seen = in_sight(w, ix, x, y);
    if (b->found) {
        if (seen != b->seen) {
            if (seen)
                return;
        } else if (d2min < b->d2) {
            return;
        } else if (d2min == b->d2) {
            b->ties++;
            if (rng_below(&w->rng, b->ties) != 0)
                return;
            b->x = x;
            b->y = y;
            return;
        }
    }
    b->found = true;
    b->seen = seen;
    b->d2 = d2min;
    b->ties = 1;
    b->x = x;
    b->y = y;
}

/* Pick a place among the n pool cells.  Scores a bounded, evenly spread
 * sample of them (random offset), or all when few; if the sample has no
 * free place, all of them.  Returns whether a place was found. */
static bool spawn_from(struct world *w, const struct index *ix,
                       const uint32_t *pool, int n, double *x, double *y)
{
    if (n <= 0)
        return false;
    const struct map *m = w->map;
    long eval = SPAWN_WORK / (w->count + 1);
    if (eval > SPAWN_EVAL_MAX)
        eval = SPAWN_EVAL_MAX;
    if (eval < SPAWN_EVAL_MIN)
        eval = SPAWN_EVAL_MIN;
    struct best b = {0};
    for (int pass = 0; pass < 2 && !b.found; pass++) {
        long k = n, start = 0, stride = 1;
        if (pass == 0 && eval < n) {
            k = eval;
            stride = n / eval;
            start = (long)rng_below(&w->rng, (uint64_t)n);
        } else if (pass == 1 && eval >= n) {
            break; /* the first pass already saw every cell */
        }
        for (long i = 0; i < k; i++) {
            uint32_t c = pool[(start + i * stride) % n];
            double cx = m->x0 + (double)(c % (uint32_t)m->w) + 0.5;
            double cy = m->y0 + (double)(c / (uint32_t)m->w) + 0.5;
            spawn_consider(w, ix, &b, cx, cy);
        }
    }
    *x = b.x;
    *y = b.y;
    return b.found;
}

/*
 * How far a player standing at the centre of cell (cx, cy) can walk
 * straight along one of the spawn headings, (dx, dy) each -1, 0 or 1, in
 * map units, up to spawn_view_dist.  Along an axis that is the run of
 * floor cells ahead (the square, narrower than a cell, stays in its row).
 * Along a diagonal the square passes the corner between two cells, where
 * it overlaps all four cells around it, so every diagonal step needs the
 * cell ahead and both cells beside the corner free.  0 when the first cell
 * ahead is wall: that heading faces a wall.
 */
static double clear_run(const struct map *m, long cx, long cy, int dx, int dy)
{
    const double step = dx != 0 && dy != 0 ? sqrt2 : 1.0;
    double run = 0;
    while (run < spawn_view_dist) {
        if (map_is_wall(m, cx + dx, cy + dy) ||
            (dx != 0 && dy != 0 &&
             (map_is_wall(m, cx + dx, cy) || map_is_wall(m, cx, cy + dy))))
            break;
        cx += dx;
        cy += dy;
        run += step;
    }
    return fmin(run, spawn_view_dist);
}

/* The initial heading: along open floor.  Of the SPAWN_HEADINGS headings
 * (multiples of 45 degrees, on every turn lattice), the one with the
 * longest clear run (capped at spawn_view_dist, so that in the open many
 * tie), ties at random.  A heading whose first cell is a wall is taken
 * only when every one is. */
static int spawn_heading(struct world *w, double x, double y)
{
    const struct map *m = w->map;
    long cx = (long)floor(x), cy = (long)floor(y);
    int best = 0;
    double best_run = -1;
    uint64_t ties = 0;
    for (int k = 0; k < SPAWN_HEADINGS; k++) {
        int h = k * SPAWN_SPACING;
        double dx, dy;
        angle_dir(h, &dx, &dy); /* exact: 0 or +-1/sqrt(2) or +-1 */
        int sx = dx > 0 ? 1 : dx < 0 ? -1 : 0;
        int sy = dy > 0 ? 1 : dy < 0 ? -1 : 0;
        double run = clear_run(m, cx, cy, sx, sy);
        if (run > best_run) {
            best = h;
            best_run = run;
            ties = 1;
        } else if (run == best_run && rng_below(&w->rng, ++ties) == 0) {
            best = h;
        }
    }
    return best;
}

/* --- the near grid -------------------------------------------------------------- */

/* The near-grid square of a map coordinate (players are always on the map;
 * clamped anyway, so a query box can use it too). */
static int near_coord(double v, int origin, int n)
{
    double g = floor((v - origin) / NEAR_CELL);
    return !(g >= 0) ? 0 : g >= n ? n - 1 : (int)g; /* NaN: 0 */
}

static void near_insert(const struct world *w, struct index *ix, int id)
{
    const struct player *p = &w->players[id];
    int cell = near_coord(p->y, w->map->y0, ix->near_h) * ix->near_w +
               near_coord(p->x, w->map->x0, ix->near_w);
    ix->near_cell[id] = cell;
    ix->near_next[id] = ix->near_head[cell];
    ix->near_head[cell] = id;
}

static void near_remove(struct index *ix, int id)
{
    int cell = ix->near_cell[id];
    if (cell < 0)
        return;
    int *link = &ix->near_head[cell];
    while (*link >= 0 && *link != id)
        link = &ix->near_next[*link];
    if (*link == id)
        *link = ix->near_next[id];
    ix->near_cell[id] = -1;
}

/* Relist every player at its current position: empty the squares players
 * were listed in (not the whole grid: a 4096 x 4096 map has 262144), then
 * list them again. */
static void near_build(struct world *w, struct index *ix)
{
    for (int i = 0; i < w->cfg.capacity; i++)
        if (ix->near_cell[i] >= 0) {
            ix->near_head[ix->near_cell[i]] = -1;
            ix->near_cell[i] = -1;
        }
    for (int i = 0; i < w->cfg.capacity; i++)
        if (w->players[i].active)
            near_insert(w, ix, i);
}

void world_reindex(struct world *w)
{
    if (w && w->players)
        near_build(w, index_of(w));
}

void world_near_begin(const struct world *w, double x, double y, double r,
                      struct world_near *it)
{
    const struct index *ix = index_of(w);
    const struct map *m = w->map;
    *it = (struct world_near){.w = w, .x = x, .y = y, .r = r, .next = -1};
    if (!(r >= 0) || !isfinite(x) || !isfinite(y)) {
        it->gy = it->gy1 + 1; /* past the last square: nothing */
        return;
    }
    it->gx0 = near_coord(x - r, m->x0, ix->near_w);
    it->gx1 = near_coord(x + r, m->x0, ix->near_w);
    it->gy0 = near_coord(y - r, m->y0, ix->near_h);
    it->gy1 = near_coord(y + r, m->y0, ix->near_h);
    it->gx = it->gx0 - 1; /* before the first square */
    it->gy = it->gy0;
}

int world_near_next(struct world_near *it)
{
    const struct index *ix = index_of(it->w);
    for (;;) {
        while (it->next >= 0) {
            int id = it->next;
            it->next = ix->near_next[id];
            const struct player *p = &it->w->players[id];
            if (fabs(p->x - it->x) <= it->r && fabs(p->y - it->y) <= it->r)
                return id;
        }
        if (++it->gx > it->gx1) {
            it->gx = it->gx0;
            if (++it->gy > it->gy1)
                return -1;
        }
        if (it->gy > it->gy1)
            return -1;
        it->next = ix->near_head[it->gy * ix->near_w + it->gx];
    }
}

int world_place(struct world *w, int id, double x, double y, int heading)
{
    if (!world_player(w, id) || !isfinite(x) || !isfinite(y))
        return -1;
    const struct map *m = w->map;
    double r = w->cfg.radius;
    /* On the map, as every player always is (also keeps the casts below
     * in range). */
    if (x - r < m->x0 || y - r < m->y0 || x + r > m->x0 + m->w ||
        y + r > m->y0 + m->h)
        return -1;
    /* The square [x-r, x+r] overlaps cell c only if x+r > c and x-r < c+1. */
    for (long cy = (long)floor(y - r); cy < y + r; cy++)
        for (long cx = (long)floor(x - r); cx < x + r; cx++)
            if (map_is_wall(m, cx, cy))
                return -1;
    if (door_blocks(m, w->doors, x, y, r))
        return -1;
    const double d = 2 * r;
    for (int j = 0; j < w->cfg.capacity; j++) {
        const struct player *q = &w->players[j];
        if (j != id && q->active && fabs(q->x - x) < d && fabs(q->y - y) < d)
            return -1;
    }
    struct index *ix = index_of(w);
    struct player *p = &w->players[id];
    near_remove(ix, id);
    if (x != p->x || y != p->y)
        p->walked = w->tick;
    p->x = x;
    p->y = y;
    p->heading = angle_wrap(heading);
    p->moved = w->tick;
    near_insert(w, ix, id);
    return 0;
}

/* A place and heading by the spawn rules, scored against every active
 * player but `self` (-1: none).  False when no place is free. */
static bool spawn_place(struct world *w, int self, double *x, double *y,
                        int *heading)
{
    struct index *ix = index_of(w);
    /* the players to score candidates against: the active ones only, so a
     * world with a large capacity and few players joins fast */
    ix->nactive = 0;
    for (int j = 0; j < w->cfg.capacity; j++)
        if (w->players[j].active && j != self)
            ix->active[ix->nactive++] = j;
    /* 'S' cells if the map has any; when all of them are taken, any floor */
    if (!spawn_from(w, ix, ix->spawn_pool, ix->spawn_n, x, y) &&
        !spawn_from(w, ix, ix->floor_pool, ix->floor_n, x, y))
        return false;
    *heading = spawn_heading(w, *x, *y);
    return true;
}

int world_join(struct world *w)
{
    if (!w || !w->players || w->count >= w->cfg.capacity)
        return -1;
    int id = 0;
    while (id < w->cfg.capacity && w->players[id].active)
        id++;
    if (id == w->cfg.capacity)
        return -1;
    struct index *ix = index_of(w);
    double x, y;
    int heading;
    if (!spawn_place(w, -1, &x, &y, &heading))
        return -1;

    struct player *p = &w->players[id];
    memset(p, 0, sizeof *p);
    p->active = true;
    p->letter = WORLD_LETTERS[id % (int)(sizeof WORLD_LETTERS - 1)];
    p->x = x;
    p->y = y;
    p->heading = heading;
    p->joined = w->tick;
    p->moved = p->walked = w->tick;
    w->count++;
    near_insert(w, ix, id);
    game_joined(w, id);
    return id;
}

int world_respawn(struct world *w, int id)
{
    if (!world_player(w, id))
        return -1;
    double x, y;
    int heading;
    if (!spawn_place(w, id, &x, &y, &heading))
        return -1;
    struct index *ix = index_of(w);
    struct player *p = &w->players[id];
    near_remove(ix, id);
    memset(p->act, 0, sizeof p->act);
    p->turn_rest = 0;
    p->turn_dir = 0;
    p->x = x;
    p->y = y;
    p->heading = heading;
    p->moved = p->walked = w->tick;
    near_insert(w, ix, id);
    return 0;
}

void world_leave(struct world *w, int id)
{
    if (!world_player(w, id))
        return;
    game_leaving(w, id);
    near_remove(index_of(w), id);
    memset(&w->players[id], 0, sizeof w->players[id]);
    w->count--;
}

/* A command coming on: its nudge begins (docs/world.md "Held keys"). */
static void action_start(struct player_action *a)
{
    a->active = true;
    a->age = 0;
    a->owed = 0;
}

/* A duration in seconds as whole ticks, rounded up (a state that holds for
 * part of a tick holds for that tick). */
static uint32_t lease_ticks(const struct world *w, double seconds)
{
    double t = ceil(seconds * w->cfg.tick_hz - lease_slack);
    if (!(t < (double)WORLD_LEASE_FOREVER))
        return WORLD_LEASE_FOREVER; /* INFINITY, or as good as */
    return t < 1 ? 0 : (uint32_t)t;
}

int world_input(struct world *w, int id, const struct player_input *in)
{
    if (!world_player(w, id) || !in)
        return -1;
    for (int c = 0; c < CMD_COUNT; c++)
        if (in->state[c] > INPUT_HELD ||
            (in->state[c] != INPUT_OFF && isnan(in->lasts[c])))
            return -1;
    struct player *p = &w->players[id];
    for (int c = 0; c < CMD_COUNT; c++) {
        struct player_action *a = &p->act[c];
        a->input = in->state[c];
        a->lease = a->input == INPUT_OFF ? 0 : lease_ticks(w, in->lasts[c]);
        if (a->lease == 0)
            a->input = INPUT_OFF;
        /* A command that comes on starts here, not at the tick: a key
         * pressed and released between two ticks still gets its nudge. */
        if (a->input != INPUT_OFF && !a->active)
            action_start(a);
    }
    return 0;
}

/* --- the tick: buckets ------------------------------------------------------------ */

static long bucket_coord(double v)
{
    return (long)floor(v / bucket_size);
}

static unsigned bucket_hash(const struct index *ix, long bx, long by)
{
    uint64_t h = (uint64_t)bx * 0x9E3779B97F4A7C15u ^
                 (uint64_t)by * 0xC2B2AE3D27D4EB4Fu;
    return (unsigned)(h >> 32) & (ix->nbuckets - 1);
}

static void buckets_build(struct world *w, struct index *ix)
{
    for (unsigned b = 0; b < ix->nbuckets; b++)
        ix->head[b] = -1;
    for (int i = 0; i < w->cfg.capacity; i++) {
        const struct player *p = &w->players[i];
        if (!p->active)
            continue;
        unsigned b = bucket_hash(ix, bucket_coord(p->x), bucket_coord(p->y));
        ix->next[i] = ix->head[b];
        ix->head[b] = i;
    }
}

/* --- the tick: collision ------------------------------------------------------------ */

/* Axis 0 moves x (across is y), axis 1 moves y (across is x). */
static bool wall_at(const struct map *m, int axis, long along, long across)
{
    return axis ? map_is_wall(m, across, along) : map_is_wall(m, along, across);
}

/* Whether any cell (c, b0..b1) (along, across) is wall. */
static bool band_blocked(const struct map *m, int axis, long c, long b0,
                         long b1)
{
    for (long b = b0; b <= b1; b++)
        if (wall_at(m, axis, c, b))
            return true;
    return false;
}

/*
 * Exact touching.  c - r rounds, so (c - r) + r may come out above c (an
 * overlap by the overlap test's own arithmetic) or below it (a gap).  These
 * return the largest double v with v + r <= c (touch_below) or the smallest
 * with v - r >= c (touch_above), evaluated exactly as the overlap tests do:
 * a square [v - r, v + r] overlaps cell [c, c+1) only if v + r > c and
 * v - r < c + 1.  v + r is monotonic in v, so stepping by one ulp with
 * nextafter() from the rounded guess finds it in a step or two.
 */
static double touch_below(double c, double r)
{
    double v = c - r;
    while (v + r > c)
        v = nextafter(v, -INFINITY);
    while (nextafter(v, INFINITY) + r <= c)
        v = nextafter(v, INFINITY);
    return v;
}

static double touch_above(double c, double r)
{
    double v = c + r;
    while (v - r < c)
        v = nextafter(v, INFINITY);
    while (nextafter(v, -INFINITY) - r >= c)
        v = nextafter(v, -INFINITY);
    return v;
}

/* The same against a player at coordinate p: two squares overlap on an
 * axis when |p - v| < d = 2r.  Largest v below p with p - v >= d, smallest
 * v above p with v - p >= d. */
static double touch_player_below(double p, double d)
{
    double v = p - d;
    while (p - v < d)
        v = nextafter(v, -INFINITY);
    while (p - nextafter(v, INFINITY) >= d)
        v = nextafter(v, INFINITY);
    return v;
}

static double touch_player_above(double p, double d)
{
    double v = p + d;
    while (v - p < d)
        v = nextafter(v, INFINITY);
    while (nextafter(v, -INFINITY) - p >= d)
        v = nextafter(v, -INFINITY);
    return v;
}

/* --- doors ------------------------------------------------------------------------- */

/* Ask door d to open (world_use(), or a player walked into it); a door that
 * was closed joins the list of moving doors. */
static void door_wake(struct world *w, int d)
{
    if (!w->doors || d < 0 || d >= w->map->door_count)
        return;
    struct index *ix = index_of(w);
    if (door_open(&w->doors[d], &w->door_timing))
        ix->door_active[ix->door_nactive++] = d;
}

/* Whether some player's square overlaps cell (cx, cy): strictly, as for
 * walls (touching is not overlapping).  Uses the near grid, so it must be
 * up to date (it is rebuilt before the doors move). */
static bool cell_occupied(const struct world *w, long cx, long cy)
{
    const double r = w->cfg.radius;
    struct world_near it;
    world_near_begin(w, (double)cx + 0.5, (double)cy + 0.5, 0.5 + r, &it);
    for (int id; (id = world_near_next(&it)) >= 0;) {
        const struct player *p = &w->players[id];
        if (p->x + r > cx && p->x - r < cx + 1 && p->y + r > cy &&
            p->y - r < cy + 1)
            return true;
    }
    return false;
}

/* One tick of every door that is not closed; those that close leave the
 * list.  Each door's step depends on itself and on who is in its cell
 * only, so the order of the list does not matter. */
static void doors_step(struct world *w, struct index *ix)
{
    const struct map *m = w->map;
    for (int k = 0; k < ix->door_nactive;) {
        int d = ix->door_active[k];
        struct door *door = &w->doors[d];
        bool occupied = false;
        if (door->state == DOOR_OPEN || door->state == DOOR_CLOSING) {
            uint32_t c = m->doors[d];
            occupied = cell_occupied(w, m->x0 + (long)(c % (uint32_t)m->w),
                                     m->y0 + (long)(c / (uint32_t)m->w));
        }
        door_step(door, &w->door_timing, occupied, w->tick);
        if (door->changed == w->tick)
            w->doors_changed = w->tick;
        if (door->state == DOOR_CLOSED)
            ix->door_active[k] = ix->door_active[--ix->door_nactive];
        else
            k++;
    }
}

int world_use(struct world *w, int id)
{
    const struct player *p = world_player(w, id);
    if (!p || !w->doors || game_frozen(w, id))
        return -1;
    double dx, dy;
    angle_dir(p->heading, &dx, &dy);
    /* every door closed: the first door plane ahead, open or not */
    struct ray_hit hit;
    if (ray_cast_dda(w->map, NULL, p->x, p->y, dx, dy, w->cfg.use_reach,
                     &hit) < 0 ||
        !hit.hit || !hit.door)
        return -1;
    int d = map_door_index(w->map, hit.cell_x, hit.cell_y);
    if (d < 0)
        return -1;
    door_wake(w, d);
    return 0;
}

const struct door *world_door_at(const struct world *w, long cx, long cy)
{
    if (!w || !w->doors)
        return NULL;
    int d = map_door_index(w->map, cx, cy);
    return d >= 0 ? &w->doors[d] : NULL;
}

/*
 * Move player `self`, at `a` along the axis and `b` across it, by `dist`
 * along the axis; return the new coordinate, shortened so that its square
 * touches but does not overlap a wall cell or another player.
 *
 * Walls: the cells across that the square overlaps are b0..b1.  Going
 * +along, the cells the front edge a + r enters are ceil(a + r) ..
 * ceil(na + r) - 1; the first wall cell c among them stops the square
 * touching it (touch_below).  Going -along, mirrored.
 *
 * Doors: the closed part of a door is a wall without thickness
 * (door_first_edge(), door.h): the square stops touching it.  When that is
 * what stopped the move, the player walked into the door, which is asked
 * to open (door_wake()).
 *
 * Players: one in the same band across (|db| < 2r) and ahead stops the
 * square touching it likewise.  Each limit only ever
 * lowers the result and the set of allowed positions is a half-line, so the
 * minimum of all limits is allowed by all of them; and the square never
 * moves backwards (a, where it was, was allowed).
 */
static double slide(struct world *w, const struct index *ix, int self,
                    int axis, double a, double b, double dist)
{
    const struct map *m = w->map;
    const double r = w->cfg.radius, d = 2 * r;
    double na = a + dist;
    long b0 = (long)floor(b - r), b1 = (long)ceil(b + r) - 1;

    if (dist > 0) {
        long c1 = (long)ceil(na + r) - 1;
        for (long c = (long)ceil(a + r); c <= c1; c++) {
            if (band_blocked(m, axis, c, b0, b1)) {
                na = touch_below((double)c, r);
                break;
            }
        }
    } else {
        long c1 = (long)floor(na - r);
        for (long c = (long)floor(a - r) - 1; c >= c1; c--) {
            if (band_blocked(m, axis, c, b0, b1)) {
                na = touch_above((double)(c + 1), r);
                break;
            }
        }
    }

    double edge, door_limit = NAN;
    int door = -1;
    if (door_first_edge(m, w->doors, axis, a, b, na, r, &edge, &door))
        na = door_limit = dist > 0 ? touch_below(edge, r)
                                   : touch_above(edge, r);

    /* Players whose centre could be in reach.  The buckets hold positions
     * from the start of the tick; a player has moved at most ix->reach on
     * each axis since, hence the margin. */
    const double margin = ix->reach + bucket_slack;
    double lo = fmin(a, na) - d - margin, hi = fmax(a, na) + d + margin;
    long a0 = bucket_coord(lo), a1 = bucket_coord(hi);
    long c0 = bucket_coord(b - d - margin), c1 = bucket_coord(b + d + margin);
    for (long ba = a0; ba <= a1; ba++) {
        for (long bb = c0; bb <= c1; bb++) {
            unsigned h = axis ? bucket_hash(ix, bb, ba) : bucket_hash(ix, ba, bb);
            for (int j = ix->head[h]; j >= 0; j = ix->next[j]) {
                if (j == self)
                    continue;
                const struct player *p = &w->players[j];
                double pa = axis ? p->y : p->x, pb = axis ? p->x : p->y;
                if (!(fabs(pb - b) < d))
                    continue;
                if (dist > 0 && pa > a && pa - na < d)
                    na = touch_player_below(pa, d);
                else if (dist < 0 && pa < a && na - pa < d)
                    na = touch_player_above(pa, d);
            }
        }
    }
    if ((dist > 0 && na < a) || (dist < 0 && na > a))
        na = a;
    if (door >= 0 && na == door_limit)
        door_wake(w, door); /* walked into it */
    return na;
}

/*
 * One command's speed this tick, as a fraction of its full speed; advances
 * its state by the tick.  The profile (docs/world.md "Held keys"):
 *
 *   - the input holds for its lease, then is off;
 *   - a command that comes on starts a *nudge*: nudge_ticks at full speed
 *     (turning: at turn_nudge, so that the nudge turns turn_tap), whatever
 *     follows, so every tap moves the same;
 *   - after the nudge: held, full speed; tentative, creep; off, standing;
 *   - the level ramps towards that by `up` or `down` per tick;
 *   - `owed` counts the full-speed ticks the command has lost since it came
 *     on (nudge, ramp, waiting for repeats); once it is held, up to
 *     catch_up more than the level makes them up.  Off, the debt is gone:
 *     a tap never catches up, and nothing ever goes farther than a hold
 *     at full speed from the press would.
 */
static double action_speed(const struct world *w, const struct index *ix,
                           struct player_action *a, double nudge_level)
{
    if (a->input != INPUT_OFF) {
        if (a->lease == 0)
            a->input = INPUT_OFF;
        else if (a->lease != WORLD_LEASE_FOREVER)
            a->lease--;
    }
    bool on = a->input != INPUT_OFF;
    if (on && !a->active)
        action_start(a);
    if (!a->active)
        return 0;
    bool nudging = a->age < ix->nudge_ticks;
    double target = nudging                       ? nudge_level
                    : a->input == INPUT_HELD      ? 1
                    : a->input == INPUT_TENTATIVE ? w->cfg.creep
                                                  : 0;
    if (target > a->level)
        a->level = fmin(target, a->level + ix->up);
    else
        a->level = fmax(target, a->level - ix->down);
    double extra = 0;
    if (a->input == INPUT_HELD && !nudging && a->owed > 0)
        extra = fmin(a->owed, a->level * w->cfg.catch_up);
    double speed = a->level + extra;
    a->owed = on ? fmax(0, a->owed + 1 - speed) : 0;
    if (a->age < UINT16_MAX)
        a->age++;
    if (!on && !nudging && a->level == 0)
        a->active = false;
    return speed;
}

/* The nearest multiple of `tap` to heading h, ties the way it turned. */
static int tap_lattice(int h, int tap, int dir)
{
    int below = h - h % tap, above = below + tap;
    int d_below = h - below, d_above = above - h;
    if (d_below < d_above || (d_below == d_above && dir < 0))
        return angle_wrap(below);
    return angle_wrap(above);
}

/*
 * This tick's turn, in angle units: always a multiple of the grain (the
 * rest carries over, so the speed is right on average at any tick rate),
 * and once neither turn command is active the heading settles on the
 * nearest multiple of turn_tap, never more than half a tap away (with
 * grain-sized steps on the lattice of the tap, one grain).
 */
static int turn_of(const struct world *w, const struct index *ix,
                   struct player *p)
{
    double r = action_speed(w, ix, &p->act[CMD_TURN_RIGHT], ix->turn_nudge);
    double l = action_speed(w, ix, &p->act[CMD_TURN_LEFT], ix->turn_nudge);
    const int grain = w->cfg.turn_grain, tap = w->cfg.turn_tap;
    if (p->act[CMD_TURN_RIGHT].active || p->act[CMD_TURN_LEFT].active) {
        p->turn_rest += (r - l) * ix->turn_tick;
        double units = trunc(p->turn_rest / grain) * grain;
        p->turn_rest -= units;
        int turn = (int)units;
        if (turn != 0)
            p->turn_dir = turn > 0 ? 1 : -1;
        return turn;
    }
    p->turn_rest = 0;
    int dir = p->turn_dir;
    p->turn_dir = 0; /* settled once: a heading placed off the lattice
                      * (world_place) stays where it was put */
    if (dir == 0 || p->heading % tap == 0)
        return 0;
    /* Settle: at most half a tap, in one tick. */
    int turn = tap_lattice(p->heading, tap, dir) - p->heading;
    if (turn > ANGLE_UNITS / 2)
        turn -= ANGLE_UNITS;
    else if (turn < -ANGLE_UNITS / 2)
        turn += ANGLE_UNITS;
    return turn;
}

static void player_step(struct world *w, const struct index *ix, int id)
{
    struct player *p = &w->players[id];
    /* turns first: integer units, so a full turn returns exactly */
    int heading = angle_wrap((long)p->heading + turn_of(w, ix, p));

    double fwd = action_speed(w, ix, &p->act[CMD_FORWARD], 1);
    double back = action_speed(w, ix, &p->act[CMD_BACK], 1);
    double sl = action_speed(w, ix, &p->act[CMD_STRAFE_LEFT], 1);
    double sr = action_speed(w, ix, &p->act[CMD_STRAFE_RIGHT], 1);
    double f = (fwd - back) * ix->walk_tick, s = (sr - sl) * ix->strafe_tick;
    double x = p->x, y = p->y;
    if (f != 0 || s != 0) {
        /* forward along d, right along r = (-dy, dx); a diagonal (forward
         * + strafe) goes as fast as the faster of its parts, no faster */
        if (f != 0 && s != 0) {
            double k = fmax(fabs(f), fabs(s)) / hypot(f, s);
            f *= k;
            s *= k;
        }
        double dx, dy;
        angle_dir(heading, &dx, &dy);
        double vx = f * dx - s * dy;
        double vy = f * dy + s * dx;
        /* x first, then y from where x ended: sliding along walls */
        if (vx != 0)
            x = slide(w, ix, id, 0, x, y, vx);
        if (vy != 0)
            y = slide(w, ix, id, 1, y, x, vy);
    }
    if (x != p->x || y != p->y)
        p->walked = w->tick;
    if (x != p->x || y != p->y || heading != p->heading)
        p->moved = w->tick;
    p->x = x;
    p->y = y;
    p->heading = heading;
}

void world_step(struct world *w)
{
    if (!w || !w->players)
        return;
    struct index *ix = index_of(w);
    w->tick++;
    game_tick(w); /* rounds, respawns, bots, shots: before anyone moves */
    buckets_build(w, ix);
    for (int i = 0; i < w->cfg.capacity; i++)
        if (w->players[i].active && !game_frozen(w, i))
            player_step(w, ix, i);
    near_build(w, ix);
    doors_step(w, ix); /* after the players moved, with the near grid */
}

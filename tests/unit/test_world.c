/*
 * test_world.c - the shared world: joins and leaves, held commands at fixed
 * speeds on the fixed tick, collision (never inside a wall or a door's
 * closed part, never outside the map, never overlapping another player,
 * touching exactly), sliding, integer headings on the turn grain, spawn
 * rules, doors (their state machine and timings, never closing on a
 * player, collision against partly open ones, use and walking into them)
 * and bit-for-bit determinism.  The hold model itself (taps, ramps,
 * catching up, key timings) is tested in test_hold.c.
 */
#include <criterion/criterion.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "../lib/rng.h"
#include "w3d/angle.h"
#include "w3d/door.h"
#include "w3d/map.h"
#include "w3d/world.h"

/* --- helpers ------------------------------------------------------------------ */

static void parse(struct map *m, const char *text)
{
    char err[MAP_ERR_MAX];
    cr_assert_eq(map_parse(m, "test", text, strlen(text), err, sizeof err),
                 0, "%s", err);
}

static void load(struct map *m, const char *path)
{
    char err[MAP_ERR_MAX];
    cr_assert_eq(map_load(m, path, err, sizeof err), 0, "%s", err);
}

static void init(struct world *w, const struct map *m, int capacity,
                 uint64_t seed)
{
    struct world_config c;
    world_config_default(&c);
    c.capacity = capacity;
    c.seed = seed;
    cr_assert_eq(world_init(w, m, &c), 0);
}

/* A random map: border walls, about a quarter of the inside walls, some
 * spawn cells.  Written as text and parsed, so it goes the usual way. */
static char *random_map_text(uint64_t seed, int w, int h)
{
    uint64_t s = seed;
    size_t cap = (size_t)(w + 1) * (size_t)h + 32;
    char *t = malloc(cap);
    int n = snprintf(t, cap, "%d %d\n", w, h);
    for (int y = 0; y < h; y++) {
        for (int x = 0; x < w; x++) {
            char c = '.';
            uint64_t r = rng_splitmix64(&s) % 100;
            if (x == 0 || y == 0 || x == w - 1 || y == h - 1 || r < 25)
                c = '#';
            else if (r > 96)
                c = 'S';
            t[n++] = c;
        }
        t[n++] = '\n';
    }
    t[n] = '\0';
    return t;
}

/* Whether the square of half side r at (x, y) overlaps the closed part of
 * the door at (cx, cy) as the world has it: worked out here from door.h's
 * definition, not with the engine's helpers. */
static bool overlaps_door(const struct world *w, long cx, long cy, double x,
                          double y, double r)
{
    const struct map *m = w->map;
    int id = map_door_index(m, cx, cy);
    if (id < 0 || w->doors[id].pos >= DOOR_STEPS)
        return false;
    double f = (double)w->doors[id].pos / DOOR_STEPS;
    bool we = map_is_wall(m, cx - 1, cy) && map_is_wall(m, cx + 1, cy);
    double u = we ? x : y, v = we ? y : x; /* along the door, across it */
    long cu = we ? cx : cy, cv = we ? cy : cx;
    return u + r > cu + f && u - r < cu + 1 && v - r < cv + 0.5 &&
           v + r > cv + 0.5;
}

/* Every invariant of world.h, checked for every player. */
static void check_world(const struct world *w, const char *what, long tick)
{
    const struct map *m = w->map;
    const double r = w->cfg.radius, d = 2 * r;
    int count = 0;
    for (int i = 0; i < w->cfg.capacity; i++) {
        const struct player *p = &w->players[i];
        if (!p->active)
            continue;
        count++;
        if (!isfinite(p->x) || !isfinite(p->y))
            cr_assert_fail("%s tick %ld: player %d at non-finite position",
                           what, tick, i);
        if (p->heading < 0 || p->heading >= ANGLE_UNITS)
            cr_assert_fail("%s tick %ld: player %d heading %d", what, tick,
                           i, p->heading);
        if (p->letter != WORLD_LETTERS[i % 62])
            cr_assert_fail("%s: player %d letter %c", what, i, p->letter);
        if (p->x - r < m->x0 || p->y - r < m->y0 ||
            p->x + r > m->x0 + m->w || p->y + r > m->y0 + m->h)
            cr_assert_fail("%s tick %ld: player %d outside the map at "
                           "(%.17g, %.17g)", what, tick, i, p->x, p->y);
        long fx = (long)floor(p->x), fy = (long)floor(p->y);
        for (long cy = fy - 1; cy <= fy + 1; cy++)
            for (long cx = fx - 1; cx <= fx + 1; cx++)
                if (map_is_wall(m, cx, cy) && p->x + r > cx &&
                    p->x - r < cx + 1 && p->y + r > cy && p->y - r < cy + 1)
                    cr_assert_fail("%s tick %ld: player %d at (%.17g, %.17g) "
                                   "overlaps wall (%ld, %ld)", what, tick, i,
                                   p->x, p->y, cx, cy);
        for (long cy = fy - 1; cy <= fy + 1; cy++)
            for (long cx = fx - 1; cx <= fx + 1; cx++)
                if (overlaps_door(w, cx, cy, p->x, p->y, r))
                    cr_assert_fail("%s tick %ld: player %d at (%.17g, %.17g) "
                                   "overlaps the door (%ld, %ld) at %d", what,
                                   tick, i, p->x, p->y, cx, cy,
                                   world_door_at(w, cx, cy)->pos);
        for (int j = i + 1; j < w->cfg.capacity; j++) {
            const struct player *q = &w->players[j];
            if (q->active && fabs(p->x - q->x) < d && fabs(p->y - q->y) < d)
                cr_assert_fail("%s tick %ld: players %d (%.17g, %.17g) and "
                               "%d (%.17g, %.17g) overlap", what, tick, i,
                               p->x, p->y, j, q->x, q->y);
        }
    }
    if (count != w->count)
        cr_assert_fail("%s: count %d but %d active", what, w->count, count);
}

#define BIT(c) (1u << (c))

/* Hold exactly the commands of `mask` (bit c for enum cmd c) from the next
 * tick on, until the next call: as a terminal reporting releases would. */
static void hold_mask(struct world *w, int id, unsigned mask)
{
    struct player_input in = {0};
    for (int c = 0; c < CMD_COUNT; c++)
        if (mask >> c & 1) {
            in.state[c] = INPUT_HELD;
            in.lasts[c] = INFINITY;
        }
    cr_assert_eq(world_input(w, id, &in), 0);
}

/* Step n ticks holding `mask`. */
static void hold_for(struct world *w, int id, unsigned mask, int n)
{
    hold_mask(w, id, mask);
    for (int t = 0; t < n; t++)
        world_step(w);
}

/* Random keys for every active player: each follows a "mode" that changes
 * now and then, so players really travel, press into walls and corners
 * and into each other; sometimes random keys go down and up every tick. */
static void random_commands(struct world *w, uint64_t *s, unsigned char *mode)
{
    for (int i = 0; i < w->cfg.capacity; i++) {
        if (!w->players[i].active)
            continue;
        if (rng_splitmix64(s) % 40 == 0)
            mode[i] = (unsigned char)(rng_splitmix64(s) % 8);
        uint64_t r = rng_splitmix64(s);
        if (r % 64 == 63)
            world_use(w, i); /* the E key, now and then */
        unsigned mask = 0;
        switch (mode[i]) {
        case 0: mask = BIT(CMD_FORWARD); break;
        case 1: mask = BIT(CMD_FORWARD) | BIT(CMD_TURN_LEFT); break;
        case 2: mask = BIT(CMD_FORWARD) | BIT(CMD_STRAFE_RIGHT); break;
        case 3: mask = BIT(CMD_BACK); break;
        case 4:
            mask = BIT(CMD_STRAFE_LEFT) | (r & 1 ? BIT(CMD_TURN_RIGHT) : 0);
            break;
        case 5: mask = BIT(CMD_BACK) | BIT(CMD_STRAFE_LEFT); break;
        default: mask = (unsigned)r & (BIT(CMD_COUNT) - 1); break;
        }
        hold_mask(w, i, mask);
    }
}

/* The farthest a tick may move a player on one axis (world.h). */
static double reach(const struct world *w)
{
    const struct world_config *c = &w->cfg;
    return fmax(c->walk_speed, c->strafe_speed) * (1 + c->catch_up) /
           c->tick_hz;
}

/* Join up to n players, step random commands for `ticks`, churn a little
 * (a leave and a join every 97 ticks), check every invariant every tick. */
static void random_walk(const struct map *m, int n, long ticks, uint64_t seed,
                        const char *what)
{
    struct world w;
    init(&w, m, n, seed);
    for (int i = 0; i < n; i++)
        world_join(&w);
    cr_assert_gt(w.count, 0, "%s: nobody could join", what);
    check_world(&w, what, 0);
    unsigned char *mode = calloc((size_t)n, 1);
    double *was = calloc(2 * (size_t)n, sizeof *was);
    uint64_t s = seed ^ 0xabcdef;
    long moves = 0, door_ticks = 0;
    double far = 0;
    for (long t = 1; t <= ticks; t++) {
        random_commands(&w, &s, mode);
        for (int i = 0; i < n; i++) {
            was[2 * i] = w.players[i].x;
            was[2 * i + 1] = w.players[i].y;
        }
        world_step(&w);
        check_world(&w, what, t);
        for (int i = 0; i < n; i++) {
            const struct player *p = &w.players[i];
            if (!p->active)
                continue;
            moves += p->moved == w.tick;
            far = fmax(far, fmax(fabs(p->x - was[2 * i]),
                                 fabs(p->y - was[2 * i + 1])));
            if (p->heading % w.cfg.turn_grain != 0)
                cr_assert_fail("%s tick %ld: player %d heading %d off the "
                               "grain", what, t, i, p->heading);
        }
        door_ticks += w.doors_changed == w.tick;
        if (t % 97 == 0) {
            world_leave(&w, (int)(rng_splitmix64(&s) % (uint64_t)n));
            world_join(&w);
            check_world(&w, what, t);
        }
    }
    /* they did move: at least a third of player-ticks changed something */
    cr_assert_gt(moves, ticks * w.count / 3, "%s: only %ld moves", what,
                 moves);
    /* never farther in a tick than the config allows (a join between ticks
     * counts as a jump: only steps are compared, the churn is after) */
    cr_assert_leq(far, reach(&w) * (1 + 1e-12), "%s: a tick moved %.17g",
                  what, far);
    free(was);
    if (m->door_count > 0) {
        fprintf(stderr, "world [%s]: %d doors moved on %ld of %ld ticks\n",
                what, m->door_count, door_ticks, ticks);
        cr_assert_gt(door_ticks, ticks / 10, "%s: the doors hardly moved",
                     what);
    }
    free(mode);
    world_free(&w);
}

static bool touching_below(double v, double r, double c)
{
    return v + r <= c && nextafter(v, INFINITY) + r > c;
}

static bool touching_above(double v, double r, double c)
{
    return v - r >= c && nextafter(v, -INFINITY) - r < c;
}

/* --- random walks -------------------------------------------------------------- */

Test(walk, default_map_64_players_20000_ticks)
{
    struct map m = {0};
    char err[MAP_ERR_MAX];
    cr_assert_eq(map_load_default(&m, err, sizeof err), 0, "%s", err);
    random_walk(&m, 64, 20000, 1, "default");
    map_free(&m);
}

Test(walk, random_map_64_players_20000_ticks)
{
    struct map m = {0};
    char *t = random_map_text(42, 48, 32);
    parse(&m, t);
    free(t);
    random_walk(&m, 64, 20000, 2, "random");
    map_free(&m);
}

Test(walk, crowded_room_and_far_coordinates)
{
    /* 64 players in a 10 x 10 room: they push each other all the time.
     * The map is shifted to far (and negative) coordinates, as the
     * benchmarks do. */
    struct map m = {0};
    parse(&m, "12 12\n############\n#S........S#\n#..........#\n"
              "#..........#\n#..........#\n#....##....#\n#....##....#\n"
              "#..........#\n#..........#\n#..........#\n#S........S#\n"
              "############\n");
    m.x0 = -3000;
    m.y0 = 100000;
    random_walk(&m, 64, 5000, 3, "crowded");
    map_free(&m);
}

Test(walk, maze_and_corner_touching_walls)
{
    struct map m = {0};
    load(&m, "maps/maze.map");
    random_walk(&m, 16, 5000, 4, "maze");
    map_free(&m);
    load(&m, "maps/arena.map");
    random_walk(&m, 64, 5000, 5, "arena");
    map_free(&m);
}

/* --- collision ------------------------------------------------------------------ */

static const char *room5 =
    "5 5\n#####\n#...#\n#.S.#\n#...#\n#####\n";

Test(collision, pressed_into_corners_at_many_angles)
{
    struct map m = {0};
    parse(&m, room5);
    const double r = 0.2;
    for (int h = 0; h < ANGLE_UNITS; h += 7) {
        struct world w;
        init(&w, &m, 1, (uint64_t)h);
        int id = world_join(&w);
        cr_assert_eq(id, 0);
        cr_assert_float_eq(w.players[0].x, 2.5, 0);
        w.players[0].heading = h;
        hold_mask(&w, id, BIT(CMD_FORWARD));
        for (int t = 0; t < 1000; t++) {
            world_step(&w);
            check_world(&w, "corner", t);
        }
        const struct player *p = world_player(&w, id);
        double dx, dy;
        angle_dir(h, &dx, &dy);
        /* touching exactly the walls it walks into: the interior is
         * [1, 4) x [1, 4).  Off the axes by 3 degrees or more, 1000 steps
         * reach the corner. */
        int off = h % ANGLE_QUARTER;
        bool corner = off >= 30 && off <= ANGLE_QUARTER - 30;
        if (dx > 0 && (corner || fabs(dx) > 0.5))
            cr_assert(touching_below(p->x, r, 4.0), "h %d x %.17g", h, p->x);
        if (dx < 0 && (corner || fabs(dx) > 0.5))
            cr_assert(touching_above(p->x, r, 1.0), "h %d x %.17g", h, p->x);
        if (dy > 0 && (corner || fabs(dy) > 0.5))
            cr_assert(touching_below(p->y, r, 4.0), "h %d y %.17g", h, p->y);
        if (dy < 0 && (corner || fabs(dy) > 0.5))
            cr_assert(touching_above(p->y, r, 1.0), "h %d y %.17g", h, p->y);
        if (corner) {
            /* in the corner, pressing on changes nothing */
            uint64_t moved = p->moved;
            double x = p->x, y = p->y;
            for (int t = 0; t < 10; t++)
                world_step(&w);
            cr_assert_eq(p->x, x);
            cr_assert_eq(p->y, y);
            cr_assert_eq(p->moved, moved);
        }
        world_free(&w);
    }
    map_free(&m);
}

Test(collision, sliding_along_a_wall)
{
    /* Walk north-east (heading -45 degrees) from (3.5, 2.5) into the north
     * wall (row 0): y stops touching it at 1.2, x keeps going by the full
     * x part of every step.  The same walk in the open (from (3.5, 12.5))
     * gives the steps it should take, nudge, ramp and all. */
    struct map m = {0}, open = {0};
    parse(&m, "12 5\n############\n#..........#\n#..S.......#\n"
              "#..........#\n############\n");
    parse(&open, "12 20\n############\n#..........#\n#..........#\n"
                 "#..........#\n#..........#\n#..........#\n#..........#\n"
                 "#..........#\n#..........#\n#..........#\n#..........#\n"
                 "#..........#\n#..S.......#\n#..........#\n#..........#\n"
                 "#..........#\n#..........#\n#..........#\n#..........#\n"
                 "############\n");
    struct world w, v;
    init(&w, &m, 1, 9);
    init(&v, &open, 1, 9);
    int id = world_join(&w);
    cr_assert_eq(world_join(&v), id);
    struct player *p = &w.players[id], *q = &v.players[id];
    cr_assert_eq(p->x, 3.5);
    cr_assert_eq(p->y, 2.5);
    cr_assert_eq(q->y, 12.5);
    p->heading = q->heading = angle_wrap(-ANGLE_UNITS / 8);
    hold_mask(&w, id, BIT(CMD_FORWARD));
    hold_mask(&v, id, BIT(CMD_FORWARD));
    bool stopped = false;
    for (int t = 0; t < 40; t++) {
        double y = p->y, qy = q->y;
        world_step(&w);
        world_step(&v);
        check_world(&w, "slide", t);
        /* x: exactly the open walk's, every tick */
        cr_assert_eq(p->x, q->x, "tick %d: x %.17g, open %.17g", t, p->x,
                     q->x);
        cr_assert_lt(q->y, qy, "tick %d: the open walk goes north", t);
        if (touching_above(p->y, 0.2, 1.0)) {
            stopped = true;
        } else {
            cr_assert_not(stopped, "tick %d: left the wall", t);
            cr_assert_float_eq(p->y - y, q->y - qy, 1e-12, "tick %d", t);
        }
    }
    cr_assert(stopped, "never reached the wall: y %.17g", p->y);
    cr_assert_gt(p->x, 3.5 + 1.5, "slid only to %.17g", p->x);
    /* on to the east wall: then it is stuck in the corner */
    for (int t = 0; t < 200; t++)
        world_step(&w);
    cr_assert(touching_below(p->x, 0.2, 11.0));
    cr_assert(touching_above(p->y, 0.2, 1.0));
    world_free(&w);
    world_free(&v);
    map_free(&m);
    map_free(&open);
}

Test(collision, strafe_and_diagonal_never_exceed_the_faster_speed)
{
    struct map m = {0};
    load(&m, "maps/arena.map");
    struct world w;
    init(&w, &m, 1, 11);
    int id = world_join(&w);
    struct player *p = &w.players[id];
    const double walk = w.cfg.walk_speed / w.cfg.tick_hz;
    const double strafe = w.cfg.strafe_speed / w.cfg.tick_hz;
    /* forward + strafe right, both at full speed (held long enough for the
     * ramp and any catching up to be over): one tick goes as far as a walk
     * alone, in the direction of (walk, strafe) turned by the heading */
    cr_assert_eq(world_place(&w, id, 20.5, 20.5, 0), 0);
    hold_for(&w, id, BIT(CMD_FORWARD) | BIT(CMD_STRAFE_RIGHT), 60);
    for (int h = 0; h < ANGLE_UNITS; h += 13) {
        p->x = 20.5;
        p->y = 20.5;
        p->heading = h;
        world_step(&w);
        double dx = p->x - 20.5, dy = p->y - 20.5;
        cr_assert_float_eq(hypot(dx, dy), walk, 1e-12, "h %d", h);
        double hx, hy;
        angle_dir(h, &hx, &hy);
        double k = walk / hypot(walk, strafe);
        cr_assert_float_eq(dx, k * (walk * hx - strafe * hy), 1e-12);
        cr_assert_float_eq(dy, k * (walk * hy + strafe * hx), 1e-12);
    }
    /* strafe right at heading 0 goes south (+y), exactly, at its speed */
    hold_for(&w, id, 0, 10);
    cr_assert_eq(world_place(&w, id, 20.5, 20.5, 0), 0);
    hold_for(&w, id, BIT(CMD_STRAFE_RIGHT), 60);
    double y = p->y;
    world_step(&w);
    cr_assert_eq(p->x, 20.5);
    cr_assert_float_eq(p->y - y, strafe, 1e-12);
    /* both ways at once cancel, exactly, from their first tick */
    hold_for(&w, id, 0, 10);
    cr_assert_eq(world_place(&w, id, 20.5, 20.5, 0), 0);
    uint64_t walked = p->walked;
    hold_for(&w, id, BIT(CMD_STRAFE_LEFT) | BIT(CMD_STRAFE_RIGHT), 30);
    cr_assert_eq(p->x, 20.5);
    cr_assert_eq(p->y, 20.5);
    cr_assert_eq(p->walked, walked);
    world_free(&w);
    map_free(&m);
}

Test(collision, players_stop_touching_each_other)
{
    struct map m = {0};
    parse(&m, "12 3\n############\n#S........S#\n############\n");
    struct world w;
    init(&w, &m, 2, 5);
    int a = world_join(&w), b = world_join(&w);
    cr_assert_geq(a, 0);
    cr_assert_geq(b, 0);
    struct player *pa = &w.players[a], *pb = &w.players[b];
    /* the second one takes the other end */
    cr_assert_eq(fabs(pa->x - pb->x), 9.0);
    struct player *west = pa->x < pb->x ? pa : pb;
    struct player *east = pa->x < pb->x ? pb : pa;
    west->heading = 0;
    east->heading = ANGLE_UNITS / 2;
    hold_mask(&w, a, BIT(CMD_FORWARD));
    hold_mask(&w, b, BIT(CMD_FORWARD));
    for (int t = 0; t < 100; t++) {
        world_step(&w);
        check_world(&w, "face to face", t);
    }
    /* touching exactly: any nearer and they would overlap */
    cr_assert(east->x - west->x >= 0.4);
    cr_assert(east->x - nextafter(west->x, INFINITY) < 0.4);
    cr_assert_eq(west->y, east->y);
    world_free(&w);
    map_free(&m);
}

/* --- headings, inputs, ticks -------------------------------------------------- */

/* A tap of c at the world's level: tentative for one tick (a tap's lease
 * ends long before its nudge does), then ticks until it has settled. */
static void tap(struct world *w, int id, enum cmd c)
{
    struct player_input in = {0};
    in.state[c] = INPUT_TENTATIVE;
    in.lasts[c] = 1.0 / w->cfg.tick_hz;
    cr_assert_eq(world_input(w, id, &in), 0);
    for (int t = 0; t < 20; t++)
        world_step(w);
    cr_assert_not(w->players[id].act[c].active, "a tap still moving");
}

Test(heading, taps_each_way_return_exactly)
{
    struct map m = {0};
    parse(&m, room5);
    struct world w;
    init(&w, &m, 1, 1);
    int id = world_join(&w);
    const struct player *p = world_player(&w, id);
    const int start = p->heading, t = w.cfg.turn_tap;
    double x = p->x, y = p->y;
    for (long i = 0; i < 20000; i++) {
        int h = p->heading;
        tap(&w, id, CMD_TURN_LEFT);
        cr_assert_eq(p->heading, angle_wrap(h - t), "tap %ld", i);
    }
    cr_assert_eq(p->heading, angle_wrap(start - 20000L * t));
    for (long i = 0; i < 20000; i++)
        tap(&w, id, CMD_TURN_RIGHT);
    cr_assert_eq(p->heading, start);
    cr_assert_eq(p->x, x);
    cr_assert_eq(p->y, y);
    /* 120 taps of 3 degrees are exactly one full turn */
    for (int i = 0; i < ANGLE_UNITS / t; i++) {
        tap(&w, id, CMD_TURN_RIGHT);
        cr_assert_eq(p->heading, angle_wrap(start + (i + 1) * t));
    }
    cr_assert_eq(p->heading, start);
    world_free(&w);
    map_free(&m);
}

/* Every tick's turn is on the grain, and a turn that ends settles on the
 * tap lattice, at every tick rate and for every length of hold. */
static void grain_at(int tick_hz, const struct map *m)
{
    struct world_config c;
    world_config_default(&c);
    c.capacity = 1;
    c.tick_hz = tick_hz;
    struct world w;
    cr_assert_eq(world_init(&w, m, &c), 0, "%d Hz", tick_hz);
    int id = world_join(&w);
    const struct player *p = world_player(&w, id);
    uint64_t s = (uint64_t)tick_hz;
    for (int hold = 1; hold <= 3 * tick_hz; hold += 1 + hold / 8) {
        enum cmd turn = rng_splitmix64(&s) & 1 ? CMD_TURN_LEFT
                                               : CMD_TURN_RIGHT;
        for (int phase = 0; phase < 2; phase++) {
            hold_mask(&w, id, phase == 0 ? BIT(turn) : 0);
            for (int t = 0; t < (phase == 0 ? hold : 2 * tick_hz); t++) {
                int h = p->heading;
                world_step(&w);
                int d = angle_wrap((long)p->heading - h + ANGLE_UNITS / 2) -
                        ANGLE_UNITS / 2;
                if (d % c.turn_grain != 0)
                    cr_assert_fail("%d Hz, hold %d: a tick turned %d units",
                                   tick_hz, hold, d);
            }
        }
        cr_assert_eq(p->heading % c.turn_tap, 0, "%d Hz, hold %d ticks: "
                     "stopped at %d", tick_hz, hold, p->heading);
    }
    world_free(&w);
}

Test(heading, turns_on_the_grain_stop_on_the_tap_lattice)
{
    struct map m = {0};
    parse(&m, room5);
    const int rates[] = {10, 20, 25, 30, 45, 60, 100, 120, 1000};
    for (size_t k = 0; k < sizeof rates / sizeof rates[0]; k++)
        grain_at(rates[k], &m);
    map_free(&m);
}

Test(heading, every_axis_from_every_spawn_heading)
{
    /* Spawn headings are multiples of 45 degrees, on the tap lattice: taps
     * reach each axis heading exactly, both ways, and so they do after any
     * held turn (which stops on the lattice). */
    struct map m = {0};
    parse(&m, room5);
    struct world w;
    init(&w, &m, 1, 3);
    int id = world_join(&w);
    struct player *p = &w.players[id];
    const int t = w.cfg.turn_tap;
    uint64_t s = 5;
    for (int spawn = 0; spawn < ANGLE_UNITS; spawn += ANGLE_UNITS / 8) {
        for (int trial = 0; trial < 2; trial++) {
            p->heading = spawn;
            if (trial == 1) /* some held turn first */
                hold_for(&w, id, BIT(CMD_TURN_LEFT),
                         1 + (int)(rng_splitmix64(&s) % 60));
            hold_for(&w, id, 0, 30);
            int from = p->heading;
            cr_assert_eq(from % t, 0);
            for (int axis = 0; axis < ANGLE_UNITS; axis += ANGLE_QUARTER) {
                p->heading = from;
                int n = angle_wrap(axis - from) / t;
                for (int i = 0; i < n; i++)
                    tap(&w, id, CMD_TURN_RIGHT);
                cr_assert_eq(p->heading, axis, "from %d right", from);
                p->heading = from;
                n = angle_wrap(from - axis) / t;
                for (int i = 0; i < n; i++)
                    tap(&w, id, CMD_TURN_LEFT);
                cr_assert_eq(p->heading, axis, "from %d left", from);
            }
        }
    }
    world_free(&w);
    map_free(&m);
}

Test(input, leases_and_bad_values)
{
    struct map m = {0};
    parse(&m, room5);
    struct world w;
    init(&w, &m, 2, 1);
    int id = world_join(&w);
    struct player *p = &w.players[id];
    p->heading = 0;
    struct player_input in = {0};
    /* a state lasts its lease rounded up to ticks: 0.1 s is 3 at 30 Hz,
     * 0.11 s is 4 */
    const double lasts[] = {0.1, 0.11, 1.0 / 30, 0.001};
    const int ticks[] = {3, 4, 1, 1};
    for (int k = 0; k < 4; k++) {
        in.state[CMD_FORWARD] = INPUT_TENTATIVE;
        in.lasts[CMD_FORWARD] = lasts[k];
        cr_assert_eq(world_input(&w, id, &in), 0);
        int on = 0;
        for (int t = 0; t < 10; t++) {
            world_step(&w);
            on += p->act[CMD_FORWARD].input == INPUT_TENTATIVE;
        }
        cr_assert_eq(on, ticks[k], "%g s: %d ticks", lasts[k], on);
        cr_assert_eq(p->act[CMD_FORWARD].input, INPUT_OFF);
    }
    /* INFINITY: until the next call */
    in.state[CMD_TURN_RIGHT] = INPUT_HELD;
    in.lasts[CMD_TURN_RIGHT] = INFINITY;
    in.state[CMD_FORWARD] = INPUT_OFF;
    cr_assert_eq(world_input(&w, id, &in), 0);
    uint64_t walked = p->walked;
    for (int t = 0; t < 3000; t++)
        world_step(&w);
    cr_assert_eq(p->act[CMD_TURN_RIGHT].input, INPUT_HELD);
    cr_assert_eq(p->moved, w.tick);
    cr_assert_eq(p->walked, walked, "turning is not walking");
    /* nothing held, nothing pending: then nothing changes, not even moved */
    in.state[CMD_TURN_RIGHT] = INPUT_OFF;
    cr_assert_eq(world_input(&w, id, &in), 0);
    for (int t = 0; t < 30; t++)
        world_step(&w);
    uint64_t moved = p->moved;
    int heading = p->heading;
    cr_assert_eq(heading % w.cfg.turn_tap, 0);
    for (int t = 0; t < 30; t++)
        world_step(&w);
    cr_assert_eq(p->moved, moved);
    cr_assert_eq(p->heading, heading);
    /* a lease of 0 or less is off */
    in.state[CMD_FORWARD] = INPUT_HELD;
    in.lasts[CMD_FORWARD] = 0;
    cr_assert_eq(world_input(&w, id, &in), 0);
    cr_assert_eq(p->act[CMD_FORWARD].input, INPUT_OFF);
    in.lasts[CMD_FORWARD] = -1;
    cr_assert_eq(world_input(&w, id, &in), 0);
    world_step(&w);
    cr_assert_eq(p->walked, walked);
    /* a tap walks */
    in.lasts[CMD_FORWARD] = 0.5;
    cr_assert_eq(world_input(&w, id, &in), 0);
    world_step(&w);
    cr_assert_eq(p->walked, w.tick, "a step is walking");
    /* bad ids, states and durations change nothing */
    struct player_action before[CMD_COUNT];
    memcpy(before, p->act, sizeof before);
    struct player_input bad = in;
    bad.state[CMD_BACK] = INPUT_HELD + 1;
    cr_assert_eq(world_input(&w, id, &bad), -1);
    bad = in;
    bad.state[CMD_BACK] = INPUT_HELD;
    bad.lasts[CMD_BACK] = NAN;
    cr_assert_eq(world_input(&w, id, &bad), -1);
    bad.state[CMD_BACK] = INPUT_OFF; /* NaN ignored when off */
    bad.state[CMD_FORWARD] = INPUT_OFF;
    cr_assert_eq(memcmp(before, p->act, sizeof before), 0);
    cr_assert_eq(world_input(&w, id, NULL), -1);
    cr_assert_eq(world_input(&w, -1, &in), -1);
    cr_assert_eq(world_input(&w, 1, &in), -1); /* inactive */
    cr_assert_eq(world_input(&w, 2, &in), -1);
    cr_assert_eq(world_input(NULL, 0, &in), -1);
    cr_assert_eq(memcmp(before, p->act, sizeof before), 0);
    cr_assert_eq(world_input(&w, id, &bad), 0);
    cr_assert_eq(p->act[CMD_FORWARD].input, INPUT_OFF);
    world_free(&w);
    map_free(&m);
}

Test(input, ticks_count_and_joined)
{
    struct map m = {0};
    parse(&m, room5);
    struct world w;
    init(&w, &m, 1, 1);
    cr_assert_eq(w.tick, 0);
    world_step(&w);
    world_step(&w);
    int id = world_join(&w);
    cr_assert_eq(w.players[id].joined, 2);
    cr_assert_eq(w.players[id].moved, 2);
    world_step(&w);
    cr_assert_eq(w.tick, 3);
    world_free(&w);
    map_free(&m);
}

/* --- determinism ------------------------------------------------------------------ */

static void scripted_run(struct world *w, const struct map *m, uint64_t seed,
                         long ticks)
{
    init(w, m, 40, seed);
    uint64_t s = 777; /* the same commands whatever the world's seed */
    unsigned char mode[40] = {0};
    for (int i = 0; i < 30; i++)
        world_join(w);
    for (long t = 0; t < ticks; t++) {
        random_commands(w, &s, mode);
        world_step(w);
        if (t % 50 == 0) {
            world_leave(w, (int)(rng_splitmix64(&s) % 40));
            world_join(w);
        }
    }
}

Test(determinism, same_config_same_commands_same_world)
{
    struct map m = {0};
    load(&m, "maps/arena.map");
    struct world a, b;
    scripted_run(&a, &m, 123, 3000);
    scripted_run(&b, &m, 123, 3000);
    cr_assert_eq(a.count, b.count);
    cr_assert_eq(a.tick, b.tick);
    cr_assert_eq(a.rng, b.rng);
    cr_assert_eq(memcmp(a.players, b.players,
                        sizeof(struct player) * (size_t)a.cfg.capacity),
                 0);
    /* another seed: other tie-breaks, another world */
    struct world c;
    scripted_run(&c, &m, 124, 3000);
    cr_assert_neq(memcmp(a.players, c.players,
                         sizeof(struct player) * (size_t)a.cfg.capacity),
                  0);
    world_free(&a);
    world_free(&b);
    world_free(&c);
    map_free(&m);
}

Test(determinism, seed_decides_spawn_tie_breaks)
{
    /* In an empty world every 'S' cell ties: the seed picks one. */
    struct map m = {0};
    load(&m, "maps/arena.map");
    double xs[32], ys[32];
    int distinct = 0;
    for (int s = 0; s < 32; s++) {
        struct world w, v;
        init(&w, &m, 4, (uint64_t)s);
        init(&v, &m, 4, (uint64_t)s);
        int id = world_join(&w);
        world_join(&v);
        xs[s] = w.players[id].x;
        ys[s] = w.players[id].y;
        cr_assert_eq(xs[s], v.players[id].x);
        cr_assert_eq(ys[s], v.players[id].y);
        cr_assert_eq(w.players[id].heading, v.players[id].heading);
        bool fresh = true;
        for (int k = 0; k < s; k++)
            fresh &= xs[k] != xs[s] || ys[k] != ys[s];
        distinct += fresh;
        world_free(&w);
        world_free(&v);
    }
    cr_assert_geq(distinct, 4, "only %d spawn places over 32 seeds",
                  distinct);
    map_free(&m);
}

/* --- joins, leaves, capacity ------------------------------------------------------ */

Test(join, capacity_full_and_letters_reused)
{
    struct map m = {0};
    load(&m, "maps/arena.map");
    struct world w;
    init(&w, &m, 4, 1);
    for (int i = 0; i < 4; i++) {
        cr_assert_eq(world_join(&w), i);
        cr_assert_eq(world_player(&w, i)->letter, "ABCD"[i]);
    }
    cr_assert_eq(world_join(&w), -1);
    cr_assert_eq(w.count, 4);
    world_leave(&w, 1);
    cr_assert_null(world_player(&w, 1));
    cr_assert_eq(w.count, 3);
    world_leave(&w, 1); /* no-op */
    world_leave(&w, -5);
    world_leave(&w, 99);
    cr_assert_eq(w.count, 3);
    cr_assert_eq(world_join(&w), 1); /* the lowest free slot */
    cr_assert_eq(world_player(&w, 1)->letter, 'B');
    cr_assert_eq(world_join(&w), -1);
    world_free(&w);

    /* letters wrap after 62 slots */
    init(&w, &m, 70, 1);
    for (int i = 0; i < 70; i++)
        cr_assert_eq(world_join(&w), i);
    cr_assert_eq(world_player(&w, 61)->letter, '9');
    cr_assert_eq(world_player(&w, 62)->letter, 'A');
    cr_assert_eq(world_player(&w, 69)->letter, 'H');
    check_world(&w, "70 joined", 0);
    world_free(&w);
    cr_assert_null(w.players);
    map_free(&m);
}

Test(join, no_free_place)
{
    struct map m = {0};
    load(&m, "maps/small.map"); /* one cell */
    struct world w;
    init(&w, &m, 2, 1);
    cr_assert_eq(world_join(&w), 0);
    cr_assert_eq(world_player(&w, 0)->x, 1.5);
    cr_assert_eq(world_join(&w), -1);
    world_leave(&w, 0);
    cr_assert_eq(world_join(&w), 0);
    world_free(&w);
    map_free(&m);
}

Test(join, world_player_bad_ids)
{
    struct map m = {0};
    parse(&m, room5);
    struct world w;
    init(&w, &m, 3, 1);
    cr_assert_null(world_player(&w, 0));
    cr_assert_eq(world_join(&w), 0);
    cr_assert_not_null(world_player(&w, 0));
    cr_assert_null(world_player(&w, 1));
    cr_assert_null(world_player(&w, -1));
    cr_assert_null(world_player(&w, 3));
    cr_assert_null(world_player(NULL, 0));
    world_free(&w);
    world_free(&w); /* safe twice */
    cr_assert_null(world_player(&w, 0));
    map_free(&m);
}

Test(config, bad_values_rejected)
{
    struct map m = {0};
    parse(&m, room5);
    struct world_config good;
    world_config_default(&good);
    cr_assert_eq(good.capacity, 64);
    cr_assert_float_eq(good.radius, 0.2, 0);
    cr_assert_eq(good.tick_hz, 30);
    cr_assert_float_eq(good.walk_speed, 3.0, 0);
    cr_assert_float_eq(good.strafe_speed, 2.5, 0);
    cr_assert_float_eq(good.turn_speed, 120.0, 0);
    cr_assert_eq(good.turn_tap, 30);
    cr_assert_eq(good.turn_grain, 10);
    cr_assert_float_eq(good.nudge, 0.1, 0);
    cr_assert_float_eq(good.catch_up, 0.5, 0);
    cr_assert_float_eq(good.door_open_time, 1.0, 0);
    cr_assert_float_eq(good.door_wait_time, 4.0, 0);
    cr_assert_float_eq(good.door_close_time, 1.0, 0);
    cr_assert_float_eq(good.use_reach, 1.5, 0);
    struct world w;
    cr_assert_eq(world_init(&w, &m, &good), 0);
    world_free(&w);
    cr_assert_eq(world_init(&w, &m, NULL), 0); /* NULL: the defaults */
    cr_assert_eq(w.cfg.capacity, 64);
    world_free(&w);

    struct world_config c;
#define BAD(field, value)                                                     \
    do {                                                                      \
        c = good;                                                             \
        c.field = value;                                                      \
        memset(&w, 0x5a, sizeof w);                                           \
        cr_assert_lt(world_init(&w, &m, &c), 0, #field " = " #value);          \
        cr_assert_null(w.players);                                            \
    } while (0)
    BAD(capacity, 0);
    BAD(capacity, -1);
    BAD(capacity, WORLD_CAPACITY_MAX + 1);
    BAD(radius, 0);
    BAD(radius, -0.2);
    BAD(radius, 0.5);
    BAD(radius, NAN);
    BAD(radius, INFINITY);
    BAD(tick_hz, 0);
    BAD(tick_hz, WORLD_TICK_HZ_MAX + 1);
    /* a tick's step, walk 3 * (1 + 0.5 catching up) / tick_hz, must stay
     * below 1 - 2 * 0.2 = 0.6 */
    BAD(tick_hz, 7);
    BAD(walk_speed, 0);
    BAD(walk_speed, -3);
    BAD(walk_speed, NAN);
    BAD(walk_speed, 12.0); /* 12 * 1.5 / 30 = 0.6 */
    BAD(strafe_speed, 0);
    BAD(strafe_speed, 12.0);
    BAD(strafe_speed, INFINITY);
    BAD(turn_speed, 0);
    BAD(turn_speed, NAN);
    BAD(turn_speed, 36000.0); /* half a turn a tick */
    BAD(turn_tap, 0);
    BAD(turn_tap, 25);  /* not a multiple of the grain */
    BAD(turn_tap, 40);  /* does not divide 450: 45 degrees unreachable */
    BAD(turn_tap, 900);
    BAD(turn_grain, 0);
    BAD(turn_grain, -10);
    BAD(turn_grain, 60); /* above the tap */
    BAD(nudge, -0.1);
    BAD(nudge, NAN);
    BAD(ramp_up, -1);
    BAD(ramp_down, INFINITY);
    BAD(creep, -0.1);
    BAD(creep, 1.5);
    BAD(catch_up, -0.5);
    BAD(catch_up, 1.5);
    BAD(catch_up, NAN);
    BAD(door_open_time, 0);
    BAD(door_open_time, NAN);
    BAD(door_close_time, -1);
    BAD(door_close_time, INFINITY);
    BAD(door_wait_time, -0.5);
    BAD(door_wait_time, DOOR_SECONDS_MAX + 1);
    BAD(use_reach, 0);
    BAD(use_reach, NAN);
    BAD(use_reach, WORLD_USE_REACH_MAX + 1);
#undef BAD
    const struct {
        int hz;
        double walk, catch_up;
        int tap, grain;
    } ok[] = {
        {8, 3.0, 0.5, 30, 10},  /* 0.5625 a tick */
        {30, 11.9, 0.5, 30, 10},
        {30, 3.0, 1.0, 450, 10},
        {1000, 3.0, 0.0, 5, 5},
        {1, 0.5, 0.0, 30, 1},
    };
    for (size_t k = 0; k < sizeof ok / sizeof ok[0]; k++) {
        c = good;
        c.tick_hz = ok[k].hz;
        c.walk_speed = ok[k].walk;
        c.strafe_speed = fmin(c.strafe_speed, ok[k].walk);
        c.catch_up = ok[k].catch_up;
        c.turn_tap = ok[k].tap;
        c.turn_grain = ok[k].grain;
        cr_assert_eq(world_init(&w, &m, &c), 0, "ok %zu", k);
        world_free(&w);
    }
    c = good;
    c.capacity = WORLD_CAPACITY_MAX;
    cr_assert_eq(world_init(&w, &m, &c), 0);
    world_free(&w);

    /* bad maps */
    cr_assert_lt(world_init(&w, NULL, &good), 0);
    struct map walls = m;
    unsigned char cells[9];
    memset(cells, MAP_WALL, sizeof cells);
    walls.w = walls.h = 3;
    walls.cells = cells;
    cr_assert_lt(world_init(&w, &walls, &good), 0);
    cr_assert_lt(world_init(NULL, &m, &good), 0);
    map_free(&m);
}

/* --- spawn rules ------------------------------------------------------------------ */

Test(spawn, prefers_s_cells_then_floor)
{
    struct map m = {0};
    /* 2 'S' cells in a room of floor */
    parse(&m, "8 5\n########\n#S.....#\n#......#\n#.....S#\n########\n");
    struct world w;
    init(&w, &m, 8, 3);
    int a = world_join(&w), b = world_join(&w);
    const struct player *pa = world_player(&w, a), *pb = world_player(&w, b);
    double sx[2] = {1.5, 6.5}, sy[2] = {1.5, 3.5};
    cr_assert((pa->x == sx[0] && pa->y == sy[0]) ||
              (pa->x == sx[1] && pa->y == sy[1]));
    cr_assert((pb->x == sx[0] && pb->y == sy[0]) ||
              (pb->x == sx[1] && pb->y == sy[1]));
    cr_assert(pa->x != pb->x);
    /* both taken: the next one still finds a floor cell */
    int c = world_join(&w);
    cr_assert_geq(c, 0);
    const struct player *pc = world_player(&w, c);
    cr_assert_eq(pc->x - floor(pc->x), 0.5);
    cr_assert_eq(pc->y - floor(pc->y), 0.5);
    check_world(&w, "spawn", 0);
    world_free(&w);
    map_free(&m);
}

Test(spawn, farthest_from_everyone)
{
    /* Three rooms (no line of sight between them) with one 'S' each, at
     * x = 1, 9 and 20.  Whoever comes second goes to the room farthest
     * from the first; the third fills the last one. */
    struct map m = {0};
    parse(&m, "23 3\n#######################\n"
              "#S######S###########S##\n"
              "#######################\n");
    for (int s = 0; s < 16; s++) {
        struct world w;
        init(&w, &m, 3, (uint64_t)s);
        int a = world_join(&w), b = world_join(&w), c = world_join(&w);
        cr_assert(a >= 0 && b >= 0 && c >= 0);
        double xa = w.players[a].x, xb = w.players[b].x;
        double cand[3] = {1.5, 8.5, 20.5}, far = 0;
        for (int k = 0; k < 3; k++)
            far = fmax(far, fabs(cand[k] - xa));
        cr_assert_eq(fabs(xb - xa), far, "seed %d: a %g b %g", s, xa, xb);
        cr_assert_eq(world_join(&w), -1);
        world_free(&w);
    }
    map_free(&m);
}

Test(spawn, avoids_being_seen)
{
    /* A stands at (1.5, 1.5).  'S' cells: (7,1) along the corridor at
     * distance 6 and (1,4) down the side passage at distance 3. */
    struct map m = {0};
    parse(&m, "9 6\n#########\n#S.....S#\n#.#######\n#.#######\n"
              "#S#######\n#########\n");
    struct {
        int heading;
        double bx, by;
    } cases[] = {
        {0, 1.5, 4.5},                  /* A looks east at (7,1): avoid */
        {ANGLE_UNITS / 2, 7.5, 1.5},    /* looks west: the farther one */
        {ANGLE_QUARTER, 7.5, 1.5},      /* looks south at (1,4): avoid */
        {3 * ANGLE_QUARTER, 7.5, 1.5},  /* looks north at a wall */
        {250, 1.5, 4.5},                /* 25 degrees off: still seen */
        {350, 7.5, 1.5},                /* 35 degrees: out of view */
    };
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        struct world w;
        init(&w, &m, 2, 7);
        int a = world_join(&w);
        w.players[a].x = 1.5;
        w.players[a].y = 1.5;
        w.players[a].heading = cases[k].heading;
        int b = world_join(&w);
        cr_assert_geq(b, 0);
        cr_assert_eq(w.players[b].x, cases[k].bx, "case %zu", k);
        cr_assert_eq(w.players[b].y, cases[k].by, "case %zu", k);
        world_free(&w);
    }
    map_free(&m);

    /* In view but behind a wall is not in sight.  A looks east; (7,1) is
     * behind the wall (4,1), so the farther place is fine.  And a line of
     * sight exactly through the corner where two walls touch, (3,2) and
     * (2,3) at the point (3,3), is blocked too: (4,4) is not seen. */
    struct {
        const char *map;
        int heading;
        double bx, by;
    } hidden[] = {
        {"9 4\n#########\n#S..#..S#\n#.#######\n#S#######\n", 0, 7.5, 1.5},
        {"7 7\n#######\n#S....#\n#..#..#\n#.#...#\n#S..S.#\n#.....#\n"
         "#######\n", ANGLE_UNITS / 8, 4.5, 4.5},
    };
    for (size_t k = 0; k < sizeof hidden / sizeof hidden[0]; k++) {
        parse(&m, hidden[k].map);
        struct world w;
        init(&w, &m, 2, 7);
        int a = world_join(&w);
        w.players[a].x = 1.5;
        w.players[a].y = 1.5;
        w.players[a].heading = hidden[k].heading;
        int b = world_join(&w);
        cr_assert_eq(w.players[b].x, hidden[k].bx, "hidden %zu", k);
        cr_assert_eq(w.players[b].y, hidden[k].by, "hidden %zu", k);
        world_free(&w);
        map_free(&m);
    }

    /* seen only up to 16 units: on a long corridor the far end is fine */
    parse(&m, "24 6\n########################\n#S....................S#\n"
              "#.######################\n#.######################\n"
              "#S######################\n########################\n");
    struct world w;
    init(&w, &m, 2, 7);
    int a = world_join(&w);
    w.players[a].x = 1.5;
    w.players[a].y = 1.5;
    w.players[a].heading = 0; /* looking at (22,1), 21 units away */
    int b = world_join(&w);
    cr_assert_eq(w.players[b].x, 22.5);
    world_free(&w);
    map_free(&m);
}

Test(spawn, equal_distances_tie_at_random)
{
    /* A in the middle of a corridor, looking at the wall: both ends are 4
     * units away, and the seed decides between them. */
    struct map m = {0};
    parse(&m, "11 3\n###########\n#S...S...S#\n###########\n");
    int left = 0, right = 0;
    for (int s = 0; s < 32; s++) {
        struct world w;
        init(&w, &m, 2, (uint64_t)s);
        int a = world_join(&w);
        w.players[a].x = 5.5;
        w.players[a].y = 1.5;
        w.players[a].heading = 3 * ANGLE_QUARTER;
        int b = world_join(&w);
        left += w.players[b].x == 1.5;
        right += w.players[b].x == 9.5;
        world_free(&w);
    }
    cr_assert_eq(left + right, 32);
    cr_assert_gt(left, 4, "left %d right %d", left, right);
    cr_assert_gt(right, 4, "left %d right %d", left, right);
    map_free(&m);
}

Test(spawn, heading_faces_the_open)
{
    /* At the west end of an east-west corridor the only open view is east */
    struct map m = {0};
    parse(&m, "12 3\n############\n#S.........#\n############\n");
    for (int s = 0; s < 8; s++) {
        struct world w;
        init(&w, &m, 1, (uint64_t)s);
        int a = world_join(&w);
        cr_assert_eq(w.players[a].heading, 0);
        world_free(&w);
    }
    map_free(&m);
}

/* The walkable run from the centre of (cx, cy) along spawn heading k (the
 * test's own statement of world.c's rule): cells ahead free, and for a
 * diagonal both cells beside each corner it passes. */
static double walk_run(const struct map *m, long cx, long cy, int k)
{
    static const int dir[8][2] = {{1, 0}, {1, 1}, {0, 1}, {-1, 1},
                                  {-1, 0}, {-1, -1}, {0, -1}, {1, -1}};
    int dx = dir[k][0], dy = dir[k][1];
    double run = 0;
    for (int i = 0; i < 64 && run < 16; i++, cx += dx, cy += dy) {
        if (map_is_wall(m, cx + dx, cy + dy) || map_is_wall(m, cx + dx, cy) ||
            map_is_wall(m, cx, cy + dy))
            break;
        run += dx && dy ? sqrt(2) : 1;
    }
    return fmin(run, 16);
}

Test(spawn, heading_along_open_floor_not_past_a_corner)
{
    /* In this east-west corridor the longest view is diagonal, past the
     * corner of the wall below (a ray slips by a corner with one wall),
     * but a player cannot walk that way: it faces along the corridor. */
    struct map m = {0};
    parse(&m, "6 5\n######\n#.S.##\n#.#.##\n#.#.##\n######\n");
    for (int s = 0; s < 16; s++) {
        struct world w;
        init(&w, &m, 1, (uint64_t)s);
        int a = world_join(&w);
        int h = w.players[a].heading;
        cr_assert(h == 0 || h == ANGLE_UNITS / 2, "seed %d: heading %d", s, h);
        world_free(&w);
    }
    map_free(&m);

    /* Every player that joins faces the longest walkable run of its cell,
     * and walks its first cell straight, touching nothing */
    const char *maps[] = {"maps/maze.map", "maps/arena.map",
                          "maps/default.map"};
    for (size_t k = 0; k < sizeof maps / sizeof maps[0]; k++) {
        load(&m, maps[k]);
        struct world w;
        init(&w, &m, 400, 7);
        while (world_join(&w) >= 0)
            ;
        for (int i = 0; i < w.count; i++) {
            const struct player *p = &w.players[i];
            long cx = (long)floor(p->x), cy = (long)floor(p->y);
            double best = 0;
            for (int d = 0; d < 8; d++)
                best = fmax(best, walk_run(&m, cx, cy, d));
            cr_assert_eq(p->heading % (ANGLE_UNITS / 8), 0);
            double run = walk_run(&m, cx, cy, p->heading / (ANGLE_UNITS / 8));
            cr_assert_eq(run, best, "%s: player %d at %ld,%ld heading %d: "
                         "run %g, best %g", maps[k], i, cx, cy, p->heading,
                         run, best);
            if (best > 0)
                cr_assert_gt(run, 0);
        }
        world_free(&w);
        /* one at a time, alone: walking ahead goes straight */
        for (uint64_t s = 0; s < 40; s++) {
            init(&w, &m, 1, s);
            int id = world_join(&w);
            const struct player *p = world_player(&w, id);
            double x0 = p->x, y0 = p->y, dx, dy;
            angle_dir(p->heading, &dx, &dy);
            long cx = (long)floor(x0), cy = (long)floor(y0);
            if (walk_run(&m, cx, cy, p->heading / (ANGLE_UNITS / 8)) == 0) {
                world_free(&w);
                continue;
            }
            hold_mask(&w, id, BIT(CMD_FORWARD));
            double along = 0;
            while (along < 0.9) {
                world_step(&w);
                along = (p->x - x0) * dx + (p->y - y0) * dy;
                double off = (p->x - x0) * -dy + (p->y - y0) * dx;
                cr_assert_float_eq(off, 0, 1e-9, "%s seed %llu: slid",
                                   maps[k], (unsigned long long)s);
                cr_assert_lt(w.tick, 100u, "%s seed %llu: stuck", maps[k],
                             (unsigned long long)s);
            }
            world_free(&w);
        }
        map_free(&m);
    }
}

Test(spawn, huge_open_map_joins_fast)
{
    /* 4096 x 4096 of floor: 16.7 million candidates, sampled */
    struct map m = {0};
    m.w = m.h = MAP_SIDE_MAX;
    m.cells = calloc((size_t)m.w * (size_t)m.h, 1); /* all MAP_FLOOR */
    m.floor_count = m.w * m.h;
    struct world w;
    struct timespec t0, t1, t2;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    init(&w, &m, 256, 1);
    clock_gettime(CLOCK_MONOTONIC, &t1);
    for (int i = 0; i < 256; i++)
        cr_assert_eq(world_join(&w), i);
    clock_gettime(CLOCK_MONOTONIC, &t2);
    check_world(&w, "huge", 0);
    double init_ms = (t1.tv_sec - t0.tv_sec) * 1e3 +
                     (t1.tv_nsec - t0.tv_nsec) / 1e6;
    double join_ms = ((t2.tv_sec - t1.tv_sec) * 1e3 +
                      (t2.tv_nsec - t1.tv_nsec) / 1e6) / 256;
    fprintf(stderr, "world: 4096x4096 open map: init %.1f ms, join %.3f ms "
                    "each (256 players)\n", init_ms, join_ms);
    /* spread out: nobody within 8 units of anybody */
    double dmin = INFINITY;
    for (int i = 0; i < 256; i++)
        for (int j = i + 1; j < 256; j++)
            dmin = fmin(dmin, hypot(w.players[i].x - w.players[j].x,
                                    w.players[i].y - w.players[j].y));
    cr_assert_gt(dmin, 8.0, "nearest pair %g", dmin);
    world_free(&w);
    free(m.cells);
}

Test(spawn, few_players_in_a_huge_capacity_join_fast)
{
    struct map m = {0};
    load(&m, "maps/big.map");
    struct world w;
    init(&w, &m, WORLD_CAPACITY_MAX, 1);
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    for (int i = 0; i < 100; i++)
        cr_assert_eq(world_join(&w), i);
    for (int t = 0; t < 10; t++)
        world_step(&w);
    clock_gettime(CLOCK_MONOTONIC, &t1);
    check_world(&w, "huge capacity", 10);
    fprintf(stderr, "world: capacity %d, 100 joins and 10 steps: %.1f ms\n",
            WORLD_CAPACITY_MAX,
            (t1.tv_sec - t0.tv_sec) * 1e3 + (t1.tv_nsec - t0.tv_nsec) / 1e6);
    world_free(&w);
    map_free(&m);
}

/* --- performance -------------------------------------------------------------------- */

Test(perf, step_with_1000_moving_players)
{
    struct map m = {0};
    load(&m, "maps/big.map");
    struct world w;
    init(&w, &m, 1000, 1);
    struct timespec t0, t1, t2;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    for (int i = 0; i < 1000; i++)
        cr_assert_eq(world_join(&w), i);
    clock_gettime(CLOCK_MONOTONIC, &t1);
    const int ticks = 300;
    uint64_t s = 99;
    long moved = 0;
    double step_ns = 0;
    for (int t = 0; t < ticks; t++) {
        for (int i = 0; i < 1000; i++)
            hold_mask(&w, i, BIT(CMD_FORWARD) |
                                 (rng_splitmix64(&s) % 4 == 0
                                      ? BIT(CMD_TURN_LEFT) : 0));
        struct timespec a, b;
        clock_gettime(CLOCK_MONOTONIC, &a);
        world_step(&w);
        clock_gettime(CLOCK_MONOTONIC, &b);
        step_ns += (b.tv_sec - a.tv_sec) * 1e9 + (b.tv_nsec - a.tv_nsec);
        for (int i = 0; i < 1000; i++)
            moved += w.players[i].moved == w.tick;
    }
    clock_gettime(CLOCK_MONOTONIC, &t2);
    check_world(&w, "perf", ticks);
    double join_ms = ((t1.tv_sec - t0.tv_sec) * 1e3 +
                      (t1.tv_nsec - t0.tv_nsec) / 1e6);
    double step_us = step_ns / ticks / 1e3;
    fprintf(stderr, "world: big.map, 1000 players: 1000 joins %.1f ms, "
                    "world_step %.1f us per tick (%ld of %d player-ticks "
                    "moved)\n", join_ms, step_us, moved, 1000 * ticks);
#if !defined(__SANITIZE_ADDRESS__) && !defined(__OPTIMIZE_SIZE__)
    /* a loose bound, to catch an accidental O(n^2) on a busy machine */
    cr_assert_lt(step_us, 5000.0);
#endif
    world_free(&w);
    map_free(&m);
}

/* --- world_near and world_place -------------------------------------------------- */

/* world_near's answer for one query against the brute-force one: the same
 * set of slots, each once. */
static void check_near(const struct world *w, double x, double y, double r)
{
    unsigned char seen[512] = {0};
    cr_assert_leq(w->cfg.capacity, 512);
    struct world_near it;
    world_near_begin(w, x, y, r, &it);
    int got = 0;
    for (int id; (id = world_near_next(&it)) >= 0;) {
        cr_assert(w->players[id].active, "inactive %d", id);
        cr_assert_not(seen[id], "slot %d twice", id);
        seen[id] = 1;
        got++;
    }
    int want = 0;
    for (int i = 0; i < w->cfg.capacity; i++) {
        const struct player *p = &w->players[i];
        bool in = p->active && fabs(p->x - x) <= r && fabs(p->y - y) <= r;
        want += in;
        cr_assert_eq(seen[i], in, "slot %d at %.3f,%.3f, query %.3f,%.3f r %g",
                     i, p->x, p->y, x, y, r);
    }
    cr_assert_eq(got, want);
}

Test(near, matches_brute_force_through_steps_joins_leaves_and_places)
{
    struct map m = {0};
    char *text = random_map_text(77, 90, 70);
    parse(&m, text);
    free(text);
    struct world w;
    init(&w, &m, 300, 5);
    for (int i = 0; i < 300; i++)
        world_join(&w);
    unsigned char mode[300] = {0};
    uint64_t s = 99;
    for (long t = 0; t < 400; t++) {
        random_commands(&w, &s, mode);
        world_step(&w);
        if (t % 7 == 0) { /* churn between ticks */
            world_leave(&w, (int)(rng_splitmix64(&s) % 300));
            world_join(&w);
            int id = (int)(rng_splitmix64(&s) % 300);
            const struct player *p = world_player(&w, id);
            if (p)
                world_place(&w, id, p->x + 0.01 * (double)(rng_splitmix64(&s) % 3),
                            p->y, p->heading);
        }
        for (int q = 0; q < 5; q++) {
            double x = (double)(rng_splitmix64(&s) % 1000) / 10.0 - 5;
            double y = (double)(rng_splitmix64(&s) % 800) / 10.0 - 5;
            double r = (double)(rng_splitmix64(&s) % 300) / 10.0;
            check_near(&w, x, y, r);
        }
    }
    check_near(&w, 45, 35, 1000); /* everyone */
    check_near(&w, 45, 35, 0);
    struct world_near it;
    world_near_begin(&w, 45, 35, -1, &it);
    cr_assert_eq(world_near_next(&it), -1, "negative radius: nobody");
    world_near_begin(&w, NAN, 35, 10, &it);
    cr_assert_eq(world_near_next(&it), -1, "NaN: nobody");
    world_free(&w);
    map_free(&m);
}

Test(near, place_checks_walls_players_and_the_map)
{
    struct map m = {0};
    parse(&m, room5);
    struct world w;
    init(&w, &m, 2, 1);
    int a = world_join(&w), b = world_join(&w);
    cr_assert(a >= 0 && b >= 0);
    cr_assert_eq(world_place(&w, a, 1.5, 1.5, 100), 0);
    cr_assert_eq(world_player(&w, a)->heading, 100);
    cr_assert_eq(world_player(&w, a)->walked, w.tick);
    cr_assert_eq(world_place(&w, b, 1.8, 1.5, 0), -1, "overlaps a");
    cr_assert_eq(world_place(&w, b, 1.91, 1.5, 0), 0, "just clear of a");
    cr_assert_eq(world_place(&w, b, 0.9, 2.5, 0), -1, "inside a wall");
    cr_assert_eq(world_place(&w, b, -3, 2.5, 0), -1, "off the map");
    cr_assert_eq(world_place(&w, b, INFINITY, 2.5, 0), -1);
    cr_assert_eq(world_place(&w, 7, 2.5, 2.5, 0), -1, "no such player");
    cr_assert_eq(world_place(&w, b, 1.25, 3.75, 0), 0, "in a corner");
    cr_assert_float_eq(world_player(&w, b)->x, 1.25, 0);
    check_near(&w, 1, 1, 0.6);
    check_near(&w, 1.25, 3.75, 0.01);
    world_free(&w);
    map_free(&m);
}

/* --- doors ------------------------------------------------------------------------ */

/* A door between walls west and east at (3, 3): its plane is y = 3.5, its
 * closed part x in [3 + f, 4]; rooms north and south of it. */
static const char *door_rooms =
    "7 7\n"
    "#######\n"
    "#.....#\n"
    "#.....#\n"
    "###D###\n"
    "#.....#\n"
    "#..S..#\n"
    "#######\n";

/* The same turned a quarter: walls north and south of the door (3, 3),
 * plane x = 3.5, closed part y in [3 + f, 4]. */
static const char *door_rooms_ns =
    "7 7\n"
    "#######\n"
    "#..#..#\n"
    "#..#..#\n"
    "#.SD..#\n"
    "#..#..#\n"
    "#..#..#\n"
    "#######\n";

static const int north = 3 * ANGLE_QUARTER, east = 0;

/* A world of one player on map m, at (x, y) facing heading. */
static int one_player(struct world *w, const struct map *m,
                      const struct world_config *c, double x, double y,
                      int heading)
{
    cr_assert_eq(world_init(w, m, c), 0);
    int id = world_join(w);
    cr_assert_eq(id, 0);
    cr_assert_eq(world_place(w, id, x, y, heading), 0, "place (%g, %g)", x,
                 y);
    return id;
}

/* Step n ticks holding forward (or nothing), checking the invariants. */
static void walk(struct world *w, int id, int n, bool forward)
{
    hold_mask(w, id, forward ? BIT(CMD_FORWARD) : 0);
    for (int t = 0; t < n; t++) {
        world_step(w);
        check_world(w, "door", (long)w->tick);
    }
}

Test(doors, timing_in_ticks_is_exact)
{
    struct door_timing t;
    /* a travel of n ticks takes n ticks, for every n up to 1024 */
    for (int n = 1; n <= 1024; n++) {
        cr_assert_eq(door_timing_init(&t, n, 1.0, 0, 1.0), 0);
        int ticks = (DOOR_STEPS + t.open_speed - 1) / t.open_speed;
        cr_assert_eq(ticks, n, "n %d: %d ticks", n, ticks);
    }
    /* beyond, at most n^2 / DOOR_STEPS short: up to 10 s at 1000 Hz */
    for (int n = 1025; n <= 10000; n += 7) {
        cr_assert_eq(door_timing_init(&t, 1000, n / 1000.0, 4.0, 1.0), 0);
        int ticks = (DOOR_STEPS + t.open_speed - 1) / t.open_speed;
        cr_assert(ticks <= n && ticks >= n - (long)n * n / DOOR_STEPS,
                  "n %d: %d ticks", n, ticks);
    }
    cr_assert_eq(t.wait_ticks, 4000);
    cr_assert_eq((DOOR_STEPS + t.close_speed - 1) / t.close_speed, 1000);
    /* rounded to whole ticks, at least one */
    cr_assert_eq(door_timing_init(&t, 30, 0.001, 0.49 / 30, 1.0), 0);
    cr_assert_eq(t.open_speed, DOOR_STEPS);
    cr_assert_eq(t.wait_ticks, 0);
    /* refused */
    cr_assert_lt(door_timing_init(&t, 0, 1, 4, 1), 0);
    cr_assert_lt(door_timing_init(&t, 30, 0, 4, 1), 0);
    cr_assert_lt(door_timing_init(&t, 30, 1, -1, 1), 0);
    cr_assert_lt(door_timing_init(&t, 30, 1, 4, NAN), 0);
    cr_assert_lt(door_timing_init(&t, 30, 1, INFINITY, 1), 0);
    cr_assert_lt(door_timing_init(&t, 30, DOOR_SECONDS_MAX * 2, 4, 1), 0);
}

/* The whole cycle at 30 and at 60 ticks a second: opening in 1 s, open for
 * 4 s, closing in 1 s, each tick's position exact. */
Test(doors, state_machine_and_timings)
{
    struct map m = {0};
    parse(&m, door_rooms);
    cr_assert_eq(m.door_count, 1);
    for (int hz = 30; hz <= 60; hz += 30) {
        struct world_config c;
        world_config_default(&c);
        c.tick_hz = hz;
        struct world w;
        /* 2 units from the plane: out of reach (1.5) */
        int id = one_player(&w, &m, &c, 3.5, 5.5, north);
        const struct door *d = world_door_at(&w, 3, 3);
        cr_assert_not_null(d);
        cr_assert_null(world_door_at(&w, 3, 4));
        cr_assert(d->state == DOOR_CLOSED && d->pos == 0 && d->changed == 0);
        cr_assert_eq(world_use(&w, id), -1);
        /* 1 unit: in reach; facing away or sideways: not */
        cr_assert_eq(world_place(&w, id, 3.5, 4.5, 1 * ANGLE_QUARTER), 0);
        cr_assert_eq(world_use(&w, id), -1);
        cr_assert_eq(world_place(&w, id, 3.5, 4.5, east), 0);
        cr_assert_eq(world_use(&w, id), -1);
        cr_assert_eq(world_place(&w, id, 3.5, 4.5, north), 0);
        cr_assert_eq(w.doors_changed, 0);
        cr_assert_eq(world_use(&w, id), 0);
        cr_assert_eq(d->state, DOOR_OPENING);
        cr_assert_eq(d->pos, 0); /* it moves on the ticks */
        uint64_t used = w.tick;
        int speed = (DOOR_STEPS + hz - 1) / hz;
        long opened = -1, closing = -1, closed = -1;
        for (long t = 1; t <= 8 * hz; t++) {
            world_step(&w);
            if (opened < 0) {
                long want = t * (long)speed;
                cr_assert_eq(d->pos, want < DOOR_STEPS ? want : DOOR_STEPS,
                             "tick %ld", t);
                cr_assert_eq(d->changed, w.tick);
                cr_assert_eq(w.doors_changed, w.tick);
                if (d->pos == DOOR_STEPS) {
                    opened = t;
                    cr_assert_eq(d->state, DOOR_OPEN);
                } else {
                    cr_assert_eq(d->state, DOOR_OPENING);
                }
            } else if (closing < 0 && d->pos < DOOR_STEPS) {
                closing = t;
                cr_assert_eq(d->state, DOOR_CLOSING);
            } else if (closing < 0) {
                cr_assert_eq(d->state, DOOR_OPEN);
                cr_assert_eq(d->changed, used + (uint64_t)opened);
            } else if (closed < 0 && d->pos == 0) {
                closed = t;
                cr_assert_eq(d->state, DOOR_CLOSED);
            }
        }
        /* opening takes 1 s; open for 4 s; closing 1 s */
        cr_assert_eq(opened, hz, "hz %d: open after %ld ticks", hz, opened);
        cr_assert_eq(closing - opened, 4 * hz, "open for %ld ticks",
                     closing - opened);
        cr_assert_eq(closed - closing + 1, hz, "closing took %ld ticks",
                     closed - closing + 1);
        cr_assert_eq(d->changed, used + (uint64_t)closed);
        cr_assert_eq(w.doors_changed, d->changed);
        world_free(&w);
    }
    map_free(&m);
}

Test(doors, using_an_open_door_keeps_it_open)
{
    struct map m = {0};
    parse(&m, door_rooms);
    struct world w;
    int id = one_player(&w, &m, NULL, 3.5, 4.5, north);
    const struct door *d = world_door_at(&w, 3, 3);
    cr_assert_eq(world_use(&w, id), 0);
    walk(&w, id, 30 + 100, false);
    cr_assert(d->state == DOOR_OPEN && d->wait == 20);
    cr_assert_eq(world_use(&w, id), 0); /* through the open door's cell */
    cr_assert_eq(d->wait, 120);
    walk(&w, id, 119, false);
    cr_assert(d->state == DOOR_OPEN);
    walk(&w, id, 1, false);
    cr_assert(d->state == DOOR_CLOSING);
    /* using a closing door opens it again from where it is */
    int pos = d->pos;
    cr_assert_eq(world_use(&w, id), 0);
    cr_assert_eq(d->state, DOOR_OPENING);
    walk(&w, id, 1, false);
    cr_assert_gt(d->pos, pos);
    world_free(&w);
    map_free(&m);
}

/* While a player overlaps the door's cell an open door waits, however long;
 * touching the cell is not overlapping it. */
Test(doors, never_closes_on_a_player)
{
    struct map m = {0};
    parse(&m, door_rooms);
    struct world w;
    int id = one_player(&w, &m, NULL, 3.5, 4.5, north);
    const struct door *d = world_door_at(&w, 3, 3);
    cr_assert_eq(world_use(&w, id), 0);
    walk(&w, id, 30, false);
    cr_assert_eq(d->state, DOOR_OPEN);
    /* on the plane, in the middle of the doorway */
    cr_assert_eq(world_place(&w, id, 3.5, 3.5, north), 0);
    walk(&w, id, 600, false);
    cr_assert(d->state == DOOR_OPEN && d->pos == DOOR_STEPS);
    /* in the cell but clear of the plane, south half */
    cr_assert_eq(world_place(&w, id, 3.5, 3.75, north), 0);
    walk(&w, id, 10, false);
    cr_assert(d->state == DOOR_OPEN && d->pos == DOOR_STEPS);
    /* touching the cell from the south: it closes at once (its wait is
     * long over) */
    cr_assert_eq(world_place(&w, id, 3.5, 4.2, north), 0);
    walk(&w, id, 1, false);
    cr_assert(d->state == DOOR_CLOSING && d->pos < DOOR_STEPS);
    world_free(&w);
    map_free(&m);
}

/* A closing door that someone walks into opens again, before it reaches
 * them; a closed one that someone walks into opens, and they go through. */
Test(doors, walking_in_opens_it)
{
    struct map m = {0};
    parse(&m, door_rooms);
    struct world w;
    int id = one_player(&w, &m, NULL, 3.5, 5.5, north);
    const struct player *p = world_player(&w, id);
    const struct door *d = world_door_at(&w, 3, 3);
    /* walk north into the closed door: stopped touching its plane, and the
     * bump opens it */
    int ticks = 0;
    while (d->state == DOOR_CLOSED && ticks < 40) {
        walk(&w, id, 1, true);
        ticks++;
    }
    cr_assert_eq(d->state, DOOR_OPENING, "after %d ticks", ticks);
    cr_assert(p->y - 0.2 >= 3.5 && nextafter(p->y, 0) - 0.2 < 3.5,
              "touching the plane: y %.17g", p->y);
    /* keep walking: through once the doorway is wide enough (the square
     * [3.3, 3.7] needs f >= 0.7) */
    for (ticks = 0; p->y > 2.5 && ticks < 100; ticks++)
        walk(&w, id, 1, true);
    cr_assert_leq(p->y, 2.5, "stuck at y %.17g", p->y);
    cr_assert_geq(d->pos, (int)(0.7 * DOOR_STEPS));
    /* now in the north room; let the door start closing, then walk back
     * south into it: it opens again, and never closes onto the player */
    cr_assert_eq(world_place(&w, id, 3.5, 1.5, 1 * ANGLE_QUARTER), 0);
    while (d->state != DOOR_CLOSING)
        walk(&w, id, 1, false);
    walk(&w, id, 5, false);
    cr_assert_eq(d->state, DOOR_CLOSING);
    bool reopened = false;
    for (ticks = 0; p->y < 5 && ticks < 200; ticks++) {
        walk(&w, id, 1, true);
        reopened |= d->state == DOOR_OPENING;
    }
    cr_assert(reopened);
    cr_assert_geq(p->y, 5.0, "stuck at y %.17g (door at %d)", p->y, d->pos);
    world_free(&w);
    map_free(&m);
}

/* A door held half open: its closed part blocks like a wall of no
 * thickness, the open half lets a player through, and a player slides
 * along the door and along its leading edge. */
Test(doors, collision_with_a_half_open_door)
{
    struct map m = {0};
    parse(&m, door_rooms);
    struct world_config c;
    world_config_default(&c);
    c.door_wait_time = DOOR_SECONDS_MAX; /* it stays as it is */
    const double r = 0.2, step = 0.15, diag = 0.15 * sqrt(0.5);
    /* steps of exactly `step` per tick while held: no ramps */
    c.ramp_up = c.ramp_down = 0;
    c.walk_speed = step * c.tick_hz;
    struct world w;
    int id = one_player(&w, &m, &c, 3.25, 4.5, north);
    const struct player *p = world_player(&w, id);
    w.doors[0] = (struct door){.state = DOOR_OPEN, .pos = DOOR_STEPS / 2,
                               .wait = 1 << 30};
    /* placing: the closed part is x in [3.5, 4] on y = 3.5 */
    cr_assert_eq(world_place(&w, id, 3.3, 3.5, north), 0); /* touching */
    cr_assert_eq(world_place(&w, id, nextafter(3.3, 4), 3.5, north), -1);
    cr_assert_eq(world_place(&w, id, 3.75, 3.3, north), 0);
    cr_assert_eq(world_place(&w, id, 3.75, nextafter(3.3, 4), north), -1);
    /* through the open half: every step in full */
    cr_assert_eq(world_place(&w, id, 3.25, 4.5, north), 0);
    double y = p->y;
    for (int t = 0; t < 12; t++) {
        walk(&w, id, 1, true);
        y -= step;
        cr_assert_eq(p->y, y, "tick %d: y %.17g", t, p->y);
        cr_assert_eq(p->x, 3.25);
    }
    cr_assert_lt(p->y, 3.0);
    /* into the closed half: stops touching the plane */
    cr_assert_eq(world_place(&w, id, 3.75, 4.5, north), 0);
    walk(&w, id, 10, true);
    cr_assert(p->y - r >= 3.5 && nextafter(p->y, 0) - r < 3.5, "y %.17g",
              p->y);
    cr_assert_eq(p->x, 3.75);
    /* diagonally (north-east) into it, from the doorway's recess: y stops
     * at the door, x slides on in full steps up to the east jamb */
    cr_assert_eq(world_place(&w, id, 3.25, 3.85, north + ANGLE_UNITS / 8),
                 0);
    double x = p->x;
    bool stopped = false;
    for (int t = 0; t < 6; t++) {
        walk(&w, id, 1, true);
        if (x + diag + r <= 4) {
            x += diag;
            cr_assert_eq(p->x, x, "tick %d: x %.17g", t, p->x);
        }
        stopped |= p->y - r == 3.5 || nextafter(p->y, 0) - r < 3.5;
    }
    cr_assert(stopped && p->y - r >= 3.5, "y %.17g", p->y);
    cr_assert(p->x + r <= 4 && nextafter(p->x, 5) + r > 4, "x %.17g", p->x);
    /* straddling the plane in the open half, walking east: stopped by the
     * leading edge x = 3.5 */
    cr_assert_eq(world_place(&w, id, 3.25, 3.5, east), 0);
    walk(&w, id, 3, true);
    cr_assert(p->x + r <= 3.5 && nextafter(p->x, 4) + r > 3.5, "x %.17g",
              p->x);
    cr_assert_eq(p->y, 3.5);
    /* and north-east from there: x held at the edge, y slides north
     * along it */
    cr_assert_eq(world_place(&w, id, 3.25, 3.55, north + ANGLE_UNITS / 8),
                 0);
    walk(&w, id, 1, true);
    cr_assert(p->x + r <= 3.5, "x %.17g", p->x);
    cr_assert_eq(p->y, 3.55 - diag);
    world_free(&w);
    map_free(&m);
}

/* The same for a door between walls north and south, walked through from
 * the west: it opens by the bump and lets the player by. */
Test(doors, north_south_door)
{
    struct map m = {0};
    parse(&m, door_rooms_ns);
    cr_assert_eq(m.door_count, 1);
    cr_assert(!map_door_we(&m, 3, 3));
    struct world w;
    int id = one_player(&w, &m, NULL, 2.5, 3.5, east);
    const struct player *p = world_player(&w, id);
    const struct door *d = world_door_at(&w, 3, 3);
    for (int t = 0; d->state == DOOR_CLOSED && t < 20; t++)
        walk(&w, id, 1, true);
    cr_assert(p->x + 0.2 <= 3.5 && nextafter(p->x, 4) + 0.2 > 3.5,
              "x %.17g", p->x);
    cr_assert_eq(d->state, DOOR_OPENING);
    for (int t = 0; p->x < 4.5 && t < 100; t++)
        walk(&w, id, 1, true);
    cr_assert_geq(p->x, 4.5);
    cr_assert_eq(p->y, 3.5);
    /* world_use from the east side, facing west */
    cr_assert_eq(world_place(&w, id, 4.5, 3.5, 2 * ANGLE_QUARTER), 0);
    while (d->state != DOOR_CLOSED)
        walk(&w, id, 1, false);
    cr_assert_eq(world_use(&w, id), 0);
    cr_assert_eq(d->state, DOOR_OPENING);
    world_free(&w);
    map_free(&m);
}

/* Players crowd a door between two small rooms, walking at random and
 * using it; every tick the invariants hold (nobody inside a closed part:
 * so no door ever closed onto anyone), and the door goes round its cycle
 * many times. */
Test(doors, crowd_at_a_door)
{
    struct map m = {0};
    parse(&m, "9 9\n"
              "#########\n"
              "#S.....S#\n"
              "#.......#\n"
              "#...S...#\n"
              "####D####\n"
              "#...S...#\n"
              "#.......#\n"
              "#S.....S#\n"
              "#########\n");
    struct world w;
    init(&w, &m, 12, 77);
    for (int i = 0; i < 12; i++)
        world_join(&w);
    uint64_t s = 0xc20dull;
    unsigned char mode[12] = {0};
    long cycles = 0, crossings = 0;
    enum door_state last = DOOR_CLOSED;
    double side[12];
    for (int i = 0; i < 12; i++)
        side[i] = w.players[i].y < 4.5 ? -1 : 1;
    for (long t = 1; t <= 20000; t++) {
        random_commands(&w, &s, mode);
        world_step(&w);
        check_world(&w, "crowd", t);
        cycles += last != DOOR_CLOSED && w.doors[0].state == DOOR_CLOSED;
        last = w.doors[0].state;
        for (int i = 0; i < 12; i++) {
            double now = w.players[i].y < 4.5 ? -1 : 1;
            crossings += now != side[i];
            side[i] = now;
        }
    }
    fprintf(stderr, "world [crowd at a door]: 12 players, 20000 ticks: the "
                    "door closed %ld times, players went through %ld "
                    "times\n", cycles, crossings);
    cr_assert_gt(cycles, 10);
    cr_assert_gt(crossings, 10);
    world_free(&w);
    map_free(&m);
}

/* The same inputs give the same world, doors included, bit for bit. */
Test(doors, determinism_with_doors)
{
    struct map m = {0};
    load(&m, "maps/maze.map");
    cr_assert_gt(m.door_count, 0);
    struct world a, b;
    scripted_run(&a, &m, 321, 3000);
    scripted_run(&b, &m, 321, 3000);
    cr_assert_eq(a.tick, b.tick);
    cr_assert_eq(a.doors_changed, b.doors_changed);
    cr_assert_gt(a.doors_changed, 0, "the doors moved");
    cr_assert_eq(memcmp(a.players, b.players,
                        sizeof(struct player) * (size_t)a.cfg.capacity),
                 0);
    cr_assert_eq(memcmp(a.doors, b.doors,
                        sizeof(struct door) * (size_t)m.door_count),
                 0);
    world_free(&a);
    world_free(&b);
    map_free(&m);
}

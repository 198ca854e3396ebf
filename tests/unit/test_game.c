/*
 * test_game.c - the game's rules on the tick (game.h): the fire rate at
 * several tick rates, a hit and what follows (the score, the time out and
 * who did it, no moving, the respawn), two players hitting each other in
 * one tick, shots through the fallen, protection both ways and its exact
 * end, respawn places by the spawn rules (checked against a brute-force
 * search with the reference ray caster), rounds (the end, the top three
 * and their order, the intermission, the reset), the event ring, names in
 * the world (defaults, uniqueness, refusals), bots making room for
 * humans, bots playing by the rules for a long game, how well and how
 * fast a bot shoots, a scripted game with bots deterministic bit for bit,
 * and what 100 bots cost a tick.
 */
#include <criterion/criterion.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "../lib/ref_ray.h"
#include "../lib/rng.h"
#include "w3d/angle.h"
#include "w3d/game.h"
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

/* An open room, 20 x 12, no spawn cells. */
static const char *room =
    "20 12\n"
    "####################\n"
    "#..................#\n"
    "#..................#\n"
    "#..................#\n"
    "#..................#\n"
    "#..................#\n"
    "#..................#\n"
    "#..................#\n"
    "#..................#\n"
    "#..................#\n"
    "#..................#\n"
    "####################\n";

static void config(struct world_config *c, int capacity, uint64_t seed)
{
    world_config_default(c);
    c->capacity = capacity;
    c->seed = seed;
}

static void init_cfg(struct world *w, const struct map *m,
                     const struct world_config *c)
{
    cr_assert_eq(world_init(w, m, c), 0);
}

/* A world on m with n players at the given places and headings (units),
 * no protection, rounds that never end. */
static void scene(struct world *w, const struct map *m, int n,
                  const double *xy, const int *heading)
{
    struct world_config c;
    config(&c, 16, 1);
    c.game.protect_time = 0;
    c.game.round_time = 0;
    init_cfg(w, m, &c);
    for (int i = 0; i < n; i++)
        cr_assert_eq(world_join(w), i);
    for (int i = 0; i < n; i++)
        cr_assert_eq(world_place(w, i, xy[2 * i], xy[2 * i + 1], heading[i]),
                     0, "placing %d", i);
}

static void steps(struct world *w, int n)
{
    for (int i = 0; i < n; i++)
        world_step(w);
}

#define BIT(c) (1u << (c))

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

/* Every event logged since *seq, in order, into ev (at most cap). */
static int events(const struct world *w, uint64_t *seq, struct game_event *ev,
                  int cap)
{
    int n = 0;
    struct game_event e;
    while (game_event_next(w, seq, &e))
        if (n < cap)
            ev[n++] = e;
    return n;
}

/* No player in a wall or outside the map, no two overlapping. */
static void check_world(const struct world *w, long tick)
{
    const double r = w->cfg.radius, d = 2 * r;
    const struct map *m = w->map;
    for (int i = 0; i < w->cfg.capacity; i++) {
        const struct player *p = &w->players[i];
        if (!p->active)
            continue;
        cr_assert(p->x - r >= m->x0 && p->y - r >= m->y0 &&
                      p->x + r <= m->x0 + m->w && p->y + r <= m->y0 + m->h,
                  "tick %ld: %d off the map", tick, i);
        for (long cy = (long)floor(p->y - r); cy < p->y + r; cy++)
            for (long cx = (long)floor(p->x - r); cx < p->x + r; cx++)
                if (map_is_wall(m, cx, cy))
                    cr_assert_fail("tick %ld: %d in the wall (%ld, %ld)",
                                   tick, i, cx, cy);
        for (int j = i + 1; j < w->cfg.capacity; j++) {
            const struct player *q = &w->players[j];
            if (q->active && fabs(p->x - q->x) < d && fabs(p->y - q->y) < d)
                cr_assert_fail("tick %ld: %d and %d overlap", tick, i, j);
        }
    }
}

/* --- configuration ------------------------------------------------------------- */

Test(game, config_defaults_ranges_and_ticks)
{
    struct game_config g;
    game_config_default(&g);
    cr_assert_eq(g.fire_interval, 0.5);
    cr_assert_eq(g.shot_range, 16.0);
    cr_assert_eq(g.dead_time, 2.0);
    cr_assert_eq(g.protect_time, 2.0);
    cr_assert_eq(g.round_time, 300.0);
    cr_assert_eq(g.intermission_time, 5.0);
    cr_assert_eq(g.bots, 0);
    cr_assert(game_config_ok(&g));
    struct map m = {0};
    parse(&m, room);
    struct world_config c;
#define BAD(field, value)                                                     \
    do {                                                                      \
        config(&c, 8, 1);                                                     \
        c.game.field = value;                                                 \
        struct world w;                                                       \
        cr_assert_lt(world_init(&w, &m, &c), 0, #field " = " #value);         \
    } while (0)
    BAD(fire_interval, 0);
    BAD(fire_interval, NAN);
    BAD(fire_interval, 61);
    BAD(shot_range, 0);
    BAD(shot_range, 257);
    BAD(dead_time, -1);
    BAD(protect_time, INFINITY);
    BAD(round_time, -1);
    BAD(round_time, 2e6);
    BAD(intermission_time, 601);
    BAD(flash_time, -0.1);
    BAD(mark_time, 11);
    BAD(bots, -1);
    BAD(bots, GAME_BOTS_MAX + 1);
    BAD(bot_reaction, -1);
    BAD(bot_spread, 46);
    BAD(bot_sight, 0);
#undef BAD
    /* times in whole ticks */
    static const struct { int hz; uint32_t fire; } rates[] = {
        {30, 15}, {60, 30}, {25, 13}, {10, 5}, {1000, 500}};
    for (size_t k = 0; k < sizeof rates / sizeof rates[0]; k++) {
        config(&c, 4, 1);
        c.tick_hz = rates[k].hz;
        struct world w;
        init_cfg(&w, &m, &c);
        cr_assert_eq(w.game.fire_ticks, rates[k].fire, "%d Hz", rates[k].hz);
        cr_assert_eq(w.game.round_ticks, 300u * (unsigned)rates[k].hz);
        world_free(&w);
    }
    map_free(&m);
}

/* --- the fire rate ------------------------------------------------------------- */

/* One player holds F (game_fire() before every tick) for `ticks` ticks at
 * tick_hz; returns how many shots, and checks they came every fire_ticks. */
static int fire_rate(int tick_hz, int ticks)
{
    struct map m = {0};
    parse(&m, room);
    struct world_config c;
    config(&c, 4, 1);
    c.tick_hz = tick_hz;
    c.game.protect_time = 0;
    c.game.round_time = 0;
    struct world w;
    init_cfg(&w, &m, &c);
    cr_assert_eq(world_join(&w), 0);
    cr_assert_eq(world_place(&w, 0, 2.5, 5.5, 0), 0);
    const uint32_t gap = w.game.fire_ticks;
    int shots = 0;
    uint64_t last = 0;
    for (int t = 0; t < ticks; t++) {
        int ok = game_fire(&w, 0);
        uint64_t next = w.tick + 1;
        /* accepted exactly when the next tick may fire */
        cr_assert_eq(ok == 0, last == 0 || next >= last + gap,
                     "%d Hz tick %lu", tick_hz, (unsigned long)next);
        game_fire(&w, 0); /* twice before one tick: one shot */
        world_step(&w);
        const struct game_player *g = game_player(&w, 0);
        if (g->last_shot == w.tick) {
            if (last)
                cr_assert_eq(w.tick - last, gap, "%d Hz", tick_hz);
            last = w.tick;
            shots++;
        }
        cr_assert_eq(g->shots, shots);
    }
    world_free(&w);
    map_free(&m);
    return shots;
}

Test(game, fire_rate_one_shot_per_half_second)
{
    cr_assert_eq(fire_rate(30, 300), 20); /* 10 s: ticks 1, 16, ..., 286 */
    cr_assert_eq(fire_rate(60, 600), 20);
    cr_assert_eq(fire_rate(25, 260), 20); /* 13 ticks: 0.52 s */
    cr_assert_eq(fire_rate(10, 100), 20);
}

Test(game, a_request_in_the_cooldown_is_dropped)
{
    struct map m = {0};
    parse(&m, room);
    double xy[] = {2.5, 5.5};
    int h[] = {0};
    struct world w;
    scene(&w, &m, 1, xy, h);
    cr_assert_eq(game_fire(&w, 0), 0);
    world_step(&w); /* tick 1: the shot */
    cr_assert_eq(w.game.players[0].last_shot, 1);
    steps(&w, 5);
    cr_assert_eq(game_fire(&w, 0), -1); /* tick 7: too soon */
    steps(&w, 40);
    cr_assert_eq(w.game.players[0].shots, 1, "the refused request fired");
    cr_assert_eq(game_fire(&w, 0), 0);
    world_step(&w);
    cr_assert_eq(w.game.players[0].shots, 2);
    cr_assert_eq(game_fire(&w, 5), -1);
    cr_assert_eq(game_fire(&w, -1), -1);
    cr_assert_eq(game_fire(NULL, 0), -1);
    world_free(&w);
    map_free(&m);
}

/* --- hits ------------------------------------------------------------------------ */

Test(game, a_hit_the_time_out_and_the_respawn)
{
    struct map m = {0};
    parse(&m, room);
    double xy[] = {3.5, 5.5, 8.5, 5.5};
    int h[] = {0, 1800};
    struct world w;
    scene(&w, &m, 2, xy, h);
    cr_assert_eq(game_set_name(&w, 0, "ann", NULL), 0);
    cr_assert_eq(game_set_name(&w, 1, "bob", NULL), 0);
    uint64_t seq = w.game.nevents;
    cr_assert_eq(game_shot_target(&w, 0, NULL), 1);
    cr_assert_eq(game_fire(&w, 0), 0);
    world_step(&w);
    const struct game_player *a = game_player(&w, 0), *b = game_player(&w, 1);
    cr_assert_eq(a->score, 1);
    cr_assert_eq(a->hits, 1);
    cr_assert_eq(a->shots, 1);
    cr_assert(a->last_hit);
    cr_assert_eq(a->last_target, 1);
    cr_assert(b->dead);
    cr_assert_eq(b->deaths, 1);
    cr_assert_eq(b->killer, 0);
    cr_assert_str_eq(b->killer_name, "ann");
    cr_assert_eq(b->dead_until, 1 + 60);
    struct game_event ev[8];
    cr_assert_eq(events(&w, &seq, ev, 8), 1);
    cr_assert_eq(ev[0].kind, GAME_EV_HIT);
    cr_assert_eq(ev[0].tick, 1);
    cr_assert_eq(ev[0].a, 0);
    cr_assert_eq(ev[0].b, 1);
    cr_assert_str_eq(ev[0].name_a, "ann");
    cr_assert_str_eq(ev[0].name_b, "bob");
    /* the HUDs */
    struct game_hud ha, hb;
    game_hud(&w, 0, &ha);
    game_hud(&w, 1, &hb);
    cr_assert(ha.flash);
    cr_assert_eq(ha.mark, GAME_MARK_HIT);
    cr_assert_eq(ha.score, 1);
    cr_assert_eq(ha.rank, 1);
    cr_assert_eq(hb.rank, 2);
    cr_assert_eq(ha.players, 2);
    cr_assert(hb.dead);
    cr_assert_str_eq(hb.shot_by, "ann");
    cr_assert_eq(hb.dead_left, 2);
    cr_assert_eq(hb.round_left, -1);
    /* while out: no moving, no doors, no shots, no body */
    hold_mask(&w, 1, BIT(CMD_FORWARD) | BIT(CMD_TURN_LEFT));
    cr_assert_eq(game_fire(&w, 1), -1);
    cr_assert_eq(world_use(&w, 1), -1);
    steps(&w, 3);
    cr_assert_eq(game_shot_target(&w, 0, NULL), -1);
    game_hud(&w, 0, &ha);
    cr_assert_not(ha.flash, "the flash lasts 0.1 s");
    cr_assert_eq(ha.mark, GAME_MARK_HIT);
    steps(&w, 55); /* tick 59 */
    cr_assert_eq(w.players[1].x, 8.5);
    cr_assert_eq(w.players[1].heading, 1800);
    game_hud(&w, 0, &ha);
    cr_assert_eq(ha.mark, GAME_MARK_NONE, "the mark lasts 0.5 s");
    game_hud(&w, 1, &hb);
    cr_assert_eq(hb.dead_left, 1);
    world_step(&w); /* 60: still out */
    cr_assert(b->dead);
    world_step(&w); /* 61: back */
    cr_assert_not(b->dead);
    cr_assert_eq(b->killer, -1);
    cr_assert_str_eq(b->killer_name, "");
    cr_assert(w.players[1].x != 8.5 || w.players[1].y != 5.5);
    cr_assert_eq(w.players[1].walked, 61);
    /* nothing held after a respawn */
    for (int k = 0; k < CMD_COUNT; k++)
        cr_assert_not(w.players[1].act[k].active);
    cr_assert_eq(events(&w, &seq, ev, 8), 1);
    cr_assert_eq(ev[0].kind, GAME_EV_RESPAWN);
    cr_assert_eq(ev[0].a, 1);
    cr_assert_eq(ev[0].tick, 61);
    world_free(&w);
    map_free(&m);
}

Test(game, two_hit_each_other_and_shots_pass_the_fallen)
{
    struct map m = {0};
    parse(&m, room);
    /* a and b face each other; c is behind b, d beside a aims at b too */
    double xy[] = {3.5, 5.5, 8.5, 5.5, 12.5, 5.5, 3.5, 6.5};
    int h[] = {0, 1800, 1800, 0};
    struct world w;
    scene(&w, &m, 4, xy, h);
    /* d at (3.5, 6.5) aims along y = 6.5: make it aim at b exactly */
    double dx = 8.5 - 3.5, dy = 5.5 - 6.5;
    int hd = angle_wrap(lround(atan2(dy, dx) * 1800 / 3.14159265358979));
    cr_assert_eq(world_place(&w, 3, 3.5, 6.5, hd), 0);
    cr_assert_eq(game_shot_target(&w, 3, NULL), 1);
    /* a, b and d fire in the same tick: a (slot 0) hits b; b was in when
     * the tick began and hits a; d's shot finds b out and goes on to ... */
    cr_assert_eq(game_fire(&w, 0), 0);
    cr_assert_eq(game_fire(&w, 1), 0);
    cr_assert_eq(game_fire(&w, 3), 0);
    world_step(&w);
    const struct game_player *g = w.game.players;
    cr_assert(g[0].dead && g[1].dead);
    cr_assert_eq(g[0].score, 1);
    cr_assert_eq(g[1].score, 1);
    cr_assert_eq(g[0].killer, 1);
    cr_assert_eq(g[1].killer, 0);
    cr_assert_eq(g[3].shots, 1);
    /* ... the wall: its line passes b's place and misses c */
    cr_assert_not(g[3].last_hit);
    cr_assert_eq(g[2].deaths, 0);
    /* c now shoots west along y = 5.5: b and a are out, the shot passes
     * them to the wall */
    cr_assert_eq(game_fire(&w, 2), 0);
    world_step(&w);
    cr_assert_not(g[2].last_hit);
    world_free(&w);
    map_free(&m);
}

Test(game, protection_both_ways_and_its_exact_end)
{
    struct map m = {0};
    parse(&m, room);
    double xy[] = {3.5, 5.5, 8.5, 5.5, 12.5, 5.5};
    int h[] = {0, 1800, 1800};
    struct world w;
    scene(&w, &m, 3, xy, h);
    /* b protected until tick 31 (its shots and hits from tick 31 on) */
    w.game.players[1].protect_until = 31;
    struct game_hud hb;
    game_hud(&w, 1, &hb);
    cr_assert(hb.protect);
    cr_assert_eq(hb.protect_left, 1);
    cr_assert(game_protected(&w, 1));
    /* a's shot passes b and hits c behind it */
    cr_assert_eq(game_shot_target(&w, 0, NULL), 2);
    cr_assert_eq(game_fire(&w, 0), 0);
    world_step(&w);
    cr_assert(w.game.players[2].dead);
    cr_assert_eq(w.game.players[0].last_target, 2);
    /* b's shots do not hit a */
    cr_assert_eq(game_fire(&w, 1), 0);
    world_step(&w);
    cr_assert_eq(w.game.players[1].shots, 1);
    cr_assert_not(w.game.players[1].last_hit);
    cr_assert_not(w.game.players[0].dead);
    /* a fires again at tick 16: b still protected, c out: the wall */
    steps(&w, 13); /* tick 15 */
    cr_assert_eq(game_fire(&w, 0), 0);
    world_step(&w);
    cr_assert_eq(w.game.players[0].last_shot, 16);
    cr_assert_not(w.game.players[0].last_hit);
    /* at tick 30 b is still protected; at 31 it is not */
    steps(&w, 13); /* tick 29 */
    game_hud(&w, 1, &hb);
    cr_assert(hb.protect);
    cr_assert(game_protected(&w, 1));
    cr_assert_eq(game_fire(&w, 0), -1); /* a: next shot at 31 */
    world_step(&w); /* 30 */
    cr_assert_not(game_protected(&w, 1), "the shots of tick 31 hit");
    game_hud(&w, 1, &hb);
    cr_assert_not(hb.protect);
    cr_assert_eq(game_fire(&w, 0), 0);
    world_step(&w); /* 31 */
    cr_assert(w.game.players[1].dead);
    /* b comes back protected, for protect_ticks ticks of shots */
    world_free(&w);
    map_free(&m);
}

/* --- respawn places ------------------------------------------------------------- */

/* Whether nothing blocks the segment, by the reference ray caster. */
static bool clear(struct ref_ray *rr, const struct world *w, double ax,
                  double ay, double bx, double by)
{
    double vx = bx - ax, vy = by - ay, len = hypot(vx, vy);
    struct ray_hit hit;
    ref_ray_cast(rr, w->map, w->doors, ax, ay, vx / len, vy / len, len, &hit);
    return !(hit.hit && hit.dist < len);
}

/* The spawn rules worked out by brute force for player `self`: among the
 * 'S' cells (all floor if every S is taken) where its square fits, those
 * out of everyone's sight first, then the farthest from its nearest
 * player.  Returns whether (x, y) is one of the best. */
static bool best_spawn(struct ref_ray *rr, const struct world *w, int self,
                       double x, double y)
{
    const struct map *m = w->map;
    const double d = 2 * w->cfg.radius;
    double best = -1, mine = -2;
    bool best_seen = true, mine_seen = true;
    for (int pass = 0; pass < 2 && best < 0; pass++) {
        for (long cy = 0; cy < m->h; cy++)
            for (long cx = 0; cx < m->w; cx++) {
                unsigned char c = map_get(m, cx, cy);
                if (pass == 0 ? c != MAP_SPAWN : !map_cell_is_floor(c))
                    continue;
                double px = cx + 0.5, py = cy + 0.5, near2 = INFINITY;
                bool free = true, seen = false;
                for (int j = 0; j < w->cfg.capacity; j++) {
                    const struct player *q = &w->players[j];
                    if (j == self || !q->active)
                        continue;
                    double vx = px - q->x, vy = py - q->y;
                    if (fabs(vx) < d && fabs(vy) < d)
                        free = false;
                    near2 = fmin(near2, vx * vx + vy * vy);
                    double hx, hy;
                    angle_dir(q->heading, &hx, &hy);
                    double d2 = vx * vx + vy * vy, dot = hx * vx + hy * vy;
                    if (d2 < 256 && dot > 0 && dot * dot >= 0.75 * d2 &&
                        clear(rr, w, q->x, q->y, px, py))
                        seen = true;
                }
                if (!free)
                    continue;
                bool better = best < 0 || (best_seen && !seen) ||
                              (seen == best_seen && near2 > best);
                if (better) {
                    best = near2;
                    best_seen = seen;
                }
                if (px == x && py == y) {
                    mine = near2;
                    mine_seen = seen;
                }
            }
    }
    return mine == best && mine_seen == best_seen;
}

Test(game, respawn_away_from_others)
{
    struct map m = {0};
    char err[MAP_ERR_MAX];
    cr_assert_eq(map_load_default(&m, err, sizeof err), 0, "%s", err);
    struct world_config c;
    config(&c, 16, 3);
    c.game.protect_time = 0;
    c.game.round_time = 0;
    c.game.dead_time = 0.1;
    struct world w;
    init_cfg(&w, &m, &c);
    struct ref_ray rr;
    ref_ray_init(&rr);
    uint64_t s = 11;
    int n = 8, respawned = 0;
    for (int i = 0; i < n; i++)
        cr_assert_eq(world_join(&w), i);
    for (int round = 0; round < 400; round++) {
        /* someone shoots someone 1 to 8 units away */
        int a = (int)(rng_splitmix64(&s) % (uint64_t)n), b;
        do
            b = (int)(rng_splitmix64(&s) % (uint64_t)n);
        while (b == a);
        if (w.game.players[a].dead || w.game.players[b].dead) {
            world_step(&w);
            continue;
        }
        const struct player *pa = &w.players[a];
        double x = pa->x + 1 + (double)(rng_splitmix64(&s) % 8), y = pa->y;
        if (world_place(&w, b, x, y, 0) < 0 ||
            world_place(&w, a, pa->x, pa->y, 0) < 0 ||
            game_shot_target(&w, a, NULL) != b) {
            world_step(&w);
            continue;
        }
        game_fire(&w, a);
        world_step(&w);
        cr_assert(w.game.players[b].dead);
        while (w.game.players[b].dead)
            world_step(&w);
        const struct player *pb = &w.players[b];
        cr_assert(best_spawn(&rr, &w, b, pb->x, pb->y),
                  "respawn %d at (%g, %g) is not the best place", round,
                  pb->x, pb->y);
        check_world(&w, (long)w.tick);
        respawned++;
        /* everybody wanders a little between shots */
        for (int i = 0; i < n; i++)
            hold_mask(&w, i, rng_splitmix64(&s) & 7);
        for (int k = 0; k < 20; k++)
            world_step(&w);
        for (int i = 0; i < n; i++)
            hold_mask(&w, i, 0);
    }
    fprintf(stderr, "game: %d respawns on the built-in map, each at a best "
                    "place of the spawn rules (brute force, reference "
                    "rays)\n", respawned);
    cr_assert_gt(respawned, 100);
    ref_ray_free(&rr);
    world_free(&w);
    map_free(&m);
}

/* --- rounds ---------------------------------------------------------------------- */

Test(game, rounds_end_show_the_best_and_reset)
{
    struct map m = {0};
    parse(&m, room);
    struct world_config c;
    config(&c, 8, 1);
    c.game.round_time = 2;
    c.game.intermission_time = 1;
    struct world w;
    init_cfg(&w, &m, &c);
    for (int i = 0; i < 5; i++)
        cr_assert_eq(world_join(&w), i);
    const char *names[] = {"ann", "bob", "cy", "dee", "eve"};
    for (int i = 0; i < 5; i++)
        cr_assert_eq(game_set_name(&w, i, names[i], NULL), 0);
    /* scores as if played: ann 2 (1 death), bob 0, cy 2 (0 deaths), dee 0
     * (3 deaths), eve 0 (0 deaths) */
    struct game_player *g = w.game.players;
    g[0].score = 2, g[0].deaths = 1;
    g[2].score = 2;
    g[3].deaths = 3;
    int ids[8];
    cr_assert_eq(game_ranking(&w, ids, 8), 5);
    int want[] = {2, 0, 1, 4, 3};
    for (int k = 0; k < 5; k++)
        cr_assert_eq(ids[k], want[k], "place %d", k);
    cr_assert_eq(game_ranking(&w, ids, 2), 2);
    cr_assert_eq(ids[0], 2);
    cr_assert_eq(ids[1], 0);
    uint64_t seq = w.game.nevents;
    struct game_hud hud;
    steps(&w, 59);
    game_hud(&w, 0, &hud);
    cr_assert_not(hud.intermission);
    cr_assert_eq(hud.round, 1);
    cr_assert_eq(hud.round_left, 1);
    cr_assert_eq(hud.rank, 2);
    cr_assert_eq(game_fire(&w, 0), 0); /* asked, but the round ends first */
    world_step(&w); /* tick 60: the end */
    struct game_event ev[8];
    cr_assert_eq(events(&w, &seq, ev, 8), 1);
    cr_assert_eq(ev[0].kind, GAME_EV_ROUND_END);
    cr_assert_eq(ev[0].a, 1);
    cr_assert_eq(ev[0].b, 2);
    cr_assert_str_eq(ev[0].name_b, "cy");
    cr_assert_eq(g[0].shots, 0, "no shots at intermission");
    game_hud(&w, 4, &hud);
    cr_assert(hud.intermission);
    cr_assert_eq(hud.round_left, 1);
    cr_assert_eq(hud.ntop, 3);
    cr_assert_str_eq(hud.top[0].name, "cy");
    cr_assert_str_eq(hud.top[1].name, "ann");
    cr_assert_str_eq(hud.top[2].name, "bob");
    cr_assert_eq(hud.top[0].score, 2);
    cr_assert_eq(hud.top[1].deaths, 1);
    cr_assert_eq(game_fire(&w, 0), -1);
    /* a rename or a leave during the intermission does not change it */
    cr_assert_eq(game_set_name(&w, 2, "cyrus", NULL), 0);
    world_leave(&w, 0);
    steps(&w, 29); /* tick 89 */
    game_hud(&w, 4, &hud);
    cr_assert(hud.intermission);
    cr_assert_str_eq(hud.top[0].name, "cy");
    cr_assert_str_eq(hud.top[1].name, "ann");
    cr_assert_eq(g[2].score, 2, "scores stand until the next round");
    world_step(&w); /* 90: round 2 */
    cr_assert_eq(events(&w, &seq, ev, 8), 2); /* the rename, the start */
    cr_assert_eq(ev[0].kind, GAME_EV_NAME);
    cr_assert_eq(ev[1].kind, GAME_EV_ROUND_START);
    cr_assert_eq(ev[1].a, 2);
    cr_assert_eq(ev[1].tick, 90);
    game_hud(&w, 4, &hud);
    cr_assert_not(hud.intermission);
    cr_assert_eq(hud.round, 2);
    cr_assert_eq(hud.round_left, 2);
    cr_assert_eq(hud.ntop, 0);
    for (int i = 1; i < 5; i++)
        cr_assert(g[i].score == 0 && g[i].deaths == 0 && g[i].shots == 0);
    cr_assert_eq(w.game.round.ends, 150);
    steps(&w, 60);
    cr_assert(w.game.round.intermission);
    cr_assert_eq(w.game.round.number, 2);
    world_free(&w);
    /* round_time 0: never */
    config(&c, 8, 1);
    c.game.round_time = 0;
    init_cfg(&w, &m, &c);
    steps(&w, 30000);
    cr_assert_not(w.game.round.intermission);
    cr_assert_eq(w.game.round.number, 1);
    world_free(&w);
    map_free(&m);
}

/* --- events and names ------------------------------------------------------------- */

Test(game, the_event_ring)
{
    struct map m = {0};
    parse(&m, room);
    struct world_config c;
    config(&c, 4, 1);
    struct world w;
    init_cfg(&w, &m, &c);
    int a = world_join(&w);
    uint64_t seq = 0;
    struct game_event ev;
    cr_assert_not(game_event_next(&w, &seq, &ev));
    char name[NAME_SIZE];
    for (int i = 0; i < 300; i++) {
        snprintf(name, sizeof name, "n%d", i);
        cr_assert_eq(game_set_name(&w, a, name, NULL), 0);
    }
    cr_assert_eq(game_set_name(&w, a, "n299", NULL), 0); /* no change */
    cr_assert_eq(w.game.nevents, 300);
    /* a reader from the start skips to the oldest kept: number 45 */
    cr_assert(game_event_next(&w, &seq, &ev));
    cr_assert_eq(seq, 300 - GAME_EVENTS + 1);
    cr_assert_eq(ev.kind, GAME_EV_NAME);
    cr_assert_str_eq(ev.name_a, "n44");
    cr_assert_str_eq(ev.name_b, "n43");
    int n = 1;
    while (game_event_next(&w, &seq, &ev))
        n++;
    cr_assert_eq(n, GAME_EVENTS);
    cr_assert_str_eq(ev.name_a, "n299");
    cr_assert_eq(seq, 300);
    world_free(&w);
    map_free(&m);
}

Test(game, names_in_the_world)
{
    struct map m = {0};
    load(&m, "maps/arena.map");
    struct world_config c;
    config(&c, 64, 9);
    struct world w;
    init_cfg(&w, &m, &c);
    for (int i = 0; i < 64; i++)
        cr_assert_eq(world_join(&w), i);
    /* defaults: valid, unique */
    int generated = 0;
    for (int i = 0; i < 64; i++) {
        const char *n = game_name(&w, i);
        cr_assert_null(name_check(n), "%s", n);
        cr_assert_eq(game_find_name(&w, n), i, "%s twice", n);
        generated += strncmp(n, "player-", 7) != 0;
    }
    cr_assert_eq(generated, 64);
    const char *why = NULL;
    cr_assert_eq(game_set_name(&w, 3, "Zed", &why), 0);
    cr_assert_null(why);
    cr_assert_eq(game_set_name(&w, 4, "zED", &why), -1);
    cr_assert_str_eq(why, "taken by another player");
    cr_assert_eq(game_set_name(&w, 3, "zed", &why), 0, "its own name");
    cr_assert_str_eq(game_name(&w, 3), "zed");
    cr_assert_eq(game_set_name(&w, 4, "Bot-7", &why), -1);
    cr_assert_str_eq(why, "bot- names are for bots");
    cr_assert_eq(game_set_name(&w, 4, "bot", &why), 0, "bot alone is fine");
    cr_assert_eq(game_set_name(&w, 4, "a b", &why), -1);
    cr_assert_str_eq(why, "only letters, digits, _ . and - (no spaces)");
    cr_assert_eq(game_set_name(&w, 4, "x", &why), -1);
    cr_assert_str_eq(why, "too short (2 to 16 characters)");
    cr_assert_eq(game_set_name(&w, 70, "xx", &why), -1);
    cr_assert_str_eq(why, "no such player");
    cr_assert_eq(game_find_name(&w, "ZED"), 3);
    /* asked before a join (id -1), nothing changes */
    cr_assert_eq(game_name_ok(&w, "zed", -1, &why), -1);
    cr_assert_str_eq(why, "taken by another player");
    cr_assert_eq(game_name_ok(&w, "zed", 3, &why), 0);
    cr_assert_eq(game_name_ok(&w, "newcomer", -1, &why), 0);
    cr_assert_null(why);
    cr_assert_eq(game_name_ok(&w, "bot-1", -1, &why), -1);
    cr_assert_eq(game_name_ok(&w, "x", -1, &why), -1);
    cr_assert_eq(game_set_name(&w, -1, "newcomer", &why), -1);
    cr_assert_eq(game_find_name(&w, "newcomer"), -1);
    world_leave(&w, 3);
    cr_assert_eq(game_find_name(&w, "zed"), -1);
    cr_assert_null(game_name(&w, 3));
    cr_assert_eq(game_set_name(&w, 5, "zed", &why), 0, "free again");
    /* a joiner never gets a name in use: make every generated name taken
     * ... by taking the ones the generator would give next */
    world_free(&w);
    /* with every one of the 1024 generated names taken the default falls
     * back to player-N */
    config(&c, 1100, 9);
    init_cfg(&w, &m, &c);
    for (int i = 0; i < 1025; i++)
        cr_assert_eq(world_join(&w), i);
    int fallback = 0;
    for (int i = 0; i < 1025; i++) {
        const char *n = game_name(&w, i);
        cr_assert_eq(game_find_name(&w, n), i, "%s twice", n);
        fallback += strncmp(n, "player-", 7) == 0;
    }
    cr_assert_geq(fallback, 1);
    world_free(&w);
    map_free(&m);
}

/* --- bots --------------------------------------------------------------------------- */

Test(game, bots_make_room_for_humans)
{
    struct map m = {0};
    load(&m, "maps/arena.map");
    struct world_config c;
    config(&c, 6, 5);
    c.game.bots = 6;
    struct world w;
    init_cfg(&w, &m, &c);
    cr_assert_eq(w.count, 6);
    cr_assert_eq(w.game.nbots, 6);
    uint64_t seq = 0;
    struct game_event ev[16];
    cr_assert_eq(events(&w, &seq, ev, 16), 6);
    for (int i = 0; i < 6; i++) {
        char want[NAME_SIZE];
        snprintf(want, sizeof want, "bot-%d", i + 1);
        cr_assert_eq(ev[i].kind, GAME_EV_BOT_JOIN);
        cr_assert_str_eq(ev[i].name_a, want);
        cr_assert(w.game.players[i].bot);
    }
    steps(&w, 10);
    cr_assert_eq(world_join(&w), -1, "full");
    int h = game_join(&w);
    cr_assert_eq(h, 5, "the last bot in made room");
    cr_assert_not(w.game.players[h].bot);
    cr_assert_eq(w.game.nbots, 5);
    cr_assert_eq(events(&w, &seq, ev, 16), 1);
    cr_assert_eq(ev[0].kind, GAME_EV_BOT_LEAVE);
    cr_assert_str_eq(ev[0].name_a, "bot-6");
    steps(&w, 10);
    cr_assert_eq(w.game.nbots, 5, "no bot back while full");
    /* another human: bot-5 goes */
    world_leave(&w, 2); /* bot-3 leaves by hand: a place */
    cr_assert_eq(game_join(&w), 2);
    cr_assert_eq(game_join(&w), 4);
    cr_assert_eq(w.game.nbots, 3);
    /* humans leave: bots come back at the next tick, smallest numbers */
    world_leave(&w, 4);
    world_leave(&w, 5);
    events(&w, &seq, ev, 16);
    world_step(&w);
    cr_assert_eq(w.game.nbots, 5);
    cr_assert_eq(events(&w, &seq, ev, 16), 2);
    cr_assert_str_eq(ev[0].name_a, "bot-3");
    cr_assert_str_eq(ev[1].name_a, "bot-5");
    /* no bots at all: game_join is world_join */
    world_free(&w);
    config(&c, 2, 5);
    init_cfg(&w, &m, &c);
    cr_assert_eq(game_join(&w), 0);
    cr_assert_eq(game_join(&w), 1);
    cr_assert_eq(game_join(&w), -1);
    cr_assert_eq(game_bot_evict(&w), -1);
    world_free(&w);
    map_free(&m);
}

Test(game, bots_play_by_the_rules)
{
    struct map m = {0};
    char err[MAP_ERR_MAX];
    cr_assert_eq(map_load_default(&m, err, sizeof err), 0, "%s", err);
    struct world_config c;
    config(&c, 32, 21);
    c.game.bots = 16;
    c.game.round_time = 60;
    struct world w;
    init_cfg(&w, &m, &c);
    const long ticks = 30L * 180; /* three minutes, three rounds */
    double walked[32] = {0}, px[32], py[32];
    long still[32] = {0}, still_max = 0, shots = 0, hits = 0, respawns = 0;
    uint64_t seq = 0;
    for (long t = 0; t < ticks; t++) {
        for (int i = 0; i < 32; i++) {
            px[i] = w.players[i].x;
            py[i] = w.players[i].y;
        }
        world_step(&w);
        check_world(&w, t);
        for (int i = 0; i < 32; i++) {
            const struct player *p = &w.players[i];
            if (!p->active)
                continue;
            cr_assert(w.game.players[i].bot);
            double d = hypot(p->x - px[i], p->y - py[i]);
            if (w.game.players[i].dead || d > 0.5)
                still[i] = 0; /* out, or just respawned */
            else if (d > 0)
                still[i] = 0, walked[i] += d;
            else if (++still[i] > still_max)
                still_max = still[i];
        }
        struct game_event ev;
        while (game_event_next(&w, &seq, &ev)) {
            hits += ev.kind == GAME_EV_HIT;
            respawns += ev.kind == GAME_EV_RESPAWN;
        }
    }
    double least = INFINITY;
    for (int i = 0; i < 16; i++) {
        least = fmin(least, walked[i]);
        shots += w.game.players[i].shots;
    }
    fprintf(stderr, "game: 16 bots on the built-in map for 180 s: %ld hits, "
                    "%ld respawns, the least walked bot %.0f units, the "
                    "longest standing %.1f s\n",
            hits, respawns, least, still_max / 30.0);
    /* rounds of 60 s and 5 s between: the third began at 130 s */
    cr_assert_eq(w.game.round.number, 3);
    cr_assert_not(w.game.round.intermission);
    cr_assert_gt(hits, 20, "bots hardly hit anyone");
    cr_assert_gt(least, 60, "a bot hardly walked");
    cr_assert_lt(still_max, 30 * 20, "a bot stood still for 20 s");
    (void)shots;
    world_free(&w);
    map_free(&m);
}

/* A bot and a still target in the open room at distance `dist`: how long
 * before the first shot, and how many of `n` shots hit. */
static void bot_duel(double dist, int n, double *first_s, double *rate)
{
    struct map m = {0};
    parse(&m, "40 7\n"
              "########################################\n"
              "#......................................#\n"
              "#......................................#\n"
              "#......................................#\n"
              "#......................................#\n"
              "#......................................#\n"
              "########################################\n");
    struct world_config c;
    config(&c, 4, (uint64_t)(dist * 1000));
    c.game.round_time = 0;
    c.game.protect_time = 0;
    c.game.dead_time = 0.2;
    struct world w;
    init_cfg(&w, &m, &c);
    int t = world_join(&w);
    int b = game_bot_add(&w);
    cr_assert_eq(world_place(&w, t, 2.5 + dist, 3.5, 0), 0);
    cr_assert_eq(world_place(&w, b, 2.5, 3.5, 0), 0);
    long first = -1;
    int hits = 0, shots = 0;
    while (shots < n && w.tick < 100000) {
        world_step(&w);
        const struct game_player *g = &w.game.players[b];
        if (g->last_shot == w.tick) {
            if (first < 0)
                first = (long)w.tick;
            shots++;
            hits += g->last_hit;
        }
        /* the target stays put: back at its place once it respawned */
        if (!w.game.players[t].dead &&
            (w.players[t].x != 2.5 + dist || w.players[t].y != 3.5) &&
            world_place(&w, t, 2.5 + dist, 3.5, 0) < 0)
            cr_assert_fail("cannot put the target back");
        if (w.players[b].x != 2.5 || w.players[b].y != 3.5)
            world_place(&w, b, 2.5, 3.5, w.players[b].heading);
    }
    *first_s = first / 30.0;
    *rate = (double)hits / shots;
    world_free(&w);
    map_free(&m);
}

Test(game, how_well_a_bot_shoots)
{
    static const double dists[] = {2, 4, 8, 12};
    double first, rate;
    for (size_t k = 0; k < sizeof dists / sizeof dists[0]; k++) {
        bot_duel(dists[k], 200, &first, &rate);
        fprintf(stderr, "game: a bot against a still player %.0f units "
                        "away: first shot after %.2f s, %.0f%% of 200 shots "
                        "hit\n", dists[k], first, 100 * rate);
        cr_assert_geq(first, 0.6, "faster than its reaction time");
        cr_assert_gt(rate, 0.05);
        if (dists[k] >= 8)
            cr_assert_lt(rate, 0.9, "a bot should miss at %g", dists[k]);
    }
}

/* --- determinism ---------------------------------------------------------------------- */

/* A scripted game: bots and four humans with random keys and random
 * shots, a human coming and going now and then. */
static void scripted_game(struct world *w, const struct map *m, uint64_t seed,
                          long ticks)
{
    struct world_config c;
    config(&c, 24, seed);
    c.game.bots = 12;
    c.game.round_time = 20;
    c.game.intermission_time = 2;
    init_cfg(w, m, &c);
    uint64_t s = 4242; /* the same script whatever the seed */
    int humans[4];
    for (int i = 0; i < 4; i++)
        humans[i] = game_join(w);
    for (long t = 0; t < ticks; t++) {
        for (int i = 0; i < 4; i++) {
            int id = humans[i];
            uint64_t r = rng_splitmix64(&s);
            if (id < 0 || !w->players[id].active)
                continue;
            if (r % 8 == 0)
                hold_mask(w, id, (unsigned)(r >> 8) & 0x3f);
            if (r % 5 == 0)
                game_fire(w, id);
        }
        world_step(w);
        if (t % 300 == 299) {
            int k = (int)(rng_splitmix64(&s) % 4);
            if (humans[k] >= 0)
                world_leave(w, humans[k]);
            humans[k] = game_join(w);
        }
    }
}

Test(determinism, a_game_with_bots_bit_for_bit)
{
    struct map m = {0};
    load(&m, "maps/arena.map");
    struct world a, b, c;
    scripted_game(&a, &m, 77, 6000);
    scripted_game(&b, &m, 77, 6000);
    cr_assert_eq(a.tick, b.tick);
    cr_assert_eq(a.rng, b.rng);
    cr_assert_eq(a.game.rng, b.game.rng);
    cr_assert_eq(a.game.nevents, b.game.nevents);
    size_t np = sizeof(struct player) * (size_t)a.cfg.capacity;
    size_t ng = sizeof(struct game_player) * (size_t)a.cfg.capacity;
    cr_assert_eq(memcmp(a.players, b.players, np), 0);
    cr_assert_eq(memcmp(a.game.players, b.game.players, ng), 0);
    cr_assert_eq(memcmp(a.game.events, b.game.events, sizeof a.game.events),
                 0);
    cr_assert_eq(memcmp(&a.game.round, &b.game.round, sizeof a.game.round),
                 0);
    long hits = 0;
    for (int i = 0; i < GAME_EVENTS; i++)
        hits += a.game.events[i].kind == GAME_EV_HIT;
    fprintf(stderr, "game: a scripted game of 6000 ticks with 12 bots and 4 "
                    "humans, twice: identical (%lu events, round %d, %ld "
                    "hits among the last %d events)\n",
            (unsigned long)a.game.nevents, a.game.round.number, hits,
            GAME_EVENTS);
    cr_assert_gt(hits, 10);
    scripted_game(&c, &m, 78, 6000);
    cr_assert_neq(memcmp(a.players, c.players, np), 0);
    world_free(&a);
    world_free(&b);
    world_free(&c);
    map_free(&m);
}

/* --- cost ------------------------------------------------------------------------------ */

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

Test(perf, a_hundred_bots_on_the_default_map)
{
    struct map m = {0};
    char err[MAP_ERR_MAX];
    cr_assert_eq(map_load_default(&m, err, sizeof err), 0, "%s", err);
    struct world_config c;
    config(&c, 128, 1);
    c.game.bots = 100;
    struct world w;
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    init_cfg(&w, &m, &c);
    clock_gettime(CLOCK_MONOTONIC, &t1);
    double init_ms = (t1.tv_sec - t0.tv_sec) * 1e3 +
                     (t1.tv_nsec - t0.tv_nsec) / 1e6;
    cr_assert_eq(w.game.nbots, 100);
    steps(&w, 90); /* protection over, everybody under way */
    enum { TICKS = 1800 };
    static double us[TICKS], quiet[TICKS], busy[TICKS];
    int nq = 0, nb = 0;
    uint64_t seq = w.game.nevents;
    long hits = 0, shots = 0;
    for (int t = 0; t < TICKS; t++) {
        clock_gettime(CLOCK_MONOTONIC, &t0);
        world_step(&w);
        clock_gettime(CLOCK_MONOTONIC, &t1);
        us[t] = (t1.tv_sec - t0.tv_sec) * 1e6 +
                (t1.tv_nsec - t0.tv_nsec) / 1e3;
        bool respawn = false;
        struct game_event ev;
        while (game_event_next(&w, &seq, &ev)) {
            hits += ev.kind == GAME_EV_HIT;
            respawn |= ev.kind == GAME_EV_RESPAWN;
        }
        if (respawn)
            busy[nb++] = us[t];
        else
            quiet[nq++] = us[t];
    }
    for (int i = 0; i < 128; i++)
        shots += w.game.players[i].shots;
    qsort(us, TICKS, sizeof us[0], cmp_double);
    qsort(quiet, (size_t)nq, sizeof us[0], cmp_double);
    qsort(busy, (size_t)nb, sizeof us[0], cmp_double);
    fprintf(stderr, "game: 100 bots on the built-in map, no client: "
                    "world_step median %.1f us, 90%% %.1f us, max %.1f us "
                    "per tick over %d ticks (the median is %.2f%% of a "
                    "30 Hz tick); median %.1f us on the %d ticks without a "
                    "respawn, %.1f us on the %d with one; %ld shots, %ld "
                    "hits in %d s; world_init with the 100 bots %.1f ms\n",
            us[TICKS / 2], us[TICKS * 9 / 10], us[TICKS - 1], TICKS,
            us[TICKS / 2] / (1e6 / 30) * 100, nq ? quiet[nq / 2] : 0, nq,
            nb ? busy[nb / 2] : 0, nb, shots, hits, TICKS / 30, init_ms);
    (void)shots;
    world_free(&w);
    map_free(&m);
}

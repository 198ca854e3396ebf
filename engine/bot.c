/*
 * bot.c - players without a connection: what a bot holds and when it
 * fires, decided once per tick inside the world (game_tick()).
 *
 * A bot plays by the rules of a human: it tells the world which commands
 * it holds (world_input(), with the same held and tapped states a key
 * tracker gives), so it walks at the same speeds, turns on the same grain
 * and settles on the same tap lattice, collides and opens doors the same
 * way, and it fires through the same game_fire path with the same fire
 * rate.  Its randomness is the game's generator, so a world with bots is
 * as deterministic as one without.
 *
 * What it does, every tick:
 *
 *   - Look: every look_time it looks for the nearest player it can see:
 *     within bot_sight, within 45 degrees of its heading, nothing in
 *     between (the DDA with the doors as they are), in and not protected.
 *     Once it has a target it follows it while it stays in sight and in
 *     range, whichever way it turns.
 *   - Aim: it turns towards the target's bearing plus an aim error drawn
 *     from [-bot_spread, bot_spread] for every shot: holding the turn key
 *     while far off, tapping it (3 degrees a tap) when close, releasing it
 *     within half a tap.  It fires when its heading has settled there and
 *     bot_reaction has passed since it first saw the target.  The error
 *     and the tap lattice make it miss now and then, the delay gives a
 *     human the first shot.
 *   - Wander: without a target it walks ahead, and picks a new way (at
 *     random among the directions with room) when a wall comes within
 *     avoid_dist, when it has pushed without moving for stuck_time (a
 *     player or a corner in the way), or every 2 to 6 seconds.  A door
 *     ahead counts as room: walking into it opens it.
 */
#include <math.h>
#include <stdlib.h>

#include "game_int.h"
#include "w3d/angle.h"
#include "w3d/raycast.h"

static const double look_time = 0.2;       /* seconds between looks */
static const double sight_cos2 = 0.5;      /* cos^2(45 degrees): its view */
static const double engage_dist = 5.0;     /* map units: it closes in on a
                                            * target farther than this */
static const double avoid_dist = 1.0;      /* map units of room it wants
                                            * ahead of its centre */
static const double room_dist = 2.0;       /* a direction with this much
                                            * room is a way to go */
static const double probe_dist = 8.0;      /* how far it looks for room */
static const double stuck_time = 0.3;      /* seconds pushing, not moving */
static const double wander_min = 2.0;      /* seconds on one way, at least */
static const double wander_max = 6.0;      /* ... and at most */
static const double pi = 3.14159265358979323846;

enum {
    HOLD_UNITS = 60,     /* angle units (6 degrees): farther off it holds
                          * the turn key, nearer it taps */
    WAYS = 8,            /* directions it considers, every 45 degrees */
    WAY_UNITS = ANGLE_UNITS / WAYS
};

/* Whole ticks of s seconds, at least one. */
static uint64_t ticks(const struct world *w, double s)
{
    long n = lround(s * w->cfg.tick_hz);
    return n < 1 ? 1 : (uint64_t)n;
}

/* A turn in angle units brought into [-ANGLE_UNITS/2, ANGLE_UNITS/2). */
static int signed_turn(long d)
{
    int u = angle_wrap(d);
    return u >= ANGLE_UNITS / 2 ? u - ANGLE_UNITS : u;
}

/* The heading from a to b, angle units. */
static int bearing(double ax, double ay, double bx, double by)
{
    double a = atan2(by - ay, bx - ax);
    return angle_wrap(lround(a * (ANGLE_UNITS / (2 * pi))));
}

/* Room ahead of (x, y) along heading h: the distance to the first wall,
 * up to `far`; a door's closed part counts as room (it opens). */
static double room(const struct world *w, double x, double y, int h,
                   double far)
{
    double dx, dy;
    angle_dir(h, &dx, &dy);
    struct ray_hit hit;
    if (ray_cast_dda(w->map, w->doors, x, y, dx, dy, far, &hit) < 0)
        return 0;
    return !hit.hit || hit.door ? far : hit.dist;
}

/* Whether bot b sees player t: in range, (if `cone`) within its view,
 * nothing in between. */
static bool sees(const struct world *w, const struct player *b,
                 const struct player *t, bool cone)
{
    double vx = t->x - b->x, vy = t->y - b->y;
    double d2 = vx * vx + vy * vy, far = w->game.cfg.bot_sight;
    if (d2 > far * far || d2 == 0)
        return false;
    if (cone) {
        double hx, hy;
        angle_dir(b->heading, &hx, &hy);
        double dot = hx * vx + hy * vy;
        if (dot <= 0 || dot * dot < sight_cos2 * d2)
            return false;
    }
    double len = sqrt(d2);
    struct ray_hit hit;
    if (ray_cast_dda(w->map, w->doors, b->x, b->y, vx / len, vy / len, len,
                     &hit) < 0)
        return false;
    return !(hit.hit && hit.dist < len);
}

/* Whether player j is something to shoot at. */
static bool fair_game(const struct world *w, int j)
{
    return w->players[j].active && !w->game.players[j].dead &&
           !game_protected(w, j);
}

/* The nearest player bot id sees in its view, ties to the lower slot. */
static int look(const struct world *w, int id)
{
    const struct player *b = &w->players[id];
    struct world_near it;
    world_near_begin(w, b->x, b->y, w->game.cfg.bot_sight, &it);
    int best = -1;
    double best_d2 = INFINITY;
    for (int j; (j = world_near_next(&it)) >= 0;) {
        if (j == id || !fair_game(w, j))
            continue;
        const struct player *t = &w->players[j];
        double d2 = (t->x - b->x) * (t->x - b->x) +
                    (t->y - b->y) * (t->y - b->y);
        if (d2 > best_d2 || (d2 == best_d2 && j > best))
            continue;
        if (!sees(w, b, t, true))
            continue;
        best = j;
        best_d2 = d2;
    }
    return best;
}

static int new_aim_error(struct world *w)
{
    long spread = lround(w->game.cfg.bot_spread * (ANGLE_UNITS / 360.0));
    return (int)game_rng_below(w, (uint64_t)(2 * spread + 1)) - (int)spread;
}

/* A new way to go: at random among the directions with room_dist of room
 * (not straight back unless it must), else the one with the most room. */
static void pick_way(struct world *w, int id)
{
    const struct player *b = &w->players[id];
    struct game_bot *m = &w->game.players[id].mind;
    int ways[WAYS], n = 0, most = b->heading;
    double most_room = -1;
    int back = angle_wrap((long)b->heading + ANGLE_UNITS / 2);
    for (int k = 0; k < WAYS; k++) {
        int h = angle_wrap((long)b->heading + (long)k * WAY_UNITS);
        double rm = room(w, b->x, b->y, h, probe_dist);
        if (rm > most_room) {
            most_room = rm;
            most = h;
        }
        if (rm >= room_dist && h != back)
            ways[n++] = h;
    }
    m->wander = n ? ways[game_rng_below(w, (uint64_t)n)] : most;
    uint64_t lo = ticks(w, wander_min), hi = ticks(w, wander_max);
    m->wander_until = w->tick + lo + game_rng_below(w, hi - lo + 1);
    m->stuck = 0;
}

void bot_start(struct world *w, int id)
{
    struct game_bot *m = &w->game.players[id].mind;
    m->target = -1;
    m->aim_error = new_aim_error(w);
    m->wander = w->players[id].heading;
    m->wander_until = w->tick + ticks(w, wander_min);
    m->stuck = 0;
    /* bots look on different ticks, spread over the look interval */
    m->next_look = w->tick + (uint64_t)id % ticks(w, look_time);
}

/* Hold the turn that brings heading h towards `want`: the key held while
 * far off, a tap (one tick, tentative: a nudge of one turn_tap) when near
 * and no turn is under way, nothing within half a tap.  Returns whether
 * the heading is there and settled. */
static bool steer(const struct world *w, const struct player *b, int want,
                  struct player_input *in)
{
    int diff = signed_turn((long)want - b->heading);
    bool turning = b->act[CMD_TURN_LEFT].active ||
                   b->act[CMD_TURN_RIGHT].active;
    if (abs(diff) * 2 <= w->cfg.turn_tap)
        return !turning;
    enum cmd c = diff > 0 ? CMD_TURN_RIGHT : CMD_TURN_LEFT;
    if (abs(diff) > HOLD_UNITS) {
        in->state[c] = INPUT_HELD;
        in->lasts[c] = INFINITY;
    } else if (!turning) {
        in->state[c] = INPUT_TENTATIVE;
        in->lasts[c] = 1.0 / w->cfg.tick_hz;
    }
    return false;
}

void bot_think(struct world *w, int id)
{
    struct game *g = &w->game;
    struct game_player *gp = &g->players[id];
    struct game_bot *m = &gp->mind;
    const struct player *b = &w->players[id];
    struct player_input in = {0};

    /* pushed forward last tick and did not move: stuck */
    if (b->act[CMD_FORWARD].input != INPUT_OFF && b->walked + 1 < w->tick)
        m->stuck++;
    else
        m->stuck = 0;

    if (m->target >= 0 &&
        (!fair_game(w, m->target) || !sees(w, b, &w->players[m->target],
                                           false)))
        m->target = -1;
    if (m->target < 0 && w->tick >= m->next_look) {
        m->next_look = w->tick + ticks(w, look_time);
        m->target = look(w, id);
        if (m->target >= 0)
            m->seen = w->tick;
    }

    bool forward;
    if (m->target >= 0) {
        const struct player *t = &w->players[m->target];
        int want = angle_wrap((long)bearing(b->x, b->y, t->x, t->y) +
                              m->aim_error);
        bool aimed = steer(w, b, want, &in);
        double dist = hypot(t->x - b->x, t->y - b->y);
        forward = dist > engage_dist &&
                  room(w, b->x, b->y, b->heading, avoid_dist) >= avoid_dist;
        if (aimed && w->tick >= m->seen + g->reaction_ticks &&
            !game_protected(w, id) && game_fire_now(w, id) == 0)
            m->aim_error = new_aim_error(w);
    } else {
        if (w->tick >= m->wander_until ||
            m->stuck >= (int)ticks(w, stuck_time) ||
            room(w, b->x, b->y, m->wander, avoid_dist) < avoid_dist)
            pick_way(w, id);
        steer(w, b, m->wander, &in);
        int off = abs(signed_turn((long)m->wander - b->heading));
        forward = off <= WAY_UNITS / 2 &&
                  room(w, b->x, b->y, b->heading, avoid_dist) >= avoid_dist;
    }
    if (forward) {
        in.state[CMD_FORWARD] = INPUT_HELD;
        in.lasts[CMD_FORWARD] = INFINITY;
    }
    world_input(w, id, &in);
}

/*
 * game.c - the rules of the shooting game on the world's tick (game.h).
 *
 * One tick of the game, at the start of world_step() before anyone moves
 * (game_tick()):
 *
 *   1. the round: a round whose time is up ends (its top three are kept
 *      and shown); an intermission that is over starts the next round
 *      with every score at 0;
 *   2. respawns: players whose time out is over come back, by
 *      world_join()'s spawn rules (world_respawn()), protected;
 *   3. bots: the world fills up to cfg.bots of them while it has room,
 *      and each one in play thinks (engine/bot.c): what it holds, and
 *      whether it fires;
 *   4. shots: every player that asked to fire and may (in, its last shot
 *      fire_interval ago) fires, in slot order, each shot against the
 *      bodies as they are at that moment: a player hit earlier in this
 *      tick is out and no longer a body, but still fires if it asked
 *      (it was in when the tick began), so two players can hit each
 *      other in the same tick.
 *
 * Positions are those of the end of the previous tick, which is what
 * every screen shows: a shot goes where its shooter was aiming on the
 * frame it saw.  Times are whole ticks (game_init()); the generator is
 * the game's own splitmix64, apart from the world's, so the spawn places
 * of a world without shots or bots do not change with the game.
 */
#include "w3d/game.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "game_int.h"
#include "w3d/angle.h"
#include "w3d/raycast.h"
#include "w3d/shot.h"
#include "w3d/world.h"

/* --- configuration ------------------------------------------------------------- */

static const double default_fire_interval = 0.5;   /* seconds */
static const double default_shot_range = 16.0;     /* map units */
static const double default_dead_time = 2.0;       /* seconds */
static const double default_protect_time = 2.0;    /* seconds */
static const double default_round_time = 300.0;    /* seconds */
static const double default_intermission = 5.0;    /* seconds */
static const double default_flash_time = 0.1;      /* seconds */
static const double default_mark_time = 0.5;       /* seconds */
static const double default_bot_reaction = 0.6;    /* seconds */
static const double default_bot_spread = 5.0;      /* degrees */
static const double default_bot_sight = 12.0;      /* map units */

static const double fire_interval_max = 60.0;      /* seconds */
static const double shot_range_max = 256.0;        /* map units */
static const double short_time_max = 60.0;         /* seconds */
static const double round_time_max = 1e6;          /* seconds */
static const double intermission_max = 600.0;      /* seconds */
static const double hud_time_max = 10.0;           /* seconds */
static const double bot_spread_max = 45.0;         /* degrees */
static const double bot_sight_max = 256.0;         /* map units */

/* The game's stream of random numbers is the world's seed mixed with this
 * (the first 64 bits of the fractional part of sqrt(2)), so that it is not
 * the world's own stream. */
static const uint64_t game_stream = 0x6a09e667f3bcc908u;

/* Names: a default name is tried this many times from the generator
 * before falling back to "player-N", and that as many times with N the
 * slot's number and at random below FALLBACK_SPAN (9 digits fit). */
enum { NAME_TRIES = 8, FALLBACK_SPAN = 999999999 };
static const char bot_prefix[] = "bot-";
static const char fallback_prefix[] = "player-";

void game_config_default(struct game_config *c)
{
    c->fire_interval = default_fire_interval;
    c->shot_range = default_shot_range;
    c->dead_time = default_dead_time;
    c->protect_time = default_protect_time;
    c->round_time = default_round_time;
    c->intermission_time = default_intermission;
    c->flash_time = default_flash_time;
    c->mark_time = default_mark_time;
    c->bots = 0;
    c->bot_reaction = default_bot_reaction;
    c->bot_spread = default_bot_spread;
    c->bot_sight = default_bot_sight;
}

/* lo <= v <= hi (or lo < v when open), v finite. */
static bool in_range(double v, double lo, double hi, bool open)
{
    return isfinite(v) && (open ? v > lo : v >= lo) && v <= hi;
}

bool game_config_ok(const struct game_config *c)
{
    return c && in_range(c->fire_interval, 0, fire_interval_max, true) &&
           in_range(c->shot_range, 0, shot_range_max, true) &&
           in_range(c->dead_time, 0, short_time_max, false) &&
           in_range(c->protect_time, 0, short_time_max, false) &&
           in_range(c->round_time, 0, round_time_max, false) &&
           in_range(c->intermission_time, 0, intermission_max, false) &&
           in_range(c->flash_time, 0, hud_time_max, false) &&
           in_range(c->mark_time, 0, hud_time_max, false) && c->bots >= 0 &&
           c->bots <= GAME_BOTS_MAX &&
           in_range(c->bot_reaction, 0, short_time_max, false) &&
           in_range(c->bot_spread, 0, bot_spread_max, false) &&
           in_range(c->bot_sight, 0, bot_sight_max, true);
}

/* Whole ticks of s seconds, rounded to nearest (as the doors' times). */
static uint64_t ticks_of(double s, int hz)
{
    return (uint64_t)llround(s * hz);
}

/* --- small helpers ------------------------------------------------------------- */

static uint64_t rng_next(uint64_t *s)
{
    uint64_t z = (*s += 0x9E3779B97F4A7C15u);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9u;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBu;
    return z ^ (z >> 31);
}

uint64_t game_rng_below(struct world *w, uint64_t n)
{
    return rng_next(&w->game.rng) % n;
}

static bool active(const struct world *w, int id)
{
    return id >= 0 && id < w->cfg.capacity && w->players[id].active;
}

/* dst = src, cut to a name's size. */
static void name_copy(char dst[NAME_SIZE], const char *src)
{
    size_t n = src ? strnlen(src, NAME_LEN_MAX) : 0;
    memcpy(dst, src ? src : "", n);
    dst[n] = '\0';
}

/* prefix followed by the decimal digits of n >= 0, into out. */
static void name_numbered(char out[NAME_SIZE], const char *prefix, long n)
{
    char digits[24];
    int k = 0;
    do {
        digits[k++] = (char)('0' + n % 10);
        n /= 10;
    } while (n > 0);
    size_t len = strlen(prefix);
    memcpy(out, prefix, len);
    while (k > 0 && len < NAME_LEN_MAX)
        out[len++] = digits[--k];
    out[len] = '\0';
}

static bool has_bot_prefix(const char *s)
{
    for (size_t i = 0; bot_prefix[i]; i++) {
        int c = (unsigned char)s[i];
        if (c >= 'A' && c <= 'Z')
            c += 'a' - 'A';
        if (c != bot_prefix[i])
            return false;
    }
    return true;
}

/* The slot of the player online called `name`, other than `except`. */
static int find_name(const struct world *w, const char *name, int except)
{
    for (int i = 0; i < w->cfg.capacity; i++)
        if (i != except && w->players[i].active &&
            name_equal(w->game.players[i].name, name))
            return i;
    return -1;
}

/* Shots happen at the start of a tick: inside world_step() (game_tick())
 * that is this tick, between ticks the next one. */
static uint64_t shot_phase(const struct world *w)
{
    return w->game.in_tick ? w->tick : w->tick + 1;
}

/* Ceiling of ticks / hz: seconds left, for a HUD. */
static int seconds_up(uint64_t ticks, int hz)
{
    return (int)((ticks + (uint64_t)hz - 1) / (uint64_t)hz);
}

/* --- events -------------------------------------------------------------------- */

/* Log an event; a and b are slots (their names are copied) or -1.
 * Returns it, for the kinds that carry a number in `a`. */
static struct game_event *log_event(struct world *w, int kind, int a, int b)
{
    struct game *g = &w->game;
    struct game_event *ev = &g->events[g->nevents % GAME_EVENTS];
    memset(ev, 0, sizeof *ev);
    ev->tick = w->tick;
    ev->kind = kind;
    ev->a = a;
    ev->b = b;
    if (active(w, a))
        name_copy(ev->name_a, g->players[a].name);
    if (active(w, b))
        name_copy(ev->name_b, g->players[b].name);
    g->nevents++;
    return ev;
}

bool game_event_next(const struct world *w, uint64_t *seq,
                     struct game_event *ev)
{
    const struct game *g = &w->game;
    uint64_t next = *seq + 1;
    if (g->nevents > GAME_EVENTS && next <= g->nevents - GAME_EVENTS)
        next = g->nevents - GAME_EVENTS + 1; /* fell behind: the oldest */
    if (next > g->nevents)
        return false;
    *ev = g->events[(next - 1) % GAME_EVENTS];
    *seq = next;
    return true;
}

/* --- set up -------------------------------------------------------------------- */

int game_init(struct world *w)
{
    struct game *g = &w->game;
    memset(g, 0, sizeof *g);
    g->cfg = w->cfg.game;
    g->players = calloc((size_t)w->cfg.capacity, sizeof *g->players);
    if (!g->players)
        return -1;
    g->rng = w->cfg.seed ^ game_stream;
    const int hz = w->cfg.tick_hz;
    uint64_t fire = ticks_of(g->cfg.fire_interval, hz);
    g->fire_ticks = fire < 1 ? 1 : (uint32_t)fire;
    g->dead_ticks = (uint32_t)ticks_of(g->cfg.dead_time, hz);
    g->protect_ticks = (uint32_t)ticks_of(g->cfg.protect_time, hz);
    g->intermission_ticks = (uint32_t)ticks_of(g->cfg.intermission_time, hz);
    g->flash_ticks = (uint32_t)ticks_of(g->cfg.flash_time, hz);
    g->mark_ticks = (uint32_t)ticks_of(g->cfg.mark_time, hz);
    g->reaction_ticks = (uint32_t)ticks_of(g->cfg.bot_reaction, hz);
    g->round_ticks = ticks_of(g->cfg.round_time, hz);
    if (g->cfg.round_time > 0 && g->round_ticks < 1)
        g->round_ticks = 1;
    g->round.number = 1;
    g->round.ends = g->round_ticks; /* from tick 0; 0: never */
    for (int i = 0; i < g->cfg.bots && w->count < w->cfg.capacity; i++)
        if (game_bot_add(w) < 0)
            break;
    return 0;
}

void game_free(struct world *w)
{
    free(w->game.players);
    w->game.players = NULL;
}

/* A fresh default name for slot id: a generated one not taken, else
 * "player-N" with N the slot's number, else a random N, else the first
 * free N (there are at most capacity names online, so one of the first
 * capacity + 1 is free; the tries before keep a full world from scanning
 * them all). */
static void default_name(struct world *w, int id, char out[NAME_SIZE])
{
    for (int k = 0; k < NAME_TRIES; k++) {
        name_generate(rng_next(&w->game.rng), out);
        if (find_name(w, out, id) < 0)
            return;
    }
    for (int k = 0; k < NAME_TRIES; k++) {
        long n = k == 0 ? id + 1
                        : 1 + (long)(rng_next(&w->game.rng) % FALLBACK_SPAN);
        name_numbered(out, fallback_prefix, n);
        if (find_name(w, out, id) < 0)
            return;
    }
    for (long n = 1;; n++) {
        name_numbered(out, fallback_prefix, n);
        if (find_name(w, out, id) < 0)
            return;
    }
}

void game_joined(struct world *w, int id)
{
    struct game *g = &w->game;
    struct game_player *gp = &g->players[id];
    memset(gp, 0, sizeof *gp);
    gp->killer = -1;
    gp->last_target = -1;
    gp->mind.target = -1;
    /* protected for the first protect_ticks shot phases */
    gp->protect_until = shot_phase(w) + g->protect_ticks;
    if (!g->adding_bot) /* a bot gets its name from game_bot_add() */
        default_name(w, id, gp->name);
    g->changed = w->tick;
}

void game_leaving(struct world *w, int id)
{
    struct game *g = &w->game;
    if (g->players[id].bot)
        g->nbots--;
    for (int i = 0; i < w->cfg.capacity; i++) {
        if (g->players[i].killer == id)
            g->players[i].killer = -1; /* the name stays */
        if (g->players[i].mind.target == id)
            g->players[i].mind.target = -1;
    }
    memset(&g->players[id], 0, sizeof g->players[id]);
    g->players[id].killer = -1;
    g->players[id].last_target = -1;
    g->changed = w->tick;
}

/* --- names -------------------------------------------------------------------- */

int game_find_name(const struct world *w, const char *name)
{
    return w && name ? find_name(w, name, -1) : -1;
}

const char *game_name(const struct world *w, int id)
{
    return w && active(w, id) ? w->game.players[id].name : NULL;
}

int game_name_ok(const struct world *w, const char *name, int id,
                 const char **reason)
{
    const char *why = NULL;
    if (!w || !w->players || (id != -1 && !active(w, id)))
        why = "no such player";
    else if ((why = name_check(name)) != NULL)
        ;
    else if (has_bot_prefix(name))
        why = "bot- names are for bots";
    else if (find_name(w, name, id) >= 0)
        why = "taken by another player";
    if (reason)
        *reason = why;
    return why ? -1 : 0;
}

int game_set_name(struct world *w, int id, const char *name,
                  const char **reason)
{
    if (id < 0) { /* -1 asks about a newcomer: not a rename */
        if (reason)
            *reason = "no such player";
        return -1;
    }
    if (game_name_ok(w, name, id, reason) < 0)
        return -1;
    struct game_player *gp = &w->game.players[id];
    if (strcmp(gp->name, name) != 0) {
        char old[NAME_SIZE];
        name_copy(old, gp->name);
        name_copy(gp->name, name);
        name_copy(log_event(w, GAME_EV_NAME, id, -1)->name_b, old);
        w->game.changed = w->tick;
    }
    return 0;
}

/* --- bots coming and going ------------------------------------------------------- */

int game_bot_add(struct world *w)
{
    if (!w || !w->players)
        return -1;
    struct game *g = &w->game;
    if (g->nbots >= GAME_BOTS_MAX)
        return -1;
    g->adding_bot = true;
    int id = world_join(w);
    g->adding_bot = false;
    if (id < 0)
        return -1;
    struct game_player *gp = &g->players[id];
    gp->bot = true;
    /* the smallest N that no bot online has: among the first nbots + 1
     * numbers one is free */
    bool used[GAME_BOTS_MAX + 2] = {false};
    for (int i = 0; i < w->cfg.capacity; i++) {
        int k = g->players[i].mind.serial;
        if (i != id && w->players[i].active && g->players[i].bot && k >= 1 &&
            k <= g->nbots + 1)
            used[k] = true;
    }
    int n = 1;
    while (used[n])
        n++;
    gp->mind.serial = n;
    name_numbered(gp->name, bot_prefix, n);
    g->nbots++;
    bot_start(w, id);
    log_event(w, GAME_EV_BOT_JOIN, id, -1);
    return id;
}

int game_bot_evict(struct world *w)
{
    if (!w || !w->players)
        return -1;
    int pick = -1;
    for (int i = 0; i < w->cfg.capacity; i++)
        if (w->players[i].active && w->game.players[i].bot &&
            (pick < 0 || w->players[i].joined >= w->players[pick].joined))
            pick = i;
    if (pick < 0)
        return -1;
    log_event(w, GAME_EV_BOT_LEAVE, pick, -1);
    world_leave(w, pick);
    return pick;
}

int game_join(struct world *w)
{
    if (!w || !w->players)
        return -1;
    int id = world_join(w);
    /* full, or no free place on the map: a bot makes room */
    if (id < 0 && game_bot_evict(w) >= 0)
        id = world_join(w);
    return id;
}

/* --- firing ---------------------------------------------------------------------- */

bool game_protected(const struct world *w, int id)
{
    return w && w->players && active(w, id) &&
           shot_phase(w) < w->game.players[id].protect_until;
}

const struct game_player *game_player(const struct world *w, int id)
{
    return w && w->players && active(w, id) ? &w->game.players[id] : NULL;
}

/* Ask for a shot at tick `at`. */
static int fire_at(struct world *w, int id, uint64_t at)
{
    if (!w || !w->players || !active(w, id))
        return -1;
    struct game_player *gp = &w->game.players[id];
    if (gp->dead || w->game.round.intermission || at < gp->next_shot)
        return -1;
    gp->fire = true;
    return 0;
}

int game_fire(struct world *w, int id)
{
    return w ? fire_at(w, id, shot_phase(w)) : -1;
}

int game_fire_now(struct world *w, int id)
{
    return fire_at(w, id, w->tick);
}

/*
 * The first body the shot of player id meets.  The bodies are looked up in
 * the world's near grid, in the box around the segment widened by a body's
 * radius.  Among the bodies the segment meets (shot_meets_disc(), exact),
 * the first is the one it enters first (shot_cmp_entry(), exact: for
 * bodies that do not overlap, whichever centre lies less far along the
 * ray), ties to the lower slot.  The near grid hands them out in any
 * order; the choice does not depend on it.
 */
int game_shot_target(const struct world *w, int id, double *wall)
{
    if (!w || !w->players || !active(w, id)) {
        if (wall)
            *wall = 0;
        return -1;
    }
    const struct player *p = &w->players[id];
    const double r = w->cfg.radius, range = w->game.cfg.shot_range;
    double dx, dy;
    angle_dir(p->heading, &dx, &dy);
    struct ray_hit hit;
    double t = range;
    if (ray_cast_dda(w->map, w->doors, p->x, p->y, dx, dy, range, &hit) == 0 &&
        hit.hit)
        t = hit.dist;
    if (wall)
        *wall = t;

    /* centres within r of the segment lie in this box (with a margin for
     * the rounding of its corners) */
    double ex = p->x + t * dx, ey = p->y + t * dy;
    double half = fmax(fabs(ex - p->x), fabs(ey - p->y)) / 2 + r + 1e-6;
    struct world_near it;
    world_near_begin(w, (p->x + ex) / 2, (p->y + ey) / 2, half, &it);
    int best = -1;
    for (int j; (j = world_near_next(&it)) >= 0;) {
        const struct player *q = &w->players[j];
        if (j == id || w->game.players[j].dead || game_protected(w, j))
            continue;
        if (!shot_meets_disc(p->x, p->y, dx, dy, t, q->x, q->y, r))
            continue;
        if (best >= 0) {
            const struct player *b = &w->players[best];
            int c = shot_cmp_entry(p->x, p->y, dx, dy, q->x, q->y, b->x,
                                   b->y, r);
            if (c > 0 || (c == 0 && j > best))
                continue;
        }
        best = j;
    }
    return best;
}

/* Player id fires now (it may: checked by the caller). */
static void shoot(struct world *w, int id)
{
    struct game *g = &w->game;
    struct game_player *gp = &g->players[id];
    gp->fire = false;
    gp->shots++;
    gp->last_shot = w->tick;
    gp->next_shot = w->tick + g->fire_ticks;
    int v = game_protected(w, id) ? -1 : game_shot_target(w, id, NULL);
    gp->last_hit = v >= 0;
    gp->last_target = v;
    g->changed = w->tick;
    if (v < 0)
        return;
    struct game_player *vp = &g->players[v];
    gp->hits++;
    gp->score++;
    vp->dead = true;
    w->players[v].walked = w->tick; /* it is gone from every view */
    vp->deaths++;
    vp->killer = id;
    name_copy(vp->killer_name, gp->name);
    vp->dead_until = w->tick + g->dead_ticks;
    log_event(w, GAME_EV_HIT, id, v);
}

/* Step 4 of the tick: who fires is decided first (in, asked, allowed),
 * so that a player hit by a lower slot in this tick still fires. */
static void shots(struct world *w)
{
    struct game *g = &w->game;
    const int n = w->cfg.capacity;
    for (int i = 0; i < n; i++) {
        struct game_player *gp = &g->players[i];
        if (gp->fire && (!w->players[i].active || gp->dead ||
                         g->round.intermission || w->tick < gp->next_shot))
            gp->fire = false;
    }
    for (int i = 0; i < n; i++)
        if (g->players[i].fire)
            shoot(w, i);
}

/* --- respawns and rounds -------------------------------------------------------- */

static void respawns(struct world *w)
{
    struct game *g = &w->game;
    for (int i = 0; i < w->cfg.capacity; i++) {
        struct game_player *gp = &g->players[i];
        if (!w->players[i].active || !gp->dead || w->tick < gp->dead_until)
            continue;
        if (world_respawn(w, i) < 0)
            continue; /* no free place: again next tick */
        gp->dead = false;
        gp->killer = -1;
        gp->killer_name[0] = '\0';
        gp->protect_until = shot_phase(w) + g->protect_ticks;
        if (gp->bot)
            bot_start(w, i);
        g->changed = w->tick;
        log_event(w, GAME_EV_RESPAWN, i, -1);
    }
}

static void round_end(struct world *w)
{
    struct game *g = &w->game;
    struct game_round *rd = &g->round;
    int ids[GAME_TOP];
    rd->ntop = game_ranking(w, ids, GAME_TOP);
    for (int k = 0; k < rd->ntop; k++) {
        const struct game_player *gp = &g->players[ids[k]];
        rd->top[k].id = ids[k];
        rd->top[k].score = gp->score;
        rd->top[k].deaths = gp->deaths;
        name_copy(rd->top[k].name, gp->name);
    }
    rd->intermission = true;
    rd->ends = w->tick + g->intermission_ticks;
    for (int i = 0; i < w->cfg.capacity; i++)
        g->players[i].fire = false;
    g->changed = w->tick;
    log_event(w, GAME_EV_ROUND_END, -1, rd->ntop ? ids[0] : -1)->a =
        rd->number;
}

static void round_start(struct world *w)
{
    struct game *g = &w->game;
    struct game_round *rd = &g->round;
    for (int i = 0; i < w->cfg.capacity; i++) {
        struct game_player *gp = &g->players[i];
        gp->score = gp->shots = gp->hits = gp->deaths = 0;
    }
    rd->number++;
    rd->intermission = false;
    rd->ends = g->round_ticks ? w->tick + g->round_ticks : 0;
    rd->ntop = 0;
    memset(rd->top, 0, sizeof rd->top);
    g->changed = w->tick;
    log_event(w, GAME_EV_ROUND_START, -1, -1)->a = rd->number;
}

void game_tick(struct world *w)
{
    struct game *g = &w->game;
    g->in_tick = true;
    if (!g->round.intermission) {
        if (g->round.ends && w->tick >= g->round.ends)
            round_end(w);
    } else if (w->tick >= g->round.ends) {
        round_start(w);
    }
    respawns(w);
    while (g->nbots < g->cfg.bots && w->count < w->cfg.capacity)
        if (game_bot_add(w) < 0)
            break;
    for (int i = 0; i < w->cfg.capacity; i++)
        if (w->players[i].active && g->players[i].bot && !g->players[i].dead)
            bot_think(w, i);
    shots(w);
    g->in_tick = false;
}

/* --- what a screen shows ------------------------------------------------------------ */

/* Whether a ranks above b: higher score, fewer deaths, lower slot. */
static bool ranks_above(const struct game *g, int a, int b)
{
    const struct game_player *pa = &g->players[a], *pb = &g->players[b];
    if (pa->score != pb->score)
        return pa->score > pb->score;
    if (pa->deaths != pb->deaths)
        return pa->deaths < pb->deaths;
    return a < b;
}

int game_ranking(const struct world *w, int *ids, int cap)
{
    if (!w || !w->players || !ids || cap <= 0)
        return 0;
    int n = 0;
    for (int i = 0; i < w->cfg.capacity; i++) {
        if (!w->players[i].active)
            continue;
        /* insert i into the sorted ids[0..n), dropping the last if full */
        int k = n < cap ? n++ : cap;
        while (k > 0 && ranks_above(&w->game, i, ids[k - 1])) {
            if (k < cap)
                ids[k] = ids[k - 1];
            k--;
        }
        if (k < cap)
            ids[k] = i;
    }
    return n;
}

void game_hud_own(const struct world *w, int id, struct game_hud *h)
{
    memset(h, 0, sizeof *h);
    if (!w || !w->players || !active(w, id))
        return;
    const struct game *g = &w->game;
    const struct game_player *gp = &g->players[id];
    const uint64_t t = w->tick;
    const int hz = w->cfg.tick_hz;
    h->score = gp->score;
    h->shots = gp->shots;
    h->hits = gp->hits;
    h->deaths = gp->deaths;
    h->players = w->count;
    if (gp->last_shot) { /* shots happen at ticks >= 1 */
        h->flash = t < gp->last_shot + g->flash_ticks;
        if (t < gp->last_shot + g->mark_ticks)
            h->mark = gp->last_hit ? GAME_MARK_HIT : GAME_MARK_MISS;
    }
    if (gp->dead) {
        h->dead = true;
        name_copy(h->shot_by, gp->killer_name);
        h->dead_left = gp->dead_until > t ? seconds_up(gp->dead_until - t, hz)
                                          : 0;
    } else if (game_protected(w, id)) {
        h->protect = true;
        h->protect_left = seconds_up(gp->protect_until - shot_phase(w), hz);
    }
    h->intermission = g->round.intermission;
    h->round = g->round.number;
    h->round_left = g->round.ends == 0 ? -1
                    : g->round.ends > t ? seconds_up(g->round.ends - t, hz)
                                        : 0;
    if (g->round.intermission) {
        h->ntop = g->round.ntop;
        memcpy(h->top, g->round.top, sizeof h->top);
    }
}

void game_hud(const struct world *w, int id, struct game_hud *h)
{
    game_hud_own(w, id, h);
    if (!w || !w->players || !active(w, id))
        return;
    h->rank = 1;
    for (int i = 0; i < w->cfg.capacity; i++)
        if (i != id && w->players[i].active && ranks_above(&w->game, i, id))
            h->rank++;
}

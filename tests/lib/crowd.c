/*
 * crowd.c - the in-process crowd of crowd.h.
 */
#include "crowd.h"

#include <stdlib.h>
#include <string.h>

#include "caps.h"

enum { CROWD_WARMUP_TICKS = 30 };

static const uint64_t fnv_basis = 0xcbf29ce484222325u;

static uint64_t fnv(uint64_t h, const void *p, size_t n)
{
    const unsigned char *b = p;
    for (size_t i = 0; i < n; i++)
        h = (h ^ b[i]) * 0x100000001b3u;
    return h;
}

int crowd_open(struct crowd *c, int n, int bots, int w, int h,
               uint64_t seed, enum crowd_script script, int threads)
{
    memset(c, 0, sizeof *c);
    char err[MAP_ERR_MAX];
    if (map_load_default(&c->map, err, sizeof err) < 0)
        return -1;
    struct world_config wc;
    world_config_default(&wc);
    wc.capacity = n + bots;
    wc.game.bots = bots;
    wc.seed = seed;
    if (world_init(&c->world, &c->map, &wc) < 0) {
        map_free(&c->map);
        return -1;
    }
    render_opts_default(&c->ropts);
    c->ropts.max_depth = render_view_depth(&c->map);
    c->ropts.doors = c->world.doors;
    c->script = script;
    c->n = n;
    c->s = calloc((size_t)n, sizeof *c->s);
    c->hash = calloc((size_t)n, sizeof *c->hash);
    c->batch = calloc((size_t)n, sizeof *c->batch);
    c->seats = calloc((size_t)threads, sizeof *c->seats);
    c->nseats = threads;
    c->cap = session_frame_max(w, h);
    bool ok = c->s && c->hash && c->batch && c->seats;
    for (int i = 0; ok && i < threads; i++) {
        c->seats[i].sprites = calloc((size_t)wc.capacity, sizeof(struct sprite));
        c->seats[i].scratch = malloc(c->cap);
        ok = c->seats[i].sprites && c->seats[i].scratch &&
             session_scratch_init(&c->seats[i].draw) == 0;
    }
    /* As a telnet client of the 256 look that said its size. */
    struct caps caps;
    caps_init(&caps);
    caps_add_name(&caps, "XTERM-256COLOR");
    int opened = 0;
    for (int i = 0; ok && i < n; i++) {
        ok = session_open(&c->s[i], LOOK_TRUECOLOR) == 0;
        if (!ok)
            break;
        opened++;
        session_terminal(&c->s[i], &caps);
        ok = session_resize(&c->s[i], w, h) >= 0 &&
             session_join(&c->s[i], &c->world) == 0;
        session_ready(&c->s[i]);
        c->hash[i] = fnv_basis;
    }
    if (!ok) {
        c->n = opened;
        crowd_close(c);
        return -1;
    }
    c->env = (struct session_env){
        .world = &c->world, .map = &c->map, .ropts = &c->ropts,
        .sprites = c->seats[0].sprites, .scratch = &c->seats[0].draw,
        .messages = NULL, .n_messages = 0,
        .message_seq = 0, .online = n + bots, .roster_seq = 0, .now = 0};
    /* Past the start: the UTF-8 probe, which nobody answers, times out
     * (so the look is 256 colours in ASCII) and the first whole screens
     * are made. */
    struct pool *one = pool_open(1);
    if (!one) {
        crowd_close(c);
        return -1;
    }
    for (int t = 0; t < CROWD_WARMUP_TICKS; t++)
        crowd_step(c, one);
    pool_close(one);
    return 0;
}

/* Client i's keys at tick t: a held key is a byte every tick. */
static const char *keys_for(const struct crowd *c, int i, uint64_t t)
{
    if (c->script == CROWD_TURN)
        return i % 2 ? "d" : "a";
    static const char *const kinds[] = {"d", "w", ".", NULL, "a", "s"};
    const char *k = kinds[i % 6];
    /* held for 1.5 s, let go for 1 s, shifted per client */
    return k && (t + 7 * (uint64_t)i) % 75 < 45 ? k : NULL;
}

static void frame_job(void *ctx, int worker, int item)
{
    struct crowd *c = ctx;
    struct crowd_seat *seat = &c->seats[worker];
    struct session_env env = c->env;
    env.sprites = seat->sprites;
    env.scratch = &seat->draw;
    int i = c->batch[item];
    struct buf b = buf_over(seat->scratch, c->cap);
    if (session_frame(&c->s[i], &env, &b) == 0)
        c->hash[i] = fnv(c->hash[i], b.data, b.len);
}

void crowd_prepare(struct crowd *c)
{
    struct world *w = &c->world;
    double now = (double)w->tick / w->cfg.tick_hz;
    for (int i = 0; i < c->n; i++) {
        const char *k = keys_for(c, i, w->tick);
        if (k)
            session_input(&c->s[i], w, (const unsigned char *)k, strlen(k),
                          now);
        session_tick(&c->s[i], w, now);
    }
    world_step(w);
    c->env.now = now;
    c->env.sprites = c->seats[0].sprites;
    c->nbatch = 0;
    for (int i = 0; i < c->n; i++)
        if (session_dirty(&c->s[i], &c->env))
            c->batch[c->nbatch++] = i;
}

void crowd_frames(struct crowd *c, struct pool *p)
{
    pool_run(p, c->nbatch, frame_job, c);
    for (int k = 0; k < c->nbatch; k++)
        session_sent(&c->s[c->batch[k]], c->env.now);
    c->frames += (uint64_t)c->nbatch;
}

void crowd_step(struct crowd *c, struct pool *p)
{
    crowd_prepare(c);
    crowd_frames(c, p);
}

uint64_t crowd_world_digest(const struct crowd *c)
{
    const struct world *w = &c->world;
    uint64_t h = fnv(fnv_basis, &w->tick, sizeof w->tick);
    h = fnv(h, &w->rng, sizeof w->rng);
    h = fnv(h, &w->doors_changed, sizeof w->doors_changed);
    for (int i = 0; i < w->cfg.capacity; i++) {
        const struct player *q = &w->players[i];
        h = fnv(h, &q->active, sizeof q->active);
        if (!q->active)
            continue;
        h = fnv(h, &q->x, sizeof q->x);
        h = fnv(h, &q->y, sizeof q->y);
        h = fnv(h, &q->heading, sizeof q->heading);
        h = fnv(h, &q->turn_rest, sizeof q->turn_rest);
        h = fnv(h, &q->moved, sizeof q->moved);
        struct game_hud g;
        game_hud_own(w, i, &g);
        int v[4] = {g.score, g.shots, g.hits, g.deaths};
        h = fnv(h, v, sizeof v);
    }
    return h;
}

uint64_t crowd_frames_digest(const struct crowd *c)
{
    return fnv(fnv_basis, c->hash, (size_t)c->n * sizeof *c->hash);
}

void crowd_close(struct crowd *c)
{
    for (int i = 0; c->s && i < c->n; i++)
        session_close(&c->s[i], &c->world);
    for (int i = 0; c->seats && i < c->nseats; i++) {
        free(c->seats[i].sprites);
        session_scratch_free(&c->seats[i].draw);
        free(c->seats[i].scratch);
    }
    free(c->seats);
    free(c->batch);
    free(c->hash);
    free(c->s);
    world_free(&c->world);
    map_free(&c->map);
    memset(c, 0, sizeof *c);
}

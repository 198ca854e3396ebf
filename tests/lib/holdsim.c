/*
 * holdsim.c - scripted key timings through the tracker and the world (see
 * holdsim.h).
 */
#include "holdsim.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "w3d/angle.h"
#include "w3d/map.h"

enum { ROOM = 64 }; /* the room's side, cells, walls included */

/* Extra time stepped after the last event when sim->seconds is 0: enough
 * for every hold to run out and every ramp to end. */
static const double settle_s = 2.0;

static int room(struct map *m)
{
    size_t cap = (size_t)(ROOM + 1) * ROOM + 16;
    char *t = malloc(cap);
    if (!t)
        return -1;
    size_t n = (size_t)snprintf(t, cap, "%d %d\n", ROOM, ROOM);
    for (int y = 0; y < ROOM; y++) {
        for (int x = 0; x < ROOM; x++)
            t[n++] = x == 0 || y == 0 || x == ROOM - 1 || y == ROOM - 1
                         ? '#'
                         : '.';
        t[n++] = '\n';
    }
    char err[MAP_ERR_MAX];
    int r = map_parse(m, "holdsim", t, n, err, sizeof err);
    free(t);
    return r;
}

static void feed_world(struct world *w, int id, const struct hold *h,
                       double now)
{
    struct player_input in;
    hold_input(h, now, &in);
    world_input(w, id, &in);
}

int holdsim_run(const struct holdsim *sim, const struct holdsim_event *ev,
                int n, struct holdsim_out *out)
{
    memset(out, 0, sizeof *out);
    struct map m = {0};
    struct world w;
    struct hold h;
    if (room(&m) < 0)
        return -1;
    if (world_init(&w, &m, sim->world) < 0) {
        map_free(&m);
        return -1;
    }
    int id = world_join(&w);
    const double x0 = ROOM / 2 + 0.5, y0 = ROOM / 2 + 0.5;
    int r = -1;
    if (id < 0 || world_place(&w, id, x0, y0, 0) < 0 ||
        hold_init(&h, sim->hold) < 0)
        goto done;
    double end = sim->seconds > 0 ? sim->seconds
                                  : (n > 0 ? ev[n - 1].t : 0) + settle_s;
    const double hz = w.cfg.tick_hz;
    const struct player *p = world_player(&w, id);
    int i = 0;
    for (long k = 1; k / hz <= end; k++) {
        double now = k / hz;
        for (; i < n && ev[i].t <= now; i++) {
            if (hold_key(&h, ev[i].c, ev[i].e, ev[i].t) < 0)
                goto done;
            feed_world(&w, id, &h, ev[i].t);
        }
        if (sim->every_tick)
            feed_world(&w, id, &h, now);
        int before = p->heading;
        double px = p->x, py = p->y;
        world_step(&w);
        int turned = angle_wrap((long)p->heading - before + ANGLE_UNITS / 2) -
                     ANGLE_UNITS / 2;
        out->turned += turned;
        out->ticks++;
        out->moving += p->x != px || p->y != py;
        if (sim->tick)
            sim->tick(sim->ctx, p, turned);
    }
    out->dx = p->x - x0;
    out->dy = p->y - y0;
    out->end = *p;
    r = 0;
done:
    world_free(&w);
    map_free(&m);
    return r;
}

static int add(struct holdsim_event *ev, int *n, int cap, double t,
               enum cmd c, enum hold_event e)
{
    if (*n >= cap)
        return -1;
    ev[(*n)++] = (struct holdsim_event){.t = t, .c = c, .e = e};
    return 0;
}

/* The byte times of a hold: t0, then t0 + delay + k / rate. */
static int hold_events(struct holdsim_event *ev, int *n, int cap, enum cmd c,
                       double t0, double hold, double delay, double rate,
                       enum hold_event first, enum hold_event then)
{
    if (add(ev, n, cap, t0, c, first) < 0)
        return -1;
    for (long k = 0;; k++) {
        double t = t0 + delay + k / rate;
        if (t >= t0 + hold)
            return 0;
        if (add(ev, n, cap, t, c, then) < 0)
            return -1;
    }
}

int holdsim_typed(struct holdsim_event *ev, int *n, int cap, enum cmd c,
                  double t0, double hold, double delay, double rate)
{
    return hold_events(ev, n, cap, c, t0, hold, delay, rate, HOLD_TYPED,
                       HOLD_TYPED);
}

int holdsim_kitty(struct holdsim_event *ev, int *n, int cap, enum cmd c,
                  double t0, double hold, double delay, double rate)
{
    if (hold_events(ev, n, cap, c, t0, hold, delay, rate, HOLD_PRESS,
                    HOLD_REPEAT) < 0)
        return -1;
    return add(ev, n, cap, t0 + hold, c, HOLD_RELEASE);
}

int holdsim_burst(struct holdsim_event *ev, int *n, int cap, enum cmd c,
                  double t0, int count, double spacing)
{
    for (int k = 0; k < count; k++)
        if (add(ev, n, cap, t0 + k * spacing, c, HOLD_TYPED) < 0)
            return -1;
    return 0;
}

void holdsim_sort(struct holdsim_event *ev, int n)
{
    /* insertion sort: stable, and scripts are short */
    for (int i = 1; i < n; i++) {
        struct holdsim_event e = ev[i];
        int j = i;
        for (; j > 0 && ev[j - 1].t > e.t; j--)
            ev[j] = ev[j - 1];
        ev[j] = e;
    }
}

/*
 * door.c - the door rules: timing, the state machine of one door, and the
 * geometry of its closed part for collision.
 *
 * The facts follow Wolfenstein 3D (its released source, WL_ACT1.C): a door
 * is closed, opening, open or closing; it opens in a little under a second,
 * waits about four seconds, closes in a little under a second; it does not
 * close while something stands in its tile, and a closing door that
 * something enters opens again.  Here the times are the world's, in
 * seconds, turned into whole ticks, and the position is an integer count
 * of DOOR_STEPS, so a door is the same on every machine, bit for bit.
 *
 * The ray cast meets doors in engine/raycast.c, exactly; collision here is
 * plain double arithmetic on exact values (cell + 1/2, cell + k/2^20), with
 * the same "strictly over" overlap rule as walls in engine/world.c.
 */
#include "w3d/door.h"

#include <math.h>

/* Whole ticks of s seconds at hz ticks a second, rounded to nearest. */
static long ticks_of(double s, int hz)
{
    return lround(s * hz);
}

/* Steps per tick for a travel of n >= 1 ticks: ceil(DOOR_STEPS / n).  With
 * v = ceil(S/n), S/v <= n, and S/v > n - 1 when n(n-1) < S: then the travel
 * takes exactly n ticks. */
static int speed_of(long n)
{
    if (n < 1)
        n = 1;
    return (int)((DOOR_STEPS + n - 1) / n);
}

static bool seconds_ok(double s, bool zero_ok)
{
    return isfinite(s) && (zero_ok ? s >= 0 : s > 0) && s <= DOOR_SECONDS_MAX;
}

int door_timing_init(struct door_timing *t, int tick_hz, double open_s,
                     double wait_s, double close_s)
{
    if (!t || tick_hz < 1 || !seconds_ok(open_s, false) ||
        !seconds_ok(wait_s, true) || !seconds_ok(close_s, false))
        return -1;
    t->open_speed = speed_of(ticks_of(open_s, tick_hz));
    t->close_speed = speed_of(ticks_of(close_s, tick_hz));
    t->wait_ticks = (int)ticks_of(wait_s, tick_hz);
    return 0;
}

bool door_open(struct door *d, const struct door_timing *t)
{
    bool was_closed = d->state == DOOR_CLOSED;
    switch (d->state) {
    case DOOR_CLOSED:
    case DOOR_CLOSING:
        d->state = DOOR_OPENING;
        break;
    case DOOR_OPEN:
        d->wait = t->wait_ticks;
        break;
    case DOOR_OPENING:
        break;
    }
    return was_closed;
}

void door_step(struct door *d, const struct door_timing *t, bool occupied,
               uint64_t tick)
{
    switch (d->state) {
    case DOOR_CLOSED:
        return;
    case DOOR_OPEN:
        if (d->wait > 0)
            d->wait--;
        if (d->wait > 0 || occupied)
            return; /* waits, or someone is in the way: try again next tick */
        d->state = DOOR_CLOSING; /* and it starts moving on this tick */
        /* fall through */
    case DOOR_CLOSING:
        if (!occupied) {
            d->pos = d->pos > t->close_speed ? d->pos - t->close_speed : 0;
            d->changed = tick;
            if (d->pos == 0)
                d->state = DOOR_CLOSED;
            return;
        }
        d->state = DOOR_OPENING; /* someone stepped in: open again */
        /* fall through */
    case DOOR_OPENING:
        d->pos = d->pos < DOOR_STEPS - t->open_speed ? d->pos + t->open_speed
                                                     : DOOR_STEPS;
        d->changed = tick;
        if (d->pos == DOOR_STEPS) {
            d->state = DOOR_OPEN;
            d->wait = t->wait_ticks;
        }
        return;
    }
}

bool door_span_at(const struct map *m, const struct door *doors, long cx,
                  long cy, struct door_span *s)
{
    if (!map_is_door(m, cx, cy))
        return false;
    int id = map_door_index(m, cx, cy);
    int pos = doors && id >= 0 ? doors[id].pos : 0;
    if (pos >= DOOR_STEPS)
        return false;
    if (pos < 0)
        pos = 0;
    bool we = map_door_we(m, cx, cy);
    long along = we ? cx : cy, across = we ? cy : cx;
    s->plane_axis = we ? 1 : 0;
    s->at = (double)across + 0.5;
    s->lo = (double)along + door_fraction(pos);
    s->hi = (double)along + 1.0;
    s->id = id;
    return true;
}

bool door_blocks(const struct map *m, const struct door *doors, double x,
                 double y, double r)
{
    for (long cy = (long)floor(y - r); cy <= (long)floor(y + r); cy++)
        for (long cx = (long)floor(x - r); cx <= (long)floor(x + r); cx++) {
            struct door_span s;
            if (!door_span_at(m, doors, cx, cy, &s))
                continue;
            /* along the plane and across it */
            double u = s.plane_axis ? x : y, v = s.plane_axis ? y : x;
            if (u + r > s.lo && u - r < s.hi && v - r < s.at && v + r > s.at)
                return true;
        }
    return false;
}

/*
 * Moving along `axis`, a closed part meets the square's front edge in one
 * of two ways.  Across the plane (the plane is perpendicular to the move):
 * the square must reach strictly into [lo, hi] on the other axis, and the
 * edge is the plane.  Along the plane (the move is parallel to it): the
 * square must reach strictly over the plane, and the edge is the end of
 * the closed part it comes to, lo moving up, hi moving down.  Either way
 * the front edge (a + r up, a - r down) must be at or before the edge now
 * and beyond it after the move.  The cells looked at are those the square
 * covers during the move, at most 3 x 2 (a move is shorter than a cell).
 */
bool door_first_edge(const struct map *m, const struct door *doors, int axis,
                     double a, double b, double na, double r, double *edge,
                     int *id)
{
    if (!(na != a))
        return false;
    bool up = na > a;
    long c0 = (long)floor(fmin(a, na) - r), c1 = (long)floor(fmax(a, na) + r);
    long k0 = (long)floor(b - r), k1 = (long)floor(b + r);
    bool found = false;
    for (long c = c0; c <= c1; c++)
        for (long k = k0; k <= k1; k++) {
            struct door_span s;
            if (!door_span_at(m, doors, axis ? k : c, axis ? c : k, &s))
                continue;
            double e;
            if (s.plane_axis == axis) {
                if (!(b + r > s.lo && b - r < s.hi))
                    continue;
                e = s.at;
            } else {
                if (!(b - r < s.at && b + r > s.at))
                    continue;
                e = up ? s.lo : s.hi;
            }
            bool meets = up ? a + r <= e && na + r > e
                            : a - r >= e && na - r < e;
            if (meets && (!found || (up ? e < *edge : e > *edge))) {
                *edge = e;
                *id = s.id;
                found = true;
            }
        }
    return found;
}

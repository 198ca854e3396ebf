/*
 * hold.c - which commands a player holds, told from key events and their
 * times.
 *
 * Each command goes through four phases:
 *
 *   off -> tentative   a byte arrives (HOLD_TYPED).  It may be a tap or the
 *                      start of a hold: only a repeat, 250-600 ms later, can
 *                      tell.  Bytes sooner than repeat_min after it are a
 *                      burst (a paste, a key mashed, one read holding many)
 *                      and change nothing.  The next byte is a *candidate*
 *                      first repeat; it could still be a second tap.
 *   tentative -> held  a byte follows the candidate within a tail: two
 *                      bytes in a row at a repeat's pace are repeats.  (A
 *                      double tap confirms nothing, so it stays one nudge.)
 *   held               every repeat renews the hold for a tail: a small
 *                      multiple of this terminal's repeat interval, bounded.
 *   -> off             no byte in time: after `bridge` for a first press,
 *                      after a tail for a candidate or a hold.  A byte very
 *                      soon after a hold ran out (within `resume`) is a late
 *                      repeat and continues it.
 *
 * With the kitty keyboard protocol the terminal says when a key goes down
 * and up: held from HOLD_PRESS to HOLD_RELEASE, with no guessing.
 *
 * The repeat interval is one per tracker (a terminal repeats every key at
 * the same rate), an exponential average of the gaps between repeats of a
 * hold.  Gaps shorter than gap_min are bursts, not intervals, so that a
 * burst can neither shorten the tail of later holds nor extend this one;
 * longer gaps are clamped to gap_max.
 *
 * Phases are settled lazily: each event first settles every command at its
 * time, with the interval as it was, then applies itself; hold_input() only
 * reads.  So the answer at any time depends only on the events before it.
 */
#include "w3d/hold.h"

#include <math.h>
#include <string.h>

enum phase {
    PH_OFF,
    PH_TENTATIVE,
    PH_HELD,  /* by repeats */
    PH_KITTY  /* by a press the terminal reported, until its release */
};

static const double default_bridge = 0.7;      /* seconds */
static const double default_repeat_min = 0.15; /* seconds */
static const double default_gap_min = 0.015;   /* seconds */
static const double default_gap_max = 0.125;   /* seconds */
static const double default_tail = 2.0;        /* repeat intervals */
static const double default_tail_min = 0.1;    /* seconds */
static const double default_tail_max = 0.25;   /* seconds */
static const double default_resume = 0.1;      /* seconds */

/* Weight of a new gap in the interval average: a quarter, so one odd gap
 * (a delayed packet) moves the estimate by a quarter of its error, and a
 * new rate is learnt in a dozen repeats. */
static const double gap_weight = 0.25;

void hold_config_default(struct hold_config *c)
{
    c->bridge = default_bridge;
    c->repeat_min = default_repeat_min;
    c->gap_min = default_gap_min;
    c->gap_max = default_gap_max;
    c->tail = default_tail;
    c->tail_min = default_tail_min;
    c->tail_max = default_tail_max;
    c->resume = default_resume;
}

static bool config_ok(const struct hold_config *c)
{
    const double t[] = {c->bridge,   c->repeat_min, c->gap_min,
                        c->gap_max,  c->tail,       c->tail_min,
                        c->tail_max, c->resume};
    for (size_t i = 0; i < sizeof t / sizeof t[0]; i++)
        if (!isfinite(t[i]))
            return false;
    return c->gap_min > 0 && c->gap_min <= c->gap_max &&
           c->repeat_min >= 0 && c->repeat_min < c->bridge && c->tail > 0 &&
           c->tail_min > 0 && c->tail_min <= c->tail_max && c->resume >= 0;
}

int hold_init(struct hold *h, const struct hold_config *cfg)
{
    struct hold_config c;
    if (cfg)
        c = *cfg;
    else
        hold_config_default(&c);
    if (!h || !config_ok(&c))
        return -1;
    memset(h, 0, sizeof *h);
    h->cfg = c;
    h->gap = c.gap_max;
    h->latest = -INFINITY;
    for (int i = 0; i < CMD_COUNT; i++) {
        h->key[i].phase = PH_OFF;
        h->key[i].ended = -INFINITY;
    }
    return 0;
}

/* How long a hold lasts after a repeat: tail intervals, bounded. */
static double tail_of(const struct hold *h)
{
    return fmin(fmax(h->cfg.tail * h->gap, h->cfg.tail_min), h->cfg.tail_max);
}

/* When k's phase runs out if nothing comes. */
static double expiry(const struct hold *h, const struct hold_key *k)
{
    switch (k->phase) {
    case PH_TENTATIVE: {
        double e = k->first + h->cfg.bridge;
        return k->has_cand ? fmax(e, k->cand + tail_of(h)) : e;
    }
    case PH_HELD: return k->last + tail_of(h);
    case PH_KITTY: return INFINITY;
    default: return -INFINITY;
    }
}

/* Let every command's phase run out that has by `now`. */
static void settle(struct hold *h, double now)
{
    for (int i = 0; i < CMD_COUNT; i++) {
        struct hold_key *k = &h->key[i];
        if (k->phase != PH_TENTATIVE && k->phase != PH_HELD)
            continue;
        double e = expiry(h, k);
        if (now < e)
            continue;
        if (k->phase == PH_HELD)
            k->ended = e;
        k->phase = PH_OFF;
        k->has_cand = false;
    }
}

/* One gap between repeats into the interval average. */
static void sample(struct hold *h, double gap)
{
    gap = fmin(gap, h->cfg.gap_max);
    h->gap += (gap - h->gap) * gap_weight;
}

static void typed(struct hold *h, struct hold_key *k, double now)
{
    const struct hold_config *c = &h->cfg;
    switch (k->phase) {
    case PH_OFF:
        if (now - k->ended <= c->resume) {
            k->phase = PH_HELD; /* a late repeat: the hold goes on */
            k->last = now;
        } else {
            k->phase = PH_TENTATIVE;
            k->first = now;
            k->has_cand = false;
        }
        break;
    case PH_TENTATIVE:
        if (!k->has_cand) {
            if (now - k->first >= c->repeat_min) {
                k->has_cand = true;
                k->cand = now;
            }
        } else {
            double gap = now - k->cand;
            if (gap < c->gap_min)
                break; /* a burst */
            if (gap <= tail_of(h)) {
                k->phase = PH_HELD; /* two in a row: repeats */
                k->last = now;
                k->has_cand = false;
                sample(h, gap);
            } else {
                k->cand = now; /* too slow for a repeat: taps */
            }
        }
        break;
    case PH_HELD: {
        double gap = now - k->last;
        if (gap < c->gap_min)
            break; /* a burst */
        sample(h, gap);
        k->last = now;
        break;
    }
    default:
        break; /* held by a reported press: only its release ends it */
    }
}

int hold_key(struct hold *h, enum cmd c, enum hold_event e, double now)
{
    if (!h || (unsigned)c >= CMD_COUNT || (unsigned)e > HOLD_RELEASE ||
        !isfinite(now))
        return -1;
    if (now < h->latest)
        now = h->latest;
    h->latest = now;
    settle(h, now);
    struct hold_key *k = &h->key[c];
    switch (e) {
    case HOLD_TYPED:
        typed(h, k, now);
        break;
    case HOLD_PRESS:
    case HOLD_REPEAT: /* a repeat without its press still means down */
        k->phase = PH_KITTY;
        k->has_cand = false;
        k->last = now;
        break;
    case HOLD_RELEASE:
        k->phase = PH_OFF;
        k->has_cand = false;
        k->ended = -INFINITY; /* a real release: nothing to resume */
        break;
    }
    return 0;
}

void hold_input(const struct hold *h, double now, struct player_input *in)
{
    if (!(now >= h->latest))
        now = h->latest;
    for (int i = 0; i < CMD_COUNT; i++) {
        const struct hold_key *k = &h->key[i];
        double e = expiry(h, k);
        in->state[i] = INPUT_OFF;
        in->lasts[i] = 0;
        if (k->phase == PH_KITTY) {
            in->state[i] = INPUT_HELD;
            in->lasts[i] = INFINITY;
        } else if (k->phase != PH_OFF && now < e) {
            in->state[i] =
                k->phase == PH_HELD ? INPUT_HELD : INPUT_TENTATIVE;
            in->lasts[i] = e - now;
        }
    }
}

/*
 * test_hold.c - the hold model: the key tracker (hold.h) on its own, and
 * the tracker and the world together under scripted key timings, tick by
 * tick (tests/lib/holdsim): repeats at 12, 30 and 40 a second after 250
 * and 600 ms, taps, bursts of 20, kitty press/repeat/release; equal
 * distances for equal hold times, equal taps, capped bursts, determinism.
 */
#include <criterion/criterion.h>

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "../lib/holdsim.h"
#include "../lib/rng.h"
#include "w3d/angle.h"
#include "w3d/hold.h"
#include "w3d/world.h"

enum { MAX_EV = 4096 };

static const double delays[] = {0.25, 0.6};
static const double rates[] = {12, 30, 40};
/* first presses at times that fall differently between 30 Hz ticks */
static const double starts[] = {0.01, 0.0234, 0.0333, 0.051};

#define N(a) (sizeof (a) / sizeof (a)[0])

static struct holdsim_out run(const struct world_config *wc,
                              struct holdsim_event *ev, int n)
{
    struct holdsim sim = {.world = wc};
    struct holdsim_out out;
    holdsim_sort(ev, n);
    cr_assert_eq(holdsim_run(&sim, ev, n, &out), 0);
    return out;
}

static struct holdsim_out typed(const struct world_config *wc, enum cmd c,
                                double t0, double hold, double delay,
                                double rate)
{
    static struct holdsim_event ev[MAX_EV];
    int n = 0;
    cr_assert_eq(holdsim_typed(ev, &n, MAX_EV, c, t0, hold, delay, rate), 0);
    return run(wc, ev, n);
}

static struct holdsim_out kitty(const struct world_config *wc, enum cmd c,
                                double t0, double hold)
{
    static struct holdsim_event ev[MAX_EV];
    int n = 0;
    cr_assert_eq(holdsim_kitty(ev, &n, MAX_EV, c, t0, hold, 0.5, 30), 0);
    return run(wc, ev, n);
}

/* What a command moved: map units, or degrees for a turn. */
static double moved(struct holdsim_out o, enum cmd c)
{
    switch (c) {
    case CMD_TURN_LEFT:
    case CMD_TURN_RIGHT: return fabs((double)o.turned) / 10;
    case CMD_STRAFE_LEFT:
    case CMD_STRAFE_RIGHT: return fabs(o.dy);
    default: return fabs(o.dx);
    }
}

/* Every delay x rate x start of a hold of c for `hold` seconds, with the
 * kitty protocol too: lowest / highest. */
static double spread(const struct world_config *wc, enum cmd c, double hold,
                     bool print)
{
    double lo = INFINITY, hi = 0;
    for (size_t i = 0; i < N(delays); i++)
        for (size_t j = 0; j < N(rates); j++)
            for (size_t k = 0; k < N(starts); k++) {
                double d = moved(typed(wc, c, starts[k], hold, delays[i],
                                       rates[j]), c);
                if (print && k == 0)
                    fprintf(stderr, "hold: %d Hz, cmd %d held %.1f s, %.0f "
                            "ms, %.0f/s: %.3f\n", wc ? wc->tick_hz : 30, c,
                            hold, delays[i] * 1000, rates[j], d);
                lo = fmin(lo, d);
                hi = fmax(hi, d);
            }
    for (size_t k = 0; k < N(starts); k++) {
        double d = moved(kitty(wc, c, starts[k], hold), c);
        lo = fmin(lo, d);
        hi = fmax(hi, d);
    }
    return lo / hi;
}

/* --- the tracker alone ------------------------------------------------------ */

static struct player_input at(const struct hold *h, double now)
{
    struct player_input in;
    hold_input(h, now, &in);
    return in;
}

Test(tracker, first_press_bridges_the_repeat_delay)
{
    struct hold h;
    cr_assert_eq(hold_init(&h, NULL), 0);
    struct player_input in = at(&h, 5);
    for (int c = 0; c < CMD_COUNT; c++)
        cr_assert_eq(in.state[c], INPUT_OFF);
    cr_assert_eq(hold_key(&h, CMD_FORWARD, HOLD_TYPED, 10.0), 0);
    in = at(&h, 10.0);
    cr_assert_eq(in.state[CMD_FORWARD], INPUT_TENTATIVE);
    cr_assert_float_eq(in.lasts[CMD_FORWARD], h.cfg.bridge, 1e-12);
    cr_assert_eq(in.state[CMD_BACK], INPUT_OFF);
    in = at(&h, 10.6);
    cr_assert_eq(in.state[CMD_FORWARD], INPUT_TENTATIVE);
    cr_assert_float_eq(in.lasts[CMD_FORWARD], 0.1, 1e-9);
    cr_assert_eq(at(&h, 10.0 + h.cfg.bridge).state[CMD_FORWARD], INPUT_OFF);
    /* bytes sooner than repeat_min are a burst: nothing changes */
    cr_assert_eq(hold_key(&h, CMD_BACK, HOLD_TYPED, 20.0), 0);
    struct hold before = h;
    for (int i = 1; i < 20; i++)
        hold_key(&h, CMD_BACK, HOLD_TYPED, 20.0 + i * 0.001);
    cr_assert_eq(h.key[CMD_BACK].has_cand, before.key[CMD_BACK].has_cand);
    cr_assert_float_eq(at(&h, 20.1).lasts[CMD_BACK],
                       at(&before, 20.1).lasts[CMD_BACK], 0);
}

Test(tracker, two_repeats_confirm_a_hold_and_its_interval_is_measured)
{
    const double rate[] = {12, 30, 40};
    for (size_t r = 0; r < N(rate); r++) {
        struct hold h;
        cr_assert_eq(hold_init(&h, NULL), 0);
        const double i = 1 / rate[r];
        hold_key(&h, CMD_TURN_LEFT, HOLD_TYPED, 1.0);
        /* the first repeat is only a candidate: a second tap would look
         * the same */
        hold_key(&h, CMD_TURN_LEFT, HOLD_TYPED, 1.5);
        cr_assert_eq(at(&h, 1.5).state[CMD_TURN_LEFT], INPUT_TENTATIVE);
        hold_key(&h, CMD_TURN_LEFT, HOLD_TYPED, 1.5 + i);
        cr_assert_eq(at(&h, 1.5 + i).state[CMD_TURN_LEFT], INPUT_HELD);
        double t = 1.5 + i;
        for (int k = 0; k < 40; k++)
            hold_key(&h, CMD_TURN_LEFT, HOLD_TYPED, t += i);
        cr_assert_float_eq(h.gap, i, i * 0.01, "%g/s: gap %g", rate[r],
                           h.gap);
        double tail = fmin(fmax(2 * i, 0.1), 0.25);
        struct player_input in = at(&h, t);
        cr_assert_eq(in.state[CMD_TURN_LEFT], INPUT_HELD);
        cr_assert_float_eq(in.lasts[CMD_TURN_LEFT], tail, 0.01 * tail);
        /* the hold runs out a tail after the last repeat */
        cr_assert_eq(at(&h, t + tail * 0.99).state[CMD_TURN_LEFT],
                     INPUT_HELD);
        cr_assert_eq(at(&h, t + tail * 1.01).state[CMD_TURN_LEFT], INPUT_OFF);
        /* a late repeat, just after, carries on; much later starts over */
        struct hold late = h;
        hold_key(&late, CMD_TURN_LEFT, HOLD_TYPED, t + tail + 0.05);
        cr_assert_eq(at(&late, t + tail + 0.05).state[CMD_TURN_LEFT],
                     INPUT_HELD);
        hold_key(&h, CMD_TURN_LEFT, HOLD_TYPED, t + 1);
        cr_assert_eq(at(&h, t + 1).state[CMD_TURN_LEFT], INPUT_TENTATIVE);
    }
}

Test(tracker, a_burst_neither_measures_nor_extends)
{
    struct hold h, clean;
    cr_assert_eq(hold_init(&h, NULL), 0);
    double t = 2.0;
    hold_key(&h, CMD_FORWARD, HOLD_TYPED, t);
    t += 0.3;
    for (int k = 0; k < 20; k++)
        hold_key(&h, CMD_FORWARD, HOLD_TYPED, t += 1.0 / 30);
    clean = h;
    cr_assert_eq(at(&h, t).state[CMD_FORWARD], INPUT_HELD);
    /* 20 bytes within a few ms after the last repeat */
    for (int k = 1; k <= 20; k++)
        hold_key(&h, CMD_FORWARD, HOLD_TYPED, t + k * 0.0005);
    cr_assert_eq(h.gap, clean.gap, "a burst changed the interval");
    cr_assert_eq(h.key[CMD_FORWARD].last, clean.key[CMD_FORWARD].last,
                 "a burst extended the hold");
    /* a burst of a whole read (one time) right at the start: no interval,
     * no hold, a tap */
    cr_assert_eq(hold_init(&h, NULL), 0);
    for (int k = 0; k < 20; k++)
        hold_key(&h, CMD_FORWARD, HOLD_TYPED, 7.0);
    cr_assert_eq(h.gap, h.cfg.gap_max);
    cr_assert_eq(at(&h, 7.0).state[CMD_FORWARD], INPUT_TENTATIVE);
    cr_assert_eq(at(&h, 7.0 + h.cfg.bridge).state[CMD_FORWARD], INPUT_OFF);
}

Test(tracker, kitty_press_repeat_release)
{
    struct hold h;
    cr_assert_eq(hold_init(&h, NULL), 0);
    hold_key(&h, CMD_FORWARD, HOLD_PRESS, 1.0);
    hold_key(&h, CMD_TURN_RIGHT, HOLD_PRESS, 1.2);
    struct player_input in = at(&h, 100.0);
    cr_assert_eq(in.state[CMD_FORWARD], INPUT_HELD, "held until released");
    cr_assert_eq(in.state[CMD_TURN_RIGHT], INPUT_HELD, "and both at once");
    cr_assert(isinf(in.lasts[CMD_FORWARD]));
    hold_key(&h, CMD_FORWARD, HOLD_REPEAT, 100.0);
    hold_key(&h, CMD_FORWARD, HOLD_TYPED, 100.1); /* ignored while down */
    hold_key(&h, CMD_FORWARD, HOLD_RELEASE, 100.2);
    in = at(&h, 100.2);
    cr_assert_eq(in.state[CMD_FORWARD], INPUT_OFF);
    cr_assert_eq(in.state[CMD_TURN_RIGHT], INPUT_HELD);
    /* a repeat without its press (missed) still means down */
    hold_key(&h, CMD_BACK, HOLD_REPEAT, 101.0);
    cr_assert_eq(at(&h, 101.0).state[CMD_BACK], INPUT_HELD);
    /* after a release, a byte starts afresh: nothing to resume */
    hold_key(&h, CMD_FORWARD, HOLD_TYPED, 100.25);
    cr_assert_eq(at(&h, 101.0).state[CMD_FORWARD], INPUT_TENTATIVE);
}

Test(tracker, bad_calls_and_configs)
{
    struct hold h;
    cr_assert_eq(hold_init(&h, NULL), 0);
    struct hold before = h;
    cr_assert_eq(hold_key(&h, CMD_COUNT, HOLD_TYPED, 1), -1);
    cr_assert_eq(hold_key(&h, (enum cmd)-1, HOLD_TYPED, 1), -1);
    cr_assert_eq(hold_key(&h, CMD_BACK, (enum hold_event)9, 1), -1);
    cr_assert_eq(hold_key(&h, CMD_BACK, HOLD_TYPED, NAN), -1);
    cr_assert_eq(hold_key(&h, CMD_BACK, HOLD_TYPED, INFINITY), -1);
    cr_assert_eq(hold_key(NULL, CMD_BACK, HOLD_TYPED, 1), -1);
    cr_assert_eq(memcmp(&h, &before, sizeof h), 0);
    /* time never goes back: an earlier event counts as at the latest */
    hold_key(&h, CMD_BACK, HOLD_TYPED, 10);
    hold_key(&h, CMD_FORWARD, HOLD_TYPED, 3);
    cr_assert_eq(h.key[CMD_FORWARD].first, 10);
    cr_assert_eq(at(&h, 2).state[CMD_FORWARD], INPUT_TENTATIVE);

    struct hold_config good, c;
    hold_config_default(&good);
#define BAD(field, value)                                                     \
    do {                                                                      \
        c = good;                                                             \
        c.field = value;                                                      \
        cr_assert_eq(hold_init(&h, &c), -1, #field " = " #value);             \
    } while (0)
    BAD(bridge, NAN);
    BAD(bridge, 0.1); /* below repeat_min */
    BAD(repeat_min, -1);
    BAD(gap_min, 0);
    BAD(gap_max, 0.01); /* below gap_min */
    BAD(tail, 0);
    BAD(tail_min, 0);
    BAD(tail_max, 0.05); /* below tail_min */
    BAD(resume, -0.1);
    BAD(resume, INFINITY);
#undef BAD
    cr_assert_eq(hold_init(&h, &good), 0);
    cr_assert_eq(hold_init(NULL, &good), -1);
}

/* --- the tracker and the world, tick by tick ------------------------------- */

Test(model, equal_holds_go_equally_far)
{
    /* W held 3 s and 2 s, on six terminals and with releases, from four
     * start phases: within 10% (lowest over highest >= 0.9). */
    double r3 = spread(NULL, CMD_FORWARD, 3.0, true);
    double r2 = spread(NULL, CMD_FORWARD, 2.0, false);
    fprintf(stderr, "hold: W 3 s low/high %.3f, 2 s %.3f\n", r3, r2);
    cr_assert_geq(r3, 0.9);
    cr_assert_geq(r2, 0.9);
    /* strafing and turning too */
    double s3 = spread(NULL, CMD_STRAFE_LEFT, 3.0, false);
    double t3 = spread(NULL, CMD_TURN_RIGHT, 3.0, false);
    fprintf(stderr, "hold: strafe 3 s %.3f, turn 3 s %.3f\n", s3, t3);
    cr_assert_geq(s3, 0.9);
    cr_assert_geq(t3, 0.9);
    /* and at other tick rates */
    const int hz[] = {10, 20, 25, 60, 120};
    for (size_t k = 0; k < N(hz); k++) {
        struct world_config wc;
        world_config_default(&wc);
        wc.tick_hz = hz[k];
        double r = spread(&wc, CMD_FORWARD, 3.0, false);
        cr_assert_geq(r, 0.9, "%d Hz: %.3f", hz[k], r);
    }
}

Test(model, the_speed_is_the_configured_one)
{
    /* a long hold on any terminal covers walk_speed per second (the
     * excess being the hold's end: a tail and a ramp, under 0.5 s) */
    struct world_config wc;
    world_config_default(&wc);
    for (size_t i = 0; i < N(delays); i++)
        for (size_t j = 0; j < N(rates); j++) {
            double d = typed(&wc, CMD_FORWARD, 0.01, 10, delays[i],
                             rates[j]).dx;
            cr_assert_geq(d, wc.walk_speed * 10, "%.2f", d);
            cr_assert_leq(d, wc.walk_speed * 10.5, "%.2f", d);
        }
}

Test(model, taps_are_equal_and_short)
{
    struct world_config wc;
    world_config_default(&wc);
    const double tap = typed(&wc, CMD_FORWARD, 0.01, 0.05, 0.5, 30).dx;
    fprintf(stderr, "hold: a tap of W moves %.3f units\n", tap);
    cr_assert_gt(tap, 0);
    cr_assert_leq(tap, wc.walk_speed * (wc.nudge + 2.0 / wc.tick_hz));
    for (int k = 0; k < 40; k++) {
        double t0 = 0.5 + k * 0.0071; /* every phase between two ticks */
        cr_assert_eq(typed(&wc, CMD_FORWARD, t0, 0.05, 0.5, 30).dx, tap,
                     "a tap at %g", t0);
        /* with releases: down and up within the nudge, the same tap */
        double up = 0.005 + k * (wc.nudge - 0.01) / 40;
        cr_assert_eq(kitty(&wc, CMD_FORWARD, t0, up).dx, tap,
                     "a kitty tap of %g s", up);
        /* a tap turns exactly turn_tap */
        cr_assert_eq(typed(&wc, CMD_TURN_LEFT, t0, 0.05, 0.5, 30).turned,
                     -wc.turn_tap);
        cr_assert_eq(kitty(&wc, CMD_TURN_RIGHT, t0, up).turned, wc.turn_tap);
    }
    /* the same at other tick rates: one tap value per rate */
    const int hz[] = {10, 25, 60, 120};
    for (size_t k = 0; k < N(hz); k++) {
        wc.tick_hz = hz[k];
        double t = typed(&wc, CMD_FORWARD, 0.01, 0.05, 0.5, 30).dx;
        cr_assert_eq(typed(&wc, CMD_FORWARD, 0.0234, 0.05, 0.5, 30).dx, t);
        cr_assert_leq(t, wc.walk_speed * (wc.nudge + 2.0 / wc.tick_hz));
        cr_assert_eq(typed(&wc, CMD_TURN_RIGHT, 0.01, 0.05, 0.5, 30).turned,
                     wc.turn_tap, "%d Hz", hz[k]);
    }
}

Test(model, bursts_are_capped)
{
    struct world_config wc;
    world_config_default(&wc);
    static struct holdsim_event ev[MAX_EV];
    const double tap = typed(&wc, CMD_FORWARD, 0.01, 0.05, 0.5, 30).dx;
    /* 20 bytes in one read, or within a few ms: what a hold of that
     * long moves (a tap), no more */
    const double spacing[] = {0, 0.0001, 0.001, 0.005};
    for (size_t k = 0; k < N(spacing); k++) {
        int n = 0;
        holdsim_burst(ev, &n, MAX_EV, CMD_FORWARD, 0.02, 20, spacing[k]);
        double d = run(&wc, ev, n).dx;
        cr_assert_eq(d, tap, "burst %g s apart: %.4f", spacing[k], d);
        n = 0;
        holdsim_burst(ev, &n, MAX_EV, CMD_TURN_RIGHT, 0.02, 20, spacing[k]);
        cr_assert_eq(run(&wc, ev, n).turned, wc.turn_tap);
    }
    /* a burst of 20 during a hold changes nothing: not the distance, not
     * when it stops, and not the next hold's tail */
    for (size_t i = 0; i < N(delays); i++)
        for (size_t j = 0; j < N(rates); j++) {
            int n = 0;
            holdsim_typed(ev, &n, MAX_EV, CMD_FORWARD, 0.01, 2.0, delays[i],
                          rates[j]);
            holdsim_typed(ev, &n, MAX_EV, CMD_FORWARD, 4.01, 2.0, delays[i],
                          rates[j]);
            int plain = n;
            struct holdsim_event copy[MAX_EV];
            memcpy(copy, ev, sizeof ev[0] * (size_t)n);
            struct holdsim_out a = run(&wc, copy, plain);
            /* bursts right after a repeat, where no repeat would be */
            double t1 = 0.01 + delays[i] + 10 / rates[j] + 0.0005;
            holdsim_burst(ev, &n, MAX_EV, CMD_FORWARD, t1, 20, 0.0001);
            holdsim_burst(ev, &n, MAX_EV, CMD_FORWARD, t1 + 0.5, 20, 0);
            struct holdsim_out b = run(&wc, ev, n);
            cr_assert_eq(b.dx, a.dx, "%.0f ms %.0f/s: %.4f with bursts, "
                         "%.4f without", delays[i] * 1000, rates[j], b.dx,
                         a.dx);
            cr_assert_eq(b.moving, a.moving);
        }
}

/* The length of the path walked, tick by tick. */
struct path {
    bool started;
    double x, y, len;
};

static void path_tick(void *ctx, const struct player *p, int turned)
{
    (void)turned;
    struct path *a = ctx;
    if (a->started)
        a->len += hypot(p->x - a->x, p->y - a->y);
    a->started = true;
    a->x = p->x;
    a->y = p->y;
}

Test(model, releases_let_walking_and_turning_go_together)
{
    struct world_config wc;
    world_config_default(&wc);
    static struct holdsim_event ev[MAX_EV];
    int n = 0;
    holdsim_kitty(ev, &n, MAX_EV, CMD_FORWARD, 0.01, 2.0, 0.5, 30);
    holdsim_kitty(ev, &n, MAX_EV, CMD_TURN_RIGHT, 0.01, 2.0, 0.5, 30);
    holdsim_sort(ev, n);
    struct path path = {0};
    struct holdsim both_sim = {.tick = path_tick, .ctx = &path};
    struct holdsim_out both;
    cr_assert_eq(holdsim_run(&both_sim, ev, n, &both), 0);
    double walked = path.len;
    double alone = kitty(&wc, CMD_FORWARD, 0.01, 2.0).dx;
    long turned = kitty(&wc, CMD_TURN_RIGHT, 0.01, 2.0).turned;
    /* it walked a circle's arc as long as the walk alone (the first tick,
     * before the path starts, aside), and turned as far as the turn alone */
    cr_assert_float_eq(walked / alone, 1, 0.02, "walked %.3f / %.3f",
                       walked, alone);
    cr_assert_eq(both.turned, turned);
    /* a release stops it within the ramp down (and a tick of rounding) */
    struct holdsim_out o;
    long stop_ticks = 0;
    n = 0;
    holdsim_kitty(ev, &n, MAX_EV, CMD_FORWARD, 0.01, 1.0, 0.5, 30);
    struct holdsim sim = {.seconds = 3.0};
    cr_assert_eq(holdsim_run(&sim, ev, n, &o), 0);
    stop_ticks = o.moving;
    cr_assert_leq(stop_ticks / 30.0, 1.0 + wc.ramp_down + 2.0 / 30,
                  "moving %ld ticks", stop_ticks);
}

/* A random script: every command, typed holds of every kind, taps, bursts
 * and kitty holds, overlapping. */
static int random_script(struct holdsim_event *ev, uint64_t seed)
{
    uint64_t s = seed;
    int n = 0;
    double t = 0.01;
    for (int k = 0; k < 40; k++) {
        enum cmd c = (enum cmd)(rng_splitmix64(&s) % CMD_COUNT);
        double hold = (double)(rng_splitmix64(&s) % 3000) / 1000;
        switch (rng_splitmix64(&s) % 4) {
        case 0:
            holdsim_typed(ev, &n, MAX_EV, c, t, hold,
                          delays[rng_splitmix64(&s) % 2],
                          rates[rng_splitmix64(&s) % 3]);
            break;
        case 1:
            holdsim_kitty(ev, &n, MAX_EV, c, t, hold, 0.4, 25);
            break;
        case 2:
            holdsim_burst(ev, &n, MAX_EV, c, t, 20, 0.001);
            break;
        default:
            holdsim_typed(ev, &n, MAX_EV, c, t, 0.01, 0.5, 30);
            break;
        }
        t += (double)(rng_splitmix64(&s) % 1500) / 1000;
    }
    holdsim_sort(ev, n);
    return n;
}

Test(model, deterministic)
{
    static struct holdsim_event ev[MAX_EV];
    for (uint64_t seed = 1; seed <= 4; seed++) {
        int n = random_script(ev, seed);
        struct holdsim sim = {0};
        struct holdsim_out a, b;
        cr_assert_eq(holdsim_run(&sim, ev, n, &a), 0);
        cr_assert_eq(holdsim_run(&sim, ev, n, &b), 0);
        cr_assert_eq(memcmp(&a.end, &b.end, sizeof a.end), 0,
                     "seed %llu: two runs differ", (unsigned long long)seed);
        cr_assert(a.dx != 0 || a.dy != 0, "nothing moved");
        /* the tracker alone, too */
        struct hold h1, h2;
        hold_init(&h1, NULL);
        hold_init(&h2, NULL);
        for (int i = 0; i < n; i++) {
            hold_key(&h1, ev[i].c, ev[i].e, ev[i].t);
            hold_key(&h2, ev[i].c, ev[i].e, ev[i].t);
        }
        cr_assert_eq(memcmp(&h1, &h2, sizeof h1), 0);
        /* leases: giving the world the tracker's state before every tick
         * moves it (almost) the same as giving it after events only */
        sim.every_tick = true;
        struct holdsim_out c;
        cr_assert_eq(holdsim_run(&sim, ev, n, &c), 0);
        cr_assert_float_eq(hypot(c.dx - a.dx, c.dy - a.dy), 0, 0.5,
                           "seed %llu", (unsigned long long)seed);
    }
}

/*
 * hold.c - `w3d-bench hold`: how far held keys move a player, simulated.
 *
 * Not a timing: every figure is a distance or an angle from scripted key
 * timings run through the key tracker and the world tick by tick
 * (tests/lib/holdsim), so it is the same on every machine.  It prints the
 * tables of docs/world.md "Held keys":
 *
 *   1. candidate profiles (what a press does while nobody can tell a tap
 *      from a hold): a 3 s hold of W on six terminals (repeat delay 250 or
 *      600 ms, 12, 30 or 40 repeats a second) and with kitty releases, the
 *      lowest over the highest, and what a tap moves;
 *   2. the chosen profile: the distance of each combination for holds of
 *      1, 2 and 3 s, taps and bursts, turning;
 *   3. the chosen profile at other tick rates.
 *
 * With --csv, every run of the three tables as one row.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "../tests/lib/holdsim.h"
#include "bench.h"
#include "w3d/angle.h"

enum {
    MAX_EVENTS = 512,
    NDELAY = 2,
    NRATE = 3,
    NCOMBO = NDELAY * NRATE
};

static const double delays[NDELAY] = {0.25, 0.6}; /* seconds */
static const double rates[NRATE] = {12, 30, 40};  /* repeats per second */
static const double start = 0.01; /* first press, seconds: between ticks */
static const double kitty_delay = 0.5, kitty_rate = 30;

struct candidate {
    const char *name;
    double creep, catch_up;
};

static const struct candidate candidates[] = {
    {"nudge, then wait for the repeats", 0, 0},
    {"nudge, creep at 0.25", 0.25, 0},
    {"nudge, creep at 0.5", 0.5, 0},
    {"nudge, creep at 0.25, catch up 0.5", 0.25, 0.5},
    {"nudge, wait, catch up 0.5 (chosen)", 0, 0.5},
    {"nudge, wait, catch up 1.0", 0, 1.0},
};

static FILE *csv;

/* Distance walked (or angle turned, in degrees) by one script. */
static double run(const struct world_config *wc, struct holdsim_event *ev,
                  int n, bool turn)
{
    struct holdsim sim = {.world = wc};
    struct holdsim_out out;
    holdsim_sort(ev, n);
    if (holdsim_run(&sim, ev, n, &out) < 0) {
        fprintf(stderr, "hold: a simulation failed\n");
        return NAN;
    }
    return turn ? out.turned / (double)(ANGLE_UNITS / 360) : out.dx;
}

static double typed(const struct world_config *wc, enum cmd c, double hold,
                    double delay, double rate)
{
    struct holdsim_event ev[MAX_EVENTS];
    int n = 0;
    holdsim_typed(ev, &n, MAX_EVENTS, c, start, hold, delay, rate);
    return run(wc, ev, n, c == CMD_TURN_RIGHT);
}

static double kitty(const struct world_config *wc, enum cmd c, double hold)
{
    struct holdsim_event ev[MAX_EVENTS];
    int n = 0;
    holdsim_kitty(ev, &n, MAX_EVENTS, c, start, hold, kitty_delay,
                  kitty_rate);
    return run(wc, ev, n, c == CMD_TURN_RIGHT);
}

static double burst(const struct world_config *wc, int count, double spacing)
{
    struct holdsim_event ev[MAX_EVENTS];
    int n = 0;
    holdsim_burst(ev, &n, MAX_EVENTS, CMD_FORWARD, start, count, spacing);
    return run(wc, ev, n, false);
}

/* The six typed combinations of one hold; returns min / max. */
static double combos(const struct world_config *wc, enum cmd c, double hold,
                     double d[NCOMBO])
{
    double lo = INFINITY, hi = 0;
    for (int i = 0; i < NDELAY; i++)
        for (int j = 0; j < NRATE; j++) {
            double v = typed(wc, c, hold, delays[i], rates[j]);
            d[i * NRATE + j] = v;
            lo = fmin(lo, v);
            hi = fmax(hi, v);
        }
    return lo / hi;
}

static void csv_row(const char *table, const char *what, int hz, double hold,
                    const double d[NCOMBO], double kit, double ratio)
{
    if (!csv)
        return;
    fprintf(csv, "%s,\"%s\",%d,%.2f", table, what, hz, hold);
    for (int k = 0; k < NCOMBO; k++)
        fprintf(csv, ",%.4f", d[k]);
    fprintf(csv, ",%.4f,%.4f\n", kit, ratio);
}

static void combo_header(const char *first)
{
    printf("| %s |", first);
    for (int i = 0; i < NDELAY; i++)
        for (int j = 0; j < NRATE; j++)
            printf(" %.0f ms, %.0f/s |", delays[i] * 1000, rates[j]);
    printf(" kitty | low/high of the six |\n|---|");
    for (int k = 0; k < NCOMBO + 2; k++)
        printf("---:|");
    printf("\n");
}

static void combo_row(const char *label, const double d[NCOMBO], double kit,
                      double ratio)
{
    printf("| %s |", label);
    for (int k = 0; k < NCOMBO; k++)
        printf(" %.2f |", d[k]);
    printf(" %.2f | %.3f |\n", kit, ratio);
}

static void candidates_table(void)
{
    printf("\n### 1. Candidate profiles: W held 3 s, map units "
           "(walk %.1f units/s, 30 ticks/s)\n\n", 3.0);
    combo_header("profile");
    struct world_config wc;
    world_config_default(&wc);
    for (size_t k = 0; k < sizeof candidates / sizeof candidates[0]; k++) {
        wc.creep = candidates[k].creep;
        wc.catch_up = candidates[k].catch_up;
        double d[NCOMBO];
        double ratio = combos(&wc, CMD_FORWARD, 3.0, d);
        double kit = kitty(&wc, CMD_FORWARD, 3.0);
        combo_row(candidates[k].name, d, kit, ratio);
        csv_row("candidate", candidates[k].name, wc.tick_hz, 3.0, d, kit,
                ratio);
    }
    printf("\n| profile | tap | W held 1 s: low/high |\n|---|---:|---:|\n");
    for (size_t k = 0; k < sizeof candidates / sizeof candidates[0]; k++) {
        wc.creep = candidates[k].creep;
        wc.catch_up = candidates[k].catch_up;
        double d[NCOMBO];
        printf("| %s | %.2f | %.3f |\n", candidates[k].name,
               typed(&wc, CMD_FORWARD, 0.05, 0.5, 30),
               combos(&wc, CMD_FORWARD, 1.0, d));
    }
}

static void chosen_table(void)
{
    struct world_config wc;
    world_config_default(&wc);
    printf("\n### 2. The chosen profile (30 ticks/s)\n\n");
    combo_header("W held");
    const double holds[] = {0.5, 1.0, 2.0, 3.0};
    for (size_t k = 0; k < sizeof holds / sizeof holds[0]; k++) {
        double d[NCOMBO];
        double ratio = combos(&wc, CMD_FORWARD, holds[k], d);
        double kit = kitty(&wc, CMD_FORWARD, holds[k]);
        char label[32];
        snprintf(label, sizeof label, "%.1f s", holds[k]);
        combo_row(label, d, kit, ratio);
        csv_row("walk", label, wc.tick_hz, holds[k], d, kit, ratio);
    }
    printf("\nDegrees turned, D held:\n\n");
    combo_header("D held");
    const double turns[] = {0.25, 0.75, 1.5, 3.0};
    for (size_t k = 0; k < sizeof turns / sizeof turns[0]; k++) {
        double d[NCOMBO];
        double ratio = combos(&wc, CMD_TURN_RIGHT, turns[k], d);
        double kit = kitty(&wc, CMD_TURN_RIGHT, turns[k]);
        char label[32];
        snprintf(label, sizeof label, "%.2f s", turns[k]);
        combo_row(label, d, kit, ratio);
        csv_row("turn", label, wc.tick_hz, turns[k], d, kit, ratio);
    }
    printf("\n| what | moves |\n|---|---:|\n");
    printf("| a tap of W (one byte) | %.3f units |\n",
           typed(&wc, CMD_FORWARD, 0.05, 0.5, 30));
    printf("| a tap of W with kitty (released after 50 ms) | %.3f units |\n",
           kitty(&wc, CMD_FORWARD, 0.05));
    printf("| a tap of D | %.1f degrees |\n",
           typed(&wc, CMD_TURN_RIGHT, 0.05, 0.5, 30));
    printf("| a burst of 20 W within 19 ms | %.3f units |\n",
           burst(&wc, 20, 0.001));
    printf("| a burst of 20 W in one read | %.3f units |\n",
           burst(&wc, 20, 0));
    printf("| W and W again 0.4 s later (a double tap) | %.3f units |\n",
           burst(&wc, 2, 0.4));
}

static void rates_table(void)
{
    printf("\n### 3. The chosen profile at other tick rates\n\n");
    printf("| ticks/s | tap of W, units | tap of D, degrees | W held 3 s, "
           "low/high of six | W held 3 s at 40/s after 250 ms | kitty |\n"
           "|---:|---:|---:|---:|---:|---:|\n");
    const int hzs[] = {10, 20, 25, 30, 60, 120};
    for (size_t k = 0; k < sizeof hzs / sizeof hzs[0]; k++) {
        struct world_config wc;
        world_config_default(&wc);
        wc.tick_hz = hzs[k];
        double d[NCOMBO];
        double ratio = combos(&wc, CMD_FORWARD, 3.0, d);
        double kit = kitty(&wc, CMD_FORWARD, 3.0);
        printf("| %d | %.3f | %.1f | %.3f | %.2f | %.2f |\n", hzs[k],
               typed(&wc, CMD_FORWARD, 0.05, 0.5, 30),
               typed(&wc, CMD_TURN_RIGHT, 0.05, 0.5, 30), ratio, d[2], kit);
        csv_row("tick-rate", "W 3 s", hzs[k], 3.0, d, kit, ratio);
    }
}

int bench_hold(const struct bench_args *args)
{
    csv = bench_csv_open(args);
    if (csv) {
        fprintf(csv, "table,what,tick_hz,hold_s");
        for (int i = 0; i < NDELAY; i++)
            for (int j = 0; j < NRATE; j++)
                fprintf(csv, ",d%.0f_r%.0f", delays[i] * 1000, rates[j]);
        fprintf(csv, ",kitty,low_over_high\n");
    }
    printf("## w3d-bench hold%s\n\nSimulated: scripted key timings through "
           "the tracker and the world, tick by tick (the first press at "
           "%.0f ms, between ticks).\n", args->smoke ? " (smoke)" : "",
           start * 1000);
    candidates_table();
    if (!args->smoke) {
        chosen_table();
        rates_table();
    }
    if (csv)
        fclose(csv);
    return 0;
}

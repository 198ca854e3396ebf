/*
 * bots.c - `w3d-bench bots`: what bots cost the world's tick, with no
 * client connected.
 *
 * Worlds on the built-in map with 0, 10 and 100 bots (and no human) are
 * stepped side by side, one tick of each in turn, so that a noisy
 * neighbour slows every side alike; each tick of each world is timed in
 * thread CPU time (bench_cpu()).  After a warm-up (the start's protection
 * over, everybody under way) it prints, per world, the median, 90th
 * percentile and largest time of one world_step(), the median as a share
 * of a tick, its ratio to the world without bots, and the shots and hits
 * of the run (so that the bots are seen to play).
 */
#include <stdio.h>
#include <stdlib.h>

#include "bench.h"
#include "w3d/game.h"
#include "w3d/map.h"
#include "w3d/world.h"

enum {
    SIDES = 3,
    CAPACITY = 128,       /* world slots: room for the 100 bots */
    WARMUP_SECONDS = 3,
    RUN_SECONDS = 60,     /* ticks timed: this many seconds of the game */
    SMOKE_SECONDS = 2
};

static const int bots[SIDES] = {0, 10, 100};

int bench_bots(const struct bench_args *args)
{
    struct map m = {0};
    char err[MAP_ERR_MAX];
    if (map_load_default(&m, err, sizeof err) < 0) {
        fprintf(stderr, "w3d-bench bots: %s\n", err);
        return 1;
    }
    struct world w[SIDES];
    int ok = 0;
    for (; ok < SIDES; ok++) {
        struct world_config c;
        world_config_default(&c);
        c.capacity = CAPACITY;
        c.seed = 1;
        c.game.bots = bots[ok];
        if (world_init(&w[ok], &m, &c) < 0)
            break;
    }
    int status = 1;
    int hz = w[0].cfg.tick_hz;
    int ticks = (args->smoke ? SMOKE_SECONDS : RUN_SECONDS) * hz;
    double *us = malloc(sizeof *us * (size_t)ticks * SIDES);
    if (ok < SIDES || !us) {
        fprintf(stderr, "w3d-bench bots: out of memory\n");
        goto out;
    }
    for (int t = 0; t < WARMUP_SECONDS * hz; t++)
        for (int k = 0; k < SIDES; k++)
            world_step(&w[k]);
    uint64_t seq[SIDES];
    long hits[SIDES] = {0}, shots0[SIDES] = {0}, shots[SIDES] = {0};
    for (int k = 0; k < SIDES; k++) {
        seq[k] = w[k].game.nevents;
        for (int i = 0; i < CAPACITY; i++)
            shots0[k] += w[k].game.players[i].shots;
    }
    for (int t = 0; t < ticks; t++)
        for (int k = 0; k < SIDES; k++) {
            double t0 = bench_cpu();
            world_step(&w[k]);
            us[k * ticks + t] = (bench_cpu() - t0) * 1e6;
            struct game_event ev;
            while (game_event_next(&w[k], &seq[k], &ev))
                hits[k] += ev.kind == GAME_EV_HIT;
        }

    printf("## What bots cost a tick (`w3d-bench bots`)\n\n");
    bench_machine(stdout);
    printf("\nThe built-in map, no client, %d ticks (%d s at %d Hz) after "
           "%d s of warm-up, the worlds stepped in turn; one world_step() "
           "in thread CPU time.\n\n",
           ticks, ticks / hz, hz, WARMUP_SECONDS);
    printf("| bots | median us | 90%% us | max us | median, %% of a tick | "
           "ratio to 0 bots | shots | hits |\n");
    printf("|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    double base = 0;
    for (int k = 0; k < SIDES; k++) {
        double *v = us + k * ticks;
        bench_sort(v, (size_t)ticks);
        double med = v[ticks / 2];
        if (k == 0)
            base = med;
        for (int i = 0; i < CAPACITY; i++)
            shots[k] += w[k].game.players[i].shots;
        printf("| %d | %.2f | %.2f | %.1f | %.3f | %.1f | %ld | %ld |\n",
               bots[k], med, v[ticks * 9 / 10], v[ticks - 1],
               med / (1e6 / hz) * 100, base > 0 ? med / base : 0,
               shots[k] - shots0[k], hits[k]);
    }
    printf("\n");
    status = 0;
out:
    free(us);
    for (int k = 0; k < ok; k++)
        world_free(&w[k]);
    map_free(&m);
    return status;
}

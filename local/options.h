/*
 * options.h - the local program's settings and the command line that sets
 * them (w3d --help lists them).
 */
#ifndef W3D_OPTIONS_H
#define W3D_OPTIONS_H

#include <stdbool.h>
#include <stdint.h>

#include "w3d/game.h"
#include "w3d/look.h"

struct options {
    const char *map_path; /* NULL = the built-in map */
    enum look look_max;   /* the best look; the terminal may show less */
    double fov_deg;       /* field of view, degrees */
    int tick_hz;          /* simulation ticks (and most frames) per second */
    uint64_t seed;        /* world seed (spawn tie-breaks, headings) */
    bool seed_set;        /* --seed given; else the program picks one */
    int bots;             /* computer players */
    double round_time;    /* seconds a round lasts; 0 = no end */
};

/* The defaults: built-in map, truecolor at most, 60 degrees, 30 Hz. */
void options_default(struct options *o);

/*
 * Parse the command line into *o (which holds the defaults).  Returns 0 to
 * play, 1 when -h, --help or --version was printed (exit 0), or -1 after
 * printing a message for a bad flag to stderr (exit 2).
 */
int options_parse(struct options *o, int argc, char **argv);

#endif

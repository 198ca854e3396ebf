/*
 * options.c - defaults and command-line flags of w3d, the local program.
 *
 * The flags the game itself has are those of w3d-server, with the same
 * names, ranges and messages (server/config.c): a player who knows one
 * knows the other.  The network's flags have no meaning here.
 */
#include "options.h"

#include <errno.h>
#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>

#include "w3d/version.h"

enum {
    DEFAULT_TICK_HZ = 30,
    /* Below 10 ticks a second, one tick of walking at the world's speeds
     * would be longer than its collision rules allow (docs/world.md
     * "Configuration"); the server has the same bounds. */
    TICK_HZ_MIN = 10,
    TICK_HZ_MAX = 1000
};

static const double default_fov = 60.0; /* degrees */

void options_default(struct options *o)
{
    *o = (struct options){
        .map_path = NULL,
        .look_max = LOOK_TRUECOLOR,
        .fov_deg = default_fov,
        .tick_hz = DEFAULT_TICK_HZ,
        .seed = 0,
        .seed_set = false,
    };
    struct game_config g;
    game_config_default(&g);
    o->round_time = g.round_time;
}

static const char usage[] =
    "usage: w3d [options]\n"
    "\n"
    "Play the w3d raycaster in this terminal: the same world, keys and\n"
    "screen as a telnet player of w3d-server gets, for one player.\n"
    "\n"
    "  --map FILE     map file (default: the built-in map)\n"
    "  --look NAME    the best look: seed, ansi16, 256 or truecolor; you\n"
    "                 get the best your terminal shows up to it, from TERM,\n"
    "                 COLORTERM and the locale (truecolor)\n"
    "  --fov DEG      field of view, between 0 and 180 (60)\n"
    "  --tick-hz N    simulation ticks per second, 10..1000 (30)\n"
    "  --seed N       world seed (default: from the clock)\n"
    "  --bots N       computer players to play against, 0..1000 (0)\n"
    "  --round S      seconds a round lasts, 10..1000000, or 0 (300)\n"
    "  -h, --help     this text\n"
    "  --version      the version\n"
    "\n"
    "Keys: W/S or Up/Down walk, A/D or Left/Right turn, ',' '.' strafe,\n"
    "F or Space fire, E door, Tab scores, ? help, C next look, R redraw,\n"
    "Ctrl-Z suspend (fg resumes), Q or Ctrl-C quit.\n"
    "Standard input and output must be a terminal.  Exit status 2: bad flag,\n"
    "bad map, or not a terminal.\n";

static int bad(const char *flag, const char *arg, const char *why)
{
    fprintf(stderr, "w3d: %s '%s': %s\n(try --help)\n", flag, arg, why);
    return -1;
}

int options_parse(struct options *o, int argc, char **argv)
{
    enum {
        OPT_MAP = 256, OPT_LOOK, OPT_FOV, OPT_TICK, OPT_SEED, OPT_BOTS,
        OPT_ROUND, OPT_HELP, OPT_VERSION
    };
    static const struct option longopts[] = {
        {"map", required_argument, 0, OPT_MAP},
        {"look", required_argument, 0, OPT_LOOK},
        {"fov", required_argument, 0, OPT_FOV},
        {"tick-hz", required_argument, 0, OPT_TICK},
        {"seed", required_argument, 0, OPT_SEED},
        {"bots", required_argument, 0, OPT_BOTS},
        {"round", required_argument, 0, OPT_ROUND},
        {"help", no_argument, 0, OPT_HELP},
        {"version", no_argument, 0, OPT_VERSION},
        {0, 0, 0, 0},
    };
    int opt, idx;
    char *end;

    opterr = 0;
    optind = 1;
    while ((opt = getopt_long(argc, argv, ":h", longopts, &idx)) != -1) {
        const char *flag = argv[optind - 1];
        switch (opt) {
        case OPT_MAP: o->map_path = optarg; break;
        case OPT_LOOK:
            if (!look_from_name(optarg, &o->look_max))
                return bad("--look", optarg,
                           "want seed, ansi16, 256 or truecolor");
            break;
        case OPT_FOV: {
            /* any number strtod() reads (as the server): a finite one
             * strictly between 0 and 180 */
            double d = strtod(optarg, &end);
            if (end == optarg || *end || !(d > 0 && d < 180))
                return bad("--fov", optarg, "want degrees between 0 and 180");
            o->fov_deg = d;
            break;
        }
        case OPT_TICK: {
            errno = 0;
            long v = strtol(optarg, &end, 10);
            if (end == optarg || *end || errno || v < TICK_HZ_MIN ||
                v > TICK_HZ_MAX)
                return bad("--tick-hz", optarg, "want 10..1000");
            o->tick_hz = (int)v;
            break;
        }
        case OPT_SEED: {
            errno = 0;
            unsigned long long s = strtoull(optarg, &end, 10);
            if (end == optarg || *end || errno || optarg[0] == '-')
                return bad("--seed", optarg, "want a whole number >= 0");
            o->seed = s;
            o->seed_set = true;
            break;
        }
        case OPT_BOTS: {
            errno = 0;
            long v = strtol(optarg, &end, 10);
            if (end == optarg || *end || errno || v < 0 || v > GAME_BOTS_MAX)
                return bad("--bots", optarg, "want a number from 0 to 1000");
            o->bots = (int)v;
            break;
        }
        case OPT_ROUND: {
            double d = strtod(optarg, &end);
            if (end == optarg || *end || !(d == 0 || (d >= 10 && d <= 1e6)))
                return bad("--round", optarg,
                           "want seconds from 10 to 1000000, or 0 (no end)");
            o->round_time = d;
            break;
        }
        case 'h':
        case OPT_HELP: fputs(usage, stdout); return 1;
        case OPT_VERSION: puts("w3d " W3D_VERSION); return 1;
        case ':': return bad(flag, "", "needs a value");
        default: return bad("unknown flag", flag, "not an option");
        }
    }
    if (optind < argc)
        return bad("unexpected argument", argv[optind], "flags only");
    return 0;
}

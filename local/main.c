/*
 * main.c - w3d: flags, the map, a terminal, then the game (local.c).
 */
#include <stdio.h>
#include <time.h>
#include <unistd.h>

#include "local.h"
#include "options.h"
#include "w3d/map.h"

int main(int argc, char **argv)
{
    struct options opt;
    options_default(&opt);
    int r = options_parse(&opt, argc, argv);
    if (r != 0)
        return r > 0 ? LOCAL_EXIT_OK : LOCAL_EXIT_USAGE;

    struct map m;
    char err[MAP_ERR_MAX];
    if ((opt.map_path ? map_load(&m, opt.map_path, err, sizeof err)
                      : map_load_default(&m, err, sizeof err)) < 0) {
        fprintf(stderr, "w3d: %s\n", err);
        return LOCAL_EXIT_USAGE;
    }
    if (!isatty(STDIN_FILENO) || !isatty(STDOUT_FILENO)) {
        fprintf(stderr, "w3d: standard %s is not a terminal: w3d plays in "
                "the terminal it is started from (for players over the "
                "network, run w3d-server)\n",
                isatty(STDIN_FILENO) ? "output" : "input");
        map_free(&m);
        return LOCAL_EXIT_USAGE;
    }
    if (!opt.seed_set)
        opt.seed = (uint64_t)time(NULL) ^ ((uint64_t)getpid() << 32);

    r = local_run(&opt, &m);
    map_free(&m);
    return r;
}

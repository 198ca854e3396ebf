/*
 * main.c - w3d-bench: run one part of the benchmarks of docs/benchmarks.md.
 *
 *     w3d-bench rays  [--smoke] [--reps N] [--csv FILE]
 *     w3d-bench frame [--smoke] [--reps N] [--csv FILE]
 *     w3d-bench wire  [--smoke] [--reps N] [--csv FILE]
 *     w3d-bench hold  [--smoke] [--csv FILE]
 *     w3d-bench dda   [--smoke] [--reps N] [--csv FILE]
 *     w3d-bench encode [--smoke] [--reps N]
 *     w3d-bench bots  [--smoke]
 *     w3d-bench hud   [--smoke] [--reps N]
 *     w3d-bench threads [--smoke] [--reps N] [--csv FILE]
 *     w3d-bench -h | --help | --version
 *
 * Each part prints the machine and its tables to stdout (Markdown) and, with
 * --csv, writes its figures for the plots.  --smoke runs tiny sizes: it
 * checks that a part still works (every verification included), not how
 * fast it is.  The exit status is 0, 1 if a verification failed, 2 for bad
 * arguments.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench.h"
#include "w3d/version.h"

static const char usage[] =
    "usage: w3d-bench rays|frame|wire|hold|dda|encode|bots|hud|threads [--smoke]\n"
    "                 [--reps N] [--csv FILE]\n"
    "       w3d-bench -h | --help | --version\n"
    "  rays   run time against error of the ray casters (march, march +\n"
    "         bisection, float DDA, double DDA) vs an exact reference\n"
    "  frame  render time per frame, split into rays, fill, sprites, HUD\n"
    "  wire   bytes on the wire for scripted play: diff vs full redraws,\n"
    "         every stream checked in libvterm\n"
    "  hold   how far held keys move a player on different terminals\n"
    "         (simulated, not timed: docs/world.md)\n"
    "  dda    the exact DDA with and without its step filter, side by\n"
    "         side on the same rays (answers compared bit for bit)\n"
    "  encode the encoder's change scan against its previous version,\n"
    "         side by side on scripted frames (bytes compared)\n"
    "  bots   world_step() with 0, 10 and 100 bots on the built-in map, no\n"
    "         client, side by side: median us per tick and the ratio\n"
    "  hud    the stats line's text by fmt.h against snprintf(), side by\n"
    "         side (texts compared), and the whole HUD\n"
    "  threads one tick's frames (render + encode, no sockets) on 1 and 2\n"
    "         frame workers, side by side (frames compared)\n"
    "  --smoke     tiny sizes, a few seconds: does it still run?\n"
    "  --reps N    timed repetitions, 1..64 (default per part)\n"
    "  --csv FILE  write the figures as CSV\n"
    "  -h, --help  this text\n"
    "  --version   the version\n";

/* True for -h and --help. */
static bool is_help(const char *a)
{
    return strcmp(a, "-h") == 0 || strcmp(a, "--help") == 0;
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        fputs(usage, stderr);
        return 2;
    }
    /* Help and version win wherever they are, as with the other programs. */
    for (int i = 1; i < argc; i++) {
        if (is_help(argv[i])) {
            fputs(usage, stdout);
            return 0;
        }
        if (strcmp(argv[i], "--version") == 0) {
            puts("w3d-bench " W3D_VERSION);
            return 0;
        }
    }
    struct bench_args args = {0};
    for (int i = 2; i < argc; i++) {
        if (strcmp(argv[i], "--smoke") == 0) {
            args.smoke = true;
        } else if (strcmp(argv[i], "--reps") == 0 && i + 1 < argc) {
            char *end;
            long v = strtol(argv[++i], &end, 10);
            if (*end || v < 1 || v > BENCH_REPS_MAX) {
                fprintf(stderr, "w3d-bench: --reps wants 1..%d\n",
                        BENCH_REPS_MAX);
                return 2;
            }
            args.reps = (int)v;
        } else if (strcmp(argv[i], "--csv") == 0 && i + 1 < argc) {
            args.csv = argv[++i];
        } else {
            fprintf(stderr, "w3d-bench: unknown argument '%s'\n%s", argv[i],
                    usage);
            return 2;
        }
    }
    if (strcmp(argv[1], "rays") == 0)
        return bench_rays(&args);
    if (strcmp(argv[1], "frame") == 0)
        return bench_frame(&args);
    if (strcmp(argv[1], "wire") == 0)
        return bench_wire(&args);
    if (strcmp(argv[1], "hold") == 0)
        return bench_hold(&args);
    if (strcmp(argv[1], "dda") == 0)
        return bench_dda(&args);
    if (strcmp(argv[1], "encode") == 0)
        return bench_encode(&args);
    if (strcmp(argv[1], "bots") == 0)
        return bench_bots(&args);
    if (strcmp(argv[1], "hud") == 0)
        return bench_hud(&args);
    if (strcmp(argv[1], "threads") == 0)
        return bench_threads(&args);
    fprintf(stderr, "w3d-bench: unknown part '%s'\n%s", argv[1], usage);
    return 2;
}

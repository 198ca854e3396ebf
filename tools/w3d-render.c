/*
 * w3d-render - render one frame of a map for one pose, to stdout.
 *
 * A small window into the engine: what a player standing at X,Y facing DEG
 * would see, as plain text, or (--rays) the ray behind every column.  It is
 * how golden frames are made and how a person checks the engine by eye.
 */
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "w3d/angle.h"
#include "w3d/door.h"
#include "w3d/frame.h"
#include "w3d/map.h"
#include "w3d/render.h"
#include "w3d/world.h"

enum {
    EXIT_USAGE = 2,     /* bad flag or bad map file */
    PLAYERS_MAX = 64,   /* --player flags */
    DOOR_FLAGS_MAX = 256, /* --door flags */
    DEFAULT_W = 120,    /* the seed's screen */
    DEFAULT_H = 40
};

static const char usage[] =
    "usage: w3d-render [--map FILE] --pos X,Y --heading DEG [--size WxH]\n"
    "                  [--fov DEG] [--aspect A] [--depth D]\n"
    "                  [--algo dda|march] [--step S] [--player X,Y[,L]]...\n"
    "                  [--door X,Y,POS]... [--no-hud] [--rays]\n"
    "\n"
    "Render one frame of a w3d map, seen from X,Y facing DEG, to stdout as\n"
    "plain text (one line per row).\n"
    "\n"
    "  --map FILE     map file (default: the built-in map)\n"
    "  --pos X,Y      eye position in map coordinates (x east, y south);\n"
    "                 cell (cx,cy) covers [cx,cx+1) x [cy,cy+1)\n"
    "  --heading DEG  view direction: 0 east, 90 south, 180 west, 270 north\n"
    "  --size WxH     frame size in characters, 1..1000 each (120x40)\n"
    "  --fov DEG      horizontal field of view, between 0 and 180 (60)\n"
    "  --aspect A     character cell height / width (2.0)\n"
    "  --depth D      farthest wall drawn, map units (16)\n"
    "  --algo ALGO    dda: exact grid traversal (default); march: the seed's\n"
    "                 fixed-step march\n"
    "  --step S       march step, map units (0.1)\n"
    "  --player X,Y[,L]  another player at X,Y, drawn as a sprite and on the\n"
    "                 minimap with letter L (default B, C, ...); repeatable\n"
    "  --door X,Y,POS the door of cell X,Y (integers) is POS open, 0 (closed,\n"
    "                 every door's default) to 1 (open), rounded to the\n"
    "                 world's steps of 1/1048576; repeatable\n"
    "  --no-hud       no stats line or minimap\n"
    "  --rays         instead of the frame, print one tab-separated line per\n"
    "                 column after a header line:\n"
    "                   col ray_dx ray_dy cell_x cell_y side perp_dist\n"
    "                   wall_offset top_row bottom_row kind\n"
    "                 side is x for a face crossed while stepping in x, else y;\n"
    "                 perp_dist is the distance along the view direction and\n"
    "                 wall_offset the hit's position along the face (0..1);\n"
    "                 top_row and bottom_row are the wall's rows, inclusive;\n"
    "                 kind is wall, door (a door's closed part; its offset\n"
    "                 moves with the door) or jamb (a wall's face beside a\n"
    "                 door, seen from the door's cell);\n"
    "                 floating values are printed with %.17g.  A column whose\n"
    "                 ray meets no wall within the depth prints '-' for every\n"
    "                 field after ray_dy.\n"
    "  --help         this text\n"
    "\n"
    "Exit status: 0 on success, 2 for a bad flag or a bad map file\n"
    "(reported as FILE:LINE:COL: message).\n";

static void die_usage(const char *what, const char *arg)
{
    fprintf(stderr, "w3d-render: %s: '%s'\n(try --help)\n", what, arg);
    exit(EXIT_USAGE);
}

static double number(const char *s, const char *what)
{
    char *end;
    errno = 0;
    double v = strtod(s, &end);
    if (end == s || *end || errno || !isfinite(v))
        die_usage(what, s);
    return v;
}

/* Parse "A<sep>B" into two strings of at most 63 bytes each. */
static void pair(const char *s, char sep, char *a, char *b, const char *what)
{
    const char *p = strchr(s, sep);
    if (!p || p - s >= 64 || strlen(p + 1) >= 64)
        die_usage(what, s);
    memcpy(a, s, (size_t)(p - s));
    a[p - s] = 0;
    strcpy(b, p + 1);
}

static void print_rays(const struct column *cols, int w)
{
    printf("col\tray_dx\tray_dy\tcell_x\tcell_y\tside\tperp_dist\t"
           "wall_offset\ttop_row\tbottom_row\tkind\n");
    for (int c = 0; c < w; c++) {
        const struct column *col = &cols[c];
        printf("%d\t%.17g\t%.17g", c, col->ray_dx, col->ray_dy);
        if (!col->hit.hit) {
            printf("\t-\t-\t-\t-\t-\t-\t-\t-\n");
            continue;
        }
        printf("\t%d\t%d\t%c\t%.17g\t%.17g\t%d\t%d\t%s\n", col->hit.cell_x,
               col->hit.cell_y, col->hit.side == SIDE_X ? 'x' : 'y',
               col->hit.dist, col->hit.offset, col->top, col->bottom,
               col->hit.door ? "door" : col->hit.jamb ? "jamb" : "wall");
    }
}

static void print_frame(const struct frame *f)
{
    char *line = malloc((size_t)f->w + 2);
    if (!line) {
        perror("w3d-render");
        exit(1);
    }
    for (int y = 0; y < f->h; y++) {
        for (int x = 0; x < f->w; x++)
            line[x] = f->cells[(size_t)y * (size_t)f->w + (size_t)x].ch;
        line[f->w] = '\n';
        fwrite(line, 1, (size_t)f->w + 1, stdout);
    }
    free(line);
}

/* The letter of the n-th other player: B, C, ... as the world gives them
 * (A is the viewer). */
static char other_letter(int n)
{
    return WORLD_LETTERS[1 + n % (int)(sizeof WORLD_LETTERS - 2)];
}

int main(int argc, char **argv)
{
    static const struct option longopts[] = {
        {"map", required_argument, 0, 'm'},
        {"pos", required_argument, 0, 'p'},
        {"heading", required_argument, 0, 'H'},
        {"size", required_argument, 0, 's'},
        {"fov", required_argument, 0, 'f'},
        {"aspect", required_argument, 0, 'a'},
        {"depth", required_argument, 0, 'd'},
        {"algo", required_argument, 0, 'A'},
        {"step", required_argument, 0, 'S'},
        {"player", required_argument, 0, 'P'},
        {"door", required_argument, 0, 'D'},
        {"no-hud", no_argument, 0, 'n'},
        {"rays", no_argument, 0, 'r'},
        {"help", no_argument, 0, 'h'},
        {0, 0, 0, 0},
    };
    struct render_opts o;
    render_opts_default(&o);
    const char *map_path = NULL;
    double x = NAN, y = NAN, heading = NAN;
    int w = DEFAULT_W, h = DEFAULT_H;
    int hud = 1, rays = 0, opt;
    char a[64], b[64], *end;
    struct sprite players[PLAYERS_MAX];
    int nplayers = 0;
    struct { long x, y; int pos; } door_flags[DOOR_FLAGS_MAX];
    int ndoor_flags = 0;

    while ((opt = getopt_long(argc, argv, "", longopts, NULL)) != -1) {
        switch (opt) {
        case 'm': map_path = optarg; break;
        case 'p':
            pair(optarg, ',', a, b, "--pos wants X,Y");
            x = number(a, "--pos wants X,Y");
            y = number(b, "--pos wants X,Y");
            break;
        case 'H': heading = number(optarg, "--heading wants degrees"); break;
        case 's':
            pair(optarg, 'x', a, b, "--size wants WxH");
            w = (int)strtol(a, &end, 10);
            if (*end || !*a || w < 1 || w > FRAME_SIDE_MAX)
                die_usage("--size wants WxH, 1..1000 each", optarg);
            h = (int)strtol(b, &end, 10);
            if (*end || !*b || h < 1 || h > FRAME_SIDE_MAX)
                die_usage("--size wants WxH, 1..1000 each", optarg);
            break;
        case 'f':
            o.fov_deg = number(optarg, "--fov wants degrees");
            if (!(o.fov_deg > 0 && o.fov_deg < 180))
                die_usage("--fov must be between 0 and 180", optarg);
            break;
        case 'a':
            o.aspect = number(optarg, "--aspect wants a number");
            if (!(o.aspect > 0))
                die_usage("--aspect must be positive", optarg);
            break;
        case 'd':
            o.max_depth = number(optarg, "--depth wants a distance");
            if (!(o.max_depth > 0))
                die_usage("--depth must be positive", optarg);
            break;
        case 'A':
            if (strcmp(optarg, "dda") == 0)
                o.algo = RAY_DDA;
            else if (strcmp(optarg, "march") == 0)
                o.algo = RAY_MARCH;
            else
                die_usage("--algo wants dda or march", optarg);
            break;
        case 'S':
            o.march_step = number(optarg, "--step wants a distance");
            if (!(o.march_step > 0))
                die_usage("--step must be positive", optarg);
            break;
        case 'P': {
            if (nplayers == PLAYERS_MAX)
                die_usage("too many --player flags", optarg);
            struct sprite *sp = &players[nplayers];
            char rest[64], letter[64] = "";
            pair(optarg, ',', a, rest, "--player wants X,Y[,L]");
            if (strchr(rest, ','))
                pair(rest, ',', b, letter, "--player wants X,Y[,L]");
            else
                strcpy(b, rest);
            if (strlen(letter) > 1)
                die_usage("--player letter is one character", optarg);
            *sp = (struct sprite){
                .x = number(a, "--player wants X,Y[,L]"),
                .y = number(b, "--player wants X,Y[,L]"),
                .letter = letter[0] ? letter[0] : other_letter(nplayers),
                .attr = ATTR_BOLD, .id = nplayers,
            };
            nplayers++;
            break;
        }
        case 'D': {
            if (ndoor_flags == DOOR_FLAGS_MAX)
                die_usage("too many --door flags", optarg);
            char rest[64], c[64];
            const char *comma = strchr(optarg, ',');
            if (!comma || !strchr(comma + 1, ','))
                die_usage("--door wants X,Y,POS", optarg);
            pair(optarg, ',', a, rest, "--door wants X,Y,POS");
            pair(rest, ',', b, c, "--door wants X,Y,POS");
            long dx = strtol(a, &end, 10);
            if (*end || !*a)
                die_usage("--door wants integer cell coordinates", optarg);
            long dy = strtol(b, &end, 10);
            if (*end || !*b)
                die_usage("--door wants integer cell coordinates", optarg);
            double pos = number(c, "--door wants X,Y,POS");
            if (!(pos >= 0 && pos <= 1))
                die_usage("--door POS must be between 0 and 1", optarg);
            door_flags[ndoor_flags].x = dx;
            door_flags[ndoor_flags].y = dy;
            door_flags[ndoor_flags].pos = (int)lround(pos * DOOR_STEPS);
            ndoor_flags++;
            break;
        }
        case 'n': hud = 0; break;
        case 'r': rays = 1; break;
        case 'h': fputs(usage, stdout); return 0;
        default: fputs("(try --help)\n", stderr); return EXIT_USAGE;
        }
    }
    if (optind < argc)
        die_usage("unexpected argument", argv[optind]);
    if (isnan(x) || isnan(heading)) {
        fputs("w3d-render: --pos and --heading are required\n(try --help)\n",
              stderr);
        return EXIT_USAGE;
    }

    struct map m;
    char err[MAP_ERR_MAX];
    if ((map_path ? map_load(&m, map_path, err, sizeof err)
                  : map_load_default(&m, err, sizeof err)) < 0) {
        fprintf(stderr, "%s\n", err);
        return EXIT_USAGE;
    }

    /* every door closed, but those given */
    struct door *doors = calloc((size_t)m.door_count + 1, sizeof *doors);
    if (!doors) {
        perror("w3d-render");
        return 1;
    }
    for (int i = 0; i < ndoor_flags; i++) {
        int id = map_door_index(&m, door_flags[i].x, door_flags[i].y);
        if (id < 0) {
            fprintf(stderr, "w3d-render: --door: (%ld,%ld) is not a door "
                            "cell\n(try --help)\n",
                    door_flags[i].x, door_flags[i].y);
            free(doors);
            map_free(&m);
            return EXIT_USAGE;
        }
        doors[id].pos = door_flags[i].pos;
    }
    o.doors = doors;

    struct frame f;
    struct column *cols = malloc((size_t)w * sizeof *cols);
    if (!cols || frame_init(&f, w, h) < 0) {
        perror("w3d-render");
        return 1;
    }
    struct camera cam;
    double dx, dy;
    angle_dir_deg(heading, &dx, &dy);
    camera_init(&cam, x, y, dx, dy, o.fov_deg);
    render_view(&o, &m, &cam, cols, &f);
    render_sprites(&o, &cam, cols, players, nplayers, &f);

    if (rays) {
        print_rays(cols, w);
    } else {
        if (hud) {
            double deg = fmod(heading, 360.0);
            struct hud info = {
                .x = x, .y = y, .heading_deg = deg < 0 ? deg + 360.0 : deg,
                .fps = -1, .online = -1,
            };
            render_hud(&m, &info, players, nplayers, &f);
        }
        print_frame(&f);
    }
    frame_free(&f);
    free(cols);
    free(doors);
    map_free(&m);
    return fflush(stdout) == 0 ? 0 : 1;
}

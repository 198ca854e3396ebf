/*
 * w3d-render - render one frame of a map for one pose, to stdout.
 *
 * A small window into the engine: what a player standing at X,Y facing DEG
 * would see, as plain text, or (--rays) the ray behind every column.  It is
 * how golden frames are made and how a person checks the engine by eye.
 */
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "buf.h"
#include "encode.h"
#include "w3d/angle.h"
#include "w3d/door.h"
#include "w3d/frame.h"
#include "w3d/look.h"
#include "w3d/map.h"
#include "w3d/render.h"
#include "w3d/version.h"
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
    "                  [--look NAME] [--no-textures] [--ascii]\n"
    "                  [--door X,Y,POS]... [--no-hud]\n"
    "                  [--rays | --ansi | --cells]\n"
    "       w3d-render -h | --help | --version\n"
    "\n"
    "Render one frame of a w3d map, seen from X,Y facing DEG, to stdout as\n"
    "plain text (one line per row, UTF-8 where the look draws more than\n"
    "ASCII), or as terminal bytes (--ansi).\n"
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
    "  --look NAME    seed (default), ansi16, 256 or truecolor\n"
    "  --no-textures  flat-shaded walls in the textured looks\n"
    "  --ascii        as for a terminal without UTF-8: no half blocks\n"
    "  --door X,Y,POS the door of cell X,Y (integers) is POS open, 0 (closed,\n"
    "                 every door's default) to 1 (open), rounded to the\n"
    "                 world's steps of 1/1048576; repeatable\n"
    "  --no-hud       no stats line or minimap\n"
    "  --ansi         print the frame as the terminal bytes a client of the\n"
    "                 look gets (colours, UTF-8), from the home position;\n"
    "                 view it with cat in a terminal of that kind\n"
    "  --cells        print the glyph rows, a blank line, then a key row per\n"
    "                 frame row naming each cell's colours and attributes by\n"
    "                 a character, and the legend of those characters (the\n"
    "                 golden frames of the colour looks are made this way)\n"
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
    "  -h, --help     this text\n"
    "  --version      the version\n"
    "\n"
    "A number may be written in any form strtod() reads (12.5, 1e-3, 0x1p4);\n"
    "it must be finite.\n"
    "\n"
    "Exit status: 0 on success, 2 for a bad flag or a bad map file\n"
    "(reported as FILE:LINE:COL: message, or FILE: message when the file\n"
    "cannot be read or is not a regular file).\n";

static void die_usage(const char *what, const char *arg)
{
    fprintf(stderr, "w3d-render: %s: '%s'\n(try --help)\n", what, arg);
    exit(EXIT_USAGE);
}

/* All of s as a number, in any form strtod() reads, and finite.  Underflow
 * is not an error (strtod's ERANGE for 5e-324 is not looked at: that is a
 * number, just a small one); inf, nan and an overflow to inf are refused,
 * by name. */
static double number(const char *s, const char *what)
{
    char *end;
    double v = strtod(s, &end);
    if (end == s || *end)
        die_usage(what, s);
    if (!isfinite(v)) {
        fprintf(stderr, "w3d-render: %s: '%s' is not a finite number\n"
                        "(try --help)\n", what, s);
        exit(EXIT_USAGE);
    }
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

/* A code point as UTF-8 to stdout. */
static void put_utf8(uint32_t c)
{
    if (c < 0x80) {
        putchar((int)c);
    } else if (c < 0x800) {
        putchar((int)(0xc0 | c >> 6));
        putchar((int)(0x80 | (c & 0x3f)));
    } else {
        putchar((int)(0xe0 | c >> 12));
        putchar((int)(0x80 | (c >> 6 & 0x3f)));
        putchar((int)(0x80 | (c & 0x3f)));
    }
}

static void print_frame(const struct frame *f)
{
    for (int y = 0; y < f->h; y++) {
        for (int x = 0; x < f->w; x++)
            put_utf8(cell_ch(frame_at((struct frame *)f, x, y)));
        putchar('\n');
    }
}

/* A colour as text for the legend of --cells. */
static void print_colour(uint32_t c)
{
    if (color_kind(c) == COLOR_KIND_INDEX)
        printf("%d", color_index(c));
    else if (color_kind(c) == COLOR_KIND_RGB)
        printf("#%02x%02x%02x", color_r(c), color_g(c), color_b(c));
    else
        printf("-");
}

/* --cells: glyphs, then the pens (attributes and colours) by key. */
static void print_cells(const struct frame *f)
{
    static const char keys[] = "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRS"
                               "TUVWXYZ0123456789!$%&*+-/<=>?@^_~";
    enum { KEYS = sizeof keys - 1 };
    struct cell pens[KEYS];
    int npens = 0;
    print_frame(f);
    putchar('\n');
    for (int y = 0; y < f->h; y++) {
        for (int x = 0; x < f->w; x++) {
            struct cell c = *frame_at((struct frame *)f, x, y);
            c.ch &= ~(uint32_t)CELL_CH_MASK; /* the pen only */
            int k = 0;
            while (k < npens && !cell_equal(&pens[k], &c))
                k++;
            if (k == npens && npens < KEYS)
                pens[npens++] = c;
            putchar(k < KEYS ? keys[k] : '#');
        }
        putchar('\n');
    }
    putchar('\n');
    for (int k = 0; k < npens; k++) {
        unsigned a = cell_attr(&pens[k]);
        printf("%c fg=", keys[k]);
        print_colour(pens[k].fg);
        printf(" bg=");
        print_colour(pens[k].bg);
        printf("%s%s%s\n", a & ATTR_BOLD ? " bold" : "",
               a & ATTR_UNDERLINE ? " underline" : "",
               a & ATTR_REVERSE ? " reverse" : "");
    }
}

/* --ansi: the bytes a client of this style gets for the whole frame. */
static int print_ansi(const struct frame *f, const struct style *st)
{
    static const enum color_depth depth[LOOK_COUNT] = {
        COLOR_DEPTH_8, COLOR_DEPTH_16, COLOR_DEPTH_256, COLOR_DEPTH_RGB};
    struct term t;
    encode_term_init(&t, (struct encode_caps){.depth = depth[st->look], .utf8 = st->utf8});
    size_t cap = encode_max_bytes(f->w, f->h);
    unsigned char *mem = malloc(cap);
    if (!mem)
        return -1;
    struct buf b = buf_over(mem, cap);
    /* A plain pen first: the encoder then knows what the terminal has. */
    buf_str(&b, "\x1b[m");
    t.attr = 0;
    t.fg = t.bg = COLOR_DEFAULT;
    encode_full(&t, f, false, &b);
    buf_str(&b, "\x1b[m\r\n");
    fwrite(b.data, 1, b.len, stdout);
    free(mem);
    return 0;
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
        {"look", required_argument, 0, 'L'},
        {"no-textures", no_argument, 0, 'T'},
        {"ascii", no_argument, 0, 'U'},
        {"ansi", no_argument, 0, 'E'},
        {"cells", no_argument, 0, 'C'},
        {"help", no_argument, 0, 'h'},
        {"version", no_argument, 0, 'V'},
        {0, 0, 0, 0},
    };
    struct render_opts o;
    render_opts_default(&o);
    const char *map_path = NULL;
    double x = NAN, y = NAN, heading = NAN;
    int w = DEFAULT_W, h = DEFAULT_H;
    int hud = 1, rays = 0, ansi = 0, cells = 0, opt;
    struct style st = {LOOK_SEED, false, true};
    bool ascii = false;
    char a[64], b[64], *end;
    struct sprite players[PLAYERS_MAX];
    int nplayers = 0;
    struct { long x, y; int pos; } door_flags[DOOR_FLAGS_MAX];
    int ndoor_flags = 0;

    while ((opt = getopt_long(argc, argv, "h", longopts, NULL)) != -1) {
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
                .colour = nplayers + 1, .id = nplayers,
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
        case 'L':
            if (!look_from_name(optarg, &st.look))
                die_usage("--look wants seed, ansi16, 256 or truecolor", optarg);
            break;
        case 'T': st.textures = false; break;
        case 'U': ascii = true; break;
        case 'E': ansi = 1; break;
        case 'C': cells = 1; break;
        case 'h': fputs(usage, stdout); return 0;
        case 'V': puts("w3d-render " W3D_VERSION); return 0;
        default: fputs("(try --help)\n", stderr); return EXIT_USAGE;
        }
    }
    if (optind < argc)
        die_usage("unexpected argument", argv[optind]);
    /* The seed look is for terminals of unknown kind: ASCII; the others
     * take UTF-8 unless --ascii says the terminal does not. */
    st.utf8 = st.look != LOOK_SEED && !ascii;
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
    render_view(&o, &st, &m, &cam, cols, &f);
    double depth[FRAME_SIDE_MAX];
    render_depth(cols, w, depth);
    render_sprites(&o, &st, &cam, depth, players, nplayers, &f);

    if (rays) {
        print_rays(cols, w);
    } else {
        if (hud) {
            double deg = fmod(heading, 360.0);
            struct hud info = {
                .x = x, .y = y, .heading_deg = deg < 0 ? deg + 360.0 : deg,
                .fps = -1, .online = -1,
            };
            render_hud(&o, &st, &m, &info, players, nplayers, &f);
        }
        if (ansi) {
            if (print_ansi(&f, &st) < 0) {
                perror("w3d-render");
                return 1;
            }
        } else if (cells) {
            print_cells(&f);
        } else {
            print_frame(&f);
        }
    }
    frame_free(&f);
    free(cols);
    free(doors);
    map_free(&m);
    return fflush(stdout) == 0 ? 0 : 1;
}

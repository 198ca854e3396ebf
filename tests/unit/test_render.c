/*
 * test_render.c - the renderer and the HUD.
 *
 * Golden frames pin what a person sees from a few poses of the built-in map
 * (tests/golden/, made by w3d-render; `make golden` remakes them after an
 * intended change).  The other tests check properties that do not come from
 * the code's own output: wall rows against the projection formula worked out
 * by hand, a cube's face as wide as it is tall, a symmetric corridor giving a
 * mirror-symmetric view, and no write outside the frame at any size.
 */
#include <criterion/criterion.h>
#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>

#include "w3d/angle.h"
#include "w3d/door.h"
#include "w3d/frame.h"
#include "w3d/look.h"
#include "w3d/map.h"
#include "w3d/render.h"
#include "w3d/world.h"

/* A map from rows of text, built by hand (no parser involved). */
static struct map grid(int w, int h, const char *rows)
{
    struct map m = {.w = w, .h = h};
    m.cells = malloc((size_t)w * (size_t)h);
    cr_assert(m.cells);
    for (int i = 0; i < w * h; i++) {
        m.cells[i] = rows[i] == '#' ? MAP_WALL : MAP_FLOOR;
        m.floor_count += rows[i] != '#';
    }
    return m;
}

/* The seed's look, and one style of every look (half blocks where the
 * look has them). */
static const struct style SEED = {LOOK_SEED, false, true};
static const struct style STYLES[] = {
    {LOOK_SEED, false, true},      {LOOK_ANSI16, false, true},
    {LOOK_256, true, true},        {LOOK_TRUECOLOR, true, true},
    {LOOK_256, true, false},       {LOOK_TRUECOLOR, false, true},
};
enum { NSTYLES = sizeof STYLES / sizeof STYLES[0] };

static void view_in(const struct render_opts *o, const struct style *st,
                    const struct map *m, double x, double y, double deg,
                    struct frame *f, struct column *cols)
{
    struct camera cam;
    double dx, dy;
    angle_dir_deg(deg, &dx, &dy);
    camera_init(&cam, x, y, dx, dy, o->fov_deg);
    render_view(o, st, m, &cam, cols, f);
}

static void view(const struct render_opts *o, const struct map *m, double x,
                 double y, double deg, struct frame *f, struct column *cols)
{
    view_in(o, &SEED, m, x, y, deg, f, cols);
}

/* The glyph of cell (x, y) as a char (non-ASCII as '?'). */
static char ch_at(struct frame *f, int x, int y)
{
    uint32_t c = cell_ch(frame_at(f, x, y));
    return c < 0x80 ? (char)c : '?';
}

/* --- golden frames -------------------------------------------------------- */

/* Each tests/golden/NAME.txt holds on its first line the w3d-render flags
 * that made it ("args: --pos X,Y --heading DEG ..."), then the frame.  The
 * test runs $W3D_BUILD/w3d-render with those flags (the sanitizer build's
 * under `make test-san`) and compares.  `make golden` remakes every file from
 * its first line after an intended change: then look at them. */
Test(render, golden_frames)
{
    DIR *dir = opendir("tests/golden");
    cr_assert(dir, "run from the repository root");
    const char *build = getenv("W3D_BUILD");
    int files = 0;
    struct dirent *e;
    while ((e = readdir(dir))) {
        size_t len = strlen(e->d_name);
        if (len < 5 || strcmp(e->d_name + len - 4, ".txt") != 0)
            continue;
        char path[300], line[1200], cmd[1600], got[1200];
        snprintf(path, sizeof path, "tests/golden/%s", e->d_name);
        FILE *fp = fopen(path, "r");
        cr_assert(fp, "cannot open %s", path);
        cr_assert(fgets(line, sizeof line, fp) &&
                      strncmp(line, "args: ", 6) == 0,
                  "%s: first line must be 'args: FLAGS'", path);
        line[strcspn(line, "\n")] = 0;
        snprintf(cmd, sizeof cmd, "%s/w3d-render %s", build ? build : "build",
                 line + 6);
        FILE *out = popen(cmd, "r");
        cr_assert(out, "cannot run %s", cmd);
        int row = 0;
        while (fgets(line, sizeof line, fp)) {
            cr_assert(fgets(got, sizeof got, out), "%s: output ends at row %d",
                      path, row);
            cr_assert_str_eq(got, line, "%s: row %d differs", path, row);
            row++;
        }
        cr_assert_not(fgets(got, sizeof got, out), "%s: output is longer",
                      path);
        cr_assert_eq(pclose(out), 0, "%s: w3d-render failed", cmd);
        fclose(fp);
        files++;
    }
    closedir(dir);
    cr_assert_geq(files, 3, "want at least three golden frames");
}

/* w3d-render --door: the door (6,10) of the built-in map, 0.6 open, seen
 * from 1 unit south of its plane: the columns through the open part see
 * beyond it, the others the door at perp_dist 1 (its offset from 0 at the
 * leading edge, x = 6.6), the outermost ones the jambs: the faces x = 6
 * and x = 7 of the walls beside the door. */
Test(render, w3d_render_door_flag)
{
    const char *build = getenv("W3D_BUILD");
    char cmd[512];
    snprintf(cmd, sizeof cmd,
             "%s/w3d-render --pos 6.5,11.5 --heading 270 --size 60x20 "
             "--no-hud --rays --door 6,10,0.6",
             build ? build : "build");
    FILE *out = popen(cmd, "r");
    cr_assert(out, "cannot run %s", cmd);
    char line[512];
    cr_assert(fgets(line, sizeof line, out));
    cr_assert(strstr(line, "\tkind\n"), "header: %s", line);
    int doors = 0, jambs = 0, walls = 0, cols = 0;
    while (fgets(line, sizeof line, out)) {
        int col, cx, cy, top, bottom;
        double dx, dy, dist, off;
        char side, kind[8];
        cr_assert_eq(sscanf(line, "%d %lf %lf %d %d %c %lf %lf %d %d %7s",
                            &col, &dx, &dy, &cx, &cy, &side, &dist, &off,
                            &top, &bottom, kind), 11, "%s", line);
        cols++;
        if (strcmp(kind, "door") == 0) {
            doors++;
            cr_assert(cx == 6 && cy == 10 && side == 'y' && dist == 1 &&
                          off >= 0 && off <= 0.4 + 1e-12,
                      "%s", line);
            /* offset = x - 6 - f at the plane, x = 6.5 + dx, with f the
             * position 0.6 rounded to the world's steps */
            double f = (double)lround(0.6 * DOOR_STEPS) / DOOR_STEPS;
            cr_assert_float_eq(off, 6.5 + dx - 6 - f, 1e-12, "%s", line);
        } else if (strcmp(kind, "jamb") == 0) {
            jambs++;
            cr_assert((cx == 5 || cx == 7) && cy == 10 && side == 'x', "%s",
                      line);
        } else {
            cr_assert_str_eq(kind, "wall");
            walls++;
        }
    }
    cr_assert_eq(pclose(out), 0);
    cr_assert_eq(cols, 60);
    cr_assert(doors > 10 && jambs > 0 && walls > 5, "%d doors, %d jambs, "
              "%d walls", doors, jambs, walls);
    /* a cell that is not a door, a position out of range: usage errors */
    snprintf(cmd, sizeof cmd,
             "%s/w3d-render --pos 6.5,11.5 --heading 270 --door 6,11,0.5 "
             "2>/dev/null",
             build ? build : "build");
    out = popen(cmd, "r");
    cr_assert(out);
    while (fgets(line, sizeof line, out))
        ;
    int st = pclose(out);
    cr_assert(WIFEXITED(st) && WEXITSTATUS(st) == 2, "status %d", st);
    snprintf(cmd, sizeof cmd,
             "%s/w3d-render --pos 6.5,11.5 --heading 270 --door 6,10,1.5 "
             "2>/dev/null",
             build ? build : "build");
    out = popen(cmd, "r");
    cr_assert(out);
    while (fgets(line, sizeof line, out))
        ;
    st = pclose(out);
    cr_assert(WIFEXITED(st) && WEXITSTATUS(st) == 2, "status %d", st);
}

/* --- projection against the formula, worked by hand ----------------------- */

/*
 * A camera at (1.5, 2.5) looking east down a corridor whose end wall is the
 * face x = 4: distance 2.5.  At 120x40, fov 60, aspect 2:
 *     rows = 120 / (2 tan 30 * 2.5 * 2) = 120 / 5.7735 = 20.785
 * so the span is 20 -+ 10.392 = [9.608, 30.392]; row r is wall when
 * r + 0.5 lies inside: r = 10 .. 29.
 */
Test(render, wall_rows_match_the_formula)
{
    struct map m = grid(5, 5,
                        "#####"
                        "#...#"
                        "#...#"
                        "#...#"
                        "#####");
    struct render_opts o;
    render_opts_default(&o);
    struct frame f;
    struct column cols[120];
    cr_assert_eq(frame_init(&f, 120, 40), 0);
    view(&o, &m, 1.5, 2.5, 0, &f, cols);
    /* Columns 59 and 60 straddle the centre; their rays hit x = 4 at a
     * perpendicular distance of exactly 2.5. */
    for (int c = 59; c <= 60; c++) {
        cr_assert(cols[c].hit.hit);
        cr_assert_float_eq(cols[c].hit.dist, 2.5, 1e-12);
        cr_assert_eq(cols[c].top, 10, "col %d top %d", c, cols[c].top);
        cr_assert_eq(cols[c].bottom, 29, "col %d bottom %d", c,
                     cols[c].bottom);
        for (int y = 0; y < 40; y++) {
            char ch = frame_at(&f, c, y)->ch;
            if (y >= 10 && y <= 29)
                cr_assert_eq(ch, '#', "wall at 2.5 is '#' (row %d)", y);
            else if (y < 20)
                cr_assert_eq(ch, ' ', "ceiling (row %d)", y);
        }
    }
    /* The seed's floor ramp: brightness 1 - (y + 0.5 - 20) / 20, so the
     * bottom row (b = 0.025) is '_' and row 30 (b = 0.475) is ':'. */
    cr_assert_eq(frame_at(&f, 60, 39)->ch, '_');
    cr_assert_eq(frame_at(&f, 60, 30)->ch, ':');
    frame_free(&f);
    free(m.cells);
}

Test(render, camera_against_a_wall_is_finite_and_clamped)
{
    struct map m = grid(5, 5,
                        "#####"
                        "#...#"
                        "#...#"
                        "#...#"
                        "#####");
    struct render_opts o;
    render_opts_default(&o);
    struct frame f;
    struct column cols[80];
    cr_assert_eq(frame_init(&f, 80, 24), 0);
    /* 1e-12 and one ulp from the face x = 4 looking east, and exactly on
     * the face x = 1 looking west. */
    double xs[] = {4.0 - 1e-12, nextafter(4.0, 0), 1.0};
    double hs[] = {0, 0, 180};
    for (int i = 0; i < 3; i++) {
        view(&o, &m, xs[i], 2.5, hs[i], &f, cols);
        int c = 40;
        cr_assert(cols[c].hit.hit);
        cr_assert(isfinite(cols[c].hit.dist) && cols[c].hit.dist >= 0);
        cr_assert_eq(cols[c].top, 0);
        cr_assert_eq(cols[c].bottom, 23);
    }
    int top, bottom;
    render_wall_rows(&o, 1000, 1000, 0.0, &top, &bottom);
    cr_assert_eq(top, 0);
    cr_assert_eq(bottom, 999);
    render_wall_rows(&o, 1000, 1000, INFINITY, &top, &bottom);
    cr_assert_gt(top, bottom, "a wall at infinity has no rows");
    frame_free(&f);
    free(m.cells);
}

/* A unit face straight ahead spans W/(2 tan(fov/2) z) columns and 1/aspect
 * of that in rows: it looks square in cells twice as tall as wide. */
Test(render, a_cube_looks_like_a_cube)
{
    struct map m = grid(9, 9,
                        "#########"
                        "#.......#"
                        "#.......#"
                        "#.......#"
                        "#...#...#"
                        "#.......#"
                        "#.......#"
                        "#.......#"
                        "#########");
    struct render_opts o;
    render_opts_default(&o);
    o.edge_width = 0;
    struct frame f;
    struct column cols[200];
    cr_assert_eq(frame_init(&f, 200, 100), 0);
    /* Face x = 4 of the pillar cell (4,4), 2.5 ahead, centred. */
    view(&o, &m, 1.5, 4.5, 0, &f, cols);
    int ncols = 0, top = -1, bottom = -1;
    for (int c = 0; c < 200; c++)
        if (cols[c].hit.hit && cols[c].hit.cell_x == 4 &&
            cols[c].hit.cell_y == 4 && cols[c].hit.side == SIDE_X) {
            ncols++;
            top = cols[c].top;
            bottom = cols[c].bottom;
        }
    double expect = 200 / (2 * tan(3.14159265358979323846 / 6) * 2.5); /* 69.28 columns */
    cr_assert(fabs(ncols - expect) <= 1.0, "face is %d columns, want %.2f",
              ncols, expect);
    int rows = bottom - top + 1;
    cr_assert(fabs(rows - expect / 2.0) <= 1.0, "face is %d rows, want %.2f",
              rows, expect / 2.0);
    frame_free(&f);
    free(m.cells);
}

/* In a corridor symmetric about the line y = 2.5, looking along it, column c
 * and column W-1-c see mirror images: the same characters. */
Test(render, symmetric_corridor_gives_a_mirror_view)
{
    struct map m = grid(12, 5,
                        "############"
                        "#....#.....#"
                        "#..........#"
                        "#....#.....#"
                        "############");
    struct render_opts o;
    render_opts_default(&o);
    struct frame f;
    struct column cols[121];
    cr_assert_eq(frame_init(&f, 121, 41), 0);
    view(&o, &m, 1.5, 2.5, 0, &f, cols);
    for (int y = 0; y < f.h; y++)
        for (int x = 0; x < f.w / 2; x++)
            cr_assert_eq(ch_at(&f, x, y), ch_at(&f, f.w - 1 - x, y),
                         "(%d,%d) vs its mirror", x, y);
    frame_free(&f);
    free(m.cells);
}

/* --- bounds: every size, guarded ------------------------------------------ */

enum { GUARD = 64 };

/* Render view, the world's other players as sprites and the HUD into a
 * w x h frame whose cells sit between two guard zones, then check the guards
 * and that every cell is printable. */
static void guarded(const struct style *st, const struct map *m,
                    const struct world *world, int w, int h, double x,
                    double y, double deg)
{
    size_t n = (size_t)w * (size_t)h;
    struct cell *mem = malloc((n + 2 * GUARD) * sizeof *mem);
    struct column *cols = malloc((size_t)w * sizeof *cols);
    cr_assert(mem && cols);
    memset(mem, 0xA5, (n + 2 * GUARD) * sizeof *mem);
    struct frame f = {.w = w, .h = h, .cells = mem + GUARD};
    static struct render_opts o;
    render_opts_default(&o);
    view_in(&o, st, m, x, y, deg, &f, cols);
    struct sprite others[16];
    int k = 0;
    if (world) {
        cr_assert_lt(world->count, 16);
        k = render_others(&o, world, 0, w, h, HUD_MINIMAP_SMALL, x, y,
                          others);
        struct camera cam;
        double dx, dy;
        angle_dir_deg(deg, &dx, &dy);
        camera_init(&cam, x, y, dx, dy, o.fov_deg);
        double depth[FRAME_SIDE_MAX];
        render_depth(cols, w, depth);
        render_sprites(&o, st, &cam, depth, others, k, &f);
    }
    struct hud hud = {.x = x, .y = y, .heading_deg = deg, .letter = 'A',
                      .fps = 30, .online = 3, .message = "B joined",
                      .help = "W/S move  A/D turn  Q quit"};
    render_hud(&o, st, m, &hud, others, k, &f);
    unsigned char *g = (unsigned char *)mem;
    for (size_t i = 0; i < GUARD * sizeof *mem; i++) {
        cr_assert_eq(g[i], 0xA5, "write before a %dx%d frame", w, h);
        cr_assert_eq(((unsigned char *)(mem + GUARD + n))[i], 0xA5,
                     "write after a %dx%d frame", w, h);
    }
    for (size_t i = 0; i < n; i++) {
        const struct cell *c = &f.cells[i];
        uint32_t g = cell_ch(c);
        bool ascii = g >= 0x20 && g < 0x7f;
        /* beyond ASCII: half blocks, box drawing and arrows, to UTF-8
         * terminals only */
        bool wide = g == GLYPH_UPPER_HALF || g == GLYPH_LOWER_HALF ||
                    (g >= 0x2500 && g <= 0x257f) || (g >= 0x2190 && g <= 0x21ff);
        cr_assert(ascii || (st->utf8 && wide),
                  "bad glyph U+%04X at %zu in %dx%d (%s)", g, i, w, h,
                  look_name(st->look));
        cr_assert_eq(c->ch >> CELL_ATTR_SHIFT & ~ATTR_MASK, 0u,
                     "stray attribute bits");
        cr_assert(color_kind(c->fg) <= COLOR_KIND_RGB &&
                      color_kind(c->bg) <= COLOR_KIND_RGB,
                  "bad colour at %zu", i);
        if (st->look == LOOK_SEED)
            cr_assert(c->bg == COLOR_DEFAULT &&
                          (c->fg == COLOR_DEFAULT ||
                           (color_kind(c->fg) == COLOR_KIND_INDEX &&
                            color_index(c->fg) >= 1 &&
                            color_index(c->fg) <= 7)),
                      "the seed look has only SGR 31..37");
        if (st->look == LOOK_ANSI16)
            cr_assert(color_kind(c->fg) != COLOR_KIND_RGB &&
                      color_kind(c->bg) != COLOR_KIND_RGB &&
                      (c->fg == COLOR_DEFAULT || color_index(c->fg) < 16) &&
                      (c->bg == COLOR_DEFAULT || color_index(c->bg) < 16));
        if (st->look == LOOK_256)
            cr_assert(color_kind(c->fg) != COLOR_KIND_RGB &&
                      color_kind(c->bg) != COLOR_KIND_RGB);
    }
    free(mem);
    free(cols);
}

Test(render, every_size_stays_in_bounds)
{
    struct map m;
    char err[MAP_ERR_MAX];
    cr_assert_eq(map_load_default(&m, err, sizeof err), 0, "%s", err);
    struct world world;
    struct world_config cfg;
    world_config_default(&cfg);
    cr_assert_eq(world_init(&world, &m, &cfg), 0);
    for (int i = 0; i < 5; i++)
        cr_assert_geq(world_join(&world), 0);
    const struct player *p = world_player(&world, 0);
    for (int k = 0; k < NSTYLES; k++) {
        const struct style *st = &STYLES[k];
        for (int s = 1; s <= 300; s++) {
            guarded(st, &m, &world, s, 1, p->x, p->y, 10);
            guarded(st, &m, &world, 1, s, p->x, p->y, 100);
            guarded(st, &m, &world, s, 3, p->x, p->y, 190);
            guarded(st, &m, &world, 3, s, p->x, p->y, 280);
            guarded(st, &m, &world, s, (s * 7) % 300 + 1, p->x, p->y,
                    s * 1.3);
        }
        for (int s = 1; s <= 200; s += 7)
            guarded(st, &m, &world, s, s, p->x, p->y, s);
        /* A pose outside the map and inside a wall must not break the
         * HUD. */
        guarded(st, &m, &world, 80, 24, -1e300, 1e300, 45);
        guarded(st, &m, &world, 80, 24, 0.5, 0.5, 45);
    }
    world_free(&world);
    map_free(&m);
}

Test(render, a_1000x1000_frame)
{
    struct map m;
    char err[MAP_ERR_MAX];
    cr_assert_eq(map_load_default(&m, err, sizeof err), 0, "%s", err);
    for (int k = 0; k < NSTYLES; k++)
        guarded(&STYLES[k], &m, NULL, 1000, 1000, 24.5, 7.5, 200);
    map_free(&m);
}

/* --- the HUD ---------------------------------------------------------------- */

static const char *row_text(struct frame *f, int y, char *buf)
{
    for (int x = 0; x < f->w; x++)
        buf[x] = ch_at(f, x, y);
    buf[f->w] = 0;
    return buf;
}

Test(render, hud_stats_minimap_and_lines)
{
    struct map m = grid(9, 7,
                        "#########"
                        "#.......#"
                        "#.......#"
                        "#.......#"
                        "#.......#"
                        "#.......#"
                        "#########");
    struct world world;
    struct world_config cfg;
    world_config_default(&cfg);
    cr_assert_eq(world_init(&world, &m, &cfg), 0);
    int a = world_join(&world), b = world_join(&world), c = world_join(&world);
    cr_assert(a >= 0 && b >= 0 && c >= 0);
    cr_assert_eq(world_place(&world, a, 2.5, 3.5, 900), 0);
    cr_assert_eq(world_place(&world, b, 4.5, 2.5, 0), 0);
    /* C shares A's cell: its letter goes beside A's arrow */
    cr_assert_eq(world_place(&world, c, 2.95, 3.95, 0), 0);
    struct frame f;
    cr_assert_eq(frame_init(&f, 80, 24), 0);
    struct hud_message msgs[] = {{"B joined", -1, 0}, {"C joined", -1, 0}};
    struct hud_hint help[] = {{"W/S move", 1}, {"Q quit", 0}};
    struct hud hud = {.x = 2.5, .y = 3.5, .heading_deg = 90, .letter = 'A',
                      .fps = 29.6, .online = 3, .messages = msgs,
                      .n_messages = 2, .hints = help, .n_hints = 2};
    struct sprite others[3];
    struct render_opts o;
    render_opts_default(&o);
    int k = render_others(&o, &world, a, 80, 24, HUD_MINIMAP_SMALL, 2.5, 3.5,
                          others);
    cr_assert_eq(k, 2);
    render_hud(&o, &SEED, &m, &hud, others, k, &f);
    cr_assert(others[0].on_minimap && others[1].on_minimap);
    char buf[81];
    cr_assert(strstr(row_text(&f, 0, buf),
                     "Player A | X=2.50 Y=3.50 Heading=90.0 | FPS=30 | "
                     "Online=3"),
              "stats: '%s'", buf);
    cr_assert_eq(cell_attr(frame_at(&f, 0, 0)), ATTR_REVERSE);
    struct minimap_window mw;
    render_minimap_window(80, 24, HUD_MINIMAP_SMALL, 2.5, 3.5, &mw);
    cr_assert_eq(mw.cells_w, 7);
    cr_assert_eq(mw.cells_h, 7);
    cr_assert_eq(mw.r.w, 7 * 2 + 2, "two columns a cell, and the frame");
    cr_assert_eq(mw.r.h, 7 + 2);
    /* the frame, in ASCII for the seed look */
    cr_assert_eq(ch_at(&f, mw.r.x, mw.r.y), '+');
    cr_assert_eq(ch_at(&f, mw.r.x + 1, mw.r.y), '-');
    cr_assert_eq(ch_at(&f, mw.r.x, mw.r.y + 1), '|');
    cr_assert_eq(ch_at(&f, mw.r.x + mw.r.w - 1, mw.r.y + mw.r.h - 1), '+');
    int ax, ay;
    cr_assert(render_minimap_at(&mw, 2.5, 3.5, &ax, &ay));
    cr_assert_eq(ch_at(&f, ax, ay), 'v', "heading 90 faces south");
    cr_assert_eq(ch_at(&f, ax + 1, ay), 'C', "C in A's cell, beside it");
    int bx, by;
    cr_assert(render_minimap_at(&mw, 4.5, 2.5, &bx, &by));
    cr_assert_eq(bx, ax + 4);
    cr_assert_eq(by, ay - 1);
    cr_assert_eq(ch_at(&f, bx, by), 'B');
    /* walls solid ('#' in reverse video), floor blank; off the map too */
    cr_assert(cell_attr(frame_at(&f, ax - 4, ay)) & ATTR_REVERSE,
              "the west wall");
    cr_assert(cell_attr(frame_at(&f, ax - 6, ay)) & ATTR_REVERSE,
              "off the map counts as wall");
    cr_assert_not(cell_attr(frame_at(&f, ax - 2, ay)) & ATTR_REVERSE);
    cr_assert(render_minimap_shows(80, 24, HUD_MINIMAP_SMALL, 2.5, 3.5, 5.5,
                                   2.5));
    cr_assert_not(render_minimap_shows(80, 24, HUD_MINIMAP_SMALL, 2.5, 3.5,
                                       6.5, 3.5));
    cr_assert(render_minimap_shows(80, 24, HUD_MINIMAP_LARGE, 2.5, 3.5, 6.5,
                                   3.5));
    cr_assert_not(render_minimap_shows(80, 24, HUD_MINIMAP_OFF, 2.5, 3.5,
                                       2.5, 3.5));
    /* the message stack: newest lowest, above the help line */
    cr_assert(strstr(row_text(&f, 22, buf), " C joined "));
    cr_assert(strstr(row_text(&f, 21, buf), " B joined "));
    cr_assert(strstr(row_text(&f, 23, buf), "W/S move  Q quit"));
    /* Too small for a minimap: nothing drawn there, and no crash. */
    struct rect r;
    render_minimap_rect(12, 5, HUD_MINIMAP_SMALL, &r);
    cr_assert_eq(r.w, 0);
    world_free(&world);
    frame_free(&f);
    free(m.cells);
}

/* The minimap is drawn in its box and nowhere else: outside the box the
 * frame is exactly the frame without a minimap, in every look and mode,
 * near the map's edge too. */
Test(render, minimap_touches_only_its_box)
{
    struct map m;
    char err[MAP_ERR_MAX];
    cr_assert_eq(map_load_default(&m, err, sizeof err), 0, "%s", err);
    struct render_opts o;
    render_opts_default(&o);
    const double poses[][3] = {{1.5, 1.5, 45}, {38.5, 26.5, 200},
                               {20.5, 13.5, 90}};
    for (int k = 0; k < NSTYLES; k++)
        for (int p = 0; p < 3; p++)
            for (int mode = HUD_MINIMAP_SMALL; mode <= HUD_MINIMAP_LARGE;
                 mode++) {
                struct frame with, without;
                struct column cols[100];
                cr_assert_eq(frame_init(&with, 100, 30), 0);
                cr_assert_eq(frame_init(&without, 100, 30), 0);
                view_in(&o, &STYLES[k], &m, poses[p][0], poses[p][1],
                        poses[p][2], &with, cols);
                frame_copy(&without, &with);
                struct hud h = {.x = poses[p][0], .y = poses[p][1],
                                .heading_deg = poses[p][2], .fps = -1,
                                .online = -1, .minimap = mode};
                struct hud h_off = h;
                h_off.minimap = HUD_MINIMAP_OFF;
                render_hud(&o, &STYLES[k], &m, &h, NULL, 0, &with);
                render_hud(&o, &STYLES[k], &m, &h_off, NULL, 0, &without);
                struct rect r;
                render_minimap_rect(100, 30, mode, &r);
                cr_assert_gt(r.w, 0);
                int inside = 0;
                for (int y = 0; y < 30; y++)
                    for (int x = 0; x < 100; x++) {
                        bool in = x >= r.x && x < r.x + r.w && y >= r.y &&
                                  y < r.y + r.h;
                        const struct cell *a = frame_at(&with, x, y),
                                          *b = frame_at(&without, x, y);
                        if (in)
                            inside += !cell_equal(a, b);
                        else
                            cr_assert(cell_equal(a, b),
                                      "style %d pose %d mode %d: (%d,%d) "
                                      "outside the box changed", k, p, mode,
                                      x, y);
                    }
                cr_assert_gt(inside, 0, "nothing drawn in the box");
                frame_free(&with);
                frame_free(&without);
            }
    map_free(&m);
}

/* The arrow points in 8 directions (ASCII and UTF-8). */
Test(render, minimap_arrow_in_eight_directions)
{
    struct map m = grid(5, 5,
                        "#####"
                        "#...#"
                        "#...#"
                        "#...#"
                        "#####");
    struct render_opts o;
    render_opts_default(&o);
    const char ascii[8] = {'>', '\\', 'v', '/', '<', '\\', '^', '/'};
    const uint32_t utf8[8] = {0x2192, 0x2198, 0x2193, 0x2199,
                              0x2190, 0x2196, 0x2191, 0x2197};
    for (int i = 0; i < 16; i++) {
        double deg = i * 22.5 + 0.1; /* 0, 22.5 ...: rounds to i / 2 */
        int want = ((i + 1) / 2) % 8;
        for (int u = 0; u < 2; u++) {
            struct style st = {u ? LOOK_256 : LOOK_SEED, u == 1, true};
            struct frame f;
            cr_assert_eq(frame_init(&f, 80, 24), 0);
            struct hud h = {.x = 2.5, .y = 2.5, .heading_deg = deg,
                            .fps = -1, .online = -1};
            render_hud(&o, &st, &m, &h, NULL, 0, &f);
            struct minimap_window mw;
            render_minimap_window(80, 24, HUD_MINIMAP_SMALL, 2.5, 2.5, &mw);
            int x, y;
            cr_assert(render_minimap_at(&mw, 2.5, 2.5, &x, &y));
            uint32_t got = cell_ch(frame_at(&f, x, y));
            uint32_t exp = u ? utf8[want] : (uint32_t)(unsigned char)ascii[want];
            cr_assert_eq(got, exp, "%g degrees: U+%04X, want U+%04X", deg, got,
                         exp);
            frame_free(&f);
        }
    }
    free(m.cells);
}

/* The help line drops its least important hints first and never its
 * quit key, down to the narrowest frame. */
Test(render, help_line_keeps_quit)
{
    struct map m = grid(5, 5,
                        "#####"
                        "#...#"
                        "#...#"
                        "#...#"
                        "#####");
    struct render_opts o;
    render_opts_default(&o);
    const struct hud_hint help[] = {
        {"W/S move", 1}, {"A/D turn", 2}, {",/. strafe", 5},
        {"? help", 3},   {"Q quit", 0},
    };
    for (int w = 6; w <= 80; w++) {
        struct frame f;
        cr_assert_eq(frame_init(&f, w, 12), 0);
        struct hud h = {.x = 2.5, .y = 2.5, .fps = -1, .online = -1,
                        .hints = help, .n_hints = 5};
        render_hud(&o, &SEED, &m, &h, NULL, 0, &f);
        char buf[81];
        row_text(&f, 11, buf);
        cr_assert(strstr(buf, "Q quit"), "%d columns: '%s'", w, buf);
        if (w >= 48)
            cr_assert(strstr(buf, "W/S move  A/D turn  ,/. strafe  ? help  Q quit"),
                      "%d columns: '%s'", w, buf);
        if (w < 30)
            cr_assert_null(strstr(buf, "strafe"), "%d columns", w);
        frame_free(&f);
    }
    free(m.cells);
}

/* The pointer to the nearest player: its letter, distance and an arrow
 * relative to the heading, at the right of row 1. */
Test(render, pointer_to_the_nearest_player)
{
    struct map m = grid(5, 5,
                        "#####"
                        "#...#"
                        "#...#"
                        "#...#"
                        "#####");
    struct render_opts o;
    render_opts_default(&o);
    struct frame f;
    cr_assert_eq(frame_init(&f, 80, 24), 0);
    struct hud h = {.x = 2.5, .y = 2.5, .fps = -1, .online = -1,
                    .pointer = true, .pointer_letter = 'B',
                    .pointer_dist = 23, .pointer_bearing = 90};
    render_hud(&o, &SEED, &m, &h, NULL, 0, &f);
    char buf[81];
    row_text(&f, 1, buf);
    cr_assert(strstr(buf, " B 23 > "), "'%s'", buf);
    free(m.cells);
    frame_free(&f);
}

/* --- sprites ------------------------------------------------------------------ */

/* The sprite hall of tests/golden/sprites.map, built by hand. */
static struct map hall(void)
{
    return grid(24, 9,
                "########################"
                "#......................#"
                "#......................#"
                "#......................#"
                "#......................#"
                "#......................#"
                "#.........#............#"
                "#......................#"
                "########################");
}

struct scene {
    struct style st;
    struct render_opts o;
    struct camera cam;
    struct frame f;
    struct column cols[200];
    double depth[200];
};

/* Render the hall from (x, y) facing east at w x h, with n sprites, in
 * style st. */
static void scene_in(struct scene *s, const struct style *st,
                     const struct map *m, double x, double y, int w, int h,
                     struct sprite *sp, int n)
{
    s->st = *st;
    render_opts_default(&s->o);
    camera_init(&s->cam, x, y, 1, 0, s->o.fov_deg);
    cr_assert_eq(frame_init(&s->f, w, h), 0);
    render_view(&s->o, st, m, &s->cam, s->cols, &s->f);
    render_depth(s->cols, w, s->depth);
    render_sprites(&s->o, st, &s->cam, s->depth, sp, n, &s->f);
}

static void scene(struct scene *s, const struct map *m, double x, double y,
                  int w, int h, struct sprite *sp, int n)
{
    scene_in(s, &SEED, m, x, y, w, h, sp, n);
}

static int sprite_cells(const struct frame *f, const struct frame *bare,
                        int *rows)
{
    int n = 0, top = f->h, bottom = -1;
    for (int y = 0; y < f->h; y++)
        for (int x = 0; x < f->w; x++)
            if (!cell_equal(&f->cells[y * f->w + x],
                            &bare->cells[y * f->w + x])) {
                n++;
                top = y < top ? y : top;
                bottom = y > bottom ? y : bottom;
            }
    *rows = bottom - top + 1;
    return n;
}

static bool has_letter(const struct frame *f, char letter)
{
    for (int i = 0; i < f->w * f->h; i++)
        if (cell_ch(&f->cells[i]) == (uint32_t)letter)
            return true;
    return false;
}

/*
 * A player straight ahead at 2, 5, 10 and 15 units: centred, standing on the
 * floor (its feet on the wall's bottom row at that distance), 0.9 of a
 * wall's height tall as projection says, and each nearer one taller than the
 * farther.  By hand at 120x40: a wall at z covers 51.96/z rows, the figure
 * 46.8/z rows and 51.96/z columns: at 15 units 3.1 rows, too small (under 4)
 * to carry its letter on the chest, so it is drawn as its letter; at 10
 * units 4.7 rows and 5.2 columns, enough.
 */
Test(render, sprite_straight_ahead_at_2_5_and_10_units)
{
    struct map m = hall();
    int last_rows = 1000;
    double dists[] = {2, 5, 10, 15};
    for (int i = 0; i < 4; i++) {
        struct scene bare, s;
        scene(&bare, &m, 1.5, 4.5, 120, 40, NULL, 0);
        struct sprite sp = {.x = 1.5 + dists[i], .y = 4.5, .letter = 'B'};
        scene(&s, &m, 1.5, 4.5, 120, 40, &sp, 1);
        struct sprite_box b;
        cr_assert(sprite_project(&s.o, &s.cam, 120, 40, sp.x, sp.y, &b));
        cr_assert_float_eq(b.depth, dists[i], 1e-12);
        cr_assert_float_eq((b.left + b.right) / 2, 60.0, 1e-9, "centred");
        /* By hand: a wall at distance z covers 120 / (2 tan 30 z 2) rows. */
        double rows = 120 / (4 * tan(3.14159265358979323846 / 6) * dists[i]);
        cr_assert_float_eq(b.bottom, 20 + rows / 2, 1e-9, "on the floor");
        cr_assert_float_eq(b.bottom - b.top, 0.9 * rows, 1e-9);
        int wall_top, wall_bottom;
        render_wall_rows(&s.o, 120, 40, dists[i], &wall_top, &wall_bottom);
        cr_assert_eq(b.y1, wall_bottom, "feet on the wall's bottom row");
        cr_assert(sp.drawn);
        int h;
        int cells = sprite_cells(&s.f, &bare.f, &h);
        cr_assert_gt(cells, 0);
        cr_assert_lt(h, last_rows, "%g units: %d rows, nearer had %d",
                     dists[i], h, last_rows);
        last_rows = h;
        /* the letter wherever the figure is drawn: on its chest, or the
         * whole figure when it is too small for that */
        cr_assert(has_letter(&s.f, 'B'), "no letter at %g units", dists[i]);
        frame_free(&bare.f);
        frame_free(&s.f);
    }
    free(m.cells);
}

/* Behind the pillar: the frame is exactly the frame without it. */
Test(render, sprite_fully_behind_a_wall_is_not_drawn)
{
    struct map m = hall();
    struct scene bare, s;
    scene(&bare, &m, 7.5, 6.5, 80, 24, NULL, 0);
    struct sprite sp = {.x = 13.5, .y = 6.5, .letter = 'B'};
    scene(&s, &m, 7.5, 6.5, 80, 24, &sp, 1);
    cr_assert(frame_equal(&s.f, &bare.f));
    cr_assert_not(sp.drawn);
    cr_assert_not(sprite_visible(&s.o, &SEED, &s.cam, s.depth, 80, 24, 13.5,
                                 6.5));
    frame_free(&bare.f);
    frame_free(&s.f);
    free(m.cells);
}

/* At the pillar's edge: drawn exactly in the columns where the wall is
 * farther than the sprite, and some columns are hidden. */
Test(render, sprite_half_hidden_by_a_wall_edge)
{
    struct map m = hall();
    struct scene bare, s;
    scene(&bare, &m, 7.5, 6.5, 80, 24, NULL, 0);
    struct sprite sp = {.x = 13.5, .y = 7.7, .letter = 'B'};
    scene(&s, &m, 7.5, 6.5, 80, 24, &sp, 1);
    struct sprite_box b;
    cr_assert(sprite_project(&s.o, &s.cam, 80, 24, sp.x, sp.y, &b));
    int shown = 0, hidden = 0;
    for (int x = b.x0; x <= b.x1; x++) {
        bool changed = false;
        for (int y = 0; y < 24; y++)
            changed |= !cell_equal(frame_at(&s.f, x, y),
                                   frame_at(&bare.f, x, y));
        bool open = s.cols[x].depth > b.depth;
        cr_assert(!changed || open, "column %d drawn over a nearer wall", x);
        shown += changed;
        hidden += !open;
    }
    cr_assert_gt(shown, 0);
    cr_assert_gt(hidden, 0);
    for (int x = 0; x < 80; x++)
        if (x < b.x0 || x > b.x1)
            for (int y = 0; y < 24; y++)
                cr_assert(cell_equal(frame_at(&s.f, x, y),
                                     frame_at(&bare.f, x, y)));
    frame_free(&bare.f);
    frame_free(&s.f);
    free(m.cells);
}

/* Two overlapping: the near one looks exactly as if it were alone, in
 * whatever order they are given. */
Test(render, near_sprite_covers_far_one_in_any_order)
{
    struct map m = hall();
    /* colour numbers 1 and 2: SGR 32 and 33 in the seed look */
    struct sprite near = {.x = 5.5, .y = 4.4, .letter = 'C', .id = 2,
                          .colour = 1};
    struct sprite far = {.x = 8.5, .y = 4.7, .letter = 'B', .id = 1,
                         .colour = 2};
    struct sprite alone[1] = {near}, ab[2] = {near, far}, ba[2] = {far, near};
    struct scene s1, s2, s3;
    scene(&s1, &m, 1.5, 4.5, 80, 24, alone, 1);
    scene(&s2, &m, 1.5, 4.5, 80, 24, ab, 2);
    scene(&s3, &m, 1.5, 4.5, 80, 24, ba, 2);
    cr_assert(frame_equal(&s2.f, &s3.f), "order matters");
    int far_cells = 0;
    for (int i = 0; i < 80 * 24; i++) {
        if (s1.f.cells[i].fg == COLOR_INDEX(2))
            cr_assert(cell_equal(&s2.f.cells[i], &s1.f.cells[i]),
                      "the far one shows through the near one");
        far_cells += s2.f.cells[i].fg == COLOR_INDEX(3);
    }
    cr_assert_gt(far_cells, 0, "the far one is partly visible");
    cr_assert(ab[0].depth > ab[1].depth, "sorted far to near");
    frame_free(&s1.f);
    frame_free(&s2.f);
    frame_free(&s3.f);
    free(m.cells);
}

/* Many in view, on both sides of render_sprites()'s insertion-sort limit
 * (24): the same frame and the same far-to-near array whatever order they
 * are given in, equal depths included (then by id). */
Test(render, many_sprites_sort_the_same_in_any_order)
{
    struct map m = hall();
    const int counts[] = {3, 24, 25, 60};
    for (size_t k = 0; k < sizeof counts / sizeof counts[0]; k++) {
        int n = counts[k];
        struct sprite a[60], b[60];
        for (int i = 0; i < n; i++) {
            /* pairs at the same depth (same x), mirrored across the axis */
            double x = 3.5 + (i / 2) % 15 * 1.0;
            double y = 4.5 + (i % 2 ? 1 : -1) * (0.3 + 0.1 * (i % 5));
            a[i] = (struct sprite){.x = x, .y = y, .letter = 'A' + i % 26,
                                   .id = i, .colour = i};
        }
        /* a fixed shuffle of a: i -> (7i + 3) mod n is a permutation, as
         * 7 and n are coprime */
        cr_assert_neq(n % 7, 0);
        for (int i = 0; i < n; i++)
            b[i] = a[(i * 7 + 3) % n];
        struct scene s1, s2;
        scene(&s1, &m, 1.5, 4.5, 80, 24, a, n);
        scene(&s2, &m, 1.5, 4.5, 80, 24, b, n);
        cr_assert(frame_equal(&s1.f, &s2.f), "%d sprites: order matters", n);
        int live = 0;
        for (int i = 0; i < n && a[i].depth >= 0; i++, live++) {
            cr_assert_eq(a[i].id, b[i].id, "%d sprites: slot %d", n, i);
            if (i > 0)
                cr_assert(a[i - 1].depth > a[i].depth ||
                              (a[i - 1].depth == a[i].depth &&
                               a[i - 1].id < a[i].id),
                          "%d sprites: not far to near at %d", n, i);
        }
        cr_assert_gt(live, n / 2, "%d sprites: most in view", n);
        frame_free(&s1.f);
        frame_free(&s2.f);
    }
    free(m.cells);
}

/* Just outside the field of view: nothing; just inside: drawn.  Beyond the
 * view depth or behind the camera: nothing. */
Test(render, sprites_outside_the_view_cost_nothing)
{
    struct map m = hall();
    struct scene bare;
    scene(&bare, &m, 1.5, 4.5, 80, 24, NULL, 0);
    /* At depth 4 the view's edge is 4 tan 30 = 2.309 to the side; the
     * figure is 0.25 wide each way, so its edge clears the view at 2.559. */
    struct sprite out[] = {
        {.x = 5.5, .y = 4.5 + 2.6, .letter = 'B'},
        {.x = 5.5, .y = 4.5 - 2.6, .letter = 'C'},
        {.x = 0.5, .y = 4.5, .letter = 'D'},   /* behind */
        {.x = 18.6, .y = 4.5, .letter = 'E'},  /* 17.1 > 16 deep */
    };
    struct scene s;
    scene(&s, &m, 1.5, 4.5, 80, 24, out, 4);
    cr_assert(frame_equal(&s.f, &bare.f));
    struct sprite_box b;
    for (int i = 0; i < 4; i++)
        cr_assert_not(sprite_project(&s.o, &s.cam, 80, 24, out[i].x, out[i].y,
                                     &b), "sprite %d projected", i);
    struct sprite in = {.x = 5.5, .y = 4.5 + 2.45, .letter = 'B'};
    struct scene s2;
    scene(&s2, &m, 1.5, 4.5, 80, 24, &in, 1);
    cr_assert(in.drawn, "just inside the view");
    frame_free(&bare.f);
    frame_free(&s.f);
    frame_free(&s2.f);
    free(m.cells);
}

/* sprite_visible() (the server's "can this player show?") agrees with what
 * render_sprites() draws, over random poses on the built-in map, in the
 * seed's cells and in half-block pixels. */
static void visible_agrees(const struct style *st)
{
    struct map m;
    char err[MAP_ERR_MAX];
    cr_assert_eq(map_load_default(&m, err, sizeof err), 0, "%s", err);
    struct render_opts o;
    render_opts_default(&o);
    struct frame f;
    struct column cols[100];
    cr_assert_eq(frame_init(&f, 100, 30), 0);
    unsigned long long r = 12345;
    int seen = 0;
    for (int k = 0; k < 5000; k++) {
        double v[5];
        for (int i = 0; i < 5; i++) {
            r = r * 6364136223846793005ULL + 1442695040888963407ULL;
            v[i] = (double)(r >> 11) / 9007199254740992.0;
        }
        double x = 1 + v[0] * 38, y = 1 + v[1] * 26;
        double sx = x + (v[2] - 0.5) * 8, sy = y + (v[3] - 0.5) * 8;
        if (map_is_wall(&m, (long)floor(x), (long)floor(y)))
            continue;
        struct camera cam;
        double dx, dy;
        angle_dir_deg(v[4] * 360, &dx, &dy);
        camera_init(&cam, x, y, dx, dy, o.fov_deg);
        render_view(&o, st, &m, &cam, cols, &f);
        struct frame bare;
        cr_assert_eq(frame_init(&bare, 100, 30), 0);
        frame_copy(&bare, &f);
        struct sprite sp = {.x = sx, .y = sy, .letter = 'B'};
        double depth[100];
        render_depth(cols, 100, depth);
        render_sprites(&o, st, &cam, depth, &sp, 1, &f);
        cr_assert_eq(sprite_visible(&o, st, &cam, depth, 100, 30, sx, sy),
                     sp.drawn, "pose %d", k);
        cr_assert_eq(sp.drawn, !frame_equal(&bare, &f),
                     "drawn is what changed the frame, pose %d", k);
        frame_free(&bare);
        seen += sp.drawn;
    }
    cr_assert_gt(seen, 100, "too few visible cases (%d) to mean much", seen);
    frame_free(&f);
    map_free(&m);
}

Test(render, sprite_visible_agrees_with_drawing)
{
    visible_agrees(&STYLES[0]);
}

Test(render, sprite_visible_agrees_with_drawing_in_half_blocks)
{
    visible_agrees(&STYLES[3]);
}

/* --- looks ------------------------------------------------------------------- */

/* Seen head-on from each of the four sides, a pillar's face shows its
 * texture left to right: the texture column never decreases from one screen
 * column to the next on the same face (a mirrored face would decrease). */
Test(render, textures_read_left_to_right_from_every_side)
{
    struct map m = grid(7, 7,
                        "#######"
                        "#.....#"
                        "#.....#"
                        "#..#..#"
                        "#.....#"
                        "#.....#"
                        "#######");
    struct render_opts o;
    render_opts_default(&o);
    o.fov_deg = 40; /* the face fills most of the view */
    const struct {
        double x, y, deg;
    } eye[] = {{1.5, 3.5, 0}, {5.5, 3.5, 180}, {3.5, 1.5, 90}, {3.5, 5.5, 270}};
    struct frame f;
    struct column cols[160];
    cr_assert_eq(frame_init(&f, 160, 40), 0);
    for (int k = 0; k < 4; k++) {
        view(&o, &m, eye[k].x, eye[k].y, eye[k].deg, &f, cols);
        int last = -1, seen = 0;
        for (int c = 0; c < 160; c++) {
            const struct ray_hit *h = &cols[c].hit;
            if (!h->hit || h->cell_x != 3 || h->cell_y != 3)
                continue;
            int tx = look_tex_column(h->offset, h->side == SIDE_X,
                                     h->side == SIDE_X ? cols[c].ray_dx
                                                       : cols[c].ray_dy);
            cr_assert_geq(tx, last, "side %d: column %d goes back (%d < %d)",
                          k, c, tx, last);
            last = tx;
            seen++;
        }
        cr_assert_gt(seen, 40, "side %d: the pillar fills the view", k);
        cr_assert_eq(last, LOOK_TEX - 1, "side %d: the whole texture", k);
    }
    frame_free(&f);
    free(m.cells);
}

/* Pixel rows of wall in column c of a half-block frame (2 per space cell on
 * a wall colour, 1 per half block). */
static int wall_pixels(struct frame *f, int c, uint32_t ceiling, uint32_t floor)
{
    int n = 0;
    for (int y = 0; y < f->h; y++) {
        const struct cell *cl = frame_at(f, c, y);
        uint32_t up = cell_ch(cl) == GLYPH_UPPER_HALF ? cl->fg : cl->bg;
        uint32_t lo = cell_ch(cl) == GLYPH_LOWER_HALF ? cl->fg : cl->bg;
        n += up != ceiling && up != floor;
        n += lo != ceiling && lo != floor;
    }
    return n;
}

/* In the half-block looks a pixel is as wide as it is tall: a unit face
 * straight ahead spans as many pixel rows as columns (flat-shaded, so the
 * wall's colour differs from floor and ceiling everywhere). */
Test(render, half_blocks_keep_a_cube_a_cube)
{
    struct map m = grid(9, 9,
                        "#########"
                        "#.......#"
                        "#.......#"
                        "#.......#"
                        "#...#...#"
                        "#.......#"
                        "#.......#"
                        "#.......#"
                        "#########");
    struct render_opts o;
    render_opts_default(&o);
    o.edge_width = 0;
    const struct style st = {LOOK_TRUECOLOR, true, false};
    struct frame f;
    struct column cols[200];
    cr_assert_eq(frame_init(&f, 200, 100), 0);
    view_in(&o, &st, &m, 1.5, 4.5, 0, &f, cols);
    int ncols = 0;
    for (int c = 0; c < 200; c++)
        ncols += cols[c].hit.hit && cols[c].hit.cell_x == 4 &&
                 cols[c].hit.cell_y == 4 && cols[c].hit.side == SIDE_X;
    /* the backdrop's colours in the rows just above and below the wall */
    const struct cell *top = frame_at(&f, 100, 0), *bottom = frame_at(&f, 100, 99);
    int rows = wall_pixels(&f, 100, top->bg, bottom->bg);
    double expect = 200 / (2 * tan(3.14159265358979323846 / 6) * 2.5);
    cr_assert(fabs(ncols - expect) <= 1.0, "%d columns, want %.2f", ncols,
              expect);
    cr_assert(fabs(rows - expect) <= 1.0, "%d pixel rows, want %.2f", rows,
              expect);
    frame_free(&f);
    free(m.cells);
}

/* Channel sum of a colour of the truecolor look. */
static int brightness(uint32_t c)
{
    return color_r(c) + color_g(c) + color_b(c);
}

/* The tables: every band at most as bright as the one before, y faces
 * darker than x faces, far bands untextured; each look in its own colour
 * space. */
Test(render, look_tables)
{
    struct render_opts o;
    render_opts_default(&o);
    const struct look_colors *tc = &o.looks.c[LOOK_TRUECOLOR];
    for (int s = 0; s < LOOK_SURFACES; s++)
        for (int b = 0; b < LOOK_BANDS; b++) {
            for (int t = 0; t < LOOK_TONES; t++) {
                cr_assert_lt(brightness(tc->wall[s][1][b][t]),
                             brightness(tc->wall[s][0][b][t]) + 1,
                             "y face not darker: surface %d band %d", s, b);
                if (b > 0 && b < 4) /* (from band 4 every tone is the middle one) */
                    cr_assert_leq(brightness(tc->wall[s][0][b][t]),
                                  brightness(tc->wall[s][0][b - 1][t]));
            }
            if (b > 0)
                cr_assert_leq(brightness(tc->flat[s][0][b]),
                              brightness(tc->flat[s][0][b - 1]));
            if (b >= 4)
                cr_assert_eq(tc->wall[s][0][b][0], tc->wall[s][0][b][3],
                             "band %d is flat", b);
        }
    for (int s = 0; s < LOOK_SURFACES; s++)
        for (int f = 0; f < 2; f++)
            for (int b = 0; b < LOOK_BANDS; b++) {
                uint32_t c256 = o.looks.c[LOOK_256].wall[s][f][b][2];
                uint32_t c16 = o.looks.c[LOOK_ANSI16].wall[s][f][b][2];
                cr_assert_eq(color_kind(c256), COLOR_KIND_INDEX);
                cr_assert_geq(color_index(c256), 16);
                cr_assert_eq(color_kind(c16), COLOR_KIND_INDEX);
                cr_assert_lt(color_index(c16), 16);
                cr_assert_eq(color_kind(tc->wall[s][f][b][2]), COLOR_KIND_RGB);
                cr_assert_eq(o.looks.c[LOOK_SEED].wall[s][f][b][2],
                             COLOR_DEFAULT);
            }
    cr_assert_str_eq(look_name(LOOK_256), "256");
    enum look l;
    cr_assert(look_from_name("truecolor", &l) && l == LOOK_TRUECOLOR);
    cr_assert_not(look_from_name("vga", &l));
    cr_assert_eq(look_band(0), 0);
    cr_assert_eq(look_band(1e9), LOOK_BANDS - 1);
}

/* The flat look (half blocks, textures off) draws no tile edges: a long
 * wall of many tiles is one colour per face and distance band, so every
 * pixel of a column's wall is that column's flat colour (a tile edge
 * would be a column of the darkest tone, a band edge more on the wire). */
Test(render, flat_look_has_no_tile_edges)
{
    struct map m = grid(24, 5, "########################"
                               "#......................#"
                               "#......................#"
                               "#......................#"
                               "########################");
    struct render_opts o;
    render_opts_default(&o);
    const struct style flat = {LOOK_256, true, false};
    const struct look_colors *lc = &o.looks.c[LOOK_256];
    struct frame f;
    cr_assert_eq(frame_init(&f, 120, 40), 0);
    struct column cols[120];
    int walls = 0;
    for (int deg = -80; deg <= 80; deg += 20) {
        view_in(&o, &flat, &m, 2.5, 2.5, deg, &f, cols);
        for (int x = 0; x < f.w; x++) {
            const struct column *c = &cols[x];
            if (!c->hit.hit)
                continue;
            uint32_t want = lc->flat[c->surface][c->hit.side]
                                    [look_band(c->hit.dist)];
            /* the wall's rows of cells (render_cast's, which are not quite
             * the pixel rows of the fill), but for the one at either end */
            for (int y = c->top + 1; y < c->bottom; y++) {
                const struct cell *cell = frame_at(&f, x, y);
                cr_assert_eq(cell->bg, want, "%d deg, column %d row %d", deg,
                             x, y);
                cr_assert_eq(cell_ch(cell), (uint32_t)' ');
                walls++;
            }
        }
    }
    cr_assert_gt(walls, 1000);
    frame_free(&f);
    free(m.cells);
}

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

#include "w3d/angle.h"
#include "w3d/frame.h"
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

static void view(const struct render_opts *o, const struct map *m, double x,
                 double y, double deg, struct frame *f, struct column *cols)
{
    struct camera cam;
    double dx, dy;
    angle_dir_deg(deg, &dx, &dy);
    camera_init(&cam, x, y, dx, dy, o->fov_deg);
    render_view(o, m, &cam, cols, f);
}

/* --- golden frames -------------------------------------------------------- */

/* Each tests/golden/NAME.txt holds on its first line the w3d-render flags
 * that made it ("args: --pos X,Y --heading DEG"), then the 120x40 frame.
 * `make golden` remakes every file from its first line. */
Test(render, golden_frames)
{
    struct map m;
    char err[MAP_ERR_MAX];
    cr_assert_eq(map_load_default(&m, err, sizeof err), 0, "%s", err);
    struct render_opts o;
    render_opts_default(&o);
    struct frame f;
    struct column cols[120];
    cr_assert_eq(frame_init(&f, 120, 40), 0);
    DIR *dir = opendir("tests/golden");
    cr_assert(dir, "run from the repository root");
    int files = 0;
    struct dirent *e;
    while ((e = readdir(dir))) {
        size_t len = strlen(e->d_name);
        if (len < 5 || strcmp(e->d_name + len - 4, ".txt") != 0)
            continue;
        char path[300], line[256];
        snprintf(path, sizeof path, "tests/golden/%s", e->d_name);
        FILE *fp = fopen(path, "r");
        cr_assert(fp, "cannot open %s", path);
        double x, y, heading;
        cr_assert(fgets(line, sizeof line, fp) &&
                      sscanf(line, "args: --pos %lf,%lf --heading %lf", &x,
                             &y, &heading) == 3,
                  "%s: first line must be 'args: --pos X,Y --heading DEG'",
                  path);
        view(&o, &m, x, y, heading, &f, cols);
        struct hud hud = {.x = x, .y = y, .heading_deg = heading,
                          .fps = -1, .online = -1};
        render_hud(&m, &hud, NULL, -1, &f);
        for (int r = 0; r < f.h; r++) {
            cr_assert(fgets(line, sizeof line, fp), "%s: short file", path);
            line[strcspn(line, "\n")] = 0;
            char got[121];
            for (int c = 0; c < f.w; c++)
                got[c] = frame_at(&f, c, r)->ch;
            got[f.w] = 0;
            cr_assert_str_eq(got, line, "%s: row %d differs", path, r);
        }
        cr_assert_not(fgets(line, sizeof line, fp), "%s: long file", path);
        fclose(fp);
        files++;
    }
    closedir(dir);
    cr_assert_geq(files, 3, "want at least three golden frames");
    frame_free(&f);
    map_free(&m);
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
    /* 1e-12 from the face x = 4, and exactly on it. */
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
            cr_assert_eq(frame_at(&f, x, y)->ch,
                         frame_at(&f, f.w - 1 - x, y)->ch,
                         "(%d,%d) vs its mirror", x, y);
    frame_free(&f);
    free(m.cells);
}

/* --- bounds: every size, guarded ------------------------------------------ */

enum { GUARD = 64 };

/* Render view + HUD into a w x h frame whose cells sit between two guard
 * zones, then check the guards and that every cell is printable. */
static void guarded(const struct map *m, const struct world *world, int w,
                    int h, double x, double y, double deg)
{
    size_t n = (size_t)w * (size_t)h;
    struct cell *mem = malloc((n + 2 * GUARD) * sizeof *mem);
    struct column *cols = malloc((size_t)w * sizeof *cols);
    cr_assert(mem && cols);
    memset(mem, 0xA5, (n + 2 * GUARD) * sizeof *mem);
    struct frame f = {.w = w, .h = h, .cells = mem + GUARD};
    struct render_opts o;
    render_opts_default(&o);
    view(&o, m, x, y, deg, &f, cols);
    struct hud hud = {.x = x, .y = y, .heading_deg = deg, .letter = 'A',
                      .fps = 30, .online = 3, .message = "B joined",
                      .help = "W/S move  A/D turn  Q quit"};
    render_hud(m, &hud, world, 0, &f);
    unsigned char *g = (unsigned char *)mem;
    for (size_t i = 0; i < GUARD * sizeof *mem; i++) {
        cr_assert_eq(g[i], 0xA5, "write before a %dx%d frame", w, h);
        cr_assert_eq(((unsigned char *)(mem + GUARD + n))[i], 0xA5,
                     "write after a %dx%d frame", w, h);
    }
    for (size_t i = 0; i < n; i++)
        cr_assert(f.cells[i].ch >= 0x20 && f.cells[i].ch < 0x7f &&
                      (f.cells[i].attr & ~ATTR_MASK) == 0,
                  "bad cell %zu in %dx%d", i, w, h);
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
    for (int s = 1; s <= 300; s++) {
        guarded(&m, &world, s, 1, p->x, p->y, 10);
        guarded(&m, &world, 1, s, p->x, p->y, 100);
        guarded(&m, &world, s, 3, p->x, p->y, 190);
        guarded(&m, &world, 3, s, p->x, p->y, 280);
        guarded(&m, &world, s, (s * 7) % 300 + 1, p->x, p->y, s * 1.3);
    }
    for (int s = 1; s <= 200; s += 7)
        guarded(&m, &world, s, s, p->x, p->y, s);
    /* A pose outside the map and inside a wall must not break the HUD. */
    guarded(&m, &world, 80, 24, -1e300, 1e300, 45);
    guarded(&m, &world, 80, 24, 0.5, 0.5, 45);
    world_free(&world);
    map_free(&m);
}

Test(render, a_1000x1000_frame)
{
    struct map m;
    char err[MAP_ERR_MAX];
    cr_assert_eq(map_load_default(&m, err, sizeof err), 0, "%s", err);
    guarded(&m, NULL, 1000, 1000, 24.5, 7.5, 200);
    map_free(&m);
}

/* --- the HUD ---------------------------------------------------------------- */

static const char *row_text(struct frame *f, int y, char *buf)
{
    for (int x = 0; x < f->w; x++)
        buf[x] = frame_at(f, x, y)->ch;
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
    int a = world_join(&world), b = world_join(&world);
    cr_assert(a >= 0 && b >= 0);
    world.players[a].x = 2.5;
    world.players[a].y = 3.5;
    world.players[b].x = 5.5;
    world.players[b].y = 2.5;
    struct frame f;
    cr_assert_eq(frame_init(&f, 80, 24), 0);
    struct hud hud = {.x = 2.5, .y = 3.5, .heading_deg = 90, .letter = 'A',
                      .fps = 29.6, .online = 2, .message = "B joined",
                      .help = "Q quit"};
    render_hud(&m, &hud, &world, a, &f);
    char buf[81];
    cr_assert(strstr(row_text(&f, 0, buf),
                     "Player A | X=2.50 Y=3.50 Heading=90.0 | FPS=30 | "
                     "Online=2"),
              "stats: '%s'", buf);
    cr_assert_eq(frame_at(&f, 0, 0)->attr, ATTR_REVERSE);
    struct rect r;
    render_minimap_rect(80, 24, &r);
    cr_assert_eq(r.w, 21);
    cr_assert_eq(r.h, 11);
    int cx = r.x + r.w / 2, cy = r.y + r.h / 2;
    cr_assert_eq(frame_at(&f, cx, cy)->ch, 'v', "heading 90 faces south");
    cr_assert_eq(frame_at(&f, cx + 3, cy - 1)->ch, 'B');
    cr_assert_eq(frame_at(&f, cx - 2, cy)->ch, '#', "west wall of the room");
    cr_assert_eq(frame_at(&f, cx - 3, cy)->ch, ' ', "outside the map");
    cr_assert(render_minimap_shows(80, 24, 2.5, 3.5, 5.5, 2.5));
    cr_assert_not(render_minimap_shows(80, 24, 2.5, 3.5, 13.5, 3.5));
    cr_assert_not(render_minimap_shows(80, 24, 2.5, 3.5, 2.5, 9.5));
    cr_assert(strstr(row_text(&f, 22, buf), " B joined "));
    cr_assert(strstr(row_text(&f, 23, buf), "Q quit"));
    /* Too small for a minimap: nothing drawn there, and no crash. */
    render_minimap_rect(12, 5, &r);
    cr_assert_eq(r.w, 0);
    world_free(&world);
    frame_free(&f);
    free(m.cells);
}

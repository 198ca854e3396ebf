/*
 * test_door_render.c - how doors are drawn.
 *
 * Golden frames pin a door closed, half open and open in the seed look and
 * the 256-colour look (tests/golden/door-*.txt on tests/golden/door-room.map,
 * made by w3d-render; `make golden` remakes them).  The other tests check
 * what does not come from the code's own output:
 *
 *  - the seed look draws a door's closed part with the door characters and
 *    everything else as before: a fully open door gives exactly the frame
 *    of the same map with floor in the door's cell;
 *  - a door's texture slides with the door: worked out by hand for a view
 *    square onto the door with a 90-degree field of view, where one screen
 *    column is one texel;
 *  - tile edges at both ends of a door's closed part;
 *  - doors and jambs have colours of their own in every colour look.
 */
#include <criterion/criterion.h>
#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "w3d/angle.h"
#include "w3d/door.h"
#include "w3d/frame.h"
#include "w3d/look.h"
#include "w3d/map.h"
#include "w3d/render.h"

static const char *const room_map = "tests/golden/door-room.map";

/* The door of door-room.map: cell (6,3), between walls north and south. */
enum { DOOR_X = 6, DOOR_Y = 3 };

static const struct style SEED = {LOOK_SEED, false, true};
static const struct style HALF_256 = {LOOK_256, true, true};

static void load(struct map *m)
{
    char err[MAP_ERR_MAX];
    cr_assert_eq(map_load(m, room_map, err, sizeof err), 0,
                 "%s (run from the repository root)", err);
    cr_assert_eq(m->door_count, 1);
    cr_assert(map_is_door(m, DOOR_X, DOOR_Y));
    cr_assert_not(map_door_we(m, DOOR_X, DOOR_Y));
}

/* Render the view from (x, y) facing deg into f, the door pos open. */
static void view(struct render_opts *o, const struct style *st,
                 const struct map *m, int pos, double x, double y, double deg,
                 struct frame *f, struct column *cols)
{
    struct door doors[1] = {{.pos = pos}};
    o->doors = m->door_count ? doors : NULL;
    struct camera cam;
    double dx, dy;
    angle_dir_deg(deg, &dx, &dy);
    camera_init(&cam, x, y, dx, dy, o->fov_deg);
    render_view(o, st, m, &cam, cols, f);
    o->doors = NULL;
}

static char ch_at(struct frame *f, int x, int y)
{
    uint32_t c = cell_ch(frame_at(f, x, y));
    return c < 0x80 ? (char)c : '?';
}

/* --- golden frames -------------------------------------------------------- */

/* One golden file: its first line "args: FLAGS" for w3d-render, then the
 * output.  Returns the output's rows read (for the caller's comparisons)
 * into rows[] (each up to 1200 bytes), n at most max. */
static int check_golden(const char *path, char (*rows)[1200], int max)
{
    const char *build = getenv("W3D_BUILD");
    char line[1200], cmd[1600], got[1200];
    FILE *fp = fopen(path, "r");
    cr_assert(fp, "cannot open %s", path);
    cr_assert(fgets(line, sizeof line, fp) && strncmp(line, "args: ", 6) == 0,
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
        if (row < max)
            memcpy(rows[row], line, sizeof line);
        row++;
    }
    cr_assert_not(fgets(got, sizeof got, out), "%s: output is longer", path);
    cr_assert_eq(pclose(out), 0, "%s: w3d-render failed", cmd);
    fclose(fp);
    return row < max ? row : max;
}

/* The seed frames are 80x24: the rows of the three states. */
static char frames[3][24][1200];

/* Every tests/golden/door-*.txt matches w3d-render's output, and the three
 * states of each look differ from each other where the door is. */
Test(door_render, golden_frames)
{
    static const char *const seed[3] = {"door-closed", "door-half",
                                        "door-open"};
    static const char *const c256[3] = {"door-closed-256", "door-half-256",
                                        "door-open-256"};
    static char rows256[3][24][1200];
    char path[300];
    for (int s = 0; s < 3; s++) {
        snprintf(path, sizeof path, "tests/golden/%s.txt", seed[s]);
        cr_assert_eq(check_golden(path, frames[s], 24), 24, "%s", path);
        snprintf(path, sizeof path, "tests/golden/%s.txt", c256[s]);
        cr_assert_geq(check_golden(path, rows256[s], 24), 24, "%s", path);
    }
    /* the middle row, through the door: door characters closed, fewer
     * half open, none open (the brick pillar beyond shows instead) */
    int door_chars[3] = {0, 0, 0};
    for (int s = 0; s < 3; s++)
        for (const char *p = frames[s][12]; *p; p++)
            door_chars[s] += *p == 'H' || *p == 'h';
    cr_assert_gt(door_chars[0], door_chars[1]);
    cr_assert_gt(door_chars[1], 0);
    cr_assert_eq(door_chars[2], 0);
    for (int s = 0; s < 3; s++)
        for (int t = s + 1; t < 3; t++)
            cr_assert(memcmp(rows256[s], rows256[t], sizeof rows256[s]) != 0,
                      "%s and %s are the same", c256[s], c256[t]);

    /* and no other door-*.txt lies around unchecked */
    DIR *dir = opendir("tests/golden");
    cr_assert(dir);
    struct dirent *e;
    int files = 0;
    while ((e = readdir(dir))) {
        size_t len = strlen(e->d_name);
        if (strncmp(e->d_name, "door-", 5) != 0 || len < 5 ||
            strcmp(e->d_name + len - 4, ".txt") != 0)
            continue;
        snprintf(path, sizeof path, "tests/golden/%s", e->d_name);
        check_golden(path, NULL, 0);
        files++;
    }
    closedir(dir);
    cr_assert_geq(files, 6);
}

/* --- the seed look ----------------------------------------------------------- */

/* The door ramp shares no character with the wall ramp, the floor or the
 * blanks, so a door always reads as a door. */
Test(door_render, door_characters_are_their_own)
{
    struct render_opts o;
    render_opts_default(&o);
    const struct palette *p = &o.pal;
    for (int i = 0; i < 4; i++) {
        cr_assert_neq(p->door[i], ' ');
        cr_assert_neq(p->door[i], p->edge);
        cr_assert_neq(p->door[i], p->ceiling);
        cr_assert_null(strchr(p->wall, p->door[i]), "'%c' is a wall's too",
                       p->door[i]);
        cr_assert_null(strchr(p->floor, p->door[i]), "'%c' is the floor's",
                       p->door[i]);
    }
}

/* From many poses in both rooms and in the doorway, at several door
 * positions: a column whose ray hits the door's closed part shows door
 * characters (or a tile edge) on its wall rows, every other column wall
 * characters, and the surfaces are the door's and the jamb's. */
Test(door_render, seed_door_columns)
{
    struct map m;
    load(&m);
    struct render_opts o;
    render_opts_default(&o);
    const struct palette *p = &o.pal;
    struct frame f;
    cr_assert_eq(frame_init(&f, 80, 24), 0);
    struct column cols[80];
    static const double poses[][3] = {
        {4.5, 3.5, 0},   {2.5, 1.5, 20},  {5.5, 5.5, 330}, {3.0, 3.2, 10},
        {9.5, 3.5, 180}, {12.5, 1.5, 200}, {8.0, 5.0, 150}, {6.5, 3.5, 0},
        {6.2, 3.9, 80},  {6.5, 3.5, 270}, {1.5, 3.5, 0},  {12.5, 3.5, 180},
    };
    static const int positions[] = {0, DOOR_STEPS / 8, DOOR_STEPS / 2,
                                    DOOR_STEPS - 1, DOOR_STEPS};
    int door_cols = 0, jamb_cols = 0;
    for (size_t i = 0; i < sizeof poses / sizeof poses[0]; i++)
        for (size_t k = 0; k < sizeof positions / sizeof positions[0]; k++) {
            view(&o, &SEED, &m, positions[k], poses[i][0], poses[i][1],
                 poses[i][2], &f, cols);
            for (int x = 0; x < f.w; x++) {
                const struct column *c = &cols[x];
                if (!c->hit.hit || c->top > c->bottom)
                    continue;
                int shade = palette_shade(p->wall_max, c->hit.dist);
                char got = ch_at(&f, x, (c->top + c->bottom) / 2);
                if (c->hit.door) {
                    door_cols++;
                    cr_assert_eq(c->surface, LOOK_SURF_DOOR);
                    cr_assert(got == p->door[shade] || got == p->edge,
                              "pose %zu pos %d col %d: '%c'", i, positions[k],
                              x, got);
                } else {
                    int mat = map_material(&m, c->hit.cell_x, c->hit.cell_y);
                    cr_assert_eq(c->surface,
                                 c->hit.jamb ? LOOK_SURF_JAMB : mat - 1);
                    jamb_cols += c->hit.jamb;
                    cr_assert(got == p->wall[shade] || got == p->edge,
                              "pose %zu pos %d col %d: '%c'", i, positions[k],
                              x, got);
                }
            }
        }
    cr_assert_gt(door_cols, 200);
    cr_assert_gt(jamb_cols, 20);
    frame_free(&f);
    map_free(&m);
}

/* A fully open door has no closed part: in the seed look (where a jamb is
 * drawn as the wall it is) the frame is exactly the one of the same map
 * with floor in the door's cell.  In a colour look only the jamb columns
 * differ, by colour. */
Test(door_render, open_door_is_floor_in_the_seed_look)
{
    struct map m, floor;
    load(&m);
    load(&floor);
    floor.cells[DOOR_Y * floor.w + DOOR_X] = MAP_FLOOR;
    cr_assert_eq(map_index_doors(&floor, NULL, NULL), 0);
    cr_assert_eq(floor.door_count, 0);
    struct render_opts o;
    render_opts_default(&o);
    struct frame a, b;
    cr_assert_eq(frame_init(&a, 97, 31), 0);
    cr_assert_eq(frame_init(&b, 97, 31), 0);
    struct column ca[97], cb[97];
    const struct style ascii256 = {LOOK_256, false, true};
    int differ = 0;
    for (int i = 0; i < 200; i++) {
        /* poses on a lattice over both rooms and the doorway */
        double x = 1.25 + (i % 10) * 1.2, y = 1.25 + (i / 10 % 5) * 0.9;
        double deg = (i * 37) % 360;
        if (map_is_wall(&m, (long)x, (long)y))
            continue;
        view(&o, &SEED, &m, DOOR_STEPS, x, y, deg, &a, ca);
        view(&o, &SEED, &floor, 0, x, y, deg, &b, cb);
        cr_assert(frame_equal(&a, &b), "pose (%g, %g) %g", x, y, deg);
        view(&o, &ascii256, &m, DOOR_STEPS, x, y, deg, &a, ca);
        view(&o, &ascii256, &floor, 0, x, y, deg, &b, cb);
        for (int c = 0; c < a.w; c++)
            for (int r = 0; r < a.h; r++)
                if (!cell_equal(frame_at(&a, c, r), frame_at(&b, c, r))) {
                    cr_assert(ca[c].hit.jamb, "pose (%g, %g) %g col %d", x,
                              y, deg, c);
                    differ++;
                }
    }
    cr_assert_gt(differ, 0, "no jamb was ever seen");
    frame_free(&a);
    frame_free(&b);
    map_free(&m);
    map_free(&floor);
}

/*
 * The view square onto the door: from (4.5, 3.5) facing east, 2 units from
 * the plane x = 6.5, with a 90-degree field of view (tan 45 = 1) on a
 * 64-column screen.  Every column's ray has rdx = 1 and rdy = u =
 * (2c + 1 - 64) / 64, so it meets the plane at t = 2 and
 *     y = 3.5 + 2u,   offset = y - 3 - f = (2c + 1)/32 - 3/2 - f
 * which puts column c's centre in the middle of texel
 *     tx = 16 offset = c - 24 - 16 f        (robust to rounding: half a
 *                                            texel from either border)
 * and the door's closed part (offset in [0, 1 - f]) on columns
 * 24 + 16 f .. 39.  Opening the door by a quarter moves its picture by 4
 * columns: column c then shows what column c - 4 showed when it was
 * closed, row for row.
 */
static void square_view(struct render_opts *o, const struct style *st,
                        const struct map *m, int pos, struct frame *f,
                        struct column *cols)
{
    o->fov_deg = 90.0;
    view(o, st, m, pos, 4.5, 3.5, 0, f, cols);
}

Test(door_render, texture_slides_with_the_door)
{
    struct map m;
    load(&m);
    struct render_opts o;
    render_opts_default(&o);
    struct frame closed, quarter;
    cr_assert_eq(frame_init(&closed, 64, 20), 0);
    cr_assert_eq(frame_init(&quarter, 64, 20), 0);
    struct column cc[64], cq[64];
    square_view(&o, &HALF_256, &m, 0, &closed, cc);
    square_view(&o, &HALF_256, &m, DOOR_STEPS / 4, &quarter, cq);
    for (int c = 0; c < 64; c++) {
        cr_assert_eq(cc[c].hit.door, c >= 24 && c <= 39, "closed, col %d", c);
        cr_assert_eq(cq[c].hit.door, c >= 28 && c <= 39, "quarter, col %d",
                     c);
        if (cc[c].hit.door)
            cr_assert_eq(look_tex_column(cc[c].hit.offset, true,
                                         cc[c].ray_dx),
                         c - 24);
        if (cq[c].hit.door)
            cr_assert_eq(look_tex_column(cq[c].hit.offset, true,
                                         cq[c].ray_dx),
                         c - 28);
    }
    for (int c = 28; c <= 39; c++)
        for (int r = 0; r < 20; r++)
            cr_assert(cell_equal(frame_at(&quarter, c, r),
                                 frame_at(&closed, c - 4, r)),
                      "column %d row %d is not column %d's", c, r, c - 4);
    /* and the picture is the door's texture, not a wall's: its left
     * border (texel column 0) is tone 0, and the middle of its band
     * (texel row 7, 8) differs from the panel above it */
    cr_assert_eq(look_texel(LOOK_SURF_DOOR, 0, 4), 0);
    cr_assert_neq(look_texel(LOOK_SURF_DOOR, 5, 7),
                  look_texel(LOOK_SURF_DOOR, 5, 4));
    frame_free(&closed);
    frame_free(&quarter);
    map_free(&m);
}

/* The same view in the seed look with edges two columns wide (half a
 * texel's margin either side of the edge rule, see above): the tile edges
 * fall on the first and the last column of the closed part, at its
 * leading edge and where it meets the wall it slides into, closed and a
 * quarter open. */
Test(door_render, edges_at_both_ends_of_the_closed_part)
{
    struct map m;
    load(&m);
    struct render_opts o;
    render_opts_default(&o);
    o.edge_width = 2.0;
    struct frame f;
    cr_assert_eq(frame_init(&f, 64, 20), 0);
    struct column cols[64];
    for (int q = 0; q < 2; q++) {
        square_view(&o, &SEED, &m, q * DOOR_STEPS / 4, &f, cols);
        int first = 24 + 4 * q, mid = 10;
        char door = o.pal.door[palette_shade(o.pal.wall_max, 2.0)];
        cr_assert_eq(ch_at(&f, first, mid), o.pal.edge, "q %d", q);
        cr_assert_eq(ch_at(&f, 39, mid), o.pal.edge, "q %d", q);
        for (int c = first + 1; c < 39; c++)
            cr_assert_eq(ch_at(&f, c, mid), door, "q %d col %d", q, c);
    }
    frame_free(&f);
    map_free(&m);
}

/* --- colours ------------------------------------------------------------------- */

/* In every colour look, near (the first three bands, both faces), a door
 * has a colour of its own: unlike its jamb and every wall material; the
 * jamb is unlike the door and the common wall ('#', material 1). */
Test(door_render, doors_and_jambs_have_their_own_colours)
{
    struct looks l;
    look_build(&l);
    static const enum look colour[] = {LOOK_ANSI16, LOOK_256,
                                       LOOK_TRUECOLOR};
    for (size_t i = 0; i < sizeof colour / sizeof colour[0]; i++) {
        const struct look_colors *c = &l.c[colour[i]];
        for (int face = 0; face < 2; face++)
            for (int b = 0; b < 3; b++) {
                uint32_t door = c->flat[LOOK_SURF_DOOR][face][b];
                uint32_t jamb = c->flat[LOOK_SURF_JAMB][face][b];
                cr_assert_neq(door, jamb, "%s face %d band %d",
                              look_name(colour[i]), face, b);
                cr_assert_neq(jamb, c->flat[0][face][b], "%s face %d band %d",
                              look_name(colour[i]), face, b);
                for (int s = 0; s < MAP_MATERIALS; s++)
                    cr_assert_neq(door, c->flat[s][face][b],
                                  "%s: door as material %d, face %d band %d",
                                  look_name(colour[i]), s + 1, face, b);
            }
    }
    /* and textures of their own */
    for (int s = 0; s < LOOK_SURFACES; s++) {
        if (s != LOOK_SURF_DOOR)
            cr_assert_neq(strcmp(look_texture(s), look_texture(LOOK_SURF_DOOR)),
                          0);
        if (s != LOOK_SURF_JAMB)
            cr_assert_neq(strcmp(look_texture(s), look_texture(LOOK_SURF_JAMB)),
                          0);
    }
}

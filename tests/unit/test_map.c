/*
 * test_map.c - the .map parser: every map under maps/ loads, the built-in map
 * has what the design promises, and each class of bad input gets its own
 * exact message at the exact position, without ever half-loading.
 */
#include <criterion/criterion.h>

#include <dirent.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "w3d/map.h"

/* A struct map full of a recognisable pattern: a failed parse must leave
 * every byte of it as it was. */
static void poison(struct map *m)
{
    memset(m, 0xA5, sizeof *m);
}

static bool poisoned(const struct map *m)
{
    struct map p;
    poison(&p);
    return memcmp(m, &p, sizeof p) == 0;
}

/* Parse `text` (NUL-terminated here; map_parse gets its length) named "t",
 * expect failure with exactly `want`, and *m untouched. */
static void expect_error(const char *text, size_t len, const char *want)
{
    struct map m;
    char err[MAP_ERR_MAX];
    poison(&m);
    memset(err, 'x', sizeof err);
    int r = map_parse(&m, "t", text, len, err, sizeof err);
    cr_assert_lt(r, 0, "parse succeeded, expected: %s", want);
    cr_assert_str_eq(err, want);
    cr_assert(poisoned(&m), "the map struct was changed on failure");
}

#define EXPECT_ERROR(text, want) expect_error(text, sizeof(text) - 1, want)

static void expect_ok(const char *text, size_t len, struct map *m)
{
    char err[MAP_ERR_MAX] = "";
    int r = map_parse(m, "t", text, len, err, sizeof err);
    cr_assert_eq(r, 0, "parse failed: %s", err);
    cr_assert_str_eq(err, "");
}

#define EXPECT_OK(text, m) expect_ok(text, sizeof(text) - 1, m)

/* --- every valid map ------------------------------------------------------ */

Test(maps, every_map_in_maps_dir_loads)
{
    DIR *d = opendir("maps");
    cr_assert_not_null(d, "cannot open maps/ (run from the repository root): "
                          "%s", strerror(errno));
    int loaded = 0;
    struct dirent *e;
    while ((e = readdir(d)) != NULL) {
        size_t n = strlen(e->d_name);
        if (n < 5 || strcmp(e->d_name + n - 4, ".map") != 0)
            continue;
        char path[512];
        snprintf(path, sizeof path, "maps/%s", e->d_name);
        struct map m = {0};
        char err[MAP_ERR_MAX];
        int r = map_load(&m, path, err, sizeof err);
        cr_assert_eq(r, 0, "%s does not load: %s", path, err);
        cr_assert_geq(m.w, MAP_SIDE_MIN);
        cr_assert_geq(m.h, MAP_SIDE_MIN);
        cr_assert_geq(m.floor_count, 1);
        cr_assert_eq(m.x0, 0);
        cr_assert_eq(m.y0, 0);
        /* the counts agree with the cells */
        int floors = 0, spawns = 0, doors = 0;
        for (int i = 0; i < m.w * m.h; i++) {
            cr_assert_leq(m.cells[i], MAP_DOOR);
            floors += map_cell_is_floor(m.cells[i]);
            spawns += m.cells[i] == MAP_SPAWN;
            if (m.cells[i] == MAP_DOOR) {
                /* numbered in row-major order */
                cr_assert_eq(map_door_index(&m, i % m.w, i / m.w), doors);
                cr_assert_eq(m.doors[doors], (uint32_t)i);
                doors++;
            }
        }
        cr_assert_eq(floors, m.floor_count, "%s", path);
        cr_assert_eq(spawns, m.spawn_count, "%s", path);
        cr_assert_eq(doors, m.door_count, "%s", path);
        map_free(&m);
        cr_assert_null(m.cells);
        loaded++;
    }
    closedir(d);
    cr_assert_geq(loaded, 5, "expected at least 5 maps, found %d", loaded);
}

Test(maps, default_map_has_rooms_spawns_and_a_corner_touch)
{
    struct map m = {0};
    char err[MAP_ERR_MAX];
    cr_assert_eq(map_load_default(&m, err, sizeof err), 0, "%s", err);
    cr_assert_geq(m.w, 24);
    cr_assert_geq(m.h, 24);
    cr_assert_gt(m.spawn_count, 0);
    /* the border is wall, and outside is wall */
    for (int x = 0; x < m.w; x++)
        cr_assert(map_is_wall(&m, x, 0) && map_is_wall(&m, x, m.h - 1));
    for (int y = 0; y < m.h; y++)
        cr_assert(map_is_wall(&m, 0, y) && map_is_wall(&m, m.w - 1, y));
    cr_assert(map_is_wall(&m, -1, 5));
    cr_assert(map_is_wall(&m, 5, m.h));
    /* two walls meeting only at a corner: a diagonal pair of walls whose
     * other diagonal is floor */
    int touches = 0;
    for (int y = 0; y + 1 < m.h; y++)
        for (int x = 0; x + 1 < m.w; x++) {
            bool a = map_is_wall(&m, x, y), b = map_is_wall(&m, x + 1, y);
            bool c = map_is_wall(&m, x, y + 1),
                 d = map_is_wall(&m, x + 1, y + 1);
            touches += (a && d && !b && !c) || (b && c && !a && !d);
        }
    cr_assert_gt(touches, 0);
    /* the one the map's comment names: (22,21) and (21,22) */
    cr_assert(map_is_wall(&m, 22, 21) && map_is_wall(&m, 21, 22));
    cr_assert(!map_is_wall(&m, 21, 21) && !map_is_wall(&m, 22, 22));
    /* doors between rooms, both ways round: (6,10) between walls west and
     * east, (11,7) between walls north and south */
    cr_assert_eq(m.door_count, 6);
    cr_assert(map_is_door(&m, 6, 10) && map_door_we(&m, 6, 10));
    cr_assert(map_is_door(&m, 11, 7) && !map_door_we(&m, 11, 7));
    /* the same text as maps/default.map */
    struct map f = {0};
    cr_assert_eq(map_load(&f, "maps/default.map", err, sizeof err), 0, "%s",
                 err);
    cr_assert_eq(f.w, m.w);
    cr_assert_eq(f.h, m.h);
    cr_assert_eq(memcmp(f.cells, m.cells, (size_t)m.w * m.h), 0);
    map_free(&f);
    map_free(&m);
}

Test(maps, small_map_is_the_minimum)
{
    struct map m = {0};
    char err[MAP_ERR_MAX];
    cr_assert_eq(map_load(&m, "maps/small.map", err, sizeof err), 0, "%s",
                 err);
    cr_assert_eq(m.w, MAP_SIDE_MIN);
    cr_assert_eq(m.h, MAP_SIDE_MIN);
    cr_assert_eq(m.floor_count, 1);
    cr_assert_eq(m.spawn_count, 1);
    cr_assert_eq(map_get(&m, 1, 1), MAP_SPAWN);
    map_free(&m);
}

/* --- what is accepted ------------------------------------------------------ */

Test(parse, cells_counts_and_layout)
{
    const char t[] = "4 3\n####\n#.S#\n####\n";
    struct map m;
    expect_ok(t, sizeof t - 1, &m);
    cr_assert_eq(m.w, 4);
    cr_assert_eq(m.h, 3);
    cr_assert_eq(m.floor_count, 2);
    cr_assert_eq(m.spawn_count, 1);
    cr_assert_eq(map_get(&m, 1, 1), MAP_FLOOR);
    cr_assert_eq(map_get(&m, 2, 1), MAP_SPAWN);
    cr_assert_eq(map_get(&m, 3, 1), MAP_WALL);
    cr_assert_eq(m.cells[1 * 4 + 2], MAP_SPAWN);
    map_free(&m);
    map_free(&m); /* safe on a zeroed map */
}

Test(parse, wall_materials)
{
    /* '#' is material 1, the digits their own; '0' is not a wall */
    const char t[] = "5 3\n#1234\n9.S.5\n#####\n";
    struct map m;
    expect_ok(t, sizeof t - 1, &m);
    cr_assert_eq(map_material(&m, 0, 0), 1);
    cr_assert_eq(map_material(&m, 1, 0), 1);
    cr_assert_eq(map_material(&m, 2, 0), 2);
    cr_assert_eq(map_material(&m, 4, 0), 4);
    cr_assert_eq(map_material(&m, 0, 1), 9);
    cr_assert_eq(map_material(&m, 4, 1), 5);
    cr_assert_eq(map_material(&m, 1, 1), 0);
    cr_assert_eq(map_material(&m, 2, 1), 0);
    cr_assert_eq(map_material(&m, -1, 0), 1); /* outside: material 1 */
    cr_assert(map_is_wall(&m, 0, 1) && map_is_wall(&m, 3, 0));
    cr_assert_eq(m.floor_count, 3);
    map_free(&m);
    EXPECT_ERROR("3 3\n###\n#0#\n###\n",
                 "t:3:2: unknown character '0' (a map row has only '#' "
                 "or '1'..'9' wall, '.' floor, 'S' spawn and 'D' door)");
}

Test(parse, crlf_line_ends)
{
    const char t[] = "; a comment\r\n3 3\r\n###\r\n#S#\r\n###\r\n";
    struct map m;
    expect_ok(t, sizeof t - 1, &m);
    cr_assert_eq(m.w, 3);
    cr_assert_eq(map_get(&m, 1, 1), MAP_SPAWN);
    map_free(&m);
}

Test(parse, missing_final_newline)
{
    const char t[] = "3 3\n###\n#.#\n###";
    struct map m;
    expect_ok(t, sizeof t - 1, &m);
    cr_assert_eq(m.floor_count, 1);
    map_free(&m);
    const char c[] = "3 3\r\n###\r\n#.#\r\n###";
    expect_ok(c, sizeof c - 1, &m);
    map_free(&m);
}

Test(parse, comments_anywhere_and_blank_lines_around)
{
    const char t[] = "\n; top\n\n;\n  3\t 3  \n; after the header\n###\n"
                     ";between rows\n#S#\n###\n; trailing\n\n\n";
    struct map m;
    expect_ok(t, sizeof t - 1, &m);
    cr_assert_eq(m.h, 3);
    cr_assert_eq(m.spawn_count, 1);
    map_free(&m);
}

Test(parse, largest_size_accepted)
{
    /* 4096 x 3: the upper bound on one side */
    size_t w = MAP_SIDE_MAX, len = 0;
    char *t = malloc(32 + 3 * (w + 1));
    len += (size_t)sprintf(t, "%zu 3\n", w);
    for (int y = 0; y < 3; y++) {
        memset(t + len, y == 1 ? '.' : '#', w);
        len += w;
        t[len++] = '\n';
    }
    struct map m;
    expect_ok(t, len, &m);
    cr_assert_eq(m.w, MAP_SIDE_MAX);
    cr_assert_eq(m.floor_count, MAP_SIDE_MAX);
    map_free(&m);
    free(t);
}

Test(parse, not_nul_terminated)
{
    /* the length decides, not a terminator: parse a prefix of a longer
     * buffer whose next byte is junk */
    const char t[] = "3 3\n###\n#.#\n###XXXX";
    struct map m;
    expect_ok(t, sizeof t - 1 - 4, &m);
    map_free(&m);
}

/* --- one test per error class ---------------------------------------------- */

Test(errors, empty_file)
{
    expect_error("", 0, "t:1:1: empty file");
}

Test(errors, nul_byte)
{
    EXPECT_ERROR("3 3\n###\n#.\0#\n###\n",
                 "t:3:3: NUL byte (this is not a text map file)");
}

Test(errors, only_comments_no_header)
{
    EXPECT_ERROR("; just a comment\n\n",
                 "t:3:1: missing header: expected a line 'WIDTH HEIGHT' "
                 "such as '24 16'");
}

Test(errors, header_not_two_integers)
{
    const char *msg = "bad header: expected 'WIDTH HEIGHT', two decimal "
                      "integers separated by spaces, such as '24 16'";
    char want[MAP_ERR_MAX];
    snprintf(want, sizeof want, "t:1:1: %s", msg);
    EXPECT_ERROR("x 3\n###\n#.#\n###\n", want);
    EXPECT_ERROR("-3 3\n###\n#.#\n###\n", want);
    snprintf(want, sizeof want, "t:2:3: %s", msg);
    EXPECT_ERROR(";c\n24\n", want);          /* one number only */
    snprintf(want, sizeof want, "t:1:3: %s", msg);
    EXPECT_ERROR("24x16\n", want);           /* no blank between */
    snprintf(want, sizeof want, "t:1:4: %s", msg);
    EXPECT_ERROR("24 +16\n", want);
}

Test(errors, header_junk_after_numbers)
{
    EXPECT_ERROR("3 3 3\n###\n#.#\n###\n",
                 "t:1:5: bad header: unexpected '3' after 'WIDTH HEIGHT'");
    EXPECT_ERROR("3 3 ; width height\n",
                 "t:1:5: bad header: unexpected ';' after 'WIDTH HEIGHT'");
    EXPECT_ERROR("3 3x\n",
                 "t:1:4: bad header: unexpected 'x' after 'WIDTH HEIGHT'");
}

Test(errors, header_number_too_long)
{
    /* overflow of int and merely long numbers (leading zeros) alike */
    EXPECT_ERROR("99999999999999999999 3\n",
                 "t:1:1: bad header: number too long (more than 9 digits)");
    EXPECT_ERROR("3 0000000003\n",
                 "t:1:3: bad header: number too long (more than 9 digits)");
}

Test(errors, size_out_of_range)
{
    EXPECT_ERROR("2 3\n##\n#.\n##\n",
                 "t:1:1: map size 2x3 out of range: width and height must "
                 "each be 3..4096");
    EXPECT_ERROR("3 4097\n",
                 "t:1:3: map size 3x4097 out of range: width and height "
                 "must each be 3..4096");
    EXPECT_ERROR("  0 0\n",
                 "t:1:3: map size 0x0 out of range: width and height must "
                 "each be 3..4096");
    EXPECT_ERROR("999999999 5\n",
                 "t:1:1: map size 999999999x5 out of range: width and "
                 "height must each be 3..4096");
}

Test(errors, short_row)
{
    EXPECT_ERROR("4 3\n####\n#.#\n####\n",
                 "t:3:4: short row: 3 cells, expected 4");
    /* an empty line inside the grid is a row of 0 cells */
    EXPECT_ERROR("4 3\n####\n\n#..#\n####\n",
                 "t:3:1: short row: 0 cells, expected 4");
    /* CR LF is a line end, not a cell */
    EXPECT_ERROR("4 3\r\n####\r\n#.#\r\n####\r\n",
                 "t:3:4: short row: 3 cells, expected 4");
}

Test(errors, long_row)
{
    EXPECT_ERROR("4 3\n####\n#..##\n####\n",
                 "t:3:5: long row: 5 cells, expected 4");
    /* trailing blanks make a row long */
    EXPECT_ERROR("3 3\n###\n#.#  \n###\n",
                 "t:3:4: long row: 5 cells, expected 3");
}

Test(errors, missing_rows)
{
    /* the position is where the next row was expected: the line after the
     * last, with or without a final newline */
    EXPECT_ERROR("3 3\n###\n#.#\n",
                 "t:4:1: missing rows: the file ends after 2 of 3 rows");
    EXPECT_ERROR("3 3\n###\n#.#",
                 "t:4:1: missing rows: the file ends after 2 of 3 rows");
    EXPECT_ERROR("3 3\n",
                 "t:2:1: missing rows: the file ends after 0 of 3 rows");
    EXPECT_ERROR("3 3\n###\n#.#\n; only a comment\n",
                 "t:5:1: missing rows: the file ends after 2 of 3 rows");
}

Test(errors, extra_rows)
{
    EXPECT_ERROR("3 3\n###\n#.#\n###\n\n; fine so far\n###\n",
                 "t:7:1: extra rows: the map has 3 rows, only comments and "
                 "blank lines may follow");
    EXPECT_ERROR("3 3\n###\n#.#\n###\n3 3\n",
                 "t:5:1: extra rows: the map has 3 rows, only comments and "
                 "blank lines may follow");
}

Test(errors, unknown_character)
{
    EXPECT_ERROR("3 3\n###\n#x#\n###\n",
                 "t:3:2: unknown character 'x' (a map row has only '#' "
                 "or '1'..'9' wall, '.' floor, 'S' spawn and 'D' door)");
    EXPECT_ERROR("3 3\n###\n#\t#\n###\n",
                 "t:3:2: unknown character '\\x09' (a map row has only '#' "
                 "or '1'..'9' wall, '.' floor, 'S' spawn and 'D' door)");
    EXPECT_ERROR("3 3\n###\n#s#\n###\n",
                 "t:3:2: unknown character 's' (a map row has only '#' "
                 "or '1'..'9' wall, '.' floor, 'S' spawn and 'D' door)");
    EXPECT_ERROR("3 3\n###\n#\xc3\xa9\n###\n",
                 "t:3:2: unknown character '\\xC3' (a map row has only '#' "
                 "or '1'..'9' wall, '.' floor, 'S' spawn and 'D' door)");
    /* a space is a character too */
    EXPECT_ERROR("3 3\n###\n# #\n###\n",
                 "t:3:2: unknown character ' ' (a map row has only '#' "
                 "or '1'..'9' wall, '.' floor, 'S' spawn and 'D' door)");
}

/* The messages for a bare CR: where it is, and what it is. */
#define BARE_CR(pos) pos ": bare CR (a carriage return not followed by a " \
                         "line feed): lines end in LF or CR LF"

Test(errors, bare_cr_in_a_row)
{
    /* a bare CR is not a line end, and is named as what it is */
    EXPECT_ERROR("3 3\n###\n#\r#\n###\n", BARE_CR("t:3:2"));
    /* a CR LF file whose last line ends in a bare CR: not a long row */
    EXPECT_ERROR("3 3\r\n###\r\n#.#\r\n###\r", BARE_CR("t:4:4"));
    /* nor a short one, nor an unknown character before it */
    EXPECT_ERROR("4 3\r\n####\r\n#.#\r\r\n####\r\n", BARE_CR("t:3:4"));
    EXPECT_ERROR("3 3\n###\n#.#\n###\r\r\n", BARE_CR("t:4:4"));
    /* it is reported before any other error of its row */
    EXPECT_ERROR("3 3\n###\n#x#\r\n###\n", "t:3:2: unknown character 'x' "
                 "(a map row has only '#' or '1'..'9' wall, '.' floor, "
                 "'S' spawn and 'D' door)");
    EXPECT_ERROR("3 3\n###\n#x#\r\r\n###\n", BARE_CR("t:3:4"));
    EXPECT_ERROR("3 3\n###\n#..#\r\n###\n",
                 "t:3:4: long row: 4 cells, expected 3");
    EXPECT_ERROR("3 3\n###\n#..#\r\r\n###\n", BARE_CR("t:3:5"));
}

Test(errors, bare_cr_in_the_header)
{
    EXPECT_ERROR("3 3\r\r\n###\n", BARE_CR("t:1:4"));
    EXPECT_ERROR("24\r16\n", BARE_CR("t:1:3"));
    /* a file with old Mac line ends is one line: its first bare CR counts */
    EXPECT_ERROR("3 3\r###\r#.#\r###\r", BARE_CR("t:1:4"));
    EXPECT_ERROR("x 3\r###\r", BARE_CR("t:1:4"));
    /* ... even when that one line is a comment, which hides the header */
    EXPECT_ERROR(";c\r3 3\r###\r#.#\r###\r", BARE_CR("t:1:3"));
    EXPECT_ERROR(";c\r\n; d\r3 3\r###\r#.#\r###\r", BARE_CR("t:2:4"));
    /* a comment may hold a bare CR when the map is otherwise good */
    const char t[] = ";a\rb\n3 3\n###\n#S#\n###\n";
    struct map m;
    expect_ok(t, sizeof t - 1, &m);
    map_free(&m);
}

Test(errors, byte_order_mark)
{
    EXPECT_ERROR("\xEF\xBB\xBF" "3 3\n###\n#.#\n###\n",
                 "t:1:1: UTF-8 byte order mark: save the file without it");
    EXPECT_ERROR("\xEF\xBB\xBF",
                 "t:1:1: UTF-8 byte order mark: save the file without it");
    EXPECT_ERROR("\xEF\xBB\xBF; comment\n3 3\n###\n#.#\n###\n",
                 "t:1:1: UTF-8 byte order mark: save the file without it");
    /* UTF-16 text is named, not reported for its NUL bytes */
    EXPECT_ERROR("\xFF\xFE" "3\0 \0" "3\0",
                 "t:1:1: UTF-16 byte order mark: save the file as ASCII (or "
                 "UTF-8 without a byte order mark)");
    EXPECT_ERROR("\xFE\xFF\0" "3\0 \0" "3",
                 "t:1:1: UTF-16 byte order mark: save the file as ASCII (or "
                 "UTF-8 without a byte order mark)");
    /* the same bytes later are ordinary unknown characters */
    EXPECT_ERROR("3 3\n###\n#\xEF\xBB\xBF\n###\n",
                 "t:3:2: unknown character '\\xEF' (a map row has only '#' "
                 "or '1'..'9' wall, '.' floor, 'S' spawn and 'D' door)");
}

Test(errors, no_floor_cell)
{
    EXPECT_ERROR("; walls only\n3 3\n###\n###\n###\n",
                 "t:2:1: no floor cell: a map needs at least one '.' or 'S'");
}

Test(errors, first_error_in_file_order)
{
    /* a short row before an unknown character: the earlier one counts */
    EXPECT_ERROR("4 4\n####\n#.#\n#x.#\n####\n",
                 "t:3:4: short row: 3 cells, expected 4");
    /* within a row, an unknown character before the row's end */
    EXPECT_ERROR("4 3\n####\n#?...\n####\n",
                 "t:3:2: unknown character '?' (a map row has only '#' "
                 "or '1'..'9' wall, '.' floor, 'S' spawn and 'D' door)");
}

/* --- doors ----------------------------------------------------------------- */

Test(doors, both_orientations_numbered_in_row_major_order)
{
    /* (1,1) between walls west and east, (2,2) between walls north and
     * south, (3,3) west-east with floor north of it */
    static const char text[] = "5 5\n"
                               "#.###\n"
                               "#D#.#\n"
                               "#.D.#\n"
                               "###D#\n"
                               "#####\n";
    struct map m;
    expect_ok(text, sizeof text - 1, &m);
    cr_assert_eq(m.door_count, 3);
    cr_assert_eq(m.floor_count, 4);
    cr_assert_eq(map_get(&m, 1, 1), MAP_DOOR);
    cr_assert(map_is_door(&m, 1, 1) && !map_is_wall(&m, 1, 1));
    cr_assert_eq(map_material(&m, 1, 1), 0); /* not a wall */
    cr_assert(map_door_we(&m, 1, 1));
    cr_assert(!map_door_we(&m, 2, 2));
    cr_assert(map_door_we(&m, 3, 3));
    cr_assert_eq(map_door_index(&m, 1, 1), 0);
    cr_assert_eq(map_door_index(&m, 2, 2), 1);
    cr_assert_eq(map_door_index(&m, 3, 3), 2);
    cr_assert_eq(map_door_index(&m, 1, 2), -1); /* floor */
    cr_assert_eq(map_door_index(&m, 0, 0), -1); /* wall */
    cr_assert_eq(map_door_index(&m, -1, 1), -1); /* outside */
    cr_assert_eq(map_door_index(&m, 1, 5), -1);
    cr_assert(!map_is_door(&m, -1, 1) && !map_is_door(&m, 9, 9));
    cr_assert_eq(m.doors[0], 1u * 5 + 1);
    cr_assert_eq(m.doors[2], 3u * 5 + 3);
    map_free(&m);
    cr_assert_null(m.doors);
    cr_assert_eq(m.door_count, 0);

    /* walls on all four sides: a west-east door; outside the grid counts as
     * wall: (0,0) has the outside north and the wall (0,1) south */
    EXPECT_OK("5 3\n#####\n#D#.#\n#####\n", &m);
    cr_assert(map_door_we(&m, 1, 1));
    map_free(&m);
    EXPECT_OK("4 3\nD..#\n#..#\n####\n", &m);
    cr_assert_eq(m.door_count, 1);
    cr_assert(!map_door_we(&m, 0, 0));
    map_free(&m);
    /* a map without doors has no table */
    EXPECT_OK("3 3\n###\n#S#\n###\n", &m);
    cr_assert_eq(m.door_count, 0);
    cr_assert_null(m.doors);
    cr_assert_eq(map_door_index(&m, 1, 1), -1);
    map_free(&m);
}

Test(doors, index_doors_of_a_map_built_by_hand)
{
    struct map m = {.w = 5, .h = 4, .x0 = 100, .y0 = -7};
    static const char rows[4][6] = {"#####", "#.D.#", "###.#", "#D..#"};
    m.cells = malloc(20);
    cr_assert_not_null(m.cells);
    for (int y = 0; y < 4; y++)
        for (int x = 0; x < 5; x++)
            m.cells[y * 5 + x] = rows[y][x] == '#'   ? MAP_WALL
                                 : rows[y][x] == 'D' ? MAP_DOOR
                                                     : MAP_FLOOR;
    /* (2,1) has walls north and south; (1,3) has the wall (1,2) north and
     * the outside south */
    cr_assert_eq(map_index_doors(&m, NULL, NULL), 0);
    cr_assert_eq(m.door_count, 2);
    cr_assert_eq(map_door_index(&m, 102, -6), 0);
    cr_assert_eq(map_door_index(&m, 101, -4), 1);
    cr_assert_eq(map_door_index(&m, 2, 1), -1); /* map, not grid coordinates */
    /* (3,1) and (3,3) as doors have no opposite walls (a door is not a
     * wall): refused, the first in row-major order reported, unchanged */
    m.cells[1 * 5 + 3] = MAP_DOOR;
    m.cells[3 * 5 + 3] = MAP_DOOR;
    int bx = -1, by = -1;
    cr_assert_eq(map_index_doors(&m, &bx, &by), -1);
    cr_assert(bx == 3 && by == 1, "bad door reported at (%d,%d)", bx, by);
    cr_assert_eq(m.door_count, 2);
    cr_assert_eq(map_door_index(&m, 102, -6), 0);
    m.cells[1 * 5 + 3] = MAP_FLOOR;
    cr_assert_eq(map_index_doors(&m, &bx, &by), -1);
    cr_assert(bx == 3 && by == 3, "bad door reported at (%d,%d)", bx, by);
    m.cells[3 * 5 + 3] = MAP_FLOOR;
    cr_assert_eq(map_index_doors(&m, NULL, NULL), 0);
    cr_assert_eq(m.door_count, 2);
    /* (2,3) beside the door (1,3): a wall north, the outside south */
    m.cells[3 * 5 + 2] = MAP_DOOR;
    cr_assert_eq(map_index_doors(&m, NULL, NULL), 0);
    cr_assert_eq(m.door_count, 3);
    cr_assert_eq(map_door_index(&m, 102, -4), 2);
    map_free(&m);
}

Test(errors, door_without_opposite_walls)
{
    EXPECT_ERROR("3 3\n#.#\n.D.\n#.#\n",
                 "t:3:2: a door needs walls on two opposite sides");
    /* one wall on each axis is not enough */
    EXPECT_ERROR("4 4\n####\n#..#\n#D.#\n####\n",
                 "t:4:2: a door needs walls on two opposite sides");
    /* the line of the row, with comments between rows, and the first bad
     * door in row-major order */
    EXPECT_ERROR("; c\n6 4\n######\n; between\n##D#.#\n"
                 "; and again\n#D..D#\n######\n",
                 "t:7:5: a door needs walls on two opposite sides");
    /* a door next to a door is not next to a wall */
    EXPECT_ERROR("5 4\n#####\n#.D.#\n#.D.#\n#####\n",
                 "t:3:3: a door needs walls on two opposite sides");
    /* but doors one after another between walls are fine */
    struct map m;
    EXPECT_OK("5 3\n#####\n#.DD#\n#####\n", &m);
    cr_assert_eq(m.door_count, 2);
    map_free(&m);
    /* doors are checked once the grid is complete: a format error later in
     * the file is reported first (it is what makes the grid unreadable) */
    EXPECT_ERROR("3 3\n#.#\n.D.\n#x#\n",
                 "t:4:2: unknown character 'x' (a map row has only '#' "
                 "or '1'..'9' wall, '.' floor, 'S' spawn and 'D' door)");
    /* a door is not floor */
    EXPECT_ERROR("4 3\n####\n#DD#\n####\n",
                 "t:1:1: no floor cell: a map needs at least one '.' or 'S'");
}

Test(errors, message_is_truncated_safely)
{
    struct map m;
    char err[8];
    poison(&m);
    cr_assert_lt(map_parse(&m, "long-name", "", 0, err, sizeof err), 0);
    cr_assert_str_eq(err, "long-na");
    cr_assert(poisoned(&m));
    /* and no buffer at all is fine */
    cr_assert_lt(map_parse(&m, "t", "", 0, NULL, 0), 0);
}

/* --- map_load ---------------------------------------------------------------- */

Test(load, missing_file)
{
    struct map m;
    char err[MAP_ERR_MAX], want[MAP_ERR_MAX];
    poison(&m);
    cr_assert_lt(map_load(&m, "maps/no-such.map", err, sizeof err), 0);
    snprintf(want, sizeof want, "maps/no-such.map: %s", strerror(ENOENT));
    cr_assert_str_eq(err, want);
    cr_assert_str_eq(err, "maps/no-such.map: No such file or directory");
    cr_assert(poisoned(&m));
    /* a path through a file that is not a directory */
    cr_assert_lt(map_load(&m, "maps/small.map/x", err, sizeof err), 0);
    snprintf(want, sizeof want, "maps/small.map/x: %s", strerror(ENOTDIR));
    cr_assert_str_eq(err, want);
    cr_assert(poisoned(&m));
}

Test(load, directory)
{
    struct map m;
    char err[MAP_ERR_MAX];
    poison(&m);
    cr_assert_lt(map_load(&m, "maps", err, sizeof err), 0);
    cr_assert_str_eq(err, "maps: not a regular file");
    cr_assert(poisoned(&m));
}

Test(load, devices_are_not_read)
{
    struct map m;
    char err[MAP_ERR_MAX];
    poison(&m);
    /* /dev/zero would be read to the size bound, /dev/null is empty */
    cr_assert_lt(map_load(&m, "/dev/zero", err, sizeof err), 0);
    cr_assert_str_eq(err, "/dev/zero: not a regular file");
    cr_assert_lt(map_load(&m, "/dev/null", err, sizeof err), 0);
    cr_assert_str_eq(err, "/dev/null: not a regular file");
    cr_assert(poisoned(&m));
}

/* A FIFO nobody writes to: opening it for reading, or reading it, would
 * wait forever.  The test's timeout catches a hang. */
Test(load, fifo_is_refused_at_once, .timeout = 5)
{
    char dir[] = "/tmp/w3d-test-fifo-XXXXXX";
    cr_assert_not_null(mkdtemp(dir));
    char path[64];
    snprintf(path, sizeof path, "%s/map", dir);
    cr_assert_eq(mkfifo(path, 0600), 0, "%s", strerror(errno));
    struct map m;
    char err[MAP_ERR_MAX], want[MAP_ERR_MAX];
    poison(&m);
    int r = map_load(&m, path, err, sizeof err);
    unlink(path);
    rmdir(dir);
    cr_assert_lt(r, 0);
    snprintf(want, sizeof want, "%s: not a regular file", path);
    cr_assert_str_eq(err, want);
    cr_assert(poisoned(&m));
}

Test(load, unreadable_file)
{
    if (geteuid() == 0)
        cr_skip_test("root may read any file");
    char path[] = "/tmp/w3d-test-map-XXXXXX";
    int fd = mkstemp(path);
    cr_assert_geq(fd, 0);
    close(fd);
    cr_assert_eq(chmod(path, 0), 0);
    struct map m;
    char err[MAP_ERR_MAX], want[MAP_ERR_MAX];
    poison(&m);
    cr_assert_lt(map_load(&m, path, err, sizeof err), 0);
    unlink(path);
    snprintf(want, sizeof want, "%s: %s", path, strerror(EACCES));
    cr_assert_str_eq(err, want);
    cr_assert(poisoned(&m));
}

static void write_file(const char *path, const char *text, size_t len)
{
    FILE *f = fopen(path, "wb");
    cr_assert_not_null(f);
    cr_assert_eq(fwrite(text, 1, len, f), len);
    cr_assert_eq(fclose(f), 0);
}

Test(load, errors_name_the_path)
{
    char path[] = "/tmp/w3d-test-map-XXXXXX";
    int fd = mkstemp(path);
    cr_assert_geq(fd, 0);
    close(fd);
    const char t[] = "3 3\n###\n#.#\n##\n";
    write_file(path, t, sizeof t - 1);
    struct map m;
    char err[MAP_ERR_MAX], want[MAP_ERR_MAX];
    poison(&m);
    cr_assert_lt(map_load(&m, path, err, sizeof err), 0);
    snprintf(want, sizeof want, "%s:4:3: short row: 2 cells, expected 3",
             path);
    cr_assert_str_eq(err, want);
    cr_assert(poisoned(&m));
    unlink(path);
}

Test(load, file_too_large)
{
    char path[] = "/tmp/w3d-test-map-XXXXXX";
    int fd = mkstemp(path);
    cr_assert_geq(fd, 0);
    /* a sparse file just over the bound: 32 MiB + 1 */
    cr_assert_eq(ftruncate(fd, 32L * 1024 * 1024 + 1), 0);
    close(fd);
    struct map m;
    char err[MAP_ERR_MAX], want[MAP_ERR_MAX];
    poison(&m);
    cr_assert_lt(map_load(&m, path, err, sizeof err), 0);
    snprintf(want, sizeof want,
             "%s: file too large: a map file may have at most 33554432 "
             "bytes", path);
    cr_assert_str_eq(err, want);
    cr_assert(poisoned(&m));
    unlink(path);
}

Test(load, binary_file)
{
    char path[] = "/tmp/w3d-test-map-XXXXXX";
    int fd = mkstemp(path);
    cr_assert_geq(fd, 0);
    close(fd);
    const char t[] = "\x7f" "ELF\x02\x01\x01\0\0\0";
    write_file(path, t, sizeof t - 1);
    struct map m;
    char err[MAP_ERR_MAX], want[MAP_ERR_MAX];
    poison(&m);
    cr_assert_lt(map_load(&m, path, err, sizeof err), 0);
    snprintf(want, sizeof want,
             "%s:1:8: NUL byte (this is not a text map file)", path);
    cr_assert_str_eq(err, want);
    cr_assert(poisoned(&m));
    unlink(path);
}

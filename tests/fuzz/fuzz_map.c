/*
 * fuzz_map.c - the map loader on arbitrary bytes.
 *
 * map_parse() must never crash and never half-load: it either returns 0
 * with a map whose every field agrees with its cells, or a negative value
 * with the map untouched and a message "NAME:LINE:COL: what" whose line
 * and column point into the input.  A second parse of the same bytes gives
 * the same answer, and a short error buffer gets a truncated, terminated
 * prefix of the same message.
 */
#include <stdbool.h>
#include <string.h>

#include "fuzz.h"
#include "w3d/map.h"

static const char NAME[] = "fuzz.map";

/* "fuzz.map:LINE:COL: text"; returns false if err does not have that form
 * or points outside the input. */
static bool check_message(const char *err, const char *text, size_t len)
{
    size_t nl = strlen(NAME);
    if (strncmp(err, NAME, nl) != 0 || err[nl] != ':')
        return false;
    char *end;
    unsigned long line = strtoul(err + nl + 1, &end, 10);
    if (end == err + nl + 1 || *end != ':')
        return false;
    const char *colp = end + 1;
    unsigned long col = strtoul(colp, &end, 10);
    if (end == colp || end[0] != ':' || end[1] != ' ' || !end[2])
        return false;
    /* Lines: 1 .. (number of LFs + 2), the last for "missing ..." at the
     * line after the end of the text. */
    unsigned long lines = 1;
    for (size_t i = 0; i < len; i++)
        lines += text[i] == '\n';
    if (line < 1 || line > lines + 1 || col < 1)
        return false;
    /* The column lies within that line (or one past its end). */
    size_t at = 0;
    for (unsigned long l = 1; l < line && at < len; at++)
        if (text[at] == '\n')
            l++;
    size_t linelen = 0;
    while (at + linelen < len && text[at + linelen] != '\n')
        linelen++;
    if (line <= lines && col > linelen + 1)
        return false;
    for (const char *p = end + 2; *p; p++)
        if ((unsigned char)*p < 0x20 || (unsigned char)*p > 0x7e)
            return false; /* the message itself is printable */
    return true;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *text = (const char *)data;
    struct map m, sentinel;
    memset(&sentinel, 0xA5, sizeof sentinel);
    m = sentinel;
    char err[MAP_ERR_MAX];
    memset(err, 'x', sizeof err);
    int r = map_parse(&m, NAME, text, size, err, sizeof err);
    CHECK(memchr(err, 0, sizeof err) != NULL, "err not terminated");
    if (r == 0) {
        CHECK(err[0] == 0, "success with a message: %s", err);
        CHECK(m.w >= MAP_SIDE_MIN && m.w <= MAP_SIDE_MAX, "w %d", m.w);
        CHECK(m.h >= MAP_SIDE_MIN && m.h <= MAP_SIDE_MAX, "h %d", m.h);
        CHECK(m.x0 == 0 && m.y0 == 0, "origin %d,%d", m.x0, m.y0);
        CHECK(m.cells != NULL, "no cells");
        int spawns = 0, floors = 0, doors = 0;
        for (size_t i = 0; i < (size_t)m.w * (size_t)m.h; i++) {
            CHECK(m.cells[i] <= MAP_DOOR, "cell %zu is %u", i, m.cells[i]);
            spawns += m.cells[i] == MAP_SPAWN;
            floors += map_cell_is_floor(m.cells[i]);
            if (m.cells[i] == MAP_DOOR) {
                long x = (long)(i % (size_t)m.w), y = (long)(i / (size_t)m.w);
                CHECK(map_door_index(&m, x, y) == doors &&
                          m.doors[doors] == (uint32_t)i,
                      "door %d at cell %zu", doors, i);
                CHECK((map_is_wall(&m, x - 1, y) && map_is_wall(&m, x + 1, y)) ||
                          (map_is_wall(&m, x, y - 1) &&
                           map_is_wall(&m, x, y + 1)),
                      "door at (%ld,%ld) without opposite walls", x, y);
                doors++;
            }
        }
        CHECK(doors == m.door_count, "doors %d vs %d", doors, m.door_count);
        CHECK(spawns == m.spawn_count, "spawns %d vs %d", spawns,
              m.spawn_count);
        CHECK(floors == m.floor_count && floors >= 1, "floors %d vs %d",
              floors, m.floor_count);
        CHECK(map_is_wall(&m, -1, 0) && map_is_wall(&m, m.w, m.h - 1),
              "outside is not wall");
        /* Twice the same bytes, the same map. */
        struct map m2;
        CHECK(map_parse(&m2, NAME, text, size, NULL, 0) == 0, "second parse");
        CHECK(m2.w == m.w && m2.h == m.h &&
                  !memcmp(m2.cells, m.cells, (size_t)m.w * (size_t)m.h),
              "second parse differs");
        map_free(&m2);
        map_free(&m);
        CHECK(m.cells == NULL && m.w == 0, "map_free left %p", (void *)m.cells);
        return 0;
    }
    CHECK(r < 0, "map_parse returned %d", r);
    CHECK(memcmp(&m, &sentinel, sizeof m) == 0, "failed parse touched *m");
    CHECK(check_message(err, text, size), "bad message '%s'", err);
    /* A short buffer gets a terminated prefix of the same message. */
    char small[12];
    struct map m3 = sentinel;
    CHECK(map_parse(&m3, NAME, text, size, small, sizeof small) < 0,
          "second parse succeeded");
    CHECK(memchr(small, 0, sizeof small) != NULL, "short err not terminated");
    CHECK(strncmp(small, err, strlen(small)) == 0, "short err '%s' vs '%s'",
          small, err);
    CHECK(memcmp(&m3, &sentinel, sizeof m3) == 0, "failed parse touched *m");
    return 0;
}

/*
 * map.h - the grid world: loading, validating and querying `.map` files.
 *
 * A map is a W x H grid of cells (each side MAP_SIDE_MIN..MAP_SIDE_MAX).
 * Cell (cx, cy) covers [cx, cx+1) x [cy, cy+1) in map coordinates, x grows
 * east (column in a map line), y grows south (line number, first map line is
 * y = 0).  Everything outside the grid counts as wall.
 *
 * File format (see docs/maps.md and ../design notes):
 *
 *     ; comment lines start with ';' (also allowed after the header)
 *     24 16                 <- width height
 *     ########################
 *     #S.....#...............#   '#' wall, '.' floor, 'S' spawn point (floor)
 *     #......2222.............#   '1'..'9' walls of materials 1..9 ('#' is 1)
 *     ###D####                     'D' a door, between two walls on opposite
 *                                  sides (west and east, or north and south)
 *
 * Memory: a struct map owns its `cells` array; map_free() releases it.  The
 * caller owns the struct itself.  All functions here are pure except
 * map_load(), which is the engine's one door to the file system (stat, open,
 * read, close; it never prints, never exits and never blocks).
 */
#ifndef W3D_MAP_H
#define W3D_MAP_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

enum {
    MAP_SIDE_MIN = 3,    /* smallest width or height, cells */
    MAP_SIDE_MAX = 4096, /* largest width or height, cells */
    MAP_ERR_MAX = 512    /* a good size for an error message buffer */
};

/* What a cell holds.  Walls have a material 1..MAP_MATERIALS (the digit
 * that wrote them; '#' is material 1): the cell value is the material, so
 * MAP_WALL is a wall of material 1 and MAP_WALL_LAST one of material 9.
 * MAP_SPAWN is a floor cell where players may appear.  MAP_DOOR is a door
 * (docs/maps.md, door.h): not a wall, not floor; whether it blocks depends
 * on the door's position, which the world keeps (the map never changes). */
enum map_cell {
    MAP_FLOOR = 0,
    MAP_WALL = 1,      /* material 1: '#' or '1' */
    MAP_WALL_LAST = 9, /* material 9: '9' */
    MAP_SPAWN = 10,
    MAP_DOOR = 11      /* 'D' */
};

enum { MAP_MATERIALS = MAP_WALL_LAST - MAP_WALL + 1 };

/* True when a cell value is a wall (of any material). */
static inline bool map_cell_is_wall(unsigned char c)
{
    return c >= MAP_WALL && c <= MAP_WALL_LAST;
}

/* True for the cells players stand and spawn on: MAP_FLOOR and MAP_SPAWN
 * (not a door). */
static inline bool map_cell_is_floor(unsigned char c)
{
    return c == MAP_FLOOR || c == MAP_SPAWN;
}

struct map {
    int w, h;             /* size in cells */
    int x0, y0;           /* map coordinates of cell (0,0): 0 for every map
                           * the engine loads; benchmarks shift a map to far
                           * coordinates to study floating-point error */
    unsigned char *cells; /* w*h entries of enum map_cell, row-major
                           * (index y*w + x); owned by the map */
    int spawn_count;      /* number of MAP_SPAWN cells */
    int floor_count;      /* number of MAP_FLOOR + MAP_SPAWN cells (>= 1) */
    int door_count;       /* number of MAP_DOOR cells */
    uint32_t *doors;      /* door_count grid indices (y*w + x) of the door
                           * cells, increasing (row-major order): door
                           * number i is the cell doors[i]; owned by the
                           * map, NULL when there are none */
};

/*
 * Parse map text `text` of `len` bytes (need not be NUL-terminated).
 * `name` is what error messages call the input (a file name, "<default>").
 * Lines may end in LF or CR LF.
 *
 * Returns 0 and fills *m (allocating m->cells) on success.  On failure
 * returns a negative value, writes "NAME:LINE:COL: message" (1-based line
 * and column of the offending byte) into err (errlen bytes, always
 * NUL-terminated when errlen > 0) and leaves *m untouched: a map is never
 * half-loaded.
 */
int map_parse(struct map *m, const char *name, const char *text, size_t len,
              char *err, size_t errlen);

/*
 * Read the file at `path` and parse it as map_parse() does (same return and
 * contract).  Only a regular file is read; errors about the file as a whole
 * have no line and column:
 *     "PATH: not a regular file"      a FIFO, device, socket or directory
 *                                     (refused at once, never waited on)
 *     "PATH: <strerror(errno)>"       e.g. "PATH: No such file or directory"
 *     "PATH: file too large: ..."     more than 32 MiB
 */
int map_load(struct map *m, const char *path, char *err, size_t errlen);

/* The built-in multiplayer map (generated at build time from
 * maps/default.map).  Returns its text and stores its length in *len. */
const char *map_default_text(size_t *len);

/* Parse the built-in map into *m (same contract as map_parse()). */
int map_load_default(struct map *m, char *err, size_t errlen);

/* Release m->cells and m->doors and zero *m.  Safe on a zeroed map. */
void map_free(struct map *m);

/*
 * For maps built by hand (tests, benchmarks): number the MAP_DOOR cells of
 * m->cells, replacing m->doors and m->door_count (the old table is freed).
 * Returns 0; -1 if a door cell has no walls on two opposite sides (then
 * *bad_x, *bad_y, when not NULL, are its grid coordinates) or memory runs
 * out; on failure the map is unchanged.  map_parse() does the same check
 * and reports it as "a door needs walls on two opposite sides".
 */
int map_index_doors(struct map *m, int *bad_x, int *bad_y);

/* The cell at (cx, cy) in map coordinates; MAP_WALL outside the grid. */
static inline enum map_cell map_get(const struct map *m, long cx, long cy)
{
    long x = cx - m->x0, y = cy - m->y0;
    if (x < 0 || y < 0 || x >= m->w || y >= m->h)
        return MAP_WALL;
    return (enum map_cell)m->cells[(size_t)y * (size_t)m->w + (size_t)x];
}

/* True when (cx, cy) is a wall or outside the grid.  A door is not a wall
 * (whatever its position: ask the world or the ray cast). */
static inline bool map_is_wall(const struct map *m, long cx, long cy)
{
    return map_cell_is_wall((unsigned char)map_get(m, cx, cy));
}

/* True when (cx, cy) is a door cell (false outside the grid). */
static inline bool map_is_door(const struct map *m, long cx, long cy)
{
    return map_get(m, cx, cy) == MAP_DOOR;
}

/*
 * The orientation of the door at (cx, cy): true when its walls are west and
 * east of it, (cx-1, cy) and (cx+1, cy), so that its plane runs west-east
 * at y = cy + 1/2 and it slides east; false when they are north and south
 * (plane x = cx + 1/2, sliding south).  A door with walls on all four sides
 * is a west-east one.  (Meaningful only for a door cell.)
 */
static inline bool map_door_we(const struct map *m, long cx, long cy)
{
    return map_is_wall(m, cx - 1, cy) && map_is_wall(m, cx + 1, cy);
}

/* The number (0..door_count-1) of the door at (cx, cy), or -1 when that
 * cell is not a door.  O(log door_count). */
int map_door_index(const struct map *m, long cx, long cy);

/* The material (1..MAP_MATERIALS) of the wall at (cx, cy); 1 outside the
 * grid, 0 for a cell that is not a wall (floor, spawn, door). */
static inline int map_material(const struct map *m, long cx, long cy)
{
    unsigned char c = (unsigned char)map_get(m, cx, cy);
    return map_cell_is_wall(c) ? c - MAP_WALL + 1 : 0;
}

#endif

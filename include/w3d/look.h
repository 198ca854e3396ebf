/*
 * look.h - how a frame is drawn for one terminal: the four looks, their
 * colours (precomputed per shade band), and the wall textures.
 *
 *   look        glyphs                         colour
 *   seed        ASCII, the seed's shades       none (players in the 8
 *                                              basic colours, as always)
 *   ansi16      ASCII shades                   16 colours
 *   256         UTF-8 half blocks: two pixels  xterm 256-colour palette
 *               per cell                       (textured walls)
 *   truecolor   half blocks                    24-bit (textured walls)
 *
 * A look with colour but without UTF-8 (the terminal did not show it can
 * take UTF-8) draws ASCII shades in its colours.
 *
 * Colours are worked out once, in look_build(), into a table per look:
 * for every wall material, face (x or y), distance band and texture tone,
 * the colour the look shows, already in the look's own colour space (an
 * xterm index for `256`, RGB for `truecolor`), so drawing a pixel is a
 * lookup and the encoder never has to convert.  Bands, not a smooth ramp:
 * each band edge on screen costs bytes on the wire.
 *
 * Pure and allocation-free: the tables live in a caller-owned struct.
 */
#ifndef W3D_LOOK_H
#define W3D_LOOK_H

#include <stdbool.h>
#include <stdint.h>

#include "w3d/map.h"

enum look { LOOK_SEED, LOOK_ANSI16, LOOK_256, LOOK_TRUECOLOR, LOOK_COUNT };

/* The look's name as flags, keys and docs spell it ("seed", "ansi16",
 * "256", "truecolor"); "?" outside the enum. */
const char *look_name(enum look l);

/* The look named s; false (and *l unchanged) for an unknown name. */
bool look_from_name(const char *s, enum look *l);

/* How one client's frames are drawn. */
struct style {
    enum look look;
    bool utf8;     /* glyphs beyond ASCII may be used (half blocks, box
                    * drawing, arrows) */
    bool textures; /* textured walls, in the looks that have them */
};

/* True when the style draws two pixels per cell with half blocks. */
static inline bool style_halfblock(const struct style *s)
{
    return s->utf8 && (s->look == LOOK_256 || s->look == LOOK_TRUECOLOR);
}

/* True when the style has colours beyond the seed's. */
static inline bool style_colour(const struct style *s)
{
    return s->look != LOOK_SEED;
}

enum {
    LOOK_TEX = 16,        /* texture side, texels (a power of two) */
    LOOK_TONES = 4,       /* tones per texture (texel values 0..3) */
    LOOK_BANDS = 7,       /* distance bands; the last is the far shade */
    /* Surfaces with a colour and a texture: the wall materials 1..9
     * (index 0..8), then a door and a door's jamb. */
    LOOK_SURF_DOOR = MAP_MATERIALS,
    LOOK_SURF_JAMB,
    LOOK_SURFACES,
    LOOK_PLAYER_COLOURS = 12, /* players' colours, by slot */
    /* What a player's figure is drawn with. */
    LOOK_PART_HEAD = 0,
    LOOK_PART_BODY = 1,
    LOOK_PARTS = 2
};

/* Upper distance of each band, map units (the last band is everything
 * beyond the one before it). */
extern const double look_band_max[LOOK_BANDS - 1];

/* The band of a distance: the first i with d < look_band_max[i], else
 * LOOK_BANDS - 1. */
int look_band(double dist);

/* Colours for the HUD and overlays of one look. */
struct look_hud {
    uint32_t stats_fg, stats_bg;     /* the stats line */
    uint32_t msg_fg, msg_bg;         /* a message */
    uint32_t help_fg, help_bg;       /* the help line */
    uint32_t map_wall, map_wall_bg;  /* minimap walls: solid, in the
                                      * background colour */
    uint32_t map_floor, map_floor_bg; /* minimap floor (and the letters on
                                       * it) */
    uint32_t map_door;               /* a door's glyph */
    uint32_t map_bg, map_frame;      /* minimap frame */
    uint32_t me;                     /* the viewer's arrow */
    uint32_t text_fg, panel_bg;      /* overlays: help, player list */
    uint32_t aim, aim_flash, aim_hit; /* the crosshair: plain or missed,
                                       * a shot, a hit */
};

/* One look's colours, all in that look's colour space. */
struct look_colors {
    uint32_t wall[LOOK_SURFACES][2][LOOK_BANDS][LOOK_TONES]; /* [surface]
                                      * [face: 0 x, 1 y][band][tone] */
    uint32_t flat[LOOK_SURFACES][2][LOOK_BANDS]; /* untextured walls */
    uint32_t floor[LOOK_BANDS];
    uint32_t ceiling[LOOK_BANDS];
    uint32_t fog;                    /* beyond the view depth */
    uint32_t player[LOOK_PLAYER_COLOURS][LOOK_BANDS][LOOK_PARTS];
    uint32_t player_solid[LOOK_PLAYER_COLOURS]; /* letters, minimap */
    uint32_t letter_fg;              /* a letter on a figure's chest */
    struct look_hud hud;
};

/* Every look's colours. */
struct looks {
    struct look_colors c[LOOK_COUNT];
};

/* Work out every look's tables (once, at start). */
void look_build(struct looks *l);

/* Surface s's texture: LOOK_TEX rows of LOOK_TEX texels, row-major, each
 * a tone '0'..'3' (0 darkest).  Static storage. */
const char *look_texture(int s);

/* The tone (0..LOOK_TONES-1) of surface s's texture at texel (tx, ty),
 * both taken modulo LOOK_TEX. */
int look_texel(int s, int tx, int ty);

/* The texture column for a hit at `offset` (0..1) along a face, mirrored
 * where needed so that a texture reads left to right from every side:
 * side_x is true for a face x = const; rd is the ray's component across
 * that face (rdx for an x face, rdy for a y face). */
int look_tex_column(double offset, bool side_x, double rd);

#endif

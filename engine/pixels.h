/*
 * pixels.h - (private to the engine) a half-block cell as two pixels.
 *
 * In the half-block looks a cell shows an upper and a lower pixel: a space
 * on the background colour when both are equal, else an upper half block
 * (foreground above, background below) or a lower half block (the other
 * way round).  The renderer packs pixels into cells this way and the
 * sprite pass unpacks, repaints one pixel and packs again.
 */
#ifndef W3D_ENGINE_PIXELS_H
#define W3D_ENGINE_PIXELS_H

#include <stdbool.h>
#include <stdint.h>

#include "w3d/frame.h"

/* A cell showing `up` over `lo`.  Where one of the two is backdrop (floor
 * or ceiling: up_backdrop says the upper one is and the lower is not) it
 * becomes the background, so that the cells along a wall's edge share
 * their background with the backdrop beside them: fewer colour changes on
 * the wire. */
static inline struct cell pixel_pair(uint32_t up, uint32_t lo,
                                     bool up_backdrop)
{
    if (up == lo)
        return cell_make(' ', 0, COLOR_DEFAULT, up);
    if (up_backdrop)
        return cell_make(GLYPH_LOWER_HALF, 0, lo, up);
    return cell_make(GLYPH_UPPER_HALF, 0, up, lo);
}

/* The two pixels of a cell made by pixel_pair() (any other glyph counts
 * as its background twice). */
static inline void pixel_split(const struct cell *c, uint32_t *up,
                               uint32_t *lo)
{
    uint32_t ch = cell_ch(c);
    *up = ch == GLYPH_UPPER_HALF ? c->fg : c->bg;
    *lo = ch == GLYPH_LOWER_HALF ? c->fg : c->bg;
}

#endif

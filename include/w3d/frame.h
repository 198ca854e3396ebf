/*
 * frame.h - a grid of character cells: what one client's screen should show.
 *
 * A frame is W x H cells, each a printable ASCII character (0x20..0x7e) and
 * an attribute byte.  Cell (x, y) is column x, row y, both from 0 at the top
 * left.  The renderer draws into frames, the server's encoder turns the
 * difference between two frames into terminal bytes.
 *
 * Memory: frame_init()/frame_resize() allocate the cell array once (never per
 * frame); frame_free() releases it.  The caller owns the struct.
 */
#ifndef W3D_FRAME_H
#define W3D_FRAME_H

#include <stdbool.h>
#include <stddef.h>

enum {
    FRAME_SIDE_MAX = 1000 /* largest width or height a frame may have */
};

/* Attribute bits: only what every ANSI terminal shows (and libvterm, which
 * the tests use as the client's screen, can read back).  Colours are a 3-bit
 * foreground index: 0 is the terminal's default, 1..7 are SGR 31..37 (red,
 * green, yellow, blue, magenta, cyan, white).  Bits 6..7 must be 0. */
enum {
    ATTR_BOLD = 1 << 0,
    ATTR_UNDERLINE = 1 << 1,
    ATTR_REVERSE = 1 << 2,
    ATTR_FG_SHIFT = 3,
    ATTR_FG_MASK = 7 << 3,
    ATTR_MASK = ATTR_BOLD | ATTR_UNDERLINE | ATTR_REVERSE | ATTR_FG_MASK
};
#define ATTR_FG(c) ((unsigned char)(((c) & 7) << ATTR_FG_SHIFT))

struct cell {
    char ch;            /* printable ASCII */
    unsigned char attr; /* ATTR_* bits */
};

struct frame {
    int w, h;           /* 1..FRAME_SIDE_MAX each */
    struct cell *cells; /* w*h, row-major; owned */
};

/* Allocate a w x h frame of blanks.  Returns 0, or negative for a size out
 * of range or no memory (then *f is zeroed). */
int frame_init(struct frame *f, int w, int h);

/* Change the size (contents become blanks).  On failure *f is unchanged. */
int frame_resize(struct frame *f, int w, int h);

/* Release the cells and zero *f. */
void frame_free(struct frame *f);

/* Set every cell to c. */
void frame_fill(struct frame *f, struct cell c);

/* Cells equal in both frames (same size required, else false). */
bool frame_equal(const struct frame *a, const struct frame *b);

/* Copy src into dst, which must have the same size. */
void frame_copy(struct frame *dst, const struct frame *src);

/* Write s (ASCII; other bytes become '?') from (x, y) rightwards with attr,
 * clipped to the frame.  Returns the number of cells written. */
int frame_text(struct frame *f, int x, int y, const char *s,
               unsigned char attr);

/* The cell at (x, y); the caller guarantees 0 <= x < w, 0 <= y < h. */
static inline struct cell *frame_at(struct frame *f, int x, int y)
{
    return &f->cells[(size_t)y * (size_t)f->w + (size_t)x];
}

#endif

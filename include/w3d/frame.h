/*
 * frame.h - a grid of character cells: what one client's screen should show.
 *
 * A frame is W x H cells.  Each cell holds a glyph (a Unicode code point),
 * attribute bits (bold, underline, reverse), and a foreground and a
 * background colour.  Cell (x, y) is column x, row y, both from 0 at the
 * top left.  The renderer draws into frames, the encoder turns the
 * difference between two frames into terminal bytes, for what each
 * terminal can show (an ASCII client gets '?' for other glyphs, a
 * 16-colour one the nearest of its colours).
 *
 * A cell is 12 bytes and has no padding, so two frames compare with one
 * memcmp: the glyph word keeps the code point in its low 21 bits and the
 * attribute bits in its top byte; a colour word keeps its kind in bits
 * 24..25 and the colour below.  Build cells with cell_make() and read them
 * with cell_ch() / cell_attr(): never compare the glyph word with a
 * character directly.
 *
 * Memory: frame_init()/frame_resize() allocate the cell array once (never per
 * frame); frame_free() releases it.  The caller owns the struct.
 */
#ifndef W3D_FRAME_H
#define W3D_FRAME_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

enum {
    FRAME_SIDE_MAX = 1000 /* largest width or height a frame may have */
};

/* Attribute bits: what every ANSI terminal shows (and libvterm, which the
 * tests use as the client's screen, can read back). */
enum {
    ATTR_BOLD = 1 << 0,
    ATTR_UNDERLINE = 1 << 1,
    ATTR_REVERSE = 1 << 2,
    ATTR_MASK = ATTR_BOLD | ATTR_UNDERLINE | ATTR_REVERSE
};

/*
 * Colours.  A colour is a uint32_t of one of three kinds:
 *
 *   COLOR_DEFAULT        the terminal's own foreground or background (0)
 *   COLOR_INDEX(i)       xterm palette entry i, 0..255: 0..7 the ANSI
 *                        colours (SGR 30..37), 8..15 their bright forms,
 *                        16..231 a 6x6x6 cube, 232..255 a grey ramp
 *   COLOR_RGB(r, g, b)   24-bit colour
 *
 * The renderer picks colours the client's look can show; the encoder maps
 * anything beyond them down (see encode.h).
 */
enum {
    COLOR_KIND_SHIFT = 24,
    COLOR_KIND_DEFAULT = 0,
    COLOR_KIND_INDEX = 1,
    COLOR_KIND_RGB = 2
};
#define COLOR_DEFAULT 0u
#define COLOR_INDEX(i) \
    ((uint32_t)COLOR_KIND_INDEX << COLOR_KIND_SHIFT | ((uint32_t)(i) & 0xffu))
#define COLOR_RGB(r, g, b)                                                \
    ((uint32_t)COLOR_KIND_RGB << COLOR_KIND_SHIFT |                       \
     ((uint32_t)(r) & 0xffu) << 16 | ((uint32_t)(g) & 0xffu) << 8 |       \
     ((uint32_t)(b) & 0xffu))

static inline int color_kind(uint32_t c)
{
    return (int)(c >> COLOR_KIND_SHIFT);
}

/* The index of a COLOR_INDEX colour; the r, g, b of a COLOR_RGB one. */
static inline int color_index(uint32_t c) { return (int)(c & 0xffu); }
static inline int color_r(uint32_t c) { return (int)(c >> 16 & 0xffu); }
static inline int color_g(uint32_t c) { return (int)(c >> 8 & 0xffu); }
static inline int color_b(uint32_t c) { return (int)(c & 0xffu); }

/* How many colours a terminal shows, fewest first. */
enum color_depth {
    COLOR_DEPTH_8,   /* SGR 30..37 only: the seed's players, nothing else */
    COLOR_DEPTH_16,  /* the 16 ANSI colours (SGR 30..37, 90..97) */
    COLOR_DEPTH_256, /* the xterm palette (SGR 38;5;n) */
    COLOR_DEPTH_RGB  /* 24-bit (SGR 38;2;r;g;b) */
};

/* The 24-bit colour xterm's default palette gives entry i (0..255). */
uint32_t color_xterm_rgb(int i);

/* What the nearest 256-colour entry keeps first: the hue (a wall, read
 * by its colour), or the lightness (the floor and the ceiling, which fill
 * half the screen with a dark shade). */
enum color_keep { COLOR_KEEP_HUE, COLOR_KEEP_LIGHT };

/* The xterm palette entry among 16..255 (the cube and the greys, which
 * every terminal shows alike) nearest to (r, g, b), by a distance that
 * keeps hue or lightness first: losing chroma costs more than gaining it,
 * so a muted colour takes a coloured entry rather than a grey (frame.c
 * says how). */
int color_nearest_256(int r, int g, int b, enum color_keep keep);

/* The entry among 0..15 nearest to palette entry i (0..255), from a table
 * made once. */
int color_index_to_16(int i);

/* Colour c as a terminal of the given depth can show it: RGB to the
 * nearest 256-palette entry, 256 to 16, bright to normal for depth 8;
 * COLOR_DEFAULT stays. */
uint32_t color_reduce(uint32_t c, enum color_depth depth);

/* Glyphs beyond ASCII that the renderer uses (all one column wide). */
enum {
    GLYPH_UPPER_HALF = 0x2580, /* upper half block: fg above, bg below */
    GLYPH_LOWER_HALF = 0x2584,
    GLYPH_FULL = 0x2588
};

enum {
    CELL_CH_MASK = 0x1fffff, /* code point bits of the glyph word */
    CELL_ATTR_SHIFT = 24     /* attribute bits above them */
};

struct cell {
    uint32_t ch; /* code point | attr << CELL_ATTR_SHIFT: use cell_ch(),
                  * cell_attr(), cell_make() */
    uint32_t fg; /* COLOR_* */
    uint32_t bg; /* COLOR_* */
};

static inline struct cell cell_make(uint32_t ch, unsigned attr, uint32_t fg,
                                    uint32_t bg)
{
    struct cell c = {(ch & CELL_CH_MASK) |
                         (uint32_t)(attr & ATTR_MASK) << CELL_ATTR_SHIFT,
                     fg, bg};
    return c;
}

/* A plain ASCII cell: character and attributes, default colours. */
static inline struct cell cell_ascii(char ch, unsigned attr)
{
    return cell_make((unsigned char)ch, attr, COLOR_DEFAULT, COLOR_DEFAULT);
}

static inline uint32_t cell_ch(const struct cell *c)
{
    return c->ch & CELL_CH_MASK;
}

static inline unsigned cell_attr(const struct cell *c)
{
    return (c->ch >> CELL_ATTR_SHIFT) & ATTR_MASK;
}

static inline bool cell_equal(const struct cell *a, const struct cell *b)
{
    return a->ch == b->ch && a->fg == b->fg && a->bg == b->bg;
}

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

/* Write s (ASCII; other bytes become '?') from (x, y) rightwards with attr
 * and the colours fg and bg, clipped to the frame.  Returns the number of
 * cells written. */
int frame_text(struct frame *f, int x, int y, const char *s, unsigned attr,
               uint32_t fg, uint32_t bg);

/* The cell at (x, y); the caller guarantees 0 <= x < w, 0 <= y < h. */
static inline struct cell *frame_at(struct frame *f, int x, int y)
{
    return &f->cells[(size_t)y * (size_t)f->w + (size_t)x];
}

#endif

/*
 * vt.h - a client's screen for tests: libvterm (0.1.4) behind a small API.
 *
 * A `struct vt` is a w x h terminal emulator.  Feed it the bytes a client
 * would receive, then read back what its screen shows as w3d cells
 * (character + ATTR_* bits), compare it with a frame, and ask about the
 * state the server is responsible for: alternate screen, cursor visibility,
 * cursor position, current SGR pen.  Used by unit tests (the encoder) and
 * integration tests (a whole session over a socket).
 *
 * Reading cells (as struct cell, frame.h):
 *  - the glyph: the cell's code point if it is one column wide and
 *    printable (ASCII or the BMP), ' ' for an empty cell, '?' for anything
 *    else (controls, combining characters, wide characters).
 *  - attributes: ATTR_BOLD, ATTR_UNDERLINE (any underline style),
 *    ATTR_REVERSE; what a frame cannot hold (italic, blink, strike,
 *    font...) sets VT_ATTR_ALIEN_STYLE in the cell's attribute byte, so
 *    such a cell never equals a frame cell.
 *  - colours: exactly as the frame holds them (COLOR_DEFAULT, the palette
 *    index of SGR 30..37, 90..97 and 38;5;n, or RGB).
 *
 * Memory: vt_new() allocates everything (the libvterm instance included);
 * vt_free() releases it.  Every other function only reads or writes the
 * caller's arguments; strings returned through buffers are the caller's.
 * Not thread-safe per instance (libvterm is not).
 *
 * The Makefile has no -Itests/lib: from tests/unit or tests/integration,
 * include it as "../lib/vt.h" (files in tests/lib use "vt.h").
 */
#ifndef W3D_TESTS_VT_H
#define W3D_TESTS_VT_H

#include <stdbool.h>
#include <stddef.h>

#include "w3d/frame.h"

enum {
    VT_ATTR_ALIEN_COLOUR = 1 << 6,
    VT_ATTR_ALIEN_STYLE = 1 << 7
};

struct vt;

/* A w x h screen (1..FRAME_SIDE_MAX each), after a hard reset: blank,
 * cursor at (0, 0), visible, main screen, UTF-8 input.  NULL on failure. */
struct vt *vt_new(int w, int h);

/* Release it; NULL is fine. */
void vt_free(struct vt *vt);

/* Interpret n bytes as terminal input (what the server sent). */
void vt_feed(struct vt *vt, const void *bytes, size_t n);

/* Current size. */
int vt_width(const struct vt *vt);
int vt_height(const struct vt *vt);

/* Change the size, as a client window resize does (libvterm keeps what
 * fits).  Returns 0, or -1 for a size out of range. */
int vt_resize(struct vt *vt, int w, int h);

/* The cell at column x, row y (0-based); a blank for outside the screen. */
struct cell vt_cell(const struct vt *vt, int x, int y);

/* Copy the screen into f, which must already be vt_width x vt_height.
 * Alien attributes keep their VT_ATTR_* bits.  Returns 0, or -1 if the
 * sizes differ (f untouched). */
int vt_to_frame(const struct vt *vt, struct frame *f);

/* Does a screen cell show what cell `want` should?  Equal, or both spaces
 * with the same background and neither underline nor reverse: such a
 * space shows no foreground and no boldness, so those may differ (the
 * encoder leaves them as the pen has them). */
bool vt_cell_shows(const struct cell *screen, const struct cell *want);

/* A cell as text for messages ("U+2580 attr 0x00 fg 12 bg #203040"). */
void vt_describe(const struct cell *c, char *s, size_t n);

/* Does the screen show f (size, and vt_cell_shows() for every cell)?  If
 * not and msg is not NULL, writes a NUL-terminated description of the
 * first difference (row-major) into msg (at most msglen bytes,
 * truncated). */
bool vt_equals(const struct vt *vt, const struct frame *f, char *msg,
               size_t msglen);

/* Row y as ASCII text: vt_width characters (as vt_cell()'s glyph, '?'
 * beyond ASCII, trailing blanks kept) and a NUL, truncated to fit n bytes.  Returns the characters
 * written, or 0 for a row out of range (then s is "" if n > 0). */
size_t vt_row_text(const struct vt *vt, int y, char *s, size_t n);

/* Terminal state, as set by the bytes fed so far. */
bool vt_altscreen(const struct vt *vt);      /* ?1049h / ?47h active */
bool vt_cursor_visible(const struct vt *vt); /* ?25h (default) vs ?25l */
void vt_cursor(const struct vt *vt, int *x, int *y); /* 0-based column/row */

/* The SGR pen new characters would get: its attribute bits as vt_cell()
 * reports them, plus VT_ATTR_ALIEN_COLOUR when its foreground or
 * background is not the default. */
unsigned vt_pen_attr(const struct vt *vt);

/* The pen as a cell: its attribute bits (as vt_cell() reports them) and
 * its colours, glyph ' '. */
struct cell vt_pen(const struct vt *vt);

#endif

/*
 * encode.h - turn frames into the ANSI bytes that make a terminal show them.
 *
 * The encoder keeps, per client, a `struct term`: what it knows of that
 * terminal's state after the bytes it has produced (cursor cell, current SGR
 * attributes), so that the next frame can be sent as only the cells that
 * changed, reached by the cheapest cursor movement, with SGR only where the
 * attribute changes.  docs/encoding.md explains the byte-cost model.
 *
 * Coordinates in `struct term` are frame cells (0-based column x = `col`,
 * row y = `row`); the wire uses 1-based rows and columns, which only the
 * encoder ever sees.
 *
 * What a terminal can show is in `struct encode_caps` (kept in the term):
 * its colour depth, and whether it takes UTF-8.  Every cell is sent as that
 * terminal can show it: colours beyond its depth become the nearest it has
 * (frame.h's color_reduce()), and a glyph it cannot show becomes '?'.  A
 * client without UTF-8 never gets a byte above 0x7e.
 *
 * Pure: no I/O, no allocation, no globals but constant tables.  Every
 * function appends to a caller-owned `struct buf` (server/buf.h) and is
 * all-or-nothing: it returns 0, or -1 when `out` lacks room, and then
 * out->len and *t are exactly as before (nothing half-written).  Frames are
 * only read; the caller owns them.  A glyph outside the printable set (a
 * broken frame: controls, C1, surrogates, code points of two columns or of
 * none) is sent as '?', so no control byte and no 0xFF ever leaves the
 * encoder.
 */
#ifndef W3D_ENCODE_H
#define W3D_ENCODE_H

#include <stdbool.h>
#include <stddef.h>

#include "buf.h"
#include "w3d/frame.h"

enum {
    TERM_UNKNOWN = -1, /* value of a struct term field the encoder cannot know */
    /* Bytes of the longest encode_enter/encode_clear/encode_leave output. */
    ENCODE_SESSION_MAX = 32
};

/* What a terminal can show, and the optional controls it is known to
 * implement (caps.h decides from its names; both off for a terminal that
 * is not known to have them). */
struct encode_caps {
    enum color_depth depth; /* colours (frame.h); COLOR_DEPTH_8 is the
                             * seed's: SGR 30..37 and nothing else */
    bool utf8;              /* takes UTF-8 (else ASCII only) */
    bool rep;               /* REP, CSI n b: repeats the graphic character
                             * just printed (any glyph sent, UTF-8 too) n
                             * times, as if printed n more times */
    bool ich_dch;           /* ICH, CSI n @ and DCH, CSI n P: insert n
                             * blank cells at the cursor / delete n cells
                             * there, shifting the rest of the line right /
                             * left; the cursor stays */
};

/* What the encoder knows of one client's terminal. */
struct term {
    int row, col;       /* cursor cell (0-based), both TERM_UNKNOWN if
                         * unknown */
    int attr;           /* current SGR attributes as ATTR_* bits, or
                         * TERM_UNKNOWN: then fg and bg are unknown too */
    uint32_t fg, bg;    /* current SGR colours, as sent (COLOR_*) */
    struct encode_caps caps;
};

/* A new client's terminal: nothing known, shows caps. */
void encode_term_init(struct term *t, struct encode_caps caps);

/* Forget the cursor and the pen (caps stay): the next output positions the
 * cursor absolutely and sets SGR with a reset.  Use after anything else
 * wrote to the terminal. */
void encode_term_unknown(struct term *t);

/* A true upper bound of the bytes of one encode_diff() or encode_full() of
 * a w x h frame plus one session sequence (encode_enter/clear/leave) before
 * or after it, so one buffer of this size always holds "enter + full
 * redraw" or any single frame.  0 for a size outside 1..FRAME_SIDE_MAX. */
size_t encode_max_bytes(int w, int h);

/* Start a session: alternate screen, hide the cursor, reset SGR, clear,
 * home.  Afterwards *t is known: blank screen (spaces, attribute 0), cursor
 * at cell (0, 0), attribute 0; the caller's "previous frame" is a blank
 * frame, so the first frame can be an encode_diff() against blanks.
 * Returns 0 or -1 (no room). */
int encode_enter(struct term *t, struct buf *out);

/* End a session (quit, disconnect, shutdown): reset attributes, show the
 * cursor, leave the alternate screen.  *t becomes unknown except attr (0).
 * Returns 0 or -1 (no room). */
int encode_leave(struct term *t, struct buf *out);

/* Redraw key / resize: hide the cursor again, reset SGR, clear, home.  The
 * terminal then shows a blank frame, as after encode_enter(); follow with
 * encode_diff() against a blank frame (cheapest) or encode_full().
 * Returns 0 or -1 (no room). */
int encode_clear(struct term *t, struct buf *out);

/* Bring a terminal that shows `prev` to show `next` (same size), sending
 * only the changed cells, inside synchronized output (CSI ?2026h ... l).
 * With t->caps.rep, runs of equal cells may be sent as one cell and a REP;
 * with t->caps.ich_dch, a row whose content moved sideways (turning,
 * strafing) may first be shifted with one ICH or DCH.
 * Equal frames produce no bytes at all.  *t must describe the terminal
 * (position fields beyond the frame are treated as unknown) and is updated.
 * Returns 0; -1 if out lacks room; -2 if the sizes differ (nothing written,
 * *t unchanged, in both error cases). */
int encode_diff(struct term *t, const struct frame *prev,
                const struct frame *next, struct buf *out);

/* Draw every cell of `next` from the home position, inside synchronized
 * output, whatever the screen showed.  SGR is sent only when the pen
 * changes, or, if sgr_every_cell, as a complete SGR (reset + attributes +
 * colours) before every cell - the naive encoding, kept for the benchmark
 * that compares with the seed.  Returns 0 or -1 (no room; *t unchanged). */
int encode_full(struct term *t, const struct frame *next, bool sgr_every_cell,
                struct buf *out);

#endif

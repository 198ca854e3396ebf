/*
 * peer.h - ncurses as the byte benchmark's peer: the same frames drawn
 * through libncursesw's own screen optimisation, and the bytes it writes.
 *
 * A peer is one ncurses screen made with newterm() for a terminal type
 * (TERM xterm-256color for the colour looks up to 256 colours,
 * xterm-direct2 for 24-bit colour: see peer.c for why that one) on a
 * temporary file; peer_frame() puts every cell of a frame into the curses
 * screen (setcchar + mvadd_wch, an extended colour pair per fg/bg couple)
 * and calls doupdate(), and hands back exactly the bytes ncurses wrote for
 * it.  ncurses decides everything else: cursor moves, SGR, and whatever
 * its terminal description offers (REP, ICH/DCH, ECH, ...).
 *
 * peer_view() gives the frame as ncurses can show it on that terminal
 * type (colours reduced to its depth, the few 24-bit values a direct-colour
 * description cannot express moved to their nearest), which is what a
 * libvterm screen fed the peer's bytes must show.
 *
 * Memory: peer_new() allocates the peer (and ncurses its screen);
 * peer_free() releases both.  One peer at a time: ncurses keeps a current
 * screen.
 */
#ifndef W3D_BENCH_PEER_H
#define W3D_BENCH_PEER_H

#include <stddef.h>

#include "w3d/frame.h"

struct peer;

/* A w x h ncurses screen for colour depth d (COLOR_DEPTH_8 .. _RGB).
 * NULL on failure, with a message on stderr. */
struct peer *peer_new(int w, int h, enum color_depth d);

/* Release it; NULL is fine. */
void peer_free(struct peer *p);

/* Draw f (peer_new's size) and update the screen.  *bytes and *n are what
 * ncurses wrote for it (the first call includes its start-up sequences),
 * valid until the next call.  Returns 0, or -1 with a message on stderr. */
int peer_frame(struct peer *p, const struct frame *f,
               const unsigned char **bytes, size_t *n);

/* Write into out (f's size) what the peer's terminal shows for f. */
void peer_view(const struct peer *p, const struct frame *f,
               struct frame *out);

/* The library's version ("ncurses 6.4.20221231"). */
const char *peer_version(void);

/* The terminal type the peer was made for ("xterm-256color"...). */
const char *peer_term(const struct peer *p);

#endif

/*
 * caps.h - what a client's terminal can show, from what it says about
 * itself: its terminal type names (telnet TTYPE, SSH's pty request, or
 * $TERM), MTTS bits, $COLORTERM and the locale.
 *
 * The table (docs/telnet.md has it with what each known client sends):
 *
 *   name                                        colours
 *   ends in -DIRECT, contains TRUECOLOR or      24-bit
 *     -24BIT (COLORTERM truecolor or 24bit)
 *   ends in -256COLOR, starts with XTERM,       256
 *     PUTTY, MUDLET, TINTIN++
 *   ANSI (Windows telnet), LINUX, ends in        16
 *     -16COLOR or -COLOR, starts with RXVT
 *   anything else, or nothing                   8 (the seed look)
 *
 * "MTTS <bits>" (the Mud Terminal Type Standard, sent last by TinTin++ and
 * Mudlet) adds: 1 ANSI colours (16), 4 UTF-8, 8 256 colours, 256 24-bit.
 * Several names (a telnet client cycles through them) give the most any of
 * them says.  Names compare without regard to case.
 *
 * The optional controls (REP, ICH/DCH: encode.h) come from the first name
 * alone, the terminal the client itself says it is (later names are
 * fallbacks, a MUD client's second name is the terminal it emulates for
 * others), and only for names that every terminal sending them
 * implements them under:
 *
 *   name                                        REP   ICH/DCH
 *   XTERM-KITTY (kitty), ALACRITTY              yes   yes
 *   other XTERM..., TMUX..., SCREEN..., LINUX,   no    yes
 *     PUTTY..., RXVT..., VTE..., KONSOLE...,
 *     GNOME..., FOOT..., WEZTERM, ST..., MINTTY,
 *     ITERM2, VT220..VT520
 *   anything else (ANSI, VT100, MUD clients,     no    no
 *     MTTS, unknown), or no name
 *
 * docs/telnet.md has the reasons.
 *
 * No telnet client says whether it takes UTF-8 (only MTTS can): otherwise
 * UTF-8 stays unknown and the server probes it (caps_probe_*).  The local
 * program reads it from the locale.
 *
 * Pure: no I/O, no allocation, no globals.
 */
#ifndef W3D_CAPS_H
#define W3D_CAPS_H

#include <stdbool.h>
#include <stddef.h>

#include "buf.h"
#include "encode.h"
#include "w3d/frame.h"
#include "w3d/look.h"

enum caps_utf8 { CAPS_UTF8_UNKNOWN, CAPS_UTF8_NO, CAPS_UTF8_YES };

struct caps {
    enum color_depth depth; /* colours it shows */
    enum caps_utf8 utf8;    /* takes UTF-8 (half blocks, box drawing) */
    bool rep;               /* implements REP (encode.h), UTF-8 included */
    bool ich_dch;           /* implements ICH and DCH */
    int names;              /* names added so far */
};

/* Nothing known: the seed's terminal, UTF-8 unknown. */
void caps_init(struct caps *c);

/* Add what one terminal type name says (a TTYPE answer, "MTTS 137"
 * included, or $TERM). */
void caps_add_name(struct caps *c, const char *name);

/* Add $COLORTERM ("truecolor" or "24bit": 24-bit) and the locale (the
 * first set of LC_ALL, LC_CTYPE, LANG; UTF-8 when it names UTF-8, else
 * not); any of them may be NULL. */
void caps_add_env(struct caps *c, const char *colorterm, const char *lc_all,
                  const char *lc_ctype, const char *lang);

/* The best look c can show: truecolor, 256, ansi16 or seed by depth. */
enum look caps_look(const struct caps *c);

/* What the encoder may send to a terminal with caps c for look l: l's
 * colours (never more than c shows) and UTF-8 only when known to work. */
struct encode_caps caps_encode(const struct caps *c, enum look l);

/*
 * The UTF-8 probe.  A terminal that takes UTF-8 moves the cursor one column
 * for the three bytes of a half block; one that does not moves it two or
 * three (or prints nothing and stays).  caps_probe_start() appends: move
 * to row CAPS_PROBE_ROW column 1, ask the cursor position (CSI 6 n), print
 * the upper half block, ask again.  The two answers (CSI row ; col R, from
 * the key decoder) go to caps_probe_answer(); the probe row is not row 1,
 * so an answer cannot be mistaken for F3 with modifiers (CSI 1 ; m R).
 * Print it where the next frame overwrites it (the first frame does).
 */
enum { CAPS_PROBE_ROW = 2, CAPS_PROBE_LEN = 17 };

struct caps_probe {
    int answers;  /* answers seen (0, 1, 2) */
    int col0;     /* column of the first */
};

/* Append the probe (CAPS_PROBE_LEN bytes) to out and reset p.  Returns 0,
 * or -1 if out lacks room (nothing written). */
int caps_probe_start(struct caps_probe *p, struct buf *out);

/* One cursor position report.  Returns true when it completes the probe,
 * with c->utf8 set. */
bool caps_probe_answer(struct caps_probe *p, struct caps *c, int row,
                       int col);

#endif

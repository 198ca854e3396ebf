/*
 * tty.h - the choices the local program makes about its terminal, as pure
 * functions: the raw mode it asks for, what the environment says the
 * terminal shows, and the bytes that give the terminal back.
 *
 * The program (local.c) does the system calls (tcgetattr, tcsetattr,
 * getenv, write); these only decide, so the unit tests check every choice
 * without a terminal.  No I/O, no allocation, no globals.
 */
#ifndef W3D_TTY_H
#define W3D_TTY_H

#include <termios.h>

#include "buf.h"
#include "caps.h"
#include "session.h"

enum {
    /* The most bytes tty_restore() appends. */
    TTY_RESTORE_MAX = 64
};

/*
 * The raw mode for playing, from the terminal's settings t (as tcgetattr
 * gave them): keys arrive one byte at a time as typed, nothing is echoed,
 * no key makes a signal (Ctrl-C, Ctrl-Z and Ctrl-\ arrive as bytes), Ctrl-S
 * and Ctrl-Q do not stop output, CR is not turned into LF, 8-bit bytes are
 * kept whole, and output is sent as written (no LF to CR LF).  A read waits
 * for one byte at least (VMIN 1, VTIME 0).  Everything else (speed, IUTF8,
 * the control characters) is kept as it was.
 */
struct termios tty_raw(struct termios t);

/* What the environment says about the terminal: $TERM, $COLORTERM and the
 * locale variables, each NULL when unset. */
struct tty_env {
    const char *term;
    const char *colorterm;
    const char *lc_all;
    const char *lc_ctype;
    const char *lang;
};

/*
 * What a terminal with environment e shows, as the server learns it from
 * telnet's terminal type: the colours from TERM and COLORTERM, UTF-8 from
 * the locale (LC_ALL, else LC_CTYPE, else LANG).  With no locale set at all
 * UTF-8 stays unknown, and the session probes the terminal (caps.h).
 */
struct caps tty_caps(const struct tty_env *e);

/*
 * Append the bytes that give the terminal back in the state it was before
 * the game, whatever the session sent so far: end synchronized output (a
 * frame cut short by a signal leaves it on), then the session's restore
 * (kitty keyboard flags popped, attributes reset, cursor shown, main
 * screen).  At most TTY_RESTORE_MAX bytes.  Returns 0 or -1 (no room,
 * nothing appended).
 */
int tty_restore(const struct session *s, struct buf *out);

/*
 * The same bytes for Ctrl-Z, through session_suspend(): afterwards the
 * session knows nothing of the terminal, and after session_resume() its
 * next frame enters the game screen again and redraws it whole.  Returns 0
 * or -1 (no room, nothing appended).
 */
int tty_suspend(struct session *s, struct buf *out);

#endif

/*
 * tty.c - the local program's terminal choices (tty.h), pure.
 *
 * The raw mode is cfmakeraw()'s (plus INPCK, as kilo clears it too), spelt
 * out so that each flag is a decision a test can check and a reader can
 * look up (termios(3)):
 *
 *   input   IGNBRK BRKINT  a break is neither ignored nor a SIGINT
 *           PARMRK INPCK   no parity marking or checking
 *           ISTRIP         8-bit bytes kept (UTF-8, kitty key codes)
 *           INLCR IGNCR    CR and LF arrive as typed: Enter is CR
 *           ICRNL
 *           IXON           Ctrl-S and Ctrl-Q are keys, not flow control
 *   output  OPOST          bytes go out as written: the encoder writes
 *                          CR LF itself and never a bare LF
 *   local   ECHO ECHONL    nothing typed is echoed
 *           ICANON         no line editing: each byte as it comes
 *           ISIG           Ctrl-C, Ctrl-Z, Ctrl-\ are keys, no signals
 *           IEXTEN         Ctrl-V and Ctrl-O are keys too
 *   control CSIZE PARENB   8 data bits, no parity
 *   VMIN 1, VTIME 0        read() returns once one byte is there, and
 *                          0 only at end of file (the terminal hung up)
 *
 * (cfmakeraw() itself is not in POSIX, and would hide these choices.)
 */
#include "tty.h"

/* End synchronized output (encode.c starts every frame with CSI ?2026h). */
static const char sync_off[] = "\x1b[?2026l";

struct termios tty_raw(struct termios t)
{
    t.c_iflag &= ~(tcflag_t)(IGNBRK | BRKINT | PARMRK | INPCK | ISTRIP |
                             INLCR | IGNCR | ICRNL | IXON);
    t.c_oflag &= ~(tcflag_t)OPOST;
    t.c_lflag &= ~(tcflag_t)(ECHO | ECHONL | ICANON | ISIG | IEXTEN);
    t.c_cflag &= ~(tcflag_t)(CSIZE | PARENB);
    t.c_cflag |= CS8;
    t.c_cc[VMIN] = 1;
    t.c_cc[VTIME] = 0;
    return t;
}

struct caps tty_caps(const struct tty_env *e)
{
    struct caps c;
    caps_init(&c);
    if (e->term)
        caps_add_name(&c, e->term);
    caps_add_env(&c, e->colorterm, e->lc_all, e->lc_ctype, e->lang);
    return c;
}

int tty_restore(const struct session *s, struct buf *out)
{
    size_t before = out->len;
    if (buf_str(out, sync_off) < 0 || session_restore(s, out) < 0) {
        out->len = before;
        return -1;
    }
    return 0;
}

int tty_suspend(struct session *s, struct buf *out)
{
    size_t before = out->len;
    if (buf_str(out, sync_off) < 0 || session_suspend(s, out) < 0) {
        out->len = before;
        return -1;
    }
    return 0;
}

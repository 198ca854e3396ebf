/*
 * test_tty.c - the local program's terminal choices (local/tty.c): the raw
 * mode, field by field; the look and UTF-8 it reads from the environment;
 * and the bytes it sends on entering, suspending, resuming and leaving,
 * through a real session.  The expected bytes are written out in full, so
 * that any change to what reaches a player's terminal shows here.
 */
#define _DEFAULT_SOURCE /* ECHOCTL, ECHOKE, IUTF8: Linux flags a raw mode keeps */
#include <criterion/criterion.h>
#include <string.h>

#include "session.h"
#include "tty.h"

/* --- raw mode ----------------------------------------------------------------- */

/* What `stty sane` leaves on Linux, with 7 bits and parity on too, so that
 * every flag the raw mode clears starts set. */
static struct termios cooked(void)
{
    struct termios t;
    memset(&t, 0, sizeof t);
    t.c_iflag = BRKINT | ICRNL | IXON | IXANY | IMAXBEL | IUTF8 | INPCK |
                ISTRIP | INLCR | IGNCR | PARMRK | IGNBRK | IXOFF;
    t.c_oflag = OPOST | ONLCR;
    t.c_cflag = CS7 | PARENB | CREAD | HUPCL;
    t.c_lflag = ISIG | ICANON | IEXTEN | ECHO | ECHOE | ECHOK | ECHONL |
                ECHOCTL | ECHOKE;
    t.c_cc[VINTR] = 3;
    t.c_cc[VSUSP] = 26;
    t.c_cc[VMIN] = 0;
    t.c_cc[VTIME] = 5;
    cfsetispeed(&t, B38400);
    cfsetospeed(&t, B38400);
    return t;
}

Test(tty, raw_mode_input_flags)
{
    struct termios r = tty_raw(cooked());
    const struct {
        tcflag_t bit;
        const char *name;
        bool set;
    } flags[] = {
        {IGNBRK, "IGNBRK", false}, {BRKINT, "BRKINT", false},
        {PARMRK, "PARMRK", false}, {INPCK, "INPCK", false},
        {ISTRIP, "ISTRIP", false}, {INLCR, "INLCR", false},
        {IGNCR, "IGNCR", false},   {ICRNL, "ICRNL", false},
        {IXON, "IXON", false},
        /* kept as they were */
        {IXANY, "IXANY", true},    {IMAXBEL, "IMAXBEL", true},
        {IUTF8, "IUTF8", true},    {IXOFF, "IXOFF", true},
    };
    for (size_t i = 0; i < sizeof flags / sizeof flags[0]; i++)
        cr_assert_eq((r.c_iflag & flags[i].bit) != 0, flags[i].set,
                     "c_iflag %s should be %s", flags[i].name,
                     flags[i].set ? "kept" : "off");
}

Test(tty, raw_mode_output_local_and_control_flags)
{
    struct termios r = tty_raw(cooked());
    cr_assert_eq(r.c_oflag & OPOST, 0, "OPOST: output as written");
    cr_assert_neq(r.c_oflag & ONLCR, 0, "ONLCR kept (OPOST off disables it)");
    const struct {
        tcflag_t bit;
        const char *name;
        bool set;
    } lflags[] = {
        {ECHO, "ECHO", false},     {ECHONL, "ECHONL", false},
        {ICANON, "ICANON", false}, {ISIG, "ISIG", false},
        {IEXTEN, "IEXTEN", false},
        {ECHOE, "ECHOE", true},    {ECHOK, "ECHOK", true},
        {ECHOCTL, "ECHOCTL", true}, {ECHOKE, "ECHOKE", true},
    };
    for (size_t i = 0; i < sizeof lflags / sizeof lflags[0]; i++)
        cr_assert_eq((r.c_lflag & lflags[i].bit) != 0, lflags[i].set,
                     "c_lflag %s should be %s", lflags[i].name,
                     lflags[i].set ? "kept" : "off");
    cr_assert_eq(r.c_cflag & CSIZE, CS8, "8 data bits");
    cr_assert_eq(r.c_cflag & PARENB, 0, "no parity");
    cr_assert_neq(r.c_cflag & CREAD, 0, "CREAD kept");
    cr_assert_neq(r.c_cflag & HUPCL, 0, "HUPCL kept");
}

Test(tty, raw_mode_reads_and_keeps_the_rest)
{
    struct termios c = cooked(), r = tty_raw(c);
    cr_assert_eq(r.c_cc[VMIN], 1, "a read waits for one byte");
    cr_assert_eq(r.c_cc[VTIME], 0, "and no longer");
    cr_assert_eq(r.c_cc[VINTR], 3, "control characters kept");
    cr_assert_eq(r.c_cc[VSUSP], 26);
    cr_assert_eq(cfgetispeed(&r), B38400, "speed kept");
    cr_assert_eq(cfgetospeed(&r), B38400);
    /* from every bit set: exactly the raw mode's bits go */
    struct termios all;
    memset(&all, 0xff, sizeof all);
    r = tty_raw(all);
    cr_assert_eq(r.c_iflag, ~(tcflag_t)(IGNBRK | BRKINT | PARMRK | INPCK |
                                        ISTRIP | INLCR | IGNCR | ICRNL |
                                        IXON));
    cr_assert_eq(r.c_oflag, ~(tcflag_t)OPOST);
    cr_assert_eq(r.c_lflag,
                 ~(tcflag_t)(ECHO | ECHONL | ICANON | ISIG | IEXTEN));
    cr_assert_eq(r.c_cflag, ~(tcflag_t)(CSIZE | PARENB) | CS8);
    /* and raw twice is raw */
    struct termios r2 = tty_raw(r);
    cr_assert_eq(memcmp(&r, &r2, sizeof r), 0);
}

/* --- the environment ---------------------------------------------------------- */

Test(tty, environment_to_look_and_utf8)
{
    const struct {
        struct tty_env env; /* TERM, COLORTERM, LC_ALL, LC_CTYPE, LANG */
        enum look look;
        enum caps_utf8 utf8;
    } rows[] = {
        {{"xterm-256color", NULL, NULL, NULL, "en_US.UTF-8"}, LOOK_256,
         CAPS_UTF8_YES},
        {{"xterm-256color", "truecolor", NULL, NULL, "en_US.UTF-8"},
         LOOK_TRUECOLOR, CAPS_UTF8_YES},
        {{"xterm-256color", "24bit", NULL, NULL, NULL}, LOOK_TRUECOLOR,
         CAPS_UTF8_UNKNOWN},
        {{"xterm-kitty", "truecolor", NULL, NULL, "C.utf8"}, LOOK_TRUECOLOR,
         CAPS_UTF8_YES},
        {{"tmux-256color", NULL, NULL, NULL, "C.UTF-8"}, LOOK_256,
         CAPS_UTF8_YES},
        {{"screen", NULL, NULL, NULL, "C.UTF-8"}, LOOK_SEED, CAPS_UTF8_YES},
        {{"xterm", NULL, NULL, NULL, "C"}, LOOK_256, CAPS_UTF8_NO},
        {{"linux", NULL, NULL, NULL, "de_DE.ISO-8859-1"}, LOOK_ANSI16,
         CAPS_UTF8_NO},
        {{"rxvt-unicode", NULL, NULL, NULL, NULL}, LOOK_ANSI16,
         CAPS_UTF8_UNKNOWN},
        {{"vt100", NULL, NULL, NULL, NULL}, LOOK_SEED, CAPS_UTF8_UNKNOWN},
        {{"dumb", NULL, NULL, NULL, NULL}, LOOK_SEED, CAPS_UTF8_UNKNOWN},
        {{NULL, NULL, NULL, NULL, NULL}, LOOK_SEED, CAPS_UTF8_UNKNOWN},
        {{NULL, "truecolor", NULL, NULL, NULL}, LOOK_TRUECOLOR,
         CAPS_UTF8_UNKNOWN},
        {{"xterm-256color", "yes", NULL, NULL, NULL}, LOOK_256,
         CAPS_UTF8_UNKNOWN},
        /* LC_ALL over LC_CTYPE over LANG; empty counts as unset */
        {{"xterm", NULL, "C", "en_US.UTF-8", "en_US.UTF-8"}, LOOK_256,
         CAPS_UTF8_NO},
        {{"xterm", NULL, "en_US.UTF-8", "C", "C"}, LOOK_256, CAPS_UTF8_YES},
        {{"xterm", NULL, NULL, "C", "en_US.UTF-8"}, LOOK_256, CAPS_UTF8_NO},
        {{"xterm", NULL, "", "", "en_US.UTF-8"}, LOOK_256, CAPS_UTF8_YES},
        {{"xterm", NULL, "", "", ""}, LOOK_256, CAPS_UTF8_UNKNOWN},
    };
    for (size_t i = 0; i < sizeof rows / sizeof rows[0]; i++) {
        const struct tty_env *e = &rows[i].env;
        struct caps c = tty_caps(e);
        cr_assert_eq(caps_look(&c), rows[i].look,
                     "TERM=%s COLORTERM=%s LANG=%s: %s, expected %s", e->term,
                     e->colorterm, e->lang, look_name(caps_look(&c)),
                     look_name(rows[i].look));
        cr_assert_eq(c.utf8, rows[i].utf8, "row %zu: utf8 %d, expected %d",
                     i, c.utf8, rows[i].utf8);
    }
}

/* --look caps what the environment says, as the server's --look does. */
Test(tty, the_look_flag_caps_the_environment)
{
    struct tty_env e = {"xterm-256color", "truecolor", NULL, NULL,
                        "en_US.UTF-8"};
    struct caps c = tty_caps(&e);
    const enum look caps[] = {LOOK_SEED, LOOK_ANSI16, LOOK_256,
                              LOOK_TRUECOLOR};
    for (size_t i = 0; i < sizeof caps / sizeof caps[0]; i++) {
        struct session s;
        cr_assert_eq(session_open(&s, caps[i]), 0);
        session_terminal(&s, &c);
        cr_assert_eq(s.style.look, caps[i], "--look %s: %s",
                     look_name(caps[i]), look_name(s.style.look));
        cr_assert(s.style.utf8);
        session_close(&s, NULL);
    }
    struct tty_env plain = {"linux", NULL, NULL, NULL, "C"};
    c = tty_caps(&plain);
    struct session s;
    cr_assert_eq(session_open(&s, LOOK_TRUECOLOR), 0);
    session_terminal(&s, &c);
    cr_assert_eq(s.style.look, LOOK_ANSI16, "never more than it shows");
    cr_assert_not(s.style.utf8);
    session_close(&s, NULL);
}

/* --- entering, suspending and leaving ----------------------------------------- */

#define ENTER "\x1b[?1049h\x1b[?25l\x1b[m\x1b[2J\x1b[H"
#define LEAVE "\x1b[0m\x1b[?25h\x1b[?1049l"
#define SYNC_OFF "\x1b[?2026l"
#define KITTY_QUERY "\x1b[?u"
#define KITTY_PUSH "\x1b[>27u"
#define KITTY_POP "\x1b[<u"

/* A player of the built-in map in a terminal with environment e, as
 * local.c sets one up. */
struct tgame {
    struct map m;
    struct world w;
    struct render_opts o;
    struct sprite sprites[1];
    struct session_scratch draw;
    struct session s;
    struct session_env env;
};

static void game_open(struct tgame *g, const struct tty_env *e)
{
    char err[MAP_ERR_MAX];
    cr_assert_eq(map_load_default(&g->m, err, sizeof err), 0, "%s", err);
    struct world_config cfg;
    world_config_default(&cfg);
    cfg.capacity = 1;
    cr_assert_eq(world_init(&g->w, &g->m, &cfg), 0);
    render_opts_default(&g->o);
    cr_assert_eq(session_open(&g->s, LOOK_TRUECOLOR), 0);
    cr_assert_eq(session_join(&g->s, &g->w), 0);
    struct caps c = tty_caps(e);
    session_terminal(&g->s, &c);
    cr_assert_eq(session_resize(&g->s, 80, 24), 0);
    session_ready(&g->s);
    cr_assert_eq(session_scratch_init(&g->draw), 0);
    g->env = (struct session_env){.world = &g->w, .map = &g->m,
                                  .ropts = &g->o, .sprites = g->sprites,
                                  .scratch = &g->draw};
}

static void game_close(struct tgame *g)
{
    session_close(&g->s, &g->w);
    session_scratch_free(&g->draw);
    world_free(&g->w);
    map_free(&g->m);
}

static unsigned char bytes[1 << 18];

/* The next frame's bytes (NUL-terminated in `bytes`). */
static struct buf frame(struct tgame *g)
{
    struct buf b = buf_over(bytes, sizeof bytes - 1);
    cr_assert_eq(session_frame(&g->s, &g->env, &b), 0);
    bytes[b.len] = 0;
    return b;
}

static bool starts_with(const struct buf *b, const char *p)
{
    return b->len >= strlen(p) && memcmp(b->data, p, strlen(p)) == 0;
}

/* tty_restore() or tty_suspend() must give exactly `want`. */
static void restore_is(struct tgame *g, const char *want, bool suspend)
{
    unsigned char r[TTY_RESTORE_MAX + 1];
    struct buf b = buf_over(r, TTY_RESTORE_MAX);
    cr_assert_eq(suspend ? tty_suspend(&g->s, &b) : tty_restore(&g->s, &b),
                 0);
    r[b.len] = 0;
    cr_assert_eq(b.len, strlen(want), "%s: %zu bytes, expected %zu",
                 suspend ? "suspend" : "restore", b.len, strlen(want));
    cr_assert_eq(memcmp(r, want, b.len), 0, "%s bytes differ",
                 suspend ? "suspend" : "restore");
}

Test(tty, entering_and_leaving_a_16_colour_terminal)
{
    struct tgame g;
    struct tty_env e = {"linux", NULL, NULL, NULL, "C.UTF-8"};
    game_open(&g, &e);
    restore_is(&g, SYNC_OFF, false); /* nothing entered yet */
    struct buf b = frame(&g);
    cr_assert(starts_with(&b, ENTER "\x1b[?2026h"),
              "the first frame starts with the alternate screen, a hidden "
              "cursor and a clear, then the frame in synchronized output");
    cr_assert_null(strstr((char *)bytes, KITTY_QUERY),
                   "no kitty query below 256 colours");
    restore_is(&g, SYNC_OFF LEAVE, false);
    game_close(&g);
}

Test(tty, kitty_flags_are_pushed_on_the_game_screen_and_popped_first)
{
    struct tgame g;
    struct tty_env e = {"xterm-kitty", "truecolor", NULL, NULL, "C.UTF-8"};
    game_open(&g, &e);
    struct buf b = frame(&g);
    cr_assert(starts_with(&b, ENTER KITTY_QUERY "\x1b[?2026h"),
              "enter, then ask for the kitty keyboard protocol");
    restore_is(&g, SYNC_OFF LEAVE, false); /* not pushed: nothing to pop */

    /* the terminal answers the query: flags 0 in force */
    cr_assert_eq(session_input(&g.s, &g.w, (const unsigned char *)"\x1b[?0u",
                               5, 1.0), 0);
    b = frame(&g);
    cr_assert(starts_with(&b, KITTY_PUSH), "the push goes out next");
    restore_is(&g, SYNC_OFF KITTY_POP LEAVE, false);

    /* Ctrl-Z: the session says so; then the terminal is given back */
    int r = session_input(&g.s, &g.w, (const unsigned char *)"\x1a", 1, 2.0);
    cr_assert(r & SESSION_SUSPEND, "Ctrl-Z is reported (%d)", r);
    cr_assert_not(r & SESSION_QUIT);
    restore_is(&g, SYNC_OFF KITTY_POP LEAVE, true);
    session_resume(&g.s);
    b = frame(&g);
    /* kitty keeps a stack of flags per screen: the push must come after
     * the switch to the alternate screen, where the pop happens */
    cr_assert(starts_with(&b, ENTER KITTY_PUSH "\x1b[?2026h"),
              "fg: enter again, push again, redraw whole");
    cr_assert_gt(b.len, 80 * 20, "the whole frame is redrawn");
    restore_is(&g, SYNC_OFF KITTY_POP LEAVE, false);
    game_close(&g);
}

Test(tty, ctrl_z_suspends_as_a_byte_or_a_kitty_key)
{
    struct tgame g;
    struct tty_env e = {"xterm", NULL, NULL, NULL, "C"};
    game_open(&g, &e);
    frame(&g);
    int r = session_input(&g.s, &g.w, (const unsigned char *)"\x1a", 1, 1.0);
    cr_assert(r & SESSION_SUSPEND, "Ctrl-Z as a byte (%d)", r);
    /* the kitty protocol's Ctrl-Z, CSI 122;5u */
    r = session_input(&g.s, &g.w, (const unsigned char *)"\x1b[122;5u", 8,
                      1.0);
    cr_assert(r & SESSION_SUSPEND, "kitty Ctrl-Z (%d)", r);
    r = session_input(&g.s, &g.w, (const unsigned char *)"z\x1b[122u", 7,
                      1.0);
    cr_assert_not(r & SESSION_SUSPEND, "a plain z does not (%d)", r);
    game_close(&g);
}

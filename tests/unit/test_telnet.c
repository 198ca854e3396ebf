/*
 * test_telnet.c - the telnet state machine: every negotiation path, real
 * clients' transcripts, NAWS and TTYPE, Enter handling, splits at every byte
 * boundary, limits, and millions of random bytes.
 *
 * The inetutils transcript below was captured from inetutils-telnet 2.4
 * (Debian 12) connecting to a test server with an explicit port, with
 * TERM=xterm-256color in a 100x30 tmux window, then resized to 90x25.
 */
#include <criterion/criterion.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "../lib/rng.h"
#include "keys.h"
#include "telnet.h"

/* Short names for building byte strings. */
enum {
    IAC = TELNET_IAC, DONT = TELNET_DONT, DO = TELNET_DO,
    WONT = TELNET_WONT, WILL = TELNET_WILL, SB = TELNET_SB, SE = TELNET_SE,
    ECHO = TELNET_OPT_ECHO, SGA = TELNET_OPT_SGA, NAWS = TELNET_OPT_NAWS,
    TTYPE = TELNET_OPT_TTYPE, LINEMODE = TELNET_OPT_LINEMODE,
    IS = TELNET_TTYPE_IS, SEND = TELNET_TTYPE_SEND
};

#define BUFSZ 4096

/* A telnet with its output buffers; output accumulates until rig_clear(). */
struct rig {
    struct telnet t;
    unsigned char dmem[BUFSZ], rmem[BUFSZ];
    struct buf data, reply;
    unsigned events; /* OR of the events of every feed since rig_clear() */
};

static void rig_clear(struct rig *r)
{
    r->data.len = 0;
    r->reply.len = 0;
    r->events = 0;
}

static void rig_init(struct rig *r, bool start)
{
    unsigned char m[TELNET_START_LEN];
    struct buf b = buf_over(m, sizeof m);

    telnet_init(&r->t);
    r->data = buf_over(r->dmem, sizeof r->dmem);
    r->reply = buf_over(r->rmem, sizeof r->rmem);
    rig_clear(r);
    if (start)
        cr_assert_eq(telnet_start(&r->t, &b), 0);
}

/* Feed n bytes, checking the bounds the header promises. */
static void feed(struct rig *r, const void *in, size_t n)
{
    unsigned ev = 0;
    size_t d0 = r->data.len, r0 = r->reply.len;

    cr_assert_eq(telnet_feed(&r->t, in, n, &r->data, &r->reply, &ev), 0);
    cr_assert_leq(r->data.len - d0, n, "data longer than input");
    cr_assert_leq(r->reply.len - r0, TELNET_REPLY_MAX(n), "reply too long");
    r->events |= ev;
}

#define FEED(r, ...)                                                     \
    do {                                                                 \
        static const unsigned char in_[] = {__VA_ARGS__};                \
        feed((r), in_, sizeof in_);                                      \
    } while (0)

static void hex(char *s, size_t cap, const unsigned char *p, size_t n)
{
    size_t i, used = 0;

    s[0] = '\0';
    for (i = 0; i < n && used + 5 < cap; i++)
        used += (size_t)snprintf(s + used, cap - used, "%s%u", i ? " " : "",
                                 p[i]);
}

static void expect(const struct buf *b, const void *want, size_t n,
                   const char *what)
{
    char got_s[1024], want_s[1024];

    hex(got_s, sizeof got_s, b->data, b->len);
    hex(want_s, sizeof want_s, want, n);
    cr_assert(b->len == n && memcmp(b->data, want, n) == 0,
              "%s: got [%s], want [%s]", what, got_s, want_s);
}

#define EXPECT(b, ...)                                                   \
    do {                                                                 \
        static const unsigned char e_[] = {__VA_ARGS__};                 \
        expect((b), e_, sizeof e_, #b);                                  \
    } while (0)

#define EXPECT_STR(b, s) expect((b), (s), sizeof(s) - 1, #b)

/* ---- telnet_start ------------------------------------------------------- */

Test(telnet, start_sends_the_four_offers)
{
    unsigned char m[64];
    struct buf b = buf_over(m, sizeof m);
    struct telnet t;

    telnet_init(&t);
    cr_assert_eq(telnet_start(&t, &b), 0);
    EXPECT(&b, IAC, WILL, ECHO, IAC, WILL, SGA, IAC, DO, NAWS, IAC, DO, TTYPE);
    cr_assert_eq(b.len, TELNET_START_LEN);
    cr_assert_not(telnet_negotiated(&t));
    cr_assert_not(telnet_char_mode(&t), "pending offers are not yet on");
    cr_assert_eq(telnet_width(&t), TELNET_DEFAULT_WIDTH);
    cr_assert_eq(telnet_height(&t), TELNET_DEFAULT_HEIGHT);
    cr_assert_str_eq(telnet_ttype(&t), "");
}

Test(telnet, start_without_room_writes_nothing)
{
    unsigned char m[TELNET_START_LEN - 1];
    struct buf b = buf_over(m, sizeof m);
    struct rig r;

    rig_init(&r, false);
    cr_assert_eq(telnet_start(&r.t, &b), -1);
    cr_assert_eq(b.len, 0);
    /* Nothing was marked pending: DO ECHO is a new request, answered. */
    FEED(&r, IAC, DO, ECHO);
    EXPECT(&r.reply, IAC, WILL, ECHO);
}

/* ---- negotiation scripts -------------------------------------------------- */

/* The client sends IAC verb opt; we must answer IAC answer opt (answer 0:
 * silence), followed by TTYPE SEND if ttype_send. */
struct step {
    unsigned char verb, opt, answer;
    bool ttype_send;
};

static void run_script(const char *name, bool start, unsigned char opt,
                       const struct step *s, size_t n)
{
    struct rig r;
    size_t i;

    rig_init(&r, start);
    for (i = 0; i < n; i++) {
        unsigned char o = s[i].opt ? s[i].opt : opt;
        unsigned char in[3] = {IAC, s[i].verb, o};
        unsigned char want[3 + TELNET_TTYPE_SEND_LEN];
        size_t wn = 0;
        char what[128];

        if (s[i].answer) {
            want[wn++] = IAC;
            want[wn++] = s[i].answer;
            want[wn++] = o;
        }
        if (s[i].ttype_send) {
            const unsigned char ts[] = {IAC, SB, TTYPE, SEND, IAC, SE};
            memcpy(want + wn, ts, sizeof ts);
            wn += sizeof ts;
        }
        rig_clear(&r);
        feed(&r, in, sizeof in);
        snprintf(what, sizeof what, "%s (option %u), step %zu", name, o, i);
        expect(&r.reply, want, wn, what);
        cr_assert_eq(r.data.len, 0);
        cr_assert(telnet_negotiated(&r.t));
    }
}

#define RUN(name, start, opt, ...)                                       \
    do {                                                                 \
        static const struct step s_[] = {__VA_ARGS__};                   \
        run_script((name), (start), (opt), s_, sizeof s_ / sizeof s_[0]); \
    } while (0)

Test(telnet, our_echo)
{
    RUN("DO ECHO confirms, DONT turns off, DO turns on", true, ECHO,
        {DO, 0, 0, 0}, {DO, 0, 0, 0}, {DONT, 0, WONT, 0}, {DONT, 0, 0, 0},
        {DO, 0, WILL, 0}, {DO, 0, 0, 0});
    RUN("DONT ECHO refuses our offer", true, ECHO,
        {DONT, 0, 0, 0}, {DONT, 0, 0, 0}, {DO, 0, WILL, 0}, {DO, 0, 0, 0});
    RUN("client's ECHO is refused once", true, ECHO,
        {WILL, 0, DONT, 0}, {WILL, 0, 0, 0}, {WONT, 0, 0, 0},
        {WILL, 0, 0, 0}, {WONT, 0, 0, 0});
}

Test(telnet, our_sga)
{
    RUN("DO SGA confirms", true, SGA,
        {DO, 0, 0, 0}, {DO, 0, 0, 0}, {DONT, 0, WONT, 0}, {DO, 0, WILL, 0});
    RUN("DONT SGA refuses our offer", true, SGA,
        {DONT, 0, 0, 0}, {DONT, 0, 0, 0});
}

Test(telnet, client_sga_accepted_once)
{
    RUN("WILL SGA gets DO SGA once", true, SGA,
        {WILL, 0, DO, 0}, {WILL, 0, 0, 0}, {WONT, 0, DONT, 0},
        {WONT, 0, 0, 0}, {WILL, 0, DO, 0});
    RUN("WONT SGA while off", true, SGA, {WONT, 0, 0, 0});
}

Test(telnet, client_naws)
{
    RUN("WILL NAWS confirms our DO", true, NAWS,
        {WILL, 0, 0, 0}, {WILL, 0, 0, 0}, {WONT, 0, DONT, 0},
        {WONT, 0, 0, 0}, {WILL, 0, DO, 0}, {WILL, 0, 0, 0});
    RUN("WONT NAWS refuses our DO", true, NAWS,
        {WONT, 0, 0, 0}, {WONT, 0, 0, 0}, {WILL, 0, DO, 0});
    RUN("DO NAWS (us sending sizes) is refused once", true, NAWS,
        {DO, 0, WONT, 0}, {DO, 0, 0, 0}, {DONT, 0, 0, 0}, {DO, 0, 0, 0});
}

Test(telnet, client_ttype)
{
    RUN("WILL TTYPE confirms, SEND once", true, TTYPE,
        {WILL, 0, 0, true}, {WILL, 0, 0, 0}, {WONT, 0, DONT, 0},
        {WILL, 0, DO, 0}, {WONT, 0, DONT, 0}, {WILL, 0, DO, 0});
    RUN("WONT TTYPE refuses, a later WILL is accepted and asked", true, TTYPE,
        {WONT, 0, 0, 0}, {WILL, 0, DO, true}, {WILL, 0, 0, 0});
    RUN("DO TTYPE (us sending a type) is refused once", true, TTYPE,
        {DO, 0, WONT, 0}, {DO, 0, 0, 0}, {DONT, 0, 0, 0});
}

Test(telnet, foreign_options_refused_once)
{
    static const unsigned char opts[] = {
        TELNET_OPT_BINARY, 2, TELNET_OPT_STATUS, TELNET_OPT_TM,
        TELNET_OPT_EOR, TELNET_OPT_TSPEED, TELNET_OPT_LFLOW, LINEMODE,
        TELNET_OPT_XDISPLOC, TELNET_OPT_OLD_ENVIRON, TELNET_OPT_NEW_ENVIRON,
        TELNET_OPT_CHARSET, 200, 255};
    size_t i;

    for (i = 0; i < sizeof opts; i++) {
        RUN("WILL x / DO x refused once", true, opts[i],
            {WILL, 0, DONT, 0}, {WILL, 0, 0, 0}, {WONT, 0, 0, 0},
            {DO, 0, WONT, 0}, {DO, 0, 0, 0}, {DONT, 0, 0, 0});
        RUN("WONT x / DONT x while off: silence", false, opts[i],
            {WONT, 0, 0, 0}, {DONT, 0, 0, 0});
    }
}

Test(telnet, refusals_are_counted)
{
    struct rig r;

    rig_init(&r, true);
    FEED(&r, IAC, WILL, LINEMODE, IAC, WILL, LINEMODE, IAC, DO, LINEMODE,
         IAC, DO, 99, IAC, DO, 99, IAC, WONT, 98, IAC, DO, ECHO);
    EXPECT(&r.reply, IAC, DONT, LINEMODE, IAC, WONT, LINEMODE, IAC, WONT, 99);
    cr_assert_eq(r.t.stats.refused, 5);
}

Test(telnet, client_negotiates_before_start)
{
    RUN("a client that asks first (no telnet_start)", false, 0,
        {DO, ECHO, WILL, 0}, {DO, SGA, WILL, 0}, {WILL, SGA, DO, 0},
        {WILL, NAWS, DO, 0}, {WILL, TTYPE, DO, true}, {DO, ECHO, 0, 0},
        {WILL, TTYPE, 0, 0});
}

Test(telnet, option_states)
{
    struct rig r;

    rig_init(&r, true);
    cr_assert_not(telnet_us_on(&r.t, ECHO));
    FEED(&r, IAC, DO, ECHO, IAC, DO, SGA, IAC, WILL, NAWS, IAC, WILL, LINEMODE);
    cr_assert(telnet_us_on(&r.t, ECHO));
    cr_assert(telnet_us_on(&r.t, SGA));
    cr_assert(telnet_him_on(&r.t, NAWS));
    cr_assert_not(telnet_him_on(&r.t, TTYPE), "still pending");
    cr_assert_not(telnet_him_on(&r.t, LINEMODE));
    cr_assert(telnet_char_mode(&r.t));
    FEED(&r, IAC, DONT, ECHO);
    cr_assert_not(telnet_char_mode(&r.t));
}

Test(telnet, reply_bound_is_tight)
{
    struct rig r;

    rig_init(&r, false);
    FEED(&r, IAC, WILL);
    cr_assert_eq(r.reply.len, 0);
    FEED(&r, TTYPE); /* one byte completes DO TTYPE + TTYPE SEND */
    cr_assert_eq(r.reply.len, 3 + TELNET_TTYPE_SEND_LEN);
    cr_assert_eq(r.reply.len, TELNET_REPLY_MAX(1));
}

/* ---- real clients ------------------------------------------------------- */

Test(telnet, inetutils_session)
{
    static const unsigned char answer[] = {
        IAC, DO, ECHO, IAC, DO, SGA, IAC, WILL, NAWS,
        IAC, SB, NAWS, 0, 100, 0, 30, IAC, SE, IAC, WILL, TTYPE};
    static const unsigned char is[] = {
        IAC, SB, TTYPE, IS, 'X', 'T', 'E', 'R', 'M', '-', '2', '5', '6',
        'C', 'O', 'L', 'O', 'R', IAC, SE};
    /* w, Enter, Up, Ctrl-C, resize to 90x25, q */
    static const unsigned char keys[] = {
        'w', '\r', 0, 0x1b, '[', 'A', 0x03,
        IAC, SB, NAWS, 0, 90, 0, 25, IAC, SE, 'q'};
    struct rig r;

    rig_init(&r, true);
    feed(&r, answer, sizeof answer);
    EXPECT(&r.reply, IAC, SB, TTYPE, SEND, IAC, SE);
    cr_assert_eq(r.data.len, 0);
    cr_assert_eq(r.events, TELNET_EV_RESIZE | TELNET_EV_NAWS);
    cr_assert_eq(telnet_width(&r.t), 100);
    cr_assert_eq(telnet_height(&r.t), 30);
    cr_assert(telnet_char_mode(&r.t));
    cr_assert(telnet_negotiated(&r.t));

    /* RFC 1091 cycling: asked again after the name, inetutils repeats it
     * (its terminfo entry has one name): that ends the cycle. */
    rig_clear(&r);
    feed(&r, is, sizeof is);
    EXPECT(&r.reply, IAC, SB, TTYPE, SEND, IAC, SE);
    cr_assert_eq(r.events, TELNET_EV_TTYPE);
    cr_assert_str_eq(telnet_ttype(&r.t), "XTERM-256COLOR");
    cr_assert_not(telnet_ttype_done(&r.t));
    rig_clear(&r);
    feed(&r, is, sizeof is);
    cr_assert_eq(r.reply.len, 0);
    cr_assert_eq(r.events, TELNET_EV_TTYPE_DONE);
    cr_assert(telnet_ttype_done(&r.t));
    const char (*names)[TELNET_TTYPE_MAX + 1];
    cr_assert_eq(telnet_ttypes(&r.t, &names), 1);

    rig_clear(&r);
    feed(&r, keys, sizeof keys);
    EXPECT_STR(&r.data, "w\n\x1b[A\x03q");
    cr_assert_eq(r.reply.len, 0);
    cr_assert_eq(r.events, TELNET_EV_RESIZE | TELNET_EV_NAWS);
    cr_assert_eq(telnet_width(&r.t), 90);
    cr_assert_eq(telnet_height(&r.t), 25);
    cr_assert_eq(r.t.stats.refused + r.t.stats.sb_invalid +
                     r.t.stats.sb_oversize + r.t.stats.dropped, 0);
}

Test(telnet, inetutils_keys_through_the_decoder)
{
    static const unsigned char in[] = {
        'w', '\r', 0, 0x1b, '[', 'A', 0x03};
    static const unsigned char want[] = {
        KEYS_CHAR, KEYS_ENTER, KEYS_UP, KEYS_CTRL};
    struct keys_event got[8];
    struct keys k;
    struct rig r;
    size_t n;

    rig_init(&r, true);
    feed(&r, in, sizeof in);
    keys_init(&k);
    n = keys_decode(&k, r.data.data, r.data.len, got, 8, NULL);
    cr_assert_eq(n, 4, "w, one Enter for CR NUL, Up, Ctrl-C");
    for (size_t i = 0; i < n; i++)
        cr_assert_eq(got[i].key, want[i], "key %zu", i);
    cr_assert_eq(got[0].ch, 'w');
    cr_assert_eq(got[3].ch, 'c');
}

Test(telnet, putty_like_session)
{
    /* PuTTY offers these itself on connect, crossing our offers. */
    struct rig r;

    rig_init(&r, true);
    FEED(&r, IAC, WILL, NAWS, IAC, WILL, TTYPE, IAC, DO, ECHO,
         IAC, WILL, SGA, IAC, DO, SGA);
    EXPECT(&r.reply, IAC, SB, TTYPE, SEND, IAC, SE, IAC, DO, SGA);
    cr_assert(telnet_char_mode(&r.t));
    cr_assert(telnet_him_on(&r.t, SGA));
    /* PuTTY sends its configured terminal type upper-cased (telnet.c:
     * "XTERM" by default), the same one every time it is asked. */
    rig_clear(&r);
    FEED(&r, IAC, SB, NAWS, 0, 132, 0, 43, IAC, SE,
         IAC, SB, TTYPE, IS, 'X', 'T', 'E', 'R', 'M', IAC, SE);
    EXPECT(&r.reply, IAC, SB, TTYPE, SEND, IAC, SE);
    cr_assert_eq(r.events, TELNET_EV_RESIZE | TELNET_EV_NAWS | TELNET_EV_TTYPE);
    cr_assert_eq(telnet_width(&r.t), 132);
    cr_assert_eq(telnet_height(&r.t), 43);
    cr_assert_str_eq(telnet_ttype(&r.t), "XTERM");
    rig_clear(&r);
    FEED(&r, IAC, SB, TTYPE, IS, 'X', 'T', 'E', 'R', 'M', IAC, SE);
    cr_assert_eq(r.reply.len, 0);
    cr_assert_eq(r.events, TELNET_EV_TTYPE_DONE);
    /* Enter is CR LF; special commands AYT and IP from its menu. */
    rig_clear(&r);
    FEED(&r, 'd', '\r', '\n', IAC, TELNET_AYT, IAC, TELNET_IP);
    EXPECT_STR(&r.data, "d\n\x03");
    cr_assert_eq(r.reply.len, 0, "AYT is not answered");
}

Test(telnet, windows_telnet_like_session)
{
    struct rig r;

    rig_init(&r, true);
    FEED(&r, IAC, DO, ECHO, IAC, DO, SGA, IAC, WILL, NAWS, IAC, WILL, TTYPE,
         IAC, SB, NAWS, 0, 120, 0, 30, IAC, SE);
    EXPECT(&r.reply, IAC, SB, TTYPE, SEND, IAC, SE);
    /* ANSI: never asked again (Windows telnet locks up on a second ask) */
    rig_clear(&r);
    FEED(&r, IAC, SB, TTYPE, IS, 'A', 'N', 'S', 'I', IAC, SE, 's', '\r', '\n');
    cr_assert_str_eq(telnet_ttype(&r.t), "ANSI");
    cr_assert_eq(r.reply.len, 0, "ANSI was asked again");
    cr_assert_eq(r.events, TELNET_EV_TTYPE | TELNET_EV_TTYPE_DONE);
    EXPECT_STR(&r.data, "s\n");
    cr_assert_eq(r.reply.len, 0, "no second SEND to cycle through types");
    cr_assert_eq(telnet_width(&r.t), 120);
    cr_assert_eq(telnet_height(&r.t), 30);
}

Test(telnet, netcat_client)
{
    struct rig r;

    rig_init(&r, true);
    feed(&r, "w\n", 2);
    feed(&r, "dd\n", 3);
    EXPECT_STR(&r.data, "w\ndd\n");
    cr_assert_eq(r.reply.len, 0);
    cr_assert_eq(r.events, 0);
    cr_assert_not(telnet_negotiated(&r.t));
    cr_assert_not(telnet_char_mode(&r.t));
    cr_assert_eq(telnet_width(&r.t), 80);
    cr_assert_eq(telnet_height(&r.t), 24);
}

/* ---- NAWS --------------------------------------------------------------- */

Test(telnet, naws_parsed_and_event_only_on_change)
{
    struct rig r;

    rig_init(&r, true);
    FEED(&r, IAC, SB, NAWS, 0, 200, 0, 60, IAC, SE);
    cr_assert_eq(r.events, TELNET_EV_RESIZE | TELNET_EV_NAWS);
    cr_assert_eq(telnet_width(&r.t), 200);
    cr_assert_eq(telnet_height(&r.t), 60);
    rig_clear(&r);
    FEED(&r, IAC, SB, NAWS, 0, 200, 0, 60, IAC, SE);
    cr_assert_eq(r.events, TELNET_EV_NAWS, "same size: a report, no resize");
    FEED(&r, IAC, SB, NAWS, 1, 0, 0, 60, IAC, SE);
    cr_assert_eq(r.events, TELNET_EV_RESIZE | TELNET_EV_NAWS);
    cr_assert_eq(telnet_width(&r.t), 256);
}

Test(telnet, naws_doubled_iac)
{
    struct rig r;

    rig_init(&r, true);
    FEED(&r, IAC, SB, NAWS, 0, IAC, IAC, 0, 50, IAC, SE);
    cr_assert_eq(telnet_width(&r.t), 255);
    cr_assert_eq(telnet_height(&r.t), 50);
    FEED(&r, IAC, SB, NAWS, 1, IAC, IAC, 0, IAC, IAC, IAC, SE);
    cr_assert_eq(telnet_width(&r.t), 511);
    cr_assert_eq(telnet_height(&r.t), 255);
    FEED(&r, IAC, SB, NAWS, IAC, IAC, IAC, IAC, IAC, IAC, IAC, IAC, IAC, SE);
    cr_assert_eq(telnet_width(&r.t), TELNET_SIZE_MAX, "65535 is clamped");
    cr_assert_eq(telnet_height(&r.t), TELNET_SIZE_MAX);
    cr_assert_eq(r.t.stats.sb_invalid, 0);
}

Test(telnet, naws_zero_means_unknown)
{
    struct rig r;

    rig_init(&r, true);
    FEED(&r, IAC, SB, NAWS, 0, 0, 0, 0, IAC, SE);
    cr_assert_eq(r.events, TELNET_EV_NAWS, "0x0: a report of an unknown size");
    cr_assert_eq(telnet_width(&r.t), 80);
    cr_assert_eq(telnet_height(&r.t), 24);
    FEED(&r, IAC, SB, NAWS, 0, 0, 0, 50, IAC, SE);
    cr_assert_eq(telnet_width(&r.t), 80, "width 0 keeps the previous");
    cr_assert_eq(telnet_height(&r.t), 50);
    FEED(&r, IAC, SB, NAWS, 0, 100, 0, 0, IAC, SE);
    cr_assert_eq(telnet_width(&r.t), 100);
    cr_assert_eq(telnet_height(&r.t), 50, "height 0 keeps the previous");
}

Test(telnet, naws_wrong_length_ignored)
{
    struct rig r;

    rig_init(&r, true);
    FEED(&r, IAC, SB, NAWS, 0, 90, 0, IAC, SE,
         IAC, SB, NAWS, 0, 90, 0, 30, 1, IAC, SE,
         IAC, SB, NAWS, IAC, SE);
    cr_assert_eq(telnet_width(&r.t), 80);
    cr_assert_eq(telnet_height(&r.t), 24);
    cr_assert_eq(r.t.stats.sb_invalid, 3);
    cr_assert_eq(r.events, 0);
}

/* ---- TTYPE -------------------------------------------------------------- */

/* Feed TTYPE IS name. */
static void ttype_is(struct rig *r, const char *name)
{
    unsigned char in[128];
    size_t n = 0, k = strlen(name);
    in[n++] = IAC; in[n++] = SB; in[n++] = TTYPE; in[n++] = IS;
    memcpy(in + n, name, k);
    n += k;
    in[n++] = IAC; in[n++] = SE;
    feed(r, in, n);
}

/* A rig whose client agreed to TTYPE and was asked once. */
static void ttype_rig(struct rig *r)
{
    rig_init(r, true);
    FEED(r, IAC, WILL, TTYPE);
    EXPECT(&r->reply, IAC, SB, TTYPE, SEND, IAC, SE);
    rig_clear(r);
}

Test(telnet, ttype_limits)
{
    char name[TELNET_TTYPE_MAX + 2];
    struct rig r;

    /* exactly TELNET_TTYPE_MAX characters: kept */
    ttype_rig(&r);
    memset(name, 'V', TELNET_TTYPE_MAX);
    name[TELNET_TTYPE_MAX] = 0;
    ttype_is(&r, name);
    cr_assert_eq(strlen(telnet_ttype(&r.t)), TELNET_TTYPE_MAX);
    cr_assert_eq(r.events, TELNET_EV_TTYPE);

    /* one more: rejected, nothing kept, not asked again */
    ttype_rig(&r);
    memset(name, 'V', TELNET_TTYPE_MAX + 1);
    name[TELNET_TTYPE_MAX + 1] = 0;
    ttype_is(&r, name);
    cr_assert_str_eq(telnet_ttype(&r.t), "");
    cr_assert_eq(r.t.stats.sb_invalid, 1);
    cr_assert_eq(r.reply.len, 0);

    /* a space is allowed (MTTS), a control is not */
    ttype_rig(&r);
    ttype_is(&r, "MTTS 137");
    cr_assert_str_eq(telnet_ttype(&r.t), "MTTS 137");
    ttype_rig(&r);
    ttype_is(&r, "XT\x01RM");
    cr_assert_str_eq(telnet_ttype(&r.t), "");
    cr_assert_eq(r.t.stats.sb_invalid, 1);

    /* an answer nobody asked for is ignored */
    rig_init(&r, true);
    ttype_is(&r, "XTERM");
    cr_assert_str_eq(telnet_ttype(&r.t), "");
    cr_assert_eq(r.events, 0);
}

/* RFC 1091 cycling, replayed for each client of docs/telnet.md's table:
 * after each new name the server asks again; a repeat, ANSI or the fourth
 * name ends the cycle, and no client is asked more than four times. */
static void cycle(const char *const *answers, int n, int want_names,
                  int want_asks)
{
    struct rig r;
    ttype_rig(&r);
    int asks = 1;
    for (int i = 0; i < n && !telnet_ttype_done(&r.t); i++) {
        rig_clear(&r);
        ttype_is(&r, answers[i]);
        if (r.reply.len > 0) {
            EXPECT(&r.reply, IAC, SB, TTYPE, SEND, IAC, SE);
            asks++;
        }
    }
    cr_assert(telnet_ttype_done(&r.t), "cycle did not end (%s)", answers[0]);
    const char (*names)[TELNET_TTYPE_MAX + 1];
    cr_assert_eq(telnet_ttypes(&r.t, &names), want_names, "%s", answers[0]);
    for (int i = 0; i < want_names; i++)
        cr_assert_str_eq(names[i], answers[i]);
    cr_assert_eq(asks, want_asks, "%s: %d asks", answers[0], asks);
    cr_assert_leq(asks, TELNET_TTYPES_MAX);
}

Test(telnet, ttype_cycles_of_known_clients)
{
    /* inetutils and BSD/macOS telnet: $TERM upper-cased, repeated */
    const char *const inetutils[] = {"XTERM-256COLOR", "XTERM-256COLOR"};
    cycle(inetutils, 2, 1, 2);
    /* PuTTY: its terminal-type setting upper-cased, repeated */
    const char *const putty[] = {"XTERM", "XTERM"};
    cycle(putty, 2, 1, 2);
    /* Windows telnet: ANSI, asked once */
    const char *const windows[] = {"ANSI"};
    cycle(windows, 1, 1, 1);
    /* TinTin++ (MTTS): its name, the terminal, MTTS bits, then the last
     * again */
    const char *const tintin[] = {"TINTIN++", "XTERM-256COLOR", "MTTS 2825",
                                  "MTTS 2825"};
    cycle(tintin, 4, 3, 4);
    /* Mudlet, modelled on the MTTS standard it implements */
    const char *const mudlet[] = {"MUDLET", "ANSI-TRUECOLOR", "MTTS 2829",
                                  "MTTS 2829"};
    cycle(mudlet, 4, 3, 4);
    /* a client that starts over instead of repeating the last */
    const char *const wraps[] = {"A1", "B2", "A1"};
    cycle(wraps, 3, 2, 3);
    /* four names, a fifth never asked for */
    const char *const many[] = {"N1", "N2", "N3", "N4", "N5"};
    cycle(many, 5, 4, 4);
}

Test(telnet, ttype_refused_ends_the_cycle)
{
    struct rig r;
    rig_init(&r, true);
    FEED(&r, IAC, WONT, TTYPE);
    cr_assert_eq(r.events, TELNET_EV_TTYPE_DONE);
    cr_assert(telnet_ttype_done(&r.t));
}

Test(telnet, oversized_sb_discarded_and_parsing_resumes)
{
    unsigned char in[512];
    size_t n = 0, i;
    struct rig r;

    rig_init(&r, true);
    in[n++] = 'a';
    in[n++] = IAC; in[n++] = SB; in[n++] = NAWS;
    for (i = 0; i < 200; i++) {
        in[n++] = (unsigned char)i;
        if (i % 7 == 0) { /* doubled IACs inside count as one byte each */
            in[n++] = IAC;
            in[n++] = IAC;
        }
    }
    in[n++] = IAC; in[n++] = SE;
    in[n++] = 'b';
    in[n++] = IAC; in[n++] = DO; in[n++] = LINEMODE;
    feed(&r, in, n);
    EXPECT_STR(&r.data, "ab");
    EXPECT(&r.reply, IAC, WONT, LINEMODE);
    cr_assert_eq(r.t.stats.sb_oversize, 1);
    cr_assert_eq(telnet_width(&r.t), 80);
    cr_assert_eq(r.events, 0);
    FEED(&r, IAC, SB, NAWS, 0, 81, 0, 25, IAC, SE);
    cr_assert_eq(telnet_width(&r.t), 81, "a later NAWS still works");
}

Test(telnet, sb_exactly_at_the_limit_is_not_oversize)
{
    unsigned char in[TELNET_SB_MAX + 8];
    size_t n = 0, i;
    struct rig r;

    rig_init(&r, true);
    in[n++] = IAC; in[n++] = SB;
    for (i = 0; i < TELNET_SB_MAX; i++)
        in[n++] = 99; /* an option we do not know, and its data */
    in[n++] = IAC; in[n++] = SE;
    feed(&r, in, n);
    cr_assert_eq(r.t.stats.sb_oversize, 0);
    cr_assert_eq(r.t.stats.sb_invalid, 1);
    in[n - 2] = 99; /* one byte more */
    in[n - 1] = IAC;
    in[n++] = SE;
    feed(&r, in, n);
    cr_assert_eq(r.t.stats.sb_oversize, 1);
}

Test(telnet, iac_iac_is_one_ff)
{
    struct rig r;

    rig_init(&r, true);
    FEED(&r, 'a', IAC, IAC, 'b', IAC, IAC, IAC, IAC);
    EXPECT(&r.data, 'a', 0xff, 'b', 0xff, 0xff);
    rig_clear(&r);
    FEED(&r, IAC);
    cr_assert_eq(r.data.len, 0);
    FEED(&r, IAC);
    EXPECT(&r.data, 0xff);
    cr_assert_not(telnet_negotiated(&r.t), "IAC IAC is data, not a command");
}

Test(telnet, one_byte_commands_are_ignored)
{
    static const unsigned char cmds[] = {
        TELNET_NOP, TELNET_DM, TELNET_BRK, TELNET_AO, TELNET_AYT, TELNET_EC,
        TELNET_EL, TELNET_GA, TELNET_SE, 0, 1, 17, 200, 239};
    size_t i;

    for (i = 0; i < sizeof cmds; i++) {
        unsigned char in[] = {'x', IAC, cmds[i], 'y'};
        struct rig r;

        rig_init(&r, true);
        feed(&r, in, sizeof in);
        EXPECT_STR(&r.data, "xy");
        cr_assert_eq(r.reply.len, 0, "command %u", cmds[i]);
        cr_assert(telnet_negotiated(&r.t));
    }
}

Test(telnet, interrupt_process_is_ctrl_c)
{
    struct rig r;

    rig_init(&r, true);
    FEED(&r, 'x', IAC, TELNET_IP, 'y');
    EXPECT(&r.data, 'x', 0x03, 'y');
}

Test(telnet, iac_command_inside_sb_ends_it)
{
    struct rig r;

    rig_init(&r, true);
    FEED(&r, IAC, SB, NAWS, 0, 90, IAC, TELNET_NOP, 'z');
    EXPECT_STR(&r.data, "z");
    cr_assert_eq(telnet_width(&r.t), 80, "the cut SB is discarded");
    cr_assert_eq(r.t.stats.sb_invalid, 1);

    rig_clear(&r);
    FEED(&r, IAC, SB, NAWS, 0, IAC, WILL, LINEMODE);
    EXPECT(&r.reply, IAC, DONT, LINEMODE);

    rig_clear(&r);
    FEED(&r, IAC, SB, NAWS, 0, IAC, SB, NAWS, 0, 90, 0, 30, IAC, SE, 'k');
    cr_assert_eq(telnet_width(&r.t), 90, "a new SB starts cleanly");
    cr_assert_eq(telnet_height(&r.t), 30);
    EXPECT_STR(&r.data, "k");
    cr_assert_eq(r.t.stats.sb_invalid, 3);
}

/* ---- Enter ---------------------------------------------------------------- */

struct crcase {
    const char *in;
    size_t in_len;
    const char *out;
    size_t out_len;
};

#define CR_CASE(a, b) {a, sizeof(a) - 1, b, sizeof(b) - 1}

static const struct crcase cr_cases[] = {
    CR_CASE("a\r\0b", "a\nb"),
    CR_CASE("a\r\nb", "a\nb"),
    CR_CASE("a\nb", "a\nb"),
    CR_CASE("a\rb", "a\nb"),
    CR_CASE("\r", "\n"),
    CR_CASE("\r\r", "\n\n"),
    CR_CASE("\r\n\r\n", "\n\n"),
    CR_CASE("\r\0\r\0", "\n\n"),
    CR_CASE("\n\n", "\n\n"),
    CR_CASE("\n\r", "\n\n"),
    CR_CASE("\r\n\n", "\n\n"),
    CR_CASE("\r\0\n", "\n\n"),
    CR_CASE("\r\n\0", "\n\0"),
    CR_CASE("\0", "\0"),
    CR_CASE("\r\xff\xff\n", "\n\xff\n"),
    CR_CASE("\r\xff\xf1\n", "\n"),   /* IAC NOP between CR and LF */
    CR_CASE("\r\xff\xf4\n", "\n\x03\n"), /* IAC IP is data: breaks the pair */
};

static void check_cr_split(const struct crcase *c, size_t cut)
{
    struct rig r;

    rig_init(&r, true);
    feed(&r, c->in, cut);
    feed(&r, c->in + cut, c->in_len - cut);
    cr_assert(r.data.len == c->out_len &&
                  memcmp(r.data.data, c->out, c->out_len) == 0,
              "case %zu cut at %zu: got %zu bytes", (size_t)(c - cr_cases),
              cut, r.data.len);
}

Test(telnet, enter_forms_each_count_once)
{
    size_t i, cut;

    for (i = 0; i < sizeof cr_cases / sizeof cr_cases[0]; i++)
        for (cut = 0; cut <= cr_cases[i].in_len; cut++)
            check_cr_split(&cr_cases[i], cut);
}

Test(telnet, enter_byte_by_byte)
{
    size_t i, j;

    for (i = 0; i < sizeof cr_cases / sizeof cr_cases[0]; i++) {
        const struct crcase *c = &cr_cases[i];
        struct rig r;

        rig_init(&r, true);
        for (j = 0; j < c->in_len; j++)
            feed(&r, c->in + j, 1);
        expect(&r.data, c->out, c->out_len, "byte by byte");
    }
}

/* ---- splits at every byte boundary --------------------------------------- */

static const unsigned char mixed[] = {
    'a', IAC, SB, NAWS, 0, IAC, IAC, 0, 40, IAC, SE, 'b', '\r', 0,
    IAC, IAC, 'c', IAC, WILL, TTYPE, IAC, DO, SGA, IAC, WILL, LINEMODE,
    IAC, SB, TTYPE, IS, 'V', 'T', '1', '0', '0', IAC, SE, '\r', '\n',
    IAC, TELNET_NOP, IAC, SB, 99, 1, 2, IAC, SE, IAC, WONT, NAWS, 'd'};

struct snapshot {
    unsigned char data[BUFSZ], reply[BUFSZ];
    size_t data_len, reply_len;
    unsigned events, width, height;
    char ttype[TELNET_TTYPE_MAX + 1];
    struct telnet_stats stats;
};

static void snap(const struct rig *r, struct snapshot *s)
{
    memset(s, 0, sizeof *s);
    memcpy(s->data, r->data.data, r->data.len);
    memcpy(s->reply, r->reply.data, r->reply.len);
    s->data_len = r->data.len;
    s->reply_len = r->reply.len;
    s->events = r->events;
    s->width = telnet_width(&r->t);
    s->height = telnet_height(&r->t);
    strcpy(s->ttype, telnet_ttype(&r->t));
    s->stats = r->t.stats;
}

static void same(const struct snapshot *a, const struct snapshot *b,
                 const char *what, size_t where)
{
    cr_assert(a->data_len == b->data_len &&
                  memcmp(a->data, b->data, a->data_len) == 0,
              "%s %zu: data differs", what, where);
    cr_assert(a->reply_len == b->reply_len &&
                  memcmp(a->reply, b->reply, a->reply_len) == 0,
              "%s %zu: reply differs", what, where);
    cr_assert_eq(a->events, b->events, "%s %zu: events", what, where);
    cr_assert_eq(a->width, b->width, "%s %zu: width", what, where);
    cr_assert_eq(a->height, b->height, "%s %zu: height", what, where);
    cr_assert_str_eq(a->ttype, b->ttype, "%s %zu: ttype", what, where);
    cr_assert(memcmp(&a->stats, &b->stats, sizeof a->stats) == 0,
              "%s %zu: stats", what, where);
}

Test(telnet, mixed_stream_whole)
{
    struct rig r;

    rig_init(&r, true);
    feed(&r, mixed, sizeof mixed);
    EXPECT_STR(&r.data, "ab\n\xff" "c\nd");
    /* SEND after WILL TTYPE, DONT LINEMODE, SEND again after "VT100" */
    EXPECT(&r.reply, IAC, SB, TTYPE, SEND, IAC, SE, IAC, DONT, LINEMODE,
           IAC, SB, TTYPE, SEND, IAC, SE);
    cr_assert_eq(telnet_width(&r.t), 255);
    cr_assert_eq(telnet_height(&r.t), 40);
    cr_assert_str_eq(telnet_ttype(&r.t), "VT100");
    cr_assert_eq(r.events, TELNET_EV_RESIZE | TELNET_EV_NAWS | TELNET_EV_TTYPE);
    cr_assert(telnet_us_on(&r.t, SGA));
    cr_assert_not(telnet_him_on(&r.t, NAWS), "WONT NAWS from WANTYES");
}

Test(telnet, split_at_every_point_decodes_the_same)
{
    static struct snapshot whole, part;
    struct rig r;
    size_t cut, j;

    rig_init(&r, true);
    feed(&r, mixed, sizeof mixed);
    snap(&r, &whole);
    for (cut = 0; cut <= sizeof mixed; cut++) {
        rig_init(&r, true);
        feed(&r, mixed, cut);
        feed(&r, mixed + cut, sizeof mixed - cut);
        snap(&r, &part);
        same(&whole, &part, "cut at", cut);
    }
    rig_init(&r, true);
    for (j = 0; j < sizeof mixed; j++)
        feed(&r, mixed + j, 1);
    snap(&r, &part);
    same(&whole, &part, "byte by byte", 0);
}

Test(telnet, naws_split_at_every_point)
{
    static const unsigned char naws[] = {
        IAC, SB, NAWS, IAC, IAC, 1, 0, IAC, IAC, IAC, SE};
    size_t cut;

    for (cut = 0; cut <= sizeof naws; cut++) {
        struct rig r;

        rig_init(&r, true);
        feed(&r, naws, cut);
        feed(&r, naws + cut, sizeof naws - cut);
        cr_assert_eq(telnet_width(&r.t), TELNET_SIZE_MAX, "cut %zu", cut);
        cr_assert_eq(telnet_height(&r.t), 255, "cut %zu", cut);
        cr_assert_eq(r.events, TELNET_EV_RESIZE | TELNET_EV_NAWS);
        cr_assert_eq(r.data.len, 0);
    }
}

/* ---- output buffers too small --------------------------------------------- */

Test(telnet, full_buffers_drop_whole_messages_and_count)
{
    unsigned char dm[2], rm[4];
    struct buf data = buf_over(dm, sizeof dm), reply = buf_over(rm, sizeof rm);
    static const unsigned char in[] = {
        'a', 'b', 'c', IAC, WILL, 99, IAC, WILL, 98, IAC, WILL, TTYPE};
    struct telnet t;

    telnet_init(&t);
    cr_assert_eq(telnet_feed(&t, in, sizeof in, &data, &reply, NULL), -1);
    EXPECT_STR(&data, "ab");
    EXPECT(&reply, IAC, DONT, 99);
    /* c, DONT 98, and DO TTYPE; SEND was attempted once and lost */
    cr_assert_eq(t.stats.dropped, 1 + 3 + 3 + TELNET_TTYPE_SEND_LEN);
}

/* ---- random input ------------------------------------------------------- */

/* Random bytes, half of them drawn from the protocol's own vocabulary so
 * that the parser visits every state often. */
static unsigned char rng_byte(uint64_t *s)
{
    static const unsigned char vocab[] = {
        IAC, IAC, IAC, SB, SE, WILL, WONT, DO, DONT, NAWS, TTYPE, ECHO, SGA,
        LINEMODE, IS, SEND, 0, '\r', '\n', 'A', TELNET_IP, TELNET_NOP};
    uint64_t v = rng_xorshift64star(s);

    if (v & 1)
        return (unsigned char)(v >> 8);
    return vocab[(v >> 8) % sizeof vocab];
}

static void check_sane(const struct telnet *t)
{
    const char *tt = telnet_ttype(t);
    size_t i, len = strlen(tt);

    cr_assert(telnet_width(t) >= 1 && telnet_width(t) <= TELNET_SIZE_MAX);
    cr_assert(telnet_height(t) >= 1 && telnet_height(t) <= TELNET_SIZE_MAX);
    cr_assert_leq(len, TELNET_TTYPE_MAX);
    for (i = 0; i < len; i++)
        cr_assert(tt[i] > ' ' && tt[i] < 0x7f);
    cr_assert_leq(t->sb_len, TELNET_SB_MAX);
    for (i = 0; i < TELNET_NOPTS; i++) {
        cr_assert_leq(t->us[i], TELNET_Q_YES);
        cr_assert_leq(t->him[i], TELNET_Q_YES);
    }
}

Test(telnet, millions_of_random_bytes)
{
    enum { TOTAL = 4 << 20, CHUNK = 256 };
    static unsigned char in[CHUNK], dm[CHUNK], rm[TELNET_REPLY_MAX(CHUNK)];
    uint64_t seed = 0x5eed1234abcdULL;
    size_t done = 0, sends = 0;
    unsigned long calls = 0;
    struct telnet t;

    telnet_init(&t);
    {
        unsigned char m[TELNET_START_LEN];
        struct buf b = buf_over(m, sizeof m);
        cr_assert_eq(telnet_start(&t, &b), 0);
    }
    while (done < TOTAL) {
        size_t n = 1 + rng_xorshift64star(&seed) % CHUNK, i;
        struct buf data = buf_over(dm, sizeof dm);
        struct buf reply = buf_over(rm, sizeof rm);
        unsigned ev;

        for (i = 0; i < n; i++)
            in[i] = rng_byte(&seed);
        cr_assert_eq(telnet_feed(&t, in, n, &data, &reply, &ev), 0);
        cr_assert_leq(data.len, n);
        cr_assert_leq(reply.len, TELNET_REPLY_MAX(n));
        cr_assert_eq(ev & ~(unsigned)(TELNET_EV_RESIZE | TELNET_EV_TTYPE |
                                      TELNET_EV_NAWS | TELNET_EV_TTYPE_DONE),
                     0);
        cr_assert(!(ev & TELNET_EV_RESIZE) || (ev & TELNET_EV_NAWS),
                  "a resize without a window size");
        for (i = 0; i + 1 < reply.len; i++)
            sends += reply.data[i] == IAC && reply.data[i + 1] == SB;
        if (++calls % 64 == 0)
            check_sane(&t);
        /* a fresh connection now and then, so early states recur */
        if (rng_xorshift64star(&seed) % 4096 == 0) {
            cr_assert_leq(sends, TELNET_TTYPES_MAX,
                          "TTYPE SEND more than %d times", TELNET_TTYPES_MAX);
            sends = 0;
            telnet_init(&t);
        }
        done += n;
    }
    check_sane(&t);
    cr_assert_leq(sends, TELNET_TTYPES_MAX, "TTYPE SEND more than %d times",
                  TELNET_TTYPES_MAX);
    cr_assert_eq(t.stats.dropped, 0);
}

Test(telnet, random_stream_split_anywhere_decodes_the_same)
{
    enum { LEN = 1 << 15, ROUNDS = 16 };
    static unsigned char in[LEN], d1[LEN], d2[LEN];
    static unsigned char r1[TELNET_REPLY_MAX(LEN)], r2[TELNET_REPLY_MAX(LEN)];
    uint64_t seed = 42;
    int round;

    for (round = 0; round < ROUNDS; round++) {
        struct telnet a, b;
        struct buf da = buf_over(d1, sizeof d1), ra = buf_over(r1, sizeof r1);
        struct buf db = buf_over(d2, sizeof d2), rb = buf_over(r2, sizeof r2);
        size_t i, pos = 0;

        for (i = 0; i < LEN; i++)
            in[i] = rng_byte(&seed);
        telnet_init(&a);
        telnet_init(&b);
        cr_assert_eq(telnet_feed(&a, in, LEN, &da, &ra, NULL), 0);
        while (pos < LEN) {
            size_t n = rng_xorshift64star(&seed) % 9; /* 0..8, zero-length calls too */
            if (n > LEN - pos)
                n = LEN - pos;
            cr_assert_eq(telnet_feed(&b, in + pos, n, &db, &rb, NULL), 0);
            pos += n;
        }
        cr_assert(da.len == db.len && memcmp(d1, d2, da.len) == 0);
        cr_assert(ra.len == rb.len && memcmp(r1, r2, ra.len) == 0);
        cr_assert_eq(telnet_width(&a), telnet_width(&b));
        cr_assert_eq(telnet_height(&a), telnet_height(&b));
        cr_assert_str_eq(telnet_ttype(&a), telnet_ttype(&b));
        cr_assert(memcmp(&a.stats, &b.stats, sizeof a.stats) == 0);
    }
}

Test(telnet, random_bytes_into_tiny_buffers)
{
    enum { TOTAL = 1 << 20, CHUNK = 64 };
    static unsigned char in[CHUNK];
    unsigned char dm[3], rm[5];
    uint64_t seed = 7;
    size_t done = 0;
    struct telnet t;

    telnet_init(&t);
    while (done < TOTAL) {
        size_t n = 1 + rng_xorshift64star(&seed) % CHUNK, i;
        struct buf data = buf_over(dm, sizeof dm);
        struct buf reply = buf_over(rm, sizeof rm);

        for (i = 0; i < n; i++)
            in[i] = rng_byte(&seed);
        (void)telnet_feed(&t, in, n, &data, &reply, NULL);
        cr_assert_leq(data.len, sizeof dm);
        cr_assert_leq(reply.len, sizeof rm);
        cr_assert_eq(reply.len % 3, 0, "replies are whole 3-byte commands");
        done += n;
    }
    check_sane(&t);
    cr_assert_gt(t.stats.dropped, 0);
}

/* ---- telnet_escape ---------------------------------------------------- */

Test(telnet, escape_doubles_ff)
{
    unsigned char m[16];
    struct buf b = buf_over(m, sizeof m);

    cr_assert_eq(telnet_escape((const unsigned char *)"a\xff" "b", 3, &b), 0);
    EXPECT(&b, 'a', 0xff, 0xff, 'b');
    b.len = 0;
    cr_assert_eq(telnet_escape((const unsigned char *)"\xff\xff", 2, &b), 0);
    EXPECT(&b, 0xff, 0xff, 0xff, 0xff);
    b.len = 0;
    cr_assert_eq(telnet_escape((const unsigned char *)"", 0, &b), 0);
    cr_assert_eq(b.len, 0);
    cr_assert_eq(telnet_escape((const unsigned char *)"plain", 5, &b), 0);
    EXPECT_STR(&b, "plain");
}

Test(telnet, escape_that_does_not_fit_writes_nothing)
{
    unsigned char m[4];
    struct buf b = buf_over(m, sizeof m);

    b.len = 1;
    m[0] = 'x';
    cr_assert_eq(telnet_escape((const unsigned char *)"\xff\xff", 2, &b), -1);
    cr_assert_eq(b.len, 1);
    cr_assert_eq(telnet_escape((const unsigned char *)"a\xff", 2, &b), 0);
    EXPECT(&b, 'x', 'a', 0xff, 0xff);
}

Test(telnet, escape_round_trips_through_feed)
{
    unsigned char raw[256], esc[512], back[512], rep[16];
    struct buf e = buf_over(esc, sizeof esc);
    struct buf d = buf_over(back, sizeof back), r = buf_over(rep, sizeof rep);
    struct telnet t;
    size_t i, j = 0;

    for (i = 0; i < sizeof raw; i++) /* every byte except CR, which Enter */
        if (i != '\r')               /* handling rewrites */
            raw[j++] = (unsigned char)i;
    cr_assert_eq(telnet_escape(raw, j, &e), 0);
    cr_assert_eq(e.len, j + 1);
    telnet_init(&t);
    cr_assert_eq(telnet_feed(&t, esc, e.len, &d, &r, NULL), 0);
    expect(&d, raw, j, "round trip");
}

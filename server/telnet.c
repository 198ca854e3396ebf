/*
 * telnet.c - the server side of telnet (RFC 854, 855), pure.
 *
 * Every byte a client sends passes through telnet_feed() before anything
 * else looks at it, so this file is written for hostile input: a byte-at-a-
 * time state machine whose state lives in struct telnet, fixed-size buffers
 * only, and every output bounded by the input that caused it.
 *
 * The parser has five states.  In DATA a byte is application data unless it
 * is IAC.  After IAC comes a command: IAC again (a 0xFF data byte), one of
 * WILL/WONT/DO/DONT (then the option byte follows, state OPT), SB (state SB:
 * the subnegotiation is collected until IAC SE, with IAC IAC undoubled), or
 * a one-byte command.  Because the state survives between calls, a command
 * cut anywhere by the network decodes exactly as if it came in one piece.
 *
 * Negotiation follows RFC 1143 ("the Q method") so that it cannot loop: we
 * answer a request only when it changes an option's state, never one that
 * confirms the state we are in.  The server only ever asks to enable options
 * (in telnet_start) and never to disable one, so of the Q method's states we
 * need NO, WANTYES and YES, and neither WANTNO nor the queue bit.  We add
 * REFUSED, a NO in which we have already said no: a client repeating a
 * request we refused gets no second refusal, only a count in stats.refused.
 *
 * Enter: clients send CR NUL (inetutils telnet in character mode), CR LF
 * (PuTTY, Windows telnet, RFC 854), LF (netcat) or a bare CR.  We turn a CR
 * into '\n' at once and remember it, and swallow an LF or NUL that follows;
 * the memory crosses calls, so a CR at the end of one read is not doubled by
 * the LF at the start of the next.  Telnet commands between the two do not
 * break the pair.
 */
#include "telnet.h"

#include <string.h>

enum { ST_DATA, ST_IAC, ST_OPT, ST_SB, ST_SB_IAC };

enum {
    CR = '\r',
    LF = '\n',
    NUL = '\0',
    NEWLINE = '\n', /* what every kind of Enter becomes in the data */
    CTRL_C = 0x03,  /* what IAC IP becomes in the data */
    TTYPE_FIRST = 0x20, /* terminal type names: printable ASCII (MTTS names
                         * have a space: "MTTS 137") */
    TTYPE_LAST = 0x7e,
    NAWS_LEN = 4        /* width16 height16, big-endian */
};

/* Where one telnet_feed() call writes, and whether anything was lost. */
struct out {
    struct buf *data;
    struct buf *reply;
    unsigned events;
    bool lost;
};

/* Options we agree to enable on our side: we echo (so the client does not)
 * and we never send Go Ahead.  Both together put clients in character mode. */
static bool we_may(unsigned char opt)
{
    return opt == TELNET_OPT_ECHO || opt == TELNET_OPT_SGA;
}

/* Options we agree the client may enable on its side. */
static bool he_may(unsigned char opt)
{
    return opt == TELNET_OPT_SGA || opt == TELNET_OPT_NAWS ||
           opt == TELNET_OPT_TTYPE;
}

static void put_reply(struct telnet *t, struct out *o,
                      const unsigned char *p, size_t n)
{
    if (buf_put(o->reply, p, n) < 0) {
        t->stats.dropped += n;
        o->lost = true;
    }
}

static void put_data(struct telnet *t, struct out *o, unsigned char c)
{
    if (buf_byte(o->data, c) < 0) {
        t->stats.dropped++;
        o->lost = true;
    }
}

static void send_cmd(struct telnet *t, struct out *o, unsigned char verb,
                     unsigned char opt)
{
    const unsigned char msg[] = {TELNET_IAC, verb, opt};
    put_reply(t, o, msg, sizeof msg);
}

/* Ask for the (next) terminal type name. */
static void ask_ttype(struct telnet *t, struct out *o)
{
    static const unsigned char msg[TELNET_TTYPE_SEND_LEN] = {
        TELNET_IAC, TELNET_SB, TELNET_OPT_TTYPE, TELNET_TTYPE_SEND,
        TELNET_IAC, TELNET_SE};

    if (t->ttype_done || t->ttype_asks >= TELNET_TTYPES_MAX)
        return;
    t->ttype_asks++;
    put_reply(t, o, msg, sizeof msg);
}

static void ttype_end(struct telnet *t, struct out *o)
{
    if (!t->ttype_done) {
        t->ttype_done = true;
        o->events |= TELNET_EV_TTYPE_DONE;
    }
}

/*
 * The client sent `verb opt`.  WILL/WONT speak of the client's side (state
 * in him[], we answer DO/DONT), DO/DONT of ours (us[], we answer WILL/WONT).
 */
static void negotiate(struct telnet *t, struct out *o, unsigned char verb,
                      unsigned char opt)
{
    bool his = verb == TELNET_WILL || verb == TELNET_WONT;
    bool enable = verb == TELNET_WILL || verb == TELNET_DO;
    unsigned char *q = his ? &t->him[opt] : &t->us[opt];
    bool ok = his ? he_may(opt) : we_may(opt);
    unsigned char yes = his ? TELNET_DO : TELNET_WILL;
    unsigned char no = his ? TELNET_DONT : TELNET_WONT;

    if (enable) {
        switch (*q) {
        case TELNET_Q_NO: /* a new request: agree or refuse */
            if (ok) {
                *q = TELNET_Q_YES;
                send_cmd(t, o, yes, opt);
            } else {
                *q = TELNET_Q_REFUSED;
                send_cmd(t, o, no, opt);
                t->stats.refused++;
            }
            break;
        case TELNET_Q_REFUSED: /* asked again: we said no already */
            t->stats.refused++;
            break;
        case TELNET_Q_WANTYES: /* the answer to our request: yes */
            *q = TELNET_Q_YES;
            break;
        default: /* TELNET_Q_YES: a confirmation */
            break;
        }
        if (his && opt == TELNET_OPT_TTYPE && *q == TELNET_Q_YES &&
            t->ttype_asks == 0) {
            t->ttype_done = false; /* it refused before, and now agrees */
            o->events &= ~(unsigned)TELNET_EV_TTYPE_DONE;
            ask_ttype(t, o);
        }
    } else {
        switch (*q) {
        case TELNET_Q_WANTYES: /* the answer to our request: no */
            *q = TELNET_Q_NO;
            break;
        case TELNET_Q_YES: /* turned off: acknowledge, as RFC 854 requires */
            *q = TELNET_Q_NO;
            send_cmd(t, o, no, opt);
            break;
        default: /* already off: nothing changes, nothing to say */
            break;
        }
        if (his && opt == TELNET_OPT_TTYPE)
            ttype_end(t, o); /* it will not say */
    }
}

/* NAWS: width and height, 0 meaning "unknown": keep what we have. */
static void got_naws(struct telnet *t, struct out *o, const unsigned char *p,
                     size_t n)
{
    unsigned w, h;

    if (n != NAWS_LEN) {
        t->stats.sb_invalid++;
        return;
    }
    w = (unsigned)p[0] << 8 | p[1];
    h = (unsigned)p[2] << 8 | p[3];
    if (w == 0)
        w = t->width;
    if (h == 0)
        h = t->height;
    if (w > TELNET_SIZE_MAX)
        w = TELNET_SIZE_MAX;
    if (h > TELNET_SIZE_MAX)
        h = TELNET_SIZE_MAX;
    o->events |= TELNET_EV_NAWS;
    if (w != t->width || h != t->height) {
        t->width = w;
        t->height = h;
        o->events |= TELNET_EV_RESIZE;
    }
}

/*
 * TTYPE IS name: kept only if it is a plausible name.  RFC 1091 cycling:
 * a client with several names gives the next one each time it is asked,
 * and repeats the last (or starts over) when it has no more; so we ask
 * again after each new name until a name repeats, TELNET_TTYPES_MAX names
 * have come, or the name is ANSI: Windows telnet answers ANSI and locks up
 * when asked a second time.  Answers nobody asked for are ignored.
 */
static void got_ttype(struct telnet *t, struct out *o, const unsigned char *p,
                      size_t n)
{
    size_t i;

    if (n < 2 || p[0] != TELNET_TTYPE_IS || n - 1 > TELNET_TTYPE_MAX) {
        t->stats.sb_invalid++;
        return;
    }
    for (i = 1; i < n; i++) {
        if (p[i] < TTYPE_FIRST || p[i] > TTYPE_LAST) {
            t->stats.sb_invalid++;
            return;
        }
    }
    if (t->ttype_done || t->nttypes >= t->ttype_asks)
        return; /* not asked for */
    char name[TELNET_TTYPE_MAX + 1];
    memcpy(name, p + 1, n - 1);
    name[n - 1] = '\0';
    for (i = 0; i < t->nttypes; i++)
        if (strcmp(t->ttypes[i], name) == 0) {
            ttype_end(t, o); /* a repeat: that was all */
            return;
        }
    memcpy(t->ttypes[t->nttypes++], name, n);
    o->events |= TELNET_EV_TTYPE;
    if (strcmp(name, "ANSI") == 0 || t->nttypes == TELNET_TTYPES_MAX)
        ttype_end(t, o);
    else
        ask_ttype(t, o);
}

/* IAC SE closed a subnegotiation: sb[0] is its option, the rest its data.
 * We accept NAWS and TTYPE even if the client skipped WILL: being lenient
 * costs nothing, as the values are checked and clamped either way. */
static void sb_end(struct telnet *t, struct out *o)
{
    if (t->sb_overflow) {
        t->stats.sb_oversize++;
        return;
    }
    if (t->sb_len == 0) {
        t->stats.sb_invalid++;
        return;
    }
    switch (t->sb[0]) {
    case TELNET_OPT_NAWS:
        got_naws(t, o, t->sb + 1, t->sb_len - 1);
        break;
    case TELNET_OPT_TTYPE:
        got_ttype(t, o, t->sb + 1, t->sb_len - 1);
        break;
    default:
        t->stats.sb_invalid++;
        break;
    }
}

static void sb_byte(struct telnet *t, unsigned char c)
{
    if (t->sb_len < TELNET_SB_MAX)
        t->sb[t->sb_len++] = c;
    else
        t->sb_overflow = true; /* keep consuming until IAC SE */
}

/* One byte of application data, with Enter normalised. */
static void data_byte(struct telnet *t, struct out *o, unsigned char c)
{
    if (t->cr) {
        t->cr = false;
        if (c == LF || c == NUL)
            return; /* the second half of CR LF / CR NUL */
    }
    if (c == CR) {
        t->cr = true;
        c = NEWLINE;
    }
    put_data(t, o, c);
}

/* The byte after an IAC (outside a subnegotiation). */
static void command(struct telnet *t, struct out *o, unsigned char c)
{
    t->state = ST_DATA;
    if (c == TELNET_IAC) { /* an escaped 0xFF data byte */
        data_byte(t, o, c);
        return;
    }
    t->negotiated = true;
    switch (c) {
    case TELNET_WILL:
    case TELNET_WONT:
    case TELNET_DO:
    case TELNET_DONT:
        t->verb = c;
        t->state = ST_OPT;
        break;
    case TELNET_SB:
        t->sb_len = 0;
        t->sb_overflow = false;
        t->state = ST_SB;
        break;
    case TELNET_IP: /* PuTTY's "Interrupt Process", Ctrl-C in line mode */
        data_byte(t, o, CTRL_C);
        break;
    default:
        /* NOP, DM, BRK, AO, EC, EL, GA, SE outside SB, unknown codes: no
         * meaning for a game.  AYT is not answered either: any text we
         * sent would land in the middle of a frame. */
        break;
    }
}

void telnet_init(struct telnet *t)
{
    memset(t, 0, sizeof *t);
    t->state = ST_DATA;
    t->width = TELNET_DEFAULT_WIDTH;
    t->height = TELNET_DEFAULT_HEIGHT;
}

/* We asked for an option: pending, unless the client already enabled it. */
static void want(unsigned char *q)
{
    if (*q != TELNET_Q_YES)
        *q = TELNET_Q_WANTYES;
}

int telnet_start(struct telnet *t, struct buf *out)
{
    static const unsigned char msg[TELNET_START_LEN] = {
        TELNET_IAC, TELNET_WILL, TELNET_OPT_ECHO,
        TELNET_IAC, TELNET_WILL, TELNET_OPT_SGA,
        TELNET_IAC, TELNET_DO, TELNET_OPT_NAWS,
        TELNET_IAC, TELNET_DO, TELNET_OPT_TTYPE};

    if (buf_put(out, msg, sizeof msg) < 0)
        return -1;
    want(&t->us[TELNET_OPT_ECHO]);
    want(&t->us[TELNET_OPT_SGA]);
    want(&t->him[TELNET_OPT_NAWS]);
    want(&t->him[TELNET_OPT_TTYPE]);
    return 0;
}

int telnet_feed(struct telnet *t, const unsigned char *in, size_t n,
                struct buf *data, struct buf *reply, unsigned *events)
{
    struct out o = {data, reply, 0, false};
    size_t i;

    for (i = 0; i < n; i++) {
        unsigned char c = in[i];

        switch (t->state) {
        case ST_DATA:
            if (c == TELNET_IAC)
                t->state = ST_IAC;
            else
                data_byte(t, &o, c);
            break;
        case ST_IAC:
            command(t, &o, c);
            break;
        case ST_OPT:
            t->state = ST_DATA;
            negotiate(t, &o, t->verb, c);
            break;
        case ST_SB:
            if (c == TELNET_IAC)
                t->state = ST_SB_IAC;
            else
                sb_byte(t, c);
            break;
        default: /* ST_SB_IAC */
            if (c == TELNET_IAC) {
                sb_byte(t, c);
                t->state = ST_SB;
            } else if (c == TELNET_SE) {
                t->state = ST_DATA;
                sb_end(t, &o);
            } else {
                /* IAC and a command inside SB: the client left off IAC SE
                 * or forgot to double an IAC.  Like BSD telnet we end the
                 * subnegotiation there, but we discard it rather than guess
                 * at a partial one, and run the command. */
                t->stats.sb_invalid++;
                command(t, &o, c);
            }
            break;
        }
    }
    if (events)
        *events = o.events;
    return o.lost ? -1 : 0;
}

int telnet_escape(const unsigned char *in, size_t n, struct buf *out)
{
    size_t i, need = n;

    for (i = 0; i < n; i++)
        need += in[i] == TELNET_IAC;
    if (need > buf_room(out))
        return -1;
    for (i = 0; i < n; i++) {
        out->data[out->len++] = in[i];
        if (in[i] == TELNET_IAC)
            out->data[out->len++] = TELNET_IAC;
    }
    return 0;
}

bool telnet_negotiated(const struct telnet *t)
{
    return t->negotiated;
}

bool telnet_us_on(const struct telnet *t, unsigned char opt)
{
    return t->us[opt] == TELNET_Q_YES;
}

bool telnet_him_on(const struct telnet *t, unsigned char opt)
{
    return t->him[opt] == TELNET_Q_YES;
}

bool telnet_char_mode(const struct telnet *t)
{
    return telnet_us_on(t, TELNET_OPT_ECHO) && telnet_us_on(t, TELNET_OPT_SGA);
}

unsigned telnet_width(const struct telnet *t)
{
    return t->width;
}

unsigned telnet_height(const struct telnet *t)
{
    return t->height;
}

const char *telnet_ttype(const struct telnet *t)
{
    return t->nttypes ? t->ttypes[0] : "";
}

int telnet_ttypes(const struct telnet *t,
                  const char (**names)[TELNET_TTYPE_MAX + 1])
{
    *names = t->ttypes;
    return t->nttypes;
}

bool telnet_ttype_done(const struct telnet *t)
{
    return t->ttype_done;
}

/*
 * telnet.h - the server side of the telnet protocol, as a pure state machine.
 *
 * Bytes from the socket go in; three things come out: the application data
 * (telnet commands stripped, IAC IAC turned into one 0xFF, every kind of
 * Enter turned into one '\n'), the negotiation replies to send back, and
 * events (the window size or the terminal type changed).  No sockets, no
 * clock, no allocation, no globals: the caller owns every byte of memory,
 * `struct telnet` included, and may drive it from a test or a fuzzer.
 *
 * Which options we offer and accept, how each client behaves, and the
 * limits are explained in docs/telnet.md.
 *
 * Typical use, per connection:
 *
 *     struct telnet t;
 *     telnet_init(&t);
 *     telnet_start(&t, &out);                  // on accept
 *     ...
 *     // for every read of n bytes; data sized n, reply TELNET_REPLY_MAX(n)
 *     telnet_feed(&t, in, n, &data, &reply, &events);
 *     if (events & TELNET_EV_RESIZE) ... telnet_width(&t), telnet_height(&t)
 *     // and every 0xFF byte sent to the client goes through telnet_escape()
 */
#ifndef W3D_TELNET_H
#define W3D_TELNET_H

#include <stdbool.h>
#include <stddef.h>

#include "buf.h"

/* Telnet command bytes, with their RFC 854 / 855 names. */
enum telnet_cmd {
    TELNET_SE = 240,   /* end of subnegotiation */
    TELNET_NOP = 241,  /* no operation */
    TELNET_DM = 242,   /* data mark (the end of a Synch) */
    TELNET_BRK = 243,  /* break */
    TELNET_IP = 244,   /* interrupt process */
    TELNET_AO = 245,   /* abort output */
    TELNET_AYT = 246,  /* are you there */
    TELNET_EC = 247,   /* erase character */
    TELNET_EL = 248,   /* erase line */
    TELNET_GA = 249,   /* go ahead */
    TELNET_SB = 250,   /* start of subnegotiation */
    TELNET_WILL = 251, /* sender wants to enable an option on its side */
    TELNET_WONT = 252, /* sender refuses or disables an option on its side */
    TELNET_DO = 253,   /* sender asks the receiver to enable an option */
    TELNET_DONT = 254, /* sender asks the receiver to disable an option */
    TELNET_IAC = 255   /* interpret as command; doubled, a 0xFF data byte */
};

/* Option codes (IANA "Telnet Options"): ours and those clients often offer. */
enum telnet_opt {
    TELNET_OPT_BINARY = 0,       /* RFC 856 */
    TELNET_OPT_ECHO = 1,         /* RFC 857 */
    TELNET_OPT_SGA = 3,          /* RFC 858, suppress go ahead */
    TELNET_OPT_STATUS = 5,       /* RFC 859 */
    TELNET_OPT_TM = 6,           /* RFC 860, timing mark */
    TELNET_OPT_TTYPE = 24,       /* RFC 1091, terminal type */
    TELNET_OPT_EOR = 25,         /* RFC 885, end of record */
    TELNET_OPT_NAWS = 31,        /* RFC 1073, negotiate about window size */
    TELNET_OPT_TSPEED = 32,      /* RFC 1079, terminal speed */
    TELNET_OPT_LFLOW = 33,       /* RFC 1372, remote flow control */
    TELNET_OPT_LINEMODE = 34,    /* RFC 1184 */
    TELNET_OPT_XDISPLOC = 35,    /* RFC 1096, X display location */
    TELNET_OPT_OLD_ENVIRON = 36, /* RFC 1408 */
    TELNET_OPT_NEW_ENVIRON = 39, /* RFC 1572 */
    TELNET_OPT_CHARSET = 42      /* RFC 2066 */
};

/* Subnegotiation codes of TTYPE (RFC 1091). */
enum telnet_ttype_cmd {
    TELNET_TTYPE_IS = 0,  /* client -> server: IS name */
    TELNET_TTYPE_SEND = 1 /* server -> client: please send your type */
};

/* Events reported by telnet_feed(), as bits of *events. */
enum telnet_event {
    TELNET_EV_RESIZE = 1u << 0, /* telnet_width()/telnet_height() changed */
    TELNET_EV_TTYPE = 1u << 1,  /* a terminal type arrived: the last of
                                 * telnet_ttypes() */
    TELNET_EV_NAWS = 1u << 2,   /* a valid window size report arrived, even
                                 * one equal to the size already known */
    TELNET_EV_TTYPE_DONE = 1u << 3 /* the terminal type cycle ended: every
                                    * name the client has is known (or it
                                    * refused TTYPE) */
};

/* Per side and option, the state of RFC 1143's "Q method" that we need. */
enum telnet_q {
    TELNET_Q_NO = 0,  /* disabled */
    TELNET_Q_REFUSED, /* disabled, and we have refused it once: stay quiet */
    TELNET_Q_WANTYES, /* we asked to enable it and wait for the answer */
    TELNET_Q_YES      /* enabled */
};

/* Limits, all in bytes unless said otherwise. */
#define TELNET_NOPTS 256          /* option codes are one byte */
#define TELNET_SB_MAX 64          /* one subnegotiation, option byte included */
#define TELNET_TTYPE_MAX 40       /* characters of a terminal type name */
#define TELNET_TTYPES_MAX 4       /* names asked for (RFC 1091 cycling) */
#define TELNET_DEFAULT_WIDTH 80   /* columns, until NAWS says otherwise */
#define TELNET_DEFAULT_HEIGHT 24  /* rows, likewise */
#define TELNET_SIZE_MAX 1000      /* NAWS columns and rows are clamped to this */
#define TELNET_START_LEN 12       /* what telnet_start() appends */
#define TELNET_TTYPE_SEND_LEN 6   /* IAC SB TTYPE SEND IAC SE */
/*
 * The most reply bytes one telnet_feed() of n input bytes can append.  A
 * reply is one 3-byte command answering one 3-byte request, or a TTYPE SEND
 * (6 bytes) answering a TTYPE IS (7 bytes at least), so replies grow no
 * faster than input; the slack covers one request cut by the previous call
 * (a reply of 3 for 1 byte, or a SEND for the IS's last byte) plus the
 * first TTYPE SEND, which answers a 3-byte WILL TTYPE.
 */
#define TELNET_REPLY_MAX(n) ((n) + 2 + TELNET_TTYPE_SEND_LEN)

/* Counters of what the parser refused or dropped, for tests and
 * diagnostics; only ever grow. */
struct telnet_stats {
    unsigned long refused;     /* DO/WILL requests for an option we refuse */
    unsigned long sb_oversize; /* subnegotiations longer than TELNET_SB_MAX */
    unsigned long sb_invalid;  /* malformed, cut short or of unknown option */
    unsigned long dropped;     /* output bytes that did not fit their buffer */
};

/*
 * One connection's telnet state.  Caller-allocated, set up by telnet_init().
 * Callers may read `stats`; everything else is private to telnet.c and is
 * read through the functions below.
 */
struct telnet {
    unsigned char state;            /* parser state */
    unsigned char verb;             /* WILL/WONT/DO/DONT awaiting its option */
    bool cr;                        /* last data byte was a CR */
    bool negotiated;                /* the client sent a telnet command */
    unsigned char ttype_asks;       /* TTYPE SENDs sent */
    bool ttype_done;                /* the cycle ended */
    bool sb_overflow;               /* the current subnegotiation is too long */
    size_t sb_len;                  /* bytes in sb */
    unsigned char sb[TELNET_SB_MAX];
    unsigned char us[TELNET_NOPTS];  /* enum telnet_q of our options */
    unsigned char him[TELNET_NOPTS]; /* enum telnet_q of the client's options */
    unsigned width, height;          /* columns, rows */
    char ttypes[TELNET_TTYPES_MAX][TELNET_TTYPE_MAX + 1]; /* the names, in
                                     * the order they came, NUL-terminated */
    unsigned char nttypes;
    struct telnet_stats stats;
};

/* Reset t to a fresh connection: every option off, 80x24, no type. */
void telnet_init(struct telnet *t);

/*
 * Append what the server sends on accept (IAC WILL ECHO, IAC WILL SGA,
 * IAC DO NAWS, IAC DO TTYPE: TELNET_START_LEN bytes) to out and mark those
 * requests pending.  Call once, before the first telnet_feed().  Returns 0,
 * or -1 if out lacks the room (then nothing is written or changed).
 */
int telnet_start(struct telnet *t, struct buf *out);

/*
 * Consume all n bytes of in (which may cut a command anywhere: the state
 * carries over to the next call).  Appends application data to data (never
 * more than n bytes) and negotiation replies to reply (never more than
 * TELNET_REPLY_MAX(n) bytes); if events is not NULL, sets it to the OR of
 * the enum telnet_event bits that happened during this call.
 *
 * Data: IAC IAC becomes 0xFF; IAC IP becomes Ctrl-C (0x03); CR NUL, CR LF,
 * LF and a bare CR each become one '\n' (a CR at the end of one call
 * followed by LF or NUL at the start of the next still counts once); every
 * other byte passes unchanged.
 *
 * Returns 0, or -1 if some output did not fit its buffer: those bytes are
 * dropped (whole replies, never half of one) and counted in stats.dropped.
 * With buffers sized as above that never happens.
 */
int telnet_feed(struct telnet *t, const unsigned char *in, size_t n,
                struct buf *data, struct buf *reply, unsigned *events);

/*
 * Append in[0..n) to out with every 0xFF doubled (IAC IAC), as all data
 * sent to a telnet client must be.  Returns 0, or -1 if it does not fit
 * (then nothing is written).
 */
int telnet_escape(const unsigned char *in, size_t n, struct buf *out);

/* True once the client sent any telnet command (netcat never does). */
bool telnet_negotiated(const struct telnet *t);

/* True if option opt is enabled on our side (we WILL) / the client's side. */
bool telnet_us_on(const struct telnet *t, unsigned char opt);
bool telnet_him_on(const struct telnet *t, unsigned char opt);

/*
 * True if the client agreed to our ECHO and SGA: it then sends each key as
 * it is pressed and does not echo.  Otherwise keys may arrive a line at a
 * time, after Enter (netcat, or a client in line mode).
 */
bool telnet_char_mode(const struct telnet *t);

/* The window size: NAWS values clamped to 1..TELNET_SIZE_MAX, else 80x24. */
unsigned telnet_width(const struct telnet *t);
unsigned telnet_height(const struct telnet *t);

/* The terminal type: the first name from TTYPE IS, NUL-terminated, owned
 * by t; "" if none. */
const char *telnet_ttype(const struct telnet *t);

/* Every name the client sent, in order (telnet clients cycle through
 * theirs when asked again: RFC 1091); returns how many (0..TTYPES_MAX) and
 * points *names at them. */
int telnet_ttypes(const struct telnet *t,
                  const char (**names)[TELNET_TTYPE_MAX + 1]);

/* True once the terminal type cycle ended (TELNET_EV_TTYPE_DONE). */
bool telnet_ttype_done(const struct telnet *t);

#endif

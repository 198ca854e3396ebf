/*
 * keys.h - turn the bytes a player types into key events, pure.
 *
 * Input is application data as telnet_feed() leaves it (telnet commands
 * stripped, every Enter already one '\n').  Output is a list of struct
 * keys_event, each one of:
 *
 *  - a key (KEYS_EV_KEY): a printable ASCII character as typed (0x20..0x7e,
 *    case kept), or a named key: Enter, Tab, Backspace, Escape, Ctrl-letter,
 *    the arrows, Home, End, Insert, Delete, Page Up, Page Down, F1..F12;
 *    with the modifiers held and a phase (press, repeat or release: only a
 *    terminal speaking the kitty keyboard protocol reports the last two);
 *  - a cursor position report (KEYS_EV_CPR): the answer to CSI 6 n;
 *  - the kitty keyboard protocol's flags (KEYS_EV_KITTY_FLAGS): the answer
 *    to CSI ? u.
 *
 * What a key means (walk, type a letter, answer y/n) is the caller's
 * business: the decoder only says which key it was.  Every other byte and
 * escape sequence is consumed and ignored; bytes >= 0x80 never become text.
 *
 * The decoder keeps its state in a caller-owned struct keys, so a sequence
 * cut anywhere by the network decodes the same as if it came whole.  ESC
 * alone is ambiguous (it also starts every sequence): the decoder holds it
 * until the next byte, or until the caller, seeing that input has paused,
 * calls keys_flush().  No allocation, no globals, no I/O.  Every sequence,
 * the Escape rule, cursor reports and the kitty protocol: docs/telnet.md.
 */
#ifndef W3D_KEYS_H
#define W3D_KEYS_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

/* What an event is.  (The KEYS_ prefix keeps clear of curses' and
 * <linux/input.h>'s KEY_ names.) */
enum keys_kind {
    KEYS_EV_KEY = 1,    /* a key: key, ch, mods, phase */
    KEYS_EV_CPR,        /* a cursor position report: row, col */
    KEYS_EV_KITTY_FLAGS /* the kitty keyboard flags in force: flags */
};

/* Which key. */
enum keys_key {
    KEYS_KEY_NONE = 0, /* the event is not a key */
    KEYS_CHAR,         /* ch: a printable ASCII character, 0x20..0x7e */
    KEYS_CTRL,         /* ch: the letter 'a'..'z' of Ctrl-letter */
    KEYS_ENTER,
    KEYS_TAB,
    KEYS_BACKSPACE,
    KEYS_ESCAPE,
    KEYS_UP,
    KEYS_DOWN,
    KEYS_LEFT,
    KEYS_RIGHT,
    KEYS_HOME,
    KEYS_END,
    KEYS_INSERT,
    KEYS_DELETE,
    KEYS_PAGE_UP,
    KEYS_PAGE_DOWN,
    KEYS_F1, /* KEYS_F1 + i is F(i + 1) */
    KEYS_F2,
    KEYS_F3,
    KEYS_F4,
    KEYS_F5,
    KEYS_F6,
    KEYS_F7,
    KEYS_F8,
    KEYS_F9,
    KEYS_F10,
    KEYS_F11,
    KEYS_F12,
    KEYS_KEY_COUNT /* number of values above */
};

/* A key event's phase.  Legacy terminals send only presses (a held key
 * repeats as more presses); kitty-protocol terminals, when asked, say which
 * presses are repeats and report the release. */
enum keys_phase {
    KEYS_PRESS = 0,
    KEYS_REPEAT,
    KEYS_RELEASE
};

/* Modifier bits of keys_event.mods: the kitty protocol's bits, which are
 * also xterm's modifier parameter minus one (xterm's "meta" arrives as
 * KEYS_MOD_SUPER).  A legacy ESC prefix (ESC w) is KEYS_MOD_ALT; a legacy
 * control byte (0x03) is KEYS_CTRL with KEYS_MOD_CTRL. */
enum keys_mod {
    KEYS_MOD_SHIFT = 1u << 0,
    KEYS_MOD_ALT = 1u << 1,
    KEYS_MOD_CTRL = 1u << 2,
    KEYS_MOD_SUPER = 1u << 3,
    KEYS_MOD_HYPER = 1u << 4,
    KEYS_MOD_META = 1u << 5,
    KEYS_MOD_CAPS_LOCK = 1u << 6,
    KEYS_MOD_NUM_LOCK = 1u << 7
};

/*
 * One event.  Fields that do not apply to its kind are 0, so events
 * compare with memcmp (the struct has no padding).
 */
struct keys_event {
    uint8_t kind;  /* enum keys_kind */
    uint8_t key;   /* enum keys_key; KEYS_KEY_NONE unless kind is a key */
    uint8_t ch;    /* KEYS_CHAR: the character; KEYS_CTRL: 'a'..'z' */
    uint8_t phase; /* enum keys_phase */
    uint8_t mods;  /* enum keys_mod bits */
    uint8_t flags; /* KEYS_EV_KITTY_FLAGS: the flags the terminal reports */
    uint16_t row;  /* KEYS_EV_CPR: 1-based row and column of the cursor */
    uint16_t col;
};

/*
 * Parameter and intermediate bytes allowed in one escape sequence: room
 * for a kitty key event with every enhancement and for the longest device
 * attribute answers.  A longer one is abandoned and its remaining bytes
 * decode as ordinary keys, so a broken sequence cannot swallow the keys
 * that follow it for long.
 */
#define KEYS_SEQ_MAX 64
/* Parameters kept of one sequence: fields (';') and subfields (':'). */
#define KEYS_FIELDS 3
#define KEYS_SUBFIELDS 3
/* Longest keys_event_str() text, NUL included. */
#define KEYS_EVENT_STR_MAX 64

/* Decoder state; caller-allocated, set up by keys_init(), private (no
 * padding, so two states compare with memcmp). */
struct keys {
    uint8_t state;  /* ground, after ESC, inside a sequence, ... */
    uint8_t intro;  /* '[' (CSI) or 'O' (SS3) */
    uint8_t marker; /* private marker ('?', '>', ...) opening the params */
    uint8_t len;    /* parameter/intermediate bytes seen so far */
    uint8_t field;  /* field and subfield the next digit belongs to */
    uint8_t sub;
    uint8_t flags;  /* the sequence can be nothing we know; text too long */
    uint8_t colons; /* bit f: field f had subfields */
    uint32_t param[KEYS_FIELDS][KEYS_SUBFIELDS]; /* 0 when empty */
};

/* Reset k: no sequence in progress. */
void keys_init(struct keys *k);

/*
 * Decode bytes from in[0..n) into events at out[0..cap), in order.  Each
 * byte yields at most one event, so cap >= n always consumes everything.
 * When out is full the decoder stops right after the byte that filled it:
 * the rest of the input is left for the next call (feed it again from
 * in + *consumed; nothing is lost or decoded twice).  With cap == 0 nothing
 * is consumed.
 *
 * Returns the number of events written.  If consumed is not NULL, sets it
 * to the number of input bytes used (== n unless out became full).
 */
size_t keys_decode(struct keys *k, const unsigned char *in, size_t n,
                   struct keys_event *out, size_t cap, size_t *consumed);

/*
 * Input has paused (the caller decides when: a tick after the last byte is
 * plenty, since a terminal writes a whole sequence at once): a held lone
 * ESC becomes an Escape press, and a sequence left incomplete is abandoned.
 * Writes at most one event to out[0..cap) and returns how many; with
 * cap == 0 nothing changes.  Afterwards keys_pending() is false.
 */
size_t keys_flush(struct keys *k, struct keys_event *out, size_t cap);

/* True if k holds an ESC or an incomplete sequence: the caller should call
 * keys_flush() if no byte follows soon. */
bool keys_pending(const struct keys *k);

/* A short lower-case name of a key ("up", "page-down", "f5", "char",
 * "ctrl"); "none" for KEYS_KEY_NONE, "?" outside the enum.  Static. */
const char *keys_key_name(enum keys_key key);

/*
 * Write a short description of ev for logs and tests into buf[0..cap),
 * NUL-terminated and cut to fit: "w", "A", "space", "ctrl-c", "up",
 * "shift+alt+left", "w release", "cpr 12;40", "kitty-flags 3".  Returns the
 * length of the whole description (< KEYS_EVENT_STR_MAX), like snprintf.
 */
size_t keys_event_str(const struct keys_event *ev, char *buf, size_t cap);

/* ---- compatibility: the old decoder's game actions ---------------------
 *
 * Until server/session.c reads key events itself, these keep the old
 * interface working on top of the new decoder: keys_feed() decodes exactly
 * as keys_decode() and hands out the game action of each key press.  Meant
 * to go once the session has its own key bindings.
 */

/* What a key asks for in play. */
enum keys_action {
    KEYS_NONE = 0, /* never produced by keys_feed(): a "nothing" for callers */
    KEYS_FORWARD,
    KEYS_BACK,
    KEYS_TURN_LEFT,
    KEYS_TURN_RIGHT,
    KEYS_STRAFE_LEFT,
    KEYS_STRAFE_RIGHT,
    KEYS_REDRAW,
    KEYS_QUIT,
    KEYS_ACTION_COUNT /* number of values above */
};

/* The help line the server shows on screen (fits in 80 columns). */
#define KEYS_HELP "W/S move  A/D turn  ,/. strafe  R redraw  Q quit"

/*
 * The play action of an event: w/W and Up forward, s/S and Down back, a/A
 * and Left turn left, d/D and Right turn right, ',' '<' strafe left, '.'
 * '>' strafe right, r/R and Ctrl-L redraw, q/Q and Ctrl-C quit, whatever
 * the modifiers; presses and repeats only.  KEYS_NONE for anything else.
 */
enum keys_action keys_action_of(const struct keys_event *ev);

/* keys_decode() with each event replaced by keys_action_of() and the
 * KEYS_NONE ones dropped; same rules for cap and *consumed. */
size_t keys_feed(struct keys *k, const unsigned char *in, size_t n,
                 enum keys_action *out, size_t cap, size_t *consumed);

/* A short lower-case name such as "forward" for logs and tests; "?" for a
 * value outside the enum.  The string is static. */
const char *keys_action_name(enum keys_action a);

#endif

/*
 * keys.h - turn the bytes a player types into game actions, pure.
 *
 * Input is application data as telnet_feed() leaves it (telnet commands
 * already stripped).  Output is a list of enum keys_action.  The decoder
 * keeps a few bytes of state in a caller-owned struct keys, so an arrow
 * key's escape sequence cut anywhere by the network decodes the same as if
 * it came whole.  No allocation, no globals, no I/O.
 *
 * Keys (lower or upper case):
 *     w, Up arrow        forward         s, Down arrow     back
 *     a, Left arrow      turn left       d, Right arrow    turn right
 *     ',' or '<'         strafe left     '.' or '>'        strafe right
 *     r, Ctrl-L          redraw          q, Ctrl-C         quit
 * Arrows are accepted as ESC [ A..D and ESC O A..D, also with modifier
 * parameters (ESC [ 1 ; 5 C).  Every other key and escape sequence is
 * consumed and ignored.  Details in docs/telnet.md.
 */
#ifndef W3D_KEYS_H
#define W3D_KEYS_H

#include <stdbool.h>
#include <stddef.h>

/* What a key asks for.  The KEYS_ prefix keeps clear of curses' and
 * <linux/input.h>'s KEY_ names. */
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
 * Parameter and intermediate bytes allowed in one escape sequence.  A longer
 * one is abandoned and its remaining bytes decode as ordinary keys, so a
 * broken sequence cannot swallow the keys that follow it for long.
 */
#define KEYS_SEQ_MAX 16

/* Decoder state; caller-allocated, set up by keys_init(), private. */
struct keys {
    unsigned char state; /* ground, after ESC, or inside a sequence */
    unsigned char len;   /* parameter/intermediate bytes seen so far */
    bool plain;          /* ... and all of them digits or ';' */
};

/* Reset k: no sequence in progress. */
void keys_init(struct keys *k);

/*
 * Decode bytes from in[0..n) into actions at out[0..cap), in order.  Each
 * byte yields at most one action, so cap >= n always consumes everything.
 * When out is full the decoder stops right after the byte that filled it:
 * the rest of the input is left for the next call (feed it again from
 * in + *consumed; nothing is lost or decoded twice).  With cap == 0 nothing
 * is consumed.
 *
 * Returns the number of actions written.  If consumed is not NULL, sets it
 * to the number of input bytes used (== n unless out became full).
 */
size_t keys_feed(struct keys *k, const unsigned char *in, size_t n,
                 enum keys_action *out, size_t cap, size_t *consumed);

/* A short lower-case name such as "forward" for logs and tests; "?" for a
 * value outside the enum.  The string is static. */
const char *keys_action_name(enum keys_action a);

#endif

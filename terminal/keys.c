/*
 * keys.c - the key decoder: data bytes in, game actions out, pure.
 *
 * Ordinary keys are one byte and map through a const table.  Arrow keys are
 * escape sequences that terminals send in two forms: CSI (ESC [ A, the
 * "normal cursor keys" mode) and SS3 (ESC O A, "application cursor keys",
 * which a terminal may be left in by a previous program).  With a modifier
 * held, xterm adds parameters: ESC [ 1 ; 5 C is Ctrl-Right.  We treat both
 * forms alike, following ECMA-48's shape of a control sequence:
 *
 *     ESC  '[' or 'O'  parameter bytes 0x30-0x3F and intermediate bytes
 *     0x20-0x2F (at most KEYS_SEQ_MAX of them)  one final byte 0x40-0x7E
 *
 * The final byte A/B/C/D is an arrow when every parameter byte is a digit
 * or ';' (a private marker such as '?' or '<' means a report, not a key);
 * every other sequence (ESC [ 2 ~ Insert, ESC O P F1, mouse reports...) is
 * consumed to its final byte and ignored.  We never store the parameters,
 * so the state is three bytes and a long sequence costs nothing.
 *
 * Where a sequence breaks the pattern we resynchronise on the offending
 * byte: an ESC followed by anything but '[' or 'O' drops the ESC and decodes
 * that byte as a key (so ESC ESC [ A is one Up arrow, and Alt-w is w), and a
 * control or high byte inside a sequence ends it and is decoded as a key.
 */
#include "keys.h"

enum { K_GROUND, K_ESC, K_SEQ };

enum {
    ESC = 0x1b,
    CSI_INTRO = '[', /* ESC [ : control sequence introducer */
    SS3_INTRO = 'O', /* ESC O : single shift three */
    CTRL_C = 0x03,
    CTRL_L = 0x0c,
    SEQ_FIRST = 0x20,  /* lowest intermediate byte */
    FINAL_FIRST = 0x40, /* final bytes of a sequence */
    FINAL_LAST = 0x7e,
    ARROW_UP = 'A',
    ARROW_DOWN = 'B',
    ARROW_RIGHT = 'C',
    ARROW_LEFT = 'D'
};

/* Single-byte keys; 0 (KEYS_NONE) for bytes that mean nothing. */
static const unsigned char key_map[256] = {
    ['w'] = KEYS_FORWARD,      ['W'] = KEYS_FORWARD,
    ['s'] = KEYS_BACK,         ['S'] = KEYS_BACK,
    ['a'] = KEYS_TURN_LEFT,    ['A'] = KEYS_TURN_LEFT,
    ['d'] = KEYS_TURN_RIGHT,   ['D'] = KEYS_TURN_RIGHT,
    [','] = KEYS_STRAFE_LEFT,  ['<'] = KEYS_STRAFE_LEFT,
    ['.'] = KEYS_STRAFE_RIGHT, ['>'] = KEYS_STRAFE_RIGHT,
    ['r'] = KEYS_REDRAW,       ['R'] = KEYS_REDRAW,
    [CTRL_L] = KEYS_REDRAW,
    ['q'] = KEYS_QUIT,         ['Q'] = KEYS_QUIT,
    [CTRL_C] = KEYS_QUIT,
};

static const char *const action_names[KEYS_ACTION_COUNT] = {
    [KEYS_NONE] = "none",
    [KEYS_FORWARD] = "forward",
    [KEYS_BACK] = "back",
    [KEYS_TURN_LEFT] = "turn-left",
    [KEYS_TURN_RIGHT] = "turn-right",
    [KEYS_STRAFE_LEFT] = "strafe-left",
    [KEYS_STRAFE_RIGHT] = "strafe-right",
    [KEYS_REDRAW] = "redraw",
    [KEYS_QUIT] = "quit",
};

static enum keys_action arrow(unsigned char final)
{
    switch (final) {
    case ARROW_UP:
        return KEYS_FORWARD;
    case ARROW_DOWN:
        return KEYS_BACK;
    case ARROW_RIGHT:
        return KEYS_TURN_RIGHT;
    case ARROW_LEFT:
        return KEYS_TURN_LEFT;
    default:
        return KEYS_NONE;
    }
}

/* A byte outside any sequence. */
static enum keys_action ground(struct keys *k, unsigned char c)
{
    if (c == ESC) {
        k->state = K_ESC;
        return KEYS_NONE;
    }
    return (enum keys_action)key_map[c];
}

/* One byte through the state machine; KEYS_NONE if it completes no key. */
static enum keys_action step(struct keys *k, unsigned char c)
{
    switch (k->state) {
    case K_ESC:
        if (c == CSI_INTRO || c == SS3_INTRO) {
            k->state = K_SEQ;
            k->len = 0;
            k->plain = true;
            return KEYS_NONE;
        }
        k->state = K_GROUND; /* a stray ESC: drop it, decode c */
        return ground(k, c);
    case K_SEQ:
        if (c >= FINAL_FIRST && c <= FINAL_LAST) {
            k->state = K_GROUND;
            return k->plain ? arrow(c) : KEYS_NONE;
        }
        if (c >= SEQ_FIRST && c < FINAL_FIRST) {
            if (k->len == KEYS_SEQ_MAX) {
                k->state = K_GROUND; /* too long: give up on it */
                return KEYS_NONE;
            }
            k->len++;
            if (!((c >= '0' && c <= '9') || c == ';'))
                k->plain = false;
            return KEYS_NONE;
        }
        k->state = K_GROUND; /* not part of a sequence: ends it */
        return ground(k, c);
    default:
        return ground(k, c);
    }
}

void keys_init(struct keys *k)
{
    k->state = K_GROUND;
    k->len = 0;
    k->plain = false;
}

size_t keys_feed(struct keys *k, const unsigned char *in, size_t n,
                 enum keys_action *out, size_t cap, size_t *consumed)
{
    size_t i = 0, count = 0;

    while (i < n && count < cap) {
        enum keys_action a = step(k, in[i++]);

        if (a != KEYS_NONE)
            out[count++] = a;
    }
    if (consumed)
        *consumed = i;
    return count;
}

const char *keys_action_name(enum keys_action a)
{
    if ((unsigned)a >= KEYS_ACTION_COUNT)
        return "?";
    return action_names[a];
}

/*
 * keys.c - the key decoder: data bytes in, key events out, pure.
 *
 * A byte outside any sequence is a key by itself: printable ASCII is that
 * character, CR and LF Enter, 0x09 Tab, 0x7F and 0x08 Backspace, the other
 * bytes 0x01..0x1A Ctrl-letter.  ESC starts everything else, in one of
 * three ways:
 *
 *   ESC '[' ...   CSI, a control sequence (arrows, function keys, cursor
 *                 reports, the kitty protocol)
 *   ESC 'O' ...   SS3 (arrows in "application cursor keys" mode, F1..F4)
 *   ESC x         Alt-x (what xterm and kitty send for Alt+key), or, when
 *                 x is ESC or a byte that is no key, an Escape press
 *
 * Both sequence forms follow ECMA-48's shape of a control sequence:
 *
 *     ESC  '[' or 'O'  parameter bytes 0x30-0x3F and intermediate bytes
 *     0x20-0x2F (at most KEYS_SEQ_MAX of them)  one final byte 0x40-0x7E
 *
 * Parameters are decimal numbers in fields separated by ';' and subfields
 * separated by ':' (the kitty protocol's "code:shifted:base ; mods:event ;
 * text"); we keep the first KEYS_FIELDS x KEYS_SUBFIELDS of them, saturated
 * at NUM_LIMIT, and decide what the sequence was at its final byte.  A
 * sequence with anything we cannot read as a key or a report (an
 * intermediate byte, a private marker in the middle, more fields than any
 * key has) is marked BAD as soon as that is seen, and consumed to its final
 * byte without an event.
 *
 * A lone ESC cannot be told from the start of a sequence until the next
 * byte: it stays pending until then, or until the caller calls keys_flush()
 * because input has paused.  Where a sequence breaks the pattern we
 * resynchronise on the offending byte: a control byte inside a sequence
 * ends it and is decoded as a key, an ESC starts a new one, a byte >= 0x80
 * ends it and is ignored.
 */
#include "keys.h"

#include <string.h>

enum { K_GROUND, K_ESC, K_SEQ, K_LINUX_FN };

/* struct keys.flags */
enum {
    SEQ_BAD = 1u << 0,      /* not a key or report we know: no event */
    SEQ_TEXT_MORE = 1u << 1 /* the kitty text field holds several code
                             * points: not one character */
};

enum {
    ESC = 0x1b,
    DEL = 0x7f,
    BS = 0x08,
    TAB = 0x09,
    LF = 0x0a,
    CR = 0x0d,
    CTRL_A = 0x01,
    CTRL_Z = 0x1a,
    CSI_INTRO = '[', /* ESC [ : control sequence introducer */
    SS3_INTRO = 'O', /* ESC O : single shift three */
    PRINT_FIRST = 0x20, /* printable ASCII */
    PRINT_LAST = 0x7e,
    SEQ_FIRST = 0x20,   /* lowest intermediate byte */
    MARKER_FIRST = 0x3c, /* private markers < = > ? */
    FINAL_FIRST = 0x40, /* final bytes of a sequence */
    FINAL_LAST = 0x7e
};

/* The fields of a kitty key event, and how many subfields each may have:
 * code:shifted:base ; mods:event ; text[:more text]. */
enum {
    FIELD_CODE = 0,
    FIELD_MODS = 1,
    FIELD_TEXT = 2,
    SUBS_CODE = 3,
    SUBS_MODS = 2
};

/* Numbers above this mean nothing to us (the largest Unicode code point
 * is 0x10FFFF; rows, columns and flags are smaller): digits past it
 * leave the parameter here, so it cannot overflow. */
#define NUM_LIMIT 0x110000u
#define ROWCOL_MAX 0xffffu  /* cursor report values that fit uint16_t */
#define FLAGS_MAX 0xffu     /* kitty flags that fit uint8_t */
#define MODS_PARAM_MAX 256u /* modifier parameter: 1 + eight bits */

/* Kitty protocol key codes (its "functional key definitions"). */
enum {
    KITTY_ENTER = 13,
    KITTY_TAB = 9,
    KITTY_BACKSPACE = 127,
    KITTY_ESCAPE = 27,
    KITTY_KP_0 = 57399, /* ... KITTY_KP_9 = 57408 */
    KITTY_KP_DECIMAL = 57409,
    KITTY_KP_BEGIN = 57427 /* the keypad keys run up to here */
};

/* The keypad keys from KP_DECIMAL on: a character or a named key. */
static const struct {
    unsigned char ch, key;
} kitty_keypad[KITTY_KP_BEGIN - KITTY_KP_DECIMAL] = {
    {'.', KEYS_CHAR}, {'/', KEYS_CHAR},   {'*', KEYS_CHAR},
    {'-', KEYS_CHAR}, {'+', KEYS_CHAR},   {0, KEYS_ENTER},
    {'=', KEYS_CHAR}, {',', KEYS_CHAR},   {0, KEYS_LEFT},
    {0, KEYS_RIGHT},  {0, KEYS_UP},       {0, KEYS_DOWN},
    {0, KEYS_PAGE_UP}, {0, KEYS_PAGE_DOWN}, {0, KEYS_HOME},
    {0, KEYS_END},    {0, KEYS_INSERT},   {0, KEYS_DELETE},
};

/* CSI number ~ : the vt220 / xterm / rxvt / kitty numbers. */
static const unsigned char tilde_keys[] = {
    [1] = KEYS_HOME,     [2] = KEYS_INSERT,   [3] = KEYS_DELETE,
    [4] = KEYS_END,      [5] = KEYS_PAGE_UP,  [6] = KEYS_PAGE_DOWN,
    [7] = KEYS_HOME,     [8] = KEYS_END,      [11] = KEYS_F1,
    [12] = KEYS_F2,      [13] = KEYS_F3,      [14] = KEYS_F4,
    [15] = KEYS_F5,      [17] = KEYS_F6,      [18] = KEYS_F7,
    [19] = KEYS_F8,      [20] = KEYS_F9,      [21] = KEYS_F10,
    [23] = KEYS_F11,     [24] = KEYS_F12,
};

/* Final bytes that name a key after CSI (CSI 1;mods X) or SS3. */
static enum keys_key final_key(unsigned char c)
{
    switch (c) {
    case 'A': return KEYS_UP;
    case 'B': return KEYS_DOWN;
    case 'C': return KEYS_RIGHT;
    case 'D': return KEYS_LEFT;
    case 'H': return KEYS_HOME;
    case 'F': return KEYS_END;
    case 'P': return KEYS_F1;
    case 'Q': return KEYS_F2;
    case 'S': return KEYS_F4;
    default: return KEYS_KEY_NONE;
    }
}

static const char *const key_names[KEYS_KEY_COUNT] = {
    [KEYS_KEY_NONE] = "none",  [KEYS_CHAR] = "char",
    [KEYS_CTRL] = "ctrl",      [KEYS_ENTER] = "enter",
    [KEYS_TAB] = "tab",        [KEYS_BACKSPACE] = "backspace",
    [KEYS_ESCAPE] = "escape",  [KEYS_UP] = "up",
    [KEYS_DOWN] = "down",      [KEYS_LEFT] = "left",
    [KEYS_RIGHT] = "right",    [KEYS_HOME] = "home",
    [KEYS_END] = "end",        [KEYS_INSERT] = "insert",
    [KEYS_DELETE] = "delete",  [KEYS_PAGE_UP] = "page-up",
    [KEYS_PAGE_DOWN] = "page-down", [KEYS_F1] = "f1",
    [KEYS_F2] = "f2",          [KEYS_F3] = "f3",
    [KEYS_F4] = "f4",          [KEYS_F5] = "f5",
    [KEYS_F6] = "f6",          [KEYS_F7] = "f7",
    [KEYS_F8] = "f8",          [KEYS_F9] = "f9",
    [KEYS_F10] = "f10",        [KEYS_F11] = "f11",
    [KEYS_F12] = "f12",
};

/* ---- making events ------------------------------------------------------ */

static bool key(struct keys_event *ev, enum keys_key key, unsigned ch,
                unsigned mods, enum keys_phase phase)
{
    memset(ev, 0, sizeof *ev);
    ev->kind = KEYS_EV_KEY;
    ev->key = (uint8_t)key;
    ev->ch = (uint8_t)ch;
    ev->mods = (uint8_t)mods;
    ev->phase = (uint8_t)phase;
    return true;
}

static bool is_print(uint32_t c)
{
    return c >= PRINT_FIRST && c <= PRINT_LAST;
}

static bool is_lower(uint32_t c)
{
    return c >= 'a' && c <= 'z';
}

/* A byte on its own (outside any sequence, or after an Alt ESC). */
static bool byte_key(unsigned char c, struct keys_event *ev)
{
    if (is_print(c))
        return key(ev, KEYS_CHAR, c, 0, KEYS_PRESS);
    switch (c) {
    case CR:
    case LF:
        return key(ev, KEYS_ENTER, 0, 0, KEYS_PRESS);
    case TAB:
        return key(ev, KEYS_TAB, 0, 0, KEYS_PRESS);
    case DEL:
    case BS:
        return key(ev, KEYS_BACKSPACE, 0, 0, KEYS_PRESS);
    default:
        if (c >= CTRL_A && c <= CTRL_Z)
            return key(ev, KEYS_CTRL, c - CTRL_A + 'a', KEYS_MOD_CTRL,
                       KEYS_PRESS);
        return false; /* NUL, 0x1c..0x1f, 0x80..0xff */
    }
}

/* ---- parameters --------------------------------------------------------- */

/* The modifier bits of a modifier parameter (1 + bits; 0 or absent: none),
 * or -1 if it cannot be one. */
static int mods_of(uint32_t m)
{
    if (m == 0)
        return 0;
    if (m > MODS_PARAM_MAX)
        return -1;
    return (int)(m - 1);
}

/* The phase of a kitty event-type subfield (absent: press), or -1. */
static int phase_of(uint32_t t)
{
    switch (t) {
    case 0:
    case 1: return KEYS_PRESS;
    case 2: return KEYS_REPEAT;
    case 3: return KEYS_RELEASE;
    default: return -1;
    }
}

static void seq_start(struct keys *k, unsigned char intro)
{
    k->state = K_SEQ;
    k->intro = intro;
    k->marker = 0;
    k->len = 0;
    k->field = 0;
    k->sub = 0;
    k->flags = 0;
    k->colons = 0;
    memset(k->param, 0, sizeof k->param);
}

/* One parameter or intermediate byte (0x20..0x3F), already counted. */
static void seq_param(struct keys *k, unsigned char c)
{
    if (c >= '0' && c <= '9') {
        if (k->field < KEYS_FIELDS && k->sub < KEYS_SUBFIELDS) {
            uint32_t *p = &k->param[k->field][k->sub];
            if (*p < NUM_LIMIT)
                *p = *p * 10 + (uint32_t)(c - '0');
            if (*p > NUM_LIMIT)
                *p = NUM_LIMIT;
        }
    } else if (c == ';') {
        k->field++;
        k->sub = 0;
        if (k->field >= KEYS_FIELDS)
            k->flags |= SEQ_BAD; /* no key has a fourth field */
    } else if (c == ':') {
        k->sub++;
        if (k->field < KEYS_FIELDS)
            k->colons |= (uint8_t)(1u << k->field);
        if (k->field == FIELD_TEXT)
            k->flags |= SEQ_TEXT_MORE; /* text of several code points */
        else if (k->sub >= (k->field == FIELD_CODE ? SUBS_CODE : SUBS_MODS))
            k->flags |= SEQ_BAD;
    } else if (c >= MARKER_FIRST && k->len == 1) {
        k->marker = c; /* < = > ? opening the parameters */
    } else {
        k->flags |= SEQ_BAD; /* intermediate byte, or a marker too late */
    }
}

/* Modifiers and phase from field 1 ("mods:event"), for the legacy-final
 * and ~ forms and for kitty's u form; false if they make no sense. */
static bool mods_phase(const struct keys *k, int *mods, int *phase)
{
    *mods = mods_of(k->param[FIELD_MODS][0]);
    *phase = phase_of(k->param[FIELD_MODS][1]);
    return *mods >= 0 && *phase >= 0;
}

/* CSI [1] ; mods[:event] X  and  CSI number ; mods[:event] ~ */
static bool legacy_key(const struct keys *k, enum keys_key kk,
                       unsigned extra_mods, struct keys_event *ev)
{
    int mods, phase;

    if (kk == KEYS_KEY_NONE || k->field > FIELD_MODS ||
        (k->colons & (1u << FIELD_CODE)) ||
        !mods_phase(k, &mods, &phase))
        return false;
    return key(ev, kk, 0, (unsigned)mods | extra_mods,
               (enum keys_phase)phase);
}

/* The character a kitty key event stands for, or 0: its associated text
 * if that is one printable character, else its shifted key when Shift is
 * held, else the key code itself, upper-cased when Shift or Caps Lock
 * (not both) is on. */
static uint32_t kitty_char(const struct keys *k, uint32_t code, int mods)
{
    uint32_t text = k->param[FIELD_TEXT][0];
    uint32_t shifted = k->param[FIELD_CODE][1];
    bool shift = mods & KEYS_MOD_SHIFT, caps = mods & KEYS_MOD_CAPS_LOCK;

    if (!(k->flags & SEQ_TEXT_MORE) && is_print(text))
        return text;
    if (shift && is_print(shifted))
        return shifted;
    if (!is_print(code))
        return 0;
    if (is_lower(code) && shift != caps)
        return code - 'a' + 'A';
    return code;
}

/* CSI code[:shifted[:base]] [; mods[:event] [; text]] u */
static bool kitty_key(const struct keys *k, struct keys_event *ev)
{
    uint32_t code = k->param[FIELD_CODE][0];
    uint32_t base = k->param[FIELD_CODE][2], ch;
    int mods, phase;
    enum keys_phase ph;

    if (code >= NUM_LIMIT || !mods_phase(k, &mods, &phase))
        return false;
    ph = (enum keys_phase)phase;
    switch (code) {
    case KITTY_ENTER: return key(ev, KEYS_ENTER, 0, (unsigned)mods, ph);
    case KITTY_TAB: return key(ev, KEYS_TAB, 0, (unsigned)mods, ph);
    case KITTY_BACKSPACE:
        return key(ev, KEYS_BACKSPACE, 0, (unsigned)mods, ph);
    case KITTY_ESCAPE: return key(ev, KEYS_ESCAPE, 0, (unsigned)mods, ph);
    default: break;
    }
    if (mods & KEYS_MOD_CTRL) {
        /* Ctrl-letter; the base layout key makes Ctrl+С on a Cyrillic
         * layout the Ctrl-C it is on the keycaps */
        uint32_t letter = is_lower(code) ? code : is_lower(base) ? base : 0;
        if (letter)
            return key(ev, KEYS_CTRL, letter, (unsigned)mods, ph);
    }
    if (code >= KITTY_KP_0 && code < KITTY_KP_BEGIN) {
        unsigned i;
        if (code < KITTY_KP_DECIMAL) {
            ch = kitty_char(k, code - KITTY_KP_0 + '0', mods);
            return key(ev, KEYS_CHAR, ch, (unsigned)mods, ph);
        }
        i = code - KITTY_KP_DECIMAL;
        if (kitty_keypad[i].key != KEYS_CHAR)
            return key(ev, kitty_keypad[i].key, 0, (unsigned)mods, ph);
        ch = kitty_char(k, kitty_keypad[i].ch, mods);
        return key(ev, KEYS_CHAR, ch, (unsigned)mods, ph);
    }
    /* an ASCII key, a text-only event (code 0) or a key of another
     * alphabet: a character only if its text or code is printable ASCII */
    if (code != 0 && !is_print(code)) {
        uint32_t text = k->param[FIELD_TEXT][0];
        if ((k->flags & SEQ_TEXT_MORE) || !is_print(text))
            return false;
        return key(ev, KEYS_CHAR, text, (unsigned)mods, ph);
    }
    ch = kitty_char(k, code, mods);
    if (ch == 0)
        return false;
    return key(ev, KEYS_CHAR, ch, (unsigned)mods, ph);
}

/* CSI row ; col R: the only form we take, two plain numbers >= 1. */
static bool cursor_report(const struct keys *k, struct keys_event *ev)
{
    uint32_t row = k->param[0][0], col = k->param[1][0];

    if (k->field != 1 || k->colons || row < 1 || row > ROWCOL_MAX ||
        col < 1 || col > ROWCOL_MAX)
        return false;
    memset(ev, 0, sizeof *ev);
    ev->kind = KEYS_EV_CPR;
    ev->row = (uint16_t)row;
    ev->col = (uint16_t)col;
    return true;
}

/* CSI ? flags u */
static bool kitty_flags(const struct keys *k, struct keys_event *ev)
{
    if (k->field != 0 || k->colons || k->param[0][0] > FLAGS_MAX)
        return false;
    memset(ev, 0, sizeof *ev);
    ev->kind = KEYS_EV_KITTY_FLAGS;
    ev->flags = (uint8_t)k->param[0][0];
    return true;
}

/* SS3 [mods] X: old xterms put a modifier before the final byte (ESC O 5 D);
 * M and the lower-case finals are the keypad in application mode. */
static bool ss3_final(const struct keys *k, unsigned char c,
                      struct keys_event *ev)
{
    static const char keypad[] = "*+,-./0123456789"; /* ESC O j .. y */
    int mods = mods_of(k->param[0][0]);
    enum keys_key kk = final_key(c);

    if (k->field != 0 || k->colons || k->marker || mods < 0)
        return false;
    if (c == 'R')
        kk = KEYS_F3;
    if (kk != KEYS_KEY_NONE)
        return key(ev, kk, 0, (unsigned)mods, KEYS_PRESS);
    if (c == 'M')
        return key(ev, KEYS_ENTER, 0, (unsigned)mods, KEYS_PRESS);
    if (c == 'X')
        return key(ev, KEYS_CHAR, '=', (unsigned)mods, KEYS_PRESS);
    if (c >= 'j' && c <= 'y')
        return key(ev, KEYS_CHAR, (unsigned char)keypad[c - 'j'],
                   (unsigned)mods, KEYS_PRESS);
    return false;
}

/* The final byte of a sequence: what was it? */
static bool seq_final(struct keys *k, unsigned char c, struct keys_event *ev)
{
    if (k->flags & SEQ_BAD)
        return false;
    if (k->intro == SS3_INTRO)
        return ss3_final(k, c, ev);
    if (k->marker == '?')
        return c == 'u' && kitty_flags(k, ev);
    if (k->marker)
        return false; /* mouse reports, device attributes, ... */
    switch (c) {
    case 'R':
        return cursor_report(k, ev);
    case 'u':
        return kitty_key(k, ev);
    case '~':
        if (k->param[0][0] >= sizeof tilde_keys)
            return false;
        return legacy_key(k, (enum keys_key)tilde_keys[k->param[0][0]], 0,
                          ev);
    case 'Z': /* back-tab */
        return legacy_key(k, KEYS_TAB, KEYS_MOD_SHIFT, ev);
    case '[': /* the Linux console's F1..F5: ESC [ [ A..E */
        if (k->len == 0)
            k->state = K_LINUX_FN;
        return false;
    default:
        return legacy_key(k, final_key(c), 0, ev);
    }
}

/* ---- the state machine -------------------------------------------------- */

/* A byte outside any sequence. */
static bool ground(struct keys *k, unsigned char c, struct keys_event *ev)
{
    if (c == ESC) {
        k->state = K_ESC;
        return false;
    }
    return byte_key(c, ev);
}

/* One byte through the state machine; true if it completed an event. */
static bool step(struct keys *k, unsigned char c, struct keys_event *ev)
{
    switch (k->state) {
    case K_ESC:
        if (c == CSI_INTRO || c == SS3_INTRO) {
            seq_start(k, c);
            return false;
        }
        if (c == ESC) /* the first was Escape; the second waits */
            return key(ev, KEYS_ESCAPE, 0, 0, KEYS_PRESS);
        k->state = K_GROUND;
        if (byte_key(c, ev)) {
            ev->mods |= KEYS_MOD_ALT;
            return true;
        }
        return key(ev, KEYS_ESCAPE, 0, 0, KEYS_PRESS); /* and c ignored */
    case K_SEQ:
        if (c >= FINAL_FIRST && c <= FINAL_LAST) {
            k->state = K_GROUND; /* seq_final() may change it */
            return seq_final(k, c, ev);
        }
        if (c >= SEQ_FIRST && c < FINAL_FIRST) {
            if (k->len == KEYS_SEQ_MAX) {
                k->state = K_GROUND; /* too long: give up on it */
                return false;
            }
            k->len++;
            seq_param(k, c);
            return false;
        }
        k->state = K_GROUND; /* not part of a sequence: ends it */
        return ground(k, c, ev);
    case K_LINUX_FN:
        k->state = K_GROUND;
        if (c >= FINAL_FIRST && c <= FINAL_LAST) {
            if (c >= 'A' && c <= 'E')
                return key(ev, (enum keys_key)(KEYS_F1 + (c - 'A')), 0, 0,
                           KEYS_PRESS);
            return false;
        }
        return ground(k, c, ev);
    default:
        return ground(k, c, ev);
    }
}

void keys_init(struct keys *k)
{
    memset(k, 0, sizeof *k);
    k->state = K_GROUND;
}

size_t keys_decode(struct keys *k, const unsigned char *in, size_t n,
                   struct keys_event *out, size_t cap, size_t *consumed)
{
    size_t i = 0, count = 0;

    while (i < n && count < cap) {
        if (step(k, in[i++], &out[count]))
            count++;
    }
    if (consumed)
        *consumed = i;
    return count;
}

size_t keys_flush(struct keys *k, struct keys_event *out, size_t cap)
{
    if (cap == 0)
        return 0;
    if (k->state == K_ESC) {
        k->state = K_GROUND;
        return key(out, KEYS_ESCAPE, 0, 0, KEYS_PRESS) ? 1 : 0;
    }
    k->state = K_GROUND;
    return 0;
}

bool keys_pending(const struct keys *k)
{
    return k->state != K_GROUND;
}

const char *keys_key_name(enum keys_key kk)
{
    if ((unsigned)kk >= KEYS_KEY_COUNT)
        return "?";
    return key_names[kk];
}

/* ---- descriptions ------------------------------------------------------- */

struct out {
    char *buf;
    size_t cap, len; /* len counts every byte, written or not */
};

static void put(struct out *o, const char *s)
{
    for (; *s; s++, o->len++)
        if (o->len + 1 < o->cap)
            o->buf[o->len] = *s;
}

static void put_num(struct out *o, unsigned v)
{
    char d[12];
    size_t n = sizeof d - 1;

    d[n] = '\0';
    do {
        d[--n] = (char)('0' + v % 10);
        v /= 10;
    } while (v);
    put(o, d + n);
}

size_t keys_event_str(const struct keys_event *ev, char *buf, size_t cap)
{
    static const char *const mod_names[] = {
        "shift+", "alt+", "ctrl+", "super+", "hyper+", "meta+", "caps+",
        "num+"};
    struct out o = {buf, cap, 0};
    unsigned i;

    switch (ev->kind) {
    case KEYS_EV_CPR:
        put(&o, "cpr ");
        put_num(&o, ev->row);
        put(&o, ";");
        put_num(&o, ev->col);
        break;
    case KEYS_EV_KITTY_FLAGS:
        put(&o, "kitty-flags ");
        put_num(&o, ev->flags);
        break;
    case KEYS_EV_KEY:
        for (i = 0; i < sizeof mod_names / sizeof mod_names[0]; i++)
            if ((ev->mods & (1u << i)) &&
                !(ev->key == KEYS_CTRL && (1u << i) == KEYS_MOD_CTRL))
                put(&o, mod_names[i]);
        if (ev->key == KEYS_CHAR && ev->ch == ' ') {
            put(&o, "space");
        } else if (ev->key == KEYS_CHAR || ev->key == KEYS_CTRL) {
            char c[2] = {(char)ev->ch, '\0'};
            if (ev->key == KEYS_CTRL)
                put(&o, "ctrl-");
            put(&o, is_print(ev->ch) ? c : "?");
        } else {
            put(&o, keys_key_name((enum keys_key)ev->key));
        }
        if (ev->phase == KEYS_REPEAT)
            put(&o, " repeat");
        else if (ev->phase == KEYS_RELEASE)
            put(&o, " release");
        break;
    default:
        put(&o, "?");
        break;
    }
    if (cap)
        buf[o.len < cap ? o.len : cap - 1] = '\0';
    return o.len;
}

/* ---- compatibility: game actions ---------------------------------------- */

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

enum keys_action keys_action_of(const struct keys_event *ev)
{
    if (ev->kind != KEYS_EV_KEY || ev->phase == KEYS_RELEASE)
        return KEYS_NONE;
    switch (ev->key) {
    case KEYS_UP: return KEYS_FORWARD;
    case KEYS_DOWN: return KEYS_BACK;
    case KEYS_LEFT: return KEYS_TURN_LEFT;
    case KEYS_RIGHT: return KEYS_TURN_RIGHT;
    case KEYS_CTRL:
        return ev->ch == 'l' ? KEYS_REDRAW
               : ev->ch == 'c' ? KEYS_QUIT
                               : KEYS_NONE;
    case KEYS_CHAR:
        switch (ev->ch) {
        case 'w': case 'W': return KEYS_FORWARD;
        case 's': case 'S': return KEYS_BACK;
        case 'a': case 'A': return KEYS_TURN_LEFT;
        case 'd': case 'D': return KEYS_TURN_RIGHT;
        case ',': case '<': return KEYS_STRAFE_LEFT;
        case '.': case '>': return KEYS_STRAFE_RIGHT;
        case 'r': case 'R': return KEYS_REDRAW;
        case 'q': case 'Q': return KEYS_QUIT;
        default: return KEYS_NONE;
        }
    default:
        return KEYS_NONE;
    }
}

size_t keys_feed(struct keys *k, const unsigned char *in, size_t n,
                 enum keys_action *out, size_t cap, size_t *consumed)
{
    size_t i = 0, count = 0;

    while (i < n && count < cap) {
        struct keys_event ev;
        if (step(k, in[i++], &ev)) {
            enum keys_action a = keys_action_of(&ev);
            if (a != KEYS_NONE)
                out[count++] = a;
        }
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

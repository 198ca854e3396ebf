/*
 * test_keys.c - the key decoder: text, control bytes, every named key in
 * each of its escape forms, Alt prefixes, the lone Escape and its flush,
 * cursor position reports, the kitty keyboard protocol (flags, presses,
 * repeats, releases, modifiers, text), garbage and oversized sequences,
 * bytes >= 0x80, a full output array, random bytes, and the old game
 * actions kept for the session.
 *
 * Most cases go through EXPECT(), which decodes the input whole, cut in two
 * at every byte, and byte by byte, and wants the same events every time,
 * written as keys_event_str() texts joined by ", ".
 */
#include <criterion/criterion.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "../lib/rng.h"
#include "keys.h"

#define MAXE 256

/* What every event must look like, whatever the input. */
static void check_event(const struct keys_event *ev)
{
    switch (ev->kind) {
    case KEYS_EV_KEY:
        cr_assert(ev->key > KEYS_KEY_NONE && ev->key < KEYS_KEY_COUNT,
                  "key %u", ev->key);
        cr_assert_leq(ev->phase, KEYS_RELEASE);
        if (ev->key == KEYS_CHAR)
            cr_assert(ev->ch >= 0x20 && ev->ch <= 0x7e, "char %02x", ev->ch);
        else if (ev->key == KEYS_CTRL)
            cr_assert(ev->ch >= 'a' && ev->ch <= 'z', "ctrl %02x", ev->ch);
        else
            cr_assert_eq(ev->ch, 0);
        cr_assert(ev->flags == 0 && ev->row == 0 && ev->col == 0);
        break;
    case KEYS_EV_CPR:
        cr_assert(ev->row >= 1 && ev->col >= 1);
        cr_assert(ev->key == 0 && ev->ch == 0 && ev->mods == 0 &&
                  ev->phase == 0 && ev->flags == 0);
        break;
    case KEYS_EV_KITTY_FLAGS:
        cr_assert(ev->key == 0 && ev->ch == 0 && ev->mods == 0 &&
                  ev->phase == 0 && ev->row == 0 && ev->col == 0);
        break;
    default:
        cr_assert_fail("event kind %u", ev->kind);
    }
}

/* Decode in[0..n) as pieces [0, cut) and [cut, n) (bytewise: one byte
 * per call), then flush if asked.  Returns the number of events. */
static size_t run(const char *s, size_t n, size_t cut, bool bytewise,
                  bool flush, struct keys_event *out)
{
    const unsigned char *in = (const unsigned char *)s;
    struct keys k;
    size_t got = 0, at = 0, used;

    keys_init(&k);
    while (at < n) {
        size_t len = bytewise ? 1 : at < cut ? cut - at : n - at;
        got += keys_decode(&k, in + at, len, out + got, MAXE - got, &used);
        cr_assert_eq(used, len, "everything is consumed when out has room");
        at += len;
    }
    cr_assert_leq(got, n, "at most one event per byte");
    if (flush) {
        got += keys_flush(&k, out + got, MAXE - got);
        cr_assert(!keys_pending(&k), "nothing pending after a flush");
    }
    for (size_t i = 0; i < got; i++)
        check_event(&out[i]);
    return got;
}

static void describe(char *s, size_t cap, const struct keys_event *ev,
                     size_t n)
{
    size_t used = 0;

    s[0] = '\0';
    for (size_t i = 0; i < n && used + KEYS_EVENT_STR_MAX + 2 < cap; i++) {
        if (i) {
            strcpy(s + used, ", ");
            used += 2;
        }
        used += keys_event_str(&ev[i], s + used, cap - used);
    }
}

static void expect(const char *in, size_t n, bool flush, const char *want)
{
    struct keys_event whole[MAXE], part[MAXE];
    char ws[2048];
    size_t wn = run(in, n, n, false, flush, whole), pn;

    describe(ws, sizeof ws, whole, wn);
    cr_assert_str_eq(ws, want, "input of %zu bytes: got [%s], want [%s]", n,
                     ws, want);
    for (size_t cut = 0; cut <= n; cut++) {
        pn = run(in, n, cut, false, flush, part);
        cr_assert(pn == wn && memcmp(part, whole, wn * sizeof *whole) == 0,
                  "input [%s] cut at %zu decodes differently", want, cut);
    }
    pn = run(in, n, 0, true, flush, part);
    cr_assert(pn == wn && memcmp(part, whole, wn * sizeof *whole) == 0,
              "input [%s] byte by byte decodes differently", want);
}

/* EXPECT("bytes", "events"): decoded, split anywhere, no flush at the end;
 * EXPECT_FLUSH: the same with keys_flush() after the last byte. */
#define EXPECT(s, want) expect((s), sizeof(s) - 1, false, (want))
#define EXPECT_FLUSH(s, want) expect((s), sizeof(s) - 1, true, (want))

/* The one event of a whole input. */
static struct keys_event one(const char *s, size_t n)
{
    struct keys_event out[MAXE];

    cr_assert_eq(run(s, n, n, false, true, out), 1, "one event");
    return out[0];
}
#define ONE(s) one((s), sizeof(s) - 1)

/* ---- single bytes ---------------------------------------------------------- */

Test(keys, printable_ascii_is_text_as_typed)
{
    for (unsigned c = 0x20; c <= 0x7e; c++) {
        char in[1] = {(char)c};
        struct keys_event ev = one(in, 1);
        cr_assert_eq(ev.kind, KEYS_EV_KEY);
        cr_assert_eq(ev.key, KEYS_CHAR, "byte %02x", c);
        cr_assert_eq(ev.ch, c);
        cr_assert_eq(ev.mods, 0);
        cr_assert_eq(ev.phase, KEYS_PRESS);
    }
    EXPECT("wWq Q", "w, W, q, space, Q");
}

Test(keys, control_bytes)
{
    for (unsigned c = 0x01; c <= 0x1a; c++) {
        char in[1] = {(char)c};
        struct keys_event ev = one(in, 1);
        if (c == 0x08) {
            cr_assert_eq(ev.key, KEYS_BACKSPACE);
        } else if (c == 0x09) {
            cr_assert_eq(ev.key, KEYS_TAB);
        } else if (c == 0x0a || c == 0x0d) {
            cr_assert_eq(ev.key, KEYS_ENTER);
        } else {
            cr_assert_eq(ev.key, KEYS_CTRL, "byte %02x", c);
            cr_assert_eq(ev.ch, 'a' + c - 1);
            cr_assert_eq(ev.mods, KEYS_MOD_CTRL);
        }
    }
    EXPECT("\x03\x0c\x15", "ctrl-c, ctrl-l, ctrl-u");
    EXPECT("\r\n\t\x7f\x08", "enter, enter, tab, backspace, backspace");
    cr_assert_eq(ONE("\x7f").mods, 0);
}

Test(keys, ignored_bytes)
{
    EXPECT("\x00\x1c\x1d\x1e\x1f", "");
    for (unsigned c = 0x80; c <= 0xff; c++) {
        char in[2] = {(char)c, 'w'};
        expect(in, 1, true, "");
        expect(in, 2, true, "w");
    }
    EXPECT("\xc3\xa9t\xc3\xa9", "t"); /* UTF-8 never becomes text */
}

/* ---- named keys in every form ---------------------------------------------- */

Test(keys, arrows_in_both_forms)
{
    EXPECT("\x1b[A\x1b[B\x1b[C\x1b[D", "up, down, right, left");
    EXPECT("\x1bOA\x1bOB\x1bOC\x1bOD", "up, down, right, left");
    EXPECT("\x1b[1;2A", "shift+up");
    EXPECT("\x1b[1;3B", "alt+down");
    EXPECT("\x1b[1;5C", "ctrl+right");
    EXPECT("\x1b[1;8D", "shift+alt+ctrl+left");
    EXPECT("\x1b[1;9A", "super+up"); /* xterm's meta */
    EXPECT("\x1bO5D", "ctrl+left"); /* old xterm */
    EXPECT("\x1bO2A", "shift+up");
    EXPECT("\x1b[5B\x1b[;B", "down, down");
}

Test(keys, editing_and_function_keys)
{
    EXPECT("\x1b[H\x1bOH\x1b[1~\x1b[7~", "home, home, home, home");
    EXPECT("\x1b[F\x1bOF\x1b[4~\x1b[8~", "end, end, end, end");
    EXPECT("\x1b[2~\x1b[3~\x1b[5~\x1b[6~", "insert, delete, page-up, page-down");
    EXPECT("\x1b[3;5~\x1b[5;2~", "ctrl+delete, shift+page-up");
    EXPECT("\x1bOP\x1bOQ\x1bOR\x1bOS", "f1, f2, f3, f4");
    EXPECT("\x1b[11~\x1b[12~\x1b[13~\x1b[14~", "f1, f2, f3, f4");
    EXPECT("\x1b[P\x1b[1;2Q\x1b[1;5S", "f1, shift+f2, ctrl+f4");
    EXPECT("\x1b[15~\x1b[17~\x1b[18~\x1b[19~\x1b[20~\x1b[21~\x1b[23~\x1b[24~",
           "f5, f6, f7, f8, f9, f10, f11, f12");
    EXPECT("\x1b[15;5~", "ctrl+f5");
    EXPECT("\x1b[[A\x1b[[B\x1b[[C\x1b[[D\x1b[[E", "f1, f2, f3, f4, f5");
    EXPECT("\x1b[[Z" "w", "w"); /* not a Linux F key: ignored */
    EXPECT("\x1b[Z\x1b[1;3Z", "shift+tab, shift+alt+tab");
    /* the keypad in application mode */
    EXPECT("\x1bOM\x1bOp\x1bOy\x1bOk\x1bOX", "enter, 0, 9, +, =");
}

Test(keys, alt_prefix)
{
    EXPECT("\x1bw\x1bW", "alt+w, alt+W");
    EXPECT("\x1b\r\x1b\x7f\x1b\t", "alt+enter, alt+backspace, alt+tab");
    EXPECT("\x1b\x03", "alt+ctrl-c");
    EXPECT("\x1b ", "alt+space");
    /* ESC then a byte that is no key: Escape, and the byte ignored */
    EXPECT("\x1b\xff" "a", "escape, a");
    EXPECT("\x1b\x00", "escape");
    /* ESC ESC: the first was Escape */
    EXPECT("\x1b\x1b[A", "escape, up");
    EXPECT_FLUSH("\x1b\x1b", "escape, escape");
    EXPECT_FLUSH("\x1b\x1b\x1b", "escape, escape, escape");
}

/* ---- the lone Escape ---------------------------------------------------------- */

Test(keys, lone_escape_waits_for_a_flush)
{
    struct keys_event ev[4];
    struct keys k;

    EXPECT("\x1b", "");
    EXPECT_FLUSH("\x1b", "escape");
    EXPECT_FLUSH("q\x1b", "q, escape");
    keys_init(&k);
    cr_assert(!keys_pending(&k));
    cr_assert_eq(keys_flush(&k, ev, 4), 0, "nothing to flush");
    cr_assert_eq(keys_decode(&k, (const unsigned char *)"\x1b", 1, ev, 4,
                             NULL),
                 0);
    cr_assert(keys_pending(&k));
    cr_assert_eq(keys_flush(&k, ev, 0), 0, "cap 0 changes nothing");
    cr_assert(keys_pending(&k));
    cr_assert_eq(keys_flush(&k, ev, 4), 1);
    cr_assert_eq(ev[0].kind, KEYS_EV_KEY);
    cr_assert_eq(ev[0].key, KEYS_ESCAPE);
    cr_assert_eq(ev[0].phase, KEYS_PRESS);
    cr_assert_eq(ev[0].mods, 0);
    cr_assert(!keys_pending(&k));
    cr_assert_eq(keys_flush(&k, ev, 4), 0, "flushed once only");
    /* after the flush, a w is a w, not Alt-w */
    cr_assert_eq(keys_decode(&k, (const unsigned char *)"w", 1, ev, 4, NULL),
                 1);
    cr_assert_eq(ev[0].key, KEYS_CHAR);
    cr_assert_eq(ev[0].mods, 0);
}

Test(keys, flush_abandons_an_incomplete_sequence)
{
    static const char *const starts[] = {"\x1b[", "\x1bO", "\x1b[1;",
                                         "\x1b[1;5", "\x1b[?", "\x1b[["};
    for (size_t i = 0; i < sizeof starts / sizeof starts[0]; i++) {
        struct keys_event ev[4];
        struct keys k;
        size_t n = strlen(starts[i]);

        keys_init(&k);
        cr_assert_eq(keys_decode(&k, (const unsigned char *)starts[i], n, ev,
                                 4, NULL),
                     0);
        cr_assert(keys_pending(&k), "%zu pending", i);
        cr_assert_eq(keys_flush(&k, ev, 4), 0, "no event from %zu", i);
        cr_assert(!keys_pending(&k));
        /* the rest of it, arriving late, is plain text */
        cr_assert_eq(keys_decode(&k, (const unsigned char *)"C", 1, ev, 4,
                                 NULL),
                     1);
        cr_assert_eq(ev[0].key, KEYS_CHAR);
        cr_assert_eq(ev[0].ch, 'C');
    }
}

/* ---- cursor position reports --------------------------------------------------- */

Test(keys, cursor_position_reports)
{
    struct keys_event ev = ONE("\x1b[12;40R");

    cr_assert_eq(ev.kind, KEYS_EV_CPR, "a report, never a key");
    cr_assert_eq(ev.row, 12);
    cr_assert_eq(ev.col, 40);
    EXPECT("\x1b[12;40R", "cpr 12;40");
    EXPECT("\x1b[2;1R\x1b[65535;65535R", "cpr 2;1, cpr 65535;65535");
    EXPECT("a\x1b[3;7Rb", "a, cpr 3;7, b");
    /* the ambiguity: xterm's Ctrl-F3 is CSI 1;5R, and reads as a report
     * at row 1 (the server probes at rows >= 2) */
    EXPECT("\x1b[1;5R", "cpr 1;5");
    /* not reports: ignored */
    EXPECT("\x1b[0;5R\x1b[5;0R\x1b[;5R\x1b[5R\x1b[R", "");
    EXPECT("\x1b[65536;1R\x1b[1;99999999999R", "");
    EXPECT("\x1b[1;2;3R\x1b[1:2;3R\x1b[?12;40R\x1b[12;40 R", "");
}

/* ---- the kitty keyboard protocol ------------------------------------------------ */

Test(keys, kitty_flags_answer)
{
    struct keys_event ev = ONE("\x1b[?31u");

    cr_assert_eq(ev.kind, KEYS_EV_KITTY_FLAGS);
    cr_assert_eq(ev.flags, 31);
    EXPECT("\x1b[?0u\x1b[?1u\x1b[?u", "kitty-flags 0, kitty-flags 1, "
                                      "kitty-flags 0");
    EXPECT("\x1b[?256u\x1b[?1;2u\x1b[?1:2u\x1b[>1u\x1b[<u\x1b[=1;1u", "");
}

Test(keys, kitty_letters_press_repeat_release)
{
    EXPECT("\x1b[97u\x1b[97;1:1u\x1b[97;1:2u\x1b[97;1:3u",
           "a, a, a repeat, a release");
    struct keys_event ev = ONE("\x1b[119;1:3u");
    cr_assert_eq(ev.kind, KEYS_EV_KEY);
    cr_assert_eq(ev.key, KEYS_CHAR);
    cr_assert_eq(ev.ch, 'w');
    cr_assert_eq(ev.phase, KEYS_RELEASE);
    cr_assert_eq(ev.mods, 0);
    /* Shift applies to a-z; text and the shifted key win when present */
    EXPECT("\x1b[97;2u\x1b[97;2;65u\x1b[97;2:3u", "shift+A, shift+A, "
                                                   "shift+A release");
    EXPECT("\x1b[97;65u\x1b[97;66u", "caps+A, shift+caps+a");
    EXPECT("\x1b[49;2u\x1b[49:33;2u\x1b[49;2;33u", "shift+1, shift+!, "
                                                    "shift+!");
    EXPECT("\x1b[49:33u", "1"); /* shifted key without Shift: unused */
    EXPECT("\x1b[32u\x1b[119;3u", "space, alt+w");
    /* text-only events, and text that is no ASCII */
    EXPECT("\x1b[0;;65u", "A");
    EXPECT("\x1b[0;;229u\x1b[0u", "");
    EXPECT("\x1b[97;;229u", "a");           /* the key, then */
    EXPECT("\x1b[97;;97:98u", "a");         /* two code points: the key */
    EXPECT("\x1b[1089;;1089u", "");         /* Cyrillic: not ASCII */
    EXPECT("\x1b[1089;2;65u", "shift+A");   /* ... unless its text is */
}

Test(keys, kitty_ctrl_letters)
{
    EXPECT("\x1b[99;5u\x1b[108;5u\x1b[117;5u", "ctrl-c, ctrl-l, ctrl-u");
    EXPECT("\x1b[105;5u\x1b[109;5u", "ctrl-i, ctrl-m"); /* not Tab, Enter */
    EXPECT("\x1b[99;6u\x1b[99;7u", "shift+ctrl-c, alt+ctrl-c");
    EXPECT("\x1b[99;5:3u", "ctrl-c release");
    EXPECT("\x1b[1089::99;5u", "ctrl-c"); /* base layout key of Ctrl+С */
    EXPECT("\x1b[49;5u", "ctrl+1");
    struct keys_event ev = ONE("\x1b[99;5u");
    cr_assert_eq(ev.key, KEYS_CTRL);
    cr_assert_eq(ev.ch, 'c');
    cr_assert_eq(ev.mods, KEYS_MOD_CTRL);
}

Test(keys, kitty_named_keys)
{
    EXPECT("\x1b[13u\x1b[13;1:3u\x1b[13;2u", "enter, enter release, "
                                              "shift+enter");
    EXPECT("\x1b[9u\x1b[9;2u\x1b[127u\x1b[127;5:2u",
           "tab, shift+tab, backspace, ctrl+backspace repeat");
    EXPECT("\x1b[27u\x1b[27;1:2u\x1b[27;1:3u", "escape, escape repeat, "
                                               "escape release");
    EXPECT("\x1b[1;1:3A\x1b[1;1:2D\x1b[1;5:3C\x1b[1;2:1B",
           "up release, left repeat, ctrl+right release, shift+down");
    EXPECT("\x1b[3;1:3~\x1b[15;1:2~\x1b[1;1:3H\x1b[1;1:3F\x1b[1;1:3P",
           "delete release, f5 repeat, home release, end release, "
           "f1 release");
    /* the keypad: digits and operators as text, the rest as named keys */
    EXPECT("\x1b[57399u\x1b[57408u\x1b[57409u\x1b[57413u\x1b[57416u",
           "0, 9, ., +, ,");
    EXPECT("\x1b[57414u\x1b[57419;1:3u\x1b[57417u\x1b[57426u\x1b[57422u",
           "enter, up release, left, delete, page-down");
    /* keys we have no name for, and modifier keys on their own */
    EXPECT("\x1b[57376u\x1b[57358u\x1b[57441;2u\x1b[57427u\x1b[57427~"
           "\x1b[57428u",
           "");
}

Test(keys, kitty_nonsense_is_ignored)
{
    EXPECT("\x1b[97;1:4u\x1b[97;1:0:1u\x1b[97;258u", "");
    EXPECT("\x1b[97:65:97:1u\x1b[97;1;97;1u\x1b[99999999999u", "");
    EXPECT("\x1b[1114111u\x1b[1;1;65A\x1b[1:1A\x1b[3:1~", "");
    EXPECT("\x1b[97;257u", ""); /* nine modifier bits */
    EXPECT("\x1b[97;256u", "shift+alt+super+hyper+meta+caps+num+ctrl-a");
    EXPECT("\x1b[1114111;;65u", "A"); /* an unknown key with ASCII text */
}

/* ---- garbage ------------------------------------------------------------------- */

Test(keys, unknown_sequences_are_consumed_and_ignored)
{
    EXPECT("\x1b[?1;2c\x1b[>41;390;0c\x1b[<0;10;5M\x1b[<0;10;5m", "");
    EXPECT("\x1b[?5A\x1b[1 A\x1b[25~\x1b[99~\x1b[~\x1b[E\x1bOE\x1b[1;1w",
           "");
    EXPECT("\x1b[M\x1b[t\x1bO~", "");
    /* their bytes do not leak out as keys */
    EXPECT("\x1b[2~w\x1b[24;80Rs\x1b[<0;1;2Md", "insert, w, cpr 24;80, s, d");
}

Test(keys, broken_sequences_resynchronise)
{
    EXPECT("\x1b[1\x0c", "ctrl-l");      /* a control byte ends it */
    EXPECT("\x1b[\x03", "ctrl-c");
    EXPECT("\x1b[1\x7f", "backspace");
    EXPECT("\x1bO\r", "enter");
    EXPECT("\x1b[1;\x1b[C", "right");    /* ESC starts a new one */
    EXPECT("\x1b[1\xc3w", "w");          /* a high byte ends it */
    EXPECT("\x1b[[\x1b[[A", "f1");
    EXPECT("\x1b[[\rq", "enter, q");
}

Test(keys, sequence_length_is_bounded)
{
    char in[KEYS_SEQ_MAX + 16];
    size_t n = 0;

    /* KEYS_SEQ_MAX parameter bytes: still a key */
    in[n++] = 0x1b;
    in[n++] = '[';
    memset(in + n, '1', KEYS_SEQ_MAX - 2);
    n += KEYS_SEQ_MAX - 2;
    in[n++] = ';';
    in[n++] = '5';
    in[n++] = 'C';
    expect(in, n, false, "ctrl+right");
    /* one more: abandoned, and the rest is text (the byte over the limit
     * is dropped) */
    n = 0;
    in[n++] = 0x1b;
    in[n++] = '[';
    memset(in + n, '1', KEYS_SEQ_MAX + 1);
    n += KEYS_SEQ_MAX + 1;
    in[n++] = '2';
    in[n++] = 'C';
    in[n++] = 'w';
    expect(in, n, false, "2, C, w");
}

/* ---- a full output array --------------------------------------------------- */

Test(keys, full_output_stops_and_reports_consumed)
{
    const unsigned char *in = (const unsigned char *)"ww\x1b[Aqs\n";
    struct keys_event out[2];
    struct keys k;
    size_t used, got;

    keys_init(&k);
    got = keys_decode(&k, in, 8, out, 2, &used);
    cr_assert_eq(got, 2);
    cr_assert_eq(used, 2, "stops right after the byte that filled out");
    got = keys_decode(&k, in + 2, 6, out, 2, &used);
    cr_assert_eq(got, 2);
    cr_assert_eq(out[0].key, KEYS_UP);
    cr_assert_eq(out[1].ch, 'q');
    cr_assert_eq(used, 4, "the arrow's three bytes and q");
    got = keys_decode(&k, in + 6, 2, out, 2, &used);
    cr_assert_eq(got, 2);
    cr_assert_eq(out[0].ch, 's');
    cr_assert_eq(out[1].key, KEYS_ENTER);
    cr_assert_eq(used, 2, "room left: everything consumed");
}

Test(keys, zero_capacity_consumes_nothing)
{
    struct keys_event out[1];
    struct keys k;
    size_t used = 99;

    keys_init(&k);
    cr_assert_eq(keys_decode(&k, (const unsigned char *)"w", 1, out, 0, &used),
                 0);
    cr_assert_eq(used, 0);
    cr_assert_eq(keys_decode(&k, (const unsigned char *)"", 0, out, 1, &used),
                 0);
    cr_assert_eq(used, 0);
    cr_assert_eq(keys_decode(&k, (const unsigned char *)"w", 1, out, 1, NULL),
                 1, "consumed may be NULL");
}

static const char mixed[] =
    "w\x1b[A\x1bOD\x1b[1;5C.\x1b[2~,\x1b\x1b[B\x1bwq\r\n\x1b[<0;3;4M>"
    "\x1bOP<\x1b[24;80R\x0c\x1b[?1;2cS\x1b" "a\x1b[1\x03" "d\x1b[97;1:3u"
    "\x1b[?3u\x1b[99;5u\xc3\xa9\x1b[1;1:2A\x1b[[B\x1b[0;;65u\x1b";

Test(keys, mixed_stream)
{
    EXPECT(mixed, "w, up, left, ctrl+right, ., insert, ,, escape, down, "
                  "alt+w, q, enter, enter, >, f1, <, cpr 24;80, ctrl-l, S, "
                  "alt+a, ctrl-c, d, a release, kitty-flags 3, ctrl-c, "
                  "up repeat, f2, A");
    EXPECT_FLUSH(mixed, "w, up, left, ctrl+right, ., insert, ,, escape, "
                        "down, alt+w, q, enter, enter, >, f1, <, cpr 24;80, "
                        "ctrl-l, S, alt+a, ctrl-c, d, a release, "
                        "kitty-flags 3, ctrl-c, up repeat, f2, A, escape");
}

Test(keys, resuming_after_full_loses_nothing)
{
    struct keys_event whole[MAXE], part[MAXE];
    size_t n = sizeof mixed - 1, wn, cap;

    wn = run(mixed, n, n, false, false, whole);
    for (cap = 1; cap <= 3; cap++) {
        struct keys k;
        size_t pos = 0, pn = 0;

        keys_init(&k);
        while (pos < n) {
            size_t used;
            pn += keys_decode(&k, (const unsigned char *)mixed + pos,
                              n - pos, part + pn, cap, &used);
            pos += used;
        }
        cr_assert(pn == wn && memcmp(part, whole, wn * sizeof *whole) == 0,
                  "cap %zu", cap);
    }
}

/* ---- random bytes ---------------------------------------------------------- */

Test(keys, millions_of_random_bytes)
{
    enum { TOTAL = 4 << 20, CHUNK = 128 };
    static const unsigned char vocab[] =
        "\x1b\x1b[[[O;;::?0123456789ABCDHPRuZ~w";
    unsigned char in[CHUNK];
    struct keys_event out[CHUNK];
    uint64_t seed = 99;
    size_t done = 0;
    struct keys k;

    keys_init(&k);
    while (done < TOTAL) {
        size_t n = 1 + rng_xorshift64star(&seed) % CHUNK, i, used;
        size_t cap = rng_xorshift64star(&seed) % (CHUNK + 1), got;

        for (i = 0; i < n; i++) {
            uint64_t v = rng_xorshift64star(&seed);
            in[i] = (v & 1) ? (unsigned char)(v >> 8)
                            : vocab[(v >> 8) % (sizeof vocab - 1)];
        }
        got = keys_decode(&k, in, n, out, cap, &used);
        cr_assert_leq(got, cap);
        cr_assert_leq(got, used);
        cr_assert_leq(used, n);
        cr_assert(got == cap || used == n, "stopped early with room left");
        for (i = 0; i < got; i++)
            check_event(&out[i]);
        cr_assert_leq(k.len, KEYS_SEQ_MAX);
        if (rng_xorshift64star(&seed) % 8 == 0) {
            bool pending = keys_pending(&k);
            got = keys_flush(&k, out, 1);
            cr_assert(got == 0 || pending, "an event from nothing");
            if (got) {
                cr_assert_eq(out[0].key, KEYS_ESCAPE);
                check_event(&out[0]);
            }
            cr_assert(!keys_pending(&k));
        }
        done += used ? used : 1;
    }
}

/* ---- names ---------------------------------------------------------------- */

Test(keys, names)
{
    for (int kk = 0; kk < KEYS_KEY_COUNT; kk++)
        cr_assert_str_neq(keys_key_name((enum keys_key)kk), "?");
    cr_assert_str_eq(keys_key_name(KEYS_KEY_COUNT), "?");
    cr_assert_str_eq(keys_key_name(KEYS_PAGE_DOWN), "page-down");
    cr_assert_str_eq(keys_key_name(KEYS_F12), "f12");
    cr_assert_str_eq(keys_key_name(KEYS_KEY_NONE), "none");
}

Test(keys, event_str_bounds)
{
    struct keys_event ev = {.kind = KEYS_EV_KEY,
                            .key = KEYS_PAGE_DOWN,
                            .mods = 0xff,
                            .phase = KEYS_RELEASE};
    char buf[KEYS_EVENT_STR_MAX];
    size_t n = keys_event_str(&ev, buf, sizeof buf);

    cr_assert_str_eq(buf, "shift+alt+ctrl+super+hyper+meta+caps+num+"
                          "page-down release");
    cr_assert_eq(n, strlen(buf));
    cr_assert_lt(n, KEYS_EVENT_STR_MAX, "the longest fits");
    cr_assert_eq(keys_event_str(&ev, buf, 4), n, "the length, cut or not");
    cr_assert_str_eq(buf, "shi");
    buf[0] = 'x';
    cr_assert_eq(keys_event_str(&ev, buf, 0), n);
    cr_assert_eq(buf[0], 'x', "cap 0 writes nothing");
    ev = (struct keys_event){.kind = KEYS_EV_CPR, .row = 65535, .col = 65535};
    keys_event_str(&ev, buf, sizeof buf);
    cr_assert_str_eq(buf, "cpr 65535;65535");
    ev = (struct keys_event){.kind = 0};
    keys_event_str(&ev, buf, sizeof buf);
    cr_assert_str_eq(buf, "?");
    cr_assert_eq(sizeof(struct keys_event), 10, "no padding");
}

/* ---- compatibility: game actions ------------------------------------------- */

static void expect_actions(const char *in, size_t n,
                           const enum keys_action *want, size_t wn)
{
    enum keys_action got[MAXE];
    struct keys k;
    size_t used, gn;

    keys_init(&k);
    gn = keys_feed(&k, (const unsigned char *)in, n, got, MAXE, &used);
    cr_assert_eq(used, n);
    cr_assert(gn == wn && (wn == 0 || memcmp(got, want, wn * sizeof *want) ==
                                          0),
              "%zu actions, want %zu", gn, wn);
}

#define EXPECT_ACTIONS(s, ...)                                            \
    do {                                                                  \
        static const enum keys_action w_[] = {__VA_ARGS__};               \
        expect_actions((s), sizeof(s) - 1, w_, sizeof w_ / sizeof w_[0]); \
    } while (0)

Test(keys, compat_actions)
{
    static const char mapped[] = "wWsSaAdD,<.>rRqQ\x0c\x03";
    static const enum keys_action map[] = {
        KEYS_FORWARD,      KEYS_FORWARD,      KEYS_BACK,      KEYS_BACK,
        KEYS_TURN_LEFT,    KEYS_TURN_LEFT,    KEYS_TURN_RIGHT, KEYS_TURN_RIGHT,
        KEYS_STRAFE_LEFT,  KEYS_STRAFE_LEFT,  KEYS_STRAFE_RIGHT,
        KEYS_STRAFE_RIGHT, KEYS_REDRAW,       KEYS_REDRAW,    KEYS_QUIT,
        KEYS_QUIT,         KEYS_REDRAW,       KEYS_QUIT};

    for (unsigned c = 0; c < 256; c++) {
        char in[1] = {(char)c};
        const char *at = c ? memchr(mapped, (int)c, sizeof mapped - 1) : NULL;
        if (c == 0x1b)
            continue;
        if (at)
            expect_actions(in, 1, &map[at - mapped], 1);
        else
            expect_actions(in, 1, NULL, 0);
    }
    EXPECT_ACTIONS("\x1b[A\x1bOB\x1b[1;5C\x1bOD", KEYS_FORWARD, KEYS_BACK,
                   KEYS_TURN_RIGHT, KEYS_TURN_LEFT);
    /* kitty presses and repeats act, releases do not */
    EXPECT_ACTIONS("\x1b[119u\x1b[119;1:2u\x1b[119;1:3u\x1b[1;1:3A",
                   KEYS_FORWARD, KEYS_FORWARD);
    EXPECT_ACTIONS("\x1b\x1b[A\x1bw\x1b[24;80R\x1b[2~", KEYS_FORWARD,
                   KEYS_FORWARD);
    cr_assert_str_eq(keys_action_name(KEYS_FORWARD), "forward");
    cr_assert_str_eq(keys_action_name(KEYS_ACTION_COUNT), "?");
    for (int a = 0; a < KEYS_ACTION_COUNT; a++)
        cr_assert_str_neq(keys_action_name((enum keys_action)a), "?");
    cr_assert_leq(strlen(KEYS_HELP), 80);
}

Test(keys, compat_full_output)
{
    enum keys_action out[1];
    struct keys k;
    size_t used;

    keys_init(&k);
    /* x yields no action but a key: the array is not full after it */
    cr_assert_eq(keys_feed(&k, (const unsigned char *)"xwq", 3, out, 1, &used),
                 1);
    cr_assert_eq(used, 2);
    cr_assert_eq(out[0], KEYS_FORWARD);
    cr_assert_eq(keys_feed(&k, (const unsigned char *)"q", 1, out, 0, &used),
                 0);
    cr_assert_eq(used, 0);
}

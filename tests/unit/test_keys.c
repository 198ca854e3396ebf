/*
 * test_keys.c - the key decoder: every key in both cases, both arrow forms
 * with and without parameters, unknown sequences, stray ESCs, splits at
 * every byte boundary, a full output array, and random bytes.
 */
#include <criterion/criterion.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "../lib/rng.h"
#include "keys.h"

#define MAXA 256

/* Decode a whole string in one call with room for everything. */
static size_t decode(const char *s, size_t n, enum keys_action *out)
{
    struct keys k;
    size_t used = 0, got;

    keys_init(&k);
    got = keys_feed(&k, (const unsigned char *)s, n, out, MAXA, &used);
    cr_assert_eq(used, n, "everything is consumed when out has room");
    cr_assert_leq(got, n, "at most one action per byte");
    return got;
}

static void names(char *s, size_t cap, const enum keys_action *a, size_t n)
{
    size_t i, used = 0;

    s[0] = '\0';
    for (i = 0; i < n && used + 16 < cap; i++)
        used += (size_t)snprintf(s + used, cap - used, "%s%s", i ? " " : "",
                                 keys_action_name(a[i]));
}

static void expect_actions(const char *in, size_t n,
                           const enum keys_action *want, size_t wn)
{
    enum keys_action got[MAXA];
    char gs[512], ws[512];
    size_t gn = decode(in, n, got);

    names(gs, sizeof gs, got, gn);
    names(ws, sizeof ws, want, wn);
    cr_assert(gn == wn &&
                  (wn == 0 || memcmp(got, want, wn * sizeof *want) == 0),
              "input of %zu bytes: got [%s], want [%s]", n, gs, ws);
}

/* EXPECT("bytes", actions...) ; EXPECT_NONE("bytes") */
#define EXPECT(s, ...)                                                   \
    do {                                                                 \
        static const enum keys_action w_[] = {__VA_ARGS__};              \
        expect_actions((s), sizeof(s) - 1, w_, sizeof w_ / sizeof w_[0]); \
    } while (0)
#define EXPECT_NONE(s) expect_actions((s), sizeof(s) - 1, NULL, 0)

Test(keys, every_key_both_cases)
{
    static const struct {
        unsigned char c;
        enum keys_action a;
    } map[] = {
        {'w', KEYS_FORWARD},      {'W', KEYS_FORWARD},
        {'s', KEYS_BACK},         {'S', KEYS_BACK},
        {'a', KEYS_TURN_LEFT},    {'A', KEYS_TURN_LEFT},
        {'d', KEYS_TURN_RIGHT},   {'D', KEYS_TURN_RIGHT},
        {',', KEYS_STRAFE_LEFT},  {'<', KEYS_STRAFE_LEFT},
        {'.', KEYS_STRAFE_RIGHT}, {'>', KEYS_STRAFE_RIGHT},
        {'r', KEYS_REDRAW},       {'R', KEYS_REDRAW},
        {0x0c, KEYS_REDRAW},      /* Ctrl-L */
        {'q', KEYS_QUIT},         {'Q', KEYS_QUIT},
        {0x03, KEYS_QUIT},        /* Ctrl-C */
    };
    size_t i;

    for (i = 0; i < sizeof map / sizeof map[0]; i++) {
        char in[1] = {(char)map[i].c};
        expect_actions(in, 1, &map[i].a, 1);
    }
}

Test(keys, every_other_byte_is_ignored)
{
    static const char mapped[] = "wWsSaAdD,<.>rRqQ\x0c\x03";
    unsigned c;

    for (c = 0; c < 256; c++) {
        char in[2] = {(char)c, 0};
        if (c == 0x1b)
            continue; /* ESC starts a sequence: tested below */
        if (c != 0 && strchr(mapped, (int)c))
            continue;
        expect_actions(in, 1, NULL, 0);
    }
}

Test(keys, arrows_in_both_forms)
{
    EXPECT("\x1b[A", KEYS_FORWARD);
    EXPECT("\x1b[B", KEYS_BACK);
    EXPECT("\x1b[C", KEYS_TURN_RIGHT);
    EXPECT("\x1b[D", KEYS_TURN_LEFT);
    EXPECT("\x1bOA", KEYS_FORWARD);
    EXPECT("\x1bOB", KEYS_BACK);
    EXPECT("\x1bOC", KEYS_TURN_RIGHT);
    EXPECT("\x1bOD", KEYS_TURN_LEFT);
    EXPECT("\x1b[A\x1b[A\x1bOD", KEYS_FORWARD, KEYS_FORWARD, KEYS_TURN_LEFT);
}

Test(keys, arrows_with_parameters)
{
    EXPECT("\x1b[1;5C", KEYS_TURN_RIGHT); /* Ctrl-Right */
    EXPECT("\x1b[1;2A", KEYS_FORWARD);    /* Shift-Up */
    EXPECT("\x1b[1;3D", KEYS_TURN_LEFT);  /* Alt-Left */
    EXPECT("\x1b[5B", KEYS_BACK);
    EXPECT("\x1b[;B", KEYS_BACK);
    EXPECT("\x1bO5D", KEYS_TURN_LEFT);    /* old xterm Ctrl-Left */
}

Test(keys, unknown_sequences_are_consumed_and_ignored)
{
    EXPECT_NONE("\x1b[2~");          /* Insert */
    EXPECT_NONE("\x1b[3~");          /* Delete */
    EXPECT_NONE("\x1b[15~");         /* F5 */
    EXPECT_NONE("\x1b[H\x1b[F");     /* Home, End */
    EXPECT_NONE("\x1bOP\x1bOH");     /* F1, Home (SS3) */
    EXPECT_NONE("\x1b[?1;2c");       /* device attributes report */
    EXPECT_NONE("\x1b[<0;10;5M");    /* SGR mouse report */
    EXPECT_NONE("\x1b[24;80R");      /* cursor position report */
    EXPECT_NONE("\x1b[?5A");         /* private marker: not an arrow */
    EXPECT_NONE("\x1b[1 A");         /* intermediate byte: not an arrow */
    /* their bytes do not leak out as keys: [, digits, ~, final letters */
    EXPECT("\x1b[2~w\x1b[24;80Rs\x1b[<0;1;2Md", KEYS_FORWARD, KEYS_BACK,
           KEYS_TURN_RIGHT);
    EXPECT_NONE("\x1b[1;1w"); /* 'w' is a final byte here */
}

Test(keys, stray_escapes)
{
    EXPECT("\x1bw", KEYS_FORWARD);                 /* Alt-w: the w counts */
    EXPECT("\x1bx" "d", KEYS_TURN_RIGHT);          /* ESC x: x ignored */
    EXPECT("\x1b\x1b[A", KEYS_FORWARD);            /* ESC ESC [ A */
    EXPECT("\x1b\x1b\x1b" "OB", KEYS_BACK);
    EXPECT("\x1b\rq", KEYS_QUIT);
    EXPECT("\x1b\xff" "a", KEYS_TURN_LEFT);
    EXPECT("\x1b\x03", KEYS_QUIT);                 /* Ctrl-C after ESC */
    EXPECT_NONE("\x1b");                           /* waits for more */
}

Test(keys, stray_escape_across_feeds)
{
    enum keys_action got[4];
    struct keys k;

    keys_init(&k);
    cr_assert_eq(keys_feed(&k, (const unsigned char *)"\x1b", 1, got, 4, NULL),
                 0);
    cr_assert_eq(keys_feed(&k, (const unsigned char *)"w", 1, got, 4, NULL), 1);
    cr_assert_eq(got[0], KEYS_FORWARD);
}

Test(keys, broken_sequences_resynchronise)
{
    /* a control byte inside a sequence ends it and is decoded */
    EXPECT("\x1b[1\x0c", KEYS_REDRAW);
    EXPECT("\x1b[\x03", KEYS_QUIT);
    /* ESC inside a sequence starts a new one */
    EXPECT("\x1b[1;\x1b[C", KEYS_TURN_RIGHT);
    /* a high byte ends it */
    EXPECT("\x1b[1\xc3w", KEYS_FORWARD);
}

Test(keys, sequence_length_is_bounded)
{
    char in[64];
    size_t n;

    /* KEYS_SEQ_MAX parameter bytes: still an arrow */
    n = 0;
    in[n++] = 0x1b;
    in[n++] = '[';
    memset(in + n, '1', KEYS_SEQ_MAX);
    n += KEYS_SEQ_MAX;
    in[n++] = 'C';
    {
        static const enum keys_action w[] = {KEYS_TURN_RIGHT};
        expect_actions(in, n, w, 1);
    }
    /* one more: abandoned; the rest decodes as plain keys ('C' means
     * nothing, the w after it is forward) */
    n = 0;
    in[n++] = 0x1b;
    in[n++] = '[';
    memset(in + n, '1', KEYS_SEQ_MAX + 1);
    n += KEYS_SEQ_MAX + 1;
    in[n++] = 'C';
    in[n++] = 'w';
    {
        static const enum keys_action w[] = {KEYS_FORWARD};
        expect_actions(in, n, w, 1);
    }
}

/* ---- splits -------------------------------------------------------------- */

static const char mixed[] =
    "w\x1b[A\x1bOD\x1b[1;5C.\x1b[2~,\x1b\x1b[B\x1bwq\r\n\x1b[<0;3;4M>"
    "\x1bOP<\x1b[24;80R\x0c\x1b[?1;2cS\x1b" "a\x1b[1\x03" "d";

Test(keys, mixed_stream)
{
    EXPECT(mixed, KEYS_FORWARD, KEYS_FORWARD, KEYS_TURN_LEFT, KEYS_TURN_RIGHT,
           KEYS_STRAFE_RIGHT, KEYS_STRAFE_LEFT, KEYS_BACK, KEYS_FORWARD,
           KEYS_QUIT, KEYS_STRAFE_RIGHT, KEYS_STRAFE_LEFT, KEYS_REDRAW,
           KEYS_BACK, KEYS_TURN_LEFT, KEYS_QUIT, KEYS_TURN_RIGHT);
}

Test(keys, split_at_every_point_decodes_the_same)
{
    enum keys_action whole[MAXA], part[MAXA];
    size_t n = sizeof mixed - 1, wn, cut, i;
    struct keys k;

    wn = decode(mixed, n, whole);
    for (cut = 0; cut <= n; cut++) {
        size_t pn;

        keys_init(&k);
        pn = keys_feed(&k, (const unsigned char *)mixed, cut, part, MAXA, NULL);
        pn += keys_feed(&k, (const unsigned char *)mixed + cut, n - cut,
                        part + pn, MAXA - pn, NULL);
        cr_assert(pn == wn && memcmp(part, whole, wn * sizeof *whole) == 0,
                  "cut at %zu", cut);
    }
    /* byte by byte */
    keys_init(&k);
    for (i = 0, cut = 0; i < n; i++)
        cut += keys_feed(&k, (const unsigned char *)mixed + i, 1, part + cut,
                         MAXA - cut, NULL);
    cr_assert(cut == wn && memcmp(part, whole, wn * sizeof *whole) == 0);
}

Test(keys, every_arrow_form_split_everywhere)
{
    static const char *const forms[] = {
        "\x1b[A", "\x1bOA", "\x1b[1;5A", "\x1bO5A", "\x1b\x1b[A"};
    size_t f, cut;

    for (f = 0; f < sizeof forms / sizeof forms[0]; f++) {
        size_t n = strlen(forms[f]);
        for (cut = 0; cut <= n; cut++) {
            enum keys_action out[4];
            struct keys k;
            size_t got;

            keys_init(&k);
            got = keys_feed(&k, (const unsigned char *)forms[f], cut, out, 4,
                            NULL);
            cr_assert_eq(got, cut == n ? 1u : 0u, "form %zu cut %zu", f, cut);
            got += keys_feed(&k, (const unsigned char *)forms[f] + cut,
                             n - cut, out + got, 4 - got, NULL);
            cr_assert_eq(got, 1, "form %zu cut %zu", f, cut);
            cr_assert_eq(out[0], KEYS_FORWARD);
        }
    }
}

/* ---- a full output array ------------------------------------------------- */

Test(keys, full_output_stops_and_reports_consumed)
{
    const unsigned char *in = (const unsigned char *)"ww\x1b[Aqs\n";
    enum keys_action out[2];
    struct keys k;
    size_t used, got;

    keys_init(&k);
    got = keys_feed(&k, in, 8, out, 2, &used);
    cr_assert_eq(got, 2);
    cr_assert_eq(used, 2, "stops right after the byte that filled out");
    got = keys_feed(&k, in + 2, 6, out, 2, &used);
    cr_assert_eq(got, 2);
    cr_assert_eq(out[0], KEYS_FORWARD);
    cr_assert_eq(out[1], KEYS_QUIT);
    cr_assert_eq(used, 4, "the arrow's three bytes and q");
    got = keys_feed(&k, in + 6, 2, out, 2, &used);
    cr_assert_eq(got, 1);
    cr_assert_eq(out[0], KEYS_BACK);
    cr_assert_eq(used, 2, "room left: everything consumed");
}

Test(keys, zero_capacity_consumes_nothing)
{
    enum keys_action out[1];
    struct keys k;
    size_t used = 99;

    keys_init(&k);
    cr_assert_eq(keys_feed(&k, (const unsigned char *)"w", 1, out, 0, &used), 0);
    cr_assert_eq(used, 0);
    cr_assert_eq(keys_feed(&k, (const unsigned char *)"", 0, out, 1, &used), 0);
    cr_assert_eq(used, 0);
}

Test(keys, resuming_after_full_loses_nothing)
{
    enum keys_action whole[MAXA], part[MAXA];
    size_t n = sizeof mixed - 1, wn, cap;

    wn = decode(mixed, n, whole);
    for (cap = 1; cap <= 3; cap++) {
        struct keys k;
        size_t pos = 0, pn = 0;

        keys_init(&k);
        while (pos < n) {
            size_t used;
            pn += keys_feed(&k, (const unsigned char *)mixed + pos, n - pos,
                            part + pn, cap, &used);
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
    static const unsigned char vocab[] = "\x1b\x1b[[O;0123456789ABCD~w";
    unsigned char in[CHUNK];
    enum keys_action out[CHUNK];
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
        got = keys_feed(&k, in, n, out, cap, &used);
        cr_assert_leq(got, cap);
        cr_assert_leq(got, used);
        cr_assert_leq(used, n);
        cr_assert(got == cap || used == n, "stopped early with room left");
        for (i = 0; i < got; i++)
            cr_assert(out[i] > KEYS_NONE && out[i] < KEYS_ACTION_COUNT);
        cr_assert_leq(k.len, KEYS_SEQ_MAX);
        done += used ? used : 1;
    }
}

/* ---- names and help ----------------------------------------------------- */

Test(keys, names_and_help)
{
    int a;

    for (a = 0; a < KEYS_ACTION_COUNT; a++) {
        cr_assert_not_null(keys_action_name((enum keys_action)a));
        cr_assert_str_neq(keys_action_name((enum keys_action)a), "?");
    }
    cr_assert_str_eq(keys_action_name(KEYS_ACTION_COUNT), "?");
    cr_assert_str_eq(keys_action_name(KEYS_FORWARD), "forward");
    cr_assert_gt(strlen(KEYS_HELP), 0);
    cr_assert_leq(strlen(KEYS_HELP), 80);
}

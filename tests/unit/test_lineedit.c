/*
 * test_lineedit.c - the line editor (terminal/lineedit.h) behind the key
 * decoder, as the session uses it: every byte value after a typed "ab"
 * (each byte in its own read, and in one read with the rest), escape
 * sequences in the middle of a line (arrows, kitty key events and
 * releases, Alt-letters, cursor reports, bracketed paste markers), the same
 * result whatever the split, the cap, prefilled text and the view of a
 * narrow field.
 */
#include <criterion/criterion.h>

#include <string.h>

#include "keys.h"
#include "lineedit.h"

/* Feed bytes through a decoder into the editor, in reads of `chunk` bytes
 * (0: all at once), then flush the decoder as a paused input would.
 * Returns the last result other than IGNORED, and counts submits. */
static enum lineedit_result type(struct lineedit *e, struct keys *k,
                                 const char *in, size_t n, size_t chunk,
                                 int *submits, char submitted[][64])
{
    enum lineedit_result last = LINEEDIT_IGNORED;
    struct keys_event ev[512];
    size_t at = 0;
    while (at < n) {
        size_t len = chunk && chunk < n - at ? chunk : n - at;
        size_t got = keys_decode(k, (const unsigned char *)in + at, len, ev,
                                 512, NULL);
        for (size_t i = 0; i < got; i++) {
            enum lineedit_result r = lineedit_key(e, &ev[i]);
            if (r == LINEEDIT_SUBMIT && submits) {
                strcpy(submitted[(*submits)++], lineedit_text(e));
                lineedit_clear(e);
            }
            if (r != LINEEDIT_IGNORED)
                last = r;
        }
        at += len;
    }
    size_t got = keys_flush(k, ev, 1);
    for (size_t i = 0; i < got; i++) {
        enum lineedit_result r = lineedit_key(e, &ev[i]);
        if (r != LINEEDIT_IGNORED)
            last = r;
    }
    return last;
}

static void printable_only(const struct lineedit *e)
{
    const char *t = lineedit_text(e);
    cr_assert_eq(strlen(t), lineedit_len(e));
    for (size_t i = 0; t[i]; i++)
        cr_assert(t[i] >= 0x20 && t[i] <= 0x7e, "byte %02x in the line",
                  (unsigned char)t[i]);
}

Test(lineedit, every_byte_value)
{
    for (int split = 0; split < 2; split++) {
        for (int b = 0; b < 256; b++) {
            struct lineedit e;
            struct keys k;
            lineedit_init(&e, 40);
            keys_init(&k);
            char in[4] = {'a', 'b', (char)b, 0};
            type(&e, &k, in, 2, 0, NULL, NULL);
            enum lineedit_result r =
                type(&e, &k, in + 2, 1, split ? 1 : 0, NULL, NULL);
            printable_only(&e);
            const char *t = lineedit_text(&e);
            if (b >= 0x20 && b <= 0x7e) {
                char want[4] = {'a', 'b', (char)b, 0};
                cr_assert_str_eq(t, want, "byte %02x", b);
                cr_assert_eq(r, LINEEDIT_CHANGED);
            } else if (b == 0x7f || b == 0x08) {
                cr_assert_str_eq(t, "a", "byte %02x", b);
            } else if (b == 0x15) { /* Ctrl-U */
                cr_assert_str_eq(t, "", "byte %02x", b);
            } else if (b == '\r' || b == '\n') {
                cr_assert_eq(r, LINEEDIT_SUBMIT, "byte %02x", b);
                cr_assert_str_eq(t, "ab");
            } else if (b == 0x1b) { /* a lone Escape, once input pauses */
                cr_assert_eq(r, LINEEDIT_CANCEL);
                cr_assert_str_eq(t, "");
            } else {
                cr_assert_eq(r, LINEEDIT_IGNORED, "byte %02x", b);
                cr_assert_str_eq(t, "ab", "byte %02x", b);
            }
        }
    }
}

Test(lineedit, escape_sequences_inside_a_line)
{
    static const struct {
        const char *in, *want;
    } cases[] = {
        {"ab\x1b[Dcd", "abcd"},             /* Left */
        {"x\x1b[1;5Cy", "xy"},              /* Ctrl-Right */
        {"\x1bOAq", "q"},                   /* Up, SS3 */
        {"a\x1b[3~b", "ab"},                /* Delete */
        {"a\x1b[15~b", "ab"},               /* F5 */
        {"\x1b[97u\x1b[98;1:2u", "ab"},     /* kitty press, repeat */
        {"\x1b[97u\x1b[97;1:3u", "a"},      /* and a release */
        {"\x1b[97;2;65u", "A"},             /* kitty Shift-a */
        {"\x1b[97;5u", ""},                 /* kitty Ctrl-a */
        {"a\x1bxb", "ab"},                  /* Alt-x */
        {"a\x1b[12;40Rb", "ab"},            /* a cursor report */
        {"\x1b[200~paste\x1b[201~", "paste"}, /* bracketed paste markers */
        {"ab\x1b[127u", "a"},               /* kitty Backspace */
        {"abc\x7f\x7f\x7f\x7f", ""},        /* past the start */
        {"a\tb", "ab"},                     /* Tab */
        {"caf\xc3\xa9!", "caf!"},           /* UTF-8 never gets in */
        {"one\x15two", "two"},              /* Ctrl-U */
        {"a\x03\x01\x1a" "b", "ab"},        /* other Ctrl letters */
        {"a\x1b[" "111111111111111111111111111111111111111111111111111111111"
         "111111111111A", "a1111A"},        /* a sequence too long: the
                                             * decoder gives up after 64
                                             * bytes, the rest is text */
    };
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        size_t n = strlen(cases[c].in);
        for (size_t chunk = 0; chunk <= n; chunk++) {
            struct lineedit e;
            struct keys k;
            lineedit_init(&e, 64);
            keys_init(&k);
            type(&e, &k, cases[c].in, n, chunk, NULL, NULL);
            printable_only(&e);
            cr_assert_str_eq(lineedit_text(&e), cases[c].want,
                             "case %zu in reads of %zu", c, chunk);
        }
    }
}

Test(lineedit, lines_submitted_split_anywhere)
{
    const char *in = "hello\r\n\x1b[Dworld\x7f\x7f\x7f\x7f\x7f\x7f!\r"
                     "gg\x1b[A wp\n\x1b\x1b" "bye\x15" "ok\r";
    const char *want[] = {"hello", "", "!", "gg wp", "ok"};
    size_t n = strlen(in);
    for (size_t chunk = 0; chunk <= n; chunk++) {
        struct lineedit e;
        struct keys k;
        lineedit_init(&e, 32);
        keys_init(&k);
        char got[8][64];
        int subs = 0;
        type(&e, &k, in, n, chunk, &subs, got);
        cr_assert_eq(subs, 5, "reads of %zu: %d lines", chunk, subs);
        for (int i = 0; i < 5; i++)
            cr_assert_str_eq(got[i], want[i], "line %d, reads of %zu", i,
                             chunk);
    }
}

Test(lineedit, the_cap)
{
    struct lineedit e;
    struct keys k;
    lineedit_init(&e, 16);
    keys_init(&k);
    const char *in = "abcdefghijklmnopqrstuvwxyz";
    cr_assert_eq(type(&e, &k, in, 26, 1, NULL, NULL), LINEEDIT_FULL);
    cr_assert_str_eq(lineedit_text(&e), "abcdefghijklmnop");
    cr_assert_eq(type(&e, &k, "\x7fZ", 2, 0, NULL, NULL), LINEEDIT_CHANGED);
    cr_assert_str_eq(lineedit_text(&e), "abcdefghijklmnoZ");
    cr_assert_eq(lineedit_len(&e), 16);
    /* the cap is clamped */
    lineedit_init(&e, 0);
    cr_assert_eq(e.cap, 1);
    lineedit_init(&e, 100000);
    cr_assert_eq(e.cap, LINEEDIT_MAX);
    char many[LINEEDIT_MAX + 50];
    memset(many, 'x', sizeof many);
    keys_init(&k);
    type(&e, &k, many, sizeof many, 7, NULL, NULL);
    cr_assert_eq(lineedit_len(&e), LINEEDIT_MAX);
    printable_only(&e);
    /* prefilled text: printable characters, up to the cap */
    lineedit_init(&e, 8);
    cr_assert_eq(lineedit_set(&e, "brave-otter"), -1);
    cr_assert_str_eq(lineedit_text(&e), "brave-ot");
    cr_assert_eq(lineedit_set(&e, "a\x1b" "b\tc\xff"), -1);
    cr_assert_str_eq(lineedit_text(&e), "abc");
    cr_assert_eq(lineedit_set(&e, "ok"), 0);
    cr_assert_str_eq(lineedit_text(&e), "ok");
    cr_assert_eq(lineedit_set(&e, NULL), 0);
    cr_assert_str_eq(lineedit_text(&e), "");
    /* events that are no keys, and hand-made bad ones */
    struct keys_event ev = {.kind = KEYS_EV_CPR, .row = 1, .col = 1};
    cr_assert_eq(lineedit_key(&e, &ev), LINEEDIT_IGNORED);
    ev = (struct keys_event){.kind = KEYS_EV_KEY, .key = KEYS_CHAR,
                             .ch = 0x07};
    cr_assert_eq(lineedit_key(&e, &ev), LINEEDIT_IGNORED);
    ev.ch = 0xe9;
    cr_assert_eq(lineedit_key(&e, &ev), LINEEDIT_IGNORED);
    ev.ch = 'q';
    ev.mods = KEYS_MOD_SHIFT | KEYS_MOD_CAPS_LOCK;
    cr_assert_eq(lineedit_key(&e, &ev), LINEEDIT_CHANGED);
    ev.mods = KEYS_MOD_ALT;
    cr_assert_eq(lineedit_key(&e, &ev), LINEEDIT_IGNORED);
    ev.mods = 0;
    ev.phase = KEYS_RELEASE;
    cr_assert_eq(lineedit_key(&e, &ev), LINEEDIT_IGNORED);
    cr_assert_str_eq(lineedit_text(&e), "q");
}

Test(lineedit, the_view_of_a_narrow_field)
{
    struct lineedit e;
    lineedit_init(&e, 64);
    lineedit_set(&e, "0123456789");
    cr_assert_eq(lineedit_view(&e, 20), 0);
    cr_assert_eq(lineedit_view(&e, 11), 0); /* ten and the cursor */
    cr_assert_eq(lineedit_view(&e, 10), 1);
    cr_assert_eq(lineedit_view(&e, 4), 7);  /* "789" and the cursor */
    cr_assert_eq(lineedit_view(&e, 1), 10); /* the cursor alone */
    cr_assert_eq(lineedit_view(&e, 0), 10);
    lineedit_clear(&e);
    cr_assert_eq(lineedit_view(&e, 1), 0);
}

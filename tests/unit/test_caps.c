/*
 * test_caps.c - what a terminal shows, from its names, the environment and
 * the UTF-8 probe (terminal/caps.c), against the table of docs/telnet.md.
 */
#include <criterion/criterion.h>
#include <string.h>

#include "caps.h"

/* The caps after the names, in order. */
static struct caps of(const char *const *names, int n)
{
    struct caps c;
    caps_init(&c);
    for (int i = 0; i < n; i++)
        caps_add_name(&c, names[i]);
    return c;
}

#define CAPS_OF(...) \
    of((const char *const[]){__VA_ARGS__}, \
       (int)(sizeof((const char *const[]){__VA_ARGS__}) / sizeof(char *)))

Test(caps, the_table)
{
    const struct {
        const char *name;
        enum look look;
    } rows[] = {
        {"XTERM-256COLOR", LOOK_256}, {"xterm-256color", LOOK_256},
        {"XTERM", LOOK_256},          {"XTERM-KITTY", LOOK_256},
        {"PUTTY", LOOK_256},          {"MUDLET", LOOK_256},
        {"TINTIN++", LOOK_256},       {"TMUX-256COLOR", LOOK_256},
        {"SCREEN-256COLOR", LOOK_256}, {"XTERM-DIRECT", LOOK_TRUECOLOR},
        {"ANSI-TRUECOLOR", LOOK_TRUECOLOR}, {"FOO-24BIT", LOOK_TRUECOLOR},
        {"ANSI", LOOK_ANSI16},        {"LINUX", LOOK_ANSI16},
        {"RXVT-UNICODE", LOOK_ANSI16}, {"XTERM-16COLOR", LOOK_256},
        {"VT100-COLOR", LOOK_ANSI16}, {"VT100", LOOK_SEED},
        {"DUMB", LOOK_SEED},          {"UNKNOWN", LOOK_SEED},
        {"", LOOK_SEED},              {"SCREEN", LOOK_SEED},
    };
    for (size_t i = 0; i < sizeof rows / sizeof rows[0]; i++) {
        struct caps c = CAPS_OF(rows[i].name);
        cr_assert_eq(caps_look(&c), rows[i].look, "%s: %s", rows[i].name,
                     look_name(caps_look(&c)));
        cr_assert_eq(c.utf8, CAPS_UTF8_UNKNOWN, "%s", rows[i].name);
    }
    struct caps none;
    caps_init(&none);
    cr_assert_eq(caps_look(&none), LOOK_SEED, "no answer: the seed");
}

Test(caps, mtts_bits_and_several_names)
{
    /* TinTin++: 2825 = 2048 + 512 + 256 + 8 + 1: truecolour, no UTF-8 bit */
    struct caps c = CAPS_OF("TINTIN++", "XTERM-256COLOR", "MTTS 2825");
    cr_assert_eq(caps_look(&c), LOOK_TRUECOLOR);
    cr_assert_eq(c.utf8, CAPS_UTF8_UNKNOWN);
    c = CAPS_OF("MTTS 5"); /* ANSI + UTF-8 */
    cr_assert_eq(caps_look(&c), LOOK_ANSI16);
    cr_assert_eq(c.utf8, CAPS_UTF8_YES);
    c = CAPS_OF("MTTS 13");
    cr_assert_eq(caps_look(&c), LOOK_256);
    c = CAPS_OF("MTTS x", "MTTS -4", "MTTS 4x", "MTTS");
    cr_assert_eq(caps_look(&c), LOOK_SEED, "bad MTTS bits say nothing");
    cr_assert_eq(c.utf8, CAPS_UTF8_UNKNOWN);
    /* the most any name says */
    c = CAPS_OF("XTERM-DIRECT", "VT100");
    cr_assert_eq(caps_look(&c), LOOK_TRUECOLOR);
}

Test(caps, environment)
{
    struct caps c;
    caps_init(&c);
    caps_add_name(&c, "xterm-256color");
    caps_add_env(&c, "truecolor", NULL, NULL, "en_US.UTF-8");
    cr_assert_eq(caps_look(&c), LOOK_TRUECOLOR);
    cr_assert_eq(c.utf8, CAPS_UTF8_YES);
    caps_init(&c);
    caps_add_env(&c, "24bit", "C", NULL, "en_US.UTF-8");
    cr_assert_eq(caps_look(&c), LOOK_TRUECOLOR);
    cr_assert_eq(c.utf8, CAPS_UTF8_NO, "LC_ALL wins over LANG");
    caps_init(&c);
    caps_add_env(&c, "yes", "", "C.utf8", "C");
    cr_assert_eq(caps_look(&c), LOOK_SEED);
    cr_assert_eq(c.utf8, CAPS_UTF8_YES, "an empty LC_ALL is unset");
    caps_init(&c);
    caps_add_env(&c, NULL, NULL, NULL, NULL);
    cr_assert_eq(c.utf8, CAPS_UTF8_UNKNOWN);
}

Test(caps, what_the_encoder_may_send)
{
    struct caps c = CAPS_OF("XTERM-256COLOR");
    struct encode_caps e = caps_encode(&c, LOOK_TRUECOLOR);
    cr_assert_eq(e.depth, COLOR_DEPTH_256, "never more than it shows");
    cr_assert_not(e.utf8, "UTF-8 only when known");
    e = caps_encode(&c, LOOK_ANSI16);
    cr_assert_eq(e.depth, COLOR_DEPTH_16);
    e = caps_encode(&c, LOOK_SEED);
    cr_assert_eq(e.depth, COLOR_DEPTH_8);
    c.utf8 = CAPS_UTF8_YES;
    cr_assert(caps_encode(&c, LOOK_256).utf8);
}

Test(caps, utf8_probe)
{
    unsigned char mem[64];
    struct buf b = buf_over(mem, sizeof mem);
    struct caps_probe p;
    cr_assert_eq(caps_probe_start(&p, &b), 0);
    cr_assert_eq(b.len, CAPS_PROBE_LEN);
    cr_assert(memcmp(mem, "\x1b[2;1H\x1b[6n\xe2\x96\x80\x1b[6n", b.len) == 0);
    struct buf small = buf_over(mem, CAPS_PROBE_LEN - 1);
    cr_assert_eq(caps_probe_start(&p, &small), -1);
    cr_assert_eq(small.len, 0);

    /* one column: UTF-8 */
    struct caps c;
    caps_init(&c);
    b.len = 0;
    cr_assert_eq(caps_probe_start(&p, &b), 0);
    cr_assert_not(caps_probe_answer(&p, &c, 1, 2), "row 1: F3, not ours");
    cr_assert_not(caps_probe_answer(&p, &c, CAPS_PROBE_ROW, 1));
    cr_assert(caps_probe_answer(&p, &c, CAPS_PROBE_ROW, 2));
    cr_assert_eq(c.utf8, CAPS_UTF8_YES);
    cr_assert_not(caps_probe_answer(&p, &c, CAPS_PROBE_ROW, 9), "done");
    /* three columns (three Latin-1 characters): no UTF-8 */
    caps_init(&c);
    b.len = 0;
    cr_assert_eq(caps_probe_start(&p, &b), 0);
    caps_probe_answer(&p, &c, CAPS_PROBE_ROW, 1);
    cr_assert(caps_probe_answer(&p, &c, CAPS_PROBE_ROW, 4));
    cr_assert_eq(c.utf8, CAPS_UTF8_NO);
    /* two columns (a wide half block in a CJK terminal): no */
    caps_init(&c);
    b.len = 0;
    cr_assert_eq(caps_probe_start(&p, &b), 0);
    caps_probe_answer(&p, &c, CAPS_PROBE_ROW, 1);
    cr_assert(caps_probe_answer(&p, &c, CAPS_PROBE_ROW, 3));
    cr_assert_eq(c.utf8, CAPS_UTF8_NO);
}

/* REP and ICH/DCH: from the first name only, and only for names whose
 * terminals all have them (caps.h, docs/telnet.md). */
Test(caps, optional_controls)
{
    const struct {
        const char *name;
        bool rep, ich_dch;
    } rows[] = {
        {"XTERM-KITTY", true, true},     {"xterm-kitty", true, true},
        {"ALACRITTY", true, true},       {"XTERM-256COLOR", false, true},
        {"XTERM", false, true},          {"XTERM-DIRECT", false, true},
        {"TMUX-256COLOR", false, true},  {"SCREEN-256COLOR", false, true},
        {"SCREEN", false, true},         {"LINUX", false, true},
        {"PUTTY", false, true},          {"PUTTY-256COLOR", false, true},
        {"RXVT-UNICODE-256COLOR", false, true}, {"VTE-256COLOR", false, true},
        {"KONSOLE-256COLOR", false, true}, {"ST-256COLOR", false, true},
        {"VT220", false, true},          {"VT100", false, false},
        {"ANSI", false, false},          {"DUMB", false, false},
        {"TINTIN++", false, false},      {"MUDLET", false, false},
        {"MTTS 2825", false, false},     {"UNKNOWN", false, false},
        {"", false, false},              {"XTERMINATOR", false, false},
        {"STERM", false, false},         {"SCREEN.XTERM-256COLOR", false, false},
    };
    for (size_t i = 0; i < sizeof rows / sizeof rows[0]; i++) {
        struct caps c = CAPS_OF(rows[i].name);
        cr_assert_eq(c.rep, rows[i].rep, "%s: rep", rows[i].name);
        cr_assert_eq(c.ich_dch, rows[i].ich_dch, "%s: ich/dch", rows[i].name);
        struct encode_caps e = caps_encode(&c, LOOK_256);
        cr_assert(e.rep == c.rep && e.ich_dch == c.ich_dch, "%s",
                  rows[i].name);
    }
    struct caps none;
    caps_init(&none);
    cr_assert(!none.rep && !none.ich_dch, "no name: none");
    /* the first name decides: a MUD client's second name adds nothing */
    struct caps c = CAPS_OF("TINTIN++", "XTERM-KITTY", "MTTS 2825");
    cr_assert(!c.rep && !c.ich_dch);
    c = CAPS_OF("XTERM-KITTY", "XTERM", "VT100");
    cr_assert(c.rep && c.ich_dch);
}

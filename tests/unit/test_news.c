/*
 * test_news.c - the message stack (play/news.h): chat made printable for
 * every byte value (only 0x20..0x7e survive, checked against the range
 * written out here, not against the code's own test), the 100-character
 * cap counted after the cleaning, empty lines, the stack of four, join
 * and leave lines coalesced once a second, lines going when their time is
 * up, and the history of the last five chat lines a joiner is shown.
 */
#include <criterion/criterion.h>

#include <stdio.h>
#include <string.h>

#include "news.h"

static struct map map;
static struct world world;

static void setup(void)
{
    static const char text[] = "5 3\n#####\n#...#\n#####\n";
    char err[MAP_ERR_MAX];
    cr_assert_eq(map_parse(&map, "t", text, strlen(text), err, sizeof err), 0,
                 "%s", err);
    struct world_config cfg;
    world_config_default(&cfg);
    cfg.capacity = 4;
    cr_assert_eq(world_init(&world, &map, &cfg), 0);
}

static void teardown(void)
{
    world_free(&world);
    map_free(&map);
}

TestSuite(news, .init = setup, .fini = teardown);

/* The newest line on the stack. */
static const char *newest(const struct news *n)
{
    cr_assert_gt(n->n, 0, "the stack is empty");
    return n->lines[n->n - 1].text;
}

Test(news, chat_keeps_only_printable_ascii_for_every_byte)
{
    for (int b = 1; b < 256; b++) {
        struct news n;
        news_init(&n, &world);
        char text[4] = {'a', (char)b, 'z', 0};
        cr_assert_eq(news_chat(&n, "alice", 0, text, 0), 0);
        char want[32];
        if (b >= 0x20 && b <= 0x7e)
            snprintf(want, sizeof want, "alice: a%cz", b);
        else
            snprintf(want, sizeof want, "alice: az");
        cr_assert_str_eq(newest(&n), want, "byte %02x", b);
    }
    /* all of them in one line, in order: the 95 printable ones are left */
    char all[256], want[128];
    int k = 0;
    for (int b = 1; b < 256; b++)
        all[b - 1] = (char)b;
    all[255] = 0;
    k = snprintf(want, sizeof want, "alice: ");
    for (int b = 0x20; b <= 0x7e; b++)
        want[k++] = (char)b;
    want[k] = 0;
    struct news n;
    news_init(&n, &world);
    cr_assert_eq(news_chat(&n, "alice", 0, all, 0), 0);
    cr_assert_str_eq(newest(&n), want);
    /* an escape sequence loses its ESC and BEL, nothing else */
    cr_assert_eq(news_chat(&n, "bob", 1, "hi \x1b[2J\x1b]0;pwn\x07 \xff there",
                           0),
                 0);
    cr_assert_str_eq(newest(&n), "bob: hi [2J]0;pwn  there");
}

Test(news, chat_is_capped_at_100_characters_after_cleaning)
{
    char text[400], want[200];
    struct news n;
    news_init(&n, &world);
    memset(text, 'x', 150);
    text[150] = 0;
    cr_assert_eq(news_chat(&n, "alice", 0, text, 0), 0);
    snprintf(want, sizeof want, "alice: %.100s", text);
    cr_assert_str_eq(newest(&n), want);
    cr_assert_eq(strlen(newest(&n)), strlen("alice: ") + 100);
    /* control bytes do not count against the cap */
    memset(text, '\x07', 200);
    memset(text + 200, 'y', 100);
    text[300] = 'z';
    text[301] = 0;
    cr_assert_eq(news_chat(&n, "alice", 0, text, 0), 0);
    memset(want, 0, sizeof want);
    snprintf(want, sizeof want, "alice: %.100s", text + 200);
    cr_assert_str_eq(newest(&n), want);
    /* exactly 100 stays whole */
    memset(text, 'w', 100);
    text[100] = 0;
    cr_assert_eq(news_chat(&n, "alice", 0, text, 0), 0);
    snprintf(want, sizeof want, "alice: %.100s", text);
    cr_assert_str_eq(newest(&n), want);
}

Test(news, a_line_left_empty_is_no_line)
{
    struct news n;
    news_init(&n, &world);
    unsigned seq = n.seq;
    cr_assert_eq(news_chat(&n, "alice", 0, "", 0), -1);
    cr_assert_eq(news_chat(&n, "alice", 0, "   ", 0), -1);
    cr_assert_eq(news_chat(&n, "alice", 0, "\x1b\x07\x01\xff\x80", 0), -1);
    cr_assert_eq(news_chat(&n, "alice", 0, " \x1b \x7f ", 0), -1);
    cr_assert_eq(n.n, 0);
    cr_assert_eq(n.n_history, 0);
    cr_assert_eq(n.seq, seq, "nothing said, and the stack changed");
}

Test(news, chat_lines_carry_the_name_colour_and_the_stack_keeps_four)
{
    struct news n;
    news_init(&n, &world);
    for (int i = 1; i <= 6; i++) {
        char t[16];
        snprintf(t, sizeof t, "m%d", i);
        unsigned seq = n.seq;
        cr_assert_eq(news_chat(&n, "carol", 2, t, i), 0);
        cr_assert_neq(n.seq, seq, "the stack changed unseen");
    }
    cr_assert_eq(n.n, NEWS_LINES);
    cr_assert_eq(NEWS_LINES, 4);
    for (int i = 0; i < 4; i++) {
        char want[32];
        snprintf(want, sizeof want, "carol: m%d", i + 3);
        cr_assert_str_eq(n.lines[i].text, want);
        const struct hud_message *m = &news_messages(&n)[i];
        cr_assert_str_eq(m->text, want);
        cr_assert_eq(m->colour, 2);
        cr_assert_eq(m->name_len, 5);
    }
}

Test(news, joins_and_leaves_in_one_second_make_one_line_each)
{
    static const struct {
        int n;
        const char *want;
    } cases[] = {
        {1, "ann joined"},
        {2, "ann and bea joined"},
        {3, "ann, bea and cy joined"},
        {4, "ann, bea, cy and 1 more joined"},
        {7, "ann, bea, cy and 4 more joined"},
    };
    static const char *const names[] = {"ann", "bea", "cy", "dee",
                                        "eve", "flo", "gus"};
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        struct news n;
        news_init(&n, &world);
        for (int i = 0; i < cases[c].n; i++)
            news_joined(&n, names[i]);
        cr_assert_eq(n.n, 0, "announced before the second");
        news_second(&n, &world, 1);
        cr_assert_eq(n.n, 1, "%d joins: %d lines", cases[c].n, n.n);
        cr_assert_str_eq(newest(&n), cases[c].want);
        cr_assert_eq(n.lines[0].colour, -1);
        news_second(&n, &world, 2);
        cr_assert_eq(n.n, 1, "announced twice");
    }
    /* joins and leaves in the same second: a line each, joins first */
    struct news n;
    news_init(&n, &world);
    news_joined(&n, "ann");
    news_left(&n, "bea");
    news_left(&n, "cy");
    news_second(&n, &world, 10);
    cr_assert_eq(n.n, 2);
    cr_assert_str_eq(n.lines[0].text, "ann joined");
    cr_assert_str_eq(n.lines[1].text, "bea and cy left");
    /* they go after four seconds, on the second they are due */
    news_second(&n, &world, 13);
    cr_assert_eq(n.n, 2);
    unsigned seq = n.seq;
    news_second(&n, &world, 14);
    cr_assert_eq(n.n, 0);
    cr_assert_neq(n.seq, seq);
}

Test(news, the_players_online_change_once_a_second)
{
    struct news n;
    news_init(&n, &world);
    cr_assert_eq(n.online, 0);
    unsigned roster = n.roster_seq;
    cr_assert_geq(world_join(&world), 0);
    cr_assert_eq(n.online, 0, "shown before the second");
    news_second(&n, &world, 1);
    cr_assert_eq(n.online, 1);
    cr_assert_neq(n.roster_seq, roster);
    roster = n.roster_seq;
    news_second(&n, &world, 2);
    cr_assert_eq(n.roster_seq, roster, "no change, and the roster moved");
}

Test(news, a_joiner_gets_the_last_five_chat_lines)
{
    struct news n;
    news_init(&n, &world);
    cr_assert_eq(news_chat(&n, "ann", 0, "first", 0), 0);
    cr_assert_eq(n.n_history, 1);
    cr_assert_str_eq(n.history[0].text, "ann: first");
    news_init(&n, &world);
    for (int i = 1; i <= 7; i++) {
        char t[16];
        snprintf(t, sizeof t, "m%d", i);
        cr_assert_eq(news_chat(&n, i % 2 ? "ann" : "bo", i % 2 ? 0 : 1, t, i),
                     0);
        news_joined(&n, "x1"); /* other lines do not enter the history */
        news_second(&n, &world, i + 0.5);
    }
    cr_assert_eq(NEWS_HISTORY, 5);
    cr_assert_eq(n.n_history, 5);
    for (int k = 0; k < 5; k++) {
        int i = k + 3;
        char want[32];
        snprintf(want, sizeof want, "%s: m%d", i % 2 ? "ann" : "bo", i);
        cr_assert_str_eq(n.history[k].text, want, "history %d", k);
        cr_assert_eq(n.history[k].colour, i % 2 ? 0 : 1);
        cr_assert_eq(n.history[k].name_len, i % 2 ? 3 : 2);
    }
    /* chat lines stay eight seconds on the stack, the history keeps them */
    news_second(&n, &world, 100);
    cr_assert_eq(n.n, 0);
    cr_assert_eq(n.n_history, 5);
}

/*
 * test_game.c - names, chat, the shooting game and bots over loopback, seen
 * through the clients' screens (libvterm) and, for chat, the bytes the
 * server sent them.
 *
 * Names: two clients name themselves, the others see them join, a third
 * asking for a name taken is told why and picks another.  Chat: a line
 * holding an escape sequence, control bytes and 0xFF reaches the other
 * player as its printable characters only, and no byte of it outside
 * printable ASCII is in the other's stream; the sixth line within ten
 * seconds is refused, to the sender alone.  The game, in the corridor of
 * tests/integration/maps/corridor.map where the first two players spawn
 * facing each other: A fires, scores, B sees who hit it and respawns.
 * Bots: --bots 3 with one client shows Online=4 and the bots walking on
 * its minimap (in the small room of tests/integration/maps/box.map, all of
 * which the minimap shows).
 */
#include <criterion/criterion.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../lib/tclient.h"

#define ROOM "tests/integration/maps/room.map"
#define CORRIDOR "tests/integration/maps/corridor.map"
#define BOX "tests/integration/maps/box.map"

static struct tserver srv;

static void start(const char *const *flags)
{
    cr_assert_eq(tserver_start(&srv, flags), 0, "server did not start:\n%s",
                 srv.log ? srv.log : "");
}

static void stop_clean(void)
{
    cr_assert_eq(tserver_stop(&srv, SIGTERM, 5000), 0,
                 "server did not exit cleanly");
}

/* Connect a telnet client of w x h that answers the name prompt with
 * `name`, and wait for its first game frame. */
static void join_as(struct tclient *c, const char *name, int w, int h)
{
    cr_assert_eq(tclient_connect(c, srv.port, TCLIENT_TELNET, w, h, 0), 0);
    c->name = name;
    cr_assert(tclient_wait_text(c, "Online=", 5000), "%s never got in",
              name);
}

/* Pump a and b in turn for ms milliseconds (a client that is not read
 * stalls its frames). */
static void pump_both(struct tclient *a, struct tclient *b, int ms)
{
    int64_t end = tclient_now_ms() + ms;
    while (tclient_now_ms() < end) {
        tclient_pump(a, 20);
        tclient_pump(b, 20);
    }
}

/* Whether the n bytes at p hold the k bytes of needle. */
static bool holds(const unsigned char *p, size_t n, const char *needle,
                  size_t k)
{
    for (size_t i = 0; i + k <= n; i++)
        if (memcmp(p + i, needle, k) == 0)
            return true;
    return false;
}

/* The screen row holding needle, into row (n bytes), or NULL. */
static const char *row_with(const struct tclient *c, const char *needle,
                            char *row, size_t n)
{
    for (int y = 0; y < c->h; y++)
        if (strstr(tclient_row(c, y, row, n), needle))
            return row;
    return NULL;
}

Test(game, names_joins_and_a_name_taken, .timeout = 60)
{
    static const char *const flags[] = {"--map", ROOM, NULL};
    start(flags);
    struct tclient ab[2], c;
    join_as(&ab[0], "alice", 80, 24);
    join_as(&ab[1], "bob", 80, 24);
    cr_assert(tclient_wait_all(ab, 2, "Online=2", 5000));
    cr_assert(tclient_wait_text(&ab[0], "bob joined", 3000),
              "alice never saw bob join");

    /* a third asks for alice, in other case: refused with the reason */
    cr_assert_eq(tclient_connect(&c, srv.port, TCLIENT_TELNET, 80, 24, 0), 0);
    c.manual_name = true;
    cr_assert(tclient_wait_text(&c, "Name: ", 5000), "no name prompt");
    tclient_send_str(&c, "Alice\r");
    cr_assert(tclient_wait_text(&c, "Alice: taken by another player", 3000),
              "no reason for the refusal");
    cr_assert(tclient_screen_has(&c, "Name: "), "the prompt went");
    cr_assert_not(tclient_screen_has(&c, "Online="), "got in as Alice");
    tclient_send_str(&c, "carol\r");
    cr_assert(tclient_wait_text(&c, "Online=3", 5000), "carol never got in");
    cr_assert(tclient_wait_all(ab, 2, "carol joined", 3000),
              "the others never saw carol join");
    tserver_read_log(&srv);
    cr_assert(strstr(srv.log, "name=alice") && strstr(srv.log, "name=bob") &&
              strstr(srv.log, "name=carol"), "names not in the log");
    cr_assert_null(strstr(srv.log, "name=Alice"));
    tclient_close(&ab[0]);
    tclient_close(&ab[1]);
    tclient_close(&c);
    stop_clean();
}

Test(game, chat_reaches_others_as_printable_characters_only, .timeout = 60)
{
    static const char *const flags[] = {"--map", ROOM, NULL};
    start(flags);
    struct tclient a, b;
    join_as(&a, "alice", 100, 30);
    join_as(&b, "bob", 100, 30);
    pump_both(&a, &b, 300);
    static unsigned char seen[1 << 20];
    b.capture = seen;
    b.capture_cap = sizeof seen;
    uint64_t high = b.high_bytes;

    /* T opens the line; the text with a clear-screen, a title-setting OSC
     * ended by BEL, and a 0xFF data byte (IAC IAC on the wire) */
    tclient_send_str(&a, "t");
    cr_assert(tclient_wait_text(&a, "Say: ", 3000), "no chat line opened");
    static const char text[] = "hi \x1b[2J\x1b]0;pwn\x07 \xff\xff there\r";
    tclient_send(&a, text, sizeof text - 1);
    /* What is left printable: ESC [ 2 J is one key sequence (nothing
     * typed), ESC ] an Alt-] (not text), BEL and 0xFF nothing. */
    const char *want = "alice: hi 0;pwn  there";
    cr_assert(tclient_wait_text(&b, "alice: hi", 3000),
              "bob never saw the line");
    pump_both(&a, &b, 300);

    /* B's bytes since: none A chose outside printable ASCII */
    cr_assert_gt(b.capture_len, 0);
    cr_assert_lt(b.capture_len, b.capture_cap);
    cr_assert_eq(b.high_bytes, high, "bytes 0x80..0xff reached bob");
    cr_assert_not(holds(seen, b.capture_len, "\x07", 1), "a BEL reached bob");
    cr_assert_not(holds(seen, b.capture_len, "\x1b]", 2),
                  "an OSC reached bob");
    cr_assert_not(holds(seen, b.capture_len, "\x1b[2J", 4),
                  "a clear reached bob");
    /* and the screens show the printable rest, alone on its row */
    cr_assert(tclient_wait_text(&a, want, 3000), "alice never saw it");
    char row[256];
    cr_assert_not_null(row_with(&b, want, row, sizeof row), "bob sees '%s'",
                       row_with(&b, "alice: hi", row, sizeof row));
    const char *at = strstr(row, want);
    cr_assert(at > row && at[-1] == ' ' && at[strlen(want)] == ' ',
              "more on the row: '%s'", row);
    b.capture = NULL;
    tserver_read_log(&srv);
    cr_assert(strstr(srv.log, "name=alice: hi 0;pwn  there\n"),
              "the log holds another line");
    tclient_close(&a);
    tclient_close(&b);
    stop_clean();
}

Test(game, the_sixth_chat_line_in_ten_seconds_is_refused, .timeout = 60)
{
    static const char *const flags[] = {"--map", ROOM, NULL};
    start(flags);
    struct tclient a, b;
    join_as(&a, "alice", 100, 30);
    join_as(&b, "bob", 100, 30);
    for (int i = 1; i <= 6; i++) {
        char line[32];
        snprintf(line, sizeof line, "tmsg%d\r", i);
        tclient_send_str(&a, line);
        pump_both(&a, &b, 100);
    }
    cr_assert(tclient_wait_text(&a, "not sent: at most 5 lines in 10 s", 3000),
              "alice was not told");
    cr_assert(tclient_wait_text(&b, "alice: msg5", 3000));
    pump_both(&a, &b, 500);
    cr_assert_not(tclient_screen_has(&b, "msg6"), "the sixth line went out");
    cr_assert_not(tclient_screen_has(&a, "alice: msg6"));
    cr_assert_not(tclient_screen_has(&b, "not sent"),
                  "bob saw alice's refusal");
    tclient_close(&a);
    tclient_close(&b);
    stop_clean();
}

/* The score, hits and deaths of `name` in c's Tab list (a row with the
 * name and three numbers after it: not a tag or a kill line); false if
 * absent. */
static bool listed(const struct tclient *c, const char *name, int *score,
                   int *hits, int *deaths)
{
    char row[256];
    for (int y = 0; y < c->h; y++) {
        const char *p = strstr(tclient_row(c, y, row, sizeof row), name);
        if (p && sscanf(p + strlen(name), "%d %d %d", score, hits, deaths) ==
                     3)
            return true;
    }
    return false;
}

Test(game, a_shot_scores_the_hit_player_sees_who_and_respawns, .timeout = 60)
{
    static const char *const flags[] = {"--map", CORRIDOR, NULL};
    start(flags);
    struct tclient a, b;
    join_as(&a, "alice", 100, 30);
    join_as(&b, "bob", 100, 30);
    /* both past the protection a new player has */
    pump_both(&a, &b, 300);
    int64_t end = tclient_now_ms() + 5000;
    while ((tclient_screen_has(&a, "protected") ||
            tclient_screen_has(&b, "protected")) &&
           tclient_now_ms() < end)
        pump_both(&a, &b, 100);
    cr_assert_not(tclient_screen_has(&b, "protected"), "still protected");
    /* B steps off its spawn point towards A (so that where it comes back
     * is somewhere else) */
    double ax, ay, ah, bx, by, bh, sx, sy, sh;
    cr_assert(tclient_pose(&b, &sx, &sy, &sh));
    tclient_send_str(&b, "w");
    end = tclient_now_ms() + 3000;
    do {
        pump_both(&a, &b, 100);
        cr_assert(tclient_pose(&b, &bx, &by, &bh));
    } while (bx == sx && tclient_now_ms() < end);
    pump_both(&a, &b, 300);
    cr_assert(tclient_pose(&a, &ax, &ay, &ah) &&
              tclient_pose(&b, &bx, &by, &bh));
    cr_assert(bx != sx, "B did not step");
    cr_assert(ay == 1.5 && by == 1.5, "not in the corridor's row");
    cr_assert_eq(ah, bx > ax ? 0.0 : 180.0, "A does not face B: %.1f", ah);
    cr_assert_not(tclient_screen_has(&a, "Score=1"));

    tclient_send_str(&a, "f");
    cr_assert(tclient_wait_text(&a, "Score=1", 3000), "no score for alice");
    cr_assert(tclient_wait_text(&b, "Hit by alice", 3000),
              "bob was not told who hit him");
    cr_assert(tclient_wait_text(&a, "alice hit bob", 3000), "no kill line");
    cr_assert(tclient_wait_text(&b, "alice hit bob", 3000));
    /* two seconds out, then back elsewhere, protected for a while */
    cr_assert(tclient_wait_gone(&b, "Hit by alice", 5000), "bob never came "
              "back");
    cr_assert(tclient_wait_text(&b, "protected", 3000), "no protection");
    double rx, ry, rh;
    cr_assert(tclient_pose(&b, &rx, &ry, &rh));
    cr_assert(rx != bx || ry != by, "bob came back where he fell");
    cr_assert(tclient_wait_text(&b, "Deaths=1", 3000));
    /* the list on both screens: alice 1, bob 0 with one death */
    tclient_send_str(&a, "\t");
    tclient_send_str(&b, "\t");
    pump_both(&a, &b, 500);
    struct tclient *c[2] = {&a, &b};
    for (int i = 0; i < 2; i++) {
        int s, h, d;
        cr_assert(listed(c[i], "alice", &s, &h, &d), "no alice in %d's list",
                  i);
        cr_assert(s == 1 && h == 1 && d == 0, "alice %d %d %d", s, h, d);
        cr_assert(listed(c[i], "bob", &s, &h, &d));
        cr_assert(s == 0 && h == 0 && d == 1, "bob %d %d %d", s, h, d);
    }
    tclient_close(&a);
    tclient_close(&b);
    stop_clean();
}

/* Where each letter other than own is on c's minimap (index into the box's
 * characters, -1: absent), for letters A..Z. */
static void minimap_places(const struct tclient *c, char own, int at[26])
{
    char map[4096];
    tclient_minimap(c, map);
    for (int k = 0; k < 26; k++) {
        const char *p = 'A' + k == own ? NULL : strchr(map, 'A' + k);
        at[k] = p ? (int)(p - map) : -1;
    }
}

Test(game, bots_fill_the_server_and_walk, .timeout = 60)
{
    static const char *const flags[] = {"--map", BOX, "--bots", "3", NULL};
    start(flags);
    struct tclient a;
    join_as(&a, "alice", 80, 24);
    cr_assert(tclient_wait_text(&a, "Online=4", 3000), "not 3 bots and me");
    char row[128];
    const char *p = strstr(tclient_row(&a, 0, row, sizeof row), "Player ");
    cr_assert_not_null(p);
    char own = p[7];
    /* the whole box is on the minimap: three letters, then one moves */
    int first[26], now[26], seen = 0;
    minimap_places(&a, own, first);
    for (int k = 0; k < 26; k++)
        seen += first[k] >= 0;
    cr_assert_eq(seen, 3, "%d bots on the minimap, not 3", seen);
    bool moved = false;
    int64_t end = tclient_now_ms() + 5000;
    while (!moved && tclient_now_ms() < end) {
        tclient_pump(&a, 100);
        minimap_places(&a, own, now);
        for (int k = 0; k < 26; k++)
            moved |= first[k] >= 0 && now[k] >= 0 && now[k] != first[k];
    }
    cr_assert(moved, "no bot moved on the minimap in 5 s");
    /* and they are in the list under their names */
    tclient_send_str(&a, "\t");
    cr_assert(tclient_wait_text(&a, "hits", 2000), "no list");
    cr_assert(tclient_screen_has(&a, "bot-1") &&
              tclient_screen_has(&a, "bot-2") &&
              tclient_screen_has(&a, "bot-3"));
    tclient_close(&a);
    stop_clean();
}

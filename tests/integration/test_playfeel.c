/*
 * test_playfeel.c - issue 10's play feel over loopback, through libvterm
 * screens: held keys that go as far at any key repeat rate, joining that
 * only a client that sends something does, the help overlay and the quit
 * question, the minimap's modes and its box, a window too small, the
 * message stack and the pointer to the nearest player.
 *
 * Each test starts its own server (tclient.h) on a small map of
 * tests/integration/maps/.  Nothing is timed against the clock but the key
 * repeats the test plays as a terminal would; waits are bounded.  The
 * held-key test and the idle viewer's count print their figures (the
 * issue's closing note quotes them).
 */
#include <criterion/criterion.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "../lib/tclient.h"
#include "w3d/render.h"

#define ROOM "tests/integration/maps/room.map"
#define LANES "tests/integration/maps/lanes.map"
#define TWO_ROOMS "tests/integration/maps/two-rooms.map"
#define PI 3.14159265358979323846

static struct tserver srv;

static void start(const char *map, const char *const *more)
{
    const char *flags[16] = {"--map", map};
    int n = 2;
    for (; more && *more && n < 15; more++)
        flags[n++] = *more;
    flags[n] = NULL;
    cr_assert_eq(tserver_start(&srv, flags), 0, "server did not start:\n%s",
                 srv.log ? srv.log : "");
}

static void stop_clean(void)
{
    cr_assert_eq(tserver_stop(&srv, SIGTERM, 5000), 0,
                 "server did not exit cleanly");
}

/* Connect a telnet client of w x h that answers the name prompt with
 * name (NULL: Enter) and wait for its first game frame. */
static void join(struct tclient *c, const char *name, int w, int h)
{
    cr_assert_eq(tclient_connect(c, srv.port, TCLIENT_TELNET, w, h, 0), 0);
    c->name = name;
    cr_assert(tclient_wait_text(c, "Online=", 5000), "no game frame");
}

/* The pose on c's stats line once it has stayed the same for 600 ms (a
 * hold has ended and its ramp down is over). */
static void settled_pose(struct tclient *c, double *x, double *y)
{
    double h, px = NAN, py = NAN;
    int64_t end = tclient_now_ms() + 5000, same_since = tclient_now_ms();
    for (;;) {
        tclient_pump(c, 50);
        cr_assert(tclient_pose(c, x, y, &h), "no pose");
        if (*x != px || *y != py) {
            px = *x;
            py = *y;
            same_since = tclient_now_ms();
        }
        if (tclient_now_ms() - same_since >= 600)
            return;
        cr_assert(tclient_now_ms() < end, "the player never stopped");
    }
}

/* --- held keys ------------------------------------------------------------ */

/* Two terminals hold W for 3 s: a press, the repeat delay (0.5 s), then
 * repeats at 12 and at 40 per second (a slow macOS-like and a fast
 * setting).  They walk within 10% of each other's distance. */
Test(hold, three_seconds_of_w_at_12_and_40_per_second, .timeout = 60)
{
    start(LANES, NULL);
    struct tclient c[2];
    join(&c[0], "slow", 80, 24);
    join(&c[1], "fast", 80, 24);
    const double rate[2] = {12, 40}, delay = 0.5, hold = 3.0;
    double x0[2], y0[2];
    for (int i = 0; i < 2; i++)
        settled_pose(&c[i], &x0[i], &y0[i]);
    int64_t t0 = tclient_now_ms();
    int sent[2] = {0, 0};
    for (;;) {
        double t = (tclient_now_ms() - t0) / 1000.0;
        if (t >= hold)
            break;
        for (int i = 0; i < 2; i++) {
            /* byte k is due at 0, then delay + (k - 1) / rate */
            double due = sent[i] == 0 ? 0 : delay + (sent[i] - 1) / rate[i];
            if (t >= due) {
                cr_assert_eq(tclient_send_str(&c[i], "w"), 0);
                sent[i]++;
            }
        }
        for (int i = 0; i < 2; i++)
            tclient_pump(&c[i], 1);
    }
    double d[2];
    for (int i = 0; i < 2; i++) {
        double x, y;
        settled_pose(&c[i], &x, &y);
        d[i] = hypot(x - x0[i], y - y0[i]);
    }
    fprintf(stderr, "hold: W for %.1f s, repeat delay %.1f s: %.0f/s "
            "(%d bytes) walked %.2f units, %.0f/s (%d bytes) %.2f units, "
            "ratio %.3f\n", hold, delay, rate[0], sent[0], d[0], rate[1],
            sent[1], d[1], d[0] / d[1]);
    cr_assert_gt(d[1], 3.0, "the fast terminal hardly moved: %.2f", d[1]);
    cr_assert(fabs(d[0] - d[1]) <= 0.1 * fmax(d[0], d[1]),
              "12/s walked %.2f, 40/s walked %.2f: not within 10%%", d[0],
              d[1]);
    for (int i = 0; i < 2; i++)
        tclient_close(&c[i]);
    stop_clean();
}

/* After a player's last key, the frames it still gets: the FPS figure
 * settling (at most one HUD update a second), then nothing. */
Test(hold, an_idle_viewer_settles, .timeout = 60)
{
    start(ROOM, NULL);
    struct tclient c;
    join(&c, "idle", 80, 24);
    cr_assert(tclient_wait_text(&c, "joined", 3000));
    cr_assert(tclient_wait_gone(&c, "joined", 10000));
    /* turn for a second at 30 repeats a second (a hold), then let go */
    int64_t end = tclient_now_ms() + 1000;
    while (tclient_now_ms() < end) {
        tclient_send_str(&c, "d");
        tclient_pump(&c, 33);
    }
    uint64_t f0 = c.frames;
    int64_t last_key = tclient_now_ms();
    uint64_t per_second[10];
    for (int s = 0; s < 10; s++) {
        tclient_pump_for(&c, (int)(last_key + 1000 * (s + 1) -
                                   tclient_now_ms()));
        per_second[s] = c.frames - f0;
    }
    char line[256];
    size_t k = 0;
    for (int s = 0; s < 10; s++)
        k += (size_t)snprintf(line + k, sizeof line - k, " %llu",
                              (unsigned long long)per_second[s]);
    fprintf(stderr, "idle: frames received by second 1..10 after the last "
            "key (cumulative):%s\n", line);
    /* the last 5 s: settled, nothing at all */
    cr_assert_eq(per_second[9], per_second[4],
                 "frames still coming 5 s after the last key:%s", line);
    tclient_close(&c);
    stop_clean();
}

/* --- joining -------------------------------------------------------------- */

/* A connection that sends nothing (a port scanner, a health check) is
 * never announced nor counted, and the negotiation timeout closes it. */
Test(join, a_silent_connection_is_never_a_player, .timeout = 30)
{
    static const char *const more[] = {"--negotiation-timeout", "2", NULL};
    start(ROOM, more);
    struct tclient a;
    join(&a, "alice", 80, 24);
    cr_assert(tclient_wait_text(&a, "alice joined", 3000));
    cr_assert(tserver_wait_log(&srv, "name=alice", 0, 3000));
    size_t mark = srv.log_len;
    int silent = tclient_socket(srv.port, 0);
    cr_assert_geq(silent, 0);
    int64_t end = tclient_now_ms() + 4000;
    bool seen = false;
    while (tclient_now_ms() < end && !seen) {
        tclient_pump(&a, 50);
        seen = tclient_screen_has(&a, "Online=2") ||
               tclient_screen_has(&a, "player-");
    }
    cr_assert_not(seen, "the silent connection showed on A's screen");
    cr_assert(tclient_screen_has(&a, "Online=1"));
    cr_assert(tserver_wait_log(&srv, "negotiation timeout", mark, 3000),
              "the silent connection was not timed out");
    tserver_read_log(&srv);
    cr_assert_null(strstr(srv.log + mark, "join "), "it joined:\n%s",
                   srv.log + mark);
    close(silent);
    tclient_close(&a);
    stop_clean();
}

/* Three players joining within a second all show on a fourth's message
 * stack at once (none overwrites another). */
Test(join, three_joins_in_a_second_all_show, .timeout = 30)
{
    start(ROOM, NULL);
    struct tclient w, c[3];
    join(&w, "watch", 80, 24);
    static const char *const names[] = {"alice", "bob", "carol"};
    for (int i = 0; i < 3; i++) {
        cr_assert_eq(tclient_connect(&c[i], srv.port, TCLIENT_TELNET, 80, 24,
                                     0), 0);
        c[i].name = names[i];
        /* spread over most of a second, so they may fall into two of the
         * server's HUD seconds */
        int64_t next = tclient_now_ms() + 400;
        while (tclient_now_ms() < next) {
            for (int k = 0; k <= i; k++)
                tclient_pump(&c[k], 5);
            tclient_pump(&w, 5);
        }
    }
    cr_assert(tclient_wait_all(c, 3, "Online=4", 5000));
    int64_t end = tclient_now_ms() + 5000;
    bool all = false;
    while (!all && tclient_now_ms() < end) {
        tclient_pump(&w, 50);
        all = tclient_screen_has(&w, "alice") &&
              tclient_screen_has(&w, "bob") &&
              tclient_screen_has(&w, "carol") &&
              tclient_screen_has(&w, "Online=4");
    }
    char rows[4][128];
    for (int i = 0; i < 4; i++)
        tclient_row(&w, w.h - 5 + i, rows[i], sizeof rows[i]);
    cr_assert(all, "not all three joins at once on the stack:\n%s\n%s\n%s\n%s",
              rows[0], rows[1], rows[2], rows[3]);
    for (int i = 0; i < 3; i++)
        tclient_close(&c[i]);
    tclient_close(&w);
    stop_clean();
}

/* --- keys: help, quit question ----------------------------------------------- */

Test(keys, help_opens_with_question_mark_and_h_and_esc_closes_it,
     .timeout = 30)
{
    start(ROOM, NULL);
    struct tclient c;
    join(&c, "alice", 80, 24);
    cr_assert_not(tclient_screen_has(&c, "w3d - keys"));
    tclient_send_str(&c, "?");
    cr_assert(tclient_wait_text(&c, "w3d - keys", 3000), "? shows no help");
    cr_assert(tclient_screen_has(&c, "Ctrl-C       quit at once"));
    tclient_send_str(&c, "\033"); /* a lone Escape */
    cr_assert(tclient_wait_gone(&c, "w3d - keys", 3000), "Esc kept the help");
    tclient_send_str(&c, "h");
    cr_assert(tclient_wait_text(&c, "w3d - keys", 3000), "h shows no help");
    tclient_send_str(&c, "h");
    cr_assert(tclient_wait_gone(&c, "w3d - keys", 3000), "h again kept it");
    tclient_close(&c);
    stop_clean();
}

Test(keys, q_asks_n_resumes_y_quits_and_restores, .timeout = 30)
{
    start(ROOM, NULL);
    struct tclient c;
    join(&c, "alice", 80, 24);
    tclient_send_str(&c, "q");
    cr_assert(tclient_wait_text(&c, "Quit? (y/n)", 3000), "no question");
    tclient_send_str(&c, "n");
    cr_assert(tclient_wait_gone(&c, "Quit? (y/n)", 3000), "n kept it");
    tclient_pump(&c, 200);
    cr_assert_not(c.closed, "n quit");
    /* resumed: the game goes on (a turn) and the connection stays */
    double x, y, h;
    cr_assert(tclient_pose(&c, &x, &y, &h));
    char want[32];
    snprintf(want, sizeof want, "Heading=%.1f", fmod(h + 3, 360));
    tclient_send_str(&c, "d");
    cr_assert(tclient_wait_text(&c, want, 3000), "no turn after n");
    cr_assert_not(c.closed);
    cr_assert(vt_altscreen(c.vt));
    tclient_send_str(&c, "Q");
    cr_assert(tclient_wait_text(&c, "Quit? (y/n)", 3000), "no question");
    tclient_send_str(&c, "y");
    cr_assert(tclient_wait_closed(&c, 3000), "y did not quit");
    cr_assert_not(vt_altscreen(c.vt), "still on the alternate screen");
    cr_assert(vt_cursor_visible(c.vt), "cursor still hidden");
    tclient_close(&c);
    stop_clean();
}

/* --- the minimap ------------------------------------------------------------ */

/* The box r is drawn on c's screen: '+' corners, '-' and '|' sides. */
static bool box_drawn(const struct tclient *c, const struct rect *r)
{
    for (int y = r->y; y < r->y + r->h; y++) {
        char row[512];
        tclient_row(c, y, row, sizeof row);
        if ((int)strlen(row) < r->x + r->w)
            return false;
        for (int x = r->x; x < r->x + r->w; x++) {
            bool edge_y = y == r->y || y == r->y + r->h - 1;
            bool edge_x = x == r->x || x == r->x + r->w - 1;
            char want = edge_y && edge_x ? '+' : edge_y ? '-' : '|';
            if ((edge_y || edge_x) && row[x] != want)
                return false;
        }
    }
    return true;
}

static bool inside(const struct rect *r, int x, int y)
{
    return x >= r->x && x < r->x + r->w && y >= r->y && y < r->y + r->h;
}

Test(minimap, m_cycles_small_large_off_and_the_view_outside_is_the_same,
     .timeout = 40)
{
    start(ROOM, NULL);
    struct tclient c;
    join(&c, "alice", 80, 24);
    /* no message on the stack while the screens are compared */
    cr_assert(tclient_wait_text(&c, "joined", 3000));
    cr_assert(tclient_wait_gone(&c, "joined", 10000));
    struct rect small, large;
    render_minimap_rect(c.w, c.h, HUD_MINIMAP_SMALL, &small);
    render_minimap_rect(c.w, c.h, HUD_MINIMAP_LARGE, &large);
    cr_assert(large.w > small.w && large.h > small.h);
    cr_assert(box_drawn(&c, &small), "no frame round the small minimap");
    static struct cell with[24][80];
    for (int y = 0; y < c.h; y++)
        for (int x = 0; x < c.w; x++)
            with[y][x] = vt_cell(c.vt, x, y);

    tclient_send_str(&c, "m");
    int64_t end = tclient_now_ms() + 3000;
    while (!box_drawn(&c, &large) && tclient_now_ms() < end)
        tclient_pump(&c, 50);
    cr_assert(box_drawn(&c, &large), "M: no large minimap");

    tclient_send_str(&c, "M");
    end = tclient_now_ms() + 3000;
    while (box_drawn(&c, &small) && tclient_now_ms() < end)
        tclient_pump(&c, 50);
    tclient_pump(&c, 200);
    cr_assert_not(box_drawn(&c, &small), "M again: a minimap is still on");
    cr_assert_not(box_drawn(&c, &large));
    /* Outside the small box (and below the stats line, whose FPS may
     * change), the view with the minimap shows what the one without does
     * (a space's foreground does not show: vt_cell_shows()). */
    int differ = 0;
    char where[128] = "";
    for (int y = 1; y < c.h; y++)
        for (int x = 0; x < c.w; x++) {
            if (inside(&small, x, y))
                continue;
            struct cell now = vt_cell(c.vt, x, y);
            if (!vt_cell_shows(&now, &with[y][x]) && !differ++)
                snprintf(where, sizeof where, "first at %d,%d", x, y);
        }
    cr_assert_eq(differ, 0, "%d cells outside the box differ (%s)", differ,
                 where);

    tclient_send_str(&c, "m");
    end = tclient_now_ms() + 3000;
    while (!box_drawn(&c, &small) && tclient_now_ms() < end)
        tclient_pump(&c, 50);
    cr_assert(box_drawn(&c, &small), "M a third time: no small minimap");
    tclient_close(&c);
    stop_clean();
}

/* --- a small window ------------------------------------------------------- */

Test(window, too_small_says_so_centred_and_the_game_comes_back,
     .timeout = 30)
{
    start(ROOM, NULL);
    struct tclient c;
    join(&c, "alice", 80, 24);
    cr_assert_eq(tclient_resize(&c, 15, 8), 0);
    cr_assert(tclient_wait_text(&c, "need", 3000), "no too-small frame");
    tclient_pump(&c, 200);
    /* the words, in order, row after row, each row centred */
    char all[256] = "";
    int first = -1, last = -1;
    for (int y = 0; y < 8; y++) {
        char row[64];
        tclient_row(&c, y, row, sizeof row);
        int lead = (int)strspn(row, " "), end = (int)strlen(row);
        while (end > lead && row[end - 1] == ' ')
            end--;
        if (end == lead)
            continue;
        if (first < 0)
            first = y;
        last = y;
        int right = 15 - end;
        cr_assert(abs(lead - right) <= 1, "row %d not centred: '%s'", y, row);
        strncat(all, all[0] ? " " : "", sizeof all - strlen(all) - 1);
        strncat(all, row + lead, (size_t)(end - lead));
    }
    cr_assert_str_eq(all, "window too small: 15x8, need 20x10");
    cr_assert(abs(first - (7 - last)) <= 1, "rows %d..%d not centred in 8",
              first, last);
    cr_assert_eq(tclient_resize(&c, 80, 24), 0);
    int64_t end = tclient_now_ms() + 3000;
    while (!(tclient_row_has(&c, 0, "Online=1") &&
             tclient_row_has(&c, 23, "Q quit")) &&
           tclient_now_ms() < end)
        tclient_pump(&c, 50);
    cr_assert(tclient_row_has(&c, 0, "Online=1") &&
              tclient_row_has(&c, 23, "Q quit"), "the game did not return");
    cr_assert_not(tclient_screen_has(&c, "too small"));
    tclient_close(&c);
    stop_clean();
}

/* --- the pointer ------------------------------------------------------------ */

/* On two-rooms.map two players start in the west room and the third in
 * the walled-off east one, where nobody is in its view or on its
 * minimap: its HUD points to the nearest, with letter, distance and an
 * arrow relative to its heading. */
Test(pointer, shows_the_nearest_player_when_none_is_in_view, .timeout = 30)
{
    start(TWO_ROOMS, NULL);
    struct tclient c[3];
    for (int i = 0; i < 3; i++) {
        cr_assert_eq(tclient_connect(&c[i], srv.port, TCLIENT_TELNET, 80, 24,
                                     0), 0);
        cr_assert(tclient_wait_all(c, i + 1, "Online=", 5000));
    }
    cr_assert(tclient_wait_all(c, 3, "Online=3", 5000));
    double x[3], y[3], h[3];
    char letter[3];
    int east = -1;
    for (int i = 0; i < 3; i++) {
        char row[128];
        tclient_row(&c[i], 0, row, sizeof row);
        cr_assert(strstr(row, "Player "), "no stats line: %s", row);
        letter[i] = strstr(row, "Player ")[7];
        cr_assert(tclient_pose(&c[i], &x[i], &y[i], &h[i]));
        if (x[i] > 26)
            east = i;
    }
    cr_assert_geq(east, 0, "nobody in the east room");
    int near = -1;
    double nd = INFINITY;
    for (int i = 0; i < 3; i++)
        if (i != east && hypot(x[i] - x[east], y[i] - y[east]) < nd) {
            nd = hypot(x[i] - x[east], y[i] - y[east]);
            near = i;
        }
    double rel = fmod(atan2(y[near] - y[east], x[near] - x[east]) * 180 / PI -
                      h[east] + 720, 360);
    int bearing = (int)floor(rel / 45 + 0.5) % 8;
    static const char arrows[8] = {'^', '/', '>', '\\', 'v', '/', '<', '\\'};
    char want[32];
    snprintf(want, sizeof want, " %c %.0f %c", letter[near], floor(nd + 0.5),
             arrows[bearing]);
    int64_t end = tclient_now_ms() + 4000;
    while (!tclient_row_has(&c[east], 1, want) && tclient_now_ms() < end)
        for (int i = 0; i < 3; i++)
            tclient_pump(&c[i], 20);
    char row[128];
    tclient_row(&c[east], 1, row, sizeof row);
    cr_assert(tclient_row_has(&c[east], 1, want),
              "no pointer '%s' on row 1: '%s'", want, row);
    for (int i = 0; i < 3; i++)
        tclient_close(&c[i]);
    stop_clean();
}

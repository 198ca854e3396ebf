/*
 * test_sprites.c - players seeing each other over loopback, and the work
 * the server skips for what a view cannot show.
 *
 * On tests/integration/maps/two-rooms.map, A and B spawn four units apart in
 * the west room; C, joining third, spawns in the walled-off east room.  The
 * server's per-client render counts come from its SIGUSR1 "stats" lines.
 */
#include <criterion/criterion.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../lib/tclient.h"
#include "w3d/render.h"

static const char *const flags[] = {
    "--map", "tests/integration/maps/two-rooms.map", NULL};

static struct tserver srv;

/* The column of `letter` in the 3D view (outside the minimap window and the
 * stats, message and help lines), or -1. */
static int view_column(const struct tclient *c, char letter)
{
    struct rect r;
    render_minimap_rect(c->w, c->h, HUD_MINIMAP_SMALL, &r);
    for (int y = 1; y < c->h - 2; y++) {
        char row[512];
        tclient_row(c, y, row, sizeof row);
        for (int x = 0; row[x]; x++)
            if (row[x] == letter &&
                !(x >= r.x && x < r.x + r.w && y >= r.y && y < r.y + r.h))
                return x;
    }
    return -1;
}

/* The renders of the player with this letter as of now, from a fresh
 * "stats" dump of the server. */
static long renders_of(char letter)
{
    size_t mark = srv.log_len;
    kill(srv.pid, SIGUSR1);
    char want[32];
    snprintf(want, sizeof want, "player=%c renders=", letter);
    cr_assert(tserver_wait_log(&srv, want, mark, 3000), "no stats for %c",
              letter);
    return atol(strstr(srv.log + mark, want) + strlen(want));
}

Test(sprites, players_see_each_other_and_far_ones_cost_nothing,
     .timeout = 60)
{
    cr_assert_eq(tserver_start(&srv, flags), 0);
    struct tclient a, b, c;
    cr_assert_eq(tclient_connect(&a, srv.port, TCLIENT_TELNET, 80, 24, 0), 0);
    cr_assert(tclient_wait_text(&a, "Player A", 5000));
    cr_assert_eq(tclient_connect(&b, srv.port, TCLIENT_TELNET, 80, 24, 0), 0);
    cr_assert(tclient_wait_text(&b, "Player B", 5000));
    cr_assert(tclient_wait_text(&a, "Online=2", 3000));
    cr_assert(tclient_wait_text(&a, " joined", 3000), "no join message");

    /* A turns right until B stands in its view. */
    int col = view_column(&a, 'B');
    for (int i = 0; i < 100 && col < 0; i++) {
        tclient_send_str(&a, "d");
        tclient_pump(&a, 60);
        col = view_column(&a, 'B');
    }
    cr_assert_geq(col, 0, "B never appeared in A's view");
    /* Let A's last turn land, then B steps sideways while A is idle. */
    tclient_pump(&a, 300);
    col = view_column(&a, 'B');
    cr_assert_geq(col, 0);
    double ax, ay, ah, bx, by, bh;
    cr_assert(tclient_pose(&a, &ax, &ay, &ah));
    tclient_send_str(&b, ",,,");
    cr_assert(tclient_pose(&b, &bx, &by, &bh));
    int moved = col;
    for (int i = 0; i < 40 && moved == col; i++) {
        tclient_pump(&a, 50);
        moved = view_column(&a, 'B');
    }
    double ax2, ay2, ah2;
    cr_assert(tclient_pose(&a, &ax2, &ay2, &ah2));
    cr_assert(ax2 == ax && ay2 == ay && ah2 == ah, "A moved");
    cr_assert_neq(moved, col, "B's sprite did not move on A's screen");
    cr_assert_geq(moved, 0, "B's sprite left A's view");

    /* C joins: in the east room, out of A's sight and minimap window. */
    cr_assert_eq(tclient_connect(&c, srv.port, TCLIENT_TELNET, 80, 24, 0), 0);
    cr_assert(tclient_wait_text(&c, "Player C", 5000));
    cr_assert(tclient_wait_text(&a, " joined", 3000));
    cr_assert(tclient_wait_gone(&a, "joined", 10000), "message stayed");
    cr_assert(tclient_wait_gone(&b, "joined", 3000));
    double cx, cy, ch;
    cr_assert(tclient_pose(&c, &cx, &cy, &ch));
    cr_assert_gt(cx, 26, "C did not spawn in the east room (x=%.2f)", cx);
    /* A's FPS figure settles (it is updated once a second) */
    tclient_pump_for(&a, 2500);

    long renders = renders_of('A');
    uint64_t bytes = a.bytes;
    /* C walks around its room for two seconds. */
    int64_t end = tclient_now_ms() + 2000;
    for (int i = 0; tclient_now_ms() < end; i++) {
        tclient_send_str(&c, i % 40 < 20 ? "wd" : "sa");
        tclient_pump(&c, 33);
        tclient_pump(&a, 1);
    }
    double cx2, cy2, ch2;
    cr_assert(tclient_pose(&c, &cx2, &cy2, &ch2));
    cr_assert(cx2 != cx || cy2 != cy, "C did not walk");
    tclient_pump(&a, 200);
    cr_assert_eq(a.bytes, bytes, "A got %llu bytes while C walked far away",
                 (unsigned long long)(a.bytes - bytes));
    cr_assert_eq(renders_of('A'), renders, "A was re-rendered");

    /* C leaves: the others see it go, then the message goes too. */
    tclient_send_str(&c, "\x03"); /* Ctrl-C: quits at once */
    cr_assert(tclient_wait_closed(&c, 3000));
    cr_assert(tclient_wait_text(&a, " left", 3000));
    cr_assert(tclient_wait_text(&b, " left", 3000));
    cr_assert(tclient_wait_text(&a, "Online=2", 1000));
    cr_assert(tclient_wait_gone(&a, " left", 10000), "leave message stayed");
    tclient_close(&a);
    tclient_close(&b);
    tclient_close(&c);
    cr_assert_eq(tserver_stop(&srv, SIGTERM, 5000), 0);
}

/*
 * test_doors.c - a door over loopback: a player opens it with E, watches it
 * slide open, walks through it and sees it close behind on the minimap,
 * while a player far away, who can see neither the door nor the other
 * player, is sent nothing at all.
 *
 * On tests/integration/maps/doors.map the two spawn points are a corridor
 * facing the door (14,2) from one unit away, and a walled-off corridor 30
 * units due south of it (the map's comment says why there).  The world
 * picks which client gets which, so the test finds out from the poses.
 *
 * The clients are TCLIENT_TELNET ones answering the terminal type XTERM:
 * 256 colours, and ASCII (libvterm does not answer the UTF-8 probe), so
 * the view is drawn in characters, the door in the door's own ('H' near).
 * Nothing here is timed against the clock: the waits are bounded, and the
 * door's opening is seen as a sequence of screens.
 */
#include <criterion/criterion.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../lib/tclient.h"
#include "w3d/render.h"

static const char *const flags[] = {
    "--map", "tests/integration/maps/doors.map", NULL};

/* The door's cell centre, and the two spawn points. */
static const double door_x = 14.5, door_y = 2.5;
static const double near_x = 13.5, near_y = 2.5; /* facing the door */
static const double far_x = 14.5, far_y = 32.5;

static struct tserver srv;

/* The renders of the player with this letter as of now, from a fresh
 * "stats" dump of the server (SIGUSR1). */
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

/* Pump both clients in turn over the whole of ms. */
static void pump_both(struct tclient *a, struct tclient *b, int ms)
{
    int64_t end = tclient_now_ms() + ms;
    while (tclient_now_ms() < end) {
        tclient_pump_for(a, 20);
        tclient_pump_for(b, 20);
    }
}

/* The door's characters ('H', 'h') in the 3D view of c: rows below the
 * stats line and above the message and help lines, outside the minimap. */
static int door_chars(const struct tclient *c)
{
    struct rect r;
    render_minimap_rect(c->w, c->h, HUD_MINIMAP_SMALL, &r);
    int n = 0;
    for (int y = 1; y < c->h - 2; y++) {
        char row[512];
        tclient_row(c, y, row, sizeof row);
        for (int x = 0; row[x]; x++)
            if ((row[x] == 'H' || row[x] == 'h') &&
                !(x >= r.x && x < r.x + r.w && y >= r.y && y < r.y + r.h))
                n++;
    }
    return n;
}

/* The minimap window of c at its shown pose (false without a pose). */
static bool window_of(const struct tclient *c, struct minimap_window *mw)
{
    double x, y, h;
    if (!tclient_pose(c, &x, &y, &h))
        return false;
    render_minimap_window(c->w, c->h, HUD_MINIMAP_SMALL, x, y, mw);
    return true;
}

/* Whether c's minimap shows a closed north-south door: its glyph '|'
 * inside the window (the frame's sides are outside it; the map has one
 * door, and nothing else inside draws a '|'). */
static bool minimap_door_closed(const struct tclient *c)
{
    struct minimap_window mw;
    cr_assert(window_of(c, &mw));
    for (int y = mw.in.y; y < mw.in.y + mw.in.h; y++) {
        char row[512];
        tclient_row(c, y, row, sizeof row);
        for (int x = mw.in.x; x < mw.in.x + mw.in.w && row[x]; x++)
            if (row[x] == '|')
                return true;
    }
    return false;
}

Test(doors, open_walk_through_and_a_far_viewer_gets_nothing, .timeout = 90)
{
    cr_assert_eq(tserver_start(&srv, flags), 0, "server did not start:\n%s",
                 srv.log ? srv.log : "");
    struct tclient c1, c2;
    cr_assert_eq(tclient_connect(&c1, srv.port, TCLIENT_TELNET, 80, 24, 0), 0);
    cr_assert(tclient_wait_text(&c1, "Player A", 5000));
    cr_assert_eq(tclient_connect(&c2, srv.port, TCLIENT_TELNET, 80, 24, 0), 0);
    cr_assert(tclient_wait_text(&c2, "Player B", 5000));
    cr_assert(tclient_wait_text(&c1, "Online=2", 3000));

    /* Who is where: a stands facing the door, b far away. */
    double x1, y1, h1, x2, y2, h2;
    cr_assert(tclient_pose(&c1, &x1, &y1, &h1));
    cr_assert(tclient_pose(&c2, &x2, &y2, &h2));
    bool first_near = x1 == near_x && y1 == near_y;
    struct tclient *a = first_near ? &c1 : &c2, *b = first_near ? &c2 : &c1;
    double ax, ay, ah, bx, by, bh;
    cr_assert(tclient_pose(a, &ax, &ay, &ah));
    cr_assert(tclient_pose(b, &bx, &by, &bh));
    cr_assert(ax == near_x && ay == near_y && ah == 0,
              "no player at the door: (%g, %g) %g", ax, ay, ah);
    cr_assert(bx == far_x && by == far_y && bh == 0,
              "no player far away: (%g, %g) %g", bx, by, bh);

    /* What each can see: a the closed door, in its view and on its
     * minimap; b neither the door nor a on its minimap window, and the
     * door is 90 degrees off b's heading (its field of view is 60). */
    cr_assert_gt(door_chars(a), 500, "the door does not fill a's view");
    cr_assert(minimap_door_closed(a), "a's minimap shows no closed door");
    struct minimap_window mw;
    cr_assert(window_of(b, &mw));
    cr_assert_not(render_minimap_at(&mw, door_x, door_y, NULL, NULL));
    cr_assert_not(render_minimap_at(&mw, ax, ay, NULL, NULL));
    cr_assert_eq(door_chars(b), 0);

    /* Both HUDs settle: the join message goes, then the FPS figures (they
     * are updated once a second) come to rest. */
    cr_assert(tclient_wait_gone(&c1, "joined", 10000), "message stayed");
    cr_assert(tclient_wait_gone(&c2, "joined", 3000), "message stayed");
    pump_both(a, b, 2500);
    char b_letter = first_near ? 'B' : 'A';
    long b_renders = renders_of(b_letter);
    uint64_t b_bytes = b->bytes;

    /* a presses E: the door slides open over the next second, a's view
     * showing less of it screen after screen, until none is left. */
    int before = door_chars(a);
    cr_assert_eq(tclient_send_str(a, "e"), 0);
    int n = 1, last = before; /* different screens seen */
    for (int i = 0; i < 400 && last > 0; i++) {
        tclient_pump_for(a, 25);
        tclient_pump_for(b, 5);
        int now = door_chars(a);
        cr_assert_leq(now, last, "the door closed again while opening "
                                 "(%d, then %d door characters)", last, now);
        n += now != last;
        last = now;
    }
    cr_assert_eq(last, 0, "the door did not open: %d door characters left",
                 last);
    cr_assert_geq(n, 4, "the door did not slide: only %d different screens "
                        "(%d door characters at first)", n, before);
    cr_assert_not(minimap_door_closed(a), "a's minimap shows it closed");
    cr_assert(tclient_pose(a, &ax, &ay, &ah));
    cr_assert(ax == near_x && ay == near_y && ah == 0, "a moved");

    /* a holds W (a key repeat every 33 ms) until it is past the door's
     * cell (x = 15, plus its radius 0.2 and some), and stops on the other
     * side. */
    const double past = door_x + 1.0;
    for (int i = 0; i < 200 && ax <= past; i++) {
        cr_assert_eq(tclient_send_str(a, "w"), 0);
        tclient_pump_for(a, 28);
        tclient_pump_for(b, 5);
        cr_assert(tclient_pose(a, &ax, &ay, &ah));
    }
    cr_assert_gt(ax, past, "a did not get through the door: x=%g", ax);
    double px = ax;
    for (int i = 0; i < 20; i++) { /* until the hold has ended */
        pump_both(a, b, 300);
        cr_assert(tclient_pose(a, &ax, &ay, &ah));
        if (ax == px)
            break;
        px = ax;
    }
    cr_assert(ay == near_y && ah == 0, "a left its line: (%g, %g) %g", ax, ay,
              ah);
    cr_assert_gt(ax, past, "a is not on the other side: x=%g", ax);
    cr_assert_lt(ax, 24.0, "a walked too far: x=%g", ax);

    /* Behind a, the door closes once its time is up: its minimap shows
     * it closed again. */
    cr_assert(window_of(a, &mw));
    cr_assert(render_minimap_at(&mw, door_x, door_y, NULL, NULL),
              "the door is off a's minimap at x=%g", ax);
    bool closed = false;
    for (int i = 0; i < 60 && !closed; i++) {
        pump_both(a, b, 200);
        closed = minimap_door_closed(a);
    }
    cr_assert(closed, "the door never closed behind a");
    pump_both(a, b, 300);

    /* All that while (the door opening, a walking, the door closing), b
     * had nothing to be shown: not a byte, and not even a render (the
     * server asks whether the door's cell can appear on b's view or
     * minimap before it renders b again). */
    cr_assert_eq(b->bytes, b_bytes,
                 "b got %llu bytes while the door moved far away",
                 (unsigned long long)(b->bytes - b_bytes));
    cr_assert_eq(renders_of(b_letter), b_renders,
                 "b was rendered again while the door moved far away");
    cr_assert(tclient_pose(b, &bx, &by, &bh));
    cr_assert(bx == far_x && by == far_y && bh == 0);

    tclient_close(&c1);
    tclient_close(&c2);
    cr_assert_eq(tserver_stop(&srv, SIGTERM, 5000), 0);
}

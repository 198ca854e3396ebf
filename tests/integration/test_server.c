/*
 * test_server.c - w3d-server over loopback, seen through a client's screen.
 *
 * Each test starts its own server (a child process on a free port, with the
 * room of tests/integration/maps/room.map), connects scripted clients whose
 * screens are libvterm terminals, and checks what a player would see.  Rates
 * are compared within one run (a baseline and the same measurement under a
 * disturbance), never against wall-clock constants.
 */
#include <criterion/criterion.h>
#include <math.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "../lib/tclient.h"
#include "w3d/render.h"

#define ROOM "tests/integration/maps/room.map"
#define PI 3.14159265358979323846

/* Is cell (x, y) part of a bar: reverse video (the seed look) or on a
 * background colour (the colour looks)? */
static bool bar_at(struct tclient *c, int x, int y)
{
    struct cell cl = vt_cell(c->vt, x, y);
    return (cell_attr(&cl) & ATTR_REVERSE) || cl.bg != COLOR_DEFAULT;
}

static const char *const room_flags[] = {"--map", ROOM, NULL};

static struct tserver srv;

static void start(const char *const *flags)
{
    cr_assert_eq(tserver_start(&srv, flags), 0, "server did not start:\n%s",
                 srv.log ? srv.log : "");
}

/* Stop with SIGTERM; a clean exit is 0 (under ASan, a leak is not). */
static void stop_clean(void)
{
    cr_assert_eq(tserver_stop(&srv, SIGTERM, 5000), 0,
                 "server did not exit cleanly");
}

static void join(struct tclient *c, enum tclient_mode mode, int w, int h,
                 const char *online)
{
    cr_assert_eq(tclient_connect(c, srv.port, mode, w, h, 0), 0);
    cr_assert(tclient_wait_text(c, online, 5000),
              "no frame with '%s' arrived", online);
}

Test(server, negotiates_and_shows_view_stats_and_minimap, .timeout = 30)
{
    start(room_flags);
    struct tclient c;
    join(&c, TCLIENT_TELNET, 100, 30, "Online=1");
    cr_assert(vt_altscreen(c.vt), "alternate screen");
    cr_assert_not(vt_cursor_visible(c.vt), "cursor hidden");
    cr_assert(tclient_row_has(&c, 0, "Player A | X="));
    char row[512], map[512];
    /* The 3D view: walls in the middle rows, floor at the bottom. */
    tclient_row(&c, 15, row, sizeof row);
    cr_assert(strpbrk(row, "#Xx."), "no wall on the horizon row: '%s'", row);
    tclient_row(&c, 27, row, sizeof row);
    cr_assert(strchr(row, '_'), "no floor near the bottom: '%s'", row);
    /* The minimap: in its frame, walls of the room (solid: reverse video
     * or a background colour) around an arrow for the heading. */
    tclient_minimap(&c, map);
    cr_assert(strpbrk(map, "^>v</\\"), "no arrow on the minimap: '%s'", map);
    cr_assert(map[0] == '+' && strchr(map, '|'), "no frame: '%s'", map);
    struct rect mr;
    render_minimap_rect(c.w, c.h, HUD_MINIMAP_SMALL, &mr);
    int walls = 0;
    for (int y = mr.y + 1; y < mr.y + mr.h - 1; y++)
        for (int x = mr.x + 1; x < mr.x + mr.w - 1; x++)
            walls += bar_at(&c, x, y);
    cr_assert_gt(walls, 0, "no walls on the minimap");
    /* The frame is 100x30, as NAWS said: the help line is the last row. */
    cr_assert(tclient_row_has(&c, 29, "Q quit"));
    tclient_close(&c);
    stop_clean();
}

Test(server, w_moves_forward_and_arrows_turn_and_move, .timeout = 30)
{
    start(room_flags);
    struct tclient c;
    join(&c, TCLIENT_TELNET, 80, 24, "Online=1");
    double x0, y0, h0, x, y, h;
    cr_assert(tclient_pose(&c, &x0, &y0, &h0));
    tclient_send_str(&c, "www");
    /* Three bytes at once are a burst, not a hold: one tap, which walks
     * 0.3 units (docs/world.md "Held keys"). */
    double want_x = x0 + 0.3 * cos(h0 * PI / 180);
    double want_y = y0 + 0.3 * sin(h0 * PI / 180);
    int64_t end = tclient_now_ms() + 3000;
    do {
        tclient_pump(&c, 50);
        cr_assert(tclient_pose(&c, &x, &y, &h));
    } while ((fabs(x - want_x) > 0.011 || fabs(y - want_y) > 0.011) &&
             tclient_now_ms() < end);
    cr_assert(fabs(x - want_x) <= 0.011 && fabs(y - want_y) <= 0.011,
              "from %.2f,%.2f heading %.1f a tap gave %.2f,%.2f", x0,
              y0, h0, x, y);
    /* Left arrow (CSI form) taps a turn left, 3 degrees, right (SS3) back. */
    char want[64];
    snprintf(want, sizeof want, "Heading=%.1f", fmod(h0 - 3 + 360, 360));
    tclient_send_str(&c, "\033[D");
    cr_assert(tclient_wait_text(&c, want, 3000), "left arrow: want %s", want);
    snprintf(want, sizeof want, "Heading=%.1f", h0);
    tclient_send_str(&c, "\033OC");
    cr_assert(tclient_wait_text(&c, want, 3000), "right arrow: want %s", want);
    /* Down arrow taps a step back. */
    tclient_send_str(&c, "\033[B");
    want_x -= 0.3 * cos(h0 * PI / 180);
    want_y -= 0.3 * sin(h0 * PI / 180);
    snprintf(want, sizeof want, "X=%.2f Y=%.2f", want_x, want_y);
    cr_assert(tclient_wait_text(&c, want, 3000), "down arrow: want %s", want);
    tclient_close(&c);
    stop_clean();
}

Test(server, q_restores_the_terminal_and_closes, .timeout = 30)
{
    start(room_flags);
    struct tclient c;
    join(&c, TCLIENT_TELNET, 80, 24, "Online=1");
    tclient_send_str(&c, "q");
    cr_assert(tclient_wait_text(&c, "Quit? (y/n)", 3000), "no question");
    tclient_send_str(&c, "y");
    cr_assert(tclient_wait_closed(&c, 3000), "server kept the connection");
    cr_assert_not(vt_altscreen(c.vt), "still on the alternate screen");
    cr_assert(vt_cursor_visible(c.vt), "cursor still hidden");
    cr_assert_eq(vt_pen_attr(c.vt), 0, "attributes not reset");
    cr_assert(tclient_screen_has(&c, "Goodbye"), "no goodbye line");
    cr_assert(tserver_wait_log(&srv, "reason=\"quit\"", 0, 3000));
    tclient_close(&c);
    stop_clean();
}

Test(server, naws_resize_changes_the_frame_size, .timeout = 30)
{
    start(room_flags);
    struct tclient c;
    join(&c, TCLIENT_TELNET, 80, 24, "Online=1");
    cr_assert(tclient_row_has(&c, 23, "Q quit"));
    static const int sizes[][2] = {{120, 40}, {60, 20}, {400, 200}};
    for (int i = 0; i < 3; i++) {
        int w = sizes[i][0], h = sizes[i][1];
        tclient_resize(&c, w, h);
        int64_t end = tclient_now_ms() + 3000;
        while (!tclient_row_has(&c, h - 1, "Q quit") &&
               tclient_now_ms() < end)
            tclient_pump(&c, 50);
        cr_assert(tclient_row_has(&c, h - 1, "Q quit"),
                  "no help line on row %d at %dx%d", h - 1, w, h);
        /* The stats line spans the new width in reverse video. */
        cr_assert(bar_at(&c, w - 1, 0), "stats bar does not reach column %d",
                  w - 1);
        char row[512];
        tclient_row(&c, h - 1, row, sizeof row);
        int first = (int)strspn(row, " "), last = (int)strlen(row) - 1;
        while (last > 0 && row[last] == ' ')
            last--;
        int left = first, right = w - 1 - last;
        cr_assert(abs(left - right) <= 1, "help line not centred in %d: "
                  "%d and %d columns free", w, left, right);
    }
    tclient_close(&c);
    stop_clean();
}

Test(server, three_clients_see_each_other_on_their_minimaps, .timeout = 30)
{
    start(room_flags);
    struct tclient c[3];
    for (int i = 0; i < 3; i++)
        cr_assert_eq(tclient_connect(&c[i], srv.port, TCLIENT_TELNET, 80, 24,
                                     0), 0);
    char letters[4] = "";
    cr_assert(tclient_wait_all(c, 3, "Online=3", 5000));
    /* (letters go by who answered the name prompt first) */
    for (int i = 0; i < 3; i++) {
        char row[128];
        tclient_row(&c[i], 0, row, sizeof row);
        const char *p = strstr(row, "Player ");
        cr_assert(p, "client %d: no stats line", i);
        letters[i] = p[7];
    }
    cr_assert(strchr(letters, 'A') && strchr(letters, 'B') &&
              strchr(letters, 'C'), "letters %s, not A, B and C", letters);
    for (int i = 0; i < 3; i++) {
        char map[512];
        int64_t end = tclient_now_ms() + 3000;
        bool ok;
        do {
            tclient_pump(&c[i], 50);
            tclient_minimap(&c[i], map);
            ok = true;
            for (int k = 0; k < 3; k++)
                if (k != i && !strchr(map, letters[k]))
                    ok = false;
        } while (!ok && tclient_now_ms() < end);
        cr_assert(ok, "%c's minimap lacks a player: '%s'", letters[i], map);
        cr_assert_null(strchr(map, letters[i]), "own letter on own minimap");
    }
    for (int i = 0; i < 3; i++)
        tclient_close(&c[i]);
    stop_clean();
}

Test(server, netcat_style_client_plays_at_80x24, .timeout = 30)
{
    start(room_flags);
    struct tclient c;
    /* netcat sends nothing until Enter: the server says to press it, and
     * only then is there a player */
    cr_assert_eq(tclient_connect(&c, srv.port, TCLIENT_RAW, 80, 24, 0), 0);
    cr_assert(tclient_wait_text(&c, "press Enter to join", 5000));
    tserver_read_log(&srv);
    cr_assert_null(strstr(srv.log, "join "), "joined before a byte came");
    tclient_send_str(&c, "\n");
    cr_assert(tclient_wait_text(&c, "Online=1", 5000), "no frame after Enter");
    cr_assert(tclient_row_has(&c, 23, "Q quit"), "not an 80x24 frame");
    cr_assert(bar_at(&c, 79, 0));
    double x0, y0, h0, x, y, h;
    cr_assert(tclient_pose(&c, &x0, &y0, &h0));
    tclient_send_str(&c, "ww\n"); /* netcat sends a line at Enter */
    /* a line of keys is a burst: one tap */
    char want[64];
    snprintf(want, sizeof want, "X=%.2f Y=%.2f",
             x0 + 0.3 * cos(h0 * PI / 180), y0 + 0.3 * sin(h0 * PI / 180));
    cr_assert(tclient_wait_text(&c, want, 3000), "want %s", want);
    cr_assert(tclient_pose(&c, &x, &y, &h));
    cr_assert_float_eq(h, h0, 1e-9);
    tclient_close(&c);
    stop_clean();
}

Test(server, idle_client_in_an_unchanging_scene_gets_no_bytes, .timeout = 40)
{
    start(room_flags);
    struct tclient c;
    join(&c, TCLIENT_TELNET, 80, 24, "Online=1");
    /* The "... joined" message goes away after a few seconds; from then
     * on nothing this client's frame depends on changes. */
    cr_assert(tclient_wait_text(&c, "joined", 3000));
    cr_assert(tclient_wait_gone(&c, "joined", 10000));
    /* The FPS figure settles at 0 within two of its updates (once a
     * second) after the last frame. */
    tclient_pump_for(&c, 2500);
    uint64_t before = c.bytes;
    tclient_pump_for(&c, 3000);
    cr_assert_eq(c.bytes, before, "%llu bytes sent to an idle client",
                 (unsigned long long)(c.bytes - before));
    tclient_close(&c);
    stop_clean();
}

/* Frames received by c over ms milliseconds while it turns continuously
 * (one key per 33 ms, a tick's worth). */
static uint64_t frames_while_turning(struct tclient *c, struct tclient *stuck,
                                     int ms)
{
    uint64_t f0 = c->frames;
    int64_t end = tclient_now_ms() + ms;
    while (tclient_now_ms() < end) {
        tclient_send_str(c, "d");
        if (stuck && !stuck->closed)
            tclient_send_str(stuck, "d");
        tclient_pump(c, 33);
    }
    return c->frames - f0;
}

Test(server, a_client_that_never_reads_harms_no_one_and_is_dropped,
     .timeout = 60)
{
    static const char *const flags[] = {"--map", ROOM, "--stall-timeout",
                                        "1.5", NULL};
    start(flags);
    struct tclient a, stuck;
    join(&a, TCLIENT_TELNET, 120, 40, "Online=1");
    tclient_wait_gone(&a, "joined", 10000);
    uint64_t alone = frames_while_turning(&a, NULL, 2000);

    /* A tiny receive buffer, a big window, and it never reads. */
    cr_assert_eq(tclient_connect(&stuck, srv.port, TCLIENT_TELNET, 200, 60,
                                 4096), 0);
    tclient_send_str(&stuck, "\r"); /* the name prompt, unseen: a player */
    size_t mark = srv.log_len;
    uint64_t with_stuck = frames_while_turning(&a, &stuck, 2000);
    cr_assert_geq(with_stuck * 10, alone * 7,
                  "A got %llu frames with a stuck client, %llu alone",
                  (unsigned long long)with_stuck, (unsigned long long)alone);
    /* The stuck client is dropped; A keeps playing meanwhile. */
    int64_t end = tclient_now_ms() + 20000;
    while (!strstr(srv.log + mark, "stall") && tclient_now_ms() < end) {
        frames_while_turning(&a, &stuck, 200);
        tserver_read_log(&srv);
    }
    cr_assert(strstr(srv.log + mark, "stall"), "stuck client not dropped");
    cr_assert(tserver_wait_log(&srv, "reason=\"output stalled\"", mark, 1000));
    uint64_t after = frames_while_turning(&a, NULL, 1000);
    cr_assert_gt(after, 0);
    tclient_close(&stuck);
    tclient_close(&a);
    stop_clean();
}

/* Wait until the server has logged n disconnects in all. */
static bool wait_disconnects(int n)
{
    int64_t end = tclient_now_ms() + 10000;
    while (tserver_count_log(&srv, "disconnect ", 0) < n &&
           tclient_now_ms() < end) {
        poll(NULL, 0, 20);
        tserver_read_log(&srv);
    }
    return tserver_count_log(&srv, "disconnect ", 0) == n;
}

Test(server, connect_disconnect_cycles_leak_nothing, .timeout = 120)
{
    start(room_flags);
    struct tclient c;
    /* Warm up, then measure. */
    for (int i = 0; i < 10; i++) {
        join(&c, TCLIENT_TELNET, 80, 24, "Online=1");
        tclient_close(&c);
    }
    cr_assert(wait_disconnects(10), "warm-up clients still connected");
    int fds0 = tserver_fds(&srv);
#ifndef __SANITIZE_ADDRESS__
    long rss0 = tserver_rss_kib(&srv);
#endif
    for (int i = 0; i < 200; i++) {
        cr_assert_eq(tclient_connect(&c, srv.port, i % 3 ? TCLIENT_TELNET
                                                         : TCLIENT_RAW,
                                     80, 24, 0), 0);
        if (i % 2) /* half of them wait for a frame, half leave at once */
            tclient_wait_text(&c, "Online=", 5000);
        tclient_close(&c);
    }
    cr_assert(wait_disconnects(210), "%d disconnects logged",
              tserver_count_log(&srv, "disconnect ", 0));
    int fds = tserver_fds(&srv);
    cr_assert_eq(fds, fds0, "descriptors: %d, were %d", fds, fds0);
#ifndef __SANITIZE_ADDRESS__
    /* (Under ASan, freed memory sits in quarantine; LeakSanitizer checks
     * for leaks when the server exits instead.) */
    long rss = tserver_rss_kib(&srv);
    cr_assert_lt(rss - rss0, 2048, "RSS grew from %ld to %ld KiB", rss0, rss);
#endif
    stop_clean();
}

Test(server, sigterm_restores_every_client, .timeout = 30)
{
    start(room_flags);
    struct tclient c[3];
    for (int i = 0; i < 3; i++)
        cr_assert_eq(tclient_connect(&c[i], srv.port, TCLIENT_TELNET, 80, 24,
                                     0), 0);
    cr_assert(tclient_wait_all(c, 3, "Online=3", 5000));
    int64_t t0 = tclient_now_ms();
    kill(srv.pid, SIGTERM);
    for (int i = 0; i < 3; i++) {
        cr_assert(tclient_wait_closed(&c[i], 2000), "client %d kept open", i);
        cr_assert_not(vt_altscreen(c[i].vt));
        cr_assert(vt_cursor_visible(c[i].vt));
        cr_assert(tclient_screen_has(&c[i], "shutting down"));
    }
    cr_assert_eq(tserver_stop(&srv, 0, 1000), 0, "exit status");
    cr_assert_lt(tclient_now_ms() - t0, 1000, "took over a second");
    for (int i = 0; i < 3; i++)
        tclient_close(&c[i]);
}

/* Run w3d-server with args (no server loop expected); return its exit
 * status and what it printed on stdout and stderr, together, in out. */
static int run_server(const char *args, char *out, size_t n)
{
    const char *dir = getenv("W3D_BUILD");
    char cmd[1024];
    snprintf(cmd, sizeof cmd, "%s/w3d-server %s 2>&1",
             dir ? dir : "build", args);
    FILE *p = popen(cmd, "r");
    cr_assert(p);
    size_t len = fread(out, 1, n - 1, p);
    out[len] = 0;
    int st = pclose(p);
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

Test(server, bad_flags_and_bad_maps_exit_2_with_a_message, .timeout = 30)
{
    char out[8192];
    cr_assert_eq(run_server("--bogus", out, sizeof out), 2);
    cr_assert(strstr(out, "--bogus"), "'%s'", out);
    cr_assert_eq(run_server("--port 70000", out, sizeof out), 2);
    cr_assert(strstr(out, "--port") && strstr(out, "70000"), "'%s'", out);
    cr_assert_eq(run_server("--tick-hz", out, sizeof out), 2);
    cr_assert_eq(run_server("--fov 200", out, sizeof out), 2);
    cr_assert_eq(run_server("--log-level loud", out, sizeof out), 2);
    cr_assert_eq(run_server("stray", out, sizeof out), 2);
    cr_assert_eq(run_server("--threads 0", out, sizeof out), 2);
    cr_assert(strstr(out, "--threads"), "'%s'", out);
    cr_assert_eq(run_server("--threads 257", out, sizeof out), 2);
    cr_assert_eq(run_server("--threads two", out, sizeof out), 2);

    char path[] = "/tmp/w3d-bad-XXXXXX";
    int fd = mkstemp(path);
    cr_assert_geq(fd, 0);
    const char bad[] = "; a map with a typo\n4 3\n####\n#.x#\n####\n";
    cr_assert_eq(write(fd, bad, sizeof bad - 1), (ssize_t)(sizeof bad - 1));
    close(fd);
    char args[256];
    snprintf(args, sizeof args, "--map %s", path);
    cr_assert_eq(run_server(args, out, sizeof out), 2);
    char want[300];
    snprintf(want, sizeof want, "%s:4:3: unknown character 'x'", path);
    cr_assert(strstr(out, want), "want '%s' in '%s'", want, out);
    unlink(path);
    cr_assert_eq(run_server("--map /nonexistent/w3d.map", out, sizeof out), 2);
    cr_assert(strstr(out, "/nonexistent/w3d.map: No such file or directory"),
              "'%s'", out);

    cr_assert_eq(run_server("--help", out, sizeof out), 0);
    cr_assert(strstr(out, "--max-clients") && strstr(out, "--tick-hz"));
    cr_assert_eq(run_server("--version", out, sizeof out), 0);
    cr_assert(strstr(out, "w3d-server "), "'%s'", out);
}

Test(server, a_full_server_answers_politely_and_closes, .timeout = 30)
{
    static const char *const flags[] = {"--map", ROOM, "--max-clients", "1",
                                        NULL};
    start(flags);
    struct tclient a, b;
    join(&a, TCLIENT_TELNET, 80, 24, "Online=1");
    cr_assert_eq(tclient_connect(&b, srv.port, TCLIENT_RAW, 80, 24, 0), 0);
    cr_assert(tclient_wait_closed(&b, 3000), "second client kept open");
    cr_assert(tclient_screen_has(&b, "server is full"), "no polite line");
    cr_assert(tserver_wait_log(&srv, "server full", 0, 1000));
    /* The first player plays on. */
    tclient_send_str(&a, "d");
    cr_assert(tclient_wait_text(&a, "Heading=", 1000));
    cr_assert_not(a.closed);
    tclient_close(&a);
    tclient_close(&b);
    stop_clean();
}

/*
 * test_threads.c - w3d-server with several threads (--threads) over
 * loopback: each thread's loop owns its share of the connections, many
 * clients each see their own view move with their own keys, clients that vanish mid-stream are logged and closed without
 * harming the others, and the server stops cleanly.  (That the world and
 * the frames are the same for any number of threads is checked exactly,
 * in one process, by tests/unit/test_threads.c: over sockets the tick at
 * which a key arrives is not reproducible.)
 */
#include <criterion/criterion.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <unistd.h>

#include "../lib/tclient.h"

enum { CLIENTS = 20, ROUNDS = 3 };

static struct tserver srv;

/* Start the server with --threads `threads` (NULL: the default, which
 * is then logged as the online CPUs). */
static void start(const char *threads)
{
    const char *const flags[] = {"--bots", "5", "--max-clients", "64",
                                 threads ? "--threads" : NULL, threads, NULL};
    cr_assert_eq(tserver_start(&srv, flags), 0, "server did not start:\n%s",
                 srv.log ? srv.log : "");
    char want[32];
    if (threads)
        snprintf(want, sizeof want, "threads=%s", threads);
    else
        snprintf(want, sizeof want, "threads=%ld\n",
                 sysconf(_SC_NPROCESSORS_ONLN));
    cr_assert(tserver_wait_log(&srv, want, 0, 2000), "no '%s' logged", want);
}

static void stop_clean(void)
{
    cr_assert_eq(tserver_stop(&srv, SIGTERM, 5000), 0,
                 "server did not exit cleanly");
}

/* Pump c until its stats line shows a heading other than h0; true if it
 * does within timeout_ms. */
static bool heading_moves(struct tclient *c, double h0, int timeout_ms)
{
    int64_t end = tclient_now_ms() + timeout_ms;
    double x, y, h = h0;
    while ((!tclient_pose(c, &x, &y, &h) || h == h0) &&
           tclient_now_ms() < end)
        tclient_pump(c, 20);
    return h != h0;
}

/* CLIENTS players; in ROUNDS rounds each taps "turn right" and must see
 * its own heading move on its own stats line, a second apart (so that
 * taps are taps, not a held key). */
static void turning_crowd(const char *threads)
{
    start(threads);
    static struct tclient c[CLIENTS];
    for (int i = 0; i < CLIENTS; i++)
        cr_assert_eq(tclient_connect(&c[i], srv.port, TCLIENT_TELNET, 80, 24,
                                     0), 0);
    cr_assert(tclient_wait_all(c, CLIENTS, "Heading=", 20000),
              "not every client got into the game");
    /* Each loop owns its share of the connections, taken in turn. */
    int loops = atoi(threads);
    tserver_read_log(&srv);
    for (int k = 0; k < loops; k++) {
        char want[32];
        snprintf(want, sizeof want, " loop=%d\n", k);
        int n = tserver_count_log(&srv, want, 0);
        cr_assert(n >= CLIENTS / loops && n <= CLIENTS / loops + 1,
                  "loop %d owns %d of %d connections", k, n, CLIENTS);
    }
    for (int r = 0; r < ROUNDS; r++) {
        double h0[CLIENTS];
        for (int i = 0; i < CLIENTS; i++) {
            double x, y;
            cr_assert(tclient_pose(&c[i], &x, &y, &h0[i]), "client %d", i);
            cr_assert_eq(tclient_send_str(&c[i], "d"), 0);
        }
        for (int i = 0; i < CLIENTS; i++)
            cr_assert(heading_moves(&c[i], h0[i], 5000),
                      "round %d: client %d still shows Heading=%.1f", r, i,
                      h0[i]);
        for (int i = 0; i < CLIENTS; i++)
            tclient_pump_for(&c[i], 1000 / CLIENTS);
    }
    for (int i = 0; i < CLIENTS; i++)
        tclient_close(&c[i]);
    stop_clean();
}

Test(threads, a_crowd_turns_with_three_frame_threads, .timeout = 60)
{
    turning_crowd("3");
}

Test(threads, a_crowd_turns_with_one_thread, .timeout = 60)
{
    turning_crowd("1");
}

Test(threads, the_default_is_the_online_cpus, .timeout = 30)
{
    start(NULL);
    stop_clean();
}

/* Half of the clients reset their connections while every client is
 * getting a frame each tick: the frame workers' failed sends are logged
 * and closed on the main thread, and the other half go on. */
Test(threads, clients_that_vanish_mid_stream_harm_no_one, .timeout = 60)
{
    enum { N = 12 };
    start("2");
    static struct tclient c[N];
    for (int i = 0; i < N; i++)
        cr_assert_eq(tclient_connect(&c[i], srv.port, TCLIENT_TELNET, 80, 24,
                                     0), 0);
    cr_assert(tclient_wait_all(c, N, "Heading=", 20000));
    size_t from = srv.log_len;
    for (int k = 0; k < 10; k++)
        for (int i = 0; i < N; i++) {
            tclient_send_str(&c[i], "d");
            tclient_pump(&c[i], 5);
        }
    for (int i = 0; i < N; i += 2) {
        struct linger l = {.l_onoff = 1, .l_linger = 0};
        setsockopt(c[i].fd, SOL_SOCKET, SO_LINGER, &l, sizeof l);
        close(c[i].fd); /* a reset, with frames on the way */
        c[i].fd = -1;
    }
    uint64_t before[N];
    for (int i = 1; i < N; i += 2)
        before[i] = c[i].frames;
    for (int k = 0; k < 20; k++)
        for (int i = 1; i < N; i += 2) {
            tclient_send_str(&c[i], "d");
            tclient_pump(&c[i], 10);
        }
    for (int i = 1; i < N; i += 2)
        cr_assert_gt(c[i].frames, before[i] + 5,
                     "client %d got %llu frames after the others vanished",
                     i, (unsigned long long)(c[i].frames - before[i]));
    int gone = 0;
    for (int t = 0; t < 50 && gone < N / 2; t++) {
        tclient_pump(&c[1], 100);
        tserver_read_log(&srv);
        gone = tserver_count_log(&srv, "disconnect ", from);
    }
    cr_assert_eq(gone, N / 2, "%d disconnects logged, not %d", gone, N / 2);
    for (int i = 1; i < N; i += 2)
        cr_assert_not(c[i].closed, "client %d was closed", i);
    for (int i = 1; i < N; i += 2)
        tclient_close(&c[i]);
    stop_clean();
}

/*
 * test_logpipe.c - a log nobody reads does not slow the game.
 *
 * The server's stderr is a pipe.  If whoever should read it stops (a hung
 * supervisor, a terminal scrolled back under tmux, a test), the pipe fills
 * after about 64 KB; a server that writes its log with blocking writes then
 * waits in write() for ever, and every player with it.  Here an ordinary
 * player A turns (a held key) while connections come and go as fast as a
 * test can make them, each one logging a connect and a disconnect line
 * (with --log-level debug, as tserver starts every server): first with the
 * log read as it comes, then with it never read after the server's
 * "listening" line.  A must keep at least 90% of its frame rate.  The
 * server must also still stop cleanly, its log unread.
 */
#include <criterion/criterion.h>

#include <signal.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "../lib/tclient.h"

#define ROOM "tests/integration/maps/room.map"

enum {
    WARMUP_MS = 4000,          /* churn before measuring: fills a pipe
                                * twice over (about 65 KB of log a
                                * second) */
    MEASURE_MS = 2000,         /* A's frames are counted over this */
    CHURN_PER_STEP = 10,       /* connections opened and closed per step */
    STEP_MS = 33,              /* A presses a key this often (a tick) */
    PIPE_BYTES = 64 * 1024,    /* what a pipe holds unread (Linux) */
    KEEP_PERCENT = 90          /* of A's frame rate with the log read */
};

/* Open and close CHURN_PER_STEP connections: each one is a connect and a
 * disconnect line in the server's log. */
static void churn(int port)
{
    for (int i = 0; i < CHURN_PER_STEP; i++) {
        int fd = tclient_socket(port, 0);
        if (fd >= 0)
            close(fd);
    }
}

/* A's frames over ms while it turns and connections churn; the log is read
 * as it comes unless the server was started with log_unread. */
static uint64_t frames_while_churning(struct tserver *srv, struct tclient *a,
                                      int ms)
{
    uint64_t f0 = a->frames;
    int64_t end = tclient_now_ms() + ms;
    while (tclient_now_ms() < end) {
        tclient_send_str(a, "d");
        churn(srv->port);
        tserver_read_log(srv);
        tclient_pump(a, STEP_MS);
    }
    cr_assert_not(a->closed, "the server closed A");
    return a->frames - f0;
}

/* What one run saw. */
struct outcome {
    uint64_t frames; /* A's, over MEASURE_MS */
    size_t warmed;   /* bytes of log read by the end of the warm-up */
    size_t logged;   /* bytes of log read */
    int stopped;     /* tserver_stop()'s status: 0 for a clean exit */
};

/* One run: a server whose log is read, or not; A's frames while churning,
 * after a warm-up, then SIGTERM (stopping logs a few lines more: they must
 * not hang it either). */
static struct outcome run(bool unread)
{
    static const char *const flags[] = {"--map", ROOM, "--max-per-ip", "0",
                                        NULL};
    struct tserver srv;
    struct tserver_opts o = {.log_unread = unread};
    cr_assert_eq(tserver_start_opts(&srv, flags, &o), 0,
                 "server did not start:\n%s", srv.log ? srv.log : "");
    struct tclient a;
    cr_assert_eq(tclient_connect(&a, srv.port, TCLIENT_TELNET, 80, 24, 0), 0);
    cr_assert(tclient_wait_text(&a, "Heading=", 5000), "A got no frame");
    frames_while_churning(&srv, &a, WARMUP_MS);
    struct outcome r;
    r.warmed = srv.log_len;
    r.frames = frames_while_churning(&srv, &a, MEASURE_MS);
    tclient_close(&a);
    r.logged = srv.log_len;
    r.stopped = tserver_stop(&srv, SIGTERM, 5000);
    return r;
}

Test(logpipe, an_unread_log_does_not_slow_the_game, .timeout = 60)
{
    struct outcome read = run(false), unread = run(true);
    cr_log_info("A's frames: %llu with the log read (%zu bytes of it, %zu "
                "in the warm-up), %llu with it unread",
                (unsigned long long)read.frames, read.logged, read.warmed,
                (unsigned long long)unread.frames);
    /* The scenario logs enough to fill a pipe twice over before A's
     * frames are counted: with the log unread, the pipe is full by then.
     * (The margin matters: since silent connections became no players,
     * each logs two short lines, and a bound of 4 pipes over the whole
     * run was met by some runs and missed by others.) */
    cr_assert_gt(read.warmed, 2 * PIPE_BYTES, "only %zu bytes of log in "
                 "the warm-up", read.warmed);
    cr_assert_lt(unread.logged, PIPE_BYTES, "the unread log was read");
    cr_assert_gt(read.frames, 10, "A's baseline is only %llu frames",
                 (unsigned long long)read.frames);
    cr_assert_geq(unread.frames * 100, read.frames * KEEP_PERCENT,
                  "A got %llu frames with the log unread, %llu with it read",
                  (unsigned long long)unread.frames,
                  (unsigned long long)read.frames);
    cr_assert_eq(read.stopped, 0, "the server (log read) did not stop "
                 "cleanly");
    cr_assert_eq(unread.stopped, 0, "the server (log unread) did not stop "
                 "cleanly");
}

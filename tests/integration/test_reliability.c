/*
 * test_reliability.c - the failures an outside audit of the server found
 * (issue 15), one test each, every one written so that it fails on the
 * code the audit looked at (b35be7a) or wherever the bug lived on.
 *
 *  1. a client that has read everything is not dropped as stalled;
 *  2. no client, nor 32 of them, can flood the log;
 *  3. shrinking the window while a big frame is unsent keeps the client;
 *  5. connection churn costs idle viewers (almost) nothing;
 *  7. memory goes back after a resize-heavy soak;
 *  9. a half-closed client keeps getting frames, a closed one is freed.
 * (4, a log nobody reads, is test_logpipe.c; 6, --map naming a FIFO, is
 * test_cli.c; 8, map loader messages, test_map.c.)
 *
 * Every wait is bounded and every load is on loopback; each test ends its
 * server with SIGTERM and wants exit status 0.
 */
#include <criterion/criterion.h>
#include <errno.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include "../lib/tclient.h"
#include "log.h" /* the log's documented bounds */

#define ROOM "tests/integration/maps/room.map"

enum {
    SMALL_RCVBUF = 4096,        /* bytes: a receive buffer that fills fast */
    OUTQ_READY_MAX = 64 * 1024, /* bytes: the server holds frames back
                                 * while its kernel queue is longer
                                 * (server.c) */
    MESSAGE_WAIT_MS = 6000      /* the message line shows for 4 s */
};

static struct tserver srv;

static void start(const char *const *flags)
{
    const char *argv[48] = {"--map", ROOM};
    int n = 2;
    for (int i = 0; flags && flags[i] && n < 47; i++)
        argv[n++] = flags[i];
    argv[n] = NULL;
    cr_assert_eq(tserver_start(&srv, argv), 0, "server did not start:\n%s",
                 srv.log ? srv.log : "");
}

/* The server with a kernel send buffer of `sndbuf` bytes for each client
 * (tests/preload/sndbuf.c), so that a big frame waits in the server's own
 * buffer: on loopback the kernel would otherwise take megabytes. */
static void start_small_sndbuf(const char *const *flags, int sndbuf)
{
    static char preload[600], size[32];
    const char *dir = getenv("W3D_BUILD");
    snprintf(preload, sizeof preload, "LD_PRELOAD=%s/tests/preload/sndbuf.so",
             dir ? dir : "build");
    snprintf(size, sizeof size, "W3D_SNDBUF=%d", sndbuf);
    /* (an ASan server would refuse a library loaded before its runtime) */
    static const char *wrapper[] = {"env", preload, size,
                                    "ASAN_OPTIONS=verify_asan_link_order=0",
                                    NULL};
    const struct tserver_opts o = {.wrapper = wrapper};
    const char *argv[48] = {"--map", ROOM};
    int n = 2;
    for (int i = 0; flags && flags[i] && n < 47; i++)
        argv[n++] = flags[i];
    argv[n] = NULL;
    cr_assert_eq(tserver_start_opts(&srv, argv, &o), 0,
                 "server did not start:\n%s", srv.log ? srv.log : "");
}

static void stop_clean(void)
{
    cr_assert_eq(tserver_stop(&srv, SIGTERM, 5000), 0,
                 "server did not exit cleanly (status above)");
}

/* Pump c for ms milliseconds, whatever comes; false if it was closed. */
static bool pump_for(struct tclient *c, int ms)
{
    int64_t end = tclient_now_ms() + ms;
    while (tclient_now_ms() < end)
        if (tclient_pump(c, 50) < 0)
            return false;
    return !c->closed;
}

/* Sleep ms milliseconds without reading anything. */
static void pause_ms(int ms)
{
    poll(NULL, 0, ms);
}

/* --- 1. a client that has read everything is not stalled --------------------- */

/*
 * The audit's sequence: a 400x200 client with a 4 KiB receive buffer
 * presses R twice without reading (two whole-screen redraws: the kernel's
 * queue for it grows past what the server lets a client have before its
 * next frame, so frames are held back: "blocked"), turns right (its view
 * changes, the frame is held back), turns left again (its view is back to
 * the one its screen shows: nothing to draw), stands still, and then
 * reads everything.  On b35be7a the blocked state was refreshed only on
 * ticks where the client's view had changed, so it stayed blocked for
 * ever, and --stall-timeout (10 s) later the client was dropped: "stall
 * ... 0 bytes unsent, 0 in the kernel", without a goodbye.  It must stay
 * connected for 15 s while it reads, and still play after that.
 */
Test(reliability, a_client_that_read_everything_is_not_stalled,
     .timeout = 60)
{
    start(NULL);
    struct tclient v;
    cr_assert_eq(tclient_connect(&v, srv.port, TCLIENT_TELNET, 400, 200,
                                 SMALL_RCVBUF), 0);
    cr_assert(tclient_wait_text(&v, "Heading=", 5000), "no first frame");
    /* Until the "A joined" line goes, the view is not still. */
    cr_assert(tclient_wait_gone(&v, "joined", MESSAGE_WAIT_MS),
              "the join message stayed");
    pump_for(&v, 300);
    size_t mark = srv.log_len;

    cr_assert_eq(tclient_send_str(&v, "r"), 0);
    pause_ms(300);
    cr_assert_eq(tclient_send_str(&v, "r"), 0);
    pause_ms(300);
    cr_assert_eq(tclient_send_str(&v, "d"), 0);
    pause_ms(300);
    cr_assert_eq(tclient_send_str(&v, "a"), 0);
    pause_ms(1000);

    /* Now read everything, and keep reading, standing still. */
    uint64_t b0 = v.bytes;
    bool open = pump_for(&v, 15000);
    tserver_read_log(&srv);
    cr_assert(open, "the client was closed while reading:\n%s",
              srv.log + mark);
    /* The redraws were held in the kernel beyond the server's threshold
     * (else this did not test the blocked state). */
    cr_assert_gt(v.bytes - b0, OUTQ_READY_MAX, "only %llu bytes were "
                 "waiting", (unsigned long long)(v.bytes - b0));
    cr_assert_null(strstr(srv.log + mark, "stall"), "%s", srv.log + mark);
    /* And it plays on: a turn brings a frame. */
    uint64_t f0 = v.frames;
    cr_assert_eq(tclient_send_str(&v, "d"), 0);
    pump_for(&v, 1000);
    cr_assert_gt(v.frames, f0, "no frame after a turn");
    tclient_close(&v);
    stop_clean();
}

/* --- 3. shrinking the window while a big frame is unsent ---------------------- */

enum {
    SMALL_SNDBUF = 4096, /* bytes of kernel send buffer per client (the
                          * kernel doubles it) */
    UNSENT_MIN = 24 * 1024 /* bytes that cannot all have been in kernel
                            * buffers: the two sides hold about 16 KiB */
};

/* What the client does after the shrink, before it reads again. */
typedef void after_fn(struct tclient *v);

/*
 * A 400x200 client with a 4 KiB receive buffer, whose server-side send
 * buffer is small too, presses R without reading (a whole-screen redraw
 * of some 47 KB: most of it waits in the server's output buffer), shrinks
 * its window to 20x10, does `after`, and then reads everything.  It must
 * still be connected, get the rest of the big frame, and play on.
 */
static void shrink_with_frame_unsent(after_fn *after)
{
    static const char *const flags[] = {"--output-cap", "16384", NULL};
    start_small_sndbuf(flags, SMALL_SNDBUF);
    struct tclient v;
    cr_assert_eq(tclient_connect(&v, srv.port, TCLIENT_TELNET, 400, 200,
                                 SMALL_RCVBUF), 0);
    cr_assert(tclient_wait_text(&v, "Heading=", 5000), "no first frame");
    pump_for(&v, 300);
    size_t mark = srv.log_len;

    cr_assert_eq(tclient_send_str(&v, "r"), 0);
    pause_ms(300);
    cr_assert_eq(tclient_resize(&v, 20, 10), 0);
    pause_ms(300);
    after(&v);
    pause_ms(300);

    uint64_t b0 = v.bytes;
    bool open = pump_for(&v, 2000);
    tserver_read_log(&srv);
    cr_assert(open, "the client was closed:\n%s", srv.log + mark);
    cr_assert_gt(v.bytes - b0, UNSENT_MIN, "only %llu bytes were waiting: "
                 "no frame was unsent", (unsigned long long)(v.bytes - b0));
    cr_assert_null(strstr(srv.log + mark, "output-cap"), "%s",
                   srv.log + mark);
    uint64_t f0 = v.frames;
    cr_assert_eq(tclient_send_str(&v, "d"), 0);
    pump_for(&v, 1000);
    cr_assert_gt(v.frames, f0, "no frame after a turn");
    tclient_close(&v);
    stop_clean();
}

static void press_a_key(struct tclient *v)
{
    cr_assert_eq(tclient_send_str(v, "d"), 0);
}

/* An option request the server refuses: its reply queues behind the
 * frame. */
static void ask_an_option(struct tclient *v)
{
    static const unsigned char req[] = {255 /* IAC */, 253 /* DO */, 99};
    cr_assert_eq(tclient_send(v, req, sizeof req), 0);
}

/* The audit: b35be7a's fixed output buffer was reallocated to the new
 * size's worst frame plus --output-cap, or to what was pending if more;
 * with no room left, the next read closed the client ("output cap
 * exceeded"). */
Test(reliability, shrinking_with_a_big_frame_unsent_then_a_key,
     .timeout = 30)
{
    shrink_with_frame_unsent(press_a_key);
}

/* The same with a telnet reply after the shrink: the cap on what may be
 * pending must count the frame in flight at the size it was made. */
Test(reliability, shrinking_with_a_big_frame_unsent_then_a_reply,
     .timeout = 30)
{
    shrink_with_frame_unsent(ask_an_option);
}

/* --- 2. no client can flood the log ------------------------------------------- */

/* Bare sockets for clients that need no screen. */
struct crowd {
    int fd[64];
    int port[64]; /* each one's own port, as the log names it */
    int n;
    uint64_t received; /* bytes, all of them together */
};

static void crowd_open(struct crowd *c, int n)
{
    cr_assert_leq(n, 64);
    for (c->n = 0; c->n < n; c->n++) {
        int fd = tclient_socket(srv.port, 0);
        cr_assert_geq(fd, 0, "connect: %s", strerror(errno));
        int one = 1;
        setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
        struct sockaddr_in sa;
        socklen_t len = sizeof sa;
        getsockname(fd, (struct sockaddr *)&sa, &len);
        c->fd[c->n] = fd;
        c->port[c->n] = ntohs(sa.sin_port);
    }
}

/* Read and forget what came for connection i; false once it is closed. */
static bool crowd_drain(struct crowd *c, int i)
{
    if (c->fd[i] < 0)
        return false;
    for (;;) {
        unsigned char buf[65536];
        ssize_t n = recv(c->fd[i], buf, sizeof buf, 0);
        if (n > 0) {
            c->received += (uint64_t)n;
            continue;
        }
        if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK))
            return true;
        if (n < 0 && errno == EINTR)
            continue;
        close(c->fd[i]);
        c->fd[i] = -1;
        return false;
    }
}

static void crowd_send(struct crowd *c, int i, const void *p, size_t n)
{
    if (c->fd[i] >= 0)
        (void)send(c->fd[i], p, n, MSG_NOSIGNAL | MSG_DONTWAIT);
}

static int crowd_open_count(const struct crowd *c)
{
    int k = 0;
    for (int i = 0; i < c->n; i++)
        k += c->fd[i] >= 0;
    return k;
}

static void crowd_close(struct crowd *c)
{
    for (int i = 0; i < c->n; i++)
        if (c->fd[i] >= 0)
            close(c->fd[i]);
    c->n = 0;
}

static void crowd_naws(struct crowd *c, int i, unsigned w, unsigned h)
{
    unsigned char m[TCLIENT_NAWS_MAX];
    crowd_send(c, i, m, tclient_naws_bytes(w, h, m));
}

/* Lines in the log read so far, from byte `from`. */
static int log_lines(size_t from)
{
    int n = 0;
    for (size_t i = from; i < srv.log_len; i++)
        n += srv.log[i] == '\n';
    return n;
}

/*
 * The audit: NAWS alternating 401x200 and 402x201 both clamp to 400x200,
 * so the frame does not change, reads never pause (a resize pauses them
 * until the next tick), and b35be7a logged "size-clamped" for every read:
 * 32 clients from one address wrote 11,586 lines a second.  Here 32
 * clients (the default --max-per-ip) send such reports, each in its own
 * segment, at about 3 KB/s each (under --input-rate: nothing pauses), for
 * 5 s; a quarter of them alternate 1x1 and 999x999 instead, which clamp
 * to 20x10 and 400x200 and so really resize (at most once per tick).  The
 * log may take, over those T seconds, only what docs/operations.md ("Log
 * volume") promises: at most LOG_LIMIT_LINES lines per client and kind
 * per LOG_LIMIT_SECONDS, and all client-caused lines together at most
 * LOG_LIMITED_BURST + LOG_LIMITED_RATE x T, plus one "lines dropped" line
 * a second.
 */
Test(reliability, clamped_window_sizes_cannot_flood_the_log, .timeout = 60)
{
    enum { CLIENTS = 32, FLOOD_MS = 5000, STEP_MS = 3 };
    start(NULL);
    struct crowd c;
    crowd_open(&c, CLIENTS);
    for (int i = 0; i < CLIENTS; i++) {
        crowd_naws(&c, i, 401, 200);
        crowd_send(&c, i, "\r", 1); /* the name prompt: a player */
    }
    cr_assert(tserver_wait_log(&srv, "clients=32", 0, 5000),
              "not all connected:\n%s", srv.log);
    for (int k = 0; k < 50; k++) { /* their first frames */
        for (int i = 0; i < CLIENTS; i++)
            crowd_drain(&c, i);
        pause_ms(10);
    }
    tserver_read_log(&srv);
    size_t mark = srv.log_len;
    int64_t t0 = tclient_now_ms();
    uint64_t reports = 0;
    for (int step = 0; tclient_now_ms() - t0 < FLOOD_MS; step++) {
        for (int i = 0; i < CLIENTS; i++) {
            bool odd = step % 2;
            if (i % 4 == 3)
                crowd_naws(&c, i, odd ? 999 : 1, odd ? 999 : 1);
            else
                crowd_naws(&c, i, odd ? 402 : 401, odd ? 201 : 200);
            crowd_drain(&c, i);
            reports++;
        }
        tserver_read_log(&srv);
        pause_ms(STEP_MS);
    }
    tserver_read_log(&srv);
    double t = (double)(tclient_now_ms() - t0) / 1000.0;
    int lines = log_lines(mark);
    cr_log_info("%llu window sizes sent in %.1f s: %d log lines (%.0f/s)",
                (unsigned long long)reports, t, lines, lines / t);
    cr_assert_eq(crowd_open_count(&c), CLIENTS, "a client was closed:\n%s",
                 srv.log + mark);
    /* The flood was one: the server read (and b35be7a logged) more than
     * a thousand lines' worth. */
    cr_assert_gt(reports, 1000 * t, "only %llu reports sent",
                 (unsigned long long)reports);
    int bound = LOG_LIMITED_BURST + (int)(LOG_LIMITED_RATE * (t + 1)) +
                (int)t + 1;
    cr_assert_leq(lines, bound, "%d lines in %.1f s, the bound is %d; "
                  "the first of them:\n%.4000s", lines, t, bound,
                  srv.log + mark);
    /* ... and each client got at most its few lines of each kind. */
    for (int i = 0; i < CLIENTS; i++) {
        char needle[64];
        snprintf(needle, sizeof needle, "size-clamped 127.0.0.1 %d:",
                 c.port[i]);
        int n = tserver_count_log(&srv, needle, 0);
        cr_assert_leq(n, LOG_LIMIT_LINES, "client %d: %d size-clamped "
                      "lines", i, n);
        snprintf(needle, sizeof needle, "resize 127.0.0.1 %d ", c.port[i]);
        n = tserver_count_log(&srv, needle, 0);
        cr_assert_leq(n, LOG_LIMIT_LINES, "client %d: %d resize lines", i,
                      n);
    }
    /* What was held back is counted, once each client goes. */
    size_t before_close = srv.log_len;
    crowd_close(&c);
    cr_assert(tserver_wait_log(&srv, "clients=0", before_close, 5000),
              "the clients did not go:\n%s", srv.log + before_close);
    tserver_read_log(&srv);
    cr_assert(strstr(srv.log + mark, "more size-clamped lines suppressed"),
              "no count of the suppressed lines:\n%s",
              srv.log + before_close);
    stop_clean();
}

/* CPU time the server has used, in milliseconds (from /proc). */
static long server_cpu_ms(void)
{
    char path[64], buf[1024];
    snprintf(path, sizeof path, "/proc/%d/stat", (int)srv.pid);
    FILE *f = fopen(path, "r");
    if (!f)
        return -1;
    size_t n = fread(buf, 1, sizeof buf - 1, f);
    fclose(f);
    buf[n] = 0;
    const char *p = strrchr(buf, ')'); /* the name may hold spaces */
    unsigned long ut = 0, st = 0;
    if (!p || sscanf(p + 2, "%*c %*d %*d %*d %*d %*d %*u %*u %*u %*u %*u "
                     "%lu %lu", &ut, &st) != 2)
        return -1;
    return (long)((ut + st) * 1000 / (unsigned long)sysconf(_SC_CLK_TCK));
}

/* --- 5. connection churn and idle viewers ---------------------------------- */

/* Pump every viewer once, without waiting. */
static void pump_all_once(struct tclient *v, int n)
{
    for (int i = 0; i < n; i++)
        if (!v[i].closed)
            tclient_pump(&v[i], 0);
}

/* Pump every viewer until `until` (tclient_now_ms()). */
static void pump_all_until(struct tclient *v, int n, int64_t until)
{
    do {
        pump_all_once(v, n);
        pause_ms(2);
    } while (tclient_now_ms() < until);
}

/* Frames each viewer got since f0[], summed, and the most any got. */
static uint64_t frames_since(const struct tclient *v, int n,
                             const uint64_t *f0, uint64_t *max)
{
    uint64_t sum = 0;
    *max = 0;
    for (int i = 0; i < n; i++) {
        uint64_t d = v[i].frames - f0[i];
        sum += d;
        if (d > *max)
            *max = d;
    }
    return sum;
}

/* `cycles` connections from 127.0.0.1 (exempt from --connect-rate), one
 * every 1/hz s, each closed when the next one opens; every `join_every`th
 * sends a byte first and so becomes a player (0: none does).  The viewers
 * are pumped all the while.  Returns the seconds it took. */
static double churn(struct tclient *v, int n, int cycles, int hz,
                    int join_every)
{
    int64_t t0 = tclient_now_ms();
    int prev = -1;
    for (int i = 0; i < cycles; i++) {
        pump_all_until(v, n, t0 + (int64_t)i * 1000 / hz);
        if (prev >= 0)
            close(prev);
        prev = tclient_socket(srv.port, 0);
        cr_assert_geq(prev, 0, "connect: %s", strerror(errno));
        if (join_every > 0 && i % join_every == 0)
            cr_assert_eq(send(prev, "\r", 1, MSG_NOSIGNAL), 1);
    }
    pump_all_until(v, n, tclient_now_ms() + 1000 / hz);
    close(prev);
    return (double)(tclient_now_ms() - t0) / 1000.0;
}

/*
 * The audit: connections coming and going made every idle viewer redraw
 * (Online= and the join/leave line change for everyone): 900 idle viewers
 * went from 2% to 23% of a core at 10 connections a second.  Here 200
 * idle viewers (on the big map, far apart) watch, first 150 silent
 * connections at 30 a second, then the mix: 300 connections at 30
 * a second, every other one joining (a byte) and leaving.
 *
 *  - Silent connections never become players (since the first byte makes
 *    one) and must cost a viewer nothing: at most one frame each over the
 *    whole phase.  Holds now; failed on b35be7a, where every connection
 *    was a player at once.
 *  - Joins and leaves change the HUD of everyone, but an idle viewer
 *    should get at most one HUD update a second (the message stack and
 *    the roster coalescing in server.c: joins and leaves become one line
 *    and one change of Online= a second).
 */
Test(reliability, connection_churn_costs_idle_viewers_little, .timeout = 180)
{
    enum { VIEWERS = 200, HZ = 30, SILENT = 150, MIXED = 300,
           TICK_HZ = 30, SETTLE_MS = 5000 /* the message line: 4 s */ };
    static const char *const flags[] = {"--max-per-ip", "0", "--map",
                                        "maps/big.map", NULL};
    start(flags);
    static struct tclient v[VIEWERS];
    static uint64_t f0[VIEWERS];
    for (int i = 0; i < VIEWERS; i++)
        cr_assert_eq(tclient_connect(&v[i], srv.port, TCLIENT_TELNET, 80, 24,
                                     0), 0, "viewer %d", i);
    cr_assert(tclient_wait_all(v, VIEWERS, "Online=200", 60000),
              "not every viewer sees the 200");
    pump_all_until(v, VIEWERS, tclient_now_ms() + SETTLE_MS);

    /* Idle: nothing changes, nothing is sent. */
    uint64_t max;
    for (int i = 0; i < VIEWERS; i++)
        f0[i] = v[i].frames;
    pump_all_until(v, VIEWERS, tclient_now_ms() + 2000);
    uint64_t idle = frames_since(v, VIEWERS, f0, &max);
    cr_assert_leq(max, 1, "idle viewers got frames (%llu in all)",
                  (unsigned long long)idle);

    /* Silent churn. */
    for (int i = 0; i < VIEWERS; i++)
        f0[i] = v[i].frames;
    long cpu0 = server_cpu_ms();
    double t = churn(v, VIEWERS, SILENT, HZ, 0);
    long cpu_silent = server_cpu_ms() - cpu0;
    uint64_t sum = frames_since(v, VIEWERS, f0, &max);
    cr_log_info("silent churn: %d connections in %.1f s: %.2f frames per "
                "viewer (at most %llu), server CPU %ld ms (%.0f%% of a "
                "core)", SILENT, t, (double)sum / VIEWERS,
                (unsigned long long)max, cpu_silent,
                cpu_silent / (10.0 * t));
    cr_assert_leq(max, 1, "silent connections cost a viewer %llu frames",
                  (unsigned long long)max);

    /* The mix: every other connection joins, and leaves. */
    pump_all_until(v, VIEWERS, tclient_now_ms() + 500);
    for (int i = 0; i < VIEWERS; i++)
        f0[i] = v[i].frames;
    cpu0 = server_cpu_ms();
    t = churn(v, VIEWERS, MIXED, HZ, 2);
    pump_all_until(v, VIEWERS, tclient_now_ms() + 1000);
    t += 1.0;
    long cpu_mixed = server_cpu_ms() - cpu0;
    sum = frames_since(v, VIEWERS, f0, &max);
    double per_s = (double)sum / VIEWERS / t;
    cr_log_info("mixed churn: %d connections (%d joining) in %.1f s: %.1f "
                "frames per viewer per second (at most %.1f), server CPU "
                "%ld ms (%.0f%% of a core)", MIXED, MIXED / 2, t, per_s,
                max / t, cpu_mixed, cpu_mixed / (10.0 * t));
    for (int i = 0; i < VIEWERS; i++)
        cr_assert_not(v[i].closed, "viewer %d was closed", i);
    /* Never more than a frame per tick for any viewer. */
    cr_assert_leq(max, (uint64_t)(TICK_HZ * (t + 1)), "a viewer got %llu "
                  "frames in %.1f s", (unsigned long long)max, t);
    /* On average at most one HUD update a second (a little more where a
     * joiner spawns in a viewer's sight: a change of its scene, not of
     * the HUD, so the bound is on the viewers as a whole). */
    cr_assert_leq(per_s, 1.2, "viewers got %.2f frames a second on average "
                  "while connections churned: want at most one HUD update a "
                  "second", per_s);
    for (int i = 0; i < VIEWERS; i++)
        tclient_close(&v[i]);
    stop_clean();
}

/* --- 7. memory goes back after a resize soak ------------------------------------ */

/*
 * The audit: 2.3 MB resident at start, 48-49 MB during a soak of clients
 * resizing between small windows and 400x200, and still 30 MB once they
 * had all gone: glibc keeps freed memory for reuse (and frames of 400x200,
 * two of 960 KB per client, raise its mmap threshold, so that later ones
 * come from the heap), and the server never asked for it back.  Here
 * SOAK_CLIENTS clients alternate 20x10 and 400x200 every SOAK_STEP_MS for
 * SOAK_MS, reading (and discarding) their frames, then disconnect; the
 * server's resident memory must come back to within RSS_FACTOR of what it
 * was before they came.  (Not under ASan, whose allocator keeps freed
 * memory in quarantine on purpose.)
 */
Test(reliability, memory_goes_back_after_a_resize_soak, .timeout = 90)
{
    enum { SOAK_CLIENTS = 32, SOAK_MS = 8000, SOAK_STEP_MS = 100,
           RSS_FACTOR = 2, BIG_FRAME_MIN = 40000 };
    static const char *const flags[] = {"--max-per-ip", "0", "--map",
                                        "maps/arena.map", NULL};
    start(flags);
    pause_ms(300);
    long rss0 = tserver_rss_kib(&srv);
    struct crowd c;
    crowd_open(&c, SOAK_CLIENTS);
    for (int i = 0; i < c.n; i++)
        crowd_send(&c, i, "\r", 1); /* players, at a made-up name */
    long peak = 0;
    uint64_t steps = 0;
    int64_t t0 = tclient_now_ms(), next = t0;
    while (tclient_now_ms() - t0 < SOAK_MS) {
        if (tclient_now_ms() >= next) {
            /* Every other step 20x10; in between 400x200 or, so that the
             * sizes freed and allocated differ, one of a few others. */
            static const unsigned sizes[][2] = {{400, 200}, {300, 150},
                                                {400, 200}, {160, 120},
                                                {400, 200}, {240, 60}};
            for (int i = 0; i < c.n; i++) {
                const unsigned *z = sizes[(steps / 2 + (uint64_t)i) % 6];
                bool small = steps % 2 == 1;
                crowd_naws(&c, i, small ? 20 : z[0], small ? 10 : z[1]);
            }
            steps++;
            /* (never two at once: the server would read both together,
             * and only the last size counts) */
            next = tclient_now_ms() + SOAK_STEP_MS;
            long rss = tserver_rss_kib(&srv);
            if (rss > peak)
                peak = rss;
        }
        for (int i = 0; i < c.n; i++)
            crowd_drain(&c, i);
        tserver_read_log(&srv);
        pause_ms(5);
    }
    /* All small again, still connected. */
    for (int i = 0; i < c.n; i++)
        crowd_naws(&c, i, 20, 10);
    for (int k = 0; k < 100; k++) {
        for (int i = 0; i < c.n; i++)
            crowd_drain(&c, i);
        pause_ms(10);
    }
    long rss_small = tserver_rss_kib(&srv);
    cr_assert_eq(crowd_open_count(&c), SOAK_CLIENTS, "a client was closed:"
                 "\n%s", srv.log);
    /* How often they resized, for the record (the stats lines count
     * it). */
    size_t at = srv.log_len;
    kill(srv.pid, SIGUSR1);
    int64_t end = tclient_now_ms() + 3000;
    while (tserver_count_log(&srv, " resizes=", at) < SOAK_CLIENTS &&
           tclient_now_ms() < end) {
        for (int i = 0; i < c.n; i++)
            crowd_drain(&c, i);
        tserver_read_log(&srv);
        pause_ms(10);
    }
    int resizes = 0;
    for (const char *p = srv.log + at; (p = strstr(p, " resizes=")); p++)
        resizes += atoi(p + 9);
    crowd_close(&c);
    cr_assert(tserver_wait_log(&srv, "clients=0", at, 5000),
              "the clients did not go");
    pause_ms(500);
    long rss1 = tserver_rss_kib(&srv);
    cr_log_info("RSS: %ld KiB at start, %ld at the peak of %d clients "
                "(%d resizes, %llu steps), %ld with all of them at 20x10, "
                "%ld after they went; server CPU %ld ms",
                rss0, peak, SOAK_CLIENTS, resizes, (unsigned long long)steps,
                rss_small, rss1, server_cpu_ms());
    /* The soak was one: every client got many whole 400x200 frames
     * (some 47 KB each; on a busy machine the server reads two reports
     * at once now and then, and only the last size counts). */
    cr_assert_gt(c.received, (uint64_t)SOAK_CLIENTS * 10 * BIG_FRAME_MIN,
                 "only %llu bytes of frames", (unsigned long long)c.received);
#ifndef __SANITIZE_ADDRESS__
    cr_assert_leq(rss1, RSS_FACTOR * rss0, "RSS %ld KiB after the soak, "
                  "%ld before it", rss1, rss0);
#endif
    stop_clean();
}

/* --- 9. half-closed clients ------------------------------------------------- */

/*
 * nc -N, or a script that sends its keys and then shuts its sending side
 * (shutdown(SHUT_WR)): the connection is still open the other way, and the
 * player should go on seeing the game.  b35be7a took the end of its input
 * for a close and dropped it at once, before it ever got a frame.  The
 * client here joins (Enter: a made-up name), shuts its
 * sending side, and must get its frames: the first one, then one for each
 * change it can see (B joining and leaving).
 */
Test(reliability, a_half_closed_client_keeps_getting_frames, .timeout = 30)
{
    start(NULL);
    struct tclient h;
    cr_assert_eq(tclient_connect(&h, srv.port, TCLIENT_RAW, 80, 24, 0), 0);
    cr_assert_eq(tclient_send_str(&h, "\r"), 0);
    cr_assert_eq(shutdown(h.fd, SHUT_WR), 0, "%s", strerror(errno));
    cr_assert(tclient_wait_text(&h, "Online=1", 5000), "no frame after the "
              "half-close:\n%s", srv.log);

    struct tclient b;
    cr_assert_eq(tclient_connect(&b, srv.port, TCLIENT_TELNET, 80, 24, 0), 0);
    cr_assert(tclient_wait_text(&b, "Online=2", 5000), "B got no frame");
    cr_assert(tclient_wait_text(&h, "Online=2", 3000), "the half-closed "
              "client did not see B join:\n%s", srv.log);
    tclient_close(&b);
    cr_assert(tclient_wait_text(&h, "Online=1", 3000), "the half-closed "
              "client did not see B leave");
    cr_assert_not(h.closed, "the half-closed client was closed");
    tserver_read_log(&srv);
    cr_assert_eq(tserver_count_log(&srv, "disconnect ", 0), 1,
                 "only B should have gone:\n%s", srv.log);
    tclient_close(&h);
    stop_clean();
}

/* The time from `since` (tclient_now_ms()) until the log has `want`
 * disconnect lines, or -1 after timeout_ms. */
static int64_t ms_until_disconnects(int want, int64_t since, int timeout_ms)
{
    int64_t end = since + timeout_ms;
    for (;;) {
        tserver_read_log(&srv);
        if (tserver_count_log(&srv, "disconnect ", 0) >= want)
            return tclient_now_ms() - since;
        if (tclient_now_ms() > end)
            return -1;
        pause_ms(10);
    }
}

/*
 * Keeping half-closed clients must not keep the ones that went altogether:
 * a client that closes its socket (its end of input looks the same to the
 * server as a half-close) is freed within FREED_MS, whether it closed
 * right after its first key, while playing, after it had half-closed and
 * watched for a while (nc -N, then Ctrl-C), or without ever sending a
 * byte.  Each of them first reads what it was sent, so that its close is
 * a FIN, not a reset.
 */
Test(reliability, a_closed_client_is_freed_promptly, .timeout = 30)
{
    enum { FREED_MS = 2000 };
    start(NULL);
    pause_ms(300); /* (the loop's own descriptors come after "listening") */
    int fds0 = tserver_fds(&srv);
    /* A key, then close soon after. */
    struct tclient c;
    cr_assert_eq(tclient_connect(&c, srv.port, TCLIENT_RAW, 80, 24, 0), 0);
    cr_assert_eq(tclient_send_str(&c, "\r"), 0);
    cr_assert(tserver_wait_log(&srv, "join ", 0, 3000), "no join:\n%s",
              srv.log);
    pump_for(&c, 100);
    int64_t t = tclient_now_ms();
    tclient_close(&c);
    int64_t took = ms_until_disconnects(1, t, FREED_MS);
    cr_assert_geq(took, 0, "a client closed after its key was kept:\n%s",
                  srv.log);
    cr_log_info("closed after its key: freed in %lld ms", (long long)took);

    /* Playing, having read its frames, then close. */
    cr_assert_eq(tclient_connect(&c, srv.port, TCLIENT_TELNET, 80, 24, 0), 0);
    cr_assert(tclient_wait_text(&c, "Online=1", 5000), "no frame");
    pump_for(&c, 300);
    t = tclient_now_ms();
    tclient_close(&c);
    took = ms_until_disconnects(2, t, FREED_MS);
    cr_assert_geq(took, 0, "a player that closed was kept:\n%s", srv.log);
    cr_log_info("closed while playing: freed in %lld ms", (long long)took);

    /* Half-closed, watching; then closed. */
    cr_assert_eq(tclient_connect(&c, srv.port, TCLIENT_RAW, 80, 24, 0), 0);
    cr_assert_eq(tclient_send_str(&c, "\r"), 0);
    cr_assert_eq(shutdown(c.fd, SHUT_WR), 0, "%s", strerror(errno));
    cr_assert(tclient_wait_text(&c, "Online=1", 5000), "no frame");
    pump_for(&c, 1500);
    t = tclient_now_ms();
    tclient_close(&c);
    took = ms_until_disconnects(3, t, FREED_MS);
    cr_assert_geq(took, 0, "a half-closed client that then closed was "
                  "kept:\n%s", srv.log);
    cr_log_info("half-closed, then closed: freed in %lld ms", (long long)took);

    /* Silent, then close: it was never a player. */
    int fd = tclient_socket(srv.port, 0);
    cr_assert_geq(fd, 0);
    cr_assert(tserver_wait_log(&srv, "clients=1", 0, 3000));
    char buf[256];
    pause_ms(100);
    while (recv(fd, buf, sizeof buf, 0) > 0)
        ;
    t = tclient_now_ms();
    close(fd);
    took = ms_until_disconnects(4, t, FREED_MS);
    cr_assert_geq(took, 0, "a silent connection that closed was kept:\n%s",
                  srv.log);
    cr_log_info("closed silent: freed in %lld ms", (long long)took);
    int64_t end = tclient_now_ms() + FREED_MS;
    while (tserver_fds(&srv) != fds0 && tclient_now_ms() < end)
        pause_ms(10);
    cr_assert_eq(tserver_fds(&srv), fds0, "descriptors: %d before, %d after",
                 fds0, tserver_fds(&srv));
    stop_clean();
}

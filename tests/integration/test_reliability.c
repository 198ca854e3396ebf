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

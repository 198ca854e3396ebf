/*
 * test_hostile.c - w3d-server against hostile and broken clients.
 *
 * Every test follows one pattern.  A server starts (on a free port, with
 * the limit under test set short by a flag); an ordinary player A joins and
 * turns continuously while the test counts the frames it receives: first
 * alone (the baseline), then while the hostile clients do their worst.  A
 * must keep at least 70% of its baseline rate, the hostile clients must be
 * dealt with as the limits say (and the log must say so), and afterwards the
 * server's descriptors must be back to the count before the attack, its
 * resident memory too (within a small slack; not under ASan, whose
 * quarantine holds freed memory on purpose: LeakSanitizer checks for leaks
 * at exit instead), and it must exit 0 on SIGTERM.
 *
 * The hostile clients are bare sockets driven between A's pumps, so that
 * one thread of the test plays everyone and each run does the same things
 * in the same order.  Everything is bounded in time.  A's side (its frame
 * rate, the server's resources, the log) is measured with the helpers of
 * tests/lib/attack.h.
 */
#include <criterion/criterion.h>
#include <errno.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include "../lib/attack.h"
#include "../lib/rng.h"
#include "../lib/tclient.h"

#define ROOM "tests/integration/maps/room.map"

enum {
    IAC = 255, DONT = 254, DO = 253, WONT = 252, WILL = 251, SB = 250,
    SE = 240, OPT_NAWS = 31,
    HOSTILE_MAX = 256
};

static struct tserver srv;

/* --- the server and the ordinary player ------------------------------------- */

static void start_opts(const char *const *flags, const struct tserver_opts *o)
{
    const char *argv[48] = {"--map", ROOM};
    int n = 2;
    for (int i = 0; flags && flags[i] && n < 47; i++)
        argv[n++] = flags[i];
    argv[n] = NULL;
    cr_assert_eq(tserver_start_opts(&srv, argv, o), 0,
                 "server did not start:\n%s", srv.log ? srv.log : "");
}

static void start(const char *const *flags)
{
    start_opts(flags, NULL);
}

static void stop_clean(void)
{
    cr_assert_eq(tserver_stop(&srv, SIGTERM, 5000), 0,
                 "server did not exit cleanly (status above)");
}

/* --- hostile sockets ------------------------------------------------------------ */

struct hostile {
    int fd[HOSTILE_MAX];
    int n;
    uint64_t sent, received;
    uint64_t got[HOSTILE_MAX]; /* bytes received per connection */
    uint64_t rng;
};

static uint64_t rnd(struct hostile *h)
{
    return rng_xorshift64(&h->rng);
}

static int hostile_open(struct hostile *h, int rcvbuf)
{
    cr_assert_lt(h->n, HOSTILE_MAX);
    int fd = tclient_socket(srv.port, rcvbuf);
    cr_assert_geq(fd, 0, "connect: %s", strerror(errno));
    h->fd[h->n++] = fd;
    return h->n - 1;
}

/* Read what is there; false (and the socket closed, fd -1) once the
 * server has closed or reset it. */
static bool hostile_drain(struct hostile *h, int i)
{
    if (h->fd[i] < 0)
        return false;
    for (;;) {
        unsigned char buf[65536];
        ssize_t n = recv(h->fd[i], buf, sizeof buf, 0);
        if (n > 0) {
            h->received += (uint64_t)n;
            continue;
        }
        if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK))
            return true;
        if (n < 0 && errno == EINTR)
            continue;
        close(h->fd[i]);
        h->fd[i] = -1;
        return false;
    }
}

/* Send without blocking: whatever does not fit now is dropped.  Returns
 * the bytes sent; false-y on a closed socket. */
static size_t hostile_send(struct hostile *h, int i, const void *p, size_t n)
{
    if (h->fd[i] < 0)
        return 0;
    ssize_t k = send(h->fd[i], p, n, MSG_NOSIGNAL | MSG_DONTWAIT);
    if (k > 0) {
        h->sent += (uint64_t)k;
        return (size_t)k;
    }
    if (k < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) {
        close(h->fd[i]);
        h->fd[i] = -1;
    }
    return 0;
}

/* A window size and Enter, as a terminal's first bytes and a player's
 * answer to the name prompt (a made-up name): a player, getting frames of
 * that size. */
static void hostile_naws_enter(struct hostile *h, int i, unsigned w,
                               unsigned ht)
{
    unsigned char m[TCLIENT_NAWS_MAX + 1];
    size_t n = tclient_naws_bytes(w, ht, m);
    m[n++] = '\r';
    hostile_send(h, i, m, n);
}

static int hostile_open_count(const struct hostile *h)
{
    int n = 0;
    for (int i = 0; i < h->n; i++)
        n += h->fd[i] >= 0;
    return n;
}

/* Keep A playing, with step between its pumps, until every connection of
 * h is closed or ms have passed; returns how many are still open. */
static int play_until_closed(struct tclient *a, struct hostile *h, int ms,
                             attack_step_fn *step, void *ctx)
{
    int64_t end = tclient_now_ms() + ms;
    while (hostile_open_count(h) > 0 && tclient_now_ms() < end)
        attack_frames_while(a, 100, step, ctx);
    return hostile_open_count(h);
}

static void hostile_close_all(struct hostile *h)
{
    for (int i = 0; i < h->n; i++)
        if (h->fd[i] >= 0)
            close(h->fd[i]);
    h->n = 0;
}

/* An RST instead of a FIN: SO_LINGER with a zero timeout, then close. */
static void hostile_reset(struct hostile *h, int i)
{
    struct linger l = {1, 0};
    setsockopt(h->fd[i], SOL_SOCKET, SO_LINGER, &l, sizeof l);
    close(h->fd[i]);
    h->fd[i] = -1;
}

/* --- random bytes ------------------------------------------------------------- */

static void random_step(void *ctx, int64_t ms)
{
    (void)ms;
    struct hostile *h = ctx;
    for (int i = 0; i < h->n; i++) {
        if (h->fd[i] < 0) { /* it quit (a random 'q') or was closed */
            h->fd[i] = tclient_socket(srv.port, 0);
            if (h->fd[i] < 0)
                continue;
        }
        unsigned char buf[512];
        for (size_t k = 0; k < sizeof buf; k++)
            buf[k] = (unsigned char)(rnd(h) >> 32);
        hostile_send(h, i, buf, sizeof buf);
        hostile_drain(h, i);
    }
}

Test(hostile, random_bytes, .timeout = 60)
{
    static const char *const flags[] = {"--max-per-ip", "0", NULL};
    start(flags);
    struct tclient a;
    struct attack_usage u0;
    uint64_t alone = attack_join_and_measure(&srv, &a, &u0);

    struct hostile h = {.rng = 0x9E3779B97F4A7C15u};
    for (int i = 0; i < 6; i++)
        hostile_open(&h, 0);
    uint64_t attacked = attack_frames_while(&a, ATTACK_MEASURE_MS * 2,
                                            random_step, &h);
    attack_assert_rate_held(alone, attacked, "random bytes");
    cr_assert_gt(h.sent, 6 * 10000, "only %llu random bytes sent",
                 (unsigned long long)h.sent);
    hostile_close_all(&h);
    attack_leave_recovered(&srv, &a, u0, stop_clean);
}

/* --- subnegotiation without an end ------------------------------------------- */

struct sb_ctx {
    struct hostile h;
    int64_t slow_next;
};

static void endless_sb_step(void *ctx, int64_t ms)
{
    struct sb_ctx *x = ctx;
    static const unsigned char junk[2048] = {7}; /* no IAC: never an SE */
    /* Connection 0 fast (2 KB per step, over the input rate), connection 1
     * slowly (50 bytes per second, under it). */
    hostile_send(&x->h, 0, junk, sizeof junk);
    if (ms >= x->slow_next) {
        hostile_send(&x->h, 1, junk, 5);
        x->slow_next = ms + 100;
    }
    hostile_drain(&x->h, 0);
    hostile_drain(&x->h, 1);
}

Test(hostile, endless_subnegotiation, .timeout = 60)
{
    static const char *const flags[] = {"--input-flood-timeout", "1",
                                        "--negotiation-timeout", "1.5",
                                        NULL};
    start(flags);
    struct tclient a;
    struct attack_usage u0;
    uint64_t alone = attack_join_and_measure(&srv, &a, &u0);

    size_t mark = srv.log_len;
    struct sb_ctx x;
    memset(&x, 0, sizeof x);
    static const unsigned char start_sb[] = {IAC, SB, OPT_NAWS};
    hostile_open(&x.h, 0);
    hostile_open(&x.h, 0);
    hostile_send(&x.h, 0, start_sb, sizeof start_sb);
    hostile_send(&x.h, 1, start_sb, sizeof start_sb);
    uint64_t attacked = attack_frames_while(&a, ATTACK_MEASURE_MS * 2,
                                            endless_sb_step, &x);
    attack_assert_rate_held(alone, attacked, "endless subnegotiation");
    /* The fast one is closed as a flood, the slow one for never
     * negotiating (an unfinished NAWS is no window size). */
    cr_assert_eq(play_until_closed(&a, &x.h, 5000, endless_sb_step, &x), 0,
                 "an endless SB still open");
    cr_assert(attack_wait_log_count(&srv, &a, "reason=\"input flood\"", mark,
                                    1, 3000));
    cr_assert(attack_wait_log_count(&srv, &a,
                                    "reason=\"negotiation timeout\"", mark, 1,
                                    3000));
    cr_assert(strstr(srv.log + mark, "warn input-flood"));
    cr_assert(strstr(srv.log + mark, "warn negotiation-timeout"));
    hostile_close_all(&x.h);
    attack_leave_recovered(&srv, &a, u0, stop_clean);
}

/* --- a flood of option requests ---------------------------------------------- */

static void option_step(void *ctx, int64_t ms)
{
    (void)ms;
    struct hostile *h = ctx;
    unsigned char m[3 * 256];
    size_t n = 0;
    for (int k = 0; k < 256; k++) {
        unsigned char opt = (unsigned char)rnd(h);
        static const unsigned char verbs[] = {WILL, DO, WONT, DONT};
        /* Toggle ECHO and SGA (each toggle changes a state, so each gets
         * an answer), and ask for random options (refused once). */
        if (k % 4 == 0)
            opt = (unsigned char)(k % 8 ? 1 : 3);
        m[n++] = IAC;
        m[n++] = verbs[rnd(h) % 4];
        m[n++] = opt;
    }
    for (int i = 0; i < h->n; i++) {
        hostile_send(h, i, m, n);
        if (i % 2 == 0) /* half of them read the answers, half never do */
            hostile_drain(h, i);
    }
}

Test(hostile, option_request_flood, .timeout = 60)
{
    static const char *const flags[] = {"--input-flood-timeout", "1", NULL};
    start(flags);
    struct tclient a;
    struct attack_usage u0;
    uint64_t alone = attack_join_and_measure(&srv, &a, &u0);

    size_t mark = srv.log_len;
    struct hostile h = {.rng = 12345};
    for (int i = 0; i < 4; i++)
        hostile_open(&h, 0);
    uint64_t attacked = attack_frames_while(&a, ATTACK_MEASURE_MS * 2,
                                            option_step, &h);
    attack_assert_rate_held(alone, attacked, "option flood");
    cr_assert_eq(play_until_closed(&a, &h, 5000, option_step, &h), 0,
                 "an option flooder still open");
    cr_assert(attack_wait_log_count(&srv, &a, "disconnect ", mark, 4, 3000));
    tserver_read_log(&srv);
    int floods =
        tserver_count_log(&srv, "reason=\"input flood\"", mark) +
        tserver_count_log(&srv, "reason=\"output cap exceeded\"", mark);
    cr_assert_eq(floods, 4, "want 4 flooders closed by a limit, got %d:\n%s",
                 floods, srv.log + mark);
    hostile_close_all(&h);
    attack_leave_recovered(&srv, &a, u0, stop_clean);
}

/* --- NAWS of 0x0, 1x1 and 65535x65535 ----------------------------------------- */

struct naws_ctx {
    struct hostile h;
};

static void naws_step(void *ctx, int64_t ms)
{
    (void)ms;
    struct naws_ctx *x = ctx;
    for (int i = 0; i < x->h.n; i++) {
        hostile_send(&x->h, i, "d", 1); /* keep their frames changing */
        hostile_drain(&x->h, i);
    }
}

Test(hostile, naws_extremes_are_clamped, .timeout = 60)
{
    start(NULL);
    struct tclient a;
    struct attack_usage u0;
    uint64_t alone = attack_join_and_measure(&srv, &a, &u0);

    size_t mark = srv.log_len;
    struct naws_ctx x;
    memset(&x, 0, sizeof x);
    static const unsigned sizes[][2] = {{0, 0}, {1, 1}, {65535, 65535},
                                        {0, 65535}};
    for (int i = 0; i < 4; i++) {
        hostile_open(&x.h, 0);
        hostile_naws_enter(&x.h, i, sizes[i][0], sizes[i][1]);
    }
    uint64_t attacked = attack_frames_while(&a, ATTACK_MEASURE_MS * 2,
                                            naws_step, &x);
    attack_assert_rate_held(alone, attacked, "extreme window sizes");
    cr_assert_eq(hostile_open_count(&x.h), 4, "a NAWS client was closed");
    tserver_read_log(&srv);
    const char *log = srv.log + mark;
    /* A window below the minimum gets a frame its own size that says so
     * (session_resize), not a clamped one the terminal would wrap. */
    cr_assert(strstr(log, "resize 127.0.0.1") && !strstr(log, "asked 1x1"),
              "1x1:\n%s", log);
    cr_assert(strstr(log, "asked 1000x1000, sending 400x200"), "65535:\n%s",
              log);
    cr_assert(strstr(log, "asked 80x1000, sending 80x200"), "0x65535:\n%s",
              log);
    cr_assert_eq(tserver_count_log(&srv, "size-clamped", mark), 2,
                 "0x0 is no size:\n%s", log);
    /* Each got frames, and the 400x200 client its big ones. */
    cr_assert_gt(x.h.received, 200 * 400, "the clamped clients got %llu "
                 "bytes", (unsigned long long)x.h.received);
    hostile_close_all(&x.h);
    attack_leave_recovered(&srv, &a, u0, stop_clean);
}

/* --- a flood of resizes ----------------------------------------------------------- */

static void resize_step(void *ctx, int64_t ms)
{
    (void)ms;
    struct hostile *h = ctx;
    /* Each step, every client sends ten or eleven window sizes alternating
     * between 20x10 and 400x200, each report in its own segment
     * (TCP_NODELAY).  The count alternates too, so that consecutive steps
     * end on different sizes: however the server's reads group the
     * reports (only the last of a read counts), every step asks for a
     * real change. */
    static int step;
    int reports = 10 + step++ % 2;
    for (int i = 0; i < h->n; i++) {
        for (int k = 0; k < reports; k++) {
            unsigned char m[TCLIENT_NAWS_MAX];
            size_t n = tclient_naws_bytes(k % 2 ? 400 : 20, k % 2 ? 200 : 10, m);
            hostile_send(h, i, m, n);
        }
        hostile_drain(h, i);
    }
}

Test(hostile, resize_flood_costs_one_resize_per_tick, .timeout = 60)
{
    start(NULL);
    struct tclient a;
    struct attack_usage u0;
    uint64_t alone = attack_join_and_measure(&srv, &a, &u0);

    struct hostile h;
    memset(&h, 0, sizeof h);
    for (int i = 0; i < 4; i++) {
        int k = hostile_open(&h, 0);
        int one = 1;
        setsockopt(h.fd[k], IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    }
    int64_t t0 = tclient_now_ms();
    uint64_t attacked = attack_frames_while(&a, ATTACK_MEASURE_MS * 2,
                                            resize_step, &h);
    double seconds = (double)(tclient_now_ms() - t0) / 1000.0;
    attack_assert_rate_held(alone, attacked, "resize flood");
    /* The server resized each of them at most once per tick (30 Hz),
     * however many reports it was sent: the count of every client's
     * resizes in the stats lines (the log holds only a few "resize" lines
     * per client). */
    size_t at = srv.log_len;
    kill(srv.pid, SIGUSR1);
    cr_assert(attack_wait_log_count(&srv, &a, " resizes=", at, 5, 3000),
              "no stats lines:\n%s", srv.log + at);
    int resizes = 0;
    for (const char *p = srv.log + at; (p = strstr(p, " resizes=")); p++)
        resizes += atoi(p + 9);
    cr_log_info("%d resizes for 4 clients in %.1f s", resizes, seconds);
    cr_assert_leq(resizes, (int)(4 * 30 * (seconds + 0.5)),
                  "%d resizes for 4 clients in %.1f s", resizes, seconds);
    cr_assert_gt(resizes, 4, "no resizes at all");
    hostile_close_all(&h);
    attack_leave_recovered(&srv, &a, u0, stop_clean);
}

/* --- slowloris ------------------------------------------------------------------ */

struct slow_ctx {
    struct hostile h;
    int64_t next;
};

static void slow_step(void *ctx, int64_t ms)
{
    struct slow_ctx *x = ctx;
    bool send_now = ms >= x->next;
    if (send_now)
        x->next = ms + 700; /* one byte every 0.7 s on each */
    for (int i = 0; i < x->h.n; i++) {
        if (send_now && i % 3 != 2) /* i % 3 == 2 send nothing at all */
            hostile_send(&x->h, i, "\x18", 1); /* Ctrl-X: not a key, in
                                                 * play or the name prompt */
        hostile_drain(&x->h, i);
    }
}

Test(hostile, slowloris_is_timed_out, .timeout = 60)
{
    static const char *const flags[] = {"--negotiation-timeout", "1.5",
                                        "--idle-timeout", "3",
                                        "--max-per-ip", "0", NULL};
    start(flags);
    struct tclient a;
    struct attack_usage u0;
    uint64_t alone = attack_join_and_measure(&srv, &a, &u0);

    size_t mark = srv.log_len;
    struct slow_ctx x;
    memset(&x, 0, sizeof x);
    /* Three kinds, three of each: Ctrl-X every 0.7 s with no negotiation;
     * a NAWS once, then Ctrl-X every 0.7 s (a terminal, but no key); and
     * nothing at all. */
    for (int i = 0; i < 9; i++) {
        hostile_open(&x.h, 0);
        if (i % 3 == 1) {
            unsigned char m[TCLIENT_NAWS_MAX];
            size_t n = tclient_naws_bytes(80, 24, m);
            hostile_send(&x.h, i, m, n);
        }
    }
    uint64_t attacked = attack_frames_while(&a, ATTACK_MEASURE_MS * 2,
                                            slow_step, &x);
    attack_assert_rate_held(alone, attacked, "slowloris");
    int open = play_until_closed(&a, &x.h, 8000, slow_step, &x);
    tserver_read_log(&srv);
    cr_assert_eq(open, 0, "%d slow clients still open:\n%s", open,
                 srv.log + mark);
    cr_assert(attack_wait_log_count(&srv, &a,
                                    "reason=\"negotiation timeout\"", mark, 6,
                                    3000), "negotiation timeouts:\n%s",
              srv.log + mark);
    cr_assert(attack_wait_log_count(&srv, &a, "reason=\"idle timeout\"", mark,
                                    3, 3000),
              "idle timeouts:\n%s", srv.log + mark);
    /* A kept pressing keys: it is still there. */
    cr_assert_gt(attack_frames_while(&a, 300, NULL, NULL), 0);
    hostile_close_all(&x.h);
    attack_leave_recovered(&srv, &a, u0, stop_clean);
}

/* --- a flood of keys at 1 MB/s -------------------------------------------------- */

struct flood_ctx {
    struct hostile h;
    int64_t last_ms;
};

static void flood_step(void *ctx, int64_t ms)
{
    struct flood_ctx *x = ctx;
    /* 1 MB/s: the bytes due since the last step (whatever the kernel
     * does not take now is simply not sent). */
    static char keys[65536];
    if (!keys[0])
        memset(keys, 'w', sizeof keys);
    size_t due = x->last_ms ? (size_t)(ms - x->last_ms) * 1000 : 33000;
    if (due > sizeof keys)
        due = sizeof keys;
    x->last_ms = ms;
    hostile_send(&x->h, 0, keys, due);
    hostile_drain(&x->h, 0);
}

/* The disconnect line's bytes_in and seconds for the first disconnect
 * after mark. */
static void disconnect_numbers(size_t mark, double *seconds,
                               unsigned long long *bytes_in)
{
    const char *d = strstr(srv.log + mark, "disconnect ");
    cr_assert_not_null(d, "no disconnect line");
    const char *s = strstr(d, "seconds="), *b = strstr(d, "bytes_in=");
    cr_assert(s && b);
    *seconds = strtod(s + 8, NULL);
    *bytes_in = strtoull(b + 9, NULL, 10);
}

Test(hostile, key_flood_is_rate_limited_then_closed, .timeout = 60)
{
    static const char *const flags[] = {"--input-rate", "4096",
                                        "--input-flood-timeout", "2.5", NULL};
    start(flags);
    struct tclient a;
    struct attack_usage u0;
    uint64_t alone = attack_join_and_measure(&srv, &a, &u0);

    size_t mark = srv.log_len;
    struct flood_ctx x;
    memset(&x, 0, sizeof x);
    hostile_open(&x.h, 0);
    /* Measured while the flood is on and before the flood timeout. */
    uint64_t attacked = attack_frames_while(&a, 2000, flood_step, &x);
    attack_assert_rate_held(alone, attacked, "1 MB/s of keys");
    cr_assert_eq(hostile_open_count(&x.h), 1, "closed too early");
    cr_assert_eq(play_until_closed(&a, &x.h, 5000, flood_step, &x), 0,
                 "the flooder is still open");
    cr_assert(attack_wait_log_count(&srv, &a, "reason=\"input flood\"", mark,
                                    1, 3000));
    cr_assert(strstr(srv.log + mark, "warn input-rate"));
    cr_assert(strstr(srv.log + mark, "warn input-flood"));
    /* The server read no more than the rate allows (plus the first
     * second's burst), though megabytes were offered. */
    double seconds;
    unsigned long long in;
    disconnect_numbers(mark, &seconds, &in);
    cr_assert_leq(in, (unsigned long long)(4096 * (seconds + 1.5)),
                  "read %llu bytes in %.1f s", in, seconds);
    cr_assert_gt(x.h.sent, 4 * in, "only %llu bytes offered",
                 (unsigned long long)x.h.sent);
    hostile_close_all(&x.h);
    attack_leave_recovered(&srv, &a, u0, stop_clean);
}

Test(hostile, a_burst_is_not_a_flood, .timeout = 60)
{
    static const char *const flags[] = {"--input-rate", "4096",
                                        "--input-flood-timeout", "1.5", NULL};
    start(flags);
    struct tclient a;
    attack_join(&srv, &a);
    /* A paste of 6 KB: over the bucket, read within half a second. */
    size_t mark = srv.log_len;
    static char paste[6144];
    memset(paste, 'x', sizeof paste);
    cr_assert_eq(tclient_send(&a, paste, sizeof paste), 0);
    attack_frames_while(&a, 3000, NULL, NULL);
    tserver_read_log(&srv);
    cr_assert(strstr(srv.log + mark, "warn input-rate"),
              "the burst did not reach the rate limit");
    cr_assert_null(strstr(srv.log + mark, "disconnect"),
                   "a burst was taken for a flood:\n%s", srv.log + mark);
    tclient_close(&a);
    stop_clean();
}

/* --- clients that never read ---------------------------------------------------- */

static void never_read_step(void *ctx, int64_t ms)
{
    (void)ms;
    struct hostile *h = ctx;
    for (int i = 0; i < h->n; i++)
        hostile_send(h, i, "d", 1); /* frames change, and pile up */
}

Test(hostile, clients_that_never_read_are_dropped, .timeout = 60)
{
    static const char *const flags[] = {"--stall-timeout", "1.5", NULL};
    start(flags);
    struct tclient a;
    struct attack_usage u0;
    uint64_t alone = attack_join_and_measure(&srv, &a, &u0);

    size_t mark = srv.log_len;
    struct hostile h = {0};
    for (int i = 0; i < 5; i++) {
        int k = hostile_open(&h, 4096); /* a tiny receive buffer */
        hostile_naws_enter(&h, k, 300, 100); /* and a big window */
    }
    uint64_t attacked = attack_frames_while(&a, ATTACK_MEASURE_MS * 2,
                                            never_read_step, &h);
    attack_assert_rate_held(alone, attacked, "five clients that never read");
    cr_assert(attack_wait_log_count(&srv, &a, "reason=\"output stalled\"",
                                    mark, 5, 10000),
              "stuck clients not dropped:\n%s", srv.log + mark);
    hostile_close_all(&h);
    attack_leave_recovered(&srv, &a, u0, stop_clean);
}

/* --- resets in the middle of frames --------------------------------------------- */

struct reset_ctx {
    struct hostile h;
    int resets;
};

static void reset_step(void *ctx, int64_t ms)
{
    (void)ms;
    struct reset_ctx *x = ctx;
    struct hostile *h = &x->h;
    /* Keep three big-window clients; each, once it has had some bytes of
     * its frames, resets the connection while more are on their way. */
    for (int i = 0; i < h->n; i++) {
        if (h->fd[i] >= 0) {
            hostile_send(h, i, "dd", 2);
            unsigned char buf[1000];
            ssize_t n = recv(h->fd[i], buf, sizeof buf, 0); /* a part only */
            if (n > 0)
                h->got[i] += (uint64_t)n;
            if (n > 0 && h->got[i] > 3000) {
                hostile_reset(h, i);
                x->resets++;
            }
        } else {
            h->got[i] = 0;
            h->fd[i] = tclient_socket(srv.port, 2048);
            if (h->fd[i] >= 0) {
                hostile_naws_enter(h, i, 400, 200);
            }
        }
    }
}

Test(hostile, resets_mid_frame, .timeout = 60)
{
    start(NULL);
    struct tclient a;
    struct attack_usage u0;
    uint64_t alone = attack_join_and_measure(&srv, &a, &u0);

    size_t mark = srv.log_len;
    struct reset_ctx x;
    memset(&x, 0, sizeof x);
    for (int i = 0; i < 3; i++)
        x.h.fd[x.h.n++] = -1; /* reset_step opens them */
    uint64_t attacked = attack_frames_while(&a, ATTACK_MEASURE_MS * 2,
                                            reset_step, &x);
    attack_assert_rate_held(alone, attacked, "resets mid-frame");
    cr_assert_geq(x.resets, 6, "only %d resets", x.resets);
    hostile_close_all(&x.h);
    cr_assert(attack_wait_log_count(&srv, &a, "disconnect ", mark, x.resets,
                                    5000));
    tserver_read_log(&srv);
    cr_assert(strstr(srv.log + mark, "reason=\"Connection reset by peer\""),
              "no reset seen by the server:\n%s", srv.log + mark);
    attack_leave_recovered(&srv, &a, u0, stop_clean);
}

/* --- out of descriptors --------------------------------------------------------- */

Test(hostile, past_the_descriptor_limit_and_back, .timeout = 60)
{
    static const char *const flags[] = {"--max-per-ip", "0", NULL};
    const struct tserver_opts o = {.nofile = 40};
    start_opts(flags, &o);
    tserver_read_log(&srv);
    cr_assert(strstr(srv.log, "descriptor limit 40 leaves room"),
              "no warning about the descriptor limit:\n%s", srv.log);
    struct tclient a;
    struct attack_usage u0;
    uint64_t alone = attack_join_and_measure(&srv, &a, &u0);

    /* Connect until the server runs out of descriptors: from then on each
     * new connection gets the "full" line and is closed. */
    size_t mark = srv.log_len;
    struct hostile h = {0};
    bool answered[HOSTILE_MAX] = {0};
    int refused = 0;
    for (int i = 0; i < 60 && refused < 5; i++) {
        hostile_open(&h, 0);
        attack_frames_while(&a, 40, NULL, NULL);
        /* Each connection's first bytes: our telnet negotiation (a
         * player) or the "full" line. */
        for (int k = 0; k < h.n; k++) {
            char buf[512];
            ssize_t n = answered[k] ? 0 : recv(h.fd[k], buf, sizeof buf - 1,
                                               0);
            if (n > 0) {
                answered[k] = true;
                buf[n] = 0;
                refused += strstr(buf, "server is full") != NULL;
            }
        }
    }
    tserver_read_log(&srv);
    cr_assert_eq(refused, 5, "never refused (%d connections):\n%s", h.n,
                 srv.log + mark);
    tserver_read_log(&srv);
    cr_assert(strstr(srv.log + mark, "reason=\"out of descriptors"),
              "%s", srv.log + mark);
    /* A plays on at the limit. */
    uint64_t at_limit = attack_frames_while(&a, ATTACK_MEASURE_MS, NULL, NULL);
    attack_assert_rate_held(alone, at_limit, "at the descriptor limit");
    /* Free them: the server takes new players again. */
    hostile_close_all(&h);
    attack_assert_recovered(&srv, &a, u0);
    struct tclient b;
    cr_assert_eq(tclient_connect(&b, srv.port, TCLIENT_TELNET, 80, 24, 0), 0);
    cr_assert(tclient_wait_text(&b, "Online=2", 5000), "B was not let in");
    tclient_close(&b);
    tclient_close(&a);
    stop_clean();
}

/* --- connecting too often -------------------------------------------------------- */

/* Which of h's connections got the "too many new connections" line, and
 * which our telnet negotiation (IAC first). */
static void classify(struct hostile *h, int from, int *accepted,
                     int *refused)
{
    *accepted = *refused = 0;
    for (int i = from; i < h->n; i++) {
        unsigned char buf[512];
        ssize_t n = -1;
        for (int tries = 0; tries < 50 && n < 0; tries++) {
            n = recv(h->fd[i], buf, sizeof buf - 1, 0);
            if (n < 0)
                poll(NULL, 0, 10);
        }
        if (n > 0 && buf[0] == IAC)
            (*accepted)++;
        else if (n > 0 && (buf[n] = 0, strstr((char *)buf, "too many new")))
            (*refused)++;
    }
}

Test(hostile, connecting_too_often_is_refused, .timeout = 60)
{
    /* From 127.0.0.2: the server exempts only 127.0.0.1 and ::1. */
    static const char *const src = "127.0.0.2";
    static const char *const flags[] = {"--connect-rate", "5", "--max-per-ip",
                                        "0", NULL};
    start(flags);
    struct tclient a; /* from 127.0.0.1: exempt */
    struct attack_usage u0;
    uint64_t alone = attack_join_and_measure(&srv, &a, &u0);

    /* 30 at once from 127.0.0.2: a burst of 4 x 5 gets in, the
     * rest are refused. */
    size_t mark = srv.log_len;
    struct hostile h;
    memset(&h, 0, sizeof h);
    for (int i = 0; i < 30; i++) {
        h.fd[h.n] = tclient_socket_from(src, srv.port, 0);
        cr_assert_geq(h.fd[h.n], 0, "connect from %s: %s", src,
                      strerror(errno));
        h.n++;
    }
    int64_t burst_at = tclient_now_ms();
    int accepted, refused;
    classify(&h, 0, &accepted, &refused);
    cr_assert(accepted >= 20 && accepted <= 21 && refused == 30 - accepted,
              "%d accepted, %d refused of 30", accepted, refused);
    uint64_t attacked = attack_frames_while(&a, ATTACK_MEASURE_MS, NULL, NULL);
    attack_assert_rate_held(alone, attacked, "a burst of connections");
    /* Later, 5 more per second have come (at most 20). */
    hostile_close_all(&h);
    attack_frames_while(&a, 500, NULL, NULL);
    double later = (double)(tclient_now_ms() - burst_at) / 1000.0;
    for (int i = 0; i < 25; i++)
        h.fd[h.n++] = tclient_socket_from(src, srv.port, 0);
    classify(&h, 0, &accepted, &refused);
    int want = 5 * later > 20 ? 20 : (int)(5 * later);
    cr_assert(accepted >= want - 1 && accepted <= want + 2,
              "%d accepted %.1f s later, want about %d", accepted, later,
              want);
    tserver_read_log(&srv);
    cr_assert(strstr(srv.log + mark,
                     "reason=\"connecting too often from this address\""));
    hostile_close_all(&h);
    attack_leave_recovered(&srv, &a, u0, stop_clean);
}

/* --- graceful shutdown under load ---------------------------------------------- */

Test(hostile, sigterm_with_200_clients_restores_all, .timeout = 120)
{
    enum { N = 200 };
    /* (The room has 140 floor cells; the arena has room for 200.) */
    static const char *const flags[] = {"--max-per-ip", "0", "--map",
                                        "maps/arena.map", NULL};
    start(flags);
    static struct tclient c[N];
    for (int i = 0; i < N; i++)
        cr_assert_eq(tclient_connect(&c[i], srv.port, TCLIENT_TELNET, 80, 24,
                                     0), 0, "client %d", i);
    cr_assert(tclient_wait_all(c, N, "Online=", 30000), "not every client "
              "got a frame");
    /* Everyone has read what was sent; keep a few of them moving so that
     * frames are in flight when the signal comes. */
    for (int i = 0; i < N; i++)
        tclient_pump(&c[i], 1);
    for (int i = 0; i < N; i += 10)
        tclient_send_str(&c[i], "w");
    int64_t t0 = tclient_now_ms();
    kill(srv.pid, SIGTERM);
    int status = tserver_stop(&srv, 0, 3000);
    int64_t took = tclient_now_ms() - t0;
    cr_assert_eq(status, 0, "exit status %d", status);
    cr_assert_lt(took, 1500, "took %lld ms", (long long)took);
    for (int i = 0; i < N; i++) {
        cr_assert(tclient_wait_closed(&c[i], 2000), "client %d kept open", i);
        cr_assert_not(vt_altscreen(c[i].vt), "client %d still on the "
                      "alternate screen", i);
        cr_assert(vt_cursor_visible(c[i].vt), "client %d: cursor hidden", i);
        cr_assert(tclient_screen_has(&c[i], "shutting down"),
                  "client %d: no goodbye", i);
        tclient_close(&c[i]);
    }
}

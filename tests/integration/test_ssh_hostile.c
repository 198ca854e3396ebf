/*
 * test_ssh_hostile.c - w3d-server's SSH port against hostile and broken
 * clients, in the pattern of test_hostile.c: an ordinary telnet player A
 * turns and counts its frames, alone (the baseline) and while the attack
 * runs on the SSH port; A must keep at least 70% of its rate, every
 * hostile connection must be refused or closed as the limits say (and the
 * log say so), the server's descriptors and memory must come back to what
 * they were, and it must exit 0 on SIGTERM.
 *
 * The attackers are bare sockets and libssh client sessions driven
 * between A's pumps, so one thread plays everyone, in the same order each
 * run.  Everything is bounded in time.  A's side is measured with the
 * helpers of tests/lib/attack.h.
 */
#define _GNU_SOURCE /* memmem */
#include <criterion/criterion.h>
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <libssh/libssh.h>

#include "../lib/attack.h"
#include "../lib/rng.h"
#include "../lib/tclient.h"

#define ROOM "tests/integration/maps/room.map"

enum {
    HOSTILE_MAX = 64,
    CYCLES = 200 /* connect/disconnect cycles */
};

static struct tserver srv;
static char dir[64], key[128];

/* --- the server and the ordinary player ------------------------------------- */

static void start_opts(const char *const *flags, const struct tserver_opts *o)
{
    const char *argv[48] = {"--map", ROOM};
    int n = 2;
    for (int i = 0; flags && flags[i] && n < 47; i++)
        argv[n++] = flags[i];
    argv[n] = NULL;
    cr_assert_eq(tserver_tmpdir(dir, sizeof dir), 0);
    snprintf(key, sizeof key, "%s/host_ed25519", dir);
    cr_assert_eq(tserver_start_ssh(&srv, argv, key, o), 0,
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
    tserver_rmdir(dir);
}

/* attack_join_and_measure(), then the log read, so that marks taken next
 * are after A's lines. */
static uint64_t join_and_measure(struct tclient *a, struct attack_usage *u0)
{
    uint64_t alone = attack_join_and_measure(&srv, a, u0);
    tserver_read_log(&srv);
    return alone;
}

/* --- bare sockets ------------------------------------------------------------ */

struct hostile {
    int fd[HOSTILE_MAX];
    int n;
    uint64_t sent, reopened;
    uint64_t rng;
};

/* Read and drop what is there; false (and fd -1) once the server closed. */
static bool drain(struct hostile *h, int i)
{
    while (h->fd[i] >= 0) {
        unsigned char buf[4096];
        ssize_t n = recv(h->fd[i], buf, sizeof buf, 0);
        if (n > 0)
            continue;
        if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK))
            return true;
        if (n < 0 && errno == EINTR)
            continue;
        close(h->fd[i]);
        h->fd[i] = -1;
    }
    return false;
}

static void send_some(struct hostile *h, int i, const void *p, size_t n)
{
    if (h->fd[i] < 0)
        return;
    ssize_t k = send(h->fd[i], p, n, MSG_NOSIGNAL | MSG_DONTWAIT);
    if (k > 0)
        h->sent += (uint64_t)k;
    else if (k < 0 && errno != EAGAIN && errno != EWOULDBLOCK)
        drain(h, i);
}

static void close_all(struct hostile *h)
{
    for (int i = 0; i < h->n; i++)
        if (h->fd[i] >= 0)
            close(h->fd[i]);
    h->n = 0;
}

/* --- random bytes ------------------------------------------------------------ */

static void random_step(void *ctx, int64_t ms)
{
    (void)ms;
    struct hostile *h = ctx;
    for (int i = 0; i < h->n; i++) {
        if (h->fd[i] < 0) { /* closed by the server: come again */
            h->fd[i] = tclient_socket(srv.ssh_port, 0);
            h->reopened++;
            if (h->fd[i] < 0)
                continue;
        }
        unsigned char buf[512];
        for (size_t k = 0; k < sizeof buf; k++)
            buf[k] = (unsigned char)(rng_xorshift64(&h->rng) >> 32);
        /* Half of them first say they speak SSH, so that the random
         * bytes reach the key exchange's packet parser. */
        if (i % 2 == 0 && h->reopened % 2 == 0)
            memcpy(buf, "SSH-2.0-x\r\n", 11);
        send_some(h, i, buf, sizeof buf);
        drain(h, i);
    }
}

Test(ssh_hostile, random_bytes, .timeout = 60)
{
    static const char *const flags[] = {"--max-per-ip", "0", NULL};
    start(flags);
    struct tclient a;
    struct attack_usage u0;
    uint64_t alone = join_and_measure(&a, &u0);

    size_t mark = srv.log_len;
    struct hostile h = {.rng = 0x9E3779B97F4A7C15u};
    for (int i = 0; i < 6; i++)
        h.fd[h.n++] = tclient_socket(srv.ssh_port, 0);
    uint64_t attacked = attack_frames_while(&a, ATTACK_MEASURE_MS * 2,
                                            random_step, &h);
    attack_assert_rate_held(alone, attacked, "random bytes on the SSH port");
    cr_assert_gt(h.reopened, 6, "the server closed only %llu of them",
                 (unsigned long long)h.reopened);
    close_all(&h);
    tserver_read_log(&srv);
    cr_assert_null(strstr(srv.log + mark, "join "), "random bytes joined");
    attack_leave_recovered(&srv, &a, u0, stop_clean);
}

/* --- handshakes that stop half way ----------------------------------------- */

/* The client's side of a key exchange begun and abandoned: its
 * identification line, then the start of a packet that claims 30000
 * bytes and never ends. */
static const unsigned char half_packet[] = {
    'S', 'S', 'H', '-', '2', '.', '0', '-', 'x', '\r', '\n',
    0x00, 0x00, 0x75, 0x30, 0x04, 20 /* KEXINIT */, 1, 2, 3};

Test(ssh_hostile, handshakes_that_stop_half_way, .timeout = 60)
{
    static const char *const flags[] = {"--negotiation-timeout", "1.5",
                                        "--max-per-ip", "0", NULL};
    start(flags);
    struct tclient a;
    struct attack_usage u0;
    uint64_t alone = join_and_measure(&a, &u0);

    size_t mark = srv.log_len;
    struct hostile h = {0};
    /* Nothing at all; the identification line only; half a packet. */
    for (int i = 0; i < 3; i++)
        h.fd[h.n++] = tclient_socket(srv.ssh_port, 0);
    send_some(&h, 1, half_packet, 11);
    send_some(&h, 2, half_packet, sizeof half_packet);
    /* A real key exchange, then silence; and authenticated, then no
     * channel ever. */
    void *kex = tclient_ssh_session(srv.ssh_port, "kex", false);
    void *auth = tclient_ssh_session(srv.ssh_port, "auth", true);
    cr_assert(kex && auth, "libssh client sessions failed");
    uint64_t attacked = attack_frames_while(&a, ATTACK_MEASURE_MS, NULL, NULL);
    attack_assert_rate_held(alone, attacked, "stalled handshakes");
    cr_assert(attack_wait_log_count(&srv, &a,
                                    "reason=\"negotiation timeout\"", mark, 5,
                                    5000), "not all closed:\n%s",
              srv.log + mark);
    const char *log = srv.log + mark;
    cr_assert(strstr(log, "ssh handshake still at key exchange"), "%s", log);
    cr_assert(strstr(log, "ssh handshake still at authentication"), "%s",
              log);
    cr_assert(strstr(log, "ssh handshake still at channel"), "%s", log);
    cr_assert_null(strstr(log, "join "), "a handshake joined");
    for (int i = 0; i < 3; i++)
        cr_assert_not(drain(&h, i), "socket %d still open", i);
    close_all(&h);
    tclient_ssh_free(kex);
    tclient_ssh_free(auth);
    attack_leave_recovered(&srv, &a, u0, stop_clean);
}

/* --- `ssh host command` ----------------------------------------------------- */

struct exec_ctx {
    pid_t pid[8];
    int started, statuses[8], done;
};

static pid_t spawn_ssh_exec(void)
{
    char port[16];
    snprintf(port, sizeof port, "%d", srv.ssh_port);
    pid_t pid = fork();
    if (pid == 0) {
        int null = open("/dev/null", O_RDWR);
        dup2(null, 0);
        dup2(null, 1);
        dup2(null, 2);
        execlp("ssh", "ssh", "-p", port, "-o", "StrictHostKeyChecking=no",
               "-o", "UserKnownHostsFile=/dev/null", "-o", "BatchMode=yes",
               "x@127.0.0.1", "cat", "/etc/passwd", (char *)NULL);
        _exit(127);
    }
    return pid;
}

static void exec_step(void *ctx, int64_t ms)
{
    (void)ms;
    struct exec_ctx *x = ctx;
    if (x->started < 8) {
        x->pid[x->started] = spawn_ssh_exec();
        x->started++;
    }
    for (int i = 0; i < x->started; i++) {
        int st;
        if (x->pid[i] > 0 && waitpid(x->pid[i], &st, WNOHANG) == x->pid[i]) {
            x->statuses[i] = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
            x->pid[i] = 0;
            x->done++;
        }
    }
}

Test(ssh_hostile, ssh_host_command_is_refused, .timeout = 60)
{
    start(NULL);
    struct tclient a;
    struct attack_usage u0;
    uint64_t alone = join_and_measure(&a, &u0);

    size_t mark = srv.log_len;
    struct exec_ctx x;
    memset(&x, 0, sizeof x);
    uint64_t attacked =
        attack_frames_while(&a, ATTACK_MEASURE_MS, exec_step, &x);
    attack_assert_rate_held(alone, attacked, "ssh host command");
    int64_t end = tclient_now_ms() + 10000;
    while (x.done < 8 && tclient_now_ms() < end)
        attack_frames_while(&a, 100, exec_step, &x);
    cr_assert_eq(x.done, 8, "ssh with a command still running");
    for (int i = 0; i < 8; i++)
        cr_assert_neq(x.statuses[i], 0, "ssh %d: the command ran", i);
    cr_assert(attack_wait_log_count(&srv, &a, "request=\"exec\"", mark, 8,
                                    3000), "%s", srv.log + mark);
    cr_assert(attack_wait_log_count(&srv, &a, "disconnect ", mark, 8, 3000));
    attack_leave_recovered(&srv, &a, u0, stop_clean);
}

/* --- 200 connections that come and go ---------------------------------------- */

struct cycle_ctx {
    int done, logins, aborted;
};

/* One cycle, of three kinds in turn: a whole login to the game, then a
 * clean disconnect; a login that ends with a reset (SO_LINGER 0); a TCP
 * connection that closes after the identification line. */
static void cycle(struct cycle_ctx *x)
{
    int kind = x->done % 3;
    if (kind < 2) {
        struct tclient c;
        if (tclient_connect_ssh(&c, srv.ssh_port, 80, 24, NULL) == 0) {
            x->logins++;
            if (kind == 1) {
                struct linger l = {1, 0};
                int fd = ssh_get_fd(c.ssh);
                setsockopt(fd, SOL_SOCKET, SO_LINGER, &l, sizeof l);
                shutdown(fd, SHUT_RDWR);
                x->aborted++;
            }
        }
        tclient_close(&c);
    } else {
        int fd = tclient_socket(srv.ssh_port, 0);
        if (fd >= 0) {
            send(fd, "SSH-2.0-x\r\n", 11, MSG_NOSIGNAL);
            close(fd);
        }
    }
    x->done++;
}

static void cycle_step(void *ctx, int64_t ms)
{
    (void)ms;
    struct cycle_ctx *x = ctx;
    for (int i = 0; i < 3 && x->done < CYCLES; i++)
        cycle(x);
}

Test(ssh_hostile, two_hundred_connect_disconnect_cycles, .timeout = 120)
{
    static const char *const flags[] = {"--max-per-ip", "0", NULL};
    start(flags);
    struct tclient a;
    struct attack_usage u0;
    uint64_t alone = join_and_measure(&a, &u0);

    size_t mark = srv.log_len;
    struct cycle_ctx x = {0};
    int64_t t0 = tclient_now_ms();
    uint64_t f0 = a.frames;
    while (x.done < CYCLES && tclient_now_ms() - t0 < 60000)
        attack_frames_while(&a, 100, cycle_step, &x);
    int64_t took = tclient_now_ms() - t0;
    cr_assert_eq(x.done, CYCLES);
    cr_assert_geq(x.logins, CYCLES * 2 / 3 - 1, "only %d logins", x.logins);
    /* A's rate over the whole run, scaled to ATTACK_MEASURE_MS */
    uint64_t attacked = (a.frames - f0) * ATTACK_MEASURE_MS / (uint64_t)took;
    attack_assert_rate_held(alone, attacked,
                            "200 SSH connections coming and going");
    cr_assert(attack_wait_log_count(&srv, &a, "disconnect ", mark, CYCLES,
                                    10000),
              "%d disconnects", tserver_count_log(&srv, "disconnect ", mark));
    tserver_read_log(&srv);
    /* every login reached its shell (a player only once it answers the
     * name prompt, which these never read) */
    cr_assert_geq(tserver_count_log(&srv, "debug pty 127.0.0.1", mark),
                  x.logins, "shells");
    int connects = tserver_count_log(&srv, "info connect 127.0.0.1", mark);
    int disconnects = tserver_count_log(&srv, "info disconnect 127.0.0.1",
                                        mark);
    cr_assert_eq(connects, CYCLES, "%d connects", connects);
    cr_assert_eq(disconnects, CYCLES, "%d disconnects", disconnects);
    attack_leave_recovered(&srv, &a, u0, stop_clean);
}

/* --- a flood of keys over SSH ------------------------------------------------- */

struct flood_ctx {
    struct tclient c;
    int64_t last_ms;
    uint64_t offered;
};

static void flood_step(void *ctx, int64_t ms)
{
    struct flood_ctx *x = ctx;
    static char keys[32768];
    if (!keys[0])
        memset(keys, 'd', sizeof keys); /* turning: a new frame per tick */
    if (x->c.closed)
        return;
    /* About 1 MB/s, but never blocking for long: the channel's window
     * (and the server's reads) decide how much goes. */
    size_t due = x->last_ms ? (size_t)(ms - x->last_ms) * 1000 : 33000;
    if (due > sizeof keys)
        due = sizeof keys;
    x->last_ms = ms;
    ssh_channel ch = x->c.channel;
    ssh_set_blocking(x->c.ssh, 0);
    int k = ssh_channel_write(ch, keys, (uint32_t)due);
    if (k > 0)
        x->offered += (uint64_t)k;
    tclient_pump(&x->c, 0);
}

Test(ssh_hostile, a_key_flood_is_rate_limited_then_closed, .timeout = 60)
{
    /* A rate at which the flooder's first channel window (32000 bytes)
     * is read within the test, so that libssh opens a larger one and the
     * flood goes on as fast as the server reads. */
    static const char *const flags[] = {"--input-rate", "16384",
                                        "--input-flood-timeout", "3", NULL};
    start(flags);
    struct tclient a;
    struct attack_usage u0;
    uint64_t alone = join_and_measure(&a, &u0);

    size_t mark = srv.log_len;
    struct flood_ctx x;
    memset(&x, 0, sizeof x);
    cr_assert_eq(tclient_connect_ssh(&x.c, srv.ssh_port, 80, 24, NULL), 0);
    cr_assert(tclient_wait_text(&x.c, "Online=2", 5000));
    uint64_t attacked = attack_frames_while(&a, 2500, flood_step, &x);
    attack_assert_rate_held(alone, attacked, "a key flood over SSH");
    cr_assert(attack_wait_log_count(&srv, &a, "reason=\"input flood\"", mark,
                                    1, 6000),
              "the flooder is still on:\n%s", srv.log + mark);
    tserver_read_log(&srv);
    const char *log = srv.log + mark;
    cr_assert(strstr(log, "warn input-rate"), "%s", log);
    /* What the server read: the rate's worth and a second's burst, plus
     * one read of libssh's (4 KiB) beyond it and the handshake's bytes
     * (some 1.6 KB). */
    const char *d = strstr(log, "reason=\"input flood\"");
    const char *sec = strstr(d, "seconds="), *in = strstr(d, "bytes_in=");
    cr_assert(sec && in);
    double seconds = strtod(sec + 8, NULL);
    unsigned long long got = strtoull(in + 9, NULL, 10);
    cr_assert_leq(got, (unsigned long long)(16384 * (seconds + 1)) + 6144,
                  "read %llu bytes in %.1f s", got, seconds);
    /* Megabytes were offered: the window grew once the server had read
     * the first one (32000 bytes). */
    cr_assert_gt(x.offered, 8 * got, "only %llu bytes offered",
                 (unsigned long long)x.offered);
    tclient_close(&x.c);
    attack_leave_recovered(&srv, &a, u0, stop_clean);
}

/* --- clients that never read ------------------------------------------------- */

Test(ssh_hostile, ssh_clients_that_never_read_are_dropped, .timeout = 60)
{
    static const char *const flags[] = {"--stall-timeout", "1.5", NULL};
    start(flags);
    struct tclient a;
    struct attack_usage u0;
    uint64_t alone = join_and_measure(&a, &u0);

    size_t mark = srv.log_len;
    /* Each gets its first frame at 400x200, then asks for other window
     * sizes, a tick or so apart (sizes that arrive together count as the
     * last one), each a whole new frame of some 50 KB, and never reads
     * again (no call into libssh at all): those frames cannot leave. */
    struct tclient c[3];
    for (int i = 0; i < 3; i++) {
        cr_assert_eq(tclient_connect_ssh(&c[i], srv.ssh_port, 400, 200,
                                         NULL), 0);
        cr_assert(tclient_wait_text(&c[i], "Online=", 5000));
        int small = 2048, fd = ssh_get_fd(c[i].ssh);
        setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &small, sizeof small);
        for (int k = 1; k <= 4; k++) {
            tclient_resize(&c[i], 400 - k % 2, 200 - k % 2);
            ssh_blocking_flush(c[i].ssh, 2000); /* libssh sends it now */
            usleep(60 * 1000);
        }
    }
    uint64_t attacked =
        attack_frames_while(&a, ATTACK_MEASURE_MS * 2, NULL, NULL);
    attack_assert_rate_held(alone, attacked, "SSH clients that never read");
    cr_assert(attack_wait_log_count(&srv, &a, "reason=\"output stalled\"",
                                    mark, 3, 10000),
              "stuck SSH clients not dropped:\n%s", srv.log + mark);
    for (int i = 0; i < 3; i++)
        tclient_close(&c[i]);
    attack_leave_recovered(&srv, &a, u0, stop_clean);
}

/* --- out of descriptors ------------------------------------------------------ */

Test(ssh_hostile, past_the_descriptor_limit_on_the_ssh_port, .timeout = 60)
{
    static const char *const flags[] = {"--max-per-ip", "0", NULL};
    const struct tserver_opts o = {.nofile = 40};
    start_opts(flags, &o);
    struct tclient a;
    struct attack_usage u0;
    uint64_t alone = join_and_measure(&a, &u0);

    /* Connect until descriptors run out: from then on each new SSH
     * connection gets a DISCONNECT saying the server is full. */
    size_t mark = srv.log_len;
    struct hostile h = {0};
    bool answered[HOSTILE_MAX] = {0};
    int refused = 0;
    for (int i = 0; i < 60 && refused < 5 && h.n < HOSTILE_MAX; i++) {
        h.fd[h.n++] = tclient_socket(srv.ssh_port, 0);
        attack_frames_while(&a, 40, NULL, NULL);
        for (int k = 0; k < h.n; k++) {
            unsigned char buf[512];
            ssize_t n = answered[k] || h.fd[k] < 0
                            ? 0 : recv(h.fd[k], buf, sizeof buf, 0);
            if (n > 0) {
                answered[k] = true;
                refused += memmem(buf, (size_t)n, "server is full", 14) !=
                           NULL;
            }
        }
    }
    cr_assert_eq(refused, 5, "never refused (%d connections):\n%s", h.n,
                 srv.log + mark);
    tserver_read_log(&srv);
    cr_assert(strstr(srv.log + mark, "reason=\"out of descriptors"), "%s",
              srv.log + mark);
    uint64_t at_limit = attack_frames_while(&a, ATTACK_MEASURE_MS, NULL, NULL);
    attack_assert_rate_held(alone, at_limit, "at the descriptor limit");
    close_all(&h);
    attack_assert_recovered(&srv, &a, u0);
    struct tclient b;
    cr_assert_eq(tclient_connect_ssh(&b, srv.ssh_port, 80, 24, NULL), 0);
    cr_assert(tclient_wait_text(&b, "Online=2", 5000), "B was not let in");
    tclient_close(&b);
    tclient_close(&a);
    stop_clean();
}

/* --- graceful shutdown with SSH players --------------------------------------- */

Test(ssh_hostile, sigterm_restores_every_ssh_player, .timeout = 60)
{
    enum { N = 30 };
    static const char *const flags[] = {"--max-per-ip", "0", "--map",
                                        "maps/arena.map", NULL};
    start(flags);
    static struct tclient c[N];
    for (int i = 0; i < N; i++)
        cr_assert_eq(tclient_connect_ssh(&c[i], srv.ssh_port, 80, 24, NULL),
                     0, "client %d", i);
    cr_assert(tclient_wait_all(c, N, "Online=", 20000),
              "not every SSH client got a frame");
    for (int i = 0; i < N; i += 5)
        tclient_send_str(&c[i], "w");
    int64_t t0 = tclient_now_ms();
    kill(srv.pid, SIGTERM);
    /* The clients answer the server's channel close only when pumped. */
    int64_t end = t0 + 3000;
    int closed = 0;
    while (closed < N && tclient_now_ms() < end) {
        closed = 0;
        for (int i = 0; i < N; i++) {
            if (!c[i].closed)
                tclient_pump(&c[i], 5);
            closed += c[i].closed;
        }
    }
    int status = tserver_stop(&srv, 0, 3000);
    int64_t took = tclient_now_ms() - t0;
    cr_assert_eq(status, 0, "exit status %d", status);
    cr_assert_lt(took, 1500, "took %lld ms", (long long)took);
    for (int i = 0; i < N; i++) {
        cr_assert(c[i].closed, "client %d kept open", i);
        cr_assert_not(vt_altscreen(c[i].vt), "client %d on the alternate "
                      "screen", i);
        cr_assert(vt_cursor_visible(c[i].vt), "client %d: cursor hidden", i);
        cr_assert(tclient_screen_has(&c[i], "shutting down"),
                  "client %d: no goodbye", i);
        tclient_close(&c[i]);
    }
    tserver_rmdir(dir);
}

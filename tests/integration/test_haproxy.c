/*
 * test_haproxy.c - w3d-server behind a load balancer: --proxy-protocol.
 *
 * The first test is the setup docs/operations.md ("Scaling out")
 * describes, for real: Debian's haproxy on loopback, in TCP mode, in front
 * of two servers (one world each) with `balance leastconn` and
 * `send-proxy-v2 check`.  20 telnet clients connect to haproxy, each from
 * an address of its own in 127.0.0.0/8 (on Linux all of it is loopback: a
 * socket bound to 127.0.0.12 connects from there), so that the servers'
 * logs can be checked for the clients' addresses rather than haproxy's
 * 127.0.0.1.  Both servers must have served some of them; haproxy's
 * health checks (a PROXY v2 LOCAL header, then a close) must show in the
 * logs only as debug `health-check` lines, never as a connect or a join;
 * and --max-per-ip must count the clients' addresses: all 20 get in
 * although all come from haproxy, while of 5 clients from one address at
 * most 2 per server do.  The second runs haproxy with `send-proxy` (v1),
 * whose checks send a line naming their own connection instead of a
 * LOCAL header: 4 clients get in and the checks stay as quiet.
 *
 * The other tests talk to a server directly, writing the headers by hand
 * (from the spec, not from server/proxy.c): a connection without a valid
 * header is closed with a log line (junk at once, silence after 5 s, a
 * header cut short); v1 and v2 headers, IPv4 and IPv6, bytes after the
 * header in the same packet, LOCAL and UNKNOWN, a header naming its own
 * connection; --connect-rate keyed on the header's address (and its
 * exemption of 127.0.0.1 too); and a server without the flag, to which a
 * header is just bytes.
 *
 * haproxy must be installed (tools/deps.sh lists it): without it the test
 * fails and says so.  Everything listens on loopback only; every wait is
 * bounded and every process is stopped at the end (and killed with the
 * test if it dies: PR_SET_PDEATHSIG).
 */
#define _GNU_SOURCE /* mkdtemp */
#include <criterion/criterion.h>
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "../lib/tclient.h"

enum {
    CLIENTS = 20,          /* through haproxy, from 127.0.0.10 .. 29 */
    SAME_ADDR = 5,         /* then from 127.0.0.50 alone */
    MAX_PER_IP = 2,        /* --max-per-ip of the balanced servers */
    CHECK_MS = 200,        /* haproxy's health check interval here */
    HDR_MAX = 128
};

/* --- haproxy ------------------------------------------------------------------ */

struct haproxy {
    pid_t pid;
    int port;              /* its frontend, on 127.0.0.1 */
    char dir[64];          /* a temporary directory: cfg and log */
    char cfg[128], log[128];
};

/* haproxy's path: on PATH, or in the sbin directories Debian puts it in
 * (not on an ordinary user's PATH).  False if it is nowhere. */
static bool find_haproxy(char *out, size_t n)
{
    const char *path = getenv("PATH");
    char dirs[4096];
    snprintf(dirs, sizeof dirs, "%s:/usr/sbin:/usr/local/sbin:/sbin",
             path ? path : "");
    for (char *save, *d = strtok_r(dirs, ":", &save); d;
         d = strtok_r(NULL, ":", &save)) {
        snprintf(out, n, "%s/haproxy", *d ? d : ".");
        if (access(out, X_OK) == 0)
            return true;
    }
    return false;
}

/* A TCP port of 127.0.0.1 that was free a moment ago. */
static int free_port(void)
{
    int fd = socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    struct sockaddr_in sa = {.sin_family = AF_INET,
                             .sin_addr.s_addr = htonl(INADDR_LOOPBACK)};
    socklen_t len = sizeof sa;
    cr_assert(fd >= 0);
    cr_assert_eq(bind(fd, (struct sockaddr *)&sa, sizeof sa), 0);
    cr_assert_eq(getsockname(fd, (struct sockaddr *)&sa, &len), 0);
    close(fd);
    return ntohs(sa.sin_port);
}

/* The whole log haproxy wrote, for a failure message (static buffer). */
static const char *haproxy_output(const struct haproxy *h)
{
    static char text[8192];
    text[0] = 0;
    FILE *f = fopen(h->log, "r");
    if (f) {
        size_t n = fread(text, 1, sizeof text - 1, f);
        text[n] = 0;
        fclose(f);
    }
    return text;
}

/* Write the configuration of docs/operations.md ("Scaling out"), with
 * these ports, a short check interval and no syslog, and start haproxy
 * -db (in the foreground, its messages to h->log) on it.  send is
 * "send-proxy-v2" as there, or "send-proxy" (v1). */
static void haproxy_start(struct haproxy *h, int world1, int world2,
                          const char *send)
{
    char bin[512];
    cr_assert(find_haproxy(bin, sizeof bin),
              "haproxy is not installed (not on PATH, nor in /usr/sbin): "
              "this test runs it in front of two servers. Install it: "
              "`sh tools/deps.sh all` as root, or apt-get install haproxy");
    memset(h, 0, sizeof *h);
    snprintf(h->dir, sizeof h->dir, "/tmp/w3d-haproxy-XXXXXX");
    cr_assert(mkdtemp(h->dir), "mkdtemp: %s", strerror(errno));
    snprintf(h->cfg, sizeof h->cfg, "%s/haproxy.cfg", h->dir);
    snprintf(h->log, sizeof h->log, "%s/haproxy.log", h->dir);
    h->port = free_port();
    FILE *f = fopen(h->cfg, "w");
    cr_assert(f);
    fprintf(f,
            "global\n"
            "    maxconn 4000\n"
            "\n"
            "defaults\n"
            "    mode tcp\n"
            "    option tcpka\n"
            "    option redispatch\n"
            "    timeout connect 5s\n"
            "    timeout client 1h\n"
            "    timeout server 1h\n"
            "    timeout check 2s\n"
            "\n"
            "frontend w3d\n"
            "    bind 127.0.0.1:%d\n"
            "    default_backend worlds\n"
            "\n"
            "backend worlds\n"
            "    balance leastconn\n"
            "    default-server %s check inter %dms fall 3 rise 2\n"
            "    server world1 127.0.0.1:%d\n"
            "    server world2 127.0.0.1:%d\n",
            h->port, send, CHECK_MS, world1, world2);
    fclose(f);
    h->pid = fork();
    cr_assert(h->pid >= 0);
    if (h->pid == 0) {
        prctl(PR_SET_PDEATHSIG, SIGKILL);
        int out = open(h->log, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC,
                       0600);
        int null = open("/dev/null", O_RDONLY | O_CLOEXEC);
        dup2(null, STDIN_FILENO);
        dup2(out, STDOUT_FILENO);
        dup2(out, STDERR_FILENO);
        execl(bin, bin, "-f", h->cfg, "-db", (char *)NULL);
        dprintf(STDERR_FILENO, "exec %s: %s\n", bin, strerror(errno));
        _exit(127);
    }
}

/* Is haproxy still running? */
static bool haproxy_alive(struct haproxy *h)
{
    int st;
    return h->pid > 0 && waitpid(h->pid, &st, WNOHANG) == 0;
}

/* SIGTERM (haproxy's hard stop), wait at most 5 s, else SIGKILL; the
 * temporary files go. */
static void haproxy_stop(struct haproxy *h)
{
    if (h->pid > 0) {
        kill(h->pid, SIGTERM);
        int64_t end = tclient_now_ms() + 5000;
        int st;
        while (waitpid(h->pid, &st, WNOHANG) == 0) {
            if (tclient_now_ms() >= end) {
                kill(h->pid, SIGKILL);
                waitpid(h->pid, &st, 0);
                break;
            }
            usleep(20 * 1000);
        }
        h->pid = 0;
    }
    unlink(h->cfg);
    unlink(h->log);
    rmdir(h->dir);
    h->dir[0] = 0;
}

/* --- servers and their logs --------------------------------------------------- */

static void start_server(struct tserver *s, const char *const *flags)
{
    cr_assert_eq(tserver_start(s, flags), 0, "server did not start:\n%s",
                 s->log ? s->log : "");
}

static void stop_server(struct tserver *s)
{
    cr_assert_eq(tserver_stop(s, SIGTERM, 5000), 0,
                 "server did not exit cleanly (status above)");
}

/* Wait until s has logged needle at least n times after from. */
static bool wait_count(struct tserver *s, const char *needle, size_t from,
                       int n, int timeout_ms)
{
    int64_t end = tclient_now_ms() + timeout_ms;
    for (;;) {
        tserver_read_log(s);
        if (tserver_count_log(s, needle, from) >= n)
            return true;
        if (tclient_now_ms() >= end)
            return false;
        usleep(20 * 1000);
    }
}

static int count2(const struct tserver *a, size_t a0, const struct tserver *b,
                  size_t b0, const char *needle)
{
    return tserver_count_log(a, needle, a0) + tserver_count_log(b, needle, b0);
}

/* --- PROXY headers, by hand from the spec ---------------------------------------- */

static const unsigned char v2_sig[12] = {0x0d, 0x0a, 0x0d, 0x0a, 0x00, 0x0d,
                                         0x0a, 0x51, 0x55, 0x49, 0x54, 0x0a};

/* v2 PROXY TCP over IPv4 (family 0x11) or IPv6 (0x21): src:sport to
 * dst:2323.  Returns its length. */
static size_t v2_header(unsigned char *h, int af, const char *src, int sport,
                        const char *dst)
{
    size_t alen = af == AF_INET ? 4 : 16;
    memcpy(h, v2_sig, sizeof v2_sig);
    h[12] = 0x21;                        /* version 2, PROXY */
    h[13] = af == AF_INET ? 0x11 : 0x21; /* INET or INET6, STREAM */
    h[14] = 0;
    h[15] = (unsigned char)(2 * alen + 4);
    cr_assert_eq(inet_pton(af, src, h + 16), 1);
    cr_assert_eq(inet_pton(af, dst, h + 16 + alen), 1);
    unsigned char *p = h + 16 + 2 * alen;
    p[0] = (unsigned char)(sport >> 8);
    p[1] = (unsigned char)sport;
    p[2] = 2323 >> 8;
    p[3] = 2323 & 0xff;
    return 16 + 2 * alen + 4;
}

/* v2 LOCAL (a health check), family UNSPEC, no addresses. */
static size_t v2_local(unsigned char *h)
{
    memcpy(h, v2_sig, sizeof v2_sig);
    h[12] = 0x20;
    h[13] = 0x00;
    h[14] = h[15] = 0;
    return 16;
}

static size_t v1_header(char *h, const char *src, int sport)
{
    return (size_t)snprintf(h, HDR_MAX,
                            "PROXY TCP4 %s 198.51.100.1 %d 2323\r\n", src,
                            sport);
}

/* A telnet client from 127.0.0.1 to the server that first sends the n
 * header bytes (nothing of telnet goes out until it is pumped). */
static void connect_with(struct tclient *c, int port, const void *hdr,
                         size_t n)
{
    cr_assert_eq(tclient_connect(c, port, TCLIENT_TELNET, 80, 24, 0), 0);
    cr_assert_eq(tclient_send(c, hdr, n), 0);
}

/* A bare socket from src that sends the header; what comes back within
 * 3 s: 'T' telnet's first request (let in), 'R' the refusal line about
 * new connections, 'L' another line, '-' nothing or closed. */
static char raw_try(const char *src, int port, const void *hdr, size_t n,
                    int *fd)
{
    *fd = tclient_socket_from(src, port, 0);
    cr_assert_geq(*fd, 0, "connect from %s: %s", src, strerror(errno));
    cr_assert_eq(send(*fd, hdr, n, MSG_NOSIGNAL), (ssize_t)n);
    struct pollfd p = {*fd, POLLIN, 0};
    if (poll(&p, 1, 3000) <= 0)
        return '-';
    char buf[256];
    ssize_t k = recv(*fd, buf, sizeof buf - 1, 0);
    if (k <= 0)
        return '-';
    buf[k] = 0;
    if ((unsigned char)buf[0] == 0xff)
        return 'T';
    return strstr(buf, "too many new connections") ? 'R' : 'L';
}

/* --- behind haproxy ---------------------------------------------------------- */

/* The haproxy of the running test, stopped (and its files removed) after
 * it even when an assertion ended it early. */
static struct haproxy hap;

static void haproxy_fini(void)
{
    if (hap.dir[0])
        haproxy_stop(&hap);
}

Test(haproxy, two_worlds_behind_haproxy, .timeout = 120, .fini = haproxy_fini)
{
    static const char *const flags[] = {"--proxy-protocol", "--max-per-ip",
                                        "2", NULL};
    struct tserver a, b;
    start_server(&a, flags);
    start_server(&b, flags);
    haproxy_start(&hap, a.port, b.port, "send-proxy-v2");

    /* haproxy is up and checking both: health checks arrive, each a
     * debug line only. */
    cr_assert(wait_count(&a, "health-check ", 0, 2, 10000) &&
                  wait_count(&b, "health-check ", 0, 2, 10000),
              "no health checks from haproxy within 10 s (running: %d):\n%s",
              haproxy_alive(&hap), haproxy_output(&hap));
    cr_assert(strstr(a.log, "PROXY v2 header without a client address"));
    size_t a0 = a.log_len, b0 = b.log_len;

    /* 20 players, each from an address of its own. */
    static struct tclient cs[CLIENTS];
    char src[CLIENTS][24];
    for (int i = 0; i < CLIENTS; i++) {
        snprintf(src[i], sizeof src[i], "127.0.0.%d", 10 + i);
        cr_assert_eq(tclient_connect_from(&cs[i], src[i], hap.port,
                                          TCLIENT_TELNET, 80, 24),
                     0, "connect from %s to haproxy: %s", src[i],
                     strerror(errno));
    }
    cr_assert(tclient_wait_all(cs, CLIENTS, "Online=", 20000),
              "not every client got a frame through haproxy");
    /* More health checks meanwhile, while the clients keep reading. */
    tserver_read_log(&a);
    tserver_read_log(&b);
    int checks_a = tserver_count_log(&a, "health-check ", a0);
    int checks_b = tserver_count_log(&b, "health-check ", b0);
    int64_t end = tclient_now_ms() + 10000;
    while (tclient_now_ms() < end &&
           (tserver_count_log(&a, "health-check ", a0) < checks_a + 2 ||
            tserver_count_log(&b, "health-check ", b0) < checks_b + 2)) {
        for (int i = 0; i < CLIENTS; i++)
            tclient_pump(&cs[i], 5);
        tserver_read_log(&a);
        tserver_read_log(&b);
    }
    cr_assert_geq(tserver_count_log(&a, "health-check ", a0), checks_a + 2);
    cr_assert_geq(tserver_count_log(&b, "health-check ", b0), checks_b + 2);

    /* Both worlds served, 20 players between them, named by the clients'
     * own addresses; haproxy's address only in via=. */
    int joins_a = tserver_count_log(&a, "info join ", a0);
    int joins_b = tserver_count_log(&b, "info join ", b0);
    cr_assert(joins_a >= 1 && joins_b >= 1 && joins_a + joins_b == CLIENTS,
              "joins: %d on world1, %d on world2 (want %d, both > 0)",
              joins_a, joins_b, CLIENTS);
    cr_log_info("through haproxy: %d players on world1, %d on world2",
                joins_a, joins_b);
    cr_assert_eq(count2(&a, a0, &b, b0, "info connect "), CLIENTS,
                 "a connect line that is no client (a health check?)");
    cr_assert_eq(count2(&a, a0, &b, b0, "via=\"127.0.0.1 "), CLIENTS);
    for (int i = 0; i < CLIENTS; i++) {
        char needle[64];
        snprintf(needle, sizeof needle, "info join %.23s ", src[i]);
        cr_assert_eq(count2(&a, a0, &b, b0, needle), 1,
                     "%s joined %d times", src[i],
                     count2(&a, a0, &b, b0, needle));
        snprintf(needle, sizeof needle, "info connect %.23s ", src[i]);
        cr_assert_eq(count2(&a, a0, &b, b0, needle), 1);
    }
    cr_assert_eq(count2(&a, a0, &b, b0, "join 127.0.0.1 "), 0);
    cr_assert_eq(count2(&a, a0, &b, b0, "refuse "), 0);
    /* (So the 20 got in although all came from 127.0.0.1 and each server
     * has --max-per-ip 2: the limit does not count haproxy's address.) */

    /* It counts the client's: of 5 from 127.0.0.50, at most 2 per world
     * get in, the rest are told why and closed. */
    static struct tclient same[SAME_ADDR];
    int joined = 0, refused = 0;
    size_t a1 = a.log_len, b1 = b.log_len;
    for (int i = 0; i < SAME_ADDR; i++) {
        cr_assert_eq(tclient_connect_from(&same[i], "127.0.0.50", hap.port,
                                          TCLIENT_TELNET, 80, 24),
                     0);
        if (tclient_wait_text(&same[i], "Online=", 5000))
            joined++;
        else if (same[i].closed &&
                 tclient_screen_has(&same[i], "too many connections from "
                                              "your address"))
            refused++;
    }
    cr_log_info("from 127.0.0.50: %d joined, %d refused", joined, refused);
    cr_assert(joined >= MAX_PER_IP && joined <= 2 * MAX_PER_IP &&
                  refused == SAME_ADDR - joined,
              "from one address: %d joined, %d refused of %d", joined,
              refused, SAME_ADDR);
    end = tclient_now_ms() + 5000;
    while (tclient_now_ms() < end &&
           count2(&a, a1, &b, b1, "refuse 127.0.0.50 ") < refused) {
        tserver_read_log(&a);
        tserver_read_log(&b);
        usleep(20 * 1000);
    }
    cr_assert_eq(count2(&a, a1, &b, b1,
                        "too many connections from this address\" clients="),
                 refused);
    cr_assert_eq(count2(&a, a1, &b, b1, "refuse 127.0.0.50 "), refused);
    cr_assert_eq(count2(&a, a1, &b, b1, "info join 127.0.0.50 "), joined);
    /* Another address still gets in. */
    struct tclient other;
    cr_assert_eq(tclient_connect_from(&other, "127.0.0.51", hap.port,
                                      TCLIENT_TELNET, 80, 24),
                 0);
    cr_assert(tclient_wait_text(&other, "Online=", 5000),
              "127.0.0.51 was not let in");

    tclient_close(&other);
    for (int i = 0; i < SAME_ADDR; i++)
        tclient_close(&same[i]);
    for (int i = 0; i < CLIENTS; i++)
        tclient_close(&cs[i]);
    cr_assert(haproxy_alive(&hap), "haproxy died:\n%s", haproxy_output(&hap));
    haproxy_stop(&hap);
    stop_server(&a);
    stop_server(&b);
}

Test(haproxy, send_proxy_v1_behind_haproxy, .timeout = 60,
     .fini = haproxy_fini)
{
    /* With send-proxy (v1) HAProxy's checks send a TCP4 line naming
     * their own connection (no UNKNOWN): the servers must take that as a
     * check too. */
    enum { N = 4 };
    static const char *const flags[] = {"--proxy-protocol", NULL};
    struct tserver a, b;
    start_server(&a, flags);
    start_server(&b, flags);
    haproxy_start(&hap, a.port, b.port, "send-proxy");
    cr_assert(wait_count(&a, "health-check ", 0, 2, 10000) &&
                  wait_count(&b, "health-check ", 0, 2, 10000),
              "no health checks from haproxy within 10 s (running: %d):\n%s",
              haproxy_alive(&hap), haproxy_output(&hap));
    cr_assert(strstr(a.log, "PROXY v1 header names this connection itself"),
              "%s", a.log);
    static struct tclient cs[N];
    for (int i = 0; i < N; i++) {
        char src[24];
        snprintf(src, sizeof src, "127.0.0.%d", 60 + i);
        cr_assert_eq(tclient_connect_from(&cs[i], src, hap.port,
                                          TCLIENT_TELNET, 80, 24),
                     0);
    }
    cr_assert(tclient_wait_all(cs, N, "Online=", 10000));
    tserver_read_log(&a);
    tserver_read_log(&b);
    cr_assert_eq(count2(&a, 0, &b, 0, "info join 127.0.0.6"), N);
    cr_assert_eq(count2(&a, 0, &b, 0, "info connect "), N);
    cr_assert_eq(count2(&a, 0, &b, 0, "info disconnect "), 0,
                 "a health check was logged as a client");
    cr_assert_eq(count2(&a, 0, &b, 0, "warn "), 0);
    for (int i = 0; i < N; i++)
        tclient_close(&cs[i]);
    cr_assert(haproxy_alive(&hap), "haproxy died:\n%s", haproxy_output(&hap));
    haproxy_stop(&hap);
    stop_server(&a);
    stop_server(&b);
}

/* --- directly, headers by hand ----------------------------------------------- */

Test(haproxy, a_connection_without_a_valid_header_is_closed, .timeout = 60)
{
    static const char *const flags[] = {"--proxy-protocol", NULL};
    struct tserver s;
    start_server(&s, flags);

    /* Junk (here telnet's own first bytes): closed at once, told why. */
    struct tclient junk;
    cr_assert_eq(tclient_connect(&junk, s.port, TCLIENT_RAW, 80, 24, 0), 0);
    cr_assert_eq(tclient_send_str(&junk, "\xff\xfd\x01hello\r\n"), 0);
    cr_assert(tclient_wait_closed(&junk, 5000), "junk was not closed");
    cr_assert(tclient_screen_has(&junk, "through its load balancer only"));
    cr_assert(wait_count(&s, "warn refuse 127.0.0.1 ", 0, 1, 5000),
              "no log line for junk:\n%s", s.log);
    cr_assert(strstr(s.log, "reason=\"not a PROXY protocol header"));

    /* A header cut short by the peer's close. */
    struct tclient cut;
    cr_assert_eq(tclient_connect(&cut, s.port, TCLIENT_RAW, 80, 24, 0), 0);
    cr_assert_eq(tclient_send_str(&cut, "PROXY TCP4 192.0.2"), 0);
    shutdown(cut.fd, SHUT_WR);
    cr_assert(wait_count(&s, "reason=\"PROXY header cut short\" clients=",
                         0, 1, 5000));
    cr_assert(tclient_wait_closed(&cut, 5000));

    /* Silence, as a telnet client that waits for the server: closed after
     * the header's 5 s. */
    struct tclient quiet;
    cr_assert_eq(tclient_connect(&quiet, s.port, TCLIENT_TELNET, 80, 24, 0),
                 0);
    cr_assert(tclient_wait_closed(&quiet, 15000),
              "a silent connection was kept");
    cr_assert(wait_count(&s,
                         "reason=\"no PROXY header within 5 s\" clients=", 0,
                         1, 5000));
    cr_assert_eq(quiet.bytes,
                 strlen("w3d: this server takes players through its load "
                        "balancer only.\r\n"),
                 "sent %llu bytes before its header",
                 (unsigned long long)quiet.bytes);

    /* None of them was a client. */
    cr_assert_eq(tserver_count_log(&s, "info connect ", 0), 0);
    cr_assert_eq(tserver_count_log(&s, "join ", 0), 0);
    tclient_close(&junk);
    tclient_close(&cut);
    tclient_close(&quiet);
    stop_server(&s);
}

Test(haproxy, headers_v1_v2_ipv6_local_and_max_per_ip, .timeout = 60)
{
    static const char *const flags[] = {"--proxy-protocol", "--max-per-ip",
                                        "2", NULL};
    struct tserver s;
    start_server(&s, flags);
    char v1[HDR_MAX];
    unsigned char v2[HDR_MAX];

    /* v1 from 192.0.2.7, twice: both in; a third from there is refused,
     * while 127.0.0.1 itself (the TCP peer of all three) is no limit. */
    struct tclient c[3];
    for (int i = 0; i < 3; i++) {
        connect_with(&c[i], s.port, v1,
                     v1_header(v1, "192.0.2.7", 40001 + i));
        if (i < 2)
            cr_assert(tclient_wait_text(&c[i], "Online=", 5000),
                      "192.0.2.7 #%d was not let in", i + 1);
    }
    cr_assert(tclient_wait_closed(&c[2], 5000), "the third was let in");
    cr_assert(tclient_screen_has(&c[2], "too many connections from your"));
    cr_assert(wait_count(&s, "refuse 192.0.2.7 40003 reason=\"too many "
                             "connections from this address\"",
                         0, 1, 5000),
              "%s", s.log);
    cr_assert_eq(tserver_count_log(&s, "info join 192.0.2.7 4000", 0), 2);
    cr_assert(strstr(s.log, "info connect 192.0.2.7 40001 via=\"127.0.0.1 "));

    /* v2 over IPv6 with an Enter in the same packet: joins as 2001:db8::5. */
    struct tclient six;
    size_t n = v2_header(v2, AF_INET6, "2001:db8::5", 40100, "2001:db8::1");
    v2[n++] = '\r';
    connect_with(&six, s.port, v2, n);
    cr_assert(tclient_wait_text(&six, "Online=", 5000));
    cr_assert(wait_count(&s, "info join 2001:db8::5 40100 ", 0, 1, 5000),
              "%s", s.log);

    /* v2 over IPv4, and an IPv4-mapped IPv6 source shown as IPv4. */
    struct tclient four, mapped;
    connect_with(&four, s.port, v2,
                 v2_header(v2, AF_INET, "198.51.100.20", 40200, "10.0.0.1"));
    connect_with(&mapped, s.port, v2,
                 v2_header(v2, AF_INET6, "::ffff:203.0.113.9", 40300, "::1"));
    cr_assert(tclient_wait_text(&four, "Online=", 5000));
    cr_assert(tclient_wait_text(&mapped, "Online=", 5000));
    cr_assert(wait_count(&s, "info join 198.51.100.20 40200 ", 0, 1, 5000));
    cr_assert(wait_count(&s, "info join 203.0.113.9 40300 ", 0, 1, 5000));

    /* LOCAL and UNKNOWN: health checks, closed, never players; only
     * debug lines. */
    int fd;
    size_t mark = s.log_len;
    cr_assert_eq(raw_try(NULL, s.port, v2, v2_local(v2), &fd), '-');
    close(fd);
    cr_assert_eq(raw_try(NULL, s.port, "PROXY UNKNOWN\r\n", 15, &fd), '-');
    close(fd);
    cr_assert(wait_count(&s, "debug health-check 127.0.0.1 ", mark, 2,
                         5000));
    cr_assert(wait_count(&s, "reason=\"health check\"", mark, 2, 5000));
    cr_assert_eq(tserver_count_log(&s, "info ", mark), 0, "%s",
                 s.log + mark);
    cr_assert_eq(tserver_count_log(&s, "warn ", mark), 0);

    /* A header naming its own connection (HAProxy's v1 checks): quiet
     * unless it sends a byte, and then a player at that address. */
    for (int i = 0; i < 2; i++) {
        struct tclient me;
        struct sockaddr_in sa;
        socklen_t len = sizeof sa;
        cr_assert_eq(tclient_connect(&me, s.port, TCLIENT_RAW, 80, 24, 0), 0);
        cr_assert_eq(getsockname(me.fd, (struct sockaddr *)&sa, &len), 0);
        int port = ntohs(sa.sin_port);
        int k = snprintf(v1, sizeof v1,
                         "PROXY TCP4 127.0.0.1 127.0.0.1 %d %d\r\n%s", port,
                         s.port, i == 0 ? "" : "\r");
        cr_assert_eq(tclient_send(&me, v1, (size_t)k), 0);
        char needle[96];
        snprintf(needle, sizeof needle,
                 "health-check 127.0.0.1 %d: the PROXY v1 header names this "
                 "connection itself", port);
        cr_assert(wait_count(&s, needle, mark, 1, 5000), "%s", s.log + mark);
        if (i == 0) {
            tclient_close(&me);
            snprintf(needle, sizeof needle, "debug disconnect 127.0.0.1 %d ",
                     port);
            cr_assert(wait_count(&s, needle, mark, 1, 5000));
            cr_assert_eq(tserver_count_log(&s, "info ", mark), 0, "%s",
                         s.log + mark);
        } else {
            cr_assert(tclient_wait_text(&me, "Online=", 5000));
            snprintf(needle, sizeof needle, "info join 127.0.0.1 %d ", port);
            cr_assert(wait_count(&s, needle, mark, 1, 5000), "%s",
                      s.log + mark);
            tclient_close(&me);
            snprintf(needle, sizeof needle, "info disconnect 127.0.0.1 %d ",
                     port);
            cr_assert(wait_count(&s, needle, mark, 1, 5000));
        }
    }

    cr_assert_eq(tserver_count_log(&s, "join 127.0.0.1 ", 0), 1);
    for (int i = 0; i < 3; i++)
        tclient_close(&c[i]);
    tclient_close(&six);
    tclient_close(&four);
    tclient_close(&mapped);
    stop_server(&s);
}

Test(haproxy, connect_rate_follows_the_header_address, .timeout = 60)
{
    /* Every connection comes from 127.0.0.2, which --connect-rate does
     * not exempt; the headers name 127.0.0.1, which it does, or
     * 192.0.2.8, which it does not. */
    static const char *const flags[] = {"--proxy-protocol", "--connect-rate",
                                        "1", "--max-per-ip", "0", NULL};
    enum { TRIES = 12 };
    struct tserver s;
    start_server(&s, flags);
    char v1[HDR_MAX];
    int fds[2 * TRIES], nfd = 0;

    for (int i = 0; i < TRIES; i++) {
        char r = raw_try("127.0.0.2", s.port, v1,
                         v1_header(v1, "127.0.0.1", 41000 + i), &fds[nfd++]);
        cr_assert_eq(r, 'T', "connection %d as 127.0.0.1: got '%c'", i, r);
    }
    int in = 0, out = 0;
    for (int i = 0; i < TRIES; i++) {
        char r = raw_try("127.0.0.2", s.port, v1,
                         v1_header(v1, "192.0.2.8", 42000 + i), &fds[nfd++]);
        in += r == 'T';
        out += r == 'R';
    }
    /* A bucket of 4, refilled at 1 a second: 4 and then one more per
     * second the 12 took (a few milliseconds here). */
    cr_assert(in >= 4 && out >= 1 && in + out == TRIES,
              "as 192.0.2.8: %d let in, %d refused of %d", in, out, TRIES);
    cr_assert(wait_count(&s, "refuse 192.0.2.8 ", 0, out > 10 ? 10 : out,
                         5000));
    cr_assert(strstr(s.log, "reason=\"connecting too often from this "
                            "address\""));
    cr_assert_eq(tserver_count_log(&s, "refuse 127.0.0.", 0), 0);
    for (int i = 0; i < nfd; i++)
        close(fds[i]);
    stop_server(&s);
}

Test(haproxy, without_the_flag_a_header_is_just_bytes, .timeout = 30)
{
    struct tserver s;
    start_server(&s, NULL);
    struct tclient c;
    char v1[HDR_MAX];
    cr_assert_eq(tclient_connect(&c, s.port, TCLIENT_RAW, 80, 24, 0), 0);
    cr_assert_eq(tclient_send(&c, v1, v1_header(v1, "192.0.2.7", 40001)), 0);
    /* Keys and an Enter to the game: a player at its TCP address. */
    cr_assert(tclient_wait_text(&c, "Online=1", 5000), "no frame");
    cr_assert(wait_count(&s, "info join 127.0.0.1 ", 0, 1, 5000));
    cr_assert(!c.closed);
    cr_assert_null(strstr(s.log, "192.0.2.7"), "%s", s.log);
    cr_assert_null(strstr(s.log, "PROXY"), "%s", s.log);
    tclient_close(&c);
    stop_server(&s);
}

/*
 * loadgen.c - w3d-loadgen: many telnet players against one w3d-server on
 * loopback, and what each of them gets.
 *
 *     w3d-loadgen [--server PATH [--map FILE] | --pid PID --port N]
 *                 [--clients N] [--seconds S] [--mix T,W,I,S] [--size WxH]
 *                 [--key-hz HZ] [--slow-rate BYTES] [--connect-timeout S]
 *                 [--csv FILE] [--label TEXT] [--no-pin]
 *     w3d-loadgen -h | --help | --version
 *
 * It starts the server itself as a child (on 127.0.0.1, a free port,
 * --max-per-ip 0, its log in a temporary file), or measures one already
 * running (--pid, --port), opens N clients to 127.0.0.1 only, and plays:
 *
 *   turn   presses 'd' (turn right) at --key-hz (30/s, a key held down)
 *   walk   presses 'w' at the same rate, with a burst of 'd' every second
 *          so that a walker stuck at a wall keeps changing its view
 *   idle   never presses anything
 *   slow   turns like `turn` but reads only --slow-rate bytes per second
 *          (in 10 slices), with a small receive buffer
 *
 * in the proportions of --mix (percentages, default 60,20,10,10).  Each
 * client negotiates like a real telnet client, written here independently of
 * server/telnet.c: DO ECHO and DO SGA for the server's WILLs, WILL NAWS with
 * its size for DO NAWS, WILL TTYPE for DO TTYPE and "IS XTERM" for TTYPE
 * SEND; anything else is refused once.
 *
 * Phases: connect (until every client has had its first frame, or
 * --connect-timeout), one second of warm-up, then --seconds of measurement,
 * then every client is closed and a server we started gets SIGTERM (by its
 * PID; SIGKILL after 3 s).  The whole run is bounded and ends by itself.
 *
 * What it measures, per client over the measurement window:
 *   - frames: synchronized-output starts (ESC [ ? 2026 h) received;
 *   - input-to-frame latency: a key sent while no key is awaiting a frame
 *     starts a sample, the first frame start received after it ends it;
 *   - bytes received per second;
 * and for the server process: its CPU share over the window (utime + stime
 * from /proc/PID/stat) and its resident memory per client (VmRSS after
 * connecting minus VmRSS before, over N).  The load generator pins itself to
 * CPU 0 and the server to CPU 1 where the machine has two, and reports its
 * own CPU share too: if it is near 100% the figures say more about the load
 * generator than about the server.
 */
#define _GNU_SOURCE /* sched_setaffinity, CPU_SET */

#include <arpa/inet.h>
#include <errno.h>
#include <ev.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sched.h>
#include <signal.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "bench.h"
#include "w3d/version.h"

enum {
    CLIENTS_MAX = 10000,
    READ_CHUNK = 65536,
    SB_MAX = 64,
    SLOW_RCVBUF = 4096,   /* bytes: a slow reader's receive buffer */
    SLOW_SLICES = 10,     /* reads per second of a slow reader */
    WALK_CYCLE = 30,      /* keys in one walker cycle ... */
    WALK_TURNS = 6        /* ... of which the last ones are turns */
};

static const double start_timeout = 5.0;  /* s for the server to listen */
static const double stop_timeout = 3.0;   /* s for it to exit on SIGTERM */
static const double warmup = 1.0;         /* s between connect and measure */

/* Telnet bytes (RFC 854), on the client's side. */
enum {
    SE = 240, SB = 250, WILL = 251, WONT = 252, DO = 253, DONT = 254,
    IAC = 255, OPT_ECHO = 1, OPT_SGA = 3, OPT_TTYPE = 24, OPT_NAWS = 31,
    TTYPE_IS = 0, TTYPE_SEND = 1
};

enum kind { TURN, WALK, IDLE, SLOW, NKIND };
static const char *const kind_names[NKIND] = {"turn", "walk", "idle", "slow"};

enum tstate { T_DATA, T_IAC, T_VERB, T_SB, T_SB_IAC };

static const char frame_start[] = "\033[?2026h";

struct client {
    int id, fd;
    enum kind kind;
    ev_io rio;
    ev_timer key_w, slow_w;
    /* telnet parser */
    enum tstate ts;
    unsigned char verb;
    unsigned char sb[SB_MAX];
    int sb_len;
    bool answered[2][256]; /* [0] DO/DONT sent for a WILL, [1] WILL/WONT */
    size_t match;          /* progress through frame_start */
    bool closed, first_frame;
    unsigned long keys;
    /* measured */
    uint64_t frames, bytes;
    bool waiting;          /* a key awaits its frame */
    double key_at;
};

struct lat {               /* latency samples, seconds */
    double *v;
    size_t n, cap;
};

struct run {
    struct ev_loop *loop;
    struct client *c;
    int n, port;
    int w, h;
    double key_hz;
    int slow_rate;
    double seconds, connect_timeout;
    int mix[NKIND];
    bool measuring;
    int got_first, closed;
    double t_connect0, t_connected, t_measure0, t_measure1;
    struct lat lat[NKIND];
    ev_timer phase_w;
    int phase;             /* 0 connect, 1 warm-up, 2 measure, 3 done */
    pid_t pid;             /* the server */
    long rss0_kib, rss1_kib;
    double cpu0, cpu1;     /* server utime + stime, seconds */
    double self0, self1;   /* our own */
    bool cpu_ok;           /* the server's CPU, from /proc/stat: */
    double busy0, busy1, steal0, steal1;
    int server_cpu;        /* the CPU the server is pinned to, or -1 */
};

static void lat_add(struct lat *l, double v)
{
    if (l->n == l->cap) {
        size_t cap = l->cap ? 2 * l->cap : 4096;
        double *p = realloc(l->v, cap * sizeof *p);
        if (!p)
            return; /* drop the sample */
        l->v = p;
        l->cap = cap;
    }
    l->v[l->n++] = v;
}

/* The p-quantile (0..1) of v[0..n-1], sorted in place; 0 for n == 0. */
static double quantile(double *v, size_t n, double p)
{
    if (n == 0)
        return 0;
    bench_sort(v, n);
    return v[(size_t)(p * (double)(n - 1) + 0.5)];
}

/* --- /proc --------------------------------------------------------------- */

static double proc_cpu_seconds(pid_t pid)
{
    char path[64], buf[1024];
    snprintf(path, sizeof path, "/proc/%d/stat", (int)pid);
    FILE *f = fopen(path, "r");
    if (!f)
        return -1;
    size_t n = fread(buf, 1, sizeof buf - 1, f);
    fclose(f);
    buf[n] = 0;
    char *p = strrchr(buf, ')'); /* the command name may hold spaces */
    if (!p)
        return -1;
    unsigned long ut = 0, st = 0;
    /* after ")": state(3) ... utime(14) stime(15) */
    if (sscanf(p + 1, " %*c %*d %*d %*d %*d %*d %*u %*u %*u %*u %*u %lu %lu",
               &ut, &st) != 2)
        return -1;
    return (double)(ut + st) / (double)sysconf(_SC_CLK_TCK);
}

static long proc_rss_kib(pid_t pid)
{
    char path[64], line[256];
    snprintf(path, sizeof path, "/proc/%d/status", (int)pid);
    FILE *f = fopen(path, "r");
    long kib = -1;
    if (!f)
        return -1;
    while (fgets(line, sizeof line, f))
        if (sscanf(line, "VmRSS: %ld kB", &kib) == 1)
            break;
    fclose(f);
    return kib;
}

/* Busy and steal seconds of one CPU so far, from /proc/stat (busy: every
 * state but idle and iowait; steal: time the hypervisor ran someone else).
 * Returns false if the line is missing. */
static bool cpu_busy_seconds(int cpu, double *busy, double *steal)
{
    FILE *f = fopen("/proc/stat", "r");
    char line[512], want[16];
    bool ok = false;
    if (!f)
        return false;
    snprintf(want, sizeof want, "cpu%d ", cpu);
    while (fgets(line, sizeof line, f)) {
        unsigned long long v[8] = {0};
        if (strncmp(line, want, strlen(want)) != 0)
            continue;
        if (sscanf(line + strlen(want), "%llu %llu %llu %llu %llu %llu %llu %llu",
                   &v[0], &v[1], &v[2], &v[3], &v[4], &v[5], &v[6], &v[7]) == 8) {
            double hz = (double)sysconf(_SC_CLK_TCK);
            *busy = (double)(v[0] + v[1] + v[2] + v[5] + v[6] + v[7]) / hz;
            *steal = (double)v[7] / hz;
            ok = true;
        }
        break;
    }
    fclose(f);
    return ok;
}

static double self_cpu_seconds(void)
{
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    return (double)ru.ru_utime.tv_sec + ru.ru_utime.tv_usec * 1e-6 +
           (double)ru.ru_stime.tv_sec + ru.ru_stime.tv_usec * 1e-6;
}

/* Pin pid (0: us) to one CPU; false if the machine or kernel says no. */
static bool pin(pid_t pid, int cpu)
{
    if (sysconf(_SC_NPROCESSORS_ONLN) < 2)
        return false;
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(cpu, &set);
    return sched_setaffinity(pid, sizeof set, &set) == 0;
}

/* --- the server ---------------------------------------------------------- */

/* Start the server on 127.0.0.1 and a free port, its stderr in a temporary
 * file; wait for its "listening" line.  Returns the port, or -1. */
static int server_start(struct run *r, const char *path, const char *map,
                        bool pin_it)
{
    char logname[] = "/tmp/w3d-loadgen-XXXXXX";
    int logfd = mkstemp(logname);
    if (logfd < 0) {
        perror("w3d-loadgen: mkstemp");
        return -1;
    }
    char maxc[16];
    snprintf(maxc, sizeof maxc, "%d", r->n > 1000 ? r->n : 1000);
    const char *argv[18] = {path, "--bind", "127.0.0.1", "--port", "0",
                            "--ssh-port", "0", "--max-per-ip", "0",
                            "--max-clients", maxc, "--seed", "1",
                            "--log-level", "info"};
    int k = 15;
    if (map) {
        argv[k++] = "--map";
        argv[k++] = map;
    }
    argv[k] = NULL;
    pid_t pid = fork();
    if (pid < 0) {
        perror("w3d-loadgen: fork");
        return -1;
    }
    if (pid == 0) {
        if (pin_it)
            pin(0, 1);
        int devnull = open("/dev/null", O_RDWR);
        dup2(devnull, 0);
        dup2(devnull, 1);
        dup2(logfd, 2);
        execv(path, (char *const *)argv);
        _exit(127);
    }
    r->pid = pid;
    int port = -1;
    double deadline = bench_now() + start_timeout;
    while (port < 0 && bench_now() < deadline) {
        char buf[4096];
        ssize_t n = pread(logfd, buf, sizeof buf - 1, 0);
        if (n > 0) {
            buf[n] = 0;
            char *p = strstr(buf, "listening on ");
            if (p && (p = strstr(p, " port ")) && strchr(p, '\n'))
                port = atoi(p + 6);
        }
        if (waitpid(pid, NULL, WNOHANG) == pid) {
            fprintf(stderr, "w3d-loadgen: the server exited; its log is %s\n",
                    logname);
            r->pid = 0;
            close(logfd);
            return -1;
        }
        if (port < 0)
            usleep(20000);
    }
    close(logfd);
    if (port <= 0) {
        fprintf(stderr, "w3d-loadgen: no 'listening' line in %s\n", logname);
        return -1;
    }
    unlink(logname);
    return port;
}

/* SIGTERM the server we started and wait; SIGKILL after stop_timeout.
 * Returns its exit status, or -1. */
static int server_stop(struct run *r)
{
    if (r->pid <= 0)
        return -1;
    kill(r->pid, SIGTERM);
    double deadline = bench_now() + stop_timeout;
    int st;
    while (bench_now() < deadline) {
        if (waitpid(r->pid, &st, WNOHANG) == r->pid)
            return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
        usleep(20000);
    }
    kill(r->pid, SIGKILL);
    waitpid(r->pid, &st, 0);
    fprintf(stderr, "w3d-loadgen: the server did not stop on SIGTERM\n");
    return -1;
}

/* --- one client ---------------------------------------------------------- */

static void client_close(struct run *r, struct client *c)
{
    if (c->closed)
        return;
    ev_io_stop(r->loop, &c->rio);
    ev_timer_stop(r->loop, &c->key_w);
    ev_timer_stop(r->loop, &c->slow_w);
    close(c->fd);
    c->closed = true;
    r->closed++;
}

static void put(unsigned char *out, int *n, int cap, const unsigned char *p,
                int len)
{
    if (*n + len <= cap) {
        memcpy(out + *n, p, (size_t)len);
        *n += len;
    }
}

/* Our answer to the server's WILL/WONT/DO/DONT opt, into out. */
static void negotiate(struct run *r, struct client *c, unsigned char verb,
                      unsigned char opt, unsigned char *out, int *n, int cap)
{
    if (verb == WONT || verb == DONT)
        return;
    bool will = verb == WILL; /* the server will: we answer DO or DONT */
    if (c->answered[will ? 0 : 1][opt])
        return;
    c->answered[will ? 0 : 1][opt] = true;
    if (will) {
        bool yes = opt == OPT_ECHO || opt == OPT_SGA;
        unsigned char a[3] = {IAC, yes ? DO : DONT, opt};
        put(out, n, cap, a, 3);
    } else if (opt == OPT_NAWS) {
        unsigned char a[12] = {IAC, WILL, OPT_NAWS, IAC, SB, OPT_NAWS,
                               (unsigned char)(r->w >> 8), (unsigned char)r->w,
                               (unsigned char)(r->h >> 8), (unsigned char)r->h,
                               IAC, SE};
        put(out, n, cap, a, 12); /* sizes below 255: no IAC to double */
    } else if (opt == OPT_TTYPE) {
        unsigned char a[3] = {IAC, WILL, OPT_TTYPE};
        put(out, n, cap, a, 3);
    } else {
        unsigned char a[3] = {IAC, WONT, opt};
        put(out, n, cap, a, 3);
    }
}

static void on_frame(struct run *r, struct client *c, double t)
{
    if (!c->first_frame) {
        c->first_frame = true;
        r->got_first++;
    }
    if (!r->measuring)
        return;
    c->frames++;
    if (c->waiting) {
        lat_add(&r->lat[c->kind], t - c->key_at);
        c->waiting = false;
    }
}

/* Feed bytes from the server through the telnet parser and the frame
 * counter; replies go out at once. */
static void feed(struct run *r, struct client *c, const unsigned char *p,
                 size_t n)
{
    unsigned char out[256];
    int no = 0;
    double t = bench_now();
    if (r->measuring)
        c->bytes += n;
    for (size_t i = 0; i < n; i++) {
        unsigned char b = p[i];
        switch (c->ts) {
        case T_DATA:
            if (b == IAC) {
                c->ts = T_IAC;
                continue;
            }
            break; /* data: to the frame counter below */
        case T_IAC:
            c->ts = T_DATA;
            if (b == WILL || b == WONT || b == DO || b == DONT) {
                c->verb = b;
                c->ts = T_VERB;
            } else if (b == SB) {
                c->sb_len = 0;
                c->ts = T_SB;
            }
            if (b != IAC)
                continue;
            break; /* IAC IAC: a data byte 255 */
        case T_VERB:
            negotiate(r, c, c->verb, b, out, &no, (int)sizeof out);
            c->ts = T_DATA;
            continue;
        case T_SB:
            if (b == IAC)
                c->ts = T_SB_IAC;
            else if (c->sb_len < SB_MAX)
                c->sb[c->sb_len++] = b;
            continue;
        case T_SB_IAC:
            if (b == IAC) {
                if (c->sb_len < SB_MAX)
                    c->sb[c->sb_len++] = b;
                c->ts = T_SB;
                continue;
            }
            c->ts = T_DATA;
            if (b == SE && c->sb_len >= 2 && c->sb[0] == OPT_TTYPE &&
                c->sb[1] == TTYPE_SEND) {
                static const unsigned char is[] = {IAC, SB, OPT_TTYPE, TTYPE_IS,
                                                   'X', 'T', 'E', 'R', 'M',
                                                   IAC, SE};
                put(out, &no, (int)sizeof out, is, (int)sizeof is);
            }
            continue;
        }
        /* a data byte: look for the frame start */
        if (b == (unsigned char)frame_start[c->match]) {
            if (++c->match == sizeof frame_start - 1) {
                c->match = 0;
                on_frame(r, c, t);
            }
        } else {
            c->match = b == '\033' ? 1 : 0;
        }
    }
    if (no > 0 && send(c->fd, out, (size_t)no, MSG_NOSIGNAL) < 0 &&
        errno != EAGAIN)
        client_close(r, c);
}

/* Read what is there (at most `max` bytes); false if c closed. */
static bool client_read(struct run *r, struct client *c, size_t max)
{
    static unsigned char buf[READ_CHUNK];
    if (max > sizeof buf)
        max = sizeof buf;
    ssize_t n = recv(c->fd, buf, max, 0);
    if (n > 0) {
        feed(r, c, buf, (size_t)n);
        return !c->closed;
    }
    if (n == 0 || (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR)) {
        client_close(r, c);
        return false;
    }
    return true;
}

static void on_readable(struct ev_loop *loop, ev_io *w, int revents)
{
    (void)loop;
    (void)revents;
    struct client *c = w->data;
    client_read((struct run *)ev_userdata(loop), c, READ_CHUNK);
}

static void on_slow_read(struct ev_loop *loop, ev_timer *w, int revents)
{
    (void)revents;
    struct client *c = w->data;
    struct run *r = ev_userdata(loop);
    size_t budget = (size_t)(r->slow_rate / SLOW_SLICES);
    client_read(r, c, budget > 0 ? budget : 1);
}

static void on_key(struct ev_loop *loop, ev_timer *w, int revents)
{
    (void)revents;
    struct client *c = w->data;
    struct run *r = ev_userdata(loop);
    if (!c->first_frame)
        return; /* not playing yet */
    char key = 'd';
    if (c->kind == WALK)
        key = c->keys % WALK_CYCLE < WALK_CYCLE - WALK_TURNS ? 'w' : 'd';
    ssize_t n = send(c->fd, &key, 1, MSG_NOSIGNAL | MSG_DONTWAIT);
    if (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK) {
        client_close(r, c);
        return;
    }
    if (n == 1) {
        c->keys++;
        if (r->measuring && !c->waiting) {
            c->waiting = true;
            c->key_at = bench_now();
        }
    }
}

/* The kind of client i: the kind furthest behind its share of the mix. */
static enum kind kind_of(const int mix[NKIND], const int counts[NKIND], int i)
{
    int best = 0;
    double best_gap = -1e9;
    for (int k = 0; k < NKIND; k++) {
        double gap = mix[k] / 100.0 * (i + 1) - counts[k];
        if (mix[k] > 0 && gap > best_gap) {
            best = k;
            best_gap = gap;
        }
    }
    return (enum kind)best;
}

static int client_open(struct run *r, struct client *c)
{
    c->fd = socket(AF_INET, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
    if (c->fd < 0)
        return -1;
    int one = 1;
    setsockopt(c->fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    if (c->kind == SLOW) {
        int rcv = SLOW_RCVBUF;
        setsockopt(c->fd, SOL_SOCKET, SO_RCVBUF, &rcv, sizeof rcv);
    }
    struct sockaddr_in sa = {.sin_family = AF_INET,
                             .sin_port = htons((uint16_t)r->port)};
    sa.sin_addr.s_addr = htonl(INADDR_LOOPBACK); /* loopback only */
    if (connect(c->fd, (struct sockaddr *)&sa, sizeof sa) < 0 &&
        errno != EINPROGRESS) {
        close(c->fd);
        return -1;
    }
    ev_io_init(&c->rio, on_readable, c->fd, EV_READ);
    c->rio.data = c;
    /* every client presses at the same rate, at its own phase */
    double period = 1.0 / r->key_hz;
    double phase = period * (double)((c->id * 7919) % 1000) / 1000.0;
    ev_timer_init(&c->key_w, on_key, period + phase, period);
    c->key_w.data = c;
    ev_timer_init(&c->slow_w, on_slow_read, 1.0 / SLOW_SLICES,
                  1.0 / SLOW_SLICES);
    c->slow_w.data = c;
    if (c->kind == SLOW)
        ev_timer_start(r->loop, &c->slow_w);
    else
        ev_io_start(r->loop, &c->rio);
    if (c->kind != IDLE)
        ev_timer_start(r->loop, &c->key_w);
    return 0;
}

/* --- phases -------------------------------------------------------------- */

static void on_phase(struct ev_loop *loop, ev_timer *w, int revents)
{
    (void)revents;
    struct run *r = w->data;
    double t = bench_now();
    if (r->phase == 0) {
        /* connecting: go on once everyone has a frame, or at the timeout */
        if (r->got_first + r->closed < r->n &&
            t - r->t_connect0 < r->connect_timeout)
            return;
        r->t_connected = t;
        r->phase = 1;
        ev_timer_stop(loop, w);
        ev_timer_set(w, warmup, 0);
        ev_timer_start(loop, w);
    } else if (r->phase == 1) {
        r->phase = 2;
        r->measuring = true;
        r->t_measure0 = bench_now();
        r->cpu0 = r->pid > 0 ? proc_cpu_seconds(r->pid) : -1;
        r->rss1_kib = r->pid > 0 ? proc_rss_kib(r->pid) : -1;
        r->self0 = self_cpu_seconds();
        r->cpu_ok = r->server_cpu >= 0 &&
                    cpu_busy_seconds(r->server_cpu, &r->busy0, &r->steal0);
        ev_timer_set(w, r->seconds, 0);
        ev_timer_start(loop, w);
    } else {
        r->measuring = false;
        r->t_measure1 = bench_now();
        r->cpu1 = r->pid > 0 ? proc_cpu_seconds(r->pid) : -1;
        r->self1 = self_cpu_seconds();
        r->cpu_ok = r->cpu_ok &&
                    cpu_busy_seconds(r->server_cpu, &r->busy1, &r->steal1);
        r->phase = 3;
        ev_break(loop, EVBREAK_ALL);
    }
}

/* --- report -------------------------------------------------------------- */

struct row {
    int n;
    double fps_p50, fps_p5, fps_min, lat_p50, lat_p99, bps_p50;
    size_t samples;
};

static void summarise(struct run *r, int kind, struct row *row)
{
    double secs = r->t_measure1 - r->t_measure0;
    double *fps = malloc((size_t)r->n * sizeof *fps);
    double *bps = malloc((size_t)r->n * sizeof *bps);
    *row = (struct row){0};
    if (!fps || !bps) {
        free(fps);
        free(bps);
        return;
    }
    int k = 0;
    for (int i = 0; i < r->n; i++) {
        const struct client *c = &r->c[i];
        if (kind >= 0 ? (int)c->kind != kind : c->kind > WALK)
            continue;
        fps[k] = (double)c->frames / secs;
        bps[k++] = (double)c->bytes / secs;
    }
    row->n = k;
    if (k > 0) {
        row->fps_p50 = quantile(fps, (size_t)k, 0.5);
        row->fps_p5 = quantile(fps, (size_t)k, 0.05);
        row->fps_min = fps[0];
        row->bps_p50 = quantile(bps, (size_t)k, 0.5);
    }
    /* latency: one kind, or turn and walk together */
    struct lat all = {0};
    for (int q = 0; q < NKIND; q++)
        if (kind >= 0 ? q == kind : q <= WALK)
            for (size_t i = 0; i < r->lat[q].n; i++)
                lat_add(&all, r->lat[q].v[i]);
    row->samples = all.n;
    row->lat_p50 = quantile(all.v, all.n, 0.5) * 1e3;
    row->lat_p99 = quantile(all.v, all.n, 0.99) * 1e3;
    free(all.v);
    free(fps);
    free(bps);
}

static void report(struct run *r, FILE *csv, const char *label)
{
    double secs = r->t_measure1 - r->t_measure0;
    double cpu = r->cpu0 >= 0 && r->cpu1 >= 0 ? (r->cpu1 - r->cpu0) / secs : -1;
    double self = (r->self1 - r->self0) / secs;
    double per_kib = r->rss0_kib > 0 && r->rss1_kib > 0
                         ? (double)(r->rss1_kib - r->rss0_kib) / r->n
                         : -1;
    int counts[NKIND] = {0};
    for (int i = 0; i < r->n; i++)
        counts[r->c[i].kind]++;
    printf("\n## w3d-loadgen: %d clients (turn %d, walk %d, idle %d, slow %d), "
           "%dx%d, keys %.0f/s, %.1f s measured\n\n",
           r->n, counts[TURN], counts[WALK], counts[IDLE], counts[SLOW], r->w,
           r->h, r->key_hz, secs);
    printf("connected and first frame: %d of %d in %.2f s; closed by the "
           "server: %d\n",
           r->got_first, r->n, r->t_connected - r->t_connect0, r->closed);
    printf("server: CPU %.0f%% of one core; RSS %ld KiB before, %ld KiB with "
           "the clients: %.0f KiB per client\n",
           cpu * 100, r->rss0_kib, r->rss1_kib, per_kib);
    printf("load generator: CPU %.0f%% of one core%s\n", self * 100,
           self > 0.9 ? " (SATURATED: the figures are a lower bound)" : "");
    double other = -1;
    if (r->cpu_ok && cpu >= 0) {
        double busy = (r->busy1 - r->busy0) / secs;
        double steal = (r->steal1 - r->steal0) / secs;
        other = busy - cpu - steal;
        if (other < 0)
            other = 0;
        printf("CPU %d (the server's): busy %.0f%%: the server %.0f%%, other "
               "processes %.0f%%, stolen by the hypervisor %.0f%%\n",
               r->server_cpu, busy * 100, cpu * 100, other * 100,
               steal * 100);
    }
    printf("\n");
    printf("| clients | n | frames/s p50 | p5 | min | latency ms p50 | p99 | "
           "samples | KB/s p50 |\n");
    printf("|---|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    for (int kind = -1; kind < NKIND; kind++) {
        struct row row;
        summarise(r, kind, &row);
        if (row.n == 0)
            continue;
        const char *name = kind < 0 ? "turn+walk" : kind_names[kind];
        /* (In the table, "turn+walk" only when it is not the same as the
         * one kind's row; the CSV always has it, for the plot.) */
        if (kind >= 0 || (counts[TURN] > 0 && counts[WALK] > 0))
            printf("| %s | %d | %.1f | %.1f | %.1f | %.1f | %.1f | %zu | "
                   "%.1f |\n",
                   name, row.n, row.fps_p50, row.fps_p5, row.fps_min,
                   row.lat_p50, row.lat_p99, row.samples, row.bps_p50 / 1e3);
        if (csv)
            fprintf(csv, "%s,%d,%s,%d,%.2f,%.2f,%.2f,%.2f,%.2f,%zu,%.0f,%.1f,"
                         "%.1f,%.1f,%.2f,%.1f\n",
                    label, r->n, name, row.n, row.fps_p50, row.fps_p5,
                    row.fps_min, row.lat_p50, row.lat_p99, row.samples,
                    row.bps_p50, cpu * 100, per_kib, self * 100, secs,
                    other * 100);
    }
    fflush(stdout);
}

/* --- main ---------------------------------------------------------------- */

static const char usage[] =
    "usage: w3d-loadgen [--server PATH [--map FILE] | --pid PID --port N]\n"
    "                   [--clients N] [--seconds S] [--mix T,W,I,S]\n"
    "                   [--size WxH] [--key-hz HZ] [--slow-rate BYTES]\n"
    "                   [--connect-timeout S] [--csv FILE] [--label TEXT]\n"
    "                   [--no-pin]\n"
    "       w3d-loadgen -h | --help | --version\n"
    "  --server PATH   start this w3d-server (default build/w3d-server)\n"
    "  --map FILE      ... with this map (default: its built-in map)\n"
    "  --pid, --port   measure a server already listening on 127.0.0.1\n"
    "  --clients N     clients, 1..10000 (10)\n"
    "  --seconds S     measurement time (10)\n"
    "  --mix T,W,I,S   percentages of turning, walking, idle and slow-reading\n"
    "                  clients (60,20,10,10)\n"
    "  --size WxH      window size sent with NAWS (80x24)\n"
    "  --key-hz HZ     key presses per second of a playing client (30)\n"
    "  --slow-rate B   bytes per second a slow reader reads (2000)\n"
    "  --connect-timeout S  at most this long for all first frames (20)\n"
    "  --csv FILE      append one line per kind of client to FILE\n"
    "  --label TEXT    first column of those lines\n"
    "  --no-pin        do not pin the load generator and server to CPUs\n"
    "  -h, --help      this text\n"
    "  --version       the version\n"
    "A number may be written in any form strtod() reads (10, 2.5, 1e3).\n";

static bool num(const char *s, double lo, double hi, double *v)
{
    char *end;
    *v = strtod(s, &end);
    return *s && !*end && *v >= lo && *v <= hi;
}

int main(int argc, char **argv)
{
    struct run r = {.n = 10, .w = 80, .h = 24, .key_hz = 30,
                    .slow_rate = 2000, .seconds = 10, .connect_timeout = 20,
                    .mix = {60, 20, 10, 10}};
    const char *server = "build/w3d-server", *map = NULL, *csv_path = NULL;
    const char *label = "";
    bool do_pin = true;
    double v;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i], *val = i + 1 < argc ? argv[i + 1] : NULL;
        bool ok = true;
        if (strcmp(a, "-h") == 0 || strcmp(a, "--help") == 0) {
            fputs(usage, stdout);
            return 0;
        } else if (strcmp(a, "--version") == 0) {
            puts("w3d-loadgen " W3D_VERSION);
            return 0;
        } else if (strcmp(a, "--no-pin") == 0) {
            do_pin = false;
            continue;
        } else if (!val) {
            ok = false;
        } else if (strcmp(a, "--server") == 0) {
            server = val;
        } else if (strcmp(a, "--map") == 0) {
            map = val;
        } else if (strcmp(a, "--pid") == 0) {
            ok = num(val, 1, 1e9, &v);
            r.pid = (pid_t)v;
        } else if (strcmp(a, "--port") == 0) {
            ok = num(val, 1, 65535, &v);
            r.port = (int)v;
        } else if (strcmp(a, "--clients") == 0) {
            ok = num(val, 1, CLIENTS_MAX, &v);
            r.n = (int)v;
        } else if (strcmp(a, "--seconds") == 0) {
            ok = num(val, 0.1, 3600, &r.seconds);
        } else if (strcmp(a, "--connect-timeout") == 0) {
            ok = num(val, 0.1, 600, &r.connect_timeout);
        } else if (strcmp(a, "--key-hz") == 0) {
            ok = num(val, 0.1, 1000, &r.key_hz);
        } else if (strcmp(a, "--slow-rate") == 0) {
            ok = num(val, 10, 1e9, &v);
            r.slow_rate = (int)v;
        } else if (strcmp(a, "--size") == 0) {
            ok = sscanf(val, "%dx%d", &r.w, &r.h) == 2 && r.w >= 1 &&
                 r.w < 255 && r.h >= 1 && r.h < 255;
        } else if (strcmp(a, "--mix") == 0) {
            int *m = r.mix;
            ok = sscanf(val, "%d,%d,%d,%d", &m[0], &m[1], &m[2], &m[3]) == 4 &&
                 m[0] >= 0 && m[1] >= 0 && m[2] >= 0 && m[3] >= 0 &&
                 m[0] + m[1] + m[2] + m[3] == 100;
        } else if (strcmp(a, "--csv") == 0) {
            csv_path = val;
        } else if (strcmp(a, "--label") == 0) {
            label = val;
        } else {
            ok = false;
        }
        if (!ok) {
            fprintf(stderr, "w3d-loadgen: bad argument '%s'\n%s", a, usage);
            return 2;
        }
        i++;
    }
    if ((r.pid > 0) != (r.port > 0)) {
        fprintf(stderr, "w3d-loadgen: --pid and --port go together\n");
        return 2;
    }
    signal(SIGPIPE, SIG_IGN);
    struct rlimit rl;
    if (getrlimit(RLIMIT_NOFILE, &rl) == 0 && rl.rlim_cur < rl.rlim_max) {
        rl.rlim_cur = rl.rlim_max;
        setrlimit(RLIMIT_NOFILE, &rl);
    }
    if (getrlimit(RLIMIT_NOFILE, &rl) == 0 && rl.rlim_cur < (rlim_t)r.n + 16) {
        fprintf(stderr, "w3d-loadgen: %d clients need more descriptors than "
                        "the limit of %llu\n",
                r.n, (unsigned long long)rl.rlim_cur);
        return 1;
    }
    bool pinned = do_pin && pin(0, 0);
    r.server_cpu = -1;
    bool started = r.pid == 0;
    if (started && (r.port = server_start(&r, server, map, do_pin)) < 0) {
        server_stop(&r);
        return 1;
    }
    if (started ? pinned : do_pin && pin(r.pid, 1))
        r.server_cpu = 1;
    r.rss0_kib = proc_rss_kib(r.pid);

    r.c = calloc((size_t)r.n, sizeof *r.c);
    r.loop = ev_default_loop(EVFLAG_AUTO);
    if (!r.c || !r.loop) {
        fprintf(stderr, "w3d-loadgen: out of memory\n");
        server_stop(&r);
        return 1;
    }
    ev_set_userdata(r.loop, &r);
    printf("w3d-loadgen: server pid %d on 127.0.0.1 port %d%s; load "
           "generator %s\n",
           (int)r.pid, r.port, started ? " (started here)" : "",
           pinned ? "on CPU 0, server on CPU 1" : "not pinned");
    int counts[NKIND] = {0};
    r.t_connect0 = bench_now();
    int status = 0;
    for (int i = 0; i < r.n; i++) {
        struct client *c = &r.c[i];
        c->id = i;
        c->kind = kind_of(r.mix, counts, i);
        counts[c->kind]++;
        if (client_open(&r, c) != 0) {
            fprintf(stderr, "w3d-loadgen: connect: %s\n", strerror(errno));
            c->closed = true;
            r.closed++;
            status = 1;
        }
    }
    ev_timer_init(&r.phase_w, on_phase, 0.05, 0.05);
    r.phase_w.data = &r;
    ev_timer_start(r.loop, &r.phase_w);
    ev_run(r.loop, 0);

    FILE *csv = NULL;
    if (csv_path) {
        csv = fopen(csv_path, "a");
        if (!csv)
            perror(csv_path);
        else if (fseek(csv, 0, SEEK_END) == 0 && ftell(csv) == 0)
            fprintf(csv, "label,clients,kind,n,fps_p50,fps_p5,fps_min,"
                         "lat_p50_ms,lat_p99_ms,lat_samples,bytes_per_s_p50,"
                         "server_cpu_pct,server_kib_per_client,"
                         "loadgen_cpu_pct,seconds,other_on_server_cpu_pct\n");
    }
    report(&r, csv, label);
    if (csv)
        fclose(csv);
    if (r.got_first < r.n) {
        fprintf(stderr, "w3d-loadgen: only %d of %d clients got a frame\n",
                r.got_first, r.n);
        status = 1;
    }
    for (int i = 0; i < r.n; i++)
        client_close(&r, &r.c[i]);
    if (started) {
        int st = server_stop(&r);
        if (st != 0) {
            fprintf(stderr, "w3d-loadgen: server exit status %d\n", st);
            status = 1;
        }
    }
    for (int k = 0; k < NKIND; k++)
        free(r.lat[k].v);
    free(r.c);
    ev_loop_destroy(r.loop);
    return status;
}

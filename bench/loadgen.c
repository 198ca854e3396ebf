/*
 * loadgen.c - w3d-loadgen: many telnet players against one w3d-server on
 * loopback, what each of them gets, and how long a key takes to show.
 *
 *     w3d-loadgen [--server PATH [--map FILE] | --pid PID --port N]
 *                 [--clients N] [--seconds S] [--mix T,W,I,S] [--size WxH]
 *                 [--look seed|256|truecolor] [--key-hz HZ]
 *                 [--repeat-delay S] [--probes N] [--probe-every S]
 *                 [--slow-rate BYTES] [--connect-timeout S]
 *                 [--csv FILE] [--label TEXT] [--threads N] [--no-pin]
 *     w3d-loadgen -h | --help | --version
 *
 * It starts the server itself as a child (on 127.0.0.1, a free port,
 * --max-per-ip 0, its log in a temporary file), or measures one already
 * running (--pid, --port), opens N clients to 127.0.0.1 only, and plays.
 * Every client types like a terminal: a key held down is one byte, then
 * nothing for --repeat-delay (0.5 s), then repeats at --key-hz (30/s), as
 * long as it is held; the server's hold tracker (docs/world.md) turns that
 * into movement at a fixed speed.
 *
 *   turn   holds 'd' (turn right) all the time
 *   walk   holds 'w' for WALK_HOLD_S seconds, then 'd' for TURN_HOLD_S, and
 *          again, so that a walker stuck at a wall keeps changing its view
 *   idle   never presses anything
 *   slow   turns like `turn` but reads only --slow-rate bytes per second
 *          (in 10 slices), with a small receive buffer
 *
 * in the proportions of --mix (percentages, default 60,20,10,10).  Besides
 * them, --probes clients (8) measure key-to-screen latency: each taps 'd'
 * and 'a' in turn, --probe-every seconds apart (0.6) give or take
 * probe_jitter (0.1, uniformly, so that taps fall at every phase of the
 * server's tick), and times the first frame whose stats line shows the
 * heading moved that way.  Each key's own taps are then at least 1.0 s
 * apart, well over the server's 0.7 s wait for a first repeat
 * (docs/world.md, "Held keys"), so that every tap is a fresh press, which
 * turns the player on the next tick (1 degree a tick for three ticks),
 * and never a repeat, which a tap too soon after the last one would be.
 *
 * Each client negotiates like a real telnet client, written here
 * independently of server/telnet.c: DO ECHO and DO SGA for the server's
 * WILLs, WILL NAWS with its size for DO NAWS, WILL TTYPE for DO TTYPE and
 * for TTYPE SEND the name of --look (terminal/caps.c has the table):
 *
 *   seed        VT100           no colours the server knows of: the seed look
 *   256         XTERM-256COLOR  the 256-colour look (inetutils telnet in an
 *                               xterm-256color terminal)
 *   truecolor   XTERM-DIRECT    24-bit colour
 *
 * anything else is refused once.  Like a terminal it follows the cursor
 * (CUP, the relative moves, CR, LF, BS, printing, UTF-8 as one column) and
 * answers a cursor position request (CSI 6 n) with where the cursor is, so
 * a 256 or truecolor client answers the server's UTF-8 probe as a UTF-8
 * terminal does (the second report one column right of the first) and gets
 * half blocks.  It keeps the text of the screen's first row, the stats
 * line, and checks at the end that every client got the look it asked for
 * (half blocks and 256 colours, 24-bit colours, or neither).
 *
 * Phases: connect (until every client has had its first frame, or
 * --connect-timeout), one second of warm-up, then --seconds of measurement,
 * then every client is closed and a server we started gets SIGTERM (by its
 * PID; SIGKILL after 3 s).  The whole run is bounded and ends by itself.
 *
 * What it measures, per client over the measurement window:
 *   - frames: synchronized-output starts (ESC [ ? 2026 h) received;
 *   - key to next frame: a key sent while no key is awaiting a frame
 *     starts a sample, the first frame start received after it ends it
 *     (whether or not that frame shows the key: the rate frames come at);
 *   - bytes received per second;
 * for the probes, key to screen: from the send() of a tap to the arrival
 * of the end (ESC [ ? 2026 l) of the first frame whose stats line shows
 * "Heading=" moved the tap's way, the arrival taken from the kernel's
 * receive timestamp (SO_TIMESTAMPNS), so that time this program spends on
 * other clients does not count; and for the server process: its CPU share
 * over the window (utime + stime from /proc/PID/stat) and its resident
 * memory per client (VmRSS after connecting minus VmRSS before, over the
 * clients).  The load generator pins itself to CPU 0 and the server to
 * CPU 1 where the machine has two, and reports its own CPU share too: if
 * it is near 100% the figures say more about the load generator than
 * about the server.  The probes' watchers have the loop's highest
 * priority, so that their keys and reads come first in every turn of it.
 */
#define _GNU_SOURCE /* sched_setaffinity, CPU_SET */

#include <arpa/inet.h>
#include <errno.h>
#include <ev.h>
#include <fcntl.h>
#include <math.h>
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
    PROBES_MAX = 64,
    READ_CHUNK = 65536,
    SB_MAX = 64,
    SIZE_MAX_CELLS = 400, /* the server's largest frame side */
    PAR_MAX = 16,         /* CSI parameters kept */
    PAR_VALUE_MAX = 9999,
    REPLY_MAX = 256,      /* bytes of telnet and terminal answers per read */
    SLOW_RCVBUF = 4096,   /* bytes: a slow reader's receive buffer */
    SLOW_SLICES = 10      /* reads per second of a slow reader */
};

static const double start_timeout = 5.0;  /* s for the server to listen */
static const double stop_timeout = 3.0;   /* s for it to exit on SIGTERM */
static const double warmup = 1.0;         /* s between connect and measure */
static const double walk_hold = 2.0;      /* s a walker holds 'w' ... */
static const double turn_hold = 1.0;      /* ... then 'd', in turn */
static const double probe_jitter = 0.1;   /* s: a probe's gaps are
                                           * --probe-every +- this */
static const double probe_miss = 2.0;     /* s after which a tap that has not
                                           * shown is missed: infinitely
                                           * late in the percentiles */
static const double stamp_slack = 0.001;  /* s a kernel timestamp may be
                                           * later than our clock reads */

/* Telnet bytes (RFC 854), on the client's side. */
enum {
    SE = 240, SB = 250, WILL = 251, WONT = 252, DO = 253, DONT = 254,
    IAC = 255, OPT_ECHO = 1, OPT_SGA = 3, OPT_TTYPE = 24, OPT_NAWS = 31,
    TTYPE_IS = 0, TTYPE_SEND = 1
};

enum kind { TURN, WALK, IDLE, SLOW, PROBE, NKIND };
static const char *const kind_names[NKIND] = {"turn", "walk", "idle", "slow",
                                              "probe"};

/* The look a client asks for, by the terminal type it answers. */
enum look_kind { LOOK_K_SEED, LOOK_K_256, LOOK_K_RGB, NLOOK };
static const char *const look_names[NLOOK] = {"seed", "256", "truecolor"};
static const char *const look_ttype[NLOOK] = {"VT100", "XTERM-256COLOR",
                                              "XTERM-DIRECT"};

enum tstate { T_DATA, T_IAC, T_VERB, T_SB, T_SB_IAC };
enum vstate { V_GROUND, V_ESC, V_CSI };

/* What a terminal would make of the server's bytes, as far as this needs:
 * the cursor, the first row's text, frame boundaries, the colours seen. */
struct screen {
    unsigned char vs;      /* enum vstate */
    bool priv;             /* CSI ? ... (a DEC private mode) */
    bool other;            /* CSI with another prefix or intermediate */
    bool wrap;             /* the last column was written: the next
                            * printable goes to the next row first */
    bool in_frame;         /* between ESC [ ? 2026 h and ... l */
    int row, col;          /* the cursor, from 0 */
    int par[PAR_MAX], npar;
    char top[SIZE_MAX_CELLS + 1]; /* row 0 as ASCII ('?' for the rest) */
    /* what frames held (the look check) */
    bool saw_utf8, saw_256, saw_rgb;
};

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
    struct screen scr;
    bool closed, first_frame;
    /* typing: the key held and since when */
    char held;             /* 0: none */
    double held_at, play_at;
    double walk_phase;     /* s into the walker's cycle at play_at */
    unsigned long keys;
    /* measured */
    uint64_t frames, bytes;
    bool waiting;          /* a key awaits its next frame */
    double key_at;
    /* a probe */
    uint64_t rng;
    int dir;               /* +1: the last tap was 'd' (right), -1 'a' */
    double shown;          /* Heading= on the last whole frame, or NAN */
    bool pending;          /* a tap awaits the frame that shows it */
    double pend_at, pend_from;
    int pend_dir;
    double read_at;        /* when the bytes being fed were read */
};

struct lat {               /* latency samples, seconds */
    double *v;
    size_t n, cap;
};

struct run {
    struct ev_loop *loop;
    struct client *c;
    int n, np, port;       /* load clients c[0..n-1], probes after them */
    int w, h;
    enum look_kind look;
    double key_hz, repeat_delay, probe_every;
    int slow_rate;
    double seconds, connect_timeout;
    int mix[NKIND];
    bool measuring;
    int got_first, closed;
    double t_connect0, t_connected, t_measure0, t_measure1;
    struct lat lat[NKIND];
    struct lat screen;     /* key to screen, the probes' samples */
    struct lat lag;        /* probes: read time - kernel arrival */
    unsigned long taps, missed, skipped, unstamped;
    ev_timer phase_w;
    int phase;             /* 0 connect, 1 warm-up, 2 measure, 3 done */
    pid_t pid;             /* the server */
    long rss0_kib, rss1_kib;
    double cpu0, cpu1;     /* server utime + stime, seconds */
    double self0, self1;   /* our own */
    bool cpu_ok;           /* the server's CPU, from /proc/stat: */
    double busy0, busy1, steal0, steal1;
    int server_cpu;        /* the CPU the server is pinned to, or -1 */
    int threads;           /* --threads of a server we start */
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
    snprintf(maxc, sizeof maxc, "%d", r->n + r->np > 1000 ? r->n + r->np : 1000);
    char threads[16];
    snprintf(threads, sizeof threads, "%d", r->threads);
    const char *argv[20] = {path, "--bind", "127.0.0.1", "--port", "0",
                            "--ssh-port", "0", "--max-per-ip", "0",
                            "--max-clients", maxc, "--seed", "1",
                            "--log-level", "info", "--threads", threads};
    int k = 17;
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

static void put(unsigned char *out, int *n, int cap, const void *p, int len)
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
        unsigned char a[16] = {IAC, WILL, OPT_NAWS, IAC, SB, OPT_NAWS};
        size_t k = 6;
        const int v[4] = {r->w >> 8, r->w & 0xff, r->h >> 8, r->h & 0xff};
        for (int i = 0; i < 4; i++) {
            a[k++] = (unsigned char)v[i];
            if (v[i] == IAC) /* 255 in the payload is doubled */
                a[k++] = IAC;
        }
        a[k++] = IAC;
        a[k++] = SE;
        put(out, n, cap, a, (int)k);
    } else if (opt == OPT_TTYPE) {
        unsigned char a[3] = {IAC, WILL, OPT_TTYPE};
        put(out, n, cap, a, 3);
    } else {
        unsigned char a[3] = {IAC, WONT, opt};
        put(out, n, cap, a, 3);
    }
}

/* TTYPE IS <the look's name>, into out. */
static void ttype_is(struct run *r, unsigned char *out, int *n, int cap)
{
    static const unsigned char head[] = {IAC, SB, OPT_TTYPE, TTYPE_IS};
    static const unsigned char tail[] = {IAC, SE};
    const char *name = look_ttype[r->look];
    if (*n + (int)(sizeof head + strlen(name) + sizeof tail) > cap)
        return;
    put(out, n, cap, head, (int)sizeof head);
    put(out, n, cap, name, (int)strlen(name));
    put(out, n, cap, tail, (int)sizeof tail);
}

/* --- the probes' measurement ------------------------------------------------ */

/* The Heading= figure of the stats line, or NAN if it has none. */
static double stats_heading(const struct screen *s)
{
    const char *p = strstr(s->top, "Heading=");
    if (!p)
        return NAN;
    char *end;
    double v = strtod(p + 8, &end);
    return end == p + 8 ? NAN : v;
}

/* b - a in degrees, in (-180, 180]. */
static double turned(double a, double b)
{
    double d = fmod(b - a, 360.0);
    if (d > 180)
        d -= 360;
    else if (d <= -180)
        d += 360;
    return d;
}

/* A probe's tap that has waited too long for its frame is a miss: a
 * sample of infinity, so that the percentiles do not hide it. */
static void probe_expire(struct run *r, struct client *c, double now)
{
    if (c->pending && now - c->pend_at > probe_miss) {
        c->pending = false;
        r->missed++;
        lat_add(&r->screen, INFINITY);
    }
}

/* A probe has a whole frame (its end arrived at t): has the tap shown? */
static void probe_frame(struct run *r, struct client *c, double t)
{
    double h = stats_heading(&c->scr);
    if (isnan(h))
        return;
    probe_expire(r, c, t);
    if (c->pending && turned(c->pend_from, h) * c->pend_dir > 0) {
        lat_add(&r->screen, t - c->pend_at);
        lat_add(&r->lag, c->read_at - t);
        c->pending = false;
    }
    c->shown = h;
}

/* --- what the terminal does with the data -------------------------------- */

static void top_clear(struct screen *s, int from, int to)
{
    for (int x = from; x < to; x++)
        s->top[x] = ' ';
}

static int clampi(int v, int lo, int hi)
{
    return v < lo ? lo : v > hi ? hi : v;
}

static void on_frame(struct run *r, struct client *c, double t)
{
    if (!c->first_frame) {
        /* The first frame is the name prompt: Enter takes the generated
         * name, as a player who does not care would; the warm-up second
         * covers the join. */
        c->first_frame = true;
        r->got_first++;
        (void)send(c->fd, "\r", 1, MSG_NOSIGNAL | MSG_DONTWAIT);
    }
    if (!r->measuring)
        return;
    c->frames++;
    if (c->waiting) {
        lat_add(&r->lat[c->kind], t - c->key_at);
        c->waiting = false;
    }
}

/* SGR parameters: which colour forms a frame uses. */
static void sgr_seen(struct screen *s)
{
    for (int i = 0; i + 1 < s->npar; i++) {
        if (s->par[i] != 38 && s->par[i] != 48)
            continue;
        if (s->par[i + 1] == 5) {
            s->saw_256 = true;
            i += 2;
        } else if (s->par[i + 1] == 2) {
            s->saw_rgb = true;
            i += 4;
        }
    }
}

/* A control sequence ended with `f`: follow the cursor, the frame
 * boundaries and the first row; answer a cursor position request. */
static void csi(struct run *r, struct client *c, unsigned char f, double t,
                unsigned char *out, int *no)
{
    struct screen *s = &c->scr;
    int p0 = s->par[0], p1 = s->npar > 1 ? s->par[1] : 0;
    int k = p0 > 0 ? p0 : 1;
    if (s->priv) {
        if ((f == 'h' || f == 'l') && s->npar == 1 && p0 == 2026) {
            s->in_frame = f == 'h';
            if (f == 'h') {
                on_frame(r, c, t);
            } else if (c->kind == PROBE) {
                probe_frame(r, c, t);
            }
        }
        return; /* other modes, the kitty query (CSI ? u): nothing here */
    }
    if (s->other)
        return;
    switch (f) {
    case 'H':
    case 'f':
        s->row = clampi(k - 1, 0, r->h - 1);
        s->col = clampi((p1 > 0 ? p1 : 1) - 1, 0, r->w - 1);
        s->wrap = false;
        break;
    case 'A':
        s->row = clampi(s->row - k, 0, r->h - 1);
        s->wrap = false;
        break;
    case 'B':
        s->row = clampi(s->row + k, 0, r->h - 1);
        s->wrap = false;
        break;
    case 'C':
        s->col = clampi(s->col + k, 0, r->w - 1);
        s->wrap = false;
        break;
    case 'D':
        s->col = clampi(s->col - k, 0, r->w - 1);
        s->wrap = false;
        break;
    case 'J': /* erase in display: 0 from the cursor, 1 to it, 2 all */
        if (p0 == 2 || p0 == 3 || (p0 == 1 && s->row > 0))
            top_clear(s, 0, r->w);
        else if (p0 == 0 && s->row == 0)
            top_clear(s, s->col, r->w);
        else if (p0 == 1)
            top_clear(s, 0, s->col + 1);
        break;
    case 'K': /* erase in line */
        if (s->row == 0)
            top_clear(s, p0 == 0 ? s->col : 0, p0 == 1 ? s->col + 1 : r->w);
        break;
    case 'm':
        if (s->in_frame)
            sgr_seen(s);
        break;
    case 'n':
        if (p0 == 6) { /* where the cursor is, as a terminal answers */
            char a[24];
            int n = snprintf(a, sizeof a, "\033[%d;%dR", s->row + 1,
                             s->col + 1);
            put(out, no, REPLY_MAX, a, n);
        }
        break;
    default:
        break;
    }
}

/* One data byte (telnet stripped) through the terminal. */
static void screen_byte(struct run *r, struct client *c, unsigned char b,
                        double t, unsigned char *out, int *no)
{
    struct screen *s = &c->scr;
    switch (s->vs) {
    case V_ESC:
        if (b == '[') {
            s->vs = V_CSI;
            s->priv = s->other = false;
            s->npar = 1;
            s->par[0] = 0;
        } else {
            s->vs = V_GROUND; /* ESC 7, ESC ( B ...: none move the cursor
                               * in what the server sends */
        }
        return;
    case V_CSI:
        if (b >= '0' && b <= '9') {
            int *p = &s->par[s->npar - 1];
            *p = *p * 10 + (b - '0');
            if (*p > PAR_VALUE_MAX)
                *p = PAR_VALUE_MAX;
        } else if (b == ';') {
            if (s->npar < PAR_MAX)
                s->par[s->npar++] = 0;
        } else if (b == '?' && s->npar == 1 && s->par[0] == 0) {
            s->priv = true;
        } else if (b >= 0x40 && b <= 0x7e) {
            s->vs = V_GROUND;
            csi(r, c, b, t, out, no);
        } else if (b == 0x1b) {
            s->vs = V_ESC; /* a sequence cut short by another */
        } else {
            s->other = true; /* <, =, >, intermediates */
        }
        return;
    default:
        break;
    }
    if (b == 0x1b) {
        s->vs = V_ESC;
        return;
    }
    if (b < 0x20 || b == 0x7f) {
        if (b == '\r') {
            s->col = 0;
            s->wrap = false;
        } else if (b == '\n') {
            if (s->row < r->h - 1)
                s->row++;
            else
                top_clear(s, 0, r->w); /* a scroll: row 0 left the screen */
            s->wrap = false;
        } else if (b == '\b' && s->col > 0) {
            s->col--;
            s->wrap = false;
        }
        return;
    }
    if (b >= 0x80 && b < 0xc0)
        return; /* a UTF-8 continuation byte: no column of its own */
    if (b >= 0xc0 && s->in_frame)
        s->saw_utf8 = true;
    if (s->wrap) {
        s->wrap = false;
        s->col = 0;
        if (s->row < r->h - 1)
            s->row++;
        else
            top_clear(s, 0, r->w);
    }
    if (s->row == 0)
        s->top[s->col] = b < 0x80 ? (char)b : '?';
    if (s->col == r->w - 1)
        s->wrap = true;
    else
        s->col++;
}

/* Feed bytes from the server (arrived at t) through the telnet parser and
 * the terminal; replies go out at once. */
static void feed(struct run *r, struct client *c, const unsigned char *p,
                 size_t n, double t)
{
    unsigned char out[REPLY_MAX];
    int no = 0;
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
            break; /* data: to the terminal below */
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
                c->sb[1] == TTYPE_SEND)
                ttype_is(r, out, &no, (int)sizeof out);
            continue;
        }
        if (c->scr.vs == V_GROUND && b >= 0x20 && b < 0x7f && c->scr.row &&
            c->scr.col < r->w - 1) {
            c->scr.col++; /* the common case, printing below row 0 */
            continue;
        }
        screen_byte(r, c, b, t, out, &no);
    }
    if (no > 0 && send(c->fd, out, (size_t)no, MSG_NOSIGNAL) < 0 &&
        errno != EAGAIN)
        client_close(r, c);
}

/* recv() for a probe: the time the bytes arrived, from the kernel's
 * receive timestamp (SO_TIMESTAMPNS, on CLOCK_REALTIME) moved to our
 * monotonic clock, else the time of the read. */
static ssize_t recv_stamped(struct run *r, struct client *c,
                            unsigned char *buf, size_t max, double *t)
{
    union {
        struct cmsghdr align;
        char b[CMSG_SPACE(sizeof(struct timespec))];
    } ctl;
    struct iovec iov = {buf, max};
    struct msghdr m = {.msg_iov = &iov, .msg_iovlen = 1,
                       .msg_control = ctl.b, .msg_controllen = sizeof ctl.b};
    ssize_t n = recvmsg(c->fd, &m, 0);
    double now = bench_now();
    *t = c->read_at = now;
    if (n <= 0)
        return n;
    for (struct cmsghdr *h = CMSG_FIRSTHDR(&m); h; h = CMSG_NXTHDR(&m, h)) {
        if (h->cmsg_level != SOL_SOCKET || h->cmsg_type != SCM_TIMESTAMPNS)
            continue;
        struct timespec ts, real;
        memcpy(&ts, CMSG_DATA(h), sizeof ts);
        clock_gettime(CLOCK_REALTIME, &real);
        double ago = (double)(real.tv_sec - ts.tv_sec) +
                     (double)(real.tv_nsec - ts.tv_nsec) * 1e-9;
        if (ago >= -stamp_slack && ago < 1.0) {
            *t = now - (ago > 0 ? ago : 0);
            return n;
        }
    }
    if (r->measuring)
        r->unstamped++;
    return n;
}

/* Read what is there (at most `max` bytes); false if c closed. */
static bool client_read(struct run *r, struct client *c, size_t max)
{
    static unsigned char buf[READ_CHUNK];
    if (max > sizeof buf)
        max = sizeof buf;
    double t;
    ssize_t n;
    if (c->kind == PROBE) {
        n = recv_stamped(r, c, buf, max, &t);
    } else {
        n = recv(c->fd, buf, max, 0);
        t = c->read_at = bench_now();
    }
    if (n > 0) {
        feed(r, c, buf, (size_t)n, t);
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

/* --- typing ---------------------------------------------------------------- */

/* Send one key byte; false if c closed.  *sent says whether it went. */
static bool send_key(struct run *r, struct client *c, char key, bool *sent)
{
    ssize_t n = send(c->fd, &key, 1, MSG_NOSIGNAL | MSG_DONTWAIT);
    *sent = n == 1;
    if (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK) {
        client_close(r, c);
        return false;
    }
    if (*sent)
        c->keys++;
    return true;
}

/* The key the script of c holds at time t (0: none). */
static char script_key(const struct run *r, const struct client *c, double t)
{
    (void)r;
    if (c->kind == WALK) {
        double p = fmod(t - c->play_at + c->walk_phase, walk_hold + turn_hold);
        return p < walk_hold ? 'w' : 'd';
    }
    return c->kind == IDLE ? 0 : 'd';
}

/* Every 1/--key-hz: as a terminal, a new key goes out at once, a held one
 * again only after the repeat delay, then on every call. */
static void on_key(struct ev_loop *loop, ev_timer *w, int revents)
{
    (void)revents;
    struct client *c = w->data;
    struct run *r = ev_userdata(loop);
    if (!c->first_frame)
        return; /* not playing yet */
    double t = bench_now();
    if (c->play_at == 0)
        c->play_at = t;
    char key = script_key(r, c, t);
    if (!key)
        return;
    if (key == c->held && t - c->held_at < r->repeat_delay)
        return; /* the terminal's repeat delay */
    bool sent;
    if (!send_key(r, c, key, &sent) || !sent)
        return;
    if (key != c->held) {
        c->held = key;
        c->held_at = t;
    }
    if (r->measuring && !c->waiting) {
        c->waiting = true;
        c->key_at = t;
    }
}

/* A probe's next gap: --probe-every +- probe_jitter. */
static double probe_gap(const struct run *r, struct client *c)
{
    return r->probe_every - probe_jitter +
           2 * probe_jitter * bench_unit(&c->rng);
}

/* A probe taps the other turn key, and times it if nothing is pending. */
static void on_probe(struct ev_loop *loop, ev_timer *w, int revents)
{
    (void)revents;
    struct client *c = w->data;
    struct run *r = ev_userdata(loop);
    ev_timer_set(w, probe_gap(r, c), 0);
    ev_timer_start(loop, w);
    if (!c->first_frame)
        return;
    c->dir = c->dir > 0 ? -1 : 1;
    double t = bench_now();
    bool sent;
    if (!send_key(r, c, c->dir > 0 ? 'd' : 'a', &sent) || !sent)
        return;
    if (!r->measuring)
        return;
    r->taps++;
    probe_expire(r, c, t);
    if (c->pending || isnan(c->shown)) {
        r->skipped++; /* its turn is not timed: the last one still is */
        return;
    }
    c->pending = true;
    c->pend_at = t;
    c->pend_from = c->shown;
    c->pend_dir = c->dir;
}

/* The kind of client i: the kind furthest behind its share of the mix. */
static enum kind kind_of(const int mix[NKIND], const int counts[NKIND], int i)
{
    int best = 0;
    double best_gap = -1e9;
    for (int k = 0; k < PROBE; k++) {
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
    if (c->kind == PROBE)
        setsockopt(c->fd, SOL_SOCKET, SO_TIMESTAMPNS, &one, sizeof one);
    struct sockaddr_in sa = {.sin_family = AF_INET,
                             .sin_port = htons((uint16_t)r->port)};
    sa.sin_addr.s_addr = htonl(INADDR_LOOPBACK); /* loopback only */
    if (connect(c->fd, (struct sockaddr *)&sa, sizeof sa) < 0 &&
        errno != EINPROGRESS) {
        close(c->fd);
        return -1;
    }
    top_clear(&c->scr, 0, r->w);
    c->scr.top[r->w] = 0;
    c->shown = NAN;
    c->rng = 0x9e3779b97f4a7c15u * (uint64_t)(c->id + 1);
    ev_io_init(&c->rio, on_readable, c->fd, EV_READ);
    c->rio.data = c;
    c->key_w.data = c->slow_w.data = c;
    if (c->kind == PROBE) {
        ev_timer_init(&c->key_w, on_probe, probe_gap(r, c), 0);
        ev_set_priority(&c->key_w, EV_MAXPRI);
        ev_set_priority(&c->rio, EV_MAXPRI);
    } else {
        /* every client types at the same rate, at its own phase */
        double period = 1.0 / r->key_hz;
        double phase = period * (double)((c->id * 7919) % 1000) / 1000.0;
        ev_timer_init(&c->key_w, on_key, period + phase, period);
        c->walk_phase = (walk_hold + turn_hold) *
                        (double)((c->id * 104729) % 1000) / 1000.0;
    }
    ev_timer_init(&c->slow_w, on_slow_read, 1.0 / SLOW_SLICES,
                  1.0 / SLOW_SLICES);
    if (c->kind == SLOW)
        ev_timer_start(r->loop, &c->slow_w);
    else
        ev_io_start(r->loop, &c->rio);
    if (c->kind != IDLE)
        ev_timer_start(r->loop, &c->key_w);
    return 0;
}

/* Did c's frames come in the look it asked for? */
static bool look_ok(const struct run *r, const struct client *c)
{
    const struct screen *s = &c->scr;
    switch (r->look) {
    case LOOK_K_SEED: return !s->saw_utf8 && !s->saw_256 && !s->saw_rgb;
    case LOOK_K_256: return s->saw_utf8 && s->saw_256 && !s->saw_rgb;
    default: return s->saw_utf8 && s->saw_rgb;
    }
}

/* --- phases -------------------------------------------------------------- */

static void on_phase(struct ev_loop *loop, ev_timer *w, int revents)
{
    (void)revents;
    struct run *r = w->data;
    double t = bench_now();
    if (r->phase == 0) {
        /* connecting: go on once everyone has a frame, or at the timeout */
        if (r->got_first + r->closed < r->n + r->np &&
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

/* One kind of load client (or, for kind -1, turn and walk together). */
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
    for (int q = 0; q < PROBE; q++)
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

/* The probes' key-to-screen figures, ms. */
struct screen_row {
    double p50, p90, p99, lag50, lag99;
    size_t samples;
};

static void summarise_screen(struct run *r, struct screen_row *s)
{
    s->samples = r->screen.n;
    s->p50 = quantile(r->screen.v, r->screen.n, 0.5) * 1e3;
    s->p90 = quantile(r->screen.v, r->screen.n, 0.9) * 1e3;
    s->p99 = quantile(r->screen.v, r->screen.n, 0.99) * 1e3;
    s->lag50 = quantile(r->lag.v, r->lag.n, 0.5) * 1e3;
    s->lag99 = quantile(r->lag.v, r->lag.n, 0.99) * 1e3;
}

static const char csv_header[] =
    "label,clients,kind,n,fps_p50,fps_p5,fps_min,lat_p50_ms,lat_p99_ms,"
    "lat_samples,bytes_per_s_p50,server_cpu_pct,server_kib_per_client,"
    "loadgen_cpu_pct,seconds,other_on_server_cpu_pct,look,screen_p50_ms,"
    "screen_p90_ms,screen_p99_ms,screen_samples,screen_missed\n";

/* Returns the number of clients that got a frame in another look. */
static int report(struct run *r, FILE *csv, const char *label)
{
    double secs = r->t_measure1 - r->t_measure0;
    double cpu = r->cpu0 >= 0 && r->cpu1 >= 0 ? (r->cpu1 - r->cpu0) / secs : -1;
    double self = (r->self1 - r->self0) / secs;
    int all = r->n + r->np;
    double per_kib = r->rss0_kib > 0 && r->rss1_kib > 0
                         ? (double)(r->rss1_kib - r->rss0_kib) / all
                         : -1;
    int counts[NKIND] = {0}, framed = 0, right = 0;
    for (int i = 0; i < all; i++) {
        counts[r->c[i].kind]++;
        if (r->c[i].first_frame) {
            framed++;
            right += look_ok(r, &r->c[i]);
        }
    }
    printf("\n## w3d-loadgen: %d clients (turn %d, walk %d, idle %d, slow %d) "
           "and %d probes, %dx%d, look %s (TTYPE %s), keys: repeats at %.0f/s "
           "after %.2f s, %.1f s measured\n\n",
           r->n, counts[TURN], counts[WALK], counts[IDLE], counts[SLOW], r->np,
           r->w, r->h, look_names[r->look], look_ttype[r->look], r->key_hz,
           r->repeat_delay, secs);
    printf("connected and first frame: %d of %d in %.2f s; closed by the "
           "server: %d\n",
           r->got_first, all, r->t_connected - r->t_connect0, r->closed);
    static const char *const look_said[NLOOK] = {
        "no UTF-8 and no 256 or 24-bit colours",
        "half blocks (UTF-8) and 256 colours",
        "half blocks (UTF-8) and 24-bit colours"};
    printf("look: %d of %d clients got frames with %s%s\n", right, framed,
           look_said[r->look], right < framed ? " (WRONG LOOK)" : "");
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
    struct screen_row sc;
    summarise_screen(r, &sc);
    if (r->np > 0)
        printf("key to screen (%d probes tapping every %.2f-%.2f s, to the "
               "end of the first frame that shows the turn): p50 %.1f ms, "
               "p90 %.1f, p99 %.1f; %zu samples of %lu taps (%lu missed: not "
               "shown in %.0f s; %lu not timed: the one before had not shown "
               "yet); probe "
               "reads came %.2f ms (p50), %.2f ms (p99) after the kernel "
               "had the bytes%s\n",
               r->np, r->probe_every - probe_jitter,
               r->probe_every + probe_jitter, sc.p50, sc.p90, sc.p99,
               sc.samples, r->taps, r->missed, probe_miss, r->skipped,
               sc.lag50,
               sc.lag99,
               r->unstamped ? " (some reads had no kernel timestamp)" : "");
    printf("\n");
    printf("| clients | n | frames/s p50 | p5 | min | key to next frame ms "
           "p50 | p99 | samples | KB/s p50 |\n");
    printf("|---|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    for (int kind = -1; kind < PROBE; kind++) {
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
                         "%.1f,%.1f,%.2f,%.1f,%s,%.2f,%.2f,%.2f,%zu,%lu\n",
                    label, r->n, name, row.n, row.fps_p50, row.fps_p5,
                    row.fps_min, row.lat_p50, row.lat_p99, row.samples,
                    row.bps_p50, cpu * 100, per_kib, self * 100, secs,
                    other * 100, look_names[r->look], sc.p50, sc.p90, sc.p99,
                    sc.samples, r->missed);
    }
    fflush(stdout);
    return framed - right;
}

/* --- main ---------------------------------------------------------------- */

static const char usage[] =
    "usage: w3d-loadgen [--server PATH [--map FILE] | --pid PID --port N]\n"
    "                   [--clients N] [--seconds S] [--mix T,W,I,S]\n"
    "                   [--size WxH] [--look seed|256|truecolor]\n"
    "                   [--key-hz HZ] [--repeat-delay S] [--probes N]\n"
    "                   [--probe-every S] [--slow-rate BYTES]\n"
    "                   [--connect-timeout S] [--csv FILE] [--label TEXT]\n"
    "                   [--threads N] [--no-pin]\n"
    "       w3d-loadgen -h | --help | --version\n"
    "  --server PATH   start this w3d-server (default build/w3d-server)\n"
    "  --map FILE      ... with this map (default: its built-in map)\n"
    "  --pid, --port   measure a server already listening on 127.0.0.1\n"
    "  --clients N     load clients, 1..10000 (10)\n"
    "  --seconds S     measurement time (10)\n"
    "  --mix T,W,I,S   percentages of turning, walking, idle and slow-reading\n"
    "                  clients (60,20,10,10)\n"
    "  --size WxH      window size sent with NAWS (80x24)\n"
    "  --look L        the terminal every client is: seed (TTYPE VT100), 256\n"
    "                  (XTERM-256COLOR, answers the UTF-8 probe: half\n"
    "                  blocks) or truecolor (XTERM-DIRECT) (256)\n"
    "  --key-hz HZ     key repeats per second of a held key (30)\n"
    "  --repeat-delay S  seconds from a key's press to its first repeat (0.5)\n"
    "  --probes N      extra clients timing key to screen, 0..64 (8)\n"
    "  --probe-every S  a probe taps a turn key every S (+-0.1) seconds,\n"
    "                  0.5..60 (0.6)\n"
    "  --slow-rate B   bytes per second a slow reader reads (2000)\n"
    "  --connect-timeout S  at most this long for all first frames (20)\n"
    "  --csv FILE      append one line per kind of client to FILE\n"
    "  --label TEXT    first column of those lines\n"
    "  --threads N     the server's --threads, 1..256 (1), for a server\n"
    "                  started here (with --pid: what it runs with); above\n"
    "                  1 the server is not pinned: its threads share the\n"
    "                  CPUs with the load generator\n"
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

static bool look_from(const char *s, enum look_kind *l)
{
    for (int i = 0; i < NLOOK; i++)
        if (strcmp(s, look_names[i]) == 0) {
            *l = (enum look_kind)i;
            return true;
        }
    return false;
}

int main(int argc, char **argv)
{
    struct run r = {.n = 10, .np = 8, .w = 80, .h = 24, .look = LOOK_K_256,
                    .key_hz = 30, .repeat_delay = 0.5, .probe_every = 0.6,
                    .slow_rate = 2000, .seconds = 10, .connect_timeout = 20,
                    .mix = {60, 20, 10, 10}, .threads = 1};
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
        } else if (strcmp(a, "--threads") == 0) {
            ok = num(val, 1, 256, &v);
            r.threads = (int)v;
        } else if (strcmp(a, "--clients") == 0) {
            ok = num(val, 1, CLIENTS_MAX, &v);
            r.n = (int)v;
        } else if (strcmp(a, "--seconds") == 0) {
            ok = num(val, 0.1, 3600, &r.seconds);
        } else if (strcmp(a, "--connect-timeout") == 0) {
            ok = num(val, 0.1, 600, &r.connect_timeout);
        } else if (strcmp(a, "--key-hz") == 0) {
            ok = num(val, 0.1, 1000, &r.key_hz);
        } else if (strcmp(a, "--repeat-delay") == 0) {
            ok = num(val, 0, 10, &r.repeat_delay);
        } else if (strcmp(a, "--probes") == 0) {
            ok = num(val, 0, PROBES_MAX, &v);
            r.np = (int)v;
        } else if (strcmp(a, "--probe-every") == 0) {
            ok = num(val, 0.5, 60, &r.probe_every);
        } else if (strcmp(a, "--look") == 0) {
            ok = look_from(val, &r.look);
        } else if (strcmp(a, "--slow-rate") == 0) {
            ok = num(val, 10, 1e9, &v);
            r.slow_rate = (int)v;
        } else if (strcmp(a, "--size") == 0) {
            ok = sscanf(val, "%dx%d", &r.w, &r.h) == 2 && r.w >= 1 &&
                 r.w <= SIZE_MAX_CELLS && r.h >= 1 && r.h <= SIZE_MAX_CELLS;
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
    int all = r.n + r.np;
    signal(SIGPIPE, SIG_IGN);
    struct rlimit rl;
    if (getrlimit(RLIMIT_NOFILE, &rl) == 0 && rl.rlim_cur < rl.rlim_max) {
        rl.rlim_cur = rl.rlim_max;
        setrlimit(RLIMIT_NOFILE, &rl);
    }
    if (getrlimit(RLIMIT_NOFILE, &rl) == 0 && rl.rlim_cur < (rlim_t)all + 16) {
        fprintf(stderr, "w3d-loadgen: %d clients need more descriptors than "
                        "the limit of %llu\n",
                all, (unsigned long long)rl.rlim_cur);
        return 1;
    }
    bool pinned = do_pin && pin(0, 0);
    r.server_cpu = -1;
    bool started = r.pid == 0;
    /* A server of several threads gets every CPU, the load generator's
     * too: on a small machine they compete (docs/benchmarks.md). */
    bool pin_server = do_pin && r.threads == 1;
    if (started && (r.port = server_start(&r, server, map, pin_server)) < 0) {
        server_stop(&r);
        return 1;
    }
    if (started ? pinned && pin_server : pin_server && pin(r.pid, 1))
        r.server_cpu = 1;
    r.rss0_kib = proc_rss_kib(r.pid);

    r.c = calloc((size_t)all, sizeof *r.c);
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
           !pinned               ? "not pinned"
           : r.server_cpu >= 0 ? "on CPU 0, server on CPU 1"
                               : "on CPU 0, server not pinned");
    int counts[NKIND] = {0};
    r.t_connect0 = bench_now();
    int status = 0;
    for (int i = 0; i < all; i++) {
        struct client *c = &r.c[i];
        c->id = i;
        c->kind = i < r.n ? kind_of(r.mix, counts, i) : PROBE;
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
            fputs(csv_header, csv);
    }
    int wrong = report(&r, csv, label);
    if (csv)
        fclose(csv);
    if (r.got_first < all) {
        fprintf(stderr, "w3d-loadgen: only %d of %d clients got a frame\n",
                r.got_first, all);
        status = 1;
    }
    if (wrong > 0) {
        fprintf(stderr, "w3d-loadgen: %d clients got frames in another look "
                        "than %s\n", wrong, look_names[r.look]);
        status = 1;
    }
    if (r.np > 0 && r.screen.n == 0) {
        fprintf(stderr, "w3d-loadgen: no probe saw a tap on its screen\n");
        status = 1;
    }
    for (int i = 0; i < all; i++)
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
    free(r.screen.v);
    free(r.lag.v);
    free(r.c);
    ev_loop_destroy(r.loop);
    return status;
}

/*
 * tclient.c - a scripted telnet client and a server runner for the
 * integration tests (see tclient.h).
 *
 * The telnet side here is deliberately separate from server/telnet.c: it is
 * the other end of the wire, written from the RFCs' point of view of a
 * client, so a mistake in the server's parser shows up as a failed test
 * instead of being mirrored.
 */
#define _GNU_SOURCE /* pipe2, dprintf */
#include "tclient.h"

#include <arpa/inet.h>
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <libssh/libssh.h>

#include "w3d/render.h"

enum {
    IAC = 255, DONT = 254, DO = 253, WONT = 252, WILL = 251, SB = 250,
    SE = 240,
    OPT_ECHO = 1, OPT_SGA = 3, OPT_TTYPE = 24, OPT_NAWS = 31,
    TTYPE_IS = 0, TTYPE_SEND = 1,
    QUIET_MS = 30 /* a pump ends after this long without data */
};

int64_t tclient_now_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (int64_t)ts.tv_sec * 1000 + ts.tv_nsec / 1000000;
}

/* --- the server process ------------------------------------------------------ */

void tserver_read_log(struct tserver *s)
{
    while (!s->log_unread) {
        if (s->log_len + 4096 >= TSERVER_LOG_MAX)
            return;
        ssize_t n = read(s->log_fd, s->log + s->log_len, 4096);
        if (n <= 0)
            return;
        s->log_len += (size_t)n;
        s->log[s->log_len] = 0;
    }
}

int tserver_count_log(const struct tserver *s, const char *needle,
                      size_t from)
{
    int n = 0;
    if (from > s->log_len)
        return 0;
    for (const char *p = s->log + from; (p = strstr(p, needle)); p++)
        n++;
    return n;
}

bool tserver_wait_log(struct tserver *s, const char *needle, size_t from,
                      int timeout_ms)
{
    int64_t end = tclient_now_ms() + timeout_ms;
    for (;;) {
        tserver_read_log(s);
        if (from <= s->log_len && strstr(s->log + from, needle))
            return true;
        int64_t left = end - tclient_now_ms();
        if (left <= 0)
            return false;
        struct pollfd p = {s->log_fd, POLLIN, 0};
        poll(&p, 1, (int)(left < 50 ? left : 50));
    }
}

int tserver_start(struct tserver *s, const char *const *extra)
{
    return tserver_start_opts(s, extra, NULL);
}

int tserver_start_opts(struct tserver *s, const char *const *extra,
                       const struct tserver_opts *o)
{
    static const struct tserver_opts none;
    if (!o)
        o = &none;
    memset(s, 0, sizeof *s);
    s->log = calloc(TSERVER_LOG_MAX + 1, 1);
    int p[2];
    if (!s->log || pipe2(p, O_CLOEXEC) < 0)
        return -1;
    const char *dir = getenv("W3D_BUILD");
    char path[512];
    snprintf(path, sizeof path, "%s/w3d-server", dir ? dir : "build");
    const char *argv[96];
    int n = 0;
    for (int i = 0; o->wrapper && o->wrapper[i] && n < 32; i++)
        argv[n++] = o->wrapper[i];
    /* No SSH unless a test asks (--ssh-port, --host-key in extra): no
     * host key is ever written to the working directory. */
    const char *base[] = {path, "--bind", "127.0.0.1", "--port", "0",
                          "--ssh-port", "0", "--seed", "1", "--log-level",
                          "debug"};
    for (size_t i = 0; i < sizeof base / sizeof base[0]; i++)
        argv[n++] = base[i];
    for (int i = 0; extra && extra[i] && n < 95; i++)
        argv[n++] = extra[i];
    argv[n] = NULL;
    s->pid = fork();
    if (s->pid < 0)
        return -1;
    if (s->pid == 0) {
        /* A test that dies (a failed assertion ends its process) takes its
         * server with it rather than leave it running. */
        prctl(PR_SET_PDEATHSIG, SIGKILL);
        dup2(p[1], STDERR_FILENO);
        int null = open("/dev/null", O_RDWR);
        dup2(null, STDIN_FILENO);
        dup2(null, STDOUT_FILENO);
        if (null > STDERR_FILENO)
            close(null);
        if (o->nofile > 0) {
            struct rlimit rl = {(rlim_t)o->nofile, (rlim_t)o->nofile};
            if (setrlimit(RLIMIT_NOFILE, &rl) < 0)
                dprintf(p[1], "setrlimit: %s\n", strerror(errno));
        }
        if (o->wrapper && o->wrapper[0])
            execvp(argv[0], (char *const *)argv);
        else
            execv(path, (char *const *)argv);
        dprintf(p[1], "exec %s: %s\n", argv[0], strerror(errno));
        _exit(127);
    }
    close(p[1]);
    s->log_fd = p[0];
    fcntl(s->log_fd, F_SETFL, O_NONBLOCK);
    if (!tserver_wait_log(s, "listening on", 0,
                          o->start_timeout_ms > 0 ? o->start_timeout_ms
                                                  : 5000))
        return -1;
    const char *at = strstr(s->log, "listening on");
    const char *port = at ? strstr(at, " port ") : NULL;
    s->port = port ? atoi(port + 6) : 0;
    s->log_unread = o->log_unread;
    return s->port > 0 ? 0 : -1;
}

int tclient_free_port(void)
{
    int fd = socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    struct sockaddr_in sa = {.sin_family = AF_INET,
                             .sin_addr.s_addr = htonl(INADDR_LOOPBACK)};
    socklen_t len = sizeof sa;
    int port = 0;
    if (fd >= 0 && bind(fd, (struct sockaddr *)&sa, sizeof sa) == 0 &&
        getsockname(fd, (struct sockaddr *)&sa, &len) == 0)
        port = ntohs(sa.sin_port);
    if (fd >= 0)
        close(fd);
    return port;
}

int tserver_start_ssh(struct tserver *s, const char *const *extra,
                      const char *key_path, const struct tserver_opts *o)
{
    enum { TRIES = 5 };
    for (int t = 0; t < TRIES; t++) {
        int port = tclient_free_port();
        char ps[16], want[64];
        snprintf(ps, sizeof ps, "%d", port);
        snprintf(want, sizeof want, "port %d for ssh", port);
        const char *argv[96];
        int n = 0;
        for (int i = 0; extra && extra[i] && n < 90; i++)
            argv[n++] = extra[i];
        argv[n++] = "--ssh-port";
        argv[n++] = ps;
        argv[n++] = "--host-key";
        argv[n++] = key_path;
        argv[n] = NULL;
        if (port > 0 && tserver_start_opts(s, argv, o) == 0 &&
            tserver_wait_log(s, want, 0, 5000)) {
            s->ssh_port = port;
            return 0;
        }
        if (s->pid > 0) /* the port was taken meanwhile: try another */
            tserver_stop(s, SIGKILL, 1000);
        else
            free(s->log);
    }
    return -1;
}

int tserver_tmpdir(char *dir, size_t n)
{
    snprintf(dir, n, "/tmp/w3d-ssh-XXXXXX");
    return mkdtemp(dir) ? 0 : -1;
}

void tserver_rmdir(const char *dir)
{
    DIR *d = opendir(dir);
    struct dirent *e;
    while (d && (e = readdir(d))) {
        char path[512];
        if (e->d_name[0] == '.')
            continue;
        snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
        unlink(path);
    }
    if (d)
        closedir(d);
    rmdir(dir);
}

int tserver_fds(const struct tserver *s)
{
    char path[64];
    snprintf(path, sizeof path, "/proc/%d/fd", (int)s->pid);
    DIR *d = opendir(path);
    if (!d)
        return -1;
    int n = 0;
    struct dirent *e;
    while ((e = readdir(d)))
        n += e->d_name[0] != '.';
    closedir(d);
    return n;
}

long tserver_rss_kib(const struct tserver *s)
{
    char path[64], line[256];
    snprintf(path, sizeof path, "/proc/%d/status", (int)s->pid);
    FILE *f = fopen(path, "r");
    long kib = -1;
    while (f && fgets(line, sizeof line, f))
        if (sscanf(line, "VmRSS: %ld", &kib) == 1)
            break;
    if (f)
        fclose(f);
    return kib;
}

int tserver_stop(struct tserver *s, int sig, int timeout_ms)
{
    if (s->pid <= 0)
        return -1;
    if (sig)
        kill(s->pid, sig);
    int64_t end = tclient_now_ms() + timeout_ms;
    int status, r = -1;
    for (;;) {
        tserver_read_log(s);
        pid_t w = waitpid(s->pid, &status, WNOHANG);
        if (w == s->pid) {
            r = WIFEXITED(status) ? WEXITSTATUS(status)
                                  : 128 + WTERMSIG(status);
            break;
        }
        if (tclient_now_ms() > end) {
            kill(s->pid, SIGKILL);
            waitpid(s->pid, &status, 0);
            break;
        }
        usleep(10000);
    }
    tserver_read_log(s);
    if (r != 0 && s->log_len) /* show the server's side of a failure */
        fprintf(stderr, "--- server log (exit %d) ---\n%s--- end ---\n", r,
                s->log);
    close(s->log_fd);
    free(s->log);
    s->log = NULL;
    s->pid = 0;
    return r;
}

/* --- the client ---------------------------------------------------------------- */

int tclient_connect(struct tclient *c, int port, enum tclient_mode mode,
                    int w, int h, int rcvbuf)
{
    memset(c, 0, sizeof *c);
    c->mode = mode;
    c->w = w;
    c->h = h;
    c->fd = socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (c->fd < 0)
        return -1;
    if (rcvbuf > 0)
        setsockopt(c->fd, SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof rcvbuf);
    struct sockaddr_in sa = {.sin_family = AF_INET,
                             .sin_port = htons((uint16_t)port)};
    sa.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (connect(c->fd, (struct sockaddr *)&sa, sizeof sa) < 0) {
        close(c->fd);
        return -1;
    }
    int one = 1;
    setsockopt(c->fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    c->vt = vt_new(w, h);
    return c->vt ? 0 : -1;
}

/* --- the SSH client (libssh's client side) ------------------------------------ */

void *tclient_ssh_session(int port, const char *user, bool auth)
{
    ssh_session s = ssh_new();
    if (!s)
        return NULL;
    unsigned int p = (unsigned int)port;
    long timeout = 5; /* seconds, for every blocking step */
    int no = 0;
    ssh_options_set(s, SSH_OPTIONS_HOST, "127.0.0.1");
    ssh_options_set(s, SSH_OPTIONS_PORT, &p);
    ssh_options_set(s, SSH_OPTIONS_USER, user ? user : "tester");
    ssh_options_set(s, SSH_OPTIONS_TIMEOUT, &timeout);
    ssh_options_set(s, SSH_OPTIONS_PROCESS_CONFIG, &no); /* no ~/.ssh */
    if (ssh_connect(s) != SSH_OK ||
        (auth && ssh_userauth_none(s, NULL) != SSH_AUTH_SUCCESS)) {
        ssh_disconnect(s);
        ssh_free(s);
        return NULL;
    }
    return s;
}

void tclient_ssh_free(void *session)
{
    if (!session)
        return;
    ssh_disconnect(session);
    ssh_free(session);
}

int tclient_connect_ssh(struct tclient *c, int port, int w, int h,
                        const struct tclient_ssh_opts *o)
{
    static const struct tclient_ssh_opts none;
    if (!o)
        o = &none;
    memset(c, 0, sizeof *c);
    c->fd = -1;
    c->mode = TCLIENT_SSH;
    c->w = w;
    c->h = h;
    ssh_session s = tclient_ssh_session(port, o->user, true);
    if (!s)
        return -1;
    c->ssh = s;
    ssh_channel ch = ssh_channel_new(s);
    c->channel = ch;
    if (!ch || ssh_channel_open_session(ch) != SSH_OK)
        goto fail;
    if (!o->no_pty && ssh_channel_request_pty_size(ch, o->term ? o->term
                                                          : "xterm",
                                                   w, h) != SSH_OK)
        goto fail;
    for (int i = 0; o->env && o->env[i]; i++) {
        char name[64];
        const char *eq = strchr(o->env[i], '=');
        if (!eq || (size_t)(eq - o->env[i]) >= sizeof name)
            continue;
        memcpy(name, o->env[i], (size_t)(eq - o->env[i]));
        name[eq - o->env[i]] = 0;
        ssh_channel_request_env(ch, name, eq + 1); /* refused: fine */
    }
    if ((o->exec ? ssh_channel_request_exec(ch, o->exec)
                 : ssh_channel_request_shell(ch)) != SSH_OK)
        goto fail;
    c->vt = vt_new(w, h);
    if (c->vt)
        return 0;
fail:
    tclient_close(c);
    return -1;
}

/* The SSH side of tclient_pump(). */
static void process(struct tclient *c, const unsigned char *in, size_t n);

static long ssh_pump(struct tclient *c, int timeout_ms)
{
    ssh_channel ch = c->channel;
    long total = 0;
    int64_t end = tclient_now_ms() + timeout_ms;
    for (;;) {
        int64_t left = end - tclient_now_ms();
        int wait = total > 0 ? QUIET_MS : (int)(left > 0 ? left : 0);
        if (total > 0 && left < wait)
            wait = left > 0 ? (int)left : 0;
        unsigned char buf[16384];
        int n = ssh_channel_read_timeout(ch, buf, sizeof buf, 0, wait);
        if (n == SSH_ERROR ||
            (n <= 0 && (ssh_channel_is_eof(ch) || ssh_channel_is_closed(ch) ||
                        !ssh_is_connected(c->ssh)))) {
            /* The server is done: close our side at once, as ssh does
             * (also when its close has come: it waits for ours). */
            if (ssh_is_connected(c->ssh))
                ssh_channel_close(ch);
            c->closed = true;
            return total > 0 ? total : -1;
        }
        if (n <= 0)
            return total;
        c->bytes += (uint64_t)n;
        total += n;
        process(c, buf, (size_t)n);
        if (tclient_now_ms() >= end)
            return total;
    }
}

int tclient_send(struct tclient *c, const void *p, size_t n)
{
    const unsigned char *b = p;
    if (c->mode == TCLIENT_SSH) {
        while (n > 0) {
            int k = ssh_channel_write(c->channel, b, (uint32_t)n);
            if (k <= 0)
                return -1;
            b += k;
            n -= (size_t)k;
        }
        return 0;
    }
    while (n > 0) {
        ssize_t k = send(c->fd, b, n, MSG_NOSIGNAL);
        if (k < 0 && errno == EINTR)
            continue;
        if (k <= 0)
            return -1;
        b += k;
        n -= (size_t)k;
    }
    return 0;
}

int tclient_send_str(struct tclient *c, const char *s)
{
    return tclient_send(c, s, strlen(s));
}

size_t tclient_naws_bytes(unsigned w, unsigned h,
                          unsigned char m[TCLIENT_NAWS_MAX])
{
    size_t n = 0;
    m[n++] = IAC;
    m[n++] = SB;
    m[n++] = OPT_NAWS;
    const unsigned char v[4] = {(unsigned char)(w >> 8), (unsigned char)w,
                                (unsigned char)(h >> 8), (unsigned char)h};
    for (int k = 0; k < 4; k++) {
        m[n++] = v[k];
        if (v[k] == IAC)
            m[n++] = IAC;
    }
    m[n++] = IAC;
    m[n++] = SE;
    return n;
}

static int send_naws(struct tclient *c)
{
    unsigned char m[TCLIENT_NAWS_MAX];
    return tclient_send(c, m,
                        tclient_naws_bytes((unsigned)c->w, (unsigned)c->h, m));
}

int tclient_resize(struct tclient *c, int w, int h)
{
    c->w = w;
    c->h = h;
    if (vt_resize(c->vt, w, h) < 0)
        return -1;
    if (c->mode == TCLIENT_SSH)
        return ssh_channel_change_pty_size(c->channel, w, h) == SSH_OK ? 0
                                                                       : -1;
    return c->mode == TCLIENT_TELNET ? send_naws(c) : 0;
}

static void reply3(struct tclient *c, unsigned char verb, unsigned char opt)
{
    unsigned char m[3] = {IAC, verb, opt};
    tclient_send(c, m, 3);
}

/* What a Linux telnet answers (each option once: no loops). */
static void negotiate(struct tclient *c, unsigned char verb, unsigned char opt)
{
    if (verb == WILL && !c->answered[1][opt]) {
        c->answered[1][opt] = true;
        reply3(c, opt == OPT_ECHO || opt == OPT_SGA ? DO : DONT, opt);
    } else if (verb == DO && !c->answered[0][opt]) {
        c->answered[0][opt] = true;
        if (opt == OPT_NAWS) {
            reply3(c, WILL, opt);
            send_naws(c);
        } else if (opt == OPT_TTYPE) {
            reply3(c, WILL, opt);
        } else {
            reply3(c, WONT, opt);
        }
    }
}

static void subnegotiation(struct tclient *c)
{
    if (c->sb_len < 2 || c->sb[0] != OPT_TTYPE || c->sb[1] != TTYPE_SEND)
        return;
    /* the n-th SEND gets ttypes[n], the last again once they run out */
    const char *name = "XTERM";
    if (c->ttypes && c->ttypes[0]) {
        int n = 0;
        while (c->ttypes[n])
            n++;
        name = c->ttypes[c->next_ttype < n ? c->next_ttype : n - 1];
        c->next_ttype++;
    }
    unsigned char m[96];
    size_t len = strlen(name), k = 0;
    if (len > sizeof m - 6)
        len = sizeof m - 6;
    m[k++] = IAC;
    m[k++] = SB;
    m[k++] = OPT_TTYPE;
    m[k++] = TTYPE_IS;
    memcpy(m + k, name, len);
    k += len;
    m[k++] = IAC;
    m[k++] = SE;
    tclient_send(c, m, k);
}

/* Count frames: every "ESC [ ? 2 0 2 6 h" in the data stream. */
static void count_frames(struct tclient *c, const unsigned char *p, size_t n)
{
    static const char pat[] = "\033[?2026h";
    for (size_t i = 0; i < n; i++) {
        if (p[i] == (unsigned char)pat[c->match])
            c->match++;
        else
            c->match = p[i] == (unsigned char)pat[0];
        if (c->match == sizeof pat - 1) {
            c->frames++;
            c->match = 0;
        }
    }
}

/* Feed data[0..*d) to the screen and empty it. */
static void flush_data(struct tclient *c, unsigned char *data, size_t *d)
{
    count_frames(c, data, *d);
    vt_feed(c->vt, data, *d);
    *d = 0;
}

/* One byte for the screen; with answer_cpr, a CSI 6 n is answered with the
 * cursor's position at that byte, as a terminal emulator does. */
static void data_byte(struct tclient *c, unsigned char b, unsigned char *data,
                      size_t *d, size_t cap)
{
    static const char dsr[] = "\033[6n";
    data[(*d)++] = b;
    c->data_bytes++;
    c->high_bytes += b >= 0x80;
    if (c->capture && c->capture_len < c->capture_cap)
        c->capture[c->capture_len++] = b;
    if (b == (unsigned char)dsr[c->dsr_match])
        c->dsr_match++;
    else
        c->dsr_match = b == (unsigned char)dsr[0];
    if (c->dsr_match == sizeof dsr - 1) {
        c->dsr_match = 0;
        if (c->answer_cpr) {
            flush_data(c, data, d);
            int x, y;
            vt_cursor(c->vt, &x, &y);
            char r[32];
            int n = snprintf(r, sizeof r, "\033[%d;%dR", y + 1, x + 1);
            tclient_send(c, r, (size_t)n);
            c->cpr_answers++;
        }
    }
    if (*d == cap)
        flush_data(c, data, d);
}

/* Strip telnet commands out of what the server sent, feed the rest to the
 * screen. */
static void process(struct tclient *c, const unsigned char *in, size_t n)
{
    unsigned char data[8192];
    size_t d = 0;
    enum { DATA, CMD, VERB, SBDATA, SBIAC };
    for (size_t i = 0; i < n; i++) {
        unsigned char b = in[i];
        if (c->mode != TCLIENT_TELNET) {
            data_byte(c, b, data, &d, sizeof data);
        } else {
            switch (c->tstate) {
            case DATA:
                if (b == IAC)
                    c->tstate = CMD;
                else
                    data_byte(c, b, data, &d, sizeof data);
                break;
            case CMD:
                if (b == IAC) {
                    data_byte(c, b, data, &d, sizeof data);
                    c->tstate = DATA;
                } else if (b >= WILL && b <= DONT) {
                    c->verb = b;
                    c->tstate = VERB;
                } else if (b == SB) {
                    c->sb_len = 0;
                    c->tstate = SBDATA;
                } else {
                    c->tstate = DATA;
                }
                break;
            case VERB:
                negotiate(c, c->verb, b);
                c->tstate = DATA;
                break;
            case SBDATA:
                if (b == IAC)
                    c->tstate = SBIAC;
                else if (c->sb_len < sizeof c->sb)
                    c->sb[c->sb_len++] = b;
                break;
            case SBIAC:
                if (b == SE) {
                    subnegotiation(c);
                    c->tstate = DATA;
                } else {
                    if (c->sb_len < sizeof c->sb)
                        c->sb[c->sb_len++] = b;
                    c->tstate = SBDATA;
                }
                break;
            }
        }
    }
    flush_data(c, data, &d);
    if (c->manual_name || !tclient_screen_has(c, "Name: "))
        return;
    if (!c->named) {
        c->named = true;
        if (c->name)
            tclient_send_str(c, c->name);
        tclient_send_str(c, "\r");
    } else if (!c->renamed && tclient_screen_has(c, "taken by another")) {
        /* The name offered (an SSH user name, as several clients of one
         * user have) is in use: clear it, Enter takes a generated one. */
        c->renamed = true;
        tclient_send_str(c, "\x15\r");
    }
}

long tclient_pump_for(struct tclient *c, int ms)
{
    long total = 0;
    int64_t end = tclient_now_ms() + ms;
    for (int64_t left = ms; left > 0; left = end - tclient_now_ms()) {
        long n = tclient_pump(c, (int)left);
        if (n < 0)
            return total > 0 ? total : -1;
        total += n;
    }
    return total;
}

long tclient_pump(struct tclient *c, int timeout_ms)
{
    if (c->closed)
        return -1;
    if (c->mode == TCLIENT_SSH)
        return ssh_pump(c, timeout_ms);
    long total = 0;
    int64_t end = tclient_now_ms() + timeout_ms;
    for (;;) {
        int64_t left = end - tclient_now_ms();
        int wait = total > 0 ? QUIET_MS : (int)(left > 0 ? left : 0);
        if (total > 0 && left < wait)
            wait = left > 0 ? (int)left : 0;
        struct pollfd p = {c->fd, POLLIN, 0};
        if (poll(&p, 1, wait) <= 0)
            return total;
        unsigned char buf[16384];
        ssize_t n = recv(c->fd, buf, sizeof buf, 0);
        if (n < 0 && errno == EINTR)
            continue;
        if (n <= 0) {
            c->closed = true;
            return total > 0 ? total : -1;
        }
        c->bytes += (uint64_t)n;
        total += n;
        process(c, buf, (size_t)n);
        if (tclient_now_ms() >= end)
            return total;
    }
}

const char *tclient_row(const struct tclient *c, int y, char *buf, size_t n)
{
    vt_row_text(c->vt, y, buf, n);
    return buf;
}

bool tclient_row_has(const struct tclient *c, int y, const char *needle)
{
    char buf[1024];
    return strstr(tclient_row(c, y, buf, sizeof buf), needle) != NULL;
}

bool tclient_screen_has(const struct tclient *c, const char *needle)
{
    for (int y = 0; y < vt_height(c->vt); y++)
        if (tclient_row_has(c, y, needle))
            return true;
    return false;
}

bool tclient_wait_text(struct tclient *c, const char *needle, int timeout_ms)
{
    int64_t end = tclient_now_ms() + timeout_ms;
    while (!tclient_screen_has(c, needle)) {
        if (tclient_now_ms() >= end || tclient_pump(c, 50) < 0)
            return tclient_screen_has(c, needle);
    }
    return true;
}

bool tclient_wait_all(struct tclient *cs, int n, const char *needle,
                      int timeout_ms)
{
    int64_t end = tclient_now_ms() + timeout_ms;
    for (;;) {
        int done = 0;
        for (int i = 0; i < n; i++) {
            if (!cs[i].closed)
                tclient_pump(&cs[i], 10);
            done += tclient_screen_has(&cs[i], needle);
        }
        if (done == n)
            return true;
        if (tclient_now_ms() >= end)
            return false;
    }
}

bool tclient_wait_gone(struct tclient *c, const char *needle, int timeout_ms)
{
    int64_t end = tclient_now_ms() + timeout_ms;
    while (tclient_screen_has(c, needle)) {
        if (tclient_now_ms() >= end || tclient_pump(c, 50) < 0)
            return !tclient_screen_has(c, needle);
    }
    return true;
}

bool tclient_wait_closed(struct tclient *c, int timeout_ms)
{
    int64_t end = tclient_now_ms() + timeout_ms;
    while (!c->closed && tclient_now_ms() < end)
        tclient_pump(c, 50);
    return c->closed;
}

bool tclient_pose(const struct tclient *c, double *x, double *y,
                  double *heading)
{
    char buf[1024];
    tclient_row(c, 0, buf, sizeof buf);
    const char *p = strstr(buf, "X=");
    return p && sscanf(p, "X=%lf Y=%lf Heading=%lf", x, y, heading) == 3;
}

void tclient_close(struct tclient *c)
{
    if (c->channel)
        ssh_channel_free(c->channel); /* closes it, if still open */
    c->channel = NULL;
    tclient_ssh_free(c->ssh);
    c->ssh = NULL;
    if (c->fd >= 0)
        close(c->fd);
    c->fd = -1;
    vt_free(c->vt);
    c->vt = NULL;
}

int tclient_socket(int port, int rcvbuf)
{
    return tclient_socket_from(NULL, port, rcvbuf);
}

int tclient_socket_from(const char *src, int port, int rcvbuf)
{
    struct sockaddr_in sa = {.sin_family = AF_INET,
                             .sin_port = htons((uint16_t)port),
                             .sin_addr.s_addr = htonl(INADDR_LOOPBACK)};
    struct sockaddr_in from = {.sin_family = AF_INET};
    if (src && inet_pton(AF_INET, src, &from.sin_addr) != 1)
        return -1;
    int fd = socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (fd < 0)
        return -1;
    if (rcvbuf > 0)
        setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof rcvbuf);
    if ((src && bind(fd, (struct sockaddr *)&from, sizeof from) < 0) ||
        connect(fd, (struct sockaddr *)&sa, sizeof sa) < 0) {
        close(fd);
        return -1;
    }
    fcntl(fd, F_SETFL, O_NONBLOCK);
    return fd;
}

/*
 * LeakSanitizer, in a sanitizer build of a test program: Criterion 2.4.1's
 * runner leaks a few small blocks now and then (upstream issues #501 and
 * pull request #515), which would fail a test run that passed.  Only leaks
 * whose stack is inside libcriterion are ignored, and only in the test
 * programs: the server is a separate process that does not link this file,
 * so a leak of the server still makes its exit status non-zero.
 */
const char *__lsan_default_suppressions(void);
const char *__lsan_default_suppressions(void)
{
    return "leak:libcriterion.so\n";
}

/* ... and without a table of the suppressions used after every run. */
const char *__lsan_default_options(void);
const char *__lsan_default_options(void)
{
    return "print_suppressions=0";
}

int tclient_connect_from(struct tclient *c, const char *src, int port,
                         enum tclient_mode mode, int w, int h)
{
    memset(c, 0, sizeof *c);
    c->mode = mode;
    c->w = w;
    c->h = h;
    c->fd = tclient_socket_from(src, port, 0);
    if (c->fd < 0)
        return -1;
    fcntl(c->fd, F_SETFL, 0); /* blocking, as tclient_connect()'s */
    int one = 1;
    setsockopt(c->fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    c->vt = vt_new(w, h);
    return c->vt ? 0 : -1;
}

void tclient_minimap(const struct tclient *c, char *out)
{
    struct rect r;
    render_minimap_rect(c->w, c->h, HUD_MINIMAP_SMALL, &r);
    size_t n = 0;
    for (int y = r.y; y < r.y + r.h; y++) {
        char row[512];
        tclient_row(c, y, row, sizeof row);
        for (int x = r.x; x < r.x + r.w && row[x]; x++)
            out[n++] = row[x];
    }
    out[n] = 0;
}

int tclient_connect_as(struct tclient *c, int port, enum tclient_mode mode,
                       int w, int h, const char *const *ttypes,
                       bool answer_cpr)
{
    if (tclient_connect(c, port, mode, w, h, 0) < 0)
        return -1;
    c->ttypes = ttypes;
    c->answer_cpr = answer_cpr;
    return 0;
}

/*
 * tclient.h - integration-test helpers: run w3d-server as a child process
 * and talk to it over loopback like a real client, keeping the client's
 * screen in libvterm.
 *
 * The client's telnet side is written here independently of server/telnet.c
 * (a test must not trust the code it tests): it answers the way Linux
 * inetutils telnet does (DO ECHO, DO SGA, WILL NAWS + the size, WILL TTYPE +
 * "XTERM"), or, in raw mode, like netcat: no replies at all, every byte
 * straight to the terminal.  An SSH client (tclient_connect_ssh()) is
 * libssh's client side, a different code from the server side it talks
 * to: it logs in, asks for a PTY and a shell, and then reads and writes
 * the channel as the raw mode does the socket; every other call works
 * alike for all three.
 *
 * Every wait is bounded by a timeout in milliseconds.  Memory: the structs
 * are caller-owned; tclient_close()/tserver_stop() release what they hold.
 */
#ifndef W3D_TESTS_TCLIENT_H
#define W3D_TESTS_TCLIENT_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <sys/types.h>

#include "vt.h"

enum { TSERVER_LOG_MAX = 1 << 20 };

struct tserver {
    pid_t pid;
    int port;
    int ssh_port;             /* tserver_start_ssh(): the SSH port */
    int log_fd;               /* read end of the server's stderr */
    char *log;                /* everything it logged so far, NUL-ended */
    size_t log_len;
    bool log_unread;          /* never read again (tserver_opts) */
};

/*
 * Start $W3D_BUILD/w3d-server (build/ by default) on 127.0.0.1, a free port,
 * --seed 1 and --log-level debug, plus the NULL-terminated extra flags, and
 * wait for its "listening" line.  Returns 0 or -1.
 */
int tserver_start(struct tserver *s, const char *const *extra);

/* How tserver_start_opts() runs the server; zero means the default. */
struct tserver_opts {
    long nofile;                 /* RLIMIT_NOFILE (soft and hard) in the
                                  * child, set before exec; 0: inherited */
    const char *const *wrapper;  /* NULL-terminated command the server runs
                                  * under, e.g. {"valgrind", "-q", NULL};
                                  * the server's path and flags follow */
    int start_timeout_ms;        /* wait for "listening" (default 5000) */
    bool log_unread;             /* after the "listening" line, never read
                                  * the server's stderr again: the pipe
                                  * fills up as one nobody reads does, and
                                  * the tserver_*_log() calls see nothing
                                  * new */
};

/* tserver_start() with options; o may be NULL. */
int tserver_start_opts(struct tserver *s, const char *const *extra,
                       const struct tserver_opts *o);

/*
 * tserver_start_opts() with SSH on too: a free port of 127.0.0.1 (found by
 * binding port 0, so another program may take it before the server does:
 * then another is tried) in s->ssh_port, and the host key file key_path
 * (made by the server if missing).  Waits for the SSH "listening" line as
 * well.  Returns 0 or -1.
 */
int tserver_start_ssh(struct tserver *s, const char *const *extra,
                      const char *key_path, const struct tserver_opts *o);

/* A new empty directory for a test's host keys ("/tmp/w3d-ssh-XXXXXX",
 * into dir of at least 32 bytes); tserver_rmdir() removes it with the
 * files in it.  Returns 0 or -1. */
int tserver_tmpdir(char *dir, size_t n);
void tserver_rmdir(const char *dir);

/* Read what the server logged since last time (without waiting); nothing
 * with log_unread. */
void tserver_read_log(struct tserver *s);

/* How many times needle occurs in the log read so far, from offset from. */
int tserver_count_log(const struct tserver *s, const char *needle,
                      size_t from);

/* Wait until the log contains `needle` (after byte `from`); true if it
 * does within timeout_ms. */
bool tserver_wait_log(struct tserver *s, const char *needle, size_t from,
                      int timeout_ms);

/* Number of open descriptors of the server process (from /proc). */
int tserver_fds(const struct tserver *s);

/* Resident memory of the server process, KiB (from /proc). */
long tserver_rss_kib(const struct tserver *s);

/*
 * Send signal sig (0: none, just wait) and wait up to timeout_ms for the
 * process to exit.  Returns its exit status (0..255), 128+signal if it was
 * killed by a signal, or -1 if it was still running (it is then killed).
 * Frees the log.
 */
int tserver_stop(struct tserver *s, int sig, int timeout_ms);

enum tclient_mode {
    TCLIENT_TELNET, /* negotiates like Linux inetutils telnet */
    TCLIENT_RAW,    /* netcat: no telnet at all */
    TCLIENT_SSH     /* an SSH client on a PTY (tclient_connect_ssh) */
};

struct tclient {
    int fd;
    enum tclient_mode mode;
    struct vt *vt;
    int w, h;
    bool closed;              /* the server closed the connection */
    uint64_t bytes;           /* bytes received, telnet commands included */
    uint64_t frames;          /* synchronized-output frames seen (?2026h) */
    /* telnet parsing of the server's output */
    int tstate;
    unsigned char verb;
    unsigned char sb[64];
    size_t sb_len;
    bool answered[2][256];    /* per option: answered DO [0] / WILL [1] */
    size_t match;             /* progress through the ?2026h pattern */
    void *ssh, *channel;      /* TCLIENT_SSH: libssh's session, channel */
    /* The name prompt ("Name: ") is answered as a player would, once: with
     * `name` and Enter (NULL: Enter alone, a made-up name), unless
     * manual_name is set (the test types it itself); a name refused as
     * taken is cleared once, and Enter takes a made-up one. */
    const char *name;
    bool manual_name, named, renamed;
    /* tclient_connect_as(): the terminal's answers */
    const char *const *ttypes;
    int next_ttype;
    bool answer_cpr;
    size_t dsr_match;         /* progress through CSI 6 n */
    int cpr_answers;          /* position reports sent */
    uint64_t data_bytes;      /* bytes for the screen (telnet removed) */
    uint64_t high_bytes;      /* of them, bytes 0x80..0xff */
    /* With capture set (caller-owned, capture_cap bytes), the bytes for
     * the screen (telnet removed) are also kept there as they come, in
     * order, until it is full (capture_len stops growing). */
    unsigned char *capture;
    size_t capture_len, capture_cap;
};

/*
 * Connect to 127.0.0.1:port with a w x h screen.  rcvbuf > 0 sets
 * SO_RCVBUF first (for slow-reader tests).  Returns 0 or -1.
 */
int tclient_connect(struct tclient *c, int port, enum tclient_mode mode,
                    int w, int h, int rcvbuf);

/* How tclient_connect_ssh() logs in; zero or NULL means the default. */
struct tclient_ssh_opts {
    const char *user;             /* "tester" */
    const char *term;             /* the PTY's terminal type: "xterm" */
    const char *const *env;       /* NULL-terminated "NAME=VALUE"s, sent
                                   * with env requests before the shell */
    bool no_pty;                  /* ask for a shell without a PTY */
    const char *exec;             /* ask to run this instead of a shell */
};

/*
 * Connect to the SSH port `port` of 127.0.0.1 with a w x h screen: key
 * exchange (the host key is not checked), authentication with `none`, a
 * session channel, a PTY of w x h, the env requests, a shell.  o may be
 * NULL.  Returns 0, or -1 if any step failed.
 */
int tclient_connect_ssh(struct tclient *c, int port, int w, int h,
                        const struct tclient_ssh_opts *o);

/*
 * For hostile tests: a libssh client session to 127.0.0.1:port as `user`,
 * through the key exchange, and authenticated with `none` if auth.
 * Returns the session (an ssh_session), or NULL.  Free it with
 * tclient_ssh_free(), which disconnects.
 */
void *tclient_ssh_session(int port, const char *user, bool auth);
void tclient_ssh_free(void *session);

/* Send bytes as they are.  Returns 0 or -1. */
int tclient_send(struct tclient *c, const void *p, size_t n);
int tclient_send_str(struct tclient *c, const char *s);

/* Tell the server a new window size (NAWS, or SSH's window-change) and
 * resize the screen. */
int tclient_resize(struct tclient *c, int w, int h);

/* Pump all n clients in turn until every one's screen shows needle
 * (clients answer the server only when pumped: a client that is not read
 * never joins).  True if they all do within timeout_ms. */
bool tclient_wait_all(struct tclient *cs, int n, const char *needle,
                      int timeout_ms);

/* Read and process whatever arrives within timeout_ms (returns as soon as
 * the socket has been quiet after some data, or on close).  Returns the
 * bytes read, or -1 once closed. */
long tclient_pump(struct tclient *c, int timeout_ms);

/* Read and process everything that arrives over the whole of ms (however
 * quiet it goes in between).  Returns the bytes read, or -1 once closed. */
long tclient_pump_for(struct tclient *c, int ms);

/* Pump until the screen shows `needle` somewhere; true if it did. */
bool tclient_wait_text(struct tclient *c, const char *needle, int timeout_ms);

/* Pump until the screen no longer shows `needle`. */
bool tclient_wait_gone(struct tclient *c, const char *needle, int timeout_ms);

/* Pump until the connection is closed by the server. */
bool tclient_wait_closed(struct tclient *c, int timeout_ms);

/* True if row y / any row of the screen contains needle. */
bool tclient_row_has(const struct tclient *c, int y, const char *needle);
bool tclient_screen_has(const struct tclient *c, const char *needle);

/* Row y of the screen as text into buf (at least w + 1 bytes). */
const char *tclient_row(const struct tclient *c, int y, char *buf, size_t n);

/* Parse "X=.. Y=.. Heading=.." from the stats line; false if absent. */
bool tclient_pose(const struct tclient *c, double *x, double *y,
                  double *heading);

void tclient_close(struct tclient *c);

/* IAC SB NAWS w h IAC SE into m, doubling any 0xFF byte of the size (the
 * two 16-bit values); returns its length. */
enum { TCLIENT_NAWS_MAX = 13 };
size_t tclient_naws_bytes(unsigned w, unsigned h,
                          unsigned char m[TCLIENT_NAWS_MAX]);

/*
 * A bare TCP socket connected to 127.0.0.1:port, non-blocking, for hostile
 * clients that need no screen.  rcvbuf > 0 sets SO_RCVBUF first.  Returns
 * the descriptor, or -1.
 */
int tclient_socket(int port, int rcvbuf);

/* The same from source address src (dotted quad, another address of
 * 127.0.0.0/8 such as 127.0.0.2; NULL: the kernel's choice). */
int tclient_socket_from(const char *src, int port, int rcvbuf);

/* tclient_connect() from source address src (dotted quad of 127.0.0.0/8,
 * as tclient_socket_from() takes it), without SO_RCVBUF.  Returns 0 or -1
 * (errno says why). */
int tclient_connect_from(struct tclient *c, const char *src, int port,
                         enum tclient_mode mode, int w, int h);

/* A TCP port of 127.0.0.1 free right now (found by binding port 0: some
 * other program may take it before the caller does), or 0. */
int tclient_free_port(void);

/* Milliseconds on a monotonic clock. */
int64_t tclient_now_ms(void);

/* The characters of c's screen inside the small minimap's box (box
 * included, row after row) into out (room for w * h + 1). */
void tclient_minimap(const struct tclient *c, char *out);

/*
 * tclient_connect() for a terminal that tells more about itself: its TTYPE
 * answers are `ttypes` (NULL-terminated, borrowed: a real
 * "XTERM-256COLOR", or a MUD client's cycle of names; NULL: "XTERM"), and
 * with answer_cpr it answers the cursor position requests (CSI 6 n) of
 * the server's UTF-8 probe with the position its screen has at that byte,
 * as a real terminal emulator does (also in TCLIENT_RAW mode: a terminal
 * running netcat answers them).  Returns 0 or -1.
 */
int tclient_connect_as(struct tclient *c, int port, enum tclient_mode mode,
                       int w, int h, const char *const *ttypes,
                       bool answer_cpr);

#endif

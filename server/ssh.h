/*
 * ssh.h - the SSH way in: `ssh -p 2222 HOST` plays the same game as
 * `telnet HOST 2323`.  libssh (Debian libssh-dev, 0.10) speaks the
 * protocol; this module holds the host key, and turns one connection's
 * protocol, from the socket server.c accepted to a shell on a PTY, into
 * what a telnet connection gives the server: bytes the player typed, a
 * window size, a terminal type and environment, and a way to send bytes.
 *
 * A public game, no accounts: any user name gets in without a password or
 * key (the `none` method; keyboard-interactive, password and publickey
 * are let in too, unchecked, for clients that try those first), and the
 * user name is the player's default name (sshd_name()).  Only an
 * interactive shell on a PTY is served: exec, subsystems (sftp), port
 * forwarding, agent and X11 forwarding are refused, and a shell without a
 * PTY is reported (SSHD_EV_NO_PTY) so that the caller can say "use ssh
 * -t" and close.
 *
 * Never blocks.  The socket is non-blocking and libssh runs with
 * ssh_set_blocking(0): sshd_conn_pump() does what the socket allows now
 * (a step of the key exchange, authentication, channel requests, data,
 * flushing libssh's output) and returns at once.  Call it when the socket
 * is readable, or writable while sshd_conn_busy().  Nothing here frees a
 * connection, or calls the caller back, from anywhere but the data
 * callback; what happened is collected as events (sshd_conn_events()),
 * and the caller acts on them after the call returns.
 *
 * Memory: sshd_host_open() and sshd_conn_new() allocate; the matching
 * _free() releases everything, the socket included.
 */
#ifndef W3D_SSH_H
#define W3D_SSH_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

enum {
    SSHD_NAME_MIN = 2,       /* a usable player name: 2 to 16 of */
    SSHD_NAME_MAX = 16,      /* A-Z a-z 0-9 _ . - (as typed names) */
    SSHD_USER_MAX = 64,      /* bytes of the SSH user name kept (logs) */
    SSHD_TERM_MAX = 40,      /* terminal type, as telnet's TTYPE */
    SSHD_ENV_MAX = 64,       /* bytes of an environment value kept */
    SSHD_DATA_MAX = 4096,    /* bytes the data callback gets at a time */
    SSHD_EARLY_MAX = 512,    /* bytes typed before sshd_conn_play() kept */
    SSHD_WHY_MAX = 96,       /* bytes of the reason a connection ended */
    SSHD_FINGERPRINT_MAX = 128,
    SSHD_REFUSAL_MAX = 320   /* bytes sshd_refusal() writes at most */
};

/* The host key, and libssh's bind holding it: one per server. */
struct sshd_host;

/*
 * Load the private host key from `path`, or, if there is no such file,
 * make an Ed25519 key and write it there (mode 0600, never over an
 * existing file).  Returns the host, or NULL with a message in err
 * ("PATH: why": not a regular file, unreadable, not a private key libssh
 * reads, ...); the server exits 2 then.
 */
struct sshd_host *sshd_host_open(const char *path, char *err, size_t errlen);

/* The key's SHA-256 fingerprint as OpenSSH shows it ("SHA256:..."), its
 * type ("ssh-ed25519"), and whether sshd_host_open() just made it. */
const char *sshd_host_fingerprint(const struct sshd_host *h);
const char *sshd_host_type(const struct sshd_host *h);
bool sshd_host_generated(const struct sshd_host *h);

/* Warn-worthy: the key file can be read by others than its owner. */
bool sshd_host_too_open(const struct sshd_host *h);

void sshd_host_free(struct sshd_host *h);

/* What the player typed: n (1..SSHD_DATA_MAX) bytes, called only from
 * inside sshd_conn_pump(), sshd_conn_write(), sshd_conn_end() and
 * sshd_conn_play().  It must not free the connection. */
typedef void sshd_data_fn(void *ctx, const unsigned char *p, size_t n);

/* One SSH connection. */
struct sshd_conn;

/*
 * Take over accepted socket fd (non-blocking) for host h and start the
 * key exchange.  What the player types once the game has started goes to
 * data(ctx, ...).  Returns the connection, or NULL when memory ran out;
 * either way the socket is no longer the caller's (on NULL it is closed).
 */
struct sshd_conn *sshd_conn_new(struct sshd_host *h, int fd,
                                sshd_data_fn *data, void *ctx);

/* Do what the socket allows now; afterwards look at sshd_conn_events(). */
void sshd_conn_pump(struct sshd_conn *c);

/* Events, returned (and cleared) by sshd_conn_events(). */
enum {
    SSHD_EV_SHELL = 1u << 0,   /* a shell on a PTY started: a player now;
                                * term, size and env are known */
    SSHD_EV_NO_PTY = 1u << 1,  /* a shell without a PTY: say so, close */
    SSHD_EV_RESIZE = 1u << 2,  /* the window size changed */
    SSHD_EV_REFUSED = 1u << 3, /* a request was refused: sshd_conn_refused */
    SSHD_EV_GONE = 1u << 4,    /* the connection ended (peer closed, the
                                * channel closed, an error): free it;
                                * sshd_conn_why() says why */
    SSHD_EV_EOF = 1u << 5      /* the client will type no more */
};
unsigned sshd_conn_events(struct sshd_conn *c);

/* Where the handshake is, for logs: "key exchange", "authentication",
 * "channel", "pty and shell", "playing", "ended". */
const char *sshd_conn_stage(const struct sshd_conn *c);

/* True once the shell has started (SSHD_EV_SHELL). */
bool sshd_conn_started(const struct sshd_conn *c);

/* The game has started (the caller joined the player): pass on what was
 * typed since the shell started, and everything from now on. */
void sshd_conn_play(struct sshd_conn *c);

/* The pty request's terminal type ("" if none or unusable) and window
 * size in characters (0 if not said). */
const char *sshd_conn_term(const struct sshd_conn *c);
void sshd_conn_size(const struct sshd_conn *c, int *w, int *h);

/* Environment values the client sent (NULL if not): COLORTERM, LC_ALL,
 * LC_CTYPE, LANG, in the order caps_add_env() takes them. */
const char *sshd_conn_env(const struct sshd_conn *c, int i);
enum { SSHD_ENV_COLORTERM, SSHD_ENV_LC_ALL, SSHD_ENV_LC_CTYPE,
       SSHD_ENV_LANG, SSHD_ENV_N };

/* The user name the client logged in with ("" before authentication),
 * printable ASCII (others shown as '?'), at most SSHD_USER_MAX bytes. */
const char *sshd_conn_user(const struct sshd_conn *c);

/* What was refused last ("exec", "subsystem sftp", "port forwarding",
 * ...) and how many requests were refused in all. */
const char *sshd_conn_refused(const struct sshd_conn *c, unsigned *count);

/* Why the connection ended: "closed by peer", or libssh's error. */
const char *sshd_conn_why(const struct sshd_conn *c);

/*
 * Send up to n bytes on the session channel: as many as its window takes
 * now (the rest is the caller's to keep and send later: the window opens
 * as the client reads).  libssh encrypts them into its own buffer and
 * writes what the socket takes.  Returns the bytes taken (0: the window
 * is shut), n when there is no open channel to show them on (before the
 * channel, after it closed), or -1 when the connection is gone.
 */
long sshd_conn_write(struct sshd_conn *c, const void *p, size_t n);

/* libssh holds output the socket has not taken yet: a new frame must wait
 * (latest frame wins), and the socket is worth watching for writing. */
bool sshd_conn_busy(const struct sshd_conn *c);

/* Bytes read from and written to the socket so far, encryption and all. */
void sshd_conn_counts(const struct sshd_conn *c, uint64_t *in, uint64_t *out);

/* After the last bytes: the exit status, EOF and the channel's close, so
 * that the client (ssh) exits (sent once, later calls only ask).  Returns
 * true while the client's close is still to come (SSHD_EV_GONE when it
 * does), false when there is nothing to wait for (no channel). */
bool sshd_conn_end(struct sshd_conn *c, int status);

/* Disconnect (best effort, never waiting), close the socket, free. */
void sshd_conn_free(struct sshd_conn *c);

/*
 * The player name an SSH user name gives: the name itself if it is 2 to
 * 16 characters of A-Z a-z 0-9 _ . - (the rules for typed names), else ""
 * (no name).  out has SSHD_NAME_MAX + 1 bytes.  Returns true for a name.
 */
bool sshd_name(const char *user, char out[SSHD_NAME_MAX + 1]);

/*
 * The bytes that turn an SSH client away before anything is allocated
 * for it: an identification line, then an unencrypted SSH_MSG_DISCONNECT
 * (RFC 4253 11.1, reason 12, too many connections) carrying `line`, which
 * OpenSSH shows as "Received disconnect from HOST port N:12: LINE".  A
 * CR LF at the end of line is left out.  Returns the length (at most
 * SSHD_REFUSAL_MAX), or 0 if out is smaller than that.
 */
size_t sshd_refusal(const char *line, unsigned char *out, size_t n);

#endif

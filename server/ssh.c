/*
 * ssh.c - the SSH way in, with libssh (0.10, Debian libssh-dev).
 *
 * How libssh runs inside our libev loop without blocking it:
 *
 * - server.c accepts the socket itself (accept4, non-blocking) and applies
 *   every limit first; sshd_conn_new() hands it to libssh with
 *   ssh_bind_accept_fd(), sets ssh_set_blocking(0) and takes the first
 *   step of ssh_handle_key_exchange() (our identification line).
 * - In non-blocking mode every internal wait of libssh is a poll() with a
 *   timeout of 0 (session.c, ssh_handle_packets_termination), and the
 *   socket itself is non-blocking, so no libssh call can wait.  Each
 *   connection has its own ssh_event (one poll context holding only its
 *   socket): sshd_conn_pump() runs ssh_handle_key_exchange() until the
 *   key exchange is done, then ssh_event_dopoll(event, 0), which reads at
 *   most one buffer (4 KiB) from the socket, handles the packets it
 *   completes (our callbacks run from inside), and writes what libssh has
 *   buffered if the socket takes it.  server.c calls it when libev says
 *   the socket is readable (input rate permitting), or writable while
 *   libssh holds output.  (A write may read too, but only when the socket
 *   did not take libssh's buffer at once: then its flush polls once, and
 *   may read one buffer.  Those bytes count against the input rate as
 *   all do; the channel window the client is granted bounds them.)
 * - libssh writes all output to one buffer of its own (the socket's
 *   out_buffer) and never bounds it.  So the caller asks sshd_conn_busy()
 *   (ssh_get_status(): that buffer is not empty) and makes a new frame
 *   only once it is empty, and sshd_conn_write() gives libssh no more than
 *   the channel's window (ssh_channel_window_size()): what a slow client
 *   has not made room for stays in the caller's buffer, at most one frame.
 * - Callbacks only record: an event bit, a size, a name.  Nothing is freed
 *   or decided inside libssh; the caller looks at sshd_conn_events() after
 *   each call.  The one exception is the data callback, which feeds the
 *   key decoder and touches nothing else of the connection.
 * - libssh closes the socket itself on errors (a reset, a DISCONNECT from
 *   the peer); the connection then reports SSHD_EV_GONE at once, and the
 *   caller stops its watchers and frees it before anything else can reuse
 *   the descriptor's number.
 *
 * What is served: authentication always succeeds (none, keyboard-
 * interactive, password and publickey alike; a password is never looked
 * at), one session channel, its pty-req (terminal type and size), env
 * (COLORTERM and the locale), window-change and shell.  exec, subsystem,
 * x11-req and every other request get a failure reply (libssh's default
 * reply, through the message callback so that they can be logged); port
 * forwarding channels and global requests, and auth-agent-req, likewise.
 */
#define _GNU_SOURCE /* O_CLOEXEC with -D_POSIX_C_SOURCE */
#include "ssh.h"

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <libssh/callbacks.h>
#include <libssh/libssh.h>
#include <libssh/server.h>

#include "w3d/version.h"

enum {
    KEY_FILE_MAX = 64 * 1024, /* bytes: far more than any private key */
    REASON_TOO_MANY = 12,     /* SSH_DISCONNECT_TOO_MANY_CONNECTIONS */
    MSG_DISCONNECT = 1,       /* SSH_MSG_DISCONNECT */
    PACKET_BLOCK = 8,         /* unencrypted packets are multiples of 8 */
    PACKET_PAD_MIN = 4,       /* bytes of padding at least */
    REFUSAL_LINE_MAX = 200    /* bytes of a refusal line kept */
};

/* Our identification line: libssh sends "SSH-2.0-" and this. */
#define BANNER "w3d_" W3D_VERSION

struct sshd_host {
    ssh_bind bind;
    char fingerprint[SSHD_FINGERPRINT_MAX];
    char type[32];
    bool generated, too_open;
};

struct sshd_conn {
    ssh_session s;
    ssh_event ev;
    ssh_channel ch;
    /* libssh keeps pointers to these: they live as long as the session */
    struct ssh_server_callbacks_struct scb;
    struct ssh_channel_callbacks_struct ccb;
    struct ssh_counter_struct sock; /* bytes on the socket */
    sshd_data_fn *data;
    void *ctx;
    bool kex_done, authed, pty, shell, playing, ended, gone;
    bool closing;            /* our channel close went out: waiting for
                              * the client's */
    unsigned events;
    char user[SSHD_USER_MAX + 1];
    char term[SSHD_TERM_MAX + 1];
    int w, h;
    char env[SSHD_ENV_N][SSHD_ENV_MAX + 1];
    bool env_set[SSHD_ENV_N];
    unsigned char early[SSHD_EARLY_MAX]; /* typed before sshd_conn_play() */
    size_t early_len;
    char refused[48];
    unsigned refusals;
    char why[SSHD_WHY_MAX];
};

static const char *const env_names[SSHD_ENV_N] = {"COLORTERM", "LC_ALL",
                                                  "LC_CTYPE", "LANG"};

/* --- small helpers ----------------------------------------------------------- */

/* Copy s into out (n bytes) as printable ASCII: anything else, and '"'
 * and '\\' (log lines quote it), become '?'. */
static void copy_printable(char *out, size_t n, const char *s)
{
    size_t i = 0;
    for (; s && s[i] && i + 1 < n; i++) {
        unsigned char ch = (unsigned char)s[i];
        out[i] = ch >= 0x20 && ch < 0x7f && ch != '"' && ch != '\\'
                     ? (char)ch : '?';
    }
    out[i] = 0;
}

/* All of s is 1 to max bytes of 0x21..0x7E (a terminal type, a locale). */
static bool plain_word(const char *s, size_t max)
{
    size_t n = 0;
    for (; s[n]; n++)
        if ((unsigned char)s[n] < 0x21 || (unsigned char)s[n] > 0x7e ||
            n >= max)
            return false;
    return n > 0;
}

bool sshd_name(const char *user, char out[SSHD_NAME_MAX + 1])
{
    size_t n = 0;
    out[0] = 0;
    for (; user && user[n]; n++) {
        char ch = user[n];
        bool ok = (ch >= 'A' && ch <= 'Z') || (ch >= 'a' && ch <= 'z') ||
                  (ch >= '0' && ch <= '9') || ch == '_' || ch == '.' ||
                  ch == '-';
        if (!ok || n >= SSHD_NAME_MAX)
            return false;
    }
    if (n < SSHD_NAME_MIN)
        return false;
    memcpy(out, user, n + 1);
    return true;
}

/* --- refusing before anything is allocated ------------------------------------ */

static size_t put_u32(unsigned char *p, uint32_t v)
{
    p[0] = (unsigned char)(v >> 24);
    p[1] = (unsigned char)(v >> 16);
    p[2] = (unsigned char)(v >> 8);
    p[3] = (unsigned char)v;
    return 4;
}

/* Written by hand because libssh sends a DISCONNECT only from a session,
 * and a session for every refused connection is what a flood of them must
 * not cost.  The format is the binary packet of RFC 4253 section 6 before
 * any key exchange (no encryption, no MAC): uint32 packet_length, byte
 * padding_length, the payload, then padding, the whole a multiple of 8;
 * the payload is byte 1, uint32 reason, string description, string
 * language (RFC 4253 11.1). */
size_t sshd_refusal(const char *line, unsigned char *out, size_t n)
{
    static const char id[] = "SSH-2.0-" BANNER "\r\n";
    char text[REFUSAL_LINE_MAX + 1];
    copy_printable(text, sizeof text, line);
    size_t tlen = strlen(text);
    while (tlen > 0 && (text[tlen - 1] == '\n' || text[tlen - 1] == '?'))
        tlen--; /* the CR LF (CR became '?') of a telnet-style line */
    if (n < SSHD_REFUSAL_MAX)
        return 0;
    size_t k = 0;
    memcpy(out, id, sizeof id - 1);
    k += sizeof id - 1;
    size_t payload = 1 + 4 + 4 + tlen + 4;
    size_t pad = PACKET_BLOCK - (4 + 1 + payload) % PACKET_BLOCK;
    if (pad < PACKET_PAD_MIN)
        pad += PACKET_BLOCK;
    k += put_u32(out + k, (uint32_t)(1 + payload + pad));
    out[k++] = (unsigned char)pad;
    out[k++] = MSG_DISCONNECT;
    k += put_u32(out + k, REASON_TOO_MANY);
    k += put_u32(out + k, (uint32_t)tlen);
    memcpy(out + k, text, tlen);
    k += tlen;
    k += put_u32(out + k, 0); /* no language tag */
    memset(out + k, 0, pad);
    k += pad;
    return k;
}

/* --- the host key ------------------------------------------------------------ */

/* Make an Ed25519 key and write it to path, which must not exist yet:
 * created with O_EXCL and mode 0600 (fchmod too, whatever the umask). */
static ssh_key generate_key(const char *path, char *err, size_t errlen)
{
    ssh_key key = NULL;
    char *text = NULL;
    if (ssh_pki_generate(SSH_KEYTYPE_ED25519, 0, &key) != SSH_OK ||
        ssh_pki_export_privkey_base64(key, NULL, NULL, NULL, &text) !=
            SSH_OK) {
        snprintf(err, errlen, "%s: cannot make an Ed25519 key", path);
        ssh_key_free(key);
        return NULL;
    }
    int fd = open(path, O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
    if (fd < 0) {
        snprintf(err, errlen, "%s: cannot create the host key: %s", path,
                 strerror(errno));
        goto fail;
    }
    size_t len = strlen(text), done = 0;
    int e = 0;
    if (fchmod(fd, 0600) < 0)
        e = errno;
    while (!e && done < len) {
        ssize_t k = write(fd, text + done, len - done);
        if (k < 0 && errno == EINTR)
            continue;
        if (k <= 0)
            e = k < 0 ? errno : EIO;
        else
            done += (size_t)k;
    }
    if (!e && fsync(fd) < 0)
        e = errno;
    if (close(fd) < 0 && !e)
        e = errno;
    if (e) {
        unlink(path); /* never leave half a key behind */
        snprintf(err, errlen, "%s: cannot write the host key: %s", path,
                 strerror(e));
        goto fail;
    }
    ssh_string_free_char(text);
    return key;
fail:
    ssh_string_free_char(text);
    ssh_key_free(key);
    return NULL;
}

/* Read the private key in path: a regular file, readable, one that
 * libssh takes (OpenSSH or PEM format, without a passphrase).  *missing
 * says whether there is no such file (then nothing is in err). */
static ssh_key load_key(const char *path, bool *missing, bool *too_open,
                        char *err, size_t errlen)
{
    *missing = false;
    int fd = open(path, O_RDONLY | O_CLOEXEC);
    if (fd < 0) {
        if (errno == ENOENT) {
            *missing = true;
            return NULL;
        }
        snprintf(err, errlen, "%s: cannot read the host key: %s", path,
                 strerror(errno));
        return NULL;
    }
    struct stat st;
    char *text = NULL;
    ssh_key key = NULL;
    if (fstat(fd, &st) < 0 || !S_ISREG(st.st_mode)) {
        snprintf(err, errlen, "%s: the host key is not a regular file", path);
        goto out;
    }
    if (st.st_size > KEY_FILE_MAX) {
        snprintf(err, errlen, "%s: too large for a host key (%lld bytes)",
                 path, (long long)st.st_size);
        goto out;
    }
    *too_open = (st.st_mode & 077) != 0;
    text = malloc((size_t)st.st_size + 1);
    if (!text) {
        snprintf(err, errlen, "%s: out of memory", path);
        goto out;
    }
    size_t len = 0;
    for (;;) {
        ssize_t k = read(fd, text + len, (size_t)st.st_size - len);
        if (k < 0 && errno == EINTR)
            continue;
        if (k < 0) {
            snprintf(err, errlen, "%s: cannot read the host key: %s", path,
                     strerror(errno));
            goto out;
        }
        if (k == 0 || (len += (size_t)k) == (size_t)st.st_size)
            break;
    }
    text[len] = 0;
    if (ssh_pki_import_privkey_base64(text, NULL, NULL, NULL, &key) !=
        SSH_OK) {
        key = NULL;
        snprintf(err, errlen, "%s: not a private key w3d-server can use (an "
                 "OpenSSH or PEM private key without a passphrase); remove "
                 "it to have a new one made", path);
    }
out:
    free(text);
    close(fd);
    return key;
}

struct sshd_host *sshd_host_open(const char *path, char *err, size_t errlen)
{
    struct sshd_host *h = calloc(1, sizeof *h);
    if (!h) {
        snprintf(err, errlen, "out of memory");
        return NULL;
    }
    ssh_init();
    bool missing;
    ssh_key key = load_key(path, &missing, &h->too_open, err, errlen);
    if (missing)
        key = generate_key(path, err, errlen);
    if (!key)
        goto fail;
    h->generated = missing;
    unsigned char *hash = NULL;
    size_t hlen = 0;
    char *fp = NULL;
    if (ssh_get_publickey_hash(key, SSH_PUBLICKEY_HASH_SHA256, &hash,
                               &hlen) == 0)
        fp = ssh_get_fingerprint_hash(SSH_PUBLICKEY_HASH_SHA256, hash, hlen);
    snprintf(h->fingerprint, sizeof h->fingerprint, "%s", fp ? fp : "?");
    ssh_string_free_char(fp);
    ssh_clean_pubkey_hash(&hash);
    const char *type = ssh_key_type_to_char(ssh_key_type(key));
    snprintf(h->type, sizeof h->type, "%s", type ? type : "?");

    h->bind = ssh_bind_new();
    if (!h->bind) {
        snprintf(err, errlen, "out of memory");
        ssh_key_free(key);
        goto fail;
    }
    /* On success the bind owns the key. */
    if (ssh_bind_options_set(h->bind, SSH_BIND_OPTIONS_IMPORT_KEY, key) < 0) {
        snprintf(err, errlen, "%s: %s", path, ssh_get_error(h->bind));
        ssh_key_free(key);
        goto fail;
    }
    /* Read the system's libssh server configuration (crypto policies)
     * now, not in the loop: ssh_bind_accept_fd() would at the first
     * connection. */
    if (ssh_bind_options_set(h->bind, SSH_BIND_OPTIONS_BANNER, BANNER) < 0 ||
        ssh_bind_options_parse_config(h->bind, NULL) != 0) {
        snprintf(err, errlen, "libssh: %s", ssh_get_error(h->bind));
        goto fail;
    }
    return h;
fail:
    sshd_host_free(h);
    return NULL;
}

const char *sshd_host_fingerprint(const struct sshd_host *h)
{
    return h->fingerprint;
}

const char *sshd_host_type(const struct sshd_host *h)
{
    return h->type;
}

bool sshd_host_generated(const struct sshd_host *h)
{
    return h->generated;
}

bool sshd_host_too_open(const struct sshd_host *h)
{
    return h->too_open;
}

void sshd_host_free(struct sshd_host *h)
{
    if (!h)
        return;
    if (h->bind)
        ssh_bind_free(h->bind);
    free(h);
    ssh_finalize();
}

/* --- what happened on a connection ---------------------------------------------- */

static void gone(struct sshd_conn *c, const char *why)
{
    if (c->gone)
        return;
    c->gone = true;
    c->events |= SSHD_EV_GONE;
    /* libssh's words for a peer that went away; a socket error in the
     * words telnet's disconnect lines use ("Connection reset by peer") */
    static const char sock[] = "Socket error: ";
    if (!why || strstr(why, "disconnected") || strstr(why, "DISCONNECT") ||
        strstr(why, "closed by peer") || !why[0])
        why = "closed by peer";
    else if (strncmp(why, sock, sizeof sock - 1) == 0)
        why += sizeof sock - 1;
    copy_printable(c->why, sizeof c->why, why);
}

/* After every libssh call: has the connection ended? */
static void check(struct sshd_conn *c)
{
    if (c->gone)
        return;
    int st = ssh_get_status(c->s);
    if (ssh_is_connected(c->s) && !(st & (SSH_CLOSED | SSH_CLOSED_ERROR)))
        return;
    gone(c, ssh_get_error(c->s));
}

static void refuse(struct sshd_conn *c, const char *what, const char *arg)
{
    char w[sizeof c->refused];
    snprintf(w, sizeof w, "%s%s%s", what, arg ? " " : "", arg ? arg : "");
    copy_printable(c->refused, sizeof c->refused, w);
    c->refusals++;
    c->events |= SSHD_EV_REFUSED;
}

static void deliver(struct sshd_conn *c, const unsigned char *p, size_t n)
{
    if (!c->playing) {
        size_t room = sizeof c->early - c->early_len;
        size_t k = n < room ? n : room;
        memcpy(c->early + c->early_len, p, k);
        c->early_len += k;
        return;
    }
    while (n > 0) {
        size_t k = n < SSHD_DATA_MAX ? n : SSHD_DATA_MAX;
        c->data(c->ctx, p, k);
        p += k;
        n -= k;
    }
}

/* --- libssh's callbacks: record, decide nothing else ---------------------------- */

static void authed(struct sshd_conn *c, const char *user)
{
    copy_printable(c->user, sizeof c->user, user);
    c->authed = true;
}

static int on_auth_none(ssh_session s, const char *user, void *ud)
{
    (void)s;
    authed(ud, user);
    return SSH_AUTH_SUCCESS;
}

static int on_auth_password(ssh_session s, const char *user,
                            const char *password, void *ud)
{
    (void)s;
    (void)password; /* a public game: never looked at, never kept */
    authed(ud, user);
    return SSH_AUTH_SUCCESS;
}

static int on_auth_pubkey(ssh_session s, const char *user,
                          struct ssh_key_struct *pubkey, char state,
                          void *ud)
{
    (void)s;
    (void)pubkey;
    if (state == SSH_PUBLICKEY_STATE_NONE) /* "would this key do?" yes */
        return SSH_AUTH_SUCCESS;
    if (state != SSH_PUBLICKEY_STATE_VALID)
        return SSH_AUTH_DENIED;
    authed(ud, user);
    return SSH_AUTH_SUCCESS;
}

static int on_data(ssh_session s, ssh_channel ch, void *data, uint32_t len,
                   int is_stderr, void *ud)
{
    (void)s;
    (void)ch;
    struct sshd_conn *c = ud;
    if (!is_stderr && c->shell && c->pty && !c->ended)
        deliver(c, data, len);
    return (int)len; /* all of it, always: nothing waits in libssh */
}

static void on_eof(ssh_session s, ssh_channel ch, void *ud)
{
    (void)s;
    (void)ch;
    ((struct sshd_conn *)ud)->events |= SSHD_EV_EOF;
}

static void on_close(ssh_session s, ssh_channel ch, void *ud)
{
    (void)s;
    (void)ch;
    gone(ud, "closed by peer");
}

static int on_pty(ssh_session s, ssh_channel ch, const char *term, int w,
                  int h, int pxw, int pxh, void *ud)
{
    (void)s;
    (void)ch;
    (void)pxw;
    (void)pxh;
    struct sshd_conn *c = ud;
    if (c->shell)
        return -1;
    c->term[0] = 0;
    if (term && plain_word(term, SSHD_TERM_MAX))
        snprintf(c->term, sizeof c->term, "%s", term);
    c->w = w > 0 ? w : 0;
    c->h = h > 0 ? h : 0;
    c->pty = true;
    return 0;
}

static int on_window_change(ssh_session s, ssh_channel ch, int w, int h,
                            int pxw, int pxh, void *ud)
{
    (void)s;
    (void)ch;
    (void)pxw;
    (void)pxh;
    struct sshd_conn *c = ud;
    if (!c->pty)
        return -1;
    c->w = w > 0 ? w : 0;
    c->h = h > 0 ? h : 0;
    c->events |= SSHD_EV_RESIZE;
    return 0;
}

static int on_shell(ssh_session s, ssh_channel ch, void *ud)
{
    (void)s;
    (void)ch;
    struct sshd_conn *c = ud;
    if (c->shell)
        return -1;
    c->shell = true;
    c->events |= c->pty ? SSHD_EV_SHELL : SSHD_EV_NO_PTY;
    return 0; /* also without a PTY: the client then shows why we close */
}

static int on_exec(ssh_session s, ssh_channel ch, const char *cmd, void *ud)
{
    (void)s;
    (void)ch;
    (void)cmd; /* not logged: it may hold anything */
    refuse(ud, "exec", NULL);
    return -1;
}

static int on_subsystem(ssh_session s, ssh_channel ch, const char *name,
                        void *ud)
{
    (void)s;
    (void)ch;
    refuse(ud, "subsystem", name);
    return -1;
}

static int on_env(ssh_session s, ssh_channel ch, const char *name,
                  const char *value, void *ud)
{
    (void)s;
    (void)ch;
    struct sshd_conn *c = ud;
    for (int i = 0; i < SSHD_ENV_N; i++) {
        if (!name || strcmp(name, env_names[i]) != 0 || c->shell)
            continue;
        if (!value || !plain_word(value, SSHD_ENV_MAX))
            return -1;
        snprintf(c->env[i], sizeof c->env[i], "%s", value);
        c->env_set[i] = true;
        return 0;
    }
    return -1; /* not one we use */
}

static ssh_channel on_channel_open(ssh_session s, void *ud)
{
    struct sshd_conn *c = ud;
    if (c->ch || !c->authed) {
        refuse(c, "second session channel", NULL);
        return NULL;
    }
    c->ch = ssh_channel_new(s);
    if (!c->ch)
        return NULL;
    ssh_callbacks_init(&c->ccb);
    c->ccb.userdata = c;
    c->ccb.channel_data_function = on_data;
    c->ccb.channel_eof_function = on_eof;
    c->ccb.channel_close_function = on_close;
    c->ccb.channel_pty_request_function = on_pty;
    c->ccb.channel_shell_request_function = on_shell;
    c->ccb.channel_pty_window_change_function = on_window_change;
    c->ccb.channel_exec_request_function = on_exec;
    c->ccb.channel_env_request_function = on_env;
    c->ccb.channel_subsystem_request_function = on_subsystem;
    /* No x11 or agent callbacks: libssh then replies with a failure. */
    ssh_set_channel_callbacks(c->ch, &c->ccb);
    return c->ch;
}

/* Everything the callbacks above do not take.  Returning 1 makes libssh
 * send its default reply: a failure, for what a game does not serve. */
static int on_message(ssh_session s, ssh_message msg, void *ud)
{
    (void)s;
    struct sshd_conn *c = ud;
    int type = ssh_message_type(msg), sub = ssh_message_subtype(msg);
    switch (type) {
    case SSH_REQUEST_AUTH:
        if (sub == SSH_AUTH_METHOD_INTERACTIVE) {
            /* keyboard-interactive with no prompt at all */
            authed(c, ssh_message_auth_user(msg));
            ssh_message_auth_reply_success(msg, 0);
            return 0;
        }
        return 1;
    case SSH_REQUEST_CHANNEL_OPEN:
        refuse(c, sub == SSH_CHANNEL_DIRECT_TCPIP ||
                          sub == SSH_CHANNEL_FORWARDED_TCPIP
                      ? "port forwarding"
                  : sub == SSH_CHANNEL_X11 ? "x11 forwarding"
                  : sub == SSH_CHANNEL_AUTH_AGENT ? "agent forwarding"
                                                  : "channel",
               NULL);
        return 1;
    case SSH_REQUEST_CHANNEL: /* those without a callback above */
        if (sub == SSH_CHANNEL_REQUEST_X11)
            refuse(c, "x11 forwarding", NULL);
        return 1;
    case SSH_REQUEST_GLOBAL:
        if (sub == SSH_GLOBAL_REQUEST_TCPIP_FORWARD)
            refuse(c, "port forwarding", NULL);
        return 1; /* keepalives, no-more-sessions: not worth a line */
    default:
        return 1;
    }
}

/* --- a connection ------------------------------------------------------------- */

struct sshd_conn *sshd_conn_new(struct sshd_host *h, int fd,
                                sshd_data_fn *data, void *ctx)
{
    struct sshd_conn *c = calloc(1, sizeof *c);
    ssh_session s = c ? ssh_new() : NULL;
    if (!s || ssh_bind_accept_fd(h->bind, s, fd) != SSH_OK) {
        if (!s || ssh_get_fd(s) != fd) /* libssh did not take it */
            close(fd);
        if (s)
            ssh_free(s);
        free(c);
        return NULL;
    }
    c->s = s;
    c->data = data;
    c->ctx = ctx;
    ssh_set_blocking(s, 0);
    ssh_set_counters(s, &c->sock, NULL);
    ssh_callbacks_init(&c->scb);
    c->scb.userdata = c;
    c->scb.auth_none_function = on_auth_none;
    c->scb.auth_password_function = on_auth_password;
    c->scb.auth_pubkey_function = on_auth_pubkey;
    c->scb.channel_open_request_session_function = on_channel_open;
    ssh_set_server_callbacks(s, &c->scb);
    ssh_set_message_callback(s, on_message, c);
    ssh_set_auth_methods(s, SSH_AUTH_METHOD_PASSWORD |
                                SSH_AUTH_METHOD_PUBLICKEY |
                                SSH_AUTH_METHOD_INTERACTIVE);
    /* The first step sends our identification line and makes the
     * session's poll context, which then moves into our event.  (If it
     * fails, the connection reports SSHD_EV_GONE at once.) */
    int rc = ssh_handle_key_exchange(s);
    c->ev = ssh_event_new();
    if (!c->ev) {
        sshd_conn_free(c);
        return NULL;
    }
    if (rc == SSH_ERROR)
        gone(c, ssh_get_error(s));
    else if (ssh_event_add_session(c->ev, s) != SSH_OK)
        gone(c, "out of memory");
    else if (rc == SSH_OK)
        c->kex_done = true;
    check(c);
    return c;
}

void sshd_conn_pump(struct sshd_conn *c)
{
    if (c->gone)
        return;
    if (!c->kex_done) {
        int rc = ssh_handle_key_exchange(c->s);
        if (rc == SSH_OK)
            c->kex_done = true;
        else if (rc == SSH_ERROR)
            gone(c, ssh_get_error(c->s));
    } else if (ssh_event_dopoll(c->ev, 0) == SSH_ERROR) {
        gone(c, ssh_get_error(c->s));
    }
    check(c);
}

unsigned sshd_conn_events(struct sshd_conn *c)
{
    unsigned e = c->events;
    c->events = 0;
    return e;
}

const char *sshd_conn_stage(const struct sshd_conn *c)
{
    return c->gone          ? "ended"
           : !c->kex_done   ? "key exchange"
           : !c->authed     ? "authentication"
           : !c->ch         ? "channel"
           : !c->shell      ? "pty and shell"
                            : "playing";
}

bool sshd_conn_started(const struct sshd_conn *c)
{
    return c->shell && c->pty;
}

void sshd_conn_play(struct sshd_conn *c)
{
    if (c->playing)
        return;
    c->playing = true;
    size_t n = c->early_len;
    c->early_len = 0;
    if (n > 0)
        deliver(c, c->early, n);
}

const char *sshd_conn_term(const struct sshd_conn *c)
{
    return c->term;
}

void sshd_conn_size(const struct sshd_conn *c, int *w, int *h)
{
    *w = c->w;
    *h = c->h;
}

const char *sshd_conn_env(const struct sshd_conn *c, int i)
{
    return i >= 0 && i < SSHD_ENV_N && c->env_set[i] ? c->env[i] : NULL;
}

const char *sshd_conn_user(const struct sshd_conn *c)
{
    return c->user;
}

const char *sshd_conn_refused(const struct sshd_conn *c, unsigned *count)
{
    if (count)
        *count = c->refusals;
    return c->refused;
}

const char *sshd_conn_why(const struct sshd_conn *c)
{
    return c->why[0] ? c->why : "closed by peer";
}

long sshd_conn_write(struct sshd_conn *c, const void *p, size_t n)
{
    /* Whole packets of at most this much per call: libssh's write takes
     * an int's worth, and a frame is far less. */
    static const size_t write_max = 1 << 20;
    if (c->gone)
        return -1;
    if (!c->ch || c->ended || !ssh_channel_is_open(c->ch))
        return (long)n; /* nowhere to show them */
    size_t win = ssh_channel_window_size(c->ch);
    size_t k = n < win ? n : win;
    if (k > write_max)
        k = write_max;
    if (k == 0)
        return 0;
    int r = ssh_channel_write(c->ch, p, (uint32_t)k);
    check(c);
    if (r == SSH_ERROR && !c->gone)
        gone(c, ssh_get_error(c->s));
    return c->gone ? -1 : r;
}

bool sshd_conn_busy(const struct sshd_conn *c)
{
    return !c->gone && (ssh_get_status(c->s) & SSH_WRITE_PENDING);
}

void sshd_conn_counts(const struct sshd_conn *c, uint64_t *in, uint64_t *out)
{
    *in = c->sock.in_bytes;
    *out = c->sock.out_bytes;
}

bool sshd_conn_end(struct sshd_conn *c, int status)
{
    if (c->gone)
        return false;
    if (!c->ended) {
        c->ended = true;
        if (!c->ch || !ssh_channel_is_open(c->ch))
            return false;
        ssh_channel_request_send_exit_status(c->ch, status);
        ssh_channel_send_eof(c->ch);
        ssh_channel_close(c->ch);
        c->closing = true;
        check(c);
    }
    return c->closing && !c->gone;
}

void sshd_conn_free(struct sshd_conn *c)
{
    if (!c)
        return;
    if (c->ev) {
        ssh_event_remove_session(c->ev, c->s);
        ssh_event_free(c->ev);
    }
    /* A DISCONNECT if the socket takes it at once, then close and free
     * (channels included). */
    ssh_disconnect(c->s);
    ssh_free(c->s);
    free(c);
}

/*
 * server.c - the event loops: on the main thread's, the listeners, one
 * repeating tick timer and the signal watchers; on each of the --threads
 * loops (pool.h, the main one among them), one read watcher per client it
 * owns and a write watcher only while that client has output pending.
 *
 * Between ticks a loop only reads its clients' bytes into their input
 * buffers and sends what their frames left over.  Each tick the other
 * loops park; what they read is parsed and given to the sessions in
 * client order, and the world steps once; then every client whose output
 * has left (our buffer empty and the kernel's queue short) and whose view
 * may have changed gets one frame: rendered, diffed against what its
 * screen shows, encoded and written with one send(), on whichever thread
 * is free; what the frame then needs of the loops, libssh or the log (a
 * write watcher, an error's close and log line) is done on the main
 * thread after all have finished, in client order, and the loops go on
 * (docs/architecture.md, "Threads").  A client that cannot keep up simply
 * gets fewer frames (latest frame wins, decided when the frame is made; no
 * byte already queued is ever dropped, because the terminal's state depends
 * on all of them).  One whose output makes no progress for --stall-timeout
 * seconds is dropped; nobody else waits for it.
 *
 * Every client owns one struct client (its telnet state and its session,
 * with the session's frame) and an output buffer for what the kernel has
 * not taken yet.  A frame is encoded into a scratch buffer (one per
 * thread) for the largest frame there can be, sent from there, and only
 * what the kernel does not take is copied to the client's own buffer,
 * which grows as needed and is given back once empty if it grew large:
 * so a client costs memory for its frames, not for a worst-case frame of
 * bytes, and nothing is allocated per frame in the usual case (the kernel
 * takes the frame).  A connection becomes a player only once the client
 * has sent a byte (a telnet reply, a key, a window size): port scanners
 * and health checks never show up in the game.  Behind a load balancer
 * (--proxy-protocol) a connection first sends a PROXY header (proxy.h):
 * until it is whole nothing is sent and no per-address limit applies (all
 * connections come from the balancer); then the client's own address from
 * the header is its peer for the logs and the limits, and a header without
 * one (a health check) closes it quietly.  Models: Redis
 * networking.c (reply buffers, write watchers only while needed, closing
 * at a safe point), the design notes.
 *
 * Limits (docs/operations.md has the table): --max-clients, --max-per-ip
 * and --connect-rate refuse a connection with one polite line; running out of descriptors
 * (EMFILE) does too, through a spare descriptor kept for the purpose, so a
 * full process still answers instead of leaving connections in the backlog;
 * --input-rate is a token bucket per client: once empty, reads pause and
 * the bytes wait in the kernel, whose window then closes and slows the
 * sender (nothing is lost, and excess keys beyond the world's small queue
 * are dropped there); a client still over the rate after
 * --input-flood-timeout seconds is closed.  --negotiation-timeout closes a
 * connection that never shows it is a terminal (a key, NAWS or TTYPE),
 * --idle-timeout a player without keys, --stall-timeout a client whose
 * output makes no progress, --output-cap one that lets telnet replies pile
 * up.  Window sizes are clamped (session.h), and a client is resized at
 * most once per tick (reads pause after a resize).  Each limit logs a line when
 * it triggers; refusals are logged at most REFUSE_LOG_MAX per second, with
 * a count of the rest, so a connection flood cannot flood the log too, and
 * the lines one client can cause again and again (size-clamped, input-rate,
 * resize) go through a limiter per client and kind (log.h), so neither
 * can a client.
 *
 * Two transports, one pipeline.  A client is telnet (the telnet parser
 * between its socket and its session) or SSH (libssh between them:
 * ssh.c).  Both listeners are accepted here and go through the same
 * limits; an SSH client's bytes reach session_input() from ssh.c's data
 * callback, as telnet's data does after telnet_feed(), and its window
 * size and terminal type come from the pty request instead of NAWS and
 * TTYPE.  Output takes the same road (session_frame() into the scratch
 * buffer, the unsent rest in the client's buffer) and leaves through
 * send() for telnet, sshd_conn_write() for SSH, which takes no more than
 * the channel's window; a new frame also waits while libssh's own buffer
 * holds bytes (sshd_conn_busy()).  libssh reads and writes the socket
 * itself, in sshd_conn_pump(), called when libev finds the socket
 * readable (input rate permitting) or writable while libssh holds output;
 * ssh_update() then acts on what happened.  An SSH connection is a player
 * once its shell starts, as a telnet one is at its first byte.
 */
#define _GNU_SOURCE /* accept4, SIOCOUTQ */
#include "server.h"

#include <arpa/inet.h>
#include <errno.h>
#include <ev.h>
#include <fcntl.h>
#include <linux/sockios.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <unistd.h>

#include <malloc.h>
#include <stdatomic.h>

#include "caps.h"
#include "encode.h"
#include "news.h"
#include "pool.h"
#include "proxy.h"
#include "session.h"
#include "telnet.h"
#include "w3d/world.h"

enum {
    OUTQ_READY_MAX = 64 * 1024, /* kernel bytes unacknowledged, at most, for
                                 * a client to get its next frame */
    PEER_MAX = INET6_ADDRSTRLEN + 8,
    LINE_MAX_BYTES = 256,
    ACCEPT_BATCH = 64,          /* accepts per wakeup, so that a connection
                                 * flood cannot starve the tick */
    REFUSE_LOG_MAX = 10,        /* refusal lines logged per second */
    IPKEY_MAX = 16,             /* bytes of an address kept for --max-per-ip */
    IPV6_PREFIX_BYTES = 8,      /* IPv6 addresses count by their /64 */
    LINGER_MAX = 32,            /* refused SSH sockets kept draining */
    LINGER_READS = 8,           /* reads per tick of each of them */
    SSH_REFUSE_LOG_MAX = 3,     /* refused SSH requests logged per client */
    SSH_SESSION_BYTES = 64 * 1024, /* about what libssh holds for one */
    CONNECT_SLOTS = 4096,       /* addresses whose connection rate is kept */
    CONNECT_BURST = 4,          /* --connect-rate bucket: this many seconds */
    FD_RESERVE = 16,            /* descriptors the process needs besides its
                                 * clients (stdio, listener, loop, spare) */
    OUT_KEEP_MAX = 16 * 1024,   /* an emptied output buffer larger than
                                 * this is given back (a frame's rest at
                                 * 120x40 and up: docs/benchmarks.md 6) */
    OUT_MIN = 256,              /* smallest output buffer allocated */
    IN_READS = 8,               /* reads kept apart between two ticks */
    TRIM_BYTES = 4 * 1024 * 1024 /* after this many bytes of frames and
                                  * buffers are freed, hand memory back to
                                  * the system (at most once a second) */
};

static const double negotiation_grace = 0.25; /* s to wait for NAWS before
                                                * the first frame */
static const double accept_retry = 0.5;       /* s between accept retries
                                                * when out of descriptors */
static const double close_linger = 2.0;       /* s a closing client may take
                                                * to drain its goodbye */
static const double shutdown_linger = 0.5;    /* s to drain at shutdown */
static const double hud_every = 1.0;          /* s between the HUD's own
                                                * updates: join/leave lines,
                                                * Online=, messages timing
                                                * out and every client's
                                                * FPS, RTT and pointer, all
                                                * in one tick, so that an
                                                * idle viewer gets at most
                                                * one frame a second from
                                                * them however fast
                                                * connections churn */
static const double ttype_grace = 0.5;        /* s to wait for the terminal
                                                * type cycle before the
                                                * first frame */
static const double enter_hint_after = 1.5;   /* s of silence before a
                                                * connection (netcat) is
                                                * told to press Enter */
static const double trim_every = 1.0;         /* s between two trims while
                                                * clients are connected */
static const double half_closed_probe = 1.0;  /* s without output before a
                                                * half-closed client is
                                                * sent an empty frame */
static const double proxy_timeout = 5.0;      /* s a connection may take
                                                * to send its whole PROXY
                                                * header (--proxy-protocol):
                                                * a balancer sends it at
                                                * once */
static const double refuse_linger = 1.0;      /* s a refused SSH socket is
                                                * kept for its client to
                                                * read why */

struct server;

/* What became of a client's frame of the tick on a frame worker
 * (frame_make()), for the main thread to act on (frame_done()). */
enum frame_fate {
    FRAME_NONE,              /* no frame (nothing changed on the screen) */
    FRAME_SENT,              /* the kernel took it all */
    FRAME_QUEUED,            /* the rest waits in the client's buffer */
    FRAME_SSH,               /* it waits in the client's buffer for libssh */
    FRAME_FAILED             /* send() failed, or memory ran out */
};

/* One address's new-connection bucket (--connect-rate). */
struct connect_slot {
    unsigned char key[IPKEY_MAX];
    size_t len;              /* 0: free */
    double tokens, at;
};

struct client {
    struct server *srv;
    struct client *prev, *next;
    int fd;
    ev_io rio, wio;
    /* The loop that reads and writes it between ticks (docs/architecture.md,
     * "Threads"): the main one until its first tick, then one of the
     * --threads loops (SSH and a connection awaiting its PROXY header stay
     * on the main one).  Between ticks only that loop's thread touches it
     * (its reads, below [owner], its output buffer, the counters and the
     * watchers); the tick, with the other loops parked, touches
     * everything. */
    struct ev_loop *loop;
    bool owned;              /* given its loop for good */
    struct telnet tn;
    struct caps caps;        /* what its terminal type names say */
    bool size_known;         /* a window size arrived (NAWS) */
    bool hinted;             /* told to press Enter to join */
    bool half_closed;        /* it shut its sending side: no more reads */
    struct session s;
    unsigned char *out;      /* pending output is out[off, len); grown as
                              * needed, NULL when empty and given back */
    size_t off, len, cap;
    char peer[PEER_MAX];     /* "addr port" for logs */
    unsigned char ipkey[IPKEY_MAX]; /* what --max-per-ip counts */
    size_t ipkey_len;
    double connected, last_key, last_progress;
    double tokens, tokens_at; /* input rate limit: token bucket */
    bool flooding;           /* reads paused with input still waiting */
    double flood_since;
    /* The log lines a client can cause again and again, each kind held to
     * a few per interval (log.h); the once-per-connection ones (connect,
     * a timeout, disconnect) need none. */
    struct log_limit log_size;   /* size-clamped */
    struct log_limit log_resize; /* resize (debug) */
    struct log_limit log_rate;   /* input-rate */
    unsigned asked_w, asked_h; /* window size the client last asked for */
    bool reading;            /* read watcher active */
    bool frame_pending;      /* a frame is in out, not yet fully sent */
    size_t frame_queued;     /* bytes of that frame the kernel did not take
                              * at once: they lead out (0: none) */
    enum frame_fate fate;    /* of the tick's frame, until frame_done() */
    int fail_errno;          /* FRAME_FAILED: send()'s errno, if no ... */
    const char *fail_why;    /* ... static reason instead (NULL: errno) */
    bool blocked;            /* frames held back: the kernel queue is long */
    size_t last_queued;      /* kernel queue when last looked at */
    size_t queue_bound;      /* the kernel queue is at most this: what it
                              * was when last looked at, plus every byte
                              * sent since (it only grows by our sends) */
    bool closing;            /* goodbye queued: close once drained */
    double close_by;
    const char *close_reason;
    uint64_t bytes_in, bytes_out, frames_sent, resizes;
    struct sshd_conn *ssh;   /* the SSH transport; NULL for telnet */
    unsigned ssh_bits;       /* SESSION_* bits of input typed during a
                              * libssh call, acted on after it */
    char name[SSHD_NAME_MAX + 1]; /* the player's default name (the SSH
                              * user name, if usable), "" for none */
    /* --proxy-protocol: until its header has been read the connection is
     * no client yet (nothing sent to it, no per-address limit, no log line
     * above debug) and its first bytes gather in `in`; peer is the
     * balancer's until then. */
    bool proxy_wait;
    bool quiet;              /* not announced (awaiting its header, or a
                              * health check): its end is logged at debug
                              * unless it became a player */
    /* [owner] Bytes read, for the tick to parse (or the PROXY header,
     * while it comes), and what else the read found, for the tick to act
     * on: the tick feeds them to telnet and the session in client order,
     * so keys reach the world the same way whichever loop read them. */
    size_t in_len;
    unsigned char in[PROXY_HEADER_MAX];
    int in_reads;            /* the reads in `in`, each with its time (the
                              * keys' times, as hold.h wants them): */
    size_t in_end[IN_READS]; /* where read k ends */
    double in_at[IN_READS];  /* when it came, on its loop's clock */
    bool in_eof;             /* the client shut its sending side */
    int in_errno;            /* recv() failed so (0: it did not) */
    bool flood_new;          /* reads paused over the rate: to be logged */
    bool fed;                /* its first bytes went to the session */
    /* [owner] The connection ended on its loop (a send failed, or the
     * goodbye went out): its watchers are stopped, and the tick frees it
     * (the world, the news and the log are the main thread's). */
    bool ended;
    const char *end_why;     /* or NULL: strerror(end_errno) */
    int end_errno;
};

/* A refused SSH socket, drained until its client has read why. */
struct lingering {
    int fd;
    double until;
};

/* What one frame worker has of its own (worker 0 is the main thread). */
struct frame_seat {
    struct sprite *sprites;  /* scratch for sessions' sprite pass */
    struct session_scratch draw; /* where sessions' frames are drawn */
    unsigned char *scratch;  /* one frame's bytes at the largest size */
};

struct server {
    struct ev_loop *loop;
    const struct config *cfg;
    const struct log *log;
    const struct map *map;
    struct world world;
    struct render_opts ropts;
    struct pool *pool;       /* --threads loops and frame workers */
    int next_loop;           /* the loop the next client is given */
    struct frame_seat *seats; /* one per worker */
    size_t scratch_cap;      /* bytes of each seat's scratch */
    struct client **batch;   /* the tick's clients due a frame, in order */
    int nbatch, batch_cap;
    const struct session_env *env; /* what the batch's frames show */
    atomic_size_t freed;     /* frame and buffer bytes freed since the
                              * last trim (by any loop's thread) */
    double trimmed_at;       /* when the last trim was */
    int lfd;
    int spare_fd;            /* kept open to refuse politely at EMFILE */
    ev_io accept_w;
    struct sshd_host *ssh_host; /* NULL: no SSH */
    int ssh_lfd;
    ev_io ssh_accept_w;
    struct lingering linger[LINGER_MAX];
    int nlinger;
    ev_timer tick_w, retry_w, shutdown_w;
    ev_signal sigint_w, sigterm_w, sigusr1_w;
    struct client *clients;
    int nclients;
    bool stopping;
    /* The message stack and what every viewer's HUD counts as players
     * online: for joins, leaves, the game and time-outs both change only
     * on the HUD's second (hud_every); chat goes at once. */
    struct news news;
    double hud_at;           /* the next HUD second */
    struct connect_slot *connects; /* CONNECT_SLOTS, by hash of the key */
    double refuse_window;    /* start of the current second of refusals */
    int refuse_logged;       /* refusal lines logged in it */
    unsigned long refuse_quiet; /* refusals not logged in it */
};

/* --- small helpers ----------------------------------------------------------- */

static size_t pending(const struct client *c)
{
    return c->len - c->off;
}

static size_t kernel_queued(const struct client *c)
{
    int n = 0;
    if (ioctl(c->fd, SIOCOUTQ, &n) < 0 || n < 0)
        return 0;
    return (size_t)n;
}

/* The connection's smoothed round trip, milliseconds (the kernel's
 * TCP_INFO), or -1 if unknown. */
static double rtt_ms(const struct client *c)
{
    struct tcp_info ti;
    socklen_t len = sizeof ti;
    if (getsockopt(c->fd, IPPROTO_TCP, TCP_INFO, &ti, &len) != 0 ||
        len < sizeof ti)
        return -1;
    return ti.tcpi_rtt / 1000.0;
}

/* Bytes the client sent that the kernel holds, not yet read by us. */
static size_t kernel_unread(const struct client *c)
{
    int n = 0;
    if (ioctl(c->fd, SIOCINQ, &n) < 0 || n < 0)
        return 0;
    return (size_t)n;
}

/* A frame has been sent whole. */
static void note_delivery(struct client *c, double now)
{
    session_sent(&c->s, now);
    c->frames_sent++;
    c->frame_pending = false;
    c->frame_queued = 0;
}

/* --- the output buffer ---------------------------------------------------- */

/* Move the pending bytes to the start of the output buffer. */
static void compact(struct client *c)
{
    if (c->off > 0) {
        memmove(c->out, c->out + c->off, pending(c));
        c->len -= c->off;
        c->off = 0;
    }
}

/* The size of a new output buffer for `need` bytes: an empty buffer gets
 * what it needs (rounded up to OUT_MIN), so the rest of a frame the kernel
 * did not take costs its own size, not the next power of two; one that
 * holds bytes at least doubles, so that many small appends stay cheap. */
static size_t out_size(const struct client *c, size_t need)
{
    size_t want = (need + OUT_MIN - 1) / OUT_MIN * OUT_MIN;
    if (c->len > 0 && want < 2 * c->cap)
        want = 2 * c->cap;
    return want;
}

/* Append n bytes to what is pending, growing the buffer as needed.
 * Returns 0, or -1 (nothing appended) when memory runs out. */
static int out_put(struct client *c, const void *p, size_t n)
{
    if (n == 0)
        return 0;
    compact(c);
    if (c->cap - c->len < n) {
        size_t want = out_size(c, c->len + n);
        unsigned char *b;
        if (c->len == 0) { /* nothing to keep: no copy of the old bytes */
            b = malloc(want);
            if (!b)
                return -1;
            atomic_fetch_add(&c->srv->freed, c->cap);
            free(c->out);
        } else {
            b = realloc(c->out, want);
            if (!b)
                return -1;
        }
        c->out = b;
        c->cap = want;
    }
    memcpy(c->out + c->len, p, n);
    c->len += n;
    return 0;
}

/* The most a client may have pending apart from its goodbye: the frame in
 * flight and --output-cap bytes of telnet replies and such.  The frame as
 * it was made: a window that shrank since does not shrink it (the bound
 * of the new size would close a client for its own earlier frame). */
static size_t out_limit(const struct client *c)
{
    return c->frame_queued + (size_t)c->srv->cfg->output_cap;
}

/* The output buffer is empty: give it back if it grew large. */
static void out_drained(struct client *c)
{
    c->off = c->len = 0;
    if (c->cap > OUT_KEEP_MAX) {
        atomic_fetch_add(&c->srv->freed, c->cap);
        free(c->out);
        c->out = NULL;
        c->cap = 0;
    }
}

/* --- memory ------------------------------------------------------------------ */

/* glibc keeps freed memory for reuse, and frames of a large window (two of
 * 960 KB at 400x200) raise its threshold for giving pages of their own, so
 * after a crowd of large frames has gone (or shrunk) it would hold tens of
 * megabytes for ever.  Give it back once TRIM_BYTES have been freed, or
 * anything at all once the last client has gone; at most every trim_every
 * seconds (a trim walks the heap, and a port scanner would otherwise make
 * an empty server trim for every connection): the tick calls this too, so
 * a trim held back comes a moment later (docs/operations.md, "Sizing"). */
static void trim(struct server *srv)
{
    double now = ev_now(srv->loop);
    size_t freed = atomic_load(&srv->freed);
    if (freed == 0 || now - srv->trimmed_at < trim_every ||
        (srv->nclients > 0 && freed < TRIM_BYTES))
        return;
    malloc_trim(0);
    atomic_store(&srv->freed, 0);
    srv->trimmed_at = now;
}

/* --- closing ----------------------------------------------------------------- */

/* What c's frame holds (freed on a resize and at the end). */
static size_t frame_bytes(const struct client *c)
{
    return (size_t)session_w(&c->s) * (size_t)session_h(&c->s) *
           sizeof(struct cell);
}

static void client_free(struct client *c, const char *reason)
{
    struct server *srv = c->srv;
    /* The reason may live in what is freed here (sshd_conn_why()). */
    char why[SSHD_WHY_MAX];
    snprintf(why, sizeof why, "%s", reason);
    reason = why;
    const struct player *p = world_player(&srv->world, c->s.player);
    char who = p ? p->letter : '-';
    char name[NAME_SIZE] = "";
    if (p)
        snprintf(name, sizeof name, "%s", game_name(&srv->world, c->s.player));
    /* (counted before session_close() frees the frames and zeroes them) */
    size_t bytes = c->cap + frame_bytes(c) +
                   (c->ssh ? SSH_SESSION_BYTES : 0);
    ev_io_stop(c->loop, &c->rio);
    ev_io_stop(c->loop, &c->wio);
    if (c->ssh)
        sshd_conn_free(c->ssh); /* closes the socket, if libssh has not */
    else
        close(c->fd);
    session_close(&c->s, &srv->world);
    if (c->prev)
        c->prev->next = c->next;
    else
        srv->clients = c->next;
    if (c->next)
        c->next->prev = c->prev;
    srv->nclients--;
    double now = ev_now(srv->loop);
    log_limit_end(srv->log, &c->log_size, now);
    log_limit_end(srv->log, &c->log_resize, now);
    log_limit_end(srv->log, &c->log_rate, now);
    log_msg(srv->log, c->quiet && !p ? LOG_DEBUG : LOG_INFO,
            "disconnect %s player=%c reason=\"%s\" seconds=%.1f bytes_in=%llu "
            "bytes_out=%llu frames=%llu renders=%llu clients=%d",
            c->peer, who, reason, now - c->connected,
            (unsigned long long)c->bytes_in, (unsigned long long)c->bytes_out,
            (unsigned long long)c->frames_sent,
            (unsigned long long)c->s.renders, srv->nclients);
    if (!srv->stopping && p)
        news_left(&srv->news, name);
    atomic_fetch_add(&srv->freed, bytes);
    free(c->out);
    free(c);
    trim(srv);
    if (srv->stopping && srv->nclients == 0)
        ev_break(srv->loop, EVBREAK_ALL);
}

static bool flush(struct client *c);
static bool ssh_update(struct client *c);

/* Queue the goodbye (terminal restored, then `line`) and close once it has
 * been sent, or after close_linger seconds at the latest.  Returns false if
 * c is already gone (everything was sent at once). */
static bool client_finish(struct client *c, const char *reason,
                          const char *line)
{
    if (c->closing)
        return true;
    char bye[LINE_MAX_BYTES + ENCODE_SESSION_MAX + 2];
    struct buf b = buf_over(bye, sizeof bye);
    session_goodbye(&c->s, line, &b);
    /* Past any cap: the goodbye is what restores the player's terminal. */
    if (out_put(c, b.data, b.len) < 0) {
        client_free(c, "out of memory");
        return false;
    }
    c->closing = true;
    c->close_reason = reason;
    c->close_by = ev_now(c->srv->loop) + close_linger;
    if (!c->ssh) { /* SSH reads on, for the client's answer to our close */
        ev_io_stop(c->loop, &c->rio);
        c->reading = false;
    }
    return flush(c);
}

/* --- output ------------------------------------------------------------------ */

/* Send what is pending, on c's loop's thread (or on the main thread at the
 * tick, the loops parked); start the write watcher if the kernel is full.
 * Returns 1 once all has left, 0 if the kernel is full, -1 if send()
 * failed (errno; 0 for "send returned 0"). */
static int send_pending(struct client *c)
{
    while (pending(c) > 0) {
        ssize_t n = send(c->fd, c->out + c->off, pending(c), MSG_NOSIGNAL);
        if (n > 0) {
            c->off += (size_t)n;
            c->bytes_out += (uint64_t)n;
            c->queue_bound += (size_t)n;
            c->last_progress = ev_now(c->loop);
            continue;
        }
        if (n < 0 && errno == EINTR)
            continue;
        if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
            ev_io_start(c->loop, &c->wio);
            return 0;
        }
        if (n == 0)
            errno = 0;
        return -1;
    }
    out_drained(c);
    ev_io_stop(c->loop, &c->wio);
    if (c->frame_pending)
        note_delivery(c, ev_now(c->loop));
    return 1;
}

/* On the main thread: send what is pending (send_pending()), and close c
 * on an error or once its goodbye has gone.  Returns false if c was freed. */
static bool flush(struct client *c)
{
    if (c->ssh)
        return ssh_update(c);
    int r = send_pending(c);
    if (r < 0) {
        client_free(c, errno ? strerror(errno) : "send returned 0");
        return false;
    }
    if (r > 0 && c->closing) {
        client_free(c, c->close_reason);
        return false;
    }
    return true;
}

/* On c's loop's thread, not the main one: the connection is over (why, or
 * NULL for strerror(err)).  Its watchers stop; the tick frees it. */
static void client_end(struct client *c, const char *why, int err)
{
    ev_io_stop(c->loop, &c->rio);
    ev_io_stop(c->loop, &c->wio);
    c->reading = false;
    c->ended = true;
    c->end_why = why;
    c->end_errno = err;
}

static void refill_tokens(struct client *c, double now);

static void on_writable(struct ev_loop *loop, ev_io *w, int revents)
{
    (void)revents;
    struct client *c = w->data;
    if (c->ssh) {
        /* libssh holds output.  Its pump may read as well: over the
         * input rate, wait (ssh_update() watches again once the bucket
         * has refilled). */
        refill_tokens(c, ev_now(loop));
        if (c->tokens < 1) {
            ev_io_stop(loop, &c->wio);
            return;
        }
        sshd_conn_pump(c->ssh);
        ssh_update(c);
        return;
    }
    if (loop == c->srv->loop) {
        flush(c);
        return;
    }
    /* On a --threads loop: what the main thread does for an error or a
     * goodbye sent, the tick does. */
    int r = send_pending(c);
    if (r < 0)
        client_end(c, errno ? NULL : "send returned 0", errno);
    else if (r > 0 && c->closing)
        client_end(c, c->close_reason, 0);
}

/* A peer that closed altogether (rather than shut its sending side)
 * answers the next bytes we send with a reset, which housekeeping() then
 * finds (SO_ERROR); its end of input looks the same as a half-close.  So a
 * half-closed client is sent an empty synchronized-output pair, which no
 * terminal shows, when it half-closes and then whenever it has been sent
 * nothing for half_closed_probe seconds: else one that closed while its
 * view stood still would be kept until --idle-timeout.  Only when nothing
 * is pending, so never inside a frame; what the kernel does not take at
 * once is kept like any output, as a part of an escape sequence must not
 * be followed by anything else.  Returns false if c was freed (the send
 * itself may be what finds the reset: it then takes the socket's error,
 * and SO_ERROR no longer shows it). */
static bool probe_peer(struct client *c, double now)
{
    static const char nothing[] = "\x1b[?2026h\x1b[?2026l";
    if (pending(c) > 0)
        return true;
    ssize_t k = send(c->fd, nothing, sizeof nothing - 1,
                     MSG_NOSIGNAL | MSG_DONTWAIT);
    if (k < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) {
        client_free(c, strerror(errno));
        return false;
    }
    if (k <= 0)
        return true; /* the kernel is full: what waits there will do */
    c->bytes_out += (uint64_t)k;
    c->queue_bound += (size_t)k;
    c->last_progress = now;
    if ((size_t)k < sizeof nothing - 1) {
        if (out_put(c, nothing + k, sizeof nothing - 1 - (size_t)k) < 0) {
            client_free(c, "out of memory");
            return false;
        }
        ev_io_start(c->loop, &c->wio);
    }
    return true;
}

/* --- input ------------------------------------------------------------------- */

/* Log when the window size w x h a client asks for (NAWS, the SSH pty)
 * is clamped to the frame limits (once per size asked, and no more than
 * its limiter lets through: sizes that all clamp to one frame size cost no
 * resize and so do not pause reading, and would otherwise be a line per
 * read). */
static void note_size_asked(struct client *c, unsigned w, unsigned h,
                            double now)
{
    if (w == c->asked_w && h == c->asked_h)
        return;
    c->asked_w = w;
    c->asked_h = h;
    if ((int)w != session_w(&c->s) || (int)h != session_h(&c->s))
        log_limited(c->srv->log, &c->log_size, now, LOG_INFO,
                    "size-clamped %s: asked %ux%u, sending %dx%d (limits "
                    "%dx%d..%dx%d)", c->peer, w, h, session_w(&c->s),
                    session_h(&c->s), SESSION_W_MIN, SESSION_H_MIN,
                    SESSION_W_MAX, SESSION_H_MAX);
}

/* Has the client shown it is a terminal: a key, a window size or a
 * terminal type (SSH: its shell on a PTY has started)?  Until then
 * --negotiation-timeout applies. */
static bool arrived(const struct client *c)
{
    if (c->ssh)
        return sshd_conn_started(c->ssh);
    return c->s.keys_pressed > 0 || c->size_known ||
           telnet_ttype(&c->tn)[0] != 0;
}

static void refill_tokens(struct client *c, double now)
{
    double rate = c->srv->cfg->input_rate;
    c->tokens += (now - c->tokens_at) * rate;
    if (c->tokens > rate) /* a burst of at most one second's worth */
        c->tokens = rate;
    c->tokens_at = now;
}

static void refuse_log(struct server *srv, const char *peer,
                       const char *why);
static void proxy_read(struct client *c);

/* The name prompt was answered: the client is a player now.  Its join
 * is logged and announced, and it sees the chat it missed. */
static void joined(struct client *c, double now)
{
    struct server *srv = c->srv;
    const struct player *p = world_player(&srv->world, c->s.player);
    const char *name = game_name(&srv->world, c->s.player);
    if (c->ssh)
        log_msg(srv->log, LOG_INFO, "join %s player=%c name=%s x=%.2f "
                "y=%.2f players=%d via=ssh user=\"%s\"", c->peer, p->letter,
                name, p->x, p->y, srv->world.count, sshd_conn_user(c->ssh));
    else
        log_msg(srv->log, LOG_INFO, "join %s player=%c name=%s x=%.2f "
                "y=%.2f players=%d", c->peer, p->letter, name, p->x, p->y,
                srv->world.count);
    news_joined(&srv->news, name);
    for (int i = 0; i < srv->news.n_history; i++) {
        const struct news_line *h = &srv->news.history[i];
        session_note(&c->s, h->text, h->colour, h->name_len, now + 8.0);
    }
}

/* Player c said something (a line or a few). */
static void chat(struct client *c, double now)
{
    struct server *srv = c->srv;
    const char *name = game_name(&srv->world, c->s.player);
    for (int i = 0; i < session_chats(&c->s); i++)
        if (news_chat(&srv->news, name, c->s.player, session_chat(&c->s, i),
                      now) == 0)
            log_msg(srv->log, LOG_INFO, "chat %s name=%s: %s", c->peer, name,
                    srv->news.history[srv->news.n_history - 1].text +
                        strlen(name) + 2);
}

/* Act on what session_input() or session_tick() said.  Returns false if
 * c was freed (a quit or a refusal leaves it closing otherwise). */
static bool acted(struct client *c, int r, double now)
{
    if (r & SESSION_KEYS)
        c->last_key = now;
    if (r & SESSION_FULL) {
        refuse_log(c->srv, c->peer, "no free place on the map");
        return client_finish(c, "no free place",
                             "w3d: the server is full right now, please "
                             "try again later.");
    }
    if (r & SESSION_JOINED)
        joined(c, now);
    if (r & SESSION_CHAT)
        chat(c, now);
    if (r & SESSION_QUIT)
        return client_finish(c, "quit", "Thanks for playing w3d. Goodbye!");
    return true;
}

/* The window is w x h (NAWS, the SSH pty): the frames follow.  Returns
 * false if c was freed. */
static bool client_resize(struct client *c, unsigned w, unsigned h,
                          double now)
{
    size_t old = frame_bytes(c);
    int r = session_resize(&c->s, (int)w, (int)h);
    if (r == -2) {
        client_free(c, "out of memory");
        return false;
    }
    if (r > 0) {
        c->resizes++;
        atomic_fetch_add(&c->srv->freed, old); /* for malloc_trim */
        log_limited(c->srv->log, &c->log_resize, now, LOG_DEBUG,
                    "resize %s %dx%d", c->peer, session_w(&c->s),
                    session_h(&c->s));
        /* A resize reallocates the frames: at most one per tick, so that
         * a client alternating sizes in small packets cannot make the
         * server spend its time allocating.  The tick resumes reading;
         * reports that arrive meanwhile wait in the kernel, and only the
         * last size counts. */
        ev_io_stop(c->loop, &c->rio);
        c->reading = false;
    }
    note_size_asked(c, w, h, now);
    return true;
}

/* What telnet told: a window size, terminal type names. */
static bool telnet_events(struct client *c, unsigned events, double now)
{
    if (events & TELNET_EV_NAWS)
        c->size_known = true;
    if ((events & TELNET_EV_RESIZE) &&
        !client_resize(c, telnet_width(&c->tn), telnet_height(&c->tn), now))
        return false;
    if (events & TELNET_EV_TTYPE) {
        const char (*names)[TELNET_TTYPE_MAX + 1];
        int n = telnet_ttypes(&c->tn, &names);
        caps_add_name(&c->caps, names[n - 1]);
        session_terminal(&c->s, &c->caps);
        log_msg(c->srv->log, LOG_DEBUG, "ttype %s \"%s\" look=%s", c->peer,
                names[n - 1], look_name(c->s.style.look));
    }
    return true;
}

/* --- the SSH transport ---------------------------------------------------- */

/* What libssh did on c's socket since we last looked: the input rate and
 * the output's progress count its bytes as they count telnet's (bytes on
 * the wire, encryption and all). */
static void ssh_account(struct client *c, double now)
{
    uint64_t in, out;
    sshd_conn_counts(c->ssh, &in, &out);
    if (in > c->bytes_in) {
        c->tokens -= (double)(in - c->bytes_in);
        c->bytes_in = in;
    }
    if (out > c->bytes_out) {
        c->queue_bound += (size_t)(out - c->bytes_out);
        c->bytes_out = out;
        c->last_progress = now;
    }
}

_Static_assert((int)SSHD_DATA_MAX <= (int)SESSION_READ_MAX,
               "ssh.c hands session_input() more than it takes");

/* From inside libssh: what the player typed goes to the session as
 * telnet's data does; what it asks for (quit) waits for ssh_update(). */
static void ssh_typed(void *ctx, const unsigned char *p, size_t n)
{
    struct client *c = ctx;
    c->ssh_bits |= (unsigned)session_input(&c->s, &c->srv->world, p, n,
                                           ev_now(c->srv->loop));
}

/* The window size the pty request or a window-change said, as NAWS does
 * (0: not said, the size stays).  Returns false if c was freed. */
static bool ssh_resize(struct client *c)
{
    int w, h;
    sshd_conn_size(c->ssh, &w, &h);
    if (w <= 0)
        w = session_w(&c->s);
    if (h <= 0)
        h = session_h(&c->s);
    return client_resize(c, (unsigned)w, (unsigned)h, ev_now(c->srv->loop));
}

/* The shell started on a PTY: the terminal type chooses the look by the
 * table telnet's TTYPE uses, the environment refines it, the pty's size is
 * the window's; then the connection becomes a player.  Returns false if c
 * was freed. */
static bool ssh_start(struct client *c)
{
    const char *term = sshd_conn_term(c->ssh);
    if (term[0])
        caps_add_name(&c->caps, term);
    caps_add_env(&c->caps, sshd_conn_env(c->ssh, SSHD_ENV_COLORTERM),
                 sshd_conn_env(c->ssh, SSHD_ENV_LC_ALL),
                 sshd_conn_env(c->ssh, SSHD_ENV_LC_CTYPE),
                 sshd_conn_env(c->ssh, SSHD_ENV_LANG));
    session_terminal(&c->s, &c->caps);
    sshd_name(sshd_conn_user(c->ssh), c->name);
    c->size_known = true;
    if (!ssh_resize(c))
        return false;
    const char *lang = sshd_conn_env(c->ssh, SSHD_ENV_LANG);
    log_msg(c->srv->log, LOG_DEBUG, "pty %s term=\"%s\" size=%dx%d "
            "lang=\"%s\" look=%s", c->peer, term, session_w(&c->s),
            session_h(&c->s), lang ? lang : "", look_name(c->s.style.look));
    session_ask_name(&c->s, c->name);
    sshd_conn_play(c->ssh); /* what was typed meanwhile, then all */
    return true;
}

/* The first few requests a client had refused (exec, sftp, forwarding). */
static void ssh_log_refused(struct client *c)
{
    unsigned n;
    const char *what = sshd_conn_refused(c->ssh, &n);
    if (n <= SSH_REFUSE_LOG_MAX)
        log_msg(c->srv->log, LOG_INFO, "ssh-refuse %s request=\"%s\"%s",
                c->peer, what,
                n == SSH_REFUSE_LOG_MAX ? " (no more logged for it)" : "");
}

/*
 * After libssh ran for c (a pump, a write) and once a tick: act on what
 * happened, move our pending bytes into the channel as far as its window
 * lets them, watch the socket for writing while libssh holds output, and
 * free a closing client once everything has left.  (Calls that may free
 * c come back here through flush(); each says so by returning false.)
 * Returns false if c was freed.
 */
static bool ssh_update(struct client *c)
{
    struct server *srv = c->srv;
    double now = ev_now(srv->loop);
    ssh_account(c, now);
    unsigned ev = sshd_conn_events(c->ssh);
    if (ev & SSHD_EV_GONE) {
        /* (closing: the client has answered our channel close) */
        client_free(c, c->closing ? c->close_reason : sshd_conn_why(c->ssh));
        return false;
    }
    if (ev & SSHD_EV_REFUSED)
        ssh_log_refused(c);
    if (ev & SSHD_EV_EOF)
        log_msg(srv->log, LOG_DEBUG, "eof %s", c->peer);
    if ((ev & SSHD_EV_NO_PTY) && !c->closing) {
        log_msg(srv->log, LOG_INFO, "no-pty %s: a shell without a "
                "terminal, told to use ssh -t", c->peer);
        if (!client_finish(c, "no pty", "w3d: this game needs a terminal: "
                           "connect with `ssh -t`."))
            return false;
    }
    if ((ev & SSHD_EV_SHELL) && !c->closing && !ssh_start(c))
        return false;
    if ((ev & SSHD_EV_RESIZE) && session_joined(&c->s) && !ssh_resize(c))
        return false;
    unsigned bits = c->ssh_bits;
    c->ssh_bits = 0;
    if (!acted(c, (int)bits, now))
        return false;
    while (pending(c) > 0) {
        long k = sshd_conn_write(c->ssh, c->out + c->off, pending(c));
        if (k < 0) {
            client_free(c, sshd_conn_why(c->ssh));
            return false;
        }
        if (k == 0)
            break; /* the window is shut: it opens as the client reads */
        c->off += (size_t)k;
    }
    ssh_account(c, now);
    if (pending(c) == 0) {
        out_drained(c);
        if (c->frame_pending)
            note_delivery(c, now);
    }
    if (c->closing && pending(c) == 0) {
        /* The exit status, EOF and close go out; the client closes in
         * turn (or close_linger ends the wait), so that ssh exits as it
         * does from any shell. */
        bool wait = sshd_conn_end(c->ssh, strcmp(c->close_reason, "quit") ==
                                              0 ? 0 : 1);
        ssh_account(c, now);
        if (!wait && !sshd_conn_busy(c->ssh)) {
            client_free(c, c->close_reason);
            return false;
        }
    }
    refill_tokens(c, now);
    if (sshd_conn_busy(c->ssh) && c->tokens >= 1)
        ev_io_start(c->loop, &c->wio);
    else
        ev_io_stop(c->loop, &c->wio);
    return true;
}

/* The bytes read for c (c->in) into telnet and its session, at the tick
 * (at `now`): read by read, each at the time it came (no later than now);
 * the window takes the last size reported, once (a resize reallocates
 * the frame: at most one per tick, however the reports were split).
 * Returns false if c was freed. */
static bool feed(struct client *c, double now)
{
    struct server *srv = c->srv;
    _Static_assert(sizeof c->in <= SESSION_READ_MAX, "one read's data fits");
    bool resized = false;
    double resized_at = now;
    for (int k = 0; k < c->in_reads && !c->closing; k++) {
        size_t from = k ? c->in_end[k - 1] : 0;
        double at = c->in_at[k] < now ? c->in_at[k] : now;
        bool first = !c->fed;
        c->fed = true;
        unsigned char data[SESSION_READ_MAX];
        unsigned char replies[TELNET_REPLY_MAX(sizeof c->in)];
        struct buf d = buf_over(data, sizeof data);
        struct buf reply = buf_over(replies, sizeof replies);
        unsigned events = 0;
        telnet_feed(&c->tn, c->in + from, c->in_end[k] - from, &d, &reply,
                    &events);
        /* Replies queue behind what is pending.  A client that floods us
         * with requests while never reading our answers runs into the
         * cap. */
        if (reply.len > 0) {
            if (pending(c) + reply.len > out_limit(c)) {
                log_msg(srv->log, LOG_WARN, "output-cap %s: %zu bytes "
                        "pending", c->peer, pending(c));
                client_free(c, "output cap exceeded");
                return false;
            }
            if (out_put(c, reply.data, reply.len) < 0) {
                client_free(c, "out of memory");
                return false;
            }
        }
        if (events & TELNET_EV_RESIZE) {
            resized = true;
            resized_at = at;
        }
        if (!telnet_events(c, events & ~TELNET_EV_RESIZE, at))
            return false;
        if (first)
            session_ask_name(&c->s, NULL); /* a player from its first byte */
        if (!acted(c, session_input(&c->s, &srv->world, d.data, d.len, at),
                   at))
            return false;
    }
    c->in_len = 0;
    c->in_reads = 0;
    if (resized && !c->closing &&
        !client_resize(c, telnet_width(&c->tn), telnet_height(&c->tn),
                       resized_at))
        return false;
    return c->closing || pending(c) == 0 || flush(c);
}

/* At the tick, in client order: what c's loop read since the last one
 * (docs/architecture.md, "Threads").  Returns false if c was freed. */
static bool take_input(struct client *c, double now)
{
    struct server *srv = c->srv;
    if (c->flood_new) {
        c->flood_new = false;
        log_limited(srv->log, &c->log_rate, now, LOG_WARN,
                    "input-rate %s: over %d bytes/s, reads paused", c->peer,
                    srv->cfg->input_rate);
    }
    if (c->ssh || c->proxy_wait)
        return true; /* (read as they come, on the main loop) */
    if (c->in_reads > 0 && !c->closing && !feed(c, now))
        return false;
    if (c->in_errno) {
        client_free(c, strerror(c->in_errno));
        return false;
    }
    if (c->in_eof && !c->half_closed) {
        /* The client shut its sending side (nc -N, scripts) or closed:
         * keep sending until it closes or a timeout ends it.  One that
         * never sent a byte was never a player: just close. */
        if (c->bytes_in == 0) {
            client_free(c, "closed by peer");
            return false;
        }
        c->half_closed = true;
        log_msg(srv->log, LOG_DEBUG, "half-closed %s", c->peer);
        return probe_peer(c, now);
    }
    return true;
}

/* From its first tick on, c is read and written by one of the --threads
 * loops, taken in turn (the main one among them); with the other loops
 * parked, its watchers move there. */
static void take_loop(struct server *srv, struct client *c)
{
    if (c->owned || c->ssh || c->proxy_wait)
        return;
    c->owned = true;
    int k = srv->next_loop;
    srv->next_loop = (k + 1) % pool_threads(srv->pool);
    log_msg(srv->log, LOG_DEBUG, "owner %s loop=%d", c->peer, k);
    if (k == 0)
        return;
    bool r = ev_is_active(&c->rio), w = ev_is_active(&c->wio);
    ev_io_stop(c->loop, &c->rio);
    ev_io_stop(c->loop, &c->wio);
    c->loop = pool_loop(srv->pool, k);
    if (r)
        ev_io_start(c->loop, &c->rio);
    if (w)
        ev_io_start(c->loop, &c->wio);
}

/* c is readable, on its loop's thread: a telnet client's bytes gather in
 * c->in for the tick (take_input()); the PROXY header and SSH, on the
 * main loop, are read and acted on at once. */
static void on_readable(struct ev_loop *loop, ev_io *w, int revents)
{
    (void)revents;
    struct client *c = w->data;
    double now = ev_now(loop);
    if (c->proxy_wait) {
        proxy_read(c); /* --proxy-protocol: its header first */
        return;
    }
    refill_tokens(c, now);
    if (c->tokens < 1) {
        /* Over the input rate: leave the bytes in the kernel (TCP slows the
         * sender down) and read again once the tick sees tokens.  If that
         * goes on for --input-flood-timeout, housekeeping() closes c. */
        ev_io_stop(loop, &c->rio);
        c->reading = false;
        if (!c->flooding) {
            c->flooding = c->flood_new = true;
            c->flood_since = now;
        }
        return;
    }
    if (c->ssh) {
        sshd_conn_pump(c->ssh); /* reads at most one 4 KiB buffer */
        ssh_update(c);
        return;
    }
    size_t room = sizeof c->in - c->in_len;
    if (room == 0 || c->in_reads == IN_READS) {
        /* A tick's worth read: the rest waits in the kernel for the tick
         * to take these (it starts reading again). */
        ev_io_stop(loop, &c->rio);
        c->reading = false;
        return;
    }
    size_t want = room < (size_t)c->tokens ? room : (size_t)c->tokens;
    ssize_t n = recv(c->fd, c->in + c->in_len, want, 0);
    if (n == 0 || (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK &&
                   errno != EINTR)) {
        ev_io_stop(loop, &c->rio);
        c->reading = false;
        if (n == 0)
            c->in_eof = true;
        else
            c->in_errno = errno;
        return;
    }
    if (n < 0)
        return;
    c->in_len += (size_t)n;
    c->in_end[c->in_reads] = c->in_len;
    c->in_at[c->in_reads++] = now;
    c->bytes_in += (uint64_t)n;
    c->tokens -= (double)n;
    if ((size_t)n < want)
        c->flooding = false; /* the kernel had less than we could take */
}

/* --- accepting --------------------------------------------------------------- */

/* Log the refusals held back in the second that ended, if any. */
static void refuse_log_roll(struct server *srv, double now)
{
    if (now - srv->refuse_window < 1.0)
        return;
    if (srv->refuse_quiet > 0)
        log_msg(srv->log, LOG_WARN,
                "refuse: %lu more connections refused, not logged one by one",
                srv->refuse_quiet);
    srv->refuse_window = now;
    srv->refuse_logged = 0;
    srv->refuse_quiet = 0;
}

/* Keep refused SSH socket fd (shut for writing) for its client to read
 * why: it sent its identification line at once, and closing with that
 * unread would reset the connection before the client has read ours. */
static void linger(struct server *srv, int fd)
{
    shutdown(fd, SHUT_WR);
    if (srv->nlinger == LINGER_MAX || srv->spare_fd < 0) {
        close(fd); /* best effort when crowded or short of descriptors */
        return;
    }
    srv->linger[srv->nlinger].fd = fd;
    srv->linger[srv->nlinger].until = ev_now(srv->loop) + refuse_linger;
    srv->nlinger++;
}

/* Each tick: drop what lingering sockets received; close those whose
 * client closed, or that had their time. */
static void linger_tick(struct server *srv, double now)
{
    for (int i = 0; i < srv->nlinger;) {
        struct lingering *l = &srv->linger[i];
        char junk[512];
        ssize_t n = 1;
        for (int k = 0; k < LINGER_READS && n > 0; k++)
            n = recv(l->fd, junk, sizeof junk, MSG_DONTWAIT);
        bool waiting = n > 0 || (n < 0 && (errno == EAGAIN ||
                                           errno == EWOULDBLOCK ||
                                           errno == EINTR));
        if (waiting && now < l->until) {
            i++;
            continue;
        }
        close(l->fd);
        *l = srv->linger[--srv->nlinger];
    }
}

/* A "refuse" line, within REFUSE_LOG_MAX per second. */
static void refuse_log(struct server *srv, const char *peer, const char *why)
{
    refuse_log_roll(srv, ev_now(srv->loop));
    if (srv->refuse_logged < REFUSE_LOG_MAX) {
        srv->refuse_logged++;
        log_msg(srv->log, LOG_WARN, "refuse %s reason=\"%s\" clients=%d", peer,
                why, srv->nclients);
    } else {
        srv->refuse_quiet++;
    }
}

/* Turn a connection away with one line (SSH: in a DISCONNECT message,
 * which ssh shows) and close it. */
static void refuse(struct server *srv, int fd, bool ssh, const char *peer,
                   const char *why, const char *line)
{
    if (ssh) {
        unsigned char b[SSHD_REFUSAL_MAX];
        size_t len = sshd_refusal(line, b, sizeof b);
        ssize_t n = send(fd, b, len, MSG_NOSIGNAL | MSG_DONTWAIT);
        (void)n;
        linger(srv, fd);
    } else {
        ssize_t n = send(fd, line, strlen(line), MSG_NOSIGNAL | MSG_DONTWAIT);
        (void)n; /* best effort: the connection is closed either way */
        close(fd);
    }
    refuse_log(srv, peer, why);
}

static void format_peer(const struct sockaddr_storage *sa, char *ip,
                        size_t iplen, char *peer, size_t peerlen)
{
    char port[8] = "?";
    if (getnameinfo((const struct sockaddr *)sa, sizeof *sa, ip,
                    (socklen_t)iplen, port, sizeof port,
                    NI_NUMERICHOST | NI_NUMERICSERV) != 0)
        snprintf(ip, iplen, "?");
    /* Show IPv4 clients of a dual-stack socket as plain IPv4. */
    if (strncmp(ip, "::ffff:", 7) == 0 && strchr(ip + 7, '.'))
        memmove(ip, ip + 7, strlen(ip + 7) + 1);
    snprintf(peer, peerlen, "%s %s", ip, port);
}

/* What --max-per-ip counts: an IPv4 address (also one mapped into IPv6),
 * or the /64 of an IPv6 address, since one IPv6 host usually has a whole
 * /64 to pick addresses from. */
static size_t ip_key(const struct sockaddr_storage *sa,
                     unsigned char key[IPKEY_MAX])
{
    if (sa->ss_family == AF_INET) {
        const struct sockaddr_in *v4 = (const struct sockaddr_in *)sa;
        memcpy(key, &v4->sin_addr, 4);
        return 4;
    }
    if (sa->ss_family == AF_INET6) {
        const struct sockaddr_in6 *v6 = (const struct sockaddr_in6 *)sa;
        if (IN6_IS_ADDR_V4MAPPED(&v6->sin6_addr)) {
            memcpy(key, v6->sin6_addr.s6_addr + 12, 4);
            return 4;
        }
        key[0] = 6; /* never equal to an IPv4 key: lengths differ */
        memcpy(key + 1, v6->sin6_addr.s6_addr, IPV6_PREFIX_BYTES);
        return 1 + IPV6_PREFIX_BYTES;
    }
    return 0;
}

/* 127.0.0.1 or ::1 (also 127.0.0.1 as a mapped IPv4 address): exactly the
 * machine's own default loopback address, not all of 127.0.0.0/8, so that
 * tests can connect from 127.0.0.2 and be treated like anyone else. */
static bool is_loopback(const struct sockaddr_storage *sa)
{
    static const unsigned char v4[4] = {127, 0, 0, 1};
    if (sa->ss_family == AF_INET)
        return memcmp(&((const struct sockaddr_in *)sa)->sin_addr, v4,
                      sizeof v4) == 0;
    if (sa->ss_family == AF_INET6) {
        const struct in6_addr *a = &((const struct sockaddr_in6 *)sa)->sin6_addr;
        return IN6_IS_ADDR_LOOPBACK(a) ||
               (IN6_IS_ADDR_V4MAPPED(a) &&
                memcmp(a->s6_addr + 12, v4, sizeof v4) == 0);
    }
    return false;
}

static int count_ip(const struct server *srv, const unsigned char *key,
                    size_t len)
{
    int n = 0;
    for (const struct client *c = srv->clients; c; c = c->next)
        n += c->ipkey_len == len && memcmp(c->ipkey, key, len) == 0;
    return n;
}

/* May this address open another connection now (--connect-rate)?  One
 * token bucket per address in a fixed table: an address that collides
 * with another takes its slot over and starts with a full bucket, so the
 * table fails open and never grows.  (127.0.0.1 and ::1 are exempt, see
 * add_client: local programs such as tests and load generators connect in
 * bursts, and whoever is on the machine can load it anyway.) */
static bool connect_allowed(struct server *srv, const unsigned char *key,
                            size_t len)
{
    int rate = srv->cfg->connect_rate;
    if (rate <= 0 || len == 0 || !srv->connects)
        return true;
    uint32_t h = 2166136261u; /* FNV-1a */
    for (size_t i = 0; i < len; i++)
        h = (h ^ key[i]) * 16777619u;
    struct connect_slot *sl = &srv->connects[h % CONNECT_SLOTS];
    double now = ev_now(srv->loop), cap = (double)rate * CONNECT_BURST;
    if (sl->len != len || memcmp(sl->key, key, len) != 0) {
        memcpy(sl->key, key, len);
        sl->len = len;
        sl->tokens = cap;
        sl->at = now;
    }
    sl->tokens += (now - sl->at) * rate;
    if (sl->tokens > cap)
        sl->tokens = cap;
    sl->at = now;
    if (sl->tokens < 1)
        return false;
    sl->tokens -= 1;
    return true;
}

/* Do the per-address limits (--connect-rate, --max-per-ip) let a new
 * connection from sa, whose ip_key() is key, in?  NULL if they do, else
 * why not (for the log), and *line is what it is told. */
static const char *admit(struct server *srv, const struct sockaddr_storage *sa,
                         const unsigned char *key, size_t keylen,
                         const char **line)
{
    const struct config *cfg = srv->cfg;
    if (!is_loopback(sa) && !connect_allowed(srv, key, keylen)) {
        *line = "w3d: too many new connections from your address, please "
                "wait a moment.\r\n";
        return "connecting too often from this address";
    }
    if (cfg->max_per_ip > 0 && keylen > 0 &&
        count_ip(srv, key, keylen) >= cfg->max_per_ip) {
        *line = "w3d: too many connections from your address.\r\n";
        return "too many connections from this address";
    }
    return NULL;
}

/* What a connection that cannot be let in for lack of room is told. */
static const char full_line[] =
    "w3d: the server is full right now, please try again later.\r\n";

/* The spare descriptor, held in reserve for refusing politely when
 * descriptors run out (refuse_without_descriptors); taken again if it was
 * given up. */
static void take_spare(struct server *srv)
{
    if (srv->spare_fd < 0)
        srv->spare_fd = open("/dev/null", O_RDONLY | O_CLOEXEC);
}

/* Queue telnet's opening requests for c.  Returns 0 or -1 (out of
 * memory). */
static int telnet_start_out(struct client *c)
{
    unsigned char start[TELNET_START_LEN];
    struct buf b = buf_over(start, sizeof start);
    telnet_start(&c->tn, &b);
    return out_put(c, b.data, b.len);
}

static void add_client(struct server *srv, int fd,
                       const struct sockaddr_storage *sa, bool ssh)
{
    const struct config *cfg = srv->cfg;
    char ip[INET6_ADDRSTRLEN], peer[PEER_MAX];
    unsigned char key[IPKEY_MAX];
    format_peer(sa, ip, sizeof ip, peer, sizeof peer);
    size_t keylen = ip_key(sa, key);
    if (srv->nclients >= cfg->max_clients) {
        refuse(srv, fd, ssh, peer, "server full", full_line);
        return;
    }
    /* Behind a balancer (--proxy-protocol, telnet's port) every
     * connection comes from its address: the per-address limits wait for
     * the client's own, in the header (proxy_done). */
    bool proxied = cfg->proxy_protocol && !ssh;
    const char *line = NULL;
    const char *why = proxied ? NULL : admit(srv, sa, key, keylen, &line);
    if (why) {
        refuse(srv, fd, ssh, peer, why, line);
        return;
    }
    int one = 1;
    setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);

    struct client *c = calloc(1, sizeof *c);
    if (!c || session_open(&c->s, cfg->look_max) < 0) {
        free(c);
        refuse(srv, fd, ssh, peer, "out of memory", "w3d: server error.\r\n");
        return;
    }
    c->srv = srv;
    telnet_init(&c->tn);
    caps_init(&c->caps);
    if (ssh) {
        /* libssh takes the socket (and closes it if this fails). */
        c->ssh = sshd_conn_new(srv->ssh_host, fd, ssh_typed, c);
        if (!c->ssh) {
            session_close(&c->s, NULL);
            free(c);
            refuse_log(srv, peer, "out of memory");
            return;
        }
    } else if (proxied) {
        c->proxy_wait = c->quiet = true; /* nothing sent until its header */
    } else if (telnet_start_out(c) < 0) {
        session_close(&c->s, NULL);
        free(c);
        refuse(srv, fd, ssh, peer, "out of memory", "w3d: server error.\r\n");
        return;
    }
    c->fd = fd;
    if (!proxied) {
        memcpy(c->ipkey, key, keylen);
        c->ipkey_len = keylen;
    }
    snprintf(c->peer, sizeof c->peer, "%s", peer);
    double now = ev_now(srv->loop);
    c->connected = c->last_key = c->last_progress = c->tokens_at = now;
    c->tokens = cfg->input_rate;
    log_limit_init(&c->log_size, "size-clamped", c->peer);
    log_limit_init(&c->log_resize, "resize", c->peer);
    log_limit_init(&c->log_rate, "input-rate", c->peer);
    c->asked_w = TELNET_DEFAULT_WIDTH;
    c->asked_h = TELNET_DEFAULT_HEIGHT;
    ev_io_init(&c->rio, on_readable, fd, EV_READ);
    ev_io_init(&c->wio, on_writable, fd, EV_WRITE);
    c->rio.data = c->wio.data = c;
    c->loop = srv->loop; /* (its own from the first tick on: take_loop()) */
    ev_io_start(c->loop, &c->rio);
    c->reading = true;
    c->next = srv->clients;
    if (c->next)
        c->next->prev = c;
    srv->clients = c;
    srv->nclients++;
    log_msg(srv->log, c->quiet ? LOG_DEBUG : LOG_INFO, "connect %s clients=%d%s",
            peer, srv->nclients, ssh ? " via=ssh" : "");
    flush(c);
}

/* --- the PROXY header (--proxy-protocol) ----------------------------------- */

/* What a connection that does not open with a valid header is told: it
 * reached a server that takes players from a balancer only. */
static const char proxy_line[] =
    "w3d: this server takes players through its load balancer only.\r\n";

/* Close c, not let in by its header; logged as a refusal of peer (so
 * within REFUSE_LOG_MAX lines a second, however many come), with its
 * reason's double quotes made single for the log's reason="...". */
static void proxy_refuse(struct client *c, const char *peer, const char *why,
                         const char *line)
{
    struct server *srv = c->srv;
    char who[PEER_MAX], reason[160];
    snprintf(who, sizeof who, "%s", peer);
    snprintf(reason, sizeof reason, "%s", why);
    for (char *q = reason; (q = strchr(q, '"')) != NULL;)
        *q = '\'';
    ssize_t n = send(c->fd, line, strlen(line), MSG_NOSIGNAL | MSG_DONTWAIT);
    (void)n; /* best effort: it is closed either way */
    client_free(c, reason); /* (quiet: at debug) */
    refuse_log(srv, who, reason);
}

/* A whole header of hlen bytes, saying *pi, has arrived. */
static void proxy_done(struct client *c, const struct proxy_info *pi,
                       size_t hlen)
{
    struct server *srv = c->srv;
    if (pi->local) {
        /* No client behind it: HAProxy's health checks (v2 LOCAL; v1
         * UNKNOWN), or a family that is not TCP.  Never a player, and not
         * worth more than a debug line every few seconds. */
        log_msg(srv->log, LOG_DEBUG,
                "health-check %s: PROXY v%d header without a client address",
                c->peer, pi->version);
        client_free(c, "health check");
        return;
    }
    char ip[INET6_ADDRSTRLEN], peer[PEER_MAX], via[PEER_MAX];
    unsigned char key[IPKEY_MAX];
    format_peer(&pi->src, ip, sizeof ip, peer, sizeof peer);
    size_t keylen = ip_key(&pi->src, key);
    /* A header that names this very connection (its source is our peer,
     * port and all) relays nobody: HAProxy's health checks with
     * send-proxy (v1) say that, where v2's are LOCAL.  It is the
     * balancer's own connection: not limited (the balancer never is) and
     * not announced, only a player if it sends a byte. */
    bool self = strcmp(peer, c->peer) == 0;
    const char *line = NULL;
    const char *why = self ? NULL : admit(srv, &pi->src, key, keylen, &line);
    if (why) {
        proxy_refuse(c, peer, why, line);
        return;
    }
    /* From here on it is the client at its own address. */
    snprintf(via, sizeof via, "%s", c->peer);
    snprintf(c->peer, sizeof c->peer, "%s", peer);
    memcpy(c->ipkey, key, keylen);
    c->ipkey_len = keylen;
    c->proxy_wait = false;
    c->quiet = self;
    if (telnet_start_out(c) < 0) {
        client_free(c, "out of memory");
        return;
    }
    if (self)
        log_msg(srv->log, LOG_DEBUG,
                "health-check %s: the PROXY v%d header names this connection "
                "itself", peer, pi->version);
    else
        log_msg(srv->log, LOG_INFO, "connect %s via=\"%s\" clients=%d", peer,
                via, srv->nclients);
    /* The client's first bytes may have come with the header: they wait
     * for the tick as any read's (and may overdraw the input-rate bucket,
     * which then refills first). */
    c->in_len -= hlen;
    memmove(c->in, c->in + hlen, c->in_len);
    if (c->in_len > 0) {
        c->in_end[0] = c->in_len;
        c->in_at[0] = ev_now(srv->loop);
        c->in_reads = 1;
    }
    c->bytes_in += c->in_len;
    c->tokens -= (double)c->in_len;
    flush(c);
}

/* The connection is readable while its header is incomplete: read and
 * parse what has come.  The parser decides within sizeof c->in bytes, so
 * the buffer never fills up without an answer. */
static void proxy_read(struct client *c)
{
    ssize_t n = recv(c->fd, c->in + c->in_len, sizeof c->in - c->in_len, 0);
    if (n < 0) {
        if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR)
            client_free(c, strerror(errno));
        return;
    }
    if (n == 0) {
        /* Closed: without a byte, a bare TCP health check or a port
         * scanner (a debug line); in the middle of a header, a refusal. */
        if (c->in_len == 0)
            client_free(c, "closed by peer");
        else
            proxy_refuse(c, c->peer, "PROXY header cut short", proxy_line);
        return;
    }
    c->in_len += (size_t)n;
    struct proxy_info pi;
    int r = proxy_parse(c->in, c->in_len, &pi);
    if (r < 0)
        proxy_refuse(c, c->peer, proxy_strerror(r), proxy_line);
    else if (r > 0)
        proxy_done(c, &pi, (size_t)r);
}

/* Out of descriptors: give the spare one up for a moment to accept the
 * oldest waiting connection and refuse it politely, then take it back.
 * (Linux reports EMFILE before it looks for a waiting connection, so
 * there may be none.)  Returns 1 if one was refused, 0 if none was
 * waiting, -1 if this was not possible. */
static int refuse_without_descriptors(struct server *srv, int lfd, bool ssh,
                                      int err)
{
    if (srv->spare_fd < 0)
        return -1;
    close(srv->spare_fd);
    srv->spare_fd = -1;
    struct sockaddr_storage sa;
    socklen_t len = sizeof sa;
    int fd = accept4(lfd, (struct sockaddr *)&sa, &len,
                     SOCK_NONBLOCK | SOCK_CLOEXEC);
    int again = fd < 0 && (errno == EAGAIN || errno == EWOULDBLOCK);
    if (fd >= 0) {
        char ip[INET6_ADDRSTRLEN], peer[PEER_MAX], why[96];
        format_peer(&sa, ip, sizeof ip, peer, sizeof peer);
        snprintf(why, sizeof why, "out of descriptors (%s)", strerror(err));
        refuse(srv, fd, ssh, peer, why, full_line); /* no lingering now */
    }
    take_spare(srv);
    return fd >= 0 ? 1 : again ? 0 : -1;
}

static void on_accept(struct ev_loop *loop, ev_io *w, int revents)
{
    (void)revents;
    struct server *srv = w->data;
    bool ssh = w == &srv->ssh_accept_w; /* else telnet's */
    for (int i = 0; i < ACCEPT_BATCH; i++) {
        struct sockaddr_storage sa;
        socklen_t len = sizeof sa;
        int fd = accept4(w->fd, (struct sockaddr *)&sa, &len,
                         SOCK_NONBLOCK | SOCK_CLOEXEC);
        if (fd >= 0) {
            add_client(srv, fd, &sa, ssh);
            continue;
        }
        int err = errno;
        if (err == EINTR || err == ECONNABORTED)
            continue;
        if (err == EAGAIN || err == EWOULDBLOCK)
            return;
        if (err == EMFILE || err == ENFILE) {
            int r = refuse_without_descriptors(srv, w->fd, ssh, err);
            if (r > 0)
                continue;
            if (r == 0)
                return;
        }
        /* Out of memory, or no spare descriptor: stop accepting for a
         * while rather than spin on a listener that stays readable. */
        log_msg(srv->log, LOG_WARN,
                "accept: %s; pausing new connections for %.1f s (clients=%d)",
                strerror(err), accept_retry, srv->nclients);
        ev_io_stop(loop, &srv->accept_w);
        ev_io_stop(loop, &srv->ssh_accept_w);
        ev_timer_set(&srv->retry_w, accept_retry, 0);
        ev_timer_start(loop, &srv->retry_w);
        return;
    }
    /* More may be waiting: the watcher is level-triggered and comes back
     * after this turn of the loop has run the tick and the clients. */
}

static void on_accept_retry(struct ev_loop *loop, ev_timer *w, int revents)
{
    (void)revents;
    struct server *srv = w->data;
    take_spare(srv);
    ev_io_start(loop, &srv->accept_w);
    on_accept(loop, &srv->accept_w, EV_READ);
    if (srv->ssh_lfd >= 0 && !ev_is_active(&srv->retry_w)) {
        ev_io_start(loop, &srv->ssh_accept_w);
        on_accept(loop, &srv->ssh_accept_w, EV_READ);
    }
}

/* --- the tick ------------------------------------------------------------------ */

/* The kernel's queue for c, checked when what we sent since the last look
 * could have filled it (a system call otherwise saved); updates the
 * blocked state and counts a shrinking queue as output progress. */
static void check_queue(struct client *c, double now)
{
    size_t queued = c->queue_bound;
    if (queued > OUTQ_READY_MAX)
        queued = c->queue_bound = kernel_queued(c);
    if (queued > OUTQ_READY_MAX) {
        if (!c->blocked || queued < c->last_queued)
            c->last_progress = now;
        c->blocked = true;
        c->last_queued = queued;
    } else {
        if (c->blocked)
            c->last_progress = now; /* it read what was held back */
        c->blocked = false;
    }
}

/* Timeouts, paused reads, the start of a new client; true if c is still
 * open. */
static bool housekeeping(struct client *c, double now)
{
    const struct config *cfg = c->srv->cfg;
    char line[LINE_MAX_BYTES];
    /* Held-back lines are counted in the log once their interval ends,
     * not only at the client's next line of that kind. */
    log_limit_roll(c->srv->log, &c->log_size, now);
    log_limit_roll(c->srv->log, &c->log_resize, now);
    log_limit_roll(c->srv->log, &c->log_rate, now);
    if (c->proxy_wait) {
        if (now - c->connected <= proxy_timeout)
            return true;
        snprintf(line, sizeof line, "no PROXY header within %.0f s",
                 proxy_timeout);
        proxy_refuse(c, c->peer, line, proxy_line);
        return false;
    }
    if (c->closing) {
        if (now > c->close_by) {
            client_free(c, c->close_reason);
            return false;
        }
        return c->ssh ? ssh_update(c) : true;
    }
    if (c->half_closed) {
        int err = 0;
        socklen_t len = sizeof err;
        if (getsockopt(c->fd, SOL_SOCKET, SO_ERROR, &err, &len) == 0 && err) {
            client_free(c, "closed by peer");
            return false;
        }
        if (!c->blocked && now - c->last_progress >= half_closed_probe &&
            !probe_peer(c, now))
            return false;
    }
    /* Kept up to date whether or not the client's view changes: one that
     * has read everything is never stalled. */
    if (c->blocked || c->queue_bound > OUTQ_READY_MAX)
        check_queue(c, now);
    if ((pending(c) > 0 || c->blocked || (c->ssh && sshd_conn_busy(c->ssh))) &&
        now - c->last_progress > cfg->stall_timeout) {
        log_msg(c->srv->log, LOG_WARN,
                "stall %s: no output progress for %.1f s (%zu bytes unsent, "
                "%zu in the kernel)", c->peer, now - c->last_progress,
                pending(c), kernel_queued(c));
        client_free(c, "output stalled");
        return false;
    }
    if (cfg->negotiation_timeout > 0 && !arrived(c) &&
        now - c->connected > cfg->negotiation_timeout && c->ssh) {
        log_msg(c->srv->log, LOG_WARN,
                "negotiation-timeout %s: ssh handshake still at %s after "
                "%.1f s (%llu bytes received)", c->peer,
                sshd_conn_stage(c->ssh), now - c->connected,
                (unsigned long long)c->bytes_in);
        snprintf(line, sizeof line,
                 "w3d: no shell on a terminal after %.0f seconds. Goodbye.",
                 cfg->negotiation_timeout);
        return client_finish(c, "negotiation timeout", line);
    }
    if (cfg->negotiation_timeout > 0 && !arrived(c) &&
        now - c->connected > cfg->negotiation_timeout) {
        log_msg(c->srv->log, LOG_WARN,
                "negotiation-timeout %s: no key, window size or terminal "
                "type in %.1f s (%llu bytes received)", c->peer,
                now - c->connected, (unsigned long long)c->bytes_in);
        snprintf(line, sizeof line,
                 "w3d: no key or window size received for %.0f seconds. "
                 "Goodbye.", cfg->negotiation_timeout);
        return client_finish(c, "negotiation timeout", line);
    }
    if (!c->ssh && !c->hinted && c->bytes_in == 0 &&
        now - c->connected > enter_hint_after) {
        /* Telnet answers at once; netcat sends nothing until Enter. */
        static const char hint[] = "w3d: press Enter to join the game.\r\n";
        c->hinted = true;
        if (out_put(c, hint, sizeof hint - 1) < 0) {
            client_free(c, "out of memory");
            return false;
        }
        if (!flush(c))
            return false;
    }
    /* (SSH: the pty request, before the shell, said both.) */
    if (session_started(&c->s) && !c->s.ready &&
        (c->ssh ||
         ((c->size_known || now - c->connected >= negotiation_grace) &&
          (telnet_ttype_done(&c->tn) || now - c->connected >= ttype_grace))))
        session_ready(&c->s);
    if (c->flooding && kernel_unread(c) == 0)
        c->flooding = false; /* it stopped: everything has been read */
    if (cfg->input_flood_timeout > 0 && c->flooding &&
        now - c->flood_since > cfg->input_flood_timeout) {
        log_msg(c->srv->log, LOG_WARN,
                "input-flood %s: over %d bytes/s for %.1f s (%llu bytes "
                "read)", c->peer, cfg->input_rate, now - c->flood_since,
                (unsigned long long)c->bytes_in);
        return client_finish(c, "input flood",
                             "w3d: too much input, closing. Goodbye.");
    }
    if (cfg->idle_timeout > 0 && now - c->last_key > cfg->idle_timeout) {
        log_msg(c->srv->log, LOG_INFO, "idle-timeout %s: no key for %.1f s",
                c->peer, now - c->last_key);
        snprintf(line, sizeof line,
                 "w3d: no key for %.0f seconds, see you next time.",
                 cfg->idle_timeout);
        return client_finish(c, "idle timeout", line);
    }
    if (!c->reading && !c->half_closed) {
        refill_tokens(c, now);
        if (c->tokens >= 1) {
            ev_io_start(c->loop, &c->rio);
            c->reading = true;
        }
    }
    /* SSH: what arrived during writes, and the write watcher. */
    return c->ssh ? ssh_update(c) : true;
}

/* Make c's frame of the tick against env into scratch (a frame worker's,
 * cap bytes) and send it; what the kernel does not take is kept in c's own
 * buffer (c has nothing else pending).  On any worker thread: touches
 * only c and what env shows, read-only (no loop, no log, no other
 * client), and leaves in c->fate what frame_done() is to do on the main
 * thread.  An SSH client's frame waits in its buffer: libssh is used on
 * the main thread only. */
static void frame_make(struct client *c, const struct session_env *env,
                       unsigned char *scratch, size_t cap)
{
    c->fate = FRAME_NONE;
    struct buf b = buf_over(scratch, cap);
    if (session_frame(&c->s, env, &b) < 0 || b.len == 0)
        return;
    c->frame_pending = true;
    c->fate = FRAME_FAILED;
    c->fail_why = "out of memory";
    if (c->ssh) {
        if (out_put(c, b.data, b.len) == 0)
            c->fate = FRAME_SSH;
        return;
    }
    size_t sent = 0;
    while (sent < b.len) {
        ssize_t k = send(c->fd, b.data + sent, b.len - sent, MSG_NOSIGNAL);
        if (k > 0) {
            sent += (size_t)k;
            c->bytes_out += (uint64_t)k;
            c->queue_bound += (size_t)k;
            c->last_progress = env->now;
            continue;
        }
        if (k < 0 && errno == EINTR)
            continue;
        if (k < 0 && (errno == EAGAIN || errno == EWOULDBLOCK))
            break;
        c->fail_errno = k < 0 ? errno : 0;
        c->fail_why = k < 0 ? NULL : "send returned 0";
        return;
    }
    if (sent == b.len) {
        c->fate = FRAME_SENT;
        return;
    }
    if (out_put(c, b.data + sent, b.len - sent) < 0)
        return;
    c->frame_queued = b.len - sent;
    c->fate = FRAME_QUEUED;
}

/* On the main thread, after frame_make(): what c's frame needs of the
 * loop, libssh and the log.  Returns false if c was freed. */
static bool frame_done(struct client *c, double now)
{
    enum frame_fate fate = c->fate;
    c->fate = FRAME_NONE;
    switch (fate) {
    case FRAME_NONE:
        return true;
    case FRAME_SENT:
        note_delivery(c, now);
        return true;
    case FRAME_QUEUED:
        ev_io_start(c->loop, &c->wio);
        return true;
    case FRAME_SSH:
        return ssh_update(c); /* into the channel, as far as it takes */
    case FRAME_FAILED:
        break;
    }
    client_free(c, c->fail_why ? c->fail_why : strerror(c->fail_errno));
    return false;
}

/* Does c get a frame this tick?  Its housekeeping, HUD refresh and the
 * checks of whether a frame may go and would show anything new, on the
 * main thread; false also if c was freed. */
static bool frame_due(struct client *c, const struct session_env *env,
                      bool hud_second, double now)
{
    if (!housekeeping(c, now))
        return false;
    if (hud_second && session_joined(&c->s))
        session_refresh(&c->s, env, rtt_ms(c));
    /* Latest frame wins: a frame only once the previous one has left our
     * buffer, and only if something it shows changed. */
    if (c->closing || pending(c) > 0 ||
        (c->ssh && sshd_conn_busy(c->ssh)) || !session_dirty(&c->s, env))
        return false;
    /* The kernel still holds a lot for this client: it is reading slowly,
     * so skip this frame rather than queue behind it. */
    check_queue(c, now);
    return !c->blocked;
}

/* A pool job: the batch's client `item`, on frame worker `worker`. */
static void frame_job(void *ctx, int worker, int item)
{
    struct server *srv = ctx;
    struct frame_seat *seat = &srv->seats[worker];
    struct session_env env = *srv->env;
    env.sprites = seat->sprites;
    env.scratch = &seat->draw;
    frame_make(srv->batch[item], &env, seat->scratch, srv->scratch_cap);
}

/* Add c to the tick's batch; false if there is no room (no memory). */
static bool batch_add(struct server *srv, struct client *c)
{
    if (srv->nbatch == srv->batch_cap) {
        int cap = srv->batch_cap ? 2 * srv->batch_cap : 64;
        struct client **b = realloc(srv->batch, (size_t)cap * sizeof *b);
        if (!b)
            return false;
        srv->batch = b;
        srv->batch_cap = cap;
    }
    srv->batch[srv->nbatch++] = c;
    return true;
}

static void on_tick(struct ev_loop *loop, ev_timer *w, int revents)
{
    (void)revents;
    struct server *srv = w->data;
    double now = ev_now(loop);
    /* The other loops park: everything is this thread's until the end of
     * the tick.  What they read and what ended there is taken first, in
     * client order, as keys always reach the world (docs/architecture.md,
     * "Threads"). */
    pool_stop(srv->pool);
    for (struct client *c = srv->clients, *n; c; c = n) {
        n = c->next;
        if (c->ended) {
            client_free(c, c->end_why ? c->end_why : strerror(c->end_errno));
            continue;
        }
        if (!take_input(c, now))
            continue;
        take_loop(srv, c);
        if (c->closing)
            continue;
        acted(c, session_tick(&c->s, &srv->world, now), now);
    }
    world_step(&srv->world);
    refuse_log_roll(srv, now);
    linger_tick(srv, now);
    bool hud_second = now >= srv->hud_at;
    if (hud_second) {
        srv->hud_at = now + hud_every;
        news_second(&srv->news, &srv->world, now);
    }
    struct session_env env = {
        .world = &srv->world,
        .map = srv->map,
        .ropts = &srv->ropts,
        .sprites = srv->seats[0].sprites,
        .scratch = &srv->seats[0].draw,
        .messages = news_messages(&srv->news),
        .n_messages = srv->news.n,
        .message_seq = srv->news.seq,
        .online = srv->news.online,
        .roster_seq = srv->news.roster_seq,
        .now = now,
    };
    /* Each client's frame is made and sent on a frame worker (with one
     * thread, at once on this one): then, in client order, what it needs
     * of the loop, libssh and the log is done here (docs/architecture.md,
     * "Threads"). */
    bool serial = pool_threads(srv->pool) == 1;
    srv->nbatch = 0;
    struct client *next;
    for (struct client *c = srv->clients; c; c = next) {
        next = c->next;
        if (!frame_due(c, &env, hud_second, now) ||
            (!serial && batch_add(srv, c)))
            continue;
        frame_make(c, &env, srv->seats[0].scratch, srv->scratch_cap);
        frame_done(c, now);
    }
    if (srv->nbatch > 0) {
        srv->env = &env;
        pool_run(srv->pool, srv->nbatch, frame_job, srv);
        srv->env = NULL;
        for (int i = 0; i < srv->nbatch; i++)
            frame_done(srv->batch[i], now);
    }
    trim(srv); /* what resizes and departures freed */
    pool_go(srv->pool);
}

/* --- signals and shutdown ------------------------------------------------------ */

static void on_shutdown_timeout(struct ev_loop *loop, ev_timer *w, int revents)
{
    (void)revents;
    struct server *srv = w->data;
    pool_stop(srv->pool); /* (for good: the loops end with the server) */
    while (srv->clients)
        client_free(srv->clients, "server shutdown");
    ev_break(loop, EVBREAK_ALL);
}

static void on_signal(struct ev_loop *loop, ev_signal *w, int revents)
{
    (void)revents;
    struct server *srv = w->data;
    if (srv->stopping)
        return;
    srv->stopping = true;
    log_msg(srv->log, LOG_INFO, "shutdown signal=%d clients=%d", w->signum,
            srv->nclients);
    ev_io_stop(loop, &srv->accept_w);
    ev_io_stop(loop, &srv->ssh_accept_w);
    ev_timer_stop(loop, &srv->retry_w);
    ev_timer_stop(loop, &srv->tick_w);
    ev_timer_set(&srv->shutdown_w, shutdown_linger, 0);
    ev_timer_start(loop, &srv->shutdown_w);
    pool_stop(srv->pool);
    struct client *next;
    for (struct client *c = srv->clients; c; c = next) {
        next = c->next;
        client_finish(c, "server shutdown",
                      "w3d: the server is shutting down. Goodbye!");
    }
    pool_go(srv->pool);
    if (srv->nclients == 0)
        ev_break(loop, EVBREAK_ALL);
}

/* SIGUSR1: one "stats" line per client, for operators, tests and
 * benchmarks (what each client cost: renders, frames, bytes). */
static void on_stats(struct ev_loop *loop, ev_signal *w, int revents)
{
    (void)revents;
    struct server *srv = w->data;
    double now = ev_now(loop);
    pool_stop(srv->pool); /* (the counters are the loops') */
    log_msg(srv->log, LOG_INFO, "stats clients=%d tick=%llu", srv->nclients,
            (unsigned long long)srv->world.tick);
    for (const struct client *c = srv->clients; c; c = c->next) {
        const struct player *p = world_player(&srv->world, c->s.player);
        log_msg(srv->log, LOG_INFO,
                "stats %s player=%c renders=%llu frames=%llu bytes_in=%llu "
                "bytes_out=%llu fps=%.1f size=%dx%d resizes=%llu",
                c->peer, p ? p->letter : '?',
                (unsigned long long)c->s.renders,
                (unsigned long long)c->frames_sent,
                (unsigned long long)c->bytes_in,
                (unsigned long long)c->bytes_out, session_fps(&c->s, now),
                session_w(&c->s), session_h(&c->s),
                (unsigned long long)c->resizes);
    }
    pool_go(srv->pool);
}

/* --- the listener -------------------------------------------------------------- */

static int try_listen(struct server *srv, const struct addrinfo *ai)
{
    int fd = socket(ai->ai_family, ai->ai_socktype | SOCK_NONBLOCK | SOCK_CLOEXEC,
                    ai->ai_protocol);
    if (fd < 0)
        return -1;
    int one = 1, zero = 0;
    setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    if (ai->ai_family == AF_INET6 && !srv->cfg->bind)
        setsockopt(fd, IPPROTO_IPV6, IPV6_V6ONLY, &zero, sizeof zero);
    if (bind(fd, ai->ai_addr, ai->ai_addrlen) < 0 ||
        listen(fd, SOMAXCONN) < 0) {
        int e = errno;
        close(fd);
        errno = e;
        return -1;
    }
    return fd;
}

/* Listen on TCP port `portnum` for `what` ("" for telnet, " for ssh" as
 * the log line's end). */
static int open_listener(struct server *srv, int portnum, const char *what)
{
    char port[8];
    snprintf(port, sizeof port, "%d", portnum);
    /* --bind: that address.  Without: IPv6 on all interfaces (which takes
     * IPv4 too), else IPv4 alone where IPv6 is missing or refused. */
    const int families[] = {srv->cfg->bind ? AF_UNSPEC : AF_INET6, AF_INET};
    int nfamilies = srv->cfg->bind ? 1 : 2;
    int fd = -1, err = 0, gai = 0;
    bool resolved = false;
    for (int f = 0; f < nfamilies && fd < 0; f++) {
        struct addrinfo hints = {
            .ai_family = families[f],
            .ai_socktype = SOCK_STREAM,
            .ai_flags = AI_PASSIVE | AI_NUMERICSERV,
        };
        struct addrinfo *res;
        int e = getaddrinfo(srv->cfg->bind, port, &hints, &res);
        if (e != 0) {
            gai = e;
            continue;
        }
        resolved = true;
        for (struct addrinfo *ai = res; ai && fd < 0; ai = ai->ai_next)
            if ((fd = try_listen(srv, ai)) < 0)
                err = errno;
        freeaddrinfo(res);
    }
    if (!resolved) {
        log_msg(srv->log, LOG_ERROR, "listen: %s: %s",
                srv->cfg->bind ? srv->cfg->bind : "*", gai_strerror(gai));
        return -1;
    }
    if (fd < 0) {
        log_msg(srv->log, LOG_ERROR, "listen on port %d%s: %s", portnum, what,
                strerror(err));
        return -1;
    }
    struct sockaddr_storage sa;
    socklen_t len = sizeof sa;
    char ip[INET6_ADDRSTRLEN], peer[PEER_MAX];
    getsockname(fd, (struct sockaddr *)&sa, &len);
    format_peer(&sa, ip, sizeof ip, peer, sizeof peer);
    log_msg(srv->log, LOG_INFO, "listening on %s port %s%s", ip,
            strchr(peer, ' ') + 1, what);
    return fd;
}

/* More descriptors for more players: raise the soft limit to the hard one,
 * and say so if even that leaves no room for --max-clients. */
static void raise_fd_limit(const struct config *cfg, const struct log *log)
{
    struct rlimit rl;
    if (getrlimit(RLIMIT_NOFILE, &rl) == 0 && rl.rlim_cur < rl.rlim_max) {
        rl.rlim_cur = rl.rlim_max;
        setrlimit(RLIMIT_NOFILE, &rl);
    }
    if (getrlimit(RLIMIT_NOFILE, &rl) != 0)
        return;
    log_msg(log, LOG_DEBUG, "descriptor limit %llu",
            (unsigned long long)rl.rlim_cur);
    if (rl.rlim_cur != RLIM_INFINITY &&
        rl.rlim_cur < (rlim_t)cfg->max_clients + FD_RESERVE)
        log_msg(log, LOG_WARN,
                "descriptor limit %llu leaves room for about %lld clients, "
                "not --max-clients %d; more are refused (raise LimitNOFILE "
                "or ulimit -n)", (unsigned long long)rl.rlim_cur,
                (long long)rl.rlim_cur - FD_RESERVE, cfg->max_clients);
}

/* What server_run() set up, as far as it got (no clients left). */
static void server_free(struct server *srv)
{
    if (srv->lfd >= 0)
        close(srv->lfd);
    if (srv->ssh_lfd >= 0)
        close(srv->ssh_lfd);
    for (int i = 0; i < srv->nlinger; i++)
        close(srv->linger[i].fd);
    if (srv->spare_fd >= 0)
        close(srv->spare_fd);
    world_free(&srv->world);
    pool_close(srv->pool);
    for (int i = 0; srv->seats && i < srv->cfg->threads; i++) {
        free(srv->seats[i].sprites);
        session_scratch_free(&srv->seats[i].draw);
        free(srv->seats[i].scratch);
    }
    free(srv->seats);
    free(srv->batch);
    free(srv->connects);
    if (srv->loop)
        ev_loop_destroy(srv->loop);
}

int server_run(const struct config *cfg, const struct map *m,
               const struct log *log, struct sshd_host *ssh)
{
    struct server srv = {.cfg = cfg, .log = log, .map = m, .lfd = -1,
                         .spare_fd = -1, .ssh_host = ssh, .ssh_lfd = -1};
    struct world_config wc;
    world_config_default(&wc);
    /* Bots take the places no human has (and give them up to one). */
    wc.capacity = cfg->max_clients > cfg->bots ? cfg->max_clients : cfg->bots;
    wc.game.bots = cfg->bots;
    wc.game.round_time = cfg->round_time;
    wc.tick_hz = cfg->tick_hz;
    wc.seed = cfg->seed;
    if (world_init(&srv.world, m, &wc) < 0) {
        log_msg(log, LOG_ERROR, "cannot set up a world of %d players",
                cfg->max_clients);
        return 1;
    }
    render_opts_default(&srv.ropts);
    srv.ropts.fov_deg = cfg->fov_deg;
    srv.ropts.max_depth = render_view_depth(m);
    srv.ropts.doors = srv.world.doors;
    news_init(&srv.news, &srv.world);
    srv.connects = calloc(CONNECT_SLOTS, sizeof *srv.connects);
    srv.scratch_cap = session_frame_max(SESSION_W_MAX, SESSION_H_MAX);
    srv.seats = calloc((size_t)cfg->threads, sizeof *srv.seats);
    bool ok = srv.connects && srv.seats;
    for (int i = 0; ok && i < cfg->threads; i++) {
        srv.seats[i].sprites = calloc((size_t)wc.capacity,
                                      sizeof *srv.seats[i].sprites);
        srv.seats[i].scratch = malloc(srv.scratch_cap);
        ok = srv.seats[i].sprites && srv.seats[i].scratch &&
             session_scratch_init(&srv.seats[i].draw) == 0;
    }
    if (!ok) {
        log_msg(log, LOG_ERROR, "out of memory");
        server_free(&srv);
        return 1;
    }
    /* The other loops' threads (none with --threads 1).  Every table the
     * engine, the session and the encoder read is built by now: they keep
     * no state of their own (docs/architecture.md, "Threads"). */
    if (!(srv.pool = pool_open(cfg->threads))) {
        log_msg(log, LOG_ERROR, "cannot start %d frame threads",
                cfg->threads);
        server_free(&srv);
        return 1;
    }
    signal(SIGPIPE, SIG_IGN);
    raise_fd_limit(cfg, log);

    log_msg(log, LOG_INFO,
            "limits max-clients=%d max-per-ip=%d connect-rate=%d "
            "input-rate=%d input-flood-timeout=%g idle-timeout=%g "
            "negotiation-timeout=%g stall-timeout=%g output-cap=%d "
            "size=%dx%d..%dx%d",
            cfg->max_clients, cfg->max_per_ip, cfg->connect_rate,
            cfg->input_rate,
            cfg->input_flood_timeout, cfg->idle_timeout,
            cfg->negotiation_timeout, cfg->stall_timeout, cfg->output_cap,
            SESSION_W_MIN, SESSION_H_MIN, SESSION_W_MAX, SESSION_H_MAX);
    if (cfg->proxy_protocol)
        log_msg(log, LOG_INFO,
                "proxy-protocol on: every connection to the telnet port must "
                "open with a PROXY v1 or v2 header within %.0f s, whose client "
                "address is its peer", proxy_timeout);
    if (ssh) {
        /* Players compare this with what ssh shows on first connecting
         * (README: "The host key").  Before the listeners: whoever waits
         * for those has it. */
        log_msg(log, LOG_INFO, "host-key %s %s %s%s", cfg->host_key,
                sshd_host_type(ssh), sshd_host_fingerprint(ssh),
                sshd_host_generated(ssh) ? " (made now)" : "");
        if (sshd_host_too_open(ssh))
            log_msg(log, LOG_WARN, "host-key %s can be read by others than "
                    "its owner: chmod 600 it", cfg->host_key);
    }
    srv.loop = ev_default_loop(EVFLAG_AUTO);
    if (srv.loop) {
        /* Before the listeners: a SIGTERM sent as soon as the "listening"
         * line is out (tests do) is a clean stop, not the default death. */
        ev_signal_init(&srv.sigint_w, on_signal, SIGINT);
        ev_signal_init(&srv.sigterm_w, on_signal, SIGTERM);
        ev_signal_init(&srv.sigusr1_w, on_stats, SIGUSR1);
        srv.sigint_w.data = srv.sigterm_w.data = srv.sigusr1_w.data = &srv;
        ev_signal_start(srv.loop, &srv.sigint_w);
        ev_signal_start(srv.loop, &srv.sigterm_w);
        ev_signal_start(srv.loop, &srv.sigusr1_w);
    }
    if (!srv.loop || (srv.lfd = open_listener(&srv, cfg->port, "")) < 0 ||
        (ssh && (srv.ssh_lfd = open_listener(&srv, cfg->ssh_port,
                                              " for ssh")) < 0)) {
        server_free(&srv);
        return 1;
    }
    log_msg(log, LOG_INFO,
            "start w3d-server " W3D_VERSION " map=%s (%dx%d) tick=%d Hz "
            "max-clients=%d seed=%llu threads=%d",
            cfg->map_path ? cfg->map_path : "built-in", m->w, m->h,
            cfg->tick_hz, cfg->max_clients, (unsigned long long)cfg->seed,
            cfg->threads);
    take_spare(&srv);

    ev_io_init(&srv.accept_w, on_accept, srv.lfd, EV_READ);
    ev_io_init(&srv.ssh_accept_w, on_accept, srv.ssh_lfd, EV_READ);
    ev_timer_init(&srv.tick_w, on_tick, 1.0 / cfg->tick_hz,
                  1.0 / cfg->tick_hz);
    ev_timer_init(&srv.retry_w, on_accept_retry, accept_retry, 0);
    ev_timer_init(&srv.shutdown_w, on_shutdown_timeout, shutdown_linger, 0);
    srv.accept_w.data = srv.ssh_accept_w.data = srv.tick_w.data =
        srv.retry_w.data = srv.shutdown_w.data = &srv;
    ev_io_start(srv.loop, &srv.accept_w);
    if (ssh)
        ev_io_start(srv.loop, &srv.ssh_accept_w);
    ev_set_priority(&srv.tick_w, EV_MINPRI); /* reads before the tick */
    ev_timer_start(srv.loop, &srv.tick_w);

    ev_run(srv.loop, 0);

    pool_stop(srv.pool);
    while (srv.clients)
        client_free(srv.clients, "server shutdown");
    server_free(&srv);
    log_msg(log, LOG_INFO, "stopped");
    return 0;
}

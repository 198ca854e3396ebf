/*
 * log.c - timestamped log lines on stderr that never make the caller wait.
 *
 * Each line is formatted whole by the caller (timestamp, level, text, with
 * no shared state) and copied into a bounded ring of bytes under a mutex;
 * a writer thread takes the lines out one by one and writes each with one
 * write(), so lines never interleave and a reader (a test, journald) always
 * sees complete lines.
 *
 * Why a thread.  The server's stderr may be a pipe that nobody reads (a
 * supervisor that hung, a test): after about 64 KB a blocking write() waits
 * for ever, and with it the whole event loop and every player.  The other
 * way out, non-blocking writes driven by the caller, needs O_NONBLOCK on
 * fd 2; but that flag belongs to the open file description, which the
 * server shares with whatever else holds it (the shell's terminal, a
 * supervisor's pipe), and the shell would find its terminal non-blocking
 * after we exit, or in the middle if we crash.  send(MSG_DONTWAIT) only
 * works on sockets.  So a writer thread does plain blocking writes, and
 * only it ever waits: the caller takes the mutex for a memcpy, and when the
 * ring is full the line is dropped and counted instead.
 *
 * Dropped lines are reported by the writer: when the ring is at most half
 * full again (so that the report does not itself get squeezed between
 * drops) and at most once per LOG_DROP_REPORT_MS, it queues one
 * "log: N lines dropped" line behind the lines already waiting, so the log
 * stays in time order.
 *
 * The limiter of lines a client can cause is two stages: a per-client,
 * per-kind count in a fixed interval (caller-owned, no lock: one thread
 * owns a client), then a server-wide token bucket in the queue (under the
 * mutex) that bounds the total of such lines per second whatever the
 * number of clients.  Both run on the caller's clock (`now`), so tests can
 * drive them with simulated time.
 *
 * The writer thread blocks every signal: they stay the event loop's
 * business (libev), and a SIGPIPE from writing to a closed pipe just makes
 * write() fail instead of killing the server.
 */
#include "log.h"

#include <errno.h>
#include <pthread.h>
#include <signal.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

enum {
    ENTRY_HEADER = 2, /* bytes before each line in the ring: its length */
    MS_PER_S = 1000,
    NS_PER_MS = 1000000,
    NS_PER_S = 1000000000
};

const char *const log_level_names[LOG_LEVELS] = {"error", "warn", "info",
                                                 "debug"};

struct log_queue {
    pthread_mutex_t mu;
    pthread_cond_t wake;         /* for the writer: a line, a drop, closing */
    pthread_cond_t done_cv;      /* for log_close(): the writer finished */
    pthread_t writer;
    int fd;
    bool closing, done;
    size_t head, used;           /* the ring: oldest byte, bytes in use */
    unsigned long dropped_full;  /* since the last report: no room */
    unsigned long dropped_rate;  /* ... over the server-wide rate */
    struct timespec next_report; /* CLOCK_MONOTONIC: no report before */
    double tokens, tokens_at;    /* the server-wide bucket of limited lines,
                                  * and the caller's time it was filled */
    bool tokens_set;             /* tokens_at is a time (first call seen) */
    char ring[LOG_QUEUE_BYTES];
};

/* --- formatting ---------------------------------------------------------- */

/* "TIME LEVEL " then fmt into line[LOG_LINE_MAX], ending in a newline;
 * returns the length. */
static size_t format_line(char *line, enum log_level level, const char *fmt,
                          va_list ap)
{
    struct timespec ts;
    struct tm tm;
    clock_gettime(CLOCK_REALTIME, &ts);
    gmtime_r(&ts.tv_sec, &tm);
    size_t n = strftime(line, LOG_LINE_MAX, "%Y-%m-%dT%H:%M:%S", &tm);
    n += (size_t)snprintf(line + n, LOG_LINE_MAX - n, ".%03ldZ %s ",
                          ts.tv_nsec / NS_PER_MS, log_level_names[level]);
    /* the text, cut to leave room for the newline in place of its NUL */
    int k = vsnprintf(line + n, LOG_LINE_MAX - n, fmt, ap);
    if (k < 0)
        k = 0;
    n += (size_t)k < LOG_LINE_MAX - 1 - n ? (size_t)k : LOG_LINE_MAX - 1 - n;
    line[n++] = '\n';
    return n;
}

static size_t format_linef(char *line, enum log_level level,
                           const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

static size_t format_linef(char *line, enum log_level level,
                           const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    size_t n = format_line(line, level, fmt, ap);
    va_end(ap);
    return n;
}

/* All of line to fd, through short writes; a line that cannot be written
 * (the reader is gone) is lost, as there is nowhere to say so. */
static void write_line(int fd, const char *line, size_t n)
{
    while (n > 0) {
        ssize_t w = write(fd, line, n);
        if (w < 0 && errno == EINTR)
            continue;
        if (w <= 0)
            return;
        line += w;
        n -= (size_t)w;
    }
}

/* --- the ring (all under q->mu) ------------------------------------------ */

static void ring_put(struct log_queue *q, const void *src, size_t n)
{
    size_t tail = (q->head + q->used) % LOG_QUEUE_BYTES;
    size_t first = n < LOG_QUEUE_BYTES - tail ? n : LOG_QUEUE_BYTES - tail;
    memcpy(q->ring + tail, src, first);
    memcpy(q->ring, (const char *)src + first, n - first);
    q->used += n;
}

static void ring_get(struct log_queue *q, void *dst, size_t n)
{
    size_t first = n < LOG_QUEUE_BYTES - q->head ? n
                                                 : LOG_QUEUE_BYTES - q->head;
    memcpy(dst, q->ring + q->head, first);
    memcpy((char *)dst + first, q->ring, n - first);
    q->head = (q->head + n) % LOG_QUEUE_BYTES;
    q->used -= n;
}

/* Queue one line; false (nothing queued) if it does not fit. */
static bool push(struct log_queue *q, const char *line, size_t n)
{
    if (LOG_QUEUE_BYTES - q->used < ENTRY_HEADER + n)
        return false;
    unsigned char hdr[ENTRY_HEADER] = {(unsigned char)(n >> 8),
                                       (unsigned char)n};
    bool was_empty = q->used == 0;
    ring_put(q, hdr, sizeof hdr);
    ring_put(q, line, n);
    if (was_empty) /* the writer waits only when there was nothing */
        pthread_cond_signal(&q->wake);
    return true;
}

/* Take the oldest line into line[LOG_LINE_MAX]; returns its length. */
static size_t pop(struct log_queue *q, char *line)
{
    unsigned char hdr[ENTRY_HEADER];
    ring_get(q, hdr, sizeof hdr);
    size_t n = (size_t)hdr[0] << 8 | hdr[1];
    ring_get(q, line, n);
    return n;
}

/* Count one dropped line (rate: over the server-wide rate, else no room). */
static void count_drop(struct log_queue *q, bool rate)
{
    if (q->dropped_full + q->dropped_rate == 0)
        pthread_cond_signal(&q->wake); /* the writer will report it */
    if (rate)
        q->dropped_rate++;
    else
        q->dropped_full++;
}

/* --- the writer thread --------------------------------------------------- */

static void monotonic_after(struct timespec *t, long ms)
{
    clock_gettime(CLOCK_MONOTONIC, t);
    t->tv_sec += ms / MS_PER_S;
    t->tv_nsec += ms % MS_PER_S * NS_PER_MS;
    if (t->tv_nsec >= NS_PER_S) {
        t->tv_sec++;
        t->tv_nsec -= NS_PER_S;
    }
}

static bool reached(const struct timespec *t)
{
    struct timespec now;
    clock_gettime(CLOCK_MONOTONIC, &now);
    return now.tv_sec > t->tv_sec ||
           (now.tv_sec == t->tv_sec && now.tv_nsec >= t->tv_nsec);
}

/* Queue the "lines dropped" line if lines were dropped, the ring is at most
 * half full and the last report is old enough (or `now_anyway`). */
static void report_drops(struct log_queue *q, bool now_anyway)
{
    unsigned long full = q->dropped_full, rate = q->dropped_rate;
    if (full + rate == 0)
        return;
    if (!now_anyway &&
        (q->used > LOG_QUEUE_BYTES / 2 || !reached(&q->next_report)))
        return;
    char line[LOG_LINE_MAX];
    size_t n = format_linef(line, LOG_WARN,
                            "log: %lu line%s dropped (%lu: the log's "
                            "reader fell behind, %lu: over the server-wide "
                            "%d lines/s of client-caused lines)",
                            full + rate, full + rate == 1 ? "" : "s", full,
                            rate, LOG_LIMITED_RATE);
    if (!push(q, line, n))
        return; /* cannot happen at half full; kept for next time */
    q->dropped_full = q->dropped_rate = 0;
    monotonic_after(&q->next_report, LOG_DROP_REPORT_MS);
}

static void *writer_main(void *arg)
{
    struct log_queue *q = arg;
    char line[LOG_LINE_MAX];
    pthread_mutex_lock(&q->mu);
    for (;;) {
        report_drops(q, q->closing && q->used == 0);
        if (q->used > 0) {
            size_t n = pop(q, line);
            pthread_mutex_unlock(&q->mu);
            write_line(q->fd, line, n); /* the one place that may wait */
            pthread_mutex_lock(&q->mu);
        } else if (q->closing) {
            break;
        } else if (q->dropped_full + q->dropped_rate > 0) {
            pthread_cond_timedwait(&q->wake, &q->mu, &q->next_report);
        } else {
            pthread_cond_wait(&q->wake, &q->mu);
        }
    }
    q->done = true;
    pthread_cond_broadcast(&q->done_cv);
    pthread_mutex_unlock(&q->mu);
    return NULL;
}

/* --- opening and closing ------------------------------------------------- */

static void queue_free(struct log_queue *q)
{
    pthread_cond_destroy(&q->done_cv);
    pthread_cond_destroy(&q->wake);
    pthread_mutex_destroy(&q->mu);
    free(q);
}

int log_open(struct log *l, enum log_level level, int fd)
{
    l->level = level;
    l->q = NULL;
    struct log_queue *q = calloc(1, sizeof *q);
    if (!q)
        return -1;
    q->fd = fd;
    pthread_condattr_t ca;
    pthread_condattr_init(&ca);
    pthread_condattr_setclock(&ca, CLOCK_MONOTONIC);
    pthread_mutex_init(&q->mu, NULL);
    pthread_cond_init(&q->wake, &ca);
    pthread_cond_init(&q->done_cv, &ca);
    pthread_condattr_destroy(&ca);
    /* The thread starts with every signal blocked (it inherits the mask). */
    sigset_t all, old;
    sigfillset(&all);
    pthread_sigmask(SIG_SETMASK, &all, &old);
    int r = pthread_create(&q->writer, NULL, writer_main, q);
    pthread_sigmask(SIG_SETMASK, &old, NULL);
    if (r != 0) {
        queue_free(q);
        return -1;
    }
    l->q = q;
    return 0;
}

void log_close(struct log *l)
{
    struct log_queue *q = l->q;
    if (!q)
        return;
    l->q = NULL;
    struct timespec deadline;
    monotonic_after(&deadline, LOG_CLOSE_WAIT_MS);
    pthread_mutex_lock(&q->mu);
    q->closing = true;
    pthread_cond_signal(&q->wake);
    while (!q->done &&
           pthread_cond_timedwait(&q->done_cv, &q->mu, &deadline) !=
               ETIMEDOUT)
        ;
    bool done = q->done;
    pthread_mutex_unlock(&q->mu);
    if (!done)
        return; /* stuck in write(): freeing its queue under it would be
                 * worse than leaving both to exit() */
    pthread_join(q->writer, NULL);
    queue_free(q);
}

/* --- logging ------------------------------------------------------------- */

/* Queue a formatted line, or write it directly without a queue.  `limited`:
 * a client-caused line, subject to the server-wide rate at time now. */
static void emit(const struct log *l, const char *line, size_t n,
                 bool limited, double now)
{
    struct log_queue *q = l->q;
    if (!q) {
        write_line(STDERR_FILENO, line, n);
        return;
    }
    pthread_mutex_lock(&q->mu);
    bool ok = true;
    if (limited) {
        if (!q->tokens_set) {
            q->tokens_set = true;
            q->tokens = LOG_LIMITED_BURST;
            q->tokens_at = now;
        } else if (now > q->tokens_at) {
            q->tokens += (now - q->tokens_at) * LOG_LIMITED_RATE;
            if (q->tokens > LOG_LIMITED_BURST)
                q->tokens = LOG_LIMITED_BURST;
            q->tokens_at = now;
        }
        ok = q->tokens >= 1;
        if (ok)
            q->tokens -= 1;
        else
            count_drop(q, true);
    }
    if (ok && !push(q, line, n))
        count_drop(q, false);
    pthread_mutex_unlock(&q->mu);
}

void log_msg(const struct log *l, enum log_level level, const char *fmt, ...)
{
    if (level > l->level)
        return;
    char line[LOG_LINE_MAX];
    va_list ap;
    va_start(ap, fmt);
    size_t n = format_line(line, level, fmt, ap);
    va_end(ap);
    emit(l, line, n, false, 0);
}

/* --- lines a client can cause -------------------------------------------- */

void log_limit_init(struct log_limit *lim, const char *kind, const char *who)
{
    *lim = (struct log_limit){.kind = kind, .who = who, .level = LOG_WARN};
}

/* The "N more ... suppressed" line for what lim holds, if anything. */
static void log_held(const struct log *l, struct log_limit *lim, double now)
{
    if (lim->held == 0)
        return;
    char line[LOG_LINE_MAX];
    size_t n = format_linef(line, lim->level,
                            "... %lu more %s line%s suppressed%s%s (at most "
                            "%d per %d s)",
                            lim->held, lim->kind, lim->held == 1 ? "" : "s",
                            lim->who ? " for " : "", lim->who ? lim->who : "",
                            LOG_LIMIT_LINES, LOG_LIMIT_SECONDS);
    lim->held = 0;
    emit(l, line, n, true, now);
}

void log_limit_roll(const struct log *l, struct log_limit *lim, double now)
{
    if (now - lim->start < LOG_LIMIT_SECONDS)
        return;
    log_held(l, lim, now);
    lim->start = now;
    lim->lines = 0;
    lim->held = 0;
}

void log_limit_end(const struct log *l, struct log_limit *lim, double now)
{
    log_held(l, lim, now);
}

void log_limited(const struct log *l, struct log_limit *lim, double now,
                 enum log_level level, const char *fmt, ...)
{
    if (level > l->level)
        return;
    log_limit_roll(l, lim, now);
    lim->level = level;
    if (lim->lines >= LOG_LIMIT_LINES) {
        lim->held++;
        return;
    }
    lim->lines++;
    char line[LOG_LINE_MAX];
    va_list ap;
    va_start(ap, fmt);
    size_t n = format_line(line, level, fmt, ap);
    va_end(ap);
    emit(l, line, n, true, now);
}

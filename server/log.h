/*
 * log.h - one line per event on stderr:
 *     2026-12-14T18:00:00.123Z info connect 127.0.0.1:50412 player=B clients=3
 * UTC timestamp with milliseconds, level, then the event.
 *
 * Logging never blocks the caller.  log_msg() formats the line and puts it
 * in a bounded queue; a writer thread started by log_open() writes the
 * queue out, one write() per line.  A line that does not fit is dropped
 * and counted, and once there is room again one line says so:
 *     ... warn log: 1834 lines dropped (1834: the log's reader fell behind,
 *     0: over the server-wide 20 lines/s of client-caused lines)
 * (at most one such line per LOG_DROP_REPORT_MS).  Every function here may
 * be called from several threads at once, except where it says otherwise.
 *
 * Lines a client can cause (a limit it trips, a size it asks for) go
 * through log_limited() with a struct log_limit per client and kind: each
 * kind logs its first LOG_LIMIT_LINES lines per LOG_LIMIT_SECONDS and then
 * one "... N more KIND lines suppressed" line per interval; on top of that
 * all limited lines together get at most LOG_LIMITED_RATE lines per second
 * server-wide (bursts of LOG_LIMITED_BURST), and the lines beyond it are
 * dropped and counted in the "lines dropped" line.  docs/operations.md
 * ("Log volume") says what an operator sees.
 */
#ifndef W3D_LOG_H
#define W3D_LOG_H

#include <stdbool.h>

#include "config.h"

enum {
    LOG_LINE_MAX = 1024,          /* bytes of one line with its newline;
                                   * longer ones are cut */
    LOG_QUEUE_BYTES = 256 * 1024, /* bytes of lines waiting to be written */
    LOG_CLOSE_WAIT_MS = 250,      /* ms log_close() waits at most for the
                                   * queue to be written */
    LOG_DROP_REPORT_MS = 1000,    /* ms: at most one "lines dropped" line
                                   * per this */
    LOG_LIMIT_LINES = 3,          /* lines per client and kind ... */
    LOG_LIMIT_SECONDS = 10,       /* ... per this many seconds (s) */
    LOG_LIMITED_RATE = 20,        /* client-caused lines per second, all
                                   * clients together ... */
    LOG_LIMITED_BURST = 100       /* ... with bursts of this many lines */
};

struct log_queue; /* the queue and its writer thread (log.c) */

struct log {
    enum log_level level;  /* lines above this level are skipped */
    struct log_queue *q;   /* NULL: not opened (or log_open failed): each
                            * line is written directly, with a write()
                            * that may block */
};

/*
 * Start logging lines up to `level` to descriptor fd (STDERR_FILENO for
 * the server; the descriptor stays the caller's and is never made
 * non-blocking).  Returns 0, or -1 if the queue or its thread could not be
 * made: *l then still works, writing directly.  Call log_close() once at
 * the end.
 */
int log_open(struct log *l, enum log_level level, int fd);

/*
 * Write what is queued, waiting at most LOG_CLOSE_WAIT_MS, and stop the
 * writer; the last line says how many were dropped, if any were since the
 * last such line.
 * If the descriptor takes nothing in that time (a pipe nobody reads), the
 * writer and its queue are left for the process's exit to end.  Afterwards
 * *l writes directly, as an unopened one does.  Not to be called while
 * other threads still log through l.
 */
void log_close(struct log *l);

/* Log one line if level <= l->level (printf-style format, no newline).
 * Never blocks once l is opened. */
void log_msg(const struct log *l, enum log_level level, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

/*
 * How often one kind of line has been logged for one client: caller-owned,
 * one per client and kind, set up with log_limit_init().  One limiter is
 * used by one thread at a time (its client's).
 */
struct log_limit {
    const char *kind;      /* e.g. "input-rate"; not copied */
    const char *who;       /* whose lines, e.g. the client's peer; not
                            * copied; may be NULL */
    enum log_level level;  /* the level of its last line */
    double start;          /* s: when the current interval began */
    unsigned lines;        /* lines logged in the current interval */
    unsigned long held;    /* lines suppressed in the current interval */
};

/* Set up *lim for lines of `kind` about `who` (both must outlive it). */
void log_limit_init(struct log_limit *lim, const char *kind, const char *who);

/*
 * Log one line a client caused, like log_msg(), if its limiter and the
 * server-wide rate let it through.  `now` is the time in seconds (ev_now():
 * any clock, the same one for every call).  A line beyond LOG_LIMIT_LINES
 * in the limiter's interval is counted; the first call after the interval
 * first logs "... N more KIND lines suppressed for WHO" and starts a new
 * interval.  Lines of a level above l->level are neither logged nor
 * counted.
 */
void log_limited(const struct log *l, struct log_limit *lim, double now,
                 enum log_level level, const char *fmt, ...)
    __attribute__((format(printf, 5, 6)));

/* If lim's interval has ended by `now`, log its "N more ... suppressed"
 * line (if any were) and start a new interval.  Call it now and then (once
 * a second for every client) so that the count comes without waiting for
 * the client's next line. */
void log_limit_roll(const struct log *l, struct log_limit *lim, double now);

/* Log lim's "N more ... suppressed" line now, if any were suppressed: when
 * its client goes. */
void log_limit_end(const struct log *l, struct log_limit *lim, double now);

#endif

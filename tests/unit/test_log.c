/*
 * test_log.c - the server's log (server/log.c): lines never make the caller
 * wait, what does not fit is counted and reported, and the limiter of
 * client-caused lines counts right over simulated time.
 *
 * Most tests log into a temporary regular file (which never blocks), close
 * the log, then read the file back; the ones about blocking use a pipe
 * that the test reads late or never, in a forked child where fd 2 is that
 * pipe.  Times are generous bounds on behaviour, not benchmarks.
 */
#include <criterion/criterion.h>

#include <fcntl.h>
#include <poll.h>
#include <pthread.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "log.h"

enum {
    TEXT_MAX = 4 << 20,     /* bytes of log a test reads back at most */
    QUICK_LINES = 10000,    /* lines logged into a pipe nobody reads ... */
    QUICK_MS = 50,          /* ... within this */
    CHILD_WAIT_MS = 10000   /* a forked child reports within this */
};

static int64_t now_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (int64_t)ts.tv_sec * 1000 + ts.tv_nsec / 1000000;
}

/* A temporary file, already unlinked. */
static int temp_fd(void)
{
    char path[] = "/tmp/w3d-test-log-XXXXXX";
    int fd = mkstemp(path);
    cr_assert_geq(fd, 0);
    unlink(path);
    return fd;
}

/* Everything in the file fd, NUL-terminated (malloc'ed). */
static char *read_back(int fd)
{
    char *text = malloc(TEXT_MAX + 1);
    cr_assert_not_null(text);
    size_t len = 0;
    ssize_t n;
    while (len < TEXT_MAX &&
           (n = pread(fd, text + len, TEXT_MAX - len, (off_t)len)) > 0)
        len += (size_t)n;
    text[len] = 0;
    return text;
}

/*
 * The next line of *p (advanced past it), checked for the frame every line
 * has ("2026-12-14T18:00:00.123Z LEVEL "): returns the text after the
 * level, NUL-terminated in place, or NULL at the end.  *level gets the
 * level's name.
 */
static char *next_line(char **p, const char **level)
{
    char *s = *p;
    if (!*s)
        return NULL;
    char *nl = strchr(s, '\n');
    cr_assert_not_null(nl, "a line without its newline: '%s'", s);
    *nl = 0;
    *p = nl + 1;
    int y, mo, d, h, mi, sec, ms, used = 0;
    cr_assert_eq(sscanf(s, "%4d-%2d-%2dT%2d:%2d:%2d.%3dZ %n", &y, &mo, &d, &h,
                        &mi, &sec, &ms, &used), 7, "no timestamp: '%s'", s);
    cr_assert_gt(used, 0);
    char *lv = s + used, *sp = strchr(lv, ' ');
    cr_assert_not_null(sp, "no level: '%s'", s);
    *sp = 0;
    *level = lv;
    return sp + 1;
}

/* The sum of N over the "log: N lines dropped" lines of text (a copy is
 * parsed), and how many such lines there were. */
static unsigned long dropped_in(const char *text, int *reports)
{
    unsigned long sum = 0;
    *reports = 0;
    for (const char *p = text; (p = strstr(p, " log: ")); p++) {
        unsigned long n;
        if (sscanf(p, " log: %lu line", &n) == 1) {
            sum += n;
            (*reports)++;
        }
    }
    return sum;
}

/* --- the limiter over simulated time ------------------------------------- */

Test(limit, counts_per_client_and_kind_over_simulated_time)
{
    int fd = temp_fd();
    struct log l;
    cr_assert_eq(log_open(&l, LOG_INFO, fd), 0);
    struct log_limit lim;
    log_limit_init(&lim, "input-rate", "10.0.0.1 5000");

    /* 100 lines in the first 10 s: 3 logged, 97 held */
    for (int i = 0; i < 100; i++)
        log_limited(&l, &lim, i * 0.1, LOG_WARN, "input-rate line %d", i);
    cr_assert_eq(lim.lines, LOG_LIMIT_LINES);
    cr_assert_eq(lim.held, 97);
    /* the first line after the interval: the count, then the line */
    log_limited(&l, &lim, 10.0, LOG_WARN, "input-rate line %d", 100);
    cr_assert_eq(lim.held, 0);
    cr_assert_eq(lim.lines, 1);
    log_limited(&l, &lim, 10.5, LOG_WARN, "input-rate line %d", 101);
    log_limited(&l, &lim, 11.0, LOG_WARN, "input-rate line %d", 102);
    log_limited(&l, &lim, 12.0, LOG_WARN, "input-rate line %d", 103);
    cr_assert_eq(lim.held, 1);
    /* rolled before the interval's end: nothing; at its end: the count */
    log_limit_roll(&l, &lim, 19.9);
    cr_assert_eq(lim.held, 1);
    log_limit_roll(&l, &lim, 20.0);
    cr_assert_eq(lim.held, 0);
    log_limit_roll(&l, &lim, 30.0); /* nothing held: no line */
    /* a line above the log level is neither logged nor counted */
    log_limited(&l, &lim, 31.0, LOG_DEBUG, "debug line");
    cr_assert_eq(lim.lines, 0);
    /* the client goes with lines held: the count comes at once */
    for (int i = 0; i < 5; i++)
        log_limited(&l, &lim, 31.0, LOG_WARN, "input-rate line %d", 104 + i);
    log_limit_end(&l, &lim, 31.0);
    log_limit_end(&l, &lim, 31.0); /* twice: nothing more */
    /* another limiter, without a who: its own counts */
    struct log_limit other;
    log_limit_init(&other, "size-clamped", NULL);
    for (int i = 0; i < 4; i++)
        log_limited(&l, &other, 31.0, LOG_INFO, "size-clamped %d", i);
    log_limit_end(&l, &other, 31.5);
    log_close(&l);

    static const char *const want[][2] = {
        {"warn", "input-rate line 0"},
        {"warn", "input-rate line 1"},
        {"warn", "input-rate line 2"},
        {"warn", "... 97 more input-rate lines suppressed for 10.0.0.1 5000 "
                 "(at most 3 per 10 s)"},
        {"warn", "input-rate line 100"},
        {"warn", "input-rate line 101"},
        {"warn", "input-rate line 102"},
        {"warn", "... 1 more input-rate line suppressed for 10.0.0.1 5000 "
                 "(at most 3 per 10 s)"},
        {"warn", "input-rate line 104"},
        {"warn", "input-rate line 105"},
        {"warn", "input-rate line 106"},
        {"warn", "... 2 more input-rate lines suppressed for 10.0.0.1 5000 "
                 "(at most 3 per 10 s)"},
        {"info", "size-clamped 0"},
        {"info", "size-clamped 1"},
        {"info", "size-clamped 2"},
        {"info", "... 1 more size-clamped line suppressed (at most 3 per "
                 "10 s)"},
    };
    char *text = read_back(fd), *p = text;
    const char *level, *line;
    size_t n = 0;
    while ((line = next_line(&p, &level))) {
        cr_assert_lt(n, sizeof want / sizeof want[0], "extra line '%s'",
                     line);
        cr_assert_str_eq(level, want[n][0], "line %zu: '%s'", n, line);
        cr_assert_str_eq(line, want[n][1], "line %zu", n);
        n++;
    }
    cr_assert_eq(n, sizeof want / sizeof want[0], "%zu lines", n);
    free(text);
    close(fd);
}

Test(limit, server_wide_rate_bounds_all_clients_together)
{
    enum { CLIENTS = 1000 };
    int fd = temp_fd();
    struct log l;
    cr_assert_eq(log_open(&l, LOG_INFO, fd), 0);
    static struct log_limit lims[CLIENTS];
    char who[CLIENTS][24];
    for (int i = 0; i < CLIENTS; i++) {
        snprintf(who[i], sizeof who[i], "client %d", i);
        log_limit_init(&lims[i], "refuse", who[i]);
    }
    /* every client's first line at one moment: a burst of them gets in */
    for (int i = 0; i < CLIENTS; i++)
        log_limited(&l, &lims[i], 100.0, LOG_WARN, "limited %d", i);
    /* lines that are not client-caused are never held back by it */
    log_msg(&l, LOG_INFO, "plain line");
    /* a second later, the rate's worth more */
    for (int i = 0; i < CLIENTS; i++)
        log_limited(&l, &lims[i], 101.0, LOG_WARN, "limited %d", i);
    log_close(&l);

    char *text = read_back(fd);
    int limited = 0, plain = 0, reports = 0;
    for (const char *p = text; (p = strstr(p, " limited ")); p++)
        limited++;
    for (const char *p = text; (p = strstr(p, " plain line\n")); p++)
        plain++;
    unsigned long dropped = dropped_in(text, &reports);
    cr_assert_eq(limited, LOG_LIMITED_BURST + LOG_LIMITED_RATE, "%s", text);
    cr_assert_eq(plain, 1);
    cr_assert_eq(dropped, 2 * CLIENTS - limited);
    cr_assert_geq(reports, 1);
    cr_assert(strstr(text, " warn log: "), "the report is a warning");
    cr_assert(strstr(text, ": over the server-wide 20 lines/s"), "%s", text);
    free(text);
    close(fd);
}

/* --- never blocking ------------------------------------------------------ */

/* In a forked child, with fd 2 a pipe nobody reads: QUICK_LINES lines, then
 * log_close().  The child writes "MS_LOGGING MS_CLOSING" to fd out. */
static void child_logs_into_a_full_pipe(int out)
{
    int p[2];
    if (pipe(p) < 0 || dup2(p[1], STDERR_FILENO) < 0)
        _exit(1);
    /* p[0] stays open and unread: writes block instead of failing */
    struct log l;
    if (log_open(&l, LOG_INFO, STDERR_FILENO) < 0)
        _exit(1);
    int64_t t0 = now_ms();
    for (int i = 0; i < QUICK_LINES; i++)
        log_msg(&l, LOG_INFO, "line %d of a log that nobody reads, made "
                              "about a hundred bytes long by this text", i);
    int64_t t1 = now_ms();
    log_close(&l);
    int64_t t2 = now_ms();
    dprintf(out, "%lld %lld\n", (long long)(t1 - t0), (long long)(t2 - t1));
    _exit(0);
}

Test(log, never_blocks_on_a_pipe_nobody_reads, .timeout = 30)
{
    int r[2];
    cr_assert_eq(pipe(r), 0);
    pid_t pid = fork();
    cr_assert_geq(pid, 0);
    if (pid == 0) {
        close(r[0]);
        child_logs_into_a_full_pipe(r[1]);
    }
    close(r[1]);
    struct pollfd pf = {r[0], POLLIN, 0};
    char buf[64] = "";
    bool answered = poll(&pf, 1, CHILD_WAIT_MS) == 1 &&
                    read(r[0], buf, sizeof buf - 1) > 0;
    if (!answered)
        kill(pid, SIGKILL);
    int st;
    waitpid(pid, &st, 0);
    close(r[0]);
    cr_assert(answered, "the child still logging after %d ms", CHILD_WAIT_MS);
    long long logging, closing;
    cr_assert_eq(sscanf(buf, "%lld %lld", &logging, &closing), 2, "'%s'",
                 buf);
    cr_assert_lt(logging, QUICK_MS, "%d lines took %lld ms", QUICK_LINES,
                 logging);
    /* the close waited for the stuck writer, but a bounded time */
    cr_assert_geq(closing, LOG_CLOSE_WAIT_MS - 10, "closing took %lld ms",
                  closing);
    cr_assert_lt(closing, LOG_CLOSE_WAIT_MS + 500, "closing took %lld ms",
                 closing);
    cr_assert(WIFEXITED(st) && WEXITSTATUS(st) == 0);
}

Test(log, dropped_lines_are_reported_once_room_comes_back, .timeout = 30)
{
    enum { LINES = 5000 }; /* about 500 KB: more than a pipe and the queue */
    int p[2];
    cr_assert_eq(pipe(p), 0);
    struct log l;
    cr_assert_eq(log_open(&l, LOG_INFO, p[1]), 0);
    for (int i = 0; i < LINES; i++)
        log_msg(&l, LOG_INFO, "line %d of a log that is read late, made "
                              "about a hundred bytes long by this text", i);
    /* Now read: the lines that fit, then the report of the others. */
    char *text = malloc(TEXT_MAX + 1);
    cr_assert_not_null(text);
    size_t len = 0;
    int64_t end = now_ms() + 5000;
    fcntl(p[0], F_SETFL, O_NONBLOCK);
    while (now_ms() < end && len < TEXT_MAX) {
        struct pollfd pf = {p[0], POLLIN, 0};
        poll(&pf, 1, 50);
        ssize_t n = read(p[0], text + len, TEXT_MAX - len);
        if (n > 0)
            len += (size_t)n;
        text[len] = 0;
        const char *rep = strstr(text, " log: ");
        if (rep && strchr(rep, '\n'))
            break;
    }
    log_close(&l);
    close(p[1]);
    ssize_t n;
    fcntl(p[0], F_SETFL, 0);
    while (len < TEXT_MAX && (n = read(p[0], text + len, TEXT_MAX - len)) > 0)
        len += (size_t)n;
    text[len] = 0;
    close(p[0]);

    int reports;
    unsigned long dropped = dropped_in(text, &reports);
    cr_assert_geq(reports, 1, "no report of the dropped lines");
    const char *rep = strstr(text, " log: ");
    cr_assert(strstr(rep, ": the log's reader fell behind"), "%.300s", rep);
    /* every line that came is whole and in order */
    char *s = text;
    const char *level, *line;
    int got = 0, last = -1;
    while ((line = next_line(&s, &level))) {
        int k;
        if (sscanf(line, "line %d of a log", &k) == 1) {
            cr_assert_gt(k, last, "line %d after %d", k, last);
            last = k;
            got++;
        }
    }
    cr_assert_gt(dropped, 0);
    cr_assert_eq((unsigned long)got + dropped, LINES,
                 "%d lines came, %lu reported dropped", got, dropped);
    free(text);
}

/* --- threads ------------------------------------------------------------- */

enum { THREADS = 4, THREAD_LINES = 2000 };

struct worker {
    struct log *l;
    int id;
};

static void *worker_main(void *arg)
{
    const struct worker *w = arg;
    for (int i = 0; i < THREAD_LINES; i++)
        log_msg(w->l, LOG_INFO, "thread %d line %d with some text after it",
                w->id, i);
    return NULL;
}

Test(log, lines_from_several_threads_stay_whole_and_counted)
{
    int fd = temp_fd();
    struct log l;
    cr_assert_eq(log_open(&l, LOG_INFO, fd), 0);
    pthread_t t[THREADS];
    struct worker w[THREADS];
    for (int i = 0; i < THREADS; i++) {
        w[i] = (struct worker){&l, i};
        cr_assert_eq(pthread_create(&t[i], NULL, worker_main, &w[i]), 0);
    }
    for (int i = 0; i < THREADS; i++)
        pthread_join(t[i], NULL);
    log_close(&l);

    char *text = read_back(fd), *s = text;
    int reports;
    unsigned long dropped = dropped_in(text, &reports);
    const char *level, *line;
    int got = 0, last[THREADS];
    for (int i = 0; i < THREADS; i++)
        last[i] = -1;
    while ((line = next_line(&s, &level))) {
        int id, k, used = 0;
        if (strncmp(line, "log: ", 5) == 0)
            continue;
        cr_assert_eq(sscanf(line, "thread %d line %d with some text after "
                                  "it%n", &id, &k, &used), 2, "'%s'", line);
        cr_assert_eq(line[used], 0, "'%s'", line);
        cr_assert(id >= 0 && id < THREADS);
        cr_assert_gt(k, last[id]);
        last[id] = k;
        got++;
    }
    cr_assert_eq((unsigned long)got + dropped, THREADS * THREAD_LINES);
    free(text);
    close(fd);
}

Test(log, unopened_and_closed_logs_write_directly)
{
    int fd = temp_fd();
    int saved = dup(STDERR_FILENO);
    cr_assert_geq(saved, 0);
    cr_assert_geq(dup2(fd, STDERR_FILENO), 0);
    struct log l = {LOG_INFO, NULL};
    log_msg(&l, LOG_INFO, "direct %d", 1);
    log_msg(&l, LOG_DEBUG, "skipped");
    log_close(&l); /* nothing to close */
    cr_assert_eq(log_open(&l, LOG_INFO, STDERR_FILENO), 0);
    log_msg(&l, LOG_INFO, "queued %d", 2);
    log_close(&l);
    cr_assert_null(l.q);
    log_msg(&l, LOG_INFO, "direct %d", 3);
    dup2(saved, STDERR_FILENO);
    close(saved);
    char *text = read_back(fd), *s = text;
    const char *level;
    cr_assert_str_eq(next_line(&s, &level), "direct 1");
    cr_assert_str_eq(level, "info");
    cr_assert_str_eq(next_line(&s, &level), "queued 2");
    cr_assert_str_eq(next_line(&s, &level), "direct 3");
    cr_assert_null(next_line(&s, &level));
    free(text);
    close(fd);
}

Test(log, long_lines_are_cut_and_end_in_a_newline)
{
    int fd = temp_fd();
    struct log l;
    cr_assert_eq(log_open(&l, LOG_INFO, fd), 0);
    char big[3 * LOG_LINE_MAX];
    memset(big, 'x', sizeof big - 1);
    big[sizeof big - 1] = 0;
    log_msg(&l, LOG_INFO, "%s", big);
    log_msg(&l, LOG_INFO, "after");
    log_close(&l);
    char *text = read_back(fd);
    char *nl = strchr(text, '\n');
    cr_assert_not_null(nl);
    cr_assert_eq(nl - text + 1, LOG_LINE_MAX);
    cr_assert(strstr(nl + 1, " info after\n"));
    free(text);
    close(fd);
}

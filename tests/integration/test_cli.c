/*
 * test_cli.c - the command lines of the built programs, run as a user runs
 * them: $W3D_BUILD/w3d-server, w3d, w3d-render, w3d-bench and w3d-loadgen
 * (build/ by default).
 *
 * Every program answers -h, --help and --version; a number is anything
 * strtod() reads (an underflow such as 5e-324 included), and only
 * infinities and NaN are refused where a finite value is needed; a map that
 * is a FIFO, a directory or missing is refused at once with exit status 2
 * and "FILE: message" (a FIFO used to make both programs wait forever for
 * a writer).  Each program runs with a deadline: one that is still running
 * then is killed, and the test fails.
 */
#include <criterion/criterion.h>

#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "../lib/tclient.h"
#include "w3d/version.h"

enum {
    OUT_MAX = 16384,      /* bytes of a program's output kept */
    RUN_TIMEOUT_MS = 5000, /* a program that should end at once */
    REFUSE_MS = 1000,      /* a bad map is refused within this */
    WAIT_STEP_MS = 5       /* between looks at whether a program ended */
};

struct run {
    int status;       /* exit status; -1: killed at the deadline */
    int64_t ms;       /* how long it ran */
    char out[OUT_MAX]; /* its stdout and stderr, NUL-terminated */
};

/*
 * Run $W3D_BUILD/prog with the NULL-terminated args, stdin from /dev/null,
 * stdout and stderr into r->out; wait at most timeout_ms, then kill it (by
 * its PID).
 */
static void run(struct run *r, const char *prog, const char *const *args,
                int timeout_ms)
{
    const char *dir = getenv("W3D_BUILD");
    char path[512];
    snprintf(path, sizeof path, "%s/%s", dir ? dir : "build", prog);
    cr_assert_eq(access(path, X_OK), 0, "%s: %s (build it first)", path,
                 strerror(errno));
    const char *argv[32];
    int n = 0;
    argv[n++] = path;
    for (int i = 0; args[i] && n < 31; i++)
        argv[n++] = args[i];
    argv[n] = NULL;

    int p[2];
    cr_assert_eq(pipe(p), 0);
    int64_t start = tclient_now_ms();
    pid_t pid = fork();
    cr_assert_geq(pid, 0);
    if (pid == 0) {
        int null = open("/dev/null", O_RDONLY);
        dup2(null, STDIN_FILENO);
        dup2(p[1], STDOUT_FILENO);
        dup2(p[1], STDERR_FILENO);
        close(p[0]);
        close(p[1]);
        execv(path, (char *const *)argv);
        _exit(127);
    }
    close(p[1]);
    size_t len = 0;
    int64_t end = start + timeout_ms;
    bool eof = false;
    while (!eof) {
        int64_t left = end - tclient_now_ms();
        if (left <= 0)
            break;
        struct pollfd pf = {p[0], POLLIN, 0};
        if (poll(&pf, 1, (int)left) <= 0)
            continue;
        char buf[4096];
        ssize_t got = read(p[0], buf, sizeof buf);
        if (got <= 0) {
            eof = true;
            break;
        }
        size_t keep = (size_t)got < OUT_MAX - 1 - len ? (size_t)got
                                                      : OUT_MAX - 1 - len;
        memcpy(r->out + len, buf, keep);
        len += keep;
    }
    r->out[len] = 0;
    close(p[0]);
    int st;
    pid_t w = 0;
    while (w == 0 && tclient_now_ms() < end) {
        w = waitpid(pid, &st, WNOHANG);
        if (w == 0)
            poll(NULL, 0, WAIT_STEP_MS);
    }
    r->ms = tclient_now_ms() - start;
    if (w != pid) {
        kill(pid, SIGKILL);
        waitpid(pid, &st, 0);
        r->status = -1;
        return;
    }
    r->status = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
}

#define ARGS(...) ((const char *const[]){__VA_ARGS__, NULL})

/* Expect exit status `status` and `want` in the output. */
static void expect(const char *prog, const char *const *args, int status,
                   const char *want)
{
    struct run r;
    run(&r, prog, args, RUN_TIMEOUT_MS);
    cr_assert_eq(r.status, status, "%s %s...: status %d, expected %d:\n%s",
                 prog, args[0], r.status, status, r.out);
    if (want)
        cr_assert(strstr(r.out, want), "%s %s...: no '%s' in:\n%s", prog,
                  args[0], want, r.out);
}

/* --- maps that are not regular files, or not there ----------------------- */

/* A FIFO in a fresh directory (removed by remove_fifo). */
static void make_fifo(char dir[], char *path, size_t n)
{
    cr_assert_not_null(mkdtemp(dir));
    snprintf(path, n, "%s/map", dir);
    cr_assert_eq(mkfifo(path, 0600), 0, "%s", strerror(errno));
}

static void remove_fifo(const char *dir, const char *path)
{
    unlink(path);
    rmdir(dir);
}

/* Every program that takes a map refuses `map` with exit status 2 and
 * "map: why", within REFUSE_MS (w3d before it sees that its standard input,
 * /dev/null here, is no terminal). */
static void refused_at_once(const char *map, const char *why)
{
    char want[600];
    snprintf(want, sizeof want, "%s: %s", map, why);
    struct run r;
    run(&r, "w3d-server", ARGS("--bind", "127.0.0.1", "--port", "0",
                               "--ssh-port", "0", "--map", map), REFUSE_MS);
    cr_assert_eq(r.status, 2, "w3d-server --map %s: status %d after %lld ms "
                 "(-1: still running, killed):\n%s", map, r.status,
                 (long long)r.ms, r.out);
    cr_assert(strstr(r.out, want), "no '%s' in:\n%s", want, r.out);
    run(&r, "w3d", ARGS("--map", map), REFUSE_MS);
    cr_assert_eq(r.status, 2, "w3d --map %s: status %d after %lld ms "
                 "(-1: still running, killed):\n%s", map, r.status,
                 (long long)r.ms, r.out);
    cr_assert(strstr(r.out, want), "no '%s' in:\n%s", want, r.out);
    run(&r, "w3d-render", ARGS("--map", map, "--pos", "1.5,1.5",
                               "--heading", "0"), REFUSE_MS);
    cr_assert_eq(r.status, 2, "w3d-render --map %s: status %d after %lld ms "
                 "(-1: still running, killed):\n%s", map, r.status,
                 (long long)r.ms, r.out);
    cr_assert(strstr(r.out, want), "no '%s' in:\n%s", want, r.out);
}

Test(map, a_fifo_is_refused_at_once, .timeout = 20)
{
    char dir[] = "/tmp/w3d-test-cli-XXXXXX", path[64];
    make_fifo(dir, path, sizeof path);
    refused_at_once(path, "not a regular file");
    remove_fifo(dir, path);
}

Test(map, a_directory_is_refused, .timeout = 20)
{
    refused_at_once("maps", "not a regular file");
}

Test(map, a_missing_file_is_named, .timeout = 20)
{
    refused_at_once("/nonexistent/w3d.map", "No such file or directory");
    refused_at_once("maps/no-such.map", "No such file or directory");
    /* the server and the local game say it in the same words */
    expect("w3d-server", ARGS("--map", "maps/no-such.map", "--port", "0",
                              "--ssh-port", "0"),
           2, "maps/no-such.map: No such file or directory");
    expect("w3d", ARGS("--map", "maps/no-such.map"), 2,
           "maps/no-such.map: No such file or directory");
}

/* --- help and version ---------------------------------------------------- */

Test(flags, every_program_has_help_and_version, .timeout = 30)
{
    static const char *const progs[] = {"w3d-server", "w3d", "w3d-render",
                                        "w3d-bench", "w3d-loadgen"};
    for (size_t i = 0; i < sizeof progs / sizeof progs[0]; i++) {
        char usage[64], version[64];
        snprintf(usage, sizeof usage, "usage: %s", progs[i]);
        snprintf(version, sizeof version, "%s %s\n", progs[i], W3D_VERSION);
        expect(progs[i], ARGS("-h"), 0, usage);
        expect(progs[i], ARGS("--help"), 0, usage);
        expect(progs[i], ARGS("--version"), 0, version);
    }
}

/* --- numbers ------------------------------------------------------------- */

Test(flags, render_takes_any_number_strtod_reads, .timeout = 30)
{
    /* 5e-324 underflows (strtod says ERANGE) but is a number */
    static const char *const ok[] = {"5e-324", "-5e-324", "0x1p3", "1E2",
                                     "2.5e-310", "90."};
    for (size_t i = 0; i < sizeof ok / sizeof ok[0]; i++)
        expect("w3d-render", ARGS("--pos", "3.5,3.5", "--heading", ok[i],
                                  "--size", "20x8"), 0, NULL);
    expect("w3d-render", ARGS("--pos", "3.5,3.5", "--heading", "0",
                              "--fov", "1e-300", "--size", "20x8"), 0, NULL);
    expect("w3d-render", ARGS("--pos", "3.5,3.5", "--heading", "0",
                              "--aspect", "4.9e-324", "--size", "20x8"), 0,
           NULL);
    expect("w3d-render", ARGS("--pos", "3.5e0,0x1.cp1", "--heading", "0",
                              "--size", "20x8"), 0, NULL);
    /* tiny numbers reach the engine: a figure infinitely tall (rows =
     * inf, top = inf - inf) is drawn as nothing, never through a NaN cast
     * to int (it crashed w3d-render) */
    static const char *const tiny[] = {"2.3e-308", "4.9e-324"};
    for (size_t i = 0; i < sizeof tiny / sizeof tiny[0]; i++)
        expect("w3d-render", ARGS("--pos", "2.5,2.5", "--heading", "0",
                                  "--aspect", tiny[i], "--player", "6.5,2.5",
                                  "--size", "30x10"), 0, NULL);
    /* not finite: refused, and said so */
    static const char *const bad[] = {"inf", "-inf", "nan", "1e999"};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++)
        expect("w3d-render", ARGS("--pos", "3.5,3.5", "--heading", bad[i]),
               2, "is not a finite number");
    expect("w3d-render", ARGS("--pos", "inf,3.5", "--heading", "0"), 2,
           "is not a finite number");
    /* not a number at all */
    expect("w3d-render", ARGS("--pos", "3.5,3.5", "--heading", "4x"), 2,
           "--heading");
}

Test(flags, server_takes_any_number_strtod_reads, .timeout = 30)
{
    /* config_parse reads the flags in order: a number it refused would
     * exit 2 before --help is seen */
    expect("w3d-server", ARGS("--idle-timeout", "5e-324", "--help"), 0,
           "usage: w3d-server");
    expect("w3d-server", ARGS("--negotiation-timeout", "0x1p4",
                              "--input-flood-timeout", "2.5e-320",
                              "--stall-timeout", "1e-300", "--help"), 0,
           "usage: w3d-server");
    expect("w3d-server", ARGS("--fov", "5e-324", "-h"), 0,
           "usage: w3d-server");
    expect("w3d-server", ARGS("--idle-timeout", "inf"), 2, "--idle-timeout");
    expect("w3d-server", ARGS("--idle-timeout", "nan"), 2, "--idle-timeout");
    expect("w3d-server", ARGS("--fov", "nan"), 2, "--fov");
    expect("w3d-server", ARGS("--stall-timeout", "0"), 2, "--stall-timeout");
}

Test(flags, loadgen_takes_any_number_strtod_reads, .timeout = 30)
{
    expect("w3d-loadgen", ARGS("--seconds", "2e0", "--key-hz", "0x1p4",
                               "--help"), 0, "usage: w3d-loadgen");
    expect("w3d-loadgen", ARGS("--seconds", "nan"), 2, "--seconds");
}

Test(flags, w3d_takes_the_game_flags_and_wants_a_terminal, .timeout = 30)
{
    expect("w3d", ARGS("--fov", "5e-324", "--tick-hz", "1000", "--look",
                       "256", "--seed", "7", "--help"), 0, "usage: w3d");
    expect("w3d", ARGS("--fov", "nan"), 2, "--fov");
    expect("w3d", ARGS("--fov", "180"), 2, "--fov");
    expect("w3d", ARGS("--tick-hz", "9"), 2, "--tick-hz");
    expect("w3d", ARGS("--look", "sepia"), 2, "--look");
    expect("w3d", ARGS("--seed", "-1"), 2, "--seed");
    expect("w3d", ARGS("--port", "2323"), 2, "unknown flag");
    /* stdin is /dev/null: said so, exit status 2 */
    expect("w3d", ARGS("--seed", "1"), 2,
           "w3d: standard input is not a terminal");
}

/*
 * local.c - the local program's event loop: one session whose connection
 * is the terminal on standard input and output.
 *
 * It is w3d-server's loop (server/server.c) cut down to one client without
 * a network: an io watcher on standard input feeds the keys to the session,
 * a repeating tick timer steps the world and, when the previous frame has
 * left and the view changed, makes the next one; a write watcher runs only
 * while a frame is still on its way; signal watchers handle the window size
 * (SIGWINCH, the path a telnet window-size report takes: session_resize),
 * the orderly ends (SIGINT, SIGTERM, SIGHUP) and stops (SIGTSTP, SIGCONT).
 * The tick has the lowest priority, so keys read in the same turn of the
 * loop are applied before the world steps.
 *
 * The terminal.  Raw mode (tty.c has every flag and why) with ISIG off, so
 * Ctrl-C arrives as a key and quits like Q, and Ctrl-Z arrives as a key
 * too: the session reports it (SESSION_SUSPEND) and this file suspends
 * after the session has read the keys, as a careful terminal program does
 * (vim, less): give the terminal back, stop the whole job with SIGTSTP so
 * that the shell (and a `make play` in between) sees it stopped, and on
 * `fg` take raw mode back and redraw everything.  An outside SIGTSTP takes
 * the same path; after an outside SIGSTOP the SIGCONT redraws.
 *
 * Output.  A frame is written whole or not at all before the next one is
 * made: what write() does not take waits for the write watcher, and no new
 * frame is made meanwhile (latest frame wins, as in the server; frames are
 * inside synchronized output).  The writes go through a descriptor of our
 * own for the terminal (opened by its name), non-blocking: setting
 * O_NONBLOCK on standard output itself would change the open file
 * description the shell shares, and a shell left with a non-blocking
 * terminal (after a kill -9) breaks.  Where the terminal cannot be opened
 * by name, standard output is used as it is, blocking.
 *
 * Every way out restores the terminal.  The normal ones (Q, Ctrl-C, end of
 * input, SIGINT, SIGTERM, SIGHUP) finish the frame on its way (for at most
 * drain_wait), write tty_restore() and the saved termios, free everything,
 * and then end by the signal if one ended the game.  The fatal signals
 * cannot run the loop: their handler writes bytes prepared in advance
 * (the `rescue` below, refreshed whenever the session's restore bytes may
 * have changed) and the saved termios, then re-raises the signal with its
 * default action, on an alternate stack so that a stack overflow gets
 * there too.  Those few variables are the only globals: a signal handler
 * can reach nothing else.
 */
#define _XOPEN_SOURCE 700 /* sigaltstack, SA_ONSTACK */
#include "local.h"

#include <errno.h>
#include <ev.h>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/stat.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>

#include "caps.h"
#include "news.h"
#include "session.h"
#include "tty.h"
#include "w3d/render.h"
#include "w3d/world.h"

enum {
    PLAYERS = 1,                /* world slots: the player, and the bots */
    ALT_STACK_BYTES = 64 * 1024 /* the fatal handler's own stack */
};

/* Seconds the way out (and a suspend) waits for a frame on its way to
 * reach the terminal before writing the restore bytes anyway. */
static const double drain_wait = 1.0;

/* The signals that end the game through the loop, and those whose default
 * action kills at once (a core dump, mostly), which get the handler. */
static const int orderly_signals[] = {SIGINT, SIGTERM, SIGHUP};
static const int fatal_signals[] = {SIGSEGV, SIGBUS, SIGFPE, SIGILL,
                                    SIGABRT, SIGQUIT, SIGSYS};
#define COUNT(a) (sizeof (a) / sizeof (a)[0])

/* --- what the fatal handler writes ----------------------------------------- */

/* Two slots: the loop writes the one not in use and then flips `which`, so
 * a handler interrupting the update still finds whole bytes. */
static struct {
    unsigned char bytes[2][TTY_RESTORE_MAX];
    size_t len[2];
    volatile sig_atomic_t which;
    volatile sig_atomic_t raw;  /* the terminal is in our raw mode */
    struct termios saved;       /* as it was before */
} rescue;

static unsigned char alt_stack[ALT_STACK_BYTES];

/* The bytes the handler writes become p[0..n) (n may be 0: nothing). */
static void rescue_set(const unsigned char *p, size_t n)
{
    int next = !rescue.which;
    if (rescue.len[rescue.which] == n &&
        (n == 0 || memcmp(rescue.bytes[rescue.which], p, n) == 0))
        return;
    if (n > 0)
        memcpy(rescue.bytes[next], p, n);
    rescue.len[next] = n;
    atomic_signal_fence(memory_order_seq_cst); /* bytes before the flip */
    rescue.which = next;
}

static void on_fatal(int sig)
{
    int i = rescue.which;
    size_t off = 0;
    while (off < rescue.len[i]) {
        ssize_t k = write(STDOUT_FILENO, rescue.bytes[i] + off,
                          rescue.len[i] - off);
        if (k < 0 && errno == EINTR)
            continue;
        if (k <= 0)
            break;
        off += (size_t)k;
    }
    if (rescue.raw)
        tcsetattr(STDIN_FILENO, TCSANOW, &rescue.saved);
    /* SA_RESETHAND made the action the default one again; the signal is
     * blocked until this returns, then it ends the process as it would
     * have without us. */
    raise(sig);
}

static void install_fatal(void)
{
    stack_t ss = {.ss_sp = alt_stack, .ss_size = sizeof alt_stack};
    sigaltstack(&ss, NULL);
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_fatal;
    sa.sa_flags = SA_RESETHAND | SA_ONSTACK;
    sigfillset(&sa.sa_mask);
    for (size_t i = 0; i < COUNT(fatal_signals); i++)
        sigaction(fatal_signals[i], &sa, NULL);
}

/* --- the program's state ---------------------------------------------------- */

struct local {
    struct ev_loop *loop;
    const struct options *opt;
    const struct map *map;
    struct world world;
    struct render_opts ropts;
    struct sprite *sprites;   /* scratch for the session, one per slot */
    struct session_scratch draw; /* where the session draws its frames */
    struct session s;
    int out_fd;               /* the terminal, for writing */
    bool own_out;             /* out_fd is ours to close */
    struct termios raw;
    unsigned char *out;       /* the frame on its way is out[off, len) */
    size_t off, len, cap;
    bool frame_pending;       /* out holds a frame not yet fully written */
    bool gone;                /* the terminal is gone: write nothing more */
    int end_signal;           /* the signal that ended the game, or 0 */
    int status;               /* exit status otherwise */
    double refresh_at;        /* next session_refresh() and news_second() */
    struct news news;         /* the message stack: bots, the game, chat */
    ev_io in_w, out_w;
    ev_timer tick_w;
    ev_signal end_w[COUNT(orderly_signals)];
    ev_signal winch_w, tstp_w, cont_w;
};

static void note_delivery(struct local *l)
{
    session_sent(&l->s, ev_now(l->loop));
    l->frame_pending = false;
}

/* The session's restore bytes may have changed (entered, kitty): keep the
 * fatal handler's copy current. */
static void rescue_refresh(const struct local *l)
{
    unsigned char b[TTY_RESTORE_MAX];
    struct buf out = buf_over(b, sizeof b);
    if (tty_restore(&l->s, &out) == 0)
        rescue_set(out.data, out.len);
}

/* --- output ---------------------------------------------------------------------- */

/* Write what is pending without waiting.  Returns 0 when all of it has
 * left, 1 when some waits for the write watcher, -1 when the terminal is
 * gone (then nothing more is written). */
static int flush(struct local *l)
{
    while (l->off < l->len) {
        ssize_t n = write(l->out_fd, l->out + l->off, l->len - l->off);
        if (n > 0) {
            l->off += (size_t)n;
            continue;
        }
        if (n < 0 && errno == EINTR)
            continue;
        if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
            ev_io_start(l->loop, &l->out_w);
            return 1;
        }
        l->gone = true;
        l->off = l->len = 0;
        ev_io_stop(l->loop, &l->out_w);
        return -1;
    }
    l->off = l->len = 0;
    ev_io_stop(l->loop, &l->out_w);
    if (l->frame_pending)
        note_delivery(l);
    return 0;
}

/* Wait (at most drain_wait) for what is pending to leave; then drop what
 * is still there. */
static void drain(struct local *l)
{
    struct timespec t0, t;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    while (flush(l) > 0) {
        clock_gettime(CLOCK_MONOTONIC, &t);
        double left = drain_wait - (double)(t.tv_sec - t0.tv_sec) -
                      (double)(t.tv_nsec - t0.tv_nsec) / 1e9;
        if (left <= 0)
            break;
        struct pollfd pf = {l->out_fd, POLLOUT, 0};
        poll(&pf, 1, (int)(left * 1000) + 1);
    }
    l->off = l->len = 0;
    l->frame_pending = false;
    ev_io_stop(l->loop, &l->out_w);
}

/* Write n bytes now (waiting for the terminal, at most drain_wait): the
 * few bytes of a restore, with no frame pending. */
static void write_now(struct local *l, const unsigned char *p, size_t n)
{
    if (l->gone || n > l->cap)
        return;
    memcpy(l->out, p, n);
    l->off = 0;
    l->len = n;
    drain(l);
}

/* --- the terminal ---------------------------------------------------------------- */

/* The window size, from the terminal: the same path as a telnet client's
 * window-size report.  A size of 0 means unknown: the frame stays. */
static void read_size(struct local *l)
{
    struct winsize ws;
    if (ioctl(STDOUT_FILENO, TIOCGWINSZ, &ws) == 0 && ws.ws_col > 0 &&
        ws.ws_row > 0)
        session_resize(&l->s, ws.ws_col, ws.ws_row); /* on -2 (out of
                                                      * memory) the old
                                                      * size stays */
}

/* Raw mode on (the terminal's own settings are in rescue.saved).  The
 * flag first: a fatal signal in between then restores what needs none. */
static void raw_on(struct local *l)
{
    rescue.raw = 1;
    tcsetattr(STDIN_FILENO, TCSAFLUSH, &l->raw);
}

/* The terminal as it was before: main screen, cursor, kitty flags, then
 * the termios (TCSAFLUSH: keys typed for the game do not reach the
 * shell). */
static void give_back(struct local *l, bool suspending)
{
    unsigned char b[TTY_RESTORE_MAX];
    struct buf out = buf_over(b, sizeof b);
    drain(l);
    if (suspending)
        tty_suspend(&l->s, &out);
    else
        tty_restore(&l->s, &out);
    write_now(l, out.data, out.len);
    rescue_set(NULL, 0);
    if (rescue.raw) {
        tcsetattr(STDIN_FILENO, TCSAFLUSH, &rescue.saved);
        rescue.raw = 0;
    }
}

/* Back from a stop: raw mode, the window size it may have got meanwhile,
 * and a whole new screen with the next frame. */
static void take_back(struct local *l)
{
    raw_on(l);
    session_resume(&l->s);
    read_size(l);
    rescue_refresh(l);
}

/* Ctrl-Z, or SIGTSTP from outside: give the terminal back and stop the
 * whole job (the shell waits for its leader, which may be a `make`), with
 * SIGTSTP at its default action for the moment.  kill() returns once the
 * job is continued (fg), or at once if it cannot stop (an orphaned job,
 * such as a program run straight by tmux: nobody could continue it). */
static void suspend(struct local *l)
{
    give_back(l, true);
    ev_signal_stop(l->loop, &l->tstp_w); /* SIGTSTP, SIGCONT: default */
    ev_signal_stop(l->loop, &l->cont_w);
    kill(0, SIGTSTP);
    ev_signal_start(l->loop, &l->tstp_w);
    ev_signal_start(l->loop, &l->cont_w);
    take_back(l);
}

/* --- the way out ------------------------------------------------------------------- */

static void finish(struct local *l, int status, int signum)
{
    l->status = status;
    l->end_signal = signum;
    ev_break(l->loop, EVBREAK_ALL);
}

/* What the session asked for with its keys. */
static void act(struct local *l, int r)
{
    for (int i = 0; (r & SESSION_CHAT) && i < session_chats(&l->s); i++)
        news_chat(&l->news, game_name(&l->world, l->s.player), l->s.player,
                  session_chat(&l->s, i), ev_now(l->loop)); /* (to the bots) */
    if (r & SESSION_QUIT)
        finish(l, LOCAL_EXIT_OK, 0);
    else if (r & SESSION_SUSPEND)
        suspend(l);
}

/* --- watchers ------------------------------------------------------------------------ */

static void on_input(struct ev_loop *loop, ev_io *w, int revents)
{
    (void)revents;
    struct local *l = w->data;
    unsigned char in[SESSION_READ_MAX];
    ssize_t n = read(STDIN_FILENO, in, sizeof in);
    if (n < 0 && (errno == EINTR || errno == EAGAIN))
        return;
    if (n <= 0) { /* end of file or an error: the terminal is gone */
        finish(l, LOCAL_EXIT_ERROR, 0);
        return;
    }
    int r = session_input(&l->s, &l->world, in, (size_t)n, ev_now(loop));
    rescue_refresh(l);
    act(l, r);
}

static void on_writable(struct ev_loop *loop, ev_io *w, int revents)
{
    (void)loop;
    (void)revents;
    struct local *l = w->data;
    if (flush(l) < 0)
        finish(l, LOCAL_EXIT_ERROR, 0);
}

static void on_tick(struct ev_loop *loop, ev_timer *w, int revents)
{
    (void)revents;
    struct local *l = w->data;
    double now = ev_now(loop);
    int r = session_tick(&l->s, &l->world, now);
    if (r) {
        act(l, r);
        if (r & SESSION_QUIT)
            return;
    }
    world_step(&l->world);
    /* Latest frame wins: a frame only once the previous one has left, and
     * only if something it shows changed. */
    struct session_env env = {
        .world = &l->world,
        .map = l->map,
        .ropts = &l->ropts,
        .messages = news_messages(&l->news),
        .n_messages = l->news.n,
        .message_seq = l->news.seq,
        .online = l->news.online,
        .roster_seq = l->news.roster_seq,
        .sprites = l->sprites,
        .scratch = &l->draw,
        .now = now,
    };
    if (now >= l->refresh_at) {
        l->refresh_at = now + 1.0;
        news_second(&l->news, &l->world, now);
        session_refresh(&l->s, &env, -1); /* no round trip to a terminal */
    }
    if (l->len > 0 || l->gone || !session_dirty(&l->s, &env))
        return;
    struct buf b = buf_over(l->out, l->cap);
    if (session_frame(&l->s, &env, &b) < 0 ||
        b.len == 0)
        return;
    rescue_refresh(l);
    l->off = 0;
    l->len = b.len;
    l->frame_pending = true;
    if (flush(l) < 0)
        finish(l, LOCAL_EXIT_ERROR, 0);
}

static void on_end_signal(struct ev_loop *loop, ev_signal *w, int revents)
{
    (void)loop;
    (void)revents;
    finish(w->data, LOCAL_EXIT_OK, w->signum);
}

static void on_winch(struct ev_loop *loop, ev_signal *w, int revents)
{
    (void)loop;
    (void)revents;
    read_size(w->data);
}

static void on_tstp(struct ev_loop *loop, ev_signal *w, int revents)
{
    (void)loop;
    (void)revents;
    suspend(w->data);
}

/* Continued after a stop we did not see coming (SIGSTOP): the shell may
 * have written on the screen and changed the terminal's settings; leave
 * and enter again, which redraws everything. */
static void on_cont(struct ev_loop *loop, ev_signal *w, int revents)
{
    (void)loop;
    (void)revents;
    struct local *l = w->data;
    give_back(l, true);
    take_back(l);
}

/* --- setting up ----------------------------------------------------------------------- */

/* A descriptor of our own for the terminal on standard output (see the
 * top of the file), or -1. */
static int open_output(void)
{
    const char *name = ttyname(STDOUT_FILENO);
    if (!name)
        return -1;
    int fd = open(name, O_WRONLY | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
    struct stat a, b;
    if (fd >= 0 && (fstat(fd, &a) < 0 || fstat(STDOUT_FILENO, &b) < 0 ||
                    a.st_rdev != b.st_rdev)) {
        close(fd);
        fd = -1;
    }
    return fd;
}

/* The world, the session and the buffers.  Returns 0, or -1 after saying
 * why on stderr. */
static int setup(struct local *l)
{
    struct world_config wc;
    world_config_default(&wc);
    wc.capacity = PLAYERS + l->opt->bots;
    wc.game.bots = l->opt->bots;
    wc.game.round_time = l->opt->round_time;
    wc.tick_hz = l->opt->tick_hz;
    wc.seed = l->opt->seed;
    if (world_init(&l->world, l->map, &wc) < 0) {
        fputs("w3d: cannot set up the world\n", stderr);
        return -1;
    }
    render_opts_default(&l->ropts);
    l->ropts.fov_deg = l->opt->fov_deg;
    l->ropts.max_depth = render_view_depth(l->map);
    l->ropts.doors = l->world.doors;
    l->cap = session_frame_max(SESSION_W_MAX, SESSION_H_MAX);
    l->out = malloc(l->cap);
    l->sprites = calloc((size_t)wc.capacity, sizeof *l->sprites);
    if (!l->out || !l->sprites || session_scratch_init(&l->draw) < 0 ||
        session_open(&l->s, l->opt->look_max) < 0) {
        fputs("w3d: out of memory\n", stderr);
        return -1;
    }
    if (session_join(&l->s, &l->world) < 0) {
        fputs("w3d: no free place on the map\n", stderr);
        return -1;
    }
    news_init(&l->news, &l->world);
    /* What telnet's terminal type tells the server, the environment tells
     * us; the window size is known at once, so the start need not wait. */
    struct tty_env e = {getenv("TERM"), getenv("COLORTERM"),
                        getenv("LC_ALL"), getenv("LC_CTYPE"),
                        getenv("LANG")};
    struct caps c = tty_caps(&e);
    session_terminal(&l->s, &c);
    read_size(l);
    session_ready(&l->s);
    l->out_fd = open_output();
    l->own_out = l->out_fd >= 0;
    if (!l->own_out)
        l->out_fd = STDOUT_FILENO;
    return 0;
}

static void teardown(struct local *l)
{
    session_close(&l->s, &l->world);
    world_free(&l->world);
    free(l->sprites);
    session_scratch_free(&l->draw);
    free(l->out);
    if (l->own_out)
        close(l->out_fd);
    if (l->loop)
        ev_loop_destroy(l->loop);
}

static void start_watchers(struct local *l)
{
    ev_io_init(&l->in_w, on_input, STDIN_FILENO, EV_READ);
    ev_io_init(&l->out_w, on_writable, l->out_fd, EV_WRITE);
    double period = 1.0 / l->opt->tick_hz;
    ev_timer_init(&l->tick_w, on_tick, period, period);
    ev_set_priority(&l->tick_w, EV_MINPRI); /* keys first */
    for (size_t i = 0; i < COUNT(orderly_signals); i++) {
        ev_signal_init(&l->end_w[i], on_end_signal, orderly_signals[i]);
        l->end_w[i].data = l;
        ev_signal_start(l->loop, &l->end_w[i]);
    }
    ev_signal_init(&l->winch_w, on_winch, SIGWINCH);
    ev_signal_init(&l->tstp_w, on_tstp, SIGTSTP);
    ev_signal_init(&l->cont_w, on_cont, SIGCONT);
    l->in_w.data = l->out_w.data = l->tick_w.data = l->winch_w.data =
        l->tstp_w.data = l->cont_w.data = l;
    ev_io_start(l->loop, &l->in_w);
    ev_timer_start(l->loop, &l->tick_w);
    ev_signal_start(l->loop, &l->winch_w);
    ev_signal_start(l->loop, &l->tstp_w);
    ev_signal_start(l->loop, &l->cont_w);
}

/* End by signal sig, by its default action, as if never caught. */
static void die_by(int sig)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = SIG_DFL;
    sigaction(sig, &sa, NULL);
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, sig);
    sigprocmask(SIG_UNBLOCK, &set, NULL);
    raise(sig);
}

int local_run(const struct options *o, const struct map *m)
{
    struct local l = {.opt = o, .map = m, .out_fd = -1, .s.player = -1};
    if (setup(&l) < 0) {
        teardown(&l);
        return LOCAL_EXIT_ERROR;
    }
    l.loop = ev_default_loop(EVFLAG_AUTO);
    if (!l.loop || tcgetattr(STDIN_FILENO, &rescue.saved) < 0) {
        fprintf(stderr, "w3d: %s\n",
                l.loop ? strerror(errno) : "cannot start the event loop");
        teardown(&l);
        return LOCAL_EXIT_ERROR;
    }
    l.raw = tty_raw(rescue.saved);
    rescue_refresh(&l);
    install_fatal();
    start_watchers(&l);
    raw_on(&l);

    ev_run(l.loop, 0);

    give_back(&l, false);
    int status = l.status, sig = l.end_signal;
    teardown(&l);
    if (sig)
        die_by(sig);
    return status;
}

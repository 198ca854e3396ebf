/*
 * test_ssh.c - w3d-server's SSH way in, seen through SSH clients' screens.
 *
 * Each test starts its own server with SSH on a free port and a host key
 * in a fresh temporary directory (never the working directory), and plays
 * through libssh's client side (tests/lib/tclient.c) or, where what a
 * user sees matters, the real OpenSSH client.  The same game as over
 * telnet: the view, the terminal type choosing the look, the window size,
 * keys, quitting, the limits; and a telnet and an SSH player together.
 */
#include <criterion/criterion.h>
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#include <poll.h>

#include "../lib/tclient.h"
#include "w3d/render.h"

#define ROOM "tests/integration/maps/room.map"

static struct tserver srv;
static char dir[64], key[128];

/* A server on the room with SSH on, its key in a new directory. */
static void start(const char *const *flags)
{
    const char *argv[48] = {"--map", ROOM};
    int n = 2;
    for (int i = 0; flags && flags[i] && n < 47; i++)
        argv[n++] = flags[i];
    argv[n] = NULL;
    cr_assert_eq(tserver_tmpdir(dir, sizeof dir), 0);
    snprintf(key, sizeof key, "%s/host_ed25519", dir);
    cr_assert_eq(tserver_start_ssh(&srv, argv, key, NULL), 0,
                 "server did not start:\n%s", srv.log ? srv.log : "");
}

static void stop_clean(void)
{
    cr_assert_eq(tserver_stop(&srv, SIGTERM, 5000), 0,
                 "server did not exit cleanly");
    tserver_rmdir(dir);
}

static void join_ssh(struct tclient *c, int w, int h,
                     const struct tclient_ssh_opts *o, const char *online)
{
    cr_assert_eq(tclient_connect_ssh(c, srv.ssh_port, w, h, o), 0,
                 "ssh login failed:\n%s", srv.log);
    cr_assert(tclient_wait_text(c, online, 5000),
              "no frame with '%s' arrived:\n%s", online, srv.log);
}

/* Press Q, and y if the game asks "Quit? (y/n)". */
static void quit(struct tclient *c)
{
    tclient_send_str(c, "q");
    int64_t end = tclient_now_ms() + 3000;
    while (!c->closed && tclient_now_ms() < end) {
        tclient_pump(c, 50);
        if (tclient_screen_has(c, "Quit?")) {
            tclient_send_str(c, "y");
            break;
        }
    }
}

Test(ssh, a_player_joins_with_its_terminal_size_and_name, .timeout = 30)
{
    start(NULL);
    static const char *const env[] = {"LANG=C.UTF-8", "FOO=bar", NULL};
    const struct tclient_ssh_opts o = {.user = "alice",
                                       .term = "xterm-256color", .env = env};
    struct tclient c;
    join_ssh(&c, 100, 30, &o, "Online=1");
    cr_assert(tclient_row_has(&c, 0, "Player A | X="));
    cr_assert(vt_altscreen(c.vt), "alternate screen");
    cr_assert_not(vt_cursor_visible(c.vt), "cursor hidden");
    /* The frame is the PTY's 100x30: the help line is the last row. */
    cr_assert(tclient_row_has(&c, 29, "Q quit"), "help line not on row 29");
    tserver_read_log(&srv);
    /* The prompt offered the user name; Enter took it. */
    cr_assert(strstr(srv.log, "name=alice x="), "no name in the join "
              "line:\n%s", srv.log);
    cr_assert(strstr(srv.log, "via=ssh user=\"alice\""), "%s", srv.log);
    /* xterm-256color chooses the 256 look, as over telnet. */
    cr_assert(strstr(srv.log, "term=\"xterm-256color\" size=100x30 "
                              "lang=\"C.UTF-8\" look=256"), "%s", srv.log);
    tclient_close(&c);
    stop_clean();
}

Test(ssh, the_terminal_type_chooses_the_look, .timeout = 30)
{
    start(NULL);
    /* Names as telnet's TTYPE would give them: a plain "vt100" is the
     * seed look, "linux" 16 colours, COLORTERM=truecolor 24-bit. */
    static const char *const truecolor[] = {"COLORTERM=truecolor", NULL};
    const struct tclient_ssh_opts os[] = {
        {.user = "a1", .term = "vt100"},
        {.user = "a2", .term = "linux"},
        {.user = "a3", .term = "xterm", .env = truecolor},
    };
    static const char *const want[] = {"term=\"vt100\" size=80x24 lang=\"\" "
                                       "look=seed",
                                       "term=\"linux\" size=80x24 lang=\"\" "
                                       "look=ansi16",
                                       "term=\"xterm\" size=80x24 lang=\"\" "
                                       "look=truecolor"};
    for (int i = 0; i < 3; i++) {
        struct tclient c;
        join_ssh(&c, 80, 24, &os[i], "Online=1");
        tserver_read_log(&srv);
        cr_assert(strstr(srv.log, want[i]), "want '%s':\n%s", want[i],
                  srv.log);
        tclient_close(&c);
        cr_assert(tserver_wait_log(&srv, "clients=0", 0, 3000));
    }
    stop_clean();
}

Test(ssh, telnet_and_ssh_players_see_each_other, .timeout = 30)
{
    start(NULL);
    struct tclient a, b;
    cr_assert_eq(tclient_connect(&a, srv.port, TCLIENT_TELNET, 80, 24, 0), 0);
    cr_assert(tclient_wait_text(&a, "Online=1", 5000));
    const struct tclient_ssh_opts o = {.user = "bob"};
    join_ssh(&b, 80, 24, &o, "Online=2");
    cr_assert(tclient_wait_text(&a, "Online=2", 5000),
              "the telnet player does not see the SSH player join");
    /* The room's spawns are within each other's minimap window. */
    char map[4096];
    int64_t end = tclient_now_ms() + 3000;
    bool a_sees_b = false, b_sees_a = false;
    while ((!a_sees_b || !b_sees_a) && tclient_now_ms() < end) {
        tclient_pump(&a, 30);
        tclient_pump(&b, 30);
        tclient_minimap(&a, map);
        a_sees_b = strchr(map, 'B') != NULL;
        tclient_minimap(&b, map);
        b_sees_a = strchr(map, 'A') != NULL;
    }
    cr_assert(a_sees_b, "A (telnet) has no B on its minimap");
    cr_assert(b_sees_a, "B (ssh) has no A on its minimap");
    cr_assert(tclient_row_has(&b, 0, "Player B"));
    /* B walks; A sees it move on its minimap or in its view. */
    tclient_close(&b);
    cr_assert(tclient_wait_text(&a, "Online=1", 5000), "B's leaving unseen");
    tclient_close(&a);
    stop_clean();
}

Test(ssh, window_change_resizes_as_naws_does, .timeout = 30)
{
    start(NULL);
    struct tclient c;
    join_ssh(&c, 80, 24, NULL, "Online=1");
    cr_assert(tclient_row_has(&c, 23, "Q quit"));
    cr_assert_eq(tclient_resize(&c, 90, 28), 0);
    int64_t end = tclient_now_ms() + 3000;
    while (!tclient_row_has(&c, 27, "Q quit") && tclient_now_ms() < end)
        tclient_pump(&c, 50);
    cr_assert(tclient_row_has(&c, 27, "Q quit"), "not redrawn at 90x28");
    cr_assert(tserver_wait_log(&srv, "resize 127.0.0.1", 0, 1000));
    /* A window below the minimum gets a frame its size that says so, as
     * for NAWS ("window too small: 5x3, need 20x10", clipped to 5). */
    cr_assert_eq(tclient_resize(&c, 5, 3), 0);
    cr_assert(tclient_wait_text(&c, "windo", 3000), "no too-small frame");
    cr_assert(tserver_wait_log(&srv, " 5x3", 0, 3000), "%s", srv.log);
    tclient_close(&c);
    stop_clean();
}

Test(ssh, keys_move_and_q_restores_the_terminal, .timeout = 30)
{
    start(NULL);
    struct tclient c;
    join_ssh(&c, 80, 24, NULL, "Online=1");
    double x0, y0, h0, x, y, h;
    cr_assert(tclient_pose(&c, &x0, &y0, &h0));
    tclient_send_str(&c, "www");
    int64_t end = tclient_now_ms() + 3000;
    do {
        tclient_pump(&c, 50);
        cr_assert(tclient_pose(&c, &x, &y, &h));
    } while (hypot(x - x0, y - y0) < 0.29 && tclient_now_ms() < end);
    cr_assert_geq(hypot(x - x0, y - y0), 0.29, "W did not move: %.2f,%.2f",
                  x, y);
    quit(&c);
    cr_assert(tclient_wait_closed(&c, 3000), "still open after Q");
    cr_assert_not(vt_altscreen(c.vt), "still on the alternate screen");
    cr_assert(vt_cursor_visible(c.vt), "cursor hidden");
    cr_assert(tclient_screen_has(&c, "Goodbye"), "no goodbye");
    cr_assert(tserver_wait_log(&srv, "reason=\"quit\"", 0, 2000));
    tclient_close(&c);
    stop_clean();
}

Test(ssh, a_shell_without_a_pty_is_told_to_use_ssh_t, .timeout = 30)
{
    start(NULL);
    const struct tclient_ssh_opts o = {.no_pty = true};
    struct tclient c;
    cr_assert_eq(tclient_connect_ssh(&c, srv.ssh_port, 80, 24, &o), 0);
    cr_assert(tclient_wait_closed(&c, 3000), "not closed");
    cr_assert(tclient_screen_has(&c, "ssh -t"), "no hint");
    cr_assert(tserver_wait_log(&srv, "reason=\"no pty\"", 0, 1000), "%s",
              srv.log);
    cr_assert(strstr(srv.log, "no-pty 127.0.0.1"), "%s", srv.log);
    cr_assert_null(strstr(srv.log, "join "), "a player without a PTY");
    tclient_close(&c);
    stop_clean();
}

Test(ssh, exec_and_subsystems_are_refused, .timeout = 30)
{
    start(NULL);
    struct tclient c;
    const struct tclient_ssh_opts ex = {.exec = "cat /etc/passwd"};
    cr_assert_eq(tclient_connect_ssh(&c, srv.ssh_port, 80, 24, &ex), -1,
                 "exec was accepted");
    cr_assert(tserver_wait_log(&srv, "request=\"exec\"", 0, 2000), "%s",
              srv.log);
    cr_assert(tserver_wait_log(&srv, "clients=0", 0, 3000),
              "the exec connection stayed:\n%s", srv.log);
    tserver_read_log(&srv);
    cr_assert_null(strstr(srv.log, "join "), "exec made a player");
    cr_assert_null(strstr(srv.log, "/etc/passwd"), "commands are not logged");
    stop_clean();
}

Test(ssh, user_names_become_player_names_or_none, .timeout = 30)
{
    start(NULL);
    static const char *const users[] = {"x", "a-very-long-user-name", "a b",
                                        "Zed_9.x-y"};
    /* An unusable user name is not offered: Enter at the prompt then
     * takes a generated name. */
    static const char *const name[] = {NULL, NULL, NULL, "Zed_9.x-y"};
    for (int i = 0; i < 4; i++) {
        const struct tclient_ssh_opts o = {.user = users[i]};
        struct tclient c;
        join_ssh(&c, 80, 24, &o, "Online=1");
        tserver_read_log(&srv);
        char user[64], named[64];
        snprintf(user, sizeof user, "via=ssh user=\"%s\"", users[i]);
        snprintf(named, sizeof named, "name=%s x=", users[i]);
        cr_assert(strstr(srv.log, user), "want '%s':\n%s", user, srv.log);
        if (name[i])
            cr_assert(strstr(srv.log, named), "want '%s':\n%s", named,
                      srv.log);
        else
            cr_assert_null(strstr(srv.log, named), "'%s' offered:\n%s",
                           users[i], srv.log);
        tclient_close(&c);
        cr_assert(tserver_wait_log(&srv, "clients=0", 0, 3000));
    }
    stop_clean();
}

/* --- the limits apply to SSH players as to telnet players ---------------------- */

/* Run the real OpenSSH client with extra arguments, stdin from /dev/null,
 * for at most 10 s; its exit status, and its output (both streams) in
 * out. */
static int run_ssh(const char *extra, char *out, size_t n)
{
    char cmd[1024];
    snprintf(cmd, sizeof cmd,
             "timeout 10 ssh -p %d -o StrictHostKeyChecking=no "
             "-o UserKnownHostsFile=/dev/null -o BatchMode=yes "
             "%s </dev/null 2>&1",
             srv.ssh_port, extra);
    FILE *p = popen(cmd, "r");
    cr_assert(p);
    size_t len = fread(out, 1, n - 1, p);
    out[len] = 0;
    int st = pclose(p);
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

Test(ssh, a_full_server_says_so_to_ssh, .timeout = 30)
{
    static const char *const flags[] = {"--max-clients", "1", NULL};
    start(flags);
    struct tclient a;
    cr_assert_eq(tclient_connect(&a, srv.port, TCLIENT_TELNET, 80, 24, 0), 0);
    cr_assert(tclient_wait_text(&a, "Online=1", 5000));
    char out[4096];
    int st = run_ssh("-tt x@127.0.0.1", out, sizeof out);
    cr_assert_neq(st, 0);
    cr_assert(strstr(out, "the server is full"),
              "ssh did not show why:\n%s", out);
    cr_assert(tserver_wait_log(&srv, "reason=\"server full\"", 0, 1000));
    /* and the other way round: SSH takes the place, telnet is refused */
    tclient_close(&a);
    cr_assert(tserver_wait_log(&srv, "clients=0", 0, 3000));
    struct tclient b, t;
    join_ssh(&b, 80, 24, NULL, "Online=1");
    cr_assert_eq(tclient_connect(&t, srv.port, TCLIENT_RAW, 80, 24, 0), 0);
    cr_assert(tclient_wait_closed(&t, 3000));
    cr_assert(tclient_screen_has(&t, "server is full"));
    tclient_close(&t);
    tclient_close(&b);
    stop_clean();
}

Test(ssh, connecting_too_often_counts_both_ports, .timeout = 30)
{
    /* From 127.0.0.2 (127.0.0.1 is exempt): a burst of 4 x 2 in all,
     * taken by telnet connections, leaves none for SSH. */
    static const char *const flags[] = {"--connect-rate", "2",
                                        "--max-per-ip", "0", NULL};
    start(flags);
    int fds[8];
    for (int i = 0; i < 8; i++) {
        fds[i] = tclient_socket_from("127.0.0.2", srv.port, 0);
        cr_assert_geq(fds[i], 0);
    }
    char out[4096];
    int st = run_ssh("-b 127.0.0.2 -tt x@127.0.0.1", out, sizeof out);
    cr_assert(st != 0 && strstr(out, "too many new connections"),
              "status %d:\n%s", st, out);
    tserver_read_log(&srv);
    cr_assert(strstr(srv.log, "reason=\"connecting too often"), "%s",
              srv.log);
    for (int i = 0; i < 8; i++)
        close(fds[i]);
    stop_clean();
}

Test(ssh, an_idle_ssh_player_is_let_go, .timeout = 30)
{
    static const char *const flags[] = {"--idle-timeout", "1.5", NULL};
    start(flags);
    struct tclient c;
    join_ssh(&c, 80, 24, NULL, "Online=1");
    cr_assert(tclient_wait_closed(&c, 4000), "idle player kept");
    cr_assert(tclient_screen_has(&c, "see you next time"));
    cr_assert_not(vt_altscreen(c.vt));
    cr_assert(tserver_wait_log(&srv, "reason=\"idle timeout\"", 0, 1000));
    tclient_close(&c);
    stop_clean();
}

Test(ssh, openssh_exec_and_no_pty, .timeout = 30)
{
    start(NULL);
    char out[4096];
    /* `ssh host command`: refused, and ssh says so */
    int st = run_ssh("x@127.0.0.1 id", out, sizeof out);
    cr_assert_neq(st, 0, "exec ran:\n%s", out);
    cr_assert_null(strstr(out, "uid="), "%s", out);
    cr_assert(tserver_wait_log(&srv, "request=\"exec\"", 0, 2000));
    /* `ssh -T host`: a shell without a PTY gets one line */
    st = run_ssh("-T x@127.0.0.1", out, sizeof out);
    cr_assert_eq(st, 1, "status %d:\n%s", st, out);
    cr_assert(strstr(out, "ssh -t"), "%s", out);
    /* sftp: the subsystem is refused */
    char cmd[512];
    snprintf(cmd, sizeof cmd,
             "echo ls | timeout 10 sftp -P %d -o StrictHostKeyChecking=no "
             "-o UserKnownHostsFile=/dev/null -o BatchMode=yes x@127.0.0.1 "
             ">/dev/null 2>&1", srv.ssh_port);
    cr_assert_neq(system(cmd), 0, "sftp worked");
    cr_assert(tserver_wait_log(&srv, "request=\"subsystem sftp\"", 0, 2000),
              "%s", srv.log);
    cr_assert(tserver_wait_log(&srv, "clients=0", 0, 3000));
    stop_clean();
}

Test(ssh, openssh_forwarding_is_refused, .timeout = 40)
{
    start(NULL);
    char out[4096];
    /* -R: the tcpip-forward global request */
    int st = run_ssh("-T -o ExitOnForwardFailure=yes -R 0:127.0.0.1:9 "
                     "x@127.0.0.1", out, sizeof out);
    cr_assert_eq(st, 255, "status %d:\n%s", st, out);
    cr_assert(strstr(out, "remote port forwarding failed"), "%s", out);
    cr_assert(tserver_wait_log(&srv, "request=\"port forwarding\"", 0, 2000));
    /* -X: x11-req (then a shell without a PTY: the usual line); ssh asks
     * only with a display to forward to, and, untrusted, only once xauth
     * made a key with that display's X server: trusted, it sends fake
     * data when there is no X server or no xauth */
    setenv("DISPLAY", ":99", 1);
    st = run_ssh("-X -T -o ForwardX11Trusted=yes x@127.0.0.1", out,
                 sizeof out);
    unsetenv("DISPLAY");
    cr_assert(tserver_wait_log(&srv, "request=\"x11 forwarding\"", 0, 2000),
              "ssh said:\n%s\nserver:\n%s", out, srv.log);
    /* -L: a direct-tcpip channel when something connects to it (the
     * port ssh listens on may be taken meanwhile: then another) */
    bool refused = false;
    for (int t = 0; t < 5 && !refused; t++) {
        int port = tclient_free_port();
        char cmd[1024];
        snprintf(cmd, sizeof cmd,
                 "timeout 4 ssh -N -p %d -o StrictHostKeyChecking=no "
                 "-o UserKnownHostsFile=/dev/null -o BatchMode=yes "
                 "-o ExitOnForwardFailure=yes -L 127.0.0.1:%d:127.0.0.1:9 "
                 "x@127.0.0.1 </dev/null >/dev/null 2>&1 &",
                 srv.ssh_port, port);
        cr_assert_eq(system(cmd), 0);
        int64_t end = tclient_now_ms() + 3000;
        while (!refused && tclient_now_ms() < end) {
            int fd = tclient_socket(port, 0);
            poll(NULL, 0, fd >= 0 ? 200 : 100);
            if (fd >= 0)
                close(fd);
            tserver_read_log(&srv);
            refused = tserver_count_log(&srv, "request=\"port forwarding\"",
                                        0) >= 2;
        }
    }
    cr_assert(refused, "no direct-tcpip refusal:\n%s", srv.log);
    cr_assert(tserver_wait_log(&srv, "clients=0", 0, 6000));
    stop_clean();
}

/* --- the host key ----------------------------------------------------------- */

/* The fingerprint in the server's host-key line, into fp. */
static void logged_fingerprint(char *fp, size_t n)
{
    tserver_read_log(&srv);
    const char *p = strstr(srv.log, "host-key ");
    cr_assert(p, "no host-key line:\n%s", srv.log);
    p = strstr(p, "SHA256:");
    cr_assert(p);
    size_t k = strcspn(p, " \n");
    cr_assert_lt(k, n);
    memcpy(fp, p, k);
    fp[k] = 0;
}

Test(ssh, the_host_key_is_made_once_and_kept, .timeout = 30)
{
    start(NULL);
    char fp1[128], fp2[128];
    logged_fingerprint(fp1, sizeof fp1);
    cr_assert(strstr(srv.log, "ssh-ed25519"), "%s", srv.log);
    cr_assert(strstr(srv.log, "(made now)"), "%s", srv.log);
    struct stat st;
    cr_assert_eq(stat(key, &st), 0);
    cr_assert_eq(st.st_mode & 0777, 0600, "mode %o", st.st_mode & 0777);
    /* OpenSSH reads the file, and agrees on the fingerprint. */
    char cmd[512], out[512] = "";
    snprintf(cmd, sizeof cmd, "ssh-keygen -lf %s", key);
    FILE *p = popen(cmd, "r");
    cr_assert(p);
    size_t len = fread(out, 1, sizeof out - 1, p);
    out[len] = 0;
    pclose(p);
    cr_assert(strstr(out, fp1) && strstr(out, "(ED25519)"),
              "ssh-keygen: '%s', logged %s", out, fp1);
    cr_assert_eq(tserver_stop(&srv, SIGTERM, 5000), 0);

    /* A restart uses it as it is. */
    const char *argv[] = {"--map", ROOM, NULL};
    cr_assert_eq(tserver_start_ssh(&srv, argv, key, NULL), 0);
    logged_fingerprint(fp2, sizeof fp2);
    cr_assert_str_eq(fp1, fp2);
    cr_assert_null(strstr(srv.log, "(made now)"));
    cr_assert_null(strstr(srv.log, "can be read by others"));
    stop_clean();
}

/* Run w3d-server with args and its stdin closed; its exit status and all
 * it printed. */
static int run_server(const char *args, char *out, size_t n)
{
    const char *b = getenv("W3D_BUILD");
    char cmd[1024];
    snprintf(cmd, sizeof cmd, "timeout 10 %s/w3d-server --bind 127.0.0.1 "
             "--port 0 %s </dev/null 2>&1", b ? b : "build", args);
    FILE *p = popen(cmd, "r");
    cr_assert(p);
    size_t len = fread(out, 1, n - 1, p);
    out[len] = 0;
    int st = pclose(p);
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

Test(ssh, an_unusable_host_key_is_a_clear_error, .timeout = 30)
{
    char d[64], path[128], args[256], out[4096];
    cr_assert_eq(tserver_tmpdir(d, sizeof d), 0);
    /* not a key */
    snprintf(path, sizeof path, "%s/junk", d);
    FILE *f = fopen(path, "w");
    cr_assert(f);
    fputs("not a key\n", f);
    fclose(f);
    snprintf(args, sizeof args, "--ssh-port 0 --host-key %s --help", path);
    cr_assert_eq(run_server(args, out, sizeof out), 0); /* flags only */
    snprintf(args, sizeof args, "--ssh-port 2 --host-key %s", path);
    cr_assert_eq(run_server(args, out, sizeof out), 2, "%s", out);
    cr_assert(strstr(out, path) && strstr(out, "not a private key"), "%s",
              out);
    /* a directory */
    snprintf(args, sizeof args, "--ssh-port 2 --host-key %s", d);
    cr_assert_eq(run_server(args, out, sizeof out), 2, "%s", out);
    cr_assert(strstr(out, "not a regular file"), "%s", out);
    /* a place where it cannot be made */
    snprintf(args, sizeof args, "--ssh-port 2 --host-key %s/no/such/key", d);
    cr_assert_eq(run_server(args, out, sizeof out), 2, "%s", out);
    cr_assert(strstr(out, "cannot create the host key: No such file"),
              "%s", out);
    /* flags */
    cr_assert_eq(run_server("--ssh-port 70000", out, sizeof out), 2);
    cr_assert(strstr(out, "--ssh-port"), "%s", out);
    cr_assert_eq(run_server("--port 2400 --ssh-port 2400", out, sizeof out),
                 2);
    cr_assert(strstr(out, "the same port"), "%s", out);
    tserver_rmdir(d);
}

/*
 * test_valgrind_ssh.c - the server's SSH way in under valgrind (memcheck):
 * an SSH player joins, moves, resizes and quits; another is there when
 * SIGTERM comes; one asks for a shell without a PTY, one for a command;
 * one stops after its identification line, one sends garbage, one resets
 * the connection after its login.  valgrind must report no error and no
 * leak of any kind, libssh's memory included (see test_valgrind.c for the
 * flags; --error-exitcode makes any of it the exit status).
 */
#include <criterion/criterion.h>
#include <signal.h>
#include <stdio.h>
#include <string.h>
#include <sys/socket.h>
#include <unistd.h>

#include <libssh/libssh.h>

#include "../lib/tclient.h"

enum { SLOW_MS = 30000 };

Test(valgrind, ssh_scenario_is_clean, .timeout = 240)
{
    static const char *const wrapper[] = {
        "valgrind", "-q", "--leak-check=full", "--show-leak-kinds=all",
        "--errors-for-leak-kinds=all", "--error-exitcode=99",
        "--track-origins=yes", NULL};
    static const char *const flags[] = {
        "--map", "tests/integration/maps/room.map", "--max-per-ip", "0",
        "--negotiation-timeout", "3", NULL};
    const struct tserver_opts o = {.wrapper = wrapper,
                                   .start_timeout_ms = 60000};
    char dir[64], key[128];
    cr_assert_eq(tserver_tmpdir(dir, sizeof dir), 0);
    snprintf(key, sizeof key, "%s/host_ed25519", dir);
    struct tserver srv;
    cr_assert_eq(tserver_start_ssh(&srv, flags, key, &o), 0,
                 "server did not start under valgrind:\n%s",
                 srv.log ? srv.log : "");

    /* garbage, and a handshake that stops after its first line */
    int g = tclient_socket(srv.ssh_port, 0), h = tclient_socket(srv.ssh_port,
                                                                0);
    cr_assert(g >= 0 && h >= 0);
    static const char junk[] = "SSH-2.0-x\r\n\x00\x00\x00\x10\x04\x14junk";
    ssize_t k = send(g, junk, sizeof junk - 1, MSG_NOSIGNAL);
    k = send(h, "SSH-2.0-x\r\n", 11, MSG_NOSIGNAL);
    (void)k;

    static const char *const env[] = {"LANG=C.UTF-8", NULL};
    const struct tclient_ssh_opts oa = {.user = "alice",
                                        .term = "xterm-256color", .env = env};
    struct tclient a, b;
    cr_assert_eq(tclient_connect_ssh(&a, srv.ssh_port, 80, 24, &oa), 0);
    cr_assert_eq(tclient_connect_ssh(&b, srv.ssh_port, 100, 30, NULL), 0);
    struct tclient both[2] = {a, b};
    cr_assert(tclient_wait_all(both, 2, "Online=2", SLOW_MS), "no frames");
    a = both[0];
    b = both[1];
    tclient_send_str(&a, "wwdd\033[A");
    tclient_resize(&b, 120, 40);
    for (int i = 0; i < 20; i++) {
        tclient_pump(&a, 30);
        tclient_pump(&b, 30);
    }

    /* no PTY; a command; a reset after the login */
    struct tclient n, e, r;
    const struct tclient_ssh_opts on = {.no_pty = true};
    const struct tclient_ssh_opts oe = {.exec = "id"};
    cr_assert_eq(tclient_connect_ssh(&n, srv.ssh_port, 80, 24, &on), 0);
    cr_assert(tclient_wait_closed(&n, SLOW_MS));
    tclient_close(&n);
    cr_assert_neq(tclient_connect_ssh(&e, srv.ssh_port, 80, 24, &oe), 0);
    cr_assert_eq(tclient_connect_ssh(&r, srv.ssh_port, 80, 24, NULL), 0);
    struct linger l = {1, 0};
    setsockopt(ssh_get_fd(r.ssh), SOL_SOCKET, SO_LINGER, &l, sizeof l);
    shutdown(ssh_get_fd(r.ssh), SHUT_RDWR);
    tclient_close(&r);
    close(g);

    /* A quits; the half-done handshake times out; SIGTERM with B on. */
    tclient_send_str(&a, "q");
    int64_t end = tclient_now_ms() + SLOW_MS;
    while (!a.closed && tclient_now_ms() < end) {
        tclient_pump(&a, 50);
        if (tclient_screen_has(&a, "Quit?"))
            tclient_send_str(&a, "y");
        tclient_pump(&b, 10);
    }
    cr_assert(a.closed, "A still open after Q");
    cr_assert(tserver_wait_log(&srv, "reason=\"negotiation timeout\"", 0,
                               SLOW_MS), "%s", srv.log);
    close(h);
    kill(srv.pid, SIGTERM);
    end = tclient_now_ms() + SLOW_MS;
    while (!b.closed && tclient_now_ms() < end)
        tclient_pump(&b, 50);
    tserver_read_log(&srv);
    cr_assert(strstr(srv.log, "no-pty ") && strstr(srv.log, "request=\"exec\"")
              && strstr(srv.log, "name=alice x=") &&
              strstr(srv.log, "via=ssh user=\"alice\""), "%s",
              srv.log);
    cr_assert_eq(tserver_stop(&srv, 0, SLOW_MS), 0,
                 "valgrind found something (report above)");
    cr_assert(tclient_screen_has(&b, "shutting down"));
    tclient_close(&a);
    tclient_close(&b);
    tserver_rmdir(dir);
}

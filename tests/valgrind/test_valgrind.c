/*
 * test_valgrind.c - the server under valgrind (memcheck) through a short
 * scenario: players join, move, turn, resize, one sends garbage, one resets
 * its connection, one quits, a netcat-style client plays, the stats signal
 * fires, and SIGTERM ends it all.  valgrind must report no error and no
 * leak of any kind (definite, indirect, possible, or reachable at exit):
 * --error-exitcode turns either into a non-zero exit status, which
 * tserver_stop() returns (and then prints valgrind's report from the log).
 *
 * Run by `make test` (test-valgrind) in the normal build only: a sanitizer
 * build cannot run under valgrind, and covers the same ground itself.
 * valgrind is slow, so the scenario is short and every wait is generous.
 */
#include <criterion/criterion.h>
#include <signal.h>
#include <string.h>
#include <sys/socket.h>
#include <unistd.h>

#include "../lib/tclient.h"

enum { VALGRIND_ERROR = 99, SLOW_MS = 20000 };

Test(valgrind, scenario_is_clean, .timeout = 180)
{
    static const char *const wrapper[] = {
        "valgrind", "-q", "--leak-check=full", "--show-leak-kinds=all",
        "--errors-for-leak-kinds=all", "--error-exitcode=99",
        "--track-origins=yes", NULL};
    static const char *const flags[] = {
        "--map", "tests/integration/maps/room.map", "--max-per-ip", "0",
        NULL};
    const struct tserver_opts o = {.wrapper = wrapper,
                                   .start_timeout_ms = 60000};
    struct tserver srv;
    cr_assert_eq(tserver_start_opts(&srv, flags, &o), 0,
                 "server did not start under valgrind:\n%s",
                 srv.log ? srv.log : "");

    struct tclient a, b, nc;
    cr_assert_eq(tclient_connect(&a, srv.port, TCLIENT_TELNET, 80, 24, 0), 0);
    cr_assert_eq(tclient_connect(&b, srv.port, TCLIENT_TELNET, 100, 30, 0), 0);
    cr_assert_eq(tclient_connect(&nc, srv.port, TCLIENT_RAW, 80, 24, 0), 0);
    /* A client answers only when pumped, and a netcat one joins at its
     * first byte: pump all three until each shows all three. */
    tclient_send_str(&nc, "\n");
    int64_t end = tclient_now_ms() + SLOW_MS;
    while (!(tclient_screen_has(&a, "Online=3") &&
             tclient_screen_has(&b, "Online=3") &&
             tclient_screen_has(&nc, "Online=3")) &&
           tclient_now_ms() < end) {
        tclient_pump(&a, 10);
        tclient_pump(&b, 10);
        tclient_pump(&nc, 10);
    }
    cr_assert(tclient_screen_has(&a, "Online=3"), "A: no frame");
    cr_assert(tclient_screen_has(&b, "Online=3"), "B: no frame");
    cr_assert(tclient_screen_has(&nc, "Online=3"), "nc: no frame");

    /* Move, turn, strafe, redraw; the netcat client a line at a time. */
    tclient_send_str(&a, "wwdd\033[A\033OD,.r");
    tclient_send_str(&b, "ssaa");
    tclient_send_str(&nc, "wd\n");
    for (int i = 0; i < 20; i++) {
        tclient_pump(&a, 30);
        tclient_pump(&b, 30);
        tclient_pump(&nc, 30);
    }
    /* Resize B, twice (one beyond the limits). */
    tclient_resize(&b, 120, 40);
    cr_assert(tclient_wait_text(&b, "Q quit", SLOW_MS));
    tclient_resize(&b, 500, 300);
    for (int i = 0; i < 10; i++)
        tclient_pump(&b, 50);

    /* Garbage, then a reset mid-stream. */
    int g = tclient_socket(srv.port, 0);
    cr_assert_geq(g, 0);
    unsigned char junk[2048];
    for (size_t i = 0; i < sizeof junk; i++)
        junk[i] = (unsigned char)(i * 131 + 7);
    junk[0] = 255;
    junk[1] = 250; /* an unfinished subnegotiation among the rest */
    ssize_t sent = send(g, junk, sizeof junk, MSG_NOSIGNAL);
    (void)sent;
    int r = tclient_socket(srv.port, 2048);
    cr_assert_geq(r, 0);
    tclient_pump(&a, 300);
    struct linger l = {1, 0};
    setsockopt(r, SOL_SOCKET, SO_LINGER, &l, sizeof l);
    close(r);
    close(g);

    /* Stats, then A quits with Q, y. */
    kill(srv.pid, SIGUSR1);
    tclient_send_str(&a, "q");
    cr_assert(tclient_wait_text(&a, "Quit? (y/n)", SLOW_MS), "no Quit?");
    tclient_send_str(&a, "y");
    cr_assert(tclient_wait_closed(&a, SLOW_MS), "A was not let go");
    cr_assert(tserver_wait_log(&srv, "reason=\"quit\"", 0, SLOW_MS));

    /* SIGTERM with B and the netcat client still playing. */
    kill(srv.pid, SIGTERM);
    cr_assert(tclient_wait_closed(&b, SLOW_MS));
    cr_assert(tclient_wait_closed(&nc, SLOW_MS));
    cr_assert(tclient_screen_has(&b, "shutting down"));
    int status = tserver_stop(&srv, 0, 60000);
    cr_assert_neq(status, VALGRIND_ERROR,
                  "valgrind found errors or leaks (report above)");
    cr_assert_eq(status, 0, "exit status %d", status);
    tclient_close(&a);
    tclient_close(&b);
    tclient_close(&nc);
}

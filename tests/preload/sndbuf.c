/*
 * sndbuf.c - an LD_PRELOAD shim for the integration tests: every socket
 * the program accepts gets a kernel send buffer of $W3D_SNDBUF bytes
 * (SO_SNDBUF, which the kernel doubles and no longer tunes by itself).
 *
 * Why: on loopback Linux grows a connection's send buffer to megabytes, so
 * the server's own output buffer never holds a frame there (the kernel
 * takes it all, and the server holds frames back once 64 KiB wait in the
 * kernel).  With a small send buffer, as on a machine with a low
 * net.ipv4.tcp_wmem or a busy one, a big frame does wait in the server's
 * buffer, and the tests can reach the code that handles it.  A test runs
 * the server as `env LD_PRELOAD=.../sndbuf.so W3D_SNDBUF=N w3d-server ...`
 * (tclient.h, tserver_opts.wrapper).  Built without sanitizers: it is
 * loaded into a program that may have them.
 */
#define _GNU_SOURCE /* RTLD_NEXT, accept4 */
#include <dlfcn.h>
#include <stdlib.h>
#include <sys/socket.h>

int accept4(int fd, struct sockaddr *sa, socklen_t *len, int flags)
{
    static int (*real)(int, struct sockaddr *, socklen_t *, int);
    if (!real)
        *(void **)&real = dlsym(RTLD_NEXT, "accept4");
    if (!real)
        return -1;
    int c = real(fd, sa, len, flags);
    const char *v = getenv("W3D_SNDBUF");
    if (c >= 0 && v) {
        int n = atoi(v);
        setsockopt(c, SOL_SOCKET, SO_SNDBUF, &n, sizeof n);
    }
    return c;
}

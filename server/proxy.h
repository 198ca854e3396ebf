/*
 * proxy.h - the PROXY protocol header (HAProxy's, versions 1 and 2), pure.
 *
 * A load balancer in TCP mode (HAProxy with `send-proxy` or
 * `send-proxy-v2`) opens each connection to us with one header that says
 * whose connection it relays: the client's address and port, and the
 * address it connected to.  proxy_parse() reads that header from the first
 * bytes of a connection:
 *
 *   v1, one text line:   PROXY TCP4 192.0.2.1 198.51.100.7 51234 2323\r\n
 *                        PROXY TCP6 2001:db8::1 2001:db8::7 51234 2323\r\n
 *                        PROXY UNKNOWN[ anything]\r\n
 *   v2, binary:          the 12-byte signature, version and command,
 *                        family and protocol, a 16-bit length, addresses,
 *                        then TLVs (skipped)
 *
 * The caller accumulates a connection's first bytes and calls again with
 * more until the result is not 0; the header may arrive cut anywhere.
 * What the spec says
 * (https://www.haproxy.org/download/2.8/doc/proxy-protocol.txt) and how
 * strictly we read it: proxy.c.  No sockets, no allocation, no globals, no
 * I/O.
 */
#ifndef W3D_PROXY_H
#define W3D_PROXY_H

#include <stdbool.h>
#include <stddef.h>
#include <sys/socket.h>

/* Sizes, in bytes. */
#define PROXY_V1_MAX 107      /* a v1 line, CRLF included (the spec's) */
#define PROXY_V2_FIXED 16     /* v2 signature, version, family, length */
#define PROXY_V2_LEN_MAX 1024 /* v2 addresses + TLVs that we accept */
/* The longest header: a caller holding this many bytes always gets an
 * answer other than 0. */
#define PROXY_HEADER_MAX (PROXY_V2_FIXED + PROXY_V2_LEN_MAX)

/* Why a header was refused: the negative results of proxy_parse(). */
enum proxy_error {
    PROXY_ERR_SIGNATURE = -1, /* neither "PROXY " nor the v2 signature */
    PROXY_ERR_V1_LONG = -2,   /* no CRLF within PROXY_V1_MAX bytes */
    PROXY_ERR_V1_SYNTAX = -3, /* a bare CR or LF, a space too many or few,
                               * a byte that has no place there */
    PROXY_ERR_V1_PROTO = -4,  /* not TCP4, TCP6 or UNKNOWN */
    PROXY_ERR_V1_ADDR = -5,   /* an address that is not one of its family */
    PROXY_ERR_V1_PORT = -6,   /* a port that is not 0..65535 as written */
    PROXY_ERR_V2_VERSION = -7, /* version nibble other than 2 */
    PROXY_ERR_V2_COMMAND = -8, /* command other than LOCAL or PROXY */
    PROXY_ERR_V2_FAMILY = -9,  /* family or protocol that does not exist */
    PROXY_ERR_V2_LENGTH = -10, /* longer than PROXY_V2_LEN_MAX, or shorter
                                * than the family's addresses */
    PROXY_ERR_V2_TLV = -11     /* TLVs that do not fill the rest exactly */
};

/*
 * What a header said.  When `local` is true the header carries no address
 * to use, and the connection's own addresses stand: a v2 LOCAL command
 * (HAProxy's health checks), v1 UNKNOWN, or a v2 family we have no use for
 * (UNSPEC, UDP, UNIX).  Otherwise src is the client and dst the address
 * it connected to, both AF_INET or both AF_INET6 (an IPv4 client relayed
 * over IPv6 comes as ::ffff:a.b.c.d, as HAProxy sends it), ports included,
 * in network byte order as a socket gives them.
 */
struct proxy_info {
    int version; /* 1 or 2 */
    bool local;
    struct sockaddr_storage src; /* all zero when local */
    struct sockaddr_storage dst;
};

/*
 * Read a PROXY protocol header at the start of in[0..n).  Returns:
 *  - its length L (1..PROXY_HEADER_MAX, L <= n) once it is complete and
 *    valid: *out is filled, and the connection's data starts at in + L;
 *  - 0 if in[0..n) could still be the start of a valid header (n == 0
 *    included): call again with more bytes; never when n >=
 *    PROXY_HEADER_MAX;
 *  - a negative enum proxy_error if it cannot be (proxy_strerror() says
 *    why, for the log); the connection should be closed.
 * Reads nothing at or beyond in + n.  *out is written only when the result
 * is positive.  Any prefix of a valid header gives 0, and a result other
 * than 0 stays the same whatever bytes are added after.
 */
int proxy_parse(const unsigned char *in, size_t n, struct proxy_info *out);

/* A short static text for a result of proxy_parse() ("the v1 line has no
 * CRLF within 107 bytes"); "complete header" for a positive one, "more
 * bytes needed" for 0, "?" for an unknown error. */
const char *proxy_strerror(int result);

#endif

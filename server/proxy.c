/*
 * proxy.c - read the PROXY protocol header (versions 1 and 2), pure.
 *
 * The facts come from HAProxy's specification, "The PROXY protocol,
 * Versions 1 & 2" (doc/proxy-protocol.txt).  How we read it:
 *
 * Which version: the first byte decides.  'P' can only start a v1 line
 * ("PROXY "), CR only the v2 signature (CR LF CR LF NUL CR LF "QUIT" LF);
 * anything else is refused at once.  We never guess whether a header is
 * there at all: the spec forbids it (a client could forge its address),
 * so the caller enables the parser for a listener and every connection on
 * it must start with a header.
 *
 * Version 1 is one line of at most 107 bytes ending in CRLF:
 *
 *     "PROXY" SP ( "TCP4" | "TCP6" ) SP src SP dst SP sport SP dport CRLF
 *     "PROXY" SP "UNKNOWN" [ SP anything ] CRLF
 *
 * Strictly: exactly one space between fields, no space at the end, a bare
 * CR or LF is an error, and the line must end within 107 bytes.  IPv4
 * addresses are exactly four decimal numbers 0..255 joined by single dots,
 * without leading zeros (the spec forbids them, as a reader might take
 * "010" for octal); we parse them ourselves rather than trust inet_pton's
 * leniency.  IPv6 addresses are whatever inet_pton(AF_INET6) accepts, at
 * most 45 characters (INET6_ADDRSTRLEN - 1: an IPv4 tail such as
 * ::ffff:192.0.2.1, which HAProxy writes for an IPv4 client on an IPv6
 * line, is one).  Ports are decimal 0..65535 without leading zeros.  After
 * UNKNOWN the spec says to ignore everything up to the CRLF, so we do.
 *
 * Version 2 is 16 bytes (signature, version/command, family/protocol, a
 * big-endian length) and then `length` bytes: the addresses (12 for IPv4,
 * 36 for IPv6, 216 for UNIX) and TLVs.  The version must be 2 and the
 * command LOCAL (0) or PROXY (1).  For LOCAL, which HAProxy's health checks
 * send, the family and the whole block are ignored, as the spec says.  For
 * PROXY, a family or protocol nibble outside the spec is an error; TCP
 * over IPv4 and IPv6 give addresses; UNSPEC, UDP and UNIX fall back to
 * "use the connection's own addresses" (the spec allows exactly that for
 * what a receiver does not support).  The length may not exceed
 * PROXY_V2_LEN_MAX (HAProxy's own headers are far shorter: addresses and a
 * few TLVs) nor be short of the family's addresses.  The TLVs after known
 * addresses must be whole (type, 16-bit length, value) and fill the
 * header exactly; we skip their values (no CRC32C check: a receiver that
 * does not implement it need not).
 *
 * Any split: every check looks only at bytes that are there, in the order
 * they come, and says "need more" (0) when it runs out.  So a prefix of a
 * valid header gives 0, an error is reported as soon as the bytes seen
 * rule out every valid header, and the same error whatever follows.  For
 * v1 that means the field being read is checked as a prefix ("1.2." could
 * still become an address, "1.02" never will), and the whole line once its
 * CR is there.
 */
#include "proxy.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <stdint.h>
#include <string.h>

#define STR_(x) #x
#define STR(x) STR_(x)

enum {
    CR = '\r',
    LF = '\n',
    SP = ' ',
    V1_PREFIX_LEN = 6,   /* "PROXY " */
    V4_TEXT_MAX = 15,    /* 255.255.255.255 */
    V6_TEXT_MAX = 45,    /* INET6_ADDRSTRLEN - 1 */
    PORT_TEXT_MAX = 5,   /* 65535 */
    V2_SIG_LEN = 12,
    V2_VERSION = 2,
    V2_CMD_LOCAL = 0,
    V2_CMD_PROXY = 1,
    V2_FAM_UNSPEC = 0,
    V2_FAM_INET = 1,
    V2_FAM_INET6 = 2,
    V2_FAM_UNIX = 3,
    V2_PROTO_UNSPEC = 0,
    V2_PROTO_STREAM = 1,
    V2_PROTO_DGRAM = 2,
    V2_ADDR_INET = 2 * 4 + 2 * 2,   /* two addresses, two ports */
    V2_ADDR_INET6 = 2 * 16 + 2 * 2,
    V2_ADDR_UNIX = 2 * 108,
    V2_TLV_HEAD = 3 /* type, 16-bit length */
};

static const unsigned char v2_signature[V2_SIG_LEN] = {
    0x0d, 0x0a, 0x0d, 0x0a, 0x00, 0x0d, 0x0a, 0x51, 0x55, 0x49, 0x54, 0x0a};
static const char v1_prefix[V1_PREFIX_LEN + 1] = "PROXY ";

/* ---- version 1 -------------------------------------------------------- */

/* A field of the v1 line: its bytes, and whether it ended (at a space or
 * at the end of a complete line) or ran into the end of what we have. */
struct field {
    const unsigned char *p;
    size_t len;
    bool whole;
    bool space; /* whole, and a space follows */
};

/* The field at line[*at..]; moves *at past it and its space. */
static struct field next_field(const unsigned char *line, size_t len,
                               size_t *at, bool complete)
{
    struct field f = {line + *at, 0, false, false};

    while (*at + f.len < len && line[*at + f.len] != SP)
        f.len++;
    if (*at + f.len < len) {
        f.whole = f.space = true;
        *at += f.len + 1;
    } else {
        f.whole = complete;
        *at += f.len;
    }
    return f;
}

/* A dotted quad, or a prefix of one if !f->whole; 0 or -1. */
static int parse_v4(const struct field *f, struct in_addr *a)
{
    uint32_t addr = 0, octet = 0;
    size_t digits = 0, dots = 0;

    if (f->len > V4_TEXT_MAX)
        return -1;
    for (size_t i = 0; i < f->len; i++) {
        unsigned char c = f->p[i];
        if (c == '.') {
            if (digits == 0 || ++dots > 3)
                return -1;
            addr = addr << 8 | octet;
            octet = 0;
            digits = 0;
        } else if (c >= '0' && c <= '9') {
            if (digits == 1 && octet == 0)
                return -1; /* a leading zero */
            octet = octet * 10 + (uint32_t)(c - '0');
            if (++digits > 3 || octet > 255)
                return -1;
        } else {
            return -1;
        }
    }
    if (!f->whole)
        return 0;
    if (dots != 3 || digits == 0)
        return -1;
    a->s_addr = htonl(addr << 8 | octet);
    return 0;
}

/* An IPv6 address (inet_pton's), or a prefix of one if !f->whole. */
static int parse_v6(const struct field *f, struct in6_addr *a)
{
    char text[V6_TEXT_MAX + 1];

    if (f->len > V6_TEXT_MAX)
        return -1;
    for (size_t i = 0; i < f->len; i++) {
        unsigned char c = f->p[i];
        if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f') ||
              (c >= 'A' && c <= 'F') || c == ':' || c == '.'))
            return -1;
    }
    if (!f->whole)
        return 0;
    memcpy(text, f->p, f->len);
    text[f->len] = '\0';
    return inet_pton(AF_INET6, text, a) == 1 ? 0 : -1;
}

/* A port, or a prefix of one if !f->whole; *port in host order. */
static int parse_port(const struct field *f, unsigned *port)
{
    unsigned v = 0;

    if (f->len > PORT_TEXT_MAX || (f->len > 1 && f->p[0] == '0'))
        return -1;
    for (size_t i = 0; i < f->len; i++) {
        if (f->p[i] < '0' || f->p[i] > '9')
            return -1;
        v = v * 10 + (unsigned)(f->p[i] - '0');
    }
    if (v > 65535 || (f->whole && f->len == 0))
        return -1;
    *port = v;
    return 0;
}

/* Is the protocol field, so far, one of ours (or a prefix of one)? */
static int v1_proto(const struct field *f)
{
    static const char *const names[] = {"TCP4", "TCP6", "UNKNOWN"};

    for (int i = 0; i < 3; i++) {
        size_t n = strlen(names[i]);
        if ((f->whole ? f->len == n : f->len <= n) &&
            memcmp(f->p, names[i], f->len) == 0)
            return i;
    }
    return -1;
}

/*
 * The v1 line line[0..len) without its CRLF: complete (the CR is there)
 * or only what has arrived so far.  0 and *info filled if complete and
 * valid, 0 if a prefix of a valid line, or a negative error.
 */
static int v1_line(const unsigned char *line, size_t len, bool complete,
                   struct proxy_info *info)
{
    size_t at, m = len < V1_PREFIX_LEN ? len : V1_PREFIX_LEN;
    struct field f;
    int proto;

    if (memcmp(line, v1_prefix, m < 5 ? m : 5) != 0)
        return PROXY_ERR_SIGNATURE;
    if (m == V1_PREFIX_LEN && line[5] != SP)
        return PROXY_ERR_V1_SYNTAX;
    if (m < V1_PREFIX_LEN)
        return complete ? PROXY_ERR_V1_SYNTAX : 0;
    at = V1_PREFIX_LEN;
    f = next_field(line, len, &at, complete);
    if (f.whole && f.len == 0)
        return PROXY_ERR_V1_SYNTAX;
    proto = v1_proto(&f);
    if (proto < 0)
        return PROXY_ERR_V1_PROTO;
    if (!f.whole)
        return 0;
    if (proto == 2) { /* UNKNOWN: the rest is ignored */
        if (complete) {
            memset(info, 0, sizeof *info);
            info->version = 1;
            info->local = true;
        }
        return 0;
    }
    if (!f.space)
        return PROXY_ERR_V1_SYNTAX; /* the addresses are missing */

    struct in_addr a4[2];
    struct in6_addr a6[2];
    unsigned port[2] = {0, 0};
    for (int i = 0; i < 4; i++) {
        int bad;
        f = next_field(line, len, &at, complete);
        if (f.whole && f.len == 0)
            return PROXY_ERR_V1_SYNTAX; /* two spaces, or one at the end */
        if (i < 2)
            bad = (proto == 0 ? parse_v4(&f, &a4[i]) : parse_v6(&f, &a6[i]))
                      ? PROXY_ERR_V1_ADDR
                      : 0;
        else
            bad = parse_port(&f, &port[i - 2]) ? PROXY_ERR_V1_PORT : 0;
        if (bad)
            return bad;
        if (!f.whole)
            return 0;
        if (f.space != (i < 3))
            return PROXY_ERR_V1_SYNTAX; /* a field too few or too many */
    }
    if (!complete)
        return 0;

    memset(info, 0, sizeof *info);
    info->version = 1;
    info->local = false;
    struct sockaddr_storage *ss[2] = {&info->src, &info->dst};
    for (int i = 0; i < 2; i++) {
        if (proto == 0) {
            struct sockaddr_in *sin = (struct sockaddr_in *)ss[i];
            sin->sin_family = AF_INET;
            sin->sin_addr = a4[i];
            sin->sin_port = htons((uint16_t)port[i]);
        } else {
            struct sockaddr_in6 *sin6 = (struct sockaddr_in6 *)ss[i];
            sin6->sin6_family = AF_INET6;
            sin6->sin6_addr = a6[i];
            sin6->sin6_port = htons((uint16_t)port[i]);
        }
    }
    return 0;
}

static int parse_v1(const unsigned char *in, size_t n,
                    struct proxy_info *out)
{
    size_t lim = n < PROXY_V1_MAX ? n : PROXY_V1_MAX, end = 0;
    struct proxy_info info;
    int r;

    while (end < lim && in[end] != CR && in[end] != LF)
        end++;
    if (end == lim) { /* no line end yet */
        r = v1_line(in, lim, false, &info);
        if (r < 0)
            return r;
        return n >= PROXY_V1_MAX ? PROXY_ERR_V1_LONG : 0;
    }
    r = v1_line(in, end, true, &info);
    if (r < 0)
        return r;
    if (in[end] == LF)
        return PROXY_ERR_V1_SYNTAX; /* a bare LF */
    if (end + 2 > PROXY_V1_MAX)
        return PROXY_ERR_V1_LONG;
    if (end + 1 == n)
        return 0; /* the LF is still to come */
    if (in[end + 1] != LF)
        return PROXY_ERR_V1_SYNTAX; /* a bare CR */
    *out = info;
    return (int)(end + 2);
}

/* ---- version 2 -------------------------------------------------------- */

/* Bytes of addresses a v2 family/protocol byte announces (0 if it has
 * none we know, UNSPEC in either half). */
static size_t v2_addr_len(unsigned fam, unsigned proto)
{
    if (proto == V2_PROTO_UNSPEC)
        return 0;
    switch (fam) {
    case V2_FAM_INET: return V2_ADDR_INET;
    case V2_FAM_INET6: return V2_ADDR_INET6;
    case V2_FAM_UNIX: return V2_ADDR_UNIX;
    default: return 0;
    }
}

static int parse_v2(const unsigned char *in, size_t n,
                    struct proxy_info *out)
{
    size_t m = n < V2_SIG_LEN ? n : V2_SIG_LEN, len, addr_len, at;
    unsigned cmd, fam, proto;
    struct proxy_info info;

    if (memcmp(in, v2_signature, m) != 0)
        return PROXY_ERR_SIGNATURE;
    if (n <= V2_SIG_LEN)
        return 0;
    if (in[12] >> 4 != V2_VERSION)
        return PROXY_ERR_V2_VERSION;
    cmd = in[12] & 0x0f;
    if (cmd != V2_CMD_LOCAL && cmd != V2_CMD_PROXY)
        return PROXY_ERR_V2_COMMAND;
    if (n <= 13)
        return 0;
    fam = in[13] >> 4;
    proto = in[13] & 0x0f;
    if (cmd == V2_CMD_PROXY && (fam > V2_FAM_UNIX || proto > V2_PROTO_DGRAM))
        return PROXY_ERR_V2_FAMILY;
    if (n < PROXY_V2_FIXED)
        return 0;
    len = (size_t)in[14] << 8 | in[15];
    addr_len = cmd == V2_CMD_PROXY ? v2_addr_len(fam, proto) : 0;
    if (len > PROXY_V2_LEN_MAX || len < addr_len)
        return PROXY_ERR_V2_LENGTH;
    if (n < PROXY_V2_FIXED + len)
        return 0;
    if (addr_len > 0) { /* known addresses: then whole TLVs, exactly */
        at = PROXY_V2_FIXED + addr_len;
        while (at < PROXY_V2_FIXED + len) {
            size_t left = PROXY_V2_FIXED + len - at, vlen;
            if (left < V2_TLV_HEAD)
                return PROXY_ERR_V2_TLV;
            vlen = (size_t)in[at + 1] << 8 | in[at + 2];
            if (vlen > left - V2_TLV_HEAD)
                return PROXY_ERR_V2_TLV;
            at += V2_TLV_HEAD + vlen;
        }
    }

    memset(&info, 0, sizeof info);
    info.version = 2;
    info.local = true;
    if (cmd == V2_CMD_PROXY && proto == V2_PROTO_STREAM &&
        fam == V2_FAM_INET) {
        struct sockaddr_in *s = (struct sockaddr_in *)&info.src;
        struct sockaddr_in *d = (struct sockaddr_in *)&info.dst;
        const unsigned char *a = in + PROXY_V2_FIXED;
        s->sin_family = d->sin_family = AF_INET;
        memcpy(&s->sin_addr, a, 4);
        memcpy(&d->sin_addr, a + 4, 4);
        memcpy(&s->sin_port, a + 8, 2);
        memcpy(&d->sin_port, a + 10, 2);
        info.local = false;
    } else if (cmd == V2_CMD_PROXY && proto == V2_PROTO_STREAM &&
               fam == V2_FAM_INET6) {
        struct sockaddr_in6 *s = (struct sockaddr_in6 *)&info.src;
        struct sockaddr_in6 *d = (struct sockaddr_in6 *)&info.dst;
        const unsigned char *a = in + PROXY_V2_FIXED;
        s->sin6_family = d->sin6_family = AF_INET6;
        memcpy(&s->sin6_addr, a, 16);
        memcpy(&d->sin6_addr, a + 16, 16);
        memcpy(&s->sin6_port, a + 32, 2);
        memcpy(&d->sin6_port, a + 34, 2);
        info.local = false;
    }
    *out = info;
    return (int)(PROXY_V2_FIXED + len);
}

/* ---- both ------------------------------------------------------------- */

int proxy_parse(const unsigned char *in, size_t n, struct proxy_info *out)
{
    if (n == 0)
        return 0;
    if (in[0] == v1_prefix[0])
        return parse_v1(in, n, out);
    if (in[0] == v2_signature[0])
        return parse_v2(in, n, out);
    return PROXY_ERR_SIGNATURE;
}

const char *proxy_strerror(int result)
{
    if (result > 0)
        return "complete header";
    switch (result) {
    case 0: return "more bytes needed";
    case PROXY_ERR_SIGNATURE:
        return "not a PROXY protocol header (neither \"PROXY \" nor the v2 "
               "signature)";
    case PROXY_ERR_V1_LONG:
        return "the v1 line has no CRLF within " STR(PROXY_V1_MAX) " bytes";
    case PROXY_ERR_V1_SYNTAX:
        return "the v1 line is malformed (a bare CR or LF, a space too many "
               "or too few, a field missing or extra)";
    case PROXY_ERR_V1_PROTO:
        return "the v1 protocol is not TCP4, TCP6 or UNKNOWN";
    case PROXY_ERR_V1_ADDR:
        return "a v1 address is not an address of its family (IPv4: four "
               "numbers 0-255 without leading zeros)";
    case PROXY_ERR_V1_PORT:
        return "a v1 port is not a number 0-65535 without leading zeros";
    case PROXY_ERR_V2_VERSION: return "the v2 version is not 2";
    case PROXY_ERR_V2_COMMAND:
        return "the v2 command is neither LOCAL nor PROXY";
    case PROXY_ERR_V2_FAMILY:
        return "the v2 address family or transport protocol is undefined";
    case PROXY_ERR_V2_LENGTH:
        return "the v2 length is over " STR(PROXY_V2_LEN_MAX)
               " or too short for its addresses";
    case PROXY_ERR_V2_TLV:
        return "the v2 TLVs do not fill the header exactly";
    default: return "?";
    }
}

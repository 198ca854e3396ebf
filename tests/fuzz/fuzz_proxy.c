/*
 * fuzz_proxy.c - the PROXY protocol header parser (server/proxy.c).
 *
 * Input: the first bytes of a connection, as they are.  The server
 * accumulates them and calls proxy_parse() again with more each time, so
 * every prefix of the input is parsed too, each from a heap block of
 * exactly its length (ASan sees a single byte read too many).
 *
 * Invariants checked:
 *  - the result is <= n when positive, <= PROXY_HEADER_MAX, never 0 once
 *    n >= PROXY_HEADER_MAX, and proxy_strerror() knows it;
 *  - the same bytes give the same result and the same struct twice, and
 *    *out is untouched unless the result is positive;
 *  - prefixes: 0 for every prefix shorter than the point where the result
 *    settles; from there on the same result (and the same addresses) for
 *    every longer prefix, and a positive result settles exactly at its own
 *    length: a header split anywhere parses the same as whole, and bytes
 *    after it never change it;
 *  - a header's shape: v1 starts "PROXY ", is at most PROXY_V1_MAX bytes
 *    and ends in CRLF; v2 starts with the signature and is 16 + its length
 *    field;
 *  - addresses: local means both addresses are zero; otherwise src and dst
 *    are both AF_INET or both AF_INET6, and written again as a v1 line
 *    (inet_ntop) and as a v2 header they parse back to the same addresses.
 */
#include <arpa/inet.h>
#include <netinet/in.h>
#include <stdbool.h>
#include <string.h>

#include "fuzz.h"
#include "proxy.h"

enum { FILL = 0xa5, AFTER_SETTLE = 16 };

static const unsigned char sig[12] = {0x0d, 0x0a, 0x0d, 0x0a, 0x00, 0x0d,
                                      0x0a, 0x51, 0x55, 0x49, 0x54, 0x0a};

/* proxy_parse() on a heap copy of exactly n bytes, *out filled first. */
static int parse(const unsigned char *in, size_t n, struct proxy_info *out)
{
    unsigned char *copy = malloc(n ? n : 1);
    CHECK(copy != NULL, "out of memory");
    if (n)
        memcpy(copy, in, n);
    memset(out, FILL, sizeof *out);
    int r = proxy_parse(copy, n, out);
    free(copy);
    return r;
}

NO_COVERAGE static bool untouched(const struct proxy_info *p)
{
    const unsigned char *b = (const unsigned char *)p;
    for (size_t i = 0; i < sizeof *p; i++)
        if (b[i] != FILL)
            return false;
    return true;
}

NO_COVERAGE static bool zero(const struct sockaddr_storage *ss)
{
    static const struct sockaddr_storage z;
    return memcmp(ss, &z, sizeof z) == 0;
}

/* The same address and port (only the fields a socket address has). */
NO_COVERAGE static bool same_addr(const struct sockaddr_storage *a,
                                  const struct sockaddr_storage *b)
{
    if (a->ss_family != b->ss_family)
        return false;
    if (a->ss_family == AF_INET) {
        const struct sockaddr_in *x = (const void *)a, *y = (const void *)b;
        return x->sin_port == y->sin_port &&
               x->sin_addr.s_addr == y->sin_addr.s_addr;
    }
    const struct sockaddr_in6 *x = (const void *)a, *y = (const void *)b;
    return x->sin6_port == y->sin6_port &&
           memcmp(&x->sin6_addr, &y->sin6_addr, 16) == 0;
}

/* Write p's addresses as a v1 line and as a v2 header; both must parse
 * back to them. */
NO_COVERAGE static void round_trip(const struct proxy_info *p)
{
    char s[INET6_ADDRSTRLEN], d[INET6_ADDRSTRLEN], line[PROXY_V1_MAX + 1];
    unsigned char h[PROXY_V2_FIXED + 36];
    unsigned sport, dport;
    bool v4 = p->src.ss_family == AF_INET;
    struct proxy_info q;

    if (v4) {
        const struct sockaddr_in *a = (const void *)&p->src,
                                 *b = (const void *)&p->dst;
        CHECK(inet_ntop(AF_INET, &a->sin_addr, s, sizeof s), "ntop");
        CHECK(inet_ntop(AF_INET, &b->sin_addr, d, sizeof d), "ntop");
        sport = ntohs(a->sin_port);
        dport = ntohs(b->sin_port);
    } else {
        const struct sockaddr_in6 *a = (const void *)&p->src,
                                  *b = (const void *)&p->dst;
        CHECK(inet_ntop(AF_INET6, &a->sin6_addr, s, sizeof s), "ntop");
        CHECK(inet_ntop(AF_INET6, &b->sin6_addr, d, sizeof d), "ntop");
        sport = ntohs(a->sin6_port);
        dport = ntohs(b->sin6_port);
    }
    int len = snprintf(line, sizeof line, "PROXY TCP%c %s %s %u %u\r\n",
                       v4 ? '4' : '6', s, d, sport, dport);
    CHECK(len > 0 && (size_t)len < sizeof line, "v1 line of %d bytes", len);
    int r = parse((const unsigned char *)line, (size_t)len, &q);
    CHECK(r == len, "our own v1 line [%.*s] gave %d (%s)", len - 2, line, r,
          proxy_strerror(r));
    CHECK(q.version == 1 && !q.local && same_addr(&q.src, &p->src) &&
              same_addr(&q.dst, &p->dst),
          "the v1 line [%.*s] parses to other addresses", len - 2, line);

    size_t alen = v4 ? 12 : 36, at = PROXY_V2_FIXED;
    memcpy(h, sig, sizeof sig);
    h[12] = 0x21;
    h[13] = v4 ? 0x11 : 0x21;
    h[14] = 0;
    h[15] = (unsigned char)alen;
    if (v4) {
        const struct sockaddr_in *a = (const void *)&p->src,
                                 *b = (const void *)&p->dst;
        memcpy(h + at, &a->sin_addr, 4);
        memcpy(h + at + 4, &b->sin_addr, 4);
        memcpy(h + at + 8, &a->sin_port, 2);
        memcpy(h + at + 10, &b->sin_port, 2);
    } else {
        const struct sockaddr_in6 *a = (const void *)&p->src,
                                  *b = (const void *)&p->dst;
        memcpy(h + at, &a->sin6_addr, 16);
        memcpy(h + at + 16, &b->sin6_addr, 16);
        memcpy(h + at + 32, &a->sin6_port, 2);
        memcpy(h + at + 34, &b->sin6_port, 2);
    }
    r = parse(h, at + alen, &q);
    CHECK(r == (int)(at + alen), "our own v2 header gave %d", r);
    CHECK(q.version == 2 && !q.local && same_addr(&q.src, &p->src) &&
              same_addr(&q.dst, &p->dst),
          "our own v2 header parses to other addresses");
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    struct proxy_info a, b;
    int r = parse(data, size, &a);

    CHECK(r <= PROXY_HEADER_MAX, "result %d", r);
    CHECK(r <= 0 || (size_t)r <= size, "%d bytes from %zu", r, size);
    CHECK(r != 0 || size < PROXY_HEADER_MAX, "0 after %zu bytes", size);
    CHECK(strcmp(proxy_strerror(r), "?") != 0, "unknown result %d", r);
    CHECK(parse(data, size, &b) == r, "not deterministic");
    CHECK(memcmp(&a, &b, sizeof a) == 0, "different output");
    if (r <= 0)
        CHECK(untouched(&a), "out written on result %d", r);

    /* Prefixes: 0 until the result settles, then that result. */
    size_t settle = size + 1;
    for (size_t k = 0; k <= size; k++) {
        struct proxy_info c;
        int rk = parse(data, k, &c);
        if (settle > size && rk != 0)
            settle = k;
        if (settle > size) {
            CHECK(rk == 0, "prefix %zu gives %d", k, rk);
            CHECK(untouched(&c), "out written on a prefix");
            continue;
        }
        CHECK(rk == r, "prefix %zu gives %d (%s), all %zu bytes %d (%s)", k,
              rk, proxy_strerror(rk), size, r, proxy_strerror(r));
        if (r > 0)
            CHECK(memcmp(&c, &a, sizeof c) == 0, "prefix %zu parses "
                  "differently", k);
        if (k >= settle + AFTER_SETTLE && k < size)
            k = size - 1; /* and the whole input, last */
    }
    if (r > 0)
        CHECK(settle == (size_t)r, "complete at %zu, %d bytes long", settle,
              r);
    if (r <= 0)
        return 0;

    /* The header's shape and what it says. */
    if (a.version == 1) {
        CHECK(r <= PROXY_V1_MAX, "v1 line of %d bytes", r);
        CHECK(memcmp(data, "PROXY ", 6) == 0, "v1 without PROXY");
        CHECK(data[r - 2] == '\r' && data[r - 1] == '\n', "no CRLF");
        CHECK(memchr(data, '\n', (size_t)r - 1) == NULL, "LF inside");
    } else {
        CHECK(a.version == 2, "version %d", a.version);
        CHECK(size >= PROXY_V2_FIXED && memcmp(data, sig, sizeof sig) == 0,
              "v2 without its signature");
        CHECK(r == PROXY_V2_FIXED + (data[14] << 8 | data[15]),
              "v2 of %d bytes", r);
    }
    if (a.local) {
        CHECK(zero(&a.src) && zero(&a.dst), "local with an address");
        return 0;
    }
    CHECK(a.src.ss_family == a.dst.ss_family &&
              (a.src.ss_family == AF_INET || a.src.ss_family == AF_INET6),
          "families %d and %d", a.src.ss_family, a.dst.ss_family);
    round_trip(&a);
    return 0;
}

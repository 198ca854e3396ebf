/*
 * test_proxy.c - the PROXY protocol header parser: HAProxy's own headers
 * (captured), every v1 and v2 form, every error, each one split at every
 * byte, the length bounds, and random bytes.
 *
 * Every case goes through check_split(): each prefix of the input is
 * parsed from a heap block of exactly that many bytes (so the sanitizer
 * build catches a read past n), and the results must be 0 for every prefix
 * shorter than the point where the header completes or fails, then the
 * same result for every longer one, with the same struct proxy_info.
 */
#include <criterion/criterion.h>
#include <arpa/inet.h>
#include <netinet/in.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../lib/rng.h"
#include "proxy.h"

#define FILL 0xa5 /* what *out holds before a call: it must stay so */

/* proxy_parse() on a heap copy of exactly n bytes. */
static int parse_exact(const unsigned char *in, size_t n,
                       struct proxy_info *out)
{
    unsigned char *copy = malloc(n ? n : 1);
    int r;

    cr_assert_not_null(copy);
    if (n)
        memcpy(copy, in, n);
    memset(out, FILL, sizeof *out);
    r = proxy_parse(copy, n, out);
    free(copy);
    return r;
}

static bool untouched(const struct proxy_info *p)
{
    const unsigned char *b = (const unsigned char *)p;
    for (size_t i = 0; i < sizeof *p; i++)
        if (b[i] != FILL)
            return false;
    return true;
}

/* Parse every prefix of in[0..n); the result settles at some length and
 * then stays.  Returns the result for all n bytes, *info its output. */
static int check_split(const unsigned char *in, size_t n,
                       struct proxy_info *info)
{
    struct proxy_info got;
    int final = parse_exact(in, n, info), r;
    bool settled = false;

    if (final <= 0)
        cr_assert(untouched(info), "out written on result %d", final);
    else
        cr_assert_leq((size_t)final, n);
    for (size_t k = 0; k <= n; k++) {
        r = parse_exact(in, k, &got);
        if (!settled && r != 0) {
            settled = true;
            if (final > 0)
                cr_assert_eq((size_t)r, k, "complete exactly at its end");
        }
        if (settled) {
            cr_assert_eq(r, final, "prefix %zu gives %d, all %zu give %d", k,
                         r, n, final);
            if (r > 0)
                cr_assert(memcmp(&got, info, sizeof got) == 0,
                          "prefix %zu parses differently", k);
        } else {
            cr_assert_eq(r, 0, "prefix %zu gives %d", k, r);
            cr_assert(untouched(&got), "out written on a prefix");
        }
    }
    if (final == 0)
        cr_assert_lt(n, PROXY_HEADER_MAX, "0 only while short");
    return final;
}

static int parse_str(const char *s, size_t n, struct proxy_info *info)
{
    return check_split((const unsigned char *)s, n, info);
}
#define PARSE(s, info) parse_str((s), sizeof(s) - 1, (info))

/* The address and port of a sockaddr, as text "ADDR PORT". */
static void addr_text(const struct sockaddr_storage *ss, char *buf,
                      size_t cap)
{
    char a[INET6_ADDRSTRLEN];

    if (ss->ss_family == AF_INET) {
        const struct sockaddr_in *s = (const struct sockaddr_in *)ss;
        inet_ntop(AF_INET, &s->sin_addr, a, sizeof a);
        snprintf(buf, cap, "%s %u", a, ntohs(s->sin_port));
    } else if (ss->ss_family == AF_INET6) {
        const struct sockaddr_in6 *s = (const struct sockaddr_in6 *)ss;
        inet_ntop(AF_INET6, &s->sin6_addr, a, sizeof a);
        snprintf(buf, cap, "[%s] %u", a, ntohs(s->sin6_port));
        cr_assert_eq(s->sin6_flowinfo, 0);
        cr_assert_eq(s->sin6_scope_id, 0);
    } else {
        snprintf(buf, cap, "family %d", ss->ss_family);
    }
}

static void expect_addrs(const struct proxy_info *p, int version,
                         const char *src, const char *dst)
{
    char s[80], d[80];

    cr_assert_eq(p->version, version);
    cr_assert(!p->local);
    addr_text(&p->src, s, sizeof s);
    addr_text(&p->dst, d, sizeof d);
    cr_assert_str_eq(s, src);
    cr_assert_str_eq(d, dst);
}

static void expect_local(const struct proxy_info *p, int version)
{
    static const struct sockaddr_storage zero;

    cr_assert_eq(p->version, version);
    cr_assert(p->local);
    cr_assert(memcmp(&p->src, &zero, sizeof zero) == 0);
    cr_assert(memcmp(&p->dst, &zero, sizeof zero) == 0);
}

/* ---- HAProxy's own headers ------------------------------------------------ */
/*
 * Captured from HAProxy 2.6.12 (Debian 12) on loopback: frontends bound to
 * 127.0.0.1 and [::1] (ports 47101, 47102) and to :::47103 / :::47104 with
 * v4v6; backends `server s1 127.0.0.1:47111 send-proxy check
 * check-send-proxy` and `server s2 127.0.0.1:47112 send-proxy-v2 check
 * check-send-proxy`; each client sent "w" after connecting.
 */

static const unsigned char hap_v1_ipv4[] =
    "PROXY TCP4 127.0.0.1 127.0.0.1 45464 47101\r\nw";
static const unsigned char hap_v1_ipv6[] = "PROXY TCP6 ::1 ::1 53868 47101\r\nw";
static const unsigned char hap_v1_mapped[] =
    "PROXY TCP6 ::ffff:127.0.0.1 ::ffff:127.0.0.1 57040 47103\r\nw";
/* the health check: a real line with the check connection's addresses */
static const unsigned char hap_v1_check[] =
    "PROXY TCP4 127.0.0.1 127.0.0.1 55304 47111\r\n";

static const unsigned char hap_v2_ipv4[] = {
    0x0d, 0x0a, 0x0d, 0x0a, 0x00, 0x0d, 0x0a, 0x51, 0x55, 0x49, 0x54, 0x0a,
    0x21, 0x11, 0x00, 0x0c, 0x7f, 0x00, 0x00, 0x01, 0x7f, 0x00, 0x00, 0x01,
    0x9b, 0x16, 0xb7, 0xfe, 'w'};
static const unsigned char hap_v2_ipv6[] = {
    0x0d, 0x0a, 0x0d, 0x0a, 0x00, 0x0d, 0x0a, 0x51, 0x55, 0x49, 0x54, 0x0a,
    0x21, 0x21, 0x00, 0x24, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1,
    0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 0x9f, 0x1e, 0xb7, 0xfe,
    'w'};
static const unsigned char hap_v2_mapped[] = {
    0x0d, 0x0a, 0x0d, 0x0a, 0x00, 0x0d, 0x0a, 0x51, 0x55, 0x49, 0x54, 0x0a,
    0x21, 0x21, 0x00, 0x24, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0xff, 0xff, 0x7f,
    0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0xff, 0xff, 0x7f, 0, 0, 1, 0xa0,
    0x24, 0xb8, 0x00, 'w'};
/* the health check: LOCAL, no family, no address */
static const unsigned char hap_v2_check[] = {
    0x0d, 0x0a, 0x0d, 0x0a, 0x00, 0x0d, 0x0a, 0x51, 0x55, 0x49, 0x54, 0x0a,
    0x20, 0x00, 0x00, 0x00};

Test(proxy, haproxy_v1)
{
    struct proxy_info p;

    cr_assert_eq(check_split(hap_v1_ipv4, sizeof hap_v1_ipv4 - 1, &p),
                 (int)sizeof hap_v1_ipv4 - 2, "the header, not the w");
    expect_addrs(&p, 1, "127.0.0.1 45464", "127.0.0.1 47101");
    cr_assert_eq(check_split(hap_v1_ipv6, sizeof hap_v1_ipv6 - 1, &p),
                 (int)sizeof hap_v1_ipv6 - 2);
    expect_addrs(&p, 1, "[::1] 53868", "[::1] 47101");
    cr_assert_eq(check_split(hap_v1_mapped, sizeof hap_v1_mapped - 1, &p),
                 (int)sizeof hap_v1_mapped - 2);
    expect_addrs(&p, 1, "[::ffff:127.0.0.1] 57040",
                 "[::ffff:127.0.0.1] 47103");
    cr_assert_eq(check_split(hap_v1_check, sizeof hap_v1_check - 1, &p),
                 (int)sizeof hap_v1_check - 1);
    expect_addrs(&p, 1, "127.0.0.1 55304", "127.0.0.1 47111");
}

Test(proxy, haproxy_v2)
{
    struct proxy_info p;

    cr_assert_eq(check_split(hap_v2_ipv4, sizeof hap_v2_ipv4, &p), 28);
    expect_addrs(&p, 2, "127.0.0.1 39702", "127.0.0.1 47102");
    cr_assert_eq(check_split(hap_v2_ipv6, sizeof hap_v2_ipv6, &p), 52);
    expect_addrs(&p, 2, "[::1] 40734", "[::1] 47102");
    cr_assert_eq(check_split(hap_v2_mapped, sizeof hap_v2_mapped, &p), 52);
    expect_addrs(&p, 2, "[::ffff:127.0.0.1] 40996",
                 "[::ffff:127.0.0.1] 47104");
    cr_assert_eq(check_split(hap_v2_check, sizeof hap_v2_check, &p), 16);
    expect_local(&p, 2);
}

/* ---- version 1 ------------------------------------------------------------- */

Test(proxy, v1_forms)
{
    struct proxy_info p;

    cr_assert_eq(PARSE("PROXY TCP4 192.0.2.1 198.51.100.7 51234 2323\r\n",
                       &p),
                 46);
    expect_addrs(&p, 1, "192.0.2.1 51234", "198.51.100.7 2323");
    cr_assert_gt(PARSE("PROXY TCP4 0.0.0.0 255.255.255.255 0 65535\r\n", &p),
                 0);
    expect_addrs(&p, 1, "0.0.0.0 0", "255.255.255.255 65535");
    cr_assert_gt(PARSE("PROXY TCP4 10.0.0.1 10.200.30.4 9 10\r\n", &p), 0);
    expect_addrs(&p, 1, "10.0.0.1 9", "10.200.30.4 10");
    cr_assert_gt(PARSE("PROXY TCP6 2001:DB8::1 2001:db8:0:0:0:0:0:7 1 2\r\n",
                       &p),
                 0);
    expect_addrs(&p, 1, "[2001:db8::1] 1", "[2001:db8::7] 2");
    /* the spec's longest lines: 56 and 104 bytes */
    cr_assert_eq(PARSE("PROXY TCP4 255.255.255.255 255.255.255.255 65535 "
                       "65535\r\n",
                       &p),
                 56);
    cr_assert_eq(PARSE("PROXY TCP6 ffff:ffff:ffff:ffff:ffff:ffff:ffff:ffff "
                       "ffff:ffff:ffff:ffff:ffff:ffff:ffff:ffff 65535 "
                       "65535\r\n",
                       &p),
                 104);
    expect_addrs(&p, 1, "[ffff:ffff:ffff:ffff:ffff:ffff:ffff:ffff] 65535",
                 "[ffff:ffff:ffff:ffff:ffff:ffff:ffff:ffff] 65535");
}

Test(proxy, v1_unknown)
{
    struct proxy_info p;

    cr_assert_eq(PARSE("PROXY UNKNOWN\r\n", &p), 15);
    expect_local(&p, 1);
    /* the longest line of all, exactly 107 bytes */
    cr_assert_eq(PARSE("PROXY UNKNOWN ffff:ffff:ffff:ffff:ffff:ffff:ffff:ffff "
                       "ffff:ffff:ffff:ffff:ffff:ffff:ffff:ffff 65535 "
                       "65535\r\n",
                       &p),
                 107);
    expect_local(&p, 1);
    /* whatever follows UNKNOWN is ignored, as the spec says */
    cr_assert_eq(PARSE("PROXY UNKNOWN  x\x01\xff 1.2.3 \r\nGET", &p), 27);
    expect_local(&p, 1);
}

/* An input and the error it must give. */
struct bad {
    const char *in;
    int err;
};

static void expect_errors(const struct bad *b, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        struct proxy_info p;
        int r = parse_str(b[i].in, strlen(b[i].in), &p);
        cr_assert_eq(r, b[i].err, "case %zu [%s]: %d (%s), want %d", i,
                     b[i].in, r, proxy_strerror(r), b[i].err);
    }
}

Test(proxy, v1_errors)
{
    static const struct bad bad[] = {
        {"GET / HTTP/1.0\r\n", PROXY_ERR_SIGNATURE},
        {"proxy TCP4 1.2.3.4 5.6.7.8 1 2\r\n", PROXY_ERR_SIGNATURE},
        {"PROXZ TCP4", PROXY_ERR_SIGNATURE},
        {"PR\r\n", PROXY_ERR_V1_SYNTAX}, /* a PROXY cut short */
        {"SSH-2.0-OpenSSH_9.2\r\n", PROXY_ERR_SIGNATURE},
        {"\xff\xfd\x01", PROXY_ERR_SIGNATURE},
        {"PROXY\r\n", PROXY_ERR_V1_SYNTAX},
        {"PROXYTCP4 1.2.3.4 5.6.7.8 1 2\r\n", PROXY_ERR_V1_SYNTAX},
        {"PROXY  TCP4 1.2.3.4 5.6.7.8 1 2\r\n", PROXY_ERR_V1_SYNTAX},
        {"PROXY TCP5 1.2.3.4 5.6.7.8 1 2\r\n", PROXY_ERR_V1_PROTO},
        {"PROXY tcp4 1.2.3.4 5.6.7.8 1 2\r\n", PROXY_ERR_V1_PROTO},
        {"PROXY UDP4 1.2.3.4 5.6.7.8 1 2\r\n", PROXY_ERR_V1_PROTO},
        {"PROXY UNKNOWNX\r\n", PROXY_ERR_V1_PROTO},
        {"PROXY TCP\r\n", PROXY_ERR_V1_PROTO},
        {"PROXY TCP4\r\n", PROXY_ERR_V1_SYNTAX},
        {"PROXY TCP4 \r\n", PROXY_ERR_V1_SYNTAX},
        {"PROXY \r\n", PROXY_ERR_V1_SYNTAX},
        {"PROXY UNKNOWN\n", PROXY_ERR_V1_SYNTAX},
        {"PROXY UNKNOWN\rX", PROXY_ERR_V1_SYNTAX},
        {"PROXY UNKNOWN\r\r\n", PROXY_ERR_V1_SYNTAX},
        {"PROXY TCP4 1.2.3.4 5.6.7.8 1 2\n", PROXY_ERR_V1_SYNTAX},
        {"PROXY TCP4 1.2.3.4 5.6.7.8 1 2\r", 0}, /* the LF may come */
        {"PROXY TCP4 1.2.3.4 5.6.7.8 1 2\r ", PROXY_ERR_V1_SYNTAX},
        {"PROXY TCP4 1.2.3.4 5.6.7.8 1 2 \r\n", PROXY_ERR_V1_SYNTAX},
        {"PROXY TCP4 1.2.3.4 5.6.7.8 1 2 3\r\n", PROXY_ERR_V1_SYNTAX},
        {"PROXY TCP4 1.2.3.4  5.6.7.8 1 2\r\n", PROXY_ERR_V1_SYNTAX},
        {"PROXY TCP4 1.2.3.4 5.6.7.8 1\r\n", PROXY_ERR_V1_SYNTAX},
        {"PROXY TCP4 1.2.3.4 5.6.7.8\r\n", PROXY_ERR_V1_SYNTAX},
        {"PROXY TCP4 1.2.3.4\r\n", PROXY_ERR_V1_SYNTAX},
        {"PROXY TCP4 1.2.3.4 5.6.7.8 1\t2\r\n", PROXY_ERR_V1_PORT},
        /* IPv4 addresses */
        {"PROXY TCP4 01.2.3.4 5.6.7.8 1 2\r\n", PROXY_ERR_V1_ADDR},
        {"PROXY TCP4 1.2.3.00 5.6.7.8 1 2\r\n", PROXY_ERR_V1_ADDR},
        {"PROXY TCP4 1.2.3 5.6.7.8 1 2\r\n", PROXY_ERR_V1_ADDR},
        {"PROXY TCP4 1.2.3.4.5 5.6.7.8 1 2\r\n", PROXY_ERR_V1_ADDR},
        {"PROXY TCP4 256.2.3.4 5.6.7.8 1 2\r\n", PROXY_ERR_V1_ADDR},
        {"PROXY TCP4 1.2.3.1000 5.6.7.8 1 2\r\n", PROXY_ERR_V1_ADDR},
        {"PROXY TCP4 1..3.4 5.6.7.8 1 2\r\n", PROXY_ERR_V1_ADDR},
        {"PROXY TCP4 .2.3.4 5.6.7.8 1 2\r\n", PROXY_ERR_V1_ADDR},
        {"PROXY TCP4 1.2.3. 5.6.7.8 1 2\r\n", PROXY_ERR_V1_ADDR},
        {"PROXY TCP4 1.2.3.a 5.6.7.8 1 2\r\n", PROXY_ERR_V1_ADDR},
        {"PROXY TCP4 0x1.2.3.4 5.6.7.8 1 2\r\n", PROXY_ERR_V1_ADDR},
        {"PROXY TCP4 16909060 5.6.7.8 1 2\r\n", PROXY_ERR_V1_ADDR},
        {"PROXY TCP4 ::1 ::1 1 2\r\n", PROXY_ERR_V1_ADDR},
        {"PROXY TCP4 1.2.3.4 5.6.7.08 1 2\r\n", PROXY_ERR_V1_ADDR},
        /* IPv6 addresses */
        {"PROXY TCP6 1.2.3.4 ::1 1 2\r\n", PROXY_ERR_V1_ADDR},
        {"PROXY TCP6 ::g ::1 1 2\r\n", PROXY_ERR_V1_ADDR},
        {"PROXY TCP6 1:2:3:4:5:6:7:8:9 ::1 1 2\r\n", PROXY_ERR_V1_ADDR},
        {"PROXY TCP6 1::2::3 ::1 1 2\r\n", PROXY_ERR_V1_ADDR},
        {"PROXY TCP6 fe80::1%lo ::1 1 2\r\n", PROXY_ERR_V1_ADDR},
        {"PROXY TCP6 [::1] ::1 1 2\r\n", PROXY_ERR_V1_ADDR},
        {"PROXY TCP6 ::1 ::ffff:1.2.3.04 1 2\r\n", PROXY_ERR_V1_ADDR},
        {"PROXY TCP6 0000:0000:0000:0000:0000:0000:0000:0000:0 ::1 1 2\r\n",
         PROXY_ERR_V1_ADDR},
        /* ports */
        {"PROXY TCP4 1.2.3.4 5.6.7.8 65536 2\r\n", PROXY_ERR_V1_PORT},
        {"PROXY TCP4 1.2.3.4 5.6.7.8 01 2\r\n", PROXY_ERR_V1_PORT},
        {"PROXY TCP4 1.2.3.4 5.6.7.8 00 2\r\n", PROXY_ERR_V1_PORT},
        {"PROXY TCP4 1.2.3.4 5.6.7.8 123456 2\r\n", PROXY_ERR_V1_PORT},
        {"PROXY TCP4 1.2.3.4 5.6.7.8 -1 2\r\n", PROXY_ERR_V1_PORT},
        {"PROXY TCP4 1.2.3.4 5.6.7.8 1 2a\r\n", PROXY_ERR_V1_PORT},
        {"PROXY TCP4 1.2.3.4 5.6.7.8 1 99999\r\n", PROXY_ERR_V1_PORT},
    };
    expect_errors(bad, sizeof bad / sizeof bad[0]);
}

Test(proxy, v1_length_bound)
{
    char line[PROXY_V1_MAX + 8];
    struct proxy_info p;

    /* 107 bytes without CRLF: too long, whatever they are */
    memcpy(line, "PROXY UNKNOWN ", 14);
    memset(line + 14, 'x', sizeof line - 14);
    cr_assert_eq(parse_str(line, PROXY_V1_MAX - 1, &p), 0);
    cr_assert_eq(parse_str(line, PROXY_V1_MAX, &p), PROXY_ERR_V1_LONG);
    cr_assert_eq(parse_str(line, sizeof line, &p), PROXY_ERR_V1_LONG);
    /* CRLF ending at byte 107: fine; one byte later: too long */
    line[PROXY_V1_MAX - 2] = '\r';
    line[PROXY_V1_MAX - 1] = '\n';
    cr_assert_eq(parse_str(line, sizeof line, &p), PROXY_V1_MAX);
    memset(line + 14, 'x', sizeof line - 14);
    line[PROXY_V1_MAX - 1] = '\r';
    line[PROXY_V1_MAX] = '\n';
    cr_assert_eq(parse_str(line, sizeof line, &p), PROXY_ERR_V1_LONG);
    /* a valid line stuck in endless spaces is refused before 107 bytes */
    memcpy(line, "PROXY TCP4 1.2.3.4 5.6.7.8 1 2", 30);
    memset(line + 30, ' ', sizeof line - 30);
    cr_assert_eq(parse_str(line, sizeof line, &p), PROXY_ERR_V1_SYNTAX);
}

/* ---- version 2 ------------------------------------------------------------- */

static const unsigned char sig[12] = {0x0d, 0x0a, 0x0d, 0x0a, 0x00, 0x0d,
                                      0x0a, 0x51, 0x55, 0x49, 0x54, 0x0a};

/* A v2 header: signature, ver_cmd, fam, the length of body, body. */
static size_t v2(unsigned char *out, unsigned ver_cmd, unsigned fam,
                 const unsigned char *body, size_t len)
{
    memcpy(out, sig, sizeof sig);
    out[12] = (unsigned char)ver_cmd;
    out[13] = (unsigned char)fam;
    out[14] = (unsigned char)(len >> 8);
    out[15] = (unsigned char)len;
    if (len)
        memcpy(out + 16, body, len);
    return 16 + len;
}

static const unsigned char ipv4_block[12] = {192, 0,  2,    1,    198, 51,
                                             100, 7,  0xc8, 0x22, 0x09, 0x13};

Test(proxy, v2_forms)
{
    unsigned char h[PROXY_HEADER_MAX + 16], body[PROXY_V2_LEN_MAX];
    struct proxy_info p;
    size_t n;

    /* TCP over IPv4: 51234 and 2323 */
    n = v2(h, 0x21, 0x11, ipv4_block, 12);
    cr_assert_eq(check_split(h, n, &p), 28);
    expect_addrs(&p, 2, "192.0.2.1 51234", "198.51.100.7 2323");
    /* with TLVs: NOOP (empty), ALPN "w3d", CRC32C (not checked) */
    memcpy(body, ipv4_block, 12);
    memcpy(body + 12, "\x04\x00\x00" "\x01\x00\x03w3d" "\x03\x00\x04\x01\x02\x03\x04",
           3 + 6 + 7);
    n = v2(h, 0x21, 0x11, body, 12 + 16);
    cr_assert_eq(check_split(h, n, &p), 16 + 28);
    expect_addrs(&p, 2, "192.0.2.1 51234", "198.51.100.7 2323");
    /* the longest we take: 1024 bytes after the fixed part */
    memset(body + 12, 0, sizeof body - 12);
    body[12] = 0x04;
    body[13] = (PROXY_V2_LEN_MAX - 12 - 3) >> 8;
    body[14] = (PROXY_V2_LEN_MAX - 12 - 3) & 0xff;
    n = v2(h, 0x21, 0x11, body, PROXY_V2_LEN_MAX);
    cr_assert_eq(check_split(h, n, &p), PROXY_HEADER_MAX);
    expect_addrs(&p, 2, "192.0.2.1 51234", "198.51.100.7 2323");
    /* LOCAL, with what HAProxy may add (a CRC32C TLV), and with an address
     * block: ignored, whatever the family says */
    n = v2(h, 0x20, 0x00, (const unsigned char *)"\x03\x00\x04\0\0\0\0", 7);
    cr_assert_eq(check_split(h, n, &p), 23);
    expect_local(&p, 2);
    n = v2(h, 0x20, 0x11, ipv4_block, 12);
    cr_assert_eq(check_split(h, n, &p), 28);
    expect_local(&p, 2);
    n = v2(h, 0x20, 0xff, ipv4_block, 5);
    cr_assert_eq(check_split(h, n, &p), 21);
    expect_local(&p, 2);
    /* PROXY with a family we do not use: the connection's addresses */
    n = v2(h, 0x21, 0x00, NULL, 0); /* UNSPEC */
    cr_assert_eq(check_split(h, n, &p), 16);
    expect_local(&p, 2);
    n = v2(h, 0x21, 0x00, ipv4_block, 12); /* UNSPEC, something after */
    cr_assert_eq(check_split(h, n, &p), 28);
    expect_local(&p, 2);
    n = v2(h, 0x21, 0x12, ipv4_block, 12); /* UDP over IPv4 */
    cr_assert_eq(check_split(h, n, &p), 28);
    expect_local(&p, 2);
    n = v2(h, 0x21, 0x10, NULL, 0); /* IPv4, protocol UNSPEC */
    cr_assert_eq(check_split(h, n, &p), 16);
    expect_local(&p, 2);
    memset(body, 'u', 216);
    n = v2(h, 0x21, 0x31, body, 216); /* UNIX stream */
    cr_assert_eq(check_split(h, n, &p), 16 + 216);
    expect_local(&p, 2);
    n = v2(h, 0x21, 0x32, body, 216); /* UNIX datagram */
    cr_assert_eq(check_split(h, n, &p), 16 + 216);
    expect_local(&p, 2);
    memset(body, 0, 36);
    n = v2(h, 0x21, 0x22, body, 36); /* UDP over IPv6 */
    cr_assert_eq(check_split(h, n, &p), 52);
    expect_local(&p, 2);
}

Test(proxy, v2_errors)
{
    unsigned char h[PROXY_HEADER_MAX + 16], body[PROXY_V2_LEN_MAX + 8];
    struct proxy_info p;
    size_t n;

    memset(body, 0, sizeof body);
    memcpy(body, ipv4_block, 12);
    /* the signature, wrong at each of its bytes */
    for (size_t i = 0; i < sizeof sig; i++) {
        n = v2(h, 0x21, 0x11, body, 12);
        h[i] ^= 0x40;
        cr_assert_eq(check_split(h, n, &p), PROXY_ERR_SIGNATURE, "byte %zu",
                     i);
    }
    n = v2(h, 0x11, 0x11, body, 12);
    cr_assert_eq(check_split(h, n, &p), PROXY_ERR_V2_VERSION);
    n = v2(h, 0x31, 0x11, body, 12);
    cr_assert_eq(check_split(h, n, &p), PROXY_ERR_V2_VERSION);
    n = v2(h, 0x01, 0x11, body, 12);
    cr_assert_eq(check_split(h, n, &p), PROXY_ERR_V2_VERSION);
    n = v2(h, 0x22, 0x11, body, 12);
    cr_assert_eq(check_split(h, n, &p), PROXY_ERR_V2_COMMAND);
    n = v2(h, 0x2f, 0x11, body, 12);
    cr_assert_eq(check_split(h, n, &p), PROXY_ERR_V2_COMMAND);
    n = v2(h, 0x21, 0x41, body, 12);
    cr_assert_eq(check_split(h, n, &p), PROXY_ERR_V2_FAMILY);
    n = v2(h, 0x21, 0x13, body, 12);
    cr_assert_eq(check_split(h, n, &p), PROXY_ERR_V2_FAMILY);
    n = v2(h, 0x21, 0xf0, body, 12);
    cr_assert_eq(check_split(h, n, &p), PROXY_ERR_V2_FAMILY);
    /* lengths: over the bound, and short of the family's addresses */
    n = v2(h, 0x21, 0x11, body, PROXY_V2_LEN_MAX + 1);
    cr_assert_eq(check_split(h, n, &p), PROXY_ERR_V2_LENGTH);
    n = v2(h, 0x20, 0x00, body, PROXY_V2_LEN_MAX + 1);
    cr_assert_eq(check_split(h, n, &p), PROXY_ERR_V2_LENGTH, "LOCAL too");
    n = v2(h, 0x21, 0x11, body, 11);
    cr_assert_eq(check_split(h, n, &p), PROXY_ERR_V2_LENGTH);
    n = v2(h, 0x21, 0x21, body, 35);
    cr_assert_eq(check_split(h, n, &p), PROXY_ERR_V2_LENGTH);
    n = v2(h, 0x21, 0x12, body, 11);
    cr_assert_eq(check_split(h, n, &p), PROXY_ERR_V2_LENGTH);
    n = v2(h, 0x21, 0x31, body, 215);
    cr_assert_eq(check_split(h, n, &p), PROXY_ERR_V2_LENGTH);
    /* the 65535 a hostile length may say: refused at once */
    n = v2(h, 0x21, 0x11, body, 12);
    h[14] = h[15] = 0xff;
    cr_assert_eq(check_split(h, 16, &p), PROXY_ERR_V2_LENGTH);
    /* TLVs: a part of a TLV head, a value running past the end */
    n = v2(h, 0x21, 0x11, body, 14);
    cr_assert_eq(check_split(h, n, &p), PROXY_ERR_V2_TLV);
    memcpy(body + 12, "\x01\x00\x04w3d", 6);
    n = v2(h, 0x21, 0x11, body, 18);
    cr_assert_eq(check_split(h, n, &p), PROXY_ERR_V2_TLV);
    memcpy(body + 12, "\x01\x00\x03w3d\x04", 7);
    n = v2(h, 0x21, 0x11, body, 19);
    cr_assert_eq(check_split(h, n, &p), PROXY_ERR_V2_TLV);
    body[36] = 1;
    n = v2(h, 0x21, 0x21, body, 37);
    cr_assert_eq(check_split(h, n, &p), PROXY_ERR_V2_TLV);
    /* a v1 line where v2 was asked for is fine: the caller does not know
     * which one comes, both are read */
    cr_assert_gt(PARSE("PROXY UNKNOWN\r\n", &p), 0);
}

/* ---- any input ---------------------------------------------------------------- */

Test(proxy, nothing_and_one_byte)
{
    struct proxy_info p;

    cr_assert_eq(parse_exact((const unsigned char *)"", 0, &p), 0);
    cr_assert(untouched(&p));
    cr_assert_eq(proxy_parse(NULL, 0, &p), 0, "n == 0 reads nothing");
    for (unsigned c = 0; c < 256; c++) {
        unsigned char b = (unsigned char)c;
        int r = parse_exact(&b, 1, &p);
        cr_assert_eq(r, (c == 'P' || c == '\r') ? 0 : PROXY_ERR_SIGNATURE,
                     "first byte %02x", c);
    }
}

Test(proxy, random_bytes)
{
    enum { ROUNDS = 20000 };
    static const unsigned char *const seeds[] = {
        hap_v1_ipv4, hap_v1_ipv6, hap_v1_mapped, hap_v2_ipv4, hap_v2_ipv6,
        hap_v2_mapped, hap_v2_check};
    static const size_t seed_len[] = {
        sizeof hap_v1_ipv4 - 1, sizeof hap_v1_ipv6 - 1,
        sizeof hap_v1_mapped - 1, sizeof hap_v2_ipv4, sizeof hap_v2_ipv6,
        sizeof hap_v2_mapped, sizeof hap_v2_check};
    unsigned char in[PROXY_HEADER_MAX + 64];
    uint64_t s = 16;
    unsigned ok = 0, errs = 0;

    for (int round = 0; round < ROUNDS; round++) {
        size_t n, pick = rng_xorshift64star(&s) % 8;
        struct proxy_info a, b;
        int r;

        if (pick < 7) { /* a real header with a few bytes changed */
            n = seed_len[pick];
            memcpy(in, seeds[pick], n);
            for (int m = (int)(rng_xorshift64star(&s) % 3); m > 0; m--)
                in[rng_xorshift64star(&s) % n] =
                    (unsigned char)rng_xorshift64star(&s);
        } else { /* noise, long enough to need an answer */
            n = PROXY_HEADER_MAX + rng_xorshift64star(&s) % 64;
            for (size_t i = 0; i < n; i++)
                in[i] = (unsigned char)(rng_xorshift64star(&s) >> 32);
            if (rng_xorshift64star(&s) & 1)
                memcpy(in, sig, sizeof sig);
            else if (rng_xorshift64star(&s) & 1)
                memcpy(in, "PROXY ", 6);
        }
        r = parse_exact(in, n, &a);
        cr_assert(r <= (int)n, "longer than its input");
        if (n >= PROXY_HEADER_MAX)
            cr_assert_neq(r, 0, "an answer once there are enough bytes");
        cr_assert_eq(parse_exact(in, n, &b), r, "deterministic");
        if (r > 0) {
            cr_assert(memcmp(&a, &b, sizeof a) == 0);
            cr_assert(a.version == 1 || a.version == 2);
            if (!a.local)
                cr_assert(a.src.ss_family == a.dst.ss_family &&
                          (a.src.ss_family == AF_INET ||
                           a.src.ss_family == AF_INET6));
            ok++;
        } else {
            cr_assert(untouched(&a));
            cr_assert_str_neq(proxy_strerror(r), "?");
            errs += r < 0;
        }
    }
    cr_assert_gt(ok, 100, "some headers survive a changed byte");
    cr_assert_gt(errs, 100);
}

Test(proxy, strerror)
{
    for (int e = PROXY_ERR_V2_TLV; e <= PROXY_ERR_SIGNATURE; e++) {
        const char *s = proxy_strerror(e);
        cr_assert_str_neq(s, "?", "error %d", e);
        for (int f = PROXY_ERR_V2_TLV; f < e; f++)
            cr_assert_str_neq(s, proxy_strerror(f), "%d and %d", e, f);
    }
    cr_assert_str_eq(proxy_strerror(PROXY_ERR_V2_TLV - 1), "?");
    cr_assert_str_eq(proxy_strerror(0), "more bytes needed");
    cr_assert_str_eq(proxy_strerror(16), "complete header");
    cr_assert(strstr(proxy_strerror(PROXY_ERR_V1_LONG), "107") != NULL);
    cr_assert(strstr(proxy_strerror(PROXY_ERR_V2_LENGTH), "1024") != NULL);
}

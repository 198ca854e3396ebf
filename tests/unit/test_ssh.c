/*
 * test_ssh.c - the pure parts of server/ssh.c: the player name an SSH user
 * name gives, the bytes that turn a client away (read back field by field
 * as RFC 4253 lays them out, not with the code that wrote them), and the
 * host key: made with mode 0600, loaded again with the same fingerprint,
 * and every unusable file refused with a message.
 */
#include <criterion/criterion.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "ssh.h"

Test(ssh_name, usable_user_names_are_names)
{
    char out[SSHD_NAME_MAX + 1];
    static const char *const good[] = {"alice", "Al", "Zed_9.x-y",
                                       "abcdefghijklmnop", "..", "a-"};
    for (size_t i = 0; i < sizeof good / sizeof good[0]; i++) {
        cr_assert(sshd_name(good[i], out), "%s", good[i]);
        cr_assert_str_eq(out, good[i]);
    }
}

Test(ssh_name, unusable_ones_are_no_name)
{
    char out[SSHD_NAME_MAX + 1] = "junk";
    static const char *const bad[] = {"", "a", "abcdefghijklmnopq", "a b",
                                      "al@ice", "\xc3\xa9t\xc3\xa9", "a\n",
                                      "tab\there", "x/y", "\"q\""};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        cr_assert_not(sshd_name(bad[i], out), "'%s'", bad[i]);
        cr_assert_str_eq(out, "", "'%s' left '%s'", bad[i], out);
    }
    cr_assert_not(sshd_name(NULL, out));
}

static uint32_t u32(const unsigned char *p)
{
    return (uint32_t)p[0] << 24 | (uint32_t)p[1] << 16 | (uint32_t)p[2] << 8 |
           p[3];
}

Test(ssh_refusal, an_identification_line_then_one_disconnect_packet)
{
    static const char line[] =
        "w3d: the server is full right now, please try again later.\r\n";
    unsigned char b[SSHD_REFUSAL_MAX];
    size_t n = sshd_refusal(line, b, sizeof b);
    cr_assert_gt(n, 0);
    cr_assert_leq(n, SSHD_REFUSAL_MAX);
    /* "SSH-2.0-" software "\r\n" */
    cr_assert_eq(memcmp(b, "SSH-2.0-w3d_", 12), 0);
    unsigned char *crlf = memchr(b, '\n', n);
    cr_assert(crlf && crlf[-1] == '\r');
    const unsigned char *p = crlf + 1;
    size_t left = n - (size_t)(p - b);
    /* uint32 packet_length, byte padding_length, payload, padding */
    uint32_t plen = u32(p);
    unsigned pad = p[4];
    cr_assert_eq(left, 4 + plen, "packet_length %u, %zu bytes", plen, left);
    cr_assert_eq((4 + plen) % 8, 0, "not a multiple of 8: %u", 4 + plen);
    cr_assert_geq(pad, 4);
    size_t payload = plen - 1 - pad;
    const unsigned char *m = p + 5;
    cr_assert_eq(m[0], 1, "SSH_MSG_DISCONNECT");
    cr_assert_eq(u32(m + 1), 12, "SSH_DISCONNECT_TOO_MANY_CONNECTIONS");
    uint32_t tlen = u32(m + 5);
    cr_assert_eq(tlen, strlen(line) - 2, "the line without its CR LF");
    cr_assert_eq(memcmp(m + 9, line, tlen), 0);
    cr_assert_eq(u32(m + 9 + tlen), 0, "an empty language tag");
    cr_assert_eq(payload, 1 + 4 + 4 + tlen + 4);
}

Test(ssh_refusal, every_length_pads_right_and_nothing_overflows)
{
    char line[400];
    for (size_t len = 0; len < sizeof line - 1; len++) {
        memset(line, 'x', len);
        line[len] = 0;
        unsigned char b[SSHD_REFUSAL_MAX + 16];
        memset(b, 0xAA, sizeof b);
        size_t n = sshd_refusal(line, b, SSHD_REFUSAL_MAX);
        cr_assert_gt(n, 0);
        cr_assert_leq(n, SSHD_REFUSAL_MAX, "%zu for %zu", n, len);
        for (size_t k = SSHD_REFUSAL_MAX; k < sizeof b; k++)
            cr_assert_eq(b[k], 0xAA, "wrote past the end");
        const unsigned char *p = memchr(b, '\n', n) + 1;
        uint32_t plen = u32(p);
        cr_assert_eq((size_t)(p - b) + 4 + plen, n);
        cr_assert_eq((4 + plen) % 8, 0);
        cr_assert_geq(p[4], 4);
    }
    /* too small a buffer: nothing */
    unsigned char small[SSHD_REFUSAL_MAX - 1];
    cr_assert_eq(sshd_refusal("x", small, sizeof small), 0);
}

Test(ssh_refusal, control_bytes_do_not_reach_the_client)
{
    unsigned char b[SSHD_REFUSAL_MAX];
    size_t n = sshd_refusal("a\x1b[2Jb\"c", b, sizeof b);
    cr_assert_gt(n, 0);
    cr_assert_null(memchr(b, 0x1b, n), "an escape went through");
}

/* --- the host key ------------------------------------------------------------ */

static char dir[] = "/tmp/w3d-test-ssh-XXXXXX";

static void make_dir(void)
{
    strcpy(dir, "/tmp/w3d-test-ssh-XXXXXX");
    cr_assert(mkdtemp(dir));
}

static void remove_dir(const char *const *files)
{
    char p[256];
    for (int i = 0; files[i]; i++) {
        snprintf(p, sizeof p, "%s/%s", dir, files[i]);
        unlink(p);
    }
    rmdir(dir);
}

Test(ssh_host, made_once_with_mode_0600_and_loaded_again)
{
    make_dir();
    char path[256], err[512], fp[SSHD_FINGERPRINT_MAX];
    snprintf(path, sizeof path, "%s/key", dir);
    umask(022); /* what a shell usually has: must not matter */
    struct sshd_host *h = sshd_host_open(path, err, sizeof err);
    cr_assert(h, "%s", err);
    cr_assert(sshd_host_generated(h));
    cr_assert_str_eq(sshd_host_type(h), "ssh-ed25519");
    cr_assert_eq(strncmp(sshd_host_fingerprint(h), "SHA256:", 7), 0);
    snprintf(fp, sizeof fp, "%s", sshd_host_fingerprint(h));
    sshd_host_free(h);
    struct stat st;
    cr_assert_eq(stat(path, &st), 0);
    cr_assert_eq(st.st_mode & 0777, 0600, "mode %o", st.st_mode & 0777);

    h = sshd_host_open(path, err, sizeof err);
    cr_assert(h, "%s", err);
    cr_assert_not(sshd_host_generated(h));
    cr_assert_not(sshd_host_too_open(h));
    cr_assert_str_eq(sshd_host_fingerprint(h), fp);
    sshd_host_free(h);

    /* readable by others: still used, and said */
    chmod(path, 0644);
    h = sshd_host_open(path, err, sizeof err);
    cr_assert(h, "%s", err);
    cr_assert(sshd_host_too_open(h));
    sshd_host_free(h);
    remove_dir((const char *const[]){"key", NULL});
}

Test(ssh_host, unusable_files_are_refused_with_the_reason)
{
    make_dir();
    char path[256], err[512];
    /* not a key */
    snprintf(path, sizeof path, "%s/junk", dir);
    FILE *f = fopen(path, "w");
    cr_assert(f);
    fputs("-----BEGIN OPENSSH PRIVATE KEY-----\nnonsense\n", f);
    fclose(f);
    cr_assert_null(sshd_host_open(path, err, sizeof err));
    cr_assert(strstr(err, path) && strstr(err, "not a private key"), "%s",
              err);
    /* empty */
    snprintf(path, sizeof path, "%s/empty", dir);
    f = fopen(path, "w");
    fclose(f);
    cr_assert_null(sshd_host_open(path, err, sizeof err));
    cr_assert(strstr(err, "not a private key"), "%s", err);
    /* a directory */
    cr_assert_null(sshd_host_open(dir, err, sizeof err));
    cr_assert(strstr(err, "not a regular file"), "%s", err);
    /* nowhere to make one */
    snprintf(path, sizeof path, "%s/missing/key", dir);
    cr_assert_null(sshd_host_open(path, err, sizeof err));
    cr_assert(strstr(err, "cannot create the host key"), "%s", err);
    remove_dir((const char *const[]){"junk", "empty", NULL});
}

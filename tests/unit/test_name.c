/*
 * test_name.c - player names (name.h): which strings are names (every
 * byte value in every position, the lengths around 2 and 16), case-blind
 * equality, and the generated defaults (always valid, all 1024 distinct,
 * the same for the same number).
 */
#include <criterion/criterion.h>

#include <stdio.h>
#include <string.h>

#include "../lib/rng.h"
#include "w3d/name.h"

/* The rule, written out again here: 2..16 of A-Z a-z 0-9 _ . - */
static bool allowed(int c)
{
    return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') ||
           (c >= '0' && c <= '9') || c == '_' || c == '.' || c == '-';
}

Test(name, every_byte_in_every_position)
{
    int ok = 0, refused = 0;
    for (int len = 2; len <= 16; len += 7) { /* 2, 9, 16 */
        for (int pos = 0; pos < len; pos++) {
            for (int c = 1; c < 256; c++) {
                char s[32];
                memset(s, 'a', (size_t)len);
                s[len] = '\0';
                s[pos] = (char)c;
                const char *why = name_check(s);
                if (allowed(c)) {
                    cr_assert_null(why, "byte %02x at %d of %d: %s", c, pos,
                                   len, why);
                    ok++;
                } else {
                    cr_assert_str_eq(why, "only letters, digits, _ . and - "
                                          "(no spaces)",
                                     "byte %02x at %d of %d", c, pos, len);
                    refused++;
                }
                cr_assert_eq(name_char_ok(c), allowed(c));
            }
        }
    }
    cr_assert_eq(ok, (2 + 9 + 16) * 65);
    cr_assert_eq(refused, (2 + 9 + 16) * (255 - 65));
}

Test(name, lengths)
{
    char s[40];
    for (int len = 0; len <= 32; len++) {
        memset(s, 'x', (size_t)len);
        s[len] = '\0';
        const char *why = name_check(s);
        if (len == 0)
            cr_assert_str_eq(why, "no name");
        else if (len < 2)
            cr_assert_str_eq(why, "too short (2 to 16 characters)");
        else if (len > 16)
            cr_assert_str_eq(why, "too long (2 to 16 characters)");
        else
            cr_assert_null(why, "length %d", len);
    }
    cr_assert_str_eq(name_check(NULL), "no name");
    /* too long wins over a bad character beyond the 16th */
    cr_assert_str_eq(name_check("abcdefghijklmnopq r"),
                     "too long (2 to 16 characters)");
    /* a bad character wins over too short */
    cr_assert_str_eq(name_check(" "),
                     "only letters, digits, _ . and - (no spaces)");
    cr_assert_null(name_check("a.b"));
    cr_assert_null(name_check("--"));
    cr_assert_null(name_check("Zoe_99"));
    cr_assert_not_null(name_check("zo\xc3\xab")); /* UTF-8 */
    cr_assert_not_null(name_check("tab\there"));
}

Test(name, equal_without_case)
{
    cr_assert(name_equal("Ann", "ann"));
    cr_assert(name_equal("ANN-1", "ann-1"));
    cr_assert(name_equal("x", "x"));
    cr_assert_not(name_equal("ann", "anne"));
    cr_assert_not(name_equal("anne", "ann"));
    cr_assert_not(name_equal("a_b", "a-b"));
    /* only ASCII letters fold: '[' (0x5b) is not '{' (0x7b) */
    cr_assert_not(name_equal("a[", "a{"));
    cr_assert_not(name_equal("@", "`"));
    cr_assert_not(name_equal(NULL, "a"));
    cr_assert_not(name_equal("a", NULL));
    for (int c = 0; c < 256; c++)
        for (int d = 0; d < 256; d += 17) {
            char a[2] = {(char)c, 0}, b[2] = {(char)d, 0};
            bool same = c == d || (c >= 'A' && c <= 'Z' && d == c + 32) ||
                        (d >= 'A' && d <= 'Z' && c == d + 32);
            cr_assert_eq(name_equal(a, b), same, "%02x %02x", c, d);
        }
}

Test(name, generated_names)
{
    char seen[1024][NAME_SIZE];
    for (uint64_t r = 0; r < 1024; r++) {
        char n[NAME_SIZE];
        memset(n, '#', sizeof n);
        name_generate(r, n);
        cr_assert_null(name_check(n), "%s: %s", n, name_check(n));
        cr_assert_leq(strlen(n), 13);
        cr_assert_neq(strchr(n, '-'), NULL);
        for (uint64_t k = 0; k < r; k++)
            cr_assert_str_neq(seen[k], n, "%s twice", n);
        memcpy(seen[r], n, sizeof n);
    }
    /* the low ten bits choose; the same number, the same name */
    uint64_t s = 5;
    for (int i = 0; i < 1000; i++) {
        uint64_t r = rng_splitmix64(&s);
        char a[NAME_SIZE], b[NAME_SIZE];
        name_generate(r, a);
        name_generate(r & 1023, b);
        cr_assert_str_eq(a, b);
    }
    char n[NAME_SIZE];
    name_generate(0, n);
    cr_assert_str_eq(n, "brave-otter");
}

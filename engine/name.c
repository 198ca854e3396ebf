/*
 * name.c - player names: validation and generated defaults (name.h).
 *
 * The character set is the one of host names and user names, plus '_' and
 * '.': what reads as one word in a chat line ("otter: hi") and in the
 * player list, and what every terminal draws one column wide.  Checking is
 * by hand, not with <ctype.h>: isalnum() depends on the locale, and a name
 * must mean the same on every server.
 */
#include "w3d/name.h"

#include <stddef.h>
#include <string.h>

/* 32 adjectives and 32 animals, each at most 6 characters: a generated
 * name is at most 6 + 1 + 6 = 13 characters, below NAME_LEN_MAX, and
 * 32 x 32 = 1024 of them. */
static const char *const adjectives[] = {
    "brave", "quick", "calm",  "bold",  "keen",  "swift", "sly",   "wild",
    "proud", "quiet", "lucky", "eager", "happy", "jolly", "merry", "witty",
    "noble", "gentle", "fierce", "clever", "silent", "steady", "bright",
    "grim",  "dusty", "misty", "sunny", "rusty", "lone",  "red",   "blue",
    "green"};
static const char *const animals[] = {
    "otter", "badger", "falcon", "heron", "lynx",  "marten", "raven", "stoat",
    "viper", "wolf",   "bison",  "crane", "eagle", "ferret", "gecko", "hare",
    "ibex",  "jackal", "koala",  "lemur", "moose", "newt",   "okapi", "panda",
    "quail", "rhino",  "seal",   "tapir", "urchin", "vole",  "walrus", "yak"};

enum {
    ADJECTIVES = sizeof adjectives / sizeof adjectives[0],
    ANIMALS = sizeof animals / sizeof animals[0]
};
_Static_assert(ADJECTIVES == 32 && ANIMALS == 32, "1024 names, 10 bits");

bool name_char_ok(int c)
{
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') ||
           (c >= '0' && c <= '9') || c == '_' || c == '.' || c == '-';
}

const char *name_check(const char *name)
{
    if (!name || !name[0])
        return "no name";
    size_t n = strnlen(name, NAME_LEN_MAX + 1);
    if (n > NAME_LEN_MAX)
        return "too long (2 to 16 characters)";
    for (size_t i = 0; i < n; i++)
        if (!name_char_ok((unsigned char)name[i]))
            return "only letters, digits, _ . and - (no spaces)";
    if (n < NAME_LEN_MIN)
        return "too short (2 to 16 characters)";
    return NULL;
}

static int lower(int c)
{
    return c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c;
}

bool name_equal(const char *a, const char *b)
{
    if (!a || !b)
        return false;
    for (;; a++, b++) {
        if (lower((unsigned char)*a) != lower((unsigned char)*b))
            return false;
        if (!*a)
            return true;
    }
}

void name_generate(uint64_t r, char out[NAME_SIZE])
{
    const char *adj = adjectives[r % ADJECTIVES];
    const char *animal = animals[(r / ADJECTIVES) % ANIMALS];
    size_t na = strlen(adj), nb = strlen(animal);
    memcpy(out, adj, na);
    out[na] = '-';
    memcpy(out + na + 1, animal, nb + 1);
}

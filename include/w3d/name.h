/*
 * name.h - player names: what a valid one is, and a generated default.
 *
 * A name is 2 to 16 characters, each an ASCII letter, a digit, '_', '.'
 * or '-'.  Nothing else: no spaces (a name is one word in chat and in the
 * list), nothing outside ASCII (every terminal shows the same width).
 * Names compare without regard to case (name_equal()), so "Ann" and "ann"
 * cannot both be online; uniqueness among the players online is the
 * world's business (game.h, game_set_name()).
 *
 * Pure: no allocation, no globals; the strings returned are static.
 */
#ifndef W3D_NAME_H
#define W3D_NAME_H

#include <stdbool.h>
#include <stdint.h>

enum {
    NAME_LEN_MIN = 2,  /* characters */
    NAME_LEN_MAX = 16, /* characters; a name fits in char[NAME_LEN_MAX + 1] */
    NAME_SIZE = NAME_LEN_MAX + 1
};

/*
 * Whether `name` (NUL-terminated) is a valid name.  Returns NULL when it
 * is, else why not, as a short lower-case phrase a prompt can show after
 * "name refused: " (a static string): "no name", "too short (2 to 16
 * characters)", "too long (2 to 16 characters)", "only letters, digits,
 * _ . and - (no spaces)".  A string longer than 16 is "too long" whatever
 * it holds; only its first 17 bytes are read.
 */
const char *name_check(const char *name);

/* Whether c may appear in a name. */
bool name_char_ok(int c);

/* Whether two names are the same one: equal without regard to ASCII case
 * (NULL equals nothing). */
bool name_equal(const char *a, const char *b);

/*
 * A default name made from a random number: an adjective and an animal
 * joined by '-' ("brave-otter"), always valid, at most 13 characters,
 * written to out (NUL-terminated).  The same r gives the same name; 1024
 * different names in all (r's low 10 bits choose).
 */
void name_generate(uint64_t r, char out[NAME_SIZE]);

#endif

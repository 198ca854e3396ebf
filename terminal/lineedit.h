/*
 * lineedit.h - one line of text typed key by key: the name prompt and the
 * chat line.
 *
 * Keys in (struct keys_event, keys.h), a line of at most `cap` characters
 * out, with its cursor at the end:
 *
 *   a printable character (KEYS_CHAR, 0x20..0x7e, alone or with Shift)
 *                       is added at the end, if the line has room;
 *   Backspace           takes the last character off;
 *   Ctrl-U              clears the line;
 *   Enter               submits it: the caller reads lineedit_text() and
 *                       then clears it (lineedit_clear());
 *   Escape              cancels: the line is cleared.
 *
 * Everything else is ignored: other named keys (arrows, Tab, Delete, F1
 * ...), other Ctrl letters, characters with Ctrl, Alt or another modifier
 * than Shift and the locks (shortcuts, not text), key releases (the kitty
 * keyboard protocol reports them; a press and its repeats act), cursor
 * reports.  So nothing outside printable ASCII ever enters the line.
 *
 * Pure: no allocation (the text lives in the struct), no I/O, no globals.
 */
#ifndef W3D_LINEEDIT_H
#define W3D_LINEEDIT_H

#include <stdbool.h>
#include <stddef.h>

#include "keys.h"

enum {
    LINEEDIT_MAX = 255 /* the longest cap, characters */
};

/* What a key did. */
enum lineedit_result {
    LINEEDIT_IGNORED = 0, /* nothing: not a key the editor knows, or no
                           * change (Backspace on an empty line) */
    LINEEDIT_CHANGED,     /* the line changed */
    LINEEDIT_FULL,        /* a character that did not fit: the line is at
                           * its cap and did not change */
    LINEEDIT_SUBMIT,      /* Enter: the line is ready, unchanged */
    LINEEDIT_CANCEL       /* Escape: the line was cleared */
};

/* Caller-allocated; set up with lineedit_init().  Read it through the
 * functions below. */
struct lineedit {
    char text[LINEEDIT_MAX + 1]; /* NUL-terminated, printable ASCII */
    size_t len;                  /* characters in text */
    size_t cap;                  /* 1..LINEEDIT_MAX */
};

/* An empty line of at most cap characters (clamped to 1..LINEEDIT_MAX). */
void lineedit_init(struct lineedit *e, size_t cap);

/* Empty the line. */
void lineedit_clear(struct lineedit *e);

/* Replace the line by s (a default to edit, such as the generated name):
 * its printable ASCII characters, up to the cap.  Returns 0, or -1 if
 * something of s was left out. */
int lineedit_set(struct lineedit *e, const char *s);

/* Apply one key event. */
enum lineedit_result lineedit_key(struct lineedit *e,
                                  const struct keys_event *ev);

/* The line, NUL-terminated (valid until the next call that changes it). */
const char *lineedit_text(const struct lineedit *e);

/* Its length in characters, which is also the cursor's column in it. */
size_t lineedit_len(const struct lineedit *e);

/* For a field `width` columns wide that shows the line and the cursor
 * after it: the index of the first character to show, so that the end of
 * the line and the cursor fit (0 when all of it fits in width - 1). */
size_t lineedit_view(const struct lineedit *e, size_t width);

#endif

/*
 * lineedit.c - the line editor of the name prompt and the chat line
 * (lineedit.h).
 *
 * The cursor stays at the end: a prompt for a name or one chat line is
 * short, and every key that would move it (arrows, Home, End) is also a
 * game key somewhere, so the editor leaves them alone.  The one rule that
 * matters for safety is that a byte outside printable ASCII never gets
 * in: the line ends up in other players' terminals (chat) and in the log,
 * where a control byte would be an escape sequence of our making.  So a
 * character is checked here again, whatever the decoder promised.
 */
#include "lineedit.h"

#include <string.h>

enum {
    PRINT_FIRST = 0x20, /* printable ASCII, space included */
    PRINT_LAST = 0x7e,
    CLEAR_KEY = 'u',    /* Ctrl-U */
    /* modifiers a text character may carry: Shift and the locks */
    TEXT_MODS = KEYS_MOD_SHIFT | KEYS_MOD_CAPS_LOCK | KEYS_MOD_NUM_LOCK
};

void lineedit_init(struct lineedit *e, size_t cap)
{
    memset(e, 0, sizeof *e);
    e->cap = cap < 1 ? 1 : cap > LINEEDIT_MAX ? LINEEDIT_MAX : cap;
}

void lineedit_clear(struct lineedit *e)
{
    e->len = 0;
    e->text[0] = '\0';
}

static bool printable(int c)
{
    return c >= PRINT_FIRST && c <= PRINT_LAST;
}

int lineedit_set(struct lineedit *e, const char *s)
{
    lineedit_clear(e);
    int rc = 0;
    for (; s && *s; s++) {
        if (!printable((unsigned char)*s) || e->len >= e->cap) {
            rc = -1;
            continue;
        }
        e->text[e->len++] = *s;
    }
    e->text[e->len] = '\0';
    return rc;
}

enum lineedit_result lineedit_key(struct lineedit *e,
                                  const struct keys_event *ev)
{
    if (ev->kind != KEYS_EV_KEY || ev->phase == KEYS_RELEASE)
        return LINEEDIT_IGNORED;
    switch (ev->key) {
    case KEYS_CHAR:
        if ((ev->mods & ~TEXT_MODS) != 0 || !printable(ev->ch))
            return LINEEDIT_IGNORED;
        if (e->len >= e->cap)
            return LINEEDIT_FULL;
        e->text[e->len++] = (char)ev->ch;
        e->text[e->len] = '\0';
        return LINEEDIT_CHANGED;
    case KEYS_BACKSPACE:
        if (e->len == 0)
            return LINEEDIT_IGNORED;
        e->text[--e->len] = '\0';
        return LINEEDIT_CHANGED;
    case KEYS_CTRL:
        if (ev->ch != CLEAR_KEY || e->len == 0)
            return LINEEDIT_IGNORED;
        lineedit_clear(e);
        return LINEEDIT_CHANGED;
    case KEYS_ENTER:
        return LINEEDIT_SUBMIT;
    case KEYS_ESCAPE:
        lineedit_clear(e);
        return LINEEDIT_CANCEL;
    default:
        return LINEEDIT_IGNORED;
    }
}

const char *lineedit_text(const struct lineedit *e)
{
    return e->text;
}

size_t lineedit_len(const struct lineedit *e)
{
    return e->len;
}

size_t lineedit_view(const struct lineedit *e, size_t width)
{
    /* the cursor takes the column after the last character */
    if (width == 0)
        return e->len; /* nothing fits */
    return e->len + 1 <= width ? 0 : e->len + 1 - width;
}

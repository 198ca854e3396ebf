/*
 * frame.c - character-cell frames: allocation, filling, comparing, text.
 *
 * A frame is one flat array of cells so that comparing or copying two frames
 * is a single memcmp/memcpy, and resizing is the only time memory moves.
 */
#include "w3d/frame.h"

#include <stdlib.h>
#include <string.h>

static const struct cell blank = {' ', 0};

static bool size_ok(int w, int h)
{
    return w >= 1 && h >= 1 && w <= FRAME_SIDE_MAX && h <= FRAME_SIDE_MAX;
}

int frame_init(struct frame *f, int w, int h)
{
    memset(f, 0, sizeof *f);
    return frame_resize(f, w, h);
}

int frame_resize(struct frame *f, int w, int h)
{
    if (!size_ok(w, h))
        return -1;
    struct cell *c = realloc(f->cells, (size_t)w * (size_t)h * sizeof *c);
    if (!c)
        return -1;
    f->cells = c;
    f->w = w;
    f->h = h;
    frame_fill(f, blank);
    return 0;
}

void frame_free(struct frame *f)
{
    free(f->cells);
    memset(f, 0, sizeof *f);
}

void frame_fill(struct frame *f, struct cell c)
{
    size_t n = (size_t)f->w * (size_t)f->h;
    for (size_t i = 0; i < n; i++)
        f->cells[i] = c;
}

bool frame_equal(const struct frame *a, const struct frame *b)
{
    return a->w == b->w && a->h == b->h &&
           memcmp(a->cells, b->cells,
                  (size_t)a->w * (size_t)a->h * sizeof *a->cells) == 0;
}

void frame_copy(struct frame *dst, const struct frame *src)
{
    memcpy(dst->cells, src->cells,
           (size_t)src->w * (size_t)src->h * sizeof *src->cells);
}

int frame_text(struct frame *f, int x, int y, const char *s,
               unsigned char attr)
{
    if (y < 0 || y >= f->h)
        return 0;
    int n = 0;
    for (; *s; s++, x++) {
        if (x < 0)
            continue;
        if (x >= f->w)
            break;
        unsigned char ch = (unsigned char)*s;
        struct cell *c = frame_at(f, x, y);
        c->ch = (ch >= 0x20 && ch < 0x7f) ? (char)ch : '?';
        c->attr = attr;
        n++;
    }
    return n;
}

/*
 * vt.c - libvterm as the client's screen in tests (see vt.h).
 *
 * libvterm keeps the screen contents and the cursor, but reports some state
 * only through callbacks: whether the cursor is visible and whether the
 * alternate screen is active arrive as "terminal properties" (settermprop).
 * The screen layer handles those itself (it swaps buffers for ALTSCREEN)
 * and then forwards them to us; the callback must return 1, or libvterm
 * treats the property as refused.
 *
 * Colours in libvterm 0.1.4: a cell's fg is a VTermColor whose type has
 * VTERM_COLOR_DEFAULT_FG set when no SGR colour applies (it then also
 * carries an RGB value, which we ignore), and is VTERM_COLOR_INDEXED with
 * idx 1..7 after SGR 31..37 (bold does not brighten it, as
 * bold_highbright is off by default).  The background works the same way
 * with VTERM_COLOR_DEFAULT_BG.
 */
#include "vt.h"

#include <stdio.h>
#include <stdlib.h>
#include <vterm.h>

struct vt {
    VTerm *term;
    VTermScreen *screen;
    VTermState *state;
    int w, h;
    bool alt, cursor_visible;
};

static int on_settermprop(VTermProp prop, VTermValue *val, void *user)
{
    struct vt *vt = user;
    if (prop == VTERM_PROP_ALTSCREEN)
        vt->alt = val->boolean != 0;
    else if (prop == VTERM_PROP_CURSORVISIBLE)
        vt->cursor_visible = val->boolean != 0;
    return 1;
}

static const VTermScreenCallbacks callbacks = {
    .settermprop = on_settermprop,
};

static bool size_ok(int w, int h)
{
    return w >= 1 && h >= 1 && w <= FRAME_SIDE_MAX && h <= FRAME_SIDE_MAX;
}

struct vt *vt_new(int w, int h)
{
    if (!size_ok(w, h))
        return NULL;
    struct vt *vt = calloc(1, sizeof *vt);
    if (!vt)
        return NULL;
    vt->term = vterm_new(h, w);
    if (!vt->term) {
        free(vt);
        return NULL;
    }
    vt->w = w;
    vt->h = h;
    vt->cursor_visible = true;
    vterm_set_utf8(vt->term, 1);
    vt->screen = vterm_obtain_screen(vt->term);
    vt->state = vterm_obtain_state(vt->term);
    vterm_screen_set_callbacks(vt->screen, &callbacks, vt);
    vterm_screen_reset(vt->screen, 1);
    vterm_screen_enable_altscreen(vt->screen, 1);
    return vt;
}

void vt_free(struct vt *vt)
{
    if (!vt)
        return;
    vterm_free(vt->term);
    free(vt);
}

void vt_feed(struct vt *vt, const void *bytes, size_t n)
{
    if (n)
        vterm_input_write(vt->term, bytes, n);
}

int vt_width(const struct vt *vt)
{
    return vt->w;
}

int vt_height(const struct vt *vt)
{
    return vt->h;
}

int vt_resize(struct vt *vt, int w, int h)
{
    if (!size_ok(w, h))
        return -1;
    vterm_set_size(vt->term, h, w);
    vt->w = w;
    vt->h = h;
    return 0;
}

/* libvterm colour to our fg index 0..7, or -1 if a frame cannot hold it. */
static int fg_index(const VTermColor *c)
{
    if (VTERM_COLOR_IS_DEFAULT_FG(c))
        return 0;
    if (VTERM_COLOR_IS_INDEXED(c) && c->indexed.idx >= 1 &&
        c->indexed.idx <= 7)
        return c->indexed.idx;
    return -1;
}

static unsigned attrs_of(bool bold, int underline, bool reverse,
                         const VTermColor *fg, const VTermColor *bg,
                         bool alien_style)
{
    unsigned a = 0;
    if (bold)
        a |= ATTR_BOLD;
    if (underline)
        a |= ATTR_UNDERLINE;
    if (reverse)
        a |= ATTR_REVERSE;
    int i = fg_index(fg);
    if (i < 0 || !VTERM_COLOR_IS_DEFAULT_BG(bg))
        a |= VT_ATTR_ALIEN_COLOUR;
    else
        a |= ATTR_FG(i);
    if (alien_style)
        a |= VT_ATTR_ALIEN_STYLE;
    return a;
}

struct cell vt_cell(const struct vt *vt, int x, int y)
{
    struct cell out = {' ', 0};
    if (x < 0 || y < 0 || x >= vt->w || y >= vt->h)
        return out;
    VTermScreenCell c;
    VTermPos pos = {.row = y, .col = x};
    if (!vterm_screen_get_cell(vt->screen, pos, &c))
        return out;
    uint32_t ch = c.chars[0];
    if (ch == 0)
        out.ch = ' ';
    else if (ch >= 0x20 && ch < 0x7f && c.chars[1] == 0)
        out.ch = (char)ch;
    else
        out.ch = '?';
    out.attr = (unsigned char)attrs_of(
        c.attrs.bold, c.attrs.underline, c.attrs.reverse, &c.fg, &c.bg,
        c.attrs.italic || c.attrs.blink || c.attrs.strike || c.attrs.font ||
            c.attrs.dwl || c.attrs.dhl);
    return out;
}

int vt_to_frame(const struct vt *vt, struct frame *f)
{
    if (f->w != vt->w || f->h != vt->h)
        return -1;
    for (int y = 0; y < vt->h; y++)
        for (int x = 0; x < vt->w; x++)
            *frame_at(f, x, y) = vt_cell(vt, x, y);
    return 0;
}

bool vt_equals(const struct vt *vt, const struct frame *f, char *msg,
               size_t msglen)
{
    if (f->w != vt->w || f->h != vt->h) {
        if (msg && msglen)
            snprintf(msg, msglen, "size: screen %dx%d, frame %dx%d", vt->w,
                     vt->h, f->w, f->h);
        return false;
    }
    for (int y = 0; y < vt->h; y++) {
        for (int x = 0; x < vt->w; x++) {
            struct cell s = vt_cell(vt, x, y);
            const struct cell *e = &f->cells[(size_t)y * (size_t)f->w + (size_t)x];
            if (s.ch == e->ch && s.attr == e->attr)
                continue;
            if (msg && msglen)
                snprintf(msg, msglen,
                         "cell (x=%d, y=%d): screen '%c' attr 0x%02x, "
                         "frame '%c' attr 0x%02x",
                         x, y, s.ch, s.attr, e->ch, e->attr);
            return false;
        }
    }
    return true;
}

size_t vt_row_text(const struct vt *vt, int y, char *s, size_t n)
{
    if (n == 0)
        return 0;
    size_t k = 0;
    if (y >= 0 && y < vt->h)
        for (int x = 0; x < vt->w && k + 1 < n; x++)
            s[k++] = vt_cell(vt, x, y).ch;
    s[k] = '\0';
    return k;
}

bool vt_altscreen(const struct vt *vt)
{
    return vt->alt;
}

bool vt_cursor_visible(const struct vt *vt)
{
    return vt->cursor_visible;
}

void vt_cursor(const struct vt *vt, int *x, int *y)
{
    VTermPos pos;
    vterm_state_get_cursorpos(vt->state, &pos);
    *x = pos.col;
    *y = pos.row;
}

unsigned vt_pen_attr(const struct vt *vt)
{
    VTermValue bold, ul, rev, it, bl, st, font, fg, bg;
    VTermState *s = vt->state;
    vterm_state_get_penattr(s, VTERM_ATTR_BOLD, &bold);
    vterm_state_get_penattr(s, VTERM_ATTR_UNDERLINE, &ul);
    vterm_state_get_penattr(s, VTERM_ATTR_REVERSE, &rev);
    vterm_state_get_penattr(s, VTERM_ATTR_ITALIC, &it);
    vterm_state_get_penattr(s, VTERM_ATTR_BLINK, &bl);
    vterm_state_get_penattr(s, VTERM_ATTR_STRIKE, &st);
    vterm_state_get_penattr(s, VTERM_ATTR_FONT, &font);
    vterm_state_get_penattr(s, VTERM_ATTR_FOREGROUND, &fg);
    vterm_state_get_penattr(s, VTERM_ATTR_BACKGROUND, &bg);
    return attrs_of(bold.boolean, ul.number, rev.boolean, &fg.color,
                    &bg.color, it.boolean || bl.boolean || st.boolean ||
                                   font.number);
}

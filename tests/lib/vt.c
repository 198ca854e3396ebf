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
 * carries an RGB value, which we ignore), is VTERM_COLOR_INDEXED with idx
 * 0..7 after SGR 30..37, 8..15 after SGR 90..97 and n after 38;5;n (bold
 * does not brighten it, as bold_highbright is off by default), and
 * VTERM_COLOR_RGB after 38;2;r;g;b.  The background works the same way
 * with VTERM_COLOR_DEFAULT_BG.  So every colour a frame can hold reads
 * back as exactly that COLOR_* value.
 */
#include "vt.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <vterm.h>

struct vt {
    VTerm *term;
    VTermScreen *screen;
    VTermState *state;
    int w, h;
    bool alt, cursor_visible;
    unsigned char pend[4]; /* the start of a UTF-8 character whose end has
                            * not been fed yet */
    size_t npend;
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

/* libvterm 0.1.4 decodes a run of text into an array on its stack as long
 * as the run, so a megabyte of UTF-8 in one write overflows the stack; and
 * it does not join a UTF-8 character cut between two writes (a terminal
 * must: the network cuts anywhere).  So vt_feed() writes in pieces cut
 * before a byte that starts a character, and keeps an unfinished character
 * at the end for the next call. */
enum { VT_FEED_CHUNK = 4096 };

/* Bytes a UTF-8 character starting with lead byte b has (1 for anything
 * that is not a lead byte). */
static size_t utf8_len(unsigned char b)
{
    return b >= 0xf0 && b < 0xf8 ? 4 : b >= 0xe0 ? 3 : b >= 0xc0 ? 2 : 1;
}

static void feed_whole(struct vt *vt, const unsigned char *p, size_t n)
{
    while (n > 0) {
        size_t k = n < VT_FEED_CHUNK ? n : VT_FEED_CHUNK;
        while (k < n && k > 1 && (p[k] & 0xc0) == 0x80)
            k--;
        vterm_input_write(vt->term, (const char *)p, k);
        p += k;
        n -= k;
    }
}

void vt_feed(struct vt *vt, const void *bytes, size_t n)
{
    const unsigned char *p = bytes;
    /* finish the character left over from last time */
    while (vt->npend > 0 && n > 0) {
        vt->pend[vt->npend++] = *p++;
        n--;
        if (vt->npend == utf8_len(vt->pend[0]) || (*(p - 1) & 0xc0) != 0x80) {
            feed_whole(vt, vt->pend, vt->npend);
            vt->npend = 0;
        }
    }
    if (vt->npend > 0)
        return; /* all of it went into the unfinished character */
    /* keep an unfinished character at the end */
    size_t keep = 0;
    for (size_t back = 1; back <= 3 && back <= n; back++) {
        unsigned char b = p[n - back];
        if ((b & 0xc0) != 0x80) {
            if (b >= 0xc0 && utf8_len(b) > back)
                keep = back;
            break;
        }
    }
    feed_whole(vt, p, n - keep);
    memcpy(vt->pend, p + n - keep, keep);
    vt->npend = keep;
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

/* A libvterm colour as a COLOR_* value. */
static uint32_t colour_of(const VTermColor *c, bool bg)
{
    if (bg ? VTERM_COLOR_IS_DEFAULT_BG(c) : VTERM_COLOR_IS_DEFAULT_FG(c))
        return COLOR_DEFAULT;
    if (VTERM_COLOR_IS_INDEXED(c))
        return COLOR_INDEX(c->indexed.idx);
    return COLOR_RGB(c->rgb.red, c->rgb.green, c->rgb.blue);
}

static unsigned attrs_of(bool bold, int underline, bool reverse,
                         bool alien_style)
{
    unsigned a = 0;
    if (bold)
        a |= ATTR_BOLD;
    if (underline)
        a |= ATTR_UNDERLINE;
    if (reverse)
        a |= ATTR_REVERSE;
    if (alien_style)
        a |= VT_ATTR_ALIEN_STYLE;
    return a;
}

/* A cell whose attribute byte may hold the VT_ATTR_* bits (cell_make()
 * would mask them off). */
static struct cell raw_cell(uint32_t ch, unsigned attr, uint32_t fg,
                            uint32_t bg)
{
    struct cell c = {ch | (uint32_t)attr << CELL_ATTR_SHIFT, fg, bg};
    return c;
}

struct cell vt_cell(const struct vt *vt, int x, int y)
{
    struct cell out = raw_cell(' ', 0, COLOR_DEFAULT, COLOR_DEFAULT);
    if (x < 0 || y < 0 || x >= vt->w || y >= vt->h)
        return out;
    VTermScreenCell c;
    VTermPos pos = {.row = y, .col = x};
    if (!vterm_screen_get_cell(vt->screen, pos, &c))
        return out;
    uint32_t ch = c.chars[0];
    if (ch == 0)
        ch = ' ';
    else if (ch < 0x20 || (ch >= 0x7f && ch < 0xa0) || ch > 0xffff ||
             c.chars[1] != 0 || c.width != 1)
        ch = '?';
    return raw_cell(ch,
                    attrs_of(c.attrs.bold, c.attrs.underline, c.attrs.reverse,
                             c.attrs.italic || c.attrs.blink ||
                                 c.attrs.strike || c.attrs.font ||
                                 c.attrs.dwl || c.attrs.dhl),
                    colour_of(&c.fg, false), colour_of(&c.bg, true));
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

bool vt_cell_shows(const struct cell *screen, const struct cell *want)
{
    if (cell_equal(screen, want))
        return true;
    /* A space without underline or reverse shows only its background. */
    unsigned quiet = ATTR_BOLD;
    return cell_ch(screen) == ' ' && cell_ch(want) == ' ' &&
           screen->bg == want->bg &&
           ((screen->ch >> CELL_ATTR_SHIFT) & ~quiet) == 0 &&
           (cell_attr(want) & ~quiet) == 0;
}

/* A colour for messages. */
static void colour_text(uint32_t c, char *s, size_t n)
{
    if (color_kind(c) == COLOR_KIND_INDEX)
        snprintf(s, n, "%d", color_index(c));
    else if (color_kind(c) == COLOR_KIND_RGB)
        snprintf(s, n, "#%06x", c & 0xffffffu);
    else
        snprintf(s, n, "default");
}

void vt_describe(const struct cell *c, char *s, size_t n)
{
    char fg[16], bg[16];
    colour_text(c->fg, fg, sizeof fg);
    colour_text(c->bg, bg, sizeof bg);
    snprintf(s, n, "U+%04X attr 0x%02x fg %s bg %s", cell_ch(c),
             c->ch >> CELL_ATTR_SHIFT, fg, bg);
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
            if (vt_cell_shows(&s, e))
                continue;
            if (msg && msglen) {
                char a[80], b[80];
                vt_describe(&s, a, sizeof a);
                vt_describe(e, b, sizeof b);
                snprintf(msg, msglen, "cell (x=%d, y=%d): screen %s, frame %s",
                         x, y, a, b);
            }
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
        for (int x = 0; x < vt->w && k + 1 < n; x++) {
            struct cell c = vt_cell(vt, x, y);
            uint32_t ch = cell_ch(&c);
            s[k++] = ch < 0x80 ? (char)ch : '?';
        }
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
    unsigned a = attrs_of(bold.boolean, ul.number, rev.boolean,
                          it.boolean || bl.boolean || st.boolean ||
                              font.number);
    if (colour_of(&fg.color, false) != COLOR_DEFAULT ||
        colour_of(&bg.color, true) != COLOR_DEFAULT)
        a |= VT_ATTR_ALIEN_COLOUR;
    return a;
}

struct cell vt_pen(const struct vt *vt)
{
    VTermValue fg, bg;
    vterm_state_get_penattr(vt->state, VTERM_ATTR_FOREGROUND, &fg);
    vterm_state_get_penattr(vt->state, VTERM_ATTR_BACKGROUND, &bg);
    return raw_cell(' ', vt_pen_attr(vt) & ~(unsigned)VT_ATTR_ALIEN_COLOUR,
                    colour_of(&fg.color, false), colour_of(&bg.color, true));
}

/*
 * test_encode.c - the frame encoder, checked against a real terminal
 * emulator (libvterm through tests/lib/vt.h).
 *
 * The core check is the round trip: a vterm that shows frame `prev`, fed
 * encode_diff(prev, next), must show exactly `next`, characters and
 * attributes, over long chains of frames so that the encoder's idea of the
 * terminal (cursor, SGR) is exercised too; where the encoder claims to know
 * the cursor and the pen, they must match the emulator's.  Around it:
 * zero bytes for an unchanged frame, the synchronized-output wrapper,
 * encode_max_bytes() as a true bound, all-or-nothing on a full buffer, byte
 * costs, and the session sequences (enter, leave, clear).  And the
 * encoder's change scan against its previous version (tests/lib/encode_ref.h):
 * the same bytes for thousands of random and scripted frame pairs.
 *
 * Random frames come from a seeded xorshift generator, so every run tests
 * the same frames and a failure names its seed.
 */
#include <criterion/criterion.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "encode.h"
#include "../lib/encode_ref.h"
#include "../lib/vt.h" /* the Makefile has no -Itests/lib */
#include "../lib/rng.h"
#include "w3d/frame.h"

static const double PI = 3.14159265358979323846;

/* --- helpers -------------------------------------------------------------- */

struct rng {
    uint64_t s;
};

static uint64_t rnd(struct rng *r)
{
    return rng_xorshift64(&r->s);
}

static int rnd_below(struct rng *r, int n)
{
    return (int)(rnd(r) % (uint64_t)n);
}

static bool rnd_chance(struct rng *r, double p)
{
    return (double)(rnd(r) >> 11) / 9007199254740992.0 < p;
}

/* What a test client can show: the seed's terminal (8 colours, ASCII)
 * unless a test says otherwise. */
static const struct encode_caps SEED_CAPS = {COLOR_DEPTH_8, false, false,
                                             false};
static const struct encode_caps CAPS[] = {
    {COLOR_DEPTH_8, false, false, false},   {COLOR_DEPTH_16, false, false, false},
    {COLOR_DEPTH_256, true, false, false},  {COLOR_DEPTH_RGB, true, false, false},
    {COLOR_DEPTH_RGB, false, false, false}, {COLOR_DEPTH_16, true, false, false},
};
enum { NCAPS = sizeof CAPS / sizeof CAPS[0], NCONTROLS = 4 };

/* CAPS[k] with the optional controls of combination f (0..NCONTROLS-1):
 * bit 0 REP, bit 1 ICH/DCH. */
static struct encode_caps caps_with(int k, int f)
{
    struct encode_caps c = CAPS[k];
    c.rep = f & 1;
    c.ich_dch = f & 2;
    return c;
}

/* The caps random frames are drawn for (tests set it before drawing). */
static struct encode_caps g_caps = {COLOR_DEPTH_8, false, false, false};

static unsigned rnd_attr(struct rng *r)
{
    return (unsigned)(rnd(r) & ATTR_MASK);
}

/* A colour a terminal of depth d shows as it is (fg: the seed's terminal
 * has SGR 31..37 foregrounds and nothing else). */
static uint32_t rnd_colour(struct rng *r, enum color_depth d, bool bg)
{
    if (rnd_chance(r, 0.3))
        return COLOR_DEFAULT;
    switch (d) {
    case COLOR_DEPTH_8:
        return bg ? COLOR_DEFAULT : COLOR_INDEX(1 + rnd_below(r, 7));
    case COLOR_DEPTH_16:
        return COLOR_INDEX(rnd_below(r, 16));
    case COLOR_DEPTH_256:
        return COLOR_INDEX(rnd_below(r, 256));
    default:
        return rnd_chance(r, 0.2) ? COLOR_INDEX(rnd_below(r, 256))
                                  : COLOR_RGB(rnd(r), rnd(r), rnd(r));
    }
}

/* Glyphs beyond ASCII the renderer and HUD use. */
static const uint32_t wide_glyphs[] = {GLYPH_UPPER_HALF, GLYPH_LOWER_HALF,
                                       GLYPH_FULL, 0x2500, 0x2502, 0x250c,
                                       0x2192, 0x25b2, 0xb7, 0xe9};

static uint32_t rnd_glyph(struct rng *r, bool utf8)
{
    if (utf8 && rnd_chance(r, 0.3))
        return wide_glyphs[rnd_below(r, sizeof wide_glyphs /
                                            sizeof wide_glyphs[0])];
    return (uint32_t)(0x20 + rnd_below(r, 0x7f - 0x20));
}

static struct cell rnd_cell(struct rng *r)
{
    return cell_make(rnd_glyph(r, g_caps.utf8), rnd_attr(r),
                     rnd_colour(r, g_caps.depth, false),
                     rnd_colour(r, g_caps.depth, true));
}

/* cell c with its glyph, attributes or colours replaced. */
static struct cell with_glyph(struct cell c, uint32_t g)
{
    return cell_make(g, cell_attr(&c), c.fg, c.bg);
}

static struct cell with_attr(struct cell c, unsigned a)
{
    return cell_make(cell_ch(&c), a, c.fg, c.bg);
}

static void new_frame(struct frame *f, int w, int h)
{
    cr_assert_eq(frame_init(f, w, h), 0, "frame_init %dx%d", w, h);
}

/* Every cell random. */
static void fill_random(struct frame *f, struct rng *r)
{
    for (int y = 0; y < f->h; y++)
        for (int x = 0; x < f->w; x++)
            *frame_at(f, x, y) = rnd_cell(r);
}

/* Each cell replaced with probability p; a replaced cell may keep its
 * glyph and change only its pen, or the reverse. */
static void mutate(struct frame *f, struct rng *r, double p)
{
    for (int y = 0; y < f->h; y++)
        for (int x = 0; x < f->w; x++) {
            if (!rnd_chance(r, p))
                continue;
            struct cell *c = frame_at(f, x, y);
            struct cell n = rnd_cell(r);
            switch (rnd_below(r, 4)) {
            case 0: *c = n; break;
            case 1: *c = with_attr(*c, cell_attr(&n)); break;
            case 2: c->fg = n.fg; c->bg = n.bg; break;
            default: *c = with_glyph(*c, cell_ch(&n)); break;
            }
        }
}

/* Rows y0..y1-1 of f moved sideways by s cells (f[x] = old f[x + s]) from
 * column x0 on, as a turn moves a view; the cells that come in are random
 * or, with `runs`, stretches of one cell. */
static void shift_rows(struct frame *f, struct rng *r, int y0, int y1,
                       int x0, int s)
{
    int w = f->w;
    for (int y = y0; y < y1; y++) {
        struct cell *row = frame_at(f, 0, y);
        if (s > 0)
            memmove(row + x0, row + x0 + s,
                    (size_t)(w - x0 - s) * sizeof *row);
        else
            memmove(row + x0 - s, row + x0,
                    (size_t)(w - x0 + s) * sizeof *row);
        int a = s > 0 ? w - s : x0, b = s > 0 ? w : x0 - s;
        struct cell fill = rnd_cell(r);
        for (int x = a; x < b; x++)
            row[x] = rnd_chance(r, 0.5) ? fill : rnd_cell(r);
    }
}

/* Stretches of equal cells (what REP is for), now and then with one
 * unchanged or different cell inside. */
static void make_runs(struct frame *f, struct rng *r)
{
    for (int k = 0; k < 1 + f->h; k++) {
        int y = rnd_below(r, f->h), x = rnd_below(r, f->w);
        int n = 1 + rnd_below(r, f->w - x);
        struct cell c = rnd_cell(r);
        for (int i = x; i < x + n; i++)
            if (!rnd_chance(r, 0.05))
                *frame_at(f, i, y) = c;
    }
}

/* A client: the emulator, what the encoder knows of it, what it shows. */
struct client {
    struct encode_caps caps;
    struct vt *vt;
    struct term t;
    struct frame shown; /* what the screen shows */
    unsigned char *mem;
    struct buf out;
    size_t max;         /* encode_max_bytes */
    size_t frames, bytes, worst;
};

static void feed(struct client *c)
{
    vt_feed(c->vt, c->out.data, c->out.len);
}

/* Where the encoder says it knows the terminal, the emulator must agree. */
static void check_term(struct client *c)
{
    if (c->t.row != TERM_UNKNOWN) {
        int x, y;
        vt_cursor(c->vt, &x, &y);
        cr_assert(x == c->t.col && y == c->t.row,
                  "cursor: encoder (%d,%d), terminal (%d,%d)", c->t.col,
                  c->t.row, x, y);
    }
    if (c->t.attr != TERM_UNKNOWN) {
        struct cell pen = vt_pen(c->vt);
        struct cell want = cell_make(' ', (unsigned)c->t.attr, c->t.fg,
                                     c->t.bg);
        char a[80], b[80];
        vt_describe(&pen, a, sizeof a);
        vt_describe(&want, b, sizeof b);
        cr_assert(cell_equal(&pen, &want), "pen: terminal %s, encoder %s", a,
                  b);
    }
}

static void expect_screen(struct client *c, const struct frame *f,
                          const char *what)
{
    char msg[200];
    cr_assert(vt_equals(c->vt, f, msg, sizeof msg), "%s: %s", what, msg);
}

/* A client showing caps whose screen shows `first`: enter + full redraw. */
static void client_start_caps(struct client *c, const struct frame *first,
                              struct encode_caps caps)
{
    memset(c, 0, sizeof *c);
    c->caps = caps;
    c->vt = vt_new(first->w, first->h);
    cr_assert_not_null(c->vt);
    c->max = encode_max_bytes(first->w, first->h);
    c->mem = malloc(c->max);
    cr_assert_not_null(c->mem);
    c->out = buf_over(c->mem, c->max);
    new_frame(&c->shown, first->w, first->h);
    encode_term_init(&c->t, caps);
    cr_assert_eq(encode_enter(&c->t, &c->out), 0);
    cr_assert_eq(encode_full(&c->t, first, false, &c->out), 0);
    cr_assert_leq(c->out.len, c->max);
    feed(c);
    frame_copy(&c->shown, first);
    expect_screen(c, first, "after enter + full");
    check_term(c);
}

/* ... a client of the caps random frames are drawn for. */
static void client_start(struct client *c, const struct frame *first)
{
    client_start_caps(c, first, g_caps);
}

static void client_free(struct client *c)
{
    vt_free(c->vt);
    frame_free(&c->shown);
    free(c->mem);
}

static bool has_prefix(const struct buf *b, const char *s)
{
    size_t n = strlen(s);
    return b->len >= n && memcmp(b->data, s, n) == 0;
}

static bool has_suffix(const struct buf *b, const char *s)
{
    size_t n = strlen(s);
    return b->len >= n && memcmp(b->data + b->len - n, s, n) == 0;
}

static size_t count_of(const struct buf *b, const char *s)
{
    size_t n = strlen(s), k = 0;
    for (size_t i = 0; i + n <= b->len; i++)
        if (memcmp(b->data + i, s, n) == 0)
            k++;
    return k;
}

/* Every byte is one the client may get: printable ASCII, ESC and the
 * three controls of moves, and for a UTF-8 client whole UTF-8 sequences of
 * two or three bytes (never 0xff, never C1, never an ASCII client a byte
 * above 0x7e). */
static void check_bytes(const struct buf *b, const struct encode_caps *caps)
{
    for (size_t i = 0; i < b->len; i++) {
        unsigned char x = b->data[i];
        if (x >= 0x20 && x < 0x7f)
            continue;
        if (x == 0x1b || x == '\r' || x == '\n' || x == '\b')
            continue;
        cr_assert(caps->utf8, "byte 0x%02x at %zu to an ASCII client", x, i);
        int more = x >= 0xc2 && x <= 0xdf ? 1 : x >= 0xe0 && x <= 0xef ? 2 : -1;
        cr_assert_geq(more, 1, "byte 0x%02x at %zu is no UTF-8 lead", x, i);
        uint32_t cp = x & (more == 1 ? 0x1f : 0x0f);
        for (int k = 0; k < more; k++) {
            cr_assert_lt(i + 1, b->len, "UTF-8 cut at the end");
            unsigned char y = b->data[++i];
            cr_assert_eq(y & 0xc0, 0x80, "bad continuation 0x%02x", y);
            cp = cp << 6 | (y & 0x3f);
        }
        cr_assert(cp >= 0xa0 && (cp < 0xd800 || cp > 0xdfff),
                  "U+%04X sent", cp);
    }
    /* REP, ICH and DCH only to a client that has them */
    for (size_t i = 0; i + 1 < b->len; i++) {
        if (b->data[i] != 0x1b || b->data[i + 1] != '[')
            continue;
        size_t j = i + 2;
        while (j < b->len && b->data[j] >= 0x30 && b->data[j] <= 0x3f)
            j++;
        cr_assert_lt(j, b->len, "CSI cut at the end");
        unsigned char f = b->data[j];
        if (f == 'b')
            cr_assert(caps->rep, "REP at %zu to a client without it", i);
        if (f == '@' || f == 'P')
            cr_assert(caps->ich_dch, "ICH/DCH at %zu to a client without "
                                     "it", i);
    }
}

#define SYNC_ON "\x1b[?2026h"
#define SYNC_OFF "\x1b[?2026l"
#define WRAP_BYTES 16

/* Send `next`: encode_diff, the checks every diff must pass, feed. */
static size_t client_step(struct client *c, const struct frame *next)
{
    c->out.len = 0;
    struct term before = c->t;
    cr_assert_eq(encode_diff(&c->t, &c->shown, next, &c->out), 0);
    cr_assert_leq(c->out.len, c->max - ENCODE_SESSION_MAX,
                  "%zu bytes over the bound %zu", c->out.len, c->max);
    if (frame_equal(&c->shown, next)) {
        cr_assert_eq(c->out.len, 0, "unchanged frame sent %zu bytes",
                     c->out.len);
        cr_assert(memcmp(&before, &c->t, sizeof before) == 0,
                  "unchanged frame changed the term state");
    } else {
        cr_assert(has_prefix(&c->out, SYNC_ON) && has_suffix(&c->out, SYNC_OFF),
                  "frame not wrapped in synchronized output");
        cr_assert_eq(count_of(&c->out, SYNC_ON), 1);
        cr_assert_eq(count_of(&c->out, SYNC_OFF), 1);
        cr_assert_gt(c->out.len, WRAP_BYTES);
    }
    check_bytes(&c->out, &c->caps);
    feed(c);
    expect_screen(c, next, "after diff");
    check_term(c);
    frame_copy(&c->shown, next);
    c->frames++;
    c->bytes += c->out.len;
    if (c->out.len > c->worst)
        c->worst = c->out.len;
    return c->out.len;
}

/* --- session sequences ------------------------------------------------------ */

Test(encode, enter_sets_up_the_screen)
{
    struct vt *vt = vt_new(30, 5);
    cr_assert_not_null(vt);
    const char junk[] = "\x1b[1;4;31mjunk on the main screen\x1b[3;7H";
    vt_feed(vt, junk, sizeof junk - 1);
    cr_assert(!vt_altscreen(vt));
    cr_assert(vt_cursor_visible(vt));

    unsigned char mem[ENCODE_SESSION_MAX];
    struct buf out = buf_over(mem, sizeof mem);
    struct term t;
    encode_term_init(&t, SEED_CAPS);
    cr_assert_eq(encode_enter(&t, &out), 0);
    vt_feed(vt, out.data, out.len);

    cr_assert(vt_altscreen(vt), "alternate screen not entered");
    cr_assert(!vt_cursor_visible(vt), "cursor still visible");
    cr_assert_eq(vt_pen_attr(vt), 0, "attributes not reset");
    int x, y;
    vt_cursor(vt, &x, &y);
    cr_assert(x == 0 && y == 0, "cursor at (%d,%d)", x, y);
    cr_assert(t.row == 0 && t.col == 0 && t.attr == 0);
    struct frame blank;
    new_frame(&blank, 30, 5);
    char msg[200];
    cr_assert(vt_equals(vt, &blank, msg, sizeof msg), "not blank: %s", msg);
    frame_free(&blank);
    vt_free(vt);
}

Test(encode, leave_restores_the_terminal)
{
    struct vt *vt = vt_new(20, 4);
    const char main_text[] = "main";
    vt_feed(vt, main_text, sizeof main_text - 1);

    struct frame f;
    new_frame(&f, 20, 4);
    /* Ends on the bottom right cell: the pen is left non-default. */
    frame_text(&f, 13, 3, "in game", ATTR_BOLD | ATTR_REVERSE, COLOR_INDEX(2),
               COLOR_RGB(1, 2, 3));
    unsigned char mem[4096];
    struct buf out = buf_over(mem, sizeof mem);
    struct term t;
    encode_term_init(&t, CAPS[3]);
    cr_assert_eq(encode_enter(&t, &out), 0);
    cr_assert_eq(encode_full(&t, &f, false, &out), 0);
    vt_feed(vt, out.data, out.len);
    cr_assert(vt_altscreen(vt));
    cr_assert_neq(vt_pen_attr(vt), 0);

    out.len = 0;
    cr_assert_eq(encode_leave(&t, &out), 0);
    cr_assert_leq(out.len, ENCODE_SESSION_MAX);
    vt_feed(vt, out.data, out.len);
    cr_assert(!vt_altscreen(vt), "still on the alternate screen");
    cr_assert(vt_cursor_visible(vt), "cursor still hidden");
    cr_assert_eq(vt_pen_attr(vt), 0, "attributes not reset");
    char row[32];
    vt_row_text(vt, 0, row, sizeof row);
    cr_assert_str_eq(row, "main                ", "main screen lost");
    cr_assert(t.row == TERM_UNKNOWN && t.col == TERM_UNKNOWN && t.attr == 0);
    frame_free(&f);
    vt_free(vt);
}

Test(encode, clear_then_diff_against_blank)
{
    struct rng r = {11};
    struct frame f, blank;
    new_frame(&f, 50, 12);
    new_frame(&blank, 50, 12);
    fill_random(&f, &r);
    struct client c;
    client_start(&c, &f);
    const char garbage[] = "\x1b[5;5H\x1b[1;35mgarbage\x1b[?25h";
    vt_feed(c.vt, garbage, sizeof garbage - 1);

    c.out.len = 0;
    cr_assert_eq(encode_clear(&c.t, &c.out), 0);
    feed(&c);
    expect_screen(&c, &blank, "after clear");
    cr_assert(!vt_cursor_visible(c.vt));
    cr_assert(vt_altscreen(c.vt));
    check_term(&c);
    frame_copy(&c.shown, &blank);
    client_step(&c, &f);
    client_free(&c);
    frame_free(&f);
    frame_free(&blank);
}

/* --- basic properties ------------------------------------------------------- */

Test(encode, unchanged_frame_is_zero_bytes)
{
    struct rng r = {3};
    struct frame a, b;
    new_frame(&a, 80, 24);
    new_frame(&b, 80, 24);
    fill_random(&a, &r);
    frame_copy(&b, &a);
    unsigned char mem[16];
    struct buf out = buf_over(mem, sizeof mem);
    struct term t = {.row = 5, .col = 7, .attr = ATTR_BOLD, .caps = SEED_CAPS},
                t0 = t;
    cr_assert_eq(encode_diff(&t, &a, &b, &out), 0);
    cr_assert_eq(out.len, 0);
    cr_assert(memcmp(&t, &t0, sizeof t) == 0);
    /* Even with no room at all. */
    struct buf none = buf_over(mem, 0);
    cr_assert_eq(encode_diff(&t, &a, &b, &none), 0);
    frame_free(&a);
    frame_free(&b);
}

Test(encode, size_mismatch_is_refused)
{
    struct frame a, b;
    new_frame(&a, 10, 5);
    new_frame(&b, 11, 5);
    unsigned char mem[4096];
    struct buf out = buf_over(mem, sizeof mem);
    out.len = 3;
    struct term t = {.row = 1, .col = 1, .attr = 0, .caps = SEED_CAPS}, t0 = t;
    cr_assert_eq(encode_diff(&t, &a, &b, &out), -2);
    cr_assert_eq(out.len, 3);
    cr_assert(memcmp(&t, &t0, sizeof t) == 0);
    frame_free(&a);
    frame_free(&b);
}

Test(encode, max_bytes_rejects_bad_sizes)
{
    cr_assert_eq(encode_max_bytes(0, 5), 0);
    cr_assert_eq(encode_max_bytes(5, 0), 0);
    cr_assert_eq(encode_max_bytes(FRAME_SIDE_MAX + 1, 5), 0);
    cr_assert_gt(encode_max_bytes(1, 1), 0);
    cr_assert_gt(encode_max_bytes(FRAME_SIDE_MAX, FRAME_SIDE_MAX),
                 encode_max_bytes(FRAME_SIDE_MAX - 1, FRAME_SIDE_MAX));
}

/* One changed cell anywhere: payload (without the 16-byte wrapper) is a
 * CUP or cheaper, the character, and an SGR only if the attribute differs
 * from the pen's. */
Test(encode, one_cell_costs_a_dozen_bytes)
{
    struct rng r = {5};
    struct frame prev, next;
    new_frame(&prev, 120, 40);
    new_frame(&next, 120, 40);
    struct client c;
    client_start(&c, &prev);
    for (int i = 0; i < 3000; i++) {
        int x = rnd_below(&r, 120), y = rnd_below(&r, 40);
        if (i < 4) { /* the corners */
            x = (i & 1) ? 119 : 0;
            y = (i & 2) ? 39 : 0;
        }
        struct cell *cell = frame_at(&next, x, y);
        bool same_attr = rnd_chance(&r, 0.5);
        if (same_attr && c.t.attr >= 0) {
            *cell = cell_make(cell_ch(cell) == 'a' ? 'b' : 'a',
                              (unsigned)c.t.attr, c.t.fg, c.t.bg);
        } else {
            struct cell n;
            do
                n = rnd_cell(&r);
            while (cell_equal(&n, cell) || cell_ch(&n) == ' ');
            *cell = n;
            same_attr = c.t.attr == (int)cell_attr(cell) && c.t.fg == cell->fg &&
                        c.t.bg == cell->bg;
        }
        size_t n = client_step(&c, &next) - WRAP_BYTES;
        /* ESC[40;120H is 9 bytes; the longest SGR 13. */
        if (same_attr)
            cr_assert_leq(n, 10, "cell (%d,%d): %zu bytes", x, y, n);
        else
            cr_assert_leq(n, 10 + 13, "cell (%d,%d): %zu bytes", x, y, n);
    }
    /* The typical case: a plain cell next to the cursor. */
    cr_assert_leq(c.bytes / c.frames, WRAP_BYTES + 12);
    client_free(&c);
    frame_free(&prev);
    frame_free(&next);
}

/* Bytes as text, ESC as "\e", CR as "\r", LF as "\n". */
static void visible(char *s, size_t n, const unsigned char *b, size_t len)
{
    size_t k = 0;
    for (size_t i = 0; i < len && k + 3 < n; i++) {
        const char *e = b[i] == 0x1b ? "\\e" : b[i] == '\r' ? "\\r" : b[i] == '\n' ? "\\n" : NULL;
        if (e) {
            s[k++] = e[0];
            s[k++] = e[1];
        } else {
            s[k++] = (char)b[i];
        }
    }
    s[k] = '\0';
}

/* The cost model's choices, byte for byte, on a 10 x 3 screen. */
Test(encode, exact_bytes_of_the_cheapest_moves)
{
    static const struct {
        int x, y;
        char ch;
        unsigned attr;
        int fg;           /* COLOR_INDEX(fg), 0 for the default */
        const char *want; /* between the synchronized-output brackets */
    } step[] = {
        /* x, y, ch, attr, bytes: why */
        {0, 0, 'a', 0, 0, "a"},                 /* cursor already there */
        {5, 0, 'b', 0, 0, "\x1b[4Cb"},          /* CUF 4 beats 4 re-printed */
        {8, 0, 'c', 0, 0, "  c"},               /* 2 re-printed beat ESC[2C */
        {2, 1, 'd', 0, 0, "\r\n  d"},           /* CR LF, re-print 2 */
        {3, 1, 'e', ATTR_BOLD, 0, "\x1b[1me"},  /* incremental SGR */
        /* the gap is a space: it prints in any pen without underline or
         * reverse, so it goes before the SGR */
        {5, 1, 'f', 0, 0, " \x1b[mf"},
        /* CUD + 3 re-printed (6) ties CR LF ESC[9C, beats ESC[3;10H (7) */
        {9, 2, 'g', ATTR_UNDERLINE, 2, "\x1b[B   \x1b[4;32mg"},
        /* after the last column: position unknown, CUP; SGR reset */
        {0, 0, 'h', 0, 2, "\x1b[H\x1b[0;32mh"},
        /* CR LF ESC[9C (6) beats CUP (7); colour change + bold: 1;35 */
        {9, 1, 'i', ATTR_BOLD, 5, "\r\n\x1b[9C\x1b[1;35mi"},
        {0, 2, 'j', ATTR_MASK, 7, "\x1b[3H\x1b[4;7;37mj"}, /* CUP ESC[3H */
        {7, 2, 'k', 0, 0, "\x1b[6C\x1b[mk"},    /* CUF; ESC[m for plain */
        {3, 2, 'l', 0, 0, "\x1b[5Dl"},          /* CUB */
        {3, 1, 's', 0, 0, "\x1b[A\bs"},         /* CUU, BS */
        /* CR LF ESC[C (5) beats ESC[B BS BS BS (6): 'j' cannot be
         * re-printed */
        {1, 2, 'm', 0, 0, "\r\n\x1b[Cm"},
        {1, 0, 'n', 0, 0, "\x1b[2A\bn"},        /* CUU BS (5) beats ESC[1;2H */
        {8, 1, 't', 0, 0, "\x1b[2;9Ht"},        /* CUP (6) ties CR LF ESC[8C */
        {0, 1, 'q', 0, 0, "\rq"},               /* CR */
        {0, 2, 'u', 0, 0, "\r\nu"},             /* CR LF (2) beats ESC[B CR */
        {0, 1, 'v', 0, 0, "\x1b[2Hv"},          /* ESC[2H (4) ties ESC[A CR */
        {6, 1, 'o', 0, 0, "\x1b[5Co"},
        {2, 1, 'p', 0, 0, "\rv p"},             /* CR + re-print 2 (3) beat
                                                 * ESC[5D */
        {3, 0, 'r', 0, 0, "\x1b[Ar"},           /* CUU */
    };
    struct frame f;
    new_frame(&f, 10, 3);
    struct client c;
    client_start(&c, &f);
    c.t.row = c.t.col = 0; /* as after encode_enter */
    const char home[] = "\x1b[H";
    vt_feed(c.vt, home, sizeof home - 1);
    for (size_t i = 0; i < sizeof step / sizeof step[0]; i++) {
        *frame_at(&f, step[i].x, step[i].y) = cell_make(
            (unsigned char)step[i].ch, step[i].attr,
            step[i].fg ? COLOR_INDEX(step[i].fg) : COLOR_DEFAULT,
            COLOR_DEFAULT);
        client_step(&c, &f);
        size_t n = strlen(step[i].want);
        char got[128];
        visible(got, sizeof got, c.out.data + WRAP_BYTES / 2,
                c.out.len > WRAP_BYTES ? c.out.len - WRAP_BYTES : 0);
        cr_assert(c.out.len == n + WRAP_BYTES &&
                      memcmp(c.out.data + WRAP_BYTES / 2, step[i].want, n) == 0,
                  "step %zu: got %s", i, got);
    }
    client_free(&c);
    frame_free(&f);
}

/* The bytes of one diff of a w x 2 screen (blank at first, the client
 * with caps) to a frame whose row 0 is `prev_row`, then to one whose row
 * 0 is `next_row` (ASCII, plain, both w long), between the synchronized-
 * output brackets; each checked in libvterm as usual. */
static void second_diff(struct encode_caps caps, const char *prev_row,
                        const char *next_row, char *got, size_t n)
{
    int w = (int)strlen(prev_row);
    struct frame f;
    new_frame(&f, w, 2);
    struct client c;
    client_start_caps(&c, &f, caps);
    frame_text(&f, 0, 0, prev_row, 0, COLOR_DEFAULT, COLOR_DEFAULT);
    client_step(&c, &f);
    frame_text(&f, 0, 0, next_row, 0, COLOR_DEFAULT, COLOR_DEFAULT);
    client_step(&c, &f);
    visible(got, n, c.out.data + WRAP_BYTES / 2,
            c.out.len > WRAP_BYTES ? c.out.len - WRAP_BYTES : 0);
    client_free(&c);
    frame_free(&f);
}

Test(encode, rep_for_runs_of_one_cell)
{
    struct encode_caps rep = caps_with(0, 1);
    struct frame f;
    new_frame(&f, 20, 2);
    struct client c;
    client_start_caps(&c, &f, rep);
    c.t.row = c.t.col = 0;
    const char home[] = "\x1b[H";
    vt_feed(c.vt, home, sizeof home - 1);
    static const struct {
        const char *row;  /* row 0 after the step */
        const char *want; /* between the brackets */
    } step[] = {
        /* from home: one 'a', REP 9 (5 bytes for 9) */
        {"aaaaaaaaaa          ", "a\x1b[9b"},
        /* CR, 'b', REP 17: a REP stops short of the last two columns
         * (libvterm is in the pending-wrap state after a REP that ends
         * next to the last), then 'b' twice */
        {"bbbbbbbbbbbbbbbbbbbb", "\rb\x1b[17bbb"},
        /* too short to pay: 4 'c' cost 4, REP 3 after one would too */
        {"ccccbbbbbbbbbbbbbbbb", "\x1b[Hcccc"},
        /* CR, 'd', REP 5, the unchanged 'b' re-printed, 'd' */
        {"ddddddbdbbbbbbbbbbbb", "\rd\x1b[5bbd"},
        /* an unchanged cell equal to the run joins it: BS BS, 'd', REP 5
         * over columns 7 (unchanged) to 11 */
        {"ddddddddddddbbbbbbbb", "\b\bd\x1b[5b"},
    };
    for (size_t i = 0; i < sizeof step / sizeof step[0]; i++) {
        frame_text(&f, 0, 0, step[i].row, 0, COLOR_DEFAULT, COLOR_DEFAULT);
        client_step(&c, &f);
        size_t n = strlen(step[i].want);
        char got[128];
        visible(got, sizeof got, c.out.data + WRAP_BYTES / 2,
                c.out.len > WRAP_BYTES ? c.out.len - WRAP_BYTES : 0);
        cr_assert(c.out.len == n + WRAP_BYTES &&
                      memcmp(c.out.data + WRAP_BYTES / 2, step[i].want, n) == 0,
                  "step %zu: got %s", i, got);
    }
    /* half blocks: three bytes each, REP pays from 2 on */
    for (int x = 0; x < 8; x++)
        *frame_at(&f, x, 1) = cell_make(GLYPH_UPPER_HALF, 0, COLOR_DEFAULT,
                                        COLOR_DEFAULT);
    c.caps.utf8 = true;
    c.t.caps.utf8 = true;
    client_step(&c, &f);
    cr_assert(count_of(&c.out, "\xe2\x96\x80\x1b[7b") == 1);
    client_free(&c);
    frame_free(&f);
}

Test(encode, rows_moved_sideways_are_shifted)
{
    const struct encode_caps shift = caps_with(0, 2), none = caps_with(0, 0);
    const char *row = "abcdefghijklmnopqrstuvwxyz0123456789";
    char got[256];
    /* content moved 3 to the left, 3 cells come in on the right: DCH 3 at
     * column 1, then CUF to them (after the first diff the cursor is at
     * the unknown pending-wrap position: CUP first) */
    second_diff(shift, row, "abcghijklmnopqrstuvwxyz0123456789XYZ", got,
                sizeof got);
    cr_assert_str_eq(got, "\\e[1;4H\\e[3P\\e[30CXYZ");
    /* moved 2 to the right from column 5: ICH 2 there, the two new cells */
    second_diff(shift, row, "abcde12fghijklmnopqrstuvwxyz01234567", got,
                sizeof got);
    cr_assert_str_eq(got, "\\e[1;6H\\e[2@12");
    /* without the capability: every moved cell again */
    second_diff(none, row, "abcghijklmnopqrstuvwxyz0123456789XYZ", got,
                sizeof got);
    cr_assert_eq(strlen(got), strlen("\\e[1;4H") + 33, "%s", got);
    /* a change that is no shift is not shifted */
    second_diff(shift, row, "abcdefghijklmnopqrstuvwxyz01234567__", got,
                sizeof got);
    cr_assert_str_eq(got, "\\e[1;35H__");
}

/* The blanks a shift leaves show the pen's background on some terminals
 * and the default one on others: with a coloured pen they are written
 * over, whatever the row needs there. */
Test(encode, shift_blanks_under_a_coloured_pen_are_written)
{
    struct encode_caps caps = caps_with(2, 2);
    struct frame f;
    new_frame(&f, 40, 3);
    for (int x = 0; x < 40; x++)
        for (int y = 0; y < 3; y++)
            *frame_at(&f, x, y) = cell_make('a' + x % 26, 0, COLOR_INDEX(7),
                                            COLOR_INDEX(17 + x));
    struct client c;
    client_start_caps(&c, &f, caps);
    for (int i = 0; i < 10; i++) {
        shift_rows(&f, &(struct rng){100 + (uint64_t)i}, 0, 3, 0,
                   i & 1 ? 4 : -4);
        /* the cells that came in: spaces on the default background, what
         * a non-BCE terminal's blanks would show */
        for (int y = 0; y < 3; y++)
            for (int x = 0; x < 4; x++)
                *frame_at(&f, i & 1 ? 36 + x : x, y) = cell_ascii(' ', 0);
        client_step(&c, &f);
    }
    client_free(&c);
    frame_free(&f);
}

/* Glyphs a client cannot show never leave the encoder: '?' instead. */
static void sanitized(struct encode_caps caps, const uint32_t *bad, int nbad,
                      const uint32_t *good, int ngood)
{
    struct frame prev, next, want;
    int w = nbad + ngood + 2;
    new_frame(&prev, w, 2);
    new_frame(&next, w, 2);
    new_frame(&want, w, 2);
    frame_text(&next, 0, 0, "a", 0, COLOR_DEFAULT, COLOR_DEFAULT);
    frame_copy(&want, &next);
    for (int k = 0; k < nbad; k++) {
        *frame_at(&next, 1 + k, 0) = cell_make(bad[k], 0, COLOR_DEFAULT,
                                               COLOR_DEFAULT);
        *frame_at(&want, 1 + k, 0) = cell_ascii('?', 0);
    }
    for (int k = 0; k < ngood; k++) {
        struct cell c = cell_make(good[k], 0, COLOR_DEFAULT, COLOR_DEFAULT);
        *frame_at(&next, 1 + nbad + k, 0) = c;
        *frame_at(&want, 1 + nbad + k, 0) = c;
    }
    /* attribute bits beyond ATTR_MASK are ignored */
    frame_at(&next, w - 1, 1)->ch = 'z' | 0xc0u << CELL_ATTR_SHIFT |
                                    (uint32_t)ATTR_BOLD << CELL_ATTR_SHIFT;
    *frame_at(&want, w - 1, 1) = cell_ascii('z', ATTR_BOLD);
    struct client c;
    client_start_caps(&c, &prev, caps);
    c.out.len = 0;
    cr_assert_eq(encode_diff(&c.t, &c.shown, &next, &c.out), 0);
    check_bytes(&c.out, &caps);
    feed(&c);
    expect_screen(&c, &want, "sanitized");
    check_term(&c);
    client_free(&c);
    frame_free(&prev);
    frame_free(&next);
    frame_free(&want);
}

Test(encode, bad_glyphs_become_question_marks)
{
    /* controls, DEL, C1, 0xff, a surrogate, a combining accent, a CJK
     * (two columns) character, beyond Unicode, the soft hyphen */
    static const uint32_t bad[] = {0x1b, 0x0a, 0x00, 0x7f, 0x85, 0x9b, 0xd800,
                                   0x301, 0x4e00, 0x110000, 0xad, 0x1f600};
    static const uint32_t good_utf8[] = {0xe9, GLYPH_UPPER_HALF, 0x2500,
                                         0x2191, 0x25cf};
    const int nbad = sizeof bad / sizeof bad[0];
    sanitized(CAPS[3], bad, nbad, good_utf8, 5);
    /* an ASCII client gets '?' for every glyph beyond ASCII, and 0xff,
     * never a byte above 0x7e */
    uint32_t all[sizeof bad / sizeof bad[0] + 5];
    memcpy(all, bad, sizeof bad);
    memcpy(all + nbad, good_utf8, sizeof good_utf8);
    sanitized(SEED_CAPS, all, nbad + 5, NULL, 0);
    sanitized(CAPS[4], all, nbad + 5, NULL, 0);
}

/* Colours beyond a client's depth arrive as the nearest it has: the screen
 * shows color_reduce() of every colour. */
Test(encode, colours_beyond_the_depth_are_reduced)
{
    struct rng r = {21};
    for (int k = 0; k < NCAPS * NCONTROLS; k++) {
        struct encode_caps caps = caps_with(k % NCAPS, k / NCAPS);
        struct frame prev, next, want;
        new_frame(&prev, 40, 10);
        new_frame(&next, 40, 10);
        new_frame(&want, 40, 10);
        struct client c;
        client_start_caps(&c, &prev, caps);
        for (int round = 0; round < 20; round++) {
            for (int i = 0; i < 400; i++) {
                uint32_t fg = rnd_colour(&r, COLOR_DEPTH_RGB, false);
                uint32_t bg = rnd_colour(&r, COLOR_DEPTH_RGB, true);
                next.cells[i] = cell_make('a' + i % 26, rnd_attr(&r), fg, bg);
                want.cells[i] = cell_make('a' + i % 26, cell_attr(&next.cells[i]),
                                          color_reduce(fg, caps.depth),
                                          color_reduce(bg, caps.depth));
            }
            c.out.len = 0;
            cr_assert_eq(encode_diff(&c.t, &c.shown, &next, &c.out), 0);
            check_bytes(&c.out, &caps);
            feed(&c);
            expect_screen(&c, &want, "reduced");
            check_term(&c);
            frame_copy(&c.shown, &next);
        }
        client_free(&c);
        frame_free(&prev);
        frame_free(&next);
        frame_free(&want);
    }
}

/* --- round trips -------------------------------------------------------------- */

/* A chain of `n` random frames at w x h, mixing sparse, dense, full and
 * edge (last row / last column) changes, rows moved sideways and runs of
 * equal cells, for a client of the caps g_caps. */
static void chain1(int w, int h, int n, uint64_t seed)
{
    struct rng r = {seed};
    struct frame f;
    new_frame(&f, w, h);
    fill_random(&f, &r);
    struct client c;
    client_start(&c, &f);
    for (int i = 0; i < n; i++) {
        switch (rnd_below(&r, 10)) {
        case 8: { /* rows moved sideways, some cells changed after */
            int s = 1 + rnd_below(&r, w > 8 ? w / 4 : 2);
            if (s >= w)
                break;
            if (rnd_chance(&r, 0.5))
                s = -s;
            int x0 = rnd_chance(&r, 0.5) ? 0 : rnd_below(&r, w - (s > 0 ? s : -s));
            int y0 = rnd_below(&r, h), y1 = y0 + 1 + rnd_below(&r, h - y0);
            shift_rows(&f, &r, y0, y1, x0, s);
            if (rnd_chance(&r, 0.5))
                mutate(&f, &r, 0.01);
            break;
        }
        case 9: make_runs(&f, &r); break;
        case 0: mutate(&f, &r, 0.002); break;
        case 1: mutate(&f, &r, 0.02); break;
        case 2: mutate(&f, &r, 0.2); break;
        case 3: mutate(&f, &r, 0.7); break;
        case 4: fill_random(&f, &r); break;
        case 5: /* the last column */
            for (int y = 0; y < h; y++)
                if (rnd_chance(&r, 0.5))
                    *frame_at(&f, w - 1, y) = rnd_cell(&r);
            break;
        case 6: /* the last row, and the bottom right cell */
            for (int x = 0; x < w; x++)
                if (rnd_chance(&r, 0.5))
                    *frame_at(&f, x, h - 1) = rnd_cell(&r);
            *frame_at(&f, w - 1, h - 1) = rnd_cell(&r);
            break;
        default: /* nothing: must cost nothing */
            break;
        }
        client_step(&c, &f);
    }
    client_free(&c);
    frame_free(&f);
}

/* ... for a client of every kind: each depth and UTF-8 combination, with
 * each combination of the optional controls. */
static void chain(int w, int h, int n, uint64_t seed)
{
    for (int k = 0; k < NCAPS; k++)
        for (int f = 0; f < NCONTROLS; f++) {
            g_caps = caps_with(k, f);
            chain1(w, h, n, seed + (uint64_t)(k * NCONTROLS + f));
        }
    g_caps = SEED_CAPS;
}

Test(encode, round_trip_tiny)
{
    chain(1, 1, 500, 1);
    chain(2, 1, 500, 2);
    chain(1, 3, 500, 3);
    chain(2, 2, 500, 4);
    chain(5, 3, 500, 5);
}

Test(encode, round_trip_long_chain)
{
    chain(40, 12, 1500, 6);
}

Test(encode, round_trip_common_sizes)
{
    chain(80, 24, 150, 7);
    chain(120, 40, 100, 8);
    chain(200, 60, 30, 9);
}

Test(encode, round_trip_odd_sizes)
{
    struct rng r = {10};
    for (int i = 0; i < 20; i++)
        chain(1 + rnd_below(&r, 200), 1 + rnd_below(&r, 60), 20, rnd(&r));
}

Test(encode, round_trip_400x200)
{
    chain(400, 200, 4, 12);
}

/* Starting from a terminal the encoder knows nothing about. */
Test(encode, round_trip_from_unknown_state)
{
    struct rng r = {13};
    struct frame a, b;
    new_frame(&a, 60, 20);
    new_frame(&b, 60, 20);
    fill_random(&a, &r);
    struct client c;
    client_start(&c, &a);
    for (int i = 0; i < 200; i++) {
        const char moves[] = "\x1b[7;9H\x1b[0;1;35;48;5;20m";
        vt_feed(c.vt, moves, sizeof moves - 1); /* someone else's bytes */
        encode_term_unknown(&c.t);
        frame_copy(&b, &c.shown);
        mutate(&b, &r, 0.05);
        client_step(&c, &b);
    }
    client_free(&c);
    frame_free(&a);
    frame_free(&b);
}

/* A stale cursor position from a larger screen is not trusted. */
Test(encode, position_outside_the_frame_is_ignored)
{
    struct frame a, b;
    new_frame(&a, 10, 4);
    new_frame(&b, 10, 4);
    frame_text(&b, 3, 2, "x", 0, COLOR_DEFAULT, COLOR_DEFAULT);
    struct client c;
    client_start(&c, &a);
    const char home[] = "\x1b[H";
    vt_feed(c.vt, home, 3);
    c.t.row = 50;
    c.t.col = 70;
    client_step(&c, &b);
    client_free(&c);
    frame_free(&a);
    frame_free(&b);
}

/* --- scripted scenes ----------------------------------------------------------- */

/* A synthetic first-person view: a square room seen from (px, py) facing
 * `heading`, walls shaded by distance, tile edges, floor by row, a HUD line
 * at the bottom.  Not the renderer - just frames that change the way the
 * renderer's do. */
static void scene(struct frame *f, double px, double py, double heading,
                  int tick)
{
    const double room = 16.0, fov = 60.0 * PI / 180.0;
    int w = f->w, h = f->h, view_h = h - 1;
    frame_fill(f, cell_ascii(' ', 0));
    for (int x = 0; x < w; x++) {
        double u = (2.0 * (x + 0.5) / w - 1.0) * tan(fov / 2);
        double dx = cos(heading) - u * sin(heading);
        double dy = sin(heading) + u * cos(heading);
        double tx = dx > 0 ? (room - px) / dx : dx < 0 ? -px / dx : 1e9;
        double ty = dy > 0 ? (room - py) / dy : dy < 0 ? -py / dy : 1e9;
        double d = tx < ty ? tx : ty; /* perpendicular: ray is d + u r */
        double hit = tx < ty ? py + d * dy : px + d * dx;
        bool edge = fabs(hit - floor(hit + 0.5)) < 0.02 * d;
        int rows = (int)(w / (2 * tan(fov / 2) * d * 2.0));
        int top = view_h / 2 - rows / 2, bottom = view_h / 2 + rows / 2;
        char shade = d < 4 ? '#' : d < 5 ? 'X' : d < 8 ? 'x' : d < 16 ? '.' : ' ';
        unsigned attr = d < 4 ? ATTR_BOLD : 0;
        uint32_t fg = COLOR_INDEX(tx < ty ? 3 : 4);
        for (int y = 0; y < view_h; y++) {
            struct cell *c = frame_at(f, x, y);
            if (y >= top && y <= bottom) {
                *c = edge ? cell_ascii(' ', 0)
                          : cell_make((unsigned char)shade, attr, fg,
                                      COLOR_DEFAULT);
            } else if (y > bottom) {
                double b = 1.0 - (double)(y - view_h / 2) / (view_h / 2.0);
                char ch = b < .25 ? '_' : b < .5 ? ':' : b < .75 ? ';' : b < .9 ? ',' : ' ';
                *c = cell_make((unsigned char)ch, 0, COLOR_INDEX(2),
                               COLOR_DEFAULT);
            }
        }
    }
    char hud[128];
    snprintf(hud, sizeof hud, " x %5.2f  y %5.2f  heading %3.0f  tick %6d  players 3 ",
             px, py, fmod(heading * 180 / PI + 360, 360), tick);
    frame_text(f, 0, h - 1, hud, ATTR_REVERSE, COLOR_DEFAULT, COLOR_DEFAULT);
}

Test(encode, scripted_walk_and_turn)
{
    struct frame f;
    new_frame(&f, 120, 40);
    double px = 3, py = 8, hd = 0.3;
    scene(&f, px, py, hd, 0);
    struct client c;
    client_start(&c, &f);
    for (int i = 1; i <= 300; i++) {
        if (i % 100 < 50) { /* walk */
            px += 0.08 * cos(hd);
            py += 0.08 * sin(hd);
        } else {            /* turn */
            hd += 3.0 * PI / 180.0;
        }
        scene(&f, px, py, hd, i);
        client_step(&c, &f);
    }
    cr_assert_lt(c.bytes / c.frames, 120 * 40, "a step costs more than a redraw");
    client_free(&c);
    frame_free(&f);
}

Test(encode, scripted_hud_text)
{
    struct frame f;
    new_frame(&f, 80, 24);
    struct client c;
    client_start(&c, &f);
    char text[64];
    for (int i = 0; i < 500; i++) {
        snprintf(text, sizeof text, "fps %2d  ping %3d ms  score %d", 25 + i % 6,
                 i * 7 % 300, i * 13);
        frame_text(&f, 80 - (int)strlen(text), 23, text,
                   i & 1 ? ATTR_BOLD : 0, COLOR_INDEX(1 + i % 7), COLOR_DEFAULT);
        frame_text(&f, 0, 0, i % 2 ? "HIT!" : "    ", ATTR_BOLD, COLOR_INDEX(1),
                   COLOR_DEFAULT);
        size_t n = client_step(&c, &f);
        cr_assert_lt(n, 120, "HUD update cost %zu bytes", n);
    }
    client_free(&c);
    frame_free(&f);
}

Test(encode, scripted_wall_moving)
{
    struct frame f;
    new_frame(&f, 100, 30);
    struct client c;
    client_start(&c, &f);
    for (int i = 0; i < 200; i++) {
        frame_fill(&f, cell_make('.', 0, COLOR_INDEX(2), COLOR_DEFAULT));
        int x0 = i % 100;
        for (int y = 5; y < 25; y++)
            for (int x = x0; x < x0 + 10 && x < 100; x++)
                *frame_at(&f, x, y) = cell_make('#', ATTR_BOLD, COLOR_INDEX(3),
                                                COLOR_DEFAULT);
        client_step(&c, &f);
    }
    client_free(&c);
    frame_free(&f);
}

/* --- full redraw -------------------------------------------------------------------- */

static void full_round_trip(bool every)
{
    struct rng r = {14};
    struct frame f;
    new_frame(&f, 90, 30);
    struct client c;
    client_start(&c, &f);
    for (int i = 0; i < 20; i++) {
        fill_random(&f, &r);
        if (i % 3 == 0) { /* someone else's bytes: the encoder must forget */
            const char junk[] = "\x1b[2;2H\x1b[7mjunk";
            vt_feed(c.vt, junk, sizeof junk - 1);
            encode_term_unknown(&c.t);
        }
        c.out.len = 0;
        cr_assert_eq(encode_full(&c.t, &f, every, &c.out), 0);
        cr_assert(has_prefix(&c.out, SYNC_ON "\x1b[H") && has_suffix(&c.out, SYNC_OFF));
        cr_assert_leq(c.out.len, c.max - ENCODE_SESSION_MAX);
        feed(&c);
        expect_screen(&c, &f, every ? "full, SGR every cell" : "full");
        check_term(&c);
        frame_copy(&c.shown, &f);
        mutate(&f, &r, 0.1);
        client_step(&c, &f); /* and diffs carry on from there */
    }
    client_free(&c);
    frame_free(&f);
}

Test(encode, full_redraw_round_trip)
{
    full_round_trip(false);
}

Test(encode, full_redraw_sgr_every_cell_round_trip)
{
    full_round_trip(true);
}

Test(encode, full_redraw_sgr_every_cell_costs_more)
{
    struct frame f;
    new_frame(&f, 120, 40);
    scene(&f, 5, 5, 0.5, 1);
    unsigned char *mem = malloc(encode_max_bytes(120, 40));
    struct buf out = buf_over(mem, encode_max_bytes(120, 40));
    struct term t = {.row = 0, .col = 0, .attr = 0, .caps = SEED_CAPS};
    cr_assert_eq(encode_full(&t, &f, false, &out), 0);
    size_t lean = out.len;
    out.len = 0;
    cr_assert_eq(encode_full(&t, &f, true, &out), 0);
    cr_assert_gt(out.len, 2 * lean, "every-cell SGR %zu vs %zu", out.len, lean);
    free(mem);
    frame_free(&f);
}

/* --- bounds and errors ------------------------------------------------------------------ */

/* The most expensive cell: every attribute, two 24-bit colours of three
 * digits each, a three-byte glyph. */
static struct cell max_cell(uint32_t g)
{
    return cell_make(g, ATTR_MASK, COLOR_RGB(255, 255, 255),
                     COLOR_RGB(255, 254, 253));
}

/* Worst cases for the bound: every cell changes pen between the longest
 * and shortest SGR, every other cell changes (moves between cells whose
 * pens forbid re-printing), alternating runs... for a 24-bit UTF-8 client,
 * whose cells cost the most. */
Test(encode, output_never_exceeds_max_bytes)
{
    struct rng r = {15};
    g_caps = caps_with(3, NCONTROLS - 1);
    const int sizes[][2] = {{1, 1}, {2, 1}, {1, 2}, {7, 3}, {120, 40},
                            {999, 2}, {3, 999}, {1000, 1000}};
    const uint32_t A = GLYPH_UPPER_HALF, B = GLYPH_LOWER_HALF;
    for (size_t s = 0; s < sizeof sizes / sizeof sizes[0]; s++) {
        int w = sizes[s][0], h = sizes[s][1];
        size_t max = encode_max_bytes(w, h);
        unsigned char *mem = malloc(max);
        struct frame a, b;
        new_frame(&a, w, h);
        new_frame(&b, w, h);
        for (int pattern = 0; pattern < 6; pattern++) {
            for (int y = 0; y < h; y++)
                for (int x = 0; x < w; x++) {
                    bool odd = (x + y) & 1;
                    struct cell *ca = frame_at(&a, x, y), *cb = frame_at(&b, x, y);
                    struct cell plain_a = cell_make(A, 0, COLOR_DEFAULT, COLOR_DEFAULT);
                    struct cell plain_b = cell_make(B, 0, COLOR_DEFAULT, COLOR_DEFAULT);
                    switch (pattern) {
                    case 0: /* pens alternate: max SGR, reset */
                        *ca = odd ? max_cell(A) : plain_a;
                        *cb = odd ? plain_b : max_cell(B);
                        break;
                    case 1: /* every other cell changes, gaps foreign */
                        *ca = cell_make(A, 0, COLOR_RGB(1, 2, 3), COLOR_DEFAULT);
                        *cb = (x & 1) ? *ca : odd ? max_cell(B)
                                                  : cell_make(B, ATTR_UNDERLINE,
                                                              COLOR_RGB(200, 201, 202),
                                                              COLOR_RGB(100, 101, 102));
                        break;
                    case 2: /* every third cell changes */
                        *ca = cell_make(A, ATTR_REVERSE, COLOR_DEFAULT, COLOR_DEFAULT);
                        *cb = x % 3 ? *ca : max_cell(B);
                        break;
                    case 3: /* random everything */
                        *ca = rnd_cell(&r);
                        *cb = rnd_cell(&r);
                        break;
                    case 4: /* sparse with long gaps */
                        *ca = rnd_cell(&r);
                        *cb = *ca;
                        if (rnd_chance(&r, 0.05))
                            *cb = rnd_cell(&r);
                        break;
                    default: /* max pen, then drop one attribute bit or a
                              * colour, alternating */
                        *ca = max_cell(A);
                        *cb = odd ? with_attr(max_cell(B), ATTR_MASK & ~(unsigned)ATTR_BOLD)
                                  : cell_make(B, ATTR_MASK, COLOR_DEFAULT,
                                              COLOR_RGB(254, 253, 252));
                        break;
                    }
                }
            struct buf out = buf_over(mem, max);
            struct term t;
            encode_term_init(&t, g_caps);
            cr_assert_eq(encode_enter(&t, &out), 0);
            cr_assert_eq(encode_full(&t, &a, true, &out), 0, "%dx%d", w, h);
            cr_assert_leq(out.len, max);
            out.len = 0;
            cr_assert_eq(encode_diff(&t, &a, &b, &out), 0, "%dx%d pattern %d", w, h, pattern);
            cr_assert_leq(out.len + ENCODE_SESSION_MAX, max, "%dx%d pattern %d: %zu > %zu",
                          w, h, pattern, out.len, max);
            out.len = 0;
            cr_assert_eq(encode_diff(&t, &b, &a, &out), 0);
            cr_assert_leq(out.len + ENCODE_SESSION_MAX, max);
        }
        free(mem);
        frame_free(&a);
        frame_free(&b);
    }
    g_caps = SEED_CAPS;
}

/* The round-trip check of those worst cases, at a size vterm reads fast. */
Test(encode, worst_cases_round_trip)
{
    for (int k = 0; k < NCAPS * NCONTROLS; k++) {
        g_caps = caps_with(k % NCAPS, k / NCAPS);
        struct frame a;
        new_frame(&a, 33, 9);
        struct client c;
        client_start(&c, &a);
        struct rng r = {17 + (uint64_t)k};
        for (int i = 0; i < 60; i++) {
            for (int y = 0; y < 9; y++)
                for (int x = 0; x < 33; x++) {
                    bool odd = (x + y + i) & 1;
                    struct cell n = rnd_cell(&r);
                    unsigned attr = (i % 3 == 0) ? (odd ? ATTR_MASK : 0)
                                    : (i % 3 == 1) ? (unsigned)((x * 7 + y + i) & ATTR_MASK)
                                                   : (odd ? ATTR_BOLD : ATTR_UNDERLINE);
                    *frame_at(&a, x, y) = cell_make('a' + (x * i) % 26, attr,
                                                    odd ? n.fg : COLOR_DEFAULT,
                                                    odd ? COLOR_DEFAULT : n.bg);
                }
            client_step(&c, &a);
        }
        client_free(&c);
        frame_free(&a);
    }
    g_caps = SEED_CAPS;
}

Test(encode, out_of_room_writes_nothing)
{
    struct rng r = {16};
    struct frame a, b;
    new_frame(&a, 70, 20);
    new_frame(&b, 70, 20);
    fill_random(&a, &r);
    size_t max = encode_max_bytes(70, 20);
    unsigned char *mem = malloc(max), *copy = malloc(max);
    for (int round = 0; round < 20; round++) {
        frame_copy(&b, &a);
        mutate(&b, &r, round < 10 ? 0.01 : 0.5);
        struct term t0 = {.row = rnd_below(&r, 20), .col = rnd_below(&r, 70),
                          .attr = (int)rnd_attr(&r), .caps = SEED_CAPS};
        /* The length it needs, after a 5-byte prefix already there. */
        struct buf out = buf_over(mem, max);
        memcpy(mem, "hello", 5);
        out.len = 5;
        struct term t = t0;
        cr_assert_eq(encode_diff(&t, &a, &b, &out), 0);
        size_t need = out.len;
        memcpy(copy, mem, need);
        const struct term done = t;
        size_t caps[] = {0, 5, 6, 12, need / 2, need - 8, need - 1, need};
        for (size_t k = 0; k < sizeof caps / sizeof caps[0]; k++) {
            size_t cap = caps[k] < 5 ? 5 : caps[k];
            out = buf_over(mem, cap);
            out.len = 5;
            t = t0;
            int rc = encode_diff(&t, &a, &b, &out);
            if (cap >= need) {
                cr_assert_eq(rc, 0);
                cr_assert_eq(out.len, need);
                cr_assert(memcmp(mem, copy, need) == 0);
                cr_assert(memcmp(&t, &done, sizeof t) == 0);
            } else {
                cr_assert_eq(rc, -1, "cap %zu of %zu", cap, need);
                cr_assert_eq(out.len, 5);
                cr_assert(memcmp(&t, &t0, sizeof t) == 0, "term changed");
                cr_assert(memcmp(mem, "hello", 5) == 0);
            }
        }
        /* encode_full the same way. */
        out = buf_over(mem, max);
        t = t0;
        cr_assert_eq(encode_full(&t, &b, false, &out), 0);
        need = out.len;
        out = buf_over(mem, need - 1);
        t = t0;
        cr_assert_eq(encode_full(&t, &b, false, &out), -1);
        cr_assert_eq(out.len, 0);
        cr_assert(memcmp(&t, &t0, sizeof t) == 0);
        out = buf_over(mem, need);
        cr_assert_eq(encode_full(&t, &b, false, &out), 0);
        frame_copy(&a, &b);
    }
    /* A buffer with no storage at all. */
    struct buf none = buf_over(NULL, 0);
    struct term tn = {.row = 0, .col = 0, .attr = 0, .caps = SEED_CAPS};
    frame_copy(&b, &a);
    cr_assert_eq(encode_diff(&tn, &a, &b, &none), 0);
    frame_at(&b, 3, 3)->ch ^= 1;
    cr_assert_eq(encode_diff(&tn, &a, &b, &none), -1);
    cr_assert_eq(encode_full(&tn, &b, false, &none), -1);
    cr_assert_eq(encode_enter(&tn, &none), -1);
    cr_assert(none.len == 0 && tn.row == 0 && tn.col == 0 && tn.attr == 0);
    /* Session sequences. */
    struct term t = {.row = 1, .col = 2, .attr = 3, .caps = SEED_CAPS}, t0 = t;
    for (int which = 0; which < 3; which++) {
        struct buf out = buf_over(mem, 2);
        int rc = which == 0 ? encode_enter(&t, &out)
                 : which == 1 ? encode_clear(&t, &out)
                              : encode_leave(&t, &out);
        cr_assert_eq(rc, -1);
        cr_assert_eq(out.len, 0);
        cr_assert(memcmp(&t, &t0, sizeof t) == 0);
    }
    free(mem);
    free(copy);
    frame_free(&a);
    frame_free(&b);
}

/* --- the test helper itself ------------------------------------------------------------ */

Test(vt, reads_back_attributes_and_colours)
{
    struct vt *vt = vt_new(16, 2);
    const char s[] = "a\x1b[1mb\x1b[4mc\x1b[7md\x1b[0;31me\x1b[37mf\x1b[39mg"
                     "\x1b[30mh\x1b[0;42mi\x1b[0;3mj\x1b[0;91mk"
                     "\x1b[0;38;5;200ml\x1b[48;2;1;2;3mm\x1b[0m\xe2\x96\x80"
                     "\xcc\x81";
    vt_feed(vt, s, sizeof s - 1);
    const struct {
        uint32_t ch;
        unsigned attr;
        uint32_t fg, bg;
    } want[] = {
        {'a', 0, COLOR_DEFAULT, COLOR_DEFAULT},
        {'b', ATTR_BOLD, COLOR_DEFAULT, COLOR_DEFAULT},
        {'c', ATTR_BOLD | ATTR_UNDERLINE, COLOR_DEFAULT, COLOR_DEFAULT},
        {'d', ATTR_BOLD | ATTR_UNDERLINE | ATTR_REVERSE, COLOR_DEFAULT, COLOR_DEFAULT},
        {'e', 0, COLOR_INDEX(1), COLOR_DEFAULT},
        {'f', 0, COLOR_INDEX(7), COLOR_DEFAULT},
        {'g', 0, COLOR_DEFAULT, COLOR_DEFAULT},
        {'h', 0, COLOR_INDEX(0), COLOR_DEFAULT},
        {'i', 0, COLOR_DEFAULT, COLOR_INDEX(2)},
        {'j', VT_ATTR_ALIEN_STYLE, COLOR_DEFAULT, COLOR_DEFAULT},
        {'k', 0, COLOR_INDEX(9), COLOR_DEFAULT},
        {'l', 0, COLOR_INDEX(200), COLOR_DEFAULT},
        {'m', 0, COLOR_INDEX(200), COLOR_RGB(1, 2, 3)},
        /* a half block with a combining accent on it: no glyph we draw */
        {'?', 0, COLOR_DEFAULT, COLOR_DEFAULT},
    };
    for (int x = 0; x < 14; x++) {
        struct cell c = vt_cell(vt, x, 0);
        char got[80];
        vt_describe(&c, got, sizeof got);
        cr_assert_eq(cell_ch(&c), want[x].ch, "cell %d: %s", x, got);
        cr_assert_eq(c.ch >> CELL_ATTR_SHIFT, want[x].attr, "cell %d: %s", x, got);
        cr_assert_eq(c.fg, want[x].fg, "cell %d: %s", x, got);
        cr_assert_eq(c.bg, want[x].bg, "cell %d: %s", x, got);
    }
    cr_assert_eq(cell_ch(&(struct cell){vt_cell(vt, 99, 0).ch, 0, 0}), ' ');
    char row[20];
    cr_assert_eq(vt_row_text(vt, 0, row, sizeof row), 16);
    cr_assert_str_eq(row, "abcdefghijklm?  ");
    cr_assert_eq(vt_row_text(vt, 0, row, 4), 3);
    cr_assert_str_eq(row, "abc");
    cr_assert_eq(vt_pen_attr(vt), 0);
    const char pen[] = "\x1b[1;38;5;33m";
    vt_feed(vt, pen, sizeof pen - 1);
    cr_assert_eq(vt_pen_attr(vt), ATTR_BOLD | VT_ATTR_ALIEN_COLOUR);
    struct cell p = vt_pen(vt);
    cr_assert(p.fg == COLOR_INDEX(33) && p.bg == COLOR_DEFAULT);

    struct frame f;
    new_frame(&f, 16, 2);
    cr_assert_eq(vt_to_frame(vt, &f), 0);
    cr_assert_eq(frame_at(&f, 4, 0)->fg, COLOR_INDEX(1));
    char msg[160];
    cr_assert(vt_equals(vt, &f, msg, sizeof msg));
    *frame_at(&f, 3, 1) = cell_ascii('Z', 0);
    cr_assert(!vt_equals(vt, &f, msg, sizeof msg));
    cr_assert(strstr(msg, "x=3, y=1") != NULL, "%s", msg);
    /* a plain space shows no foreground: those may differ */
    *frame_at(&f, 3, 1) = cell_make(' ', ATTR_BOLD, COLOR_INDEX(5), COLOR_DEFAULT);
    cr_assert(vt_equals(vt, &f, msg, sizeof msg), "%s", msg);
    *frame_at(&f, 3, 1) = cell_make(' ', ATTR_REVERSE, COLOR_INDEX(5), COLOR_DEFAULT);
    cr_assert(!vt_equals(vt, &f, msg, sizeof msg));
    *frame_at(&f, 3, 1) = cell_make(' ', 0, COLOR_DEFAULT, COLOR_INDEX(5));
    cr_assert(!vt_equals(vt, &f, msg, sizeof msg));
    *frame_at(&f, 3, 1) = cell_ascii(' ', 0);

    cr_assert_eq(vt_resize(vt, 20, 3), 0);
    cr_assert(vt_width(vt) == 20 && vt_height(vt) == 3);
    cr_assert(!vt_equals(vt, &f, msg, sizeof msg));
    cr_assert(strstr(msg, "size") != NULL, "%s", msg);
    cr_assert_eq(vt_to_frame(vt, &f), -1);
    cr_assert_eq(cell_ch(&(struct cell){vt_cell(vt, 0, 0).ch, 0, 0}), 'a');
    frame_free(&f);
    vt_free(vt);
}

/* The test screen joins a UTF-8 character cut between two feeds, as a
 * terminal must (the network cuts anywhere). */
Test(vt, utf8_cut_anywhere)
{
    const char s[] = "a\xe2\x96\x80" "b\xc3\xa9" "c\xe2\x94\x80";
    const uint32_t want[] = {'a', GLYPH_UPPER_HALF, 'b', 0xe9, 'c', 0x2500};
    for (size_t cut = 0; cut <= sizeof s - 1; cut++) {
        struct vt *vt = vt_new(8, 1);
        vt_feed(vt, s, cut);
        vt_feed(vt, s + cut, sizeof s - 1 - cut);
        for (int x = 0; x < 6; x++) {
            struct cell c = vt_cell(vt, x, 0);
            cr_assert_eq(cell_ch(&c), want[x], "cut %zu, cell %d", cut, x);
        }
        vt_free(vt);
    }
    struct vt *vt = vt_new(8, 1);
    for (size_t i = 0; i < sizeof s - 1; i++)
        vt_feed(vt, s + i, 1);
    for (int x = 0; x < 6; x++) {
        struct cell c = vt_cell(vt, x, 0);
        cr_assert_eq(cell_ch(&c), want[x], "byte by byte, cell %d", x);
    }
    vt_free(vt);
}

/* --- the change scan against its previous version ------------------------------ */

/*
 * terminal/encode.c's change scan (the branch-free cell compares of its
 * shift planning, the colour reduction without a call) must not change a
 * byte: encode_diff() and encode_diff_ref(), the previous scan
 * (tests/lib/encode_ref.h), are given the same frame pairs and the same
 * terminal state, and must return the same, append the same bytes and
 * leave the same state, also when the buffer is too small.  Frames: random
 * chains as the round trips draw them, with colours of every kind whatever
 * the depth (palette indices above it, RGB, and values with stray bits),
 * rows moved sideways, and the scripted walk of scene(); every depth, UTF-8
 * and control combination; terminal states as the chain leaves them, or
 * random.
 */

/* Any colour value, also ones beyond a client's depth and odd ones: the
 * encoder must reduce them all as it did. */
static uint32_t rnd_any_colour(struct rng *r)
{
    switch (rnd_below(r, 8)) {
    case 0:
    case 1: return COLOR_DEFAULT;
    case 2: return COLOR_INDEX(rnd_below(r, 8));
    case 3: return COLOR_INDEX(rnd_below(r, 256));
    case 4: return COLOR_RGB(rnd(r), rnd(r), rnd(r));
    case 5: return (uint32_t)rnd(r); /* any kind, stray bits */
    case 6: return COLOR_INDEX(rnd_below(r, 256)) | (uint32_t)rnd(r) << 8;
    default: return (uint32_t)rnd_below(r, 4) << COLOR_KIND_SHIFT |
                    (uint32_t)rnd_below(r, 3);
    }
}

/* Frame f's colours redrawn from rnd_any_colour() with probability p. */
static void any_colours(struct frame *f, struct rng *r, double p)
{
    for (int i = 0; i < f->w * f->h; i++) {
        if (rnd_chance(r, p))
            f->cells[i].fg = rnd_any_colour(r);
        if (rnd_chance(r, p))
            f->cells[i].bg = rnd_any_colour(r);
    }
}

struct twin {
    unsigned char *a, *b;
    size_t cap;
    long pairs, bytes, short_bufs;
};

/* Encode prev -> next with both scans from term t (updated to what the new
 * one leaves), into a buffer of `room` bytes after a 3-byte prefix. */
static void twin_diff(struct twin *tw, struct term *t, const struct frame *prev,
                      const struct frame *next, size_t room, const char *what,
                      long i)
{
    struct term ta = *t, tb = *t;
    struct buf oa = buf_over(tw->a, room + 3), ob = buf_over(tw->b, room + 3);
    memcpy(tw->a, "pre", 3);
    memcpy(tw->b, "pre", 3);
    oa.len = ob.len = 3;
    int ra = encode_diff(&ta, prev, next, &oa);
    int rb = encode_diff_ref(&tb, prev, next, &ob);
    cr_assert_eq(ra, rb, "[%s] pair %ld: returns %d, the previous scan %d",
                 what, i, ra, rb);
    cr_assert_eq(oa.len, ob.len, "[%s] pair %ld: %zu bytes, the previous "
                 "scan %zu", what, i, oa.len, ob.len);
    cr_assert(memcmp(tw->a, tw->b, oa.len) == 0,
              "[%s] pair %ld: the bytes differ", what, i);
    cr_assert(memcmp(&ta, &tb, sizeof ta) == 0,
              "[%s] pair %ld: the terminal state differs", what, i);
    tw->pairs++;
    tw->bytes += (long)oa.len - 3;
    tw->short_bufs += ra == -1;
    *t = ta;
}

/* A chain of n random frame pairs at w x h for caps g_caps, each encoded
 * with enough room and now and then with too little. */
static void twin_chain(struct twin *tw, int w, int h, int n, uint64_t seed,
                       const char *what)
{
    struct rng r = {seed};
    struct frame a, b;
    new_frame(&a, w, h);
    new_frame(&b, w, h);
    fill_random(&a, &r);
    if (rnd_chance(&r, 0.5))
        any_colours(&a, &r, 0.3);
    struct term t;
    encode_term_init(&t, g_caps);
    struct buf enter = buf_over(tw->a, tw->cap);
    encode_enter(&t, &enter);
    size_t max = encode_max_bytes(w, h);
    for (int i = 0; i < n; i++) {
        frame_copy(&b, &a);
        switch (rnd_below(&r, 9)) {
        case 0: mutate(&b, &r, 0.005); break;
        case 1: mutate(&b, &r, 0.05); break;
        case 2: mutate(&b, &r, 0.4); break;
        case 3: fill_random(&b, &r); break;
        case 4: make_runs(&b, &r); break;
        case 5: any_colours(&b, &r, 0.05); break;
        case 6: break; /* unchanged */
        default: { /* rows moved sideways (a turn), a few cells after */
            int s = 1 + rnd_below(&r, w > 8 ? w / 6 : 2);
            if (s >= w)
                break;
            if (rnd_chance(&r, 0.5))
                s = -s;
            int x0 = rnd_chance(&r, 0.7) ? 0
                                         : rnd_below(&r, w - (s > 0 ? s : -s));
            int y0 = rnd_below(&r, h), y1 = y0 + 1 + rnd_below(&r, h - y0);
            shift_rows(&b, &r, y0, y1, x0, s);
            if (rnd_chance(&r, 0.5))
                mutate(&b, &r, 0.01);
            break;
        }
        }
        if (rnd_chance(&r, 0.1)) { /* any state the encoder may be told */
            t.row = rnd_below(&r, h + 2) - 1;
            t.col = rnd_below(&r, w + 2) - 1;
            t.attr = rnd_chance(&r, 0.2) ? TERM_UNKNOWN : (int)rnd_attr(&r);
            t.fg = rnd_any_colour(&r);
            t.bg = rnd_any_colour(&r);
        }
        size_t room = rnd_chance(&r, 0.1) ? (size_t)rnd_below(&r, 64) : max;
        twin_diff(tw, &t, &a, &b, room, what, i);
        frame_copy(&a, &b);
    }
    frame_free(&a);
    frame_free(&b);
}

Test(encode_scan, same_bytes_as_the_previous_scan_random)
{
    static const int sizes[][2] = {{80, 24}, {120, 40}, {17, 5}, {200, 60},
                                   {1, 1},   {15, 3},   {64, 2}};
    struct twin tw = {.cap = encode_max_bytes(200, 60) + 3};
    tw.a = malloc(tw.cap);
    tw.b = malloc(tw.cap);
    cr_assert(tw.a && tw.b);
    for (int k = 0; k < NCAPS; k++)
        for (int f = 0; f < NCONTROLS; f++)
            for (size_t z = 0; z < sizeof sizes / sizeof sizes[0]; z++) {
                g_caps = caps_with(k, f);
                char what[64];
                snprintf(what, sizeof what, "caps %d controls %d %dx%d", k, f,
                         sizes[z][0], sizes[z][1]);
                int n = sizes[z][0] * sizes[z][1] >= 10000 ? 12 : 30;
                twin_chain(&tw, sizes[z][0], sizes[z][1], n,
                           0x5ca0000u + (uint64_t)((k * NCONTROLS + f) * 16 +
                                                   (int)z),
                           what);
            }
    g_caps = SEED_CAPS;
    fprintf(stderr, "encode_scan [random]: %ld frame pairs, %ld bytes, %ld "
                    "with too small a buffer: the same as the previous "
                    "scan\n",
            tw.pairs, tw.bytes, tw.short_bufs);
    cr_assert_gt(tw.pairs, 4000);
    free(tw.a);
    free(tw.b);
}

Test(encode_scan, same_bytes_as_the_previous_scan_scripted)
{
    struct twin tw = {.cap = encode_max_bytes(120, 40) + 3};
    tw.a = malloc(tw.cap);
    tw.b = malloc(tw.cap);
    cr_assert(tw.a && tw.b);
    static const int sizes[][2] = {{80, 24}, {120, 40}};
    for (int k = 0; k < NCAPS; k++)
        for (int f = 0; f < NCONTROLS; f++)
            for (int z = 0; z < 2; z++) {
                g_caps = caps_with(k, f);
                struct frame a, b;
                new_frame(&a, sizes[z][0], sizes[z][1]);
                new_frame(&b, sizes[z][0], sizes[z][1]);
                struct term t;
                encode_term_init(&t, g_caps);
                struct buf enter = buf_over(tw.a, tw.cap);
                encode_enter(&t, &enter);
                /* walk, turn on the spot, strafe, as the renderer's
                 * frames change */
                double px = 3, py = 8, hd = 0.3;
                for (int i = 0; i < 60; i++) {
                    if (i < 20)
                        px += 0.15;
                    else if (i < 40)
                        hd += 0.05;
                    else
                        py += 0.1 * sin(hd), px -= 0.1 * cos(hd);
                    scene(&b, px, py, hd, i);
                    twin_diff(&tw, &t, &a, &b, encode_max_bytes(b.w, b.h),
                              "scene", i);
                    frame_copy(&a, &b);
                }
                frame_free(&a);
                frame_free(&b);
            }
    g_caps = SEED_CAPS;
    fprintf(stderr, "encode_scan [scripted]: %ld frame pairs, %ld bytes: the "
                    "same as the previous scan\n",
            tw.pairs, tw.bytes);
    free(tw.a);
    free(tw.b);
}

/*
 * encode.c - frames to ANSI bytes: only the changed cells, cheapest moves.
 *
 * This is the server's hot path (every client, every frame) and a fuzz
 * target, so it is pure and small: it reads two frames and appends bytes to
 * a caller-owned buffer, with no allocation, no I/O and no printf family
 * (a decimal number here is at most four digits, written by dec() below;
 * snprintf would parse a format string per number and drag locale and
 * errno into a function that must stay a plain byte transformer).
 *
 * The algorithm (docs/encoding.md has the long version):
 *
 *  - Equal frames send nothing, not even the synchronized-output wrapper.
 *    Rows equal in both frames are skipped with one memcmp each; a changed
 *    row is scanned four cells (8 bytes) at a time for the next change, and
 *    each changed cell is visited left to right.  A run of changed cells
 *    with one attribute is copied in a tight loop: only the first cell of
 *    a run needs a move or an SGR.
 *
 *  - For each changed cell the cursor is moved there by the cheapest of the
 *    moves below, costed in bytes (n = count, d(n) = its decimal digits):
 *
 *        already there                      0
 *        re-print the g unchanged cells     their glyphs' bytes (same row,
 *          in between                             forwards, all g cells in
 *                                                 the current pen, or all in
 *                                                 the target cell's: then
 *                                                 SGR goes first)
 *        CUF  ESC[nC  (ESC[C for n = 1)     3 + d(n), 3 for n = 1
 *        CUB  ESC[nD                        same
 *        BS, k times                        k    (backwards, k <= 3)
 *        CUU / CUD  ESC[nA / ESC[nB         same, then a horizontal move
 *        CR                                 1, then a forward move
 *        CR LF, k times                     2k, then a forward move from 0
 *        CUP  ESC[r;cH                      4 + d(r) + d(c); ESC[rH (column
 *                                                 1) 3 + d(r); ESC[H 3
 *
 *    Relative moves need a known cursor.  After the last column has been
 *    written the cursor is in the "pending wrap" state, which terminals
 *    treat differently (the VT100, xterm and libvterm keep it on the last
 *    column with a flag that the next printable clears, and disagree on
 *    which controls clear the flag; terminals without that deferred wrap,
 *    terminfo's xenl, have already moved to the next line), so the
 *    position becomes unknown and the next move is a CUP.  A bare LF is
 *    never sent: a client whose tty still translates LF to CR LF (netcat
 *    on a cooked terminal) would move to column 1 too; CR LF means the
 *    same on every client.  BS and CR are C0 controls that no tty or
 *    telnet client rewrites.  ESC[;cH (empty row) would save
 *    one byte on row 1 only, and some simple parsers mishandle empty
 *    leading parameters, so CUP always writes its row.
 *
 *  - SGR is sent only when the pen (attributes, foreground, background)
 *    changes, and then only the part that changed, in the shorter of two
 *    forms: incremental (ESC[1m, ESC[38;5;95m, ESC[48;2;12;12;18m: what is
 *    switched on, and each colour that changed) when no attribute has to be
 *    switched off, else a reset that rebuilds the target (ESC[0;4;33m, or
 *    ESC[m for plain).  The attribute "off" codes 22/24/27 are not used:
 *    they save a byte or two, and the VT100 set is only 0, 1, 4, 5, 7,
 *    which simple emulations stop at; nor is 39 (default foreground) for a
 *    seed-look client (COLOR_DEPTH_8), for the same reason.  Colour
 *    clients get 39 and 49 (ECMA-48) when a colour goes back to default.
 *    A space without underline or reverse shows no foreground: it is
 *    printed with whatever foreground the pen has (half-block frames are
 *    mostly such spaces, on their background colours).
 *
 *  - Glyphs: UTF-8 for clients that take it (a whitelist of one-column
 *    code points: Latin-1, arrows, box drawing, block elements, geometric
 *    shapes), else ASCII; everything else is '?'.
 *
 *  - Cost bound: a changed cell costs at most 3 (its glyph) + 44 (the
 *    longest SGR, ESC[0;1;4;7;38;2;255;255;255;48;2;255;255;255m) plus its
 *    move.  The first move into a row is at most a CUP; every later move in
 *    that row is forwards from a known cursor, at most a CUF over g skipped
 *    cells, which is at most 3 bytes per skipped cell.  So a row costs at
 *    most CUP + 47 w, which gives encode_max_bytes().
 *
 * The greedy choice per changed cell is not a global optimum (a move could
 * be cheaper by re-printing cells of other attributes with SGRs between,
 * or by choosing a later move with the following cells in mind), but each
 * step is exact and O(1).  In a walking step of the real renderer at
 * 120x40 about half the bytes are moves, nearly all CUFs over the
 * unchanged stretches between the wall edges that moved.
 *
 * Every append goes through `struct wr`, which checks the room and, once
 * out of room, just records it; the public functions then restore
 * out->len and the term state, so an error never leaves half a frame.
 */
#ifdef ENCODE_SCAN_REF
/* tests/lib/encode_ref.c and bench/encode_ref.c compile this file a second
 * time with ENCODE_SCAN_REF defined: the same encoder as it was before its
 * scan was made faster (cell_equal() for same_cell(), color_reduce() for
 * reduce(), and plan_shift()'s copy loop), under names ending in _ref, so
 * that a test can check that both send the same bytes and the benchmark
 * can time them side by side.  The server never links it. */
#define encode_term_init encode_term_init_ref
#define encode_term_unknown encode_term_unknown_ref
#define encode_max_bytes encode_max_bytes_ref
#define encode_enter encode_enter_ref
#define encode_leave encode_leave_ref
#define encode_clear encode_clear_ref
#define encode_diff encode_diff_ref
#define encode_full encode_full_ref
#endif
#include "encode.h"

#include <stdint.h>
#include <string.h>

#define ESC "\x1b"

/* Synchronized output (DEC private mode 2026): the terminal holds its
 * display while a frame arrives and shows it whole, so a diff that jumps
 * around the screen never appears half-applied (tearing).  A terminal that
 * lacks the mode ignores it, as it must any unknown DEC mode. */
static const char SYNC_ON[] = ESC "[?2026h";
static const char SYNC_OFF[] = ESC "[?2026l";
static const char ENTER[] = ESC "[?1049h" ESC "[?25l" ESC "[m" ESC "[2J" ESC "[H";
static const char CLEAR[] = ESC "[?25l" ESC "[m" ESC "[2J" ESC "[H";
static const char LEAVE[] = ESC "[0m" ESC "[?25h" ESC "[?1049l";

enum {
    SYNC_BYTES = 2 * (sizeof SYNC_ON - 1), /* the wrapper, both halves */
    SGR_MAX = 44,   /* ESC[0;1;4;7;38;2;255;255;255;48;2;255;255;255m */
    GLYPH_MAX = 3,  /* UTF-8 bytes of the widest glyph sent (the BMP) */
    CELL_MAX = SGR_MAX + GLYPH_MAX,
    SHIFT_OP_MAX = 6, /* ESC[999P: an ICH or DCH of up to 999 cells */
    REP_BRIDGE = 4,   /* unchanged cells in a row a REP may take in */
    SEQ_MAX = 48,   /* room for the longest single sequence built below */
    REPLACEMENT = '?',
    REPLACEMENT_NONE = 0x110000 /* no glyph: never equal to one sent */
};

_Static_assert(sizeof(struct cell) == 12, "cells compare as 12 bytes");
_Static_assert(sizeof ENTER - 1 <= ENCODE_SESSION_MAX, "enter fits");
_Static_assert(sizeof CLEAR - 1 <= ENCODE_SESSION_MAX, "clear fits");
_Static_assert(sizeof LEAVE - 1 <= ENCODE_SESSION_MAX, "leave fits");
_Static_assert(SGR_MAX < SEQ_MAX, "an SGR fits a sequence buffer");

/* --- bounded writer ---------------------------------------------------- */

struct wr {
    unsigned char *p, *end;
    bool full; /* something did not fit: the whole call fails */
};

static struct wr wr_over(struct buf *out)
{
    struct wr w = {NULL, NULL, false};
    if (out->data) { /* no arithmetic on a NULL buffer (cap 0) */
        w.p = out->data + out->len;
        w.end = out->data + out->cap;
    }
    return w;
}

static inline void wr_put(struct wr *w, const void *s, size_t n)
{
    if (n == 0)
        return;
    if ((size_t)(w->end - w->p) < n) {
        w->full = true;
        return;
    }
    const unsigned char *b = s; /* sequences are short: no memcpy call */
    for (size_t i = 0; i < n; i++)
        w->p[i] = b[i];
    w->p += n;
}

static inline void wr_byte(struct wr *w, char c)
{
    if (w->p == w->end) {
        w->full = true;
        return;
    }
    *w->p++ = (unsigned char)c;
}

/* Finish a call: commit the bytes, or undo everything. */
static int wr_done(struct wr *w, struct buf *out, struct term *t,
                   const struct term *saved)
{
    if (w->full) {
        *t = *saved;
        return -1;
    }
    if (w->p)
        out->len = (size_t)(w->p - out->data);
    return 0;
}

/* --- numbers and sequences ---------------------------------------------- */

static int ndigits(int n)
{
    return n < 10 ? 1 : n < 100 ? 2 : n < 1000 ? 3 : n < 10000 ? 4 : 5;
}

/* Write n >= 0 in decimal at s; returns the digit count. */
static int dec(char *s, int n)
{
    int k = ndigits(n);
    for (int i = k - 1; i >= 0; i--) {
        s[i] = (char)('0' + n % 10);
        n /= 10;
    }
    return k;
}

/* ESC [ n final, the count omitted when 1 (CUF/CUB/CUU/CUD). */
static int count_cost(int n)
{
    return n == 1 ? 3 : 3 + ndigits(n);
}

static int count_build(char *s, int n, char final)
{
    int k = 0;
    s[k++] = '\x1b';
    s[k++] = '[';
    if (n != 1)
        k += dec(s + k, n);
    s[k++] = final;
    return k;
}

/* CUP to cell (r, c): ESC[H, ESC[rH or ESC[r;cH, 1-based on the wire. */
static int cup_cost(int r, int c)
{
    if (c == 0)
        return r == 0 ? 3 : 3 + ndigits(r + 1);
    return 4 + ndigits(r + 1) + ndigits(c + 1);
}

static int cup_build(char *s, int r, int c)
{
    int k = 0;
    s[k++] = '\x1b';
    s[k++] = '[';
    if (r > 0 || c > 0)
        k += dec(s + k, r + 1);
    if (c > 0) {
        s[k++] = ';';
        k += dec(s + k, c + 1);
    }
    s[k++] = 'H';
    return k;
}

/* --- glyphs --------------------------------------------------------------- */

/* Code points every terminal that takes UTF-8 shows in one column: the
 * printable Latin-1 supplement (without the soft hyphen), arrows, box
 * drawing, block elements, geometric shapes. */
static bool one_column(uint32_t c)
{
    return (c >= 0xa0 && c <= 0xff && c != 0xad) ||
           (c >= 0x2190 && c <= 0x21ff) || (c >= 0x2500 && c <= 0x25ff);
}

/* The code point that is sent for glyph c to a terminal with caps. */
static inline uint32_t sendable(const struct encode_caps *caps, uint32_t c)
{
    if (c >= 0x20 && c < 0x7f)
        return c;
    return caps->utf8 && one_column(c) ? c : REPLACEMENT;
}

/* UTF-8 bytes of a sendable code point. */
static inline int glyph_len(uint32_t c)
{
    return c < 0x80 ? 1 : c < 0x800 ? 2 : 3;
}

static inline void wr_glyph(struct wr *w, uint32_t c)
{
    if (c < 0x80) {
        wr_byte(w, (char)c);
        return;
    }
    char s[3];
    int n = 0;
    if (c < 0x800) {
        s[n++] = (char)(0xc0 | c >> 6);
    } else {
        s[n++] = (char)(0xe0 | c >> 12);
        s[n++] = (char)(0x80 | (c >> 6 & 0x3f));
    }
    s[n++] = (char)(0x80 | (c & 0x3f));
    wr_put(w, s, (size_t)n);
}

/* --- pens ------------------------------------------------------------------ */

/* What a cell needs the terminal's SGR state to be. */
struct pen {
    int attr;          /* ATTR_* */
    uint32_t fg, bg;   /* as the terminal shows them (reduced) */
};

static inline bool pen_known(const struct term *t)
{
    return t->attr >= 0;
}

static inline bool pen_equal(const struct term *t, struct pen p)
{
    return t->attr == p.attr && t->fg == p.fg && t->bg == p.bg;
}

/* The pen that prints cell c as it should look, as near to the terminal's
 * current pen as possible: a space without underline or reverse shows no
 * foreground (and no boldness), so it keeps the current ones. */
#ifdef ENCODE_SCAN_REF
#define reduce color_reduce
#else
/* color_reduce() (frame.h), without the call for the colours that stay as
 * they are: the default, and a palette index on a terminal with 256 or
 * more (nearly every cell of every look). */
static inline uint32_t reduce(uint32_t c, enum color_depth d)
{
    if (c == COLOR_DEFAULT ||
        (d >= COLOR_DEPTH_256 && color_kind(c) == COLOR_KIND_INDEX))
        return c;
    return color_reduce(c, d);
}
#endif
static inline struct pen pen_of(const struct term *t, const struct cell *c,
                                uint32_t glyph)
{
    struct pen p = {(int)cell_attr(c), reduce(c->fg, t->caps.depth),
                    reduce(c->bg, t->caps.depth)};
    if (glyph == ' ' && !(p.attr & (ATTR_UNDERLINE | ATTR_REVERSE)) &&
        pen_known(t)) {
        p.fg = t->fg;
        p.attr = (p.attr & ~ATTR_BOLD) | (t->attr & ATTR_BOLD);
    }
    return p;
}

/* Append the SGR parameter of colour c (as fg, or bg) at s. */
static int colour_param(char *s, uint32_t c, bool bg)
{
    int k = 0;
    switch (color_kind(c)) {
    case COLOR_KIND_INDEX: {
        int i = color_index(c);
        if (i < 8) {
            s[k++] = bg ? '4' : '3';
            s[k++] = (char)('0' + i);
        } else if (i < 16) {
            if (bg) {
                s[k++] = '1';
                s[k++] = '0';
            } else {
                s[k++] = '9';
            }
            s[k++] = (char)('0' + i - 8);
        } else {
            s[k++] = bg ? '4' : '3';
            s[k++] = '8';
            s[k++] = ';';
            s[k++] = '5';
            s[k++] = ';';
            k += dec(s + k, i);
        }
        break;
    }
    case COLOR_KIND_RGB:
        s[k++] = bg ? '4' : '3';
        s[k++] = '8';
        s[k++] = ';';
        s[k++] = '2';
        s[k++] = ';';
        k += dec(s + k, color_r(c));
        s[k++] = ';';
        k += dec(s + k, color_g(c));
        s[k++] = ';';
        k += dec(s + k, color_b(c));
        break;
    default: /* back to the terminal's own colour */
        s[k++] = bg ? '4' : '3';
        s[k++] = '9';
        break;
    }
    return k;
}

/* The flags of attr, each as a parameter: ";1;4;7" style, `first` says
 * whether a separator is still missing.  Returns the length. */
static int flag_params(char *s, int on, bool *first)
{
    static const struct {
        int bit;
        char code;
    } flag[] = {{ATTR_BOLD, '1'}, {ATTR_UNDERLINE, '4'}, {ATTR_REVERSE, '7'}};
    int k = 0;
    for (size_t i = 0; i < sizeof flag / sizeof flag[0]; i++) {
        if (on & flag[i].bit) {
            if (!*first)
                s[k++] = ';';
            s[k++] = flag[i].code;
            *first = false;
        }
    }
    return k;
}

/* The reset form of SGR for pen p: ESC[0;flags;fg;bgm, or ESC[m. */
static int sgr_reset(const struct pen *p, char *s)
{
    int k = 0;
    s[k++] = '\x1b';
    s[k++] = '[';
    if (p->attr == 0 && p->fg == COLOR_DEFAULT && p->bg == COLOR_DEFAULT) {
        s[k++] = 'm'; /* ESC[m == ESC[0m */
        return k;
    }
    s[k++] = '0';
    bool first = false;
    k += flag_params(s + k, p->attr, &first);
    if (p->fg != COLOR_DEFAULT) {
        s[k++] = ';';
        k += colour_param(s + k, p->fg, false);
    }
    if (p->bg != COLOR_DEFAULT) {
        s[k++] = ';';
        k += colour_param(s + k, p->bg, true);
    }
    s[k++] = 'm';
    return k;
}

/* The SGR that takes terminal t to pen p, written at s; its length, 0 if
 * the pen is already right.  (The pen by pointer: passed by value, a pen
 * the caller had just built went through the stack as two 4-byte stores
 * read back as one 8-byte load, a store-forwarding stall on every call.) */
static int sgr_build(const struct term *t, const struct pen *p, char *s)
{
    if (pen_equal(t, *p))
        return 0;
    /* Incremental, when nothing has to be switched off (and, for a seed
     * client, no colour goes back to default: no 39/49 there). */
    bool incremental = pen_known(t) && !(t->attr & ~p->attr);
    if (incremental && t->caps.depth == COLOR_DEPTH_8 &&
        ((t->fg != p->fg && p->fg == COLOR_DEFAULT) ||
         (t->bg != p->bg && p->bg == COLOR_DEFAULT)))
        incremental = false;
    if (!incremental)
        return sgr_reset(p, s);
    int k = 0;
    bool first = true;
    s[k++] = '\x1b';
    s[k++] = '[';
    k += flag_params(s + k, p->attr & ~t->attr, &first);
    if (p->fg != t->fg) {
        if (!first)
            s[k++] = ';';
        k += colour_param(s + k, p->fg, false);
        first = false;
    }
    if (p->bg != t->bg) {
        if (!first)
            s[k++] = ';';
        k += colour_param(s + k, p->bg, true);
    }
    s[k++] = 'm';
    /* The reset form may still be shorter (many colours back to default). */
    char r[SEQ_MAX];
    int n = sgr_reset(p, r);
    if (n < k) {
        memcpy(s, r, (size_t)n);
        return n;
    }
    return k;
}

static inline void set_pen(struct term *t, struct pen p)
{
    t->attr = p.attr;
    t->fg = p.fg;
    t->bg = p.bg;
}

/* --- cells ---------------------------------------------------------------- */

#ifdef ENCODE_SCAN_REF
#define same_cell cell_equal
#else
/* cell_equal() without its branches: the loops below that compare cells
 * (shifted rows above all) meet equal and unequal ones in no order a branch
 * predictor can learn, and three compares cost less than a mispredicted
 * branch. */
static inline bool same_cell(const struct cell *a, const struct cell *b)
{
    return ((a->ch ^ b->ch) | (a->fg ^ b->fg) | (a->bg ^ b->bg)) == 0;
}
#endif

/* Are the STEP cells at a and b the same bytes?  memcmp(a, b, 48) == 0,
 * inline: six 8-byte words each, XORed and ORed (struct cell is three
 * uint32_t, no padding, so equal bytes are equal cells); a call to the
 * library's memcmp for 48 bytes cost more than the compare. */
enum { STEP = 4, STEP_WORDS = STEP * sizeof(struct cell) / sizeof(uint64_t) };
_Static_assert(STEP * sizeof(struct cell) == STEP_WORDS * sizeof(uint64_t),
               "STEP cells are whole 8-byte words");
static inline uint64_t word_diff(const struct cell *a, const struct cell *b,
                                 size_t i)
{
    uint64_t x, y;
    memcpy(&x, (const char *)a + i * sizeof x, sizeof x);
    memcpy(&y, (const char *)b + i * sizeof y, sizeof y);
    return x ^ y;
}

static inline bool cells_same(const struct cell *a, const struct cell *b)
{
    _Static_assert(STEP_WORDS == 6, "cells_same() compares six words");
    return (word_diff(a, b, 0) | word_diff(a, b, 1) | word_diff(a, b, 2) |
            word_diff(a, b, 3) | word_diff(a, b, 4) | word_diff(a, b, 5)) == 0;
}

/* The first column >= c where rows a and b differ, or w.  Compares four
 * cells (48 bytes) at a time: in a changed row of a typical frame most
 * cells are still equal. */
static int next_change(const struct cell *a, const struct cell *b, int c,
                       int w)
{
    while (c + STEP <= w && cells_same(a + c, b + c))
        c += STEP;
    while (c < w && cell_equal(&a[c], &b[c]))
        c++;
    return c;
}

/* Do cells [from, to) of row all print right with the terminal's pen?  If
 * so, *bytes is what their glyphs cost. */
static bool run_prints(const struct term *t, const struct cell *row,
                       int from, int to, int *bytes)
{
    int n = 0;
    for (int i = from; i < to; i++) {
        uint32_t g = sendable(&t->caps, cell_ch(&row[i]));
        if (!pen_equal(t, pen_of(t, &row[i], g)))
            return false;
        n += glyph_len(g);
    }
    *bytes = n;
    return true;
}

/* --- movement planning ----------------------------------------------------- */

/* Plans are small values returned in registers: the planner runs once per
 * run of changed cells, and copying plan structs through memory (byte
 * stores, then wide loads) cost more than the planning itself.  The one
 * exception is plan_move(), which hands its plan to emit_move() through
 * memory: returned in registers, the struct was assembled on the stack
 * with narrow stores and read back with wide loads, a store-forwarding
 * stall on every move; written to *out, emit_move() reads it field by
 * field.  Pens go by pointer for the same reason. */

enum hkind { H_NONE, H_CUF, H_CUB, H_BS, H_REPRINT };

/* The horizontal part of a move, within the target row. */
struct hmove {
    int16_t cost;      /* bytes, SGR excluded */
    int16_t n;         /* CUF/CUB count, or cells re-printed before target */
    uint8_t kind;      /* enum hkind */
    bool cr;           /* a CR first (then n counts from column 0) */
    bool sgr_first;    /* the re-printed cells have the target's pen, so
                        * SGR goes before them */
};

enum vkind { V_NONE, V_CUU, V_CUD, V_CRLF, V_CUP };

/* A whole move: a vertical part (or a CUP, which is all of it), then the
 * horizontal part. */
struct plan {
    struct hmove h;
    int16_t cost;      /* bytes of the whole move, SGR excluded */
    int16_t vn;        /* CUU/CUD count, or CR LF pairs */
    uint8_t vkind;     /* enum vkind */
};

static struct hmove hmove_of(int cost, int kind, int n)
{
    struct hmove m = {(int16_t)cost, (int16_t)n, (uint8_t)kind, false, false};
    return m;
}

/* Forwards from column `from` to `to` > from on this row; t holds the
 * current pen (maybe unknown), target the pen of the target cell. */
static struct hmove plan_forward(const struct term *t, const struct cell *row,
                                 int from, int to, const struct pen *target)
{
    int g = to - from, bytes;
    struct hmove m = hmove_of(count_cost(g), H_CUF, g);
    if (g < m.cost) { /* re-printing costs at least a byte a cell */
        if (pen_known(t) && run_prints(t, row, from, to, &bytes)) {
            if (bytes < m.cost)
                m = hmove_of(bytes, H_REPRINT, g);
        } else if (!pen_equal(t, *target)) {
            struct term as = *t;
            set_pen(&as, *target);
            if (run_prints(&as, row, from, to, &bytes) && bytes < m.cost) {
                m = hmove_of(bytes, H_REPRINT, g);
                m.sgr_first = true;
            }
        }
    }
    return m;
}

/* Any horizontal move on this row from a known column. */
static struct hmove plan_horiz(const struct term *t, const struct cell *row,
                               int from, int to, const struct pen *target)
{
    if (to == from)
        return hmove_of(0, H_NONE, 0);
    if (to > from)
        return plan_forward(t, row, from, to, target);
    struct hmove cr = hmove_of(1, H_NONE, 0); /* CR: cheaper than any CUB */
    cr.cr = true;
    if (to == 0)
        return cr;
    int k = from - to;
    struct hmove back = k < count_cost(k) ? hmove_of(k, H_BS, k)
                                          : hmove_of(count_cost(k), H_CUB, k);
    struct hmove fwd = plan_forward(t, row, 0, to, target);
    if (1 + fwd.cost < back.cost) {
        fwd.cost = (int16_t)(fwd.cost + 1);
        fwd.cr = true;
        return fwd;
    }
    return back;
}

static struct plan plan_of(int vkind, int vn, int vcost, struct hmove h)
{
    struct plan p = {h, (int16_t)(vcost + h.cost), (int16_t)vn,
                     (uint8_t)vkind};
    return p;
}

/* The cheapest way from the cursor in *t to cell (r, c), into *out. */
static void plan_move(const struct term *t, const struct cell *row, int r,
                      int c, const struct pen *target, struct plan *out)
{
    struct plan best = plan_of(V_CUP, 0, cup_cost(r, c),
                               hmove_of(0, H_NONE, 0));
    if (t->row < 0) {
        *out = best;
        return;
    }
    struct plan p;
    if (r == t->row) {
        p = plan_of(V_NONE, 0, 0, plan_horiz(t, row, t->col, c, target));
    } else if (r > t->row) {
        int k = r - t->row;
        p = plan_of(V_CUD, k, count_cost(k),
                    plan_horiz(t, row, t->col, c, target));
        if (2 * k < p.cost) {
            struct plan q = plan_of(V_CRLF, k, 2 * k,
                                    plan_horiz(t, row, 0, c, target));
            if (q.cost < p.cost)
                p = q;
        }
    } else {
        int k = t->row - r;
        p = plan_of(V_CUU, k, count_cost(k),
                    plan_horiz(t, row, t->col, c, target));
    }
    *out = p.cost < best.cost ? p : best;
}

static void emit_move(struct wr *w, const struct term *t,
                      const struct plan *p, const struct cell *row, int r,
                      int c, const char *sgr, int sgrn)
{
    char s[SEQ_MAX];
    switch (p->vkind) {
    case V_CUP:
        wr_put(w, s, (size_t)cup_build(s, r, c));
        break;
    case V_CUU:
        wr_put(w, s, (size_t)count_build(s, p->vn, 'A'));
        break;
    case V_CUD:
        wr_put(w, s, (size_t)count_build(s, p->vn, 'B'));
        break;
    case V_CRLF:
        for (int i = 0; i < p->vn; i++)
            wr_put(w, "\r\n", 2);
        break;
    default:
        break;
    }
    if (p->h.cr)
        wr_byte(w, '\r');
    if (p->h.sgr_first)
        wr_put(w, sgr, (size_t)sgrn);
    switch (p->h.kind) {
    case H_CUF:
        wr_put(w, s, (size_t)count_build(s, p->h.n, 'C'));
        break;
    case H_CUB:
        wr_put(w, s, (size_t)count_build(s, p->h.n, 'D'));
        break;
    case H_BS:
        for (int i = 0; i < p->h.n; i++)
            wr_byte(w, '\b');
        break;
    case H_REPRINT:
        for (int i = c - p->h.n; i < c; i++)
            wr_glyph(w, sendable(&t->caps, cell_ch(&row[i])));
        break;
    default:
        break;
    }
    if (!p->h.sgr_first)
        wr_put(w, sgr, (size_t)sgrn);
}

/* After writing column c of a row `width` wide: a write in the last column
 * leaves the cursor in the pending-wrap state, position unknown. */
static inline void advance(struct term *t, int r, int c, int width)
{
    if (c == width - 1) {
        t->row = TERM_UNKNOWN;
        t->col = TERM_UNKNOWN;
    } else {
        t->row = r;
        t->col = c + 1;
    }
}

/* Move to cell (r, c) of a row `width` wide, set its pen, print it, and
 * track where that leaves the terminal. */
static void emit_cell(struct wr *w, struct term *t, const struct cell *row,
                      int r, int c, int width)
{
    uint32_t g = sendable(&t->caps, cell_ch(&row[c]));
    struct pen p = pen_of(t, &row[c], g);
    char sgr[SEQ_MAX];
    int sgrn = sgr_build(t, &p, sgr);
    if (t->row != r || t->col != c) {
        struct plan pl;
        plan_move(t, row, r, c, &p, &pl);
        emit_move(w, t, &pl, row, r, c, sgr, sgrn);
    } else if (sgrn) {
        wr_put(w, sgr, (size_t)sgrn);
    }
    wr_glyph(w, g);
    set_pen(t, p);
    advance(t, r, c, width);
}

/* --- rows ----------------------------------------------------------------- */

/* Must cell x of a row be written?  It differs from what the screen shows
 * (ref), or lies in [f0, f1), cells a shift left blank in a colour that
 * is not known. */
static inline bool to_write(const struct cell *ref, const struct cell *nr,
                            int x, int f0, int f1)
{
    return (x >= f0 && x < f1) || !cell_equal(&ref[x], &nr[x]);
}

/* The first column in [c, end) to write, or end. */
static inline int next_write(const struct cell *ref, const struct cell *nr,
                             int c, int end, int f0, int f1)
{
    if (c >= f0 && c < f1)
        return c;
    int n = next_change(ref, nr, c, end);
    return c < f0 && f0 < n ? f0 : n;
}

/* ESC[nb: REP n. */
static inline int rep_cost(int n)
{
    return 3 + ndigits(n);
}

/* Write the cells of columns [c, end) of row r that must be written (see
 * to_write), left to right.  A run of such cells that print with one pen
 * is copied in a tight loop: only its first cell needs a move or an SGR.
 * Within it, with REP, a stretch of cells equal to the one just printed
 * (it may take in unchanged equal cells between changed ones) is one REP
 * when that is shorter; never up to the last column, whose write leaves
 * the cursor in the pending-wrap state (emit_cell() handles it), nor up
 * to the column before it (see rep_end). */
static void encode_row(struct wr *wr, struct term *t, const struct cell *ref,
                       const struct cell *nr, int r, int w, int c, int end,
                       int f0, int f1)
{
    const int last = end < w - 1 ? end : w - 1; /* tight loop stops here */
    /* and a REP before the last column: libvterm (0.1.4) enters the
     * pending-wrap state when a REP leaves the cursor there */
    const int rep_end = end < w - 2 ? end : w - 2;
    c = next_write(ref, nr, c, end, f0, f1);
    while (c < end) {
        emit_cell(wr, t, nr, r, c, w);
        uint32_t prev_glyph = sendable(&t->caps, cell_ch(&nr[c]));
        int e = ++c;
        while (e < last) {
            /* an unchanged cell may start a REP that reaches changed ones */
            bool must = to_write(ref, nr, e, f0, f1);
            bool rep = t->caps.rep && e < rep_end;
            if (!must && !rep)
                break;
            uint32_t g = sendable(&t->caps, cell_ch(&nr[e]));
            if (!pen_equal(t, pen_of(t, &nr[e], g)))
                break;
            if (rep && g == prev_glyph) {
                int f = e + 1, idle = must ? 0 : 1;
                while (f < rep_end && idle <= REP_BRIDGE &&
                       sendable(&t->caps, cell_ch(&nr[f])) == g &&
                       pen_equal(t, pen_of(t, &nr[f], g))) {
                    idle = to_write(ref, nr, f, f0, f1) ? 0 : idle + 1;
                    f++;
                }
                while (f > e && !to_write(ref, nr, f - 1, f0, f1))
                    f--; /* no unchanged cells at its end */
                int k = f - e;
                if (k > 0 && rep_cost(k) < k * glyph_len(g)) {
                    char s[SEQ_MAX];
                    wr_put(wr, s, (size_t)count_build(s, k, 'b'));
                    /* a REP right after a REP is not one terminals
                     * agree on: the next glyph differs or the run ends */
                    prev_glyph = REPLACEMENT_NONE;
                    e = f;
                    continue;
                }
            }
            if (!must)
                break;
            wr_glyph(wr, g);
            prev_glyph = g;
            e++;
        }
        if (e > c) {
            t->col = e;
            c = e;
        }
        c = next_write(ref, nr, c, end, f0, f1);
    }
}

/*
 * Row shifts (ICH/DCH).  When a player turns or strafes, the content of a
 * row moves sideways: next[x] == prev[x + s] over most of it.  A DCH of s
 * at column `at` (s > 0), or an ICH of -s (s < 0), makes the screen show
 * prev shifted so from `at` to the end of the row, with s blank cells at
 * the row's end (DCH) or at `at` (ICH), and then only the cells that still
 * differ are written.
 *
 * The blanks: a terminal fills them with spaces in the background colour
 * of the pen (back-colour erase) or in the default background, and
 * terminals differ in which; with the pen's background the default and
 * neither underline nor reverse on, all of them show a plain space there.
 * Otherwise the blanks count as unknown: they are written whatever they
 * should show.
 *
 * Which s: shift_estimate() tries every s up to SHIFT_MAX on a few probe
 * rows, on a sample of their columns, once per frame (a turn moves every
 * row by about the same amount), and gives up on the frame unless a shift
 * matches clearly more than none; plan_shift() then decides per row, from
 * a rough cost in bytes (cells to write and the runs they form, the op
 * itself), whether a shift by s - 1, s or s + 1 pays, and which.
 */
enum {
    SHIFT_MIN_W = 16,     /* narrower frames are not worth it, cells */
    SHIFT_MAX = 64,       /* largest shift tried, cells (and at most w/8:
                           * a turn of 120 degrees/s moves a 120-column
                           * view 8 columns a tick at 30 Hz) */
    SHIFT_PROBES = 3,     /* probe rows of the estimate */
    SHIFT_SAMPLE = 4,     /* the estimate compares every 4th column */
    SHIFT_GAIN = 64,      /* ... and needs 1/64 of its samples more to
                           * match than without a shift */
    SHIFT_MATCH = 4,      /* equal cells in a row that mark where a shifted
                           * stretch starts */
    COST_CELL = 2,        /* rough bytes of a written cell (glyph, a share
                           * of SGRs) */
    COST_RUN = 5          /* rough bytes of a move to a run of writes */
};

/* Matches of next[x] == prev[x + s] over sampled columns of row y. */
static int shift_matches(const struct frame *prev, const struct frame *next,
                         int y, int s)
{
    const struct cell *pr = prev->cells + (size_t)y * (size_t)prev->w;
    const struct cell *nr = next->cells + (size_t)y * (size_t)next->w;
    int x0 = s < 0 ? -s : 0, x1 = s > 0 ? next->w - s : next->w, m = 0;
    for (int x = x0; x < x1; x += SHIFT_SAMPLE)
        m += same_cell(&nr[x], &pr[x + s]);
    return m;
}

/* The shift s (next[x] == prev[x + s]) that matches the most sampled
 * cells of a few changed rows near the middle, if it beats no shift; else
 * 0. */
static int shift_estimate(const struct frame *prev, const struct frame *next)
{
    const int w = next->w, h = next->h;
    if (w < SHIFT_MIN_W)
        return 0;
    int smax = w / 8 < SHIFT_MAX ? w / 8 : SHIFT_MAX;
    int rows[SHIFT_PROBES], nrows = 0;
    const size_t row_bytes = (size_t)w * sizeof *next->cells;
    for (int i = 0; i < h && nrows < SHIFT_PROBES; i++) {
        /* from the middle outwards, every h/8th row */
        int step = h / 8 > 1 ? h / 8 : 1, k = (i + 1) / 2 * step;
        int y = h / 2 + (i & 1 ? -k : k);
        if (y < 0 || y >= h)
            continue;
        if (memcmp(prev->cells + (size_t)y * (size_t)w,
                   next->cells + (size_t)y * (size_t)w, row_bytes) != 0)
            rows[nrows++] = y;
    }
    int best = 0, best_m = 0, none_m, samples = nrows * (w / SHIFT_SAMPLE);
    for (int i = 0; i < nrows; i++)
        best_m += shift_matches(prev, next, rows[i], 0);
    none_m = best_m;
    for (int d = 1; d <= smax; d++)
        for (int sign = -1; sign <= 1; sign += 2) {
            int m = 0;
            for (int i = 0; i < nrows; i++)
                m += shift_matches(prev, next, rows[i], sign * d);
            if (m > best_m) {
                best_m = m;
                best = sign * d;
            }
        }
    /* a shift that matches only a few more samples than none (walking:
     * the two halves of the view move apart) is not worth a try per row */
    return best_m - none_m >= 1 + samples / SHIFT_GAIN ? best : 0;
}

/* A row's shift: n cells at column `at`, DCH for n > 0, ICH of -n for
 * n < 0, none for 0; it leaves blanks in [blank0, blank1). */
struct shift {
    int n, at, blank0, blank1;
};

/* Do blanks made now show a plain space on every terminal? */
static inline bool blanks_plain(const struct term *t)
{
    return pen_known(t) && t->bg == COLOR_DEFAULT &&
           !(t->attr & (ATTR_UNDERLINE | ATTR_REVERSE));
}

/* Rough bytes of writing columns [c, w) of nr over ref (see COST_*). */
static int row_cost(const struct cell *ref, const struct cell *nr, int c,
                    int w, int f0, int f1)
{
    int cost = 0, gap = 4;
    for (int x = c; x < w; x++) {
        if (to_write(ref, nr, x, f0, f1)) {
            cost += COST_CELL + (gap > 3 ? COST_RUN : gap);
            gap = 0;
        } else {
            gap++;
        }
    }
    return cost;
}

/* Rough bytes of writing columns [at, w) of nr over row pr shifted by s
 * at `at` (see plan_shift), the blanks [b0, b1) written whatever unless
 * they show plain spaces. */
static int shifted_cost(const struct cell *pr, const struct cell *nr, int at,
                        int w, int s, int b0, int b1, bool plain)
{
    const struct cell blank = cell_make(' ', 0, COLOR_DEFAULT, COLOR_DEFAULT);
    int cost = 0, gap = 4;
    for (int x = at; x < w; x++) {
        bool in_blank = x >= b0 && x < b1;
        bool write = in_blank ? !plain || !same_cell(&blank, &nr[x])
                              : !same_cell(&pr[x + s], &nr[x]);
        if (write) {
            cost += COST_CELL + (gap > 3 ? COST_RUN : gap);
            gap = 0;
        } else {
            gap++;
        }
    }
    return cost;
}

/* The shift of row pr by s: where it starts (at) and its blanks, or none
 * if no stretch of the row matches it. */
static struct shift shift_at(const struct cell *pr, const struct cell *nr,
                             int w, int s, int first)
{
    struct shift none = {0, w, w, w};
    /* where the shifted stretch starts: SHIFT_MATCH cells in a row with
     * next[x] == prev[x + s] */
    int x = first, run = 0;
    for (; x < w && run < SHIFT_MATCH; x++) {
        int src = x + s;
        run = src >= 0 && src < w && same_cell(&nr[x], &pr[src]) ? run + 1
                                                                  : 0;
    }
    if (run < SHIFT_MATCH)
        return none;
    x -= SHIFT_MATCH;
    int at = s > 0 ? x : x + s;
    if (at < first)
        at = first;
    int n = s > 0 ? s : -s;
    if (n >= w - at - SHIFT_MATCH)
        return none;
    struct shift sh = {s, at, s > 0 ? w - n : at, s > 0 ? w : at + n};
    return sh;
}

/* Whether shifting row pr by about s (s - 1, s or s + 1: a turn moves the
 * middle of the view further than its sides) pays, and by which, from
 * where; if so, what the row shows after the shift goes to out[at..w-1]:
 * prev[x + s] where the shift brings it, blanks elsewhere. */
static struct shift plan_shift(const struct term *t, const struct cell *pr,
                               const struct cell *nr, int w, int s,
                               struct cell *out)
{
    struct shift best = {0, w, w, w};
    int first = next_change(pr, nr, 0, w);
    /* a quick look first, as shift_estimate() does: a row where the shift
     * matches no more sampled cells than none is left as it is */
    int with_s = 0, without = 0;
    for (int x = first; x < w; x += SHIFT_SAMPLE) {
        without += same_cell(&nr[x], &pr[x]);
        with_s += x + s >= 0 && x + s < w && same_cell(&nr[x], &pr[x + s]);
    }
    if (with_s <= without)
        return best;
    bool plain = blanks_plain(t);
    int best_cost = -1;
    for (int d = -1; d <= 1; d++) {
        int c = s + d;
        if (c == 0)
            continue;
        struct shift sh = shift_at(pr, nr, w, c, first);
        if (sh.n == 0)
            continue;
        int cost = rep_cost(c > 0 ? c : -c) +
                   shifted_cost(pr, nr, sh.at, w, c, sh.blank0, sh.blank1,
                                plain);
        if (best_cost < 0 || cost < best_cost) {
            best = sh;
            best_cost = cost;
        }
    }
    if (best.n == 0 ||
        best_cost >= row_cost(pr, nr, best.at, w, w, w))
        return (struct shift){0, w, w, w};
    const struct cell blank = cell_make(' ', 0, COLOR_DEFAULT, COLOR_DEFAULT);
#ifdef ENCODE_SCAN_REF
    for (int i = best.at; i < w; i++)
        out[i] = i >= best.blank0 && i < best.blank1 ? blank : pr[i + best.n];
#else
    /* the same: a copy each side of the blanks, which end the row for a
     * DCH and start the shifted part for an ICH (so one side is empty, and
     * its source may lie outside the row: not even formed) */
    if (best.blank0 > best.at)
        memcpy(out + best.at, pr + best.at + best.n,
               (size_t)(best.blank0 - best.at) * sizeof *out);
    for (int i = best.blank0; i < best.blank1; i++)
        out[i] = blank;
    if (w > best.blank1)
        memcpy(out + best.blank1, pr + best.blank1 + best.n,
               (size_t)(w - best.blank1) * sizeof *out);
#endif
    return best;
}

/* Move to (r, sh.at) and send the ICH or DCH.  Returns whether its
 * blanks show plain spaces (else they must be written). */
static bool emit_shift(struct wr *w, struct term *t, const struct cell *row,
                       int r, struct shift sh)
{
    if (t->row != r || t->col != sh.at) {
        struct pen keep = {t->attr, t->fg, t->bg};
        struct plan pl;
        plan_move(t, row, r, sh.at, &keep, &pl);
        emit_move(w, t, &pl, row, r, sh.at, NULL, 0);
    }
    char s[SEQ_MAX];
    wr_put(w, s, (size_t)count_build(s, sh.n > 0 ? sh.n : -sh.n,
                                     sh.n > 0 ? 'P' : '@'));
    t->row = r;
    t->col = sh.at;
    return blanks_plain(t);
}

/* Forget what cannot be right for a w x h screen. */
static void term_sanitize(struct term *t, int w, int h)
{
    if (t->row < 0 || t->col < 0 || t->row >= h || t->col >= w) {
        t->row = TERM_UNKNOWN;
        t->col = TERM_UNKNOWN;
    }
    if (t->attr < 0 || t->attr > ATTR_MASK)
        t->attr = TERM_UNKNOWN;
}

static bool size_ok(int w, int h)
{
    return w >= 1 && h >= 1 && w <= FRAME_SIDE_MAX && h <= FRAME_SIDE_MAX;
}

/* --- public ------------------------------------------------------------------ */

void encode_term_init(struct term *t, struct encode_caps caps)
{
    t->caps = caps;
    encode_term_unknown(t);
}

void encode_term_unknown(struct term *t)
{
    t->row = TERM_UNKNOWN;
    t->col = TERM_UNKNOWN;
    t->attr = TERM_UNKNOWN;
    t->fg = t->bg = COLOR_DEFAULT;
}

size_t encode_max_bytes(int w, int h)
{
    if (!size_ok(w, h))
        return 0;
    size_t row_move = (size_t)(4 + ndigits(h) + ndigits(w)); /* worst CUP */
    return ENCODE_SESSION_MAX + SYNC_BYTES +
           (size_t)h * (row_move + SHIFT_OP_MAX + (size_t)w * CELL_MAX);
}

/* Append a session sequence; afterwards the cursor is at cell (pos, pos)
 * (0: home, or TERM_UNKNOWN) and the pen is plain. */
static int put_session(struct term *t, struct buf *out, const char *s,
                       size_t n, int pos)
{
    if (buf_put(out, s, n) < 0)
        return -1;
    t->row = pos;
    t->col = pos;
    t->attr = 0;
    t->fg = t->bg = COLOR_DEFAULT;
    return 0;
}

int encode_enter(struct term *t, struct buf *out)
{
    return put_session(t, out, ENTER, sizeof ENTER - 1, 0);
}

int encode_clear(struct term *t, struct buf *out)
{
    return put_session(t, out, CLEAR, sizeof CLEAR - 1, 0);
}

int encode_leave(struct term *t, struct buf *out)
{
    return put_session(t, out, LEAVE, sizeof LEAVE - 1, TERM_UNKNOWN);
}

int encode_diff(struct term *t, const struct frame *prev,
                const struct frame *next, struct buf *out)
{
    if (prev->w != next->w || prev->h != next->h)
        return -2;
    if (frame_equal(prev, next))
        return 0;
    const struct term saved = *t;
    const int w = next->w, h = next->h;
    const size_t row_bytes = (size_t)w * sizeof *next->cells;
    struct wr wr = wr_over(out);
    term_sanitize(t, w, h);
    int s = t->caps.ich_dch ? shift_estimate(prev, next) : 0;
    struct cell shifted[FRAME_SIDE_MAX]; /* a row as a shift leaves it */
    wr_put(&wr, SYNC_ON, sizeof SYNC_ON - 1);
    for (int r = 0; r < h && !wr.full; r++) {
        const struct cell *pr = prev->cells + (size_t)r * (size_t)w;
        const struct cell *nr = next->cells + (size_t)r * (size_t)w;
        if (memcmp(pr, nr, row_bytes) == 0)
            continue;
        struct shift sh = {0, w, w, w};
        if (s != 0)
            sh = plan_shift(t, pr, nr, w, s, shifted);
        if (sh.n == 0) {
            encode_row(&wr, t, pr, nr, r, w, 0, w, w, w);
            continue;
        }
        /* The changed cells before the shift, the shift, the rest over
         * what the shift leaves. */
        encode_row(&wr, t, pr, nr, r, w, 0, sh.at, w, w);
        if (emit_shift(&wr, t, nr, r, sh))
            sh.blank0 = sh.blank1 = w;
        encode_row(&wr, t, shifted, nr, r, w, sh.at, w, sh.blank0,
                   sh.blank1);
    }
    wr_put(&wr, SYNC_OFF, sizeof SYNC_OFF - 1);
    return wr_done(&wr, out, t, &saved);
}

int encode_full(struct term *t, const struct frame *next, bool sgr_every_cell,
                struct buf *out)
{
    const struct term saved = *t;
    const int w = next->w, h = next->h;
    struct wr wr = wr_over(out);
    char s[SEQ_MAX];
    term_sanitize(t, w, h);
    wr_put(&wr, SYNC_ON, sizeof SYNC_ON - 1);
    for (int r = 0; r < h && !wr.full; r++) {
        /* Row 0 from home; later rows follow a last-column write, whose
         * position is unknown, so each starts with a CUP. */
        wr_put(&wr, s, (size_t)cup_build(s, r, 0));
        const struct cell *row = next->cells + (size_t)r * (size_t)w;
        for (int c = 0; c < w; c++) {
            uint32_t g = sendable(&t->caps, cell_ch(&row[c]));
            if (sgr_every_cell)
                t->attr = TERM_UNKNOWN;
            struct pen p = pen_of(t, &row[c], g);
            int n = sgr_build(t, &p, s);
            if (n)
                wr_put(&wr, s, (size_t)n);
            set_pen(t, p);
            wr_glyph(&wr, g);
        }
    }
    t->row = TERM_UNKNOWN;
    t->col = TERM_UNKNOWN;
    wr_put(&wr, SYNC_OFF, sizeof SYNC_OFF - 1);
    return wr_done(&wr, out, t, &saved);
}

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
 *  - Rows equal in both frames are skipped with one memcmp each.  Within a
 *    row, each changed cell is visited left to right.  Equal frames send
 *    nothing, not even the synchronized-output wrapper.
 *
 *  - For each changed cell the cursor is moved there by the cheapest of the
 *    moves below, costed in bytes (n = count, d(n) = its decimal digits):
 *
 *        already there                      0
 *        re-print the g unchanged cells     g    (same row, forwards, all g
 *          in between                             cells in the current
 *                                                 attribute, or all in the
 *                                                 target cell's attribute:
 *                                                 then SGR goes first)
 *        CUF  ESC[nC  (ESC[C for n = 1)     3 + d(n), 3 for n = 1
 *        CUB  ESC[nD                        same
 *        CUU / CUD  ESC[nA / ESC[nB         same, then a horizontal move
 *        CR                                 1, then a forward move
 *        CR LF, k times                     2k, then a forward move from 0
 *        CUP  ESC[r;cH                      4 + d(r) + d(c); ESC[rH (column
 *                                                 1) 3 + d(r); ESC[H 3
 *
 *    Relative moves need a known cursor; after the last column has been
 *    written the cursor is in the "pending wrap" state, which terminals
 *    treat differently (xterm and libvterm keep it on the last column with
 *    a flag that the next printable clears; VT100s without that glitch have
 *    already wrapped), so the position becomes unknown and the next move is
 *    a CUP.  A bare LF is never sent: a client whose tty still translates
 *    LF to CR LF (netcat on a cooked terminal) would move to column 1 too;
 *    CR LF means the same on every client.  ESC[;cH (empty row) would save
 *    one byte on row 1 only, and some simple parsers mishandle empty
 *    leading parameters, so CUP always writes its row.
 *
 *  - SGR is sent only when the attribute changes, in the shorter of two
 *    forms: incremental (ESC[1m, ESC[1;32m: only what is switched on, and a
 *    new colour) when nothing has to be switched off, else a reset that
 *    rebuilds the target (ESC[0;4;33m, or ESC[m for plain).  The
 *    incremental form's parameters are a subset of the reset form's, so it
 *    is never longer.  The "off" codes 22/24/27/39 are not used: they save
 *    a byte or two, and older ANSI emulations (Windows telnet's) lack them.
 *
 *  - Cost bound: a changed cell costs at most 1 (character) + 13 (the
 *    longest SGR, ESC[0;1;4;7;37m) plus its move.  The first move into a row
 *    is at most a CUP; every later move in that row is forwards from a known
 *    cursor, at most a CUF over g skipped cells, which is at most 3 bytes
 *    per skipped cell.  So a row costs at most CUP + 14 w, which gives
 *    encode_max_bytes().
 *
 * The greedy choice per changed cell is not a global optimum (a move could
 * in theory be cheaper by re-printing cells with other attributes), but
 * each step is exact, O(1), and the frames of a raycaster change in long
 * runs, where the moves are a small part of the bytes.
 *
 * Every append goes through `struct wr`, which checks the room and, once
 * out of room, just records it; the public functions then restore
 * out->len and the term state, so an error never leaves half a frame.
 */
#include "encode.h"

#include <string.h>

#define ESC "\x1b"

static const char SYNC_ON[] = ESC "[?2026h";  /* synchronized output */
static const char SYNC_OFF[] = ESC "[?2026l";
static const char ENTER[] = ESC "[?1049h" ESC "[?25l" ESC "[m" ESC "[2J" ESC "[H";
static const char CLEAR[] = ESC "[?25l" ESC "[m" ESC "[2J" ESC "[H";
static const char LEAVE[] = ESC "[0m" ESC "[?25h" ESC "[?1049l";

enum {
    SYNC_BYTES = 2 * (sizeof SYNC_ON - 1), /* the wrapper, both halves */
    SGR_MAX = 13,   /* ESC[0;1;4;7;37m */
    CELL_MAX = SGR_MAX + 1,
    SEQ_MAX = 16,   /* room for the longest single sequence built below */
    ATTR_FLAGS = ATTR_BOLD | ATTR_UNDERLINE | ATTR_REVERSE
};

_Static_assert(sizeof ENTER - 1 <= ENCODE_SESSION_MAX, "enter fits");
_Static_assert(sizeof CLEAR - 1 <= ENCODE_SESSION_MAX, "clear fits");
_Static_assert(sizeof LEAVE - 1 <= ENCODE_SESSION_MAX, "leave fits");

/* --- bounded writer ---------------------------------------------------- */

struct wr {
    unsigned char *p, *end;
    bool full; /* something did not fit: the whole call fails */
};

static struct wr wr_over(struct buf *out)
{
    struct wr w = {out->data + out->len, out->data + out->cap, false};
    return w;
}

static inline void wr_put(struct wr *w, const void *s, size_t n)
{
    if ((size_t)(w->end - w->p) < n) {
        w->full = true;
        return;
    }
    memcpy(w->p, s, n);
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

/* The SGR that takes the terminal from attribute `from` (TERM_UNKNOWN
 * allowed) to `to`, written at s; returns its length, 0 if from == to. */
static int sgr_build(int from, int to, char *s)
{
    if (from == to)
        return 0;
    int fg_to = to & ATTR_FG_MASK;
    bool reset = from < 0 || (from & ~to & ATTR_FLAGS) ||
                 ((from & ATTR_FG_MASK) && !fg_to);
    int k = 0, on;
    bool fg, first;
    s[k++] = '\x1b';
    s[k++] = '[';
    if (reset) {
        if (to == 0) {
            s[k++] = 'm'; /* ESC[m == ESC[0m */
            return k;
        }
        s[k++] = '0';
        on = to & ATTR_FLAGS;
        fg = fg_to != 0;
        first = false;
    } else {
        on = to & ~from & ATTR_FLAGS;
        fg = fg_to != (from & ATTR_FG_MASK);
        first = true;
    }
    static const struct {
        int bit;
        char code;
    } flag[] = {{ATTR_BOLD, '1'}, {ATTR_UNDERLINE, '4'}, {ATTR_REVERSE, '7'}};
    for (size_t i = 0; i < sizeof flag / sizeof flag[0]; i++) {
        if (on & flag[i].bit) {
            if (!first)
                s[k++] = ';';
            s[k++] = flag[i].code;
            first = false;
        }
    }
    if (fg) {
        if (!first)
            s[k++] = ';';
        s[k++] = '3';
        s[k++] = (char)('0' + (fg_to >> ATTR_FG_SHIFT));
    }
    s[k++] = 'm';
    return k;
}

/* --- cells ---------------------------------------------------------------- */

static inline char printable(char c)
{
    return (c >= 0x20 && c < 0x7f) ? c : '?';
}

static inline int attr_of(const struct cell *c)
{
    return c->attr & ATTR_MASK;
}

/* Do cells [from, to) of row all have attribute a? */
static bool run_has(const struct cell *row, int from, int to, int a)
{
    for (int i = from; i < to; i++)
        if (attr_of(&row[i]) != a)
            return false;
    return true;
}

/* --- movement planning ----------------------------------------------------- */

enum hmove { H_NONE, H_CUF, H_CUB, H_REPRINT };

/* How to reach a cell: either a CUP, or a vertical part (CUU/CUD or CR LF
 * pairs), an optional CR, then a horizontal part.  `cost` excludes SGR,
 * whose bytes do not depend on the move. */
struct plan {
    int cost;
    bool cup;
    char vert;       /* 0, 'A' (CUU) or 'B' (CUD) */
    int vn;          /* its count */
    int crlf;        /* CR LF pairs */
    bool cr;         /* a CR after the vertical part */
    enum hmove h;
    int hn;          /* CUF/CUB count, or cells re-printed before target */
    bool sgr_first;  /* re-printed cells have the target's attribute */
};

/* Forwards from column `from` to `to` > from on this row; a = current
 * attribute (may be unknown), ta = the target cell's. */
static int plan_forward(const struct cell *row, int from, int to, int a,
                        int ta, struct plan *p)
{
    int g = to - from;
    int best = count_cost(g);
    p->h = H_CUF;
    p->hn = g;
    p->sgr_first = false;
    if (g < best) {
        if (a >= 0 && run_has(row, from, to, a)) {
            p->h = H_REPRINT;
            best = g;
        } else if (ta != a && run_has(row, from, to, ta)) {
            p->h = H_REPRINT;
            p->sgr_first = true;
            best = g;
        }
    }
    return best;
}

/* Any horizontal move on this row from a known column. */
static int plan_horiz(const struct cell *row, int from, int to, int a, int ta,
                      struct plan *p)
{
    p->cr = false;
    p->h = H_NONE;
    p->hn = 0;
    p->sgr_first = false;
    if (to == from)
        return 0;
    if (to > from)
        return plan_forward(row, from, to, a, ta, p);
    int best = count_cost(from - to);
    p->h = H_CUB;
    p->hn = from - to;
    if (to == 0) {          /* CR: 1 byte, cheaper than any CUB */
        p->h = H_NONE;
        p->hn = 0;
        p->cr = true;
        return 1;
    }
    struct plan q = *p;
    int c = 1 + plan_forward(row, 0, to, a, ta, &q);
    if (c < best) {
        *p = q;
        p->cr = true;
        best = c;
    }
    return best;
}

/* The cheapest way from the cursor in *t to cell (r, c). */
static void plan_move(const struct term *t, const struct cell *row, int r,
                      int c, int ta, struct plan *p)
{
    memset(p, 0, sizeof *p);
    p->cup = true;
    p->cost = cup_cost(r, c);
    if (t->row < 0)
        return;
    int a = t->attr;
    struct plan q;
    memset(&q, 0, sizeof q);
    int cost;
    if (r == t->row) {
        cost = plan_horiz(row, t->col, c, a, ta, &q);
    } else {
        int k = r > t->row ? r - t->row : t->row - r;
        q.vert = r > t->row ? 'B' : 'A';
        q.vn = k;
        cost = count_cost(k) + plan_horiz(row, t->col, c, a, ta, &q);
        if (r > t->row && 2 * k < cost) {
            struct plan q2;
            memset(&q2, 0, sizeof q2);
            int c2 = 2 * k + plan_horiz(row, 0, c, a, ta, &q2);
            if (c2 < cost) {
                q = q2;
                q.crlf = k;
                cost = c2;
            }
        }
    }
    if (cost < p->cost) {
        q.cost = cost;
        q.cup = false;
        *p = q;
    }
}

static void emit_move(struct wr *w, const struct plan *p,
                      const struct cell *row, int r, int c, const char *sgr,
                      int sgrn)
{
    char s[SEQ_MAX];
    if (p->cup) {
        wr_put(w, s, (size_t)cup_build(s, r, c));
    } else {
        if (p->vert)
            wr_put(w, s, (size_t)count_build(s, p->vn, p->vert));
        for (int i = 0; i < p->crlf; i++)
            wr_put(w, "\r\n", 2);
        if (p->cr)
            wr_byte(w, '\r');
        if (p->sgr_first)
            wr_put(w, sgr, (size_t)sgrn);
        switch (p->h) {
        case H_CUF:
            wr_put(w, s, (size_t)count_build(s, p->hn, 'C'));
            break;
        case H_CUB:
            wr_put(w, s, (size_t)count_build(s, p->hn, 'D'));
            break;
        case H_REPRINT:
            for (int i = c - p->hn; i < c; i++)
                wr_byte(w, printable(row[i].ch));
            break;
        case H_NONE:
            break;
        }
    }
    if (!p->sgr_first)
        wr_put(w, sgr, (size_t)sgrn);
}

/* Move to cell (r, c) of a row `width` wide, set its attribute, print it,
 * and track where that leaves the terminal. */
static void emit_cell(struct wr *w, struct term *t, const struct cell *row,
                      int r, int c, int width)
{
    int a = attr_of(&row[c]);
    char sgr[SEQ_MAX];
    int sgrn = sgr_build(t->attr, a, sgr);
    if (t->row != r || t->col != c) {
        struct plan p;
        plan_move(t, row, r, c, a, &p);
        emit_move(w, &p, row, r, c, sgr, sgrn);
    } else if (sgrn) {
        wr_put(w, sgr, (size_t)sgrn);
    }
    wr_byte(w, printable(row[c].ch));
    t->attr = a;
    if (c == width - 1) { /* pending wrap: position unknown */
        t->row = TERM_UNKNOWN;
        t->col = TERM_UNKNOWN;
    } else {
        t->row = r;
        t->col = c + 1;
    }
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

void encode_term_unknown(struct term *t)
{
    t->row = TERM_UNKNOWN;
    t->col = TERM_UNKNOWN;
    t->attr = TERM_UNKNOWN;
}

size_t encode_max_bytes(int w, int h)
{
    if (!size_ok(w, h))
        return 0;
    size_t row_move = (size_t)(4 + ndigits(h) + ndigits(w)); /* worst CUP */
    return ENCODE_SESSION_MAX + SYNC_BYTES +
           (size_t)h * (row_move + (size_t)w * CELL_MAX);
}

static int put_session(struct term *t, struct buf *out, const char *s,
                       size_t n, int row, int attr)
{
    if (buf_put(out, s, n) < 0)
        return -1;
    t->row = row;
    t->col = row;
    t->attr = attr;
    return 0;
}

int encode_enter(struct term *t, struct buf *out)
{
    return put_session(t, out, ENTER, sizeof ENTER - 1, 0, 0);
}

int encode_clear(struct term *t, struct buf *out)
{
    return put_session(t, out, CLEAR, sizeof CLEAR - 1, 0, 0);
}

int encode_leave(struct term *t, struct buf *out)
{
    return put_session(t, out, LEAVE, sizeof LEAVE - 1, TERM_UNKNOWN, 0);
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
    wr_put(&wr, SYNC_ON, sizeof SYNC_ON - 1);
    for (int r = 0; r < h && !wr.full; r++) {
        const struct cell *pr = prev->cells + (size_t)r * (size_t)w;
        const struct cell *nr = next->cells + (size_t)r * (size_t)w;
        if (memcmp(pr, nr, row_bytes) == 0)
            continue;
        for (int c = 0; c < w; c++) {
            if (pr[c].ch == nr[c].ch && pr[c].attr == nr[c].attr)
                continue;
            emit_cell(&wr, t, nr, r, c, w);
        }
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
            int a = attr_of(&row[c]);
            int n = sgr_build(sgr_every_cell ? TERM_UNKNOWN : t->attr, a, s);
            if (n)
                wr_put(&wr, s, (size_t)n);
            t->attr = a;
            wr_byte(&wr, printable(row[c].ch));
        }
    }
    t->row = TERM_UNKNOWN;
    t->col = TERM_UNKNOWN;
    wr_put(&wr, SYNC_OFF, sizeof SYNC_OFF - 1);
    return wr_done(&wr, out, t, &saved);
}

/*
 * fuzz_encode.c - the frame encoder, checked by decoding what it sends.
 *
 * The decoder is a small, strict ANSI interpreter written here for the
 * purpose (independent of encode.c, and of the libvterm screen the unit
 * tests use): it understands exactly the sequences the encoder is allowed
 * to send and fails on anything else, and on anything whose effect
 * terminals disagree about: a character printed or a relative move made
 * in the "pending wrap" state after the last column, a cursor moved off
 * the screen, a bare LF, a scroll, a clear with attributes set, a 0xFF, a
 * byte above 0x7e to an ASCII client or anything but whole UTF-8 of a
 * one-column character to a UTF-8 one, an SGR code beyond the client's
 * colours, an unbalanced synchronized-output wrapper; REP, ICH or DCH to
 * a client without them, a REP not right after a printed character or
 * reaching the last two columns, an ICH or DCH beyond the line, and any
 * reliance on what ICH/DCH put in their blank cells under a pen with a
 * background colour (terminals differ: back-colour erase or not).
 *
 * Input: w and h (1..40 x 1..16, or with a flag 1..1000 each and at most
 * CELLS_MAX cells: 1000x4, 4x1000), a mode byte (whose top two bits and
 * the low bits of byte 2 choose what the client shows: its colour depth
 * and UTF-8; bits 1 and 2 of byte 2 give it REP and ICH/DCH), a
 * buffer-size byte pair, then bytes that make the two frames
 * `prev` and
 * `next` (the first half fills prev cyclically, the second half patches
 * next from prev, or fills it independently, or shifts its rows).  Modes:
 *
 *   0-3  the session's way: enter, diff blank -> prev, diff prev -> next,
 *        leave; after each step the screen must show the expected frame
 *        and the encoder's struct term must describe the interpreter's
 *        cursor and pen;
 *   4    the terminal is unknown (cursor anywhere, even pending wrap, any
 *        pen; or a struct term whose position lies outside the frame) and
 *        shows prev: diff prev -> next;
 *   5, 6 encode_full (and its SGR-every-cell variant) over a screen
 *        showing anything, from an unknown state;
 *   7    known state, encode_clear, then diff blank -> next.
 *
 * In every mode: output bytes <= encode_max_bytes(w, h); equal frames
 * encode to nothing; and, when the input asks for it (a bit of data[3]),
 * the last call gets a buffer with `room` bytes free, which succeeds
 * exactly when room >= the bytes it needs and on failure leaves out->len
 * and *t as they were.
 */
#include <stdbool.h>
#include <string.h>

#include "encode.h"
#include "fuzz.h"
#include "w3d/frame.h"

enum { CELLS_MAX = 4096, PARAMS_MAX = 16 };

/* --- the interpreter ------------------------------------------------------- */

struct scr {
    int w, h;
    struct encode_caps caps;
    struct cell *cells;
    int row, col;
    bool wrap;      /* pending wrap: the last column was just written */
    int pen;        /* ATTR_* bits */
    uint32_t fg, bg; /* pen colours */
    uint32_t cp;    /* a UTF-8 character being read, and bytes to go */
    int utf8_more;
    int sync;       /* ?2026h depth */
    bool alt, cursor_on;
    unsigned char last; /* previous byte (a LF must follow a CR) */
    bool can_rep;   /* the last thing received was a printed character */
    uint32_t last_char; /* ... this one */
    /* parser */
    int state;      /* 0 ground, 1 after ESC, 2 in CSI */
    bool priv;
    int np;
    long p[PARAMS_MAX];
    bool pset[PARAMS_MAX];
};

NO_COVERAGE static long param(const struct scr *s, int i, long dflt)
{
    return i < s->np && s->pset[i] ? s->p[i] : dflt;
}

NO_COVERAGE static void print_char(struct scr *s, uint32_t c);

/* What ICH and DCH leave in the cells they blank: a terminal with back-
 * colour erase gives them the pen's background, one without the default
 * one, so they are known only under a plain pen; else a cell that shows
 * no frame's cell. */
NO_COVERAGE static struct cell blank_cell(const struct scr *s)
{
    if (s->bg == COLOR_DEFAULT && !(s->pen & (ATTR_UNDERLINE | ATTR_REVERSE)))
        return cell_ascii(' ', 0);
    return cell_ascii('\x02', 0);
}

/* REP, ICH, DCH, as a terminal that has them does them, for a client that
 * has them, and only where terminals agree. */
NO_COVERAGE static void csi_optional(struct scr *s, unsigned char f)
{
    CHECK(s->np <= 1, "'%c' with %d parameters", f, s->np);
    long n = param(s, 0, 1);
    CHECK(n >= 1, "'%c' of %ld", f, n);
    if (f == 'b') {
        CHECK(s->caps.rep, "REP to a client without it");
        /* ECMA-48 leaves REP after anything but a graphic character
         * undefined, tmux ignores it, others repeat an older one */
        CHECK(s->can_rep, "REP not right after a printed character");
        /* terminals clamp REP to the line (VTE, tmux, libvterm) or wrap
         * (xterm), and libvterm enters the pending-wrap state when it
         * stops next to the last column */
        CHECK(s->col + n <= s->w - 2, "REP %ld from column %d of %d", n,
              s->col, s->w);
        for (long i = 0; i < n; i++)
            print_char(s, s->last_char);
        return;
    }
    CHECK(s->caps.ich_dch, "ICH/DCH to a client without it");
    CHECK(!s->wrap, "'%c' in the pending-wrap state", f);
    /* beyond the line, terminals clamp: never needed */
    CHECK(s->col + n < s->w, "'%c' %ld from column %d of %d", f, n, s->col,
          s->w);
    struct cell *row = s->cells + s->row * s->w;
    int k = (int)n, keep = s->w - s->col - k;
    if (f == '@') {
        memmove(row + s->col + k, row + s->col, (size_t)keep * sizeof *row);
        for (int i = 0; i < k; i++)
            row[s->col + i] = blank_cell(s);
    } else {
        memmove(row + s->col, row + s->col + k, (size_t)keep * sizeof *row);
        for (int i = 0; i < k; i++)
            row[s->w - k + i] = blank_cell(s);
    }
}

NO_COVERAGE static void csi_final(struct scr *s, unsigned char f)
{
    bool could_rep = s->can_rep;
    s->can_rep = false; /* only a REP right after a character repeats */
    /* An empty parameter is only allowed as the whole list ("ESC[H"). */
    if (s->np > 1)
        for (int i = 0; i < s->np; i++)
            CHECK(s->pset[i], "empty parameter in a list, final '%c'", f);
    if (s->priv) {
        CHECK(s->np == 1 && s->pset[0] && (f == 'h' || f == 'l'),
              "private sequence final '%c'", f);
        long mode = s->p[0];
        bool on = f == 'h';
        if (mode == 1049) {
            s->alt = on;
        } else if (mode == 25) {
            s->cursor_on = on;
        } else if (mode == 2026) {
            CHECK(s->sync == (on ? 0 : 1), "sync %s at depth %d",
                  on ? "on" : "off", s->sync);
            s->sync += on ? 1 : -1;
        } else {
            CHECK(false, "private mode %ld", mode);
        }
        return;
    }
    long n;
    switch (f) {
    case 'b': case '@': case 'P':
        s->can_rep = could_rep;
        csi_optional(s, f);
        s->can_rep = false;
        return;
    case 'H': {
        long r = param(s, 0, 1), c = param(s, 1, 1);
        CHECK(s->np <= 2, "CUP with %d parameters", s->np);
        CHECK(r >= 1 && r <= s->h && c >= 1 && c <= s->w,
              "CUP %ld;%ld off a %dx%d screen", r, c, s->w, s->h);
        s->row = (int)r - 1;
        s->col = (int)c - 1;
        s->wrap = false;
        return;
    }
    case 'A': case 'B': case 'C': case 'D':
        CHECK(s->np <= 1, "move with %d parameters", s->np);
        n = param(s, 0, 1);
        CHECK(n >= 1, "move by %ld", n);
        CHECK(!s->wrap, "relative move '%c' in the pending-wrap state", f);
        if (f == 'A') {
            CHECK(s->row - n >= 0, "CUU %ld from row %d", n, s->row);
            s->row -= (int)n;
        } else if (f == 'B') {
            CHECK(s->row + n < s->h, "CUD %ld from row %d", n, s->row);
            s->row += (int)n;
        } else if (f == 'C') {
            CHECK(s->col + n < s->w, "CUF %ld from column %d", n, s->col);
            s->col += (int)n;
        } else {
            CHECK(s->col - n >= 0, "CUB %ld from column %d", n, s->col);
            s->col -= (int)n;
        }
        return;
    case 'm':
        if (s->np == 0) {
            s->pen = 0;
            s->fg = s->bg = COLOR_DEFAULT;
            return;
        }
        for (int i = 0; i < s->np; i++) {
            long v = s->p[i];
            enum color_depth d = s->caps.depth;
            if (v == 0) {
                s->pen = 0;
                s->fg = s->bg = COLOR_DEFAULT;
            } else if (v == 1) {
                s->pen |= ATTR_BOLD;
            } else if (v == 4) {
                s->pen |= ATTR_UNDERLINE;
            } else if (v == 7) {
                s->pen |= ATTR_REVERSE;
            } else if (v >= 30 && v <= 37) {
                s->fg = COLOR_INDEX(v - 30);
            } else if (v >= 40 && v <= 47) {
                s->bg = COLOR_INDEX(v - 40);
            } else if (v == 39 || v == 49) {
                CHECK(d > COLOR_DEPTH_8, "SGR %ld to a seed client", v);
                if (v == 39)
                    s->fg = COLOR_DEFAULT;
                else
                    s->bg = COLOR_DEFAULT;
            } else if ((v >= 90 && v <= 97) || (v >= 100 && v <= 107)) {
                CHECK(d >= COLOR_DEPTH_16, "SGR %ld beyond 8 colours", v);
                if (v < 100)
                    s->fg = COLOR_INDEX(v - 90 + 8);
                else
                    s->bg = COLOR_INDEX(v - 100 + 8);
            } else if (v == 38 || v == 48) {
                CHECK(i + 1 < s->np, "SGR %ld without a kind", v);
                long kind = s->p[++i];
                uint32_t c;
                if (kind == 5) {
                    CHECK(d >= COLOR_DEPTH_256, "256 colours beyond the depth");
                    CHECK(i + 1 < s->np && s->p[i + 1] >= 16 &&
                              s->p[i + 1] <= 255,
                          "38;5 needs an index 16..255");
                    c = COLOR_INDEX(s->p[++i]);
                } else {
                    CHECK(kind == 2 && d == COLOR_DEPTH_RGB,
                          "SGR %ld;%ld beyond the depth", v, kind);
                    CHECK(i + 3 < s->np, "38;2 needs three values");
                    for (int k = 1; k <= 3; k++)
                        CHECK(s->pset[i + k] && s->p[i + k] <= 255,
                              "38;2 value out of range");
                    c = COLOR_RGB(s->p[i + 1], s->p[i + 2], s->p[i + 3]);
                    i += 3;
                }
                if (v == 38)
                    s->fg = c;
                else
                    s->bg = c;
            } else {
                CHECK(false, "SGR %ld", v);
            }
        }
        return;
    case 'J':
        CHECK(s->np == 1 && s->p[0] == 2, "ED other than 2");
        CHECK(s->pen == 0 && s->fg == COLOR_DEFAULT && s->bg == COLOR_DEFAULT,
              "clear with attributes %d set", s->pen);
        for (int i = 0; i < s->w * s->h; i++)
            s->cells[i] = cell_ascii(' ', 0);
        return;
    default:
        CHECK(false, "CSI final '%c' (%02x)", f, f);
    }
}

/* Code points a UTF-8 client may get (all one column wide): the printable
 * Latin-1 supplement but the soft hyphen, arrows, box drawing, block
 * elements, geometric shapes. */
NO_COVERAGE static bool allowed(uint32_t c)
{
    return (c >= 0x20 && c < 0x7f) || (c >= 0xa0 && c <= 0xff && c != 0xad) ||
           (c >= 0x2190 && c <= 0x21ff) || (c >= 0x2500 && c <= 0x25ff);
}

NO_COVERAGE static void print_char(struct scr *s, uint32_t c)
{
    CHECK(!s->wrap, "U+%04X printed in the pending-wrap state", c);
    s->can_rep = true;
    s->last_char = c;
    s->cells[s->row * s->w + s->col] = cell_make(c, (unsigned)s->pen, s->fg,
                                                 s->bg);
    if (s->col == s->w - 1)
        s->wrap = true;
    else
        s->col++;
}

NO_COVERAGE static void scr_byte(struct scr *s, unsigned char b)
{
    unsigned char last = s->last;
    s->last = b;
    if (s->utf8_more > 0) {
        CHECK((b & 0xc0) == 0x80, "UTF-8 continuation %02x", b);
        s->cp = s->cp << 6 | (b & 0x3f);
        if (--s->utf8_more == 0) {
            CHECK(allowed(s->cp) && s->cp >= 0x80, "U+%04X sent", s->cp);
            print_char(s, s->cp);
        }
        return;
    }
    if (b >= 0x80) {
        CHECK(s->caps.utf8, "byte %02x sent to an ASCII client", b);
        CHECK(s->state == 0, "byte %02x inside an escape sequence", b);
        CHECK((b >= 0xc2 && b <= 0xdf) || (b >= 0xe0 && b <= 0xef),
              "byte %02x starts no UTF-8 we send", b);
        s->utf8_more = b >= 0xe0 ? 2 : 1;
        s->cp = b & (b >= 0xe0 ? 0x0f : 0x1f);
        return;
    }
    if (s->state == 1) {
        CHECK(b == '[', "ESC followed by %02x", b);
        s->state = 2;
        s->priv = false;
        s->np = 0;
        return;
    }
    if (s->state == 2) {
        if (b == '?' && s->np == 0 && !s->priv) {
            s->priv = true;
            return;
        }
        if (b >= '0' && b <= '9') {
            if (s->np == 0) {
                s->np = 1;
                s->p[0] = 0;
                s->pset[0] = false;
            }
            long *v = &s->p[s->np - 1];
            CHECK(*v < 100000, "parameter too long");
            *v = *v * 10 + (b - '0');
            s->pset[s->np - 1] = true;
            return;
        }
        if (b == ';') {
            if (s->np == 0) {
                s->np = 1;
                s->p[0] = 0;
                s->pset[0] = false;
            }
            CHECK(s->np < PARAMS_MAX, "too many parameters");
            s->p[s->np] = 0;
            s->pset[s->np] = false;
            s->np++;
            return;
        }
        CHECK(b >= 0x40 && b <= 0x7e, "byte %02x inside CSI", b);
        s->state = 0;
        csi_final(s, b);
        return;
    }
    if (b >= 0x20 && b < 0x7f) {
        print_char(s, b);
        return;
    }
    if (b != 0x1b)
        s->can_rep = false; /* a control: REP after it is undefined */
    switch (b) {
    case 0x1b:
        s->state = 1;
        return;
    case '\r':
        CHECK(!s->wrap, "CR in the pending-wrap state");
        s->col = 0;
        return;
    case '\n':
        CHECK(last == '\r', "bare LF");
        CHECK(s->row < s->h - 1, "LF on the last row scrolls");
        s->row++;
        return;
    case '\b':
        CHECK(!s->wrap, "BS in the pending-wrap state");
        CHECK(s->col > 0, "BS at column 0");
        s->col--;
        return;
    default:
        CHECK(false, "control byte %02x", b);
    }
}

NO_COVERAGE static void scr_feed(struct scr *s, const unsigned char *p, size_t n)
{
    for (size_t i = 0; i < n; i++)
        scr_byte(s, p[i]);
    CHECK(s->state == 0, "output ends inside an escape sequence");
    CHECK(s->utf8_more == 0, "output ends inside a UTF-8 character");
    CHECK(s->sync == 0, "output ends inside synchronized output");
}

/* How frame cell c should look on this client: '?' for a glyph it cannot
 * show, colours reduced to its depth. */
NO_COVERAGE static struct cell as_shown(const struct scr *s,
                                        const struct cell *c)
{
    uint32_t g = cell_ch(c);
    if (!allowed(g) || (g >= 0x80 && !s->caps.utf8))
        g = '?';
    return cell_make(g, cell_attr(c), color_reduce(c->fg, s->caps.depth),
                     color_reduce(c->bg, s->caps.depth));
}

/* Does screen cell got show want?  Equal, or both spaces without underline
 * or reverse on the same background (such a space shows no foreground and
 * no boldness). */
NO_COVERAGE static bool shows(const struct cell *got, const struct cell *want)
{
    if (cell_equal(got, want))
        return true;
    unsigned quiet = ATTR_BOLD;
    return cell_ch(got) == ' ' && cell_ch(want) == ' ' && got->bg == want->bg &&
           !(cell_attr(got) & ~quiet) && !(cell_attr(want) & ~quiet);
}

/* The screen shows f (after the encoder's own mapping). */
NO_COVERAGE static void scr_expect(const struct scr *s, const struct frame *f,
                       const char *when)
{
    for (int y = 0; y < f->h; y++)
        for (int x = 0; x < f->w; x++) {
            struct cell want = as_shown(s, &f->cells[y * f->w + x]);
            struct cell got = s->cells[y * s->w + x];
            CHECK(shows(&got, &want),
                  "%s: cell %d,%d shows U+%04X/%u/%08x/%08x, want "
                  "U+%04X/%u/%08x/%08x", when, x, y, cell_ch(&got),
                  cell_attr(&got), got.fg, got.bg, cell_ch(&want),
                  cell_attr(&want), want.fg, want.bg);
        }
}

/* What the encoder claims to know matches the interpreter.  (A position
 * outside the frame or an attribute outside ATTR_MASK means "unknown" to
 * the encoder, so it may be left there after a call that sent nothing.) */
NO_COVERAGE static void scr_agrees(const struct scr *s, const struct term *t,
                       const char *when)
{
    if (t->row >= 0 && t->row < s->h && t->col >= 0 && t->col < s->w) {
        CHECK(t->row == s->row && t->col == s->col && !s->wrap,
              "%s: term says %d,%d, screen cursor %d,%d%s", when, t->row,
              t->col, s->row, s->col, s->wrap ? " (pending wrap)" : "");
    }
    if (t->attr >= 0 && t->attr <= ATTR_MASK)
        CHECK(t->attr == s->pen && t->fg == s->fg && t->bg == s->bg,
              "%s: term pen %d/%08x/%08x, screen %d/%08x/%08x", when, t->attr,
              t->fg, t->bg, s->pen, s->fg, s->bg);
}

/* --- frames from bytes ------------------------------------------------------ */

/* Colours a frame may hold: default, each kind at and beyond every depth. */
static const uint32_t colours[16] = {
    COLOR_DEFAULT, COLOR_INDEX(1), COLOR_INDEX(7), COLOR_INDEX(0),
    COLOR_INDEX(9), COLOR_INDEX(15), COLOR_INDEX(16), COLOR_INDEX(100),
    COLOR_INDEX(231), COLOR_INDEX(255), COLOR_RGB(0, 0, 0),
    COLOR_RGB(255, 255, 255), COLOR_RGB(12, 200, 99), COLOR_RGB(128, 128, 128),
    COLOR_DEFAULT, COLOR_INDEX(4)};

/* Glyphs beyond ASCII, some allowed (to UTF-8 clients), some never. */
static const uint32_t glyphs[16] = {
    GLYPH_UPPER_HALF, GLYPH_LOWER_HALF, GLYPH_FULL, 0x2500, 0xe9, 0x2192,
    0x25cf, 0xa0, 0xad, 0x301, 0x4e00, 0xd800, 0x85, 0x1f600, 0x110000, 0x7f};

NO_COVERAGE static struct cell cell_of(unsigned char a, unsigned char b)
{
    /* Mostly printable characters; other glyphs too, valid or not. */
    uint32_t ch = a < 0xc0 ? 0x20 + a % 95u : a < 0xe0 ? glyphs[a & 15]
                                                        : (uint32_t)(a & 0x1f);
    return cell_make(ch, b & ATTR_MASK, colours[b >> 3 & 15],
                     colours[(a ^ b) >> 4 & 15]);
}

NO_COVERAGE static void fill_cyclic(struct frame *f, const unsigned char *p, size_t n)
{
    size_t cells = (size_t)f->w * (size_t)f->h;
    if (n < 2) {
        frame_fill(f, cell_ascii(' ', 0));
        return;
    }
    for (size_t i = 0; i < cells; i++)
        f->cells[i] = cell_of(p[(2 * i) % n], p[(2 * i + 1) % n]);
}

NO_COVERAGE static void make_next(struct frame *next, const struct frame *prev, int style,
                      const unsigned char *p, size_t n)
{
    size_t cells = (size_t)next->w * (size_t)next->h;
    frame_copy(next, prev);
    switch (style) {
    case 0: /* patches: pos16, char, attr */
        for (size_t i = 0; i + 4 <= n; i += 4)
            next->cells[((size_t)p[i] << 8 | p[i + 1]) % cells] =
                cell_of(p[i + 2], p[i + 3]);
        break;
    case 1: /* an independent frame */
        fill_cyclic(next, p, n);
        break;
    case 2: /* runs: pos16, length, char, attr */
        for (size_t i = 0; i + 5 <= n; i += 5) {
            size_t at = ((size_t)p[i] << 8 | p[i + 1]) % cells;
            for (size_t k = 0; k < p[i + 2] && at + k < cells; k++)
                next->cells[at + k] = cell_of((unsigned char)(p[i + 3] + k),
                                              p[i + 4]);
        }
        break;
    default: { /* rows shifted by a few rows and columns, then patches */
        int dy = n ? p[0] % 3 : 1, dx = n > 1 ? p[1] % 9 - 4 : 0;
        for (int y = 0; y < next->h; y++)
            for (int x = 0; x < next->w; x++) {
                int sy = y + dy, sx = x + dx;
                if (sy < prev->h && sx >= 0 && sx < prev->w)
                    next->cells[y * next->w + x] =
                        prev->cells[sy * prev->w + sx];
            }
        for (size_t i = 2; i + 4 <= n; i += 4)
            next->cells[((size_t)p[i] << 8 | p[i + 1]) % cells] =
                cell_of(p[i + 2], p[i + 3]);
        break;
    }
    }
}

/* --- one encoder call, checked ----------------------------------------------- */

struct run {
    struct scr *s;
    unsigned char *mem, *again; /* encode_max_bytes bytes each */
    size_t max;
    unsigned room_sel;  /* chooses the short buffer of the last call */
};

enum op { OP_DIFF, OP_FULL, OP_FULL_NAIVE, OP_ENTER, OP_CLEAR, OP_LEAVE };

static int call(enum op op, struct term *t, const struct frame *prev,
                const struct frame *next, struct buf *b)
{
    switch (op) {
    case OP_DIFF: return encode_diff(t, prev, next, b);
    case OP_FULL: return encode_full(t, next, false, b);
    case OP_FULL_NAIVE: return encode_full(t, next, true, b);
    case OP_ENTER: return encode_enter(t, b);
    case OP_CLEAR: return encode_clear(t, b);
    default: return encode_leave(t, b);
    }
}

static void step(struct run *run, enum op op, struct term *t,
                 const struct frame *prev, const struct frame *next,
                 const char *when, bool short_buffer)
{
    struct term before = *t;
    struct buf b = buf_over(run->mem, run->max);
    int r = call(op, t, prev, next, &b);
    CHECK(r == 0, "%s: returned %d with %zu bytes of room", when, r, run->max);
    CHECK(b.len <= run->max, "%s: %zu bytes > max %zu", when, b.len,
          run->max);
    if (op == OP_DIFF && frame_equal(prev, next))
        CHECK(b.len == 0, "%s: equal frames gave %zu bytes", when, b.len);
    if (op == OP_DIFF || op == OP_FULL || op == OP_FULL_NAIVE) {
        static const char on[] = "\x1b[?2026h", off[] = "\x1b[?2026l";
        if (b.len > 0)
            CHECK(b.len >= 16 && !memcmp(b.data, on, 8) &&
                      !memcmp(b.data + b.len - 8, off, 8),
                  "%s: not wrapped in synchronized output", when);
        if (op == OP_DIFF && b.len > 0) {
            /* A second diff of the same frames from the same state gives
             * the same bytes (nothing hidden in the encoder). */
            struct term t2 = before;
            struct buf b2 = buf_over(run->again, run->max);
            CHECK(call(op, &t2, prev, next, &b2) == 0 && b2.len == b.len &&
                      !memcmp(run->again, b.data, b.len) &&
                      !memcmp(&t2, t, sizeof t2),
                  "%s: not deterministic", when);
        }
    }
    if (short_buffer) {
        /* All or nothing: `room` bytes after `pre` already used. */
        size_t need = b.len, pre = run->room_sel & 7;
        size_t room = (run->room_sel >> 3) % (need + 2);
        unsigned char *mem = malloc(pre + room + 1);
        CHECK(mem != NULL, "out of memory");
        memset(mem, 0x55, pre + room + 1);
        struct buf sb = {mem, pre, pre + room};
        struct term t3 = before;
        int r3 = call(op, &t3, prev, next, &sb);
        if (room >= need) {
            CHECK(r3 == 0 && sb.len == pre + need &&
                      !memcmp(mem + pre, b.data, need) &&
                      !memcmp(&t3, t, sizeof t3),
                  "%s: failed with room %zu for %zu bytes", when, room, need);
        } else {
            CHECK(r3 == -1 && sb.len == pre && !memcmp(&t3, &before,
                                                       sizeof t3),
                  "%s: room %zu for %zu bytes gave %d, len %zu", when, room,
                  need, r3, sb.len - pre);
        }
        for (size_t i = 0; i < pre; i++)
            CHECK(mem[i] == 0x55, "%s: bytes before out->len changed", when);
        CHECK(mem[pre + room] == 0x55, "%s: wrote past cap", when);
        free(mem);
    }
    scr_feed(run->s, b.data, b.len);
    scr_agrees(run->s, t, when);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size < 6)
        return 0;
    /* Small frames (up to 40x16) unless the top four bits of byte 2 ask
     * for a long one (up to 1000 on a side, CELLS_MAX cells, for 4-digit
     * coordinates): small ones are where the fuzzer should spend its time,
     * since they cost microseconds. */
    int w, h;
    if ((data[2] & 0xf0) == 0xf0) {
        w = 1 + (int)(((unsigned)data[0] << 2 | (data[2] & 3)) % 1000);
        h = 1 + (int)(((unsigned)data[1] << 2 | (data[2] >> 2 & 3)) % 1000);
    } else {
        w = 1 + data[0] % 40;
        h = 1 + data[1] % 16;
    }
    while ((long)w * h > CELLS_MAX) {
        if (w > h)
            w = (w + 1) / 2;
        else
            h = (h + 1) / 2;
    }
    int mode = data[3] & 7;
    int style = data[3] >> 3 & 3;
    bool short_buffer = data[3] & 0x20;
    unsigned room_sel = (unsigned)data[4] << 8 | data[5];
    const unsigned char *rest = data + 6;
    size_t n = size - 6, half = n / 2;

    struct frame blank, prev, next;
    CHECK(frame_init(&blank, w, h) == 0 && frame_init(&prev, w, h) == 0 &&
              frame_init(&next, w, h) == 0,
          "frame_init %dx%d", w, h);
    fill_cyclic(&prev, rest, half);
    make_next(&next, &prev, style, rest + half, n - half);

    static const enum color_depth depths[4] = {
        COLOR_DEPTH_8, COLOR_DEPTH_16, COLOR_DEPTH_256, COLOR_DEPTH_RGB};
    struct encode_caps caps = {depths[data[3] >> 6], data[2] & 1,
                               data[2] >> 1 & 1, data[2] >> 2 & 1};
    struct scr s = {.w = w, .h = h, .caps = caps, .cursor_on = true};
    s.cells = malloc((size_t)w * (size_t)h * sizeof *s.cells);
    CHECK(s.cells != NULL, "out of memory");
    /* The screen starts with garbage that is none of the frames' cells. */
    for (int i = 0; i < w * h; i++)
        s.cells[i] = cell_ascii('\x01', 0);
    /* The output buffers are kept from one input to the next: a fresh
     * block per input costs more (page faults, ASan's fill) than all the
     * encoding. */
    static unsigned char *mem, *again;
    static size_t mem_cap;
    struct run run = {&s, NULL, NULL, encode_max_bytes(w, h), room_sel};
    CHECK(run.max > 0, "encode_max_bytes(%d, %d) = 0", w, h);
    CHECK(encode_max_bytes(0, h) == 0 && encode_max_bytes(w, 0) == 0 &&
              encode_max_bytes(FRAME_SIDE_MAX + 1, h) == 0,
          "max bytes of a bad size");
    if (mem_cap < run.max) {
        free(mem);
        free(again);
        mem = malloc(run.max);
        again = malloc(run.max);
        CHECK(mem && again, "out of memory");
        mem_cap = run.max;
    }
    run.mem = mem;
    run.again = again;

    struct term t;
    encode_term_init(&t, caps);
    if (mode <= 3 || mode == 7) {
        /* The cursor starts anywhere, the pen anyhow. */
        s.row = (int)(room_sel % (unsigned)h);
        s.col = (int)(room_sel / 7 % (unsigned)w);
        s.pen = data[4] & ATTR_MASK;
        s.fg = colours[data[5] & 15];
        step(&run, OP_ENTER, &t, NULL, NULL, "enter", false);
        CHECK(s.alt && !s.cursor_on && t.row == 0 && t.col == 0 &&
                  t.attr == 0,
              "enter: alt %d cursor %d term %d,%d,%d", s.alt, s.cursor_on,
              t.row, t.col, t.attr);
        scr_expect(&s, &blank, "after enter");
        step(&run, OP_DIFF, &t, &blank, &prev, "blank -> prev", false);
        scr_expect(&s, &prev, "blank -> prev");
        if (mode == 7) {
            step(&run, OP_CLEAR, &t, NULL, NULL, "clear", false);
            scr_expect(&s, &blank, "after clear");
            CHECK(!s.cursor_on, "clear shows the cursor");
            step(&run, OP_DIFF, &t, &blank, &next, "clear -> next",
                 short_buffer);
        } else {
            step(&run, OP_DIFF, &t, &prev, &next, "prev -> next",
                 short_buffer);
        }
        scr_expect(&s, &next, "prev -> next");
        step(&run, OP_DIFF, &t, &next, &next, "next -> next", false);
        step(&run, OP_LEAVE, &t, NULL, NULL, "leave", false);
        CHECK(!s.alt && s.cursor_on && s.pen == 0, "leave: alt %d cursor %d "
              "pen %d", s.alt, s.cursor_on, s.pen);
    } else {
        /* Unknown state: the screen shows prev (mode 4) or garbage (full
         * redraws), the cursor is anywhere, even in the pending-wrap
         * state, and the pen is anything. */
        if (mode == 4)
            for (int i = 0; i < w * h; i++)
                s.cells[i] = as_shown(&s, &prev.cells[i]);
        s.row = (int)(room_sel % (unsigned)h);
        s.col = (int)(room_sel / 3 % (unsigned)w);
        s.wrap = s.col == w - 1 && (room_sel & 0x100);
        s.pen = data[4] & ATTR_MASK;
        s.fg = color_reduce(colours[data[5] >> 4], caps.depth);
        s.bg = color_reduce(colours[data[4] >> 4], caps.depth);
        switch (data[5] & 3) {
        case 1: /* the pen is known */
            t.attr = s.pen;
            t.fg = s.fg;
            t.bg = s.bg;
            break;
        case 2: /* a claimed position outside the frame: ignored */
            t.row = h + (data[4] & 3);
            t.col = 0;
            t.attr = 0x40 + (data[4] & 3); /* not an attribute: ignored */
            break;
        case 3:
            t.row = 0;
            t.col = w + (data[4] & 3);
            break;
        default:
            break;
        }
        enum op op = mode == 4 ? OP_DIFF : mode == 5 ? OP_FULL
                                                     : OP_FULL_NAIVE;
        step(&run, op, &t, &prev, &next, "from unknown", short_buffer);
        if (mode == 4 && frame_equal(&prev, &next))
            scr_expect(&s, &prev, "from unknown (equal)");
        else
            scr_expect(&s, &next, "from unknown");
    }

    free(s.cells);
    frame_free(&blank);
    frame_free(&prev);
    frame_free(&next);
    return 0;
}

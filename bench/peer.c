/*
 * peer.c - ncurses (libncursesw) as the byte benchmark's peer (peer.h).
 *
 * How the peer is made fair:
 *
 *  - It gets the same cells: every cell of every frame goes through
 *    setcchar() (the glyph as a wide character, A_BOLD/A_UNDERLINE/
 *    A_REVERSE, an extended colour pair) and mvadd_wch(); doupdate() then
 *    sends what changed, with every optimisation ncurses has: leaveok
 *    (the cursor may stay anywhere, as ours does: it is hidden), idlok and
 *    idcok (line and character insert/delete), no typeahead checks, and
 *    the terminal description's REP, ICH, DCH, ECH and back-colour erase.
 *  - The same colours: one extended pair (init_extended_pair) per fg/bg
 *    couple the frames use, default colours as -1 (use_default_colors).
 *    The screen of the peer's bytes is checked in libvterm against the
 *    frame, so a peer that sent too little would fail the run.
 *  - 24-bit colour: the terminal type is xterm-direct2, whose setaf/setab
 *    write 38:2:r:g:b.  xterm-direct writes the ITU form with an empty
 *    colour-space field, 38:2::r:g:b, one byte more per colour, and
 *    libvterm 0.1.4 misreads it; xterm-direct2 is the same terminal
 *    otherwise (bce, rep, ich, dch...).  A direct-colour description has
 *    no palette beyond the 8 ANSI colours, so palette entries 8..255 go to
 *    ncurses as their RGB (the same colour on screen), and the values
 *    0x000000..0x000007, which mean ANSI colours there, as 0x000008 (blue
 *    off by at most 8/255 on a near-black).
 *
 * ncurses writes with write(2) on the file descriptor of the FILE it is
 * given, so the output is a temporary file: after each doupdate() the
 * bytes beyond what was read so far are the frame's, and the file is then
 * emptied again.  (A pipe would block ncurses on a frame larger than the
 * pipe.)
 */
#define _XOPEN_SOURCE_EXTENDED 1
#define NCURSES_WIDECHAR 1

#include "peer.h"

#include <curses.h>
#include <locale.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include <wchar.h>

enum {
    PAIR_SLOTS = 1 << 17,   /* hash table of fg/bg couples (> 65535) */
    DIRECT_MIN = 8          /* smallest direct colour value that is RGB */
};

struct pair_slot {
    int fg, bg;   /* ncurses colour numbers (-1 default) */
    int pair;     /* 0: free */
};

struct peer {
    SCREEN *scr;
    FILE *out, *in;
    enum color_depth depth;
    int w, h;
    int next_pair;
    struct pair_slot *slots;
    unsigned char *buf;
    size_t cap;
};

const char *peer_version(void)
{
    return curses_version();
}

const char *peer_term(const struct peer *p)
{
    return p->depth == COLOR_DEPTH_RGB ? "xterm-direct2" : "xterm-256color";
}

/* The colour ncurses is given for c (as the terminal shows it). */
static int curses_colour(const struct peer *p, uint32_t c)
{
    c = color_reduce(c, p->depth);
    switch (color_kind(c)) {
    case COLOR_KIND_INDEX:
        if (p->depth == COLOR_DEPTH_RGB && color_index(c) >= DIRECT_MIN)
            c = color_xterm_rgb(color_index(c));
        else
            return color_index(c);
        /* fall through: an RGB value now */
    case COLOR_KIND_RGB: {
        int v = (int)(c & 0xffffffu);
        return v < DIRECT_MIN ? DIRECT_MIN : v;
    }
    default:
        return -1;
    }
}

/* The COLOR_* value the terminal shows for ncurses colour v. */
static uint32_t shown_colour(const struct peer *p, int v)
{
    if (v < 0)
        return COLOR_DEFAULT;
    if (p->depth == COLOR_DEPTH_RGB && v >= DIRECT_MIN)
        return COLOR_RGB(v >> 16, v >> 8, v);
    return COLOR_INDEX(v);
}

void peer_view(const struct peer *p, const struct frame *f,
               struct frame *out)
{
    size_t n = (size_t)f->w * (size_t)f->h;
    for (size_t i = 0; i < n; i++) {
        const struct cell *c = &f->cells[i];
        out->cells[i] = cell_make(cell_ch(c), cell_attr(c),
                                  shown_colour(p, curses_colour(p, c->fg)),
                                  shown_colour(p, curses_colour(p, c->bg)));
    }
}

/* The extended pair of (fg, bg), made on first use; -1 when ncurses has no
 * pair left. */
static int pair_of(struct peer *p, int fg, int bg)
{
    if (fg < 0 && bg < 0)
        return 0;
    unsigned hsh = ((unsigned)fg * 2654435761u) ^ ((unsigned)bg * 40503u);
    for (unsigned i = 0;; i++) {
        struct pair_slot *s = &p->slots[(hsh + i) & (PAIR_SLOTS - 1)];
        if (s->pair && s->fg == fg && s->bg == bg)
            return s->pair;
        if (!s->pair) {
            if (p->next_pair >= COLOR_PAIRS ||
                init_extended_pair(p->next_pair, fg, bg) == ERR)
                return -1;
            s->fg = fg;
            s->bg = bg;
            s->pair = p->next_pair++;
            return s->pair;
        }
    }
}

struct peer *peer_new(int w, int h, enum color_depth d)
{
    struct peer *p = calloc(1, sizeof *p);
    if (!p)
        return NULL;
    p->depth = d;
    p->w = w;
    p->h = h;
    p->next_pair = 1;
    p->slots = calloc(PAIR_SLOTS, sizeof *p->slots);
    p->out = tmpfile();
    p->in = fopen("/dev/null", "r");
    if (!p->slots || !p->out || !p->in) {
        fprintf(stderr, "peer: out of memory or no temporary file\n");
        peer_free(p);
        return NULL;
    }
    /* UTF-8 output for the half blocks; the size from the environment
     * (the output is no terminal to ask). */
    if (!setlocale(LC_CTYPE, "C.UTF-8")) {
        fprintf(stderr, "peer: no C.UTF-8 locale\n");
        peer_free(p);
        return NULL;
    }
    char cols[16], lines[16];
    snprintf(cols, sizeof cols, "%d", w);
    snprintf(lines, sizeof lines, "%d", h);
    setenv("COLUMNS", cols, 1);
    setenv("LINES", lines, 1);
    p->scr = newterm(peer_term(p), p->out, p->in);
    if (!p->scr) {
        fprintf(stderr, "peer: ncurses knows no terminal %s (install "
                        "ncurses-term)\n", peer_term(p));
        peer_free(p);
        return NULL;
    }
    if (LINES != h || COLS != w)
        resizeterm(h, w);
    start_color();
    use_default_colors();
    noecho();
    curs_set(0);
    leaveok(stdscr, TRUE);
    idlok(stdscr, TRUE);
    idcok(stdscr, TRUE);
    scrollok(stdscr, FALSE);
    typeahead(-1);
    return p;
}

void peer_free(struct peer *p)
{
    if (!p)
        return;
    if (p->scr) {
        endwin();
        delscreen(p->scr);
    }
    if (p->out)
        fclose(p->out);
    if (p->in)
        fclose(p->in);
    free(p->slots);
    free(p->buf);
    free(p);
}

int peer_frame(struct peer *p, const struct frame *f,
               const unsigned char **bytes, size_t *n)
{
    for (int y = 0; y < p->h; y++)
        for (int x = 0; x < p->w; x++) {
            const struct cell *c = &f->cells[(size_t)y * (size_t)f->w +
                                             (size_t)x];
            int pair = pair_of(p, curses_colour(p, c->fg),
                               curses_colour(p, c->bg));
            if (pair < 0) {
                fprintf(stderr, "peer: out of colour pairs (%d)\n",
                        COLOR_PAIRS);
                return -1;
            }
            unsigned a = cell_attr(c);
            attr_t at = (a & ATTR_BOLD ? WA_BOLD : 0) |
                        (a & ATTR_UNDERLINE ? WA_UNDERLINE : 0) |
                        (a & ATTR_REVERSE ? WA_REVERSE : 0);
            wchar_t wch[2] = {(wchar_t)cell_ch(c), 0};
            cchar_t cc;
            setcchar(&cc, wch, at, 0, &pair);
            /* the bottom right cell is stored but returns ERR */
            mvadd_wch(y, x, &cc);
        }
    wnoutrefresh(stdscr);
    doupdate();
    fflush(p->out);
    int fd = fileno(p->out);
    struct stat st;
    if (fstat(fd, &st) != 0) {
        perror("peer: fstat");
        return -1;
    }
    size_t len = (size_t)st.st_size;
    if (len > p->cap) {
        free(p->buf);
        p->cap = len * 2;
        p->buf = malloc(p->cap);
        if (!p->buf) {
            p->cap = 0;
            fprintf(stderr, "peer: out of memory\n");
            return -1;
        }
    }
    if (len && pread(fd, p->buf, len, 0) != (ssize_t)len) {
        perror("peer: pread");
        return -1;
    }
    if (ftruncate(fd, 0) != 0 || lseek(fd, 0, SEEK_SET) != 0) {
        perror("peer: truncate");
        return -1;
    }
    *bytes = p->buf;
    *n = len;
    return 0;
}

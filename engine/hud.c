/*
 * hud.c - what is drawn over the 3D view: the stats line, the minimap, the
 * pointer to the nearest player, the message stack, the help line and the
 * overlays (help, the quit question, the player list).
 *
 * Layout on a W x H frame:
 *
 *     row 0      stats line (a bar the whole width)
 *     rows 1..   minimap at the left, in a frame: map cells around the
 *                viewer, two columns per cell so that a cell is about
 *                square on screen; the pointer and the notice at the right
 *     above      the message stack, newest lowest, centred
 *     row H-1    help line, centred (the keys)
 *     centre     an overlay, in a frame, over everything
 *
 * The minimap has its own glyphs, so it never reads as part of the view:
 * walls are solid (a '#' in reverse video in the seed look, a background
 * colour in the others), floor is blank, doors are '=' or '|', the viewer an arrow
 * in 8 directions and other players their letters in their colours.  Its
 * box is drawn whole (cells off the map are walls), so what lies outside
 * the box is exactly the view.
 *
 * Everything is clipped: a 1x1 frame gets the first character of the stats
 * line and nothing else.  The minimap is only drawn where it fits whole.
 */
#include "w3d/render.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "w3d/fmt.h"

enum {
    MINIMAP_X = 0,       /* left column of the box */
    MINIMAP_Y = 1,       /* top row: just below the stats line */
    MINIMAP_CELL_COLS = 2, /* screen columns per map cell */
    MINIMAP_MIN_CELLS = 3, /* smallest window, cells across and down */
    HUD_BOTTOM_ROWS = 2, /* at least the help line and one message */
    MESSAGES_MAX = 4,    /* message lines shown at once */
    STATS_MAX = 160,     /* longest stats text, bytes */
    LINE_MAX_CHARS = 160 /* longest overlay or message line, bytes */
};

/* Map cells shown across and down in each mode, odd (the viewer sits in
 * the middle). */
static const int mode_cells[HUD_MINIMAP_MODES][2] = {
    {7, 7},   /* small */
    {15, 11}, /* large */
    {0, 0},   /* off */
};

/* Glyphs, UTF-8 and ASCII. */
enum {
    BOX_H = 0x2500, BOX_V = 0x2502, BOX_TL = 0x250c, BOX_TR = 0x2510,
    BOX_BL = 0x2514, BOX_BR = 0x2518
};

static int odd_at_most(int v, int max)
{
    if (v > max)
        v = max;
    return v % 2 ? v : v - 1;
}

void render_minimap_rect(int fw, int fh, enum hud_minimap m, struct rect *r)
{
    *r = (struct rect){MINIMAP_X, MINIMAP_Y, 0, 0};
    if ((unsigned)m >= HUD_MINIMAP_MODES || m == HUD_MINIMAP_OFF)
        return;
    /* At most a third of the width and what the rows leave free. */
    int cw = odd_at_most((fw / 3 - 2) / MINIMAP_CELL_COLS, mode_cells[m][0]);
    int ch = odd_at_most(fh - MINIMAP_Y - HUD_BOTTOM_ROWS - 2,
                         mode_cells[m][1]);
    if (cw < MINIMAP_MIN_CELLS || ch < MINIMAP_MIN_CELLS)
        return;
    r->w = cw * MINIMAP_CELL_COLS + 2;
    r->h = ch + 2;
}

/* Map cell of a coordinate, safe for any double (the HUD may be given a pose
 * outside the map by w3d-render). */
static long cell_of(double v)
{
    double f = floor(v);
    if (!(f > -1e9))
        return -1000000000L;
    if (f > 1e9)
        return 1000000000L;
    return (long)f;
}

void render_minimap_window(int fw, int fh, enum hud_minimap m, double px,
                           double py, struct minimap_window *mw)
{
    render_minimap_rect(fw, fh, m, &mw->r);
    const struct rect *r = &mw->r;
    mw->in = (struct rect){r->x + 1, r->y + 1, r->w ? r->w - 2 : 0,
                           r->h ? r->h - 2 : 0};
    mw->cells_w = mw->in.w / MINIMAP_CELL_COLS;
    mw->cells_h = mw->in.h;
    mw->cx = cell_of(px);
    mw->cy = cell_of(py);
}

bool render_minimap_at(const struct minimap_window *mw, double x, double y,
                       int *sx, int *sy)
{
    long dx = cell_of(x) - mw->cx, dy = cell_of(y) - mw->cy;
    if (mw->r.w == 0 || labs(dx) > mw->cells_w / 2 ||
        labs(dy) > mw->cells_h / 2)
        return false;
    if (sx && sy) {
        *sx = mw->in.x + (mw->cells_w / 2 + (int)dx) * MINIMAP_CELL_COLS;
        *sy = mw->in.y + mw->cells_h / 2 + (int)dy;
    }
    return true;
}

bool render_minimap_shows(int fw, int fh, enum hud_minimap m, double px,
                          double py, double ox, double oy)
{
    struct minimap_window mw;
    render_minimap_window(fw, fh, m, px, py, &mw);
    return render_minimap_at(&mw, ox, oy, NULL, NULL);
}

/* --- small drawing helpers -------------------------------------------------- */

/* A cell, if it is on the frame. */
static void put(struct frame *f, int x, int y, struct cell c)
{
    if (x >= 0 && y >= 0 && x < f->w && y < f->h)
        *frame_at(f, x, y) = c;
}

static void blank_row(struct frame *f, int y, unsigned attr, uint32_t fg,
                      uint32_t bg)
{
    for (int x = 0; x < f->w; x++)
        put(f, x, y, cell_make(' ', attr, fg, bg));
}

static void centred(struct frame *f, int y, const char *s, unsigned attr,
                    uint32_t fg, uint32_t bg)
{
    int n = (int)strlen(s);
    frame_text(f, n < f->w ? (f->w - n) / 2 : 0, y, s, attr, fg, bg);
}

/* Attributes the seed's HUD uses where the colour looks use colours. */
static unsigned seed_only(const struct style *st, unsigned attr)
{
    return st->look == LOOK_SEED ? attr : 0;
}

/* A player's colour in a look (the seed's: none, as it always was). */
static uint32_t player_colour(const struct style *st,
                              const struct look_colors *lc, int colour)
{
    return st->look == LOOK_SEED || colour < 0
               ? COLOR_DEFAULT
               : lc->player_solid[colour % LOOK_PLAYER_COLOURS];
}

/* A frame around rectangle r (its border cells), in UTF-8 box drawing or
 * ASCII. */
static void box(const struct style *st, struct frame *f, const struct rect *r,
                uint32_t fg, uint32_t bg)
{
    bool u = st->utf8;
    uint32_t h = u ? BOX_H : '-', v = u ? BOX_V : '|';
    uint32_t tl = u ? BOX_TL : '+', tr = u ? BOX_TR : '+';
    uint32_t bl = u ? BOX_BL : '+', br = u ? BOX_BR : '+';
    int x1 = r->x + r->w - 1, y1 = r->y + r->h - 1;
    for (int x = r->x + 1; x < x1; x++) {
        put(f, x, r->y, cell_make(h, 0, fg, bg));
        put(f, x, y1, cell_make(h, 0, fg, bg));
    }
    for (int y = r->y + 1; y < y1; y++) {
        put(f, r->x, y, cell_make(v, 0, fg, bg));
        put(f, x1, y, cell_make(v, 0, fg, bg));
    }
    put(f, r->x, r->y, cell_make(tl, 0, fg, bg));
    put(f, x1, r->y, cell_make(tr, 0, fg, bg));
    put(f, r->x, y1, cell_make(bl, 0, fg, bg));
    put(f, x1, y1, cell_make(br, 0, fg, bg));
}

/* The arrow for a direction, 0 = east, clockwise (y grows south), in
 * eighths of a turn: UTF-8 arrows or ASCII. */
static uint32_t arrow8(double deg, bool utf8)
{
    static const uint32_t u[8] = {0x2192, 0x2198, 0x2193, 0x2199,
                                  0x2190, 0x2196, 0x2191, 0x2197};
    static const char a[8] = {'>', '\\', 'v', '/', '<', '\\', '^', '/'};
    double q = floor(fmod(fmod(deg, 360.0) + 360.0 + 22.5, 360.0) / 45.0);
    int i = ((int)q % 8 + 8) % 8;
    return utf8 ? u[i] : (uint32_t)(unsigned char)a[i];
}

/* --- the minimap ---------------------------------------------------------- */

/* A player's letter in its cell: the left column if free, else the right
 * one (the viewer's arrow is always in the left column of its cell). */
static void mark(const struct style *st, const struct look_colors *lc,
                 const struct minimap_window *mw, struct sprite *p,
                 struct frame *f)
{
    int sx, sy;
    p->on_minimap = render_minimap_at(mw, p->x, p->y, &sx, &sy);
    if (!p->on_minimap)
        return;
    struct cell *left = frame_at(f, sx, sy);
    bool taken = cell_ch(left) != ' ';
    *frame_at(f, sx + (taken ? 1 : 0), sy) =
        cell_make((unsigned char)p->letter, ATTR_BOLD,
                  player_colour(st, lc, p->colour), lc->hud.map_floor_bg);
}

static void draw_minimap(const struct render_opts *o, const struct style *st,
                         const struct look_colors *lc, const struct map *m,
                         const struct hud *hud, struct sprite *others, int n,
                         struct frame *f)
{
    const struct look_hud *hc = &lc->hud;
    struct minimap_window mw;
    render_minimap_window(f->w, f->h, hud->minimap, hud->x, hud->y, &mw);
    if (mw.r.w == 0)
        return;
    box(st, f, &mw.r, hc->map_frame, hc->map_bg);
    for (int y = 0; y < mw.cells_h; y++)
        for (int x = 0; x < mw.cells_w; x++) {
            long mx = mw.cx + x - mw.cells_w / 2, my = mw.cy + y - mw.cells_h / 2;
            struct cell c;
            if (map_is_door(m, mx, my)) {
                const struct door *d = NULL;
                int k = map_door_index(m, mx, my);
                if (o->doors && k >= 0)
                    d = &o->doors[k];
                bool open = d && d->pos > 0;
                uint32_t g = open ? ' ' : map_door_we(m, mx, my) ? '=' : '|';
                c = cell_make(g, ATTR_BOLD, hc->map_door, hc->map_floor_bg);
            } else if (map_is_wall(m, mx, my)) {
                /* solid: in the seed look a '#' in reverse video (a block
                 * that still reads as a wall as plain text), else a
                 * space on the wall colour */
                c = st->look == LOOK_SEED
                        ? cell_make('#', ATTR_REVERSE, COLOR_DEFAULT,
                                    COLOR_DEFAULT)
                        : cell_make(' ', 0, hc->map_wall, hc->map_wall_bg);
            } else {
                c = cell_make(' ', 0, hc->map_floor, hc->map_floor_bg);
            }
            int sx = mw.in.x + x * MINIMAP_CELL_COLS;
            for (int k = 0; k < MINIMAP_CELL_COLS; k++)
                *frame_at(f, sx + k, mw.in.y + y) = c;
        }
    int mx, my;
    render_minimap_at(&mw, hud->x, hud->y, &mx, &my);
    *frame_at(f, mx, my) = cell_make(arrow8(hud->heading_deg, st->utf8),
                                     ATTR_BOLD,
                                     st->look == LOOK_SEED ? COLOR_DEFAULT
                                                           : hc->me,
                                     hc->map_floor_bg);
    for (int i = 0; i < n; i++)
        mark(st, lc, &mw, &others[i], f);
}

/* --- the stats line, the pointer, the notice ----------------------------------- */

size_t render_stats_text(const struct hud *hud, int w, char *line,
                         size_t cap)
{
    /* Fields left to right; when the row is too narrow the highest rank
     * goes first (rank 0 never). */
    enum { FIELDS = 8, FIELD_MAX = 48 };
    char text[FIELDS][FIELD_MAX];
    struct fmt t[FIELDS];
    int rank[FIELDS], n = 0;
    for (int i = 0; i < FIELDS; i++)
        fmt_init(&t[i], text[i], FIELD_MAX);
    if (hud->letter) {
        fmt_str(&t[n], "Player ");
        fmt_char(&t[n], hud->letter);
        rank[n++] = 0;
    }
    fmt_str(&t[n], "X=");
    fmt_fixed(&t[n], hud->x, 2);
    fmt_str(&t[n], " Y=");
    fmt_fixed(&t[n], hud->y, 2);
    fmt_str(&t[n], " Heading=");
    fmt_fixed(&t[n], hud->heading_deg, 1);
    rank[n++] = 0;
    if (hud->score) {
        fmt_str(&t[n], hud->score);
        rank[n++] = 1;
    }
    if (hud->deaths) {
        fmt_str(&t[n], hud->deaths);
        rank[n++] = 6;
    }
    if (hud->round) {
        fmt_str(&t[n], hud->round);
        rank[n++] = 3;
    }
    if (hud->fps >= 0) {
        fmt_str(&t[n], "FPS=");
        fmt_fixed(&t[n], hud->fps, 0);
        rank[n++] = 4;
    }
    if (hud->online >= 0) {
        fmt_str(&t[n], "Online=");
        fmt_int(&t[n], hud->online);
        rank[n++] = 2;
    }
    if (hud->rtt_ms > 0) {
        fmt_str(&t[n], "RTT=");
        fmt_fixed(&t[n], hud->rtt_ms, 0);
        fmt_str(&t[n], "ms");
        rank[n++] = 5;
    }
    /* A field's length as shown (cut at FIELD_MAX - 1). */
    int shown[FIELDS];
    bool keep[FIELDS];
    int width = -3;
    for (int i = 0; i < n; i++) {
        keep[i] = true;
        shown[i] = t[i].len < FIELD_MAX ? (int)t[i].len : FIELD_MAX - 1;
        width += shown[i] + 3;
    }
    while (width > w - 2) {
        int worst = -1;
        for (int i = 0; i < n; i++)
            if (keep[i] && rank[i] > 0 && (worst < 0 || rank[i] > rank[worst]))
                worst = i;
        if (worst < 0)
            break;
        keep[worst] = false;
        width -= shown[worst] + 3;
    }
    struct fmt l;
    fmt_init(&l, line, cap);
    for (int i = 0; i < n; i++)
        if (keep[i] && l.len < cap) {
            if (l.len)
                fmt_str(&l, " | ");
            fmt_str(&l, text[i]);
        }
    return l.len;
}

static void draw_stats(const struct style *st, const struct look_hud *hc,
                       const struct hud *hud, struct frame *f)
{
    char line[STATS_MAX];
    render_stats_text(hud, f->w, line, sizeof line);
    unsigned attr = seed_only(st, ATTR_REVERSE);
    blank_row(f, 0, attr, hc->stats_fg, hc->stats_bg);
    frame_text(f, 1, 0, line, attr, hc->stats_fg, hc->stats_bg);
}

/* Where the nearest player is when none is in sight: "B 12 ->" at the
 * right of row 1, its letter in its colour, the arrow relative to the
 * viewer's heading (up is ahead). */
static void draw_pointer(const struct style *st, const struct look_colors *lc,
                         const struct hud *hud, struct frame *f)
{
    if (!hud->pointer || f->h < 3)
        return;
    const struct look_hud *hc = &lc->hud;
    char s[32];
    double d = hud->pointer_dist;
    struct fmt t;
    fmt_init(&t, s, sizeof s);
    fmt_char(&t, ' ');
    fmt_char(&t, hud->pointer_letter);
    fmt_char(&t, ' ');
    fmt_fixed(&t, d < 0 ? 0 : d > 9999 ? 9999 : d, 0);
    fmt_char(&t, ' ');
    int n = (int)strlen(s); /* a letter 0 ends it, as before */
    int x = f->w - n - 2;
    if (x < 0)
        return;
    unsigned attr = ATTR_BOLD | seed_only(st, ATTR_REVERSE);
    frame_text(f, x, 1, s, attr, hc->msg_fg, hc->msg_bg);
    put(f, x + 1, 1, cell_make((unsigned char)hud->pointer_letter, attr,
                               st->look == LOOK_SEED
                                   ? COLOR_DEFAULT
                                   : player_colour(st, lc,
                                                   hud->pointer_colour),
                               hc->msg_bg));
    /* bearing 0 is ahead: up on screen, which arrow8() calls 270 */
    put(f, x + n, 1, cell_make(arrow8(hud->pointer_bearing - 90, st->utf8),
                               attr, hc->msg_fg, hc->msg_bg));
    put(f, x + n + 1, 1, cell_make(' ', attr, hc->msg_fg, hc->msg_bg));
}

/* A note for this player centred on row y, bold. */
static void note_row(const struct style *st, const struct look_hud *hc,
                     const char *text, int y, struct frame *f)
{
    char s[LINE_MAX_CHARS];
    snprintf(s, sizeof s, " %s ", text);
    centred(f, y, s, ATTR_BOLD | seed_only(st, ATTR_REVERSE), hc->msg_fg,
            hc->msg_bg);
}

/* The notice on row 2 ("look: 256"), the status under it (or there). */
static void draw_notice(const struct style *st, const struct look_hud *hc,
                        const struct hud *hud, struct frame *f)
{
    int y = 2;
    if (hud->notice && hud->notice[0] && f->h >= 4)
        note_row(st, hc, hud->notice, y++, f);
    if (hud->status && hud->status[0] && f->h >= y + 2)
        note_row(st, hc, hud->status, y, f);
}

/* The crosshair at the centre of the view, over what is there. */
static void draw_aim(const struct style *st, const struct look_colors *lc,
                     const struct hud *hud, struct frame *f)
{
    if (hud->aim == HUD_AIM_NONE || f->w < 3 || f->h < 5)
        return;
    static const char glyph[] = {' ', '+', '*', 'X', 'x'};
    const struct look_hud *hc = &lc->hud;
    struct cell *c = frame_at(f, f->w / 2, f->h / 2);
    uint32_t fg = hud->aim == HUD_AIM_FLASH ? hc->aim_flash
                  : hud->aim == HUD_AIM_HIT ? hc->aim_hit
                                             : hc->aim;
    /* (in half blocks the cell's lower pixel stays as its background) */
    *c = cell_make((unsigned char)glyph[hud->aim], ATTR_BOLD,
                   st->look == LOOK_SEED ? COLOR_DEFAULT : fg,
                   st->look == LOOK_SEED ? COLOR_DEFAULT : c->bg);
}

/* --- the bottom lines ------------------------------------------------------------ */

/* The help line from hints: as many as fit, dropping the lowest rank
 * first, never rank 0. */
static void draw_hints(const struct look_hud *hc, const struct hud *hud,
                       struct frame *f)
{
    enum { HINTS_MAX = 16, HINT_GAP = 2 };
    int n = hud->n_hints < HINTS_MAX ? hud->n_hints : HINTS_MAX;
    bool keep[HINTS_MAX];
    int width = 0, kept = 0;
    for (int i = 0; i < n; i++) {
        keep[i] = true;
        width += (int)strlen(hud->hints[i].text) + (kept++ ? HINT_GAP : 0);
    }
    while (width > f->w) {
        int worst = -1;
        for (int i = 0; i < n; i++)
            if (keep[i] && hud->hints[i].rank > 0 &&
                (worst < 0 || hud->hints[i].rank > hud->hints[worst].rank))
                worst = i;
        if (worst < 0)
            break;
        keep[worst] = false;
        width -= (int)strlen(hud->hints[worst].text) + (--kept ? HINT_GAP : 0);
    }
    char s[LINE_MAX_CHARS];
    size_t len = 0;
    for (int i = 0; i < n; i++) {
        if (!keep[i])
            continue;
        int k = snprintf(s + len, sizeof s - len, "%s%s", len ? "  " : "",
                         hud->hints[i].text);
        if (k < 0 || (size_t)k >= sizeof s - len)
            break;
        len += (size_t)k;
    }
    s[len] = 0;
    centred(f, f->h - 1, s, 0, hc->help_fg, hc->help_bg);
}

static void draw_messages(const struct style *st, const struct look_colors *lc,
                          const struct hud *hud, struct frame *f)
{
    const struct look_hud *hc = &lc->hud;
    struct hud_message one = {hud->message, -1, 0};
    const struct hud_message *m = hud->messages;
    int n = hud->n_messages;
    if (n <= 0 && hud->message && hud->message[0]) {
        m = &one;
        n = 1;
    }
    /* Newest lowest, just above the help line; never over the stats line
     * or the minimap's rows. */
    int first = n > MESSAGES_MAX ? n - MESSAGES_MAX : 0;
    for (int i = n - 1, y = f->h - 2; i >= first && y >= 3; i--, y--) {
        if (!m[i].text || !m[i].text[0])
            continue;
        char s[LINE_MAX_CHARS];
        snprintf(s, sizeof s, " %s ", m[i].text);
        bool coloured = m[i].colour >= 0 && st->look != LOOK_SEED;
        uint32_t fg = coloured && m[i].name_len <= 0
                          ? player_colour(st, lc, m[i].colour)
                          : hc->msg_fg;
        uint32_t bg = coloured ? hc->panel_bg : hc->msg_bg;
        unsigned attr = ATTR_BOLD | seed_only(st, ATTR_REVERSE);
        centred(f, y, s, attr, fg, bg);
        if (coloured && m[i].name_len > 0) {
            /* the name in its player's colour (centred() put s at x) */
            int n = (int)strlen(s);
            int x = n < f->w ? (f->w - n) / 2 : 0;
            uint32_t nf = player_colour(st, lc, m[i].colour);
            for (int k = 0; k < m[i].name_len && 1 + k < n; k++)
                put(f, x + 1 + k, y,
                    cell_make((unsigned char)s[1 + k], attr, nf, bg));
        }
    }
}

/* --- overlays ---------------------------------------------------------------------- */

/* A panel of n lines centred on the frame, in a frame. */
static void panel(const struct style *st, const struct look_hud *hc,
                  const char *const *lines, int n, struct frame *f)
{
    int w = 0;
    for (int i = 0; i < n; i++) {
        int k = (int)strlen(lines[i]);
        w = k > w ? k : w;
    }
    struct rect r = {0, 0, w + 4, n + 2};
    if (r.w > f->w)
        r.w = f->w;
    if (r.h > f->h)
        r.h = f->h;
    r.x = (f->w - r.w) / 2;
    r.y = (f->h - r.h) / 2;
    for (int y = r.y; y < r.y + r.h; y++)
        for (int x = r.x; x < r.x + r.w; x++)
            put(f, x, y, cell_make(' ', seed_only(st, ATTR_REVERSE),
                                   hc->text_fg, hc->panel_bg));
    box(st, f, &r, hc->map_frame, hc->panel_bg);
    for (int i = 0; i < n && 1 + i < r.h - 1; i++)
        frame_text(f, r.x + 2, r.y + 1 + i, lines[i],
                   seed_only(st, ATTR_REVERSE), hc->text_fg, hc->panel_bg);
}

/* The compass word for a bearing relative to the viewer. */
static const char *relative(double bearing)
{
    static const char *const w[8] = {"ahead", "ahead right", "right",
                                     "behind right", "behind", "behind left",
                                     "left", "ahead left"};
    double q = floor(fmod(fmod(bearing, 360.0) + 360.0 + 22.5, 360.0) / 45.0);
    return w[((int)q % 8 + 8) % 8];
}

static void draw_list(const struct style *st, const struct look_colors *lc,
                      const struct hud *hud, struct frame *f)
{
    enum { LIST_ROWS_MAX = 40 };
    char text[LIST_ROWS_MAX + 1][LINE_MAX_CHARS];
    const char *lines[LIST_ROWS_MAX + 1];
    int n = 0;
    snprintf(text[n++], LINE_MAX_CHARS, "%-3s %-16s %5s %4s %4s  %-16s %6s",
             "", "player", "score", "hits", "dead", "where", "online");
    for (int i = 0; i < hud->n_list && n <= LIST_ROWS_MAX; i++) {
        const struct hud_entry *e = &hud->list[i];
        char where[32];
        if (e->dist < 0)
            snprintf(where, sizeof where, "(you)");
        else
            snprintf(where, sizeof where, "%.0f %s", e->dist,
                     relative(e->bearing));
        long sec = e->seconds > 0 && e->seconds < 1e7 ? (long)e->seconds : 0;
        snprintf(text[n++], LINE_MAX_CHARS,
                 "%c   %-16.16s %5d %4d %4d  %-16.16s %3ld:%02ld", e->letter,
                 e->name ? e->name : "", e->score, e->hits, e->deaths, where,
                 sec / 60, sec % 60);
    }
    for (int i = 0; i < n; i++)
        lines[i] = text[i];
    panel(st, &lc->hud, lines, n, f);
    /* the letters in their colours */
    int w = 0;
    for (int i = 0; i < n; i++) {
        int k = (int)strlen(lines[i]);
        w = k > w ? k : w;
    }
    int x0 = (f->w - (w + 4 > f->w ? f->w : w + 4)) / 2 + 2;
    int y0 = (f->h - (n + 2 > f->h ? f->h : n + 2)) / 2 + 1;
    for (int i = 1; i < n; i++) {
        const struct hud_entry *e = &hud->list[i - 1];
        if (y0 + i < f->h && x0 < f->w && st->look != LOOK_SEED)
            put(f, x0, y0 + i,
                cell_make((unsigned char)e->letter, ATTR_BOLD,
                          player_colour(st, lc, e->colour),
                          lc->hud.panel_bg));
    }
}

static void draw_overlay(const struct style *st, const struct look_colors *lc,
                         const struct hud *hud, struct frame *f)
{
    static const char *const quit[] = {"Quit? (y/n)"};
    switch (hud->overlay) {
    case HUD_OVERLAY_HELP:
        if (hud->n_help_lines > 0)
            panel(st, &lc->hud, hud->help_lines, hud->n_help_lines, f);
        break;
    case HUD_OVERLAY_QUIT:
        panel(st, &lc->hud, quit, 1, f);
        break;
    case HUD_OVERLAY_LIST:
        draw_list(st, lc, hud, f);
        break;
    default:
        break;
    }
}

/* The line being typed on the bottom row: the label, the end of the text
 * that fits, and a cursor after it. */
static void draw_line(const struct style *st, const struct look_hud *hc,
                      const struct hud *hud, struct frame *f)
{
    int y = f->h - 1;
    unsigned attr = seed_only(st, ATTR_REVERSE);
    blank_row(f, y, attr, hc->text_fg, hc->panel_bg);
    int x = frame_text(f, 1, y, hud->line_label, attr | ATTR_BOLD,
                       hc->text_fg, hc->panel_bg);
    const char *t = hud->line_text ? hud->line_text : "";
    int room = f->w - x - 2, len = (int)strlen(t);
    x = frame_text(f, x, y, len > room && room > 0 ? t + len - room : t,
                   attr, hc->text_fg, hc->panel_bg);
    put(f, x, y, cell_make('_', ATTR_BOLD | attr, hc->text_fg, hc->panel_bg));
}

void render_hud(const struct render_opts *o, const struct style *st,
                const struct map *m, const struct hud *hud,
                struct sprite *others, int n, struct frame *f)
{
    const struct look_colors *lc = &o->looks.c[st->look];
    const struct look_hud *hc = &lc->hud;
    for (int i = 0; i < n; i++)
        others[i].on_minimap = false;
    draw_aim(st, lc, hud, f);
    draw_stats(st, hc, hud, f);
    draw_minimap(o, st, lc, m, hud, others, n, f);
    draw_pointer(st, lc, hud, f);
    draw_notice(st, hc, hud, f);
    if (f->h >= 3 && hud->line_label) {
        draw_line(st, hc, hud, f);
    } else if (f->h >= 3 && (hud->help || hud->n_hints > 0)) {
        blank_row(f, f->h - 1, 0, hc->help_fg, hc->help_bg);
        if (hud->n_hints > 0)
            draw_hints(hc, hud, f);
        else
            centred(f, f->h - 1, hud->help, 0, hc->help_fg, hc->help_bg);
    }
    if (f->h >= 4)
        draw_messages(st, lc, hud, f);
    if (hud->n_banner > 0)
        panel(st, hc, hud->banner, hud->n_banner, f);
    draw_overlay(st, lc, hud, f);
}

void render_prompt(const struct render_opts *o, const struct style *st,
                   const char *const *lines, int n, const char *label,
                   const char *text, struct frame *f)
{
    enum { PROMPT_LINES = 12 };
    const struct look_hud *hc = &o->looks.c[st->look].hud;
    frame_fill(f, cell_make(' ', 0, COLOR_DEFAULT, COLOR_DEFAULT));
    const char *all[PROMPT_LINES + 1];
    char field[LINE_MAX_CHARS];
    int k = 0;
    for (int i = 0; i < n && k < PROMPT_LINES; i++)
        all[k++] = lines[i];
    snprintf(field, sizeof field, "%s%s_", label, text);
    all[k++] = field;
    panel(st, hc, all, k, f);
}

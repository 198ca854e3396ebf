/*
 * hud.c - what is drawn over the 3D view: the stats line, the minimap, the
 * message line and the help line.
 *
 * Layout on a W x H frame:
 *
 *     row 0      stats line (reverse video, the whole width)
 *     rows 1..   minimap at the left: a window of map cells centred on the
 *                viewer, at most MINIMAP_MAX_W x MINIMAP_MAX_H, shrunk (and
 *                kept odd, so the viewer sits in the middle) on small frames
 *     row H-2    message line, centred ("B joined")
 *     row H-1    help line, centred (the keys)
 *
 * Everything is clipped: a 1x1 frame gets the first character of the stats
 * line and nothing else.  The minimap is only drawn where it fits whole.
 */
#include "w3d/render.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum {
    MINIMAP_MAX_W = 21, /* columns, odd */
    MINIMAP_MAX_H = 11, /* rows, odd */
    MINIMAP_MIN_W = 5,
    MINIMAP_MIN_H = 3,
    MINIMAP_X = 0,      /* left column */
    MINIMAP_Y = 1,      /* top row: just below the stats line */
    HUD_BOTTOM_ROWS = 2, /* message and help lines */
    STATS_MAX = 160      /* longest stats text, bytes */
};

static int odd_at_most(int v, int max)
{
    if (v > max)
        v = max;
    return v % 2 ? v : v - 1;
}

void render_minimap_rect(int fw, int fh, struct rect *r)
{
    int w = odd_at_most(fw / 3, MINIMAP_MAX_W);
    int h = odd_at_most(fh - MINIMAP_Y - HUD_BOTTOM_ROWS, MINIMAP_MAX_H);
    if (w < MINIMAP_MIN_W || h < MINIMAP_MIN_H)
        w = h = 0;
    *r = (struct rect){MINIMAP_X, MINIMAP_Y, w, h};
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

void render_minimap_window(int fw, int fh, double px, double py,
                           struct minimap_window *mw)
{
    render_minimap_rect(fw, fh, &mw->r);
    mw->cx = cell_of(px);
    mw->cy = cell_of(py);
}

bool render_minimap_at(const struct minimap_window *mw, double x, double y,
                       int *sx, int *sy)
{
    const struct rect *r = &mw->r;
    long dx = cell_of(x) - mw->cx, dy = cell_of(y) - mw->cy;
    if (r->w == 0 || labs(dx) > r->w / 2 || labs(dy) > r->h / 2)
        return false;
    if (sx && sy) {
        *sx = r->x + r->w / 2 + (int)dx;
        *sy = r->y + r->h / 2 + (int)dy;
    }
    return true;
}

bool render_minimap_shows(int fw, int fh, double px, double py, double ox,
                          double oy)
{
    struct minimap_window mw;
    render_minimap_window(fw, fh, px, py, &mw);
    return render_minimap_at(&mw, ox, oy, NULL, NULL);
}

/* The colour a player's letter has on the minimap in look lc (the seed's:
 * none, as it always was). */
static uint32_t letter_colour(const struct style *st,
                              const struct look_colors *lc, int colour)
{
    return st->look == LOOK_SEED
               ? COLOR_DEFAULT
               : lc->player_solid[colour % LOOK_PLAYER_COLOURS];
}

/* A player's letter on the window, never over the viewer's own arrow (the
 * middle). */
static void mark(const struct style *st, const struct look_colors *lc,
                 const struct minimap_window *mw, struct sprite *p,
                 struct frame *f)
{
    int sx, sy;
    p->on_minimap = render_minimap_at(mw, p->x, p->y, &sx, &sy);
    if (p->on_minimap &&
        (sx != mw->r.x + mw->r.w / 2 || sy != mw->r.y + mw->r.h / 2))
        *frame_at(f, sx, sy) =
            cell_make((unsigned char)p->letter, ATTR_BOLD,
                      letter_colour(st, lc, p->colour), lc->hud.map_bg);
}

/* The viewer's arrow: the nearest of the four axis directions
 * (0 degrees is east, 90 south, as on the map). */
static char arrow(double heading_deg)
{
    static const char arrows[4] = {'>', 'v', '<', '^'};
    double q = floor(fmod(heading_deg + 45.0, 360.0) / 90.0);
    int i = (int)q;
    return arrows[(i % 4 + 4) % 4];
}

static void draw_minimap(const struct style *st, const struct look_colors *lc,
                         const struct map *m, const struct hud *hud,
                         struct sprite *others, int n, struct frame *f)
{
    const struct look_hud *hc = &lc->hud;
    struct minimap_window mw;
    render_minimap_window(f->w, f->h, hud->x, hud->y, &mw);
    const struct rect *r = &mw.r;
    if (r->w == 0)
        return;
    for (int y = 0; y < r->h; y++)
        for (int x = 0; x < r->w; x++) {
            long mx = mw.cx + x - r->w / 2, my = mw.cy + y - r->h / 2;
            long ix = mx - m->x0, iy = my - m->y0;
            bool inside = ix >= 0 && iy >= 0 && ix < m->w && iy < m->h;
            bool wall = inside && map_is_wall(m, mx, my);
            *frame_at(f, r->x + x, r->y + y) =
                cell_make(!inside ? ' ' : wall ? '#' : '.', 0,
                          wall ? hc->map_wall : hc->map_floor, hc->map_bg);
        }
    *frame_at(f, r->x + r->w / 2, r->y + r->h / 2) = cell_make(
        (unsigned char)arrow(hud->heading_deg), ATTR_BOLD,
        st->look == LOOK_SEED ? COLOR_DEFAULT : hc->me, hc->map_bg);
    for (int i = 0; i < n; i++)
        mark(st, lc, &mw, &others[i], f);
}

static void blank_row(struct frame *f, int y, unsigned attr, uint32_t fg,
                      uint32_t bg)
{
    for (int x = 0; x < f->w; x++)
        *frame_at(f, x, y) = cell_make(' ', attr, fg, bg);
}

static void centred(struct frame *f, int y, const char *s, unsigned attr,
                    uint32_t fg, uint32_t bg)
{
    int n = (int)strlen(s);
    frame_text(f, n < f->w ? (f->w - n) / 2 : 0, y, s, attr, fg, bg);
}

/* Attributes the seed's HUD used where the colour looks use colours. */
static unsigned seed_only(const struct style *st, unsigned attr)
{
    return st->look == LOOK_SEED ? attr : 0;
}

static void draw_stats(const struct style *st, const struct look_hud *hc,
                       const struct hud *hud, struct frame *f)
{
    char s[STATS_MAX];
    int n = 0;
    if (hud->letter)
        n += snprintf(s + n, sizeof s - (size_t)n, "Player %c | ",
                      hud->letter);
    n += snprintf(s + n, sizeof s - (size_t)n, "X=%.2f Y=%.2f Heading=%.1f",
                  hud->x, hud->y, hud->heading_deg);
    if (hud->fps >= 0 && n < (int)sizeof s)
        n += snprintf(s + n, sizeof s - (size_t)n, " | FPS=%.0f", hud->fps);
    if (hud->online >= 0 && n < (int)sizeof s)
        snprintf(s + n, sizeof s - (size_t)n, " | Online=%d", hud->online);
    unsigned attr = seed_only(st, ATTR_REVERSE);
    blank_row(f, 0, attr, hc->stats_fg, hc->stats_bg);
    frame_text(f, 1, 0, s, attr, hc->stats_fg, hc->stats_bg);
}

void render_hud(const struct render_opts *o, const struct style *st,
                const struct map *m, const struct hud *hud,
                struct sprite *others, int n, struct frame *f)
{
    const struct look_colors *lc = &o->looks.c[st->look];
    const struct look_hud *hc = &lc->hud;
    for (int i = 0; i < n; i++)
        others[i].on_minimap = false;
    draw_stats(st, hc, hud, f);
    draw_minimap(st, lc, m, hud, others, n, f);
    if (hud->help && f->h >= 3) {
        blank_row(f, f->h - 1, 0, hc->help_fg, hc->help_bg);
        centred(f, f->h - 1, hud->help, 0, hc->help_fg, hc->help_bg);
    }
    if (hud->message && hud->message[0] && f->h >= 4) {
        char s[STATS_MAX];
        snprintf(s, sizeof s, " %s ", hud->message);
        centred(f, f->h - 2, s, ATTR_BOLD | seed_only(st, ATTR_REVERSE),
                hc->msg_fg, hc->msg_bg);
    }
}

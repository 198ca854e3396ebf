/*
 * sprite.c - other players as billboards in the 3D view.
 *
 * A sprite is a flat figure that always faces the viewer.  Projecting it
 * uses the same camera as the walls (render.h):
 *
 *     rel   = (x - cam.x, y - cam.y)
 *     depth = rel . d                      perpendicular distance
 *     side  = rel . e                      e = unit right vector
 *     u     = side / (depth tan(fov/2))    camera-plane offset, -1..1 on screen
 *     centre column (in column units) = (u + 1) W / 2
 *
 * because column c looks along d + u(c) e with u(c) = (2c + 1 - W)/W, whose
 * centre c + 0.5 is exactly (u + 1) W / 2.  Sizes scale like a wall's: a
 * wall one unit high at that depth covers R = W / (2 tan(fov/2) depth
 * aspect) rows and one unit of width covers R * aspect columns.  The figure
 * stands on the floor (the wall's bottom edge) and is sprite_height of a
 * wall tall, sprite_width wide.
 *
 * Occlusion is per column: the depth buffer (struct column.depth) says how
 * far the wall in each column is, and a sprite cell is drawn only where the
 * sprite is nearer.  Sprites are drawn far to near, so a near player covers a
 * far one.  The figure's shape and characters change with size and
 * distance, so a player 2 units away (a tall figure with a head, arms, legs
 * and its letter) is easy to tell from one 10 units away (a few dim cells).
 *
 * In the half-block looks the figure is drawn pixel by pixel (two per
 * cell, see pixels.h) in the player's colour, shaded by distance band, the
 * head lighter than the body; its letter sits on a cell of the chest, dark
 * on the player's colour.  The box is then projected onto 2H pixel rows
 * (rows of half a cell), and "covers a cell" below means "covers a pixel".
 */
#include "w3d/render.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "pixels.h"

/* Characters by distance, nearest first, at the wall ramp's distances. */
static const char body_ramp[] = "@%*+:";
static const char head_ramp[] = "OOoo.";

/* Most sprites in view that render_sprites() sorts by insertion. */
enum { SORT_INSERTION_MAX = 24 };

/* Smallest figure, in cells, that carries the letter. */
enum { LETTER_MIN_W = 3, LETTER_MIN_H = 4 };

/* The figure in box coordinates (u across, v down, both 0..1). */
static const double head_bottom = 0.25, head_half = 0.17;
static const double body_bottom = 0.62, body_half = 0.42;
static const double leg_gap = 0.1; /* half the gap between the legs */
static const double chest_v = 0.4;
static const double tag_depth = 8.0; /* map units: names are shown nearer */

/* Project for a screen of w columns and h rows of 1/vscale cell each
 * (vscale 1: cells, 2: half-block pixels). */
static bool project(const struct render_opts *o, const struct camera *cam,
                    int w, int h, int vscale, double x, double y,
                    struct sprite_box *b)
{
    double rx = x - cam->x, ry = y - cam->y;
    double depth = rx * cam->dir_x + ry * cam->dir_y;
    if (!(depth >= o->sprite_near) || depth > o->max_depth)
        return false;
    double side = rx * -cam->dir_y + ry * cam->dir_x;
    double tan_half = cam->tan_half;
    double u = side / (depth * tan_half);
    double half_w = o->sprite_width / 2 / (depth * tan_half) * w / 2;
    double centre = (u + 1.0) * w / 2;
    b->left = centre - half_w;
    b->right = centre + half_w;
    if (b->right <= 0 || b->left >= w)
        return false;
    double z = depth > o->min_dist ? depth : o->min_dist;
    double rows = vscale * w / (2.0 * tan_half * z * o->aspect);
    b->bottom = h / 2.0 + rows / 2;
    b->top = b->bottom - o->sprite_height * rows;
    b->depth = depth;
    /* A cell is covered when its centre lies inside the box. */
    double x0 = ceil(b->left - 0.5), x1 = floor(b->right - 0.5);
    double y0 = ceil(b->top - 0.5), y1 = floor(b->bottom - 0.5);
    /* Extreme options (an aspect of 1e-308) make the box infinitely tall,
     * and its top inf - inf: NaN.  An empty or NaN box covers nothing, and
     * no NaN may reach an int conversion below. */
    if (!(x0 <= x1 && y0 <= y1))
        return false;
    b->x0 = x0 < 0 ? 0 : (int)x0;
    b->x1 = x1 > w - 1 ? w - 1 : (int)x1;
    b->y0 = y0 < 0 ? 0 : y0 > h ? h : (int)y0;
    b->y1 = y1 > h - 1 ? h - 1 : y1 < -1 ? -1 : (int)y1;
    return b->x0 <= b->x1 && b->y0 <= b->y1;
}

bool sprite_project(const struct render_opts *o, const struct camera *cam,
                    int w, int h, double x, double y, struct sprite_box *b)
{
    return project(o, cam, w, h, 1, x, y, b);
}

/* Which part of the figure a point of the box is: 0 none, 1 head, 2 body. */
static int part(double u, double v, bool tiny)
{
    if (tiny) /* one or two columns: a solid mark, head on top */
        return v < head_bottom ? 1 : 2;
    if (v < head_bottom) { /* an ellipse filling the head's band */
        double a = (u - 0.5) / head_half, b = (v - head_bottom / 2) /
                                              (head_bottom / 2);
        return a * a + b * b < 1.0 ? 1 : 0;
    }
    if (v < body_bottom)
        return fabs(u - 0.5) < body_half ? 2 : 0;
    double d = fabs(u - 0.5); /* legs: the body's width less a gap */
    return d > leg_gap && d < body_half ? 2 : 0;
}

/* Far first, culled (-1) last; equal depths by id, so the order never
 * depends on the sort's internals. */
static int far_first(const void *pa, const void *pb)
{
    const struct sprite *a = pa, *b = pb;
    if (a->depth != b->depth)
        return (a->depth < b->depth) - (a->depth > b->depth);
    return (a->id > b->id) - (a->id < b->id);
}

/* Rows of the box per cell row: 2 in the half-block looks. */
static int vscale_of(const struct style *st)
{
    return style_halfblock(st) ? 2 : 1;
}

/* The cell a figure's part is drawn with in the one-character looks. */
static struct cell ascii_cell(const struct look_colors *lc,
                              const struct style *st, const struct sprite *s,
                              int p, double depth, int shade)
{
    if (st->look == LOOK_SEED)
        return cell_make((unsigned char)(p == 1 ? head_ramp : body_ramp)[shade],
                         ATTR_BOLD, COLOR_INDEX(1 + s->colour % 7),
                         COLOR_DEFAULT);
    uint32_t fg = lc->player[s->colour % LOOK_PLAYER_COLOURS]
                            [look_band(depth)][p == 1 ? LOOK_PART_HEAD
                                                      : LOOK_PART_BODY];
    return cell_make((unsigned char)(p == 1 ? head_ramp : body_ramp)[shade],
                     ATTR_BOLD, fg, COLOR_DEFAULT);
}

/* The letter on a figure's chest. */
static struct cell letter_cell(const struct look_colors *lc,
                               const struct style *st, const struct sprite *s)
{
    if (st->look == LOOK_SEED)
        return cell_make((unsigned char)s->letter, ATTR_BOLD | ATTR_REVERSE,
                         COLOR_INDEX(1 + s->colour % 7), COLOR_DEFAULT);
    return cell_make((unsigned char)s->letter, ATTR_BOLD, lc->letter_fg,
                     lc->player_solid[s->colour % LOOK_PLAYER_COLOURS]);
}

/* A character in the player's colour on bg: the letter alone, for a
 * figure too small to carry it on its chest, or one of its name tag. */
static struct cell small_letter(const struct look_colors *lc,
                                const struct style *st,
                                const struct sprite *s, char ch, double depth,
                                uint32_t bg)
{
    if (st->look == LOOK_SEED)
        return cell_make((unsigned char)ch, ATTR_BOLD,
                         COLOR_INDEX(1 + s->colour % 7), COLOR_DEFAULT);
    return cell_make((unsigned char)ch, ATTR_BOLD,
                     lc->player[s->colour % LOOK_PLAYER_COLOURS]
                               [look_band(depth)][LOOK_PART_HEAD],
                     bg);
}

/* Draw sprite s (projected as b, in rows of 1/vscale cell) into f, or with
 * f NULL only find out whether any cell would be drawn: one loop serves
 * both, so "visible" and "drawn" can never disagree. */
static bool draw_one(const struct render_opts *o, const struct style *st,
                     const double *depth, const struct sprite *s,
                     const struct sprite_box *b, struct frame *f)
{
    const struct look_colors *lc = &o->looks.c[st->look];
    const int vs = vscale_of(st);
    int shade = palette_shade(o->pal.wall_max, b->depth);
    bool tiny = b->x1 - b->x0 < 2;
    bool drawn = false;
    double width = b->right - b->left, height = b->bottom - b->top;
    for (int x = b->x0; x <= b->x1; x++) {
        if (depth[x] <= b->depth)
            continue; /* a wall is nearer in this column */
        double u = (x + 0.5 - b->left) / width;
        for (int y = b->y0; y <= b->y1; y++) {
            int p = part(u, (y + 0.5 - b->top) / height, tiny);
            if (p == 0)
                continue;
            if (!f)
                return true;
            drawn = true;
            if (vs == 1) {
                *frame_at(f, x, y) = ascii_cell(lc, st, s, p, b->depth, shade);
                continue;
            }
            uint32_t px[2];
            struct cell *c = frame_at(f, x, y / 2);
            pixel_split(c, &px[0], &px[1]);
            px[y % 2] = lc->player[s->colour % LOOK_PLAYER_COLOURS]
                                  [look_band(b->depth)]
                                  [p == 1 ? LOOK_PART_HEAD : LOOK_PART_BODY];
            *c = pixel_pair(px[0], px[1], false);
        }
    }
    /* The letter on the chest, for figures big enough to carry it; a
     * smaller one is all letter, at its middle, so that a player can be
     * told wherever it is drawn. */
    int lx = (int)floor((b->left + b->right) / 2);
    bool big = b->x1 - b->x0 + 1 >= LETTER_MIN_W &&
               (b->y1 - b->y0 + 1) / vs >= LETTER_MIN_H;
    int ly = (int)floor(big ? b->top + chest_v * height
                            : (b->y0 + b->y1 + 1) / 2.0) / vs;
    if (drawn && lx >= 0 && lx < f->w && ly >= 0 && ly < f->h &&
        depth[lx] > b->depth)
        *frame_at(f, lx, ly) =
            big ? letter_cell(lc, st, s)
                : small_letter(lc, st, s, s->letter, b->depth,
                               vs > 1 ? frame_at(f, lx, ly)->bg
                                      : COLOR_DEFAULT);
    /* The name above the head, near enough to read: in the columns where
     * the figure is in front of the wall. */
    int ty = (int)floor(b->top) / vs - 1;
    if (drawn && s->name && s->name[0] && b->depth <= tag_depth && ty >= 0 &&
        ty < f->h) {
        int len = (int)strlen(s->name);
        for (int i = 0, x = lx - len / 2; i < len; i++, x++)
            if (x >= 0 && x < f->w && depth[x] > b->depth)
                *frame_at(f, x, ty) = small_letter(
                    lc, st, s, s->name[i], b->depth,
                    vs > 1 ? frame_at(f, x, ty)->bg : COLOR_DEFAULT);
    }
    return drawn;
}

bool sprite_visible(const struct render_opts *o, const struct style *st,
                    const struct camera *cam, const double *depth, int w,
                    int h, double x, double y)
{
    struct sprite_box b;
    int vs = vscale_of(st);
    return project(o, cam, w, h * vs, vs, x, y, &b) &&
           draw_one(o, st, depth, NULL, &b, NULL);
}

int render_sprites(const struct render_opts *o, const struct style *st,
                   const struct camera *cam, const double *depth,
                   struct sprite *s, int n, struct frame *f)
{
    /* Cull first, moving the ones that survive to the front: with many
     * players on the map most are out of view, and they must cost no more
     * than the projection test. */
    struct sprite_box box;
    const int vs = vscale_of(st), h = f->h * vs;
    int live = 0;
    for (int i = 0; i < n; i++) {
        s[i].drawn = false;
        s[i].depth = -1;
        if (project(o, cam, f->w, h, vs, s[i].x, s[i].y, &box)) {
            s[i].depth = box.depth;
            struct sprite t = s[live];
            s[live++] = s[i];
            s[i] = t;
        }
    }
    /* far_first() is a total order (depths are finite here, ids unique),
     * so any sort gives the same array: the few in view of a typical frame
     * by insertion, without qsort()'s calls and copies; a crowd in view
     * by qsort() (which wants a real array even for zero elements). */
    if (live > SORT_INSERTION_MAX) {
        qsort(s, (size_t)live, sizeof *s, far_first);
    } else {
        for (int i = 1; i < live; i++) {
            struct sprite t = s[i];
            int j = i;
            for (; j > 0 && far_first(&s[j - 1], &t) > 0; j--)
                s[j] = s[j - 1];
            s[j] = t;
        }
    }
    int drawn = 0;
    for (int i = 0; i < live; i++) {
        project(o, cam, f->w, h, vs, s[i].x, s[i].y, &box);
        s[i].drawn = draw_one(o, st, depth, &s[i], &box, f);
        drawn += s[i].drawn;
    }
    return drawn;
}

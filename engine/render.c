/*
 * render.c - the first-person view: one ray per screen column, then walls,
 * floor and ceiling drawn column by column into a character frame.
 *
 * The formulas (planar camera, projection with the cell aspect, the row
 * centre rule) are stated in render.h and explained with diagrams in
 * docs/raycasting.md.  This file adds two things worth a note:
 *
 *  - Shading is the seed's: the wall character depends on the perpendicular
 *    distance, the floor character on how far below the horizon a row is.
 *    The colour looks add a colour per surface, face and distance band
 *    (look.c has the tables); the half-block looks draw two pixels per
 *    cell, textured, and shade floor and ceiling by the distance each
 *    pixel row of them lies at.
 *
 *  - Tile edges.  The seed found edges by computing, with acos, the angle
 *    between the ray and the vectors to the hit cell's corners.  We know the
 *    exact offset of the hit along the face instead, and how fast that offset
 *    changes from one column to the next (derivation below), so a column is an
 *    edge when its hit lies within half an edge width (in columns) of a
 *    corner.  No trigonometry per column.  The ASCII looks draw them (the
 *    seed's picture); the half-block looks do not: the textured walls show
 *    their texture's own seams, and the flat-shaded look is Lode's
 *    untextured raycaster (a colour per face and distance band, no tile
 *    seams), because a seam a walking step moves costs two SGRs on every
 *    row of the wall (docs/benchmarks.md, "256 flat walking").
 */
#include "w3d/render.h"

#include <math.h>

#include "pixels.h"

void render_opts_default(struct render_opts *o)
{
    *o = (struct render_opts){
        .fov_deg = 60.0,
        .aspect = 2.0,
        .max_depth = 16.0,
        .min_dist = 0.05,
        .edge_width = 1.0,
        .algo = RAY_DDA,
        .march_step = 0.1,
        .pal = {
            .wall = "#Xx. ",
            .wall_max = {4.0, 5.0, 8.0, 16.0},
            .door = "HHh- ",
            .floor = "_:;, ",
            .floor_max = {0.25, 0.5, 0.75, 0.9},
            .ceiling = ' ',
            .edge = ' ',
        },
        .sprite_width = 0.5,
        .sprite_height = 0.9,
        .sprite_near = 0.1,
    };
    look_build(&o->looks);
}

double render_view_depth(const struct map *m)
{
    struct render_opts d;
    d.max_depth = 16.0; /* render_opts_default()'s, without its tables */
    double side = m->w > m->h ? m->w : m->h;
    return side < d.max_depth ? d.max_depth
           : side > VIEW_DEPTH_MAX ? VIEW_DEPTH_MAX
                                   : side;
}

static double half_fov_tan(double fov_deg)
{
    return tan(fov_deg * (3.14159265358979323846 / 360.0));
}

void camera_init(struct camera *c, double x, double y, double dir_x,
                 double dir_y, double fov_deg)
{
    double len = hypot(dir_x, dir_y);
    if (!(len > 0) || !isfinite(len)) {
        dir_x = 1.0;
        dir_y = 0.0;
        len = 1.0;
    }
    double t = half_fov_tan(fov_deg);
    c->x = x;
    c->y = y;
    c->dir_x = dir_x / len;
    c->dir_y = dir_y / len;
    /* e = (-d.y, d.x) is the right-hand vector: with y growing south, a
     * heading of 0 (east) has its right side towards +y (south). */
    c->plane_x = -c->dir_y * t;
    c->plane_y = c->dir_x * t;
    c->tan_half = hypot(c->plane_x, c->plane_y);
}

/* Rows of one unit of wall height at distance 1 on a w-column screen:
 * W / (2 tan(fov/2) aspect).  At distance z a wall covers this over z. */
static double rows_at_one(const struct render_opts *o, int w)
{
    return w / (2.0 * half_fov_tan(o->fov_deg) * o->aspect);
}

static void wall_span(const struct render_opts *o, double rows1, int h,
                      double dist, int *top, int *bottom)
{
    double z = dist > o->min_dist ? dist : o->min_dist;
    double rows = rows1 / z;
    double horizon = h / 2.0;
    /* Row r is wall when its centre r + 0.5 lies in
     * [horizon - rows/2, horizon + rows/2].  Clip in double before
     * converting, so a huge span never overflows an int. */
    double t = ceil(horizon - rows / 2.0 - 0.5);
    double b = floor(horizon + rows / 2.0 - 0.5);
    *top = t < 0 ? 0 : (int)t;
    *bottom = b > h - 1 ? h - 1 : (int)b;
}

void render_wall_rows(const struct render_opts *o, int w, int h, double dist,
                      int *top, int *bottom)
{
    wall_span(o, rows_at_one(o, w), h, dist, top, bottom);
}

void camera_ray(const struct camera *c, int col, int w, double *dx,
                double *dy)
{
    /* u = 2(col + 0.5)/w - 1, written so that the numerator is an exact
     * integer: columns col and w-1-col get exactly opposite offsets and a
     * symmetric scene renders exactly symmetric. */
    double u = (double)(2 * col + 1 - w) / w;
    *dx = c->dir_x + u * c->plane_x;
    *dy = c->dir_y + u * c->plane_y;
}

void render_cast(const struct render_opts *o, const struct map *m,
                 const struct camera *cam, int w, int h, struct column *cols)
{
    double rows1 = rows_at_one(o, w);
    for (int c = 0; c < w; c++) {
        struct column *col = &cols[c];
        camera_ray(cam, c, w, &col->ray_dx, &col->ray_dy);
        ray_cast(o->algo, m, o->doors, cam->x, cam->y, col->ray_dx,
                 col->ray_dy, o->max_depth, o->march_step, &col->hit);
        col->surface = 0;
        col->face_len = 0;
        if (col->hit.hit) {
            long cx = col->hit.cell_x, cy = col->hit.cell_y;
            col->face_len = 1.0;
            if (col->hit.door) {
                /* the closed part runs from the leading edge (offset 0)
                 * to the wall it slides into (offset 1 - f) */
                int id = o->doors ? map_door_index(m, cx, cy) : -1;
                int pos = id >= 0 ? o->doors[id].pos : 0;
                col->surface = LOOK_SURF_DOOR;
                col->face_len = 1.0 - door_fraction(pos > 0 ? pos : 0);
            } else if (col->hit.jamb) {
                col->surface = LOOK_SURF_JAMB;
            } else {
                int mat = map_material(m, cx, cy);
                col->surface = mat > 0 ? mat - 1 : 0;
            }
            col->depth = col->hit.dist;
        } else {
            col->depth = o->max_depth;
            col->top = h;
            col->bottom = -1;
        }
    }
    /* The wall rows in a loop of their own: a division and two roundings
     * per column, which pipeline here, where between the casts' branches
     * each one waited out its latency. */
    for (int c = 0; c < w; c++) {
        struct column *col = &cols[c];
        if (col->hit.hit)
            wall_span(o, rows1, h, col->hit.dist, &col->top, &col->bottom);
    }
}

/*
 * Is this column's hit within half an edge width of a tile corner (or of
 * either end of a door's closed part: its leading edge at offset 0 and
 * the wall it slides into at face_len)?
 *
 * For a hit on a face x = X (SIDE_X) the offset is y_hit - cell_y with
 * y_hit = py + t * rdy and t = (X - px) / rdx.  With the ray r = d + u*p
 * (p the camera plane) the offset changes with u at the rate
 *     d(y_hit)/du = (X - px) * d(rdy/rdx)/du = t * (d x p) / rdx
 * and d x p = |p| = tan(fov/2) because p is d turned a quarter and scaled.
 * One column is du = 2/W, so the offset moves by
 *     k = 2 t tan(fov/2) / (W |rdx|)        (|rdy| for a SIDE_Y face)
 * per column.  When k is large (a far or grazing wall, a cell narrower than
 * a few columns) edges would cover the wall, so none are drawn.
 */
static bool is_edge(const struct render_opts *o, const struct column *col,
                    int w, double tan_half)
{
    if (o->edge_width <= 0)
        return false;
    const struct ray_hit *h = &col->hit;
    double along = fabs(h->side == SIDE_X ? col->ray_dx : col->ray_dy);
    if (!(along > 0))
        return false;
    double k = 2.0 * h->dist * tan_half / (w * along);
    double eps = 0.5 * o->edge_width * k;
    if (eps > 0.25)
        return false;
    return h->offset < eps || h->offset > col->face_len - eps;
}

/* The seed's and the ASCII colour looks: one character per cell. */
static void fill_ascii(const struct render_opts *o, const struct style *st,
                       const struct column *cols, struct frame *f)
{
    const struct palette *p = &o->pal;
    const struct look_colors *lc = &o->looks.c[st->look];
    double horizon = f->h / 2.0;
    double tan_half = half_fov_tan(o->fov_deg);
    double rows1 = rows_at_one(o, f->w);
    /* What is not wall depends on the row only (ceiling above the horizon,
     * the floor's shade below), and a wall's cell on the column only:
     * work both out once, then fill the frame row by row, in memory order. */
    struct cell backdrop[FRAME_SIDE_MAX], wall[FRAME_SIDE_MAX];
    for (int y = 0; y < f->h; y++) {
        double centre = y + 0.5;
        if (centre < horizon) {
            backdrop[y] = cell_ascii(p->ceiling, 0);
            continue;
        }
        /* floor brightness: 0 at the bottom edge, 1 at the horizon; the
         * colour by the distance the row's floor lies at */
        int shade = palette_shade(p->floor_max,
                                  1.0 - (centre - horizon) / horizon);
        double z = rows1 / (2.0 * (centre - horizon));
        backdrop[y] = cell_make((unsigned char)p->floor[shade], 0,
                                lc->floor[look_band(z)], COLOR_DEFAULT);
    }
    for (int x = 0; x < f->w; x++) {
        const struct column *col = &cols[x];
        const struct ray_hit *h = &col->hit;
        if (!h->hit) {
            wall[x] = cell_ascii(p->ceiling, 0);
            continue;
        }
        uint32_t fg = lc->flat[col->surface][h->side][look_band(h->dist)];
        /* a door's closed part has its own characters, on the walls'
         * distance ramp; its jambs are walls here, in the jamb's colour */
        const char *ramp = col->surface == LOOK_SURF_DOOR ? p->door : p->wall;
        wall[x] = is_edge(o, col, f->w, tan_half)
                      ? cell_ascii(p->edge, 0)
                      : cell_make((unsigned char)ramp[palette_shade(
                                      p->wall_max, h->dist)],
                                  0, fg, COLOR_DEFAULT);
    }
    /* Cell (x, y) is wall[x] when cols[x].top <= y <= cols[x].bottom, else
     * backdrop[y]: column by column, that is the rows a..b below (the span
     * clipped to the frame, empty when b < a), in three plain loops rather
     * than a test per cell whose outcome changes from column to column. */
    const int h = f->h;
    for (int x = 0; x < f->w; x++) {
        int top = cols[x].top, bottom = cols[x].bottom;
        int a = top < 0 ? 0 : top > h ? h : top;
        int b = bottom > h - 1 ? h - 1 : bottom < a - 1 ? a - 1 : bottom;
        struct cell *c = frame_at(f, x, 0);
        const size_t stride = (size_t)f->w;
        int y = 0;
        for (; y < a; y++, c += stride)
            *c = backdrop[y];
        for (const struct cell wc = wall[x]; y <= b; y++, c += stride)
            *c = wc;
        for (; y < h; y++, c += stride)
            *c = backdrop[y];
    }
}

/* Fixed-point texture rows: 16 fraction bits. */
enum { TEX_FRAC = 16 };

/* The texture row at fixed-point v (the last row past the end). */
static inline int tex_row(uint32_t v)
{
    int ty = (int)(v >> TEX_FRAC);
    return ty < LOOK_TEX - 1 ? ty : LOOK_TEX - 1;
}

/*
 * The half-block looks: two pixels per cell, textured walls.
 *
 * Filled column by column in spans: the cells above and below the wall
 * are backdrop only and depend on their row alone (worked out once per
 * frame), the cells wholly inside a flat wall are one cell; only the
 * textured cells and the one or two cells at either end of a wall, where
 * the wall meets the backdrop, are made pixel by pixel.
 */
static void fill_halfblock(const struct render_opts *o,
                           const struct style *st, const struct column *cols,
                           struct frame *f)
{
    const struct look_colors *lc = &o->looks.c[st->look];
    const int hp = 2 * f->h;             /* pixel rows */
    const double horizon = hp / 2.0;
    const double rows1 = 2.0 * rows_at_one(o, f->w); /* in pixel rows */
    /* The backdrop of each pixel row: the ceiling above the horizon, the
     * floor below, each in the band of the distance that row of it lies
     * at (a row dy pixels from the horizon shows the floor at distance
     * rows1 / (2 dy), by the projection of render.h); and of each row of
     * cells. */
    uint32_t backdrop[2 * FRAME_SIDE_MAX];
    struct cell back_cell[FRAME_SIDE_MAX];
    for (int p = 0; p < hp; p++) {
        double dy = p + 0.5 - horizon;
        int band = look_band(rows1 / (2.0 * fabs(dy)));
        backdrop[p] = dy < 0 ? lc->ceiling[band] : lc->floor[band];
    }
    for (int y = 0; y < f->h; y++)
        back_cell[y] = pixel_pair(backdrop[2 * y], backdrop[2 * y + 1], false);
    for (int x = 0; x < f->w; x++) {
        const struct column *col = &cols[x];
        const struct ray_hit *h = &col->hit;
        int top = hp, bottom = -1;  /* wall pixel rows, inclusive */
        if (h->hit)
            wall_span(o, rows1, hp, h->dist, &top, &bottom);
        /* the cells with a wall pixel: rows first..last */
        int first = top / 2, last = bottom < 0 ? -1 : bottom / 2;
        int y = 0;
        for (; y < first && y < f->h; y++)
            *frame_at(f, x, y) = back_cell[y];
        if (first <= last) {
            int surface = col->surface;
            int band = look_band(h->dist);
            /* the column's colour for each texture row (a flat wall: one
             * row), and the texture row of each pixel, fixed point */
            uint32_t texel[LOOK_TEX];
            uint32_t v = 0, dv = 0;
            texel[0] = lc->flat[surface][h->side][band];
            if (st->textures) {
                /* The wall's exact top and height in pixel rows, and the
                 * texture row of each pixel centre below it. */
                double z = h->dist > o->min_dist ? h->dist : o->min_dist;
                double span = rows1 / z;
                double top_exact = horizon - span / 2.0;
                double step = LOOK_TEX / span;
                double v0 = (top + 0.5 - top_exact) * step;
                v = (uint32_t)(v0 * (1 << TEX_FRAC));
                dv = (uint32_t)(step * (1 << TEX_FRAC));
                int tx = look_tex_column(h->offset, h->side == SIDE_X,
                                         h->side == SIDE_X ? col->ray_dx
                                                           : col->ray_dy);
                const uint32_t *tone = lc->wall[surface][h->side][band];
                const char *texcol = &look_texture(surface)[tx];
                for (int ty = 0; ty < LOOK_TEX; ty++)
                    texel[ty] = tone[texcol[ty * LOOK_TEX] - '0'];
            }
            const struct cell flat_cell = pixel_pair(texel[0], texel[0], false);
            for (; y <= last; y++) {
                int p0 = 2 * y;
                if (p0 >= top && p0 + 1 <= bottom) {
                    /* both pixels wall */
                    if (!st->textures) {
                        *frame_at(f, x, y) = flat_cell;
                        continue;
                    }
                    uint32_t up = texel[tex_row(v)];
                    uint32_t lo = texel[tex_row(v + dv)];
                    v += 2 * dv;
                    *frame_at(f, x, y) = pixel_pair(up, lo, false);
                    continue;
                }
                uint32_t px[2];
                bool back[2];
                for (int k = 0; k < 2; k++) {
                    int p = p0 + k;
                    back[k] = p < top || p > bottom;
                    if (back[k]) {
                        px[k] = backdrop[p];
                    } else {
                        px[k] = texel[tex_row(v)];
                        v += dv;
                    }
                }
                *frame_at(f, x, y) =
                    pixel_pair(px[0], px[1], back[0] && !back[1]);
            }
        }
        for (; y < f->h; y++)
            *frame_at(f, x, y) = back_cell[y];
    }
}

void render_fill(const struct render_opts *o, const struct style *st,
                 const struct column *cols, struct frame *f)
{
    if (style_halfblock(st))
        fill_halfblock(o, st, cols, f);
    else
        fill_ascii(o, st, cols, f);
}

void render_view(const struct render_opts *o, const struct style *st,
                 const struct map *m, const struct camera *cam,
                 struct column *cols, struct frame *f)
{
    render_cast(o, m, cam, f->w, f->h, cols);
    render_fill(o, st, cols, f);
}

void render_depth(const struct column *cols, int w, double *depth)
{
    for (int x = 0; x < w; x++)
        depth[x] = cols[x].depth;
}

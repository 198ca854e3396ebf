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
 *
 *  - Tile edges.  The seed found edges by computing, with acos, the angle
 *    between the ray and the vectors to the hit cell's corners.  We know the
 *    exact offset of the hit along the face instead, and how fast that offset
 *    changes from one column to the next (derivation below), so a column is an
 *    edge when its hit lies within half an edge width (in columns) of a
 *    corner.  No trigonometry per column.
 */
#include "w3d/render.h"

#include <math.h>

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
            .floor = "_:;, ",
            .floor_max = {0.25, 0.5, 0.75, 0.9},
            .ceiling = ' ',
            .edge = ' ',
        },
        .sprite_width = 0.5,
        .sprite_height = 0.9,
        .sprite_near = 0.1,
    };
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
        if (col->hit.hit) {
            col->depth = col->hit.dist;
            wall_span(o, rows1, h, col->hit.dist, &col->top, &col->bottom);
        } else {
            col->depth = o->max_depth;
            col->top = h;
            col->bottom = -1;
        }
    }
}

/*
 * Is this column's hit within half an edge width of a tile corner?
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
    return h->offset < eps || h->offset > 1.0 - eps;
}

void render_fill(const struct render_opts *o, const struct column *cols,
                 struct frame *f)
{
    const struct palette *p = &o->pal;
    double horizon = f->h / 2.0;
    double tan_half = half_fov_tan(o->fov_deg);
    /* What is not wall depends on the row only (ceiling above the horizon,
     * the floor's shade below), and a wall's character on the column only:
     * work both out once, then fill the frame row by row, in memory order. */
    char backdrop[FRAME_SIDE_MAX], wall[FRAME_SIDE_MAX];
    for (int y = 0; y < f->h; y++) {
        double centre = y + 0.5;
        /* floor brightness: 0 at the bottom edge, 1 at the horizon */
        backdrop[y] = centre < horizon
                          ? p->ceiling
                          : p->floor[palette_shade(
                                p->floor_max,
                                1.0 - (centre - horizon) / horizon)];
    }
    for (int x = 0; x < f->w; x++) {
        const struct column *col = &cols[x];
        wall[x] = !col->hit.hit ? p->ceiling
                  : is_edge(o, col, f->w, tan_half)
                      ? p->edge
                      : p->wall[palette_shade(p->wall_max, col->hit.dist)];
    }
    for (int y = 0; y < f->h; y++) {
        struct cell *row = frame_at(f, 0, y);
        for (int x = 0; x < f->w; x++)
            row[x] = (struct cell){
                y >= cols[x].top && y <= cols[x].bottom ? wall[x]
                                                        : backdrop[y],
                0};
    }
}

void render_view(const struct render_opts *o, const struct map *m,
                 const struct camera *cam, struct column *cols,
                 struct frame *f)
{
    render_cast(o, m, cam, f->w, f->h, cols);
    render_fill(o, cols, f);
}

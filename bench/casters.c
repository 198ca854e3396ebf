/*
 * casters.c - the float DDA and the bisection-refined march that
 * `w3d-bench rays` compares with the engine's casters (see casters.h).
 *
 * Neither is meant to be good: the float DDA is the textbook loop (Lode
 * Vandevenne's tutorial) with every quantity in float, and the bisection is
 * the obvious fix for the march's overshoot.  They show what the exact DDA
 * buys over each.
 */
#include "casters.h"

#include <math.h>

static bool wall_at(const struct map *m, double x, double y)
{
    return map_is_wall(m, (long)floor(x), (long)floor(y));
}

void ray_cast_dda_float(const struct map *m, double px_, double py_,
                        double rdx_, double rdy_, double max_depth,
                        struct ray_hit *hit)
{
    float px = (float)px_, py = (float)py_;
    float rdx = (float)rdx_, rdy = (float)rdy_, md = (float)max_depth;
    long cx = (long)floorf(px), cy = (long)floorf(py);
    *hit = (struct ray_hit){.dist = max_depth};
    if (map_is_wall(m, cx, cy)) {
        *hit = (struct ray_hit){.hit = true, .cell_x = (int)cx,
                                .cell_y = (int)cy, .steps = 1};
        return;
    }
    /* Distance (in t) between two x lines, and to the first one. */
    float ddx = rdx == 0 ? INFINITY : fabsf(1.0f / rdx);
    float ddy = rdy == 0 ? INFINITY : fabsf(1.0f / rdy);
    int sx = rdx < 0 ? -1 : 1, sy = rdy < 0 ? -1 : 1;
    float sdx = rdx == 0   ? INFINITY
                : rdx < 0 ? (px - (float)cx) * ddx
                          : ((float)cx + 1.0f - px) * ddx;
    float sdy = rdy == 0   ? INFINITY
                : rdy < 0 ? (py - (float)cy) * ddy
                          : ((float)cy + 1.0f - py) * ddy;
    int steps = 1;
    long limit = (long)m->w + m->h + 4;
    for (long i = 0; i < limit; i++) {
        float t;
        enum ray_side side;
        if (sdx < sdy) {
            t = sdx;
            sdx += ddx;
            cx += sx;
            side = SIDE_X;
        } else {
            t = sdy;
            sdy += ddy;
            cy += sy;
            side = SIDE_Y;
        }
        steps++;
        if (t > md)
            break;
        if (map_is_wall(m, cx, cy)) {
            float off = side == SIDE_X ? py + t * rdy - (float)cy
                                       : px + t * rdx - (float)cx;
            *hit = (struct ray_hit){
                .hit = true, .cell_x = (int)cx, .cell_y = (int)cy,
                .side = side, .dist = t,
                .offset = off < 0 ? 0 : off > 1 ? 1 : off, .steps = steps};
            return;
        }
    }
    hit->steps = steps;
}

void ray_cast_bisect(const struct map *m, double px, double py, double rdx,
                     double rdy, double max_depth, double step, double tol,
                     struct ray_hit *hit)
{
    if (ray_cast_march(m, NULL, px, py, rdx, rdy, max_depth, step, hit) != 0 ||
        !hit->hit || hit->dist == 0)
        return;
    /* The march's samples are t_k = k*dt (dt as ray_cast_march computes
     * it); sample steps-1 was the last one outside a wall. */
    double s = fmax(fabs(rdx), fabs(rdy));
    double len = s * hypot(rdx / s, rdy / s);
    double dt = step / s / hypot(rdx / s, rdy / s);
    double lo = (double)(hit->steps - 1) * dt, hi = hit->dist;
    int n = 0;
    while ((hi - lo) * len > tol && n < 200) {
        double mid = lo + (hi - lo) / 2;
        if (!(mid > lo && mid < hi))
            break; /* no double left between them */
        if (wall_at(m, px + mid * rdx, py + mid * rdy))
            hi = mid;
        else
            lo = mid;
        n++;
    }
    double xl = floor(px + lo * rdx), yl = floor(py + lo * rdy);
    double xh = px + hi * rdx, yh = py + hi * rdy;
    double fx = floor(xh), fy = floor(yh);
    enum ray_side side = (fx == xl && fy != yl) ? SIDE_Y : SIDE_X;
    double off = side == SIDE_X ? yh - fy : xh - fx;
    hit->cell_x = (int)fx;
    hit->cell_y = (int)fy;
    hit->side = side;
    hit->dist = hi;
    hit->offset = off < 0 ? 0 : off > 1 ? 1 : off;
    hit->steps += n;
}

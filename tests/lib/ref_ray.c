/*
 * ref_ray.c - the exact reference ray caster of the tests (see ref_ray.h).
 *
 * How it differs from the engine on purpose:
 *
 *  - The engine decides "x line or y line first?" with an orientation
 *    predicate in mirrored coordinates.  Here every crossing gets its own
 *    t = (line - p)/r, in original coordinates, computed in long double,
 *    and crossings are put in order by comparing those t values.
 *
 *  - A long double t has a relative error below 2^-62 (one rounding for the
 *    difference, one for the division; x87 long double has a 64-bit
 *    significand and a range wide enough for any double input).  So when two
 *    t values differ by more than 2^-48 of the larger, their order is
 *    certain; that margin is safe even where long double is just double.
 *    Closer than that, both are computed as exact rationals with GMP
 *    (mpq_set_d is exact for every finite double) and compared exactly.  The
 *    same goes for comparing a t with max_depth.  Equal t values are a ray
 *    through a grid corner, and the corner rule applies.
 *
 *  - The t and the offset of the hit are computed as exact rationals and
 *    rounded once at the end; the corner rule's offsets of exactly 0 or 1
 *    fall out of the same formula.
 *
 *  - Doors: the engine tests "plane before the cell's exit?" with its
 *    orientation predicate and "in the closed part?" with the sign of a sum
 *    of products.  Here the door's plane is one more crossing with its own
 *    t = (cell + 1/2 - p)/r (lines are kept in half units), ordered against
 *    the next x and y crossings like them (a tie goes to the plane), and
 *    the point where the ray crosses it is computed as an exact rational
 *    and compared with the door's position, pos / DOOR_STEPS, exactly.
 */
#include "ref_ray.h"

#include <float.h>
#include <limits.h>
#include <math.h>
#include <stdbool.h>

/* Two long double values this close (relative) are compared exactly. */
#define LD_MARGIN 0x1p-48L
/* Below this, long double's relative error bound may not hold (subnormals
 * where long double is double): compare exactly. */
#define LD_SMALL (LDBL_MIN * 0x1p64L)

void ref_ray_init(struct ref_ray *r)
{
    mpq_inits(r->a, r->b, r->c, r->d, r->t, r->off, NULL);
    r->exact_cmps = 0;
}

void ref_ray_free(struct ref_ray *r)
{
    mpq_clears(r->a, r->b, r->c, r->d, r->t, r->off, NULL);
}

/* Lines are kept in half units: line2 = 2 * line, so that a door's plane
 * (cell + 1/2) is a line like the others. */

/* q = (line2/2 - p)/rd exactly; tmp is scratch. */
static void exact_t(mpq_t q, mpq_t tmp, long line2, double p, double rd)
{
    mpq_set_si(q, line2, 2);
    mpq_canonicalize(q);
    mpq_set_d(tmp, p);
    mpq_sub(q, q, tmp);
    mpq_set_d(tmp, rd);
    mpq_div(q, q, tmp);
}

/* (line2/2 is exact in long double: |line2| < 2^33 here.) */
static long double ld_t(long line2, double p, double rd)
{
    return ((long double)line2 * 0.5L - (long double)p) / (long double)rd;
}

/* Compare the crossing times of two lines given in half units. */
static int cmp_t2(struct ref_ray *r, long l1, double p1, double r1, long l2,
                  double p2, double r2)
{
    long double t1 = ld_t(l1, p1, r1), t2 = ld_t(l2, p2, r2);
    long double big = fmaxl(fabsl(t1), fabsl(t2));
    if (isfinite(t1) && isfinite(t2) && big > LD_SMALL &&
        fabsl(t1 - t2) > LD_MARGIN * big)
        return t1 < t2 ? -1 : 1;
    r->exact_cmps++;
    exact_t(r->a, r->c, l1, p1, r1);
    exact_t(r->b, r->c, l2, p2, r2);
    int c = mpq_cmp(r->a, r->b);
    return (c > 0) - (c < 0);
}

int ref_ray_cmp_t(struct ref_ray *r, long l1, double p1, double r1, long l2,
                  double p2, double r2)
{
    return cmp_t2(r, 2 * l1, p1, r1, 2 * l2, p2, r2);
}

/* Is the crossing of line2/2 at t = (line2/2 - p)/rd beyond max_depth? */
static bool beyond(struct ref_ray *r, long line, double p, double rd,
                   double md)
{
    long double t = ld_t(line, p, rd), lmd = md;
    if (isfinite(t) && lmd > LD_SMALL) {
        if (t > lmd * (1 + LD_MARGIN))
            return true;
        if (t < lmd * (1 - LD_MARGIN))
            return false;
    }
    r->exact_cmps++;
    exact_t(r->a, r->c, line, p, rd);
    mpq_set_d(r->b, md);
    return mpq_cmp(r->a, r->b) > 0;
}

/* floor(v) saturated to int (v finite). */
static int sat_floor(double v)
{
    double f = floor(v);
    return f < (double)INT_MIN ? INT_MIN
           : f > (double)INT_MAX ? INT_MAX
                                 : (int)f;
}

/* Clamp q to [0, 1] and return it rounded toward zero. */
static double unit_clamp(mpq_t q)
{
    if (mpq_sgn(q) < 0)
        mpq_set_ui(q, 0, 1);
    if (mpq_cmp_ui(q, 1, 1) > 0)
        mpq_set_ui(q, 1, 1);
    return mpq_get_d(q);
}

/* |v - q| exactly, then rounded; tmp is scratch. */
static double abs_diff(mpq_t tmp, double v, const mpq_t q)
{
    mpq_set_d(tmp, v);
    mpq_sub(tmp, tmp, q);
    mpq_abs(tmp, tmp);
    return mpq_get_d(tmp);
}

void ref_ray_errors(struct ref_ray *r, double dist, double offset,
                    double *dist_err, double *offset_err)
{
    *dist_err = abs_diff(r->a, dist, r->t);
    *offset_err = abs_diff(r->a, offset, r->off);
}

/* The wall hit: cell (hx, hy) entered over `line` (half units; of px's axis
 * for SIDE_X, py's for SIDE_Y) at the exact t. */
static void set_hit(struct ref_ray *r, long hx, long hy, enum ray_side side,
                    long line, double px, double py, double rdx, double rdy,
                    long crossings, struct ray_hit *out)
{
    double p = side == SIDE_X ? px : py, rd = side == SIDE_X ? rdx : rdy;
    double q = side == SIDE_X ? py : px, rq = side == SIDE_X ? rdy : rdx;
    long cq = side == SIDE_X ? hy : hx;
    exact_t(r->t, r->c, line, p, rd); /* t */
    mpq_set_d(r->off, rq);            /* offset = q + t*rq - cell */
    mpq_mul(r->off, r->off, r->t);
    mpq_set_d(r->c, q);
    mpq_add(r->off, r->off, r->c);
    mpq_set_si(r->c, cq, 1);
    mpq_sub(r->off, r->off, r->c);
    *out = (struct ray_hit){
        .hit = true,
        .cell_x = (int)hx,
        .cell_y = (int)hy,
        .side = side,
        .dist = mpq_get_d(r->t),
        .offset = unit_clamp(r->off),
        .steps = (int)crossings,
    };
}

/* The door kinds of a cell, worked out here from the walls around it (the
 * rule of map.h: walls west and east make a west-east door, else it is a
 * north-south one). */
enum { REF_FLOOR, REF_DOOR_WE, REF_DOOR_NS };

static int door_kind(const struct map *m, long cx, long cy)
{
    if (map_get(m, cx, cy) != MAP_DOOR)
        return REF_FLOOR;
    return map_is_wall(m, cx - 1, cy) && map_is_wall(m, cx + 1, cy)
               ? REF_DOOR_WE
               : REF_DOOR_NS;
}

/*
 * The ray crosses the plane of the door in cell (cx, cy) at t = (line/2 -
 * p)/rd (half units, p and rd on the plane's axis); q, rq are the other
 * axis's camera and direction and cq the cell there.  In the closed part
 * when the crossing's coordinate minus cq is at least pos / DOOR_STEPS (and
 * the door is not fully open).  On a hit, fills *out, with r->t and r->off
 * exact.
 */
static bool door_hit(struct ref_ray *r, const struct map *m,
                     const struct door *doors, long cx, long cy, bool we,
                     long line, double p, double rd, double q, double rq,
                     long crossings, struct ray_hit *out)
{
    int id = map_door_index(m, cx, cy);
    long pos = doors && id >= 0 ? doors[id].pos : 0;
    if (pos >= DOOR_STEPS)
        return false;
    long cq = we ? cx : cy;
    exact_t(r->t, r->c, line, p, rd);
    mpq_set_d(r->off, rq); /* u = q + t*rq - cq, then minus pos/STEPS */
    mpq_mul(r->off, r->off, r->t);
    mpq_set_d(r->c, q);
    mpq_add(r->off, r->off, r->c);
    mpq_set_si(r->c, cq, 1);
    mpq_sub(r->off, r->off, r->c);
    mpq_set_si(r->d, pos < 0 ? 0 : pos, DOOR_STEPS);
    mpq_canonicalize(r->d);
    mpq_sub(r->off, r->off, r->d);
    if (mpq_sgn(r->off) < 0)
        return false; /* the open part */
    *out = (struct ray_hit){
        .hit = true,
        .cell_x = (int)cx,
        .cell_y = (int)cy,
        .side = we ? SIDE_Y : SIDE_X,
        .dist = mpq_get_d(r->t),
        .offset = unit_clamp(r->off),
        .steps = (int)crossings,
        .door = true,
    };
    return true;
}

int ref_ray_cast(struct ref_ray *r, const struct map *m,
                 const struct door *doors, double px, double py, double rdx,
                 double rdy, double max_depth, struct ray_hit *out)
{
    *out = (struct ray_hit){0};
    if (!m || !isfinite(px) || !isfinite(py) || !isfinite(rdx) ||
        !isfinite(rdy) || !isfinite(max_depth) || !(max_depth > 0) ||
        (rdx == 0 && rdy == 0))
        return -1;

    /* The camera's cell, and whether it lies in the grid (floor(px) in
     * x0..x0+w-1 is the same as x0 <= px < x0+w for an integer x0). */
    double fx = floor(px), fy = floor(py);
    bool inside = fx >= (double)m->x0 && fx <= (double)m->x0 + m->w - 1 &&
                  fy >= (double)m->y0 && fy <= (double)m->y0 + m->h - 1;
    if (!inside || map_is_wall(m, (long)fx, (long)fy)) {
        mpq_set_ui(r->t, 0, 1);
        mpq_set_d(r->off, py);
        mpq_set_d(r->b, fy);
        mpq_sub(r->off, r->off, r->b);
        *out = (struct ray_hit){
            .hit = true,
            .cell_x = sat_floor(px),
            .cell_y = sat_floor(py),
            .side = SIDE_X,
            .dist = 0,
            .offset = unit_clamp(r->off),
            .steps = 0,
        };
        return 0;
    }

    int sx = (rdx > 0) - (rdx < 0), sy = (rdy > 0) - (rdy < 0);
    long cx = (long)fx, cy = (long)fy;
    /* The next x line and y line the ray crosses (a component of 0 crosses
     * none), in half units.  A camera on x = 3.0 moving -x crosses x = 3
     * first, at t = 0. */
    long lx = 2 * (sx > 0 ? cx + 1 : cx), ly = 2 * (sy > 0 ? cy + 1 : cy);
    /* the kind of the current cell, and whether its door's plane may still
     * be crossed */
    int kind = door_kind(m, cx, cy);
    bool plane = kind != REF_FLOOR;

    for (long n = 1; n <= 2 * ((long)m->w + m->h) + 8; n++) {
        /* order < 0: the x crossing comes first, > 0: the y crossing, 0:
         * the same t (a corner). */
        int order = sx == 0   ? 1
                    : sy == 0 ? -1
                              : cmp_t2(r, lx, px, rdx, ly, py, rdy);
        if (plane) {
            /* the plane, as a line: y = cy + 1/2 (west-east) or x = cx +
             * 1/2; it is crossed if it lies ahead (t >= 0) and no later
             * than the first of the x and y crossings */
            bool we = kind == REF_DOOR_WE;
            long pl = we ? 2 * cy + 1 : 2 * cx + 1;
            double p = we ? py : px, rd = we ? rdy : rdx;
            double at = (double)pl / 2; /* exact */
            bool ahead = rd > 0 ? p <= at : rd < 0 ? p >= at : false;
            bool first = ahead &&
                         (order <= 0 ? cmp_t2(r, pl, p, rd, lx, px, rdx)
                                     : cmp_t2(r, pl, p, rd, ly, py, rdy)) <= 0;
            if (!ahead || first)
                plane = false;
            if (first) {
                if (beyond(r, pl, p, rd, max_depth)) {
                    *out = (struct ray_hit){.hit = false, .dist = max_depth};
                    return 0;
                }
                if (door_hit(r, m, doors, cx, cy, we, pl, p, rd,
                             we ? px : py, we ? rdx : rdy, n, out))
                    return 0;
                continue; /* through the open part, still in this cell */
            }
        }
        if (order <= 0 ? beyond(r, lx, px, rdx, max_depth)
                       : beyond(r, ly, py, rdy, max_depth)) {
            *out = (struct ray_hit){.hit = false, .dist = max_depth};
            return 0;
        }
        /* The cells entered at this t, in the corner rule's order. */
        long cand[3][2];
        enum ray_side cside[3];
        long cline[3];
        bool cjamb[3];
        int nc = 0;
        if (order <= 0) {
            cand[nc][0] = cx + sx, cand[nc][1] = cy;
            cjamb[nc] = kind == REF_DOOR_WE; /* a wall beside the door */
            cside[nc] = SIDE_X, cline[nc++] = lx;
        }
        if (order >= 0) {
            cand[nc][0] = cx, cand[nc][1] = cy + sy;
            cjamb[nc] = kind == REF_DOOR_NS;
            cside[nc] = SIDE_Y, cline[nc++] = ly;
        }
        if (order == 0) {
            cand[nc][0] = cx + sx, cand[nc][1] = cy + sy;
            cjamb[nc] = false;
            cside[nc] = SIDE_X, cline[nc++] = lx;
        }
        for (int i = 0; i < nc; i++)
            if (map_is_wall(m, cand[i][0], cand[i][1])) {
                set_hit(r, cand[i][0], cand[i][1], cside[i], cline[i], px,
                        py, rdx, rdy, n, out);
                out->jamb = cjamb[i];
                return 0;
            }
        if (order <= 0) {
            cx += sx;
            lx += 2 * sx;
        }
        if (order >= 0) {
            cy += sy;
            ly += 2 * sy;
        }
        kind = door_kind(m, cx, cy);
        plane = kind != REF_FLOOR;
    }
    return -2;
}

bool ref_gap_corner(const struct map *m, long X, long Y)
{
    bool a = map_is_wall(m, X - 1, Y - 1), b = map_is_wall(m, X, Y - 1);
    bool c = map_is_wall(m, X - 1, Y), d = map_is_wall(m, X, Y);
    return (a && d && !b && !c) || (b && c && !a && !d);
}

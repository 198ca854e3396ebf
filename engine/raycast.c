/*
 * raycast.c - where a ray first meets a wall: the exact grid DDA and the
 * seed's fixed-step march.
 *
 * The DDA (Amanatides & Woo) walks the cells a ray p + t*r crosses, in
 * order.  In each cell the ray leaves through the next vertical grid line
 * (x = gx) or the next horizontal one (y = gy), whichever it reaches first,
 * and the whole algorithm is only as right as that one decision.  Textbook
 * code compares two accumulated floating-point distances (sideDist +=
 * deltaDist) and so takes the wrong branch whenever rounding has moved them
 * past each other: near grid corners, for far coordinates, after many steps.
 * Here the decision is exact for the double inputs given: it is the sign of
 * a 2D orientation, evaluated first in plain double with a proven error
 * bound and, only when that bound cannot decide, exactly (error-free
 * transformations, see exact_sign()).  The t of a crossing is computed
 * from its own grid line each time.  Only the step decision itself uses an
 * accumulated sum, and only where it is certain: the plain steps decide by
 * the sign of a running sum whose rounding error is bounded (see "The step
 * filter"), and a step near a tie asks the exact test; the decisions are
 * the exact test's, bit for bit (ray_cast_dda_unfiltered() asks it at
 * every step, for the tests and the benchmark to compare).  A ray exactly
 * through a grid corner follows the corner rule of raycast.h and
 * docs/raycasting.md, so it never slips between two walls that touch only at
 * that corner.
 *
 * Doors are one more exact decision of the same kind.  In a door cell the
 * ray meets the door's plane at the half step (x = cx + 1/2 or y = cy + 1/2,
 * exact in double): whether it gets there before it leaves the cell is
 * first_line() with the plane in place of a grid line, and whether the
 * crossing lies in the door's closed part is the sign of one more sum of
 * products (door_plane()), filtered in double and settled exactly by the
 * same exact_sign().
 *
 * The march is the seed's method, kept for comparison: it samples the ray at
 * fixed Euclidean steps and stops at the first sample inside a wall (or a
 * door cell whose door is not fully open).
 *
 * Pure: no globals, no I/O, no allocation.
 */
#include "w3d/raycast.h"

#include <float.h>
#include <limits.h>
#include <math.h>

/* Unit roundoff of double, 2^-53: |fl(x) - x| <= U_ROUND * |fl(x)|. */
#define U_ROUND (DBL_EPSILON / 2)
/* Absolute slack that covers the rounding of results in the subnormal range
 * (at most 2^-1075 each) in the error bounds below. */
#define TINY_SLACK 0x1p-1000
/* Exponent gap that separates the groups of exact_sign(); see there. */
#define EXACT_GAP 60
/* Most products exact_sign() sums (the door test has five). */
#define EXACT_TERMS_MAX 6
/* The step filter is used for rays whose larger component is at most this
 * (so that its running sum cannot overflow); larger ones take first_line()
 * at every step.  See "The step filter". */
#define FILTER_MAX 0x1p1000
/* The march takes at most this many samples (then reports no hit). */
#define MARCH_SAMPLES_MAX 100000000.0

/* ---------------------------------------------------------------------------
 * Error-free transformations and the exact sign of a sum of products.
 */

/* s + e == a + b exactly, s = fl(a + b) (Knuth's TwoSum; no overflow). */
static void two_sum(double a, double b, double *s, double *e)
{
    double x = a + b;
    double bv = x - a;
    double av = x - bv;
    *s = x;
    *e = (a - av) + (b - bv);
}

/* Sign of x[0] + ... + x[n-1], exactly.  Shewchuk's Grow-Expansion adds the
 * numbers one by one into a nonoverlapping expansion e[] (ordered by
 * increasing magnitude, zeros allowed) whose sum is exactly the sum so far;
 * the sign of such an expansion is the sign of its largest nonzero part. */
static int expansion_sign(int n, const double *x)
{
    double e[2 * EXACT_TERMS_MAX];
    int ne = 0;
    for (int i = 0; i < n; i++) {
        double q = x[i];
        for (int j = 0; j < ne; j++)
            two_sum(q, e[j], &q, &e[j]);
        e[ne++] = q;
    }
    for (int j = ne - 1; j >= 0; j--)
        if (e[j] != 0)
            return e[j] > 0 ? 1 : -1;
    return 0;
}

/*
 * Sign of u[0]*v[0] + ... + u[n-1]*v[n-1] (n <= EXACT_TERMS_MAX = 6),
 * exactly, for any finite doubles, subnormal or huge.
 *
 * Each product is split into a power of two and two doubles near 1: with
 * u = mu * 2^eu and v = mv * 2^ev (mu, mv in [1, 2), exact by ilogb/scalbn),
 * mu * mv = p + q exactly, where p = fl(mu * mv) and q = fma(mu, mv, -p).
 * Neither p nor q can underflow or overflow, whatever eu and ev are.
 *
 * That leaves at most 12 parts f * 2^x with 53-bit f in [1, 2).  Sorted by
 * x, they fall into groups in which neighbours are at most EXACT_GAP
 * binades apart.  Within a group, scaling every part by 2^-(largest x) is
 * exact (the smallest part is at least 2^-(11*EXACT_GAP), a normal double,
 * and keeps all its bits), so the group sums exactly with expansion_sign().
 * A nonzero group sum is a multiple of the lowest bit of its smallest part,
 * 2^(xmin - 52), while each later part is below 2^(xmin - EXACT_GAP) and all
 * of them together below 12 * 2^(xmin - EXACT_GAP) < 2^(xmin - 56): they
 * cannot change its sign.  If the group sums to zero, the next group
 * decides, and so on.
 */
static int exact_sign(int n, const double *u, const double *v)
{
    double f[2 * EXACT_TERMS_MAX];
    int x[2 * EXACT_TERMS_MAX];
    int k = 0;
    for (int i = 0; i < n; i++) {
        if (u[i] == 0 || v[i] == 0)
            continue;
        int eu = ilogb(u[i]), ev = ilogb(v[i]);
        double mu = scalbn(u[i], -eu), mv = scalbn(v[i], -ev);
        double pq[2];
        pq[0] = mu * mv;
        pq[1] = fma(mu, mv, -pq[0]);
        for (int j = 0; j < 2; j++) {
            if (pq[j] == 0)
                continue;
            int e = ilogb(pq[j]);
            double fj = scalbn(pq[j], -e);
            int xj = eu + ev + e;
            int at = k++; /* insertion sort, largest exponent first */
            while (at > 0 && x[at - 1] < xj) {
                f[at] = f[at - 1];
                x[at] = x[at - 1];
                at--;
            }
            f[at] = fj;
            x[at] = xj;
        }
    }
    for (int i = 0; i < k;) {
        double g[2 * EXACT_TERMS_MAX];
        int j = i, top = x[i];
        do {
            g[j - i] = scalbn(f[j], x[j] - top);
            j++;
        } while (j < k && x[j - 1] - x[j] <= EXACT_GAP);
        int s = expansion_sign(j - i, g);
        if (s != 0)
            return s;
        i = j;
    }
    return 0;
}

/* ---------------------------------------------------------------------------
 * The two decisions of the DDA.
 *
 * The DDA works in mirrored coordinates in which both steps are positive:
 * qx = sx * px and gx = sx * (next x line), with sx the sign of rdx (and the
 * same for y), ax = |rdx|.  Negation is exact, so gx - qx is exactly the
 * distance |bx - px| to the next x line, and the ray reaches it at
 * tx = (gx - qx) / ax.  Grid lines are integers, exact in double.
 */

/*
 * Which line does the ray reach first?  1: the x line (tx < ty), -1: the y
 * line, 0: both at once, i.e. the ray passes exactly through the corner
 * (gx, gy).  tx < ty  <=>  ax*(gy - qy) - ay*(gx - qx) > 0, which is (up to
 * the sign sx*sy) the orientation rdx*(by - py) - rdy*(bx - px) of the
 * corner relative to the ray.
 *
 * Filter: with hx = fl(gx - qx) = (gx - qx)(1 + d1), |d1| <= u, and each
 * product and the difference rounded once, the computed d differs from the
 * true value by at most 3u(ax*hy + ay*hx) + u^2(...) + the subnormal slack;
 * 4u * fl(a1 + a2) + TINY_SLACK covers that.  Only when |d| is below the
 * bound (the corner is within a few ulps of the ray, or overflow produced an
 * inf or NaN, which fails both comparisons) do we pay for the exact sign of
 * ax*(hy + ly) - ay*(hx + lx), with both differences split exactly by
 * TwoSum.
 */
static inline int first_line(double ax, double ay, double gx, double qx,
                             double gy, double qy)
{
    double hx = gx - qx, hy = gy - qy;
    double a1 = ax * hy, a2 = ay * hx;
    double d = a1 - a2;
    double bound = 4 * U_ROUND * (a1 + a2) + TINY_SLACK;
    if (d > bound)
        return 1;
    if (d < -bound)
        return -1;
    double lx, ly;
    two_sum(gx, -qx, &hx, &lx);
    two_sum(gy, -qy, &hy, &ly);
    const double u[4] = {ax, ax, -ay, -ay};
    const double v[4] = {hy, ly, hx, lx};
    return exact_sign(4, u, v);
}

/*
 * The step filter: first_line() without its products.
 *
 * first_line() computes D = ax*(gy - qy) - ay*(gx - qx) afresh at every
 * step.  D is ax*ay*(ty - tx), the difference of the two side distances of
 * the textbook DDA scaled by ax*ay, and it changes by a constant at each
 * step: an x step (gx + 1) takes ay from it, a y step (gy + 1) adds ax.  So
 * the DDA keeps it as a running sum dd (one addition per step, like the
 * textbook's sideDist += deltaDist) and decides by its sign whenever that
 * sign is certain, |dd| > tie; only near a tie does it ask first_line(),
 * which decides exactly as before.  The decisions are therefore the same
 * as first_line()'s at every step, bit for bit, if tie bounds |dd - D|.
 *
 * The bound.  Let M = max(ax, ay) and t0 the t of the last crossing taken
 * (0 at the start).  While every decision is right, tx is in [t0, t0 +
 * 1/ax] and ty in [t0, t0 + 1/ay] (true at the start, where 0 <= gx - qx
 * <= 1 and the same for y, and kept by each step, which moves t0 to the
 * smaller of the two and that one on by its 1/a), so D = ax*ay*(ty - tx)
 * lies in [-ay, ax] and |D| <= M at every step.  The first dd is
 * first_line()'s d, within e0 = 4u*fl(a1 + a2) + TINY_SLACK of D (its
 * comment).  Each step adds or subtracts ax or ay exactly in the reals and
 * rounds once in double: with e the error before the step, the exact sum
 * of dd and +-a is within e of the new D, so at most M + e in size, and its
 * rounding adds at most u*(M + e).  After n steps the error is at most
 * (1 + u)^n * e0 + ((1 + u)^n - 1) * M <= (e0 + n*u*M) * (1 + 2^-19) for
 * the n <= limit < 2^33 steps a ray can take (limit = w + h + 4, w and h
 * ints; a door cell's pass adds nothing).  At a corner (first_line() said 0) D is exactly 0, so dd
 * restarts as fl(ax - ay), within u*M of the new D, which counts as one
 * more step.  So the error is at most (e0 + (limit + 1)*u*M)(1 + 2^-19)
 * at every step.  And e0 <= 8u*M + TINY_SLACK, because hx, hy <= 1 at the
 * start: a1 = fl(ax*hy) <= ax, a2 <= ay, fl(a1 + a2) <= 2M.  Hence
 *
 *     tie = M * ((limit + 9) * 2u) + 2 * TINY_SLACK
 *
 * (what the DDA computes: (limit + 9) * 2u is exact, the product and the
 * sum round once each) is at least twice that bound less two roundings: the
 * factor 2 covers (1 + 2^-19) and tie's own roundings many times over.
 * Overflow: the bound needs every dd finite; |dd| <= M + tie < 2M, so the
 * filter is used for M <= FILTER_MAX = 2^1000 only, and for larger rays tie
 * is INFINITY (every step asks first_line(), and a dd that overflowed is
 * never read).
 * Underflow: an addition is exact when its result is subnormal, so only e0
 * has an absolute part (TINY_SLACK).  |D|/|r| is the distance from the
 * corner (gx, gy) to the ray's line and |r| >= M, so first_line() is asked
 * only when that corner lies within tie/M, 2(limit + 9)u map units, of the
 * line: 2e-14 on the built-in 40x28 map, 2e-12 on a 4096x4096 one.
 * Random rays come that close about once in 10^12 steps; rays exactly
 * through corners always do, and are decided exactly, as before.
 */

/*
 * Is the crossing of line g at t = (g - q)/a beyond max_depth md?  Exactly:
 * (g - q)/a > md  <=>  g - q > md*a, with ma = fl(md*a) computed once per
 * ray.  fl(g - q), ma, the margin product and the slack sum round once each
 * (relative u, or an absolute subnormal error below TINY_SLACK; an ma that
 * overflowed to inf correctly says "not beyond"), four roundings in all, so
 * a margin of 8u decides all but near-ties, which exact_sign() settles.  No
 * division per step: lim holds the two margins, worked out once per ray by
 * depth_limits().
 */
static void depth_limits(double ma, double lim[2])
{
    lim[0] = ma * (1 - 8 * U_ROUND) - TINY_SLACK;
    lim[1] = ma * (1 + 8 * U_ROUND) + TINY_SLACK;
}

static inline bool beyond(double g, double q, double a, const double lim[2],
                          double md)
{
    double h = g - q;
    if (h > lim[1])
        return true;
    if (h < lim[0])
        return false;
    const double u[3] = {g, -q, -md};
    const double v[3] = {1, 1, a};
    return exact_sign(3, u, v) > 0;
}

/* t = (g - q)/a, nearly correctly rounded: with g - q = h + l exactly,
 * t0 = fl(h/a) and the remainder h - t0*a (exact by fma), t0 is corrected
 * by (remainder + l)/a. */
static inline double cross_t(double g, double q, double a)
{
    double h, l;
    two_sum(g, -q, &h, &l);
    double t = h / a;
    if (!isfinite(t))
        return t;
    return t + (fma(-t, a, h) + l) / a;
}

/* ---------------------------------------------------------------------------
 * Shared helpers.
 */

static double clamp01(double v)
{
    return v < 0 ? 0 : v > 1 ? 1 : v;
}

/* floor(v) as an int, saturated: only ever called on finite v. */
static int floor_int(double v)
{
    double f = floor(v);
    if (f < (double)INT_MIN)
        return INT_MIN;
    if (f > (double)INT_MAX)
        return INT_MAX;
    return (int)f;
}

/* floor(v) for |v| < 2^62, without a call into libm (the engine is built
 * without -msse4.1, so floor() is not inlined): the conversion truncates
 * toward zero, exactly, and a negative non-integer v is one more below. */
static inline long floor_small(double v)
{
    long i = (long)v;
    return i - ((double)i > v);
}

/* (x, y) lies in the grid: x0 <= x < x0 + w and likewise for y.  Checked in
 * double before any conversion, so huge values never reach an int. */
static bool in_grid(const struct map *m, double x, double y)
{
    return x >= (double)m->x0 && x < (double)((long)m->x0 + m->w) &&
           y >= (double)m->y0 && y < (double)((long)m->y0 + m->h);
}

static bool inputs_ok(const struct map *m, double px, double py, double rdx,
                      double rdy, double max_depth)
{
    return m && isfinite(px) && isfinite(py) && isfinite(rdx) &&
           isfinite(rdy) && isfinite(max_depth) && max_depth > 0 &&
           (rdx != 0 || rdy != 0);
}

/* The camera's own cell is a wall (or outside the grid): hit at t = 0.  The
 * cell is floor(p), saturated to the int range for far-away cameras; the
 * face is taken as SIDE_X with offset y - floor(y). */
static void hit_own_cell(double px, double py, struct ray_hit *hit)
{
    *hit = (struct ray_hit){
        .hit = true,
        .cell_x = floor_int(px),
        .cell_y = floor_int(py),
        .side = SIDE_X,
        .dist = 0,
        .offset = clamp01(py - floor(py)),
        .steps = 1,
    };
}

static void miss(double max_depth, struct ray_hit *hit)
{
    *hit = (struct ray_hit){.hit = false, .dist = max_depth};
}

/* Offset of the hit along its face: (coordinate p + t*r) - cell, with
 * p - cell split exactly by TwoSum so that only t's rounding and one fma
 * rounding remain. */
static double face_offset(double p, double t, double r, long cell)
{
    double h, l;
    two_sum(p, -(double)cell, &h, &l);
    return clamp01(fma(t, r, h) + l);
}

/* ---------------------------------------------------------------------------
 * The exact DDA.
 */

/* Is (cx, cy) a door with its walls west and east (we) or north and south
 * (!we)?  A wall the ray meets on leaving such a cell, across that axis,
 * is one of the door's two walls: a jamb. */
static inline bool door_walls_on(const struct map *m, long cx, long cy,
                                 bool we)
{
    return map_is_door(m, cx, cy) && map_door_we(m, cx, cy) == we;
}

/* One ray, in the mirrored coordinates of first_line(): signs s, absolute
 * components a, camera q and next grid lines g (gx, gy advance as the ray
 * crosses them), and the margins of beyond() for max_depth md. */
struct dda {
    double px, py, rdx, rdy, md;
    int sx, sy;
    double ax, ay, qx, qy, gx, gy;
    double lim_x[2], lim_y[2];
};

/*
 * The corner rule.  The ray passes exactly through the corner between cell
 * (cx, cy) and its neighbours across the x line, across the y line and on
 * the diagonal, touching all three at the same t.  The first wall in that
 * order is hit (side SIDE_X, SIDE_Y, SIDE_X).  The hit point is the corner
 * itself, so the offset is exactly 0 or 1.  Returns which of the three was
 * hit (0, 1, 2), or -1 (the ray goes on into the diagonal cell) when none
 * is a wall.  A door cell is not a wall: touching it at a corner, the ray
 * never reaches its plane.
 */
static int corner_hit(const struct map *m, long cx, long cy, int sx, int sy,
                      int *steps, long *hx, long *hy, enum ray_side *side,
                      double *offset)
{
    const long nx[3] = {cx + sx, cx, cx + sx};
    const long ny[3] = {cy, cy + sy, cy + sy};
    const enum ray_side sd[3] = {SIDE_X, SIDE_Y, SIDE_X};
    /* y of the corner minus the cell's y for the x faces, x minus the
     * cell's x for the y face */
    const double off[3] = {sy > 0 ? 1 : 0, sx > 0 ? 1 : 0, sy > 0 ? 0 : 1};
    for (int i = 0; i < 3; i++) {
        ++*steps;
        if (map_is_wall(m, nx[i], ny[i])) {
            *hx = nx[i];
            *hy = ny[i];
            *side = sd[i];
            *offset = off[i];
            return i;
        }
    }
    return -1;
}

/*
 * Does the door's plane crossing lie in its closed part?  For a door
 * between walls west and east (plane y = cy + 1/2, in mirrored coordinates
 * gp = gy - 1/2), the ray crosses it at t = (gp - qy)/ay, at x = px +
 * t*rdx, and the closed part is x - cx >= f (f = pos/DOOR_STEPS): multiplied
 * by ay > 0, the sign of
 *
 *     S = ay*(px - cx - f) + rdx*(gp - qy)       (>= 0: the door is hit)
 *
 * Generally: aP, qP on the plane's axis, pO, cO, rO on the other.
 *
 * Filter: e1 = fl(pO - cO), e2 = fl(e1 - f), A = fl(aP*e2), B = fl(rO*fl(gp -
 * qP)) and d = fl(A + B) each round once (|fl(x) - x| <= u|fl(x)|), so
 * |d - S| <= u|d| + 2u|A| + 2u|B| + u*aP*|e1| (to first order), plus the
 * subnormal slack; |d| above 4u(|A| + |B| + aP|e1|) + TINY_SLACK leaves
 * more than half of |d| to spare, and sign(d) is sign(S) (and S != 0).
 * Otherwise (near the door's edge, or an overflow to inf or NaN), the five
 * products are summed exactly by exact_sign().
 */
static int door_sign(double aP, double pO, double cO, double f, double rO,
                     double gp, double qP)
{
    double e1 = pO - cO, e2 = e1 - f;
    double A = aP * e2, B = rO * (gp - qP);
    double d = A + B;
    double bound = 4 * U_ROUND * (fabs(A) + fabs(B) + aP * fabs(e1)) +
                   TINY_SLACK;
    if (d > bound)
        return 1;
    if (d < -bound)
        return -1;
    const double u[5] = {aP, -aP, -aP, rO, -rO};
    const double v[5] = {pO, cO, f, gp, qP};
    return exact_sign(5, u, v);
}

/*
 * The plane of the door in the ray's cell (cx, cy), which the ray has not
 * met yet.  For a door between walls west and east (we) the plane is
 * y = cy + 1/2 and lies ahead when sy != 0 and qy <= gp (qy == gp: the
 * camera is on it, crossed at t = 0); a ray with sy == 0 runs along it and
 * never crosses it.  The ray meets it before leaving the cell unless the
 * next x line comes strictly first (first_line() with the plane for the y
 * line); on a tie the plane comes first (the crossing is then on the cell's
 * edge, the jamb face).  A door between walls north and south: x and y
 * swapped.
 *
 * Returns 1 with *hit filled in (the closed part is hit), -1 when the
 * crossing lies beyond max_depth (a miss), 0 when the ray goes on (no
 * crossing in this cell, or one in the open part).
 */
__attribute__((noinline)) /* rare: kept out of the DDA's loop */
static int door_plane(const struct dda *r, const struct map *m,
                      const struct door *doors, long cx, long cy, bool we,
                      int steps, struct ray_hit *hit)
{
    int sP = we ? r->sy : r->sx, sO = we ? r->sx : r->sy;
    double qP = we ? r->qy : r->qx, aP = we ? r->ay : r->ax;
    double gp = (we ? r->gy : r->gx) - 0.5;
    if (sP == 0 || qP > gp)
        return 0;
    if (sO != 0) {
        int first = we ? first_line(r->ax, r->ay, r->gx, r->qx, gp, r->qy)
                       : -first_line(r->ax, r->ay, gp, r->qx, r->gy, r->qy);
        if (first > 0)
            return 0; /* out through the jamb face before the plane */
    }
    if (beyond(gp, qP, aP, we ? r->lim_y : r->lim_x, r->md))
        return -1;
    int id = doors ? map_door_index(m, cx, cy) : -1;
    int pos = id >= 0 ? doors[id].pos : 0;
    if (pos >= DOOR_STEPS)
        return 0; /* fully open: nothing left in the cell */
    double f = door_fraction(pos > 0 ? pos : 0);
    double pO = we ? r->px : r->py, rO = we ? r->rdx : r->rdy;
    double cO = (double)(we ? cx : cy);
    if (door_sign(aP, pO, cO, f, rO, gp, qP) < 0)
        return 0; /* through the open part */

    double t = cross_t(gp, qP, aP);
    t = t < r->md ? t : r->md;
    double h, l;
    two_sum(pO, -cO, &h, &l);
    double off = fma(t, rO, h) + l - f;
    off = off < 0 ? 0 : off > 1 - f ? 1 - f : off;
    *hit = (struct ray_hit){
        .hit = true,
        .cell_x = (int)cx,
        .cell_y = (int)cy,
        .side = we ? SIDE_Y : SIDE_X,
        .dist = t,
        .offset = off,
        .steps = steps,
        .door = true,
    };
    return 1;
}

/* The hit on wall (hx, hy), reached across line g (first_line()'s mirrored
 * coordinates, q, a): t of the crossing, then the hit point along the face
 * (offset < 0: compute it from t). */
static inline void wall_hit(double g, double q, double a, double max_depth,
                            double px, double py, double rdx, double rdy,
                            long hx, long hy, enum ray_side side,
                            double offset, bool jamb, int steps,
                            struct ray_hit *hit)
{
    double t = cross_t(g, q, a);
    t = t < max_depth ? t : max_depth; /* the exact t is <= max_depth */
    if (offset < 0)
        offset = side == SIDE_X ? face_offset(py, t, rdy, hy)
                                : face_offset(px, t, rdx, hx);
    *hit = (struct ray_hit){
        .hit = true,
        .cell_x = (int)hx,
        .cell_y = (int)hy,
        .side = side,
        .dist = t,
        .offset = offset,
        .steps = steps,
        .jamb = jamb,
    };
}

/* The plain steps of the filtered DDA end in a wall (x line if line > 0)
 * here: its jamb flag (the cell left may be a door), then wall_hit().  The
 * loop of the plain steps exits into its own copy of this, not into the
 * general step's code (measured: 1-3 ns a ray less than a jump there,
 * which makes the compiler move the loop's registers to the general code's
 * places first). */
static inline void
plain_wall_hit(const struct map *m, int line, double g, double q, double a,
               double max_depth, double px, double py, double rdx,
               double rdy, long cx, long cy, int sx, int sy, int steps,
               struct ray_hit *hit)
{
    bool jamb = line > 0 ? door_walls_on(m, cx - sx, cy, true)
                         : door_walls_on(m, cx, cy - sy, false);
    wall_hit(g, q, a, max_depth, px, py, rdx, rdy, cx, cy,
             line > 0 ? SIDE_X : SIDE_Y, -1, jamb, steps, hit);
}

/*
 * The DDA itself.  filtered (a constant in each of its two callers, so the
 * compiler makes two copies) says how each step is decided: by the running
 * difference of the side distances, with first_line() only near ties (see
 * "The step filter" above), or by first_line() at every step (the previous
 * code, kept as ray_cast_dda_unfiltered() for the tests and the benchmark).
 * The filtered copy also takes a quicker way through the rest: floor()
 * without libm, no zeroing of *hit that every answer overwrites, and the
 * plain steps in a loop of their own.  Both give the same answers exactly.
 */
static inline __attribute__((always_inline)) int
dda_cast(const struct map *m, const struct door *doors, double px, double py,
         double rdx, double rdy, double max_depth, struct ray_hit *hit,
         bool filtered)
{
    if (!hit)
        return -1;
    if (!filtered) /* (every answer below fills in all of *hit) */
        *hit = (struct ray_hit){0};
    if (!inputs_ok(m, px, py, rdx, rdy, max_depth)) {
        *hit = (struct ray_hit){0};
        return -1;
    }
    if (!in_grid(m, px, py)) {
        hit_own_cell(px, py, hit);
        return 0;
    }
    /* In the grid, floor() is a small integer: safe to convert.  A camera
     * exactly on x = 3.0 is in cell 3 (cells are half-open). */
    long cx = filtered ? floor_small(px) : (long)floor(px);
    long cy = filtered ? floor_small(py) : (long)floor(py);
    unsigned char c = (unsigned char)map_get(m, cx, cy);
    if (map_cell_is_wall(c)) {
        hit_own_cell(px, py, hit);
        return 0;
    }

    int sx = (rdx > 0) - (rdx < 0), sy = (rdy > 0) - (rdy < 0);
    double ax = fabs(rdx), ay = fabs(rdy);
    /* Mirrored coordinates (see first_line()).  Moving -x from x = 3.0, the
     * next line is x = 3 itself: gx - qx = 0, crossed at t = 0. */
    double qx = sx < 0 ? -px : px, gx = sx < 0 ? -(double)cx : cx + 1.0;
    double qy = sy < 0 ? -py : py, gy = sy < 0 ? -(double)cy : cy + 1.0;
    double lim_x[2], lim_y[2]; /* see beyond() */
    depth_limits(max_depth * ax, lim_x);
    depth_limits(max_depth * ay, lim_y);
    int steps = 1;

    /* Every pass moves at least one cell in x or y, so the ray is outside
     * the grid (a wall) after at most w + h - 1 passes (one more for a
     * camera in a door cell, whose first pass only looks at the plane).
     * Door cells are rare: the pass that enters one ends at door_cell,
     * below, out of the way of the plain steps (measured: the loop stays
     * as fast as it was without doors). */
    long limit = (long)m->w + m->h + 4;
    bool own_door = c == MAP_DOOR; /* the camera stands in a door cell */

    /* The step filter: dd is D = ax*(gy - qy) - ay*(gx - qx) kept as a
     * running sum, tie its error bound (INFINITY: every step asks
     * first_line()).  An axis-parallel ray has a fixed answer: dd = +-1,
     * which the steps do not change (they add ay = 0 or ax = 0), with
     * tie = 0. */
    double dd = sy == 0 ? 1 : -1, tie = 0;
    if (filtered && sx != 0 && sy != 0) {
        double hx = gx - qx, hy = gy - qy;
        double a1 = ax * hy, a2 = ay * hx;
        double big = ax > ay ? ax : ay;
        dd = a1 - a2;
        tie = big <= FILTER_MAX ? big * ((double)(limit + 9) * 2 * U_ROUND) +
                                      2 * TINY_SLACK
                                : INFINITY;
    }
    long pass = 0;
    int line;         /* the step taken: 1 x line, -1 y line, 0 corner */
    double g, q, a;   /* the line crossed, as first_line() sees it */
    for (; pass < limit; pass++) {
        if (own_door) {
            own_door = false;
            goto door_cell;
        }
        if (filtered) {
            /* The plain steps, as long as each one is certain: dd far
             * from a tie, the crossing certainly within max_depth (see
             * beyond()), and the cell entered floor.  No call in this
             * loop, so that its state stays in registers.  Anything else
             * (a near-tie, a crossing near or past max_depth, a wall, a
             * door) goes on below, which decides it as before. */
            for (;;) {
                if (!(fabs(dd) > tie))
                    break;
                if (dd > 0) {
                    if (!(gx - qx < lim_x[0]))
                        break;
                    line = 1;
                    g = gx, q = qx, a = ax;
                    cx += sx;
                    gx += 1;
                    dd -= ay;
                } else {
                    if (!(gy - qy < lim_y[0]))
                        break;
                    line = -1;
                    g = gy, q = qy, a = ay;
                    cy += sy;
                    gy += 1;
                    dd += ax;
                }
                steps++;
                c = (unsigned char)map_get(m, cx, cy);
                if (map_cell_is_wall(c)) {
                    plain_wall_hit(m, line, g, q, a, max_depth, px, py, rdx,
                                   rdy, cx, cy, sx, sy, steps, hit);
                    return 0;
                }
                if (c == MAP_DOOR)
                    goto entered;
                if (++pass >= limit)
                    goto out;
            }
        }
        line = sy == 0   ? 1
               : sx == 0 ? -1
               : filtered && dd > tie  ? 1
               : filtered && dd < -tie ? -1
                                       : first_line(ax, ay, gx, qx, gy, qy);
        g = line >= 0 ? gx : gy, q = line >= 0 ? qx : qy;
        a = line >= 0 ? ax : ay;
        if (beyond(g, q, a, line >= 0 ? lim_x : lim_y, max_depth))
            break;

        long hx, hy;            /* the cell entered (or hit) */
        enum ray_side side;
        double offset;          /* -1: compute from t below */
        bool jamb;              /* leaving a door cell through the face of
                                 * one of its two walls */
        if (line != 0) {
            if (line > 0) {
                cx += sx;
                gx += 1;
                dd -= ay;
            } else {
                cy += sy;
                gy += 1;
                dd += ax;
            }
            steps++;
            c = (unsigned char)map_get(m, cx, cy);
        entered: /* from the plain steps above: line, g, q, a, c set */
            offset = -1;
            if (!map_cell_is_wall(c)) {
                if (c == MAP_DOOR)
                    goto door_cell;
                continue;
            }
            hx = cx;
            hy = cy;
            side = line > 0 ? SIDE_X : SIDE_Y;
            /* the cell left: a door whose walls are on this axis? */
            jamb = line > 0 ? door_walls_on(m, cx - sx, cy, true)
                            : door_walls_on(m, cx, cy - sy, false);
        } else {
            gx += 1;
            gy += 1;
            dd = ax - ay; /* D was exactly 0: a fresh start */
            offset = -1;
            int i = corner_hit(m, cx, cy, sx, sy, &steps, &hx, &hy, &side,
                               &offset);
            if (i < 0) {
                cx += sx; /* on into the diagonal cell */
                cy += sy;
                if (map_get(m, cx, cy) == MAP_DOOR)
                    goto door_cell;
                continue;
            }
            jamb = i < 2 && door_walls_on(m, cx, cy, i == 0);
        }

        wall_hit(g, q, a, max_depth, px, py, rdx, rdy, hx, hy, side, offset,
                 jamb, steps, hit);
        return 0;

    door_cell: {
        /* The ray is in door cell (cx, cy): its plane before the cell's
         * exit.  (door_plane() gets a copy of the ray's state, so that the
         * loop's own stays in registers.) */
        const struct dda r = {
            .px = px, .py = py, .rdx = rdx, .rdy = rdy, .md = max_depth,
            .sx = sx, .sy = sy, .ax = ax, .ay = ay, .qx = qx, .qy = qy,
            .gx = gx, .gy = gy,
            .lim_x = {lim_x[0], lim_x[1]}, .lim_y = {lim_y[0], lim_y[1]},
        };
        int d = door_plane(&r, m, doors, cx, cy, map_door_we(m, cx, cy),
                           steps, hit);
        if (d > 0)
            return 0;
        if (d < 0)
            break;
        /* not met, or through the open part: on to the cell's exit */
    }
    }
out:
    miss(max_depth, hit);
    return 0;
}

int ray_cast_dda(const struct map *m, const struct door *doors, double px,
                 double py, double rdx, double rdy, double max_depth,
                 struct ray_hit *hit)
{
    return dda_cast(m, doors, px, py, rdx, rdy, max_depth, hit, true);
}

int ray_cast_dda_unfiltered(const struct map *m, const struct door *doors,
                            double px, double py, double rdx, double rdy,
                            double max_depth, struct ray_hit *hit)
{
    return dda_cast(m, doors, px, py, rdx, rdy, max_depth, hit, false);
}

/* ---------------------------------------------------------------------------
 * The seed's march.
 */

/* Is the sample's cell (fx, fy), in the grid and not a wall, a door cell
 * (not the camera's own, cx, cy) whose door is not fully open? */
static bool march_door(const struct map *m, const struct door *doors,
                       double fx, double fy, double cx, double cy)
{
    if (!map_is_door(m, (long)fx, (long)fy) || (fx == cx && fy == cy))
        return false;
    int id = doors ? map_door_index(m, (long)fx, (long)fy) : -1;
    return id < 0 || doors[id].pos < DOOR_STEPS;
}

int ray_cast_march(const struct map *m, const struct door *doors, double px,
                   double py, double rdx, double rdy, double max_depth,
                   double step, struct ray_hit *hit)
{
    if (!hit)
        return -1;
    *hit = (struct ray_hit){0};
    if (!inputs_ok(m, px, py, rdx, rdy, max_depth) || !isfinite(step) ||
        !(step > 0))
        return -1;
    if (!in_grid(m, px, py) ||
        map_is_wall(m, (long)floor(px), (long)floor(py))) {
        hit_own_cell(px, py, hit);
        return 0;
    }

    /* Sample k is at Euclidean length k*step, i.e. t_k = k*dt with
     * dt = step/|r|.  |r| is computed as s*hypot(rdx/s, rdy/s), s the larger
     * component, so it cannot overflow.  The sample count is capped at
     * MARCH_SAMPLES_MAX: a step tiny next to max_depth*|r| reports no hit
     * after that many samples instead of looping for ages. */
    double s = fmax(fabs(rdx), fabs(rdy));
    double dt = step / s / hypot(rdx / s, rdy / s);
    double kmax = max_depth / dt + 1;
    if (!(kmax <= MARCH_SAMPLES_MAX))
        kmax = MARCH_SAMPLES_MAX;

    double own_x = floor(px), own_y = floor(py);
    double prev_x = own_x, prev_y = own_y;
    for (long k = 1; k <= (long)kmax; k++) {
        double t = (double)k * dt;
        if (t > max_depth)
            break;
        double x = px + t * rdx, y = py + t * rdy;
        double fx = floor(x), fy = floor(y);
        bool door = false;
        if (in_grid(m, x, y) && !map_is_wall(m, (long)fx, (long)fy) &&
            !(door = march_door(m, doors, fx, fy, own_x, own_y))) {
            prev_x = fx;
            prev_y = fy;
            continue;
        }
        /* Guess the face from how the cell changed since the last sample:
         * only x changed -> an x face, only y -> a y face.  Both: the line
         * crossed last (smaller overshoot in t) is taken as the face. */
        enum ray_side side = SIDE_X;
        if (fx == prev_x)
            side = SIDE_Y;
        else if (fy != prev_y) {
            double bx = rdx > 0 ? fx : fx + 1, by = rdy > 0 ? fy : fy + 1;
            if (fabs(x - bx) * fabs(rdy) > fabs(y - by) * fabs(rdx))
                side = SIDE_Y;
        }
        *hit = (struct ray_hit){
            .hit = true,
            .cell_x = floor_int(x),
            .cell_y = floor_int(y),
            .side = side,
            .dist = t,
            .offset = clamp01(side == SIDE_X ? y - fy : x - fx),
            .steps = (int)k,
            .door = door,
        };
        return 0;
    }
    miss(max_depth, hit);
    return 0;
}

int ray_cast(enum ray_algo algo, const struct map *m, const struct door *doors,
             double px, double py, double rdx, double rdy, double max_depth,
             double step, struct ray_hit *hit)
{
    switch (algo) {
    case RAY_DDA:
        return ray_cast_dda(m, doors, px, py, rdx, rdy, max_depth, hit);
    case RAY_MARCH:
        return ray_cast_march(m, doors, px, py, rdx, rdy, max_depth, step,
                              hit);
    }
    if (hit)
        *hit = (struct ray_hit){0};
    return -1;
}

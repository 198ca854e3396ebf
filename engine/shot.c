/*
 * shot.c - does a shot meet a body, and which body first: exact (shot.h).
 *
 * The questions are signs of small polynomials in the inputs (degree 4,
 * and 8 for the entry order of two discs that overlap).  With
 * u = c - p (the body's centre seen from the shooter), a = d.d, b = d.u
 * and q = u.u - r^2, the segment p + t d, 0 <= t <= T, meets the closed
 * disc exactly when
 *
 *     q <= 0                                    (p is in the disc), or
 *     b > 0 and b < aT and b^2 - a q >= 0       (the line's nearest point
 *                                                to c lies inside the
 *                                                segment, at t = b/a, and
 *                                                is within r), or
 *     b > 0 and b >= aT and |u - T d|^2 <= r^2  (the segment's end is
 *                                                its nearest point)
 *
 * (with q > 0 and b <= 0 the disc lies behind p: the distance grows along
 * the whole segment).  b^2 - a q = a * (r^2 - distance^2 from c to the
 * line), so these are "distance <= r" without a square root.
 *
 * Each sign is first taken from a double evaluation, when that is farther
 * from 0 than a bound on its rounding error (the filter: almost always).
 * Otherwise the polynomial is evaluated exactly as a floating-point
 * expansion (J. R. Shewchuk, "Adaptive Precision Floating-Point
 * Arithmetic and Fast Robust Geometric Predicates", 1997): a list of
 * doubles of increasing magnitude, none overlapping another's bits, whose
 * exact sum is the value; two_sum() and two_prod() (with fma()) give a sum
 * or product of two doubles exactly as two doubles, and sums and products
 * of expansions are built from those.  The sign of an expansion is the
 * sign of its largest component.  No rounding happens anywhere on this
 * path, so the answer is that of real arithmetic on the given doubles.
 * (This needs round-to-nearest and no contraction of a*b+c into an fma
 * behind our back: C11 mode, -ffp-contract=off by default in ISO C mode,
 * and no -ffast-math.)
 */
#include "w3d/shot.h"

#include <math.h>

/*
 * Capacity of an expansion.  The degree-4 values of the hit test stay far
 * below it: b has at most 8 components (two products of a double by a
 * 2-component difference, 4 each), b^2 at most 2 * 8 * 8 = 128, a has 4,
 * q = u.u - r^2 at most 18, a q at most 144; 272 in all, and exp_mul()
 * compresses as it goes, so fewer.  The degree-8 values of the entry order
 * are kept compressed (exp_compress()), a few dozen components at most for
 * inputs in the domain of shot.h; should an operation ever not fit, the
 * expansion is marked invalid (n < 0) and the caller falls back (never seen).
 */
enum { EXP_CAP = 288 };
enum { EXP_INVALID = 2 }; /* exp_sign() of an invalid expansion */

/* Filter bounds: a double evaluation of these polynomials is off by far
 * less than this many times the square of the largest length involved (a
 * few dozen roundings of 2^-53 each), so a value beyond it has its sign. */
static const double filter_rel = 1e-10;

struct exp {
    int n;              /* components, >= 1 (a zero is one 0 component);
                         * < 0: invalid (did not fit) */
    double e[EXP_CAP];  /* increasing magnitude, nonoverlapping */
};

/* --- error-free transformations ----------------------------------------------- */

/* a + b = *s + *e exactly, *s = fl(a + b) (Knuth's TwoSum, any order). */
static void two_sum(double a, double b, double *s, double *e)
{
    double x = a + b;
    double bv = x - a;
    double av = x - bv;
    *e = (a - av) + (b - bv);
    *s = x;
}

/* a + b = *s + *e exactly, for |a| >= |b| (Dekker's FastTwoSum). */
static void fast_two_sum(double a, double b, double *s, double *e)
{
    double x = a + b;
    *e = b - (x - a);
    *s = x;
}

/* a * b = *p + *e exactly: fma() rounds a*b - p once, and it is exact. */
static void two_prod(double a, double b, double *p, double *e)
{
    double x = a * b;
    *e = fma(a, b, -x);
    *p = x;
}

/* --- expansions ----------------------------------------------------------------- */

/* h = the two-component expansion hi + lo, zeros dropped. */
static void exp_pair(double hi, double lo, struct exp *h)
{
    h->n = 0;
    if (lo != 0)
        h->e[h->n++] = lo;
    if (hi != 0 || h->n == 0)
        h->e[h->n++] = hi;
}

/* h = a - b exactly. */
static void exp_diff(double a, double b, struct exp *h)
{
    double s, e;
    two_sum(a, -b, &s, &e);
    exp_pair(s, e, h);
}

/* h = a * b exactly. */
static void exp_prod(double a, double b, struct exp *h)
{
    double p, e;
    two_prod(a, b, &p, &e);
    exp_pair(p, e, h);
}

/* h += b (Shewchuk's GROW-EXPANSION with zero elimination, in place: it
 * writes component k only after reading component i >= k).  h->n <
 * EXP_CAP. */
static void exp_grow(struct exp *h, double b)
{
    double q = b;
    int k = 0;
    for (int i = 0; i < h->n; i++) {
        double s, t;
        two_sum(q, h->e[i], &s, &t);
        q = s;
        if (t != 0)
            h->e[k++] = t;
    }
    if (q != 0 || k == 0)
        h->e[k++] = q;
    h->n = k;
}

/* h += f, one component at a time (h and f distinct). */
static void exp_add(struct exp *h, const struct exp *f)
{
    if (h->n < 0 || f->n < 0 || h->n + f->n > EXP_CAP) {
        h->n = -1;
        return;
    }
    for (int i = 0; i < f->n; i++)
        exp_grow(h, f->e[i]);
}

static void exp_neg(struct exp *h)
{
    for (int i = 0; i < h->n; i++)
        h->e[i] = -h->e[i];
}

/* h = e * b (SCALE-EXPANSION with zero elimination; h and e distinct). */
static void exp_scale(const struct exp *e, double b, struct exp *h)
{
    if (e->n < 0 || 2 * e->n > EXP_CAP) {
        h->n = -1;
        return;
    }
    double q, t;
    int k = 0;
    two_prod(e->e[0], b, &q, &t);
    if (t != 0)
        h->e[k++] = t;
    for (int i = 1; i < e->n; i++) {
        double p1, p0, s;
        two_prod(e->e[i], b, &p1, &p0);
        two_sum(q, p0, &s, &t);
        if (t != 0)
            h->e[k++] = t;
        fast_two_sum(p1, s, &q, &t);
        if (t != 0)
            h->e[k++] = t;
    }
    if (q != 0 || k == 0)
        h->e[k++] = q;
    h->n = k;
}

/* The same value in fewer components (Shewchuk's COMPRESS), in place. */
static void exp_compress(struct exp *h)
{
    if (h->n <= 1)
        return;
    int bottom = h->n - 1;
    double q = h->e[bottom];
    for (int i = h->n - 2; i >= 0; i--) {
        double qn, t;
        fast_two_sum(q, h->e[i], &qn, &t);
        if (t != 0) {
            h->e[bottom--] = qn;
            q = t;
        } else {
            q = qn;
        }
    }
    int top = 0;
    for (int i = bottom + 1; i < h->n; i++) {
        double qn, t;
        fast_two_sum(h->e[i], q, &qn, &t);
        if (t != 0)
            h->e[top++] = t;
        q = qn;
    }
    h->e[top++] = q;
    h->n = top;
}

/* h = e * f: the sum of e scaled by each component of f, compressed as it
 * grows (h distinct from both; tmp is scratch). */
static void exp_mul(const struct exp *e, const struct exp *f, struct exp *h,
                    struct exp *tmp)
{
    if (e->n < 0 || f->n < 0) {
        h->n = -1;
        return;
    }
    exp_scale(e, f->e[0], h);
    for (int i = 1; i < f->n && h->n >= 0; i++) {
        exp_scale(e, f->e[i], tmp);
        exp_add(h, tmp);
        exp_compress(h);
    }
}

/* The sign of the exact value: that of the largest component (EXP_INVALID
 * if it did not fit). */
static int exp_sign(const struct exp *h)
{
    if (h->n < 0)
        return EXP_INVALID;
    double top = h->e[h->n - 1];
    return (top > 0) - (top < 0);
}

/* --- the predicates ------------------------------------------------------------- */

/* The exact quantities of one disc seen from p along d. */
struct disc {
    struct exp ux, uy; /* u = c - p */
    struct exp a, b;   /* d.d, d.u */
    struct exp q;      /* u.u - r^2 */
};

static void disc_set(struct disc *k, double px, double py, double dx,
                     double dy, double cx, double cy, double r,
                     struct exp *t, struct exp *s)
{
    exp_diff(cx, px, &k->ux);
    exp_diff(cy, py, &k->uy);
    exp_mul(&k->ux, &k->ux, &k->q, s);
    exp_mul(&k->uy, &k->uy, t, s);
    exp_add(&k->q, t);
    exp_prod(r, r, t);
    exp_neg(t);
    exp_add(&k->q, t);
    exp_scale(&k->ux, dx, &k->b);
    exp_scale(&k->uy, dy, t);
    exp_add(&k->b, t);
    exp_prod(dx, dx, &k->a);
    exp_prod(dy, dy, t);
    exp_add(&k->a, t);
}

/* sign(|u|^2 - r^2), u = c - p, exactly. */
static int exact_q_sign(double px, double py, double cx, double cy, double r)
{
    struct exp ux, uy, q, t, s;
    exp_diff(cx, px, &ux);
    exp_diff(cy, py, &uy);
    exp_mul(&ux, &ux, &q, &s);
    exp_mul(&uy, &uy, &t, &s);
    exp_add(&q, &t);
    exp_prod(r, r, &t);
    exp_neg(&t);
    exp_add(&q, &t);
    return exp_sign(&q);
}

/* The exact decision of shot_meets_disc() (see the top of the file). */
static bool exact_meets(double px, double py, double dx, double dy,
                        double tm, double cx, double cy, double r)
{
    struct disc k;
    struct exp t, s, e;
    disc_set(&k, px, py, dx, dy, cx, cy, r, &t, &s);
    if (exp_sign(&k.q) <= 0)
        return true; /* p is in the disc */
    if (exp_sign(&k.b) <= 0)
        return false; /* the disc is behind */
    /* b - aT < 0: the nearest point of the line is inside the segment */
    exp_scale(&k.a, tm, &e);
    exp_neg(&e);
    exp_add(&e, &k.b);
    if (exp_sign(&e) < 0) {
        /* b^2 - a q >= 0 */
        exp_mul(&k.b, &k.b, &e, &s);
        exp_mul(&k.a, &k.q, &t, &s);
        exp_neg(&t);
        exp_add(&e, &t);
        return exp_sign(&e) >= 0;
    }
    /* the end of the segment is its nearest point: |u - T d|^2 <= r^2 */
    struct exp wx = k.ux, wy = k.uy, ww;
    exp_prod(tm, dx, &t);
    exp_neg(&t);
    exp_add(&wx, &t);
    exp_prod(tm, dy, &t);
    exp_neg(&t);
    exp_add(&wy, &t);
    exp_mul(&wx, &wx, &ww, &s);
    exp_mul(&wy, &wy, &t, &s);
    exp_add(&ww, &t);
    exp_prod(r, r, &t);
    exp_neg(&t);
    exp_add(&ww, &t);
    return exp_sign(&ww) <= 0;
}

bool shot_in_disc(double px, double py, double cx, double cy, double r)
{
    double ux = cx - px, uy = cy - py;
    double mag = fabs(ux) + fabs(uy) + fabs(r);
    double v = ux * ux + uy * uy - r * r, tol = filter_rel * mag * mag;
    if (v > tol)
        return false;
    if (v < -tol)
        return true;
    return exact_q_sign(px, py, cx, cy, r) <= 0;
}

bool shot_meets_disc(double px, double py, double dx, double dy,
                     double t_max, double cx, double cy, double r)
{
    /* The filter: the squared distance from c to the segment in doubles,
     * each branch of the formula continuous with the next, against r^2. */
    double ux = cx - px, uy = cy - py;
    double a = dx * dx + dy * dy, b = dx * ux + dy * uy, d2;
    if (b <= 0) {
        d2 = ux * ux + uy * uy;
    } else if (b >= a * t_max) {
        double wx = ux - t_max * dx, wy = uy - t_max * dy;
        d2 = wx * wx + wy * wy;
    } else {
        double cr = dx * uy - dy * ux;
        d2 = cr * cr / a;
    }
    double mag = fabs(ux) + fabs(uy) + fabs(r) +
                 fabs(t_max) * (fabs(dx) + fabs(dy));
    double v = d2 - r * r, tol = filter_rel * mag * mag;
    if (v > tol)
        return false;
    if (v < -tol)
        return true;
    return exact_meets(px, py, dx, dy, t_max, cx, cy, r);
}

int shot_cmp_along(double dx, double dy, double ax, double ay, double bx,
                   double by)
{
    double vx = ax - bx, vy = ay - by;
    double v = dx * vx + dy * vy;
    double tol = filter_rel * (fabs(dx) * fabs(vx) + fabs(dy) * fabs(vy));
    if (v > tol)
        return 1;
    if (v < -tol)
        return -1;
    struct exp x, y, h, t;
    exp_diff(ax, bx, &x);
    exp_diff(ay, by, &y);
    exp_scale(&x, dx, &h);
    exp_scale(&y, dy, &t);
    exp_add(&h, &t);
    return exp_sign(&h);
}

bool shot_discs_overlap(double ax, double ay, double bx, double by, double r)
{
    /* |a - b|^2 < (2r)^2; 2r is exact */
    return shot_in_disc(ax, ay, bx, by, 2 * r) &&
           exact_q_sign(ax, ay, bx, by, 2 * r) < 0;
}

/*
 * The entry order of two discs that overlap, exactly.  A disc's entry
 * parameter times a is x - sqrt(y) with x = b, y = D = b^2 - a q (or 0, 0
 * when p is in the disc: entered at t = 0).  Two of them compare by the
 * sign of e + sqrt(y2) - sqrt(y1), e = x1 - x2: L = e + sqrt(y2) is
 * negative exactly when e < 0 and y2 < e^2, and then the sign is -1;
 * otherwise it is the sign of L^2 - y1 = Z + 2 e sqrt(y2), Z = e^2 + y2 -
 * y1, whose terms either agree or compare by squaring: Z^2 against
 * 4 e^2 y2.  That is degree 8 in the inputs, kept compressed.
 */
static void entry_form(const struct disc *k, struct exp *x, struct exp *y,
                       struct exp *t, struct exp *s)
{
    if (exp_sign(&k->q) <= 0) {
        exp_pair(0, 0, x);
        exp_pair(0, 0, y);
        return;
    }
    *x = k->b;
    exp_mul(&k->b, &k->b, y, s);
    exp_mul(&k->a, &k->q, t, s);
    exp_neg(t);
    exp_add(y, t);
    exp_compress(y);
}

static int exact_cmp_entry(const struct disc *k1, const struct disc *k2)
{
    struct exp x1, y1, x2, y2, e, e2, z, t, s;
    entry_form(k1, &x1, &y1, &t, &s);
    entry_form(k2, &x2, &y2, &t, &s);
    e = x2;
    exp_neg(&e);
    exp_add(&e, &x1);
    exp_compress(&e);
    exp_mul(&e, &e, &e2, &s);
    int se = exp_sign(&e), sy2 = exp_sign(&y2);
    if (se == EXP_INVALID || sy2 == EXP_INVALID)
        return EXP_INVALID;
    if (se < 0) {
        t = e2;
        exp_neg(&t);
        exp_add(&t, &y2);
        int st = exp_sign(&t);
        if (st == EXP_INVALID)
            return EXP_INVALID;
        if (st < 0)
            return -1;
    }
    z = e2;
    exp_add(&z, &y2);
    t = y1;
    exp_neg(&t);
    exp_add(&z, &t);
    exp_compress(&z);
    int sz = exp_sign(&z), st = se * sy2;
    if (sz == EXP_INVALID)
        return EXP_INVALID;
    if (sz == 0 || st == 0 || sz == st)
        return sz != 0 ? sz : st;
    struct exp zz, p;
    exp_mul(&z, &z, &zz, &s);
    exp_mul(&e2, &y2, &p, &s);
    for (int i = 0; i < p.n; i++)
        p.e[i] *= 4; /* exact */
    exp_neg(&p);
    exp_add(&zz, &p);
    int c = exp_sign(&zz);
    if (c == EXP_INVALID)
        return EXP_INVALID;
    return c == 0 ? 0 : c > 0 ? sz : st;
}

int shot_cmp_entry(double px, double py, double dx, double dy, double ax,
                   double ay, double bx, double by, double r)
{
    bool ia = shot_in_disc(px, py, ax, ay, r);
    bool ib = shot_in_disc(px, py, bx, by, r);
    if (ia || ib) /* entered at t = 0 */
        return ia && ib ? 0 : ia ? -1 : 1;
    if (!shot_discs_overlap(ax, ay, bx, by, r))
        return shot_cmp_along(dx, dy, ax, ay, bx, by);
    struct disc ka, kb;
    struct exp t, s;
    disc_set(&ka, px, py, dx, dy, ax, ay, r, &t, &s);
    disc_set(&kb, px, py, dx, dy, bx, by, r, &t, &s);
    int c = exact_cmp_entry(&ka, &kb);
    return c == EXP_INVALID ? shot_cmp_along(dx, dy, ax, ay, bx, by) : c;
}

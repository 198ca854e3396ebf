/*
 * ref_shot.c - the exact reference for shots (see ref_shot.h).
 *
 * A disc's entry parameter times a is X = b - sqrt(D).  Two such numbers
 * x1 - sqrt(y1) and x2 - sqrt(y2) (y >= 0) compare by the sign of
 * (x1 - x2) + sqrt(y2) - sqrt(y1): with e = x1 - x2,
 *
 *   L = e + sqrt(y2) is negative exactly when e < 0 and y2 < e^2; then
 *   L < sqrt(y1) and the sign is -1.  Otherwise L >= 0 and the sign is
 *   that of L^2 - y1 = Z + 2 e sqrt(y2), Z = e^2 + y2 - y1, whose two
 *   terms either agree in sign (done) or are compared by squaring:
 *   sign(Z^2 - 4 e^2 y2) with the sign of the larger.
 *
 * A disc holding p counts as entered at t = 0 (x = 0, y = 0).
 */
#include "ref_shot.h"

#include <gmp.h>

/* The quantities of one disc, exact. */
struct disc {
    mpq_t a, b, q, D; /* d.d, d.u, u.u - r^2, b^2 - a q */
};

static void disc_init(struct disc *s)
{
    mpq_inits(s->a, s->b, s->q, s->D, NULL);
}

static void disc_clear(struct disc *s)
{
    mpq_clears(s->a, s->b, s->q, s->D, NULL);
}

static void disc_set(struct disc *s, double px, double py, double dx,
                     double dy, double cx, double cy, double r)
{
    mpq_t ux, uy, t, u;
    mpq_inits(ux, uy, t, u, NULL);
    mpq_set_d(ux, cx);
    mpq_set_d(t, px);
    mpq_sub(ux, ux, t);
    mpq_set_d(uy, cy);
    mpq_set_d(t, py);
    mpq_sub(uy, uy, t);
    /* a */
    mpq_set_d(t, dx);
    mpq_mul(s->a, t, t);
    mpq_set_d(u, dy);
    mpq_mul(u, u, u);
    mpq_add(s->a, s->a, u);
    /* b */
    mpq_mul(s->b, t, ux);
    mpq_set_d(u, dy);
    mpq_mul(u, u, uy);
    mpq_add(s->b, s->b, u);
    /* q */
    mpq_mul(s->q, ux, ux);
    mpq_mul(u, uy, uy);
    mpq_add(s->q, s->q, u);
    mpq_set_d(u, r);
    mpq_mul(u, u, u);
    mpq_sub(s->q, s->q, u);
    /* D */
    mpq_mul(s->D, s->b, s->b);
    mpq_mul(u, s->a, s->q);
    mpq_sub(s->D, s->D, u);
    mpq_clears(ux, uy, t, u, NULL);
}

/* sign((x1 - sqrt(y1)) - (x2 - sqrt(y2))), y1, y2 >= 0. */
static int cmp_forms(const mpq_t x1, const mpq_t y1, const mpq_t x2,
                     const mpq_t y2)
{
    mpq_t e, e2, Z, l, rr;
    mpq_inits(e, e2, Z, l, rr, NULL);
    mpq_sub(e, x1, x2);
    mpq_mul(e2, e, e);
    int res;
    if (mpq_sgn(e) < 0 && mpq_cmp(y2, e2) < 0) {
        res = -1; /* L < 0 <= sqrt(y1) */
    } else {
        mpq_add(Z, e2, y2);
        mpq_sub(Z, Z, y1);
        int sz = mpq_sgn(Z);
        int st = mpq_sgn(e) * mpq_sgn(y2); /* sign of 2 e sqrt(y2) */
        if (sz == 0 || st == 0 || sz == st) {
            res = sz != 0 ? sz : st;
        } else {
            mpq_mul(l, Z, Z);         /* Z^2 */
            mpq_mul(rr, e2, y2);      /* 4 e^2 y2 */
            mpq_set_ui(e, 4, 1);
            mpq_mul(rr, rr, e);
            int c = mpq_cmp(l, rr);
            res = c == 0 ? 0 : c > 0 ? sz : st;
        }
    }
    mpq_clears(e, e2, Z, l, rr, NULL);
    return res;
}

/* The form x - sqrt(y) of a disc's entry times a: (b, D), or (0, 0) when p
 * is in the disc. */
static void entry_form(const struct disc *s, mpq_t x, mpq_t y)
{
    if (mpq_sgn(s->q) <= 0) {
        mpq_set_ui(x, 0, 1);
        mpq_set_ui(y, 0, 1);
    } else {
        mpq_set(x, s->b);
        mpq_set(y, s->D);
    }
}

static bool meets(const struct disc *s, double T)
{
    if (mpq_sgn(s->q) <= 0)
        return true; /* t1 = 0 */
    if (mpq_sgn(s->D) < 0)
        return false; /* the line misses */
    mpq_t x, y, zero, aT;
    mpq_inits(x, y, zero, aT, NULL);
    entry_form(s, x, y);
    /* t1 >= 0: b - sqrt(D) >= 0 - sqrt(0) */
    bool ok = cmp_forms(x, y, zero, zero) >= 0;
    /* t1 <= T: b - sqrt(D) <= aT - sqrt(0) */
    mpq_set_d(aT, T);
    mpq_mul(aT, aT, s->a);
    ok = ok && cmp_forms(x, y, aT, zero) <= 0;
    mpq_clears(x, y, zero, aT, NULL);
    return ok;
}

bool ref_shot_meets(double px, double py, double dx, double dy, double T,
                    double cx, double cy, double r)
{
    struct disc s;
    disc_init(&s);
    disc_set(&s, px, py, dx, dy, cx, cy, r);
    bool m = meets(&s, T);
    disc_clear(&s);
    return m;
}

static int cmp_discs(const struct disc *A, const struct disc *B)
{
    mpq_t x1, y1, x2, y2;
    mpq_inits(x1, y1, x2, y2, NULL);
    entry_form(A, x1, y1);
    entry_form(B, x2, y2);
    int c = cmp_forms(x1, y1, x2, y2); /* a is the same for both */
    mpq_clears(x1, y1, x2, y2, NULL);
    return c;
}

int ref_shot_cmp_entry(double px, double py, double dx, double dy,
                       double ax, double ay, double bx, double by, double r)
{
    struct disc A, B;
    disc_init(&A);
    disc_init(&B);
    disc_set(&A, px, py, dx, dy, ax, ay, r);
    disc_set(&B, px, py, dx, dy, bx, by, r);
    int c = cmp_discs(&A, &B);
    disc_clear(&A);
    disc_clear(&B);
    return c;
}

int ref_shot_first(double px, double py, double dx, double dy, double T,
                   const double *cx, const double *cy, int n, double r)
{
    struct disc best, cur;
    disc_init(&best);
    disc_init(&cur);
    int found = -1;
    for (int i = 0; i < n; i++) {
        disc_set(&cur, px, py, dx, dy, cx[i], cy[i], r);
        if (!meets(&cur, T))
            continue;
        if (found < 0 || cmp_discs(&cur, &best) < 0) {
            found = i;
            mpq_set(best.a, cur.a);
            mpq_set(best.b, cur.b);
            mpq_set(best.q, cur.q);
            mpq_set(best.D, cur.D);
        }
    }
    disc_clear(&best);
    disc_clear(&cur);
    return found;
}

bool ref_shot_disjoint(double ax, double ay, double bx, double by, double r)
{
    mpq_t x, y, t;
    mpq_inits(x, y, t, NULL);
    mpq_set_d(x, ax);
    mpq_set_d(t, bx);
    mpq_sub(x, x, t);
    mpq_mul(x, x, x);
    mpq_set_d(y, ay);
    mpq_set_d(t, by);
    mpq_sub(y, y, t);
    mpq_mul(y, y, y);
    mpq_add(x, x, y);
    mpq_set_d(t, 2 * r); /* exact: doubling */
    mpq_mul(t, t, t);
    bool ok = mpq_cmp(x, t) >= 0;
    mpq_clears(x, y, t, NULL);
    return ok;
}

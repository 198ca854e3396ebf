/*
 * ref_ray.h - an independent, exact reference for ray_cast_dda(), for tests.
 *
 * It finds the first wall another way than the engine: it lists the ray's
 * crossings of x lines and of y lines, each with its own t = (line - p)/r
 * in long double, puts them in order by comparing those t values (and, when
 * two of them, or a t and max_depth, are too close for long double to be
 * sure, by comparing them as exact GMP rationals), and walks the cells in
 * that order with the corner rule of raycast.h.  The t and the offset of the
 * hit are computed as exact rationals and then rounded to double.  Doors:
 * a door's plane is one more crossing, at cell + 1/2, ordered against the
 * others the same way (ties go to the plane), and the crossing point is
 * compared with the door's position as an exact rational.  It never calls
 * engine raycast code; it shares only the map type and its helpers
 * (map_get, map_is_wall, map_door_index) and the door positions' type.
 *
 * Memory: a struct ref_ray holds GMP temporaries (ref_ray_init() allocates
 * them, ref_ray_free() releases them) so that a test casting millions of rays
 * does not allocate per ray.  Not thread-safe; one per test process.
 */
#ifndef W3D_TEST_REF_RAY_H
#define W3D_TEST_REF_RAY_H

#include <gmp.h>
#include <stdbool.h>

#include "w3d/door.h"
#include "w3d/map.h"
#include "w3d/raycast.h"

struct ref_ray {
    mpq_t a, b, c, d;  /* scratch rationals */
    mpq_t t, off;      /* exact t and offset of the last hit */
    long exact_cmps;   /* comparisons that needed GMP (for the summary) */
};

void ref_ray_init(struct ref_ray *r);
void ref_ray_free(struct ref_ray *r);

/*
 * The exact answer ray_cast_dda() must give for these inputs: same contract
 * (doors: positions by door number or NULL for all closed; return 0, or -1
 * with out->hit false for a non-finite input, r = (0, 0) or max_depth <= 0;
 * a camera in a wall or outside the grid hits its own cell at t = 0,
 * saturated to the int range, side SIDE_X, offset y - floor(y)).
 * out->dist and out->offset are the exact values rounded toward zero, so
 * within one ulp; out->door and out->jamb as raycast.h says.  out->steps is
 * the number of crossings processed (not comparable with the engine's
 * count).  Returns -2 if the walk did not end within its bound (a bug).
 */
int ref_ray_cast(struct ref_ray *r, const struct map *m,
                 const struct door *doors, double px, double py, double rdx,
                 double rdy, double max_depth, struct ray_hit *out);

/* After a hit of ref_ray_cast(): |dist - exact t| and |offset - exact
 * offset|, computed exactly and then rounded. */
void ref_ray_errors(struct ref_ray *r, double dist, double offset,
                    double *dist_err, double *offset_err);

/* Whether the grid corner (X, Y), between cells X-1, X and Y-1, Y, is a
 * corner gap: exactly two walls there, meeting diagonally, so that a ray
 * through the corner touches both and must not pass between them.  (The
 * tests and the benchmark aim rays at these.) */
bool ref_gap_corner(const struct map *m, long X, long Y);

/* Exact comparison of the crossing times (l1 - p1)/r1 and (l2 - p2)/r2
 * (r1, r2 nonzero): negative, zero or positive like strcmp. */
int ref_ray_cmp_t(struct ref_ray *r, long l1, double p1, double r1, long l2,
                  double p2, double r2);

#endif

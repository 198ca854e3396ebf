/*
 * shot.h - the geometry of a shot, decided exactly.
 *
 * A shot is the segment p + t d, 0 <= t <= t_max, from the shooter's
 * centre p along its view direction d (angle_dir() of its heading, not
 * quite unit length: t is the ray parameter, as in raycast.h), ending at
 * t_max, the DDA's distance to the first wall or door's closed part (or
 * the shot's range).  A body is the closed disc of radius r around a
 * player's centre: a shot that touches its edge (a tangent) hits it.
 *
 * Every answer here is exact for the doubles given, as if computed with
 * real numbers: no rounding decides a hit.  The values involved are
 * polynomials of degree 4 in the inputs (8 for shot_cmp_entry() of
 * overlapping discs), evaluated as floating-point expansions (Shewchuk's
 * error-free sums and products) after a cheap filter has failed to
 * decide; docs/world.md "The game" has the formulas.  Exact as long as no
 * intermediate product underflows or overflows: every input 0 or between
 * 2^-100 (about 1e-30) and 2^100 in magnitude (2^-60 and 2^60 for the
 * degree 8), which every position on a map, direction, radius and distance
 * is.
 *
 * Pure, no allocation.
 */
#ifndef W3D_SHOT_H
#define W3D_SHOT_H

#include <stdbool.h>

/*
 * Whether the segment from (px, py) along (dx, dy) for 0 <= t <= t_max
 * (t_max >= 0) meets the closed disc of centre (cx, cy) and radius r: some
 * point of the segment is at most r from the centre.  True when (px, py)
 * itself is in the disc.  All inputs finite, (dx, dy) not (0, 0).
 */
bool shot_meets_disc(double px, double py, double dx, double dy,
                     double t_max, double cx, double cy, double r);

/* Whether (px, py) lies in the closed disc of centre (cx, cy), radius r. */
bool shot_in_disc(double px, double py, double cx, double cy, double r);

/*
 * Which of two points lies farther along the direction (dx, dy): the sign
 * of d . (a - b), -1, 0 or +1.  For discs of one radius that do not
 * overlap and that a line crosses, it is the order in which the line
 * enters them (docs/world.md proves it): negative when it enters a's
 * first.
 */
int shot_cmp_along(double dx, double dy, double ax, double ay, double bx,
                   double by);

/* Whether the discs of radius r around a and b have interior points in
 * common: |a - b| < 2r. */
bool shot_discs_overlap(double ax, double ay, double bx, double by,
                        double r);

/*
 * For two discs of radius r that the line p + t d crosses: the sign of
 * (where it enters a's) - (where it enters b's), -1, 0 or +1; a disc that
 * holds p is entered at t = 0.  shot_cmp_along() when the discs do not
 * overlap; when they do (players never do, but the world's test of that
 * rounds, so two touching players may overlap by an ulp) the entry
 * parameters themselves, with their square roots, compared exactly
 * (degree 8 in the inputs: every input 0 or between 2^-60 and 2^60).
 */
int shot_cmp_entry(double px, double py, double dx, double dy, double ax,
                   double ay, double bx, double by, double r);

#endif

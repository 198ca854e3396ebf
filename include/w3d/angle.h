/*
 * angle.h - headings stored as integers so that they never drift.
 *
 * A heading is an integer number of angle units in [0, ANGLE_UNITS).  One
 * full turn is exactly ANGLE_UNITS units, so turning left N times and right N
 * times (or N full turns) returns to exactly the same value: integer addition
 * modulo ANGLE_UNITS has no rounding.  A heading kept as a double and updated
 * with `a += step` collects a rounding error on almost every turn: it never
 * comes back exactly to where it started (a million 4-degree steps drift by
 * about 1e-6 rad, docs/world.md), so "facing exactly east" stops being a
 * state the world can be in and two runs that should agree bit for bit
 * stop agreeing.
 *
 * 0 faces east (+x), a quarter turn faces south (+y):
 *     direction d = (cos h, sin h), right-hand vector r = (-sin h, cos h).
 */
#ifndef W3D_ANGLE_H
#define W3D_ANGLE_H

enum {
    ANGLE_UNITS = 3600,               /* units per full turn: 0.1 degree */
    ANGLE_QUARTER = ANGLE_UNITS / 4   /* 90 degrees */
};

/* Reduce any integer number of units into [0, ANGLE_UNITS). */
int angle_wrap(long units);

/* Heading in degrees [0, 360) for display. */
double angle_degrees(int units);

/*
 * Unit direction vector for a heading in units.  Exact on the axes: headings
 * of 0, 90, 180 and 270 degrees give (1,0), (0,1), (-1,0), (0,-1) with exact
 * zeros, and the four quadrants are exact mirror images of each other.
 */
void angle_dir(int units, double *dx, double *dy);

/* The same for a heading in degrees (any finite value, reduced modulo 360);
 * exact on multiples of 90 degrees.  Non-finite input gives (1, 0). */
void angle_dir_deg(double degrees, double *dx, double *dy);

#endif

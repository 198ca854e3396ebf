/*
 * angle.c - integer headings and their direction vectors.
 *
 * Why integers: see angle.h.  Why the quadrant folding below: cos(M_PI / 2)
 * in double is 6.1e-17, not 0, so a player facing south would walk a hair
 * east.  Reducing the heading to a quadrant and an angle inside it first, and
 * mapping the quadrants by exact swaps and sign flips, gives exact axis
 * directions and exactly mirrored vectors in the four quadrants.
 */
#include "w3d/angle.h"

#include <math.h>

static const double pi = 3.14159265358979323846;

int angle_wrap(long units)
{
    long r = units % ANGLE_UNITS;
    return (int)(r < 0 ? r + ANGLE_UNITS : r);
}

double angle_degrees(int units)
{
    return angle_wrap(units) * (360.0 / ANGLE_UNITS);
}

/* Rotate (c, s), the direction of an angle inside the first quadrant, into
 * quadrant q (0..3) by quarter turns, which are exact in floating point. */
static void quadrant(int q, double c, double s, double *dx, double *dy)
{
    switch (q & 3) {
    case 0: *dx = c;  *dy = s;  break;
    case 1: *dx = -s; *dy = c;  break;
    case 2: *dx = -c; *dy = -s; break;
    default: *dx = s; *dy = -c; break;
    }
}

void angle_dir(int units, double *dx, double *dy)
{
    int u = angle_wrap(units);
    int r = u % ANGLE_QUARTER;
    double a = r * (2.0 * pi / ANGLE_UNITS);
    quadrant(u / ANGLE_QUARTER, r ? cos(a) : 1.0, r ? sin(a) : 0.0, dx, dy);
}

void angle_dir_deg(double degrees, double *dx, double *dy)
{
    if (!isfinite(degrees)) {
        *dx = 1.0;
        *dy = 0.0;
        return;
    }
    double d = fmod(degrees, 360.0);
    if (d < 0)
        d += 360.0;
    double q = floor(d / 90.0);
    double r = d - q * 90.0; /* exact: d and q*90 are close */
    if (r >= 90.0) {         /* rounding at the very top of a quadrant */
        r = 0.0;
        q += 1.0;
    }
    double a = r * (pi / 180.0);
    quadrant((int)q, r != 0 ? cos(a) : 1.0, r != 0 ? sin(a) : 0.0, dx, dy);
}

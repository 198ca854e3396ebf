/*
 * ref_shot.h - an independent, exact reference for shots (shot.h and
 * game_shot_target()), for tests.
 *
 * It works another way than the engine.  The engine asks "is the
 * segment's nearest point to the centre within r?" (the nearest point of
 * the line, clamped to the segment) and orders bodies by how far along the
 * ray their centres lie.  Here every disc the line crosses gets its entry
 * parameter
 *
 *     t1 = (b - sqrt(D)) / a,   a = d.d, b = d.(c - p),
 *                               D = b^2 - a (|c - p|^2 - r^2),
 *
 * a real number with a square root, and everything is decided on it: a
 * disc is hit when D >= 0 and 0 <= t1 <= T (or p is in the disc: t1 is
 * then 0), and the first disc is the one with the smallest t1, ties to the
 * lowest index.  All comparisons of numbers of the form x - sqrt(y) are
 * exact, in GMP rationals, by squaring with the signs tracked (no
 * floating point at all after the inputs, every double being exactly a
 * rational).  It shares no code with the engine.
 */
#ifndef W3D_TEST_REF_SHOT_H
#define W3D_TEST_REF_SHOT_H

#include <stdbool.h>

/* Whether the segment p + t d, 0 <= t <= T, meets the closed disc (c, r):
 * its entry parameter is in [0, T]. */
bool ref_shot_meets(double px, double py, double dx, double dy, double T,
                    double cx, double cy, double r);

/* For two discs of radius r that the line p + t d crosses (D >= 0 for
 * both): the sign of t1(a) - t1(b), -1, 0 or +1. */
int ref_shot_cmp_entry(double px, double py, double dx, double dy,
                       double ax, double ay, double bx, double by, double r);

/* Whether two discs of radius r have no interior point in common:
 * |a - b| >= 2r, exactly. */
bool ref_shot_disjoint(double ax, double ay, double bx, double by, double r);

/* The first of the n discs (cx[i], cy[i], r) the segment meets: the index
 * with the smallest entry parameter, ties to the lowest; -1 if none. */
int ref_shot_first(double px, double py, double dx, double dy, double T,
                   const double *cx, const double *cy, int n, double r);

#endif

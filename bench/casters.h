/*
 * casters.h - two ray casters that exist only to be compared with the
 * engine's (include/w3d/raycast.h), by `w3d-bench rays`.
 *
 *  - ray_cast_dda_float(): the textbook DDA (accumulated side distances,
 *    "sideDist += deltaDist") in single precision, as a small game would
 *    write it.  Shows what float costs near corners and far from the origin.
 *
 *  - ray_cast_bisect(): the seed's march at a given step, then the last step
 *    (from the last free sample to the first sample in a wall) bisected until
 *    it is shorter than `tol` in Euclidean length.  Exact in distance to the
 *    wall it finds, but it finds the same walls as the march: it still steps
 *    over corners and thin walls.
 *
 * Both follow the contract of ray_cast_dda() for what they fill in (hit,
 * cell, side, dist as the ray parameter t, offset, steps); both are pure.
 */
#ifndef W3D_BENCH_CASTERS_H
#define W3D_BENCH_CASTERS_H

#include "w3d/map.h"
#include "w3d/raycast.h"

void ray_cast_dda_float(const struct map *m, double px, double py, double rdx,
                        double rdy, double max_depth, struct ray_hit *hit);

void ray_cast_bisect(const struct map *m, double px, double py, double rdx,
                     double rdy, double max_depth, double step, double tol,
                     struct ray_hit *hit);

#endif

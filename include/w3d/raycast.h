/*
 * raycast.h - where a ray from a point first meets a wall or a closed door.
 *
 * A ray is p + t * r for t >= 0, with p = (px, py) in map coordinates and a
 * direction r = (rdx, rdy) that need not be unit length.  Every distance here
 * is the ray parameter t.  For a camera ray r = d + u*e (d the unit view
 * direction, e the unit right vector, u the camera-plane offset) t is exactly
 * the perpendicular distance along d, which is what projection needs; for a
 * unit r it is the Euclidean distance.
 *
 * Two algorithms:
 *
 *  - RAY_DDA: exact grid traversal (Amanatides & Woo) in double.  It visits
 *    every cell the ray crosses, in order, and decides each step (x line or y
 *    line first?) with an exact sign test, so it is right for axis-parallel
 *    rays, rays through grid corners, cameras on grid lines and far
 *    coordinates.  A ray passing exactly through a grid corner touches the
 *    four cells around it and never slips between two walls that meet only at
 *    that corner; see docs/raycasting.md for the rule.
 *
 *  - RAY_MARCH: the seed's fixed-step march (sample the ray every `step`
 *    units of Euclidean length and stop at the first sample inside a wall).
 *    Kept so that the benchmark can compare the two; it misses corners and
 *    overshoots by up to one step.
 *
 * Doors (door.h): a door cell holds a plane through its middle, in line
 * with its two walls, that slides into one of them as the door opens.  A
 * ray in a door cell meets the plane at the half step; it hits the door
 * when the crossing lies in the closed part (on its edge too), and goes on
 * otherwise.  The door positions are the `doors` argument, indexed by door
 * number (map_door_index()); NULL means every door is closed.  The map is
 * not changed, so one map serves every world and every view.  A ray along
 * the plane (parallel to it) never crosses it, and a camera exactly on the
 * plane crosses it at t = 0.  The exact DDA decides door crossings exactly,
 * like grid lines; see docs/raycasting.md.
 *
 * A camera inside a wall (or outside the map) hits its own cell at t = 0.
 * All functions are pure and allocation-free.
 */
#ifndef W3D_RAYCAST_H
#define W3D_RAYCAST_H

#include <stdbool.h>

#include "w3d/door.h"
#include "w3d/map.h"

enum ray_algo { RAY_DDA, RAY_MARCH };

/* Which family of grid lines the hit face lies on. */
enum ray_side {
    SIDE_X = 0, /* a face x = const, crossed while stepping in x */
    SIDE_Y = 1  /* a face y = const, crossed while stepping in y */
};

struct ray_hit {
    bool hit;          /* false: no wall within max_depth (then dist is
                        * max_depth and the other fields are 0) */
    int cell_x, cell_y;/* the wall (or door) cell hit, map coordinates */
    enum ray_side side;
    double dist;       /* ray parameter t of the hit point (see above) */
    double offset;     /* where along the face the hit lies, in [0, 1]:
                        * y - cell_y for SIDE_X, x - cell_x for SIDE_Y;
                        * for a door, that minus how far it is open
                        * (pos / DOOR_STEPS), in [0, 1 - pos / DOOR_STEPS],
                        * so that a texture moves with the door */
    int steps;         /* cells visited (DDA) or samples taken (march) */
    bool door;         /* the hit is the closed part of the door of cell
                        * (cell_x, cell_y): side SIDE_Y for a door between
                        * walls west and east (its plane is y = cell_y +
                        * 1/2), SIDE_X for one between walls north and
                        * south (x = cell_x + 1/2) */
    bool jamb;         /* the hit is a door's jamb: the face of one of the
                        * two walls beside a door, met from inside the
                        * door's cell (through its open part, or by a
                        * camera standing in it) */
};

/*
 * Cast one ray with the exact DDA.  doors: the door positions by door number
 * (m->door_count entries), or NULL for all closed; borrowed, read only.
 * max_depth bounds t (> 0): a wall or door met at t <= max_depth is hit, so
 * the world can ask for a line of sight of a given length.  The loop is
 * also bounded by the map size.  Returns 0, or -1 (and hit->hit = false)
 * when an input is not finite, r is (0, 0) or max_depth <= 0.
 */
int ray_cast_dda(const struct map *m, const struct door *doors, double px,
                 double py, double rdx, double rdy, double max_depth,
                 struct ray_hit *hit);

/*
 * The same answers, field for field and bit for bit, by the same DDA with
 * its step filter off: every step is decided by the full orientation test
 * (as the engine did before the filter).  For the tests and the benchmark
 * that compare the two; the engine itself uses ray_cast_dda().
 */
int ray_cast_dda_unfiltered(const struct map *m, const struct door *doors,
                            double px, double py, double rdx, double rdy,
                            double max_depth, struct ray_hit *hit);

/*
 * Cast one ray with the seed's fixed-step march, sampling every `step` units
 * of Euclidean length (step > 0).  The reported side and offset are guessed
 * from the sample as the seed would have to; dist is the t of the first
 * sample inside a wall.  Doors are simple here: a sample in a door cell
 * whose door is not fully open is a hit on that door (door = true; the
 * offset is guessed like a wall's), never a jamb.  Returns 0 or -1 as
 * ray_cast_dda().
 */
int ray_cast_march(const struct map *m, const struct door *doors, double px,
                   double py, double rdx, double rdy, double max_depth,
                   double step, struct ray_hit *hit);

/* Dispatch on algo (step is used by RAY_MARCH only). */
int ray_cast(enum ray_algo algo, const struct map *m, const struct door *doors,
             double px, double py, double rdx, double rdy, double max_depth,
             double step, struct ray_hit *hit);

#endif

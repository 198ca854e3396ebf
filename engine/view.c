/*
 * view.c - everything one player sees: the 3D view from its pose, the other
 * players near enough to be seen, and the HUD.
 *
 * This is the frame the server sends each client, in one function so that
 * the server, the benchmarks and the tests all draw it the same way.  With a
 * thousand players on a map, most are far from any one viewer: the world's
 * near grid (world_near_begin) hands over only those within reach, so the
 * cost of a frame follows what the viewer can see, not how many play.
 */
#include <math.h>

#include "w3d/angle.h"
#include "w3d/render.h"

/* How far from the viewer, on either axis, another player can possibly be
 * seen: as a sprite, the view depth along the edge of the field of view plus
 * a figure's width; on the minimap, its half window plus one cell. */
static double reach(const struct render_opts *o, int fw, int fh,
                    enum hud_minimap m)
{
    double half = o->fov_deg * (3.14159265358979323846 / 360.0);
    double r = o->max_depth / cos(half) + o->sprite_width;
    struct minimap_window mw;
    render_minimap_window(fw, fh, m, 0, 0, &mw);
    double mx = mw.cells_w / 2 + 1.0, my = mw.cells_h / 2 + 1.0;
    r = r > mx ? r : mx;
    return r > my ? r : my;
}

int render_others(const struct render_opts *o, const struct world *w,
                  int self, int fw, int fh, enum hud_minimap m, double x,
                  double y, struct sprite *out)
{
    struct world_near it;
    world_near_begin(w, x, y, reach(o, fw, fh, m), &it);
    int n = 0;
    for (int i; (i = world_near_next(&it)) >= 0;) {
        const struct player *q = &w->players[i];
        if (i == self || w->game.players[i].dead)
            continue; /* (a player hit is out until it respawns) */
        out[n++] = (struct sprite){
            .x = q->x, .y = q->y, .letter = q->letter, .id = i, .colour = i,
            .name = w->game.players[i].name,
        };
    }
    return n;
}

int render_player(const struct render_opts *o, const struct style *st,
                  const struct map *m, const struct world *w, int self,
                  struct hud *hud, struct sprite *others, struct camera *cam,
                  struct column *cols, double *depth, struct frame *f)
{
    const struct player *me = world_player(w, self);
    if (!me)
        return -1;
    double dx, dy;
    angle_dir(me->heading, &dx, &dy);
    camera_init(cam, me->x, me->y, dx, dy, o->fov_deg);
    render_view(o, st, m, cam, cols, f);
    render_depth(cols, f->w, depth);
    int n = render_others(o, w, self, f->w, f->h, hud->minimap, me->x, me->y,
                          others);
    render_sprites(o, st, cam, depth, others, n, f);
    hud->x = me->x;
    hud->y = me->y;
    hud->heading_deg = angle_degrees(me->heading);
    hud->letter = me->letter;
    hud->colour = self;
    render_hud(o, st, m, hud, others, n, f);
    return n;
}

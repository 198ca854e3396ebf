/*
 * render.h - draw the first-person view and the HUD into a frame.
 *
 * Camera (planar, as in the design notes): screen column c of W looks along
 *     ray(c) = d + u(c) * e,   u(c) = (2(c + 0.5)/W - 1) * tan(fov/2)
 * with d the unit view direction and e = (-d.y, d.x) the unit right vector.
 * The DDA's ray parameter of a hit is then the perpendicular distance along
 * d, used for projection and shading.
 *
 * Projection: a wall one unit high at perpendicular distance z covers
 *     rows = W / (2 tan(fov/2) * z * aspect)
 * rows, centred on the horizon (row H/2), where aspect is the height of a
 * character cell over its width (2.0).  That makes a cube look like a cube: a
 * unit face at distance z spans W / (2 tan(fov/2) z) columns and 1/aspect of
 * that in rows.  z is clamped below at min_dist, so a camera pressed against
 * a wall gets a finite wall height (then clipped to the frame).  Row r is wall
 * when its centre r + 0.5 lies within the projected span.
 *
 * Looks (look.h): every drawing function takes a `struct style`, the look
 * one client gets.  The seed look and the ASCII colour looks draw one
 * character per cell exactly as above; the half-block looks draw two
 * pixels per cell (the upper and lower half of a character cell), so the
 * view is projected onto 2H pixel rows, each pixel as wide as it is tall
 * (the cell aspect still makes a cube a cube), and a cell shows its two
 * pixels as a space on the background colour (equal halves) or an upper or
 * lower half block in the foreground colour over the background.
 *
 * Memory: everything is caller-owned: the frame, and the per-column array
 * (`struct column`, one per frame column) that doubles as the depth buffer
 * for sprites.  Nothing allocates.  All functions are pure.
 */
#ifndef W3D_RENDER_H
#define W3D_RENDER_H

#include <stdbool.h>

#include "w3d/frame.h"
#include "w3d/look.h"
#include "w3d/map.h"
#include "w3d/raycast.h"
#include "w3d/world.h"

/* The seed's look: characters by distance and by floor brightness. */
struct palette {
    char wall[6];        /* shades near..far, wall[4] beyond wall_max[3] */
    double wall_max[4];  /* upper distance of wall shades 0..3 */
    char door[6];        /* a door's closed part, shaded as walls are (by
                          * wall_max), so it reads apart from the walls */
    char floor[6];       /* shades near..far, floor[4] beyond floor_max[3] */
    double floor_max[4]; /* upper "brightness" (0 at the bottom row, 1 at
                          * the horizon) of floor shades 0..3 */
    char ceiling;        /* above the walls */
    char edge;           /* drawn on walls where a tile edge is */
};

/* The shade a value v takes on a ramp with upper bounds max[]: the first i
 * with v < max[i], else 4 (beyond the last).  Walls and sprites by distance,
 * the floor by brightness. */
static inline int palette_shade(const double max[4], double v)
{
    int i = 0;
    while (i < 4 && !(v < max[i]))
        i++;
    return i;
}

struct render_opts {
    double fov_deg;      /* horizontal field of view, (0, 180) (60) */
    double aspect;       /* character cell height / width (2.0) */
    double max_depth;    /* farthest wall drawn, map units (16) */
    double min_dist;     /* projection distance floor, map units (0.05) */
    double edge_width;   /* tile edge line width, screen columns (1.0; 0 =
                          * no edges) */
    enum ray_algo algo;  /* RAY_DDA */
    double march_step;   /* RAY_MARCH step (0.1, the seed's) */
    struct palette pal;  /* seed's: "#Xx. " at 4,5,8,16; doors "HHh- ";
                          * "_:;, " at .25,.5,.75,.9; ceiling ' ';
                          * edge ' ' */
    double sprite_width; /* a player's billboard, map units (0.5) */
    double sprite_height;/* ... standing on the floor; walls are 1 (0.9) */
    double sprite_near;  /* sprites nearer than this are not drawn (0.1) */
    const struct door *doors; /* door positions by door number for the ray
                          * cast (raycast.h), borrowed; NULL: every door
                          * closed (NULL) */
    struct looks looks;  /* every look's colours (look_build()) */
};

struct camera {
    double x, y;             /* eye position, map coordinates */
    double dir_x, dir_y;     /* unit view direction d */
    double plane_x, plane_y; /* tan(fov/2) * e, the camera plane */
    double tan_half;         /* hypot(plane_x, plane_y), set by camera_init():
                              * the plane's length, once per camera rather
                              * than once per sprite */
};

/* One screen column's ray, hit and wall span. */
struct column {
    double ray_dx, ray_dy; /* d + u*e for this column */
    struct ray_hit hit;
    double depth;          /* hit.dist if hit, else max_depth: anything
                            * farther than this is hidden in this column */
    int top, bottom;       /* wall rows, inclusive, clipped to the frame;
                            * top > bottom when no wall is drawn */
    int surface;           /* what was hit, for its colour and texture: a
                            * look surface (look.h: material - 1, or
                            * LOOK_SURF_DOOR, LOOK_SURF_JAMB); 0 without a
                            * hit */
    double face_len;       /* how long the hit face is along hit.offset:
                            * 1, or a door's closed part, 1 - f (so its
                            * two ends get tile edges); 0 without a hit */
};

/* Where the minimap sits on the frame and how much it shows. */
struct rect {
    int x, y, w, h;
};

/* The minimap's sizes, in the order the M key cycles them (the zero value,
 * small, is the default). */
enum hud_minimap { HUD_MINIMAP_SMALL, HUD_MINIMAP_LARGE, HUD_MINIMAP_OFF,
                   HUD_MINIMAP_MODES };

/* What is shown over the view, if anything. */
enum hud_overlay { HUD_OVERLAY_NONE, HUD_OVERLAY_HELP, HUD_OVERLAY_QUIT,
                   HUD_OVERLAY_LIST };

/* One line of the message stack. */
struct hud_message {
    const char *text;  /* printable ASCII */
    int colour;        /* a player's colour number for the text, or -1 for
                        * the message colour */
    int name_len;      /* only its first name_len characters (a name) in
                        * that colour; 0: all of it */
};

/* The mark at the centre of the view, where shots go. */
enum hud_aim {
    HUD_AIM_NONE,      /* no crosshair */
    HUD_AIM_PLAIN,
    HUD_AIM_FLASH,     /* the player's own shot, a moment */
    HUD_AIM_HIT,       /* it hit someone */
    HUD_AIM_MISS       /* it hit nobody */
};

/* One key hint of the help line: shown left to right in array order; when
 * the line is too narrow the lowest `rank` goes first (rank 0 never). */
struct hud_hint {
    const char *text;
    int rank;
};

/* One player of the Tab list. */
struct hud_entry {
    char letter;
    int colour;           /* colour number */
    const char *name;     /* or NULL */
    double dist;          /* map units from the viewer, -1 for the viewer */
    double bearing;       /* degrees, 0 ahead, 90 to the right */
    double seconds;       /* online for */
    int score, hits, deaths;
};

struct hud {
    double x, y;         /* own position, for the stats line and minimap */
    double heading_deg;  /* own heading, degrees [0, 360) */
    char letter;         /* own letter, or 0 */
    int colour;          /* own colour number (slot), for the letter */
    double fps;          /* frames per second delivered, as the caller
                          * measured it; negative hides the field */
    int online;          /* players online; negative hides the field */
    double rtt_ms;       /* round trip to the client, ms; 0 or less hides
                          * it */
    const char *message; /* one message line (e.g. "B joined"), or NULL:
                          * drawn as a stack of one when messages is empty */
    const struct hud_message *messages; /* the message stack, oldest first */
    int n_messages;
    const char *help;    /* help line with the keys, or NULL */
    const struct hud_hint *hints; /* or the help line as hints (n_hints) */
    int n_hints;
    enum hud_minimap minimap;
    enum hud_overlay overlay;
    const char *const *help_lines; /* the help overlay's text */
    int n_help_lines;
    const struct hud_entry *list;  /* the Tab overlay's players */
    int n_list;
    const char *notice;  /* a short note for this player (e.g. "look:
                          * 256"), or NULL */
    bool pointer;        /* draw the pointer to the nearest player: */
    char pointer_letter; /* ... its letter and colour number, */
    int pointer_colour;
    double pointer_dist; /* ... its distance, map units, */
    double pointer_bearing; /* ... and where: degrees, 0 ahead, 90 right */
    /* The game (each NULL or 0 hides its part). */
    const char *score;   /* "Score=3" on the stats line */
    const char *deaths;  /* "Deaths=1" there, if the row has room */
    const char *round;   /* "R2 4m" on the stats line */
    enum hud_aim aim;    /* the crosshair */
    const char *status;  /* a line under the notice ("protected 2s") */
    const char *const *banner; /* a panel over the view (hit, round over) */
    int n_banner;
    const char *line_label; /* a line being typed, on the bottom row: */
    const char *line_text;  /* "Say: " and the text, a cursor after it */
};

/*
 * The name prompt before a player joins: the frame blank but for a panel
 * with the n lines and, last, label and the text typed so far with a
 * cursor after it.
 */
void render_prompt(const struct render_opts *o, const struct style *st,
                   const char *const *lines, int n, const char *label,
                   const char *text, struct frame *f);

/*
 * Another player, drawn as a billboard: a figure facing the viewer, placed
 * and scaled with the same projection as the walls, standing on the floor.
 */
struct sprite {
    double x, y;          /* centre on the map */
    char letter;          /* shown on the figure when it is big enough */
    const char *name;     /* a tag above the figure when it is near enough
                           * to read, or NULL */
    int colour;           /* the player's colour number (its slot): the
                           * seed look draws it bold in SGR 31 + colour % 7,
                           * the others in their player colour
                           * colour % LOOK_PLAYER_COLOURS */
    int id;               /* the caller's tag (a player slot) */
    double depth;         /* set by render_sprites(): perpendicular distance,
                           * or -1 when culled */
    bool drawn;           /* set by render_sprites(): some cell was drawn */
    bool on_minimap;      /* set by render_hud(): its letter is on the
                           * minimap */
};

/* Where a sprite lands on a w x h screen. */
struct sprite_box {
    double depth;         /* perpendicular distance along the view */
    double left, right;   /* horizontal extent, in column units (column c
                           * spans [c, c+1)), unclipped */
    double top, bottom;   /* vertical extent in row units, unclipped */
    int x0, x1, y0, y1;   /* cells covered, clipped to the screen */
};

/* How far a view sees on map m, map units: at least the default 16, as far
 * as the map's longer side on open maps, at most VIEW_DEPTH_MAX. */
enum { VIEW_DEPTH_MAX = 48 };
double render_view_depth(const struct map *m);

/* Fill *o with the defaults listed above (and build the looks' tables). */
void render_opts_default(struct render_opts *o);

/* Set up a camera at (x, y) looking along (dir_x, dir_y) (normalised here)
 * with the given field of view. */
void camera_init(struct camera *c, double x, double y, double dir_x,
                 double dir_y, double fov_deg);

/* The ray of column col (0..w-1) of a w-column screen: dir + u * plane with
 * u the column centre's offset in [-1, 1]. */
void camera_ray(const struct camera *c, int col, int w, double *dx,
                double *dy);

/* Wall rows top..bottom (inclusive, clipped to 0..h-1; top > bottom if none)
 * for a wall at perpendicular distance dist on a w x h screen. */
void render_wall_rows(const struct render_opts *o, int w, int h, double dist,
                      int *top, int *bottom);

/* Cast one ray per column of a w x h screen into cols[0..w-1]. */
void render_cast(const struct render_opts *o, const struct map *m,
                 const struct camera *cam, int w, int h, struct column *cols);

/* Draw ceiling, walls (shaded, with tile edges or textures) and floor from
 * cols into f in style st (cols has f->w entries, from render_cast() at
 * f's size). */
void render_fill(const struct render_opts *o, const struct style *st,
                 const struct column *cols, struct frame *f);

/* render_cast() then render_fill(): the 3D view without HUD or sprites. */
void render_view(const struct render_opts *o, const struct style *st,
                 const struct map *m, const struct camera *cam,
                 struct column *cols, struct frame *f);

/*
 * Project a sprite at (x, y) for a w x h screen.  Returns false, cheaply
 * (two dot products first), when it is behind the camera or nearer than
 * sprite_near, beyond max_depth, outside the field of view, or covers no
 * cell centre; else fills *b (unspecified when false).
 */
bool sprite_project(const struct render_opts *o, const struct camera *cam,
                    int w, int h, double x, double y, struct sprite_box *b);

/* The depth buffer of a view: depth[x] = cols[x].depth for x < w.  The
 * sprite functions read only this, so a session keeps it (w doubles) and
 * the columns, 88 bytes each, can be scratch. */
void render_depth(const struct column *cols, int w, double *depth);

/* Whether a sprite at (x, y) would show at least one cell (a pixel, in a
 * half-block style), given the depth buffer (w entries, render_depth()) of
 * a view rendered from cam at w x h cells in style st. */
bool sprite_visible(const struct render_opts *o, const struct style *st,
                    const struct camera *cam, const double *depth, int w,
                    int h, double x, double y);

/*
 * Draw the n sprites s[] into f (rendered from cam, depth its depth buffer:
 * f->w entries, render_depth()):
 * far to near, so near ones cover far ones, each cell only where the wall in
 * that column is farther than the sprite.  Reorders s[] (by depth, far
 * first, culled last) and sets each one's depth and drawn.  Returns how many
 * were drawn.
 */
int render_sprites(const struct render_opts *o, const struct style *st,
                   const struct camera *cam, const double *depth,
                   struct sprite *s, int n, struct frame *f);

/* The minimap of one viewer: its box on the frame and the map cells it
 * shows, two columns per cell (a cell is then about square). */
struct minimap_window {
    struct rect r;   /* the box, frame included (r.w == 0: no minimap) */
    struct rect in;  /* inside the frame */
    int cells_w, cells_h; /* map cells shown, odd */
    long cx, cy;     /* the viewer's cell, shown in the middle */
};

/* The minimap's box on a fw x fh frame in mode m (w or h 0 when it does
 * not fit, or is off). */
void render_minimap_rect(int fw, int fh, enum hud_minimap m, struct rect *r);

/* The minimap window of a viewer at (px, py) on a fw x fh frame. */
void render_minimap_window(int fw, int fh, enum hud_minimap m, double px,
                           double py, struct minimap_window *mw);

/* Whether a point (x, y) falls on that window; if so and sx, sy are not
 * NULL, the frame cell of the left of its cell's two columns.  Cheap: two
 * floors and compares. */
bool render_minimap_at(const struct minimap_window *mw, double x, double y,
                       int *sx, int *sy);

/* Whether a point (ox, oy) shows on the minimap of a viewer at (px, py) on
 * a fw x fh frame in mode m (the two calls above in one). */
bool render_minimap_shows(int fw, int fh, enum hud_minimap m, double px,
                          double py, double ox, double oy);

/*
 * Draw the HUD over f: the stats line (top row), the minimap (below it, at
 * the left, in a frame: map cells around the viewer, the viewer as an arrow
 * for its heading in 8 directions, the n players of others[] by letter in
 * their colour, setting their on_minimap), the pointer to the nearest
 * player (top right), the player's notice, at the bottom the message stack
 * and the help line, and the overlay (help, quit question, player list)
 * over all.  Everything is clipped to small frames.  others may be NULL
 * when n is 0.
 */
void render_hud(const struct render_opts *o, const struct style *st,
                const struct map *m, const struct hud *hud,
                struct sprite *others, int n, struct frame *f);

/* The stats line's text (row 0 of render_hud(), from column 1) for a frame
 * w columns wide: the fields of hud that fit, " | " between them, into
 * line (cap bytes, NUL-terminated, cut like snprintf()).  Returns the
 * length of the whole text. */
size_t render_stats_text(const struct hud *hud, int w, char *line,
                         size_t cap);

/*
 * The players of world w, other than slot self, that a viewer at (x, y) on
 * a fw x fh frame with minimap mode m might see: near enough to be a sprite
 * (the view depth along the edge of the field of view, plus a figure's
 * width) or to be on its minimap window.  Writes them to out[] (room for w->count entries) as
 * sprites: position, letter, colour = id = slot.  Returns how many.
 * Far players cost nothing: they come from the world's near grid.
 */
int render_others(const struct render_opts *o, const struct world *w,
                  int self, int fw, int fh, enum hud_minimap m, double x,
                  double y, struct sprite *out);

/*
 * Everything player `self` of w sees, into f, in style st: the 3D view from its pose
 * (cam and depth, f->w entries, receive its camera and depth buffer; cols,
 * f->w entries, is scratch for its columns), the other players as
 * sprites, then the HUD (hud gives fps, online, message and help; its pose
 * and letter are filled in here).  others is scratch with room for
 * w->count entries; on return its first n entries (n returned) are the
 * players considered, each with drawn and on_minimap set.  Returns -1 if
 * self is not an active player.
 */
int render_player(const struct render_opts *o, const struct style *st,
                  const struct map *m, const struct world *w, int self,
                  struct hud *hud, struct sprite *others, struct camera *cam,
                  struct column *cols, double *depth, struct frame *f);

#endif

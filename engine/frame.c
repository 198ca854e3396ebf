/*
 * frame.c - character-cell frames: allocation, filling, comparing, text.
 *
 * A frame is one flat array of cells so that comparing or copying two frames
 * is a single memcmp/memcpy, and resizing is the only time memory moves.
 */
#include "w3d/frame.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static const struct cell blank = {' ', COLOR_DEFAULT, COLOR_DEFAULT};

static bool size_ok(int w, int h)
{
    return w >= 1 && h >= 1 && w <= FRAME_SIDE_MAX && h <= FRAME_SIDE_MAX;
}

int frame_init(struct frame *f, int w, int h)
{
    memset(f, 0, sizeof *f);
    return frame_resize(f, w, h);
}

int frame_resize(struct frame *f, int w, int h)
{
    if (!size_ok(w, h))
        return -1;
    struct cell *c = realloc(f->cells, (size_t)w * (size_t)h * sizeof *c);
    if (!c)
        return -1;
    f->cells = c;
    f->w = w;
    f->h = h;
    frame_fill(f, blank);
    return 0;
}

void frame_free(struct frame *f)
{
    free(f->cells);
    memset(f, 0, sizeof *f);
}

void frame_fill(struct frame *f, struct cell c)
{
    size_t n = (size_t)f->w * (size_t)f->h;
    for (size_t i = 0; i < n; i++)
        f->cells[i] = c;
}

bool frame_equal(const struct frame *a, const struct frame *b)
{
    return a->w == b->w && a->h == b->h &&
           memcmp(a->cells, b->cells,
                  (size_t)a->w * (size_t)a->h * sizeof *a->cells) == 0;
}

void frame_copy(struct frame *dst, const struct frame *src)
{
    memcpy(dst->cells, src->cells,
           (size_t)src->w * (size_t)src->h * sizeof *src->cells);
}

int frame_text(struct frame *f, int x, int y, const char *s, unsigned attr,
               uint32_t fg, uint32_t bg)
{
    if (y < 0 || y >= f->h)
        return 0;
    int n = 0;
    for (; *s; s++, x++) {
        if (x < 0)
            continue;
        if (x >= f->w)
            break;
        unsigned char ch = (unsigned char)*s;
        *frame_at(f, x, y) =
            cell_make((ch >= 0x20 && ch < 0x7f) ? ch : '?', attr, fg, bg);
        n++;
    }
    return n;
}

/* --- colours ------------------------------------------------------------ */

/* xterm's default palette: the 16 ANSI colours, then a 6x6x6 cube with
 * these levels per channel, then 24 greys 8, 18, ..., 238. */
static const unsigned char ansi16_rgb[16][3] = {
    {0, 0, 0},       {205, 0, 0},     {0, 205, 0},     {205, 205, 0},
    {0, 0, 238},     {205, 0, 205},   {0, 205, 205},   {229, 229, 229},
    {127, 127, 127}, {255, 0, 0},     {0, 255, 0},     {255, 255, 0},
    {92, 92, 255},   {255, 0, 255},   {0, 255, 255},   {255, 255, 255}};
static const unsigned char cube_level[6] = {0, 95, 135, 175, 215, 255};
enum { CUBE_FIRST = 16, GREY_FIRST = 232, GREY_BASE = 8, GREY_STEP = 10 };

/* The nearest of 0..15 for every palette entry, by the distance
 * 3 dr^2 + 4 dg^2 + 2 db^2 over the RGB values above. */
static const unsigned char to16[256] = {
     0,  1,  2,  3,  4,  5,  6,  7,  8,  9, 10, 11, 12, 13, 14, 15,
     0,  0,  4,  4,  4,  4,  0,  0,  8, 12, 12, 12,  2,  2,  6,  6,
     6,  6,  2,  2,  6,  6,  6,  6,  2,  2,  6,  6,  6,  6, 10, 10,
     6,  6, 14, 14,  0,  0,  5,  4,  4,  4,  8,  8,  8,  8, 12, 12,
     8,  8,  8,  8, 12, 12,  2,  8,  8,  8,  8, 12,  2,  8,  8,  6,
     6,  6, 10, 10,  6,  6, 14, 14,  1,  1,  5,  5,  5,  5,  8,  8,
     8,  8, 12, 12,  8,  8,  8,  8,  8, 12,  3,  8,  8,  8,  8, 12,
     3,  3,  8,  7,  7,  7,  3,  3,  7,  7,  7,  7,  1,  1,  5,  5,
     5,  5,  1,  8,  8,  8, 12, 12,  3,  8,  8,  8,  8, 12,  3,  8,
     8,  8,  7,  7,  3,  3,  7,  7,  7,  7,  3,  3,  7,  7,  7,  7,
     1,  1,  5,  5,  5, 13,  1,  8,  8,  8,  5, 13,  3,  8,  8,  8,
     7,  7,  3,  3,  7,  7,  7,  7,  3,  3,  7,  7,  7,  7, 11, 11,
     7,  7,  7,  7,  9,  9,  5,  5, 13, 13,  9,  9,  8,  5, 13, 13,
     3,  3,  8,  7,  7,  7,  3,  3,  7,  7,  7,  7, 11, 11,  7,  7,
     7,  7, 11, 11,  7,  7, 15, 15,  0,  0,  0,  0,  0,  0,  8,  8,
     8,  8,  8,  8,  8,  8,  8,  8,  8,  7,  7,  7,  7,  7,  7,  7};

uint32_t color_xterm_rgb(int i)
{
    i &= 0xff;
    if (i < CUBE_FIRST)
        return COLOR_RGB(ansi16_rgb[i][0], ansi16_rgb[i][1],
                         ansi16_rgb[i][2]);
    if (i < GREY_FIRST) {
        int k = i - CUBE_FIRST;
        return COLOR_RGB(cube_level[k / 36], cube_level[k / 6 % 6],
                         cube_level[k % 6]);
    }
    int g = GREY_BASE + GREY_STEP * (i - GREY_FIRST);
    return COLOR_RGB(g, g, g);
}

/*
 * The nearest palette entry.  The cube's levels are coarse where muted
 * colours live (0, 95, 135: nothing between black and 95), so the entry
 * nearest by plain RGB distance to a dark brick red or a brown floor is a
 * grey, and a look of muted colours turns grey in 256 colours.  What a
 * player reads from a wall's colour is its hue (brick, wood, metal), so
 * the distance here is taken in an opponent-colour space, hue counts
 * double, and losing chroma costs far more than gaining it:
 *
 *   l = (3r + 4g + 2b) / 9            lightness (the eye weighs green most)
 *   a = r - g,  b' = (r + g)/2 - b    red-green and yellow-blue axes
 *   c = |(a, b')|                     chroma
 *
 *   d = dl^2 + 2 dh^2 + k dc^2,   dh^2 = da^2 + db'^2 - dc^2 (the hue part),
 *   k = 16 when the entry has less chroma than the colour, 1 when more.
 *
 * Greys still win for the colours of little chroma (the far bands, near
 * the fog, and marble), but a brick stays red, wood brown, metal blue.
 *
 * That is right for a wall, read by its hue, and wrong for the floor and
 * the ceiling, which fill half the screen with a dark, barely coloured
 * shade: the cube's nearest hued entries are far lighter (nothing between
 * 0 and 95), and a dark slate ceiling became a bright lavender.  For them
 * (COLOR_KEEP_LIGHT) lightness weighs 3 and lost chroma 8, so they keep
 * their darkness, in greys where the palette has no dark hue.
 *
 * The search is exhaustive over the 240 entries 16..255 (a few
 * microseconds): it runs when the looks' tables are made, once, and for
 * 24-bit cells sent to a 256-colour terminal, which no look makes.
 */
static const struct {
    double light, hue, chroma_loss, chroma_gain;
} keep_weights[] = {
    [COLOR_KEEP_HUE] = {1, 2, 16, 1},
    [COLOR_KEEP_LIGHT] = {3, 2, 8, 1},
};

struct opponent {
    double l, a, b, c;
};

static struct opponent opponent_of(int r, int g, int b)
{
    struct opponent o = {(3 * r + 4 * g + 2 * b) / 9.0, r - g,
                         (r + g) / 2.0 - b, 0.0};
    o.c = sqrt(o.a * o.a + o.b * o.b);
    return o;
}

static double opponent_dist(struct opponent x, struct opponent y,
                            enum color_keep keep)
{
    double dl = x.l - y.l, da = x.a - y.a, db = x.b - y.b, dc = x.c - y.c;
    double dh2 = da * da + db * db - dc * dc;
    return keep_weights[keep].light * dl * dl +
           keep_weights[keep].hue * (dh2 > 0 ? dh2 : 0) +
           (dc > 0 ? keep_weights[keep].chroma_loss
                   : keep_weights[keep].chroma_gain) * dc * dc;
}

int color_nearest_256(int r, int g, int b, enum color_keep keep)
{
    struct opponent want = opponent_of(r, g, b);
    int best = CUBE_FIRST;
    double best_d = -1;
    for (int i = CUBE_FIRST; i < 256; i++) {
        uint32_t p = color_xterm_rgb(i);
        double d = opponent_dist(
            want, opponent_of(color_r(p), color_g(p), color_b(p)), keep);
        if (best_d < 0 || d < best_d) {
            best = i;
            best_d = d;
        }
    }
    return best;
}

int color_index_to_16(int i)
{
    return to16[i & 0xff];
}

uint32_t color_reduce(uint32_t c, enum color_depth depth)
{
    int kind = color_kind(c);
    if (kind == COLOR_KIND_RGB) {
        if (depth == COLOR_DEPTH_RGB)
            return c;
        c = COLOR_INDEX(color_nearest_256(color_r(c), color_g(c), color_b(c),
                                             COLOR_KEEP_HUE));
    } else if (kind != COLOR_KIND_INDEX) {
        return COLOR_DEFAULT;
    }
    int i = color_index(c);
    if (depth >= COLOR_DEPTH_256)
        return c;
    if (i >= CUBE_FIRST)
        i = to16[i];
    if (depth == COLOR_DEPTH_8 && i >= 8)
        i -= 8;
    return COLOR_INDEX(i);
}

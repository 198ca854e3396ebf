/*
 * look.c - the looks' colours and the wall textures.
 *
 * Everything a look shows is worked out here once, at start, into tables
 * (struct look_colors): the renderer then only looks colours up.  The
 * recipe, per surface (wall material, door, jamb):
 *
 *   tone colour   4 tones per surface (RGB below): the texture's texels
 *                 are tones 0..3, dark to light
 *   face          y faces (y = const) are darker than x faces, as in
 *                 Wolfenstein 3D, so the two faces of a corner differ
 *   band          the distance band darkens towards the fog colour in
 *                 steps (bands, not a ramp: a band edge on screen costs
 *                 bytes, a smooth ramp would cost them on every cell)
 *   look          truecolor keeps the RGB; 256 takes the nearest xterm
 *                 palette entry (cube or grey); ansi16 and seed use hand
 *                 picked ANSI colours (the nearest-colour rule would turn
 *                 most dark shades black, invisible on a black terminal)
 *
 * Far away a texture is noise and costs bytes: from band LOOK_FLAT_BAND on
 * every tone has the surface's middle tone, so textures fade to flat walls.
 */
#include "w3d/look.h"

#include <string.h>

#include "w3d/frame.h"

const double look_band_max[LOOK_BANDS - 1] = {2.5, 4.5, 7.0, 10.0, 14.0,
                                              19.0};

enum {
    LOOK_FLAT_BAND = 4, /* bands from here on show no texture */
    FACE_X = 0,
    FACE_Y = 1
};

/* Brightness of each band, in 1/100, blended towards the fog. */
static const int band_percent[LOOK_BANDS] = {100, 86, 73, 61, 50, 40, 31};
/* y faces are drawn at this share of an x face's brightness, in 1/100. */
static const int face_y_percent = 76;

struct rgb {
    unsigned char r, g, b;
};

static const struct rgb fog = {12, 12, 18};
static const struct rgb floor_rgb = {96, 84, 70};
static const struct rgb ceiling_rgb = {58, 62, 78};

/* The tones of each surface, dark to light. */
static const struct rgb tones[LOOK_SURFACES][LOOK_TONES] = {
    {{58, 58, 62}, {96, 96, 102}, {128, 128, 134}, {164, 164, 170}},  /* 1 stone */
    {{92, 86, 80}, {116, 40, 32}, {150, 56, 42}, {180, 80, 60}},      /* 2 brick */
    {{66, 42, 22}, {104, 66, 36}, {136, 90, 50}, {160, 112, 66}},     /* 3 wood */
    {{38, 50, 72}, {62, 80, 110}, {86, 106, 142}, {134, 154, 188}},   /* 4 metal */
    {{40, 56, 38}, {62, 96, 52}, {96, 110, 84}, {124, 136, 108}},     /* 5 moss */
    {{52, 34, 68}, {86, 58, 110}, {112, 80, 140}, {150, 118, 176}},   /* 6 tiles */
    {{120, 100, 60}, {160, 134, 86}, {190, 166, 108}, {214, 194, 136}}, /* 7 sand */
    {{36, 32, 30}, {58, 52, 48}, {80, 72, 66}, {104, 96, 88}},        /* 8 rock */
    {{130, 130, 140}, {176, 176, 184}, {206, 206, 212}, {232, 232, 238}}, /* 9 marble */
    {{14, 44, 52}, {26, 92, 104}, {40, 130, 144}, {120, 196, 204}},   /* door */
    {{60, 44, 8}, {104, 76, 20}, {140, 104, 36}, {196, 160, 80}},     /* jamb */
};

/* ANSI colours (normal, bright) per surface, for the ASCII looks: a door
 * is the one cyan surface, its jamb yellow (the bronze frame). */
static const unsigned char ansi_pair[LOOK_SURFACES][2] = {
    {7, 15}, {1, 9}, {3, 11}, {4, 12}, {2, 10}, {5, 13},
    {3, 11}, {8, 7}, {7, 15}, {6, 14}, {3, 11},
};

/* Players' colours by slot: distinct hues, then their ANSI forms (the
 * seed look keeps its own: SGR 31..37 by slot, see render_others()). */
static const struct rgb player_rgb[LOOK_PLAYER_COLOURS] = {
    {232, 64, 64},  {64, 200, 84},   {232, 212, 64},  {84, 124, 244},
    {214, 84, 214}, {64, 204, 214},  {244, 146, 44},  {244, 134, 174},
    {164, 232, 64}, {114, 184, 250}, {154, 104, 244}, {236, 236, 236},
};
static const unsigned char player_ansi[LOOK_PLAYER_COLOURS] = {
    9, 10, 11, 12, 13, 14, 3, 5, 2, 6, 4, 15};

/* The textures, LOOK_TEX x LOOK_TEX texels, row by row, each texel a tone
 * '0'..'3'.  Made to read at a few pixels per texel: large shapes, few
 * tone changes (every change is a cell that costs bytes when it moves). */
static const char textures[LOOK_SURFACES][LOOK_TEX * LOOK_TEX + 1] = {
    /* stone (material 1, #) */
    {"3333333033333330"
     "2222222022122210"
     "2222211022222120"
     "0000000000000000"
     "3330333333303333"
     "2220222212202222"
     "2220222222202222"
     "0000000000000000"
     "3333333033333330"
     "1222222022222220"
     "2112222022222220"
     "0000000000000000"
     "3330333333303333"
     "2220222212202222"
     "2210222222202222"
     "0000000000000000"},
    /* red brick (2) */
    {"0222222202222222"
     "0222222202222222"
     "0222222202222222"
     "0000000000000000"
     "2222011111110222"
     "2222011111110222"
     "2222011111110222"
     "0000000000000000"
     "0111111101111111"
     "0111111101111111"
     "0111111101111111"
     "0000000000000000"
     "2222022222220222"
     "2222022222220222"
     "2222022222220222"
     "0000000000000000"},
    /* wood (3) */
    {"2120333022203330"
     "2220333022203130"
     "2220333022203330"
     "2220313022203330"
     "2220333022203330"
     "2220333022203330"
     "2220333021203330"
     "2220333022203330"
     "2120333022203330"
     "2220333022203130"
     "2220333022203330"
     "2220313022203330"
     "2220333022203330"
     "2220333022203330"
     "2220333021203330"
     "2220333022203330"},
    /* metal (4) */
    {"0000000000000000"
     "0322223103222231"
     "0222222102222221"
     "0222222102222221"
     "0222222102222221"
     "0222222102222221"
     "0322223103222231"
     "0111111101111111"
     "0000000000000000"
     "0322223103222231"
     "0222222102222221"
     "0222222102222221"
     "0222222102222221"
     "0222222102222221"
     "0322223103222231"
     "0111111101111111"},
    /* mossy stone (5) */
    {"3333303333303333"
     "2222202222202222"
     "2222202222202222"
     "2222202222202222"
     "0000000000000000"
     "3303333303333303"
     "1102222202222202"
     "1102222202222202"
     "1102222202222202"
     "0000000000000000"
     "3333303333303333"
     "2222202222201111"
     "2222202222201111"
     "2222202222201111"
     "0000000000000000"
     "3303333303333303"},
    /* tiles (6) */
    {"3330222033302220"
     "3330222033302220"
     "3330222033302220"
     "0000000000000000"
     "2220333022203330"
     "2220333022203330"
     "2220333022203330"
     "0000000000000000"
     "3330222033302220"
     "3330222033302220"
     "3330222033302220"
     "0000000000000000"
     "2220333022203330"
     "2220333022203330"
     "2220333022203330"
     "0000000000000000"},
    /* sandstone (7) */
    {"2222222222222222"
     "2222222222222222"
     "2222221111112222"
     "1111113333331111"
     "3333333333333333"
     "3333333333333333"
     "3333331111113333"
     "1111112222221111"
     "2222222222222222"
     "2222222222222222"
     "2222221111112222"
     "1111113333331111"
     "3333333333333333"
     "3333333333333333"
     "3333331111113333"
     "1111112222221111"},
    /* rough rock (8) */
    {"3312222222111333"
     "3111222222333333"
     "1111122222333333"
     "1111102223333331"
     "1111000023333331"
     "1110000003333331"
     "1100000000333311"
     "1000000033333311"
     "0000000333333311"
     "0000033333333330"
     "3000033333331333"
     "3300003333331333"
     "3300000333311333"
     "3300000033111333"
     "3330000222111333"
     "3332222222111333"},
    /* marble (9) */
    {"1222212233333333"
     "2222222133333331"
     "2222222231333313"
     "2222222233313133"
     "2222222233331133"
     "2222222233313331"
     "2122222233133333"
     "2221222231333333"
     "3333313312222222"
     "3333333122222222"
     "3333331321222222"
     "3333313322212222"
     "3333133322222122"
     "3331333322222221"
     "3113333322222222"
     "3131333322222222"},
    /* door: a steel door in its frame, two panels lit from the top left
     * and a band across the middle with a rivet at each end; column 0 is
     * the door's leading edge, so the picture slides with the door */
    {"0000000000000000"
     "0333333333333330"
     "0322222222222210"
     "0322222222222210"
     "0322222222222210"
     "0322222222222210"
     "0311111111111110"
     "0131111111111310"
     "0111111111111110"
     "0333333333333330"
     "0322222222222210"
     "0322222222222210"
     "0322222222222210"
     "0322222222222210"
     "0311111111111110"
     "0000000000000000"},
    /* door jamb: the frame's steel in the wall's side, a light stripe
     * where the door runs */
    {"1222222103222221"
     "1222222103222221"
     "1222222103222221"
     "1222222103222221"
     "1222222103222221"
     "1222222103222221"
     "1222222103222221"
     "1222222103222221"
     "1222222103222221"
     "1222222103222221"
     "1222222103222221"
     "1222222103222221"
     "1222222103222221"
     "1222222103222221"
     "1222222103222221"
     "1222222103222221"},
};

const char *look_name(enum look l)
{
    static const char *const names[LOOK_COUNT] = {"seed", "ansi16", "256",
                                                  "truecolor"};
    return (unsigned)l < LOOK_COUNT ? names[l] : "?";
}

bool look_from_name(const char *s, enum look *l)
{
    for (int i = 0; i < LOOK_COUNT; i++)
        if (s && strcmp(s, look_name((enum look)i)) == 0) {
            *l = (enum look)i;
            return true;
        }
    return false;
}

int look_band(double dist)
{
    int i = 0;
    while (i < LOOK_BANDS - 1 && !(dist < look_band_max[i]))
        i++;
    return i;
}

const char *look_texture(int s)
{
    return textures[s >= 0 && s < LOOK_SURFACES ? s : 0];
}

int look_texel(int s, int tx, int ty)
{
    return look_texture(s)[(ty & (LOOK_TEX - 1)) * LOOK_TEX +
                           (tx & (LOOK_TEX - 1))] - '0';
}

int look_tex_column(double offset, bool side_x, double rd)
{
    int tx = (int)(offset * LOOK_TEX);
    if (tx < 0)
        tx = 0;
    if (tx > LOOK_TEX - 1)
        tx = LOOK_TEX - 1;
    /* The offset grows with y on an x face and with x on a y face.  Seen
     * looking west (rdx < 0) the viewer's right is north, so y grows to
     * the left; seen looking south (rdy > 0) the right is west, x grows to
     * the left: mirror those two.  (Lode's tutorial mirrors the other two
     * because its y axis runs the other way round to its camera plane.) */
    if ((side_x && rd < 0) || (!side_x && rd > 0))
        tx = LOOK_TEX - 1 - tx;
    return tx;
}

/* c scaled by pct/100 towards the fog. */
static struct rgb fade(struct rgb c, int pct)
{
    struct rgb o = {
        (unsigned char)(fog.r + (c.r - fog.r) * pct / 100),
        (unsigned char)(fog.g + (c.g - fog.g) * pct / 100),
        (unsigned char)(fog.b + (c.b - fog.b) * pct / 100),
    };
    return o;
}

/* The look's colour for an RGB value (truecolor and 256, keeping in 256
 * colours the hue or the lightness first). */
static uint32_t in_look_keep(enum look l, struct rgb c, enum color_keep keep)
{
    if (l == LOOK_TRUECOLOR)
        return COLOR_RGB(c.r, c.g, c.b);
    return COLOR_INDEX(color_nearest_256(c.r, c.g, c.b, keep));
}

static uint32_t in_look(enum look l, struct rgb c)
{
    return in_look_keep(l, c, COLOR_KEEP_HUE);
}

/* A surface's ANSI colour for the ASCII looks: bright near and on x
 * faces, normal farther or on y faces, dark grey in the last bands. */
static uint32_t ansi_surface(int s, int face, int band)
{
    if (band >= LOOK_BANDS - 2)
        return COLOR_INDEX(8);
    bool bright = face == FACE_X ? band <= 2 : band <= 0;
    return COLOR_INDEX(ansi_pair[s][bright]);
}

static void build_rgb(enum look l, struct look_colors *c)
{
    for (int s = 0; s < LOOK_SURFACES; s++)
        for (int f = 0; f < 2; f++)
            for (int b = 0; b < LOOK_BANDS; b++) {
                int pct = band_percent[b] * (f == FACE_Y ? face_y_percent : 100) /
                          100;
                for (int t = 0; t < LOOK_TONES; t++) {
                    int tone = b >= LOOK_FLAT_BAND ? 2 : t;
                    c->wall[s][f][b][t] = in_look(l, fade(tones[s][tone], pct));
                }
                c->flat[s][f][b] = in_look(l, fade(tones[s][2], pct));
            }
    for (int b = 0; b < LOOK_BANDS; b++) {
        c->floor[b] = in_look_keep(l, fade(floor_rgb, band_percent[b]),
                                   COLOR_KEEP_LIGHT);
        c->ceiling[b] = in_look_keep(l, fade(ceiling_rgb, band_percent[b]),
                                     COLOR_KEEP_LIGHT);
        for (int p = 0; p < LOOK_PLAYER_COLOURS; p++) {
            struct rgb body = fade(player_rgb[p], band_percent[b]);
            struct rgb head = {
                (unsigned char)(body.r + (255 - body.r) / 4),
                (unsigned char)(body.g + (255 - body.g) / 4),
                (unsigned char)(body.b + (255 - body.b) / 4),
            };
            c->player[p][b][LOOK_PART_HEAD] = in_look(l, head);
            c->player[p][b][LOOK_PART_BODY] = in_look(l, body);
        }
    }
    for (int p = 0; p < LOOK_PLAYER_COLOURS; p++)
        c->player_solid[p] = in_look(l, player_rgb[p]);
    c->fog = in_look(l, fog);
    c->letter_fg = in_look(l, (struct rgb){16, 16, 16});
    c->hud = (struct look_hud){
        .stats_fg = in_look(l, (struct rgb){236, 236, 236}),
        .stats_bg = in_look(l, (struct rgb){0, 0, 95}),
        .msg_fg = in_look(l, (struct rgb){16, 16, 16}),
        .msg_bg = in_look(l, (struct rgb){255, 215, 95}),
        .help_fg = in_look(l, (struct rgb){196, 196, 196}),
        .help_bg = in_look(l, (struct rgb){32, 32, 40}),
        .map_wall = in_look(l, (struct rgb){170, 170, 184}),
        .map_wall_bg = in_look(l, (struct rgb){138, 138, 138}),
        .map_floor = in_look(l, (struct rgb){84, 84, 90}),
        .map_floor_bg = in_look(l, (struct rgb){28, 28, 28}),
        .map_door = in_look(l, (struct rgb){255, 175, 0}),
        .map_bg = in_look(l, (struct rgb){28, 28, 28}),
        .map_frame = in_look(l, (struct rgb){135, 135, 175}),
        .me = in_look(l, (struct rgb){255, 255, 255}),
        .text_fg = in_look(l, (struct rgb){232, 232, 232}),
        .panel_bg = in_look(l, (struct rgb){0, 0, 95}),
        .aim = in_look(l, (struct rgb){255, 255, 255}),
        .aim_flash = in_look(l, (struct rgb){255, 255, 95}),
        .aim_hit = in_look(l, (struct rgb){255, 0, 0}),
    };
}

static void build_ansi(enum look l, struct look_colors *c)
{
    for (int s = 0; s < LOOK_SURFACES; s++)
        for (int f = 0; f < 2; f++)
            for (int b = 0; b < LOOK_BANDS; b++) {
                uint32_t v = l == LOOK_SEED ? COLOR_DEFAULT
                                            : ansi_surface(s, f, b);
                for (int t = 0; t < LOOK_TONES; t++)
                    c->wall[s][f][b][t] = v;
                c->flat[s][f][b] = v;
            }
    for (int b = 0; b < LOOK_BANDS; b++) {
        /* the floor: brown near, dark grey far; the ceiling stays blank */
        c->floor[b] = l == LOOK_SEED ? COLOR_DEFAULT
                                     : COLOR_INDEX(b < 3 ? 3 : 8);
        c->ceiling[b] = COLOR_DEFAULT;
        for (int p = 0; p < LOOK_PLAYER_COLOURS; p++) {
            uint32_t v = COLOR_INDEX(player_ansi[p]);
            c->player[p][b][LOOK_PART_HEAD] = v;
            c->player[p][b][LOOK_PART_BODY] = v;
        }
    }
    for (int p = 0; p < LOOK_PLAYER_COLOURS; p++)
        c->player_solid[p] = COLOR_INDEX(player_ansi[p]);
    c->fog = COLOR_DEFAULT;
    c->letter_fg = COLOR_INDEX(0);
    if (l == LOOK_SEED) {
        /* the seed's HUD is reverse video and bold, without colours */
        memset(&c->hud, 0, sizeof c->hud);
        return;
    }
    c->hud = (struct look_hud){
        .stats_fg = COLOR_INDEX(15), .stats_bg = COLOR_INDEX(4),
        .msg_fg = COLOR_INDEX(0), .msg_bg = COLOR_INDEX(11),
        .help_fg = COLOR_INDEX(7), .help_bg = COLOR_DEFAULT,
        .map_wall = COLOR_INDEX(7), .map_wall_bg = COLOR_INDEX(7),
        .map_floor = COLOR_INDEX(8), .map_floor_bg = COLOR_DEFAULT,
        .map_door = COLOR_INDEX(11),
        .map_bg = COLOR_DEFAULT, .map_frame = COLOR_INDEX(6),
        .me = COLOR_INDEX(15), .text_fg = COLOR_INDEX(15),
        .panel_bg = COLOR_INDEX(4),
        .aim = COLOR_INDEX(15), .aim_flash = COLOR_INDEX(11),
        .aim_hit = COLOR_INDEX(9),
    };
}

void look_build(struct looks *l)
{
    for (int i = 0; i < LOOK_COUNT; i++) {
        if (i == LOOK_SEED || i == LOOK_ANSI16)
            build_ansi((enum look)i, &l->c[i]);
        else
            build_rgb((enum look)i, &l->c[i]);
    }
}

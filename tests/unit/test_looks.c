/*
 * test_looks.c - the picture of every look, pinned by golden frames, and
 * the seed look's picture kept as it was before the colour looks came.
 *
 * tests/golden/look-LOOK-POSE.txt are frames of the colour looks (ansi16,
 * 256, truecolor) for three poses: the spawn corner
 * of the built-in map with the HUD, a player four units ahead in the
 * pillared hall, and the nine materials of maps/materials.map; and two
 * frames of terminals without UTF-8 (ansi16 and 256 with --ascii).  Each holds
 * on its first line the w3d-render flags that made it (with --cells: the
 * glyph rows, then a row of pen keys per frame row, then the legend of the
 * keys: fg, bg and attributes of each), and `make golden` remakes them like
 * every other golden frame.  Beyond comparing them with w3d-render's output
 * the tests read them back and check what the look promises: only ASCII
 * bytes where the look has no UTF-8, colours of the look's own kind, half
 * blocks painting every cell in the 256 and truecolor looks, the seed's
 * shades (its glyphs, cell for cell) in the ASCII colour looks, the other
 * player's letter in sight.
 *
 * tests/golden/view-NAME.view hold the seed look's golden frames as they
 * were at commit b35be7a, before the colour looks and before issue 10's
 * HUD.  The HUD has changed since (a framed minimap), the 3D view must not
 * have: the current w3d-render --no-hud output must equal the old frames
 * outside the old HUD (the stats row and the old minimap), cell for cell,
 * but for the cells a "changed:" line of the file names, each with the
 * commit that changed it on purpose.
 */
#include <criterion/criterion.h>
#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "w3d/angle.h"
#include "w3d/frame.h"
#include "w3d/look.h"
#include "w3d/map.h"
#include "w3d/render.h"
#include "w3d/world.h"

enum {
    TEXT_MAX = 1 << 17, /* a golden file or a w3d-render output, bytes */
    ROWS_MAX = 60,      /* rows of the frames read here */
    COLS_MAX = 130,     /* columns */
    PENS = 128,         /* legend keys are ASCII */
    CHANGED_MAX = 8     /* "changed:" lines in a view file */
};

/* --- reading ----------------------------------------------------------------- */

/* The whole file at path into buf (NUL-terminated); its length. */
static size_t slurp(const char *path, char *buf, size_t cap)
{
    FILE *fp = fopen(path, "rb");
    cr_assert(fp, "cannot open %s (run from the repository root)", path);
    size_t n = fread(buf, 1, cap - 1, fp);
    cr_assert(feof(fp), "%s: larger than %zu bytes", path, cap - 1);
    fclose(fp);
    buf[n] = 0;
    return n;
}

/* The whole stdout of `w3d-render ARGS` into buf (NUL-terminated), from
 * $W3D_BUILD (the sanitizer build's under make test-san). */
static void render_cmd(const char *args, char *buf, size_t cap)
{
    const char *build = getenv("W3D_BUILD");
    char cmd[2300];
    snprintf(cmd, sizeof cmd, "%s/w3d-render %s", build ? build : "build",
             args);
    FILE *out = popen(cmd, "r");
    cr_assert(out, "cannot run %s", cmd);
    size_t n = fread(buf, 1, cap - 1, out);
    buf[n] = 0;
    cr_assert_eq(pclose(out), 0, "%s failed", cmd);
}

/* The line at *p (without its '\n') into line; advances *p.  False at the
 * end of the text. */
static bool next_line(const char **p, char *line, size_t cap)
{
    if (!**p)
        return false;
    size_t n = strcspn(*p, "\n");
    cr_assert_lt(n, cap, "line too long");
    memcpy(line, *p, n);
    line[n] = 0;
    *p += (*p)[n] == '\n' ? n + 1 : n;
    return true;
}

/* The lines of text p. */
static int count_lines(const char *p)
{
    char line[2048];
    int n = 0;
    while (next_line(&p, line, sizeof line))
        n++;
    return n;
}

/* UTF-8 line s as code points into cp; how many.  Fails the test on a
 * byte that is not well-formed UTF-8. */
static int decode(const char *s, uint32_t *cp, int max)
{
    int n = 0;
    const unsigned char *u = (const unsigned char *)s;
    while (*u) {
        cr_assert_lt(n, max, "row too wide");
        uint32_t c = *u;
        int more = c < 0x80 ? 0 : (c & 0xe0) == 0xc0 ? 1
                 : (c & 0xf0) == 0xe0 ? 2 : -1;
        cr_assert_geq(more, 0, "bad UTF-8 byte 0x%02x", c);
        c &= more == 0 ? 0x7f : more == 1 ? 0x1f : 0x0f;
        u++;
        for (int k = 0; k < more; k++, u++) {
            cr_assert((*u & 0xc0) == 0x80, "bad UTF-8 continuation");
            c = c << 6 | (*u & 0x3f);
        }
        cp[n++] = c;
    }
    return n;
}

/* A colour as --cells prints it: '-', a palette index, or #rrggbb. */
static uint32_t parse_colour(const char *s)
{
    if (strcmp(s, "-") == 0)
        return COLOR_DEFAULT;
    if (s[0] == '#') {
        unsigned long v = strtoul(s + 1, NULL, 16);
        cr_assert_eq(strlen(s), 7u, "colour %s", s);
        return COLOR_RGB(v >> 16, v >> 8, v);
    }
    char *end;
    long i = strtol(s, &end, 10);
    cr_assert(!*end && i >= 0 && i <= 255, "colour %s", s);
    return COLOR_INDEX(i);
}

/* A frame as w3d-render --cells prints it. */
struct cells {
    int w, h;
    uint32_t ch[ROWS_MAX][COLS_MAX];
    char key[ROWS_MAX][COLS_MAX];
    bool pen_known[PENS];
    struct cell pen[PENS]; /* glyph 0: attributes and colours only */
};

/* Read the --cells text at *p into c. */
static void parse_cells(const char *p, struct cells *c, const char *what)
{
    char line[2048];
    memset(c, 0, sizeof *c);
    while (next_line(&p, line, sizeof line) && line[0]) {
        cr_assert_lt(c->h, ROWS_MAX, "%s: too many rows", what);
        int n = decode(line, c->ch[c->h], COLS_MAX);
        cr_assert(c->h == 0 || n == c->w, "%s: glyph row %d is %d wide",
                  what, c->h, n);
        c->w = n;
        c->h++;
    }
    cr_assert_gt(c->h, 0, "%s: no glyph rows", what);
    for (int y = 0; y < c->h; y++) {
        cr_assert(next_line(&p, line, sizeof line), "%s: key rows end", what);
        cr_assert_eq((int)strlen(line), c->w, "%s: key row %d", what, y);
        memcpy(c->key[y], line, (size_t)c->w);
    }
    cr_assert(next_line(&p, line, sizeof line) && !line[0],
              "%s: a blank line before the legend", what);
    while (next_line(&p, line, sizeof line)) {
        char k, fg[16], bg[16], rest[64] = "";
        cr_assert_geq(sscanf(line, "%c fg=%15s bg=%15s %63[a-z ]", &k, fg,
                             bg, rest), 3, "%s: legend line '%s'", what, line);
        cr_assert((unsigned char)k < PENS && k != '#', "%s: key %c", what, k);
        unsigned attr = (strstr(rest, "bold") ? ATTR_BOLD : 0) |
                        (strstr(rest, "underline") ? ATTR_UNDERLINE : 0) |
                        (strstr(rest, "reverse") ? ATTR_REVERSE : 0);
        c->pen[(int)k] = cell_make(0, attr, parse_colour(fg), parse_colour(bg));
        c->pen_known[(int)k] = true;
    }
}

/* The cell (x, y) of c: its glyph and pen. */
static struct cell cell_of(const struct cells *c, int x, int y)
{
    struct cell p = c->pen[(int)c->key[y][x]];
    p.ch |= c->ch[y][x];
    return p;
}

/* The argument of flag `name` in args ("--look 256 ..."), or NULL. */
static const char *flag_arg(const char *args, const char *name, char *val,
                            size_t cap)
{
    const char *p = strstr(args, name);
    if (!p)
        return NULL;
    p += strlen(name);
    p += strspn(p, " ");
    size_t n = strcspn(p, " ");
    cr_assert_lt(n, cap);
    memcpy(val, p, n);
    val[n] = 0;
    return val;
}

/* True when (x, y) lies on the HUD that w3d-render draws today: the stats
 * row and the small minimap's box (it draws no help, message or pointer). */
static bool on_hud(int w, int h, int x, int y)
{
    struct rect r;
    render_minimap_rect(w, h, HUD_MINIMAP_SMALL, &r);
    return y == 0 || (x >= r.x && x < r.x + r.w && y >= r.y && y < r.y + r.h);
}

/* --- the looks' golden frames ----------------------------------------------- */

static const char *const LOOKS[] = {"ansi16", "256", "truecolor"};
static const char *const POSES[] = {"spawn-east", "hall-player", "materials"};

/* Calls f for every tests/golden/look-*.txt with its path, the flags of its
 * first line and the rest of its text. */
static int each_look_golden(void (*f)(const char *path, const char *args,
                                      const char *text))
{
    static char file[TEXT_MAX];
    DIR *dir = opendir("tests/golden");
    cr_assert(dir, "run from the repository root");
    struct dirent *e;
    int n = 0;
    while ((e = readdir(dir))) {
        size_t len = strlen(e->d_name);
        if (strncmp(e->d_name, "look-", 5) != 0 || len < 5 ||
            strcmp(e->d_name + len - 4, ".txt") != 0)
            continue;
        char path[300], args[1024];
        snprintf(path, sizeof path, "tests/golden/%s", e->d_name);
        slurp(path, file, sizeof file);
        const char *p = file;
        cr_assert(next_line(&p, args, sizeof args) &&
                      strncmp(args, "args: ", 6) == 0,
                  "%s: first line must be 'args: FLAGS'", path);
        f(path, args + 6, p);
        n++;
    }
    closedir(dir);
    return n;
}

static void same_as_render(const char *path, const char *args,
                           const char *text)
{
    static char got[TEXT_MAX];
    render_cmd(args, got, sizeof got);
    cr_assert_str_eq(got, text, "%s differs from w3d-render %s (make golden "
                     "remakes it after an intended change)", path, args);
}

/* Every look golden equals what w3d-render draws today. */
Test(looks, goldens_match_w3d_render)
{
    cr_assert_geq(each_look_golden(same_as_render), 9);
}

/* Each colour look has a golden frame of each of the three poses, made
 * with --cells, so that colours are pinned too. */
Test(looks, every_look_has_the_three_poses)
{
    char path[300], file[512], val[32];
    for (size_t l = 0; l < sizeof LOOKS / sizeof LOOKS[0]; l++)
        for (size_t p = 0; p < sizeof POSES / sizeof POSES[0]; p++) {
            snprintf(path, sizeof path, "tests/golden/look-%s-%s.txt",
                     LOOKS[l], POSES[p]);
            FILE *fp = fopen(path, "r");
            cr_assert(fp, "missing %s", path);
            cr_assert(fgets(file, sizeof file, fp));
            fclose(fp);
            cr_assert(strstr(file, " --cells"), "%s: made without --cells",
                      path);
            cr_assert(flag_arg(file, "--look", val, sizeof val) &&
                          strcmp(val, LOOKS[l]) == 0,
                      "%s: --look %s", path, LOOKS[l]);
            cr_assert_not(strstr(file, "--ascii"), "%s", path);
        }
}

static void check_look(const char *path, const char *args, const char *text)
{
    static struct cells c, seed;
    static char out[TEXT_MAX];
    char val[32], more[1200];
    cr_assert(flag_arg(args, "--look", val, sizeof val), "%s: no --look",
              path);
    enum look look;
    cr_assert(look_from_name(val, &look), "%s: look %s", path, val);
    /* w3d-render takes UTF-8 for every look but the seed unless --ascii;
     * ansi16 then still draws ASCII shades, with box drawing and arrows in
     * its HUD */
    bool utf8 = !strstr(args, "--ascii");
    bool half = utf8 && (look == LOOK_256 || look == LOOK_TRUECOLOR);
    parse_cells(text, &c, path);

    int halves = 0;
    bool letter = false;
    for (int y = 0; y < c.h; y++)
        for (int x = 0; x < c.w; x++) {
            cr_assert(c.pen_known[(int)c.key[y][x]],
                      "%s: cell %d,%d has no pen in the legend (more pens "
                      "than --cells has keys: choose another pose)",
                      path, x, y);
            struct cell k = cell_of(&c, x, y);
            uint32_t ch = cell_ch(&k);
            if (!utf8)
                cr_assert(ch >= 0x20 && ch <= 0x7e,
                          "%s: cell %d,%d: U+%04X in an ASCII look", path, x,
                          y, ch);
            uint32_t col[2] = {k.fg, k.bg};
            for (int i = 0; i < 2; i++) {
                int kind = color_kind(col[i]);
                if (look == LOOK_ANSI16)
                    cr_assert(kind == COLOR_KIND_DEFAULT ||
                                  (kind == COLOR_KIND_INDEX &&
                                   color_index(col[i]) < 16),
                              "%s: cell %d,%d: not one of 16 colours", path,
                              x, y);
                else if (look == LOOK_256)
                    cr_assert(kind != COLOR_KIND_RGB,
                              "%s: cell %d,%d: 24-bit colour in 256", path, x,
                              y);
                else
                    cr_assert(kind != COLOR_KIND_INDEX,
                              "%s: cell %d,%d: a palette colour in truecolor",
                              path, x, y);
            }
            if (ch == GLYPH_UPPER_HALF || ch == GLYPH_LOWER_HALF) {
                halves++;
                cr_assert(k.fg != k.bg, "%s: cell %d,%d: a half block of one "
                          "colour", path, x, y);
            }
            /* half blocks paint every cell: the view, the HUD's rows and
             * the minimap all have a background colour */
            if (half)
                cr_assert(k.bg != COLOR_DEFAULT, "%s: cell %d,%d has the "
                          "terminal's background", path, x, y);
            if (ch == 'B' && !on_hud(c.w, c.h, x, y)) {
                letter = true;
                cr_assert(cell_attr(&k) & ATTR_BOLD, "%s: letter not bold",
                          path);
                cr_assert(k.fg != k.bg && k.fg != COLOR_DEFAULT, "%s: the "
                          "letter has no colour of its own", path);
            }
        }
    if (half)
        cr_assert_geq(halves, c.w, "%s: %d half blocks: not a half-block "
                      "view", path, halves);
    else
        cr_assert_eq(halves, 0, "%s: half blocks without UTF-8", path);
    if (strstr(args, "--player"))
        cr_assert(letter, "%s: the other player's letter is not in sight",
                  path);

    /* The looks without half blocks draw the seed's shades: the same
     * glyphs as the seed look, cell for cell, outside the HUD (whose
     * minimap shows walls as colour there, not as '#'). */
    if (!half) {
        snprintf(more, sizeof more, "%s --look seed", args);
        render_cmd(more, out, sizeof out);
        parse_cells(out, &seed, "the seed look");
        cr_assert(seed.w == c.w && seed.h == c.h);
        int colours = 0;
        for (int y = 0; y < c.h; y++)
            for (int x = 0; x < c.w; x++) {
                if (on_hud(c.w, c.h, x, y))
                    continue;
                cr_assert_eq(c.ch[y][x], seed.ch[y][x],
                             "%s: cell %d,%d is not the seed's glyph", path,
                             x, y);
                struct cell k = cell_of(&c, x, y);
                colours += c.ch[y][x] != ' ' && k.fg != COLOR_DEFAULT;
            }
        cr_assert_gt(colours, c.w * c.h / 4, "%s: few coloured glyphs (%d)",
                     path, colours);
    }
}

/* What each look promises, read back from its golden frames. */
Test(looks, goldens_show_what_the_look_can)
{
    cr_assert_geq(each_look_golden(check_look), 9);
}

/* --- the seed look's view, unchanged since b35be7a --------------------------- */

static int odd_at_most(int v, int max)
{
    if (v > max)
        v = max;
    return v % 2 ? v : v - 1;
}

/* True when (x, y) lay on the HUD that w3d-render drew at b35be7a: the
 * stats row and the minimap, at most 21 x 11 cells from (0, 1), a third of
 * the width and what the rows left free (engine/hud.c then). */
static bool on_old_hud(int fw, int fh, int x, int y)
{
    int w = odd_at_most(fw / 3, 21), h = odd_at_most(fh - 1 - 2, 11);
    if (w < 5 || h < 3)
        w = h = 0;
    return y == 0 || (x < w && y >= 1 && y < 1 + h);
}

Test(looks, seed_view_unchanged_since_b35be7a)
{
    static char file[TEXT_MAX], got[TEXT_MAX];
    DIR *dir = opendir("tests/golden");
    cr_assert(dir, "run from the repository root");
    struct dirent *e;
    int files = 0;
    long compared = 0;
    while ((e = readdir(dir))) {
        size_t len = strlen(e->d_name);
        if (strncmp(e->d_name, "view-", 5) != 0 || len < 5 ||
            strcmp(e->d_name + len - 5, ".view") != 0)
            continue;
        char path[300], line[2048], args[2100];
        snprintf(path, sizeof path, "tests/golden/%s", e->d_name);
        slurp(path, file, sizeof file);
        const char *p = file;
        cr_assert(next_line(&p, line, sizeof line) &&
                      strncmp(line, "from: b35be7a ", 14) == 0,
                  "%s: first line must be 'from: b35be7a FILE'", path);
        struct { int x, y; char ch; } changed[CHANGED_MAX];
        int nchanged = 0;
        while (next_line(&p, line, sizeof line) &&
               strncmp(line, "changed: ", 9) == 0) {
            cr_assert_lt(nchanged, CHANGED_MAX);
            cr_assert_eq(sscanf(line + 9, "%d,%d %c", &changed[nchanged].x,
                                &changed[nchanged].y, &changed[nchanged].ch),
                         3, "%s: '%s'", path, line);
            cr_assert(strchr(line, '('), "%s: a changed cell says why", path);
            nchanged++;
        }
        cr_assert(strncmp(line, "args: ", 6) == 0, "%s: no args line", path);
        bool hud = !strstr(line, "--no-hud");
        snprintf(args, sizeof args, "%s --no-hud", line + 6);
        render_cmd(args, got, sizeof got);
        const char *q = got;
        char now[2048];
        int y = 0, w = 0, h = count_lines(p);
        for (; next_line(&p, line, sizeof line); y++) {
            cr_assert(next_line(&q, now, sizeof now), "%s: output ends at "
                      "row %d", path, y);
            w = (int)strlen(line);
            cr_assert_eq((int)strlen(now), w, "%s: row %d", path, y);
            for (int x = 0; x < w; x++) {
                if (hud && on_old_hud(w, h, x, y))
                    continue;
                char want = line[x];
                for (int i = 0; i < nchanged; i++)
                    if (changed[i].x == x && changed[i].y == y)
                        want = changed[i].ch;
                cr_assert_eq(now[x], want, "%s: cell %d,%d is '%c', was "
                             "'%c' at b35be7a", path, x, y, now[x], line[x]);
                compared++;
            }
        }
        cr_assert_eq(y, h);
        cr_assert_not(next_line(&q, now, sizeof now), "%s: output is longer",
                      path);
        for (int i = 0; i < nchanged; i++)
            cr_assert(changed[i].y < h, "%s: changed cell outside", path);
        files++;
    }
    closedir(dir);
    /* the four poses of the built-in map and the eight sprite frames */
    cr_assert_eq(files, 12);
    cr_assert_gt(compared, 12L * 80 * 24 / 2);
}

/* --- maps/materials.map ------------------------------------------------------ */

/* A player joining maps/materials.map faces its north wall and sees the
 * nine materials, each over a fair share of the view. */
Test(looks, materials_map_shows_every_material)
{
    struct map m;
    char err[MAP_ERR_MAX];
    cr_assert_eq(map_load(&m, "maps/materials.map", err, sizeof err), 0, "%s",
                 err);
    bool seen[MAP_MATERIALS + 1] = {false};
    for (long y = 0; y < m.h; y++)
        for (long x = 0; x < m.w; x++)
            seen[map_material(&m, x, y)] = true;
    for (int k = 1; k <= MAP_MATERIALS; k++)
        cr_assert(seen[k], "material %d is not on the map", k);

    struct world w;
    struct world_config wc;
    world_config_default(&wc);
    wc.capacity = 1;
    cr_assert_eq(world_init(&w, &m, &wc), 0);
    int id = world_join(&w);
    cr_assert_geq(id, 0);
    const struct player *pl = world_player(&w, id);
    cr_assert_eq(pl->heading, 3 * ANGLE_QUARTER, "spawns facing %.1f deg",
                 angle_degrees(pl->heading));

    enum { W = 120, H = 40 };
    struct render_opts o;
    render_opts_default(&o);
    struct column cols[W];
    struct camera cam;
    double dx, dy;
    angle_dir(pl->heading, &dx, &dy);
    camera_init(&cam, pl->x, pl->y, dx, dy, o.fov_deg);
    render_cast(&o, &m, &cam, W, H, cols);
    int count[LOOK_SURFACES] = {0};
    for (int c = 0; c < W; c++) {
        cr_assert(cols[c].hit.hit);
        count[cols[c].surface]++;
    }
    for (int s = 0; s < MAP_MATERIALS; s++)
        cr_assert_geq(count[s], W / 12, "material %d: %d columns of %d",
                      s + 1, count[s], W);
    /* near enough for textures: the wall lies before the flat bands */
    cr_assert_lt(cols[W / 2].hit.dist, look_band_max[3]);
    world_free(&w);
    map_free(&m);
}

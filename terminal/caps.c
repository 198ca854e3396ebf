/*
 * caps.c - a terminal's colours and UTF-8 from its names (caps.h has the
 * table), and the UTF-8 probe.
 *
 * The rules are patterns on upper-cased names because that is how the
 * names arrive: inetutils and BSD telnet send $TERM upper-cased
 * (XTERM-256COLOR), PuTTY sends XTERM, Windows telnet ANSI, TinTin++ and
 * Mudlet their own name and then MTTS.  $TERM of the local program is
 * lower case, and compares the same.
 */
#include "caps.h"

#include <stdlib.h>
#include <string.h>

enum {
    NAME_MAX_CHARS = 64, /* longest name compared (longer are cut) */
    /* MTTS bits (https://tintin.mudhalla.net/protocols/mtts/) */
    MTTS_ANSI = 1,
    MTTS_UTF8 = 4,
    MTTS_256 = 8,
    MTTS_TRUECOLOR = 256
};

void caps_init(struct caps *c)
{
    c->depth = COLOR_DEPTH_8;
    c->utf8 = CAPS_UTF8_UNKNOWN;
    c->rep = false;
    c->ich_dch = false;
    c->names = 0;
}

static void at_least(struct caps *c, enum color_depth d)
{
    if (c->depth < d)
        c->depth = d;
}

/* ASCII upper case of s into u (NAME_MAX_CHARS + 1 bytes). */
static void upper(const char *s, char *u)
{
    size_t i = 0;
    for (; s[i] && i < NAME_MAX_CHARS; i++)
        u[i] = s[i] >= 'a' && s[i] <= 'z' ? (char)(s[i] - 'a' + 'A') : s[i];
    u[i] = 0;
}

static bool starts(const char *s, const char *p)
{
    return strncmp(s, p, strlen(p)) == 0;
}

static bool ends(const char *s, const char *p)
{
    size_t n = strlen(s), k = strlen(p);
    return n >= k && strcmp(s + n - k, p) == 0;
}

/* The optional controls of terminal type u (upper case), caps.h's table.
 * A prefix ends in '-' or matches the whole name ("XTERM", "XTERM-...").
 *
 * Why so few get REP: xterm has had it since 1997, but many terminals that
 * call themselves xterm (PuTTY, macOS Terminal, JetBrains' terminal, older
 * VTE, Konsole and iTerm2 builds) did not or do not, and tmux before 3.5
 * repeats no character beyond ASCII, so a name only says REP where it
 * names one terminal known to have it.  ICH and DCH are VT220 controls
 * that every terminal behind the names of the second row implements. */
static void add_controls(struct caps *c, const char *u)
{
    static const struct {
        const char *name;
        bool rep;
    } known[] = {
        {"XTERM-KITTY", true}, {"ALACRITTY", true}, {"XTERM", false},
        {"TMUX", false},       {"SCREEN", false},   {"LINUX", false},
        {"PUTTY", false},      {"RXVT", false},     {"VTE", false},
        {"KONSOLE", false},    {"GNOME", false},    {"FOOT", false},
        {"WEZTERM", false},    {"ST", false},       {"MINTTY", false},
        {"ITERM2", false},     {"VT220", false},    {"VT320", false},
        {"VT420", false},      {"VT520", false},
    };
    for (size_t i = 0; i < sizeof known / sizeof known[0]; i++) {
        size_t k = strlen(known[i].name);
        if (strncmp(u, known[i].name, k) == 0 && (u[k] == 0 || u[k] == '-')) {
            c->rep = known[i].rep;
            c->ich_dch = true;
            return;
        }
    }
}

void caps_add_name(struct caps *c, const char *name)
{
    if (!name)
        return;
    char u[NAME_MAX_CHARS + 1];
    upper(name, u);
    if (c->names++ == 0)
        add_controls(c, u);
    if (starts(u, "MTTS ")) {
        char *end;
        long bits = strtol(u + 5, &end, 10);
        if (end == u + 5 || *end || bits < 0)
            return;
        if (bits & MTTS_ANSI)
            at_least(c, COLOR_DEPTH_16);
        if (bits & MTTS_256)
            at_least(c, COLOR_DEPTH_256);
        if (bits & MTTS_TRUECOLOR)
            at_least(c, COLOR_DEPTH_RGB);
        if (bits & MTTS_UTF8)
            c->utf8 = CAPS_UTF8_YES;
        return;
    }
    if (ends(u, "-DIRECT") || strstr(u, "TRUECOLOR") || strstr(u, "-24BIT"))
        at_least(c, COLOR_DEPTH_RGB);
    else if (ends(u, "-256COLOR") || starts(u, "XTERM") ||
             strcmp(u, "PUTTY") == 0 || strcmp(u, "MUDLET") == 0 ||
             strcmp(u, "TINTIN++") == 0)
        at_least(c, COLOR_DEPTH_256);
    else if (strcmp(u, "ANSI") == 0 || strcmp(u, "LINUX") == 0 ||
             ends(u, "-16COLOR") || ends(u, "-COLOR") || starts(u, "RXVT"))
        at_least(c, COLOR_DEPTH_16);
}

/* Does a locale name say UTF-8 ("en_US.UTF-8", "C.utf8")? */
static bool utf8_locale(const char *s)
{
    char u[NAME_MAX_CHARS + 1];
    upper(s, u);
    return strstr(u, "UTF-8") || strstr(u, "UTF8");
}

void caps_add_env(struct caps *c, const char *colorterm, const char *lc_all,
                  const char *lc_ctype, const char *lang)
{
    if (colorterm) {
        char u[NAME_MAX_CHARS + 1];
        upper(colorterm, u);
        if (strcmp(u, "TRUECOLOR") == 0 || strcmp(u, "24BIT") == 0)
            at_least(c, COLOR_DEPTH_RGB);
    }
    /* POSIX: LC_ALL overrides LC_CTYPE overrides LANG; empty means unset */
    const char *loc = lc_all && *lc_all ? lc_all
                      : lc_ctype && *lc_ctype ? lc_ctype
                                              : lang;
    if (loc && *loc)
        c->utf8 = utf8_locale(loc) ? CAPS_UTF8_YES : CAPS_UTF8_NO;
}

enum look caps_look(const struct caps *c)
{
    switch (c->depth) {
    case COLOR_DEPTH_RGB: return LOOK_TRUECOLOR;
    case COLOR_DEPTH_256: return LOOK_256;
    case COLOR_DEPTH_16: return LOOK_ANSI16;
    default: return LOOK_SEED;
    }
}

struct encode_caps caps_encode(const struct caps *c, enum look l)
{
    static const enum color_depth depth[LOOK_COUNT] = {
        COLOR_DEPTH_8, COLOR_DEPTH_16, COLOR_DEPTH_256, COLOR_DEPTH_RGB};
    enum color_depth d = depth[l] < c->depth ? depth[l] : c->depth;
    return (struct encode_caps){d, c->utf8 == CAPS_UTF8_YES, c->rep,
                                c->ich_dch};
}

int caps_probe_start(struct caps_probe *p, struct buf *out)
{
    /* CSI 2;1H  CSI 6n  U+2580  CSI 6n */
    static const char probe[] = "\x1b[2;1H\x1b[6n\xe2\x96\x80\x1b[6n";
    _Static_assert(sizeof probe - 1 == CAPS_PROBE_LEN, "probe length");
    _Static_assert(CAPS_PROBE_ROW == 2, "the probe's CUP names row 2");
    if (buf_put(out, probe, sizeof probe - 1) < 0)
        return -1;
    p->answers = 0;
    p->col0 = 0;
    return 0;
}

bool caps_probe_answer(struct caps_probe *p, struct caps *c, int row,
                       int col)
{
    if (row != CAPS_PROBE_ROW || p->answers >= 2)
        return false;
    if (p->answers++ == 0) {
        p->col0 = col;
        return false;
    }
    c->utf8 = col - p->col0 == 1 ? CAPS_UTF8_YES : CAPS_UTF8_NO;
    return true;
}

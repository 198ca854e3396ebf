/*
 * test_looks.c - which look a client gets over the wire, and the C key.
 *
 * The server runs as a child process on loopback (tests/lib/tclient.h);
 * the clients (tclient_connect_as()) are telnet clients whose terminal answers TTYPE with
 * the names a test gives and answers the server's UTF-8 probe (CSI 6 n) as
 * a terminal emulator does, or, in raw mode, netcat with no telnet at all.
 * What they get is read back from their libvterm screens, glyphs and
 * colours, and for the ASCII client byte by byte:
 *
 *  - XTERM-256COLOR (inetutils telnet in xterm): the probe is answered, one
 *    column for the 3-byte character, so UTF-8: a half-block view in the
 *    256-colour palette;
 *  - XTERM-DIRECT: the same in 24-bit colour;
 *  - netcat (no TTYPE, no probe answer): the seed look, and not one byte
 *    above 0x7f once the server's opening telnet offers are past, before
 *    and after it presses C;
 *  - C cycles the looks the terminal can show (seed, ansi16, 256, and
 *    round again) and the HUD names each ("look: ansi16").
 */
#include <criterion/criterion.h>
#include <signal.h>
#include <stdio.h>
#include <string.h>

#include "../lib/tclient.h"
#include "../lib/vt.h"

enum {
    W = 80,
    H = 24,
    WAIT_MS = 5000,  /* bound on any wait for the server */
    SETTLE_MS = 400, /* a fixed period for frames to arrive */
    /* half blocks that make a half-block view: a wall's top and bottom
     * rows in most columns (the ASCII looks have none; how many more the
     * textures and band edges add depends on the look's colours) */
    HALVES_MIN = 2 * W
};

static struct tserver srv;

static void start(void)
{
    cr_assert_eq(tserver_start(&srv, NULL), 0, "server did not start");
}

static void stop_clean(void)
{
    cr_assert_eq(tserver_stop(&srv, SIGTERM, WAIT_MS), 0, "server exit");
}

/* What a screen shows, counted over its cells. */
struct scan {
    int halves;    /* upper or lower half blocks */
    int non_ascii; /* other glyphs beyond ASCII (box drawing, arrows) */
    int rgb;       /* colours (fg or bg) of 24-bit kind */
    int pal16;     /* palette colours 0..15 */
    int pal256;    /* palette colours 16..255 */
    int pal8_only; /* true while every palette colour is below 8 */
};

static struct scan scan(const struct tclient *t)
{
    struct scan s = {.pal8_only = 1};
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++) {
            struct cell c = vt_cell(t->vt, x, y);
            uint32_t ch = cell_ch(&c);
            if (ch == GLYPH_UPPER_HALF || ch == GLYPH_LOWER_HALF)
                s.halves++;
            else if (ch >= 0x80)
                s.non_ascii++;
            uint32_t col[2] = {c.fg, c.bg};
            for (int i = 0; i < 2; i++) {
                if (color_kind(col[i]) == COLOR_KIND_RGB) {
                    s.rgb++;
                } else if (color_kind(col[i]) == COLOR_KIND_INDEX) {
                    int k = color_index(col[i]);
                    s.pal16 += k < 16;
                    s.pal256 += k >= 16;
                    if (k >= 8)
                        s.pal8_only = 0;
                }
            }
        }
    return s;
}

/* A telnet client with these TTYPE answers and a terminal that answers the
 * probe, on the game's screen. */
static void join(struct tclient *t, const char *const *names)
{
    cr_assert_eq(tclient_connect_as(t, srv.port, TCLIENT_TELNET, W, H, names,
                               true), 0);
    cr_assert(tclient_wait_text(t, "Online=1", WAIT_MS), "no game screen");
    tclient_pump_for(t, SETTLE_MS);
}

/* Press C and wait for the HUD to name the look. */
static void press_c(struct tclient *t, const char *look)
{
    char notice[32];
    snprintf(notice, sizeof notice, "look: %s", look);
    tclient_send_str(t, "C");
    cr_assert(tclient_wait_text(t, notice, WAIT_MS), "no '%s' notice", notice);
    tclient_pump_for(t, SETTLE_MS);
}

Test(looks, xterm_256color_gets_256_colour_half_blocks)
{
    start();
    static const char *const names[] = {"XTERM-256COLOR", NULL};
    struct tclient t;
    join(&t, names);
    /* the probe asked twice, before and after its 3-byte character */
    cr_assert_eq(t.cpr_answers, 2, "%d position requests", t.cpr_answers);
    struct scan s = scan(&t);
    cr_assert_geq(s.halves, HALVES_MIN, "%d half blocks: not a half-block view",
                  s.halves);
    cr_assert_gt(s.pal256, W * H / 2, "%d colours of the 256 palette",
                 s.pal256);
    cr_assert_eq(s.rgb, 0, "24-bit colour sent to a 256-colour terminal");
    cr_assert_gt(t.high_bytes, 0);
    cr_assert(tserver_wait_log(&srv, "\"XTERM-256COLOR\" look=256", 0,
                               WAIT_MS));
    tclient_close(&t);
    stop_clean();
}

Test(looks, xterm_direct_gets_24_bit_half_blocks)
{
    start();
    static const char *const names[] = {"XTERM-DIRECT", NULL};
    struct tclient t;
    join(&t, names);
    cr_assert_eq(t.cpr_answers, 2);
    struct scan s = scan(&t);
    cr_assert_geq(s.halves, HALVES_MIN, "%d half blocks", s.halves);
    cr_assert_gt(s.rgb, W * H / 2, "%d 24-bit colours", s.rgb);
    tclient_close(&t);
    stop_clean();
}

Test(looks, netcat_gets_the_seed_look_in_ascii_only)
{
    start();
    struct tclient t;
    /* its terminal would answer a probe, but the seed look asks none */
    cr_assert_eq(tclient_connect_as(&t, srv.port, TCLIENT_RAW, W, H, NULL, true),
                 0);
    cr_assert(tclient_wait_text(&t, "press Enter to join", WAIT_MS));
    /* So far the only bytes above 0x7f are those of the telnet options the
     * server offers every client on accept (IAC WILL ECHO, IAC WILL SGA,
     * IAC DO NAWS, IAC DO TTYPE: two each), which netcat passes on; from
     * here on, none. */
    cr_assert_eq(t.high_bytes, 8, "%llu bytes above 0x7f before the game",
                 (unsigned long long)t.high_bytes);
    t.high_bytes = 0;
    uint64_t before = t.data_bytes;
    tclient_send_str(&t, "\n");
    cr_assert(tclient_wait_text(&t, "Online=1", WAIT_MS), "no frame after "
              "Enter");
    tclient_pump_for(&t, SETTLE_MS);
    struct scan s = scan(&t);
    cr_assert_eq(s.halves + s.non_ascii, 0, "glyphs beyond ASCII");
    cr_assert(s.pal8_only && s.rgb == 0, "colours beyond the seed's");
    cr_assert(tclient_screen_has(&t, "#"), "no seed shades on screen");
    /* C: the seed look is all this terminal is known to show */
    tclient_send_str(&t, "c\n");
    cr_assert(tclient_wait_text(&t, "look: seed", WAIT_MS));
    tclient_pump_for(&t, SETTLE_MS);
    tclient_send_str(&t, "ww\n");
    tclient_pump_for(&t, SETTLE_MS);
    cr_assert_eq(t.cpr_answers, 0, "a probe was sent to netcat");
    cr_assert_gt(t.data_bytes - before, (uint64_t)(W * H));
    cr_assert_eq(t.high_bytes, 0, "%llu bytes above 0x7f of %llu",
                 (unsigned long long)t.high_bytes,
                 (unsigned long long)t.data_bytes);
    tclient_close(&t);
    stop_clean();
}

Test(looks, c_cycles_the_looks_and_names_them)
{
    start();
    static const char *const names[] = {"XTERM-256COLOR", NULL};
    struct tclient t;
    join(&t, names);
    cr_assert_geq(scan(&t).halves, HALVES_MIN);

    press_c(&t, "seed");
    struct scan s = scan(&t);
    cr_assert_eq(s.halves, 0, "half blocks in the seed look");
    cr_assert(s.pal8_only && s.rgb == 0, "colours beyond the seed's");
    cr_assert(tclient_screen_has(&t, "#"), "no seed shades");

    press_c(&t, "ansi16");
    s = scan(&t);
    cr_assert_eq(s.halves, 0, "half blocks in ansi16");
    cr_assert_eq(s.pal256 + s.rgb, 0, "colours beyond 16 in ansi16");
    cr_assert_gt(s.pal16, W * H / 4, "%d coloured cells", s.pal16);
    cr_assert_not(s.pal8_only, "no bright colour in ansi16");

    press_c(&t, "256");
    s = scan(&t);
    cr_assert_geq(s.halves, HALVES_MIN);
    cr_assert_gt(s.pal256, W * H / 2);

    /* the best this terminal shows is 256: round to the seed's again */
    press_c(&t, "seed");
    cr_assert_eq(scan(&t).halves, 0);
    tclient_close(&t);
    stop_clean();
}

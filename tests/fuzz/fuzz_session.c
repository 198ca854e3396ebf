/*
 * fuzz_session.c - libFuzzer target: what two players type, from the name
 * prompt on, through session_input() as the front ends feed it (telnet
 * already stripped), with a frame drawn after every read.
 *
 * Input: each read is a header byte and its bytes: the header's low 6 bits
 * are the read's length (0..63, cut at the end of the input), bit 6 says
 * which player types it, bit 7 whether the clock first moves on by 3 s
 * (else by 0.05 s) and the world takes a tick.  Player B is offered the
 * name "alice" at its prompt, as an SSH user name would be.
 *
 * Invariants, after every read:
 *  - a player that joined has a name of 2 to 16 characters of A-Z a-z
 *    0-9 _ . - (written out here, not taken from name.c), and the two
 *    names differ without regard to case;
 *  - every chat line the session hands out is 1 to SESSION_CHAT_MAX
 *    printable ASCII characters (0x20..0x7e), and so is news_chat()'s
 *    line for it;
 *  - no player's lines number more than SESSION_CHAT_BURST in any
 *    SESSION_CHAT_WINDOW seconds of the clock;
 *  - session_frame() appends at most session_frame_max() bytes.
 */
#include <ctype.h>
#include <stdbool.h>
#include <string.h>
#include <strings.h>

#include "fuzz.h"
#include "news.h"
#include "session.h"
#include "w3d/game.h"
#include "w3d/map.h"
#include "w3d/render.h"
#include "w3d/world.h"

enum { PLAYERS = 2, SENT_MAX = 1024 };

struct player_log {
    double at[SENT_MAX]; /* when each chat line was handed out */
    int n;
};

NO_COVERAGE static bool name_ok(const char *n)
{
    size_t len = strlen(n);
    if (len < 2 || len > 16)
        return false;
    for (size_t i = 0; i < len; i++)
        if (!isalnum((unsigned char)n[i]) && n[i] != '_' && n[i] != '.' &&
            n[i] != '-')
            return false;
    return true;
}

NO_COVERAGE static void check_text(const char *t, size_t max, const char *what)
{
    size_t n = strlen(t);
    CHECK(n >= 1 && n <= max, "%s of %zu characters", what, n);
    for (size_t i = 0; i < n; i++)
        CHECK(t[i] >= 0x20 && t[i] <= 0x7e, "%s: byte %02x at %zu", what,
              (unsigned char)t[i], i);
}

NO_COVERAGE static void check_rate(const struct player_log *l)
{
    /* the lines of any window: the k-th and the (k+LINES)-th apart by at
     * least the window */
    for (int k = 0; k + SESSION_CHAT_BURST < l->n; k++)
        CHECK(l->at[k + SESSION_CHAT_BURST] - l->at[k] >= SESSION_CHAT_WINDOW,
              "%d lines in %.2f s", SESSION_CHAT_BURST + 1,
              l->at[k + SESSION_CHAT_BURST] - l->at[k]);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static struct map m;
    static bool loaded;
    if (!loaded) {
        static const char text[] = "8 5\n########\n#......#\n#......#\n"
                                   "#......#\n########\n";
        char err[MAP_ERR_MAX];
        CHECK(map_parse(&m, "room", text, sizeof text - 1, err,
                        sizeof err) == 0, "%s", err);
        loaded = true;
    }
    struct world_config cfg;
    world_config_default(&cfg);
    cfg.capacity = 4;
    static struct world w;
    CHECK(world_init(&w, &m, &cfg) == 0, "world_init");
    struct render_opts o;
    render_opts_default(&o);
    struct sprite sprites[4];
    static struct session_scratch draw; /* kept from run to run */
    if (!draw.cols)
        CHECK(session_scratch_init(&draw) == 0, "session_scratch_init");
    struct session_env env = {.world = &w, .map = &m, .ropts = &o,
                              .sprites = sprites, .scratch = &draw};
    static struct session s[PLAYERS];
    static struct player_log logs[PLAYERS];
    static struct news news;
    news_init(&news, &w);
    static unsigned char out_bytes[1 << 17];
    for (int p = 0; p < PLAYERS; p++) {
        CHECK(session_open(&s[p], LOOK_TRUECOLOR) == 0, "session_open");
        session_ask_name(&s[p], p ? "alice" : NULL);
        session_ready(&s[p]);
        logs[p].n = 0;
    }
    double now = 1000.0;
    size_t at = 0;
    while (at < size) {
        unsigned h = data[at++];
        size_t len = h & 63;
        if (len > size - at)
            len = size - at;
        int p = (h >> 6) & 1;
        if (h & 128) {
            now += 3.0;
            world_step(&w);
        } else {
            now += 0.05;
        }
        env.now = now;
        int bits = session_input(&s[p], &w, data + at, len, now);
        at += len;
        if (bits & SESSION_CHAT) {
            for (int i = 0; i < session_chats(&s[p]); i++) {
                const char *line = session_chat(&s[p], i);
                check_text(line, SESSION_CHAT_MAX, "chat line");
                if (news_chat(&news, "alice", 0, line, now) == 0)
                    check_text(news.lines[news.n - 1].text, NEWS_TEXT - 1,
                               "news line");
                if (logs[p].n < SENT_MAX)
                    logs[p].at[logs[p].n++] = now;
            }
            check_rate(&logs[p]);
        }
        for (int q = 0; q < PLAYERS; q++)
            if (session_joined(&s[q])) {
                const char *n = game_name(&w, s[q].player);
                CHECK(n && name_ok(n), "player %d named \"%s\"", q,
                      n ? n : "(none)");
            }
        if (session_joined(&s[0]) && session_joined(&s[1]))
            CHECK(strcasecmp(game_name(&w, s[0].player),
                             game_name(&w, s[1].player)) != 0,
                  "both named %s", game_name(&w, s[0].player));
        if (session_started(&s[p])) {
            struct buf out = buf_over(out_bytes, sizeof out_bytes);
            size_t max = session_frame_max(session_w(&s[p]), session_h(&s[p]));
            CHECK(max <= sizeof out_bytes, "frame bound %zu", max);
            (void)session_frame(&s[p], &env, &out);
            CHECK(out.len <= max, "%zu bytes, bound %zu", out.len, max);
        }
    }
    for (int p = 0; p < PLAYERS; p++)
        session_close(&s[p], &w);
    world_free(&w);
    return 0;
}

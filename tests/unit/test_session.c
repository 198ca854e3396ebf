/*
 * test_session.c - the session driven directly: it is pure (no socket, no
 * clock), so a world stepped by hand shows exactly when a viewer's frame
 * needs a new render because of another player; and the name prompt and
 * the chat line take bytes as a client types them: every byte value at
 * the prompt, in one read and byte by byte, Esc or an empty line for a
 * made-up name, a name taken, the chat rate limit, several lines in one
 * read.
 */
#include <criterion/criterion.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "session.h"
#include "w3d/name.h"
#include "w3d/angle.h"

/* A corridor 70 cells long, 1 wide. */
static void corridor(struct map *m)
{
    char text[4 * 80];
    char row[71];
    int n = snprintf(text, sizeof text, "70 3\n");
    memset(row, '#', 70);
    row[70] = 0;
    n += snprintf(text + n, sizeof text - (size_t)n, "%s\n", row);
    memset(row + 1, '.', 68);
    n += snprintf(text + n, sizeof text - (size_t)n, "%s\n", row);
    memset(row + 1, '#', 68);
    n += snprintf(text + n, sizeof text - (size_t)n, "%s\n", row);
    char err[MAP_ERR_MAX];
    cr_assert_eq(map_parse(m, "corridor", text, (size_t)n, err, sizeof err),
                 0, "%s", err);
}

/* A viewer idle at the corridor's west end looking east; B walks west
 * towards it from the far end, out of the view depth (16) and the minimap
 * window.  While B is far, A's frame never needs a render; once B can be
 * seen, it does at every step. */
Test(session, a_player_walking_into_view_makes_the_frame_dirty)
{
    struct map m = {0};
    corridor(&m);
    struct world_config cfg;
    world_config_default(&cfg);
    cfg.capacity = 4;
    struct world w;
    cr_assert_eq(world_init(&w, &m, &cfg), 0);
    struct render_opts o;
    render_opts_default(&o);
    struct sprite sprites[4];
    static unsigned char out_bytes[1 << 18];
    struct buf out = buf_over(out_bytes, sizeof out_bytes);

    struct session a;
    cr_assert_eq(session_open(&a, LOOK_TRUECOLOR), 0);
    cr_assert_eq(session_join(&a, &w), 0);
    session_ready(&a);
    int b = world_join(&w);
    cr_assert_geq(b, 0);
    /* (past the spawn protection, whose countdown A's HUD shows) */
    for (int t = 0; t < 3 * cfg.tick_hz; t++)
        world_step(&w);
    cr_assert_eq(world_place(&w, a.player, 1.5, 1.5, 0), 0); /* east */
    cr_assert_eq(world_place(&w, b, 68.5, 1.5, ANGLE_UNITS / 2), 0);
    struct session_scratch draw;
    cr_assert_eq(session_scratch_init(&draw), 0);
    struct session_env env = {.world = &w, .map = &m, .ropts = &o,
                              .sprites = sprites, .scratch = &draw};
    cr_assert(session_dirty(&a, &env), "no frame yet");
    out.len = 0;
    cr_assert_eq(session_frame(&a, &env, &out), 0);
    cr_assert_gt(out.len, 0, "no first frame");
    cr_assert_not(session_dirty(&a, &env));

    /* B holds W (as with key releases: until told otherwise) */
    struct player_input held = {0};
    held.state[CMD_FORWARD] = INPUT_HELD;
    held.lasts[CMD_FORWARD] = INFINITY;
    cr_assert_eq(world_input(&w, b, &held), 0);
    int far_steps = 0, seen_at = -1;
    for (int t = 0; t < 1000 && seen_at < 0; t++) {
        world_step(&w);
        const struct player *q = world_player(&w, b);
        bool dirty = session_dirty(&a, &env);
        if (q->x > 1.5 + o.max_depth + 2 + 12) {
            /* beyond the view depth and any minimap window at 80x24 */
            cr_assert_not(dirty, "dirty with B at x=%.2f", q->x);
            far_steps++;
        } else if (dirty) {
            seen_at = t;
        }
    }
    cr_assert_gt(far_steps, 100);
    cr_assert_geq(seen_at, 0, "B walked up to A and A's frame never changed");
    out.len = 0;
    cr_assert_eq(session_frame(&a, &env, &out), 0);
    cr_assert_gt(out.len, 0, "B came into view and nothing was sent");
    session_close(&a, &w);
    session_scratch_free(&draw);
    world_free(&w);
    map_free(&m);
}

/* --- the frame drawn in a scratch shared by sessions ------------------------------ */

enum { SHARE_N = 4, SHARE_TICKS = 90 };

/* SHARE_N sessions of different sizes and terminals on the built-in map,
 * all turning (one of them in a window below the minimum). */
struct share {
    struct map m;
    struct world w;
    struct render_opts o;
    struct sprite sprites[SHARE_N];
    struct session s[SHARE_N];
};

static void share_open(struct share *g)
{
    static const int size[SHARE_N][2] = {{80, 24}, {120, 40}, {40, 14},
                                         {15, 8}};
    char err[MAP_ERR_MAX];
    cr_assert_eq(map_load_default(&g->m, err, sizeof err), 0, "%s", err);
    struct world_config cfg;
    world_config_default(&cfg);
    cfg.capacity = SHARE_N;
    cr_assert_eq(world_init(&g->w, &g->m, &cfg), 0);
    render_opts_default(&g->o);
    for (int i = 0; i < SHARE_N; i++) {
        struct caps caps;
        caps_init(&caps);
        if (i % 2)
            caps_add_name(&caps, "XTERM-256COLOR");
        cr_assert_eq(session_open(&g->s[i], LOOK_TRUECOLOR), 0);
        session_terminal(&g->s[i], &caps);
        cr_assert_geq(session_resize(&g->s[i], size[i][0], size[i][1]), 0);
        cr_assert_eq(session_join(&g->s[i], &g->w), 0);
        session_ready(&g->s[i]);
    }
}

static void share_close(struct share *g)
{
    for (int i = 0; i < SHARE_N; i++)
        session_close(&g->s[i], &g->w);
    world_free(&g->w);
    map_free(&g->m);
}

/* One tick of g: every session turns, then its frame's bytes into out[i]
 * (drawn in draw[i]; with `dirty`, that scratch is first filled with a
 * cell no frame has). */
static void share_tick(struct share *g, int t, struct session_scratch *draw[],
                       bool dirty, struct buf out[])
{
    double now = t / 30.0;
    for (int i = 0; i < SHARE_N; i++) {
        session_input(&g->s[i], &g->w, (const unsigned char *)(i % 2 ? "d" : "a"),
                      1, now);
        session_tick(&g->s[i], &g->w, now);
    }
    world_step(&g->w);
    struct session_env env = {.world = &g->w, .map = &g->m, .ropts = &g->o,
                              .sprites = g->sprites, .now = now};
    for (int i = 0; i < SHARE_N; i++) {
        if (dirty)
            frame_fill(&draw[i]->frame,
                       cell_make('%', ATTR_BOLD, COLOR_INDEX(9),
                                 COLOR_RGB(1, 2, 3)));
        env.scratch = draw[i];
        out[i].len = 0;
        cr_assert_eq(session_frame(&g->s[i], &env, &out[i]), 0);
    }
}

/* A session's frame is drawn in its thread's scratch, which the other
 * sessions of the thread (of other sizes) used before: what it sends must
 * not depend on what the scratch held.  The same sessions, in two worlds
 * in step, one with a fresh scratch each and one with a single scratch
 * filled with a foreign cell before every frame, send the same bytes. */
Test(scratch, frames_do_not_depend_on_what_the_scratch_held)
{
    static struct share a, b;
    share_open(&a);
    share_open(&b);
    static struct session_scratch own[SHARE_N], shared;
    struct session_scratch *pa[SHARE_N], *pb[SHARE_N];
    cr_assert_eq(session_scratch_init(&shared), 0);
    for (int i = 0; i < SHARE_N; i++) {
        cr_assert_eq(session_scratch_init(&own[i]), 0);
        pa[i] = &own[i];
        pb[i] = &shared;
    }
    static unsigned char bytes[2][SHARE_N][1 << 18];
    struct buf oa[SHARE_N], ob[SHARE_N];
    for (int i = 0; i < SHARE_N; i++) {
        oa[i] = buf_over(bytes[0][i], sizeof bytes[0][i]);
        ob[i] = buf_over(bytes[1][i], sizeof bytes[1][i]);
    }
    size_t sent = 0;
    for (int t = 1; t <= SHARE_TICKS; t++) {
        share_tick(&a, t, pa, false, oa);
        share_tick(&b, t, pb, true, ob);
        for (int i = 0; i < SHARE_N; i++) {
            cr_assert_eq(oa[i].len, ob[i].len, "tick %d session %d", t, i);
            cr_assert_eq(memcmp(oa[i].data, ob[i].data, oa[i].len), 0,
                         "tick %d session %d", t, i);
            sent += oa[i].len;
        }
    }
    cr_assert_gt(sent, 10000, "the sessions sent frames");
    for (int i = 0; i < SHARE_N; i++)
        session_scratch_free(&own[i]);
    session_scratch_free(&shared);
    share_close(&a);
    share_close(&b);
}

/* --- the name prompt and the chat line ------------------------------------------ */

/* A small room for the prompt tests. */
static void room(struct map *m, struct world *w)
{
    static const char text[] = "8 5\n########\n#......#\n#......#\n"
                               "#......#\n########\n";
    char err[MAP_ERR_MAX];
    cr_assert_eq(map_parse(m, "room", text, sizeof text - 1, err, sizeof err),
                 0, "%s", err);
    struct world_config cfg;
    world_config_default(&cfg);
    cfg.capacity = 4;
    cr_assert_eq(world_init(w, m, &cfg), 0);
}

/* Type n bytes at time now, in one read or (split) a read per byte; the
 * SESSION_* bits of all the reads. */
static int type(struct session *s, struct world *w, const char *in, size_t n,
                bool split, double now)
{
    int r = 0;
    if (!split)
        return session_input(s, w, (const unsigned char *)in, n, now);
    for (size_t i = 0; i < n; i++)
        r |= session_input(s, w, (const unsigned char *)in + i, 1, now);
    return r;
}

/* What a name prompt came to. */
struct outcome {
    int bits;
    bool joined;
    char name[NAME_SIZE];
    char error[64];
};

/* A new session asked its name; "ab", then byte b, typed; a pause (a lone
 * Escape counts then); Enter if it is still asking. */
static struct outcome name_with(struct world *w, int b, bool split)
{
    struct session s;
    cr_assert_eq(session_open(&s, LOOK_SEED), 0);
    session_ask_name(&s, NULL);
    char in[3] = {'a', 'b', (char)b};
    struct outcome o = {0};
    o.bits = type(&s, w, in, 3, split, 1.0);
    o.bits |= session_tick(&s, w, 2.0);
    if (!session_joined(&s) && !(o.bits & SESSION_QUIT))
        o.bits |= type(&s, w, "\r", 1, split, 3.0);
    o.joined = session_joined(&s);
    if (o.joined)
        snprintf(o.name, sizeof o.name, "%s", game_name(w, s.player));
    snprintf(o.error, sizeof o.error, "%s", s.line_error);
    session_close(&s, w);
    return o;
}

static bool in_name_set(int c)
{
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') ||
           (c >= '0' && c <= '9') || c == '_' || c == '.' || c == '-';
}

static bool made_up(const char *name)
{
    return strchr(name, '-') && strlen(name) >= 2 && strlen(name) <= 16 &&
           strcmp(name, "ab") != 0;
}

Test(prompt, every_byte_value_in_one_read_and_byte_by_byte)
{
    struct map m = {0};
    struct world w;
    room(&m, &w);
    for (int b = 0; b < 256; b++) {
        struct outcome whole = name_with(&w, b, false);
        struct outcome bytes = name_with(&w, b, true);
        cr_assert_eq(w.count, 0, "byte %02x: a session left a player", b);
        cr_assert_eq(whole.joined, bytes.joined, "byte %02x", b);
        cr_assert_eq(whole.bits & ~SESSION_KEYS, bytes.bits & ~SESSION_KEYS,
                     "byte %02x", b);
        cr_assert_str_eq(whole.error, bytes.error, "byte %02x", b);
        if (made_up(whole.name))
            cr_assert(made_up(bytes.name), "byte %02x", b);
        else
            cr_assert_str_eq(whole.name, bytes.name, "byte %02x", b);
        const struct outcome *o = &whole;
        char want[16];
        if (in_name_set(b)) {
            snprintf(want, sizeof want, "ab%c", b);
            cr_assert(o->joined, "byte %02x", b);
            cr_assert_str_eq(o->name, want);
        } else if (b >= 0x20 && b <= 0x7e) { /* printable, not for names */
            cr_assert_not(o->joined, "byte %02x", b);
            snprintf(want, sizeof want, "ab%c: ", b);
            cr_assert_eq(strncmp(o->error, want, 5), 0, "%s", o->error);
            cr_assert(strstr(o->error, "only letters, digits"), "%s",
                      o->error);
        } else if (b == 0x08 || b == 0x7f) { /* Backspace: "a" */
            cr_assert_not(o->joined);
            cr_assert_str_eq(o->error, "a: too short (2 to 16 characters)");
        } else if (b == 0x03) { /* Ctrl-C quits, even here */
            cr_assert(o->bits & SESSION_QUIT);
            cr_assert_not(o->joined);
        } else if (b == 0x15 || b == 0x1b) { /* Ctrl-U, then Enter; Esc */
            cr_assert(o->joined, "byte %02x", b);
            cr_assert(made_up(o->name), "byte %02x: %s", b, o->name);
        } else { /* Enter itself, or ignored: "ab" */
            cr_assert(o->joined, "byte %02x", b);
            cr_assert_str_eq(o->name, "ab", "byte %02x", b);
        }
        if (o->joined)
            cr_assert_null(name_check(o->name));
    }
    world_free(&w);
    map_free(&m);
}

Test(prompt, escape_or_an_empty_line_takes_a_made_up_name)
{
    struct map m = {0};
    struct world w;
    room(&m, &w);
    struct session s[3];
    for (int i = 0; i < 3; i++) {
        cr_assert_eq(session_open(&s[i], LOOK_SEED), 0);
        session_ask_name(&s[i], NULL);
    }
    cr_assert(type(&s[0], &w, "\r", 1, false, 0) & SESSION_JOINED);
    /* a lone Esc counts once input pauses (session_tick) */
    cr_assert_eq(type(&s[1], &w, "xy\x1b", 3, false, 0) & SESSION_JOINED, 0);
    cr_assert_eq(session_tick(&s[1], &w, 0.01) & SESSION_JOINED, 0);
    cr_assert(session_tick(&s[1], &w, 0.5) & SESSION_JOINED);
    /* a suggestion (the SSH user name) is taken as it is */
    session_close(&s[2], &w);
    cr_assert_eq(session_open(&s[2], LOOK_SEED), 0);
    session_ask_name(&s[2], "tester");
    cr_assert(type(&s[2], &w, "\r", 1, false, 0) & SESSION_JOINED);
    cr_assert_str_eq(game_name(&w, s[2].player), "tester");
    const char *a = game_name(&w, s[0].player), *b = game_name(&w, s[1].player);
    cr_assert(made_up(a), "%s", a);
    cr_assert(made_up(b), "%s", b);
    cr_assert_not(name_equal(a, b), "two made-up names alike: %s", a);
    for (int i = 0; i < 3; i++)
        session_close(&s[i], &w);
    world_free(&w);
    map_free(&m);
}

Test(prompt, a_name_taken_is_refused_and_another_accepted)
{
    struct map m = {0};
    struct world w;
    room(&m, &w);
    struct session a, b;
    cr_assert_eq(session_open(&a, LOOK_SEED), 0);
    cr_assert_eq(session_open(&b, LOOK_SEED), 0);
    session_ask_name(&a, NULL);
    session_ask_name(&b, NULL);
    cr_assert(type(&a, &w, "alice\r", 6, false, 0) & SESSION_JOINED);
    int r = type(&b, &w, "ALICE\r", 6, true, 1);
    cr_assert_eq(r & SESSION_JOINED, 0);
    cr_assert_not(session_joined(&b));
    cr_assert_str_eq(b.line_error, "ALICE: taken by another player");
    cr_assert_str_eq(lineedit_text(&b.line), "", "the refused name stays");
    r = type(&b, &w, "bot-1\r", 6, false, 2);
    cr_assert_str_eq(b.line_error, "bot-1: bot- names are for bots");
    r = type(&b, &w, "bob\r", 4, false, 3);
    cr_assert(r & SESSION_JOINED);
    cr_assert_str_eq(game_name(&w, b.player), "bob");
    session_close(&a, &w);
    session_close(&b, &w);
    world_free(&w);
    map_free(&m);
}

/* A player in the room, done with its name. */
static void player(struct session *s, struct world *w)
{
    cr_assert_eq(session_open(s, LOOK_SEED), 0);
    session_ask_name(s, NULL);
    cr_assert(type(s, w, "alice\r", 6, false, 0) & SESSION_JOINED);
}

Test(chat, five_lines_in_ten_seconds_and_the_sixth_refused)
{
    struct map m = {0};
    struct world w;
    room(&m, &w);
    struct session s;
    player(&s, &w);
    for (int i = 0; i < 5; i++) {
        char in[32];
        int n = snprintf(in, sizeof in, "tline %d\r", i);
        int r = type(&s, &w, in, (size_t)n, i % 2, 10.0 + i);
        cr_assert(r & SESSION_CHAT, "line %d refused", i);
        char want[32];
        snprintf(want, sizeof want, "line %d", i);
        cr_assert_eq(session_chats(&s), 1);
        cr_assert_str_eq(session_chat(&s, 0), want);
    }
    cr_assert_eq(s.n_notes, 0);
    int r = type(&s, &w, "tsix\r", 5, false, 19.9);
    cr_assert_eq(r & SESSION_CHAT, 0, "a sixth line within 10 s was sent");
    cr_assert_eq(s.n_notes, 1, "no note to the sender");
    cr_assert_str_eq(s.notes[0].text,
                     "not sent: at most 5 lines in 10 s (wait 1 s)");
    /* ten seconds after the first, one more may go */
    r = type(&s, &w, "tseven\r", 7, false, 20.0);
    cr_assert(r & SESSION_CHAT, "refused after the window");
    cr_assert_str_eq(session_chat(&s, 0), "seven");
    r = type(&s, &w, "teight\r", 7, false, 20.5);
    cr_assert_eq(r & SESSION_CHAT, 0, "the window slides");
    session_close(&s, &w);
    world_free(&w);
    map_free(&m);
}

Test(chat, escape_cancels_and_blank_lines_are_not_sent)
{
    struct map m = {0};
    struct world w;
    room(&m, &w);
    struct session s;
    player(&s, &w);
    cr_assert_eq(type(&s, &w, "thello\x1b", 7, false, 1) & SESSION_CHAT, 0);
    cr_assert_eq(session_tick(&s, &w, 2) & SESSION_CHAT, 0);
    cr_assert_eq(s.line_mode, SESSION_LINE_NONE, "Esc left the line open");
    cr_assert_eq(type(&s, &w, "t   \r", 5, false, 3) & SESSION_CHAT, 0);
    cr_assert_eq(type(&s, &w, "\r\r", 2, false, 4) & SESSION_CHAT, 0);
    /* none of them counted against the limit */
    for (int i = 0; i < 5; i++)
        cr_assert(type(&s, &w, "tok\r", 4, false, 5 + i * 0.1) &
                  SESSION_CHAT);
    session_close(&s, &w);
    world_free(&w);
    map_free(&m);
}

/* A paste, or a client that sends what was typed in one packet: every
 * line in the read is sent, up to the limit, in order. */
Test(chat, several_lines_in_one_read_are_all_sent)
{
    struct map m = {0};
    struct world w;
    room(&m, &w);
    struct session s;
    player(&s, &w);
    static const char in[] = "tone\rttwo\rtthree\r";
    int r = type(&s, &w, in, sizeof in - 1, false, 1);
    cr_assert(r & SESSION_CHAT);
    cr_assert_eq(session_chats(&s), 3);
    cr_assert_str_eq(session_chat(&s, 0), "one");
    cr_assert_str_eq(session_chat(&s, 1), "two");
    cr_assert_str_eq(session_chat(&s, 2), "three");
    /* a read without a line sends none (the old ones are not repeated) */
    cr_assert_eq(type(&s, &w, "w", 1, false, 2) & SESSION_CHAT, 0);
    cr_assert_eq(session_chats(&s), 0);
    /* seven at once: five go, then the limit */
    static const char seven[] = "ta\rtb\rtc\rtd\rte\rtf\rtg\r";
    session_close(&s, &w);
    player(&s, &w);
    r = type(&s, &w, seven, sizeof seven - 1, false, 0); /* (at time 0) */
    cr_assert_eq(session_chats(&s), 5);
    cr_assert_str_eq(session_chat(&s, 4), "e");
    cr_assert_eq(s.n_notes, 2, "two refusals, two notes");
    session_close(&s, &w);
    world_free(&w);
    map_free(&m);
}

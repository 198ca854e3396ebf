/*
 * test_session.c - session_dirty(), driven directly: the session is pure (no
 * socket, no clock), so a world stepped by hand shows exactly when a
 * viewer's frame needs a new render because of another player.
 */
#include <criterion/criterion.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "session.h"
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
    struct session_env env = {
        .world = &w, .map = &m, .ropts = &o, .sprites = sprites};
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
    world_free(&w);
    map_free(&m);
}

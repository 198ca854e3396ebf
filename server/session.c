/*
 * session.c - one connection's player: input to commands, world to bytes.
 *
 * The flow of one session, as in the design notes:
 *
 *   bytes -> telnet_feed (replies, NAWS) -> keys_feed -> hold_key
 *         -> hold_input -> world_input
 *   world -> render_player (view, sprites, HUD) -> frame `next`
 *         -> encode_diff(shown -> next) -> bytes;  then `next` is `shown`
 *
 * Frames are swapped, not copied.  session_dirty() is the "skip what the
 * view does not need" rule: a frame is rendered only when one of its inputs
 * changed since the shown frame was made, and other players count only if
 * they moved since then and the view can show them (or showed them).
 */
#include "session.h"

#include <stdlib.h>
#include <string.h>

static const struct cell blank = {' ', 0};

static int clamp(int v, int lo, int hi)
{
    return v < lo ? lo : v > hi ? hi : v;
}

/* Give the session w x h frames and columns.  All or nothing: on failure
 * the old ones stay. */
static int resize(struct session *s, int w, int h)
{
    struct frame a, b;
    struct column *cols = malloc((size_t)w * sizeof *cols);
    if (!cols || frame_init(&a, w, h) < 0) {
        free(cols);
        return -1;
    }
    if (frame_init(&b, w, h) < 0) {
        frame_free(&a);
        free(cols);
        return -1;
    }
    frame_free(&s->shown);
    frame_free(&s->next);
    free(s->cols);
    s->shown = a;
    s->next = b;
    s->cols = cols;
    s->rendered = false;
    return 0;
}

int session_open(struct session *s, struct world *w, struct buf *out)
{
    memset(s, 0, sizeof *s);
    telnet_init(&s->tn);
    keys_init(&s->keys);
    hold_init(&s->hold, NULL);
    encode_term_unknown(&s->term);
    if (resize(s, TELNET_DEFAULT_WIDTH, TELNET_DEFAULT_HEIGHT) < 0)
        return -2;
    s->player = world_join(w);
    if (s->player < 0) {
        session_close(s, NULL);
        return -1;
    }
    telnet_start(&s->tn, out);
    return 0;
}

void session_close(struct session *s, struct world *w)
{
    if (w && s->player >= 0)
        world_leave(w, s->player);
    s->player = -1;
    frame_free(&s->shown);
    frame_free(&s->next);
    free(s->cols);
    free(s->drawn);
    s->cols = NULL;
    s->drawn = NULL;
}

/* A key's world command, or -1 for keys that are not movement. */
static int command_of(enum keys_action a)
{
    switch (a) {
    case KEYS_FORWARD: return CMD_FORWARD;
    case KEYS_BACK: return CMD_BACK;
    case KEYS_TURN_LEFT: return CMD_TURN_LEFT;
    case KEYS_TURN_RIGHT: return CMD_TURN_RIGHT;
    case KEYS_STRAFE_LEFT: return CMD_STRAFE_LEFT;
    case KEYS_STRAFE_RIGHT: return CMD_STRAFE_RIGHT;
    default: return -1;
    }
}

int session_input(struct session *s, struct world *w, const unsigned char *in,
                  size_t n, struct buf *reply, double now)
{
    unsigned char data[SESSION_READ_MAX];
    enum keys_action acts[SESSION_READ_MAX];
    int result = 0;
    if (n > SESSION_READ_MAX)
        n = SESSION_READ_MAX;

    struct buf d = buf_over(data, sizeof data);
    unsigned events = 0;
    telnet_feed(&s->tn, in, n, &d, reply, &events);
    if (events & TELNET_EV_NAWS)
        s->size_known = true;
    if (events & TELNET_EV_RESIZE) {
        int fw = clamp((int)telnet_width(&s->tn), SESSION_W_MIN,
                       SESSION_W_MAX);
        int fh = clamp((int)telnet_height(&s->tn), SESSION_H_MIN,
                       SESSION_H_MAX);
        if (fw != s->next.w || fh != s->next.h) {
            if (resize(s, fw, fh) < 0)
                return -2;
            s->need_clear = true;
            result |= SESSION_RESIZED;
        }
    }

    size_t na = keys_feed(&s->keys, data, d.len, acts, SESSION_READ_MAX, NULL);
    bool moved = false;
    for (size_t i = 0; i < na; i++) {
        result |= SESSION_KEYS;
        s->keys_pressed++;
        int c = command_of(acts[i]);
        if (c >= 0)
            moved |= hold_key(&s->hold, (enum cmd)c, HOLD_TYPED, now) == 0;
        else if (acts[i] == KEYS_REDRAW)
            s->need_clear = true;
        else if (acts[i] == KEYS_QUIT)
            return result | SESSION_QUIT; /* later keys no longer matter */
    }
    if (moved) {
        /* The terminal sends no releases: the tracker says how long each
         * key counts as held, and the world lets it go then by itself. */
        struct player_input pi;
        hold_input(&s->hold, now, &pi);
        world_input(w, s->player, &pi);
    }
    return result;
}

/* Room in s->drawn for n players (grown by doubling: it holds only the
 * players near enough to be drawn); 0, or -1 (out of memory, nothing
 * lost). */
static int reserve_drawn(struct session *s, int n)
{
    if (n <= s->drawn_cap)
        return 0;
    int cap = 2 * s->drawn_cap > n ? 2 * s->drawn_cap : n < 8 ? 8 : n;
    int *d = realloc(s->drawn, (size_t)cap * sizeof *d);
    if (!d)
        return -1;
    s->drawn = d;
    s->drawn_cap = cap;
    return 0;
}

/* Can the shown view show player q, at q's current place?  On the minimap
 * window mw, or as a sprite: the view's pose and walls are unchanged when
 * this is asked (else the frame is dirty anyway), so the shown frame's
 * camera and depth buffer answer exactly what a new render would draw. */
static bool shows(const struct session *s, const struct session_env *env,
                  const struct minimap_window *mw, const struct player *q)
{
    return render_minimap_at(mw, q->x, q->y, NULL, NULL) ||
           sprite_visible(env->ropts, &s->cam, s->cols, s->next.w, s->next.h,
                          q->x, q->y);
}

bool session_dirty(const struct session *s, const struct session_env *env)
{
    const struct world *w = env->world;
    const struct player *me = world_player(w, s->player);
    if (!s->rendered || s->need_clear || !me)
        return true;
    /* (Players online changes only with the roster.) */
    if (me->x != s->key.x || me->y != s->key.y ||
        me->heading != s->key.heading ||
        env->message_seq != s->key.message_seq ||
        env->roster_seq != s->key.roster_seq)
        return true;
    /* Other players matter only if they moved since the shown frame was
     * made (turning does not count: a figure faces every viewer).  One on
     * the shown frame that left or moved needs a new frame. */
    for (int k = 0; k < s->n_drawn; k++) {
        const struct player *q = &w->players[s->drawn[k]];
        if (!q->active || q->walked > s->key.tick)
            return true;
    }
    /* So does one that moved to where the view can show it: it is among
     * the players near enough to be drawn at all, those a render looks at,
     * so that players far away cost nothing here either. */
    int n = render_others(env->ropts, w, s->player, s->next.w, s->next.h,
                          me->x, me->y, env->sprites);
    struct minimap_window mw;
    render_minimap_window(s->next.w, s->next.h, me->x, me->y, &mw);
    for (int k = 0; k < n; k++) {
        const struct player *q = &w->players[env->sprites[k].id];
        if (q->walked > s->key.tick && shows(s, env, &mw, q))
            return true;
    }
    return false;
}

int session_frame(struct session *s, const struct session_env *env,
                  double fps, struct buf *out)
{
    const struct world *w = env->world;
    const struct player *me = world_player(w, s->player);
    if (!me || buf_room(out) < encode_max_bytes(s->next.w, s->next.h))
        return -1;

    struct hud hud = {
        .fps = fps, .online = w->count, .message = env->message,
        .help = KEYS_HELP,
    };
    int n = render_player(env->ropts, env->map, w, s->player, &hud,
                          env->sprites, &s->cam, s->cols, &s->next);
    /* Out of memory for the list, the frame is simply made again next
     * time (rendered stays false). */
    bool listed = reserve_drawn(s, n) == 0;
    s->n_drawn = 0;
    for (int i = 0; listed && i < n; i++)
        if (env->sprites[i].drawn || env->sprites[i].on_minimap)
            s->drawn[s->n_drawn++] = env->sprites[i].id;
    s->renders++;

    s->key.x = me->x;
    s->key.y = me->y;
    s->key.heading = me->heading;
    s->key.message_seq = env->message_seq;
    s->key.roster_seq = env->roster_seq;
    s->key.tick = w->tick;
    s->rendered = listed;

    if (!s->entered || s->need_clear) {
        /* Room was checked above, so these cannot fail. */
        if (!s->entered)
            encode_enter(&s->term, out);
        else
            encode_clear(&s->term, out);
        frame_fill(&s->shown, blank);
        s->entered = true;
        s->need_clear = false;
    }
    encode_diff(&s->term, &s->shown, &s->next, out);
    struct frame t = s->shown;
    s->shown = s->next;
    s->next = t;
    return 0;
}

int session_goodbye(struct session *s, const char *line, struct buf *out)
{
    size_t before = out->len;
    if ((s->entered && encode_leave(&s->term, out) < 0) ||
        telnet_escape((const unsigned char *)line, strlen(line), out) < 0 ||
        buf_str(out, "\r\n") < 0) {
        out->len = before;
        return -1;
    }
    return 0;
}

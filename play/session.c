/*
 * session.c - one player's screen and keys: input to commands, world to
 * bytes, for any front end.
 *
 * The flow of one session, as in the design notes (the front end has
 * already stripped telnet, or read a terminal):
 *
 *   bytes -> keys_feed -> world_command
 *   world -> render_player (view, sprites, HUD, in the client's look)
 *         -> frame `next` -> encode_diff(shown -> next) -> bytes;
 *            then `next` is `shown`
 *
 * Its start: WAITING (for the terminal's size and type; the front end says
 * when with session_ready()), then the enter sequence and, for a terminal
 * that may take UTF-8 and a look that wants it, the UTF-8 probe (PROBING,
 * until both answers or PROBE_WAIT), then PLAYING.
 *
 * Keys mean what the player's mode says: in play, movement (held, through
 * the tracker of hold.h), E doors, M the minimap's size, Tab the player
 * list, C the look, ? or h the help, Q the quit question; with the question
 * open, y quits and any other key resumes; Escape closes any overlay;
 * Ctrl-C quits at once.
 *
 * Frames are swapped, not copied.  session_dirty() is the "skip what the
 * view does not need" rule: a frame is rendered only when one of its inputs
 * changed since the shown frame was made, and other players count only if
 * they moved since then and the view can show them (or showed them); a
 * door only if it moved since then and its cell can be on the view or the
 * minimap.  What the HUD shows that changes on its own (FPS, RTT, the
 * pointer to the nearest player) is refreshed at most once a second, by
 * session_refresh(), and a value that did not change costs nothing.
 */
#include "session.h"

#include "w3d/angle.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const struct cell blank = {' ', COLOR_DEFAULT, COLOR_DEFAULT};

/* The kitty keyboard protocol (docs/telnet.md): ask whether the terminal
 * has it, then push the flags we want, and pop them before leaving.  1
 * disambiguate, 2 report event types (repeat, release), 8 report every
 * key as an escape code, 16 with its text. */
static const char kitty_query[] = "\x1b[?u";
static const char kitty_push[] = "\x1b[>27u";
static const char kitty_pop[] = "\x1b[<u";

/* A lone Escape is one the decoder still holds this long after the last
 * byte, seconds (an escape sequence's bytes come together). */
static const double escape_wait = 0.05;

/* How long the first frame waits for the UTF-8 probe's answers, seconds:
 * a few round trips on a slow link.  A terminal that has not answered by
 * then is taken not to know UTF-8. */
static const double probe_wait = 0.6;

static const double degrees_per_radian = 57.295779513082320876798;

/* How long a notice ("look: 256") stays, seconds. */
static const double notice_seconds = 2.0;

/* The help line, by importance (rank 0 never goes; higher ranks go first
 * when the line is narrow). */
static const struct hud_hint hints[] = {
    {"W/S move", 1}, {"A/D turn", 2}, {"F fire", 1},   {",/. strafe", 6},
    {"E door", 7},   {"T chat", 5},   {"M map", 8},    {"Tab players", 4},
    {"? help", 3},   {"Q quit", 0},
};

/* The help overlay. */
static const char *const help_lines[] = {
    "w3d - keys",
    "",
    "W or Up      walk forward     S or Down    walk back",
    "A or Left    turn left        D or Right   turn right",
    ", or <       strafe left      . or >       strafe right",
    "F or Space   fire             E            open a door",
    "T or Enter   chat (Enter sends, Esc cancels)",
    "Tab          players, scores  M            minimap size",
    "C            look (colours)",
    "R or Ctrl-L  redraw           ? or h       this help",
    "Q            quit (asks)      Ctrl-C       quit at once",
    "",
    "Hold a key to keep moving.  A hit scores one; the player hit is",
    "out for 2 s, then back elsewhere, safe for 2 s.  Esc closes this.",
};

/* The name prompt. */
static const char *const prompt_lines[] = {
    "Welcome to w3d!",
    "",
    "Type a name and press Enter: 2 to 16 letters, digits, _ . -",
    "(Enter alone, or Esc, and a name is made up for you.)",
    "",
};

static int clamp(int v, int lo, int hi)
{
    return v < lo ? lo : v > hi ? hi : v;
}

/* Give the session a w x h frame and depth buffer.  All or nothing: on
 * failure the old ones stay. */
static int resize(struct session *s, int w, int h)
{
    struct frame a;
    double *depth = malloc((size_t)w * sizeof *depth);
    if (!depth || frame_init(&a, w, h) < 0) {
        free(depth);
        return -1;
    }
    frame_free(&s->shown);
    free(s->depth);
    s->shown = a;
    s->depth = depth;
    s->rendered = false;
    return 0;
}

/* The look for what the terminal says and the front end allows; a change
 * after the start redraws the whole screen. */
static void choose_style(struct session *s)
{
    enum look l = caps_look(&s->caps);
    if (l > s->look_max)
        l = s->look_max;
    struct style st = {l, s->caps.utf8 == CAPS_UTF8_YES, true};
    if (st.look != s->style.look || st.utf8 != s->style.utf8)
        s->need_clear = s->entered;
    s->style = st;
    s->term.caps = caps_encode(&s->caps, l);
}

int session_open(struct session *s, enum look look_max)
{
    memset(s, 0, sizeof *s);
    keys_init(&s->keys);
    hold_init(&s->hold, NULL);
    caps_init(&s->caps);
    encode_term_init(&s->term, caps_encode(&s->caps, LOOK_SEED));
    s->look_max = look_max;
    s->player = -1;
    lineedit_init(&s->line, NAME_LEN_MAX);
    for (int i = 0; i < SESSION_CHAT_BURST; i++)
        s->chat_at[i] = -INFINITY; /* no line yet (any time, 0 too, is one) */
    choose_style(s);
    if (resize(s, SESSION_W_DEFAULT, SESSION_H_DEFAULT) < 0)
        return -2;
    return 0;
}

/* Something the HUD shows changed: the next frame is due. */
static void ui_changed(struct session *s)
{
    s->ui_seq++;
}

int session_join(struct session *s, struct world *w)
{
    if (s->player < 0)
        s->player = game_join(w);
    return s->player < 0 ? -1 : 0;
}

void session_ask_name(struct session *s, const char *suggest)
{
    if (s->player >= 0 || s->line_mode == SESSION_LINE_NAME)
        return;
    s->line_mode = SESSION_LINE_NAME;
    lineedit_init(&s->line, NAME_LEN_MAX);
    if (suggest)
        lineedit_set(&s->line, suggest);
    ui_changed(s);
}

void session_note(struct session *s, const char *text, int colour,
                  int name_len, double until)
{
    if (s->n_notes == SESSION_NOTES) {
        memmove(s->notes, s->notes + 1,
                sizeof s->notes[0] * (SESSION_NOTES - 1));
        s->n_notes--;
    }
    struct session_note *n = &s->notes[s->n_notes++];
    snprintf(n->text, sizeof n->text, "%s", text);
    n->colour = colour;
    n->name_len = name_len;
    n->until = until;
    ui_changed(s);
}

int session_resize(struct session *s, int w, int h)
{
    /* A window below the minimum gets a frame of its own size that says
     * so (session_frame()), and the game back when it grows. */
    bool small = w < SESSION_W_MIN || h < SESSION_H_MIN;
    int fw = small ? clamp(w, 1, SESSION_W_MIN) : clamp(w, SESSION_W_MIN,
                                                        SESSION_W_MAX);
    int fh = small ? clamp(h, 1, SESSION_H_MIN) : clamp(h, SESSION_H_MIN,
                                                        SESSION_H_MAX);
    s->win_w = w;
    s->win_h = h;
    if (fw == s->shown.w && fh == s->shown.h && small == s->too_small)
        return 0;
    if (resize(s, fw, fh) < 0)
        return -2;
    s->too_small = small;
    s->need_clear = true;
    return 1;
}

void session_terminal(struct session *s, const struct caps *c)
{
    s->caps = *c;
    choose_style(s);
}

void session_ready(struct session *s)
{
    if (s->state == SESSION_WAITING)
        s->ready = true;
}

/* Does the start still need the UTF-8 probe? */
static bool wants_probe(const struct session *s)
{
    enum look l = caps_look(&s->caps);
    return s->caps.utf8 == CAPS_UTF8_UNKNOWN &&
           (l > s->look_max ? s->look_max : l) >= LOOK_256;
}

void session_close(struct session *s, struct world *w)
{
    if (w && s->player >= 0)
        world_leave(w, s->player);
    s->player = -1;
    frame_free(&s->shown);
    free(s->depth);
    free(s->drawn);
    s->depth = NULL;
    s->drawn = NULL;
}

/* Queue control bytes for the next frame (dropped if they do not fit:
 * they are small and come once). */
static void ctl_put(struct session *s, const char *p)
{
    size_t n = strlen(p);
    if (s->ctl_len + n <= sizeof s->ctl) {
        memcpy(s->ctl + s->ctl_len, p, n);
        s->ctl_len += n;
    }
}

/* The terminal answered the kitty query: it reports releases; ask for
 * them. */
static void got_kitty(struct session *s)
{
    if (s->kitty)
        return;
    s->kitty = true;
    ctl_put(s, kitty_push);
}

/* The world command of a movement key in play, or -1: WASD, the arrows,
 * ',' '<' '.' '>' for strafing. */
static int command_of(const struct keys_event *e)
{
    if (e->key == KEYS_UP)
        return CMD_FORWARD;
    if (e->key == KEYS_DOWN)
        return CMD_BACK;
    if (e->key == KEYS_LEFT)
        return CMD_TURN_LEFT;
    if (e->key == KEYS_RIGHT)
        return CMD_TURN_RIGHT;
    if (e->key != KEYS_CHAR)
        return -1;
    switch (e->ch) {
    case 'w': case 'W': return CMD_FORWARD;
    case 's': case 'S': return CMD_BACK;
    case 'a': case 'A': return CMD_TURN_LEFT;
    case 'd': case 'D': return CMD_TURN_RIGHT;
    case ',': case '<': return CMD_STRAFE_LEFT;
    case '.': case '>': return CMD_STRAFE_RIGHT;
    default: return -1;
    }
}

static void set_overlay(struct session *s, enum hud_overlay o)
{
    if (s->overlay != o) {
        s->overlay = o;
        ui_changed(s);
    }
}

static void notice(struct session *s, const char *text, double now)
{
    snprintf(s->notice, sizeof s->notice, "%s", text);
    s->notice_until = now + notice_seconds;
    ui_changed(s);
}

/* The next look the terminal can show, after the current one (wrapping
 * round to the seed's); the HUD names it for a moment. */
static void cycle_look(struct session *s, double now)
{
    enum look best = caps_look(&s->caps);
    if (best > s->look_max)
        best = s->look_max;
    enum look l = s->style.look >= best ? LOOK_SEED : s->style.look + 1;
    s->style.look = l;
    s->term.caps = caps_encode(&s->caps, l);
    s->need_clear = true;
    char text[32];
    snprintf(text, sizeof text, "look: %s", look_name(l));
    notice(s, text, now);
}

/* A cursor position report: the UTF-8 probe's answer. */
static void got_position(struct session *s, const struct keys_event *e)
{
    if (s->state != SESSION_PROBING ||
        !caps_probe_answer(&s->probe, &s->caps, e->row, e->col))
        return;
    choose_style(s);
    s->state = SESSION_PLAYING;
}

/* What a key event means to the tracker of held keys. */
static enum hold_event hold_event_of(const struct session *s,
                                     const struct keys_event *e)
{
    if (!s->kitty) /* a byte: a first press or a repeat, the tracker sees */
        return HOLD_TYPED;
    return e->phase == KEYS_RELEASE ? HOLD_RELEASE
           : e->phase == KEYS_REPEAT ? HOLD_REPEAT
                                     : HOLD_PRESS;
}

static bool is_char(const struct keys_event *e, char lower)
{
    return e->key == KEYS_CHAR &&
           (e->ch == lower || e->ch == lower - 'a' + 'A');
}

/* One key that is not movement, in the current mode.  Returns the
 * SESSION_* bits it causes, with SESSION_KEYS when it did something (a
 * key that does nothing is no activity: a connection dribbling letters
 * is no player). */
static int key(struct session *s, struct world *w, const struct keys_event *e,
               double now)
{
    if (e->key == KEYS_CTRL && e->ch == 'c')
        return SESSION_KEYS | SESSION_QUIT; /* at once, in every mode */
    if (e->key == KEYS_CTRL && e->ch == 'z')
        return SESSION_SUSPEND; /* not the player's activity */
    if (s->overlay == HUD_OVERLAY_QUIT) {
        set_overlay(s, HUD_OVERLAY_NONE);
        return SESSION_KEYS | (is_char(e, 'y') ? SESSION_QUIT : 0);
    }
    if (e->key == KEYS_ESCAPE) {
        if (s->overlay == HUD_OVERLAY_NONE)
            return 0;
        set_overlay(s, HUD_OVERLAY_NONE);
        return SESSION_KEYS;
    }
    if ((e->key == KEYS_CTRL && e->ch == 'l') || is_char(e, 'r')) {
        s->need_clear = true;
    } else if (is_char(e, 'q')) {
        set_overlay(s, HUD_OVERLAY_QUIT);
    } else if (is_char(e, 'h') || (e->key == KEYS_CHAR && e->ch == '?')) {
        set_overlay(s, s->overlay == HUD_OVERLAY_HELP ? HUD_OVERLAY_NONE
                                                      : HUD_OVERLAY_HELP);
    } else if (e->key == KEYS_TAB) {
        set_overlay(s, s->overlay == HUD_OVERLAY_LIST ? HUD_OVERLAY_NONE
                                                      : HUD_OVERLAY_LIST);
    } else if (is_char(e, 'm')) {
        s->minimap = (enum hud_minimap)((s->minimap + 1) % HUD_MINIMAP_MODES);
        ui_changed(s);
    } else if (is_char(e, 'c')) {
        cycle_look(s, now);
    } else if (is_char(e, 'e')) {
        if (s->player >= 0)
            world_use(w, s->player);
    } else if (is_char(e, 'f') || (e->key == KEYS_CHAR && e->ch == ' ')) {
        if (s->player >= 0)
            game_fire(w, s->player);
    } else if (is_char(e, 't') || e->key == KEYS_ENTER) {
        set_overlay(s, HUD_OVERLAY_NONE);
        s->line_mode = SESSION_LINE_CHAT;
        lineedit_init(&s->line, SESSION_CHAT_MAX);
        ui_changed(s);
    } else {
        return 0;
    }
    return SESSION_KEYS;
}

/* The name prompt answered with `name` ("" for a made-up one): into the
 * world under it, unless the game refuses the name (the prompt stays,
 * saying why) or there is no room. */
static int name_given(struct session *s, struct world *w, const char *name)
{
    const char *why = NULL;
    if (name[0] && game_name_ok(w, name, -1, &why) < 0) {
        snprintf(s->line_error, sizeof s->line_error, "%s: %s", name, why);
        lineedit_clear(&s->line);
        return SESSION_KEYS;
    }
    if (session_join(s, w) < 0)
        return SESSION_KEYS | SESSION_FULL;
    if (name[0])
        game_set_name(w, s->player, name, NULL); /* checked just above */
    s->line_mode = SESSION_LINE_NONE;
    return SESSION_KEYS | SESSION_JOINED;
}

/* A chat line typed: sent, unless the player has sent SESSION_CHAT_BURST
 * lines in the last SESSION_CHAT_WINDOW seconds (then it is refused with
 * a note to this player alone). */
static int chat_given(struct session *s, const char *text, double now)
{
    if (!text[0] || strspn(text, " ") == strlen(text))
        return 0;
    double oldest = s->chat_at[s->chat_head];
    if (now - oldest < SESSION_CHAT_WINDOW) {
        char why[SESSION_NOTE_TEXT];
        snprintf(why, sizeof why,
                 "not sent: at most %d lines in %d s (wait %.0f s)",
                 SESSION_CHAT_BURST, SESSION_CHAT_WINDOW,
                 ceil(SESSION_CHAT_WINDOW - (now - oldest)));
        session_note(s, why, -1, 0, now + 4.0);
        return 0;
    }
    s->chat_at[s->chat_head] = now;
    s->chat_head = (s->chat_head + 1) % SESSION_CHAT_BURST;
    /* (the limit lets at most SESSION_CHAT_BURST through at once) */
    snprintf(s->chat[s->n_chat++], sizeof s->chat[0], "%.*s",
             SESSION_CHAT_MAX, text);
    return SESSION_CHAT;
}

/* A key while a line is being typed: the editor's (lineedit.h); Enter
 * gives the line, Escape takes it back.  Ctrl-C still quits. */
static int line_key(struct session *s, struct world *w,
                    const struct keys_event *e, double now)
{
    if (e->key == KEYS_CTRL && e->ch == 'c')
        return SESSION_KEYS | SESSION_QUIT;
    bool naming = s->line_mode == SESSION_LINE_NAME;
    switch (lineedit_key(&s->line, e)) {
    case LINEEDIT_CHANGED:
        ui_changed(s);
        return SESSION_KEYS;
    case LINEEDIT_SUBMIT: {
        char text[LINEEDIT_MAX + 1];
        snprintf(text, sizeof text, "%s", lineedit_text(&s->line));
        ui_changed(s);
        if (naming)
            return name_given(s, w, text);
        s->line_mode = SESSION_LINE_NONE;
        return SESSION_KEYS | chat_given(s, text, now);
    }
    case LINEEDIT_CANCEL:
        ui_changed(s);
        if (naming)
            return name_given(s, w, "");
        s->line_mode = SESSION_LINE_NONE;
        return SESSION_KEYS;
    default:
        return 0;
    }
}

/* One key event that is not movement, in whatever mode. */
static int any_key(struct session *s, struct world *w,
                   const struct keys_event *e, double now)
{
    return s->line_mode != SESSION_LINE_NONE ? line_key(s, w, e, now)
                                             : key(s, w, e, now);
}

int session_input(struct session *s, struct world *w, const unsigned char *in,
                  size_t n, double now)
{
    struct keys_event evs[SESSION_READ_MAX];
    int result = 0;
    bool moved = false;
    if (n > SESSION_READ_MAX)
        n = SESSION_READ_MAX;
    s->n_chat = 0;
    if (n > 0)
        s->last_input = now;

    size_t ne = keys_decode(&s->keys, in, n, evs, SESSION_READ_MAX, NULL);
    for (size_t i = 0; i < ne; i++) {
        const struct keys_event *e = &evs[i];
        if (e->kind == KEYS_EV_CPR) {
            got_position(s, e);
            continue;
        }
        if (e->kind == KEYS_EV_KITTY_FLAGS) {
            got_kitty(s);
            continue;
        }
        if (e->kind != KEYS_EV_KEY)
            continue;
        int c = s->line_mode == SESSION_LINE_NONE ? command_of(e) : -1;
        if (c >= 0 && s->overlay != HUD_OVERLAY_QUIT) {
            if (s->player >= 0)
                moved |= hold_key(&s->hold, (enum cmd)c,
                                  hold_event_of(s, e), now) == 0;
            if (e->phase != KEYS_RELEASE)
                result |= SESSION_KEYS;
            continue;
        }
        if (e->phase == KEYS_RELEASE)
            continue; /* a release is no key press */
        int r = any_key(s, w, e, now);
        result |= r;
        if (r & (SESSION_QUIT | SESSION_FULL))
            break; /* later keys no longer matter */
    }
    if (result & SESSION_KEYS)
        s->keys_pressed++;
    if (moved) {
        /* Without key releases the tracker says how long each key counts
         * as held, and the world lets it go by itself then. */
        struct player_input pi;
        hold_input(&s->hold, now, &pi);
        world_input(w, s->player, &pi);
    }
    return result;
}

size_t session_frame_max(int w, int h)
{
    return encode_max_bytes(w, h) + CAPS_PROBE_LEN + sizeof kitty_query +
           SESSION_CTL_MAX;
}

int session_tick(struct session *s, struct world *w, double now)
{
    s->n_chat = 0;
    if (!keys_pending(&s->keys) || now - s->last_input < escape_wait)
        return 0;
    struct keys_event e;
    if (keys_flush(&s->keys, &e, 1) == 0 || e.kind != KEYS_EV_KEY)
        return 0;
    return any_key(s, w, &e, now);
}

int session_restore(const struct session *s, struct buf *out)
{
    size_t before = out->len;
    struct term t = s->term;
    if ((s->kitty && buf_str(out, kitty_pop) < 0) ||
        (s->entered && encode_leave(&t, out) < 0)) {
        out->len = before;
        return -1;
    }
    return 0;
}

int session_suspend(struct session *s, struct buf *out)
{
    if (session_restore(s, out) < 0)
        return -1;
    encode_term_unknown(&s->term); /* whatever the shell does meanwhile */
    return 0;
}

void session_resume(struct session *s)
{
    if (!s->entered)
        return;
    s->entered = false;   /* the next frame enters and redraws all */
    s->need_clear = false;
    encode_term_unknown(&s->term);
    if (s->kitty)
        ctl_put(s, kitty_push);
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
           sprite_visible(env->ropts, &s->style, &s->cam, s->depth,
                          s->shown.w, s->shown.h, q->x, q->y);
}

/* Is the start due a step: enter and probe, or the end of the probe? */
static bool start_due(const struct session *s, const struct session_env *env)
{
    return (s->state == SESSION_WAITING && s->ready) ||
           (s->state == SESSION_PROBING && env->now - s->probe_at > probe_wait);
}

/* Can door number d of the map appear on the shown frame?  Its cell is
 * within the view depth and the field of view (a disc round the cell's
 * centre of half its diagonal, as a sprite of that size would be), or on
 * the minimap window.  Conservative: a door hidden behind a wall counts. */
static bool door_shows(const struct session *s, const struct session_env *env,
                       const struct minimap_window *mw, int d)
{
    const struct map *m = env->map;
    uint32_t c = m->doors[d];
    double x = m->x0 + (double)(c % (uint32_t)m->w) + 0.5;
    double y = m->y0 + (double)(c / (uint32_t)m->w) + 0.5;
    if (render_minimap_at(mw, x, y, NULL, NULL))
        return true;
    const double r = 0.7072; /* half a cell's diagonal, rounded up */
    const struct camera *cam = &s->cam;
    double rx = x - cam->x, ry = y - cam->y;
    double depth = rx * cam->dir_x + ry * cam->dir_y;
    if (depth < -r || depth > env->ropts->max_depth + r)
        return false;
    double side = rx * -cam->dir_y + ry * cam->dir_x;
    double tan_half = cam->tan_half;
    return fabs(side) <= (depth + r) * tan_half + r * sqrt(1 + tan_half *
                                                                  tan_half);
}

/* What player id's HUD shows of the game now (O(1): no rank). */
static void game_view(const struct world *w, int id, struct session_game *g)
{
    struct game_hud h;
    game_hud_own(w, id, &h);
    memset(g, 0, sizeof *g);
    g->score = h.score;
    g->deaths = h.deaths;
    g->aim = h.dead                       ? HUD_AIM_NONE
             : h.flash                    ? HUD_AIM_FLASH
             : h.mark == GAME_MARK_HIT    ? HUD_AIM_HIT
             : h.mark == GAME_MARK_MISS   ? HUD_AIM_MISS
                                          : HUD_AIM_PLAIN;
    g->dead = h.dead;
    if (h.dead) {
        memcpy(g->shot_by, h.shot_by, sizeof g->shot_by);
        g->dead_left = h.dead_left;
    }
    g->protect = h.protect;
    g->protect_left = h.protect ? h.protect_left : 0;
    g->intermission = h.intermission;
    int left = h.round_left;
    if (h.intermission) {
        g->next_round = left;
        g->ntop = h.ntop;
        memcpy(g->top, h.top, sizeof g->top);
        snprintf(g->round, sizeof g->round, "R%d", h.round);
    } else if (left > 60) { /* whole minutes: a clock that ticks every */
        snprintf(g->round, sizeof g->round, "R%d %dm", h.round, /* second */
                 (left + 59) / 60); /* would cost every idle viewer bytes */
    } else if (left > 10) {
        snprintf(g->round, sizeof g->round, "R%d <1m", h.round);
    } else if (left >= 0) {
        snprintf(g->round, sizeof g->round, "R%d %ds", h.round, left);
    }
}

/* When the first of the notes goes (INFINITY: none). */
static double notes_until(const struct session *s, double now)
{
    double u = INFINITY;
    for (int i = 0; i < s->n_notes; i++)
        if (s->notes[i].until > now && s->notes[i].until < u)
            u = s->notes[i].until;
    return u;
}

bool session_dirty(const struct session *s, const struct session_env *env)
{
    const struct world *w = env->world;
    const struct player *me = world_player(w, s->player);
    if (!me && s->line_mode != SESSION_LINE_NAME)
        return false;
    if (s->state != SESSION_PLAYING)
        return start_due(s, env);
    if (!s->rendered || s->need_clear || !s->entered || s->ctl_len > 0 ||
        s->ui_seq != s->key.ui_seq)
        return true;
    if (!me)
        return false; /* the name prompt shows nothing else */
    if (me->x != s->key.x || me->y != s->key.y ||
        me->heading != s->key.heading ||
        env->message_seq != s->key.message_seq ||
        env->roster_seq != s->key.roster_seq ||
        s->hud_seq != s->key.hud_seq ||
        (s->key.notice && env->now >= s->notice_until) ||
        env->now >= s->key.notes_until)
        return true;
    struct session_game g;
    game_view(w, s->player, &g);
    if (memcmp(&g, &s->game, sizeof g) != 0)
        return true;
    if (s->too_small)
        return false; /* it shows nothing of the world */
    /* Other players matter only if they moved since the shown frame was
     * made (turning does not count: a figure faces every viewer).  One on
     * the shown frame that left or moved needs a new frame. */
    for (int k = 0; k < s->n_drawn; k++) {
        const struct player *q = &w->players[s->drawn[k]];
        if (!q->active || q->walked > s->key.tick)
            return true;
    }
    struct minimap_window mw;
    render_minimap_window(s->shown.w, s->shown.h, s->minimap, me->x, me->y,
                          &mw);
    /* A door that moved, where the view or the minimap can show it. */
    if (w->doors_changed > s->key.tick)
        for (int d = 0; d < env->map->door_count; d++)
            if (w->doors[d].changed > s->key.tick && door_shows(s, env, &mw, d))
                return true;
    /* So does one that moved to where the view can show it: it is among
     * the players near enough to be drawn at all, those a render looks at,
     * so that players far away cost nothing here either. */
    int n = render_others(env->ropts, w, s->player, s->shown.w, s->shown.h,
                          s->minimap, me->x, me->y, env->sprites);
    for (int k = 0; k < n; k++) {
        const struct player *q = &w->players[env->sprites[k].id];
        if (q->walked > s->key.tick && shows(s, env, &mw, q))
            return true;
    }
    return false;
}

/* The nearest other player: its slot and distance, -1 if alone.  Looks in
 * growing squares of the world's near grid, so a crowd costs little. */
static int nearest(const struct world *w, int self, double x, double y,
                   double *dist)
{
    for (double r = 8; r < 4 * MAP_SIDE_MAX; r *= 2) {
        struct world_near it;
        world_near_begin(w, x, y, r, &it);
        int best = -1;
        double bd = INFINITY;
        for (int id; (id = world_near_next(&it)) >= 0;) {
            if (id == self)
                continue;
            const struct player *q = &w->players[id];
            double d = hypot(q->x - x, q->y - y);
            if (d < bd) {
                bd = d;
                best = id;
            }
        }
        /* a player found within r on both axes is the nearest only if
         * nobody outside the square could be nearer: within r of the
         * centre */
        if (best >= 0 && bd <= r) {
            *dist = bd;
            return best;
        }
        if (w->count <= 1)
            break;
    }
    return -1;
}

void session_sent(struct session *s, double now)
{
    if (!s->counts)
        return;
    s->sent_at[s->sent_head] = now;
    s->sent_head = (s->sent_head + 1) % SESSION_FPS_RING;
    if (s->sent_n < SESSION_FPS_RING)
        s->sent_n++;
}

double session_fps(const struct session *s, double now)
{
    int n = 0;
    double oldest = now;
    for (int i = 0; i < s->sent_n; i++) {
        int k = (s->sent_head - 1 - i + SESSION_FPS_RING) % SESSION_FPS_RING;
        if (now - s->sent_at[k] > 1.0)
            break;
        oldest = s->sent_at[k];
        n++;
    }
    if (n == SESSION_FPS_RING && now > oldest) /* more than the ring holds */
        return (n - 1) / (now - oldest);
    return n;
}

void session_refresh(struct session *s, const struct session_env *env,
                     double rtt_ms)
{
    /* FPS settles at 0 when nothing moves, so a change of it is worth a
     * frame; the round trip wanders all the time and only rides along on
     * frames made for other reasons (else an idle screen would never be
     * left alone). */
    double f = floor(session_fps(s, env->now) + 0.5);
    s->rtt_ms = rtt_ms < 0 ? -1 : floor(rtt_ms + 0.5);
    if (f != s->fps) {
        s->fps = f;
        s->hud_seq++;
    }
    const struct world *w = env->world;
    const struct player *me = world_player(w, s->player);
    if (!me)
        return;
    double d = 0;
    int id = s->n_drawn == 0 ? nearest(w, s->player, me->x, me->y, &d) : -1;
    bool on = id >= 0;
    int dist = 0, bearing = 0;
    if (on) {
        const struct player *q = &w->players[id];
        double hd = angle_degrees(me->heading);
        double to = atan2(q->y - me->y, q->x - me->x) * degrees_per_radian;
        double rel = fmod(to - hd + 720.0, 360.0);
        bearing = (int)floor(rel / 45.0 + 0.5) % 8;
        dist = (int)floor(d + 0.5);
    }
    if (on != s->pointer.on ||
        (on && (id != s->pointer.id || dist != s->pointer.dist ||
                bearing != s->pointer.bearing))) {
        s->pointer.on = on;
        s->pointer.id = id;
        s->pointer.dist = dist;
        s->pointer.bearing = bearing;
        s->hud_seq++;
    }
}

/* The start: enter, then the probe or straight to play; a probe that
 * timed out means no UTF-8.  Appends to out (room checked by the caller).
 * Returns true when the first frame may follow now. */
static bool start(struct session *s, const struct session_env *env,
                  struct buf *out)
{
    if (s->state == SESSION_PROBING) {
        if (env->now - s->probe_at <= probe_wait)
            return false;
        s->caps.utf8 = CAPS_UTF8_NO;
        choose_style(s);
        s->state = SESSION_PLAYING;
        return true;
    }
    if (!s->ready)
        return false;
    if (!s->entered) {
        encode_enter(&s->term, out);
        frame_fill(&s->shown, blank);
        s->entered = true;
    }
    if (caps_look(&s->caps) >= LOOK_256)
        buf_str(out, kitty_query); /* answered by terminals that have it */
    if (wants_probe(s)) {
        caps_probe_start(&s->probe, out);
        /* The probe moved the cursor and left a glyph on row 2: the
         * first frame starts with a clear. */
        encode_term_unknown(&s->term);
        s->need_clear = true;
        s->probe_at = env->now;
        s->state = SESSION_PROBING;
        return false;
    }
    s->state = SESSION_PLAYING;
    return true;
}

/* The frame of a window below the minimum: what it needs, centred, in
 * words wrapped to the width (a 15-column window cannot hold the line:
 * "window too" / "small: 15x8," / "need 20x10"); a word wider than the
 * window is clipped, and lines below the last row are lost. */
static void too_small_frame(const struct session *s, struct frame *f)
{
    char text[64];
    snprintf(text, sizeof text, "window too small: %dx%d, need %dx%d",
             s->win_w, s->win_h, SESSION_W_MIN, SESSION_H_MIN);
    frame_fill(f, blank);
    int w = f->w;
    /* lines[i]: the start and length of line i in text */
    int start[sizeof text], len[sizeof text], n = 0;
    for (int i = 0; text[i];) {
        int k = i, end = i; /* end: after the last word that fits */
        while (text[k]) {
            int e = k;
            while (text[e] && text[e] != ' ')
                e++;
            if (e - i > w && end > i)
                break;
            end = e;
            k = text[e] ? e + 1 : e;
        }
        start[n] = i;
        len[n++] = end - i;
        i = text[end] ? end + 1 : end;
    }
    int y = n < f->h ? (f->h - n) / 2 : 0;
    for (int l = 0; l < n; l++) {
        char line[sizeof text];
        snprintf(line, sizeof line, "%.*s", len[l], text + start[l]);
        int x = len[l] < w ? (w - len[l]) / 2 : 0;
        frame_text(f, x, y + l, line, 0, COLOR_DEFAULT, COLOR_DEFAULT);
    }
}

/* The players online for the Tab list, best first (game_ranking()). */
static int list_players(const struct session *s, const struct world *w,
                        double now_tick_seconds, struct hud_entry *out,
                        int cap)
{
    enum { LIST_MAX = 40 };
    int ids[LIST_MAX];
    const struct player *me = world_player(w, s->player);
    int n = game_ranking(w, ids, cap < LIST_MAX ? cap : LIST_MAX);
    for (int k = 0; k < n; k++) {
        int i = ids[k];
        const struct player *q = &w->players[i];
        const struct game_player *gp = game_player(w, i);
        double rel = 0, d = -1;
        if (i != s->player) {
            d = hypot(q->x - me->x, q->y - me->y);
            double to = atan2(q->y - me->y, q->x - me->x) * degrees_per_radian;
            rel = fmod(to - angle_degrees(me->heading) + 720.0, 360.0);
        }
        out[k] = (struct hud_entry){
            .letter = q->letter, .colour = i, .name = gp->name, .dist = d,
            .bearing = rel,
            .seconds = now_tick_seconds - (double)q->joined / w->cfg.tick_hz,
            .score = gp->score, .hits = gp->hits, .deaths = gp->deaths,
        };
    }
    return n;
}

/* The game's part of the HUD from view g (texts in buf). */
static void game_hud_parts(const struct session_game *g, struct hud *hud,
                           char score[2][32], char status[32],
                           char banner[][48], const char **lines)
{
    snprintf(score[0], 32, "Score=%d", g->score);
    snprintf(score[1], 32, "Deaths=%d", g->deaths);
    hud->score = score[0];
    hud->deaths = score[1];
    hud->round = g->round[0] ? g->round : NULL;
    hud->aim = (enum hud_aim)g->aim;
    if (g->protect) {
        snprintf(status, 32, "protected %ds", g->protect_left);
        hud->status = status;
    }
    int n = 0;
    if (g->intermission) {
        snprintf(banner[n++], 48, "Round %s is over", g->round + 1);
        banner[n++][0] = 0;
        for (int k = 0; k < g->ntop; k++)
            snprintf(banner[n++], 48, "%d. %-16s %3d", k + 1, g->top[k].name,
                     g->top[k].score);
        banner[n++][0] = 0;
        snprintf(banner[n++], 48, "next round in %d s", g->next_round);
    } else if (g->dead) {
        snprintf(banner[n++], 48, "Hit by %s", g->shot_by);
        snprintf(banner[n++], 48, "back in %d s", g->dead_left);
    }
    for (int k = 0; k < n; k++)
        lines[k] = banner[k];
    hud->banner = lines;
    hud->n_banner = n;
}

/* The world as player s sees it, HUD and all, into f (its depth buffer
 * into s->depth).  Returns the sprites considered (in env->sprites). */
static int draw_game(struct session *s, const struct session_env *env,
                     bool notice_on, struct frame *f)
{
    enum { LIST_MAX = 40, BANNER_MAX = 4 + GAME_TOP };
    const struct world *w = env->world;
    struct hud_entry list[LIST_MAX];
    struct hud_message msgs[SESSION_STACK + SESSION_NOTES];
    int nm = 0;
    for (int i = 0; i < env->n_messages && nm < SESSION_STACK; i++)
        msgs[nm++] = env->messages[i];
    for (int i = 0; i < s->n_notes; i++)
        if (s->notes[i].until > env->now)
            msgs[nm++] = (struct hud_message){s->notes[i].text,
                                              s->notes[i].colour,
                                              s->notes[i].name_len};
    struct hud hud = {
        .fps = s->fps, .online = env->online, .rtt_ms = s->rtt_ms,
        .messages = msgs, .n_messages = nm,
        .hints = hints, .n_hints = (int)(sizeof hints / sizeof hints[0]),
        .minimap = s->minimap, .overlay = s->overlay,
        .help_lines = help_lines,
        .n_help_lines = (int)(sizeof help_lines / sizeof help_lines[0]),
        .notice = notice_on ? s->notice : NULL,
    };
    char score[2][32], status[32], banner[BANNER_MAX][48];
    const char *lines[BANNER_MAX];
    game_hud_parts(&s->game, &hud, score, status, banner, lines);
    if (s->line_mode == SESSION_LINE_CHAT) {
        hud.line_label = "Say: ";
        hud.line_text = lineedit_text(&s->line);
    }
    if (s->overlay == HUD_OVERLAY_LIST)
        hud.n_list = list_players(s, w, (double)w->tick / w->cfg.tick_hz,
                                  list, LIST_MAX);
    hud.list = list;
    if (s->pointer.on && world_player(w, s->pointer.id)) {
        const struct player *q = world_player(w, s->pointer.id);
        hud.pointer = true;
        hud.pointer_letter = q->letter;
        hud.pointer_colour = s->pointer.id;
        hud.pointer_dist = s->pointer.dist;
        hud.pointer_bearing = s->pointer.bearing * 45.0;
    }
    return render_player(env->ropts, &s->style, env->map, w, s->player, &hud,
                         env->sprites, &s->cam, env->scratch->cols, s->depth,
                         f);
}

/* The name prompt, into f. */
static void draw_prompt(const struct session *s,
                        const struct session_env *env, struct frame *f)
{
    enum { N = sizeof prompt_lines / sizeof prompt_lines[0] };
    const char *lines[N + 1];
    int n = 0;
    for (int i = 0; i < N; i++)
        lines[n++] = prompt_lines[i];
    if (s->line_error[0])
        lines[n++] = s->line_error;
    render_prompt(env->ropts, &s->style, lines, n, "Name: ",
                  lineedit_text(&s->line), f);
}

int session_frame(struct session *s, const struct session_env *env,
                  struct buf *out)
{
    const struct world *w = env->world;
    const struct player *me = world_player(w, s->player);
    if ((!me && s->line_mode != SESSION_LINE_NAME) ||
        buf_room(out) < session_frame_max(s->shown.w, s->shown.h))
        return -1;
    if (s->state != SESSION_PLAYING && !start(s, env, out))
        return 0;
    bool notice_on = s->notice[0] && env->now < s->notice_until;
    struct session_game g = {0};
    if (me)
        game_view(w, s->player, &g);
    /* Made only because refreshed HUD values changed?  (Other players
     * moving in the same tick are not looked at again: such a frame then
     * goes uncounted, a rare and harmless undercount.) */
    s->counts = !(me && s->hud_seq != s->key.hud_seq && s->rendered &&
                  !s->need_clear && me->x == s->key.x && me->y == s->key.y &&
                  me->heading == s->key.heading &&
                  env->message_seq == s->key.message_seq &&
                  env->roster_seq == s->key.roster_seq &&
                  s->ui_seq == s->key.ui_seq &&
                  notice_on == s->key.notice &&
                  memcmp(&g, &s->game, sizeof g) == 0);
    s->game = g;
    /* Drawn in the thread's scratch, at the shown frame's size (its cells
     * have room for the largest). */
    struct frame *next = &env->scratch->frame;
    next->w = s->shown.w;
    next->h = s->shown.h;
    int n = 0;
    if (s->too_small)
        too_small_frame(s, next);
    else if (!me)
        draw_prompt(s, env, next);
    else
        n = draw_game(s, env, notice_on, next);
    /* Out of memory for the list, the frame is simply made again next
     * time (rendered stays false). */
    bool listed = reserve_drawn(s, n) == 0;
    s->n_drawn = 0;
    for (int i = 0; listed && i < n; i++)
        if (env->sprites[i].drawn || env->sprites[i].on_minimap)
            s->drawn[s->n_drawn++] = env->sprites[i].id;
    s->renders++;

    if (me) {
        s->key.x = me->x;
        s->key.y = me->y;
        s->key.heading = me->heading;
    }
    s->key.message_seq = env->message_seq;
    s->key.roster_seq = env->roster_seq;
    s->key.ui_seq = s->ui_seq;
    s->key.hud_seq = s->hud_seq;
    s->key.notice = notice_on;
    s->key.notes_until = notes_until(s, env->now);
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
    /* After the enter: the kitty keyboard protocol keeps one stack of
     * flags per screen, so a push must reach the alternate screen (the one
     * the pop at the end leaves from). */
    if (s->ctl_len > 0 && buf_put(out, s->ctl, s->ctl_len) == 0)
        s->ctl_len = 0;
    encode_diff(&s->term, &s->shown, next, out);
    frame_copy(&s->shown, next);
    return 0;
}

int session_scratch_init(struct session_scratch *sc)
{
    sc->cols = malloc(SESSION_W_MAX * sizeof *sc->cols);
    if (!sc->cols || frame_init(&sc->frame, SESSION_W_MAX, SESSION_H_MAX) < 0) {
        free(sc->cols);
        *sc = (struct session_scratch){0};
        return -2;
    }
    return 0;
}

void session_scratch_free(struct session_scratch *sc)
{
    frame_free(&sc->frame);
    free(sc->cols);
    *sc = (struct session_scratch){0};
}

int session_goodbye(struct session *s, const char *line, struct buf *out)
{
    size_t before = out->len;
    if (session_restore(s, out) < 0 || buf_str(out, line) < 0 ||
        buf_str(out, "\r\n") < 0) {
        out->len = before;
        return -1;
    }
    return 0;
}

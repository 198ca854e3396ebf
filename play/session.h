/*
 * session.h - one player's screen and keys, wired to no transport.
 *
 * A session turns the keys a player types into world commands (through the
 * key decoder) and, when asked, turns the world into the bytes that bring
 * the player's screen up to date (render in the player's look, diff
 * against what the screen shows, encode).  It never touches a socket, a
 * terminal or a clock: the front end (the server for a telnet or SSH
 * client, the local program for its own terminal) passes in the bytes the
 * player typed (telnet already stripped), the window size, what the
 * terminal said about itself, and the time, and sends what comes out.  So
 * both front ends play the same game, and tests drive it directly.  The
 * rule "latest frame wins" stays in one place: the front end asks for a
 * frame only when the previous one has left.
 *
 * A session starts outside the world (a connection is a player only once
 * the client has sent something: see session_join()) and in the seed look.
 * Its first frame waits until the front end calls session_ready(): the
 * window size and terminal type have arrived (or did not in time).  If the
 * terminal may take UTF-8 and the look wants it, the first output probes it
 * (caps.h), and the first frame waits for the answer a moment longer.
 *
 * What a frame depends on (docs/architecture.md): the viewer's pose, frame
 * size and look, the HUD text (players online, the message line), and the
 * other players the view can show (on the minimap window, or as a sprite
 * in the 3D view).  session_dirty() re-renders only when one of these
 * changed.
 *
 * Memory: session_open() allocates the shown frame and the depth buffer,
 * session_frame() the list of the players drawn; session_close() frees
 * them.  The frame being drawn is the thread's (struct session_scratch).  The caller owns the struct session.
 */
#ifndef W3D_SESSION_H
#define W3D_SESSION_H

#include <stdbool.h>
#include <stdint.h>

#include "buf.h"
#include "caps.h"
#include "encode.h"
#include "keys.h"
#include "w3d/frame.h"
#include "w3d/hold.h"
#include "lineedit.h"
#include "w3d/game.h"
#include "w3d/look.h"
#include "w3d/render.h"
#include "w3d/world.h"

enum {
    /* A client's frame follows its window size, clamped to these. */
    SESSION_W_MIN = 20,
    SESSION_H_MIN = 10,
    SESSION_W_MAX = 400,
    SESSION_H_MAX = 200,
    SESSION_W_DEFAULT = 80, /* until the size is known */
    SESSION_H_DEFAULT = 24,
    /* Bytes one session_input() may take. */
    SESSION_READ_MAX = 4096,
    /* Bytes of terminal control (the kitty keyboard protocol's push) that
     * may wait for the next frame. */
    SESSION_CTL_MAX = 16,
    /* Send times kept for the FPS figure. */
    SESSION_FPS_RING = 64,
    /* Chat: at most SESSION_CHAT_BURST lines in SESSION_CHAT_WINDOW s. */
    SESSION_CHAT_BURST = 5,
    SESSION_CHAT_WINDOW = 10,
    SESSION_CHAT_MAX = 100, /* characters of one line */
    SESSION_NOTES = 6,      /* lines for this player alone at once */
    SESSION_STACK = 8,      /* lines of the shared stack shown at most */
    SESSION_NOTE_TEXT = 160
};

/* What every session sees alike during one tick. */
struct session_env {
    struct world *world;
    const struct map *map;
    const struct render_opts *ropts;
    const struct hud_message *messages; /* the message stack, oldest first */
    int n_messages;
    unsigned message_seq; /* changes whenever the stack does */
    int online;           /* players online, as shown (the front end may
                           * update it at most once a second) */
    unsigned roster_seq;  /* changes whenever online does */
    struct sprite *sprites; /* scratch for render_player() and
                             * session_dirty(): one per world slot, shared
                             * by the sessions of one thread */
    struct session_scratch *scratch; /* where session_frame() draws: one
                             * per thread, shared by its sessions */
    double now;           /* the front end's clock, seconds */
};

/* What session_frame() draws a frame in before it is encoded against the
 * shown one: a frame's cells and columns at the largest size, kept by the
 * front end once per thread, so that a session holds one frame (what its
 * client shows) and the depth buffer, not two frames and the columns
 * (docs/architecture.md, "Memory"). */
struct session_scratch {
    struct frame frame;   /* cells for SESSION_W_MAX x SESSION_H_MAX */
    struct column *cols;  /* SESSION_W_MAX entries */
};

/* Allocate or free a scratch.  session_scratch_init() returns 0, or -2 if
 * memory ran out (then nothing is held). */
int session_scratch_init(struct session_scratch *sc);
void session_scratch_free(struct session_scratch *sc);

/* Result bits of session_input(). */
enum {
    SESSION_QUIT = 1u << 1,   /* the player pressed Q */
    SESSION_KEYS = 1u << 2,   /* at least one key was pressed */
    SESSION_SUSPEND = 1u << 3, /* the player pressed Ctrl-Z: a front end
                                * with job control (the local program)
                                * suspends; the server ignores it */
    SESSION_JOINED = 1u << 4,  /* the name prompt was answered: the player
                                * is in the world now, with its name */
    SESSION_FULL = 1u << 5,    /* ... or could not get in: no room */
    SESSION_CHAT = 1u << 6     /* chat lines were sent: session_chats() */
};

/* What a line being typed is for. */
enum session_line { SESSION_LINE_NONE, SESSION_LINE_NAME, SESSION_LINE_CHAT };

/* What the HUD shows of the game, as the dirty check compares it. */
struct session_game {
    int score, deaths;
    unsigned char aim;       /* enum hud_aim */
    bool dead, protect, intermission;
    char shot_by[NAME_SIZE];
    int dead_left, protect_left, next_round;
    char round[16];          /* "R2 4m", "" when rounds never end */
    int ntop;
    struct game_top top[GAME_TOP];
};

/* A line on the message stack for this player alone (a refusal, the chat
 * a new player missed). */
struct session_note {
    char text[SESSION_NOTE_TEXT];
    int colour, name_len;    /* as struct hud_message */
    double until;
};

/* Where a session is in its start. */
enum session_state {
    SESSION_WAITING, /* for the terminal's size and type */
    SESSION_PROBING, /* UTF-8 probe sent, waiting for its answer */
    SESSION_PLAYING
};

struct session {
    struct keys keys;
    struct hold hold;     /* which movement keys are held */
    bool kitty;           /* the terminal reports key releases (kitty
                           * keyboard protocol, pushed by us) */
    double last_input;    /* when bytes last came */
    unsigned char ctl[SESSION_CTL_MAX]; /* control bytes for the next */
    size_t ctl_len;       /* session_frame() */
    struct term term;
    struct caps caps;     /* what the terminal said it shows */
    struct caps_probe probe;
    enum look look_max;   /* the best look the front end allows */
    struct style style;   /* the look its frames are drawn in */
    enum session_state state;
    bool ready;           /* session_ready() was called */
    /* What the player sees besides the world (the HUD's state). */
    enum hud_minimap minimap;
    enum hud_overlay overlay;
    char notice[32];      /* a note for a moment ("look: 256"), or "" */
    double notice_until;
    unsigned ui_seq;      /* changes whenever any of these does */
    unsigned hud_seq;     /* changes when session_refresh() changed what
                           * the HUD shows */
    bool counts;          /* the last frame showed more than refreshed HUD
                           * values (session_sent()) */
    double sent_at[SESSION_FPS_RING]; /* when counted frames were sent */
    int sent_head, sent_n;
    bool too_small;       /* the window is below the minimum */
    int win_w, win_h;     /* the window's size as the terminal said */
    double fps, rtt_ms;   /* shown on the stats line (session_refresh()) */
    struct {              /* the pointer to the nearest player, shown when
                           * none is in sight (session_refresh()) */
        bool on;
        int id;           /* its slot */
        int dist;         /* map units, rounded */
        int bearing;      /* eighths of a turn, 0 ahead, clockwise */
    } pointer;
    double probe_at;      /* when the probe went out */
    int player;           /* world slot, -1 until session_join() */
    enum session_line line_mode; /* a line being typed, and which */
    struct lineedit line;
    char line_error[64];  /* why the name typed was refused, or "" */
    double chat_at[SESSION_CHAT_BURST]; /* when the last lines were sent */
    int chat_head;
    char chat[SESSION_CHAT_BURST][SESSION_CHAT_MAX + 1]; /* the lines sent
                          * by the last session_input() or session_tick()
                          * (SESSION_CHAT): as many as the limit lets
                          * through at once */
    int n_chat;
    struct session_note notes[SESSION_NOTES]; /* oldest first */
    int n_notes;
    struct session_game game; /* the shown frame's */
    struct frame shown;   /* what the client's screen shows */
    double *depth;        /* shown.w entries: the shown view's depth
                           * buffer (render_depth()) */
    int *drawn;           /* the player slots on the shown frame (as a */
    int n_drawn, drawn_cap; /* sprite or on the minimap), n_drawn of them */
    bool need_clear;      /* the screen must be cleared and redrawn */
    bool entered;         /* the enter sequence went out */
    bool rendered;        /* `key`, `cam` and `drawn` describe the shown
                           * frame */
    struct camera cam;    /* the shown frame's camera; with `depth`, it
                           * says what the view can show */
    struct {              /* what the shown frame was made from */
        double x, y;
        int heading;
        unsigned message_seq, roster_seq, ui_seq, hud_seq;
        double notes_until; /* the first of its notes to go */
        bool notice;      /* a notice was on it */
        uint64_t tick;    /* world tick it was made in */
    } key;
    uint64_t renders;     /* frames rendered */
    uint64_t keys_pressed;
};

/* Set up a session at 80x24 in the seed look, outside the world; looks up
 * to look_max may be chosen.  Returns 0, or -2 if memory ran out (nothing
 * held). */
int session_open(struct session *s, enum look look_max);

/* Become a player: join world w (game_join(): a bot gives up its place
 * when the world is full), under the name the game makes up.  Returns 0
 * (also when already a player), or -1 if there is no room. */
int session_join(struct session *s, struct world *w);

/* Ask the player's name first, with `suggest` (or NULL) typed in already
 * for the player to keep or change: the frames show a prompt, and the
 * world is joined when it is answered (session_input() then returns
 * SESSION_JOINED, or SESSION_FULL when there is no room). */
void session_ask_name(struct session *s, const char *suggest);

/* The chat lines that SESSION_CHAT says the last session_input() or
 * session_tick() sent (one read may hold several), and line i of them,
 * oldest first: printable ASCII, at most SESSION_CHAT_MAX characters. */
static inline int session_chats(const struct session *s)
{
    return s->n_chat;
}
static inline const char *session_chat(const struct session *s, int i)
{
    return s->chat[i];
}

/* Show a line to this player alone until `until` (the front end's clock)
 * on the message stack: colour and name_len as struct hud_message. */
void session_note(struct session *s, const char *text, int colour,
                  int name_len, double until);

/* True once the player is in the world or is being asked its name: the
 * session then has frames to show. */
static inline bool session_started(const struct session *s)
{
    return s->player >= 0 || s->line_mode == SESSION_LINE_NAME;
}

/* True once session_join() succeeded. */
static inline bool session_joined(const struct session *s)
{
    return s->player >= 0;
}

/* Leave the world (if joined) and free what session_open() allocated. */
void session_close(struct session *s, struct world *w);

/* The window is w x h: the frame follows it, clamped to the limits
 * above.  Returns 1 if the frame size changed (the screen is cleared and
 * redrawn next frame), 0 if not, -2 if memory ran out (the old size
 * stays). */
int session_resize(struct session *s, int w, int h);

/* What the terminal says it shows (from its names or the environment):
 * the look becomes the best of c up to look_max. */
void session_terminal(struct session *s, const struct caps *c);

/* The front end has what it will get from the terminal (size, type), or
 * waited long enough: the session may start (probe, then play). */
void session_ready(struct session *s);

/*
 * Feed n bytes the player typed (telnet already stripped; n <=
 * SESSION_READ_MAX), at time now.  Keys become world commands (once
 * joined).  Returns the SESSION_* bits.
 */
int session_input(struct session *s, struct world *w, const unsigned char *in,
                  size_t n, double now);

/*
 * At most once a second: the HUD's values that change by themselves: the
 * frames per second delivered (fps) and the round trip (rtt_ms, negative
 * if unknown), and the pointer to the nearest player (shown while no
 * other player is on the shown frame).  The next frame comes only if what
 * is shown changes.
 */
void session_refresh(struct session *s, const struct session_env *env,
                     double rtt_ms);

/*
 * The front end wrote the last frame session_frame() made out in full, at
 * time now.  It counts for the FPS figure if it showed more than the
 * refreshed figures themselves (else a frame that only updates the FPS
 * figure would keep it from ever settling).
 */
void session_sent(struct session *s, double now);

/* Frames per second sent in full over the last second. */
double session_fps(const struct session *s, double now);

/*
 * Once per tick, before the world steps: a lone Escape the decoder holds
 * (ESC also starts every escape sequence) counts once input has paused.
 * Returns the SESSION_* bits, as session_input().
 */
int session_tick(struct session *s, struct world *w, double now);

/*
 * The local program's Ctrl-Z: append what gives the terminal back (as
 * session_goodbye() does, without a line); after session_resume() the next
 * frame enters the game screen again and redraws it whole.  Returns 0 or
 * -1 (no room).
 */
int session_suspend(struct session *s, struct buf *out);
void session_resume(struct session *s);

/* What session_goodbye() would send before its line: the bytes a front end
 * keeps ready to restore the terminal from a signal handler.  Returns 0 or
 * -1 (no room). */
int session_restore(const struct session *s, struct buf *out);

/* The most bytes one session_frame() of a w x h session appends: a frame
 * (encode_max_bytes()) and the start's probes and control bytes. */
size_t session_frame_max(int w, int h);

/* The current frame size. */
static inline int session_w(const struct session *s) { return s->shown.w; }
static inline int session_h(const struct session *s) { return s->shown.h; }

/* True when session_frame() has something to do: the start (enter, probe)
 * is due, or something the client's frame depends on has changed since
 * the shown frame was made. */
bool session_dirty(const struct session *s, const struct session_env *env);

/*
 * Append to out what brings the client's screen up to date: during the
 * start, the enter sequence and the UTF-8 probe; then the next frame,
 * rendered and encoded as the difference to the shown frame (a clear
 * first, after a resize, a look change or the redraw key).  Appends nothing
 * when the frames are equal or the start is still waiting.  out must have
 * session_frame_max(w, h) bytes free.  Returns 0, or -1 if out lacked room
 * or the session has not joined (nothing appended).
 */
int session_frame(struct session *s, const struct session_env *env,
                  struct buf *out);

/*
 * Append what ends the session on the client: the terminal restored
 * (attributes reset, cursor shown, alternate screen left) once it was
 * entered, then `line` and CR LF.  Returns 0 or -1 (no room).  The line
 * must be ASCII; a telnet front end escapes 0xFF bytes itself if any.
 */
int session_goodbye(struct session *s, const char *line, struct buf *out);

#endif

/*
 * session.h - one player's connection, everything but the socket.
 *
 * A session turns the bytes a client sends into world commands (through the
 * telnet parser and the key decoder) and, when asked, turns the world into
 * the bytes that bring the client's screen up to date (render, then diff
 * against what the screen shows, then encode).  It never touches a socket or
 * a clock: the server passes in bytes, the time and the HUD facts, and sends
 * what comes out.  That keeps it testable, and keeps the rule "latest frame
 * wins" in one place: the server only asks for a frame when the previous one
 * has left.
 *
 * What a frame depends on (docs/architecture.md): the viewer's pose and
 * frame size, the HUD text (players online, the message line), and the other
 * players the view can show (on the minimap window, or as a sprite in the 3D
 * view).  session_dirty() re-renders only when one of these changed.
 *
 * Memory: session_open() allocates the two frames and the column array,
 * session_frame() the list of the players drawn; session_close() frees
 * them.  The caller owns
 * the struct session.
 */
#ifndef W3D_SESSION_H
#define W3D_SESSION_H

#include <stdbool.h>
#include <stdint.h>

#include "buf.h"
#include "encode.h"
#include "keys.h"
#include "telnet.h"
#include "w3d/frame.h"
#include "w3d/hold.h"
#include "w3d/render.h"
#include "w3d/world.h"

enum {
    /* A client's frame follows its window size, clamped to these. */
    SESSION_W_MIN = 20,
    SESSION_H_MIN = 10,
    SESSION_W_MAX = 400,
    SESSION_H_MAX = 200,
    /* Bytes one read may bring in; input buffers are sized by it. */
    SESSION_READ_MAX = 4096
};

/* What every session sees alike during one tick. */
struct session_env {
    struct world *world;
    const struct map *map;
    const struct render_opts *ropts;
    const char *message;  /* the message line ("B joined"), or NULL */
    unsigned message_seq; /* changes whenever message does */
    unsigned roster_seq;  /* changes whenever a player joins or leaves */
    struct sprite *sprites; /* scratch for render_player() and
                             * session_dirty(): one per world slot, shared
                             * by all sessions (one thread) */
};

/* Result bits of session_input(). */
enum {
    SESSION_RESIZED = 1u << 0, /* the frame size changed: see session_w() */
    SESSION_QUIT = 1u << 1,    /* the player pressed Q */
    SESSION_KEYS = 1u << 2     /* at least one key was pressed */
};

struct session {
    struct telnet tn;
    struct keys keys;
    struct hold hold;     /* which movement keys are held */
    struct term term;
    int player;           /* world slot */
    struct frame shown;   /* what the client's screen shows */
    struct frame next;    /* where the next frame is drawn */
    struct column *cols;  /* next.w entries */
    int *drawn;           /* the player slots on the shown frame (as a */
    int n_drawn, drawn_cap; /* sprite or on the minimap), n_drawn of them */
    bool size_known;      /* a window size arrived (NAWS) */
    bool need_clear;      /* the screen must be cleared and redrawn */
    bool entered;         /* the enter sequence went out */
    bool rendered;        /* `key`, `cam` and `drawn` describe the shown
                           * frame */
    struct camera cam;    /* the shown frame's camera; with `cols`, its
                           * depth buffer, it says what the view can show */
    struct {              /* what the shown frame was made from */
        double x, y;
        int heading;
        unsigned message_seq, roster_seq;
        uint64_t tick;    /* world tick it was made in */
    } key;
    uint64_t renders;     /* frames rendered */
    uint64_t keys_pressed;
};

/*
 * Join the world and set up the session at 80x24.  Appends the telnet
 * negotiation to out.  Returns 0, -1 if the world is full, -2 if memory ran
 * out (nothing held in either failure).
 */
int session_open(struct session *s, struct world *w, struct buf *out);

/* Leave the world and free what session_open() allocated. */
void session_close(struct session *s, struct world *w);

/*
 * Feed n bytes from the client (n <= SESSION_READ_MAX), read at time `now`
 * (seconds, the caller's monotonic clock).  Telnet replies go to reply;
 * movement keys go to the hold tracker, and what it holds to the world.
 * Returns the SESSION_* bits, or -2 if a resize ran out of memory (the
 * session keeps its old size).
 */
int session_input(struct session *s, struct world *w, const unsigned char *in,
                  size_t n, struct buf *reply, double now);

/* The current frame size. */
static inline int session_w(const struct session *s) { return s->next.w; }
static inline int session_h(const struct session *s) { return s->next.h; }

/* True when something the client's frame depends on has changed since the
 * shown frame was made (always true before the first frame). */
bool session_dirty(const struct session *s, const struct session_env *env);

/*
 * Render the next frame and append to out the bytes that bring the client's
 * screen from the shown frame to it (the enter sequence first, for a new
 * client; a clear first, after a resize or the redraw key).  Appends nothing
 * when the frames are equal.  `fps` is the delivered rate shown on the stats
 * line.  out must have encode_max_bytes(w, h) bytes free.  Returns 0, or -1
 * if out lacked room (nothing appended).
 */
int session_frame(struct session *s, const struct session_env *env,
                  double fps, struct buf *out);

/*
 * Append what ends the session on the client: the terminal restored
 * (attributes reset, cursor shown, alternate screen left) once it was
 * entered, then `line` and CR LF.  Returns 0 or -1 (no room).
 */
int session_goodbye(struct session *s, const char *line, struct buf *out);

#endif

/*
 * wire.c - `w3d-bench wire`: bytes on the wire for scripted play.
 *
 * A world on the built-in map is stepped at 30 ticks per second in process
 * (world_join, world_input, world_step) for a scripted minute per
 * scenario, and after every tick player A's 120x40 frame is drawn the way
 * server/session.c draws it (render_view, render_sprites for the other
 * players, then render_hud with the stats, minimap and help lines; the FPS
 * field is held at 30, what a client at full rate sees).  Each frame sequence is then encoded three ways:
 *
 *   diff        encode_diff() against the previous frame: what w3d sends
 *   full/cell   encode_full(..., true): every cell, with a complete SGR
 *               before each one: what the seed does
 *   full/change encode_full(..., false): every cell, SGR only on change
 *
 * Every stream is fed, frame by frame, to its own libvterm screen
 * (tests/lib/vt) after the session's enter sequence, and the screen must
 * equal the frame after each one; a mismatch fails the run.  Bytes are
 * those of the frames after the first (the first is the entry frame, the
 * same full draw for every encoder, reported apart); encode time is the
 * mean per frame, the median of `reps` untimed-verification passes.
 *
 * Scenarios (A stands at (11.5, 12.5) in the pillared hall, facing east,
 * unless it moves; a key is held for as many ticks as the script wants it,
 * as a terminal reporting releases would): idle; walking (forward held, a
 * quarter turn when blocked); turning (right, held); strafing (right, left when
 * blocked); another player B walking up and down in view (on A's minimap and
 * in its field of view); B walking out of sight (in the south-west room,
 * behind A and off its minimap); and a mixed minute of all of these.
 *
 * Players are placed on free cells with world_place().
 *
 * `w3d-bench encode` (bench_encode() below) uses the same scripted frames to
 * time the encoder's change scan against its previous version
 * (tests/lib/encode_ref.h), side by side, and checks that both send the
 * same bytes for every frame.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../tests/lib/encode_ref.h"
#include "../tests/lib/vt.h"
#include "bench.h"
#include "peer.h"
#include "buf.h"
#include "encode.h"
#include "keys.h"
#include "w3d/angle.h"
#include "w3d/map.h"
#include "w3d/render.h"
#include "w3d/world.h"

enum {
    VIEW_W = 120,
    VIEW_H = 40,
    TICK_HZ = 30,
    TICKS_FULL = 60 * TICK_HZ, /* a scripted minute */
    TICKS_SMOKE = 2 * TICK_HZ,
    REPS_FULL = 5,
    NENC = 3,
    QUARTER_TURN = 23,         /* ticks of turning for about 90 degrees */
    CAPACITY = 4,              /* world slots */
};

static const char *const enc_names[NENC] = {"diff", "full/cell",
                                            "full/change"};

/* The scenario table's client: the seed look, no optional controls. */
static const struct style SEED_STYLE = {LOOK_SEED, false, false};
static const struct encode_caps SEED_CAPS = {COLOR_DEPTH_8, false, false,
                                             false};

enum scenario {
    SC_IDLE,
    SC_WALK,
    SC_TURN,
    SC_STRAFE,
    SC_OTHER_IN_VIEW,
    SC_OTHER_HIDDEN,
    SC_MINUTE,
    NSCEN
};

static const char *const sc_names[NSCEN] = {
    "idle", "walking", "turning", "strafing", "other player walking in view",
    "other player walking out of sight", "mixed minute"};

/* What moved on a frame, for the per-kind figures. */
enum change { CH_NONE, CH_STEP, CH_TURN, CH_OTHER };

/* Where A starts, and the two walks of B: along x = bx between y0 and y1. */
static const double a_x = 11.5, a_y = 12.5;
static const double b_view_x = 16.5, b_view_y = 10.5;
static const double b_hidden_x = 6.5, b_hidden_y = 20.5;

/* The scripted player state that is not in the world. */
struct script {
    enum scenario sc;
    unsigned held[CAPACITY];   /* this tick's held commands per slot, bits */
    int turning;       /* quarter-turn presses left (walking) */
    int strafe_dir;    /* +1 right, -1 left */
    int b_dir;         /* B: +1 forward, -1 back */
    int b;             /* B's slot, or -1 */
    double last_x, last_y, b_last_y;
};

static void place(struct world *w, int id, double x, double y, int heading)
{
    if (world_place(w, id, x, y, heading) < 0) {
        fprintf(stderr, "wire: cannot place player %d at %.2f,%.2f\n", id, x,
                y);
        exit(1);
    }
}

static void b_join(struct world *w, struct script *s, double x, double y)
{
    s->b = world_join(w);
    if (s->b >= 0)
        place(w, s->b, x, y, ANGLE_QUARTER); /* facing south */
    s->b_dir = 1;
    s->b_last_y = -1;
}

/* B walks forward until blocked, then back until blocked, and so on. */
static void b_walk(struct world *w, struct script *s)
{
    const struct player *p = world_player(w, s->b);
    if (!p)
        return;
    if (p->y == s->b_last_y)
        s->b_dir = -s->b_dir;
    s->b_last_y = p->y;
    s->held[s->b] |= 1u << (s->b_dir > 0 ? CMD_FORWARD : CMD_BACK);
}

static void walk(struct world *w, struct script *s)
{
    const struct player *a = world_player(w, 0);
    if (s->turning == 0 && a->x == s->last_x && a->y == s->last_y)
        s->turning = QUARTER_TURN; /* blocked: turn right a quarter */
    s->last_x = a->x;
    s->last_y = a->y;
    if (s->turning > 0) {
        s->turning--;
        s->held[0] |= 1u << CMD_TURN_RIGHT;
    } else {
        s->held[0] |= 1u << CMD_FORWARD;
    }
}

static void strafe(struct world *w, struct script *s)
{
    const struct player *a = world_player(w, 0);
    if (a->x == s->last_x && a->y == s->last_y)
        s->strafe_dir = -s->strafe_dir;
    s->last_x = a->x;
    s->last_y = a->y;
    s->held[0] |= 1u << (s->strafe_dir > 0 ? CMD_STRAFE_RIGHT
                                            : CMD_STRAFE_LEFT);
}

/* Give every player the commands the script holds this tick, the rest
 * released. */
static void hold_keys(struct world *w, struct script *s)
{
    for (int id = 0; id < CAPACITY; id++) {
        if (!world_player(w, id))
            continue;
        struct player_input in = {0};
        for (int c = 0; c < CMD_COUNT; c++)
            if (s->held[id] >> c & 1) {
                in.state[c] = INPUT_HELD;
                in.lasts[c] = INFINITY;
            }
        world_input(w, id, &in);
        s->held[id] = 0;
    }
}

/* The keys held in tick `tick`. */
static void script_tick(struct world *w, struct script *s, int tick)
{
    enum scenario sc = s->sc;
    if (sc == SC_MINUTE) {
        /* 10 s idle, 15 s walking, 10 s turning, 10 s strafing, 10 s with B
         * walking in view, 5 s walking in a circle. */
        int t = tick / TICK_HZ;
        sc = t < 10 ? SC_IDLE : t < 25 ? SC_WALK : t < 35 ? SC_TURN
           : t < 45 ? SC_STRAFE : t < 55 ? SC_OTHER_IN_VIEW : SC_MINUTE;
        if (t >= 45 && s->b < 0)
            b_join(w, s, b_view_x, b_view_y);
        if (sc == SC_MINUTE)
            s->held[0] |= 1u << CMD_FORWARD | 1u << CMD_TURN_RIGHT;
    }
    switch (sc) {
    case SC_WALK: walk(w, s); break;
    case SC_TURN: s->held[0] |= 1u << CMD_TURN_RIGHT; break;
    case SC_STRAFE: strafe(w, s); break;
    case SC_OTHER_IN_VIEW:
    case SC_OTHER_HIDDEN: b_walk(w, s); break;
    default: break;
    }
    if (s->sc == SC_MINUTE && tick / TICK_HZ >= 55 && s->b >= 0)
        b_walk(w, s); /* B keeps walking in the last seconds */
    hold_keys(w, s);
}

/* A's frame, drawn as session_frame() draws it (render_player), with the
 * FPS figure fixed at the tick rate. */
static void draw(const struct map *m, const struct world *w,
                 const struct render_opts *o, const struct style *st,
                 struct column *cols, struct frame *f)
{
    struct sprite spr[CAPACITY];
    struct camera cam;
    struct hud hud = {.fps = TICK_HZ, .online = w->count, .help = KEYS_HELP};
    double depth[FRAME_SIDE_MAX];
    render_player(o, st, m, w, 0, &hud, spr, &cam, cols, depth, f);
}

/* Simulate scenario sc for n ticks into frames[0..n-1] and what changed on
 * each into ch[].  Returns 0 or -1. */
static int simulate(enum scenario sc, const struct map *m,
                    const struct style *st, int n, struct frame *frames,
                    enum change *ch)
{
    const int fw = frames[0].w;
    struct world w;
    struct world_config wc;
    world_config_default(&wc);
    wc.capacity = CAPACITY;
    wc.tick_hz = TICK_HZ;
    wc.seed = 7;
    if (world_init(&w, m, &wc) != 0 || world_join(&w) != 0)
        return -1;
    place(&w, 0, a_x, a_y, 0);
    struct script s = {.sc = sc, .strafe_dir = 1, .b = -1, .last_x = -1};
    if (sc == SC_OTHER_IN_VIEW)
        b_join(&w, &s, b_view_x, b_view_y);
    else if (sc == SC_OTHER_HIDDEN)
        b_join(&w, &s, b_hidden_x, b_hidden_y);
    struct render_opts o;
    render_opts_default(&o);
    struct column *cols = malloc((size_t)fw * sizeof *cols);
    if (!cols) {
        world_free(&w);
        return -1;
    }
    double px = 0, py = 0;
    int ph = -1;
    for (int i = 0; i < n; i++) {
        if (i > 0) {
            script_tick(&w, &s, i);
            world_step(&w);
        }
        draw(m, &w, &o, st, cols, &frames[i]);
        const struct player *a = world_player(&w, 0);
        bool moved = a->x != px || a->y != py, turned = a->heading != ph;
        ch[i] = turned ? CH_TURN : moved ? CH_STEP : CH_OTHER;
        if (i > 0 && frame_equal(&frames[i], &frames[i - 1]))
            ch[i] = CH_NONE;
        px = a->x;
        py = a->y;
        ph = a->heading;
    }
    free(cols);
    world_free(&w);
    return 0;
}

static int encode(int e, struct term *t, const struct frame *prev,
                  const struct frame *next, struct buf *b)
{
    b->len = 0;
    switch (e) {
    case 0: return encode_diff(t, prev, next, b);
    case 1: return encode_full(t, next, true, b);
    default: return encode_full(t, next, false, b);
    }
}

/* Results of one scenario for one encoder. */
struct wire {
    long first;            /* bytes of the entry frame */
    long total, max;       /* bytes of frames 1..n-1 */
    long nonzero;          /* frames that sent anything */
    double us[BENCH_REPS_MAX];
    double us_median;      /* encode time per frame */
    long *bytes;           /* per frame */
};

/* Encode frames[0..n-1] with encoder e, feeding a libvterm screen and
 * checking it after every frame.  Returns 0, or -1 on a mismatch. */
static int verify(int e, const struct frame *frames, int n, struct buf *b,
                  const struct frame *blank, struct wire *r, const char *sc)
{
    struct vt *vt = vt_new(VIEW_W, VIEW_H);
    if (!vt)
        return -1;
    struct term t;
    encode_term_init(&t, SEED_CAPS);
    b->len = 0;
    encode_enter(&t, b);
    vt_feed(vt, b->data, b->len);
    int status = 0;
    for (int i = 0; i < n && status == 0; i++) {
        if (encode(e, &t, i ? &frames[i - 1] : blank, &frames[i], b) != 0) {
            fprintf(stderr, "wire: %s: %s: encoder error\n", sc, enc_names[e]);
            status = -1;
            break;
        }
        vt_feed(vt, b->data, b->len);
        char msg[200];
        if (!vt_equals(vt, &frames[i], msg, sizeof msg)) {
            fprintf(stderr, "wire: %s: %s: frame %d differs in libvterm: %s\n",
                    sc, enc_names[e], i, msg);
            status = -1;
        }
        r->bytes[i] = (long)b->len;
        if (i == 0) {
            r->first = (long)b->len;
            continue;
        }
        r->total += (long)b->len;
        r->nonzero += b->len > 0;
        if ((long)b->len > r->max)
            r->max = (long)b->len;
    }
    vt_free(vt);
    return status;
}

/* Mean encode time per frame (microseconds), one pass, no screen. */
static double time_pass(int e, const struct frame *frames, int n,
                        struct buf *b, const struct frame *blank)
{
    struct term t;
    encode_term_init(&t, SEED_CAPS);
    b->len = 0;
    encode_enter(&t, b);
    double t0 = bench_cpu();
    for (int i = 0; i < n; i++)
        encode(e, &t, i ? &frames[i - 1] : blank, &frames[i], b);
    return (bench_cpu() - t0) * 1e6 / n;
}

/* Median of bytes[i] over the frames i >= 1 with ch[i] == kind; -1 if none. */
static double median_of(const long *bytes, const enum change *ch, int n,
                        enum change kind, double *tmp)
{
    int k = 0;
    for (int i = 1; i < n; i++)
        if (ch[i] == kind)
            tmp[k++] = (double)bytes[i];
    return k == 0 ? -1 : bench_median_sorting(tmp, k);
}

/* --- bytes per look, motion and size, against ncurses ---------------------- */

enum {
    MX_TICKS_FULL = 20 * TICK_HZ, /* frames of each motion */
    MX_TICKS_SMOKE = 8,
    MX_LOOKS = 5,
    MX_MOTIONS = 3,
    MX_SIZES = 3,
    MX_SIZE_TARGET = 1,            /* 120x40: issue 16's targets */
};

/* The encoders compared: w3d without and with its optional controls, a
 * full redraw, ncurses. */
enum mx_enc { MX_W3D, MX_REP, MX_ICH, MX_BOTH, MX_FULL, MX_NCURSES, MX_NENC };

static const char *const mx_enc_names[MX_NENC] = {
    "w3d", "w3d+REP", "w3d+ICH/DCH", "w3d+REP+ICH/DCH", "full", "ncurses"};

static const struct {
    const char *name;
    struct style st;
    enum color_depth depth;
} mx_looks[MX_LOOKS] = {
    {"seed", {LOOK_SEED, false, false}, COLOR_DEPTH_8},
    {"ansi16", {LOOK_ANSI16, false, false}, COLOR_DEPTH_16},
    {"256", {LOOK_256, true, true}, COLOR_DEPTH_256},
    {"truecolor", {LOOK_TRUECOLOR, true, true}, COLOR_DEPTH_RGB},
    {"256 flat", {LOOK_256, true, false}, COLOR_DEPTH_256},
};

static const struct {
    const char *name;
    enum scenario sc;
    enum change kind; /* the frames that count */
} mx_motions[MX_MOTIONS] = {
    {"walking", SC_WALK, CH_STEP},
    {"turning", SC_TURN, CH_TURN},
    {"strafing", SC_STRAFE, CH_STEP},
};

static const int mx_sizes[MX_SIZES][2] = {{80, 24}, {120, 40}, {200, 60}};

/* One cell of the matrix. */
struct mx_res {
    double bytes[MX_NENC];    /* mean bytes per frame of the motion's kind */
    double us[MX_NENC];       /* encode time per frame (w3d encoders) */
    int frames;               /* frames of that kind */
};

static struct encode_caps mx_caps(int look, enum mx_enc e)
{
    struct encode_caps c = {mx_looks[look].depth, mx_looks[look].st.utf8,
                            e == MX_REP || e == MX_BOTH,
                            e == MX_ICH || e == MX_BOTH};
    return c;
}

/* The bytes of frames[0..n-1] through encoder e, each stream checked
 * frame by frame in libvterm; bytes[i] per frame.  Returns 0 or -1. */
static int mx_stream(int look, enum mx_enc e, const struct frame *frames,
                     int n, struct buf *b, const struct frame *blank,
                     struct frame *view, long *bytes, const char *what)
{
    int w = frames[0].w, h = frames[0].h, status = 0;
    struct vt *vt = vt_new(w, h);
    struct peer *p = NULL;
    if (!vt)
        return -1;
    struct term t;
    encode_term_init(&t, mx_caps(look, e));
    if (e == MX_NCURSES) {
        if (!(p = peer_new(w, h, mx_looks[look].depth))) {
            vt_free(vt);
            return -1;
        }
    } else {
        b->len = 0;
        encode_enter(&t, b);
        vt_feed(vt, b->data, b->len);
    }
    for (int i = 0; i < n && status == 0; i++) {
        const struct frame *want = &frames[i];
        if (e == MX_NCURSES) {
            const unsigned char *out;
            size_t len;
            if (peer_frame(p, &frames[i], &out, &len) != 0) {
                status = -1;
                break;
            }
            vt_feed(vt, out, len);
            bytes[i] = (long)len;
            peer_view(p, &frames[i], view);
            want = view;
        } else {
            b->len = 0;
            int rc = e == MX_FULL ? encode_full(&t, &frames[i], false, b)
                                  : encode_diff(&t, i ? &frames[i - 1] : blank,
                                                &frames[i], b);
            if (rc != 0) {
                fprintf(stderr, "wire: %s: %s: encoder error\n", what,
                        mx_enc_names[e]);
                status = -1;
                break;
            }
            vt_feed(vt, b->data, b->len);
            bytes[i] = (long)b->len;
        }
        char msg[200];
        if (!vt_equals(vt, want, msg, sizeof msg)) {
            fprintf(stderr, "wire: %s: %s: frame %d differs in libvterm: "
                            "%s\n", what, mx_enc_names[e], i, msg);
            status = -1;
        }
    }
    peer_free(p);
    vt_free(vt);
    return status;
}

/* Mean encode time per frame (microseconds) of a w3d encoder, one pass. */
static double mx_time(int look, enum mx_enc e, const struct frame *frames,
                      int n, struct buf *b, const struct frame *blank)
{
    struct term t;
    encode_term_init(&t, mx_caps(look, e));
    b->len = 0;
    encode_enter(&t, b);
    double t0 = bench_cpu();
    for (int i = 0; i < n; i++) {
        b->len = 0;
        if (e == MX_FULL)
            encode_full(&t, &frames[i], false, b);
        else
            encode_diff(&t, i ? &frames[i - 1] : blank, &frames[i], b);
    }
    return (bench_cpu() - t0) * 1e6 / n;
}

/* Runs every look, motion and size; prints the table and the targets,
 * appends to csv.  Returns 0, or 1 on a failed check. */
static int wire_matrix(const struct bench_args *args, const struct map *m,
                       int reps, FILE *csv)
{
    int n = args->smoke ? MX_TICKS_SMOKE : MX_TICKS_FULL;
    int nsizes = args->smoke ? 1 : MX_SIZES;
    static struct mx_res res[MX_LOOKS][MX_MOTIONS][MX_SIZES];
    struct frame *frames = calloc((size_t)n, sizeof *frames);
    enum change *ch = calloc((size_t)n, sizeof *ch);
    long *bytes = calloc((size_t)n, sizeof *bytes);
    double *tmp = calloc((size_t)n, sizeof *tmp);
    if (!frames || !ch || !bytes || !tmp) {
        fprintf(stderr, "wire: out of memory\n");
        return 1;
    }
    int status = 0;
    for (int z = 0; z < nsizes && status == 0; z++) {
        int w = mx_sizes[z][0], h = mx_sizes[z][1];
        size_t cap = encode_max_bytes(w, h);
        unsigned char *mem = malloc(cap);
        struct frame blank, view;
        if (!mem || frame_init(&blank, w, h) || frame_init(&view, w, h)) {
            fprintf(stderr, "wire: out of memory\n");
            return 1;
        }
        for (int i = 0; i < n; i++)
            if (frame_init(&frames[i], w, h) != 0) {
                fprintf(stderr, "wire: out of memory\n");
                return 1;
            }
        struct buf b = buf_over(mem, cap);
        for (int l = 0; l < MX_LOOKS && status == 0; l++)
            for (int mo = 0; mo < MX_MOTIONS && status == 0; mo++) {
                struct mx_res *r = &res[l][mo][z];
                char what[80];
                snprintf(what, sizeof what, "%s %s %dx%d", mx_looks[l].name,
                         mx_motions[mo].name, w, h);
                if (simulate(mx_motions[mo].sc, m, &mx_looks[l].st, n, frames,
                             ch) != 0) {
                    fprintf(stderr, "wire: %s: cannot set up the world\n",
                            what);
                    status = 1;
                    break;
                }
                for (int e = 0; e < MX_NENC && status == 0; e++) {
                    if (mx_stream(l, (enum mx_enc)e, frames, n, &b, &blank,
                                  &view, bytes, what) != 0) {
                        status = 1;
                        break;
                    }
                    double sum = 0;
                    int k = 0;
                    for (int i = 1; i < n; i++)
                        if (ch[i] == mx_motions[mo].kind) {
                            sum += (double)bytes[i];
                            k++;
                        }
                    r->bytes[e] = k ? sum / k : 0;
                    r->frames = k;
                }
                for (int e = 0; e < MX_NCURSES && status == 0; e++) {
                    for (int rep = 0; rep < reps; rep++)
                        tmp[rep] = mx_time(l, (enum mx_enc)e, frames, n, &b,
                                           &blank);
                    r->us[e] = bench_median(tmp, reps);
                }
            }
        for (int i = 0; i < n; i++)
            frame_free(&frames[i]);
        frame_free(&blank);
        frame_free(&view);
        free(mem);
    }
    if (status == 0) {
        printf("\n### Bytes per look, motion and size, against ncurses\n\n"
               "Mean bytes per frame over the frames of each motion (%d "
               "ticks of it; walking and strafing frames where the player "
               "moved, turning frames where it turned), the synchronized-"
               "output wrapper included for w3d.  ncurses "
               "(%s, TERM xterm-256color, xterm-direct2 for "
               "truecolor: REP, ICH/DCH, ECH and back-colour erase there) "
               "draws the same frames; full is a redraw of every cell, SGR "
               "on change.  Every stream verified frame by frame in "
               "libvterm.  Ratios are w3d / ncurses.\n\n",
               n - 1, peer_version());
        printf("| look | motion | size | w3d | +REP | +ICH/DCH | "
               "+REP+ICH/DCH | ncurses | full | w3d / ncurses | "
               "+REP+ICH/DCH / ncurses | encode us: w3d, +REP+ICH/DCH |\n");
        printf("|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---|\n");
        for (int l = 0; l < MX_LOOKS; l++)
            for (int mo = 0; mo < MX_MOTIONS; mo++)
                for (int z = 0; z < nsizes; z++) {
                    const struct mx_res *r = &res[l][mo][z];
                    double nc = r->bytes[MX_NCURSES] > 0 ? r->bytes[MX_NCURSES]
                                                         : 1;
                    printf("| %s | %s | %dx%d | %.0f | %.0f | %.0f | %.0f | "
                           "%.0f | %.0f | %.2f | %.2f | %.1f, %.1f |\n",
                           mx_looks[l].name, mx_motions[mo].name,
                           mx_sizes[z][0], mx_sizes[z][1], r->bytes[MX_W3D],
                           r->bytes[MX_REP], r->bytes[MX_ICH],
                           r->bytes[MX_BOTH], r->bytes[MX_NCURSES],
                           r->bytes[MX_FULL], r->bytes[MX_W3D] / nc,
                           r->bytes[MX_BOTH] / nc, r->us[MX_W3D],
                           r->us[MX_BOTH]);
                    if (csv)
                        for (int e = 0; e < MX_NENC; e++)
                            fprintf(csv, "matrix,%s,%s,%dx%d,%s,%d,%.1f,%.3f\n",
                                    mx_looks[l].name, mx_motions[mo].name,
                                    mx_sizes[z][0], mx_sizes[z][1],
                                    mx_enc_names[e], r->frames, r->bytes[e],
                                    e < MX_NCURSES ? r->us[e] : 0.0);
                }
        printf("\n### Targets against ncurses\n\n");
        int miss11 = 0, miss16 = 0;
        for (int l = 0; l < MX_LOOKS; l++)
            for (int mo = 0; mo < MX_MOTIONS; mo++)
                for (int z = 0; z < nsizes; z++) {
                    const struct mx_res *r = &res[l][mo][z];
                    double q = r->bytes[MX_W3D] / r->bytes[MX_NCURSES];
                    if (q > 0.9) {
                        printf("- issue 11 MISSED: %s %s %dx%d: w3d %.2fx "
                               "ncurses (target <= 0.9)\n", mx_looks[l].name,
                               mx_motions[mo].name, mx_sizes[z][0],
                               mx_sizes[z][1], q);
                        miss11++;
                    }
                }
        printf("- issue 11, w3d without REP or ICH/DCH at most 0.9x "
               "ncurses for every look, motion and size: %s (%d missed)\n",
               miss11 ? "MISSED" : "met", miss11);
        int zt = nsizes > MX_SIZE_TARGET ? MX_SIZE_TARGET : 0;
        for (int l = 0; l < MX_LOOKS; l++)
            for (int mo = 0; mo < MX_MOTIONS; mo++) {
                const struct mx_res *r = &res[l][mo][zt];
                double q = r->bytes[MX_BOTH] / r->bytes[MX_NCURSES];
                double lim = mx_motions[mo].sc == SC_TURN ? 0.75 : 0.8;
                if (q > lim) {
                    printf("- issue 16 MISSED: %s %s %dx%d: w3d+REP+ICH/DCH "
                           "%.2fx ncurses (target <= %.2f)\n",
                           mx_looks[l].name, mx_motions[mo].name,
                           mx_sizes[zt][0], mx_sizes[zt][1], q, lim);
                    miss16++;
                }
            }
        printf("- issue 16, w3d with REP and ICH/DCH at %dx%d at most 0.75x "
               "ncurses turning and 0.8x walking or strafing, every look: "
               "%s (%d missed)\n", mx_sizes[zt][0], mx_sizes[zt][1],
               miss16 ? "MISSED" : "met", miss16);
        const struct mx_res *flat = &res[4][0][zt], *seed = &res[0][0][zt];
        for (int e = MX_W3D; e <= MX_BOTH; e += MX_BOTH - MX_W3D) {
            double q = flat->bytes[e] / seed->bytes[e];
            printf("- 256 flat walking at %dx%d, %s: %.0f bytes a frame, "
                   "%.2fx the seed look's %.0f (target <= 1.5): %s\n",
                   mx_sizes[zt][0], mx_sizes[zt][1], mx_enc_names[e],
                   flat->bytes[e], q, seed->bytes[e],
                   q <= 1.5 ? "met" : "MISSED");
        }
    }
    free(frames);
    free(ch);
    free(bytes);
    free(tmp);
    return status;
}

/* --- the change scan, new against previous (w3d-bench encode) ------------- */

enum {
    SCAN_TICKS_FULL = 20 * TICK_HZ, /* frames of each motion */
    SCAN_TICKS_SMOKE = 8,
    SCAN_REPS_FULL = 15,
    SCAN_SIZES = 2
};

static const int scan_sizes[SCAN_SIZES][2] = {{80, 24}, {120, 40}};

/* Looks and encoder controls: the seed look (a client that names no
 * colour terminal), with and without ICH/DCH; the 256-colour look in ASCII
 * with ICH/DCH, what the server gives a client that says XTERM and does not
 * answer the UTF-8 probe (w3d-loadgen's, the audit's profile); and the
 * 256-colour half-block look of a UTF-8 xterm, with and without ICH/DCH. */
static const struct {
    const char *name;
    struct style st;
    struct encode_caps caps;
} scan_configs[] = {
    {"seed", {LOOK_SEED, false, true}, {COLOR_DEPTH_8, false, false, false}},
    {"seed", {LOOK_SEED, false, true}, {COLOR_DEPTH_8, false, false, true}},
    {"256 ASCII", {LOOK_256, false, true},
     {COLOR_DEPTH_256, false, false, true}},
    {"256 half-block", {LOOK_256, true, true},
     {COLOR_DEPTH_256, true, false, false}},
    {"256 half-block", {LOOK_256, true, true},
     {COLOR_DEPTH_256, true, false, true}},
};
enum { SCAN_CONFIGS = sizeof scan_configs / sizeof scan_configs[0] };

/* Encode frames[0..n-1] (the first against a blank frame, after the
 * session's enter sequence) with the new encoder (ref false) or the
 * previous one; CPU microseconds per frame.  With check, out[i] and len[i]
 * get each frame's bytes (out[i] of cap bytes). */
static double scan_pass(bool ref, struct encode_caps caps,
                        const struct frame *frames, int n,
                        const struct frame *blank, struct buf *b,
                        unsigned char **out, size_t *len)
{
    struct term t;
    if (ref)
        encode_term_init_ref(&t, caps);
    else
        encode_term_init(&t, caps);
    b->len = 0;
    if (ref)
        encode_enter_ref(&t, b);
    else
        encode_enter(&t, b);
    /* one clock read per pass: a read costs about 1.5 us in this VM */
    double t0 = bench_cpu();
    for (int i = 0; i < n; i++) {
        b->len = 0;
        const struct frame *prev = i ? &frames[i - 1] : blank;
        int rc = ref ? encode_diff_ref(&t, prev, &frames[i], b)
                     : encode_diff(&t, prev, &frames[i], b);
        if (rc != 0)
            return -1;
        if (out) {
            memcpy(out[i], b->data, b->len);
            len[i] = b->len;
        }
    }
    return (bench_cpu() - t0) * 1e6 / n;
}

int bench_encode(const struct bench_args *args)
{
    int n = args->smoke ? SCAN_TICKS_SMOKE : SCAN_TICKS_FULL;
    int reps = args->reps ? args->reps : args->smoke ? 2 : SCAN_REPS_FULL;
    char err[MAP_ERR_MAX];
    struct map m;
    if (map_load_default(&m, err, sizeof err) != 0) {
        fprintf(stderr, "encode: %s\n", err);
        return 1;
    }
    struct frame *frames = calloc((size_t)n, sizeof *frames);
    enum change *ch = calloc((size_t)n, sizeof *ch);
    unsigned char **out[2] = {calloc((size_t)n, sizeof(unsigned char *)),
                              calloc((size_t)n, sizeof(unsigned char *))};
    size_t *len[2] = {calloc((size_t)n, sizeof(size_t)),
                      calloc((size_t)n, sizeof(size_t))};
    if (!frames || !ch || !out[0] || !out[1] || !len[0] || !len[1]) {
        fprintf(stderr, "encode: out of memory\n");
        return 1;
    }
    printf("## w3d-bench encode%s: the change scan, new against previous\n\n",
           args->smoke ? " (smoke)" : "");
    bench_machine(stdout);
    printf("- frames: %d ticks of each motion at %d Hz on the built-in map, "
           "drawn as the server draws them (wire's scenarios); the first "
           "against a blank screen\n",
           n, TICK_HZ);
    printf("- %d repetitions, new and previous encoder in turn (the order "
           "alternating); us = CPU microseconds per frame, median; every "
           "frame's bytes compared\n\n",
           reps);
    printf("| size | look | controls | motion | bytes/frame | previous us "
           "| new us | new / previous | median of per-rep ratios | frames "
           "different |\n");
    printf("|---|---|---|---|---:|---:|---:|---:|---:|---:|\n");
    int status = 0;
    for (int z = 0; z < SCAN_SIZES && status == 0; z++) {
        int w = scan_sizes[z][0], h = scan_sizes[z][1];
        size_t cap = encode_max_bytes(w, h);
        unsigned char *mem = malloc(cap);
        struct frame blank;
        if (!mem || frame_init(&blank, w, h) != 0) {
            fprintf(stderr, "encode: out of memory\n");
            return 1;
        }
        for (int i = 0; i < n; i++)
            if (frame_init(&frames[i], w, h) != 0 ||
                !(out[0][i] = malloc(cap)) || !(out[1][i] = malloc(cap))) {
                fprintf(stderr, "encode: out of memory\n");
                return 1;
            }
        struct buf b = buf_over(mem, cap);
        for (int cf = 0; cf < SCAN_CONFIGS && status == 0; cf++) {
            struct encode_caps caps = scan_configs[cf].caps;
            for (int mo = 0; mo < MX_MOTIONS && status == 0; mo++) {
                if (simulate(mx_motions[mo].sc, &m, &scan_configs[cf].st, n,
                             frames, ch) != 0) {
                    fprintf(stderr, "encode: cannot set up the world\n");
                    status = 1;
                    break;
                }
                /* the bytes, compared frame by frame */
                long different = 0;
                double bytes = 0;
                if (scan_pass(false, caps, frames, n, &blank, &b, out[0],
                              len[0]) < 0 ||
                    scan_pass(true, caps, frames, n, &blank, &b, out[1],
                              len[1]) < 0) {
                    fprintf(stderr, "encode: encoder error\n");
                    status = 1;
                    break;
                }
                for (int i = 0; i < n; i++) {
                    different += len[0][i] != len[1][i] ||
                                 memcmp(out[0][i], out[1][i], len[0][i]) != 0;
                    bytes += (double)len[0][i];
                }
                double us[2][BENCH_REPS_MAX], ratio[BENCH_REPS_MAX];
                for (int r = 0; r < reps; r++) {
                    for (int k = 0; k < 2; k++) {
                        bool ref = (k + r) % 2 == 1;
                        us[ref][r] = scan_pass(ref, caps, frames, n, &blank,
                                               &b, NULL, NULL);
                    }
                    ratio[r] = us[0][r] / us[1][r];
                }
                double med_new = bench_median(us[0], reps);
                double med_ref = bench_median(us[1], reps);
                printf("| %dx%d | %s | %s | %s | %.0f | %.2f | %.2f | %.3f | "
                       "%.3f | %ld |\n",
                       w, h, scan_configs[cf].name,
                       caps.ich_dch ? "ICH/DCH" : "none",
                       mx_motions[mo].name, bytes / n, med_ref, med_new,
                       med_new / med_ref, bench_median(ratio, reps),
                       different);
                fflush(stdout);
                if (different) {
                    fprintf(stderr, "encode: %ld frames differ between the "
                                    "new and the previous change scan\n",
                            different);
                    status = 1;
                }
            }
        }
        for (int i = 0; i < n; i++) {
            frame_free(&frames[i]);
            free(out[0][i]);
            free(out[1][i]);
        }
        frame_free(&blank);
        free(mem);
    }
    printf("\nnew / previous below 1 means the new scan is faster; "
           "\"frames different\" must be 0.\n");
    free(frames);
    free(ch);
    for (int k = 0; k < 2; k++) {
        free(out[k]);
        free(len[k]);
    }
    map_free(&m);
    return status;
}

int bench_wire(const struct bench_args *args)
{
    int reps = args->reps ? args->reps : args->smoke ? 1 : REPS_FULL;
    int n = args->smoke ? TICKS_SMOKE : TICKS_FULL;
    double seconds = (double)(n - 1) / TICK_HZ;
    char err[MAP_ERR_MAX];
    struct map m;
    if (map_load_default(&m, err, sizeof err) != 0) {
        fprintf(stderr, "wire: %s\n", err);
        return 1;
    }
    struct frame *frames = calloc((size_t)n, sizeof *frames);
    enum change *ch = calloc((size_t)n, sizeof *ch);
    double *tmp = calloc((size_t)n, sizeof *tmp);
    size_t cap = encode_max_bytes(VIEW_W, VIEW_H);
    unsigned char *mem = malloc(cap);
    struct frame blank;
    struct wire res[NSCEN][NENC];
    memset(res, 0, sizeof res);
    int status = 0;
    if (!frames || !ch || !tmp || !mem || frame_init(&blank, VIEW_W, VIEW_H))
        status = 1;
    for (int i = 0; i < n && status == 0; i++)
        if (frame_init(&frames[i], VIEW_W, VIEW_H) != 0)
            status = 1;
    for (int s = 0; s < NSCEN && status == 0; s++)
        for (int e = 0; e < NENC; e++)
            if (!(res[s][e].bytes = calloc((size_t)n, sizeof(long))))
                status = 1;
    if (status) {
        fprintf(stderr, "wire: out of memory\n");
        return 1;
    }
    struct buf b = buf_over(mem, cap);

    printf("## w3d-bench wire%s\n\n", args->smoke ? " (smoke)" : "");
    bench_machine(stdout);
    double step_diff = -1, step_full = -1;
    for (int s = 0; s < NSCEN && status == 0; s++) {
        if (simulate((enum scenario)s, &m, &SEED_STYLE, n, frames, ch) != 0) {
            fprintf(stderr, "wire: %s: cannot set up the world\n", sc_names[s]);
            status = 1;
            break;
        }
        for (int e = 0; e < NENC; e++)
            if (verify(e, frames, n, &b, &blank, &res[s][e], sc_names[s]) != 0)
                status = 1;
        for (int r = 0; r < reps; r++)
            for (int e = 0; e < NENC; e++)
                res[s][e].us[r] = time_pass(e, frames, n, &b, &blank);
        for (int e = 0; e < NENC; e++)
            res[s][e].us_median = bench_median(res[s][e].us, reps);
        if (s == SC_WALK) {
            step_diff = median_of(res[s][0].bytes, ch, n, CH_STEP, tmp);
            step_full = median_of(res[s][2].bytes, ch, n, CH_STEP, tmp);
        }
    }
    if (status == 0) {
        printf("\n%dx%d, %d ticks/s, %.0f s per scenario (%d frames after "
               "the entry frame); bytes per frame are means; encode time: "
               "median of %d runs.  Every stream verified frame by frame in "
               "libvterm.\n\n",
               VIEW_W, VIEW_H, TICK_HZ, seconds, n - 1, reps);
        printf("| scenario | diff B/frame | diff B/s | frames sent | "
               "full/cell B/s | full/change B/s | full/cell / diff | "
               "full/change / diff | encode us/frame: diff, full/cell, "
               "full/change |\n");
        printf("|---|---:|---:|---:|---:|---:|---:|---:|---|\n");
        for (int s = 0; s < NSCEN; s++) {
            const struct wire *r = res[s];
            char q1[32] = "(diff: 0)", q2[32] = "(diff: 0)";
            if (r[0].total > 0) {
                snprintf(q1, sizeof q1, "%.1f",
                         (double)r[1].total / (double)r[0].total);
                snprintf(q2, sizeof q2, "%.1f",
                         (double)r[2].total / (double)r[0].total);
            }
            printf("| %s | %.0f | %.0f | %ld | %.0f | %.0f | %s | %s | "
                   "%.1f, %.1f, %.1f |\n",
                   sc_names[s], (double)r[0].total / (n - 1),
                   r[0].total / seconds, r[0].nonzero, r[1].total / seconds,
                   r[2].total / seconds, q1, q2, r[0].us_median,
                   r[1].us_median, r[2].us_median);
        }
        const struct wire *mi = res[SC_MINUTE];
        printf("\nEntry frame (all encoders draw every cell once): diff %ld, "
               "full/cell %ld, full/change %ld bytes.  One full redraw: "
               "full/cell %ld, full/change %ld bytes (mean).\n",
               mi[0].first, mi[1].first, mi[2].first,
               mi[1].total / (n - 1), mi[2].total / (n - 1));
        printf("\n### Targets\n\n");
        long idle = res[SC_IDLE][0].total + res[SC_OTHER_HIDDEN][0].total;
        printf("idle (and another player out of sight): %ld bytes after the "
               "entry frame (target 0): %s\n",
               idle, idle == 0 ? "met" : "MISSED");
        double q = step_diff / step_full;
        printf("walking step: median %.0f bytes against %.0f for a full "
               "redraw with SGR on change = %.2f (target well under 0.5): "
               "%s\n",
               step_diff, step_full, q, q < 0.5 ? "met" : "MISSED");
        double f = (double)mi[1].total /
                   (double)(mi[0].total > 0 ? mi[0].total : 1);
        printf("mixed minute: %ld bytes against %ld for a full redraw of "
               "every frame with SGR before every cell = %.1fx fewer "
               "(target >= 5x): %s; against full/change: %.1fx fewer\n",
               mi[0].total, mi[1].total, f, f >= 5 ? "met" : "MISSED",
               (double)mi[2].total /
                   (double)(mi[0].total > 0 ? mi[0].total : 1));
    }
    FILE *csv = status == 0 ? bench_csv_open(args) : NULL;
    if (csv) {
        /* one header for both tables: a scenario's row has the seed look
         * at 120x40 and its scenario as the motion */
        fprintf(csv, "table,look,motion,size,encoder,frames,"
                     "bytes_per_frame,encode_us_per_frame\n");
        for (int s = 0; s < NSCEN; s++)
            for (int e = 0; e < NENC; e++) {
                const struct wire *r = &res[s][e];
                fprintf(csv, "scenario,seed,%s,%dx%d,%s,%d,%.1f,%.3f\n",
                        sc_names[s], VIEW_W, VIEW_H, enc_names[e], n - 1,
                        (double)r->total / (n - 1), r->us_median);
            }
    }
    if (status == 0 && wire_matrix(args, &m, reps, csv) != 0)
        status = 1;
    if (csv)
        fclose(csv);
    for (int s = 0; s < NSCEN; s++)
        for (int e = 0; e < NENC; e++)
            free(res[s][e].bytes);
    for (int i = 0; i < n; i++)
        frame_free(&frames[i]);
    frame_free(&blank);
    free(frames);
    free(ch);
    free(tmp);
    free(mem);
    map_free(&m);
    if (status)
        fprintf(stderr, "wire: FAILED\n");
    return status;
}

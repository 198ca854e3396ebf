/*
 * hold.h - which commands a player holds, told from its key events.
 *
 * A terminal without the kitty keyboard protocol sends no key release: a
 * held key arrives as one byte, nothing for the repeat delay (250-600 ms),
 * then one byte per repeat (10-50 per second).  A tracker, one per client,
 * takes those bytes with the time each arrived and says, at any time, for
 * every command: off, tentative (pressed once, waiting for repeats) or held
 * (repeats arriving), and how long that stays true if nothing else comes
 * (struct player_input, what world_input() takes).  With the kitty protocol
 * the terminal reports presses, repeats and releases, and a key is held
 * from its press to its release.  docs/world.md "Held keys" has the rules
 * and a timeline.
 *
 * Pure and deterministic: no clock (the caller passes the time of every
 * event, seconds on its monotonic clock), no allocation, no globals; the
 * same events at the same times give the same answers bit for bit.
 */
#ifndef W3D_HOLD_H
#define W3D_HOLD_H

#include <stdbool.h>

#include "w3d/world.h"

/* One key event for one command. */
enum hold_event {
    HOLD_TYPED,   /* a byte from a terminal that sends no releases: a first
                   * press or a repeat, the tracker tells which */
    HOLD_PRESS,   /* kitty keyboard protocol: the key went down */
    HOLD_REPEAT,  /* kitty: it is still down and repeating */
    HOLD_RELEASE  /* kitty: it came up */
};

/* Times in seconds.  hold_config_default() gives the values in brackets. */
struct hold_config {
    double bridge;     /* a first press stays tentative this long, waiting for
                        * its first repeat (0.7: above the longest repeat
                        * delay, 600 ms, and X11's default 660 ms) */
    double repeat_min; /* a byte sooner than this after a first press is not
                        * its repeat but a burst, and ignored (0.15) */
    double gap_min;    /* a byte sooner than this after the last one is a
                        * burst: it neither counts as an interval nor extends
                        * the hold (0.015) */
    double gap_max;    /* intervals are measured up to this; the estimate a
                        * client starts with (0.125: 8 repeats a second) */
    double tail;       /* a hold lasts this many measured intervals after its
                        * last repeat (2.0) ... */
    double tail_min;   /* ... but at least (0.1) ... */
    double tail_max;   /* ... and at most this long (0.25) */
    double resume;     /* a byte this soon after a hold ran out continues it
                        * (a late repeat) instead of starting over (0.1) */
};

/* One command's state, private. */
struct hold_key {
    unsigned char phase; /* off, tentative, held by repeats, held (kitty) */
    bool has_cand;       /* tentative: a candidate first repeat came */
    double first;        /* tentative: time of the first press */
    double cand;         /* tentative: time of the candidate first repeat */
    double last;         /* held: time of the last repeat */
    double ended;        /* when the last hold by repeats ran out */
};

/* A tracker: caller-allocated, set up by hold_init(), otherwise private. */
struct hold {
    struct hold_config cfg;
    struct hold_key key[CMD_COUNT];
    double gap;    /* this terminal's repeat interval as measured, seconds */
    double latest; /* time of the latest event: time never goes back */
};

/* Fill *c with the defaults above. */
void hold_config_default(struct hold_config *c);

/* Set up *h with nothing held; cfg NULL means the defaults.  Returns 0, or
 * -1 if cfg is out of range (every time finite; 0 < gap_min <= gap_max;
 * repeat_min < bridge; 0 < tail_min <= tail_max; tail > 0; resume >= 0). */
int hold_init(struct hold *h, const struct hold_config *cfg);

/*
 * Feed one event for command c at time `now` (seconds; an earlier time than
 * a previous event's counts as that one's).  Returns 0, or -1 (nothing
 * changed) for a bad command or event or a time that is not finite.
 */
int hold_key(struct hold *h, enum cmd c, enum hold_event e, double now);

/* What is held at time `now` (not before the latest event), for
 * world_input(): every command's state and how long it lasts from now if
 * no event comes. */
void hold_input(const struct hold *h, double now, struct player_input *in);

#endif

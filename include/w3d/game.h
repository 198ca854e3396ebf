/*
 * game.h - the shooting game of the world: names, shots, scores,
 * respawns, rounds and bots.
 *
 * The game is part of the world (struct world has a struct game, and
 * world_step() runs its rules on the fixed tick), so it is as pure and as
 * deterministic as the rest: no clock, no I/O, its randomness from its own
 * seeded generator.  A front end only feeds commands (game_fire() for F or
 * Space, game_set_name() from the name prompt, game_join() to let a human
 * in) and draws what it reads (game_hud(), game_ranking(), the events).
 * docs/world.md, "The game", has the rules; in short:
 *
 *   - A shot goes from the shooter's centre along its heading, taken at
 *     the start of the tick after game_fire(); it hits the first body
 *     (the closed disc of radius cfg.radius around a player's centre) it
 *     meets before the first wall or door's closed part, within
 *     cfg.game.shot_range.  Decided exactly (shot.h).  One shot per
 *     fire_interval per player.
 *   - A hit scores one for the shooter; the player hit is out for
 *     dead_time (it sees who shot it), then respawns by world_join()'s
 *     rules, protected for protect_time: no hits either way.
 *   - A round lasts round_time; then the top three are shown for
 *     intermission_time (no shots), then the scores reset.
 *   - Bots are players without a connection that the world moves with the
 *     same held commands as a human's (engine/bot.c).
 *
 * Every player has a name: a generated one from its join on (a bot's is
 * bot-N), which game_set_name() changes.  Names are unique among the
 * players online, without regard to case (name.h).
 *
 * Events (hits, respawns, rounds, bots coming and going, renames) go into
 * a ring of the last GAME_EVENTS; the front end reads the new ones after
 * every tick with game_event_next() and turns them into messages.
 *
 * Memory: world_init() allocates the per-player table (cfg.capacity
 * entries), world_free() releases it; everything else is inside struct
 * game.
 */
#ifndef W3D_GAME_H
#define W3D_GAME_H

#include <stdbool.h>
#include <stdint.h>

#include "w3d/name.h"

struct world;

enum {
    GAME_EVENTS = 256, /* events kept in the ring */
    GAME_TOP = 3,      /* players shown at the end of a round */
    GAME_BOTS_MAX = 1000
};

/* The game's rules, in seconds and map units (game_config_default() gives
 * the values in brackets).  Times become whole ticks of the world's
 * tick_hz, rounded to nearest (half a second at 25 Hz is 13 ticks). */
struct game_config {
    double fire_interval;    /* seconds from one shot of a player to its
                              * next (0.5), (0, 60] */
    double shot_range;       /* map units a shot reaches (16: the view's
                              * depth), (0, 256] */
    double dead_time;        /* seconds a hit player is out, seeing who hit
                              * it, before it respawns (2), [0, 60] */
    double protect_time;     /* seconds of protection after a spawn: no
                              * hits either way (2), [0, 60] */
    double round_time;       /* seconds a round lasts (300; the server's
                              * --round); 0: one round that never ends.
                              * [0, 1e6] */
    double intermission_time; /* seconds the top three are shown (5),
                               * [0, 600] */
    double flash_time;       /* seconds a muzzle flash shows (0.1), [0, 10] */
    double mark_time;        /* seconds the hit or miss mark shows (0.5),
                              * [0, 10] */
    int bots;                /* bots kept in the world while it has room (0;
                              * the server's --bots), 0..GAME_BOTS_MAX */
    double bot_reaction;     /* seconds a bot waits after it first sees a
                              * target before it may fire (0.6), [0, 60] */
    double bot_spread;       /* degrees: a bot aims up to this far off, either
                              * way, drawn anew for every shot (5), [0, 45] */
    double bot_sight;        /* map units a bot sees (12), (0, 256] */
};

/* Why a shot's mark shows. */
enum game_mark { GAME_MARK_NONE, GAME_MARK_HIT, GAME_MARK_MISS };

/* A bot's mind (engine/bot.c); private. */
struct game_bot {
    int serial;          /* N of its name bot-N */
    int target;          /* slot it is after, -1: none */
    uint64_t seen;       /* tick it first saw that target */
    uint64_t next_look;  /* tick of its next look around */
    int aim_error;       /* angle units its next shot is off by */
    int wander;          /* heading it walks towards, angle units */
    uint64_t wander_until; /* tick it picks a new way to go */
    int stuck;           /* ticks it has pressed forward without walking */
};

/* One player's part of the game, by world slot. */
struct game_player {
    char name[NAME_SIZE];
    bool bot;            /* a bot, not a connection */
    bool dead;           /* out: hit, waiting to respawn */
    bool fire;           /* game_fire() since the last tick (private) */
    bool last_hit;       /* its last shot hit someone */
    int score;           /* this round: one for every hit */
    int shots, hits, deaths; /* this round */
    int killer;          /* while dead: the slot that hit it (-1 if that
                          * player has left since) */
    char killer_name[NAME_SIZE]; /* its name then ("" if none) */
    uint64_t dead_until; /* while dead: the tick it respawns (from then on
                          * it tries every tick until a place is free) */
    uint64_t protect_until; /* no hits either way in the shots of ticks
                          * before this one */
    uint64_t last_shot;  /* tick of its last shot, 0: none yet */
    int last_target;     /* whom its last shot hit, -1: missed */
    uint64_t next_shot;  /* it may fire from this tick on */
    struct game_bot mind;/* bots only */
};

/* One of the best of a round. */
struct game_top {
    int id;              /* its slot then */
    int score, deaths;
    char name[NAME_SIZE];
};

/* The round. */
struct game_round {
    int number;          /* 1 for the first */
    bool intermission;   /* it is over: its top three are shown, no shots */
    uint64_t ends;       /* playing: the tick the round ends (0: never);
                          * intermission: the tick the next round starts */
    int ntop;            /* at intermission: the best, up to GAME_TOP ... */
    struct game_top top[GAME_TOP]; /* ... best first (game_ranking()) */
};

enum game_event_kind {
    GAME_EV_HIT = 1,     /* a shot b: a scores one, b is out */
    GAME_EV_RESPAWN,     /* a is back in (b -1) */
    GAME_EV_ROUND_END,   /* round a is over; b: its winner's slot, -1 if
                          * nobody played (name_b: the winner's name); the
                          * top three are in w->game.round */
    GAME_EV_ROUND_START, /* round a begins, every score back to 0 */
    GAME_EV_BOT_JOIN,    /* bot a joined */
    GAME_EV_BOT_LEAVE,   /* bot a left to make room for a human */
    GAME_EV_NAME         /* a is now called name_a; it was name_b */
};

/* An event, with the names of its players as they were then (a player
 * may have left, or been renamed, by the time the event is read). */
struct game_event {
    uint64_t tick;       /* w->tick when it happened */
    int kind;            /* enum game_event_kind */
    int a, b;            /* slots, or -1 */
    char name_a[NAME_SIZE], name_b[NAME_SIZE]; /* "" for -1 */
};

/* What a player's HUD shows at the current tick.  Filled entirely
 * (unused fields 0 or ""), so two of them compare with memcmp(): a front
 * end redraws when its viewer's game_hud() changed. */
struct game_hud {
    int score, shots, hits, deaths;
    int rank;            /* 1 + how many rank above it (game_ranking()) */
    int players;         /* players online, bots included */
    bool flash;          /* its muzzle flash shows (flash_time after a shot) */
    unsigned char mark;  /* enum game_mark of its last shot (mark_time) */
    bool dead;           /* out: show shot_by */
    bool protect;        /* protected: no hits either way */
    char shot_by[NAME_SIZE]; /* while dead: who hit it */
    int dead_left;       /* while dead: seconds to its respawn, rounded up */
    int protect_left;    /* while protected: seconds left, rounded up */
    bool intermission;   /* the round is over: show top[] */
    int round;           /* the round's number */
    int round_left;      /* seconds to the round's end (or, at
                          * intermission, to the next round), rounded up;
                          * -1 when rounds never end */
    int ntop;
    struct game_top top[GAME_TOP];
};

/* The game's state inside struct world.  Read it through the functions
 * below; the fields are documented for tests and tools. */
struct game {
    struct game_config cfg;     /* a copy of world_config.game */
    struct game_player *players;/* cfg.capacity of the world, owned */
    uint64_t rng;               /* the game's own generator (names, bots) */
    struct game_round round;
    struct game_event events[GAME_EVENTS]; /* a ring: event number k (from
                                 * 1) is events[(k - 1) % GAME_EVENTS] */
    uint64_t nevents;           /* events so far */
    uint64_t changed;           /* last tick at which a name, a score, a
                                 * death, a respawn or the round changed:
                                 * what a player list shows */
    int nbots;                  /* bots in the world */
    bool adding_bot;            /* private: game_bot_add() is joining one */
    bool in_tick;               /* private: game_tick() is running */
    /* the config in ticks */
    uint32_t fire_ticks, dead_ticks, protect_ticks, intermission_ticks;
    uint32_t flash_ticks, mark_ticks, reaction_ticks;
    uint64_t round_ticks;       /* 0: rounds never end */
};

/* Fill *c with the defaults above. */
void game_config_default(struct game_config *c);

/* Whether every field of *c is in range. */
bool game_config_ok(const struct game_config *c);

/*
 * Ask for a shot of player id at the next tick (F or Space).  Returns 0,
 * or -1 when it will not fire: id not active, out (dead), the round over,
 * or its last shot less than fire_interval ago at the next tick (the
 * request is then dropped, not kept: hold the key and it fires as soon as
 * it may).  Several calls before one tick are one shot.
 */
int game_fire(struct world *w, int id);

/*
 * Let a human in: world_join(), and when the world is full and a bot is
 * in it, that bot leaves first (game_bot_evict()).  Returns the slot, or -1
 * when there is no room even so (or no free place on the map).
 */
int game_join(struct world *w);

/* Add a bot now (the world also keeps cfg.bots of them on every tick
 * while it has room).  Returns its slot, or -1 when the world is full or
 * has GAME_BOTS_MAX bots already. */
int game_bot_add(struct world *w);

/* The bot that leaves when a human needs its place: the one that joined
 * last (the highest slot among equals) leaves the world now
 * (GAME_EV_BOT_LEAVE).  Returns the slot it freed, or -1 if there is no
 * bot.  The world does not add bots back while it is full. */
int game_bot_evict(struct world *w);

/*
 * Rename player id.  A name must pass name_check(), must not be taken by
 * another player online (without regard to case: name_equal()) and must
 * not start with "bot-" (any case; those are the bots').  Returns 0 (and
 * logs GAME_EV_NAME if it changed), or -1 and sets *reason (if not NULL)
 * to a static phrase: name_check()'s, "taken by another player", "bot-
 * names are for bots" or "no such player".
 */
int game_set_name(struct world *w, int id, const char *name,
                  const char **reason);

/* Whether player id (or a player not in yet: id -1) may be called `name`:
 * the rules of game_set_name(), changing nothing.  For a name prompt
 * before a join.  Returns 0, or -1 with *reason set as there. */
int game_name_ok(const struct world *w, const char *name, int id,
                 const char **reason);

/* The slot of the player online called `name` (name_equal()), or -1. */
int game_find_name(const struct world *w, const char *name);

/* Player id's name, or NULL if id is not active. */
const char *game_name(const struct world *w, int id);

/* Player id's game state, or NULL if id is not active. */
const struct game_player *game_player(const struct world *w, int id);

/* Whether player id is protected (no hits either way) at the coming shot
 * phase: the next tick's, or this tick's inside world_step(). */
bool game_protected(const struct world *w, int id);

/*
 * What a shot of player id fired now would hit: the slot, or -1 for none
 * (the shot stops at the first wall or door's closed part, or at the
 * range).  If wall is not NULL it gets the distance to that stop (the ray
 * parameter of the DDA, or shot_range).  Bodies are the other players that
 * are in and not protected; whether id itself may fire is not asked.
 */
int game_shot_target(const struct world *w, int id, double *wall);

/*
 * The players online best first: higher score, then fewer deaths, then
 * the lower slot.  Writes up to cap slots to ids and returns how many (the
 * best cap of them).  O(players * cap): ask for what a screen shows.
 */
int game_ranking(const struct world *w, int *ids, int cap);

/* Fill *h with what player id's HUD shows now (all zero if id is not
 * active).  O(players): the rank is counted. */
void game_hud(const struct world *w, int id, struct game_hud *h);

/* game_hud() without the rank (0): O(1), for a front end that looks at
 * every tick whether its viewer's HUD changed. */
void game_hud_own(const struct world *w, int id, struct game_hud *h);

/*
 * The event after number *seq (0 before the first): copies it to *ev,
 * sets *seq to its number and returns true; false when there is none.  A
 * reader more than GAME_EVENTS behind skips to the oldest one kept.  Start
 * at w->game.nevents to read only what comes next.
 */
bool game_event_next(const struct world *w, uint64_t *seq,
                     struct game_event *ev);

#endif

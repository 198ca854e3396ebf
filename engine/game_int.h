/*
 * game_int.h - (private to the engine) how the world runs the game
 * (engine/game.c) and the game its bots (engine/bot.c).
 *
 * world.c calls the game_* hooks at fixed points: game_init() at the end
 * of world_init(), game_free() from world_free(), game_joined() when
 * world_join() has filled a slot, game_leaving() before world_leave()
 * empties one, and game_tick() at the start of every world_step(), after
 * the tick count went up and before any player moves.  A player that
 * game_frozen() says is out does not move.
 */
#ifndef W3D_ENGINE_GAME_INT_H
#define W3D_ENGINE_GAME_INT_H

#include <stdbool.h>
#include <stdint.h>

#include "w3d/world.h"

/* Set up w->game from w->cfg.game and add the bots; the world is
 * otherwise ready.  Returns 0, or -1 when memory runs out (the caller
 * frees the world). */
int game_init(struct world *w);
void game_free(struct world *w);

/* Slot id has just been filled by world_join(): a fresh game state, a
 * default name, protection. */
void game_joined(struct world *w, int id);

/* Slot id is about to be emptied by world_leave(). */
void game_leaving(struct world *w, int id);

/* The game's part of a tick (rounds, respawns, bots, shots), before the
 * players move. */
void game_tick(struct world *w);

/* Whether player id is out (dead): it neither moves nor uses doors. */
static inline bool game_frozen(const struct world *w, int id)
{
    return w->game.players[id].dead;
}

/* The game's generator: splitmix64, a number in [0, n), n >= 1. */
uint64_t game_rng_below(struct world *w, uint64_t n);

/* A shot of player id at this very tick, as a bot asks for it while it
 * thinks (game_fire() asks for the next tick).  Same refusals. */
int game_fire_now(struct world *w, int id);

/* A new bot's mind. */
void bot_start(struct world *w, int id);

/* One tick of bot id's thinking: what it holds (world_input()) and
 * whether it fires (game_fire_now()). */
void bot_think(struct world *w, int id);

#endif

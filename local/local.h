/*
 * local.h - the game in the terminal the program was started from: one
 * player, the same world, session and screen as a telnet client of
 * w3d-server, with standard input and output as its connection.
 */
#ifndef W3D_LOCAL_H
#define W3D_LOCAL_H

#include "options.h"
#include "w3d/map.h"

/* Exit statuses of the program. */
enum { LOCAL_EXIT_OK = 0, LOCAL_EXIT_ERROR = 1, LOCAL_EXIT_USAGE = 2 };

/*
 * Play on map m with settings o until the player quits (Q, Ctrl-C) or the
 * terminal goes away.  Standard input and output must be a terminal (the
 * caller checks).  The terminal is put in raw mode and the game screen for
 * the game, and given back as it was on every way out: quitting, Ctrl-Z
 * (until fg), SIGINT, SIGTERM, SIGHUP and the fatal signals.  Returns an
 * exit status; after SIGINT, SIGTERM or SIGHUP it does not return: with
 * the terminal restored and everything freed, the process ends by that
 * signal, as the shell expects.  Fatal signals end it from their handler.
 */
int local_run(const struct options *o, const struct map *m);

#endif

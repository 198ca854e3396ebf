/*
 * news.h - the message stack every player of one world sees: who joined
 * and left, the game's kill lines and rounds, and chat.
 *
 * A front end (the server, the local program) keeps one struct news per
 * world.  Joins and leaves are only noted as they happen; news_second(),
 * called once a second, turns them into one line each ("alice, bob and
 * carol joined"), reads the game's new events into lines ("alice hit
 * bob", "round 2 over: alice wins"), updates the players online and lets
 * old lines go.  So connection churn and a busy game cost a viewer at most
 * one HUD update a second.  Chat lines go on the stack at once
 * (news_chat()), and the last few are kept for players who join later.
 *
 * Pure: no clock (times come in), no I/O, no allocation.  Every text here
 * is printable ASCII: names are checked by the game (name.h), chat is
 * made printable by news_chat() itself.
 */
#ifndef W3D_PLAY_NEWS_H
#define W3D_PLAY_NEWS_H

#include <stdint.h>

#include "w3d/name.h"
#include "w3d/render.h"
#include "w3d/world.h"

enum {
    NEWS_LINES = 4,       /* lines on the stack at once */
    NEWS_TEXT = 160,      /* bytes of one line, NUL included */
    NEWS_NAMED = 3,       /* names in one join or leave line, then "and N
                           * more" */
    NEWS_HISTORY = 5,     /* chat lines kept for players who join */
    NEWS_CHAT_MAX = 100   /* characters of one chat line */
};

struct news_line {
    char text[NEWS_TEXT];
    int colour;           /* a player's colour for its first name_len
                           * characters (its name), or -1 */
    int name_len;
    double until;         /* when it goes */
};

struct news_names {       /* joins or leaves not announced yet */
    char names[NEWS_NAMED][NAME_SIZE];
    int n;                /* all of them, named or not */
};

struct news {
    struct news_line lines[NEWS_LINES]; /* oldest first */
    int n;
    struct hud_message shown[NEWS_LINES]; /* the lines for the HUD */
    unsigned seq;         /* changes whenever the stack does */
    int online;           /* players online as shown */
    unsigned roster_seq;  /* changes whenever online does */
    struct news_names joined, left;
    uint64_t event_seq;   /* game events read so far */
    struct news_line history[NEWS_HISTORY]; /* the last chat lines, oldest
                           * first */
    int n_history;
};

/* Start with world w as it is (its events so far are not news). */
void news_init(struct news *n, const struct world *w);

/* Player `name` joined or left; announced on the next news_second(). */
void news_joined(struct news *n, const char *name);
void news_left(struct news *n, const char *name);

/* Once a second, after the world stepped: the join and leave lines, the
 * game's events since the last call, the players online, and lines whose
 * time is up (those that end before now + 0.5 s: so a line goes on the
 * second it is due, not a moment after it). */
void news_second(struct news *n, const struct world *w, double now);

/*
 * Player `name` (colour: its slot) says `text`: the line "name: text"
 * goes on the stack now and into the history.  Everything in text outside
 * printable ASCII is dropped and it is cut at NEWS_CHAT_MAX characters;
 * a line left empty is no line.  Returns 0, or -1 if nothing was said.
 */
int news_chat(struct news *n, const char *name, int colour, const char *text,
              double now);

/* The stack as the HUD takes it (n->shown, n->n entries), current after
 * every change. */
static inline const struct hud_message *news_messages(const struct news *n)
{
    return n->shown;
}

#endif

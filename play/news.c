/*
 * news.c - the message stack of one world (news.h).
 */
#include "news.h"

#include <stdio.h>
#include <string.h>

#include "w3d/game.h"

static const double line_seconds = 4.0; /* a join, leave or game line */
static const double chat_seconds = 8.0; /* a chat line */

/* The HUD's view of the stack. */
static void publish(struct news *n)
{
    for (int i = 0; i < n->n; i++)
        n->shown[i] = (struct hud_message){n->lines[i].text,
                                           n->lines[i].colour,
                                           n->lines[i].name_len};
    n->seq++;
}

static void push(struct news *n, const struct news_line *l)
{
    if (n->n == NEWS_LINES) {
        memmove(n->lines, n->lines + 1, sizeof n->lines[0] * (NEWS_LINES - 1));
        n->n--;
    }
    n->lines[n->n++] = *l;
    publish(n);
}

/* A line "NAME rest" with NAME in the colour of slot colour (-1: none). */
static void say(struct news *n, int colour, const char *name,
                const char *rest, double seconds, double now)
{
    struct news_line l = {.colour = colour, .until = now + seconds};
    snprintf(l.text, sizeof l.text, "%s%s", name, rest);
    l.name_len = colour >= 0 ? (int)strlen(name) : 0;
    push(n, &l);
}

void news_init(struct news *n, const struct world *w)
{
    memset(n, 0, sizeof *n);
    n->online = w->count;
    n->event_seq = w->game.nevents;
}

static void note(struct news_names *r, const char *name)
{
    if (r->n < NEWS_NAMED)
        snprintf(r->names[r->n], NAME_SIZE, "%s", name);
    r->n++;
}

void news_joined(struct news *n, const char *name)
{
    note(&n->joined, name);
}

void news_left(struct news *n, const char *name)
{
    note(&n->left, name);
}

/* "alice joined", "alice, bob and carol joined", "alice, bob, carol and 5
 * more joined". */
static void announce(struct news *n, struct news_names *r, const char *what,
                     double now)
{
    if (r->n == 0)
        return;
    struct news_line l = {.colour = -1, .until = now + line_seconds};
    size_t k = 0;
    int named = r->n < NEWS_NAMED ? r->n : NEWS_NAMED;
    for (int i = 0; i < named; i++) {
        const char *sep = i == 0                         ? ""
                          : i == named - 1 && r->n == named ? " and "
                                                            : ", ";
        k += (size_t)snprintf(l.text + k, sizeof l.text - k, "%s%s", sep,
                              r->names[i]);
    }
    if (r->n > named)
        snprintf(l.text + k, sizeof l.text - k, " and %d more %s",
                 r->n - named, what);
    else
        snprintf(l.text + k, sizeof l.text - k, " %s", what);
    r->n = 0;
    push(n, &l);
}

/* The line of one game event, if it makes one. */
static void event_line(struct news *n, const struct game_event *e, double now)
{
    char rest[NEWS_TEXT];
    switch (e->kind) {
    case GAME_EV_HIT:
        snprintf(rest, sizeof rest, " hit %s", e->name_b);
        say(n, e->a, e->name_a, rest, line_seconds, now);
        break;
    case GAME_EV_ROUND_END:
        snprintf(rest, sizeof rest, "round %d over%s%s%s", e->a,
                 e->b >= 0 ? ": " : "", e->name_b, e->b >= 0 ? " wins" : "");
        say(n, -1, "", rest, line_seconds, now);
        break;
    case GAME_EV_ROUND_START:
        snprintf(rest, sizeof rest, "round %d begins", e->a);
        say(n, -1, "", rest, line_seconds, now);
        break;
    case GAME_EV_BOT_JOIN:
        news_joined(n, e->name_a);
        break;
    case GAME_EV_BOT_LEAVE:
        news_left(n, e->name_a);
        break;
    default: /* respawns and renames show elsewhere */
        break;
    }
}

void news_second(struct news *n, const struct world *w, double now)
{
    struct game_event e;
    while (game_event_next(w, &n->event_seq, &e))
        event_line(n, &e, now);
    announce(n, &n->joined, "joined", now);
    announce(n, &n->left, "left", now);
    if (n->online != w->count) {
        n->online = w->count;
        n->roster_seq++;
    }
    int k = 0;
    for (int i = 0; i < n->n; i++)
        if (n->lines[i].until > now + 0.5)
            n->lines[k++] = n->lines[i];
    if (k != n->n) {
        n->n = k;
        publish(n);
    }
}

int news_chat(struct news *n, const char *name, int colour, const char *text,
              double now)
{
    char clean[NEWS_CHAT_MAX + 1];
    size_t k = 0;
    for (const char *p = text; *p && k < NEWS_CHAT_MAX; p++)
        if (*p >= 0x20 && *p <= 0x7e)
            clean[k++] = *p;
    clean[k] = 0;
    if (k == 0 || strspn(clean, " ") == k)
        return -1;
    char rest[NEWS_TEXT];
    snprintf(rest, sizeof rest, ": %s", clean);
    say(n, colour, name, rest, chat_seconds, now);
    if (n->n_history == NEWS_HISTORY)
        memmove(n->history, n->history + 1,
                sizeof n->history[0] * (NEWS_HISTORY - 1));
    else
        n->n_history++;
    n->history[n->n_history - 1] = n->lines[n->n - 1];
    return 0;
}

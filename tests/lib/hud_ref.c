/*
 * hud_ref.c - the stats line as engine/hud.c wrote it with snprintf(),
 * the reference for render_stats_text() in tests/unit/test_fmt.c and
 * w3d-bench hud.
 */
#include "hud_ref.h"

#include <stdbool.h>
#include <stdio.h>
#include <string.h>

/* The stats line's text as engine/hud.c made it with snprintf() before
 * fmt.h (commit 6fee316). */
void hud_stats_ref(const struct hud *hud, int w, char *line, size_t cap)
{
    enum { FIELDS = 8, FIELD_MAX = 48 };
    char text[FIELDS][FIELD_MAX];
    int rank[FIELDS], n = 0;
    if (hud->letter) {
        snprintf(text[n], FIELD_MAX, "Player %c", hud->letter);
        rank[n++] = 0;
    }
    snprintf(text[n], FIELD_MAX, "X=%.2f Y=%.2f Heading=%.1f", hud->x,
             hud->y, hud->heading_deg);
    rank[n++] = 0;
    if (hud->score) {
        snprintf(text[n], FIELD_MAX, "%s", hud->score);
        rank[n++] = 1;
    }
    if (hud->deaths) {
        snprintf(text[n], FIELD_MAX, "%s", hud->deaths);
        rank[n++] = 6;
    }
    if (hud->round) {
        snprintf(text[n], FIELD_MAX, "%s", hud->round);
        rank[n++] = 3;
    }
    if (hud->fps >= 0) {
        snprintf(text[n], FIELD_MAX, "FPS=%.0f", hud->fps);
        rank[n++] = 4;
    }
    if (hud->online >= 0) {
        snprintf(text[n], FIELD_MAX, "Online=%d", hud->online);
        rank[n++] = 2;
    }
    if (hud->rtt_ms > 0) {
        snprintf(text[n], FIELD_MAX, "RTT=%.0fms", hud->rtt_ms);
        rank[n++] = 5;
    }
    bool keep[FIELDS];
    int width = -3;
    for (int i = 0; i < n; i++) {
        keep[i] = true;
        width += (int)strlen(text[i]) + 3;
    }
    while (width > w - 2) {
        int worst = -1;
        for (int i = 0; i < n; i++)
            if (keep[i] && rank[i] > 0 && (worst < 0 || rank[i] > rank[worst]))
                worst = i;
        if (worst < 0)
            break;
        keep[worst] = false;
        width -= (int)strlen(text[worst]) + 3;
    }
    size_t len = 0;
    line[0] = 0;
    for (int i = 0; i < n; i++)
        if (keep[i] && len < cap)
            len += (size_t)snprintf(line + len, cap - len, "%s%s",
                                    len ? " | " : "", text[i]);
}

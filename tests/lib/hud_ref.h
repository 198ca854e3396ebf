/*
 * hud_ref.h - the reference for the stats line's text: the snprintf()
 * code engine/hud.c had before include/w3d/fmt.h.
 */
#ifndef W3D_TEST_HUD_REF_H
#define W3D_TEST_HUD_REF_H

#include <stddef.h>

#include "w3d/render.h"

/* What render_stats_text(hud, w, line, cap) writes, made with snprintf(). */
void hud_stats_ref(const struct hud *hud, int w, char *line, size_t cap);

#endif

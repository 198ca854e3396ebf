/*
 * log.h - one line per event on stderr:
 *     2026-12-14T18:00:00.123Z info connect 127.0.0.1:50412 player=B clients=3
 * UTC timestamp with milliseconds, level, then the event.
 */
#ifndef W3D_LOG_H
#define W3D_LOG_H

#include "config.h"

struct log {
    enum log_level level; /* lines above this level are skipped */
};

/* Print one line if level <= l->level (printf-style format, no newline). */
void log_msg(const struct log *l, enum log_level level, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

#endif

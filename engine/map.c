/*
 * map.c - parse `.map` text into a grid of cells, strictly.
 *
 * The format is described in docs/maps.md.  In short:
 *
 *     ; comment lines (a ';' in column 1) may appear anywhere
 *     W H                  <- the header: two decimal integers, 3..4096
 *     ####                 <- exactly H rows of exactly W of '#', '1'..'9',
 *                             '.', 'S', 'D'
 *
 * Blank lines are allowed before the header and after the last row (they
 * are treated like comments there); inside the grid an empty line is a row
 * of 0 cells, i.e. a short row.  Lines end in LF or CR LF; the final line
 * end may be missing.  Anything else is an error.
 *
 * Some mistakes come from editors rather than from the map's author, and
 * their messages name them, since the byte-level symptom would puzzle:
 * a UTF-8 (or UTF-16) byte order mark at the start, and a bare CR (a CR
 * not followed by LF: old Mac line ends, or a CR LF file whose last line
 * ends in CR alone).  A bare CR in the header or a row is reported before
 * any other error of that line, because it means the line breaks are not
 * where the author sees them.
 *
 * How: one pass over the lines.  Each error class has its own message, and
 * the position is the 1-based line and column of the offending byte, so an
 * editor can jump to it (`FILE:LINE:COL: message`, the compiler style).
 * The grid is filled into a fresh buffer which only replaces *m when the
 * whole text is good, so a map is never half-loaded.  A door ('D') needs
 * the cells on both sides of it, so doors are checked once the whole grid
 * has been read (like "no floor cell"), the first bad one in row-major
 * order reported at its line and column; the doors are then numbered in
 * that order (struct map's door table).
 *
 * map_load() is the engine's single door to the file system: stat, open,
 * fstat, read, close and nothing else; it never prints and never exits.
 * It reads regular files only, and never blocks on one that is not: it
 * looks with stat() before opening (opening some devices has effects),
 * opens with O_NONBLOCK (opening a FIFO for reading would otherwise wait
 * for a writer, forever) and decides with fstat() on what it opened.
 * Errors about the file as a whole have no position: "PATH: message".
 */
#include "w3d/map.h"

#include <errno.h>
#include <fcntl.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

enum {
    /* Digits a header number may have: 9 decimal digits always fit an int,
     * and anything longer is certainly out of range anyway. */
    MAP_NUMBER_DIGITS_MAX = 9,
    /* Largest map file map_load() accepts, bytes: the largest grid (4096 x
     * 4096 with CR LF line ends) is 16.8 MB, so this leaves ample room for
     * comments while refusing to slurp a huge wrong file into memory. */
    MAP_FILE_MAX = 32 * 1024 * 1024,
    /* How much map_load() reads per read() call at least, bytes. */
    MAP_READ_CHUNK = 64 * 1024
};

/* Byte order marks: what an editor may put at the start of a text file. */
static const char bom_utf8[] = "\xEF\xBB\xBF";
static const char bom_utf16le[] = "\xFF\xFE";
static const char bom_utf16be[] = "\xFE\xFF";

/* One line of the input: [start, end) without its line end. */
struct line {
    size_t start, end;
    unsigned long no; /* 1-based line number */
};

/* Write "NAME:LINE:COL: message" into err. */
static void report(char *err, size_t errlen, const char *name,
                   unsigned long line, unsigned long col, const char *fmt, ...)
{
    if (!err || errlen == 0)
        return;
    int n = snprintf(err, errlen, "%s:%lu:%lu: ", name, line, col);
    if (n < 0 || (size_t)n >= errlen)
        return;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err + n, errlen - (size_t)n, fmt, ap);
    va_end(ap);
}

/* Write "NAME: message" into err: an error about the file as a whole. */
static void report_file(char *err, size_t errlen, const char *name,
                        const char *fmt, ...)
{
    if (!err || errlen == 0)
        return;
    int n = snprintf(err, errlen, "%s: ", name);
    if (n < 0 || (size_t)n >= errlen)
        return;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err + n, errlen - (size_t)n, fmt, ap);
    va_end(ap);
}

/* The message for a bare CR, wherever it is. */
static const char bare_cr_msg[] =
    "bare CR (a carriage return not followed by a line feed): lines end in "
    "LF or CR LF";

/* The first bare CR (one not followed by LF) in text[start, end) of the
 * len bytes of text, or end if there is none. */
static size_t find_bare_cr(const char *text, size_t len, size_t start,
                           size_t end)
{
    for (size_t i = start; i < end; i++) {
        const char *cr = memchr(text + i, '\r', end - i);
        if (!cr)
            break;
        i = (size_t)(cr - text);
        if (i + 1 >= len || text[i + 1] != '\n')
            return i;
    }
    return end;
}

/* The 1-based line and column of byte `at` of text. */
static void position(const char *text, size_t at, unsigned long *line,
                     unsigned long *col)
{
    size_t line_start = 0;
    *line = 1;
    for (size_t p = 0; p < at; p++)
        if (text[p] == '\n') {
            (*line)++;
            line_start = p + 1;
        }
    *col = at - line_start + 1;
}

/* True when text[0, len) starts with the mark bom (a C string). */
static bool starts_with(const char *text, size_t len, const char *bom)
{
    size_t n = strlen(bom);
    return len >= n && memcmp(text, bom, n) == 0;
}

/* A byte as it appears in a message: 'c' when printable, else '\xNN'. */
static void show_byte(unsigned char c, char out[8])
{
    if (c >= 0x20 && c <= 0x7e && c != '\'' && c != '\\')
        snprintf(out, 8, "'%c'", c);
    else
        snprintf(out, 8, "'\\x%02X'", c);
}

/* Find the line starting at *pos (which is < len); advance *pos past it.
 * A CR directly before the LF belongs to the line end. */
static void next_line(const char *text, size_t len, size_t *pos,
                      struct line *ln)
{
    const char *lf = memchr(text + *pos, '\n', len - *pos);
    ln->start = *pos;
    if (lf) {
        ln->end = (size_t)(lf - text);
        *pos = ln->end + 1;
        if (ln->end > ln->start && text[ln->end - 1] == '\r')
            ln->end--;
    } else {
        ln->end = len;
        *pos = len;
    }
}

static bool is_blank(char c)
{
    return c == ' ' || c == '\t';
}

static bool is_digit(char c)
{
    return c >= '0' && c <= '9';
}

/* Parse one header number at *i of line ln into *value. */
enum header_err { HDR_OK, HDR_NUMBER, HDR_LONG };

static enum header_err header_number(const char *text, const struct line *ln,
                                     size_t *i, int *value)
{
    if (*i >= ln->end || !is_digit(text[*i]))
        return HDR_NUMBER;
    long v = 0;
    size_t digits = 0;
    while (*i < ln->end && is_digit(text[*i])) {
        if (++digits > MAP_NUMBER_DIGITS_MAX)
            return HDR_LONG;
        v = v * 10 + (text[*i] - '0');
        (*i)++;
    }
    *value = (int)v;
    return HDR_OK;
}

/* True, with the message written, when line ln holds a bare CR. */
static bool line_has_bare_cr(const char *name, const char *text, size_t len,
                             const struct line *ln, char *err, size_t errlen)
{
    size_t cr = find_bare_cr(text, len, ln->start, ln->end);
    if (cr == ln->end)
        return false;
    report(err, errlen, name, ln->no, cr - ln->start + 1, "%s", bare_cr_msg);
    return true;
}

/*
 * The header "W H": optional blanks, a number, one or more blanks, a
 * number, optional blanks.  Returns 0, or -1 with the message written.
 */
static int parse_header(const char *name, const char *text, size_t len,
                        const struct line *ln, int *w, int *h, char *err,
                        size_t errlen)
{
    if (line_has_bare_cr(name, text, len, ln, err, errlen))
        return -1;
    size_t i = ln->start;
    size_t num_at[2];
    int val[2];
    for (int k = 0; k < 2; k++) {
        size_t before = i;
        while (i < ln->end && is_blank(text[i]))
            i++;
        num_at[k] = i;
        /* k == 1 && i == before: e.g. "24x16", no blank after the width */
        enum header_err e = k == 1 && i == before
                                ? HDR_NUMBER
                                : header_number(text, ln, &i, &val[k]);
        if (e == HDR_NUMBER) {
            report(err, errlen, name, ln->no, i - ln->start + 1,
                   "bad header: expected 'WIDTH HEIGHT', two decimal "
                   "integers separated by spaces, such as '24 16'");
            return -1;
        }
        if (e == HDR_LONG) {
            report(err, errlen, name, ln->no, num_at[k] - ln->start + 1,
                   "bad header: number too long (more than %d digits)",
                   MAP_NUMBER_DIGITS_MAX);
            return -1;
        }
    }
    while (i < ln->end && is_blank(text[i]))
        i++;
    if (i < ln->end) {
        char shown[8];
        show_byte((unsigned char)text[i], shown);
        report(err, errlen, name, ln->no, i - ln->start + 1,
               "bad header: unexpected %s after 'WIDTH HEIGHT'", shown);
        return -1;
    }
    for (int k = 0; k < 2; k++) {
        if (val[k] < MAP_SIDE_MIN || val[k] > MAP_SIDE_MAX) {
            report(err, errlen, name, ln->no, num_at[k] - ln->start + 1,
                   "map size %dx%d out of range: width and height must "
                   "each be %d..%d",
                   val[0], val[1], MAP_SIDE_MIN, MAP_SIDE_MAX);
            return -1;
        }
    }
    *w = val[0];
    *h = val[1];
    return 0;
}

/* One grid row into cells[0..w-1].  Returns 0, or -1 with the message. */
static int parse_row(const char *name, const char *text, size_t len,
                     const struct line *ln, int w, unsigned char *cells,
                     int *spawns, int *floors, int *doors, char *err,
                     size_t errlen)
{
    if (line_has_bare_cr(name, text, len, ln, err, errlen))
        return -1;
    size_t n = ln->end - ln->start;
    size_t upto = n < (size_t)w ? n : (size_t)w;
    const char *row = text + ln->start;
    for (size_t x = 0; x < upto; x++) {
        switch (row[x]) {
        case '#': cells[x] = MAP_WALL; break;
        case '1': case '2': case '3': case '4': case '5':
        case '6': case '7': case '8': case '9':
            cells[x] = (unsigned char)(MAP_WALL + (row[x] - '1'));
            break;
        case '.': cells[x] = MAP_FLOOR; (*floors)++; break;
        case 'S': cells[x] = MAP_SPAWN; (*floors)++; (*spawns)++; break;
        case 'D': cells[x] = MAP_DOOR; (*doors)++; break;
        default: {
            char shown[8];
            show_byte((unsigned char)row[x], shown);
            report(err, errlen, name, ln->no, x + 1,
                   "unknown character %s (a map row has only '#' or "
                   "'1'..'9' wall, '.' floor, 'S' spawn and 'D' door)",
                   shown);
            return -1;
        }
        }
    }
    if (n < (size_t)w) {
        report(err, errlen, name, ln->no, n + 1,
               "short row: %zu cells, expected %d", n, w);
        return -1;
    }
    if (n > (size_t)w) {
        report(err, errlen, name, ln->no, (unsigned long)w + 1,
               "long row: %zu cells, expected %d", n, w);
        return -1;
    }
    return 0;
}

/* Whether the door cell at grid index i has walls on two opposite sides
 * (outside the grid counts as wall, as everywhere). */
static bool door_walls_ok(const struct map *m, size_t i)
{
    long x = (long)(i % (size_t)m->w), y = (long)(i / (size_t)m->w);
    x += m->x0;
    y += m->y0;
    return (map_is_wall(m, x - 1, y) && map_is_wall(m, x + 1, y)) ||
           (map_is_wall(m, x, y - 1) && map_is_wall(m, x, y + 1));
}

/* The door table of m (`count` doors among its cells): checks every
 * door, then allocates and fills the table.  Returns 0 and sets *table
 * (NULL for no doors); -1 with *bad the grid index of the first door
 * without opposite walls; -2 out of memory. */
static int door_table(const struct map *m, int count, uint32_t **table,
                      size_t *bad)
{
    size_t n = (size_t)m->w * (size_t)m->h;
    *table = NULL;
    for (size_t i = 0; i < n; i++)
        if (m->cells[i] == MAP_DOOR && !door_walls_ok(m, i)) {
            *bad = i;
            return -1;
        }
    if (count == 0)
        return 0;
    uint32_t *t = malloc((size_t)count * sizeof *t);
    if (!t)
        return -2;
    int k = 0;
    for (size_t i = 0; i < n && k < count; i++)
        if (m->cells[i] == MAP_DOOR)
            t[k++] = (uint32_t)i;
    *table = t;
    return 0;
}

int map_index_doors(struct map *m, int *bad_x, int *bad_y)
{
    if (!m || !m->cells)
        return -1;
    size_t n = (size_t)m->w * (size_t)m->h;
    int count = 0;
    for (size_t i = 0; i < n; i++)
        count += m->cells[i] == MAP_DOOR;
    uint32_t *t;
    size_t bad = 0;
    int r = door_table(m, count, &t, &bad);
    if (r == -1) {
        if (bad_x)
            *bad_x = (int)(bad % (size_t)m->w);
        if (bad_y)
            *bad_y = (int)(bad / (size_t)m->w);
    }
    if (r < 0)
        return -1;
    free(m->doors);
    m->doors = t;
    m->door_count = count;
    return 0;
}

int map_door_index(const struct map *m, long cx, long cy)
{
    long x = cx - m->x0, y = cy - m->y0;
    if (x < 0 || y < 0 || x >= m->w || y >= m->h)
        return -1;
    uint32_t key = (uint32_t)((size_t)y * (size_t)m->w + (size_t)x);
    /* binary search in the increasing table */
    int lo = 0, hi = m->door_count;
    while (lo < hi) {
        int mid = lo + (hi - lo) / 2;
        if (m->doors[mid] < key)
            lo = mid + 1;
        else
            hi = mid;
    }
    return lo < m->door_count && m->doors[lo] == key ? lo : -1;
}

int map_parse(struct map *m, const char *name, const char *text, size_t len,
              char *err, size_t errlen)
{
    if (err && errlen > 0)
        err[0] = '\0';
    if (!name)
        name = "<map>";
    if (!m || (!text && len > 0)) {
        report(err, errlen, name, 0, 0, "no map given");
        return -1;
    }
    if (len == 0) {
        report(err, errlen, name, 1, 1, "empty file");
        return -1;
    }

    /* A byte order mark: an editor's doing, named as such.  (UTF-16 comes
     * first, before the NUL bytes that its text is full of.) */
    if (starts_with(text, len, bom_utf8)) {
        report(err, errlen, name, 1, 1,
               "UTF-8 byte order mark: save the file without it");
        return -1;
    }
    if (starts_with(text, len, bom_utf16le) ||
        starts_with(text, len, bom_utf16be)) {
        report(err, errlen, name, 1, 1,
               "UTF-16 byte order mark: save the file as ASCII (or UTF-8 "
               "without a byte order mark)");
        return -1;
    }

    /* NUL bytes first, over the whole text: a binary file should be called
     * one rather than be reported for whatever its first line holds. */
    const char *nul = memchr(text, '\0', len);
    if (nul) {
        unsigned long line, col;
        position(text, (size_t)(nul - text), &line, &col);
        report(err, errlen, name, line, col,
               "NUL byte (this is not a text map file)");
        return -1;
    }

    int w = 0, h = 0, rows = 0, spawns = 0, floors = 0, doors = 0;
    unsigned long header_line = 0;
    unsigned char *cells = NULL;
    unsigned long *row_line = NULL; /* the line number of each row, for a
                                     * door's error */
    size_t pos = 0;
    unsigned long no = 1;
    while (pos < len) {
        struct line ln;
        next_line(text, len, &pos, &ln);
        ln.no = no++;
        bool empty = ln.end == ln.start;
        if (!empty && text[ln.start] == ';')
            continue; /* a comment, anywhere */
        if (!cells) {
            if (empty)
                continue; /* blank lines before the header */
            if (parse_header(name, text, len, &ln, &w, &h, err, errlen) < 0)
                return -1;
            header_line = ln.no;
            cells = malloc((size_t)w * (size_t)h);
            row_line = malloc((size_t)h * sizeof *row_line);
            if (!cells || !row_line) {
                report(err, errlen, name, ln.no, 1,
                       "out of memory for a %dx%d map", w, h);
                free(cells);
                free(row_line);
                return -1;
            }
            continue;
        }
        if (rows == h) {
            if (empty)
                continue; /* blank lines after the last row */
            report(err, errlen, name, ln.no, 1,
                   "extra rows: the map has %d rows, only comments and "
                   "blank lines may follow", h);
            free(cells);
            free(row_line);
            return -1;
        }
        if (parse_row(name, text, len, &ln, w,
                      cells + (size_t)rows * (size_t)w,
                      &spawns, &floors, &doors, err, errlen) < 0) {
            free(cells);
            free(row_line);
            return -1;
        }
        row_line[rows] = ln.no;
        rows++;
    }
    /* `no` is now the number of the line after the last one. */
    if (!cells) {
        /* Only comments: if one holds a bare CR, the header is likely
         * inside it (old Mac line ends after a first comment line). */
        size_t cr = find_bare_cr(text, len, 0, len);
        if (cr < len) {
            unsigned long line, col;
            position(text, cr, &line, &col);
            report(err, errlen, name, line, col, "%s", bare_cr_msg);
            return -1;
        }
        report(err, errlen, name, no, 1,
               "missing header: expected a line 'WIDTH HEIGHT' such as "
               "'24 16'");
        return -1;
    }
    if (rows < h) {
        report(err, errlen, name, no, 1,
               "missing rows: the file ends after %d of %d rows", rows, h);
        free(cells);
        free(row_line);
        return -1;
    }
    if (floors == 0) {
        report(err, errlen, name, header_line, 1,
               "no floor cell: a map needs at least one '.' or 'S'");
        free(cells);
        free(row_line);
        return -1;
    }
    struct map grid = {.w = w, .h = h, .cells = cells};
    uint32_t *table;
    size_t bad = 0;
    int r = door_table(&grid, doors, &table, &bad);
    if (r < 0) {
        if (r == -1)
            report(err, errlen, name, row_line[bad / (size_t)w],
                   bad % (size_t)w + 1,
                   "a door needs walls on two opposite sides");
        else
            report(err, errlen, name, header_line, 1,
                   "out of memory for the %d doors of the map", doors);
        free(cells);
        free(row_line);
        return -1;
    }
    free(row_line);
    m->w = w;
    m->h = h;
    m->x0 = 0;
    m->y0 = 0;
    m->cells = cells;
    m->spawn_count = spawns;
    m->floor_count = floors;
    m->door_count = doors;
    m->doors = table;
    return 0;
}

/* read_all()'s answer for a file over MAP_FILE_MAX bytes (errno values
 * are positive). */
enum { READ_TOO_LARGE = -1 };

/* Read fd to its end into a malloc'ed *buf of *len bytes; `hint` is the
 * size fstat gave (the file may still grow or shrink).  Returns 0, an
 * errno value, or READ_TOO_LARGE. */
static int read_all(int fd, size_t hint, char **buf, size_t *len)
{
    /* Room for one byte more than expected, to see the end at once. */
    size_t cap = hint < MAP_READ_CHUNK ? MAP_READ_CHUNK : hint + 1, n = 0;
    char *b = malloc(cap);
    if (!b)
        return ENOMEM;
    for (;;) {
        if (n == cap) {
            /* Never more than one byte over the bound: that byte tells. */
            size_t ncap = cap * 2 > (size_t)MAP_FILE_MAX + 1
                              ? (size_t)MAP_FILE_MAX + 1
                              : cap * 2;
            char *nb = realloc(b, ncap);
            if (!nb) {
                free(b);
                return ENOMEM;
            }
            b = nb;
            cap = ncap;
        }
        ssize_t got = read(fd, b + n, cap - n);
        if (got < 0 && errno == EINTR)
            continue;
        if (got < 0) {
            int e = errno;
            free(b);
            return e;
        }
        if (got == 0)
            break; /* end of file */
        n += (size_t)got;
        if (n > MAP_FILE_MAX) {
            free(b);
            return READ_TOO_LARGE;
        }
    }
    *buf = b;
    *len = n;
    return 0;
}

/* Read the whole regular file at path into *buf (malloc'ed, *len bytes).
 * Returns 0, or -1 with "PATH: message" written. */
static int read_file(const char *path, char **buf, size_t *len, char *err,
                     size_t errlen)
{
    struct stat st;
    if (stat(path, &st) < 0) {
        report_file(err, errlen, path, "%s", strerror(errno));
        return -1;
    }
    if (!S_ISREG(st.st_mode)) {
        report_file(err, errlen, path, "not a regular file");
        return -1;
    }
    int fd = open(path, O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
    if (fd < 0) {
        report_file(err, errlen, path, "%s", strerror(errno));
        return -1;
    }
    /* The path may name something else by now: what counts is what was
     * opened. */
    int e = fstat(fd, &st) < 0 ? errno : 0;
    if (e == 0 && !S_ISREG(st.st_mode)) {
        report_file(err, errlen, path, "not a regular file");
        close(fd);
        return -1;
    }
    if (e == 0)
        e = st.st_size > MAP_FILE_MAX ? READ_TOO_LARGE
                                      : read_all(fd, (size_t)st.st_size, buf,
                                                 len);
    close(fd);
    if (e == READ_TOO_LARGE)
        report_file(err, errlen, path,
                    "file too large: a map file may have at most %d bytes",
                    MAP_FILE_MAX);
    else if (e != 0)
        report_file(err, errlen, path, "%s", strerror(e));
    return e == 0 ? 0 : -1;
}

int map_load(struct map *m, const char *path, char *err, size_t errlen)
{
    if (err && errlen > 0)
        err[0] = '\0';
    if (!path)
        path = "<null>";
    char *buf = NULL;
    size_t len = 0;
    if (read_file(path, &buf, &len, err, errlen) < 0)
        return -1;
    int r = map_parse(m, path, buf, len, err, errlen);
    free(buf);
    return r;
}

int map_load_default(struct map *m, char *err, size_t errlen)
{
    size_t len = 0;
    const char *text = map_default_text(&len);
    return map_parse(m, "<default>", text, len, err, errlen);
}

void map_free(struct map *m)
{
    if (!m)
        return;
    free(m->cells);
    free(m->doors);
    memset(m, 0, sizeof *m);
}

/*
 * fuzz_lineedit.c - libFuzzer target: bytes -> keys_decode -> lineedit, as
 * the session's name prompt and chat line use them.
 *
 * Input layout: data[0] picks the cap (low 3 bits: 1, 2, 16, 64, 200 or
 * LINEEDIT_MAX) and the number of split points (high 4 bits, 0..15); the
 * next that many bytes are the lengths of the first reads; the rest is
 * what the player typed.  It is fed twice: in those reads, and whole.
 *
 * Invariants, after every event:
 *  - the line is printable ASCII only (0x20..0x7e), NUL-terminated, its
 *    length lineedit_len() and never more than the cap;
 *  - it equals a model kept here from the same events ("what was typed
 *    minus the edits": characters added while there is room, Backspace
 *    takes the last off, Ctrl-U and Escape clear, everything else does
 *    nothing), and lineedit_key() said what the model did (changed, full,
 *    submitted, cancelled, ignored);
 *  - a submitted line is exactly the model's line (the harness then clears
 *    both, as the session does);
 *  - lineedit_view() leaves the end of the line and the cursor in a field
 *    of any width;
 * and at the end: the lines submitted and the line left are the same split
 * or whole (the decoder's state carries a sequence across reads).
 */
#include <stdbool.h>
#include <string.h>

#include "fuzz.h"
#include "keys.h"
#include "lineedit.h"

enum { SPLITS_MAX = 15, LOG_MAX = 1 << 16 };

static const size_t caps[] = {1, 2, 16, 64, 200, LINEEDIT_MAX,
                              LINEEDIT_MAX, 16};

/* Modifiers a text character may carry: the model's own copy of the rule. */
static const unsigned text_mods =
    KEYS_MOD_SHIFT | KEYS_MOD_CAPS_LOCK | KEYS_MOD_NUM_LOCK;

struct run {
    struct keys keys;
    struct lineedit ed;
    char model[LINEEDIT_MAX + 1];
    size_t mlen, cap;
    char log[LOG_MAX]; /* the submitted lines, each ended by '\n' */
    size_t log_len;
};

NO_COVERAGE static void check_line(const struct run *r)
{
    const char *t = lineedit_text(&r->ed);
    size_t n = lineedit_len(&r->ed);
    CHECK(n <= r->cap, "length %zu over the cap %zu", n, r->cap);
    CHECK(strlen(t) == n, "strlen %zu, length %zu", strlen(t), n);
    for (size_t i = 0; i < n; i++)
        CHECK(t[i] >= 0x20 && t[i] <= 0x7e, "byte %02x at %zu",
              (unsigned char)t[i], i);
    CHECK(n == r->mlen && memcmp(t, r->model, n) == 0,
          "line \"%s\", typed minus the edits \"%.*s\"", t, (int)r->mlen,
          r->model);
    for (size_t width = 0; width <= n + 2; width += 1 + width / 2) {
        size_t v = lineedit_view(&r->ed, width);
        CHECK(v <= n, "view starts at %zu of %zu", v, n);
        if (width > 0)
            CHECK(n - v + 1 <= width && (v == 0 || n - v + 1 == width),
                  "view %zu in %zu columns of a %zu line", v, width, n);
    }
}

/* What the model says an event does, applied to the model. */
NO_COVERAGE static enum lineedit_result model_key(struct run *r,
                                                  const struct keys_event *ev)
{
    if (ev->kind != KEYS_EV_KEY || ev->phase == KEYS_RELEASE)
        return LINEEDIT_IGNORED;
    switch (ev->key) {
    case KEYS_CHAR:
        if ((ev->mods & ~text_mods) || ev->ch < 0x20 || ev->ch > 0x7e)
            return LINEEDIT_IGNORED;
        if (r->mlen >= r->cap)
            return LINEEDIT_FULL;
        r->model[r->mlen++] = (char)ev->ch;
        return LINEEDIT_CHANGED;
    case KEYS_BACKSPACE:
        if (!r->mlen)
            return LINEEDIT_IGNORED;
        r->mlen--;
        return LINEEDIT_CHANGED;
    case KEYS_CTRL:
        if (ev->ch != 'u' || !r->mlen)
            return LINEEDIT_IGNORED;
        r->mlen = 0;
        return LINEEDIT_CHANGED;
    case KEYS_ENTER:
        return LINEEDIT_SUBMIT;
    case KEYS_ESCAPE:
        r->mlen = 0;
        return LINEEDIT_CANCEL;
    default:
        return LINEEDIT_IGNORED;
    }
}

static void event(struct run *r, const struct keys_event *ev)
{
    enum lineedit_result want = model_key(r, ev);
    if (want == LINEEDIT_SUBMIT) {
        /* what is submitted is what the model holds */
        check_line(r);
    }
    enum lineedit_result got = lineedit_key(&r->ed, ev);
    CHECK(got == want, "result %d, the model says %d (key %u ch %02x mods "
                       "%02x phase %u)",
          got, want, ev->key, ev->ch, ev->mods, ev->phase);
    if (got == LINEEDIT_SUBMIT) {
        size_t n = lineedit_len(&r->ed);
        if (r->log_len + n + 1 <= LOG_MAX) {
            memcpy(r->log + r->log_len, lineedit_text(&r->ed), n);
            r->log_len += n;
            r->log[r->log_len++] = '\n';
        }
        lineedit_clear(&r->ed);
        r->mlen = 0;
    }
    check_line(r);
}

static void feed(struct run *r, const unsigned char *in, size_t n)
{
    struct keys_event evs[256];
    while (n > 0) {
        size_t used = 0;
        size_t got = keys_decode(&r->keys, in, n, evs, 256, &used);
        for (size_t i = 0; i < got; i++)
            event(r, &evs[i]);
        in += used;
        n -= used;
    }
}

static void finish(struct run *r)
{
    struct keys_event ev;
    if (keys_flush(&r->keys, &ev, 1))
        event(r, &ev);
}

static void start(struct run *r, size_t cap)
{
    memset(r, 0, sizeof *r);
    keys_init(&r->keys);
    lineedit_init(&r->ed, cap);
    r->cap = cap;
    check_line(r);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size == 0)
        return 0;
    size_t cap = caps[data[0] & 7];
    size_t nsplit = (data[0] >> 4) & SPLITS_MAX;
    if (nsplit > size - 1)
        nsplit = size - 1;
    const unsigned char *lens = data + 1;
    const unsigned char *in = data + 1 + nsplit;
    size_t n = size - 1 - nsplit;

    static struct run a, b;
    start(&a, cap);
    size_t at = 0;
    for (size_t i = 0; i <= nsplit; i++) {
        size_t len = i < nsplit ? lens[i] : n - at;
        if (len > n - at)
            len = n - at;
        feed(&a, in + at, len);
        at += len;
    }
    finish(&a);

    start(&b, cap);
    feed(&b, in, n);
    finish(&b);

    CHECK(a.log_len == b.log_len && memcmp(a.log, b.log, a.log_len) == 0,
          "submitted lines differ split (%zu bytes) and whole (%zu)",
          a.log_len, b.log_len);
    CHECK(strcmp(lineedit_text(&a.ed), lineedit_text(&b.ed)) == 0,
          "the line left differs split and whole");
    return 0;
}

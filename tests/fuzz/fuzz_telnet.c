/*
 * fuzz_telnet.c - the telnet parser and the key decoder together, as the
 * server drives them: socket bytes -> telnet_feed() -> keys_decode().
 *
 * Input: byte 0 holds the number of split points (low 4 bits) and flags
 * (high bits); then one byte per split point, the length of each piece (0
 * allowed); the rest is the byte stream a client sends.  The stream is fed
 * in those pieces, every buffer exactly as large as the header promises is
 * enough (heap blocks of that size, so ASan sees a single byte too many),
 * and then fed again in one piece: the two runs must agree on everything,
 * since a command cut anywhere by the network must decode exactly as if it
 * came whole.
 *
 * Invariants checked:
 *  - telnet_feed() of n bytes: returns 0, at most n data bytes, at most
 *    TELNET_REPLY_MAX(n) reply bytes, nothing counted as dropped;
 *  - replies are whole commands: IAC WILL/WONT/DO/DONT opt, agreeing only
 *    to the options we support, and at most one TTYPE SEND;
 *  - width and height stay in 1..TELNET_SIZE_MAX, and change only with a
 *    RESIZE event (which implies a NAWS event); the terminal type is a
 *    printable name of at most TELNET_TTYPE_MAX characters;
 *  - no data byte is a CR (every Enter became '\n'), and data run through
 *    telnet_escape() and a fresh parser comes back unchanged, with no reply;
 *  - keys_decode() with cap >= n consumes everything and writes at most n
 *    events; with cap 0 it consumes nothing; fed with cap 1 in a loop
 *    (resuming at *consumed) it yields the same events as in one call;
 *  - every event is well formed: a known kind; a key's character is
 *    printable ASCII (KEYS_CHAR) or a letter a-z (KEYS_CTRL) and 0
 *    otherwise, its phase one of three; a cursor report's row and column
 *    >= 1; the fields that do not apply are 0; keys_event_str() fits in
 *    KEYS_EVENT_STR_MAX;
 *  - no event from nothing: data without ESC fed to a decoder holding
 *    nothing yields exactly one key per byte that is a key by itself
 *    (printable ASCII, CR, LF, Tab, Backspace, Ctrl-letter) and nothing
 *    for the others (NUL, 0x1c-0x1f, bytes >= 0x80); a flush yields an
 *    event only if keys_pending() said so, and then only an Escape press;
 *  - the decoder's state is the same after the pieces as after one piece;
 *  - the events of the pieces are those of the whole, but TTYPE_DONE,
 *    which a later WILL TTYPE in the same call takes back: split, it may
 *    come in a piece before the WILL (see the check).
 */
#include <stdbool.h>
#include <string.h>

#include "fuzz.h"
#include "keys.h"
#include "telnet.h"

enum { SPLITS_MAX = 15 };

struct bytes {
    unsigned char *p;
    size_t len, cap;
};

static void bytes_add(struct bytes *b, const void *p, size_t n)
{
    if (b->len + n > b->cap) {
        size_t cap = b->cap ? b->cap * 2 : 256;
        while (cap < b->len + n)
            cap *= 2;
        b->p = realloc(b->p, cap);
        CHECK(b->p != NULL, "out of memory");
        b->cap = cap;
    }
    if (n)
        memcpy(b->p + b->len, p, n);
    b->len += n;
}

static void check_state(const struct telnet *t)
{
    unsigned w = telnet_width(t), h = telnet_height(t);
    CHECK(w >= 1 && w <= TELNET_SIZE_MAX, "width %u", w);
    CHECK(h >= 1 && h <= TELNET_SIZE_MAX, "height %u", h);
    const char *tt = telnet_ttype(t);
    size_t n = strnlen(tt, TELNET_TTYPE_MAX + 1);
    CHECK(n <= TELNET_TTYPE_MAX, "ttype longer than %d", TELNET_TTYPE_MAX);
    for (size_t i = 0; i < n; i++)
        CHECK(tt[i] > 0x20 && tt[i] < 0x7f, "ttype byte %02x",
              (unsigned char)tt[i]);
    CHECK(t->stats.dropped == 0, "%lu bytes dropped", t->stats.dropped);
    CHECK(telnet_char_mode(t) == (telnet_us_on(t, TELNET_OPT_ECHO) &&
                                  telnet_us_on(t, TELNET_OPT_SGA)),
          "char mode");
}

/* Replies must be whole commands, agreeing only to what we support. */
static void check_replies(const unsigned char *r, size_t n)
{
    static const unsigned char ttype_send[TELNET_TTYPE_SEND_LEN] = {
        TELNET_IAC, TELNET_SB, TELNET_OPT_TTYPE, TELNET_TTYPE_SEND,
        TELNET_IAC, TELNET_SE};
    int sends = 0;
    size_t i = 0;
    while (i < n) {
        CHECK(r[i] == TELNET_IAC, "reply byte %zu is %02x, not IAC", i, r[i]);
        CHECK(i + 1 < n, "reply ends after IAC");
        if (r[i + 1] == TELNET_SB) {
            CHECK(n - i >= sizeof ttype_send &&
                      memcmp(r + i, ttype_send, sizeof ttype_send) == 0,
                  "a subnegotiation other than TTYPE SEND");
            sends++;
            i += sizeof ttype_send;
            continue;
        }
        CHECK(i + 2 < n, "reply cut after its verb");
        unsigned char verb = r[i + 1], opt = r[i + 2];
        CHECK(verb >= TELNET_WILL && verb <= TELNET_DONT, "verb %u", verb);
        if (verb == TELNET_WILL)
            CHECK(opt == TELNET_OPT_ECHO || opt == TELNET_OPT_SGA,
                  "WILL %u", opt);
        if (verb == TELNET_DO)
            CHECK(opt == TELNET_OPT_SGA || opt == TELNET_OPT_NAWS ||
                      opt == TELNET_OPT_TTYPE,
                  "DO %u", opt);
        i += 3;
    }
    CHECK(sends <= TELNET_TTYPES_MAX, "%d TTYPE SENDs", sends);
}

/* One telnet_feed() with buffers of exactly the promised size. */
static void feed(struct telnet *t, const unsigned char *in, size_t n,
                 struct bytes *data, struct bytes *reply, unsigned *events)
{
    size_t rmax = TELNET_REPLY_MAX(n);
    unsigned char *dmem = malloc(n ? n : 1), *rmem = malloc(rmax);
    CHECK(dmem && rmem, "out of memory");
    struct buf d = buf_over(dmem, n), r = buf_over(rmem, rmax);
    unsigned w0 = telnet_width(t), h0 = telnet_height(t), ev = 0;
    int rc = telnet_feed(t, in, n, &d, &r, &ev);
    CHECK(rc == 0, "telnet_feed returned %d", rc);
    CHECK(d.len <= n, "%zu data bytes from %zu", d.len, n);
    CHECK(r.len <= rmax, "%zu reply bytes from %zu", r.len, n);
    CHECK(memchr(d.data, '\r', d.len) == NULL, "CR in the data");
    check_state(t);
    if (!(ev & TELNET_EV_RESIZE))
        CHECK(telnet_width(t) == w0 && telnet_height(t) == h0,
              "size changed without a RESIZE event");
    if (ev & TELNET_EV_RESIZE)
        CHECK(ev & TELNET_EV_NAWS, "RESIZE without NAWS");
    if (ev & TELNET_EV_TTYPE)
        CHECK(telnet_ttype(t)[0] != 0, "TTYPE event, empty type");
    if (ev & TELNET_EV_TTYPE_DONE)
        CHECK(telnet_ttype_done(t), "TTYPE_DONE event, cycle not done");
    {
        const char (*names)[TELNET_TTYPE_MAX + 1];
        int k = telnet_ttypes(t, &names);
        CHECK(k >= 0 && k <= TELNET_TTYPES_MAX, "%d names", k);
        for (int i = 0; i < k; i++)
            for (int j = 0; j < i; j++)
                CHECK(strcmp(names[i], names[j]) != 0, "a name twice");
    }
    bytes_add(data, d.data, d.len);
    bytes_add(reply, r.data, r.len);
    *events |= ev;
    free(dmem);
    free(rmem);
}

static void check_event(const struct keys_event *ev)
{
    char str[KEYS_EVENT_STR_MAX + 8];
    size_t n = keys_event_str(ev, str, sizeof str);
    CHECK(n > 0 && n < KEYS_EVENT_STR_MAX && strlen(str) == n,
          "event text of %zu bytes", n);
    switch (ev->kind) {
    case KEYS_EV_KEY:
        CHECK(ev->key > KEYS_KEY_NONE && ev->key < KEYS_KEY_COUNT, "key %u",
              ev->key);
        CHECK(ev->phase <= KEYS_RELEASE, "phase %u", ev->phase);
        if (ev->key == KEYS_CHAR)
            CHECK(ev->ch >= 0x20 && ev->ch <= 0x7e, "text byte %02x", ev->ch);
        else if (ev->key == KEYS_CTRL)
            CHECK(ev->ch >= 'a' && ev->ch <= 'z', "ctrl-%02x", ev->ch);
        else
            CHECK(ev->ch == 0, "%s with ch %02x", str, ev->ch);
        CHECK(ev->flags == 0 && ev->row == 0 && ev->col == 0, "%s", str);
        break;
    case KEYS_EV_CPR:
        CHECK(ev->row >= 1 && ev->col >= 1, "%s", str);
        CHECK(ev->key == 0 && ev->ch == 0 && ev->mods == 0 &&
                  ev->phase == 0 && ev->flags == 0,
              "%s", str);
        break;
    case KEYS_EV_KITTY_FLAGS:
        CHECK(ev->key == 0 && ev->ch == 0 && ev->mods == 0 &&
                  ev->phase == 0 && ev->row == 0 && ev->col == 0,
              "%s", str);
        break;
    default:
        CHECK(0, "event kind %u", ev->kind);
    }
}

/* The key a byte is by itself, outside any sequence (KEYS_KEY_NONE if
 * none): the oracle for data without ESC. */
static unsigned byte_key(unsigned char c)
{
    if (c >= 0x20 && c <= 0x7e)
        return KEYS_CHAR;
    if (c == '\r' || c == '\n')
        return KEYS_ENTER;
    if (c == '\t')
        return KEYS_TAB;
    if (c == 0x7f || c == 0x08)
        return KEYS_BACKSPACE;
    if (c >= 0x01 && c <= 0x1a)
        return KEYS_CTRL;
    return KEYS_KEY_NONE;
}

static void keys_all(struct keys *k, const unsigned char *in, size_t n,
                     struct bytes *evs)
{
    struct keys_event *out = malloc((n ? n : 1) * sizeof *out);
    CHECK(out != NULL, "out of memory");
    bool fresh = !keys_pending(k);
    size_t used = 12345;
    size_t ne = keys_decode(k, in, n, out, n, &used);
    CHECK(used == n, "keys consumed %zu of %zu with cap %zu", used, n, n);
    CHECK(ne <= n, "%zu events from %zu bytes", ne, n);
    for (size_t i = 0; i < ne; i++)
        check_event(&out[i]);
    if (fresh && (n == 0 || memchr(in, 0x1b, n) == NULL)) {
        size_t j = 0;
        for (size_t i = 0; i < n; i++) {
            unsigned want = byte_key(in[i]);
            if (want == KEYS_KEY_NONE)
                continue;
            CHECK(j < ne, "byte %zu (%02x) made no event", i, in[i]);
            CHECK(out[j].kind == KEYS_EV_KEY && out[j].key == want &&
                      out[j].phase == KEYS_PRESS,
                  "byte %02x made key %u", in[i], out[j].key);
            if (want == KEYS_CHAR)
                CHECK(out[j].ch == in[i] && out[j].mods == 0, "text %02x",
                      in[i]);
            j++;
        }
        CHECK(j == ne, "%zu events from %zu keys without ESC", ne, j);
    }
    if (ne)
        bytes_add(evs, out, ne * sizeof *out);
    CHECK(k->len <= KEYS_SEQ_MAX, "sequence length %u", k->len);
    free(out);
}

/* Flush, as the caller does when input pauses; the event (if any) is
 * appended to evs. */
static void keys_end(struct keys *k, struct bytes *evs)
{
    struct keys_event ev;
    bool pending = keys_pending(k);
    CHECK(keys_flush(k, &ev, 0) == 0 && keys_pending(k) == pending,
          "flush with cap 0 changed something");
    size_t got = keys_flush(k, &ev, 1);
    CHECK(got <= 1, "%zu events from a flush", got);
    CHECK(!keys_pending(k), "pending after a flush");
    if (got) {
        CHECK(pending, "a flushed event from nothing");
        CHECK(ev.kind == KEYS_EV_KEY && ev.key == KEYS_ESCAPE &&
                  ev.phase == KEYS_PRESS && ev.mods == 0,
              "flushed something else than an Escape");
        check_event(&ev);
        bytes_add(evs, &ev, sizeof ev);
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size == 0)
        return 0;
    size_t nsplit = data[0] & SPLITS_MAX;
    bool start = !(data[0] & 0x10);
    if (nsplit > size - 1)
        nsplit = size - 1;
    const unsigned char *lens = data + 1;
    const unsigned char *in = data + 1 + nsplit;
    size_t n = size - 1 - nsplit;

    /* Split: the pieces, then whatever is left. */
    struct telnet ta, tb;
    struct keys ka, kb;
    struct bytes da = {0}, ra = {0}, db = {0}, rb = {0}, aa = {0}, ab = {0};
    unsigned eva = 0, evb = 0;
    unsigned char startbuf[TELNET_START_LEN];
    telnet_init(&ta);
    telnet_init(&tb);
    keys_init(&ka);
    keys_init(&kb);
    if (start) {
        struct buf b = buf_over(startbuf, sizeof startbuf);
        CHECK(telnet_start(&ta, &b) == 0 && b.len == TELNET_START_LEN,
              "telnet_start");
        b = buf_over(startbuf, sizeof startbuf);
        CHECK(telnet_start(&tb, &b) == 0, "telnet_start");
    }
    size_t at = 0;
    for (size_t i = 0; i <= nsplit; i++) {
        size_t len = i < nsplit ? lens[i] : n - at;
        if (len > n - at)
            len = n - at;
        size_t d0 = da.len;
        feed(&ta, in + at, len, &da, &ra, &eva);
        keys_all(&ka, da.p ? da.p + d0 : NULL, da.len - d0, &aa);
        at += len;
    }
    CHECK(at == n, "pieces cover %zu of %zu", at, n);

    /* Whole. */
    feed(&tb, in, n, &db, &rb, &evb);
    CHECK(da.len == db.len && (da.len == 0 || !memcmp(da.p, db.p, da.len)),
          "data differs when split (%zu vs %zu bytes)", da.len, db.len);
    CHECK(ra.len == rb.len && (ra.len == 0 || !memcmp(ra.p, rb.p, ra.len)),
          "replies differ when split (%zu vs %zu bytes)", ra.len, rb.len);
    /* The same events, but for one that a call can take back: a client
     * that refused TTYPE (the cycle ends: TTYPE_DONE) and then agrees
     * starts the cycle again, and a feed holding both reports neither
     * (the server reads telnet_ttype_done(), compared with the state
     * below, not the event).  Cut between the two, the first piece
     * reports the end; a whole feed that reports it, a split one must. */
    CHECK((eva & ~(unsigned)TELNET_EV_TTYPE_DONE) ==
              (evb & ~(unsigned)TELNET_EV_TTYPE_DONE),
          "events %x split, %x whole", eva, evb);
    CHECK(!(evb & TELNET_EV_TTYPE_DONE) || (eva & TELNET_EV_TTYPE_DONE),
          "TTYPE_DONE whole, not split");
    CHECK(memcmp(&ta, &tb, sizeof ta) == 0, "state differs when split");
    check_replies(rb.p, rb.len);

    /* Keys with a cap of 1, resuming where each call stopped. */
    struct keys_event one;
    size_t used = 99;
    CHECK(keys_decode(&kb, db.p, db.len, &one, 0, &used) == 0 && used == 0,
          "cap 0 consumed %zu", used);
    for (size_t i = 0; i < db.len;) {
        size_t got = keys_decode(&kb, db.p + i, db.len - i, &one, 1, &used);
        CHECK(got <= 1, "%zu events with cap 1", got);
        CHECK(used >= 1 && used <= db.len - i, "consumed %zu", used);
        CHECK(got == 1 || used == db.len - i, "stopped without an event");
        if (got) {
            check_event(&one);
            bytes_add(&ab, &one, sizeof one);
        }
        i += used;
    }
    CHECK(memcmp(&ka, &kb, sizeof ka) == 0, "key state differs");
    keys_end(&ka, &aa);
    keys_end(&kb, &ab);
    CHECK(aa.len == ab.len && (aa.len == 0 || !memcmp(aa.p, ab.p, aa.len)),
          "keys differ with cap 1 (%zu vs %zu events)",
          aa.len / sizeof one, ab.len / sizeof one);

    /* Escaped data goes through a fresh parser unchanged. */
    struct bytes esc = {0}, de = {0}, re = {0};
    unsigned eve = 0;
    unsigned char *em = malloc(2 * db.len + 1);
    CHECK(em != NULL, "out of memory");
    struct buf eb = buf_over(em, 2 * db.len);
    CHECK(telnet_escape(db.p, db.len, &eb) == 0, "telnet_escape");
    if (db.len) {
        struct buf small = buf_over(em, eb.len - 1);
        CHECK(telnet_escape(db.p, db.len, &small) == -1 && small.len == 0,
              "telnet_escape into too small a buffer");
    }
    bytes_add(&esc, em, eb.len);
    struct telnet tc;
    telnet_init(&tc);
    feed(&tc, esc.p, esc.len, &de, &re, &eve);
    CHECK(de.len == db.len && (de.len == 0 || !memcmp(de.p, db.p, de.len)),
          "escape round trip changed the data");
    CHECK(re.len == 0 && eve == 0, "escaped data made replies or events");

    free(em);
    free(esc.p);
    free(de.p);
    free(re.p);
    free(da.p);
    free(ra.p);
    free(db.p);
    free(rb.p);
    free(aa.p);
    free(ab.p);
    return 0;
}

/*
 * buf.h - a bounded byte buffer that pure modules append their output to.
 *
 * The caller owns `data` (cap bytes) and decides its size once; appending
 * never allocates.  An append that does not fit writes nothing and returns
 * -1, so a producer can check one return value per message and a buffer never
 * holds half a message.
 */
#ifndef W3D_BUF_H
#define W3D_BUF_H

#include <stddef.h>
#include <string.h>

struct buf {
    unsigned char *data; /* cap bytes, caller-owned */
    size_t len;          /* bytes used */
    size_t cap;          /* bytes available in data */
};

/* A buffer over caller storage `mem` of `cap` bytes, empty. */
static inline struct buf buf_over(void *mem, size_t cap)
{
    struct buf b = {(unsigned char *)mem, 0, cap};
    return b;
}

/* Bytes still free. */
static inline size_t buf_room(const struct buf *b)
{
    return b->cap - b->len;
}

/* Append n bytes; 0, or -1 (nothing written) if they do not fit. */
static inline int buf_put(struct buf *b, const void *p, size_t n)
{
    if (n > buf_room(b))
        return -1;
    if (n)
        memcpy(b->data + b->len, p, n);
    b->len += n;
    return 0;
}

/* Append one byte; 0 or -1 as buf_put(). */
static inline int buf_byte(struct buf *b, unsigned char c)
{
    if (b->len >= b->cap)
        return -1;
    b->data[b->len++] = c;
    return 0;
}

/* Append a NUL-terminated string (without the NUL); 0 or -1. */
static inline int buf_str(struct buf *b, const char *s)
{
    return buf_put(b, s, strlen(s));
}

#endif

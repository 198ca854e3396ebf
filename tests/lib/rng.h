/*
 * rng.h - the small seeded generators of the tests and benchmarks.  Each
 * caller keeps its own state, so every run sees the same inputs; the engine
 * has its own (world.c) and none of these is shared with it.
 */
#ifndef W3D_TEST_RNG_H
#define W3D_TEST_RNG_H

#include <stdint.h>

/* splitmix64: 64 good bits per call from any state. */
static inline uint64_t rng_splitmix64(uint64_t *s)
{
    uint64_t z = (*s += 0x9e3779b97f4a7c15u);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9u;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebu;
    return z ^ (z >> 31);
}

/* xorshift64* (state must not be 0). */
static inline uint64_t rng_xorshift64star(uint64_t *s)
{
    *s ^= *s >> 12;
    *s ^= *s << 25;
    *s ^= *s >> 27;
    return *s * 2685821657736338717ULL;
}

/* xorshift64 (13, 7, 17; state must not be 0): cheapest, for fuzz-like
 * byte streams. */
static inline uint64_t rng_xorshift64(uint64_t *s)
{
    *s ^= *s << 13;
    *s ^= *s >> 7;
    *s ^= *s << 17;
    return *s;
}

#endif

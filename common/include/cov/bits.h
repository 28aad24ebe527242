/* Bit sets of 64-bit words, portable (no compiler builtins: the same code
 * on the host and on a Cortex-M4F without libgcc's helpers). */
#ifndef COV_BITS_H
#define COV_BITS_H

#include <stdint.h>

/* The number of bits set in v (SWAR: a fixed number of operations). */
static inline int cov_popcount64(uint64_t v)
{
    v = v - ((v >> 1) & 0x5555555555555555ULL);
    v = (v & 0x3333333333333333ULL) + ((v >> 2) & 0x3333333333333333ULL);
    v = (v + (v >> 4)) & 0x0f0f0f0f0f0f0f0fULL;
    return (int)((v * 0x0101010101010101ULL) >> 56);
}

/* The index of the lowest bit set in v (v != 0): the bits below it. */
static inline int cov_ctz64(uint64_t v)
{
    return cov_popcount64((v & (~v + 1)) - 1);
}

#endif

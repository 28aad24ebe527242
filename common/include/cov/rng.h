/* PCG32 (M. E. O'Neill, "PCG: A family of simple fast space-efficient
 * statistically good algorithms for random number generation", 2014), the
 * XSH-RR 64/32 variant: 64-bit LCG state, 32-bit output. Portable and exact:
 * only 64-bit integer arithmetic, so a seed gives the same stream on every
 * platform. Header-only, no globals.
 *
 * Every stream of the project (the second argument of cov_rng_seed) is
 * named here, so that no two uses share one by accident:
 *   COV_STREAM_STARTS  episode start positions drawn by the simulator
 *   COV_STREAM_SHARED  the correlation device every drone holds a copy of
 *   COV_STREAM_EVAL    greedy evaluation (starts and tie-breaks)
 *   COV_STREAM_BENCH_THETA, COV_STREAM_BENCH_STATES, COV_STREAM_BENCH_3D
 *                      the target benchmarks' random theta and states
 *   COV_STREAM_DROP + (sender + 1)  the test-only message loss of a node
 *                      (--drop; sender -1 is the simulator)
 *   COV_STREAM_SERIAL + id  the test-only corruption of drone id's serial
 *                      frames (covbridge --serial-corrupt)
 */
#ifndef COV_RNG_H
#define COV_RNG_H

#include <stdint.h>

enum {
    COV_STREAM_STARTS = 1,
    COV_STREAM_SHARED = 2,
    COV_STREAM_EVAL = 3,
    COV_STREAM_BENCH_THETA = 7,
    COV_STREAM_BENCH_STATES = 11,
    COV_STREAM_BENCH_3D = 13,
    COV_STREAM_SERIAL = 77,  /* + the drone's id */
    COV_STREAM_DROP = 100    /* + the sender + 1 */
};

typedef struct cov_rng {
    uint64_t state;
    uint64_t inc; /* always odd */
} cov_rng;

static inline uint32_t cov_rng_next(cov_rng *r)
{
    uint64_t old = r->state;
    r->state = old * 6364136223846793005ULL + r->inc;
    uint32_t xorshifted = (uint32_t)(((old >> 18u) ^ old) >> 27u);
    uint32_t rot = (uint32_t)(old >> 59u);
    return (xorshifted >> rot) | (xorshifted << ((32u - rot) & 31u));
}

/* pcg32_srandom_r: seed is the starting state, stream selects the sequence. */
static inline void cov_rng_seed(cov_rng *r, uint64_t seed, uint64_t stream)
{
    r->state = 0u;
    r->inc = (stream << 1u) | 1u;
    (void)cov_rng_next(r);
    r->state += seed;
    (void)cov_rng_next(r);
}

/* Uniform integer in [0, bound), bound >= 1, without modulo bias
 * (rejection of the low 2^32 mod bound values). */
static inline uint32_t cov_rng_below(cov_rng *r, uint32_t bound)
{
    uint32_t threshold = (uint32_t)(-bound) % bound;
    for (;;) {
        uint32_t v = cov_rng_next(r);
        if (v >= threshold)
            return v % bound;
    }
}

/* Uniform double in [0, 1) with 53 random bits (two draws). */
static inline double cov_rng_uniform(cov_rng *r)
{
    uint64_t hi = cov_rng_next(r) >> 5;  /* 27 bits */
    uint64_t lo = cov_rng_next(r) >> 6;  /* 26 bits */
    return (double)((hi << 26) | lo) * (1.0 / 9007199254740992.0);
}

#endif

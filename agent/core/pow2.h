/* Exact power-of-two scaling without libm. ldexp and frexp would be exact
 * too, but newlib's set errno, which pulls its 1 KB reentrancy state into a
 * bare-metal image; these are plain IEEE-754 bit operations and multiplies.
 * Internal to the agent core. */
#ifndef COV_POW2_H
#define COV_POW2_H

#include <stdint.h>
#include <string.h>

/* 2^k for -1022 <= k <= 1023 (a normal double), from its bits. */
static inline double cov_pow2(int k)
{
    uint64_t b = (uint64_t)(k + 1023) << 52;
    double d;
    memcpy(&d, &b, sizeof d);
    return d;
}

/* x * 2^k with a single rounding, as ldexp(x, k): out-of-range k is first
 * folded by exact steps (bringing x down by 2^-1022 * 2^53 keeps the one
 * rounding for the last multiply, so subnormal results round once). */
static inline double cov_scale2(double x, int k)
{
    if (k > 1023) {
        x *= 0x1p1023;
        k -= 1023;
        if (k > 1023) {
            x *= 0x1p1023;
            k -= 1023;
            if (k > 1023)
                k = 1023;
        }
    } else if (k < -1022) {
        x *= 0x1p-969; /* 2^-1022 * 2^53 */
        k += 969;
        if (k < -1022) {
            x *= 0x1p-969;
            k += 969;
            if (k < -1022)
                k = -1022;
        }
    }
    return x * cov_pow2(k);
}

/* For finite m > 0, the e with m = f 2^e and 0.5 <= f < 1 (frexp's). */
static inline int cov_exponent2(double m)
{
    uint64_t b;
    memcpy(&b, &m, sizeof b);
    int ex = (int)((b >> 52) & 0x7ff);
    if (ex == 0) { /* subnormal: normalise exactly first */
        m *= 0x1p54;
        memcpy(&b, &m, sizeof b);
        return (int)((b >> 52) & 0x7ff) - 1022 - 54;
    }
    return ex - 1022;
}

#endif

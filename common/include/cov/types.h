/* Scalar types shared by the portable cores. */
#ifndef COV_TYPES_H
#define COV_TYPES_H

#include <stdint.h>
#include "cov/cov_config.h"

/* The real type of theta and of every Q value. IEEE single by default (as on
 * a Cortex-M4F with its single-precision FPU); double when the build sets
 * COV_REAL_DOUBLE. The LP solver always works in double internally. */
#if COV_REAL_DOUBLE
typedef double cov_real;
#else
typedef float cov_real;
#endif

/* Six individual actions per drone, in this order everywhere (the paper's
 * left/right, backward/forward, down/up). */
enum cov_action {
    COV_XM = 0, /* x - 1 */
    COV_XP = 1, /* x + 1 */
    COV_YM = 2, /* y - 1 */
    COV_YP = 3, /* y + 1 */
    COV_ZM = 4, /* z - 1 (down) */
    COV_ZP = 5, /* z + 1 (up) */
    COV_NUM_ACTIONS = 6
};

/* A joint action A = sum_i a_i 6^i (drone 0's action fastest): 64 bits, so
 * that a team of up to 24 drones has one index per joint action. */
typedef int64_t cov_joint;

/* A drone's cell. Altitude z is 1 .. nz-1; z = 0 is the ground. */
typedef struct cov_pos {
    uint8_t x, y, z;
} cov_pos;

/* The joint state: every drone's cell, drone 0 first. */
typedef struct cov_state {
    cov_pos p[COV_MAX_DRONES];
} cov_state;

/* The learning methods ([learning] method): the paper's (Algorithm 1 as
 * published, the default) and the improved one (cov/agent.h). */
#define COV_METHOD_PAPER 0
#define COV_METHOD_IMPROVED 1

#endif

/* Format of the agent-core test vectors (port/vectors/NAME.h, written by
 * covvectors on the host, replayed by the firmware on the target).
 *
 * A run is a window of `nsteps` consecutive training steps of a real
 * training run (host/learn/trainer.c's order of events), starting after `k0` steps
 * of training from scratch. Given theta and the correlation device at the
 * window's start, and the world's transitions (s, s2, terminal, rewards) of
 * each step, the agent core alone must reproduce, bit for bit: epsilon, the
 * joint action and how it was chosen, the correlation device after the
 * decision, every drone's TD error, and theta after every update. Floating
 * values are stored as their IEEE-754 bit patterns (theta: binary32, the
 * rest binary64), so "equal" means identical bits. */
#ifndef COV_VECTORS_H
#define COV_VECTORS_H

#include <stdint.h>
#include <string.h>

/* The bit patterns the vectors store, and back (exact: memcpy of IEEE-754). */
static inline uint64_t cov_vec_bits64(double x)
{
    uint64_t u;
    memcpy(&u, &x, sizeof u);
    return u;
}

static inline double cov_vec_dbl(uint64_t u)
{
    double x;
    memcpy(&x, &u, sizeof x);
    return x;
}

static inline uint32_t cov_vec_bits32(float x)
{
    uint32_t u;
    memcpy(&u, &x, sizeof u);
    return u;
}

#define COV_VEC_FORMAT 1
#define COV_VEC_MAX_DRONES 3

typedef struct cov_vec_step {
    uint8_t s[COV_VEC_MAX_DRONES][3];   /* joint state before: x, y, z per drone */
    uint8_t s2[COV_VEC_MAX_DRONES][3];  /* after the world's step */
    uint8_t terminal;                   /* s2 is a success state */
    uint8_t explored;                   /* cov_decision.explored */
    uint8_t used_lp;                    /* cov_decision.used_lp */
    uint8_t lp_status;                  /* cov_decision.lp_status */
    int16_t joint;                      /* cov_decision.joint */
    int16_t ties;                       /* cov_decision.ties */
    uint64_t eps;                       /* epsilon of this step (binary64 bits) */
    uint64_t rng_after;                 /* correlation device state after deciding */
    uint64_t reward[COV_VEC_MAX_DRONES];  /* r_i (binary64 bits) */
    uint64_t delta[COV_VEC_MAX_DRONES];   /* TD error of drone i (binary64 bits) */
    uint64_t digest[COV_VEC_MAX_DRONES];  /* cov_agent_digest of theta_j after the step */
} cov_vec_step;

typedef struct cov_vec_run {
    const char *name;          /* e.g. "exp1-baseline" */
    const char *source;        /* configuration and overrides it came from */
    int format;                /* COV_VEC_FORMAT */
    int n, nx, ny, nz;         /* team and grid */
    uint64_t gamma, alpha;     /* binary64 bits */
    uint64_t eps_max, eps_min, eps_decay;
    uint64_t seed;             /* shared_seed of every agent */
    uint64_t lp_abs_tol, lp_rel_tol; /* cov_lp_options (binary64 bits) */
    int lp_max_pivots, lp_bland_after;
    int theta_len;             /* entries of one theta_j */
    uint64_t k0;               /* agent steps (k of Eq. 5) at the window's start */
    uint64_t rng_state0, rng_inc0;   /* correlation device at the window's start */
    uint32_t lp_solves0;       /* cov_agent.lp_solves at the window's start */
    uint32_t lp_solves_end;    /* ... and at its end */
    const uint32_t *theta0;    /* n * theta_len: theta_j at the start (binary32 bits) */
    const uint32_t *theta_end; /* n * theta_len: theta_j at the end */
    uint64_t digest0[COV_VEC_MAX_DRONES]; /* digests of theta0 */
    int nsteps;
    const cov_vec_step *steps;
} cov_vec_run;

#endif

/* Checkpoint files of a run: every theta, the training state and the
 * parameters it was trained with, behind a versioned header and a CRC-32. */
#ifndef COV_CKPT_H
#define COV_CKPT_H

#include <stddef.h>
#include <stdint.h>

#include "cov/agent.h"
#include "cov/config.h"
#include "cov/crc32.h"

/* ---- checkpoint of every theta (versioned header, dimensions, CRC) ---- */
#define COV_CKPT_VERSION 2
/* What the theta were trained with, checked when a run resumes. */
typedef struct cov_ckpt_params {
    double gamma, alpha, eps_max, eps_min, eps_decay, shaping;
    double fov_deg[2];
    uint32_t reward, max_steps;
    int32_t change_episode;
    uint32_t field_crc[2];  /* CRC-32 of each phase's field cells */
    /* the learning method; for method = improved its [improved] keys:
     * alpha, epsilon_min, epsilon_decay_episodes, q_init, lambda, step_cost
     * (a paper checkpoint has the 184-byte header of before, method 0; an
     * improved one 240 bytes, the method and these after byte 180) */
    int32_t method;
    double imp[6];
    uint32_t imp_flags;     /* improved: COV_CKPT_IMP_SHARE | _AVOID_STAY | _VIEW (at
                             * byte 232; zero in a checkpoint written before them) */
} cov_ckpt_params;

#define COV_CKPT_IMP_SHARE 1u
#define COV_CKPT_IMP_AVOID_STAY 2u
#define COV_CKPT_IMP_VIEW 4u
#define COV_CKPT_IMP_NO_CELLS 8u /* improved.cells = 0 (a checkpoint before it: cells) */
#define COV_CKPT_IMP_TILES_SHIFT 4 /* improved.tiles, bits 4-5 (0 before it) */
#define COV_CKPT_IMP_TILES (3u << COV_CKPT_IMP_TILES_SHIFT)
#define COV_CKPT_IMP_RELATIVE 64u /* improved.relative = 1 */
#define COV_CKPT_IMP_UNSEEN 128u  /* improved.unseen = 1 */
#define COV_CKPT_IMP_RANDOM 256u  /* trained on random fields (world.field = random): the
                                   * drones forgot their map at every episode, so the
                                   * theta evaluates on any field of its grid and team */
#define COV_CKPT_IMP_CAMERA 512u  /* improved.camera = inferred: theta ends with the
                                   * camera's estimates (nz entries after the map) */
#define COV_CKPT_IMP_RECENT_SHIFT 10 /* improved.recent, bits 10-14 (0 before it): theta
                                      * ends with the team's recent path */
#define COV_CKPT_IMP_RECENT (31u << COV_CKPT_IMP_RECENT_SHIFT)
#define COV_CKPT_IMP_FLAGS                                                                    \
    (COV_CKPT_IMP_SHARE | COV_CKPT_IMP_AVOID_STAY | COV_CKPT_IMP_VIEW | COV_CKPT_IMP_NO_CELLS | \
     COV_CKPT_IMP_TILES | COV_CKPT_IMP_RELATIVE | COV_CKPT_IMP_UNSEEN | COV_CKPT_IMP_RANDOM |  \
     COV_CKPT_IMP_CAMERA | COV_CKPT_IMP_RECENT)

typedef struct cov_ckpt_state {
    int n, nx, ny, nz, theta_len;
    int episodes_done;
    uint64_t steps;        /* k of Eq. 5 */
    uint64_t seed;         /* experiment seed */
    cov_rng shared;        /* the correlation device after episodes_done */
    cov_rng starts;        /* the simulator's start stream after episodes_done */
    uint32_t lp_solves;
    cov_ckpt_params params;
} cov_ckpt_state;

/* The parameters of a configuration as a checkpoint records them. */
void cov_ckpt_params_of(const cov_config *c, cov_ckpt_params *p);
/* 0 if the checkpoint's method is the configuration's; else -1 with e
 * saying which it is and how to run it. */
int cov_ckpt_method_check(const char *path, const cov_ckpt_params *ckpt,
                          const cov_ckpt_params *cfg, cov_error *e);
/* 0 if a and b agree (the method first); else -1 with e naming the first
 * difference. */
int cov_ckpt_params_check(const char *path, const cov_ckpt_params *ckpt,
                          const cov_ckpt_params *cfg, cov_error *e);

/* Writes atomically (temporary file, fsync, rename): an existing checkpoint
 * is never left half-written. theta[j] points at drone j's own theta. */
int cov_ckpt_write(const char *path, const cov_ckpt_state *st,
                   const cov_real *const theta[], cov_error *e);
/* Reads and verifies magic, version, real type, size and CRC; theta[j]
 * receives theta_len values each (capacity COV_THETA_MAX). */
int cov_ckpt_read(const char *path, cov_ckpt_state *st, cov_real *const theta[],
                  cov_error *e);

#endif

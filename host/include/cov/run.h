/* Training runs on the host: LCM logs, checkpoints, convergence metrics and
 * the in-process trainer shared by covtrain and the tests. */
#ifndef COV_RUN_H
#define COV_RUN_H

#include <stdint.h>
#include <stdio.h>

#include "cov/agent.h"
#include "cov/host.h"
#include "cov/learn.h"

/* ---- LCM event log written through the LCM library (lcm_eventlog) ---- */
typedef struct cov_evlog cov_evlog;
/* Opens path for writing; NULL with e set on failure. */
cov_evlog *cov_evlog_open(const char *path, cov_error *e);
/* Appends one event (flushed, so a crash leaves a valid log prefix). */
int cov_evlog_write(cov_evlog *l, const char *channel, int64_t utime, const void *data,
                    int len, cov_error *e);
int cov_evlog_close(cov_evlog *l, cov_error *e);

/* ---- checkpoint of every theta (versioned header, dimensions, CRC) ---- */
#define COV_CKPT_VERSION 2
/* What the theta were trained with, checked when a run resumes. */
typedef struct cov_ckpt_params {
    double gamma, alpha, eps_max, eps_min, eps_decay, shaping;
    double fov_deg[2];
    uint32_t reward, max_steps;
    int32_t change_episode;
    uint32_t field_crc[2];  /* CRC-32 of each phase's field cells */
} cov_ckpt_params;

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
/* 0 if a and b agree; else -1 with e naming the first difference. */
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
uint32_t cov_crc32(uint32_t crc, const void *data, size_t len);

/* ---- convergence (the paper's sense, on steps / optimal) ---- */
#define COV_ROLLING_WINDOW 50
/* Rolling median of v over the window ending at e, using entries >= lo that
 * are not NaN; NaN if none. */
double cov_rolling_median(const double *v, int lo, int e, int window);
/* The first episode e in [lo, hi) after which the rolling median (window
 * within [lo, e]) stays <= thr up to hi - 1; -1 if none. */
int cov_convergence(const double *ratio, int lo, int hi, int window, double thr);

/* ---- the in-process trainer ---- */
typedef struct cov_train_opts {
    const char *out_dir;      /* DIR for log.lcm, theta.ckpt, summary.txt */
    const char *resume;       /* checkpoint to continue from, or NULL */
    const char *eval_ckpt;    /* --eval: checkpoint to run greedily, or NULL */
    int eval_episodes;        /* --eval N */
    int force;                /* overwrite existing outputs in out_dir */
    int quiet;                /* no progress line */
    int checkpoint_every;     /* episodes between checkpoints (0: at the end only) */
} cov_train_opts;

typedef struct cov_train_result {
    int episodes;             /* episodes trained in this run */
    uint64_t steps;           /* env steps in this run */
    double wall_s;
    int conv3, conv5;         /* convergence episode, -1 never */
    int reconv3, reconv5;     /* episodes after the change, -1 never or no change */
    double eval_rate[2], eval_ratio[2]; /* greedy at the change and at the end */
    int eval_episode[2];
    uint32_t lp_solves;
} cov_train_result;

/* Runs the experiment of c; 0 on success, -1 with e set. */
int cov_train(const cov_config *c, const cov_train_opts *o, cov_train_result *res,
              cov_error *e);

#endif

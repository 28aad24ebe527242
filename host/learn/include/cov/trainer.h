/* The in-process trainer (covtrain): the simulator core and n agent cores in
 * one process, the reference the multi-process system matches bit for bit. */
#ifndef COV_TRAINER_H
#define COV_TRAINER_H

#include <stdint.h>
#include <stdio.h>

#include "cov/agent.h"
#include "cov/ckpt.h"
#include "cov/config.h"
#include "cov/evlog.h"
#include "cov/learn.h"
#include "cov/metrics.h"
#include "cov/optimal.h"

/* ---- the in-process trainer ---- */
typedef struct cov_train_opts {
    const char *out_dir;      /* DIR for log.lcm, theta.ckpt, summary.txt */
    const char *resume;       /* checkpoint to continue from, or NULL */
    const char *eval_ckpt;    /* --eval: checkpoint to run greedily, or NULL */
    int eval_episodes;        /* --eval N */
    int force;                /* overwrite existing outputs in out_dir */
    int quiet;                /* no progress line */
    int checkpoint_every;     /* episodes between checkpoints (0: at the end only) */
    int64_t run_id;           /* the run id the summaries carry (covrun's, to compare) */
    int check_replicas;       /* compare every copy's digest after every episode
                               * (else at checkpoints and at the end) */
    const char *oracle_cache; /* folder of the oracle tables' cache (a table that costs
                               * more than COV_ORACLE_CACHE_WORK): NULL, the out_dir's
                               * parent (next to the other runs), or out_dir itself
                               * when that parent is the working folder; "": none */
} cov_train_opts;

/* The oracle tables worth a cache file: states x drones above this (the
 * backward search's time goes with it: 3 drones on 7x7x4, 9.5 million,
 * about 60 ms, read back in about 7; 3 drones on 6x6x3 and 7x7x3, 1.1 and
 * 2.8 million, 6 and 17 ms, are computed) */
#define COV_ORACLE_CACHE_WORK 8000000ull

typedef struct cov_train_result {
    int episodes;             /* episodes trained in this run */
    uint64_t steps;           /* env steps in this run */
    double wall_s;
    int conv3, conv5;         /* convergence episode, -1 never */
    int reconv3, reconv5;     /* episodes after the change, -1 never or no change */
    double eval_rate[2], eval_ratio[2]; /* greedy at the change and at the end */
    int eval_episode[2];
    uint32_t lp_solves;
    uint64_t seed;            /* the seed the streams came from (a resumed run: its checkpoint's) */
    int conv_from;            /* convergence counted from this episode (0 unless the earlier
                                 episodes of a resumed run were not found) */
    uint32_t lp_failures;     /* of which did not return an optimal solution */
    int resumed_at;           /* a resumed run: the episodes its checkpoint held, else 0 */
    uint64_t total_steps;     /* env steps of the whole run, the resumed part included */
    int oracle_cached;        /* oracle tables read from the cache */
    int oracle_tables;        /* 1: every phase's oracle is a table (every optimum exact) */
    int optimal_exact;        /* the run's episodes whose optimum is exact */
    int optimal_bounds;       /* ... an admissible lower bound (cov_optimal_get) */
} cov_train_result;

/* Runs the experiment of c; 0 on success, -1 with e set. */
int cov_train(const cov_config *c, const cov_train_opts *o, cov_train_result *res,
              cov_error *e);

#endif

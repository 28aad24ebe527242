/* The summaries a run publishes and logs: COV_EVAL, COV_EPISODE and the
 * run's description COV_RUN (host/learn/messages.c). */
#ifndef COV_MESSAGES_H
#define COV_MESSAGES_H

#include "cov/config.h"
#include "cov/episodes.h"
#include "cov/eval.h"
#include "cov/sim.h"

/* Where encoded messages go: an LCM log (trainer) or lcm_publish (nodes). */
typedef int (*cov_sink_fn)(void *ctx, const char *channel, int64_t utime, const void *data,
                           int len, cov_error *e);
typedef struct cov_sink {
    cov_sink_fn fn;
    void *ctx;
    int64_t run;            /* the run id the summaries carry */
} cov_sink;

/* Encodes and emits a cov.eval_t (sender 0) on COV_EVAL. */
int cov_emit_eval(cov_sink *k, const cov_config *c, int ph, const cov_world *w, int episode,
                  uint64_t total_steps, int64_t seq, const cov_eval_result *r, cov_error *e);

/* Encodes and emits a cov.episode_t (sender -1) on COV_EPISODE. */
int cov_emit_episode(cov_sink *k, const cov_config *c, const cov_world *w,
                     const cov_episode_info *ep, int64_t seq, cov_error *e);

/* What a log's run is beyond its configuration: how it started. */
typedef struct cov_run_info {
    const char *kind;       /* "train" (covtrain, covrun) or "eval" (covtrain --eval) */
    const char *checkpoint; /* resumed from (train) or run greedily (eval); NULL: none */
    int first_episode;      /* the log's first episode (a resumed run's first) */
    int trained_episodes;   /* eval: training episodes in the checkpoint; train: first_episode */
    int eval_episodes;      /* eval: greedy episodes; train: 0 */
    uint64_t seed;          /* seed of the random streams (a resumed run: its checkpoint's) */
} cov_run_info;

/* Largest encoded cov.run_t: one UDP datagram for LCM, no fragments. */
#define COV_RUN_MAX_BYTES 60000

/* Encodes and emits the cov.run_t on COV_RUN (utime 0, sender -1, the first
 * event of every log) that describes the run: the configuration after every
 * override (INI text and the overrides as given), the grid, the field, FOV
 * and footprint half-widths (the simulator core's cov_world.half[]) of each
 * phase, the seed, rewards, evaluation settings, the programs' version and
 * git commit, and a CRC-32 of it all. info NULL: a fresh training run of c
 * (what the simulator node publishes). Nothing in it depends on the process
 * or the wall clock, so covtrain's and covrun's are identical. -1 with e set
 * (naming the configuration and the field) if it cannot be built. */
int cov_emit_run(cov_sink *k, const cov_config *c, const cov_run_info *info, cov_error *e);

#endif

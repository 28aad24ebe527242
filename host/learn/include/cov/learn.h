/* What the in-process trainer and the LCM nodes share, so that both run
 * Algorithm 1 with the same operations in the same order: agent parameters,
 * rewards, greedy evaluation, the episode and evaluation messages, the
 * checkpoint of a drone's copies. */
#ifndef COV_LEARN_H
#define COV_LEARN_H

#include <stdint.h>

#include "cov/agent.h"
#include "cov/config.h"
#include "cov/optimal.h"
#include "cov/sim.h"

/* Simulated clock of every message except heartbeats: 10 Hz control period. */
#define COV_UTIME_PER_STEP 100000LL

/* Where encoded messages go: an LCM log (trainer) or lcm_publish (nodes). */
typedef int (*cov_sink_fn)(void *ctx, const char *channel, int64_t utime, const void *data,
                           int len, cov_error *e);
typedef struct cov_sink {
    cov_sink_fn fn;
    void *ctx;
} cov_sink;

void cov_agent_params_from(const cov_config *c, int id, cov_agent_params *p);

/* Rewards of the transition s -> s2, per drone: Eq. 1 (r on success, else
 * 0); in shaped mode plus gamma phi_i(s2) - phi_i(s), the potential
 * phi_i = shaping * (own FOI cells - own cells another drone also sees) / |FOI|,
 * with phi = 0 after a success (potential-based shaping keeps Eq. 1's
 * optimal policies). */
void cov_rewards(const cov_config *c, const cov_world *w, const cov_state *s,
                 const cov_state *s2, int success, double r[]);

/* One env step of Algorithm 1 for a team of in-process drones, in the order
 * the multi-process system follows: every drone decides on its own copies
 * (they must agree: else -1 with e set), the world steps, the rewards, every
 * drone's TD error from its own theta before any update, then every drone
 * applies every error to its copies and ends the step. */
typedef struct cov_team_step {
    double eps;                     /* epsilon the decision used */
    cov_decision d;                 /* drone 0's decision (all agree) */
    cov_state s2;                   /* the state after the step */
    int success;                    /* s2 is a success state */
    double r[COV_MAX_DRONES];       /* each drone's reward */
    double delta[COV_MAX_DRONES];   /* each drone's TD error */
} cov_team_step;

int cov_team_step_run(const cov_config *c, const cov_world *w, cov_agent *team,
                      const cov_state *s, cov_team_step *out, cov_error *e);

/* Greedy episode from s (epsilon 0, ties from rng) on agent a's copies;
 * returns the steps to success, or -1 if cut at max_steps. Does not count
 * towards the agent's LP statistics. */
int cov_greedy_episode(cov_agent *a, const cov_world *w, cov_state *s, cov_rng *rng,
                       int max_steps);

/* Greedy evaluations happen after every eval_every-th episode, after the last
 * episode before the change, and at the end. */
int cov_eval_due(const cov_config *c, int done_eps);
/* Number of evaluations before episode `first` (to continue sequence numbers). */
int cov_evals_before(const cov_config *c, int first);

typedef struct cov_eval_result {
    int successes;
    double rate, mean_ratio, median_ratio; /* ratios -1 if no success */
} cov_eval_result;

/* Runs the fixed evaluation starts (eval_seed, COV_STREAM_EVAL) on a. */
int cov_evaluate(const cov_config *c, cov_agent *a, const cov_world *w, cov_optimal *opt,
                 cov_eval_result *r, cov_error *e);

/* Encodes and emits a cov.eval_t (sender 0) on COV_EVAL. */
int cov_emit_eval(cov_sink *k, const cov_config *c, int ph, const cov_world *w, int episode,
                  uint64_t total_steps, int64_t seq, const cov_eval_result *r, cov_error *e);

/* What one training episode did, as the simulator sees it. */
typedef struct cov_episode_info {
    int episode, phase, steps, optimal, success;
    double reward;
    uint64_t total_steps;   /* after the episode */
    uint32_t lp_solves;
    cov_state start, final;
} cov_episode_info;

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

/* The simulator's start stream after `episodes` episodes (each draws one
 * start with cov_reset in the world of its phase). */
void cov_starts_after(const cov_config *c, cov_world *const world[2], int episodes,
                      cov_rng *r);

/* Writes the checkpoint of drone `a`'s copies of every theta (bit-identical
 * to every drone's own, when the replicas agree); seed: the experiment seed
 * the streams came from. */
int cov_save_agent_ckpt(const char *path, const cov_config *c, const cov_agent *a,
                        int episodes_done, const cov_rng *starts, uint64_t seed, cov_error *e);

#endif

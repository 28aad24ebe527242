/* What the in-process trainer and the LCM nodes share, so that both run
 * Algorithm 1 with the same operations in the same order: agent parameters,
 * rewards, greedy evaluation, the episode and evaluation messages, the
 * checkpoint of a drone's copies. */
#ifndef COV_LEARN_H
#define COV_LEARN_H

#include <stdint.h>

#include "cov/agent.h"
#include "cov/ckpt.h"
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
    int64_t run;            /* the run id the summaries carry */
} cov_sink;

/* The agent parameters of a configuration: the paper's preset
 * (cov_agent_params_paper) with the configuration's learning keys. */
void cov_agent_params_from(const cov_config *c, int id, cov_agent_params *p);

/* cov_agent_init with a workspace of cov_agent_mem_size(p) bytes from the
 * heap (COV_AGENT_E_MEMORY: none left); cov_agent_free releases it (a
 * zeroed or freed agent: nothing). */
cov_agent_status cov_agent_new(cov_agent *a, const cov_agent_params *p);
void cov_agent_free(cov_agent *a);

/* The worlds of a run's phases (0: from episode 0; 1: from the change) and,
 * if asked, their optimal-length oracles. A phase whose field cannot be
 * covered is refused here, once for every program. Without a change both
 * slots hold phase 0's world. */
typedef struct cov_phases {
    int count;              /* 1, or 2 with a change */
    cov_world *world[2];
    cov_optimal opt[2];     /* status COV_ORACLE_TOO_LARGE and no memory without oracles */
} cov_phases;

int cov_phases_init(cov_phases *P, const cov_config *c, int with_oracle, cov_error *e);
/* The same, the oracles' tables kept in cache_dir (cov_optimal_init_cached;
 * NULL: none); *cached (may be NULL): how many were read from it. */
int cov_phases_init_cache(cov_phases *P, const cov_config *c, int with_oracle,
                          const char *cache_dir, int *cached, cov_error *e);
void cov_phases_fini(cov_phases *P);

/* What one training episode did, as the simulator sees it. */
typedef struct cov_episode_info {
    int episode, phase, steps, optimal, success;
    double reward;
    uint64_t total_steps;   /* after the episode */
    uint32_t lp_solves;
    uint32_t lp_failures;   /* of which the LP did not end COV_LP_OPTIMAL */
    cov_state start, final;
} cov_episode_info;

/* The world side of a run, as the in-process trainer and the simulator node
 * both play it: the phases, the start stream, and the episode under way. */
typedef struct cov_episodes {
    const cov_config *c;
    cov_phases P;
    cov_rng starts;            /* the simulator's start stream */
    uint64_t total;            /* env steps of the run so far */
    /* the episode under way */
    int ep, ph, t;             /* episode, its phase, steps taken */
    const cov_world *w;
    cov_state s, start;        /* the state now, the start */
    int optimal;               /* the oracle's length of the start (or COV_ORACLE_*) */
    int prev_joint;            /* the joint action that led to s; -1 at t = 0 */
    int success, truncated;    /* s ends the episode */
    double r[COV_MAX_DRONES];  /* the rewards of the step into s (0 at t = 0) */
    double reward;             /* rewards summed over the drones and the steps */
    uint32_t lp;               /* steps whose decision ran the LP */
    uint32_t lp_fail;          /* of which the LP did not end COV_LP_OPTIMAL */
    int team;                  /* cov_team_step_run: agents run (0: all n) */
    /* the team's decision at s, taken when s arrived (cov_team_step_run),
     * and drone 0's learning state just before and after it */
    int decided;
    double eps;
    cov_decision d;
    cov_agent_learning before, after;
} cov_episodes;

/* Phases with oracles, the start stream seeded from the configuration, at
 * episode 0. A resumed run then sets starts, ep and total. */
int cov_episodes_init(cov_episodes *E, const cov_config *c, cov_error *e);
/* The same, the oracles' tables kept in cache_dir (NULL: none). */
int cov_episodes_init_cache(cov_episodes *E, const cov_config *c, const char *cache_dir,
                            int *cached, cov_error *e);
/* Draws the start of episode E->ep. -1 with e set if every start is already
 * a success state. */
int cov_episodes_begin(cov_episodes *E, cov_error *e);
/* Applies the team's joint action (cov_world_step): s, r, success,
 * truncation, the sums. used_lp: the decision ran the LP. */
void cov_episodes_step(cov_episodes *E, int joint, int used_lp, int lp_status);
static inline int cov_episodes_over(const cov_episodes *E)
{
    return E->success || E->truncated;
}
/* The summary of the episode just ended; the next begins at ep + 1. */
void cov_episodes_end(cov_episodes *E, cov_episode_info *info);
void cov_episodes_fini(cov_episodes *E);

/* One env step of Algorithm 1 for a team of in-process drones, composed as
 * the drones compose it (cov/team.h, cov_team_on_state): the team's
 * decision at s (taken when s arrived; every drone on its own copies, they
 * must agree: else -1 with e set), the world steps, then at s' every drone
 * learns the transition (every TD error, checked finite, before any update)
 * and ends the episode or decides at s'. With E->team = 1 only drone 0
 * runs (it holds every theta: the same messages and checkpoints, without
 * the replicas' check). */
typedef struct cov_team_step {
    double eps;                     /* epsilon the decision used */
    cov_decision d;                 /* drone 0's decision (all agree) */
    cov_agent_learning before, after; /* drone 0's learning state around the decision */
    double delta[COV_MAX_DRONES];   /* each drone's TD error */
} cov_team_step;

/* improved, view: agent a's camera is world w's, and it sees state s (the
 * camera images of cov_seen_foi). */
void cov_agent_see(cov_agent *a, const cov_world *w, const cov_state *s);

int cov_team_step_run(cov_episodes *E, cov_agent *team, cov_team_step *out, cov_error *e);

/* The error of a TD error that is not finite (cov_team_learn refused it):
 * e names the drone, episode and step. */
void cov_td_fault(cov_error *e, int drone, int episode, int step);

/* Every drone's digest of every copy must agree: dg[i][j] is drone i's
 * digest of theta_j. 0, or -1 with e naming the first copy that differs. */
int cov_check_digests(int n, uint64_t dg[][COV_MAX_DRONES], int episode, cov_error *e);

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

/* What one greedy run from start did: its final state, steps to success
 * (-1: cut at the cap) and the start's optimum (or COV_ORACLE_*); non-zero
 * stops the runs (e set). */
typedef int (*cov_greedy_fn)(void *ctx, int k, const cov_state *start, const cov_state *final,
                             int steps, int optimal, cov_error *e);

/* count greedy episodes on a (cov_greedy_episode, cut at max_steps) from
 * the evaluation stream's starts (eval_seed, COV_STREAM_EVAL) in world w,
 * each run's result to fn (may be NULL); r: the successes and the ratios
 * steps/optimal of those whose optimum is known. */
int cov_greedy_runs(const cov_config *c, cov_agent *a, const cov_world *w, cov_optimal *opt,
                    int count, int max_steps, cov_greedy_fn fn, void *ctx, cov_eval_result *r,
                    cov_error *e);

/* The fixed evaluation: c's eval_starts runs, cut at eval_max_steps. */
int cov_evaluate(const cov_config *c, cov_agent *a, const cov_world *w, cov_optimal *opt,
                 cov_eval_result *r, cov_error *e);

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

/* The simulator's start stream after `episodes` episodes (each draws one
 * start with cov_reset in the world of its phase). */
void cov_starts_after(const cov_config *c, const cov_phases *P, int episodes, cov_rng *r);

/* Reads a checkpoint into agent a (every copy and the learning state),
 * after checking that it fits the configuration: the dimensions, and the
 * training parameters (learn = 1) or only the world (learn = 0: a greedy
 * run). st receives the rest (episodes done, the start stream, the seed).
 * -1 with e naming the file and the first difference. */
int cov_ckpt_load_agent(const char *path, const cov_config *c, cov_agent *a, int learn,
                        cov_ckpt_state *st, cov_error *e);

/* Writes the checkpoint of drone `a`'s copies of every theta (bit-identical
 * to every drone's own, when the replicas agree); seed: the experiment seed
 * the streams came from. */
int cov_save_agent_ckpt(const char *path, const cov_config *c, const cov_agent *a,
                        int episodes_done, const cov_rng *starts, uint64_t seed, cov_error *e);

#endif

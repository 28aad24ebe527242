/* Greedy runs of a trained theta: the periodic evaluation and covtrain
 * --eval (host/learn/eval.c). */
#ifndef COV_EVAL_H
#define COV_EVAL_H

#include "cov/agent.h"
#include "cov/config.h"
#include "cov/optimal.h"
#include "cov/sim.h"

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
    /* every start whose optimum is known, a failure counted at the cap:
     * the mean of steps/optimal (-1: none known) */
    double capped_ratio;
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

/* field = random: count greedy runs from (field, start) pairs, all drawn
 * first from the evaluation stream (a field by cov_fieldgen_draw with c's
 * [fields], then its start by cov_reset), so the same fixed set every time;
 * then the runs, their tie-breaks from the same stream after the pairs.
 * w (the phase's world: its grid, team and camera) holds each run's field
 * while it runs and fn sees it; each optimum is its field's
 * (cov_optimal_init_field). */
int cov_greedy_runs_fields(const cov_config *c, cov_agent *a, cov_world *w, int count,
                           int max_steps, cov_greedy_fn fn, void *ctx, cov_eval_result *r,
                           cov_error *e);

/* The fixed evaluation: c's eval_starts runs, cut at eval_max_steps. */
int cov_evaluate(const cov_config *c, cov_agent *a, const cov_world *w, cov_optimal *opt,
                 cov_eval_result *r, cov_error *e);

/* The evaluation in phase ph of P (a random field's: cov_greedy_runs_fields,
 * P->world[ph]'s field then the last pair's; else cov_evaluate). */
struct cov_phases;
int cov_evaluate_phase(const cov_config *c, cov_agent *a, struct cov_phases *P, int ph,
                       cov_eval_result *r, cov_error *e);

#endif

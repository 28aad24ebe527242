/* Helpers shared by the correlated-equilibrium tests: an independent check of
 * a returned distribution, written from the LP's definition and sharing no
 * code with the solver, and game generators. */
#ifndef COV_TESTS_CE_CHECK_H
#define COV_TESTS_CE_CHECK_H

#include <stddef.h>

#include "cov/ce.h"
#include "cov/rng.h"

#define CE_NA COV_NUM_ACTIONS

/* Tolerances of the tests (documented once, used everywhere):
 * - objectives agree within CE_OBJ_TOL * max(|reference|, M), M = max |Q|:
 *   relative to the game's own magnitude, so games of 1e-6 payoffs are held
 *   to the same relative standard as games of 1e6 payoffs (a max(1, |obj|)
 *   scale would let any answer pass on the tiny ones); for the all-zero game
 *   M = 0 and the objectives must agree exactly;
 * - probabilities sum to 1 within CE_SUM_TOL and are >= 0 exactly;
 * - no incentive constraint is violated by more than CE_VIOL_REL * M: the
 *   solver's promise rel_tol * M at the default rel_tol (1e-9), plus an
 *   allowance for the rounding of this file's own sums. */
#define CE_OBJ_TOL 1e-6
#define CE_SUM_TOL 1e-9
#define CE_VIOL_REL (1e-9 + 1e-12)

int ce_joint_count(int n);
double ce_max_abs(int n, const double *payoff);
/* Welfare sum_i Q_i(A). */
double ce_welfare(int n, const double *payoff, int joint);

typedef struct ce_check {
    double sum;        /* sum of P */
    double min_p;      /* smallest P(A) */
    double violation;  /* largest incentive violation, payoff units */
    double objective;  /* sum_A P(A) sum_i Q_i(A) */
} ce_check;

/* Evaluates prob against the definition: for each drone i, recommended
 * action a and deviation b, sum over every joint action in which i plays a
 * of P(A) [Q_i(A) - Q_i(A with i playing b)] >= 0. */
ce_check ce_evaluate(int n, const double *payoff, const double *prob);

/* 1 if the check passes the tolerances above; else 0 and a reason in why. */
int ce_check_ok(int n, const double *payoff, const ce_check *c, char *why,
                size_t why_len);

/* 1 if obj agrees with the reference objective ref within CE_OBJ_TOL. */
int ce_objective_agrees(int n, const double *payoff, double obj, double ref);

/* What ce_versus_glpk found over many games. */
typedef struct ce_tally {
    int games, failures, bug_status, pivoting, bland, max_pivots;
    int arbitrated; /* default GLPK disagreed, GLPK at CE_GLPK_ARBITER_TOL agreed */
    long degenerate;
} ce_tally;

/* GLPK's feasibility tolerances when it re-solves a disagreement (see
 * cov_glpk_ce_solve_tol). */
#define CE_GLPK_ARBITER_TOL 1e-10

/* Solves one game with the double LP (cov_ce_solve_double, options opt), and with GLPK, and
 * checks: status OPTIMAL (INFEASIBLE/UNBOUNDED counted apart, as solver
 * bugs), the objectives agree (with GLPK at default settings, or failing
 * that with GLPK at CE_GLPK_ARBITER_TOL, counted in arbitrated), the
 * returned P passes ce_check_ok, and the solver's own info (objective,
 * max_violation) matches the independent evaluation. Prints the first few
 * failures with label and index. Returns 1 if all held. */
int ce_versus_glpk(cov_ce_ws *ws, int n, const double *payoff,
                   const cov_lp_options *opt, const char *label, int index,
                   ce_tally *tally);

/* The game families of the oracle tests. */
typedef enum ce_gen {
    GEN_UNIFORM,    /* [0, 1) */
    GEN_SIGNED,     /* [-1, 1) */
    GEN_TIED3,      /* {0, 1, 2}: ties everywhere */
    GEN_CONSTSUM3,  /* {0, 1, 2} for all but the last drone, which gets the rest
                       of 2 (n - 1): constant welfare, all ties, degenerate */
    GEN_BINARY,     /* {0, 1}, but where all drones got 1 a random one gets 0 */
    GEN_IDENTICAL,  /* every Q_i the same uniform table */
    GEN_IDENTICAL_TIED,
    GEN_ZERO_SUM,   /* Q_{n-1} = -(Q_0 + ... + Q_{n-2}): welfare 0 */
    GEN_FLOAT,      /* [-10, 10) rounded to cov_real (float), as the agent's Q */
    GEN_TINY,       /* [0, 1e-6) */
    GEN_HUGE        /* [-1e6, 1e6) */
} ce_gen;

/* Fills payoff (n * 6^n) with a game of family g from the stream. */
void ce_generate(ce_gen g, cov_rng *rng, int n, double *payoff);

/* Fills payoff (n * 6^n) from the generator's stream. */
void ce_fill_uniform(cov_rng *rng, int n, double *payoff, double lo, double hi);
void ce_fill_integers(cov_rng *rng, int n, double *payoff, uint32_t levels);
/* Integers 0 .. levels-1 for all drones but the last, which gets the rest
 * of (levels - 1)(n - 1): constant welfare, so every dual row is degenerate. */
void ce_fill_constsum(cov_rng *rng, int n, double *payoff, uint32_t levels);

#endif

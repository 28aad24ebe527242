/* Utilitarian correlated equilibrium of an n-drone stage game (Greenwald and
 * Hall's uCE), by the project's own dense simplex in fixed memory.
 *
 * The game: n drones, 6 actions each, J = 6^n joint actions indexed
 * A = sum_i a_i 6^i (drone 0 varies fastest). payoff[i * J + A] is Q_i(A).
 *
 * The LP over distributions P on joint actions:
 *   maximise   sum_A P(A) sum_i Q_i(A)
 *   subject to sum_A P(A) = 1, P >= 0, and for each drone i and each pair of
 *   its actions a != a':
 *     sum_{A_-i} P(a, A_-i) [Q_i(a, A_-i) - Q_i(a', A_-i)] >= 0.
 * That is J variables and 30 n + 1 rows (36 and 61 for 2 drones; 216 and 91
 * for 3). A correlated equilibrium always exists (every Nash equilibrium is
 * one), so the LP is always feasible and bounded: COV_LP_INFEASIBLE or
 * COV_LP_UNBOUNDED on such a problem is a solver bug.
 *
 * No malloc, no stdio, no globals: the caller owns the workspace. */
#ifndef COV_CE_H
#define COV_CE_H

#include <stdint.h>
#include "cov/types.h"

#define COV_CE_MAX_JOINT COV_MAX_JOINT
#define COV_CE_MAX_ROWS (30 * COV_MAX_DRONES + 1)

typedef enum cov_lp_status {
    COV_LP_OPTIMAL = 0,         /* optimal within tolerances, checked */
    COV_LP_INACCURATE,          /* stopped at an optimum whose check failed tolerances */
    COV_LP_ITERATION_LIMIT,     /* hit max_pivots; prob holds the best feasible point */
    COV_LP_INFEASIBLE,          /* never on a CE LP: a bug if seen */
    COV_LP_UNBOUNDED,           /* never on a CE LP: a bug if seen */
    COV_LP_BAD_INPUT            /* n outside 1 .. COV_MAX_DRONES, or a non-finite payoff */
} cov_lp_status;

const char *cov_lp_status_str(cov_lp_status s);

typedef struct cov_lp_options {
    double abs_tol;   /* absolute tolerance on reduced costs and ratios */
    double rel_tol;   /* relative tolerance, scaled by the largest |payoff| */
    int max_pivots;   /* hard cap: worst-case time per solve is known */
    int bland_after;  /* consecutive degenerate pivots before Bland's rule */
} cov_lp_options;

/* Defaults: abs 1e-9, rel 1e-9, 2000 pivots, Bland after 50 degenerate pivots. */
void cov_lp_default_options(cov_lp_options *opt);

typedef struct cov_lp_info {
    int pivots;        /* simplex pivots taken */
    int degenerate;    /* of which degenerate */
    int bland;         /* 1 if Bland's rule was switched on */
    double objective;  /* sum_A P(A) sum_i Q_i(A) */
    double max_violation; /* largest incentive-constraint violation of P */
} cov_lp_info;

/* Workspace of the solver, sized by the compiled maxima. Opaque to callers;
 * declare one (static, on a task stack, or inside the agent) and pass it. */
typedef struct cov_ce_ws {
    double tab[(COV_CE_MAX_JOINT + 1) * (COV_CE_MAX_ROWS + 1)];
    int32_t basic[COV_CE_MAX_JOINT + 1];
    int32_t nonbasic[COV_CE_MAX_ROWS + 1];
} cov_ce_ws;

/* Solves the uCE LP. prob receives J probabilities (>= 0, summing to 1).
 * Deterministic: the same input gives the same output bit for bit. */
cov_lp_status cov_ce_solve(cov_ce_ws *ws, int n, const double *payoff,
                           const cov_lp_options *opt, double *prob,
                           cov_lp_info *info);

/* 1 if the pure joint action `joint` satisfies every incentive constraint
 * exactly (no drone gains by a unilateral deviation): then, if it also
 * maximises the welfare sum_i Q_i, it is an optimal solution of the LP. */
int cov_ce_pure_ok(int n, const double *payoff, int joint);

/* Largest violation of the incentive constraints by prob (0 if none), and
 * |sum prob - 1| in *sum_err if sum_err is not NULL. */
double cov_ce_violation(int n, const double *payoff, const double *prob,
                        double *sum_err);

#endif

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
 * Method (see ce.c): primal simplex on the dual LP, whose starting basis is
 * the welfare-maximising pure joint action A* (among tied maximisers, the
 * first that is a pure equilibrium); it is optimal at once exactly when A*
 * is a pure equilibrium (cov_ce_pure_ok), and then costs no tableau at all.
 * The dual's right-hand side is perturbed by at most 2e-9 (normalised) to
 * break degenerate ties, so an OPTIMAL P's welfare is within
 * 4e-9 * max |Q| of the optimum. Payoffs are scaled by a power of two
 * internally, so a game multiplied by 2^k gives the same P bit for bit.
 *
 * No malloc, no stdio, no globals: the caller owns the workspace. */
#ifndef COV_CE_H
#define COV_CE_H

#include <stdint.h>
#include "cov/cov_config.h"
#include "cov/types.h"

#define COV_CE_MAX_JOINT COV_MAX_JOINT
#define COV_CE_MAX_ROWS (30 * COV_LP_MAX_DRONES + 1)

typedef enum cov_lp_status {
    COV_LP_OPTIMAL = 0,         /* optimal within tolerances, checked */
    COV_LP_INACCURATE,          /* stopped at an optimum whose check failed tolerances */
    COV_LP_ITERATION_LIMIT,     /* hit max_pivots; prob holds a distribution (>= 0,
                                   sum 1) read from the last basis, which may
                                   violate incentives (info->max_violation);
                                   after 0 pivots, the pure action A* */
    COV_LP_INFEASIBLE,          /* never on a CE LP: a bug if seen */
    COV_LP_UNBOUNDED,           /* never on a CE LP: a bug if seen (prob: A*) */
    COV_LP_BAD_INPUT            /* n outside 1 .. COV_LP_MAX_DRONES, a non-finite payoff,
                                   a NULL pointer or bad options */
} cov_lp_status;

const char *cov_lp_status_str(cov_lp_status s);

/* Tolerances. abs_tol is absolute on probabilities: a returned OPTIMAL P had
 * no entry below -abs_tol before clamping and summed to 1 within abs_tol (it
 * is then normalised). rel_tol is on payoffs, relative to the largest
 * |payoff| m: an OPTIMAL P violates no incentive constraint by more than
 * rel_tol * m. Pricing stops at half of each. Both must be in [0, 1); the
 * counts >= 0. (Pivot thresholds are internal constants, see simplex.c.) The single-precision LP holds its result to single_abs_tol
 * and single_rel_tol instead (same meaning, same range; float carries 24
 * bits, so 1e-9 is out of its reach), and shares max_pivots and
 * bland_after. */
typedef struct cov_lp_options {
    double abs_tol;   /* absolute tolerance on probabilities */
    double rel_tol;   /* incentive tolerance, times the largest |payoff| */
    int max_pivots;   /* hard cap: worst-case time per solve is known */
    int bland_after;  /* consecutive degenerate pivots before Bland's rule,
                         which then holds until a non-degenerate pivot
                         (0: Bland's rule throughout) */
    double single_abs_tol; /* abs_tol of the single-precision LP */
    double single_rel_tol; /* rel_tol of the single-precision LP */
} cov_lp_options;

/* Defaults: abs 1e-9, rel 1e-9, 2000 pivots, Bland after 50 degenerate
 * pivots; single precision: abs 1e-5, rel 1e-5. */
void cov_lp_default_options(cov_lp_options *opt);

typedef struct cov_lp_info {
    int pivots;        /* simplex pivots taken */
    int degenerate;    /* of which degenerate */
    int bland;         /* 1 if Bland's rule was used for any pivot */
    double objective;  /* sum_A P(A) sum_i Q_i(A) of the returned P */
    double max_violation; /* largest incentive-constraint violation of the
                             returned P, in payoff units */
    int precision;     /* 32 or 64: the arithmetic of the LP that returned P
                          (0 on COV_LP_BAD_INPUT) */
    int fallback;      /* cov_ce_solve in a COV_LP_FLOAT build: 1 if the
                          single-precision LP's result failed its check
                          (its status in single_status) and the double LP
                          gave the returned P */
    int single_status; /* that single-precision status; COV_LP_OPTIMAL when
                          no fallback happened */
} cov_lp_info;

/* Workspace of the solver, sized by the compiled maxima. Opaque to callers;
 * declare one (static, on a task stack, or inside the agent) and pass it. */
typedef struct cov_ce_ws {
    union {
        /* Condensed dual tableau, row-major: one row per joint action plus
         * the reduced-cost row, 30 n + 1 nonbasic columns plus the
         * right-hand side. Only the (6^n + 1) x (30 n + 2) corner is used. */
        double tab[(COV_CE_MAX_JOINT + 1) * (COV_CE_MAX_ROWS + 1)];
        /* The single-precision LP's: the same tableau in float, and the
         * scaled payoffs and welfare rounded to float. Shares the double
         * tableau's memory (it fits in half of it), so the workspace is no
         * larger than the double LP alone needs. */
        struct {
            float tab[(COV_CE_MAX_JOINT + 1) * (COV_CE_MAX_ROWS + 1)];
            float q[COV_LP_MAX_DRONES * COV_CE_MAX_JOINT];
            float welfare[COV_CE_MAX_JOINT];
            float acc[COV_CE_MAX_JOINT]; /* the optimality check's scratch */
        } sp;
    };
    double q[COV_LP_MAX_DRONES * COV_CE_MAX_JOINT]; /* payoffs, scaled */
    double welfare[COV_CE_MAX_JOINT];            /* sum_i q_i(A) */
    int32_t basic[COV_CE_MAX_JOINT];             /* variable of each row */
    int32_t nonbasic[COV_CE_MAX_ROWS];           /* variable of each column */
    int32_t nz[COV_CE_MAX_ROWS + 1];             /* pivot-row nonzeros */
} cov_ce_ws;

/* Solves the uCE LP with the build's LP (see the top of the file): the
 * double LP, or with COV_LP_FLOAT the single-precision one with the double
 * LP as its fallback. prob receives J probabilities (>= 0, summing to 1)
 * unless the status is COV_LP_BAD_INPUT (n out of range, a non-finite payoff,
 * a NULL ws/payoff/prob, or bad options), which writes nothing but a zeroed
 * *info. opt NULL means the defaults; info may be NULL. On OPTIMAL the
 * returned P has passed the check above; INACCURATE means it did not (P is
 * still a distribution). Deterministic: the same input gives the same output
 * bit for bit, whatever the workspace held before. */
cov_lp_status cov_ce_solve(cov_ce_ws *ws, int n, const double *payoff,
                           const cov_lp_options *opt, double *prob,
                           cov_lp_info *info);

/* The two LPs alone, whatever the build (cov_ce_solve's contract, with
 * abs_tol/rel_tol, or single_abs_tol/single_rel_tol for the single one;
 * no fallback). The single LP works in float on the payoffs scaled as
 * above and rounded to float; its P is normalised and checked in double,
 * against the double payoffs. */
cov_lp_status cov_ce_solve_double(cov_ce_ws *ws, int n, const double *payoff,
                                  const cov_lp_options *opt, double *prob,
                                  cov_lp_info *info);
cov_lp_status cov_ce_solve_single(cov_ce_ws *ws, int n, const double *payoff,
                                  const cov_lp_options *opt, double *prob,
                                  cov_lp_info *info);

/* 1 if the pure joint action `joint` satisfies every incentive constraint
 * exactly (no drone gains by a unilateral deviation): then, if it also
 * maximises the welfare sum_i Q_i, it is an optimal solution of the LP.
 * 0 otherwise, also for n or joint out of range and NaN payoffs. */
int cov_ce_pure_ok(int n, const double *payoff, int joint);

/* Largest violation of the incentive constraints by prob (0 if none), and
 * |sum prob - 1| in *sum_err if sum_err is not NULL. HUGE_VAL in both for n
 * out of range or a NULL pointer. */
double cov_ce_violation(int n, const double *payoff, const double *prob,
                        double *sum_err);

#endif

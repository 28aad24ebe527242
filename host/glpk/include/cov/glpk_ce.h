/* The uCE LP of cov/ce.h solved by GLPK: the test oracle and benchmark baseline. */
#ifndef COV_GLPK_CE_H
#define COV_GLPK_CE_H

/* Builds the primal LP of cov/ce.h from scratch (as a GLPK user pays it:
 * glp_create_prob, rows, columns, matrix, glp_simplex, glp_delete_prob) and
 * solves it with GLPK's primal simplex, default settings (no presolve), no
 * terminal output. The payoffs are first scaled by a power of two to
 * max |Q| in [0.5, 1), exactly, because GLPK's tolerances (1e-7) are absolute
 * and would otherwise be loose on a game of tiny payoffs; the objective is
 * scaled back. prob receives 6^n probabilities and *objective the optimal
 * value (either may be NULL).
 * Returns 0 when GLPK reports an optimal solution; otherwise
 *   -1 bad input (n outside 1 .. COV_MAX_DRONES, non-finite payoff),
 *   -2 glp_simplex failed (its return code in *glp_status),
 *   -3 solved but not optimal (glp_get_status in *glp_status),
 * with *glp_status (if not NULL) GLP_OPT on success. */
int cov_glpk_ce_solve(int n, const double *payoff, double *prob,
                      double *objective, int *glp_status);

/* The same with GLPK's primal and dual feasibility tolerances (tol_bnd,
 * tol_dj; default 1e-7) set to tol. GLPK's default lets its P violate an
 * incentive constraint by ~1e-8, and where a constraint has tiny
 * coefficients that buys objective far beyond 1e-6 (seen on 1 uniform game
 * in ~10,000): the tests use tol = 1e-10 to arbitrate such disagreements.
 * (glp_exact is no arbiter: it reports GLP_NOFEAS on some of these LPs that
 * are provably feasible.) */
int cov_glpk_ce_solve_tol(int n, const double *payoff, double tol,
                          double *prob, double *objective, int *glp_status);

#endif

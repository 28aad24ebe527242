/* The uCE LP of cov/ce.h solved by GLPK: the test oracle and benchmark baseline. */
#ifndef COV_GLPK_CE_H
#define COV_GLPK_CE_H

/* Builds the LP from scratch (as a GLPK user pays it) and solves it with
 * GLPK's primal simplex. prob receives 6^n probabilities. Returns 0 when GLPK
 * reports an optimal solution, a negative value otherwise (GLPK's status in
 * *glp_status if not NULL). */
int cov_glpk_ce_solve(int n, const double *payoff, double *prob,
                      double *objective, int *glp_status);

#endif

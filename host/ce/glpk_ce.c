/* PLACEHOLDER until the GLPK reference lands. */
#include "cov/glpk_ce.h"
int cov_glpk_ce_solve(int n, const double *payoff, double *prob, double *objective, int *glp_status)
{ (void)n; (void)payoff; (void)prob; (void)objective; (void)glp_status; return -1; }

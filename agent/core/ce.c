/* PLACEHOLDER until the simplex lands: every call reports bad input. */
#include "cov/ce.h"
const char *cov_lp_status_str(cov_lp_status s) { (void)s; return "placeholder"; }
void cov_lp_default_options(cov_lp_options *opt) { opt->abs_tol = 1e-9; opt->rel_tol = 1e-9; opt->max_pivots = 2000; opt->bland_after = 50; }
cov_lp_status cov_ce_solve(cov_ce_ws *ws, int n, const double *payoff, const cov_lp_options *opt, double *prob, cov_lp_info *info)
{ (void)ws; (void)n; (void)payoff; (void)opt; (void)prob; (void)info; return COV_LP_BAD_INPUT; }
int cov_ce_pure_ok(int n, const double *payoff, int joint) { (void)n; (void)payoff; (void)joint; return 0; }
double cov_ce_violation(int n, const double *payoff, const double *prob, double *sum_err) { (void)n; (void)payoff; (void)prob; (void)sum_err; return 0.0; }

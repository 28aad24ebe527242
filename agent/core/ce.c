/* The uCE LP's API: its statuses and options, the equilibrium checks, and
 * the build's choice of precision (cov_ce_solve). The simplex itself, for
 * double and for single precision, is one source, simplex.c (its comment
 * says the method). */
#include "cov/ce.h"
#include "ce_impl.h"

#include <math.h>
#include <stddef.h>
#include <string.h>

enum { NA = CE_NA };

const char *cov_lp_status_str(cov_lp_status s)
{
    switch (s) {
    case COV_LP_OPTIMAL: return "optimal";
    case COV_LP_INACCURATE: return "inaccurate";
    case COV_LP_ITERATION_LIMIT: return "iteration limit";
    case COV_LP_INFEASIBLE: return "infeasible";
    case COV_LP_UNBOUNDED: return "unbounded";
    case COV_LP_BAD_INPUT: return "bad input";
    }
    return "unknown status";
}

void cov_lp_default_options(cov_lp_options *opt)
{
    opt->abs_tol = 1e-9;
    opt->rel_tol = 1e-9;
    opt->max_pivots = 2000;
    opt->bland_after = 50;
    opt->single_abs_tol = 1e-5;
    opt->single_rel_tol = 1e-5;
}

/* Largest incentive violation of prob for payoffs q (any scale), and the
 * worst |sum prob - 1|. Accumulates G P row by row of the joint actions so it
 * reads q and prob once, in order. */
static double violation(int n, int nj, const double *q, const double *prob,
                        double *sum_err)
{
    double gain[COV_LP_MAX_DRONES][NA][NA];
    memset(gain, 0, sizeof gain);
    double sum = 0.0;
    for (int A = 0; A < nj; A++) {
        double p = prob[A];
        sum += p;
        if (p == 0.0)
            continue;
        for (int i = 0, st = 1; i < n; i++, st *= NA) {
            const double *qi = q + (size_t)i * nj;
            int a = A / st % NA, base = A - a * st;
            for (int b = 0; b < NA; b++)
                gain[i][a][b] += p * (qi[A] - qi[base + b * st]);
        }
    }
    double worst = 0.0;
    for (int i = 0; i < n; i++)
        for (int a = 0; a < NA; a++)
            for (int b = 0; b < NA; b++)
                if (-gain[i][a][b] > worst)
                    worst = -gain[i][a][b];
    if (sum_err)
        *sum_err = fabs(sum - 1.0);
    return worst;
}

double cov_ce_violation(int n, const double *payoff, const double *prob,
                        double *sum_err)
{
    if (n < 1 || n > COV_LP_MAX_DRONES || !payoff || !prob) {
        if (sum_err)
            *sum_err = HUGE_VAL;
        return HUGE_VAL;
    }
    return violation(n, ce_joint_count(n), payoff, prob, sum_err);
}

int cov_ce_pure_ok(int n, const double *payoff, int joint)
{
    if (n < 1 || n > COV_LP_MAX_DRONES || !payoff)
        return 0;
    int nj = ce_joint_count(n);
    if (joint < 0 || joint >= nj)
        return 0;
    for (int i = 0, st = 1; i < n; i++, st *= NA) {
        const double *qi = payoff + (size_t)i * nj;
        int a = joint / st % NA, base = joint - a * st;
        for (int b = 0; b < NA; b++) {
            /* Written so that a NaN anywhere fails the check. */
            if (!(qi[base + b * st] <= qi[joint]))
                return 0;
        }
    }
    return 1;
}

cov_lp_status cov_ce_solve(cov_ce_ws *ws, int n, const double *payoff,
                           const cov_lp_options *opt, double *prob,
                           cov_lp_info *info)
{
#if COV_LP_FLOAT
    /* The single-precision LP first; its P is returned only if it passed its
     * check (OPTIMAL). Anything else (INACCURATE, ITERATION_LIMIT, and
     * UNBOUNDED, which on a CE LP only rounding can cause) runs the double
     * LP on the same game, from scratch. */
    cov_lp_info si;
    cov_lp_status s = cov_ce_solve_single(ws, n, payoff, opt, prob, &si);
    if (s == COV_LP_OPTIMAL || s == COV_LP_BAD_INPUT) {
        if (info)
            *info = si;
        return s;
    }
    cov_lp_info di;
    cov_lp_status d = cov_ce_solve_double(ws, n, payoff, opt, prob, &di);
    di.fallback = 1;
    di.single_status = (int)s;
    if (info)
        *info = di;
    return d;
#else
    return cov_ce_solve_double(ws, n, payoff, opt, prob, info);
#endif
}

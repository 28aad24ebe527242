#include <math.h>
#include <stdio.h>

#include "ce_check.h"
#include "cov/glpk_ce.h"

enum { REPORT_MAX = 5 }; /* failures printed per tally */

int ce_joint_count(int n)
{
    int j = 1;
    while (n-- > 0)
        j *= CE_NA;
    return j;
}

double ce_max_abs(int n, const double *payoff)
{
    double m = 0.0;
    for (int t = 0; t < n * ce_joint_count(n); t++)
        m = fmax(m, fabs(payoff[t]));
    return m;
}

double ce_welfare(int n, const double *payoff, int joint)
{
    int nj = ce_joint_count(n);
    double c = 0.0;
    for (int i = 0; i < n; i++)
        c += payoff[i * nj + joint];
    return c;
}

/* Joint index from individual actions (drone 0 varies fastest). */
static int encode(int n, const int *act)
{
    int A = 0;
    for (int i = n - 1; i >= 0; i--)
        A = A * CE_NA + act[i];
    return A;
}

ce_check ce_evaluate(int n, const double *payoff, const double *prob)
{
    int nj = ce_joint_count(n);
    ce_check c = {0.0, INFINITY, 0.0, 0.0};
    for (int A = 0; A < nj; A++) {
        c.sum += prob[A];
        c.min_p = fmin(c.min_p, prob[A]);
        c.objective += prob[A] * ce_welfare(n, payoff, A);
    }
    int act[COV_LP_MAX_DRONES];
    for (int i = 0; i < n; i++) {
        for (int a = 0; a < CE_NA; a++) {
            for (int b = 0; b < CE_NA; b++) {
                if (b == a)
                    continue;
                /* Enumerate the others' actions as an odometer over all A
                 * with act[i] held at a. */
                double lhs = 0.0;
                for (int A = 0; A < nj; A++) {
                    int r = A;
                    for (int j = 0; j < n; j++, r /= CE_NA)
                        act[j] = r % CE_NA;
                    if (act[i] != a)
                        continue;
                    act[i] = b;
                    int dev = encode(n, act);
                    lhs += prob[A] * (payoff[i * nj + A] - payoff[i * nj + dev]);
                }
                c.violation = fmax(c.violation, -lhs);
            }
        }
    }
    return c;
}

int ce_check_ok(int n, const double *payoff, const ce_check *c, char *why,
                size_t why_len)
{
    double m = ce_max_abs(n, payoff);
    if (!(fabs(c->sum - 1.0) <= CE_SUM_TOL)) {
        snprintf(why, why_len, "sum of P is %.17g", c->sum);
        return 0;
    }
    if (!(c->min_p >= 0.0)) {
        snprintf(why, why_len, "negative probability %.3g", c->min_p);
        return 0;
    }
    if (!(c->violation <= CE_VIOL_REL * m)) {
        snprintf(why, why_len, "incentive violated by %.3g (allowed %.3g)",
                 c->violation, CE_VIOL_REL * m);
        return 0;
    }
    return 1;
}

int ce_objective_agrees(int n, const double *payoff, double obj, double ref)
{
    double scale = fmax(fabs(ref), ce_max_abs(n, payoff));
    return fabs(obj - ref) <= CE_OBJ_TOL * scale;
}

int ce_versus_glpk(cov_ce_ws *ws, int n, const double *payoff,
                   const cov_lp_options *opt, const char *label, int index,
                   ce_tally *tally)
{
    double prob[COV_CE_MAX_JOINT], ref_prob[COV_CE_MAX_JOINT], ref = 0.0;
    cov_lp_info info;
    cov_lp_status st = cov_ce_solve_double(ws, n, payoff, opt, prob, &info);
    int rc = cov_glpk_ce_solve(n, payoff, ref_prob, &ref, NULL);
    double m = ce_max_abs(n, payoff);
    char why[160] = "";
    tally->games++;
    if (st == COV_LP_INFEASIBLE || st == COV_LP_UNBOUNDED) {
        tally->bug_status++;
        snprintf(why, sizeof why, "status %s: a solver bug on a CE LP",
                 cov_lp_status_str(st));
    } else if (st != COV_LP_OPTIMAL) {
        snprintf(why, sizeof why, "status %s", cov_lp_status_str(st));
    } else if (rc != 0) {
        snprintf(why, sizeof why, "GLPK failed (%d)", rc);
    } else {
        ce_check c = ce_evaluate(n, payoff, prob);
        if (!ce_check_ok(n, payoff, &c, why, sizeof why)) {
            /* why is set */
        } else if (!ce_objective_agrees(n, payoff, info.objective, ref)) {
            double tight = 0.0;
            int rc2 = cov_glpk_ce_solve_tol(n, payoff, CE_GLPK_ARBITER_TOL, NULL, &tight, NULL);
            if (rc2 == 0 && ce_objective_agrees(n, payoff, info.objective, tight))
                tally->arbitrated++;
            else
                snprintf(why, sizeof why, "objective %.17g, GLPK %.17g, GLPK at tol %g %.17g (rc %d)",
                         info.objective, ref, CE_GLPK_ARBITER_TOL, tight, rc2);
        } else if (!(fabs(info.objective - c.objective) <= 1e-12 * fmax(m, fabs(c.objective)))) {
            snprintf(why, sizeof why, "info.objective %.17g but P gives %.17g",
                     info.objective, c.objective);
        } else if (!(fabs(info.max_violation - c.violation) <= 1e-12 * m)) {
            snprintf(why, sizeof why, "info.max_violation %.3g but P violates by %.3g",
                     info.max_violation, c.violation);
        }
    }
    if (info.pivots > tally->max_pivots)
        tally->max_pivots = info.pivots;
    tally->pivoting += info.pivots > 0;
    tally->bland += info.bland;
    tally->degenerate += info.degenerate;
    if (why[0] == '\0')
        return 1;
    if (tally->failures++ < REPORT_MAX)
        fprintf(stderr, "%s #%d (n = %d, %d pivots): %s\n", label, index, n,
                info.pivots, why);
    return 0;
}

void ce_fill_uniform(cov_rng *rng, int n, double *payoff, double lo, double hi)
{
    for (int t = 0; t < n * ce_joint_count(n); t++)
        payoff[t] = lo + (hi - lo) * cov_rng_uniform(rng);
}

void ce_fill_integers(cov_rng *rng, int n, double *payoff, uint32_t levels)
{
    for (int t = 0; t < n * ce_joint_count(n); t++)
        payoff[t] = (double)cov_rng_below(rng, levels);
}

void ce_fill_constsum(cov_rng *rng, int n, double *payoff, uint32_t levels)
{
    int nj = ce_joint_count(n);
    ce_fill_integers(rng, n, payoff, levels);
    for (int A = 0; A < nj; A++) {
        double s = 0.0;
        for (int i = 0; i < n - 1; i++)
            s += payoff[i * nj + A];
        payoff[(n - 1) * nj + A] = (double)(levels - 1) * (n - 1) - s;
    }
}

void ce_generate(ce_gen g, cov_rng *rng, int n, double *q)
{
    int nj = ce_joint_count(n);
    switch (g) {
    case GEN_UNIFORM: ce_fill_uniform(rng, n, q, 0.0, 1.0); break;
    case GEN_SIGNED: ce_fill_uniform(rng, n, q, -1.0, 1.0); break;
    case GEN_TIED3: ce_fill_integers(rng, n, q, 3); break;
    case GEN_CONSTSUM3: ce_fill_constsum(rng, n, q, 3); break;
    case GEN_BINARY:
        /* Otherwise a joint action paying everyone 1 is a pure equilibrium
         * and the shortcut answers almost every game. */
        ce_fill_integers(rng, n, q, 2);
        for (int A = 0; A < nj; A++) {
            int all = 1;
            for (int i = 0; i < n; i++)
                all &= q[i * nj + A] == 1.0;
            if (all)
                q[(int)cov_rng_below(rng, (uint32_t)n) * nj + A] = 0.0;
        }
        break;
    case GEN_IDENTICAL:
    case GEN_IDENTICAL_TIED:
        if (g == GEN_IDENTICAL)
            ce_fill_uniform(rng, 1, q, 0.0, 1.0);
        else
            ce_fill_integers(rng, 1, q, 3);
        for (int i = 1; i < n; i++)
            for (int A = 0; A < nj; A++)
                q[i * nj + A] = q[A];
        break;
    case GEN_ZERO_SUM:
        for (int t = 0; t < (n - 1) * nj; t++)
            q[t] = -1.0 + 2.0 * cov_rng_uniform(rng);
        for (int A = 0; A < nj; A++) {
            double s = 0.0;
            for (int i = 0; i < n - 1; i++)
                s += q[i * nj + A];
            q[(n - 1) * nj + A] = -s;
        }
        break;
    case GEN_FLOAT:
        ce_fill_uniform(rng, n, q, -10.0, 10.0);
        for (int t = 0; t < n * nj; t++)
            q[t] = (double)(float)q[t];
        break;
    case GEN_TINY: ce_fill_uniform(rng, n, q, 0.0, 1e-6); break;
    case GEN_HUGE: ce_fill_uniform(rng, n, q, -1e6, 1e6); break;
    }
}

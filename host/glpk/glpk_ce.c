/* The uCE LP in GLPK, built row by row in the primal form of cov/ce.h. It
 * shares nothing with the project's solver but the problem statement, so it
 * can serve as the oracle in tests. */
#include "cov/glpk_ce.h"

#include <glpk.h>
#include <math.h>
#include <stdlib.h>

#include "cov/ce.h"

enum { NA = COV_NUM_ACTIONS };

static int solve(int n, const double *payoff, double tol, double *prob,
                 double *objective, int *glp_status)
{
    if (glp_status)
        *glp_status = 0;
    if (n < 1 || n > COV_MAX_DRONES || !payoff)
        return -1;
    int nj = 1;
    for (int i = 0; i < n; i++)
        nj *= NA;
    double m = 0.0;
    for (int t = 0; t < n * nj; t++) {
        if (!isfinite(payoff[t]))
            return -1;
        m = fmax(m, fabs(payoff[t]));
    }
    int e = 0;
    if (m > 0.0)
        (void)frexp(m, &e);

    /* GLPK arrays are 1-based; one row has at most nj entries. */
    int *ind = malloc((size_t)(nj + 1) * sizeof *ind);
    double *val = malloc((size_t)(nj + 1) * sizeof *val);
    if (!ind || !val) {
        free(ind);
        free(val);
        return -1;
    }
    glp_prob *lp = glp_create_prob();
    glp_set_obj_dir(lp, GLP_MAX);
    glp_add_cols(lp, nj);
    for (int A = 0; A < nj; A++) {
        double c = 0.0;
        for (int i = 0; i < n; i++)
            c += ldexp(payoff[i * nj + A], -e);
        glp_set_col_bnds(lp, A + 1, GLP_LO, 0.0, 0.0);
        glp_set_obj_coef(lp, A + 1, c);
    }
    /* Row 1: sum P = 1. */
    glp_add_rows(lp, 1 + NA * (NA - 1) * n);
    for (int A = 0; A < nj; A++) {
        ind[A + 1] = A + 1;
        val[A + 1] = 1.0;
    }
    glp_set_row_bnds(lp, 1, GLP_FX, 1.0, 1.0);
    glp_set_mat_row(lp, 1, nj, ind, val);
    /* Rows 2..: drone i told a must not prefer b: sum over the joint actions
     * in which i plays a of P(A) [Q_i(A) - Q_i(A with b)] >= 0. */
    int row = 2;
    for (int i = 0, st = 1; i < n; i++, st *= NA) {
        const double *qi = payoff + (size_t)i * nj;
        for (int a = 0; a < NA; a++) {
            for (int b = 0; b < NA; b++) {
                if (b == a)
                    continue;
                int len = 0;
                for (int A = 0; A < nj; A++) {
                    if (A / st % NA != a)
                        continue;
                    double g = ldexp(qi[A], -e) - ldexp(qi[A + (b - a) * st], -e);
                    if (g != 0.0) {
                        ind[++len] = A + 1;
                        val[len] = g;
                    }
                }
                glp_set_row_bnds(lp, row, GLP_LO, 0.0, 0.0);
                glp_set_mat_row(lp, row, len, ind, val);
                row++;
            }
        }
    }
    glp_smcp parm;
    glp_init_smcp(&parm);
    parm.msg_lev = GLP_MSG_OFF;
    if (tol > 0.0)
        parm.tol_bnd = parm.tol_dj = tol;
    int rc = glp_simplex(lp, &parm);
    int result = 0;
    if (rc != 0) {
        result = -2;
        if (glp_status)
            *glp_status = rc;
    } else if (glp_get_status(lp) != GLP_OPT) {
        result = -3;
        if (glp_status)
            *glp_status = glp_get_status(lp);
    } else {
        if (glp_status)
            *glp_status = GLP_OPT;
        if (objective)
            *objective = ldexp(glp_get_obj_val(lp), e);
        if (prob)
            for (int A = 0; A < nj; A++)
                prob[A] = glp_get_col_prim(lp, A + 1);
    }
    glp_delete_prob(lp);
    free(ind);
    free(val);
    return result;
}

int cov_glpk_ce_solve(int n, const double *payoff, double *prob,
                      double *objective, int *glp_status)
{
    return solve(n, payoff, 0.0, prob, objective, glp_status);
}

int cov_glpk_ce_solve_tol(int n, const double *payoff, double tol,
                          double *prob, double *objective, int *glp_status)
{
    if (!(tol > 0.0 && tol < 1.0)) {
        if (glp_status)
            *glp_status = 0;
        return -1;
    }
    return solve(n, payoff, tol, prob, objective, glp_status);
}

/* Utilitarian correlated equilibrium: primal simplex on the DUAL of the uCE LP,
 * in a dense condensed tableau held in the caller's workspace.
 *
 * Why the dual. The primal (maximise c.P, sum P = 1, G P <= 0, P >= 0, with
 * c_A = sum_i Q_i(A) and G the 30 n incentive rows written as G P <= 0) needs
 * a phase 1. Its dual,
 *     minimise v  s.t.  v + sum_k G[k][A] y_k - s_A = c_A  for every A,
 *                       y >= 0, s >= 0, v free,
 * has an immediate feasible basis: y = 0, v = c_max = c_{A*}, v basic in row
 * A*, the surplus s_A = c_max - c_A basic in every other row. The optimal P
 * are the simplex multipliers of the dual rows, i.e. the reduced costs of the
 * surplus columns; the reduced costs of the y columns are the incentive
 * slacks -(G P)_k. So the starting basis is optimal exactly when the pure A*
 * deviates profitably nowhere, and a dual-optimal basis hands back a P that
 * is feasible and optimal in the primal.
 *
 * Tableau, row-major, stride w = 30 n + 2, in normalised units (below):
 *   rows 0 .. J-1 (one per joint action): x_B[r] = rhs[r] - sum_c T[r][c] x_N[c]
 *   row J (reduced costs):                 z = -rhs[J] + sum_c T[J][c] x_N[c]
 * Storing the objective as (d, -z) lets one update formula serve all rows.
 * Variables: 0 = v, 1 .. K = y_k, K + 1 .. K + J = s_A. v never leaves (it is
 * free, so the ratio test skips its row).
 *
 * Scaling. The payoffs are multiplied by 2^-e so that the largest |payoff| m
 * lies in [0.5, 1): exact in binary floating point, so every tableau entry is
 * O(1), the tolerances mean the same thing for a 1e-6 game as for a 1e6 one,
 * and a game scaled by a power of two gets the same P bit for bit.
 *
 * Degeneracy and anti-cycling. Every joint action of maximal welfare gives
 * a dual row with zero right-hand side (in a constant-sum game, every row),
 * and the simplex can stall there for thousands of degenerate pivots (3-drone
 * zero-sum games hit 2000). So the right-hand sides c_max - c_A are raised
 * by distinct amounts in [1, 2) * CE_PERTURB, fixed by A: ties break and
 * pivots make progress. P is read from reduced costs, which do not depend on
 * the right-hand side, so it is still checked as a CE as is; it maximises a
 * welfare perturbed by at most 2 CE_PERTURB, so it is optimal within
 * 4 CE_PERTURB * max |Q|. The ratio test is exact: a Harris ratio test
 * (feasibility slack for larger pivots) with slack near CE_PERTURB brought
 * the degenerate pivots back. Dantzig pricing runs until bland_after
 * consecutive degenerate pivots, then Bland's rule (smallest index enters,
 * smallest index among tied rows leaves) until the next non-degenerate
 * pivot. That cannot cycle: a cycle is a run of degenerate pivots, in which
 * Bland's rule never repeats a basis, and a non-degenerate pivot lowers the
 * objective for good. (Bland's rule to the end is also finite, but takes
 * thousands of pivots where Dantzig takes a hundred.)
 *
 * Work. max_pivots caps it: at most max_pivots * (J + 1) * (30 n + 2)
 * multiply-adds, plus O(J * 30 n) for the set-up and the check. */
#include "cov/ce.h"
#include "ce_impl.h"
#include "pow2.h"

#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

static inline double max_d(double a, double b)
{
    return a > b ? a : b;
}

enum { NA = CE_NA, PAIRS = CE_PAIRS };

/* Pricing accepts an optimum at this fraction of the tolerances the final
 * check enforces, so rounding in the independent check (and the clamping of
 * tiny negative probabilities) cannot turn an accepted optimum INACCURATE. */
#define CE_PRICE_FRACTION 0.5
/* Numerical constants of the pivoting, in normalised units (max |Q| ~ 1, so
 * tableau entries are O(1)); not accuracy knobs, which is why they are not
 * options. A column entry below CE_PIVOT_TOL is rounding noise and never a
 * pivot. */
#define CE_PIVOT_TOL 1e-9
/* An entering column without a pivot element would be an unbounded ray of
 * the dual, impossible on a CE LP. If its reduced cost is above -CE_NOISE_DJ
 * (tolerances set near 0 let rounding noise price in) it is set aside until
 * the next pivot; below, the solve stops with COV_LP_UNBOUNDED: a bug. */
#define CE_NOISE_DJ 1e-7
/* Reduced costs carry rounding error far above 1e-16 after a few pivots;
 * letting columns priced within CE_DJ_FLOOR enter (rel_tol or abs_tol near
 * 0) would chase that noise with tiny pivots and wreck the tableau. */
#define CE_DJ_FLOOR 1e-12
/* Right-hand-side perturbation, normalised units: see the top of the file. */
#define CE_PERTURB 1e-9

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

static int joint_count(int n)
{
    return ce_joint_count(n);
}

static int pair_index(int i, int a, int b)
{
    return ce_pair_index(i, a, b);
}

/* Largest incentive violation of prob for payoffs q (any scale), and the
 * worst |sum prob - 1|. Accumulates G P row by row of the joint actions so it
 * reads q and prob once, in order. */
static double violation(int n, int nj, const double *q, const double *prob,
                        double *sum_err)
{
    double gain[COV_MAX_DRONES][NA][NA];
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
    if (n < 1 || n > COV_MAX_DRONES || !payoff || !prob) {
        if (sum_err)
            *sum_err = HUGE_VAL;
        return HUGE_VAL;
    }
    return violation(n, joint_count(n), payoff, prob, sum_err);
}

int cov_ce_pure_ok(int n, const double *payoff, int joint)
{
    if (n < 1 || n > COV_MAX_DRONES || !payoff)
        return 0;
    int nj = joint_count(n);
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

static int options_ok(const cov_lp_options *o)
{
    return ce_options_ok(o);
}

/* y -= f x over n entries. Separate so the two rows can be restrict. */
static void axpy_dense(double *restrict y, const double *restrict x, double f,
                       int n)
{
    for (int c = 0; c < n; c++)
        y[c] -= f * x[c];
}

/* Exchanges basic row p and nonbasic column j. The pivot row is scaled
 * first; its nonzero columns are listed so that sparse rows (the common case
 * early on, G has 5 n nonzeros per joint action) cost only their nonzeros,
 * and rows with a zero in column j are skipped outright. */
static void pivot(double *tab, int rows, int w, int p, int j, int32_t *nz)
{
    double *pr = tab + (size_t)p * w;
    const double inv = 1.0 / pr[j];
    int nnz = 0;
    pr[j] = 1.0; /* becomes inv: the coefficient of the leaving variable */
    for (int c = 0; c < w; c++) {
        if (pr[c] != 0.0) {
            pr[c] *= inv;
            nz[nnz++] = c;
        }
    }
    const int dense = 2 * nnz > w; /* contiguous loop beats the gather */
    for (int r = 0; r < rows; r++) {
        double *row = tab + (size_t)r * w;
        double f = row[j];
        if (r == p || f == 0.0)
            continue;
        row[j] = 0.0;
        if (dense) {
            axpy_dense(row, pr, f, w);
        } else {
            for (int t = 0; t < nnz; t++)
                row[nz[t]] -= f * pr[nz[t]];
        }
    }
}

/* Writes a distribution into prob from the reduced costs of the current
 * basis: tiny negatives clamped, then normalised. Returns 0 if a clamped
 * value or the sum error exceeds tol (not a primal-feasible point); if
 * nothing positive is left, prob becomes the pure action `star`. */
static int extract(const cov_ce_ws *ws, int nj, int K, int star, double tol,
                   double *prob)
{
    const double *d = ws->tab + (size_t)nj * (K + 2);
    int ok = 1;
    memset(prob, 0, (size_t)nj * sizeof prob[0]);
    for (int c = 0; c <= K; c++) {
        int var = ws->nonbasic[c];
        if (var > K)
            prob[var - K - 1] = d[c];
    }
    double sum = 0.0;
    for (int A = 0; A < nj; A++) {
        if (prob[A] < 0.0) {
            ok &= prob[A] >= -tol;
            prob[A] = 0.0;
        }
        sum += prob[A];
    }
    ok &= fabs(sum - 1.0) <= tol;
    if (!(sum > 0.0)) {
        prob[star] = 1.0;
        return 0;
    }
    for (int A = 0; A < nj; A++)
        prob[A] /= sum;
    return ok;
}

cov_lp_status cov_ce_solve_double(cov_ce_ws *ws, int n, const double *payoff,
                                  const cov_lp_options *opt, double *prob,
                                  cov_lp_info *info)
{
    cov_lp_info out;
    memset(&out, 0, sizeof out);
    if (info)
        *info = out;
    cov_lp_options o;
    if (opt)
        o = *opt;
    else
        cov_lp_default_options(&o);
    if (!ws || !payoff || !prob || n < 1 || n > COV_MAX_DRONES || !options_ok(&o))
        return COV_LP_BAD_INPUT;
    const int nj = joint_count(n), K = PAIRS * n, w = K + 2;
    double m = 0.0;
    for (int t = 0; t < n * nj; t++) {
        if (!isfinite(payoff[t]))
            return COV_LP_BAD_INPUT;
        if (fabs(payoff[t]) > m)
            m = fabs(payoff[t]);
    }
    int e = 0;
    if (m > 0.0)
        e = cov_exponent2(m);
    const double mant = cov_scale2(m, -e); /* m in normalised units: [0.5, 1) or 0 */
    double *q = ws->q, *cw = ws->welfare;
    for (int t = 0; t < n * nj; t++)
        q[t] = cov_scale2(payoff[t], -e);

    /* A* maximises welfare; among ties prefer a pure equilibrium, whose basis
     * is optimal at once (tied Q tables are common early in training). */
    int star = 0;
    for (int A = 0; A < nj; A++) {
        double c = 0.0;
        for (int i = 0; i < n; i++)
            c += q[(size_t)i * nj + A];
        cw[A] = c;
        if (c > cw[star])
            star = A;
    }
    if (!cov_ce_pure_ok(n, q, star)) {
        for (int A = star + 1; A < nj; A++) {
            if (cw[A] == cw[star] && cov_ce_pure_ok(n, q, A)) {
                star = A;
                break;
            }
        }
    }
    const double cmax = cw[star];

    /* Reduced-cost row of the starting basis: d_{y_k} = -G[k][A*]. */
    double *tab = ws->tab, *obj = tab + (size_t)nj * w;
    memset(obj, 0, (size_t)w * sizeof obj[0]);
    for (int i = 0, st = 1; i < n; i++, st *= NA) {
        const double *qi = q + (size_t)i * nj;
        int a = star / st % NA, base = star - a * st;
        for (int b = 0; b < NA; b++)
            if (b != a)
                obj[pair_index(i, a, b)] = qi[star] - qi[base + b * st];
    }
    obj[K] = 1.0; /* s_{A*}: P(A*) = 1 */
    obj[K + 1] = -cmax;
    for (int k = 0; k < K; k++)
        ws->nonbasic[k] = 1 + k;
    ws->nonbasic[K] = 1 + K + star;

    const double tol_y = max_d(CE_PRICE_FRACTION * o.rel_tol * mant, CE_DJ_FLOOR);
    const double tol_s = max_d(CE_PRICE_FRACTION * o.abs_tol, CE_DJ_FLOOR);
    int run = 0, built = 0, noisy = 0;
    unsigned char noise[COV_CE_MAX_ROWS]; /* columns set aside, see CE_NOISE_DJ */
    memset(noise, 0, sizeof noise);
    cov_lp_status st = COV_LP_OPTIMAL;
    for (;;) {
        /* Pricing: Dantzig (most negative), or Bland (smallest index). */
        const int bland = run >= o.bland_after;
        out.bland |= bland;
        int j = -1;
        double dj = 0.0;
        for (int c = 0; c <= K; c++) {
            double d = obj[c];
            if (d >= -(ws->nonbasic[c] <= K ? tol_y : tol_s) || noise[c])
                continue;
            if (bland ? (j < 0 || ws->nonbasic[c] < ws->nonbasic[j]) : d < dj) {
                j = c;
                dj = d;
            }
        }
        if (j < 0)
            break;
        if (out.pivots >= o.max_pivots) {
            st = COV_LP_ITERATION_LIMIT;
            break;
        }
        if (!built) {
            /* Deferred until a pivot is needed: the pure shortcut skips the
             * O(J * 30 n) set-up. Row A: s_A = (c_max - c_A) + s_{A*} +
             * sum_k (G[k][A] - G[k][A*]) y_k; row A*: v = c_max + s_{A*} -
             * sum_k G[k][A*] y_k. */
            for (int A = 0; A < nj; A++) {
                double *row = tab + (size_t)A * w;
                for (int k = 0; k < K; k++)
                    row[k] = -obj[k];
                row[K] = -1.0;
                /* Weyl sequence: distinct, well spread fractions of A. */
                double u = (double)(((uint32_t)A * 2654435769u) >> 8) * (1.0 / 16777216.0);
                row[K + 1] = cmax - cw[A] + CE_PERTURB * (1.0 + u);
                ws->basic[A] = 1 + K + A;
                if (A == star)
                    continue;
                for (int i = 0, s = 1; i < n; i++, s *= NA) {
                    const double *qi = q + (size_t)i * nj;
                    int a = A / s % NA, base = A - a * s;
                    for (int b = 0; b < NA; b++)
                        if (b != a)
                            row[pair_index(i, a, b)] -= qi[base + b * s] - qi[A];
                }
            }
            tab[(size_t)star * w + K + 1] = cmax;
            ws->basic[star] = 0;
            built = 1;
        }
        /* Ratio test, the basic variable of v's row excepted (v is free):
         * the smallest step that drives a basic variable to zero. The
         * perturbation makes exact ties rare; among them the largest pivot
         * element leaves (stability), or under Bland the smallest index. */
        int p = -1;
        double best = 0.0, best_a = 0.0;
        for (int r = 0; r < nj; r++) {
            const double a = tab[(size_t)r * w + j], b = tab[(size_t)r * w + K + 1];
            if (r == star || a <= CE_PIVOT_TOL)
                continue;
            const double t = (b > 0.0 ? b : 0.0) / a;
            if (p < 0 || t < best ||
                (t == best && (bland ? ws->basic[r] < ws->basic[p] : a > best_a))) {
                p = r;
                best = t;
                best_a = a;
            }
        }
        if (p < 0) {
            if (dj < -CE_NOISE_DJ) {
                st = COV_LP_UNBOUNDED; /* the primal would be infeasible: a bug */
                break;
            }
            noise[j] = 1;
            noisy = 1;
            continue;
        }
        if (!(tab[(size_t)p * w + K + 1] > 0.0)) {
            out.degenerate++;
            run++;
        } else {
            run = 0;
        }
        pivot(tab, nj + 1, w, p, j, ws->nz);
        if (noisy) {
            memset(noise, 0, sizeof noise);
            noisy = 0;
        }
        int32_t leaving = ws->basic[p];
        ws->basic[p] = ws->nonbasic[j];
        ws->nonbasic[j] = leaving;
        out.pivots++;
    }

    if (st == COV_LP_UNBOUNDED) {
        /* Still hand back a distribution: the welfare-maximising pure action. */
        memset(prob, 0, (size_t)nj * sizeof prob[0]);
        prob[star] = 1.0;
    } else if (!extract(ws, nj, K, star, o.abs_tol, prob) && st == COV_LP_OPTIMAL) {
        st = COV_LP_INACCURATE;
    }
    /* Independent check of what is returned, from the (scaled) payoffs. */
    double sum_err, z = 0.0;
    double viol = violation(n, nj, q, prob, &sum_err);
    for (int A = 0; A < nj; A++)
        z += prob[A] * cw[A];
    out.objective = cov_scale2(z, e);
    out.max_violation = cov_scale2(viol, e);
    out.precision = 64;
    if (st == COV_LP_OPTIMAL && (viol > o.rel_tol * mant || sum_err > o.abs_tol))
        st = COV_LP_INACCURATE;
    if (info)
        *info = out;
    return st;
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

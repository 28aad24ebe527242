/* The uCE LP in IEEE single precision: ce.c's method (primal simplex on the
 * dual, the same starting basis, perturbation, pricing, ratio test and
 * anti-cycling; read ce.c's file comment first) with every tableau operation
 * in float, so that a Cortex-M4F's FPv4-SP does the pivots in hardware.
 *
 * What is float and what is double.
 *  - The payoffs are scaled by 2^-e exactly as in ce.c, then rounded to
 *    float once (ws->sp.q): the LP solved is the float-rounded game, whose optimum differs from the
 *    double game's by at most one float rounding of each payoff (2^-24 of
 *    max |Q| per entry).
 *  - Welfare, the tableau, the reduced costs, the ratio test and the
 *    extraction of P are float.
 *  - P is converted to double, normalised in double (one divide, then a
 *    multiply per nonzero entry), and checked in double against the
 *    caller's payoffs: the same distribution check as the double LP (no
 *    probability below -tol before clamping, sum within tol, no incentive
 *    violated by more than rel_tol * max |Q|), at the single tolerances.
 *    The check reads only P's support, so it stays cheap on a target
 *    without double FPU.
 *  - One check more than the double LP: optimality, by the duality gap of
 *    the final basis's dual solution (dual_bound), in float. Rounding can
 *    leave a float tableau in a basis that is not optimal in exact
 *    arithmetic; its P is then an equilibrium but not the best one.
 *
 * Constants. A float carries 24 bits (6e-8 relative), and the tableau's
 * entries are O(1), so each pivot adds rounding of about 1e-7: every
 * threshold of ce.c moves up by the ratio of the precisions, rounded to a
 * decade. The perturbation (CE_SP_PERTURB) must stay above the right-hand
 * side's rounding or ties are not broken; with it the optimum found is within
 * 4 CE_SP_PERTURB * max |Q| of the float game's. tests/ce measures against
 * GLPK how far that is from the double LP's optimum and how often the chosen
 * distribution changes (docs/porting.md).
 *
 * Work: as ce.c, max_pivots * (J + 1) * (30 n + 2) float multiply-adds at
 * most. */
#include "cov/ce.h"
#include "ce_impl.h"
#include "pow2.h"

#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

/* Pricing stops at this fraction of the check's tolerances (see ce.c). */
#define CE_SP_PRICE_FRACTION 0.5f
/* A column entry below this is rounding noise, never a pivot. */
#define CE_SP_PIVOT_TOL 1e-6f
/* An entering column without a pivot whose reduced cost is above
 * -CE_SP_NOISE_DJ is set aside until the next pivot; below, UNBOUNDED. */
#define CE_SP_NOISE_DJ 1e-4f
/* Columns priced within this never enter (rounding noise). */
#define CE_SP_DJ_FLOOR 1e-7f
/* Right-hand-side perturbation, normalised units. */
#define CE_SP_PERTURB 1e-6f
/* The optimality certificate (dual_bound) accepts a duality gap up to this
 * many single_rel_tol * max |Q|: it catches a float basis gone wrong, not the
 * rounding of a right one. */
#define CE_SP_GAP_FACTOR 10.0

static inline float max_f(float a, float b)
{
    return a > b ? a : b;
}

/* cov_scale2(x, k) for |x 2^k| < 1: for a normal x and a normal result,
 * the exponent field moves by k (exact, no double multiply, which is a
 * libgcc call on an FPv4-SP); anything else goes through cov_scale2. */
static inline double scale2_fast(double x, int k)
{
    uint64_t b;
    memcpy(&b, &x, sizeof b);
    int ex = (int)((b >> 52) & 0x7ff);
    if (ex == 0 || ex == 0x7ff || ex + k < 1 || ex + k > 0x7fe)
        return cov_scale2(x, k);
    b += (uint64_t)(int64_t)k << 52;
    memcpy(&x, &b, sizeof x);
    return x;
}

/* y -= f x over n entries. */
static void axpy_dense_f(float *restrict y, const float *restrict x, float f, int n)
{
    int c = 0;
    for (; c + 4 <= n; c += 4) { /* unrolled: the loop's overhead was half its cost */
        y[c] -= f * x[c];
        y[c + 1] -= f * x[c + 1];
        y[c + 2] -= f * x[c + 2];
        y[c + 3] -= f * x[c + 3];
    }
    for (; c < n; c++)
        y[c] -= f * x[c];
}

/* ce.c's pivot, in float. */
static void pivot_f(float *tab, int rows, int w, int p, int j, int32_t *nz)
{
    float *pr = tab + (size_t)p * w;
    const float inv = 1.0f / pr[j];
    int nnz = 0;
    pr[j] = 1.0f;
    for (int c = 0; c < w; c++) {
        if (pr[c] != 0.0f) {
            pr[c] *= inv;
            nz[nnz++] = c;
        }
    }
    const int dense = 2 * nnz > w;
    for (int r = 0; r < rows; r++) {
        float *row = tab + (size_t)r * w;
        float f = row[j];
        if (r == p || f == 0.0f)
            continue;
        row[j] = 0.0f;
        if (dense) {
            axpy_dense_f(row, pr, f, w);
        } else {
            for (int t = 0; t < nnz; t++)
                row[nz[t]] -= f * pr[nz[t]];
        }
    }
}

/* Float pure-equilibrium test of joint on the float payoffs. */
static int pure_ok_f(int n, int nj, const float *q, int joint)
{
    for (int i = 0, st = 1; i < n; i++, st *= CE_NA) {
        const float *qi = q + (size_t)i * nj;
        int a = joint / st % CE_NA, base = joint - a * st;
        for (int b = 0; b < CE_NA; b++)
            if (!(qi[base + b * st] <= qi[joint]))
                return 0;
    }
    return 1;
}

/* P from the reduced costs into prob (double): clamped, normalised in
 * double. Returns 0 if a clamped value or the sum error exceeds tol; if
 * nothing positive is left, prob becomes the pure action star. */
static int extract_f(const cov_ce_ws *ws, int nj, int K, int star, double tol,
                     double *prob)
{
    const float *d = ws->sp.tab + (size_t)nj * (K + 2);
    int ok = 1;
    memset(prob, 0, (size_t)nj * sizeof prob[0]);
    double sum = 0.0;
    for (int c = 0; c <= K; c++) {
        int var = ws->nonbasic[c];
        if (var <= K || d[c] == 0.0f)
            continue;
        double p = (double)d[c];
        if (p < 0.0) {
            ok &= p >= -tol;
            continue;
        }
        prob[var - K - 1] = p;
        sum += p;
    }
    ok &= fabs(sum - 1.0) <= tol;
    if (!(sum > 0.0)) {
        prob[star] = 1.0;
        return 0;
    }
    const double inv = 1.0 / sum;
    for (int c = 0; c <= K; c++) {
        int var = ws->nonbasic[c];
        if (var > K && prob[var - K - 1] != 0.0)
            prob[var - K - 1] *= inv;
    }
    return ok;
}

/* Upper bound on the optimum from the dual solution of the final basis: the
 * y_k basic in the tableau (those > 0), and the smallest v that makes them
 * dual feasible, v = max_A [c_A + sum_k y_k (Q_i(A) - Q_i(A with i playing
 * b_k))] over the k = (i, a_k, b_k) with A's action a_k. Any y >= 0 gives a
 * v >= the optimum (weak duality), so v - c.P bounds how far P is from
 * optimal whatever the tableau's rounding did. On the float game, in float:
 * its rounding (1e-6 of max |Q|) is far below the gap accepted. Costs
 * 6^(n-1) per nonzero y. acc: nj floats of scratch. */
static float dual_bound(const cov_ce_ws *ws, int nj, int K, float *restrict acc)
{
    const float *tab = ws->sp.tab, *q = ws->sp.q;
    const int w = K + 2;
    memcpy(acc, ws->sp.welfare, (size_t)nj * sizeof acc[0]);
    for (int r = 0; r < nj; r++) {
        int var = ws->basic[r];
        if (var < 1 || var > K)
            continue;
        float y = tab[(size_t)r * w + K + 1];
        if (!(y > 0.0f))
            continue;
        int k = var - 1, i = k / CE_PAIRS, a = k % CE_PAIRS / (CE_NA - 1),
            b = k % (CE_NA - 1);
        if (b >= a)
            b++;
        int st = 1;
        for (int t = 0; t < i; t++)
            st *= CE_NA;
        const float *qi = q + (size_t)i * nj;
        for (int A = 0; A < nj; A++) {
            if (A / st % CE_NA != a)
                continue;
            acc[A] += y * (qi[A] - qi[A + (b - a) * st]);
        }
    }
    float v = acc[0];
    for (int A = 1; A < nj; A++)
        if (acc[A] > v)
            v = acc[A];
    return v;
}

cov_lp_status cov_ce_solve_single(cov_ce_ws *ws, int n, const double *payoff,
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
    if (!ws || !payoff || !prob || n < 1 || n > COV_MAX_DRONES || !ce_options_ok(&o))
        return COV_LP_BAD_INPUT;
    const int nj = ce_joint_count(n), K = CE_PAIRS * n, w = K + 2;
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
    const double mant = cov_scale2(m, -e);
    float *qf = ws->sp.q, *cw = ws->sp.welfare;
    for (int t = 0; t < n * nj; t++)
        qf[t] = (float)scale2_fast(payoff[t], -e);

    /* A*: as ce.c, on the float game. */
    int star = 0;
    for (int A = 0; A < nj; A++) {
        float c = 0.0f;
        for (int i = 0; i < n; i++)
            c += qf[(size_t)i * nj + A];
        cw[A] = c;
        if (c > cw[star])
            star = A;
    }
    if (!pure_ok_f(n, nj, qf, star)) {
        for (int A = star + 1; A < nj; A++) {
            if (cw[A] == cw[star] && pure_ok_f(n, nj, qf, A)) {
                star = A;
                break;
            }
        }
    }
    const float cmax = cw[star];

    float *tab = ws->sp.tab, *obj = tab + (size_t)nj * w;
    memset(obj, 0, (size_t)w * sizeof obj[0]);
    for (int i = 0, st = 1; i < n; i++, st *= CE_NA) {
        const float *qi = qf + (size_t)i * nj;
        int a = star / st % CE_NA, base = star - a * st;
        for (int b = 0; b < CE_NA; b++)
            if (b != a)
                obj[ce_pair_index(i, a, b)] = qi[star] - qi[base + b * st];
    }
    obj[K] = 1.0f;
    obj[K + 1] = -cmax;
    for (int k = 0; k < K; k++)
        ws->nonbasic[k] = 1 + k;
    ws->nonbasic[K] = 1 + K + star;

    const float tol_y = max_f(CE_SP_PRICE_FRACTION * (float)(o.single_rel_tol * mant),
                              CE_SP_DJ_FLOOR);
    const float tol_s = max_f(CE_SP_PRICE_FRACTION * (float)o.single_abs_tol, CE_SP_DJ_FLOOR);
    int run = 0, built = 0, noisy = 0;
    unsigned char noise[COV_CE_MAX_ROWS];
    memset(noise, 0, sizeof noise);
    cov_lp_status st = COV_LP_OPTIMAL;
    for (;;) {
        const int bland = run >= o.bland_after;
        out.bland |= bland;
        int j = -1;
        float dj = 0.0f;
        for (int c = 0; c <= K; c++) {
            float d = obj[c];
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
            /* Every row starts as -obj (then its own incentive terms): the
             * first is negated, the others copied from it (a block copy is
             * a quarter of the element loop's instructions), last to first
             * so that row 0 gets its own terms after every copy. Each row's
             * values are those of ce.c's loop. */
            float *row0 = tab;
            for (int k = 0; k < K; k++)
                row0[k] = -obj[k];
            for (int A = nj - 1; A >= 0; A--) {
                float *row = tab + (size_t)A * w;
                if (A > 0)
                    memcpy(row, row0, (size_t)K * sizeof row[0]);
                row[K] = -1.0f;
                /* The Weyl fraction of ce.c: 24 bits, exact in float. */
                float u = (float)(((uint32_t)A * 2654435769u) >> 8) * (1.0f / 16777216.0f);
                row[K + 1] = cmax - cw[A] + CE_SP_PERTURB * (1.0f + u);
                ws->basic[A] = 1 + K + A;
                if (A == star)
                    continue;
                for (int i = 0, s = 1; i < n; i++, s *= CE_NA) {
                    const float *qi = qf + (size_t)i * nj;
                    int a = A / s % CE_NA, base = A - a * s;
                    for (int b = 0; b < CE_NA; b++)
                        if (b != a)
                            row[ce_pair_index(i, a, b)] -= qi[base + b * s] - qi[A];
                }
            }
            tab[(size_t)star * w + K + 1] = cmax;
            ws->basic[star] = 0;
            built = 1;
        }
        int p = -1;
        float best = 0.0f, best_a = 0.0f;
        for (int r = 0; r < nj; r++) {
            const float a = tab[(size_t)r * w + j], b = tab[(size_t)r * w + K + 1];
            if (r == star || a <= CE_SP_PIVOT_TOL)
                continue;
            const float t = (b > 0.0f ? b : 0.0f) / a;
            if (p < 0 || t < best ||
                (t == best && (bland ? ws->basic[r] < ws->basic[p] : a > best_a))) {
                p = r;
                best = t;
                best_a = a;
            }
        }
        if (p < 0) {
            if (dj < -CE_SP_NOISE_DJ) {
                st = COV_LP_UNBOUNDED;
                break;
            }
            noise[j] = 1;
            noisy = 1;
            continue;
        }
        if (!(tab[(size_t)p * w + K + 1] > 0.0f)) {
            out.degenerate++;
            run++;
        } else {
            run = 0;
        }
        pivot_f(tab, nj + 1, w, p, j, ws->nz);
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
        memset(prob, 0, (size_t)nj * sizeof prob[0]);
        prob[star] = 1.0;
    } else if (!extract_f(ws, nj, K, star, o.single_abs_tol, prob) && st == COV_LP_OPTIMAL) {
        st = COV_LP_INACCURATE;
    }
    /* The check, in double on the caller's payoffs: the double LP's check
     * (on payoffs scaled by 2^-e, which changes no comparison). */
    double sum_err, z = 0.0;
    float zf = 0.0f;
    double viol = cov_ce_violation(n, payoff, prob, &sum_err);
    for (int A = 0; A < nj; A++) {
        if (prob[A] == 0.0)
            continue;
        double c = 0.0;
        for (int i = 0; i < n; i++)
            c += payoff[(size_t)i * nj + A];
        z += prob[A] * c;
        zf += (float)prob[A] * cw[A];
    }
    out.objective = z;
    out.max_violation = viol;
    out.precision = 32;
    if (st == COV_LP_OPTIMAL &&
        (viol > o.single_rel_tol * m || sum_err > o.single_abs_tol))
        st = COV_LP_INACCURATE;
    /* Optimality, certified: the float tableau can drift into a basis that
     * is not dual feasible in exact arithmetic, where the P it prices is a
     * correlated equilibrium but not the best one. The double LP has no
     * such check (its rounding is 2^29 times smaller). */
    if (st == COV_LP_OPTIMAL && out.pivots > 0 &&
        !(dual_bound(ws, nj, K, ws->sp.acc) - zf <=
          (float)(CE_SP_GAP_FACTOR * o.single_rel_tol * mant)))
        st = COV_LP_INACCURATE;
    if (info)
        *info = out;
    return st;
}

/* The uCE LP's simplex, one source for both precisions: compiled twice,
 * with CE_PRECISION 64 (cov_ce_solve_double: every operation in double) and
 * CE_PRECISION 32 (cov_ce_solve_single: the tableau in IEEE single, so that
 * a Cortex-M4F's FPv4-SP does the pivots in hardware). agent/CMakeLists.txt
 * builds the two objects; ce.c holds the LP's API, its check and the
 * choice of precision (cov_ce_solve).
 *
 * The method: primal simplex on the DUAL of the uCE LP, in a dense condensed
 * tableau held in the caller's workspace.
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
 * and a game scaled by a power of two gets the same P bit for bit. The single
 * LP then rounds the scaled payoffs to float once: it solves the
 * float-rounded game, whose optimum differs from the double game's by at most
 * one float rounding of each payoff (2^-24 of max |Q| per entry).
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
 * Precision. A float carries 24 bits (6e-8 relative), and the tableau's
 * entries are O(1), so each pivot adds rounding of about 1e-7: every
 * threshold below moves up by the ratio of the precisions, rounded to a
 * decade, in the single LP. Its perturbation must stay above the right-hand
 * side's rounding or ties are not broken. Its P is converted to double,
 * normalised in double (one divide, then a multiply per nonzero entry) and
 * checked in double against the caller's payoffs (reading only P's
 * support, so it stays cheap on a target without a double FPU), at the
 * single tolerances; and one check more: optimality, by the duality gap of
 * the final basis's dual solution (dual_bound), in float. Rounding can leave
 * a float tableau in a basis that is not optimal in exact arithmetic; its P
 * is then an equilibrium but not the best one. The double LP has no such
 * check (its rounding is 2^29 times smaller). tests/ce measures both against
 * GLPK (docs/porting.md).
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

#if CE_PRECISION == 64
typedef double ce_real;
#define CE_SOLVE cov_ce_solve_double
#define CE_TAB(ws) ((ws)->tab)
#define CE_Q(ws) ((ws)->q)
#define CE_WELFARE(ws) ((ws)->welfare)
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
#define CE_ONE 1.0
#define CE_ABS_TOL(o) ((o).abs_tol)
#define CE_REL_TOL(o) ((o).rel_tol)
#elif CE_PRECISION == 32
typedef float ce_real;
#define CE_SOLVE cov_ce_solve_single
#define CE_TAB(ws) ((ws)->sp.tab)
#define CE_Q(ws) ((ws)->sp.q)
#define CE_WELFARE(ws) ((ws)->sp.welfare)
#define CE_PRICE_FRACTION 0.5f
#define CE_PIVOT_TOL 1e-6f
#define CE_NOISE_DJ 1e-4f
#define CE_DJ_FLOOR 1e-7f
#define CE_PERTURB 1e-6f
#define CE_ONE 1.0f
#define CE_ABS_TOL(o) ((o).single_abs_tol)
#define CE_REL_TOL(o) ((o).single_rel_tol)
/* The optimality certificate (dual_bound) accepts a duality gap up to this
 * many single_rel_tol * max |Q|: it catches a float basis gone wrong, not the
 * rounding of a right one. */
#define CE_GAP_FACTOR 10.0
#else
#error "CE_PRECISION must be 64 or 32 (agent/CMakeLists.txt compiles this file twice)"
#endif

static inline ce_real max_r(ce_real a, ce_real b)
{
    return a > b ? a : b;
}

/* cov_scale2(x, k) for |x 2^k| < 1: for a normal x and a normal result,
 * the exponent field moves by k (exact, the same value as cov_scale2's, and
 * no double multiply, which is a libgcc call on an FPv4-SP); anything else
 * goes through cov_scale2. */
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

/* y -= f x over n entries. Separate so the two rows can be restrict;
 * unrolled (the loop's overhead was half its cost on the target): each
 * entry is the same one operation either way. */
static void axpy_dense(ce_real *restrict y, const ce_real *restrict x, ce_real f, int n)
{
    int c = 0;
    for (; c + 4 <= n; c += 4) {
        y[c] -= f * x[c];
        y[c + 1] -= f * x[c + 1];
        y[c + 2] -= f * x[c + 2];
        y[c + 3] -= f * x[c + 3];
    }
    for (; c < n; c++)
        y[c] -= f * x[c];
}

/* Exchanges basic row p and nonbasic column j. The pivot row is scaled
 * first; its nonzero columns are listed so that sparse rows (the common case
 * early on, G has 5 n nonzeros per joint action) cost only their nonzeros,
 * and rows with a zero in column j are skipped outright. */
static void pivot(ce_real *tab, int rows, int w, int p, int j, int32_t *nz)
{
    ce_real *pr = tab + (size_t)p * w;
    const ce_real inv = CE_ONE / pr[j];
    int nnz = 0;
    pr[j] = CE_ONE; /* becomes inv: the coefficient of the leaving variable */
    for (int c = 0; c < w; c++) {
        if (pr[c] != 0) {
            pr[c] *= inv;
            nz[nnz++] = c;
        }
    }
    const int dense = 2 * nnz > w; /* contiguous loop beats the gather */
    for (int r = 0; r < rows; r++) {
        ce_real *row = tab + (size_t)r * w;
        ce_real f = row[j];
        if (r == p || f == 0)
            continue;
        row[j] = 0;
        if (dense) {
            axpy_dense(row, pr, f, w);
        } else {
            for (int t = 0; t < nnz; t++)
                row[nz[t]] -= f * pr[nz[t]];
        }
    }
}

/* The pure joint action `joint` deviates profitably nowhere, on the scaled
 * payoffs q (a NaN fails). */
static int pure_ok(int n, int nj, const ce_real *q, int joint)
{
    for (int i = 0, st = 1; i < n; i++, st *= CE_NA) {
        const ce_real *qi = q + (size_t)i * nj;
        int a = joint / st % CE_NA, base = joint - a * st;
        for (int b = 0; b < CE_NA; b++)
            if (!(qi[base + b * st] <= qi[joint]))
                return 0;
    }
    return 1;
}

#if CE_PRECISION == 64
/* Writes a distribution into prob from the reduced costs of the current
 * basis: tiny negatives clamped, then normalised. Returns 0 if a clamped
 * value or the sum error exceeds tol (not a primal-feasible point); if
 * nothing positive is left, prob becomes the pure action `star`. */
static int extract(const cov_ce_ws *ws, int nj, int K, int star, double tol, double *prob)
{
    const double *d = CE_TAB(ws) + (size_t)nj * (K + 2);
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
#else
/* P from the reduced costs into prob (double): clamped, normalised in
 * double, reading only the nonbasic columns (P's support). Returns 0 if a
 * clamped value or the sum error exceeds tol; if nothing positive is left,
 * prob becomes the pure action star. */
static int extract(const cov_ce_ws *ws, int nj, int K, int star, double tol, double *prob)
{
    const float *d = CE_TAB(ws) + (size_t)nj * (K + 2);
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
    const float *tab = CE_TAB(ws), *q = CE_Q(ws);
    const int w = K + 2;
    memcpy(acc, CE_WELFARE(ws), (size_t)nj * sizeof acc[0]);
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
#endif

cov_lp_status CE_SOLVE(cov_ce_ws *ws, int n, const double *payoff, const cov_lp_options *opt,
                       double *prob, cov_lp_info *info)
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
    if (!ws || !payoff || !prob || n < 1 || n > COV_LP_MAX_DRONES || !ce_options_ok(&o))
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
    const double mant = cov_scale2(m, -e); /* m in normalised units: [0.5, 1) or 0 */
    ce_real *q = CE_Q(ws), *cw = CE_WELFARE(ws);
    for (int t = 0; t < n * nj; t++)
        q[t] = (ce_real)scale2_fast(payoff[t], -e);

    /* A* maximises welfare; among ties prefer a pure equilibrium, whose basis
     * is optimal at once (tied Q tables are common early in training). */
    int star = 0;
    for (int A = 0; A < nj; A++) {
        ce_real c = 0;
        for (int i = 0; i < n; i++)
            c += q[(size_t)i * nj + A];
        cw[A] = c;
        if (c > cw[star])
            star = A;
    }
    if (!pure_ok(n, nj, q, star)) {
        for (int A = star + 1; A < nj; A++) {
            if (cw[A] == cw[star] && pure_ok(n, nj, q, A)) {
                star = A;
                break;
            }
        }
    }
    const ce_real cmax = cw[star];

    /* Reduced-cost row of the starting basis: d_{y_k} = -G[k][A*]. */
    ce_real *tab = CE_TAB(ws), *obj = tab + (size_t)nj * w;
    memset(obj, 0, (size_t)w * sizeof obj[0]);
    for (int i = 0, st = 1; i < n; i++, st *= CE_NA) {
        const ce_real *qi = q + (size_t)i * nj;
        int a = star / st % CE_NA, base = star - a * st;
        for (int b = 0; b < CE_NA; b++)
            if (b != a)
                obj[ce_pair_index(i, a, b)] = qi[star] - qi[base + b * st];
    }
    obj[K] = CE_ONE; /* s_{A*}: P(A*) = 1 */
    obj[K + 1] = -cmax;
    for (int k = 0; k < K; k++)
        ws->nonbasic[k] = 1 + k;
    ws->nonbasic[K] = 1 + K + star;

    const ce_real tol_y =
        max_r(CE_PRICE_FRACTION * (ce_real)(CE_REL_TOL(o) * mant), CE_DJ_FLOOR);
    const ce_real tol_s = max_r(CE_PRICE_FRACTION * (ce_real)CE_ABS_TOL(o), CE_DJ_FLOOR);
    int run = 0, built = 0, noisy = 0;
    unsigned char noise[COV_CE_MAX_ROWS]; /* columns set aside, see CE_NOISE_DJ */
    memset(noise, 0, sizeof noise);
    cov_lp_status st = COV_LP_OPTIMAL;
    for (;;) {
        /* Pricing: Dantzig (most negative), or Bland (smallest index). */
        const int bland = run >= o.bland_after;
        out.bland |= bland;
        int j = -1;
        ce_real dj = 0;
        for (int c = 0; c <= K; c++) {
            ce_real d = obj[c];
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
             * sum_k G[k][A*] y_k. Every row starts as -obj (then its own
             * incentive terms): the first is negated, the others copied
             * from it (a block copy is a quarter of the element loop's
             * instructions), last to first so that row 0 gets its own terms
             * after every copy. */
            ce_real *row0 = tab;
            for (int k = 0; k < K; k++)
                row0[k] = -obj[k];
            for (int A = nj - 1; A >= 0; A--) {
                ce_real *row = tab + (size_t)A * w;
                if (A > 0)
                    memcpy(row, row0, (size_t)K * sizeof row[0]);
                row[K] = -CE_ONE;
                /* Weyl sequence: distinct, well spread fractions of A (24
                 * bits, exact in either precision). */
                ce_real u = (ce_real)(((uint32_t)A * 2654435769u) >> 8) *
                            (CE_ONE / (ce_real)16777216.0);
                row[K + 1] = cmax - cw[A] + CE_PERTURB * (CE_ONE + u);
                ws->basic[A] = 1 + K + A;
                if (A == star)
                    continue;
                for (int i = 0, s = 1; i < n; i++, s *= CE_NA) {
                    const ce_real *qi = q + (size_t)i * nj;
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
        /* Ratio test, the basic variable of v's row excepted (v is free):
         * the smallest step that drives a basic variable to zero. The
         * perturbation makes exact ties rare; among them the largest pivot
         * element leaves (stability), or under Bland the smallest index. */
        int p = -1;
        ce_real best = 0, best_a = 0;
        for (int r = 0; r < nj; r++) {
            const ce_real a = tab[(size_t)r * w + j], b = tab[(size_t)r * w + K + 1];
            if (r == star || a <= CE_PIVOT_TOL)
                continue;
            const ce_real t = (b > 0 ? b : 0) / a;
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
        if (!(tab[(size_t)p * w + K + 1] > 0)) {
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
    } else if (!extract(ws, nj, K, star, CE_ABS_TOL(o), prob) && st == COV_LP_OPTIMAL) {
        st = COV_LP_INACCURATE;
    }
    /* Independent check of what is returned */
    double sum_err, z = 0.0;
#if CE_PRECISION == 64
    /* from the scaled payoffs (the scale changes no comparison) */
    double viol = cov_ce_violation(n, q, prob, &sum_err);
    for (int A = 0; A < nj; A++)
        z += prob[A] * cw[A];
    out.objective = cov_scale2(z, e);
    out.max_violation = cov_scale2(viol, e);
    out.precision = 64;
#else
    /* in double on the caller's payoffs, the double LP's check */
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
#endif
    /* the violation in the check's units: normalised (double), the caller's
     * (single) */
    const double vmax = CE_PRECISION == 64 ? mant : m;
    if (st == COV_LP_OPTIMAL && (viol > CE_REL_TOL(o) * vmax || sum_err > CE_ABS_TOL(o)))
        st = COV_LP_INACCURATE;
#if CE_PRECISION == 32
    /* Optimality, certified: the float tableau can drift into a basis that
     * is not dual feasible in exact arithmetic, where the P it prices is a
     * correlated equilibrium but not the best one. */
    if (st == COV_LP_OPTIMAL && out.pivots > 0 &&
        !(dual_bound(ws, nj, K, ws->sp.acc) - zf <=
          (float)(CE_GAP_FACTOR * CE_REL_TOL(o) * mant)))
        st = COV_LP_INACCURATE;
#endif
    if (info)
        *info = out;
    return st;
}

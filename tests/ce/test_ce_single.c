/* The single-precision LP (cov_ce_solve_single) against GLPK and against the
 * double LP, on the game families of test_ce_random.c, and the build's LP
 * (cov_ce_solve) with its fallback.
 *
 * Per family it measures (printed; docs/porting.md quotes them):
 *  - fallback: games whose single-precision result failed its check (any
 *    status but OPTIMAL), where cov_ce_solve in a COV_LP_FLOAT build runs
 *    the double LP;
 *  - objective gap: |objective of the single P - GLPK's optimum| / max |Q|,
 *    largest and mean over the games the single LP solved;
 *  - changed P: games in which the single P differs from the double LP's
 *    (largest |P_single(A) - P_double(A)| above CE_SP_CHANGED), and of the
 *    inverse-CDF draws the agent makes from P (CE_SP_DRAWS fixed uniforms
 *    per game), the fraction that picks another joint action.
 * and asserts: every single OPTIMAL P passes the independent check at the
 * single tolerances, its objective is no more than CE_SP_OBJ_BOUND * max |Q| below
 * GLPK's (above it by more in at most CE_SP_ABOVE_BOUND of the games: P meets
 * the incentives to single_rel_tol only), fallbacks stay under
 * CE_SP_FALLBACK_BOUND of the games, and
 * cov_ce_solve's result is always OPTIMAL and equal, bit for bit, to the
 * LP it says it used. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include <cmocka.h>

#include "ce_check.h"
#include "cov/glpk_ce.h"

/* Bounds asserted (measured figures are far inside, see docs/porting.md). */
#define CE_SP_OBJ_BOUND 1e-4      /* objective gap, times max |Q| */
#define CE_SP_FALLBACK_BOUND 0.04 /* fallbacks per game, every family */
#define CE_SP_ABOVE_BOUND 0.005   /* games whose objective exceeds GLPK's by more
                                     than CE_SP_OBJ_BOUND * max |Q| */
#define CE_SP_CHANGED 1e-6        /* a probability moved by more: P changed */
enum { CE_SP_DRAWS = 16 };

typedef struct sp_kind {
    const char *name;
    ce_gen g;
    int n, count;
    /* measured */
    int games, lp_games, single_ok, fallback, bug, failures, changed, above;
    long draws, draws_changed;
    double gap_max, gap_sum, viol_max;
    int pivots_max;
} sp_kind;

static cov_ce_ws ws;
static double q[COV_LP_MAX_DRONES * COV_CE_MAX_JOINT];
static double ps[COV_CE_MAX_JOINT], pd[COV_CE_MAX_JOINT], pb[COV_CE_MAX_JOINT],
    pg[COV_CE_MAX_JOINT];

/* The agent's draw (agent.c): the first A whose cumulative P exceeds u. */
static int draw(int nj, const double *p, double u)
{
    double cum = 0.0;
    int last = 0;
    for (int A = 0; A < nj; A++) {
        if (p[A] <= 0.0)
            continue;
        last = A;
        cum += p[A];
        if (u < cum)
            return A;
    }
    return last;
}

static int same_bits(const double *a, const double *b, int nj)
{
    return memcmp(a, b, (size_t)nj * sizeof a[0]) == 0;
}

static void note_fail(sp_kind *k, int t, const char *why)
{
    if (k->failures++ < 5)
        fprintf(stderr, "%s #%d: %s\n", k->name, t, why);
}

static void run_kind(void **state)
{
    sp_kind *k = *state;
    cov_lp_options opt;
    cov_lp_default_options(&opt);
    cov_rng rng;
    /* test_ce_random.c's streams: the same games */
    cov_rng_seed(&rng, 0x5eed0000u + (uint64_t)k->g * 16u + (uint64_t)k->n, 7);
    const int nj = ce_joint_count(k->n);
    char why[200];
    for (int t = 0; t < k->count; t++) {
        ce_generate(k->g, &rng, k->n, q);
        const double m = ce_max_abs(k->n, q);
        cov_lp_info is, id, ib;
        cov_lp_status ss = cov_ce_solve_single(&ws, k->n, q, &opt, ps, &is);
        cov_lp_status sd = cov_ce_solve_double(&ws, k->n, q, &opt, pd, &id);
        cov_lp_status sb = cov_ce_solve(&ws, k->n, q, &opt, pb, &ib);
        double ref = 0.0;
        int rc = cov_glpk_ce_solve(k->n, q, pg, &ref, NULL);
        k->games++;
        k->lp_games += id.pivots > 0;
        if (is.pivots > k->pivots_max)
            k->pivots_max = is.pivots;
        if (rc != 0 || sd != COV_LP_OPTIMAL) {
            snprintf(why, sizeof why, "reference failed (GLPK %d, double LP %s)", rc,
                     cov_lp_status_str(sd));
            note_fail(k, t, why);
            continue;
        }
        /* the build's LP: OPTIMAL, and exactly the LP it reports */
        if (sb != COV_LP_OPTIMAL)
            note_fail(k, t, "cov_ce_solve not optimal");
        if (COV_LP_FLOAT && ss == COV_LP_OPTIMAL) {
            if (ib.precision != 32 || ib.fallback || !same_bits(pb, ps, nj))
                note_fail(k, t, "cov_ce_solve differs from the single LP it should return");
        } else {
            if (ib.precision != 64 || ib.fallback != (COV_LP_FLOAT ? 1 : 0) ||
                !same_bits(pb, pd, nj))
                note_fail(k, t, "cov_ce_solve differs from the double LP it should return");
            if (COV_LP_FLOAT && ib.single_status != (int)ss)
                note_fail(k, t, "cov_ce_solve reports another single-precision status");
        }
        if (ss == COV_LP_INFEASIBLE || ss == COV_LP_BAD_INPUT)
            k->bug++;
        if (ss != COV_LP_OPTIMAL) {
            k->fallback++;
            continue;
        }
        k->single_ok++;
        if (is.precision != 32)
            note_fail(k, t, "single LP reports precision != 32");
        /* the independent check, at the single tolerances */
        ce_check c = ce_evaluate(k->n, q, ps);
        if (!(fabs(c.sum - 1.0) <= CE_SUM_TOL) || !(c.min_p >= 0.0) ||
            !(c.violation <= (opt.single_rel_tol + 1e-12) * m)) {
            snprintf(why, sizeof why, "single P fails the check: sum %.17g, min %.3g, "
                     "violation %.3g (allowed %.3g)", c.sum, c.min_p, c.violation,
                     opt.single_rel_tol * m);
            note_fail(k, t, why);
        }
        if (!(fabs(is.objective - c.objective) <= 1e-12 * fmax(m, fabs(c.objective))) ||
            !(fabs(is.max_violation - c.violation) <= 1e-12 * m))
            note_fail(k, t, "single LP's info disagrees with its P");
        /* below the optimum: the single LP's certificate bounds it */
        double below = m > 0.0 ? (ref - c.objective) / m : ref - c.objective;
        if (!(below <= CE_SP_OBJ_BOUND)) {
            snprintf(why, sizeof why, "objective %.17g below GLPK's %.17g by %.3g of max |Q|",
                     c.objective, ref, below);
            note_fail(k, t, why);
        }
        /* above it: P meets the incentives only to single_rel_tol, and in an
         * ill-conditioned game that buys welfare (counted, bounded below) */
        double gap = fabs(below);
        if (-below > CE_SP_OBJ_BOUND)
            k->above++;
        k->gap_max = fmax(k->gap_max, gap);
        k->gap_sum += gap;
        if (m > 0.0)
            k->viol_max = fmax(k->viol_max, c.violation / m);
        double dmax = 0.0;
        for (int A = 0; A < nj; A++)
            dmax = fmax(dmax, fabs(ps[A] - pd[A]));
        k->changed += dmax > CE_SP_CHANGED;
        for (int d = 0; d < CE_SP_DRAWS; d++) {
            double u = ((double)d + 0.5) / CE_SP_DRAWS;
            k->draws++;
            k->draws_changed += draw(nj, ps, u) != draw(nj, pd, u);
        }
    }
    print_message("%-18s %5d games (%5d LP), fallback %3d, changed P %4d, draws changed "
                  "%6.3f%%, gap max %.2e mean %.2e, above by > %.0e: %d, violation max %.2e, "
                  "max %d pivots\n",
                  k->name, k->games, k->lp_games, k->fallback, k->changed,
                  k->draws ? 100.0 * (double)k->draws_changed / (double)k->draws : 0.0,
                  k->gap_max, k->single_ok ? k->gap_sum / k->single_ok : 0.0, CE_SP_OBJ_BOUND,
                  k->above, k->viol_max,
                  k->pivots_max);
    assert_int_equal(k->games, k->count);
    assert_int_equal(k->failures, 0);
    assert_int_equal(k->bug, 0);
    assert_true((double)k->fallback <= CE_SP_FALLBACK_BOUND * k->games);
    assert_true((double)k->above <= CE_SP_ABOVE_BOUND * k->games);
}

#define KIND(nm, gg, nn, cc) {.name = (nm), .g = (gg), .n = (nn), .count = (cc)}
static sp_kind kinds[] = {
    KIND("uniform/2", GEN_UNIFORM, 2, 3000),
    KIND("signed/2", GEN_SIGNED, 2, 1000),
    KIND("tied012/2", GEN_TIED3, 2, 1000),
    KIND("constsum012/2", GEN_CONSTSUM3, 2, 1000),
    KIND("binary/2", GEN_BINARY, 2, 1000),
    KIND("identical/2", GEN_IDENTICAL, 2, 500),
    KIND("identical-tied/2", GEN_IDENTICAL_TIED, 2, 300),
    KIND("zero-sum/2", GEN_ZERO_SUM, 2, 300),
    KIND("float/2", GEN_FLOAT, 2, 500),
    KIND("tiny/2", GEN_TINY, 2, 300),
    KIND("huge/2", GEN_HUGE, 2, 300),
#if COV_LP_MAX_DRONES >= 3
    KIND("uniform/3", GEN_UNIFORM, 3, 600),
    KIND("signed/3", GEN_SIGNED, 3, 250),
    KIND("tied012/3", GEN_TIED3, 3, 200),
    KIND("constsum012/3", GEN_CONSTSUM3, 3, 300),
    KIND("binary/3", GEN_BINARY, 3, 200),
    KIND("identical/3", GEN_IDENTICAL, 3, 100),
    KIND("zero-sum/3", GEN_ZERO_SUM, 3, 60),
    KIND("float/3", GEN_FLOAT, 3, 100),
    KIND("tiny/3", GEN_TINY, 3, 60),
    KIND("huge/3", GEN_HUGE, 3, 60),
#endif
};
enum { NKINDS = sizeof kinds / sizeof kinds[0] };

/* Totals over all families (the figures of docs/porting.md). */
static void totals(void **state)
{
    (void)state;
    long games = 0, lp = 0, fb = 0, ch = 0, dr = 0, drc = 0, above = 0;
    double gmax = 0.0, gsum = 0.0;
    long ok = 0;
    for (int k = 0; k < NKINDS; k++) {
        games += kinds[k].games;
        lp += kinds[k].lp_games;
        fb += kinds[k].fallback;
        ch += kinds[k].changed;
        dr += kinds[k].draws;
        drc += kinds[k].draws_changed;
        gmax = fmax(gmax, kinds[k].gap_max);
        gsum += kinds[k].gap_sum;
        ok += kinds[k].single_ok;
        above += kinds[k].above;
    }
    print_message("all: %ld games (%ld need pivots), fallback %ld (%.3f%%), changed P %ld "
                  "(%.2f%% of games), draws changed %.3f%%, objective gap max %.2e mean %.2e "
                  "of max |Q|, %ld above the optimum by more than %.0e of it\n",
                  games, lp, fb, 100.0 * (double)fb / (double)games, ch,
                  100.0 * (double)ch / (double)games, 100.0 * (double)drc / (double)dr, gmax,
                  ok ? gsum / (double)ok : 0.0, above, CE_SP_OBJ_BOUND);
    assert_true(games >= 10000);
}

/* Chicken (see test_ce.c): the uCE is P(Y,Y) = 1/2, P(D,Y) = P(Y,D) = 1/4. */
static void chicken(double *g)
{
    const int nj = CE_NA * CE_NA;
    for (int A = 0; A < nj; A++)
        g[A] = g[nj + A] = -100.0;
    g[0] = 0.0, g[nj + 0] = 0.0;
    g[0 + CE_NA] = 7.0, g[nj + 0 + CE_NA] = 2.0;
    g[1] = 2.0, g[nj + 1] = 7.0;
    g[1 + CE_NA] = 6.0, g[nj + 1 + CE_NA] = 6.0;
}

static void chicken_single(void **state)
{
    (void)state;
    chicken(q);
    cov_lp_info info;
    assert_int_equal(cov_ce_solve_single(&ws, 2, q, NULL, ps, &info), COV_LP_OPTIMAL);
    assert_true(info.pivots > 0);
    assert_int_equal(info.precision, 32);
    assert_true(fabs(ps[1 + CE_NA] - 0.5) <= 1e-6);
    assert_true(fabs(ps[CE_NA] - 0.25) <= 1e-6);
    assert_true(fabs(ps[1] - 0.25) <= 1e-6);
    assert_true(fabs(info.objective - 10.5) <= 1e-4);
}

/* Fallback: a single tolerance of 0 makes the single-precision check fail
 * (its P carries float rounding); cov_ce_solve then returns the double
 * LP's P bit for bit, flagged, in a COV_LP_FLOAT build, and the double LP's
 * alone otherwise. */
static void fallback_to_double(void **state)
{
    (void)state;
    chicken(q);
    cov_lp_options opt;
    cov_lp_default_options(&opt);
    opt.single_rel_tol = 0.0;
    opt.single_abs_tol = 0.0;
    cov_lp_info is, id, ib;
    assert_int_equal(cov_ce_solve_single(&ws, 2, q, &opt, ps, &is), COV_LP_INACCURATE);
    assert_int_equal(cov_ce_solve_double(&ws, 2, q, &opt, pd, &id), COV_LP_OPTIMAL);
    assert_int_equal(cov_ce_solve(&ws, 2, q, &opt, pb, &ib), COV_LP_OPTIMAL);
    assert_true(same_bits(pb, pd, CE_NA * CE_NA));
    assert_int_equal(ib.precision, 64);
    assert_int_equal(ib.fallback, COV_LP_FLOAT ? 1 : 0);
    assert_int_equal(ib.single_status, COV_LP_FLOAT ? (int)COV_LP_INACCURATE : 0);
    assert_int_equal(ib.pivots, id.pivots);
}

static void bad_input_single(void **state)
{
    (void)state;
    chicken(q);
    cov_lp_options opt;
    cov_lp_default_options(&opt);
    cov_lp_info info;
    assert_int_equal(cov_ce_solve_single(NULL, 2, q, NULL, ps, &info), COV_LP_BAD_INPUT);
    assert_int_equal(cov_ce_solve_single(&ws, 0, q, NULL, ps, &info), COV_LP_BAD_INPUT);
    assert_int_equal(cov_ce_solve_single(&ws, COV_LP_MAX_DRONES + 1, q, NULL, ps, &info),
                     COV_LP_BAD_INPUT);
    opt.single_rel_tol = 1.0;
    assert_int_equal(cov_ce_solve_single(&ws, 2, q, &opt, ps, &info), COV_LP_BAD_INPUT);
    assert_int_equal(cov_ce_solve_double(&ws, 2, q, &opt, ps, &info), COV_LP_BAD_INPUT);
    assert_int_equal(cov_ce_solve(&ws, 2, q, &opt, ps, &info), COV_LP_BAD_INPUT);
    opt.single_rel_tol = 1e-5;
    opt.single_abs_tol = -1e-3;
    assert_int_equal(cov_ce_solve_single(&ws, 2, q, &opt, ps, &info), COV_LP_BAD_INPUT);
    assert_int_equal(info.pivots, 0);
    assert_int_equal(info.precision, 0);
    q[5] = NAN;
    assert_int_equal(cov_ce_solve_single(&ws, 2, q, NULL, ps, &info), COV_LP_BAD_INPUT);
}

/* Same input, same output, whatever the workspace held; and a game scaled by
 * 2^k gives the same P bit for bit (the scaling is exact, then the same float
 * rounding). */
static void determinism_and_scale_single(void **state)
{
    (void)state;
    cov_rng rng;
    cov_rng_seed(&rng, 99u, 3u);
    const int nj = CE_NA * CE_NA;
    for (int t = 0; t < 200; t++) {
        ce_generate(GEN_SIGNED, &rng, 2, q);
        cov_lp_info a, b;
        cov_lp_status s1 = cov_ce_solve_single(&ws, 2, q, NULL, ps, &a);
        memset(&ws, 0xa5, sizeof ws);
        for (int i = 0; i < 2 * nj; i++)
            q[i] *= 0x1p-40;
        cov_lp_status s2 = cov_ce_solve_single(&ws, 2, q, NULL, pd, &b);
        assert_int_equal(s1, s2);
        assert_true(same_bits(ps, pd, nj));
        assert_int_equal(a.pivots, b.pivots);
        assert_true(a.objective * 0x1p-40 == b.objective);
    }
}

int main(void)
{
    struct CMUnitTest tests[NKINDS + 5];
    int nt = 0;
    tests[nt++] = (struct CMUnitTest)cmocka_unit_test(chicken_single);
    tests[nt++] = (struct CMUnitTest)cmocka_unit_test(fallback_to_double);
    tests[nt++] = (struct CMUnitTest)cmocka_unit_test(bad_input_single);
    tests[nt++] = (struct CMUnitTest)cmocka_unit_test(determinism_and_scale_single);
    for (int k = 0; k < NKINDS; k++) {
        struct CMUnitTest t = cmocka_unit_test_prestate(run_kind, &kinds[k]);
        t.name = kinds[k].name;
        tests[nt++] = t;
    }
    tests[nt++] = (struct CMUnitTest)cmocka_unit_test(totals);
    return _cmocka_run_group_tests("ce_single_vs_glpk", tests, (size_t)nt, NULL, NULL);
}

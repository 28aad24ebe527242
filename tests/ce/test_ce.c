/* The uCE solver on hand-built games with known answers, and its contract:
 * statuses, options, bad input, the pivot cap, Bland's rule, determinism,
 * scale invariance, the pure shortcut and the violation measure. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "ce_check.h"
#include "cov/glpk_ce.h"

static cov_ce_ws ws, ws2;
static double q[COV_LP_MAX_DRONES * COV_CE_MAX_JOINT];
static double p[COV_CE_MAX_JOINT], p2[COV_CE_MAX_JOINT];

static int joint2(int a0, int a1) { return a0 + CE_NA * a1; }

/* Chicken (Aumann's example) in actions 0 = dare, 1 = yield of a 6-action
 * game: (D,D) 0,0; (D,Y) 7,2; (Y,D) 2,7; (Y,Y) 6,6. Any joint action in
 * which someone plays 2..5 pays -100 to all, so no mass can go there (the
 * drone told 2..5 would deviate). The welfare maximum (Y,Y) is not an
 * equilibrium; the uCE is P(Y,Y) = 1/2, P(D,Y) = P(Y,D) = 1/4, value 10.5
 * (by hand: maximise 12 p_yy + 9 (p_dy + p_yd) s.t. p_yy <= 2 p_dy,
 * p_yy <= 2 p_yd, sums to 1). */
static void chicken(double *g)
{
    static const double r0[2][2] = {{0, 7}, {2, 6}}, r1[2][2] = {{0, 2}, {7, 6}};
    for (int A = 0; A < 36; A++) {
        int a0 = A % CE_NA, a1 = A / CE_NA;
        int real = a0 < 2 && a1 < 2;
        g[A] = real ? r0[a0][a1] : -100.0;
        g[36 + A] = real ? r1[a0][a1] : -100.0;
    }
}

/* Public goods: drone i contributes x_i = a_i / 5 and gets 3 * (mean of the
 * others' x) - x_i. Contributing nothing strictly dominates, so the only CE
 * is the joint action 0 (value 0), while welfare 2 sum x peaks at all 5. */
static void public_goods(int n, double *g)
{
    int nj = ce_joint_count(n);
    for (int A = 0; A < nj; A++) {
        double x[COV_LP_MAX_DRONES], total = 0.0;
        for (int i = 0, r = A; i < n; i++, r /= CE_NA)
            total += x[i] = (r % CE_NA) / 5.0;
        for (int i = 0; i < n; i++)
            g[i * nj + A] = 3.0 * (total - x[i]) / (n - 1) - x[i];
    }
}

/* Coordination: everyone paid 1 + a when all play the same a, else 0. The
 * welfare maximum "all play 5" is a pure equilibrium. */
static void coordination(int n, double *g)
{
    int nj = ce_joint_count(n);
    for (int A = 0; A < nj; A++) {
        int a = A % CE_NA, same = 1;
        for (int i = 1, r = A / CE_NA; i < n; i++, r /= CE_NA)
            same &= r % CE_NA == a;
        for (int i = 0; i < n; i++)
            g[i * nj + A] = same ? 1.0 + a : 0.0;
    }
}

static int all_fives(int n)
{
    int A = 0;
    for (int i = 0; i < n; i++)
        A = A * CE_NA + 5;
    return A;
}

static void assert_valid(int n, const double *g, const double *prob)
{
    ce_check c = ce_evaluate(n, g, prob);
    char why[160];
    if (!ce_check_ok(n, g, &c, why, sizeof why))
        fail_msg("%s", why);
}

static void status_strings(void **state)
{
    (void)state;
    const char *seen[6];
    for (int s = COV_LP_OPTIMAL; s <= COV_LP_BAD_INPUT; s++) {
        seen[s] = cov_lp_status_str((cov_lp_status)s);
        assert_non_null(seen[s]);
        for (int t = 0; t < s; t++)
            assert_string_not_equal(seen[s], seen[t]);
    }
    assert_string_equal(cov_lp_status_str(COV_LP_OPTIMAL), "optimal");
    assert_string_equal(cov_lp_status_str(COV_LP_ITERATION_LIMIT), "iteration limit");
    assert_string_equal(cov_lp_status_str((cov_lp_status)99), "unknown status");
}

static void default_options(void **state)
{
    (void)state;
    cov_lp_options o;
    cov_lp_default_options(&o);
    assert_true(o.abs_tol == 1e-9 && o.rel_tol == 1e-9);
    assert_int_equal(o.max_pivots, 2000);
    assert_int_equal(o.bland_after, 50);
    /* NULL options mean the defaults. */
    chicken(q);
    cov_lp_info a, b;
    assert_int_equal(cov_ce_solve_double(&ws, 2, q, NULL, p, &a), COV_LP_OPTIMAL);
    assert_int_equal(cov_ce_solve_double(&ws, 2, q, &o, p2, &b), COV_LP_OPTIMAL);
    assert_memory_equal(p, p2, 36 * sizeof p[0]);
    /* info may be NULL. */
    assert_int_equal(cov_ce_solve_double(&ws, 2, q, NULL, p2, NULL), COV_LP_OPTIMAL);
    assert_memory_equal(p, p2, 36 * sizeof p[0]);
}

static void single_drone(void **state)
{
    (void)state;
    static const double g[6] = {1.0, 3.0, -2.0, 3.0, 0.5, 2.999};
    cov_lp_info info;
    assert_int_equal(cov_ce_solve_double(&ws, 1, g, NULL, p, &info), COV_LP_OPTIMAL);
    /* Tied maxima: the first is taken. */
    for (int A = 0; A < 6; A++)
        assert_true(p[A] == (A == 1 ? 1.0 : 0.0));
    assert_true(info.objective == 3.0);
    assert_int_equal(info.pivots, 0);
    assert_true(cov_ce_pure_ok(1, g, 1) && cov_ce_pure_ok(1, g, 3));
    assert_false(cov_ce_pure_ok(1, g, 5));
}

static void chicken_known_value(void **state)
{
    (void)state;
    chicken(q);
    cov_lp_info info;
    assert_int_equal(cov_ce_solve_double(&ws, 2, q, NULL, p, &info), COV_LP_OPTIMAL);
    assert_true(info.pivots > 1);
    assert_false(cov_ce_pure_ok(2, q, joint2(1, 1)));
    assert_float_equal(info.objective, 10.5, 1e-12);
    for (int A = 0; A < 36; A++) {
        double want = A == joint2(1, 1) ? 0.5 : (A == joint2(0, 1) || A == joint2(1, 0)) ? 0.25 : 0.0;
        assert_float_equal(p[A], want, 1e-12);
    }
    assert_true(info.max_violation <= 1e-9 * 100.0);
    assert_valid(2, q, p);
    double ref;
    assert_int_equal(cov_glpk_ce_solve(2, q, NULL, &ref, NULL), 0);
    assert_float_equal(ref, 10.5, 1e-9);
}

static void dominant_strategy_games(void **state)
{
    (void)state;
    for (int n = 2; n <= COV_LP_MAX_DRONES && n <= 3; n++) {
        public_goods(n, q);
        cov_lp_info info;
        assert_int_equal(cov_ce_solve_double(&ws, n, q, NULL, p, &info), COV_LP_OPTIMAL);
        assert_true(info.pivots > 0);
        assert_float_equal(p[0], 1.0, 1e-12);
        assert_float_equal(info.objective, 0.0, 1e-12);
        assert_true(cov_ce_pure_ok(n, q, 0));
        assert_false(cov_ce_pure_ok(n, q, all_fives(n)));
        assert_valid(n, q, p);
    }
}

static void coordination_games(void **state)
{
    (void)state;
    for (int n = 1; n <= COV_LP_MAX_DRONES; n++) {
        coordination(n, q);
        cov_lp_info info;
        assert_int_equal(cov_ce_solve_double(&ws, n, q, NULL, p, &info), COV_LP_OPTIMAL);
        assert_int_equal(info.pivots, 0);
        assert_true(cov_ce_pure_ok(n, q, all_fives(n)));
        assert_true(p[all_fives(n)] == 1.0);
        assert_true(info.objective == 6.0 * n);
    }
}

/* Three drones, each dares (0) or yields (1); 2..5 are ruinous as in
 * chicken(). A yielder gets 6 less 3 per darer; a darer gets 8 if all others
 * yield, 2 if exactly one other dares, -4 if both do. Welfare peaks at
 * everyone yielding (18), which is no equilibrium (daring pays 8 > 6), so
 * the uCE is mixed; its value is GLPK's. */
static void three_drone_chicken(void **state)
{
    (void)state;
    if (COV_LP_MAX_DRONES < 3)
        skip();
    int nj = ce_joint_count(3);
    for (int A = 0; A < nj; A++) {
        int a[3] = {A % 6, A / 6 % 6, A / 36}, darers = 0, real = 1;
        for (int i = 0; i < 3; i++) {
            real &= a[i] < 2;
            darers += a[i] == 0;
        }
        for (int i = 0; i < 3; i++) {
            int others = darers - (a[i] == 0);
            q[i * nj + A] = !real ? -100.0 : a[i] == 1 ? 6.0 - 3.0 * others
                                                       : (others == 0 ? 8.0 : others == 1 ? 2.0 : -4.0);
        }
    }
    int yyy = 1 + 6 + 36;
    assert_false(cov_ce_pure_ok(3, q, yyy));
    cov_lp_info info;
    assert_int_equal(cov_ce_solve_double(&ws, 3, q, NULL, p, &info), COV_LP_OPTIMAL);
    double ref;
    assert_int_equal(cov_glpk_ce_solve(3, q, NULL, &ref, NULL), 0);
    assert_true(ce_objective_agrees(3, q, info.objective, ref));
    assert_true(info.objective < 18.0 - 0.1);
    int support = 0;
    for (int A = 0; A < nj; A++)
        support += p[A] > 1e-9;
    assert_true(support >= 2);
    assert_valid(3, q, p);
}

static void all_zero_games(void **state)
{
    (void)state;
    memset(q, 0, sizeof q);
    for (int n = 1; n <= COV_LP_MAX_DRONES; n++) {
        cov_lp_info info;
        assert_int_equal(cov_ce_solve_double(&ws, n, q, NULL, p, &info), COV_LP_OPTIMAL);
        assert_int_equal(info.pivots, 0);
        assert_true(p[0] == 1.0 && info.objective == 0.0 && info.max_violation == 0.0);
        for (int A = 1; A < ce_joint_count(n); A++)
            assert_true(p[A] == 0.0);
    }
}

static void bad_input(void **state)
{
    (void)state;
    chicken(q);
    cov_lp_options o;
    cov_lp_default_options(&o);
    cov_lp_info info;
    const double sentinel = 12345.0;
    for (int A = 0; A < 36; A++)
        p[A] = sentinel;
    int bad_n[] = {0, -1, COV_LP_MAX_DRONES + 1, 1000};
    for (size_t k = 0; k < sizeof bad_n / sizeof bad_n[0]; k++) {
        info.pivots = 7;
        assert_int_equal(cov_ce_solve_double(&ws, bad_n[k], q, &o, p, &info), COV_LP_BAD_INPUT);
        assert_int_equal(info.pivots, 0); /* info zeroed */
    }
    const double nonfinite[] = {NAN, INFINITY, -INFINITY};
    for (size_t k = 0; k < 3; k++) {
        chicken(q);
        q[36 + 17] = nonfinite[k];
        assert_int_equal(cov_ce_solve_double(&ws, 2, q, &o, p, &info), COV_LP_BAD_INPUT);
    }
    chicken(q);
    assert_int_equal(cov_ce_solve_double(NULL, 2, q, &o, p, &info), COV_LP_BAD_INPUT);
    assert_int_equal(cov_ce_solve_double(&ws, 2, NULL, &o, p, &info), COV_LP_BAD_INPUT);
    assert_int_equal(cov_ce_solve_double(&ws, 2, q, &o, NULL, &info), COV_LP_BAD_INPUT);
    cov_lp_options bad[5] = {o, o, o, o, o};
    bad[0].abs_tol = -1e-9;
    bad[1].rel_tol = NAN;
    bad[2].max_pivots = -1;
    bad[3].bland_after = -1;
    bad[4].abs_tol = 1.0;
    for (int k = 0; k < 5; k++)
        assert_int_equal(cov_ce_solve_double(&ws, 2, q, &bad[k], p, &info), COV_LP_BAD_INPUT);
    for (int A = 0; A < 36; A++)
        assert_true(p[A] == sentinel); /* never written */
}

static void iteration_limit(void **state)
{
    (void)state;
    chicken(q);
    cov_lp_options o;
    cov_lp_default_options(&o);
    cov_lp_info info;
    /* No pivots allowed: the pure welfare maximiser (Y,Y) comes back. */
    o.max_pivots = 0;
    assert_int_equal(cov_ce_solve_double(&ws, 2, q, &o, p, &info), COV_LP_ITERATION_LIMIT);
    assert_int_equal(info.pivots, 0);
    assert_true(p[joint2(1, 1)] == 1.0 && info.objective == 12.0);
    assert_float_equal(info.max_violation, 1.0, 1e-12); /* told Y, daring gains 7 - 6 */
    /* One pivot: a distribution, not yet an equilibrium, its violation reported. */
    o.max_pivots = 1;
    assert_int_equal(cov_ce_solve_double(&ws, 2, q, &o, p, &info), COV_LP_ITERATION_LIMIT);
    assert_int_equal(info.pivots, 1);
    ce_check c = ce_evaluate(2, q, p);
    assert_true(c.min_p >= 0.0);
    assert_float_equal(c.sum, 1.0, 1e-12);
    assert_true(c.violation > 1e-6);
    assert_float_equal(info.max_violation, c.violation, 1e-12);
    assert_float_equal(info.objective, c.objective, 1e-12);
    /* Enough pivots: optimal. */
    o.max_pivots = 100;
    assert_int_equal(cov_ce_solve_double(&ws, 2, q, &o, p, &info), COV_LP_OPTIMAL);
}

/* bland_after = 0: Bland's rule from the first pivot still finds the optimum. */
static void bland_from_start(void **state)
{
    (void)state;
    cov_lp_options o;
    cov_lp_default_options(&o);
    o.bland_after = 0;
    chicken(q);
    cov_lp_info info;
    assert_int_equal(cov_ce_solve_double(&ws, 2, q, &o, p, &info), COV_LP_OPTIMAL);
    assert_int_equal(info.bland, 1);
    assert_float_equal(info.objective, 10.5, 1e-12);
    ce_tally tally = {0};
    cov_rng rng;
    cov_rng_seed(&rng, 11, 7);
    for (int n = 2; n <= 3 && n <= COV_LP_MAX_DRONES; n++) {
        for (int t = 0; t < (n == 2 ? 600 : 100); t++) {
            if (t % 2)
                ce_fill_integers(&rng, n, q, 3);
            else
                ce_fill_uniform(&rng, n, q, 0.0, 1.0);
            (void)ce_versus_glpk(&ws, n, q, &o, "bland_after=0", t, &tally);
        }
    }
    assert_int_equal(tally.failures, 0);
    assert_int_equal(tally.bland, tally.games);
    assert_true(tally.pivoting > tally.games / 4);
}

/* bland_after = 1 on tied constant-sum games (every dual row degenerate
 * but for the perturbation): degenerate pivots switch Bland's rule on
 * mid-solve, and the switched solves are still right. */
static void bland_switch_on_degeneracy(void **state)
{
    (void)state;
    cov_lp_options o;
    cov_lp_default_options(&o);
    o.bland_after = 1;
    ce_tally tally = {0};
    cov_rng rng;
    cov_rng_seed(&rng, 12, 7);
    for (int n = 2; n <= 3 && n <= COV_LP_MAX_DRONES; n++)
        for (int t = 0; t < (n == 2 ? 400 : 60); t++) {
            ce_fill_constsum(&rng, n, q, t % 3 ? 3 : 2);
            (void)ce_versus_glpk(&ws, n, q, &o, "bland_after=1", t, &tally);
        }
    print_message("%d games, %ld degenerate pivots, %d switched to Bland\n",
                  tally.games, tally.degenerate, tally.bland);
    assert_int_equal(tally.failures, 0);
    assert_true(tally.degenerate > 0);
    assert_true(tally.bland > 0 && tally.bland < tally.games);
}

static void assert_same_info(const cov_lp_info *a, const cov_lp_info *b)
{
    assert_int_equal(a->pivots, b->pivots);
    assert_int_equal(a->degenerate, b->degenerate);
    assert_int_equal(a->bland, b->bland);
    assert_memory_equal(&a->objective, &b->objective, sizeof a->objective);
    assert_memory_equal(&a->max_violation, &b->max_violation, sizeof a->max_violation);
}

/* Same input, same bytes out: again in the same workspace, in a workspace
 * full of garbage (all-ones bytes are NaNs as doubles, -1 as indices), and
 * after solves of other games of other sizes. */
static void determinism(void **state)
{
    (void)state;
    int n = COV_LP_MAX_DRONES >= 3 ? 3 : 2, nj = ce_joint_count(n);
    static double game[COV_LP_MAX_DRONES * COV_CE_MAX_JOINT], other[COV_LP_MAX_DRONES * COV_CE_MAX_JOINT];
    cov_rng rng;
    cov_rng_seed(&rng, 13, 7);
    for (int variant = 0; variant < 3; variant++) {
        cov_lp_options o;
        cov_lp_default_options(&o);
        if (variant == 2)
            o.bland_after = 0;
        cov_lp_info i1, i2;
        memset(&ws, 0, sizeof ws);
        /* A game that makes the simplex work (tied payoffs: ties in the
         * ratio test), not one the pure shortcut answers. */
        do {
            if (variant == 1)
                ce_fill_integers(&rng, n, game, 3);
            else
                ce_fill_uniform(&rng, n, game, -1.0, 1.0);
            assert_int_equal(cov_ce_solve_double(&ws, n, game, &o, p, &i1), COV_LP_OPTIMAL);
        } while (i1.pivots < 3);
        assert_int_equal(cov_ce_solve_double(&ws, n, game, &o, p2, &i2), COV_LP_OPTIMAL);
        assert_memory_equal(p, p2, (size_t)nj * sizeof p[0]);
        assert_same_info(&i1, &i2);
        memset(&ws2, 0xff, sizeof ws2);
        assert_int_equal(cov_ce_solve_double(&ws2, n, game, &o, p2, &i2), COV_LP_OPTIMAL);
        assert_memory_equal(p, p2, (size_t)nj * sizeof p[0]);
        assert_same_info(&i1, &i2);
        for (int m = COV_LP_MAX_DRONES; m >= 1; m--) {
            ce_fill_uniform(&rng, m, other, 0.0, 1.0);
            (void)cov_ce_solve_double(&ws2, m, other, &o, p2, &i2);
        }
        assert_int_equal(cov_ce_solve_double(&ws2, n, game, &o, p2, &i2), COV_LP_OPTIMAL);
        assert_memory_equal(p, p2, (size_t)nj * sizeof p[0]);
        assert_same_info(&i1, &i2);
    }
}

/* Payoffs times a power of two: the same P bit for bit, the objective and
 * violation scaled exactly (the solver normalises by a power of two). */
static void scale_invariance(void **state)
{
    (void)state;
    int n = 2, nj = 36;
    static double g[2 * 36];
    cov_rng rng;
    cov_rng_seed(&rng, 14, 7);
    for (int t = 0; t < 50; t++) {
        ce_fill_uniform(&rng, n, q, -1.0, 1.0);
        cov_lp_info base, scaled;
        assert_int_equal(cov_ce_solve_double(&ws, n, q, NULL, p, &base), COV_LP_OPTIMAL);
        static const int ex[] = {-40, -20, 20, 60};
        for (int k = 0; k < 4; k++) {
            for (int s = 0; s < n * nj; s++)
                g[s] = ldexp(q[s], ex[k]);
            assert_int_equal(cov_ce_solve_double(&ws, n, g, NULL, p2, &scaled), COV_LP_OPTIMAL);
            assert_memory_equal(p, p2, (size_t)nj * sizeof p[0]);
            assert_true(scaled.objective == ldexp(base.objective, ex[k]));
            assert_int_equal(scaled.pivots, base.pivots);
        }
    }
}

static void pure_ok_cases(void **state)
{
    (void)state;
    memset(q, 0, sizeof q);
    for (int A = 0; A < 36; A++)
        assert_true(cov_ce_pure_ok(2, q, A)); /* ties are not gains */
    chicken(q);
    assert_false(cov_ce_pure_ok(2, q, joint2(1, 1))); /* dare: 7 > 6 */
    assert_true(cov_ce_pure_ok(2, q, joint2(0, 1)));  /* the two pure NE */
    assert_true(cov_ce_pure_ok(2, q, joint2(1, 0)));
    assert_false(cov_ce_pure_ok(2, q, joint2(0, 0))); /* yield: 2 > 0 */
    assert_false(cov_ce_pure_ok(2, q, joint2(3, 1))); /* ruinous action */
    /* Exact: a tie is no gain, one ulp is. */
    q[joint2(0, 1)] = 6.0;      /* drone 0 daring at (Y,Y) now pays what yielding does */
    q[36 + joint2(1, 0)] = 6.0; /* drone 1 likewise */
    assert_true(cov_ce_pure_ok(2, q, joint2(1, 1)));
    q[36 + joint2(1, 0)] = nextafter(6.0, 7.0);
    assert_false(cov_ce_pure_ok(2, q, joint2(1, 1)));
    /* NaN at a deviation, out-of-range arguments. */
    chicken(q);
    q[joint2(0, 0)] = NAN;
    assert_false(cov_ce_pure_ok(2, q, joint2(1, 0)));
    chicken(q);
    assert_false(cov_ce_pure_ok(2, q, -1));
    assert_false(cov_ce_pure_ok(2, q, 36));
    assert_false(cov_ce_pure_ok(0, q, 0));
    assert_false(cov_ce_pure_ok(COV_LP_MAX_DRONES + 1, q, 0));
    assert_false(cov_ce_pure_ok(2, NULL, 0));
}

/* Wherever a welfare maximiser passes cov_ce_pure_ok, the LP's optimum is
 * that welfare (and GLPK agrees), and the solver returns the first such
 * maximiser with no pivots; where none passes, it has to pivot. */
static void shortcut_equals_lp(void **state)
{
    (void)state;
    cov_rng rng;
    cov_rng_seed(&rng, 15, 7);
    int applied = 0, not_applied = 0;
    for (int n = 2; n <= 3 && n <= COV_LP_MAX_DRONES; n++) {
        int nj = ce_joint_count(n);
        for (int t = 0; t < (n == 2 ? 1000 : 200); t++) {
            if (t % 2)
                ce_fill_integers(&rng, n, q, 3);
            else
                ce_fill_uniform(&rng, n, q, 0.0, 1.0);
            double cmax = -INFINITY;
            int pure = -1;
            for (int A = 0; A < nj; A++)
                cmax = fmax(cmax, ce_welfare(n, q, A));
            for (int A = 0; A < nj && pure < 0; A++)
                if (ce_welfare(n, q, A) == cmax && cov_ce_pure_ok(n, q, A))
                    pure = A;
            cov_lp_info info;
            assert_int_equal(cov_ce_solve_double(&ws, n, q, NULL, p, &info), COV_LP_OPTIMAL);
            if (pure < 0) {
                not_applied++;
                assert_true(info.pivots > 0);
                continue;
            }
            applied++;
            assert_true(info.objective == cmax); /* exact: P is the pure action */
            assert_int_equal(info.pivots, 0);
            assert_true(p[pure] == 1.0);
            double ref;
            assert_int_equal(cov_glpk_ce_solve(n, q, NULL, &ref, NULL), 0);
            assert_true(ce_objective_agrees(n, q, cmax, ref));
        }
    }
    print_message("shortcut applied in %d games, not in %d\n", applied, not_applied);
    assert_true(applied > 100 && not_applied > 100);
}

static void violation_measure(void **state)
{
    (void)state;
    chicken(q);
    double prob[36] = {0}, err;
    /* Uniform on the four real joint actions: told dare, the row drone
     * gains 1/4 (2 - 0) - 1/4 (7 - 6) = 1/4 by yielding. */
    prob[joint2(0, 0)] = prob[joint2(0, 1)] = prob[joint2(1, 0)] = prob[joint2(1, 1)] = 0.25;
    assert_float_equal(cov_ce_violation(2, q, prob, &err), 0.25, 1e-15);
    assert_true(err == 0.0);
    prob[joint2(1, 1)] = 0.5;
    prob[joint2(0, 1)] = prob[joint2(1, 0)] = 0.25;
    prob[joint2(0, 0)] = 0.0;
    assert_true(cov_ce_violation(2, q, prob, &err) == 0.0);
    prob[joint2(1, 1)] = 0.4;
    assert_true(cov_ce_violation(2, q, prob, NULL) == 0.0);
    (void)cov_ce_violation(2, q, prob, &err);
    assert_float_equal(err, 0.1, 1e-15);
    assert_true(cov_ce_violation(0, q, prob, &err) == HUGE_VAL && err == HUGE_VAL);
    assert_true(cov_ce_violation(2, q, NULL, NULL) == HUGE_VAL);
}

/* With zero tolerances OPTIMAL is claimed only when the check passes
 * exactly, and the solver neither breaks down (no UNBOUNDED from chasing
 * rounding noise) nor lies: the rest is INACCURATE, still a distribution. */
static void zero_tolerance_reports_inaccurate(void **state)
{
    (void)state;
    cov_lp_options o;
    cov_lp_default_options(&o);
    o.abs_tol = o.rel_tol = 0.0;
    cov_rng rng;
    cov_rng_seed(&rng, 16, 7);
    int optimal = 0, inaccurate = 0;
    for (int t = 0; t < 300; t++) {
        ce_fill_uniform(&rng, 2, q, 0.0, 1.0);
        cov_lp_info info;
        cov_lp_status st = cov_ce_solve_double(&ws, 2, q, &o, p, &info);
        if (st != COV_LP_OPTIMAL && st != COV_LP_INACCURATE)
            fail_msg("game %d: status %s", t, cov_lp_status_str(st));
        ce_check c = ce_evaluate(2, q, p);
        assert_true(c.min_p >= 0.0);
        assert_float_equal(c.sum, 1.0, 1e-12);
        /* INACCURATE also covers a sum off 1 or a negative entry before
         * the clamping and normalisation, which this test cannot see. */
        if (st == COV_LP_OPTIMAL) {
            optimal++;
            assert_true(info.max_violation == 0.0);
            assert_true(c.violation <= 1e-15);
        } else {
            inaccurate++;
        }
    }
    print_message("%d optimal, %d inaccurate\n", optimal, inaccurate);
    assert_true(optimal > 0 && inaccurate > 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(status_strings),
        cmocka_unit_test(default_options),
        cmocka_unit_test(single_drone),
        cmocka_unit_test(chicken_known_value),
        cmocka_unit_test(dominant_strategy_games),
        cmocka_unit_test(coordination_games),
        cmocka_unit_test(three_drone_chicken),
        cmocka_unit_test(all_zero_games),
        cmocka_unit_test(bad_input),
        cmocka_unit_test(iteration_limit),
        cmocka_unit_test(bland_from_start),
        cmocka_unit_test(bland_switch_on_degeneracy),
        cmocka_unit_test(determinism),
        cmocka_unit_test(scale_invariance),
        cmocka_unit_test(pure_ok_cases),
        cmocka_unit_test(shortcut_equals_lp),
        cmocka_unit_test(violation_measure),
        cmocka_unit_test(zero_tolerance_reports_inaccurate),
    };
    return cmocka_run_group_tests_name("ce_solver", tests, NULL, NULL);
}

/* The project's uCE LP against GLPK on random stage games: more than 10,000
 * games over 2 and 3 drones (and a few at 4 when compiled in), of the kinds
 * the agent meets and the kinds that stress a simplex: uniform general-sum,
 * signed, heavily tied small integers (early Q tables: mostly answered by the
 * pure shortcut), tied constant-sum games (every dual row degenerate: the
 * hardest case for the pivoting), tied binary games with no joint action
 * best for all, identical interest, zero-sum, single-precision Q values, and
 * tiny (1e-6) and huge (1e6) magnitudes. Every game: status OPTIMAL (never INFEASIBLE or
 * UNBOUNDED), the objective equals GLPK's, and the returned P is checked
 * against the definition by ce_check.c. Tolerances: see ce_check.h. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

#include <cmocka.h>

#include "ce_check.h"

typedef enum gen {
    GEN_UNIFORM,    /* [0, 1) */
    GEN_SIGNED,     /* [-1, 1) */
    GEN_TIED3,      /* {0, 1, 2}: ties everywhere */
    GEN_CONSTSUM3,  /* {0, 1, 2} for all but the last drone, which gets the rest
                       of 2 (n - 1): constant welfare, all ties, degenerate */
    GEN_BINARY,     /* {0, 1}, but where all drones got 1 a random one gets 0 */
    GEN_IDENTICAL,  /* every Q_i the same uniform table */
    GEN_IDENTICAL_TIED,
    GEN_ZERO_SUM,   /* Q_{n-1} = -(Q_0 + ... + Q_{n-2}): welfare 0 */
    GEN_FLOAT,      /* [-10, 10) rounded to cov_real (float), as the agent's Q */
    GEN_TINY,       /* [0, 1e-6) */
    GEN_HUGE        /* [-1e6, 1e6) */
} gen;

typedef struct kind {
    const char *name;
    gen g;
    int n, count;
    ce_tally tally;
} kind;

static long total_games;

enum { STALL_GUARD = 1000 }; /* pivots: half the default cap */

static void generate(gen g, cov_rng *rng, int n, double *q)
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

static void run_kind(void **state)
{
    kind *k = *state;
    static cov_ce_ws ws;
    static double q[COV_MAX_DRONES * COV_CE_MAX_JOINT];
    cov_lp_options opt;
    cov_lp_default_options(&opt);
    cov_rng rng;
    /* A stream per kind: adding a kind does not change the others' games. */
    cov_rng_seed(&rng, 0x5eed0000u + (uint64_t)k->g * 16u + (uint64_t)k->n, 7);
    for (int t = 0; t < k->count; t++) {
        generate(k->g, &rng, k->n, q);
        (void)ce_versus_glpk(&ws, k->n, q, &opt, k->name, t, &k->tally);
    }
    total_games += k->tally.games;
    print_message("%-18s %5d games, %5d pivoting, max %3d pivots, %5ld degenerate, "
                  "%d Bland, %d arbitrated\n", k->name, k->tally.games, k->tally.pivoting,
                  k->tally.max_pivots, k->tally.degenerate, k->tally.bland,
                  k->tally.arbitrated);
    assert_int_equal(k->tally.games, k->count);
    assert_int_equal(k->tally.bug_status, 0);
    assert_int_equal(k->tally.failures, 0);
    if (k->g == GEN_IDENTICAL || k->g == GEN_IDENTICAL_TIED) {
        /* The welfare maximiser of a common-interest game is a pure
         * equilibrium: the solver must take the shortcut every time. */
        assert_int_equal(k->tally.pivoting, 0);
    }
    if (k->g == GEN_UNIFORM || k->g == GEN_CONSTSUM3) {
        /* Guards against a generator that stops making the LP work. */
        assert_true(k->tally.pivoting > k->count / 4);
    }
    if (k->g == GEN_CONSTSUM3 || k->g == GEN_ZERO_SUM) {
        /* Constant welfare: every dual row starts degenerate. Without the
         * solver's perturbation these stall into the 2000-pivot cap (3
         * drones); with it they need a few hundred at most. */
        assert_true(k->tally.max_pivots < STALL_GUARD);
    }
}

static kind kinds[] = {
    {"uniform/2", GEN_UNIFORM, 2, 3000, {0}},
    {"signed/2", GEN_SIGNED, 2, 1000, {0}},
    {"tied012/2", GEN_TIED3, 2, 1000, {0}},
    {"constsum012/2", GEN_CONSTSUM3, 2, 1000, {0}},
    {"binary/2", GEN_BINARY, 2, 1000, {0}},
    {"identical/2", GEN_IDENTICAL, 2, 500, {0}},
    {"identical-tied/2", GEN_IDENTICAL_TIED, 2, 300, {0}},
    {"zero-sum/2", GEN_ZERO_SUM, 2, 300, {0}},
    {"float/2", GEN_FLOAT, 2, 500, {0}},
    {"tiny/2", GEN_TINY, 2, 300, {0}},
    {"huge/2", GEN_HUGE, 2, 300, {0}},
#if COV_MAX_DRONES >= 3
    {"uniform/3", GEN_UNIFORM, 3, 600, {0}},
    {"signed/3", GEN_SIGNED, 3, 250, {0}},
    {"tied012/3", GEN_TIED3, 3, 200, {0}},
    {"constsum012/3", GEN_CONSTSUM3, 3, 300, {0}},
    {"binary/3", GEN_BINARY, 3, 200, {0}},
    {"identical/3", GEN_IDENTICAL, 3, 100, {0}},
    {"zero-sum/3", GEN_ZERO_SUM, 3, 60, {0}},
    {"float/3", GEN_FLOAT, 3, 100, {0}},
    {"tiny/3", GEN_TINY, 3, 60, {0}},
    {"huge/3", GEN_HUGE, 3, 60, {0}},
#endif
#if COV_MAX_DRONES >= 4
    {"uniform/4", GEN_UNIFORM, 4, 3, {0}},
    {"constsum012/4", GEN_CONSTSUM3, 4, 2, {0}},
#endif
};
enum { NKINDS = sizeof kinds / sizeof kinds[0] };

/* Runs last: the issue asks for at least 10,000 games across 2 and 3 drones. */
static void games_total(void **state)
{
    (void)state;
    long n23 = 0;
    for (int k = 0; k < NKINDS; k++)
        if (kinds[k].n <= 3)
            n23 += kinds[k].tally.games;
    print_message("%ld games in all, %ld with 2 or 3 drones\n", total_games, n23);
    assert_true(n23 >= 10000);
}

int main(void)
{
    struct CMUnitTest tests[NKINDS + 1];
    for (int k = 0; k < NKINDS; k++) {
        struct CMUnitTest t = cmocka_unit_test_prestate(run_kind, &kinds[k]);
        t.name = kinds[k].name;
        tests[k] = t;
    }
    struct CMUnitTest last = cmocka_unit_test(games_total);
    tests[NKINDS] = last;
    return _cmocka_run_group_tests("ce_random_vs_glpk", tests, NKINDS + 1, NULL, NULL);
}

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

typedef struct kind {
    const char *name;
    ce_gen g;
    int n, count;
    ce_tally tally;
} kind;

static long total_games;

enum { STALL_GUARD = 1000 }; /* pivots: half the default cap */

static void run_kind(void **state)
{
    kind *k = *state;
    static cov_ce_ws ws;
    static double q[COV_LP_MAX_DRONES * COV_CE_MAX_JOINT];
    cov_lp_options opt;
    cov_lp_default_options(&opt);
    cov_rng rng;
    /* A stream per kind: adding a kind does not change the others' games. */
    cov_rng_seed(&rng, 0x5eed0000u + (uint64_t)k->g * 16u + (uint64_t)k->n, 7);
    for (int t = 0; t < k->count; t++) {
        ce_generate(k->g, &rng, k->n, q);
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
#if COV_LP_MAX_DRONES >= 3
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
#if COV_LP_MAX_DRONES >= 4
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

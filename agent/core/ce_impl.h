/* Internal to the agent core: what the double LP (ce.c) and the
 * single-precision LP (simplex.c, compiled once for each) share. */
#ifndef COV_CE_IMPL_H
#define COV_CE_IMPL_H

#include "cov/ce.h"

enum {
    CE_NA = COV_NUM_ACTIONS,
    CE_PAIRS = CE_NA * (CE_NA - 1) /* incentive rows per drone: ordered pairs a != a' */
};

static inline int ce_joint_count(int n)
{
    int j = 1;
    for (int i = 0; i < n; i++)
        j *= CE_NA;
    return j;
}

/* Incentive row of "drone i told a, deviating to b" (b != a). */
static inline int ce_pair_index(int i, int a, int b)
{
    return i * CE_PAIRS + a * (CE_NA - 1) + (b < a ? b : b - 1);
}

static inline int ce_options_ok(const cov_lp_options *o)
{
    return o->abs_tol >= 0.0 && o->abs_tol < 1.0 && o->rel_tol >= 0.0 &&
           o->rel_tol < 1.0 && o->max_pivots >= 0 && o->bland_after >= 0 &&
           o->single_abs_tol >= 0.0 && o->single_abs_tol < 1.0 &&
           o->single_rel_tol >= 0.0 && o->single_rel_tol < 1.0;
}

#endif

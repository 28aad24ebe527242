/* Private to the agent core: exact maximisation of a sum of factors over a
 * coordination graph, by variable elimination (graph.c).
 *
 * The problem: variables 0 .. nv-1, variable i taking values 0 .. dom[i]-1;
 * factors, each a table over one or two variables (or none: a constant);
 * the objective is the sum of every factor, in exact integer arithmetic
 * (int64: the improved method's Q in fixed point), so that the maximum and
 * the set of its maximisers do not depend on the order of the additions.
 * A value at or below GRAPH_NEG is "not allowed" (a restricted domain).
 *
 * Two modes:
 *   GRAPH_COUNT  the maximum and how many assignments reach it (saturating
 *                at GRAPH_COUNT_MAX), and, when one does, that assignment;
 *   GRAPH_KEY    the maximum of the pair (value, key) in lexicographic
 *                order, key the sum of per-variable key tables (distinct
 *                over assignments: the tie-break), and its assignment.
 * Both are exact: variable elimination computes, for each variable it
 * eliminates, the best completion of each assignment of its neighbours;
 * backtracking in the reverse order recovers the maximiser. Its cost is
 * the sum over eliminations of the product of the domains of a variable
 * and its neighbours (the order: the smallest product next), bounded by
 * the workspace: GRAPH_E_SPACE if a step would not fit (the caller then
 * enumerates). */
#ifndef COV_GRAPH_H
#define COV_GRAPH_H

#include <stddef.h>
#include <stdint.h>

#include "cov/agent.h"

#define GRAPH_NEG (INT64_MIN / 8)
#define GRAPH_COUNT_MAX ((int64_t)1 << 62)
#define GRAPH_VARS_MAX COV_MAX_DRONES
/* factors: a unary per variable, a binary per pair, those elimination makes */
#define GRAPH_FACTORS_MAX (3 * COV_MAX_DRONES + COV_MAX_PAIRS + 4)

enum { GRAPH_COUNT = 0, GRAPH_KEY = 1 };
enum { GRAPH_OK = 0, GRAPH_E_SPACE = -1, GRAPH_E_INPUT = -2 };

typedef struct graph_factor {
    int nv;                       /* scope size (0: a constant) */
    int var[GRAPH_VARS_MAX];      /* its variables, ascending */
    int64_t stride[GRAPH_VARS_MAX];
    int64_t size;                 /* entries: the product of the domains */
    int64_t *val;                 /* the factor's values */
    int64_t *aux;                 /* COUNT: the number of maximisers; KEY: the key */
    int given;                    /* a factor of the problem (its aux: keys; counts 1) */
    int alive;
} graph_factor;

/* The workspace: the factors, their tables in a pool of 2 x pool_len
 * int64, and the elimination's record. */
typedef struct graph_ws {
    int nv;
    int dom[GRAPH_VARS_MAX];
    int nf;
    graph_factor f[GRAPH_FACTORS_MAX];
    int64_t *pool;                /* pool_len values then pool_len aux */
    int64_t pool_len, pool_used;
    int order[GRAPH_VARS_MAX];    /* the elimination order */
    int eaten[GRAPH_VARS_MAX][GRAPH_FACTORS_MAX]; /* factors combined per elimination */
    int neaten[GRAPH_VARS_MAX];
} graph_ws;

/* Sets up a problem of nv variables with these domains (the pool: pool_len
 * int64 values and as many aux, in the caller's memory). */
void graph_begin(graph_ws *g, int nv, const int dom[], int64_t *pool, int64_t pool_len);
/* Adds a factor over vars (0, 1 or 2 of them; a, b with a != b): its
 * values val[x_a dom_b + x_b] (x_a fastest last) and, for GRAPH_KEY, its
 * keys (NULL: 0). The tables are copied. GRAPH_E_SPACE if they do not fit. */
int graph_add(graph_ws *g, int nvars, const int vars[], const int64_t *val, const int64_t *key);
/* Maximises; *best: the maximum (GRAPH_NEG if nothing is allowed), *aux:
 * COUNT the number of maximisers, KEY the key of the maximiser; x[]: the
 * maximiser (COUNT: a maximiser, the one found first). GRAPH_OK, or
 * GRAPH_E_SPACE (the caller enumerates instead). */
int graph_solve(graph_ws *g, int mode, int64_t *best, int64_t *aux, int x[]);

/* Fixed-point values: real v as the int64 round(v 2^32) (the improved
 * method's Q; exact sums in any order). */
#define GRAPH_ONE 4294967296.0
static inline int64_t graph_fix(double v)
{
    const double t = v * GRAPH_ONE; /* exact: a power of two */
    const double lim = 2.0e18;
    if (!(t < lim))
        return t > 0 ? (int64_t)lim : GRAPH_NEG; /* +inf saturates; NaN is not allowed */
    if (!(t > -lim))
        return GRAPH_NEG;
    int64_t i = (int64_t)t; /* toward zero */
    const double r = t - (double)i;
    if (r >= 0.5)
        i++;
    else if (r <= -0.5)
        i--;
    return i;
}
static inline double graph_unfix(int64_t v)
{
    return (double)v / GRAPH_ONE;
}

#endif

/* Exact maximisation over a coordination graph by variable elimination
 * (graph.h). No malloc: the tables live in the caller's pool. */
#include "graph.h"

#include <string.h>

static inline int64_t add_val(int64_t a, int64_t b)
{
    if (a <= GRAPH_NEG || b <= GRAPH_NEG)
        return GRAPH_NEG;
    return a + b;
}

static inline int64_t mul_count(int64_t a, int64_t b)
{
    if (a == 1 || b == 1) /* the common case: one maximiser (no division) */
        return a == 1 ? b : a;
    if (a == 0 || b == 0)
        return 0;
    if (a > GRAPH_COUNT_MAX / b)
        return GRAPH_COUNT_MAX;
    const int64_t c = a * b;
    return c > GRAPH_COUNT_MAX ? GRAPH_COUNT_MAX : c;
}

/* (v, a) combined into (*bv, *ba): a better value replaces, an equal one
 * adds its count (COUNT) or competes by its key (KEY) */
static inline void better(int mode, int64_t v, int64_t a, int64_t *bv, int64_t *ba)
{
    if (v <= GRAPH_NEG)
        return;
    if (v > *bv) {
        *bv = v;
        *ba = a;
    } else if (v == *bv) {
        if (mode == GRAPH_COUNT) {
            const int64_t c = *ba + a;
            *ba = c > GRAPH_COUNT_MAX ? GRAPH_COUNT_MAX : c;
        } else if (a > *ba) {
            *ba = a;
        }
    }
}

void graph_begin(graph_ws *g, int nv, const int dom[], int64_t *pool, int64_t pool_len)
{
    g->nv = nv;
    for (int i = 0; i < nv; i++)
        g->dom[i] = dom[i];
    g->nf = 0;
    g->pool = pool;
    g->pool_len = pool_len;
    g->pool_used = 0;
}

/* A new factor over the sorted scope var[0 .. nv-1]: its tables from the pool. */
static graph_factor *new_factor(graph_ws *g, int nv, const int var[])
{
    if (g->nf >= GRAPH_FACTORS_MAX)
        return NULL;
    graph_factor *f = &g->f[g->nf];
    int64_t size = 1;
    f->nv = nv;
    for (int k = nv - 1; k >= 0; k--) {
        f->var[k] = var[k];
        f->stride[k] = size;
        if (size > g->pool_len / g->dom[var[k]])
            return NULL;
        size *= g->dom[var[k]];
    }
    if (size > g->pool_len - g->pool_used)
        return NULL;
    f->size = size;
    f->val = g->pool + g->pool_used;
    f->aux = g->pool + g->pool_len + g->pool_used;
    g->pool_used += size;
    f->alive = 1;
    f->given = 0;
    g->nf++;
    return f;
}

int graph_add(graph_ws *g, int nvars, const int vars[], const int64_t *val, const int64_t *key)
{
    int v[2] = {0, 0};
    if (nvars < 0 || nvars > 2 || (nvars == 2 && vars[0] == vars[1]))
        return GRAPH_E_INPUT;
    for (int k = 0; k < nvars; k++) {
        if (vars[k] < 0 || vars[k] >= g->nv)
            return GRAPH_E_INPUT;
        v[k] = vars[k];
    }
    /* the scope ascending; the table as given is in the order of vars */
    const int swap = nvars == 2 && v[0] > v[1];
    const int sv[2] = {swap ? v[1] : v[0], swap ? v[0] : v[1]};
    graph_factor *f = new_factor(g, nvars, sv);
    if (!f)
        return GRAPH_E_SPACE;
    f->given = 1;
    if (!swap) {
        memcpy(f->val, val, (size_t)f->size * sizeof *val);
        if (key)
            memcpy(f->aux, key, (size_t)f->size * sizeof *key);
        else
            memset(f->aux, 0, (size_t)f->size * sizeof *f->aux);
        return GRAPH_OK;
    }
    const int da = g->dom[v[0]], db = g->dom[v[1]];
    for (int a = 0; a < da; a++) {
        for (int b = 0; b < db; b++) {
            f->val[(int64_t)b * da + a] = val[(int64_t)a * db + b];
            f->aux[(int64_t)b * da + a] = key ? key[(int64_t)a * db + b] : 0;
        }
    }
    return GRAPH_OK;
}

static inline int64_t index_of(const graph_factor *f, const int x[])
{
    int64_t i = 0;
    for (int k = 0; k < f->nv; k++)
        i += (int64_t)x[f->var[k]] * f->stride[k];
    return i;
}

/* The value and aux of the factors fs[] at the full assignment x. */
static inline void sum_at(const graph_ws *g, int mode, const int fs[], int nfs, const int x[],
                          int64_t *v, int64_t *a)
{
    int64_t sv = 0, sa = mode == GRAPH_COUNT ? 1 : 0;
    for (int k = 0; k < nfs; k++) {
        const graph_factor *f = &g->f[fs[k]];
        const int64_t i = index_of(f, x);
        sv = add_val(sv, f->val[i]);
        if (mode == GRAPH_KEY)
            sa += f->aux[i];
        else if (!f->given) /* a given factor's entry is one assignment */
            sa = mul_count(sa, f->aux[i]);
    }
    *v = sv;
    *a = sa;
}

/* The variables' adjacency as bit masks (bit u of nb[v]: u and v share a
 * live factor). */
typedef uint64_t graph_mask;
_Static_assert(GRAPH_VARS_MAX <= 64, "graph_mask holds one bit per variable");

/* The cost of eliminating v: the product of its and its neighbours' domains
 * (saturating past 2^40 as the tables cannot be that large anyway). */
static int64_t elim_cost(const graph_ws *g, int v, graph_mask nb)
{
    int64_t size = 1;
    for (int i = 0; i < g->nv; i++)
        if (nb >> i & 1u)
            size = size > ((int64_t)1 << 40) ? size : size * g->dom[i];
    return size * g->dom[v];
}

int graph_solve(graph_ws *g, int mode, int64_t *best, int64_t *aux, int x[])
{
    int done[GRAPH_VARS_MAX] = {0};
    graph_mask nb[GRAPH_VARS_MAX] = {0};
    for (int i = 0; i < g->nv; i++)
        x[i] = 0;
    for (int k = 0; k < g->nf; k++) {
        const graph_factor *f = &g->f[k];
        if (!f->alive)
            continue;
        graph_mask m = 0;
        for (int j = 0; j < f->nv; j++)
            m |= (graph_mask)1 << f->var[j];
        for (int j = 0; j < f->nv; j++)
            nb[f->var[j]] |= m & ~((graph_mask)1 << f->var[j]);
    }
    /* eliminate the variable whose step costs least (dom of it and its
     * neighbours; the lowest index among equals) */
    for (int step = 0; step < g->nv; step++) {
        int v = -1, scope[GRAPH_VARS_MAX], ns = 0;
        int64_t cost = 0;
        for (int i = 0; i < g->nv; i++) {
            if (done[i])
                continue;
            const int64_t c = elim_cost(g, i, nb[i]);
            if (v < 0 || c < cost) {
                v = i;
                cost = c;
            }
        }
        /* the scope its elimination leaves (ascending); its neighbours
         * become one another's */
        const graph_mask nv_mask = nb[v];
        for (int i = 0; i < g->nv; i++) {
            if (nv_mask >> i & 1u) {
                scope[ns++] = i;
                nb[i] = (nb[i] | nv_mask) & ~((graph_mask)1 << i) & ~((graph_mask)1 << v);
            }
        }
        nb[v] = 0;
        int fs[GRAPH_FACTORS_MAX], nfs = 0;
        for (int k = 0; k < g->nf; k++) {
            const graph_factor *f = &g->f[k];
            if (!f->alive)
                continue;
            for (int j = 0; j < f->nv; j++) {
                if (f->var[j] == v) {
                    fs[nfs++] = k;
                    break;
                }
            }
        }
        graph_factor *m = new_factor(g, ns, scope);
        if (!m)
            return GRAPH_E_SPACE;
        const int mi = (int)(m - g->f);
        /* every assignment of the scope (an odometer, the last variable
         * fastest as the strides say) */
        int asg[GRAPH_VARS_MAX];
        for (int i = 0; i < g->nv; i++)
            asg[i] = 0;
        for (int64_t e = 0; e < m->size; e++) {
            int64_t bv = GRAPH_NEG, ba = 0;
            for (int xv = 0; xv < g->dom[v]; xv++) {
                asg[v] = xv;
                int64_t sv, sa;
                sum_at(g, mode, fs, nfs, asg, &sv, &sa);
                better(mode, sv, sa, &bv, &ba);
            }
            m->val[e] = bv;
            m->aux[e] = bv <= GRAPH_NEG ? 0 : ba;
            for (int k = ns - 1; k >= 0; k--) {
                if (++asg[scope[k]] < g->dom[scope[k]])
                    break;
                asg[scope[k]] = 0;
            }
        }
        for (int k = 0; k < nfs; k++)
            g->f[fs[k]].alive = 0;
        g->order[step] = v;
        g->neaten[step] = nfs;
        for (int k = 0; k < nfs; k++)
            g->eaten[step][k] = fs[k];
        done[v] = 1;
        (void)mi;
    }
    /* what is left are constants: their sum */
    int64_t tv = 0, ta = mode == GRAPH_COUNT ? 1 : 0;
    for (int k = 0; k < g->nf; k++) {
        const graph_factor *f = &g->f[k];
        if (!f->alive)
            continue;
        tv = add_val(tv, f->val[0]);
        if (mode == GRAPH_KEY)
            ta += f->aux[0];
        else if (!f->given)
            ta = mul_count(ta, f->aux[0]);
    }
    *best = tv;
    *aux = tv <= GRAPH_NEG ? 0 : ta;
    if (tv <= GRAPH_NEG)
        return GRAPH_OK;
    /* backtrack: each variable, latest eliminated first, takes its best
     * value given the ones assigned after it (its neighbours then) */
    for (int step = g->nv - 1; step >= 0; step--) {
        const int v = g->order[step];
        int64_t bv = GRAPH_NEG, ba = 0;
        int bx = 0;
        for (int xv = 0; xv < g->dom[v]; xv++) {
            x[v] = xv;
            int64_t sv, sa;
            sum_at(g, mode, g->eaten[step], g->neaten[step], x, &sv, &sa);
            if (sv <= GRAPH_NEG)
                continue;
            /* KEY: the unique maximiser of (value, key); COUNT: the first
             * value that reaches the maximum */
            if (sv > bv || (mode == GRAPH_KEY && sv == bv && sa > ba)) {
                bv = sv;
                ba = sa;
                bx = xv;
            }
        }
        x[v] = bx;
    }
    return GRAPH_OK;
}

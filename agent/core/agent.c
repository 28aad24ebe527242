/* The agent's API (cov/agent.h): parameters, the workspace, the learning
 * state, epsilon, and each call dispatched to the paper's method (paper.c)
 * or the improved one (improved.c); the map is map.c's. */
#include "agent_impl.h"
#include "cov/moves.h"
#include "graph.h"
#include "pow2.h"

#include <float.h>
#include <stddef.h>
#include <string.h>

_Static_assert(sizeof(struct cov_agent_ws) <= COV_AGENT_WS_FIXED,
               "COV_AGENT_WS_FIXED (cov/agent.h) bounds the workspace's fixed part");
_Static_assert(sizeof(graph_ws) <= COV_GRAPH_WS_BYTES,
               "COV_GRAPH_WS_BYTES (cov/agent.h) bounds the graph solver's workspace");
_Static_assert(COV_GRAPH_FACTORS == GRAPH_FACTORS_MAX, "the graph's factors, counted alike");

double cov_exp(double x)
{
    /* e^x = 2^k e^r with |r| <= ln2 / 2; Horner on the Taylor series to
     * degree 13 (truncation error < 1e-17 relative). Only +, * and an exact
     * power-of-two scaling, so
     * the result is the same on every IEEE-754 machine built without FMA
     * contraction (the project builds with -ffp-contract=off). */
    static const double ln2_hi = 6.93147180369123816490e-01;
    static const double ln2_lo = 1.90821492927058770002e-10;
    static const double inv_ln2 = 1.44269504088896338700e+00;
    if (x != x)
        return x;
    if (x < -745.0)
        return 0.0;
    if (x > 709.0)
        x = 709.0; /* saturate below overflow: the callers only need x <= 0 */
    double t = x * inv_ln2;
    int k = (int)(t < 0.0 ? t - 0.5 : t + 0.5);
    double r = (x - (double)k * ln2_hi) - (double)k * ln2_lo;
    double p = 1.0 / 6227020800.0;     /* 1/13! */
    p = p * r + 1.0 / 479001600.0;     /* 1/12! */
    p = p * r + 1.0 / 39916800.0;
    p = p * r + 1.0 / 3628800.0;
    p = p * r + 1.0 / 362880.0;
    p = p * r + 1.0 / 40320.0;
    p = p * r + 1.0 / 5040.0;
    p = p * r + 1.0 / 720.0;
    p = p * r + 1.0 / 120.0;
    p = p * r + 1.0 / 24.0;
    p = p * r + 1.0 / 6.0;
    p = p * r + 0.5;
    p = p * r + 1.0;
    p = p * r + 1.0;
    return cov_scale2(p, k);
}

void cov_agent_params_paper(cov_agent_params *p, int id, int n, int nx, int ny, int nz,
                            uint64_t shared_seed)
{
    p->id = id;
    p->n = n;
    p->nx = nx;
    p->ny = ny;
    p->nz = nz;
    p->gamma = 0.9;
    p->alpha = 0.1;
    p->eps_max = 0.95;
    p->eps_min = 0.05;
    p->eps_decay = 10000.0;
    p->method = COV_METHOD_PAPER;
    p->eps_decay_episodes = 20.0;
    p->q_init = 0.0;
    p->lambda = 0.0;
    p->share = 0;
    p->avoid_stay = 0;
    p->view = 0;
    p->step_cost = 0.0;
    p->cells = 1;
    p->tiles = 0;
    p->relative = 0;
    p->identical = 0;
    p->success_reward = 0.1; /* Eq. 1's r */
    p->field_random = 0;
    p->unseen = 0;
    p->camera_inferred = 0;
    p->recent = 0;
    p->shared_seed = shared_seed;
    cov_lp_default_options(&p->lp);
}

static int params_ok(const cov_agent_params *p)
{
    if (p->n < 1 || p->n > COV_MAX_DRONES || p->id < 0 || p->id >= p->n)
        return 0;
    if (p->nx < 1 || p->nx > COV_MAX_X || p->ny < 1 || p->ny > COV_MAX_Y || p->nz < 2 ||
        p->nz > COV_MAX_Z)
        return 0;
    if (!(p->gamma >= 0.0 && p->gamma <= 1.0) || !(p->alpha > 0.0 && p->alpha <= 1.0) ||
        !(p->eps_min >= 0.0 && p->eps_min <= p->eps_max && p->eps_max <= 1.0) ||
        !(p->eps_decay > 0.0) || p->lp.max_pivots < 1)
        return 0;
    if (p->method != COV_METHOD_PAPER && p->method != COV_METHOD_IMPROVED)
        return 0;
    if (p->field_random != 0 && p->field_random != 1)
        return 0;
    /* 6^n joint actions: the paper's theta, the LP */
    if ((p->method == COV_METHOD_PAPER || !p->identical) && p->n > COV_LP_MAX_DRONES)
        return 0;
    if (p->method == COV_METHOD_IMPROVED &&
        (!(p->eps_decay_episodes >= 0.0) || !(p->q_init >= -1e6 && p->q_init <= 1e6) ||
         !(p->lambda >= 0.0 && p->lambda < 1.0) ||
         !(p->step_cost >= 0.0 && p->step_cost <= 1e3) || (p->share != 0 && p->share != 1) ||
         (p->avoid_stay != 0 && p->avoid_stay != 1) || (p->view != 0 && p->view != 1) ||
         (p->cells != 0 && p->cells != 1) || p->tiles < 0 || p->tiles >= COV_IMP_LEVELS || (p->relative != 0 && p->relative != 1) ||
         (p->relative && !p->view) || (p->identical != 0 && p->identical != 1) ||
         (p->unseen != 0 && p->unseen != 1) || (p->unseen && !p->view) ||
         (p->camera_inferred != 0 && p->camera_inferred != 1) ||
         (p->camera_inferred && !p->view) || p->recent < 0 || p->recent > COV_RECENT_MAX ||
         !(p->success_reward >= -1e6 && p->success_reward <= 1e6)))
        return 0;
    return 1;
}

/* The layout of p's theta and tables into w (its fixed part), and the
 * length of the trace. */
static void layout(struct cov_agent_ws *w, const cov_agent_params *p, cov_joint nj)
{
    memset(w, 0, sizeof *w);
    w->nf = (p->nx + p->ny + p->nz) * p->n;
    imp_layout(w, p);
    if (p->method == COV_METHOD_IMPROVED) {
        /* then the map, the camera's estimates, the team's recent path */
        w->vbase = w->mbase + (p->view ? p->nx * p->ny + (p->camera_inferred ? p->nz : 0) : 0);
        w->theta_len = w->vbase + (w->rec ? (w->rec + 2) * p->n : 0);
    } else {
        w->theta_len = w->nf * (int)nj;
    }
    /* the trace: as long as (gamma lambda)^k >= 1e-3, at most COV_TRACE_MAX */
    w->tlen = 1;
    if (p->method == COV_METHOD_IMPROVED && p->lambda > 0.0) {
        double g = 1.0, gl = p->gamma * p->lambda;
        while (w->tlen < COV_TRACE_MAX && (g *= gl) >= 1e-3)
            w->tlen++;
    }
    w->tabw = p->n * COV_IMP_SLOTS + w->npair * COV_IMP_SLOTS * COV_IMP_SLOTS + 1;
    w->pool_len = COV_GRAPH_POOL;
    w->fscratch = COV_GRAPH_POOL;
}

/* Where the workspace's parts are, from its start. */
typedef struct ws_plan {
    size_t lc, theta, vcell, hist, payoff, prob, cand, tab, gw, pool, fbuf, sbuf, sortbuf, held, ce,
        total;
} ws_plan;

static size_t place(size_t *at, size_t bytes)
{
    const size_t where = (*at + 7u) & ~(size_t)7u;
    *at = where + bytes;
    return where;
}

static void plan(const struct cov_agent_ws *w, const cov_agent_params *p, cov_joint nj,
                 ws_plan *P)
{
    const int imp = p->method == COV_METHOD_IMPROVED, n = p->n;
    const int copies = imp && p->identical ? 1 : n;
    /* the stage game over the joint actions: the paper's, and the LP's */
    const int stage = !imp || !p->identical;
    size_t at = 0;
    (void)place(&at, sizeof(struct cov_agent_ws));
    P->lc = place(&at, imp ? 2 * sizeof(imp_local) : 0);
    P->theta = place(&at, (size_t)copies * (size_t)w->theta_len * sizeof(cov_real));
    {
        /* view: every position's mapped field and cells never seen, the
         * prefix sums, the nearest cells' search and offsets */
        const size_t g = (size_t)p->nx * (size_t)p->ny, g1 = (size_t)(p->nx + 1) * (p->ny + 1);
        P->vcell = place(&at, imp && p->view ? (2 * (size_t)w->ncell + 2 * g1 + g) * sizeof(int32_t) +
                                                   g * sizeof(int16_t) + 4 * g +
                                                   (p->unseen ? 4 + g1 * sizeof(int32_t) : 0)
                                             : 0);
    }
    P->hist = place(&at, imp && p->lambda > 0.0 ? (size_t)w->tlen * sizeof(imp_act) : 0);
    P->payoff = place(&at, stage ? (size_t)n * (size_t)nj * sizeof(double) : 0);
    P->prob = place(&at, stage ? (size_t)nj * sizeof(double) : 0);
    P->cand = place(&at, stage ? (size_t)nj * sizeof(int) : 0);
    P->tab = place(&at, imp ? (size_t)(copies + 2) * (size_t)w->tabw * sizeof(int64_t) : 0);
    P->gw = place(&at, imp ? sizeof(graph_ws) : 0);
    P->pool = place(&at, imp ? 2 * (size_t)w->pool_len * sizeof(int64_t) : 0);
    P->fbuf = place(&at, imp ? 2 * (size_t)w->fscratch * sizeof(int64_t) : 0);
    P->sbuf = place(&at, imp ? (size_t)w->fscratch : 0);
    P->sortbuf = place(&at, imp && p->share ? (size_t)COV_IMP_ACT * sizeof(int32_t) : 0);
    P->held = place(&at, imp && p->view && (p->field_random || p->unseen)
                             ? sizeof(imp_act) + (size_t)COV_MAX_DRONES * sizeof(double)
                             : 0);
    P->ce = place(&at, stage && n > 1 ? sizeof(cov_ce_ws) : 0);
    P->total = at;
}

int cov_agent_mem_parts(const cov_agent_params *p, cov_agent_mem *m)
{
    memset(m, 0, sizeof *m);
    if (!p || !params_ok(p))
        return -1;
    const cov_joint nj = cov_joint_count(p->n);
    struct cov_agent_ws w;
    layout(&w, p, nj);
    if (w.theta_len > COV_THETA_MAX)
        return -1;
    ws_plan P;
    plan(&w, p, nj, &P);
    m->total = P.total;
    m->fixed = P.lc;
    m->geometry = P.theta - P.lc;
    m->theta = P.vcell - P.theta;
    m->map = P.hist - P.vcell;
    m->trace = P.payoff - P.hist;
    m->decision = P.tab - P.payoff;
    m->tables = P.gw - P.tab;
    m->graph = P.ce - P.gw;
    m->lp = P.total - P.ce;
    return 0;
}

size_t cov_agent_mem_size(const cov_agent_params *p)
{
    cov_agent_mem m;
    return cov_agent_mem_parts(p, &m) ? 0 : m.total;
}

cov_agent_status cov_agent_init(cov_agent *a, const cov_agent_params *p, void *mem, size_t size)
{
    if (!params_ok(p))
        return COV_AGENT_E_PARAM;
    const cov_joint nj = cov_joint_count(p->n);
    const size_t need = cov_agent_mem_size(p);
    if (need == 0)
        return COV_AGENT_E_PARAM;
    if (!mem || ((uintptr_t)mem & 7u) != 0 || size < need)
        return COV_AGENT_E_MEMORY;
    unsigned char *m = mem;
    memset(a, 0, sizeof *a);
    struct cov_agent_ws *w = (struct cov_agent_ws *)(void *)m;
    layout(w, p, nj);
    ws_plan P;
    plan(w, p, nj, &P);
    memset(m + sizeof *w, 0, P.total - sizeof *w);
    const int imp = p->method == COV_METHOD_IMPROVED;
    w->lg[0] = imp ? (imp_local *)(void *)(m + P.lc) : NULL;
    w->lg[1] = imp ? w->lg[0] + 1 : NULL;
    w->vcell = (int32_t *)(void *)(m + P.vcell);
    w->vunm = w->vcell + w->ncell;
    w->psum = w->vunm + w->ncell;
    {
        const size_t g = (size_t)p->nx * (size_t)p->ny, g1 = (size_t)(p->nx + 1) * (p->ny + 1);
        int8_t *o = (int8_t *)(void *)((char *)(w->psum + 2 * g1 + g) + g * sizeof(int16_t));
        w->near_f = o;
        w->near_u = o + 2 * g;
        /* unseen: after them, 4-byte aligned */
        const size_t end = (size_t)((o + 4 * g) - (int8_t *)(void *)m);
        w->open = imp && p->view && p->unseen ? (int32_t *)(void *)(m + (end + 3) / 4 * 4) : NULL;
    }
    w->hist = (imp_act *)(void *)(m + P.hist);
    w->payoff = (double *)(void *)(m + P.payoff);
    w->prob = (double *)(void *)(m + P.prob);
    w->cand = (int *)(void *)(m + P.cand);
    w->tab = (int64_t *)(void *)(m + P.tab);
    w->gw = imp ? (graph_ws *)(void *)(m + P.gw) : NULL;
    w->pool = (int64_t *)(void *)(m + P.pool);
    w->fbuf = (int64_t *)(void *)(m + P.fbuf);
    w->sbuf = imp ? m + P.sbuf : NULL;
    w->sortbuf = (int32_t *)(void *)(m + P.sortbuf);
    if (imp && p->view && (p->field_random || p->unseen)) {
        w->held = (imp_act *)(void *)(m + P.held);
        w->held_q = (double *)(void *)(m + P.held + sizeof(imp_act));
    }
    w->ce = P.total > P.ce ? (cov_ce_ws *)(void *)(m + P.ce) : NULL;
    a->p = *p;
    a->nj = nj;
    a->view = imp && p->view;
    a->ws = w;
    /* with identical rewards every copy learns the same errors: one array */
    cov_real *th = (cov_real *)(void *)(m + P.theta);
    for (int j = 0; j < p->n; j++)
        a->theta[j] = w->alias ? th : th + (size_t)j * (size_t)w->theta_len;
    a->steps = 0;
    a->episodes = 0;
    a->lp_solves = 0;
    a->lp_failures = 0;
    cov_rng_seed(&a->shared, p->shared_seed, COV_STREAM_SHARED);
    if (imp && p->q_init != 0.0) {
        /* optimistic initial values: Q_j(S, A) = q_init for every S and A,
         * spread over the n own-action terms (or the bias, without cells) */
        if (w->cells) {
            cov_real u = (cov_real)(p->q_init / (p->n * w->nlev));
            for (int j = 0; j < copies_of(a); j++)
                for (int k = 0; k < w->ulen; k++)
                    a->theta[j][k] = u; /* U first */
        } else {
            for (int j = 0; j < copies_of(a); j++)
                a->theta[j][w->wbase + IMP_W_BIAS] = (cov_real)p->q_init;
        }
    }
    if (a->view)
        map_update(a); /* nothing seen yet: every cell never seen */
    return COV_AGENT_OK;
}

cov_agent_status cov_agent_copy(cov_agent *dst, const cov_agent *src)
{
    if (!dst->ws || !src->ws || dst->p.n != src->p.n || dst->p.method != src->p.method ||
        dst->ws->theta_len != src->ws->theta_len || dst->p.id != src->p.id)
        return COV_AGENT_E_PARAM;
    struct cov_agent_ws *d = dst->ws;
    const struct cov_agent_ws *s = src->ws;
    cov_agent_learning l;
    cov_agent_get_learning(src, &l);
    const cov_real *th[COV_MAX_DRONES] = {0};
    for (int j = 0; j < src->p.n; j++)
        th[j] = src->theta[j];
    memcpy(d->vhalf, s->vhalf, sizeof d->vhalf); /* the camera, before the map */
    cov_agent_status st = cov_agent_restore(dst, &l, th);
    if (st != COV_AGENT_OK)
        return st;
    d->hlen = s->hlen;
    d->hpos = s->hpos;
    d->last_explored = s->last_explored;
    if (s->hlen > 0)
        memcpy(d->hist, s->hist, (size_t)d->tlen * sizeof d->hist[0]);
    d->graph_overflows = s->graph_overflows;
    d->lg_valid[0] = d->lg_valid[1] = 0;
    return COV_AGENT_OK;
}

cov_agent_status cov_agent_resize(cov_agent *dst, const cov_agent *src)
{
    if (!dst->ws || !src->ws || dst->p.method != COV_METHOD_IMPROVED ||
        src->p.method != COV_METHOD_IMPROVED)
        return COV_AGENT_E_PARAM;
    const cov_agent_params *a = &dst->p, *b = &src->p;
    /* the same learner in every respect but the team's size */
    if (a->nx != b->nx || a->ny != b->ny || a->nz != b->nz || a->share != b->share ||
        a->view != b->view || a->cells != b->cells || a->tiles != b->tiles ||
        a->relative != b->relative || a->unseen != b->unseen ||
        a->camera_inferred != b->camera_inferred ||
        a->field_random != b->field_random || a->identical != b->identical ||
        a->shared_seed != b->shared_seed || dst->ws->nlev != src->ws->nlev ||
        dst->ws->noff != src->ws->noff || dst->ws->rlen != src->ws->rlen ||
        dst->ws->flen != src->ws->flen || dst->ws->nw != src->ws->nw ||
        a->recent != b->recent || dst->ws->vbase - dst->ws->mbase != src->ws->vbase - src->ws->mbase)
        return COV_AGENT_E_PARAM;
    imp_resize(dst, src);
    struct cov_agent_ws *d = dst->ws;
    memcpy(d->vhalf, src->ws->vhalf, sizeof d->vhalf); /* the camera, before the map */
    dst->steps = src->steps;
    dst->shared = src->shared;
    dst->lp_solves = src->lp_solves;
    dst->lp_failures = src->lp_failures;
    dst->episodes = src->episodes;
    d->hlen = 0; /* no trace across the change: it ends an episode */
    d->hpos = 0;
    d->last_explored = 0;
    d->lg_valid[0] = d->lg_valid[1] = 0;
    if (dst->view)
        map_from_theta(dst);
    return COV_AGENT_OK;
}

void cov_agent_get_learning(const cov_agent *a, cov_agent_learning *l)
{
    l->steps = a->steps;
    l->shared = a->shared;
    l->lp_solves = a->lp_solves;
    l->lp_failures = a->lp_failures;
    l->episodes = a->episodes;
}

cov_agent_status cov_agent_restore(cov_agent *a, const cov_agent_learning *l,
                                   const cov_real *const theta[])
{
    const int len = cov_agent_theta_len(a);
    if ((l->shared.inc & 1u) == 0)
        return COV_AGENT_E_PARAM;
    for (int j = 0; j < a->p.n; j++) {
        if (!theta[j])
            continue;
        for (int k = 0; k < len; k++) {
            cov_real v = theta[j][k];
            if (v != v || v - v != (cov_real)0) /* NaN or infinite */
                return COV_AGENT_E_PARAM;
        }
        if (a->p.method == COV_METHOD_IMPROVED && a->ws->mbase < len) {
            /* every copy holds the same map, camera and path (this
             * drone's, as restored or as it is) */
            const cov_real *ref = theta[a->p.id] ? theta[a->p.id] : a->theta[a->p.id];
            const int vbase = a->ws->vbase;
            const int cend = a->ws->mbase + (a->view ? a->p.nx * a->p.ny : 0);
            const int span = a->p.nx > a->p.ny ? a->p.nx : a->p.ny;
            for (int k = a->ws->mbase; k < len; k++)
                if (theta[j][k] != ref[k])
                    return COV_AGENT_E_PARAM;
            /* a map cell is 0, 1 or 2 */
            for (int k = a->ws->mbase; k < cend; k++)
                if (theta[j][k] != (cov_real)0 && theta[j][k] != (cov_real)1 &&
                    theta[j][k] != (cov_real)2)
                    return COV_AGENT_E_PARAM;
            /* camera_inferred: each estimate 0 (none) or 1 + a half-width
             * within the grid, 0 at the ground */
            for (int k = cend; k < vbase; k++) {
                const cov_real v = theta[j][k];
                if (!(v >= (cov_real)0 && v <= (cov_real)(span + 1)) || v != (cov_real)(int)v ||
                    (k == cend && v != (cov_real)0))
                    return COV_AGENT_E_PARAM;
            }
            /* recent: each entry 0 (none) or 1 + a cell of the grid */
            for (int k = vbase; k < len; k++) {
                const cov_real v = theta[j][k];
                if (!(v >= (cov_real)0 && v <= (cov_real)a->ws->ncell) || v != (cov_real)(int)v)
                    return COV_AGENT_E_PARAM;
            }
        }
    }
    if (a->ws->alias) {
        /* one array: every copy given must be the same */
        const cov_real *one = NULL;
        for (int j = 0; j < a->p.n; j++) {
            if (!theta[j])
                continue;
            if (one && memcmp(one, theta[j], (size_t)len * sizeof(cov_real)) != 0)
                return COV_AGENT_E_PARAM;
            one = one ? one : theta[j];
        }
    }
    for (int j = 0; j < a->p.n; j++) {
        if (theta[j] && theta[j] != a->theta[j]) {
            for (int k = 0; k < len; k++)
                a->theta[j][k] = theta[j][k];
        }
    }
    a->ws->held_valid = 0;
    a->steps = l->steps;
    a->shared = l->shared;
    a->lp_solves = l->lp_solves;
    a->lp_failures = l->lp_failures;
    a->episodes = l->episodes;
    int any = 0;
    for (int j = 0; j < a->p.n; j++)
        any |= theta[j] != NULL;
    if (a->view && any)
        map_from_theta(a); /* (a learning state alone leaves the map as it is) */
    return COV_AGENT_OK;
}

int cov_agent_theta_len(const cov_agent *a)
{
    return a->ws->theta_len;
}

long cov_agent_theta_len_for(const cov_agent_params *p)
{
    if (!p || !params_ok(p))
        return -1;
    struct cov_agent_ws w;
    layout(&w, p, cov_joint_count(p->n));
    return (long)w.theta_len;
}

double cov_epsilon_at(const cov_agent_params *p, uint64_t steps)
{
    return p->eps_min + (p->eps_max - p->eps_min) * cov_exp(-(double)steps / p->eps_decay);
}

double cov_epsilon_of(const cov_agent_params *p, uint64_t steps, uint64_t episodes)
{
    if (p->method == COV_METHOD_IMPROVED && p->eps_decay_episodes > 0.0)
        return p->eps_min +
               (p->eps_max - p->eps_min) * cov_exp(-(double)episodes / p->eps_decay_episodes);
    return cov_epsilon_at(p, steps);
}

double cov_agent_epsilon(const cov_agent *a)
{
    return cov_epsilon_of(&a->p, a->steps, a->episodes);
}

void cov_agent_end_episode(cov_agent *a)
{
    a->episodes++;
    a->ws->hlen = 0;
    a->ws->held_valid = 0;
    /* a new field every episode: the next one starts with an empty map (so
     * does the checkpoint at the boundary) */
    if (a->view && a->p.field_random)
        cov_agent_forget(a);
    cov_agent_path_clear(a);
}

int cov_agent_path_push(cov_agent *a, const cov_state *s)
{
    struct cov_agent_ws *w = a->ws;
    if (a->p.method != COV_METHOD_IMPROVED || !w->rec)
        return 0;
    const int n = a->p.n;
    for (int j = 0; j < copies_of(a); j++) {
        cov_real *R = a->theta[j] + w->vbase;
        for (int i = w->rec + 1; i > 0; i--)
            for (int d = 0; d < n; d++)
                R[i * n + d] = R[(i - 1) * n + d];
        for (int d = 0; d < n; d++)
            R[d] = path_code(a, s->p[d]);
    }
    w->lg_valid[0] = w->lg_valid[1] = 0; /* the cached geometries' counts are stale */
    return 1;
}

void cov_agent_path_put(cov_agent *a, const cov_real *path)
{
    struct cov_agent_ws *w = a->ws;
    if (a->p.method != COV_METHOD_IMPROVED || !w->rec)
        return;
    for (int j = 0; j < copies_of(a); j++) {
        for (int k = w->vbase; k < w->theta_len; k++) {
            const cov_real v = path ? path[k - w->vbase] : (cov_real)0;
            /* (an entry not 1 + a cell is taken as none) */
            a->theta[j][k] = v >= (cov_real)1 && v <= (cov_real)w->ncell && v == (cov_real)(int)v
                                 ? v
                                 : (cov_real)0;
        }
    }
    w->lg_valid[0] = w->lg_valid[1] = 0;
}

int cov_agent_path_get(const cov_agent *a, cov_real *path)
{
    const struct cov_agent_ws *w = a->ws;
    if (a->p.method != COV_METHOD_IMPROVED || !w->rec)
        return 0;
    const cov_real *t = a->theta[a->p.id];
    for (int k = w->vbase; k < w->theta_len; k++)
        path[k - w->vbase] = t[k];
    return w->theta_len - w->vbase;
}

void cov_agent_path_clear(cov_agent *a)
{
    cov_agent_path_put(a, NULL);
}

int agent_draw(const double *prob, int nj, double total, cov_rng *rng)
{
    double u = cov_rng_uniform(rng) * total, cum = 0.0;
    int last = 0;
    for (int A = 0; A < nj; A++) {
        if (prob[A] <= 0.0)
            continue;
        last = A;
        cum += prob[A];
        if (u < cum)
            return A;
    }
    return last; /* u beyond a sum a rounding below the total */
}

cov_real cov_agent_q(const cov_agent *a, int j, const cov_state *s, cov_joint joint)
{
    if (a->p.method == COV_METHOD_IMPROVED)
        return imp_q(a, j, s, joint);
    return paper_q(a, j, s, joint);
}

void cov_agent_layout_of(const cov_agent *a, cov_agent_layout *L)
{
    memset(L, 0, sizeof *L);
    if (a->p.method == COV_METHOD_IMPROVED)
        imp_layout_info(a, L);
}

int cov_agent_graph_edges(const cov_agent *a, const cov_state *s)
{
    return a->p.method == COV_METHOD_IMPROVED ? imp_graph_edges(a, s) : 0;
}

cov_real cov_agent_qmax(const cov_agent *a, int j, const cov_state *s)
{
    if (a->p.method == COV_METHOD_IMPROVED)
        return (cov_real)imp_qmax(a, j, s);
    return paper_qmax(a, j, s);
}

void cov_agent_decide(cov_agent *a, const cov_state *s, double eps, cov_rng *rng,
                      cov_decision *d)
{
    d->explored = 0;
    d->used_lp = 0;
    d->lp_status = COV_LP_OPTIMAL;
    d->pad = 0;
    d->ties = 0;
    a->ws->last_explored = 0;
    a->ws->held_valid = 0;
    if (cov_rng_uniform(rng) < eps) {
        d->explored = 1;
        a->ws->last_explored = 1;
        if (a->nj <= (cov_joint)UINT32_MAX) {
            d->joint = (cov_joint)cov_rng_below(rng, (uint32_t)a->nj);
        } else {
            /* every drone's action from the stream in turn: uniform too */
            uint8_t act[COV_MAX_DRONES];
            for (int i = 0; i < a->p.n; i++)
                act[i] = (uint8_t)cov_rng_below(rng, COV_NUM_ACTIONS);
            d->joint = cov_joint_encode(a->p.n, act);
        }
        return;
    }
    if (a->p.method == COV_METHOD_IMPROVED)
        imp_decide_greedy(a, s, rng, d);
    else
        paper_decide_greedy(a, s, rng, d);
}

double cov_agent_td_error_of(const cov_agent *a, int j, const cov_state *s, cov_joint joint,
                             double r, const cov_state *s2, int terminal)
{
    double target = r;
    if (a->p.method == COV_METHOD_IMPROVED)
        target -= a->p.step_cost;
    if (!terminal)
        target += a->p.gamma * (double)cov_agent_qmax(a, j, s2);
    return target - (double)cov_agent_q(a, j, s, joint);
}

double cov_agent_td_error(const cov_agent *a, const cov_state *s, cov_joint joint, double r,
                          const cov_state *s2, int terminal)
{
    return cov_agent_td_error_of(a, a->p.id, s, joint, r, s2, terminal);
}

void cov_agent_apply_td(cov_agent *a, int j, const cov_state *s, cov_joint joint, double delta)
{
    if (a->p.method == COV_METHOD_IMPROVED)
        imp_apply_td(a, j, j + 1, s, joint, &delta);
    else
        paper_apply_td(a, j, s, joint, delta);
}

void cov_agent_learn_td(cov_agent *a, const cov_state *s, cov_joint joint, const double delta[])
{
    if (a->p.method == COV_METHOD_IMPROVED && a->p.lambda > 0.0)
        imp_learn_trace(a, s, joint, delta);
    else if (a->p.method == COV_METHOD_IMPROVED)
        imp_apply_td(a, 0, a->p.n, s, joint, delta);
    else
        for (int j = 0; j < a->p.n; j++)
            paper_apply_td(a, j, s, joint, delta[j]);
    a->steps++;
    a->ws->held_valid = 0;
}

void cov_agent_hold(cov_agent *a, const cov_state *s, cov_joint joint)
{
    if (a->p.method == COV_METHOD_IMPROVED)
        imp_hold(a, s, joint);
}

void cov_agent_team_td(const cov_agent *a, const cov_state *s, cov_joint joint, const double r[],
                       const cov_state *s2, int terminal, double delta[])
{
    if (a->p.method == COV_METHOD_IMPROVED) {
        imp_team_td(a, s, joint, r, s2, terminal, delta);
        return;
    }
    for (int j = 0; j < a->p.n; j++)
        delta[j] = cov_agent_td_error_of(a, j, s, joint, r[j], s2, terminal);
}

uint64_t cov_agent_digest(const cov_agent *a, int j)
{
    return cov_theta_digest(a->theta[j], cov_agent_theta_len(a));
}

uint64_t cov_theta_digest(const cov_real *theta, int n)
{
    const unsigned char *b = (const unsigned char *)theta;
    size_t len = (size_t)n * sizeof(cov_real);
    uint64_t h = 1469598103934665603ULL;
    for (size_t k = 0; k < len; k++) {
        h ^= b[k];
        h *= 1099511628211ULL;
    }
    return h;
}

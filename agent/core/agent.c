/* Algorithm 1 for one drone: FSR features, epsilon-greedy over the uCE of the
 * stage game, sparse TD updates of the own theta and of the replicas. */
#include "cov/agent.h"
#include "pow2.h"

#include <math.h>
#include <stddef.h>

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
    p->shared_seed = shared_seed;
    cov_lp_default_options(&p->lp);
}

cov_agent_status cov_agent_init(cov_agent *a, const cov_agent_params *p)
{
    if (p->n < 1 || p->n > COV_MAX_DRONES || p->id < 0 || p->id >= p->n)
        return COV_AGENT_E_PARAM;
    if (p->nx < 1 || p->nx > COV_MAX_X || p->ny < 1 || p->ny > COV_MAX_Y || p->nz < 2 ||
        p->nz > COV_MAX_Z)
        return COV_AGENT_E_PARAM;
    if (!(p->gamma >= 0.0 && p->gamma <= 1.0) || !(p->alpha > 0.0 && p->alpha <= 1.0) ||
        !(p->eps_min >= 0.0 && p->eps_min <= p->eps_max && p->eps_max <= 1.0) ||
        !(p->eps_decay > 0.0) || p->lp.max_pivots < 1)
        return COV_AGENT_E_PARAM;
    a->p = *p;
    a->nj = 1;
    for (int i = 0; i < p->n; i++)
        a->nj *= COV_NUM_ACTIONS;
    a->nf = (p->nx + p->ny + p->nz) * p->n;
    a->steps = 0;
    a->lp_solves = 0;
    a->lp_failures = 0;
    cov_rng_seed(&a->shared, p->shared_seed, COV_STREAM_SHARED);
    int len = a->nf * a->nj;
    for (int j = 0; j < COV_MAX_DRONES; j++)
        for (int k = 0; k < len; k++)
            a->theta[j][k] = (cov_real)0;
    return COV_AGENT_OK;
}

void cov_agent_get_learning(const cov_agent *a, cov_agent_learning *l)
{
    l->steps = a->steps;
    l->shared = a->shared;
    l->lp_solves = a->lp_solves;
    l->lp_failures = a->lp_failures;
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
    }
    for (int j = 0; j < a->p.n; j++) {
        if (theta[j] && theta[j] != a->theta[j]) {
            for (int k = 0; k < len; k++)
                a->theta[j][k] = theta[j][k];
        }
    }
    a->steps = l->steps;
    a->shared = l->shared;
    a->lp_solves = l->lp_solves;
    a->lp_failures = l->lp_failures;
    return COV_AGENT_OK;
}

int cov_agent_theta_len(const cov_agent *a)
{
    return a->nf * a->nj;
}

double cov_epsilon_at(const cov_agent_params *p, uint64_t steps)
{
    return p->eps_min + (p->eps_max - p->eps_min) * cov_exp(-(double)steps / p->eps_decay);
}

double cov_agent_epsilon(const cov_agent *a)
{
    return cov_epsilon_at(&a->p, a->steps);
}

/* Offsets of the 3n active features of state s within one joint action's
 * block of nf entries. */
static void active_features(const cov_agent *a, const cov_state *s, int off[])
{
    int per = a->p.nx + a->p.ny + a->p.nz;
    for (int d = 0; d < a->p.n; d++) {
        int base = d * per;
        off[3 * d + 0] = base + s->p[d].x;
        off[3 * d + 1] = base + a->p.nx + s->p[d].y;
        off[3 * d + 2] = base + a->p.nx + a->p.ny + s->p[d].z;
    }
}

static inline cov_real q_at(const cov_agent *a, const cov_real *th, const int off[],
                            int joint)
{
    const cov_real *blk = th + (ptrdiff_t)joint * a->nf;
    cov_real q = (cov_real)0;
    for (int k = 0; k < 3 * a->p.n; k++)
        q += blk[off[k]];
    return q;
}

cov_real cov_agent_q(const cov_agent *a, int j, const cov_state *s, int joint)
{
    int off[3 * COV_MAX_DRONES];
    active_features(a, s, off);
    return q_at(a, a->theta[j], off, joint);
}

cov_real cov_agent_qmax(const cov_agent *a, int j, const cov_state *s)
{
    int off[3 * COV_MAX_DRONES];
    active_features(a, s, off);
    cov_real best = q_at(a, a->theta[j], off, 0);
    for (int A = 1; A < a->nj; A++) {
        cov_real q = q_at(a, a->theta[j], off, A);
        if (q > best)
            best = q;
    }
    return best;
}

void cov_agent_decide(cov_agent *a, const cov_state *s, double eps, cov_rng *rng,
                      cov_decision *d)
{
    const int n = a->p.n, nj = a->nj;
    d->explored = 0;
    d->used_lp = 0;
    d->lp_status = COV_LP_OPTIMAL;
    d->pad = 0;
    d->ties = 0;
    if (cov_rng_uniform(rng) < eps) {
        d->explored = 1;
        d->joint = (int)cov_rng_below(rng, (uint32_t)nj);
        return;
    }

    /* The stage game: payoff[j nj + A] = Q_j(s, A), and the welfare maximum. */
    int off[3 * COV_MAX_DRONES];
    active_features(a, s, off);
    for (int j = 0; j < n; j++) {
        double *row = a->payoff + (ptrdiff_t)j * nj;
        for (int A = 0; A < nj; A++)
            row[A] = (double)q_at(a, a->theta[j], off, A);
    }
    double best = 0.0;
    for (int A = 0; A < nj; A++) {
        double w = 0.0;
        for (int j = 0; j < n; j++)
            w += a->payoff[(ptrdiff_t)j * nj + A];
        a->prob[A] = w; /* welfare, reused as scratch */
        if (A == 0 || w > best)
            best = w;
    }

    /* Exact shortcut: a welfare-maximising pure joint action that satisfies
     * every incentive constraint is an optimal correlated equilibrium (its
     * welfare is the largest any distribution can reach). Ties among such
     * actions are broken uniformly from the same stream. */
    int nc = 0;
    for (int A = 0; A < nj; A++) {
        if (a->prob[A] == best && cov_ce_pure_ok(n, a->payoff, A))
            a->cand[nc++] = A;
    }
    if (nc > 0) {
        d->ties = nc;
        d->joint = nc == 1 ? a->cand[0] : a->cand[cov_rng_below(rng, (uint32_t)nc)];
        return;
    }

    /* The full LP, then a draw from its distribution by inverse CDF. */
    cov_lp_info info;
    cov_lp_status st = cov_ce_solve(&a->ce, n, a->payoff, &a->p.lp, a->prob, &info);
    d->used_lp = 1;
    d->lp_status = (uint8_t)st;
    a->lp_solves++;
    if (st != COV_LP_OPTIMAL)
        a->lp_failures++;
    if (st == COV_LP_BAD_INPUT || st == COV_LP_INFEASIBLE || st == COV_LP_UNBOUNDED) {
        /* no usable distribution (non-finite theta): the first welfare maximum */
        for (int A = 0; A < nj; A++) {
            double w = 0.0;
            for (int j = 0; j < n; j++)
                w += a->payoff[(ptrdiff_t)j * nj + A];
            if (w == best) {
                d->joint = A;
                return;
            }
        }
        d->joint = 0;
        return;
    }
    double u = cov_rng_uniform(rng), cum = 0.0;
    int last = 0;
    for (int A = 0; A < nj; A++) {
        if (a->prob[A] <= 0.0)
            continue;
        last = A;
        cum += a->prob[A];
        if (u < cum) {
            d->joint = A;
            return;
        }
    }
    d->joint = last; /* u beyond a sum a rounding below 1 */
}

double cov_agent_td_error_of(const cov_agent *a, int j, const cov_state *s, int joint,
                             double r, const cov_state *s2, int terminal)
{
    double target = r;
    if (!terminal)
        target += a->p.gamma * (double)cov_agent_qmax(a, j, s2);
    return target - (double)cov_agent_q(a, j, s, joint);
}

double cov_agent_td_error(const cov_agent *a, const cov_state *s, int joint, double r,
                          const cov_state *s2, int terminal)
{
    return cov_agent_td_error_of(a, a->p.id, s, joint, r, s2, terminal);
}

void cov_agent_apply_td(cov_agent *a, int j, const cov_state *s, int joint, double delta)
{
    int off[3 * COV_MAX_DRONES];
    active_features(a, s, off);
    cov_real step = (cov_real)(a->p.alpha * delta);
    cov_real *blk = a->theta[j] + (ptrdiff_t)joint * a->nf;
    for (int k = 0; k < 3 * a->p.n; k++)
        blk[off[k]] += step;
}

void cov_agent_learn_td(cov_agent *a, const cov_state *s, int joint, const double delta[])
{
    for (int j = 0; j < a->p.n; j++)
        cov_agent_apply_td(a, j, s, joint, delta[j]);
    a->steps++;
}

void cov_agent_team_td(const cov_agent *a, const cov_state *s, int joint, const double r[],
                       const cov_state *s2, int terminal, double delta[])
{
    for (int j = 0; j < a->p.n; j++)
        delta[j] = cov_agent_td_error_of(a, j, s, joint, r[j], s2, terminal);
}

void cov_agent_learn(cov_agent *a, const cov_state *s, int joint, const double r[],
                     const cov_state *s2, int terminal, double delta[])
{
    double d[COV_MAX_DRONES];
    cov_agent_team_td(a, s, joint, r, s2, terminal, d);
    cov_agent_learn_td(a, s, joint, d);
    if (delta) {
        for (int j = 0; j < a->p.n; j++)
            delta[j] = d[j];
    }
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

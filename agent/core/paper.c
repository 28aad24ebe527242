/* The paper's method (Algorithm 1 as published): FSR features per joint
 * action, the stage game of every drone's Q at the state, its utilitarian
 * correlated equilibrium (the pure shortcut, else the LP), sparse TD
 * updates of the own theta and of the replicas.
 *
 * Features (Eq. 2-3): for each drone d a one-hot of x (nx values), y (ny)
 * and z (nz values), concatenated over the drones: nf = (nx + ny + nz) n
 * features per joint action, stacked over the 6^n joint actions, laid out as
 * theta[(A n + d) (nx + ny + nz) + f] with f = x, nx + y or nx + ny + z.
 * Q(S, A) = phi(S, A)^T theta (Eq. 4) is the sum of the 3n active entries. */
#include "agent_impl.h"

#include <stddef.h>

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

static inline cov_real q_at(const cov_agent *a, const cov_real *th, const int off[], cov_joint joint)
{
    const cov_real *blk = th + (ptrdiff_t)joint * a->ws->nf;
    cov_real q = (cov_real)0;
    for (int k = 0; k < 3 * a->p.n; k++)
        q += blk[off[k]];
    return q;
}

cov_real paper_q(const cov_agent *a, int j, const cov_state *s, cov_joint joint)
{
    int off[3 * COV_MAX_DRONES];
    active_features(a, s, off);
    return q_at(a, a->theta[j], off, joint);
}

cov_real paper_qmax(const cov_agent *a, int j, const cov_state *s)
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

void paper_decide_greedy(cov_agent *a, const cov_state *s, cov_rng *rng, cov_decision *d)
{
    const int n = a->p.n, nj = a->nj;
    struct cov_agent_ws *w = a->ws;
    /* The stage game: payoff[j nj + A] = Q_j(s, A), and the welfare maximum. */
    int off[3 * COV_MAX_DRONES];
    active_features(a, s, off);
    for (int j = 0; j < n; j++) {
        double *row = w->payoff + (ptrdiff_t)j * nj;
        for (int A = 0; A < nj; A++)
            row[A] = (double)q_at(a, a->theta[j], off, A);
    }
    double best = 0.0;
    for (int A = 0; A < nj; A++) {
        double v = 0.0;
        for (int j = 0; j < n; j++)
            v += w->payoff[(ptrdiff_t)j * nj + A];
        w->prob[A] = v; /* welfare, reused as scratch */
        if (A == 0 || v > best)
            best = v;
    }

    /* Exact shortcut: a welfare-maximising pure joint action that satisfies
     * every incentive constraint is an optimal correlated equilibrium (its
     * welfare is the largest any distribution can reach). Ties among such
     * actions are broken uniformly from the same stream. */
    int nc = 0;
    for (int A = 0; A < nj; A++) {
        if (w->prob[A] == best && cov_ce_pure_ok(n, w->payoff, A))
            w->cand[nc++] = A;
    }
    if (nc > 0) {
        d->ties = nc;
        d->joint = nc == 1 ? w->cand[0] : w->cand[cov_rng_below(rng, (uint32_t)nc)];
        return;
    }

    /* The full LP, then a draw from its distribution by inverse CDF. */
    cov_lp_info info;
    cov_lp_status st = cov_ce_solve(w->ce, n, w->payoff, &a->p.lp, w->prob, &info);
    d->used_lp = 1;
    d->lp_status = (uint8_t)st;
    a->lp_solves++;
    if (st != COV_LP_OPTIMAL)
        a->lp_failures++;
    if (st == COV_LP_BAD_INPUT || st == COV_LP_INFEASIBLE || st == COV_LP_UNBOUNDED) {
        /* no usable distribution (non-finite theta): the first welfare maximum */
        for (int A = 0; A < nj; A++) {
            double v = 0.0;
            for (int j = 0; j < n; j++)
                v += w->payoff[(ptrdiff_t)j * nj + A];
            if (v == best) {
                d->joint = A;
                return;
            }
        }
        d->joint = 0;
        return;
    }
    d->joint = agent_draw(w->prob, nj, 1.0, rng);
}

void paper_apply_td(cov_agent *a, int j, const cov_state *s, cov_joint joint, double delta)
{
    int off[3 * COV_MAX_DRONES];
    active_features(a, s, off);
    cov_real step = (cov_real)(a->p.alpha * delta);
    cov_real *blk = a->theta[j] + (ptrdiff_t)joint * a->ws->nf;
    for (int k = 0; k < 3 * a->p.n; k++)
        blk[off[k]] += step;
}

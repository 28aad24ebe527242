/* Algorithm 1's step, composed once (cov/team.h). */
#include "cov/team.h"

#include <stddef.h>

/* cov_team_see; walk: put s on the team's path (not for a state seen
 * again, whose path is in the learning state a drone rejoined with) */
static int see(cov_agent *a, const int half[], const cov_state *s, const uint64_t seen[],
               const uint64_t seen_all[], int walk)
{
    /* [improved] recent: s on the team's path (before the geometry of s is
     * kept below) */
    const int path = walk ? cov_agent_path_push(a, s) : 0;
    /* [improved] camera = inferred: the footprints measured from the images
     * (the announced camera only where nothing was inferred yet) */
    if (a->p.camera_inferred && seen_all)
        return cov_agent_infer_camera(a, half, s, seen, seen_all) | path;
    const int camera = half ? cov_agent_set_camera(a, half) : 0;
    /* (without view: the state's geometry, kept for the errors and the
     * decision at s) */
    return cov_agent_observe(a, s, seen) | camera | path;
}

int cov_team_see(cov_agent *a, const int half[], const cov_state *s, const uint64_t seen[],
                 const uint64_t seen_all[])
{
    return see(a, half, s, seen, seen_all, 1);
}

static int finite(double v)
{
    return v - v == 0.0; /* false for an infinity and a NaN */
}

int cov_team_learn(cov_agent *a, const cov_state *s, cov_joint joint, const double r[],
                   const cov_state *s2, int terminal, double delta[], int *bad)
{
    double d[COV_MAX_DRONES];
    cov_agent_team_td(a, s, joint, r, s2, terminal, d);
    for (int j = 0; j < a->p.n; j++) {
        if (!finite(d[j])) {
            if (bad)
                *bad = j;
            return -1;
        }
    }
    cov_agent_learn_td(a, s, joint, d);
    if (delta)
        for (int j = 0; j < a->p.n; j++)
            delta[j] = d[j];
    return 0;
}

void cov_team_end_episode(cov_agent *a)
{
    cov_agent_end_episode(a);
}

/* The decision at s; *cost: the counter's ticks around cov_agent_decide
 * alone (its figure is the decision's, not the epsilon's) */
static double decide(cov_agent *a, const cov_state *s, cov_decision *d,
                     uint64_t (*counter)(void *), void *ctx, uint64_t *cost)
{
    const double eps = cov_agent_epsilon(a);
    const uint64_t c0 = counter ? counter(ctx) : 0;
    cov_agent_decide(a, s, eps, &a->shared, d);
    *cost = counter ? counter(ctx) - c0 : 0;
    return eps;
}

double cov_team_decide(cov_agent *a, const cov_state *s, cov_decision *d)
{
    uint64_t cost;
    return decide(a, s, d, NULL, NULL, &cost);
}

void cov_team_on_state(cov_agent *a, const cov_team_in *in, cov_team_out *out)
{
    out->bad = -1;
    out->eps = 0.0;
    out->cost = 0;
    for (int j = 0; j < COV_MAX_DRONES; j++)
        out->delta[j] = 0.0;
    /* random fields: the step into s_t learned with the map of its
     * decision (held before s_t's images change it) */
    if (!in->first && !in->learned)
        cov_agent_hold(a, in->s_prev, in->joint_prev);
    /* (a state seen again after a rejoin: its map and path are the peer's) */
    (void)see(a, in->half, in->s, in->seen, in->seen_all, !in->learned);
    if (!in->first && !in->learned &&
        cov_team_learn(a, in->s_prev, in->joint_prev, in->r, in->s, in->terminal, out->delta,
                       &out->bad)) {
        out->status = COV_TEAM_TD_NOT_FINITE;
        return;
    }
    cov_agent_get_learning(a, &out->before);
    if (!in->first && in->over) {
        cov_team_end_episode(a);
        out->status = COV_TEAM_ENDED;
        return;
    }
    out->eps = decide(a, in->s, &out->d, in->counter, in->counter_ctx, &out->cost);
    out->status = COV_TEAM_DECIDED;
}

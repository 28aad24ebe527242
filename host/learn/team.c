/* Algorithm 1's step for a team of in-process drones (covtrain, the target
 * vectors, the benchmarks): the portable step (cov/team.h) on every drone,
 * the world between, the replicas' checks. */
#include <string.h>

#include "cov/learn.h"
#include "cov/team.h"

/* The camera images of s in world w, when the agent maps the field (and
 * every cell inside a footprint, when it infers its camera from them). */
static void images(const cov_agent *a, const cov_world *w, const cov_state *s, cov_bits *seen,
                   cov_bits *all)
{
    memset(seen, 0, sizeof *seen);
    if (a->view)
        cov_seen_foi(w, s, seen);
    if (a->view && a->p.camera_inferred)
        cov_seen(w, s, all);
}

void cov_agent_see(cov_agent *a, const cov_world *w, const cov_state *s)
{
    cov_bits seen, all;
    images(a, w, s, &seen, &all);
    (void)cov_team_see(a, w->half, s, seen.w, a->p.camera_inferred ? all.w : NULL);
}

int cov_agent_look(cov_agent *a, const cov_world *w, const cov_state *s)
{
    cov_bits seen, all;
    images(a, w, s, &seen, &all);
    return cov_team_see(a, NULL, s, seen.w, a->p.camera_inferred ? all.w : NULL);
}

/* Every in-process drone's step at E->s (cov_team_on_state); they must
 * agree (the same decision, the same stream), and no TD error may be
 * infinite. o: drone 0's. */
static int team_on_state(cov_episodes *E, cov_agent *team, int m, cov_team_in *in,
                         cov_team_out *o, cov_error *e)
{
    for (int i = 0; i < m; i++) {
        cov_team_out oi;
        cov_team_on_state(&team[i], in, i == 0 ? o : &oi);
        const cov_team_out *r = i == 0 ? o : &oi;
        if (r->status == COV_TEAM_TD_NOT_FINITE) {
            cov_td_fault(e, r->bad, E->ep, E->t);
            return -1;
        }
        if (i > 0 && r->status == COV_TEAM_DECIDED &&
            (oi.d.joint != o->d.joint || team[i].shared.state != team[0].shared.state)) {
            cov_error_fail(e, "internal error: drone %d chose joint action %lld, drone 0 chose "
                          "%lld at step %llu (replicas diverged)", i, (long long)oi.d.joint,
                          (long long)o->d.joint,
                          (unsigned long long)team[0].steps);
            return -1;
        }
    }
    return 0;
}

int cov_team_step_run(cov_episodes *E, cov_agent *team, cov_team_step *out, cov_error *e)
{
    const int n = E->w->n, m = E->team > 0 && E->team < n ? E->team : n;
    cov_bits seen, all;
    cov_team_in in;
    cov_team_out o;
    memset(&in, 0, sizeof in);
    in.half = E->w->half;
    in.seen = seen.w;
    in.seen_all = team[0].p.camera_inferred ? all.w : NULL;
    if (!E->decided) {
        /* the episode's first state: the decision */
        images(&team[0], E->w, &E->s, &seen, &all);
        in.s = &E->s;
        in.first = 1;
        if (team_on_state(E, team, m, &in, &o, e))
            return -1;
        E->d = o.d;
        E->eps = o.eps;
        E->before = o.before;
        cov_agent_get_learning(&team[0], &E->after);
        E->decided = 1;
    }
    out->eps = E->eps;
    out->d = E->d;
    out->before = E->before;
    out->after = E->after;
    const cov_state s = E->s;
    cov_episodes_step(E, out->d.joint, out->d.used_lp, out->d.lp_status);
    /* the next state: every drone learns the transition into it, then ends
     * the episode or decides there */
    images(&team[0], E->w, &E->s, &seen, &all);
    in.s = &E->s;
    in.first = 0;
    in.s_prev = &s;
    in.joint_prev = out->d.joint;
    in.r = E->r;
    in.terminal = E->success;
    in.over = cov_episodes_over(E);
    if (team_on_state(E, team, m, &in, &o, e))
        return -1;
    for (int j = 0; j < n; j++)
        out->delta[j] = o.delta[j];
    E->d = o.d;
    E->eps = o.eps;
    E->before = o.before;
    cov_agent_get_learning(&team[0], &E->after);
    return 0;
}

void cov_td_fault(cov_error *e, int drone, int episode, int step)
{
    cov_error_fail(e, "learning diverged: drone %d's TD error is not finite at episode %d step "
                  "%d (lower learning.alpha or learning.shaping)", drone, episode, step);
}

int cov_check_digests(int n, uint64_t dg[][COV_MAX_DRONES], int episode, cov_error *e)
{
    for (int i = 1; i < n; i++) {
        for (int j = 0; j < n; j++) {
            if (dg[i][j] != dg[0][j]) {
                cov_error_fail(e, "REPLICAS DIVERGED after episode %d: drone %d's copy of "
                              "theta_%d has digest %016llx, drone 0's %016llx", episode, i, j,
                              (unsigned long long)dg[i][j], (unsigned long long)dg[0][j]);
                return -1;
            }
        }
    }
    return 0;
}

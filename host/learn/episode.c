/* Pieces of Algorithm 1's host side shared by covtrain and the LCM nodes. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cov/learn.h"
#include "cov/ckpt.h"
#include "cov/metrics.h"
#include "cov_episode_t.h"
#include "cov_eval_t.h"

void cov_agent_params_from(const cov_config *c, int id, cov_agent_params *p)
{
    memset(p, 0, sizeof *p);
    cov_agent_params_paper(p, id, c->drones, c->nx, c->ny, c->nz, c->seed);
    p->gamma = c->gamma;
    p->alpha = c->alpha;
    p->eps_max = c->eps_max;
    p->eps_min = c->eps_min;
    p->eps_decay = c->eps_decay;
    p->method = c->method;
    if (c->method == COV_METHOD_IMPROVED) {
        p->alpha = c->imp_alpha;
        p->eps_min = c->imp_eps_min < c->eps_max ? c->imp_eps_min : c->eps_max;
    }
    p->eps_decay_episodes = c->eps_decay_episodes;
    p->q_init = c->q_init;
    p->lambda = c->lambda;
    p->step_cost = c->step_cost;
}

int cov_phases_init(cov_phases *P, const cov_config *c, int with_oracle, cov_error *e)
{
    memset(P, 0, sizeof *P);
    P->count = c->change_episode >= 0 ? 2 : 1;
    for (int p = 0; p < 2; p++) {
        P->world[p] = malloc(sizeof(cov_world));
        P->opt[p].status = COV_ORACLE_TOO_LARGE;
        if (!P->world[p]) {
            cov_error_set(e, "out of memory");
            return -1;
        }
    }
    for (int p = 0; p < 2; p++) {
        int q = p < P->count ? p : 0;
        if (cov_config_world(c, q, P->world[p], e))
            return -1;
        if (p >= P->count || !with_oracle)
            continue;
        if (cov_optimal_init(&P->opt[p], P->world[p], e))
            return -1;
        if (P->opt[p].status == COV_ORACLE_NO_SUCCESS) {
            cov_error_set(e, "%s: phase %d: field %s cannot be covered by %d drones at %g "
                          "degrees (no success state exists)", c->path, p,
                          c->phase[p].field.name, c->drones, c->phase[p].fov_deg);
            return -1;
        }
    }
    return 0;
}

void cov_phases_fini(cov_phases *P)
{
    for (int p = 0; p < 2; p++) {
        cov_optimal_free(&P->opt[p]);
        free(P->world[p]);
        P->world[p] = NULL;
    }
}

int cov_episodes_init(cov_episodes *E, const cov_config *c, cov_error *e)
{
    memset(E, 0, sizeof *E);
    E->c = c;
    cov_rng_seed(&E->starts, c->seed, COV_STREAM_STARTS);
    return cov_phases_init(&E->P, c, 1, e);
}

void cov_episodes_fini(cov_episodes *E)
{
    cov_phases_fini(&E->P);
}

int cov_episodes_begin(cov_episodes *E, cov_error *e)
{
    E->ph = cov_config_phase_at(E->c, E->ep);
    E->w = E->P.world[E->ph];
    if (cov_reset(E->w, &E->s, &E->starts) < 0) {
        cov_error_set(e, "%s: every start is already a success state: nothing to learn",
                      E->c->path);
        return -1;
    }
    E->start = E->s;
    E->optimal = cov_optimal_of(&E->P.opt[E->ph], &E->s);
    E->t = 0;
    E->prev_joint = -1;
    E->success = E->truncated = 0;
    memset(E->r, 0, sizeof E->r);
    E->reward = 0.0;
    E->lp = 0;
    return 0;
}

void cov_episodes_step(cov_episodes *E, int joint, int used_lp)
{
    cov_transition tr;
    cov_world_step(E->w, &E->s, joint, E->t, &tr);
    E->s = tr.s2;
    E->success = tr.success;
    E->truncated = tr.truncated;
    for (int i = 0; i < E->w->n; i++) {
        E->r[i] = tr.r[i];
        E->reward += tr.r[i];
    }
    E->prev_joint = joint;
    E->lp += (uint32_t)(used_lp != 0);
    E->t++;
    E->total++;
}

void cov_episodes_end(cov_episodes *E, cov_episode_info *info)
{
    info->episode = E->ep;
    info->phase = E->ph;
    info->steps = E->t;
    info->optimal = E->optimal;
    info->success = E->success;
    info->reward = E->reward;
    info->total_steps = E->total;
    info->lp_solves = E->lp;
    info->start = E->start;
    info->final = E->s;
    E->ep++;
}

int cov_team_step_run(cov_episodes *E, cov_agent *team, cov_team_step *out, cov_error *e)
{
    const int n = E->w->n, m = E->team > 0 && E->team < n ? E->team : n;
    const cov_state s = E->s;
    out->eps = cov_agent_epsilon(&team[0]);
    for (int i = 0; i < m; i++) {
        cov_decision di;
        cov_agent_decide(&team[i], &s, out->eps, &team[i].shared, &di);
        if (i == 0) {
            out->d = di;
        } else if (di.joint != out->d.joint || team[i].shared.state != team[0].shared.state) {
            cov_error_set(e, "internal error: drone %d chose joint action %d, drone 0 chose %d "
                          "at step %llu (replicas diverged)", i, di.joint, out->d.joint,
                          (unsigned long long)team[0].steps);
            return -1;
        }
    }
    cov_episodes_step(E, out->d.joint, out->d.used_lp);
    /* every drone's TD error before any update (drone 0's copies equal every
     * drone's own), then every copy on every drone learns them */
    cov_agent_team_td(&team[0], &s, out->d.joint, E->r, &E->s, E->success, out->delta);
    if (cov_td_check(n, out->delta, E->ep, E->t, e))
        return -1;
    for (int i = 0; i < m; i++)
        cov_agent_learn_td(&team[i], &s, out->d.joint, out->delta);
    if (cov_episodes_over(E))
        for (int i = 0; i < m; i++)
            cov_agent_end_episode(&team[i]);
    return 0;
}

int cov_td_check(int n, const double delta[], int episode, int step, cov_error *e)
{
    for (int j = 0; j < n; j++) {
        if (!isfinite(delta[j])) {
            cov_error_set(e, "learning diverged: drone %d's TD error is not finite at episode "
                          "%d step %d (lower learning.alpha or learning.shaping)", j, episode,
                          step);
            return -1;
        }
    }
    return 0;
}

int cov_check_digests(int n, uint64_t dg[][COV_MAX_DRONES], int episode, cov_error *e)
{
    for (int i = 1; i < n; i++) {
        for (int j = 0; j < n; j++) {
            if (dg[i][j] != dg[0][j]) {
                cov_error_set(e, "REPLICAS DIVERGED after episode %d: drone %d's copy of "
                              "theta_%d has digest %016llx, drone 0's %016llx", episode, i, j,
                              (unsigned long long)dg[i][j], (unsigned long long)dg[0][j]);
                return -1;
            }
        }
    }
    return 0;
}

int cov_greedy_episode(cov_agent *a, const cov_world *w, cov_state *s, cov_rng *rng,
                       int max_steps)
{
    cov_agent_learning before;
    cov_agent_get_learning(a, &before);
    int steps = -1;
    for (int k = 1; k <= max_steps; k++) {
        cov_decision d;
        uint8_t act[COV_MAX_DRONES];
        cov_agent_decide(a, s, 0.0, rng, &d);
        cov_joint_decode(w->n, d.joint, act);
        cov_step(w, s, act);
        if (cov_is_success(w, s)) {
            steps = k;
            break;
        }
    }
    /* greedy decisions do not count towards the LP statistics */
    const cov_real *keep[COV_MAX_DRONES] = {0};
    cov_agent_restore(a, &before, keep);
    return steps;
}

int cov_eval_due(const cov_config *c, int done_eps)
{
    return (c->eval_every > 0 && done_eps % c->eval_every == 0) || done_eps == c->episodes ||
           (c->change_episode >= 0 && done_eps == c->change_episode);
}

int cov_evals_before(const cov_config *c, int first)
{
    int n = 0;
    for (int k = 1; k <= first; k++)
        n += cov_eval_due(c, k) && k < c->episodes;
    return n;
}

int cov_evaluate(const cov_config *c, cov_agent *a, const cov_world *w, cov_optimal *opt,
                 cov_eval_result *r, cov_error *e)
{
    cov_rng rng;
    cov_rng_seed(&rng, c->eval_seed, COV_STREAM_EVAL);
    double *ratios = malloc((size_t)c->eval_starts * sizeof *ratios);
    if (!ratios) {
        cov_error_set(e, "out of memory");
        return -1;
    }
    int succ = 0, known = 0;
    for (int k = 0; k < c->eval_starts; k++) {
        cov_state s;
        cov_reset(w, &s, &rng);
        int best = cov_optimal_of(opt, &s);
        int steps = cov_greedy_episode(a, w, &s, &rng, c->eval_max_steps);
        if (steps > 0) {
            succ++;
            if (best > 0)
                ratios[known++] = (double)steps / best;
        }
    }
    double mean = -1.0, median = -1.0;
    if (known > 0) {
        mean = 0.0;
        for (int k = 0; k < known; k++)
            mean += ratios[k];
        mean /= known;
        median = cov_median(ratios, (size_t)known);
    }
    free(ratios);
    r->successes = succ;
    r->rate = (double)succ / c->eval_starts;
    r->mean_ratio = mean;
    r->median_ratio = median;
    return 0;
}

int cov_emit_eval(cov_sink *k, const cov_config *c, int ph, const cov_world *w, int episode,
                  uint64_t total_steps, int64_t seq, const cov_eval_result *r, cov_error *e)
{
    cov_eval_t m;
    memset(&m, 0, sizeof m);
    m.utime = (int64_t)total_steps * COV_UTIME_PER_STEP;
    m.episode = episode;
    m.step = 0;
    m.sender = 0;
    m.seq = seq;
    m.phase = ph;
    m.foi_name = (char *)(uintptr_t)c->phase[ph].field.name;
    m.fov_deg = w->fov_deg;
    m.starts = c->eval_starts;
    m.max_steps = c->eval_max_steps;
    m.successes = r->successes;
    m.success_rate = r->rate;
    m.mean_ratio = r->mean_ratio;
    m.median_ratio = r->median_ratio;
    int len = cov_eval_t_encoded_size(&m);
    unsigned char *buf = malloc((size_t)len);
    if (!buf || cov_eval_t_encode(buf, 0, len, &m) != len) {
        free(buf);
        cov_error_set(e, "cannot encode cov.eval_t");
        return -1;
    }
    int rc = k->fn(k->ctx, "COV_EVAL", m.utime, buf, len, e);
    free(buf);
    return rc;
}

int cov_emit_episode(cov_sink *k, const cov_config *c, const cov_world *w,
                     const cov_episode_info *ep, int64_t seq, cov_error *e)
{
    int n = c->drones;
    int16_t xs[6][COV_MAX_DRONES];
    for (int i = 0; i < n; i++) {
        xs[0][i] = ep->start.p[i].x;
        xs[1][i] = ep->start.p[i].y;
        xs[2][i] = ep->start.p[i].z;
        xs[3][i] = ep->final.p[i].x;
        xs[4][i] = ep->final.p[i].y;
        xs[5][i] = ep->final.p[i].z;
    }
    cov_agent_params p;
    cov_agent_params_from(c, 0, &p);
    cov_view v;
    cov_look(w, &ep->final, &v);
    cov_episode_t m;
    memset(&m, 0, sizeof m);
    m.utime = (int64_t)ep->total_steps * COV_UTIME_PER_STEP;
    m.episode = ep->episode;
    m.step = ep->steps;
    m.sender = -1;
    m.seq = seq;
    m.steps = ep->steps;
    m.optimal_steps = ep->optimal >= 0 ? ep->optimal : -1;
    m.success = (int8_t)ep->success;
    m.epsilon = cov_epsilon_of(&p, ep->total_steps, (uint64_t)ep->episode + 1);
    m.reward = ep->reward;
    m.coverage = v.coverage;
    m.overlap = v.overlap;
    m.foi_cells = w->foi_cells;
    m.fov_deg = w->fov_deg;
    m.foi_name = (char *)(uintptr_t)c->phase[ep->phase].field.name;
    m.phase = ep->phase;
    m.total_steps = (int64_t)ep->total_steps;
    m.lp_solves = (int32_t)ep->lp_solves;
    m.n_drones = (int8_t)n;
    m.start_x = xs[0];
    m.start_y = xs[1];
    m.start_z = xs[2];
    m.final_x = xs[3];
    m.final_y = xs[4];
    m.final_z = xs[5];
    int len = cov_episode_t_encoded_size(&m);
    unsigned char *buf = malloc((size_t)len);
    if (!buf || cov_episode_t_encode(buf, 0, len, &m) != len) {
        free(buf);
        cov_error_set(e, "cannot encode cov.episode_t");
        return -1;
    }
    int rc = k->fn(k->ctx, "COV_EPISODE", m.utime, buf, len, e);
    free(buf);
    return rc;
}

void cov_starts_after(const cov_config *c, const cov_phases *P, int episodes, cov_rng *r)
{
    cov_rng_seed(r, c->seed, COV_STREAM_STARTS);
    for (int ep = 0; ep < episodes; ep++) {
        cov_state s;
        cov_reset(P->world[cov_config_phase_at(c, ep)], &s, r);
    }
}

int cov_save_agent_ckpt(const char *path, const cov_config *c, const cov_agent *a,
                        int episodes_done, const cov_rng *starts, uint64_t seed, cov_error *e)
{
    cov_ckpt_state st;
    memset(&st, 0, sizeof st);
    st.n = c->drones;
    st.nx = c->nx;
    st.ny = c->ny;
    st.nz = c->nz;
    st.theta_len = cov_agent_theta_len(a);
    st.episodes_done = episodes_done;
    cov_agent_learning l;
    cov_agent_get_learning(a, &l);
    st.steps = l.steps;
    st.seed = seed;
    st.shared = l.shared;
    st.starts = *starts;
    st.lp_solves = l.lp_solves;
    cov_ckpt_params_of(c, &st.params);
    const cov_real *th[COV_MAX_DRONES];
    for (int j = 0; j < c->drones; j++)
        th[j] = cov_agent_theta(a, j);
    return cov_ckpt_write(path, &st, th, e);
}

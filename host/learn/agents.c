/* The agents of a run on a host: their parameters from a configuration,
 * their workspace from the heap (the agent core itself never allocates),
 * their checkpoints. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cov/learn.h"

void cov_agent_params_from(const cov_config *c, int id, cov_agent_params *p)
{
    cov_agent_params_team(c, id, c->drones, p);
}

void cov_agent_params_team(const cov_config *c, int id, int n, cov_agent_params *p)
{
    memset(p, 0, sizeof *p);
    cov_agent_params_paper(p, id, n, c->nx, c->ny, c->nz, c->seed);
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
    p->share = c->imp_share;
    p->avoid_stay = c->imp_avoid_stay;
    p->view = c->imp_view;
    p->cells = c->imp_cells;
    p->tiles = c->imp_tiles;
    p->relative = c->imp_relative;
    /* the global reward: every drone's the same, every copy of theta too */
    p->identical = c->reward == COV_REWARD_GLOBAL;
    p->success_reward = COV_REWARD_SUCCESS;
    p->field_random = c->field_random;
    p->unseen = c->imp_unseen;
    p->recent = c->imp_recent;
    p->camera_inferred = c->imp_camera_inferred;
}

cov_agent_status cov_agent_new(cov_agent *a, const cov_agent_params *p)
{
    memset(a, 0, sizeof *a);
    const size_t size = cov_agent_mem_size(p);
    if (size == 0)
        return COV_AGENT_E_PARAM;
    void *mem = malloc(size); /* malloc's alignment is at least 8 */
    if (!mem)
        return COV_AGENT_E_MEMORY;
    cov_agent_status st = cov_agent_init(a, p, mem, size);
    if (st != COV_AGENT_OK) {
        free(mem);
        memset(a, 0, sizeof *a);
    }
    return st;
}

void cov_agent_free(cov_agent *a)
{
    if (!a)
        return;
    free(a->ws); /* the workspace begins with its fixed part */
    memset(a, 0, sizeof *a);
}

int cov_ckpt_load_agent(const char *path, const cov_config *c, cov_agent *a, int learn,
                        cov_ckpt_state *st, cov_error *e)
{
    cov_real *buf = malloc((size_t)COV_MAX_DRONES * COV_THETA_MAX * sizeof(cov_real));
    if (!buf) {
        cov_error_fail(e, "%s: out of memory", path);
        return -1;
    }
    cov_real *tmp[COV_MAX_DRONES];
    for (int j = 0; j < COV_MAX_DRONES; j++)
        tmp[j] = buf + (size_t)j * COV_THETA_MAX;
    int rc = -1;
    if (cov_ckpt_read(path, st, tmp, e))
        goto done;
    const int change = cov_config_team_changes(c);
    if (change && st->n != a->p.n &&
        (st->n == c->phase[0].drones || st->n == c->phase[1].drones)) {
        /* a team that changes: the agent of the checkpoint's team */
        cov_agent_params p;
        cov_agent_params_team(c, a->p.id < st->n ? a->p.id : 0, st->n, &p);
        cov_agent_free(a);
        if (cov_agent_new(a, &p) != COV_AGENT_OK) {
            cov_error_fail(e, "%s: out of memory", path);
            goto done;
        }
    }
    if (st->n != a->p.n || st->nx != c->nx || st->ny != c->ny || st->nz != c->nz) {
        cov_error_set(e, "%s: checkpoint is for %d drones on %d x %d x %d; the configuration "
                      "%s has %d drones on %d x %d x %d", path, st->n, st->nx, st->ny, st->nz,
                      c->path, a->p.n, c->nx, c->ny, c->nz);
        goto done;
    }
    if (change && st->n != cov_config_drones_at(c, st->episodes_done)) {
        cov_error_set(e, "%s: checkpoint after %d episodes holds %d drones; the configuration "
                      "%s has %d drones from episode %d (its [change] episode = %d)", path,
                      st->episodes_done, st->n, c->path, cov_config_drones_at(c, st->episodes_done),
                      st->episodes_done, c->change_episode);
        goto done;
    }
    const int len = cov_agent_theta_len(a);
    cov_ckpt_params want;
    cov_ckpt_params_of(c, &want);
    if (cov_ckpt_method_check(path, &st->params, &want, e))
        goto done;
    if (st->theta_len != len) {
        cov_error_set(e, "%s: %d theta entries per drone, expected %d", path, st->theta_len,
                      len);
        goto done;
    }
    if (!learn) { /* greedy runs do not learn: only the world must agree */
        cov_ckpt_params p = st->params;
        p.gamma = want.gamma;
        p.alpha = want.alpha;
        p.eps_max = want.eps_max;
        p.eps_min = want.eps_min;
        p.eps_decay = want.eps_decay;
        p.shaping = want.shaping;
        p.reward = want.reward;
        memcpy(p.imp, want.imp, sizeof p.imp);
        if ((p.imp_flags & COV_CKPT_IMP_RANDOM) && !(want.imp_flags & COV_CKPT_IMP_RANDOM)) {
            /* trained on random fields, evaluated on a field it never saw
             * (zero-shot): any field of its grid and team; the drones start
             * every greedy episode with an empty map, as in training */
            for (int k = 0; k < 2; k++)
                p.field_crc[k] = want.field_crc[k];
            p.change_episode = want.change_episode;
            p.fov_deg[1] = want.fov_deg[1];
            p.imp_flags &= ~COV_CKPT_IMP_RANDOM;
            if (!a->p.field_random) {
                /* (a new workspace: random fields may need more of it) */
                cov_agent_params q = a->p;
                q.field_random = 1;
                cov_agent_free(a);
                if (cov_agent_new(a, &q) != COV_AGENT_OK) {
                    cov_error_fail(e, "%s: internal error: the agent of a zero-shot "
                                   "evaluation", path);
                    goto done;
                }
            }
        }
        st->params = p;
    }
    if (cov_ckpt_params_check(path, &st->params, &want, e))
        goto done;
    cov_agent_learning l = {st->steps, st->shared, st->lp_solves, 0, (uint64_t)st->episodes_done};
    const cov_real *th[COV_MAX_DRONES] = {0};
    for (int j = 0; j < st->n; j++)
        th[j] = tmp[j];
    if (cov_agent_restore(a, &l, th) != COV_AGENT_OK) {
        cov_error_set(e, "%s: the learning state is not valid (a theta entry is not finite, "
                      "or the stream is corrupt)", path);
        goto done;
    }
    rc = 0;
done:
    free(buf);
    return rc;
}

int cov_save_agent_ckpt(const char *path, const cov_config *c, const cov_agent *a,
                        int episodes_done, const cov_rng *starts, uint64_t seed, cov_error *e)
{
    cov_ckpt_state st;
    memset(&st, 0, sizeof st);
    st.n = a->p.n; /* the team of the next episode */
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
    for (int j = 0; j < a->p.n; j++)
        th[j] = cov_agent_theta(a, j);
    return cov_ckpt_write(path, &st, th, e);
}

void cov_layout_of(const cov_config *c, cov_agent_layout *L)
{
    memset(L, 0, sizeof *L);
    if (c->method != COV_METHOD_IMPROVED)
        return;
    cov_agent a;
    cov_agent_params p;
    cov_agent_params_from(c, 0, &p);
    if (cov_agent_new(&a, &p) != COV_AGENT_OK)
        return;
    cov_agent_layout_of(&a, L);
    cov_agent_free(&a);
}

static void tiling_name(const cov_agent_layout *L, int l, char *buf, size_t size)
{
    snprintf(buf, size, "%d x %d%s", L->block[l], L->block[l], L->shifted[l] ? " shifted" : "");
}

void cov_layout_summary(FILE *f, const cov_agent_layout *layout)
{
    const cov_agent_layout L = *layout;
    if (L.tilings == 0)
        return;
    int kept = 0;
    for (int l = 0; l < L.tilings; l++)
        kept += L.pair_kept[l];
    fprintf(f, "improved_tilings: %d\n", L.tilings);
    fprintf(f, "improved_pair_cells_kept: %d of %d\n", kept, L.tilings);
    fprintf(f, "improved_pair_cells_left_out:");
    if (L.pair_dropped == 0)
        fprintf(f, " none");
    for (int l = 0, k = 0; l < L.tilings; l++) {
        if (L.pair_kept[l] || L.pair_entries[l] == 0)
            continue;
        char t[48];
        tiling_name(&L, l, t, sizeof t);
        fprintf(f, "%s %s (%llu entries)", k++ ? "," : "", t,
                (unsigned long long)L.pair_entries[l]);
    }
    if (L.pair_dropped)
        fprintf(f, "; over COV_IMP_PCELL_MAX = %llu", (unsigned long long)COV_IMP_PCELL_MAX);
    fprintf(f, "\n");
    if (L.far_pair_cells)
        fprintf(f, "improved_pair_cells_reach: +-%d cells (a team over %d drones)\n", COV_REL_MAX,
                COV_IMP_ALLPAIRS_MAX);
}

void cov_layout_note(const char *prog, const cov_config *c, const cov_agent_layout *layout)
{
    const cov_agent_layout L = *layout;
    if (L.pair_dropped == 0)
        return;
    fprintf(stderr, "%s: note: %s: the pairs' joint-cell tables of %d of %d tilings do not fit "
            "COV_IMP_PCELL_MAX = %llu entries and are left out (the summary names them)\n",
            prog, c->path, L.pair_dropped, L.tilings, (unsigned long long)COV_IMP_PCELL_MAX);
}

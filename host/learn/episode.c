/* Pieces of Algorithm 1's host side shared by covtrain and the LCM nodes. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cov/learn.h"
#include "cov/ckpt.h"
#include "cov/version.h"
#include "cov_episode_t.h"
#include "cov_eval_t.h"
#include "cov_run_t.h"

void cov_agent_params_from(const cov_config *c, int id, cov_agent_params *p)
{
    memset(p, 0, sizeof *p);
    p->id = id;
    p->n = c->drones;
    p->nx = c->nx;
    p->ny = c->ny;
    p->nz = c->nz;
    p->gamma = c->gamma;
    p->alpha = c->alpha;
    p->eps_max = c->eps_max;
    p->eps_min = c->eps_min;
    p->eps_decay = c->eps_decay;
    p->shared_seed = c->seed;
    cov_lp_default_options(&p->lp);
}

/* Drone i's shaping potential: its own field cells minus the cells of its
 * footprint that another drone also sees, scaled to [-shaping, shaping]. */
static void potentials(const cov_config *c, const cov_world *w, const cov_state *s, double phi[])
{
    int f[COV_MAX_DRONES], o[COV_MAX_DRONES];
    cov_drone_terms(w, s, f, o);
    for (int i = 0; i < w->n; i++)
        phi[i] = c->shaping * (double)(f[i] - o[i]) / (double)w->foi_cells;
}

void cov_rewards(const cov_config *c, const cov_world *w, const cov_state *s,
                 const cov_state *s2, int success, double r[])
{
    double phi[COV_MAX_DRONES], phi2[COV_MAX_DRONES];
    if (c->reward == COV_REWARD_SHAPED) {
        potentials(c, w, s, phi);
        potentials(c, w, s2, phi2);
    }
    for (int i = 0; i < w->n; i++) {
        r[i] = success ? COV_REWARD_SUCCESS : 0.0;
        /* potential-based (Ng, Harada and Russell 1999): gamma phi(s') -
         * phi(s), with phi = 0 after the terminal success, so the optimal
         * policies are those of Eq. 1 while every step carries information */
        if (c->reward == COV_REWARD_SHAPED)
            r[i] += (success ? 0.0 : c->gamma * phi2[i]) - phi[i];
    }
}

int cov_team_step_run(const cov_config *c, const cov_world *w, cov_agent *team,
                      const cov_state *s, cov_team_step *out, cov_error *e)
{
    const int n = w->n;
    out->eps = cov_agent_epsilon(&team[0]);
    for (int i = 0; i < n; i++) {
        cov_decision di;
        cov_agent_decide(&team[i], s, out->eps, &team[i].shared, &di);
        if (i == 0) {
            out->d = di;
        } else if (di.joint != out->d.joint || team[i].shared.state != team[0].shared.state) {
            cov_error_set(e, "internal error: drone %d chose joint action %d, drone 0 chose %d "
                          "at step %llu (replicas diverged)", i, di.joint, out->d.joint,
                          (unsigned long long)team[0].steps);
            return -1;
        }
    }
    uint8_t act[COV_MAX_DRONES];
    cov_joint_decode(n, out->d.joint, act);
    out->s2 = *s;
    cov_step(w, &out->s2, act);
    out->success = cov_is_success(w, &out->s2);
    cov_rewards(c, w, s, &out->s2, out->success, out->r);
    /* every drone's TD error from its own theta before any update ... */
    for (int i = 0; i < n; i++)
        out->delta[i] = cov_agent_td_error(&team[i], s, out->d.joint, out->r[i], &out->s2,
                                           out->success);
    /* ... then every drone applies every reported error to its copies */
    for (int i = 0; i < n; i++) {
        for (int j = 0; j < n; j++)
            cov_agent_apply_td(&team[i], j, s, out->d.joint, out->delta[j]);
        cov_agent_end_step(&team[i]);
    }
    return 0;
}

int cov_greedy_episode(cov_agent *a, const cov_world *w, cov_state *s, cov_rng *rng,
                       int max_steps)
{
    uint32_t lp = a->lp_solves, lpf = a->lp_failures;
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
    a->lp_solves = lp;
    a->lp_failures = lpf;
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

static int cmp_double(const void *x, const void *y)
{
    double a = *(const double *)x, b = *(const double *)y;
    return (a > b) - (a < b);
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
        qsort(ratios, (size_t)known, sizeof *ratios, cmp_double);
        median = known % 2 ? ratios[known / 2]
                           : 0.5 * (ratios[known / 2 - 1] + ratios[known / 2]);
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
    m.epsilon = cov_epsilon_at(&p, ep->total_steps);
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

/* A string of the run message must not hold control characters (the INI
 * text its line breaks): readers refuse them. */
static int plain_text(const cov_config *c, const char *what, const char *s, int lines,
                      cov_error *e)
{
    for (size_t i = 0; s[i]; i++) {
        unsigned char ch = (unsigned char)s[i];
        if ((ch < 0x20 && !(lines && ch == '\n')) || ch == 0x7f) {
            cov_error_set(e, "%s: COV_RUN: %s holds a control character (byte 0x%02x at "
                          "offset %zu): cannot describe the run", c->path, what, ch, i);
            return -1;
        }
    }
    return 0;
}

int cov_emit_run(cov_sink *k, const cov_config *c, const cov_run_info *info, cov_error *e)
{
    cov_run_info fresh = {"train", NULL, 0, 0, 0, c->seed};
    if (!info)
        info = &fresh;
    const int phases = c->change_episode >= 0 ? 2 : 1;
    int rc = -1;
    cov_world *w = malloc(sizeof *w);
    char *ini = NULL;
    unsigned char *buf = NULL;
    if (!w) {
        cov_error_set(e, "%s: COV_RUN: out of memory", c->path);
        return -1;
    }
    int8_t cells[2][COV_MAX_X][COV_MAX_Y];
    int8_t *rows[2][COV_MAX_X];
    int8_t **planes[2];
    int32_t halves[2][COV_MAX_Z];
    int32_t *hp[2];
    char *names[2], *paths[2];
    double fov[2];
    int32_t foi_cells[2];
    for (int p = 0; p < phases; p++) {
        /* the world as the simulator core builds it: its footprints, not a copy of the rule */
        if (cov_config_world(c, p, w, e))
            goto done;
        const cov_field *f = &c->phase[p].field;
        for (int x = 0; x < c->nx; x++) {
            for (int y = 0; y < c->ny; y++)
                cells[p][x][y] = f->cell[x * c->ny + y] ? 1 : 0;
            rows[p][x] = cells[p][x];
        }
        planes[p] = rows[p];
        for (int z = 0; z < c->nz; z++)
            halves[p][z] = w->half[z];
        hp[p] = halves[p];
        names[p] = (char *)(uintptr_t)f->name;
        paths[p] = (char *)(uintptr_t)f->path;
        fov[p] = w->fov_deg;
        foi_cells[p] = w->foi_cells;
        if (plain_text(c, p ? "[change] field" : "[world] field", f->path, 0, e))
            goto done;
    }
    int len = cov_config_ini(c, NULL, 0);
    ini = malloc((size_t)len + 1);
    if (!ini) {
        cov_error_set(e, "%s: COV_RUN: out of memory", c->path);
        goto done;
    }
    cov_config_ini(c, ini, (size_t)len + 1);
    char *ov[COV_OVERRIDES_MAX];
    for (int i = 0; i < c->overrides.n; i++) {
        ov[i] = (char *)(uintptr_t)c->overrides.item[i];
        if (plain_text(c, "a command-line override", ov[i], 0, e))
            goto done;
    }
    const char *ckpt = info->checkpoint ? info->checkpoint : "";
    if (plain_text(c, "the configuration's path", c->path, 0, e) ||
        plain_text(c, "[experiment] name", c->name, 0, e) ||
        plain_text(c, "the checkpoint's path", ckpt, 0, e) ||
        plain_text(c, "the configuration", ini, 1, e))
        goto done;

    cov_run_t m;
    memset(&m, 0, sizeof m);
    m.utime = 0;
    m.episode = info->first_episode;
    m.step = 0;
    m.sender = -1;
    m.seq = 0;
    m.format = 1;
    m.version = (char *)(uintptr_t)COV_VERSION;
    m.commit = (char *)(uintptr_t)COV_GIT_COMMIT;
    m.kind = (char *)(uintptr_t)info->kind;
    m.checkpoint = (char *)(uintptr_t)ckpt;
    m.trained_episodes = info->trained_episodes;
    m.eval_episodes = info->eval_episodes;
    m.name = (char *)(uintptr_t)c->name;
    m.config_path = (char *)(uintptr_t)c->path;
    m.n_overrides = (int16_t)c->overrides.n;
    m.overrides = ov;
    m.config_ini = ini;
    m.seed = (int64_t)info->seed;
    m.nx = (int16_t)c->nx;
    m.ny = (int16_t)c->ny;
    m.nz = (int16_t)c->nz;
    m.drones = (int16_t)c->drones;
    m.max_steps = c->max_steps;
    m.episodes = c->episodes;
    m.change_episode = c->change_episode;
    m.reward = (char *)(uintptr_t)(c->reward == COV_REWARD_SHAPED ? "shaped" : "global");
    m.shaping = c->shaping;
    m.eval_every = c->eval_every;
    m.eval_starts = c->eval_starts;
    m.eval_max_steps = c->eval_max_steps;
    m.eval_seed = (int64_t)c->eval_seed;
    m.n_phases = (int8_t)phases;
    m.field_name = names;
    m.field_path = paths;
    m.fov_deg = fov;
    m.foi_cells = foi_cells;
    m.field = planes;
    m.half = hp;
    m.crc = 0;
    int size = cov_run_t_encoded_size(&m);
    if (size > COV_RUN_MAX_BYTES) {
        cov_error_set(e, "%s: COV_RUN: the run's description takes %d bytes, more than %d "
                      "(paths or overrides too long)", c->path, size, COV_RUN_MAX_BYTES);
        goto done;
    }
    buf = malloc((size_t)size);
    if (!buf || cov_run_t_encode(buf, 0, size, &m) != size) {
        cov_error_set(e, "%s: cannot encode cov.run_t", c->path);
        goto done;
    }
    /* the CRC of every byte before it, then encoded again in place */
    uint32_t crc = cov_crc32(0, buf, (size_t)size - 4);
    m.crc = crc <= INT32_MAX ? (int32_t)crc : -(int32_t)~crc - 1;
    if (cov_run_t_encode(buf, 0, size, &m) != size) {
        cov_error_set(e, "%s: cannot encode cov.run_t", c->path);
        goto done;
    }
    rc = k->fn(k->ctx, "COV_RUN", m.utime, buf, size, e);
done:
    free(buf);
    free(ini);
    free(w);
    return rc;
}

void cov_starts_after(const cov_config *c, cov_world *const world[2], int episodes,
                      cov_rng *r)
{
    cov_rng_seed(r, c->seed, COV_STREAM_STARTS);
    for (int ep = 0; ep < episodes; ep++) {
        cov_state s;
        cov_reset(world[cov_config_phase_at(c, ep)], &s, r);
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
    st.steps = a->steps;
    st.seed = seed;
    st.shared = a->shared;
    st.starts = *starts;
    st.lp_solves = a->lp_solves;
    cov_ckpt_params_of(c, &st.params);
    const cov_real *th[COV_MAX_DRONES];
    for (int j = 0; j < c->drones; j++)
        th[j] = a->theta[j];
    return cov_ckpt_write(path, &st, th, e);
}

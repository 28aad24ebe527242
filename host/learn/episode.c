/* Pieces of Algorithm 1's host side shared by covtrain and the LCM nodes. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cov/learn.h"
#include "cov/ckpt.h"
#include "cov/metrics.h"
#include "cov/seal.h"
#include "cov/team.h"
#include "cov/version.h"
#include "cov_episode_t.h"
#include "cov_eval_t.h"
#include "cov_run_t.h"

int cov_phases_init(cov_phases *P, const cov_config *c, int with_oracle, cov_error *e)
{
    return cov_phases_init_cache(P, c, with_oracle, NULL, NULL, e);
}

int cov_phases_init_cache(cov_phases *P, const cov_config *c, int with_oracle,
                          const char *cache_dir, int *cached, cov_error *e)
{
    memset(P, 0, sizeof *P);
    if (cached)
        *cached = 0;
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
        int got = 0;
        if (cov_optimal_init_cached(&P->opt[p], P->world[p], cache_dir, &got, e))
            return -1;
        if (cached)
            *cached += got;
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
    return cov_episodes_init_cache(E, c, NULL, NULL, e);
}

int cov_episodes_init_cache(cov_episodes *E, const cov_config *c, const char *cache_dir,
                            int *cached, cov_error *e)
{
    memset(E, 0, sizeof *E);
    E->c = c;
    cov_rng_seed(&E->starts, c->seed, COV_STREAM_STARTS);
    return cov_phases_init_cache(&E->P, c, 1, cache_dir, cached, e);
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
    E->lp_fail = 0;
    E->decided = 0;
    return 0;
}

void cov_episodes_step(cov_episodes *E, int joint, int used_lp, int lp_status)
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
    E->lp_fail += (uint32_t)(used_lp != 0 && lp_status != COV_LP_OPTIMAL);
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
    info->lp_failures = E->lp_fail;
    info->start = E->start;
    info->final = E->s;
    E->ep++;
}

/* The camera images of s in world w, when the agent maps the field. */
static void images(const cov_agent *a, const cov_world *w, const cov_state *s, cov_bits *seen)
{
    memset(seen, 0, sizeof *seen);
    if (a->view)
        cov_seen_foi(w, s, seen);
}

void cov_agent_see(cov_agent *a, const cov_world *w, const cov_state *s)
{
    cov_bits seen;
    images(a, w, s, &seen);
    cov_team_see(a, w->half, s, seen.w);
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
            cov_error_set(e, "internal error: drone %d chose joint action %d, drone 0 chose %d "
                          "at step %llu (replicas diverged)", i, oi.d.joint, o->d.joint,
                          (unsigned long long)team[0].steps);
            return -1;
        }
    }
    return 0;
}

int cov_team_step_run(cov_episodes *E, cov_agent *team, cov_team_step *out, cov_error *e)
{
    const int n = E->w->n, m = E->team > 0 && E->team < n ? E->team : n;
    cov_bits seen;
    cov_team_in in;
    cov_team_out o;
    memset(&in, 0, sizeof in);
    in.half = E->w->half;
    in.seen = seen.w;
    if (!E->decided) {
        /* the episode's first state: the decision */
        images(&team[0], E->w, &E->s, &seen);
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
    images(&team[0], E->w, &E->s, &seen);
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
    cov_error_set(e, "learning diverged: drone %d's TD error is not finite at episode %d step "
                  "%d (lower learning.alpha or learning.shaping)", drone, episode, step);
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

static int same_state(int n, const cov_state *u, const cov_state *v)
{
    for (int d = 0; d < n; d++)
        if (u->p[d].x != v->p[d].x || u->p[d].y != v->p[d].y || u->p[d].z != v->p[d].z)
            return 0;
    return 1;
}

int cov_greedy_episode(cov_agent *a, const cov_world *w, cov_state *s, cov_rng *rng,
                       int max_steps)
{
    cov_agent_learning before;
    cov_agent_get_learning(a, &before);
    cov_agent_set_camera(a, w->half);
    int steps = -1;
    /* A greedy episode caught in a cycle: theta does not change, so from a
     * state it has been in, with every decision since then forced (one
     * candidate, no LP: each drew exactly the one uniform of the epsilon
     * test and chose without the stream), it goes round the same cycle
     * until max_steps. Brent's search finds the cycle (a state kept at
     * steps 1, 2, 4, 8, ...); the whole laps left are skipped with their
     * draws, and the rest is played, so the final state, the result and
     * the stream are those of the full episode. */
    cov_state kept = *s;
    int kept_at = 0, lap = 1, forced = 1, skipped = 0;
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
        if (skipped)
            continue;
        forced &= d.ties <= 1 && !d.used_lp && !d.explored;
        if (forced && same_state(w->n, s, &kept)) {
            const int len = k - kept_at, laps = (max_steps - k) / len;
            for (long i = 0; i < (long)laps * len; i++)
                (void)cov_rng_uniform(rng);
            k += laps * len;
            skipped = 1;
        } else if (k - kept_at == lap) {
            kept = *s;
            kept_at = k;
            lap *= 2;
            forced = 1;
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

int cov_greedy_runs(const cov_config *c, cov_agent *a, const cov_world *w, cov_optimal *opt,
                    int count, int max_steps, cov_greedy_fn fn, void *ctx, cov_eval_result *r,
                    cov_error *e)
{
    cov_rng rng;
    cov_rng_seed(&rng, c->eval_seed, COV_STREAM_EVAL);
    double *ratios = malloc((size_t)(count > 0 ? count : 1) * sizeof *ratios);
    if (!ratios) {
        cov_error_set(e, "out of memory");
        return -1;
    }
    int succ = 0, known = 0, rc = 0;
    for (int k = 0; k < count; k++) {
        cov_state s, start;
        cov_reset(w, &s, &rng);
        start = s;
        int best = cov_optimal_of(opt, &s);
        int steps = cov_greedy_episode(a, w, &s, &rng, max_steps);
        if (steps > 0) {
            succ++;
            if (best > 0)
                ratios[known++] = (double)steps / best;
        }
        if (fn && (rc = fn(ctx, k, &start, &s, steps, best, e)) != 0)
            break;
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
    r->rate = count > 0 ? (double)succ / count : 0.0;
    r->mean_ratio = mean;
    r->median_ratio = median;
    return rc ? -1 : 0;
}

int cov_evaluate(const cov_config *c, cov_agent *a, const cov_world *w, cov_optimal *opt,
                 cov_eval_result *r, cov_error *e)
{
    return cov_greedy_runs(c, a, w, opt, c->eval_starts, c->eval_max_steps, NULL, NULL, r, e);
}

/* A summary encoded into buf (len bytes; the encoder returned got): sealed
 * with its CRC-32 and emitted; buf is freed. */
static int emit_sealed(cov_sink *k, const char *channel, const char *type, int64_t utime,
                       unsigned char *buf, int len, int got, cov_error *e)
{
    int rc = -1;
    if (!buf || got != len) {
        cov_error_set(e, "cannot encode %s", type);
    } else {
        cov_seal(buf, len);
        rc = k->fn(k->ctx, channel, utime, buf, len, e);
    }
    free(buf);
    return rc;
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
    m.run = k->run;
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
    int got = buf ? cov_eval_t_encode(buf, 0, len, &m) : -1;
    return emit_sealed(k, "COV_EVAL", "cov.eval_t", m.utime, buf, len, got, e);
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
    m.run = k->run;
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
    m.lp_failures = (int32_t)ep->lp_failures;
    m.n_drones = (int8_t)n;
    m.start_x = xs[0];
    m.start_y = xs[1];
    m.start_z = xs[2];
    m.final_x = xs[3];
    m.final_y = xs[4];
    m.final_z = xs[5];
    int len = cov_episode_t_encoded_size(&m);
    unsigned char *buf = malloc((size_t)len);
    int got = buf ? cov_episode_t_encode(buf, 0, len, &m) : -1;
    return emit_sealed(k, "COV_EPISODE", "cov.episode_t", m.utime, buf, len, got, e);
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
    m.run = k->run;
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

void cov_starts_after(const cov_config *c, const cov_phases *P, int episodes, cov_rng *r)
{
    cov_rng_seed(r, c->seed, COV_STREAM_STARTS);
    for (int ep = 0; ep < episodes; ep++) {
        cov_state s;
        cov_reset(P->world[cov_config_phase_at(c, ep)], &s, r);
    }
}

int cov_ckpt_load_agent(const char *path, const cov_config *c, cov_agent *a, int learn,
                        cov_ckpt_state *st, cov_error *e)
{
    const int len = cov_agent_theta_len(a);
    cov_real *buf = malloc((size_t)COV_MAX_DRONES * COV_THETA_MAX * sizeof(cov_real));
    if (!buf) {
        cov_error_set(e, "%s: out of memory", path);
        return -1;
    }
    cov_real *tmp[COV_MAX_DRONES];
    for (int j = 0; j < COV_MAX_DRONES; j++)
        tmp[j] = buf + (size_t)j * COV_THETA_MAX;
    int rc = -1;
    if (cov_ckpt_read(path, st, tmp, e))
        goto done;
    if (st->n != c->drones || st->nx != c->nx || st->ny != c->ny || st->nz != c->nz) {
        cov_error_set(e, "%s: checkpoint is for %d drones on %d x %d x %d; the configuration "
                      "%s has %d drones on %d x %d x %d", path, st->n, st->nx, st->ny, st->nz,
                      c->path, c->drones, c->nx, c->ny, c->nz);
        goto done;
    }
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
        st->params = p;
    }
    if (cov_ckpt_params_check(path, &st->params, &want, e))
        goto done;
    cov_agent_learning l = {st->steps, st->shared, st->lp_solves, 0, (uint64_t)st->episodes_done};
    const cov_real *th[COV_MAX_DRONES] = {0};
    for (int j = 0; j < c->drones; j++)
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

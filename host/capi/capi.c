/* The flat C API of cov/capi.h: thin wrappers that convert between plain
 * arrays and the cores' structs, and never add behaviour of their own (the
 * worlds, starts, steps, rewards and decisions are the cores'). */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cov/capi.h"
#include "cov/agent.h"
#include "cov/ckpt.h"
#include "cov/config.h"
#include "cov/learn.h"
#include "cov/optimal.h"
#include "cov/team.h"
#include "cov/sim.h"

struct covpy_env {
    cov_config c;
    cov_phases P;
    int oracle;
};

struct covpy_agent {
    const covpy_env *env;
    cov_agent a;
};

static void put_err(char *err, size_t errlen, const char *msg)
{
    if (err && errlen > 0)
        snprintf(err, errlen, "%s", msg);
}

static void put_errf(char *err, size_t errlen, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

static void put_errf(char *err, size_t errlen, const char *fmt, ...)
{
    if (!err || errlen == 0)
        return;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err, errlen, fmt, ap);
    va_end(ap);
}

int covpy_abi(void)
{
    return COVPY_ABI;
}

const char *covpy_version(void)
{
    return COVPY_VERSION;
}

int covpy_real_size(void)
{
    return (int)sizeof(cov_real);
}

void covpy_maxima(int32_t out[5])
{
    out[0] = COV_MAX_X;
    out[1] = COV_MAX_Y;
    out[2] = COV_MAX_Z;
    out[3] = COV_MAX_DRONES;
    out[4] = COV_THETA_MAX;
}

size_t covpy_info_size(void)
{
    return sizeof(covpy_info);
}

size_t covpy_ckpt_info_size(void)
{
    return sizeof(covpy_ckpt_info);
}

/* ---- PCG32 ---- */

static cov_rng rng_in(const uint64_t r[2])
{
    cov_rng g = {r[0], r[1]};
    return g;
}

static void rng_out(const cov_rng *g, uint64_t r[2])
{
    r[0] = g->state;
    r[1] = g->inc;
}

void covpy_rng_seed(uint64_t rng[2], uint64_t seed, uint64_t stream)
{
    cov_rng g;
    cov_rng_seed(&g, seed, stream);
    rng_out(&g, rng);
}

uint32_t covpy_rng_next(uint64_t rng[2])
{
    cov_rng g = rng_in(rng);
    uint32_t v = cov_rng_next(&g);
    rng_out(&g, rng);
    return v;
}

uint32_t covpy_rng_below(uint64_t rng[2], uint32_t bound)
{
    cov_rng g = rng_in(rng);
    uint32_t v = cov_rng_below(&g, bound ? bound : 1u);
    rng_out(&g, rng);
    return v;
}

double covpy_rng_uniform(uint64_t rng[2])
{
    cov_rng g = rng_in(rng);
    double v = cov_rng_uniform(&g);
    rng_out(&g, rng);
    return v;
}

/* ---- states ---- */

static void state_in(const cov_world *w, const uint8_t *b, cov_state *s)
{
    memset(s, 0, sizeof *s);
    for (int i = 0; i < w->n; i++) {
        s->p[i].x = b[3 * i];
        s->p[i].y = b[3 * i + 1];
        s->p[i].z = b[3 * i + 2];
    }
}

static void state_out(const cov_world *w, const cov_state *s, uint8_t *b)
{
    for (int i = 0; i < w->n; i++) {
        b[3 * i] = s->p[i].x;
        b[3 * i + 1] = s->p[i].y;
        b[3 * i + 2] = s->p[i].z;
    }
}

static const cov_world *world_of(const covpy_env *env, int phase)
{
    return env->P.world[phase == 1 && env->P.count == 2 ? 1 : 0];
}

/* ---- the world ---- */

covpy_env *covpy_env_open(const char *path, int nover, const char *const over[], int oracle,
                          char *err, size_t errlen, int *bad_input)
{
    cov_error e;
    memset(&e, 0, sizeof e);
    if (bad_input)
        *bad_input = 1;
    if (!path) {
        put_err(err, errlen, "no configuration file given");
        return NULL;
    }
    covpy_env *env = calloc(1, sizeof *env);
    if (!env) {
        put_err(err, errlen, "out of memory");
        if (bad_input)
            *bad_input = 0;
        return NULL;
    }
    cov_overrides o;
    memset(&o, 0, sizeof o);
    for (int i = 0; i < nover; i++) {
        const char *item = over[i] ? over[i] : "";
        const char *eq = strchr(item, '=');
        char key[256];
        if (!eq || eq == item || (size_t)(eq - item) >= sizeof key) {
            put_errf(err, errlen, "override '%s': expected section.key=value", item);
            free(env);
            return NULL;
        }
        memcpy(key, item, (size_t)(eq - item));
        key[eq - item] = '\0';
        if (cov_overrides_add(&o, key, eq + 1, &e)) {
            put_err(err, errlen, e.msg);
            free(env);
            return NULL;
        }
    }
    if (cov_config_load(&env->c, path, &o, &e)) {
        put_err(err, errlen, e.msg);
        free(env);
        return NULL;
    }
    if (cov_config_team_changes(&env->c)) {
        /* the environment's agents are one team for the whole run */
        put_errf(err, errlen, "%s: [change] drones: a team that changes (%d -> %d drones) is "
                 "played by covtrain and covrun; the environment keeps one team", env->c.path,
                 env->c.phase[0].drones, env->c.phase[1].drones);
        free(env);
        return NULL;
    }
    env->oracle = oracle != 0;
    if (env->c.field_random) { /* its episodes would need a field each: not here yet */
        put_errf(err, errlen, "%s: field = random: not supported by this interface (covtrain, "
                 "covsim and covrun run it)", env->c.path);
        free(env);
        return NULL;
    }
    if (cov_phases_init(&env->P, &env->c, env->oracle, &e)) {
        put_err(err, errlen, e.msg);
        cov_phases_fini(&env->P);
        free(env);
        return NULL;
    }
    if (!env->oracle) { /* the refusal cov_phases_init makes with its oracles */
        for (int p = 0; p < env->P.count; p++) {
            if (cov_any_success(env->P.world[p]) == 0) {
                put_errf(err, errlen, "%s: phase %d: field %s cannot be covered by %d drones "
                         "at %g degrees (no success state exists)", env->c.path, p,
                         env->c.phase[p].field.name, env->c.drones, env->c.phase[p].fov_deg);
                cov_phases_fini(&env->P);
                free(env);
                return NULL;
            }
        }
    }
    if (bad_input)
        *bad_input = 0;
    return env;
}

void covpy_env_close(covpy_env *env)
{
    if (!env)
        return;
    cov_phases_fini(&env->P);
    free(env);
}

void covpy_env_info(const covpy_env *env, covpy_info *out)
{
    const cov_config *c = &env->c;
    memset(out, 0, sizeof *out);
    out->size = (uint32_t)sizeof *out;
    out->nx = c->nx;
    out->ny = c->ny;
    out->nz = c->nz;
    out->drones = c->drones;
    out->max_steps = c->max_steps;
    out->episodes = c->episodes;
    out->change_episode = c->change_episode;
    out->phases = env->P.count;
    out->reward = (int32_t)c->reward;
    out->method = c->method;
    out->eval_every = c->eval_every;
    out->eval_starts = c->eval_starts;
    out->eval_max_steps = c->eval_max_steps;
    out->joint_count = cov_joint_count(c->drones);
    out->oracle = env->oracle;
    out->seed = c->seed;
    out->eval_seed = c->eval_seed;
    out->gamma = c->gamma;
    out->alpha = c->alpha;
    out->eps_max = c->eps_max;
    out->eps_min = c->eps_min;
    out->eps_decay = c->eps_decay;
    out->shaping = c->shaping;
    snprintf(out->name, sizeof out->name, "%s", c->name);
    snprintf(out->path, sizeof out->path, "%s", c->path);
    for (int p = 0; p < 2; p++) {
        const cov_world *w = world_of(env, p);
        out->foi_cells[p] = w->foi_cells;
        out->fov_deg[p] = w->fov_deg;
        int q = p < env->P.count ? p : 0;
        snprintf(out->field_name[p], sizeof out->field_name[p], "%s", c->phase[q].field.name);
        snprintf(out->field_path[p], sizeof out->field_path[p], "%s", c->phase[q].field.path);
    }
}

int covpy_env_ini(const covpy_env *env, char *buf, size_t size)
{
    return cov_config_ini(&env->c, buf, size);
}

void covpy_env_field(const covpy_env *env, int phase, uint8_t *cell)
{
    const cov_world *w = world_of(env, phase);
    for (int x = 0; x < w->nx; x++)
        for (int y = 0; y < w->ny; y++) {
            int b = x * w->ny + y;
            cell[b] = (uint8_t)((w->foi.w[b / 64] >> (b % 64)) & 1u);
        }
}

void covpy_env_half(const covpy_env *env, int phase, int32_t *half)
{
    const cov_world *w = world_of(env, phase);
    for (int z = 0; z < w->nz; z++)
        half[z] = w->half[z];
}

int covpy_phase_at(const covpy_env *env, int episode)
{
    return cov_config_phase_at(&env->c, episode);
}

void covpy_starts_after(const covpy_env *env, uint64_t seed, int episodes, uint64_t rng[2])
{
    cov_rng g;
    cov_rng_seed(&g, seed, COV_STREAM_STARTS);
    for (int ep = 0; ep < episodes; ep++) {
        cov_state s;
        cov_reset(world_of(env, cov_config_phase_at(&env->c, ep)), &s, &g);
    }
    rng_out(&g, rng);
}

int covpy_reset(const covpy_env *env, int phase, uint64_t rng[2], uint8_t *state)
{
    const cov_world *w = world_of(env, phase);
    cov_rng g = rng_in(rng);
    cov_state s;
    int r = cov_reset(w, &s, &g);
    rng_out(&g, rng);
    state_out(w, &s, state);
    return r;
}

int covpy_step(const covpy_env *env, int phase, const uint8_t *state, int joint, int t,
               uint8_t *next, double *reward, int32_t flags[2], char *err, size_t errlen)
{
    const cov_world *w = world_of(env, phase);
    cov_state s;
    state_in(w, state, &s);
    if (cov_state_invalid(w, &s)) {
        put_err(err, errlen, "invalid state: a drone outside the grid or two in one cell");
        return -1;
    }
    if (joint < 0 || joint >= cov_joint_count(w->n)) {
        put_errf(err, errlen, "joint action %lld outside 0 .. %lld", (long long)joint,
                 (long long)(cov_joint_count(w->n) - 1));
        return -1;
    }
    if (t < 0) {
        put_errf(err, errlen, "step %d < 0", t);
        return -1;
    }
    cov_transition tr;
    cov_world_step(w, &s, joint, t, &tr);
    state_out(w, &tr.s2, next);
    for (int i = 0; i < w->n; i++)
        reward[i] = tr.r[i];
    flags[0] = tr.success;
    flags[1] = tr.truncated;
    return 0;
}

int covpy_look(const covpy_env *env, int phase, const uint8_t *state, int32_t out[3])
{
    const cov_world *w = world_of(env, phase);
    cov_state s;
    state_in(w, state, &s);
    if (cov_state_invalid(w, &s))
        return -1;
    cov_view v;
    cov_look(w, &s, &v);
    out[0] = v.coverage;
    out[1] = v.overlap;
    out[2] = v.success;
    return 0;
}

int covpy_footprint(const covpy_env *env, int phase, const uint8_t *state, uint8_t *count)
{
    const cov_world *w = world_of(env, phase);
    cov_state s;
    state_in(w, state, &s);
    if (cov_state_invalid(w, &s))
        return -1;
    memset(count, 0, (size_t)w->nx * (size_t)w->ny);
    for (int i = 0; i < w->n; i++) {
        const cov_bits *fp = &w->fp[cov_pos_index(w, s.p[i])];
        for (int b = 0; b < w->nx * w->ny; b++)
            count[b] = (uint8_t)(count[b] + ((fp->w[b / 64] >> (b % 64)) & 1u));
    }
    return 0;
}

int covpy_optimal(covpy_env *env, int phase, const uint8_t *state)
{
    int p = phase == 1 && env->P.count == 2 ? 1 : 0;
    if (!env->oracle)
        return COV_ORACLE_TOO_LARGE;
    const cov_world *w = world_of(env, p);
    cov_state s;
    state_in(w, state, &s);
    if (cov_state_invalid(w, &s))
        return COV_ORACLE_TOO_LARGE;
    return cov_optimal_of(&env->P.opt[p], &s);
}

int covpy_optimal_is_bound(const covpy_env *env, int phase)
{
    int p = phase == 1 && env->P.count == 2 ? 1 : 0;
    return env->oracle && env->P.opt[p].bound;
}

int covpy_optimal_exact(covpy_env *env, int phase, const uint8_t *state)
{
    int p = phase == 1 && env->P.count == 2 ? 1 : 0;
    if (!env->oracle)
        return COV_ORACLE_TOO_LARGE;
    const cov_world *w = world_of(env, p);
    cov_state s;
    state_in(w, state, &s);
    if (cov_state_invalid(w, &s))
        return COV_ORACLE_TOO_LARGE;
    int exact;
    const int v = cov_optimal_get(&env->P.opt[p], &s, &exact);
    return v < 0 ? v : exact;
}

/* ---- the agent ---- */

covpy_agent *covpy_agent_open(const covpy_env *env, int id, char *err, size_t errlen)
{
    if (id < 0 || id >= env->c.drones) {
        put_errf(err, errlen, "drone %d outside 0 .. %d", id, env->c.drones - 1);
        return NULL;
    }
    covpy_agent *a = calloc(1, sizeof *a);
    if (!a) {
        put_err(err, errlen, "out of memory");
        return NULL;
    }
    a->env = env;
    cov_agent_params p;
    cov_agent_params_from(&env->c, id, &p);
    if (cov_agent_new(&a->a, &p) != COV_AGENT_OK) {
        put_errf(err, errlen, "%s: the agent refused its parameters (method %d on %d x %d x "
                 "%d with %d drones does not fit this build's maxima)", env->c.path,
                 env->c.method, env->c.nx, env->c.ny, env->c.nz, env->c.drones);
        free(a);
        return NULL;
    }
    return a;
}

void covpy_agent_close(covpy_agent *a)
{
    if (a)
        cov_agent_free(&a->a);
    free(a);
}

int covpy_agent_load(covpy_agent *a, const char *path, int learn, covpy_ckpt_info *info,
                     char *err, size_t errlen, int *bad_input)
{
    cov_error e;
    memset(&e, 0, sizeof e);
    cov_ckpt_state st;
    memset(&st, 0, sizeof st);
    if (bad_input)
        *bad_input = 1;
    if (cov_ckpt_load_agent(path, &a->env->c, &a->a, learn, &st, &e)) {
        put_err(err, errlen, e.msg);
        return -1;
    }
    if (bad_input)
        *bad_input = 0;
    if (info) {
        memset(info, 0, sizeof *info);
        info->size = (uint32_t)sizeof *info;
        info->n = st.n;
        info->nx = st.nx;
        info->ny = st.ny;
        info->nz = st.nz;
        info->theta_len = st.theta_len;
        info->episodes_done = st.episodes_done;
        info->lp_solves = st.lp_solves;
        info->steps = st.steps;
        info->seed = st.seed;
        rng_out(&st.shared, info->shared);
        rng_out(&st.starts, info->starts);
    }
    return 0;
}

int covpy_agent_save(const covpy_agent *a, const char *path, int episodes_done,
                     const uint64_t starts[2], uint64_t seed, char *err, size_t errlen)
{
    cov_error e;
    memset(&e, 0, sizeof e);
    cov_rng g = rng_in(starts);
    if (cov_save_agent_ckpt(path, &a->env->c, &a->a, episodes_done, &g, seed, &e)) {
        put_err(err, errlen, e.msg);
        return -1;
    }
    return 0;
}

int covpy_agent_theta_len(const covpy_agent *a)
{
    return cov_agent_theta_len(&a->a);
}

void covpy_agent_theta(const covpy_agent *a, int j, double *out)
{
    const cov_real *th = cov_agent_theta(&a->a, j);
    int len = cov_agent_theta_len(&a->a);
    for (int k = 0; k < len; k++)
        out[k] = (double)th[k];
}

int covpy_agent_q(const covpy_agent *a, int j, const uint8_t *state, double *q)
{
    const cov_world *w = world_of(a->env, 0);
    cov_state s;
    state_in(w, state, &s);
    if (j < 0 || j >= w->n || cov_state_invalid(w, &s))
        return -1;
    for (int A = 0; A < a->a.nj; A++)
        q[A] = (double)cov_agent_q(&a->a, j, &s, A);
    return 0;
}

double covpy_agent_epsilon(const covpy_agent *a)
{
    return cov_agent_epsilon(&a->a);
}

void covpy_agent_learning(const covpy_agent *a, uint64_t out[6])
{
    cov_agent_learning l;
    cov_agent_get_learning(&a->a, &l);
    out[0] = l.steps;
    out[1] = l.episodes;
    out[2] = l.shared.state;
    out[3] = l.shared.inc;
    out[4] = l.lp_solves;
    out[5] = l.lp_failures;
}

int covpy_agent_decide(covpy_agent *a, const uint8_t *state, double eps, uint64_t rng[2],
                       int32_t out[5])
{
    const cov_world *w = world_of(a->env, 0);
    cov_state s;
    state_in(w, state, &s);
    if (cov_state_invalid(w, &s))
        return -1;
    cov_decision d;
    if (rng) {
        cov_rng g = rng_in(rng);
        cov_agent_decide(&a->a, &s, eps, &g, &d);
        rng_out(&g, rng);
    } else {
        cov_agent_decide(&a->a, &s, eps, &a->a.shared, &d);
    }
    out[0] = d.joint;
    out[1] = d.explored;
    out[2] = d.used_lp;
    out[3] = d.lp_status;
    out[4] = d.ties;
    return 0;
}

int covpy_agent_learn(covpy_agent *a, const uint8_t *state, int joint, const double *reward,
                      const uint8_t *next, int terminal, double *delta, char *err,
                      size_t errlen)
{
    const cov_world *w = world_of(a->env, 0);
    cov_state s, s2;
    state_in(w, state, &s);
    state_in(w, next, &s2);
    if (cov_state_invalid(w, &s) || cov_state_invalid(w, &s2)) {
        put_err(err, errlen, "invalid state: a drone outside the grid or two in one cell");
        return -1;
    }
    if (joint < 0 || joint >= a->a.nj) {
        put_errf(err, errlen, "joint action %lld outside 0 .. %lld", (long long)joint,
                 (long long)(a->a.nj - 1));
        return -1;
    }
    double r[COV_MAX_DRONES], dl[COV_MAX_DRONES];
    for (int i = 0; i < w->n; i++)
        r[i] = reward[i];
    int bad = -1;
    if (cov_team_learn(&a->a, &s, joint, r, &s2, terminal != 0, dl, &bad)) {
        cov_error e;
        memset(&e, 0, sizeof e);
        uint64_t k[6];
        covpy_agent_learning(a, k);
        cov_td_fault(&e, bad, (int)k[1], (int)(k[0] & 0x7fffffff));
        put_err(err, errlen, e.msg);
        return -1;
    }
    if (delta)
        for (int i = 0; i < w->n; i++)
            delta[i] = dl[i];
    return 0;
}

void covpy_agent_end_episode(covpy_agent *a)
{
    cov_agent_end_episode(&a->a);
}

int covpy_agent_see(covpy_agent *a, int phase, const uint8_t *state)
{
    if (phase < 0 || phase > 1)
        return -1;
    const cov_world *w = world_of(a->env, phase);
    cov_state s;
    state_in(w, state, &s);
    if (cov_state_invalid(w, &s))
        return -1;
    cov_agent_see(&a->a, w, &s);
    return 0;
}

int covpy_agent_hold(covpy_agent *a, const uint8_t *state, int joint)
{
    const cov_world *w = world_of(a->env, 0);
    cov_state s;
    state_in(w, state, &s);
    if (cov_state_invalid(w, &s) || joint < 0 || joint >= a->a.nj)
        return -1;
    cov_agent_hold(&a->a, &s, joint);
    return 0;
}

/* ==== Additions for the Python environment (tools/covswarm) ====
 * Built on the simulator core alone (cov/sim.h) and the helpers above;
 * nothing above this block is changed by them. */

int covpy_ext(void)
{
    return COVPY_EXT;
}

int covpy_action_mask(const covpy_env *env, int phase, const uint8_t *state, uint8_t *mask)
{
    const cov_world *w = world_of(env, phase);
    cov_state s;
    state_in(w, state, &s);
    if (cov_state_invalid(w, &s))
        return -1;
    int stuck = 0;
    for (int i = 0; i < w->n; i++) {
        int any = 0;
        int before = cov_joint_count(i); /* the choices of drones 0 .. i-1 */
        for (int a = 0; a < COV_NUM_ACTIONS; a++) {
            int moves = 0;
            for (int c = 0; c < before && !moves; c++) {
                uint8_t act[COV_MAX_DRONES];
                memset(act, a, sizeof act); /* drones after i: move after it */
                cov_joint_decode(i, c, act);
                act[i] = (uint8_t)a;
                cov_state t = s;
                cov_step(w, &t, act);
                moves = t.p[i].x != s.p[i].x || t.p[i].y != s.p[i].y || t.p[i].z != s.p[i].z;
            }
            mask[COV_NUM_ACTIONS * i + a] = (uint8_t)moves;
            any |= moves;
        }
        stuck += !any;
    }
    return stuck;
}

int covpy_drone_footprint(const covpy_env *env, int phase, const uint8_t *state, int drone,
                          uint8_t *cell)
{
    const cov_world *w = world_of(env, phase);
    cov_state s;
    state_in(w, state, &s);
    if (cov_state_invalid(w, &s) || drone < 0 || drone >= w->n)
        return -1;
    const cov_bits *fp = &w->fp[cov_pos_index(w, s.p[drone])];
    for (int b = 0; b < w->nx * w->ny; b++)
        cell[b] = (uint8_t)((fp->w[b / 64] >> (b % 64)) & 1u);
    return 0;
}

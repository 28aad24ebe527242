/* The world side of a run, as the in-process trainer and the simulator node
 * both play it (cov/learn.h): the worlds of its phases and their oracles,
 * the start stream, the episode under way. */
#include <stdlib.h>
#include <string.h>

#include "cov/crc32.h"
#include "cov/learn.h"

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
    P->with_oracle = with_oracle;
    for (int p = 0; p < 2; p++) {
        P->world[p] = malloc(sizeof(cov_world));
        P->opt[p].status = COV_ORACLE_TOO_LARGE;
        if (!P->world[p]) {
            cov_error_fail(e, "out of memory");
            return -1;
        }
    }
    for (int p = 0; p < 2; p++) {
        int q = p < P->count ? p : 0;
        if (cov_config_world(c, q, P->world[p], e))
            return -1;
        /* a random field's oracle follows each episode's field */
        if (p >= P->count || !with_oracle || c->phase[p].random)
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

/* The tables of the last fields of a random phase, direct-mapped by the
 * field's CRC: at most COV_FIELD_CACHE_SLOTS and COV_FIELD_CACHE_BYTES.
 * Only speed: a table found is the one cov_optimal_init_field would build. */
#define COV_FIELD_CACHE_SLOTS 1024
#define COV_FIELD_CACHE_BYTES (32u << 20)
typedef struct cov_field_cache {
    uint64_t nstates;
    int slots;
    int used[COV_FIELD_CACHE_SLOTS];
    int status[COV_FIELD_CACHE_SLOTS];
    cov_bits foi[COV_FIELD_CACHE_SLOTS];
    int16_t *dist; /* slots x nstates */
} cov_field_cache;

/* P->opt[ph] for the field in P->world[ph] */
static int field_oracle(cov_phases *P, int ph, cov_error *e)
{
    cov_world *w = P->world[ph];
    cov_optimal *o = &P->opt[ph];
    cov_optimal_free(o);
    const uint64_t n = cov_oracle_states(w, COV_OPTIMAL_FIELD_STATES);
    cov_field_cache *fc = P->cache[ph];
    if (n && !fc && n * sizeof(int16_t) * 2 <= COV_FIELD_CACHE_BYTES) {
        fc = calloc(1, sizeof *fc);
        if (fc) {
            fc->nstates = n;
            fc->slots = (int)(COV_FIELD_CACHE_BYTES / (n * sizeof(int16_t)));
            fc->slots = fc->slots < COV_FIELD_CACHE_SLOTS ? fc->slots : COV_FIELD_CACHE_SLOTS;
            fc->dist = malloc((size_t)fc->slots * (size_t)n * sizeof(int16_t));
            if (!fc->dist) {
                free(fc);
                fc = NULL;
            }
        }
        P->cache[ph] = fc;
    }
    const size_t words = (size_t)w->nwords * sizeof(uint64_t);
    int slot = -1;
    if (fc) {
        slot = (int)(cov_crc32(0, w->foi.w, words) % (uint32_t)fc->slots);
        if (fc->used[slot] && !memcmp(fc->foi[slot].w, w->foi.w, words)) {
            memset(o, 0, sizeof *o);
            o->w = w;
            o->mode = COV_OPTIMAL_TABLE;
            o->nstates = n;
            o->dist = malloc((size_t)n * sizeof *o->dist);
            if (!o->dist) {
                cov_error_fail(e, "oracle: out of memory for %llu states", (unsigned long long)n);
                return -1;
            }
            memcpy(o->dist, fc->dist + (size_t)slot * n, (size_t)n * sizeof *o->dist);
            o->status = fc->status[slot];
            return 0;
        }
    }
    if (cov_optimal_init_field(o, w, e))
        return -1;
    if (fc && o->mode == COV_OPTIMAL_TABLE && o->dist && o->nstates == n) {
        memcpy(fc->dist + (size_t)slot * n, o->dist, (size_t)n * sizeof *o->dist);
        fc->foi[slot] = w->foi;
        fc->status[slot] = o->status;
        fc->used[slot] = 1;
    }
    return 0;
}

int cov_phases_draw(cov_phases *P, const cov_config *c, int ph, cov_rng *r, cov_fieldgen_out *f,
                    cov_error *e)
{
    cov_world *w = P->world[ph];
    const cov_fieldgen_status st = cov_fieldgen_draw(w, &c->fields, r, f);
    if (st != COV_FIELDGEN_OK) { /* cov_config_load checked it */
        cov_error_set(e, "%s: [fields]: %s", c->path, cov_fieldgen_status_str(st));
        return -1;
    }
    (void)cov_world_set_foi(w, f->cell);
    if (!P->with_oracle)
        return 0;
    return field_oracle(P, ph, e);
}

uint32_t cov_field_crc(const uint8_t *cell, int nx, int ny)
{
    return cov_crc32(0, cell, (size_t)nx * (size_t)ny);
}

uint32_t cov_world_field_crc(const cov_world *w)
{
    uint8_t cell[COV_GROUND_CELLS_MAX];
    for (int i = 0; i < w->nx * w->ny; i++)
        cell[i] = (uint8_t)(w->foi.w[i >> 6] >> (i & 63) & 1);
    return cov_field_crc(cell, w->nx, w->ny);
}

void cov_phases_fini(cov_phases *P)
{
    for (int p = 0; p < 2; p++) {
        if (P->cache[p])
            free(P->cache[p]->dist);
        free(P->cache[p]);
        P->cache[p] = NULL;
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
    /* a random field: drawn from the start stream before the start */
    if (E->c->phase[E->ph].random &&
        cov_phases_draw(&E->P, E->c, E->ph, &E->starts, &E->field, e))
        return -1;
    if (cov_reset(E->w, &E->s, &E->starts) < 0) {
        cov_error_set(e, "%s: every start is already a success state: nothing to learn",
                      E->c->path);
        return -1;
    }
    E->start = E->s;
    E->optimal = cov_optimal_get(&E->P.opt[E->ph], &E->s, &E->optimal_exact);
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

void cov_episodes_step(cov_episodes *E, cov_joint joint, int used_lp, int lp_status)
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
    info->optimal_exact = E->optimal_exact;
    info->success = E->success;
    info->reward = E->reward;
    info->total_steps = E->total;
    info->lp_solves = E->lp;
    info->lp_failures = E->lp_fail;
    info->start = E->start;
    info->final = E->s;
    info->field_crc = E->c->phase[E->ph].random ? cov_field_crc(E->field.cell, E->c->nx, E->c->ny)
                                                : 0;
    E->ep++;
}

/* The stream replayed: episodes 0 .. episodes-1's fields (into scratch, a
 * copy of their phase's world) and starts; with f, the field of episode
 * `episodes` too (when its phase's is random). */
static int replay_fn(const cov_config *c, const cov_phases *P, int episodes, cov_rng *r,
                     cov_fieldgen_out *f, cov_field_fn fn, void *ctx);

static int replay(const cov_config *c, const cov_phases *P, int episodes, cov_rng *r,
                  cov_fieldgen_out *f)
{
    return replay_fn(c, P, episodes, r, f, NULL, NULL);
}

int cov_fields_each(const cov_config *c, const cov_phases *P, int episodes, cov_field_fn fn,
                    void *ctx)
{
    cov_rng r;
    return replay_fn(c, P, episodes, &r, NULL, fn, ctx);
}

static int replay_fn(const cov_config *c, const cov_phases *P, int episodes, cov_rng *r,
                     cov_fieldgen_out *f, cov_field_fn fn, void *ctx)
{
    cov_rng_seed(r, c->seed, COV_STREAM_STARTS);
    cov_world *scratch = NULL;
    int copied = -1, rc = 0;
    cov_fieldgen_out g;
    for (int ep = 0; ep <= episodes; ep++) {
        const int ph = cov_config_phase_at(c, ep);
        if (ep == episodes && (!f || !c->phase[ph].random))
            break;
        const cov_world *w = P->world[ph];
        if (c->phase[ph].random) {
            if (!scratch && !(scratch = malloc(sizeof *scratch))) {
                rc = -1;
                break;
            }
            if (copied != ph) {
                *scratch = *P->world[ph];
                copied = ph;
            }
            cov_fieldgen_out *out = ep == episodes ? f : &g;
            if (cov_fieldgen_draw(scratch, &c->fields, r, out) != COV_FIELDGEN_OK) {
                rc = -1;
                break;
            }
            (void)cov_world_set_foi(scratch, out->cell);
            w = scratch;
            if (fn && ep < episodes && (rc = fn(ctx, ep, out)) != 0)
                break;
        }
        if (ep == episodes)
            break;
        cov_state s;
        cov_reset(w, &s, r);
    }
    free(scratch);
    return rc;
}

int cov_starts_after(const cov_config *c, const cov_phases *P, int episodes, cov_rng *r)
{
    return replay(c, P, episodes, r, NULL);
}

int cov_episodes_field_of(cov_episodes *E, int ep, cov_error *e)
{
    const int ph = cov_config_phase_at(E->c, ep);
    if (!E->c->phase[ph].random)
        return 0;
    cov_rng r;
    if (replay(E->c, &E->P, ep, &r, &E->field)) {
        cov_error_fail(e, "%s: out of memory", E->c->path);
        return -1;
    }
    cov_world *w = E->P.world[ph];
    (void)cov_world_set_foi(w, E->field.cell);
    if (!E->P.with_oracle)
        return 0;
    return field_oracle(&E->P, ph, e);
}

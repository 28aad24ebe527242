/* Greedy runs of a trained theta: the evaluation every eval_every episodes
 * (COV_EVAL) and covtrain --eval. */
#include <stdlib.h>
#include <string.h>

#include "cov/learn.h"
#include "cov/metrics.h"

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
    if (!a->p.camera_inferred)
        cov_agent_set_camera(a, w->half);
    /* random fields: the drones do not know this one; they start with an
     * empty map and map it as they go (the map they had is put back after) */
    const int forget = a->view && a->p.field_random;
    /* [improved] recent: the greedy episode's own path, from none (every
     * state looked at: the decisions depend on it; the map and the path
     * they had are put back after) */
    const int path = a->p.method == COV_METHOD_IMPROVED && a->p.recent > 0;
    cov_real kept_map[COV_MAX_X * COV_MAX_Y];
    cov_real kept_path[(COV_RECENT_MAX + 2) * COV_MAX_DRONES];
    (void)cov_agent_path_get(a, kept_path);
    if (forget || path)
        cov_agent_map_get(a, kept_map);
    if (forget)
        cov_agent_forget(a);
    cov_agent_path_clear(a);
    if (forget || path)
        cov_agent_look(a, w, s);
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
        /* a map that changed: the decisions from a state kept before may differ */
        const int mapped = (forget || path) && cov_agent_look(a, w, s);
        if (skipped)
            continue;
        forced &= d.ties <= 1 && !d.used_lp && !d.explored && !mapped;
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
    if (forget || path)
        cov_agent_map_put(a, kept_map);
    cov_agent_path_put(a, path ? kept_path : NULL);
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

/* field = random: the (field, start) pairs of the runs, all drawn first
 * from the evaluation stream (a field, then its start), so that they are
 * the same whatever the greedy episodes draw after them. */
typedef struct pairs {
    cov_bits *field;
    cov_state *start;
    int *best;      /* each pair's optimum (or COV_ORACLE_*) */
} pairs;

/* The optima of the last pairs evaluated: every evaluation of a run draws
 * the same pairs, so their oracles are built once (the key: the world's
 * geometry and every pair's field and start). */
static struct {
    uint64_t key;
    int count;
    int *best;
} pairs_cache;

static uint64_t fnv(uint64_t h, const void *p, size_t n)
{
    const unsigned char *b = p;
    for (size_t k = 0; k < n; k++) {
        h ^= b[k];
        h *= 1099511628211ULL;
    }
    return h;
}

static uint64_t pairs_key(const cov_world *w, const pairs *q, int count)
{
    const int head[5] = {w->n, w->nx, w->ny, w->nz, w->nwords};
    uint64_t h = fnv(1469598103934665603ULL, head, sizeof head);
    h = fnv(h, w->half, sizeof w->half);
    for (int k = 0; k < count; k++) {
        h = fnv(h, q->field[k].w, (size_t)w->nwords * sizeof(uint64_t));
        for (int d = 0; d < w->n; d++)
            h = fnv(h, &q->start[k].p[d], sizeof(cov_pos));
    }
    return h;
}

/* w's field set to pair k's */
static void pair_field(cov_world *w, const pairs *q, int k)
{
    uint8_t cell[COV_GROUND_CELLS_MAX];
    for (int i = 0; i < w->nx * w->ny; i++)
        cell[i] = (uint8_t)(q->field[k].w[i >> 6] >> (i & 63) & 1);
    (void)cov_world_set_foi(w, cell);
}

/* q->best: from the last evaluation's when they are the same pairs */
static int pairs_best(cov_world *w, int count, pairs *q, cov_error *e)
{
    const uint64_t key = pairs_key(w, q, count);
    if (pairs_cache.best && pairs_cache.count == count && pairs_cache.key == key) {
        memcpy(q->best, pairs_cache.best, (size_t)count * sizeof *q->best);
        return 0;
    }
    for (int k = 0; k < count; k++) {
        pair_field(w, q, k);
        cov_optimal o;
        if (cov_optimal_init_field(&o, w, e))
            return -1;
        q->best[k] = cov_optimal_of(&o, &q->start[k]);
        cov_optimal_free(&o);
    }
    int *keep = malloc((size_t)(count > 0 ? count : 1) * sizeof *keep);
    if (keep) {
        memcpy(keep, q->best, (size_t)count * sizeof *keep);
        free(pairs_cache.best);
        pairs_cache.best = keep;
        pairs_cache.count = count;
        pairs_cache.key = key;
    }
    return 0;
}

static int pairs_draw(const cov_config *c, cov_world *w, int count, cov_rng *rng, pairs *q,
                      cov_error *e)
{
    q->field = malloc((size_t)(count > 0 ? count : 1) * sizeof *q->field);
    q->start = malloc((size_t)(count > 0 ? count : 1) * sizeof *q->start);
    q->best = malloc((size_t)(count > 0 ? count : 1) * sizeof *q->best);
    if (!q->field || !q->start || !q->best) {
        cov_error_fail(e, "out of memory");
        return -1;
    }
    for (int k = 0; k < count; k++) {
        cov_fieldgen_out f;
        const cov_fieldgen_status st = cov_fieldgen_draw(w, &c->fields, rng, &f);
        if (st != COV_FIELDGEN_OK) {
            cov_error_set(e, "%s: [fields]: %s", c->path, cov_fieldgen_status_str(st));
            return -1;
        }
        (void)cov_world_set_foi(w, f.cell);
        q->field[k] = w->foi;
        cov_reset(w, &q->start[k], rng);
    }
    return pairs_best(w, count, q, e);
}

/* The runs; with q (field = random) each from its pair, w's field set to
 * the pair's and the optimum that field's (cov_optimal_init_field). */
static int runs(const cov_config *c, cov_agent *a, cov_world *w, cov_optimal *opt,
                const pairs *q, cov_rng *rngp, int count, int max_steps, cov_greedy_fn fn,
                void *ctx, cov_eval_result *r, cov_error *e);

int cov_greedy_runs(const cov_config *c, cov_agent *a, const cov_world *w, cov_optimal *opt,
                    int count, int max_steps, cov_greedy_fn fn, void *ctx, cov_eval_result *r,
                    cov_error *e)
{
    cov_rng rng;
    cov_rng_seed(&rng, c->eval_seed, COV_STREAM_EVAL);
    /* w is only read without pairs */
    return runs(c, a, (cov_world *)(uintptr_t)w, opt, NULL, &rng, count, max_steps, fn, ctx, r,
                e);
}

int cov_greedy_runs_fields(const cov_config *c, cov_agent *a, cov_world *w, int count,
                           int max_steps, cov_greedy_fn fn, void *ctx, cov_eval_result *r,
                           cov_error *e)
{
    cov_rng rng;
    cov_rng_seed(&rng, c->eval_seed, COV_STREAM_EVAL);
    pairs q = {NULL, NULL, NULL};
    int rc = pairs_draw(c, w, count, &rng, &q, e);
    if (rc == 0)
        rc = runs(c, a, w, NULL, &q, &rng, count, max_steps, fn, ctx, r, e);
    free(q.field);
    free(q.start);
    free(q.best);
    return rc;
}

static int runs(const cov_config *c, cov_agent *a, cov_world *w, cov_optimal *opt,
                const pairs *q, cov_rng *rngp, int count, int max_steps, cov_greedy_fn fn,
                void *ctx, cov_eval_result *r, cov_error *e)
{
    (void)c;
    cov_rng rng = *rngp;
    double *ratios = malloc((size_t)(count > 0 ? count : 1) * sizeof *ratios);
    if (!ratios) {
        cov_error_fail(e, "out of memory");
        return -1;
    }
    int succ = 0, known = 0, rc = 0, nknown = 0;
    double capped = 0.0;
    for (int k = 0; k < count; k++) {
        cov_state s, start;
        int best;
        if (q) {
            pair_field(w, q, k);
            s = q->start[k];
            best = q->best[k];
        } else {
            cov_reset(w, &s, &rng);
            best = cov_optimal_of(opt, &s);
        }
        start = s;
        int steps = cov_greedy_episode(a, w, &s, &rng, max_steps);
        if (best > 0) {
            capped += (double)(steps > 0 ? steps : max_steps) / best;
            nknown++;
        }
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
    r->capped_ratio = nknown > 0 ? capped / nknown : -1.0;
    return rc ? -1 : 0;
}

int cov_evaluate(const cov_config *c, cov_agent *a, const cov_world *w, cov_optimal *opt,
                 cov_eval_result *r, cov_error *e)
{
    return cov_greedy_runs(c, a, w, opt, c->eval_starts, c->eval_max_steps, NULL, NULL, r, e);
}

int cov_evaluate_phase(const cov_config *c, cov_agent *a, cov_phases *P, int ph,
                       cov_eval_result *r, cov_error *e)
{
    if (c->phase[ph].random)
        return cov_greedy_runs_fields(c, a, P->world[ph], c->eval_starts, c->eval_max_steps,
                                      NULL, NULL, r, e);
    return cov_evaluate(c, a, P->world[ph], &P->opt[ph], r, e);
}

/* Optimal-length oracle for the programs (cov/optimal.h): the table, the
 * search per start or the lower bound, by what the world affords. */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cov/ckpt.h"
#include "cov/optimal.h"

const char *cov_optimal_mode_str(cov_optimal_mode m)
{
    switch (m) {
    case COV_OPTIMAL_TABLE: return "table";
    case COV_OPTIMAL_SEARCH: return "search";
    case COV_OPTIMAL_BOUND: return "bound";
    }
    return "?";
}

/* The success sets, at most COV_OPTIMAL_SETS_MAX; -1 out of memory. */
static int sets_init(cov_optimal *o, const cov_world *w, cov_error *e)
{
    o->sets = malloc((size_t)COV_OPTIMAL_SETS_MAX * (size_t)w->n * sizeof *o->sets);
    if (!o->sets) {
        cov_error_fail(e, "oracle: out of memory");
        return -1;
    }
    o->sets_status = cov_success_sets(w, o->sets, COV_OPTIMAL_SETS_MAX, COV_OPTIMAL_SETS_BUDGET,
                                      &o->nsets);
    return 0;
}

static uint64_t table_states(const cov_world *w)
{
    return cov_oracle_states(w, COV_OPTIMAL_TABLE_STATES);
}

cov_optimal_mode cov_optimal_mode_of(const cov_world *w)
{
    if (table_states(w))
        return COV_OPTIMAL_TABLE;
    int64_t count;
    uint32_t *sets = malloc((size_t)COV_OPTIMAL_SETS_MAX * (size_t)w->n * sizeof *sets);
    int rc = sets ? cov_success_sets(w, sets, COV_OPTIMAL_SETS_MAX, COV_OPTIMAL_SETS_BUDGET,
                                     &count)
                  : COV_SETS_BUDGET;
    free(sets);
    return rc == COV_SETS_ALL ? COV_OPTIMAL_SEARCH : COV_OPTIMAL_BOUND;
}

/* Marks in dist every success state, every assignment of each set's cells
 * to the drones (Heap's permutations), 0; the others -1. */
static void seed_goals(const cov_world *w, const uint32_t *sets, int64_t nsets, int16_t *dist,
                       uint64_t nstates)
{
    for (uint64_t c = 0; c < nstates; c++)
        dist[c] = -1;
    const int n = w->n;
    const uint64_t P = (uint64_t)w->nx * (uint64_t)w->ny * (uint64_t)(w->nz - 1);
    for (int64_t s = 0; s < nsets; s++) {
        uint32_t q[COV_MAX_DRONES];
        int c[COV_MAX_DRONES] = {0};
        for (int i = 0; i < n; i++)
            q[i] = sets[s * n + i];
        for (int i = 0;;) {
            uint64_t code = 0;
            for (int d = n - 1; d >= 0; d--)
                code = code * P + q[d];
            dist[code] = 0;
            /* the next permutation (Heap's algorithm, iterative) */
            while (i < n && c[i] >= i) {
                c[i] = 0;
                i++;
            }
            if (i >= n)
                break;
            const int j = i % 2 ? c[i] : 0;
            const uint32_t t = q[j];
            q[j] = q[i];
            q[i] = t;
            c[i]++;
            i = 0;
        }
    }
}

static int table_init(cov_optimal *o, const cov_world *w, uint64_t n, cov_error *e)
{
    o->mode = COV_OPTIMAL_TABLE;
    o->nstates = n;
    o->dist = malloc(n * sizeof *o->dist);
    const uint64_t P = (uint64_t)w->nx * (uint64_t)w->ny * (uint64_t)(w->nz - 1);
    uint64_t *ws = malloc(COV_ORACLE_BW_WORDS(n, P, w->n) * sizeof *ws);
    if (!o->dist || !ws) {
        free(ws);
        cov_optimal_free(o);
        cov_error_fail(e, "oracle: out of memory for %llu states", (unsigned long long)n);
        return -1;
    }
    if (o->sets_status == COV_SETS_ALL) {
        seed_goals(w, o->sets, o->nsets, o->dist, n);
        o->status = cov_oracle_table_bw_from(w, o->dist, n, ws);
    } else if (o->sets_status == COV_SETS_NONE) {
        for (uint64_t c = 0; c < n; c++)
            o->dist[c] = -1;
        o->status = COV_ORACLE_NO_SUCCESS;
    } else {
        o->status = cov_oracle_table_bw(w, o->dist, n, ws);
    }
    free(ws);
    return 0;
}

int cov_optimal_init(cov_optimal *o, const cov_world *w, cov_error *e)
{
    memset(o, 0, sizeof *o);
    o->w = w;
    o->lb = malloc(sizeof *o->lb);
    if (!o->lb) {
        cov_error_fail(e, "oracle: out of memory");
        return -1;
    }
    cov_lb_init(o->lb, w);
    if (sets_init(o, w, e)) {
        cov_optimal_free(o);
        return -1;
    }
    /* no success state: the exact cover search found none, or more field
     * cells need drones of their own than there are drones */
    const int none = o->sets_status == COV_SETS_NONE || cov_lb_separated(o->lb);
    const uint64_t n = table_states(w);
    if (n) {
        if (none)
            o->sets_status = COV_SETS_NONE;
        return table_init(o, w, n, e);
    }
    o->bound = 1;
    if (o->sets_status == COV_SETS_ALL && !none) {
        o->mode = COV_OPTIMAL_SEARCH;
        if (cov_search_init(&o->search, w, o->lb, o->sets, o->nsets, COV_OPTIMAL_EXPANSIONS, e)) {
            cov_optimal_free(o);
            return -1;
        }
        o->status = 0;
        return 0;
    }
    o->mode = COV_OPTIMAL_BOUND;
    o->status = none ? COV_ORACLE_NO_SUCCESS : 0;
    return 0;
}

int cov_optimal_init_field(cov_optimal *o, const cov_world *w, cov_error *e)
{
    if (cov_oracle_states(w, COV_OPTIMAL_FIELD_STATES))
        return cov_optimal_init(o, w, e);
    memset(o, 0, sizeof *o);
    o->w = w;
    o->lb = malloc(sizeof *o->lb);
    if (!o->lb) {
        cov_error_fail(e, "oracle: out of memory");
        return -1;
    }
    cov_lb_init(o->lb, w);
    o->bound = 1;
    o->mode = COV_OPTIMAL_BOUND;
    o->status = 0; /* a drawn field has a success state (its witness) */
    return 0;
}

int cov_optimal_get(cov_optimal *o, const cov_state *s, int *exact)
{
    int ex = 1, v;
    if (o->status < 0) {
        v = o->status;
    } else if (o->mode == COV_OPTIMAL_TABLE) {
        v = o->dist[cov_state_encode(o->w, s)];
        v = v >= 0 ? v : COV_ORACLE_UNREACHABLE;
    } else if (o->mode == COV_OPTIMAL_SEARCH) {
        v = cov_search_run(&o->search, s, &ex);
    } else if (cov_is_success(o->w, s)) {
        v = 0;
    } else {
        /* not a success: at least one step */
        v = cov_lb_eval(o->lb, s->p, 0);
        v = v > 1 ? v : 1;
        ex = 0;
    }
    if (exact)
        *exact = ex;
    return v;
}

int cov_optimal_of(cov_optimal *o, const cov_state *s)
{
    return cov_optimal_get(o, s, NULL);
}

void cov_optimal_free(cov_optimal *o)
{
    free(o->dist);
    free(o->lb);
    free(o->sets);
    cov_search_free(&o->search);
    o->dist = NULL;
    o->lb = NULL;
    o->sets = NULL;
    o->nsets = 0;
}

int cov_optimal_coverable(const cov_world *w, cov_error *e)
{
    cov_lb *lb = malloc(sizeof *lb);
    if (!lb) {
        cov_error_fail(e, "oracle: out of memory");
        return -1;
    }
    cov_lb_init(lb, w);
    const int separated = cov_lb_separated(lb);
    free(lb);
    if (separated)
        return 0;
    int64_t count;
    const int rc = cov_success_sets(w, NULL, 0, COV_OPTIMAL_SETS_BUDGET, &count);
    if (rc == COV_SETS_NONE)
        return 0;
    if (rc != COV_SETS_BUDGET || !table_states(w))
        return 1; /* one found; or not known, and no table to say more */
    /* the table's own scan decides */
    cov_optimal o;
    if (cov_optimal_init(&o, w, e))
        return -1;
    const int none = o.status == COV_ORACLE_NO_SUCCESS;
    cov_optimal_free(&o);
    return !none;
}

int cov_optimal_kinds(const cov_config *c, const cov_state *start, const char *ok,
                      const int *optimal, int *tables, int *exact, int *bounds, cov_error *e)
{
    *tables = 1;
    *exact = *bounds = 0;
    const int phases = c->change_episode >= 0 ? 2 : 1;
    cov_world *w[2] = {NULL, NULL};
    cov_optimal o[2];
    int have[2] = {0, 0}, rc = 0, bound_only[2] = {0, 0};
    memset(o, 0, sizeof o);
    for (int p = 0; p < phases && rc == 0; p++) {
        w[p] = malloc(sizeof *w[p]);
        if (!w[p]) {
            cov_error_fail(e, "out of memory");
            rc = -1;
        } else if (cov_config_world(c, p, w[p], e)) {
            rc = -1;
        } else if (c->phase[p].random) {
            /* cov_optimal_init_field: every field's table, or the bound for every one */
            bound_only[p] = !cov_oracle_states(w[p], COV_OPTIMAL_FIELD_STATES);
            *tables &= !bound_only[p];
        } else if (cov_optimal_mode_of(w[p]) != COV_OPTIMAL_TABLE) {
            *tables = 0;
            rc = cov_optimal_init(&o[p], w[p], e);
            have[p] = rc == 0;
        }
    }
    for (int k = 0; k < c->episodes && rc == 0 && !*tables; k++) {
        if (!ok[k] || optimal[k] < 0)
            continue;
        const int p = cov_config_phase_at(c, k);
        int ex = !bound_only[p];
        if (have[p] && cov_optimal_get(&o[p], &start[k], &ex) < 0)
            continue;
        *exact += ex;
        *bounds += !ex;
    }
    for (int p = 0; p < 2; p++) {
        if (have[p])
            cov_optimal_free(&o[p]);
        free(w[p]);
    }
    return rc;
}

void cov_optimal_summary(FILE *f, int tables, int exact, int bounds)
{
    if (tables)
        return;
    fprintf(f, "optimal: %s\n", bounds == 0 ? "exact" : exact == 0 ? "lower_bound" : "mixed");
    fprintf(f, "optimal_lower_bounds: %d\n", bounds);
}

void cov_fields_summary(FILE *f, const cov_config *c)
{
    if (!c->field_random)
        return;
    const int two = c->change_episode >= 0;
    fprintf(f, "field: random (%s; parts %d .. %d, altitudes %d .. %d: a new field every "
            "episode)\n", !two ? "every phase" : c->phase[0].random && c->phase[1].random
                                                ? "both phases"
                                                : c->phase[0].random ? "before the change"
                                                                     : "after the change",
            c->fields.parts_min, c->fields.parts_max, c->fields.alt_min, c->fields.alt_max);
}

/* ---- the table's cache file ---- */

static const char ORACLE_MAGIC[8] = {'C', 'O', 'V', 'O', 'R', 'C', 'L', '\0'};
#define ORACLE_VERSION 1u
#define ORACLE_ID_MAX (4 * (6 + COV_MAX_Z) + 8 * COV_GROUND_WORDS)

static void le32(unsigned char *b, uint32_t v)
{
    for (int i = 0; i < 4; i++)
        b[i] = (unsigned char)(v >> (8 * i));
}
static uint32_t rd32(const unsigned char *b)
{
    uint32_t v = 0;
    for (int i = 0; i < 4; i++)
        v |= (uint32_t)b[i] << (8 * i);
    return v;
}

/* What the table depends on, as bytes: team, grid, footprint widths, field. */
static size_t world_id(const cov_world *w, unsigned char *b)
{
    size_t k = 0;
    const int head[6] = {w->n, w->nx, w->ny, w->nz, w->nwords, COV_MAX_Z};
    for (int i = 0; i < 6; i++, k += 4)
        le32(b + k, (uint32_t)head[i]);
    for (int z = 0; z < COV_MAX_Z; z++, k += 4)
        le32(b + k, (uint32_t)w->half[z]);
    for (int i = 0; i < w->nwords; i++, k += 8) {
        le32(b + k, (uint32_t)w->foi.w[i]);
        le32(b + k + 4, (uint32_t)(w->foi.w[i] >> 32));
    }
    return k;
}

static uint64_t fnv64(const unsigned char *b, size_t n)
{
    uint64_t h = 1469598103934665603ULL;
    for (size_t k = 0; k < n; k++) {
        h ^= b[k];
        h *= 1099511628211ULL;
    }
    return h;
}

/* Reads the table of world id into o->dist: 1 read, 0 not there or not
 * this world's (*ours: the file is a table of this project), -1 memory. */
static int cache_read(const char *path, const unsigned char *id, size_t idlen, cov_optimal *o,
                      int *ours)
{
    *ours = 0;
    FILE *f = fopen(path, "rb");
    if (!f)
        return 0;
    const size_t head = 8 + 4 + 4 + 8 + 4;
    const size_t total = head + idlen + 2 * o->nstates + 4;
    unsigned char *b = malloc(total + 1);
    if (!b) {
        fclose(f);
        return -1;
    }
    size_t got = fread(b, 1, total + 1, f);
    fclose(f);
    int ok = got >= 8 && memcmp(b, ORACLE_MAGIC, 8) == 0;
    *ours = ok;
    ok = ok && got == total && rd32(b + 8) == ORACLE_VERSION && rd32(b + 12) == idlen &&
         rd32(b + 16) == (uint32_t)o->nstates && rd32(b + 20) == (uint32_t)(o->nstates >> 32) &&
         memcmp(b + head, id, idlen) == 0 && rd32(b + total - 4) == cov_crc32(0, b, total - 4);
    if (ok) {
        const unsigned char *p = b + head + idlen;
        int status = (int)rd32(b + 24), top = -1;
        for (uint64_t k = 0; k < o->nstates; k++, p += 2) {
            o->dist[k] = (int16_t)(uint16_t)(p[0] | p[1] << 8);
            top = o->dist[k] > top ? o->dist[k] : top;
        }
        ok = status == top || (status == COV_ORACLE_NO_SUCCESS && top < 0);
        if (ok)
            o->status = status;
    }
    free(b);
    return ok;
}

static void cache_write(const char *path, const unsigned char *id, size_t idlen,
                        const cov_optimal *o)
{
    const size_t head = 8 + 4 + 4 + 8 + 4;
    const size_t total = head + idlen + 2 * o->nstates + 4;
    unsigned char *b = malloc(total);
    if (!b)
        return;
    memcpy(b, ORACLE_MAGIC, 8);
    le32(b + 8, ORACLE_VERSION);
    le32(b + 12, (uint32_t)idlen);
    le32(b + 16, (uint32_t)o->nstates);
    le32(b + 20, (uint32_t)(o->nstates >> 32));
    le32(b + 24, (uint32_t)o->status);
    memcpy(b + head, id, idlen);
    unsigned char *p = b + head + idlen;
    for (uint64_t k = 0; k < o->nstates; k++, p += 2) {
        uint16_t v = (uint16_t)o->dist[k];
        p[0] = (unsigned char)v;
        p[1] = (unsigned char)(v >> 8);
    }
    le32(p, cov_crc32(0, b, total - 4));
    char tmp[COV_PATH_MAX + 96];
    snprintf(tmp, sizeof tmp, "%s.%ld.tmp", path, (long)getpid());
    FILE *f = fopen(tmp, "wb");
    int ok = f && fwrite(b, 1, total, f) == total;
    if (f)
        ok &= fclose(f) == 0;
    free(b);
    if (!ok || rename(tmp, path) != 0)
        remove(tmp);
}

int cov_optimal_init_cached(cov_optimal *o, const cov_world *w, const char *cache_dir,
                            int *cached, cov_error *e)
{
    if (cached)
        *cached = 0;
    const uint64_t n = cache_dir ? table_states(w) : 0;
    if (!n)
        return cov_optimal_init(o, w, e);
    unsigned char id[ORACLE_ID_MAX];
    size_t idlen = world_id(w, id);
    char path[COV_PATH_MAX + 64];
    snprintf(path, sizeof path, "%s/oracle-%016llx.dist", cache_dir,
             (unsigned long long)fnv64(id, idlen));
    memset(o, 0, sizeof *o);
    o->w = w;
    o->mode = COV_OPTIMAL_TABLE;
    o->nstates = n;
    o->dist = malloc(n * sizeof *o->dist);
    if (!o->dist) {
        cov_error_fail(e, "oracle: out of memory for %llu states", (unsigned long long)n);
        return -1;
    }
    int ours = 0, rc = cache_read(path, id, idlen, o, &ours);
    if (rc < 0) {
        cov_optimal_free(o);
        cov_error_fail(e, "oracle: out of memory for %llu states", (unsigned long long)n);
        return -1;
    }
    if (rc == 1) {
        if (cached)
            *cached = 1;
        return 0;
    }
    cov_optimal_free(o);
    if (cov_optimal_init(o, w, e))
        return -1;
    /* a file of that name that is not an oracle table is not ours to replace */
    if (o->dist && (ours || access(path, F_OK) != 0))
        cache_write(path, id, idlen, o);
    return 0;
}

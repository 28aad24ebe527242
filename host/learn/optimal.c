/* Optimal-length oracle for the programs: picks the table or per-start BFS. */
#include <stdlib.h>
#include <string.h>

#include "cov/optimal.h"

/* Bound mode: every success state, by a scan of the joint states. */
static int bound_init(cov_optimal *o, const cov_world *w, uint64_t n, cov_error *e)
{
    o->bound = 1;
    o->succ = malloc(COV_OPTIMAL_BOUND_SUCC * sizeof *o->succ);
    if (!o->succ) {
        cov_error_set(e, "oracle: out of memory");
        return -1;
    }
    for (uint64_t c = 0; c < n; c++) {
        cov_state s;
        cov_state_decode(w, (uint32_t)c, &s);
        if (cov_state_invalid(w, &s) || !cov_is_success(w, &s))
            continue;
        if (o->nsucc == COV_OPTIMAL_BOUND_SUCC) {
            o->status = COV_ORACLE_TOO_LARGE; /* too many to keep: no bound */
            return 0;
        }
        o->succ[o->nsucc++] = s;
    }
    o->status = o->nsucc ? 0 : COV_ORACLE_NO_SUCCESS;
    return 0;
}

static int l1(cov_pos a, cov_pos b)
{
    int dx = a.x - b.x, dy = a.y - b.y, dz = a.z - b.z;
    return (dx < 0 ? -dx : dx) + (dy < 0 ? -dy : dy) + (dz < 0 ? -dz : dz);
}

static int bound_of(const cov_optimal *o, const cov_state *s)
{
    int best = -1;
    for (size_t k = 0; k < o->nsucc; k++) {
        int m = 0;
        for (int d = 0; d < o->w->n; d++) {
            int v = l1(s->p[d], o->succ[k].p[d]);
            m = v > m ? v : m;
        }
        if (best < 0 || m < best)
            best = m;
    }
    return best;
}

int cov_optimal_init(cov_optimal *o, const cov_world *w, cov_error *e)
{
    memset(o, 0, sizeof *o);
    o->w = w;
    uint64_t joint = (uint64_t)cov_joint_count(w->n);
    uint64_t n = cov_oracle_states(w, COV_OPTIMAL_BFS_STATES);
    if (n == 0) {
        o->status = COV_ORACLE_TOO_LARGE;
        return 0;
    }
    o->nstates = n;
    if (n * joint <= COV_OPTIMAL_TABLE_WORK) {
        o->dist = malloc(n * sizeof *o->dist);
        if (!o->dist) {
            cov_error_set(e, "oracle: out of memory for %llu states", (unsigned long long)n);
            return -1;
        }
        /* successor codes once, when they fit COV_OPTIMAL_SUCC_BYTES: the
         * same table, faster */
        uint32_t *succ = n * joint * sizeof(uint32_t) <= COV_OPTIMAL_SUCC_BYTES
                             ? malloc(n * joint * sizeof(uint32_t))
                             : NULL;
        o->status = succ ? cov_oracle_table_ws(w, o->dist, n, succ)
                         : cov_oracle_table(w, o->dist, n);
        free(succ);
        return 0;
    }
    if (w->n >= 4)
        return bound_init(o, w, n, e);
    o->queue = malloc(n * sizeof *o->queue);
    o->seen = malloc(((n + 63) / 64) * sizeof *o->seen);
    if (!o->queue || !o->seen) {
        cov_optimal_free(o);
        cov_error_set(e, "oracle: out of memory for %llu states", (unsigned long long)n);
        return -1;
    }
    o->status = cov_any_success(w) == 0 ? COV_ORACLE_NO_SUCCESS : 0;
    return 0;
}

int cov_optimal_of(cov_optimal *o, const cov_state *s)
{
    if (o->status < 0)
        return o->status;
    if (o->dist) {
        int d = o->dist[cov_state_encode(o->w, s)];
        return d >= 0 ? d : COV_ORACLE_UNREACHABLE;
    }
    if (o->bound)
        return bound_of(o, s);
    return cov_oracle_bfs(o->w, s, o->queue, o->seen, o->nstates);
}

void cov_optimal_free(cov_optimal *o)
{
    free(o->dist);
    free(o->queue);
    free(o->seen);
    free(o->succ);
    o->succ = NULL;
    o->nsucc = 0;
    o->dist = NULL;
    o->queue = NULL;
    o->seen = NULL;
}

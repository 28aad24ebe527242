/* Optimal-length oracle for the programs: picks the table or per-start BFS. */
#include <stdlib.h>
#include <string.h>

#include "cov/optimal.h"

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
        o->status = cov_oracle_table(w, o->dist, n);
        return 0;
    }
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
    return cov_oracle_bfs(o->w, s, o->queue, o->seen, o->nstates);
}

void cov_optimal_free(cov_optimal *o)
{
    free(o->dist);
    free(o->queue);
    free(o->seen);
    o->dist = NULL;
    o->queue = NULL;
    o->seen = NULL;
}

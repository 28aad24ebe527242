/* Optimal-length oracle: exact BFS over the joint state space. */
#include "cov/sim.h"

static uint64_t positions(const cov_world *w)
{
    return (uint64_t)w->nx * (uint64_t)w->ny * (uint64_t)(w->nz - 1);
}

uint64_t cov_oracle_states(const cov_world *w, uint64_t limit)
{
    uint64_t p = positions(w), total = 1;
    for (int i = 0; i < w->n; i++) {
        if (total > limit / p)
            return 0;
        total *= p;
    }
    return total > limit ? 0 : total;
}

uint32_t cov_state_encode(const cov_world *w, const cov_state *s)
{
    uint32_t p = (uint32_t)positions(w), code = 0;
    for (int i = w->n - 1; i >= 0; i--)
        code = code * p + (uint32_t)cov_pos_index(w, s->p[i]);
    return code;
}

void cov_state_decode(const cov_world *w, uint32_t code, cov_state *s)
{
    uint32_t p = (uint32_t)positions(w);
    uint32_t zl = (uint32_t)(w->nz - 1);
    for (int i = 0; i < w->n; i++) {
        uint32_t q = code % p;
        code /= p;
        s->p[i].z = (uint8_t)(q % zl + 1u);
        q /= zl;
        s->p[i].y = (uint8_t)(q % (uint32_t)w->ny);
        s->p[i].x = (uint8_t)(q / (uint32_t)w->ny);
    }
}

/* Walks the placements of distinct cells until one is a success or the
 * budget of placements runs out (*budget < 0 then). */
static int any_success_rec(const cov_world *w, cov_state *s, int i, int64_t *budget)
{
    if (i >= w->n || i >= COV_MAX_DRONES) {
        --*budget;
        return cov_is_success(w, s);
    }
    for (int x = 0; x < w->nx; x++) {
        for (int y = 0; y < w->ny; y++) {
            for (int z = 1; z < w->nz; z++) {
                if (*budget < 0)
                    return 0;
                cov_pos p = {(uint8_t)x, (uint8_t)y, (uint8_t)z};
                int taken = 0;
                for (int j = 0; j < i; j++)
                    taken |= (s->p[j].x == p.x && s->p[j].y == p.y && s->p[j].z == p.z);
                if (taken)
                    continue;
                s->p[i] = p;
                if (any_success_rec(w, s, i + 1, budget))
                    return 1;
            }
        }
    }
    return 0;
}

int cov_any_success(const cov_world *w)
{
    cov_state s = {{{0, 0, 0}}};
    int64_t budget = COV_ANY_SUCCESS_BUDGET;
    if (any_success_rec(w, &s, 0, &budget))
        return 1;
    return budget < 0 ? -1 : 0;
}

int cov_oracle_bfs(const cov_world *w, const cov_state *start,
                   uint32_t *queue, uint64_t *seen, uint64_t nstates)
{
    if (cov_oracle_states(w, nstates) == 0 || cov_oracle_states(w, nstates) != nstates)
        return COV_ORACLE_TOO_LARGE;
    if (cov_is_success(w, start))
        return 0;
    for (uint64_t k = 0; k < (nstates + 63) / 64; k++)
        seen[k] = 0;
    int nj = cov_joint_count(w->n);
    uint64_t head = 0, tail = 0;
    uint32_t c0 = cov_state_encode(w, start);
    seen[c0 >> 6] |= (uint64_t)1 << (c0 & 63);
    queue[tail++] = c0;
    int depth = 0;
    while (head < tail) {
        uint64_t layer_end = tail;
        depth++;
        while (head < layer_end) {
            cov_state s;
            cov_state_decode(w, queue[head++], &s);
            for (int a = 0; a < nj; a++) {
                uint8_t act[COV_MAX_DRONES];
                cov_state t = s;
                cov_joint_decode(w->n, a, act);
                cov_step(w, &t, act);
                uint32_t c = cov_state_encode(w, &t);
                uint64_t bit = (uint64_t)1 << (c & 63);
                if (seen[c >> 6] & bit)
                    continue;
                if (cov_is_success(w, &t))
                    return depth;
                seen[c >> 6] |= bit;
                queue[tail++] = c;
            }
        }
    }
    return cov_any_success(w) == 0 ? COV_ORACLE_NO_SUCCESS : COV_ORACLE_UNREACHABLE;
}

int cov_oracle_table(const cov_world *w, int16_t *dist, uint64_t nstates)
{
    if (cov_oracle_states(w, nstates) != nstates || nstates > UINT32_MAX)
        return COV_ORACLE_TOO_LARGE;
    int nj = cov_joint_count(w->n);
    int any = 0;
    for (uint64_t c = 0; c < nstates; c++) {
        cov_state s;
        cov_state_decode(w, (uint32_t)c, &s);
        int goal = !cov_state_invalid(w, &s) && cov_is_success(w, &s);
        dist[c] = goal ? 0 : -1;
        any |= goal;
    }
    if (!any)
        return COV_ORACLE_NO_SUCCESS;
    int k = 0, changed = 1;
    while (changed && k < INT16_MAX - 1) {
        changed = 0;
        k++;
        for (uint64_t c = 0; c < nstates; c++) {
            if (dist[c] >= 0)
                continue;
            cov_state s;
            cov_state_decode(w, (uint32_t)c, &s);
            if (cov_state_invalid(w, &s))
                continue;
            for (int a = 0; a < nj; a++) {
                uint8_t act[COV_MAX_DRONES];
                cov_state t = s;
                cov_joint_decode(w->n, a, act);
                cov_step(w, &t, act);
                if (dist[cov_state_encode(w, &t)] == k - 1) {
                    dist[c] = (int16_t)k;
                    changed = 1;
                    break;
                }
            }
        }
    }
    /* the last sweep (distance k) assigned nothing */
    return k - 1;
}

int cov_oracle_table_ws(const cov_world *w, int16_t *dist, uint64_t nstates, uint32_t *succ)
{
    if (cov_oracle_states(w, nstates) != nstates || nstates > UINT32_MAX)
        return COV_ORACLE_TOO_LARGE;
    const int nj = cov_joint_count(w->n);
    int any = 0;
    for (uint64_t c = 0; c < nstates; c++) {
        cov_state s;
        cov_state_decode(w, (uint32_t)c, &s);
        int bad = cov_state_invalid(w, &s);
        int goal = !bad && cov_is_success(w, &s);
        dist[c] = goal ? 0 : -1;
        any |= goal;
        uint32_t *row = succ + c * (uint64_t)nj;
        for (int a = 0; a < nj; a++) {
            if (bad) {
                row[a] = (uint32_t)c; /* never assigned: its own distance is -1 */
                continue;
            }
            uint8_t act[COV_MAX_DRONES];
            cov_state t = s;
            cov_joint_decode(w->n, a, act);
            cov_step(w, &t, act);
            row[a] = cov_state_encode(w, &t);
        }
    }
    if (!any)
        return COV_ORACLE_NO_SUCCESS;
    /* the sweeps of cov_oracle_table, on the successor codes */
    int k = 0, changed = 1;
    while (changed && k < INT16_MAX - 1) {
        changed = 0;
        k++;
        for (uint64_t c = 0; c < nstates; c++) {
            if (dist[c] >= 0)
                continue;
            const uint32_t *row = succ + c * (uint64_t)nj;
            for (int a = 0; a < nj; a++) {
                if (dist[row[a]] == k - 1) {
                    dist[c] = (int16_t)k;
                    changed = 1;
                    break;
                }
            }
        }
    }
    return k - 1;
}

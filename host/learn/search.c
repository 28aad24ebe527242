/* The oracle's search per start (cov/search.h): A* with operator
 * decomposition (Standley 2010), which is the move rule itself. A joint step
 * is n single moves in a row, drone 0 first, each on the positions of that
 * moment; a node is (the positions, the next drone to move m, the joint
 * steps completed g), expanded into the 6 moves of drone m; the node after
 * drone n-1's move is the next state, g + 1. Two nodes with the same
 * positions and m have the same futures (the rule looks at nothing else), so
 * they are one node. So each expansion makes 6 children, not 6^n.
 *
 * The heuristic h (cov_search_h, at a node with drones 0 .. m-1 moved in the
 * step under way): the remaining steps, counting the step under way as one.
 * It is admissible (cov_lb_eval and cov_goal_bound: each needs, for some
 * drone, moves the drone cannot make in fewer steps; a drone that has moved
 * in the step under way has one move fewer left in it, so its distance
 * counts one more, and a step under way must end: h >= 1) and consistent
 * along every edge: moving drone m changes its distances by at least -1 and
 * adds its +1, so h does not drop (edge cost 0); the move of drone n-1 ends
 * the step with g + 1 and each +1 gone, f the same. So f = g + h never drops
 * along a path, the first time a node leaves the open list its g is least,
 * a success state generated with f equal to the least f of the open list is
 * optimal, and when the budget runs out the least f of the open list is a
 * lower bound of the optimum. */
#include <stdlib.h>
#include <string.h>

#include "cov/search.h"

struct cov_search_node {
    int32_t g;          /* joint steps completed */
    int32_t f;          /* g + h */
    int32_t m;          /* the next drone to move (0: a state) */
    int32_t goal;       /* a success state */
    int64_t at;         /* index in the heap, -1: not in it */
};

static int imax(int a, int b)
{
    return a > b ? a : b;
}

static int l1(cov_pos a, cov_pos b)
{
    const int dx = a.x - b.x, dy = a.y - b.y, dz = a.z - b.z;
    return (dx < 0 ? -dx : dx) + (dy < 0 ? -dy : dy) + (dz < 0 ? -dz : dz);
}

static cov_pos pos_of(const cov_world *w, uint32_t q)
{
    const uint32_t zl = (uint32_t)(w->nz - 1), ny = (uint32_t)w->ny;
    cov_pos p = {(uint8_t)(q / zl / ny), (uint8_t)(q / zl % ny), (uint8_t)(q % zl + 1)};
    return p;
}

static int augment(const uint32_t adj[], int k, int match[], uint32_t *seen)
{
    for (uint32_t a = adj[k] & ~*seen; a; a &= a - 1) {
        const int d = __builtin_ctz(a);
        *seen |= (uint32_t)1 << d;
        if (match[d] < 0 || augment(adj, match[d], match, seen)) {
            match[d] = k;
            return 1;
        }
    }
    return 0;
}

/* The least t >= lo at which cost[k][d] <= t matches every k to a drone of
 * its own. The matching of one t stays one at the next (edges are only
 * added): only the keys left unmatched are augmented again. */
static int bottleneck(int n, int cost[][COV_MAX_DRONES], int lo)
{
    int match[COV_MAX_DRONES];
    char done[COV_MAX_DRONES] = {0};
    for (int d = 0; d < n; d++)
        match[d] = -1;
    for (int t = lo;; t++) {
        uint32_t adj[COV_MAX_DRONES];
        for (int k = 0; k < n; k++) {
            uint32_t a = 0;
            for (int d = 0; d < n; d++)
                a |= (uint32_t)(cost[k][d] <= t) << d;
            adj[k] = a;
        }
        int ok = 1;
        for (int k = 0; k < n && ok; k++) {
            if (done[k])
                continue;
            uint32_t seen = 0;
            ok = done[k] = (char)augment(adj, k, match, &seen);
        }
        if (ok)
            return t;
    }
}

/* The value of one set (cells g[0 .. n-1]) from p, or best if it is not
 * smaller. */
static int set_value(int n, const cov_pos g[], const cov_pos p[], int moved, int floor,
                     int best)
{
    int cost[COV_MAX_DRONES][COV_MAX_DRONES];
    /* each cell needs some drone: a first lower bound of the set's value */
    int lo = imax(moved > 0, floor);
    for (int k = 0; k < n; k++) {
        int near = 1 << 30;
        for (int d = 0; d < n; d++) {
            cost[k][d] = l1(p[d], g[k]) + (d < moved);
            near = cost[k][d] < near ? cost[k][d] : near;
        }
        lo = imax(lo, near);
        if (best >= 0 && lo >= best)
            return best;
    }
    const int v = bottleneck(n, cost, lo);
    return best < 0 || v < best ? v : best;
}

int cov_goal_bound(const cov_world *w, const uint32_t *sets, int64_t nsets,
                   const cov_pos p[], int moved)
{
    const int n = w->n;
    int best = -1;
    for (int64_t s = 0; s < nsets; s++) {
        cov_pos g[COV_MAX_DRONES];
        for (int k = 0; k < n; k++)
            g[k] = pos_of(w, sets[s * n + k]);
        best = set_value(n, g, p, moved, 0, best);
    }
    return best < 0 ? 0 : best;
}

int cov_search_h(cov_search *S, const cov_pos p[], int moved, int floor)
{
    /* the goal bound, when there are sets, is at least the cell bound (each
     * field cell is seen from a cell of the set, and the drone given that
     * cell is at least its reach of the field cell away; keys go to distinct
     * cells, so to distinct drones): it alone */
    if (!S->nsets)
        return cov_lb_eval(S->lb, p, moved);
    /* cov_goal_bound, the sets as cells, the last least set first (the
     * least over the sets whatever the order: the order only prunes); no
     * set's value is below floor */
    const int n = S->w->n;
    const int64_t at = S->last;
    int best = set_value(n, S->cells + at * n, p, moved, floor, -1);
    for (int64_t s = 0; s < S->nsets && best > imax(moved > 0, floor); s++) {
        if (s == at)
            continue;
        const int v = set_value(n, S->cells + s * n, p, moved, floor, best);
        if (v < best) {
            best = v;
            S->last = s;
        }
    }
    return best;
}

int cov_search_init(cov_search *S, const cov_world *w, const cov_lb *lb, const uint32_t *sets,
                    int64_t nsets, int64_t budget, cov_error *e)
{
    memset(S, 0, sizeof *S);
    S->w = w;
    S->lb = lb;
    S->sets = nsets > 0 ? sets : NULL;
    S->nsets = nsets > 0 ? nsets : 0;
    S->budget = budget < 1 ? 1 : budget;
    /* every expansion adds at most 6 nodes */
    S->cap = 1 + 6 * S->budget;
    uint64_t hsize = 1;
    while (hsize < 2 * (uint64_t)S->cap)
        hsize <<= 1;
    S->hmask = hsize - 1;
    S->node = malloc((size_t)S->cap * sizeof *S->node);
    S->pos = malloc((size_t)S->cap * (size_t)w->n * sizeof *S->pos);
    S->hash = malloc(hsize * sizeof *S->hash);
    S->heap = malloc((size_t)S->cap * sizeof *S->heap);
    if (!S->node || !S->pos || !S->hash || !S->heap) {
        cov_search_free(S);
        cov_error_fail(e, "oracle: out of memory for a search of %lld expansions",
                       (long long)budget);
        return -1;
    }
    for (uint64_t k = 0; k <= S->hmask; k++)
        S->hash[k] = -1;
    if (S->nsets) {
        S->cells = malloc((size_t)S->nsets * (size_t)w->n * sizeof *S->cells);
        if (!S->cells) {
            cov_search_free(S);
            cov_error_fail(e, "oracle: out of memory for %lld success sets", (long long)nsets);
            return -1;
        }
        for (int64_t k = 0; k < S->nsets * w->n; k++)
            S->cells[k] = pos_of(w, S->sets[k]);
    }
    return 0;
}

void cov_search_free(cov_search *S)
{
    free(S->node);
    free(S->pos);
    free(S->hash);
    free(S->heap);
    free(S->cells);
    S->cells = NULL;
    S->node = NULL;
    S->pos = NULL;
    S->hash = NULL;
    S->heap = NULL;
}

static uint64_t key_hash(const cov_pos *p, int n, int m)
{
    uint64_t h = 0x9e3779b97f4a7c15ULL ^ (uint64_t)m;
    for (int i = 0; i < n; i++) {
        h ^= (uint64_t)p[i].x | (uint64_t)p[i].y << 8 | (uint64_t)p[i].z << 16;
        h *= 0xff51afd7ed558ccdULL;
        h ^= h >> 32;
    }
    return h;
}

/* heap order: least f, then the deepest (most moves made), then the oldest */
static int before(const cov_search *S, int64_t a, int64_t b)
{
    const cov_search_node *x = &S->node[a], *y = &S->node[b];
    if (x->f != y->f)
        return x->f < y->f;
    const int64_t n = S->w->n;
    const int64_t dx = (int64_t)x->g * n + x->m, dy = (int64_t)y->g * n + y->m;
    if (dx != dy)
        return dx > dy;
    return a < b;
}

static void heap_set(cov_search *S, int64_t i, int64_t v)
{
    S->heap[i] = v;
    S->node[v].at = i;
}

static void heap_up(cov_search *S, int64_t i)
{
    const int64_t v = S->heap[i];
    while (i > 0) {
        const int64_t up = (i - 1) / 2;
        if (!before(S, v, S->heap[up]))
            break;
        heap_set(S, i, S->heap[up]);
        i = up;
    }
    heap_set(S, i, v);
}

static void heap_down(cov_search *S, int64_t i)
{
    const int64_t v = S->heap[i];
    for (;;) {
        int64_t c = 2 * i + 1;
        if (c >= S->nheap)
            break;
        if (c + 1 < S->nheap && before(S, S->heap[c + 1], S->heap[c]))
            c++;
        if (!before(S, S->heap[c], v))
            break;
        heap_set(S, i, S->heap[c]);
        i = c;
    }
    heap_set(S, i, v);
}

static int64_t heap_pop(cov_search *S)
{
    const int64_t top = S->heap[0];
    S->node[top].at = -1;
    if (--S->nheap > 0) {
        heap_set(S, 0, S->heap[S->nheap]);
        heap_down(S, 0);
    }
    return top;
}

/* The node of (p, m): its index, or -1 (then *slot is where it goes). */
static int64_t find(const cov_search *S, const cov_pos *p, int m, uint64_t *slot)
{
    const int n = S->w->n;
    uint64_t k = key_hash(p, n, m) & S->hmask;
    for (;; k = (k + 1) & S->hmask) {
        const int64_t v = S->hash[k];
        if (v < 0) {
            *slot = k;
            return -1;
        }
        if (S->node[v].m == m && !memcmp(S->pos + v * n, p, (size_t)n * sizeof *p))
            return v;
    }
}

static void clear(cov_search *S)
{
    /* the slots in use are the nodes' */
    const int n = S->w->n;
    for (int64_t v = 0; v < S->nnodes; v++) {
        uint64_t k = key_hash(S->pos + v * n, n, S->node[v].m) & S->hmask;
        while (S->hash[k] != v)
            k = (k + 1) & S->hmask;
        S->hash[k] = -1;
    }
    /* a cleared slot may have broken a probe chain of a later node: all of
     * them are cleared, so none is looked up again */
    S->nnodes = 0;
    S->nheap = 0;
}

int cov_search_run(cov_search *S, const cov_state *s, int *exact)
{
    const cov_world *w = S->w;
    const int n = w->n;
    *exact = 1;
    S->expanded = 0;
    if (cov_is_success(w, s))
        return 0;
    clear(S);
    uint64_t slot;
    (void)find(S, s->p, 0, &slot);
    memcpy(S->pos, s->p, (size_t)n * sizeof *s->p);
    S->node[0] = (cov_search_node){0, cov_search_h(S, s->p, 0, 0), 0, 0, -1};
    S->expanded = 0;
    S->hash[slot] = 0;
    S->nnodes = 1;
    S->heap[0] = 0;
    S->node[0].at = 0;
    S->nheap = 1;
    while (S->nheap > 0) {
        const int64_t u = heap_pop(S);
        const cov_search_node cur = S->node[u];
        if (cur.goal) /* a success state leaves the open list with its least g */
            return cur.g;
        if (S->expanded >= S->budget) {
            *exact = 0;
            return cur.f; /* the least f of the open list */
        }
        S->expanded++;
        const int m = cur.m;
        const int m2 = m + 1 == n ? 0 : m + 1;
        const int32_t g2 = m + 1 == n ? cur.g + 1 : cur.g;
        int stayed = 0;
        for (int a = 0; a < COV_NUM_ACTIONS; a++) {
            cov_state t;
            memcpy(t.p, S->pos + u * n, (size_t)n * sizeof t.p[0]);
            const cov_pos to = cov_move1(t.p[m], a, w->nx, w->ny, w->nz);
            int blocked = cov_same_pos(t.p[m], to); /* clipped */
            for (int j = 0; j < n; j++)
                blocked |= j != m && cov_same_pos(t.p[j], to);
            if (blocked && stayed++)
                continue; /* the same child as the first stay */
            if (!blocked)
                t.p[m] = to;
            const int64_t v = find(S, t.p, m2, &slot);
            if (v >= 0 && S->node[v].g <= g2)
                continue;
            /* f = g2: optimal when no open node has a smaller f (f never
             * drops, so none can do better than cur.f); a success state
             * already found has f > cur.f, and g2 is no less */
            const int goal = m2 == 0 && cov_is_success(w, &t);
            if (goal && g2 <= cur.f)
                return g2;
            if (v >= 0) {
                /* a shorter way to an open node (a closed one has its least g) */
                S->node[v].f -= S->node[v].g - g2;
                S->node[v].g = g2;
                if (S->node[v].at >= 0)
                    heap_up(S, S->node[v].at);
                continue;
            }
            const int64_t c = S->nnodes++;
            memcpy(S->pos + c * n, t.p, (size_t)n * sizeof t.p[0]);
            /* f never drops along an edge: h is at least the parent's
             * within a step, one less where the step ends (g + 1) */
            const int floor = imax(0, cur.f - g2);
            const int h = goal ? 0 : cov_search_h(S, t.p, m2, floor);
            S->node[c] = (cov_search_node){g2, g2 + h, m2, goal, -1};
            S->hash[slot] = c;
            S->heap[S->nheap] = c;
            S->node[c].at = S->nheap;
            heap_up(S, S->nheap++);
        }
    }
    return COV_ORACLE_UNREACHABLE;
}

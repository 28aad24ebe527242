/* The success states as sets of cells (an exact-cover search) and an
 * admissible lower bound of the optimal episode length for any team and
 * grid, in fixed memory (cov/sim.h). */
#include "cov/sim.h"

#include "cov/bits.h"

/* the assignment's drone sets are 32-bit masks */
_Static_assert(COV_MAX_DRONES <= 32, "cov_lb_eval: drone masks of 32 bits");

static int imax(int a, int b)
{
    return a > b ? a : b;
}

static int iabs(int a)
{
    return a < 0 ? -a : a;
}

static int bits_disjoint(const cov_bits *a, const uint64_t *u, int nwords)
{
    uint64_t both = 0;
    for (int k = 0; k < nwords; k++)
        both |= a->w[k] & u[k];
    return both == 0;
}

static void bits_flip(uint64_t *u, const cov_bits *a, int nwords)
{
    for (int k = 0; k < nwords; k++)
        u[k] ^= a->w[k];
}

/* ---- the success states as sets ---- */

typedef struct cover_search {
    const cov_world *w;
    uint64_t u[COV_GROUND_WORDS];   /* the cells the placed footprints see */
    uint32_t cur[COV_MAX_DRONES];   /* the positions placed, in the search's order */
    uint32_t *sets;
    int64_t cap, count, budget;
    int area;                       /* the most field cells one footprint sees */
    int span;                       /* 2 x the widest half-width */
    int stop;                       /* more than cap found, or the budget ran out */
} cover_search;

/* A lower bound of the drones that the field cells no footprint sees yet
 * need: cells pairwise more than span apart along x or y (greedily, in
 * order) need a drone each; stops past limit. */
static int drones_needed(const cover_search *S, int limit)
{
    const cov_world *w = S->w;
    int kx[COV_MAX_DRONES + 1], ky[COV_MAX_DRONES + 1], nk = 0;
    for (int j = 0; j < w->nwords && nk <= limit; j++) {
        for (uint64_t open = w->foi.w[j] & ~S->u[j]; open && nk <= limit; open &= open - 1) {
            const int c = j * 64 + cov_ctz64(open), x = c / w->ny, y = c % w->ny;
            int apart = 1;
            for (int k = 0; k < nk && apart; k++)
                apart = imax(iabs(x - kx[k]), iabs(y - ky[k])) > S->span;
            if (apart) {
                kx[nk] = x;
                ky[nk] = y;
                nk++;
            }
        }
    }
    return nk;
}

static void cover_emit(cover_search *S)
{
    if (S->count >= S->cap) {
        S->stop = 1; /* one more than the caller keeps */
        return;
    }
    for (int i = 0; i < S->w->n; i++)
        S->sets[S->count * S->w->n + i] = S->cur[i];
    S->count++;
}

/* Drones k .. n-1 once the field is covered: footprints that see no cell
 * already seen (so no field cell), at positions in increasing order from q0. */
static void cover_rest(cover_search *S, int k, uint32_t q0)
{
    const cov_world *w = S->w;
    if (k == w->n) {
        cover_emit(S);
        return;
    }
    const uint32_t P = (uint32_t)(w->nx * w->ny * (w->nz - 1));
    for (uint32_t q = q0; q < P && !S->stop; q++) {
        if (--S->budget < 0) {
            S->stop = 1;
            return;
        }
        if (!bits_disjoint(&w->fp[q], S->u, w->nwords))
            continue;
        bits_flip(S->u, &w->fp[q], w->nwords);
        S->cur[k] = q;
        cover_rest(S, k + 1, q + 1);
        bits_flip(S->u, &w->fp[q], w->nwords);
    }
}

/* Drone k covers the first field cell no footprint sees yet: each position
 * whose footprint holds it and sees no cell already seen. */
static void cover_rec(cover_search *S, int k)
{
    const cov_world *w = S->w;
    if (--S->budget < 0) {
        S->stop = 1;
        return;
    }
    int first = -1, left = 0;
    for (int j = 0; j < w->nwords; j++) {
        uint64_t open = w->foi.w[j] & ~S->u[j];
        if (open && first < 0)
            first = j * 64 + cov_ctz64(open);
        left += cov_popcount64(open);
    }
    if (first < 0) {
        cover_rest(S, k, 0);
        return;
    }
    if (k == w->n || left > (w->n - k) * S->area || drones_needed(S, w->n - k) > w->n - k)
        return;
    /* the widest footprints first: they find a cover soonest (the sets are
     * the same in any order) */
    const int cx = first / w->ny, cy = first % w->ny;
    for (int z = w->nz - 1; z >= 1 && !S->stop; z--) {
        const int h = w->half[z];
        for (int x = imax(cx - h, 0); x <= cx + h && x < w->nx && !S->stop; x++) {
            for (int y = imax(cy - h, 0); y <= cy + h && y < w->ny && !S->stop; y++) {
                const cov_pos p = {(uint8_t)x, (uint8_t)y, (uint8_t)z};
                const uint32_t q = (uint32_t)cov_pos_index(w, p);
                if (!bits_disjoint(&w->fp[q], S->u, w->nwords))
                    continue;
                bits_flip(S->u, &w->fp[q], w->nwords);
                S->cur[k] = q;
                cover_rec(S, k + 1);
                bits_flip(S->u, &w->fp[q], w->nwords);
            }
        }
    }
}

int cov_success_sets(const cov_world *w, uint32_t *sets, int64_t cap, int64_t budget,
                     int64_t *count)
{
    cover_search S;
    S.w = w;
    for (int k = 0; k < COV_GROUND_WORDS; k++)
        S.u[k] = 0;
    S.sets = sets;
    S.cap = sets ? cap : 0;
    S.count = 0;
    S.budget = budget;
    S.stop = 0;
    S.area = 0;
    S.span = 0;
    for (int z = 1; z < w->nz; z++) {
        const int side = 2 * w->half[z] + 1;
        S.area = imax(S.area, side * side);
        S.span = imax(S.span, 2 * w->half[z]);
    }
    cover_rec(&S, 0);
    *count = S.count;
    if (S.stop)
        return S.budget < 0 ? COV_SETS_BUDGET : COV_SETS_MORE;
    return S.count > 0 ? COV_SETS_ALL : COV_SETS_NONE;
}

int cov_any_success(const cov_world *w)
{
    int64_t count;
    switch (cov_success_sets(w, 0, 0, COV_ANY_SUCCESS_BUDGET, &count)) {
    case COV_SETS_NONE: return 0;
    case COV_SETS_BUDGET: return -1;
    default: return 1; /* COV_SETS_MORE: the first one found */
    }
}

/* ---- the lower bound ---- */

void cov_lb_init(cov_lb *b, const cov_world *w)
{
    b->n = w->n;
    b->nx = w->nx;
    b->ny = w->ny;
    b->nz = w->nz;
    /* reach[(z - 1, dx, dy)]: the fewest moves from altitude z to a position
     * whose footprint holds a ground cell dx, dy cells away (L1 over the
     * altitudes z' of the x and y distance beyond z''s half-width) */
    int hmax = 0;
    for (int z = 1; z < w->nz; z++) {
        hmax = imax(hmax, w->half[z]);
        for (int dx = 0; dx < w->nx; dx++) {
            for (int dy = 0; dy < w->ny; dy++) {
                int best = -1;
                for (int z2 = 1; z2 < w->nz; z2++) {
                    const int h = w->half[z2];
                    const int m = iabs(z - z2) + imax(dx - h, 0) + imax(dy - h, 0);
                    best = best < 0 || m < best ? m : best;
                }
                b->reach[((z - 1) * w->nx + dx) * w->ny + dy] = (uint16_t)best;
            }
        }
    }
    /* the keys: field cells pairwise more than 2 hmax apart along x or y, so
     * that no footprint holds two of them; farthest first, from the first
     * field cell */
    int ncells = 0;
    for (int c = 0; c < w->nx * w->ny; c++) {
        if ((w->foi.w[c >> 6] >> (c & 63)) & 1) {
            b->cx[ncells] = (uint8_t)(c / w->ny);
            b->cy[ncells] = (uint8_t)(c % w->ny);
            ncells++;
        }
    }
    b->ncells = ncells;
    b->nkeys = 0;
    while (b->nkeys <= w->n && b->nkeys < ncells) {
        int pick = -1, far = -1;
        for (int c = b->nkeys; c < ncells; c++) {
            int d = 1 << 30;
            for (int k = 0; k < b->nkeys; k++) {
                const int e = imax(iabs(b->cx[c] - b->cx[k]), iabs(b->cy[c] - b->cy[k]));
                d = e < d ? e : d;
            }
            if (d > 2 * hmax && d > far) {
                far = d;
                pick = c;
            }
        }
        if (pick < 0)
            break;
        /* keys first in the list of cells */
        const uint8_t tx = b->cx[pick], ty = b->cy[pick];
        b->cx[pick] = b->cx[b->nkeys];
        b->cy[pick] = b->cy[b->nkeys];
        b->cx[b->nkeys] = tx;
        b->cy[b->nkeys] = ty;
        b->nkeys++;
    }
}

int cov_lb_separated(const cov_lb *b)
{
    return b->nkeys > b->n;
}

static inline int lb_cost(const cov_lb *b, cov_pos p, int cx, int cy)
{
    return b->reach[(((int)p.z - 1) * b->nx + iabs(cx - (int)p.x)) * b->ny + iabs(cy - (int)p.y)];
}

/* Kuhn's augmenting path from key k over adj (drones per key); match[d] =
 * the key drone d serves, or -1. */
static int augment(const uint32_t adj[], int k, int match[], uint32_t *seen)
{
    for (uint32_t a = adj[k] & ~*seen; a; a &= a - 1) {
        const int d = cov_ctz64(a);
        *seen |= (uint32_t)1 << d;
        if (match[d] < 0 || augment(adj, match[d], match, seen)) {
            match[d] = k;
            return 1;
        }
    }
    return 0;
}

int cov_lb_eval(const cov_lb *b, const cov_pos p[], int moved)
{
    const int n = b->n;
    /* cost[k][d]: the steps drone d needs to see key k (one more for a drone
     * that has moved in the step under way) */
    int cost[COV_MAX_DRONES + 1][COV_MAX_DRONES];
    int t = moved > 0;
    for (int k = 0; k < b->nkeys && k < n; k++) {
        int lo = 1 << 30;
        for (int d = 0; d < n; d++) {
            cost[k][d] = lb_cost(b, p[d], b->cx[k], b->cy[k]) + (d < moved);
            lo = cost[k][d] < lo ? cost[k][d] : lo;
        }
        t = imax(t, lo);
    }
    /* the keys need distinct drones: the smallest t at which every key has
     * a drone of its own within t steps (bottleneck assignment) */
    const int nk = b->nkeys < n ? b->nkeys : n;
    for (; nk > 1; t++) {
        uint32_t adj[COV_MAX_DRONES + 1];
        for (int k = 0; k < nk; k++) {
            adj[k] = 0;
            for (int d = 0; d < n; d++)
                adj[k] |= (uint32_t)(cost[k][d] <= t) << d;
        }
        int match[COV_MAX_DRONES], ok = 1;
        for (int d = 0; d < n; d++)
            match[d] = -1;
        for (int k = 0; k < nk && ok; k++) {
            uint32_t seen = 0;
            ok = augment(adj, k, match, &seen);
        }
        if (ok)
            break;
    }
    /* every field cell needs some drone: max over cells of the nearest */
    for (int c = 0; c < b->ncells; c++) {
        int lo = 1 << 30;
        for (int d = 0; d < n && lo > t; d++) {
            const int v = lb_cost(b, p[d], b->cx[c], b->cy[c]) + (d < moved);
            lo = v < lo ? v : lo;
        }
        t = lo > t ? lo : t;
    }
    return t;
}

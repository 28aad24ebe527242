/* method = improved: a factored linear Q on the joint afterstate, its size
 * growing with the number of drone pairs instead of 6^n (docs/design.md,
 * "The improved method"). The moves are deterministic and known to the
 * drones (cov/moves.h), so joint action A from state S leads to the
 * afterstate S' = move(S, A), and every (S, A) with the same S' shares its
 * value:
 *   Q_j(S, A) = V_j(S') = sum_d U_j[d][cell(s'_d)]
 *                       + sum_{d<e} P_j[(d,e)][off(s'_e - s'_d)]
 *                       (+ C_j[(d,e)][cell(s'_d), cell(s'_e)])
 *                       (+ W_j[gap(S')], view: the map's gap, map.c)
 * U: one-hot of drone d's own cell after its own action; P: one-hot of the
 * relative offset of drone e from drone d after both their actions (dx, dy
 * clipped to +-COV_REL_MAX, dz exact); C: the pair's two cells, when they
 * fit COV_IMP_PCELL_MAX. */
#include "agent_impl.h"

#include <float.h>
#include <stddef.h>
#include <string.h>

#include "cov/moves.h"

void imp_layout(struct cov_agent_ws *w, const cov_agent_params *p)
{
    w->ncell = p->nx * p->ny * p->nz;
    w->rx = p->nx - 1 < COV_REL_MAX ? p->nx - 1 : COV_REL_MAX;
    w->ry = p->ny - 1 < COV_REL_MAX ? p->ny - 1 : COV_REL_MAX;
    w->noff = (2 * w->rx + 1) * (2 * w->ry + 1) * (2 * p->nz - 1);
    w->npair = p->n * (p->n - 1) / 2;
    w->share = p->method == COV_METHOD_IMPROVED && p->share;
    w->ulen = (w->share ? 1 : p->n) * w->ncell;
    w->npt = w->share ? (w->npair > 0) : w->npair;
    w->flen0 = w->ulen + w->npt * w->noff;
    /* the pairs' joint cells, when they fit the compiled budget */
    w->pcell = (uint64_t)w->npt * (uint64_t)w->ncell * (uint64_t)w->ncell <=
               (uint64_t)COV_IMP_PCELL_MAX; /* in 64 bits: 255^3 cells squared overflow int */
    w->wbase = w->flen0 + (w->pcell ? w->npt * w->ncell * w->ncell : 0);
    w->mbase = w->wbase + COV_IMP_GAP;
}

/* Position t after action k alone (cov/moves.h: the simulator's rule). */
static inline cov_pos imp_move1(const cov_agent *a, cov_pos t, int k)
{
    return cov_move1(t, k, a->p.nx, a->p.ny, a->p.nz);
}

static inline int imp_cell(const cov_agent *a, cov_pos q)
{
    return ((int)q.x * a->p.ny + (int)q.y) * a->p.nz + (int)q.z;
}

/* P's entry of pair p (drones d < e) at positions u of d and v of e */
static inline int imp_pair_entry(const cov_agent *a, int p, cov_pos u, cov_pos v)
{
    int dx = (int)v.x - (int)u.x, dy = (int)v.y - (int)u.y, dz = (int)v.z - (int)u.z;
    dx = dx < -a->ws->rx ? -a->ws->rx : dx > a->ws->rx ? a->ws->rx : dx;
    dy = dy < -a->ws->ry ? -a->ws->ry : dy > a->ws->ry ? a->ws->ry : dy;
    int off = ((dx + a->ws->rx) * (2 * a->ws->ry + 1) + (dy + a->ws->ry)) * (2 * a->p.nz - 1) +
              (dz + a->p.nz - 1);
    if (a->ws->share) {
        /* the pair's other order has the offset's negation: noff - 1 - off */
        const int neg = a->ws->noff - 1 - off;
        return a->ws->ulen + (off < neg ? off : neg);
    }
    return a->ws->ulen + p * a->ws->noff + off;
}

/* The pair's joint-cell entry (a->ws->pcell), after P */
static inline int imp_pcell_entry(const cov_agent *a, int p, cov_pos u, cov_pos v)
{
    const int cu = imp_cell(a, u), cv = imp_cell(a, v);
    if (a->ws->share)
        return a->ws->flen0 + (cu < cv ? cu * a->ws->ncell + cv : cv * a->ws->ncell + cu);
    return a->ws->flen0 + (p * a->ws->ncell + cu) * a->ws->ncell + cv;
}

/* U's entry of drone d at cell c */
static inline int imp_u_entry(const cov_agent *a, int d, int c)
{
    return a->ws->share ? c : d * a->ws->ncell + c;
}

/* Twice the ground cells two footprints share, for every pair of slots:
 * go[ke][kd] for the footprints ru[kd] of drone d and rv[ke] of drone e. */
static void view_pair_overlaps(int ru[][4], int rv[][4], int32_t go[COV_IMP_SLOTS][COV_IMP_SLOTS])
{
    for (int ke = 0; ke < COV_IMP_SLOTS; ke++)
        for (int kd = 0; kd < COV_IMP_SLOTS; kd++)
            go[ke][kd] = 2 * map_rect_overlap(ru[kd], rv[ke]);
}

static void imp_joint_geometry(const cov_agent *a, imp_local *L);

_Static_assert(COV_IMP_GAP <= 256, "the geometry keeps a gap's W index in a byte (gidx)");

static void imp_local_init(const cov_agent *a, const cov_state *s, imp_local *L)
{
    const int n = a->p.n, S = COV_IMP_SLOTS;
    int rect[COV_MAX_DRONES][COV_IMP_SLOTS][4]; /* view: each slot's footprint */
    L->near = 0;
    for (int d = 0; d < n; d++) {
        for (int k = 0; k < S; k++) {
            L->at[d][k] = k < COV_NUM_ACTIONS ? imp_move1(a, s->p[d], k) : s->p[d];
            L->ub[d][k] = imp_cell(a, L->at[d][k]);
            L->ix[d * S + k] = imp_u_entry(a, d, L->ub[d][k]);
            L->ix2[d * S + k] = -1;
            L->gm[d][k] = a->view ? a->ws->vcell[L->ub[d][k]] : 0;
            if (a->view)
                map_rect(a, L->at[d][k], rect[d][k]);
        }
    }
    int32_t *ix = L->ix + n * S, *ix2 = L->ix2 + n * S;
    for (int d = 0, p = 0; d < n; d++) {
        for (int e = d + 1; e < n; e++, p++) {
            /* into local arrays first: a store into L could change a's
             * layout as far as the compiler knows, which would then be read
             * again for every entry */
            int32_t pe[COV_IMP_SLOTS * COV_IMP_SLOTS], pc[COV_IMP_SLOTS * COV_IMP_SLOTS];
            cov_pos ud[COV_IMP_SLOTS], ve[COV_IMP_SLOTS];
            for (int k = 0; k < S; k++) {
                ud[k] = L->at[d][k];
                ve[k] = L->at[e][k];
            }
            const int pcell = a->ws->pcell;
            for (int ke = 0; ke < S; ke++) {
                for (int kd = 0; kd < S; kd++) {
                    const int k = ke * S + kd; /* d's slot fastest */
                    pe[k] = imp_pair_entry(a, p, ud[kd], ve[ke]);
                    pc[k] = pcell ? imp_pcell_entry(a, p, ud[kd], ve[ke]) : -1;
                }
            }
            for (int k = 0; k < S * S; k++) {
                ix[p * S * S + k] = pe[k];
                ix2[p * S * S + k] = pc[k];
            }
            if (a->view)
                view_pair_overlaps(rect[d], rect[e], L->go[p]);
            /* the pair's blocking actions: a target on the other's cell
             * before or after its move */
            uint64_t m = 0;
            const int dx = (int)s->p[d].x - (int)s->p[e].x, dy = (int)s->p[d].y - (int)s->p[e].y,
                      dz = (int)s->p[d].z - (int)s->p[e].z;
            const int l1 = (dx < 0 ? -dx : dx) + (dy < 0 ? -dy : dy) + (dz < 0 ? -dz : dz);
            for (int ad = 0; l1 <= 2 && ad < COV_NUM_ACTIONS; ad++) {
                for (int ae = 0; ae < COV_NUM_ACTIONS; ae++) {
                    cov_pos td = L->at[d][ad], te = L->at[e][ae];
                    if (cov_same_pos(td, s->p[e]) || cov_same_pos(td, te) || cov_same_pos(te, s->p[d]))
                        m |= (uint64_t)1 << (ad * COV_NUM_ACTIONS + ae);
                }
            }
            L->conf[p] = m;
            L->near |= m != 0;
            /* the same by e's action: bit a_d of cm[p][a_e] */
            for (int ae = 0; ae < COV_NUM_ACTIONS; ae++) {
                uint8_t b = 0;
                for (int ad = 0; ad < COV_NUM_ACTIONS; ad++)
                    b |= (uint8_t)((m >> (ad * COV_NUM_ACTIONS + ae) & 1u) << ad);
                L->cm[p][ae] = b;
            }
        }
    }
    imp_joint_geometry(a, L);
}

/* The geometry of s is the cached one (a->ws->lc). */
static int imp_local_is(const cov_agent *a, const cov_state *s)
{
    if (!a->ws->lc_valid)
        return 0;
    for (int d = 0; d < a->p.n; d++)
        if (!cov_same_pos(a->ws->lc_state.p[d], s->p[d]))
            return 0;
    return 1;
}

/* The geometry of s: the cached one, else computed into the workspace's
 * other (scratch: a const agent's workspace is still writable). */
static const imp_local *imp_local_of(const cov_agent *a, const cov_state *s)
{
    if (imp_local_is(a, s))
        return a->ws->lc;
    imp_local_init(a, s, a->ws->lt);
    return a->ws->lt;
}

/* The geometry of s, cached (computed once per state, map and camera). */
static const imp_local *imp_local_cached(cov_agent *a, const cov_state *s)
{
    if (!imp_local_is(a, s)) {
        imp_local_init(a, s, a->ws->lc);
        a->ws->lc_state = *s;
        a->ws->lc_valid = 1;
    }
    return a->ws->lc;
}

void imp_local_keep(cov_agent *a, const cov_state *s)
{
    (void)imp_local_cached(a, s);
}

/* A pair (d, e > d) of the joint action with digits dig can block a move. */
static inline int imp_conflict_level(int n, const imp_local *L, const int dig[], int d)
{
    const int p0 = d * n - d * (d + 1) / 2 - d - 1; /* pair (d, e) is p0 + e */
    int c = 0;
    for (int e = d + 1; e < n; e++)
        c |= (int)(L->conf[p0 + e] >> (dig[d] * COV_NUM_ACTIONS + dig[e]) & 1u);
    return c;
}

/* A move of the joint action with digits dig can be blocked. */
static inline int imp_conflict(int n, const imp_local *L, const int dig[])
{
    for (int d = 0, p = 0; d < n; d++)
        for (int e = d + 1; e < n; e++, p++)
            if (L->conf[p] >> (dig[d] * COV_NUM_ACTIONS + dig[e]) & 1u)
                return 1;
    return 0;
}

static int imp_slots_blocked(const cov_agent *a, const imp_local *L, const int dig[],
                             int slot[]);

/* The slot of every drone after the joint action with digits dig: the
 * simulator's rule (drones move in order; a drone whose target cell holds
 * another drone, moved or not, stays). */
static void imp_slots(const cov_agent *a, const imp_local *L, const int dig[], int slot[])
{
    const int n = a->p.n;
    if (!L->near || !imp_conflict(n, L, dig)) {
        for (int d = 0; d < n; d++)
            slot[d] = dig[d];
        return;
    }
    imp_slots_blocked(a, L, dig, slot);
}

/* imp_slots of a joint action with a move that can be blocked (cells
 * compared as their cells ub[d][k]); returns whether a move is blocked
 * indeed. */
static int imp_slots_blocked(const cov_agent *a, const imp_local *L, const int dig[], int slot[])
{
    const int n = a->p.n;
    int cur[COV_MAX_DRONES], any = 0;
    for (int d = 0; d < n; d++)
        cur[d] = L->ub[d][COV_NUM_ACTIONS];
    for (int i = 0; i < n; i++) {
        const int t = L->ub[i][dig[i]];
        int blocked = 0;
        for (int j = 0; j < n; j++)
            blocked |= (j != i) & (cur[j] == t);
        any |= blocked;
        if (blocked) {
            slot[i] = COV_NUM_ACTIONS;
        } else {
            cur[i] = t;
            slot[i] = dig[i];
        }
    }
    return any;
}

/* Drone j's tables at a state: t[d 7 + k] = U[d][cell of slot k], then
 * t[7 n + p 49 + k_d 7 + k_e] = P[p][offset of slots k_d, k_e] (+ the
 * pair's joint cells). */
static void imp_tables(const cov_agent *a, const cov_real *th, const imp_local *L, double *t)
{
    const int nu = a->p.n * COV_IMP_SLOTS, tl = nu + a->ws->npair * COV_IMP_SLOTS * COV_IMP_SLOTS;
    for (int k = 0; k < nu; k++)
        t[k] = (double)th[L->ix[k]];
    if (a->ws->pcell) {
        for (int k = nu; k < tl; k++)
            t[k] = (double)th[L->ix[k]] + (double)th[L->ix2[k]];
    } else {
        for (int k = nu; k < tl; k++)
            t[k] = (double)th[L->ix[k]];
    }
    if (a->view)
        for (int k = 0; k < COV_IMP_GAP; k++)
            t[tl + k] = (double)th[a->ws->wbase + k];
}

/* W's place in the tables (after U and P) */
static inline int imp_w_at(const cov_agent *a)
{
    return a->p.n * COV_IMP_SLOTS + a->ws->npair * COV_IMP_SLOTS * COV_IMP_SLOTS;
}

static inline int imp_tab_len(const cov_agent *a)
{
    return imp_w_at(a) + (a->view ? COV_IMP_GAP : 0);
}

/* Index of pair (d, e), d < e, among n drones. */
static inline int pair_index(int n, int d, int e)
{
    return d * n - d * (d + 1) / 2 + (e - d - 1);
}

/* The partial sum of drones d .. n-1 given the one of d+1 .. n-1:
 * drone d's own term, then its pairs with e = d+1 .. n-1 in order. */
static inline double imp_level(int n, const double *t, const int sl[], int d, double above)
{
    const int S = COV_IMP_SLOTS;
    const double *pt = t + n * S;
    double v = above + t[d * S + sl[d]];
    for (int e = d + 1; e < n; e++)
        v += pt[pair_index(n, d, e) * S * S + sl[e] * S + sl[d]];
    return v;
}

/* The gap of the afterstate with slots sl (view). */
static inline int imp_gap(const cov_agent *a, const imp_local *L, const int sl[])
{
    const int n = a->p.n;
    int g = a->ws->map_cells;
    for (int d = 0, p = 0; d < n; d++) {
        g -= L->gm[d][sl[d]];
        for (int e = d + 1; e < n; e++, p++)
            g += L->go[p][sl[e]][sl[d]];
    }
    return map_gap_index(g);
}

/* The value of the afterstate with slots sl from tables t: the levels,
 * then (view) W's entry of its gap. */
static double imp_value(const cov_agent *a, const imp_local *L, const double *t, const int sl[])
{
    const int n = a->p.n;
    double v = 0.0;
    for (int d = n - 1; d >= 0; d--)
        v = imp_level(n, t, sl, d, v);
    if (a->view)
        v += t[imp_w_at(a) + imp_gap(a, L, sl)];
    return v;
}

/* The gap's terms of drone d and its pairs with e > d, added to those of
 * d+1 .. n-1 */
static inline int imp_gap_level(int n, const imp_local *L, const int dig[], int d, int above)
{
    int g = above - L->gm[d][dig[d]];
    for (int e = d + 1; e < n; e++)
        g += L->go[pair_index(n, d, e)][dig[e]][dig[d]];
    return g;
}

static void joint_digits(int n, int joint, int dig[])
{
    uint8_t act[COV_MAX_DRONES];
    cov_joint_decode(n, joint, act);
    for (int d = 0; d < n; d++)
        dig[d] = act[d];
}

/* Q of one joint action from the tables of its state. */
static double imp_joint_value(const cov_agent *a, const imp_local *L, const double *t, int joint)
{
    int dig[COV_MAX_DRONES] = {0}, sl[COV_MAX_DRONES];
    joint_digits(a->p.n, joint, dig);
    imp_slots(a, L, dig, sl);
    return imp_value(a, L, t, sl);
}

/* The odometer of joint actions whose digit 0 (drone 0's action) is
 * enumerated apart: the next digits 1 .. n-1 (the caller stops at the last
 * joint action); returns the highest digit that changed (every digit from
 * it down to 1 did). */
static inline int imp_next_digits(int dig[])
{
    int l = 1;
    while (++dig[l] == COV_NUM_ACTIONS) {
        dig[l] = 0;
        l++;
    }
    return l;
}

/* The geometry's per-joint-action part (gidx, blk), in joint order: digit
 * 0, the fastest, is added last so only the changed levels are recomputed. */
static void imp_joint_geometry(const cov_agent *a, imp_local *L)
{
    const int n = a->p.n, nj = a->nj, view = a->view;
    int dig[COV_MAX_DRONES] = {0};
    /* cpart[d]: a pair (d', e), d <= d' < e, can block at these digits */
    int cpart[COV_MAX_DRONES + 1];
    /* gpart[d]: the gap's terms of drones d .. n-1 (view) */
    int gpart[COV_MAX_DRONES + 1];
    cpart[n] = 0;
    gpart[n] = a->ws->map_cells;
    for (int d = n - 1; d >= 1; d--) {
        cpart[d] = cpart[d + 1] | (L->near && imp_conflict_level(n, L, dig, d));
        gpart[d] = view ? imp_gap_level(n, L, dig, d, gpart[d + 1]) : 0;
    }
    for (int A = 0, grp = 0;; grp++) {
        const int c1 = cpart[1 < n ? 1 : n];
        if (view) {
            int g[COV_NUM_ACTIONS];
            const int g1 = gpart[1 < n ? 1 : n];
            for (int a0 = 0; a0 < COV_NUM_ACTIONS; a0++)
                g[a0] = g1 - L->gm[0][a0];
            for (int e = 1; e < n; e++)
                for (int a0 = 0; a0 < COV_NUM_ACTIONS; a0++)
                    g[a0] += L->go[e - 1][dig[e]][a0];
            for (int a0 = 0; a0 < COV_NUM_ACTIONS; a0++)
                L->gidx[A + a0] = (uint8_t)map_gap_index(g[a0]);
        } else {
            for (int a0 = 0; a0 < COV_NUM_ACTIONS; a0++)
                L->gidx[A + a0] = 0;
        }
        unsigned c0 = 0, m = 0;
        for (int e = 1; e < n; e++)
            c0 |= L->cm[e - 1][dig[e]];
        if (c1 || c0) {
            /* a joint action whose move can be blocked: is it? Drone 0
             * moves first, so with no pair (0, e) that can block at a_0 it
             * moves, and blocks no one: then only the other drones can be
             * blocked, by each other, the same for every such a_0 (found
             * once, at the first) */
            int free_done = 0, free_blocked = 0;
            for (int a0 = 0; a0 < COV_NUM_ACTIONS; a0++) {
                int sl[COV_MAX_DRONES], b;
                if (c0 >> a0 & 1u) {
                    dig[0] = a0;
                    b = imp_slots_blocked(a, L, dig, sl);
                } else if (c1) {
                    if (!free_done) {
                        dig[0] = a0;
                        free_blocked = imp_slots_blocked(a, L, dig, sl);
                        free_done = 1;
                    }
                    b = free_blocked;
                } else {
                    b = 0;
                }
                m |= (unsigned)b << a0;
            }
            dig[0] = 0;
        }
        L->blk[grp] = (uint8_t)m;
        A += COV_NUM_ACTIONS;
        if (A >= nj)
            break;
        const int l = imp_next_digits(dig);
        for (int d = l; d >= 1; d--) {
            cpart[d] = cpart[d + 1] | (L->near && imp_conflict_level(n, L, dig, d));
            gpart[d] = view ? imp_gap_level(n, L, dig, d, gpart[d + 1]) : 0;
        }
    }
}

/* Every joint action's value from tables t, in joint order: out[A] if out
 * is not NULL; returns the maximum. Digit 0, the fastest, is added last so
 * only the changed levels are recomputed; a joint action with a move that
 * is blocked (the geometry's blk) is valued on its own slots. Each value has
 * the same bits as imp_value's. */
static double imp_enumerate(const cov_agent *a, const imp_local *L, const double *t, double *out)
{
    const int n = a->p.n, nj = a->nj, S = COV_IMP_SLOTS;
    int dig[COV_MAX_DRONES] = {0};
    double part[COV_MAX_DRONES + 1];
    const int view = a->view;
    const double *wt = t + imp_w_at(a);
    part[n] = 0.0;
    for (int d = n - 1; d >= 1; d--)
        part[d] = imp_level(n, t, dig, d, part[d + 1]);
    const double *pt = t + n * S;
    double best = 0.0;
    for (int A = 0, grp = 0;; grp++) {
        /* drone 0's six actions at the other drones' digits: level 0 of
         * imp_level (its own term, then its pairs in order), side by side */
        const double p1 = part[1 < n ? 1 : n];
        double v[COV_NUM_ACTIONS];
        for (int a0 = 0; a0 < COV_NUM_ACTIONS; a0++)
            v[a0] = p1 + t[a0];
        for (int e = 1; e < n; e++) {
            /* pair (0, e) is e - 1; drone 0's slot is the fastest index */
            const double *row = pt + (e - 1) * S * S + dig[e] * S;
            for (int a0 = 0; a0 < COV_NUM_ACTIONS; a0++)
                v[a0] += row[a0];
        }
        if (view) {
            const uint8_t *gi = L->gidx + A;
            for (int a0 = 0; a0 < COV_NUM_ACTIONS; a0++)
                v[a0] += wt[gi[a0]];
        }
        const unsigned m = L->blk[grp];
        for (int a0 = 0; m && a0 < COV_NUM_ACTIONS; a0++) {
            if (m >> a0 & 1u) {
                /* a move blocked indeed: the value of its own afterstate */
                int sl[COV_MAX_DRONES];
                dig[0] = a0;
                imp_slots_blocked(a, L, dig, sl);
                v[a0] = imp_value(a, L, t, sl);
            }
        }
        for (int a0 = 0; a0 < COV_NUM_ACTIONS; a0++, A++) {
            if (out)
                out[A] = v[a0];
            if (A == 0 || v[a0] > best)
                best = v[a0];
        }
        dig[0] = 0;
        if (A >= nj)
            break;
        const int l = imp_next_digits(dig);
        for (int d = l; d >= 1; d--)
            part[d] = imp_level(n, t, dig, d, part[d + 1]);
    }
    return best;
}

/* The afterstate of (s, joint) by the simulator's rule, without the tables. */
static void imp_after(const cov_agent *a, const cov_state *s, int joint, cov_pos at[])
{
    const int n = a->p.n;
    uint8_t act[COV_MAX_DRONES];
    for (int d = 0; d < n; d++)
        at[d] = s->p[d];
    cov_joint_decode(n, joint, act);
    cov_moves_apply(n, a->p.nx, a->p.ny, a->p.nz, at, act);
}

/* The gap's W index of the afterstate at[] (as imp_gap). */
static int imp_gap_at(const cov_agent *a, const cov_pos at[])
{
    const int n = a->p.n, ny = a->p.ny, nz = a->p.nz;
    int g = a->ws->map_cells;
    for (int d = 0; d < n; d++) {
        g -= a->ws->vcell[((int)at[d].x * ny + (int)at[d].y) * nz + (int)at[d].z];
        for (int e = d + 1; e < n; e++)
            g += 2 * map_overlap(a, at[d], at[e]);
    }
    return map_gap_index(g);
}

/* Q_j(s, joint) from its afterstate's entries, in imp_value's order of
 * additions (the same bits as the value from the tables). */
cov_real imp_q(const cov_agent *a, int j, const cov_state *s, int joint)
{
    const int n = a->p.n;
    const cov_real *th = a->theta[j];
    cov_pos at[COV_MAX_DRONES];
    imp_after(a, s, joint, at);
    double v = 0.0;
    for (int d = n - 1; d >= 0; d--) {
        v = v + (double)th[imp_u_entry(a, d, imp_cell(a, at[d]))];
        for (int e = d + 1; e < n; e++) {
            const int p = pair_index(n, d, e);
            double w = (double)th[imp_pair_entry(a, p, at[d], at[e])];
            if (a->ws->pcell)
                w += (double)th[imp_pcell_entry(a, p, at[d], at[e])];
            v += w;
        }
    }
    if (a->view)
        v += (double)th[a->ws->wbase + imp_gap_at(a, at)];
    return (cov_real)v;
}

double imp_qmax(const cov_agent *a, int j, const cov_state *s)
{
    double *t = a->ws->ttab; /* scratch */
    const imp_local *L = imp_local_of(a, s);
    imp_tables(a, a->theta[j], L, t);
    return imp_enumerate(a, L, t, NULL);
}

/* No entry of a table is a NaN. */
static int no_nan(const double *x, int count)
{
    int real = 1;
    for (int k = 0; k < count; k++)
        real &= x[k] == x[k];
    return real;
}

/* The bytes of two tables agree (equal values could differ in the sign of
 * a zero). Tables that hold a NaN are taken as different (which is safe):
 * two tables are the same when their bytes agree and x has no NaN, which
 * the caller checks once (no_nan). */
static int same_bytes(const double *x, const double *y, int count)
{
    return memcmp(x, y, (size_t)count * sizeof *x) == 0;
}

/* Pure joint action A is a correlated equilibrium of the stage game: no
 * drone i gains by deviating alone, on its own tables (NaN fails). */
static int imp_pure_ok(const cov_agent *a, const imp_local *L, int joint)
{
    const int n = a->p.n;
    for (int i = 0, stride = 1; i < n; i++, stride *= COV_NUM_ACTIONS) {
        const double *t = AG_TAB(a, i);
        double q = imp_joint_value(a, L, t, joint);
        int own = joint / stride % COV_NUM_ACTIONS;
        for (int b = 0; b < COV_NUM_ACTIONS; b++) {
            if (b == own)
                continue;
            double qb = imp_joint_value(a, L, t, joint + (b - own) * stride);
            if (!(qb <= q))
                return 0;
        }
    }
    return 1;
}

/* The joint action with digits dig leaves every drone where it is (each
 * move clipped at the grid's edge or blocked). */
static int imp_stays(const cov_agent *a, const imp_local *L, const cov_state *s, const int dig[])
{
    int sl[COV_MAX_DRONES];
    imp_slots(a, L, dig, sl);
    for (int d = 0; d < a->p.n; d++)
        if (!cov_same_pos(L->at[d][sl[d]], s->p[d]))
            return 0;
    return 1;
}

/* The joint actions that leave every drone where it is, into a->ws->cand;
 * returns their count, 0 when every joint action does (then none is
 * avoided). A stay can only come from moves that are clipped or can be
 * blocked (near), so only the product of those actions is searched. */
static int imp_find_stays(cov_agent *a, const imp_local *L, const cov_state *s)
{
    const int n = a->p.n;
    unsigned cand[COV_MAX_DRONES];
    for (int d = 0; d < n; d++) {
        cand[d] = 0;
        for (int k = 0; k < COV_NUM_ACTIONS; k++)
            cand[d] |= (unsigned)cov_same_pos(L->at[d][k], s->p[d]) << k;
    }
    if (L->near) {
        for (int d = 0, p = 0; d < n; d++) {
            for (int e = d + 1; e < n; e++, p++) {
                for (int k = 0; k < COV_NUM_ACTIONS * COV_NUM_ACTIONS; k++) {
                    if (L->conf[p] >> k & 1u) {
                        cand[d] |= 1u << (k / COV_NUM_ACTIONS);
                        cand[e] |= 1u << (k % COV_NUM_ACTIONS);
                    }
                }
            }
        }
    }
    for (int d = 0; d < n; d++)
        if (cand[d] == 0)
            return 0; /* drone d moves whatever it does */
    /* every joint action of the candidates' product, as an odometer */
    int dig[COV_MAX_DRONES], nst = 0;
    for (int d = 0; d < n; d++) {
        dig[d] = 0;
        while (!(cand[d] >> dig[d] & 1u))
            dig[d]++;
    }
    for (;;) {
        if (imp_stays(a, L, s, dig)) {
            uint8_t act[COV_MAX_DRONES];
            for (int d = 0; d < n; d++)
                act[d] = (uint8_t)dig[d];
            a->ws->cand[nst++] = cov_joint_encode(n, act);
        }
        int d = 0;
        for (; d < n; d++) {
            do
                dig[d]++;
            while (dig[d] < COV_NUM_ACTIONS && !(cand[d] >> dig[d] & 1u));
            if (dig[d] < COV_NUM_ACTIONS)
                break;
            dig[d] = 0;
            while (!(cand[d] >> dig[d] & 1u))
                dig[d]++;
        }
        if (d == n)
            break;
    }
    return nst == a->nj ? 0 : nst;
}

/* avoid_stay: the values v[A] of the joint actions that leave every drone
 * where it is become -DBL_MAX, unless every joint action does; returns the
 * new maximum (best if no maximum was dropped). The stays stay in a->ws->cand
 * (their count in *count). */
static double imp_drop_stays(cov_agent *a, const imp_local *L, const cov_state *s, double *v,
                             double best, int *count)
{
    const int nst = imp_find_stays(a, L, s);
    *count = nst;
    if (nst == 0)
        return best;
    int dropped_best = 0;
    for (int k = 0; k < nst; k++) {
        dropped_best |= v[a->ws->cand[k]] == best;
        v[a->ws->cand[k]] = -DBL_MAX;
    }
    if (!dropped_best)
        return best;
    double b = -DBL_MAX;
    for (int A = 0; A < a->nj; A++)
        if (v[A] > b)
            b = v[A];
    return b;
}

/* AG_TAB(a, n) = the sum of the n drones' tables AG_TAB(a, 0 .. n-1), in order */
static void imp_sum_tables(cov_agent *a, int tl)
{
    const int n = a->p.n;
    double *sum = AG_TAB(a, n);
    for (int k = 0; k < tl; k++) {
        sum[k] = AG_TAB(a, 0)[k];
        for (int j = 1; j < n; j++)
            sum[k] += AG_TAB(a, j)[k];
    }
}

void imp_decide_greedy(cov_agent *a, const cov_state *s, cov_rng *rng, cov_decision *d)
{
    const int n = a->p.n, nj = a->nj, tl = imp_tab_len(a);
    const imp_local *L = imp_local_cached(a, s);
    double *sum = AG_TAB(a, n);
    imp_tables(a, a->theta[0], L, AG_TAB(a, 0));
    int same = no_nan(AG_TAB(a, 0), tl);
    for (int j = 1; j < n; j++) {
        imp_tables(a, a->theta[j], L, AG_TAB(a, j));
        same = same && same_bytes(AG_TAB(a, j), AG_TAB(a, 0), tl);
    }
    /* the summed tables (the welfare), needed unless every drone's are the same */
    if (!same)
        imp_sum_tables(a, tl);
    int nc = 0, nst = 0;
    double best;
    if (same) {
        /* identical interest (every drone's tables equal, as with the global
         * reward): Q_j = Q_0 bit for bit, so every maximum of Q_0 maximises
         * the welfare n Q_0 and no drone gains by deviating: a pure uCE
         * (with avoid_stay: of the game without the stays) */
        best = imp_enumerate(a, L, AG_TAB(a, 0), a->ws->prob);
        if (a->p.avoid_stay)
            best = imp_drop_stays(a, L, s, a->ws->prob, best, &nst);
        for (int A = 0; A < nj; A++) {
            if (a->ws->prob[A] == best)
                a->ws->cand[nc++] = A;
        }
    } else {
        best = imp_enumerate(a, L, sum, a->ws->prob);
        if (a->p.avoid_stay)
            best = imp_drop_stays(a, L, s, a->ws->prob, best, &nst);
        for (int A = 0; A < nj; A++) {
            if (a->ws->prob[A] == best && imp_pure_ok(a, L, A))
                a->ws->cand[nc++] = A;
        }
    }
    if (nc > 0) {
        d->ties = nc;
        d->joint = nc == 1 ? a->ws->cand[0] : a->ws->cand[cov_rng_below(rng, (uint32_t)nc)];
        return;
    }
    for (int j = 0; j < n; j++)
        imp_enumerate(a, L, AG_TAB(a, j), a->ws->payoff + (ptrdiff_t)j * nj);
    cov_lp_info info;
    cov_lp_status st = cov_ce_solve(a->ws->ce, n, a->ws->payoff, &a->p.lp, a->ws->prob, &info);
    d->used_lp = 1;
    d->lp_status = (uint8_t)st;
    a->lp_solves++;
    if (st != COV_LP_OPTIMAL)
        a->lp_failures++;
    /* avoid_stay: the LP's distribution without the stays (their
     * probability taken out, the rest drawn from in proportion) */
    double total = 1.0;
    if (nst > 0 && st != COV_LP_BAD_INPUT && st != COV_LP_INFEASIBLE &&
        st != COV_LP_UNBOUNDED) {
        for (int k = 0; k < nst; k++)
            a->ws->prob[a->ws->cand[k]] = 0.0;
        total = 0.0;
        for (int A = 0; A < nj; A++)
            if (a->ws->prob[A] > 0.0)
                total += a->ws->prob[A];
    }
    if (st == COV_LP_BAD_INPUT || st == COV_LP_INFEASIBLE || st == COV_LP_UNBOUNDED ||
        !(total > 0.0)) {
        /* no usable distribution: the first welfare maximum (that moves) */
        if (same)
            imp_sum_tables(a, tl);
        imp_enumerate(a, L, sum, a->ws->prob);
        for (int k = 0; k < nst; k++)
            a->ws->prob[a->ws->cand[k]] = -DBL_MAX;
        for (int A = 0; A < nj; A++) {
            if (a->ws->prob[A] == best) {
                d->joint = A;
                return;
            }
        }
        d->joint = 0;
        return;
    }
    d->joint = agent_draw(a->ws->prob, nj, total, rng);
}

/* The n + pairs active theta entries of (s, joint): those of its
 * afterstate; returns their count. */
static int imp_entries(const cov_agent *a, const cov_state *s, int joint, int32_t idx[])
{
    const int n = a->p.n;
    cov_pos at[COV_MAX_DRONES];
    imp_after(a, s, joint, at);
    int m = 0;
    for (int d = 0; d < n; d++)
        idx[m++] = imp_u_entry(a, d, imp_cell(a, at[d]));
    for (int d = 0, p = 0; d < n; d++)
        for (int e = d + 1; e < n; e++, p++)
            idx[m++] = imp_pair_entry(a, p, at[d], at[e]);
    if (a->ws->pcell)
        for (int d = 0, p = 0; d < n; d++)
            for (int e = d + 1; e < n; e++, p++)
                idx[m++] = imp_pcell_entry(a, p, at[d], at[e]);
    if (a->view)
        idx[m++] = a->ws->wbase + imp_gap_at(a, at);
    return m;
}

/* theta_j at the m entries idx += alpha delta / |grad|^2: Q_j of the pair
 * moves by alpha delta in all (the step normalised by the active entries;
 * with shared tables two pairs can have the same offset entry, which then
 * counts twice in Q and four times in |grad|^2 = sum of the squared
 * multiplicities). */
static double imp_norm(const cov_agent *a, const int32_t idx[], int m)
{
    if (!a->ws->share)
        return (double)m; /* every entry in its own block: no repeats */
    int sq = 0;
    for (int i = 0; i < m; i++)
        for (int k = 0; k < m; k++)
            sq += idx[i] == idx[k];
    return (double)sq;
}

/* theta_j at idx += alpha delta / norm (norm: imp_norm of idx, the same
 * for every copy) */
static void imp_add(cov_agent *a, int j, const int32_t idx[], int m, double norm, double delta)
{
    cov_real step = (cov_real)(a->p.alpha * delta / norm);
    cov_real *th = a->theta[j];
    for (int k = 0; k < m; k++)
        th[idx[k]] += step;
}

/* Copies j0 .. j1-1 learn delta[j] at (s, joint): its entries and their
 * norm found once for all of them. */
void imp_apply_td(cov_agent *a, int j0, int j1, const cov_state *s, int joint,
                  const double delta[])
{
    int32_t idx[COV_IMP_ACT];
    const int m = imp_entries(a, s, joint, idx);
    const double norm = imp_norm(a, idx, m);
    for (int j = j0; j < j1; j++)
        imp_add(a, j, idx, m, norm, delta[j - j0]);
}

/* Watkins's Q(lambda) on the kept pairs: the trace is cut when the joint
 * action at s was exploratory, then (s, joint) joins it and every kept pair
 * k steps old learns delta (gamma lambda)^k. */
void imp_learn_trace(cov_agent *a, const cov_state *s, int joint, const double delta[])
{
    if (a->ws->last_explored)
        a->ws->hlen = 0;
    const int m = a->p.n + a->ws->npair * (1 + a->ws->pcell) + a->view;
    imp_entries(a, s, joint, a->ws->hist[a->ws->hpos]);
    a->ws->hpos = (a->ws->hpos + 1) % a->ws->tlen;
    if (a->ws->hlen < a->ws->tlen)
        a->ws->hlen++;
    const double gl = a->p.gamma * a->p.lambda;
    /* pair by pair (each copy's entries get the pairs' steps in the same
     * order as copy by copy), so each pair's norm is found once */
    double w = 1.0;
    for (int k = 0, at = a->ws->hpos; k < a->ws->hlen; k++, w *= gl) {
        at = at == 0 ? a->ws->tlen - 1 : at - 1;
        const double norm = imp_norm(a, a->ws->hist[at], m);
        for (int j = 0; j < a->p.n; j++)
            imp_add(a, j, a->ws->hist[at], m, norm, delta[j] * w);
    }
}

/* The improved method's team errors: each drone's max over A' at s2 from
 * its tables, computed once for every drone whose tables have the same
 * bytes as an earlier drone's (the same function of the same bytes: the
 * same bits; with the global reward every drone's). */
void imp_team_td(const cov_agent *a, const cov_state *s, int joint, const double r[],
                 const cov_state *s2, int terminal, double delta[])
{
    const int n = a->p.n, tl = imp_tab_len(a);
    double *t[COV_MAX_DRONES];
    double qm[COV_MAX_DRONES];
    for (int j = 0; j < n; j++)
        t[j] = a->ws->ttab + (size_t)j * (size_t)a->ws->tabw;
    if (!terminal) {
        const imp_local *L = imp_local_of(a, s2);
        int real[COV_MAX_DRONES]; /* t[k] has no NaN: 1, 0, or -1 not known yet */
        for (int j = 0; j < n; j++) {
            imp_tables(a, a->theta[j], L, t[j]);
            real[j] = -1;
            int k = 0;
            for (; k < j; k++) {
                if (!same_bytes(t[k], t[j], tl))
                    continue;
                if (real[k] < 0)
                    real[k] = no_nan(t[k], tl);
                if (real[k])
                    break;
            }
            qm[j] = k < j ? qm[k] : (double)(cov_real)imp_enumerate(a, L, t[j], NULL);
        }
    }
    for (int j = 0; j < n; j++) {
        double target = r[j] - a->p.step_cost;
        if (!terminal)
            target += a->p.gamma * qm[j];
        delta[j] = target - (double)imp_q(a, j, s, joint);
    }
}


/* method = improved: a factored linear Q on the joint afterstate, decided
 * exactly on a coordination graph (docs/design.md, "The improved method").
 * The moves are deterministic and known to the drones (cov/moves.h), so
 * joint action A from state S leads to the afterstate S' = move(S, A), and
 * every (S, A) with the same S' shares its value:
 *
 *   Q_j(S, A) = R - step_cost                      if S' is a success by the map
 *             = F_j(S')                            otherwise,
 *   F_j(S') = sum_d U_j[d][cell(s'_d)]
 *           + sum_{d<e} ( P_j[(d,e)][off(s'_e - s'_d)] + C_j[(d,e)][cell(s'_d), cell(s'_e)] )
 *           + w_unc x_unc(S') + w_ovl x_ovl(S') (+ bias)
 *           (+ with unseen: sum_d G_j[foot_d(S')] + w_uns x_uns(S'))
 *           (+ with recent: w_rec x_rec(S'))
 *
 * U: one-hot of a drone's cell (with cells); P: one-hot of the pair's offset
 * (dx, dy within +-COV_REL_MAX, dz exact; none farther apart); C: the pair's two cells, when pairs x cells^2
 * fits COV_IMP_PCELL_MAX (with cells); with view, x_unc: the share of the
 * mapped field no footprint covers, (M - sum_d cov_d + sum_{d<e} sf_de) / M,
 * and x_ovl: the cells two footprints share, sum_{d<e} ov_de / A (A: the top
 * altitude's footprint, a fixed scale); with unseen, G: a one-hot of drone
 * d's footprint after the move (its altitude; bucketed, the field cells
 * open to it, i.e. mapped and outside the other drones' footprints at S,
 * inside it and in the ring around it, and the cells never seen inside
 * it), x_uns: (cells never seen - sum_d those in d's footprint) / cells;
 * with recent = W, x_rec: sum_d (the times drone d was at s'_d in its last W
 * states before S) / W, the episode's path (a greedy cycle, two afterstates
 * each the other's best, is a path that keeps coming back: this term lets
 * the decision learn to leave it).
 * Each
 * term is a drone's or a pair's: F is a sum of unary and pairwise factors.
 * An afterstate is a success by the map when its footprints cover every
 * mapped field cell, share no cell and every cell never seen lies inside
 * one: then it is a success whatever the unseen cells hold (a static
 * field), and its value is exact, the success reward R less the step cost.
 *
 * The decision: with identical interests (the team's rewards are equal, so
 * every copy of theta is the same) the greedy joint action maximises Q_0.
 * It is found exactly by variable elimination (graph.h) over the graph of
 * the drones' blocking clusters (drones within L1 distance 2, whose moves
 * can block one another: each cluster one variable over its joint actions,
 * the simulator's rule played inside it) and the pairs whose terms are not
 * constant; values in fixed point (int64), so that the maximum does not
 * depend on the order of the additions. Ties: the number of maximisers is
 * counted; among several, the one with the largest key sum_d pi_d(a_d) 6^d
 * for per-drone random permutations pi_d of the six actions drawn from the
 * shared stream (every drone draws alike). Without identical interests the
 * stage game of every drone's Q over the 6^n joint actions and its LP, for
 * teams of at most COV_LP_MAX_DRONES. */
#include "agent_impl.h"
#include "graph.h"

#include <float.h>
#include <stddef.h>
#include <string.h>

#include "cov/moves.h"

/* ---- the layout ---- */

void imp_layout(struct cov_agent_ws *w, const cov_agent_params *p)
{
    const int imp = p->method == COV_METHOD_IMPROVED;
    w->ncell = p->nx * p->ny * p->nz;
    w->rx = p->nx - 1 < COV_REL_MAX ? p->nx - 1 : COV_REL_MAX;
    w->ry = p->ny - 1 < COV_REL_MAX ? p->ny - 1 : COV_REL_MAX;
    w->noff = (2 * w->rx + 1) * (2 * w->ry + 1) * (2 * p->nz - 1);
    w->npair = p->n * (p->n - 1) / 2;
    w->share = imp && p->share;
    w->cells = imp && p->cells;
    w->alias = imp && p->identical;
    w->npt = w->share ? (w->npair > 0) : w->npair;
    /* the levels of the cells' tables: the grid's cells, then blocks of 2^l
     * x 2^l cells (every altitude its own), as long as a level has more
     * than one block across the ground and tiles allows */
    w->nlev = 0;
    if (w->cells) {
        for (int l = 0; l < COV_IMP_LEVELS && l <= p->tiles; l++) {
            const int b = 1 << l;
            if (l > 0 && (p->nx + b - 1) / b * ((p->ny + b - 1) / b) <= 1)
                break;
            /* a coarse level's two tilings: blocks from the grid's corner,
             * and shifted by half a block (a value changes across either's
             * boundaries: no plateau a block wide) */
            for (int t = 0; t < (l > 0 ? 2 : 1); t++) {
                const int o = t ? b / 2 : 0, gx = (p->nx + o + b - 1) / b,
                          gy = (p->ny + o + b - 1) / b;
                w->lev_b[w->nlev] = b;
                w->lev_o[w->nlev] = o;
                w->lev_gy[w->nlev] = gy;
                w->lev_n[w->nlev] = gx * gy * p->nz;
                w->nlev++;
            }
        }
    }
    int at = 0;
    for (int l = 0; l < w->nlev; l++) {
        w->ubase[l] = at;
        at += (w->share ? 1 : p->n) * w->lev_n[l];
    }
    w->ulen = at;
    w->pbase = at;
    at += w->npt * w->noff;
    /* the tables relative to the map: the offset to the nearest mapped field
     * cell and to the nearest cell never seen, clipped to +-(R + 1), and a
     * bucket for none, per altitude */
    w->rel = imp && p->relative && p->view;
    w->uns = imp && p->unseen && p->view;
    w->rlen = w->rel ? ((2 * COV_REL_MAX + 3) * (2 * COV_REL_MAX + 3) + 1) * p->nz : 0;
    w->rbase = at;
    at += (w->share ? 1 : p->n) * 2 * w->rlen;
    /* the footprints' table */
    w->flen = w->uns ? COV_IMP_FB * COV_IMP_FB * COV_IMP_FB * p->nz : 0;
    w->fbase = at;
    at += (w->share ? 1 : p->n) * w->flen;
    /* the pairs' joint cells at each level whose tables fit the compiled
     * budget with the finer ones (64 bits: 255^3 cells squared overflow
     * int); a level that does not fit is left out (cov_agent_layout says) */
    uint64_t budget = (uint64_t)COV_IMP_PCELL_MAX;
    w->pc_mask = 0;
    for (int l = 0; l < w->nlev; l++) {
        const uint64_t need =
            (uint64_t)w->npt * (uint64_t)w->lev_n[l] * (uint64_t)w->lev_n[l];
        w->cbase[l] = -1;
        if (w->npt == 0 || need > budget)
            continue;
        w->cbase[l] = at;
        at += (int)need;
        budget -= need;
        w->pc_mask |= 1u << l;
    }
    w->wbase = at;
    w->nw = w->uns ? IMP_W_UNS + 1 : IMP_W_COUNT;
    /* recent: one more scalar, after them */
    w->rec = imp ? p->recent : 0;
    w->wrec = w->nw;
    w->nw += w->rec > 0;
    w->mbase = w->wbase + w->nw;
}

/* The cell of position q at level l */
static inline int lev_cell(const struct cov_agent_ws *w, int l, int nz, cov_pos q)
{
    const int b = w->lev_b[l], o = w->lev_o[l];
    return ((((int)q.x + o) / b) * w->lev_gy[l] + ((int)q.y + o) / b) * nz + (int)q.z;
}

/* Index of pair (d, e), d < e, among n drones. */
static inline int pair_index(int n, int d, int e)
{
    return d * n - d * (d + 1) / 2 + (e - d - 1);
}

/* P's entry of pair p (drones d < e) at positions u of d and v of e: the
 * offset, or -1 beyond the offsets' reach (a pair that far apart has no
 * term: one entry for every far pair would be learned with the pairs'
 * number as its multiplicity, which the max of the TD target inflates) */
static inline int32_t off_entry(const cov_agent *a, int p, cov_pos u, cov_pos v)
{
    const struct cov_agent_ws *w = a->ws;
    const int dx = (int)v.x - (int)u.x, dy = (int)v.y - (int)u.y, dz = (int)v.z - (int)u.z;
    const int base = w->pbase + (w->share ? 0 : p * w->noff);
    if (dx < -w->rx || dx > w->rx || dy < -w->ry || dy > w->ry)
        return -1;
    int off = ((dx + w->rx) * (2 * w->ry + 1) + (dy + w->ry)) * (2 * a->p.nz - 1) +
              (dz + a->p.nz - 1);
    if (w->share) {
        /* the pair's other order has the offset's negation: noff - 1 - off */
        const int neg = w->noff - 1 - off;
        off = off < neg ? off : neg;
    }
    return base + off;
}

/* C's entry of pair p at positions u, v at level l, or -1 (not in) */
static inline int32_t cell_entry(const cov_agent *a, int p, int l, cov_pos u, cov_pos v)
{
    const struct cov_agent_ws *w = a->ws;
    if (w->cbase[l] < 0)
        return -1;
    const int nc = w->lev_n[l];
    const int cu = lev_cell(w, l, a->p.nz, u), cv = lev_cell(w, l, a->p.nz, v);
    if (w->share)
        return w->cbase[l] + (cu < cv ? cu * nc + cv : cv * nc + cu);
    return w->cbase[l] + (p * nc + cu) * nc + cv;
}

/* U's entry of drone d at position q at level l */
static inline int32_t u_entry(const cov_agent *a, int d, int l, cov_pos q)
{
    const struct cov_agent_ws *w = a->ws;
    const int c = lev_cell(w, l, a->p.nz, q);
    return w->ubase[l] + (w->share ? c : d * w->lev_n[l] + c);
}

/* The relative tables' entries of drone d at position q: t = 0 the nearest
 * field cell's, t = 1 the nearest cell never seen's */
static inline int32_t rel_entry(const cov_agent *a, int d, int t, cov_pos q)
{
    const struct cov_agent_ws *w = a->ws;
    const int8_t *o = (t ? w->near_u : w->near_f) + 2 * ((int)q.x * a->p.ny + (int)q.y);
    const int span = 2 * COV_REL_MAX + 3;
    const int b = o[0] == MAP_NONE ? span * span
                                   : (o[0] + COV_REL_MAX + 1) * span + (o[1] + COV_REL_MAX + 1);
    return w->rbase + ((w->share ? 0 : d) * 2 + t) * w->rlen + b * a->p.nz + (int)q.z;
}

/* A count c of n cells in COV_IMP_FB buckets: none, four of a part, all */
static inline int foot_bucket(int c, int n)
{
    if (c <= 0 || n <= 0)
        return 0;
    if (c >= n)
        return COV_IMP_FB - 1;
    const int b = 1 + c * (COV_IMP_FB - 2) / n;
    return b < COV_IMP_FB - 2 ? b : COV_IMP_FB - 2;
}

/* The footprints' table's entry of drone d at position q (after map_open
 * for d): altitude, open field in the footprint, in the ring around it,
 * cells never seen in it */
static inline int32_t foot_entry(const cov_agent *a, int d, cov_pos q)
{
    const struct cov_agent_ws *w = a->ws;
    int o[4];
    map_open_counts(a, q, o);
    const int unm = w->vunm[imp_cell(a, q)];
    const int b = (foot_bucket(o[0], o[1]) * COV_IMP_FB + foot_bucket(o[2], o[3])) * COV_IMP_FB +
                  foot_bucket(unm, o[1]);
    return w->fbase + (w->share ? 0 : d) * w->flen + b * a->p.nz + (int)q.z;
}

/* ---- the geometry of a state ---- */

/* recent: where state s is on the team's path (theta at vbase, newest
 * first): 0 the newest, 1 the one before (the step into the newest, learned
 * after it was seen), -1 neither */
static int path_at(const cov_agent *a, const cov_state *s)
{
    const cov_real *R = a->theta[a->p.id] + a->ws->vbase;
    for (int b = 0; b < 2; b++) {
        int same = 1;
        for (int d = 0; d < a->p.n && same; d++)
            same = R[b * a->p.n + d] == path_code(a, s->p[d]);
        if (same)
            return b;
    }
    return -1;
}

/* recent: the times drone d was at q in its W states before the one at
 * path index b (none for b < 0) */
static int path_count(const cov_agent *a, int b, int d, cov_pos q)
{
    if (b < 0)
        return 0;
    const cov_real *R = a->theta[a->p.id] + a->ws->vbase;
    const cov_real c = path_code(a, q);
    int k = 0;
    for (int i = b + 1; i <= b + a->ws->rec; i++)
        k += R[i * a->p.n + d] == c;
    return k;
}

static void imp_local_init(const cov_agent *a, const cov_state *s, imp_local *L)
{
    const struct cov_agent_ws *w = a->ws;
    const int n = a->p.n, view = a->view;
    const int pb = w->rec ? path_at(a, s) : -1;
    int rect[COV_MAX_DRONES][IMP_S][4]; /* view: each slot's footprint */
    for (int d = 0; d < n; d++) {
        if (w->uns)
            map_open(a, s, d);
        for (int k = 0; k < IMP_S; k++) {
            const cov_pos q =
                k < COV_NUM_ACTIONS ? cov_move1(s->p[d], k, a->p.nx, a->p.ny, a->p.nz) : s->p[d];
            const int c = imp_cell(a, q);
            L->at[d][k] = q;
            for (int l = 0; l < w->nlev; l++)
                L->ue[d][k][l] = u_entry(a, d, l, q);
            L->re[d][k][0] = w->rel ? rel_entry(a, d, 0, q) : -1;
            L->re[d][k][1] = w->rel ? rel_entry(a, d, 1, q) : -1;
            L->fe[d][k] = w->uns ? foot_entry(a, d, q) : -1;
            L->cov[d][k] = (int16_t)(view ? w->vcell[c] : 0);
            L->unm[d][k] = (int16_t)(view ? w->vunm[c] : 0);
            L->rc[d][k] = (uint8_t)path_count(a, pb, d, q);
            if (view)
                map_rect(a, q, rect[d][k]);
        }
    }
    /* each drone's reach this step: its slots' positions and footprints */
    int box[COV_MAX_DRONES][8];
    for (int d = 0; d < n; d++) {
        int *b = box[d];
        b[0] = b[2] = b[4] = b[6] = 1 << 20;
        b[1] = b[3] = b[5] = b[7] = -(1 << 20);
        for (int k = 0; k < IMP_S; k++) {
            const int x = L->at[d][k].x, y = L->at[d][k].y;
            b[0] = x < b[0] ? x : b[0], b[1] = x > b[1] ? x : b[1];
            b[2] = y < b[2] ? y : b[2], b[3] = y > b[3] ? y : b[3];
            if (view) {
                const int *r = rect[d][k];
                b[4] = r[0] < b[4] ? r[0] : b[4], b[5] = r[1] > b[5] ? r[1] : b[5];
                b[6] = r[2] < b[6] ? r[2] : b[6], b[7] = r[3] > b[7] ? r[3] : b[7];
            }
        }
    }
    const int allpc = n <= COV_IMP_ALLPAIRS_MAX;
    for (int d = 0, p = 0; d < n; d++) {
        for (int e = d + 1; e < n; e++, p++) {
            int same = 1, never = 1;
            const int *bd = box[d], *be = box[e];
            if (!allpc && (be[0] - bd[1] > w->rx || bd[0] - be[1] > w->rx ||
                           be[2] - bd[3] > w->ry || bd[2] - be[3] > w->ry) &&
                (!view || be[4] > bd[5] || bd[4] > be[5] || be[6] > bd[7] || bd[6] > be[7])) {
                /* a pair beyond each other's reach whatever they do: no
                 * offset, no joint cells, no overlap (what the loop below
                 * would find, without the loop) */
                for (int k = 0; k < IMP_S * IMP_S; k++) {
                    L->po[p][k] = -1;
                    for (int l = 0; l < w->nlev; l++)
                        L->pc[p][k][l] = -1;
                    L->ov[p][k] = 0;
                    L->sf[p][k] = 0;
                }
                L->pconst[p] = 1;
                L->oconst[p] = 1;
                continue;
            }
            for (int ke = 0; ke < IMP_S; ke++) {
                for (int kd = 0; kd < IMP_S; kd++) {
                    const int k = ke * IMP_S + kd;
                    const cov_pos u = L->at[d][kd], v = L->at[e][ke];
                    L->po[p][k] = off_entry(a, p, u, v);
                    /* a big team's pairs have joint-cell terms only within
                     * the offsets' reach (else every pair would be an edge
                     * of the coordination graph, whatever their distance) */
                    const int pcin = allpc || L->po[p][k] >= 0;
                    for (int l = 0; l < w->nlev; l++)
                        L->pc[p][k][l] = pcin ? cell_entry(a, p, l, u, v) : -1;
                    int ov = 0, sf = 0;
                    if (view) {
                        ov = map_rect_overlap(rect[d][kd], rect[e][ke]);
                        sf = ov ? map_field_in_overlap(a, rect[d][kd], rect[e][ke]) : 0;
                    }
                    L->ov[p][k] = (int16_t)ov;
                    L->sf[p][k] = (int16_t)sf;
                    never &= ov == 0;
                    int pcs = 1;
                    for (int l = 0; l < w->nlev; l++)
                        pcs &= L->pc[p][k][l] == L->pc[p][0][l];
                    same &= L->po[p][k] == L->po[p][0] && pcs && ov == L->ov[p][0] &&
                            sf == L->sf[p][0];
                }
            }
            L->pconst[p] = (uint8_t)same;
            L->oconst[p] = (uint8_t)never;
        }
    }
    /* the blocking clusters: drones within L1 distance 2, chained (a drone
     * blocks only one whose target is its cell before or after its move) */
    int lab[COV_MAX_DRONES];
    for (int d = 0; d < n; d++)
        lab[d] = d;
    for (int d = 0; d < n; d++) {
        for (int e = d + 1; e < n; e++) {
            const int dx = (int)s->p[d].x - (int)s->p[e].x, dy = (int)s->p[d].y - (int)s->p[e].y,
                      dz = (int)s->p[d].z - (int)s->p[e].z;
            const int l1 = (dx < 0 ? -dx : dx) + (dy < 0 ? -dy : dy) + (dz < 0 ? -dz : dz);
            if (l1 > 2)
                continue;
            int ld = d, le = e;
            while (lab[ld] != ld)
                ld = lab[ld];
            while (lab[le] != le)
                le = lab[le];
            if (ld != le)
                lab[ld > le ? ld : le] = ld < le ? ld : le;
        }
    }
    L->ncl = 0;
    for (int d = 0; d < n; d++) {
        int r = d;
        while (lab[r] != r)
            r = lab[r];
        if (r == d) {
            L->cl_n[L->ncl] = 0;
            L->cl_of[d] = L->ncl++;
        } else {
            L->cl_of[d] = L->cl_of[r];
        }
        const int c = L->cl_of[d];
        L->cl_mem[c][L->cl_n[c]++] = d;
    }
}

/* The geometry of s: from the workspace's two-entry cache (the state the
 * drones observed and the next one, which a step's TD errors, its trace
 * and the next decision all ask for), else computed into the entry used
 * least recently. A pointer returned stays valid across one more miss. A
 * const agent's workspace is still writable: the cache is no part of the
 * agent's value. */
static const imp_local *imp_local_of(const cov_agent *a, const cov_state *s)
{
    struct cov_agent_ws *w = a->ws;
    for (int k = 0; k < 2; k++) {
        if (!w->lg_valid[k])
            continue;
        int same = 1;
        for (int d = 0; d < a->p.n && same; d++)
            same = cov_same_pos(w->lg_state[k].p[d], s->p[d]);
        if (same) {
            w->lg_mru = k;
            return w->lg[k];
        }
    }
    const int k = 1 - w->lg_mru;
    imp_local_init(a, s, w->lg[k]);
    w->lg_state[k] = *s;
    w->lg_valid[k] = 1;
    w->lg_mru = k;
    return w->lg[k];
}

void imp_local_keep(cov_agent *a, const cov_state *s)
{
    (void)imp_local_of(a, s);
}

static void imp_entries(const cov_agent *a, const imp_local *L, cov_joint joint, imp_act *ac);

/* The step (s, joint) held with the map of its decision, or NULL */
static const imp_act *held_for(const cov_agent *a, const cov_state *s, cov_joint joint)
{
    const struct cov_agent_ws *w = a->ws;
    if (!w->held_valid || w->held_joint != joint)
        return NULL;
    for (int d = 0; d < a->p.n; d++)
        if (!cov_same_pos(w->held_s.p[d], s->p[d]))
            return NULL;
    return w->held;
}

/* ---- the tables: F's terms per drone and slot, per pair and slots ---- */

/* The ground's cells: x_uns's scale. */
static inline double ground(const cov_agent *a)
{
    return (double)(a->p.nx * a->p.ny);
}

/* The map's size for the scalars: M, at least 1. */
static inline double map_norm(const cov_agent *a)
{
    return a->ws->map_cells > 0 ? (double)a->ws->map_cells : 1.0;
}

/* F's unary term of drone d at slot k, copy th */
static inline int64_t term_u(const cov_agent *a, const cov_real *th, const imp_local *L, int d,
                             int k)
{
    double v = 0.0;
    for (int l = 0; l < a->ws->nlev; l++)
        v += (double)th[L->ue[d][k][l]];
    if (a->ws->rel)
        v += (double)th[L->re[d][k][0]] + (double)th[L->re[d][k][1]];
    if (a->ws->uns)
        v += (double)th[L->fe[d][k]];
    if (a->view)
        v -= (double)th[a->ws->wbase + IMP_W_UNC] * (double)L->cov[d][k] / map_norm(a);
    if (a->ws->uns)
        v -= (double)th[a->ws->wbase + IMP_W_UNS] * (double)L->unm[d][k] / ground(a);
    if (a->ws->rec)
        v += (double)th[a->ws->wbase + a->ws->wrec] * (double)L->rc[d][k] / a->ws->rec;
    return graph_fix(v);
}

/* F's term of pair p at slots k = k_e 7 + k_d, copy th */
static inline int64_t term_p(const cov_agent *a, const cov_real *th, const imp_local *L, int p,
                             int k)
{
    double v = L->po[p][k] >= 0 ? (double)th[L->po[p][k]] : 0.0;
    for (int l = 0; l < a->ws->nlev; l++)
        if (L->pc[p][k][l] >= 0)
            v += (double)th[L->pc[p][k][l]];
    if (a->view) {
        const double m = map_norm(a);
        v += (double)th[a->ws->wbase + IMP_W_UNC] * (double)L->sf[p][k] / m;
        v += (double)th[a->ws->wbase + IMP_W_OVL] * (double)L->ov[p][k] / a->ws->ovl_norm;
    }
    return graph_fix(v);
}

/* F's constant term, copy th */
static inline int64_t term_c(const cov_agent *a, const cov_real *th)
{
    double v = 0.0;
    if (a->view && a->ws->map_cells > 0)
        v += (double)th[a->ws->wbase + IMP_W_UNC];
    if (!a->ws->cells)
        v += (double)th[a->ws->wbase + IMP_W_BIAS];
    if (a->ws->uns)
        v += (double)th[a->ws->wbase + IMP_W_UNS] * (double)a->ws->unmapped / ground(a);
    return graph_fix(v);
}

/* Copy th's tables at state geometry L into t: t[d 7 + k], then t[n 7 + p
 * 49 + k], then the constant. */
static void imp_tables(const cov_agent *a, const cov_real *th, const imp_local *L, int64_t *t)
{
    const int n = a->p.n, np = a->ws->npair;
    for (int d = 0; d < n; d++)
        for (int k = 0; k < IMP_S; k++)
            t[d * IMP_S + k] = term_u(a, th, L, d, k);
    int64_t *tp = t + n * IMP_S;
    for (int p = 0; p < np; p++)
        for (int k = 0; k < IMP_SS; k++)
            tp[p * IMP_SS + k] = term_p(a, th, L, p, k);
    tp[np * IMP_SS] = term_c(a, th);
}

static inline int imp_tab_len(const cov_agent *a)
{
    return a->p.n * IMP_S + a->ws->npair * IMP_SS + 1;
}

/* The tables' scratch row, after the copies' and their sum (agent.c's plan) */
static inline int64_t *tab_scratch(const cov_agent *a)
{
    return a->ws->tab + (size_t)(copies_of(a) + 1) * (size_t)a->ws->tabw;
}

/* ---- joint actions, slots and values ---- */

/* The slot of every drone after the joint action with the actions act[]:
 * the simulator's rule (drones move in order; a drone whose target cell
 * holds another drone, moved or not, stays). */
static void slots_full(const cov_agent *a, const imp_local *L, const uint8_t act[], int sl[])
{
    const int n = a->p.n;
    cov_pos cur[COV_MAX_DRONES];
    for (int d = 0; d < n; d++)
        cur[d] = L->at[d][COV_NUM_ACTIONS];
    for (int i = 0; i < n; i++) {
        const cov_pos t = L->at[i][act[i]];
        int blocked = 0;
        for (int j = 0; j < n; j++)
            blocked |= j != i && cov_same_pos(cur[j], t);
        if (blocked) {
            sl[i] = COV_NUM_ACTIONS;
        } else {
            cur[i] = t;
            sl[i] = act[i];
        }
    }
}

/* The slots of cluster c's members (their actions act[], in the members'
 * order) by the same rule inside the cluster. */
static void slots_cluster(const imp_local *L, int c, const uint8_t act[], int sl[])
{
    const int k = L->cl_n[c];
    cov_pos cur[COV_MAX_DRONES];
    for (int i = 0; i < k; i++)
        cur[i] = L->at[L->cl_mem[c][i]][COV_NUM_ACTIONS];
    for (int i = 0; i < k; i++) {
        const int d = L->cl_mem[c][i];
        const cov_pos t = L->at[d][act[i]];
        int blocked = 0;
        for (int j = 0; j < k; j++)
            blocked |= j != i && cov_same_pos(cur[j], t);
        if (blocked) {
            sl[i] = COV_NUM_ACTIONS;
        } else {
            cur[i] = t;
            sl[i] = act[i];
        }
    }
}

/* F of the afterstate with slots sl from tables t (fixed point) */
static int64_t value_of(const cov_agent *a, const int64_t *t, const int sl[])
{
    const int n = a->p.n, np = a->ws->npair;
    const int64_t *tp = t + n * IMP_S;
    int64_t v = tp[np * IMP_SS];
    for (int d = 0; d < n; d++)
        v += t[d * IMP_S + sl[d]];
    for (int d = 0, p = 0; d < n; d++)
        for (int e = d + 1; e < n; e++, p++)
            v += tp[p * IMP_SS + sl[e] * IMP_S + sl[d]];
    return v;
}

/* The success test's target: every mapped field cell and every cell never
 * seen inside the footprints (with no cell shared: H's penalty) */
static inline int64_t success_target(const cov_agent *a)
{
    return (int64_t)a->ws->map_cells + (int64_t)a->ws->unmapped;
}

/* H of the afterstate with slots sl: sum_d (cov + unm) less a penalty per
 * pair that shares a cell; the afterstate is a success by the map iff H is
 * the target. */
static int64_t success_of(const cov_agent *a, const imp_local *L, const int sl[])
{
    const int n = a->p.n;
    const int64_t big = success_target(a) + 1;
    int64_t h = 0;
    for (int d = 0; d < n; d++)
        h += L->cov[d][sl[d]] + L->unm[d][sl[d]];
    for (int d = 0, p = 0; d < n; d++)
        for (int e = d + 1; e < n; e++, p++)
            if (L->ov[p][sl[e] * IMP_S + sl[d]] > 0)
                h -= big;
    return h;
}

/* The success branch applies: view with identical interests */
static inline int success_branch(const cov_agent *a)
{
    return a->view && a->ws->alias;
}

/* Q's exact value of a success afterstate, fixed point */
static inline int64_t success_value(const cov_agent *a)
{
    return graph_fix(a->p.success_reward - a->p.step_cost);
}

static void act_of(int n, cov_joint joint, uint8_t act[])
{
    cov_joint_decode(n < COV_MAX_DRONES ? n : COV_MAX_DRONES, joint, act);
}

/* ---- exact maximisation over the coordination graph ---- */

/* A cluster's joint action x (its members' actions, the first fastest). */
static void cluster_act(const imp_local *L, int c, int64_t x, uint8_t act[])
{
    cov_joint_decode(L->cl_n[c], x, act);
}

static inline int64_t pow6(int k)
{
    return cov_joint_count(k);
}

/* The largest cluster the graph takes as one variable (6^k values). */
#define IMP_CLUSTER_MAX 7

enum { OBJ_F = 0, OBJ_H = 1 };

/* What the solver is asked: objective F (tables t) or H (success), the
 * keys (NULL: count), a cluster whose all-stay joint actions are excluded
 * (-1: none). */
typedef struct imp_ask {
    int obj;
    const int64_t *t;
    const int *perm;     /* n x 6, or NULL */
    int no_stay;
} imp_ask;

/* The clusters' slots for each of their joint actions, tabled once per
 * question in the workspace (as many as fit; the others computed when
 * asked): at[c] the table's offset, or -1. */
typedef struct imp_slots {
    int64_t at[COV_MAX_DRONES];
} imp_slots;

static void slots_table(const cov_agent *a, const imp_local *L, const int dom[], imp_slots *S)
{
    size_t used = 0;
    const size_t cap = (size_t)a->ws->fscratch;
    for (int c = 0; c < L->ncl; c++) {
        const size_t k = (size_t)L->cl_n[c], need = (size_t)dom[c] * k;
        S->at[c] = -1;
        if (need > cap - used)
            continue;
        uint8_t *tb = a->ws->sbuf + used;
        for (int64_t x = 0; x < dom[c]; x++) {
            uint8_t ca[COV_MAX_DRONES];
            int sl[COV_MAX_DRONES];
            cluster_act(L, c, x, ca);
            slots_cluster(L, c, ca, sl);
            for (size_t i = 0; i < k; i++)
                tb[(size_t)x * k + i] = (uint8_t)sl[i];
        }
        S->at[c] = (int64_t)used;
        used += need;
    }
}

/* Cluster c's slots at its joint action x: from the table, else into buf */
static inline const uint8_t *slots_at(const cov_agent *a, const imp_local *L, const imp_slots *S,
                                      int c, int64_t x, uint8_t buf[])
{
    const int k = L->cl_n[c];
    if (S->at[c] >= 0)
        return a->ws->sbuf + S->at[c] + (size_t)x * (size_t)k;
    uint8_t ca[COV_MAX_DRONES];
    int sl[COV_MAX_DRONES];
    cluster_act(L, c, x, ca);
    slots_cluster(L, c, ca, sl);
    for (int i = 0; i < k; i++)
        buf[i] = (uint8_t)sl[i];
    return buf;
}

/* A cluster action's slots leave every member where it is. */
static int cluster_stays(const imp_local *L, int c, const uint8_t sl[])
{
    for (int i = 0; i < L->cl_n[c]; i++) {
        const int d = L->cl_mem[c][i];
        if (!cov_same_pos(L->at[d][sl[i]], L->at[d][COV_NUM_ACTIONS]))
            return 0;
    }
    return 1;
}

/* Builds the graph of s (geometry L) for the question q and solves it:
 * *best, *aux (the count, or the key), act[] the maximiser's actions.
 * GRAPH_OK or GRAPH_E_SPACE. */
static int graph_ask(const cov_agent *a, const imp_local *L, const imp_ask *q, int64_t *best,
                     int64_t *aux, uint8_t act[])
{
    const int n = a->p.n, ncl = L->ncl;
    struct cov_agent_ws *w = a->ws;
    graph_ws *g = w->gw;
    int dom[COV_MAX_DRONES];
    for (int c = 0; c < ncl; c++) {
        if (L->cl_n[c] > IMP_CLUSTER_MAX)
            return GRAPH_E_SPACE;
        dom[c] = (int)pow6(L->cl_n[c]);
    }
    graph_begin(g, ncl, dom, w->pool, w->pool_len);
    imp_slots S;
    slots_table(a, L, dom, &S);
    const int64_t *t = q->t, *tp = t ? t + n * IMP_S : NULL;
    const int64_t big = success_target(a) + 1;
    int64_t *val = w->fbuf, *key = w->fbuf + w->fscratch;
    /* the constant: F's, and every pair between clusters whose terms are
     * the same for every pair of slots */
    int64_t c0 = q->obj == OBJ_F ? tp[w->npair * IMP_SS] : 0;
    for (int d = 0, p = 0; d < n; d++)
        for (int e = d + 1; e < n; e++, p++)
            if (L->cl_of[d] != L->cl_of[e] && (q->obj == OBJ_F ? L->pconst[p] : L->oconst[p]))
                c0 += q->obj == OBJ_F ? tp[p * IMP_SS] : (L->ov[p][0] > 0 ? -big : 0);
    {
        int rc = graph_add(g, 0, NULL, &c0, NULL);
        if (rc)
            return rc;
    }
    /* unary: each cluster's members and the pairs inside it */
    for (int c = 0; c < ncl; c++) {
        const int k = L->cl_n[c];
        if ((int64_t)dom[c] > w->fscratch)
            return GRAPH_E_SPACE;
        for (int64_t x = 0; x < dom[c]; x++) {
            uint8_t ca[COV_MAX_DRONES], sb[COV_MAX_DRONES];
            const uint8_t *sl = slots_at(a, L, &S, c, x, sb);
            if (q->perm)
                cluster_act(L, c, x, ca);
            int64_t v = 0, kk = 0;
            for (int i = 0; i < k; i++) {
                const int d = L->cl_mem[c][i];
                if (q->obj == OBJ_F)
                    v += t[d * IMP_S + sl[i]];
                else
                    v += L->cov[d][sl[i]] + L->unm[d][sl[i]];
                if (q->perm)
                    kk += (int64_t)q->perm[d * COV_NUM_ACTIONS + ca[i]] * pow6(d);
                for (int j = i + 1; j < k; j++) {
                    const int e = L->cl_mem[c][j], p = pair_index(n, d, e);
                    const int sk = sl[j] * IMP_S + sl[i];
                    if (q->obj == OBJ_F)
                        v += tp[p * IMP_SS + sk];
                    else if (L->ov[p][sk] > 0)
                        v -= big;
                }
            }
            if (c == q->no_stay && cluster_stays(L, c, sl))
                v = GRAPH_NEG;
            val[x] = v;
            key[x] = kk;
        }
        const int vars[1] = {c};
        int rc = graph_add(g, 1, vars, val, q->perm ? key : NULL);
        if (rc)
            return rc;
    }
    /* binary: the pairs between two clusters whose terms vary */
    for (int c1 = 0; c1 < ncl; c1++) {
        for (int c2 = c1 + 1; c2 < ncl; c2++) {
            int any = 0;
            for (int i = 0; i < L->cl_n[c1] && !any; i++)
                for (int j = 0; j < L->cl_n[c2] && !any; j++) {
                    const int d = L->cl_mem[c1][i], e = L->cl_mem[c2][j];
                    const int p = d < e ? pair_index(n, d, e) : pair_index(n, e, d);
                    any = !(q->obj == OBJ_F ? L->pconst[p] : L->oconst[p]);
                }
            if (!any)
                continue;
            const int64_t d1 = dom[c1], d2 = dom[c2];
            if (d1 * d2 > w->fscratch)
                return GRAPH_E_SPACE;
            for (int64_t x1 = 0; x1 < d1; x1++) {
                uint8_t b1[COV_MAX_DRONES];
                const uint8_t *s1 = slots_at(a, L, &S, c1, x1, b1);
                for (int64_t x2 = 0; x2 < d2; x2++) {
                    uint8_t b2[COV_MAX_DRONES];
                    const uint8_t *s2 = slots_at(a, L, &S, c2, x2, b2);
                    int64_t v = 0;
                    for (int i = 0; i < L->cl_n[c1]; i++) {
                        for (int j = 0; j < L->cl_n[c2]; j++) {
                            const int d = L->cl_mem[c1][i], e = L->cl_mem[c2][j];
                            const int lo = d < e, p = lo ? pair_index(n, d, e) : pair_index(n, e, d);
                            if (q->obj == OBJ_F ? L->pconst[p] : L->oconst[p])
                                continue;
                            /* slot of the lower drone minor */
                            const int sk = lo ? s2[j] * IMP_S + s1[i] : s1[i] * IMP_S + s2[j];
                            if (q->obj == OBJ_F)
                                v += tp[p * IMP_SS + sk];
                            else if (L->ov[p][sk] > 0)
                                v -= big;
                        }
                    }
                    val[x1 * d2 + x2] = v;
                }
            }
            const int vars[2] = {c1, c2};
            int rc = graph_add(g, 2, vars, val, NULL);
            if (rc)
                return rc;
        }
    }
    int x[COV_MAX_DRONES];
    int rc = graph_solve(g, q->perm ? GRAPH_KEY : GRAPH_COUNT, best, aux, x);
    if (rc)
        return rc;
    for (int c = 0; c < ncl; c++) {
        uint8_t ca[COV_MAX_DRONES];
        cluster_act(L, c, x[c], ca);
        for (int i = 0; i < L->cl_n[c]; i++)
            act[L->cl_mem[c][i]] = ca[i];
    }
    return GRAPH_OK;
}

/* The question's value of one joint action (the enumeration's and the
 * local maximum's), and
 * its key with perm. */
static int64_t ask_value(const cov_agent *a, const imp_local *L, const imp_ask *q,
                         const uint8_t ac[], int64_t *key)
{
    const int n = a->p.n;
    int sl[COV_MAX_DRONES];
    slots_full(a, L, ac, sl);
    int64_t v = q->obj == OBJ_F ? value_of(a, q->t, sl) : success_of(a, L, sl);
    if (q->no_stay >= 0) {
        int stay = 1;
        for (int i = 0; i < L->cl_n[q->no_stay] && stay; i++) {
            const int d = L->cl_mem[q->no_stay][i];
            stay = cov_same_pos(L->at[d][sl[d]], L->at[d][COV_NUM_ACTIONS]);
        }
        if (stay)
            v = GRAPH_NEG;
    }
    int64_t k = 0;
    if (q->perm)
        for (int d = 0; d < n; d++)
            k += (int64_t)q->perm[d * COV_NUM_ACTIONS + ac[d]] * pow6(d);
    *key = k;
    return v;
}

/* The same question by enumerating every joint action (the reference the
 * graph is tested against, and where the graph does not fit): the same
 * values, counts and keys. */
static void enum_ask(const cov_agent *a, const imp_local *L, const imp_ask *q, int64_t *best,
                     int64_t *aux, uint8_t act[])
{
    const int n = a->p.n;
    const cov_joint nj = cov_joint_count(n);
    int64_t bv = GRAPH_NEG, ba = 0;
    cov_joint bj = 0;
    for (cov_joint A = 0; A < nj; A++) {
        uint8_t ac[COV_MAX_DRONES];
        act_of(n, A, ac);
        int64_t k;
        const int64_t v = ask_value(a, L, q, ac, &k);
        if (v <= GRAPH_NEG)
            continue;
        if (v > bv) {
            bv = v;
            ba = q->perm ? k : 1;
            bj = A;
        } else if (v == bv) {
            if (!q->perm) {
                ba = ba < GRAPH_COUNT_MAX ? ba + 1 : ba;
            } else if (k > ba) {
                ba = k;
                bj = A;
            }
        }
    }
    *best = bv;
    *aux = bv <= GRAPH_NEG ? 0 : ba;
    act_of(n, bj, act);
}

/* Where the graph does not fit a team too large to enumerate (its
 * clusters' tables exceed the pool: a team bunched into one cluster):
 * iterated best responses, each drone in turn taking the action that
 * maximises the question given the others' (then its key), from every
 * drone's first action, until no drone changes (at most 16 rounds). Not
 * exact: a local maximum, counted in graph_overflows; deterministic, so
 * every drone's copy finds the same. *aux 1 (one maximiser, as far as it
 * knows) or the key. */
static void local_ask(const cov_agent *a, const imp_local *L, const imp_ask *q, int64_t *best,
                      int64_t *aux, uint8_t act[])
{
    const int n = a->p.n;
    uint8_t ac[COV_MAX_DRONES];
    memset(ac, 0, sizeof ac);
    int64_t bk, bv = ask_value(a, L, q, ac, &bk);
    for (int round = 0, changed = 1; changed && round < 16; round++) {
        changed = 0;
        for (int d = 0; d < n; d++) {
            const uint8_t keep = ac[d];
            uint8_t bd = keep;
            for (uint8_t k = 0; k < COV_NUM_ACTIONS; k++) {
                if (k == keep)
                    continue;
                ac[d] = k;
                int64_t key, v = ask_value(a, L, q, ac, &key);
                if (v > GRAPH_NEG && (v > bv || (q->perm && v == bv && key > bk))) {
                    bv = v;
                    bk = key;
                    bd = k;
                }
            }
            ac[d] = bd;
            changed |= bd != keep;
        }
    }
    *best = bv;
    *aux = bv <= GRAPH_NEG ? 0 : q->perm ? bk : 1;
    memcpy(act, ac, (size_t)n);
}

/* Asks the graph, or enumerates (IMP_ENUMERATE, a team small enough to
 * enumerate when the graph does not fit), or, a bigger team whose graph
 * does not fit, its local maximum (local_ask, counted). */
static int ask(const cov_agent *a, const imp_local *L, const imp_ask *q, int64_t *best,
               int64_t *aux, uint8_t act[])
{
    if (!a->ws->enumerate && graph_ask(a, L, q, best, aux, act) == GRAPH_OK)
        return 0;
    if (a->p.n > COV_LP_MAX_DRONES) {
        a->ws->graph_overflows++;
        local_ask(a, L, q, best, aux, act);
        return 0;
    }
    enum_ask(a, L, q, best, aux, act);
    return 0;
}

/* The tie-break's keys: a random permutation of the six actions per drone,
 * from rng (every drone draws alike). */
static void draw_perms(int n, cov_rng *rng, int perm[])
{
    for (int d = 0; d < n; d++) {
        int *pd = perm + d * COV_NUM_ACTIONS;
        for (int k = 0; k < COV_NUM_ACTIONS; k++)
            pd[k] = k;
        for (int k = COV_NUM_ACTIONS - 1; k > 0; k--) {
            const int j = (int)cov_rng_below(rng, (uint32_t)(k + 1));
            const int tmp = pd[k];
            pd[k] = pd[j];
            pd[j] = tmp;
        }
    }
}

/* The maximiser of objective obj by the tie rule: the count, and among
 * several the largest key. ties: the number of maximisers (0: not counted,
 * avoid_stay). -1: the graph does not fit (counted by the caller). */
static int best_joint(const cov_agent *a, const imp_local *L, int obj, const int64_t *t,
                      int avoid, cov_rng *rng, int64_t *best, uint8_t act[], int64_t *ties)
{
    imp_ask q = {obj, t, NULL, -1};
    int64_t aux;
    if (ask(a, L, &q, best, &aux, act))
        return -1;
    *ties = aux;
    if (avoid) {
        /* avoid_stay: a joint action that leaves every drone where it is
         * has the state itself as afterstate: its F is the value of the
         * slots 6; if the maximum is that value, the best that moves is
         * the best of those where some cluster moves */
        int stay[COV_MAX_DRONES];
        for (int d = 0; d < a->p.n; d++)
            stay[d] = COV_NUM_ACTIONS;
        int can_stay = 1; /* every drone can stay: clipped or blocked */
        int64_t vs = value_of(a, t, stay);
        if (*best == vs && can_stay) {
            int perm[COV_MAX_DRONES * COV_NUM_ACTIONS];
            draw_perms(a->p.n, rng, perm);
            int64_t bv = GRAPH_NEG, bk = 0;
            uint8_t bact[COV_MAX_DRONES];
            for (int c = 0; c < L->ncl; c++) {
                imp_ask r = {obj, t, perm, c};
                int64_t v, k;
                uint8_t ra[COV_MAX_DRONES];
                if (ask(a, L, &r, &v, &k, ra))
                    return -1;
                if (v > bv || (v == bv && v > GRAPH_NEG && k > bk)) {
                    bv = v;
                    bk = k;
                    memcpy(bact, ra, (size_t)a->p.n);
                }
            }
            if (bv > GRAPH_NEG) {
                *best = bv;
                memcpy(act, bact, (size_t)a->p.n);
                *ties = 0;
                return 0;
            }
            /* every joint action stays (a 1 x 1 x 2 grid): none avoided */
        }
    }
    if (aux > 1) {
        int perm[COV_MAX_DRONES * COV_NUM_ACTIONS];
        draw_perms(a->p.n, rng, perm);
        imp_ask k = {obj, t, perm, -1};
        int64_t key;
        if (ask(a, L, &k, best, &key, act))
            return -1;
    }
    return 0;
}

/* ---- the decision ---- */

static cov_joint joint_of(int n, const uint8_t act[])
{
    return cov_joint_encode(n, act);
}

/* Every drone's tables at L into AG_TAB(a, j); 1 if they are all the same
 * bytes and hold no NaN (identical interest), which aliased copies are. */
static int tables_all(cov_agent *a, const imp_local *L)
{
    const int n = a->p.n, tl = imp_tab_len(a);
    imp_tables(a, a->theta[0], L, AG_TAB(a, 0));
    if (a->ws->alias)
        return 1;
    int same = 1;
    for (int j = 1; j < n; j++) {
        imp_tables(a, a->theta[j], L, AG_TAB(a, j));
        same = same && memcmp(AG_TAB(a, j), AG_TAB(a, 0), (size_t)tl * sizeof(int64_t)) == 0;
    }
    return same;
}

/* The joint action by identical interest: the success branch, else F's
 * maximum (avoid_stay), by the tie rule. 0, or -1 (the graph does not fit
 * a team too large to enumerate). */
static int decide_identical(cov_agent *a, const imp_local *L, cov_rng *rng, cov_decision *d)
{
    const int n = a->p.n;
    uint8_t act[COV_MAX_DRONES];
    int64_t best, ties;
    if (success_branch(a)) {
        /* a success in reach: the successes by the tie rule (keys drawn
         * only then, and only among several) */
        imp_ask h = {OBJ_H, NULL, NULL, -1};
        if (ask(a, L, &h, &best, &ties, act))
            return -1;
        if (best == success_target(a)) {
            if (ties > 1) {
                int perm[COV_MAX_DRONES * COV_NUM_ACTIONS];
                draw_perms(n, rng, perm);
                imp_ask k = {OBJ_H, NULL, perm, -1};
                int64_t key;
                if (ask(a, L, &k, &best, &key, act))
                    return -1;
            }
            d->joint = joint_of(n, act);
            d->ties = ties > 0x7fffffff ? 0x7fffffff : (int)ties;
            return 0;
        }
    }
    if (best_joint(a, L, OBJ_F, AG_TAB(a, 0), a->p.avoid_stay, rng, &best, act, &ties))
        return -1;
    d->joint = joint_of(n, act);
    d->ties = ties == 0 ? 2 : ties > 0x7fffffff ? 0x7fffffff : (int)ties;
    return 0;
}

/* The stage game of every drone's Q over the joint actions (n <= the LP's
 * team): w->payoff[j nj + A]; the stays into cand[0 .. *nst - 1]. */
static void stage_game(cov_agent *a, const imp_local *L, int *nst)
{
    const int n = a->p.n;
    struct cov_agent_ws *w = a->ws;
    const cov_joint nj = a->nj;
    *nst = 0;
    int all = 1;
    for (cov_joint A = 0; A < nj; A++) {
        uint8_t ac[COV_MAX_DRONES];
        int sl[COV_MAX_DRONES];
        act_of(n, A, ac);
        slots_full(a, L, ac, sl);
        int stays = 1;
        for (int dd = 0; dd < n && stays; dd++)
            stays = cov_same_pos(L->at[dd][sl[dd]], L->at[dd][COV_NUM_ACTIONS]);
        if (stays)
            w->cand[(*nst)++] = (int)A;
        else
            all = 0;
        for (int j = 0; j < n; j++)
            w->payoff[(size_t)j * (size_t)nj + (size_t)A] =
                graph_unfix(value_of(a, AG_TAB(a, j), sl));
    }
    if (all || !a->p.avoid_stay)
        *nst = 0;
}

void imp_decide_greedy(cov_agent *a, const cov_state *s, cov_rng *rng, cov_decision *d)
{
    const int n = a->p.n;
    struct cov_agent_ws *w = a->ws;
    const imp_local *L = imp_local_of(a, s);
    if (tables_all(a, L)) {
        if (decide_identical(a, L, rng, d) == 0)
            return;
        d->joint = 0; /* unreachable: ask() always answers */
        return;
    }
    /* different tables (the shaped reward): the stage game and its
     * utilitarian correlated equilibrium, as the paper's method (the team
     * is small enough: cov_agent_init) */
    const cov_joint nj = a->nj;
    int nst;
    stage_game(a, L, &nst);
    /* the welfare; a welfare maximum that is a pure equilibrium is the uCE */
    double best = -DBL_MAX;
    for (cov_joint A = 0; A < nj; A++) {
        double v = 0.0;
        for (int j = 0; j < n; j++)
            v += w->payoff[(size_t)j * (size_t)nj + (size_t)A];
        w->prob[A] = v;
    }
    for (int k = 0; k < nst; k++)
        w->prob[w->cand[k]] = -DBL_MAX;
    for (cov_joint A = 0; A < nj; A++)
        if (w->prob[A] > best)
            best = w->prob[A];
    int nc = 0;
    int *cand = w->cand + nst;
    for (cov_joint A = 0; A < nj; A++)
        if (w->prob[A] == best && cov_ce_pure_ok(n, w->payoff, (int)A))
            cand[nc++] = (int)A;
    if (nc > 0) {
        d->ties = nc;
        d->joint = nc == 1 ? cand[0] : cand[cov_rng_below(rng, (uint32_t)nc)];
        return;
    }
    cov_lp_info info;
    cov_lp_status st = cov_ce_solve(w->ce, n, w->payoff, &a->p.lp, w->prob, &info);
    d->used_lp = 1;
    d->lp_status = (uint8_t)st;
    a->lp_solves++;
    if (st != COV_LP_OPTIMAL)
        a->lp_failures++;
    double total = 1.0;
    if (nst > 0 && st != COV_LP_BAD_INPUT && st != COV_LP_INFEASIBLE && st != COV_LP_UNBOUNDED) {
        for (int k = 0; k < nst; k++)
            w->prob[w->cand[k]] = 0.0;
        total = 0.0;
        for (cov_joint A = 0; A < nj; A++)
            if (w->prob[A] > 0.0)
                total += w->prob[A];
    }
    if (st == COV_LP_BAD_INPUT || st == COV_LP_INFEASIBLE || st == COV_LP_UNBOUNDED ||
        !(total > 0.0)) {
        /* no usable distribution: the first welfare maximum (that moves) */
        for (cov_joint A = 0; A < nj; A++) {
            double v = 0.0;
            for (int j = 0; j < n; j++)
                v += w->payoff[(size_t)j * (size_t)nj + (size_t)A];
            int stay = 0;
            for (int k = 0; k < nst; k++)
                stay |= w->cand[k] == (int)A;
            if (v == best && !stay) {
                d->joint = A;
                return;
            }
        }
        d->joint = 0;
        return;
    }
    d->joint = agent_draw(w->prob, (int)nj, total, rng);
}

/* ---- Q, its maximum, learning ---- */

/* The afterstate of (s, joint) at geometry L: its slots; 1 if it is a
 * success by the map (the success branch). */
static int after(const cov_agent *a, const imp_local *L, cov_joint joint, int sl[])
{
    uint8_t ac[COV_MAX_DRONES] = {0};
    act_of(a->p.n, joint, ac);
    slots_full(a, L, ac, sl);
    return success_branch(a) && success_of(a, L, sl) == success_target(a);
}

void imp_hold(cov_agent *a, const cov_state *s, cov_joint joint)
{
    struct cov_agent_ws *w = a->ws;
    if (!w->held)
        return;
    w->held_valid = 0;
    imp_entries(a, imp_local_of(a, s), joint, w->held);
    for (int j = 0; j < copies_of(a); j++)
        w->held_q[j] = (double)imp_q(a, j, s, joint);
    w->held_s = *s;
    w->held_joint = joint;
    w->held_valid = 1;
}

cov_real imp_q(const cov_agent *a, int j, const cov_state *s, cov_joint joint)
{
    const imp_local *L = imp_local_of(a, s);
    int sl[COV_MAX_DRONES];
    if (after(a, L, joint, sl))
        return (cov_real)graph_unfix(success_value(a));
    /* only the afterstate's terms (the same fixed-point values as the
     * tables': the decision's maximum is one of these sums) */
    const cov_real *th = a->theta[j];
    int64_t v = term_c(a, th);
    for (int d = 0; d < a->p.n; d++)
        v += term_u(a, th, L, d, sl[d]);
    for (int d = 0, p = 0; d < a->p.n; d++)
        for (int e = d + 1; e < a->p.n; e++, p++)
            v += term_p(a, th, L, p, sl[e] * IMP_S + sl[d]);
    return (cov_real)graph_unfix(v);
}

/* max over A of Q_j at geometry L (tables t of copy j): the success value if
 * a success is in reach, else F's maximum. */
static double qmax_at(const cov_agent *a, const imp_local *L, const int64_t *t)
{
    uint8_t act[COV_MAX_DRONES];
    int64_t best, aux;
    if (success_branch(a)) {
        imp_ask h = {OBJ_H, NULL, NULL, -1};
        if (ask(a, L, &h, &best, &aux, act) == 0 && best == success_target(a))
            return graph_unfix(success_value(a));
    }
    imp_ask f = {OBJ_F, t, NULL, -1};
    if (ask(a, L, &f, &best, &aux, act))
        return 0.0; /* cannot happen in a valid run: counted by the decision */
    return graph_unfix(best);
}

double imp_qmax(const cov_agent *a, int j, const cov_state *s)
{
    const imp_local *L = imp_local_of(a, s);
    int64_t *t = tab_scratch(a);
    imp_tables(a, a->theta[j], L, t);
    return (double)(cov_real)qmax_at(a, L, t);
}

/* The active features of (s, joint) (geometry L) into act. */
static void imp_entries(const cov_agent *a, const imp_local *L, cov_joint joint, imp_act *ac)
{
    const int n = a->p.n;
    int sl[COV_MAX_DRONES];
    ac->m = 0;
    for (int k = 0; k < IMP_W_MAX; k++)
        ac->x[k] = 0.0;
    ac->success = after(a, L, joint, sl);
    if (ac->success)
        return;
    for (int d = 0; d < n; d++) {
        for (int l = 0; l < a->ws->nlev; l++)
            ac->idx[ac->m++] = L->ue[d][sl[d]][l];
        if (a->ws->rel) {
            ac->idx[ac->m++] = L->re[d][sl[d]][0];
            ac->idx[ac->m++] = L->re[d][sl[d]][1];
        }
        if (a->ws->uns)
            ac->idx[ac->m++] = L->fe[d][sl[d]];
    }
    for (int d = 0, p = 0; d < n; d++) {
        for (int e = d + 1; e < n; e++, p++) {
            const int k = sl[e] * IMP_S + sl[d];
            if (L->po[p][k] >= 0)
                ac->idx[ac->m++] = L->po[p][k];
            for (int l = 0; l < a->ws->nlev; l++)
                if (L->pc[p][k][l] >= 0)
                    ac->idx[ac->m++] = L->pc[p][k][l];
        }
    }
    if (a->view) {
        const double m = map_norm(a);
        double unc = a->ws->map_cells > 0 ? (double)a->ws->map_cells : 0.0, ov = 0.0;
        for (int d = 0; d < n; d++)
            unc -= (double)L->cov[d][sl[d]];
        for (int d = 0, p = 0; d < n; d++)
            for (int e = d + 1; e < n; e++, p++) {
                const int k = sl[e] * IMP_S + sl[d];
                unc += (double)L->sf[p][k];
                ov += (double)L->ov[p][k];
            }
        ac->x[IMP_W_UNC] = unc / m;
        ac->x[IMP_W_OVL] = ov / a->ws->ovl_norm;
    }
    if (a->ws->uns) {
        /* the cells never seen less what each footprint would reveal (two
         * footprints that share never-seen cells count them twice: the
         * overlap's own term says what sharing costs) */
        double u = (double)a->ws->unmapped;
        for (int d = 0; d < n; d++)
            u -= (double)L->unm[d][sl[d]];
        ac->x[IMP_W_UNS] = u / ground(a);
    }
    if (a->ws->rec) {
        double r = 0.0;
        for (int d = 0; d < n; d++)
            r += (double)L->rc[d][sl[d]];
        ac->x[a->ws->wrec] = r / a->ws->rec;
    }
    if (!a->ws->cells)
        ac->x[IMP_W_BIAS] = 1.0;
}

/* |grad|^2 of the features: the sum of the entries' squared multiplicities
 * (shared tables can make two terms one entry) and of the scalars' squares */
static double imp_norm(const cov_agent *a, const imp_act *ac)
{
    double sq = 0.0;
    if (!a->ws->share) {
        sq = (double)ac->m; /* every entry in its own block: no repeats */
    } else {
        /* sum over the distinct entries of their multiplicity squared: the
         * entries sorted (a shell sort in place of a copy) */
        int32_t *v = a->ws->sortbuf;
        const int m = ac->m;
        memcpy(v, ac->idx, (size_t)m * sizeof *v);
        static const int gaps[] = {701, 301, 132, 57, 23, 10, 4, 1};
        for (size_t g = 0; g < sizeof gaps / sizeof gaps[0]; g++) {
            const int h = gaps[g];
            for (int i = h; i < m; i++) {
                const int32_t x = v[i];
                int j = i;
                for (; j >= h && v[j - h] > x; j -= h)
                    v[j] = v[j - h];
                v[j] = x;
            }
        }
        for (int i = 0; i < m;) {
            int k = i + 1;
            while (k < m && v[k] == v[i])
                k++;
            sq += (double)(k - i) * (double)(k - i);
            i = k;
        }
    }
    for (int k = 0; k < a->ws->nw; k++)
        sq += ac->x[k] * ac->x[k];
    return sq;
}

/* copy j += alpha delta grad / |grad|^2 (Q of the pair moves by alpha delta) */
static void imp_add(cov_agent *a, int j, const imp_act *ac, double norm, double delta)
{
    if (ac->success || !(norm > 0.0))
        return;
    const double step = a->p.alpha * delta / norm;
    cov_real *th = a->theta[j];
    const cov_real st = (cov_real)step;
    for (int k = 0; k < ac->m; k++)
        th[ac->idx[k]] += st;
    for (int k = 0; k < a->ws->nw; k++)
        if (ac->x[k] != 0.0)
            th[a->ws->wbase + k] += (cov_real)(step * ac->x[k]);
}

void imp_apply_td(cov_agent *a, int j0, int j1, const cov_state *s, cov_joint joint,
                  const double delta[])
{
    imp_act ac;
    const imp_act *h = held_for(a, s, joint);
    if (h)
        ac = *h;
    else
        imp_entries(a, imp_local_of(a, s), joint, &ac);
    const double norm = imp_norm(a, &ac);
    if (a->ws->alias) {
        /* one array for every copy: learned once (every drone's error is
         * the same with identical rewards) */
        imp_add(a, 0, &ac, norm, delta[0]);
        return;
    }
    for (int j = j0; j < j1; j++)
        imp_add(a, j, &ac, norm, delta[j - j0]);
}

void imp_learn_trace(cov_agent *a, const cov_state *s, cov_joint joint, const double delta[])
{
    struct cov_agent_ws *w = a->ws;
    if (w->last_explored)
        w->hlen = 0;
    const imp_act *h = held_for(a, s, joint);
    if (h)
        w->hist[w->hpos] = *h;
    else
        imp_entries(a, imp_local_of(a, s), joint, &w->hist[w->hpos]);
    w->hpos = (w->hpos + 1) % w->tlen;
    if (w->hlen < w->tlen)
        w->hlen++;
    const double gl = a->p.gamma * a->p.lambda;
    double g = 1.0;
    for (int k = 0, at = w->hpos; k < w->hlen; k++, g *= gl) {
        at = at == 0 ? w->tlen - 1 : at - 1;
        const double norm = imp_norm(a, &w->hist[at]);
        for (int j = 0; j < copies_of(a); j++)
            imp_add(a, j, &w->hist[at], norm, delta[j] * g);
    }
}

/* The team's errors: each drone's max over A' at s2 from its tables,
 * computed once for every drone whose tables are the same bytes as an
 * earlier drone's (with identical rewards: once). */
void imp_team_td(const cov_agent *a, const cov_state *s, cov_joint joint, const double r[],
                 const cov_state *s2, int terminal, double delta[])
{
    const int n = a->p.n, tl = imp_tab_len(a);
    double qm[COV_MAX_DRONES] = {0};
    if (!terminal) {
        const imp_local *L2 = imp_local_of(a, s2);
        int64_t *t[COV_MAX_DRONES];
        for (int j = 0; j < copies_of(a); j++) {
            t[j] = AG_TAB(a, j);
            imp_tables(a, a->theta[j], L2, t[j]);
            int k = 0;
            for (; k < j; k++)
                if (memcmp(t[k], t[j], (size_t)tl * sizeof(int64_t)) == 0)
                    break;
            qm[j] = k < j ? qm[k] : (double)(cov_real)qmax_at(a, L2, t[j]);
        }
        for (int j = copies_of(a); j < n; j++)
            qm[j] = qm[0];
    }
    const int held = held_for(a, s, joint) != NULL;
    for (int j = 0; j < n; j++) {
        double target = r[j] - a->p.step_cost;
        if (!terminal)
            target += a->p.gamma * qm[j];
        const int c = a->ws->alias ? 0 : j;
        delta[j] = target - (held ? a->ws->held_q[c] : (double)imp_q(a, c, s, joint));
    }
}

int imp_graph_edges(const cov_agent *a, const cov_state *s)
{
    const imp_local *L = imp_local_of(a, s);
    int edges = 0;
    for (int d = 0, p = 0; d < a->p.n; d++)
        for (int e = d + 1; e < a->p.n; e++, p++)
            edges += L->cl_of[d] == L->cl_of[e] || !L->pconst[p] || !L->oconst[p];
    return edges;
}

void imp_layout_info(const cov_agent *a, cov_agent_layout *L)
{
    const struct cov_agent_ws *w = a->ws;
    L->tilings = w->nlev;
    for (int l = 0; l < w->nlev; l++) {
        L->block[l] = w->lev_b[l];
        L->shifted[l] = w->lev_o[l] != 0;
        L->pair_kept[l] = w->cbase[l] >= 0;
        L->pair_entries[l] = (uint64_t)w->npt * (uint64_t)w->lev_n[l] * (uint64_t)w->lev_n[l];
        L->pair_dropped += w->npt > 0 && w->cbase[l] < 0;
    }
    L->far_pair_cells = a->p.n > COV_IMP_ALLPAIRS_MAX;
}

/* ---- a team that changes: the estimates into another team's layout ---- */

/* The old team's drone whose tables drone d of the new team takes: itself
 * while it was in the old team, else the old team's last drone */
static inline int resize_from(int d, int n_src)
{
    return d < n_src ? d : n_src - 1;
}

/* The old team's pair whose tables pair (d, e), d < e, of the new team
 * takes: the pair of the drones they take, in the same order; two drones
 * that take the same one (new drones, or a new one and the old team's
 * last) take the old team's last pair. -1: the old team had no pair. */
static inline int resize_pair(int d, int e, int n_src)
{
    if (n_src < 2)
        return -1;
    int a = resize_from(d, n_src), b = resize_from(e, n_src);
    if (a == b)
        a = n_src - 2, b = n_src - 1;
    return pair_index(n_src, a, b);
}

void imp_resize(cov_agent *dst, const cov_agent *src)
{
    const struct cov_agent_ws *dw = dst->ws, *sw = src->ws;
    const int nd = dst->p.n, ns = src->p.n, share = dw->share;
    const int copies = copies_of(dst);
    for (int jd = 0; jd < copies; jd++) {
        cov_real *T = dst->theta[jd];
        const cov_real *S = src->theta[sw->alias ? 0 : resize_from(jd, ns)];
        for (int k = 0; k < dw->theta_len; k++)
            T[k] = (cov_real)0;
        /* U: per level, one table shared, or one per drone */
        for (int l = 0; l < dw->nlev; l++) {
            const int nc = dw->lev_n[l];
            for (int d = 0; d < (share ? 1 : nd); d++) {
                const int from = share ? 0 : resize_from(d, ns);
                for (int c = 0; c < nc; c++)
                    T[dw->ubase[l] + d * nc + c] = S[sw->ubase[l] + from * nc + c];
            }
        }
        /* the tables relative to the map: two per drone, or two shared */
        for (int d = 0; dw->rel && d < (share ? 1 : nd); d++) {
            const int from = share ? 0 : resize_from(d, ns);
            for (int k = 0; k < 2 * dw->rlen; k++)
                T[dw->rbase + d * 2 * dw->rlen + k] = S[sw->rbase + from * 2 * sw->rlen + k];
        }
        /* the footprints' table (unseen): one per drone, or one shared */
        for (int d = 0; dw->uns && d < (share ? 1 : nd); d++) {
            const int from = share ? 0 : resize_from(d, ns);
            for (int k = 0; k < dw->flen; k++)
                T[dw->fbase + d * dw->flen + k] = S[sw->fbase + from * sw->flen + k];
        }
        /* P and C: per pair, or one table for every pair */
        for (int d = 0, p = 0; d < nd; d++) {
            for (int e = d + 1; e < nd; e++, p++) {
                if (share && p > 0)
                    break;
                const int q = share ? (sw->npt > 0 ? 0 : -1) : resize_pair(d, e, ns);
                if (q < 0)
                    continue;
                for (int k = 0; k < dw->noff; k++)
                    T[dw->pbase + p * dw->noff + k] = S[sw->pbase + q * sw->noff + k];
                for (int l = 0; l < dw->nlev; l++) {
                    if (dw->cbase[l] < 0 || sw->cbase[l] < 0)
                        continue;
                    const int64_t nn = (int64_t)dw->lev_n[l] * dw->lev_n[l];
                    for (int64_t k = 0; k < nn; k++)
                        T[dw->cbase[l] + p * nn + k] = S[sw->cbase[l] + q * nn + k];
                }
            }
        }
        /* the scalars, then the map and the camera (recent: no path, the
         * change ends an episode) */
        for (int k = 0; k < dw->nw; k++)
            T[dw->wbase + k] = S[sw->wbase + k];
        for (int k = dw->mbase; k < dw->vbase; k++)
            T[k] = S[sw->mbase + (k - dw->mbase)];
    }
}

/* Private to the agent core: the workspace an agent keeps in its caller's
 * memory (cov_agent.ws), and what the API (agent.c), the paper's method
 * (paper.c), the improved method (improved.c) and the map (map.c) share. */
#ifndef COV_AGENT_IMPL_H
#define COV_AGENT_IMPL_H

#include <stddef.h>
#include <stdint.h>

#include "cov/agent.h"
#include "cov/ce.h"

/* method = improved: the geometry of one state (improved.c): where each
 * drone can be after one joint action (slot k < 6: after its own action k,
 * clipped to the grid; slot 6: where it is, when a move is blocked), the
 * theta entry of its cell (U, or -1), with view the mapped field cells and
 * the cells never seen in each slot's footprint; for every pair (d, e) and
 * every pair of slots (e's slot major: [k_e 7 + k_d]) its entries (the
 * offset, or -1 beyond the offsets; the pair's two cells, or -1)
 * and with view the field cells both footprints see and the cells they
 * share; whether the pair's terms are the same for every pair of slots
 * (then it is no edge of the decision's graph); and the blocking clusters:
 * drones within L1 distance 2 of one another (chained), the only ones whose
 * moves can block each other. It depends on the state, the map and the
 * camera, never on theta. */
#define IMP_S COV_IMP_SLOTS
#define IMP_SS (COV_IMP_SLOTS * COV_IMP_SLOTS)
typedef struct imp_local {
    cov_pos at[COV_MAX_DRONES][IMP_S];
    int32_t ue[COV_MAX_DRONES][IMP_S][COV_IMP_TILINGS]; /* U's entry per level */
    int32_t re[COV_MAX_DRONES][IMP_S][2]; /* the relative tables' entries, or -1 */
    int32_t fe[COV_MAX_DRONES][IMP_S];    /* unseen: the footprints' table's entry, or -1 */
    int16_t cov[COV_MAX_DRONES][IMP_S];  /* view: mapped field cells in the footprint */
    int16_t unm[COV_MAX_DRONES][IMP_S];  /* view: cells never seen in the footprint */
    uint8_t rc[COV_MAX_DRONES][IMP_S];   /* recent: the drone's recent visits to the slot's cell */
    int32_t po[COV_MAX_PAIRS + 1][IMP_SS]; /* the offset's entry */
    int32_t pc[COV_MAX_PAIRS + 1][IMP_SS][COV_IMP_TILINGS]; /* the pair cells' entry per level, or -1 */
    int16_t sf[COV_MAX_PAIRS + 1][IMP_SS]; /* view: mapped field cells both see */
    int16_t ov[COV_MAX_PAIRS + 1][IMP_SS]; /* view: cells both see */
    uint8_t pconst[COV_MAX_PAIRS + 1];     /* the F terms constant over the slots */
    uint8_t oconst[COV_MAX_PAIRS + 1];     /* view: the footprints never meet */
    int ncl;                               /* blocking clusters */
    int cl_of[COV_MAX_DRONES];
    int cl_n[COV_MAX_DRONES];
    int cl_mem[COV_MAX_DRONES][COV_MAX_DRONES]; /* members, ascending */
} imp_local;

/* method = improved's scalars, at wbase: the uncovered share of the mapped
 * field and the share of cells two footprints see (view), a bias (without
 * cells) */
enum { IMP_W_UNC = 0, IMP_W_OVL = 1, IMP_W_BIAS = 2, IMP_W_COUNT = 3 };
/* ... and with unseen the share of the ground left never seen (a fourth
 * scalar: theta of the layouts without it is as before); with recent, after
 * them (at wrec), the drones' recent visits to their cells after the move */
enum { IMP_W_UNS = 3, IMP_W_MAX = 5 };

/* method = improved: the index of position q's cell, (x ny + y) nz + z */
static inline int imp_cell(const cov_agent *a, cov_pos q)
{
    return ((int)q.x * a->p.ny + (int)q.y) * a->p.nz + (int)q.z;
}

/* recent: a drone at q on the team's path (theta's entry: 1 + its cell; 0
 * is none) */
static inline cov_real path_code(const cov_agent *a, cov_pos q)
{
    return (cov_real)(1 + imp_cell(a, q));
}

/* The active features of one (state, joint action) (method = improved):
 * m one-hot entries (repeated when shared tables make two terms one
 * entry), the scalars' values x (IMP_W_*), and whether the afterstate is a
 * success by the map (its value is exact then: nothing to learn). */
typedef struct imp_act {
    int32_t idx[COV_IMP_ACT];
    int m;
    double x[IMP_W_MAX];
    int success;
} imp_act;

_Static_assert(sizeof(imp_local) <= COV_IMP_LOCAL_BYTES,
               "COV_IMP_LOCAL_BYTES (cov/agent.h) bounds a state's geometry");

/* The workspace: this fixed part, then the arrays it points at. */
struct cov_agent_ws {
    /* the paper's method: features per joint action (nx + ny + nz) n */
    int nf;
    /* method = improved: the layout of theta: U (ulen entries at ubase: a
     * drone's cell, if cells), P (npt tables of noff offsets, at pbase), C (npt tables of ncell^2 pair cells at cbase, when
     * pcell), the scalars at wbase (IMP_W_*), then with view the map M at
     * mbase */
    int ncell, rx, ry, noff, npair, ulen, npt;
    int nlev;                          /* levels of the cells' tables (0: no cells) */
    int lev_b[COV_IMP_TILINGS];         /* a tiling's block: b x b ground cells */
    int lev_o[COV_IMP_TILINGS];         /* and its shift (0 or b / 2) */
    int lev_gy[COV_IMP_TILINGS];        /* its blocks along y */
    int lev_n[COV_IMP_TILINGS];         /* its cells (blocks x altitudes) */
    int ubase[COV_IMP_TILINGS];         /* U at each level */
    int cbase[COV_IMP_TILINGS];         /* C at each level, or -1: it does not fit */
    unsigned pc_mask;                  /* the levels C has */
    int pbase, wbase, mbase;
    int32_t *sortbuf;                  /* shared tables: a step's entries sorted */
    int cells;          /* p.cells */
    int share;          /* improved: p.share (the tables shared by the drones and the pairs) */
    int alias;          /* the copies of theta are one array (identical rewards) */
    int theta_len;
    /* view: the map as bits (cells seen, of which the field: M's), the
     * camera's footprint half-widths, the field cells mapped in each
     * position's footprint (vcell, ncell entries) and in all */
    uint64_t map_seen[COV_MAP_WORDS], map_foi[COV_MAP_WORDS];
    int vhalf[COV_MAX_Z];
    int map_cells, unmapped;
    double ovl_norm;    /* the largest footprint's cells: x_ovl's scale (a pair's at most 1) */
    int32_t *vcell;     /* ... and the cells never seen in it (vunm) */
    int32_t *vunm;
    int32_t *psum;      /* prefix sums of the mapped field and the cells never seen,
                         * (nx + 1) (ny + 1) each, then the nearest cells' search */
    int rel;            /* p.relative: the tables relative to the map */
    int rbase;          /* their entries: the nearest field cell's, the nearest cell
                         * never seen's offset, each (2 R + 3)^2 nz (R = COV_REL_MAX),
                         * one table shared or one per drone */
    int rlen;           /* a table's entries */
    int nw;             /* the scalars at wbase: IMP_W_COUNT, + 1 with unseen, + 1 with recent */
    int uns;            /* p.unseen (with view): the scalar of the ground never seen, and
                         * the footprints' table (flen entries at fbase, shared or per
                         * drone) */
    int fbase, flen;
    /* recent (p.recent = W > 0): the scalar of the recent visits at wbase +
     * wrec; the team's path, newest first, at vbase: (W + 2) states of n
     * entries (1 + a drone's cell, 0 none), after the map and the camera */
    int rec, wrec, vbase;
    /* random fields (view with field_random or unseen): the step being
     * learned as the decision saw it, with the map of its state (held
     * before the next state's images change the map): its active entries
     * and every copy's Q */
    struct imp_act *held;
    double *held_q;
    int held_valid;
    cov_joint held_joint;
    cov_state held_s;
    int32_t *open;      /* unseen: the prefix sums of the field cells open to one drone
                         * (mapped, outside the others' footprints), (nx + 1) (ny + 1) */
    int8_t *near_f;     /* per ground cell the offset (dx, dy) to the nearest mapped
                         * field cell, clipped to +-(R + 1), or MAP_NONE */
    int8_t *near_u;     /* ... to the nearest cell never seen */
    /* improved, lambda > 0: the episode's last (state, joint action) pairs,
     * newest at hist[(hpos - 1) mod tlen]; cut by an exploratory action and
     * at the end of an episode */
    int tlen, hlen, hpos;
    uint8_t last_explored;  /* the last decision drew a random joint action */
    struct imp_act *hist; /* tlen pairs' active theta entries */
    /* scratch of a decision: the stage game payoff[j nj + A], a
     * distribution or values over the joint actions, candidates */
    double *payoff;
    double *prob;
    int *cand;
    /* improved: each copy's tables at a state (tabw: n 7 unary, npair 49
     * pair values, a constant; fixed point) and their sum (the welfare):
     * n + 1 of them; the graph solver's workspace and pool */
    int tabw;
    int64_t *tab;
    struct graph_ws *gw;
    int64_t *pool;
    int64_t pool_len;
    int64_t *fbuf;       /* one factor's table (values, keys) being built */
    uint8_t *sbuf;       /* the clusters' slots per joint action (fscratch bytes) */
    int64_t fscratch;
    int enumerate;       /* tests: every question by enumeration, not the graph */
    uint32_t graph_overflows; /* decisions the graph could not take (counted) */
    /* improved: the geometry of two states (lg_state[k], while lg_valid[k];
     * lg_mru the one used last): the state the drones observed and the
     * next one (improved.c's imp_local_of) */
    imp_local *lg[2];
    cov_state lg_state[2];
    int lg_valid[2];
    int lg_mru;
    cov_ce_ws *ce;
};

/* The copies of theta that learn (and hold the map and the path): every
 * drone's, or the one array of aliased copies */
static inline int copies_of(const cov_agent *a)
{
    return a->ws->alias ? 1 : a->p.n;
}

/* copy j's tables at the current state (improved; j = n: their sum) */
#define AG_TAB(a, j) ((a)->ws->tab + (size_t)(j) * (size_t)(a)->ws->tabw)


/* Draws a joint action from the distribution prob[0 .. nj-1] (the entries
 * <= 0 skipped) whose positive entries sum to total, by inverse CDF on one
 * uniform of rng. */
int agent_draw(const double *prob, int nj, double total, cov_rng *rng);

/* ---- the paper's method (paper.c) ---- */
cov_real paper_q(const cov_agent *a, int j, const cov_state *s, cov_joint joint);
cov_real paper_qmax(const cov_agent *a, int j, const cov_state *s);
void paper_decide_greedy(cov_agent *a, const cov_state *s, cov_rng *rng, cov_decision *d);
void paper_apply_td(cov_agent *a, int j, const cov_state *s, cov_joint joint, double delta);

/* ---- method = improved (improved.c) ---- */
/* the layout of theta: U, P, the pairs' joint cells, W, the map */
void imp_layout(struct cov_agent_ws *w, const cov_agent_params *p);
/* the geometry of s, cached for the errors and the decision at s */
void imp_local_keep(cov_agent *a, const cov_state *s);
void imp_hold(cov_agent *a, const cov_state *s, cov_joint joint);
cov_real imp_q(const cov_agent *a, int j, const cov_state *s, cov_joint joint);
double imp_qmax(const cov_agent *a, int j, const cov_state *s);
int imp_graph_edges(const cov_agent *a, const cov_state *s);
void imp_layout_info(const cov_agent *a, cov_agent_layout *L);
void imp_decide_greedy(cov_agent *a, const cov_state *s, cov_rng *rng, cov_decision *d);
void imp_apply_td(cov_agent *a, int j0, int j1, const cov_state *s, cov_joint joint,
                  const double delta[]);
void imp_learn_trace(cov_agent *a, const cov_state *s, cov_joint joint, const double delta[]);
void imp_team_td(const cov_agent *a, const cov_state *s, cov_joint joint, const double r[],
                 const cov_state *s2, int terminal, double delta[]);
/* dst's copies of theta from src's, a team of another size (cov_agent_resize) */
void imp_resize(cov_agent *dst, const cov_agent *src);

/* ---- the map of the field, method = improved with view (map.c) ---- */
/* the footprint of a drone at q: cells r[0] .. r[1] along x, r[2] .. r[3] along y */
static inline void map_rect(const cov_agent *a, cov_pos q, int r[4])
{
    const int h = a->ws->vhalf[q.z < COV_MAX_Z ? q.z : 0];
    r[0] = (int)q.x - h < 0 ? 0 : (int)q.x - h;
    r[1] = (int)q.x + h > a->p.nx - 1 ? a->p.nx - 1 : (int)q.x + h;
    r[2] = (int)q.y - h < 0 ? 0 : (int)q.y - h;
    r[3] = (int)q.y + h > a->p.ny - 1 ? a->p.ny - 1 : (int)q.y + h;
}

/* Ground cells both footprints r and q see. */
static inline int map_rect_overlap(const int r[4], const int q[4])
{
    const int wx = (r[1] < q[1] ? r[1] : q[1]) - (r[0] > q[0] ? r[0] : q[0]) + 1;
    const int wy = (r[3] < q[3] ? r[3] : q[3]) - (r[2] > q[2] ? r[2] : q[2]) + 1;
    return wx > 0 && wy > 0 ? wx * wy : 0;
}

static inline int map_overlap(const cov_agent *a, cov_pos u, cov_pos v)
{
    int r[4], q[4];
    map_rect(a, u, r);
    map_rect(a, v, q);
    return map_rect_overlap(r, q);
}

/* no such cell (the map has none) */
#define MAP_NONE ((int8_t)-128)

/* Mapped field cells inside the overlap of footprints r and q. */
int map_field_in_overlap(const cov_agent *a, const int r[4], const int q[4]);

/* the map's bits from theta_id's M (cov_agent_restore) */
void map_from_theta(cov_agent *a);
/* unseen: the field cells open to drone d at s (mapped, outside every
 * other drone's footprint at s) into open's prefix sums; with relative
 * also near_f := the offsets to the nearest of them (drone d's target) */
void map_open(const cov_agent *a, const cov_state *s, int d);
/* unseen, after map_open: at position q the open field cells in the
 * footprint, its cells, the open field cells in the ring of cells around
 * it, the ring's cells (each clipped to the grid) */
void map_open_counts(const cov_agent *a, cov_pos q, int out[4]);
/* a new map: the mapped field cells in every footprint (vcell), their count */
void map_update(cov_agent *a);

#endif

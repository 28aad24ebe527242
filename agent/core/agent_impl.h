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
 * drone can be after one joint action (slot k < 6: after its own action k;
 * slot 6: where it is), the U entry of each, the theta entries of the
 * tables and which pairs of actions can block a move (conf[p] bit a_d 6 +
 * a_e: the target of one of the two is where the other is or goes; near: any
 * bit set); with view, the mapped field cells in each slot's footprint and
 * twice the cells each pair's footprints share at each pair of slots
 * (go[p][slot of e][slot of d]); and for every joint action, the W index of
 * its gap as if no move were blocked (gidx) and, six joint actions at a time
 * (drone 0's actions), which have a move that is blocked indeed (blk bit
 * a_0). It depends on the state, the map and the camera, never on theta. */
typedef struct imp_local {
    cov_pos at[COV_MAX_DRONES][COV_IMP_SLOTS];
    int ub[COV_MAX_DRONES][COV_IMP_SLOTS];
    int32_t ix[COV_IMP_TAB];   /* the table's theta entry */
    int32_t ix2[COV_IMP_TAB];  /* its second (the pairs' joint cells), or -1 */
    uint64_t conf[COV_MAX_PAIRS + 1];
    uint8_t cm[COV_MAX_PAIRS + 1][COV_NUM_ACTIONS]; /* conf by e's action: bit a_d */
    int near;
    int32_t gm[COV_MAX_DRONES][COV_IMP_SLOTS];
    int32_t go[COV_MAX_PAIRS + 1][COV_IMP_SLOTS][COV_IMP_SLOTS];
    uint8_t *gidx;             /* 6^n, in the workspace */
    uint8_t *blk;              /* 6^(n-1) */
} imp_local;

_Static_assert(sizeof(imp_local) <= COV_IMP_LOCAL_BYTES,
               "COV_IMP_LOCAL_BYTES (cov/agent.h) bounds a state's geometry");

/* The workspace: this fixed part, then the arrays it points at. */
struct cov_agent_ws {
    /* the paper's method: features per joint action (nx + ny + nz) n */
    int nf;
    /* method = improved: the layout (ulen U entries, then P: flen0 in all) */
    int ncell, rx, ry, noff, npair, ulen, flen0;
    int npt;            /* P tables: npair, or 1 when shared */
    int pcell;          /* 1: the pairs' joint cells follow (COV_IMP_PCELL_MAX) */
    int share;          /* improved: p.share (the tables shared by the drones and the pairs) */
    int wbase, mbase;   /* view: W's entries follow the joint cells at wbase, then the map M */
    int theta_len;
    /* view: the map as bits (cells seen, of which the field: M's), the
     * camera's footprint half-widths, the field cells mapped in each
     * position's footprint (vcell, ncell entries) and in all */
    uint64_t map_seen[COV_MAP_WORDS], map_foi[COV_MAP_WORDS];
    int vhalf[COV_MAX_Z];
    int map_cells;
    int32_t *vcell;
    /* improved, lambda > 0: the episode's last (state, joint action) pairs,
     * newest at hist[(hpos - 1) mod tlen]; cut by an exploratory action and
     * at the end of an episode */
    int tlen, hlen, hpos;
    uint8_t last_explored;  /* the last decision drew a random joint action */
    int32_t (*hist)[COV_IMP_ACT]; /* tlen pairs' active theta entries */
    /* scratch of a decision: the stage game payoff[j nj + A], a
     * distribution or values over the joint actions, candidates */
    double *payoff;
    double *prob;
    int *cand;
    /* improved: each drone's tables at a state and their sum (n + 1 of
     * tabw), and the TD errors' tables at s' (n of tabw) */
    int tabw;
    double *tab, *ttab;
    /* improved: the geometry of state lc_state (valid while lc_valid: the
     * state the drones observed last, which the TD errors and then the
     * decision both need), and one more for any other state */
    imp_local *lc, *lt;
    cov_state lc_state;
    int lc_valid;
    cov_ce_ws *ce;
};

/* drone j's table k of the current state (improved) */
#define AG_TAB(a, j) ((a)->ws->tab + (size_t)(j) * (size_t)(a)->ws->tabw)

/* Draws a joint action from the distribution prob[0 .. nj-1] (the entries
 * <= 0 skipped) whose positive entries sum to total, by inverse CDF on one
 * uniform of rng. */
int agent_draw(const double *prob, int nj, double total, cov_rng *rng);

/* ---- the paper's method (paper.c) ---- */
cov_real paper_q(const cov_agent *a, int j, const cov_state *s, int joint);
cov_real paper_qmax(const cov_agent *a, int j, const cov_state *s);
void paper_decide_greedy(cov_agent *a, const cov_state *s, cov_rng *rng, cov_decision *d);
void paper_apply_td(cov_agent *a, int j, const cov_state *s, int joint, double delta);

/* ---- method = improved (improved.c) ---- */
/* the layout of theta: U, P, the pairs' joint cells, W, the map */
void imp_layout(struct cov_agent_ws *w, const cov_agent_params *p);
/* the geometry of s, cached for the errors and the decision at s */
void imp_local_keep(cov_agent *a, const cov_state *s);
cov_real imp_q(const cov_agent *a, int j, const cov_state *s, int joint);
double imp_qmax(const cov_agent *a, int j, const cov_state *s);
void imp_decide_greedy(cov_agent *a, const cov_state *s, cov_rng *rng, cov_decision *d);
void imp_apply_td(cov_agent *a, int j0, int j1, const cov_state *s, int joint,
                  const double delta[]);
void imp_learn_trace(cov_agent *a, const cov_state *s, int joint, const double delta[]);
void imp_team_td(const cov_agent *a, const cov_state *s, int joint, const double r[],
                 const cov_state *s2, int terminal, double delta[]);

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

/* W's index of a gap g: the mapped field cells no footprint covers, plus
 * twice the cells two footprints share; 0 exactly when the footprints
 * cover the mapped field without overlap. */
static inline int map_gap_index(int g)
{
    return g < 0 ? 0 : g > COV_IMP_GAP - 1 ? COV_IMP_GAP - 1 : g;
}

/* the map's bits from theta_id's M (cov_agent_restore) */
void map_from_theta(cov_agent *a);
/* a new map: the mapped field cells in every footprint (vcell), their count */
void map_update(cov_agent *a);

#endif

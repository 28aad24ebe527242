/* The learner of drone i of n: Multi-Agent Approximated Equilibrium-Based
 * Q-Learning (Algorithm 1 of the paper) with a fixed sparse representation.
 *
 * Portable core: no malloc, no stdio, no globals, no OS headers. The agent is
 * a small struct and a workspace in the caller's memory, sized by the
 * method's tables (cov_agent_mem_size: theta and its replicas, the map, the
 * decision's scratch), at most COV_AGENT_MEM_MAX bytes at this build's
 * maxima: static on a flight computer, from the heap on a host. What the
 * workspace holds is private to the core (agent/core/agent_impl.h).
 *
 * Features (Eq. 2-3): for each drone d a one-hot of x (nx values), y (ny) and
 * z (nz values), concatenated over the drones: F = (nx + ny + nz) n features
 * per joint action, stacked over the 6^n joint actions. theta has F 6^n
 * entries ((7+7+4) 2 36 = 1296 for the paper's setting), laid out as
 * theta[(A n + d) (nx + ny + nz) + f] with f = x, nx + y or nx + ny + z.
 * Q(S, A) = phi(S, A)^T theta (Eq. 4) is the sum of the 3n active entries.
 *
 * Each drone holds theta_i and a replica of every other theta_j, kept equal
 * to drone j's own by applying the TD errors drone j reports; so every drone
 * computes the same joint action with no central planner. */
#ifndef COV_AGENT_H
#define COV_AGENT_H

#include <stddef.h>
#include <stdint.h>
#include "cov/types.h"
#include "cov/rng.h"
#include "cov/ce.h"

/* the paper's method: teams of at most COV_LP_MAX_DRONES (its theta has a
 * block per joint action) */
#define COV_FEAT_MAX ((COV_MAX_X + COV_MAX_Y + COV_MAX_Z) * COV_LP_MAX_DRONES)
#define COV_THETA_MAX_PAPER (COV_FEAT_MAX * COV_MAX_JOINT)

/* method = improved: a factored linear Q on the joint afterstate, its size
 * growing with the number of drone pairs instead of 6^n (improved.c has
 * the whole of it). The moves are deterministic and known to the drones
 * (cov/moves.h), so joint action A from state S leads to the afterstate
 * S' = move(S, A), and every (S, A) with the same S' shares its value:
 *   Q_j(S, A) = R - step_cost                 S' a success by the map (view,
 *                                             identical rewards: exact)
 *             = sum_d U_j[d][cell(s'_d)]
 *             + sum_{d<e} P_j[(d,e)][off(s'_e - s'_d)] + C_j[(d,e)][cell d, cell e]
 *             + w_unc x_unc(S') + w_ovl x_ovl(S') + bias     otherwise
 * U: one-hot of drone d's own cell (cells = 1); P: one-hot of the pair's
 * relative offset (dx, dy within +-COV_REL_MAX, dz exact; no term for a
 * pair farther apart); C: the pair's two cells, when they fit
 * COV_IMP_PCELL_MAX (cells = 1); with view x_unc, the share of the mapped
 * field no footprint covers, and x_ovl, the cells two footprints share;
 * the bias without cells; with unseen (fields never seen) per drone a
 * footprints' table (its altitude, the open field cells in and around its
 * footprint, the cells never seen in it) and a fourth scalar, the share of
 * the ground left never seen. theta_j = U, P, the relative tables, the
 * footprints' table, C, the scalars, then with view the map. Each term a drone's or a pair's: the decision maximises
 * it exactly on the graph of the drones that interact. */
#define COV_REL_XY(m) (2 * ((m) - 1 < COV_REL_MAX ? (m) - 1 : COV_REL_MAX) + 1)
#define COV_MAX_PAIRS (COV_MAX_DRONES * (COV_MAX_DRONES - 1) / 2)
#define COV_IMP_CELLS (COV_MAX_X * COV_MAX_Y * COV_MAX_Z)
#define COV_IMP_OFFS (COV_REL_XY(COV_MAX_X) * COV_REL_XY(COV_MAX_Y) * (2 * COV_MAX_Z - 1))
/* Q: the pairs' joint cells, a one-hot of (cell of d, cell of e) after
 * their actions, when tables x cells^2 fits this budget (a table per pair,
 * or one shared by every pair: 2 drones on 7x7x4: 38,416; 4 drones on
 * 6x6x3: 69,984, shared 11,664) */
/* view: after the scalars the map itself, M[x ny + y] = 0 cell never
 * seen, 1 seen and not of the field, 2 of the field (as last seen;
 * cov_agent_observe writes it in every copy alike, learning never does):
 * kept in theta, it is checkpointed, digested and sent to a drone that
 * rejoins with everything else the drones learned */
/* the cells of level l's tables (blocks of 2^l x 2^l ground cells, every
 * altitude), at the maxima; and of every level the build keeps */
#define COV_IMP_LEV_CELLS(l)                                                                  \
    ((l) < COV_IMP_LEVELS ? ((COV_MAX_X + (1 << (l)) - 1) >> (l)) *                            \
                                ((COV_MAX_Y + (1 << (l)) - 1) >> (l)) * COV_MAX_Z              \
                          : 0)
/* the tilings: the cells, then two per coarser level (the second shifted by
 * half a block: one block more along x and y) */
#define COV_IMP_TILINGS (2 * COV_IMP_LEVELS - 1)
#define COV_IMP_LEV_CELLS2(l)                                                                 \
    ((l) < COV_IMP_LEVELS ? (((COV_MAX_X + (1 << (l)) - 1) >> (l)) + 1) *                      \
                                (((COV_MAX_Y + (1 << (l)) - 1) >> (l)) + 1) * COV_MAX_Z        \
                          : 0)
#define COV_IMP_UCELLS                                                                        \
    (COV_IMP_LEV_CELLS(0) + COV_IMP_LEV_CELLS(1) + COV_IMP_LEV_CELLS2(1) +                     \
     COV_IMP_LEV_CELLS(2) + COV_IMP_LEV_CELLS2(2) + COV_IMP_LEV_CELLS(3) + COV_IMP_LEV_CELLS2(3))
/* the tables relative to the map (relative): two per drone */
#define COV_IMP_RLEN (((2 * COV_REL_MAX + 3) * (2 * COV_REL_MAX + 3) + 1) * COV_MAX_Z)
/* the footprints' table (unseen): per drone a one-hot of (altitude, the
 * field cells open to it in its footprint, in the ring around it, the
 * cells never seen in it), each count in COV_IMP_FB buckets */
#define COV_IMP_FB 6
/* recent: the longest recent path a drone's term counts (states) */
#define COV_RECENT_MAX 8
#define COV_IMP_FLEN (COV_IMP_FB * COV_IMP_FB * COV_IMP_FB * COV_MAX_Z)
#define COV_THETA_MAX_IMPROVED \
    (COV_MAX_DRONES * (COV_IMP_UCELLS + 2 * COV_IMP_RLEN + COV_IMP_FLEN) +                 \
     COV_MAX_PAIRS * COV_IMP_OFFS +                                                          \
     COV_IMP_PCELL_MAX + 8 + COV_MAX_X * COV_MAX_Y +                                        \
     (COV_RECENT_MAX + 2) * COV_MAX_DRONES)
#if COV_IMPROVED_MAX
#define COV_THETA_MAX \
    (COV_THETA_MAX_PAPER > COV_THETA_MAX_IMPROVED ? COV_THETA_MAX_PAPER : COV_THETA_MAX_IMPROVED)
#else
#define COV_THETA_MAX COV_THETA_MAX_PAPER
#endif
/* improved: the longest eligibility trace (pairs of the episode kept) */
/* improved: active theta entries of one (state, joint action) */
#define COV_IMP_ACT (COV_MAX_DRONES * (COV_IMP_TILINGS + 3) + COV_MAX_PAIRS * (1 + COV_IMP_TILINGS) + 2)
/* where a drone can be after one joint action: after its own action 0 .. 5,
 * or (6) where it was, when the target cell held another drone */
#define COV_IMP_SLOTS 7
/* the improved stage game's tables of one drone at a state: U per drone and
 * slot, P per pair and pair of slots */
/* the ground cells' map (view): a bit per cell x ny + y */
#define COV_MAP_WORDS ((COV_MAX_X * COV_MAX_Y + 63) / 64)

/* Bounds of the workspace's parts at this build's maxima (the core checks
 * them): its fixed part, one state's geometry (method = improved), the
 * coordination graph's solver, and the whole workspace of any valid
 * parameters (cov_agent_mem_size), for placing it statically. */
#define COV_AGENT_WS_FIXED (768 + 16 * COV_MAP_WORDS + 4 * COV_MAX_Z)
#define COV_IMP_LOCAL_BYTES                                                                   \
    (COV_MAX_DRONES * COV_IMP_SLOTS * (21 + 4 * COV_IMP_TILINGS) +                            \
     (COV_MAX_PAIRS + 1) * (2 + (8 + 4 * COV_IMP_TILINGS) * COV_IMP_SLOTS * COV_IMP_SLOTS) +   \
     4 * COV_MAX_DRONES * (COV_MAX_DRONES + 3) + 64)
#define COV_GRAPH_FACTORS (3 * COV_MAX_DRONES + COV_MAX_PAIRS + 4)
#define COV_GRAPH_WS_BYTES                                                                    \
    ((size_t)COV_GRAPH_FACTORS * (64 + 16 * COV_MAX_DRONES) + 80 * COV_MAX_DRONES + 256)
#define COV_IMP_TABW (COV_MAX_DRONES * COV_IMP_SLOTS + COV_MAX_PAIRS * COV_IMP_SLOTS * COV_IMP_SLOTS + 1)
/* theta and its replicas: COV_THETA_MAX (with COV_IMPROVED_MAX=OFF the
 * paper's size: the improved method runs only where its theta fits that) */
#define COV_AGENT_THETA_BOUND ((size_t)COV_LP_MAX_DRONES * (size_t)COV_THETA_MAX)
#define COV_AGENT_MEM_MAX (((COV_AGENT_MEM_BOUND) + 7) / 8 * 8) /* a multiple of 8 */
#define COV_AGENT_MEM_BOUND                                                                   \
    (COV_AGENT_WS_FIXED + 2 * COV_IMP_LOCAL_BYTES + COV_AGENT_THETA_BOUND * sizeof(cov_real) +  \
     8 * (size_t)COV_IMP_CELLS + 22 * (size_t)(COV_MAX_X + 1) * (COV_MAX_Y + 1) +             \
     (size_t)COV_TRACE_MAX * (4 * COV_IMP_ACT + 48) +              \
     (size_t)(COV_LP_MAX_DRONES + 1) * COV_MAX_JOINT * 8 + (size_t)COV_MAX_JOINT * 4 +         \
     (size_t)(COV_MAX_DRONES + 2) * COV_IMP_TABW * 8 + COV_GRAPH_WS_BYTES +                    \
     33 * (size_t)COV_GRAPH_POOL + 4 * (size_t)COV_IMP_ACT + sizeof(cov_ce_ws) + 26 * 8 +     \
     (4 * (size_t)COV_IMP_ACT + 48 + 8 * (size_t)COV_MAX_DRONES) + 8)

typedef enum cov_agent_status {
    COV_AGENT_OK = 0,
    COV_AGENT_E_PARAM,  /* a parameter outside its range (see cov_agent_init) */
    COV_AGENT_E_MEMORY  /* the workspace is missing, misaligned or too small */
} cov_agent_status;

typedef struct cov_agent_params {
    int id;             /* this drone, 0 .. n-1 */
    int n;              /* drones */
    int nx, ny, nz;     /* grid */
    double gamma;       /* discount, [0, 1] */
    double alpha;       /* learning rate, (0, 1] */
    double eps_max, eps_min, eps_decay; /* Eq. 5: eps_k = min + (max-min) e^(-k/decay) */
    int method;         /* COV_METHOD_PAPER or COV_METHOD_IMPROVED */
    /* improved: eps_m = min + (max-min) e^(-m/eps_decay_episodes) after m
     * episodes (cov_agent_end_episode), in place of Eq. 5's per step decay
     * (0: Eq. 5 with eps_decay, for comparison) */
    double eps_decay_episodes;
    double q_init;      /* improved: every Q's initial value (optimism), |q_init| <= 1e6 */
    int share;          /* improved: 1: the drones are alike, so one U table for every
                         * drone and one P (and joint-cell) table for every pair, the
                         * same value for the pair's two orders: Q is symmetric under
                         * any permutation of the drones */
    int avoid_stay;     /* improved: 1: a greedy decision never picks a joint action that
                         * leaves every drone where it is (its afterstate is the state,
                         * which is not a success: in a deterministic world that only
                         * loses a step), unless every joint action does */
    double lambda;      /* improved: Watkins Q(lambda) trace decay, [0, 1) (0: one step) */
    int view;           /* improved: 1: the drones map the field from what their cameras
                         * see (cov_agent_observe) and Q has terms of how much of the
                         * mapped field the afterstate's footprints leave uncovered and
                         * how much they overlap */
    double step_cost;   /* improved: the learner's own cost of every step, [0, 1e3],
                         * subtracted from the reward in its TD target */
    int tiles;          /* improved, cells: coarser levels of the cells' tables, 0 ..
                         * COV_IMP_LEVELS - 1: blocks of 2 x 2, 4 x 4, ... ground cells
                         * (each altitude its own), which learn a value for a region at
                         * once and the fine cells refine it */
    int relative;       /* improved, view: 1: Q has per-drone tables of the offset to
                         * the nearest mapped field cell and to the nearest cell never
                         * seen (within +-COV_REL_MAX, and which way beyond): terms
                         * of the map relative to each drone, for any field */
    int cells;          /* improved: 1: Q has terms of the drones' own cells (U) and the
                         * pairs' cells (C, where they fit): it learns where this
                         * field's parts are; 0: only terms relative to the drones and
                         * their map (the offsets, the coverage scalars), and a bias */
    int identical;      /* improved: 1: every drone's reward is the same (the global
                         * reward): every copy of theta stays the same, so they are one
                         * array, and the decision maximises Q_0 on the coordination
                         * graph (any team); 0: the LP over the 6^n joint actions (at most
                         * COV_LP_MAX_DRONES drones) */
    double success_reward; /* improved, view, identical: the reward of a success (Eq. 1's
                         * r, 0.1): a success afterstate's exact value, less step_cost */
    int field_random;   /* 1: the run draws a new field of interest for every episode
                         * (field = random): what the drones mapped of one episode's
                         * field says nothing of the next one's; 0: one field per phase */
    int unseen;         /* improved, view: 1: Q has a term of the share of the ground the
                         * afterstate's footprints leave never seen (each drone's cells
                         * never seen in its footprint: a per-drone factor), the value
                         * of searching a field the drones do not know */
    int camera_inferred; /* improved, view: 1: each drone infers its camera's footprint
                         * half-widths from the images (cov_team_see's seen_all: every
                         * ground cell inside a footprint) instead of taking the
                         * announced ones; the estimates are theta's last nz entries, so
                         * they checkpoint, resume and rejoin with it; 0: announced */
    int recent;         /* improved: W (0 .. COV_RECENT_MAX): Q has a term of how often
                         * each drone was at its cell after the move in its last W
                         * states this episode (its own recent path, 0 .. 1 per drone):
                         * a memory of the episode, cleared at its end, from which the
                         * decision can learn to leave a place it keeps coming back to
                         * (a greedy cycle); the path is theta's last (W + 2) n entries,
                         * so it checkpoints, resumes and rejoins with it; 0: none */
    uint64_t shared_seed;  /* seed of the correlation device, equal on every drone */
    cov_lp_options lp;
} cov_agent_params;

/* What one decision did. */
typedef struct cov_decision {
    cov_joint joint;          /* the joint action A, sum_i a_i 6^i */
    uint8_t explored;   /* 1: random joint action (probability epsilon) */
    uint8_t used_lp;    /* 1: the pure shortcut did not apply; the LP ran */
    uint8_t lp_status;  /* cov_lp_status of the LP when used_lp */
    uint8_t pad;
    int ties;           /* welfare-maximising pure equilibria drawn among */
} cov_decision;

/* One drone's agent. Read-only for callers: the parameters, the learning
 * state and the copies of theta (in the workspace). */
typedef struct cov_agent {
    cov_agent_params p;
    cov_joint nj;       /* joint actions 6^n */
    int view;           /* improved with view: the agent maps the field (cov_agent_observe
                         * reads the camera's images) */
    uint64_t steps;     /* k of Eq. 5: env steps since training started */
    cov_rng shared;     /* the correlation device (identical on every drone) */
    uint32_t lp_solves; /* greedy decisions that needed the full LP */
    uint32_t lp_failures; /* of which did not return COV_LP_OPTIMAL */
    uint64_t episodes;  /* episodes ended (cov_agent_end_episode) */
    /* theta[p.id] is this drone's own; the others are replicas
     * (cov_agent_theta_len entries each) */
    cov_real *theta[COV_MAX_DRONES];
    struct cov_agent_ws *ws; /* the method's layout, map, trace and scratch (private) */
} cov_agent;

/* The paper's settings (section 4.3) for drone id of n on an nx x ny x nz
 * grid: gamma 0.9, alpha 0.1, epsilon 0.95 -> 0.05 with lambda 10,000 env
 * steps, the LP's default options; shared_seed as given. */
void cov_agent_params_paper(cov_agent_params *p, int id, int n, int nx, int ny, int nz,
                            uint64_t shared_seed);

/* The bytes of workspace an agent of p needs (0 if p is not valid):
 *   a fixed part (the layout, the map's bits, two states' geometry),
 *   + n theta_len reals (theta and the replicas),
 *   + the decision's scratch: (n + 1) 6^n doubles and 6^n ints (the stage
 *     game, its distribution, the candidates), the LP's workspace
 *     (cov_ce_ws, at this build's maxima); for method = improved also
 *     (2 n + 1) per-state tables of n 7 + 49 n(n-1)/2 + 8 doubles and two
 *     6^n-entry geometries; with view one int per grid cell; with lambda the
 *     trace (its length x (3 n(n-1)/2 + n + 1) ints),
 * each part aligned to 8 bytes. docs/design.md, "Memory", gives the figures
 * of the shipped configurations (covsize prints them). */
size_t cov_agent_mem_size(const cov_agent_params *p);

/* The workspace's parts (bytes; total as cov_agent_mem_size, alignment
 * included); 0, or -1 if p is not valid. */
typedef struct cov_agent_mem {
    size_t total;
    size_t fixed;      /* the layout, the map's bits */
    size_t geometry;   /* improved: two states' geometry (and their 6^n parts) */
    size_t theta;      /* theta and the replicas */
    size_t map;        /* view: the mapped field cells per position */
    size_t trace;      /* lambda: the eligibility trace */
    size_t decision;   /* the stage game, its distribution, the candidates */
    size_t tables;     /* improved: the per-state tables */
    size_t graph;      /* improved: the coordination graph's solver and its tables */
    size_t lp;         /* the LP's workspace (cov_ce_ws) */
} cov_agent_mem;
int cov_agent_mem_parts(const cov_agent_params *p, cov_agent_mem *m);

/* Sets theta_j = 0 for all j, steps = 0, seeds the correlation device with
 * (shared_seed, COV_STREAM_SHARED), the workspace in mem (size bytes, at
 * least cov_agent_mem_size(p), 8-byte aligned; the caller's until the agent
 * is no longer used). COV_AGENT_E_PARAM: p is not valid; COV_AGENT_E_MEMORY:
 * mem is NULL, misaligned or too small. */
cov_agent_status cov_agent_init(cov_agent *a, const cov_agent_params *p, void *mem,
                                size_t size);

/* An agent with its workspace at this build's maxima, for static placement
 * (a flight computer's RAM, a test): sizeof(cov_agent_static) is one
 * drone's agent, everything included. */
typedef struct cov_agent_static {
    cov_agent a;
    _Alignas(8) unsigned char mem[COV_AGENT_MEM_MAX];
} cov_agent_static;

static inline cov_agent_status cov_agent_init_static(cov_agent_static *s,
                                                     const cov_agent_params *p)
{
    return cov_agent_init(&s->a, p, s->mem, sizeof s->mem);
}

/* dst = src: the learning state and every copy of theta (the map too);
 * dst initialised with the same parameters. COV_AGENT_E_PARAM if not. */
cov_agent_status cov_agent_copy(cov_agent *dst, const cov_agent *src);

/* A team that changes (method = improved): dst, initialised for a team of
 * another size with src's parameters otherwise (its id any), takes src's
 * learning state (steps, episodes, the correlation device, the counters),
 * its camera and map, and its estimates copied into dst's layout. Shared
 * tables (share = 1) are the same tables in both layouts and are copied as
 * they are; per-drone tables (share = 0): drone d keeps its own while it
 * was in the old team, a new drone takes the old team's last drone's; pair
 * (d, e) takes the pair of the drones d and e take, and two drones that
 * take the same one take the old team's last pair (a team of one had none:
 * zero); with a copy of theta per drone, copy j takes copy j's, or the last
 * drone's likewise. A smaller team keeps its drones' and pairs' tables. The
 * trace is dropped (the change is between episodes). COV_AGENT_E_PARAM: a
 * method other than improved, or parameters that differ in more. */
cov_agent_status cov_agent_resize(cov_agent *dst, const cov_agent *src);

/* What an agent has learned besides theta: the step count k of Eq. 5, the
 * correlation device, the LP counters. Saved with every theta, it is the
 * whole learning state (checkpoints, resume, greedy evaluation, a drone that
 * rejoins). */
typedef struct cov_agent_learning {
    uint64_t steps;
    cov_rng shared;
    uint32_t lp_solves;
    uint32_t lp_failures;
    uint64_t episodes;
} cov_agent_learning;

void cov_agent_get_learning(const cov_agent *a, cov_agent_learning *l);

/* Restores a learning state: l, and theta_j from theta[j] (theta_len
 * entries each) for every drone j whose theta[j] is not NULL. Every value
 * is checked first (finite theta; the stream's increment odd, as PCG32
 * makes it); on COV_AGENT_E_PARAM nothing was changed. */
cov_agent_status cov_agent_restore(cov_agent *a, const cov_agent_learning *l,
                                   const cov_real *const theta[]);

/* Drone j's theta as this agent holds it (its own for j == p.id, else the
 * replica): cov_agent_theta_len entries. */
static inline const cov_real *cov_agent_theta(const cov_agent *a, int j)
{
    return a->theta[j];
}

/* Number of theta entries per drone: (nx + ny + nz) n 6^n for the paper's
 * method; n cells + pairs offsets for the improved one. */
int cov_agent_theta_len(const cov_agent *a);

/* The theta entries per drone that p needs, whether or not they fit this
 * build's COV_THETA_MAX (cov_agent_init refuses p when they do not, and
 * a flight computer says so); -1 if p is not valid. */
long cov_agent_theta_len_for(const cov_agent_params *p);

/* Eq. 5 at the agent's current step count. */
double cov_agent_epsilon(const cov_agent *a);
/* Eq. 5 after `steps` env steps, for parties that hold no agent. */
double cov_epsilon_at(const cov_agent_params *p, uint64_t steps);
/* The epsilon of p's method after `steps` env steps and `episodes` ended
 * episodes: Eq. 5 for the paper's, the per episode decay for the improved. */
double cov_epsilon_of(const cov_agent_params *p, uint64_t steps, uint64_t episodes);

/* The end of an episode (the improved method's epsilon counts them); every
 * drone of a team calls it at the same point. */
void cov_agent_end_episode(cov_agent *a);

/* improved, view: the camera, half[z] (z < nz) its footprint half-width at
 * altitude z in cells (the world's, clipped to the grid). A drone sees
 * ground cell (cx, cy) from (x, y, z) iff |cx - x| <= half[z] and |cy - y|
 * <= half[z]. Returns 1 if it changed. */
int cov_agent_set_camera(cov_agent *a, const int half[]);

/* improved, view: what the cameras saw at state s: seen_foi holds the
 * field's cells inside the footprints at s (bit x ny + y; bits outside them
 * are ignored; not read without view). The map takes them: every cell in a
 * footprint is seen, and of the field as given. Every drone of a team calls
 * it at the same points with the same view: at the start state of an
 * episode, and at the state after each step before its learning. Returns 1
 * if the map changed. (For either improved method it also keeps the
 * geometry of s that the TD errors and the decision at s need: calling it
 * saves their computing it twice, and changes no result.) */
int cov_agent_observe(cov_agent *a, const cov_state *s, const uint64_t seen_foi[]);

/* improved, view, camera_inferred: the camera inferred from the images at
 * s (seen_all: every ground cell inside some drone's footprint, bit x ny +
 * y; seen_foi as cov_agent_observe), starting from the estimates theta
 * holds (an altitude never estimated: announced[z], or the camera in force
 * when announced is NULL). At every altitude a drone flies at, the estimate
 * is at most the largest half-width whose square (clipped to the grid)
 * around each drone there lies inside seen_all; when the squares of the
 * estimates then leave a cell of seen_all uncovered (a wider camera), every
 * such altitude takes that largest half-width. An altitude no drone flies
 * at keeps its estimate. The estimates go into every copy of theta and
 * into the camera in force (cov_agent_set_camera), and the map takes a
 * cell as seen exactly when seen_all holds it. Returns 1 if the camera or
 * the map changed. A no-op returning 0 without view or camera_inferred. */
int cov_agent_infer_camera(cov_agent *a, const int announced[], const cov_state *s,
                           const uint64_t seen_foi[], const uint64_t seen_all[]);
/* improved, view, camera_inferred: the estimates theta holds, half[z] for z
 * < nz (-1: never estimated). Returns nz, or 0 without camera_inferred. */
int cov_agent_camera_estimates(const cov_agent *a, int half[]);

/* improved, view, with field_random or unseen: the step (s, joint) about to
 * be learned, held with the map of its decision before the images of the
 * next state change the map (cov_team_on_state does it): the TD error's
 * Q(s, joint) and the entries it updates are then the decision's own. A
 * no-op otherwise. */
void cov_agent_hold(cov_agent *a, const cov_state *s, cov_joint joint);

/* improved, view: the map forgotten, every ground cell never seen again, in
 * every copy of theta (cov_agent_end_episode does it when the fields are
 * random, so that every episode starts with an empty map). */
void cov_agent_forget(cov_agent *a);
/* improved, recent: the team at s, put on its path (the newest first, in
 * every copy of theta); cov_team_see does it at every state it is shown, so
 * show each state once. Returns 1 if the agent keeps a path (it changed). */
int cov_agent_path_push(cov_agent *a, const cov_state *s);
/* improved, recent: the path emptied (cov_agent_end_episode does it) */
void cov_agent_path_clear(cov_agent *a);
/* improved, recent: the path as theta ends with it ((W + 2) n entries,
 * at most (COV_RECENT_MAX + 2) COV_MAX_DRONES; returns their number, 0
 * without recent), and a path put back into every copy (NULL: emptied) */
int cov_agent_path_get(const cov_agent *a, cov_real *path);
void cov_agent_path_put(cov_agent *a, const cov_real *path);
/* improved, view: the map as theta holds it (nx ny reals, 0 never seen, 1
 * seen, 2 of the field; 0 entries without view), and a map put back into
 * every copy (cells not 0, 1 or 2 are taken as never seen). */
int cov_agent_map_get(const cov_agent *a, cov_real *m);
void cov_agent_map_put(cov_agent *a, const cov_real *m);

/* Portable, deterministic e^x (same bits on every IEEE-754 platform). */
double cov_exp(double x);

/* Q_j(S, A) from theta_j. */
cov_real cov_agent_q(const cov_agent *a, int j, const cov_state *s, cov_joint joint);

/* method = improved: what its representation holds. The cells' tables have
 * `tilings` tilings (the grid's cells, then blocks of 2^l x 2^l cells, each
 * coarser level twice: from the corner and shifted by half a block); the
 * pairs' joint-cell table of a tiling is in theta only while the finer
 * ones and it fit COV_IMP_PCELL_MAX entries: the others are left out, and
 * said (covtrain and covrun print them; their summaries name them). */
typedef struct cov_agent_layout {
    int tilings;                         /* 0: the paper's method, or cells = 0 */
    int block[COV_IMP_TILINGS];          /* a tiling's block side, cells */
    int shifted[COV_IMP_TILINGS];        /* 1: shifted by half a block */
    int pair_kept[COV_IMP_TILINGS];      /* 1: its pairs' joint-cell table is in theta */
    uint64_t pair_entries[COV_IMP_TILINGS]; /* that table's entries, kept or not */
    int pair_dropped;                    /* tilings whose pairs' table was left out */
    int far_pair_cells;                  /* 1: a team over COV_IMP_ALLPAIRS_MAX drones: a
                                          * pair's joint cells only within the offsets' reach */
} cov_agent_layout;
void cov_agent_layout_of(const cov_agent *a, cov_agent_layout *L);

/* method = improved: the edges of the coordination graph of state s, the
 * pairs of drones whose terms depend on both their actions (or that share a
 * blocking cluster); 0 for the paper's method. What a decision costs grows
 * with these, not with 6^n (covbench scale prints their mean). */
int cov_agent_graph_edges(const cov_agent *a, const cov_state *s);

/* max over A' of Q_j(S, A'). */
cov_real cov_agent_qmax(const cov_agent *a, int j, const cov_state *s);

/* The joint action for state s: with probability eps a uniformly random joint
 * action; otherwise the utilitarian correlated equilibrium of the stage game
 * (Q_0 .. Q_{n-1} at s), drawn from its distribution. Every random draw comes
 * from rng: pass &a->shared in training (all drones then draw alike), another
 * stream for evaluation. */
void cov_agent_decide(cov_agent *a, const cov_state *s, double eps, cov_rng *rng,
                      cov_decision *d);

/* This drone's TD error for the transition (s, joint, r, s2):
 * delta = r + gamma max_A' Q_i(s2, A') - Q_i(s, joint), or r - Q_i(s, joint)
 * when s2 is terminal (a success state). */
double cov_agent_td_error(const cov_agent *a, const cov_state *s, cov_joint joint, double r,
                          const cov_state *s2, int terminal);

/* Drone j's TD error computed on this agent's copy of theta_j (equal to
 * drone j's own while the replicas agree). */
double cov_agent_td_error_of(const cov_agent *a, int j, const cov_state *s, cov_joint joint,
                             double r, const cov_state *s2, int terminal);

/* theta_j += alpha delta phi(s, joint): the 3n active entries, for the own
 * theta (j == id) and for the replicas alike. */
void cov_agent_apply_td(cov_agent *a, int j, const cov_state *s, cov_joint joint, double delta);

/* The end of an env step of Algorithm 1, given the whole team's TD errors:
 * every drone's error delta[j], in drone order, to every copy theta_j, then
 * k += 1. Every drone of a team calls it with the same errors. */
void cov_agent_learn_td(cov_agent *a, const cov_state *s, cov_joint joint, const double delta[]);

/* Every drone's TD error for the transition (s, joint, r[], s2), each on
 * this agent's copy of that drone's theta, all before any update. */
void cov_agent_team_td(const cov_agent *a, const cov_state *s, cov_joint joint, const double r[],
                       const cov_state *s2, int terminal, double delta[]);

/* FNV-1a 64 digest of theta_j's bytes, to check replicas agree. */
uint64_t cov_agent_digest(const cov_agent *a, int j);
/* The same digest of len theta entries anywhere (a copy being received). */
uint64_t cov_theta_digest(const cov_real *theta, int len);

#endif

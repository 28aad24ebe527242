/* The field-coverage world of section 4.1 of the paper, as a portable
 * library: no I/O, no malloc, no globals. Everything is sized by the compiled
 * maxima in cov_config.h.
 *
 * Coordinates: ground cell (x, y) with 0 <= x < nx, 0 <= y < ny; a drone at
 * (x, y, z) has altitude 1 <= z <= nz - 1. A drone sees ground cell (cx, cy)
 * iff |cx - x| <= z tan(fov) and |cy - y| <= z tan(fov) (closed square, 1e-9
 * tolerance, clipped to the grid). */
#ifndef COV_SIM_H
#define COV_SIM_H

#include <stddef.h>
#include <stdint.h>
#include "cov/moves.h"
#include "cov/rng.h"
#include "cov/types.h"

#define COV_GROUND_CELLS_MAX (COV_MAX_X * COV_MAX_Y)
#define COV_GROUND_WORDS ((COV_GROUND_CELLS_MAX + 63) / 64)
#define COV_POSITIONS_MAX (COV_MAX_X * COV_MAX_Y * (COV_MAX_Z - 1))

/* The reward of Eq. 1 (r) and the default episode cap. */
#define COV_REWARD_SUCCESS 0.1
#define COV_DEFAULT_MAX_STEPS 2000

typedef enum cov_status {
    COV_OK = 0,
    COV_E_GRID,     /* grid size outside 1..max (x, y) or 2..max (z) */
    COV_E_DRONES,   /* drone count outside 1..max or above the number of cells */
    COV_E_FOV,      /* field-of-view half-angle outside (0, 90) degrees */
    COV_E_FOI_EMPTY,/* the field of interest has no cell */
    COV_E_STEPS     /* max_steps < 1 */
} cov_status;

const char *cov_status_str(cov_status s);

/* What each drone is rewarded for (section 4.1). */
typedef enum cov_reward_mode {
    COV_REWARD_GLOBAL = 0, /* Eq. 1: r to every drone on success, else 0 */
    COV_REWARD_SHAPED = 1  /* Eq. 1 plus a potential-based term per drone (cov_world_step) */
} cov_reward_mode;

typedef struct cov_reward_params {
    cov_reward_mode mode;
    double shaping;     /* weight of the shaping potential */
    double gamma;       /* the learners' discount, which potential-based shaping needs */
} cov_reward_params;

/* A set of ground cells, bit (x * ny + y). */
typedef struct cov_bits {
    uint64_t w[COV_GROUND_WORDS];
} cov_bits;

typedef struct cov_world {
    int nx, ny, nz;     /* grid */
    int n;              /* drones */
    int nwords;         /* words of cov_bits in use */
    int max_steps;      /* episode cap */
    cov_reward_params reward; /* global by default (cov_world_init) */
    double fov_deg;     /* camera half-angle */
    int half[COV_MAX_Z];/* footprint half-width (cells) at each altitude, at most max(nx, ny) */
    cov_bits foi;       /* the field of interest */
    int foi_cells;      /* |FOI|, the fb of Eq. 1 */
    /* footprint of a drone at each position, index cov_pos_index() */
    cov_bits fp[COV_POSITIONS_MAX];
} cov_world;

/* foi: nx * ny bytes, foi[x * ny + y] != 0 marks a cell of interest. */
cov_status cov_world_init(cov_world *w, int nx, int ny, int nz, int n,
                          double fov_deg, const uint8_t *foi, int max_steps);

/* Sets the rewards of cov_world_step (cov_world_init sets Eq. 1's global
 * reward). */
void cov_world_set_reward(cov_world *w, const cov_reward_params *r);

/* Footprint half-width in cells at altitude z for half-angle fov_deg,
 * saturated at COV_HALF_MAX (cov_world_init clips it to the grid). */
#define COV_HALF_MAX 255
int cov_half_width(double fov_deg, int z);

static inline int cov_pos_index(const cov_world *w, cov_pos p)
{
    return ((int)p.x * w->ny + (int)p.y) * (w->nz - 1) + ((int)p.z - 1);
}

/* What the cameras see in a state. */
typedef struct cov_view {
    int coverage; /* FOI cells seen by at least one drone */
    int overlap;  /* grid cells seen by two or more drones */
    int success;  /* every FOI cell seen and no overlap (Eq. 1 with fb = |FOI|) */
} cov_view;

void cov_look(const cov_world *w, const cov_state *s, cov_view *v);

/* The camera images of state s: the field's cells inside some drone's
 * footprint (what the drones see of the field). */
void cov_seen_foi(const cov_world *w, const cov_state *s, cov_bits *out);
/* Every ground cell inside some drone's footprint at s, of the field or not
 * (the images' extent: what a camera inferred from them is measured by). */
void cov_seen(const cov_world *w, const cov_state *s, cov_bits *out);
int cov_is_success(const cov_world *w, const cov_state *s);

/* Per-drone terms for shaped rewards: fov_foi[i] = FOI cells in drone i's
 * footprint, shared[i] = cells of drone i's footprint also seen by another. */
void cov_drone_terms(const cov_world *w, const cov_state *s,
                     int fov_foi[], int shared[]);

/* Applies one individual action per drone with the social convention
 * (cov/moves.h: the joint-action codec and the move rule): drones move one
 * at a time, drone 0 first; a move that leaves the grid (or the altitudes
 * 1 .. nz-1) is clipped, i.e. the drone stays; a drone whose target cell is
 * occupied at that moment stays where it is. */
void cov_step(const cov_world *w, cov_state *s, const uint8_t act[]);

/* One env step as the world plays it: the joint action applied (cov_step),
 * success, truncation and every drone's reward. */
typedef struct cov_transition {
    cov_state s2;                  /* the state after the step */
    int success;                   /* s2 is a success state (terminal) */
    int truncated;                 /* not a success, and the episode's step cap is reached */
    double r[COV_MAX_DRONES];      /* each drone's reward */
} cov_transition;

/* Applies joint action `joint` in state s, the (t+1)-th step of an episode.
 * Rewards: Eq. 1 (COV_REWARD_SUCCESS on success, else 0); shaped mode adds
 * gamma phi_i(s2) - phi_i(s) with the potential phi_i = shaping (own FOI
 * cells - own cells another drone also sees) / |FOI|, and phi = 0 after a
 * success (potential-based shaping keeps Eq. 1's optimal policies). */
void cov_world_step(const cov_world *w, const cov_state *s, cov_joint joint, int t,
                    cov_transition *out);

/* The rewards of the transition s -> s2 alone (as cov_world_step). */
void cov_world_rewards(const cov_world *w, const cov_state *s, const cov_state *s2,
                       int success, double r[]);

/* Draws distinct random cells for every drone: for drone 0, 1, ... in turn,
 * x = below(nx), y = below(ny), z = 1 + below(nz - 1), redrawn while the cell
 * is taken. A start that is already a success is redrawn whole (at most 1000
 * times; the return value is the number of redraws, or -1 if every draw was a
 * success state), so every episode needs at least one step. */
int cov_reset(const cov_world *w, cov_state *s, cov_rng *rng);

/* 1 if two drones share a cell or a drone is outside the grid. */
int cov_state_invalid(const cov_world *w, const cov_state *s);

/* ---------------------------------------------------------------------------
 * Optimal-length oracle: exact minimum number of joint steps to a success
 * state, by breadth-first search over the joint state space. A state is
 * encoded as sum_i q_i * P^i with q_i = cov_pos_index(p_i) and
 * P = nx * ny * (nz - 1).
 * ------------------------------------------------------------------------- */
#define COV_ORACLE_NO_SUCCESS  (-1) /* no success state exists at all */
#define COV_ORACLE_UNREACHABLE (-2) /* success states exist, none reachable */
#define COV_ORACLE_TOO_LARGE   (-3) /* state space larger than the workspace */

/* Number of joint states P^n, or 0 if it exceeds limit. */
uint64_t cov_oracle_states(const cov_world *w, uint64_t limit);
uint32_t cov_state_encode(const cov_world *w, const cov_state *s);
void cov_state_decode(const cov_world *w, uint32_t code, cov_state *s);

/* The success states as sets of cells, by an exact-cover search: the first
 * field cell no footprint sees yet is seen by exactly one drone, at one of
 * the positions whose footprint holds it and overlaps none placed; once the
 * field is covered, the other drones' footprints see no cell seen already
 * (positions in increasing order). A branch ends where the field cells left
 * need more drones than are left (cells no footprint can share need one
 * each). Each set once, as n position indices
 * (cov_pos_index), into sets[count * n ..] while count < cap; sets NULL (or
 * cap 0): stops at the first. budget bounds the search's steps. Returns
 * COV_SETS_ALL (every set is in sets, *count of them), COV_SETS_NONE (no
 * success state exists), COV_SETS_MORE (more than cap exist: the first cap
 * are in sets) or COV_SETS_BUDGET (the budget ran out: *count found so far,
 * maybe more). A success state is any assignment of a set's cells to the
 * drones. */
#define COV_SETS_ALL 1
#define COV_SETS_NONE 0
#define COV_SETS_MORE (-1)
#define COV_SETS_BUDGET (-2)
int cov_success_sets(const cov_world *w, uint32_t *sets, int64_t cap, int64_t budget,
                     int64_t *count);

/* 1 if some placement of the drones is a success state, 0 if none is, -1 if
 * the search (cov_success_sets) gave up after COV_ANY_SUCCESS_BUDGET steps
 * (unknown). */
#define COV_ANY_SUCCESS_BUDGET 200000000LL
int cov_any_success(const cov_world *w);

/* Forward BFS from start. Workspace: queue of nstates uint32 and a bitset of
 * (nstates + 63) / 64 words, nstates = cov_oracle_states(). Returns the
 * distance (0 if start is a success) or a COV_ORACLE_* code. */
int cov_oracle_bfs(const cov_world *w, const cov_state *start,
                   uint32_t *queue, uint64_t *seen, uint64_t nstates);

/* Distance of every state to the nearest success state, by backward sweeps
 * (dist[s] = 1 + min over joint actions of dist[T(s, A)]): dist has nstates
 * entries; invalid and unreachable states get -1. Returns the largest finite
 * distance, or a COV_ORACLE_* code. */
int cov_oracle_table(const cov_world *w, int16_t *dist, uint64_t nstates);
/* The same table by a backward search from the success states, one drone's
 * move at a time, 64 states at a time (oracle.c): the same distances, each
 * state of each drone's layer expanded once instead of 6^n successors per
 * state and sweep (3 drones on 7x7x4: 60 ms instead of a minute).
 * Workspace ws: COV_ORACLE_BW_WORDS(nstates, positions, n) words (n + 1
 * bitsets of the states, 7 bitsets and a byte per position, positions = nx
 * ny (nz - 1)). */
#define COV_ORACLE_BW_WORDS(nstates, positions, n)                                   \
    (((uint64_t)(n) + 1) * (((nstates) + 63) / 64) + 7 * ((positions) / 64 + 2) + \
     ((positions) + 7) / 8)
int cov_oracle_table_bw(const cov_world *w, int16_t *dist, uint64_t nstates, uint64_t *ws);
/* The same from the caller's success states: dist holds 0 at every success
 * state (all of them) and -1 elsewhere (cov_success_sets finds them faster
 * than a scan of every state). */
int cov_oracle_table_bw_from(const cov_world *w, int16_t *dist, uint64_t nstates, uint64_t *ws);

/* ---------------------------------------------------------------------------
 * An admissible lower bound of the optimal episode length, for any team and
 * grid, in microseconds (bound.c). reach(d, c): the fewest moves that bring
 * drone d to a position whose footprint holds field cell c (over the
 * altitudes z', the altitude difference plus the x and y distance beyond
 * z''s half-width). Each step moves each drone at most one cell along one
 * axis, and blocking only keeps a drone where it is, so a drone needs at
 * least reach(d, c) steps to see c; a success state sees every field cell.
 * The bound is the larger of
 *   - max over field cells c of min over drones d of reach(d, c): some drone
 *     must see c at the end;
 *   - over the keys, field cells pairwise more than 2 x the widest
 *     half-width apart along x or y (no footprint holds two of them, so
 *     each needs a drone of its own): the least T such that the keys can be
 *     given distinct drones with reach <= T (a bottleneck assignment).
 * Both change by at most 1 per step (every reach does), so the bound is
 * consistent as well as admissible: an A* heuristic. In a joint step under
 * way (drones 0 .. moved-1 have moved, the others not yet), a drone that has
 * moved has one move fewer left: its reach counts one more, and the bound is
 * at least 1 (the step must end).
 * ------------------------------------------------------------------------- */
typedef struct cov_lb {
    int n, nx, ny, nz;
    int ncells;                   /* field cells, the keys first */
    int nkeys;                    /* keys found (n + 1: no success state exists) */
    uint8_t cx[COV_GROUND_CELLS_MAX], cy[COV_GROUND_CELLS_MAX];
    uint16_t reach[(COV_MAX_Z - 1) * COV_MAX_X * COV_MAX_Y]; /* [(z - 1, |dx|, |dy|)] */
} cov_lb;

void cov_lb_init(cov_lb *b, const cov_world *w);
/* The bound from positions p (drones 0 .. moved-1 moved in the step under
 * way; 0 for a state). */
int cov_lb_eval(const cov_lb *b, const cov_pos p[], int moved);
/* 1 if the keys prove that no success state exists (n + 1 of them). */
int cov_lb_separated(const cov_lb *b);

#endif

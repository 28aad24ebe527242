/* A flat C API over the simulator core, the agent core and the host's
 * configuration and checkpoint readers, for foreign-function callers (the
 * Python package covswarm loads it with ctypes as libcovswarm_c.so).
 *
 * Every function takes and returns plain integers, doubles, byte arrays and
 * opaque handles, so a caller needs no knowledge of the cores' structs. A
 * state is 3 n bytes: x, y, z of drone 0, then drone 1, ... A random stream
 * is two uint64 (PCG32's state and increment, cov_rng's layout), updated in
 * place. Functions that can fail return -1 (or NULL) and write one message
 * naming the file, line and key into err (errlen bytes, NUL-terminated);
 * *bad_input (may be NULL) tells a bad input (1) from a failed operation
 * (0). Host only (stdio, malloc). */
#ifndef COV_CAPI_H
#define COV_CAPI_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* The library is built with hidden visibility: what is declared here is
 * all it exports. */
#pragma GCC visibility push(default)

/* Raised whenever a function, a struct or a meaning below changes. */
#define COVPY_ABI 2 /* 2: covpy_agent_see */

typedef struct covpy_env covpy_env;
typedef struct covpy_agent covpy_agent;

/* What a loaded configuration is (cov_config), fixed layout. */
typedef struct covpy_info {
    uint32_t size;               /* sizeof(covpy_info), checked by the caller */
    int32_t nx, ny, nz, drones, max_steps, episodes;
    int32_t change_episode;      /* -1: no change */
    int32_t phases;              /* 1, or 2 with a change */
    int32_t reward;              /* 0 global (Eq. 1), 1 shaped */
    int32_t method;              /* 0 paper, 1 improved */
    int32_t eval_every, eval_starts, eval_max_steps;
    int32_t foi_cells[2];        /* |FOI| of each phase */
    int32_t joint_count;         /* 6^drones */
    int32_t oracle;              /* 1: the optimal-length oracles were built */
    uint64_t seed, eval_seed;
    double fov_deg[2];
    double gamma, alpha, eps_max, eps_min, eps_decay, shaping;
    char name[64];               /* [experiment] name */
    char field_name[2][64];      /* each phase's field, file name without .csv */
    char path[1024];             /* the configuration file */
    char field_path[2][1024];
} covpy_info;

/* What a checkpoint said besides theta (cov_ckpt_state), fixed layout. */
typedef struct covpy_ckpt_info {
    uint32_t size;               /* sizeof(covpy_ckpt_info) */
    int32_t n, nx, ny, nz, theta_len, episodes_done;
    uint32_t lp_solves;
    uint64_t steps, seed;
    uint64_t shared[2];          /* the correlation device after episodes_done */
    uint64_t starts[2];          /* the simulator's start stream after episodes_done */
} covpy_ckpt_info;

int covpy_abi(void);
const char *covpy_version(void);
/* sizeof(cov_real): 4 (IEEE single, the default) or 8 (COV_REAL_DOUBLE). */
int covpy_real_size(void);
/* The compiled maxima: X, Y, Z, drones, theta entries per drone. */
void covpy_maxima(int32_t out[5]);
size_t covpy_info_size(void);
size_t covpy_ckpt_info_size(void);

/* ---- PCG32 (common/include/cov/rng.h), for checking other implementations ---- */
void covpy_rng_seed(uint64_t rng[2], uint64_t seed, uint64_t stream);
uint32_t covpy_rng_next(uint64_t rng[2]);
uint32_t covpy_rng_below(uint64_t rng[2], uint32_t bound);
double covpy_rng_uniform(uint64_t rng[2]);

/* ---- the world of an experiment file ---- */

/* Loads CONFIG with overrides over[0 .. nover-1] ("section.key=value", as
 * the programs' --set), exactly as the C programs do (cov_config_load),
 * and builds the world of each phase. oracle = 1 also builds the optimal
 * episode-length oracles (covtrain does); a phase whose field cannot be
 * covered is refused either way. */
covpy_env *covpy_env_open(const char *path, int nover, const char *const over[], int oracle,
                          char *err, size_t errlen, int *bad_input);
void covpy_env_close(covpy_env *env);
void covpy_env_info(const covpy_env *env, covpy_info *out);
/* The configuration after every override as INI text (cov_config_ini). */
int covpy_env_ini(const covpy_env *env, char *buf, size_t size);
/* Phase p's field of interest: nx ny bytes, cell[x ny + y]. */
void covpy_env_field(const covpy_env *env, int phase, uint8_t *cell);
/* Phase p's footprint half-width at each altitude 0 .. nz-1. */
void covpy_env_half(const covpy_env *env, int phase, int32_t *half);
/* The phase in force at an episode (0 before the change, 1 from it on). */
int covpy_phase_at(const covpy_env *env, int episode);
/* The simulator's start stream of the experiment's seed after `episodes`
 * episodes (cov_starts_after). */
void covpy_starts_after(const covpy_env *env, uint64_t seed, int episodes, uint64_t rng[2]);

/* Draws an episode's start in phase p's world from rng (cov_reset): the
 * number of redraws, or -1 if every start was a success state. */
int covpy_reset(const covpy_env *env, int phase, uint64_t rng[2], uint8_t *state);
/* Step t (0-based) of an episode: joint action `joint` applied to state in
 * phase p's world (cov_world_step): the next state, every drone's reward,
 * flags[0] success, flags[1] truncated. -1 (err set) on a state outside
 * the grid or with two drones in one cell, a joint action outside
 * 0 .. 6^n - 1, or t < 0. */
int covpy_step(const covpy_env *env, int phase, const uint8_t *state, int joint, int t,
               uint8_t *next, double *reward, int32_t flags[2], char *err, size_t errlen);
/* The view of a state: out[0] FOI cells seen, out[1] cells seen twice or
 * more, out[2] success. -1 on an invalid state. */
int covpy_look(const covpy_env *env, int phase, const uint8_t *state, int32_t out[3]);
/* How many cameras see each ground cell (nx ny bytes, cell[x ny + y]). */
int covpy_footprint(const covpy_env *env, int phase, const uint8_t *state, uint8_t *count);
/* The optimal episode length from state (a COV_ORACLE_* code < 0 when
 * unknown; -3 also without oracles). */
int covpy_optimal(covpy_env *env, int phase, const uint8_t *state);
/* 1 if the oracle of phase p may give a lower bound, not the exact length
 * (its mode is a search per start or the bound: cov/optimal.h); 0 if every
 * value is exact (a table). */
int covpy_optimal_is_bound(const covpy_env *env, int phase);
/* 1 if covpy_optimal's value from state is exact, 0 if it is an admissible
 * lower bound; a COV_ORACLE_* code < 0 when unknown (-3 also without
 * oracles). */
int covpy_optimal_exact(covpy_env *env, int phase, const uint8_t *state);

/* ---- the agent core (drone `id`'s learner; it holds every theta) ---- */

/* The agent of drone id with the configuration's learning keys
 * (cov_agent_params_from), every theta 0. */
covpy_agent *covpy_agent_open(const covpy_env *env, int id, char *err, size_t errlen);
void covpy_agent_close(covpy_agent *a);
/* Loads theta.ckpt into the agent (every copy and the learning state) after
 * checking it fits the configuration (cov_ckpt_load_agent): learn = 1
 * checks the training parameters too, 0 only the world (a greedy run). */
int covpy_agent_load(covpy_agent *a, const char *path, int learn, covpy_ckpt_info *info,
                     char *err, size_t errlen, int *bad_input);
/* Writes the agent's copies as a checkpoint (cov_save_agent_ckpt). */
int covpy_agent_save(const covpy_agent *a, const char *path, int episodes_done,
                     const uint64_t starts[2], uint64_t seed, char *err, size_t errlen);
int covpy_agent_theta_len(const covpy_agent *a);
/* Drone j's theta as this agent holds it, converted to double. */
void covpy_agent_theta(const covpy_agent *a, int j, double *out);
/* Q_j(state, A) for every joint action A (6^n doubles), from cov_real. */
int covpy_agent_q(const covpy_agent *a, int j, const uint8_t *state, double *q);
/* Eq. 5 at the agent's step count (the epsilon of its method). */
double covpy_agent_epsilon(const covpy_agent *a);
/* The learning state: out[0] steps, out[1] episodes, out[2..3] the
 * correlation device, out[4] LP solves, out[5] LP failures. */
void covpy_agent_learning(const covpy_agent *a, uint64_t out[6]);
/* The joint action for state (cov_agent_decide) with exploration rate eps
 * and draws from rng (NULL: the agent's correlation device, as in
 * training): out[0] joint, out[1] explored, out[2] used the LP, out[3]
 * the LP's status, out[4] ties drawn among. -1 on an invalid state. */
int covpy_agent_decide(covpy_agent *a, const uint8_t *state, double eps, uint64_t rng[2],
                       int32_t out[5]);
/* Algorithm 1's learning step from the team's rewards (cov_team_learn):
 * every drone's TD error into delta (may be NULL), every copy updated,
 * k += 1. -1 (err set) on a bad state or a non-finite TD error. */
int covpy_agent_learn(covpy_agent *a, const uint8_t *state, int joint, const double *reward,
                      const uint8_t *next, int terminal, double *delta, char *err,
                      size_t errlen);
void covpy_agent_end_episode(covpy_agent *a);
/* method = improved, view: the agent's camera is the world's of `phase`
 * and it sees state (the field's cells in its footprints), as covtrain's
 * agents do at every state before deciding and before learning from the
 * step that led to it. -1 on an invalid state or phase. */
int covpy_agent_see(covpy_agent *a, int phase, const uint8_t *state);
/* method = improved with unseen (or random fields): the step (state, joint)
 * about to be learned, held with the map of its decision (cov_agent_hold):
 * call it before seeing the state the step led to, as covtrain's agents do.
 * A no-op for the other methods. -1 on an invalid state or joint action. */
int covpy_agent_hold(covpy_agent *a, const uint8_t *state, int joint);

/* ==== Additions for the Python environment (tools/covswarm) ====
 * Appended functions, each a thin use of the simulator core (cov/sim.h);
 * nothing above this block changes meaning. covpy_ext() says which of them
 * the library has (COVPY_EXT: 1 covpy_action_mask, covpy_drone_footprint). */
#define COVPY_EXT 1
int covpy_ext(void);

/* Every drone's action mask in state, from the simulator's own step
 * (cov_step: drones move one at a time, drone 0 first; a move off the grid
 * or the altitudes 1 .. nz-1 is clipped, i.e. the drone stays; a drone whose
 * target cell is occupied at its turn stays). mask[6 i + a] (n * 6 bytes) is
 * 1 when drone i's move a changes its cell for at least one choice of moves
 * of the drones before it (0 .. i-1; those after it move later and cannot
 * change its outcome), 0 when the move leaves it where it is whatever they
 * do: clipped, or into a cell held by a drone that is still there at its
 * turn (a drone after it, or one before it that cannot leave). For drone 0,
 * which moves first, 1 is exactly "this move changes its cell"; a drone
 * after it may still be blocked by what the drones before it do in the same
 * step. Returns the number of drones with no move left (every entry 0), or
 * -1 on an invalid state. */
int covpy_action_mask(const covpy_env *env, int phase, const uint8_t *state, uint8_t *mask);

/* The ground cells drone `drone` sees in state (nx ny bytes, 0/1,
 * cell[x ny + y]): its footprint at its altitude, clipped to the grid. -1 on
 * an invalid state or drone. */
int covpy_drone_footprint(const covpy_env *env, int phase, const uint8_t *state, int drone,
                          uint8_t *cell);

#pragma GCC visibility pop

#ifdef __cplusplus
}
#endif

#endif

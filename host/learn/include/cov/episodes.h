/* The world side of a run, as the in-process trainer and the simulator node
 * both play it: the phases' worlds and oracles, the start stream, the
 * episode under way (host/learn/episodes.c). */
#ifndef COV_EPISODES_H
#define COV_EPISODES_H

#include "cov/config.h"
#include "cov/optimal.h"
#include "cov/sim.h"
#include "cov/agent.h"

/* Simulated clock of every message except heartbeats: 10 Hz control period. */
#define COV_UTIME_PER_STEP 100000LL

/* The worlds of a run's phases (0: from episode 0; 1: from the change) and,
 * if asked, their optimal-length oracles. A phase whose field cannot be
 * covered is refused here, once for every program. Without a change both
 * slots hold phase 0's world. */
typedef struct cov_phases {
    int count;              /* 1, or 2 with a change */
    cov_world *world[2];
    cov_optimal opt[2];     /* status COV_ORACLE_TOO_LARGE and no memory without oracles */
    /* field = random: a phase's world and oracle hold the field of the
     * episode under way (cov_phases_draw), every cell before the first */
    int with_oracle;
    /* field = random: the tables of recent fields (a field drawn again, as
     * small ones often are, is not solved again; host/learn/episodes.c) */
    struct cov_field_cache *cache[2];
} cov_phases;

int cov_phases_init(cov_phases *P, const cov_config *c, int with_oracle, cov_error *e);
/* The same, the oracles' tables kept in cache_dir (cov_optimal_init_cached;
 * NULL: none); *cached (may be NULL): how many were read from it. */
int cov_phases_init_cache(cov_phases *P, const cov_config *c, int with_oracle,
                          const char *cache_dir, int *cached, cov_error *e);
void cov_phases_fini(cov_phases *P);

/* field = random: draws phase ph's next field from r (cov_fieldgen_draw
 * with the configuration's [fields]) into f and P->world[ph], and, with
 * oracles, rebuilds P->opt[ph] for it (cov_optimal_init_field). 0, or -1
 * with e set. */
int cov_phases_draw(cov_phases *P, const cov_config *c, int ph, cov_rng *r, cov_fieldgen_out *f,
                    cov_error *e);

/* What one training episode did, as the simulator sees it. */
typedef struct cov_episode_info {
    int episode, phase, steps, optimal, success;
    double reward;
    uint64_t total_steps;   /* after the episode */
    uint32_t lp_solves;
    uint32_t lp_failures;   /* of which the LP did not end COV_LP_OPTIMAL */
    cov_state start, final;
    int optimal_exact;      /* 1: optimal is exact; 0: an admissible lower bound; -1 unknown */
    uint32_t field_crc;     /* field = random: CRC-32 of the episode's field cells (nx ny
                             * bytes 0/1, x-major), its name "random-%08x"; else 0 */
} cov_episode_info;

/* The world side of a run, as the in-process trainer and the simulator node
 * both play it: the phases, the start stream, and the episode under way. */
typedef struct cov_episodes {
    const cov_config *c;
    cov_phases P;
    cov_rng starts;            /* the simulator's start stream */
    uint64_t total;            /* env steps of the run so far */
    /* the episode under way */
    int ep, ph, t;             /* episode, its phase, steps taken */
    const cov_world *w;
    cov_state s, start;        /* the state now, the start */
    int optimal;               /* the oracle's length of the start (or COV_ORACLE_*) */
    int optimal_exact;         /* 1: exact; 0: a lower bound (cov_optimal_get) */
    cov_joint prev_joint;      /* the joint action that led to s; -1 at t = 0 */
    int success, truncated;    /* s ends the episode */
    double r[COV_MAX_DRONES];  /* the rewards of the step into s (0 at t = 0) */
    double reward;             /* rewards summed over the drones and the steps */
    uint32_t lp;               /* steps whose decision ran the LP */
    uint32_t lp_fail;          /* of which the LP did not end COV_LP_OPTIMAL */
    int team;                  /* cov_team_step_run: agents run (0: all n) */
    /* the team's decision at s, taken when s arrived (cov_team_step_run),
     * and drone 0's learning state just before and after it */
    int decided;
    double eps;
    cov_decision d;
    cov_agent_learning before, after;
    /* field = random: the episode's field, drawn from the start stream just
     * before its start (cov_episodes_begin) */
    cov_fieldgen_out field;
} cov_episodes;

/* Phases with oracles, the start stream seeded from the configuration, at
 * episode 0. A resumed run then sets starts, ep and total. */
int cov_episodes_init(cov_episodes *E, const cov_config *c, cov_error *e);
/* The same, the oracles' tables kept in cache_dir (NULL: none). */
int cov_episodes_init_cache(cov_episodes *E, const cov_config *c, const char *cache_dir,
                            int *cached, cov_error *e);
/* Draws the start of episode E->ep. -1 with e set if every start is already
 * a success state. */
int cov_episodes_begin(cov_episodes *E, cov_error *e);
/* Applies the team's joint action (cov_world_step): s, r, success,
 * truncation, the sums. used_lp: the decision ran the LP. */
void cov_episodes_step(cov_episodes *E, cov_joint joint, int used_lp, int lp_status);
static inline int cov_episodes_over(const cov_episodes *E)
{
    return E->success || E->truncated;
}
/* The summary of the episode just ended; the next begins at ep + 1. */
void cov_episodes_end(cov_episodes *E, cov_episode_info *info);
void cov_episodes_fini(cov_episodes *E);

/* The simulator's start stream after `episodes` episodes (each draws one
 * start with cov_reset in the world of its phase, a phase with field =
 * random its field first). 0, or -1 out of memory. */
int cov_starts_after(const cov_config *c, const cov_phases *P, int episodes, cov_rng *r);
/* field = random: the field of episode ep (the start stream replayed from
 * the seed) into E->field, its phase's world and oracle: for a simulator
 * that recovers in the middle of an episode. */
int cov_episodes_field_of(cov_episodes *E, int ep, cov_error *e);
/* field = random: the stream of episodes 0 .. episodes-1 replayed from the
 * seed (as cov_starts_after), fn called with each random field drawn (in
 * episode order; non-zero stops, and is returned). -1 out of memory. */
typedef int (*cov_field_fn)(void *ctx, int ep, const cov_fieldgen_out *f);
int cov_fields_each(const cov_config *c, const cov_phases *P, int episodes, cov_field_fn fn,
                    void *ctx);
/* The CRC-32 of a field's nx ny cells (0/1 bytes, x-major); of world w's. */
uint32_t cov_field_crc(const uint8_t *cell, int nx, int ny);
uint32_t cov_world_field_crc(const cov_world *w);

#endif

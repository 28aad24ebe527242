/* The swarm target's test vectors (port/vectors/swarm8.h, written by
 * covswarmvec, port/host/covswarmvec.c; replayed by port/fw/fw_swarm.c):
 * a window of training of one big team with method = improved and the
 * global reward (identical tables: one theta for the team), as the states
 * arrive at one drone (cov/team.h, cov_team_on_state). The window starts at
 * an episode's first state, from the learning state and theta there; each
 * arrival holds what the drone receives (the state, the camera's images,
 * every drone's reward of the step into it, success, the episode's end)
 * and what its step must produce (the decision, epsilon, the correlation
 * device, every TD error, theta's digest after). The transition into an
 * arrival is the previous arrival's state and decision. */
#ifndef COV_SWARMVEC_H
#define COV_SWARMVEC_H

#include <stdint.h>

#include "cov/agent.h"

#define COV_SWARM_VEC_FORMAT 1
#define COV_SWARM_VEC_DRONES 8   /* the team of the vectors */
#define COV_SWARM_VEC_SEEN 16    /* the images' words: at most 32 x 32 ground cells */

typedef struct cov_swarm_arrival {
    uint8_t s[COV_SWARM_VEC_DRONES][3];   /* s_t: x, y, z per drone */
    uint64_t seen[COV_SWARM_VEC_SEEN];    /* the field's cells in the footprints at s_t */
    uint64_t reward[COV_SWARM_VEC_DRONES]; /* r_{t-1} of each drone (binary64 bits) */
    uint8_t first, terminal, over;        /* cov_team_in's */
    /* what the drone's step produced on the host */
    uint8_t status;                       /* cov_team_status */
    uint8_t explored, used_lp;
    int32_t ties;
    int64_t joint;                        /* DECIDED: the joint action at s_t */
    uint64_t eps;                         /* DECIDED: epsilon (binary64 bits) */
    uint64_t rng_after;                   /* the correlation device's state after */
    uint64_t delta[COV_SWARM_VEC_DRONES]; /* the TD errors learned (binary64 bits) */
    uint64_t digest;                      /* cov_agent_digest(theta_0) after */
} cov_swarm_arrival;

typedef struct cov_swarm_run {
    const char *name, *source;
    int format;
    cov_agent_params p;                   /* drone 0's parameters, as the trainer sets them */
    int half[8];                          /* the camera: footprint half-width per level */
    int theta_len;
    cov_agent_learning learning0;         /* at the window's first state */
    const uint32_t *theta0;               /* theta there (IEEE single bits; one copy) */
    uint64_t digest0;
    int narrivals;
    const cov_swarm_arrival *arrivals;
    uint32_t graph_pool_peak;             /* the largest graph pool one decision used on the
                                           * host, over the training before and the window */
} cov_swarm_run;

#endif

/* Algorithm 1's step, composed once, for one drone's agent (it holds every
 * drone's copy of theta). Portable: the in-process trainer, the drone
 * protocol core (covagent and the flight computer's firmware), the target
 * tests and the Python binding all run a step through these functions, in
 * this order:
 *
 *   1. cov_team_see      what the cameras see at s_t (the camera in force,
 *                        its images): the improved method's map
 *   2. cov_team_learn    the transition into s_t: every drone's TD error,
 *                        each on this agent's copy of that drone's theta,
 *                        all before any update and all checked finite;
 *                        then every copy learns every error (Eq. 4-6)
 *   3. cov_team_end_episode, when s_t ended the episode; else
 *   4. cov_team_decide   the joint action at s_t: epsilon (Eq. 5) and the
 *                        correlated equilibrium, drawn from the shared
 *                        stream (every drone draws alike)
 *
 * cov_team_on_state runs 1-4 for one state as it arrives. The world's step
 * between 4 and the next state is the caller's (the simulator core, or the
 * simulator node's messages). */
#ifndef COV_TEAM_H
#define COV_TEAM_H

#include <stdint.h>

#include "cov/agent.h"

/* 1. The camera (half[z]: its footprint half-width at each level; NULL:
 * unchanged) and its images at s (seen: the field's cells inside the
 * footprints, a bit per ground cell x ny + y; not read without view;
 * seen_all: every ground cell inside a footprint, read only with
 * camera_inferred, which then infers the camera from it and takes half
 * only for altitudes not yet estimated; NULL: the announced camera); with
 * [improved] recent, s put on the team's path (each state shown once).
 * 1 if the camera, the map or the path changed. */
int cov_team_see(cov_agent *a, const int half[], const cov_state *s, const uint64_t seen[],
                 const uint64_t seen_all[]);

/* 2. Learns the transition (s, joint, r[], s2; terminal: s2 is a success):
 * every drone's TD error into delta[] (may be NULL), each checked finite
 * before any copy is updated. 0, or -1 when drone *bad's error is not
 * finite: then nothing was updated (theta never fills with NaN). */
int cov_team_learn(cov_agent *a, const cov_state *s, cov_joint joint, const double r[],
                   const cov_state *s2, int terminal, double delta[], int *bad);

/* 3. The end of an episode (the improved method's epsilon counts them, its
 * trace is cut). */
void cov_team_end_episode(cov_agent *a);

/* 4. The joint action at s in training: epsilon of the agent's learning
 * state, the shared stream. Returns the epsilon used. */
double cov_team_decide(cov_agent *a, const cov_state *s, cov_decision *d);

/* One state as it arrives, with the transition into it. */
typedef struct cov_team_in {
    const cov_state *s;       /* s_t */
    const int *half;          /* the camera in force (NULL: unchanged) */
    const uint64_t *seen;     /* its images at s_t */
    const uint64_t *seen_all; /* every ground cell inside a footprint at s_t (NULL:
                               * none; read with camera_inferred) */
    int first;                /* 1: the episode's first state (nothing to learn) */
    int learned;              /* 1: the transition into s_t is learned already (a
                               * drone that rejoined with a peer's learning state) */
    const cov_state *s_prev;  /* the transition: s_{t-1}, A_{t-1}, every drone's r_{t-1} */
    cov_joint joint_prev;
    const double *r;
    int terminal;             /* s_t is a success */
    int over;                 /* s_t ends the episode (a success, or the step cap) */
    /* optional: a free-running counter (the firmware's instruction count),
     * read around the decision alone into cov_team_out.cost */
    uint64_t (*counter)(void *ctx);
    void *counter_ctx;
} cov_team_in;

enum cov_team_status {
    COV_TEAM_DECIDED = 0,     /* out->d holds the joint action at s_t */
    COV_TEAM_ENDED,           /* the episode ended (no decision) */
    COV_TEAM_TD_NOT_FINITE    /* drone out->bad's TD error is not finite: nothing learned */
};

typedef struct cov_team_out {
    enum cov_team_status status;
    int bad;
    double delta[COV_MAX_DRONES];  /* the TD errors learned (not first, not learned) */
    double eps;                    /* DECIDED: the epsilon of the decision */
    cov_decision d;
    uint64_t cost;                 /* DECIDED: counter ticks of the decision (0: no counter) */
    cov_agent_learning before;     /* the learning state after the transition was
                                    * learned, before the decision or the episode's
                                    * end: what a drone that rejoins here continues from */
} cov_team_out;

/* Steps 1-4 for one state: see; learn (unless first or learned); then end
 * the episode (over) or decide. */
void cov_team_on_state(cov_agent *a, const cov_team_in *in, cov_team_out *out);

#endif

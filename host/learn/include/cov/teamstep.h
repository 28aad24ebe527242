/* Algorithm 1's step for a team of in-process drones, the portable step
 * (cov/team.h) on every drone with the world between, and the replicas'
 * checks (host/learn/team.c). */
#ifndef COV_TEAMSTEP_H
#define COV_TEAMSTEP_H

#include "cov/agent.h"
#include "cov/episodes.h"

/* One env step of Algorithm 1 for a team of in-process drones, composed as
 * the drones compose it (cov/team.h, cov_team_on_state): the team's
 * decision at s (taken when s arrived; every drone on its own copies, they
 * must agree: else -1 with e set), the world steps, then at s' every drone
 * learns the transition (every TD error, checked finite, before any update)
 * and ends the episode or decides at s'. With E->team = 1 only drone 0
 * runs (it holds every theta: the same messages and checkpoints, without
 * the replicas' check). */
typedef struct cov_team_step {
    double eps;                     /* epsilon the decision used */
    cov_decision d;                 /* drone 0's decision (all agree) */
    cov_agent_learning before, after; /* drone 0's learning state around the decision */
    double delta[COV_MAX_DRONES];   /* each drone's TD error */
} cov_team_step;

/* improved, view: agent a's camera is world w's, and it sees state s (the
 * camera images of cov_seen_foi). */
void cov_agent_see(cov_agent *a, const cov_world *w, const cov_state *s);
/* The same with the camera in force left as it is (a greedy episode: the
 * camera set once, or inferred from the images as in training); 1 if the
 * camera or the map changed. */
int cov_agent_look(cov_agent *a, const cov_world *w, const cov_state *s);

int cov_team_step_run(cov_episodes *E, cov_agent *team, cov_team_step *out, cov_error *e);

/* The error of a TD error that is not finite (cov_team_learn refused it):
 * e names the drone, episode and step. */
void cov_td_fault(cov_error *e, int drone, int episode, int step);

/* Every drone's digest of every copy must agree: dg[i][j] is drone i's
 * digest of theta_j. 0, or -1 with e naming the first copy that differs. */
int cov_check_digests(int n, uint64_t dg[][COV_MAX_DRONES], int episode, cov_error *e);

#endif

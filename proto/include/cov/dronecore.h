/* The drone's side of the protocol (cov/node.h), portable: what a drone
 * does with each COV_STATE and COV_HEARTBEAT it receives, and what it sends
 * (COV_ACTION, COV_DIGEST, COV_THETA, COV_RECOVER). No malloc, no stdio, no
 * OS headers, no clock: the same code is covagent's (host/node/dronenode.c,
 * around it: LCM, checkpoints, drone 0's evaluations, rejoining) and the
 * flight computer's (port/pil/, over a serial line). Messages are bytes in
 * LCM's format (cov/msgs.h); the caller delivers them and sends what the
 * core hands to io.send. Everything that is not the protocol goes through
 * the hooks of cov_dronecore_io. */
#ifndef COV_DRONECORE_H
#define COV_DRONECORE_H

#include <stdint.h>

#include "cov/agent.h"
#include "cov/msgs.h"

#define COV_UTIME_STEP_US 100000 /* a message's utime: env steps x 100 ms */
/* the longest state, action or digest */
#define COV_DRONECORE_MSG_MAX (COV_MSG_STATE_MAX > 512 ? COV_MSG_STATE_MAX : 512)
#define COV_THETA_PART 2048 /* doubles per COV_THETA part (16 KB): host and firmware */

enum cov_dronecore_phase { COV_DC_JOIN, COV_DC_RUN, COV_DC_END, COV_DC_OVER };

/* Why the core stopped the drone (phase COV_DC_OVER). */
enum cov_dronecore_error {
    COV_DC_OK = 0,
    COV_DC_DIVERGED,     /* the simulator applied another joint action than this drone computed */
    COV_DC_TD_NOT_FINITE,/* a TD error is not finite: learning diverged */
    COV_DC_HOOK,         /* a hook failed (the caller knows why) */
    COV_DC_CANNOT_JOIN,  /* the drone fell behind and has no way to rejoin (no join hook) */
    COV_DC_TRACE_JOIN,   /* a rejoin mid-episode with an eligibility trace (improved,
                            lambda > 0): the trace is not in the snapshot, so this
                            drone's updates would differ from its peers' */
    COV_DC_TEAM          /* the team changed and the agent is not the new team's (the
                            caller's episode_starts did not make it anew) */
};

typedef struct cov_dronecore_io {
    void *ctx;
    /* one sealed message on channel (a COV_CH_* of cov/frame.h) */
    void (*send)(void *ctx, int channel, const uint8_t *data, int len);
    /* optional hooks; a non-zero return is fatal (COV_DC_HOOK) */
    int (*episode_starts)(void *ctx, int episodes_done); /* before the decision at t = 0 */
    int (*episode_ended)(void *ctx, int episode);        /* after its digest was sent */
    /* the run is over: the final checkpoint and the theta snapshot
     * (cov_dronecore_send_theta of this drone's copy, purpose 0) */
    int (*run_ends)(void *ctx);
    int (*join)(void *ctx);  /* behind the run: start rejoining (NULL: cannot) */
    /* optional: a free-running counter (the firmware's instruction count),
     * read around every cov_agent_decide into last_cost */
    uint64_t (*counter)(void *ctx);
} cov_dronecore_io;

typedef struct cov_dronecore {
    cov_agent *ag;           /* the caller's: theta and every replica */
    int n, id, episodes;     /* team (the agent's), this drone, episodes of the run */
    /* a team that changes (cov_dronecore_team_change): team[0] drones before
     * episode change_ep, team[1] from it (change_ep -1: one team) */
    int change_ep, team[2];
    int waiting;             /* not in the team yet: waits for the change, then joins */
    int left;                /* not in the new team: left the run at the change */
    int nx, ny, nz;
    int64_t run;
    cov_dronecore_io io;
    int64_t *ignored, *resent; /* counters (the caller's, for its heartbeats) */
    enum cov_dronecore_phase phase;
    int ep, t;               /* the next state expected */
    cov_state s_prev;        /* s_{t-1} */
    cov_joint a_prev;              /* A_{t-1} */
    int ans_ep, ans_t;       /* the state last answered (-1: none) */
    int out_ch;              /* ... and the answer, sent again on a repeat */
    uint8_t out[COV_DRONECORE_MSG_MAX];
    int outlen;
    int64_t seq_action, seq_digest, seq_theta;
    /* the learning state before the decision at (snap_ep, snap_t): what a
     * peer that rejoins continues from */
    cov_agent_learning snap;
    int snap_ep, snap_t;
    int learned_ep, learned_t; /* rejoined: the state whose transition the snapshot holds */
    /* the last state received, for a restarted simulator */
    uint8_t last_state[COV_DRONECORE_MSG_MAX];
    int last_len, last_ep, last_t;
    /* peers, by their heartbeats (times of the caller's clock, us) */
    int64_t peer_seen[COV_MAX_DRONES];
    int peer_joining[COV_MAX_DRONES];
    int64_t served_at[COV_MAX_DRONES];
    int64_t recover_sent;
    /* joining (COV_DC_JOIN): the snapshot being received */
    int64_t key_sender, key_steps;
    int key_ep, key_t;
    /* what stopped it */
    enum cov_dronecore_error error;
    int err_episode, err_step, err_a, err_b; /* the joint actions, or the drone */
    /* (err_episode, err_step are also where the run was when this drone
     * found itself behind it, before io.join; the caller may set them to -1
     * before a state to tell that case apart) */
    /* the last decision (for the caller's figures) */
    int decided;             /* 1 if the last cov_dronecore_state decided */
    cov_decision last;
    uint64_t last_cost;      /* counter ticks of that decision (io.counter) */
} cov_dronecore;

/* ag: an initialised agent (cov_agent_init, a checkpoint restored: the run
 * continues at episode first_ep). counters: where ignored and resent
 * messages are counted. */
void cov_dronecore_init(cov_dronecore *D, cov_agent *ag, int episodes, int first_ep,
                        int64_t run, const cov_dronecore_io *io, int64_t *ignored,
                        int64_t *resent);

/* A team that changes at episode change_ep: n_before drones before it,
 * n_after from it. The states of each episode carry its team. A drone that
 * is not in the team of the episode it expects waits (COV_DC_RUN, waiting:
 * it answers nothing) and joins at the change as a drone that rejoins
 * (io.join, its agent the new team's); at the change a drone that is not in
 * the new team leaves (COV_DC_END, left: it serves no peer); one that stays
 * gets its agent for the new team from io.episode_starts (the caller makes
 * it anew, cov_agent_resize, and calls cov_dronecore_set_agent), else it
 * stops with COV_DC_TEAM. */
void cov_dronecore_team_change(cov_dronecore *D, int change_ep, int n_before, int n_after);
/* The agent from now on (its team: D->n). */
void cov_dronecore_set_agent(cov_dronecore *D, cov_agent *ag);
/* The team of episode ep. */
static inline int cov_dronecore_team_at(const cov_dronecore *D, int ep)
{
    return D->change_ep >= 0 && ep >= D->change_ep ? D->team[1] : D->team[0];
}

/* One received COV_STATE, raw. Returns 1 if it was a valid state of this run
 * from the simulator (the simulator is alive), else 0 (ignored, counted when
 * malformed or foreign). */
int cov_dronecore_state(cov_dronecore *D, const uint8_t *data, int len);

/* What a received heartbeat asks of this drone. */
enum { COV_DC_HB_NONE = 0, COV_DC_HB_SERVE = 1 };
/* One received COV_HEARTBEAT at time now_us: tracks the peers, answers a
 * recovering simulator (COV_RECOVER with the last state). Returns
 * COV_DC_HB_SERVE with *peer set when this drone is the one to send a
 * rejoining peer the learning state (cov_dronecore_send_theta for every
 * copy), else COV_DC_HB_NONE. */
int cov_dronecore_heartbeat(cov_dronecore *D, const uint8_t *data, int len, int64_t now_us,
                            int *peer);

/* Sends copy j of theta on COV_THETA in parts of at most part_max values,
 * each encoded in buf (cap bytes, cov_msg_theta_size(part_max)): purpose 0
 * the end-of-run snapshot (to = -1), purpose 1 the learning state for
 * drone `to`. -1 if buf is too small. */
int cov_dronecore_send_theta(cov_dronecore *D, int j, int purpose, int to, int part_max,
                             uint8_t *buf, int cap);

/* Rejoining a run: the copies of theta a peer sends (cov_dronecore_theta)
 * are staged in the caller's stage (n x theta_len reals) and got (n x
 * parts bytes, parts = ceil(theta_len / part_max)). cov_dronecore_join
 * enters COV_DC_JOIN with nothing received; a caller's io.join calls it. */
void cov_dronecore_join(cov_dronecore *D, uint8_t *got, int parts);
/* One received COV_THETA while joining: 1 when every copy has arrived whole
 * (each with its sender's digest) and the agent holds the learning state:
 * the drone is back in COV_DC_RUN at the next state; else 0 (ignored and
 * counted when malformed or not for this drone). */
int cov_dronecore_theta(cov_dronecore *D, const uint8_t *data, int len, cov_real *stage,
                        uint8_t *got, int part_max);

/* The learning state before the decision at (ep, t) (taken by the core at
 * every decision and episode end). */
void cov_dronecore_snapshot(cov_dronecore *D);

/* The utime of the drone's messages: its env steps x 100 ms. */
int64_t cov_dronecore_utime(const cov_dronecore *D);

#endif

/* The LCM node layer around the cores: one process per drone (covagent) and
 * the simulator (covsim run), talking only over LCM. Channels:
 *   COV_STATE      simulator -> drones   the state and every drone's reward (cov.state_t)
 *   COV_ACTION     drones -> simulator   each drone's decision (cov.action_t)
 *   COV_DIGEST     drones -> simulator   theta digests per episode (cov.digest_t)
 *   COV_EPISODE    simulator             episode summaries (cov.episode_t)
 *   COV_EVAL       drone 0               greedy evaluations (cov.eval_t)
 *   COV_HEARTBEAT  everyone              liveness (cov.heartbeat_t)
 *   COV_THETA      drones                theta snapshots in parts (cov.theta_t)
 * A step is two hops: the state (with every drone's reward), then every
 * drone's action. Each drone holds every theta and learns every drone's TD
 * error itself from the rewards (cov_team_learn), so no TD error crosses
 * the network. Handling is keyed by (episode, step); duplicates are
 * ignored; the simulator resends a state until every drone answered it, and
 * a drone answers a repeated state again, so the run survives loss with the
 * same result.
 *
 * Each node is an object: init (the LCM handle and the clock passed in),
 * handle (one received message, as raw bytes), poll (timeouts,
 * retransmission, heartbeats at the time given), fini. The programs and the
 * in-process protocol tests (LCM's memq:// provider, a simulated clock) are
 * loops around them. */
#ifndef COV_NODE_H
#define COV_NODE_H

#include <signal.h>
#include <stddef.h>
#include <stdint.h>

#include <lcm/lcm.h>

#include "cov/auth.h"
#include "cov/cli.h"
#include "cov/config.h"
#include "cov/dronecore.h"
#include "cov/learn.h"

/* LCM's own default group, kept on this host (ttl=0), with a 4 MB socket
 * receive buffer so that bursts are not dropped by the kernel (it is capped
 * by net.core.rmem_max). */
#define COV_DEFAULT_LCM_URL "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304"

typedef struct cov_node_opts {
    const char *lcm_url;     /* NULL: $LCM_DEFAULT_URL, else COV_DEFAULT_LCM_URL */
    double drop_rate;        /* test only: drop this fraction of received messages */
    uint64_t drop_seed;
    int resend_ms;           /* retransmission period (default 2) */
    double warn_s;           /* a silent peer is reported after this (default 2) */
    double fail_s;           /* ... and is fatal after this (default 30) */
    double start_s;          /* the simulator waits this long for every drone (default 20) */
    int64_t run_id;          /* messages of other runs are ignored (covrun draws one) */
    int quiet;
    int rejoin;              /* a restarted node: a drone asks a peer for the learning
                                state, the simulator asks the drones for the last state */
    const char *resume;      /* a run that continues from this checkpoint (covrun --resume) */
    int one_bus;             /* every channel on lcm_url (no hot-path buses) */
    /* --key FILE: every message is signed and checked under this key
     * (cov/auth.h); without one, none is (in-process tests, a node run by
     * hand without --key) */
    const char *key_path;
    int has_key;
    uint8_t key[COV_AUTH_KEY_SIZE];
    /* the hot path's buses (cov_lcm_open_buses): COV_STATE and COV_ACTION
     * are published and subscribed there; NULL: on the main handle */
    lcm_t *state_bus, *action_bus;
    /* simulator only: every episode summary is appended to this LCM log
     * before it is published (covrun: DIR/episodes.lcm), made durable at
     * every checkpoint_every-th boundary (drone 0's checkpoints), so that no
     * checkpoint passes an episode the run's files lack: covrun --resume
     * publishes again what the recorder's log lacks */
    const char *journal;
    /* agent only */
    int id;
    const char *ckpt;        /* drone writes its checkpoint here (NULL: none) */
    int checkpoint_every;    /* (the simulator: when its journal is made durable) */
} cov_node_opts;

void cov_node_default_opts(cov_node_opts *o);

/* The node options of covsim run and covagent, a table for the command-line
 * reader (cov/cli.h): --lcm-url, --run-id, --resend-ms, --warn-timeout,
 * --fail-timeout, --start-timeout, --drop, --drop-seed, --quiet, --key
 * (host/node/nodeopts.c; --key reads and checks the key file at once). */
enum {
    COV_NODE_OPT_LCM_URL = COV_CLI_ID_SHARED, COV_NODE_OPT_RUN_ID, COV_NODE_OPT_RESEND_MS,
    COV_NODE_OPT_WARN_TIMEOUT, COV_NODE_OPT_FAIL_TIMEOUT, COV_NODE_OPT_START_TIMEOUT,
    COV_NODE_OPT_DROP, COV_NODE_OPT_DROP_SEED, COV_NODE_OPT_QUIET, COV_NODE_OPT_REJOIN,
    COV_NODE_OPT_RESUME, COV_NODE_OPT_ONE_BUS, COV_NODE_OPT_KEY
};
extern const cov_cli_opt cov_node_cli_opts[];

/* Applies node option id (a COV_NODE_OPT_*) with its value (NULL for
 * --quiet). Returns 1 if taken, 0 if id is not a node option, -1 with e set
 * ("--drop: '2' is not a fraction in [0, 1)") on a bad value. */
int cov_node_take_opt(cov_node_opts *o, int id, const char *value, cov_error *e);

/* Opens LCM at o->lcm_url, else $LCM_DEFAULT_URL, else COV_DEFAULT_LCM_URL;
 * NULL with e set. */
lcm_t *cov_lcm_open(const cov_node_opts *o, cov_error *e);
/* The URL of the run's main bus (o->lcm_url, else $LCM_DEFAULT_URL, else
 * COV_DEFAULT_LCM_URL). */
const char *cov_lcm_url(const cov_node_opts *o);

/* The hot path's buses. A step is one COV_STATE and one COV_ACTION per
 * drone; on one multicast bus every process would receive every one of
 * them (its own too) and drop most in user space, each reception a thread
 * wake-up. So COV_STATE has a bus of its own (the main URL's port + 1:
 * the simulator only sends there, the drones only listen) and COV_ACTION
 * another (port + 2: the drones send, the simulator listens); everything
 * else stays on the main bus. A udpm URL "udpm://ADDR[:PORT][?OPTS]" gives
 * the same ADDR and OPTS with the port + offset (LCM's default port 7667
 * when none). Returns 1 with out set, 0 if url is not udpm (memq://,
 * file://: one bus), -1 with e set if the port would pass 65535 or the URL
 * does not fit. */
#define COV_BUS_STATE 1
#define COV_BUS_ACTION 2
int cov_lcm_bus_url(const char *url, int offset, char *out, size_t size, cov_error *e);
/* Opens the main bus and, unless o->one_bus or the URL is not udpm, the two
 * hot-path buses (state and action: NULL when there are none). 0, or -1
 * with e set (and nothing left open). */
int cov_lcm_open_buses(const cov_node_opts *o, lcm_t **main_bus, lcm_t **state_bus,
                       lcm_t **action_bus, cov_error *e);

/* What every node shares: the LCM handle (the caller's), identity, the
 * clock of the last poll, counters. */
#define COV_NODE_SUBS 8
struct cov_node;
/* A subscription's handler and its user, behind the check of the trailer. */
typedef struct cov_node_sub {
    struct cov_node *node;
    lcm_msg_handler_t handler;
    void *user;
} cov_node_sub;
typedef struct cov_node {
    lcm_t *lcm;              /* the main bus */
    lcm_t *state_bus, *action_bus; /* the hot path's (the main bus if none) */
    int listens[3];          /* subscribed on: main, state, action bus */
    char name[32];           /* "covsim" or "covagent 1" for messages */
    int sender;              /* -1 simulator, else drone id */
    int64_t run;             /* this run's id */
    int64_t now_us;          /* the clock, as the last init or poll gave it */
    int64_t t0_us;           /* the clock at init: heartbeats carry the node's age */
    cov_rng drop_rng;
    double drop_rate;
    int64_t ignored, dropped, resent;
    int64_t hb_seq;
    int64_t last_hb_us;
    int hb_sent;
    int send_failing;        /* the last publish failed */
    int quiet;
    lcm_subscription_t *subs[COV_NODE_SUBS];
    int sub_bus[COV_NODE_SUBS];
    cov_node_sub sub_ctx[COV_NODE_SUBS];
    int nsubs;
    /* authentication (cov/auth.h), with a key: what is published is signed,
     * what arrives reaches the handlers only with a valid tag and a newer
     * stamp, without its trailer; the others are counted in rejected */
    int authed;
    cov_auth auth;
    int64_t rejected;
    int rejected_said;       /* the first rejection is named on stderr */
    /* optional: a received message that failed the check (the simulator
     * watches for another run's simulator on the network) */
    void (*unauthed)(void *user, const char *channel, const void *data, int len);
    void *unauthed_user;
} cov_node;

void cov_node_init(cov_node *n, lcm_t *lcm, const cov_node_opts *o, const char *name,
                   int sender, int64_t now_us);
/* Unsubscribes (the LCM handle stays the caller's). */
void cov_node_fini(cov_node *n);
/* The monotonic clock the programs pass to the nodes, in microseconds. */
int64_t cov_now_us(void);
/* Wall time in microseconds: the stamps of signed messages (a restarted
 * sender continues above the stamps it signed before). */
uint64_t cov_wall_us(void);
/* 1 if the test-only loss drops this received message. */
int cov_node_drop(cov_node *n);
/* Publishes if a heartbeat is due (every 100 ms of the node's clock). */
void cov_node_heartbeat(cov_node *n, int episode, int step, const char *status, int force);
/* Publishes an encoded message (signed, with a key). */
int cov_node_publish(cov_node *n, const char *channel, const void *data, int len);
/* Publishes bytes as they are (a relay of messages signed elsewhere). */
int cov_node_publish_raw(cov_node *n, const char *channel, const void *data, int len);
/* The largest message a node signs (a COV_THETA part of COV_THETA_PART
 * values, with room to spare). */
#define COV_NODE_MSG_MAX 20000
/* Subscribes with a deep queue (LCM 1.3.1 drops the newest message when
 * full); the subscription is the node's until cov_node_fini. With a key,
 * the handler sees only authenticated messages, their trailer cut off
 * (rb->data_size without it). */
int cov_node_subscribe(cov_node *n, const char *channel, lcm_msg_handler_t h, void *user);
/* Waits up to timeout_ms for a message on any bus the node listens on and
 * handles what arrived (the programs' loops). */
void cov_node_wait(cov_node *n, int timeout_ms);
/* Set by SIGINT, SIGTERM and SIGHUP (Ctrl-C, kill, a closed terminal):
 * the nodes, covrun, covlog and covbridge stop cleanly on it. */
extern volatile sig_atomic_t cov_node_stop;
void cov_node_install_signals(void);

/* A node's outcome: running, or its exit status. */
#define COV_NODE_RUNNING (-1)

/* ---- the simulator node ---- */
#define COV_FOREIGN_US 500000    /* another run must be heard this long to count */
#define COV_FOREIGN_TIE_US 20000 /* ages closer than this: the lower run id yields */
#define COV_FOREIGN_UNAUTH_US 5000000 /* with a key, another run (whose messages fail the
                                          check) is noticed only in this run's first 5 s */
enum cov_sim_phase { COV_SIM_RECOVER, COV_SIM_START, COV_SIM_ACTIONS, COV_SIM_DIGESTS,
                     COV_SIM_END, COV_SIM_OVER };

typedef struct cov_simnode {
    cov_node node;
    const cov_config *c;
    const cov_node_opts *o;
    int n;
    cov_episodes E;          /* the world side, as covtrain plays it */
    enum cov_sim_phase phase;
    int rc;                  /* COV_NODE_RUNNING, or the exit status */
    /* the answers to the state of (E.ep, E.t) */
    int have[COV_MAX_DRONES];
    cov_joint joint[COV_MAX_DRONES];
    int action[COV_MAX_DRONES];
    int used_lp[COV_MAX_DRONES];
    int lp_status[COV_MAX_DRONES]; /* the answers' cov_lp_status (used_lp) */
    uint64_t digest[COV_MAX_DRONES][COV_MAX_DRONES];
    /* liveness */
    int64_t last_seen[COV_MAX_DRONES];
    int started[COV_MAX_DRONES];
    int finished[COV_MAX_DRONES];
    int warned[COV_MAX_DRONES];
    /* another run's simulator on this network: the run that started later
     * (the younger simulator) refuses to go on once the other has been
     * heard for COV_FOREIGN_US; the older one ignores it */
    int foreign;             /* 1 heard, 2 heard long enough and found younger */
    int64_t foreign_run;
    int64_t foreign_first_us, foreign_last_us; /* when heard first and last */
    int64_t foreign_age_us;  /* its age when last heard, and ours then */
    int64_t foreign_my_age_us;
    /* times of the node's clock */
    int64_t t_init, wait_t0, last_pub, run_t0, run_us, end_t0, t_over;
    int64_t seq_state, seq_episode;
    uint64_t steps0;         /* env steps before this process (a recovered simulator) */
    uint64_t resume_seed;    /* the seed of the checkpoint's run (--resume) */
    /* step latency, from a state sent to its last answer (the protocol's own
     * time, without the world's and the oracle's): a real clock if the
     * program gives one, else the node's */
    int64_t (*clock)(void);
    int64_t step_t0, proto_us;
    uint64_t proto_steps;
#define COV_LAT_BUCKETS 2000     /* 5 us each: 0 .. 10 ms, then one more */
    uint32_t lat[COV_LAT_BUCKETS + 1];
    /* the state now awaiting answers, as sent (resent until answered) */
    unsigned char out[COV_DRONECORE_MSG_MAX];
    int outlen;
    int state_size, action_size, digest_size; /* exact sizes of valid messages */
    int words;          /* the camera images' words, ceil(nx ny / 64) */
    /* a restarted simulator (COV_SIM_RECOVER): each drone's last state */
    int recovered[COV_MAX_DRONES];
    unsigned char best[COV_MSG_STATE_MAX];
    int bestlen, best_ep, best_t;
    struct cov_evlog *journal;   /* o->journal, open (NULL: none) */
} cov_simnode;

/* Sets up the worlds and oracles and subscribes. -1 with e set on bad input
 * (exit status 2). */
int cov_simnode_init(cov_simnode *S, const cov_config *c, const cov_node_opts *o, lcm_t *lcm,
                     int64_t now_us, cov_error *e);
/* One received message, raw (COV_ACTION, COV_DIGEST, COV_HEARTBEAT; other
 * channels are ignored). Never trusts the bytes. */
void cov_simnode_handle(cov_simnode *S, const char *channel, const void *data, int len);
/* Timeouts, retransmission and heartbeats at the time now_us. */
void cov_simnode_poll(cov_simnode *S, int64_t now_us);
void cov_simnode_fini(cov_simnode *S);

/* ---- the drone node ---- */
/* The protocol itself is the portable core of cov/dronecore.h (the same
 * code runs on the flight computer, port/pil/); the node adds LCM, the
 * timeouts, checkpoints, drone 0's evaluations and rejoining. */
typedef struct cov_dronenode {
    cov_node node;
    const cov_config *c;
    const cov_node_opts *o;
    int n, id;
    cov_agent *ag;           /* this drone's learner: its theta and every replica */
    cov_dronecore core;      /* the protocol: phase, (ep, t), answers, snapshots */
    cov_phases P;            /* the worlds (with oracles on drone 0, which evaluates) */
    int rc;
    int64_t last_from_sim;
    int warned;
    int end_beats;
    int64_t seq_eval;
    cov_error err;
    /* joining (COV_DC_JOIN): the copies as they arrive */
    cov_real *stage;
    unsigned char *got;      /* parts received, per copy */
    int parts;
    int64_t join_t0;
    /* the checkpoint writer's copy at the last episode boundary, written
     * when the node is stopped (Ctrl-C, covrun ending) */
    cov_agent *bound;
    int bound_ep, saved_ep;
} cov_dronenode;

int cov_dronenode_init(cov_dronenode *D, const cov_config *c, const cov_node_opts *o,
                       lcm_t *lcm, int64_t now_us, cov_error *e);
/* One received message, raw (COV_STATE; other channels are ignored). */
void cov_dronenode_handle(cov_dronenode *D, const char *channel, const void *data, int len);
void cov_dronenode_poll(cov_dronenode *D, int64_t now_us);
/* A drone that writes checkpoints, stopped mid-run: writes the checkpoint of
 * the last episode boundary if it is newer than the last one written. 0, or
 * -1 with D->err set. */
int cov_dronenode_save_boundary(cov_dronenode *D);
void cov_dronenode_fini(cov_dronenode *D);

/* The programs' loops around the nodes, on the real clock and LCM: return 0
 * when every episode ran, 1 on failure (a silent drone, diverged replicas),
 * 2 on bad input, 130 when stopped by a signal. */
int cov_simnode_run(const cov_config *c, const cov_node_opts *o);
int cov_agentnode_run(const cov_config *c, const cov_node_opts *o);

#endif

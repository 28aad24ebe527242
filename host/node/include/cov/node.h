/* The LCM node layer around the cores: one process per drone (covagent) and
 * the simulator (covsim run), talking only over LCM. Channels:
 *   COV_STATE      simulator -> drones   the state each step (cov.state_t)
 *   COV_ACTION     drones -> simulator   each drone's decision (cov.action_t)
 *   COV_TD         drone -> drones       TD errors for the replicas (cov.td_t)
 *   COV_DIGEST     drones -> simulator   theta digests per episode (cov.digest_t)
 *   COV_EPISODE    simulator             episode summaries (cov.episode_t)
 *   COV_EVAL       drone 0               greedy evaluations (cov.eval_t)
 *   COV_HEARTBEAT  everyone              liveness (cov.heartbeat_t)
 *   COV_THETA      drones                theta snapshots in parts (cov.theta_t)
 * Handling is keyed by (episode, step); duplicates are ignored; the latest
 * messages are retransmitted until answered, so the run survives loss with
 * the same result. */
#ifndef COV_NODE_H
#define COV_NODE_H

#include <signal.h>
#include <stdint.h>

#include <lcm/lcm.h>

#include "cov/cli.h"
#include "cov/config.h"
#include "cov/learn.h"

/* LCM's own default group, kept on this host (ttl=0), with a 4 MB socket
 * receive buffer so that bursts are not dropped by the kernel (it is capped
 * by net.core.rmem_max). */
#define COV_DEFAULT_LCM_URL "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304"
#define COV_THETA_PART 2048 /* doubles per COV_THETA part: 16 KB */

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
    /* agent only */
    int id;
    const char *ckpt;        /* drone writes its checkpoint here (NULL: none) */
    int checkpoint_every;
} cov_node_opts;

void cov_node_default_opts(cov_node_opts *o);

/* The node options of covsim run and covagent, a table for the command-line
 * reader (cov/cli.h): --lcm-url, --run-id, --resend-ms, --warn-timeout,
 * --fail-timeout, --start-timeout, --drop, --drop-seed, --quiet
 * (host/node/nodeopts.c). */
enum {
    COV_NODE_OPT_LCM_URL = COV_CLI_ID_SHARED, COV_NODE_OPT_RUN_ID, COV_NODE_OPT_RESEND_MS,
    COV_NODE_OPT_WARN_TIMEOUT, COV_NODE_OPT_FAIL_TIMEOUT, COV_NODE_OPT_START_TIMEOUT,
    COV_NODE_OPT_DROP, COV_NODE_OPT_DROP_SEED, COV_NODE_OPT_QUIET
};
extern const cov_cli_opt cov_node_cli_opts[];

/* Applies node option id (a COV_NODE_OPT_*) with its value (NULL for
 * --quiet). Returns 1 if taken, 0 if id is not a node option, -1 with e set
 * ("--drop: '2' is not a fraction in [0, 1)") on a bad value. */
int cov_node_take_opt(cov_node_opts *o, int id, const char *value, cov_error *e);

/* Common node state. */
typedef struct cov_node {
    lcm_t *lcm;
    const char *name;        /* "covsim" or "covagent 1" for messages */
    int sender;              /* -1 simulator, else drone id */
    int64_t run;             /* this run's id */
    cov_rng drop_rng;
    double drop_rate;
    int64_t ignored, dropped, resent;
    int64_t hb_seq;
    int64_t last_hb_us;
    int quiet;
} cov_node;

int cov_node_open(cov_node *n, const cov_node_opts *o, const char *name, int sender,
                  cov_error *e);
void cov_node_close(cov_node *n);
int64_t cov_now_us(void);
/* 1 if the test-only loss drops this received message. */
int cov_node_drop(cov_node *n);
/* Publishes if a heartbeat is due (every 100 ms). */
void cov_node_heartbeat(cov_node *n, int episode, int step, const char *status, int force);
/* Publishes an encoded message. */
int cov_node_publish(cov_node *n, const char *channel, const void *data, int len);
/* Subscribes with a deep queue (LCM 1.3.1 drops the newest message when full). */
lcm_subscription_t *cov_node_subscribe(cov_node *n, const char *channel,
                                       lcm_msg_handler_t h, void *user);
/* Set by SIGINT / SIGTERM. */
extern volatile sig_atomic_t cov_node_stop;
void cov_node_install_signals(void);

/* The simulator node: returns 0 when every episode ran, 1 on failure (a
 * silent drone, diverged replicas), 130 when stopped by a signal. */
int cov_simnode_run(const cov_config *c, const cov_node_opts *o);
/* The agent node of drone o->id. Same return values. */
int cov_agentnode_run(const cov_config *c, const cov_node_opts *o);

#endif

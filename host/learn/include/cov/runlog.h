/* What covrun's summary reads back from a run's LCM log (the file covlog
 * wrote from whatever arrived on the network): the episode summaries and
 * the greedy evaluations at the change and at the end. Never trusts the
 * file: damaged events (cov_evlog_next) and messages whose lengths do not
 * add up are skipped. */
#ifndef COV_RUNLOG_H
#define COV_RUNLOG_H

#include <stdint.h>

#include "cov/config.h"
#include "cov/sim.h"

struct _cov_episode_t;

typedef struct cov_runlog {
    int episodes;             /* distinct episodes 0 .. c->episodes - 1 found */
    long long steps;          /* their steps, summed */
    double *ratio;            /* [c->episodes]: steps / optimal steps, NaN if unknown */
    char *seen;               /* [c->episodes]: 1 where the episode was found */
    cov_state *start;         /* [c->episodes]: its start, where start_ok */
    char *start_ok;           /* [c->episodes]: 1 where the start is one of the run's */
    int *optimal;             /* [c->episodes]: its optimal_steps (-1 unknown) */
    double eval_rate[2], eval_ratio[2];
    int eval_ep[2];           /* slot 0 at the change, 1 at the end; -1: none */
    long long skipped;        /* bytes of damaged events skipped over */
    long long torn;           /* bytes of a torn last event cut off (a recorder killed
                                 during a write) */
    /* the messages the nodes rejected (no valid MAC, or replayed: cov/auth.h), as
     * their heartbeats of this run tell: each sender's last count, plus those of
     * its earlier processes (a count that went down: the node was restarted) */
    long long rejected;
    long long hb_rejected[COV_MAX_DRONES + 1], hb_rejected_before[COV_MAX_DRONES + 1];
} cov_runlog;

/* A run's log in segments (log.lcm, log.1.lcm ...): init, then add each;
 * run >= 0 keeps only that run's summaries (another run, or a replay, may
 * have been recorded too). An episode recorded twice counts once. add: -1 if
 * the file cannot be opened. */
int cov_runlog_init(cov_runlog *r, const cov_config *c);
int cov_runlog_add(cov_runlog *r, const cov_config *c, const char *path, int64_t run);

/* Reads path. 0, or -1 if it cannot be opened (or out of memory). */
int cov_runlog_read(cov_runlog *r, const cov_config *c, const char *path);
void cov_runlog_free(cov_runlog *r);

/* The start of episode message m of a run of c into *s: 1 if it is a state
 * of c's grid and team (the drone count, every cell inside the grid, no two
 * drones on one cell) and m's phase is its episode's, else 0. */
int cov_episode_start(const cov_config *c, const struct _cov_episode_t *m, cov_state *s);

/* 1 if len bytes are exactly one cov.episode_t (cov.eval_t) whose string and
 * drone count add up to len. LCM's decoders allocate from those lengths
 * before they check them (and leak on failure): only such bytes may reach
 * them. */
int cov_episode_msg_ok(const void *data, int len);
int cov_eval_msg_ok(const void *data, int len);

#endif

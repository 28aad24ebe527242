/* What covrun's summary reads back from a run's LCM log (the file covlog
 * wrote from whatever arrived on the network): the episode summaries and
 * the greedy evaluations at the change and at the end. Never trusts the
 * file: damaged events (cov_evlog_next) and messages whose lengths do not
 * add up are skipped. */
#ifndef COV_RUNLOG_H
#define COV_RUNLOG_H

#include "cov/config.h"

typedef struct cov_runlog {
    int episodes;             /* distinct episodes 0 .. c->episodes - 1 found */
    long long steps;          /* their steps, summed */
    double *ratio;            /* [c->episodes]: steps / optimal steps, NaN if unknown */
    char *seen;               /* [c->episodes]: 1 where the episode was found */
    double eval_rate[2], eval_ratio[2];
    int eval_ep[2];           /* slot 0 at the change, 1 at the end; -1: none */
    long long skipped;        /* bytes of damaged events skipped over */
} cov_runlog;

/* Reads path. 0, or -1 if it cannot be opened (or out of memory). */
int cov_runlog_read(cov_runlog *r, const cov_config *c, const char *path);
void cov_runlog_free(cov_runlog *r);

/* 1 if len bytes are exactly one cov.episode_t (cov.eval_t) whose string and
 * drone count add up to len. LCM's decoders allocate from those lengths
 * before they check them (and leak on failure): only such bytes may reach
 * them. */
int cov_episode_msg_ok(const void *data, int len);
int cov_eval_msg_ok(const void *data, int len);

#endif

/* The episode journal, DIR/episodes.lcm: the simulator appends every
 * episode summary to it before it publishes the summary, and makes it
 * durable at every boundary drone 0 checkpoints (covsim run --journal), so
 * no checkpoint ever passes an episode the journal lacks. The recorder's
 * log may still lack some: a power loss (every process killed at once)
 * takes what was still on its way to the recorder or in its buffer. A
 * resumed run publishes those again from the journal, before its nodes
 * start: the log then holds every episode the checkpoint passed, once. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <lcm/lcm.h>

#include "cov/auth.h"
#include "cov/evlog.h"
#include "cov/key.h"
#include "cov/runlog.h"
#include "cov_episode_t.h"
#include "covrun.h"

int covrun_republish(covrun *r)
{
    const cov_config *c = &r->c;
    if (!r->o.resume || !r->o.logger || r->resume_done <= 0 || r->segments < 2 ||
        !covrun_file_exists(r->journal))
        return 0;
    /* what the earlier segments hold (this run's only) */
    cov_runlog rl;
    if (cov_runlog_init(&rl, c))
        return -1;
    char seg[COV_PATH_MAX + 32];
    for (int sg = 0; sg < r->segments - 1; sg++) {
        if (sg == 0)
            snprintf(seg, sizeof seg, "%s/log.lcm", r->o.out);
        else
            snprintf(seg, sizeof seg, "%s/log.%d.lcm", r->o.out, sg);
        cov_runlog_add(&rl, c, seg, r->the_run);
    }
    char *again = calloc((size_t)r->resume_done, 1);
    cov_error e;
    cov_evlog_reader *j = cov_evlog_reader_open(r->journal, &e);
    lcm_t *l = NULL;
    int n = 0, first = -1, last = -1, rc = 0;
    if (!again || !j) {
        fprintf(stderr, "covrun: %s\n", again ? e.msg : "out of memory");
        rc = -1;
    }
    /* signed as the simulator signs (its link, this run's key): the
     * recorder records only what it authenticates */
    static cov_auth au;
    uint8_t key[COV_AUTH_KEY_SIZE];
    if (rc == 0 && cov_key_load(r->key, key, &e)) {
        fprintf(stderr, "covrun: %s\n", e.msg);
        rc = -1;
    }
    cov_auth_init(&au, key, cov_auth_link(-1));
    static uint8_t buf[1 << 16];
    cov_evlog_event ev;
    while (rc == 0 && cov_evlog_next(j, &ev) == 1) {
        if (strcmp(ev.channel, "COV_EPISODE") || !cov_episode_msg_ok(ev.data, ev.datalen))
            continue;
        cov_episode_t m;
        if (cov_episode_t_decode(ev.data, 0, ev.datalen, &m) < 0)
            continue;
        const int ep = m.episode, mine = m.run == r->the_run && m.sender == -1;
        cov_episode_t_decode_cleanup(&m);
        if (!mine || ep < 0 || ep >= r->resume_done || rl.seen[ep] || again[ep])
            continue;
        if (!l && !(l = lcm_create(r->url))) {
            fprintf(stderr, "covrun: cannot open LCM at '%s'\n", r->url);
            rc = -1;
            break;
        }
        int slen = -1;
        if (ev.datalen <= (int)sizeof buf - COV_AUTH_TRAILER) {
            memcpy(buf, ev.data, (size_t)ev.datalen);
            slen = cov_auth_sign(&au, "COV_EPISODE", buf, (int)ev.datalen, (int)sizeof buf,
                                 cov_wall_us());
        }
        if (slen < 0 || lcm_publish(l, "COV_EPISODE", buf, (unsigned)slen) != 0) {
            fprintf(stderr, "covrun: could not publish episode %d again\n", ep);
            rc = -1;
            break;
        }
        again[ep] = 1;
        n++;
        first = first < 0 ? ep : first;
        last = ep;
    }
    if (n)
        fprintf(stderr, "covrun: --resume: the log lacked %d episode summar%s the checkpoint "
                "passed (%d .. %d: lost with the recorder at the stop): published again from "
                "%s\n", n, n == 1 ? "y" : "ies", first, last, r->journal);
    if (l)
        lcm_destroy(l);
    if (j)
        cov_evlog_reader_close(j);
    free(again);
    cov_runlog_free(&rl);
    return rc;
}

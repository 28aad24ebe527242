/* The programs' loops around the node objects: the real monotonic clock,
 * LCM's own handle (blocking up to the retransmission period), and the
 * signals that stop a node. */
#include <stdio.h>
#include <stdlib.h>

#include "cov/node.h"

int cov_simnode_run(const cov_config *c, const cov_node_opts *o)
{
    cov_error e;
    lcm_t *lcm = cov_lcm_open(o, &e);
    if (!lcm) {
        fprintf(stderr, "covsim: %s\n", e.msg);
        return 1;
    }
    cov_simnode *S = malloc(sizeof *S);
    int rc = 1;
    if (!S) {
        fprintf(stderr, "covsim: out of memory\n");
    } else if (cov_simnode_init(S, c, o, lcm, cov_now_us(), &e)) {
        fprintf(stderr, "covsim: %s\n", e.msg);
        rc = 2;
    } else {
        S->clock = cov_now_us; /* latency on the real clock, not the poll's */
        cov_node_install_signals();
        while (S->rc == COV_NODE_RUNNING && !cov_node_stop) {
            lcm_handle_timeout(lcm, o->resend_ms);
            cov_simnode_poll(S, cov_now_us());
        }
        rc = S->rc == COV_NODE_RUNNING ? 130 : S->rc;
    }
    if (S)
        cov_simnode_fini(S);
    free(S);
    lcm_destroy(lcm);
    return rc;
}

int cov_agentnode_run(const cov_config *c, const cov_node_opts *o)
{
    cov_error e;
    char name[32];
    snprintf(name, sizeof name, "covagent %d", o->id);
    lcm_t *lcm = cov_lcm_open(o, &e);
    if (!lcm) {
        fprintf(stderr, "%s: %s\n", name, e.msg);
        return 1;
    }
    cov_dronenode *D = malloc(sizeof *D);
    int rc = 1;
    if (!D) {
        fprintf(stderr, "%s: out of memory\n", name);
    } else if (cov_dronenode_init(D, c, o, lcm, cov_now_us(), &e)) {
        fprintf(stderr, "%s: %s\n", name, e.msg);
        rc = 2;
    } else {
        cov_node_install_signals();
        while (D->rc == COV_NODE_RUNNING && !cov_node_stop) {
            lcm_handle_timeout(lcm, o->resend_ms);
            cov_dronenode_poll(D, cov_now_us());
        }
        rc = D->rc == COV_NODE_RUNNING ? 130 : D->rc;
        /* stopped mid-run: the checkpoint of the last episode boundary, so
         * that the run can be resumed from there */
        if (rc == 130 && cov_dronenode_save_boundary(D)) {
            fprintf(stderr, "%s: error: %s\n", name, D->err.msg);
            rc = 1;
        } else if (rc == 130 && D->bound && !o->quiet) {
            fprintf(stderr, "%s: stopped; the checkpoint %s holds episodes 0 .. %d\n", name,
                    o->ckpt, D->saved_ep - 1);
        }
    }
    if (D)
        cov_dronenode_fini(D);
    free(D);
    lcm_destroy(lcm);
    return rc;
}

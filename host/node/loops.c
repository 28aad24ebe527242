/* The programs' loops around the node objects: the real monotonic clock,
 * LCM's own handle (blocking up to the retransmission period), and the
 * signals that stop a node. */
#include <stdio.h>
#include <stdlib.h>

#include "cov/node.h"

/* The buses of a run, put into a copy of the options the node keeps. */
typedef struct buses {
    cov_node_opts o;
    lcm_t *main, *state, *action;
} buses;

static int open_buses(buses *b, const cov_node_opts *o, const char *name)
{
    cov_error e;
    b->o = *o;
    if (cov_lcm_open_buses(o, &b->main, &b->state, &b->action, &e)) {
        fprintf(stderr, "%s: %s\n", name, e.msg);
        return -1;
    }
    b->o.state_bus = b->state;
    b->o.action_bus = b->action;
    return 0;
}

static void close_buses(buses *b)
{
    if (b->action)
        lcm_destroy(b->action);
    if (b->state)
        lcm_destroy(b->state);
    lcm_destroy(b->main);
}

int cov_simnode_run(const cov_config *c, const cov_node_opts *opts)
{
    cov_error e;
    static buses B; /* the node keeps a pointer to the options */
    if (open_buses(&B, opts, "covsim"))
        return 1;
    const cov_node_opts *o = &B.o;
    lcm_t *lcm = B.main;
    cov_simnode *S = malloc(sizeof *S);
    int rc = 1;
    if (!S) {
        fprintf(stderr, "covsim: out of memory\n");
    } else if (cov_simnode_init(S, c, o, lcm, cov_now_us(), &e)) {
        fprintf(stderr, "covsim: %s\n", e.msg);
        rc = cov_exit_of(&e);
    } else {
        S->clock = cov_now_us; /* latency on the real clock, not the poll's */
        cov_node_install_signals();
        while (S->rc == COV_NODE_RUNNING && !cov_node_stop) {
            cov_node_wait(&S->node, o->resend_ms);
            cov_simnode_poll(S, cov_now_us());
        }
        rc = S->rc == COV_NODE_RUNNING ? 130 : S->rc;
    }
    if (S)
        cov_simnode_fini(S);
    free(S);
    close_buses(&B);
    return rc;
}

int cov_agentnode_run(const cov_config *c, const cov_node_opts *opts)
{
    cov_error e;
    char name[32];
    snprintf(name, sizeof name, "covagent %d", opts->id);
    static buses B; /* the node keeps a pointer to the options */
    if (open_buses(&B, opts, name))
        return 1;
    const cov_node_opts *o = &B.o;
    lcm_t *lcm = B.main;
    cov_dronenode *D = malloc(sizeof *D);
    int rc = 1;
    if (!D) {
        fprintf(stderr, "%s: out of memory\n", name);
    } else if (cov_dronenode_init(D, c, o, lcm, cov_now_us(), &e)) {
        fprintf(stderr, "%s: %s\n", name, e.msg);
        rc = cov_exit_of(&e);
    } else {
        cov_node_install_signals();
        while (D->rc == COV_NODE_RUNNING && !cov_node_stop) {
            cov_node_wait(&D->node, o->resend_ms);
            cov_dronenode_poll(D, cov_now_us());
        }
        rc = D->rc == COV_NODE_RUNNING ? 130 : D->rc;
        /* stopped mid-run: the checkpoint of the last episode boundary, so
         * that the run can be resumed from there */
        if (rc == 130 && cov_dronenode_save_boundary(D)) {
            fprintf(stderr, "%s: error: %s\n", name, D->err.msg);
            rc = 1;
        } else if (rc == 130 && D->bound && !o->quiet && D->saved_ep > 0) {
            fprintf(stderr, "%s: stopped; the checkpoint %s holds episodes 0 .. %d\n", name,
                    o->ckpt, D->saved_ep - 1);
        } else if (rc == 130 && D->bound && !o->quiet) {
            fprintf(stderr, "%s: stopped before an episode ended: this process wrote no checkpoint\n", name);
        }
    }
    if (D)
        cov_dronenode_fini(D);
    free(D);
    close_buses(&B);
    return rc;
}

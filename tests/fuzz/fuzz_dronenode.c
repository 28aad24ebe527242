/* libFuzzer target: the drone node's handler (cov_dronenode_handle, whose
 * channel is COV_STATE; the others must be ignored), interleaved with polls
 * on an advancing fake clock. The input's first byte picks drone 0 (which
 * evaluates) or drone 1. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fuzz_node.h"

static const char *const channels[] = {"COV_STATE", "COV_ACTION", "COV_HEARTBEAT",
                                       "COV_THETA"};

static void handle(void *n, const char *ch, const void *d, int len)
{
    cov_dronenode_handle(n, ch, d, len);
}
static void poll(void *n, int64_t now)
{
    cov_dronenode_poll(n, now);
}
static int running(void *n)
{
    return ((cov_dronenode *)n)->rc == COV_NODE_RUNNING;
}

/* The node an input plays into: the node's own publications, which the
 * memq:// handle hands back, reach it (not the template). */
static cov_dronenode *current;
static void on_lcm(const lcm_recv_buf_t *rb, const char *channel, void *user)
{
    (void)user;
    if (current)
        cov_dronenode_handle(current, channel, rb->data, (int)rb->data_size);
}

/* D = a copy of the template T that owns everything it changes: its agent
 * (and boundary copy) into own, its counters and hooks' context, no
 * subscription and no join buffers of T's. */
static void clone_node(cov_dronenode *D, const cov_dronenode *T, cov_agent *own,
                       cov_agent *own_bound)
{
    *D = *T;
    D->node.nsubs = 0;
    D->core.io.ctx = D;
    D->core.ignored = &D->node.ignored;
    D->core.resent = &D->node.resent;
    if (cov_agent_copy(own, T->ag) != COV_AGENT_OK)
        abort();
    D->ag = own;
    D->core.ag = own;
    if (T->bound) {
        if (cov_agent_copy(own_bound, T->bound) != COV_AGENT_OK)
            abort();
        D->bound = own_bound;
    }
    D->stage = NULL;
    D->got = NULL;
}

/* The outcome of the last input, to check that one input always gives one
 * outcome (replay.c runs every input twice) */
static char outcome[256];
const char *fuzz_outcome(void);
const char *fuzz_outcome(void)
{
    return outcome;
}

/* Each drone is set up once (drone 0 builds the optimal-length oracle for
 * its evaluations, which takes far longer than an input) and every input
 * starts from a copy of that state; the worlds and the oracle's table are
 * read only. */
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static cov_node_opts o[2];
    static cov_dronenode D, T[2];
    static cov_agent own[2], own_bound[2];
    static lcm_t *lcm[2];
    if (size < 1)
        return 0;
    int id = data[0] & 1;
    if (!lcm[id]) {
        fuzz_node_opts(&o[id], id, fuzz_path(id ? "drone1.ckpt" : "drone0.ckpt"));
        lcm[id] = lcm_create("memq://");
        cov_error e;
        if (!lcm[id] || cov_dronenode_init(&T[id], fuzz_node_config(), &o[id], lcm[id], 0, &e)) {
            fprintf(stderr, "fuzz: %s\n", lcm[id] ? e.msg : "lcm_create failed");
            abort();
        }
        /* the template's subscriptions would hand it what the copies send */
        cov_node_fini(&T[id].node);
        for (size_t k = 0; k < sizeof channels / sizeof channels[0]; k++)
            if (!lcm_subscribe(lcm[id], channels[k], on_lcm, NULL))
                abort();
        if (cov_agent_new(&own[id], &T[id].ag->p) != COV_AGENT_OK ||
            (T[id].bound && cov_agent_new(&own_bound[id], &T[id].bound->p) != COV_AGENT_OK))
            abort();
    }
    clone_node(&D, &T[id], &own[id], &own_bound[id]);
    current = &D;
    fuzz_node f = {channels, (int)(sizeof channels / sizeof channels[0]), &D, handle, poll,
                   running, lcm[id]};
    fuzz_in in = {data + 1, size - 1};
    fuzz_node_play(&f, &in);
    while (lcm_handle_timeout(lcm[id], 0) > 0)
        ;
    current = NULL;
    snprintf(outcome, sizeof outcome,
             "drone %d: rc %d, phase %d, episode %d, step %d, ignored %lld, resent %lld, "
             "steps %llu, digest %016llx",
             id, D.rc, (int)D.core.phase, D.core.ep, D.core.t, (long long)D.node.ignored,
             (long long)D.node.resent, (unsigned long long)D.ag->steps,
             (unsigned long long)cov_agent_digest(D.ag, 0));
    free(D.stage);
    free(D.got);
    if (getenv("COV_FUZZ_VERBOSE"))
        fprintf(stderr, "dronenode %s\n", outcome);
    return 0;
}

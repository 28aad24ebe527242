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

/* Each drone is set up once (drone 0 builds the optimal-length oracle for
 * its evaluations, which takes far longer than an input) and every input
 * starts from a copy of that state: the node struct and its learner; the
 * worlds and the oracle's table are read only. */
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static cov_node_opts o[2];
    static cov_dronenode D, D0[2];
    static cov_agent *ag0[2], *ag[2];
    static lcm_t *lcm[2];
    if (size < 1)
        return 0;
    int id = data[0] & 1;
    if (!lcm[id]) {
        fuzz_node_opts(&o[id], id, fuzz_path(id ? "drone1.ckpt" : "drone0.ckpt"));
        lcm[id] = lcm_create("memq://");
        cov_error e;
        if (!lcm[id] || cov_dronenode_init(&D0[id], fuzz_node_config(), &o[id], lcm[id], 0, &e)) {
            fprintf(stderr, "fuzz: %s\n", lcm[id] ? e.msg : "lcm_create failed");
            abort();
        }
        ag[id] = D0[id].ag;
        ag0[id] = malloc(sizeof(cov_agent));
        if (!ag0[id])
            abort();
        memcpy(ag0[id], ag[id], sizeof(cov_agent));
    }
    D = D0[id];
    memcpy(ag[id], ag0[id], sizeof(cov_agent));
    fuzz_node f = {channels, (int)(sizeof channels / sizeof channels[0]), &D, handle, poll,
                   running, lcm[id]};
    fuzz_in in = {data + 1, size - 1};
    fuzz_node_play(&f, &in);
    while (lcm_handle_timeout(lcm[id], 0) > 0)
        ;
    if (getenv("COV_FUZZ_VERBOSE"))
        fprintf(stderr, "dronenode %d: rc %d, phase %d, episode %d, step %d, ignored %lld\n",
                id, D.rc, (int)D.core.phase, D.core.ep, D.core.t, (long long)D.node.ignored);
    return 0;
}

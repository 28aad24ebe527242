/* libFuzzer target: the simulator node's handler (cov_simnode_handle) on
 * every channel, interleaved with polls on an advancing fake clock. */
#include <stdio.h>
#include <stdlib.h>

#include "fuzz_node.h"

static const char *const channels[] = {"COV_ACTION", "COV_DIGEST", "COV_HEARTBEAT",
                                       "COV_STATE", "COV_EPISODE"};

static void handle(void *n, const char *ch, const void *d, int len)
{
    cov_simnode_handle(n, ch, d, len);
}
static void poll(void *n, int64_t now)
{
    cov_simnode_poll(n, now);
}
static int running(void *n)
{
    return ((cov_simnode *)n)->rc == COV_NODE_RUNNING;
}

/* The node an input plays into: the node's own publications, which the
 * memq:// handle hands back, reach it (not the template). */
static cov_simnode *current;
static void on_lcm(const lcm_recv_buf_t *rb, const char *channel, void *user)
{
    (void)user;
    if (current)
        cov_simnode_handle(current, channel, rb->data, (int)rb->data_size);
}

/* The outcome of the last input (replay.c runs every input twice and
 * compares) */
static char outcome[256];
const char *fuzz_outcome(void);
const char *fuzz_outcome(void)
{
    return outcome;
}

/* The node is set up once (its worlds and the optimal-length oracle take
 * far longer than an input) and every input starts from a copy of that
 * state: everything an input changes is in the struct (the copy has no
 * subscription of the template's), the worlds and the oracle's table are
 * read only. */
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static cov_node_opts o;
    static cov_simnode S, S0;
    static lcm_t *lcm;
    if (!lcm) {
        fuzz_node_opts(&o, 0, NULL);
        lcm = lcm_create("memq://");
        cov_error e;
        if (!lcm || cov_simnode_init(&S0, fuzz_node_config(), &o, lcm, 0, &e)) {
            fprintf(stderr, "fuzz: %s\n", lcm ? e.msg : "lcm_create failed");
            abort();
        }
        cov_node_fini(&S0.node);
        static const char *const subscribed[] = {"COV_ACTION", "COV_DIGEST", "COV_HEARTBEAT",
                                                 "COV_RECOVER"};
        for (size_t k = 0; k < sizeof subscribed / sizeof subscribed[0]; k++)
            if (!lcm_subscribe(lcm, subscribed[k], on_lcm, NULL))
                abort();
    }
    S = S0;
    current = &S;
    fuzz_node f = {channels, (int)(sizeof channels / sizeof channels[0]), &S, handle, poll,
                   running, lcm};
    fuzz_in in = {data, size};
    fuzz_node_play(&f, &in);
    while (lcm_handle_timeout(lcm, 0) > 0)
        ;
    current = NULL;
    snprintf(outcome, sizeof outcome, "simnode: rc %d, phase %d, episode %d, step %d, %llu "
             "steps, ignored %lld", S.rc, (int)S.phase, S.E.ep, S.E.t,
             (unsigned long long)S.E.total, (long long)S.node.ignored);
    if (getenv("COV_FUZZ_VERBOSE"))
        fprintf(stderr, "%s\n", outcome);
    return 0;
}

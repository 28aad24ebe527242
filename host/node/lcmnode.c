/* What the simulator node and the drone node share: LCM set-up, heartbeats,
 * the test-only loss, signals, the node options. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <stdint.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "cov/node.h"
#include "cov/wire.h"
#include "cov_heartbeat_t.h"

volatile sig_atomic_t cov_node_stop;

static void on_signal(int sig)
{
    (void)sig;
    cov_node_stop = 1;
}

void cov_node_install_signals(void)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
}

void cov_node_default_opts(cov_node_opts *o)
{
    memset(o, 0, sizeof *o);
    o->resend_ms = 2;
    o->warn_s = 2.0;
    o->fail_s = 30.0;
    o->start_s = 20.0;
    o->drop_seed = 1;
    o->checkpoint_every = 50;
}

int64_t cov_now_us(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (int64_t)ts.tv_sec * 1000000 + ts.tv_nsec / 1000;
}

lcm_t *cov_lcm_open(const cov_node_opts *o, cov_error *e)
{
    const char *url = o->lcm_url ? o->lcm_url : getenv("LCM_DEFAULT_URL");
    if (!url || !*url)
        url = COV_DEFAULT_LCM_URL;
    lcm_t *l = lcm_create(url);
    if (!l)
        cov_error_set(e, "cannot open LCM at '%s' (is there a multicast route? see README)",
                      url);
    return l;
}

void cov_node_init(cov_node *n, lcm_t *lcm, const cov_node_opts *o, const char *name,
                   int sender, int64_t now_us)
{
    memset(n, 0, sizeof *n);
    n->lcm = lcm;
    snprintf(n->name, sizeof n->name, "%s", name);
    n->sender = sender;
    n->drop_rate = o->drop_rate;
    n->run = o->run_id;
    n->quiet = o->quiet;
    n->now_us = now_us;
    n->t0_us = now_us;
    /* the loss stream is the node's own: it never touches the learning streams */
    cov_rng_seed(&n->drop_rng, o->drop_seed, 100u + (uint64_t)(sender + 1));
}

void cov_node_fini(cov_node *n)
{
    for (int k = 0; k < n->nsubs; k++)
        lcm_unsubscribe(n->lcm, n->subs[k]);
    n->nsubs = 0;
}

int cov_node_drop(cov_node *n)
{
    if (n->drop_rate <= 0.0)
        return 0;
    if (cov_rng_uniform(&n->drop_rng) < n->drop_rate) {
        n->dropped++;
        return 1;
    }
    return 0;
}

int cov_node_publish(cov_node *n, const char *channel, const void *data, int len)
{
    int rc = lcm_publish(n->lcm, channel, data, (unsigned int)len);
    /* a link that is down (or lost its multicast route) is named on the
     * node itself, once per outage */
    if (rc < 0 && !n->send_failing)
        fprintf(stderr, "%s: cannot send on %s (is the interface up, with a route to the "
                "multicast group?); retrying\n", n->name, channel);
    else if (rc >= 0 && n->send_failing)
        fprintf(stderr, "%s: sending again\n", n->name);
    n->send_failing = rc < 0;
    return rc;
}

void cov_node_heartbeat(cov_node *n, int episode, int step, const char *status, int force)
{
    int64_t now = n->now_us;
    if (!force && n->hb_sent && now - n->last_hb_us < 100000)
        return;
    n->last_hb_us = now;
    n->hb_sent = 1;
    cov_heartbeat_t m;
    memset(&m, 0, sizeof m);
    m.utime = now - n->t0_us; /* the sender's age: which of two runs started first */
    m.episode = episode;
    m.step = step;
    m.sender = n->sender;
    m.seq = n->hb_seq++;
    m.run = n->run;
    m.status = (char *)(uintptr_t)status;
    m.ignored = n->ignored;
    m.dropped = n->dropped;
    m.resent = n->resent;
    unsigned char buf[256];
    int len = cov_heartbeat_t_encode(buf, 0, (int)sizeof buf, &m);
    if (len > 0) {
        cov_wire_seal(buf, len);
        cov_node_publish(n, "COV_HEARTBEAT", buf, len);
    }
}

int cov_node_subscribe(cov_node *n, const char *channel, lcm_msg_handler_t h, void *user)
{
    if (n->nsubs >= COV_NODE_SUBS)
        return -1;
    lcm_subscription_t *s = lcm_subscribe(n->lcm, channel, h, user);
    if (!s)
        return -1;
    lcm_subscription_set_queue_capacity(s, 10000);
    n->subs[n->nsubs++] = s;
    return 0;
}

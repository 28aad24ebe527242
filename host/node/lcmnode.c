/* What the simulator node and the drone node share: LCM set-up, heartbeats,
 * the test-only loss, signals, the node options. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <stdint.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/select.h>
#include <time.h>

#include "cov/node.h"
#include "cov/seal.h"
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
    sigaction(SIGHUP, &sa, NULL);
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

const char *cov_lcm_url(const cov_node_opts *o)
{
    const char *url = o->lcm_url ? o->lcm_url : getenv("LCM_DEFAULT_URL");
    return url && *url ? url : COV_DEFAULT_LCM_URL;
}

static lcm_t *open_url(const char *url, cov_error *e)
{
    lcm_t *l = lcm_create(url);
    if (!l)
        cov_error_set(e, "cannot open LCM at '%s' (is there a multicast route? see README)",
                      url);
    return l;
}

lcm_t *cov_lcm_open(const cov_node_opts *o, cov_error *e)
{
    return open_url(cov_lcm_url(o), e);
}

int cov_lcm_bus_url(const char *url, int offset, char *out, size_t size, cov_error *e)
{
    static const char scheme[] = "udpm://";
    if (strncmp(url, scheme, sizeof scheme - 1) != 0)
        return 0;
    const char *host = url + sizeof scheme - 1;
    const char *query = strchr(host, '?');
    size_t hostlen = query ? (size_t)(query - host) : strlen(host);
    const char *colon = memchr(host, ':', hostlen);
    long port = 7667;
    size_t addrlen = hostlen;
    if (colon) {
        char *end;
        addrlen = (size_t)(colon - host);
        port = strtol(colon + 1, &end, 10);
        if (end != host + hostlen || end == colon + 1 || port < 1 || port > 65535) {
            cov_error_set(e, "LCM URL '%s': the port is not a number in 1 .. 65535", url);
            return -1;
        }
    }
    if (port + offset > 65535) {
        cov_error_set(e, "LCM URL '%s': port %ld leaves no room for the hot-path buses on "
                      "ports %ld and %ld (use a lower port, or --one-bus)", url, port, port + 1,
                      port + 2);
        return -1;
    }
    const char *addr = addrlen ? host : "239.255.76.67"; /* LCM's default group */
    int alen = addrlen ? (int)addrlen : (int)strlen(addr);
    int n = snprintf(out, size, "%s%.*s:%ld%s", scheme, alen, addr, port + offset,
                     query ? query : "");
    if (n < 0 || (size_t)n >= size) {
        cov_error_set(e, "LCM URL '%s' is too long", url);
        return -1;
    }
    return 1;
}

int cov_lcm_open_buses(const cov_node_opts *o, lcm_t **main_bus, lcm_t **state_bus,
                       lcm_t **action_bus, cov_error *e)
{
    const char *url = cov_lcm_url(o);
    char su[1024], au[1024];
    int hot = 0;
    *main_bus = *state_bus = *action_bus = NULL;
    if (!o->one_bus) {
        hot = cov_lcm_bus_url(url, COV_BUS_STATE, su, sizeof su, e);
        if (hot > 0 && cov_lcm_bus_url(url, COV_BUS_ACTION, au, sizeof au, e) < 0)
            hot = -1;
        if (hot < 0)
            return -1;
    }
    if (!(*main_bus = open_url(url, e)))
        return -1;
    if (hot && (!(*state_bus = open_url(su, e)) || !(*action_bus = open_url(au, e)))) {
        if (*state_bus)
            lcm_destroy(*state_bus);
        lcm_destroy(*main_bus);
        *main_bus = *state_bus = NULL;
        return -1;
    }
    return 0;
}

void cov_node_init(cov_node *n, lcm_t *lcm, const cov_node_opts *o, const char *name,
                   int sender, int64_t now_us)
{
    memset(n, 0, sizeof *n);
    n->lcm = lcm;
    n->state_bus = o->state_bus ? o->state_bus : lcm;
    n->action_bus = o->action_bus ? o->action_bus : lcm;
    snprintf(n->name, sizeof n->name, "%s", name);
    n->sender = sender;
    n->drop_rate = o->drop_rate;
    n->run = o->run_id;
    n->quiet = o->quiet;
    n->now_us = now_us;
    n->t0_us = now_us;
    n->authed = o->has_key;
    if (n->authed)
        cov_auth_init(&n->auth, o->key, cov_auth_link(sender));
    /* the loss stream is the node's own: it never touches the learning streams */
    cov_rng_seed(&n->drop_rng, o->drop_seed, COV_STREAM_DROP + (uint64_t)(sender + 1));
}

/* The bus of a channel: 0 main, 1 state, 2 action. */
static int bus_of(const char *channel)
{
    if (!strcmp(channel, "COV_STATE"))
        return COV_BUS_STATE;
    if (!strcmp(channel, "COV_ACTION"))
        return COV_BUS_ACTION;
    return 0;
}

static lcm_t *bus(cov_node *n, int b)
{
    return b == COV_BUS_STATE ? n->state_bus : b == COV_BUS_ACTION ? n->action_bus : n->lcm;
}

void cov_node_fini(cov_node *n)
{
    for (int k = 0; k < n->nsubs; k++)
        lcm_unsubscribe(bus(n, n->sub_bus[k]), n->subs[k]);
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

uint64_t cov_wall_us(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    return (uint64_t)ts.tv_sec * 1000000u + (uint64_t)ts.tv_nsec / 1000u;
}

int cov_node_publish(cov_node *n, const char *channel, const void *data, int len)
{
    if (!n->authed)
        return cov_node_publish_raw(n, channel, data, len);
    static unsigned char buf[COV_NODE_MSG_MAX]; /* one thread per process publishes */
    if (len < 0 || len > (int)sizeof buf - COV_AUTH_TRAILER) {
        fprintf(stderr, "%s: a message of %d bytes on %s is too long to sign\n", n->name, len,
                channel);
        return -1;
    }
    memcpy(buf, data, (size_t)len);
    int slen = cov_auth_sign(&n->auth, channel, buf, len, (int)sizeof buf, cov_wall_us());
    return cov_node_publish_raw(n, channel, buf, slen);
}

int cov_node_publish_raw(cov_node *n, const char *channel, const void *data, int len)
{
    int rc = lcm_publish(bus(n, bus_of(channel)), channel, data, (unsigned int)len);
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
    m.rejected = n->rejected;
    unsigned char buf[256];
    int len = cov_heartbeat_t_encode(buf, 0, (int)sizeof buf, &m);
    if (len > 0) {
        cov_seal(buf, len);
        cov_node_publish(n, "COV_HEARTBEAT", buf, len);
    }
}

/* With a key: the trailer checked (the tag, then the stamp against the
 * sender's last on the channel) and cut off before the handler sees the
 * message. */
static void on_signed(const lcm_recv_buf_t *rb, const char *channel, void *user)
{
    cov_node_sub *s = user;
    cov_node *n = s->node;
    int len = rb->data && rb->data_size <= (uint32_t)INT32_MAX
                  ? cov_auth_accept(&n->auth, channel, rb->data, (int)rb->data_size)
                  : COV_AUTH_BAD;
    if (len < 0) {
        n->rejected++;
        if (!n->rejected_said && !n->quiet) {
            n->rejected_said = 1;
            fprintf(stderr, "%s: rejected a message on %s: %s; any more are counted\n", n->name,
                    channel, len == COV_AUTH_REPLAY
                                 ? "a replay (its stamp is not newer than its sender's last)"
                                 : "no valid MAC (forged, altered, or another run's key)");
        }
        if (n->unauthed && len == COV_AUTH_BAD && rb->data)
            n->unauthed(n->unauthed_user, channel, rb->data, (int)rb->data_size);
        return;
    }
    lcm_recv_buf_t r = *rb;
    r.data_size = (uint32_t)len;
    s->handler(&r, channel, s->user);
}

int cov_node_subscribe(cov_node *n, const char *channel, lcm_msg_handler_t h, void *user)
{
    if (n->nsubs >= COV_NODE_SUBS)
        return -1;
    int b = bus_of(channel);
    cov_node_sub *ctx = &n->sub_ctx[n->nsubs];
    ctx->node = n;
    ctx->handler = h;
    ctx->user = user;
    lcm_subscription_t *s = n->authed ? lcm_subscribe(bus(n, b), channel, on_signed, ctx)
                                      : lcm_subscribe(bus(n, b), channel, h, user);
    if (!s)
        return -1;
    lcm_subscription_set_queue_capacity(s, 10000);
    n->sub_bus[n->nsubs] = b;
    n->subs[n->nsubs++] = s;
    n->listens[b] = 1;
    return 0;
}

void cov_node_wait(cov_node *n, int timeout_ms)
{
    /* the distinct handles listened on (a bus without its own handle is the
     * main one); only those: a handle asked for its descriptor starts
     * receiving */
    lcm_t *l[3];
    int nl = 0;
    for (int b = 0; b < 3; b++) {
        if (!n->listens[b])
            continue;
        lcm_t *h = bus(n, b);
        int dup = 0;
        for (int k = 0; k < nl; k++)
            dup |= l[k] == h;
        if (!dup)
            l[nl++] = h;
    }
    if (nl == 0)
        l[nl++] = n->lcm;
    if (nl == 1) {
        lcm_handle_timeout(l[0], timeout_ms);
        return;
    }
    fd_set rd;
    FD_ZERO(&rd);
    int top = -1;
    for (int k = 0; k < nl; k++) {
        int fd = lcm_get_fileno(l[k]);
        if (fd < 0 || fd >= FD_SETSIZE)
            continue;
        FD_SET(fd, &rd);
        top = fd > top ? fd : top;
    }
    struct timeval tv = {timeout_ms / 1000, (timeout_ms % 1000) * 1000};
    if (top < 0 || select(top + 1, &rd, NULL, NULL, &tv) <= 0)
        return;
    for (int k = 0; k < nl; k++) {
        int fd = lcm_get_fileno(l[k]);
        if (fd >= 0 && fd < FD_SETSIZE && FD_ISSET(fd, &rd))
            lcm_handle(l[k]);
    }
}

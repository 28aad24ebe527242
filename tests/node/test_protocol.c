/* The multi-process protocol in one process: the simulator node and the
 * drone nodes as objects, each on its own LCM memq:// handle, joined by a
 * bus this test controls, on a simulated clock. No root, no network, no
 * sleeps: loss, duplicates, reordering, malformed messages and timeouts are
 * all deterministic, and the run must equal covtrain's bit for bit. */
#define _POSIX_C_SOURCE 200809L
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cmocka.h>
#include <lcm/eventlog.h>
#include <lcm/lcm.h>

#include "cov/node.h"
#include "cov/trainer.h"
#include "cov/seal.h"
#include "cov/wire.h"
#include "cov_heartbeat_t.h"
#include "cov_state_t.h"

#define NODES_MAX (1 + 3)       /* the simulator, then the drones (a team that changes: 3) */
#define PENDING_MAX 4096
#define MSG_MAX 1024

typedef struct faults {
    double loss;                /* fraction of deliveries dropped */
    double dup;                 /* fraction delivered twice */
    int64_t latency_us;         /* every delivery takes this long ... */
    int64_t delay_max_us;       /* ... plus a uniform delay up to this */
    double garbage;             /* per delivery: also a corrupted copy */
    int mute_drone;             /* this drone stops (no poll, no delivery) ... */
    int mute_after_step;        /* ... once the run's env steps pass this; -1 never */
    int absent_drone;           /* this drone never starts; -1 none */
    int nkill;                  /* restarts: node kill_who[k] (0 the simulator, 1.. the
                                   drones) dies once the run passes kill_at[k] env steps,
                                   and starts again at once with --rejoin */
    uint64_t kill_at[16];
    int kill_who[16];
} faults;

typedef struct pending {
    int64_t at;
    int dst;
    char channel[24];
    int len;
    unsigned char *data;        /* malloc'd: theta parts are 16 KB */
} pending;

typedef struct recorded {
    char channel[24];
    int len;
    unsigned char *data;
} recorded;

typedef struct bus {
    lcm_t *lcm[NODES_MAX];
    int nodes;                  /* the simulator and the drone processes: 1 + 2, or 1 + 3 */
    int kills_done;
    uint64_t max_total;         /* the furthest the run got */
    int src;                    /* the node whose handle is being drained */
    cov_rng rng;
    faults f;
    int64_t now;
    pending *q;
    int nq;
    recorded *log;              /* COV_EPISODE and COV_EVAL as published, in order */
    int nlog, caplog;
    long garbage_sent;
} bus;

typedef struct world {
    cov_config c;
    cov_node_opts o[NODES_MAX];
    char ckpt[3][256];
    char dir[128];
    cov_simnode S;
    cov_dronenode D[3];
    int nd;                     /* drone processes */
    bus B;
} world;

static void enqueue(bus *b, int dst, const char *channel, const void *data, int len,
                    int64_t at)
{
    if (b->nq >= PENDING_MAX || len < 0)
        return;
    pending *p = &b->q[b->nq++];
    p->at = at;
    p->dst = dst;
    snprintf(p->channel, sizeof p->channel, "%s", channel);
    p->len = len;
    p->data = malloc((size_t)len + 1);
    assert_non_null(p->data);
    memcpy(p->data, data, (size_t)len);
}

/* Every publication of node b->src: recorded if it is a summary, then sent
 * to every other node through the faults. */
static void on_publish(const lcm_recv_buf_t *rb, const char *channel, void *user)
{
    bus *b = user;
    int len = (int)rb->data_size;
    if (!strcmp(channel, "COV_EPISODE") || !strcmp(channel, "COV_EVAL")) {
        if (b->nlog == b->caplog) {
            b->caplog = b->caplog ? 2 * b->caplog : 256;
            b->log = realloc(b->log, (size_t)b->caplog * sizeof *b->log);
            assert_non_null(b->log);
        }
        recorded *r = &b->log[b->nlog++];
        snprintf(r->channel, sizeof r->channel, "%s", channel);
        r->len = len;
        r->data = malloc((size_t)len);
        assert_non_null(r->data);
        memcpy(r->data, rb->data, (size_t)len);
    }
    for (int d = 0; d < b->nodes; d++) {
        if (d == b->src)
            continue;
        if (cov_rng_uniform(&b->rng) < b->f.loss)
            continue;
        int copies = cov_rng_uniform(&b->rng) < b->f.dup ? 2 : 1;
        for (int k = 0; k < copies; k++) {
            int64_t delay = b->f.latency_us;
            if (b->f.delay_max_us > 0)
                delay += (int64_t)cov_rng_below(&b->rng, (uint32_t)b->f.delay_max_us + 1);
            enqueue(b, d, channel, rb->data, len, b->now + delay);
        }
        if (b->f.garbage > 0 && cov_rng_uniform(&b->rng) < b->f.garbage && len > 0 &&
            len + 64 <= MSG_MAX) {
            /* a plausible copy: bit flips, or a random tail */
            unsigned char g[MSG_MAX];
            int glen = len;
            memcpy(g, rb->data, (size_t)len);
            if (cov_rng_below(&b->rng, 2) == 0) {
                int flips = 1 + (int)cov_rng_below(&b->rng, 4);
                for (int k = 0; k < flips; k++)
                    g[cov_rng_below(&b->rng, (uint32_t)len)] ^=
                        (unsigned char)(1u << cov_rng_below(&b->rng, 8));
            } else {
                int keep = (int)cov_rng_below(&b->rng, (uint32_t)len);
                glen = keep + (int)cov_rng_below(&b->rng, 64);
                for (int k = keep; k < glen; k++)
                    g[k] = (unsigned char)cov_rng_next(&b->rng);
            }
            enqueue(b, d, channel, g, glen, b->now + b->f.latency_us);
            b->garbage_sent++;
        }
    }
}

static int muted(const world *W, int node)
{
    const faults *f = &W->B.f;
    int drone = node - 1;
    if (drone < 0)
        return 0;
    if (drone == f->absent_drone)
        return 1;
    return drone == f->mute_drone && f->mute_after_step >= 0 &&
           W->S.E.total > (uint64_t)f->mute_after_step;
}

static void deliver(world *W, const pending *p)
{
    if (muted(W, p->dst))
        return;
    if (p->dst == 0)
        cov_simnode_handle(&W->S, p->channel, p->data, p->len);
    else
        cov_dronenode_handle(&W->D[p->dst - 1], p->channel, p->data, p->len);
}

static int running(const world *W)
{
    if (W->S.rc == COV_NODE_RUNNING)
        return 1;
    for (int i = 0; i < W->nd; i++)
        if (!muted(W, i + 1) && W->D[i].rc == COV_NODE_RUNNING)
            return 1;
    return 0;
}

static void restart(world *W, int node)
{
    bus *b = &W->B;
    cov_error e;
    /* the process dies with its socket: a new handle, a fresh node */
    if (node == 0)
        cov_simnode_fini(&W->S);
    else
        cov_dronenode_fini(&W->D[node - 1]);
    lcm_destroy(b->lcm[node]);
    b->lcm[node] = lcm_create("memq://");
    assert_non_null(b->lcm[node]);
    assert_non_null(lcm_subscribe(b->lcm[node], ".*", on_publish, b));
    W->o[node].rejoin = 1;
    int rc = node == 0 ? cov_simnode_init(&W->S, &W->c, &W->o[0], b->lcm[0], b->now, &e)
                       : cov_dronenode_init(&W->D[node - 1], &W->c, &W->o[node],
                                            b->lcm[node], b->now, &e);
    if (rc)
        fail_msg("%s", e.msg);
}

/* Polls, drains and delivers until every live node has an outcome, or the
 * simulated deadline. */
static void run(world *W, int64_t deadline_us)
{
    bus *b = &W->B;
    while (running(W) && b->now < deadline_us) {
        if (W->S.E.total > b->max_total)
            b->max_total = W->S.E.total;
        while (b->kills_done < b->f.nkill && b->max_total >= b->f.kill_at[b->kills_done])
            restart(W, b->f.kill_who[b->kills_done++]);
        for (int k = 0; k < b->nodes; k++) {
            if (muted(W, k))
                continue;
            if (k == 0)
                cov_simnode_poll(&W->S, b->now);
            else
                cov_dronenode_poll(&W->D[k - 1], b->now);
        }
        int moved = 1;
        while (moved) {
            moved = 0;
            for (int k = 0; k < b->nodes; k++) {
                b->src = k;
                while (lcm_handle_timeout(b->lcm[k], 0) > 0)
                    moved = 1;
            }
            /* deliveries that are due, in the order they were sent */
            int w = 0;
            for (int r = 0; r < b->nq; r++) {
                if (b->q[r].at <= b->now) {
                    pending p = b->q[r];
                    deliver(W, &p);
                    free(p.data);
                    moved = 1;
                } else {
                    b->q[w++] = b->q[r];
                }
            }
            b->nq = w;
        }
        /* the clock moves when the bus is quiet: to the next delivery, or
         * by a poll period */
        int64_t next = b->now + 250;
        for (int r = 0; r < b->nq; r++)
            if (b->q[r].at < next)
                next = b->q[r].at;
        b->now = next;
    }
}

/* set by a test for the next setup_world: method = improved with Watkins's
 * trace (improved.lambda) */
static const char *with_lambda;
/* set by a test for the next setup_world: a team that changes, the
 * experiment experiments/EXP.ini with its change at half the episodes */
static const char *team_exp;

static void setup_world(world *W, const faults *f, int episodes, const char *reward)
{
    memset(W, 0, sizeof *W);
    cov_overrides ov;
    memset(&ov, 0, sizeof ov);
    cov_error e;
    char eps[16], half[16], path[256];
    snprintf(eps, sizeof eps, "%d", episodes);
    snprintf(half, sizeof half, "%d", episodes / 2);
    assert_int_equal(cov_overrides_add(&ov, "experiment.episodes", eps, &e), 0);
    assert_int_equal(cov_overrides_add(&ov, "change.episode", team_exp ? half : "6", &e), 0);
    assert_int_equal(cov_overrides_add(&ov, "learning.reward", reward, &e), 0);
    if (team_exp)
        assert_int_equal(cov_overrides_add(&ov, "evaluation.every", "4", &e), 0);
    if (with_lambda) {
        assert_int_equal(cov_overrides_add(&ov, "learning.method", "improved", &e), 0);
        assert_int_equal(cov_overrides_add(&ov, "improved.lambda", with_lambda, &e), 0);
    }
    snprintf(path, sizeof path, "%s/experiments/%s.ini", COV_SOURCE_DIR,
             team_exp ? team_exp : "exp2-foi");
    if (cov_config_load(&W->c, path, &ov, &e))
        fail_msg("%s", e.msg);
    W->nd = W->c.phase[1].drones > W->c.drones ? W->c.phase[1].drones : W->c.drones;
    W->B.nodes = 1 + W->nd;
    snprintf(W->dir, sizeof W->dir, "/tmp/covtest-node-XXXXXX");
    assert_non_null(mkdtemp(W->dir));
    bus *b = &W->B;
    b->f = *f;
    cov_rng_seed(&b->rng, 99, 5);
    b->q = malloc(PENDING_MAX * sizeof *b->q);
    assert_non_null(b->q);
    for (int k = 0; k < b->nodes; k++) {
        b->lcm[k] = lcm_create("memq://");
        assert_non_null(b->lcm[k]);
        assert_non_null(lcm_subscribe(b->lcm[k], ".*", on_publish, b));
        cov_node_default_opts(&W->o[k]);
        W->o[k].run_id = 4242;
        W->o[k].quiet = 1;
        W->o[k].fail_s = 5.0;
        W->o[k].start_s = 2.0;
        W->o[k].warn_s = 1.0;
    }
    if (cov_simnode_init(&W->S, &W->c, &W->o[0], b->lcm[0], 0, &e))
        fail_msg("%s", e.msg);
    for (int i = 0; i < W->nd; i++) {
        snprintf(W->ckpt[i], sizeof W->ckpt[i], "%s/drone%d.ckpt", W->dir, i);
        W->o[i + 1].id = i;
        W->o[i + 1].ckpt = W->ckpt[i];
        W->o[i + 1].checkpoint_every = 0;
        if (cov_dronenode_init(&W->D[i], &W->c, &W->o[i + 1], b->lcm[i + 1], 0, &e))
            fail_msg("%s", e.msg);
    }
}

static void teardown_world(world *W)
{
    cov_simnode_fini(&W->S);
    for (int i = 0; i < W->nd; i++)
        cov_dronenode_fini(&W->D[i]);
    for (int k = 0; k < W->B.nodes; k++)
        lcm_destroy(W->B.lcm[k]);
    for (int k = 0; k < W->B.nlog; k++)
        free(W->B.log[k].data);
    free(W->B.log);
    for (int k = 0; k < W->B.nq; k++)
        free(W->B.q[k].data);
    free(W->B.q);
    char cmd[256];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", W->dir);
    assert_int_equal(system(cmd), 0);
}

static unsigned char *slurp(const char *path, long *len)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    fseek(f, 0, SEEK_END);
    *len = ftell(f);
    fseek(f, 0, SEEK_SET);
    unsigned char *d = malloc((size_t)*len + 1);
    if (d && fread(d, 1, (size_t)*len, f) != (size_t)*len) {
        free(d);
        d = NULL;
    }
    fclose(f);
    return d;
}

/* 1 if summary k repeats an earlier one byte for byte (a node that
 * restarted may publish a summary again; readers keep one) */
static int repeated(const bus *b, int k)
{
    for (int q = 0; q < k; q++) {
        if (!strcmp(b->log[q].channel, b->log[k].channel) && b->log[q].len == b->log[k].len &&
            !memcmp(b->log[q].data, b->log[k].data, (size_t)b->log[k].len))
            return 1;
    }
    return 0;
}

/* covtrain on the same configuration: its episode and evaluation messages
 * and its checkpoint must be the nodes', byte for byte. */
static void assert_equals_covtrain(world *W)
{
    cov_train_opts o;
    memset(&o, 0, sizeof o);
    char ref[160];
    snprintf(ref, sizeof ref, "%s/ref", W->dir);
    o.out_dir = ref;
    o.quiet = 1;
    o.run_id = W->o[0].run_id; /* the nodes' summaries carry their run id */
    cov_train_result res;
    cov_error e;
    if (cov_train(&W->c, &o, &res, &e))
        fail_msg("%s", e.msg);
    char path[200];
    snprintf(path, sizeof path, "%s/log.lcm", ref);
    /* per channel, in order (drone 0's evaluation may overtake the
     * simulator's summary of the same episode on the network) */
    static const char *const chans[2] = {"COV_EPISODE", "COV_EVAL"};
    int total = 0;
    for (int c = 0; c < 2; c++) {
        lcm_eventlog_t *l = lcm_eventlog_create(path, "r");
        assert_non_null(l);
        int k = 0, mine = 0;
        lcm_eventlog_event_t *ev;
        while ((ev = lcm_eventlog_read_next_event(l)) != NULL) {
            if (!strcmp(ev->channel, chans[c])) {
                while (k < W->B.nlog && (strcmp(W->B.log[k].channel, chans[c]) ||
                                         repeated(&W->B, k)))
                    k++;
                if (k >= W->B.nlog)
                    fail_msg("the nodes published fewer %s than covtrain", chans[c]);
                const recorded *r = &W->B.log[k++];
                if (r->len != ev->datalen || memcmp(r->data, ev->data, (size_t)r->len))
                    fail_msg("%s number %d differs from covtrain's", chans[c], mine);
                mine++;
            }
            lcm_eventlog_free_event(ev);
        }
        lcm_eventlog_destroy(l);
        total += mine;
    }
    int distinct = 0;
    for (int q = 0; q < W->B.nlog; q++)
        distinct += !repeated(&W->B, q);
    assert_int_equal(total, distinct);
    /* every episode, and every evaluation (the last one after the last episode) */
    assert_int_equal(total, W->c.episodes + cov_evals_before(&W->c, W->c.episodes) + 1);
    snprintf(path, sizeof path, "%s/theta.ckpt", ref);
    long la, lb;
    unsigned char *a = slurp(path, &la);
    assert_non_null(a);
    /* every drone of the last episode's team */
    for (int i = 0; i < cov_config_drones_at(&W->c, W->c.episodes); i++) {
        unsigned char *b = slurp(W->ckpt[i], &lb);
        assert_non_null(b);
        assert_int_equal(la, lb);
        assert_memory_equal(a, b, (size_t)la);
        free(b);
    }
    free(a);
}

/* 50 us a hop: a step takes simulated time, as on a real network */
static const faults CLEAN = {0, 0, 50, 0, 0, -1, -1, -1, 0, {0}, {0}};

static void test_clean_equals_covtrain(void **state)
{
    (void)state;
    static world W;
    setup_world(&W, &CLEAN, 12, "global");
    run(&W, 600LL * 1000000);
    assert_int_equal(W.S.rc, 0);
    assert_int_equal(W.D[0].rc, 0);
    assert_int_equal(W.D[1].rc, 0);
    assert_int_equal(W.S.node.resent, 0);
    assert_equals_covtrain(&W);
    teardown_world(&W);
}

static void test_loss_duplicates_reordering(void **state)
{
    (void)state;
    static world W;
    faults f = CLEAN;
    f.loss = 0.2;
    f.dup = 0.1;
    f.delay_max_us = 3000; /* more than the 2 ms retransmission period */
    setup_world(&W, &f, 12, "shaped");
    run(&W, 3600LL * 1000000);
    assert_int_equal(W.S.rc, 0);
    assert_int_equal(W.D[0].rc, 0);
    assert_int_equal(W.D[1].rc, 0);
    assert_true(W.S.node.resent > 0);
    assert_true(W.D[0].node.resent + W.D[1].node.resent > 0);
    assert_equals_covtrain(&W);
    teardown_world(&W);
}

static void test_malformed_messages_change_nothing(void **state)
{
    (void)state;
    static world W;
    faults f = CLEAN;
    f.garbage = 0.5;
    setup_world(&W, &f, 12, "global");
    run(&W, 600LL * 1000000);
    assert_int_equal(W.S.rc, 0);
    assert_int_equal(W.D[0].rc, 0);
    assert_int_equal(W.D[1].rc, 0);
    assert_true(W.B.garbage_sent > 1000);
    assert_true(W.S.node.ignored > 0);
    assert_true(W.D[0].node.ignored > 0 && W.D[1].node.ignored > 0);
    assert_equals_covtrain(&W);
    teardown_world(&W);
}

static void test_silent_drone_fails_after_timeout(void **state)
{
    (void)state;
    static world W;
    faults f = CLEAN;
    f.mute_drone = 1;
    f.mute_after_step = 300;
    setup_world(&W, &f, 12, "global");
    run(&W, 60LL * 1000000);
    assert_int_equal(W.S.rc, 1);
    assert_true(W.S.warned[1]);
    assert_false(W.S.warned[0]);
    /* it gave up after the fail timeout of simulated time, not before */
    assert_true(W.S.t_over - W.S.wait_t0 >= (int64_t)(W.o[0].fail_s * 1e6));
    assert_true(W.S.t_over - W.S.wait_t0 < (int64_t)(W.o[0].fail_s * 1e6) + 100000);
    assert_int_equal(W.S.E.ep, 0);
    assert_int_equal(W.S.E.t, 301);
    teardown_world(&W);
}

static void test_absent_drone_never_starts(void **state)
{
    (void)state;
    static world W;
    faults f = CLEAN;
    f.absent_drone = 1;
    setup_world(&W, &f, 12, "global");
    run(&W, 60LL * 1000000);
    assert_int_equal(W.S.rc, 1);
    assert_int_equal(W.S.phase, COV_SIM_OVER);
    assert_int_equal(W.S.E.total, 0);
    assert_true(W.S.started[0]);
    assert_false(W.S.started[1]);
    assert_true(W.B.now >= (int64_t)(W.o[0].start_s * 1e6));
    teardown_world(&W);
}

/* A heartbeat of another run's simulator, of the given age. */
static int foreign_heartbeat(unsigned char *buf, int cap, int64_t run, int64_t age_us)
{
    cov_heartbeat_t m;
    memset(&m, 0, sizeof m);
    m.sender = -1;
    m.run = run;
    m.utime = age_us;
    m.status = (char *)"waiting for drones";
    int len = cov_heartbeat_t_encode(buf, 0, cap, &m);
    cov_seal(buf, len);
    return len;
}

/* Another run's simulator that keeps publishing: t_first .. t_first + span,
 * every 100 ms, its age `older` us more than ours. */
static void hear_foreign(world *W, int64_t span_us, int64_t older_us)
{
    unsigned char buf[256];
    int64_t t_end = W->B.now + span_us;
    while (W->B.now <= t_end && W->S.rc == COV_NODE_RUNNING) {
        int64_t age = W->B.now - W->S.node.t0_us + older_us;
        int len = foreign_heartbeat(buf, sizeof buf, 777, age);
        cov_simnode_handle(&W->S, "COV_HEARTBEAT", buf, len);
        run(W, W->B.now + 100000);
    }
}

static void test_younger_run_refuses_older_goes_on(void **state)
{
    (void)state;
    static world W;
    /* another run older by 3 s: this one stops with exit status 2 */
    setup_world(&W, &CLEAN, 12, "global");
    run(&W, 1);
    hear_foreign(&W, 1000000, 3000000);
    assert_int_equal(W.S.rc, 2);
    assert_int_equal(W.S.foreign_run, 777);
    /* not before the other run was heard for half a second */
    assert_true(W.S.t_over - W.S.foreign_first_us >= COV_FOREIGN_US);
    teardown_world(&W);

    /* another run younger by 3 s: this run ignores it and equals covtrain */
    setup_world(&W, &CLEAN, 20, "global");
    W.S.node.t0_us -= 3000000; /* this simulator has been up for 3 s */
    run(&W, 1);
    hear_foreign(&W, 700000, -2900000);
    assert_int_equal(W.S.rc, COV_NODE_RUNNING); /* heard long enough, and went on */
    assert_true(W.S.foreign_last_us - W.S.foreign_first_us >= COV_FOREIGN_US);
    assert_true(W.S.node.ignored >= 6);
    run(&W, 600LL * 1000000);
    assert_int_equal(W.S.rc, 0);
    assert_equals_covtrain(&W);
    teardown_world(&W);
}

static void test_a_stray_packet_of_another_run_is_ignored(void **state)
{
    (void)state;
    static world W;
    setup_world(&W, &CLEAN, 12, "global");
    run(&W, 1);
    unsigned char buf[256];
    int len = foreign_heartbeat(buf, sizeof buf, 777, 99000000);
    cov_simnode_handle(&W.S, "COV_HEARTBEAT", buf, len);
    run(&W, 600LL * 1000000);
    assert_int_equal(W.S.rc, 0);
    assert_equals_covtrain(&W);
    teardown_world(&W);
}

static void test_hostile_lengths_are_refused_before_decoding(void **state)
{
    (void)state;
    static world W;
    setup_world(&W, &CLEAN, 12, "global");
    /* a heartbeat whose status length says 2 GB, an oversized state */
    cov_heartbeat_t m;
    memset(&m, 0, sizeof m);
    m.sender = 0;
    m.run = 4242;
    m.status = (char *)"done";
    unsigned char buf[256];
    int len = cov_heartbeat_t_encode(buf, 0, sizeof buf, &m);
    buf[44] = 0x7f;
    cov_seal(buf, len); /* a sender that means it */
    cov_simnode_handle(&W.S, "COV_HEARTBEAT", buf, len);
    assert_int_equal(W.S.node.ignored, 1);
    assert_false(W.S.finished[0]);
    unsigned char big[600];
    memset(big, 0xff, sizeof big);
    cov_dronenode_handle(&W.D[0], "COV_STATE", big, (int)sizeof big);
    cov_simnode_handle(&W.S, "COV_ACTION", big, 3);
    cov_simnode_handle(&W.S, "COV_DIGEST", big, W.S.digest_size);
    assert_int_equal(W.D[0].node.ignored, 1);
    assert_int_equal(W.S.node.ignored, 3);
    teardown_world(&W);
}

/* Runs a world set up with restarts f to its end: every restart happened,
 * every node ended well, the run equals covtrain. */
static void run_restarts(world *W, const faults *f)
{
    run(W, 3600LL * 1000000);
    if (W->B.kills_done != f->nkill)
        fail_msg("only %d of %d restarts happened", W->B.kills_done, f->nkill);
    assert_int_equal(W->S.rc, 0);
    assert_int_equal(W->D[0].rc, 0);
    assert_int_equal(W->D[1].rc, 0);
    assert_equals_covtrain(W);
    teardown_world(W);
}

/* Restarts at moments drawn from a seeded stream: which node, at which
 * env step; every run must still equal covtrain bit for bit. */
static void restarts(void **state, int sim, int drones, uint64_t seed, double loss)
{
    (void)state;
    static world W;
    faults f = CLEAN;
    f.loss = loss;
    cov_rng r;
    cov_rng_seed(&r, seed, 9);
    uint64_t at = 0;
    for (int k = 0; k < 6; k++) {
        at += 200 + cov_rng_below(&r, 1400);
        f.kill_at[f.nkill] = at;
        int who = sim && !drones ? 0 : !sim ? 1 + (int)cov_rng_below(&r, 2)
                                             : (int)cov_rng_below(&r, 3);
        f.kill_who[f.nkill++] = who;
    }
    setup_world(&W, &f, 20, "shaped");
    run_restarts(&W, &f);
}

static void test_drones_restart_and_rejoin(void **state)
{
    for (uint64_t seed = 1; seed <= 3; seed++)
        restarts(state, 0, 1, seed, 0.0);
}

static void test_simulator_restarts_and_recovers(void **state)
{
    for (uint64_t seed = 1; seed <= 3; seed++)
        restarts(state, 1, 0, seed, 0.0);
}

static void test_any_node_restarts_under_loss(void **state)
{
    for (uint64_t seed = 4; seed <= 6; seed++)
        restarts(state, 1, 1, seed, 0.1);
}

/* A drone that rejoins mid-episode cannot get the eligibility trace of
 * method = improved with lambda > 0 (it is not in the snapshot): it stops
 * with a message naming it, instead of learning other bits than its peers.
 * Killed at a step inside an episode; a kill that lands on an episode's
 * start may rejoin and must then equal covtrain. */
static void test_rejoin_mid_episode_with_a_trace_is_refused(void **state)
{
    (void)state;
    static world W;
    int refused = 0;
    for (uint64_t at = 301; at <= 901; at += 300) {
        faults f = CLEAN;
        f.kill_at[0] = at;
        f.kill_who[0] = 2; /* drone 1 */
        f.nkill = 1;
        with_lambda = "0.5";
        setup_world(&W, &f, 20, "global");
        with_lambda = NULL;
        run(&W, 3600LL * 1000000);
        assert_int_equal(W.B.kills_done, 1);
        if (W.D[1].rc == 1) {
            assert_non_null(strstr(W.D[1].err.msg, "eligibility trace"));
            refused++;
        } else {
            assert_int_equal(W.S.rc, 0);
            assert_equals_covtrain(&W);
        }
        teardown_world(&W);
    }
    assert_true(refused > 0);
}

/* method = improved with its map of the field (improved.view, the
 * default): the map lives in theta, so a drone that restarts and rejoins
 * gets it from a peer and a restarted simulator's drones keep theirs; the
 * field moves at episode 6. Restarts of every node, loss and garbage: the
 * run still equals covtrain bit for bit. */
static void test_improved_map_survives_restarts(void **state)
{
    (void)state;
    static world W;
    faults f = CLEAN;
    f.loss = 0.05;
    f.garbage = 0.2;
    static const uint64_t at[4] = {150, 700, 1300, 2100};
    static const int who[4] = {2, 0, 1, 2};
    for (int k = 0; k < 4; k++) {
        f.kill_at[f.nkill] = at[k];
        f.kill_who[f.nkill++] = who[k];
    }
    with_lambda = "0";
    setup_world(&W, &f, 16, "global");
    with_lambda = NULL;
    assert_int_equal(W.c.method, COV_METHOD_IMPROVED);
    assert_int_equal(W.c.imp_view, 1);
    run_restarts(&W, &f);
}

/* A state whose camera or images contradict the grid (a half-width wider
 * than the grid, a negative one, a field bit past the last cell) decodes
 * but is ignored and counted: never learned from. */
static void test_state_camera_is_range_checked(void **state)
{
    (void)state;
    static world W;
    setup_world(&W, &CLEAN, 12, "global");
    /* a valid first state of this run, as the simulator encodes it */
    const cov_world *w = W.S.E.P.world[0];
    int16_t x[2] = {0, 4}, y[2] = {0, 4}, z[2] = {1, 2}, half[COV_MAX_Z] = {0};
    double rw[2] = {0.0, 0.0};
    int64_t seen[COV_GROUND_WORDS] = {0};
    for (int k = 0; k < w->nz; k++)
        half[k] = (int16_t)w->half[k];
    cov_state_t m;
    memset(&m, 0, sizeof m);
    m.sender = -1;
    m.run = 4242;
    m.n_drones = 2;
    m.x = m.start_x = x;
    m.y = m.start_y = y;
    m.z = m.start_z = z;
    m.prev_joint = -1;
    m.reward = rw;
    m.starts_inc = 1;
    m.n_levels = (int16_t)w->nz;
    m.half = half;
    m.n_words = (int16_t)W.S.words;
    m.seen_foi = seen;
    m.seen = seen;
    unsigned char good[sizeof W.S.out];
    int len = cov_state_t_encode(good, 0, (int)sizeof good, &m);
    assert_int_equal(len, W.S.state_size);
    cov_seal(good, len);
    const int words = W.S.words, nz = W.c.nz;
    const int half_at = len - 4 - 16 * words - 2 - 2 * nz; /* half[0] */
    const int bits_at = len - 4 - 16 * words;              /* seen_foi[0], big-endian */
    const int all_at = len - 4 - 8 * words;                /* seen[0] */
    for (int k = 0; k < 5; k++) {
        unsigned char bad[sizeof W.S.out];
        memcpy(bad, good, (size_t)len);
        if (k == 0)
            bad[half_at + 2 * (nz - 1) + 1] = 99; /* half[nz-1] = 99 > 7 */
        else if (k == 1)
            bad[half_at + 2] = 0xff; /* half[1] < 0 */
        else if (k == 2)
            bad[bits_at + 8 * words - 8] |= 0x80; /* bit 63 of the last word: past 49 */
        else if (k == 3)
            bad[all_at + 8 * words - 8] |= 0x80; /* the same in the cells seen */
        else
            bad[bits_at + 8 * words - 1] |= 0x01; /* a field cell seen that is not seen */
        cov_seal(bad, len);
        const int64_t before = W.D[0].node.ignored;
        cov_dronenode_handle(&W.D[0], "COV_STATE", bad, len);
        assert_int_equal(W.D[0].node.ignored, before + 1);
        assert_int_equal(W.D[0].core.ep, 0);
        assert_int_equal(W.D[0].core.t, 0);
    }
    /* the good one is taken */
    const int64_t before = W.D[0].node.ignored;
    cov_dronenode_handle(&W.D[0], "COV_STATE", good, len);
    assert_int_equal(W.D[0].node.ignored, before);
    assert_int_equal(W.D[0].core.t, 1);
    teardown_world(&W);
}

/* The hot path's bus URLs: the main URL's address and options, its port +
 * offset (LCM's defaults filled in); not udpm: one bus; bad ports refused. */
static void test_hot_bus_urls(void **st)
{
    (void)st;
    char u[256];
    cov_error e;
    assert_int_equal(cov_lcm_bus_url(COV_DEFAULT_LCM_URL, COV_BUS_STATE, u, sizeof u, &e), 1);
    assert_string_equal(u, "udpm://239.255.76.67:7668?ttl=0&recv_buf_size=4194304");
    assert_int_equal(cov_lcm_bus_url(COV_DEFAULT_LCM_URL, COV_BUS_ACTION, u, sizeof u, &e), 1);
    assert_string_equal(u, "udpm://239.255.76.67:7669?ttl=0&recv_buf_size=4194304");
    assert_int_equal(cov_lcm_bus_url("udpm://239.255.76.68", 2, u, sizeof u, &e), 1);
    assert_string_equal(u, "udpm://239.255.76.68:7669");
    assert_int_equal(cov_lcm_bus_url("udpm://", 1, u, sizeof u, &e), 1);
    assert_string_equal(u, "udpm://239.255.76.67:7668");
    assert_int_equal(cov_lcm_bus_url("udpm://:7000?ttl=1", 2, u, sizeof u, &e), 1);
    assert_string_equal(u, "udpm://239.255.76.67:7002?ttl=1");
    assert_int_equal(cov_lcm_bus_url("memq://", 1, u, sizeof u, &e), 0);
    assert_int_equal(cov_lcm_bus_url("file:///tmp/x.lcm?mode=r", 1, u, sizeof u, &e), 0);
    assert_int_equal(cov_lcm_bus_url("udpm://1.2.3.4:65534", 2, u, sizeof u, &e), -1);
    assert_non_null(strstr(e.msg, "--one-bus"));
    static const char *const bad[] = {"udpm://1.2.3.4:x", "udpm://1.2.3.4:", "udpm://h:0",
                                      "udpm://h:70000?ttl=0", "udpm://h:12a"};
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        assert_int_equal(cov_lcm_bus_url(bad[k], 1, u, sizeof u, &e), -1);
        assert_non_null(strstr(e.msg, bad[k]));
    }
    char small[12];
    assert_int_equal(cov_lcm_bus_url(COV_DEFAULT_LCM_URL, 1, small, sizeof small, &e), -1);
    /* --one-bus, or a provider without ports: no hot buses are opened */
    cov_node_opts o;
    cov_node_default_opts(&o);
    o.lcm_url = "memq://";
    lcm_t *m, *sb, *ab;
    assert_int_equal(cov_lcm_open_buses(&o, &m, &sb, &ab, &e), 0);
    assert_non_null(m);
    assert_null(sb);
    assert_null(ab);
    lcm_destroy(m);
    o.lcm_url = "udpm://239.255.76.67:65535";
    assert_int_equal(cov_lcm_open_buses(&o, &m, &sb, &ab, &e), -1);
    assert_null(m);
}

/* [change] drones over the protocol: a drone joins (experiment 11, 2 -> 3:
 * the third drone process waits, then joins at the change with its
 * teammates' learning state) and one is lost (experiment 12, 3 -> 2: the
 * third process ends at the change), clean, under loss, and with a drone
 * killed and restarted on either side of the change: the episodes, the
 * evaluations and every final checkpoint are covtrain's, bit for bit. */
static void team_run(const char *exp, const faults *f, int expect_resent)
{
    static world W;
    team_exp = exp;
    setup_world(&W, f, 24, "global");
    team_exp = NULL;
    assert_true(cov_config_team_changes(&W.c));
    assert_int_equal(W.nd, 3);
    run(&W, 600LL * 1000000);
    assert_int_equal(W.S.rc, 0);
    for (int i = 0; i < W.nd; i++)
        assert_int_equal(W.D[i].rc, 0);
    if (expect_resent)
        assert_true(W.S.node.resent > 0);
    assert_equals_covtrain(&W);
    teardown_world(&W);
}

static void test_team_changes_equal_covtrain(void **state)
{
    (void)state;
#if !COV_IMPROVED_MAX
    skip();
#endif
    team_run("exp11-join", &CLEAN, 0);
    team_run("exp12-loss", &CLEAN, 0);
    faults f = CLEAN;
    f.loss = 0.1;
    f.dup = 0.05;
    f.delay_max_us = 300;
    team_run("exp11-join", &f, 1);
    team_run("exp12-loss", &f, 1);
}

static void test_team_changes_survive_restarts(void **state)
{
    (void)state;
#if !COV_IMPROVED_MAX
    skip();
#endif
    /* a drone of both teams killed before and after the change, the
     * joining one after it, the simulator across it */
    for (int x = 0; x < 2; x++) {
        const char *exp = x ? "exp12-loss" : "exp11-join";
        static world W;
        team_exp = exp;
        setup_world(&W, &CLEAN, 24, "global");
        team_exp = NULL;
        /* the run's env steps at the change: where to kill, from covtrain */
        cov_train_opts o;
        memset(&o, 0, sizeof o);
        char ref[200];
        snprintf(ref, sizeof ref, "%s/steps", W.dir);
        o.out_dir = ref;
        o.quiet = 1;
        o.run_id = W.o[0].run_id;
        W.c.episodes = 12; /* the episodes before the change */
        cov_train_result r;
        cov_error e;
        if (cov_train(&W.c, &o, &r, &e))
            fail_msg("%s", e.msg);
        W.c.episodes = 24;
        const uint64_t at = r.steps;
        teardown_world(&W);
        faults f = CLEAN;
        f.nkill = 4;
        f.kill_at[0] = at > 3 ? at - 3 : 0; /* drone 1, before the change */
        f.kill_who[0] = 2;
        f.kill_at[1] = at + 2; /* drone 1 again, after it */
        f.kill_who[1] = 2;
        f.kill_at[2] = at + 5; /* drone 2 (the new one, or the one that was lost) */
        f.kill_who[2] = 3;
        f.kill_at[3] = at + 8; /* the simulator */
        f.kill_who[3] = 0;
        team_exp = exp;
        setup_world(&W, &f, 24, "global");
        team_exp = NULL;
        run(&W, 600LL * 1000000);
        assert_int_equal(W.S.rc, 0);
        for (int i = 0; i < W.nd; i++)
            assert_int_equal(W.D[i].rc, 0);
        assert_equals_covtrain(&W);
        teardown_world(&W);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_hot_bus_urls),
        cmocka_unit_test(test_clean_equals_covtrain),
        cmocka_unit_test(test_team_changes_equal_covtrain),
        cmocka_unit_test(test_team_changes_survive_restarts),
        cmocka_unit_test(test_loss_duplicates_reordering),
        cmocka_unit_test(test_malformed_messages_change_nothing),
        cmocka_unit_test(test_silent_drone_fails_after_timeout),
        cmocka_unit_test(test_absent_drone_never_starts),
        cmocka_unit_test(test_younger_run_refuses_older_goes_on),
        cmocka_unit_test(test_a_stray_packet_of_another_run_is_ignored),
        cmocka_unit_test(test_improved_map_survives_restarts),
        cmocka_unit_test(test_state_camera_is_range_checked),
        cmocka_unit_test(test_hostile_lengths_are_refused_before_decoding),
        cmocka_unit_test(test_drones_restart_and_rejoin),
        cmocka_unit_test(test_simulator_restarts_and_recovers),
        cmocka_unit_test(test_any_node_restarts_under_loss),
        cmocka_unit_test(test_rejoin_mid_episode_with_a_trace_is_refused),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

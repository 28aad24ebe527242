/* The nodes' authentication layer (host/node/lcmnode.c) over LCM's memq://
 * provider: what a node publishes with a key is signed; what it receives
 * reaches its handler only with a valid MAC and a newer stamp, without its
 * trailer; the rest is counted in rejected (a bad MAC also goes to the
 * unauthed hook); without a key nothing changes. And the simulator's watch
 * for another run's simulator: a heartbeat that fails the check counts only
 * in the run's first COV_FOREIGN_UNAUTH_US. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "cov/auth.h"
#include "cov/node.h"
#include "cov/seal.h"
#include "cov_heartbeat_t.h"

static const uint8_t KEY[COV_AUTH_KEY_SIZE] = {9, 8, 7, 6, 5, 4, 3, 2, 1, 0, 1, 2, 3, 4, 5, 6};

typedef struct got {
    int calls;
    int len;
    unsigned char data[512];
} got;

static void on_msg(const lcm_recv_buf_t *rb, const char *channel, void *user)
{
    (void)channel;
    got *g = user;
    g->calls++;
    g->len = (int)rb->data_size;
    if (rb->data_size <= sizeof g->data)
        memcpy(g->data, rb->data, rb->data_size);
}

static int unauthed_calls;
static void on_unauthed(void *user, const char *channel, const void *data, int len)
{
    (void)user;
    (void)channel;
    (void)data;
    (void)len;
    unauthed_calls++;
}

/* a node of drone `sender` on its own memq handle, with or without a key */
static void make_node(cov_node *n, lcm_t *l, int sender, int keyed)
{
    cov_node_opts o;
    cov_node_default_opts(&o);
    if (keyed) {
        o.has_key = 1;
        memcpy(o.key, KEY, sizeof KEY);
    }
    cov_node_init(n, l, &o, "test", sender, 0);
}

static void drain(lcm_t *l)
{
    while (lcm_handle_timeout(l, 0) > 0)
        ;
}

static void test_signed_round_trip(void **state)
{
    (void)state;
    lcm_t *l = lcm_create("memq://");
    assert_non_null(l);
    static cov_node tx, rx;
    make_node(&tx, l, -1, 1);
    make_node(&rx, l, 0, 1);
    rx.quiet = 1;
    rx.unauthed = on_unauthed;
    unauthed_calls = 0;
    got g = {0};
    assert_int_equal(cov_node_subscribe(&rx, "COV_STATE", on_msg, &g), 0);
    /* a raw subscriber sees what goes on the network: the trailer */
    got raw = {0};
    lcm_subscription_t *rs = lcm_subscribe(l, "COV_STATE", on_msg, &raw);
    unsigned char msg[40];
    for (int k = 0; k < 40; k++)
        msg[k] = (unsigned char)(3 * k);
    cov_seal(msg, 40);
    assert_int_equal(cov_node_publish(&tx, "COV_STATE", msg, 40), 0);
    drain(l);
    assert_int_equal(raw.calls, 1);
    assert_int_equal(raw.len, 40 + COV_AUTH_TRAILER);
    assert_int_equal(g.calls, 1);
    assert_int_equal(g.len, 40); /* the handler: the message as encoded */
    assert_memory_equal(g.data, msg, 40);
    assert_int_equal(rx.rejected, 0);
    /* the same signed bytes again: a replay */
    unsigned char copy[40 + COV_AUTH_TRAILER];
    memcpy(copy, raw.data, sizeof copy);
    lcm_publish(l, "COV_STATE", copy, sizeof copy);
    drain(l);
    assert_int_equal(g.calls, 1);
    assert_int_equal(rx.rejected, 1);
    assert_int_equal(unauthed_calls, 0); /* a replay is not another run's */
    /* unsigned (the CRC right), tampered (the episode + 5, the CRC redone),
     * on another channel: rejected, each to the unauthed hook */
    lcm_publish(l, "COV_STATE", msg, 40);
    copy[16] += 5;
    cov_seal(copy, 40);
    lcm_publish(l, "COV_STATE", copy, sizeof copy);
    memcpy(copy, raw.data, sizeof copy);
    lcm_unsubscribe(l, rs);
    got other = {0};
    assert_int_equal(cov_node_subscribe(&rx, "COV_ACTION", on_msg, &other), 0);
    lcm_publish(l, "COV_ACTION", copy, sizeof copy);
    drain(l);
    assert_int_equal(g.calls, 1);
    assert_int_equal(other.calls, 0);
    assert_int_equal(rx.rejected, 4);
    assert_int_equal(unauthed_calls, 3);
    /* a newer message passes again */
    assert_int_equal(cov_node_publish(&tx, "COV_STATE", msg, 40), 0);
    drain(l);
    assert_int_equal(g.calls, 2);
    /* its heartbeat says how many it rejected */
    got hb = {0};
    lcm_subscribe(l, "COV_HEARTBEAT", on_msg, &hb);
    cov_node_heartbeat(&rx, 0, 0, "waiting for state", 1);
    drain(l);
    assert_int_equal(hb.calls, 1);
    cov_heartbeat_t m;
    assert_true(cov_heartbeat_t_decode(hb.data, 0, hb.len - COV_AUTH_TRAILER, &m) >= 0);
    assert_int_equal(m.rejected, 4);
    cov_heartbeat_t_decode_cleanup(&m);
    cov_node_fini(&rx);
    cov_node_fini(&tx);
    lcm_destroy(l);
}

static void test_without_a_key(void **state)
{
    (void)state;
    lcm_t *l = lcm_create("memq://");
    static cov_node tx, rx;
    make_node(&tx, l, -1, 0);
    make_node(&rx, l, 0, 0);
    got g = {0};
    assert_int_equal(cov_node_subscribe(&rx, "COV_STATE", on_msg, &g), 0);
    unsigned char msg[40] = {1, 2, 3};
    cov_seal(msg, 40);
    assert_int_equal(cov_node_publish(&tx, "COV_STATE", msg, 40), 0);
    assert_int_equal(cov_node_publish(&tx, "COV_STATE", msg, 40), 0);
    drain(l);
    assert_int_equal(g.calls, 2); /* as before: the protocol dedups by (episode, step) */
    assert_int_equal(g.len, 40);
    assert_int_equal(rx.rejected, 0);
    cov_node_fini(&rx);
    cov_node_fini(&tx);
    lcm_destroy(l);
}

/* A heartbeat of another run's simulator, of age 10 s (older than ours),
 * signed with another key. */
static int foreign_hb(unsigned char *buf, int cap)
{
    static cov_auth other;
    static const uint8_t okey[COV_AUTH_KEY_SIZE] = {1};
    cov_auth_init(&other, okey, 0);
    cov_heartbeat_t m;
    memset(&m, 0, sizeof m);
    m.sender = -1;
    m.run = 777;
    m.utime = 10000000;
    m.status = (char *)"waiting for drones";
    int len = cov_heartbeat_t_encode(buf, 0, cap, &m);
    cov_seal(buf, len);
    return cov_auth_sign(&other, "COV_HEARTBEAT", buf, len, cap, 1);
}

static void test_foreign_run_window(void **state)
{
    (void)state;
    cov_overrides ov;
    memset(&ov, 0, sizeof ov);
    static cov_config c;
    cov_error e;
    if (cov_config_load(&c, COV_SOURCE_DIR "/experiments/exp2-foi.ini", &ov, &e))
        fail_msg("%s", e.msg);
    for (int late = 0; late < 2; late++) {
        lcm_t *l = lcm_create("memq://");
        cov_node_opts o;
        cov_node_default_opts(&o);
        o.has_key = 1;
        o.quiet = 1;
        memcpy(o.key, KEY, sizeof KEY);
        o.run_id = 5;
        cov_simnode *S = calloc(1, sizeof *S);
        assert_non_null(S);
        assert_int_equal(cov_simnode_init(S, &c, &o, l, 0, &e), 0);
        /* early (the run's first seconds) or late (after COV_FOREIGN_UNAUTH_US) */
        int64_t t = late ? COV_FOREIGN_UNAUTH_US + 1000000 : 100000;
        unsigned char buf[256];
        for (int k = 0; k < 8; k++, t += 100000) {
            cov_simnode_poll(S, t);
            int len = foreign_hb(buf, sizeof buf);
            lcm_publish(l, "COV_HEARTBEAT", buf, (unsigned)len);
            drain(l);
        }
        cov_simnode_poll(S, t);
        assert_true(S->node.rejected >= 8);
        if (late) {
            /* a heartbeat that fails the check cannot stop a run under way */
            assert_int_equal(S->foreign, 0);
            assert_int_equal(S->rc, COV_NODE_RUNNING);
        } else {
            /* another (older) run's simulator on the network: this one refuses */
            assert_int_equal(S->foreign_run, 777);
            assert_int_equal(S->rc, 2);
        }
        cov_simnode_fini(S);
        free(S);
        lcm_destroy(l);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_signed_round_trip),
        cmocka_unit_test(test_without_a_key),
        cmocka_unit_test(test_foreign_run_window),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

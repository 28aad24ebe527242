/* The drone node (covagent): one drone's agent core behind LCM. For each
 * state: the transition that led to it is learned on every copy of theta
 * from the rewards the state carries (cov_agent_learn: the same errors every
 * drone computes, with no TD message), then the joint action is computed
 * and the drone's own component published. At the end of an episode: the
 * digest of every copy, drone 0's greedy evaluation, checkpoints. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cov/node.h"
#include "cov/wire.h"
#include "cov_action_t.h"
#include "cov_digest_t.h"
#include "cov_heartbeat_t.h"
#include "cov_recover_t.h"
#include "cov_state_t.h"
#include "cov_theta_t.h"

static void finish(cov_dronenode *D, int rc)
{
    if (D->rc == COV_NODE_RUNNING)
        D->rc = rc;
    D->phase = COV_DRONE_OVER;
}

static void fatal(cov_dronenode *D)
{
    fprintf(stderr, "%s: error: %s\n", D->node.name, D->err.msg);
    finish(D, 1);
}

static int64_t utime_now(const cov_dronenode *D)
{
    return (int64_t)D->ag->steps * COV_UTIME_PER_STEP;
}

/* The answer to the state of (ep, t), kept to be sent again on a repeat. */
static void answer(cov_dronenode *D, const char *channel, unsigned char *buf, int len)
{
    if (len <= 0 || len > (int)sizeof D->out)
        return;
    cov_wire_seal((unsigned char *)buf, len);
    snprintf(D->out_ch, sizeof D->out_ch, "%s", channel);
    memcpy(D->out, buf, (size_t)len);
    D->outlen = len;
    D->ans_ep = D->ep;
    D->ans_t = D->t;
    cov_node_publish(&D->node, channel, buf, len);
}

/* The learning state before the decision at (ep, t): what a peer that
 * rejoins continues from (theta does not change until the next state). */
static void take_snapshot(cov_dronenode *D)
{
    cov_agent_get_learning(D->ag, &D->snap);
    D->snap_ep = D->ep;
    D->snap_t = D->t;
}

static void decide_and_publish(cov_dronenode *D, const cov_state *s)
{
    cov_agent *a = D->ag;
    take_snapshot(D);
    cov_decision d;
    double eps = cov_agent_epsilon(a);
    cov_agent_decide(a, s, eps, &a->shared, &d);
    uint8_t act[COV_MAX_DRONES];
    cov_joint_decode(D->n, d.joint, act);
    cov_action_t m;
    memset(&m, 0, sizeof m);
    m.utime = utime_now(D);
    m.episode = D->ep;
    m.step = D->t;
    m.sender = D->id;
    m.seq = D->seq_action++;
    m.run = D->node.run;
    m.action = (int8_t)act[D->id];
    m.joint = d.joint;
    m.epsilon = eps;
    m.explored = (int8_t)d.explored;
    m.used_lp = (int8_t)d.used_lp;
    m.lp_status = (int8_t)d.lp_status;
    unsigned char buf[256];
    answer(D, "COV_ACTION", buf, cov_action_t_encode(buf, 0, sizeof buf, &m));
    D->s_prev = *s;
    D->a_prev = d.joint;
}

static int emit_sink(void *ctx, const char *channel, int64_t utime, const void *data, int len,
                     cov_error *e)
{
    (void)utime;
    if (cov_node_publish(ctx, channel, data, len) != 0) {
        cov_error_set(e, "lcm_publish on %s failed", channel);
        return -1;
    }
    return 0;
}

static int save_agent(cov_dronenode *D, const cov_agent *a, int episodes_done)
{
    if (!D->o->ckpt)
        return 0;
    cov_rng starts;
    cov_starts_after(D->c, &D->P, episodes_done, &starts);
    if (cov_save_agent_ckpt(D->o->ckpt, D->c, a, episodes_done, &starts, D->c->seed, &D->err))
        return -1;
    D->saved_ep = episodes_done;
    return 0;
}

static int save_ckpt(cov_dronenode *D, int episodes_done)
{
    return save_agent(D, D->ag, episodes_done);
}

int cov_dronenode_save_boundary(cov_dronenode *D)
{
    if (!D->bound || D->bound_ep <= D->saved_ep || D->phase == COV_DRONE_JOIN)
        return 0;
    return save_agent(D, D->bound, D->bound_ep);
}

/* The learning state at an episode boundary, for the checkpoint a stop writes. */
static void keep_boundary(cov_dronenode *D)
{
    if (!D->bound)
        return;
    cov_agent_learning l;
    cov_agent_get_learning(D->ag, &l);
    const cov_real *th[COV_MAX_DRONES] = {0};
    for (int j = 0; j < D->n; j++)
        th[j] = cov_agent_theta(D->ag, j);
    if (cov_agent_restore(D->bound, &l, th) == COV_AGENT_OK)
        D->bound_ep = D->ep;
}

/* The end of episode D->ep: digest, drone 0's evaluation, checkpoints. */
static void end_episode(cov_dronenode *D)
{
    const cov_config *c = D->c;
    take_snapshot(D);
    int64_t dg[COV_MAX_DRONES];
    for (int j = 0; j < D->n; j++)
        dg[j] = (int64_t)cov_agent_digest(D->ag, j);
    cov_digest_t m;
    memset(&m, 0, sizeof m);
    m.utime = utime_now(D);
    m.episode = D->ep;
    m.step = D->t;
    m.sender = D->id;
    m.seq = D->seq_digest++;
    m.run = D->node.run;
    m.total_steps = (int64_t)D->ag->steps;
    m.n_drones = (int8_t)D->n;
    m.digest = dg;
    unsigned char buf[256];
    answer(D, "COV_DIGEST", buf, cov_digest_t_encode(buf, 0, sizeof buf, &m));

    int done_eps = D->ep + 1;
    int ph = cov_config_phase_at(c, D->ep);
    if (D->id == 0 && cov_eval_due(c, done_eps)) {
        cov_eval_result r;
        cov_sink k = {emit_sink, &D->node, D->node.run};
        if (cov_evaluate(c, D->ag, D->P.world[ph], &D->P.opt[ph], &r, &D->err) ||
            cov_emit_eval(&k, c, ph, D->P.world[ph], done_eps, D->ag->steps, D->seq_eval++, &r,
                          &D->err)) {
            fatal(D);
            return;
        }
    }
    cov_agent_end_episode(D->ag); /* the improved method's epsilon counts episodes */
    D->ep++;
    D->t = 0;
}

/* The first state of episode D->ep: the simulator has published the summary
 * of the one before (it does so before this state), so the checkpoint of
 * this boundary, periodic or when stopped, never holds an episode the log
 * might lack. */
static int episode_starts(cov_dronenode *D)
{
    const int done_eps = D->ep;
    if (D->o->checkpoint_every > 0 && done_eps > 0 && done_eps % D->o->checkpoint_every == 0 &&
        done_eps < D->c->episodes && D->saved_ep < done_eps && save_ckpt(D, done_eps)) {
        fatal(D);
        return -1;
    }
    keep_boundary(D);
    return 0;
}

/* Copy j of theta on COV_THETA in parts: the end-of-run snapshot
 * (purpose 0, for_drone -1), or the learning state for drone `to` that
 * rejoins (purpose 1, with the snapshot's position and learning state). */
static void publish_theta_copy(cov_dronenode *D, int j, int purpose, int to)
{
    int total = cov_agent_theta_len(D->ag);
    int parts = (total + COV_THETA_PART - 1) / COV_THETA_PART;
    double *vals = malloc(COV_THETA_PART * sizeof *vals);
    unsigned char *buf = malloc((size_t)cov_wire_theta_size(COV_THETA_PART));
    const cov_real *th = cov_agent_theta(D->ag, j);
    for (int p = 0; vals && buf && p < parts; p++) {
        int off = p * COV_THETA_PART;
        int cnt = total - off < COV_THETA_PART ? total - off : COV_THETA_PART;
        for (int k = 0; k < cnt; k++)
            vals[k] = (double)th[off + k];
        cov_theta_t m;
        memset(&m, 0, sizeof m);
        m.utime = utime_now(D);
        m.episode = purpose ? D->snap_ep : D->c->episodes;
        m.step = purpose ? D->snap_t : 0;
        m.sender = D->id;
        m.seq = D->seq_theta++;
        m.run = D->node.run;
        m.purpose = (int8_t)purpose;
        m.for_drone = purpose ? to : -1;
        m.steps = (int64_t)D->snap.steps;
        m.rng_state = (int64_t)D->snap.shared.state;
        m.rng_inc = (int64_t)D->snap.shared.inc;
        m.lp_solves = (int32_t)D->snap.lp_solves;
        m.lp_failures = (int32_t)D->snap.lp_failures;
        m.learn_episodes = (int64_t)D->snap.episodes;
        m.drone = j;
        m.digest = (int64_t)cov_agent_digest(D->ag, j);
        m.total = total;
        m.part = p;
        m.parts = parts;
        m.offset = off;
        m.count = cnt;
        m.values = vals;
        int len = cov_theta_t_encode(buf, 0, cov_wire_theta_size(COV_THETA_PART), &m);
        if (len > 0) {
            cov_wire_seal(buf, len);
            cov_node_publish(&D->node, "COV_THETA", buf, len);
        }
    }
    free(vals);
    free(buf);
}

static void publish_theta(cov_dronenode *D)
{
    publish_theta_copy(D, D->id, 0, -1);
}

/* Drone j announced that it rejoins: the lowest live drone id sends it every
 * copy with the learning state (at most every 50 ms). */
static void maybe_serve(cov_dronenode *D, int j)
{
    if ((D->phase != COV_DRONE_RUN && D->phase != COV_DRONE_END) || j == D->id)
        return;
    const int64_t now = D->node.now_us;
    for (int i = 0; i < D->n; i++) {
        if (i == j)
            continue;
        int live = i == D->id || (D->peer_seen[i] >= 0 && now - D->peer_seen[i] < 1000000 &&
                                  !D->peer_joining[i]);
        if (!live)
            continue;
        if (i != D->id)
            return; /* a lower id serves */
        break;
    }
    if (D->served_at[j] >= 0 && now - D->served_at[j] < 50000)
        return;
    D->served_at[j] = now;
    for (int k = 0; k < D->n; k++)
        publish_theta_copy(D, k, 1, j);
    if (!D->node.quiet)
        fprintf(stderr, "%s: sent drone %d the learning state at episode %d step %d\n",
                D->node.name, j, D->snap_ep, D->snap_t);
}

/* A restarted simulator asks for the last state: this drone's, as received. */
static void send_recover(cov_dronenode *D)
{
    const int64_t now = D->node.now_us;
    if (D->recover_sent >= 0 && now - D->recover_sent < 50000)
        return;
    D->recover_sent = now;
    cov_recover_t m;
    memset(&m, 0, sizeof m);
    m.utime = utime_now(D);
    m.episode = D->last_len ? D->last_ep : -1;
    m.step = D->last_len ? D->last_t : -1;
    m.sender = D->id;
    m.run = D->node.run;
    m.len = (int16_t)D->last_len;
    m.state = D->last_state;
    unsigned char buf[COV_WIRE_RECOVER_MAX + 64];
    int len = cov_recover_t_encode(buf, 0, (int)sizeof buf, &m);
    if (len > 0) {
        cov_wire_seal(buf, len);
        cov_node_publish(&D->node, "COV_RECOVER", buf, len);
    }
}

static void on_heartbeat(cov_dronenode *D, const void *data, int len)
{
    cov_heartbeat_t m;
    if (!cov_wire_heartbeat_ok(data, len) || cov_heartbeat_t_decode(data, 0, len, &m) < 0) {
        D->node.ignored++;
        return;
    }
    int i = m.sender;
    if (m.run == D->node.run) {
        if (i >= 0 && i < D->n && i != D->id) {
            D->peer_seen[i] = D->node.now_us;
            D->peer_joining[i] = !strcmp(m.status, "joining");
            if (D->peer_joining[i])
                maybe_serve(D, i);
        } else if (i == -1 && !strcmp(m.status, "recovering") && D->phase != COV_DRONE_JOIN) {
            send_recover(D);
        }
    }
    cov_heartbeat_t_decode_cleanup(&m);
}

static void reset_stage(cov_dronenode *D)
{
    memset(D->got, 0, (size_t)D->n * (size_t)D->parts);
    D->key_sender = -1;
}

/* Asks the peers for the learning state (heartbeats "joining" from poll). */
static int start_join(cov_dronenode *D)
{
    if (!D->stage)
        D->stage = malloc((size_t)D->n * (size_t)cov_agent_theta_len(D->ag) * sizeof(cov_real));
    if (!D->got)
        D->got = calloc((size_t)D->n * (size_t)D->parts, 1);
    if (!D->stage || !D->got) {
        cov_error_set(&D->err, "out of memory");
        fatal(D);
        return -1;
    }
    reset_stage(D);
    D->phase = COV_DRONE_JOIN;
    D->join_t0 = D->node.now_us;
    D->node.hb_sent = 0; /* announce it now */
    return 0;
}

/* Joining: one part of one copy of the learning state a peer sends. */
static void on_theta(cov_dronenode *D, const void *data, int len)
{
    if (D->phase != COV_DRONE_JOIN)
        return;
    /* the count field precedes the values: check it against the size before
     * the decoder allocates from it */
    const int base = cov_wire_theta_size(0);
    if (len < base || (len - base) % 8 != 0 || (len - base) / 8 > COV_THETA_PART ||
        !cov_wire_sealed(data, len)) {
        D->node.ignored++;
        return;
    }
    int count = (len - base) / 8;
    const unsigned char *cb = (const unsigned char *)data + len - 4 - 8 * count - 4;
    int32_t declared = (int32_t)(((uint32_t)cb[0] << 24) | ((uint32_t)cb[1] << 16) |
                                 ((uint32_t)cb[2] << 8) | cb[3]);
    cov_theta_t m;
    if (declared != count || cov_theta_t_decode(data, 0, len, &m) < 0) {
        D->node.ignored++;
        return;
    }
    const int total = cov_agent_theta_len(D->ag);
    int ok = m.run == D->node.run && m.purpose == 1 && m.for_drone == D->id &&
             m.sender >= 0 && m.sender < D->n && m.sender != D->id && m.drone >= 0 &&
             m.drone < D->n && m.total == total && m.parts == D->parts && m.part >= 0 &&
             m.part < m.parts && m.offset == m.part * COV_THETA_PART &&
             m.count == (total - m.offset < COV_THETA_PART ? total - m.offset : COV_THETA_PART) &&
             m.episode >= 0 && m.episode <= D->c->episodes && m.step >= 0 && m.steps >= 0 &&
             (m.rng_inc & 1) == 1;
    for (int k = 0; ok && k < m.count; k++)
        ok = isfinite(m.values[k]);
    if (!ok) {
        if (m.for_drone == D->id)
            D->node.ignored++;
        cov_theta_t_decode_cleanup(&m);
        return;
    }
    if (m.sender != D->key_sender || m.episode != D->key_ep || m.step != D->key_t ||
        m.steps != D->key_steps) {
        reset_stage(D); /* another snapshot: start again */
        D->key_sender = m.sender;
        D->key_ep = m.episode;
        D->key_t = m.step;
        D->key_steps = m.steps;
    }
    D->snap.steps = (uint64_t)m.steps;
    D->snap.shared.state = (uint64_t)m.rng_state;
    D->snap.shared.inc = (uint64_t)m.rng_inc;
    D->snap.lp_solves = (uint32_t)m.lp_solves;
    D->snap.lp_failures = (uint32_t)m.lp_failures;
    D->snap.episodes = m.learn_episodes >= 0 ? (uint64_t)m.learn_episodes : 0;
    cov_real *dst = D->stage + (size_t)m.drone * (size_t)total + (size_t)m.offset;
    for (int k = 0; k < m.count; k++)
        dst[k] = (cov_real)m.values[k];
    D->got[m.drone * D->parts + m.part] = 1;
    uint64_t digest = (uint64_t)m.digest;
    int drone = m.drone;
    cov_theta_t_decode_cleanup(&m);
    /* a whole copy must have the digest its sender computed */
    int whole = 1;
    for (int p = 0; p < D->parts; p++)
        whole &= D->got[drone * D->parts + p];
    if (whole && cov_theta_digest(D->stage + (size_t)drone * (size_t)total, total) != digest) {
        reset_stage(D);
        D->node.ignored++;
        return;
    }
    for (int k = 0; k < D->n * D->parts; k++)
        if (!D->got[k])
            return;
    const cov_real *th[COV_MAX_DRONES] = {0};
    for (int j = 0; j < D->n; j++)
        th[j] = D->stage + (size_t)j * (size_t)total;
    if (cov_agent_restore(D->ag, &D->snap, th) != COV_AGENT_OK) {
        reset_stage(D);
        D->node.ignored++;
        return;
    }
    /* rejoined: the next state is (key_ep, key_t), its transition learned */
    D->ep = D->key_ep;
    D->t = D->key_t;
    D->learned_ep = D->key_ep;
    D->learned_t = D->key_t;
    D->snap_ep = D->key_ep;
    D->snap_t = D->key_t;
    D->ans_ep = D->ans_t = -1;
    D->seq_eval = cov_evals_before(D->c, D->ep);
    D->seq_digest = D->ep;
    D->seq_action = (int64_t)D->snap.steps;
    D->last_from_sim = D->node.now_us;
    D->phase = COV_DRONE_RUN;
    fprintf(stderr, "%s: rejoined at episode %d step %d with the learning state of drone %lld\n",
            D->node.name, D->ep, D->t, (long long)D->key_sender);
}

/* The run is over: the final checkpoint and a theta snapshot; then "done"
 * heartbeats from poll. */
static void end_run(cov_dronenode *D)
{
    if (save_ckpt(D, D->c->episodes)) {
        fatal(D);
        return;
    }
    publish_theta(D);
    D->phase = COV_DRONE_END;
    D->end_beats = 0;
    take_snapshot(D); /* a drone that rejoins now lands at the end */
}

static void on_state(cov_dronenode *D, const void *data, int len)
{
    cov_state_t m;
    if (!cov_wire_state_ok(data, len, D->n) || cov_state_t_decode(data, 0, len, &m) < 0) {
        D->node.ignored++;
        return;
    }
    const cov_config *c = D->c;
    int ok = m.run == D->node.run && m.sender == -1 && m.n_drones == D->n && m.episode >= 0 &&
             m.episode <= c->episodes && m.step >= 0 && m.total_steps >= 0 &&
             m.prev_joint >= -1 && m.prev_joint < cov_joint_count(D->n);
    cov_state s;
    memset(&s, 0, sizeof s);
    for (int i = 0; ok && i < D->n; i++) {
        ok = m.x[i] >= 0 && m.x[i] < c->nx && m.y[i] >= 0 && m.y[i] < c->ny && m.z[i] >= 1 &&
             m.z[i] < c->nz && isfinite(m.reward[i]);
        s.p[i].x = (uint8_t)m.x[i];
        s.p[i].y = (uint8_t)m.y[i];
        s.p[i].z = (uint8_t)m.z[i];
    }
    if (!ok) {
        D->node.ignored++;
        goto done;
    }
    D->last_from_sim = D->node.now_us;
    {   /* the latest state, for a simulator that restarts */
        int ep = m.done ? c->episodes : m.episode, t = m.done ? 0 : m.step;
        if (D->last_len == 0 || ep > D->last_ep || (ep == D->last_ep && t >= D->last_t)) {
            memcpy(D->last_state, data, (size_t)len);
            D->last_len = len;
            D->last_ep = ep;
            D->last_t = t;
        }
    }
    if (D->phase == COV_DRONE_JOIN)
        goto done;
    if (m.done) {
        /* the end of the run, once this drone has seen every episode */
        if (D->phase == COV_DRONE_RUN && D->ep == c->episodes && m.episode == c->episodes)
            end_run(D);
        else if (D->phase == COV_DRONE_RUN && m.episode == c->episodes)
            start_join(D); /* behind at the very end: join at the end */
        else if (D->phase != COV_DRONE_END)
            D->node.ignored++;
        goto done;
    }
    if (D->phase != COV_DRONE_RUN)
        goto done;
    if (m.episode == D->ans_ep && m.step == D->ans_t) {
        /* a repeat of the state answered last: the answer was lost */
        cov_node_publish(&D->node, D->out_ch, D->out, D->outlen);
        D->node.resent++;
        goto done;
    }
    if (m.episode > D->ep || (m.episode == D->ep && m.step > D->t)) {
        /* the run is past the state this drone expects: it fell behind (a
         * peer served it a learning state older than the simulator's) and
         * joins again */
        if (start_join(D) == 0)
            fprintf(stderr, "%s: the run is at episode %d step %d, this drone at episode %d "
                    "step %d: joining again\n", D->node.name, m.episode, m.step, D->ep, D->t);
        goto done;
    }
    if (m.episode != D->ep || m.step != D->t || (m.step == 0) != (m.prev_joint == -1))
        goto done; /* an older repeat */
    if (m.step == 0) {
        if (episode_starts(D))
            goto done;
        decide_and_publish(D, &s);
        D->t = 1;
        goto done;
    }
    if (m.episode == D->learned_ep && m.step == D->learned_t) {
        /* rejoined here: the peer's learning state holds this transition */
        D->learned_ep = D->learned_t = -1;
        if (m.terminal || m.truncated) {
            end_episode(D);
        } else {
            decide_and_publish(D, &s);
            D->t++;
        }
        goto done;
    }
    if (m.prev_joint != D->a_prev) {
        cov_error_set(&D->err, "episode %d step %d: the simulator applied joint action %d, "
                      "this drone computed %d", m.episode, m.step, m.prev_joint, D->a_prev);
        fatal(D);
        goto done;
    }
    /* every drone's TD error for (s_{t-1}, A_{t-1}, r, s_t), on every copy */
    double delta[COV_MAX_DRONES];
    cov_agent_learn(D->ag, &D->s_prev, D->a_prev, m.reward, &s, m.terminal, delta);
    if (cov_td_check(D->n, delta, m.episode, m.step, &D->err)) {
        fatal(D);
        goto done;
    }
    if (m.terminal || m.truncated) {
        end_episode(D);
    } else {
        decide_and_publish(D, &s);
        D->t++;
    }
done:
    cov_state_t_decode_cleanup(&m);
}

void cov_dronenode_handle(cov_dronenode *D, const char *channel, const void *data, int len)
{
    if (D->phase == COV_DRONE_OVER || !data || len <= 0)
        return;
    if (!strcmp(channel, "COV_STATE"))
        on_state(D, data, len);
    else if (!strcmp(channel, "COV_HEARTBEAT"))
        on_heartbeat(D, data, len);
    else if (!strcmp(channel, "COV_THETA"))
        on_theta(D, data, len);
}

static void on_lcm(const lcm_recv_buf_t *rb, const char *channel, void *user)
{
    cov_dronenode *D = user;
    if (cov_node_drop(&D->node))
        return;
    cov_dronenode_handle(D, channel, rb->data, (int)rb->data_size);
}

int cov_dronenode_init(cov_dronenode *D, const cov_config *c, const cov_node_opts *o,
                       lcm_t *lcm, int64_t now_us, cov_error *e)
{
    memset(D, 0, sizeof *D);
    D->c = c;
    D->o = o;
    D->n = c->drones;
    D->id = o->id;
    D->rc = COV_NODE_RUNNING;
    D->phase = COV_DRONE_RUN;
    D->ans_ep = D->ans_t = -1;
    D->learned_ep = D->learned_t = -1;
    D->last_from_sim = now_us;
    D->recover_sent = -1;
    D->key_sender = -1;
    D->join_t0 = now_us;
    for (int i = 0; i < COV_MAX_DRONES; i++) {
        D->peer_seen[i] = -1;
        D->served_at[i] = -1;
    }
    char name[32];
    snprintf(name, sizeof name, "covagent %d", o->id);
    cov_node_init(&D->node, lcm, o, name, o->id, now_us);
    D->state_size = cov_wire_state_size(D->n);
    if (o->id < 0 || o->id >= c->drones) {
        cov_error_set(e, "drone id %d: the configuration has %d drones", o->id, c->drones);
        return -1;
    }
    D->ag = calloc(1, sizeof(cov_agent));
    if (!D->ag) {
        cov_error_set(e, "out of memory");
        return -1;
    }
    /* drone 0 evaluates, so it needs the oracles */
    if (cov_phases_init(&D->P, c, o->id == 0, e))
        return -1;
    cov_agent_params p;
    cov_agent_params_from(c, o->id, &p);
    if (cov_agent_init(D->ag, &p) != COV_AGENT_OK) {
        cov_error_set(e, "%s: agent parameters rejected", c->path);
        return -1;
    }
    if (o->resume) {
        cov_ckpt_state st;
        if (cov_ckpt_load_agent(o->resume, c, D->ag, 1, &st, e))
            return -1;
        if (st.episodes_done >= c->episodes) {
            cov_error_set(e, "%s: already %d episodes trained; experiment.episodes is %d "
                          "(raise it with --episodes)", o->resume, st.episodes_done,
                          c->episodes);
            return -1;
        }
        D->ep = st.episodes_done;
        D->seq_eval = cov_evals_before(c, D->ep);
        D->seq_digest = D->ep;
        D->saved_ep = D->ep;
    }
    if (o->ckpt) {
        D->bound = calloc(1, sizeof(cov_agent));
        if (!D->bound || cov_agent_init(D->bound, &p) != COV_AGENT_OK) {
            cov_error_set(e, "out of memory");
            return -1;
        }
        keep_boundary(D);
    }
    take_snapshot(D);
    D->parts = (cov_agent_theta_len(D->ag) + COV_THETA_PART - 1) / COV_THETA_PART;
    if (o->rejoin && start_join(D)) {
        cov_error_set(e, "out of memory");
        return -1;
    }
    if (cov_node_subscribe(&D->node, "COV_STATE", on_lcm, D) ||
        cov_node_subscribe(&D->node, "COV_HEARTBEAT", on_lcm, D) ||
        cov_node_subscribe(&D->node, "COV_THETA", on_lcm, D)) {
        cov_error_set(e, "cannot subscribe to the LCM channels");
        return -1;
    }
    return 0;
}

void cov_dronenode_fini(cov_dronenode *D)
{
    cov_node_fini(&D->node);
    cov_phases_fini(&D->P);
    free(D->ag);
    free(D->bound);
    free(D->stage);
    free(D->got);
    D->ag = NULL;
    D->bound = NULL;
    D->stage = NULL;
    D->got = NULL;
}

void cov_dronenode_poll(cov_dronenode *D, int64_t now_us)
{
    const cov_node_opts *o = D->o;
    D->node.now_us = now_us;
    if (D->phase == COV_DRONE_OVER)
        return;
    if (D->phase == COV_DRONE_END) {
        /* "done" heartbeats every 10 ms, ten of them, until the simulator
         * has heard one */
        if (now_us - D->node.last_hb_us >= 10000) {
            cov_node_heartbeat(&D->node, D->ep, 0, "done", 1);
            if (++D->end_beats >= 10) {
                if (!D->node.quiet)
                    fprintf(stderr, "%s: done after %llu steps; ignored %lld malformed or "
                            "foreign messages, dropped %lld on purpose, resent %lld\n",
                            D->node.name, (unsigned long long)D->ag->steps,
                            (long long)D->node.ignored, (long long)D->node.dropped,
                            (long long)D->node.resent);
                finish(D, 0);
            }
        }
        return;
    }
    if (D->phase == COV_DRONE_JOIN) {
        cov_node_heartbeat(&D->node, 0, 0, "joining", 0);
        if ((double)(now_us - D->join_t0) * 1e-6 > o->fail_s) {
            fprintf(stderr, "%s: error: no peer sent the learning state within %.1f s; "
                    "cannot rejoin\n", D->node.name, o->fail_s);
            finish(D, 1);
        }
        return;
    }
    cov_node_heartbeat(&D->node, D->ep, D->t, "waiting for state", 0);
    double silent = (double)(now_us - D->last_from_sim) * 1e-6;
    if (silent > o->warn_s && !D->warned) {
        fprintf(stderr, "%s: no word from the simulator for %.1f s (at episode %d step %d)\n",
                D->node.name, silent, D->ep, D->t);
        D->warned = 1;
    } else if (silent < o->warn_s) {
        D->warned = 0;
    }
    if (silent > o->fail_s) {
        fprintf(stderr, "%s: error: the simulator has been silent for %.1f s; giving up\n",
                D->node.name, silent);
        finish(D, 1);
    }
}

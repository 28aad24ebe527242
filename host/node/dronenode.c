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

static void decide_and_publish(cov_dronenode *D, const cov_state *s)
{
    cov_agent *a = D->ag;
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

static int save_ckpt(cov_dronenode *D, int episodes_done)
{
    if (!D->o->ckpt)
        return 0;
    cov_rng starts;
    cov_starts_after(D->c, &D->P, episodes_done, &starts);
    return cov_save_agent_ckpt(D->o->ckpt, D->c, D->ag, episodes_done, &starts, D->c->seed,
                               &D->err);
}

/* The end of episode D->ep: digest, drone 0's evaluation, checkpoints. */
static void end_episode(cov_dronenode *D)
{
    const cov_config *c = D->c;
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
        cov_sink k = {emit_sink, &D->node};
        if (cov_evaluate(c, D->ag, D->P.world[ph], &D->P.opt[ph], &r, &D->err) ||
            cov_emit_eval(&k, c, ph, D->P.world[ph], done_eps, D->ag->steps, D->seq_eval++, &r,
                          &D->err)) {
            fatal(D);
            return;
        }
    }
    if (D->o->checkpoint_every > 0 && done_eps % D->o->checkpoint_every == 0 &&
        done_eps < c->episodes && save_ckpt(D, done_eps)) {
        fatal(D);
        return;
    }
    cov_agent_end_episode(D->ag); /* the improved method's epsilon counts episodes */
    D->ep++;
    D->t = 0;
}

static void publish_theta(cov_dronenode *D)
{
    int total = cov_agent_theta_len(D->ag);
    int parts = (total + COV_THETA_PART - 1) / COV_THETA_PART;
    double *vals = malloc(COV_THETA_PART * sizeof *vals);
    if (!vals)
        return;
    const int j = D->id;
    const cov_real *th = cov_agent_theta(D->ag, j);
    for (int p = 0; p < parts; p++) {
        int off = p * COV_THETA_PART;
        int cnt = total - off < COV_THETA_PART ? total - off : COV_THETA_PART;
        for (int k = 0; k < cnt; k++)
            vals[k] = (double)th[off + k];
        cov_theta_t m;
        memset(&m, 0, sizeof m);
        m.utime = utime_now(D);
        m.episode = D->c->episodes;
        m.sender = D->id;
        m.seq = D->seq_theta++;
        m.run = D->node.run;
        m.drone = j;
        m.digest = (int64_t)cov_agent_digest(D->ag, j);
        m.total = total;
        m.part = p;
        m.parts = parts;
        m.offset = off;
        m.count = cnt;
        m.values = vals;
        cov_theta_t_publish(D->node.lcm, "COV_THETA", &m);
    }
    free(vals);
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
}

static void on_state(cov_dronenode *D, const void *data, int len)
{
    cov_state_t m;
    if (!cov_wire_ok(data, len, D->state_size) || cov_state_t_decode(data, 0, len, &m) < 0) {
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
    if (m.done) {
        /* the end of the run, once this drone has seen every episode */
        if (D->phase == COV_DRONE_RUN && D->ep == c->episodes && m.episode == c->episodes)
            end_run(D);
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
    if (m.episode != D->ep || m.step != D->t || (m.step == 0) != (m.prev_joint == -1))
        goto done; /* an older repeat, or not yet ours */
    if (m.step == 0) {
        decide_and_publish(D, &s);
        D->t = 1;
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
    D->last_from_sim = now_us;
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
    if (cov_node_subscribe(&D->node, "COV_STATE", on_lcm, D)) {
        cov_error_set(e, "cannot subscribe to COV_STATE");
        return -1;
    }
    return 0;
}

void cov_dronenode_fini(cov_dronenode *D)
{
    cov_node_fini(&D->node);
    cov_phases_fini(&D->P);
    free(D->ag);
    D->ag = NULL;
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

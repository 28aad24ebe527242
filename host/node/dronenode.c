/* covagent: one drone's agent core behind an LCM node. For each state: the
 * TD error of the previous transition is published and the other drones'
 * are awaited; then all are applied to the copies of theta and the joint
 * action is computed and the own component published. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cov/node.h"
#include "cov/trainer.h"
#include "cov_action_t.h"
#include "cov_digest_t.h"
#include "cov_heartbeat_t.h"
#include "cov_state_t.h"
#include "cov_td_t.h"
#include "cov_theta_t.h"

enum mode { WAIT_STATE, WAIT_TD };

typedef struct outmsg {
    char channel[16];
    unsigned char buf[512];
    int len;
} outmsg;

typedef struct agentnode {
    cov_node node;
    const cov_config *c;
    const cov_node_opts *o;
    int n, id;
    cov_agent *ag;
    cov_world *world[2];
    cov_optimal opt[2];
    /* protocol */
    enum mode mode;
    int ep, t;                 /* next state expected: (ep, t) */
    cov_state s_prev;          /* s_{t-1} */
    int a_prev;                /* A_{t-1} */
    cov_state s_cur;
    int terminal, truncated;
    int td_ep, td_step;        /* the transition whose TD errors we collect */
    int td_have[COV_MAX_DRONES];
    double td[COV_MAX_DRONES];
    outmsg out[2];
    int nout;
    int64_t last_out_us;
    int done;
    int fatal;
    int64_t seq_action, seq_td, seq_digest, seq_eval, seq_theta;
    int64_t last_from_sim;
    cov_error err;
} agentnode;

static void queue_out(agentnode *A, int slot, const char *ch, const void *data, int len)
{
    outmsg *m = &A->out[slot];
    snprintf(m->channel, sizeof m->channel, "%s", ch);
    memcpy(m->buf, data, (size_t)len);
    m->len = len;
    if (A->nout < slot + 1)
        A->nout = slot + 1;
    cov_node_publish(&A->node, ch, data, len);
    A->last_out_us = cov_now_us();
}

static void resend(agentnode *A)
{
    for (int k = 0; k < A->nout; k++)
        cov_node_publish(&A->node, A->out[k].channel, A->out[k].buf, A->out[k].len);
    A->node.resent++;
    A->last_out_us = cov_now_us();
}

static int64_t utime_now(const agentnode *A)
{
    return (int64_t)A->ag->steps * COV_UTIME_PER_STEP;
}

static void decide_and_publish(agentnode *A, int slot)
{
    cov_agent *a = A->ag;
    cov_decision d;
    double eps = cov_agent_epsilon(a);
    cov_agent_decide(a, &A->s_cur, eps, &a->shared, &d);
    uint8_t act[COV_MAX_DRONES];
    cov_joint_decode(A->n, d.joint, act);
    cov_action_t m;
    memset(&m, 0, sizeof m);
    m.utime = utime_now(A);
    m.episode = A->ep;
    m.step = A->t;
    m.sender = A->id;
    m.seq = A->seq_action++;
    m.run = A->node.run;
    m.action = (int8_t)act[A->id];
    m.joint = d.joint;
    m.epsilon = eps;
    m.explored = (int8_t)d.explored;
    m.used_lp = (int8_t)d.used_lp;
    m.lp_status = (int8_t)d.lp_status;
    unsigned char buf[512];
    int len = cov_action_t_encode(buf, 0, sizeof buf, &m);
    queue_out(A, slot, "COV_ACTION", buf, len);
    A->s_prev = A->s_cur;
    A->a_prev = d.joint;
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

static int save_ckpt(agentnode *A, int episodes_done)
{
    if (!A->o->ckpt)
        return 0;
    cov_rng starts;
    cov_starts_after(A->c, A->world, episodes_done, &starts);
    if (cov_save_agent_ckpt(A->o->ckpt, A->c, A->ag, episodes_done, &starts, A->c->seed,
                            &A->err)) {
        A->fatal = 1;
        return -1;
    }
    return 0;
}

/* End of an episode: digest, drone 0's evaluation, checkpoints. */
static void end_episode(agentnode *A)
{
    const cov_config *c = A->c;
    cov_digest_t m;
    int64_t dg[COV_MAX_DRONES];
    for (int j = 0; j < A->n; j++)
        dg[j] = (int64_t)cov_agent_digest(A->ag, j);
    memset(&m, 0, sizeof m);
    m.utime = utime_now(A);
    m.episode = A->ep;
    m.step = A->t;
    m.sender = A->id;
    m.seq = A->seq_digest++;
    m.run = A->node.run;
    m.total_steps = (int64_t)A->ag->steps;
    m.n_drones = (int8_t)A->n;
    m.digest = dg;
    unsigned char buf[512];
    int len = cov_digest_t_encode(buf, 0, sizeof buf, &m);
    queue_out(A, 1, "COV_DIGEST", buf, len);

    int done_eps = A->ep + 1;
    int ph = cov_config_phase_at(c, A->ep);
    if (A->id == 0 && cov_eval_due(c, done_eps)) {
        cov_eval_result r;
        cov_sink k = {emit_sink, &A->node};
        if (cov_evaluate(c, A->ag, A->world[ph], &A->opt[ph], &r, &A->err) ||
            cov_emit_eval(&k, c, ph, A->world[ph], done_eps, A->ag->steps, A->seq_eval++, &r,
                          &A->err)) {
            A->fatal = 1;
            return;
        }
    }
    if (A->o->checkpoint_every > 0 && done_eps % A->o->checkpoint_every == 0 &&
        done_eps < c->episodes)
        save_ckpt(A, done_eps);
    A->ep++;
    A->t = 0;
}

static void try_complete(agentnode *A)
{
    if (A->mode != WAIT_TD)
        return;
    for (int j = 0; j < A->n; j++)
        if (!A->td_have[j])
            return;
    /* every drone's error, in drone order, to every copy */
    for (int j = 0; j < A->n; j++)
        cov_agent_apply_td(A->ag, j, &A->s_prev, A->a_prev, A->td[j]);
    cov_agent_end_step(A->ag);
    A->mode = WAIT_STATE;
    if (A->terminal || A->truncated) {
        end_episode(A);
    } else {
        decide_and_publish(A, 1);
        A->t++;
    }
}

static void on_state(const lcm_recv_buf_t *rb, const char *ch, void *user)
{
    (void)ch;
    agentnode *A = user;
    if (cov_node_drop(&A->node))
        return;
    cov_state_t m;
    if (cov_state_t_decode(rb->data, 0, (int)rb->data_size, &m) < 0) {
        A->node.ignored++;
        return;
    }
    if (m.run != A->node.run || m.sender != -1 || m.n_drones != A->n) {
        A->node.ignored++;
        goto done;
    }
    A->last_from_sim = cov_now_us();
    if (m.done) {
        /* the end of the run, once this drone has seen every episode */
        if (A->mode == WAIT_STATE && A->ep == A->c->episodes && m.episode == A->c->episodes)
            A->done = 1;
        else
            A->node.ignored++;
        goto done;
    }
    if (A->mode != WAIT_STATE || m.episode != A->ep || m.step != A->t)
        goto done; /* a repeat of a state already handled, or not yet ours */
    cov_state s;
    memset(&s, 0, sizeof s);
    for (int i = 0; i < A->n; i++) {
        if (m.x[i] < 0 || m.x[i] >= A->c->nx || m.y[i] < 0 || m.y[i] >= A->c->ny ||
            m.z[i] < 1 || m.z[i] >= A->c->nz) {
            A->node.ignored++;
            goto done;
        }
        s.p[i].x = (uint8_t)m.x[i];
        s.p[i].y = (uint8_t)m.y[i];
        s.p[i].z = (uint8_t)m.z[i];
    }
    A->s_cur = s;
    if (m.step == 0) {
        A->nout = 0;
        decide_and_publish(A, 0);
        A->t = 1;
        goto done;
    }
    if (m.prev_joint != A->a_prev) {
        cov_error_set(&A->err, "episode %d step %d: the simulator applied joint action %d, "
                      "this drone computed %d", m.episode, m.step, m.prev_joint, A->a_prev);
        A->fatal = 1;
        goto done;
    }
    A->terminal = m.terminal;
    A->truncated = m.truncated;
    /* this drone's TD error for (s_{t-1}, A_{t-1}, r, s_t) */
    int step = m.step - 1;
    if (A->td_ep != m.episode || A->td_step != step) {
        memset(A->td_have, 0, sizeof A->td_have);
        A->td_ep = m.episode;
        A->td_step = step;
    }
    double delta = cov_agent_td_error(A->ag, &A->s_prev, A->a_prev, m.reward[A->id], &s,
                                      m.terminal);
    A->td[A->id] = delta;
    A->td_have[A->id] = 1;
    cov_td_t td;
    memset(&td, 0, sizeof td);
    td.utime = utime_now(A);
    td.episode = m.episode;
    td.step = step;
    td.sender = A->id;
    td.seq = A->seq_td++;
    td.run = A->node.run;
    td.joint = A->a_prev;
    td.delta = delta;
    unsigned char buf[256];
    int len = cov_td_t_encode(buf, 0, sizeof buf, &td);
    A->nout = 0;
    queue_out(A, 0, "COV_TD", buf, len);
    A->mode = WAIT_TD;
    try_complete(A);
done:
    cov_state_t_decode_cleanup(&m);
}

static void on_td(const lcm_recv_buf_t *rb, const char *ch, void *user)
{
    (void)ch;
    agentnode *A = user;
    if (cov_node_drop(&A->node))
        return;
    cov_td_t m;
    if (cov_td_t_decode(rb->data, 0, (int)rb->data_size, &m) < 0) {
        A->node.ignored++;
        return;
    }
    int j = m.sender;
    if (m.run != A->node.run || j < 0 || j >= A->n || !isfinite(m.delta)) {
        A->node.ignored++;
    } else if (j != A->id) {
        /* the transition into the state we handle now, or into the next one
         * we expect (its state may reach us after the others' errors) */
        int step = A->mode == WAIT_TD ? A->td_step : A->t - 1;
        int ep = A->mode == WAIT_TD ? A->td_ep : A->ep;
        if (m.episode == ep && m.step == step && step >= 0) {
            if (A->td_ep != ep || A->td_step != step) {
                memset(A->td_have, 0, sizeof A->td_have);
                A->td_ep = ep;
                A->td_step = step;
            }
            if (!A->td_have[j]) {
                A->td[j] = m.delta;
                A->td_have[j] = 1;
                try_complete(A);
            }
        }
    }
    cov_td_t_decode_cleanup(&m);
}

static void publish_theta(agentnode *A)
{
    int total = cov_agent_theta_len(A->ag);
    int parts = (total + COV_THETA_PART - 1) / COV_THETA_PART;
    double *vals = malloc(COV_THETA_PART * sizeof *vals);
    if (!vals)
        return;
    int j = A->id;
    for (int p = 0; p < parts; p++) {
        int off = p * COV_THETA_PART;
        int cnt = total - off < COV_THETA_PART ? total - off : COV_THETA_PART;
        for (int k = 0; k < cnt; k++)
            vals[k] = (double)A->ag->theta[j][off + k];
        cov_theta_t m;
        memset(&m, 0, sizeof m);
        m.utime = utime_now(A);
        m.episode = A->c->episodes;
        m.sender = A->id;
        m.seq = A->seq_theta++;
        m.run = A->node.run;
        m.drone = j;
        m.digest = (int64_t)cov_agent_digest(A->ag, j);
        m.total = total;
        m.part = p;
        m.parts = parts;
        m.offset = off;
        m.count = cnt;
        m.values = vals;
        cov_theta_t_publish(A->node.lcm, "COV_THETA", &m);
    }
    free(vals);
}

int cov_agentnode_run(const cov_config *c, const cov_node_opts *o)
{
    static agentnode A;
    memset(&A, 0, sizeof A);
    A.c = c;
    A.o = o;
    A.n = c->drones;
    A.id = o->id;
    A.td_ep = -1;
    char name[32];
    snprintf(name, sizeof name, "covagent %d", o->id);
    int rc = 1;
    A.ag = calloc(1, sizeof(cov_agent));
    A.world[0] = malloc(sizeof(cov_world));
    A.world[1] = malloc(sizeof(cov_world));
    if (!A.ag || !A.world[0] || !A.world[1]) {
        fprintf(stderr, "%s: out of memory\n", name);
        goto out;
    }
    int phases = c->change_episode >= 0 ? 2 : 1;
    for (int p = 0; p < 2; p++) {
        if (cov_config_world(c, p < phases ? p : 0, A.world[p], &A.err) ||
            (p < phases && o->id == 0 && cov_optimal_init(&A.opt[p], A.world[p], &A.err))) {
            fprintf(stderr, "%s: %s\n", name, A.err.msg);
            rc = 2;
            goto out;
        }
    }
    cov_agent_params p;
    cov_agent_params_from(c, o->id, &p);
    if (cov_agent_init(A.ag, &p) != COV_AGENT_OK) {
        fprintf(stderr, "%s: agent parameters rejected\n", name);
        rc = 2;
        goto out;
    }
    if (cov_node_open(&A.node, o, name, o->id, &A.err)) {
        fprintf(stderr, "%s: %s\n", name, A.err.msg);
        goto out;
    }
    cov_node_install_signals();
    cov_node_subscribe(&A.node, "COV_STATE", on_state, &A);
    cov_node_subscribe(&A.node, "COV_TD", on_td, &A);
    A.last_from_sim = cov_now_us();
    int warned = 0;
    while (!A.done && !A.fatal) {
        if (cov_node_stop) {
            rc = 130;
            goto out;
        }
        lcm_handle_timeout(A.node.lcm, o->resend_ms);
        int64_t now = cov_now_us();
        cov_node_heartbeat(&A.node, A.ep, A.t,
                           A.mode == WAIT_TD ? "waiting for td" : "waiting for state", 0);
        if (A.nout > 0 && now - A.last_out_us >= (int64_t)o->resend_ms * 1000)
            resend(&A);
        double silent = (double)(now - A.last_from_sim) * 1e-6;
        if (silent > o->warn_s && !warned) {
            fprintf(stderr, "%s: no word from the simulator for %.1f s (at episode %d step %d)\n",
                    name, silent, A.ep, A.t);
            warned = 1;
        } else if (silent < o->warn_s) {
            warned = 0;
        }
        if (silent > o->fail_s) {
            fprintf(stderr, "%s: error: the simulator has been silent for %.1f s; giving up\n",
                    name, silent);
            goto out;
        }
    }
    if (A.fatal) {
        fprintf(stderr, "%s: error: %s\n", name, A.err.msg);
        goto out;
    }
    /* the run is over: the final checkpoint and a theta snapshot */
    if (save_ckpt(&A, c->episodes)) {
        fprintf(stderr, "%s: error: %s\n", name, A.err.msg);
        goto out;
    }
    publish_theta(&A);
    for (int k = 0; k < 10; k++) {
        cov_node_heartbeat(&A.node, A.ep, 0, "done", 1);
        lcm_handle_timeout(A.node.lcm, 10);
    }
    if (!o->quiet)
        fprintf(stderr, "%s: done after %llu steps; ignored %lld malformed or foreign "
                "messages, dropped %lld on purpose, resent %lld\n", name,
                (unsigned long long)A.ag->steps, (long long)A.node.ignored,
                (long long)A.node.dropped, (long long)A.node.resent);
    rc = 0;
out:
    cov_node_close(&A.node);
    cov_optimal_free(&A.opt[0]);
    cov_optimal_free(&A.opt[1]);
    free(A.ag);
    free(A.world[0]);
    free(A.world[1]);
    return rc;
}

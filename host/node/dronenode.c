/* The drone node (covagent): one drone's agent core behind LCM. The
 * protocol (what to do with each state and heartbeat) is the portable core
 * of cov/dronecore.h, shared with the flight computer's firmware
 * (port/pil/); around it, this node adds what needs a host: LCM, the
 * timeouts, checkpoints, drone 0's greedy evaluation, and rejoining a run
 * (receiving every copy of theta from a peer). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cov/frame.h"
#include "cov/node.h"
#include "cov/wire.h"

static void finish(cov_dronenode *D, int rc)
{
    if (D->rc == COV_NODE_RUNNING)
        D->rc = rc;
    D->core.phase = COV_DC_OVER;
}

static void fatal(cov_dronenode *D)
{
    fprintf(stderr, "%s: error: %s\n", D->node.name, D->err.msg);
    finish(D, 1);
}

/* The core stopped the drone: say why. */
static void core_stopped(cov_dronenode *D)
{
    const cov_dronecore *C = &D->core;
    switch (C->error) {
    case COV_DC_DIVERGED:
        cov_error_set(&D->err, "episode %d step %d: the simulator applied joint action %d, "
                      "this drone computed %d", C->err_episode, C->err_step, C->err_a,
                      C->err_b);
        break;
    case COV_DC_TD_NOT_FINITE:
        cov_td_fault(&D->err, C->err_a, C->err_episode, C->err_step);
        break;
    case COV_DC_CANNOT_JOIN:
        cov_error_set(&D->err, "behind the run and unable to rejoin");
        break;
    case COV_DC_TRACE_JOIN:
        cov_error_set(&D->err, "cannot rejoin in the middle of episode %d: improved.lambda > 0 "
                      "keeps an eligibility trace, which a rejoining drone cannot get "
                      "(restart the run with --resume, or use improved.lambda = 0)",
                      D->core.key_ep);
        break;
    default: /* COV_DC_HOOK: the hook set D->err */
        break;
    }
    fatal(D);
}

static void send_msg(void *ctx, int channel, const uint8_t *data, int len)
{
    cov_dronenode *D = ctx;
    cov_node_publish(&D->node, cov_channel_name(channel), data, len);
}

static int emit_sink(void *ctx, const char *channel, int64_t utime, const void *data, int len,
                     cov_error *e)
{
    (void)utime;
    if (cov_node_publish(ctx, channel, data, len) != 0) {
        cov_error_fail(e, "lcm_publish on %s failed", channel);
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
    if (!D->bound || D->bound_ep <= D->saved_ep || D->core.phase == COV_DC_JOIN)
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
        D->bound_ep = D->core.ep;
}

/* Hook: the end of episode `ep` (its digest sent): drone 0's evaluation. */
static int on_episode_ended(void *ctx, int ep)
{
    cov_dronenode *D = ctx;
    const cov_config *c = D->c;
    int done_eps = ep + 1;
    int ph = cov_config_phase_at(c, ep);
    if (D->id == 0 && cov_eval_due(c, done_eps)) {
        cov_eval_result r;
        cov_sink k = {emit_sink, &D->node, D->node.run};
        if (cov_evaluate_phase(c, D->ag, &D->P, ph, &r, &D->err) ||
            cov_emit_eval(&k, c, ph, D->P.world[ph], done_eps, D->ag->steps, D->seq_eval++, &r,
                          &D->err))
            return -1;
    }
    return 0;
}

/* Hook: the first state of an episode. The simulator has published the
 * summary of the one before (it does so before this state), so the
 * checkpoint of this boundary, periodic or when stopped, never holds an
 * episode the log might lack. */
static int on_episode_starts(void *ctx, int done_eps)
{
    cov_dronenode *D = ctx;
    if (D->o->checkpoint_every > 0 && done_eps > 0 && done_eps % D->o->checkpoint_every == 0 &&
        done_eps < D->c->episodes && D->saved_ep < done_eps && save_ckpt(D, done_eps))
        return -1;
    keep_boundary(D);
    return 0;
}

/* Copy j of theta on COV_THETA in parts (cov_dronecore_send_theta). */
static void publish_theta_copy(cov_dronenode *D, int j, int purpose, int to)
{
    int cap = cov_msg_theta_size(COV_THETA_PART);
    uint8_t *buf = malloc((size_t)cap);
    /* not fatal (a snapshot is resent on request, the final one is for
     * watchers), but never silent */
    if (!buf || cov_dronecore_send_theta(&D->core, j, purpose, to, COV_THETA_PART, buf, cap) < 0)
        fprintf(stderr, "%s: could not send theta %d (%s)\n", D->node.name, j,
                buf ? "encoding failed" : "out of memory");
    free(buf);
}

/* Hook: the run is over: the final checkpoint and a theta snapshot; then
 * "done" heartbeats from poll. */
static int on_run_ends(void *ctx)
{
    cov_dronenode *D = ctx;
    if (save_ckpt(D, D->c->episodes))
        return -1;
    publish_theta_copy(D, D->id, 0, -1);
    D->end_beats = 0;
    return 0;
}

/* Asks the peers for the learning state (heartbeats "joining" from poll). */
static int start_join(cov_dronenode *D)
{
    if (!D->stage)
        D->stage = malloc((size_t)D->n * (size_t)cov_agent_theta_len(D->ag) * sizeof(cov_real));
    if (!D->got)
        D->got = calloc((size_t)D->n * (size_t)D->parts, 1);
    if (!D->stage || !D->got) {
        cov_error_fail(&D->err, "out of memory");
        return -1;
    }
    cov_dronecore_join(&D->core, D->got, D->parts);
    D->join_t0 = D->node.now_us;
    D->node.hb_sent = 0; /* announce it now */
    return 0;
}

/* Hook: behind the run: join again. */
static int on_join(void *ctx)
{
    cov_dronenode *D = ctx;
    int ep = D->core.ep, t = D->core.t;
    if (start_join(D))
        return -1;
    if (D->core.err_episode >= 0)
        fprintf(stderr, "%s: the run is at episode %d step %d, this drone at episode %d "
                "step %d: joining again\n", D->node.name, D->core.err_episode,
                D->core.err_step, ep, t);
    return 0;
}

/* Joining: one part of one copy of the learning state a peer sends. */
static void on_theta(cov_dronenode *D, const void *data, int len)
{
    cov_dronecore *C = &D->core;
    if (!cov_dronecore_theta(C, data, len, D->stage, D->got, COV_THETA_PART))
        return;
    D->seq_eval = cov_evals_before(D->c, C->ep);
    D->last_from_sim = D->node.now_us;
    fprintf(stderr, "%s: rejoined at episode %d step %d with the learning state of drone %lld\n",
            D->node.name, C->ep, C->t, (long long)C->key_sender);
}

static void on_heartbeat(cov_dronenode *D, const void *data, int len)
{
    int peer = -1;
    if (cov_dronecore_heartbeat(&D->core, data, len, D->node.now_us, &peer) != COV_DC_HB_SERVE)
        return;
    /* drone `peer` rejoins and this drone is the one to send it every copy */
    for (int k = 0; k < D->n; k++)
        publish_theta_copy(D, k, 1, peer);
    if (!D->node.quiet)
        fprintf(stderr, "%s: sent drone %d the learning state at episode %d step %d\n",
                D->node.name, peer, D->core.snap_ep, D->core.snap_t);
}

void cov_dronenode_handle(cov_dronenode *D, const char *channel, const void *data, int len)
{
    if (D->core.phase == COV_DC_OVER || !data || len <= 0)
        return;
    if (!strcmp(channel, "COV_STATE")) {
        D->core.err_episode = -1;
        if (cov_dronecore_state(&D->core, data, len))
            D->last_from_sim = D->node.now_us;
    } else if (!strcmp(channel, "COV_HEARTBEAT")) {
        on_heartbeat(D, data, len);
    } else if (!strcmp(channel, "COV_THETA")) {
        on_theta(D, data, len);
    }
    if (D->core.phase == COV_DC_OVER && D->rc == COV_NODE_RUNNING)
        core_stopped(D);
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
    D->core.phase = COV_DC_RUN;
    D->last_from_sim = now_us;
    D->join_t0 = now_us;
    char name[32];
    snprintf(name, sizeof name, "covagent %d", o->id);
    cov_node_init(&D->node, lcm, o, name, o->id, now_us);
    if (o->id < 0 || o->id >= c->drones) {
        cov_error_set(e, "drone id %d: the configuration has %d drones", o->id, c->drones);
        return -1;
    }
    D->ag = calloc(1, sizeof(cov_agent));
    if (!D->ag) {
        cov_error_fail(e, "out of memory");
        return -1;
    }
    /* drone 0 evaluates, so it needs the oracles */
    if (cov_phases_init(&D->P, c, o->id == 0, e))
        return -1;
    cov_agent_params p;
    cov_agent_params_from(c, o->id, &p);
    if (cov_agent_new(D->ag, &p) != COV_AGENT_OK) {
        cov_error_set(e, "%s: agent parameters rejected", c->path);
        return -1;
    }
    int first_ep = 0;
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
        first_ep = st.episodes_done;
        D->seq_eval = cov_evals_before(c, first_ep);
        D->saved_ep = first_ep;
    }
    const cov_dronecore_io io = {D, send_msg, on_episode_starts, on_episode_ended,
                                 on_run_ends, on_join, NULL};
    cov_dronecore_init(&D->core, D->ag, c->episodes, first_ep, D->node.run, &io,
                       &D->node.ignored, &D->node.resent);
    if (o->ckpt) {
        D->bound = calloc(1, sizeof(cov_agent));
        if (!D->bound || cov_agent_new(D->bound, &p) != COV_AGENT_OK) {
            cov_error_fail(e, "out of memory");
            return -1;
        }
        keep_boundary(D);
    }
    D->parts = (cov_agent_theta_len(D->ag) + COV_THETA_PART - 1) / COV_THETA_PART;
    if (o->rejoin && start_join(D)) {
        cov_error_fail(e, "out of memory");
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
    cov_agent_free(D->ag);
    cov_agent_free(D->bound);
    free(D->ag);
    free(D->bound);
    free(D->stage);
    free(D->got);
    D->ag = NULL;
    D->core.ag = NULL;
    D->bound = NULL;
    D->stage = NULL;
    D->got = NULL;
}

void cov_dronenode_poll(cov_dronenode *D, int64_t now_us)
{
    const cov_node_opts *o = D->o;
    const cov_dronecore *C = &D->core;
    D->node.now_us = now_us;
    if (C->phase == COV_DC_OVER)
        return;
    if (C->phase == COV_DC_END) {
        /* "done" heartbeats every 10 ms, ten of them, until the simulator
         * has heard one */
        if (now_us - D->node.last_hb_us >= 10000) {
            cov_node_heartbeat(&D->node, C->ep, 0, "done", 1);
            if (++D->end_beats >= 10) {
                if (!D->node.quiet)
                    fprintf(stderr, "%s: done after %llu steps; ignored %lld malformed or "
                            "foreign messages, dropped %lld on purpose, resent %lld; rejected "
                            "%lld without a valid MAC or replayed\n",
                            D->node.name, (unsigned long long)D->ag->steps,
                            (long long)D->node.ignored, (long long)D->node.dropped,
                            (long long)D->node.resent, (long long)D->node.rejected);
                finish(D, 0);
            }
        }
        return;
    }
    if (C->phase == COV_DC_JOIN) {
        cov_node_heartbeat(&D->node, 0, 0, "joining", 0);
        if ((double)(now_us - D->join_t0) * 1e-6 > o->fail_s) {
            fprintf(stderr, "%s: error: no peer sent the learning state within %.1f s; "
                    "cannot rejoin\n", D->node.name, o->fail_s);
            finish(D, 1);
        }
        return;
    }
    cov_node_heartbeat(&D->node, C->ep, C->t, "waiting for state", 0);
    double silent = (double)(now_us - D->last_from_sim) * 1e-6;
    if (silent > o->warn_s && !D->warned) {
        fprintf(stderr, "%s: no word from the simulator for %.1f s (at episode %d step %d)\n",
                D->node.name, silent, C->ep, C->t);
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

/* covsim run: the simulator node. Publishes the state, waits for every
 * drone's action for that step, applies the joint action with the priority
 * rule, and publishes the next state and the episode summaries. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cov/node.h"
#include "cov_action_t.h"
#include "cov_digest_t.h"
#include "cov_heartbeat_t.h"
#include "cov_state_t.h"

enum wait_kind { WAIT_ACTIONS, WAIT_DIGESTS };

typedef struct simnode {
    cov_node node;
    const cov_config *c;
    const cov_node_opts *o;
    int n;
    /* what we wait for */
    enum wait_kind kind;
    int ep, t;
    int have[COV_MAX_DRONES];
    int joint[COV_MAX_DRONES];
    int action[COV_MAX_DRONES];
    int used_lp[COV_MAX_DRONES];
    int64_t digest[COV_MAX_DRONES][COV_MAX_DRONES];
    /* liveness */
    int64_t last_seen[COV_MAX_DRONES];
    int started[COV_MAX_DRONES];
    int finished[COV_MAX_DRONES];
    int foreign;            /* a simulator of another run was heard */
    int64_t foreign_run;
} simnode;

static int foreign_sim(const simnode *S)
{
    if (!S->foreign)
        return 0;
    fprintf(stderr, "covsim: error: another simulator (run %lld) publishes on this LCM network; "
            "give each run its own --lcm-url (this run is %lld)\n",
            (long long)S->foreign_run, (long long)S->node.run);
    return 1;
}

static void on_action(const lcm_recv_buf_t *rb, const char *ch, void *user)
{
    (void)ch;
    simnode *S = user;
    if (cov_node_drop(&S->node))
        return;
    cov_action_t m;
    if (cov_action_t_decode(rb->data, 0, (int)rb->data_size, &m) < 0) {
        S->node.ignored++;
        return;
    }
    int i = m.sender;
    if (m.run != S->node.run || i < 0 || i >= S->n || m.action < 0 ||
        m.action >= COV_NUM_ACTIONS || m.joint < 0 || m.joint >= cov_joint_count(S->n)) {
        S->node.ignored++;
    } else {
        S->last_seen[i] = cov_now_us();
        if (S->kind == WAIT_ACTIONS && m.episode == S->ep && m.step == S->t && !S->have[i]) {
            S->have[i] = 1;
            S->joint[i] = m.joint;
            S->action[i] = m.action;
            S->used_lp[i] = m.used_lp;
        }
    }
    cov_action_t_decode_cleanup(&m);
}

static void on_digest(const lcm_recv_buf_t *rb, const char *ch, void *user)
{
    (void)ch;
    simnode *S = user;
    if (cov_node_drop(&S->node))
        return;
    cov_digest_t m;
    if (cov_digest_t_decode(rb->data, 0, (int)rb->data_size, &m) < 0) {
        S->node.ignored++;
        return;
    }
    int i = m.sender;
    if (m.run != S->node.run || i < 0 || i >= S->n || m.n_drones != S->n) {
        S->node.ignored++;
    } else {
        S->last_seen[i] = cov_now_us();
        if (S->kind == WAIT_DIGESTS && m.episode == S->ep && !S->have[i]) {
            S->have[i] = 1;
            for (int j = 0; j < S->n; j++)
                S->digest[i][j] = m.digest[j];
        }
    }
    cov_digest_t_decode_cleanup(&m);
}

static void on_heartbeat(const lcm_recv_buf_t *rb, const char *ch, void *user)
{
    (void)ch;
    simnode *S = user;
    if (cov_node_drop(&S->node))
        return;
    cov_heartbeat_t m;
    if (cov_heartbeat_t_decode(rb->data, 0, (int)rb->data_size, &m) < 0) {
        S->node.ignored++;
        return;
    }
    int i = m.sender;
    if (m.run != S->node.run) {
        S->node.ignored++;
        /* another simulator on this network: the runs would mix */
        if (i == -1 && !S->foreign) {
            S->foreign = 1;
            S->foreign_run = m.run;
        }
    } else if (i >= 0 && i < S->n) {
        S->last_seen[i] = cov_now_us();
        S->started[i] = 1;
        if (m.status && !strcmp(m.status, "done"))
            S->finished[i] = 1;
    } else if (i != -1) {
        S->node.ignored++;
    }
    cov_heartbeat_t_decode_cleanup(&m);
}

static int publish_state(simnode *S, int64_t seq, int ep, int t, int ph, uint64_t total,
                         const cov_state *s, int prev, const double *r, int terminal,
                         int truncated, int done, const cov_world *w)
{
    int16_t x[COV_MAX_DRONES], y[COV_MAX_DRONES], z[COV_MAX_DRONES];
    double rr[COV_MAX_DRONES];
    for (int i = 0; i < S->n; i++) {
        x[i] = s->p[i].x;
        y[i] = s->p[i].y;
        z[i] = s->p[i].z;
        rr[i] = r ? r[i] : 0.0;
    }
    cov_view v = {0, 0, 0};
    if (!done)
        cov_look(w, s, &v); /* the end-of-run message has no world state */
    cov_state_t m;
    memset(&m, 0, sizeof m);
    m.utime = (int64_t)total * COV_UTIME_PER_STEP;
    m.episode = ep;
    m.step = t;
    m.sender = -1;
    m.seq = seq;
    m.run = S->node.run;
    m.phase = ph;
    m.total_steps = (int64_t)total;
    m.n_drones = (int8_t)S->n;
    m.x = x;
    m.y = y;
    m.z = z;
    m.prev_joint = prev;
    m.reward = rr;
    m.terminal = (int8_t)terminal;
    m.truncated = (int8_t)truncated;
    m.coverage = v.coverage;
    m.overlap = v.overlap;
    m.done = (int8_t)done;
    return cov_state_t_publish(S->node.lcm, "COV_STATE", &m);
}

/* Spins LCM until every drone answered the state just published (which
 * resend() republishes every resend_ms), reporting silent drones. */
typedef struct resend_ctx {
    simnode *S;
    int64_t seq;
    int ep, t, ph, prev, terminal, truncated, done;
    uint64_t total;
    const cov_state *s;
    const double *r;
    const cov_world *w;
} resend_ctx;

static int all_have(const simnode *S)
{
    for (int i = 0; i < S->n; i++)
        if (!S->have[i])
            return 0;
    return 1;
}

static int await_answers(simnode *S, resend_ctx *rc)
{
    const cov_node_opts *o = S->o;
    int64_t start = cov_now_us(), last_pub = start;
    int warned[COV_MAX_DRONES] = {0};
    const char *what = S->kind == WAIT_ACTIONS ? "action" : "theta digest";
    while (!all_have(S)) {
        if (cov_node_stop)
            return 130;
        lcm_handle_timeout(S->node.lcm, o->resend_ms);
        if (foreign_sim(S))
            return 1;
        int64_t now = cov_now_us();
        cov_node_heartbeat(&S->node, S->ep, S->t, "waiting for drones", 0);
        if (all_have(S))
            break;
        if (now - last_pub >= (int64_t)o->resend_ms * 1000) {
            publish_state(S, rc->seq, rc->ep, rc->t, rc->ph, rc->total, rc->s, rc->prev,
                          rc->r, rc->terminal, rc->truncated, rc->done, rc->w);
            S->node.resent++;
            last_pub = now;
        }
        double waited = (double)(now - start) * 1e-6, most = -1.0;
        int culprit = -1;
        for (int i = 0; i < S->n; i++) {
            if (S->have[i])
                continue;
            double silent = (double)(now - S->last_seen[i]) * 1e-6;
            if (silent > o->warn_s && !warned[i]) {
                fprintf(stderr, "covsim: drone %d silent for %.1f s (waiting for its %s for "
                        "episode %d step %d)\n", i, silent, what, S->ep, S->t);
                warned[i] = 1;
            }
            /* the most silent drone is the one to blame, not one waiting for it */
            if (silent > most) {
                most = silent;
                culprit = i;
            }
        }
        if (culprit >= 0 && (most > o->fail_s || waited > o->fail_s)) {
            double silent = (double)(now - S->last_seen[culprit]) * 1e-6;
            int mute = silent > o->warn_s;
            fprintf(stderr, "covsim: error: drone %d %s for %.1f s; giving up at episode %d "
                    "step %d (waiting for its %s)\n", culprit,
                    mute ? "silent" : "has not answered", mute ? silent : waited, S->ep, S->t,
                    what);
            return 1;
        }
    }
    return 0;
}

static void clear_wait(simnode *S, enum wait_kind k, int ep, int t)
{
    S->kind = k;
    S->ep = ep;
    S->t = t;
    memset(S->have, 0, sizeof S->have);
}

static int publish_sink(void *ctx, const char *channel, int64_t utime, const void *data,
                        int len, cov_error *e)
{
    (void)utime;
    cov_node *n = ctx;
    if (cov_node_publish(n, channel, data, len) != 0) {
        cov_error_set(e, "lcm_publish on %s failed", channel);
        return -1;
    }
    return 0;
}

int cov_simnode_run(const cov_config *c, const cov_node_opts *o)
{
    static simnode S;
    memset(&S, 0, sizeof S);
    S.c = c;
    S.o = o;
    S.n = c->drones;
    cov_error e;
    int rc = 1;
    cov_world *world[2] = {malloc(sizeof(cov_world)), malloc(sizeof(cov_world))};
    cov_optimal opt[2];
    memset(opt, 0, sizeof opt);
    int phases = c->change_episode >= 0 ? 2 : 1;
    if (!world[0] || !world[1]) {
        fprintf(stderr, "covsim: out of memory\n");
        goto out;
    }
    for (int p = 0; p < phases; p++) {
        if (cov_config_world(c, p, world[p], &e) || cov_optimal_init(&opt[p], world[p], &e)) {
            fprintf(stderr, "covsim: %s\n", e.msg);
            rc = 2;
            goto out;
        }
        if (opt[p].status == COV_ORACLE_NO_SUCCESS) {
            fprintf(stderr, "covsim: %s: phase %d: field %s cannot be covered by %d drones at "
                    "%g degrees (no success state exists)\n", c->path, p,
                    c->phase[p].field.name, c->drones, c->phase[p].fov_deg);
            rc = 2;
            goto out;
        }
    }
    if (cov_node_open(&S.node, o, "covsim", -1, &e)) {
        fprintf(stderr, "covsim: %s\n", e.msg);
        goto out;
    }
    cov_node_install_signals();
    cov_node_subscribe(&S.node, "COV_ACTION", on_action, &S);
    cov_node_subscribe(&S.node, "COV_DIGEST", on_digest, &S);
    cov_node_subscribe(&S.node, "COV_HEARTBEAT", on_heartbeat, &S);

    /* every drone must be up before the first state */
    int64_t t0 = cov_now_us();
    for (int i = 0; i < S.n; i++)
        S.last_seen[i] = t0;
    for (;;) {
        int up = 1;
        for (int i = 0; i < S.n; i++)
            up &= S.started[i];
        if (up)
            break;
        if (cov_node_stop) {
            rc = 130;
            goto out;
        }
        if (foreign_sim(&S))
            goto out;
        if ((double)(cov_now_us() - t0) * 1e-6 > o->start_s) {
            char list[128] = "";
            for (int i = 0; i < S.n; i++) {
                if (!S.started[i])
                    snprintf(list + strlen(list), sizeof list - strlen(list), " %d", i);
            }
            fprintf(stderr, "covsim: error: drone(s)%s never started (no heartbeat within "
                    "%.1f s)\n", list, o->start_s);
            goto out;
        }
        cov_node_heartbeat(&S.node, 0, 0, "waiting for drones to start", 0);
        lcm_handle_timeout(S.node.lcm, 20);
    }

    cov_rng starts;
    cov_rng_seed(&starts, c->seed, COV_STREAM_STARTS);
    uint64_t total = 0;
    int64_t run_t0 = cov_now_us();
    int64_t seq_state = 0, seq_episode = 0;
    cov_sink sink = {publish_sink, &S.node};
    if (cov_emit_run(&sink, c, NULL, &e)) { /* the run, once, before the first state */
        fprintf(stderr, "covsim: %s\n", e.msg);
        goto out;
    }
    for (int ep = 0; ep < c->episodes; ep++) {
        int ph = cov_config_phase_at(c, ep);
        const cov_world *w = world[ph];
        cov_state s, start;
        if (cov_reset(w, &s, &starts) < 0) {
            fprintf(stderr, "covsim: %s: every start is already a success state: nothing to "
                    "learn\n", c->path);
            rc = 2;
            goto out;
        }
        start = s;
        int best = cov_optimal_of(&opt[ph], &s);
        int t = 0, prev = -1, terminal = 0, truncated = 0;
        double r[COV_MAX_DRONES] = {0}, reward = 0.0;
        uint32_t lp = 0;
        for (;;) {
            resend_ctx rcx = {&S, seq_state, ep, t, ph, prev, terminal, truncated, 0,
                              total, &s, r, w};
            clear_wait(&S, (terminal || truncated) ? WAIT_DIGESTS : WAIT_ACTIONS, ep, t);
            publish_state(&S, seq_state++, ep, t, ph, total, &s, prev, r, terminal,
                          truncated, 0, w);
            int a = await_answers(&S, &rcx);
            if (a) {
                rc = a;
                goto out;
            }
            if (terminal || truncated) {
                for (int i = 1; i < S.n; i++) {
                    for (int j = 0; j < S.n; j++) {
                        if (S.digest[i][j] != S.digest[0][j]) {
                            fprintf(stderr, "covsim: error: REPLICAS DIVERGED after episode %d: "
                                    "drone %d's copy of theta_%d has digest %016llx, drone 0's "
                                    "%016llx\n", ep, i, j, (unsigned long long)S.digest[i][j],
                                    (unsigned long long)S.digest[0][j]);
                            goto out;
                        }
                    }
                }
                break;
            }
            for (int i = 1; i < S.n; i++) {
                if (S.joint[i] != S.joint[0]) {
                    fprintf(stderr, "covsim: error: JOINT ACTIONS DISAGREE at episode %d step "
                            "%d: drone 0 computed %d, drone %d computed %d (replicas "
                            "diverged)\n", ep, t, S.joint[0], i, S.joint[i]);
                    goto out;
                }
            }
            for (int i = 0; i < S.n; i++) {
                uint8_t own[COV_MAX_DRONES];
                cov_joint_decode(S.n, S.joint[0], own);
                if (own[i] != S.action[i]) {
                    fprintf(stderr, "covsim: error: drone %d executes action %d but its joint "
                            "action %d gives it %d\n", i, S.action[i], S.joint[0], own[i]);
                    goto out;
                }
            }
            lp += (uint32_t)S.used_lp[0];
            uint8_t act[COV_MAX_DRONES];
            for (int i = 0; i < S.n; i++)
                act[i] = (uint8_t)S.action[i];
            prev = S.joint[0];
            cov_state before = s;
            cov_step(w, &s, act);
            terminal = cov_is_success(w, &s);
            cov_rewards(c, w, &before, &s, terminal, r);
            for (int i = 0; i < S.n; i++)
                reward += r[i];
            total++;
            t++;
            truncated = !terminal && t >= w->max_steps;
        }
        cov_episode_info info = {ep, ph, t, best, terminal, reward, total, lp, start, s};
        if (cov_emit_episode(&sink, c, w, &info, seq_episode++, &e)) {
            fprintf(stderr, "covsim: %s\n", e.msg);
            goto out;
        }
        if (!o->quiet && (ep + 1) % 50 == 0)
            fprintf(stderr, "covsim: episode %d/%d, %llu steps\n", ep + 1, c->episodes,
                    (unsigned long long)total);
    }

    double run_s = (double)(cov_now_us() - run_t0) * 1e-6;
    /* the end: tell the drones, until each says it is done */
    {
        cov_state s;
        memset(&s, 0, sizeof s);
        for (int i = 0; i < S.n; i++) {
            s.p[i].x = (uint8_t)i;
            s.p[i].z = 1;
        }
        int64_t tend = cov_now_us(), last = 0;
        for (;;) {
            int all = 1;
            for (int i = 0; i < S.n; i++)
                all &= S.finished[i];
            if (all || cov_node_stop)
                break;
            int64_t now = cov_now_us();
            if (now - last >= 20000) {
                publish_state(&S, seq_state, c->episodes, 0, 0, total, &s, -1, NULL, 0, 0, 1,
                              world[0]);
                last = now;
            }
            if ((double)(now - tend) * 1e-6 > o->fail_s) {
                fprintf(stderr, "covsim: warning: not every drone confirmed the end of the "
                        "run\n");
                break;
            }
            lcm_handle_timeout(S.node.lcm, 5);
        }
    }
    cov_node_heartbeat(&S.node, c->episodes, 0, "done", 1);
    /* one line scripts read (covbench lcm), even with --quiet: from the
     * first state to the last episode summary */
    fprintf(stderr, "covsim: run: %llu steps in %.3f s (%.0f steps/s)\n",
            (unsigned long long)total, run_s, run_s > 0 ? (double)total / run_s : 0.0);
    if (!o->quiet)
        fprintf(stderr, "covsim: %d episodes, %llu steps; ignored %lld malformed or foreign "
                "messages, dropped %lld on purpose, resent %lld\n", c->episodes,
                (unsigned long long)total, (long long)S.node.ignored,
                (long long)S.node.dropped, (long long)S.node.resent);
    rc = 0;
out:
    cov_node_close(&S.node);
    cov_optimal_free(&opt[0]);
    cov_optimal_free(&opt[1]);
    free(world[0]);
    free(world[1]);
    return rc;
}

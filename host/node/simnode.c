/* The simulator node (covsim run): publishes the state with every drone's
 * reward, waits for every drone's action for that step, applies the joint
 * action as covtrain does (cov_episodes_step), and publishes the episode
 * summaries. At the end of an episode it waits for every drone's digest of
 * every theta copy, which must agree. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cov/evlog.h"
#include "cov/node.h"
#include "cov/seal.h"
#include "cov/wire.h"
#include "cov_action_t.h"
#include "cov_digest_t.h"
#include "cov_heartbeat_t.h"
#include "cov_recover_t.h"
#include "cov_state_t.h"

static void finish(cov_simnode *S, int rc)
{
    if (S->rc == COV_NODE_RUNNING) {
        S->rc = rc;
        S->t_over = S->node.now_us;
    }
    S->phase = COV_SIM_OVER;
}

static void fail(cov_simnode *S, int rc, const char *fmt, const char *msg)
{
    fprintf(stderr, fmt, msg);
    finish(S, rc);
}

/* Encodes the state now (or the end-of-run message) into S->out and sends it. */
static void publish_state(cov_simnode *S, int done)
{
    const cov_episodes *E = &S->E;
    int16_t x[COV_MAX_DRONES], y[COV_MAX_DRONES], z[COV_MAX_DRONES];
    int16_t sx[COV_MAX_DRONES], sy[COV_MAX_DRONES], sz[COV_MAX_DRONES];
    double r[COV_MAX_DRONES];
    cov_view v = {0, 0, 0};
    for (int i = 0; i < S->n; i++) {
        /* the end-of-run message carries no world state */
        x[i] = done ? (int16_t)i : E->s.p[i].x;
        y[i] = done ? 0 : E->s.p[i].y;
        z[i] = done ? 1 : E->s.p[i].z;
        sx[i] = done ? (int16_t)i : E->start.p[i].x;
        sy[i] = done ? 0 : E->start.p[i].y;
        sz[i] = done ? 1 : E->start.p[i].z;
        r[i] = done ? 0.0 : E->r[i];
    }
    /* the camera in force and its images (none in the end-of-run message) */
    int16_t half[COV_MAX_Z] = {0};
    int64_t seen_foi[COV_GROUND_WORDS] = {0}, seen[COV_GROUND_WORDS] = {0};
    if (!done) {
        cov_look(E->w, &E->s, &v);
        cov_bits b, a;
        cov_seen_foi(E->w, &E->s, &b);
        cov_seen(E->w, &E->s, &a);
        for (int k = 0; k < S->words; k++) {
            seen_foi[k] = (int64_t)b.w[k];
            seen[k] = (int64_t)a.w[k];
        }
        for (int k = 0; k < E->w->nz; k++)
            half[k] = (int16_t)E->w->half[k];
    }
    cov_state_t m;
    memset(&m, 0, sizeof m);
    m.utime = (int64_t)E->total * COV_UTIME_PER_STEP;
    m.episode = done ? S->c->episodes : E->ep;
    m.step = done ? 0 : E->t;
    m.sender = -1;
    m.seq = S->seq_state++;
    m.run = S->node.run;
    m.phase = done ? 0 : E->ph;
    m.total_steps = (int64_t)E->total;
    m.n_drones = (int8_t)S->n;
    m.x = x;
    m.y = y;
    m.z = z;
    m.prev_joint = done ? -1 : E->prev_joint;
    m.reward = r;
    m.terminal = (int8_t)(!done && E->success);
    m.truncated = (int8_t)(!done && E->truncated);
    m.coverage = v.coverage;
    m.overlap = v.overlap;
    m.done = (int8_t)done;
    m.start_x = sx;
    m.start_y = sy;
    m.start_z = sz;
    m.episode_reward = done ? 0.0 : E->reward;
    m.episode_lp = done ? 0 : (int32_t)E->lp;
    m.starts_state = (int64_t)E->starts.state;
    m.starts_inc = (int64_t)E->starts.inc;
    m.n_levels = (int16_t)S->c->nz;
    m.half = half;
    m.n_words = (int16_t)S->words;
    m.seen_foi = seen_foi;
    m.seen = seen;
    S->outlen = cov_state_t_encode(S->out, 0, (int)sizeof S->out, &m);
    cov_seal(S->out, S->outlen);
    if (S->outlen > 0)
        cov_node_publish(&S->node, "COV_STATE", S->out, S->outlen);
    S->last_pub = S->node.now_us;
}

/* The team of the episode under way ([change] drones: each phase's). */
static void set_team(cov_simnode *S, int n)
{
    S->n = n;
    S->state_size = cov_wire_state_size(n, S->c->nz, S->words);
    S->digest_size = cov_wire_digest_size(n);
}

/* The largest team of the run: every drone process there may be. */
static int team_max(const cov_simnode *S)
{
    return S->c->phase[1].drones > S->c->drones ? S->c->phase[1].drones : S->c->drones;
}

static int64_t clk(const cov_simnode *S)
{
    return S->clock ? S->clock() : S->node.now_us;
}

/* The state of (E.ep, E.t) goes out; its answers are awaited. */
static void begin_step(cov_simnode *S)
{
    S->step_t0 = clk(S);
    S->phase = cov_episodes_over(&S->E) ? COV_SIM_DIGESTS : COV_SIM_ACTIONS;
    memset(S->have, 0, sizeof S->have);
    memset(S->warned, 0, sizeof S->warned);
    S->wait_t0 = S->node.now_us;
    publish_state(S, 0);
}

static int begin_episode(cov_simnode *S)
{
    cov_error e;
    if (cov_episodes_begin(&S->E, &e)) {
        fail(S, 2, "covsim: %s\n", e.msg);
        return -1;
    }
    set_team(S, S->E.w->n); /* the episode's team: its phase's */
    begin_step(S);
    return 0;
}

static int publish_sink(void *ctx, const char *channel, int64_t utime, const void *data,
                        int len, cov_error *e)
{
    (void)utime;
    if (cov_node_publish(ctx, channel, data, len) != 0) {
        cov_error_fail(e, "lcm_publish on %s failed", channel);
        return -1;
    }
    return 0;
}

/* An episode summary: into the journal first (when there is one), then
 * onto the network. */
static int episode_sink(void *ctx, const char *channel, int64_t utime, const void *data,
                        int len, cov_error *e)
{
    cov_simnode *S = ctx;
    if (S->journal && cov_evlog_write(S->journal, channel, utime, data, len, e))
        return -1;
    return publish_sink(&S->node, channel, utime, data, len, e);
}

static int all_have(const cov_simnode *S)
{
    for (int i = 0; i < S->n; i++)
        if (!S->have[i])
            return 0;
    return 1;
}

/* Every drone answered the state of (E.ep, E.t): step the world, or end the
 * episode. */
static void advance(cov_simnode *S)
{
    cov_episodes *E = &S->E;
    const cov_config *c = S->c;
    {   /* the step's round trip: the state out, the last answer in */
        int64_t us = clk(S) - S->step_t0;
        S->proto_us += us;
        S->proto_steps++;
        int b = (int)(us / 5);
        S->lat[b < 0 ? 0 : b > COV_LAT_BUCKETS ? COV_LAT_BUCKETS : b]++;
    }
    if (S->phase == COV_SIM_ACTIONS) {
        for (int i = 1; i < S->n; i++) {
            if (S->joint[i] != S->joint[0]) {
                fprintf(stderr, "covsim: error: JOINT ACTIONS DISAGREE at episode %d step %d: "
                        "drone 0 computed %lld, drone %d computed %lld (replicas diverged)\n",
                        E->ep, E->t, (long long)S->joint[0], i, (long long)S->joint[i]);
                finish(S, 1);
                return;
            }
        }
        cov_episodes_step(E, S->joint[0], S->used_lp[0], S->lp_status[0]);
        begin_step(S);
        return;
    }
    /* COV_SIM_DIGESTS: the episode is over on every drone */
    cov_error e;
    if (cov_check_digests(S->n, S->digest, E->ep, &e)) {
        fail(S, 1, "covsim: error: %s\n", e.msg);
        return;
    }
    const cov_world *w = E->w;
    cov_episode_info info;
    cov_episodes_end(E, &info);
    cov_sink sink = {episode_sink, S, S->node.run};
    if (cov_emit_episode(&sink, c, w, &info, S->seq_episode++, &e)) {
        fail(S, 1, "covsim: %s\n", e.msg);
        return;
    }
    /* durable before drone 0 can write the checkpoint of this boundary (it
     * does on the next episode's first state, sent below) */
    const int every = S->o->checkpoint_every;
    if (S->journal && ((every > 0 && E->ep % every == 0) || E->ep == c->episodes) &&
        cov_evlog_sync(S->journal, &e)) {
        fail(S, 1, "covsim: %s\n", e.msg);
        return;
    }
    if (!S->node.quiet && E->ep % 50 == 0)
        fprintf(stderr, "covsim: episode %d/%d, %llu steps\n", E->ep, c->episodes,
                (unsigned long long)E->total);
    if (E->ep < c->episodes) {
        begin_episode(S);
        return;
    }
    /* the end: tell the drones, until each says it is done */
    S->run_us = S->node.now_us - S->run_t0;
    S->phase = COV_SIM_END;
    S->end_t0 = S->node.now_us;
    publish_state(S, 1);
}

/* Drone i's component of a joint action. */
static int own_action(int n, cov_joint joint, int i)
{
    uint8_t a[COV_MAX_DRONES];
    cov_joint_decode(n, joint, a);
    return a[i];
}

static void on_action(cov_simnode *S, const void *data, int len)
{
    cov_action_t m;
    if (!cov_wire_ok(data, len, S->action_size) || cov_action_t_decode(data, 0, len, &m) < 0) {
        S->node.ignored++;
        return;
    }
    int i = m.sender;
    if (m.run != S->node.run || i < 0 || i >= S->n || m.action < 0 ||
        m.action >= COV_NUM_ACTIONS || m.joint < 0 || m.joint >= cov_joint_count(S->n) ||
        m.episode < 0 || m.step < 0 || own_action(S->n, m.joint, i) != m.action ||
        m.used_lp < 0 || m.used_lp > 1 || m.lp_status < COV_LP_OPTIMAL ||
        m.lp_status > COV_LP_BAD_INPUT || (!m.used_lp && m.lp_status != COV_LP_OPTIMAL)) {
        S->node.ignored++;
    } else {
        S->last_seen[i] = S->node.now_us;
        if (S->phase == COV_SIM_ACTIONS && m.episode == S->E.ep && m.step == S->E.t &&
            !S->have[i]) {
            S->have[i] = 1;
            S->joint[i] = m.joint;
            S->action[i] = m.action;
            S->used_lp[i] = m.used_lp != 0;
            S->lp_status[i] = m.lp_status;
            if (all_have(S))
                advance(S);
        }
    }
    cov_action_t_decode_cleanup(&m);
}

static void on_digest(cov_simnode *S, const void *data, int len)
{
    cov_digest_t m;
    if (!cov_wire_digest_ok(data, len, S->n) || cov_digest_t_decode(data, 0, len, &m) < 0) {
        S->node.ignored++;
        return;
    }
    int i = m.sender;
    if (m.run != S->node.run || i < 0 || i >= S->n || m.n_drones != S->n) {
        S->node.ignored++;
    } else {
        S->last_seen[i] = S->node.now_us;
        if (S->phase == COV_SIM_DIGESTS && m.episode == S->E.ep && !S->have[i]) {
            S->have[i] = 1;
            for (int j = 0; j < S->n; j++)
                S->digest[i][j] = (uint64_t)m.digest[j];
            if (all_have(S))
                advance(S);
        }
    }
    cov_digest_t_decode_cleanup(&m);
}

/* Another simulator on this network: which run was there first? */
static void note_foreign(cov_simnode *S, const cov_heartbeat_t *m)
{
    if (m->sender == -1 && m->utime >= 0 && (!S->foreign || m->run == S->foreign_run)) {
        if (!S->foreign) {
            S->foreign = 1;
            S->foreign_run = m->run;
            S->foreign_first_us = S->node.now_us;
        }
        S->foreign_last_us = S->node.now_us;
        S->foreign_age_us = m->utime;
        S->foreign_my_age_us = S->node.now_us - S->node.t0_us;
    }
}

/* With a key, another run's messages fail the check (its key is another):
 * a heartbeat of its simulator, signed or not, still tells this simulator
 * that another run uses the network, but only in this run's first
 * COV_FOREIGN_UNAUTH_US: after that nothing unauthenticated can stop it (a
 * forged heartbeat could otherwise end any run). */
static void on_unauthed(void *user, const char *channel, const void *data, int len)
{
    cov_simnode *S = user;
    if (S->phase == COV_SIM_OVER || strcmp(channel, "COV_HEARTBEAT") ||
        S->node.now_us - S->node.t0_us > COV_FOREIGN_UNAUTH_US)
        return;
    for (int k = 0; k < 2; k++) { /* signed by another key, or not signed */
        int l = len - (k == 0 ? COV_AUTH_TRAILER : 0);
        cov_heartbeat_t m;
        if (l <= 0 || !cov_wire_heartbeat_ok(data, l) || cov_heartbeat_t_decode(data, 0, l, &m) < 0)
            continue;
        if (m.run != S->node.run)
            note_foreign(S, &m);
        cov_heartbeat_t_decode_cleanup(&m);
        return;
    }
}

static void on_heartbeat(cov_simnode *S, const void *data, int len)
{
    cov_heartbeat_t m;
    if (!cov_wire_heartbeat_ok(data, len) || cov_heartbeat_t_decode(data, 0, len, &m) < 0) {
        S->node.ignored++;
        return;
    }
    int i = m.sender;
    if (m.run != S->node.run) {
        S->node.ignored++;
        note_foreign(S, &m);
    } else if (i >= 0 && i < team_max(S)) {
        /* (a drone that joins at a team's change is heard before it) */
        S->last_seen[i] = S->node.now_us;
        S->started[i] = 1;
        if (!strcmp(m.status, "done"))
            S->finished[i] = 1;
    } else if (i != -1) {
        S->node.ignored++;
    }
    cov_heartbeat_t_decode_cleanup(&m);
}

/* A drone's last state, for a restarted simulator: the latest wins. */
static void on_recover(cov_simnode *S, const void *data, int len)
{
    cov_recover_t m;
    if (S->phase != COV_SIM_RECOVER)
        return;
    if (!cov_wire_recover_ok(data, len) || cov_recover_t_decode(data, 0, len, &m) < 0) {
        S->node.ignored++;
        return;
    }
    int i = m.sender;
    if (m.run != S->node.run || i < 0 || i >= team_max(S)) {
        S->node.ignored++;
    } else if (m.len == 0) {
        S->recovered[i] = 1;
    } else {
        cov_state_t st;
        /* either team's state (a team that changes), then its episode's */
        if (!(cov_wire_state_ok(m.state, m.len, S->c->phase[0].drones, S->c->nz, S->words) ||
              cov_wire_state_ok(m.state, m.len, S->c->phase[1].drones, S->c->nz, S->words)) ||
            cov_state_t_decode(m.state, 0, m.len, &st) < 0) {
            S->node.ignored++;
        } else {
            int ep = st.done ? S->c->episodes : st.episode, t = st.done ? 0 : st.step;
            int ok = st.run == S->node.run && st.sender == -1 && ep >= 0 &&
                     ep <= S->c->episodes && st.n_drones == cov_config_drones_at(S->c, ep);
            if (!ok) {
                S->node.ignored++;
            } else {
                S->recovered[i] = 1;
                if (S->bestlen == 0 || ep > S->best_ep || (ep == S->best_ep && t > S->best_t)) {
                    memcpy(S->best, m.state, (size_t)m.len);
                    S->bestlen = m.len;
                    S->best_ep = ep;
                    S->best_t = t;
                }
            }
            cov_state_t_decode_cleanup(&st);
        }
    }
    cov_recover_t_decode_cleanup(&m);
}

/* Continues from the latest state a drone holds: the simulator's whole
 * bookkeeping travels in every state. */
static void restore(cov_simnode *S)
{
    cov_episodes *E = &S->E;
    const cov_config *c = S->c;
    cov_state_t m;
    if (cov_state_t_decode(S->best, 0, S->bestlen, &m) < 0) {
        fail(S, 1, "covsim: error: %s\n", "the recovered state does not decode");
        return;
    }
    int ep = m.done ? c->episodes : m.episode;
    int ok = ep >= 0 && ep <= c->episodes && m.total_steps >= 0 && (m.starts_inc & 1) == 1;
    if (ok)
        set_team(S, cov_config_drones_at(c, ep));
    if (ok && !m.done) {
        ok = m.phase == cov_config_phase_at(c, ep) && m.step >= 0 &&
             m.prev_joint >= -1 && m.prev_joint < cov_joint_count(S->n);
        for (int i = 0; ok && i < S->n; i++)
            ok = m.x[i] >= 0 && m.x[i] < c->nx && m.y[i] >= 0 && m.y[i] < c->ny &&
                 m.z[i] >= 1 && m.z[i] < c->nz && m.start_x[i] >= 0 && m.start_x[i] < c->nx &&
                 m.start_y[i] >= 0 && m.start_y[i] < c->ny && m.start_z[i] >= 1 &&
                 m.start_z[i] < c->nz && isfinite(m.reward[i]);
    }
    if (!ok) {
        cov_state_t_decode_cleanup(&m);
        fail(S, 1, "covsim: error: %s\n", "the recovered state is not one of this run's");
        return;
    }
    E->ep = ep;
    E->total = (uint64_t)m.total_steps;
    E->starts.state = (uint64_t)m.starts_state;
    E->starts.inc = (uint64_t)m.starts_inc;
    S->seq_state = m.seq;
    S->seq_episode = ep;
    S->run_t0 = S->node.now_us;
    S->steps0 = E->total; /* the speed line counts the steps since here */
    for (int i = 0; i < S->n; i++)
        S->last_seen[i] = S->node.now_us; /* they answered the recovery just now */
    if (m.done) {
        cov_state_t_decode_cleanup(&m);
        S->run_us = 0;
        S->phase = COV_SIM_END;
        S->end_t0 = S->node.now_us;
        publish_state(S, 1);
        return;
    }
    E->ph = m.phase;
    E->w = E->P.world[E->ph];
    /* a random field: the episode's own, replayed from the seed */
    cov_error fe;
    if (cov_episodes_field_of(E, ep, &fe)) {
        cov_state_t_decode_cleanup(&m);
        fail(S, 1, "covsim: error: %s\n", fe.msg);
        return;
    }
    E->t = m.step;
    memset(&E->s, 0, sizeof E->s);
    memset(&E->start, 0, sizeof E->start);
    for (int i = 0; i < S->n; i++) {
        E->s.p[i] = (cov_pos){(uint8_t)m.x[i], (uint8_t)m.y[i], (uint8_t)m.z[i]};
        E->start.p[i] = (cov_pos){(uint8_t)m.start_x[i], (uint8_t)m.start_y[i],
                                  (uint8_t)m.start_z[i]};
        E->r[i] = m.reward[i];
    }
    E->optimal = cov_optimal_get(&E->P.opt[E->ph], &E->start, &E->optimal_exact);
    E->prev_joint = m.prev_joint;
    E->success = m.terminal != 0;
    E->truncated = m.truncated != 0;
    E->reward = m.episode_reward;
    E->lp = (uint32_t)m.episode_lp;
    cov_state_t_decode_cleanup(&m);
    fprintf(stderr, "covsim: recovered at episode %d step %d from the drones' last state\n",
            E->ep, E->t);
    begin_step(S);
}

static void poll_recover(cov_simnode *S)
{
    cov_node_heartbeat(&S->node, 0, 0, "recovering", 0);
    /* every drone of the team of the latest state heard of (a team that
     * changes: a lost drone has ended, a joining one may not have begun),
     * and the drones of both teams at least */
    const int both = S->c->phase[1].drones < S->c->drones ? S->c->phase[1].drones : S->c->drones;
    const int need = S->bestlen > 0 ? cov_config_drones_at(S->c, S->best_ep) : S->c->drones;
    int all = 1;
    for (int i = 0; i < (need > both ? need : both); i++)
        all &= S->recovered[i];
    if (all) {
        if (S->bestlen > 0) {
            restore(S);
        } else { /* no drone has a state: the run had not begun */
            S->phase = COV_SIM_START;
            S->t_init = S->node.now_us;
        }
        return;
    }
    if ((double)(S->node.now_us - S->t_init) * 1e-6 > S->o->start_s) {
        char list[128] = "";
        for (int i = 0; i < S->n; i++) {
            if (!S->recovered[i])
                snprintf(list + strlen(list), sizeof list - strlen(list), " %d", i);
        }
        fprintf(stderr, "covsim: error: drone(s)%s did not answer the recovery within %.1f s\n",
                list, S->o->start_s);
        finish(S, 1);
    }
}

void cov_simnode_handle(cov_simnode *S, const char *channel, const void *data, int len)
{
    if (S->phase == COV_SIM_OVER || !data || len <= 0)
        return;
    if (!strcmp(channel, "COV_ACTION"))
        on_action(S, data, len);
    else if (!strcmp(channel, "COV_DIGEST"))
        on_digest(S, data, len);
    else if (!strcmp(channel, "COV_HEARTBEAT"))
        on_heartbeat(S, data, len);
    else if (!strcmp(channel, "COV_RECOVER"))
        on_recover(S, data, len);
}

static void on_lcm(const lcm_recv_buf_t *rb, const char *channel, void *user)
{
    cov_simnode *S = user;
    if (cov_node_drop(&S->node))
        return;
    cov_simnode_handle(S, channel, rb->data, (int)rb->data_size);
}

int cov_simnode_init(cov_simnode *S, const cov_config *c, const cov_node_opts *o, lcm_t *lcm,
                     int64_t now_us, cov_error *e)
{
    memset(S, 0, sizeof *S);
    S->c = c;
    S->o = o;
    S->n = c->drones;
    S->rc = COV_NODE_RUNNING;
    S->phase = o->rejoin ? COV_SIM_RECOVER : COV_SIM_START;
    cov_node_init(&S->node, lcm, o, "covsim", -1, now_us);
    S->node.unauthed = on_unauthed;
    S->node.unauthed_user = S;
    S->words = (c->nx * c->ny + 63) / 64;
    S->state_size = cov_wire_state_size(S->n, c->nz, S->words);
    S->action_size = cov_wire_action_size();
    S->digest_size = cov_wire_digest_size(S->n);
    if (cov_episodes_init(&S->E, c, e))
        return -1;
    if (o->journal && !(S->journal = cov_evlog_append(o->journal, e)))
        return -1;
    if (o->resume) {
        /* the streams and the count of the checkpoint's run */
        cov_agent *a = calloc(1, sizeof *a);
        cov_agent_params p;
        cov_agent_params_from(c, 0, &p);
        cov_ckpt_state st;
        int bad = !a || cov_agent_new(a, &p) != COV_AGENT_OK ||
                  cov_ckpt_load_agent(o->resume, c, a, 1, &st, e);
        cov_agent_free(a);
        free(a);
        if (bad)
            return -1;
        if (st.episodes_done >= c->episodes) {
            cov_error_set(e, "%s: already %d episodes trained; experiment.episodes is %d "
                          "(raise it with --episodes)", o->resume, st.episodes_done,
                          c->episodes);
            return -1;
        }
        S->E.ep = st.episodes_done;
        S->E.starts = st.starts;
        S->E.total = st.steps;
        S->seq_episode = st.episodes_done;
        S->resume_seed = st.seed;
    }
    set_team(S, cov_config_drones_at(c, S->E.ep)); /* the first episode's team */
    S->t_init = now_us;
    for (int i = 0; i < team_max(S); i++)
        S->last_seen[i] = now_us;
    if (cov_node_subscribe(&S->node, "COV_ACTION", on_lcm, S) ||
        cov_node_subscribe(&S->node, "COV_DIGEST", on_lcm, S) ||
        cov_node_subscribe(&S->node, "COV_HEARTBEAT", on_lcm, S) ||
        cov_node_subscribe(&S->node, "COV_RECOVER", on_lcm, S)) {
        cov_error_set(e, "cannot subscribe to the LCM channels");
        return -1;
    }
    return 0;
}

void cov_simnode_fini(cov_simnode *S)
{
    cov_error e;
    if (S->journal && cov_evlog_close(S->journal, &e))
        fprintf(stderr, "covsim: %s\n", e.msg);
    S->journal = NULL;
    cov_node_fini(&S->node);
    cov_episodes_fini(&S->E);
}

static void poll_start(cov_simnode *S)
{
    const cov_node_opts *o = S->o;
    int up = 1;
    for (int i = 0; i < S->n; i++)
        up &= S->started[i];
    if (up) {
        /* the run, once, before the first state: the log's first message */
        cov_error e;
        cov_sink sink = {publish_sink, &S->node, S->node.run};
        cov_run_info info = {"train", S->o->resume, S->E.ep, S->E.ep, 0,
                             S->o->resume ? S->resume_seed : S->c->seed};
        if (cov_emit_run(&sink, S->c, &info, &e)) {
            fail(S, 2, "covsim: %s\n", e.msg);
            return;
        }
        S->run_t0 = S->node.now_us;
        begin_episode(S);
        return;
    }
    if ((double)(S->node.now_us - S->t_init) * 1e-6 > o->start_s) {
        char list[128] = "";
        for (int i = 0; i < S->n; i++) {
            if (!S->started[i])
                snprintf(list + strlen(list), sizeof list - strlen(list), " %d", i);
        }
        fprintf(stderr, "covsim: error: drone(s)%s never started (no heartbeat within "
                "%.1f s)\n", list, o->start_s);
        finish(S, 1);
        return;
    }
    cov_node_heartbeat(&S->node, 0, 0, "waiting for drones to start", 0);
}

/* Resends the state until answered; names a silent drone, and gives up on it
 * after the fail timeout. */
static void poll_wait(cov_simnode *S)
{
    const cov_node_opts *o = S->o;
    const int64_t now = S->node.now_us;
    cov_node_heartbeat(&S->node, S->E.ep, S->E.t, "waiting for drones", 0);
    if (now - S->last_pub >= (int64_t)o->resend_ms * 1000 && S->outlen > 0) {
        cov_node_publish(&S->node, "COV_STATE", S->out, S->outlen);
        S->node.resent++;
        S->last_pub = now;
    }
    const char *what = S->phase == COV_SIM_ACTIONS ? "action" : "theta digest";
    double waited = (double)(now - S->wait_t0) * 1e-6, most = -1.0;
    int culprit = -1;
    for (int i = 0; i < S->n; i++) {
        if (S->have[i])
            continue;
        double silent = (double)(now - S->last_seen[i]) * 1e-6;
        if (silent > o->warn_s && !S->warned[i]) {
            fprintf(stderr, "covsim: drone %d silent for %.1f s (waiting for its %s for "
                    "episode %d step %d)\n", i, silent, what, S->E.ep, S->E.t);
            S->warned[i] = 1;
        }
        /* the most silent drone is the one to blame, not one waiting for it */
        if (silent > most) {
            most = silent;
            culprit = i;
        }
    }
    if (culprit >= 0 && (most > o->fail_s || waited > o->fail_s)) {
        int mute = most > o->warn_s;
        fprintf(stderr, "covsim: error: drone %d %s for %.1f s; giving up at episode %d "
                "step %d (waiting for its %s)\n", culprit, mute ? "silent" : "has not answered",
                mute ? most : waited, S->E.ep, S->E.t, what);
        finish(S, 1);
    }
}

static void report_end(cov_simnode *S)
{
    const cov_config *c = S->c;
    cov_node_heartbeat(&S->node, c->episodes, 0, "done", 1);
    double run_s = (double)S->run_us * 1e-6;
    uint64_t total = S->E.total, mine = total - S->steps0;
    /* one line scripts read (covbench lcm), even with --quiet: from the
     * first state (or the recovery) to the last episode summary */
    fprintf(stderr, "covsim: run: %llu steps in %.3f s (%.0f steps/s)%s\n",
            (unsigned long long)mine, run_s, run_s > 0 ? (double)mine / run_s : 0.0,
            S->steps0 ? " since the recovery" : "");
    /* the protocol alone, even with --quiet (covbench lcm reads it) */
    uint64_t below = 0, half = S->proto_steps / 2, p99 = S->proto_steps - S->proto_steps / 100;
    int med = -1, q99 = -1;
    for (int b = 0; b <= COV_LAT_BUCKETS; b++) {
        below += S->lat[b];
        if (med < 0 && below > half)
            med = b;
        if (q99 < 0 && below >= p99)
            q99 = b;
    }
    if (S->proto_steps > 0)
        fprintf(stderr, "covsim: protocol: %llu round trips in %.3f s (%.0f steps/s); step "
                "latency median %d us, p99 %d%s us\n", (unsigned long long)S->proto_steps,
                (double)S->proto_us * 1e-6,
                S->proto_us > 0 ? (double)S->proto_steps / ((double)S->proto_us * 1e-6) : 0.0,
                med * 5 + 5, q99 * 5 + 5, q99 == COV_LAT_BUCKETS ? "+" : "");
    if (!S->node.quiet)
        fprintf(stderr, "covsim: %d episodes, %llu steps; ignored %lld malformed or foreign "
                "messages, dropped %lld on purpose, resent %lld; rejected %lld without a valid "
                "MAC or replayed\n", c->episodes,
                (unsigned long long)total, (long long)S->node.ignored,
                (long long)S->node.dropped, (long long)S->node.resent,
                (long long)S->node.rejected);
    finish(S, 0);
}

static void poll_end(cov_simnode *S)
{
    const int64_t now = S->node.now_us;
    int all = 1;
    for (int i = 0; i < S->n; i++)
        all &= S->finished[i];
    if (all) {
        report_end(S);
        return;
    }
    if ((double)(now - S->end_t0) * 1e-6 > S->o->fail_s) {
        fprintf(stderr, "covsim: warning: not every drone confirmed the end of the run\n");
        report_end(S);
        return;
    }
    if (now - S->last_pub >= 20000)
        publish_state(S, 1);
    cov_node_heartbeat(&S->node, S->c->episodes, 0, "ending", 0);
}

void cov_simnode_poll(cov_simnode *S, int64_t now_us)
{
    S->node.now_us = now_us;
    if (S->phase == COV_SIM_OVER)
        return;
    if (S->foreign == 1 && S->foreign_last_us - S->foreign_first_us >= COV_FOREIGN_US) {
        /* it keeps publishing: a configuration error for the younger run */
        int64_t mine = S->foreign_my_age_us, theirs = S->foreign_age_us;
        int younger = mine + COV_FOREIGN_TIE_US < theirs ||
                      (mine <= theirs + COV_FOREIGN_TIE_US && S->node.run < S->foreign_run);
        if (younger) {
            /* another port, not another group: LCM binds the port on every
             * address, and Linux delivers every group joined on the host to
             * every socket bound to that port; 10 ports up clears both runs'
             * hot-path buses (port + 1, + 2) */
            const char *url = cov_lcm_url(S->o);
            char other[1024];
            cov_error e;
            if (cov_lcm_bus_url(url, 10, other, sizeof other, &e) <= 0)
                snprintf(other, sizeof other, "udpm://239.255.76.67:7677?ttl=0");
            fprintf(stderr, "covsim: error: another run (run id %lld, its simulator up for "
                    "%.1f s) is already using this LCM network (%s); this run (id %lld) "
                    "stops. Give each run its own network with --lcm-url: another port at "
                    "least 3 away (another group on the same port is not enough), e.g. "
                    "--lcm-url '%s'\n",
                    (long long)S->foreign_run, (double)theirs * 1e-6, url,
                    (long long)S->node.run, other);
            finish(S, 2);
            return;
        }
        /* the other run is the younger: it stops; this one goes on */
        S->foreign = 2;
    }
    switch (S->phase) {
    case COV_SIM_RECOVER:
        poll_recover(S);
        break;
    case COV_SIM_START:
        poll_start(S);
        break;
    case COV_SIM_ACTIONS:
    case COV_SIM_DIGESTS:
        poll_wait(S);
        break;
    case COV_SIM_END:
        poll_end(S);
        break;
    case COV_SIM_OVER:
        break;
    }
}

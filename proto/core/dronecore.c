/* The drone's side of the protocol, portable (cov/dronecore.h). For each
 * state, Algorithm 1's step (cov/team.h): what the cameras see, the
 * transition that led to it learned on every copy of theta from the rewards
 * the state carries (the same errors every drone computes), then the joint
 * action computed and the drone's own component sent. At the end of an episode: the digest of every copy. A
 * repeated state is answered again (the answer was lost). */
#include "cov/dronecore.h"

#include <string.h>

#include "cov/frame.h"
#include "cov/moves.h"
#include "cov/team.h"

void cov_dronecore_init(cov_dronecore *D, cov_agent *ag, int episodes, int first_ep,
                        int64_t run, const cov_dronecore_io *io, int64_t *ignored,
                        int64_t *resent)
{
    memset(D, 0, sizeof *D);
    D->ag = ag;
    D->n = ag->p.n;
    D->id = ag->p.id;
    D->nx = ag->p.nx;
    D->ny = ag->p.ny;
    D->nz = ag->p.nz;
    D->episodes = episodes;
    D->run = run;
    D->io = *io;
    D->ignored = ignored;
    D->resent = resent;
    D->phase = COV_DC_RUN;
    D->ep = first_ep;
    D->seq_digest = first_ep;
    D->ans_ep = D->ans_t = -1;
    D->learned_ep = D->learned_t = -1;
    D->recover_sent = -1;
    D->key_sender = -1;
    D->change_ep = -1;
    D->team[0] = D->team[1] = D->n;
    for (int i = 0; i < COV_MAX_DRONES; i++) {
        D->peer_seen[i] = -1;
        D->served_at[i] = -1;
    }
    cov_dronecore_snapshot(D);
}

void cov_dronecore_team_change(cov_dronecore *D, int change_ep, int n_before, int n_after)
{
    D->change_ep = change_ep;
    D->team[0] = n_before;
    D->team[1] = n_after;
    D->waiting = D->id >= cov_dronecore_team_at(D, D->ep);
}

void cov_dronecore_set_agent(cov_dronecore *D, cov_agent *ag)
{
    D->ag = ag;
    D->n = ag->p.n;
}

int64_t cov_dronecore_utime(const cov_dronecore *D)
{
    return (int64_t)D->ag->steps * COV_UTIME_STEP_US;
}

static void stop(cov_dronecore *D, enum cov_dronecore_error e)
{
    if (D->error == COV_DC_OK)
        D->error = e;
    D->phase = COV_DC_OVER;
}

static void head(const cov_dronecore *D, cov_msg_head *h, int64_t seq)
{
    h->utime = cov_dronecore_utime(D);
    h->episode = D->ep;
    h->step = D->t;
    h->sender = D->id;
    h->seq = seq;
    h->run = D->run;
}

/* The answer to the state of (ep, t), kept to be sent again on a repeat. */
static void answer(cov_dronecore *D, int channel, int len)
{
    if (len <= 0)
        return;
    D->out_ch = channel;
    D->outlen = len;
    D->ans_ep = D->ep;
    D->ans_t = D->t;
    D->io.send(D->io.ctx, channel, D->out, len);
}

void cov_dronecore_snapshot(cov_dronecore *D)
{
    cov_agent_get_learning(D->ag, &D->snap);
    D->snap_ep = D->ep;
    D->snap_t = D->t;
}

/* The decision at (ep, t) was taken (cov_team_on_state): this drone's
 * component sent, the joint action kept for the next state's check. */
static void send_action(cov_dronecore *D, const cov_state *s, const cov_team_out *o)
{
    uint8_t act[COV_MAX_DRONES];
    cov_joint_decode(D->n, o->d.joint, act);
    cov_msg_action m;
    memset(&m, 0, sizeof m);
    head(D, &m.h, D->seq_action++);
    m.action = (int8_t)act[D->id];
    m.joint = o->d.joint;
    m.epsilon = o->eps;
    m.explored = (int8_t)o->d.explored;
    m.used_lp = (int8_t)o->d.used_lp;
    m.lp_status = (int8_t)o->d.lp_status;
    answer(D, COV_CH_ACTION, cov_msg_action_encode(D->out, (int)sizeof D->out, &m));
    D->s_prev = *s;
    D->a_prev = o->d.joint;
    D->decided = 1;
    D->last = o->d;
    D->last_cost = o->cost;
}

/* The end of episode D->ep (the agent's own end of it is cov_team_on_state's):
 * the digest of every copy, the caller's hook (drone 0's evaluation). */
static void send_digest(cov_dronecore *D)
{
    cov_msg_digest m;
    memset(&m, 0, sizeof m);
    head(D, &m.h, D->seq_digest++);
    m.total_steps = (int64_t)D->ag->steps;
    m.n_drones = (int8_t)D->n;
    for (int j = 0; j < D->n; j++)
        m.digest[j] = (int64_t)cov_agent_digest(D->ag, j);
    answer(D, COV_CH_DIGEST, cov_msg_digest_encode(D->out, (int)sizeof D->out, &m));
    if (D->io.episode_ended && D->io.episode_ended(D->io.ctx, D->ep)) {
        stop(D, COV_DC_HOOK);
        return;
    }
    D->ep++;
    D->t = 0;
}

/* Algorithm 1's step at the state (D->ep, D->t) (cov_team_on_state), then
 * its answer: the action, or at the end of an episode the digest. */
static void step(cov_dronecore *D, cov_team_in *in)
{
    cov_team_out o;
    in->counter = D->io.counter;
    in->counter_ctx = D->io.ctx;
    cov_team_on_state(D->ag, in, &o);
    if (o.status == COV_TEAM_TD_NOT_FINITE) {
        D->err_episode = D->ep;
        D->err_step = D->t;
        D->err_a = o.bad;
        stop(D, COV_DC_TD_NOT_FINITE);
        return;
    }
    /* what a peer that rejoins here continues from */
    D->snap = o.before;
    D->snap_ep = D->ep;
    D->snap_t = D->t;
    if (o.status == COV_TEAM_ENDED) {
        send_digest(D);
        return;
    }
    send_action(D, in->s, &o);
    D->t++;
}

static void end_run(cov_dronecore *D)
{
    if (D->io.run_ends && D->io.run_ends(D->io.ctx)) {
        stop(D, COV_DC_HOOK);
        return;
    }
    D->phase = COV_DC_END;
    cov_dronecore_snapshot(D); /* a drone that rejoins now lands at the end */
}

static void join(cov_dronecore *D)
{
    if (!D->io.join) {
        stop(D, COV_DC_CANNOT_JOIN);
        return;
    }
    if (D->io.join(D->io.ctx))
        stop(D, COV_DC_HOOK);
}

/* strcmp's equality, without the library (the core references only
 * memset / memcpy, see port/check_symbols.cmake) */
static int same(const char *a, const char *b)
{
    while (*a && *a == *b) {
        a++;
        b++;
    }
    return *a == *b;
}

static int finite(double v)
{
    return v - v == 0.0; /* false for an infinity and a NaN */
}

int cov_dronecore_state(cov_dronecore *D, const uint8_t *data, int len)
{
    D->decided = 0;
    if (D->phase == COV_DC_OVER)
        return 0;
    cov_msg_state m;
    const int words = (D->nx * D->ny + 63) / 64;
    /* the team of the episode this drone expects, else (a team that
     * changes) the other one: the state's own must be its episode's */
    int mn = cov_dronecore_team_at(D, D->ep);
    if (cov_msg_state_decode(data, len, mn, D->nz, words, &m)) {
        const int other = D->change_ep < 0 ? mn : mn == D->team[0] ? D->team[1] : D->team[0];
        if (other == mn || cov_msg_state_decode(data, len, other, D->nz, words, &m)) {
            (*D->ignored)++;
            return 0;
        }
        mn = other;
    }
    int ok = m.h.run == D->run && m.h.sender == -1 && m.h.episode >= 0 &&
             m.h.episode <= D->episodes && m.h.step >= 0 && m.total_steps >= 0 &&
             m.prev_joint >= -1 && m.prev_joint < cov_joint_count(mn) &&
             (m.done || cov_dronecore_team_at(D, m.h.episode) == mn);
    /* the camera: half-widths within the grid; the images: no bit past it */
    int half[COV_MAX_Z];
    const int span = D->nx > D->ny ? D->nx : D->ny;
    for (int k = 0; ok && k < D->nz; k++) {
        ok = m.half[k] >= 0 && m.half[k] <= span;
        half[k] = m.half[k];
    }
    for (int b = D->nx * D->ny; ok && b < 64 * words; b++)
        ok = !((m.seen_foi[b >> 6] | m.seen[b >> 6]) >> (b & 63) & 1u);
    /* the field's cells seen are cells seen */
    for (int k = 0; ok && k < words; k++)
        ok = (m.seen_foi[k] & ~m.seen[k]) == 0;
    cov_state s;
    memset(&s, 0, sizeof s);
    for (int i = 0; ok && i < mn; i++) {
        ok = m.x[i] >= 0 && m.x[i] < D->nx && m.y[i] >= 0 && m.y[i] < D->ny && m.z[i] >= 1 &&
             m.z[i] < D->nz && finite(m.reward[i]);
        s.p[i].x = (uint8_t)m.x[i];
        s.p[i].y = (uint8_t)m.y[i];
        s.p[i].z = (uint8_t)m.z[i];
    }
    if (!ok) {
        (*D->ignored)++;
        return 0;
    }
    {   /* the latest state, for a simulator that restarts */
        int ep = m.done ? D->episodes : m.h.episode, t = m.done ? 0 : m.h.step;
        if (len <= (int)sizeof D->last_state &&
            (D->last_len == 0 || ep > D->last_ep || (ep == D->last_ep && t >= D->last_t))) {
            memcpy(D->last_state, data, (size_t)len);
            D->last_len = len;
            D->last_ep = ep;
            D->last_t = t;
        }
    }
    if (D->phase == COV_DC_JOIN && D->id >= cov_dronecore_team_at(D, m.h.episode) && !m.done) {
        /* restarted before the change that brings it in: it waits */
        D->phase = COV_DC_RUN;
        D->waiting = 1;
        return 1;
    }
    if (D->phase == COV_DC_JOIN)
        return 1;
    if (D->waiting) {
        /* not in the team yet: the change brings it in as a drone that
         * rejoins; a run that ends first ends it too */
        if (m.done) {
            D->waiting = 0;
            D->left = 1;
            D->phase = COV_DC_END;
        } else if (D->id < cov_dronecore_team_at(D, m.h.episode)) {
            D->waiting = 0;
            D->err_episode = m.h.episode;
            D->err_step = m.h.step;
            join(D);
        }
        return 1;
    }
    if (m.done) {
        /* the end of the run, once this drone has seen every episode */
        if (D->phase == COV_DC_RUN && D->ep == D->episodes && m.h.episode == D->episodes)
            end_run(D);
        else if (D->phase == COV_DC_RUN && m.h.episode == D->episodes)
            join(D); /* behind at the very end: join at the end */
        else if (D->phase != COV_DC_END)
            (*D->ignored)++;
        return 1;
    }
    if (D->phase != COV_DC_RUN)
        return 1;
    if (m.h.episode == D->ans_ep && m.h.step == D->ans_t) {
        /* a repeat of the state answered last: the answer was lost */
        D->io.send(D->io.ctx, D->out_ch, D->out, D->outlen);
        (*D->resent)++;
        return 1;
    }
    if (m.h.episode > D->ep || (m.h.episode == D->ep && m.h.step > D->t)) {
        /* the run is past the state this drone expects: it fell behind (a
         * peer served it a learning state older than the simulator's) and
         * joins again */
        D->err_episode = m.h.episode;
        D->err_step = m.h.step;
        join(D);
        return 1;
    }
    if ((m.h.step == 0) != (m.prev_joint == -1)) {
        (*D->ignored)++; /* decodes, but contradicts the protocol: counted */
        return 1;
    }
    if (m.h.episode != D->ep || m.h.step != D->t)
        return 1; /* an older repeat */
    if (m.h.step == 0 && D->id >= mn) {
        /* the team changed without this drone: it leaves the run */
        D->left = 1;
        D->phase = COV_DC_END;
        return 1;
    }
    cov_team_in in;
    memset(&in, 0, sizeof in);
    in.s = &s;
    in.half = half;
    in.seen = m.seen_foi;
    in.seen_all = m.seen;
    if (m.h.step == 0) {
        if (D->io.episode_starts && D->io.episode_starts(D->io.ctx, D->ep)) {
            stop(D, COV_DC_HOOK);
            return 1;
        }
        if (D->n != mn) { /* a team that changed: the agent must be the new team's */
            D->err_episode = D->ep;
            D->err_a = D->n;
            D->err_b = mn;
            stop(D, COV_DC_TEAM);
            return 1;
        }
        /* after the boundary's checkpoint (as covtrain's), before the decision */
        in.first = 1;
        if (m.h.episode == D->learned_ep && m.h.step == D->learned_t) {
            /* rejoined here: the peer's learning state has seen this state
             * (its map and the team's recent path hold it already) */
            D->learned_ep = D->learned_t = -1;
            in.learned = 1;
        }
        step(D, &in);
        return 1;
    }
    if (D->n != mn) {
        (*D->ignored)++; /* another team's state within the episode */
        return 1;
    }
    in.s_prev = &D->s_prev;
    in.joint_prev = D->a_prev;
    in.r = m.reward;
    in.terminal = m.terminal;
    in.over = m.terminal || m.truncated;
    if (m.h.episode == D->learned_ep && m.h.step == D->learned_t) {
        /* rejoined here: the peer's learning state holds this transition
         * (observing the state again changes nothing: a drone that rejoined
         * here has it in its peer's map already) */
        D->learned_ep = D->learned_t = -1;
        in.learned = 1;
        step(D, &in);
        return 1;
    }
    if (m.prev_joint != D->a_prev) {
        D->err_episode = m.h.episode;
        D->err_step = m.h.step;
        D->err_a = m.prev_joint;
        D->err_b = D->a_prev;
        stop(D, COV_DC_DIVERGED);
        return 1;
    }
    /* every drone's TD error for (s_{t-1}, A_{t-1}, r, s_t), on every copy */
    step(D, &in);
    return 1;
}

/* A restarted simulator asks for the last state: this drone's, as received. */
static void send_recover(cov_dronecore *D, int64_t now)
{
    if (D->recover_sent >= 0 && now - D->recover_sent < 50000)
        return;
    D->recover_sent = now;
    cov_msg_head h;
    head(D, &h, 0);
    h.episode = D->last_len ? D->last_ep : -1;
    h.step = D->last_len ? D->last_t : -1;
    uint8_t buf[COV_DRONECORE_MSG_MAX + 64];
    int len = cov_msg_recover_encode(buf, (int)sizeof buf, &h, D->last_state, D->last_len);
    if (len > 0)
        D->io.send(D->io.ctx, COV_CH_RECOVER, buf, len);
}

int cov_dronecore_heartbeat(cov_dronecore *D, const uint8_t *data, int len, int64_t now_us,
                            int *peer)
{
    cov_msg_heartbeat m;
    if (cov_msg_heartbeat_decode(data, len, &m)) {
        (*D->ignored)++;
        return COV_DC_HB_NONE;
    }
    if (m.h.run != D->run || D->phase == COV_DC_OVER || D->left)
        return COV_DC_HB_NONE;
    int j = m.h.sender;
    if (j == -1) {
        if (same(m.status, "recovering") && D->phase != COV_DC_JOIN)
            send_recover(D, now_us);
        return COV_DC_HB_NONE;
    }
    if (j < 0 || j >= D->n || j == D->id)
        return COV_DC_HB_NONE;
    D->peer_seen[j] = now_us;
    D->peer_joining[j] = same(m.status, "joining");
    if (!D->peer_joining[j] || (D->phase != COV_DC_RUN && D->phase != COV_DC_END) ||
        D->waiting)
        return COV_DC_HB_NONE;
    /* the lowest live drone id serves it, at most every 50 ms */
    for (int i = 0; i < D->n; i++) {
        if (i == j)
            continue;
        int live = i == D->id || (D->peer_seen[i] >= 0 && now_us - D->peer_seen[i] < 1000000 &&
                                  !D->peer_joining[i]);
        if (!live)
            continue;
        if (i != D->id)
            return COV_DC_HB_NONE; /* a lower id serves */
        break;
    }
    if (D->served_at[j] >= 0 && now_us - D->served_at[j] < 50000)
        return COV_DC_HB_NONE;
    D->served_at[j] = now_us;
    *peer = j;
    return COV_DC_HB_SERVE;
}

int cov_dronecore_send_theta(cov_dronecore *D, int j, int purpose, int to, int part_max,
                             uint8_t *buf, int cap)
{
    if (part_max < 1)
        return -1;
    const int total = cov_agent_theta_len(D->ag);
    const int parts = (total + part_max - 1) / part_max;
    if (cap < cov_msg_theta_size(part_max < total ? part_max : total))
        return -1;
    const cov_real *th = cov_agent_theta(D->ag, j);
    const uint64_t digest = cov_agent_digest(D->ag, j);
    for (int p = 0; p < parts; p++) {
        int off = p * part_max;
        int cnt = total - off < part_max ? total - off : part_max;
        cov_msg_theta m;
        memset(&m, 0, sizeof m);
        head(D, &m.h, D->seq_theta++);
        m.h.episode = purpose ? D->snap_ep : D->episodes;
        m.h.step = purpose ? D->snap_t : 0;
        m.purpose = (int8_t)purpose;
        m.for_drone = purpose ? to : -1;
        m.steps = (int64_t)D->snap.steps;
        m.rng_state = (int64_t)D->snap.shared.state;
        m.rng_inc = (int64_t)D->snap.shared.inc;
        m.lp_solves = (int32_t)D->snap.lp_solves;
        m.lp_failures = (int32_t)D->snap.lp_failures;
        m.learn_episodes = (int64_t)D->snap.episodes;
        m.drone = j;
        m.digest = (int64_t)digest;
        m.total = total;
        m.part = p;
        m.parts = parts;
        m.offset = off;
        m.count = cnt;
        int len = cov_msg_theta_encode(buf, cap, &m, th + off);
        if (len > 0)
            D->io.send(D->io.ctx, COV_CH_THETA, buf, len);
    }
    return 0;
}

void cov_dronecore_join(cov_dronecore *D, uint8_t *got, int parts)
{
    memset(got, 0, (size_t)D->n * (size_t)parts);
    D->key_sender = -1;
    D->phase = COV_DC_JOIN;
}

int cov_dronecore_theta(cov_dronecore *D, const uint8_t *data, int len, cov_real *stage,
                        uint8_t *got, int part_max)
{
    if (D->phase != COV_DC_JOIN || part_max < 1)
        return 0;
    cov_msg_theta m;
    const uint8_t *vals;
    if (cov_msg_theta_decode(data, len, part_max, &m, &vals)) {
        (*D->ignored)++;
        return 0;
    }
    const int total = cov_agent_theta_len(D->ag);
    const int parts = (total + part_max - 1) / part_max;
    int ok = m.h.run == D->run && m.purpose == 1 && m.for_drone == D->id &&
             m.h.sender >= 0 && m.h.sender < D->n && m.h.sender != D->id && m.drone >= 0 &&
             m.drone < D->n && m.total == total && m.parts == parts && m.part >= 0 &&
             m.part < m.parts && m.offset == m.part * part_max &&
             m.count == (total - m.offset < part_max ? total - m.offset : part_max) &&
             m.h.episode >= 0 && m.h.episode <= D->episodes && m.h.step >= 0 && m.steps >= 0 &&
             (m.rng_inc & 1) == 1;
    for (int k = 0; ok && k < m.count; k++)
        ok = finite(cov_msg_f64(vals + 8 * k));
    if (!ok) {
        if (m.for_drone == D->id)
            (*D->ignored)++;
        return 0;
    }
    if (m.h.sender != D->key_sender || m.h.episode != D->key_ep || m.h.step != D->key_t ||
        m.steps != D->key_steps) {
        memset(got, 0, (size_t)D->n * (size_t)parts); /* another snapshot: start again */
        D->key_sender = m.h.sender;
        D->key_ep = m.h.episode;
        D->key_t = m.h.step;
        D->key_steps = m.steps;
    }
    D->snap.steps = (uint64_t)m.steps;
    D->snap.shared.state = (uint64_t)m.rng_state;
    D->snap.shared.inc = (uint64_t)m.rng_inc;
    D->snap.lp_solves = (uint32_t)m.lp_solves;
    D->snap.lp_failures = (uint32_t)m.lp_failures;
    D->snap.episodes = m.learn_episodes >= 0 ? (uint64_t)m.learn_episodes : 0;
    cov_real *dst = stage + (size_t)m.drone * (size_t)total + (size_t)m.offset;
    for (int k = 0; k < m.count; k++)
        dst[k] = (cov_real)cov_msg_f64(vals + 8 * k);
    got[m.drone * parts + m.part] = 1;
    /* a whole copy must have the digest its sender computed */
    int whole = 1;
    for (int p = 0; p < parts; p++)
        whole &= got[m.drone * parts + p];
    if (whole &&
        cov_theta_digest(stage + (size_t)m.drone * (size_t)total, total) != (uint64_t)m.digest) {
        memset(got, 0, (size_t)D->n * (size_t)parts);
        D->key_sender = -1;
        (*D->ignored)++;
        return 0;
    }
    for (int k = 0; k < D->n * parts; k++)
        if (!got[k])
            return 0;
    /* Watkins's trace lives within an episode and is not in the snapshot:
     * mid-episode, a copy without it would learn other bits than its peers
     * (at a start, t = 0, every trace is empty). Refused loudly. */
    if (D->key_t > 0 && D->ag->p.method == COV_METHOD_IMPROVED && D->ag->p.lambda > 0.0) {
        stop(D, COV_DC_TRACE_JOIN);
        return 0;
    }
    const cov_real *th[COV_MAX_DRONES] = {0};
    for (int j = 0; j < D->n; j++)
        th[j] = stage + (size_t)j * (size_t)total;
    if (cov_agent_restore(D->ag, &D->snap, th) != COV_AGENT_OK) {
        memset(got, 0, (size_t)D->n * (size_t)parts);
        D->key_sender = -1;
        (*D->ignored)++;
        return 0;
    }
    /* rejoined: the next state is (key_ep, key_t), its transition learned */
    D->ep = D->key_ep;
    D->t = D->key_t;
    D->learned_ep = D->key_ep;
    D->learned_t = D->key_t;
    D->snap_ep = D->key_ep;
    D->snap_t = D->key_t;
    D->ans_ep = D->ans_t = -1;
    D->seq_digest = D->ep;
    D->seq_action = (int64_t)D->snap.steps;
    D->phase = COV_DC_RUN;
    return 1;
}

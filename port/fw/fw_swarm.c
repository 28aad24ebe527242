/* Target firmware of a big team's flight computer (preset cortex-m7-swarm):
 * one drone of 8 on 32 x 32 x 4 with method = improved and the global
 * reward (identical, shared tables; the decision on the coordination
 * graph), its whole agent in 384 KB.
 *
 * The agent is placed as a flight computer would: the cov_agent and a
 * workspace region of SWARM_AGENT_BYTES - sizeof(cov_agent) bytes, of which
 * it uses cov_agent_mem_size(p) (its method's tables for this team and
 * grid; the bound at the build's maxima, cov_agent_static, would not fit:
 * it holds un-shared tables for every drone). Prints
 *   sizeof(cov_agent) N   the agent and the workspace it uses, N <= 393216
 * and the workspace's parts.
 *
 * Then replays the host's vectors (port/vectors/swarm8.h, covswarmvec): from
 * the window's learning state and theta, each state as it arrives at the
 * drone (cov_team_on_state: its camera's images, the TD errors of the step
 * into it, the decision), every result equal to the host's bit for bit: the
 * decision (joint action, explored, ties), epsilon, the correlation device,
 * every TD error, theta's digest. It counts the instructions of each
 * decision (QEMU -icount, cov/port.h), and of greedy decisions alone
 * (epsilon 0) at every state of the window, and the decisions the graph's
 * pool could not hold (graph_overflows, as the host's).
 * Exit status: 0 all bits equal and the agent fits, 1 otherwise. */
#include <stdint.h>
#include <string.h>

#include "cov/agent.h"
#include "cov/team.h"
#include "cov/port.h"
#include "cov/swarmvec.h"
#include "cov/vectors.h"
#include "fw_replay.h"
#include "../../agent/core/agent_impl.h" /* white-box: graph_overflows */

#include "swarm8.h"

_Static_assert(sizeof(cov_real) == 4, "the vectors hold IEEE single theta: COV_REAL_DOUBLE=OFF");

/* one drone's agent, everything included: 384 KB */
#define SWARM_AGENT_BYTES (384u * 1024u)

static cov_agent agent;
static _Alignas(8) unsigned char agent_ws[(SWARM_AGENT_BYTES - sizeof(cov_agent)) & ~(size_t)7];
_Static_assert(sizeof(cov_agent) + sizeof agent_ws <= SWARM_AGENT_BYTES, "the agent's region");

#define MAX_SAMPLES 512
static uint32_t st_greedy[MAX_SAMPLES], st_explored[MAX_SAMPLES], st_step[MAX_SAMPLES],
    st_g0[MAX_SAMPLES];

static void say_u(const char *a, uint64_t v, const char *b)
{
    cov_line l;
    l.len = 0;
    cov_line_str(&l, a);
    cov_line_u64(&l, v);
    cov_line_str(&l, b);
    cov_line_flush(&l);
}

/* "  MISMATCH at arrival T: field..." for a mismatching 64-bit field */
static int diff64(int t, const char *field, int who, uint64_t got, uint64_t want)
{
    return fw_diff64("arrival", t, field, who, got, want);
}

static uint64_t counter(void *ctx)
{
    (void)ctx;
    return cov_ticks_now();
}

static int place(const cov_swarm_run *v)
{
    const cov_agent_params *p = &v->p;
    cov_agent_mem m;
    if (cov_agent_mem_parts(p, &m)) {
        fw_say("  ERROR: ", "the vectors' parameters do not fit this build's maxima");
        return 1;
    }
    const uint64_t total = sizeof(cov_agent) + m.total;
    say_u("sizeof(cov_agent) ", total, "");
    cov_line l;
    l.len = 0;
    cov_line_str(&l, "  one drone's agent as placed: the cov_agent ");
    cov_line_u64(&l, sizeof(cov_agent));
    cov_line_str(&l, " + its workspace ");
    cov_line_u64(&l, m.total);
    cov_line_str(&l, " (cov_agent_mem_size, ");
    cov_line_i64(&l, p->n);
    cov_line_str(&l, " drones on ");
    cov_line_i64(&l, p->nx);
    cov_line_str(&l, "x");
    cov_line_i64(&l, p->ny);
    cov_line_str(&l, "x");
    cov_line_i64(&l, p->nz);
    cov_line_str(&l, ", shared tables, view, tiles ");
    cov_line_i64(&l, p->tiles);
    cov_line_str(&l, ") in a region of ");
    cov_line_u64(&l, SWARM_AGENT_BYTES);
    cov_line_str(&l, " bytes");
    cov_line_flush(&l);
    say_u("  memory theta (one copy: identical tables) ", m.theta, "");
    say_u("  memory fixed part ", m.fixed, "");
    say_u("  memory geometry (two states) ", m.geometry, "");
    say_u("  memory map (view) ", m.map, "");
    say_u("  memory trace ", m.trace, "");
    say_u("  memory stage game ", m.decision, "");
    say_u("  memory per-state tables ", m.tables, "");
    say_u("  memory coordination graph (COV_GRAPH_POOL " , COV_GRAPH_POOL, " entries)");
    say_u("    bytes ", m.graph, "");
    say_u("  memory LP workspace ", m.lp, "");
    say_u("  build maxima: cov_agent_static (not placed) ", sizeof(cov_agent_static), "");
    if (total > SWARM_AGENT_BYTES) {
        fw_say("  FAIL: ", "the agent does not fit its 384 KB");
        return 1;
    }
    if (cov_agent_init(&agent, p, agent_ws, sizeof agent_ws) != COV_AGENT_OK) {
        fw_say("  ERROR: ", "cov_agent_init rejected the vectors' parameters");
        return 1;
    }
    return 0;
}

static int replay(const cov_swarm_run *v, cov_samples *sg, cov_samples *sx, cov_samples *ss)
{
    const int n = v->p.n;
    fw_say("run ", v->name);
    fw_say("  source: ", v->source);
    if (v->format != COV_SWARM_VEC_FORMAT || n > COV_SWARM_VEC_DRONES) {
        fw_say("  ERROR: ", "vector format or team size not understood");
        return 1;
    }
    if (cov_agent_theta_len(&agent) != v->theta_len) {
        fw_say("  MISMATCH: ", "theta length");
        return 1;
    }
    const cov_real *th[COV_MAX_DRONES] = {0};
    th[0] = (const cov_real *)(const void *)v->theta0;
    if (cov_agent_restore(&agent, &v->learning0, th) != COV_AGENT_OK) {
        fw_say("  ERROR: ", "cov_agent_restore rejected the window's learning state");
        return 1;
    }
    if (diff64(-1, "digest of the starting theta", -1, cov_agent_digest(&agent, 0), v->digest0))
        return 1;
    cov_state prev, s;
    int64_t joint_prev = -1;
    int matched = 0, bad = 0, decisions = 0;
    memset(&prev, 0, sizeof prev);
    for (int t = 0; t < v->narrivals && !bad; t++) {
        const cov_swarm_arrival *e = &v->arrivals[t];
        fw_set_state(&s, e->s, n);
        double r[COV_MAX_DRONES];
        for (int i = 0; i < n; i++)
            r[i] = cov_vec_dbl(e->reward[i]);
        cov_team_in in;
        memset(&in, 0, sizeof in);
        in.s = &s;
        in.half = v->half;
        in.seen = e->seen;
        in.first = e->first;
        in.s_prev = &prev;
        in.joint_prev = (cov_joint)joint_prev;
        in.r = r;
        in.terminal = e->terminal;
        in.over = e->over;
        in.counter = counter;
        cov_team_out o;
        const uint64_t t0 = cov_ticks_now();
        cov_team_on_state(&agent, &in, &o);
        const uint64_t t1 = cov_ticks_now();
        bad |= diff64(t, "status", -1, (uint64_t)o.status, e->status);
        if (o.status == COV_TEAM_DECIDED) {
            bad |= diff64(t, "joint action", -1, (uint64_t)(int64_t)o.d.joint, (uint64_t)e->joint);
            bad |= diff64(t, "explored", -1, o.d.explored, e->explored);
            bad |= diff64(t, "used_lp", -1, o.d.used_lp, e->used_lp);
            bad |= diff64(t, "ties", -1, (uint64_t)(int64_t)o.d.ties, (uint64_t)(int64_t)e->ties);
            bad |= diff64(t, "epsilon", -1, cov_vec_bits64(o.eps), e->eps);
            const uint32_t ins = (uint32_t)cov_ticks_to_insn(o.cost);
            if (o.d.explored)
                cov_samples_add(sx, ins, t);
            else
                cov_samples_add(sg, ins, t);
            decisions++;
        }
        if (!e->first)
            for (int j = 0; j < n; j++)
                bad |= diff64(t, "TD error", j, cov_vec_bits64(o.delta[j]), e->delta[j]);
        bad |= diff64(t, "correlation device state", -1, agent.shared.state, e->rng_after);
        bad |= diff64(t, "theta digest", -1, cov_agent_digest(&agent, 0), e->digest);
        cov_samples_add(ss, (uint32_t)cov_ticks_to_insn(t1 - t0), t);
        prev = s;
        joint_prev = o.status == COV_TEAM_DECIDED ? (int64_t)o.d.joint : -1;
        if (!bad)
            matched++;
    }
    cov_line l;
    l.len = 0;
    cov_line_str(&l, "  arrivals bit-identical: ");
    cov_line_i64(&l, matched);
    cov_line_str(&l, " of ");
    cov_line_i64(&l, v->narrivals);
    cov_line_str(&l, " (");
    cov_line_i64(&l, decisions);
    cov_line_str(&l, " decisions; the graph's pool could not hold ");
    cov_line_u64(&l, agent.ws->graph_overflows);
    cov_line_str(&l, ")");
    cov_line_flush(&l);
    return bad;
}

/* Greedy decisions alone (epsilon 0) at every state of the window, on the
 * theta the window ended with. */
static void greedy_all(const cov_swarm_run *v, cov_samples *sg)
{
    cov_rng dev;
    cov_rng_seed(&dev, 7u, COV_STREAM_EVAL);
    for (int t = 0; t < v->narrivals; t++) {
        cov_state s;
        fw_set_state(&s, v->arrivals[t].s, v->p.n);
        cov_decision d;
        const uint64_t t0 = cov_ticks_now();
        cov_agent_decide(&agent, &s, 0.0, &dev, &d);
        cov_samples_add(sg, (uint32_t)cov_ticks_to_insn(cov_ticks_now() - t0), t);
    }
}

int main(void)
{
    cov_insn_init();
    cov_line l;
    fw_maxima(&l, "covswarm-m7");
    cov_line_str(&l, " (the LP's team ");
    cov_line_i64(&l, COV_LP_MAX_DRONES);
    cov_line_str(&l, ")");
    cov_line_flush(&l);
    int status = place(&cov_swarm8);
    if (status == 0) {
        cov_samples sg, sx, ss, s0;
        cov_samples_init(&sg, st_greedy, MAX_SAMPLES);
        cov_samples_init(&sx, st_explored, MAX_SAMPLES);
        cov_samples_init(&ss, st_step, MAX_SAMPLES);
        cov_samples_init(&s0, st_g0, MAX_SAMPLES);
        status = replay(&cov_swarm8, &sg, &sx, &ss);
        cov_samples_print(&sg, "  insn decide (greedy, coordination graph)");
        cov_samples_print(&sx, "  insn decide (explored)");
        cov_samples_print(&ss, "  insn control step of one drone");
        fw_say("  result: ", status == 0 ? "PASS" : "FAIL");
        greedy_all(&cov_swarm8, &s0);
        cov_samples_print(&s0, "  insn decide (epsilon 0, every state of the window)");
    }
    fw_stack_line();
    fw_say("covswarm-m7: ", status == 0 ? "PASS: every decision, TD error and theta digest "
                                       "bit-identical to the host"
                                     : "FAIL");
    return status;
}

/* Target firmware: replays the host's test vectors (port/vectors/NAME.h) with
 * the agent core alone, on the Cortex-M4F, and requires every result to be
 * bit-identical to the host's.
 *
 * For each run: n agents (one per drone) start from the window's theta (own
 * and replicas), step count, correlation device and LP counter. Each step,
 * in host/learn/trainer.c's order: epsilon; every drone decides on its own copies
 * (joint action, explored / LP / status / ties, the device's state after);
 * then every drone learns the step from the rewards (cov_team_learn: every
 * drone's TD error on its own copies, all applied, end of step), each error
 * equal to the host's; then the digest of every copy on every drone. At the end theta is compared entry by entry and the LP counter.
 * The first step that differs is reported field by field and ends the run.
 * Exit status: 0 all bits equal, 1 a difference, 2 a run that cannot be
 * replayed in this build (maxima too small).
 *
 * It also counts the instructions of each decision of drone 0 (by kind) and
 * of one drone's whole control step (decide, then cov_team_learn: n TD
 * errors, n updates, end step), and reports the agent's size and the stack's high-water mark. */
#include <stdint.h>
#include <string.h>

#include "cov/agent.h"
#include "cov/team.h"
#include "cov/port.h"
#include "cov/vectors.h"
#include "fw_replay.h"

#include "exp1_baseline.h"
#include "exp1_shaped.h"

_Static_assert(sizeof(cov_real) == 4, "the vectors hold IEEE single theta: COV_REAL_DOUBLE=OFF");

static cov_agent_static
    agent_store[COV_VEC_MAX_DRONES < COV_MAX_DRONES ? COV_VEC_MAX_DRONES : COV_MAX_DRONES];
#define agents(i) (agent_store[i].a)

#define MAX_SAMPLES 512
static uint32_t st_explored[MAX_SAMPLES], st_pure[MAX_SAMPLES], st_lp[MAX_SAMPLES],
    st_step[MAX_SAMPLES];

/* "  MISMATCH at window step T: field..." for a mismatching 64-bit field */
static int diff64(int step, const char *field, int who, uint64_t got, uint64_t want)
{
    return fw_diff64("window step", step, field, who, got, want);
}

/* Replays one run; returns 0 if every bit matched, 1 on a difference, 2 if
 * this build cannot hold the run. */
static int replay(const cov_vec_run *v, cov_samples *sx, cov_samples *sp, cov_samples *sl,
                  cov_samples *ss)
{
    const int n = v->n;
    fw_say("run ", v->name);
    fw_say("  source: ", v->source);
    if (v->format != COV_VEC_FORMAT || n < 1 || n > COV_VEC_MAX_DRONES) {
        fw_say("  ERROR: ", "vector format or team size not understood");
        return 1;
    }
    if (n > COV_MAX_DRONES || v->nx > COV_MAX_X || v->ny > COV_MAX_Y || v->nz > COV_MAX_Z) {
        fw_say("  ERROR: ", "the run exceeds this build's compiled maxima");
        return 2;
    }
    for (int i = 0; i < n; i++) {
        cov_agent_params p;
        cov_agent_params_paper(&p, i, n, v->nx, v->ny, v->nz, v->seed);
        p.gamma = cov_vec_dbl(v->gamma);
        p.alpha = cov_vec_dbl(v->alpha);
        p.eps_max = cov_vec_dbl(v->eps_max);
        p.eps_min = cov_vec_dbl(v->eps_min);
        p.eps_decay = cov_vec_dbl(v->eps_decay);
        /* the defaults on the target are the host's */
        if (cov_vec_bits64(p.lp.abs_tol) != v->lp_abs_tol || cov_vec_bits64(p.lp.rel_tol) != v->lp_rel_tol ||
            p.lp.max_pivots != v->lp_max_pivots || p.lp.bland_after != v->lp_bland_after) {
            fw_say("  MISMATCH: ", "cov_lp_default_options differs from the host's");
            return 1;
        }
        cov_agent *a = &agents(i);
        if (cov_agent_init_static(&agent_store[i], &p) != COV_AGENT_OK) {
            fw_say("  ERROR: ", "cov_agent_init rejected the run's parameters");
            return 1;
        }
        if (cov_agent_theta_len(a) != v->theta_len) {
            fw_say("  MISMATCH: ", "theta length");
            return 1;
        }
        /* the window's learning state, through the core's own restore */
        cov_agent_learning l;
        cov_agent_get_learning(a, &l);
        l.steps = v->k0;
        l.shared.state = v->rng_state0;
        l.shared.inc = v->rng_inc0;
        l.lp_solves = v->lp_solves0;
        const cov_real *th[COV_MAX_DRONES] = {0};
        for (int j = 0; j < n; j++)
            th[j] = (const cov_real *)(const void *)(v->theta0 + (size_t)j * (size_t)v->theta_len);
        if (cov_agent_restore(a, &l, th) != COV_AGENT_OK) {
            fw_say("  ERROR: ", "cov_agent_restore rejected the window's learning state");
            return 1;
        }
    }
    int bad = 0;
    for (int j = 0; j < n; j++)
        bad |= diff64(-1, "digest of the starting theta", j, cov_agent_digest(&agents(0), j),
                      v->digest0[j]);
    if (bad)
        return 1;

    int matched = 0;
    for (int t = 0; t < v->nsteps; t++) {
        const cov_vec_step *e = &v->steps[t];
        cov_state s, s2;
        fw_set_state(&s, e->s, n);
        fw_set_state(&s2, e->s2, n);
        double eps = cov_agent_epsilon(&agents(0));
        bad |= diff64(t, "epsilon", -1, cov_vec_bits64(eps), e->eps);
        cov_decision d[COV_VEC_MAX_DRONES];
        uint64_t t_dec = 0, t_rest = 0;
        for (int i = 0; i < n; i++) {
            uint64_t t0 = cov_ticks_now();
            cov_agent_decide(&agents(i), &s, eps, &agents(i).shared, &d[i]);
            uint64_t t1 = cov_ticks_now();
            if (i == 0)
                t_dec = t1 - t0;
            bad |= diff64(t, "joint action", i, (uint64_t)d[i].joint, (uint64_t)(int64_t)e->joint);
            bad |= diff64(t, "explored", i, d[i].explored, e->explored);
            bad |= diff64(t, "used_lp", i, d[i].used_lp, e->used_lp);
            bad |= diff64(t, "lp_status", i, d[i].lp_status, e->lp_status);
            bad |= diff64(t, "ties", i, (uint64_t)d[i].ties, (uint64_t)(int64_t)e->ties);
            bad |= diff64(t, "correlation device state", i, agents(i).shared.state, e->rng_after);
        }
        /* every drone learns every drone's TD error on its own copies
         * (cov_team_learn, as the drone node does): each must be the host's */
        double r[COV_VEC_MAX_DRONES];
        for (int i = 0; i < n; i++)
            r[i] = cov_vec_dbl(e->reward[i]);
        for (int i = 0; i < n; i++) {
            double delta[COV_MAX_DRONES];
            uint64_t t0 = cov_ticks_now();
            cov_team_learn(&agents(i), &s, e->joint, r, &s2, e->terminal, delta, NULL);
            if (i == 0)
                t_rest += cov_ticks_now() - t0;
            for (int j = 0; j < n; j++)
                bad |= diff64(t, "TD error", i * 10 + j, cov_vec_bits64(delta[j]), e->delta[j]);
        }
        for (int i = 0; i < n; i++)
            for (int j = 0; j < n; j++)
                bad |= diff64(t, i == j ? "theta digest" : "replica digest", i * 10 + j,
                              cov_agent_digest(&agents(i), j), e->digest[j]);
        uint32_t ins = (uint32_t)cov_ticks_to_insn(t_dec);
        int tag = t; /* the window step of the largest sample */
        if (d[0].explored)
            cov_samples_add(sx, ins, tag);
        else if (d[0].used_lp)
            cov_samples_add(sl, ins, tag);
        else
            cov_samples_add(sp, ins, tag);
        cov_samples_add(ss, (uint32_t)cov_ticks_to_insn(t_dec + t_rest), tag);
        if (bad)
            break;
        matched++;
    }
    cov_line l;
    l.len = 0;
    cov_line_str(&l, "  steps bit-identical: ");
    cov_line_i64(&l, matched);
    cov_line_str(&l, " of ");
    cov_line_i64(&l, v->nsteps);
    cov_line_flush(&l);
    if (bad)
        return 1;

    /* theta in full, every copy on every drone */
    int differ = 0;
    for (int i = 0; i < n; i++) {
        for (int j = 0; j < n; j++) {
            for (int k = 0; k < v->theta_len; k++) {
                uint32_t got = cov_vec_bits32(cov_agent_theta(&agents(i), j)[k]);
                uint32_t want = v->theta_end[(size_t)j * (size_t)v->theta_len + (size_t)k];
                if (got != want) {
                    if (differ < 8) {
                        l.len = 0;
                        cov_line_str(&l, "  MISMATCH theta: drone ");
                        cov_line_i64(&l, i);
                        cov_line_str(&l, " copy ");
                        cov_line_i64(&l, j);
                        cov_line_str(&l, " entry ");
                        cov_line_i64(&l, k);
                        cov_line_str(&l, " target 0x");
                        cov_line_hex(&l, got, 8);
                        cov_line_str(&l, " host 0x");
                        cov_line_hex(&l, want, 8);
                        cov_line_flush(&l);
                    }
                    differ++;
                }
            }
        }
    }
    if (differ)
        return 1;
    if (diff64(v->nsteps, "lp_solves at the end", -1, agents(0).lp_solves, v->lp_solves_end))
        return 1;
    l.len = 0;
    cov_line_str(&l, "  final theta: all ");
    cov_line_i64(&l, (int64_t)n * n * v->theta_len);
    cov_line_str(&l, " entries (");
    cov_line_i64(&l, n);
    cov_line_str(&l, " drones x ");
    cov_line_i64(&l, n);
    cov_line_str(&l, " copies) bit-identical; LP solves in the window: ");
    cov_line_u64(&l, agents(0).lp_solves - v->lp_solves0);
    cov_line_flush(&l);
    return 0;
}

int main(void)
{
    cov_insn_init();
    cov_line l;
    fw_maxima(&l, "covvectors-m4");
    cov_line_str(&l, "; sizeof(cov_agent) ");
    cov_line_u64(&l, sizeof agent_store[0]);
    cov_line_str(&l, ", sizeof(cov_ce_ws) ");
    cov_line_u64(&l, sizeof(cov_ce_ws));
    cov_line_flush(&l);

    static const cov_vec_run *const runs[] = {&cov_vec_exp1_baseline, &cov_vec_exp1_shaped};
    int status = 0;
    for (unsigned r = 0; r < sizeof runs / sizeof runs[0]; r++) {
        cov_samples sx, sp, sl, ss;
        cov_samples_init(&sx, st_explored, MAX_SAMPLES);
        cov_samples_init(&sp, st_pure, MAX_SAMPLES);
        cov_samples_init(&sl, st_lp, MAX_SAMPLES);
        cov_samples_init(&ss, st_step, MAX_SAMPLES);
        int rc = replay(runs[r], &sx, &sp, &sl, &ss);
        if (rc > status)
            status = rc;
        cov_samples_print(&sx, "  insn decide (explored)");
        cov_samples_print(&sp, "  insn decide (greedy, pure equilibrium)");
        cov_samples_print(&sl, "  insn decide (greedy, LP)");
        cov_samples_print(&ss, "  insn control step of one drone");
        fw_say("  result: ", rc == 0 ? "PASS" : "FAIL");
    }
    fw_stack_line();
    fw_say("covvectors-m4: ", status == 0 ? "PASS: every decision, TD error and theta bit-identical "
                                         "to the host"
                                       : "FAIL");
    return status;
}

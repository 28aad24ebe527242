/* Target firmware: instructions per decision on the Cortex-M4F (QEMU with
 * -icount, see cov/port.h), over many states.
 *
 *  1. The counter itself: a loop of a known number of instructions must
 *     measure exactly (fails the test otherwise: figures would be wrong).
 *  2. Trained theta (the end of each test-vector window: experiment 1, and
 *     experiment 1 with shaped rewards), greedy decisions (epsilon 0) of
 *     drone 0 at STATES random joint states: median, mean and maximum per
 *     kind (pure-equilibrium shortcut, LP), the LP's pivots.
 *  3. Random theta (uniform in [-1, 1)): general-sum stage games, the LP's
 *     hard case, for 2 drones and, when the build holds them, 3 drones.
 * Prints one line per set; exit 0 unless the counter is wrong or a decision
 * fails to return an optimal LP status. */
#include <stdint.h>
#include <string.h>

#include "cov/agent.h"
#include "../../agent/core/agent_impl.h" /* white-box: the stage game the LP solved */
#include "cov/port.h"
#include "cov/vectors.h"

#include "exp1_baseline.h"
#include "exp1_shaped.h"

#define STATES 400
#define STATES_RANDOM 200
#define STATES_3D 6

static cov_agent_static agent_store; /* the agent with its workspace */
#define agent (agent_store.a)
static uint32_t buf_pure[STATES], buf_lp[STATES], buf_all[STATES];
static uint32_t buf_dp[STATES], buf_sp[STATES];

static int setup(int n, const cov_vec_run *v)
{
    cov_agent_params p;
    cov_agent_params_paper(&p, 0, n, 7, 7, 4, 1u);
    if (v) {
        p.gamma = cov_vec_dbl(v->gamma);
        p.alpha = cov_vec_dbl(v->alpha);
    }
    return cov_agent_init_static(&agent_store, &p) == COV_AGENT_OK ? 0 : -1;
}

/* A uniformly random valid joint state: distinct cells, z in 1 .. nz-1. */
static void random_state(cov_rng *g, int n, cov_state *s)
{
    memset(s, 0, sizeof *s);
    for (int i = 0; i < n; i++) {
        for (;;) {
            s->p[i].x = (uint8_t)cov_rng_below(g, (uint32_t)agent.p.nx);
            s->p[i].y = (uint8_t)cov_rng_below(g, (uint32_t)agent.p.ny);
            s->p[i].z = (uint8_t)(1u + cov_rng_below(g, (uint32_t)agent.p.nz - 1u));
            int clash = 0;
            for (int j = 0; j < i; j++)
                clash |= s->p[j].x == s->p[i].x && s->p[j].y == s->p[i].y &&
                         s->p[j].z == s->p[i].z;
            if (!clash)
                break;
        }
    }
}

static int measure(const char *label, int n, int states, uint64_t seed)
{
    cov_samples sp, sl, sa, sd, ss;
    cov_samples_init(&sp, buf_pure, STATES);
    cov_samples_init(&sl, buf_lp, STATES);
    cov_samples_init(&sa, buf_all, STATES);
    cov_samples_init(&sd, buf_dp, STATES);
    cov_samples_init(&ss, buf_sp, STATES);
    int fallbacks = 0, single_failed = 0;
    cov_rng g, dev;
    cov_rng_seed(&g, seed, COV_STREAM_BENCH_STATES);
    cov_rng_seed(&dev, seed, COV_STREAM_EVAL);
    int bad = 0;
    uint32_t pivots_max = 0;
    for (int k = 0; k < states; k++) {
        cov_state s;
        random_state(&g, n, &s);
        cov_decision d;
        uint64_t t0 = cov_ticks_now();
        cov_agent_decide(&agent, &s, 0.0, &dev, &d);
        uint64_t t1 = cov_ticks_now();
        uint32_t ins = (uint32_t)cov_ticks_to_insn(t1 - t0);
        cov_samples_add(&sa, ins, k);
        if (d.used_lp)
            cov_samples_add(&sl, ins, k);
        else
            cov_samples_add(&sp, ins, k);
        if (d.used_lp && d.lp_status != COV_LP_OPTIMAL)
            bad++;
        if (d.used_lp) {
            /* the same game again, untimed, for the solver's pivot count */
            cov_lp_info info;
            (void)cov_ce_solve(agent.ws->ce, n, agent.ws->payoff, &agent.p.lp, agent.ws->prob, &info);
            if ((uint32_t)info.pivots > pivots_max)
                pivots_max = (uint32_t)info.pivots;
            fallbacks += info.fallback;
            /* both LPs alone on that game, side by side, whatever this
             * build's cov_ce_solve is (the decision's cost is above) */
            cov_lp_info id, is;
            uint64_t u0 = cov_ticks_now();
            (void)cov_ce_solve_double(agent.ws->ce, n, agent.ws->payoff, &agent.p.lp, agent.ws->prob, &id);
            uint64_t u1 = cov_ticks_now();
            cov_lp_status st1 = cov_ce_solve_single(agent.ws->ce, n, agent.ws->payoff, &agent.p.lp,
                                                    agent.ws->prob, &is);
            uint64_t u2 = cov_ticks_now();
            cov_samples_add(&sd, (uint32_t)cov_ticks_to_insn(u1 - u0), k);
            cov_samples_add(&ss, (uint32_t)cov_ticks_to_insn(u2 - u1), k);
            single_failed += st1 != COV_LP_OPTIMAL;
        }
    }
    cov_line l;
    l.len = 0;
    cov_line_str(&l, "bench ");
    cov_line_str(&l, label);
    cov_line_str(&l, " (");
    cov_line_i64(&l, n);
    cov_line_str(&l, " drones, ");
    cov_line_i64(&l, states);
    cov_line_str(&l, " random states, epsilon 0):");
    cov_line_flush(&l);
    cov_samples_print(&sa, "  insn decide (all greedy)");
    cov_samples_print(&sp, "  insn decide (pure equilibrium)");
    cov_samples_print(&sl, "  insn decide (LP)");
    if (sl.n > 0) {
        l.len = 0;
        cov_line_str(&l, "  LP pivots: max ");
        cov_line_u64(&l, pivots_max);
        cov_line_str(&l, "; this build's LP: ");
        cov_line_str(&l, COV_LP_FLOAT ? "single precision, double fallback" : "double");
        cov_line_str(&l, ", fallbacks ");
        cov_line_i64(&l, fallbacks);
        cov_line_flush(&l);
        cov_samples_print(&sd, "  insn LP solve alone (double)");
        cov_samples_print(&ss, "  insn LP solve alone (single)");
        l.len = 0;
        cov_line_str(&l, "  single-precision LP not optimal (would fall back): ");
        cov_line_i64(&l, single_failed);
        cov_line_flush(&l);
    }
    if (bad) {
        l.len = 0;
        cov_line_str(&l, "  LP not optimal: ");
        cov_line_i64(&l, bad);
        cov_line_flush(&l);
    }
    return bad ? 1 : 0;
}

static void load_theta(const cov_vec_run *v)
{
    for (int j = 0; j < v->n; j++)
        memcpy(agent.theta[j], v->theta_end + (size_t)j * (size_t)v->theta_len,
               (size_t)v->theta_len * sizeof(cov_real));
}

static void random_theta(int n, uint64_t seed)
{
    cov_rng g;
    cov_rng_seed(&g, seed, COV_STREAM_BENCH_3D);
    int len = cov_agent_theta_len(&agent);
    for (int j = 0; j < n; j++)
        for (int k = 0; k < len; k++)
            agent.theta[j][k] = (cov_real)((double)cov_rng_next(&g) * (2.0 / 4294967296.0) - 1.0);
}

int main(void)
{
    cov_insn_init();
    cov_line l;
    /* 1. the counter: the difference of two loops is exactly 2 * 10000 */
    uint64_t a0 = cov_ticks_now();
    cov_insn_spin(10000u);
    uint64_t a1 = cov_ticks_now();
    cov_insn_spin(20000u);
    uint64_t a2 = cov_ticks_now();
    uint64_t i1 = cov_ticks_to_insn(a1 - a0), i2 = cov_ticks_to_insn(a2 - a1);
    l.len = 0;
    cov_line_str(&l, "counter: ticks per 2^20 instructions ");
    cov_line_u64(&l, cov_ticks_per_mi());
    cov_line_str(&l, "; loops of 20003 and 40003 instructions measure ");
    cov_line_u64(&l, i1);
    cov_line_str(&l, " and ");
    cov_line_u64(&l, i2);
    cov_line_str(&l, " (difference ");
    cov_line_i64(&l, (int64_t)i2 - (int64_t)i1);
    cov_line_str(&l, ")");
    cov_line_flush(&l);
    if (cov_ticks_per_mi() == 0u || i2 - i1 != 20000u) {
        cov_sh_puts("bench: FAIL: SysTick does not count instructions exactly: run QEMU with "
                    "-icount shift=6 (the toolchain file's emulator does)\n");
        return 1;
    }
    /* what the LP's arithmetic costs: IEEE double is libgcc soft-float on
     * the FPv4-SP, single precision is one FPU instruction */
    {
        static volatile double dx = 1.0000001, dy = 0.9999999;
        static volatile float fx = 1.0000001f, fy = 0.9999999f;
        uint64_t c0 = cov_ticks_now();
        for (int k = 0; k < 1000; k++)
            dx = dx + dy;
        uint64_t c1 = cov_ticks_now();
        for (int k = 0; k < 1000; k++)
            dx = dx * dy;
        uint64_t c2 = cov_ticks_now();
        for (int k = 0; k < 1000; k++)
            dx = dx / dy;
        uint64_t c3 = cov_ticks_now();
        for (int k = 0; k < 1000; k++)
            fx = fx + fy;
        uint64_t c4 = cov_ticks_now();
        l.len = 0;
        cov_line_str(&l, "arithmetic (instructions per operation, with loop and volatile "
                         "load/store): double add ");
        cov_line_fixed(&l, cov_ticks_to_insn(c1 - c0) / 10u, 2);
        cov_line_str(&l, ", double mul ");
        cov_line_fixed(&l, cov_ticks_to_insn(c2 - c1) / 10u, 2);
        cov_line_str(&l, ", double div ");
        cov_line_fixed(&l, cov_ticks_to_insn(c3 - c2) / 10u, 2);
        cov_line_str(&l, ", float add ");
        cov_line_fixed(&l, cov_ticks_to_insn(c4 - c3) / 10u, 2);
        cov_line_flush(&l);
    }
    int bad = 0;
    if (setup(2, &cov_vec_exp1_baseline))
        return 1;
    load_theta(&cov_vec_exp1_baseline);
    bad |= measure("trained theta, exp1-baseline", 2, STATES, 1u);
    if (setup(2, &cov_vec_exp1_shaped))
        return 1;
    load_theta(&cov_vec_exp1_shaped);
    bad |= measure("trained theta, exp1 shaped reward", 2, STATES, 2u);
    if (setup(2, NULL))
        return 1;
    random_theta(2, 3u);
    bad |= measure("random theta", 2, STATES_RANDOM, 3u);
#if COV_MAX_DRONES >= 3
    if (setup(3, NULL))
        return 1;
    random_theta(3, 4u);
    bad |= measure("random theta", 3, STATES_3D, 4u);
#endif
    l.len = 0;
    cov_line_str(&l, "stack high-water mark: ");
    cov_line_u64(&l, cov_stack_used());
    cov_line_str(&l, " bytes");
    cov_line_flush(&l);
    cov_sh_puts(bad ? "bench: FAIL: an LP decision was not optimal\n" : "bench: done\n");
    return bad;
}

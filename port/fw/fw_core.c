/* Target firmware: the agent core as one drone's flight software uses it,
 * and nothing else. Its image is the footprint of the core (flash: code and
 * constants, with the libgcc soft-double and newlib routines it pulls in;
 * RAM: the one cov_agent in .bss plus the stack), and the image the
 * portability test (check_symbols.cmake) inspects for malloc, stdio and
 * friends.
 *
 * It runs a few control steps of drone 0 of the largest team the build
 * holds with theta drawn at random, so that decisions take the LP path
 * (the deepest stack), then prints the sizes and the
 * stack's high-water mark. For the paper's build (7x7x4, 2 drones) it fails
 * if the agent plus the stack used exceed the 64 KB RAM budget. */
#include <stdint.h>
#include <string.h>

#include "cov/agent.h"
#include "cov/team.h"
#include "cov/port.h"

#define TEAM COV_MAX_DRONES
#define RAM_BUDGET (64u * 1024u)

/* the whole learner: theta, replicas, scratch, LP workspace */
static cov_agent_static agent_store;
#define agent (agent_store.a)

int main(void)
{
    cov_agent_params p;
    cov_agent_params_paper(&p, 0, TEAM, COV_MAX_X, COV_MAX_Y, COV_MAX_Z, 1u);
    if (cov_agent_init_static(&agent_store, &p) != COV_AGENT_OK) {
        cov_sh_puts("fw_core: cov_agent_init failed\n");
        return 1;
    }
    /* theta of every copy uniform in [-1, 1): general-sum stage games */
    cov_rng g;
    cov_rng_seed(&g, 12345u, COV_STREAM_BENCH_THETA);
    int len = cov_agent_theta_len(&agent);
    for (int j = 0; j < TEAM; j++)
        for (int k = 0; k < len; k++)
            agent.theta[j][k] = (cov_real)((double)cov_rng_next(&g) * (2.0 / 4294967296.0) - 1.0);
    cov_state s;
    memset(&s, 0, sizeof s);
    int lp = 0;
    for (int t = 0; t < 8; t++) {
        for (int i = 0; i < TEAM; i++) {
            s.p[i].x = (uint8_t)((i * 3 + t) % COV_MAX_X);
            s.p[i].y = (uint8_t)((i * 5 + 2 * t) % COV_MAX_Y);
            s.p[i].z = (uint8_t)(1 + (i + t) % (COV_MAX_Z - 1));
        }
        cov_decision d;
        cov_agent_decide(&agent, &s, 0.0, &agent.shared, &d); /* greedy: the LP path */
        lp += d.used_lp;
        const double r[TEAM] = {0};
        cov_team_learn(&agent, &s, d.joint, r, &s, 0, NULL, NULL);
    }
    uint32_t stack = cov_stack_used();
    uint32_t ram = (uint32_t)sizeof agent_store + stack;
    cov_line l;
    l.len = 0;
    cov_line_str(&l, "footprint: maxima ");
    cov_line_i64(&l, COV_MAX_X);
    cov_line_str(&l, "x");
    cov_line_i64(&l, COV_MAX_Y);
    cov_line_str(&l, "x");
    cov_line_i64(&l, COV_MAX_Z);
    cov_line_str(&l, " ");
    cov_line_i64(&l, COV_MAX_DRONES);
    cov_line_str(&l, " drones: sizeof(cov_agent)=");
    cov_line_u64(&l, sizeof agent_store);
    cov_line_str(&l, " (the agent with its workspace; this run's theta+replicas ");
    cov_line_u64(&l, (uint64_t)TEAM * (uint64_t)cov_agent_theta_len(&agent) * sizeof(cov_real));
    cov_line_str(&l, ", cov_ce_ws ");
    cov_line_u64(&l, sizeof(cov_ce_ws));
    cov_line_str(&l, ") stack=");
    cov_line_u64(&l, stack);
    cov_line_str(&l, " total=");
    cov_line_u64(&l, ram);
    cov_line_str(&l, " bytes; LP decisions ");
    cov_line_i64(&l, lp);
    cov_line_str(&l, "/8; digest 0x");
    cov_line_hex(&l, cov_agent_digest(&agent, 0), 16);
    cov_line_flush(&l);
    if (lp == 0) {
        cov_sh_puts("fw_core: FAIL: no decision took the LP path (the stack figure would "
                    "miss the solver)\n");
        return 1;
    }
    if (COV_MAX_X == 7 && COV_MAX_Y == 7 && COV_MAX_Z == 4 && COV_MAX_DRONES == 2) {
        if (ram > RAM_BUDGET) {
            cov_sh_puts("fw_core: FAIL: the paper's setting exceeds the 64 KB RAM budget\n");
            return 1;
        }
        cov_sh_puts("fw_core: PASS: 2 drones on 7x7x4 fit the 64 KB RAM budget\n");
    }
    return 0;
}

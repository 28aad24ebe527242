/* A tiny project that links the installed cores: it steps the world and
 * makes one decision, checks what it can know for sure, and prints one
 * line that the test (tests/install/run.cmake) compares across the ways in.
 * Exit status 0 if every check holds. */
#include <stdio.h>
#include <string.h>

#include "cov/agent.h"
#include "cov/team.h"
#include "cov/cov_config.h"
#include "cov/dronecore.h" /* the protocol core's headers are installed too */
#include "cov/msgs.h"
#include "cov/sim.h"

static int fail(const char *what)
{
    printf("covswarm consumer: FAILED: %s\n", what);
    return 1;
}

int main(void)
{
    /* the paper's world: 7 x 7 x 4, 2 drones, 30 degrees, a 2 x 5 field */
    enum { NX = 7, NY = 7, NZ = 4, N = 2 };
    uint8_t foi[NX * NY];
    memset(foi, 0, sizeof foi);
    for (int x = 1; x <= 2; x++)
        for (int y = 1; y <= 5; y++)
            foi[x * NY + y] = 1;
    static cov_world w; /* static placement at the call site, as on a target */
    if (cov_world_init(&w, NX, NY, NZ, N, 30.0, foi, 2000) != COV_OK)
        return fail("cov_world_init");
#ifdef EXPECT_MAX_X
    if (COV_MAX_X != EXPECT_MAX_X) /* the package's maxima are the header's */
        return fail("COV_MAX_X differs from the package's covswarm_COV_MAX_X");
#endif
    cov_rng starts;
    cov_rng_seed(&starts, 1, COV_STREAM_STARTS);
    cov_state s;
    if (cov_reset(&w, &s, &starts) < 0 || cov_state_invalid(&w, &s))
        return fail("cov_reset");
    cov_state s0 = s;

    /* one step of the social convention: drone 0 first; a blocked move stays */
    cov_state t;
    memset(&t, 0, sizeof t);
    t.p[0] = (cov_pos){2, 2, 1};
    t.p[1] = (cov_pos){2, 4, 1};
    uint8_t act[N] = {COV_YP, COV_YM}; /* both into (2, 3) */
    cov_step(&w, &t, act);
    if (t.p[0].y != 3 || t.p[1].y != 4)
        return fail("cov_step: drone 0 moves first, drone 1 is blocked");

    /* one decision of a fresh agent: every Q is 0, so all 36 joint actions
     * are tied pure equilibria and the draw is uniform among them */
    static cov_agent a;
    static _Alignas(8) unsigned char mem[COV_AGENT_MEM_MAX];
    cov_agent_params p;
    cov_agent_params_paper(&p, 0, N, NX, NY, NZ, 1);
    if (cov_agent_init(&a, &p, mem, sizeof mem) != COV_AGENT_OK)
        return fail("cov_agent_init");
    cov_decision d;
    cov_agent_decide(&a, &s, 0.0, &a.shared, &d);
    if (d.explored || d.used_lp || d.ties != 36 || d.joint < 0 || d.joint >= 36)
        return fail("cov_agent_decide");
    cov_transition tr;
    cov_world_step(&w, &s, d.joint, 0, &tr);
    double r[N];
    if (cov_team_learn(&a, &s, d.joint, tr.r, &tr.s2, tr.success, r, NULL) || a.steps != 1)
        return fail("cov_team_learn");
    printf("covswarm consumer: start (%d,%d,%d) (%d,%d,%d) joint %d -> (%d,%d,%d) (%d,%d,%d) "
           "theta %d ok\n", s0.p[0].x, s0.p[0].y, s0.p[0].z, s0.p[1].x, s0.p[1].y, s0.p[1].z,
           d.joint, tr.s2.p[0].x, tr.s2.p[0].y, tr.s2.p[0].z, tr.s2.p[1].x, tr.s2.p[1].y,
           tr.s2.p[1].z, cov_agent_theta_len(&a));
    return 0;
}

/* Agent core: features, Q, TD updates, epsilon, the policy, replicas. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <math.h>
#include <string.h>
#include <cmocka.h>

#include "cov/agent.h"
#include "../agent_mem.h"
#include "../../agent/core/agent_impl.h" /* white-box: the enumerated values, the trace */
#include "cov/team.h"
#include "cov/moves.h"

static cov_agent A0, A1; /* large: keep off the stack */

static cov_agent_params paper_params(int id)
{
    cov_agent_params p;
    memset(&p, 0, sizeof p);
    p.id = id;
    p.n = 2;
    p.nx = 7;
    p.ny = 7;
    p.nz = 4;
    p.gamma = 0.9;
    p.alpha = 0.1;
    p.eps_max = 0.95;
    p.eps_min = 0.05;
    p.eps_decay = 10000.0;
    p.shared_seed = 5;
    cov_lp_default_options(&p.lp);
    return p;
}

static cov_state st(int x0, int y0, int z0, int x1, int y1, int z1)
{
    cov_state s;
    memset(&s, 0, sizeof s);
    s.p[0].x = (uint8_t)x0;
    s.p[0].y = (uint8_t)y0;
    s.p[0].z = (uint8_t)z0;
    s.p[1].x = (uint8_t)x1;
    s.p[1].y = (uint8_t)y1;
    s.p[1].z = (uint8_t)z1;
    return s;
}

static void test_init_and_sizes(void **state)
{
    (void)state;
    cov_agent_params p = paper_params(0);
    assert_int_equal(test_agent_init(&A0, &p), COV_AGENT_OK);
    assert_int_equal(cov_agent_theta_len(&A0), 1296); /* (7+7+4) * 2 * 36 */
    assert_int_equal(A0.nj, 36);
    cov_agent_params bad = p;
    bad.id = 2;
    assert_int_equal(test_agent_init(&A1, &bad), COV_AGENT_E_PARAM);
    bad = p;
    bad.n = COV_MAX_DRONES + 1;
    assert_int_equal(test_agent_init(&A1, &bad), COV_AGENT_E_PARAM);
    bad = p;
    bad.alpha = 0.0;
    assert_int_equal(test_agent_init(&A1, &bad), COV_AGENT_E_PARAM);
    bad = p;
    bad.eps_min = 0.99;
    assert_int_equal(test_agent_init(&A1, &bad), COV_AGENT_E_PARAM);
    bad = p;
    bad.nz = COV_MAX_Z + 1;
    assert_int_equal(test_agent_init(&A1, &bad), COV_AGENT_E_PARAM);
}

static int nonzeros(const cov_agent *a, int j)
{
    int c = 0;
    for (int k = 0; k < cov_agent_theta_len(a); k++)
        c += a->theta[j][k] != (cov_real)0;
    return c;
}

static void test_sparse_td_update(void **state)
{
    (void)state;
    cov_agent_params p = paper_params(0);
    test_agent_init(&A0, &p);
    cov_state s = st(1, 2, 3, 4, 5, 1);
    int joint = 17;
    cov_agent_apply_td(&A0, 0, &s, joint, 0.5);
    /* exactly the 3n = 6 active entries of that joint action, by alpha delta */
    assert_int_equal(nonzeros(&A0, 0), 6);
    assert_int_equal(nonzeros(&A0, 1), 0);
    int per = 7 + 7 + 4, base = joint * 2 * per;
    const cov_real step = (cov_real)(0.1 * 0.5);
    assert_true(A0.theta[0][base + 1] == step);            /* x0 = 1 */
    assert_true(A0.theta[0][base + 7 + 2] == step);        /* y0 = 2 */
    assert_true(A0.theta[0][base + 14 + 3] == step);       /* z0 = 3 */
    assert_true(A0.theta[0][base + per + 4] == step);      /* x1 = 4 */
    assert_true(A0.theta[0][base + per + 7 + 5] == step);  /* y1 = 5 */
    assert_true(A0.theta[0][base + per + 14 + 1] == step); /* z1 = 1 */
    /* Q is the sum of the 6 active entries, only for that joint action */
    assert_float_equal(cov_agent_q(&A0, 0, &s, joint), 6 * 0.05, 1e-6);
    assert_true(cov_agent_q(&A0, 0, &s, joint + 1) == (cov_real)0);
    /* a state sharing drone 0's coordinates sees half of it */
    cov_state s2 = st(1, 2, 3, 0, 0, 2);
    assert_float_equal(cov_agent_q(&A0, 0, &s2, joint), 3 * 0.05, 1e-6);
    assert_float_equal(cov_agent_qmax(&A0, 0, &s2), 3 * 0.05, 1e-6);
}

static void test_td_error(void **state)
{
    (void)state;
    cov_agent_params p = paper_params(0);
    test_agent_init(&A0, &p);
    cov_state s = st(1, 1, 1, 5, 5, 2), s2 = st(1, 2, 1, 5, 5, 3);
    /* make max_A' Q(s2, A') = 0.6 via joint action 3 */
    cov_agent_apply_td(&A0, 0, &s2, 3, 1.0); /* 6 entries * 0.1 */
    double q2 = (double)cov_agent_qmax(&A0, 0, &s2);
    assert_float_equal(q2, 0.6, 1e-6);
    /* non-terminal: r + gamma max Q(s2) - Q(s, A) */
    double d = cov_agent_td_error(&A0, &s, 0, 0.0, &s2, 0);
    assert_float_equal(d, 0.9 * q2, 1e-12);
    /* terminal: target is r alone */
    d = cov_agent_td_error(&A0, &s, 0, 0.1, &s2, 1);
    assert_float_equal(d, 0.1, 1e-12);
    /* Q(s, A) is subtracted */
    cov_agent_apply_td(&A0, 0, &s, 0, 0.5);
    double q = (double)cov_agent_q(&A0, 0, &s, 0);
    d = cov_agent_td_error(&A0, &s, 0, 0.1, &s2, 1);
    assert_float_equal(d, 0.1 - q, 1e-12);
}

static void test_epsilon_schedule(void **state)
{
    (void)state;
    cov_agent_params p = paper_params(0);
    test_agent_init(&A0, &p);
    assert_float_equal(cov_agent_epsilon(&A0), 0.95, 1e-15);
    A0.steps = 10000;
    assert_float_equal(cov_agent_epsilon(&A0), 0.05 + 0.9 * exp(-1.0), 1e-15);
    A0.steps = 2000000;
    assert_float_equal(cov_agent_epsilon(&A0), 0.05, 1e-15);
    /* the portable exponential matches libm closely everywhere it is used */
    for (double x = -60.0; x <= 5.0; x += 0.013) {
        double ref = exp(x), got = cov_exp(x);
        assert_true(fabs(got - ref) <= 4e-16 * ref);
    }
    assert_true(cov_exp(-800.0) == 0.0);
    assert_true(cov_exp(0.0) == 1.0);
}

static void test_explore_is_shared(void **state)
{
    (void)state;
    cov_agent_params p0 = paper_params(0), p1 = paper_params(1);
    test_agent_init(&A0, &p0);
    test_agent_init(&A1, &p1);
    cov_state s = st(0, 0, 1, 6, 6, 3);
    int seen[36] = {0};
    for (int k = 0; k < 3600; k++) {
        cov_decision d0, d1;
        cov_agent_decide(&A0, &s, 1.0, &A0.shared, &d0);
        cov_agent_decide(&A1, &s, 1.0, &A1.shared, &d1);
        assert_int_equal(d0.joint, d1.joint); /* the same shared stream */
        assert_true(d0.explored && d0.joint >= 0 && d0.joint < 36);
        seen[d0.joint]++;
    }
    for (int a = 0; a < 36; a++)
        assert_true(seen[a] > 50 && seen[a] < 160); /* ~100 each */
}

static void test_greedy_ties_and_dominant(void **state)
{
    (void)state;
    cov_agent_params p0 = paper_params(0);
    test_agent_init(&A0, &p0);
    cov_state s = st(2, 2, 2, 4, 4, 2);
    /* theta = 0: every joint action ties and is a pure equilibrium: drawn
     * uniformly from the stream, without the LP */
    int seen[36] = {0};
    for (int k = 0; k < 3600; k++) {
        cov_decision d;
        cov_agent_decide(&A0, &s, 0.0, &A0.shared, &d);
        assert_false(d.explored);
        assert_false(d.used_lp);
        assert_int_equal(d.ties, 36);
        seen[d.joint]++;
    }
    for (int a = 0; a < 36; a++)
        assert_true(seen[a] > 50);
    /* identical interests with one best joint action: always it */
    for (int j = 0; j < 2; j++)
        cov_agent_apply_td(&A0, j, &s, 22, 1.0);
    for (int k = 0; k < 100; k++) {
        cov_decision d;
        cov_agent_decide(&A0, &s, 0.0, &A0.shared, &d);
        assert_int_equal(d.joint, 22);
        assert_int_equal(d.ties, 1);
        assert_false(d.used_lp);
    }
    assert_int_equal(A0.lp_solves, 0);
}

static void test_general_sum_uses_lp(void **state)
{
    (void)state;
    /* A game where the welfare maximum is not an equilibrium: drone 0 gains
     * by deviating from the joint action both prefer. Then the LP runs and
     * the drawn joint action has positive probability in its solution. */
    cov_agent_params p0 = paper_params(0);
    test_agent_init(&A0, &p0);
    cov_state s = st(2, 2, 2, 4, 4, 2);
    /* joint 0 = (0,0): welfare 2 for both; joint 1 = (1,0): drone 0 gets 1.5
     * alone (deviation gain), drone 1 gets -1 */
    cov_agent_apply_td(&A0, 0, &s, 0, 1.0 / 0.6);  /* Q_0(0) = 1 */
    cov_agent_apply_td(&A0, 1, &s, 0, 1.0 / 0.6);  /* Q_1(0) = 1 */
    cov_agent_apply_td(&A0, 0, &s, 1, 1.5 / 0.6);  /* Q_0(1) = 1.5 */
    cov_agent_apply_td(&A0, 1, &s, 1, -1.0 / 0.6); /* Q_1(1) = -1 */
    double pay[2 * 36];
    for (int j = 0; j < 2; j++)
        for (int a = 0; a < 36; a++)
            pay[j * 36 + a] = (double)cov_agent_q(&A0, j, &s, a);
    assert_false(cov_ce_pure_ok(2, pay, 0));
    cov_decision d;
    cov_agent_decide(&A0, &s, 0.0, &A0.shared, &d);
    assert_true(d.used_lp);
    assert_int_equal(d.lp_status, COV_LP_OPTIMAL);
    assert_int_equal(A0.lp_solves, 1);
    static cov_ce_ws ws;
    double prob[36];
    cov_lp_info info;
    assert_int_equal(cov_ce_solve(&ws, 2, pay, &p0.lp, prob, &info), COV_LP_OPTIMAL);
    assert_true(prob[d.joint] > 0.0);
}

static void test_replicas_and_digest(void **state)
{
    (void)state;
    cov_agent_params p0 = paper_params(0), p1 = paper_params(1);
    test_agent_init(&A0, &p0);
    test_agent_init(&A1, &p1);
    cov_state s = st(3, 3, 1, 0, 6, 2);
    /* each drone applies both reported errors to its copies */
    double delta[2] = {0.25, -0.125};
    for (int j = 0; j < 2; j++) {
        cov_agent_apply_td(&A0, j, &s, 5, delta[j]);
        cov_agent_apply_td(&A1, j, &s, 5, delta[j]);
    }
    for (int j = 0; j < 2; j++)
        assert_true(cov_agent_digest(&A0, j) == cov_agent_digest(&A1, j));
    assert_true(cov_agent_digest(&A0, 0) != cov_agent_digest(&A0, 1));
    cov_agent_apply_td(&A1, 1, &s, 5, 1e-3);
    assert_true(cov_agent_digest(&A0, 1) != cov_agent_digest(&A1, 1));
}

/* ---- method = improved ---- */

/* A build whose theta is sized for the paper's method only (the Cortex-M4F
 * presets: COV_IMPROVED_MAX=OFF) cannot hold the improved theta here. */
#if COV_IMPROVED_MAX
#define NEED_IMPROVED() ((void)0)
#else
#define NEED_IMPROVED() skip()
#endif

static cov_agent_params improved_params(int id, int n)
{
    cov_agent_params p = paper_params(id);
    p.n = n;
    p.method = COV_METHOD_IMPROVED;
    p.alpha = 1.0;
    p.eps_min = 0.01;
    p.eps_decay_episodes = 50.0;
    p.cells = 1;
    p.success_reward = 0.1;
    return p;
}

/* a deterministic pseudo-random theta for every copy (equal copies: 1) */
static void fill_theta(cov_agent *a, int equal, uint32_t seed)
{
    uint32_t x = seed;
    for (int j = 0; j < a->p.n; j++) {
        if (equal)
            x = seed;
        for (int k = 0; k < cov_agent_theta_len(a); k++) {
            x = x * 1664525u + 1013904223u;
            a->theta[j][k] = (cov_real)((double)(x >> 8) / 16777216.0 - 0.5);
        }
    }
}

static cov_state st3(const int v[])
{
    cov_state s;
    memset(&s, 0, sizeof s);
    for (int d = 0; d < 4 && d < COV_MAX_DRONES; d++) {
        s.p[d].x = (uint8_t)v[3 * d];
        s.p[d].y = (uint8_t)v[3 * d + 1];
        s.p[d].z = (uint8_t)v[3 * d + 2];
    }
    return s;
}

/* cov_team_learn checks every TD error before any update: a transition
 * whose error is not finite (here drone 1's reward is infinite) changes no
 * copy and no step count, names the drone, and a finite one learns. Both
 * methods; the paper's and the improved one's copies alike. */
static void test_team_learn_checks_first(void **state)
{
    (void)state;
    for (int method = COV_METHOD_PAPER; method <= COV_METHOD_IMPROVED; method++) {
        cov_agent_params p = paper_params(0);
        p.method = method;
        assert_int_equal(test_agent_init(&A0, &p), COV_AGENT_OK);
        cov_state s = st(1, 1, 1, 4, 4, 2), s2 = st(2, 1, 1, 4, 4, 2);
        double r[2] = {0.5, INFINITY}, delta[2] = {7.0, 7.0};
        const uint64_t d0 = cov_agent_digest(&A0, 0), d1 = cov_agent_digest(&A0, 1);
        int bad = -1;
        assert_int_equal(cov_team_learn(&A0, &s, 1, r, &s2, 0, delta, &bad), -1);
        assert_int_equal(bad, 1);
        assert_true(cov_agent_digest(&A0, 0) == d0 && cov_agent_digest(&A0, 1) == d1);
        assert_int_equal((int)A0.steps, 0);
        assert_true(delta[0] == 7.0 && delta[1] == 7.0); /* untouched */
        r[1] = 0.5;
        assert_int_equal(cov_team_learn(&A0, &s, 1, r, &s2, 0, delta, &bad), 0);
        assert_int_equal((int)A0.steps, 1);
        assert_true(cov_agent_digest(&A0, 0) != d0 && cov_agent_digest(&A0, 1) != d1);
        assert_true(delta[0] == 0.5 - (method == COV_METHOD_IMPROVED ? p.step_cost : 0.0));
    }
}

/* The workspace: its size bounds every parameter set at this build's
 * maxima (COV_AGENT_MEM_MAX, for static placement), a workspace too small,
 * missing or misaligned is refused, and cov_agent_copy makes an agent that
 * decides and learns as its source does. */
static void test_memory(void **state)
{
    (void)state;
    static _Alignas(8) unsigned char mem[COV_AGENT_MEM_MAX + 8];
    for (int method = COV_METHOD_PAPER; method <= COV_METHOD_IMPROVED; method++) {
        for (int n = 1; n <= COV_MAX_DRONES; n++) {
            cov_agent_params p;
            cov_agent_params_paper(&p, 0, n, COV_MAX_X, COV_MAX_Y, COV_MAX_Z, 3);
            p.method = method;
            p.view = method == COV_METHOD_IMPROVED;
            p.lambda = method == COV_METHOD_IMPROVED ? 0.99 : 0.0;
            const size_t need = cov_agent_mem_size(&p);
            if (need == 0) /* theta does not fit this build (COV_IMPROVED_MAX=OFF) */
                continue;
            assert_true(need <= COV_AGENT_MEM_MAX);
            cov_agent a;
            assert_int_equal(cov_agent_init(&a, &p, mem, need - 1), COV_AGENT_E_MEMORY);
            assert_int_equal(cov_agent_init(&a, &p, NULL, need), COV_AGENT_E_MEMORY);
            assert_int_equal(cov_agent_init(&a, &p, mem + 4, need), COV_AGENT_E_MEMORY);
            assert_int_equal(cov_agent_init(&a, &p, mem, need), COV_AGENT_OK);
        }
    }
    cov_agent_params bad = paper_params(0);
    bad.n = 0;
    assert_int_equal(cov_agent_mem_size(&bad), 0);
    /* a copy decides and learns as its source */
    cov_agent_params p = paper_params(0);
    assert_int_equal(test_agent_init(&A0, &p), COV_AGENT_OK);
    assert_int_equal(test_agent_init(&A1, &p), COV_AGENT_OK);
    cov_rng g;
    cov_rng_seed(&g, 4, 4);
    for (int j = 0; j < 2; j++)
        for (int k = 0; k < cov_agent_theta_len(&A0); k++)
            A0.theta[j][k] = (cov_real)((double)cov_rng_below(&g, 1000) / 1000.0);
    A0.steps = 77;
    assert_int_equal(cov_agent_copy(&A1, &A0), COV_AGENT_OK);
    assert_true(A1.steps == 77 && cov_agent_digest(&A1, 1) == cov_agent_digest(&A0, 1));
    cov_state s = st(1, 1, 1, 4, 4, 2);
    cov_decision d0, d1;
    cov_team_decide(&A0, &s, &d0);
    cov_team_decide(&A1, &s, &d1);
    assert_int_equal(d0.joint, d1.joint);
    cov_agent_params other = paper_params(0);
    other.n = 1;
    assert_int_equal(test_agent_init(&A1, &other), COV_AGENT_OK);
    assert_int_equal(cov_agent_copy(&A1, &A0), COV_AGENT_E_PARAM);
}

static void test_improved_sizes_and_params(void **state)
{
    (void)state;
    NEED_IMPROVED();
    cov_agent_params p = improved_params(0, 2);
    assert_int_equal(test_agent_init(&A0, &p), COV_AGENT_OK);
    /* own cells: 2 drones 196 cells; pair offsets: (2 min(6, REL) + 1)^2 7;
     * the pair's joint cells 196^2 (within COV_IMP_PCELL_MAX); the scalars */
    const int r = 6 < COV_REL_MAX ? 6 : COV_REL_MAX, noff = (2 * r + 1) * (2 * r + 1) * 7;
    const int pc = 196 * 196 <= COV_IMP_PCELL_MAX ? 196 * 196 : 0;
    assert_int_equal(cov_agent_theta_len(&A0), 2 * 196 + noff + pc + IMP_W_COUNT);
    /* without cells: the offsets and the scalars only, whatever the grid */
    p.cells = 0;
    assert_int_equal(test_agent_init(&A0, &p), COV_AGENT_OK);
    assert_int_equal(cov_agent_theta_len(&A0), noff + IMP_W_COUNT);
    p.view = 1; /* and the map */
    assert_int_equal(test_agent_init(&A0, &p), COV_AGENT_OK);
    assert_int_equal(cov_agent_theta_len(&A0), noff + IMP_W_COUNT + 49);
    /* tiles: blocks of 2 x 2 (4 x 4 x 4 cells, and shifted by one cell 4 x 4 x 4
     * too) and 4 x 4 (2 x 2 x 4, shifted 3 x 3 x 4) for each drone, and for the
     * pair every tiling whose joint cells fit, finest first */
    p = improved_params(0, 2);
    p.tiles = 2;
    if (COV_IMP_LEVELS >= 3) {
        assert_int_equal(test_agent_init(&A0, &p), COV_AGENT_OK);
        const int t[5] = {196, 64, 64, 16, 36};
        int u = 0, c = 0;
        long budget = COV_IMP_PCELL_MAX;
        for (int k = 0; k < 5; k++) {
            u += 2 * t[k];
            if ((long)t[k] * t[k] <= budget) {
                c += t[k] * t[k];
                budget -= (long)t[k] * t[k];
            }
        }
        assert_int_equal(cov_agent_theta_len(&A0), u + noff + c + IMP_W_COUNT);
    }
    p.tiles = COV_IMP_LEVELS; /* beyond the build's levels */
    assert_int_equal(test_agent_init(&A1, &p), COV_AGENT_E_PARAM);
    p = improved_params(0, 2);
    cov_agent_params bad = p;
    bad.method = 7;
    assert_int_equal(test_agent_init(&A1, &bad), COV_AGENT_E_PARAM);
    bad = p;
    bad.eps_decay_episodes = -1.0;
    assert_int_equal(test_agent_init(&A1, &bad), COV_AGENT_E_PARAM);
    bad = p;
    bad.lambda = 1.0;
    assert_int_equal(test_agent_init(&A1, &bad), COV_AGENT_E_PARAM);
    bad = p;
    bad.step_cost = -1.0;
    assert_int_equal(test_agent_init(&A1, &bad), COV_AGENT_E_PARAM);
    bad = p;
    bad.cells = 2;
    assert_int_equal(test_agent_init(&A1, &bad), COV_AGENT_E_PARAM);
    bad = p;
    bad.identical = -1;
    assert_int_equal(test_agent_init(&A1, &bad), COV_AGENT_E_PARAM);
    bad = p;
    bad.success_reward = NAN;
    assert_int_equal(test_agent_init(&A1, &bad), COV_AGENT_E_PARAM);
    /* the paper's method ignores the improved keys */
    bad = paper_params(0);
    bad.eps_decay_episodes = 0.0;
    assert_int_equal(test_agent_init(&A1, &bad), COV_AGENT_OK);
    /* a team larger than the LP's: identical rewards only (no stage game of
     * 6^n joint actions to solve); with them, the build's largest team */
    bad = improved_params(0, COV_MAX_DRONES);
    bad.cells = 0;
    bad.identical = 1;
    assert_int_equal(test_agent_init(&A1, &bad), COV_AGENT_OK);
    bad.identical = 0;
    assert_int_equal(test_agent_init(&A1, &bad),
                     COV_MAX_DRONES > COV_LP_MAX_DRONES ? COV_AGENT_E_PARAM : COV_AGENT_OK);
}

/* The next 24 bits of a linear congruential sequence */
static uint32_t lcg_next(uint32_t *x)
{
    *x = *x * 1664525u + 1013904223u;
    return *x >> 8;
}

/* n drones packed at random in a box of side b at (x0, y0, z0 = 1) */
static cov_state packed_state(int n, int x0, int y0, int b, int bz, uint32_t *x)
{
    cov_state s;
    memset(&s, 0, sizeof s);
    for (int d = 0; d < n; d++) {
        int again;
        do {
            s.p[d].x = (uint8_t)(x0 + (int)(lcg_next(x) % (uint32_t)b));
            s.p[d].y = (uint8_t)(y0 + (int)(lcg_next(x) % (uint32_t)b));
            s.p[d].z = (uint8_t)(1 + lcg_next(x) % (uint32_t)bz);
            again = 0;
            for (int e = 0; e < d; e++)
                again |= cov_same_pos(s.p[e], s.p[d]);
        } while (again);
    }
    return s;
}

/* The afterstate of joint action A leaves every drone where it is */
static int is_stay(int n, int nx, int ny, int nz, const cov_state *s, cov_joint A);

/* The decision of identical interests against brute force: its value is
 * the maximum of cov_agent_q over every joint action (which follows the
 * simulator's rule on its own), the number of maximisers it reports is the
 * brute-force count, and with avoid_stay the value is the maximum over the
 * joint actions that move some drone; the coordination graph and the
 * enumeration of every joint action (ws->enumerate) give the same joint
 * action from the same shared stream, ties included (theta on a coarse
 * grid of values: many ties). Drones packed in a 3 x 3 x 3 box (clusters
 * whose moves block one another) and spread out, with and without cells,
 * a map and a camera, shared tables, the team's recent path, 2 to 6
 * drones (brute force over 6^6 joint actions; the enumeration up to the
 * LP's team). */
static void test_improved_enumeration_exact(void **state)
{
    (void)state;
    NEED_IMPROVED();
    uint32_t x = 12345u;
    int tied = 0, checked = 0;
    static cov_agent_static E;
    for (int n = 2; n <= COV_MAX_DRONES && n <= 6; n++) {
        const int trials = n <= 4 ? 24 : n == 5 ? 4 : 1;
        for (int c = 0; c < 10; c++) {
            /* c = 8, 9: a field never seen (no cells: the tables relative
             * to the map and the term of the ground never seen) */
            const int blind = c >= 8;
            cov_agent_params p = improved_params(0, n);
            p.nx = p.ny = 6;
            p.nz = 4;
            p.identical = 1;
            p.share = c % 2;
            p.cells = blind ? 0 : c / 2 % 2;
            p.tiles = p.cells ? (c + n) % 3 : 0; /* coarser levels too */
            p.view = blind ? 1 : c / 4;
            p.relative = blind;
            p.unseen = blind;
            p.field_random = blind;
            p.recent = c == 9 ? 3 : 0; /* and the team's recent path */
            p.avoid_stay = 0;
            p.step_cost = 0.01;
            p.success_reward = 100.0; /* above any F: a success in reach is the maximum */
            assert_int_equal(test_agent_init(&A0, &p), COV_AGENT_OK);
            const double win = (double)(cov_real)(100.0 - 0.01);
            const int len = cov_agent_theta_len(&A0);
            for (int k = 0; k < len; k++) /* values k/32: ties among sums */
                A0.theta[0][k] = (cov_real)((double)(lcg_next(&x) % 9u) / 32.0 - 0.125);
            if (p.view) {
                for (int k = A0.ws->mbase; k < len; k++)
                    A0.theta[0][k] = (cov_real)0;
                int half[COV_MAX_Z] = {0};
                for (int z = 1; z < p.nz; z++)
                    half[z] = (z + 1) / 2;
                cov_agent_set_camera(&A0, half);
            }
            for (int trial = 0; trial < trials; trial++) {
                const int box = trial % 2 ? 3 : 6;
                cov_state s = packed_state(n, box == 3 ? 1 : 0, box == 3 ? 1 : 0, box,
                                           box == 3 ? 3 : 3, &x);
                for (int t = 0; p.recent && t < 4; t++) {
                    /* a path through the cells around s, then s */
                    cov_state r = s;
                    for (int d = 0; d < n && t < 3; d++)
                        r.p[d] = cov_move1(s.p[d], (int)(lcg_next(&x) % 6u), p.nx, p.ny, p.nz);
                    assert_int_equal(cov_agent_path_push(&A0, &r), 1);
                }
                if (p.view) {
                    uint64_t seen[COV_MAP_WORDS];
                    for (int k = 0; k < COV_MAP_WORDS; k++)
                        seen[k] = (uint64_t)lcg_next(&x) << 40 ^ (uint64_t)lcg_next(&x) << 16 ^
                                  lcg_next(&x);
                    cov_agent_observe(&A0, &s, seen);
                }
                /* brute force (the state's geometry kept, as a decision does) */
                imp_local_keep(&A0, &s);
                static double qa[46656];
                double best = -1e300, bestmove = -1e300;
                int64_t count = 0;
                int moves = 0;
                for (cov_joint A = 0; A < A0.nj; A++) {
                    const double q = qa[A] = (double)cov_agent_q(&A0, 0, &s, A);
                    if (q > best) {
                        best = q;
                        count = 0;
                    }
                    count += q == best;
                    if (!is_stay(n, p.nx, p.ny, p.nz, &s, A)) {
                        moves = 1;
                        bestmove = q > bestmove ? q : bestmove;
                    }
                }
                for (int avoid = 0; avoid < 2; avoid++) {
                    A0.p.avoid_stay = avoid;
                    cov_rng keep = A0.shared;
                    cov_decision d;
                    cov_agent_decide(&A0, &s, 0.0, &A0.shared, &d);
                    assert_int_equal(A0.ws->graph_overflows, 0);
                    const double qd = qa[d.joint];
                    assert_true(cov_agent_qmax(&A0, 0, &s) == (cov_real)best);
                    if (!avoid) {
                        assert_true(qd == best);
                        /* the count (with view the scalars' fractions can
                         * round to one float from several fixed-point values:
                         * the brute force may count more) */
                        if (!p.view)
                            assert_int_equal(d.ties, count);
                        else
                            assert_true(d.ties >= 1 && d.ties <= count);
                        tied += count > 1;
                    } else if (moves && !(p.view && best == win)) {
                        assert_true(qd == bestmove);
                        assert_false(is_stay(n, p.nx, p.ny, p.nz, &s, d.joint));
                    }
                    checked++;
                    if (n > COV_LP_MAX_DRONES)
                        continue;
                    /* the enumeration: the same joint action, the same draws */
                    assert_int_equal(cov_agent_init_static(&E, &p), COV_AGENT_OK);
                    E.a.p.avoid_stay = avoid;
                    memcpy(E.a.theta[0], A0.theta[0], (size_t)len * sizeof(cov_real));
                    if (p.view) {
                        cov_agent_learning l;
                        cov_agent_get_learning(&A0, &l);
                        const cov_real *th[COV_MAX_DRONES] = {A0.theta[0]};
                        memcpy(E.a.ws->vhalf, A0.ws->vhalf, sizeof E.a.ws->vhalf);
                        assert_int_equal(cov_agent_restore(&E.a, &l, th), COV_AGENT_OK);
                    }
                    E.a.ws->enumerate = 1;
                    E.a.shared = keep;
                    cov_decision e;
                    cov_agent_decide(&E.a, &s, 0.0, &E.a.shared, &e);
                    assert_int_equal(e.joint, d.joint);
                    assert_int_equal(e.ties, d.ties);
                    assert_true(E.a.shared.state == A0.shared.state);
                }
            }
        }
    }
    assert_true(tied > 20); /* the ties were exercised */
    assert_true(checked > 380);
}

/* A big team whose graph does not fit the pool (here a pool of 16
 * entries; on a host, a team bunched into one cluster of 6^k joint moves):
 * the decision is a local maximum by iterated best responses, counted,
 * the same on two copies; no drone alone can raise Q by changing its
 * action; never worse than every drone's first action (the joint action 0
 * it used to fall back to). */
static void test_improved_graph_overflow_local(void **state)
{
    (void)state;
    NEED_IMPROVED();
#if COV_MAX_DRONES < 6
    skip(); /* a build for smaller teams */
#else
    uint32_t x = 777u;
    for (int trial = 0; trial < 6; trial++) {
        const int n = 5 + trial % 2;
        cov_agent_params p = improved_params(0, n);
        p.nx = p.ny = 6;
        p.nz = 4;
        p.identical = 1;
        p.share = 1;
        p.view = 0;
        p.avoid_stay = 0;
        assert_int_equal(test_agent_init(&A0, &p), COV_AGENT_OK);
        const int len = cov_agent_theta_len(&A0);
        for (int k = 0; k < len; k++)
            A0.theta[0][k] = (cov_real)((double)(lcg_next(&x) % 97u) / 64.0 - 0.75);
        cov_state s = packed_state(n, 1, 1, 3, 3, &x);
        A0.ws->pool_len = 16; /* nothing fits */
        const uint32_t before = A0.ws->graph_overflows;
        cov_decision d, d2;
        cov_rng r1 = A0.shared, r2 = A0.shared;
        cov_agent_decide(&A0, &s, 0.0, &r1, &d);
        assert_true(A0.ws->graph_overflows > before);
        cov_agent_decide(&A0, &s, 0.0, &r2, &d2);
        assert_int_equal(d.joint, d2.joint);
        assert_true(d.joint >= 0 && d.joint < cov_joint_count(n));
        const double q = (double)cov_agent_q(&A0, 0, &s, d.joint);
        assert_true(q >= (double)cov_agent_q(&A0, 0, &s, 0));
        uint8_t act[COV_MAX_DRONES];
        cov_joint_decode(n, d.joint, act);
        for (int dr = 0; dr < n; dr++) {
            for (uint8_t k = 0; k < COV_NUM_ACTIONS; k++) {
                uint8_t b[COV_MAX_DRONES];
                memcpy(b, act, sizeof b);
                b[dr] = k;
                assert_true((double)cov_agent_q(&A0, 0, &s, cov_joint_encode(n, b)) <= q);
            }
        }
        /* the TD target's maximum is that local maximum's value */
        assert_true(cov_agent_qmax(&A0, 0, &s) == (cov_real)q);
    }
#endif
}

static int is_stay(int n, int nx, int ny, int nz, const cov_state *s, cov_joint A)
{
    if (n < 1 || n > COV_MAX_DRONES)
        return 0;
    uint8_t act[COV_MAX_DRONES];
    cov_joint_decode(n, A, act);
    cov_state t = *s;
    cov_moves_apply(n, nx, ny, nz, t.p, act);
    for (int d = 0; d < n; d++)
        if (!cov_same_pos(t.p[d], s->p[d]))
            return 0;
    return 1;
}

/* Among tied maxima the shared stream picks: over many draws every
 * maximiser of a state with several (and only maximisers) is picked, and
 * two agents with the same stream pick alike. */
static void test_improved_ties_spread(void **state)
{
    (void)state;
    NEED_IMPROVED();
    cov_agent_params p = improved_params(0, 3);
    p.identical = 1;
    p.cells = 0;
    assert_int_equal(test_agent_init(&A0, &p), COV_AGENT_OK);
    /* theta 0: every joint action ties (6^3 maximisers) */
    cov_state s = st3((const int[12]){1, 1, 1, 4, 4, 2, 1, 5, 3}); /* a 4th drone unused: 0, 0, 0 */
    int picked[216] = {0}, distinct = 0;
    for (int k = 0; k < 2000; k++) {
        cov_decision d;
        cov_agent_decide(&A0, &s, 0.0, &A0.shared, &d);
        assert_int_equal(d.ties, 216);
        assert_true(d.joint >= 0 && d.joint < 216);
        distinct += picked[d.joint]++ == 0;
    }
    assert_true(distinct > 150); /* 2000 draws of 216: about 216 (1 - e^-9.3) */
}

/* The factored Q: the maximum the decision and the TD error use equals the
 * brute-force maximum of cov_agent_q over every joint action, for 2, 3 and
 * 4 drones. */
static void test_improved_q_and_max(void **state)
{
    (void)state;
    NEED_IMPROVED();
    static const int pos[12] = {1, 2, 1, 5, 0, 3, 3, 3, 2, 6, 6, 1};
    for (int m = 4; m <= 2 * COV_MAX_DRONES + 1 && m <= 9; m++) {
        const int n = m / 2;
        cov_agent_params p = improved_params(0, n);
        p.share = m % 2; /* the shared tables too */
        assert_int_equal(test_agent_init(&A0, &p), COV_AGENT_OK);
        fill_theta(&A0, 0, 11u + (uint32_t)n);
        cov_state s = st3(pos);
        cov_real best = cov_agent_q(&A0, 1, &s, 0);
        for (int A = 1; A < A0.nj; A++) {
            cov_real q = cov_agent_q(&A0, 1, &s, A);
            best = q > best ? q : best;
        }
        assert_true(cov_agent_qmax(&A0, 1, &s) == best);
    }
}

/* A TD update moves Q_j(s, joint) by alpha delta exactly in all (the step
 * is normalised by the active entries), touches only those entries, and
 * another joint action that shares some of them moves by less. */
static void test_improved_td_update(void **state)
{
    (void)state;
    NEED_IMPROVED();
    cov_agent_params p = improved_params(0, 2);
    p.alpha = 0.5;
    test_agent_init(&A0, &p);
    cov_state s = st(1, 1, 1, 4, 5, 2);
    cov_agent_apply_td(&A0, 0, &s, 7, 0.9);
    assert_int_equal(nonzeros(&A0, 0), 2 + 2); /* n own + offset and cells per pair */
    assert_int_equal(nonzeros(&A0, 1), 0);
    assert_float_equal(cov_agent_q(&A0, 0, &s, 7), 0.45, 1e-6);
    /* joint 8 = (2, 1) shares drone 1's own term (action 1) with 7 = (1, 1) */
    assert_float_equal(cov_agent_q(&A0, 0, &s, 8), 0.1125, 1e-6);
    /* joint 0 = (0, 0) leads to the same offset of the pair as 7 */
    assert_float_equal(cov_agent_q(&A0, 0, &s, 0), 0.1125, 1e-6);
    /* joint 34 = (4, 5): drone 0 stays (lowest altitude), drone 1 climbs:
     * no entry in common */
    assert_float_equal(cov_agent_q(&A0, 0, &s, 34), 0.0, 0.0);
    /* the TD error of a terminal step is r - step_cost - Q */
    p.step_cost = 0.25;
    test_agent_init(&A1, &p);
    assert_float_equal(cov_agent_td_error(&A1, &s, 7, 1.0, &s, 1), 0.75, 1e-12);
}

/* Greedy decisions pick a welfare maximum (the brute-force argmax of
 * sum_j Q_j over every joint action) when the drones' tables are equal
 * (identical interest, no LP); with different tables a pure maximum that
 * is an equilibrium, else the LP. */
static void test_improved_decide(void **state)
{
    (void)state;
    NEED_IMPROVED();
    static const int pos[12] = {0, 1, 1, 3, 4, 2, 6, 2, 3, 2, 5, 1};
    for (int n = 2; n <= COV_MAX_DRONES && n <= 4; n++) {
        for (int equal = 0; equal < 2; equal++) {
            cov_agent_params p = improved_params(0, n);
            test_agent_init(&A0, &p);
            fill_theta(&A0, equal, 99u + (uint32_t)n);
            cov_state s = st3(pos);
            cov_decision d;
            cov_agent_decide(&A0, &s, 0.0, &A0.shared, &d);
            assert_false(d.explored);
            if (equal) {
                assert_false(d.used_lp);
                double w = 0, wbest = -1e300;
                for (int A = 0; A < A0.nj; A++) {
                    double v = 0;
                    for (int j = 0; j < n; j++)
                        v += (double)cov_agent_q(&A0, j, &s, A);
                    wbest = v > wbest ? v : wbest;
                    if (A == d.joint)
                        w = v;
                }
                assert_float_equal(w, wbest, 1e-5);
            } else if (!d.used_lp) {
                /* a pure equilibrium: nobody gains by deviating alone */
                for (int i = 0, stp = 1; i < n; i++, stp *= 6) {
                    int a = d.joint / stp % 6;
                    for (int b = 0; b < 6; b++)
                        assert_true(cov_agent_q(&A0, i, &s, d.joint + (b - a) * stp) <=
                                    cov_agent_q(&A0, i, &s, d.joint) + 1e-6f);
                }
            } else {
                assert_int_equal(d.lp_status, COV_LP_OPTIMAL);
            }
        }
    }
}

/* The simulator's moves, written again here: drones in order, one cell
 * along an axis clipped to the grid (altitudes 1 .. nz - 1), a drone whose
 * target cell holds another drone stays. */
static cov_state model_step(const cov_agent_params *p, cov_state s, int joint)
{
    for (int i = 0; i < p->n; i++, joint /= 6) {
        cov_pos t = s.p[i];
        int a = joint % 6;
        if (a == 0 && t.x > 0) t.x--;
        if (a == 1 && t.x + 1 < p->nx) t.x++;
        if (a == 2 && t.y > 0) t.y--;
        if (a == 3 && t.y + 1 < p->ny) t.y++;
        if (a == 4 && t.z > 1) t.z--;
        if (a == 5 && t.z + 1 < p->nz) t.z++;
        int blocked = 0;
        for (int j = 0; j < p->n; j++)
            blocked |= j != i && s.p[j].x == t.x && s.p[j].y == t.y && s.p[j].z == t.z;
        if (!blocked)
            s.p[i] = t;
    }
    return s;
}

static int same_state(int n, const cov_state *u, const cov_state *v)
{
    for (int d = 0; d < n; d++)
        if (u->p[d].x != v->p[d].x || u->p[d].y != v->p[d].y || u->p[d].z != v->p[d].z)
            return 0;
    return 1;
}

/* u and v hold the same cells, in any order of the drones */
static int same_cells(int n, const cov_state *u, const cov_state *v)
{
    for (int d = 0; d < n; d++) {
        int found = 0;
        for (int e = 0; e < n; e++)
            found |= same_state(1, &(cov_state){{u->p[d]}}, &(cov_state){{v->p[e]}});
        if (!found)
            return 0;
    }
    return 1;
}

/* Q of the improved method is a value of the afterstate: two joint actions
 * that lead to the same state (walls, blocked moves) have the same Q bit
 * for bit, two that lead to different ones almost surely not (random
 * theta); a TD update of (s, A) moves every (s, B) with the same afterstate
 * alike. Drones side by side (moves blocked) and apart, 2 to 4 drones. */
static void test_improved_afterstate(void **state)
{
    (void)state;
    NEED_IMPROVED();
    static const int apart[12] = {0, 1, 1, 3, 4, 2, 6, 2, 3, 2, 6, 1};
    static const int close[12] = {1, 1, 1, 2, 1, 1, 1, 2, 1, 2, 2, 2};
    for (int n = 2; n <= COV_MAX_DRONES && n <= 4; n++) {
        for (int c = 0; c < 4; c++) {
            cov_agent_params p = improved_params(0, n);
            p.share = c / 2; /* the shared tables too */
            test_agent_init(&A0, &p);
            fill_theta(&A0, 0, 5u + (uint32_t)n);
            cov_state s = st3(c % 2 ? close : apart);
            int shared = 0, blocked = 0;
            static cov_state after[COV_MAX_JOINT];
            static cov_real q[COV_MAX_JOINT];
            for (int A = 0; A < A0.nj; A++) {
                after[A] = model_step(&p, s, A);
                q[A] = cov_agent_q(&A0, 1, &s, A);
                /* a blocked move: the drone stays though its action moves it */
                for (int d = 0, k = A; d < n; d++, k /= 6) {
                    cov_agent_params one = p;
                    one.n = 1;
                    cov_state alone = s;
                    alone.p[0] = s.p[d];
                    cov_state moved = model_step(&one, alone, k % 6);
                    blocked += !same_state(1, &moved, &(cov_state){{after[A].p[d]}});
                }
            }
            for (int A = 0; A < A0.nj; A++) {
                for (int B = A + 1; B < A0.nj; B++) {
                    if (same_state(n, &after[A], &after[B])) {
                        shared++;
                        assert_true(memcmp(&q[A], &q[B], sizeof q[A]) == 0);
                    } else if (!p.share || !same_cells(n, &after[A], &after[B])) {
                        /* (shared tables: the same cells in another order
                         * have the same value) */
                        assert_true(q[A] != q[B]);
                    }
                }
            }
            assert_true(shared > 0);
            if (c % 2)
                assert_true(blocked > 0);
            /* one update, seen by every joint action with its afterstate */
            test_agent_init(&A1, &p);
            const int A = 1 + 6 * 2; /* drone 0 x+1, drone 1 y-1, the rest x- */
            cov_agent_apply_td(&A1, 0, &s, A, 1.0);
            cov_state sa = model_step(&p, s, A);
            for (int B = 0; B < A1.nj; B++) {
                cov_state sb = model_step(&p, s, B);
                if (same_state(n, &sa, &sb))
                    assert_float_equal(cov_agent_q(&A1, 0, &s, B), 1.0, 1e-6);
            }
            assert_float_equal(cov_agent_qmax(&A1, 0, &s), 1.0, 1e-6);
        }
    }
}

/* share = 1: one U table for every drone and one pair table for every pair,
 * the same entry for the pair's two orders. theta is smaller (2 drones:
 * 196 + offsets + 196^2), Q is symmetric under any permutation of the
 * drones (to rounding: the sum's order changes), and one update moves the
 * permuted state's Q as much. */
static void test_improved_shared(void **state)
{
    (void)state;
    NEED_IMPROVED();
    cov_agent_params p = improved_params(0, 2);
    p.share = 1;
    assert_int_equal(test_agent_init(&A0, &p), COV_AGENT_OK);
    int r = 6 < COV_REL_MAX ? 6 : COV_REL_MAX;
    const int noff = (2 * r + 1) * (2 * r + 1) * 7;
    assert_int_equal(cov_agent_theta_len(&A0), 196 + noff + 196 * 196 + IMP_W_COUNT);
    cov_agent_params bad = p;
    bad.share = 2;
    assert_int_equal(test_agent_init(&A1, &bad), COV_AGENT_E_PARAM);
    bad = p;
    bad.avoid_stay = -1;
    assert_int_equal(test_agent_init(&A1, &bad), COV_AGENT_E_PARAM);
    /* drones far apart (no move can be blocked): permuting the drones and
     * their actions alike keeps Q */
    static const int apart[12] = {0, 1, 1, 3, 4, 2, 6, 2, 3, 2, 6, 1};
    static const int perm[3][4] = {{1, 0, 2, 3}, {2, 0, 3, 1}, {3, 2, 1, 0}};
    for (int n = 2; n <= COV_MAX_DRONES && n <= 4; n++) {
        p = improved_params(0, n);
        p.share = 1;
        assert_int_equal(test_agent_init(&A0, &p), COV_AGENT_OK);
        fill_theta(&A0, 0, 3u + (uint32_t)n);
        cov_state s = st3(apart);
        for (int k = 0; k < 3; k++) {
            int pi[4], used = 0;
            for (int d = 0; d < 4; d++)
                if (perm[k][d] < n)
                    pi[used++] = perm[k][d]; /* a permutation of 0 .. n-1 */
            cov_state t = s;
            for (int d = 0; d < n; d++)
                t.p[pi[d]] = s.p[d];
            for (int A = 0; A < A0.nj; A += 7) {
                int B = 0, dig[4] = {0};
                for (int d = 0, x = A; d < n; d++, x /= 6)
                    dig[pi[d]] = x % 6;
                for (int d = n - 1; d >= 0; d--)
                    B = B * 6 + dig[d];
                assert_float_equal(cov_agent_q(&A0, 0, &s, A), cov_agent_q(&A0, 0, &t, B), 1e-5);
            }
        }
    }
    /* an update of one order is the other order's too */
    p = improved_params(0, 2);
    p.share = 1;
    test_agent_init(&A1, &p);
    cov_state s = st(1, 1, 1, 4, 5, 2), t = st(4, 5, 2, 1, 1, 1);
    cov_agent_apply_td(&A1, 0, &s, 7, 0.9); /* (1, 1): both x+1 */
    assert_float_equal(cov_agent_q(&A1, 0, &s, 7), 0.9, 1e-6);
    assert_float_equal(cov_agent_q(&A1, 0, &t, 7), 0.9, 1e-6);
    assert_int_equal(nonzeros(&A1, 0), 2 + 2); /* two U cells, one offset, one pair cell */
}

/* A joint action is a stay when every drone's move is clipped at the grid
 * or blocked by another drone; avoid_stay = 1 never picks one, even when
 * its value is the largest, and picks the best of the others; without it
 * the stay is picked; nor does the LP's draw when the tables differ. Every
 * joint action a stay (a 1 x 1 x 2 grid): a decision still. */
static void test_improved_avoid_stay(void **state)
{
    (void)state;
    NEED_IMPROVED();
    for (int sh = 0; sh < 2; sh++) {
        for (int c = 0; c < 2; c++) {
            /* c 0: corners, moves clipped; c 1: side by side, drone 0's
             * x+1 blocked by drone 1, whose x-1 is then blocked too */
            cov_state s = c ? st(0, 0, 1, 1, 0, 1) : st(0, 0, 1, 6, 6, 3);
            const int stay = c ? 1 + 6 * 0 : COV_XM + 6 * COV_ZP;
            for (int avoid = 0; avoid < 2; avoid++) {
                cov_agent_params p = improved_params(0, 2);
                p.share = sh;
                p.avoid_stay = avoid;
                assert_int_equal(test_agent_init(&A0, &p), COV_AGENT_OK);
                fill_theta(&A0, 1, 17u);
                /* the stay's afterstate (the state itself) the best by far */
                for (int j = 0; j < 2; j++)
                    cov_agent_apply_td(&A0, j, &s, stay, 100.0);
                cov_decision d;
                cov_agent_decide(&A0, &s, 0.0, &A0.shared, &d);
                cov_state after = model_step(&p, s, d.joint);
                if (!avoid) {
                    assert_true(same_state(2, &after, &s));
                    continue;
                }
                assert_false(same_state(2, &after, &s));
                double best = -1e300;
                for (int A = 0; A < A0.nj; A++) {
                    cov_state a2 = model_step(&p, s, A);
                    if (!same_state(2, &a2, &s) && (double)cov_agent_q(&A0, 0, &s, A) > best)
                        best = (double)cov_agent_q(&A0, 0, &s, A);
                }
                assert_float_equal((double)cov_agent_q(&A0, 0, &s, d.joint), best, 1e-9);
            }
        }
    }
    /* unequal tables: the pure shortcut often fails and the LP decides; a
     * draw never lands on a stay with avoid_stay, and does without */
    for (int avoid = 0; avoid < 2; avoid++) {
        int lp = 0, stays = 0;
        for (uint32_t seed = 1; seed <= 300; seed++) {
            cov_agent_params p = improved_params(0, 2);
            p.avoid_stay = avoid;
            test_agent_init(&A0, &p);
            fill_theta(&A0, 0, seed);
            cov_state s = seed % 2 ? st(0, 0, 1, 6, 6, 3) : st(0, 0, 1, 1, 0, 1);
            cov_decision d;
            cov_agent_decide(&A0, &s, 0.0, &A0.shared, &d);
            cov_state after = model_step(&p, s, d.joint);
            lp += d.used_lp;
            stays += same_state(2, &after, &s);
        }
        assert_true(lp > 30);
        if (avoid)
            assert_int_equal(stays, 0);
        else
            assert_true(stays > 0);
    }
    cov_agent_params p = improved_params(0, 1);
    p.nx = 1;
    p.ny = 1;
    p.nz = 2;
    p.avoid_stay = 1;
    assert_int_equal(test_agent_init(&A0, &p), COV_AGENT_OK);
    cov_state s;
    memset(&s, 0, sizeof s);
    s.p[0].z = 1;
    cov_decision d;
    cov_agent_decide(&A0, &s, 0.0, &A0.shared, &d);
    assert_true(d.joint >= 0 && d.joint < 6);
}

/* Epsilon decays per ended episode under the improved method, per step
 * under the paper's (which cov_agent_end_episode does not change). */
static void test_improved_epsilon(void **state)
{
    (void)state;
    NEED_IMPROVED();
    cov_agent_params p = improved_params(0, 2);
    test_agent_init(&A0, &p);
    assert_float_equal(cov_agent_epsilon(&A0), 0.95, 1e-12);
    A0.steps = 100000; /* steps do not count */
    assert_float_equal(cov_agent_epsilon(&A0), 0.95, 1e-12);
    for (int k = 0; k < 50; k++)
        cov_agent_end_episode(&A0);
    assert_float_equal(cov_agent_epsilon(&A0), 0.01 + 0.94 * exp(-1.0), 1e-12);
    assert_float_equal(cov_epsilon_of(&p, 0, 50), cov_agent_epsilon(&A0), 0.0);
    /* epsilon_decay_episodes = 0: Eq. 5 per step, for comparison */
    cov_agent_params ps = p;
    ps.eps_decay_episodes = 0.0;
    assert_float_equal(cov_epsilon_of(&ps, 10000, 50), 0.01 + 0.94 * exp(-1.0), 1e-12);
    cov_agent_params q = paper_params(0);
    test_agent_init(&A1, &q);
    cov_agent_end_episode(&A1);
    assert_float_equal(cov_agent_epsilon(&A1), 0.95, 1e-12);
    assert_float_equal(cov_epsilon_of(&q, 10000, 3), 0.05 + 0.9 * exp(-1.0), 1e-12);
    /* the episode count is part of the learning state */
    cov_agent_learning l;
    cov_agent_get_learning(&A0, &l);
    assert_int_equal(l.episodes, 50);
}

/* Watkins's trace: a later TD error reaches the earlier pair of the episode
 * by (gamma lambda); an exploratory decision cuts it, and so does the end
 * of an episode. */
static void test_improved_trace(void **state)
{
    (void)state;
    NEED_IMPROVED();
    cov_agent_params p = improved_params(0, 2);
    p.lambda = 0.5;
    test_agent_init(&A0, &p);
    cov_state s1 = st(1, 1, 1, 4, 4, 2), s2 = st(5, 5, 3, 0, 0, 1);
    double d0[2] = {0.0, 0.0}, d1[2] = {1.0, 1.0};
    A0.ws->last_explored = 0;
    cov_agent_learn_td(&A0, &s1, 3, d0);
    cov_agent_learn_td(&A0, &s2, 4, d1);
    assert_float_equal(cov_agent_q(&A0, 0, &s2, 4), 1.0, 1e-6);
    assert_float_equal(cov_agent_q(&A0, 0, &s1, 3), 0.45, 1e-6); /* gamma lambda */
    test_agent_init(&A1, &p);
    A1.ws->last_explored = 0;
    cov_agent_learn_td(&A1, &s1, 3, d0);
    A1.ws->last_explored = 1; /* the action at s2 was random: the trace is cut */
    cov_agent_learn_td(&A1, &s2, 4, d1);
    assert_float_equal(cov_agent_q(&A1, 0, &s1, 3), 0.0, 0.0);
    test_agent_init(&A1, &p);
    A1.ws->last_explored = 0;
    cov_agent_learn_td(&A1, &s1, 3, d0);
    cov_agent_end_episode(&A1);
    cov_agent_learn_td(&A1, &s2, 4, d1);
    assert_float_equal(cov_agent_q(&A1, 0, &s1, 3), 0.0, 0.0);
}

/* Two drones' agents fed the same rewards stay bit-identical (the replica
 * scheme), with the general-sum stage games of per-drone rewards. */
static void test_improved_replicas(void **state)
{
    (void)state;
    NEED_IMPROVED();
    cov_agent_params p0 = improved_params(0, 2), p1 = improved_params(1, 2);
    p0.lambda = p1.lambda = 0.5;
    test_agent_init(&A0, &p0);
    test_agent_init(&A1, &p1);
    cov_state s = st(0, 0, 1, 6, 6, 3);
    cov_rng world;
    cov_rng_seed(&world, 3, 9);
    for (int k = 0; k < 400; k++) {
        cov_decision a, b;
        cov_agent_decide(&A0, &s, 0.3, &A0.shared, &a);
        cov_agent_decide(&A1, &s, 0.3, &A1.shared, &b);
        assert_int_equal(a.joint, b.joint);
        cov_state s2 = s;
        s2.p[0].x = (uint8_t)cov_rng_below(&world, 7);
        s2.p[1].y = (uint8_t)cov_rng_below(&world, 7);
        double r[2] = {cov_rng_uniform(&world), -cov_rng_uniform(&world)};
        int term = k % 37 == 36;
        cov_team_learn(&A0, &s, a.joint, r, &s2, term, NULL, NULL);
        cov_team_learn(&A1, &s, a.joint, r, &s2, term, NULL, NULL);
        if (term) {
            cov_agent_end_episode(&A0);
            cov_agent_end_episode(&A1);
        }
        s = s2;
    }
    for (int j = 0; j < 2; j++)
        assert_true(cov_agent_digest(&A0, j) == cov_agent_digest(&A1, j));
    assert_true(cov_agent_digest(&A0, 0) != cov_agent_digest(&A0, 1));
}

/* The term of the ground never seen (unseen): a fourth scalar, after the
 * three (the map after it); its feature is the share of the ground never
 * seen less what each footprint would reveal, and a TD step moves Q by
 * exactly alpha delta with it. A layout without it is as before. */
static void test_improved_unseen(void **state)
{
    (void)state;
    NEED_IMPROVED();
    cov_agent_params p = improved_params(0, 2);
    p.view = 1;
    p.cells = 0;
    p.relative = 1;
    p.identical = 1;
    p.share = 1;
    p.alpha = 0.5;
    assert_int_equal(test_agent_init(&A0, &p), COV_AGENT_OK);
    p.unseen = 1;
    assert_int_equal(test_agent_init(&A1, &p), COV_AGENT_OK);
    /* the footprints' table (shared: 6^3 buckets x 4 altitudes), the scalar */
    assert_int_equal(cov_agent_theta_len(&A1), cov_agent_theta_len(&A0) + 864 + 1);
    assert_int_equal(A1.ws->mbase, A0.ws->mbase + 864 + 1);
    int half[COV_MAX_Z] = {0, 0, 1, 1};
    cov_agent_set_camera(&A1, half);
    cov_state s = st(1, 1, 2, 5, 5, 1);
    uint64_t seen[COV_MAP_WORDS] = {0};
    cov_agent_observe(&A1, &s, seen); /* a 3 x 3 footprint and one cell seen: no field */
    assert_int_equal(A1.ws->unmapped, 49 - 10);
    /* only the scalar: Q = w x_uns, x_uns = (39 - the cells never seen in
     * each footprint after the move) / 49 (the drones far apart: no move
     * blocked) */
    cov_real *th = A1.theta[0];
    th[A1.ws->wbase + IMP_W_UNS] = (cov_real)-1.0;
    for (cov_joint A = 0; A < A1.nj; A++) {
        uint8_t act[2];
        cov_joint_decode(2, A, act);
        int unm = 0;
        for (int d = 0; d < 2; d++) {
            const cov_pos q = cov_move1(s.p[d], act[d], 7, 7, 4);
            const int h = half[q.z];
            for (int x = q.x - h; x <= q.x + h; x++)
                for (int y = q.y - h; y <= q.y + h; y++)
                    unm += x >= 0 && x < 7 && y >= 0 && y < 7 &&
                           !(A1.ws->map_seen[0] >> (x * 7 + y) & 1u);
        }
        const double want = -(double)(39 - unm) / 49.0;
        assert_float_equal((double)cov_agent_q(&A1, 0, &s, A), want, 1e-6);
    }
    /* a TD step moves Q by alpha delta */
    const double q0 = (double)cov_agent_q(&A1, 0, &s, 3);
    const double dl[2] = {0.3, 0.3};
    cov_agent_learn_td(&A1, &s, 3, dl);
    assert_float_equal((double)cov_agent_q(&A1, 0, &s, 3), q0 + 0.5 * 0.3, 1e-6);
    /* unseen needs view */
    p.view = 0;
    p.relative = 0;
    assert_int_equal(test_agent_init(&A0, &p), COV_AGENT_E_PARAM);
}

/* Random fields: the map is forgotten at every episode's end (so every
 * episode starts with an empty map, and so does the checkpoint at the
 * boundary), in every copy; with one field it is kept. map_get/put carry
 * a map out and back (a greedy evaluation's). */
static void test_improved_forget(void **state)
{
    (void)state;
    NEED_IMPROVED();
    for (int fr = 0; fr < 2; fr++) {
        cov_agent_params p = improved_params(0, 2);
        p.view = 1;
        p.identical = 0; /* two copies of theta: both forget */
        p.field_random = fr;
        assert_int_equal(test_agent_init(&A0, &p), COV_AGENT_OK);
        int half[COV_MAX_Z] = {0, 0, 1, 1};
        cov_agent_set_camera(&A0, half);
        cov_state s = st(1, 1, 2, 5, 5, 2);
        uint64_t seen[COV_MAP_WORDS] = {0};
        seen[0] = (uint64_t)1 << (1 * 7 + 1) | (uint64_t)1 << (5 * 7 + 5);
        assert_int_equal(cov_agent_observe(&A0, &s, seen), 1);
        assert_int_equal(A0.ws->map_cells, 2);
        assert_int_equal(A0.ws->unmapped, 49 - 18);
        cov_real m[COV_MAX_X * COV_MAX_Y];
        assert_int_equal(cov_agent_map_get(&A0, m), 49);
        assert_true(m[1 * 7 + 1] == (cov_real)2 && m[0] == (cov_real)1 && m[3 * 7 + 3] == 0);
        const uint64_t d0 = cov_agent_digest(&A0, 0), d1 = cov_agent_digest(&A0, 1);
        cov_agent_end_episode(&A0);
        assert_int_equal(A0.episodes, 1);
        for (int j = 0; j < 2; j++) {
            const cov_real *t = cov_agent_theta(&A0, j) + A0.ws->mbase;
            int nz = 0;
            for (int b = 0; b < 49; b++)
                nz += t[b] != (cov_real)0;
            assert_int_equal(nz, fr ? 0 : 18);
        }
        assert_int_equal(A0.ws->map_cells, fr ? 0 : 2);
        assert_int_equal(A0.ws->unmapped, fr ? 49 : 49 - 18);
        assert_int_equal(cov_agent_digest(&A0, 0) == d0, !fr);
        /* the map put back: the agent as before the end of the episode */
        cov_agent_map_put(&A0, m);
        assert_true(cov_agent_digest(&A0, 0) == d0 && cov_agent_digest(&A0, 1) == d1);
        assert_int_equal(A0.ws->map_cells, 2);
        cov_agent_forget(&A0);
        assert_int_equal(A0.ws->map_cells, 0);
        assert_int_equal(A0.ws->unmapped, 49);
    }
    /* field_random is 0 or 1 */
    cov_agent_params p = improved_params(0, 2);
    p.field_random = 2;
    assert_int_equal(test_agent_init(&A0, &p), COV_AGENT_E_PARAM);
}

/* Random fields: the step (s, A) is learned with the map of its decision.
 * cov_team_on_state holds it before s2's images: the TD error's Q(s, A) is
 * the one the decision saw (not Q under the map that s2's images changed),
 * the target's max at s2 is under the new map, and the update moves the
 * decision's own entries, so Q(s, A) under the old map moves by alpha delta.
 * Without hold (field_random = 0, unseen = 0) the order of before. */
static void test_improved_hold(void **state)
{
    (void)state;
    NEED_IMPROVED();
    cov_agent_params p = improved_params(0, 2);
    p.view = 1;
    p.cells = 0;
    p.relative = 1;
    p.unseen = 1;
    p.identical = 1;
    p.share = 1;
    p.alpha = 0.5;
    p.field_random = 1;
    assert_int_equal(test_agent_init(&A0, &p), COV_AGENT_OK);
    fill_theta(&A0, 1, 7u);
    for (int k = A0.ws->mbase; k < cov_agent_theta_len(&A0); k++)
        A0.theta[0][k] = (cov_real)0; /* an empty map */
    int half[COV_MAX_Z] = {0, 0, 1, 1};
    cov_agent_set_camera(&A0, half);
    cov_state s = st(1, 1, 2, 5, 5, 2);
    uint64_t seen0[COV_MAP_WORDS] = {0}, seen1[COV_MAP_WORDS] = {0};
    seen1[0] = (uint64_t)1 << (3 * 7 + 1); /* a field cell s2's footprint shows */
    cov_team_see(&A0, half, &s, seen0, NULL);
    const cov_joint A = 0; /* both +x */
    const double q_dec = (double)cov_agent_q(&A0, 0, &s, A);
    cov_state s2 = st(2, 1, 2, 6, 5, 2);
    static cov_agent_static B;
    assert_int_equal(cov_agent_init_static(&B, &p), COV_AGENT_OK);
    assert_int_equal(cov_agent_copy(&B.a, &A0), COV_AGENT_OK);
    /* the team step: hold, images of s2, learn */
    cov_team_in in;
    cov_team_out out;
    memset(&in, 0, sizeof in);
    const double r[2] = {0.0, 0.0};
    in.s = &s2;
    in.half = half;
    in.seen = seen1;
    in.s_prev = &s;
    in.joint_prev = A;
    in.r = r;
    cov_team_on_state(&A0, &in, &out);
    assert_int_equal(out.status, COV_TEAM_DECIDED);
    /* the error by hand: the target under the new map, Q(s, A) the decision's */
    cov_team_see(&B.a, half, &s2, seen1, NULL);
    const double q_new = (double)cov_agent_q(&B.a, 0, &s, A);
    assert_true(q_new != q_dec); /* the images changed Q(s, A): a real test */
    const double target = -p.step_cost + p.gamma * (double)cov_agent_qmax(&B.a, 0, &s2);
    assert_float_equal(out.delta[0], target - q_dec, 1e-12);
    /* the decision's entries moved: Q(s, A) under the old map by alpha delta */
    static cov_agent_static C;
    assert_int_equal(cov_agent_init_static(&C, &p), COV_AGENT_OK);
    assert_int_equal(cov_agent_copy(&C.a, &A0), COV_AGENT_OK);
    cov_agent_forget(&C.a);
    cov_team_see(&C.a, half, &s, seen0, NULL);
    assert_float_equal((double)cov_agent_q(&C.a, 0, &s, A), q_dec + 0.5 * out.delta[0], 1e-6);
    /* without field_random and unseen: no hold, the error under the new map */
    p.field_random = 0;
    p.unseen = 0;
    assert_int_equal(test_agent_init(&A1, &p), COV_AGENT_OK);
    assert_true(A1.ws->held == NULL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_init_and_sizes),
        cmocka_unit_test(test_sparse_td_update),
        cmocka_unit_test(test_td_error),
        cmocka_unit_test(test_epsilon_schedule),
        cmocka_unit_test(test_explore_is_shared),
        cmocka_unit_test(test_greedy_ties_and_dominant),
        cmocka_unit_test(test_general_sum_uses_lp),
        cmocka_unit_test(test_replicas_and_digest),
        cmocka_unit_test(test_team_learn_checks_first),
        cmocka_unit_test(test_memory),
        cmocka_unit_test(test_improved_sizes_and_params),
        cmocka_unit_test(test_improved_q_and_max),
        cmocka_unit_test(test_improved_enumeration_exact),
        cmocka_unit_test(test_improved_ties_spread),
        cmocka_unit_test(test_improved_graph_overflow_local),
        cmocka_unit_test(test_improved_td_update),
        cmocka_unit_test(test_improved_decide),
        cmocka_unit_test(test_improved_afterstate),
        cmocka_unit_test(test_improved_shared),
        cmocka_unit_test(test_improved_avoid_stay),
        cmocka_unit_test(test_improved_epsilon),
        cmocka_unit_test(test_improved_trace),
        cmocka_unit_test(test_improved_replicas),
        cmocka_unit_test(test_improved_unseen),
        cmocka_unit_test(test_improved_forget),
        cmocka_unit_test(test_improved_hold),
    };
    return cmocka_run_group_tests_name("agent", tests, NULL, NULL);
}

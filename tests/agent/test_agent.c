/* Agent core: features, Q, TD updates, epsilon, the policy, replicas. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <math.h>
#include <string.h>
#include <cmocka.h>

#include "cov/agent.h"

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
    assert_int_equal(cov_agent_init(&A0, &p), COV_AGENT_OK);
    assert_int_equal(cov_agent_theta_len(&A0), 1296); /* (7+7+4) * 2 * 36 */
    assert_int_equal(A0.nj, 36);
    cov_agent_params bad = p;
    bad.id = 2;
    assert_int_equal(cov_agent_init(&A1, &bad), COV_AGENT_E_PARAM);
    bad = p;
    bad.n = COV_MAX_DRONES + 1;
    assert_int_equal(cov_agent_init(&A1, &bad), COV_AGENT_E_PARAM);
    bad = p;
    bad.alpha = 0.0;
    assert_int_equal(cov_agent_init(&A1, &bad), COV_AGENT_E_PARAM);
    bad = p;
    bad.eps_min = 0.99;
    assert_int_equal(cov_agent_init(&A1, &bad), COV_AGENT_E_PARAM);
    bad = p;
    bad.nz = COV_MAX_Z + 1;
    assert_int_equal(cov_agent_init(&A1, &bad), COV_AGENT_E_PARAM);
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
    cov_agent_init(&A0, &p);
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
    cov_agent_init(&A0, &p);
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
    cov_agent_init(&A0, &p);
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
    cov_agent_init(&A0, &p0);
    cov_agent_init(&A1, &p1);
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
    cov_agent_init(&A0, &p0);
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
    cov_agent_init(&A0, &p0);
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
    cov_agent_init(&A0, &p0);
    cov_agent_init(&A1, &p1);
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
    };
    return cmocka_run_group_tests_name("agent", tests, NULL, NULL);
}

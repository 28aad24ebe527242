/* Agent core, method = improved: a team that changes (cov_agent_resize).
 * The estimates go into the other team's layout: shared tables as they
 * are, per-drone and per-pair tables from the drones and pairs the new
 * team's take (agent/include/cov/agent.h), the learning state, camera and
 * map with them. White-box: the tables' places (agent_impl.h). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <math.h>
#include <string.h>
#include <cmocka.h>

#include "cov/agent.h"
#include "../agent_mem.h"
#include "cov/sim.h"
#include "../../agent/core/agent_impl.h" /* white-box: the tables' places */

static cov_agent A, B, C; /* large: keep off the stack */

#if COV_IMPROVED_MAX
#define NEED_IMPROVED() ((void)0)
#else
#define NEED_IMPROVED() skip()
#endif

static cov_agent_params imp_params(int n, int share, int identical)
{
    cov_agent_params p;
    memset(&p, 0, sizeof p);
    cov_agent_params_paper(&p, 0, n, 6, 6, 3, 9);
    p.method = COV_METHOD_IMPROVED;
    p.alpha = 0.5;
    p.eps_min = 0.05;
    p.eps_decay_episodes = 100.0;
    p.step_cost = 0.01;
    p.share = share;
    p.identical = identical;
    p.avoid_stay = 1;
    p.view = 1;
    p.relative = 1;
    p.unseen = 1; /* the footprints' table too (fields never seen) */
    return p;
}

/* Random estimates in every copy (the same in each with identical
 * rewards), a map of 0/1/2, a learning state away from the start. */
static void fill(cov_agent *a, uint64_t seed)
{
    static cov_real th[4][COV_THETA_MAX_IMPROVED];
    cov_rng r;
    cov_rng_seed(&r, seed, 3);
    const int len = cov_agent_theta_len(a), mb = a->ws->mbase;
    const cov_real *ptr[COV_MAX_DRONES] = {0};
    for (int j = 0; j < a->p.n; j++) {
        for (int k = 0; k < len; k++)
            th[j][k] = k < mb ? (cov_real)(cov_rng_uniform(&r) - 0.5)
                              : (cov_real)((k * 7 + 3) % 3); /* the map alike in each */
        ptr[j] = th[j];
    }
    for (int j = 1; a->ws->alias && j < a->p.n; j++)
        memcpy(th[j], th[0], (size_t)len * sizeof(cov_real));
    cov_agent_learning l;
    cov_agent_get_learning(a, &l);
    l.steps = 12345;
    l.episodes = 321;
    l.lp_solves = 7;
    (void)cov_rng_next(&l.shared);
    assert_int_equal(cov_agent_restore(a, &l, ptr), COV_AGENT_OK);
}

static void same_learning(const cov_agent *a, const cov_agent *b)
{
    assert_true(a->steps == b->steps);
    assert_true(a->episodes == b->episodes);
    assert_true(a->shared.state == b->shared.state && a->shared.inc == b->shared.inc);
    assert_int_equal(a->lp_solves, b->lp_solves);
    assert_memory_equal(a->ws->map_seen, b->ws->map_seen, sizeof a->ws->map_seen);
    assert_memory_equal(a->ws->map_foi, b->ws->map_foi, sizeof a->ws->map_foi);
}

/* share = 1: the tables are the drones' and the pairs' alike; a team of 2,
 * 3 or 4 has the same layout, and its theta is the same numbers */
static void test_resize_shared(void **state)
{
    (void)state;
    NEED_IMPROVED();
    cov_agent_params p2 = imp_params(2, 1, 1), p3 = imp_params(3, 1, 1);
    assert_int_equal(test_agent_init(&A, &p2), COV_AGENT_OK);
    assert_int_equal(test_agent_init(&B, &p3), COV_AGENT_OK);
    fill(&A, 1);
    assert_int_equal(cov_agent_theta_len(&A), cov_agent_theta_len(&B));
    assert_int_equal(cov_agent_resize(&B, &A), COV_AGENT_OK);
    same_learning(&A, &B);
    for (int j = 0; j < 3; j++)
        assert_memory_equal(cov_agent_theta(&B, j), cov_agent_theta(&A, 0),
                            (size_t)cov_agent_theta_len(&A) * sizeof(cov_real));
    assert_true(cov_agent_digest(&B, 2) == cov_agent_digest(&A, 1));
    /* and back: the same agent */
    assert_int_equal(test_agent_init(&C, &p2), COV_AGENT_OK);
    assert_int_equal(cov_agent_resize(&C, &B), COV_AGENT_OK);
    assert_true(cov_agent_digest(&C, 0) == cov_agent_digest(&A, 0));
    /* Q of the new team: a state whose third drone is far from the others
     * (no pair term, no shared footprint) adds that drone's own terms only */
    cov_state s2, s3;
    memset(&s2, 0, sizeof s2);
    s2.p[0] = (cov_pos){0, 0, 1};
    s2.p[1] = (cov_pos){1, 1, 1};
    s3 = s2;
    s3.p[2] = (cov_pos){5, 5, 1};
    cov_agent_set_camera(&A, (int[]){0, 0, 1});
    cov_agent_set_camera(&B, (int[]){0, 0, 1});
    const cov_real q2 = cov_agent_q(&A, 0, &s2, 0), q3 = cov_agent_q(&B, 0, &s3, 0);
    assert_true(isfinite((double)q2) && isfinite((double)q3));
}

/* share = 0, a copy of theta per drone (the shaped reward's): a new drone
 * takes the old team's last drone's tables, its pairs that drone's pairs */
static void test_resize_per_drone(void **state)
{
    (void)state;
    NEED_IMPROVED();
    cov_agent_params p2 = imp_params(2, 0, 0), p3 = imp_params(3, 0, 0);
    assert_int_equal(test_agent_init(&A, &p2), COV_AGENT_OK);
    assert_int_equal(test_agent_init(&B, &p3), COV_AGENT_OK);
    fill(&A, 2);
    assert_int_equal(cov_agent_resize(&B, &A), COV_AGENT_OK);
    same_learning(&A, &B);
    const struct cov_agent_ws *aw = A.ws, *bw = B.ws;
    assert_int_equal(bw->npt, 3);
    assert_int_equal(aw->npt, 1);
    for (int j = 0; j < 3; j++) {
        const cov_real *T = cov_agent_theta(&B, j), *S = cov_agent_theta(&A, j < 2 ? j : 1);
        for (int l = 0; l < bw->nlev; l++) {
            const int nc = bw->lev_n[l];
            for (int d = 0; d < 3; d++)
                assert_memory_equal(T + bw->ubase[l] + d * nc,
                                    S + aw->ubase[l] + (d < 2 ? d : 1) * nc,
                                    (size_t)nc * sizeof(cov_real));
        }
        for (int d = 0; d < 3; d++)
            assert_memory_equal(T + bw->rbase + d * 2 * bw->rlen,
                                S + aw->rbase + (d < 2 ? d : 1) * 2 * aw->rlen,
                                (size_t)(2 * bw->rlen) * sizeof(cov_real));
        /* pairs (0,1), (0,2), (1,2): each the old pair (0,1) */
        for (int q = 0; q < 3; q++) {
            assert_memory_equal(T + bw->pbase + q * bw->noff, S + aw->pbase,
                                (size_t)bw->noff * sizeof(cov_real));
            for (int l = 0; l < bw->nlev; l++) {
                if (bw->cbase[l] < 0)
                    continue;
                assert_true(aw->cbase[l] >= 0);
                const size_t nn = (size_t)bw->lev_n[l] * (size_t)bw->lev_n[l];
                assert_memory_equal(T + bw->cbase[l] + q * nn, S + aw->cbase[l],
                                    nn * sizeof(cov_real));
            }
        }
        assert_memory_equal(T + bw->wbase, S + aw->wbase, IMP_W_COUNT * sizeof(cov_real));
        assert_memory_equal(T + bw->mbase, S + aw->mbase, 36 * sizeof(cov_real));
    }
    /* a drone lost: the others keep their own tables and pair, exactly */
    assert_int_equal(test_agent_init(&C, &p2), COV_AGENT_OK);
    assert_int_equal(cov_agent_resize(&C, &B), COV_AGENT_OK);
    for (int j = 0; j < 2; j++)
        assert_true(cov_agent_digest(&C, j) == cov_agent_digest(&A, j));
    /* from 3 to 2 with a table per drone that differs: drone 1's, pair (0,1) */
    fill(&B, 3);
    assert_int_equal(cov_agent_resize(&C, &B), COV_AGENT_OK);
    for (int j = 0; j < 2; j++) {
        const cov_real *T = cov_agent_theta(&C, j), *S = cov_agent_theta(&B, j);
        assert_memory_equal(T + C.ws->ubase[0], S + bw->ubase[0],
                            2 * (size_t)bw->lev_n[0] * sizeof(cov_real));
        assert_memory_equal(T + C.ws->pbase, S + bw->pbase, (size_t)bw->noff * sizeof(cov_real));
    }
}

/* a team of one has no pair: its new pairs start at zero */
static void test_resize_from_one(void **state)
{
    (void)state;
    NEED_IMPROVED();
    cov_agent_params p1 = imp_params(1, 0, 1), p2 = imp_params(2, 0, 1);
    assert_int_equal(test_agent_init(&A, &p1), COV_AGENT_OK);
    assert_int_equal(test_agent_init(&B, &p2), COV_AGENT_OK);
    fill(&A, 4);
    assert_int_equal(cov_agent_resize(&B, &A), COV_AGENT_OK);
    const cov_real *T = cov_agent_theta(&B, 0);
    for (int k = 0; k < B.ws->noff; k++)
        assert_true(T[B.ws->pbase + k] == (cov_real)0);
    assert_memory_equal(T + B.ws->ubase[0] + B.ws->lev_n[0],
                        cov_agent_theta(&A, 0) + A.ws->ubase[0],
                        (size_t)B.ws->lev_n[0] * sizeof(cov_real));
}

/* what it refuses: the paper's method, another grid, another learner */
static void test_resize_refused(void **state)
{
    (void)state;
    NEED_IMPROVED();
    cov_agent_params p2 = imp_params(2, 1, 1), p3 = imp_params(3, 1, 1);
    assert_int_equal(test_agent_init(&A, &p2), COV_AGENT_OK);
    cov_agent_params q = p3;
    q.nx = 7;
    assert_int_equal(test_agent_init(&B, &q), COV_AGENT_OK);
    assert_int_equal(cov_agent_resize(&B, &A), COV_AGENT_E_PARAM);
    q = p3;
    q.share = 0;
    assert_int_equal(test_agent_init(&B, &q), COV_AGENT_OK);
    assert_int_equal(cov_agent_resize(&B, &A), COV_AGENT_E_PARAM);
    q = p3;
    q.view = 0;
    q.relative = 0;
    q.unseen = 0;
    assert_int_equal(test_agent_init(&B, &q), COV_AGENT_OK);
    assert_int_equal(cov_agent_resize(&B, &A), COV_AGENT_E_PARAM);
    q = p3;
    q.unseen = 0;
    assert_int_equal(test_agent_init(&B, &q), COV_AGENT_OK);
    assert_int_equal(cov_agent_resize(&B, &A), COV_AGENT_E_PARAM);
    cov_agent_params pp = p3;
    pp.method = COV_METHOD_PAPER;
    assert_int_equal(test_agent_init(&B, &pp), COV_AGENT_OK);
    assert_int_equal(cov_agent_resize(&B, &A), COV_AGENT_E_PARAM);
    /* nothing was written */
    assert_true(B.steps == 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_resize_shared),
        cmocka_unit_test(test_resize_per_drone),
        cmocka_unit_test(test_resize_from_one),
        cmocka_unit_test(test_resize_refused),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

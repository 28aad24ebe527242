/* Agent core, method = improved with view = 1: the drones' map of the field
 * (cov_agent_observe), the camera (cov_agent_set_camera), Q's coverage
 * scalars and its exact value of a success, checked against the
 * simulator's own footprints and success test. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>

#include "cov/agent.h"
#include "../agent_mem.h"
#include "cov/team.h"
#include "cov/moves.h"
#include "cov/sim.h"
#include "../../agent/core/agent_impl.h" /* white-box: the scalars' place */

static cov_agent A0, A1; /* large: keep off the stack */
static cov_world W;

/* (a build sized for the paper's method only cannot hold it: skipped) */
#if COV_IMPROVED_MAX
#define NEED_IMPROVED() ((void)0)
#else
#define NEED_IMPROVED() skip()
#endif

static cov_agent_params view_params(int id, int n, int nx, int ny, int nz)
{
    cov_agent_params p;
    memset(&p, 0, sizeof p);
    cov_agent_params_paper(&p, id, n, nx, ny, nz, 5);
    p.method = COV_METHOD_IMPROVED;
    p.alpha = 0.5;
    p.eps_min = 0.05;
    p.eps_decay_episodes = 100.0;
    p.step_cost = 0.01;
    p.share = 1;
    p.avoid_stay = 1;
    p.view = 1;
    return p;
}

/* A world of n drones with a random field (about half the cells). */
static void random_world(int nx, int ny, int nz, int n, double fov, cov_rng *r)
{
    uint8_t foi[COV_MAX_X * COV_MAX_Y];
    int cells = 0;
    for (int c = 0; c < nx * ny; c++)
        cells += foi[c] = (uint8_t)cov_rng_below(r, 2);
    if (cells == 0)
        foi[0] = 1;
    assert_int_equal(cov_world_init(&W, nx, ny, nz, n, fov, foi, 100), COV_OK);
}

static cov_state random_state(int n, cov_rng *r)
{
    cov_state s;
    assert_true(cov_reset(&W, &s, r) >= -1);
    (void)n;
    return s;
}

/* Observes states until every ground cell has been seen. */
static void map_everything(cov_agent *a, cov_rng *r)
{
    for (int x = 0; x < W.nx; x++) {
        for (int y = 0; y < W.ny; y++) {
            cov_state s = random_state(W.n, r);
            /* drone 0 over (x, y) if that cell is free */
            cov_pos q = {(uint8_t)x, (uint8_t)y, 1};
            int taken = 0;
            for (int d = 1; d < W.n; d++)
                taken |= s.p[d].x == q.x && s.p[d].y == q.y && s.p[d].z == q.z;
            if (!taken)
                s.p[0] = q;
            cov_bits seen;
            cov_seen_foi(&W, &s, &seen);
            cov_agent_observe(a, &s, seen.w);
        }
    }
}

/* The map: the cells inside the footprints are seen, of the field as the
 * images say, in every copy of theta alike; bits outside the footprints
 * are ignored; the same view again changes nothing; learning never writes
 * the map. */
static void test_view_map(void **state)
{
    (void)state;
    NEED_IMPROVED();
    cov_rng r;
    cov_rng_seed(&r, 11, 3);
    random_world(7, 7, 4, 2, 30.0, &r);
    cov_agent_params p = view_params(0, 2, 7, 7, 4);
    assert_int_equal(test_agent_init(&A0, &p), COV_AGENT_OK);
    /* theta: U, P, the joint cells, the scalars, then the map M (one per cell) */
    p.view = 0;
    assert_int_equal(test_agent_init(&A1, &p), COV_AGENT_OK);
    const int mb = cov_agent_theta_len(&A1);
    assert_int_equal(cov_agent_theta_len(&A0), mb + 49);
    assert_int_equal(cov_agent_set_camera(&A0, W.half), 1);
    assert_int_equal(cov_agent_set_camera(&A0, W.half), 0);
    cov_state s = random_state(2, &r);
    cov_bits seen, all;
    cov_seen_foi(&W, &s, &seen);
    for (int k = 0; k < COV_GROUND_WORDS; k++)
        all.w[k] = ~(uint64_t)0;
    assert_int_equal(cov_agent_observe(&A0, &s, seen.w), 1);
    assert_int_equal(cov_agent_observe(&A0, &s, seen.w), 0);
    for (int c = 0; c < 49; c++) {
        int in = 0;
        for (int d = 0; d < 2; d++)
            in |= (int)(W.fp[cov_pos_index(&W, s.p[d])].w[c >> 6] >> (c & 63) & 1u);
        const int foi = (int)(W.foi.w[c >> 6] >> (c & 63) & 1u);
        for (int j = 0; j < 2; j++)
            assert_int_equal((int)A0.theta[j][mb + c], in ? 1 + foi : 0);
    }
    /* every bit set: only the cells in the footprints change (to field) */
    assert_int_equal(cov_agent_observe(&A0, &s, all.w), 1);
    for (int c = 0; c < 49; c++) {
        int in = 0;
        for (int d = 0; d < 2; d++)
            in |= (int)(W.fp[cov_pos_index(&W, s.p[d])].w[c >> 6] >> (c & 63) & 1u);
        assert_int_equal((int)A0.theta[0][mb + c], in ? 2 : 0);
    }
    /* view = 0 takes nothing */
    assert_int_equal(cov_agent_set_camera(&A1, W.half), 0);
    assert_int_equal(cov_agent_observe(&A1, &s, seen.w), 0);
    /* learning writes U, P, the joint cells and W, never the map */
    cov_real keep[49];
    for (int c = 0; c < 49; c++)
        keep[c] = A0.theta[1][mb + c];
    for (int k = 0; k < 300; k++) {
        cov_state a = random_state(2, &r), b = random_state(2, &r);
        double rw[2] = {0.1, 0.1};
        cov_team_learn(&A0, &a, (int)cov_rng_below(&r, 36), rw, &b, k % 7 == 0, NULL, NULL);
    }
    for (int c = 0; c < 49; c++)
        assert_true(A0.theta[1][mb + c] == keep[c]);
}

/* Once the whole field is mapped, Q of a joint action whose afterstate (by
 * the simulator's rule) is a success is exactly the success reward less
 * the step cost (identical rewards), and every other Q is F: here its two
 * coverage scalars alone, w_unc (M - sum_d cov_d + sum_{d<e} sf_de) / M +
 * w_ovl sum_{d<e} ov_de / A, as the simulator's footprints give them (M
 * the field's cells, cov_d the field cells drone d sees, sf_de those two
 * drones see, ov_de the cells two drones see, A the top altitude's
 * footprint, clipped to the grid). The maximum over A (the
 * decision's) is the brute-force one, and a greedy decision with a
 * success in reach takes one. Without identical rewards no value is
 * exact: Q is F everywhere. 2 to 4 drones, several cameras, random fields. */
static void test_view_success_exact(void **state)
{
    (void)state;
    NEED_IMPROVED();
    cov_rng r;
    cov_rng_seed(&r, 12, 3);
    static const double fovs[3] = {30.0, 45.0, 60.0};
    int successes = 0, decided = 0;
    for (int n = 2; n <= 4 && n <= COV_MAX_DRONES; n++) {
        for (int f = 0; f < 6; f++) {
            const int nx = n == 2 ? 7 : 6, ny = n == 2 ? 7 : 5, nz = n == 4 ? 3 : 4;
            random_world(nx, ny, nz, n, fovs[f % 3], &r);
            cov_agent_params p = view_params(0, n, nx, ny, nz);
            p.identical = f < 3;
            p.cells = 0;
            p.share = f % 2;
            assert_int_equal(test_agent_init(&A0, &p), COV_AGENT_OK);
            cov_agent_set_camera(&A0, W.half);
            map_everything(&A0, &r);
            /* theta: the scalars w_unc = -1, w_ovl = -2, the rest 0 (the map kept) */
            const int wb = A0.ws->wbase;
            for (int j = 0; j < (p.identical ? 1 : n); j++) {
                for (int k = 0; k < wb + IMP_W_COUNT; k++)
                    A0.theta[j][k] = (cov_real)0;
                A0.theta[j][wb + IMP_W_UNC] = (cov_real)-1;
                A0.theta[j][wb + IMP_W_OVL] = (cov_real)-2;
            }
            /* the success's value as the decision holds it: the graph's
             * fixed point (2^-32), then the real type */
            const double win = (double)(cov_real)(
                nearbyint((p.success_reward - p.step_cost) * 4294967296.0) / 4294967296.0);
            int m = 0;
            for (int c = 0; c < nx * ny; c++)
                m += (int)(W.foi.w[c >> 6] >> (c & 63) & 1u);
            for (int it = 0; it < 150; it++) {
                cov_state s = random_state(n, &r);
                double best = -1e300;
                int reach = 0;
                for (int A = 0; A < A0.nj; A++) {
                    uint8_t act[COV_MAX_DRONES];
                    cov_joint_decode(n, A, act);
                    cov_state t = s;
                    cov_step(&W, &t, act);
                    const double q = (double)cov_agent_q(&A0, 0, &s, A);
                    const int ok = cov_is_success(&W, &t);
                    successes += ok;
                    reach |= ok;
                    if (ok && p.identical) {
                        assert_true(q == win);
                    } else {
                        /* F from the simulator's footprints */
                        int unc = m, ov = 0;
                        for (int d = 0; d < n; d++) {
                            const cov_bits *fd = &W.fp[cov_pos_index(&W, t.p[d])];
                            for (int c = 0; c < nx * ny; c++)
                                unc -= (int)((fd->w[c >> 6] & W.foi.w[c >> 6]) >> (c & 63) & 1u);
                            for (int e = d + 1; e < n; e++) {
                                const cov_bits *fe = &W.fp[cov_pos_index(&W, t.p[e])];
                                for (int c = 0; c < nx * ny; c++) {
                                    const uint64_t both = fd->w[c >> 6] & fe->w[c >> 6];
                                    ov += (int)(both >> (c & 63) & 1u);
                                    unc += (int)((both & W.foi.w[c >> 6]) >> (c & 63) & 1u);
                                }
                            }
                        }
                        /* (x_ovl's scale: the top altitude's footprint) */
                        const int h = W.half[nz - 1], fx = 2 * h + 1 < nx ? 2 * h + 1 : nx,
                                  fy = 2 * h + 1 < ny ? 2 * h + 1 : ny;
                        const double f_sim = -(double)unc / m - 2.0 * ov / (fx * fy);
                        assert_float_equal(q, f_sim, 1e-6);
                        if (ok) /* no exact value: F's, which is 0 at a success */
                            assert_float_equal(q, 0.0, 1e-6);
                    }
                    best = q > best ? q : best;
                }
                assert_true((double)cov_agent_qmax(&A0, 0, &s) == best);
                if (reach && p.identical) {
                    cov_decision d;
                    cov_agent_decide(&A0, &s, 0.0, &A0.shared, &d);
                    uint8_t act[COV_MAX_DRONES];
                    cov_joint_decode(n, d.joint, act);
                    cov_state t = s;
                    cov_step(&W, &t, act);
                    assert_true(cov_is_success(&W, &t));
                    decided++;
                }
            }
        }
    }
    assert_true(successes > 0 && decided > 0); /* the test saw success states */
}

/* A camera that changes (the field of view of experiments 3-5) changes the
 * coverage scalars; restoring a learning state rebuilds the map from theta, and a map
 * cell other than 0, 1 or 2 is refused (nothing changed). */
static void test_view_camera_and_restore(void **state)
{
    (void)state;
    NEED_IMPROVED();
    cov_rng r;
    cov_rng_seed(&r, 13, 3);
    /* a 3 x 3 field: one drone at altitude 2 or 3 covers it at 30 degrees */
    uint8_t foi[49] = {0};
    for (int x = 2; x <= 4; x++)
        for (int y = 2; y <= 4; y++)
            foi[x * 7 + y] = 1;
    assert_int_equal(cov_world_init(&W, 7, 7, 4, 2, 30.0, foi, 100), COV_OK);
    cov_agent_params p = view_params(0, 2, 7, 7, 4);
    assert_int_equal(test_agent_init(&A0, &p), COV_AGENT_OK);
    cov_agent_set_camera(&A0, W.half);
    map_everything(&A0, &r);
    const int len = cov_agent_theta_len(&A0), wb = A0.ws->wbase;
    for (int j = 0; j < 2; j++)
        for (int k = 0; k < IMP_W_COUNT; k++)
            A0.theta[j][wb + k] = (cov_real)(1000 * (k + 1));
    /* a wider camera: the values change for some state */
    int wide[COV_MAX_Z] = {0};
    for (int z = 1; z < 4; z++)
        wide[z] = W.half[z] + 1;
    cov_state s0[40];
    static double q30[40][36];
    for (int k = 0; k < 40; k++) {
        s0[k] = random_state(2, &r);
        for (int A = 0; A < 36; A++)
            q30[k][A] = (double)cov_agent_q(&A0, 0, &s0[k], A);
    }
    assert_int_equal(cov_agent_set_camera(&A0, wide), 1);
    int differ = 0;
    for (int k = 0; k < 40; k++)
        for (int A = 0; A < 36; A++)
            differ += (double)cov_agent_q(&A0, 0, &s0[k], A) != q30[k][A];
    assert_true(differ > 0);
    cov_agent_set_camera(&A0, W.half);
    /* restore into a fresh agent: the same Q */
    cov_agent_learning l;
    cov_agent_get_learning(&A0, &l);
    const cov_real *th[COV_MAX_DRONES] = {A0.theta[0], A0.theta[1]};
    assert_int_equal(test_agent_init(&A1, &p), COV_AGENT_OK);
    cov_agent_set_camera(&A1, W.half);
    assert_int_equal(cov_agent_restore(&A1, &l, th), COV_AGENT_OK);
    for (int k = 0; k < 40; k++)
        for (int A = 0; A < 36; A += 5)
            assert_true(cov_agent_q(&A1, 0, &s0[k], A) == cov_agent_q(&A0, 0, &s0[k], A));
    /* a map cell of 3 or 0.5: refused, the agent unchanged */
    static cov_real bad[COV_THETA_MAX];
    for (int v = 0; v < 2; v++) {
        memcpy(bad, A0.theta[1], sizeof(cov_real) * (size_t)len);
        bad[len - 1 - v] = v ? (cov_real)0.5 : (cov_real)3;
        const cov_real *tb[COV_MAX_DRONES] = {A0.theta[0], bad};
        assert_int_equal(test_agent_init(&A1, &p), COV_AGENT_OK);
        assert_int_equal(cov_agent_restore(&A1, &l, tb), COV_AGENT_E_PARAM);
        assert_true(A1.theta[1][len - 1 - v] == (cov_real)0);
    }
    /* copies whose maps disagree (each cell valid): refused */
    memcpy(bad, A0.theta[1], sizeof(cov_real) * (size_t)len);
    bad[len - 1] = bad[len - 1] == (cov_real)2 ? (cov_real)1 : (cov_real)2;
    const cov_real *tm[COV_MAX_DRONES] = {A0.theta[0], bad};
    assert_int_equal(test_agent_init(&A1, &p), COV_AGENT_OK);
    assert_int_equal(cov_agent_restore(&A1, &l, tm), COV_AGENT_E_PARAM);
    /* view must be 0 or 1 */
    p.view = 2;
    assert_int_equal(test_agent_init(&A1, &p), COV_AGENT_E_PARAM);
}

/* The union of the squares of the camera in force around the drones of s,
 * clipped to the grid, is exactly `all`. */
static int squares_are(const cov_agent *a, const cov_state *s, const cov_bits *all)
{
    const int nx = a->p.nx, ny = a->p.ny;
    for (int cx = 0; cx < nx; cx++) {
        for (int cy = 0; cy < ny; cy++) {
            int in = 0;
            for (int d = 0; d < a->p.n; d++) {
                const int h = a->ws->vhalf[s->p[d].z];
                in |= abs(cx - s->p[d].x) <= h && abs(cy - s->p[d].y) <= h;
            }
            const int b = cx * ny + cy;
            if (in != (int)(all->w[b >> 6] >> (b & 63) & 1u))
                return 0;
        }
    }
    return 1;
}

/* [improved] camera = inferred: the drones told a wrong camera (another
 * field of view, or none) measure the true one from the images: after
 * every state the estimated squares are the images exactly, the map holds
 * a cell as seen exactly when some image held it (of the field as the
 * field), and after a few hundred states every altitude's footprint is the
 * world's (as far as the grid tells footprints apart); a camera that
 * changes (narrower or wider) is measured again; the estimates live in
 * theta (a copy has them; the announced camera no longer moves them); a
 * bad estimate in a restored theta is refused. Grids square or not, 1-6
 * drones. */
/* [improved] recent = W: the team's path (theta's last (W + 2) n entries,
 * newest first, every copy alike) and its term: Q of an afterstate counts,
 * per drone, the times the drone was at its cell after the move in its W
 * states before the current one (not the current one, not another drone's,
 * not older ones); the same when the state is the one before the newest
 * (a step learned after the next state was seen); the term's weight learns
 * only from steps that revisit; the end of an episode empties the path;
 * restore refuses a path that is not cells of the grid, or not the same in
 * every copy. With or without view, per-drone copies or one. */
static void test_recent_path(void **state)
{
    (void)state;
    NEED_IMPROVED();
    for (int c = 0; c < 4; c++) {
        const int n = 2, WR = 2, nx = 5, ny = 5, nz = 3;
        cov_agent_params p = view_params(0, n, nx, ny, nz);
        p.identical = c % 2;
        p.view = c / 2;
        p.cells = 0;
        p.recent = WR;
        p.avoid_stay = 0;
        p.step_cost = 0.0;
        assert_int_equal(test_agent_init(&A0, &p), COV_AGENT_OK);
        p.recent = 0;
        assert_int_equal(test_agent_init(&A1, &p), COV_AGENT_OK);
        const int len = cov_agent_theta_len(&A0);
        assert_int_equal(len, cov_agent_theta_len(&A1) + 1 + (WR + 2) * n);
        for (int j = 0; j < n; j++)
            A0.theta[j][A0.ws->wbase + A0.ws->wrec] = (cov_real)1; /* F = x_rec */
        /* drone 0: c c b c a (newest last, W + 2 = 4 kept); drone 1 far
         * from it, at f1 f2 f1 f2 f1 */
        const cov_pos a = {1, 1, 1}, b = {2, 1, 1}, c1 = {1, 2, 1}, f1 = {4, 4, 2}, f2 = {4, 3, 2};
        const cov_pos path0[5] = {c1, c1, b, c1, a};
        for (int t = 0; t < 5; t++) {
            cov_state s;
            s.p[0] = path0[t];
            s.p[1] = t % 2 ? f2 : f1;
            assert_int_equal(cov_agent_path_push(&A0, &s), 1);
            assert_int_equal(cov_agent_path_push(&A1, &s), 0);
        }
        for (int j = 0; j < n; j++) {
            assert_true(A0.theta[j][len - (WR + 2) * n] ==
                        (cov_real)(1 + (a.x * ny + a.y) * nz + a.z));
            assert_memory_equal(A0.theta[j] + len - (WR + 2) * n, A0.theta[0] + len - (WR + 2) * n,
                                (size_t)(WR + 2) * n * sizeof(cov_real));
        }
        cov_state s;
        s.p[0] = a;
        s.p[1] = f1;
        for (int round = 0; round < 2; round++) {
            for (cov_joint A = 0; A < A0.nj; A++) {
                uint8_t act[COV_MAX_DRONES];
                cov_joint_decode(n, A, act);
                const cov_pos q0 = cov_move1(s.p[0], act[0], nx, ny, nz);
                const cov_pos q1 = cov_move1(s.p[1], act[1], nx, ny, nz);
                /* the WR = 2 states before s: drone 0 at c, then b; drone 1
                 * at f2, then f1 */
                const int k0 = cov_same_pos(q0, c1) + cov_same_pos(q0, b);
                const int k1 = cov_same_pos(q1, f2) + cov_same_pos(q1, f1);
                const double want = (double)(cov_real)((double)(k0 + k1) / WR);
                if (p.view) /* the map is empty: x_unc 1 (weight 0), none else */
                    assert_true(fabs((double)cov_agent_q(&A0, 0, &s, A) - want) < 1e-6);
                else
                    assert_true((double)cov_agent_q(&A0, 0, &s, A) == want);
            }
            /* the next state seen: s is the one before the newest now */
            cov_state s2 = s;
            s2.p[0].x = 3;
            s2.p[0].y = 3;
            if (round == 0)
                (void)cov_agent_path_push(&A0, &s2);
        }
        /* learning: a step back to b moves the weight, a step to a fresh cell not */
        uint8_t act[COV_MAX_DRONES] = {0, 0};
        cov_joint back = -1, fresh = -1;
        for (cov_joint A = 0; A < A0.nj; A++) {
            cov_joint_decode(n, A, act);
            const cov_pos q0 = cov_move1(s.p[0], act[0], nx, ny, nz);
            const cov_pos q1 = cov_move1(s.p[1], act[1], nx, ny, nz);
            const int far = !cov_same_pos(q1, f1) && !cov_same_pos(q1, f2);
            if (cov_same_pos(q0, b) && far && back < 0)
                back = A;
            if (!cov_same_pos(q0, c1) && !cov_same_pos(q0, b) && far && fresh < 0)
                fresh = A;
        }
        assert_true(back >= 0 && fresh >= 0);
        const cov_real w0 = A0.theta[0][A0.ws->wbase + A0.ws->wrec];
        double q = (double)cov_agent_q(&A0, 0, &s, fresh);
        cov_agent_apply_td(&A0, 0, &s, fresh, 1.0);
        assert_true(A0.theta[0][A0.ws->wbase + A0.ws->wrec] == w0);
        assert_true(fabs((double)cov_agent_q(&A0, 0, &s, fresh) - q - p.alpha) < 1e-5);
        q = (double)cov_agent_q(&A0, 0, &s, back);
        cov_agent_apply_td(&A0, 0, &s, back, 1.0);
        assert_true(A0.theta[0][A0.ws->wbase + A0.ws->wrec] > w0);
        /* Q moves by alpha delta: the step's features are the term's */
        assert_true(fabs((double)cov_agent_q(&A0, 0, &s, back) - q - p.alpha) < 1e-5);
        /* restore: a path of cells of the grid, the same in every copy */
        cov_agent_learning l;
        cov_agent_get_learning(&A0, &l);
        static cov_real th[COV_MAX_DRONES][COV_THETA_MAX];
        const cov_real *thp[COV_MAX_DRONES] = {0};
        for (int j = 0; j < n; j++) {
            memcpy(th[j], A0.theta[j], (size_t)len * sizeof(cov_real));
            thp[j] = th[j];
        }
        assert_int_equal(cov_agent_restore(&A0, &l, thp), COV_AGENT_OK);
        th[0][len - 1] = (cov_real)(nx * ny * nz + 1);
        assert_int_equal(cov_agent_restore(&A0, &l, thp), COV_AGENT_E_PARAM);
        th[0][len - 1] = (cov_real)0.5;
        assert_int_equal(cov_agent_restore(&A0, &l, thp), COV_AGENT_E_PARAM);
        th[0][len - 1] = (cov_real)3;
        for (int j = 1; j < n; j++)
            th[j][len - 1] = (cov_real)4;
        assert_int_equal(cov_agent_restore(&A0, &l, thp), COV_AGENT_E_PARAM);
        /* the end of an episode: no path */
        cov_agent_end_episode(&A0);
        for (int j = 0; j < n; j++)
            for (int k = len - (WR + 2) * n; k < len; k++)
                assert_true(A0.theta[j][k] == (cov_real)0);
        imp_local_keep(&A0, &s);
        const imp_local *L = A0.ws->lg[A0.ws->lg_mru];
        for (int d = 0; d < n; d++)
            for (int k = 0; k < IMP_S; k++)
                assert_int_equal(L->rc[d][k], 0);
    }
}

static void test_camera_inferred(void **state)
{
    (void)state;
    NEED_IMPROVED();
    static const struct {
        int nx, ny, nz, n;
        double fov, told, later;
    } cases[] = {
        {7, 7, 4, 2, 30.0, 45.0, 45.0},  {7, 7, 4, 3, 45.0, 30.0, 20.0},
        {12, 9, 5, 4, 35.0, 10.0, 50.0}, {16, 16, 4, 6, 45.0, 30.0, 30.0},
        {5, 11, 3, 1, 60.0, 20.0, 30.0}, {20, 6, 6, 5, 25.0, 40.0, 60.0},
    };
    cov_rng r;
    cov_rng_seed(&r, 21, 3);
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        const int nx = cases[c].nx, ny = cases[c].ny, nz = cases[c].nz, n = cases[c].n;
        const int S = (nx > ny ? nx : ny) - 1; /* a wider half-width sees no more */
        random_world(nx, ny, nz, n, cases[c].fov, &r);
        cov_agent_params p = view_params(0, n, nx, ny, nz);
        p.identical = 1; /* the global reward: the graph decides, any team */
        p.camera_inferred = 1;
        assert_int_equal(test_agent_init(&A0, &p), COV_AGENT_OK);
        p.camera_inferred = 0;
        assert_int_equal(test_agent_init(&A1, &p), COV_AGENT_OK);
        assert_int_equal(cov_agent_theta_len(&A0), cov_agent_theta_len(&A1) + nz);
        int told[COV_MAX_Z], est[COV_MAX_Z];
        for (int z = 0; z < nz; z++)
            told[z] = cov_half_width(cases[c].told, z);
        assert_int_equal(cov_agent_camera_estimates(&A0, est), nz);
        for (int z = 0; z < nz; z++)
            assert_int_equal(est[z], -1); /* none yet */
        const int mb = cov_agent_theta_len(&A1) - nx * ny;
        for (int phase = 0; phase < 2; phase++) {
            if (phase == 1) {
                /* another camera over the same field */
                uint8_t foi[COV_MAX_X * COV_MAX_Y];
                for (int b = 0; b < nx * ny; b++)
                    foi[b] = (uint8_t)(W.foi.w[b >> 6] >> (b & 63) & 1u);
                assert_int_equal(cov_world_init(&W, nx, ny, nz, n, cases[c].later, foi, 100),
                                 COV_OK);
            }
            cov_bits ever;
            memset(&ever, 0, sizeof ever);
            for (int k = 0; k < 400; k++) {
                cov_state s = random_state(n, &r);
                cov_bits seen, all;
                cov_seen_foi(&W, &s, &seen);
                cov_seen(&W, &s, &all);
                for (int w = 0; w < COV_GROUND_WORDS; w++)
                    ever.w[w] |= phase ? 0 : all.w[w];
                cov_team_see(&A0, told, &s, seen.w, all.w);
                assert_true(squares_are(&A0, &s, &all));
                for (int j = 0; j < n && phase == 0; j++) {
                    for (int b = 0; b < nx * ny; b++) {
                        const int e = (int)(ever.w[b >> 6] >> (b & 63) & 1u);
                        const int f = (int)(W.foi.w[b >> 6] >> (b & 63) & 1u);
                        assert_int_equal((int)A0.theta[j][mb + b], e ? 1 + f : 0);
                    }
                }
            }
            assert_int_equal(cov_agent_camera_estimates(&A0, est), nz);
            for (int z = 1; z < nz; z++) {
                const int h = A0.ws->vhalf[z], t = W.half[z];
                assert_int_equal(est[z], h);
                assert_int_equal(h < S ? h : S, t < S ? t : S);
            }
        }
        /* the announced camera no longer moves an estimate */
        cov_state s = random_state(n, &r);
        cov_bits seen, all;
        cov_seen_foi(&W, &s, &seen);
        cov_seen(&W, &s, &all);
        int before[COV_MAX_Z];
        memcpy(before, A0.ws->vhalf, sizeof before);
        cov_team_see(&A0, told, &s, seen.w, all.w);
        assert_memory_equal(before, A0.ws->vhalf, sizeof before);
        /* a copy carries them: the same camera, the same Q */
        p.camera_inferred = 1;
        assert_int_equal(test_agent_init(&A1, &p), COV_AGENT_OK);
        assert_int_equal(cov_agent_copy(&A1, &A0), COV_AGENT_OK);
        for (int z = 1; z < nz; z++)
            assert_int_equal(A1.ws->vhalf[z], A0.ws->vhalf[z]);
        for (cov_joint A = 0; A < cov_joint_count(n) && A < 50; A++)
            assert_true(cov_agent_q(&A1, 0, &s, A) == cov_agent_q(&A0, 0, &s, A));
        /* a restored estimate that is not 0 or 1 + a half-width: refused */
        cov_agent_learning l;
        cov_agent_get_learning(&A0, &l);
        static cov_real bad[COV_THETA_MAX];
        const int len = cov_agent_theta_len(&A0);
        for (int v = 0; v < 3; v++) {
            memcpy(bad, A0.theta[0], sizeof(cov_real) * (size_t)len);
            bad[len - 1] = v == 0 ? (cov_real)1.5 : v == 1 ? (cov_real)-1 : (cov_real)(S + 3);
            const cov_real *tb[COV_MAX_DRONES] = {bad};
            assert_int_equal(test_agent_init(&A1, &p), COV_AGENT_OK);
            assert_int_equal(cov_agent_restore(&A1, &l, tb), COV_AGENT_E_PARAM);
        }
    }
    /* it needs view */
    cov_agent_params p = view_params(0, 2, 7, 7, 4);
    p.camera_inferred = 1;
    p.view = 0;
    assert_int_equal(test_agent_init(&A1, &p), COV_AGENT_E_PARAM);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_view_map),
        cmocka_unit_test(test_view_success_exact),
        cmocka_unit_test(test_view_camera_and_restore),
        cmocka_unit_test(test_camera_inferred),
        cmocka_unit_test(test_recent_path),
    };
    return cmocka_run_group_tests_name("view", tests, NULL, NULL);
}

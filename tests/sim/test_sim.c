/* Simulator core: footprints, coverage and overlap, reward, moves, the
 * priority rule, starts and the oracle. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include <cmocka.h>

#include "cov/sim.h"

static cov_world W; /* large: keep off the stack */

static void make_world(int nx, int ny, int nz, int n, double fov, const char *const *rows)
{
    uint8_t foi[COV_MAX_X * COV_MAX_Y] = {0};
    for (int x = 0; x < nx; x++)
        for (int y = 0; y < ny; y++)
            foi[x * ny + y] = rows ? (uint8_t)(rows[x][y] == '1') : 1;
    assert_int_equal(cov_world_init(&W, nx, ny, nz, n, fov, foi, 2000), COV_OK);
}

static const char *const FOI0[7] = {"0000000", "0010000", "0011110", "0011110",
                                    "0000010", "0000000", "0000000"};

static cov_pos P(int x, int y, int z)
{
    cov_pos p = {(uint8_t)x, (uint8_t)y, (uint8_t)z};
    return p;
}

static int fp_count(cov_pos p)
{
    int c = 0;
    const cov_bits *b = &W.fp[cov_pos_index(&W, p)];
    for (int k = 0; k < W.nwords; k++)
        c += __builtin_popcountll(b->w[k]);
    return c;
}

static int fp_has(cov_pos p, int cx, int cy)
{
    int i = cx * W.ny + cy;
    return (int)((W.fp[cov_pos_index(&W, p)].w[i >> 6] >> (i & 63)) & 1);
}

static void test_half_widths(void **st)
{
    (void)st;
    /* the table: 30 deg -> 0, 1, 1; 45 deg -> 1, 2, 3 */
    assert_int_equal(cov_half_width(30.0, 1), 0);
    assert_int_equal(cov_half_width(30.0, 2), 1);
    assert_int_equal(cov_half_width(30.0, 3), 1);
    assert_int_equal(cov_half_width(45.0, 1), 1);
    assert_int_equal(cov_half_width(45.0, 2), 2);
    assert_int_equal(cov_half_width(45.0, 3), 3);
    /* closed square with tolerance: tan(60) * 1 = 1.732 -> 1; tan(63.43) ~ 2 */
    assert_int_equal(cov_half_width(60.0, 1), 1);
    assert_int_equal(cov_half_width(60.0, 3), 5);
}

/* A half-angle a hair below 90 degrees: the width saturates and the
 * footprint is the whole grid, with no overflow and no long loop. */
static void test_wide_camera_is_clipped(void **st)
{
    (void)st;
    assert_int_equal(cov_half_width(89.999999999999, 3), COV_HALF_MAX);
    assert_int_equal(cov_half_width(89.99999999999999, 1), COV_HALF_MAX);
    assert_true(cov_half_width(60.0, 1) == 1);
    make_world(7, 7, 4, 2, 89.99999999999999, FOI0);
    for (int z = 1; z < 4; z++) {
        assert_true(W.half[z] == 7);
        assert_int_equal(fp_count(P(0, 0, z)), 49);
    }
}

static void test_footprints(void **st)
{
    (void)st;
    make_world(7, 7, 4, 2, 30.0, FOI0);
    /* interior: z=1 1x1, z=2 3x3, z=3 3x3 */
    assert_int_equal(fp_count(P(3, 3, 1)), 1);
    assert_int_equal(fp_count(P(3, 3, 2)), 9);
    assert_int_equal(fp_count(P(3, 3, 3)), 9);
    assert_true(fp_has(P(3, 3, 2), 2, 2) && fp_has(P(3, 3, 2), 4, 4));
    assert_false(fp_has(P(3, 3, 2), 1, 3));
    /* clipped at the corner: 2x2 */
    assert_int_equal(fp_count(P(0, 0, 2)), 4);
    assert_int_equal(fp_count(P(6, 0, 3)), 4);
    make_world(7, 7, 4, 2, 45.0, FOI0);
    assert_int_equal(fp_count(P(3, 3, 1)), 9);
    assert_int_equal(fp_count(P(3, 3, 2)), 25);
    assert_int_equal(fp_count(P(3, 3, 3)), 49);
    assert_int_equal(fp_count(P(0, 3, 3)), 4 * 7);
    assert_int_equal(fp_count(P(0, 0, 1)), 4);
}

static void test_coverage_overlap_reward(void **st)
{
    (void)st;
    make_world(7, 7, 4, 2, 30.0, FOI0);
    cov_state s;
    cov_view v;
    /* the solution worked out by hand: (2,3,2) covers x 1..3, y 2..4 and
     * (3,6,2) covers x 2..4, y 5..6: all 10 FOI cells, no shared cell */
    s.p[0] = P(2, 3, 2);
    s.p[1] = P(3, 6, 2);
    cov_look(&W, &s, &v);
    assert_int_equal(v.coverage, 10);
    assert_int_equal(v.overlap, 0);
    assert_true(v.success);
    assert_true(cov_is_success(&W, &s));
    /* one column closer, x 2..4 by y 4..6: shares x 2..3, y 4 (2 cells) */
    s.p[1] = P(3, 5, 2);
    cov_look(&W, &s, &v);
    assert_int_equal(v.overlap, 2);
    assert_int_equal(v.coverage, 10);
    assert_false(v.success);
    assert_false(cov_is_success(&W, &s));
    /* both low: 1 cell each, nothing shared */
    s.p[0] = P(1, 2, 1);
    s.p[1] = P(0, 0, 1);
    cov_look(&W, &s, &v);
    assert_int_equal(v.coverage, 1);
    assert_int_equal(v.overlap, 0);
    assert_false(v.success);
    int f[2], o[2];
    s.p[0] = P(2, 3, 2);
    s.p[1] = P(3, 5, 2);
    cov_drone_terms(&W, &s, f, o);
    assert_int_equal(f[0], 7);
    assert_int_equal(f[1], 5);
    assert_int_equal(o[0], 2);
    assert_int_equal(o[1], 2);
}

static void test_moves_at_boundaries(void **st)
{
    (void)st;
    make_world(3, 4, 3, 1, 30.0, NULL);
    /* every cell, every action: clipped at the bounds, else one cell */
    for (int x = 0; x < 3; x++)
        for (int y = 0; y < 4; y++)
            for (int z = 1; z < 3; z++)
                for (int a = 0; a < 6; a++) {
                    cov_state s;
                    s.p[0] = P(x, y, z);
                    uint8_t act[1] = {(uint8_t)a};
                    cov_step(&W, &s, act);
                    int ex = x, ey = y, ez = z;
                    switch (a) {
                    case COV_XM: ex = x > 0 ? x - 1 : x; break;
                    case COV_XP: ex = x < 2 ? x + 1 : x; break;
                    case COV_YM: ey = y > 0 ? y - 1 : y; break;
                    case COV_YP: ey = y < 3 ? y + 1 : y; break;
                    case COV_ZM: ez = z > 1 ? z - 1 : z; break;
                    case COV_ZP: ez = z < 2 ? z + 1 : z; break;
                    }
                    assert_int_equal(s.p[0].x, ex);
                    assert_int_equal(s.p[0].y, ey);
                    assert_int_equal(s.p[0].z, ez);
                }
}

static void test_priority_rule(void **st)
{
    (void)st;
    make_world(7, 7, 4, 3, 30.0, FOI0);
    cov_state s;
    /* two drones aiming at one cell: drone 0 gets it, drone 1 stays */
    s.p[0] = P(2, 2, 2);
    s.p[1] = P(4, 2, 2);
    s.p[2] = P(6, 6, 3);
    uint8_t act[3] = {COV_XP, COV_XM, COV_ZP};
    cov_step(&W, &s, act);
    assert_true(s.p[0].x == 3 && s.p[0].y == 2 && s.p[0].z == 2);
    assert_true(s.p[1].x == 4 && s.p[1].y == 2 && s.p[1].z == 2);
    assert_true(s.p[2].z == 3); /* clipped at the ceiling */
    /* a drone blocked by one that stays (clipped at the boundary) */
    s.p[0] = P(0, 0, 1);
    s.p[1] = P(0, 1, 1);
    s.p[2] = P(5, 5, 1);
    uint8_t act2[3] = {COV_XM, COV_YM, COV_ZM};
    cov_step(&W, &s, act2);
    assert_true(s.p[0].x == 0 && s.p[0].y == 0);
    assert_true(s.p[1].x == 0 && s.p[1].y == 1);
    /* drone 0 moves out first, so drone 1 may take its old cell */
    s.p[0] = P(3, 3, 2);
    s.p[1] = P(3, 4, 2);
    uint8_t act3[3] = {COV_YM, COV_YM, COV_ZM};
    cov_step(&W, &s, act3);
    assert_true(s.p[0].y == 2 && s.p[1].y == 3);
    /* but a lower-priority drone's vacated cell is still taken when drone 0 moves */
    s.p[0] = P(3, 4, 2);
    s.p[1] = P(3, 3, 2);
    uint8_t act4[3] = {COV_YM, COV_YM, COV_ZM};
    cov_step(&W, &s, act4);
    assert_true(s.p[0].y == 4); /* blocked: drone 1 still there when 0 moves */
    assert_true(s.p[1].y == 2);
    assert_false(cov_state_invalid(&W, &s));
}

static void test_joint_encoding(void **st)
{
    (void)st;
    assert_int_equal(cov_joint_count(2), 36);
    assert_int_equal(cov_joint_count(3), 216);
    uint8_t a[3];
    cov_joint_decode(2, 7, a); /* 7 = 1 + 1*6: drone 0 fastest */
    assert_int_equal(a[0], 1);
    assert_int_equal(a[1], 1);
    for (int j = 0; j < 216; j++) {
        cov_joint_decode(3, j, a);
        assert_int_equal(cov_joint_encode(3, a), j);
    }
}

static void test_reproducible_starts(void **st)
{
    (void)st;
    make_world(7, 7, 4, 3, 30.0, FOI0);
    cov_rng r1, r2, r3;
    cov_rng_seed(&r1, 99, COV_STREAM_STARTS);
    cov_rng_seed(&r2, 99, COV_STREAM_STARTS);
    cov_rng_seed(&r3, 100, COV_STREAM_STARTS);
    int differ = 0;
    for (int e = 0; e < 200; e++) {
        cov_state a, b, c;
        assert_true(cov_reset(&W, &a, &r1) >= 0);
        assert_true(cov_reset(&W, &b, &r2) >= 0);
        assert_true(cov_reset(&W, &c, &r3) >= 0);
        assert_memory_equal(&a.p, &b.p, 3 * sizeof(cov_pos));
        differ |= memcmp(&a.p, &c.p, 3 * sizeof(cov_pos)) != 0;
        assert_false(cov_state_invalid(&W, &a));
        assert_false(cov_is_success(&W, &a));
    }
    assert_true(differ);
    /* the PCG32 reference stream (pcg32_srandom_r(42, 54)): first outputs */
    cov_rng r;
    cov_rng_seed(&r, 42u, 54u);
    assert_int_equal(cov_rng_next(&r), 0xa15c02b7u);
    assert_int_equal(cov_rng_next(&r), 0x7b47f409u);
    assert_int_equal(cov_rng_next(&r), 0xba1d3330u);
}

static uint32_t Q[1u << 22];
static uint64_t SEEN[(1u << 22) / 64];
static int16_t DIST[1u << 22];

static void test_oracle_known(void **st)
{
    (void)st;
    /* 1 drone, FOI = the single cell (2, 2) of a 5x5 grid with 30 degrees:
     * only z = 1 sees one cell; the drone must stand right above it. */
    static const char *const one[5] = {"00000", "00000", "00100", "00000", "00000"};
    make_world(5, 5, 3, 1, 30.0, one);
    uint64_t n = cov_oracle_states(&W, 1u << 22);
    assert_int_equal(n, 50);
    cov_state s;
    s.p[0] = P(0, 0, 1); /* up once (3x3 view), then to (1, 1): 3 steps */
    assert_int_equal(cov_oracle_bfs(&W, &s, Q, SEEN, n), 3);
    s.p[0] = P(2, 2, 1);
    assert_int_equal(cov_oracle_bfs(&W, &s, Q, SEEN, n), 0);
    /* but at z = 2 it sees 3x3 (incl. the FOI cell): success too */
    s.p[0] = P(2, 3, 2);
    assert_int_equal(cov_oracle_bfs(&W, &s, Q, SEEN, n), 0);
    s.p[0] = P(0, 4, 2); /* to (1,3,2): 2 steps */
    assert_int_equal(cov_oracle_bfs(&W, &s, Q, SEEN, n), 2);
    assert_int_equal(cov_oracle_table(&W, DIST, n), 3);
    assert_int_equal(DIST[cov_state_encode(&W, &s)], 2);

    /* an FOI too large for the cameras: the whole 7x7 with 2 drones at 30 deg */
    make_world(7, 7, 4, 2, 30.0, NULL);
    n = cov_oracle_states(&W, 1u << 22);
    s.p[0] = P(0, 0, 1);
    s.p[1] = P(6, 6, 1);
    assert_int_equal(cov_any_success(&W), 0);
    assert_int_equal(cov_oracle_bfs(&W, &s, Q, SEEN, n), COV_ORACLE_NO_SUCCESS);
    assert_int_equal(cov_oracle_table(&W, DIST, n), COV_ORACLE_NO_SUCCESS);
    /* workspace too small */
    assert_int_equal(cov_oracle_states(&W, 1000), 0);
}

static void test_oracle_table_matches_bfs(void **st)
{
    (void)st;
    make_world(7, 7, 4, 2, 30.0, FOI0);
    uint64_t n = cov_oracle_states(&W, 1u << 22);
    assert_int_equal(n, 147 * 147);
    int maxd = cov_oracle_table(&W, DIST, n);
    assert_true(maxd >= 1);
    /* the backward search computes the same table */
    static int16_t DIST2[147 * 147];
    static uint64_t BW[COV_ORACLE_BW_WORDS(147 * 147, 147, 2)];
    assert_int_equal(cov_oracle_table_bw(&W, DIST2, n, BW), maxd);
    assert_memory_equal(DIST, DIST2, sizeof DIST2);
    cov_rng r;
    cov_rng_seed(&r, 7, COV_STREAM_STARTS);
    for (int k = 0; k < 60; k++) {
        cov_state s;
        cov_reset(&W, &s, &r);
        int d = cov_oracle_bfs(&W, &s, Q, SEEN, n);
        assert_true(d >= 1);
        assert_int_equal(d, DIST[cov_state_encode(&W, &s)]);
        /* a greedy walk along the table reaches success in exactly d steps */
        for (int t = 0; t < d; t++) {
            int best = -1;
            cov_state nxt = s;
            for (int a = 0; a < 36; a++) {
                uint8_t act[2];
                cov_state u = s;
                cov_joint_decode(2, a, act);
                cov_step(&W, &u, act);
                int du = DIST[cov_state_encode(&W, &u)];
                if (du >= 0 && (best < 0 || du < best)) {
                    best = du;
                    nxt = u;
                }
            }
            assert_int_equal(best, d - t - 1);
            s = nxt;
        }
        assert_true(cov_is_success(&W, &s));
    }
}


/* ---- the backward table, the success sets and the lower bound, on many
 * small worlds: random grids, teams of 1-3 (4) drones, fields and cameras,
 * and crowded ones where drones block each other all the time ---- */

typedef struct small_world {
    int nx, ny, nz, n;
    double fov;
    uint32_t field_seed; /* 0: every cell */
    int density;         /* percent of the cells in the field */
} small_world;

static int small_worlds(small_world *out, int max)
{
    static const small_world fixed[] = {
        {7, 7, 4, 2, 30.0, 0, 0},    /* foi-0 below */
        {7, 7, 4, 2, 45.0, 0, 0},
        {2, 2, 2, 3, 30.0, 0, 0},    /* 3 drones on 4 cells */
        {3, 1, 3, 3, 30.0, 11, 60},  /* a corridor */
        {1, 3, 3, 2, 45.0, 12, 60},
        {2, 2, 3, 3, 45.0, 13, 50},
        {4, 3, 3, 3, 30.0, 0, 0},
        {2, 2, 3, 4, 30.0, 0, 0},    /* 4 drones on 8 cells */
    };
    int k = 0;
    for (size_t i = 0; i < sizeof fixed / sizeof fixed[0] && k < max; i++)
        if (fixed[i].n <= COV_MAX_DRONES)
            out[k++] = fixed[i];
    cov_rng r;
    cov_rng_seed(&r, 2024, 7);
    static const double fovs[3] = {30.0, 45.0, 60.0};
    while (k < max) {
        small_world v;
        v.nx = 1 + (int)cov_rng_below(&r, 5);
        v.ny = 1 + (int)cov_rng_below(&r, 5);
        v.nz = 2 + (int)cov_rng_below(&r, 3);
        v.n = 1 + (int)cov_rng_below(&r, 3);
        v.fov = fovs[cov_rng_below(&r, 3)];
        v.field_seed = 100u + (uint32_t)k;
        v.density = 10 + (int)cov_rng_below(&r, 60);
        const uint64_t P = (uint64_t)v.nx * (uint64_t)v.ny * (uint64_t)(v.nz - 1);
        uint64_t N = 1;
        for (int i = 0; i < v.n; i++)
            N *= P;
        if (v.n > COV_MAX_DRONES || (uint64_t)v.n > P || N > 20000)
            continue;
        out[k++] = v;
    }
    return k;
}

static void build_small(const small_world *v)
{
    uint8_t foi[COV_MAX_X * COV_MAX_Y] = {0};
    const int cells = v->nx * v->ny;
    if (v->nx == 7 && v->ny == 7 && v->field_seed == 0) {
        make_world(7, 7, v->nz, v->n, v->fov, FOI0);
        return;
    }
    cov_rng r;
    cov_rng_seed(&r, v->field_seed, 3);
    int any = 0;
    for (int c = 0; c < cells; c++) {
        foi[c] = v->field_seed == 0 || (int)cov_rng_below(&r, 100) < v->density;
        any |= foi[c];
    }
    if (!any)
        foi[cov_rng_below(&r, (uint32_t)cells)] = 1;
    assert_int_equal(cov_world_init(&W, v->nx, v->ny, v->nz, v->n, v->fov, foi, 100), COV_OK);
}

static uint64_t BWS[COV_ORACLE_BW_WORDS(1u << 22, COV_POSITIONS_MAX, COV_MAX_DRONES)];
static uint32_t SETS[1u << 16];

/* The backward search's table equals cov_oracle_table's, state for state,
 * and cov_oracle_bfs's from random starts; seeded with the success sets'
 * assignments (cov_oracle_table_bw_from) too. */
static void test_oracle_table_bw(void **st)
{
    (void)st;
    static small_world v[48];
    static int16_t D2[1u << 22];
    const int nw = small_worlds(v, 48);
    int solvable = 0, blocked_worlds = 0;
    for (int k = 0; k < nw; k++) {
        build_small(&v[k]);
        const uint64_t n = cov_oracle_states(&W, 1u << 22);
        assert_true(n > 0);
        const int ref = cov_oracle_table(&W, DIST, n);
        assert_int_equal(cov_oracle_table_bw(&W, D2, n, BWS), ref);
        assert_memory_equal(DIST, D2, n * sizeof *D2);
        solvable += ref >= 0;
        /* crowded: at most 3 cells a drone */
        blocked_worlds += (uint64_t)v[k].n * 3 >= (uint64_t)(W.nx * W.ny * (W.nz - 1));
        /* from the success sets' assignments */
        int64_t count;
        const int rc = cov_success_sets(&W, SETS, (int64_t)(sizeof SETS / sizeof SETS[0]) / W.n,
                                        100000000, &count);
        assert_true(rc == COV_SETS_ALL || rc == COV_SETS_NONE);
        for (uint64_t c = 0; c < n; c++)
            D2[c] = -1;
        for (int64_t s = 0; s < count; s++) {
            /* every assignment of the set's cells: the drones' permutations */
            int perm[COV_MAX_DRONES];
            for (int i = 0; i < W.n; i++)
                perm[i] = i;
            for (;;) {
                cov_state g;
                for (int i = 0; i < W.n; i++) {
                    const uint32_t q = SETS[s * W.n + perm[i]];
                    const int zl = W.nz - 1;
                    g.p[i] = P((int)(q / (uint32_t)zl / (uint32_t)W.ny),
                               (int)(q / (uint32_t)zl % (uint32_t)W.ny), (int)(q % (uint32_t)zl) + 1);
                }
                assert_true(cov_is_success(&W, &g));
                D2[cov_state_encode(&W, &g)] = 0;
                /* next permutation (lexicographic) */
                int i = W.n - 2;
                while (i >= 0 && perm[i] > perm[i + 1])
                    i--;
                if (i < 0)
                    break;
                int j = W.n - 1;
                while (perm[j] < perm[i])
                    j--;
                int t = perm[i];
                perm[i] = perm[j];
                perm[j] = t;
                for (int a = i + 1, b = W.n - 1; a < b; a++, b--) {
                    t = perm[a];
                    perm[a] = perm[b];
                    perm[b] = t;
                }
            }
        }
        assert_int_equal(cov_oracle_table_bw_from(&W, D2, n, BWS), ref);
        assert_memory_equal(DIST, D2, n * sizeof *D2);
        /* random starts: the forward BFS agrees */
        cov_rng r;
        cov_rng_seed(&r, 5u + (uint64_t)k, COV_STREAM_STARTS);
        for (int t = 0; t < 20 && ref >= 0; t++) {
            cov_state s;
            if (cov_reset(&W, &s, &r) < 0)
                break;
            const int d = DIST[cov_state_encode(&W, &s)];
            assert_int_equal(cov_oracle_bfs(&W, &s, Q, SEEN, n),
                             d >= 0 ? d : COV_ORACLE_UNREACHABLE);
        }
    }
    /* the list has worlds with and without success states, and crowded ones */
    assert_true(solvable >= 10);
    assert_true(solvable < nw);
    assert_true(blocked_worlds >= 2);
}

/* The success sets: each set once, every assignment of its cells a success
 * state and every success state an assignment of one (count x n! = the
 * success states of a scan); a cap and a budget are said. */
static void test_success_sets(void **st)
{
    (void)st;
    static small_world v[48];
    const int nw = small_worlds(v, 48);
    int saw_more = 0;
    for (int k = 0; k < nw; k++) {
        build_small(&v[k]);
        const uint64_t n = cov_oracle_states(&W, 1u << 22);
        uint64_t goals = 0;
        for (uint64_t c = 0; c < n; c++) {
            cov_state s;
            cov_state_decode(&W, (uint32_t)c, &s);
            goals += !cov_state_invalid(&W, &s) && cov_is_success(&W, &s);
        }
        int64_t count;
        const int rc = cov_success_sets(&W, SETS, (int64_t)(sizeof SETS / sizeof SETS[0]) / W.n,
                                        100000000, &count);
        uint64_t fact = 1;
        for (int i = 2; i <= W.n; i++)
            fact *= (uint64_t)i;
        assert_int_equal(rc, goals ? COV_SETS_ALL : COV_SETS_NONE);
        assert_int_equal((uint64_t)count * fact, goals);
        assert_int_equal(cov_any_success(&W), goals > 0);
        /* no set twice (as sets of cells) */
        for (int64_t a = 0; a < count; a++) {
            for (int64_t b = a + 1; b < count; b++) {
                int same = 1;
                for (int i = 0; i < W.n && same; i++) {
                    int in = 0;
                    for (int j = 0; j < W.n; j++)
                        in |= SETS[a * W.n + i] == SETS[b * W.n + j];
                    same = in;
                }
                assert_false(same);
            }
        }
        if (count >= 2) {
            int64_t c1;
            assert_int_equal(cov_success_sets(&W, SETS, 1, 100000000, &c1), COV_SETS_MORE);
            assert_int_equal(c1, 1);
            saw_more = 1;
        }
        if (goals) {
            int64_t c0;
            assert_int_equal(cov_success_sets(&W, SETS, 1000, 0, &c0), COV_SETS_BUDGET);
            assert_int_equal(c0, 0);
        }
    }
    assert_true(saw_more);
}

/* The lower bound never exceeds the exact distance (every state of every
 * small world), changes by at most 1 a step (consistent), and within a step
 * under way bounds the steps left from there; the keys prove worlds that
 * cannot be covered; a case worked by hand. */
static void test_lower_bound(void **st)
{
    (void)st;
    static small_world v[48];
    static cov_lb LB;
    const int nw = small_worlds(v, 48);
    long states = 0, tight = 0, sum_lb = 0, sum_d = 0;
    for (int k = 0; k < nw; k++) {
        build_small(&v[k]);
        const uint64_t n = cov_oracle_states(&W, 1u << 22);
        const int ref = cov_oracle_table_bw(&W, DIST, n, BWS);
        cov_lb_init(&LB, &W);
        if (cov_lb_separated(&LB))
            assert_int_equal(ref, COV_ORACLE_NO_SUCCESS);
        if (ref < 0)
            continue;
        const int nj = cov_joint_count(W.n);
        for (uint64_t c = 0; c < n; c++) {
            if (DIST[c] < 0)
                continue;
            cov_state s;
            cov_state_decode(&W, (uint32_t)c, &s);
            const int h = cov_lb_eval(&LB, s.p, 0);
            assert_true(h <= DIST[c]);
            assert_true(DIST[c] > 0 || h == 0);
            states++;
            tight += h == DIST[c];
            sum_lb += h;
            sum_d += DIST[c];
            if (DIST[c] == 0)
                continue;
            for (int a = 0; a < nj; a++) {
                uint8_t act[COV_MAX_DRONES];
                cov_joint_decode(W.n, a, act);
                cov_state t = s;
                cov_step(&W, &t, act);
                assert_true(h <= 1 + cov_lb_eval(&LB, t.p, 0));
                const int after = DIST[cov_state_encode(&W, &t)];
                if (after < 0)
                    continue;
                /* the step under way, drones 0 .. m-1 moved by this joint
                 * action: the node's bound never exceeds 1 + the distance
                 * of where this step ends (so nor of any ending) */
                cov_state u = s;
                for (int m = 1; m < W.n; m++) {
                    const int i = m - 1;
                    const cov_pos to = cov_move1(u.p[i], act[i], W.nx, W.ny, W.nz);
                    int blocked = 0;
                    for (int j = 0; j < W.n; j++)
                        blocked |= j != i && cov_same_pos(u.p[j], to);
                    if (!blocked)
                        u.p[i] = to;
                    assert_true(cov_lb_eval(&LB, u.p, m) <= 1 + after);
                    assert_true(cov_lb_eval(&LB, u.p, m) >= 1);
                }
            }
        }
    }
    /* the bound means something: it is exact on some states, not on all */
    assert_true(tight > 0);
    assert_true(tight < states);
    assert_true(sum_lb < sum_d);

    /* by hand: 7x7x4 at 30 degrees (half-widths 0, 1, 1), the field cells
     * (0, 0) and (6, 6); drone 0 at (3, 3, 3) is 4 moves from seeing either,
     * drone 1 at (0, 6, 1) 6 from each. Some drone must see each cell: 4;
     * but no footprint sees both, so they need a drone each: 6. */
    static const char *const two[7] = {"1000000", "0000000", "0000000", "0000000",
                                       "0000000", "0000000", "0000001"};
    make_world(7, 7, 4, 2, 30.0, two);
    cov_lb_init(&LB, &W);
    assert_int_equal(LB.nkeys, 2);
    assert_false(cov_lb_separated(&LB));
    cov_pos p[2] = {P(3, 3, 3), P(0, 6, 1)};
    assert_int_equal(cov_lb_eval(&LB, p, 0), 6);
    assert_int_equal(cov_lb_eval(&LB, p, 1), 6); /* drone 0 has moved: still 6 by drone 1 */
    assert_int_equal(cov_lb_eval(&LB, p, 2), 7); /* both have moved */
    const uint64_t n = cov_oracle_states(&W, 1u << 22);
    assert_true(cov_oracle_table_bw(&W, DIST, n, BWS) >= 6);
    cov_state s;
    s.p[0] = p[0];
    s.p[1] = p[1];
    assert_true(DIST[cov_state_encode(&W, &s)] >= 6);
}

static void test_world_bad_input(void **st)
{
    (void)st;
    uint8_t foi[COV_MAX_X * COV_MAX_Y] = {1};
    uint8_t none[COV_MAX_X * COV_MAX_Y] = {0};
    assert_int_equal(cov_world_init(&W, 0, 7, 4, 2, 30, foi, 10), COV_E_GRID);
    assert_int_equal(cov_world_init(&W, COV_MAX_X + 1, 7, 4, 2, 30, foi, 10), COV_E_GRID);
    assert_int_equal(cov_world_init(&W, 7, 7, 1, 2, 30, foi, 10), COV_E_GRID);
    assert_int_equal(cov_world_init(&W, 7, 7, 4, 0, 30, foi, 10), COV_E_DRONES);
    assert_int_equal(cov_world_init(&W, 7, 7, 4, COV_MAX_DRONES + 1, 30, foi, 10), COV_E_DRONES);
    assert_int_equal(cov_world_init(&W, 1, 1, 2, 2, 30, foi, 10), COV_E_DRONES);
    assert_int_equal(cov_world_init(&W, 7, 7, 4, 2, 0.0, foi, 10), COV_E_FOV);
    assert_int_equal(cov_world_init(&W, 7, 7, 4, 2, 90.0, foi, 10), COV_E_FOV);
    assert_int_equal(cov_world_init(&W, 7, 7, 4, 2, 0.0 / 0.0, foi, 10), COV_E_FOV);
    assert_int_equal(cov_world_init(&W, 7, 7, 4, 2, 30, none, 10), COV_E_FOI_EMPTY);
    assert_int_equal(cov_world_init(&W, 7, 7, 4, 2, 30, foi, 0), COV_E_STEPS);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_half_widths),
        cmocka_unit_test(test_footprints),
        cmocka_unit_test(test_wide_camera_is_clipped),
        cmocka_unit_test(test_coverage_overlap_reward),
        cmocka_unit_test(test_moves_at_boundaries),
        cmocka_unit_test(test_priority_rule),
        cmocka_unit_test(test_joint_encoding),
        cmocka_unit_test(test_reproducible_starts),
        cmocka_unit_test(test_oracle_known),
        cmocka_unit_test(test_oracle_table_matches_bfs),
        cmocka_unit_test(test_oracle_table_bw),
        cmocka_unit_test(test_success_sets),
        cmocka_unit_test(test_lower_bound),
        cmocka_unit_test(test_world_bad_input),
    };
    return cmocka_run_group_tests_name("sim", tests, NULL, NULL);
}

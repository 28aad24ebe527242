/* The portable wire format (cov/msgs.h) against lcm-gen's C code: every
 * encoder gives the same bytes as lcm-gen's encoder sealed with cov_seal,
 * every decoder reads lcm-gen's bytes back field for field, and refuses
 * what the host's wire checks refuse (size, crc, count, fingerprint). Also
 * the boot record's round trip. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "cov/msgs.h"
#include "cov/pilboot.h"
#include "cov/rng.h"
#include "cov/seal.h"
#include "cov_action_t.h"
#include "cov_digest_t.h"
#include "cov_heartbeat_t.h"
#include "cov_recover_t.h"
#include "cov_state_t.h"
#include "cov_theta_t.h"

static cov_rng R;
static int64_t r64(void) { return (int64_t)(((uint64_t)cov_rng_next(&R) << 32) | cov_rng_next(&R)); }
static int32_t r32(void) { return (int32_t)cov_rng_next(&R); }
static double rd(void) { return (double)r32() / 7.0; }

static void rand_head(cov_msg_head *h)
{
    h->utime = r64();
    h->episode = r32();
    h->step = r32();
    h->sender = r32();
    h->seq = r64();
    h->run = r64();
}

static void test_action(void **state)
{
    (void)state;
    for (int t = 0; t < 100; t++) {
        cov_msg_action a;
        memset(&a, 0, sizeof a);
        rand_head(&a.h);
        a.action = (int8_t)r32();
        a.joint = r32();
        a.epsilon = rd();
        a.explored = (int8_t)(r32() & 1);
        a.used_lp = (int8_t)(r32() & 1);
        a.lp_status = (int8_t)r32();
        cov_action_t m = {a.h.utime, a.h.episode, a.h.step, a.h.sender, a.h.seq, a.h.run,
                          a.action, a.joint, a.epsilon, a.explored, a.used_lp, a.lp_status, 0};
        uint8_t x[256], y[256];
        int lx = cov_action_t_encode(x, 0, sizeof x, &m);
        cov_seal(x, lx);
        int ly = cov_msg_action_encode(y, sizeof y, &a);
        assert_int_equal(lx, ly);
        assert_int_equal(ly, cov_msg_action_size());
        assert_memory_equal(x, y, (size_t)lx);
        assert_int_equal(cov_msg_action_encode(y, ly - 1, &a), -1);
    }
}

static void test_digest(void **state)
{
    (void)state;
    for (int n = 1; n <= COV_MAX_DRONES; n++) {
        cov_msg_digest d;
        memset(&d, 0, sizeof d);
        rand_head(&d.h);
        d.total_steps = r64();
        d.n_drones = (int8_t)n;
        for (int j = 0; j < n; j++)
            d.digest[j] = r64();
        cov_digest_t m = {d.h.utime, d.h.episode, d.h.step, d.h.sender, d.h.seq, d.h.run,
                          d.total_steps, d.n_drones, d.digest, 0};
        uint8_t x[512], y[512];
        int lx = cov_digest_t_encode(x, 0, sizeof x, &m);
        cov_seal(x, lx);
        int ly = cov_msg_digest_encode(y, sizeof y, &d);
        assert_int_equal(lx, ly);
        assert_int_equal(ly, cov_msg_digest_size(n));
        assert_memory_equal(x, y, (size_t)lx);
    }
}

static void test_heartbeat(void **state)
{
    (void)state;
    static const char *st[] = {"", "done", "waiting for state", "joining",
                               "0123456789012345678901234567890123456789012345678901234567890bc"};
    for (size_t t = 0; t < sizeof st / sizeof st[0]; t++) {
        cov_msg_heartbeat h;
        memset(&h, 0, sizeof h);
        rand_head(&h.h);
        strcpy(h.status, st[t]);
        h.ignored = r64();
        h.dropped = r64();
        h.resent = r64();
        h.rejected = r64();
        cov_heartbeat_t m = {h.h.utime, h.h.episode, h.h.step, h.h.sender, h.h.seq, h.h.run,
                             h.status, h.ignored, h.dropped, h.resent, h.rejected, 0};
        uint8_t x[256], y[256];
        int lx = cov_heartbeat_t_encode(x, 0, sizeof x, &m);
        cov_seal(x, lx);
        int ly = cov_msg_heartbeat_encode(y, sizeof y, &h);
        assert_int_equal(lx, ly);
        assert_int_equal(ly, cov_msg_heartbeat_size(h.status));
        assert_memory_equal(x, y, (size_t)lx);
        cov_msg_heartbeat back;
        assert_int_equal(cov_msg_heartbeat_decode(x, lx, &back), 0);
        assert_string_equal(back.status, h.status);
        assert_true(back.h.run == h.h.run && back.h.sender == h.h.sender &&
                    back.ignored == h.ignored && back.resent == h.resent &&
                    back.rejected == h.rejected);
        x[lx / 2] ^= 1; /* the crc catches it */
        assert_int_equal(cov_msg_heartbeat_decode(x, lx, &back), -1);
        x[lx / 2] ^= 1;
        assert_int_equal(cov_msg_heartbeat_decode(x, lx - 1, &back), -1);
    }
}

static void test_theta(void **state)
{
    (void)state;
    static cov_real vals[700];
    static double dv[700];
    for (int k = 0; k < 700; k++) {
        vals[k] = (cov_real)rd();
        dv[k] = (double)vals[k];
    }
    for (int count = 0; count <= 700; count += 350) {
        cov_msg_theta t;
        memset(&t, 0, sizeof t);
        rand_head(&t.h);
        t.purpose = 1;
        t.for_drone = r32();
        t.steps = r64();
        t.rng_state = r64();
        t.rng_inc = r64();
        t.lp_solves = r32();
        t.lp_failures = r32();
        t.learn_episodes = r64();
        t.drone = r32();
        t.digest = r64();
        t.total = r32();
        t.part = r32();
        t.parts = r32();
        t.offset = r32();
        t.count = count;
        cov_theta_t m = {t.h.utime, t.h.episode, t.h.step, t.h.sender, t.h.seq, t.h.run,
                         t.purpose, t.for_drone, t.steps, t.rng_state, t.rng_inc, t.lp_solves,
                         t.lp_failures, t.learn_episodes, t.drone, t.digest, t.total, t.part,
                         t.parts, t.offset, t.count, dv, 0};
        static uint8_t x[8000], y[8000];
        int lx = cov_theta_t_encode(x, 0, sizeof x, &m);
        cov_seal(x, lx);
        int ly = cov_msg_theta_encode(y, sizeof y, &t, vals);
        assert_int_equal(lx, ly);
        assert_int_equal(ly, cov_msg_theta_size(count));
        assert_memory_equal(x, y, (size_t)lx);
        /* and read back: every field, the values */
        cov_msg_theta d;
        const uint8_t *v;
        assert_int_equal(cov_msg_theta_decode(x, lx, 700, &d, &v), 0);
        assert_true(d.h.run == t.h.run && d.purpose == 1 && d.for_drone == t.for_drone &&
                    d.steps == t.steps && d.rng_state == t.rng_state && d.rng_inc == t.rng_inc &&
                    d.lp_solves == t.lp_solves && d.lp_failures == t.lp_failures &&
                    d.learn_episodes == t.learn_episodes && d.drone == t.drone &&
                    d.digest == t.digest && d.total == t.total && d.part == t.part &&
                    d.parts == t.parts && d.offset == t.offset && d.count == count);
        for (int k = 0; k < count; k++)
            assert_true(cov_msg_f64(v + 8 * k) == dv[k]);
        /* refused: more values than allowed, a count that disagrees (re-sealed) */
        if (count > 0)
            assert_int_equal(cov_msg_theta_decode(x, lx, count - 1, &d, &v), -1);
        int at = lx - 4 - 8 * count - 4;
        x[at + 3] ^= 1;
        cov_seal(x, lx);
        assert_int_equal(cov_msg_theta_decode(x, lx, 700, &d, &v), -1);
    }
}

static void test_recover(void **state)
{
    (void)state;
    uint8_t st[300];
    for (int k = 0; k < 300; k++)
        st[k] = (uint8_t)r32();
    for (int len = 0; len <= 300; len += 150) {
        cov_msg_head h;
        rand_head(&h);
        cov_recover_t m = {h.utime, h.episode, h.step, h.sender, h.seq, h.run, (int16_t)len,
                           st, 0};
        uint8_t x[512], y[512];
        int lx = cov_recover_t_encode(x, 0, sizeof x, &m);
        cov_seal(x, lx);
        int ly = cov_msg_recover_encode(y, sizeof y, &h, st, len);
        assert_int_equal(lx, ly);
        assert_int_equal(ly, cov_msg_recover_size(len));
        assert_memory_equal(x, y, (size_t)lx);
    }
}

static void test_state(void **state)
{
    (void)state;
    for (int n = 1; n <= COV_MAX_DRONES; n++) {
        int16_t xs[3][COV_MAX_DRONES], ss[3][COV_MAX_DRONES], half[COV_MAX_Z];
        int64_t seen[COV_MSG_WORDS], all[COV_MSG_WORDS];
        double rw[COV_MAX_DRONES];
        for (int i = 0; i < n; i++) {
            for (int a = 0; a < 3; a++) {
                xs[a][i] = (int16_t)r32();
                ss[a][i] = (int16_t)r32();
            }
            rw[i] = rd();
        }
        /* the grid's levels and words: some of the maxima's, n of them */
        const int levels = 2 + (n - 1) % (COV_MAX_Z - 1), words = 1 + (n - 1) % COV_MSG_WORDS;
        for (int k = 0; k < levels; k++)
            half[k] = (int16_t)r32();
        for (int k = 0; k < words; k++) {
            seen[k] = r64();
            all[k] = r64();
        }
        cov_state_t m;
        memset(&m, 0, sizeof m);
        m.utime = r64();
        m.episode = r32();
        m.step = r32();
        m.sender = r32();
        m.seq = r64();
        m.run = r64();
        m.phase = r32();
        m.total_steps = r64();
        m.n_drones = (int8_t)n;
        m.x = xs[0];
        m.y = xs[1];
        m.z = xs[2];
        m.prev_joint = r32();
        m.reward = rw;
        m.terminal = 1;
        m.truncated = 0;
        m.coverage = r32();
        m.overlap = r32();
        m.done = 1;
        m.start_x = ss[0];
        m.start_y = ss[1];
        m.start_z = ss[2];
        m.episode_reward = rd();
        m.episode_lp = r32();
        m.starts_state = r64();
        m.starts_inc = r64();
        m.n_levels = (int16_t)levels;
        m.half = half;
        m.n_words = (int16_t)words;
        m.seen_foi = seen;
        m.seen = all;
        uint8_t x[COV_MSG_STATE_MAX];
        int lx = cov_state_t_encode(x, 0, sizeof x, &m);
        cov_seal(x, lx);
        assert_int_equal(lx, cov_msg_state_size(n, levels, words));
        cov_msg_state d;
        assert_int_equal(cov_msg_state_decode(x, lx, n, levels, words, &d), 0);
        assert_true(d.h.utime == m.utime && d.h.episode == m.episode && d.h.step == m.step &&
                    d.h.sender == m.sender && d.h.seq == m.seq && d.h.run == m.run);
        assert_true(d.phase == m.phase && d.total_steps == m.total_steps && d.n_drones == n &&
                    d.prev_joint == m.prev_joint && d.terminal == 1 && d.truncated == 0 &&
                    d.coverage == m.coverage && d.overlap == m.overlap && d.done == 1);
        for (int i = 0; i < n; i++) {
            assert_true(d.x[i] == xs[0][i] && d.y[i] == xs[1][i] && d.z[i] == xs[2][i]);
            assert_true(d.start_x[i] == ss[0][i] && d.start_y[i] == ss[1][i] &&
                        d.start_z[i] == ss[2][i]);
            assert_memory_equal(&d.reward[i], &rw[i], sizeof(double));
        }
        assert_memory_equal(&d.episode_reward, &m.episode_reward, sizeof(double));
        assert_true(d.episode_lp == m.episode_lp && d.starts_state == m.starts_state &&
                    d.starts_inc == m.starts_inc);
        assert_true(d.n_levels == levels && d.n_words == words);
        for (int k = 0; k < levels; k++)
            assert_int_equal(d.half[k], half[k]);
        for (int k = 0; k < words; k++)
            assert_true(d.seen_foi[k] == (uint64_t)seen[k] && d.seen[k] == (uint64_t)all[k]);
        /* refused: another team size or grid, a flipped bit, a short
         * message, another type */
        if (n > 1)
            assert_int_equal(cov_msg_state_decode(x, lx, n - 1, levels, words, &d), -1);
        assert_int_equal(cov_msg_state_decode(x, lx, n, levels - 1, words, &d), -1);
        assert_int_equal(cov_msg_state_decode(x, lx, n, levels, words + 1, &d), -1);
        for (int k = 0; k < lx; k += 13) {
            x[k] ^= 0x10;
            assert_int_equal(cov_msg_state_decode(x, lx, n, levels, words, &d), -1);
            x[k] ^= 0x10;
        }
        assert_int_equal(cov_msg_state_decode(x, lx - 1, n, levels, words, &d), -1);
        x[0] ^= 1; /* the fingerprint, re-sealed */
        cov_seal(x, lx);
        assert_int_equal(cov_msg_state_decode(x, lx, n, levels, words, &d), -1);
        x[0] ^= 1;
        /* counts that disagree with the size, re-sealed: n_levels and
         * n_words traded (the same size), then n_drones */
        if (levels != words) {
            const int la = lx - 4 - 16 * words - 2 - 2 * levels - 2;
            const int wa = lx - 4 - 16 * words - 2;
            x[la + 1] = (uint8_t)words;
            x[wa + 1] = (uint8_t)levels;
            cov_seal(x, lx);
            assert_int_equal(cov_msg_state_decode(x, lx, n, levels, words, &d), -1);
            x[la + 1] = (uint8_t)levels;
            x[wa + 1] = (uint8_t)words;
        }
        int at = 8 + 8 + 4 + 4 + 4 + 8 + 8 + 4 + 8;
        x[at] = (uint8_t)(n % COV_MAX_DRONES + 1);
        cov_seal(x, lx);
        assert_int_equal(cov_msg_state_decode(x, lx, n, levels, words, &d),
                         n % COV_MAX_DRONES + 1 == n ? 0 : -1);
    }
}

static void test_boot(void **state)
{
    (void)state;
    cov_pilboot b, back;
    memset(&b, 0, sizeof b);
    cov_agent_params_paper(&b.p, 1, 2, 7, 7, 4, 99);
    b.p.q_init = 0.25;
    b.p.lambda = 0.5;
    b.p.step_cost = 0.125;
    b.p.eps_decay_episodes = 50;
    b.p.share = 1;
    b.p.avoid_stay = 1;
    b.p.view = 1;
    b.p.cells = 0;
    b.p.identical = 1;
    b.p.tiles = 3;
    b.p.relative = 1;
    b.p.field_random = 1;
    b.p.unseen = 1;
    b.p.camera_inferred = 1;
    b.p.recent = 6;
    b.p.success_reward = 0.375;
    b.episodes = 500;
    b.run = -12345678901234LL;
    b.build = COV_PILBOOT_LP_FLOAT;
    b.authed = 1;
    for (int k = 0; k < COV_AUTH_KEY_SIZE; k++)
        b.key[k] = (uint8_t)(0xa0 + k);
    b.stamp_base = 0x0123456789abcdefull;
    uint8_t buf[COV_PILBOOT_SIZE];
    assert_int_equal(cov_pilboot_encode(&b, buf), COV_PILBOOT_SIZE);
    assert_int_equal(cov_pilboot_decode(buf, COV_PILBOOT_SIZE, &back), 0);
    assert_memory_equal(&back.p, &b.p, sizeof b.p);
    assert_int_equal(back.authed, 1);
    assert_memory_equal(back.key, b.key, COV_AUTH_KEY_SIZE);
    assert_true(back.stamp_base == b.stamp_base);
    buf[184] = 2; /* authed is 0 or 1 */
    assert_int_equal(cov_pilboot_decode(buf, COV_PILBOOT_SIZE, &back), -1);
    buf[184] = 1;
    assert_int_equal(back.episodes, 500);
    assert_true(back.run == b.run);
    assert_int_equal(back.build, COV_PILBOOT_LP_FLOAT);
    assert_int_equal(cov_pilboot_decode(buf, COV_PILBOOT_SIZE - 1, &back), -1);
    /* the flags (share, avoid_stay, view, cells, identical, tiles, relative,
     * field_random) at 172:
     * one this version does not know */
    b.p.share = 0;
    b.p.view = 0;
    b.p.cells = 1;
    b.p.identical = 0;
    b.p.tiles = 1;
    cov_pilboot_encode(&b, buf);
    assert_int_equal(cov_pilboot_decode(buf, COV_PILBOOT_SIZE, &back), 0);
    assert_int_equal(back.p.share, 0);
    assert_int_equal(back.p.avoid_stay, 1);
    assert_int_equal(back.p.view, 0);
    assert_int_equal(back.p.cells, 1);
    assert_int_equal(back.p.identical, 0);
    assert_int_equal(back.p.tiles, 1);
    assert_int_equal(back.p.field_random, 1);
    assert_int_equal(back.p.unseen, 1);
    /* bit 8: field_random, bit 9: unseen */
    b.p.field_random = 0;
    b.p.unseen = 0;
    cov_pilboot_encode(&b, buf);
    assert_int_equal(buf[173] & 3, 0);
    b.p.field_random = 1;
    cov_pilboot_encode(&b, buf);
    assert_int_equal(buf[173] & 3, 1);
    assert_int_equal(cov_pilboot_decode(buf, COV_PILBOOT_SIZE, &back), 0);
    assert_int_equal(back.p.field_random, 1);
    assert_int_equal(back.p.unseen, 0);
    assert_int_equal(back.p.cells, 1);
    assert_int_equal(back.p.camera_inferred, 1); /* bit 10 */
    assert_int_equal(buf[173] & 4, 4);
    /* bits 11-14: recent */
    assert_int_equal(back.p.recent, 6);
    assert_int_equal(buf[173] >> 3 & 15, 6);
    b.p.recent = COV_RECENT_MAX;
    cov_pilboot_encode(&b, buf);
    assert_int_equal(cov_pilboot_decode(buf, COV_PILBOOT_SIZE, &back), 0);
    assert_int_equal(back.p.recent, COV_RECENT_MAX);
    assert_int_equal(back.p.camera_inferred, 1);
    buf[173] |= 128; /* bit 15: not a flag of this version */
    assert_int_equal(cov_pilboot_decode(buf, COV_PILBOOT_SIZE, &back), -1);
    buf[173] &= (uint8_t)~128u;
    buf[4] = 9; /* another version */
    assert_int_equal(cov_pilboot_decode(buf, COV_PILBOOT_SIZE, &back), -1);
}

int main(void)
{
    cov_rng_seed(&R, 42, 1);
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_action),    cmocka_unit_test(test_digest),
        cmocka_unit_test(test_heartbeat), cmocka_unit_test(test_theta),
        cmocka_unit_test(test_recover),   cmocka_unit_test(test_state),
        cmocka_unit_test(test_boot),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

/* The in-process trainer: determinism, resume, checkpoints, the log, metrics. */
#define _POSIX_C_SOURCE 200809L
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include <cmocka.h>

#include <lcm/eventlog.h>

#include "cov/agents.h"
#include "cov/trainer.h"
#include "../agent_mem.h"
#include "cov_episode_t.h"
#include "cov_eval_t.h"
#include "cov_run_t.h"

static char dir[256];
static cov_config C;

static int setup(void **st)
{
    (void)st;
    snprintf(dir, sizeof dir, "/tmp/covtest-train-XXXXXX");
    assert_non_null(mkdtemp(dir));
    return 0;
}

static int teardown(void **st)
{
    (void)st;
    char cmd[512];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    return system(cmd);
}

static const char *sub(const char *name)
{
    static char p[4][512];
    static int k;
    char *r = p[k++ % 4];
    snprintf(r, 512, "%s/%s", dir, name);
    return r;
}

static void load(const char *exp, const char *episodes, const char *reward)
{
    char path[512];
    snprintf(path, sizeof path, "%s/experiments/%s.ini", COV_SOURCE_DIR, exp);
    cov_overrides o = {0};
    cov_error e;
    if (episodes)
        assert_int_equal(cov_overrides_add(&o, "experiment.episodes", episodes, &e), 0);
    if (reward)
        assert_int_equal(cov_overrides_add(&o, "learning.reward", reward, &e), 0);
    if (cov_config_load(&C, path, &o, &e))
        fail_msg("%s", e.msg);
}

/* experiments/EXP.ini with the overrides kv: key, value, ..., NULL */
static void load_kv(const char *exp, const char *const kv[])
{
    char path[512];
    snprintf(path, sizeof path, "%s/experiments/%s.ini", COV_SOURCE_DIR, exp);
    cov_overrides o = {0};
    cov_error e;
    for (int k = 0; kv[k]; k += 2)
        assert_int_equal(cov_overrides_add(&o, kv[k], kv[k + 1], &e), 0);
    if (cov_config_load(&C, path, &o, &e))
        fail_msg("%s", e.msg);
}

static void train(const char *out, const char *resume, cov_train_result *r)
{
    cov_train_opts o;
    memset(&o, 0, sizeof o);
    o.out_dir = out;
    o.resume = resume;
    o.force = 1;
    o.quiet = 1;
    o.checkpoint_every = 50;
    cov_error e;
    if (cov_train(&C, &o, r, &e))
        fail_msg("%s", e.msg);
}

static long file_bytes(const char *path, unsigned char **data)
{
    FILE *f = fopen(path, "rb");
    assert_non_null(f);
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    *data = malloc((size_t)n + 1);
    assert_int_equal(fread(*data, 1, (size_t)n, f), (size_t)n);
    fclose(f);
    return n;
}

static void assert_same_file(const char *a, const char *b)
{
    unsigned char *da, *db;
    long na = file_bytes(a, &da), nb = file_bytes(b, &db);
    assert_int_equal(na, nb);
    assert_memory_equal(da, db, (size_t)na);
    free(da);
    free(db);
}

/* The log's first event is its run message; *m receives it (clean up after). */
static void first_run(const char *log, cov_run_t *m)
{
    lcm_eventlog_t *l = lcm_eventlog_create(log, "r");
    assert_non_null(l);
    lcm_eventlog_event_t *ev = lcm_eventlog_read_next_event(l);
    assert_non_null(ev);
    assert_string_equal(ev->channel, "COV_RUN");
    assert_true(ev->timestamp == 0);
    assert_int_equal(cov_run_t_decode(ev->data, 0, ev->datalen, m), ev->datalen);
    int more = 0;
    lcm_eventlog_free_event(ev);
    while ((ev = lcm_eventlog_read_next_event(l)) != NULL) {
        more += !strcmp(ev->channel, "COV_RUN");
        lcm_eventlog_free_event(ev);
    }
    lcm_eventlog_destroy(l);
    assert_int_equal(more, 0); /* exactly one */
}

static void test_bit_identical(void **st)
{
    (void)st;
    cov_train_result r1, r2;
    load("exp2-foi", "300", NULL);
    train(sub("a"), NULL, &r1);
    train(sub("b"), NULL, &r2);
    char la[600], lb[600], ca[600], cb[600];
    snprintf(la, sizeof la, "%s/a/log.lcm", dir);
    snprintf(lb, sizeof lb, "%s/b/log.lcm", dir);
    snprintf(ca, sizeof ca, "%s/a/theta.ckpt", dir);
    snprintf(cb, sizeof cb, "%s/b/theta.ckpt", dir);
    assert_same_file(la, lb);
    assert_same_file(ca, cb);
    assert_int_equal(r1.steps, r2.steps);
    /* another seed gives another run */
    cov_error e;
    cov_overrides o = {0};
    cov_overrides_add(&o, "experiment.seed", "2", &e);
    cov_overrides_add(&o, "experiment.episodes", "300", &e);
    char path[512];
    snprintf(path, sizeof path, "%s/experiments/exp2-foi.ini", COV_SOURCE_DIR);
    assert_int_equal(cov_config_load(&C, path, &o, &e), 0);
    cov_train_result r3;
    train(sub("c"), NULL, &r3);
    assert_true(r3.steps != r1.steps);
}

static void test_resume_equals_uninterrupted(void **st)
{
    (void)st;
    cov_train_result r;
    load("exp5-fov-foi3", "500", NULL);
    train(sub("full"), NULL, &r);
    load("exp5-fov-foi3", "180", NULL);
    train(sub("part"), NULL, &r);
    load("exp5-fov-foi3", "500", NULL);
    char ck[600];
    snprintf(ck, sizeof ck, "%s/part/theta.ckpt", dir);
    train(sub("rest"), ck, &r);
    assert_int_equal(r.episodes, 320);
    char a[600], b[600];
    snprintf(a, sizeof a, "%s/full/theta.ckpt", dir);
    snprintf(b, sizeof b, "%s/rest/theta.ckpt", dir);
    assert_same_file(a, b);
    /* the resumed run's log says where it started */
    cov_run_t m;
    snprintf(a, sizeof a, "%s/rest/log.lcm", dir);
    first_run(a, &m);
    assert_string_equal(m.kind, "train");
    assert_string_equal(m.checkpoint, ck);
    assert_int_equal(m.episode, 180);
    assert_int_equal(m.trained_episodes, 180);
    assert_int_equal(m.episodes, 500);
    cov_run_t_decode_cleanup(&m);
    /* and a greedy evaluation of the checkpoint, what it ran */
    cov_train_opts o;
    memset(&o, 0, sizeof o);
    o.out_dir = sub("rest");
    o.eval_ckpt = b;
    o.eval_episodes = 20;
    o.force = 1;
    o.quiet = 1;
    cov_error e;
    if (cov_train(&C, &o, &r, &e))
        fail_msg("%s", e.msg);
    snprintf(a, sizeof a, "%s/rest/eval.lcm", dir);
    first_run(a, &m);
    assert_string_equal(m.kind, "eval");
    assert_string_equal(m.checkpoint, b);
    assert_int_equal(m.trained_episodes, 500);
    assert_int_equal(m.eval_episodes, 20);
    cov_run_t_decode_cleanup(&m);
}

/* covtrain --resume DIR/theta.ckpt --out DIR: the run goes on in its own
 * log; the joined log equals an uninterrupted run's byte for byte, and so do
 * the convergence figures and the seed. A refused resume writes nothing. */
static void test_resume_in_place_joins_the_log(void **st)
{
    (void)st;
    cov_train_result full, r;
    load("exp2-foi", "400", NULL);
    train(sub("whole"), NULL, &full);
    load("exp2-foi", "150", NULL);
    train(sub("inplace"), NULL, &r);
    char ck[600], a[600], b[700];
    snprintf(ck, sizeof ck, "%s/inplace/theta.ckpt", dir);
    snprintf(a, sizeof a, "%s/inplace/log.lcm", dir);
    unsigned char *before;
    long nb = file_bytes(a, &before);
    /* refused (nothing left to train): the folder stays as it was */
    cov_train_opts o;
    memset(&o, 0, sizeof o);
    o.out_dir = sub("inplace");
    o.resume = ck;
    o.quiet = 1;
    cov_error e = {{0}, 0};
    assert_int_equal(cov_train(&C, &o, &r, &e), -1);
    assert_non_null(strstr(e.msg, "already 150 episodes"));
    unsigned char *after;
    assert_int_equal(file_bytes(a, &after), nb);
    assert_memory_equal(before, after, (size_t)nb);
    free(after);
    free(before);
    snprintf(b, sizeof b, "%s.part", a);
    assert_int_equal(access(b, F_OK), -1);
    /* continued in place */
    load("exp2-foi", "400", NULL);
    train(sub("inplace"), ck, &r);
    assert_int_equal(r.episodes, 250);
    snprintf(b, sizeof b, "%s/whole/log.lcm", dir);
    assert_same_file(a, b);
    snprintf(a, sizeof a, "%s/whole/theta.ckpt", dir);
    assert_same_file(ck, a);
    assert_int_equal(r.conv3, full.conv3);
    assert_int_equal(r.conv5, full.conv5);
    assert_int_equal(r.reconv3, full.reconv3);
    assert_int_equal(r.reconv5, full.reconv5);
    assert_int_equal(r.conv_from, 0);
    assert_true(r.seed == full.seed);
}

/* The same for method = improved: the episode count of its epsilon comes
 * back from the checkpoint's episodes, its trace is empty at an episode's
 * end. */
static void load_improved_with(const char *episodes, const char *key, const char *value)
{
    load_kv("exp2-foi", (const char *const[]){"experiment.episodes", episodes, "change.episode",
                                              "60", "learning.method", "improved", key, value,
                                              NULL});
}

static void load_improved(const char *episodes)
{
    load_improved_with(episodes, NULL, NULL);
}

static void test_improved_resume_equals_uninterrupted(void **st)
{
    (void)st;
#if !COV_IMPROVED_MAX
    skip(); /* theta sized for the paper's method only */
#endif
    cov_train_result r;
    load_improved("120");
    train(sub("ifull"), NULL, &r);
    load_improved("45");
    train(sub("ipart"), NULL, &r);
    load_improved("120");
    char ck[600];
    snprintf(ck, sizeof ck, "%s/ipart/theta.ckpt", dir);
    train(sub("irest"), ck, &r);
    assert_int_equal(r.episodes, 75);
    char a[600], b[600];
    snprintf(a, sizeof a, "%s/ifull/theta.ckpt", dir);
    snprintf(b, sizeof b, "%s/irest/theta.ckpt", dir);
    assert_same_file(a, b);
}

/* cov_greedy_episode skips the laps of a cycle it proves: the result, the
 * final state and the stream equal those of the plain loop, for both
 * methods, on theta that makes cycles (random, coarse: ties too) and, with
 * unequal copies, the LP, for several step caps. */
static int plain_greedy(cov_agent *a, const cov_world *w, cov_state *s, cov_rng *rng, int max)
{
    for (int k = 1; k <= max; k++) {
        cov_decision d;
        uint8_t act[COV_MAX_DRONES];
        cov_agent_decide(a, s, 0.0, rng, &d);
        cov_joint_decode(w->n, d.joint, act);
        cov_step(w, s, act);
        if (cov_is_success(w, s))
            return k;
    }
    return -1;
}

static void test_greedy_cycles_skipped_exactly(void **st)
{
    (void)st;
    static cov_episodes E;
    static cov_agent a;
    int cut = 0, both = 0;
    for (int m = 0; m < 4; m++) {
        load_kv("exp1-baseline",
                (const char *const[]){"experiment.episodes", "10", "learning.reward",
                                      m % 2 ? "shaped" : "global", "learning.method",
                                      m >= 2 ? "improved" : "paper", NULL});
        cov_error e = {{0}, 0};
        if (cov_episodes_init(&E, &C, &e))
            fail_msg("%s", e.msg);
        cov_agent_params p;
        cov_agent_params_from(&C, 0, &p);
        assert_int_equal(test_agent_init(&a, &p), COV_AGENT_OK);
        uint32_t x = 7u + (uint32_t)m;
        for (int j = 0; j < C.drones; j++) {
            if (m % 2 == 0)
                x = 7u; /* equal copies: ties and shortcuts; else the LP */
            for (int k = 0; k < cov_agent_theta_len(&a); k++) {
                x = x * 1664525u + 1013904223u;
                /* coarse values: ties */
                a.theta[j][k] = (cov_real)((double)(x >> 29) / 8.0 - 0.5);
            }
        }
        const cov_world *w = E.P.world[0];
        cov_rng r1, r2, starts;
        cov_rng_seed(&r1, 5, COV_STREAM_EVAL);
        r2 = r1;
        cov_rng_seed(&starts, 9, COV_STREAM_EVAL);
        static const int caps[3] = {100, 37, 1000};
        for (int k = 0; k < 60; k++) {
            cov_state s;
            cov_reset(w, &s, &starts);
            cov_state s1 = s, s2 = s;
            const int cap = caps[k % 3];
            int a1 = cov_greedy_episode(&a, w, &s1, &r1, cap);
            int a2 = plain_greedy(&a, w, &s2, &r2, cap);
            assert_int_equal(a1, a2);
            assert_memory_equal(&s1, &s2, sizeof s1);
            assert_true(r1.state == r2.state && r1.inc == r2.inc);
            cut += a1 < 0;
            both += a1 > 0;
        }
        cov_episodes_fini(&E);
    }
    print_message("greedy episodes: %d cut at the cap, %d successes\n", cut, both);
    assert_true(cut > 60); /* of 240: random theta makes cycles */
}

static void test_shaped_reward_runs_lp(void **st)
{
    (void)st;
    cov_train_result r1, r2;
    load("exp1-baseline", "40", "shaped");
    train(sub("s1"), NULL, &r1);
    train(sub("s2"), NULL, &r2);
    assert_true(r1.lp_solves > 100); /* the Q_i differ: the equilibrium matters */
    char a[600], b[600];
    snprintf(a, sizeof a, "%s/s1/theta.ckpt", dir);
    snprintf(b, sizeof b, "%s/s2/theta.ckpt", dir);
    assert_same_file(a, b);
}

static void test_log_contents(void **st)
{
    (void)st;
    cov_train_result r;
    load("exp3-fov", "300", NULL);
    train(sub("log"), NULL, &r);
    char p[600];
    snprintf(p, sizeof p, "%s/log/log.lcm", dir);
    lcm_eventlog_t *l = lcm_eventlog_create(p, "r");
    assert_non_null(l);
    int episodes = 0, evals = 0, runs = 0;
    long steps = 0;
    lcm_eventlog_event_t *ev;
    int64_t last_t = -1;
    while ((ev = lcm_eventlog_read_next_event(l)) != NULL) {
        assert_true(ev->timestamp >= last_t); /* simulated clock */
        last_t = ev->timestamp;
        if (!strcmp(ev->channel, "COV_RUN")) {
            /* the first event, and the only run message */
            assert_int_equal(episodes + evals + runs, 0);
            cov_run_t m;
            assert_int_equal(cov_run_t_decode(ev->data, 0, ev->datalen, &m), ev->datalen);
            assert_string_equal(m.kind, "train");
            assert_int_equal(m.episode, 0);
            assert_int_equal(m.episodes, 300);
            assert_int_equal(m.change_episode, 250);
            assert_true(m.fov_deg[0] == 30.0 && m.fov_deg[1] == 45.0);
            assert_string_equal(m.field_name[1], "foi-0");
            cov_run_t_decode_cleanup(&m);
            runs++;
        } else if (!strcmp(ev->channel, "COV_EPISODE")) {
            cov_episode_t m;
            assert_true(cov_episode_t_decode(ev->data, 0, ev->datalen, &m) > 0);
            assert_int_equal(m.episode, episodes);
            assert_int_equal(m.seq, episodes);
            assert_int_equal(m.sender, -1);
            assert_int_equal(m.n_drones, 2);
            assert_true(m.optimal_steps >= 1);
            assert_true(m.steps >= m.optimal_steps);
            if (m.success) {
                assert_int_equal(m.coverage, m.foi_cells);
                assert_int_equal(m.overlap, 0);
            } else {
                assert_int_equal(m.steps, 2000);
            }
            assert_int_equal(m.phase, m.episode >= 250);
            assert_true(m.fov_deg == (m.episode >= 250 ? 45.0 : 30.0));
            assert_string_equal(m.foi_name, "foi-0");
            steps += m.steps;
            assert_int_equal(m.total_steps, steps);
            assert_int_equal(m.utime, steps * COV_UTIME_PER_STEP);
            cov_episode_t_decode_cleanup(&m);
            episodes++;
        } else if (!strcmp(ev->channel, "COV_EVAL")) {
            cov_eval_t m;
            assert_true(cov_eval_t_decode(ev->data, 0, ev->datalen, &m) > 0);
            assert_int_equal(m.seq, evals);
            assert_int_equal(m.starts, 50);
            assert_true(m.success_rate >= 0.0 && m.success_rate <= 1.0);
            assert_int_equal(m.episode % 25, 0);
            cov_eval_t_decode_cleanup(&m);
            evals++;
        } else {
            fail_msg("unexpected channel %s", ev->channel);
        }
        lcm_eventlog_free_event(ev);
    }
    lcm_eventlog_destroy(l);
    assert_int_equal(runs, 1);
    assert_int_equal(episodes, 300);
    assert_int_equal(evals, 12); /* every 25 of 300 */
    assert_int_equal(steps, (long)r.steps);
}

static void write_bytes(const char *path, const unsigned char *d, long n)
{
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    assert_int_equal(fwrite(d, 1, (size_t)n, f), (size_t)n);
    fclose(f);
}

static void expect_resume_error(const char *ckpt, const char *needle)
{
    cov_train_opts o;
    memset(&o, 0, sizeof o);
    o.out_dir = sub("bad-out");
    o.resume = ckpt;
    o.force = 1;
    o.quiet = 1;
    cov_error e = {{0}, 0};
    cov_train_result r;
    assert_int_equal(cov_train(&C, &o, &r, &e), -1);
    if (!strstr(e.msg, needle) || !strstr(e.msg, ckpt))
        fail_msg("message '%s' lacks '%s' or the file name", e.msg, needle);
}

/* A checkpoint of another layout or decision rule ([improved] share,
 * avoid_stay) than the configuration's: refused, the flag named. */
static void test_improved_flags_refused(void **st)
{
    (void)st;
#if !COV_IMPROVED_MAX
    skip();
#endif
    cov_train_result r;
    load_improved("20");
    train(sub("iflags"), NULL, &r);
    char ck[600];
    snprintf(ck, sizeof ck, "%s/iflags/theta.ckpt", dir);
    load_improved_with("40", "improved.share", "0");
    expect_resume_error(ck, "improved.share");
    load_improved_with("40", "improved.avoid_stay", "0");
    expect_resume_error(ck, "improved.avoid_stay");
    load_improved_with("40", "improved.view", "0");
    expect_resume_error(ck, "improved.view");
}

static void reseal(unsigned char *d, long n)
{
    uint32_t crc = cov_crc32(0, d, (size_t)n - 4);
    for (int k = 0; k < 4; k++)
        d[n - 4 + k] = (unsigned char)(crc >> (8 * k));
}

static void test_bad_checkpoints(void **st)
{
    (void)st;
    cov_train_result r;
    load("exp1-baseline", "30", NULL);
    train(sub("ck"), NULL, &r);
    char p[600];
    snprintf(p, sizeof p, "%s/ck/theta.ckpt", dir);
    unsigned char *d;
    long n = file_bytes(p, &d);
    load("exp1-baseline", "60", NULL);
    /* truncated */
    write_bytes(sub("trunc.ckpt"), d, n - 10);
    expect_resume_error(sub("trunc.ckpt"), "truncated");
    write_bytes(sub("trunc2.ckpt"), d, 40);
    expect_resume_error(sub("trunc2.ckpt"), "truncated");
    /* trailing bytes */
    unsigned char *big = calloc(1, (size_t)n + 3);
    memcpy(big, d, (size_t)n);
    write_bytes(sub("long.ckpt"), big, n + 3);
    expect_resume_error(sub("long.ckpt"), "trailing");
    /* one flipped bit in theta */
    d[n / 2] ^= 0x10;
    write_bytes(sub("flip.ckpt"), d, n);
    expect_resume_error(sub("flip.ckpt"), "CRC");
    d[n / 2] ^= 0x10;
    /* a foreign file */
    write_bytes(sub("foreign.ckpt"), (const unsigned char *)"hello, world\n", 13);
    expect_resume_error(sub("foreign.ckpt"), "magic");
    /* a future version */
    unsigned char version = d[8];
    d[8] = 9;
    write_bytes(sub("ver.ckpt"), d, n);
    expect_resume_error(sub("ver.ckpt"), "version");
    d[8] = version;
    /* dimensions that do not match the configuration */
    char path[512];
    snprintf(path, sizeof path, "%s/experiments/exp1-baseline.ini", COV_SOURCE_DIR);
    cov_overrides o = {0};
    cov_error e;
    cov_overrides_add(&o, "world.size_x", "8", &e);
    assert_int_equal(cov_config_load(&C, path, &o, &e), 0);
    expect_resume_error(p, "7 x 7 x 4");
    expect_resume_error(sub("missing.ckpt"), "cannot open");
    /* a learning parameter or the field that differs from the training's */
    cov_overrides o2 = {0};
    cov_overrides_add(&o2, "learning.alpha", "0.2", &e);
    cov_overrides_add(&o2, "experiment.episodes", "60", &e);
    assert_int_equal(cov_config_load(&C, path, &o2, &e), 0);
    expect_resume_error(p, "learning.alpha = 0.10000000000000001");
    cov_overrides o3 = {0};
    char f1[600];
    snprintf(f1, sizeof f1, "%s/experiments/fields/foi-1.csv", COV_SOURCE_DIR);
    cov_overrides_add(&o3, "world.field", f1, &e);
    cov_overrides_add(&o3, "experiment.episodes", "60", &e);
    assert_int_equal(cov_config_load(&C, path, &o3, &e), 0);
    expect_resume_error(p, "another field of interest");
    /* a crafted episode count with a valid CRC is refused, not trusted */
    load("exp1-baseline", "60", NULL);
    d[40] = 0xfe;
    d[41] = d[42] = d[43] = 0xff;
    uint32_t crc = cov_crc32(0, d, (size_t)n - 4);
    for (int k = 0; k < 4; k++)
        d[n - 4 + k] = (unsigned char)(crc >> (8 * k));
    write_bytes(sub("count.ckpt"), d, n);
    expect_resume_error(sub("count.ckpt"), "out of range");
    d[40] = 30;
    d[41] = d[42] = d[43] = 0;
    /* valid CRC, but values no run can produce: a non-finite theta entry,
     * more env steps than the episodes can hold */
    /* the last theta entry, every bit set: a NaN in single and double, in
     * either byte order */
    const size_t rs = sizeof(cov_real);
    unsigned char keep[sizeof(cov_real)];
    memcpy(keep, d + n - 4 - (long)rs, rs);
    memset(d + n - 4 - (long)rs, 0xff, rs);
    reseal(d, n);
    write_bytes(sub("nan.ckpt"), d, n);
    expect_resume_error(sub("nan.ckpt"), "is not finite");
    memcpy(d + n - 4 - (long)rs, keep, rs);
    unsigned char steps[8];
    memcpy(steps, d + 48, 8);
    d[54] = 0x7f;
    reseal(d, n);
    write_bytes(sub("steps.ckpt"), d, n);
    expect_resume_error(sub("steps.ckpt"), "is impossible");
    memcpy(d + 48, steps, 8);
    free(big);
    free(d);
}

/* A checkpoint records its learning method and, for method = improved, the
 * [improved] keys: a run of the other method refuses it with a message that
 * names both and how to run it, whichever way round; a paper checkpoint
 * keeps the header of before (184 bytes, method 0 in its reserved bytes). */
static void test_checkpoint_method(void **st)
{
    (void)st;
#if !COV_IMPROVED_MAX
    skip();
#endif
    cov_train_result r;
    load("exp2-foi", "20", NULL);
    train(sub("mpaper"), NULL, &r);
    load_improved("20");
    train(sub("mimp"), NULL, &r);
    char pp[600], pi[600];
    snprintf(pp, sizeof pp, "%s/mpaper/theta.ckpt", dir);
    snprintf(pi, sizeof pi, "%s/mimp/theta.ckpt", dir);
    unsigned char *d;
    long n = file_bytes(pp, &d);
    assert_true(n > 184);
    assert_int_equal(d[12] | d[13] << 8, 184);
    for (int k = 180; k < 184; k++)
        assert_int_equal(d[k], 0);
    free(d);
    n = file_bytes(pi, &d);
    assert_int_equal(d[12] | d[13] << 8, 240);
    assert_int_equal(d[180], COV_METHOD_IMPROVED);
    free(d);
    load_improved("40");
    expect_resume_error(pp, "method = paper; this run has method = improved (run it with "
                            "--method paper)");
    load("exp2-foi", "40", NULL);
    expect_resume_error(pi, "method = improved; this run has method = paper (run it with "
                            "--method improved)");
    /* the same method with another [improved] key */
    char path[512];
    snprintf(path, sizeof path, "%s/experiments/exp2-foi.ini", COV_SOURCE_DIR);
    cov_overrides o = {0};
    cov_error e;
    cov_overrides_add(&o, "experiment.episodes", "40", &e);
    cov_overrides_add(&o, "change.episode", "60", &e);
    cov_overrides_add(&o, "learning.method", "improved", &e);
    cov_overrides_add(&o, "improved.lambda", "0.25", &e);
    assert_int_equal(cov_config_load(&C, path, &o, &e), 0);
    expect_resume_error(pi, "improved.lambda = 0; the configuration has 0.25");
    /* the right method resumes */
    load_improved("40");
    train(sub("mimp2"), pi, &r);
    assert_int_equal(r.episodes, 20);
}

/* The host's oracle in table mode equals the sim core's forward table
 * (cov_oracle_table), distance for distance: 2 drones at two fields of view,
 * 3 drones, 4 drones, fields with and without a success state. */
static void test_oracle_table_mode(void **st)
{
    (void)st;
    static const struct { int nx, ny, nz, n; double fov; int full; } W[] = {
        {7, 7, 4, 2, 30.0, 0}, {7, 7, 4, 2, 45.0, 0}, {4, 3, 3, 3, 30.0, 1},
        {2, 2, 3, 4, 30.0, 1}, {4, 4, 3, 2, 30.0, 1}, {3, 3, 2, 3, 30.0, 0}};
    cov_world *w = malloc(sizeof *w);
    int none = 0;
    for (size_t k = 0; k < sizeof W / sizeof W[0]; k++) {
        if (W[k].n > COV_MAX_DRONES)
            continue;
        uint8_t foi[COV_MAX_X * COV_MAX_Y] = {0};
        for (int c = 0; c < W[k].nx * W[k].ny; c++)
            foi[c] = W[k].full ? 1 : (uint8_t)(c % 5 == 1 || c == 17 || c == 18);
        assert_int_equal(cov_world_init(w, W[k].nx, W[k].ny, W[k].nz, W[k].n, W[k].fov, foi, 50),
                         COV_OK);
        uint64_t n = cov_oracle_states(w, 40000000ull);
        int16_t *a = malloc(n * sizeof *a);
        assert_non_null(a);
        const int sa = cov_oracle_table(w, a, n);
        cov_optimal o;
        cov_error e;
        assert_int_equal(cov_optimal_init(&o, w, &e), 0);
        assert_int_equal(o.mode, COV_OPTIMAL_TABLE);
        assert_int_equal(o.bound, 0);
        assert_int_equal(o.status, sa);
        none += sa == COV_ORACLE_NO_SUCCESS;
        assert_int_equal(o.nstates, n);
        if (sa >= 0) {
            assert_memory_equal(a, o.dist, n * sizeof *a);
            for (uint64_t c = 0; c < n; c += 7) {
                cov_state s;
                cov_state_decode(w, (uint32_t)c, &s);
                if (cov_state_invalid(w, &s))
                    continue;
                int ex = -1;
                const int v = cov_optimal_get(&o, &s, &ex);
                assert_int_equal(ex, 1);
                assert_int_equal(v, a[c] >= 0 ? a[c] : COV_ORACLE_UNREACHABLE);
            }
        }
        cov_optimal_free(&o);
        free(a);
    }
    assert_true(none >= 1);
    free(w);
}

/* Small worlds for the search: random grids, fields and cameras, 1 to 3
 * drones (4 on 8 cells), crowded ones where drones block each other. */
static int search_world(cov_world *w, int k)
{
    static const struct { int nx, ny, nz, n; double fov; } F[] = {
        {7, 7, 4, 2, 30.0}, {7, 7, 4, 2, 45.0}, {2, 2, 2, 3, 30.0}, {3, 1, 3, 3, 30.0},
        {2, 2, 3, 3, 45.0}, {4, 3, 3, 3, 30.0}, {2, 2, 3, 4, 30.0}, {5, 4, 3, 3, 45.0}};
    static const double fovs[3] = {30.0, 45.0, 60.0};
    cov_rng r;
    cov_rng_seed(&r, 77u + (uint64_t)k, 5);
    int nx, ny, nz, n;
    double fov;
    if (k < (int)(sizeof F / sizeof F[0])) {
        nx = F[k].nx, ny = F[k].ny, nz = F[k].nz, n = F[k].n, fov = F[k].fov;
    } else {
        nx = 1 + (int)cov_rng_below(&r, 5);
        ny = 1 + (int)cov_rng_below(&r, 5);
        nz = 2 + (int)cov_rng_below(&r, 3);
        n = 1 + (int)cov_rng_below(&r, 3);
        fov = fovs[cov_rng_below(&r, 3)];
    }
    if (n > COV_MAX_DRONES || n > nx * ny * (nz - 1))
        return 0;
    uint8_t foi[COV_MAX_X * COV_MAX_Y] = {0};
    const int dens = 15 + (int)cov_rng_below(&r, 50);
    int any = 0;
    for (int c = 0; c < nx * ny; c++)
        any |= foi[c] = (int)cov_rng_below(&r, 100) < dens;
    if (!any)
        foi[0] = 1;
    assert_int_equal(cov_world_init(w, nx, ny, nz, n, fov, foi, 50), COV_OK);
    return 1;
}

/* The search per start (A* one drone's move at a time) equals the exact
 * table from every state of many small worlds (and the sim core's BFS from
 * random starts of each), with the goal bound and
 * with the cell bound alone as heuristic; every heuristic is admissible
 * and the goal bound is at least the cell bound; with a budget of one
 * expansion a value said to be exact is, and one said to be a bound is
 * one. */
static void test_oracle_search_exact(void **st)
{
    (void)st;
    cov_world *w = malloc(sizeof *w);
    cov_lb *lb = malloc(sizeof *lb);
    uint32_t *sets = malloc(4096 * COV_MAX_DRONES * sizeof *sets);
    assert_true(w && lb && sets);
    long checked = 0, cut = 0, cut_exact = 0, worlds = 0, bfs_checked = 0;
    for (int k = 0; k < 40; k++) {
        if (!search_world(w, k))
            continue;
        const uint64_t n = cov_oracle_states(w, 1u << 20);
        if (!n)
            continue;
        int16_t *d = malloc(n * sizeof *d);
        const uint64_t P = (uint64_t)w->nx * (uint64_t)w->ny * (uint64_t)(w->nz - 1);
        uint64_t *ws = malloc(COV_ORACLE_BW_WORDS(n, P, w->n) * sizeof *ws);
        assert_true(d && ws);
        const int top = cov_oracle_table_bw(w, d, n, ws);
        free(ws);
        int64_t nsets;
        const int rc = cov_success_sets(w, sets, 4096, 100000000, &nsets);
        assert_int_equal(rc, top >= 0 ? COV_SETS_ALL : COV_SETS_NONE);
        if (top < 0) {
            free(d);
            continue;
        }
        worlds++;
        cov_lb_init(lb, w);
        cov_search full, plain, tiny;
        cov_error e;
        assert_int_equal(cov_search_init(&full, w, lb, sets, nsets, 1000000, &e), 0);
        assert_int_equal(cov_search_init(&plain, w, lb, NULL, 0, 1000000, &e), 0);
        assert_int_equal(cov_search_init(&tiny, w, lb, sets, nsets, 1, &e), 0);
        /* every state, or a stride through the larger spaces */
        const uint64_t stride = n / 3000 + 1;
        for (uint64_t c = 0; c < n; c += stride) {
            cov_state s;
            cov_state_decode(w, (uint32_t)c, &s);
            if (cov_state_invalid(w, &s))
                continue;
            const int want = d[c] >= 0 ? d[c] : COV_ORACLE_UNREACHABLE;
            int ex;
            assert_int_equal(cov_search_run(&full, &s, &ex), want);
            assert_int_equal(ex, 1);
            if (c % (7 * stride) == 0) { /* the weak heuristic expands more */
                assert_int_equal(cov_search_run(&plain, &s, &ex), want);
                assert_int_equal(ex, 1);
            }
            if (d[c] >= 0) {
                const int hc = cov_lb_eval(lb, s.p, 0);
                const int hg = cov_goal_bound(w, sets, nsets, s.p, 0);
                assert_true(hc <= d[c]);
                assert_true(hg <= d[c]);
                assert_true(hc <= hg);
                const int v = cov_search_run(&tiny, &s, &ex);
                if (ex) {
                    assert_int_equal(v, d[c]);
                    cut_exact++;
                } else {
                    assert_true(v >= hg && v <= d[c]);
                    cut++;
                }
            }
            checked++;
        }
        /* and against the sim core's BFS directly, from random starts */
        uint32_t *queue = malloc(n * sizeof *queue);
        uint64_t *seen = malloc(((n + 63) / 64) * sizeof *seen);
        assert_true(queue && seen);
        cov_rng r;
        cov_rng_seed(&r, 31u + (uint64_t)k, COV_STREAM_STARTS);
        for (int t = 0; t < 10; t++) {
            cov_state s;
            if (cov_reset(w, &s, &r) < 0)
                break;
            int ex;
            assert_int_equal(cov_search_run(&full, &s, &ex), cov_oracle_bfs(w, &s, queue, seen, n));
            assert_int_equal(ex, 1);
            bfs_checked++;
        }
        free(queue);
        free(seen);
        cov_search_free(&full);
        cov_search_free(&plain);
        cov_search_free(&tiny);
        free(d);
    }
    assert_true(worlds >= 10);
    assert_true(checked > 10000);
    assert_true(bfs_checked >= 100);
    assert_true(cut > 0 && cut_exact > 0); /* the budget of 1 cut some searches, not all */
    free(sets);
    free(lb);
    free(w);
}

/* The mode each world gets: a table where the states fit, the search where
 * the success sets are few (4 drones on 6x6x3: every start exact), the
 * bound where they are not (3 drones on 16x16x8, a field one drone sees:
 * the others anywhere). */
static void test_oracle_modes(void **st)
{
    (void)st;
    cov_error e;
    cov_phases P;
    load("exp1-baseline", "2", NULL);
    assert_int_equal(cov_phases_init(&P, &C, 1, &e), 0);
    assert_int_equal(P.opt[0].mode, COV_OPTIMAL_TABLE);
    assert_int_equal(cov_optimal_mode_of(P.world[0]), COV_OPTIMAL_TABLE);
    cov_phases_fini(&P);
#if COV_MAX_DRONES >= 4 && COV_MAX_X >= 16 && COV_MAX_Y >= 16 && COV_MAX_Z >= 8
    load_kv("exp7-four-drones", (const char *const[]){"experiment.episodes", "2", NULL});
    assert_int_equal(cov_phases_init(&P, &C, 1, &e), 0);
    cov_optimal *o = &P.opt[0];
    assert_int_equal(o->mode, COV_OPTIMAL_SEARCH);
    assert_int_equal(cov_optimal_mode_of(P.world[0]), COV_OPTIMAL_SEARCH);
    assert_int_equal(o->bound, 1);
    assert_true(o->nsets == 1); /* foi-full4: one tiling by four 3x3 footprints */
    cov_rng r;
    cov_rng_seed(&r, 9, COV_STREAM_STARTS);
    for (int k = 0; k < 300; k++) {
        cov_state s;
        cov_reset(P.world[0], &s, &r);
        int ex;
        const int v = cov_optimal_get(o, &s, &ex);
        assert_int_equal(ex, 1);
        /* at least the bound of before (the least over the success states
         * of the largest L1 distance of a drone) */
        assert_true(v >= cov_goal_bound(P.world[0], o->sets, o->nsets, s.p, 0));
        assert_true(o->search.expanded <= COV_OPTIMAL_EXPANSIONS);
    }
    cov_phases_fini(&P);
    /* 3 drones on 16 x 16 x 8 and foi-0 (2 drones cover it) */
    load_kv("exp1-baseline", (const char *const[]){"experiment.episodes", "2", "world.drones",
                                                   "3", "world.size_x", "16", "world.size_y",
                                                   "16", "world.size_z", "8", NULL});
    assert_int_equal(cov_phases_init(&P, &C, 1, &e), 0);
    o = &P.opt[0];
    assert_int_equal(o->mode, COV_OPTIMAL_BOUND);
    assert_int_equal(o->sets_status, COV_SETS_MORE);
    assert_int_equal(o->status, 0);
    cov_rng_seed(&r, 9, COV_STREAM_STARTS);
    for (int k = 0; k < 300; k++) {
        cov_state s;
        cov_reset(P.world[0], &s, &r);
        int ex;
        const int v = cov_optimal_get(o, &s, &ex);
        assert_int_equal(ex, 0);
        const int h = cov_lb_eval(o->lb, s.p, 0);
        assert_int_equal(v, h > 1 ? h : 1); /* not a success: one step at least */
    }
    cov_phases_fini(&P);
#endif
}

/* The oracle's table cache: a table read back equals the one computed, a
 * damaged cache file is computed again and replaced, a foreign file of
 * the cache's name is left alone. */
static void test_oracle_cache_file(void **st)
{
    (void)st;
    static uint8_t foi[4 * 4];
    for (int k = 0; k < 16; k++)
        foi[k] = 1;
    cov_world *w = malloc(sizeof *w);
    assert_int_equal(cov_world_init(w, 4, 4, 3, 3, 30.0, foi, 100), COV_OK);
    char cdir[600];
    snprintf(cdir, sizeof cdir, "%s/ocache", dir);
    assert_int_equal(mkdir(cdir, 0755), 0);
    cov_optimal fresh, a, b;
    cov_error e;
    int got = -1;
    assert_int_equal(cov_optimal_init(&fresh, w, &e), 0);
    assert_non_null(fresh.dist);
    assert_int_equal(cov_optimal_init_cached(&a, w, cdir, &got, &e), 0);
    assert_int_equal(got, 0);
    assert_int_equal(cov_optimal_init_cached(&b, w, cdir, &got, &e), 0);
    assert_int_equal(got, 1);
    assert_int_equal(a.status, fresh.status);
    assert_int_equal(b.status, fresh.status);
    assert_memory_equal(b.dist, fresh.dist, fresh.nstates * sizeof *fresh.dist);
    cov_optimal_free(&a);
    cov_optimal_free(&b);
    /* the file: one in the folder */
    char cmd[800], name[700] = "";
    snprintf(cmd, sizeof cmd, "ls '%s'", cdir);
    FILE *ls = popen(cmd, "r");
    assert_non_null(ls);
    assert_non_null(fgets(name, sizeof name, ls));
    name[strcspn(name, "\n")] = '\0';
    assert_null(fgets(cmd, sizeof cmd, ls));
    pclose(ls);
    assert_non_null(strstr(name, "oracle-"));
    char path[1400];
    snprintf(path, sizeof path, "%s/%s", cdir, name);
    unsigned char *d;
    long n = file_bytes(path, &d);
    /* a flipped distance: the CRC fails, the table is computed and replaced */
    d[n / 2] ^= 1;
    write_bytes(path, d, n);
    assert_int_equal(cov_optimal_init_cached(&a, w, cdir, &got, &e), 0);
    assert_int_equal(got, 0);
    assert_memory_equal(a.dist, fresh.dist, fresh.nstates * sizeof *fresh.dist);
    cov_optimal_free(&a);
    assert_int_equal(cov_optimal_init_cached(&a, w, cdir, &got, &e), 0);
    assert_int_equal(got, 1);
    cov_optimal_free(&a);
    /* a file not ours under that name: used for nothing, left as it was */
    write_bytes(path, (const unsigned char *)"my notes\n", 9);
    assert_int_equal(cov_optimal_init_cached(&a, w, cdir, &got, &e), 0);
    assert_int_equal(got, 0);
    assert_memory_equal(a.dist, fresh.dist, fresh.nstates * sizeof *fresh.dist);
    cov_optimal_free(&a);
    unsigned char *keep;
    assert_int_equal(file_bytes(path, &keep), 9);
    assert_memory_equal(keep, "my notes\n", 9);
    free(keep);
    free(d);
    cov_optimal_free(&fresh);
    free(w);
}

/* covtrain with 3 drones on 7x7x4 keeps the oracle's table next to its runs
 * (the out folder's parent): the second run reads it and logs the same
 * bytes. */
static void test_oracle_cache_runs(void **st)
{
    (void)st;
#if !COV_IMPROVED_MAX || COV_MAX_DRONES < 3
    skip();
#endif
    load_kv("exp6-three-drones", (const char *const[]){"experiment.episodes", "3",
                                                       "world.max_steps", "40",
                                                       "evaluation.starts", "4",
                                                       "world.size_x", "7", "world.size_y", "7",
                                                       "world.size_z", "4", NULL});
    char runs[600];
    snprintf(runs, sizeof runs, "%s/runs3", dir);
    assert_int_equal(mkdir(runs, 0755), 0);
    cov_train_result r1, r2;
    train(sub("runs3/seed-01"), NULL, &r1);
    train(sub("runs3/seed-02"), NULL, &r2);
    assert_int_equal(r1.oracle_cached, 0);
    assert_int_equal(r2.oracle_cached, 1);
    char la[700], lb[700];
    snprintf(la, sizeof la, "%s/seed-01/log.lcm", runs);
    snprintf(lb, sizeof lb, "%s/seed-02/log.lcm", runs);
    assert_same_file(la, lb);
}

/* A configuration built by hand past the file's bounds: the trainer stops
 * with a clear error at the first non-finite TD error, never writes NaN. */
static void test_divergence_is_an_error(void **st)
{
    (void)st;
    load("exp1-baseline", "5", "shaped");
    C.shaping = 1e308;
    cov_train_opts o;
    memset(&o, 0, sizeof o);
    o.out_dir = sub("diverged");
    o.quiet = 1;
    cov_error e = {{0}, 0};
    cov_train_result r;
    assert_int_equal(cov_train(&C, &o, &r, &e), -1);
    if (!strstr(e.msg, "not finite"))
        fail_msg("message '%s'", e.msg);
}

static void test_refuses_to_overwrite(void **st)
{
    (void)st;
    cov_train_result r;
    load("exp1-baseline", "5", NULL);
    train(sub("keep"), NULL, &r);
    char p[600];
    snprintf(p, sizeof p, "%s/keep/log.lcm", dir);
    unsigned char *before;
    long nb = file_bytes(p, &before);
    cov_train_opts o;
    memset(&o, 0, sizeof o);
    o.out_dir = sub("keep");
    o.quiet = 1;
    cov_error e;
    assert_int_equal(cov_train(&C, &o, &r, &e), -1);
    assert_non_null(strstr(e.msg, "exists"));
    unsigned char *after;
    long na = file_bytes(p, &after);
    assert_int_equal(na, nb);
    assert_memory_equal(before, after, (size_t)na);
    free(before);
    free(after);
}

static void test_convergence_metric(void **st)
{
    (void)st;
    double v[200];
    for (int k = 0; k < 200; k++)
        v[k] = k < 100 ? 20.0 : 1.0;
    /* window 50: the median drops to 1 once 26 of the last 50 are 1: e = 125 */
    assert_int_equal(cov_convergence(v, 0, 200, 50, 5.0), 125);
    assert_int_equal(cov_convergence(v, 100, 200, 50, 5.0), 100);
    v[199] = 30.0; /* one late spike does not move a median */
    assert_int_equal(cov_convergence(v, 0, 200, 50, 5.0), 125);
    for (int k = 150; k < 200; k++)
        v[k] = 9.0; /* relapse: never converged at 5 */
    assert_int_equal(cov_convergence(v, 0, 200, 50, 5.0), -1);
    assert_int_equal(cov_convergence(v, 0, 200, 50, 10.0), 125); /* medians 20, 10.5 before */
    for (int k = 0; k < 10; k++)
        v[k] = NAN;
    assert_true(isnan(cov_rolling_median(v, 0, 5, 50)));
    assert_true(cov_rolling_median(v, 0, 12, 50) == 20.0);
}

/* An episode that did not reach the goal counts against convergence: with
 * max_steps = 1 no episode can succeed, and the summary once reported
 * convergence at episode 0. */
static void test_failed_episodes_do_not_converge(void **st)
{
    (void)st;
    char path[512];
    snprintf(path, sizeof path, "%s/experiments/exp1-baseline.ini", COV_SOURCE_DIR);
    cov_overrides o = {0};
    cov_error e;
    assert_int_equal(cov_overrides_add(&o, "experiment.episodes", "80", &e), 0);
    assert_int_equal(cov_overrides_add(&o, "world.max_steps", "1", &e), 0);
    if (cov_config_load(&C, path, &o, &e))
        fail_msg("%s", e.msg);
    cov_train_result r;
    train(sub("cut"), NULL, &r);
    assert_int_equal(r.conv3, -1);
    assert_int_equal(r.conv5, -1);
    assert_int_equal(r.lp_failures, 0);
    double v[60];
    for (int k = 0; k < 60; k++)
        v[k] = k % 3 ? INFINITY : 1.0; /* two in three failed */
    assert_int_equal(cov_convergence(v, 0, 60, 50, 3.0), -1);
}

/* method = improved through the trainer: runs, a replica check passes, and
 * --check-replicas (every drone's agent) gives the same log as drone 0
 * alone. */
/* The run counts its episodes whose optimum is exact and those whose
 * optimum is a lower bound, and summary.txt says so: the paper's table
 * (nothing said, as before), 4 drones by the search (every one exact), 3
 * drones on 16x16x8 by the bound (every one a bound). */
static void test_optimal_kinds_counted(void **st)
{
    (void)st;
    cov_train_result r;
    load("exp1-baseline", "6", NULL);
    train(sub("two"), NULL, &r);
    assert_int_equal(r.oracle_tables, 1);
    assert_int_equal(r.optimal_exact, 6);
    assert_int_equal(r.optimal_bounds, 0);
#if !COV_IMPROVED_MAX || COV_MAX_DRONES < 4 || COV_MAX_X < 16 || COV_MAX_Y < 16 || COV_MAX_Z < 8
    skip();
#endif
    load_kv("exp9-four-heldout", (const char *const[]){"experiment.episodes", "3",
                                                       "world.max_steps", "50",
                                                       "evaluation.starts", "3", NULL});
    train(sub("four"), NULL, &r);
    assert_int_equal(r.oracle_tables, 0);
    assert_int_equal(r.optimal_exact, 3);
    assert_int_equal(r.optimal_bounds, 0);
    load_kv("exp6-three-drones",
            (const char *const[]){"experiment.episodes", "4", "world.max_steps", "30",
                                  "evaluation.starts", "3", "world.size_x", "16", "world.size_y",
                                  "16", "world.size_z", "8", "world.field",
                                  COV_SOURCE_DIR "/experiments/fields/foi-0.csv", NULL});
    train(sub("bounded"), NULL, &r);
    assert_int_equal(r.oracle_tables, 0);
    assert_int_equal(r.optimal_exact, 0);
    assert_int_equal(r.optimal_bounds, 4);
    /* what summary.txt writes of them */
    char text[256];
    FILE *f = fmemopen(text, sizeof text, "w");
    cov_optimal_summary(f, 0, 0, 4);
    fclose(f);
    assert_string_equal(text, "optimal: lower_bound\noptimal_lower_bounds: 4\n");
    f = fmemopen(text, sizeof text, "w");
    cov_optimal_summary(f, 0, 3, 0);
    fclose(f);
    assert_string_equal(text, "optimal: exact\noptimal_lower_bounds: 0\n");
    f = fmemopen(text, sizeof text, "w");
    cov_optimal_summary(f, 0, 3, 2);
    fclose(f);
    assert_string_equal(text, "optimal: mixed\noptimal_lower_bounds: 2\n");
    f = fmemopen(text, sizeof text, "w");
    fputs("-", f);
    cov_optimal_summary(f, 1, 5, 0);
    fclose(f);
    assert_string_equal(text, "-");
}

static void test_improved_check_replicas(void **st)
{
    (void)st;
#if !COV_IMPROVED_MAX
    skip(); /* theta sized for the paper's method only */
#endif
    char path[512];
    snprintf(path, sizeof path, "%s/experiments/exp1-baseline.ini", COV_SOURCE_DIR);
    cov_overrides o = {0};
    cov_error e;
    assert_int_equal(cov_overrides_add(&o, "experiment.episodes", "60", &e), 0);
    assert_int_equal(cov_overrides_add(&o, "learning.method", "improved", &e), 0);
    if (cov_config_load(&C, path, &o, &e))
        fail_msg("%s", e.msg);
    assert_int_equal(C.method, COV_METHOD_IMPROVED);
    cov_train_result r1, r2;
    train(sub("imp1"), NULL, &r1);
    cov_train_opts to;
    memset(&to, 0, sizeof to);
    to.out_dir = sub("imp2");
    to.force = 1;
    to.quiet = 1;
    to.check_replicas = 1;
    if (cov_train(&C, &to, &r2, &e))
        fail_msg("%s", e.msg);
    assert_same_file(sub("imp1/log.lcm"), sub("imp2/log.lcm"));
    assert_same_file(sub("imp1/theta.ckpt"), sub("imp2/theta.ckpt"));
}

/* [change] drones: experiment 11 (2 -> 3) and 12 (3 -> 2) shortened, the
 * change at episode 60 of 120. The log's episodes carry each phase's team;
 * a run resumed before, at or after the change, and one that runs every
 * drone's agent, end with the uninterrupted run's checkpoint (and the same
 * log); a checkpoint whose team is not the configuration's at its episode
 * is refused, naming both. */
static void load_team(const char *exp, const char *episodes, const char *change)
{
    load_kv(exp, (const char *const[]){"experiment.episodes", episodes, "change.episode", change,
                                       "evaluation.every", "20", NULL});
}

static void test_team_change_resume(void **st)
{
    (void)st;
#if !COV_IMPROVED_MAX
    skip(); /* theta sized for the paper's method only */
#endif
    static const char *exps[2] = {"exp11-join", "exp12-loss"};
    static const int before[2] = {2, 3}, after[2] = {3, 2};
    for (int x = 0; x < 2; x++) {
        cov_train_result r;
        char full[512], part[768], ck[800], a[800], b[800];
        load_team(exps[x], "120", "60");
        assert_true(cov_config_team_changes(&C));
        snprintf(full, sizeof full, "%s", sub(exps[x]));
        train(full, NULL, &r);
        /* each episode's team, as the log has it */
        snprintf(a, sizeof a, "%s/log.lcm", full);
        lcm_eventlog_t *l = lcm_eventlog_create(a, "r");
        assert_non_null(l);
        lcm_eventlog_event_t *ev;
        int seen = 0;
        while ((ev = lcm_eventlog_read_next_event(l)) != NULL) {
            if (!strcmp(ev->channel, "COV_EPISODE")) {
                cov_episode_t m;
                assert_true(cov_episode_t_decode(ev->data, 0, ev->datalen, &m) > 0);
                assert_int_equal(m.n_drones, m.episode < 60 ? before[x] : after[x]);
                assert_int_equal(m.phase, m.episode >= 60);
                seen++;
                cov_episode_t_decode_cleanup(&m);
            }
            lcm_eventlog_free_event(ev);
        }
        lcm_eventlog_destroy(l);
        assert_int_equal(seen, 120);
        snprintf(a, sizeof a, "%s/theta.ckpt", full);
        static const char *stops[3] = {"40", "60", "80"};
        for (int k = 0; k < 3; k++) {
            load_team(exps[x], stops[k], "60");
            snprintf(part, sizeof part, "%s-part%s", full, stops[k]);
            train(part, NULL, &r);
            load_team(exps[x], "120", "60");
            snprintf(ck, sizeof ck, "%s/theta.ckpt", part);
            train(part, ck, &r); /* in place: the log joined too */
            assert_int_equal(r.resumed_at, atoi(stops[k]));
            snprintf(b, sizeof b, "%s/theta.ckpt", part);
            assert_same_file(a, b);
        }
        /* every drone's agent run: the same bytes */
        cov_train_opts to;
        memset(&to, 0, sizeof to);
        snprintf(part, sizeof part, "%s-replicas", full);
        to.out_dir = part;
        to.force = 1;
        to.quiet = 1;
        to.check_replicas = 1;
        cov_error e;
        if (cov_train(&C, &to, &r, &e))
            fail_msg("%s", e.msg);
        snprintf(b, sizeof b, "%s/theta.ckpt", part);
        assert_same_file(a, b);
        char la[800], lb[800];
        snprintf(la, sizeof la, "%s/log.lcm", full);
        snprintf(lb, sizeof lb, "%s/log.lcm", part);
        assert_same_file(la, lb);
        /* the checkpoint after 40 episodes holds the old team: with the
         * change moved to 30 its team would be the new one */
        load_team(exps[x], "40", "60");
        snprintf(part, sizeof part, "%s-again40", full);
        train(part, NULL, &r);
        load_team(exps[x], "120", "30");
        snprintf(ck, sizeof ck, "%s/theta.ckpt", part);
        expect_resume_error(ck, "drones from episode 40");
    }
}

/* cov_layout_of and the lines it feeds (host/learn/agents.c): nothing for
 * the paper's method; for 16 drones on 32 x 32 x 4 with method = improved,
 * whose finest pairs' tables do not fit COV_IMP_PCELL_MAX, the tilings and
 * the ones left out, in the summary and in the note on stderr. */
static void test_layout_lines(void **st)
{
    (void)st;
    cov_agent_layout L;
    char text[1024];
    load("exp1-baseline", "2", NULL);
    cov_layout_of(&C, &L);
    assert_int_equal(L.tilings, 0);
    assert_int_equal(L.pair_dropped, 0);
    FILE *f = fmemopen(text, sizeof text, "w");
    fputs("-", f);
    cov_layout_summary(f, &L);
    fclose(f);
    assert_string_equal(text, "-");

    load_kv("exp1-baseline",
            (const char *const[]){"experiment.episodes", "2", "world.size_x", "32",
                                  "world.size_y", "32", "world.size_z", "4", "world.drones", "16",
                                  "world.fov_deg", "45", "world.field",
                                  COV_SOURCE_DIR "/experiments/fields/rand16-32x32x4.csv",
                                  "learning.method", "improved", "improved.tiles", "3", NULL});
    cov_layout_of(&C, &L);
    assert_true(L.tilings > 1);
    assert_true(L.pair_dropped > 0 && L.pair_dropped < L.tilings);
    assert_int_equal(L.pair_kept[0], 0); /* the cells' own level: 1024^2 pairs of cells */
    assert_int_equal(L.far_pair_cells, 1);
    f = fmemopen(text, sizeof text, "w");
    cov_layout_summary(f, &L);
    fclose(f);
    char want[sizeof C.path + 256];
    snprintf(want, sizeof want, "improved_tilings: %d\nimproved_pair_cells_kept: %d of %d\n"
             "improved_pair_cells_left_out: 1 x 1 (%llu entries),", L.tilings,
             L.tilings - L.pair_dropped, L.tilings, (unsigned long long)L.pair_entries[0]);
    assert_memory_equal(text, want, strlen(want));
    assert_non_null(strstr(text, "; over COV_IMP_PCELL_MAX = "));
    assert_non_null(strstr(text, "\nimproved_pair_cells_reach: +-"));
    /* the note, on stderr */
    fflush(stderr);
    const int saved = dup(2);
    FILE *g = fopen(sub("note.txt"), "w+");
    assert_non_null(g);
    assert_int_not_equal(saved, -1);
    assert_int_equal(dup2(fileno(g), 2), 2);
    cov_layout_note("covtrain", &C, &L);
    fflush(stderr);
    assert_int_equal(dup2(saved, 2), 2);
    close(saved);
    rewind(g);
    const size_t n = fread(text, 1, sizeof text - 1, g);
    text[n] = '\0';
    fclose(g);
    snprintf(want, sizeof want, "covtrain: note: %s: the pairs' joint-cell tables of %d of %d "
             "tilings do not fit", C.path, L.pair_dropped, L.tilings);
    assert_memory_equal(text, want, strlen(want));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_bit_identical),
        cmocka_unit_test(test_greedy_cycles_skipped_exactly),
        cmocka_unit_test(test_improved_flags_refused),
        cmocka_unit_test(test_resume_equals_uninterrupted),
        cmocka_unit_test(test_resume_in_place_joins_the_log),
        cmocka_unit_test(test_improved_resume_equals_uninterrupted),
        cmocka_unit_test(test_team_change_resume),
        cmocka_unit_test(test_shaped_reward_runs_lp),
        cmocka_unit_test(test_log_contents),
        cmocka_unit_test(test_bad_checkpoints),
        cmocka_unit_test(test_checkpoint_method),
        cmocka_unit_test(test_oracle_table_mode),
        cmocka_unit_test(test_oracle_search_exact),
        cmocka_unit_test(test_oracle_modes),
        cmocka_unit_test(test_oracle_cache_file),
        cmocka_unit_test(test_oracle_cache_runs),
        cmocka_unit_test(test_divergence_is_an_error),
        cmocka_unit_test(test_refuses_to_overwrite),
        cmocka_unit_test(test_convergence_metric),
        cmocka_unit_test(test_failed_episodes_do_not_converge),
        cmocka_unit_test(test_improved_check_replicas),
        cmocka_unit_test(test_optimal_kinds_counted),
        cmocka_unit_test(test_layout_lines),
    };
    return cmocka_run_group_tests_name("train", tests, setup, teardown);
}

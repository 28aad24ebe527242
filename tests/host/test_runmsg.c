#define _POSIX_C_SOURCE 200809L
/* The run message (COV_RUN): the configuration remembers its overrides, its
 * INI text loads back to the same configuration, and the encoded cov.run_t
 * carries the worlds the simulator core builds, with a valid CRC, the same
 * bytes every time. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <cmocka.h>

#include "cov/ckpt.h"
#include "cov/config.h"
#include "cov/learn.h"
#include "cov_episode_t.h"
#include "cov_run_t.h"
#include "cov/ce.h"

static char dir[256];
static cov_config C, C2;

static int setup(void **st)
{
    (void)st;
    snprintf(dir, sizeof dir, "/tmp/covtest-runmsg-XXXXXX");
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

static const char *experiment(const char *name)
{
    static char p[4][512];
    static int k;
    char *s = p[k++ % 4];
    snprintf(s, 512, "%s/experiments/%s.ini", COV_SOURCE_DIR, name);
    return s;
}

static void load(cov_config *c, const char *path, const cov_overrides *o)
{
    cov_error e = {{0}, 0};
    if (cov_config_load(c, path, o, &e))
        fail_msg("%s", e.msg);
}

/* A sink that keeps the one message it is given. */
typedef struct capture {
    int n;
    char channel[32];
    int64_t utime;
    unsigned char data[COV_RUN_MAX_BYTES];
    int len;
} capture;

static int capture_sink(void *ctx, const char *channel, int64_t utime, const void *data,
                        int len, cov_error *e)
{
    (void)e;
    capture *k = ctx;
    k->n++;
    snprintf(k->channel, sizeof k->channel, "%s", channel);
    k->utime = utime;
    assert_true(len <= (int)sizeof k->data);
    memcpy(k->data, data, (size_t)len);
    k->len = len;
    return 0;
}

static capture cap1, cap2;

static void emit(const cov_config *c, const cov_run_info *ri, capture *k)
{
    memset(k, 0, sizeof *k);
    cov_sink s = {capture_sink, k, 0};
    cov_error e = {{0}, 0};
    if (cov_emit_run(&s, c, ri, &e))
        fail_msg("%s", e.msg);
    assert_int_equal(k->n, 1);
    assert_string_equal(k->channel, "COV_RUN");
    assert_true(k->utime == 0);
}

/* The LP's failures reach COV_EPISODE: of an episode's decisions that ran
 * the LP, those that did not end optimal (an iteration limit, an
 * inaccurate optimum, bad input) are counted apart from the solves. */
static void test_episode_lp_failures(void **st)
{
    (void)st;
    load(&C, experiment("exp1-baseline"), NULL);
    static cov_episodes E;
    cov_error e = {{0}, 0};
    if (cov_episodes_init(&E, &C, &e) || cov_episodes_begin(&E, &e))
        fail_msg("%s", e.msg);
    static const int used[6] = {0, 1, 1, 1, 1, 0};
    static const int status[6] = {COV_LP_OPTIMAL, COV_LP_OPTIMAL, COV_LP_ITERATION_LIMIT,
                                  COV_LP_INACCURATE, COV_LP_BAD_INPUT, COV_LP_OPTIMAL};
    for (int k = 0; k < 6 && !cov_episodes_over(&E); k++)
        cov_episodes_step(&E, 0, used[k], status[k]);
    cov_episode_info info;
    cov_episodes_end(&E, &info);
    assert_true(info.steps >= 5); /* joint action 0 from a random start: no success so soon */
    assert_int_equal(info.lp_solves, 4);
    assert_int_equal(info.lp_failures, 3);
    memset(&cap1, 0, sizeof cap1);
    cov_sink s = {capture_sink, &cap1, 0};
    if (cov_emit_episode(&s, &C, E.w, &info, 0, &e))
        fail_msg("%s", e.msg);
    cov_episode_t m;
    assert_int_equal(cov_episode_t_decode(cap1.data, 0, cap1.len, &m), cap1.len);
    assert_int_equal(m.lp_solves, 4);
    assert_int_equal(m.lp_failures, 3);
    cov_episode_t_decode_cleanup(&m);
    cov_episodes_fini(&E);
}

static void test_overrides_remembered(void **st)
{
    (void)st;
    cov_error e;
    cov_overrides o = {0};
    assert_int_equal(cov_overrides_add(&o, "experiment.seed", "3", &e), 0);
    assert_int_equal(cov_overrides_add(&o, "learning.alpha", "0.2", &e), 0);
    load(&C, experiment("exp2-foi"), &o);
    assert_int_equal(C.overrides.n, 2);
    assert_string_equal(C.overrides.item[0], "experiment.seed=3");
    assert_string_equal(C.overrides.item[1], "learning.alpha=0.2");
    load(&C, experiment("exp2-foi"), NULL);
    assert_int_equal(C.overrides.n, 0);
}

/* Every value that cov_config_load sets, compared. */
static void same_config(const cov_config *a, const cov_config *b)
{
    assert_string_equal(a->name, b->name);
    assert_int_equal(a->episodes, b->episodes);
    assert_true(a->seed == b->seed);
    assert_int_equal(a->nx, b->nx);
    assert_int_equal(a->ny, b->ny);
    assert_int_equal(a->nz, b->nz);
    assert_int_equal(a->drones, b->drones);
    assert_int_equal(a->max_steps, b->max_steps);
    assert_int_equal(a->change_episode, b->change_episode);
    for (int p = 0; p < 2; p++) {
        assert_true(a->phase[p].fov_deg == b->phase[p].fov_deg);
        assert_string_equal(a->phase[p].field.path, b->phase[p].field.path);
        assert_string_equal(a->phase[p].field.name, b->phase[p].field.name);
        assert_memory_equal(a->phase[p].field.cell, b->phase[p].field.cell,
                            sizeof a->phase[p].field.cell);
    }
    assert_true(a->gamma == b->gamma && a->alpha == b->alpha);
    assert_true(a->eps_max == b->eps_max && a->eps_min == b->eps_min);
    assert_true(a->eps_decay == b->eps_decay);
    assert_int_equal(a->reward, b->reward);
    assert_true(a->shaping == b->shaping);
    assert_int_equal(a->eval_every, b->eval_every);
    assert_int_equal(a->eval_starts, b->eval_starts);
    assert_int_equal(a->eval_max_steps, b->eval_max_steps);
    assert_true(a->eval_seed == b->eval_seed);
    assert_int_equal(a->method, b->method);
    assert_true(a->imp_alpha == b->imp_alpha);
    assert_true(a->imp_eps_min == b->imp_eps_min);
    assert_true(a->eps_decay_episodes == b->eps_decay_episodes);
    assert_true(a->q_init == b->q_init);
    assert_true(a->lambda == b->lambda);
    assert_true(a->step_cost == b->step_cost);
    assert_int_equal(a->imp_share, b->imp_share);
    assert_int_equal(a->imp_avoid_stay, b->imp_avoid_stay);
    assert_int_equal(a->imp_view, b->imp_view);
}

static void roundtrip(const char *name, const cov_overrides *o)
{
    load(&C, experiment(name), o);
    int len = cov_config_ini(&C, NULL, 0);
    assert_true(len > 0);
    char *text = malloc((size_t)len + 1);
    assert_non_null(text);
    assert_int_equal(cov_config_ini(&C, text, (size_t)len + 1), len);
    assert_int_equal((int)strlen(text), len);
    /* a short buffer gets a terminated prefix and the whole length */
    char small[16];
    assert_int_equal(cov_config_ini(&C, small, sizeof small), len);
    assert_int_equal((int)strlen(small), (int)sizeof small - 1);
    char path[512];
    snprintf(path, sizeof path, "%s/%s-resolved.ini", dir, name);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
    /* the paths in it are absolute here (the experiment was given so) */
    load(&C2, path, NULL);
    same_config(&C, &C2);
    free(text);
}

static void test_ini_roundtrip(void **st)
{
    (void)st;
    cov_error e;
    cov_overrides o = {0};
    assert_int_equal(cov_overrides_add(&o, "learning.alpha", "0.123456789", &e), 0);
    assert_int_equal(cov_overrides_add(&o, "learning.reward", "shaped", &e), 0);
    assert_int_equal(cov_overrides_add(&o, "evaluation.seed", "18446744073709551615", &e), 0);
    roundtrip("exp1-baseline", NULL); /* no change */
    roundtrip("exp2-foi", &o);        /* the field changes */
    roundtrip("exp3-fov", NULL);      /* only the FOV changes */
    roundtrip("exp4-fov-foi2", NULL);
    /* the method and every [improved] key (covrun --resume DIR reads them
     * back from DIR/run.ini) */
    cov_overrides oi = {0};
    assert_int_equal(cov_overrides_add(&oi, "learning.method", "improved", &e), 0);
    assert_int_equal(cov_overrides_add(&oi, "improved.alpha", "0.3", &e), 0);
    assert_int_equal(cov_overrides_add(&oi, "improved.q_init", "0.125", &e), 0);
    assert_int_equal(cov_overrides_add(&oi, "improved.lambda", "0.5", &e), 0);
    assert_int_equal(cov_overrides_add(&oi, "improved.step_cost", "0.001", &e), 0);
    assert_int_equal(cov_overrides_add(&oi, "improved.share", "0", &e), 0);
    assert_int_equal(cov_overrides_add(&oi, "improved.avoid_stay", "0", &e), 0);
    assert_int_equal(cov_overrides_add(&oi, "improved.view", "0", &e), 0);
    roundtrip("exp1-baseline", &oi);
    roundtrip("exp6-three-drones", NULL);
    load(&C, experiment("exp3-fov"), NULL);
    char text[4096];
    cov_config_ini(&C, text, sizeof text);
    assert_non_null(strstr(text, "\nfov_deg = 30\n"));  /* whole numbers as such */
    assert_non_null(strstr(text, "\nfov_deg = 45\n"));
    assert_non_null(strstr(text, "\ngamma = 0.9\n"));    /* shortest exact form */
    assert_non_null(strstr(text, "\nepsilon_decay = 10000\n"));
    load(&C, experiment("exp1-baseline"), NULL);
    cov_config_ini(&C, text, sizeof text);
    assert_null(strstr(text, "[change]"));
}

static void test_run_message(void **st)
{
    (void)st;
    cov_error e;
    cov_overrides o = {0};
    assert_int_equal(cov_overrides_add(&o, "experiment.seed", "18446744073709551615", &e), 0);
    load(&C, experiment("exp5-fov-foi3"), &o);
    emit(&C, NULL, &cap1);
    emit(&C, NULL, &cap2);
    assert_int_equal(cap1.len, cap2.len); /* the same bytes every time */
    assert_memory_equal(cap1.data, cap2.data, (size_t)cap1.len);
    uint32_t crc = cov_crc32(0, cap1.data, (size_t)cap1.len - 4);
    const unsigned char *t = cap1.data + cap1.len - 4;
    assert_true(crc == ((uint32_t)t[0] << 24 | (uint32_t)t[1] << 16 | (uint32_t)t[2] << 8 | t[3]));
    cov_run_t m;
    assert_int_equal(cov_run_t_decode(cap1.data, 0, cap1.len, &m), cap1.len);
    assert_int_equal(m.sender, -1);
    assert_int_equal(m.format, 1);
    assert_string_equal(m.kind, "train");
    assert_string_equal(m.checkpoint, "");
    assert_true((uint64_t)m.seed == UINT64_MAX);
    assert_int_equal(m.n_overrides, 1);
    assert_string_equal(m.overrides[0], "experiment.seed=18446744073709551615");
    assert_string_equal(m.config_path, C.path);
    assert_non_null(strstr(m.config_ini, "seed = 18446744073709551615\n"));
    assert_int_equal(m.nx, C.nx);
    assert_int_equal(m.nz, C.nz);
    assert_int_equal(m.change_episode, 250);
    assert_int_equal(m.n_phases, 2);
    static cov_world w;
    for (int p = 0; p < 2; p++) {
        assert_int_equal(cov_config_world(&C, p, &w, &e), 0);
        assert_true(m.fov_deg[p] == C.phase[p].fov_deg);
        assert_int_equal(m.foi_cells[p], w.foi_cells);
        assert_string_equal(m.field_name[p], C.phase[p].field.name);
        for (int z = 0; z < C.nz; z++)
            assert_int_equal(m.half[p][z], w.half[z]);
        int cells = 0;
        for (int x = 0; x < C.nx; x++)
            for (int y = 0; y < C.ny; y++) {
                assert_int_equal(m.field[p][x][y], C.phase[p].field.cell[x * C.ny + y]);
                cells += m.field[p][x][y];
            }
        assert_int_equal(cells, w.foi_cells);
    }
    assert_true(m.half[0][3] < m.half[1][3]); /* 30 -> 45 degrees widens the footprint */
    cov_run_t_decode_cleanup(&m);

    /* a resumed or greedy run says so */
    cov_run_info ri = {"eval", "some/theta.ckpt", 0, 500, 200, 7};
    emit(&C, &ri, &cap2);
    assert_int_equal(cov_run_t_decode(cap2.data, 0, cap2.len, &m), cap2.len);
    assert_string_equal(m.kind, "eval");
    assert_string_equal(m.checkpoint, "some/theta.ckpt");
    assert_int_equal(m.trained_episodes, 500);
    assert_int_equal(m.eval_episodes, 200);
    assert_true(m.seed == 7);
    cov_run_t_decode_cleanup(&m);

    /* no change: one phase */
    load(&C, experiment("exp1-baseline"), NULL);
    emit(&C, NULL, &cap1);
    assert_int_equal(cov_run_t_decode(cap1.data, 0, cap1.len, &m), cap1.len);
    assert_int_equal(m.n_phases, 1);
    assert_int_equal(m.change_episode, -1);
    cov_run_t_decode_cleanup(&m);
}

static void test_control_characters_refused(void **st)
{
    (void)st;
    cov_error e = {{0}, 0};
    cov_overrides o = {0};
    assert_int_equal(cov_overrides_add(&o, "experiment.name", "two\nlines", &e), 0);
    load(&C, experiment("exp1-baseline"), &o);
    memset(&cap1, 0, sizeof cap1);
    cov_sink s = {capture_sink, &cap1, 0};
    assert_int_equal(cov_emit_run(&s, &C, NULL, &e), -1);
    assert_int_equal(cap1.n, 0);
    assert_non_null(strstr(e.msg, C.path));
    assert_non_null(strstr(e.msg, "control character"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_overrides_remembered),
        cmocka_unit_test(test_ini_roundtrip),
        cmocka_unit_test(test_run_message),
        cmocka_unit_test(test_episode_lp_failures),
        cmocka_unit_test(test_control_characters_refused),
    };
    return cmocka_run_group_tests_name("runmsg", tests, setup, teardown);
}

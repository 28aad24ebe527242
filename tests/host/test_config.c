#define _POSIX_C_SOURCE 200809L
/* Configuration and field files: good files load; every bad input gives one
 * message naming the file, line and key. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <cmocka.h>

#include "cov/config.h"

static char dir[256];
static cov_config C;

static const char *write_file(const char *name, const char *text)
{
    static char path[8][512];
    static int k;
    char *p = path[k++ % 8];
    snprintf(p, 512, "%s/%s", dir, name);
    FILE *f = fopen(p, "w");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
    return p;
}

static const char *FOI0 =
    "0,0,0,0,0,0,0\n0,0,1,0,0,0,0\n0,0,1,1,1,1,0\n0,0,1,1,1,1,0\n"
    "0,0,0,0,0,1,0\n0,0,0,0,0,0,0\n0,0,0,0,0,0,0\n";

static const char *WORLD =
    "[world]\nsize_x = 7\nsize_y = 7\nsize_z = 4\ndrones = 2\nfov_deg = 30\n"
    "field = f.csv\n";

static int setup(void **st)
{
    (void)st;
    snprintf(dir, sizeof dir, "/tmp/covtest-config-XXXXXX");
    assert_non_null(mkdtemp(dir));
    write_file("f.csv", FOI0);
    return 0;
}

static int teardown(void **st)
{
    (void)st;
    char cmd[512];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    return system(cmd);
}

/* Loads text as a config; expects failure with every needle in the message. */
static void expect_error(const char *text, const cov_overrides *o, const char *n1,
                         const char *n2, const char *n3)
{
    const char *p = write_file("bad.ini", text);
    cov_error e = {{0}, 0};
    int rc = cov_config_load(&C, p, o, &e);
    if (rc == 0)
        fail_msg("expected an error for:\n%s", text);
    const char *needles[3] = {n1, n2, n3};
    for (int i = 0; i < 3; i++) {
        if (needles[i] && !strstr(e.msg, needles[i]))
            fail_msg("message '%s' lacks '%s'", e.msg, needles[i]);
    }
}

static char buf[4096];
static const char *cat(const char *a, const char *b)
{
    snprintf(buf, sizeof buf, "%s%s", a, b);
    return buf;
}

static void test_good_config(void **st)
{
    (void)st;
    const char *p = write_file("good.ini",
        "# comment\n[experiment]\nname = demo\nepisodes = 40\nseed = 7\n"
        "[world]\nsize_x = 7\nsize_y = 7\nsize_z = 4\ndrones = 2\nfov_deg = 30\n"
        "field = f.csv\n[change]\nepisode = 20\nfov_deg = 45\n"
        "[learning]\nreward = shaped\nalpha = 0.2 ; inline comment\n");
    cov_error e;
    cov_overrides o = {0};
    assert_int_equal(cov_overrides_add(&o, "experiment.seed", "9", &e), 0);
    assert_int_equal(cov_config_load(&C, p, &o, &e), 0);
    assert_string_equal(C.name, "demo");
    assert_int_equal(C.episodes, 40);
    assert_int_equal(C.seed, 9);
    assert_int_equal(C.nx, 7);
    assert_int_equal(C.change_episode, 20);
    assert_true(C.phase[0].fov_deg == 30.0 && C.phase[1].fov_deg == 45.0);
    assert_string_equal(C.phase[1].field.name, "f");
    assert_int_equal(C.reward, COV_REWARD_SHAPED);
    assert_true(C.alpha == 0.2);
    assert_true(C.gamma == 0.9); /* documented default */
    assert_int_equal(C.method, COV_METHOD_PAPER); /* the default method */
    assert_true(C.imp_alpha == COV_IMPROVED_ALPHA && C.lambda == COV_IMPROVED_LAMBDA);
    assert_true(C.step_cost == COV_IMPROVED_STEP_COST);
    assert_int_equal(C.imp_avoid_stay, COV_IMPROVED_AVOID_STAY);
    assert_int_equal(C.imp_view, COV_IMPROVED_VIEW);
    assert_int_equal(C.imp_share, 0); /* the shaped reward tells the drones apart */
    cov_overrides og = {0};
    assert_int_equal(cov_overrides_add(&og, "learning.reward", "global", &e), 0);
    assert_int_equal(cov_config_load(&C, p, &og, &e), 0);
    assert_int_equal(C.imp_share, COV_IMPROVED_SHARE); /* the global one does not */
    assert_int_equal(cov_overrides_add(&o, "improved.share", "0", &e), 0);
    assert_int_equal(cov_config_load(&C, p, &o, &e), 0);
    assert_int_equal(C.imp_share, 0);
    assert_int_equal(cov_config_phase_at(&C, 19), 0);
    assert_int_equal(cov_config_phase_at(&C, 20), 1);
    static cov_world w;
    assert_int_equal(cov_config_world(&C, 1, &w, &e), 0);
    assert_int_equal(w.foi_cells, 10);
    assert_int_equal(w.half[3], 3);
}

static void test_bad_csv(void **st)
{
    (void)st;
    write_file("ragged.csv", "0,0,1\n0,1\n");
    expect_error(cat(WORLD, "[change]\nepisode=1\nfield = ragged.csv\n"), NULL, "ragged.csv:2",
                 "ragged", NULL);
    write_file("two.csv", "0,0,1\n0,2,0\n");
    expect_error("[world]\nsize_x = 7\nsize_y = 7\nsize_z = 4\ndrones = 2\nfov_deg = 30\n"
                 "field = two.csv\n", NULL, "two.csv:2", "column 2", "'2'");
    write_file("big.csv", "0,0,0,0,0,0,0,1\n");
    expect_error("[world]\nsize_x = 7\nsize_y = 7\nsize_z = 4\ndrones = 2\nfov_deg = 30\n"
                 "field = big.csv\n", NULL, "big.csv", "larger than the grid", NULL);
    write_file("tall.csv", "0\n0\n0\n0\n0\n0\n0\n1\n");
    expect_error("[world]\nsize_x = 7\nsize_y = 7\nsize_z = 4\ndrones = 2\nfov_deg = 30\n"
                 "field = tall.csv\n", NULL, "tall.csv", "8 x 1", NULL);
    write_file("empty.csv", "0,0\n0,0\n");
    expect_error("[world]\nsize_x = 7\nsize_y = 7\nsize_z = 4\ndrones = 2\nfov_deg = 30\n"
                 "field = empty.csv\n", NULL, "empty.csv", "empty", NULL);
    write_file("nothing.csv", "");
    expect_error("[world]\nsize_x = 7\nsize_y = 7\nsize_z = 4\ndrones = 2\nfov_deg = 30\n"
                 "field = nothing.csv\n", NULL, "nothing.csv", "no rows", NULL);
    expect_error("[world]\nsize_x = 7\nsize_y = 7\nsize_z = 4\ndrones = 2\nfov_deg = 30\n"
                 "field = missing.csv\n", NULL, "missing.csv", "cannot open", NULL);
}

static void test_bad_values(void **st)
{
    (void)st;
    expect_error(cat(WORLD, "[change]\nepisode = 3\nfov_deg = 90\n"), NULL, "bad.ini:10",
                 "fov_deg", "(0, 90)");
    expect_error("[world]\nsize_x = 7\nsize_y = 7\nsize_z = 4\ndrones = 2\nfov_deg = -5\n",
                 NULL, "bad.ini:6", "fov_deg", NULL);
    expect_error("[world]\nsize_x = 99\n", NULL, "bad.ini:2", "size_x", "COV_MAX_X");
    expect_error("[world]\nsize_z = 1\n", NULL, "bad.ini:2", "size_z", NULL);
    expect_error("[world]\ndrones = 99\n", NULL, "bad.ini:2", "drones", "COV_MAX_DRONES");
    expect_error("[world]\nsize_x = 1\nsize_y = 1\nsize_z = 2\ndrones = 2\nfov_deg = 30\n"
                 "field = f.csv\n", NULL, "bad.ini:5", "drones", "only 1 cells");
    expect_error(cat(WORLD, "colour = red\n"), NULL, "bad.ini:8", "unknown key 'colour'",
                 "[world]");
    expect_error(cat(WORLD, "[physics]\ng = 9.8\n"), NULL, "bad.ini:9", "unknown section",
                 NULL);
    expect_error(cat(WORLD, "[learning]\nalpha = 0.1x\n"), NULL, "bad.ini:9", "alpha",
                 "'0.1x'");
    expect_error(cat(WORLD, "[experiment]\nepisodes = 12.5\n"), NULL, "bad.ini:9", "episodes",
                 "not an integer");
    expect_error(cat(WORLD, "[experiment]\nseed = -3\n"), NULL, "bad.ini:9", "seed", NULL);
    expect_error(cat(WORLD, "[learning]\nreward = selfish\n"), NULL, "bad.ini:9", "reward",
                 "global, shaped");
    expect_error(cat(WORLD, "[learning]\nmethod = better\n"), NULL, "bad.ini:9", "method",
                 "paper, improved");
    expect_error(cat(WORLD, "[improved]\nalpha = 2\n"), NULL, "bad.ini:9", "alpha", "(0, 1]");
    expect_error(cat(WORLD, "[improved]\nlambda = 1\n"), NULL, "bad.ini:9", "lambda", "[0, 1)");
    expect_error(cat(WORLD, "[improved]\nepsilon_decay_episodes = -1\n"), NULL, "bad.ini:9",
                 "epsilon_decay_episodes", "[0, 1e15]");
    expect_error(cat(WORLD, "[improved]\nstep_cost = -1\n"), NULL, "bad.ini:9", "step_cost",
                 NULL);
    expect_error(cat(WORLD, "[improved]\nq_init = 1e9\n"), NULL, "bad.ini:9", "q_init", NULL);
    expect_error(cat(WORLD, "[improved]\nshare = 2\n"), NULL, "bad.ini:9", "share", "0 .. 1");
    expect_error(cat(WORLD, "[learning]\nreward = shaped\n[improved]\nshare = 1\n"), NULL,
                 "bad.ini:11", "share = 1", "reward = global");
    expect_error(cat(WORLD, "[improved]\navoid_stay = yes\n"), NULL, "bad.ini:9", "avoid_stay",
                 "not an integer");
    expect_error(cat(WORLD, "[improved]\nview = 2\n"), NULL, "bad.ini:9", "view", "0 .. 1");
    expect_error(cat(WORLD, "[improved]\nepsilon_min = 1.5\n"), NULL, "bad.ini:9",
                 "epsilon_min", NULL);
    expect_error(cat(WORLD, "drones = 3\n"), NULL, "bad.ini:8", "given twice", "bad.ini:5");
    expect_error(cat(WORLD, "this line has no equals sign\n"), NULL, "bad.ini:8",
                 "syntax error", NULL);
    expect_error("[world]\nsize_x = 7\n", NULL, "bad.ini", "missing required key 'size_y'",
                 NULL);
    expect_error(cat(WORLD, "[change]\nepisode = 0\nfov_deg = 45\n"), NULL, "bad.ini:9",
                 "episode", "outside 1 ..");
    expect_error(cat(WORLD, "[change]\nepisode = 20\n"), NULL, "bad.ini:9", "nothing changes",
                 NULL);
    expect_error(cat(WORLD, "[change]\nfov_deg = 45\n"), NULL, "bad.ini", "needs 'episode'",
                 NULL);
    expect_error(cat(WORLD, "[learning]\nepsilon_min = 0.9\nepsilon_max = 0.5\n"), NULL,
                 "bad.ini:9", "epsilon_min", NULL);
    /* values a run cannot compute with: rewards and theta must stay finite */
    expect_error(cat(WORLD, "[learning]\nshaping = 1e6\n"), NULL, "bad.ini:9", "shaping",
                 "[0, 100]");
    expect_error(cat(WORLD, "[learning]\nepsilon_decay = 1e300\n"), NULL, "bad.ini:9",
                 "epsilon_decay", "1e15");
    cov_error e;
    cov_overrides o = {0};
    assert_int_equal(cov_overrides_add(&o, "world.fov_deg", "abc", &e), 0);
    expect_error(WORLD, &o, "command line", "fov_deg", "'abc'");
    cov_overrides om = {0};
    assert_int_equal(cov_overrides_add(&om, "learning.method", "best", &e), 0);
    expect_error(WORLD, &om, "command line", "method", "paper, improved");
    cov_overrides o2 = {0};
    assert_int_equal(cov_overrides_add(&o2, "world.nonsense", "1", &e), 0);
    expect_error(WORLD, &o2, "command line", "unknown key 'nonsense'", NULL);
    cov_error e2;
    assert_int_equal(cov_config_load(&C, "/nonexistent/dir/x.ini", NULL, &e2), -1);
    assert_non_null(strstr(e2.msg, "/nonexistent/dir/x.ini"));
}

/* field = random: the flag, the [fields] defaults and keys, the phases, the
 * INI text that reads back the same; errors name the key */
static void test_random_field(void **st)
{
    (void)st;
    cov_error e;
    const char *RND = "[world]\nsize_x = 7\nsize_y = 7\nsize_z = 4\ndrones = 2\nfov_deg = 30\n"
                      "field = random\n";
    const char *p = write_file("r.ini", RND);
    assert_int_equal(cov_config_load(&C, p, NULL, &e), 0);
    assert_int_equal(C.field_random, 1);
    assert_int_equal(C.phase[0].random, 1);
    assert_int_equal(C.phase[1].random, 1);
    assert_string_equal(C.phase[0].field.name, "random");
    assert_int_equal(C.fields.parts_min, 1);
    assert_int_equal(C.fields.parts_max, 2);
    assert_int_equal(C.fields.alt_min, 1);
    assert_int_equal(C.fields.alt_max, 3);
    /* the INI text reads back the same (a file named random is ./random) */
    static char text[1 << 14];
    assert_true(cov_config_ini(&C, text, sizeof text) > 0);
    assert_non_null(strstr(text, "field = random\n"));
    assert_non_null(strstr(text, "[fields]\nparts_min = 1\nparts_max = 2\naltitude_min = 1\n"
                                 "altitude_max = 3\n"));
    p = write_file("back.ini", text);
    static cov_config B;
    assert_int_equal(cov_config_load(&B, p, NULL, &e), 0);
    assert_int_equal(B.field_random, 1);
    assert_memory_equal(&B.fields, &C.fields, sizeof B.fields);
    /* [change] field = random only: the flag, phase 0 a file */
    p = write_file("c.ini", cat(WORLD, "[change]\nepisode = 10\nfield = random\n"
                                       "[fields]\nparts_max = 1\naltitude_min = 2\n"));
    assert_int_equal(cov_config_load(&C, p, NULL, &e), 0);
    assert_int_equal(C.field_random, 1);
    assert_int_equal(C.phase[0].random, 0);
    assert_int_equal(C.phase[1].random, 1);
    assert_int_equal(C.fields.parts_max, 1);
    assert_int_equal(C.fields.alt_min, 2);
    /* a field file: no flag, and [fields] refused */
    p = write_file("f.ini", WORLD);
    assert_int_equal(cov_config_load(&C, p, NULL, &e), 0);
    assert_int_equal(C.field_random, 0);
    expect_error(cat(WORLD, "[fields]\nparts_max = 1\n"), NULL, "bad.ini:9", "[fields] parts_max",
                 "no field is random");
    /* the overrides: --field random, and a key out of range */
    cov_overrides o = {0};
    assert_int_equal(cov_overrides_add(&o, "world.field", "random", &e), 0);
    assert_int_equal(cov_overrides_add(&o, "fields.altitude_max", "9", &e), 0);
    expect_error(WORLD, &o, "command line (fields.altitude_max)", "outside 1 ..", NULL);
    expect_error(cat(RND, "[fields]\nparts_min = 2\nparts_max = 1\n"), NULL, "bad.ini:9",
                 "[fields] parts_min: 2 is above parts_max = 1", NULL);
    /* footprints that cannot fit: 2 drones on 2 x 2 at 60 degrees */
    expect_error("[world]\nsize_x = 2\nsize_y = 2\nsize_z = 2\ndrones = 2\nfov_deg = 60\n"
                 "field = random\n", NULL, "bad.ini:5", "[fields] parts_min: no random field",
                 "do not fit");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_good_config),
        cmocka_unit_test(test_bad_csv),
        cmocka_unit_test(test_bad_values),
        cmocka_unit_test(test_random_field),
    };
    return cmocka_run_group_tests_name("config", tests, setup, teardown);
}

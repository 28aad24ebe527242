/* The command-line reader (cov/cli.h) in process: options, values, operands
 * in order, the overrides, "--", a subcommand's rest, and every usage error
 * with its one message and exit status 2. */
#define _POSIX_C_SOURCE 200809L
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cmocka.h>

#include "cov/cli.h"

enum { OPT_OUT = 1, OPT_FORCE, OPT_COUNT };

static const cov_cli_opt opts[] = {
    {"out", COV_CLI_VALUE, OPT_OUT, "DIR", "where"},
    {"force", COV_CLI_FLAG, OPT_FORCE, NULL, "replace"},
    {"count", COV_CLI_VALUE, OPT_COUNT, "N", "how many"},
    {0},
};

static const cov_cli_opt shared[] = {
    {"lcm-url", COV_CLI_VALUE, COV_CLI_ID_SHARED, "URL", "network"},
    {0},
};

static const cov_cli_spec spec = {
    .prog = "covtest",
    .synopsis = "covtest CONFIG [options]",
    .opts = opts,
    .shared = shared,
    .shared_title = "shared",
    .overrides = 1,
};

/* What one read of argv gave. */
typedef struct seen {
    int status;           /* -1 if the reader ended normally */
    int n;
    int id[16];
    char value[16][128];
    char err[512];        /* what went to stderr */
} seen;

static void read_all(const char *const *args, cov_overrides *ov, seen *s)
{
    char *argv[80];
    int argc = 0;
    static char store[80][128];
    snprintf(store[argc], sizeof store[0], "covtest");
    argv[argc] = store[argc];
    argc++;
    for (; *args; args++, argc++) {
        snprintf(store[argc], sizeof store[0], "%s", *args);
        argv[argc] = store[argc];
    }
    argv[argc] = NULL;
    memset(s, 0, sizeof *s);
    s->status = -1;
    /* stderr into a file, to read the message back */
    fflush(stderr);
    int saved = dup(2);
    FILE *tmp = tmpfile();
    assert_non_null(tmp);
    dup2(fileno(tmp), 2);
    cov_cli c;
    cov_cli_init(&c, &spec, argc, argv, ov);
    char *v;
    for (int id; (id = cov_cli_next(&c, &v)) != COV_CLI_END;) {
        if (id == COV_CLI_EXIT) {
            s->status = c.status;
            break;
        }
        assert_true(s->n < 16);
        s->id[s->n] = id;
        snprintf(s->value[s->n], sizeof s->value[0], "%s", v ? v : "(null)");
        s->n++;
    }
    fflush(stderr);
    dup2(saved, 2);
    close(saved);
    rewind(tmp);
    size_t got = fread(s->err, 1, sizeof s->err - 1, tmp);
    s->err[got] = '\0';
    fclose(tmp);
}

static void test_options_and_operands_in_order(void **state)
{
    (void)state;
    static cov_overrides ov;
    memset(&ov, 0, sizeof ov);
    seen s;
    const char *args[] = {"a.ini", "--out", "d", "--force", "--count=3", "b", "--lcm-url", "u",
                          "-", NULL};
    read_all(args, &ov, &s);
    assert_int_equal(s.status, -1);
    assert_string_equal(s.err, "");
    assert_int_equal(s.n, 7);
    int want_id[] = {COV_CLI_ARG, OPT_OUT, OPT_FORCE, OPT_COUNT, COV_CLI_ARG,
                     COV_CLI_ID_SHARED, COV_CLI_ARG};
    const char *want_v[] = {"a.ini", "d", "(null)", "3", "b", "u", "-"};
    for (int k = 0; k < 7; k++) {
        assert_int_equal(s.id[k], want_id[k]);
        assert_string_equal(s.value[k], want_v[k]);
    }
    assert_int_equal(ov.n, 0);
}

static void test_overrides(void **state)
{
    (void)state;
    static cov_overrides ov;
    memset(&ov, 0, sizeof ov);
    seen s;
    const char *args[] = {"--seed", "7", "--episodes=9", "--field", "f.csv", "--fov", "45",
                          "--drones", "3", "--reward", "shaped", "--method", "improved",
                          "--set", "learning.alpha=0.2", "--set=world.field=a=b.csv", "x.ini",
                          NULL};
    read_all(args, &ov, &s);
    assert_int_equal(s.status, -1);
    assert_int_equal(s.n, 1);
    assert_string_equal(s.value[0], "x.ini");
    const char *want[] = {"experiment.seed=7", "experiment.episodes=9", "world.field=f.csv",
                          "world.fov_deg=45", "world.drones=3", "learning.reward=shaped",
                          "learning.method=improved", "learning.alpha=0.2",
                          "world.field=a=b.csv"};
    assert_int_equal(ov.n, 9);
    for (int k = 0; k < 9; k++)
        assert_string_equal(ov.item[k], want[k]);
}

static void test_double_dash_ends_options(void **state)
{
    (void)state;
    static cov_overrides ov;
    memset(&ov, 0, sizeof ov);
    seen s;
    const char *args[] = {"--force", "--", "--out", "-x", NULL};
    read_all(args, &ov, &s);
    assert_int_equal(s.status, -1);
    assert_int_equal(s.n, 3);
    assert_int_equal(s.id[0], OPT_FORCE);
    assert_int_equal(s.id[1], COV_CLI_ARG);
    assert_string_equal(s.value[1], "--out");
    assert_int_equal(s.id[2], COV_CLI_ARG);
    assert_string_equal(s.value[2], "-x");
}

static void expect_error(const char *const *args, const char *message)
{
    static cov_overrides ov;
    memset(&ov, 0, sizeof ov);
    seen s;
    read_all(args, &ov, &s);
    assert_int_equal(s.status, 2);
    assert_string_equal(s.err, message);
}

static void test_usage_errors(void **state)
{
    (void)state;
    const char *unknown[] = {"--bogus", NULL};
    expect_error(unknown, "covtest: unknown option '--bogus' (see covtest --help)\n");
    const char *unknown_eq[] = {"--bogus=1", NULL};
    expect_error(unknown_eq, "covtest: unknown option '--bogus' (see covtest --help)\n");
    const char *shortopt[] = {"-q", NULL};
    expect_error(shortopt, "covtest: unknown option '-q' (see covtest --help)\n");
    const char *missing[] = {"a.ini", "--out", NULL};
    expect_error(missing, "covtest: --out needs a value\n");
    const char *missing_ov[] = {"--seed", NULL};
    expect_error(missing_ov, "covtest: --seed needs a value\n");
    const char *flag_value[] = {"--force=yes", NULL};
    expect_error(flag_value, "covtest: --force takes no value (see covtest --help)\n");
    const char *ambiguous[] = {"--fo", "1", NULL};
    expect_error(ambiguous,
                 "covtest: option '--fo' is ambiguous: --force, --fov (see covtest --help)\n");
    const char *bad_set[] = {"--set", "novalue", NULL};
    expect_error(bad_set, "covtest: --set 'novalue': expected section.key=value\n");
    const char *empty_key[] = {"--set", "=1", NULL};
    expect_error(empty_key, "covtest: --set '=1': expected section.key=value\n");
}

static void test_too_many_overrides(void **state)
{
    (void)state;
    const char *args[2 * COV_OVERRIDES_MAX + 3];
    int k = 0;
    for (int i = 0; i <= COV_OVERRIDES_MAX; i++) {
        args[k++] = "--seed";
        args[k++] = "1";
    }
    args[k] = NULL;
    char want[128];
    snprintf(want, sizeof want, "covtest: command line: more than %d overrides\n",
             COV_OVERRIDES_MAX);
    expect_error(args, want);
}

static void test_rest_for_a_subcommand(void **state)
{
    (void)state;
    static const cov_cli_spec top = {.prog = "covtop", .synopsis = "covtop CMD"};
    char a0[] = "covtop", a1[] = "run", a2[] = "x.ini", a3[] = "--force";
    char *argv[] = {a0, a1, a2, a3, NULL};
    cov_cli c;
    cov_cli_init(&c, &top, 4, argv, NULL);
    char *v;
    assert_int_equal(cov_cli_next(&c, &v), COV_CLI_ARG);
    assert_string_equal(v, "run");
    int sub_argc;
    char **sub_argv;
    cov_cli_rest(&c, &sub_argc, &sub_argv);
    assert_int_equal(sub_argc, 3);
    assert_string_equal(sub_argv[0], "run");
    /* the subcommand's own reader from there */
    static cov_overrides ov;
    cov_cli_init(&c, &spec, sub_argc, sub_argv, &ov);
    assert_int_equal(cov_cli_next(&c, &v), COV_CLI_ARG);
    assert_string_equal(v, "x.ini");
    assert_int_equal(cov_cli_next(&c, &v), OPT_FORCE);
    assert_int_equal(cov_cli_next(&c, &v), COV_CLI_END);
}

static void test_version(void **state)
{
    (void)state;
    char buf[256];
    FILE *f = tmpfile();
    assert_non_null(f);
    cov_cli_version("covsim check", f);
    rewind(f);
    assert_non_null(fgets(buf, sizeof buf, f));
    fclose(f);
    char want[256];
    snprintf(want, sizeof want, "covsim %s (commit %s)\n", cov_cli_version_string(),
             cov_cli_commit());
    assert_string_equal(buf, want);
    const char *commit = cov_cli_commit();
    assert_true(!strcmp(commit, "unknown") || strspn(commit, "0123456789abcdef") == strlen(commit));
}

static void test_int_values(void **state)
{
    (void)state;
    cov_cli c;
    char a0[] = "covtest";
    char *argv[] = {a0, NULL};
    static cov_overrides ov;
    cov_cli_init(&c, &spec, 1, argv, &ov);
    long v = -1;
    assert_int_equal(cov_cli_int(&c, "--count", "12", 1, 20, NULL, &v), 0);
    assert_int_equal(v, 12);
    fflush(stderr);
    int saved = dup(2);
    FILE *tmp = tmpfile();
    dup2(fileno(tmp), 2);
    int r1 = cov_cli_int(&c, "--count", "21", 1, 20, NULL, &v);
    int r2 = cov_cli_int(&c, "--count", "1x", 1, 20, "a small number", &v);
    fflush(stderr);
    dup2(saved, 2);
    close(saved);
    rewind(tmp);
    char err[256] = "";
    size_t got = fread(err, 1, sizeof err - 1, tmp);
    err[got] = '\0';
    fclose(tmp);
    assert_int_equal(r1, 2);
    assert_int_equal(r2, 2);
    assert_int_equal(v, 12);
    assert_string_equal(err, "covtest: --count: '21' is not an integer in 1 .. 20\n"
                             "covtest: --count: '1x' is not a small number\n");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_options_and_operands_in_order),
        cmocka_unit_test(test_overrides),
        cmocka_unit_test(test_double_dash_ends_options),
        cmocka_unit_test(test_usage_errors),
        cmocka_unit_test(test_too_many_overrides),
        cmocka_unit_test(test_rest_for_a_subcommand),
        cmocka_unit_test(test_version),
        cmocka_unit_test(test_int_values),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

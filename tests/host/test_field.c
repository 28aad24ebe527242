#define _POSIX_C_SOURCE 200809L
/* Field CSV files as spreadsheets write them (a UTF-8 byte-order mark, CRLF
 * line ends, a comma at the end of a line) load as the plain file does;
 * every other bad input is one message naming the file and line. */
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

static const char *write_bytes(const char *name, const char *data, size_t len)
{
    static char path[512];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    assert_int_equal(fwrite(data, 1, len, f), len);
    fclose(f);
    return path;
}

static int setup(void **st)
{
    (void)st;
    snprintf(dir, sizeof dir, "/tmp/covtest-field-XXXXXX");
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

static const char *PLAIN = "# a comment\n0,0,1\n0,1,1\n1,0,0\n";

static void load_ok(const char *name, const char *data, size_t len, cov_field *f)
{
    cov_error e = {{0}, 0};
    const char *p = write_bytes(name, data, len);
    if (cov_field_load(f, p, 7, 7, &e))
        fail_msg("%s should load: %s", name, e.msg);
}

static void expect_same_as_plain(const char *name, const char *data, size_t len)
{
    static cov_field want, got;
    load_ok("plain.csv", PLAIN, strlen(PLAIN), &want);
    load_ok(name, data, len, &got);
    assert_int_equal(got.rows, want.rows);
    assert_int_equal(got.cols, want.cols);
    assert_memory_equal(got.cell, want.cell, sizeof want.cell);
}

static void test_spreadsheet_forms_load_as_plain(void **st)
{
    (void)st;
    static const char bom[] = "\xEF\xBB\xBF# a comment\n0,0,1\n0,1,1\n1,0,0\n";
    expect_same_as_plain("bom.csv", bom, sizeof bom - 1);
    static const char crlf[] = "# a comment\r\n0,0,1\r\n0,1,1\r\n1,0,0\r\n";
    expect_same_as_plain("crlf.csv", crlf, sizeof crlf - 1);
    static const char comma[] = "# a comment\n0,0,1,\n0,1,1,\n1,0,0,\n";
    expect_same_as_plain("comma.csv", comma, sizeof comma - 1);
    /* all three at once, as a spreadsheet saves "CSV UTF-8", and a blank
     * CRLF line at the end */
    static const char all[] = "\xEF\xBB\xBF" "0,0,1,\r\n0,1,1,\r\n1,0,0,\r\n\r\n";
    expect_same_as_plain("all.csv", all, sizeof all - 1);
    /* the BOM before a first row, a comma then spaces, no final line end */
    static const char mix[] = "\xEF\xBB\xBF" "0,0,1\n0,1,1, \n1,0,0";
    expect_same_as_plain("mix.csv", mix, sizeof mix - 1);
}

/* Expects an error whose message holds both needles. */
static void expect_error(const char *name, const char *data, size_t len, const char *n1,
                         const char *n2)
{
    cov_field f;
    cov_error e = {{0}, 0};
    const char *p = write_bytes(name, data, len);
    if (cov_field_load(&f, p, 7, 7, &e) == 0)
        fail_msg("%s should be refused", name);
    if (!strstr(e.msg, n1) || (n2 && !strstr(e.msg, n2)))
        fail_msg("message '%s' lacks '%s' or '%s'", e.msg, n1, n2 ? n2 : "");
}

static void test_other_bad_input_names_file_and_line(void **st)
{
    (void)st;
    /* two commas, a comma alone, a comma first */
    expect_error("twocommas.csv", "0,1\n0,1,,\n", 10, "twocommas.csv:2", "column 3");
    expect_error("alone.csv", "0,1\n,\n", 6, "alone.csv:2", "column 1");
    expect_error("first.csv", "0,1\n,0,1\n", 9, "first.csv:2", "column 1");
    /* a byte-order mark anywhere but at the start of the file */
    expect_error("bom2.csv", "0,1\n\xEF\xBB\xBF" "0,1\n", 11, "bom2.csv:2", "column 1");
    /* a carriage return inside a line (old Mac line ends) */
    expect_error("cr.csv", "0,1\r0,1\r", 8, "cr.csv:1", "column 2");
    /* a NUL byte, and what follows it is not ignored */
    expect_error("nul.csv", "0,1\n0,1\0,1\n", 11, "nul.csv:2", "NUL");
    /* a ragged row once the trailing commas are gone */
    expect_error("ragged.csv", "0,1,1,\n0,1,\n", 12, "ragged.csv:2", "ragged");
    /* the old line-length limit still holds */
    static char longline[5000];
    memset(longline, '1', sizeof longline);
    for (size_t k = 1; k < sizeof longline - 1; k += 2)
        longline[k] = ',';
    longline[sizeof longline - 1] = '\n';
    expect_error("long.csv", longline, sizeof longline, "long.csv:1", "longer than");
    /* unprintable bytes are shown as '?' */
    expect_error("ctl.csv", "0,\x01\x02\n", 5, "ctl.csv:1", "'\?\?'");
    expect_error("bomonly.csv", "\xEF\xBB\xBF", 3, "bomonly.csv", "no rows");
    /* a folder where the field should be (found by fuzzing: the message did
     * not say it was about the field file) */
    cov_field f;
    cov_error e = {{0}, 0};
    assert_int_equal(cov_field_load(&f, dir, 7, 7, &e), -1);
    assert_non_null(strstr(e.msg, "cannot read field file"));
    assert_non_null(strstr(e.msg, dir));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_spreadsheet_forms_load_as_plain),
        cmocka_unit_test(test_other_bad_input_names_file_and_line),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}

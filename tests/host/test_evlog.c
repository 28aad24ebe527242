/* What a log may hold (cov_evlog_event_invalid, covlog's filter): a channel
 * of 1 .. 63 printable ASCII bytes and 0 .. 2^28 bytes of data, nothing
 * else; and the bounded reader reads on past an event with a channel of
 * length 0 (what covlog recorded from a 9-byte datagram before). */
#define _POSIX_C_SOURCE 200809L
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <cmocka.h>

#include "cov/evlog.h"

static void channels(void **st)
{
    (void)st;
    char name[80];
    assert_null(cov_evlog_event_invalid("COV_STATE", 10));
    assert_null(cov_evlog_event_invalid("a b~", 0));
    assert_non_null(cov_evlog_event_invalid("", 0));
    assert_non_null(cov_evlog_event_invalid(NULL, 0));
    assert_non_null(cov_evlog_event_invalid("COV\001HEARTBEAT", 4));
    assert_non_null(cov_evlog_event_invalid("COV\tSTATE", 4));
    assert_non_null(cov_evlog_event_invalid("\377\376", 4));
    assert_non_null(cov_evlog_event_invalid("COV_\177", 4));
    memset(name, 'C', 63);
    name[63] = '\0';
    assert_null(cov_evlog_event_invalid(name, 1));
    name[63] = 'C';
    name[64] = '\0';
    assert_non_null(cov_evlog_event_invalid(name, 1));
}

static void sizes(void **st)
{
    (void)st;
    assert_null(cov_evlog_event_invalid("C", 0));
    assert_null(cov_evlog_event_invalid("C", 1 << 28));
    assert_non_null(cov_evlog_event_invalid("C", (1 << 28) + 1));
    assert_non_null(cov_evlog_event_invalid("C", -5));
    assert_non_null(cov_evlog_event_invalid("C", 4294967291LL)); /* -5 as LCM's uint32 */
}

static void put(FILE *f, uint64_t v, int n)
{
    for (int i = n - 1; i >= 0; i--)
        fputc((int)(v >> (8 * i) & 0xff), f);
}

static void event(FILE *f, int64_t num, const char *ch, const char *data)
{
    put(f, 0xEDA1DA01u, 4);
    put(f, (uint64_t)num, 8);
    put(f, 1000 + (uint64_t)num, 8);
    put(f, strlen(ch), 4);
    put(f, strlen(data), 4);
    fputs(ch, f);
    fputs(data, f);
}

static void reads_past_an_empty_channel(void **st)
{
    (void)st;
    char path[] = "/tmp/test_evlog-XXXXXX";
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    FILE *f = fdopen(fd, "wb");
    event(f, 0, "COV_RUN", "abc");
    event(f, 1, "", "");    /* the 28-byte event of a 9-byte datagram */
    event(f, 2, "COV_EPISODE", "defg");
    fclose(f);
    cov_error e;
    cov_evlog_reader *r = cov_evlog_reader_open(path, &e);
    assert_non_null(r);
    cov_evlog_event ev;
    assert_int_equal(cov_evlog_next(r, &ev), 1);
    assert_string_equal(ev.channel, "COV_RUN");
    assert_int_equal(cov_evlog_next(r, &ev), 1);
    assert_string_equal(ev.channel, "COV_EPISODE");
    assert_int_equal(ev.datalen, 4);
    assert_int_equal(cov_evlog_next(r, &ev), 0);
    assert_int_equal(cov_evlog_skipped(r), 28);
    assert_int_equal(cov_evlog_torn(r), 0);
    cov_evlog_reader_close(r);
    unlink(path);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(channels),
        cmocka_unit_test(sizes),
        cmocka_unit_test(reads_past_an_empty_channel),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

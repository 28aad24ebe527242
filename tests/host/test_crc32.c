/* cov_crc32, the one CRC of every message and file: the table-driven form
 * equals the bit-by-bit definition on every length and alignment, gives the
 * standard check value, and continues across calls. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "../crc_bitwise.h"
#include "cov/ckpt.h"

static void check_value(void **st)
{
    (void)st;
    assert_int_equal(cov_crc32(0, "123456789", 9), 0xCBF43926u);
    assert_int_equal(cov_crc32(0, "", 0), 0u);
}

static void equals_bitwise(void **st)
{
    (void)st;
    unsigned char buf[1031];
    uint64_t x = 0x9E3779B97F4A7C15ull;
    for (size_t i = 0; i < sizeof buf; i++) {
        x ^= x << 13, x ^= x >> 7, x ^= x << 17;
        buf[i] = (unsigned char)x;
    }
    for (size_t off = 0; off < 8; off++)
        for (size_t len = 0; off + len <= sizeof buf; len++)
            assert_int_equal(cov_crc32(0, buf + off, len), crc_bitwise(0, buf + off, len));
}

static void continues(void **st)
{
    (void)st;
    const char *s = "the quick brown fox jumps over the lazy dog";
    uint32_t whole = cov_crc32(0, s, 43);
    for (size_t cut = 0; cut <= 43; cut++)
        assert_int_equal(cov_crc32(cov_crc32(0, s, cut), s + cut, 43 - cut), whole);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(check_value),
        cmocka_unit_test(equals_bitwise),
        cmocka_unit_test(continues),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

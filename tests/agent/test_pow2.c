/* The core's libm-free power-of-two scaling equals ldexp and frexp, bit for
 * bit, including subnormal results and out-of-range exponents. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <math.h>
#include <string.h>
#include <cmocka.h>

#include "../../agent/core/pow2.h"
#include "cov/rng.h"

static uint64_t bits(double d)
{
    uint64_t b;
    memcpy(&b, &d, sizeof b);
    return b;
}

static void test_scale2_equals_ldexp(void **st)
{
    (void)st;
    cov_rng r;
    cov_rng_seed(&r, 5, 9);
    long checked = 0;
    for (int k = -2200; k <= 2200; k += 7) {
        for (int t = 0; t < 60; t++) {
            /* mantissas in [0.5, 2), some tiny and some subnormal inputs */
            double x = 0.5 + 1.5 * cov_rng_uniform(&r);
            if (t % 5 == 1)
                x = -x;
            if (t % 7 == 2)
                x *= 0x1p-1060;
            double want = ldexp(x, k), got = cov_scale2(x, k);
            if (bits(want) != bits(got))
                fail_msg("cov_scale2(%a, %d) = %a, ldexp gives %a", x, k, got, want);
            checked++;
        }
    }
    assert_true(checked > 30000);
    assert_true(bits(cov_scale2(0.0, -5)) == bits(0.0));
    assert_true(cov_pow2(0) == 1.0 && cov_pow2(-1022) == 0x1p-1022 && cov_pow2(1023) == 0x1p1023);
}

static void test_exponent2_equals_frexp(void **st)
{
    (void)st;
    cov_rng r;
    cov_rng_seed(&r, 6, 9);
    for (int k = -1074; k <= 1023; k++) {
        double m = ldexp(1.0 + cov_rng_uniform(&r), k);
        if (m == 0.0 || isinf(m))
            continue;
        int e;
        (void)frexp(m, &e);
        assert_int_equal(cov_exponent2(m), e);
    }
    int e;
    (void)frexp(0x1p-1074, &e);
    assert_int_equal(cov_exponent2(0x1p-1074), e);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_scale2_equals_ldexp),
        cmocka_unit_test(test_exponent2_equals_frexp),
    };
    return cmocka_run_group_tests_name("pow2", tests, NULL, NULL);
}

/* The serial link's framing (cov/frame.h): COBS with a CRC-32. Round trips
 * of every length class, every single-bit error in a frame, truncated
 * frames, garbage and idle zeros between frames, overlong frames, sequence
 * gaps; the CRC (and the checkpoints' cov_crc32) against the bitwise rule. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "../crc_bitwise.h"
#include "cov/ckpt.h"
#include "cov/frame.h"
#include "cov/rng.h"

static uint8_t enc[COV_FRAME_ENCODED_MAX];
static uint8_t rxbuf[COV_FRAME_ENCODED_MAX];
static uint8_t payload[COV_FRAME_PAYLOAD_MAX];

static void fill(cov_rng *r, uint8_t *p, int len, int zeros)
{
    for (int k = 0; k < len; k++)
        p[k] = zeros && (cov_rng_next(r) % 4u == 0) ? 0 : (uint8_t)cov_rng_next(r);
}

/* Feeds n bytes; the number of good frames. */
static int feed(cov_frame_rx *rx, const uint8_t *b, int n)
{
    int good = 0;
    for (int k = 0; k < n; k++)
        good += cov_frame_rx_byte(rx, b[k]);
    return good;
}

static void test_crc(void **state)
{
    (void)state;
    /* the standard check value of CRC-32 */
    assert_int_equal(cov_crc32(0, "123456789", 9), 0xCBF43926u);
    cov_rng r;
    cov_rng_seed(&r, 1, 1);
    for (int t = 0; t < 200; t++) {
        int len = (int)(cov_rng_next(&r) % 600u);
        fill(&r, payload, len, 1);
        assert_int_equal(cov_crc32(0, payload, (size_t)len),
                         crc_bitwise(0, payload, (size_t)len));
        assert_int_equal(cov_crc32(0, payload, (size_t)len), crc_bitwise(0, payload, (size_t)len));
        /* chaining is the same as one call */
        int cut = len ? (int)(cov_rng_next(&r) % (uint32_t)len) : 0;
        assert_int_equal(cov_crc32(cov_crc32(0, payload, (size_t)cut), payload + cut,
                                         (size_t)(len - cut)),
                         cov_crc32(0, payload, (size_t)len));
    }
}

static void test_round_trip(void **state)
{
    (void)state;
    static const int lens[] = {0, 1, 2, 200, 247, 248, 249, 250, 251, 252, 253, 254, 255,
                               256, 500, 507, 508, 509, 1000, 4096, COV_FRAME_PAYLOAD_MAX};
    cov_rng r;
    cov_rng_seed(&r, 2, 1);
    cov_frame_rx rx;
    cov_frame_rx_init(&rx, rxbuf, (int)sizeof rxbuf);
    uint8_t seq = 250; /* wraps */
    for (size_t t = 0; t < sizeof lens / sizeof lens[0]; t++) {
        for (int zeros = 0; zeros < 3; zeros++) {
            int len = lens[t];
            if (zeros == 2)
                memset(payload, 0, (size_t)len); /* all zeros */
            else
                fill(&r, payload, len, zeros);
            int n = cov_frame_encode(seq, 5, payload, len, enc, (int)sizeof enc);
            assert_true(n > 0 && n <= COV_FRAME_ENCODED_MAX);
            /* the frame is delimited: zeros only at both ends */
            assert_int_equal(enc[0], 0);
            assert_int_equal(enc[n - 1], 0);
            for (int k = 1; k < n - 1; k++)
                assert_int_not_equal(enc[k], 0);
            assert_int_equal(feed(&rx, enc, n), 1);
            assert_int_equal(rx.seq, seq);
            assert_int_equal(rx.channel, 5);
            assert_int_equal(rx.payload_len, len);
            assert_memory_equal(rx.payload, payload, (size_t)len);
            seq++;
        }
    }
    assert_int_equal(rx.st.lost, 0);
    assert_int_equal(rx.st.crc_errors + rx.st.cobs_errors + rx.st.short_frames + rx.st.overruns, 0);
    /* too long a payload, too small an output */
    assert_int_equal(cov_frame_encode(0, 1, payload, COV_FRAME_PAYLOAD_MAX + 1, enc,
                                      (int)sizeof enc), -1);
    assert_int_equal(cov_frame_encode(0, 1, payload, 100, enc, 100), -1);
}

/* Every single-bit error of a frame is refused (and counted), and the next
 * frame is received whole. */
static void test_corrupted(void **state)
{
    (void)state;
    cov_rng r;
    cov_rng_seed(&r, 3, 1);
    static uint8_t good[COV_FRAME_ENCODED_MAX];
    for (int len = 0; len < 300; len += 37) {
        fill(&r, payload, len, 1);
        int n = cov_frame_encode(7, 2, payload, len, enc, (int)sizeof enc);
        int m = cov_frame_encode(8, 3, payload, len, good, (int)sizeof good);
        for (int k = 0; k < n; k++) {
            for (int b = 0; b < 8; b++) {
                cov_frame_rx rx;
                cov_frame_rx_init(&rx, rxbuf, (int)sizeof rxbuf);
                enc[k] ^= (uint8_t)(1u << b);
                int got = feed(&rx, enc, n);
                enc[k] ^= (uint8_t)(1u << b);
                /* a flipped delimiter can split or merge frames, never pass one */
                assert_int_equal(got, 0);
                uint64_t errs = rx.st.crc_errors + rx.st.cobs_errors + rx.st.short_frames;
                assert_true(errs >= 1 || (k == 0 || k == n - 1));
                /* the link resynchronises at the next frame */
                assert_int_equal(feed(&rx, good, m), 1);
                assert_int_equal(rx.channel, 3);
                assert_int_equal(rx.payload_len, len);
                assert_memory_equal(rx.payload, payload, (size_t)len);
            }
        }
    }
}

/* A frame cut short (its end lost, then the next frame) is refused; the
 * next one passes, and the gap in the sequence numbers counts as lost. */
static void test_truncated(void **state)
{
    (void)state;
    cov_rng r;
    cov_rng_seed(&r, 4, 1);
    static uint8_t next[COV_FRAME_ENCODED_MAX];
    fill(&r, payload, 400, 1);
    int n = cov_frame_encode(10, 1, payload, 400, enc, (int)sizeof enc);
    int m = cov_frame_encode(11, 1, payload, 400, next, (int)sizeof next);
    for (int cut = 2; cut < n - 1; cut++) { /* cut 1: only the leading zero came */
        cov_frame_rx rx;
        cov_frame_rx_init(&rx, rxbuf, (int)sizeof rxbuf);
        assert_int_equal(feed(&rx, enc, cut), 0);
        assert_int_equal(feed(&rx, next, m), 1); /* its leading zero ends the torn one */
        assert_int_equal(rx.seq, 11);
        assert_int_equal(rx.st.crc_errors + rx.st.cobs_errors + rx.st.short_frames, 1);
    }
    /* a whole frame lost: counted by the sequence numbers */
    cov_frame_rx rx;
    cov_frame_rx_init(&rx, rxbuf, (int)sizeof rxbuf);
    int a = cov_frame_encode(1, 1, payload, 5, enc, (int)sizeof enc);
    assert_int_equal(feed(&rx, enc, a), 1);
    a = cov_frame_encode(4, 1, payload, 5, enc, (int)sizeof enc);
    assert_int_equal(feed(&rx, enc, a), 1);
    assert_int_equal(rx.st.lost, 2);
}

/* Random garbage (zeros included) and idle zeros between frames: every
 * frame still arrives, no garbage passes as a frame. */
static void test_garbage_between(void **state)
{
    (void)state;
    cov_rng r;
    cov_rng_seed(&r, 5, 1);
    cov_frame_rx rx;
    cov_frame_rx_init(&rx, rxbuf, (int)sizeof rxbuf);
    static uint8_t junk[3000];
    int frames = 0;
    for (int t = 0; t < 300; t++) {
        int g = (int)(cov_rng_next(&r) % sizeof junk);
        fill(&r, junk, g, t % 2);
        int got = feed(&rx, junk, g);
        assert_int_equal(got, 0); /* 1 in 2^32 for a random frame to pass its CRC */
        int len = (int)(cov_rng_next(&r) % 700u);
        fill(&r, payload, len, 1);
        int n = cov_frame_encode((uint8_t)t, (uint8_t)(t % 7), payload, len, enc, (int)sizeof enc);
        assert_int_equal(feed(&rx, enc, n), 1);
        assert_int_equal(rx.channel, t % 7);
        assert_int_equal(rx.payload_len, len);
        assert_memory_equal(rx.payload, payload, (size_t)len);
        frames++;
        static const uint8_t idle[5] = {0};
        assert_int_equal(feed(&rx, idle, 5), 0);
    }
    assert_int_equal(rx.st.frames, (uint64_t)frames);
}

/* A frame longer than the receiver's buffer is dropped up to the next zero,
 * counted as an overrun; the next frame passes. */
static void test_overlong(void **state)
{
    (void)state;
    static uint8_t small[300];
    cov_frame_rx rx;
    cov_frame_rx_init(&rx, small, (int)sizeof small);
    memset(payload, 0x55, 1000);
    int n = cov_frame_encode(0, 1, payload, 1000, enc, (int)sizeof enc);
    assert_int_equal(feed(&rx, enc, n), 0);
    assert_int_equal(rx.st.overruns, 1);
    n = cov_frame_encode(1, 1, payload, 100, enc, (int)sizeof enc);
    assert_int_equal(feed(&rx, enc, n), 1);
    assert_int_equal(rx.payload_len, 100);
}

static void test_channels(void **state)
{
    (void)state;
    for (int k = 1; k <= COV_CH_LCM_LAST; k++)
        assert_int_equal(cov_channel_id(cov_channel_name(k)), k);
    assert_null(cov_channel_name(COV_CH_BOOT));
    assert_null(cov_channel_name(0));
    assert_int_equal(cov_channel_id("COV_EPISODE"), COV_CH_NONE);
    assert_int_equal(cov_channel_id("COV_STATEX"), COV_CH_NONE);
    assert_int_equal(cov_channel_id("COV_STAT"), COV_CH_NONE);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_crc),         cmocka_unit_test(test_round_trip),
        cmocka_unit_test(test_corrupted),   cmocka_unit_test(test_truncated),
        cmocka_unit_test(test_garbage_between), cmocka_unit_test(test_overlong),
        cmocka_unit_test(test_channels),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

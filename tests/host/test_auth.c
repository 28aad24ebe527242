/* The nodes' message authentication (cov/siphash.h, cov/auth.h): SipHash-2-4
 * against the published test vectors of its reference implementation (key
 * 00 01 .. 0f, the messages 00 01 .. of 0 to 63 bytes; the tags' bytes as
 * the reference prints them) and against libsodium's
 * crypto_shorthash_siphash24 on random keys and inputs, split at random
 * into pieces; then signing, tampering and the replay window. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include <cmocka.h>
#include <sodium.h>

#include "cov/auth.h"
#include "cov/rng.h"
#include "cov/siphash.h"

static const char *const vectors[64] = {
    "310e0edd47db6f72", "fd67dc93c539f874", "5a4fa9d909806c0d", "2d7efbd796666785",
    "b7877127e09427cf", "8da699cd64557618", "cee3fe586e46c9cb", "37d1018bf50002ab",
    "6224939a79f5f593", "b0e4a90bdf82009e", "f3b9dd94c5bb5d7a", "a7ad6b22462fb3f4",
    "fbe50e86bc8f1e75", "903d84c02756ea14", "eef27a8e90ca23f7", "e545be4961ca29a1",
    "db9bc2577fcc2a3f", "9447be2cf5e99a69", "9cd38d96f0b3c14b", "bd6179a71dc96dbb",
    "98eea21af25cd6be", "c7673b2eb0cbf2d0", "883ea3e395675393", "c8ce5ccd8c030ca8",
    "94af49f6c650adb8", "eab8858ade92e1bc", "f315bb5bb835d817", "adcf6b0763612e2f",
    "a5c91da7acaa4dde", "716595876650a2a6", "28ef495c53a387ad", "42c341d8fa92d832",
    "ce7cf2722f512771", "e37859f94623f3a7", "381205bb1ab0e012", "ae97a10fd434e015",
    "b4a31508beff4d31", "81396229f0907902", "4d0cf49ee5d4dcca", "5c73336a76d8bf9a",
    "d0a704536ba93e0e", "925958fcd6420cad", "a915c29bc8067318", "952b79f3bc0aa6d4",
    "f21df2e41d4535f9", "87577519048f53a9", "10a56cf5dfcd9adb", "eb75095ccd986cd0",
    "51a9cb9ecba312e6", "96afadfc2ce666c7", "72fe52975a4364ee", "5a1645b276d592a1",
    "b274cb8ebf87870a", "6f9bb4203de7b381", "eaecb2a30b22a87f", "9924a43cc1315724",
    "bd838d3aafbf8db7", "0b1a2a3265d51aea", "135079a3231ce660", "932b2846e4d70666",
    "e1915f5cb1eca46c", "f325965ca16d629f", "575ff28e60381be5", "724506eb4c328a95",
};

static void tag_bytes(uint64_t tag, char out[17])
{
    for (int k = 0; k < 8; k++)
        snprintf(out + 2 * k, 3, "%02x", (unsigned)(tag >> (8 * k)) & 0xffu);
}

static void test_vectors(void **state)
{
    (void)state;
    uint8_t key[16], msg[64];
    for (int k = 0; k < 16; k++)
        key[k] = (uint8_t)k;
    for (int k = 0; k < 64; k++)
        msg[k] = (uint8_t)k;
    for (int len = 0; len < 64; len++) {
        char got[17];
        tag_bytes(cov_siphash24(key, msg, (size_t)len), got);
        assert_string_equal(got, vectors[len]);
        /* byte by byte through the incremental interface: the same */
        cov_siphash s;
        cov_siphash_init(&s, key);
        for (int k = 0; k < len; k++)
            cov_siphash_update(&s, msg + k, 1);
        tag_bytes(cov_siphash_final(&s), got);
        assert_string_equal(got, vectors[len]);
    }
}

static void test_libsodium(void **state)
{
    (void)state;
    assert_true(sodium_init() >= 0);
    assert_int_equal(crypto_shorthash_siphash24_KEYBYTES, COV_SIPHASH_KEY_SIZE);
    assert_int_equal(crypto_shorthash_siphash24_BYTES, 8);
    cov_rng r;
    cov_rng_seed(&r, 22, 3);
    static uint8_t msg[4096];
    for (int trial = 0; trial < 3000; trial++) {
        uint8_t key[16], want[8];
        for (int k = 0; k < 16; k++)
            key[k] = (uint8_t)cov_rng_next(&r);
        size_t len = trial < 600 ? (size_t)trial % 300 : cov_rng_next(&r) % sizeof msg;
        for (size_t k = 0; k < len; k++)
            msg[k] = (uint8_t)cov_rng_next(&r);
        crypto_shorthash_siphash24(want, msg, len, key);
        uint64_t w = 0;
        for (int k = 0; k < 8; k++)
            w |= (uint64_t)want[k] << (8 * k);
        assert_true(cov_siphash24(key, msg, len) == w);
        /* in random pieces */
        cov_siphash s;
        cov_siphash_init(&s, key);
        for (size_t at = 0; at < len;) {
            size_t piece = 1 + cov_rng_next(&r) % 20;
            if (piece > len - at)
                piece = len - at;
            cov_siphash_update(&s, msg + at, piece);
            at += piece;
        }
        assert_true(cov_siphash_final(&s) == w);
    }
}

static const uint8_t key_a[16] = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16};
static const uint8_t key_b[16] = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 17};

static void test_sign_verify(void **state)
{
    (void)state;
    static cov_auth tx, rx;
    cov_auth_init(&tx, key_a, cov_auth_link(-1));
    cov_auth_init(&rx, key_a, cov_auth_link(0));
    uint8_t buf[64 + COV_AUTH_TRAILER];
    for (int k = 0; k < 64; k++)
        buf[k] = (uint8_t)(k * 7);
    /* too little room for the trailer */
    assert_int_equal(cov_auth_sign(&tx, "COV_STATE", buf, 64, 64 + COV_AUTH_TRAILER - 1, 5), -1);
    int len = cov_auth_sign(&tx, "COV_STATE", buf, 64, (int)sizeof buf, 1000);
    assert_int_equal(len, 64 + COV_AUTH_TRAILER);
    assert_int_equal(buf[64], 0);  /* the simulator's link */
    assert_int_equal(buf[71], 1000 & 0xff);
    int link;
    uint64_t stamp;
    assert_int_equal(cov_auth_verify(key_a, "COV_STATE", buf, len, &link, &stamp), 64);
    assert_int_equal(link, 0);
    assert_true(stamp == 1000);
    /* another key, another channel, a flipped bit anywhere: refused */
    assert_int_equal(cov_auth_verify(key_b, "COV_STATE", buf, len, &link, &stamp), -1);
    assert_int_equal(cov_auth_verify(key_a, "COV_ACTION", buf, len, &link, &stamp), -1);
    for (int at = 0; at < len; at++)
        for (int bit = 0; bit < 8; bit++) {
            buf[at] ^= (uint8_t)(1u << bit);
            assert_int_equal(cov_auth_verify(key_a, "COV_STATE", buf, len, &link, &stamp), -1);
            buf[at] ^= (uint8_t)(1u << bit);
        }
    /* cut short or too short for a trailer */
    assert_int_equal(cov_auth_verify(key_a, "COV_STATE", buf, len - 1, &link, &stamp), -1);
    assert_int_equal(cov_auth_verify(key_a, "COV_STATE", buf, COV_AUTH_TRAILER - 1, &link, &stamp), -1);
    assert_int_equal(cov_auth_accept(&rx, "COV_STATE", buf, len), 64);
    assert_int_equal(rx.bad, 0);
    /* an empty message signs too */
    uint8_t e[COV_AUTH_TRAILER];
    assert_int_equal(cov_auth_sign(&tx, "X", e, 0, (int)sizeof e, 0), COV_AUTH_TRAILER);
    assert_int_equal(cov_auth_verify(key_a, "X", e, COV_AUTH_TRAILER, &link, &stamp), 0);
    assert_true(stamp == 1001); /* never older than the last one signed */
}

static void test_stamps(void **state)
{
    (void)state;
    static cov_auth tx;
    cov_auth_init(&tx, key_a, 3);
    uint8_t buf[8 + COV_AUTH_TRAILER] = {0};
    uint64_t prev = 0;
    /* a clock that stands still or steps back: the stamps still increase */
    const uint64_t clock[] = {50, 50, 40, 0, 51, 100, 99, 100};
    for (size_t k = 0; k < sizeof clock / sizeof clock[0]; k++) {
        int len = cov_auth_sign(&tx, "COV_ACTION", buf, 8, (int)sizeof buf, clock[k]);
        int link;
        uint64_t stamp;
        assert_int_equal(cov_auth_verify(key_a, "COV_ACTION", buf, len, &link, &stamp), 8);
        assert_int_equal(link, 3);
        assert_true(stamp > prev);
        assert_true(stamp >= clock[k]);
        prev = stamp;
    }
}

static void test_replay_window(void **state)
{
    (void)state;
    static cov_auth sim, d0, d1, rx;
    cov_auth_init(&sim, key_a, cov_auth_link(-1));
    cov_auth_init(&d0, key_a, cov_auth_link(0));
    cov_auth_init(&d1, key_a, cov_auth_link(1));
    cov_auth_init(&rx, key_a, cov_auth_link(1));
    uint8_t s1[20 + COV_AUTH_TRAILER], s2[20 + COV_AUTH_TRAILER], h[20 + COV_AUTH_TRAILER];
    uint8_t a0[20 + COV_AUTH_TRAILER], a1[20 + COV_AUTH_TRAILER];
    memset(s1, 1, sizeof s1);
    memset(s2, 2, sizeof s2);
    memset(h, 3, sizeof h);
    int l1 = cov_auth_sign(&sim, "COV_STATE", s1, 20, (int)sizeof s1, 100);
    int lh = cov_auth_sign(&sim, "COV_HEARTBEAT", h, 20, (int)sizeof h, 101);
    int l2 = cov_auth_sign(&sim, "COV_STATE", s2, 20, (int)sizeof s2, 102);
    /* the heartbeat read before the state sent before it (another bus):
     * both pass, each channel has its own window */
    assert_int_equal(cov_auth_accept(&rx, "COV_HEARTBEAT", h, lh), 20);
    assert_int_equal(cov_auth_accept(&rx, "COV_STATE", s1, l1), 20);
    /* a replay, of the last one or an older one, fails */
    assert_int_equal(cov_auth_accept(&rx, "COV_STATE", s1, l1), COV_AUTH_REPLAY);
    assert_int_equal(cov_auth_accept(&rx, "COV_HEARTBEAT", h, lh), COV_AUTH_REPLAY);
    assert_int_equal(cov_auth_accept(&rx, "COV_STATE", s2, l2), 20);
    assert_int_equal(cov_auth_accept(&rx, "COV_STATE", s1, l1), COV_AUTH_REPLAY);
    assert_int_equal(cov_auth_accept(&rx, "COV_STATE", s2, l2), COV_AUTH_REPLAY);
    assert_int_equal(rx.replayed, 4);
    assert_int_equal(rx.bad, 0);
    /* senders' windows are their own: drone 1's stamp 50 after the
     * simulator's 102 passes */
    memset(a0, 4, sizeof a0);
    memset(a1, 5, sizeof a1);
    int la1 = cov_auth_sign(&d1, "COV_ACTION", a1, 20, (int)sizeof a1, 50);
    int la0 = cov_auth_sign(&d0, "COV_ACTION", a0, 20, (int)sizeof a0, 60);
    assert_int_equal(cov_auth_accept(&rx, "COV_ACTION", a0, la0), 20);
    assert_int_equal(cov_auth_accept(&rx, "COV_ACTION", a1, la1), 20);
    /* a replayed message re-signed by a stranger (another key) with a newer
     * stamp: bad, and the window does not move */
    static cov_auth other;
    cov_auth_init(&other, key_b, cov_auth_link(-1));
    memcpy(s1, s2, 20);
    int lo = cov_auth_sign(&other, "COV_STATE", s1, 20, (int)sizeof s1, 1u << 30);
    assert_int_equal(cov_auth_accept(&rx, "COV_STATE", s1, lo), COV_AUTH_BAD);
    assert_int_equal(rx.bad, 1);
    uint8_t s3[20 + COV_AUTH_TRAILER];
    memset(s3, 6, sizeof s3);
    int l3 = cov_auth_sign(&sim, "COV_STATE", s3, 20, (int)sizeof s3, 103);
    assert_int_equal(cov_auth_accept(&rx, "COV_STATE", s3, l3), 20);
    /* a link id beyond the team (the stamp and link bytes are covered by
     * the tag: changing them is tampering) */
    s3[20] = 0xff;
    assert_int_equal(cov_auth_accept(&rx, "COV_STATE", s3, l3), COV_AUTH_BAD);
    static cov_auth far;
    cov_auth_init(&far, key_a, COV_AUTH_LINKS);
    memset(s3, 6, sizeof s3);
    l3 = cov_auth_sign(&far, "COV_STATE", s3, 20, (int)sizeof s3, 500);
    assert_int_equal(cov_auth_accept(&rx, "COV_STATE", s3, l3), COV_AUTH_BAD);
}

static void test_slots(void **state)
{
    (void)state;
    assert_int_equal(cov_auth_slot("other"), 0);
    assert_int_equal(cov_auth_slot("COV_STATEX"), 0);
    assert_int_equal(cov_auth_slot("COV_STAT"), 0);
    const char *names[] = {"COV_STATE", "COV_ACTION", "COV_DIGEST", "COV_HEARTBEAT",
                           "COV_THETA", "COV_RECOVER", "COV_EPISODE", "COV_EVAL", "COV_RUN"};
    for (int k = 0; k < 9; k++)
        assert_int_equal(cov_auth_slot(names[k]), k + 1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_vectors),      cmocka_unit_test(test_libsodium),
        cmocka_unit_test(test_sign_verify),  cmocka_unit_test(test_stamps),
        cmocka_unit_test(test_replay_window), cmocka_unit_test(test_slots),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

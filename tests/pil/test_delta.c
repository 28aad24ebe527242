/* Delta frames of the serial link (cov/delta.h): the codec rebuilds every
 * message bit for bit (any base, any edit, longer and shorter messages,
 * long runs), and only when shorter; a link of sender and receiver over
 * frames with losses delivers exactly the messages sent or drops them, and
 * recovers at the first resend; a delta against another base, or a broken
 * one, is refused, never rebuilt into another message. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "cov/delta.h"
#include "cov/frame.h"
#include "cov/msgs.h"
#include "cov/rng.h"
#include "cov/seal.h"

static uint8_t base[COV_DELTA_MSG_MAX], msg[COV_DELTA_MSG_MAX], out[COV_DELTA_MSG_MAX];
static uint8_t delta[COV_DELTA_MSG_MAX + COV_DELTA_HEAD];

static void fill(cov_rng *r, uint8_t *p, int len)
{
    for (int k = 0; k < len; k++)
        p[k] = (uint8_t)cov_rng_next(r);
}

/* msg = base with `edits` runs of changed bytes, each up to `run` long */
static void edit(cov_rng *r, int mlen, int edits, int run)
{
    for (int e = 0; e < edits && mlen > 0; e++) {
        int at = (int)(cov_rng_next(r) % (uint32_t)mlen);
        int n = 1 + (int)(cov_rng_next(r) % (uint32_t)run);
        for (int k = at; k < at + n && k < mlen; k++)
            msg[k] = (uint8_t)(msg[k] + 1u + cov_rng_next(r) % 255u);
    }
}

static void test_codec(void **state)
{
    (void)state;
    cov_rng r;
    cov_rng_seed(&r, 11, 1);
    int deltas = 0;
    for (int t = 0; t < 20000; t++) {
        int blen = 1 + (int)(cov_rng_next(&r) % COV_DELTA_MSG_MAX);
        int mlen = t % 3 ? blen : (int)(cov_rng_next(&r) % (COV_DELTA_MSG_MAX + 1u));
        fill(&r, base, blen);
        memcpy(msg, base, (size_t)(mlen < blen ? mlen : blen));
        if (mlen > blen)
            fill(&r, msg + blen, mlen - blen);
        edit(&r, mlen, (int)(cov_rng_next(&r) % 12u), t % 5 ? 4 : 300);
        int n = cov_delta_encode(base, blen, msg, mlen, delta, (int)sizeof delta);
        if (n < 0)
            continue;
        deltas++;
        assert_true(n < mlen);
        assert_int_equal(delta[0], base[blen - 1]);
        memset(out, 0xA5, sizeof out);
        assert_int_equal(cov_delta_apply(base, blen, delta, n, out, (int)sizeof out), mlen);
        assert_memory_equal(out, msg, (size_t)mlen);
    }
    assert_true(deltas > 10000);
    /* a message equal to its base: the header alone */
    fill(&r, base, 200);
    assert_int_equal(cov_delta_encode(base, 200, base, 200, delta, (int)sizeof delta),
                     COV_DELTA_HEAD);
    assert_int_equal(cov_delta_apply(base, 200, delta, COV_DELTA_HEAD, out, (int)sizeof out), 200);
    assert_memory_equal(out, base, 200);
    /* all new: no shorter, so none */
    memcpy(msg, base, 200);
    for (int k = 0; k < 200; k++)
        msg[k] ^= 0xFF;
    assert_int_equal(cov_delta_encode(base, 200, msg, 200, delta, (int)sizeof delta), -1);
    /* no base at all, and a message longer than a short output: none */
    assert_int_equal(cov_delta_encode(base, 0, msg, 100, delta, (int)sizeof delta), -1);
    memcpy(msg, base, 200);
    msg[150] ^= 1;
    assert_int_equal(cov_delta_encode(base, 200, msg, 200, delta, 4), -1);
    /* one byte changed 300 bytes in: a skip longer than 255 */
    fill(&r, base, 400);
    memcpy(msg, base, 400);
    msg[300] ^= 0x10;
    int n = cov_delta_encode(base, 400, msg, 400, delta, (int)sizeof delta);
    assert_int_equal(n, COV_DELTA_HEAD + 2 + 2 + 1);
    assert_int_equal(cov_delta_apply(base, 400, delta, n, out, (int)sizeof out), 400);
    assert_memory_equal(out, msg, 400);
}

/* A malformed delta is refused: the header cut, an op cut, a skip past the
 * base, literals past the message, a message longer than the output. */
static void test_malformed(void **state)
{
    (void)state;
    cov_rng r;
    cov_rng_seed(&r, 12, 1);
    fill(&r, base, 100);
    memcpy(msg, base, 100);
    msg[10] ^= 1;
    msg[50] ^= 2;
    int n = cov_delta_encode(base, 100, msg, 100, delta, (int)sizeof delta);
    assert_true(n > COV_DELTA_HEAD);
    for (int cut = 0; cut < n; cut++) {
        int got = cov_delta_apply(base, 100, delta, cut, out, (int)sizeof out);
        /* a cut between ops is a valid delta of another message; never a crash,
         * never past the buffers */
        assert_true(got == -1 || got == 100);
    }
    uint8_t d[16] = {0, 100, 0, 200, 1, 7}; /* skip 200 of a 100-byte base */
    assert_int_equal(cov_delta_apply(base, 100, d, 6, out, (int)sizeof out), -1);
    uint8_t e[16] = {0, 10, 0, 5, 9, 1, 2, 3, 4, 5, 6, 7, 8, 9}; /* 14 bytes in a 10-byte message */
    assert_int_equal(cov_delta_apply(base, 100, e, 14, out, (int)sizeof out), -1);
    uint8_t f[8] = {0, 50, 0}; /* 50 bytes wanted, 20 of output */
    assert_int_equal(cov_delta_apply(base, 100, f, 3, out, 20), -1);
    uint8_t g[8] = {0, 150, 0, 0, 1, 9}; /* longer than the base, its tail missing */
    assert_int_equal(cov_delta_apply(base, 100, g, 6, out, (int)sizeof out), -1);
}

/* An action of the drone at step t, sealed, as the firmware sends it. */
static int action_at(int t, uint8_t *buf)
{
    cov_msg_action a;
    memset(&a, 0, sizeof a);
    a.h.utime = (int64_t)t * 100000;
    a.h.episode = t / 700;
    a.h.step = t % 700;
    a.h.sender = 1;
    a.h.seq = t;
    a.h.run = 0x1234567890LL;
    a.action = (int8_t)(t * 7 % 6);
    a.joint = t * 13 % 36;
    a.epsilon = 0.05 + 0.9 / (1.0 + t * 1e-4);
    a.explored = (int8_t)(t % 3 == 0);
    return cov_msg_action_encode(buf, COV_DELTA_MSG_MAX, &a);
}

/* A sender and a receiver over frames that get lost: every message that
 * arrives is the one sent, and a lost one is resent whole, which the
 * receiver can always take: byte for byte the same (as a drone resends its
 * answer), or encoded anew (reencode: as the simulator's end-of-run state)
 * after cov_delta_forget. */
static void run_link(int reencode)
{
    static cov_delta tx, rx;
    cov_delta_init(&tx);
    cov_delta_init(&rx);
    cov_rng r;
    cov_rng_seed(&r, 13, 1);
    static uint8_t sent[COV_DELTA_MSG_MAX];
    int delivered = 0, bytes = 0, whole_bytes = 0, lost = 0;
    for (int t = 0; t < 5000; t++) {
        int len = action_at(t, sent);
        assert_true(len > 0);
        for (int attempt = 0;; attempt++) {
            if (attempt > 0 && reencode) {
                sent[35] ^= (uint8_t)attempt; /* another seq (its low byte), resealed */
                cov_seal(sent, len);
                cov_delta_forget(&tx, COV_CH_ACTION);
            }
            const uint8_t *p;
            int ch;
            int n = cov_delta_pack(&tx, COV_CH_ACTION, sent, len, &p, &ch);
            if (attempt > 0) /* a resend: whole */
                assert_int_equal(ch, COV_CH_ACTION);
            bytes += n;
            whole_bytes += len;
            if (cov_rng_next(&r) % 50u == 0) { /* 2% of the frames lost */
                lost++;
                continue; /* unanswered: resent */
            }
            const uint8_t *m;
            int mch;
            int got = cov_delta_unpack(&rx, ch, p, n, &m, &mch);
            assert_int_equal(got, len);
            assert_int_equal(mch, COV_CH_ACTION);
            assert_memory_equal(m, sent, (size_t)len);
            delivered++;
            break;
        }
    }
    assert_int_equal(delivered, 5000);
    assert_true(lost > 50);
    assert_int_equal(rx.st.no_base + rx.st.broken, 0);
    /* most went as deltas, and the link carried well under the whole bytes */
    assert_true(tx.st.deltas > 4 * tx.st.whole);
    assert_true(bytes * 10 < whole_bytes * 6); /* an action: 64 bytes, its delta about 34 */
}

static void test_link(void **state)
{
    (void)state;
    run_link(0);
    run_link(1);
    /* a channel with no deltas passes unchanged, and is no base */
    static cov_delta tx, rx;
    cov_delta_init(&tx);
    cov_delta_init(&rx);
    static uint8_t sent[64];
    const uint8_t *p;
    int ch;
    assert_int_equal(cov_delta_pack(&tx, COV_CH_HEARTBEAT, sent, 60, &p, &ch), 60);
    assert_ptr_equal(p, sent);
    assert_int_equal(ch, COV_CH_HEARTBEAT);
    const uint8_t *m;
    int mch;
    assert_int_equal(cov_delta_unpack(&rx, COV_CH_BOOT, sent, 60, &m, &mch), 60);
    assert_int_equal(mch, COV_CH_BOOT);
    assert_ptr_equal(m, sent);
    assert_int_equal(rx.st.whole + rx.st.deltas + tx.st.whole + tx.st.deltas, 0);
}

/* Every single-bit error in a delta's payload is refused (the frame's CRC
 * would catch it first; the message's seal catches it too, and a wrong
 * base_tag is no base), and the base stays usable. */
static void test_refused(void **state)
{
    (void)state;
    static cov_delta tx, rx;
    cov_delta_init(&tx);
    cov_delta_init(&rx);
    static uint8_t a[COV_DELTA_MSG_MAX], b[COV_DELTA_MSG_MAX], bad[COV_DELTA_MSG_MAX + 8];
    int la = action_at(100, a), lb = action_at(101, b);
    const uint8_t *p, *m;
    int ch, mch;
    int n = cov_delta_pack(&tx, COV_CH_ACTION, a, la, &p, &ch);
    assert_int_equal(ch, COV_CH_ACTION); /* no base yet: whole */
    assert_int_equal(cov_delta_unpack(&rx, ch, p, n, &m, &mch), la);
    n = cov_delta_pack(&tx, COV_CH_ACTION, b, lb, &p, &ch);
    assert_int_equal(ch, COV_CH_ACTION | COV_CH_DELTA);
    assert_true(n * 3 < lb * 2);
    memcpy(bad, p, (size_t)n);
    static cov_delta keep;
    keep = rx;
    for (int k = 0; k < n; k++) {
        for (int bit = 0; bit < 8; bit++) {
            bad[k] ^= (uint8_t)(1u << bit);
            rx = keep;
            assert_int_equal(cov_delta_unpack(&rx, ch, bad, n, &m, &mch), -1);
            assert_int_equal(rx.st.no_base + rx.st.broken, keep.st.no_base + keep.st.broken + 1);
            bad[k] ^= (uint8_t)(1u << bit);
        }
    }
    rx = keep;
    assert_int_equal(cov_delta_unpack(&rx, ch, bad, n, &m, &mch), lb);
    assert_memory_equal(m, b, (size_t)lb);
    /* a delta on a channel that has none, and one shorter than its header */
    assert_int_equal(cov_delta_unpack(&rx, COV_CH_HEARTBEAT | COV_CH_DELTA, bad, n, &m, &mch),
                     -1);
    assert_int_equal(cov_delta_unpack(&rx, COV_CH_ACTION | COV_CH_DELTA, bad, 2, &m, &mch), -1);
    /* the receiver holds another base (it lost a message): no base; the
     * same message as its base, framed anew (a resend), is the same base */
    static cov_delta rx2;
    cov_delta_init(&rx2);
    static uint8_t c[COV_DELTA_MSG_MAX];
    int lc = action_at(99, c);
    n = cov_delta_pack(&tx, COV_CH_ACTION, a, la, &p, &ch);
    assert_int_equal(cov_delta_unpack(&rx2, COV_CH_ACTION, c, lc, &m, &mch), lc);
    n = cov_delta_pack(&tx, COV_CH_ACTION, b, lb, &p, &ch);
    assert_int_equal(ch, COV_CH_ACTION | COV_CH_DELTA);
    assert_int_equal(cov_delta_unpack(&rx2, ch, p, n, &m, &mch), -1);
    assert_int_equal(rx2.st.no_base, 1);
    cov_delta_init(&rx2);
    assert_int_equal(cov_delta_unpack(&rx2, COV_CH_ACTION, a, la, &m, &mch), la);
    assert_int_equal(cov_delta_unpack(&rx2, ch, p, n, &m, &mch), lb);
    assert_memory_equal(m, b, (size_t)lb);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_codec),
        cmocka_unit_test(test_malformed),
        cmocka_unit_test(test_link),
        cmocka_unit_test(test_refused),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

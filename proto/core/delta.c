/* Delta frames on the serial link (cov/delta.h). */
#include "cov/delta.h"

#include <string.h>

#include "cov/frame.h"
#include "cov/seal.h"

int cov_delta_channel(int channel)
{
    switch (channel) {
    case COV_CH_STATE:
        return 0;
    case COV_CH_ACTION:
        return 1;
    case COV_CH_DIGEST:
        return 2;
    default:
        return -1;
    }
}

void cov_delta_init(cov_delta *d)
{
    memset(d, 0, sizeof *d);
}

/* byte k of the message differs from the base (or the base has none) */
static int differs(const uint8_t *base, int blen, const uint8_t *msg, int k)
{
    return k >= blen || msg[k] != base[k];
}

int cov_delta_encode(const uint8_t *base, int blen, const uint8_t *msg, int mlen, uint8_t *out,
                     int cap)
{
    if (mlen < 0 || mlen > 0xFFFF || blen < 1 || cap < COV_DELTA_HEAD)
        return -1;
    int o = 0;
    out[o++] = base[blen - 1];
    out[o++] = (uint8_t)(mlen & 0xFF);
    out[o++] = (uint8_t)(mlen >> 8);
    int i = 0;
    while (i < mlen) {
        int s = i; /* the run of equal bytes */
        while (s < mlen && !differs(base, blen, msg, s))
            s++;
        if (s == mlen && mlen <= blen)
            break; /* the rest is the base's */
        /* the run of new bytes, through gaps of at most 2 equal bytes (an
         * op costs 2) */
        int e = s;
        for (;;) {
            while (e < mlen && differs(base, blen, msg, e))
                e++;
            int g = e;
            while (g < mlen && g - e < 3 && !differs(base, blen, msg, g))
                g++;
            if (g < mlen && g - e <= 2 && differs(base, blen, msg, g)) {
                e = g;
                continue;
            }
            break;
        }
        int skip = s - i, count = e - s;
        while (skip > 255) {
            if (o + 2 > cap)
                return -1;
            out[o++] = 255;
            out[o++] = 0;
            skip -= 255;
        }
        const uint8_t *lit = msg + s;
        do {
            int c = count > 255 ? 255 : count;
            if (o + 2 + c > cap)
                return -1;
            out[o++] = (uint8_t)skip;
            out[o++] = (uint8_t)c;
            memcpy(out + o, lit, (size_t)c);
            o += c;
            lit += c;
            count -= c;
            skip = 0;
        } while (count > 0);
        i = e;
        if (o >= mlen)
            return -1; /* no shorter than the message */
    }
    return o < mlen ? o : -1;
}

int cov_delta_apply(const uint8_t *base, int blen, const uint8_t *delta, int dlen, uint8_t *out,
                    int cap)
{
    if (dlen < COV_DELTA_HEAD)
        return -1;
    const int mlen = delta[1] | (delta[2] << 8);
    if (mlen > cap)
        return -1;
    int i = 0, at = COV_DELTA_HEAD;
    while (at < dlen) {
        if (at + 2 > dlen)
            return -1;
        const int skip = delta[at], count = delta[at + 1];
        at += 2;
        if ((skip > 0 && i + skip > blen) || i + skip + count > mlen || at + count > dlen)
            return -1;
        memcpy(out + i, base + i, (size_t)skip);
        i += skip;
        memcpy(out + i, delta + at, (size_t)count);
        i += count;
        at += count;
    }
    if (mlen > blen && i < mlen)
        return -1; /* the base is too short for the rest */
    memcpy(out + i, base + i, (size_t)(mlen - i));
    return mlen;
}

int cov_delta_pack(cov_delta *d, int channel, const uint8_t *msg, int len,
                   const uint8_t **payload, int *frame_channel)
{
    *payload = msg;
    *frame_channel = channel;
    const int slot = cov_delta_channel(channel);
    if (slot < 0)
        return len;
    cov_delta_base *b = &d->base[slot];
    int n = -1;
    /* a resend (equal to the base) goes whole: its first copy may be lost */
    const int resend = len == b->len && !memcmp(msg, b->buf, (size_t)len);
    if (b->len > 0 && len <= COV_DELTA_MSG_MAX && !resend)
        n = cov_delta_encode(b->buf, b->len, msg, len, d->work, (int)sizeof d->work);
    if (n > 0) {
        *payload = d->work;
        *frame_channel = channel | COV_CH_DELTA;
        d->st.deltas++;
    } else {
        d->st.whole++;
    }
    if (len <= COV_DELTA_MSG_MAX) {
        memcpy(b->buf, msg, (size_t)len);
        b->len = len;
    } else {
        b->len = 0;
    }
    return n > 0 ? n : len;
}

void cov_delta_forget(cov_delta *d, int channel)
{
    const int slot = cov_delta_channel(channel);
    if (slot >= 0)
        d->base[slot].len = 0;
}

int cov_delta_unpack(cov_delta *d, int frame_channel, const uint8_t *payload, int len,
                     const uint8_t **msg, int *channel)
{
    const int ch = frame_channel & ~COV_CH_DELTA;
    const int slot = frame_channel & 0x80 ? -1 : cov_delta_channel(ch);
    *msg = payload;
    *channel = frame_channel;
    if (!(frame_channel & COV_CH_DELTA) || frame_channel & 0x80) {
        if (slot >= 0) { /* a whole message of a delta channel: the new base */
            cov_delta_base *b = &d->base[slot];
            d->st.whole++;
            if (len > 0 && len <= COV_DELTA_MSG_MAX) {
                memcpy(b->buf, payload, (size_t)len);
                b->len = len;
            } else {
                b->len = 0;
            }
        }
        return len;
    }
    *channel = ch;
    if (slot < 0 || len < COV_DELTA_HEAD) {
        d->st.broken++;
        return -1;
    }
    cov_delta_base *b = &d->base[slot];
    if (b->len == 0 || payload[0] != b->buf[b->len - 1]) {
        d->st.no_base++;
        return -1;
    }
    int n = cov_delta_apply(b->buf, b->len, payload, len, d->work, COV_DELTA_MSG_MAX);
    if (n < 12 || !cov_sealed(d->work, n)) {
        d->st.broken++;
        return -1;
    }
    memcpy(b->buf, d->work, (size_t)n);
    b->len = n;
    d->st.deltas++;
    *msg = b->buf;
    return n;
}

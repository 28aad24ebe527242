/* COBS framing with a CRC-32 for the serial link (cov/frame.h). */
#include "cov/frame.h"

#include "cov/crc32.h"

#include <string.h>

static const char *const names[COV_CH_LCM_LAST + 1] = {
    NULL, "COV_STATE", "COV_ACTION", "COV_DIGEST", "COV_HEARTBEAT", "COV_THETA", "COV_RECOVER",
};

const char *cov_channel_name(int id)
{
    return id > 0 && id <= COV_CH_LCM_LAST ? names[id] : NULL;
}

int cov_channel_id(const char *name)
{
    for (int k = 1; name && k <= COV_CH_LCM_LAST; k++) {
        const char *a = name, *b = names[k];
        while (*a && *a == *b) {
            a++;
            b++;
        }
        if (*a == *b)
            return k;
    }
    return COV_CH_NONE;
}

/* COBS encoding of the body seq | channel | payload | crc, read through
 * body_at so that the payload is never copied. */
typedef struct body {
    uint8_t head[2];
    const uint8_t *payload;
    int len;
    uint8_t crc[4];
} body;

static uint8_t body_at(const body *b, int i)
{
    if (i < 2)
        return b->head[i];
    if (i < 2 + b->len)
        return b->payload[i - 2];
    return b->crc[i - 2 - b->len];
}

int cov_frame_encode(uint8_t seq, uint8_t channel, const void *payload, int len, uint8_t *out,
                     int cap)
{
    if (len < 0 || len > COV_FRAME_PAYLOAD_MAX || (len > 0 && !payload))
        return -1;
    body b;
    b.head[0] = seq;
    b.head[1] = channel;
    b.payload = payload;
    b.len = len;
    uint32_t c = cov_crc32(0, b.head, 2);
    c = cov_crc32(c, payload, (size_t)len);
    for (int k = 0; k < 4; k++)
        b.crc[k] = (uint8_t)(c >> (8 * k));
    const int n = len + 6;
    if (cap < n + n / 254 + 3)
        return -1;
    int o = 0;
    out[o++] = 0;
    int code_at = o++;
    uint8_t code = 1;
    for (int i = 0; i < n; i++) {
        uint8_t v = body_at(&b, i);
        if (v == 0) {
            out[code_at] = code;
            code_at = o++;
            code = 1;
        } else {
            out[o++] = v;
            if (++code == 0xFF) {
                out[code_at] = code;
                code_at = o++;
                code = 1;
            }
        }
    }
    out[code_at] = code;
    out[o++] = 0;
    return o;
}

void cov_frame_rx_init(cov_frame_rx *r, uint8_t *buf, int cap)
{
    memset(r, 0, sizeof *r);
    r->buf = buf;
    r->cap = cap;
}

/* Decodes buf[0 .. len) in place; the body's length, or -1 if the stuffing
 * is broken (a code that points past the end). */
static int cobs_decode(uint8_t *buf, int len)
{
    int in = 0, out = 0;
    while (in < len) {
        int code = buf[in++];
        if (code == 0 || in + code - 1 > len)
            return -1;
        for (int k = 1; k < code; k++)
            buf[out++] = buf[in++];
        if (code < 0xFF && in < len)
            buf[out++] = 0;
    }
    return out;
}

int cov_frame_rx_byte(cov_frame_rx *r, uint8_t byte)
{
    r->st.bytes++;
    if (byte != 0) {
        if (r->overrun)
            return 0;
        if (r->len >= r->cap) {
            r->overrun = 1;
            r->st.overruns++;
            r->len = 0;
            return 0;
        }
        r->buf[r->len++] = byte;
        return 0;
    }
    /* a zero ends a frame */
    int len = r->len;
    r->len = 0;
    if (r->overrun) {
        r->overrun = 0;
        return 0;
    }
    if (len == 0)
        return 0; /* the leading zero of a frame, or idle zeros */
    int n = cobs_decode(r->buf, len);
    if (n < 0) {
        r->st.cobs_errors++;
        return 0;
    }
    if (n < 6) {
        r->st.short_frames++;
        return 0;
    }
    uint32_t got = (uint32_t)r->buf[n - 4] | ((uint32_t)r->buf[n - 3] << 8) |
                   ((uint32_t)r->buf[n - 2] << 16) | ((uint32_t)r->buf[n - 1] << 24);
    if (cov_crc32(0, r->buf, (size_t)(n - 4)) != got) {
        r->st.crc_errors++;
        return 0;
    }
    r->seq = r->buf[0];
    r->channel = r->buf[1];
    if (r->have_seq)
        r->st.lost += (uint8_t)(r->seq - r->next_seq);
    r->have_seq = 1;
    r->next_seq = (uint8_t)(r->seq + 1u);
    r->payload = r->buf + 2;
    r->payload_len = n - 6;
    r->st.frames++;
    return 1;
}

/* Received bytes are checked against the exact size of a valid message, and
 * against the CRC-32 its sender put in its last field, before LCM's
 * generated decoder sees them: the decoder allocates the arrays and strings
 * whose lengths it reads from the packet, so a corrupted length must never
 * reach it, and a corrupted value must never be learned from. */
#include <stdint.h>
#include <string.h>

#include "cov/seal.h"
#include "cov/types.h"
#include "cov/wire.h"
#include "cov_action_t.h"
#include "cov_digest_t.h"
#include "cov_heartbeat_t.h"
#include "cov_recover_t.h"
#include "cov_state_t.h"
#include "cov_theta_t.h"

int cov_wire_state_size(int n, int levels, int words)
{
    int16_t xs[COV_MAX_DRONES] = {0};
    double r[COV_MAX_DRONES] = {0};
    cov_state_t m;
    memset(&m, 0, sizeof m);
    m.n_drones = (int8_t)n;
    m.x = m.y = m.z = xs;
    m.start_x = m.start_y = m.start_z = xs;
    m.reward = r;
    /* the arrays' contents do not change the size: the counts do */
    return cov_state_t_encoded_size(&m) + 2 * levels + 16 * words; /* two planes */
}

int cov_wire_action_size(void)
{
    cov_action_t m;
    memset(&m, 0, sizeof m);
    return cov_action_t_encoded_size(&m);
}

int cov_wire_digest_size(int n)
{
    int64_t d[COV_MAX_DRONES] = {0};
    cov_digest_t m;
    memset(&m, 0, sizeof m);
    m.n_drones = (int8_t)n;
    m.digest = d;
    return cov_digest_t_encoded_size(&m);
}

int cov_wire_theta_size(int count)
{
    static const double zero[1] = {0};
    cov_theta_t m;
    memset(&m, 0, sizeof m);
    m.count = 0;
    m.values = (double *)(uintptr_t)zero;
    return cov_theta_t_encoded_size(&m) + 8 * count;
}

/* recover_t: fingerprint, utime, episode, step, sender, seq, run, then an
 * int16 length, the bytes, the crc. */
#define RECOVER_LEN_AT (8 + 8 + 4 + 4 + 4 + 8 + 8)

int cov_wire_recover_ok(const void *data, int len)
{
    if (len < RECOVER_LEN_AT + 2 + 4 || len > RECOVER_LEN_AT + 2 + COV_WIRE_RECOVER_MAX + 4)
        return 0;
    const unsigned char *b = (const unsigned char *)data + RECOVER_LEN_AT;
    int n = (int)(int16_t)(((unsigned)b[0] << 8) | b[1]);
    return n >= 0 && n <= COV_WIRE_RECOVER_MAX && len == RECOVER_LEN_AT + 2 + n + 4 &&
           cov_sealed(data, len);
}

/* Where the n_drones byte of an encoded message is: the first byte in which
 * the encodings for 1 and 2 drones differ (every field before it is the
 * same), found once from the generated encoder rather than counted by hand. */
static int count_at(int (*encode)(unsigned char *buf, int cap, int n))
{
    unsigned char a[512], b[512];
    int la = encode(a, (int)sizeof a, 1), lb = encode(b, (int)sizeof b, 2);
    for (int k = 0; k < la && k < lb; k++)
        if (a[k] != b[k])
            return k;
    return -1;
}

static int encode_state(unsigned char *buf, int cap, int n)
{
    int16_t xs[COV_MAX_DRONES] = {0};
    double r[COV_MAX_DRONES] = {0};
    cov_state_t m;
    memset(&m, 0, sizeof m);
    m.n_drones = (int8_t)n;
    m.x = m.y = m.z = xs;
    m.start_x = m.start_y = m.start_z = xs;
    m.reward = r;
    return cov_state_t_encode(buf, 0, cap, &m);
}

static int encode_digest(unsigned char *buf, int cap, int n)
{
    int64_t d[COV_MAX_DRONES] = {0};
    cov_digest_t m;
    memset(&m, 0, sizeof m);
    m.n_drones = (int8_t)n;
    m.digest = d;
    return cov_digest_t_encode(buf, 0, cap, &m);
}

static int count_ok(const void *data, int len, int n, int at)
{
    return at >= 0 && at < len && ((const signed char *)data)[at] == n;
}

static int be16_at(const void *data, int at)
{
    const unsigned char *b = (const unsigned char *)data + at;
    return (int)(int16_t)(((unsigned)b[0] << 8) | b[1]);
}

int cov_wire_state_ok(const void *data, int len, int n, int levels, int words)
{
    static int at = -2;
    if (at == -2)
        at = count_at(encode_state);
    if (levels < 0 || words < 0 || !cov_wire_ok(data, len, cov_wire_state_size(n, levels, words)) ||
        !count_ok(data, len, n, at))
        return 0;
    /* the camera's counts, after starts_inc: n_levels, half, n_words, the
     * images, the crc */
    const int base = cov_wire_state_size(n, 0, 0);
    return be16_at(data, base - 8) == levels && be16_at(data, base - 6 + 2 * levels) == words;
}

int cov_wire_digest_ok(const void *data, int len, int n)
{
    static int at = -2;
    if (at == -2)
        at = count_at(encode_digest);
    return cov_wire_ok(data, len, cov_wire_digest_size(n)) && count_ok(data, len, n, at);
}

/* heartbeat_t: fingerprint, utime, episode, step, sender, seq, run, then the
 * status string (int32 length with its NUL, the bytes), then four int64. */
#define HB_STRING_AT (8 + 8 + 4 + 4 + 4 + 8 + 8)
#define HB_TAIL (4 * 8 + 4)

int cov_wire_heartbeat_ok(const void *data, int len)
{
    if (len < HB_STRING_AT + 4 + 1 + HB_TAIL || len > HB_STRING_AT + 4 + COV_WIRE_STATUS_MAX + HB_TAIL)
        return 0;
    const unsigned char *b = (const unsigned char *)data + HB_STRING_AT;
    uint32_t slen = ((uint32_t)b[0] << 24) | ((uint32_t)b[1] << 16) | ((uint32_t)b[2] << 8) | b[3];
    if (slen < 1 || (int64_t)slen != (int64_t)len - HB_STRING_AT - 4 - HB_TAIL)
        return 0;
    return b[4 + slen - 1] == 0 && cov_sealed(data, len); /* NUL-terminated, intact */
}

int cov_wire_ok(const void *data, int len, int size)
{
    return len == size && cov_sealed(data, len);
}

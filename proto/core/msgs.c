/* LCM's wire format for the drone's messages, without malloc (cov/msgs.h). */
#include "cov/msgs.h"

#include <string.h>

#include "cov/frame.h"
#include "cov/seal.h"

/* ---- a cursor over a buffer ---- */
typedef struct wr {
    uint8_t *b;
    int cap, n, bad;
} wr;

static void put(wr *w, uint64_t v, int bytes)
{
    if (w->n + bytes > w->cap) {
        w->bad = 1;
        return;
    }
    for (int k = bytes - 1; k >= 0; k--)
        w->b[w->n++] = (uint8_t)(v >> (8 * k));
}

static void put_f64(wr *w, double d)
{
    uint64_t u;
    memcpy(&u, &d, sizeof u);
    put(w, u, 8);
}

static void put_head(wr *w, uint64_t fp, const cov_msg_head *h)
{
    put(w, fp, 8);
    put(w, (uint64_t)h->utime, 8);
    put(w, (uint32_t)h->episode, 4);
    put(w, (uint32_t)h->step, 4);
    put(w, (uint32_t)h->sender, 4);
    put(w, (uint64_t)h->seq, 8);
    put(w, (uint64_t)h->run, 8);
}

/* the crc field, then the seal over everything before it */
static int finish(wr *w)
{
    put(w, 0, 4);
    if (w->bad)
        return -1;
    cov_seal(w->b, w->n);
    return w->n;
}

typedef struct rd {
    const uint8_t *b;
    int n, at;
} rd;

static uint64_t get(rd *r, int bytes)
{
    uint64_t v = 0;
    for (int k = 0; k < bytes; k++)
        v = (v << 8) | r->b[r->at++];
    return v;
}

static int16_t get16(rd *r) { return (int16_t)(uint16_t)get(r, 2); }
static int32_t get32(rd *r) { return (int32_t)(uint32_t)get(r, 4); }
static int64_t get64(rd *r) { return (int64_t)get(r, 8); }
static int8_t get8(rd *r) { return (int8_t)(uint8_t)get(r, 1); }

static double get_f64(rd *r)
{
    uint64_t u = get(r, 8);
    double d;
    memcpy(&d, &u, sizeof d);
    return d;
}

static void get_head(rd *r, cov_msg_head *h)
{
    h->utime = get64(r);
    h->episode = get32(r);
    h->step = get32(r);
    h->sender = get32(r);
    h->seq = get64(r);
    h->run = get64(r);
}

#define HEAD_SIZE (8 + 8 + 4 + 4 + 4 + 8 + 8)
_Static_assert(HEAD_SIZE == 44, "COV_MSG_STATE_SIZE counts the fingerprint and header as 44 bytes");

/* ---- sizes ---- */
int cov_msg_state_size(int n, int levels, int words)
{
    return COV_MSG_STATE_SIZE(n, levels, words);
}

int cov_msg_action_size(void)
{
    return HEAD_SIZE + 1 + 8 + 8 + 1 + 1 + 1 + 4;
}

int cov_msg_digest_size(int n)
{
    return HEAD_SIZE + 8 + 1 + 8 * n + 4;
}

int cov_msg_heartbeat_size(const char *status)
{
    int n = 0; /* bounded: no strlen, the core references only memset / memcpy */
    while (n < COV_MSG_STATUS_MAX && status[n])
        n++;
    return HEAD_SIZE + 4 + n + 1 + 4 * 8 + 4;
}

int cov_msg_theta_size(int count)
{
    return HEAD_SIZE + 1 + 4 + 8 + 8 + 8 + 4 + 4 + 8 + 4 + 8 + 5 * 4 + 8 * count + 4;
}

int cov_msg_recover_size(int len)
{
    return HEAD_SIZE + 2 + len + 4;
}

/* ---- encoders ---- */
int cov_msg_action_encode(uint8_t *buf, int cap, const cov_msg_action *m)
{
    wr w = {buf, cap, 0, 0};
    put_head(&w, COV_FP_ACTION, &m->h);
    put(&w, (uint8_t)m->action, 1);
    put(&w, (uint64_t)m->joint, 8);
    put_f64(&w, m->epsilon);
    put(&w, (uint8_t)m->explored, 1);
    put(&w, (uint8_t)m->used_lp, 1);
    put(&w, (uint8_t)m->lp_status, 1);
    return finish(&w);
}

int cov_msg_digest_encode(uint8_t *buf, int cap, const cov_msg_digest *m)
{
    if (m->n_drones < 0 || m->n_drones > COV_MAX_DRONES)
        return -1;
    wr w = {buf, cap, 0, 0};
    put_head(&w, COV_FP_DIGEST, &m->h);
    put(&w, (uint64_t)m->total_steps, 8);
    put(&w, (uint8_t)m->n_drones, 1);
    for (int j = 0; j < m->n_drones; j++)
        put(&w, (uint64_t)m->digest[j], 8);
    return finish(&w);
}

int cov_msg_heartbeat_encode(uint8_t *buf, int cap, const cov_msg_heartbeat *m)
{
    int slen = 0;
    while (slen < COV_MSG_STATUS_MAX && m->status[slen])
        slen++;
    if (slen >= COV_MSG_STATUS_MAX)
        return -1;
    wr w = {buf, cap, 0, 0};
    put_head(&w, COV_FP_HEARTBEAT, &m->h);
    put(&w, (uint32_t)(slen + 1), 4);
    for (int k = 0; k <= slen; k++)
        put(&w, (uint8_t)m->status[k], 1);
    put(&w, (uint64_t)m->ignored, 8);
    put(&w, (uint64_t)m->dropped, 8);
    put(&w, (uint64_t)m->resent, 8);
    put(&w, (uint64_t)m->rejected, 8);
    return finish(&w);
}

int cov_msg_theta_encode(uint8_t *buf, int cap, const cov_msg_theta *m, const cov_real *values)
{
    if (m->count < 0 || (m->count > 0 && !values))
        return -1;
    wr w = {buf, cap, 0, 0};
    put_head(&w, COV_FP_THETA, &m->h);
    put(&w, (uint8_t)m->purpose, 1);
    put(&w, (uint32_t)m->for_drone, 4);
    put(&w, (uint64_t)m->steps, 8);
    put(&w, (uint64_t)m->rng_state, 8);
    put(&w, (uint64_t)m->rng_inc, 8);
    put(&w, (uint32_t)m->lp_solves, 4);
    put(&w, (uint32_t)m->lp_failures, 4);
    put(&w, (uint64_t)m->learn_episodes, 8);
    put(&w, (uint32_t)m->drone, 4);
    put(&w, (uint64_t)m->digest, 8);
    put(&w, (uint32_t)m->total, 4);
    put(&w, (uint32_t)m->part, 4);
    put(&w, (uint32_t)m->parts, 4);
    put(&w, (uint32_t)m->offset, 4);
    put(&w, (uint32_t)m->count, 4);
    for (int k = 0; k < m->count; k++)
        put_f64(&w, (double)values[k]);
    return finish(&w);
}

int cov_msg_recover_encode(uint8_t *buf, int cap, const cov_msg_head *h, const uint8_t *state,
                           int len)
{
    if (len < 0 || len > 32767 || (len > 0 && !state))
        return -1;
    wr w = {buf, cap, 0, 0};
    put_head(&w, COV_FP_RECOVER, h);
    put(&w, (uint16_t)len, 2);
    for (int k = 0; k < len; k++)
        put(&w, state[k], 1);
    return finish(&w);
}

/* ---- decoders ---- */
int cov_msg_state_decode(const uint8_t *buf, int len, int n, int levels, int words,
                         cov_msg_state *m)
{
    if (!buf || n < 1 || n > COV_MAX_DRONES || levels < 0 || levels > COV_MAX_Z || words < 0 ||
        words > COV_MSG_WORDS || len != cov_msg_state_size(n, levels, words) ||
        !cov_sealed(buf, len))
        return -1;
    rd r = {buf, len, 0};
    if (get(&r, 8) != COV_FP_STATE)
        return -1;
    memset(m, 0, sizeof *m);
    get_head(&r, &m->h);
    m->phase = get32(&r);
    m->total_steps = get64(&r);
    m->n_drones = get8(&r);
    if (m->n_drones != n)
        return -1;
    for (int i = 0; i < n; i++)
        m->x[i] = get16(&r);
    for (int i = 0; i < n; i++)
        m->y[i] = get16(&r);
    for (int i = 0; i < n; i++)
        m->z[i] = get16(&r);
    m->prev_joint = get64(&r);
    for (int i = 0; i < n; i++)
        m->reward[i] = get_f64(&r);
    m->terminal = get8(&r);
    m->truncated = get8(&r);
    m->coverage = get32(&r);
    m->overlap = get32(&r);
    m->done = get8(&r);
    for (int i = 0; i < n; i++)
        m->start_x[i] = get16(&r);
    for (int i = 0; i < n; i++)
        m->start_y[i] = get16(&r);
    for (int i = 0; i < n; i++)
        m->start_z[i] = get16(&r);
    m->episode_reward = get_f64(&r);
    m->episode_lp = get32(&r);
    m->starts_state = get64(&r);
    m->starts_inc = get64(&r);
    m->n_levels = get16(&r);
    if (m->n_levels != levels)
        return -1;
    for (int k = 0; k < levels; k++)
        m->half[k] = get16(&r);
    m->n_words = get16(&r);
    if (m->n_words != words)
        return -1;
    for (int k = 0; k < words; k++)
        m->seen_foi[k] = (uint64_t)get64(&r);
    for (int k = 0; k < words; k++)
        m->seen[k] = (uint64_t)get64(&r);
    return 0;
}

int cov_msg_heartbeat_decode(const uint8_t *buf, int len, cov_msg_heartbeat *m)
{
    if (!buf || len < HEAD_SIZE + 4 + 1 + 4 * 8 + 4 ||
        len > HEAD_SIZE + 4 + COV_MSG_STATUS_MAX + 4 * 8 + 4 || !cov_sealed(buf, len))
        return -1;
    rd r = {buf, len, 0};
    if (get(&r, 8) != COV_FP_HEARTBEAT)
        return -1;
    memset(m, 0, sizeof *m);
    get_head(&r, &m->h);
    int32_t slen = get32(&r);
    if (slen < 1 || slen > COV_MSG_STATUS_MAX || len != HEAD_SIZE + 4 + slen + 4 * 8 + 4 ||
        buf[r.at + slen - 1] != 0)
        return -1;
    for (int k = 0; k < slen; k++)
        m->status[k] = (char)get(&r, 1);
    m->ignored = get64(&r);
    m->dropped = get64(&r);
    m->resent = get64(&r);
    m->rejected = get64(&r);
    return 0;
}

double cov_msg_f64(const uint8_t *be8)
{
    rd r = {be8, 8, 0};
    return get_f64(&r);
}

int cov_msg_theta_decode(const uint8_t *buf, int len, int max_count, cov_msg_theta *m,
                         const uint8_t **values)
{
    const int base = cov_msg_theta_size(0);
    if (!buf || len < base || (len - base) % 8 != 0 || (len - base) / 8 > max_count ||
        !cov_sealed(buf, len))
        return -1;
    rd r = {buf, len, 0};
    if (get(&r, 8) != COV_FP_THETA)
        return -1;
    memset(m, 0, sizeof *m);
    get_head(&r, &m->h);
    m->purpose = get8(&r);
    m->for_drone = get32(&r);
    m->steps = get64(&r);
    m->rng_state = get64(&r);
    m->rng_inc = get64(&r);
    m->lp_solves = get32(&r);
    m->lp_failures = get32(&r);
    m->learn_episodes = get64(&r);
    m->drone = get32(&r);
    m->digest = get64(&r);
    m->total = get32(&r);
    m->part = get32(&r);
    m->parts = get32(&r);
    m->offset = get32(&r);
    m->count = get32(&r);
    if (m->count != (len - base) / 8)
        return -1;
    *values = buf + r.at;
    return 0;
}

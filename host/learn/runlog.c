/* Reading a run's log back (cov/runlog.h). */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "cov/auth.h"
#include "cov/evlog.h"
#include "cov/msgs.h"
#include "cov/runlog.h"
#include "cov/seal.h"
#include "cov_episode_t.h"
#include "cov_eval_t.h"

/* LCM's generated decoders allocate a string and arrays from the lengths
 * they read in the message (up to 2 GB, or a negative count that asks malloc
 * for 2^64 bytes) before finding the message too short, and then leak what
 * they allocated. So a message is decoded only once its lengths are checked
 * against its size: the layout of its string (the length field, where the
 * count byte of the arrays after it is, the size with an empty string and no
 * arrays, the bytes per drone) is found once from the generated encoder. */
typedef struct layout {
    int str_at;      /* the string's int32 length (counting its NUL) */
    int count_after; /* the n_drones byte, bytes after the string's end; -1 none */
    int base;        /* encoded size with "" and no drones */
    int per_drone;
} layout;

static int encode_episode(unsigned char *b, int cap, const char *name, int n)
{
    int16_t z[COV_MAX_DRONES] = {0};
    cov_episode_t m;
    memset(&m, 0, sizeof m);
    m.foi_name = (char *)(uintptr_t)name;
    m.n_drones = (int8_t)n;
    m.start_x = m.start_y = m.start_z = m.final_x = m.final_y = m.final_z = z;
    return cov_episode_t_encode(b, 0, cap, &m);
}

static int encode_eval(unsigned char *b, int cap, const char *name, int n)
{
    (void)n;
    cov_eval_t m;
    memset(&m, 0, sizeof m);
    m.foi_name = (char *)(uintptr_t)name;
    return cov_eval_t_encode(b, 0, cap, &m);
}

static int first_difference(const unsigned char *a, int la, const unsigned char *b, int lb)
{
    for (int k = 0; k < la && k < lb; k++)
        if (a[k] != b[k])
            return k;
    return -1;
}

static void layout_of(layout *L, int (*encode)(unsigned char *, int, const char *, int),
                      int arrays)
{
    unsigned char a[512], b[512];
    int la = encode(a, (int)sizeof a, "", 0), lb = encode(b, (int)sizeof b, "x", 0);
    L->str_at = first_difference(a, la, b, lb) - 3; /* the length's low byte differs */
    L->base = la;
    L->count_after = -1;
    L->per_drone = 0;
    if (arrays) {
        lb = encode(b, (int)sizeof b, "", 1);
        L->count_after = first_difference(a, la, b, lb) - (L->str_at + 4 + 1);
        L->per_drone = lb - la;
    }
}

static int be32(const unsigned char *p)
{
    return (int)(((uint32_t)p[0] << 24) | ((uint32_t)p[1] << 16) | ((uint32_t)p[2] << 8) | p[3]);
}

/* 1 if len bytes are exactly one message of layout L: a NUL-terminated
 * string that fits, a drone count in 0 .. COV_MAX_DRONES, the size they
 * make. */
static int lengths_ok(const layout *L, const void *data, int len)
{
    const unsigned char *p = data;
    if (L->str_at < 0 || len < L->base)
        return 0;
    int slen = be32(p + L->str_at);
    int end = L->str_at + 4; /* the string's bytes start here */
    if (slen < 1 || slen > len - end || p[end + slen - 1] != 0)
        return 0;
    end += slen;
    int n = 0;
    if (L->count_after >= 0) {
        if (end + L->count_after >= len)
            return 0;
        n = (signed char)p[end + L->count_after];
        if (n < 0 || n > COV_MAX_DRONES)
            return 0;
    }
    return (long)len == (long)L->base + (slen - 1) + (long)n * L->per_drone;
}

int cov_episode_msg_ok(const void *data, int len)
{
    if (!cov_sealed(data, len))
        return 0;
    static layout L;
    static int ready;
    if (!ready) {
        layout_of(&L, encode_episode, 1);
        ready = 1;
    }
    return lengths_ok(&L, data, len);
}

int cov_eval_msg_ok(const void *data, int len)
{
    if (!cov_sealed(data, len))
        return 0;
    static layout L;
    static int ready;
    if (!ready) {
        layout_of(&L, encode_eval, 0);
        ready = 1;
    }
    return lengths_ok(&L, data, len);
}

void cov_runlog_free(cov_runlog *r)
{
    free(r->ratio);
    free(r->seen);
    free(r->start);
    free(r->start_ok);
    free(r->optimal);
    r->optimal = NULL;
    r->ratio = NULL;
    r->seen = NULL;
    r->start = NULL;
    r->start_ok = NULL;
}

int cov_episode_start(const cov_config *c, const cov_episode_t *m, cov_state *s)
{
    memset(s, 0, sizeof *s);
    if (m->episode < 0 || m->episode >= c->episodes ||
        m->n_drones != cov_config_drones_at(c, m->episode) ||
        m->phase != cov_config_phase_at(c, m->episode))
        return 0;
    for (int i = 0; i < m->n_drones; i++) {
        if (m->start_x[i] < 0 || m->start_x[i] >= c->nx || m->start_y[i] < 0 ||
            m->start_y[i] >= c->ny || m->start_z[i] < 1 || m->start_z[i] >= c->nz)
            return 0;
        s->p[i] = (cov_pos){(uint8_t)m->start_x[i], (uint8_t)m->start_y[i],
                            (uint8_t)m->start_z[i]};
        for (int j = 0; j < i; j++)
            if (cov_same_pos(s->p[j], s->p[i]))
                return 0;
    }
    return 1;
}

int cov_runlog_init(cov_runlog *r, const cov_config *c)
{
    memset(r, 0, sizeof *r);
    for (int k = 0; k < 2; k++) {
        r->eval_rate[k] = r->eval_ratio[k] = -1;
        r->eval_ep[k] = -1;
    }
    r->ratio = malloc((size_t)c->episodes * sizeof *r->ratio);
    r->seen = calloc((size_t)c->episodes, 1);
    r->start = calloc((size_t)c->episodes, sizeof *r->start);
    r->start_ok = calloc((size_t)c->episodes, 1);
    r->optimal = malloc((size_t)c->episodes * sizeof *r->optimal);
    if (!r->ratio || !r->seen || !r->start || !r->start_ok || !r->optimal) {
        cov_runlog_free(r);
        return -1;
    }
    for (int k = 0; k < c->episodes; k++) {
        r->ratio[k] = NAN;
        r->optimal[k] = -1;
    }
    return 0;
}

int cov_runlog_add(cov_runlog *r, const cov_config *c, const char *path, int64_t run)
{
    cov_error e;
    cov_evlog_reader *l = cov_evlog_reader_open(path, &e);
    if (!l)
        return -1;
    cov_evlog_event event, *ev = &event;
    while (cov_evlog_next(l, ev) == 1) {
        /* a recorder other than covlog (lcm-logger) kept the messages'
         * authentication trailers (cov/auth.h): read them without */
        if (ev->datalen > COV_AUTH_TRAILER && !cov_sealed(ev->data, ev->datalen) &&
            cov_sealed(ev->data, ev->datalen - COV_AUTH_TRAILER))
            ev->datalen -= COV_AUTH_TRAILER;
        if (!strcmp(ev->channel, "COV_EPISODE")) {
            cov_episode_t m;
            if (cov_episode_msg_ok(ev->data, ev->datalen) &&
                cov_episode_t_decode(ev->data, 0, ev->datalen, &m) >= 0) {
                if (m.sender == -1 && (run < 0 || m.run == run) && m.episode >= 0 &&
                    m.episode < c->episodes && !r->seen[m.episode]) {
                    r->seen[m.episode] = 1;
                    r->ratio[m.episode] =
                        m.optimal_steps > 0 ? (double)m.steps / m.optimal_steps : NAN;
                    r->start_ok[m.episode] =
                        (char)cov_episode_start(c, &m, &r->start[m.episode]);
                    r->optimal[m.episode] = m.optimal_steps;
                    r->episodes++;
                    r->steps += m.steps;
                }
                cov_episode_t_decode_cleanup(&m);
            }
        } else if (!strcmp(ev->channel, "COV_HEARTBEAT")) {
            cov_msg_heartbeat m;
            if (cov_msg_heartbeat_decode(ev->data, ev->datalen, &m) == 0 &&
                (run < 0 || m.h.run == run) && m.h.sender >= -1 &&
                m.h.sender < COV_MAX_DRONES && m.rejected >= 0) {
                const int s = m.h.sender + 1;
                if (m.rejected < r->hb_rejected[s])
                    r->hb_rejected_before[s] += r->hb_rejected[s];
                r->hb_rejected[s] = m.rejected;
                long long sum = 0;
                for (int k = 0; k <= COV_MAX_DRONES; k++)
                    sum += r->hb_rejected_before[k] + r->hb_rejected[k];
                r->rejected = sum;
            }
        } else if (!strcmp(ev->channel, "COV_EVAL")) {
            cov_eval_t m;
            if (cov_eval_msg_ok(ev->data, ev->datalen) &&
                cov_eval_t_decode(ev->data, 0, ev->datalen, &m) >= 0) {
                int slot = m.episode == c->episodes ? 1
                           : (c->change_episode >= 0 && m.episode == c->change_episode) ? 0
                                                                                      : -1;
                if (slot >= 0 && (run < 0 || m.run == run)) {
                    r->eval_rate[slot] = m.success_rate;
                    r->eval_ratio[slot] = m.mean_ratio;
                    r->eval_ep[slot] = m.episode;
                }
                cov_eval_t_decode_cleanup(&m);
            }
        }
    }
    r->skipped += cov_evlog_skipped(l);
    r->torn += cov_evlog_torn(l);
    cov_evlog_reader_close(l);
    return 0;
}

int cov_runlog_read(cov_runlog *r, const cov_config *c, const char *path)
{
    if (cov_runlog_init(r, c))
        return -1;
    if (cov_runlog_add(r, c, path, -1)) {
        cov_runlog_free(r);
        return -1;
    }
    return 0;
}

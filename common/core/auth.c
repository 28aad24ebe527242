/* Authenticated node messages (cov/auth.h). */
#include "cov/auth.h"

static int same(const char *a, const char *b)
{
    while (*a && *a == *b) {
        a++;
        b++;
    }
    return *a == *b;
}

int cov_auth_slot(const char *channel)
{
    static const char *const names[COV_AUTH_SLOTS - 1] = {
        "COV_STATE", "COV_ACTION", "COV_DIGEST", "COV_HEARTBEAT", "COV_THETA",
        "COV_RECOVER", "COV_EPISODE", "COV_EVAL", "COV_RUN"};
    for (int k = 0; k < COV_AUTH_SLOTS - 1; k++)
        if (same(channel, names[k]))
            return k + 1;
    return 0;
}

void cov_auth_init(cov_auth *a, const uint8_t key[COV_AUTH_KEY_SIZE], int link)
{
    for (int k = 0; k < COV_AUTH_KEY_SIZE; k++)
        a->key[k] = key[k];
    a->link = link;
    a->last_sent = 0;
    for (int l = 0; l < COV_AUTH_LINKS; l++)
        for (int s = 0; s < COV_AUTH_SLOTS; s++)
            a->last[l][s] = 0;
    a->bad = a->replayed = 0;
}

static uint64_t tag_of(const uint8_t key[COV_AUTH_KEY_SIZE], const char *channel,
                       const uint8_t *msg, int len, const uint8_t *head8)
{
    int clen = 0;
    while (channel[clen] && clen < 256)
        clen++;
    cov_siphash s;
    cov_siphash_init(&s, key);
    cov_siphash_update(&s, channel, (size_t)clen + 1); /* with its NUL */
    cov_siphash_update(&s, msg, (size_t)len);
    cov_siphash_update(&s, head8, 8);
    return cov_siphash_final(&s);
}

int cov_auth_sign_apart(cov_auth *a, const char *channel, const uint8_t *msg, int len,
                        uint8_t *t, uint64_t now_us)
{
    if (len < 0 || a->link < 0 || a->link > 255)
        return -1;
    uint64_t stamp = now_us > a->last_sent ? now_us : a->last_sent + 1;
    stamp &= COV_AUTH_STAMP_MAX;
    a->last_sent = stamp;
    t[0] = (uint8_t)a->link;
    for (int k = 0; k < 7; k++)
        t[1 + k] = (uint8_t)(stamp >> (8 * (6 - k)));
    uint64_t tag = tag_of(a->key, channel, msg, len, t);
    for (int k = 0; k < 8; k++)
        t[8 + k] = (uint8_t)(tag >> (8 * k));
    return 0;
}

int cov_auth_sign(cov_auth *a, const char *channel, uint8_t *buf, int len, int cap,
                  uint64_t now_us)
{
    if (len < 0 || cap - len < COV_AUTH_TRAILER ||
        cov_auth_sign_apart(a, channel, buf, len, buf + len, now_us))
        return -1;
    return len + COV_AUTH_TRAILER;
}

/* 0 with *link and *stamp if the tag of msg and trailer t is right, else -1 */
static int check(const uint8_t key[COV_AUTH_KEY_SIZE], const char *channel, const uint8_t *msg,
                 int mlen, const uint8_t *t, int *link, uint64_t *stamp)
{
    uint64_t tag = tag_of(key, channel, msg, mlen, t), got = 0;
    for (int k = 0; k < 8; k++)
        got |= (uint64_t)t[8 + k] << (8 * k);
    if (tag != got) /* no constant-time compare needed: a tag is public once sent */
        return -1;
    uint64_t st = 0;
    for (int k = 0; k < 7; k++)
        st = st << 8 | t[1 + k];
    *link = t[0];
    *stamp = st;
    return 0;
}

int cov_auth_verify(const uint8_t key[COV_AUTH_KEY_SIZE], const char *channel,
                    const uint8_t *data, int len, int *link, uint64_t *stamp)
{
    if (!data || len < COV_AUTH_TRAILER)
        return -1;
    const int mlen = len - COV_AUTH_TRAILER;
    return check(key, channel, data, mlen, data + mlen, link, stamp) ? -1 : mlen;
}

int cov_auth_accept_apart(cov_auth *a, const char *channel, const uint8_t *msg, int len,
                          const uint8_t *trailer)
{
    int link;
    uint64_t stamp;
    if (!msg || !trailer || len < 0 || check(a->key, channel, msg, len, trailer, &link, &stamp) ||
        link >= COV_AUTH_LINKS) {
        a->bad++;
        return COV_AUTH_BAD;
    }
    uint64_t *last = &a->last[link][cov_auth_slot(channel)];
    if (stamp <= *last) {
        a->replayed++;
        return COV_AUTH_REPLAY;
    }
    *last = stamp;
    return COV_AUTH_OK;
}

int cov_auth_accept(cov_auth *a, const char *channel, const uint8_t *data, int len)
{
    if (!data || len < COV_AUTH_TRAILER) {
        a->bad++;
        return COV_AUTH_BAD;
    }
    const int mlen = len - COV_AUTH_TRAILER;
    int rc = cov_auth_accept_apart(a, channel, data, mlen, data + mlen);
    return rc == COV_AUTH_OK ? mlen : rc;
}

/* SipHash-2-4 (cov/siphash.h), after the reference implementation. */
#include "cov/siphash.h"

static uint64_t rotl(uint64_t x, int b)
{
    return (x << b) | (x >> (64 - b));
}

static uint64_t le64(const uint8_t *p)
{
    return (uint64_t)p[0] | (uint64_t)p[1] << 8 | (uint64_t)p[2] << 16 | (uint64_t)p[3] << 24 |
           (uint64_t)p[4] << 32 | (uint64_t)p[5] << 40 | (uint64_t)p[6] << 48 |
           (uint64_t)p[7] << 56;
}

/* One SipRound on the four words held in locals v0 .. v3 (not through the
 * state's pointer: the message bytes are read through a uint8_t pointer,
 * which may alias it, and the compiler would reload the state each time). */
#define SIPROUND                                                            \
    do {                                                                    \
        v0 += v1; v1 = rotl(v1, 13); v1 ^= v0; v0 = rotl(v0, 32);          \
        v2 += v3; v3 = rotl(v3, 16); v3 ^= v2;                             \
        v0 += v3; v3 = rotl(v3, 21); v3 ^= v0;                             \
        v2 += v1; v1 = rotl(v1, 17); v1 ^= v2; v2 = rotl(v2, 32);          \
    } while (0)
/* c = 2 rounds per message word */
#define COMPRESS(m)                                                         \
    do {                                                                    \
        const uint64_t m_ = (m);                                            \
        v3 ^= m_;                                                           \
        SIPROUND;                                                           \
        SIPROUND;                                                           \
        v0 ^= m_;                                                           \
    } while (0)

void cov_siphash_init(cov_siphash *s, const uint8_t key[COV_SIPHASH_KEY_SIZE])
{
    const uint64_t k0 = le64(key), k1 = le64(key + 8);
    s->v0 = 0x736f6d6570736575ull ^ k0;
    s->v1 = 0x646f72616e646f6dull ^ k1;
    s->v2 = 0x6c7967656e657261ull ^ k0;
    s->v3 = 0x7465646279746573ull ^ k1;
    s->tail = 0;
    s->total = 0;
}

void cov_siphash_update(cov_siphash *s, const void *data, size_t len)
{
    const uint8_t *p = (const uint8_t *)data;
    uint64_t v0 = s->v0, v1 = s->v1, v2 = s->v2, v3 = s->v3;
    uint64_t tail = s->tail, total = s->total;
    /* complete a pending word first */
    while (len > 0 && (total & 7u) != 0) {
        tail |= (uint64_t)*p++ << (8 * (total & 7u));
        total++;
        len--;
        if ((total & 7u) == 0) {
            COMPRESS(tail);
            tail = 0;
        }
    }
    for (; len >= 8; len -= 8, p += 8) {
        COMPRESS(le64(p));
        total += 8;
    }
    for (; len > 0; len--) {
        tail |= (uint64_t)*p++ << (8 * (total & 7u));
        total++;
    }
    s->v0 = v0;
    s->v1 = v1;
    s->v2 = v2;
    s->v3 = v3;
    s->tail = tail;
    s->total = total;
}

uint64_t cov_siphash_final(cov_siphash *s)
{
    uint64_t v0 = s->v0, v1 = s->v1, v2 = s->v2, v3 = s->v3;
    COMPRESS(s->tail | (s->total & 0xffu) << 56);
    v2 ^= 0xff;
    SIPROUND; /* d = 4 */
    SIPROUND;
    SIPROUND;
    SIPROUND;
    return v0 ^ v1 ^ v2 ^ v3;
}

uint64_t cov_siphash24(const uint8_t key[COV_SIPHASH_KEY_SIZE], const void *data, size_t len)
{
    cov_siphash s;
    cov_siphash_init(&s, key);
    cov_siphash_update(&s, data, len);
    return cov_siphash_final(&s);
}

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

#define SIPROUND(s)                                                                        \
    do {                                                                                   \
        s->v0 += s->v1; s->v1 = rotl(s->v1, 13); s->v1 ^= s->v0; s->v0 = rotl(s->v0, 32); \
        s->v2 += s->v3; s->v3 = rotl(s->v3, 16); s->v3 ^= s->v2;                          \
        s->v0 += s->v3; s->v3 = rotl(s->v3, 21); s->v3 ^= s->v0;                          \
        s->v2 += s->v1; s->v1 = rotl(s->v1, 17); s->v1 ^= s->v2; s->v2 = rotl(s->v2, 32); \
    } while (0)

static void compress(cov_siphash *s, uint64_t m)
{
    s->v3 ^= m;
    SIPROUND(s); /* c = 2 */
    SIPROUND(s);
    s->v0 ^= m;
}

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
    /* complete a pending word first */
    while (len > 0 && (s->total & 7u) != 0) {
        s->tail |= (uint64_t)*p++ << (8 * (s->total & 7u));
        s->total++;
        len--;
        if ((s->total & 7u) == 0) {
            compress(s, s->tail);
            s->tail = 0;
        }
    }
    for (; len >= 8; len -= 8, p += 8) {
        compress(s, le64(p));
        s->total += 8;
    }
    for (; len > 0; len--) {
        s->tail |= (uint64_t)*p++ << (8 * (s->total & 7u));
        s->total++;
    }
}

uint64_t cov_siphash_final(cov_siphash *s)
{
    compress(s, s->tail | (s->total & 0xffu) << 56);
    s->v2 ^= 0xff;
    SIPROUND(s); /* d = 4 */
    SIPROUND(s);
    SIPROUND(s);
    SIPROUND(s);
    return s->v0 ^ s->v1 ^ s->v2 ^ s->v3;
}

uint64_t cov_siphash24(const uint8_t key[COV_SIPHASH_KEY_SIZE], const void *data, size_t len)
{
    cov_siphash s;
    cov_siphash_init(&s, key);
    cov_siphash_update(&s, data, len);
    return cov_siphash_final(&s);
}

/* SipHash-2-4 (Aumasson and Bernstein, 2012): a keyed hash with a 128-bit
 * key and a 64-bit tag, made to authenticate short messages. The nodes'
 * message authentication (cov/auth.h). Portable: no malloc, no stdio, no OS
 * headers (the firmware signs with it too). Checked against the published
 * test vectors and libsodium's crypto_shorthash_siphash24
 * (tests/host/test_auth.c). */
#ifndef COV_SIPHASH_H
#define COV_SIPHASH_H

#include <stddef.h>
#include <stdint.h>

#define COV_SIPHASH_KEY_SIZE 16

/* An incremental hash: init, update with the bytes in any pieces, final. */
typedef struct cov_siphash {
    uint64_t v0, v1, v2, v3;
    uint64_t tail;  /* the bytes of the last incomplete word, little-endian */
    uint64_t total; /* bytes hashed */
} cov_siphash;

void cov_siphash_init(cov_siphash *s, const uint8_t key[COV_SIPHASH_KEY_SIZE]);
void cov_siphash_update(cov_siphash *s, const void *data, size_t len);
uint64_t cov_siphash_final(cov_siphash *s);

/* The tag of len bytes in one call. Its 8 bytes little-endian are the
 * reference implementation's (and libsodium's) output. */
uint64_t cov_siphash24(const uint8_t key[COV_SIPHASH_KEY_SIZE], const void *data, size_t len);

#endif

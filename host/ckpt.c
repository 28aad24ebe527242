/* theta checkpoints: a versioned little-endian header with the dimensions and
 * the training state, every drone's theta, and a CRC-32 of all of it. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cov/run.h"

static const char MAGIC[8] = {'C', 'O', 'V', 'C', 'K', 'P', 'T', '\0'};
#define HEADER_BYTES 104

uint32_t cov_crc32(uint32_t crc, const void *data, size_t len)
{
    /* CRC-32 (IEEE 802.3, reflected, polynomial 0xEDB88320) */
    const unsigned char *p = data;
    crc = ~crc;
    for (size_t i = 0; i < len; i++) {
        crc ^= p[i];
        for (int k = 0; k < 8; k++)
            crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
    }
    return ~crc;
}

static void put32(unsigned char *b, uint32_t v)
{
    for (int i = 0; i < 4; i++)
        b[i] = (unsigned char)(v >> (8 * i));
}
static void put64(unsigned char *b, uint64_t v)
{
    for (int i = 0; i < 8; i++)
        b[i] = (unsigned char)(v >> (8 * i));
}
static uint32_t get32(const unsigned char *b)
{
    uint32_t v = 0;
    for (int i = 0; i < 4; i++)
        v |= (uint32_t)b[i] << (8 * i);
    return v;
}
static uint64_t get64(const unsigned char *b)
{
    uint64_t v = 0;
    for (int i = 0; i < 8; i++)
        v |= (uint64_t)b[i] << (8 * i);
    return v;
}

static void put_real(unsigned char *b, cov_real r)
{
#if COV_REAL_DOUBLE
    uint64_t u;
    memcpy(&u, &r, 8);
    put64(b, u);
#else
    uint32_t u;
    memcpy(&u, &r, 4);
    put32(b, u);
#endif
}
static cov_real get_real(const unsigned char *b)
{
    cov_real r;
#if COV_REAL_DOUBLE
    uint64_t u = get64(b);
#else
    uint32_t u = get32(b);
#endif
    memcpy(&r, &u, sizeof r);
    return r;
}

int cov_ckpt_write(const char *path, const cov_ckpt_state *st,
                   const cov_real *const theta[], cov_error *e)
{
    size_t body = (size_t)st->n * (size_t)st->theta_len * sizeof(cov_real);
    size_t total = HEADER_BYTES + body + 4;
    unsigned char *buf = calloc(1, total);
    if (!buf) {
        cov_error_set(e, "%s: out of memory", path);
        return -1;
    }
    memcpy(buf, MAGIC, 8);
    put32(buf + 8, COV_CKPT_VERSION);
    put32(buf + 12, HEADER_BYTES);
    put32(buf + 16, (uint32_t)sizeof(cov_real));
    put32(buf + 20, (uint32_t)st->n);
    put32(buf + 24, (uint32_t)st->nx);
    put32(buf + 28, (uint32_t)st->ny);
    put32(buf + 32, (uint32_t)st->nz);
    put32(buf + 36, (uint32_t)st->theta_len);
    put32(buf + 40, (uint32_t)st->episodes_done);
    put32(buf + 44, st->lp_solves);
    put64(buf + 48, st->steps);
    put64(buf + 56, st->shared.state);
    put64(buf + 64, st->shared.inc);
    put64(buf + 72, st->starts.state);
    put64(buf + 80, st->starts.inc);
    put64(buf + 88, st->seed);
    /* 96..103 reserved, zero */
    unsigned char *p = buf + HEADER_BYTES;
    for (int j = 0; j < st->n; j++)
        for (int k = 0; k < st->theta_len; k++, p += sizeof(cov_real))
            put_real(p, theta[j][k]);
    put32(p, cov_crc32(0, buf, total - 4));

    char tmp[COV_PATH_MAX + 16];
    snprintf(tmp, sizeof tmp, "%s.tmp", path);
    FILE *f = fopen(tmp, "wb");
    int ok = f && fwrite(buf, 1, total, f) == total;
    ok = ok && fflush(f) == 0 && fsync(fileno(f)) == 0;
    int err = errno;
    if (f && fclose(f) != 0)
        ok = 0;
    free(buf);
    if (!ok || rename(tmp, path) != 0) {
        cov_error_set(e, "%s: cannot write checkpoint: %s", path, strerror(ok ? errno : err));
        remove(tmp);
        return -1;
    }
    return 0;
}

int cov_ckpt_read(const char *path, cov_ckpt_state *st, cov_real *const theta[],
                  cov_error *e)
{
    FILE *f = fopen(path, "rb");
    if (!f) {
        cov_error_set(e, "%s: cannot open checkpoint: %s", path, strerror(errno));
        return -1;
    }
    unsigned char hdr[HEADER_BYTES];
    size_t got = fread(hdr, 1, sizeof hdr, f);
    if (got < 16 || memcmp(hdr, MAGIC, 8) != 0) {
        fclose(f);
        cov_error_set(e, "%s: not a checkpoint of this project (bad magic)", path);
        return -1;
    }
    if (get32(hdr + 8) != COV_CKPT_VERSION) {
        fclose(f);
        cov_error_set(e, "%s: checkpoint version %u, this build reads version %d", path,
                      get32(hdr + 8), COV_CKPT_VERSION);
        return -1;
    }
    if (got < sizeof hdr || get32(hdr + 12) != HEADER_BYTES) {
        fclose(f);
        cov_error_set(e, "%s: truncated checkpoint header", path);
        return -1;
    }
    if (get32(hdr + 16) != sizeof(cov_real)) {
        fclose(f);
        cov_error_set(e, "%s: theta stored as %u-byte reals, this build uses %zu-byte reals "
                      "(COV_REAL_DOUBLE)", path, get32(hdr + 16), sizeof(cov_real));
        return -1;
    }
    st->n = (int)get32(hdr + 20);
    st->nx = (int)get32(hdr + 24);
    st->ny = (int)get32(hdr + 28);
    st->nz = (int)get32(hdr + 32);
    st->theta_len = (int)get32(hdr + 36);
    st->episodes_done = (int)get32(hdr + 40);
    st->lp_solves = get32(hdr + 44);
    st->steps = get64(hdr + 48);
    st->shared.state = get64(hdr + 56);
    st->shared.inc = get64(hdr + 64);
    st->starts.state = get64(hdr + 72);
    st->starts.inc = get64(hdr + 80);
    st->seed = get64(hdr + 88);
    if (st->n < 1 || st->n > COV_MAX_DRONES || st->theta_len < 1 ||
        st->theta_len > COV_THETA_MAX) {
        fclose(f);
        cov_error_set(e, "%s: %d drones x %d theta entries is beyond this build's maxima",
                      path, st->n, st->theta_len);
        return -1;
    }
    size_t body = (size_t)st->n * (size_t)st->theta_len * sizeof(cov_real);
    size_t total = HEADER_BYTES + body + 4;
    unsigned char *buf = malloc(total + 1);
    if (!buf) {
        fclose(f);
        cov_error_set(e, "%s: out of memory", path);
        return -1;
    }
    memcpy(buf, hdr, HEADER_BYTES);
    size_t rest = fread(buf + HEADER_BYTES, 1, body + 5, f);
    fclose(f);
    if (rest != body + 4) {
        free(buf);
        cov_error_set(e, "%s: checkpoint is %zu bytes, expected %zu (%s)", path,
                      HEADER_BYTES + rest, total, rest < body + 4 ? "truncated" : "trailing data");
        return -1;
    }
    if (get32(buf + total - 4) != cov_crc32(0, buf, total - 4)) {
        free(buf);
        cov_error_set(e, "%s: checkpoint CRC mismatch (corrupted)", path);
        return -1;
    }
    const unsigned char *p = buf + HEADER_BYTES;
    for (int j = 0; j < st->n; j++)
        for (int k = 0; k < st->theta_len; k++, p += sizeof(cov_real))
            theta[j][k] = get_real(p);
    free(buf);
    return 0;
}

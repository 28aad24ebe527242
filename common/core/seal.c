/* A message's last field is a CRC-32 of the bytes before it (cov/seal.h). */
#include "cov/seal.h"

#include "cov/crc32.h"

static uint32_t crc_of(const uint8_t *b, int len)
{
    return cov_crc32(0, b, (size_t)(len - 4));
}

void cov_seal(uint8_t *buf, int len)
{
    if (len < 4)
        return;
    uint32_t c = crc_of(buf, len);
    buf[len - 4] = (uint8_t)(c >> 24);
    buf[len - 3] = (uint8_t)(c >> 16);
    buf[len - 2] = (uint8_t)(c >> 8);
    buf[len - 1] = (uint8_t)c;
}

int cov_sealed(const void *data, int len)
{
    if (len < 12)
        return 0;
    const uint8_t *b = (const uint8_t *)data;
    uint32_t got = ((uint32_t)b[len - 4] << 24) | ((uint32_t)b[len - 3] << 16) |
                   ((uint32_t)b[len - 2] << 8) | b[len - 1];
    return got == crc_of(b, len);
}

/* CRC-32 by its definition, bit by bit (reflected, polynomial 0xEDB88320):
 * the reference the tests check cov_crc32 against. */
#ifndef COV_TESTS_CRC_BITWISE_H
#define COV_TESTS_CRC_BITWISE_H

#include <stddef.h>
#include <stdint.h>

static inline uint32_t crc_bitwise(uint32_t crc, const unsigned char *p, size_t len)
{
    crc = ~crc;
    for (size_t i = 0; i < len; i++) {
        crc ^= p[i];
        for (int k = 0; k < 8; k++)
            crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
    }
    return ~crc;
}

#endif

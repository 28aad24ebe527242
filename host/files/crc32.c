/* cov_crc32 (cov/ckpt.h): the CRC-32 of every message and file, in
 * cov/crc32_impl.h (four bytes per step), shared with the drone core's
 * framing. */
#include "cov/ckpt.h"
#include "cov/crc32_impl.h"

uint32_t cov_crc32(uint32_t crc, const void *data, size_t len)
{
    return cov_crc32_update(crc, data, len);
}

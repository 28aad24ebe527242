/* CRC-32 (IEEE 802.3, as zlib and PNG): the one checksum of the project,
 * for every file (checkpoints, oracle tables, run messages) and for the
 * seal of every message and serial frame (cov/seal.h, cov/frame.h).
 * Portable: const tables (flash on a target), bytes read one by one. */
#ifndef COV_CRC32_H
#define COV_CRC32_H

#include <stddef.h>
#include <stdint.h>

/* The CRC-32 of len bytes at data, continuing crc (0 to start). */
uint32_t cov_crc32(uint32_t crc, const void *data, size_t len);

#endif

/* Sealed messages: the last field of every message the project sends or
 * logs (cov.state_t, action_t, digest_t, heartbeat_t, theta_t, recover_t,
 * episode_t, eval_t, run_t) is an int32 CRC-32 of every byte before it,
 * big-endian as LCM encodes it; readers check it before decoding. The one
 * seal of the project: the host's nodes and files, the portable drone core
 * and the firmware. */
#ifndef COV_SEAL_H
#define COV_SEAL_H

#include <stdint.h>

/* Sets the crc field (the last 4 bytes) of an encoded message of len bytes. */
void cov_seal(uint8_t *buf, int len);
/* 1 if the crc field matches the bytes before it (len >= 12). */
int cov_sealed(const void *data, int len);

#endif

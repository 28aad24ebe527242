/* What the libFuzzer targets share: a private temporary folder, inputs
 * written as files there, a reader of the input's bytes, and the one
 * configuration the node targets and their seed generator use. */
#ifndef COV_FUZZ_H
#define COV_FUZZ_H

#include <stddef.h>
#include <stdint.h>

#include "cov/config.h"

/* Called by libFuzzer for each input. */
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* A folder of this process's own (removed at exit); path of NAME in it. */
const char *fuzz_dir(void);
const char *fuzz_path(const char *name);
/* Writes len bytes to fuzz_path(name); returns the path (aborts on failure:
 * a broken harness must not look like a clean run). */
const char *fuzz_write(const char *name, const void *data, size_t len);
/* The CRC-32 a sender puts in a message's last 4 bytes (big-endian, LCM's
 * int32), or a checkpoint's (little-endian): lets the fuzzer past the
 * integrity checks to the decoders and the semantic checks behind them. */
void fuzz_seal_be(uint8_t *buf, size_t len);
void fuzz_seal_le(uint8_t *buf, size_t len);

/* The input as a stream of bytes; reading past the end gives zeros. */
typedef struct fuzz_in {
    const uint8_t *p;
    size_t left;
} fuzz_in;
static inline unsigned fuzz_byte(fuzz_in *in)
{
    if (!in->left)
        return 0;
    in->left--;
    return *in->p++;
}
static inline unsigned fuzz_u16(fuzz_in *in)
{
    unsigned lo = fuzz_byte(in);
    return lo | (fuzz_byte(in) << 8);
}

/* ---- the node targets: experiment 2 cut short, so that an input of a
 * few KB is a whole run with its change of field ---- */
#define FUZZ_RUN_ID 4242
#define FUZZ_MSG_MAX 1024
/* Loads the configuration (once); aborts on failure. */
const cov_config *fuzz_node_config(void);

/* Records of a node input, until the input ends:
 *   op & 3 == 0  a message, as received:   channel (op >> 2), u16 length, bytes
 *   op & 3 == 1  the same, sealed by the harness (its CRC made to match)
 *   op & 3 == 2  poll, the clock advanced by (byte + 1) x 100 us
 *   op & 3 == 3  poll, the clock advanced by u16 x 10 ms (timeouts fire) */
enum { FUZZ_OP_RAW, FUZZ_OP_SEALED, FUZZ_OP_POLL, FUZZ_OP_WAIT };

#endif

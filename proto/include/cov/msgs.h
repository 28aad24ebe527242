/* The drone's messages in LCM's wire format (the .lcm files of lcmtypes/), encoded and
 * decoded without malloc: the portable twin of lcm-gen's C code for the
 * messages a drone receives (cov.state_t, cov.heartbeat_t) and sends
 * (cov.action_t, cov.digest_t, cov.heartbeat_t, cov.theta_t,
 * cov.recover_t). LCM's encoding: the type's 8-byte fingerprint, then every
 * field big-endian in order; a string is an int32 length (with its NUL)
 * and the bytes; booleans are one byte. Every message ends with the
 * project's crc field (a CRC-32 of every byte before it, cov/seal.h).
 * tests/pil/test_msgs.c checks every function here against lcm-gen's
 * encoder and decoder, byte for byte. */
#ifndef COV_MSGS_H
#define COV_MSGS_H

#include <stdint.h>

#include "cov/types.h"

/* The fingerprints lcm-gen computes (rotated hash constants). */
#define COV_FP_STATE 0xf7a1f28592c113eeull
#define COV_FP_ACTION 0x3782f792ed40caebull
#define COV_FP_DIGEST 0x35dc2eaeebc14ba0ull
#define COV_FP_HEARTBEAT 0x931e02d6421cbf1dull
#define COV_FP_THETA 0x9605b45efc750294ull
#define COV_FP_RECOVER 0x7b291fd97008012eull

/* The header every node message starts with (after the fingerprint). */
typedef struct cov_msg_head {
    int64_t utime;
    int32_t episode, step, sender;
    int64_t seq, run;
} cov_msg_head;

/* The camera images' words of a state: a bit per ground cell. */
#define COV_MSG_WORDS ((COV_MAX_X * COV_MAX_Y + 63) / 64)
/* The encoded size of a cov.state_t of n drones, `levels` levels and
 * `words` words (cov_msg_state_size): the fingerprint and header (44),
 * phase, total_steps, n_drones, x y z, prev_joint, reward, terminal,
 * truncated, coverage, overlap, done, start x y z, episode_reward,
 * episode_lp, starts_state, starts_inc, n_levels, half, n_words, seen_foi,
 * seen, crc; and the longest this build can receive (every count at its maximum). */
#define COV_MSG_STATE_SIZE(n, levels, words)                                                \
    (44 + 4 + 8 + 1 + 6 * (n) + 8 + 8 * (n) + 1 + 1 + 4 + 4 + 1 + 6 * (n) + 8 + 4 + 8 + 8 + \
     2 + 2 * (levels) + 2 + 16 * (words) + 4)
#define COV_MSG_STATE_MAX COV_MSG_STATE_SIZE(COV_MAX_DRONES, COV_MAX_Z, COV_MSG_WORDS)

typedef struct cov_msg_state {
    cov_msg_head h;
    int32_t phase;
    int64_t total_steps;
    int8_t n_drones;
    int16_t x[COV_MAX_DRONES], y[COV_MAX_DRONES], z[COV_MAX_DRONES];
    int64_t prev_joint;
    double reward[COV_MAX_DRONES];
    int8_t terminal, truncated;
    int32_t coverage, overlap;
    int8_t done;
    int16_t start_x[COV_MAX_DRONES], start_y[COV_MAX_DRONES], start_z[COV_MAX_DRONES];
    double episode_reward;
    int32_t episode_lp;
    int64_t starts_state, starts_inc;
    int16_t n_levels;                 /* nz */
    int16_t half[COV_MAX_Z];          /* the camera's footprint half-width at each level */
    int16_t n_words;                  /* ceil(nx ny / 64) */
    uint64_t seen_foi[COV_MSG_WORDS]; /* the camera images: the field's cells seen */
    uint64_t seen[COV_MSG_WORDS];     /* every ground cell inside a footprint */
} cov_msg_state;

typedef struct cov_msg_action {
    cov_msg_head h;
    int8_t action;
    int64_t joint;
    double epsilon;
    int8_t explored, used_lp, lp_status;
} cov_msg_action;

typedef struct cov_msg_digest {
    cov_msg_head h;
    int64_t total_steps;
    int8_t n_drones;
    int64_t digest[COV_MAX_DRONES];
} cov_msg_digest;

#define COV_MSG_STATUS_MAX 64 /* the longest status, with its NUL (cov/wire.h) */
typedef struct cov_msg_heartbeat {
    cov_msg_head h;
    char status[COV_MSG_STATUS_MAX];
    int64_t ignored, dropped, resent, rejected;
} cov_msg_heartbeat;

/* A cov.theta_t part: values[k] = (double)theta[offset + k]. */
typedef struct cov_msg_theta {
    cov_msg_head h;
    int8_t purpose;
    int32_t for_drone;
    int64_t steps, rng_state, rng_inc;
    int32_t lp_solves, lp_failures;
    int64_t learn_episodes;
    int32_t drone;
    int64_t digest;
    int32_t total, part, parts, offset, count;
} cov_msg_theta;

/* Encoded sizes (a state of n drones on a grid of `levels` levels and
 * `words` words of ground cells). */
int cov_msg_state_size(int n, int levels, int words);
int cov_msg_action_size(void);
int cov_msg_digest_size(int n);
int cov_msg_heartbeat_size(const char *status);
int cov_msg_theta_size(int count);
int cov_msg_recover_size(int len);

/* Encoders: the sealed message into buf (cap bytes); its length, or -1 if
 * it does not fit or a count is out of range. */
int cov_msg_action_encode(uint8_t *buf, int cap, const cov_msg_action *m);
int cov_msg_digest_encode(uint8_t *buf, int cap, const cov_msg_digest *m);
int cov_msg_heartbeat_encode(uint8_t *buf, int cap, const cov_msg_heartbeat *m);
int cov_msg_theta_encode(uint8_t *buf, int cap, const cov_msg_theta *m, const cov_real *values);
int cov_msg_recover_encode(uint8_t *buf, int cap, const cov_msg_head *h, const uint8_t *state,
                           int len);
/* Decoders: 0, or -1 if len bytes are not a sealed message of the type
 * (fingerprint, exact size, count fields, crc) with n drones (and for a
 * state, `levels` levels and `words` words: at most COV_MAX_Z and
 * COV_MSG_WORDS). */
int cov_msg_state_decode(const uint8_t *buf, int len, int n, int levels, int words,
                         cov_msg_state *m);
int cov_msg_heartbeat_decode(const uint8_t *buf, int len, cov_msg_heartbeat *m);
/* A cov.theta_t of at most max_count values: the fields into m, *values at
 * its count big-endian doubles (read them with cov_msg_f64). -1 if the size
 * does not match the count field, or the crc or fingerprint fail. */
int cov_msg_theta_decode(const uint8_t *buf, int len, int max_count, cov_msg_theta *m,
                         const uint8_t **values);
double cov_msg_f64(const uint8_t *be8);

#endif

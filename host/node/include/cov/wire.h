/* Exact sizes of valid received messages, checked before decoding. */
#ifndef COV_WIRE_H
#define COV_WIRE_H

#include "cov/msgs.h"

/* The longest heartbeat status, with its NUL. */
#define COV_WIRE_STATUS_MAX 64

/* Encoded sizes of a cov.state_t for n drones on a grid of `levels` levels
 * and `words` words of ground cells, of a cov.digest_t for n drones, and of
 * a cov.action_t. */
int cov_wire_state_size(int n, int levels, int words);
int cov_wire_action_size(void);
int cov_wire_digest_size(int n);

/* Encoded size of a cov.theta_t with count values. */
int cov_wire_theta_size(int count);

/* The longest state a cov.recover_t carries (the longest this build can
 * encode: every count at its compiled maximum). */
#define COV_WIRE_RECOVER_MAX COV_MSG_STATE_MAX
/* 1 if len bytes can be a cov.recover_t of at most COV_WIRE_RECOVER_MAX
 * state bytes, and its crc matches. */
int cov_wire_recover_ok(const void *data, int len);

/* 1 if len bytes can be a cov.heartbeat_t whose status string is at most
 * COV_WIRE_STATUS_MAX bytes and ends with its NUL, and its crc matches. */
int cov_wire_heartbeat_ok(const void *data, int len);

/* 1 if len is the message's exact size and its crc matches. */
int cov_wire_ok(const void *data, int len, int size);
/* 1 if len bytes are a cov.state_t (a cov.digest_t) for n drones: the exact
 * size, the crc, and its n_drones field is n (for a state, its n_levels and
 * n_words are levels and words too). LCM's decoder allocates the
 * arrays from n_drones before it finds the message too short, and leaks them
 * then: a sealed message whose count disagrees with its size must not reach
 * it. */
int cov_wire_state_ok(const void *data, int len, int n, int levels, int words);
int cov_wire_digest_ok(const void *data, int len, int n);

#endif

/* Authenticated node messages, modelled on MAVLink 2's message signing:
 * every message a node publishes on LCM carries a trailer after its bytes
 * (after the crc field that ends every cov.* message, cov/seal.h),
 *
 *   link (1) | stamp (7, big-endian) | tag (8)
 *
 * link: the sender (0 the simulator, 1 + i drone i); stamp: the sender's
 * clock in microseconds (wall time), strictly increasing over every
 * message the sender signs (a restarted sender continues above its earlier
 * stamps, since wall time moved on); tag: SipHash-2-4 (cov/siphash.h) under
 * the run's 128-bit key of the channel name with its NUL, the message's
 * bytes and the trailer's first 8 bytes. A receiver checks the tag, then
 * the stamp against the last one it accepted from that link on that
 * channel: only a newer one passes (a replay, or a copy of an older
 * message, does not), and it hands the handlers the message without its
 * trailer. Nothing is encrypted.
 *
 * The windows are per link and channel, not per link: a sender's channels
 * travel on different buses (sockets), which a receiver may read in
 * another order than they were sent. Portable: no malloc, no stdio, no OS
 * headers (the firmware's drone signs and checks too). */
#ifndef COV_AUTH_H
#define COV_AUTH_H

#include <stdint.h>

#include "cov/cov_config.h"
#include "cov/siphash.h"

#define COV_AUTH_KEY_SIZE COV_SIPHASH_KEY_SIZE /* a key file holds exactly these bytes */
#define COV_AUTH_TRAILER 16
#define COV_AUTH_LINKS (COV_MAX_DRONES + 1)    /* the simulator and every drone */
#define COV_AUTH_SLOTS 10                      /* the channels of cov/node.h, and others */
#define COV_AUTH_STAMP_MAX ((1ull << 56) - 1)

/* How a received message fared (cov_auth_accept). */
enum { COV_AUTH_OK = 0, COV_AUTH_BAD = -1, COV_AUTH_REPLAY = -2 };

typedef struct cov_auth {
    uint8_t key[COV_AUTH_KEY_SIZE];
    int link;                  /* this sender's link id (cov_auth_link) */
    uint64_t last_sent;        /* the last stamp signed */
    uint64_t last[COV_AUTH_LINKS][COV_AUTH_SLOTS]; /* accepted: the newest stamp (0 none) */
    int64_t bad, replayed;     /* rejected: no valid tag; a stamp not newer */
} cov_auth;

/* The link id of a sender (-1 the simulator, else a drone id). */
static inline int cov_auth_link(int sender)
{
    return sender + 1;
}

void cov_auth_init(cov_auth *a, const uint8_t key[COV_AUTH_KEY_SIZE], int link);

/* Appends the trailer to the len bytes of a message on channel in buf (cap
 * bytes: len + COV_AUTH_TRAILER at least), with the stamp now_us, or the
 * last one + 1 if that is not newer. Returns the signed length, or -1. */
int cov_auth_sign(cov_auth *a, const char *channel, uint8_t *buf, int len, int cap,
                  uint64_t now_us);

/* The tag alone: len bytes (a trailer included) whose tag is right give
 * the message's length (len - COV_AUTH_TRAILER) with *link and *stamp set;
 * else -1. No replay check, no state. */
int cov_auth_verify(const uint8_t key[COV_AUTH_KEY_SIZE], const char *channel,
                    const uint8_t *data, int len, int *link, uint64_t *stamp);

/* A received message: the tag and the replay window. Returns the message's
 * length without its trailer, or COV_AUTH_BAD (counted in a->bad) or
 * COV_AUTH_REPLAY (in a->replayed). Only an accepted message moves the
 * window. */
int cov_auth_accept(cov_auth *a, const char *channel, const uint8_t *data, int len);

/* The same with the trailer apart from the message (a serial link carries
 * the message as a delta and its trailer after it, cov/frame.h): sign
 * writes the COV_AUTH_TRAILER bytes of msg into trailer (0, or -1);
 * accept returns COV_AUTH_OK, COV_AUTH_BAD or COV_AUTH_REPLAY. */
int cov_auth_sign_apart(cov_auth *a, const char *channel, const uint8_t *msg, int len,
                        uint8_t *trailer, uint64_t now_us);
int cov_auth_accept_apart(cov_auth *a, const char *channel, const uint8_t *msg, int len,
                          const uint8_t *trailer);

/* The window slot of a channel (0: not one of the node's channels). */
int cov_auth_slot(const char *channel);

#endif

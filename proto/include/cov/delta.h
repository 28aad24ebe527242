/* Delta frames on the serial link (cov/frame.h): the messages the protocol
 * resends until answered (COV_STATE to a drone, COV_ACTION and COV_DIGEST
 * from it) differ little from the previous one on their channel, so a
 * sender may frame one as its difference from that previous message, the
 * channel's base, on channel id | COV_CH_DELTA. A state of 2 drones on
 * 7 x 7 x 4 is 164 bytes; from one step to the next about 20 of them
 * change, and its delta frame is about 48 bytes on the line instead of 173
 * (experiment 1; an action's, 43 instead of 73).
 *
 *   delta payload:  base_tag | len (2 bytes, little-endian) | ops ...
 *   op:             skip | count | count literal bytes
 *
 * The receiver rebuilds the message from its base: each op copies skip
 * bytes of the base, then count bytes of the op; the rest of the base ends
 * the message. Every message of the link ends with its own seal (the
 * CRC-32 of its bytes, cov/seal.h); base_tag is the base's last byte, a
 * byte of that CRC. A receiver whose base has another tag (it lost a
 * message) drops the delta, as it drops a frame with a bad CRC; a rebuilt
 * message must pass its seal too, so it is the message the sender framed,
 * bit for bit.
 *
 * Lost frames are recovered by the protocol, as before: a state or an
 * answer that did not arrive is resent (the simulator resends its state
 * until every drone answered, a drone answers a repeat again), and a
 * resend is always framed whole: one equal to its channel's base by the
 * codec itself, one encoded anew (the simulator's end-of-run state, which
 * gets a new seq each time) by a sender that calls cov_delta_forget first.
 * A message is framed whole too when its delta would not be shorter, when
 * there is no base yet and on every other channel.
 *
 * Portable: no malloc, no stdio, no OS headers; the caller owns the state. */
#ifndef COV_DELTA_H
#define COV_DELTA_H

#include <stdint.h>

#define COV_CH_DELTA 0x40     /* channel flag: the payload is a delta */
#define COV_DELTA_MSG_MAX 512 /* longer messages always travel whole */
#define COV_DELTA_HEAD 3      /* base_tag and the length */

/* The channels that may travel as deltas (cov/frame.h ids). */
int cov_delta_channel(int channel);

typedef struct cov_delta_base {
    uint8_t buf[COV_DELTA_MSG_MAX];
    int len; /* 0: none yet */
} cov_delta_base;

typedef struct cov_delta_stats {
    uint64_t whole;   /* messages of the delta channels framed (or received) whole */
    uint64_t deltas;  /* ... as deltas */
    uint64_t no_base; /* received deltas dropped: their base was not the receiver's */
    uint64_t broken;  /* received deltas dropped: malformed, or the rebuilt message's seal failed */
} cov_delta_stats;

/* One direction's state, at the sender or at the receiver. */
typedef struct cov_delta {
    cov_delta_base base[3]; /* COV_STATE, COV_ACTION, COV_DIGEST */
    uint8_t work[COV_DELTA_MSG_MAX + COV_DELTA_HEAD];
    cov_delta_stats st;
} cov_delta;

void cov_delta_init(cov_delta *d);

/* The delta of msg (mlen bytes) from base (blen >= 1 bytes) into out (cap
 * bytes): its length, or -1 if it would not be shorter than the message
 * (or does not fit). */
int cov_delta_encode(const uint8_t *base, int blen, const uint8_t *msg, int mlen, uint8_t *out,
                     int cap);
/* Rebuilds the message of a delta (dlen bytes, its base_tag already
 * checked) from base into out (cap bytes): its length, or -1 if the delta
 * is malformed. out must not overlap base. */
int cov_delta_apply(const uint8_t *base, int blen, const uint8_t *delta, int dlen, uint8_t *out,
                    int cap);

/* Sender: how to frame msg (len bytes) of channel. Sets *payload (msg
 * itself, or the delta in d->work) and *frame_channel (channel, or channel
 * | COV_CH_DELTA) and returns the payload's length. The message becomes the
 * channel's base: the caller sends that frame. */
int cov_delta_pack(cov_delta *d, int channel, const uint8_t *msg, int len,
                   const uint8_t **payload, int *frame_channel);

/* Sender: the next message of channel goes whole (it resends one whose
 * first copy may have been lost, in bytes of its own). */
void cov_delta_forget(cov_delta *d, int channel);

/* Receiver: a good frame (its channel and payload). Returns the
 * message's length, with *msg at it (valid until the next call) and
 * *channel the channel without the flag; a delta is rebuilt from its base
 * and becomes the new base, a whole message of a delta channel becomes its
 * base. -1: a delta without its base or a broken one (counted; drop it as a
 * lost frame). */
int cov_delta_unpack(cov_delta *d, int frame_channel, const uint8_t *payload, int len,
                     const uint8_t **msg, int *channel);

#endif

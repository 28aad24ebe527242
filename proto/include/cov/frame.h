/* The serial link between a flight computer and its bridge to LCM: every
 * LCM message (a channel id and its payload) travels as one frame,
 *
 *   0x00 | COBS( seq | channel | payload ... | crc32 ) | 0x00
 *
 * COBS (Cheshire and Baker's consistent overhead byte stuffing) removes
 * every zero from the body, so a zero byte always ends a frame and a
 * receiver that lost bytes or saw garbage resynchronises at the next zero,
 * as MAVLink's start byte does. seq counts the sender's frames (mod 256): a
 * gap is a lost frame. crc32 is the CRC-32 (IEEE 802.3) of seq, channel and
 * payload, little-endian. A frame whose COBS is broken, whose CRC does not
 * match or that is too long is dropped and counted; the protocol above
 * recovers as from a lost datagram (the simulator resends its state until
 * every drone answered).
 *
 * Portable: no malloc, no stdio, no OS headers; the decoder is a state
 * machine fed one byte at a time into a caller-owned buffer. */
#ifndef COV_FRAME_H
#define COV_FRAME_H

#include <stddef.h>
#include <stdint.h>

/* The largest payload: a COV_THETA part of 2048 values (16,384 bytes plus
 * its header fields). */
#define COV_FRAME_PAYLOAD_MAX 16640
/* Body (seq, channel, payload, crc) and its COBS encoding with both zeros. */
#define COV_FRAME_BODY_MAX (COV_FRAME_PAYLOAD_MAX + 6)
#define COV_FRAME_ENCODED_MAX (COV_FRAME_BODY_MAX + COV_FRAME_BODY_MAX / 254 + 3)

/* Channel ids on the serial line: the LCM channels of cov/node.h, and the
 * link's own messages between the bridge and the firmware. An LCM channel's
 * id with COV_CH_DELTA (0x40) set carries the message as its difference
 * from the previous one on that channel (cov/delta.h). */
enum cov_channel {
    COV_CH_NONE = 0,
    COV_CH_STATE = 1,      /* COV_STATE */
    COV_CH_ACTION = 2,     /* COV_ACTION */
    COV_CH_DIGEST = 3,     /* COV_DIGEST */
    COV_CH_HEARTBEAT = 4,  /* COV_HEARTBEAT */
    COV_CH_THETA = 5,      /* COV_THETA */
    COV_CH_RECOVER = 6,    /* COV_RECOVER */
    COV_CH_LCM_LAST = 6,
    COV_CH_BOOT = 0x80,    /* bridge -> firmware: the drone's parameters (cov/pilboot.h) */
    COV_CH_READY = 0x81,   /* firmware -> bridge: booted, or refused (a reason) */
    COV_CH_STATS = 0x82,   /* firmware -> bridge: its figures at the end of the run */
    COV_CH_LOG = 0x83,     /* firmware -> bridge: one line of text */
    COV_CH_ACK = 0x84      /* bridge -> firmware: a COV_THETA frame arrived (its seq
                              field, 8 bytes big-endian): the end-of-run snapshot is
                              resent until acknowledged, the one message that the
                              protocol does not resend itself */
};
/* The LCM channel name of an id (NULL for none or a link message), and the
 * id of a name (COV_CH_NONE if it is not one of the node's channels). */
const char *cov_channel_name(int id);
int cov_channel_id(const char *name);

/* Encodes one frame into out (cap bytes; COV_FRAME_ENCODED_MAX always
 * suffices): the leading and the trailing zero included. Returns its
 * length, or -1 if len > COV_FRAME_PAYLOAD_MAX or cap is too small. */
int cov_frame_encode(uint8_t seq, uint8_t channel, const void *payload, int len, uint8_t *out,
                     int cap);

/* Counters of a receiver. */
typedef struct cov_frame_stats {
    uint64_t frames;       /* good frames */
    uint64_t bytes;        /* bytes fed */
    uint64_t crc_errors;   /* complete frames whose CRC did not match */
    uint64_t cobs_errors;  /* frames whose byte stuffing was broken */
    uint64_t short_frames; /* frames too short for seq, channel and CRC */
    uint64_t overruns;     /* frames longer than the buffer (dropped up to the next zero) */
    uint64_t lost;         /* frames missing by the sequence numbers */
} cov_frame_stats;

/* The decoder: raw bytes go into buf until a zero, then the frame is
 * decoded in place. */
typedef struct cov_frame_rx {
    uint8_t *buf;
    int cap, len;
    int overrun;           /* discarding up to the next zero */
    int have_seq;
    uint8_t next_seq;
    cov_frame_stats st;
    /* the frame just completed (valid until the next call) */
    uint8_t seq, channel;
    const uint8_t *payload;
    int payload_len;
} cov_frame_rx;

/* cap: COV_FRAME_ENCODED_MAX for any frame, less to refuse longer ones. */
void cov_frame_rx_init(cov_frame_rx *r, uint8_t *buf, int cap);
/* Feeds one byte. Returns 1 when it completes a good frame (in r->channel,
 * r->payload, r->payload_len), else 0 (errors are counted in r->st). */
int cov_frame_rx_byte(cov_frame_rx *r, uint8_t byte);

#endif

/* libFuzzer target: the serial link's receive path as the firmware runs it
 * (port/pil/fw_pil.c): the COBS frame decoder (cov_frame_rx_byte) fed the
 * input a byte at a time, every good frame through the delta decoder
 * (cov_delta_unpack: a delta frame rebuilt from its channel's base, which
 * must then pass its seal), and handed on as the firmware
 * does (COV_STATE, COV_HEARTBEAT and COV_THETA to the portable drone core,
 * cov/dronecore.h, with a 2-drone agent of experiment 1; the boot record to
 * its decoder). First input byte: even, the rest is the raw serial stream;
 * odd, the rest is a list of (channel, length, payload) that the harness
 * frames itself (messages re-sealed, frame CRCs computed; with the channel's
 * bit 0x20, through a sender's cov_delta_pack as the bridge frames states),
 * so that mutations reach the message decoders and the protocol behind the
 * two CRCs. Every good frame must re-encode to itself. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cov/delta.h"
#include "cov/dronecore.h"
#include "cov/seal.h"
#include "cov/frame.h"
#include "cov/pilboot.h"
#include "fuzz.h"
#include "../agent_mem.h"

#define RUN_ID 77 /* the run of the seeds (tests/fuzz/corpus/frame) */

static cov_agent agent;
static cov_dronecore core;
static cov_delta link_rx, link_tx;
static uint8_t rxbuf[COV_FRAME_ENCODED_MAX];
static uint8_t enc[COV_FRAME_ENCODED_MAX];
static uint8_t enc2[COV_FRAME_ENCODED_MAX];
static uint8_t theta_buf[COV_FRAME_PAYLOAD_MAX];
static int64_t ignored, resent;
static cov_real stage[COV_MAX_DRONES * COV_THETA_MAX];
static uint8_t got[COV_MAX_DRONES * (COV_THETA_MAX / 2048 + 1)];

/* behind the run (or told to): join, as the firmware does */
static int on_join(void *ctx)
{
    (void)ctx;
    cov_dronecore_join(&core, got, (cov_agent_theta_len(&agent) + 2047) / 2048);
    return 0;
}
static size_t sent;

static void on_send(void *ctx, int channel, const uint8_t *data, int len)
{
    (void)ctx;
    (void)data;
    if (channel < 1 || channel > COV_CH_LCM_LAST || len <= 0)
        abort();
    sent += (size_t)len;
}

static void reset_core(void)
{
    cov_agent_params p;
    cov_agent_params_paper(&p, 1, 2, 7, 7, 4, 1);
    if (test_agent_init(&agent, &p) != COV_AGENT_OK)
        abort();
    const cov_dronecore_io io = {NULL, on_send, NULL, NULL, NULL, on_join, NULL};
    cov_dronecore_init(&core, &agent, 3, 0, RUN_ID, &io, &ignored, &resent);
}

static void handle(const cov_frame_rx *rx, int64_t *now)
{
    /* the frame re-encodes to the same frame */
    int n = cov_frame_encode(rx->seq, rx->channel, rx->payload, rx->payload_len, enc2,
                             (int)sizeof enc2);
    if (n < 0 || rx->payload_len > COV_FRAME_PAYLOAD_MAX)
        abort();
    static uint8_t check[COV_FRAME_ENCODED_MAX];
    cov_frame_rx back;
    cov_frame_rx_init(&back, check, (int)sizeof check);
    int good = 0;
    for (int k = 0; k < n; k++)
        good += cov_frame_rx_byte(&back, enc2[k]);
    if (good != 1 || back.payload_len != rx->payload_len || back.channel != rx->channel ||
        memcmp(back.payload, rx->payload, (size_t)rx->payload_len))
        abort();
    *now += 1000;
    const uint8_t *msg;
    int ch;
    const int len = cov_delta_unpack(&link_rx, rx->channel, rx->payload,
                                     rx->payload_len, &msg, &ch);
    if (len < 0)
        return;
    /* a rebuilt message is sealed, and within the bases' bound */
    if ((rx->channel & COV_CH_DELTA) && !(rx->channel & 0x80) &&
        (len > COV_DELTA_MSG_MAX || !cov_sealed(msg, len)))
        abort();
    if (ch == COV_CH_STATE) {
        cov_dronecore_state(&core, msg, len);
    } else if (ch == COV_CH_HEARTBEAT) {
        int peer = -1;
        if (cov_dronecore_heartbeat(&core, msg, len, *now, &peer) ==
            COV_DC_HB_SERVE) {
            if (peer < 0 || peer >= core.n || peer == core.id)
                abort();
            cov_dronecore_send_theta(&core, peer, 1, peer, 2048, theta_buf, (int)sizeof theta_buf);
        }
    } else if (ch == COV_CH_THETA) {
        /* a learning state for this drone (a part of COV_THETA): staged */
        if (cov_dronecore_theta(&core, msg, len, stage, got, 2048) && core.phase != COV_DC_RUN)
            abort();
    } else if (ch == COV_CH_BOOT) {
        cov_pilboot b;
        if (cov_pilboot_decode(msg, len, &b) == 0 && len != COV_PILBOOT_SIZE)
            abort();
    }
    if (core.phase == COV_DC_OVER)
        reset_core();
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    reset_core();
    cov_delta_init(&link_rx);
    cov_delta_init(&link_tx);
    if (size == 0)
        return 0;
    /* a small receive buffer too, so that overlong frames happen */
    cov_frame_rx rx;
    int cap = data[0] & 2 ? 600 : (int)sizeof rxbuf;
    cov_frame_rx_init(&rx, rxbuf, cap);
    int64_t now = 0;
    if (!(data[0] & 1)) {
        for (size_t k = 1; k < size; k++)
            if (cov_frame_rx_byte(&rx, data[k]))
                handle(&rx, &now);
        goto out;
    }
    fuzz_in in = {data + 1, size - 1};
    uint8_t seq = 0;
    static uint8_t payload[COV_FRAME_PAYLOAD_MAX];
    while (in.left > 0) {
        uint8_t ch = (uint8_t)fuzz_byte(&in);
        int len = (int)(fuzz_u16(&in) % 1024u);
        if ((size_t)len > in.left)
            len = (int)in.left;
        memcpy(payload, in.p, (size_t)len);
        in.p += len;
        in.left -= (size_t)len;
        if (ch & 0x40)
            fuzz_seal_be(payload, (size_t)len); /* past the message's own crc */
        const uint8_t *p = payload;
        int plen = len, fch = ch & 0x8F;
        if (ch & 0x20)
            plen = cov_delta_pack(&link_tx, ch & 0x8F, payload, len, &p, &fch);
        int n = cov_frame_encode(seq++, (uint8_t)fch, p, plen, enc, (int)sizeof enc);
        if (n < 0)
            abort();
        for (int k = 0; k < n; k++)
            if (cov_frame_rx_byte(&rx, enc[k]))
                handle(&rx, &now);
    }
out:
    if (getenv("COV_FUZZ_VERBOSE"))
        fprintf(stderr, "frame: %llu good frames, core at episode %d step %d, %zu bytes sent\n",
                (unsigned long long)rx.st.frames, core.ep, core.t, sent);
    return 0;
}

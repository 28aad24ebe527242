/* libFuzzer target: raw datagrams into LCM's udpm receive path, the
 * project's patched LCM 1.3.1 (third_party/lcm), compiled into this target
 * from its source (lcm_udpm_shim.c: the real udp_read_packet,
 * _recv_short_message, _recv_message_fragment and fragment store, then
 * lcm_udpm_handle and lcm.c's dispatch). The input is a list of datagrams:
 *
 *   byte s (the sender: s & 3), u16 length (little-endian), that many bytes
 *
 * until the input ends (a length past the end takes what is left). A
 * subscriber to every channel checks each message LCM delivers against the
 * datagram that completed it: a channel name of 1 .. 63 bytes; a short
 * message's channel and data exactly the bytes of its datagram (never stale
 * bytes of the receive buffer, never a negative size); a fragmented
 * message's size the one its fragments announce, every byte of it readable
 * (AddressSanitizer: the reassembly buffer has exactly that size). Any
 * memory error in LCM (the unpatched 1.3.1 writes 4 GB past its buffer on
 * tests/fuzz/corpus/lcmudpm/attack-fragment-offset-wraps) or a failed
 * check aborts. */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <lcm/lcm.h>

#include "fuzz.h"
#include "lcm_udpm_shim.h"

#define MAX_DATAGRAMS 512
#define MAGIC_SHORT 0x4c433032u /* "LC02" */
#define MAGIC_LONG 0x4c433033u  /* "LC03" */

static uint32_t be32(const uint8_t *p)
{
    return (uint32_t)p[0] << 24 | (uint32_t)p[1] << 16 | (uint32_t)p[2] << 8 | p[3];
}

typedef struct ctx {
    lcm_shim_feed *feed;
    long shorts, fragmented;
    unsigned sum;
} ctx;

static void fail(const char *what, const char *channel, const lcm_recv_buf_t *rb)
{
    fprintf(stderr, "fuzz_lcmudpm: %s (channel '%.64s', data_size %u)\n", what, channel,
            (unsigned)rb->data_size);
    abort();
}

static void on_message(const lcm_recv_buf_t *rb, const char *channel, void *user)
{
    ctx *c = user;
    size_t n = strnlen(channel, LCM_MAX_CHANNEL_NAME_LENGTH + 1);
    if (n == 0)
        fail("a message on an empty channel name", channel, rb);
    if (n > LCM_MAX_CHANNEL_NAME_LENGTH)
        fail("a channel name longer than LCM_MAX_CHANNEL_NAME_LENGTH", channel, rb);
    if (rb->data_size > LCM_MAX_MESSAGE_SIZE)
        fail("a message larger than LCM_MAX_MESSAGE_SIZE (a negative size?)", channel, rb);
    if (c->feed->last < 0)
        fail("a message before any datagram", channel, rb);
    const lcm_shim_datagram *d = &c->feed->d[c->feed->last];
    if (d->len < 8)
        fail("a message completed by a datagram shorter than LCM's header", channel, rb);
    uint32_t magic = be32(d->bytes);
    if (magic == MAGIC_SHORT) {
        /* header, channel, NUL, data: all of it inside the datagram */
        if (d->len < 8 + n + 1 || memcmp(d->bytes + 8, channel, n) != 0 || d->bytes[8 + n])
            fail("a short message whose channel is not its datagram's", channel, rb);
        if (rb->data_size != d->len - 8 - n - 1)
            fail("a short message whose size is not its datagram's rest", channel, rb);
        if (memcmp(rb->data, d->bytes + 8 + n + 1, rb->data_size) != 0)
            fail("a short message whose data are not its datagram's", channel, rb);
        c->shorts++;
    } else if (magic == MAGIC_LONG) {
        if (d->len < 20)
            fail("a message completed by a fragment shorter than its header", channel, rb);
        if (rb->data_size != be32(d->bytes + 8))
            fail("a fragmented message of another size than its fragments announce", channel,
                 rb);
        const uint8_t *p = rb->data;
        for (uint32_t i = 0; i < rb->data_size; i++)
            c->sum += p[i];
        c->fragmented++;
    } else {
        fail("a message completed by a datagram of neither magic", channel, rb);
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static lcm_shim_datagram d[MAX_DATAGRAMS];
    fuzz_in in = {data, size};
    size_t n = 0;
    while (in.left && n < MAX_DATAGRAMS) {
        unsigned s = fuzz_byte(&in);
        size_t len = fuzz_u16(&in);
        if (len > in.left)
            len = in.left;
        d[n].sender = s & 3;
        d[n].bytes = in.p;
        d[n].len = len;
        in.p += len;
        in.left -= len;
        n++;
    }
    lcm_t *lcm = lcm_create("memq://");
    if (!lcm) {
        fprintf(stderr, "fuzz_lcmudpm: lcm_create(memq://) failed\n");
        abort();
    }
    lcm_shim_feed feed = {.d = d, .n = n};
    ctx c = {.feed = &feed};
    lcm_subscription_t *sub = lcm_subscribe(lcm, ".*", on_message, &c);
    if (!sub || lcm_shim_run(lcm, &feed) != 0) {
        fprintf(stderr, "fuzz_lcmudpm: no receive side\n");
        abort();
    }
    if (feed.next != n)
        fail("LCM's receive thread stopped before the last datagram", "", &(lcm_recv_buf_t){0});
    if (getenv("COV_FUZZ_VERBOSE"))
        fprintf(stderr, "lcmudpm: %zu datagrams: %ld short and %ld fragmented messages, %u bad\n",
                n, c.shorts, c.fragmented, (unsigned)feed.discarded_bad);
    lcm_unsubscribe(lcm, sub);
    lcm_destroy(lcm);
    return 0;
}

/* The node targets' driver (fuzz_node.h). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fuzz_node.h"

/* Under AddressSanitizer (the fuzz build) every allocation made while a
 * node handles a message is watched: none may be larger than
 * FUZZ_HANDLE_ALLOC_MAX, so no length read from a packet (a string's int32
 * length, an array's count) reaches malloc unchecked. What a handler
 * legitimately allocates (decoded arrays of a few drones, a checkpoint of
 * 10 KB, theta parts of 16 KB) is far below. */
#define FUZZ_HANDLE_ALLOC_MAX (64 * 1024)
#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#include <sanitizer/allocator_interface.h>
#define FUZZ_WATCH_ALLOC 1
#endif
#endif
static volatile int watching;
static volatile size_t largest;
#ifdef FUZZ_WATCH_ALLOC
static void on_malloc(const volatile void *p, size_t size)
{
    (void)p;
    if (watching && size > largest)
        largest = size;
}
static void on_free(const volatile void *p)
{
    (void)p;
}
#endif

static void handle_watched(const fuzz_node *f, const char *ch, const uint8_t *msg, size_t len)
{
#ifdef FUZZ_WATCH_ALLOC
    static int hooked;
    if (!hooked) {
        __sanitizer_install_malloc_and_free_hooks(on_malloc, on_free);
        hooked = 1;
    }
#endif
    largest = 0;
    watching = 1;
    f->handle(f->node, ch, msg, (int)len);
    watching = 0;
    if (largest > FUZZ_HANDLE_ALLOC_MAX) {
        fprintf(stderr, "fuzz: handling %zu bytes on %s allocated %zu bytes at once\n", len,
                ch, (size_t)largest);
        abort();
    }
}

void fuzz_node_opts(cov_node_opts *o, int id, const char *ckpt)
{
    cov_node_default_opts(o);
    o->run_id = FUZZ_RUN_ID;
    o->quiet = 1;
    o->warn_s = 1.0;
    o->fail_s = 5.0;
    o->start_s = 2.0;
    o->id = id;
    o->ckpt = ckpt;
    o->checkpoint_every = 0;
}

void fuzz_node_play(const fuzz_node *f, fuzz_in *in)
{
    int64_t now = 0;
    while (in->left && f->running(f->node)) {
        unsigned op = fuzz_byte(in);
        switch (op & 3) {
        case FUZZ_OP_RAW:
        case FUZZ_OP_SEALED: {
            const char *ch = f->channels[(op >> 2) % (unsigned)f->nchannels];
            size_t len = fuzz_u16(in) % (FUZZ_MSG_MAX + 1);
            if (len > in->left)
                len = in->left;
            /* a buffer of exactly the message's size: ASan sees every read
             * past its end */
            uint8_t *msg = malloc(len ? len : 1);
            if (!msg)
                abort();
            memcpy(msg, in->p, len);
            in->p += len;
            in->left -= len;
            if ((op & 3) == FUZZ_OP_SEALED)
                fuzz_seal_be(msg, len);
            handle_watched(f, ch, msg, len);
            free(msg);
            break;
        }
        case FUZZ_OP_POLL:
            now += (int64_t)(fuzz_byte(in) + 1) * 100;
            f->poll(f->node, now);
            break;
        default:
            now += (int64_t)fuzz_u16(in) * 10000;
            f->poll(f->node, now);
            break;
        }
        /* the node's own publications come back to it, as on a network */
        while (lcm_handle_timeout(f->lcm, 0) > 0)
            ;
    }
}

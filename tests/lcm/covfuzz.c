/* covfuzz: publishes malformed traffic on every channel of the project for a
 * while: random bytes, truncated messages, messages of the wrong type, and
 * well-formed messages from senders that do not exist. Test helper: a run
 * must ignore (and count) all of it and give the same result. It sends on the
 * run's main bus and its two hot-path buses (cov_lcm_open_buses), each
 * channel mostly on its own bus, one in four on any. It never publishes on
 * a default network: the URL is required (tests give the private
 * namespace's).
 * --forge attacks an authenticated run (cov/auth.h) with what it hears:
 * replays of its messages as they were, and forged ones: a COV_STATE with
 * its episode + 5 and its CRC recomputed (sent without a trailer, with the
 * old one, or with a fresh stamp and a random tag), any message with a
 * random tag, or with a newer stamp under its old tag.
 *   covfuzz --lcm-url URL [--one-bus] [--mirror | --forge] [--seconds S] [--rate N]
 *           [--seed S] */
#define _POSIX_C_SOURCE 200809L
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <lcm/lcm.h>

#include "cov/auth.h"
#include "cov/rng.h"
#include "cov/ckpt.h"
#include "cov/cli.h"
#include "cov/node.h"
#include "cov_action_t.h"
#include "cov_digest_t.h"
#include "cov_state_t.h"

static const char *channels[] = {"COV_STATE", "COV_ACTION", "COV_DIGEST",
                                 "COV_HEARTBEAT", "COV_EPISODE", "COV_EVAL", "COV_THETA",
                                 "COV_RUN", "COV_RECOVER"};
#define N_CHANNELS ((uint32_t)(sizeof channels / sizeof channels[0]))

static int encode_some(cov_rng *r, int type, unsigned char *buf, int cap)
{
    int16_t xs[2] = {3, 3};
    double rw[2] = {0.1, 0.1};
    int64_t dg[2] = {1, 2};
    switch (type) {
    case 0: {
        cov_state_t m;
        memset(&m, 0, sizeof m);
        m.sender = 7 + (int)cov_rng_below(r, 50);     /* not the simulator */
        m.episode = (int)cov_rng_below(r, 5);
        m.n_drones = 2;
        m.x = xs;
        m.y = xs;
        m.z = xs;
        m.start_x = m.start_y = m.start_z = xs;
        m.reward = rw;
        return cov_state_t_encode(buf, 0, cap, &m);
    }
    case 1: {
        cov_action_t m;
        memset(&m, 0, sizeof m);
        m.sender = 100 + (int)cov_rng_below(r, 50);   /* no such drone */
        m.joint = 3;
        return cov_action_t_encode(buf, 0, cap, &m);
    }
    default: {
        cov_digest_t m;
        memset(&m, 0, sizeof m);
        m.sender = 99;
        m.n_drones = 2;
        m.digest = dg;
        return cov_digest_t_encode(buf, 0, cap, &m);
    }
    }
}

/* --mirror: the messages heard on the network, most recent last, whose
 * corrupted copies are published */
#define RING 64
typedef struct heard {
    int bus;
    char channel[32];
    int len;
    unsigned char data[1024];
} heard;
static heard ring[RING];
static int nring, ring_next;

static void on_any(const lcm_recv_buf_t *rb, const char *channel, void *user)
{
    int bus = (int)(intptr_t)user;
    if (rb->data_size > sizeof ring[0].data || strlen(channel) >= sizeof ring[0].channel)
        return;
    heard *h = &ring[ring_next];
    h->bus = bus;
    ring_next = (ring_next + 1) % RING;
    if (nring < RING)
        nring++;
    snprintf(h->channel, sizeof h->channel, "%s", channel);
    h->len = (int)rb->data_size;
    memcpy(h->data, rb->data, rb->data_size);
}

/* A corrupted copy of a real message: bits flipped, a random tail, cut
 * short, or whole and re-sealed (a valid CRC-32) but with another run id: a
 * foreign run's message. Returns its length. */
static int corrupt(cov_rng *r, const heard *h, unsigned char *buf, int cap)
{
    int len = h->len;
    memcpy(buf, h->data, (size_t)len);
    switch (cov_rng_below(r, 4)) {
    case 0: { /* bit flips (the CRC no longer matches) */
        int flips = 1 + (int)cov_rng_below(r, 4);
        for (int k = 0; k < flips && len > 0; k++)
            buf[cov_rng_below(r, (uint32_t)len)] ^= (unsigned char)(1u << cov_rng_below(r, 8));
        return len;
    }
    case 1: { /* a random tail */
        int keep = len > 0 ? (int)cov_rng_below(r, (uint32_t)len) : 0;
        int n = keep + (int)cov_rng_below(r, 64);
        if (n > cap)
            n = cap;
        for (int k = keep; k < n; k++)
            buf[k] = (unsigned char)cov_rng_next(r);
        return n;
    }
    case 2: /* cut short */
        return len > 1 ? (int)cov_rng_below(r, (uint32_t)len) : 0;
    default: { /* another run's: the run id field (after utime, episode, step,
                * sender, seq) changed, the CRC sealed again */
        if (len < 8 + 36 + 4)
            return len;
        uint64_t other = cov_rng_next(r) | 1u;
        for (int k = 0; k < 8; k++)
            buf[36 + k] = (unsigned char)(other >> (56 - 8 * k));
        uint32_t c = cov_crc32(0, buf, (size_t)len - 4);
        buf[len - 4] = (unsigned char)(c >> 24);
        buf[len - 3] = (unsigned char)(c >> 16);
        buf[len - 2] = (unsigned char)(c >> 8);
        buf[len - 1] = (unsigned char)c;
        return len;
    }
    }
}

static void reseal(unsigned char *buf, int len)
{
    uint32_t c = cov_crc32(0, buf, (size_t)len - 4);
    buf[len - 4] = (unsigned char)(c >> 24);
    buf[len - 3] = (unsigned char)(c >> 16);
    buf[len - 2] = (unsigned char)(c >> 8);
    buf[len - 1] = (unsigned char)c;
}

/* --forge: counts of what was sent */
enum { F_REPLAY, F_STATE_BARE, F_STATE_OLD_TAG, F_STATE_RANDOM_TAG, F_RANDOM_TAG, F_NEWER_STAMP,
       F_KINDS };
static const char *forge_names[F_KINDS] = {
    "replays", "states +5 without a trailer", "states +5 under their old tag",
    "states +5 with a fresh stamp and a random tag", "messages with a random tag",
    "messages with a newer stamp under their old tag"};

/* A forged or replayed copy of a heard (signed) message into buf; its
 * length, or -1 if h cannot carry that attack. */
static int forge(cov_rng *r, const heard *h, unsigned char *buf, int *kind)
{
    int len = h->len, mlen = h->len - COV_AUTH_TRAILER;
    if (mlen < 48)
        return -1;
    memcpy(buf, h->data, (size_t)len);
    int k = (int)cov_rng_below(r, F_KINDS);
    if (k >= F_STATE_BARE && k <= F_STATE_RANDOM_TAG && strcmp(h->channel, "COV_STATE"))
        k = F_RANDOM_TAG;
    *kind = k;
    unsigned char *t = buf + mlen;
    switch (k) {
    case F_REPLAY:
        return len;
    case F_STATE_BARE:
    case F_STATE_OLD_TAG:
    case F_STATE_RANDOM_TAG: { /* the episode field (after the fingerprint and utime) + 5 */
        uint32_t ep = ((uint32_t)buf[16] << 24 | (uint32_t)buf[17] << 16 |
                       (uint32_t)buf[18] << 8 | buf[19]) + 5u;
        for (int b = 0; b < 4; b++)
            buf[16 + b] = (unsigned char)(ep >> (24 - 8 * b));
        reseal(buf, mlen);
        if (k == F_STATE_BARE)
            return mlen;
        if (k == F_STATE_OLD_TAG)
            return len;
        /* then a fresh stamp, a random tag */
    }
    /* fall through */
    case F_NEWER_STAMP: { /* the stamp ahead by up to an hour */
        uint64_t st = 0;
        for (int b = 0; b < 7; b++)
            st = st << 8 | t[1 + b];
        st += 1 + cov_rng_below(r, 1u << 31) % 3600000000u;
        for (int b = 0; b < 7; b++)
            t[1 + b] = (unsigned char)(st >> (8 * (6 - b)));
        if (k == F_NEWER_STAMP)
            return len;
    }
    /* fall through */
    default:
        for (int b = 8; b < 16; b++)
            t[b] = (unsigned char)cov_rng_next(r);
        return len;
    }
}

enum { OPT_URL = 1, OPT_ONE_BUS, OPT_MIRROR, OPT_SECONDS, OPT_RATE, OPT_SEED, OPT_FORGE };

static const cov_cli_opt opts[] = {
    {"lcm-url", COV_CLI_VALUE, OPT_URL, "URL", "the LCM network to disturb (required)"},
    {"one-bus", COV_CLI_FLAG, OPT_ONE_BUS, NULL, "only the URL's bus (not the hot path's)"},
    {"mirror", COV_CLI_FLAG, OPT_MIRROR, NULL,
     "also send corrupted copies of the real messages it hears"},
    {"forge", COV_CLI_FLAG, OPT_FORGE, NULL,
     "send only forged and replayed copies of the signed\nmessages it hears"},
    {"seconds", COV_CLI_VALUE, OPT_SECONDS, "S", "for how long (default 3)"},
    {"rate", COV_CLI_VALUE, OPT_RATE, "N", "messages a second (default 2000)"},
    {"seed", COV_CLI_VALUE, OPT_SEED, "S", "the random bytes' seed (default 1)"},
    {0},
};

static const cov_cli_spec spec = {
    .prog = "covfuzz",
    .synopsis = "covfuzz --lcm-url URL [--one-bus] [--mirror] [--seconds S] [--rate N]\n"
                "        [--seed S]",
    .about = "Test only: publishes malformed and foreign messages on every channel of a\n"
             "run's network (the URL's bus and the hot path's), which the run must ignore.\n",
    .opts = opts,
    .footer = "Exit status: 0 done, 1 LCM failed, 2 bad usage.\n",
};

int main(int argc, char **argv)
{
    const char *url = NULL;
    double seconds = 3.0;
    long rate = 2000;
    uint64_t seed = 1;
    int mirror = 0, one_bus = 0, forging = 0;
    long forged[F_KINDS] = {0};
    cov_cli cli;
    cov_cli_init(&cli, &spec, argc, argv, NULL);
    char *arg;
    for (int id; (id = cov_cli_next(&cli, &arg)) != COV_CLI_END;) {
        long l;
        switch (id) {
        case COV_CLI_EXIT:
            return cli.status;
        case COV_CLI_ARG:
            return cov_cli_error(&cli, "unexpected argument '%s'", arg);
        case OPT_URL:
            url = arg;
            break;
        case OPT_ONE_BUS:
            one_bus = 1;
            break;
        case OPT_MIRROR:
            mirror = 1;
            break;
        case OPT_FORGE:
            forging = 1;
            break;
        case OPT_SECONDS:
            if (cov_cli_int(&cli, "--seconds", arg, 1, 100000, "seconds", &l))
                return COV_EXIT_REFUSED;
            seconds = (double)l;
            break;
        case OPT_RATE:
            if (cov_cli_int(&cli, "--rate", arg, 1, 1000000, "a rate", &l))
                return COV_EXIT_REFUSED;
            rate = l;
            break;
        case OPT_SEED:
            if (cov_parse_u64(arg, &seed))
                return cov_cli_error(&cli, "--seed: '%s' is not a seed (0 .. 2^64-1)", arg);
            break;
        }
    }
    if (!url)
        return cov_cli_usage_error(&cli, "missing --lcm-url (covfuzz never disturbs a default "
                                   "network)");
    /* the run's buses: the main one and, unless --one-bus, the hot path's */
    cov_node_opts o;
    cov_node_default_opts(&o);
    o.lcm_url = url;
    o.one_bus = one_bus;
    cov_error e;
    lcm_t *bus[3];
    if (cov_lcm_open_buses(&o, &bus[0], &bus[1], &bus[2], &e)) {
        fprintf(stderr, "covfuzz: %s\n", e.msg);
        return 1;
    }
    int nbus = bus[1] ? 3 : 1;
    lcm_t *lcm = bus[0];
    cov_rng r;
    cov_rng_seed(&r, seed, 77);
    long sent = 0, total = (long)(seconds * (double)rate);
    struct timespec gap = {0, 1000000000L / (rate > 0 ? rate : 1)};
    unsigned char buf[1100];
    if (mirror || forging)
        for (int b = 0; b < nbus; b++)
            lcm_subscribe(bus[b], ".*", on_any, (void *)(intptr_t)b);
    long mirrored = 0;
    for (long k = 0; k < total; k++) {
        if (forging) {
            for (int b = 0; b < nbus; b++)
                while (lcm_handle_timeout(bus[b], 0) > 0)
                    ;
            int kind, n = -1;
            const heard *h = NULL;
            for (int tries = 0; nring > 0 && n < 0 && tries < 8; tries++) {
                h = &ring[cov_rng_below(&r, (uint32_t)nring)];
                n = forge(&r, h, buf, &kind);
            }
            if (n >= 0) {
                lcm_publish(bus[h->bus], h->channel, buf, (unsigned)n);
                forged[kind]++;
                sent++;
            }
            nanosleep(&gap, NULL);
            continue;
        }
        if (mirror) {
            for (int b = 0; b < nbus; b++)
                while (lcm_handle_timeout(bus[b], 0) > 0)
                    ;
            if (nring > 0 && (k & 1)) { /* every other one: a copy of a real message */
                const heard *h = &ring[cov_rng_below(&r, (uint32_t)nring)];
                int n = corrupt(&r, h, buf, (int)sizeof buf);
                lcm_publish(bus[h->bus], h->channel, buf, (unsigned)n);
                sent++;
                mirrored++;
                nanosleep(&gap, NULL);
                continue;
            }
        }
        const char *ch = channels[cov_rng_below(&r, N_CHANNELS)];
        int kind = (int)cov_rng_below(&r, 4), len;
        if (kind == 0) { /* random bytes */
            len = (int)cov_rng_below(&r, 300);
            for (int i = 0; i < len; i++)
                buf[i] = (unsigned char)cov_rng_next(&r);
        } else {
            /* a whole message of some type; on a channel of another type
             * its fingerprint does not match; truncated for kind 1 */
            int type = (int)cov_rng_below(&r, 4);
            len = encode_some(&r, type, buf, sizeof buf);
            if (kind == 1 && len > 1)
                len = (int)cov_rng_below(&r, (uint32_t)len);
        }
        /* on the bus of its channel, and one in four on any bus */
        int b = !strcmp(ch, "COV_STATE") ? 1 : !strcmp(ch, "COV_ACTION") ? 2 : 0;
        if (cov_rng_below(&r, 4) == 0)
            b = (int)cov_rng_below(&r, 3);
        lcm_publish(bus[b < nbus ? b : 0], ch, buf, (unsigned)len);
        sent++;
        nanosleep(&gap, NULL);
    }
    for (int b = 0; b < nbus; b++)
        lcm_destroy(bus[b]);
    (void)lcm;
    if (forging) {
        printf("covfuzz: published %ld forged or replayed messages:", sent);
        for (int k = 0; k < F_KINDS; k++)
            printf("%s %ld %s", k ? "," : "", forged[k], forge_names[k]);
        printf("\n");
        return 0;
    }
    printf("covfuzz: published %ld malformed or foreign messages (%ld corrupted copies of real "
           "ones)\n", sent, mirrored);
    return 0;
}

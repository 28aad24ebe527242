/* covfuzz: publishes malformed traffic on every channel of the project for a
 * while: random bytes, truncated messages, messages of the wrong type, and
 * well-formed messages from senders that do not exist. Test helper: a run
 * must ignore (and count) all of it and give the same result.
 *   covfuzz [--lcm-url URL] [--seconds S] [--rate N] [--seed S] */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <lcm/lcm.h>

#include "cov/rng.h"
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

int main(int argc, char **argv)
{
    const char *url = NULL;
    double seconds = 3.0;
    long rate = 2000;
    uint64_t seed = 1;
    for (int i = 1; i + 1 < argc; i += 2) {
        if (!strcmp(argv[i], "--lcm-url"))
            url = argv[i + 1];
        else if (!strcmp(argv[i], "--seconds"))
            seconds = atof(argv[i + 1]);
        else if (!strcmp(argv[i], "--rate"))
            rate = atol(argv[i + 1]);
        else if (!strcmp(argv[i], "--seed"))
            seed = strtoull(argv[i + 1], NULL, 10);
    }
    lcm_t *lcm = lcm_create(url);
    if (!lcm) {
        fprintf(stderr, "covfuzz: cannot open LCM\n");
        return 1;
    }
    cov_rng r;
    cov_rng_seed(&r, seed, 77);
    long sent = 0, total = (long)(seconds * (double)rate);
    struct timespec gap = {0, 1000000000L / (rate > 0 ? rate : 1)};
    unsigned char buf[512];
    for (long k = 0; k < total; k++) {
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
        lcm_publish(lcm, ch, buf, (unsigned)len);
        sent++;
        nanosleep(&gap, NULL);
    }
    lcm_destroy(lcm);
    printf("covfuzz: published %ld malformed or foreign messages\n", sent);
    return 0;
}

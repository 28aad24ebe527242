/* covdgram: sends malformed LCM datagrams, raw UDP below the LCM library,
 * to a run's three buses (the URL's port, port + 1, port + 2:
 * cov_lcm_bus_url). Test helper: every process of a run must live, and the
 * run equal covtrain's, whatever arrives. The kinds are the datagrams that
 * killed LCM 1.3.1's receivers (lcm_udpm.c; third_party/lcm/README.md) and
 * others of the same family; each kind is sent from a socket of its own
 * (its own sender: LCM reassembles fragments per sender).
 *
 *   covdgram [--lcm-url URL] [--kind NAME]... [--seconds S] [--interval-ms N] [--once]
 *   covdgram --list                 the kinds
 *   covdgram --seeds DIR            writes the kinds (and well-formed
 *                                   messages) as seeds of the fuzz target
 *                                   lcmudpm (tests/fuzz/corpus/lcmudpm)
 *
 * It sends only inside a private network namespace (scripts/netns.sh): on
 * the host's network it would disturb every other LCM program there. Prints
 * "covdgram: round R sent" after the first round and a count at the end
 * (SIGTERM or SIGINT, --seconds, or after one round with --once). */
#define _GNU_SOURCE
#include <arpa/inet.h>
#include <errno.h>
#include <netinet/in.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "cov/cli.h"
#include "cov/node.h"

#define MAX_DG 4
typedef struct dgram {
    size_t len;
    uint8_t b[160];
} dgram;
typedef struct kind {
    const char *name;
    const char *what;
    int n;          /* datagrams, sent in this order */
    dgram d[MAX_DG];
    int wellformed; /* a seed only: a message LCM must deliver */
} kind;

static void put32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)(v >> 24);
    p[1] = (uint8_t)(v >> 16);
    p[2] = (uint8_t)(v >> 8);
    p[3] = (uint8_t)v;
}

#define SHORT 0x4c433032u /* "LC02" */
#define LONG 0x4c433033u  /* "LC03" */

/* a short message: header, channel (chlen bytes as given: its NUL counted
 * or not), data */
static void short_msg(dgram *d, uint32_t seq, const char *ch, size_t chlen, const char *data,
                      size_t dlen)
{
    put32(d->b, SHORT);
    put32(d->b + 4, seq);
    memcpy(d->b + 8, ch, chlen);
    memcpy(d->b + 8 + chlen, data, dlen);
    d->len = 8 + chlen + dlen;
}

/* a fragment: header, then (fragment 0) the channel with its NUL, then fill
 * bytes of payload */
static void fragment(dgram *d, uint32_t seq, uint32_t size, uint32_t offset, uint16_t no,
                     uint16_t count, const char *ch, size_t fill)
{
    put32(d->b, LONG);
    put32(d->b + 4, seq);
    put32(d->b + 8, size);
    put32(d->b + 12, offset);
    d->b[16] = (uint8_t)(no >> 8);
    d->b[17] = (uint8_t)no;
    d->b[18] = (uint8_t)(count >> 8);
    d->b[19] = (uint8_t)count;
    size_t at = 20;
    if (ch) {
        memcpy(d->b + at, ch, strlen(ch) + 1);
        at += strlen(ch) + 1;
    }
    memset(d->b + at, 'A' + (no % 26), fill);
    d->len = at + fill;
}

enum { N_KINDS_MAX = 32 };
static kind kinds[N_KINDS_MAX];
static int n_kinds;

static kind *add(const char *name, const char *what)
{
    kind *k = &kinds[n_kinds++];
    memset(k, 0, sizeof *k);
    k->name = name;
    k->what = what;
    return k;
}

static void make_kinds(void)
{
    kind *k;
    /* the three datagrams of the attack on a live run, byte for byte */
    k = add("frag-offset-wraps",
            "134 bytes: fragment 0 of 2 at offset 0xFFFFFFF0 of a 1000-byte message on "
            "COV_HEARTBEAT (offset + size wraps past the bounds check in 32 bits)");
    fragment(&k->d[k->n++], 7, 1000, 0xFFFFFFF0u, 0, 2, "COV_HEARTBEAT", 100);
    k = add("frag-no-channel",
            "20 bytes: a fragment 0 at offset 50 of a 100-byte message, all header, no "
            "channel name (0 - 1 bytes of payload left)");
    fragment(&k->d[k->n++], 8, 100, 50, 0, 2, NULL, 0);
    k = add("short-unterminated",
            "17 bytes: a short message 'COV_STATE' without its NUL (strlen reads on into "
            "stale bytes)");
    short_msg(&k->d[k->n++], 9, "COV_STATE", 9, "", 0);
    k = add("short-empty-channel", "9 bytes: a short message on the empty channel name");
    short_msg(&k->d[k->n++], 10, "", 1, "", 0);
    /* the same attack on the hot-path buses' channels */
    k = add("frag-offset-wraps-state", "the 134-byte attack on COV_STATE");
    fragment(&k->d[k->n++], 11, 1000, 0xFFFFFFF0u, 0, 2, "COV_STATE", 104);
    k = add("frag-offset-wraps-action", "the 134-byte attack on COV_ACTION");
    fragment(&k->d[k->n++], 12, 1000, 0xFFFFFFF0u, 0, 2, "COV_ACTION", 103);
    /* others of the same family */
    k = add("short-header-only", "8 bytes: a short message's header alone");
    short_msg(&k->d[k->n++], 13, "", 0, "", 0);
    k = add("frag-header-cut", "12 bytes: a fragment cut inside its header");
    fragment(&k->d[k->n], 14, 100, 0, 0, 2, NULL, 0);
    k->d[k->n++].len = 12;
    k = add("frag-channel-unterminated",
            "a fragment 0 whose channel name runs to the end of the datagram");
    fragment(&k->d[k->n], 15, 100, 0, 0, 2, NULL, 0);
    memcpy(k->d[k->n].b + 20, "COV_HEARTBEATCOV_HEARTBEAT", 26);
    k->d[k->n++].len = 46;
    k = add("frag-offset-past-end",
            "fragment 1 of 2 at the message's end (offset = size), after a good fragment 0");
    fragment(&k->d[k->n++], 16, 120, 0, 0, 2, "COV_HEARTBEAT", 60);
    fragment(&k->d[k->n++], 16, 120, 120, 1, 2, NULL, 60);
    k = add("frag-number-past-count",
            "fragment 5 of a 2-fragment message, after a good fragment 0");
    fragment(&k->d[k->n++], 17, 120, 0, 0, 2, "COV_HEARTBEAT", 60);
    fragment(&k->d[k->n++], 17, 120, 60, 5, 2, NULL, 60);
    k = add("frag-duplicate",
            "fragment 0 of a 2-fragment message twice (it must not complete the message)");
    fragment(&k->d[k->n++], 18, 120, 0, 0, 2, "COV_HEARTBEAT", 60);
    fragment(&k->d[k->n++], 18, 120, 0, 0, 2, "COV_HEARTBEAT", 60);
    k = add("frag-zero-count", "a fragment 0 of a message of 0 fragments");
    fragment(&k->d[k->n++], 19, 120, 0, 0, 0, "COV_HEARTBEAT", 60);
    k = add("frag-huge", "a fragment 0 of a message of 4 GB - 1");
    fragment(&k->d[k->n++], 20, 0xFFFFFFFFu, 0, 0, 2, "COV_HEARTBEAT", 60);
    k = add("channel-too-long", "a short message on a 64-byte channel name");
    short_msg(&k->d[k->n++], 21, "COV_HEARTBEAT_COV_HEARTBEAT_COV_HEARTBEAT_COV_HEARTBEAT_XXXXXXXX",
              65, "x", 1);
    /* well-formed for LCM, not for a log: covlog records none of them */
    k = add("channel-control-char", "a short message on the channel 'COV\\001HEARTBEAT'");
    short_msg(&k->d[k->n++], 22, "COV\001HEARTBEAT", 14, "data", 4);
    k = add("channel-not-ascii",
            "a short message on the channel 'COV_\\303\\251T' (UTF-8, not ASCII)");
    short_msg(&k->d[k->n++], 23, "COV_\303\251T", 8, "data", 4);
    k = add("channel-not-utf8", "a short message on the channel '\\377\\376' (not UTF-8)");
    short_msg(&k->d[k->n++], 30, "\377\376", 3, "data", 4);
    /* seeds only: what LCM must deliver */
    k = add("ok-short", "a short message on COV_HEARTBEAT");
    short_msg(&k->d[k->n++], 24, "COV_HEARTBEAT", 14, "0123456789", 10);
    k->wellformed = 1;
    k = add("ok-fragmented", "a 150-byte message on COV_THETA in 3 fragments, the last first");
    fragment(&k->d[k->n++], 25, 150, 100, 2, 3, NULL, 50);
    fragment(&k->d[k->n++], 25, 150, 0, 0, 3, "COV_THETA", 50);
    fragment(&k->d[k->n++], 25, 150, 50, 1, 3, NULL, 50);
    fragment(&k->d[k->n++], 25, 150, 100, 2, 3, NULL, 50);
    k->wellformed = 1;
    k = add("ok-stale-then-unterminated",
            "a COV_HEARTBEAT, then the 17-byte 'COV_STATE' without NUL over its stale bytes");
    short_msg(&k->d[k->n++], 26, "COV_HEARTBEAT", 14, "0123456789", 10);
    short_msg(&k->d[k->n++], 27, "COV_STATE", 9, "", 0);
    k->wellformed = 1;
    k = add("ok-stale-then-frag-no-channel",
            "a COV_EPISODE whose byte 20 is 0, then the 20-byte fragment 0 with no channel over "
            "it (the empty name: frag_size underflowed)");
    short_msg(&k->d[k->n++], 28, "COV_EPISODE", 12, "\0\0\0\0", 4);
    fragment(&k->d[k->n++], 29, 100, 50, 0, 2, NULL, 0);
    k->wellformed = 1;
}

static volatile sig_atomic_t stop;
static void on_signal(int sig)
{
    (void)sig;
    stop = 1;
}

/* the fuzz target's input format: sender byte, u16 length little-endian,
 * bytes (tests/fuzz/fuzz_lcmudpm.c) */
static int write_seeds(const char *dir)
{
    if (mkdir(dir, 0755) != 0 && errno != EEXIST) {
        fprintf(stderr, "covdgram: %s: %s\n", dir, strerror(errno));
        return 1;
    }
    for (int i = 0; i < n_kinds; i++) {
        char path[4096];
        snprintf(path, sizeof path, "%s/%s%s", dir, kinds[i].wellformed ? "" : "attack-",
                 kinds[i].name);
        FILE *f = fopen(path, "wb");
        if (!f) {
            fprintf(stderr, "covdgram: %s: %s\n", path, strerror(errno));
            return 1;
        }
        for (int j = 0; j < kinds[i].n; j++) {
            const dgram *d = &kinds[i].d[j];
            uint8_t h[3] = {(uint8_t)(i & 3), (uint8_t)d->len, (uint8_t)(d->len >> 8)};
            fwrite(h, 1, 3, f);
            fwrite(d->b, 1, d->len, f);
        }
        if (fclose(f) != 0) {
            fprintf(stderr, "covdgram: %s: write failed\n", path);
            return 1;
        }
    }
    return 0;
}

/* udpm://GROUP:PORT?... -> address */
static int parse_url(const char *url, struct sockaddr_in *to)
{
    char host[64];
    unsigned port;
    if (sscanf(url, "udpm://%63[0-9.]:%u", host, &port) != 2 || port == 0 || port > 65535)
        return -1;
    memset(to, 0, sizeof *to);
    to->sin_family = AF_INET;
    to->sin_port = htons((uint16_t)port);
    return inet_aton(host, &to->sin_addr) ? 0 : -1;
}

/* 1 when this process is in a network namespace other than init's */
static int private_netns(void)
{
    struct stat a, b;
    if (stat("/proc/self/ns/net", &a) != 0 || stat("/proc/1/ns/net", &b) != 0)
        return getenv("COV_IN_NETNS") && !strcmp(getenv("COV_IN_NETNS"), "1");
    return a.st_ino != b.st_ino || a.st_dev != b.st_dev;
}

static const char usage[] =
    "usage: covdgram [--lcm-url URL] [--kind NAME]... [--seconds S] "
    "[--interval-ms N] [--once] | --list | --seeds DIR\n";

int main(int argc, char **argv)
{
    make_kinds();
    const char *url = NULL, *want[N_KINDS_MAX];
    int n_want = 0, once = 0;
    double seconds = 60, interval_ms = 5;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        const char *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            printf("%s", usage);
            return 0;
        } else if (!strcmp(a, "--version")) {
            cov_cli_version("covdgram", stdout);
            return 0;
        } else if (!strcmp(a, "--list")) {
            for (int k = 0; k < n_kinds; k++)
                printf("%-28s %s%s\n", kinds[k].name, kinds[k].what,
                       kinds[k].wellformed ? " (a fuzz seed only)" : "");
            return 0;
        } else if (!strcmp(a, "--seeds") && v) {
            return write_seeds(v);
        } else if (!strcmp(a, "--lcm-url") && v) {
            url = v, i++;
        } else if (!strcmp(a, "--kind") && v && n_want < N_KINDS_MAX) {
            want[n_want++] = v, i++;
        } else if (!strcmp(a, "--seconds") && v) {
            seconds = atof(v), i++;
        } else if (!strcmp(a, "--interval-ms") && v) {
            interval_ms = atof(v), i++;
        } else if (!strcmp(a, "--once")) {
            once = 1;
        } else {
            fprintf(stderr, "%s", usage);
            return 2;
        }
    }
    int use[N_KINDS_MAX] = {0};
    for (int w = 0; w < n_want; w++) {
        int found = 0;
        for (int k = 0; k < n_kinds; k++)
            if (!strcmp(want[w], kinds[k].name))
                use[k] = found = 1;
        if (!found) {
            fprintf(stderr, "covdgram: no kind '%s' (covdgram --list)\n", want[w]);
            return 2;
        }
    }
    for (int k = 0; k < n_kinds; k++)
        if (!n_want && !kinds[k].wellformed)
            use[k] = 1;
    if (!private_netns()) {
        fprintf(stderr, "covdgram: not in a private network namespace: it sends only there "
                        "(sh scripts/netns.sh covdgram ...), never on the host's network\n");
        return 2;
    }
    if (!url)
        url = getenv("LCM_DEFAULT_URL") && *getenv("LCM_DEFAULT_URL") ? getenv("LCM_DEFAULT_URL")
                                                                      : COV_DEFAULT_LCM_URL;
    struct sockaddr_in to[3];
    char bus[3][1024];
    cov_error e;
    snprintf(bus[0], sizeof bus[0], "%s", url);
    if (cov_lcm_bus_url(url, COV_BUS_STATE, bus[1], sizeof bus[1], &e) <= 0 ||
        cov_lcm_bus_url(url, COV_BUS_ACTION, bus[2], sizeof bus[2], &e) <= 0) {
        fprintf(stderr, "covdgram: %s: not a udpm URL with hot-path buses\n", url);
        return 2;
    }
    for (int b = 0; b < 3; b++)
        if (parse_url(bus[b], &to[b]) != 0) {
            fprintf(stderr, "covdgram: cannot read the group and port of '%s'\n", bus[b]);
            return 2;
        }
    int fd[N_KINDS_MAX];
    for (int k = 0; k < n_kinds; k++) {
        fd[k] = -1;
        if (!use[k])
            continue;
        fd[k] = socket(AF_INET, SOCK_DGRAM, 0);
        unsigned char ttl = 0, loop = 1;
        if (fd[k] < 0 || setsockopt(fd[k], IPPROTO_IP, IP_MULTICAST_TTL, &ttl, sizeof ttl) ||
            setsockopt(fd[k], IPPROTO_IP, IP_MULTICAST_LOOP, &loop, sizeof loop)) {
            perror("covdgram: socket");
            return 1;
        }
    }
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    struct timespec t0, now;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    long long sent = 0, failed = 0, rounds = 0;
    while (!stop) {
        for (int k = 0; k < n_kinds; k++)
            for (int b = 0; use[k] && b < 3; b++)
                for (int j = 0; j < kinds[k].n; j++) {
                    const dgram *d = &kinds[k].d[j];
                    if (sendto(fd[k], d->b, d->len, 0, (struct sockaddr *)&to[b], sizeof to[b]) ==
                        (ssize_t)d->len)
                        sent++;
                    else
                        failed++;
                }
        if (++rounds == 1) {
            printf("covdgram: round 1 sent (%lld datagrams to %s and ports +1, +2)\n", sent,
                   bus[0]);
            fflush(stdout);
        }
        clock_gettime(CLOCK_MONOTONIC, &now);
        double el = (double)(now.tv_sec - t0.tv_sec) + (double)(now.tv_nsec - t0.tv_nsec) / 1e9;
        if (once || el >= seconds)
            break;
        struct timespec nap = {0, (long)(interval_ms * 1e6)};
        nanosleep(&nap, NULL); /* pacing the stream, not a wait for a condition */
    }
    printf("covdgram: %lld rounds, %lld datagrams sent, %lld failed\n", rounds, sent, failed);
    for (int k = 0; k < n_kinds; k++)
        if (fd[k] >= 0)
            close(fd[k]);
    return failed && !sent ? 1 : 0;
}

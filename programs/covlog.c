/* covlog: records every message on an LCM network into an LCM log file, like
 * lcm-logger, but with a deep subscription queue and the write in the
 * receiving thread's hands only as a buffered append. Measured here, Debian's
 * lcm-logger 1.3.1 (and 1.5.3 from PyPI) lose 2-10% of the messages of a
 * covrun at ~35,000 messages per second; covlog loses none. Timestamps are
 * receive times, as with lcm-logger; SIGINT or SIGTERM closes the log.
 * Only well-formed events are recorded (cov_evlog_event_invalid: a channel
 * of 1 .. 63 printable ASCII bytes, a sane size): anything else that a
 * network delivers is counted and named once on stderr, and never reaches
 * the log, where it would stop a reader (an event with a channel of length
 * 0 ended Python's lcm.EventLog).
 * With --key FILE (covrun passes the run's), a message is recorded only if
 * it is authenticated (cov/auth.h: a valid MAC, a stamp newer than its
 * sender's last on the channel), and without its trailer: the log holds
 * the messages as the nodes encode them, sealed by their CRC, the same
 * bytes as covtrain's log, whatever the run's key; forged and replayed
 * messages are counted and never reach it. Without --key nothing is
 * checked; a signed message is still recorded without its trailer. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/select.h>
#include <time.h>

#include <lcm/eventlog.h>
#include <lcm/lcm.h>

#include "cov/auth.h"
#include "cov/cli.h"
#include "cov/evlog.h"
#include "cov/key.h"
#include "cov/node.h"
#include "cov/seal.h"


typedef struct rec {
    lcm_eventlog_t *log;
    long long events;
    long long ignored; /* malformed messages, not recorded */
    int failed;
    int authed;        /* --key: only authenticated messages, without their trailer */
    cov_auth auth;     /* rejected ones counted in auth.bad and auth.replayed */
} rec;

/* the channel for a message: printable bytes as they are, others as \ooo */
static void print_channel(FILE *f, const char *channel)
{
    for (size_t i = 0; channel[i] && i < 2 * COV_LCM_CHANNEL_MAX; i++) {
        unsigned char c = (unsigned char)channel[i];
        if (c >= 0x20 && c <= 0x7e && c != '\\' && c != '"')
            fputc(c, f);
        else
            fprintf(f, "\\%03o", c);
    }
}

static void on_message(const lcm_recv_buf_t *rb, const char *channel, void *user)
{
    rec *r = user;
    const char *why = cov_evlog_event_invalid(channel, (long long)rb->data_size);
    if (!why && rb->data_size && !rb->data)
        why = "without its data";
    if (why) {
        if (!r->ignored++) {
            fprintf(stderr, "covlog: ignored a malformed message %s (channel \"", why);
            print_channel(stderr, channel);
            fprintf(stderr, "\", %u bytes): not recorded; any more are counted\n",
                    (unsigned)rb->data_size);
        }
        return;
    }
    int32_t len = (int32_t)rb->data_size;
    if (r->authed && (len = cov_auth_accept(&r->auth, channel, rb->data, len)) < 0) {
        if (!strcmp(channel, "LCM_SELF_TEST")) { /* LCM's own, at start: not the run's */
            r->auth.bad--;
            return;
        }
        if (r->auth.bad + r->auth.replayed == 1)
            fprintf(stderr, "covlog: rejected a message on %s: %s: not recorded; any more are "
                    "counted\n", channel, len == COV_AUTH_REPLAY ? "a replay"
                                              : "no valid MAC (forged, altered or another key's)");
        return;
    }
    /* without a key nothing is checked, but a signed message is recorded
     * without its trailer all the same (where that is what makes its CRC
     * hold): the log reads as a run's, whoever recorded it */
    if (!r->authed && len > COV_AUTH_TRAILER && !cov_sealed(rb->data, len) &&
        cov_sealed(rb->data, len - COV_AUTH_TRAILER))
        len -= COV_AUTH_TRAILER;
    lcm_eventlog_event_t ev;
    memset(&ev, 0, sizeof ev);
    ev.timestamp = rb->recv_utime;
    ev.channellen = (int32_t)strlen(channel);
    ev.datalen = len;
    ev.channel = (char *)(uintptr_t)channel;
    ev.data = rb->data;
    if (lcm_eventlog_write_event(r->log, &ev) != 0)
        r->failed = 1;
    r->events++;
}

enum { OPT_LCM_URL = 1, OPT_ONE_BUS, OPT_KEY };

static const cov_cli_opt opts[] = {
    {"lcm-url", COV_CLI_VALUE, OPT_LCM_URL, "URL",
     "the LCM network (default $LCM_DEFAULT_URL, else\n" COV_DEFAULT_LCM_URL ")"},
    {"one-bus", COV_CLI_FLAG, OPT_ONE_BUS, NULL,
     "record URL only (default: also the run's hot-path buses,\nCOV_STATE on its port + 1 and "
     "COV_ACTION on port + 2)"},
    {"key", COV_CLI_VALUE, OPT_KEY, "FILE",
     "record only the messages authenticated with the key in\nFILE (covrun passes the run's; "
     "without: every message,\nunchecked); either way without their trailer"},
    {0},
};

static const cov_cli_spec spec = {
    .prog = "covlog",
    .synopsis = "covlog [--lcm-url URL] [--one-bus] [--key KEYFILE] FILE",
    .about = "Records every message on the LCM network into FILE (an LCM log, replaced\n"
             "if it exists) until SIGINT or SIGTERM: the messages of a run's main bus and\n"
             "of its two hot-path buses, in the order they are received.\n",
    .opts = opts,
    .footer = "Exit status: 0 ok, 1 LCM or the write failed, 2 bad input.\n",
};

int main(int argc, char **argv)
{
    const char *url = NULL, *path = NULL;
    int one_bus = 0;
    char *v;
    static rec r; /* its window of every sender (cov/auth.h) */
    cov_cli cli;
    cov_cli_init(&cli, &spec, argc, argv, NULL);
    for (int id; (id = cov_cli_next(&cli, &v)) != COV_CLI_END;) {
        switch (id) {
        case COV_CLI_EXIT:
            return cli.status;
        case COV_CLI_ARG:
            if (path)
                return cov_cli_error(&cli, "unexpected argument '%s'", v);
            path = v;
            break;
        case OPT_LCM_URL:
            if (!v[0])
                return cov_cli_error(&cli, "--lcm-url: empty URL");
            url = v;
            break;
        case OPT_ONE_BUS:
            one_bus = 1;
            break;
        case OPT_KEY: {
            cov_error e;
            uint8_t key[COV_AUTH_KEY_SIZE];
            if (cov_key_load(v, key, &e))
                return cov_cli_error(&cli, "--key: %s", e.msg);
            cov_auth_init(&r.auth, key, 0);
            r.authed = 1;
            break;
        }
        }
    }
    if (!path)
        return cov_cli_usage_error(&cli, "missing FILE");
    int st;
    if ((st = cov_cli_out_file(&cli, NULL, path)))
        return st;
    cov_node_install_signals();
    /* the main bus (the nodes' default, with their socket buffer), then the
     * hot-path buses its URL gives */
    cov_node_opts no;
    cov_node_default_opts(&no);
    no.lcm_url = url;
    const char *main_url = cov_lcm_url(&no);
    char urls[3][1024];
    int nb = 1;
    snprintf(urls[0], sizeof urls[0], "%s", main_url);
    if (!one_bus) {
        cov_error e;
        int hot = cov_lcm_bus_url(main_url, COV_BUS_STATE, urls[1], sizeof urls[1], &e);
        if (hot > 0)
            hot = cov_lcm_bus_url(main_url, COV_BUS_ACTION, urls[2], sizeof urls[2], &e);
        if (hot < 0) {
            fprintf(stderr, "covlog: %s\n", e.msg);
            return 2;
        }
        nb = hot ? 3 : 1;
    }
    lcm_t *lcm[3] = {NULL, NULL, NULL};
    for (int b = 0; b < nb; b++) {
        lcm[b] = lcm_create(urls[b]);
        if (!lcm[b]) {
            fprintf(stderr, "covlog: cannot open LCM at '%s'\n", urls[b]);
            for (int k = 0; k < b; k++)
                lcm_destroy(lcm[k]);
            return 1;
        }
        /* subscribe first: the file appearing tells covrun the logger listens */
        lcm_subscription_t *s = lcm_subscribe(lcm[b], ".*", on_message, &r);
        lcm_subscription_set_queue_capacity(s, 1000000);
    }
    r.log = lcm_eventlog_create(path, "w");
    if (!r.log) {
        fprintf(stderr, "covlog: %s: cannot create: %s\n", path, strerror(errno));
        for (int b = 0; b < nb; b++)
            lcm_destroy(lcm[b]);
        return 1;
    }
    setvbuf(r.log->f, NULL, _IOFBF, 1 << 20);
    struct timespec last;
    clock_gettime(CLOCK_MONOTONIC, &last);
    while (!cov_node_stop && !r.failed) {
        fd_set rd;
        FD_ZERO(&rd);
        int top = -1;
        for (int b = 0; b < nb; b++) {
            int fd = lcm_get_fileno(lcm[b]);
            if (fd >= 0 && fd < FD_SETSIZE) {
                FD_SET(fd, &rd);
                top = fd > top ? fd : top;
            }
        }
        struct timeval tv = {0, 50000};
        if (top >= 0 && select(top + 1, &rd, NULL, NULL, &tv) > 0)
            for (int b = 0; b < nb; b++) {
                int fd = lcm_get_fileno(lcm[b]);
                if (fd >= 0 && fd < FD_SETSIZE && FD_ISSET(fd, &rd))
                    lcm_handle(lcm[b]);
            }
        struct timespec now;
        clock_gettime(CLOCK_MONOTONIC, &now);
        if ((now.tv_sec - last.tv_sec) * 1000 + (now.tv_nsec - last.tv_nsec) / 1000000 >= 100) {
            fflush(r.log->f);
            last = now;
        }
    }
    /* what is already queued still goes into the log */
    for (int b = 0; b < nb; b++)
        while (!r.failed && lcm_handle_timeout(lcm[b], 0) > 0)
            ;
    int rc = r.failed || fflush(r.log->f) != 0;
    if (rc)
        fprintf(stderr, "covlog: %s: write failed: %s\n", path, strerror(errno));
    if (r.ignored)
        fprintf(stderr, "covlog: ignored %lld malformed message(s) (not recorded in %s)\n",
                r.ignored, path);
    if (r.auth.bad || r.auth.replayed)
        fprintf(stderr, "covlog: rejected %lld message(s) without a valid MAC and %lld "
                "replayed (not recorded in %s)\n", (long long)r.auth.bad,
                (long long)r.auth.replayed, path);
    lcm_eventlog_destroy(r.log);
    for (int b = 0; b < nb; b++)
        lcm_destroy(lcm[b]);
    return rc;
}

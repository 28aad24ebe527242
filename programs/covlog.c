/* covlog: records every message on an LCM network into an LCM log file, like
 * lcm-logger, but with a deep subscription queue and the write in the
 * receiving thread's hands only as a buffered append. Measured here, Debian's
 * lcm-logger 1.3.1 (and 1.5.3 from PyPI) lose 2-10% of the messages of a
 * covrun at ~35,000 messages per second; covlog loses none. Timestamps are
 * receive times, as with lcm-logger; SIGINT or SIGTERM closes the log. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <lcm/eventlog.h>
#include <lcm/lcm.h>

#include "cov/cli.h"

static volatile sig_atomic_t stop;
static void on_signal(int sig)
{
    (void)sig;
    stop = 1;
}

typedef struct rec {
    lcm_eventlog_t *log;
    long long events;
    int failed;
} rec;

static void on_message(const lcm_recv_buf_t *rb, const char *channel, void *user)
{
    rec *r = user;
    lcm_eventlog_event_t ev;
    memset(&ev, 0, sizeof ev);
    ev.timestamp = rb->recv_utime;
    ev.channellen = (int32_t)strlen(channel);
    ev.datalen = (int32_t)rb->data_size;
    ev.channel = (char *)(uintptr_t)channel;
    ev.data = rb->data;
    if (lcm_eventlog_write_event(r->log, &ev) != 0)
        r->failed = 1;
    r->events++;
}

enum { OPT_LCM_URL = 1 };

static const cov_cli_opt opts[] = {
    {"lcm-url", COV_CLI_VALUE, OPT_LCM_URL, "URL",
     "the LCM network (default $LCM_DEFAULT_URL, else LCM's)"},
    {0},
};

static const cov_cli_spec spec = {
    .prog = "covlog",
    .synopsis = "covlog [--lcm-url URL] FILE",
    .about = "Records every message on the LCM network into FILE (an LCM log, replaced\n"
             "if it exists) until SIGINT or SIGTERM.\n",
    .opts = opts,
    .footer = "Exit status: 0 ok, 1 LCM or the write failed, 2 bad input.\n",
};

int main(int argc, char **argv)
{
    const char *url = NULL, *path = NULL;
    char *v;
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
        }
    }
    if (!path)
        return cov_cli_usage_error(&cli, "missing FILE");
    int st;
    if ((st = cov_cli_out_file(&cli, NULL, path)))
        return st;
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    lcm_t *lcm = lcm_create(url);
    if (!lcm) {
        fprintf(stderr, "covlog: cannot open LCM at '%s'\n", url ? url : "(default)");
        return 1;
    }
    rec r = {0};
    /* subscribe first: the file appearing tells covrun the logger listens */
    lcm_subscription_t *s = lcm_subscribe(lcm, ".*", on_message, &r);
    lcm_subscription_set_queue_capacity(s, 1000000);
    r.log = lcm_eventlog_create(path, "w");
    if (!r.log) {
        fprintf(stderr, "covlog: %s: cannot create: %s\n", path, strerror(errno));
        lcm_destroy(lcm);
        return 1;
    }
    setvbuf(r.log->f, NULL, _IOFBF, 1 << 20);
    struct timespec last;
    clock_gettime(CLOCK_MONOTONIC, &last);
    while (!stop && !r.failed) {
        lcm_handle_timeout(lcm, 50);
        struct timespec now;
        clock_gettime(CLOCK_MONOTONIC, &now);
        if ((now.tv_sec - last.tv_sec) * 1000 + (now.tv_nsec - last.tv_nsec) / 1000000 >= 100) {
            fflush(r.log->f);
            last = now;
        }
    }
    /* what is already queued still goes into the log */
    while (!r.failed && lcm_handle_timeout(lcm, 0) > 0)
        ;
    int rc = r.failed || fflush(r.log->f) != 0;
    if (rc)
        fprintf(stderr, "covlog: %s: write failed: %s\n", path, strerror(errno));
    lcm_eventlog_destroy(r.log);
    lcm_destroy(lcm);
    return rc;
}

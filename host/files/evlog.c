/* LCM log files through the LCM library's event-log API. The file:// provider
 * would stamp each event with the wall clock, which makes two runs of the same
 * seed differ; writing the same format through lcm_eventlog with the
 * simulated clock keeps a log bit-identical from run to run. */
#include <errno.h>
#include <stdlib.h>
#include <string.h>

#include <lcm/eventlog.h>

#include "cov/evlog.h"

struct cov_evlog {
    lcm_eventlog_t *log;
    char path[COV_PATH_MAX];
};

cov_evlog *cov_evlog_open(const char *path, cov_error *e)
{
    cov_evlog *l = calloc(1, sizeof *l);
    if (!l) {
        cov_error_set(e, "%s: out of memory", path);
        return NULL;
    }
    snprintf(l->path, sizeof l->path, "%s", path);
    errno = 0;
    l->log = lcm_eventlog_create(path, "w");
    if (!l->log) {
        cov_error_storage(e, "%s: cannot create LCM log: %s", path,
                      errno ? strerror(errno) : "lcm_eventlog_create failed");
        free(l);
        return NULL;
    }
    return l;
}

int cov_evlog_write(cov_evlog *l, const char *channel, int64_t utime, const void *data,
                    int len, cov_error *e)
{
    lcm_eventlog_event_t ev;
    memset(&ev, 0, sizeof ev);
    ev.timestamp = utime;
    ev.channellen = (int32_t)strlen(channel);
    ev.datalen = len;
    ev.channel = (char *)(uintptr_t)channel; /* the API takes a mutable pointer */
    ev.data = (void *)(uintptr_t)data;
    if (lcm_eventlog_write_event(l->log, &ev) != 0 || fflush(l->log->f) != 0) {
        cov_error_storage(e, "%s: write failed: %s", l->path, strerror(errno));
        return -1;
    }
    return 0;
}

int cov_evlog_close(cov_evlog *l, cov_error *e)
{
    if (!l)
        return 0;
    int rc = 0;
    if (fflush(l->log->f) != 0) {
        cov_error_storage(e, "%s: write failed: %s", l->path, strerror(errno));
        rc = -1;
    }
    lcm_eventlog_destroy(l->log);
    free(l);
    return rc;
}

/* LCM event logs written through the LCM library (lcm_eventlog), with the
 * utime the caller gives (simulated time: two identical runs write identical
 * logs). */
#ifndef COV_EVLOG_H
#define COV_EVLOG_H

#include <stdint.h>

#include "cov/config.h"

/* ---- LCM event log written through the LCM library (lcm_eventlog) ---- */
typedef struct cov_evlog cov_evlog;
/* Opens path for writing; NULL with e set on failure. */
cov_evlog *cov_evlog_open(const char *path, cov_error *e);
/* Appends one event (flushed, so a crash leaves a valid log prefix). */
int cov_evlog_write(cov_evlog *l, const char *channel, int64_t utime, const void *data,
                    int len, cov_error *e);
int cov_evlog_close(cov_evlog *l, cov_error *e);

#endif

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
/* Opens path for appending (created if need be): a log several processes
 * write one after the other; NULL with e set on failure. */
cov_evlog *cov_evlog_append(const char *path, cov_error *e);
/* Appends one event (flushed, so a crash leaves a valid log prefix). */
int cov_evlog_write(cov_evlog *l, const char *channel, int64_t utime, const void *data,
                    int len, cov_error *e);
/* What was written so far made durable (fsync): it survives a power loss. */
int cov_evlog_sync(cov_evlog *l, cov_error *e);
int cov_evlog_close(cov_evlog *l, cov_error *e);

/* ---- what a log may hold ----
 * An event is well-formed when its channel is 1 .. COV_LCM_CHANNEL_MAX
 * bytes of printable ASCII (0x20 .. 0x7e: LCM's channel names, and every
 * one of this project's) and its data 0 .. COV_LCM_DATA_MAX bytes (LCM's
 * LCM_MAX_MESSAGE_SIZE). covlog records nothing else, and the Python tools
 * skip anything else in a log (tools/covtools/evlog.py, the same rule).
 * NULL when it is, else what is wrong (a static string). */
#define COV_LCM_CHANNEL_MAX 63
#define COV_LCM_DATA_MAX (1 << 28)
const char *cov_evlog_event_invalid(const char *channel, long long datalen);

/* ---- reading an LCM event log that may be damaged ----
 * LCM 1.3.1's lcm_eventlog_read_next_event allocates what the event header
 * says before reading it, and an event whose data length reads 2^31 - 1
 * makes it write through a NULL pointer (a segmentation fault on one
 * damaged header). This reader checks each header against the file first:
 * a channel of 1 .. COV_EVLOG_CHANNEL_MAX bytes, data no longer than what
 * is left of the file. Past a damaged header it looks for the next event
 * (its magic), as LCM's reader does; a truncated last event ends the log. */
#define COV_EVLOG_CHANNEL_MAX 255
typedef struct cov_evlog_event {
    int64_t eventnum, timestamp;
    const char *channel;      /* NUL-terminated */
    const void *data;
    int datalen;
} cov_evlog_event;
typedef struct cov_evlog_reader cov_evlog_reader;
/* NULL with e set if path cannot be opened. */
cov_evlog_reader *cov_evlog_reader_open(const char *path, cov_error *e);
/* 1 with *ev set (valid until the next call), 0 at the end of the log. */
int cov_evlog_next(cov_evlog_reader *r, cov_evlog_event *ev);
/* Bytes skipped over so far (damaged headers, garbage between events). */
long long cov_evlog_skipped(const cov_evlog_reader *r);
/* Once cov_evlog_next returned 0: the bytes after the last complete event
 * (a torn last event, cut off), 0 if the log ends with a whole one. */
long long cov_evlog_torn(const cov_evlog_reader *r);
void cov_evlog_reader_close(cov_evlog_reader *r);

#endif

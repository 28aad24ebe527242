/* LCM log files through the LCM library's event-log API. The file:// provider
 * would stamp each event with the wall clock, which makes two runs of the same
 * seed differ; writing the same format through lcm_eventlog with the
 * simulated clock keeps a log bit-identical from run to run. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <lcm/eventlog.h>

#include "cov/evlog.h"

struct cov_evlog {
    lcm_eventlog_t *log;
    char path[COV_PATH_MAX];
};

static cov_evlog *open_mode(const char *path, const char *mode, cov_error *e)
{
    cov_evlog *l = calloc(1, sizeof *l);
    if (!l) {
        cov_error_fail(e, "%s: out of memory", path);
        return NULL;
    }
    snprintf(l->path, sizeof l->path, "%s", path);
    errno = 0;
    l->log = lcm_eventlog_create(path, mode);
    if (!l->log) {
        cov_error_storage(e, "%s: cannot create LCM log: %s", path,
                      errno ? strerror(errno) : "lcm_eventlog_create failed");
        free(l);
        return NULL;
    }
    return l;
}

cov_evlog *cov_evlog_open(const char *path, cov_error *e)
{
    return open_mode(path, "w", e);
}

cov_evlog *cov_evlog_append(const char *path, cov_error *e)
{
    return open_mode(path, "a", e);
}

int cov_evlog_sync(cov_evlog *l, cov_error *e)
{
    if (fflush(l->log->f) != 0 || fsync(fileno(l->log->f)) != 0) {
        cov_error_storage(e, "%s: write failed: %s", l->path, strerror(errno));
        return -1;
    }
    return 0;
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

/* ---- the reader ---- */
#define EVLOG_MAGIC 0xEDA1DA01u
#define EVLOG_HEADER (4 + 8 + 8 + 4 + 4)

struct cov_evlog_reader {
    FILE *f;
    long long size, pos;       /* the file's size; bytes consumed */
    long long skipped;
    long long last_end;        /* just after the last complete event */
    unsigned char *buf;        /* the channel, its NUL, the data */
    size_t cap;
};

cov_evlog_reader *cov_evlog_reader_open(const char *path, cov_error *e)
{
    cov_evlog_reader *r = calloc(1, sizeof *r);
    if (!r) {
        cov_error_fail(e, "%s: out of memory", path);
        return NULL;
    }
    r->f = fopen(path, "rb");
    if (!r->f || fseek(r->f, 0, SEEK_END) != 0 || (r->size = ftell(r->f)) < 0 ||
        fseek(r->f, 0, SEEK_SET) != 0) {
        cov_error_set(e, "%s: cannot open LCM log: %s", path, strerror(errno));
        if (r->f)
            fclose(r->f);
        free(r);
        return NULL;
    }
    return r;
}

const char *cov_evlog_event_invalid(const char *channel, long long datalen)
{
    if (!channel || !channel[0])
        return "on an empty channel name";
    size_t n = 0;
    for (; channel[n]; n++) {
        if (n >= COV_LCM_CHANNEL_MAX)
            return "on a channel name longer than 63 bytes";
        unsigned char c = (unsigned char)channel[n];
        if (c < 0x20 || c > 0x7e)
            return "on a channel name that is not printable ASCII";
    }
    if (datalen < 0)
        return "of a negative size";
    if (datalen > COV_LCM_DATA_MAX)
        return "larger than LCM's largest message (2^28 bytes)";
    return NULL;
}

static uint64_t be(const unsigned char *p, int n)
{
    uint64_t v = 0;
    for (int k = 0; k < n; k++)
        v = v << 8 | p[k];
    return v;
}

int cov_evlog_next(cov_evlog_reader *r, cov_evlog_event *ev)
{
    unsigned char h[EVLOG_HEADER];
    for (;;) {
        /* the next magic, byte by byte past anything else */
        uint32_t magic = 0;
        int have = 0, ch;
        while (have < 4 || magic != EVLOG_MAGIC) {
            if ((ch = getc(r->f)) == EOF)
                return 0;
            magic = magic << 8 | (uint32_t)ch;
            r->pos++;
            if (have == 4)
                r->skipped++;
            else
                have++;
        }
        long long at = r->pos; /* just after the magic */
        if (fread(h + 4, 1, EVLOG_HEADER - 4, r->f) != EVLOG_HEADER - 4)
            return 0; /* a truncated last header */
        r->pos += EVLOG_HEADER - 4;
        int64_t chlen = (int32_t)be(h + 20, 4), dlen = (int32_t)be(h + 24, 4);
        long long left = r->size - r->pos;
        if (chlen < 1 || chlen > COV_EVLOG_CHANNEL_MAX || dlen < 0 || chlen + dlen > left) {
            /* not an event: look for the next magic just after this one */
            if (fseek(r->f, (long)at, SEEK_SET) != 0)
                return 0;
            r->skipped += 4;
            r->pos = at;
            continue;
        }
        size_t need = (size_t)(chlen + 1 + dlen);
        if (need > r->cap) {
            unsigned char *b = realloc(r->buf, need);
            if (!b)
                return 0;
            r->buf = b;
            r->cap = need;
        }
        if (fread(r->buf, 1, (size_t)chlen, r->f) != (size_t)chlen ||
            fread(r->buf + chlen + 1, 1, (size_t)dlen, r->f) != (size_t)dlen)
            return 0; /* the file shrank under us */
        r->pos += chlen + dlen;
        r->last_end = r->pos;
        r->buf[chlen] = '\0';
        ev->eventnum = (int64_t)be(h + 4, 8);
        ev->timestamp = (int64_t)be(h + 12, 8);
        ev->channel = (const char *)r->buf;
        ev->data = r->buf + chlen + 1;
        ev->datalen = (int)dlen;
        return 1;
    }
}

long long cov_evlog_skipped(const cov_evlog_reader *r)
{
    return r->skipped;
}

long long cov_evlog_torn(const cov_evlog_reader *r)
{
    return r->size > r->last_end ? r->size - r->last_end : 0;
}

void cov_evlog_reader_close(cov_evlog_reader *r)
{
    if (!r)
        return;
    fclose(r->f);
    free(r->buf);
    free(r);
}

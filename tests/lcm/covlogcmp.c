/* covlogcmp: compares the learning results recorded in two LCM logs.
 *   covlogcmp A.lcm B.lcm   exit 0 if both logs describe their run with a
 *                           COV_RUN message (the first one; repeats ignored)
 *                           and the two are identical byte for byte, and the
 *                           COV_EPISODE and COV_EVAL payloads are identical,
 *                           message for message (deduplicated by sequence
 *                           number, in sequence order), else 1
 *   covlogcmp --count A.lcm prints the events per channel, how many of the
 *                           project's summaries fail to decode, and whether
 *                           the run message is valid, invalid or missing
 *   --segments              a run folder's log.lcm is read with its later
 *                           segments (log.1.lcm, log.2.lcm ...: a recorder
 *                           restarted, a run resumed), each file on its own
 *                           (a torn last event stays in its file); --count
 *                           then also prints how many distinct episode
 *                           summaries there are and how many repeats
 *   --garbage-ok            skip summaries (and run messages) that do not
 *                           decode or come from a stranger (a fuzzing test
 *                           publishes such), instead of failing
 * Summaries are compared with their run ids set to 0 (covtrain's and
 * covrun's differ by design), and only those of the run the log's first
 * COV_RUN names are kept (a replay or another run on the network may have
 * been recorded too).
 * Test helper: the multi-process system must reproduce covtrain bit for bit. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <lcm/eventlog.h>

#include "cov/ckpt.h"
#include "cov/cli.h"
#include "cov/learn.h"
#include "cov/evlog.h"
#include "cov/runlog.h"
#include "cov_episode_t.h"
#include "cov_eval_t.h"
#include "cov_run_t.h"

typedef struct msgs {
    int n, cap;
    int repeats;             /* duplicates seen (and dropped) */
    long long *seq;
    unsigned char **data;
    int *len;
} msgs;

static void add(msgs *m, long long seq, const void *data, int len)
{
    for (int i = 0; i < m->n; i++)
        if (m->seq[i] == seq) {
            if (m->len[i] != len || memcmp(m->data[i], data, (size_t)len)) {
                fprintf(stderr, "covlogcmp: two different messages with seq %lld\n", seq);
                exit(1);
            }
            m->repeats++;
            return; /* a duplicate */
        }
    if (m->n == m->cap) {
        m->cap = m->cap ? 2 * m->cap : 256;
        m->seq = realloc(m->seq, (size_t)m->cap * sizeof *m->seq);
        m->data = realloc(m->data, (size_t)m->cap * sizeof *m->data);
        m->len = realloc(m->len, (size_t)m->cap * sizeof *m->len);
    }
    m->seq[m->n] = seq;
    m->data[m->n] = malloc((size_t)len);
    memcpy(m->data[m->n], data, (size_t)len);
    m->len[m->n] = len;
    m->n++;
}

static int by_seq(const void *a, const void *b)
{
    long long x = **(const long long *const *)a, y = **(const long long *const *)b;
    return (x > y) - (x < y);
}

static int garbage_ok;

/* The first run message of a log, as recorded. */
typedef struct run_msg {
    int have;
    unsigned char *data;        /* normalised: run id 0, crc 0 */
    int len;
    long long id;               /* the run's id: other runs' summaries are skipped */
} run_msg;

/* The comparison is of learning results: covtrain's run id (0, or
 * --run-id) and covrun's (drawn) may differ, so each summary is compared
 * re-encoded with its run id set to 0. */
static unsigned char *normal(int (*enc)(void *, int, int, const void *), const void *m,
                             int len)
{
    unsigned char *b = malloc((size_t)len);
    if (!b || enc(b, 0, len, m) != len) {
        fprintf(stderr, "covlogcmp: cannot re-encode a message\n");
        exit(2);
    }
    return b;
}

/* A run message is whole: not too long, its CRC-32 matches (checked before
 * the decoder sees it), it decodes, and the simulator (or trainer) sent it. */
static int run_valid(const unsigned char *d, int len)
{
    if (len < 12 || len > COV_RUN_MAX_BYTES)
        return 0;
    uint32_t crc = cov_crc32(0, d, (size_t)len - 4);
    const unsigned char *t = d + len - 4;
    if (crc != ((uint32_t)t[0] << 24 | (uint32_t)t[1] << 16 | (uint32_t)t[2] << 8 | t[3]))
        return 0;
    cov_run_t m;
    if (cov_run_t_decode(d, 0, len, &m) != len)
        return 0;
    int ok = m.sender == -1 && m.utime == 0;
    cov_run_t_decode_cleanup(&m);
    return ok;
}

/* covrun writes its run's id next to its log (run.id): the run message of
 * that run is the log's, whatever else (a replay, another run) was recorded
 * before it. -1 when there is none. */
static long long sibling_run_id(const char *path)
{
    char p[4096];
    snprintf(p, sizeof p, "%s", path);
    char *slash = strrchr(p, '/');
    snprintf(slash ? slash + 1 : p, sizeof p - (size_t)(slash ? slash + 1 - p : 0), "run.id");
    FILE *f = fopen(p, "r");
    long long id = -1;
    if (f) {
        if (fscanf(f, "%lld", &id) != 1)
            id = -1;
        fclose(f);
    }
    return id;
}

static int read_log(const char *path, msgs *ep, msgs *ev, run_msg *run, int count)
{
    const long long want = sibling_run_id(path);
    cov_error err;
    cov_evlog_reader *l = cov_evlog_reader_open(path, &err);
    if (!l) {
        fprintf(stderr, "covlogcmp: %s: cannot open\n", path);
        exit(2);
    }
    int bad = 0;
    long long total = 0;
    char chans[32][32];
    long long counts[32];
    int nch = 0;
    cov_evlog_event event, *e = &event;
    while (cov_evlog_next(l, e) == 1) {
        total++;
        if (count) {
            int k;
            for (k = 0; k < nch; k++)
                if (!strcmp(chans[k], e->channel))
                    break;
            if (k == nch && nch < 32) {
                snprintf(chans[nch], sizeof chans[0], "%s", e->channel);
                counts[nch++] = 0;
            }
            if (k < 32)
                counts[k]++;
        }
        if (!strcmp(e->channel, "COV_RUN")) {
            /* the first one counts; repeats are ignored */
            if (!run->have && want >= 0 && run_valid(e->data, e->datalen)) {
                cov_run_t m;
                cov_run_t_decode(e->data, 0, e->datalen, &m);
                int other = m.run != want;
                cov_run_t_decode_cleanup(&m);
                if (other) /* another run's, recorded before this run's own */
                    continue;
            }
            if (!run->have) {
                if (run_valid(e->data, e->datalen)) {
                    cov_run_t m;
                    cov_run_t_decode(e->data, 0, e->datalen, &m);
                    run->have = 1;
                    run->len = e->datalen;
                    run->id = m.run;
                    m.run = 0;
                    m.crc = 0;
                    run->data = normal((int (*)(void *, int, int, const void *))cov_run_t_encode,
                                       &m, e->datalen);
                    cov_run_t_decode_cleanup(&m);
                } else if (!garbage_ok) {
                    fprintf(stderr, "covlogcmp: %s: event %lld on COV_RUN is not a whole "
                            "cov.run_t (bad length, CRC, encoding or sender)\n", path,
                            (long long)e->eventnum);
                    bad++;
                    run->have = -1;
                }
            }
        } else if (!strcmp(e->channel, "COV_EPISODE")) {
            cov_episode_t m;
            if (!cov_episode_msg_ok(e->data, e->datalen) ||
                cov_episode_t_decode(e->data, 0, e->datalen, &m) < 0) {
                bad += !garbage_ok;
            } else {
                if ((m.sender == -1 || !garbage_ok) && (want >= 0 ? m.run == want : run->have != 1 || m.run == run->id)) {
                    m.run = 0;
                    m.crc = 0;
                    unsigned char *b = normal(
                        (int (*)(void *, int, int, const void *))cov_episode_t_encode, &m,
                        e->datalen);
                    add(ep, m.seq, b, e->datalen);
                    free(b);
                }
                cov_episode_t_decode_cleanup(&m);
            }
        } else if (!strcmp(e->channel, "COV_EVAL")) {
            cov_eval_t m;
            if (!cov_eval_msg_ok(e->data, e->datalen) ||
                cov_eval_t_decode(e->data, 0, e->datalen, &m) < 0) {
                bad += !garbage_ok;
            } else {
                if ((m.sender == 0 || !garbage_ok) && (want >= 0 ? m.run == want : run->have != 1 || m.run == run->id)) {
                    m.run = 0;
                    m.crc = 0;
                    unsigned char *b = normal(
                        (int (*)(void *, int, int, const void *))cov_eval_t_encode, &m,
                        e->datalen);
                    add(ev, m.seq, b, e->datalen);
                    free(b);
                }
                cov_eval_t_decode_cleanup(&m);
            }
        }
    }
    cov_evlog_reader_close(l);
    if (count) {
        printf("events: %lld\n", total);
        for (int k = 0; k < nch; k++)
            printf("%s: %lld\n", chans[k], counts[k]);
        printf("undecodable_summaries: %d\n", bad);
        printf("run_message: %s\n", run->have == 1 ? "valid" : run->have ? "invalid" : "missing");
    }
    return bad;
}

static void sort_msgs(msgs *m)
{
    /* sort an index by seq */
    long long **idx = malloc((size_t)m->n * sizeof *idx);
    for (int i = 0; i < m->n; i++)
        idx[i] = &m->seq[i];
    qsort(idx, (size_t)m->n, sizeof *idx, by_seq);
    msgs s = {m->n, m->n, m->repeats, malloc((size_t)m->n * sizeof(long long)),
              malloc((size_t)m->n * sizeof(unsigned char *)), malloc((size_t)m->n * sizeof(int))};
    for (int i = 0; i < m->n; i++) {
        int k = (int)(idx[i] - m->seq);
        s.seq[i] = m->seq[k];
        s.data[i] = m->data[k];
        s.len[i] = m->len[k];
    }
    free(idx);
    free(m->seq);
    free(m->data);
    free(m->len);
    *m = s;
}

static int compare(const char *what, msgs *a, msgs *b)
{
    sort_msgs(a);
    sort_msgs(b);
    if (a->n != b->n) {
        fprintf(stderr, "covlogcmp: %s: %d messages against %d\n", what, a->n, b->n);
        return 1;
    }
    for (int i = 0; i < a->n; i++) {
        if (a->seq[i] != b->seq[i] || a->len[i] != b->len[i] ||
            memcmp(a->data[i], b->data[i], (size_t)a->len[i])) {
            fprintf(stderr, "covlogcmp: %s: message %d (seq %lld) differs\n", what, i,
                    a->seq[i]);
            return 1;
        }
    }
    printf("%s: %d identical messages\n", what, a->n);
    return 0;
}

enum { OPT_COUNT = 1, OPT_GARBAGE_OK, OPT_SEGMENTS };

static int segments;

/* read_log of path and, with --segments and a path ending in log.lcm, of
 * every later segment beside it */
static int read_run(const char *path, msgs *ep, msgs *ev, run_msg *run, int count)
{
    int bad = read_log(path, ep, ev, run, count);
    size_t len = strlen(path);
    if (!segments || len < 7 || strcmp(path + len - 7, "log.lcm") ||
        (len > 7 && path[len - 8] != '/'))
        return bad;
    char *seg = malloc(len + 32);
    for (int k = 1;; k++) {
        snprintf(seg, len + 32, "%.*slog.%d.lcm", (int)(len - 7), path, k);
        FILE *f = fopen(seg, "rb");
        if (!f)
            break;
        fclose(f);
        bad += read_log(seg, ep, ev, run, count);
    }
    free(seg);
    if (count)
        printf("COV_EPISODE_distinct: %d\nCOV_EPISODE_repeated: %d\n", ep->n, ep->repeats);
    return bad;
}

static const cov_cli_opt opts[] = {
    {"count", COV_CLI_FLAG, OPT_COUNT, NULL,
     "print one log's events per channel, its summaries that do\nnot decode and whether its run "
     "message is valid"},
    {"garbage-ok", COV_CLI_FLAG, OPT_GARBAGE_OK, NULL,
     "skip summaries and run messages that do not decode or\ncome from a stranger"},
    {"segments", COV_CLI_FLAG, OPT_SEGMENTS, NULL,
     "a run folder's log.lcm with its later segments\n(log.1.lcm ...), each read on its own; "
     "--count then\nalso prints the distinct and repeated episode summaries"},
    {0},
};

static const cov_cli_spec spec = {
    .prog = "covlogcmp",
    .synopsis = "covlogcmp [--garbage-ok] [--segments] A.lcm B.lcm |\n"
                "       covlogcmp --count [--segments] A.lcm",
    .about = "Test helper: compares the learning results two LCM logs recorded (their\n"
             "COV_RUN, COV_EPISODE and COV_EVAL messages, the run ids set to 0).\n",
    .opts = opts,
    .footer = "Exit status: 0 the same (or --count: readable), 1 they differ or a log is\n"
              "damaged, 2 bad usage.\n",
};

int main(int argc, char **argv)
{
    msgs ea = {0}, va = {0}, eb = {0}, vb = {0};
    run_msg ra = {0}, rb = {0};
    cov_cli cli;
    cov_cli_init(&cli, &spec, argc, argv, NULL);
    char *arg, *path[2] = {NULL, NULL};
    int count = 0, npath = 0;
    for (int id; (id = cov_cli_next(&cli, &arg)) != COV_CLI_END;) {
        switch (id) {
        case COV_CLI_EXIT:
            return cli.status;
        case COV_CLI_ARG:
            if (npath == 2)
                return cov_cli_error(&cli, "unexpected argument '%s'", arg);
            path[npath++] = arg;
            break;
        case OPT_COUNT:
            count = 1;
            break;
        case OPT_GARBAGE_OK:
            garbage_ok = 1;
            break;
        case OPT_SEGMENTS:
            segments = 1;
            break;
        }
    }
    if (count && npath == 1)
        return read_run(path[0], &ea, &va, &ra, 1) ? 1 : 0;
    if (count || npath != 2)
        return cov_cli_usage_error(&cli, count ? "--count reads one log" : "two logs are compared");
    int bad = read_run(path[0], &ea, &va, &ra, 0) + read_run(path[1], &eb, &vb, &rb, 0);
    if (bad) {
        fprintf(stderr, "covlogcmp: %d summaries do not decode\n", bad);
        return 1;
    }
    if (ea.n == 0) {
        fprintf(stderr, "covlogcmp: %s has no COV_EPISODE message\n", path[0]);
        return 1;
    }
    for (int k = 0; k < 2; k++) {
        if ((k ? rb : ra).have != 1) {
            fprintf(stderr, "covlogcmp: %s has no COV_RUN message\n", path[k]);
            return 1;
        }
    }
    int run_differs = ra.len != rb.len || memcmp(ra.data, rb.data, (size_t)ra.len) != 0;
    if (run_differs)
        fprintf(stderr, "covlogcmp: COV_RUN: the run messages differ (%d and %d bytes)\n",
                ra.len, rb.len);
    else
        printf("COV_RUN: identical (%d bytes)\n", ra.len);
    return run_differs | compare("COV_EPISODE", &ea, &eb) | compare("COV_EVAL", &va, &vb);
}

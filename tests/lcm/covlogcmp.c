/* covlogcmp: compares the learning results recorded in two LCM logs.
 *   covlogcmp A.lcm B.lcm   exit 0 if the COV_EPISODE and COV_EVAL payloads are
 *                           identical, message for message (deduplicated by
 *                           sequence number, in sequence order), else 1
 *   covlogcmp --count A.lcm prints the events per channel, and how many of
 *                           the project's messages fail to decode
 *   --garbage-ok            skip summaries that do not decode or come from a
 *                           stranger (a fuzzing test publishes such), instead
 *                           of failing
 * Test helper: the multi-process system must reproduce covtrain bit for bit. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cov/evlog.h"
#include "cov/runlog.h"
#include "cov_episode_t.h"
#include "cov_eval_t.h"

typedef struct msgs {
    int n, cap;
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

static int read_log(const char *path, msgs *ep, msgs *ev, int count)
{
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
        if (!strcmp(e->channel, "COV_EPISODE")) {
            cov_episode_t m;
            if (!cov_episode_msg_ok(e->data, e->datalen) ||
                cov_episode_t_decode(e->data, 0, e->datalen, &m) < 0) {
                bad += !garbage_ok;
            } else {
                if (m.sender == -1 || !garbage_ok)
                    add(ep, m.seq, e->data, e->datalen);
                cov_episode_t_decode_cleanup(&m);
            }
        } else if (!strcmp(e->channel, "COV_EVAL")) {
            cov_eval_t m;
            if (!cov_eval_msg_ok(e->data, e->datalen) ||
                cov_eval_t_decode(e->data, 0, e->datalen, &m) < 0) {
                bad += !garbage_ok;
            } else {
                if (m.sender == 0 || !garbage_ok)
                    add(ev, m.seq, e->data, e->datalen);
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
    msgs s = {m->n, m->n, malloc((size_t)m->n * sizeof(long long)),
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

int main(int argc, char **argv)
{
    msgs ea = {0}, va = {0}, eb = {0}, vb = {0};
    if (argc > 1 && !strcmp(argv[1], "--garbage-ok")) {
        garbage_ok = 1;
        argc--;
        argv++;
    }
    if (argc == 3 && !strcmp(argv[1], "--count"))
        return read_log(argv[2], &ea, &va, 1) ? 1 : 0;
    if (argc != 3) {
        fprintf(stderr, "usage: covlogcmp A.lcm B.lcm | covlogcmp --count A.lcm\n");
        return 2;
    }
    int bad = read_log(argv[1], &ea, &va, 0) + read_log(argv[2], &eb, &vb, 0);
    if (bad) {
        fprintf(stderr, "covlogcmp: %d summaries do not decode\n", bad);
        return 1;
    }
    if (ea.n == 0) {
        fprintf(stderr, "covlogcmp: %s has no COV_EPISODE message\n", argv[1]);
        return 1;
    }
    return compare("COV_EPISODE", &ea, &eb) | compare("COV_EVAL", &va, &vb);
}

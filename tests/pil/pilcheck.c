/* pilcheck LOG CKPT DRONE RUN: the final theta that drone DRONE published
 * (COV_THETA, purpose 0, run RUN: from the firmware in a covrun --pil run)
 * must equal drone DRONE's theta in checkpoint CKPT (covtrain's) bit for
 * bit, every part present and its digest right. Exit 0 if so, 1 if not,
 * 2 on bad input. Test helper of pil_tests.sh. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cov/ckpt.h"
#include "cov/evlog.h"
#include "cov/seal.h"
#include "cov/wire.h"
#include "cov_theta_t.h"

int main(int argc, char **argv)
{
    if (argc != 5) {
        fprintf(stderr, "usage: pilcheck LOG CKPT DRONE RUN\n");
        return 2;
    }
    int drone = atoi(argv[3]);
    long long run = strtoll(argv[4], NULL, 10);
    if (drone < 0 || drone >= COV_MAX_DRONES)
        return 2;
    static cov_real th[COV_MAX_DRONES][COV_THETA_MAX];
    cov_real *tp[COV_MAX_DRONES];
    for (int j = 0; j < COV_MAX_DRONES; j++)
        tp[j] = th[j];
    cov_ckpt_state st;
    cov_error e;
    if (cov_ckpt_read(argv[2], &st, tp, &e)) {
        fprintf(stderr, "pilcheck: %s\n", e.msg);
        return 2;
    }
    if (drone >= st.n) {
        fprintf(stderr, "pilcheck: %s has %d drones\n", argv[2], st.n);
        return 2;
    }
    cov_evlog_reader *r = cov_evlog_reader_open(argv[1], &e);
    if (!r) {
        fprintf(stderr, "pilcheck: %s\n", e.msg);
        return 2;
    }
    static cov_real got[COV_THETA_MAX];
    static char have[COV_THETA_MAX];
    int parts = -1, seen = 0;
    uint64_t digest = 0;
    cov_evlog_event ev;
    while (cov_evlog_next(r, &ev)) {
        if (strcmp(ev.channel, "COV_THETA") || !cov_sealed(ev.data, ev.datalen))
            continue;
        cov_theta_t m;
        if (cov_theta_t_decode(ev.data, 0, ev.datalen, &m) < 0)
            continue;
        if (m.run == run && m.purpose == 0 && m.sender == drone && m.drone == drone &&
            m.total == st.theta_len && m.offset >= 0 && m.count >= 0 &&
            m.offset + m.count <= st.theta_len) {
            for (int k = 0; k < m.count; k++) {
                got[m.offset + k] = (cov_real)m.values[k];
                have[m.offset + k] = 1;
            }
            parts = m.parts;
            digest = (uint64_t)m.digest;
            seen++;
        }
        cov_theta_t_decode_cleanup(&m);
    }
    cov_evlog_reader_close(r);
    if (parts < 0) {
        fprintf(stderr, "pilcheck: %s: no final COV_THETA of drone %d in run %lld\n", argv[1],
                drone, run);
        return 1;
    }
    for (int k = 0; k < st.theta_len; k++) {
        if (!have[k]) {
            fprintf(stderr, "pilcheck: entry %d of drone %d's theta is missing\n", k, drone);
            return 1;
        }
        if (memcmp(&got[k], &th[drone][k], sizeof(cov_real))) {
            fprintf(stderr, "pilcheck: theta_%d[%d]: %.9g published, %.9g in %s\n", drone, k,
                    (double)got[k], (double)th[drone][k], argv[2]);
            return 1;
        }
    }
    if (cov_theta_digest(got, st.theta_len) != digest) {
        fprintf(stderr, "pilcheck: the published digest does not match the values\n");
        return 1;
    }
    printf("pilcheck: drone %d's final theta (%d entries, %d part(s) of %d seen) equals %s "
           "bit for bit\n", drone, st.theta_len, seen, parts, argv[2]);
    return 0;
}

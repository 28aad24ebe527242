/* pilcheck LOG CKPT DRONE RUN: the final theta that drone DRONE published
 * (COV_THETA, purpose 0, run RUN: from the firmware in a covrun --pil run)
 * must equal drone DRONE's theta in checkpoint CKPT (covtrain's) bit for
 * bit, every part present and its digest right. Exit 0 if so, 1 if not,
 * 2 on bad input. Test helper of pil_tests.sh. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cov/ckpt.h"
#include "cov/cli.h"
#include "cov/evlog.h"
#include "cov/seal.h"
#include "cov/wire.h"
#include "cov_theta_t.h"

static const cov_cli_opt opts[] = {{0}};

static const cov_cli_spec spec = {
    .prog = "pilcheck",
    .synopsis = "pilcheck LOG CKPT DRONE RUN",
    .about = "Test helper: the final theta drone DRONE published on COV_THETA in LOG (run\n"
             "id RUN) must equal its copy in the checkpoint CKPT, bit for bit.\n",
    .opts = opts,
    .footer = "Exit status: 0 equal, 1 they differ or a file is damaged, 2 bad usage.\n",
};

int main(int argc, char **argv)
{
    cov_cli cli;
    cov_cli_init(&cli, &spec, argc, argv, NULL);
    char *arg, *pos[4];
    int npos = 0;
    for (int id; (id = cov_cli_next(&cli, &arg)) != COV_CLI_END;) {
        if (id == COV_CLI_EXIT)
            return cli.status;
        if (id == COV_CLI_ARG) {
            if (npos == 4)
                return cov_cli_error(&cli, "unexpected argument '%s'", arg);
            pos[npos++] = arg;
        }
    }
    if (npos != 4)
        return cov_cli_usage_error(&cli, "LOG CKPT DRONE RUN: %d of the 4 given", npos);
    long drone_l, run_l;
    if (cov_cli_int(&cli, "DRONE", pos[2], 0, COV_MAX_DRONES - 1, "a drone id", &drone_l) ||
        cov_cli_int(&cli, "RUN", pos[3], 0, INT64_MAX, "a run id", &run_l))
        return COV_EXIT_REFUSED;
    int drone = (int)drone_l;
    long long run = run_l;
    static cov_real th[COV_MAX_DRONES][COV_THETA_MAX];
    cov_real *tp[COV_MAX_DRONES];
    for (int j = 0; j < COV_MAX_DRONES; j++)
        tp[j] = th[j];
    cov_ckpt_state st;
    cov_error e;
    if (cov_ckpt_read(pos[1], &st, tp, &e)) {
        fprintf(stderr, "pilcheck: %s\n", e.msg);
        return 2;
    }
    if (drone >= st.n) {
        fprintf(stderr, "pilcheck: %s has %d drones\n", pos[1], st.n);
        return 2;
    }
    cov_evlog_reader *r = cov_evlog_reader_open(pos[0], &e);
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
        fprintf(stderr, "pilcheck: %s: no final COV_THETA of drone %d in run %lld\n", pos[0],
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
                    (double)got[k], (double)th[drone][k], pos[1]);
            return 1;
        }
    }
    if (cov_theta_digest(got, st.theta_len) != digest) {
        fprintf(stderr, "pilcheck: the published digest does not match the values\n");
        return 1;
    }
    printf("pilcheck: drone %d's final theta (%d entries, %d part(s) of %d seen) equals %s "
           "bit for bit\n", drone, st.theta_len, seen, parts, pos[1]);
    return 0;
}

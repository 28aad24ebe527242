/* libFuzzer target: the checkpoint reader (cov_ckpt_read) on a file written
 * from the input, then what a resume does with what it read: the parameter
 * check and restoring the learner. The input's first byte: bit 0 set, the
 * harness makes the file's CRC-32 match (as a writer that means it would), so
 * the fuzzer gets past the CRC to the header checks and the restore. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cov/ckpt.h"
#include "cov/learn.h"
#include "fuzz.h"
#include "../agent_mem.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static cov_real theta[COV_MAX_DRONES][COV_THETA_MAX];
    static cov_agent ag;
    static cov_config c;
    static int ready;
    cov_error e;
    if (!ready) {
        if (cov_config_load(&c, COV_SOURCE_DIR "/experiments/exp1-baseline.ini", NULL, &e)) {
            fprintf(stderr, "fuzz: %s\n", e.msg);
            abort();
        }
        ready = 1;
    }
    if (size < 1)
        return 0;
    uint8_t *file = malloc(size);
    if (!file)
        abort();
    memcpy(file, data + 1, size - 1);
    if (data[0] & 1)
        fuzz_seal_le(file, size - 1);
    const char *path = fuzz_write("in.ckpt", file, size - 1);
    free(file);
    cov_real *th[COV_MAX_DRONES];
    for (int j = 0; j < COV_MAX_DRONES; j++)
        th[j] = theta[j];
    cov_ckpt_state st;
    if (cov_ckpt_read(path, &st, th, &e)) {
        if (!strstr(e.msg, "in.ckpt")) {
            fprintf(stderr, "fuzz: an error that does not name the file: %s\n", e.msg);
            abort();
        }
        return 0;
    }
    cov_ckpt_params want;
    cov_ckpt_params_of(&c, &want);
    cov_ckpt_params_check(path, &st.params, &want, &e);
    cov_agent_params p;
    cov_agent_params_from(&c, 0, &p);
    if (test_agent_init(&ag, &p) != COV_AGENT_OK)
        abort();
    if (st.n == c.drones && st.theta_len == cov_agent_theta_len(&ag)) {
        cov_agent_learning l = {st.steps, st.shared, st.lp_solves, 0, (uint64_t)st.episodes_done};
        const cov_real *cth[COV_MAX_DRONES] = {0};
        for (int j = 0; j < st.n; j++)
            cth[j] = theta[j];
        cov_agent_restore(&ag, &l, cth);
    }
    return 0;
}

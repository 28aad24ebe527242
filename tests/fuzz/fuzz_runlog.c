/* libFuzzer target: reading a run's LCM log back, as covrun's summary does
 * (cov_runlog_read). covlog itself interprets nothing that arrives: it
 * appends each message's channel and bytes to the log (lcm_eventlog); what
 * arrived is first read, and decoded, here. The input is the log file. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cov/runlog.h"
#include "fuzz.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static cov_config c;
    static int ready;
    cov_error e;
    if (!ready) {
        cov_overrides ov;
        memset(&ov, 0, sizeof ov);
        if (cov_overrides_add(&ov, "experiment.episodes", "4", &e) ||
            cov_overrides_add(&ov, "change.episode", "2", &e) ||
            cov_config_load(&c, COV_SOURCE_DIR "/experiments/exp2-foi.ini", &ov, &e)) {
            fprintf(stderr, "fuzz: %s\n", e.msg);
            abort();
        }
        ready = 1;
    }
    const char *path = fuzz_write("in.lcm", data, size);
    cov_runlog r;
    if (cov_runlog_read(&r, &c, path) == 0) {
        if (r.episodes < 0 || r.episodes > c.episodes)
            abort();
        if (getenv("COV_FUZZ_VERBOSE"))
            fprintf(stderr, "runlog: %d episodes, %lld steps, evaluations at %d and %d\n",
                    r.episodes, r.steps, r.eval_ep[0], r.eval_ep[1]);
        cov_runlog_free(&r);
    }
    return 0;
}

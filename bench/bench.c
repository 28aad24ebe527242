/* What every benchmark shares: the clock (medians: cov_median), the load,
 * a training run in a folder of its own. */
#define _POSIX_C_SOURCE 200809L
#include "bench.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

int64_t cov_bench_now_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (int64_t)ts.tv_sec * 1000000000LL + ts.tv_nsec;
}

double cov_bench_load_avg(void)
{
    double l = -1;
    FILE *f = fopen("/proc/loadavg", "r");
    if (f) {
        if (fscanf(f, "%lf", &l) != 1)
            l = -1;
        fclose(f);
    }
    return l;
}

int cov_bench_rm_rf(const char *dir)
{
    char cmd[640];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    return system(cmd);
}

int cov_bench_train(const cov_config *c, const char *oracle_cache, cov_train_result *res,
                    cov_error *e)
{
    char dir[] = "/tmp/covbench-train-XXXXXX";
    if (!mkdtemp(dir)) {
        cov_error_fail(e, "no temporary folder for a training run (%s)", dir);
        return -1;
    }
    char out[64];
    snprintf(out, sizeof out, "%s/run", dir);
    cov_train_opts to;
    memset(&to, 0, sizeof to);
    to.out_dir = out;
    to.quiet = 1;
    to.oracle_cache = oracle_cache;
    const int rc = cov_train(c, &to, res, e);
    if (cov_bench_rm_rf(dir) != 0) {
        if (!rc)
            cov_error_fail(e, "could not remove the run's temporary folder %s", dir);
        return -1;
    }
    return rc ? -1 : 0;
}

/* covbench subcommands and their shared helpers. Every subcommand prints its
 * figures as `name: value` lines on stdout. */
#ifndef COV_BENCH_H
#define COV_BENCH_H

#include <stddef.h>
#include <stdint.h>

#include "cov/metrics.h" /* cov_median */
#include "cov/trainer.h"

int cov_bench_sim(int argc, char **argv);
int cov_bench_ce(int argc, char **argv);
int cov_bench_lcm(int argc, char **argv);
int cov_bench_oracle(int argc, char **argv);
int cov_bench_scale(int argc, char **argv);
int cov_bench_fields(int argc, char **argv);
/* decision_us lines: a whole training decision on trained theta; 1 if ok. */
int cov_bench_decision(void);

/* The 1-minute load average (the other jobs on this machine), -1 if unknown. */
double cov_bench_load_avg(void);

/* Monotonic clock in nanoseconds. */
int64_t cov_bench_now_ns(void);

/* rm -rf dir (a folder a benchmark made); the status of system(). */
int cov_bench_rm_rf(const char *dir);

/* covtrain's run of c, quiet, into a temporary folder of its own that is
 * removed afterwards (oracle_cache: the oracle's table cache folder, or
 * NULL); 0, or -1 with the reason in e (the run's, or the folder's). */
int cov_bench_train(const cov_config *c, const char *oracle_cache, cov_train_result *res,
                    cov_error *e);

#endif

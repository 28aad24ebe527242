/* PLACEHOLDER until the LP benchmark lands. */
#include "bench.h"
int cov_bench_ce(int argc, char **argv) { (void)argc; (void)argv; return 2; }

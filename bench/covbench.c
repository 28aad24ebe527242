/* covbench: the project's one benchmark program. Benchmarks, not tests: they
 * print figures (medians over repeats) as `name: value` lines. */
#include <stdio.h>
#include <string.h>

#include "bench.h"

static void usage(FILE *f)
{
    fprintf(f,
            "usage: covbench SUBCOMMAND\n"
            "Prints benchmark figures as `name: value` lines (medians of repeats).\n"
            "  sim   env steps per second, 2 drones on 7x7x4 (sim_steps_per_s)\n"
            "  ce    correlated-equilibrium solve, own LP vs GLPK, and a whole decision\n"
            "  lcm   env steps per second over LCM (3 processes, private network\n"
            "        namespace: needs root), experiment 1 against covtrain and Python\n");
}

int main(int argc, char **argv)
{
    if (argc < 2 || !strcmp(argv[1], "--help") || !strcmp(argv[1], "-h")) {
        usage(argc < 2 ? stderr : stdout);
        return argc < 2 ? 2 : 0;
    }
    if (!strcmp(argv[1], "sim"))
        return cov_bench_sim(argc - 1, argv + 1);
    if (!strcmp(argv[1], "ce"))
        return cov_bench_ce(argc - 1, argv + 1);
    if (!strcmp(argv[1], "lcm"))
        return cov_bench_lcm(argc - 1, argv + 1);
    fprintf(stderr, "covbench: unknown subcommand '%s'\n", argv[1]);
    usage(stderr);
    return 2;
}

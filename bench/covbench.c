/* covbench: the project's one benchmark program. Benchmarks, not tests: they
 * print figures (medians over repeats) as `name: value` lines. */
#include <stdio.h>
#include <string.h>

#include "bench.h"
#include "cov/cli.h"

static const cov_cli_spec spec = {
    .prog = "covbench",
    .synopsis = "covbench SUBCOMMAND [options]",
    .about = "Prints benchmark figures as `name: value` lines (medians of repeats).\n"
             "  sim   env steps per second, 2 drones on 7x7x4 (sim_steps_per_s)\n"
             "  ce    correlated-equilibrium solve, own LP vs GLPK, and a whole decision\n"
             "  lcm   env steps per second over LCM (3 processes, private network\n"
             "        namespace: needs root), experiment 1 against covtrain and Python\n"
             "  oracle the optimal-length oracle per world: mode, set-up, cost per start,\n"
             "        exact starts, the lower bound's closeness, share of a run's time\n"
             "  scale method = improved as the team grows (2, 4, 8, 16 drones on 32x32x4):\n"
             "        one env step, the decision, the graph's edges, a drone's memory\n"
             "  fields field = random on 2 drones on 7x7x4: a field's draw and oracle, and\n"
             "        their share of a covtrain run\n"
             "The options of each: covbench SUBCOMMAND --help.\n",
    .footer = "Exit status: 0 ok, 1 a benchmark failed, 2 bad input.\n",
};

int main(int argc, char **argv)
{
    char *cmd;
    cov_cli cli;
    cov_cli_init(&cli, &spec, argc, argv, NULL);
    int id = cov_cli_next(&cli, &cmd);
    if (id == COV_CLI_EXIT)
        return cli.status;
    if (id == COV_CLI_END)
        return cov_cli_usage_error(&cli, "missing subcommand: sim, ce, lcm, oracle, scale or fields");
    int sub_argc;
    char **sub_argv;
    cov_cli_rest(&cli, &sub_argc, &sub_argv);
    if (!strcmp(cmd, "sim"))
        return cov_bench_sim(sub_argc, sub_argv);
    if (!strcmp(cmd, "ce"))
        return cov_bench_ce(sub_argc, sub_argv);
    if (!strcmp(cmd, "lcm"))
        return cov_bench_lcm(sub_argc, sub_argv);
    if (!strcmp(cmd, "oracle"))
        return cov_bench_oracle(sub_argc, sub_argv);
    if (!strcmp(cmd, "scale"))
        return cov_bench_scale(sub_argc, sub_argv);
    if (!strcmp(cmd, "fields"))
        return cov_bench_fields(sub_argc, sub_argv);
    return cov_cli_usage_error(&cli, "unknown subcommand '%s'", cmd);
}

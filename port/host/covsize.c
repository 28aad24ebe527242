/* covsize: the agent core's memory: at this build's compiled maxima (the
 * static placement of a flight computer), and for a configuration (one
 * drone's learner, sized by its method's tables: cov_agent_mem_size). The
 * agent and its workspace are all the RAM one drone's learner needs besides
 * its stack. */
#include <stdio.h>

#include "cov/agent.h"
#include "cov/agents.h"
#include "cov/cli.h"
#include "cov/config.h"

static const cov_cli_spec spec = {
    .prog = "covsize",
    .synopsis = "covsize [CONFIG] [overrides]",
    .about = "Prints the agent core's memory: for this build's compiled maxima (COV_MAX_X,\n"
             "COV_MAX_Y, COV_MAX_Z, COV_MAX_DRONES; the static placement of a flight\n"
             "computer), and with CONFIG for one drone of that run (its method's\n"
             "tables: cov_agent_mem_size, the formula in agent/include/cov/agent.h).\n",
    .overrides = 1,
    .footer = "Exit status: 0 ok, 2 bad input.\n",
};

static void part(const char *what, size_t bytes)
{
    if (bytes)
        printf("  %-34s %zu\n", what, bytes);
}

int main(int argc, char **argv)
{
    static cov_overrides ov;
    static cov_config c;
    cov_cli cli;
    char *v, *path = NULL;
    cov_cli_init(&cli, &spec, argc, argv, &ov);
    for (int id; (id = cov_cli_next(&cli, &v)) != COV_CLI_END;) {
        if (id == COV_CLI_EXIT)
            return cli.status;
        if (id != COV_CLI_ARG || path)
            return cov_cli_error(&cli, "unexpected argument '%s'", v);
        path = v;
    }
    printf("maxima: %d x %d x %d, %d drones (%d joint actions)\n", COV_MAX_X, COV_MAX_Y,
           COV_MAX_Z, COV_MAX_DRONES, COV_MAX_JOINT);
    printf("cov_real: %zu bytes\n", sizeof(cov_real));
    printf("theta entries per drone (max): %d\n", (int)COV_THETA_MAX);
    printf("sizeof(cov_agent) %zu (the agent with its workspace at the maxima: "
           "cov_agent_static)\n", sizeof(cov_agent_static));
    printf("  sizeof(cov_ce_ws): %zu\n", sizeof(cov_ce_ws));
    if (!path)
        return 0;
    cov_error e;
    if (cov_config_load(&c, path, &ov, &e)) {
        fprintf(stderr, "covsize: %s\n", e.msg);
        return COV_EXIT_REFUSED;
    }
    cov_agent_params p;
    cov_agent_params_from(&c, 0, &p);
    cov_agent_mem m;
    if (cov_agent_mem_parts(&p, &m)) {
        fprintf(stderr, "covsize: %s: method %s with %d drones on %d x %d x %d does not fit "
                "this build's maxima\n", c.path, c.method == COV_METHOD_IMPROVED ? "improved"
                : "paper", c.drones, c.nx, c.ny, c.nz);
        return COV_EXIT_REFUSED;
    }
    printf("%s: method %s, %d drones on %d x %d x %d\n", c.path,
           c.method == COV_METHOD_IMPROVED ? "improved" : "paper", c.drones, c.nx, c.ny, c.nz);
    printf("one drone's agent: %zu bytes (sizeof(cov_agent) %zu + workspace %zu)\n",
           sizeof(cov_agent) + m.total, sizeof(cov_agent), m.total);
    part("theta and the replicas", m.theta);
    part("the workspace's fixed part", m.fixed);
    part("the states' geometry", m.geometry);
    part("the map", m.map);
    part("the trace", m.trace);
    part("the stage game", m.decision);
    part("the per-state tables", m.tables);
    part("the coordination graph", m.graph);
    part("the LP's workspace", m.lp);
    return 0;
}

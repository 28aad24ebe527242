/* covsize: the agent core's memory for this build's compiled maxima. The
 * agent struct (theta, the replicas, decision scratch and the LP workspace)
 * is all the RAM one drone's learner needs besides its stack. */
#include <stdio.h>

#include "cov/agent.h"
#include "cov/cli.h"

static const cov_cli_spec spec = {
    .prog = "covsize",
    .synopsis = "covsize",
    .about = "Prints the agent core's memory for this build's compiled maxima\n"
             "(COV_MAX_X, COV_MAX_Y, COV_MAX_Z, COV_MAX_DRONES): one drone's whole learner.\n",
    .footer = "Exit status: 0 ok, 2 bad input.\n",
};

int main(int argc, char **argv)
{
    cov_cli cli;
    char *v;
    cov_cli_init(&cli, &spec, argc, argv, NULL);
    for (int id; (id = cov_cli_next(&cli, &v)) != COV_CLI_END;) {
        if (id == COV_CLI_EXIT)
            return cli.status;
        return cov_cli_error(&cli, "unexpected argument '%s'", v);
    }
    printf("maxima: %d x %d x %d, %d drones (%d joint actions)\n", COV_MAX_X, COV_MAX_Y,
           COV_MAX_Z, COV_MAX_DRONES, COV_MAX_JOINT);
    printf("cov_real: %zu bytes\n", sizeof(cov_real));
    printf("theta entries per drone (max): %d\n", (int)COV_THETA_MAX);
    printf("sizeof(cov_agent): %zu\n", sizeof(cov_agent));
    printf("  theta and replicas: %zu\n", sizeof(((cov_agent *)0)->theta));
    printf("  sizeof(cov_ce_ws): %zu\n", sizeof(cov_ce_ws));
    printf("  other scratch and state: %zu\n",
           sizeof(cov_agent) - sizeof(((cov_agent *)0)->theta) - sizeof(cov_ce_ws));
    return 0;
}

/* covagent --id I CONFIG: one drone's agent core behind an LCM node. */
#include <stdio.h>
#include <string.h>

#include "cov/cli.h"
#include "cov/node.h"

enum { OPT_ID = 1, OPT_CKPT, OPT_CHECKPOINT_EVERY };

static const cov_cli_opt opts[] = {
    {"id", COV_CLI_VALUE, OPT_ID, "I", "this drone's id, 0 .. drones - 1 (required)"},
    {"ckpt", COV_CLI_VALUE, OPT_CKPT, "FILE",
     "write the checkpoint of every theta there (covrun:\ndrone 0's DIR/theta.ckpt)"},
    {"checkpoint-every", COV_CLI_VALUE, OPT_CHECKPOINT_EVERY, "N",
     "also checkpoint every N episodes (default 50, 0: at\nthe end only)"},
    {0},
};

static const cov_cli_spec spec = {
    .prog = "covagent",
    .synopsis = "covagent --id I CONFIG [overrides] [--ckpt FILE] [--checkpoint-every N]\n"
                "         [--lcm-url URL] [node options]",
    .about = "Drone I of a multi-process run (see covsim run, covrun): waits for the\n"
             "state (COV_STATE) and the other drones' TD errors (COV_TD), updates its\n"
             "replicas, computes the joint action and publishes its own component\n"
             "(COV_ACTION). Drone 0 also runs the greedy evaluations (COV_EVAL). Every\n"
             "process of a run needs the same CONFIG and overrides.\n",
    .opts = opts,
    .shared = cov_node_cli_opts,
    .shared_title = "node options",
    .overrides = 1,
    .footer = "Exit status: 0 ok, 1 the run failed, 2 bad input, 130 interrupted.\n",
};

int main(int argc, char **argv)
{
    static cov_overrides ov;
    static cov_config c;
    cov_error e;
    cov_node_opts o;
    cov_node_default_opts(&o);
    const char *path = NULL;
    char *v;
    long id = -1, every = 50;
    cov_cli cli;
    cov_cli_init(&cli, &spec, argc, argv, &ov);
    for (int k; (k = cov_cli_next(&cli, &v)) != COV_CLI_END;) {
        switch (k) {
        case COV_CLI_EXIT:
            return cli.status;
        case COV_CLI_ARG:
            if (path)
                return cov_cli_error(&cli, "unexpected argument '%s'", v);
            path = v;
            break;
        case OPT_ID:
            if (cov_cli_int(&cli, "--id", v, 0, 100000000, "a non-negative integer", &id))
                return 2;
            break;
        case OPT_CKPT:
            o.ckpt = v;
            break;
        case OPT_CHECKPOINT_EVERY:
            if (cov_cli_int(&cli, "--checkpoint-every", v, 0, 100000000, "an integer >= 0",
                            &every))
                return 2;
            break;
        default:
            if (cov_node_take_opt(&o, k, v, &e) < 0)
                return cov_cli_error(&cli, "%s", e.msg);
            break;
        }
    }
    if (!path || id < 0)
        return cov_cli_usage_error(&cli, "%s", !path ? "missing CONFIG" : "missing --id I");
    int st;
    if (o.ckpt && (st = cov_cli_out_file(&cli, "--ckpt", o.ckpt)))
        return st;
    if (cov_config_load(&c, path, &ov, &e)) {
        fprintf(stderr, "covagent: %s\n", e.msg);
        return 2;
    }
    /* a team that changes: a drone of either team */
    const int nmax = c.phase[1].drones > c.drones ? c.phase[1].drones : c.drones;
    if (id >= nmax) {
        fprintf(stderr, "covagent: --id %ld: the configuration has %d drones (ids 0 .. %d)\n",
                id, nmax, nmax - 1);
        return 2;
    }
    o.id = (int)id;
    o.checkpoint_every = (int)every;
    return cov_agentnode_run(&c, &o);
}

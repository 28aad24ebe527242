/* covagent --id I CONFIG: one drone's agent core behind an LCM node. */
#include <stdio.h>
#include <string.h>

#include "cov/node.h"

static void usage(FILE *f)
{
    fprintf(f,
        "usage: covagent --id I CONFIG [overrides] [--ckpt FILE] [--checkpoint-every N]\n"
        "                [--lcm-url URL] [--resend-ms N] [--warn-timeout S]\n"
        "                [--fail-timeout S] [--drop F --drop-seed N] [--quiet]\n"
        "\n"
        "Drone I of a multi-process run (see covsim run, covrun): waits for the\n"
        "state (COV_STATE) and the other drones' TD errors (COV_TD), updates its\n"
        "replicas, computes the joint action and publishes its own component\n"
        "(COV_ACTION). Drone 0 also runs the greedy evaluations (COV_EVAL). With\n"
        "--ckpt it writes its checkpoint of every theta there. Overrides as in\n"
        "covtrain (--seed, --episodes, --field, --fov, --drones, --reward, --set).\n"
        "Exit status: 0 ok, 1 the run failed, 2 bad input, 130 interrupted.\n");
}

int main(int argc, char **argv)
{
    static cov_overrides ov;
    static cov_config c;
    cov_error e;
    cov_node_opts o;
    cov_node_default_opts(&o);
    const char *path = NULL;
    long id = -1, every = 50;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            usage(stdout);
            return 0;
        }
        int t = cov_node_take_arg(&o, &ov, argc, argv, &i, &e);
        if (t < 0) {
            fprintf(stderr, "covagent: %s\n", e.msg);
            return 2;
        }
        if (t > 0)
            continue;
        if (!strcmp(a, "--id") || !strcmp(a, "--ckpt") || !strcmp(a, "--checkpoint-every")) {
            if (i + 1 >= argc) {
                fprintf(stderr, "covagent: %s needs a value\n", a);
                return 2;
            }
            const char *v = argv[++i];
            if (!strcmp(a, "--ckpt")) {
                o.ckpt = v;
            } else if (cov_parse_int(v, 0, 100000000, !strcmp(a, "--id") ? &id : &every)) {
                fprintf(stderr, "covagent: %s: '%s' is not a non-negative integer\n", a, v);
                return 2;
            }
        } else if (a[0] == '-') {
            fprintf(stderr, "covagent: unknown option '%s' (see covagent --help)\n", a);
            return 2;
        } else if (!path) {
            path = a;
        } else {
            fprintf(stderr, "covagent: unexpected argument '%s'\n", a);
            return 2;
        }
    }
    if (!path || id < 0) {
        fprintf(stderr, "covagent: %s (see covagent --help)\n",
                !path ? "missing CONFIG" : "missing --id I");
        return 2;
    }
    if (cov_config_load(&c, path, &ov, &e)) {
        fprintf(stderr, "covagent: %s\n", e.msg);
        return 2;
    }
    if (id >= c.drones) {
        fprintf(stderr, "covagent: --id %ld: the configuration has %d drones (ids 0 .. %d)\n",
                id, c.drones, c.drones - 1);
        return 2;
    }
    o.id = (int)id;
    o.checkpoint_every = (int)every;
    return cov_agentnode_run(&c, &o);
}

/* The node options of covsim run and covagent: their table for the
 * command-line reader (cov/cli.h) and their values, each checked. */
#include <stdint.h>

#include "cov/key.h"
#include "cov/node.h"

const cov_cli_opt cov_node_cli_opts[] = {
    {"lcm-url", COV_CLI_VALUE, COV_NODE_OPT_LCM_URL, "URL",
     "the LCM network (default $LCM_DEFAULT_URL, else\n" COV_DEFAULT_LCM_URL ":\n"
     "this host only)"},
    {"run-id", COV_CLI_VALUE, COV_NODE_OPT_RUN_ID, "ID",
     "this run's id: other runs' messages are ignored\n(covrun draws one; default 0)"},
    {"resend-ms", COV_CLI_VALUE, COV_NODE_OPT_RESEND_MS, "N",
     "republish unanswered messages every N ms (default 2)"},
    {"warn-timeout", COV_CLI_VALUE, COV_NODE_OPT_WARN_TIMEOUT, "S",
     "report a peer silent for S seconds (default 2)"},
    {"fail-timeout", COV_CLI_VALUE, COV_NODE_OPT_FAIL_TIMEOUT, "S",
     "fail when a peer is silent for S seconds (default 30)"},
    {"start-timeout", COV_CLI_VALUE, COV_NODE_OPT_START_TIMEOUT, "S",
     "the simulator waits S seconds for every drone's\nfirst heartbeat (default 20)"},
    {"drop", COV_CLI_VALUE, COV_NODE_OPT_DROP, "F",
     "test only: drop this fraction of the received messages"},
    {"drop-seed", COV_CLI_VALUE, COV_NODE_OPT_DROP_SEED, "N",
     "test only: seed of that loss (default 1)"},
    {"quiet", COV_CLI_FLAG, COV_NODE_OPT_QUIET, NULL, "no progress output"},
    {"resume", COV_CLI_VALUE, COV_NODE_OPT_RESUME, "CKPT",
     "continue the run of this checkpoint (every node of the\nrun the same one; covrun --resume passes it)"},
    {"rejoin", COV_CLI_FLAG, COV_NODE_OPT_REJOIN, NULL,
     "a restarted node that rejoins a run under way: a drone\ntakes the learning state "
     "from a peer, the simulator\nthe last state from the drones (covrun passes it)"},
    {"one-bus", COV_CLI_FLAG, COV_NODE_OPT_ONE_BUS, NULL,
     "every channel on the --lcm-url bus (default: COV_STATE on\nits port + 1 and COV_ACTION on port + 2, so that each\n"
     "process receives only what it reads)"},
    {"key", COV_CLI_VALUE, COV_NODE_OPT_KEY, "FILE",
     "sign and check every message with the key in FILE (16\nbytes, mode 0600; covrun makes one "
     "per run and passes\nit): see README, Authenticated messages"},
    {0},
};

static int seconds(const char *opt, const char *v, double *out, cov_error *e)
{
    double d;
    if (cov_parse_double(v, &d) || !(d > 0.0)) {
        cov_error_set(e, "%s: '%s' is not a positive number of seconds", opt, v);
        return -1;
    }
    *out = d;
    return 1;
}

int cov_node_take_opt(cov_node_opts *o, int id, const char *v, cov_error *e)
{
    double d;
    long l;
    uint64_t u;
    switch (id) {
    case COV_NODE_OPT_LCM_URL:
        if (!v[0]) {
            cov_error_set(e, "--lcm-url: empty URL");
            return -1;
        }
        o->lcm_url = v;
        return 1;
    case COV_NODE_OPT_RUN_ID:
        if (cov_parse_u64(v, &u) || u > (uint64_t)INT64_MAX) {
            cov_error_set(e, "--run-id: '%s' is not an integer in 0 .. 2^63-1", v);
            return -1;
        }
        o->run_id = (int64_t)u;
        return 1;
    case COV_NODE_OPT_RESEND_MS:
        if (cov_parse_int(v, 1, 10000, &l)) {
            cov_error_set(e, "--resend-ms: '%s' is not an integer in 1 .. 10000", v);
            return -1;
        }
        o->resend_ms = (int)l;
        return 1;
    case COV_NODE_OPT_WARN_TIMEOUT:
        return seconds("--warn-timeout", v, &o->warn_s, e);
    case COV_NODE_OPT_FAIL_TIMEOUT:
        return seconds("--fail-timeout", v, &o->fail_s, e);
    case COV_NODE_OPT_START_TIMEOUT:
        return seconds("--start-timeout", v, &o->start_s, e);
    case COV_NODE_OPT_DROP:
        if (cov_parse_double(v, &d) || d < 0.0 || d >= 1.0) {
            cov_error_set(e, "--drop: '%s' is not a fraction in [0, 1)", v);
            return -1;
        }
        o->drop_rate = d;
        return 1;
    case COV_NODE_OPT_DROP_SEED:
        if (cov_parse_u64(v, &u)) {
            cov_error_set(e, "--drop-seed: '%s' is not a non-negative integer", v);
            return -1;
        }
        o->drop_seed = u;
        return 1;
    case COV_NODE_OPT_QUIET:
        o->quiet = 1;
        return 1;
    case COV_NODE_OPT_ONE_BUS:
        o->one_bus = 1;
        return 1;
    case COV_NODE_OPT_REJOIN:
        o->rejoin = 1;
        return 1;
    case COV_NODE_OPT_KEY:
        if (!v[0]) {
            cov_error_set(e, "--key: empty path");
            return -1;
        }
        if (cov_key_load(v, o->key, e))
            return -1;
        o->key_path = v;
        o->has_key = 1;
        return 1;
    case COV_NODE_OPT_RESUME:
        if (!v[0]) {
            cov_error_set(e, "--resume: empty path");
            return -1;
        }
        o->resume = v;
        return 1;
    default:
        return 0;
    }
}

/* covtrain: runs an experiment with the simulator core and n agent cores in
 * one process (no sockets): fast, and the reference the multi-process system
 * must match. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cov/cli.h"
#include "cov/trainer.h"

enum { OPT_OUT = 1, OPT_RESUME, OPT_EVAL, OPT_CKPT, OPT_CHECKPOINT_EVERY, OPT_FORCE, OPT_QUIET,
       OPT_RUN_ID, OPT_CHECK_REPLICAS };

static const cov_cli_opt opts[] = {
    {"out", COV_CLI_VALUE, OPT_OUT, "DIR", "where log.lcm, theta.ckpt and summary.txt go (required;\n"
     "--eval with --ckpt and no --out: printed only, no file)"},
    {"resume", COV_CLI_VALUE, OPT_RESUME, "CKPT",
     "continue training from a checkpoint (same streams: the\n"
     "result equals an uninterrupted run; --episodes counts\n"
     "the resumed episodes too)"},
    {"eval", COV_CLI_VALUE, OPT_EVAL, "N",
     "run N greedy (epsilon = 0) episodes of the checkpoint\n"
     "given by --ckpt (default DIR/theta.ckpt) into\n"
     "DIR/eval.lcm"},
    {"ckpt", COV_CLI_VALUE, OPT_CKPT, "CKPT", "checkpoint for --eval"},
    {"checkpoint-every", COV_CLI_VALUE, OPT_CHECKPOINT_EVERY, "N",
     "also checkpoint every N episodes (default 50, 0: at\nthe end only)"},
    {"force", COV_CLI_FLAG, OPT_FORCE, NULL, "replace an existing DIR/log.lcm and DIR/theta.ckpt"},
    {"quiet", COV_CLI_FLAG, OPT_QUIET, NULL,
     "no progress output (the closing summary is still printed)"},
    {"run-id", COV_CLI_VALUE, OPT_RUN_ID, "ID",
     "the run id the log's messages carry (default 0; give\ncovrun's to compare the logs byte for byte)"},
    {"check-replicas", COV_CLI_FLAG, OPT_CHECK_REPLICAS, NULL,
     "run every drone's agent (not only drone 0's, which holds\n"
     "every theta): compare their joint actions every step and\n"
     "their digests of every theta after every episode"},
    {0},
};

static const cov_cli_spec spec = {
    .prog = "covtrain",
    .synopsis = "covtrain CONFIG --out DIR [options]",
    .about = "Trains the drones of CONFIG (an experiment file, see docs/config.md) with\n"
             "Algorithm 1 and writes DIR/log.lcm (one cov.episode_t on COV_EPISODE per\n"
             "episode, a cov.eval_t on COV_EVAL per greedy evaluation), DIR/theta.ckpt\n"
             "(every theta, with CRC) and DIR/summary.txt.\n",
    .opts = opts,
    .overrides = 1,
    .footer = "Exit status: 0 ok, 1 run failed, 2 bad input.\n",
};

static void print_conv(FILE *f, const char *label, int v, const char *suffix)
{
    if (v >= 0)
        fprintf(f, "%s: %d%s\n", label, v, suffix);
    else
        fprintf(f, "%s: never\n", label);
}

static void summary(FILE *f, const cov_config *c, const cov_train_result *r,
                    const cov_agent_layout *layout, const char *dir)
{
    fprintf(f, "experiment: %s\n", c->name);
    fprintf(f, "seed: %llu\n", (unsigned long long)r->seed);
    fprintf(f, "reward: %s\n", c->reward == COV_REWARD_SHAPED ? "shaped" : "global");
    fprintf(f, "method: %s\n", c->method == COV_METHOD_IMPROVED ? "improved" : "paper");
    cov_fields_summary(f, c);
    /* the whole run's, as if never interrupted (covrun --resume says the
     * same), and where a resumed one was taken up */
    fprintf(f, "episodes: %d\n", r->resumed_at + r->episodes);
    if (r->resumed_at > 0)
        fprintf(f, "resumed_at_episode: %d (this process: %d episodes, %llu env steps)\n",
                r->resumed_at, r->episodes, (unsigned long long)r->steps);
    if (r->conv_from > 0)
        fprintf(f, "convergence_counted_from: %d (no log of the earlier episodes next to the "
                "checkpoint)\n", r->conv_from);
    fprintf(f, "env_steps: %llu\n",
            (unsigned long long)(r->resumed_at > 0 ? r->total_steps : r->steps));
    fprintf(f, "wall_s: %.3f\n", r->wall_s);
    fprintf(f, "lp_solves: %u\n", r->lp_solves);
    fprintf(f, "lp_failures: %u\n", r->lp_failures);
    /* where some ratios may be against a lower bound, how many */
    cov_optimal_summary(f, r->oracle_tables, r->optimal_exact, r->optimal_bounds);
    cov_layout_summary(f, layout);
    print_conv(f, "convergence_3", r->conv3, "");
    print_conv(f, "convergence_5", r->conv5, "");
    if (c->change_episode >= 0) {
        fprintf(f, "change_episode: %d\n", c->change_episode);
        if (cov_config_team_changes(c))
            fprintf(f, "change_drones: %d -> %d\n", c->phase[0].drones, c->phase[1].drones);
        print_conv(f, "reconvergence_3", r->reconv3, "");
        print_conv(f, "reconvergence_5", r->reconv5, "");
    }
    for (int k = 0; k < 2; k++) {
        if (r->eval_episode[k] < 0)
            continue;
        fprintf(f, "greedy_success_%d: %.3f\n", r->eval_episode[k], r->eval_rate[k]);
        fprintf(f, "greedy_ratio_%d: %.3f\n", r->eval_episode[k], r->eval_ratio[k]);
    }
    fprintf(f, "log: %s/log.lcm\n", dir);
    fprintf(f, "checkpoint: %s/theta.ckpt\n", dir);
}

int main(int argc, char **argv)
{
    static cov_overrides ov;
    static cov_config c;
    cov_error e;
    cov_train_opts o;
    memset(&o, 0, sizeof o);
    o.checkpoint_every = 50;
    const char *path = NULL, *ckpt = NULL;
    char *v;
    long n;
    cov_cli cli;
    cov_cli_init(&cli, &spec, argc, argv, &ov);
    for (int id; (id = cov_cli_next(&cli, &v)) != COV_CLI_END;) {
        switch (id) {
        case COV_CLI_EXIT:
            return cli.status;
        case COV_CLI_ARG:
            if (path)
                return cov_cli_error(&cli, "unexpected argument '%s'", v);
            path = v;
            break;
        case OPT_OUT:
            o.out_dir = v;
            break;
        case OPT_RESUME:
            o.resume = v;
            break;
        case OPT_CKPT:
            ckpt = v;
            break;
        case OPT_EVAL:
            if (cov_cli_int(&cli, "--eval", v, 1, 100000000, "a positive integer", &n))
                return 2;
            o.eval_episodes = (int)n;
            break;
        case OPT_CHECKPOINT_EVERY:
            if (cov_cli_int(&cli, "--checkpoint-every", v, 0, 100000000, "an integer >= 0", &n))
                return 2;
            o.checkpoint_every = (int)n;
            break;
        case OPT_CHECK_REPLICAS:
            o.check_replicas = 1;
            break;
        case OPT_FORCE:
            o.force = 1;
            break;
        case OPT_QUIET:
            o.quiet = 1;
            break;
        case OPT_RUN_ID: {
            uint64_t u;
            if (cov_parse_u64(v, &u) || u > (uint64_t)INT64_MAX)
                return cov_cli_error(&cli, "--run-id: '%s' is not an integer in 0 .. 2^63-1", v);
            o.run_id = (int64_t)u;
            break;
        }
        }
    }
    if (!path || (!o.out_dir && !o.eval_episodes))
        return cov_cli_usage_error(&cli, "%s", !path ? "missing CONFIG" : "missing --out DIR");
    if (!o.out_dir && !ckpt) /* --eval N: DIR/theta.ckpt, or --ckpt and no folder */
        return cov_cli_usage_error(&cli, "--eval without --out DIR needs --ckpt CKPT");
    if (o.eval_episodes && o.resume)
        return cov_cli_error(&cli, "--eval and --resume do not go together");
    if (ckpt && !o.eval_episodes)
        return cov_cli_error(&cli, "--ckpt goes with --eval");
    int st;
    if (o.out_dir && (st = cov_cli_out_dir(&cli, "--out", o.out_dir)))
        return st;
    char ckpt_buf[COV_PATH_MAX + 32];
    if (o.eval_episodes) {
        if (!ckpt) {
            snprintf(ckpt_buf, sizeof ckpt_buf, "%s/theta.ckpt", o.out_dir);
            ckpt = ckpt_buf;
        }
        o.eval_ckpt = ckpt;
    }
    if (cov_config_load(&c, path, &ov, &e)) {
        fprintf(stderr, "covtrain: %s\n", e.msg);
        return 2;
    }
    cov_agent_layout layout = {0};
    if (!o.eval_ckpt) {
        cov_layout_of(&c, &layout);
        cov_layout_note("covtrain", &c, &layout); /* a table left out is said */
    }
    cov_train_result r;
    if (cov_train(&c, &o, &r, &e)) {
        fprintf(stderr, "covtrain: %s\n", e.msg);
        return cov_exit_of(&e); /* 2: an input refused; 1: the run failed */
    }
    if (o.eval_ckpt)
        return 0;
    printf("summary of %s (%s):\n", c.name, c.path);
    summary(stdout, &c, &r, &layout, o.out_dir);
    char sp[COV_PATH_MAX + 32];
    snprintf(sp, sizeof sp, "%s/summary.txt", o.out_dir);
    FILE *f = fopen(sp, "w");
    if (!f) {
        fprintf(stderr, "covtrain: %s: cannot write summary\n", sp);
        return 1;
    }
    summary(f, &c, &r, &layout, o.out_dir);
    if (fclose(f) != 0) {
        fprintf(stderr, "covtrain: %s: write failed\n", sp);
        return 1;
    }
    return 0;
}

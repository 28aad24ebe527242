/* covtrain: runs an experiment with the simulator core and n agent cores in
 * one process (no sockets): fast, and the reference the multi-process system
 * must match. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cov/trainer.h"

static void usage(FILE *f)
{
    fprintf(f,
        "usage: covtrain CONFIG --out DIR [options]\n"
        "\n"
        "Trains the drones of CONFIG (an experiment file, see docs/config.md) with\n"
        "Algorithm 1 and writes DIR/log.lcm (one cov.episode_t on COV_EPISODE per\n"
        "episode, a cov.eval_t on COV_EVAL per greedy evaluation), DIR/theta.ckpt\n"
        "(every theta, with CRC) and DIR/summary.txt.\n"
        "\n"
        "  --seed S            experiment.seed\n"
        "  --episodes N        experiment.episodes (total, including resumed ones)\n"
        "  --field CSV         world.field (path relative to the working directory)\n"
        "  --fov DEG           world.fov_deg\n"
        "  --drones N          world.drones\n"
        "  --reward MODE       learning.reward: global (Eq. 1, default) or shaped\n"
        "  --set SEC.KEY=VAL   any configuration key\n"
        "  --resume CKPT       continue training from a checkpoint (same streams: the\n"
        "                      result equals an uninterrupted run)\n"
        "  --eval N            run N greedy (epsilon = 0) episodes of the checkpoint\n"
        "                      given by --ckpt (default DIR/theta.ckpt) into DIR/eval.lcm\n"
        "  --ckpt CKPT         checkpoint for --eval\n"
        "  --checkpoint-every N  also checkpoint every N episodes (default 50, 0: end only)\n"
        "  --force             replace an existing DIR/log.lcm and DIR/theta.ckpt\n"
        "  --quiet             no progress line\n"
        "Exit status: 0 ok, 1 run failed, 2 bad input.\n");
}

static void print_conv(FILE *f, const char *label, int v, const char *suffix)
{
    if (v >= 0)
        fprintf(f, "%s: %d%s\n", label, v, suffix);
    else
        fprintf(f, "%s: never\n", label);
}

static void summary(FILE *f, const cov_config *c, const cov_train_result *r,
                    const char *dir)
{
    fprintf(f, "experiment: %s\n", c->name);
    fprintf(f, "seed: %llu\n", (unsigned long long)c->seed);
    fprintf(f, "reward: %s\n", c->reward == COV_REWARD_SHAPED ? "shaped" : "global");
    fprintf(f, "episodes: %d\n", r->episodes);
    fprintf(f, "env_steps: %llu\n", (unsigned long long)r->steps);
    fprintf(f, "wall_s: %.3f\n", r->wall_s);
    fprintf(f, "lp_solves: %u\n", r->lp_solves);
    print_conv(f, "convergence_3", r->conv3, "");
    print_conv(f, "convergence_5", r->conv5, "");
    if (c->change_episode >= 0) {
        fprintf(f, "change_episode: %d\n", c->change_episode);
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
    long v;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            usage(stdout);
            return 0;
        }
        if (!strcmp(a, "--force")) {
            o.force = 1;
            continue;
        }
        if (!strcmp(a, "--quiet")) {
            o.quiet = 1;
            continue;
        }
        if (a[0] == '-' && a[1] == '-') {
            if (i + 1 >= argc) {
                fprintf(stderr, "covtrain: %s needs a value\n", a);
                return 2;
            }
            const char *val = argv[++i];
            const char *key = cov_flag_key(a);
            if (key) {
                if (cov_overrides_add(&ov, key, val, &e)) {
                    fprintf(stderr, "covtrain: %s\n", e.msg);
                    return 2;
                }
            } else if (!strcmp(a, "--set")) {
                const char *eq = strchr(val, '=');
                char k2[256];
                if (!eq || (size_t)(eq - val) >= sizeof k2) {
                    fprintf(stderr, "covtrain: --set '%s': expected section.key=value\n", val);
                    return 2;
                }
                memcpy(k2, val, (size_t)(eq - val));
                k2[eq - val] = '\0';
                if (cov_overrides_add(&ov, k2, eq + 1, &e)) {
                    fprintf(stderr, "covtrain: %s\n", e.msg);
                    return 2;
                }
            } else if (!strcmp(a, "--out")) {
                o.out_dir = val;
            } else if (!strcmp(a, "--resume")) {
                o.resume = val;
            } else if (!strcmp(a, "--ckpt")) {
                ckpt = val;
            } else if (!strcmp(a, "--eval")) {
                if (cov_parse_int(val, 1, 100000000, &v)) {
                    fprintf(stderr, "covtrain: --eval: '%s' is not a positive integer\n", val);
                    return 2;
                }
                o.eval_episodes = (int)v;
            } else if (!strcmp(a, "--checkpoint-every")) {
                if (cov_parse_int(val, 0, 100000000, &v)) {
                    fprintf(stderr, "covtrain: --checkpoint-every: '%s' is not an integer >= 0\n",
                            val);
                    return 2;
                }
                o.checkpoint_every = (int)v;
            } else {
                fprintf(stderr, "covtrain: unknown option '%s' (see covtrain --help)\n", a);
                return 2;
            }
        } else if (!path) {
            path = a;
        } else {
            fprintf(stderr, "covtrain: unexpected argument '%s'\n", a);
            return 2;
        }
    }
    if (!path || !o.out_dir) {
        fprintf(stderr, "covtrain: %s (see covtrain --help)\n",
                !path ? "missing CONFIG" : "missing --out DIR");
        return 2;
    }
    if (o.eval_episodes && o.resume) {
        fprintf(stderr, "covtrain: --eval and --resume do not go together\n");
        return 2;
    }
    if (ckpt && !o.eval_episodes) {
        fprintf(stderr, "covtrain: --ckpt goes with --eval\n");
        return 2;
    }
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
    cov_train_result r;
    if (cov_train(&c, &o, &r, &e)) {
        fprintf(stderr, "covtrain: %s\n", e.msg);
        /* checkpoint problems are bad input; the rest a failed run */
        return strstr(e.msg, "checkpoint") || strstr(e.msg, "exists") ||
                       strstr(e.msg, "cannot be covered") || strstr(e.msg, "already")
                   ? 2 : 1;
    }
    if (o.eval_ckpt)
        return 0;
    printf("summary of %s (%s):\n", c.name, c.path);
    summary(stdout, &c, &r, o.out_dir);
    char sp[COV_PATH_MAX + 32];
    snprintf(sp, sizeof sp, "%s/summary.txt", o.out_dir);
    FILE *f = fopen(sp, "w");
    if (!f) {
        fprintf(stderr, "covtrain: %s: cannot write summary\n", sp);
        return 1;
    }
    summary(f, &c, &r, o.out_dir);
    if (fclose(f) != 0) {
        fprintf(stderr, "covtrain: %s: write failed\n", sp);
        return 1;
    }
    return 0;
}

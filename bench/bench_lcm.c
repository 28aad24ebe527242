/* covbench lcm: env steps per second over LCM with 2 drones (3 processes:
 * covsim run and two covagent, launched by covrun) inside a private network
 * namespace, the step latency (median, 99th percentile), the protocol's
 * steps per second with 3 and 4 drones, the CPU a run costs per env step
 * (which other jobs on the machine change least) with the load average it ran
 * under, and experiment 1's wall time against covtrain and against the
 * published Python implementation. bench/lcm-profile.sh shows where the CPU
 * goes. */
#define _GNU_SOURCE
#include <sched.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <unistd.h>

#include "bench.h"
#include "cov/cli.h"

/* The published Python implementation of the paper, experiment 1, as
 * measured on this machine (the figure): 6 min 51 s wall. */
#define PYTHON_EXP1_WALL_S 411.0

static int enter_netns(void)
{
    if (getenv("COV_IN_NETNS") && !strcmp(getenv("COV_IN_NETNS"), "1"))
        return 0;
    if (unshare(CLONE_NEWNET) != 0) {
        perror("covbench lcm: unshare(CLONE_NEWNET) (needs root)");
        return -1;
    }
    if (system("ip link set lo up && ip link set lo multicast on && "
               "ip route add 224.0.0.0/4 dev lo") != 0) {
        fprintf(stderr, "covbench lcm: cannot set up loopback multicast in the namespace\n");
        return -1;
    }
    return 0;
}

static void self_dir(char *out, size_t size)
{
    ssize_t n = readlink("/proc/self/exe", out, size - 1);
    out[n > 0 ? n : 0] = '\0';
    char *slash = strrchr(out, '/');
    if (slash)
        *slash = '\0';
}

/* CPU seconds (user + system) of every process waited for so far. */
static double children_cpu_s(void)
{
    struct rusage ru;
    getrusage(RUSAGE_CHILDREN, &ru);
    return (double)ru.ru_utime.tv_sec + (double)ru.ru_stime.tv_sec +
           1e-6 * (double)(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
}

/* The 1-minute load average (the other jobs on this machine), -1 if unknown. */
static double load_avg(void)
{
    double l = -1;
    FILE *f = fopen("/proc/loadavg", "r");
    if (f) {
        if (fscanf(f, "%lf", &l) != 1)
            l = -1;
        fclose(f);
    }
    return l;
}

/* What the simulator reported of the protocol alone ("covsim: protocol: N
 * round trips in S s (R steps/s); step latency median M us, p99 P us"). */
typedef struct proto {
    double rate, median_us, p99_us;
} proto;

/* Runs cmd; returns its wall seconds and, if steps_s is not NULL, the steps
 * per second the simulator reported ("covsim: run: N steps in S s"). */
static double run_p(const char *cmd, double *steps_s, proto *pr);
static double run(const char *cmd, double *steps_s)
{
    return run_p(cmd, steps_s, NULL);
}

static double last_steps; /* the env steps the last run's simulator reported */

static double run_p(const char *cmd, double *steps_s, proto *pr)
{
    int64_t t0 = cov_bench_now_ns();
    FILE *p = popen(cmd, "r");
    if (!p)
        return -1;
    char line[512];
    double rate = -1;
    while (fgets(line, sizeof line, p)) {
        const char *k = strstr(line, "covsim: run: ");
        unsigned long long n;
        double s;
        if (k && sscanf(k, "covsim: run: %llu steps in %lf s", &n, &s) == 2 && s > 0) {
            rate = (double)n / s;
            last_steps = (double)n;
        }
        const char *q = strstr(line, "covsim: protocol: ");
        double r2, m, p99;
        if (q && pr &&
            sscanf(q, "covsim: protocol: %llu round trips in %lf s (%lf steps/s); step latency "
                      "median %lf us, p99 %lf", &n, &s, &r2, &m, &p99) == 5) {
            pr->rate = r2;
            pr->median_us = m;
            pr->p99_us = p99;
        }
    }
    int rc = pclose(p);
    double wall = (double)(cov_bench_now_ns() - t0) * 1e-9;
    if (rc != 0) {
        fprintf(stderr, "covbench lcm: '%s' failed\n", cmd);
        return -1;
    }
    if (steps_s)
        *steps_s = rate;
    return wall;
}

int cov_bench_lcm(int argc, char **argv)
{
    enum { OPT_REPEATS = 1 };
    static const cov_cli_opt opts[] = {
        {"repeats", COV_CLI_VALUE, OPT_REPEATS, "N", "runs of each kind (1 .. 50, default 5)"},
        {0},
    };
    static const cov_cli_spec spec = {
        .prog = "covbench lcm",
        .synopsis = "covbench lcm [--repeats N]",
        .about = "Env steps per second over LCM with 2 drones (covrun: 3 processes) in a\n"
                 "private network namespace (needs root), with and without the logger, and\n"
                 "experiment 1's wall time against covtrain and the published Python.\n",
        .opts = opts,
        .footer = "Exit status: 0 ok (covrun equals covtrain), 1 a run failed or differed,\n"
                  "2 bad input.\n",
    };
    cov_cli cli;
    char *v;
    long nrep = 5;
    cov_cli_init(&cli, &spec, argc, argv, NULL);
    for (int id; (id = cov_cli_next(&cli, &v)) != COV_CLI_END;) {
        switch (id) {
        case COV_CLI_EXIT:
            return cli.status;
        case COV_CLI_ARG:
            return cov_cli_error(&cli, "unexpected argument '%s'", v);
        case OPT_REPEATS:
            if (cov_cli_int(&cli, "--repeats", v, 1, 50, NULL, &nrep))
                return 2;
            break;
        }
    }
    int repeats = (int)nrep;
    if (enter_netns())
        return 1;
    char dir[1024], cmd[4096], out[] = "/tmp/covbench-lcm-XXXXXX";
    self_dir(dir, sizeof dir);
    if (!mkdtemp(out))
        return 1;
    const char *cfg = COV_SOURCE_DIR "/experiments/exp1-baseline.ini";
    double rate[50], wall[50], lrate[50], lwall[50], twall[50];
    double med[50], p99[50], r3[50], r4[50], cpu[50];
    double load0 = load_avg();
    for (int r = 0; r < repeats; r++) {
        proto pr = {-1, -1, -1}, p3 = {-1, -1, -1}, p4 = {-1, -1, -1};
        snprintf(cmd, sizeof cmd, "'%s/covrun' '%s' --out '%s/mp' --force --quiet --no-logger 2>&1",
                 dir, cfg, out);
        double cpu0 = children_cpu_s();
        wall[r] = run_p(cmd, &rate[r], &pr);
        /* the whole covrun's CPU (start-up, oracle and evaluations too) per
         * env step: what the other jobs on the machine change least */
        cpu[r] = last_steps > 0 ? (children_cpu_s() - cpu0) * 1e6 / last_steps : -1;
        med[r] = pr.median_us;
        p99[r] = pr.p99_us;
        /* 3 and 4 drones: the protocol's round trips alone (the 3-drone
         * oracle's per-start search and the evaluation are not in them) */
        snprintf(cmd, sizeof cmd, "'%s/covrun' '%s' --drones 3 --episodes 3 --set "
                 "evaluation.starts=1 --out '%s/mp3' --force --quiet --no-logger 2>&1",
                 dir, cfg, out);
        double w3 = run_p(cmd, NULL, &p3);
        snprintf(cmd, sizeof cmd, "'%s/covrun' '%s' --drones 4 --episodes 2 --set "
                 "evaluation.starts=1 --out '%s/mp4' --force --quiet --no-logger 2>&1",
                 dir, cfg, out);
        double w4 = run_p(cmd, NULL, &p4);
        r3[r] = p3.rate;
        r4[r] = p4.rate;
        if (w3 < 0 || w4 < 0 || pr.rate < 0 || p3.rate < 0 || p4.rate < 0)
            return 1;
        snprintf(cmd, sizeof cmd, "'%s/covrun' '%s' --out '%s/mpl' --force --quiet 2>&1", dir,
                 cfg, out);
        lwall[r] = run(cmd, &lrate[r]);
        snprintf(cmd, sizeof cmd, "'%s/covtrain' '%s' --out '%s/tr' --force --quiet 2>&1", dir,
                 cfg, out);
        twall[r] = run(cmd, NULL);
        if (wall[r] < 0 || lwall[r] < 0 || twall[r] < 0 || rate[r] < 0 || lrate[r] < 0)
            return 1;
    }
    snprintf(cmd, sizeof cmd, "cmp -s '%s/mp/theta.ckpt' '%s/tr/theta.ckpt' && "
             "cmp -s '%s/mpl/theta.ckpt' '%s/tr/theta.ckpt'", out, out, out, out);
    int same = system(cmd) == 0;
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", out);
    if (system(cmd) != 0)
        fprintf(stderr, "covbench lcm: could not remove %s\n", out);
    double w = cov_median(wall, (size_t)repeats);
    double lw = cov_median(lwall, (size_t)repeats);
    double tw = cov_median(twall, (size_t)repeats);
    printf("lcm_repeats: %d\n", repeats);
    printf("lcm_steps_per_s: %.0f\n", cov_median(rate, (size_t)repeats));
    printf("lcm_logged_steps_per_s: %.0f\n", cov_median(lrate, (size_t)repeats));
    printf("lcm_cpu_us_per_step: %.1f\n", cov_median(cpu, (size_t)repeats));
    printf("lcm_load_avg: %.2f %.2f (before, after)\n", load0, load_avg());
    printf("lcm_step_latency_median_us: %.0f\n", cov_median(med, (size_t)repeats));
    printf("lcm_step_latency_p99_us: %.0f\n", cov_median(p99, (size_t)repeats));
    printf("lcm_protocol_steps_per_s_n3: %.0f\n", cov_median(r3, (size_t)repeats));
    printf("lcm_protocol_steps_per_s_n4: %.0f\n", cov_median(r4, (size_t)repeats));
    printf("exp1_covrun_wall_s: %.3f\n", w);
    printf("exp1_covrun_logged_wall_s: %.3f\n", lw);
    printf("exp1_covtrain_wall_s: %.3f\n", tw);
    printf("exp1_covrun_over_covtrain: %.1f\n", w / tw);
    printf("exp1_python_wall_s: %.0f\n", PYTHON_EXP1_WALL_S);
    printf("exp1_speedup_covrun_vs_python: %.0f\n", PYTHON_EXP1_WALL_S / lw);
    printf("exp1_speedup_covtrain_vs_python: %.0f\n", PYTHON_EXP1_WALL_S / tw);
    printf("exp1_covrun_equals_covtrain: %s\n", same ? "yes" : "NO");
    return same ? 0 : 1;
}

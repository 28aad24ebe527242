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
#include <lcm/lcm.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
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

/* ---- the floor: a bare LCM round trip between two processes ---- */
#define BARE_URL "udpm://239.255.76.91:7691?ttl=0"
static void on_ping(const lcm_recv_buf_t *rb, const char *ch, void *u)
{
    (void)ch;
    lcm_publish((lcm_t *)u, "COVBENCH_PONG", rb->data, rb->data_size);
}
static void on_count(const lcm_recv_buf_t *rb, const char *ch, void *u)
{
    (void)rb;
    (void)ch;
    (*(int *)u)++;
}

/* Round trips per second of a 200-byte message: this process publishes a
 * ping, a child process answers each with a pong (what one protocol step
 * of one drone needs at least: a state out, an action back). -1 on failure. */
static double bare_round_trips(int count)
{
    const pid_t pid = fork();
    if (pid < 0)
        return -1;
    if (pid == 0) {
        lcm_t *l = lcm_create(BARE_URL);
        if (!l)
            _exit(1);
        int stop = 0;
        lcm_subscribe(l, "COVBENCH_PING", on_ping, l);
        lcm_subscribe(l, "COVBENCH_STOP", on_count, &stop);
        for (int idle = 0; !stop && idle < 10;) /* 10 s without a message: gone */
            idle = lcm_handle_timeout(l, 1000) > 0 ? 0 : idle + 1;
        lcm_destroy(l);
        _exit(0);
    }
    double rate = -1;
    lcm_t *l = lcm_create(BARE_URL);
    uint8_t msg[200];
    memset(msg, 0x5a, sizeof msg);
    int got = 0;
    if (l) {
        lcm_subscribe(l, "COVBENCH_PONG", on_count, &got);
        /* until the child answers (it may still be subscribing) */
        for (int k = 0; k < 500 && got == 0; k++) {
            lcm_publish(l, "COVBENCH_PING", msg, sizeof msg);
            lcm_handle_timeout(l, 10);
        }
        while (lcm_handle_timeout(l, 50) > 0) /* answers still in flight */
            ;
        if (got > 0) {
            const int64_t t0 = cov_bench_now_ns();
            int ok = 1;
            for (int k = 0; k < count && ok; k++) {
                const int want = got + 1;
                lcm_publish(l, "COVBENCH_PING", msg, sizeof msg);
                while (got < want && ok)
                    ok = lcm_handle_timeout(l, 1000) > 0;
            }
            if (ok)
                rate = (double)count / ((double)(cov_bench_now_ns() - t0) * 1e-9);
        }
        lcm_publish(l, "COVBENCH_STOP", msg, 1);
        lcm_destroy(l);
    }
    int st;
    if (rate < 0)
        kill(pid, SIGKILL);
    waitpid(pid, &st, 0);
    return rate;
}

/* A configuration of n drones on 32 x 32 x 4 at 45 degrees (method =
 * improved), its field one of experiments/fields, into path. */
static int write_big(const char *path, int n)
{
    FILE *f = fopen(path, "w");
    if (!f)
        return -1;
    fprintf(f, "[experiment]\nname = bench-lcm-n%d\nepisodes = 2\nseed = 1\n"
               "[world]\nsize_x = 32\nsize_y = 32\nsize_z = 4\ndrones = %d\nfov_deg = 45\n"
               "field = %s/experiments/fields/rand%d-32x32x4.csv\nmax_steps = 200\n"
               "[learning]\nmethod = improved\ngamma = 0.95\nreward = global\n"
               "[improved]\nalpha = 0.2\ntiles = 3\n[evaluation]\nevery = 2\nstarts = 1\n"
               "max_steps = 10\n", n, n, COV_SOURCE_DIR, n);
    return fclose(f) ? -1 : 0;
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
                 "experiment 1's wall time against covtrain and the published Python; the\n"
                 "protocol's steps per second with 2, 3, 4, 8 and 16 drone processes (8 and 16:\n"
                 "method = improved on 32 x 32 x 4) and, in the same run, a bare LCM round trip\n"
                 "between two processes (the floor) and the ratios to it.\n",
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
    double med[50], p99[50], r3[50], r4[50], r8[50], r16[50], bare[50], pr2[50], cpu[50];
    char big8[1200], big16[1200];
    snprintf(big8, sizeof big8, "%s/big8.ini", out);
    snprintf(big16, sizeof big16, "%s/big16.ini", out);
    if (write_big(big8, 8) || write_big(big16, 16))
        return 1;
    double load0 = cov_bench_load_avg();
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
        pr2[r] = pr.rate;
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
        /* 8 and 16 drone processes, method = improved (2 episodes each) */
        proto p8 = {-1, -1, -1}, p16 = {-1, -1, -1};
        snprintf(cmd, sizeof cmd, "'%s/covrun' '%s' --out '%s/mp8' --force --quiet --no-logger 2>&1",
                 dir, big8, out);
        double w8 = run_p(cmd, NULL, &p8);
        snprintf(cmd, sizeof cmd, "'%s/covrun' '%s' --out '%s/mp16' --force --quiet --no-logger 2>&1",
                 dir, big16, out);
        double w16 = run_p(cmd, NULL, &p16);
        r8[r] = p8.rate;
        r16[r] = p16.rate;
        bare[r] = bare_round_trips(2000);
        if (w8 < 0 || w16 < 0 || p8.rate < 0 || p16.rate < 0 || bare[r] < 0) {
            fprintf(stderr, "covbench lcm: the 8- or 16-drone run or the bare round trip failed\n");
            return 1;
        }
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
    if (cov_bench_rm_rf(out) != 0)
        fprintf(stderr, "covbench lcm: could not remove %s\n", out);
    double w = cov_median(wall, (size_t)repeats);
    double lw = cov_median(lwall, (size_t)repeats);
    double tw = cov_median(twall, (size_t)repeats);
    printf("lcm_repeats: %d\n", repeats);
    printf("lcm_steps_per_s: %.0f\n", cov_median(rate, (size_t)repeats));
    printf("lcm_logged_steps_per_s: %.0f\n", cov_median(lrate, (size_t)repeats));
    printf("lcm_cpu_us_per_step: %.1f\n", cov_median(cpu, (size_t)repeats));
    printf("lcm_load_avg: %.2f %.2f (before, after)\n", load0, cov_bench_load_avg());
    printf("lcm_step_latency_median_us: %.0f\n", cov_median(med, (size_t)repeats));
    printf("lcm_step_latency_p99_us: %.0f\n", cov_median(p99, (size_t)repeats));
    printf("lcm_protocol_steps_per_s_n3: %.0f\n", cov_median(r3, (size_t)repeats));
    printf("lcm_protocol_steps_per_s_n4: %.0f\n", cov_median(r4, (size_t)repeats));
    printf("lcm_protocol_steps_per_s_n8: %.0f\n", cov_median(r8, (size_t)repeats));
    printf("lcm_protocol_steps_per_s_n16: %.0f\n", cov_median(r16, (size_t)repeats));
    const double rb = cov_median(bare, (size_t)repeats);
    printf("lcm_bare_round_trips_per_s: %.0f\n", rb);
    printf("lcm_protocol_steps_per_s_n2: %.0f\n", cov_median(pr2, (size_t)repeats));
    printf("lcm_protocol_n2_over_bare: %.3f\n", cov_median(pr2, (size_t)repeats) / rb);
    printf("lcm_protocol_n16_over_bare: %.3f\n", cov_median(r16, (size_t)repeats) / rb);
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

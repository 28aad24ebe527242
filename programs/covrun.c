/* covrun: the launcher a user runs. Starts lcm-logger, the simulator node and
 * one agent process per drone on this host; stops every child cleanly on
 * Ctrl-C or when any child fails; writes DIR/log.lcm (the full traffic),
 * DIR/theta.ckpt and DIR/summary.txt. */
#define _GNU_SOURCE
#include <errno.h>
#include <math.h>
#include <sched.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <lcm/eventlog.h>

#include "cov/node.h"
#include "cov/runlog.h"
#include "cov/trainer.h"
#include "cov_episode_t.h"
#include "cov_eval_t.h"

#define MAX_CHILD (COV_MAX_DRONES + 2)

typedef struct child {
    pid_t pid;
    char name[32];
    int status;
    int exited;
} child;

static child kids[MAX_CHILD];
static int nkids;
static volatile sig_atomic_t stop_sig;

static void on_signal(int sig)
{
    stop_sig = sig;
}

static void usage(FILE *f)
{
    fprintf(f,
        "usage: covrun CONFIG [--seed S] [--episodes N] [--out DIR] [overrides]\n"
        "             [--lcm-url URL] [--cpu N | --no-pin] [--no-logger] [--force]\n"
        "             [--drop F] [--quiet]\n"
        "\n"
        "Runs the experiment of CONFIG as the real system: the simulator node\n"
        "(covsim run), one agent process per drone (covagent --id I) and a logger,\n"
        "talking only over LCM. Writes DIR/log.lcm (all traffic), DIR/theta.ckpt\n"
        "and DIR/summary.txt; DIR defaults to runs/NAME-TIMESTAMP.\n"
        "\n"
        "  --lcm-url URL   LCM network (default $LCM_DEFAULT_URL, else\n"
        "                  udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304:\n"
        "                  this host only)\n"
        "  --cpu N         run every child on CPU N (default 0): LCM 1.3.1 hands each\n"
        "                  packet to a receive thread in every process, and waking\n"
        "                  those across CPUs costs ~100 us per hop here, ~10 us on one\n"
        "                  (this is for one host; on drones each process has its own)\n"
        "  --no-pin        leave CPU placement to the kernel\n"
        "  --logger PROG   the recorder of DIR/log.lcm: covlog (default, next to\n"
        "                  covrun) or lcm-logger (loses messages at full speed in\n"
        "                  LCM 1.3.1: its subscription queue overflows)\n"
        "  --no-logger     do not record (no DIR/log.lcm)\n"
        "  --force         replace DIR/log.lcm and DIR/theta.ckpt if they exist\n"
        "  --drop F        test only: every process drops F of the messages it receives\n"
        "  overrides       as covtrain: --field --fov --drones --reward --set SEC.KEY=VAL\n"
        "Exit status: 0 ok, 1 a process failed, 2 bad input, 130 interrupted.\n");
}

static void self_dir(char *out, size_t size)
{
    ssize_t n = readlink("/proc/self/exe", out, size - 1);
    if (n <= 0) {
        snprintf(out, size, ".");
        return;
    }
    out[n] = '\0';
    char *slash = strrchr(out, '/');
    if (slash)
        *slash = '\0';
}

static pid_t spawn(const char *name, char *const argv[], int cpu, pid_t pgid)
{
    pid_t parent = getpid();
    pid_t pid = fork();
    if (pid < 0)
        return -1;
    if (pid == 0) {
        /* if covrun itself dies, so do its children (none is left behind) */
        prctl(PR_SET_PDEATHSIG, SIGTERM);
        if (getppid() != parent)
            _exit(1);
        /* own process group: the terminal's Ctrl-C reaches covrun, which
         * then stops the children in order */
        setpgid(0, pgid);
        signal(SIGINT, SIG_DFL);
        signal(SIGTERM, SIG_DFL);
        if (cpu >= 0) {
            cpu_set_t set;
            CPU_ZERO(&set);
            CPU_SET(cpu, &set);
            sched_setaffinity(0, sizeof set, &set);
        }
        execvp(argv[0], argv);
        fprintf(stderr, "covrun: cannot start %s (%s): %s\n", name, argv[0], strerror(errno));
        _exit(127);
    }
    setpgid(pid, pgid);
    child *k = &kids[nkids++];
    k->pid = pid;
    snprintf(k->name, sizeof k->name, "%s", name);
    return pid;
}

static child *find(pid_t pid)
{
    for (int i = 0; i < nkids; i++)
        if (kids[i].pid == pid)
            return &kids[i];
    return NULL;
}

static void reap(int block)
{
    int st;
    pid_t p;
    while ((p = waitpid(-1, &st, block ? 0 : WNOHANG)) > 0) {
        child *k = find(p);
        if (k) {
            k->exited = 1;
            k->status = st;
        }
        if (block)
            break;
    }
}

static int alive(const child *k)
{
    return k->pid > 0 && !k->exited;
}

/* SIGTERM to the given children, SIGKILL after 5 s. */
static void stop_children(int from, int to, int sig)
{
    for (int i = from; i < to; i++)
        if (alive(&kids[i]))
            kill(kids[i].pid, sig);
    for (int ms = 0; ms < 5000; ms += 10) {
        reap(0);
        int any = 0;
        for (int i = from; i < to; i++)
            any |= alive(&kids[i]);
        if (!any)
            return;
        struct timespec ts = {0, 10000000};
        nanosleep(&ts, NULL);
    }
    for (int i = from; i < to; i++) {
        if (alive(&kids[i])) {
            fprintf(stderr, "covrun: %s did not stop; killing it\n", kids[i].name);
            kill(kids[i].pid, SIGKILL);
            waitpid(kids[i].pid, &kids[i].status, 0);
            kids[i].exited = 1;
        }
    }
}

static const char *describe(const child *k, char *buf, size_t size)
{
    if (WIFEXITED(k->status))
        snprintf(buf, size, "exited with status %d", WEXITSTATUS(k->status));
    else if (WIFSIGNALED(k->status))
        snprintf(buf, size, "was killed by signal %d", WTERMSIG(k->status));
    else
        snprintf(buf, size, "stopped");
    return buf;
}

static int file_exists(const char *p)
{
    struct stat sb;
    return stat(p, &sb) == 0;
}

/* Reads the run's episode and evaluation messages back from the log. */
static int summarise(const cov_config *c, const char *log, FILE *out, double wall)
{
    cov_runlog r;
    if (cov_runlog_read(&r, c, log))
        return -1;
    const double *ratio = r.ratio;
    const char *seen = r.seen;
    int episodes = r.episodes;
    long long steps = r.steps;
    const double *eval_rate = r.eval_rate, *eval_ratio = r.eval_ratio;
    const int *eval_ep = r.eval_ep;
    int changes = c->change_episode >= 0 && c->change_episode < c->episodes;
    int hi0 = changes ? c->change_episode : c->episodes;
    fprintf(out, "experiment: %s\n", c->name);
    fprintf(out, "seed: %llu\n", (unsigned long long)c->seed);
    fprintf(out, "reward: %s\n", c->reward == COV_REWARD_SHAPED ? "shaped" : "global");
    fprintf(out, "episodes: %d\n", episodes);
    fprintf(out, "env_steps: %lld\n", steps);
    fprintf(out, "wall_s: %.3f\n", wall);
    fprintf(out, "env_steps_per_s: %.0f\n", wall > 0 ? (double)steps / wall : 0.0);
    int v[4] = {cov_convergence(ratio, 0, hi0, COV_ROLLING_WINDOW, 3.0),
                cov_convergence(ratio, 0, hi0, COV_ROLLING_WINDOW, 5.0), -1, -1};
    if (changes) {
        v[2] = cov_convergence(ratio, c->change_episode, c->episodes, COV_ROLLING_WINDOW, 3.0);
        v[3] = cov_convergence(ratio, c->change_episode, c->episodes, COV_ROLLING_WINDOW, 5.0);
        for (int k = 2; k < 4; k++)
            v[k] = v[k] >= 0 ? v[k] - c->change_episode : -1;
    }
    static const char *names[4] = {"convergence_3", "convergence_5", "reconvergence_3",
                                   "reconvergence_5"};
    for (int k = 0; k < (changes ? 4 : 2); k++) {
        if (k == 2)
            fprintf(out, "change_episode: %d\n", c->change_episode);
        if (v[k] >= 0)
            fprintf(out, "%s: %d\n", names[k], v[k]);
        else
            fprintf(out, "%s: never\n", names[k]);
    }
    for (int k = 0; k < 2; k++) {
        if (eval_ep[k] < 0)
            continue;
        fprintf(out, "greedy_success_%d: %.3f\n", eval_ep[k], eval_rate[k]);
        fprintf(out, "greedy_ratio_%d: %.3f\n", eval_ep[k], eval_ratio[k]);
    }
    if (episodes != c->episodes) {
        fprintf(stderr, "covrun: %s has %d of %d episode summaries; missing:", log, episodes,
                c->episodes);
        int shown = 0;
        for (int k = 0; k < c->episodes && shown < 12; k++) {
            if (!seen[k]) {
                fprintf(stderr, " %d", k);
                shown++;
            }
        }
        fprintf(stderr, "%s\n", shown == 12 ? " ..." : "");
    }
    cov_runlog_free(&r);
    return episodes == c->episodes ? 0 : 1;
}

int main(int argc, char **argv)
{
    static cov_overrides ov;
    static cov_config c;
    cov_error e;
    char *path = NULL, *url = NULL, *drop = NULL, *logger_bin = NULL;
    const char *out = NULL;
    int cpu = 0, logger = 1, force = 0, quiet = 0;
    /* arguments passed through to the children */
    char *pass[2 * COV_OVERRIDES_MAX + 8];
    int npass = 0;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            usage(stdout);
            return 0;
        }
        int first = i;
        int t = cov_take_override(argc, argv, &i, &ov, &e);
        if (t < 0) {
            fprintf(stderr, "covrun: %s\n", e.msg);
            return 2;
        }
        if (t > 0) {
            for (int k = first; k <= i && npass < (int)(sizeof pass / sizeof pass[0]) - 1; k++)
                pass[npass++] = argv[k];
            continue;
        }
        if (!strcmp(a, "--no-pin")) {
            cpu = -1;
        } else if (!strcmp(a, "--no-logger")) {
            logger = 0;
        } else if (!strcmp(a, "--force")) {
            force = 1;
        } else if (!strcmp(a, "--quiet")) {
            quiet = 1;
        } else if (!strcmp(a, "--out") || !strcmp(a, "--lcm-url") || !strcmp(a, "--cpu") ||
                   !strcmp(a, "--drop") || !strcmp(a, "--logger")) {
            if (i + 1 >= argc) {
                fprintf(stderr, "covrun: %s needs a value\n", a);
                return 2;
            }
            char *v = argv[++i];
            long l;
            double d;
            if (!strcmp(a, "--out")) {
                out = v;
            } else if (!strcmp(a, "--logger")) {
                logger_bin = v;
            } else if (!strcmp(a, "--lcm-url")) {
                url = v;
            } else if (!strcmp(a, "--drop")) {
                if (cov_parse_double(v, &d) || d < 0.0 || d >= 1.0) {
                    fprintf(stderr, "covrun: --drop: '%s' is not a fraction in [0, 1)\n", v);
                    return 2;
                }
                drop = v;
            } else if (cov_parse_int(v, 0, CPU_SETSIZE - 1, &l)) {
                fprintf(stderr, "covrun: --cpu: '%s' is not a CPU number\n", v);
                return 2;
            } else {
                cpu = (int)l;
            }
        } else if (a[0] == '-') {
            fprintf(stderr, "covrun: unknown option '%s' (see covrun --help)\n", a);
            return 2;
        } else if (!path) {
            path = argv[i];
        } else {
            fprintf(stderr, "covrun: unexpected argument '%s'\n", a);
            return 2;
        }
    }
    if (!path) {
        fprintf(stderr, "covrun: missing CONFIG (see covrun --help)\n");
        return 2;
    }
    if (cov_config_load(&c, path, &ov, &e)) {
        fprintf(stderr, "covrun: %s\n", e.msg);
        return 2;
    }
    /* what the simulator would refuse, before starting anything */
    for (int p = 0; p < (c.change_episode >= 0 ? 2 : 1); p++) {
        static cov_world w;
        cov_optimal o;
        if (cov_config_world(&c, p, &w, &e) || cov_optimal_init(&o, &w, &e)) {
            fprintf(stderr, "covrun: %s\n", e.msg);
            return 2;
        }
        int none = o.status == COV_ORACLE_NO_SUCCESS;
        cov_optimal_free(&o);
        if (none) {
            fprintf(stderr, "covrun: %s: phase %d: field %s cannot be covered by %d drones at "
                    "%g degrees (no success state exists)\n", c.path, p,
                    c.phase[p].field.name, c.drones, c.phase[p].fov_deg);
            return 2;
        }
    }
    char outbuf[COV_PATH_MAX];
    if (!out) {
        char stamp[32];
        time_t now = time(NULL);
        strftime(stamp, sizeof stamp, "%Y%m%dT%H%M%SZ", gmtime(&now));
        mkdir("runs", 0777);
        snprintf(outbuf, sizeof outbuf, "runs/%s-%s", c.name, stamp);
        out = outbuf;
    }
    if (mkdir(out, 0777) != 0 && errno != EEXIST) {
        fprintf(stderr, "covrun: %s: cannot create output directory: %s\n", out,
                strerror(errno));
        return 2;
    }
    char log[COV_PATH_MAX + 16], ckpt[COV_PATH_MAX + 16], sum[COV_PATH_MAX + 16];
    snprintf(log, sizeof log, "%s/log.lcm", out);
    snprintf(ckpt, sizeof ckpt, "%s/theta.ckpt", out);
    snprintf(sum, sizeof sum, "%s/summary.txt", out);
    if (!force && (file_exists(log) || file_exists(ckpt))) {
        fprintf(stderr, "covrun: %s exists: choose another --out or pass --force to replace "
                "it\n", file_exists(log) ? log : ckpt);
        return 2;
    }
    if (force) {
        remove(log);
        remove(ckpt);
    }
    remove(sum); /* a summary is only ever of the run that wrote it */
    char dir[COV_PATH_MAX], bin_sim[COV_PATH_MAX + 16], bin_agent[COV_PATH_MAX + 16];
    self_dir(dir, sizeof dir);
    snprintf(bin_sim, sizeof bin_sim, "%s/covsim", dir);
    snprintf(bin_agent, sizeof bin_agent, "%s/covagent", dir);
    char urlval[COV_PATH_MAX];
    snprintf(urlval, sizeof urlval, "%s",
             url ? url
                 : getenv("LCM_DEFAULT_URL") && *getenv("LCM_DEFAULT_URL")
                       ? getenv("LCM_DEFAULT_URL") : COV_DEFAULT_LCM_URL);

    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    sigaction(SIGHUP, &sa, NULL);

    struct timespec t0;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    pid_t pgid = 0;
    int first_node = 0;
    if (logger) {
        /* Debian's lcm-logger 1.3.1 has no short -l: only --lcm-url= */
        char lurl[COV_PATH_MAX + 16];
        snprintf(lurl, sizeof lurl, "--lcm-url=%s", urlval);
        /* covlog by default (lcm-logger 1.3.1 loses messages at this rate) */
        char covlog[COV_PATH_MAX + 16];
        snprintf(covlog, sizeof covlog, "%s/covlog", dir);
        const char *base = strrchr(logger_bin ? logger_bin : "", '/');
        base = base ? base + 1 : (logger_bin ? logger_bin : "");
        int is_lcm_logger = !strcmp(base, "lcm-logger");
        char *largv[6];
        if (is_lcm_logger) {
            char *v[] = {logger_bin, "--quiet", "-f", lurl, log, NULL};
            memcpy(largv, v, sizeof v);
        } else {
            char *v[] = {logger_bin ? logger_bin : covlog, lurl, log, NULL, NULL, NULL};
            memcpy(largv, v, sizeof v);
        }
        /* on the nodes' CPU too: measured here, 7,700 steps/s and a complete
         * log, against 6,000 with a CPU of its own and 3,100 unpinned */
        pgid = spawn("logger", largv, cpu, 0);
        if (pgid < 0) {
            fprintf(stderr, "covrun: cannot fork: %s\n", strerror(errno));
            return 1;
        }
        first_node = 1;
        /* the logger must listen before the first message */
        for (int ms = 0; ms < 3000 && !file_exists(log); ms += 10) {
            struct timespec ts = {0, 10000000};
            nanosleep(&ts, NULL);
            reap(0);
            if (kids[0].exited)
                break;
        }
        if (kids[0].exited || !file_exists(log)) {
            char b[64];
            fprintf(stderr, "covrun: the logger did not start (%s)\n",
                    kids[0].exited ? describe(&kids[0], b, sizeof b) : "no log file");
            stop_children(0, nkids, SIGINT);
            return 1;
        }
    }
    /* a run id of its own, so that another run on the same LCM network
     * cannot mix in: nodes ignore messages of other runs */
    char runid[24];
    {
        uint64_t r = 0;
        FILE *u = fopen("/dev/urandom", "rb");
        if (!u || fread(&r, sizeof r, 1, u) != 1)
            r = (uint64_t)time(NULL) * 6364136223846793005ULL ^ (uint64_t)getpid();
        if (u)
            fclose(u);
        snprintf(runid, sizeof runid, "%llu", (unsigned long long)(r >> 1 | 1));
    }
    char dropseed[COV_MAX_DRONES + 1][24];
    {
        char *sargv[2 * COV_OVERRIDES_MAX + 20];
        int k = 0;
        sargv[k++] = bin_sim;
        sargv[k++] = "run";
        sargv[k++] = path;
        for (int j = 0; j < npass; j++)
            sargv[k++] = pass[j];
        sargv[k++] = "--lcm-url";
        sargv[k++] = urlval;
        sargv[k++] = "--run-id";
        sargv[k++] = runid;
        if (quiet)
            sargv[k++] = "--quiet";
        if (drop) {
            sargv[k++] = "--drop";
            sargv[k++] = drop;
            sargv[k++] = "--drop-seed";
            snprintf(dropseed[0], sizeof dropseed[0], "%d", 1000);
            sargv[k++] = dropseed[0];
        }
        sargv[k] = NULL;
        pid_t p = spawn("covsim", sargv, cpu, pgid);
        if (p < 0) {
            fprintf(stderr, "covrun: cannot fork: %s\n", strerror(errno));
            stop_children(0, nkids, SIGINT);
            return 1;
        }
        if (!pgid)
            pgid = p;
    }
    for (int i = 0; i < c.drones; i++) {
        char *aargv[2 * COV_OVERRIDES_MAX + 24];
        char idbuf[16], name[32];
        int k = 0;
        snprintf(idbuf, sizeof idbuf, "%d", i);
        snprintf(name, sizeof name, "covagent %d", i);
        aargv[k++] = bin_agent;
        aargv[k++] = "--id";
        aargv[k++] = idbuf;
        aargv[k++] = path;
        for (int j = 0; j < npass; j++)
            aargv[k++] = pass[j];
        aargv[k++] = "--lcm-url";
        aargv[k++] = urlval;
        aargv[k++] = "--run-id";
        aargv[k++] = runid;
        if (quiet)
            aargv[k++] = "--quiet";
        if (i == 0) {
            aargv[k++] = "--ckpt";
            aargv[k++] = ckpt;
        }
        if (drop) {
            aargv[k++] = "--drop";
            aargv[k++] = drop;
            aargv[k++] = "--drop-seed";
            snprintf(dropseed[i + 1], sizeof dropseed[0], "%d", 1001 + i);
            aargv[k++] = dropseed[i + 1];
        }
        aargv[k] = NULL;
        if (spawn(name, aargv, cpu, pgid) < 0) {
            fprintf(stderr, "covrun: cannot fork: %s\n", strerror(errno));
            stop_children(first_node, nkids, SIGTERM);
            if (logger)
                stop_children(0, 1, SIGINT);
            return 1;
        }
    }

    /* wait: the simulator finishing is the end of the run */
    int rc = 0;
    child *sim = &kids[first_node];
    for (;;) {
        if (stop_sig) {
            fprintf(stderr, "\ncovrun: interrupted; stopping every process\n");
            stop_children(first_node, nkids, SIGTERM);
            rc = 130;
            break;
        }
        reap(0);
        int failed = -1;
        for (int i = 0; i < nkids; i++) {
            if (kids[i].exited && !(WIFEXITED(kids[i].status) && WEXITSTATUS(kids[i].status) == 0))
                failed = i;
        }
        if (failed >= 0) {
            char b[64];
            fprintf(stderr, "covrun: %s %s; stopping the others\n", kids[failed].name,
                    describe(&kids[failed], b, sizeof b));
            stop_children(first_node, nkids, SIGTERM);
            /* the simulator's bad-input verdict (e.g. another run on this
             * network) is the run's */
            rc = failed == first_node && WIFEXITED(kids[failed].status) &&
                         WEXITSTATUS(kids[failed].status) == 2
                     ? 2
                     : 1;
            break;
        }
        if (sim->exited) {
            /* the drones finish right after the simulator */
            int ms = 0;
            for (; ms < 10000 && !stop_sig; ms += 10) {
                reap(0);
                int any = 0;
                for (int i = first_node; i < nkids; i++)
                    any |= alive(&kids[i]);
                if (!any)
                    break;
                struct timespec ts = {0, 10000000};
                nanosleep(&ts, NULL);
            }
            for (int i = first_node; i < nkids; i++) {
                if (alive(&kids[i]) || !(WIFEXITED(kids[i].status) &&
                                         WEXITSTATUS(kids[i].status) == 0)) {
                    char b[64];
                    fprintf(stderr, "covrun: %s %s\n", kids[i].name,
                            alive(&kids[i]) ? "did not finish" : describe(&kids[i], b, sizeof b));
                    rc = 1;
                }
            }
            stop_children(first_node, nkids, SIGTERM);
            if (stop_sig && rc == 0)
                rc = 130;
            break;
        }
        struct timespec ts = {0, 20000000};
        nanosleep(&ts, NULL);
    }
    struct timespec t1;
    clock_gettime(CLOCK_MONOTONIC, &t1);
    double wall = (double)(t1.tv_sec - t0.tv_sec) + 1e-9 * (double)(t1.tv_nsec - t0.tv_nsec);
    if (logger) {
        /* let the logger write what is in flight, then close it cleanly */
        struct timespec ts = {0, 200000000};
        nanosleep(&ts, NULL);
        stop_children(0, 1, SIGINT);
    }
    if (rc == 0 && logger) {
        FILE *f = fopen(sum, "w");
        int s1 = f ? summarise(&c, log, f, wall) : -1;
        if (f)
            fclose(f);
        if (s1 != 0) {
            fprintf(stderr, "covrun: %s: the log lacks episodes (see %s)\n", log, sum);
            rc = 1;
        } else if (!quiet) {
            printf("summary of %s (%s):\n", c.name, c.path);
            summarise(&c, log, stdout, wall);
        }
    }
    if (rc == 0 || rc == 130)
        printf("covrun: %s%s%s%s\n", logger ? "log " : "", logger ? log : "",
               file_exists(ckpt) ? ", checkpoint " : "", file_exists(ckpt) ? ckpt : "");
    return rc;
}

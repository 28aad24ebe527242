/* covrun: the launcher a user runs. Starts the recorder (covlog, or
 * lcm-logger with --logger), the simulator node and one agent process per
 * drone on this host; stops every child cleanly on
 * Ctrl-C or when any child fails; writes DIR/log.lcm (the full traffic),
 * DIR/theta.ckpt and DIR/summary.txt. */
#define _GNU_SOURCE
#include <errno.h>
#include <limits.h>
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

#include "cov/cli.h"
#include "cov/key.h"
#include "cov/node.h"
#include "cov/outdir.h"
#include "cov/runlog.h"
#include "cov/trainer.h"
#include "cov_episode_t.h"
#include "cov_eval_t.h"

#define MAX_CHILD (COV_MAX_DRONES + 2)
#define MAX_ARGS (2 * COV_OVERRIDES_MAX + 32)
#define RESTART_WINDOW_S 60.0

typedef struct child {
    pid_t pid;
    char name[32];
    int status;
    int exited;
    char *argv[MAX_ARGS];    /* its own copy, to start it again */
    int cpu;
    int restarts;            /* in all */
    double restart_at[16];   /* when, the last ones (seconds of the run) */
} child;

static child kids[MAX_CHILD];
static int nkids;
static volatile sig_atomic_t stop_sig;

static void on_signal(int sig)
{
    stop_sig = sig;
}

enum { OPT_OUT = 1, OPT_CPU, OPT_NO_PIN, OPT_LOGGER, OPT_NO_LOGGER, OPT_FORCE,
       OPT_MAX_RESTARTS, OPT_RESUME, OPT_CHECKPOINT_EVERY, OPT_PIL, OPT_PIL_FIRMWARE,
       OPT_PIL_CORRUPT };
static int64_t the_run; /* this run's id: the summary keeps only its messages */

static const cov_cli_opt opts[] = {
    {"out", COV_CLI_VALUE, OPT_OUT, "DIR",
     "where log.lcm, theta.ckpt and summary.txt go\n(default runs/NAME-TIMESTAMP)"},
    {"lcm-url", COV_CLI_VALUE, COV_NODE_OPT_LCM_URL, "URL",
     "the LCM network (default $LCM_DEFAULT_URL, else\n" COV_DEFAULT_LCM_URL ":\n"
     "this host only)"},
    {"one-bus", COV_CLI_FLAG, COV_NODE_OPT_ONE_BUS, NULL,
     "every channel on the --lcm-url bus (default: COV_STATE\non its port + 1, COV_ACTION on "
     "port + 2: each process\nreceives only what it reads; lcm-spy on the URL then\nsees every "
     "message; implied by a --logger other than covlog)"},
    {"cpu", COV_CLI_VALUE, OPT_CPU, "N",
     "run every child on CPU N (default 0): LCM 1.3.1 hands\n"
     "each packet to a receive thread in every process, and\n"
     "waking those across CPUs costs ~100 us per hop here,\n"
     "~10 us on one (this is for one host; on drones each\n"
     "process has its own)"},
    {"no-pin", COV_CLI_FLAG, OPT_NO_PIN, NULL, "leave CPU placement to the kernel"},
    {"logger", COV_CLI_VALUE, OPT_LOGGER, "PROG",
     "the recorder of DIR/log.lcm: covlog (default, next to\n"
     "covrun) or lcm-logger (loses messages at full speed in\n"
     "LCM 1.3.1: its subscription queue overflows)"},
    {"no-logger", COV_CLI_FLAG, OPT_NO_LOGGER, NULL, "do not record (no DIR/log.lcm)"},
    {"force", COV_CLI_FLAG, OPT_FORCE, NULL,
     "start again in a DIR that holds a run: its files move to\nDIR/replaced-TIMESTAMP/ (nothing is deleted)"},
    {"resume", COV_CLI_VALUE, OPT_RESUME, "DIR",
     "continue the run in DIR from its checkpoint (after Ctrl-C\nor a crash); CONFIG may be "
     "left out: DIR/run.ini"},
    {"checkpoint-every", COV_CLI_VALUE, OPT_CHECKPOINT_EVERY, "N",
     "write DIR/theta.ckpt every N episodes (default 50), and\nat the last episode boundary "
     "when stopped"},
    {"max-restarts", COV_CLI_VALUE, OPT_MAX_RESTARTS, "N",
     "a process that dies is started again (it rejoins the\nrun) at most N times a "
     "minute (default 5; 0: never)"},
    {"run-id", COV_CLI_VALUE, COV_NODE_OPT_RUN_ID, "ID",
     "this run's id (default: drawn at random): every message\ncarries it, other runs' are ignored"},
    {"drop", COV_CLI_VALUE, COV_NODE_OPT_DROP, "F",
     "test only: every process drops F of the messages it\nreceives"},
    {"quiet", COV_CLI_FLAG, COV_NODE_OPT_QUIET, NULL,
     "no progress output (the closing summary is still printed)"},
    {"pil", COV_CLI_VALUE, OPT_PIL, "I",
     "processor in the loop: drone I (1 .. drones - 1) is the\n"
     "Cortex-M4F firmware under QEMU (covbridge, covpil-m4.elf);\n"
     "its figures go to DIR/target.txt (a resumed run's to\nDIR/target.N.txt)"},
    {"pil-firmware", COV_CLI_VALUE, OPT_PIL_FIRMWARE, "ELF",
     "the firmware of --pil (default covpil-m4.elf next to\ncovrun)"},
    {"pil-corrupt", COV_CLI_VALUE, OPT_PIL_CORRUPT, "P",
     "test only: flip a bit in a fraction P of the serial\nframes of --pil"},
    {"key", COV_CLI_VALUE, COV_NODE_OPT_KEY, "FILE",
     "sign every message with the key in FILE (16 bytes,\nmode 0600; default: a fresh key "
     "for this run, in a\nprivate folder, removed at the end): README,\nAuthenticated messages"},
    {0},
};

static const cov_cli_spec spec = {
    .prog = "covrun",
    .synopsis = "covrun CONFIG [--out DIR] [overrides] [--lcm-url URL] [--one-bus]\n"
                "       [--cpu N | --no-pin] [--logger PROG | --no-logger] [--force]\n"
                "       [--max-restarts N] [--run-id ID] [--drop F] [--quiet]\n"
                "       [--pil I [--pil-firmware ELF]]",
    .about = "Runs the experiment of CONFIG as the real system: the simulator node\n"
             "(covsim run), one agent process per drone (covagent --id I) and a logger\n"
             "(covlog), talking only over LCM. Writes DIR/log.lcm (all traffic),\n"
             "DIR/theta.ckpt and DIR/summary.txt. The overrides go to every process.\n",
    .opts = opts,
    .overrides = 1,
    .footer = "Exit status: 0 ok, 1 a process failed, 2 bad input, 130 interrupted.\n",
};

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

static pid_t fork_child(child *k, pid_t pgid);

static pid_t spawn(const char *name, char *const argv[], int cpu, pid_t pgid)
{
    child *k = &kids[nkids];
    memset(k, 0, sizeof *k);
    snprintf(k->name, sizeof k->name, "%s", name);
    int n = 0;
    for (; argv[n] && n + 2 < MAX_ARGS; n++) {
        k->argv[n] = strdup(argv[n]);
        if (!k->argv[n])
            return -1;
    }
    k->argv[n] = NULL;
    k->cpu = cpu;
    pid_t pid = fork_child(k, pgid);
    if (pid > 0)
        nkids++;
    return pid;
}

static pid_t fork_child(child *k, pid_t pgid)
{
    char *const *argv = k->argv;
    const char *name = k->name;
    int cpu = k->cpu;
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
    k->pid = pid;
    k->exited = 0;
    k->status = 0;
    return pid;
}

/* Starts a child that died again, as one that rejoins the run under way
 * (--rejoin; the recorder: into the next log segment). -1 once it has been
 * restarted max_per_min times within a minute. */
static int restart(child *k, pid_t pgid, double now_s, int max_per_min, int is_logger,
                   const char *seg)
{
    int recent = 0;
    int keep = (int)(sizeof k->restart_at / sizeof k->restart_at[0]);
    for (int i = 0; i < k->restarts && i < keep; i++)
        recent += now_s - k->restart_at[i] < RESTART_WINDOW_S;
    if (recent >= max_per_min)
        return -1;
    k->restart_at[k->restarts % keep] = now_s;
    k->restarts++;
    int n = 0;
    while (k->argv[n])
        n++;
    if (is_logger) {
        free(k->argv[n - 1]);
        k->argv[n - 1] = strdup(seg);
    } else if (strcmp(k->argv[n - 1], "--rejoin")) {
        k->argv[n] = strdup("--rejoin");
        k->argv[n + 1] = NULL;
    }
    return fork_child(k, pgid) > 0 ? 0 : -1;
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

/* No other run in the folder while this one lives: a second covrun --resume
 * DIR, covrun --force, covtrain --out DIR refuse at once (cov_out_lock). 0,
 * or the exit status. */
static int take_lock(const char *out, int *lock)
{
    cov_error e;
    long stale;
    if (cov_out_lock(out, "covrun", lock, &stale, &e)) {
        fprintf(stderr, "covrun: %s\n", e.msg);
        return cov_exit_of(&e);
    }
    if (stale)
        fprintf(stderr, "covrun: note: %s/.lock named process %ld, which is gone: taking the "
                "folder over\n", out, stale);
    return 0;
}

static int file_exists(const char *p)
{
    struct stat sb;
    return stat(p, &sb) == 0;
}

/* DIR/run.ini (the configuration after every override, the field files by
 * absolute path, so that `covrun --resume DIR` needs nothing else) and
 * DIR/run.id (a resumed run keeps its id). Storage errors: status 1. */
static int write_run_files(const cov_config *c, const char *ini, const char *idf, int64_t run)
{
    static cov_config abs;
    abs = *c;
    for (int p = 0; p < 2; p++) {
        char full[PATH_MAX];
        if (abs.phase[p].field.path[0] && realpath(abs.phase[p].field.path, full) &&
            strlen(full) < sizeof abs.phase[p].field.path)
            memcpy(abs.phase[p].field.path, full, strlen(full) + 1);
    }
    static char text[1 << 16];
    int n = cov_config_ini(&abs, text, sizeof text);
    const char *what = ini;
    FILE *f = n > 0 ? fopen(ini, "w") : NULL;
    int ok = f && fwrite(text, 1, (size_t)n, f) == (size_t)n;
    ok = f && !fclose(f) && ok;
    if (ok) {
        what = idf;
        f = fopen(idf, "w");
        ok = f && fprintf(f, "%lld\n", (long long)run) > 0;
        ok = f && !fclose(f) && ok;
    }
    if (!ok)
        fprintf(stderr, "covrun: %s: cannot write: %s\n", what,
                n > 0 ? strerror(errno) : "the configuration does not fit");
    return ok ? 0 : -1;
}

/* Reads the run's episode and evaluation messages back from the log, in
 * its segments (log.lcm, then log.1.lcm ... after recorder restarts; only
 * this run's, through the bounded reader of cov/runlog.h), and writes the
 * summary. 0 if every episode is there, 1 if the log lacks some (listed in
 * the summary), -1 if it cannot be read. */
/* The optima's kinds (cov_optimal_kinds), found once for the file and the
 * copy on stdout. */
typedef struct optimal_kinds {
    int done, failed, tables, exact, bounds;
} optimal_kinds;

static int summarise(const cov_config *c, const char *dir, int segments, FILE *out,
                     double wall, optimal_kinds *ok)
{
    cov_runlog r;
    if (cov_runlog_init(&r, c))
        return -1;
    char log[COV_PATH_MAX + 32];
    for (int sg = 0; sg < segments; sg++) {
        if (sg == 0)
            snprintf(log, sizeof log, "%s/log.lcm", dir);
        else
            snprintf(log, sizeof log, "%s/log.%d.lcm", dir, sg);
        long long torn = r.torn;
        /* a later segment the recorder never got to open is no error */
        if (cov_runlog_add(&r, c, log, the_run) && sg == 0) {
            cov_runlog_free(&r);
            return -1;
        }
        if (r.torn > torn && out != stdout) /* said once: for the file, not the copy */
            fprintf(stderr, "covrun: warning: %s: the last event is torn (%lld bytes after the "
                    "last complete one): cut off\n", log, r.torn - torn);
    }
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
    /* where some ratios may be against a lower bound, how many (the
     * oracle's values from the episodes' starts, as covtrain says) */
    if (!ok->done) {
        cov_error e;
        ok->done = 1;
        ok->failed = cov_optimal_kinds(c, r.start, r.start_ok, r.optimal, &ok->tables,
                                       &ok->exact, &ok->bounds, &e) != 0;
        if (ok->failed)
            fprintf(stderr, "covrun: the summary's optima: %s\n", e.msg);
    }
    if (!ok->failed)
        cov_optimal_summary(out, ok->tables, ok->exact, ok->bounds);
    cov_layout_summary(out, c);
    if (segments > 1)
        fprintf(out, "log_segments: %d\n", segments);
    /* forged, altered, replayed or another key's: what the nodes' last heartbeats counted */
    fprintf(out, "rejected_messages: %lld\n", r.rejected);
    if (episodes != c->episodes) {
        /* which episodes, as ranges */
        fprintf(out, "log_missing_episodes:");
        for (int k = 0; k < c->episodes; k++) {
            if (seen[k])
                continue;
            int e = k;
            while (e + 1 < c->episodes && !seen[e + 1])
                e++;
            if (e > k)
                fprintf(out, " %d-%d", k, e);
            else
                fprintf(out, " %d", k);
            k = e;
        }
        fprintf(out, "\n");
    }
    cov_runlog_free(&r);
    return episodes == c->episodes ? 0 : 1;
}

/* The run's key (README: Authenticated messages): --key FILE, else a fresh
 * one in a private folder, removed when covrun ends. Every child gets its
 * path (--key), never the key. NULL if it cannot be made. */
static char key_made[COV_PATH_MAX];
static void remove_key(void)
{
    cov_key_remove(key_made);
}

static const char *run_key(const char *given)
{
    cov_error e;
    if (given)
        return given;
    if (cov_key_make(key_made, sizeof key_made, &e)) {
        fprintf(stderr, "covrun: %s\n", e.msg);
        return NULL;
    }
    atexit(remove_key);
    return key_made;
}

int main(int argc, char **argv)
{
    static cov_overrides ov;
    static cov_config c;
    cov_error e;
    char *path = NULL, *url = NULL, *drop = NULL, *logger_bin = NULL, *fixed_run = NULL;
    const char *out = NULL;
    char *arg;
    int cpu = 0, logger = 1, force = 0, quiet = 0, max_restarts = 5, one_bus = 0;
    const char *resume = NULL;
    long pil = -1;
    char *pil_fw = NULL, *pil_corrupt = NULL;
    int every_given = 0;
    char every[24] = "50", runini[COV_PATH_MAX + 16], runidf[COV_PATH_MAX + 16];
    cov_node_opts scratch; /* --lcm-url and --drop are checked as the nodes check them */
    cov_node_default_opts(&scratch);
    cov_cli cli;
    cov_cli_init(&cli, &spec, argc, argv, &ov);
    for (int id; (id = cov_cli_next(&cli, &arg)) != COV_CLI_END;) {
        long l;
        switch (id) {
        case COV_CLI_EXIT:
            return cli.status;
        case COV_CLI_ARG:
            if (path)
                return cov_cli_error(&cli, "unexpected argument '%s'", arg);
            path = arg;
            break;
        case OPT_OUT:
            out = arg;
            break;
        case OPT_CPU:
            if (cov_cli_int(&cli, "--cpu", arg, 0, CPU_SETSIZE - 1, "a CPU number", &l))
                return 2;
            cpu = (int)l;
            break;
        case OPT_NO_PIN:
            cpu = -1;
            break;
        case OPT_LOGGER:
            logger_bin = arg;
            break;
        case OPT_NO_LOGGER:
            logger = 0;
            break;
        case OPT_FORCE:
            force = 1;
            break;
        case OPT_RESUME:
            resume = arg;
            break;
        case OPT_CHECKPOINT_EVERY:
            if (cov_cli_int(&cli, "--checkpoint-every", arg, 1, 100000000, "a positive count",
                            &l))
                return 2;
            snprintf(every, sizeof every, "%ld", l);
            every_given = 1;
            break;
        case OPT_PIL:
            if (cov_cli_int(&cli, "--pil", arg, 0, 100000000, "a drone id", &pil))
                return 2;
            break;
        case OPT_PIL_FIRMWARE:
            pil_fw = arg;
            break;
        case OPT_PIL_CORRUPT: {
            char *end;
            double pc = strtod(arg, &end);
            if (*arg == '\0' || *end != '\0' || !(pc >= 0.0 && pc < 1.0))
                return cov_cli_error(&cli, "--pil-corrupt: '%s' is not a fraction in [0, 1)", arg);
            pil_corrupt = arg;
            break;
        }
        case OPT_MAX_RESTARTS:
            if (cov_cli_int(&cli, "--max-restarts", arg, 0, 16, "a count", &l))
                return 2;
            max_restarts = (int)l;
            break;
        case COV_NODE_OPT_QUIET:
            quiet = 1;
            break;
        case COV_NODE_OPT_ONE_BUS:
            one_bus = 1;
            break;
        case COV_NODE_OPT_RUN_ID:
            if (cov_node_take_opt(&scratch, id, arg, &e) < 0)
                return cov_cli_error(&cli, "%s", e.msg);
            fixed_run = arg;
            break;
        case COV_NODE_OPT_KEY: /* checked now: a bad key file refuses the run (exit 2) */
            if (cov_node_take_opt(&scratch, id, arg, &e) < 0)
                return cov_cli_error(&cli, "%s", e.msg);
            break;
        case COV_NODE_OPT_LCM_URL:
        case COV_NODE_OPT_DROP:
            if (cov_node_take_opt(&scratch, id, arg, &e) < 0)
                return cov_cli_error(&cli, "%s", e.msg);
            if (id == COV_NODE_OPT_DROP)
                drop = arg;
            else
                url = arg;
            break;
        }
    }
    if (pil == 0)
        return cov_cli_error(&cli, "--pil 0: drone 0 evaluates and writes the checkpoints, so "
                             "it stays on the host; choose another drone");
    if ((pil_fw || pil_corrupt) && pil < 0)
        return cov_cli_error(&cli, "--pil-firmware and --pil-corrupt need --pil I");
    (void)every_given;
    if (resume) {
        if (out || force)
            return cov_cli_error(&cli, "--resume DIR continues in DIR: no --out, no --force");
        out = resume;
        snprintf(runini, sizeof runini, "%s/run.ini", resume);
        if (!path) /* the run's own configuration, every override in it (more may follow) */
            path = runini;
    }
    if (!path)
        return cov_cli_usage_error(&cli, "missing CONFIG");
    int ost;
    if (out && !resume && (ost = cov_cli_out_dir(&cli, "--out", out)))
        return ost;
    /* the overrides, as every child reads them */
    char *pass[2 * COV_OVERRIDES_MAX];
    int npass = 0;
    for (int k = 0; k < ov.n; k++) {
        pass[npass++] = "--set";
        pass[npass++] = ov.item[k];
    }
    if (cov_config_load(&c, path, &ov, &e)) {
        fprintf(stderr, "covrun: %s\n", e.msg);
        return 2;
    }
    cov_layout_note("covrun", &c); /* a table left out is said */
    if (pil >= c.drones) {
        fprintf(stderr, "covrun: --pil %ld: %s has %d drones (ids 0 .. %d)\n", pil, c.path,
                c.drones, c.drones - 1);
        return 2;
    }
    char fwbuf[COV_PATH_MAX + 16];
    if (pil > 0 && !pil_fw) {
        self_dir(fwbuf, sizeof fwbuf - 16);
        strcat(fwbuf, "/covpil-m4.elf");
        pil_fw = fwbuf;
    }
    if (pil > 0 && !file_exists(pil_fw)) {
        fprintf(stderr, "covrun: --pil: no firmware %s (the host build makes it when "
                "arm-none-eabi-gcc is installed: scripts/setup.sh; or give --pil-firmware ELF)\n",
                pil_fw);
        return 2;
    }
    /* what the simulator would refuse, before starting anything */
    for (int p = 0; p < (c.change_episode >= 0 ? 2 : 1); p++) {
        static cov_world w;
        int got;
        if (cov_config_world(&c, p, &w, &e) || (got = cov_optimal_coverable(&w, &e)) == -1) {
            fprintf(stderr, "covrun: %s\n", e.msg);
            return cov_exit_of(&e);
        }
        int none = got == 0;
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
        return COV_EXIT_FAILED;
    }
    char log[COV_PATH_MAX + 32], ckpt[COV_PATH_MAX + 16], sum[COV_PATH_MAX + 16];
    snprintf(log, sizeof log, "%s/log.lcm", out);
    snprintf(ckpt, sizeof ckpt, "%s/theta.ckpt", out);
    snprintf(sum, sizeof sum, "%s/summary.txt", out);
    snprintf(runini, sizeof runini, "%s/run.ini", out);
    snprintf(runidf, sizeof runidf, "%s/run.id", out);
    int lock = -1; /* the folder's (take_lock) */
    int segments = 1; /* log.lcm, log.1.lcm, ...: the recorder's files of this run */
    if (resume) {
        if (!file_exists(ckpt)) {
            fprintf(stderr, "covrun: --resume %s: no checkpoint %s (the run stopped before "
                    "its first)\n", resume, ckpt);
            return 2;
        }
        /* the checkpoint checked as the nodes will check it, before anything
         * starts or is written: a refused resume leaves no file behind */
        cov_agent a;
        cov_agent_params ap;
        cov_agent_params_from(&c, 0, &ap);
        cov_ckpt_state st;
        if (cov_agent_new(&a, &ap) != COV_AGENT_OK) {
            fprintf(stderr, "covrun: out of memory\n");
            return COV_EXIT_FAILED;
        }
        int bad = cov_ckpt_load_agent(ckpt, &c, &a, 1, &st, &e);
        cov_agent_free(&a);
        if (bad) {
            fprintf(stderr, "covrun: --resume %s: %s\n", resume, e.msg);
            return cov_exit_of(&e);
        }
        if (st.episodes_done >= c.episodes) {
            fprintf(stderr, "covrun: --resume %s: already %d episodes trained; "
                    "experiment.episodes is %d (raise it with --episodes)\n", resume,
                    st.episodes_done, c.episodes);
            return COV_EXIT_REFUSED;
        }
        /* (checked before the lock: a refused resume leaves no file behind) */
        if ((ost = take_lock(out, &lock)) != 0)
            return ost;
        /* the recorder continues in the next free segment; the old ones stay */
        if (file_exists(log)) {
            for (;; segments++) {
                snprintf(log, sizeof log, "%s/log.%d.lcm", out, segments);
                if (!file_exists(log))
                    break;
            }
            segments++;
        }
    } else if ((ost = take_lock(out, &lock)) != 0) {
        return ost;
    } else if (file_exists(log) || file_exists(ckpt)) {
        if (!force) {
            fprintf(stderr, "covrun: %s exists: choose another --out, continue it with "
                    "--resume %s, or pass --force to start again (its files are kept "
                    "aside)\n", file_exists(log) ? log : ckpt, out);
            return 2;
        }
        /* never delete a result: the previous run's files move aside */
        char aside[COV_PATH_MAX + 64];
        if (cov_out_move_aside(out, aside, sizeof aside, &e) < 0) {
            fprintf(stderr, "covrun: %s\n", e.msg);
            return 1;
        }
        fprintf(stderr, "covrun: --force: the previous run's files are now in %s\n", aside);
    }
    char dir[COV_PATH_MAX], bin_sim[COV_PATH_MAX + 16], bin_agent[COV_PATH_MAX + 16];
    self_dir(dir, sizeof dir);
    snprintf(bin_sim, sizeof bin_sim, "%s/covsim", dir);
    snprintf(bin_agent, sizeof bin_agent, "%s/covagent", dir);
    char bin_bridge[COV_PATH_MAX + 16], target_txt[COV_PATH_MAX + 32];
    snprintf(bin_bridge, sizeof bin_bridge, "%s/covbridge", dir);
    /* the target's figures of this process: target.txt, then (a resumed
     * run) target.1.txt, ...: an earlier part's figures are never replaced */
    snprintf(target_txt, sizeof target_txt, "%s/target.txt", out);
    for (int k = 1; resume && file_exists(target_txt) && k < 10000; k++)
        snprintf(target_txt, sizeof target_txt, "%s/target.%d.txt", out, k);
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

    const char *key = run_key(scratch.key_path);
    if (!key)
        return COV_EXIT_FAILED;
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
        /* a recorder other than covlog records one bus: the run then has one */
        if (logger_bin && strcmp(base, "covlog"))
            one_bus = 1;
        char *largv[8];
        if (is_lcm_logger) {
            char *v[] = {logger_bin, "--quiet", "-f", lurl, log, NULL, NULL, NULL};
            memcpy(largv, v, sizeof v);
        } else {
            char *v[] = {logger_bin ? logger_bin : covlog, lurl, log, NULL, NULL, NULL, NULL,
                         NULL};
            int k = 2;
            if (one_bus && (!logger_bin || !strcmp(base, "covlog")))
                v[k++] = "--one-bus";
            if (!logger_bin || !strcmp(base, "covlog")) { /* it records what it authenticates */
                v[k++] = "--key";
                v[k++] = (char *)(uintptr_t)key;
            }
            v[k] = log;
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
        /* the logger must listen before the first message; on a loaded
         * machine its start can take seconds (it ends the wait if it dies) */
        for (int ms = 0; ms < 30000 && !file_exists(log); ms += 10) {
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
        the_run = (int64_t)(r >> 1 | 1);
        uint64_t kept;
        FILE *f = resume && !fixed_run ? fopen(runidf, "r") : NULL;
        if (f) { /* a resumed run is the same run: its id */
            char line[32] = "";
            if (fgets(line, sizeof line, f))
                line[strcspn(line, "\n")] = '\0';
            fclose(f);
            if (cov_parse_u64(line, &kept) || kept > (uint64_t)INT64_MAX) {
                fprintf(stderr, "covrun: %s: '%s' is not a run id\n", runidf, line);
                stop_children(0, nkids, SIGINT);
                return 2;
            }
            the_run = (int64_t)kept;
            snprintf(runid, sizeof runid, "%lld", (long long)the_run);
        }
        if (fixed_run) {
            snprintf(runid, sizeof runid, "%s", fixed_run);
            the_run = scratch.run_id;
        }
        if (!resume && write_run_files(&c, runini, runidf, the_run)) {
            stop_children(0, nkids, SIGINT);
            return 1;
        }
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
        if (one_bus)
            sargv[k++] = "--one-bus";
        sargv[k++] = "--run-id";
        sargv[k++] = runid;
        sargv[k++] = "--key";
        sargv[k++] = (char *)(uintptr_t)key;
        if (resume) {
            sargv[k++] = "--resume";
            sargv[k++] = ckpt;
        }
        if (quiet)
            sargv[k++] = "--quiet";
        if (pil > 0) {
            /* a serial line is slower than LCM: a state is resent every 20 ms,
             * not every 2 ms, so that resends do not fill the line */
            sargv[k++] = "--resend-ms";
            sargv[k++] = "20";
        }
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
        aargv[k++] = i == pil ? bin_bridge : bin_agent;
        if (i == pil)
            snprintf(name, sizeof name, "covbridge %d", i);
        aargv[k++] = "--id";
        aargv[k++] = idbuf;
        aargv[k++] = path;
        for (int j = 0; j < npass; j++)
            aargv[k++] = pass[j];
        aargv[k++] = "--lcm-url";
        aargv[k++] = urlval;
        if (one_bus)
            aargv[k++] = "--one-bus";
        aargv[k++] = "--run-id";
        aargv[k++] = runid;
        aargv[k++] = "--key";
        aargv[k++] = (char *)(uintptr_t)key;
        if (quiet)
            aargv[k++] = "--quiet";
        if (i == pil) {
            aargv[k++] = "--firmware";
            aargv[k++] = pil_fw;
            aargv[k++] = "--report";
            aargv[k++] = target_txt;
            if (pil_corrupt) {
                aargv[k++] = "--serial-corrupt";
                aargv[k++] = pil_corrupt;
            }
        }
        if (i == 0) {
            aargv[k++] = "--ckpt";
            aargv[k++] = ckpt;
            aargv[k++] = "--checkpoint-every";
            aargv[k++] = every;
        }
        if (resume && i == pil) {
            /* the firmware reads no checkpoint: it boots empty and rejoins
             * with the learning state drone 0 resumed from */
            aargv[k++] = "--rejoin";
        } else if (resume) {
            aargv[k++] = "--resume";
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

    /* supervise, as an init system does: a node that dies is started again
     * and rejoins the run under way (at most max_restarts times a minute
     * each); the recorder, into a new log segment; a node that exits with
     * an error ends the run; the simulator finishing is its end */
    int rc = 0;
    child *sim = &kids[first_node];
    int logger_stopped = 0;
    for (;;) {
        if (stop_sig) {
            fprintf(stderr, "\ncovrun: interrupted; stopping every process\n");
            stop_children(first_node, nkids, SIGTERM);
            rc = 130;
            break;
        }
        reap(0);
        struct timespec tn;
        clock_gettime(CLOCK_MONOTONIC, &tn);
        double now_s = (double)(tn.tv_sec - t0.tv_sec) + 1e-9 * (double)(tn.tv_nsec - t0.tv_nsec);
        int failed = -1;
        for (int i = 0; i < nkids && failed < 0; i++) {
            child *k = &kids[i];
            char b[64];
            int clean = WIFEXITED(k->status) && WEXITSTATUS(k->status) == 0;
            if (!k->exited || (clean && !(logger && i == 0)))
                continue;
            if (logger && i == 0 && WIFSIGNALED(k->status)) {
                /* killed: started again into the next segment (a recorder that
                 * exits by itself has failed, e.g. a full disk: the run stops) */
                char seg[COV_PATH_MAX + 32];
                snprintf(seg, sizeof seg, "%s/log.%d.lcm", out, segments);
                fprintf(stderr, "covrun: the recorder %s; restarting it into %s (the log has "
                        "a gap from here)\n", describe(k, b, sizeof b), seg);
                if (restart(k, pgid, now_s, max_restarts, 1, seg) == 0) {
                    segments++;
                    continue;
                }
            } else if (WIFSIGNALED(k->status)) {
                describe(k, b, sizeof b);
                if (restart(k, pgid, now_s, max_restarts, 0, NULL) == 0) {
                    fprintf(stderr, "covrun: %s %s; restarting it (it rejoins the run)\n",
                            k->name, b);
                    continue;
                }
                fprintf(stderr, "covrun: %s %s, with no restart left (--max-restarts %d "
                        "a minute); giving up\n", k->name, b, max_restarts);
                failed = i;
                break;
            }
            fprintf(stderr, "covrun: %s %s; stopping the others\n", k->name,
                    describe(k, b, sizeof b));
            failed = i;
        }
        if (failed >= 0) {
            stop_children(first_node, nkids, SIGTERM);
            /* a node's bad-input verdict (e.g. another run on this network)
             * is the run's */
            rc = WIFEXITED(kids[failed].status) && WEXITSTATUS(kids[failed].status) == 2 ? 2 : 1;
            break;
        }
        {   /* the output folder deleted or moved: the run cannot be kept */
            struct stat sb;
            char dot[COV_PATH_MAX + 8];
            snprintf(dot, sizeof dot, "%s/.", out);
            if (stat(dot, &sb) != 0) {
                fprintf(stderr, "covrun: %s: the output directory was deleted or moved (%s); "
                        "stopping the run\n", out, strerror(errno));
                stop_children(first_node, nkids, SIGTERM);
                rc = 1;
                break;
            }
        }
        if (logger && alive(&kids[0])) {
            /* a recorder that is stopped falls behind: say so while it lasts */
            char st[64], pathbuf[64];
            snprintf(pathbuf, sizeof pathbuf, "/proc/%d/stat", (int)kids[0].pid);
            FILE *f = fopen(pathbuf, "r");
            char state = '?';
            if (f && fgets(st, sizeof st, f)) {
                char *rp = strrchr(st, ')');
                if (rp && rp[1] == ' ')
                    state = rp[2];
            }
            if (f)
                fclose(f);
            int stopped = state == 'T' || state == 't';
            if (stopped && !logger_stopped)
                fprintf(stderr, "covrun: warning: the recorder is stopped: the log lacks what "
                        "is published meanwhile\n");
            else if (!stopped && logger_stopped)
                fprintf(stderr, "covrun: the recorder runs again\n");
            logger_stopped = stopped;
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
        const int was_alive = alive(&kids[0]);
        stop_children(0, 1, SIGINT);
        /* a recorder that died at the end (or does not stop cleanly) may have
         * lost what came last (the final theta): the run's error */
        const int clean = WIFEXITED(kids[0].status) && WEXITSTATUS(kids[0].status) == 0;
        if (rc == 0 && (!was_alive || !clean)) {
            char b[64];
            fprintf(stderr, "covrun: the recorder %s at the end of the run: %s may lack its "
                    "last messages (the final theta)\n", describe(&kids[0], b, sizeof b), log);
            rc = COV_EXIT_FAILED;
        }
    }
    if (rc == 0 && logger) {
        FILE *f = fopen(sum, "w");
        optimal_kinds kinds = {0, 0, 0, 0, 0};
        int s1 = f ? summarise(&c, out, segments, f, wall, &kinds) : -1;
        if (f && fclose(f))
            s1 = -1;
        if (s1 < 0) {
            fprintf(stderr, "covrun: %s: cannot read the log or write the summary\n", sum);
            rc = 1;
        } else {
            if (s1 > 0)
                fprintf(stderr, "covrun: warning: the log lacks episodes (the recorder was "
                        "down or stopped): log_missing_episodes in %s\n", sum);
            printf("summary of %s (%s):\n", c.name, c.path);
            summarise(&c, out, segments, stdout, wall, &kinds);
        }
    }
    if (rc == 0 && pil > 0) {
        /* the target's figures, as its bridge wrote them */
        FILE *f = fopen(target_txt, "r");
        char line[512];
        if (f) {
            printf("target figures (%s):\n", target_txt);
            while (fgets(line, sizeof line, f))
                fputs(line, stdout);
            fclose(f);
        } else {
            fprintf(stderr, "covrun: warning: no target figures (%s)\n", target_txt);
        }
    }
    int has_ckpt = file_exists(ckpt);
    if ((rc == 0 || rc == 130) && (logger || has_ckpt))
        printf("covrun: %s%s%s%s%s\n", logger ? "log " : "", logger ? log : "",
               logger && has_ckpt ? ", " : "", has_ckpt ? "checkpoint " : "",
               has_ckpt ? ckpt : "");
    cov_out_unlock(lock); /* every child has ended: the folder is free */
    return rc;
}

/* The children, supervised as an init system does: a node that dies is
 * started again and rejoins the run under way (at most --max-restarts times
 * a minute each); the recorder, into a new log segment; a node that exits
 * with an error ends the run; the simulator finishing is its end. */
#define _GNU_SOURCE
#include <errno.h>
#include <sched.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "covrun.h"

#define RESTART_WINDOW_S 60.0

covrun_kids covrun_children;
#define kids covrun_children.k
#define nkids covrun_children.n

double covrun_clock(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static void pause_ms(int ms)
{
    struct timespec ts = {ms / 1000, (long)(ms % 1000) * 1000000L};
    nanosleep(&ts, NULL);
}

static pid_t fork_child(covrun_child *k)
{
    char *const *argv = k->argv;
    const char *name = k->name;
    int cpu = k->cpu;
    pid_t pgid = covrun_children.pgid;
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
        signal(SIGHUP, SIG_DFL);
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

pid_t covrun_spawn(const char *name, char *const argv[], int cpu)
{
    covrun_child *k = &kids[nkids];
    memset(k, 0, sizeof *k);
    snprintf(k->name, sizeof k->name, "%s", name);
    int n = 0;
    for (; argv[n] && n + 2 < COVRUN_MAX_ARGS; n++) {
        k->argv[n] = strdup(argv[n]);
        if (!k->argv[n])
            return -1;
    }
    k->argv[n] = NULL;
    k->cpu = cpu;
    pid_t pid = fork_child(k);
    if (pid > 0) {
        nkids++;
        if (!covrun_children.pgid)
            covrun_children.pgid = pid;
    }
    return pid;
}

/* Starts a child that died again, as one that rejoins the run under way
 * (--rejoin; the recorder: into the next log segment). -1 once it has been
 * restarted max_per_min times within a minute. */
static int restart(covrun_child *k, double now_s, int max_per_min, int is_logger,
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
    return fork_child(k) > 0 ? 0 : -1;
}

static covrun_child *find(pid_t pid)
{
    for (int i = 0; i < nkids; i++)
        if (kids[i].pid == pid)
            return &kids[i];
    return NULL;
}

void covrun_reap(int block)
{
    int st;
    pid_t p;
    while ((p = waitpid(-1, &st, block ? 0 : WNOHANG)) > 0) {
        covrun_child *k = find(p);
        if (k) {
            k->exited = 1;
            k->status = st;
        }
        if (block)
            break;
    }
}

int covrun_alive(const covrun_child *k)
{
    return k->pid > 0 && !k->exited;
}

void covrun_stop_children(int from, int to, int sig)
{
    for (int i = from; i < to; i++)
        if (covrun_alive(&kids[i]))
            kill(kids[i].pid, sig);
    for (int ms = 0; ms < 5000; ms += 10) {
        covrun_reap(0);
        int any = 0;
        for (int i = from; i < to; i++)
            any |= covrun_alive(&kids[i]);
        if (!any)
            return;
        pause_ms(10);
    }
    for (int i = from; i < to; i++) {
        if (covrun_alive(&kids[i])) {
            fprintf(stderr, "covrun: %s did not stop; killing it\n", kids[i].name);
            kill(kids[i].pid, SIGKILL);
            waitpid(kids[i].pid, &kids[i].status, 0);
            kids[i].exited = 1;
        }
    }
}

const char *covrun_describe(const covrun_child *k, char *buf, size_t size)
{
    if (WIFEXITED(k->status))
        snprintf(buf, size, "exited with status %d", WEXITSTATUS(k->status));
    else if (WIFSIGNALED(k->status))
        snprintf(buf, size, "was killed by signal %d", WTERMSIG(k->status));
    else
        snprintf(buf, size, "stopped");
    return buf;
}

/* The children that died since the last look, restarted or not: the index
 * of the one that ends the run, or -1. */
static int look_at_deaths(covrun *r, double now_s)
{
    const int logger = r->o.logger;
    for (int i = 0; i < nkids; i++) {
        covrun_child *k = &kids[i];
        char b[64];
        int clean = WIFEXITED(k->status) && WEXITSTATUS(k->status) == 0;
        if (!k->exited || (clean && !(logger && i == 0)))
            continue;
        if (logger && i == 0 && WIFSIGNALED(k->status)) {
            /* killed: started again into the next segment (a recorder that
             * exits by itself has failed, e.g. a full disk: the run stops) */
            char seg[COV_PATH_MAX + 32];
            snprintf(seg, sizeof seg, "%s/log.%d.lcm", r->o.out, r->segments);
            fprintf(stderr, "covrun: the recorder %s; restarting it into %s (the log has "
                    "a gap from here)\n", covrun_describe(k, b, sizeof b), seg);
            if (restart(k, now_s, r->o.max_restarts, 1, seg) == 0) {
                r->segments++;
                continue;
            }
        } else if (WIFSIGNALED(k->status)) {
            covrun_describe(k, b, sizeof b);
            if (restart(k, now_s, r->o.max_restarts, 0, NULL) == 0) {
                fprintf(stderr, "covrun: %s %s; restarting it (it rejoins the run)\n",
                        k->name, b);
                continue;
            }
            fprintf(stderr, "covrun: %s %s, with no restart left (--max-restarts %d "
                    "a minute); giving up\n", k->name, b, r->o.max_restarts);
            return i;
        }
        fprintf(stderr, "covrun: %s %s; stopping the others\n", k->name,
                covrun_describe(k, b, sizeof b));
        return i;
    }
    return -1;
}

/* 1 if process pid is stopped (SIGSTOP, a debugger) */
static int is_stopped(pid_t pid)
{
    char st[64], pathbuf[64];
    snprintf(pathbuf, sizeof pathbuf, "/proc/%d/stat", (int)pid);
    FILE *f = fopen(pathbuf, "r");
    char state = '?';
    if (f && fgets(st, sizeof st, f)) {
        char *rp = strrchr(st, ')');
        if (rp && rp[1] == ' ')
            state = rp[2];
    }
    if (f)
        fclose(f);
    return state == 'T' || state == 't';
}

/* A recorder that is stopped falls behind: said while it lasts. */
static void watch_recorder(int *was_stopped)
{
    int stopped = is_stopped(kids[0].pid);
    if (stopped && !*was_stopped)
        fprintf(stderr, "covrun: warning: the recorder is stopped: the log lacks what "
                "is published meanwhile\n");
    else if (!stopped && *was_stopped)
        fprintf(stderr, "covrun: the recorder runs again\n");
    *was_stopped = stopped;
}

/* The simulator has ended: the drones finish right after it. */
static int finish(void)
{
    const int first_node = covrun_children.first_node;
    int rc = 0;
    for (int ms = 0; ms < 10000 && !cov_node_stop; ms += 10) {
        covrun_reap(0);
        int any = 0;
        for (int i = first_node; i < nkids; i++)
            any |= covrun_alive(&kids[i]);
        if (!any)
            break;
        pause_ms(10);
    }
    for (int i = first_node; i < nkids; i++) {
        if (covrun_alive(&kids[i]) || !(WIFEXITED(kids[i].status) &&
                                        WEXITSTATUS(kids[i].status) == 0)) {
            char b[64];
            fprintf(stderr, "covrun: %s %s\n", kids[i].name,
                    covrun_alive(&kids[i]) ? "did not finish"
                                           : covrun_describe(&kids[i], b, sizeof b));
            rc = 1;
        }
    }
    covrun_stop_children(first_node, nkids, SIGTERM);
    if (cov_node_stop && rc == 0)
        rc = 130;
    return rc;
}

int covrun_supervise(covrun *r)
{
    const int first_node = covrun_children.first_node;
    covrun_child *sim = &kids[first_node];
    int logger_stopped = 0;
    for (;;) {
        if (cov_node_stop) {
            fprintf(stderr, "\ncovrun: interrupted; stopping every process\n");
            covrun_stop_children(first_node, nkids, SIGTERM);
            return 130;
        }
        covrun_reap(0);
        int failed = look_at_deaths(r, covrun_clock() - covrun_children.t0);
        if (failed >= 0) {
            covrun_stop_children(first_node, nkids, SIGTERM);
            /* a node's bad-input verdict (e.g. another run on this network)
             * is the run's */
            return WIFEXITED(kids[failed].status) && WEXITSTATUS(kids[failed].status) == 2
                       ? 2 : 1;
        }
        {   /* the output folder deleted or moved: the run cannot be kept */
            struct stat sb;
            char dot[COV_PATH_MAX + 8];
            snprintf(dot, sizeof dot, "%s/.", r->o.out);
            if (stat(dot, &sb) != 0) {
                fprintf(stderr, "covrun: %s: the output directory was deleted or moved (%s); "
                        "stopping the run\n", r->o.out, strerror(errno));
                covrun_stop_children(first_node, nkids, SIGTERM);
                return 1;
            }
        }
        if (r->o.logger && covrun_alive(&kids[0]))
            watch_recorder(&logger_stopped);
        if (sim->exited)
            return finish();
        pause_ms(20);
    }
}

int covrun_stop_recorder(covrun *r, int rc)
{
    if (!r->o.logger)
        return rc;
    /* let the logger write what is in flight, then close it cleanly */
    pause_ms(200);
    const int was_alive = covrun_alive(&kids[0]);
    /* a stopped recorder cannot close its log: not waited for */
    covrun_stop_children(0, 1, was_alive && is_stopped(kids[0].pid) ? SIGKILL : SIGINT);
    /* a recorder that died at the end (or does not stop cleanly) may have
     * lost what came last (the final theta): the run's error */
    const int clean = WIFEXITED(kids[0].status) && WEXITSTATUS(kids[0].status) == 0;
    if (rc == 0 && (!was_alive || !clean)) {
        char b[64];
        fprintf(stderr, "covrun: the recorder %s at the end of the run: %s may lack its "
                "last messages (the final theta)\n", covrun_describe(&kids[0], b, sizeof b),
                r->log);
        rc = COV_EXIT_FAILED;
    }
    return rc;
}

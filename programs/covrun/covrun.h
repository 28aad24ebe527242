/* covrun's rooms (private to the program):
 *   main.c        the order of a run: options, configuration, folder,
 *                 children, supervision, summary
 *   options.c     the command line
 *   runfiles.c    the run folder: its files, its lock, the resume's
 *                 checks, the run id
 *   launch.c      the children's command lines (recorder, simulator,
 *                 drones)
 *   pil.c         processor in the loop: the firmware, the bridge's
 *                 options, the target's figures
 *   supervisor.c  the children: started, watched, restarted, stopped
 *   summary.c     DIR/summary.txt from the run's log
 *   journal.c     DIR/episodes.lcm, the simulator's journal of the episode
 *                 summaries: what a resumed run publishes again */
#ifndef COVRUN_H
#define COVRUN_H

#include <stdint.h>
#include <stdio.h>
#include <sys/types.h>

#include "cov/cli.h"
#include "cov/config.h"
#include "cov/node.h"

#define COVRUN_MAX_CHILD (COV_MAX_DRONES + 2)
#define COVRUN_MAX_ARGS (2 * COV_OVERRIDES_MAX + 32)

/* The command line, checked (options.c). */
typedef struct covrun_opts {
    cov_overrides ov;
    char *path;              /* CONFIG (a resumed run: DIR/run.ini if none) */
    const char *out;         /* --out DIR, or --resume DIR; NULL: runs/NAME-TIMESTAMP */
    char *resume;            /* --resume DIR */
    char *logger_bin;        /* --logger PROG (NULL: covlog) */
    char *fixed_run;         /* --run-id ID as given */
    char *drop;              /* --drop F as given */
    char *pil_fw, *pil_corrupt;
    long pil;                /* --pil I, or -1 */
    int cpu;                 /* -1: --no-pin */
    int logger, force, quiet, max_restarts, one_bus;
    char every[24];          /* --checkpoint-every */
    cov_node_opts node;      /* --lcm-url, --run-id, --drop as the nodes read them */
} covrun_opts;

/* Reads the command line into o. -1 to run, else the exit status (--help,
 * --version: 0; a usage error: 2, said). */
int covrun_options(covrun_opts *o, int argc, char **argv);

/* One run of covrun: what the rooms share. */
typedef struct covrun {
    covrun_opts o;
    cov_config c;
    cov_agent_layout layout;            /* method = improved: its tables (cov_layout_of) */
    char self[COV_PATH_MAX];            /* covrun's own folder: its siblings */
    char outbuf[COV_PATH_MAX];
    char log[COV_PATH_MAX + 32];        /* the recorder's current segment */
    char ckpt[COV_PATH_MAX + 16], sum[COV_PATH_MAX + 16];
    char runini[COV_PATH_MAX + 16], runidf[COV_PATH_MAX + 16];
    char journal[COV_PATH_MAX + 16];    /* DIR/episodes.lcm */
    int resume_done;                    /* --resume: the checkpoint's episodes done */
    char target_txt[COV_PATH_MAX + 32]; /* --pil: the bridge's figures */
    char fwbuf[COV_PATH_MAX + 16];
    char url[COV_PATH_MAX];             /* the run's LCM URL */
    char runid[24];
    int64_t the_run;                    /* the summary keeps only its messages */
    char *pass[2 * COV_OVERRIDES_MAX];  /* the overrides, as every child reads them */
    int npass;
    int lock;                           /* the folder's (covrun_take_lock), or -1 */
    int segments;                       /* log.lcm, log.1.lcm, ...: the recorder's files */
    const char *key;                    /* the run's key file (covrun_run_key) */
} covrun;

/* runfiles.c */
int covrun_file_exists(const char *p);
/* The output folder made, its files named, and (a new run) taken or (a
 * resumed one) checked: the checkpoint readable and for this
 * configuration, then the lock, the recorder's next segment. 0, or the
 * exit status (said). */
int covrun_prepare_dir(covrun *r);
/* The run id: drawn, the resumed run's own (DIR/run.id) or --run-id;
 * a new run's DIR/run.ini and DIR/run.id written. 0, or the exit status. */
int covrun_run_id(covrun *r);
void covrun_unlock(covrun *r);
/* The run's key (README: Authenticated messages): --key FILE, else a fresh
 * one in a private folder, removed when covrun ends; every child gets its
 * path (--key), never the key. 0, or the exit status (said). */
int covrun_run_key(covrun *r);

/* launch.c: starts the recorder (and waits until it listens), then the
 * simulator and every drone. 0, or the exit status (the started children
 * stopped again). */
void covrun_self_dir(char *out, size_t size);
int covrun_start_recorder(covrun *r);
int covrun_start_nodes(covrun *r);

/* pil.c */
/* --pil's firmware: the default next to covrun, and that it exists. 0, or
 * the exit status (said). */
int covrun_pil_firmware(covrun *r);
/* DIR/target.txt, a resumed run's DIR/target.N.txt (an earlier part's
 * figures are never replaced). */
void covrun_pil_report_path(covrun *r);
/* The bridge's own options on drone id's command line, from argv[k];
 * returns the new k. */
int covrun_pil_args(covrun *r, int id, char **argv, int k);
/* The target's figures on stdout, as the bridge wrote them. */
void covrun_pil_print_figures(const covrun *r);

/* supervisor.c */
typedef struct covrun_child {
    pid_t pid;
    char name[32];
    int status;
    int exited;
    char *argv[COVRUN_MAX_ARGS]; /* its own copy, to start it again */
    int cpu;
    int restarts;                /* in all */
    double restart_at[16];       /* when, the last ones (seconds of the run) */
} covrun_child;

/* The children: the recorder first (when there is one), the simulator,
 * the drones. */
typedef struct covrun_kids {
    covrun_child k[COVRUN_MAX_CHILD];
    int n;
    pid_t pgid;                  /* their process group (the first child's) */
    int first_node;              /* 1 with a recorder, else 0 */
    double t0;                   /* the run's start (monotonic seconds) */
} covrun_kids;
extern covrun_kids covrun_children;

double covrun_clock(void);
/* Starts a child (in the children's process group, on cpu unless -1); its
 * pid, or -1. */
pid_t covrun_spawn(const char *name, char *const argv[], int cpu);
void covrun_reap(int block);
int covrun_alive(const covrun_child *k);
/* sig to children from .. to - 1, SIGKILL after 5 s. */
void covrun_stop_children(int from, int to, int sig);
const char *covrun_describe(const covrun_child *k, char *buf, size_t size);
/* Watches the run until the simulator ends, a child fails or a signal
 * stops it; restarts what dies. The run's exit status so far. */
int covrun_supervise(covrun *r);
/* Stops the recorder after what is in flight; rc, or 1 if the recorder
 * died or did not stop cleanly at the end. */
int covrun_stop_recorder(covrun *r, int rc);

/* journal.c: a resumed run's missing episode summaries (those before the
 * checkpoint that no earlier segment holds) published again from the
 * journal, once the recorder listens. 0, or -1 (said). */
int covrun_republish(covrun *r);

/* summary.c: DIR/summary.txt and its copy on stdout. rc, or 1 if the log
 * cannot be read or the summary cannot be written. */
int covrun_summary(covrun *r, double wall, int rc);

#endif

/* The run folder: DIR/log.lcm (and its later segments), DIR/theta.ckpt,
 * DIR/summary.txt, DIR/run.ini, DIR/run.id, its lock; the resume's checks. */
#define _GNU_SOURCE
#include <errno.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "cov/key.h"
#include "cov/outdir.h"
#include "cov/trainer.h"
#include "covrun.h"

int covrun_file_exists(const char *p)
{
    struct stat sb;
    return stat(p, &sb) == 0;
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

void covrun_unlock(covrun *r)
{
    cov_out_unlock(r->lock); /* every child has ended: the folder is free */
    r->lock = -1;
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
        if (abs.phase[p].field.path[0] && !abs.phase[p].random &&
            realpath(abs.phase[p].field.path, full) &&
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

/* The checkpoint checked as the nodes will check it, before anything
 * starts or is written: a refused resume leaves no file behind. */
static int check_resume(covrun *r)
{
    const cov_config *c = &r->c;
    const char *resume = r->o.resume;
    cov_error e;
    if (!covrun_file_exists(r->ckpt)) {
        fprintf(stderr, "covrun: --resume %s: no checkpoint %s (the run stopped before "
                "its first)\n", resume, r->ckpt);
        return 2;
    }
    cov_agent a;
    cov_agent_params ap;
    cov_agent_params_from(c, 0, &ap);
    cov_ckpt_state st;
    if (cov_agent_new(&a, &ap) != COV_AGENT_OK) {
        fprintf(stderr, "covrun: out of memory\n");
        return COV_EXIT_FAILED;
    }
    int bad = cov_ckpt_load_agent(r->ckpt, c, &a, 1, &st, &e);
    cov_agent_free(&a);
    if (bad) {
        fprintf(stderr, "covrun: --resume %s: %s\n", resume, e.msg);
        return cov_exit_of(&e);
    }
    r->resume_done = st.episodes_done;
    if (st.episodes_done >= c->episodes) {
        fprintf(stderr, "covrun: --resume %s: already %d episodes trained; "
                "experiment.episodes is %d (raise it with --episodes)\n", resume,
                st.episodes_done, c->episodes);
        return COV_EXIT_REFUSED;
    }
    return 0;
}

int covrun_prepare_dir(covrun *r)
{
    const char *out = r->o.out;
    cov_error e;
    int ost;
    if (!out) {
        char stamp[32];
        time_t now = time(NULL);
        strftime(stamp, sizeof stamp, "%Y%m%dT%H%M%SZ", gmtime(&now));
        mkdir("runs", 0777);
        snprintf(r->outbuf, sizeof r->outbuf, "runs/%s-%s", r->c.name, stamp);
        out = r->o.out = r->outbuf;
    }
    if (mkdir(out, 0777) != 0 && errno != EEXIST) {
        fprintf(stderr, "covrun: %s: cannot create output directory: %s\n", out,
                strerror(errno));
        return COV_EXIT_FAILED;
    }
    snprintf(r->log, sizeof r->log, "%s/log.lcm", out);
    snprintf(r->ckpt, sizeof r->ckpt, "%s/theta.ckpt", out);
    snprintf(r->sum, sizeof r->sum, "%s/summary.txt", out);
    snprintf(r->runini, sizeof r->runini, "%s/run.ini", out);
    snprintf(r->runidf, sizeof r->runidf, "%s/run.id", out);
    snprintf(r->journal, sizeof r->journal, "%s/episodes.lcm", out);
    r->lock = -1;
    r->segments = 1;
    if (r->o.resume) {
        if ((ost = check_resume(r)) != 0)
            return ost;
        /* (checked before the lock: a refused resume leaves no file behind) */
        if ((ost = take_lock(out, &r->lock)) != 0)
            return ost;
        /* the recorder continues in the next free segment; the old ones stay */
        if (covrun_file_exists(r->log)) {
            for (;; r->segments++) {
                snprintf(r->log, sizeof r->log, "%s/log.%d.lcm", out, r->segments);
                if (!covrun_file_exists(r->log))
                    break;
            }
            r->segments++;
        }
    } else if ((ost = take_lock(out, &r->lock)) != 0) {
        return ost;
    } else if (covrun_file_exists(r->log) || covrun_file_exists(r->ckpt)) {
        if (!r->o.force) {
            fprintf(stderr, "covrun: %s exists: choose another --out, continue it with "
                    "--resume %s, or pass --force to start again (its files are kept "
                    "aside)\n", covrun_file_exists(r->log) ? r->log : r->ckpt, out);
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
    return 0;
}

/* A run id of its own, so that another run on the same LCM network cannot
 * mix in: nodes ignore messages of other runs. */
int covrun_run_id(covrun *r)
{
    uint64_t v = 0;
    FILE *u = fopen("/dev/urandom", "rb");
    if (!u || fread(&v, sizeof v, 1, u) != 1)
        v = (uint64_t)time(NULL) * 6364136223846793005ULL ^ (uint64_t)getpid();
    if (u)
        fclose(u);
    snprintf(r->runid, sizeof r->runid, "%llu", (unsigned long long)(v >> 1 | 1));
    r->the_run = (int64_t)(v >> 1 | 1);
    uint64_t kept;
    FILE *f = r->o.resume && !r->o.fixed_run ? fopen(r->runidf, "r") : NULL;
    if (f) { /* a resumed run is the same run: its id */
        char line[32] = "";
        if (fgets(line, sizeof line, f))
            line[strcspn(line, "\n")] = '\0';
        fclose(f);
        if (cov_parse_u64(line, &kept) || kept > (uint64_t)INT64_MAX) {
            fprintf(stderr, "covrun: %s: '%s' is not a run id\n", r->runidf, line);
            return 2;
        }
        r->the_run = (int64_t)kept;
        snprintf(r->runid, sizeof r->runid, "%lld", (long long)r->the_run);
    }
    if (r->o.fixed_run) {
        snprintf(r->runid, sizeof r->runid, "%s", r->o.fixed_run);
        r->the_run = r->o.node.run_id;
    }
    if (!r->o.resume && write_run_files(&r->c, r->runini, r->runidf, r->the_run))
        return 1;
    return 0;
}

static char key_made[COV_PATH_MAX];
static void remove_key(void)
{
    cov_key_remove(key_made);
}

int covrun_run_key(covrun *r)
{
    cov_error e;
    if (r->o.node.key_path) {
        r->key = r->o.node.key_path;
        return 0;
    }
    if (cov_key_make(key_made, sizeof key_made, &e)) {
        fprintf(stderr, "covrun: %s\n", e.msg);
        return COV_EXIT_FAILED;
    }
    atexit(remove_key);
    r->key = key_made;
    return 0;
}

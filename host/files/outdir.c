/* A run's output folder: a run started again with --force never deletes the
 * previous run's files, it moves them aside. */
#define _DEFAULT_SOURCE
#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "cov/outdir.h"

static int exists(const char *p)
{
    struct stat sb;
    return stat(p, &sb) == 0;
}

int cov_out_move_aside(const char *dir, char *aside, size_t size, cov_error *e)
{
    static const char *const files[] = {"log.lcm", "eval.lcm", "theta.ckpt", "summary.txt",
                                        "run.ini", "run.id", "target.txt", "episodes.lcm"};
    const int nfiles = (int)(sizeof files / sizeof files[0]);
    char stamp[32];
    time_t now = time(NULL);
    strftime(stamp, sizeof stamp, "%Y%m%dT%H%M%SZ", gmtime(&now));
    snprintf(aside, size, "%s/replaced-%s", dir, stamp);
    for (int k = 2; exists(aside); k++) /* two in one second */
        snprintf(aside, size, "%s/replaced-%s-%d", dir, stamp, k);
    if (mkdir(aside, 0777) != 0) {
        cov_error_storage(e, "%s: cannot create: %s", aside, strerror(errno));
        return -1;
    }
    int moved = 0;
    for (int k = 0; k < nfiles + COV_OUT_SEGMENTS_MAX; k++) {
        char name[32], from[COV_PATH_MAX + 64], to[COV_PATH_MAX + 128];
        if (k < nfiles)
            snprintf(name, sizeof name, "%s", files[k]);
        else
            snprintf(name, sizeof name, "log.%d.lcm", k - nfiles + 1);
        snprintf(from, sizeof from, "%s/%s", dir, name);
        snprintf(to, sizeof to, "%s/%s", aside, name);
        if (!exists(from))
            continue;
        if (rename(from, to) != 0) {
            cov_error_storage(e, "cannot move %s aside to %s: %s", from, to, strerror(errno));
            return -1;
        }
        moved++;
    }
    return moved;
}

/* The holder a lock file names: "PROG PID" (as written below). */
static void holder(int fd, char *prog, size_t size, long *pid)
{
    char buf[128] = "";
    ssize_t n = pread(fd, buf, sizeof buf - 1, 0);
    buf[n > 0 ? n : 0] = '\0';
    *pid = 0;
    prog[0] = '\0';
    char *sp = strrchr(buf, ' ');
    if (sp) {
        *pid = strtol(sp + 1, NULL, 10);
        *sp = '\0';
        snprintf(prog, size, "%.60s", buf);
    }
}

int cov_out_lock(const char *dir, const char *prog, int *fd, long *stale, cov_error *e)
{
    char path[COV_PATH_MAX + 16];
    snprintf(path, sizeof path, "%s/.lock", dir);
    *fd = -1;
    *stale = 0;
    int f = open(path, O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (f < 0) {
        cov_error_storage(e, "%s: cannot create the run folder's lock: %s", path,
                          strerror(errno));
        return -1;
    }
    char who[64];
    long pid;
    if (flock(f, LOCK_EX | LOCK_NB) != 0) {
        const int err = errno;
        holder(f, who, sizeof who, &pid);
        close(f);
        if (err == EWOULDBLOCK) {
            cov_error_set(e, "%s is in use by a live run (%s, process %ld): wait for it to "
                          "end or stop it first", dir, who[0] ? who : "unknown", pid);
            return -1;
        }
        cov_error_storage(e, "%s: cannot lock: %s", path, strerror(err));
        return -1;
    }
    /* ours: a holder named in it is gone (its lock ended with it) */
    holder(f, who, sizeof who, &pid);
    if (pid > 0 && pid != (long)getpid())
        *stale = pid;
    char line[96];
    int len = snprintf(line, sizeof line, "%s %ld\n", prog, (long)getpid());
    if (ftruncate(f, 0) != 0 || pwrite(f, line, (size_t)len, 0) != len) {
        cov_error_storage(e, "%s: cannot write the run folder's lock: %s", path,
                          strerror(errno));
        close(f);
        return -1;
    }
    *fd = f;
    return 0;
}

void cov_out_unlock(int fd)
{
    if (fd < 0)
        return;
    /* a clean end empties the file (the next run finds no holder to warn
       about); the lock itself ends with the descriptor, the file stays:
       removing it would let a run that opened it a moment ago lock a file
       nobody else can see */
    if (ftruncate(fd, 0) != 0) {
        /* the next run names this process as a stale holder: harmless */
    }
    close(fd);
}

/* A run's output folder: a run started again with --force never deletes the
 * previous run's files, it moves them aside. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#include "cov/outdir.h"

static int exists(const char *p)
{
    struct stat sb;
    return stat(p, &sb) == 0;
}

int cov_out_move_aside(const char *dir, char *aside, size_t size, cov_error *e)
{
    static const char *const files[] = {"log.lcm", "eval.lcm", "theta.ckpt", "summary.txt",
                                        "run.ini", "run.id", "target.txt"};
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

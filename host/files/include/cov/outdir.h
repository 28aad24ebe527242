/* A run's output folder. */
#ifndef COV_OUTDIR_H
#define COV_OUTDIR_H

#include <stddef.h>

#include "cov/config.h"

/* Log segments a run may have: log.lcm, log.1.lcm ... log.N.lcm. */
#define COV_OUT_SEGMENTS_MAX 256

/* Moves a previous run's files in dir (logs and their segments, the
 * checkpoint, the summary, run.ini, run.id) into a new dir/replaced-TIMESTAMP/
 * (its path in aside): --force starts again without deleting anything. The
 * number of files moved, or -1 with e set (a storage failure). */
int cov_out_move_aside(const char *dir, char *aside, size_t size, cov_error *e);

/* The run folder's lock, DIR/.lock: held while a run lives in DIR (covrun,
 * covtrain), so that another command cannot resume, replace (--force) or
 * write into it at the same time. An advisory lock (flock) on the file,
 * which also holds the holder's program and process id: it ends with its
 * process whatever the way (a crash, kill -9), so a lock whose process is
 * gone is taken over (*stale = that process id, for a warning). 0: held
 * until cov_out_unlock or the process's end (fd, not inherited by the
 * children it starts); -1 with e set: DIR is in use (refused, naming the
 * live process), or the lock cannot be made (a storage failure). */
int cov_out_lock(const char *dir, const char *prog, int *fd, long *stale, cov_error *e);
void cov_out_unlock(int fd);

#endif

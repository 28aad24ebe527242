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

#endif

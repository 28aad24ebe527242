/* The run's secret key (cov/auth.h): COV_AUTH_KEY_SIZE random bytes in a
 * file only its owner can read. covrun makes one per run in a private
 * folder and hands its children the path (--key FILE: never the key on a
 * command line or in the environment); runs over several hosts share one
 * made by hand (README: "Authenticated messages"). Host only. */
#ifndef COV_KEY_H
#define COV_KEY_H

#include <stddef.h>
#include <stdint.h>

#include "cov/auth.h"
#include "cov/error.h"

/* Reads the key of the file at path: a regular file of exactly
 * COV_AUTH_KEY_SIZE bytes that neither its group nor others may read or
 * write. 0, or -1 with e set (an input refused: exit status 2) naming the
 * file and what is wrong with it. */
int cov_key_load(const char *path, uint8_t key[COV_AUTH_KEY_SIZE], cov_error *e);

/* A fresh key from the kernel's random generator (getrandom) in a new
 * private folder (mode 0700, covrun-key-NS-PID-XXXXXX in $TMPDIR or /tmp) as
 * the file "key" (mode 0600): its path into path (size bytes). 0, or -1
 * with e set (exit 1). First removes the folders of this user's earlier
 * ones whose process is gone (a covrun killed with SIGKILL; NS, the PID
 * namespace, keeps another namespace's covruns out of the check). */
int cov_key_make(char *path, size_t size, cov_error *e);

/* Removes the file and its folder made by cov_key_make. */
void cov_key_remove(const char *path);

#endif

/* Command-line overrides of configuration keys, "section.key=value", as
 * the command-line reader (cov/cli.h) collects them and the configuration
 * loader (cov/config.h) applies them. */
#ifndef COV_OVERRIDES_H
#define COV_OVERRIDES_H

#include "cov/error.h"

/* Command-line overrides of configuration keys, "section.key=value" (read
 * by cov/cli.h's reader: --seed, --episodes, --field, --fov, --drones,
 * --reward, --set). */
#define COV_OVERRIDES_MAX 32
typedef struct cov_overrides {
    int n;
    char item[COV_OVERRIDES_MAX][COV_PATH_MAX + 64];
} cov_overrides;

/* Appends "key=value"; -1 with e set if full or too long. */
int cov_overrides_add(cov_overrides *o, const char *key, const char *value,
                      cov_error *e);

#endif

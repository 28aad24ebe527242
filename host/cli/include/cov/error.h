/* The one error of every host library and program: a clear message naming
 * the file, line, field or option, and whether it is bad input or a failed
 * run. The exit-code rule of every program follows from it (cov_exit_of):
 * 2 when the usage, a configuration or an input was refused, 1 when the run
 * itself failed (a storage failure, a process that died, diverged replicas).
 * Host only: stdio. */
#ifndef COV_ERROR_H
#define COV_ERROR_H

#define COV_PATH_MAX 1024
#define COV_ERR_MAX 4096

/* The programs' exit statuses. */
enum {
    COV_EXIT_OK = 0,
    COV_EXIT_FAILED = 1,      /* the run failed */
    COV_EXIT_REFUSED = 2,     /* the usage, a configuration or an input was refused */
    COV_EXIT_INTERRUPTED = 130
};

typedef struct cov_error {
    char msg[COV_ERR_MAX];
    int failed;         /* 1: the run failed (exit 1); 0: an input was refused (exit 2) */
} cov_error;

/* An input refused: a usage, a configuration, a field, a checkpoint that
 * does not fit (exit status 2). */
void cov_error_set(cov_error *e, const char *fmt, ...)
    __attribute__((format(printf, 2, 3)));
/* The run failed: no memory, diverged replicas, a process that died, an
 * internal error (exit status 1). */
void cov_error_fail(cov_error *e, const char *fmt, ...)
    __attribute__((format(printf, 2, 3)));
/* A storage failure (disk full, read-only, a folder deleted): the run
 * failed (exit status 1); it is not bad input. */
void cov_error_storage(cov_error *e, const char *fmt, ...)
    __attribute__((format(printf, 2, 3)));

/* The exit status of a program that stops on e: COV_EXIT_FAILED or
 * COV_EXIT_REFUSED. */
int cov_exit_of(const cov_error *e);

#endif

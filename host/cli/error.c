/* The error of every host library and program (cov/error.h). */
#include <stdarg.h>
#include <stdio.h>

#include "cov/error.h"

void cov_error_set(cov_error *e, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(e->msg, sizeof e->msg, fmt, ap);
    va_end(ap);
    e->failed = 0;
}

void cov_error_fail(cov_error *e, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(e->msg, sizeof e->msg, fmt, ap);
    va_end(ap);
    e->failed = 1;
}

void cov_error_storage(cov_error *e, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(e->msg, sizeof e->msg, fmt, ap);
    va_end(ap);
    e->failed = 1;
}

int cov_exit_of(const cov_error *e)
{
    return e->failed ? COV_EXIT_FAILED : COV_EXIT_REFUSED;
}

/* Convergence in the paper's sense, on steps / optimal per episode. */
#ifndef COV_METRICS_H
#define COV_METRICS_H

/* ---- convergence (the paper's sense, on steps / optimal) ---- */
#include <stddef.h>

/* Median of v[0..n-1], sorting v in place; NaN if n is 0. */
double cov_median(double *v, size_t n);

#define COV_ROLLING_WINDOW 50
/* Rolling median of v over the window ending at e, using entries >= lo that
 * are not NaN; NaN if none. */
double cov_rolling_median(const double *v, int lo, int e, int window);
/* The first episode e in [lo, hi) after which the rolling median (window
 * within [lo, e]) stays <= thr up to hi - 1; -1 if none. */
int cov_convergence(const double *ratio, int lo, int hi, int window, double thr);

#endif

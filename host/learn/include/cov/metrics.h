/* Convergence in the paper's sense, on steps / optimal per episode. */
#ifndef COV_METRICS_H
#define COV_METRICS_H

/* ---- convergence (the paper's sense, on steps / optimal) ---- */
#define COV_ROLLING_WINDOW 50
/* Rolling median of v over the window ending at e, using entries >= lo that
 * are not NaN; NaN if none. */
double cov_rolling_median(const double *v, int lo, int e, int window);
/* The first episode e in [lo, hi) after which the rolling median (window
 * within [lo, e]) stays <= thr up to hi - 1; -1 if none. */
int cov_convergence(const double *ratio, int lo, int hi, int window, double thr);

#endif

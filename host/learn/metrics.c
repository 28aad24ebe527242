/* Convergence in the paper's sense, measured on steps / optimal. */
#include <math.h>
#include <stdlib.h>

#include "cov/metrics.h"

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

double cov_rolling_median(const double *v, int lo, int e, int window)
{
    double buf[1024];
    if (window > 1024)
        window = 1024;
    int m = 0;
    for (int k = e; k >= lo && k > e - window; k--) {
        if (!isnan(v[k]))
            buf[m++] = v[k];
    }
    if (m == 0)
        return NAN;
    qsort(buf, (size_t)m, sizeof buf[0], cmp_double);
    return m % 2 ? buf[m / 2] : 0.5 * (buf[m / 2 - 1] + buf[m / 2]);
}

int cov_convergence(const double *ratio, int lo, int hi, int window, double thr)
{
    int first = -1;
    for (int e = hi - 1; e >= lo; e--) {
        double m = cov_rolling_median(ratio, lo, e, window);
        if (!(m <= thr))
            break;
        first = e;
    }
    return first;
}

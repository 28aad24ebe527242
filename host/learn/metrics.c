/* Convergence in the paper's sense, measured on steps / optimal. */
#include <math.h>
#include <stdlib.h>

#include "cov/metrics.h"

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

double cov_median(double *v, size_t n)
{
    if (n == 0)
        return NAN;
    qsort(v, n, sizeof v[0], cmp_double);
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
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
    return cov_median(buf, (size_t)m);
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

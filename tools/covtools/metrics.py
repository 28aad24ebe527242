"""Convergence in the paper's sense, with the trainer's definitions
(host/learn/metrics.c, host/learn/trainer.c), so the numbers match covtrain's summary.txt.

ratio[e] = steps / optimal_steps of episode e (episode_ratio): +inf when
the episode did not reach the goal (a failed episode has no steps/optimal
below any threshold: it counts against convergence), NaN when the optimum
is unknown. The rolling median at episode e is the median of the non-NaN
ratios of episodes max(lo, e - 49) .. e, lo being the start of e's phase
window (0 before the change, the change episode after it); NaN if there is
none. Convergence with threshold T on [lo, hi): the first episode e such
that the rolling median is <= T at every episode from e to hi - 1 (a NaN
median breaks it); None ("never") if there is none. Re-convergence: the same
on [change, end), counted in episodes after the change.
"""

import math

WINDOW = 50
THRESHOLDS = (3.0, 5.0)


def episode_ratio(steps, optimal_steps, success):
    """steps / optimal of one episode as the trainer computes it: +inf if it
    failed, NaN if the optimum is unknown."""
    if not success:
        return math.inf
    return steps / optimal_steps if optimal_steps > 0 else math.nan


def median(values):
    """Median of a list of floats: the middle one, or the mean of the two
    middle ones (as the trainer's qsort-based median)."""
    v = sorted(values)
    m = len(v)
    if m == 0:
        return math.nan
    return v[m // 2] if m % 2 else 0.5 * (v[m // 2 - 1] + v[m // 2])


def rolling_median(v, lo, e, window=WINDOW):
    start = max(lo, e - window + 1)
    return median([float(x) for x in v[start:e + 1] if not math.isnan(x)])


def convergence(ratio, lo, hi, thr, window=WINDOW):
    """First episode in [lo, hi) from which the rolling median stays <= thr
    up to hi - 1; None if none."""
    first = None
    for e in range(hi - 1, lo - 1, -1):
        m = rolling_median(ratio, lo, e, window)
        if not (m <= thr):
            break
        first = e
    return first


def run_metrics(run, thresholds=THRESHOLDS, window=WINDOW):
    """Convergence of one Run: {"conv": {T: ep|None}, "reconv": {T: n|None}}.
    reconv is None (not applicable) when nothing changes in the log."""
    hi0 = run.change if run.change is not None else run.n
    out = {"conv": {}, "reconv": None}
    for t in thresholds:
        out["conv"][t] = convergence(run.ratio, 0, hi0, t, window)
    if run.change is not None:
        out["reconv"] = {}
        for t in thresholds:
            r = convergence(run.ratio, run.change, run.n, t, window)
            out["reconv"][t] = None if r is None else r - run.change
    return out


def rolling_series(v, run, window=WINDOW):
    """Rolling median at every episode, within each phase window."""
    return [rolling_median(v, run.phase_lo(e), e, window) for e in range(len(v))]

"""The convergence numbers: the tools' implementation, a brute-force one
written here from the definition, and covtrain's summary.txt must agree."""

import math

import numpy as np
import pytest

from conftest import RUNS, SEEDS, EXPERIMENTS, covtrain, read_raw, read_summary
from covtools import logs, metrics


def ref_ratio(eps):
    n = max(eps) + 1
    r = np.full(n, np.nan)
    for e, m in eps.items():
        if not m.success:
            r[e] = math.inf  # a failed episode is below no threshold
        elif m.optimal_steps > 0:
            r[e] = m.steps / m.optimal_steps
    return r


def ref_convergence(ratio, lo, hi, thr, window=50):
    """Forward, from the definition: the first e in [lo, hi) with the rolling
    median <= thr at every episode e..hi-1."""
    meds = []
    for e in range(lo, hi):
        w = ratio[max(lo, e - window + 1):e + 1]
        w = w[~np.isnan(w)]
        meds.append(float(np.median(w)) if w.size else math.nan)
    for e in range(lo, hi):
        if all(m <= thr for m in meds[e - lo:]):
            return e
    return None


def summary_int(s, key):
    v = s[key]
    return None if v == "never" else int(v)


def all_runs(runs, short_run):
    out = [runs / exp / f"seed-{s:02d}" for exp in RUNS for s in SEEDS]
    return out + [short_run]


def test_convergence_matches_covtrain_summary(runs, short_run):
    checked = 0
    for d in all_runs(runs, short_run):
        s = read_summary(d)
        eps, _ = read_raw(d / "log.lcm")
        ratio = ref_ratio(eps)
        n = max(eps) + 1
        change = int(s["change_episode"]) if "change_episode" in s else None
        hi0 = change if change is not None else n
        run = logs.read_log(d / "log.lcm")
        got = metrics.run_metrics(run)
        assert run.change == change, d
        for t, key in ((3.0, "convergence_3"), (5.0, "convergence_5")):
            want = summary_int(s, key)
            assert ref_convergence(ratio, 0, hi0, t) == want, (d, key)
            assert got["conv"][t] == want, (d, key)
        if change is not None:
            for t, key in ((3.0, "reconvergence_3"), (5.0, "reconvergence_5")):
                want = summary_int(s, key)
                r = ref_convergence(ratio, change, n, t)
                assert (None if r is None else r - change) == want, (d, key)
                assert got["reconv"][t] == want, (d, key)
        else:
            assert got["reconv"] is None
        checked += 1
    assert checked == len(RUNS) * len(SEEDS) + 1
    # the check means something only if the runs differ and some converge
    values = {read_summary(d)["convergence_5"] for d in all_runs(runs, short_run)}
    assert len(values) >= 3 and "never" in values


def test_greedy_numbers_are_the_summary_ones(runs, short_run):
    for d in all_runs(runs, short_run):
        s = read_summary(d)
        _, evs = read_raw(d / "log.lcm")
        run = logs.read_log(d / "log.lcm")
        keys = [k for k in s if k.startswith("greedy_success_")]
        assert keys, d
        for k in keys:
            e = int(k.rsplit("_", 1)[1])
            assert f"{run.evals[e].success_rate:.3f}" == s[k]
            assert f"{run.evals[e].mean_ratio:.3f}" == s[f"greedy_ratio_{e}"]
            assert run.evals[e].success_rate == evs[e].success_rate


def test_rolling_median_definition():
    nan = math.nan
    v = [10.0, nan, 2.0, 4.0, nan, 1.0]
    assert metrics.rolling_median(v, 0, 0, 50) == 10.0
    assert metrics.rolling_median(v, 0, 3, 50) == 4.0          # 10, 2, 4
    assert metrics.rolling_median(v, 0, 5, 50) == 3.0          # 10, 2, 4, 1 -> (2+4)/2
    assert metrics.rolling_median(v, 2, 5, 50) == 2.0          # window starts at lo
    assert metrics.rolling_median(v, 0, 5, 2) == 1.0           # last two: nan, 1
    assert math.isnan(metrics.rolling_median(v, 4, 4, 50))     # NaN only


def test_convergence_definition():
    nan = math.nan
    # medians over a window of 1 are the values themselves
    assert metrics.convergence([9, 9, 2, 9, 2, 2], 0, 6, 3, window=1) == 4
    assert metrics.convergence([9, 9, 2, 9, 2, 9], 0, 6, 3, window=1) is None
    assert metrics.convergence([2, 2, 2], 0, 3, 3, window=1) == 0
    # a NaN median breaks the run of medians <= T
    assert metrics.convergence([2, nan, 2], 0, 3, 3, window=1) == 2
    # hi bounds the range: what happens later does not count
    assert metrics.convergence([2, 2, 9, 9], 0, 2, 3, window=1) == 0
    # brute force agrees on random data with NaNs
    rng = np.random.default_rng(5)
    for _ in range(200):
        n = int(rng.integers(1, 40))
        r = rng.uniform(1, 8, n)
        r[rng.random(n) < 0.2] = np.nan
        lo = int(rng.integers(0, n))
        w = int(rng.integers(1, 12))
        for t in (3.0, 5.0):
            assert metrics.convergence(r, lo, n, t, w) == ref_convergence(r, lo, n, t, w)


@pytest.mark.parametrize("name", ["exp2-foi"])
def test_phases_share_the_prefix(runs, name):
    """Experiments differ only from the change on: with the same seed the first
    250 episodes of exp1 and exp2 are the same (so are their phase-0 numbers)."""
    a, _ = read_raw(runs / "exp1-baseline" / "seed-01" / "log.lcm")
    b, _ = read_raw(runs / name / "seed-01" / "log.lcm")
    assert [a[e].steps for e in range(250)] == [b[e].steps for e in range(250)]
    assert [a[e].steps for e in range(250, 500)] != [b[e].steps for e in range(250, 500)]


def test_failed_episodes_never_converge(tmp_path):
    """With max_steps = 1 no episode can succeed: neither covtrain nor the
    tools may report convergence (they once did, at episode 0)."""
    out = tmp_path / "cut"
    covtrain(EXPERIMENTS / "exp1-baseline.ini", out, "--episodes", 60,
             "--set", "world.max_steps=1")
    s = read_summary(out)
    assert s["convergence_3"] == "never" and s["convergence_5"] == "never"
    run = logs.read_log(out / "log.lcm")
    assert not any(run.success)
    assert np.all(np.isinf(run.ratio))
    got = metrics.run_metrics(run)
    assert got["conv"] == {3.0: None, 5.0: None}


def test_episode_ratio():
    assert metrics.episode_ratio(10, 5, True) == 2.0
    assert metrics.episode_ratio(1, 5, False) == math.inf
    assert math.isnan(metrics.episode_ratio(3, -1, True))

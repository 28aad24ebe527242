"""covreport: Markdown table of convergence per experiment, over seeds.

  covreport DIR [-o FILE [--force]] [--at 250,500] [--thresholds 3,5]
            [--details] [--per-seed] [--json] [--split | --mixed]

Layout of DIR: one folder per experiment, each holding one folder per seed
with that run's log (covtrain --out DIR/EXP/SEED):

  DIR/exp1-baseline/seed-01/log.lcm
  DIR/exp1-baseline/seed-02/log.lcm
  ...
  DIR/exp5-fov-foi3/seed-20/log.lcm

(A DIR whose own sub-folders hold log.lcm is read as one experiment.)

The runs of a folder are aggregated only when they are seeds of one
configuration: the same resolved configuration in their COV_RUN messages
but for the seed, the same fields, all trained from scratch
(covtools.groups). A row is named by the experiment and its overrides
(e.g. "exp1-baseline [learning.alpha=0.2]"). A folder holding runs of
different configurations is refused, unless --split (one row per
configuration) or --mixed (one row over them all, named "mixed: ...").

-o FILE never replaces an existing file without --force, and never, even
with --force, a training log or a checkpoint (*.lcm, *.ckpt, or a file
that begins like one).

Per experiment and threshold T, from the logs alone (each must describe
its run with a COV_RUN message: its change episode is the run's), with the trainer's
definitions (covtools.metrics, host/learn/metrics.c): the episode of convergence
(rolling median of steps/optimal over 50 episodes <= T from then on, up to
the change), and the re-convergence after the change (episodes after it).
A cell "m / w (k/n)" gives the median over the seeds, the worst seed, and
how many of the n seeds converge; a seed that never converges counts as
later than any episode, so the median is "never" when half the seeds or
more never converge. The greedy columns are the COV_EVAL evaluations after
250 and 500 training episodes (--at): the median over seeds of the success
rate (starts solved within the evaluation's step cap) and of the mean
steps/optimal over the solved starts.
"""

import json
import math
import sys
from pathlib import Path

import numpy as np

from . import groups, logs, mdtable, metrics, safeio
from .errors import ArgParser, BadInput, cli

PROG = "covreport"


def parse(argv):
    import argparse
    ap = ArgParser(prog=PROG, description=__doc__.split("\n\n", 1)[1],
                   formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("dir", metavar="DIR", help="folder of experiment folders of seed folders")
    ap.add_argument("-o", "--output", default=None, metavar="FILE",
                    help="write there instead of stdout (an existing FILE only with --force; "
                         "never over a log or a checkpoint)")
    ap.add_argument("--force", action="store_true",
                    help="with -o: replace an existing FILE (never a log or a checkpoint)")
    grp = ap.add_mutually_exclusive_group()
    grp.add_argument("--split", action="store_true",
                     help="a folder with runs of several configurations: one row for each")
    grp.add_argument("--mixed", action="store_true",
                     help="a folder with runs of several configurations: aggregate them anyway "
                          "(the row says mixed)")
    ap.add_argument("--at", default="250,500", metavar="E1,E2,...",
                    help="training episodes of the greedy columns (default 250,500)")
    ap.add_argument("--thresholds", default="3,5", metavar="T1,T2,...",
                    help="steps/optimal thresholds of convergence (default 3,5)")
    ap.add_argument("--details", action="store_true",
                    help="add a second table: env steps, epsilon, late episode lengths")
    ap.add_argument("--windows", default=None, metavar="A-B,C-D,...",
                    help="add a table of episode length per window of episodes [A, B): "
                         "median over seeds of each seed's median steps (and steps/optimal)")
    ap.add_argument("--per-seed", action="store_true",
                    help="add a table of every seed's numbers")
    ap.add_argument("--json", action="store_true", help="print JSON instead of Markdown")
    return ap.parse_args(argv)


def _numbers(s, what, conv):
    try:
        v = [conv(x) for x in s.split(",") if x.strip()]
    except ValueError:
        raise BadInput(f"--{what} '{s}': expected numbers separated by commas") from None
    if not v:
        raise BadInput(f"--{what} '{s}': give at least one")
    return v


def find_experiments(d):
    """{experiment name: [log paths]}."""
    root = Path(d)
    if not root.exists():
        raise BadInput(f"{root}: no such folder")
    if not root.is_dir():
        raise BadInput(f"{root}: not a folder (expected DIR/EXPERIMENT/SEED/log.lcm)")
    if (root / logs.LOG_NAME).is_file():
        raise BadInput(f"{root}: a single run's folder; covreport reads "
                       f"DIR/EXPERIMENT/SEED/{logs.LOG_NAME} (or DIR/SEED/{logs.LOG_NAME})")
    subs = sorted(p for p in root.iterdir() if p.is_dir())
    if any((p / logs.LOG_NAME).is_file() for p in subs):
        return {root.resolve().name: logs.seed_logs(root)}
    out = {}
    for p in subs:
        seeds = sorted(q / logs.LOG_NAME for q in p.iterdir() if (q / logs.LOG_NAME).is_file())
        if seeds:
            out[p.name] = seeds
    if not out:
        raise BadInput(f"{root}: no runs found (expected {root}/EXPERIMENT/SEED/log.lcm)")
    return out


def window_numbers(run, windows):
    out = {}
    for lo, hi in windows:
        st = run.steps[lo:hi]
        st = st[~np.isnan(st)]
        ra = run.ratio[lo:hi]
        ra = ra[~np.isnan(ra)]
        out[f"{lo}-{hi}"] = {"median_steps": float(np.median(st)) if st.size else None,
                             "median_ratio": float(np.median(ra)) if ra.size else None}
    return out


def seed_numbers(run, thresholds, at, windows=()):
    m = metrics.run_metrics(run, thresholds)
    g = {}
    for e in at:
        ev = run.evals.get(e)
        g[e] = None if ev is None else {
            "success_rate": ev.success_rate,
            "mean_ratio": ev.mean_ratio if ev.mean_ratio >= 0 else None,
            "phase": ev.phase, "starts": ev.starts, "max_steps": ev.max_steps}
    lo1 = run.change if run.change is not None else run.n
    late = {}
    for name, lo, hi in (("phase0", 0, lo1), ("phase1", lo1, run.n)):
        if hi > lo:
            w = slice(max(lo, hi - metrics.WINDOW), hi)
            steps = run.steps[w][~np.isnan(run.steps[w])]
            late[name] = {
                "median_steps": float(np.median(steps)) if steps.size else None,
                "median_ratio": metrics.rolling_median(run.ratio, lo, hi - 1),
                "success": float(np.mean(run.success[w])),
                "epsilon": float(run.epsilon[hi - 1]),
            }
    last = run.episodes[max(run.episodes)]
    return {
        "log": str(run.path), "seed": run.info.seed, "episodes": run.n, "change": run.change,
        "conv": {str(t): v for t, v in m["conv"].items()},
        "reconv": None if m["reconv"] is None else {str(t): v for t, v in m["reconv"].items()},
        "greedy": {str(e): v for e, v in g.items()},
        "env_steps": int(last.total_steps), "late": late,
        "windows": window_numbers(run, windows),
    }


def _median_never(values):
    """Median with None (never) as +inf; None if the median is never."""
    v = sorted(math.inf if x is None else x for x in values)
    if not v:
        return None
    m = metrics.median(v)
    return None if math.isinf(m) else m


def _nanmedian(values):
    v = [x for x in values if x is not None and not math.isnan(x)]
    return metrics.median(v) if v else None


def aggregate(seeds, thresholds, at, windows=()):
    n = len(seeds)
    agg = {"seeds": n, "change": sorted({s["change"] for s in seeds}, key=str)}
    for kind in ("conv", "reconv"):
        if kind == "reconv" and any(s["reconv"] is None for s in seeds):
            agg[kind] = None
            continue
        agg[kind] = {}
        for t in thresholds:
            vals = [s[kind][str(t)] for s in seeds]
            ok = [v for v in vals if v is not None]
            agg[kind][str(t)] = {
                "median": _median_never(vals),
                "worst": None if len(ok) < n else max(ok),
                "converged": len(ok), "of": n}
    agg["greedy"] = {}
    for e in at:
        got = [s["greedy"][str(e)] for s in seeds if s["greedy"][str(e)] is not None]
        agg["greedy"][str(e)] = {
            "success_rate": _nanmedian([g["success_rate"] for g in got]),
            "mean_ratio": _nanmedian([g["mean_ratio"] for g in got]),
            "runs": len(got),
            "runs_with_ratio": sum(g["mean_ratio"] is not None for g in got)}
    agg["env_steps"] = _nanmedian([float(s["env_steps"]) for s in seeds])
    late = {}
    for ph in ("phase0", "phase1"):
        have = [s["late"][ph] for s in seeds if ph in s["late"]]
        if have:
            late[ph] = {k: _nanmedian([h[k] for h in have]) for k in have[0]}
    agg["late"] = late
    agg["windows"] = {}
    for lo, hi in windows:
        k = f"{lo}-{hi}"
        agg["windows"][k] = {q: _nanmedian([s["windows"][k][q] for s in seeds])
                             for q in ("median_steps", "median_ratio")}
    return agg


def _ep(x):
    if x is None:
        return "never"
    return f"{x:.0f}" if float(x).is_integer() else f"{x:.1f}"


def _f(x, d=2):
    return "-" if x is None else f"{x:.{d}f}"


def _conv_cell(c):
    if c is None:
        return "-"
    return f"{_ep(c['median'])} / {_ep(c['worst'])} ({c['converged']}/{c['of']})"


def markdown(res, thresholds, at, details, per_seed, windows=()):
    ts = [f"{t:g}" for t in thresholds]
    head = (["experiment", "seeds", "change"]
            + [f"conv. T={t}" for t in ts] + [f"re-conv. T={t}" for t in ts]
            + [f"greedy success @{e}" for e in at] + [f"greedy steps/opt @{e}" for e in at])
    rows = []
    for name, r in res.items():
        a = r["aggregate"]
        change = ", ".join("-" if c is None else str(c) for c in a["change"])
        row = [name, str(a["seeds"]), change]
        row += [_conv_cell(a["conv"][str(t)]) for t in thresholds]
        row += [_conv_cell(None if a["reconv"] is None else a["reconv"][str(t)])
                for t in thresholds]
        for key, d in (("success_rate", 2), ("mean_ratio", 2)):
            for e in at:
                g = a["greedy"][str(e)]
                cell = _f(g[key], d)
                short = g["runs"] if key == "success_rate" else g["runs_with_ratio"]
                if short < a["seeds"] and g[key] is not None:
                    cell += f" ({short} runs)"
                row.append(cell)
        rows.append(row)
    lines = [mdtable.table(head, rows)]
    lines.append("")
    lines.append("Cells \"m / w (k/n)\": median episode over the seeds / worst seed "
                 "(k of n seeds converge; \"never\" counts as later than any episode). "
                 "Convergence: the first episode from which the rolling median (50 episodes) "
                 "of steps/optimal stays <= T until the change (or the end); re-convergence: "
                 "the same after the change, in episodes after it. Greedy: median over seeds "
                 "of the COV_EVAL success rate and mean steps/optimal over solved starts, "
                 "after that many training episodes.")
    if details:
        head = ["experiment", "env steps (median)"] + [
            f"{p}: {what}" for p in ("phase 0", "phase 1")
            for what in ("eps at end", "median steps, last 50", "median steps/opt, last 50",
                         "success, last 50")]
        rows = []
        for name, r in res.items():
            a = r["aggregate"]
            row = [name, _ep(a["env_steps"])]
            for ph in ("phase0", "phase1"):
                L = a["late"].get(ph)
                if L is None:
                    row += ["-"] * 4
                else:
                    row += [_f(L["epsilon"], 3), _ep(L["median_steps"]),
                            _f(L["median_ratio"]), _f(L["success"])]
            rows.append(row)
        lines += ["", mdtable.table(head, rows), ""]
        lines.append("Medians over seeds. Phase 0 ends at the change (or the end); "
                     "\"last 50\" = the phase's last 50 training episodes (epsilon-greedy, "
                     "so exploration is included); success = fraction of them that reached "
                     "full coverage without overlap within max_steps.")
    if windows:
        keys = [f"{lo}-{hi}" for lo, hi in windows]
        head = ["experiment"] + [f"episodes {lo}-{hi - 1}" for lo, hi in windows]
        rows = []
        for name, r in res.items():
            w = r["aggregate"]["windows"]
            rows.append([name] + [f"{_ep(w[k]['median_steps'])} ({_f(w[k]['median_ratio'])})"
                                  if w[k]["median_steps"] is not None else "-" for k in keys])
        lines += ["", mdtable.table(head, rows), ""]
        lines.append("Episode length in training episodes (epsilon-greedy): the median over "
                     "seeds of each seed's median steps in the window, and in brackets the "
                     "same for steps/optimal.")
    if per_seed:
        head = (["experiment", "log"] + [f"conv T={t}" for t in ts]
                + [f"re-conv T={t}" for t in ts]
                + [f"success @{e}" for e in at] + [f"steps/opt @{e}" for e in at])
        rows = []
        for name, r in res.items():
            for s in r["seeds"]:
                row = [name, Path(s["log"]).parent.name]
                row += [_ep(s["conv"][str(t)]) for t in thresholds]
                row += ["-" if s["reconv"] is None else _ep(s["reconv"][str(t)])
                        for t in thresholds]
                for key in ("success_rate", "mean_ratio"):
                    for e in at:
                        g = s["greedy"][str(e)]
                        row.append("-" if g is None else _f(g[key], 3))
                rows.append(row)
        lines += ["", mdtable.table(head, rows)]
    return "\n".join(lines) + "\n"


def parse_windows(s):
    if not s:
        return []
    out = []
    for part in s.split(","):
        try:
            lo, hi = (int(v) for v in part.split("-"))
        except ValueError:
            raise BadInput(f"--windows '{s}': expected A-B,C-D (episodes A to B-1)") from None
        if not 0 <= lo < hi:
            raise BadInput(f"--windows '{part}': need 0 <= A < B")
        out.append((lo, hi))
    return out


def collect(d, split=False, mixed=False):
    """{row name: [Run]}: each experiment folder's runs, one configuration a
    row (covtools.groups); BadInput for a folder of several configurations
    unless split (a row each) or mixed (one row, named mixed)."""
    out = {}
    for folder, paths in find_experiments(d).items():
        runs = [logs.read_log(p) for p in paths]
        logs.warn_incomplete(runs)
        if split:
            parts = groups.split(runs)
        else:
            parts = [groups.one_configuration(Path(paths[0]).parent.parent, runs, mixed)]
        for name, rs in parts:
            if name in out:  # the same configuration in two folders: keep them apart
                name = f"{name} ({folder})"
            out[name] = rs
    return out


def build(d, thresholds, at, windows=(), split=False, mixed=False, collected=None):
    res = {}
    for name, runs in (collected or collect(d, split, mixed)).items():
        seeds = [seed_numbers(r, thresholds, at, windows) for r in runs]
        res[name] = {"seeds": seeds, "aggregate": aggregate(seeds, thresholds, at, windows)}
    return res


@cli(PROG)
def main(argv=None):
    a = parse(sys.argv[1:] if argv is None else argv)
    at = _numbers(a.at, "at", int)
    thresholds = _numbers(a.thresholds, "thresholds", float)
    windows = parse_windows(a.windows)
    if a.output:
        safeio.check_target(a.output, a.force)  # before the work, and again at the write
    res = build(a.dir, thresholds, at, windows, a.split, a.mixed)
    if a.json:
        text = json.dumps({"thresholds": thresholds, "at": at, "experiments": res},
                          indent=1) + "\n"
    else:
        text = markdown(res, thresholds, at, a.details, a.per_seed, windows)
    if a.output:
        safeio.write_text(a.output, text, a.force)
    else:
        sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())

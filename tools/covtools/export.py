"""covexport: the per-episode scalars of logs as CSV, for one's own plots.

  covexport LOG... [-o FILE.csv [--force]] [--evals]

Each LOG is a log file, a run folder holding log.lcm, a folder of seed
folders (every seed's run), or a sweep's folder (covsweep's OUT, or any
FOLDER/CONFIG/SEED/log.lcm: every complete run of every configuration, each
grid key of the sweep a column of its own after config, holding the run's
value). One row per training episode (COV_EPISODE), ordered by run then
episode:

  run, config, seed, episode, phase, steps, optimal_steps, steps_per_optimal,
  success, epsilon, reward, coverage, overlap, foi_cells, fov_deg, foi_name,
  total_steps, lp_solves, lp_failures

run is the log's path, config the run's configuration named by its
experiment and overrides (covtools.groups), seed the run's seed (both from
its COV_RUN message). steps_per_optimal is the trainer's ratio: steps /
optimal_steps, "inf" for an episode cut without success, empty when the
optimum is unknown. lp_solves counts the episode's greedy decisions that
needed the full LP, lp_failures those of them whose LP did not end optimal
(the run's totals are in summary.txt).

--evals writes the greedy evaluations (COV_EVAL) instead, one row each:

  run, config, seed, episode, phase, foi_name, fov_deg, starts, max_steps,
  successes, success_rate, mean_ratio, median_ratio

(episode = training episodes completed; mean_ratio and median_ratio empty
when no start was solved). pandas reads either with pandas.read_csv(FILE).

-o FILE never replaces an existing file without --force, and never a log or
a checkpoint; without -o the CSV goes to stdout.
"""

import argparse
import csv
import io
import math
import sys

from . import groups, logs, safeio, sweepdir
from .errors import ArgParser, BadInput, cli

PROG = "covexport"
EPISODE_COLS = ["run", "config", "seed", "episode", "phase", "steps", "optimal_steps",
                "steps_per_optimal", "success", "epsilon", "reward", "coverage", "overlap",
                "foi_cells", "fov_deg", "foi_name", "total_steps", "lp_solves",
                "lp_failures"]
EVAL_COLS = ["run", "config", "seed", "episode", "phase", "foi_name", "fov_deg", "starts",
             "max_steps", "successes", "success_rate", "mean_ratio", "median_ratio"]


def parse(argv):
    ap = ArgParser(prog=PROG, description=__doc__.split("\n\n", 1)[1],
                   formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("logs", nargs="+", metavar="LOG",
                    help="log file, run folder, or folder of seed folders")
    ap.add_argument("-o", "--output", default=None, metavar="FILE.csv",
                    help="write there instead of stdout")
    ap.add_argument("--force", action="store_true",
                    help="with -o: replace an existing FILE (never a log or a checkpoint)")
    ap.add_argument("--evals", action="store_true",
                    help="the greedy evaluations (COV_EVAL) instead of the episodes")
    return ap.parse_args(argv)


def _num(x):
    """Full precision (repr), inf as 'inf', NaN as empty."""
    if isinstance(x, float):
        if math.isnan(x):
            return ""
        return "inf" if math.isinf(x) else repr(x)
    return str(x)


def rows(run, evals=False, grid=()):
    """The CSV rows of a run; grid: its values of the sweep's grid keys
    (columns after config)."""
    info = run.info
    head = [str(run.path), groups.label(info), *grid, str(info.seed)]
    if evals:
        for e in sorted(run.evals):
            m = run.evals[e]
            yield head + [str(e), str(m.phase), m.foi_name, _num(float(m.fov_deg)),
                          str(m.starts), str(m.max_steps), str(m.successes),
                          _num(float(m.success_rate)),
                          _num(float(m.mean_ratio)) if m.mean_ratio >= 0 else "",
                          _num(float(m.median_ratio)) if m.median_ratio >= 0 else ""]
        return
    for e in sorted(run.episodes):
        m = run.episodes[e]
        yield head + [str(e), str(m.phase), str(m.steps), str(m.optimal_steps),
                      _num(float(run.ratio[e])), "1" if m.success else "0",
                      _num(float(m.epsilon)), _num(float(m.reward)), str(m.coverage),
                      str(m.overlap), str(m.foi_cells), _num(float(m.fov_deg)), m.foi_name,
                      str(m.total_steps), str(m.lp_solves), str(m.lp_failures)]


def to_csv(runs, evals=False, keys=(), grids=None):
    """The CSV of runs; keys: grid columns (after config), grids[i] the
    values of run i."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    cols = list(EVAL_COLS if evals else EPISODE_COLS)
    w.writerow(cols[:2] + list(keys) + cols[2:])
    for i, r in enumerate(runs):
        w.writerows(rows(r, evals, grids[i] if grids else ()))
    return buf.getvalue()


@cli(PROG)
def main(argv=None):
    a = parse(sys.argv[1:] if argv is None else argv)
    if a.output:
        safeio.check_target(a.output, a.force)
    runs, keys, grid_of = [], [], []
    for spec in a.logs:
        if sweepdir.is_sweep(spec):
            by_config = [(name, [logs.read_log(p) for p in paths])
                         for name, paths in sweepdir.configurations(spec)]
            ks = sweepdir.grid_keys(spec, by_config)
            keys += [k for k in ks if k not in keys]
            for _, rs in by_config:
                runs += rs
                grid_of += [dict(zip(ks, sweepdir.grid_values(r.info, ks))) for r in rs]
            continue
        paths = logs.seed_logs(spec) if logs.is_seed_folder(spec) else [spec]
        got = [logs.read_log(p) for p in paths]
        runs += got
        grid_of += [{} for _ in got]
    if a.evals and not any(r.evals for r in runs):
        raise BadInput(f"{a.logs[0]}: no COV_EVAL message to export")
    text = to_csv(runs, a.evals, keys, [[g.get(k, "") for k in keys] for g in grid_of])
    if a.output:
        safeio.write_text(a.output, text, a.force)
    else:
        sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())

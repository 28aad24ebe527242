"""covplot: episode length per episode, as in the paper's Figures 3-7.

  covplot LOG... -o FIG.png [--log] [--ratio | --greedy] [--label L]...
          [--smooth W] [--title T] [--width PX --height PX | --size WxH]

Each LOG is an LCM log (covtrain's DIR/log.lcm, or the recorded log of a
multi-process run), a run folder holding log.lcm, or a folder of seed
folders (FOLDER/SEED/log.lcm): then the median over the seeds is drawn with
the interquartile band (25th to 75th percentile, episode by episode). Several
LOGs are overlaid, with labels. The episode at which the world changes (the
first episode of phase 1) is marked.

  (default)  steps of each training episode (cut at max_steps when it fails)
  --ratio    steps / optimal steps of the episode's start (1 is optimal)
  --greedy   greedy success rate from COV_EVAL over training episodes
"""

import argparse
import sys
import warnings
from pathlib import Path

import numpy as np

from . import figs, logs, metrics
from .errors import ArgParser, BadInput, cli

PROG = "covplot"


def parse(argv):
    ap = ArgParser(
        prog=PROG, description=__doc__.split("\n\n", 1)[1],
        formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("logs", nargs="+", metavar="LOG",
                    help="log file, run folder, or folder of seed folders")
    ap.add_argument("-o", "--output", required=True, metavar="FIG.png")
    kind = ap.add_mutually_exclusive_group()
    kind.add_argument("--ratio", action="store_true",
                      help="plot steps/optimal instead of steps")
    kind.add_argument("--greedy", action="store_true",
                      help="plot the greedy success rate (COV_EVAL) instead")
    ap.add_argument("--log", action="store_true", help="logarithmic y axis")
    ap.add_argument("--label", action="append", default=None,
                    help="legend label, once per LOG in order (default: folder or file name)")
    ap.add_argument("--smooth", type=int, default=1, metavar="W",
                    help="draw the rolling median over W episodes of each curve "
                         "(within each phase; default 1: raw)")
    ap.add_argument("--title", default=None)
    figs.add_size_args(ap, 1000, 600)
    return ap.parse_args(argv)


def _series(run, what):
    if what == "greedy":
        eps = sorted(run.evals)
        return np.array(eps, dtype=float), np.array([run.evals[e].success_rate for e in eps])
    y = run.ratio if what == "ratio" else run.steps
    return np.arange(run.n, dtype=float), y.astype(float)


def _smooth(y, run, w):
    if w <= 1:
        return y
    return np.array([metrics.rolling_median(y, run.phase_lo(e), e, w) for e in range(len(y))])


def _load(spec, what, smooth):
    """(x, median, q25, q75 or None, runs) for one LOG argument."""
    if logs.is_seed_folder(spec):
        runs = [logs.read_log(p) for p in logs.seed_logs(spec)]
    else:
        runs = [logs.read_log(spec)]
    curves = []
    for r in runs:
        x, y = _series(r, what)
        if what != "greedy":
            y = _smooth(y, r, smooth)
        curves.append(dict(zip(x.tolist(), y.tolist())))
    xs = sorted(set().union(*curves))
    if not xs:
        raise BadInput(f"{spec}: no COV_EVAL message to plot" if what == "greedy"
                       else f"{spec}: nothing to plot")
    m = np.array([[c.get(x, np.nan) for x in xs] for c in curves])
    if len(runs) == 1:
        return np.array(xs), m[0], None, None, runs
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # all-NaN columns
        med = np.nanmedian(m, axis=0)
        q25, q75 = np.nanpercentile(m, [25, 75], axis=0)
    return np.array(xs), med, q25, q75, runs


def _default_label(spec, runs):
    if len(runs) > 1 or logs.is_seed_folder(spec):
        return f"{Path(spec).resolve().name} (median of {len(runs)} seeds, IQR)"
    return runs[0].label


@cli(PROG)
def main(argv=None):
    a = parse(sys.argv[1:] if argv is None else argv)
    size = figs.size_of(a)
    if a.label is not None and len(a.label) != len(a.logs):
        raise BadInput(f"{len(a.label)} --label for {len(a.logs)} LOGs: give one per LOG")
    if a.smooth < 1:
        raise BadInput(f"--smooth {a.smooth}: must be at least 1")
    what = "greedy" if a.greedy else "ratio" if a.ratio else "steps"
    loaded = [_load(s, what, a.smooth) for s in a.logs]

    fig = figs.figure(size)
    ax = fig.add_subplot(1, 1, 1)
    changes = set()
    for i, (spec, (x, y, q25, q75, runs)) in enumerate(zip(a.logs, loaded)):
        label = a.label[i] if a.label else _default_label(spec, runs)
        color = f"C{i % 10}"
        style = dict(marker="o", ms=3) if what == "greedy" else {}
        ax.plot(x, y, color=color, lw=1.2, label=label, **style)
        if q25 is not None:
            ax.fill_between(x, q25, q75, color=color, alpha=0.22, lw=0)
        changes.update(r.change for r in runs if r.change is not None)
    for c in sorted(changes):
        ax.axvline(c, color="k", ls="--", lw=1)
        ax.annotate(f"change at episode {c}", xy=(c, 1), xycoords=("data", "axes fraction"),
                    xytext=(-3, -6), textcoords="offset points", fontsize=8.5,
                    rotation=90, ha="right", va="top")
    if a.log:
        ax.set_yscale("log")
    ax.set_xlabel("episode" if what != "greedy" else "training episodes completed")
    if what == "greedy":
        cap = {m.max_steps for *_, runs in loaded for r in runs for m in r.evals.values()}
        within = f" within {cap.pop()} steps" if len(cap) == 1 else ""
        ax.set_ylabel(f"greedy success rate{within}")
        if not a.log:
            ax.set_ylim(-0.02, 1.02)
    elif what == "ratio":
        ax.set_ylabel("steps / optimal steps" + (f" (rolling median of {a.smooth})"
                                                  if a.smooth > 1 else ""))
    else:
        ax.set_ylabel("episode length (steps)" + (f", rolling median of {a.smooth}"
                                                   if a.smooth > 1 else ""))
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(loc="best", fontsize=9)
    default_title = {"steps": "Episode length per episode",
                     "ratio": "Steps / optimal per episode",
                     "greedy": "Greedy success rate during training"}[what]
    ax.set_title(a.title if a.title is not None else default_title)
    fig.tight_layout()
    figs.save(fig, a.output)
    return 0


if __name__ == "__main__":
    sys.exit(main())

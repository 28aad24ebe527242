"""covplot: episode length per episode, as in the paper's Figures 3-7.

  covplot LOG... -o FIG.png [--log | --linear] [--ratio | --greedy] [--label L]...
          [--smooth W] [--optimal] [--beside-ratio] [--mixed] [--title T]
          [--width PX --height PX | --size WxH]

Each LOG is an LCM log (covtrain's DIR/log.lcm, or the recorded log of a
multi-process run), a run folder holding log.lcm, a folder of seed folders
(FOLDER/SEED/log.lcm): then the median over the seeds is drawn with the
interquartile band (25th to 75th percentile, episode by episode), or a
sweep's folder (covsweep's OUT, or any FOLDER/CONFIG/SEED/log.lcm): one such
curve per configuration, labelled with its grid values (only the sweep's
complete runs). Several LOGs are overlaid, with labels (--label: one per
curve). The episode at which the world changes (the
first episode of phase 1) is marked: a dashed line across the panel when
every curve has that change, else a marker on each curve that has it (a
curve without a change is never crossed by one).

The y axis is logarithmic when the curves span more than a factor of
20 (episode lengths from 2,000 steps down to 5 would squash every late
curve onto the axis), else linear; --log or --linear forces it. The
greedy success rate is linear. The legend sits where it covers no curve,
band, marker or label, else below the panel.

  (default)  steps of each training episode (cut at max_steps when it fails)
  --ratio    steps / optimal steps of the episode's start (1 is optimal)
  --greedy   greedy success rate from COV_EVAL over training episodes

--optimal draws the optimum (the exact minimum number of steps from each
episode's start; the median over seeds) as a line beside the episode
length; --beside-ratio adds a second panel with steps/optimal (1 = optimal)
beside the raw length. Without --title, a single run's figure is titled
with its experiment, overrides and seed.

A folder of seed folders is aggregated only when its runs are seeds of one
configuration (covtools.groups: the same resolved configuration but for the
seed, from scratch); else covplot refuses, unless --mixed. Curves that are
identical before a common change episode (the five experiments with the
same seeds) are drawn once up to the change, with one legend entry.
"""

import argparse
import sys
import warnings
from pathlib import Path

import numpy as np

from . import figs, groups, logs, metrics, sweepdir
from .errors import ArgParser, BadInput, cli

PROG = "covplot"
AUTO_LOG = 20.0     # the y axis is logarithmic when max / min of the curves exceeds this
OPTIMUM_STYLE = dict(color="k", ls=":", lw=1.4)
CHANGE_STYLE = dict(color="0.35", ls="--", lw=1)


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
    scale = ap.add_mutually_exclusive_group()
    scale.add_argument("--log", action="store_true",
                       help="logarithmic y axis (default: when the curves span more than "
                            f"a factor of {AUTO_LOG:g})")
    scale.add_argument("--linear", action="store_true", help="linear y axis")
    ap.add_argument("--label", action="append", default=None,
                    help="legend label, once per LOG in order (default: folder or file name)")
    ap.add_argument("--smooth", type=int, default=1, metavar="W",
                    help="draw the rolling median over W episodes of each curve "
                         "(within each phase; default 1: raw)")
    ap.add_argument("--optimal", action="store_true",
                    help="draw the optimum (exact minimum steps from each episode's start)")
    ap.add_argument("--beside-ratio", action="store_true",
                    help="a second panel beside the raw length: steps/optimal")
    ap.add_argument("--mixed", action="store_true",
                    help="aggregate a folder's runs even when their configurations differ")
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


def _load(spec, what, smooth, mixed=False, paths=None):
    """(x, median, q25, q75 or None, runs) for one LOG argument (or one
    configuration of a sweep: its folder and its runs' logs)."""
    if paths is not None:
        runs = [logs.read_log(p) for p in paths]
        groups.one_configuration(spec, runs, mixed, PROG)
        logs.warn_incomplete(runs)
    elif logs.is_seed_folder(spec):
        runs = [logs.read_log(p) for p in logs.seed_logs(spec)]
        groups.one_configuration(spec, runs, mixed, PROG)
        logs.warn_incomplete(runs)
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
    name = groups.one_configuration(spec, runs, True)[0]
    if len(runs) > 1 or logs.is_seed_folder(spec):
        return f"{name} (median of {len(runs)} seeds, IQR)"
    return f"{name}, seed {runs[0].info.seed}" if runs[0].info else runs[0].label


def _optimal(runs):
    """(x, median over the runs of each episode's optimal steps)."""
    n = max(r.n for r in runs)
    m = np.full((len(runs), n), np.nan)
    for i, r in enumerate(runs):
        o = r.optimal.astype(float)
        o[o < 0] = np.nan
        m[i, :r.n] = o
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        return np.arange(n, dtype=float), np.nanmedian(m, axis=0)


def shared_prefix(loaded):
    """(c, [indices], p) for the curves that are the same (NaN = NaN) at
    every point before a common change episode c, when two or more are: p is
    the number of leading points they share (all those before c, and any
    equal ones after); else (None, [], 0)."""
    changes = {r.change for *_, runs in loaded for r in runs if r.change is not None}
    if len(changes) != 1 or len(loaded) < 2:
        return None, [], 0
    c = changes.pop()
    ref_x, ref_y = loaded[0][0], loaded[0][1]
    before = int(np.count_nonzero(ref_x < c))
    same, p = [0], len(ref_x)
    for i, (x, y, *_rest) in enumerate(loaded[1:], 1):
        k = 0
        while k < min(len(x), len(ref_x)) and x[k] == ref_x[k] and \
                (y[k] == ref_y[k] or (np.isnan(y[k]) and np.isnan(ref_y[k]))):
            k += 1
        if before and k >= before:
            same.append(i)
            p = min(p, k)
    return (c, same, p) if len(same) >= 2 else (None, [], 0)


def _title_of(runs, what):
    """A single run's figure names its experiment (with overrides) and seed."""
    if len(runs) != 1 or runs[0].info is None:
        return None
    info = runs[0].info
    return f"{groups.label(info)}, seed {info.seed}: " + {
        "steps": "episode length", "ratio": "steps / optimal",
        "greedy": "greedy success rate"}[what]


def log_scale(a, what, loaded):
    """Whether the panel's y axis is logarithmic: --log, --linear, else when
    the curves' positive values span more than AUTO_LOG (never for the
    greedy success rate)."""
    if a.log or a.linear:
        return bool(a.log)
    if what == "greedy":
        return False
    vals = np.concatenate([np.asarray(y, float) for _, y, *_ in loaded])
    vals = vals[np.isfinite(vals) & (vals > 0)]
    return vals.size > 0 and vals.max() / vals.min() > AUTO_LOG


WHAT = {"steps": "episode length", "ratio": "steps / optimal", "greedy": "greedy success rate"}


def _title_of_many(loaded, labels, what, a, sweeps=()):
    """Several curves, or a median over seeds: what is drawn, of which
    configurations (or of which sweep's), over how many seeds."""
    names = []
    for i, (*_, runs) in enumerate(loaded):
        name = groups.one_configuration("", runs, True)[0] if runs[0].info else labels[i]
        if name not in names:
            names.append(name)
    shown = ", ".join(names[:3]) + (f" and {len(names) - 3} more" if len(names) > 3 else "")
    if sweeps:
        shown = (", ".join(sweeps) + f": {len(loaded)} configurations"
                 if len(sweeps) == len(set(sweeps)) else shown)
    seeds = sorted({len(runs) for *_, runs in loaded})
    per = (f"median of {seeds[0]} seeds" if len(seeds) == 1 else
           f"median of {seeds[0]}-{seeds[-1]} seeds") + " per episode, interquartile band"
    if seeds == [1]:
        per = "one run each"
    smooth = f", rolling median of {a.smooth}" if a.smooth > 1 and what != "greedy" else ""
    return f"{shown}: {WHAT[what]} ({per}{smooth})"


def draw(ax, a, what, loaded, labels):
    c, same, p = shared_prefix(loaded)
    n_colors = len(loaded)
    marks = []  # (change, x, y, color) of curves with a change
    changes = []
    for i, (x, y, q25, q75, runs) in enumerate(loaded):
        label = labels[i]
        color = f"C{i % 10}"
        style = dict(marker="o", ms=3) if what == "greedy" else {}
        ch = sorted({r.change for r in runs if r.change is not None})
        changes.append(ch)
        x0, y0 = x, y
        if i in same:
            # the shared part once (below), this curve from its last point on
            x, y = x[p - 1:], y[p - 1:]
            if q25 is not None:
                q25, q75 = q25[p - 1:], q75[p - 1:]
        ax.plot(x, y, color=color, lw=1.2, label=label, **style)
        if q25 is not None:
            ax.fill_between(x, q25, q75, color=color, alpha=0.22, lw=0)
        for e in ch:
            k = np.flatnonzero(x0 >= e)
            if k.size and np.isfinite(y0[k[0]]):
                marks.append((e, x0[k[0]], y0[k[0]], color, label))
    if same:
        x, y, q25, q75, runs = loaded[same[0]]
        keep = np.arange(len(x)) < p
        style = dict(marker="o", ms=3) if what == "greedy" else {}
        names = ", ".join(labels[i].split(" (")[0] for i in same)
        # a colour of its own: never the optimum's black nor another curve's
        color = f"C{n_colors % 10}"
        ax.plot(x[keep], y[keep], color=color, lw=1.2,
                label=f"{names}: identical before episode {c}", **style)
        if q25 is not None:
            ax.fill_between(x[keep], q25[keep], q75[keep], color=color, alpha=0.18, lw=0)
    if a.optimal and what == "steps":
        runs = [r for *_, rs in loaded for r in rs]
        ox, oy = _optimal(runs)
        ax.plot(ox, oy, label="optimum (exact minimum from the start)"
                + (", median" if len(runs) > 1 else ""), **OPTIMUM_STYLE)
    if what == "ratio":
        ax.axhline(1.0, label="optimum (steps = optimal)", **OPTIMUM_STYLE)
    every = set.intersection(*(set(ch) for ch in changes)) if changes else set()
    for ch in sorted(set().union(*changes) if changes else ()):
        if ch in every:  # every curve changes there: one line across the panel
            ax.axvline(ch, gid="change-line", **CHANGE_STYLE)
            ax.annotate(f"change at episode {ch}", xy=(ch, 1),
                        xycoords=("data", "axes fraction"), xytext=(-3, -6),
                        textcoords="offset points", fontsize=8.5, rotation=90, ha="right",
                        va="top")
            continue
        # some curves have no change: mark it on those that have it
        at = [m for m in marks if m[0] == ch]
        for m in at:
            ax.plot([m[1]], [m[2]], ls="", marker="v", ms=8, mfc=m[3], mec="k", mew=0.8,
                    zorder=6, gid="change-mark")
        names = ", ".join(m[4].split(" (")[0] for m in at)
        ax.plot([], [], ls="", marker="v", ms=8, mfc="white", mec="k",
                label=f"change at episode {ch} ({names})")
    if log_scale(a, what, loaded):
        ax.set_yscale("log")
    ax.set_xlabel("episode" if what != "greedy" else "training episodes completed")
    if what == "greedy":
        cap = {m.max_steps for *_, runs in loaded for r in runs for m in r.evals.values()}
        within = f" within {cap.pop()} steps" if len(cap) == 1 else ""
        ax.set_ylabel(f"greedy success rate{within}")
        if ax.get_yscale() != "log":
            ax.set_ylim(-0.02, 1.02)
    elif what == "ratio":
        ax.set_ylabel("steps / optimal steps" + (f" (rolling median of {a.smooth})"
                                                  if a.smooth > 1 else ""))
    else:
        ax.set_ylabel("episode length (steps)" + (f", rolling median of {a.smooth}"
                                                   if a.smooth > 1 else ""))
    ax.grid(True, which="both", alpha=0.3)
    fit_legend(ax)


def fit_legend(ax, fontsize=9):
    """A legend no wider than its axes: long labels (a configuration with
    its overrides) are wrapped. A wider legend pushed tight_layout into
    squeezing the panel and covered the curves."""
    import textwrap
    fig = ax.figure
    handles, labels = ax.get_legend_handles_labels()
    width = max(len(s) for s in labels) if labels else 0
    leg = ax.legend(handles, labels, loc="best", fontsize=fontsize)
    r = fig.canvas.get_renderer()
    for _ in range(8):
        lw, aw = leg.get_window_extent(r).width, ax.get_window_extent(r).width
        if lw <= 0.95 * aw or width <= 12:
            break
        width = max(12, min(width - 1, int(width * 0.9 * aw / lw)))
        wrapped = [textwrap.fill(s, width) for s in labels]
        leg = ax.legend(handles, wrapped, loc="best", fontsize=fontsize)
    return leg


LEGEND_SPOTS = ("upper right", "upper left", "lower left", "lower right", "center right",
                "center left", "upper center", "lower center")


def legend_hits(ax, leg, renderer):
    """What the legend covers: the lines (curves, the optimum, the change
    line and markers), the bands and the texts of its axes that its box
    meets, as a list of artists."""
    box = leg.get_window_extent(renderer)
    hits = []
    for line in ax.get_lines():
        if not line.get_visible():
            continue
        xy = line.get_transform().transform(np.asarray(line.get_xydata(), float))
        ok = np.isfinite(xy).all(axis=1)
        if not ok.any():
            continue
        inside = ((xy[:, 0] >= box.x0) & (xy[:, 0] <= box.x1) & (xy[:, 1] >= box.y0)
                  & (xy[:, 1] <= box.y1) & ok)
        if inside.any():
            hits.append(line)
            continue
        if line.get_linestyle() not in ("None", "", " "):
            from matplotlib.path import Path as MPath
            # the segments between the points (a straight line, a sparse curve)
            for seg in np.split(xy, np.flatnonzero(~ok)):
                seg = seg[np.isfinite(seg).all(axis=1)]
                if len(seg) >= 2 and MPath(seg).intersects_bbox(box, filled=False):
                    hits.append(line)
                    break
    for coll in ax.collections:
        for path in coll.get_paths():
            if coll.get_transform().transform_path(path).intersects_bbox(box, filled=True):
                hits.append(coll)
                break
    for text in ax.texts:
        if text.get_text() and text.get_window_extent(renderer).overlaps(box):
            hits.append(text)
    return hits


def place_legends(fig, layout):
    """Moves each panel's legend where it covers nothing it should show (the
    first free spot of LEGEND_SPOTS), else below the panel; layout() lays
    the figure out again after a move."""
    for _ in range(3):
        moved = False
        r = fig.canvas.get_renderer()
        for ax in fig.axes:
            leg = ax.get_legend()
            if leg is None or not legend_hits(ax, leg, r):
                continue
            handles = ax.get_legend_handles_labels()[0]
            labels = [t.get_text() for t in leg.get_texts()]
            size = leg.get_texts()[0].get_fontsize() if labels else 9
            for spot in LEGEND_SPOTS:
                new = ax.legend(handles, labels, loc=spot, fontsize=size)
                if not legend_hits(ax, new, r):
                    break
            else:
                ax.legend(handles, labels, loc="upper center", bbox_to_anchor=(0.5, -0.13),
                          fontsize=size, ncol=2 if len(labels) > 3 else 1, frameon=False)
            moved = True
        if not moved:
            return
        layout()


@cli(PROG)
def main(argv=None):
    a = parse(sys.argv[1:] if argv is None else argv)
    size = figs.size_of(a)
    if a.smooth < 1:
        raise BadInput(f"--smooth {a.smooth}: must be at least 1")
    what = "greedy" if a.greedy else "ratio" if a.ratio else "steps"
    if a.beside_ratio and what != "steps":
        raise BadInput("--beside-ratio goes with the default view (episode length), "
                       "not --ratio or --greedy")
    # a sweep's folder is one curve per configuration
    items, sweeps = [], []
    for s in a.logs:
        if sweepdir.is_sweep(s):
            sweeps.append(Path(s).resolve().name)
            items += [(Path(s) / name, paths, name) for name, paths in sweepdir.configurations(s)]
        else:
            items.append((s, None, None))
    if a.label is not None and len(a.label) != len(items):
        raise BadInput(f"{len(a.label)} --label for {len(items)} curves (a sweep's folder "
                       "gives one curve per configuration): give one per curve")
    loaded = [_load(s, what, a.smooth, a.mixed, paths) for s, paths, _ in items]
    labels = [a.label[i] if a.label else
              (f"{name.replace('+', ', ')} (median of {len(ld[4])} seeds, IQR)" if name
               else _default_label(s, ld[4]))
              for i, ((s, _, name), ld) in enumerate(zip(items, loaded))]
    fig = figs.figure(size)
    views = [what] + (["ratio"] if a.beside_ratio else [])
    for k, view in enumerate(views):
        ax = fig.add_subplot(1, len(views), k + 1)
        ld = loaded if view == what else [_load(s, view, a.smooth, a.mixed, paths)
                                          for s, paths, _ in items]
        draw(ax, a, view, ld, labels)
        if len(views) > 1:
            ax.set_title({"steps": "episode length", "ratio": "steps / optimal"}[view],
                         fontsize=10)
    all_runs = [r for *_, rs in loaded for r in rs]
    default_title = (None if sweeps else _title_of(all_runs, what)) or \
        _title_of_many(loaded, labels, what, a, sweeps)
    if len(views) > 1:
        default_title += " and steps / optimal"
    title = a.title if a.title is not None else default_title
    if len(views) > 1:
        fig.suptitle(title, fontsize=11)
    else:
        fig.axes[0].set_title(title)
    fig.tight_layout()
    place_legends(fig, fig.tight_layout)
    figs.save(fig, a.output)
    return 0


if __name__ == "__main__":
    sys.exit(main())

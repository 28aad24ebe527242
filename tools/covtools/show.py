"""covshow: the field and the drones at one episode, like the paper's Figure 2.

  covshow LOG (--episode N [--episode M ...] | --converged) -o FIG.png
          [--start] [--title T] [--width PX --height PX | --size WxH]
          [--config INI | --field CSV --grid X,Y,Z]   (older logs only)

One panel per episode: the field of interest (FOI), each drone's camera
footprint at the episode's final state (--start: its start state), the cells
seen by two or more drones (overlap) and the FOI cells nobody sees; each
drone's position is marked and labelled with its number and altitude z.
The picture is laid out as the field CSV reads: row = x (down), column = y
(across).

--converged picks one episode per phase: among the phase's last 50 episodes,
the successful one with the lowest steps/optimal (the latest on a tie).

Everything comes from the log: its COV_RUN message gives the grid, the FOI
of each phase and the footprint half-widths per altitude that the simulator
used (no experiment file or field CSV is read; a log copied alone draws the
same picture). A log recorded before COV_RUN existed needs the world named
explicitly: --config INI (the experiment file: grid from [world]
size_x/y/z, phase 0's FOI from [world] field, phase 1's from [change] field
or [world] field) or --field CSV with --grid X,Y,Z; its footprints then
follow the simulator's rule floor(z tan(fov) + 1e-9). With a COV_RUN
message these options are not read (a note says so).
Either way the picture is checked against the log: the FOI's cell count
must equal the message's foi_cells, and the coverage and overlap recomputed
from the final state must equal the message's, else covshow refuses (exit 2).
"""

import re
import sys

import numpy as np

from . import fields, figs, logs, runinfo
from .errors import ArgParser, BadInput, cli
from .runinfo import CH_RUN, NO_RUN

PROG = "covshow"
CONVERGED_WINDOW = 50


def parse(argv):
    import argparse
    ap = ArgParser(prog=PROG, description=__doc__.split("\n\n", 1)[1],
                   formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("log", metavar="LOG", help="log file or run folder holding log.lcm")
    which = ap.add_mutually_exclusive_group(required=True)
    which.add_argument("--episode", action="append", metavar="N",
                       help="episode index (from 0); repeat for side-by-side panels")
    which.add_argument("--converged", action="store_true",
                       help="one panel per phase: a late, successful, near-optimal episode")
    ap.add_argument("-o", "--output", required=True, metavar="FIG.png")
    ap.add_argument("--start", action="store_true", help="draw the start state instead")
    old = ap.add_argument_group("logs recorded before COV_RUN (else not read)")
    src = old.add_mutually_exclusive_group()
    src.add_argument("--config", default=None, metavar="INI", help="the experiment file")
    src.add_argument("--field", default=None, metavar="CSV",
                     help="the FOI for every panel (with --grid)")
    old.add_argument("--grid", default=None, metavar="X,Y,Z",
                     help="grid size, with --field (or to check the --config's)")
    ap.add_argument("--title", default=None)
    figs.add_size_args(ap, None, 620)
    return ap.parse_args(argv)


def parse_grid(s):
    m = re.fullmatch(r"\s*(\d+)\s*,\s*(\d+)\s*,\s*(\d+)\s*", s)
    if not m:
        raise BadInput(f"--grid '{s}': expected X,Y,Z, e.g. 7,7,4")
    g = tuple(int(v) for v in m.groups())
    if g[0] < 1 or g[1] < 1 or g[2] < 2:
        raise BadInput(f"--grid '{s}': need X, Y >= 1 and Z >= 2")
    return g


def parse_episode(s, run):
    try:
        e = int(s)
    except ValueError:
        raise BadInput(f"--episode '{s}': not an integer") from None
    if e not in run.episodes:
        have = sorted(run.episodes)
        span = f"{have[0]}..{have[-1]}" if len(have) == len(range(have[0], have[-1] + 1)) \
            else f"{len(have)} episodes in {have[0]}..{have[-1]}"
        raise BadInput(f"{run.path}: no episode {e} (the log has episodes {span})")
    return e


def converged_episodes(run):
    out = []
    for ph in sorted({int(p) for p in run.phase if p >= 0}):
        eps = [e for e, m in sorted(run.episodes.items()) if m.phase == ph]
        late = eps[-CONVERGED_WINDOW:]
        good = [e for e in late if run.success[e]]
        if not good:
            good = [e for e in eps if run.success[e]][-1:]
        if not good:
            raise BadInput(f"{run.path}: phase {ph} has no successful episode to show")
        key = [(run.ratio[e] if not np.isnan(run.ratio[e]) else np.inf, -e) for e in good]
        out.append(good[min(range(len(good)), key=key.__getitem__)])
    return out


def world_for(args, run, m):
    """(grid, foi array, half-width per altitude, where they came from) for
    message m: from the log's COV_RUN, else (an older log) from the options."""
    info = run.info
    if info is not None:
        ph = info.phases[m.phase]
        return info.grid, ph.foi, ph.half, f"{run.path} ({CH_RUN}, phase {m.phase})"
    grid = parse_grid(args.grid) if args.grid else None
    if args.config:
        exp = fields.Experiment(args.config)
        if grid and grid != exp.grid:
            raise BadInput(f"--grid {args.grid} differs from {args.config}'s "
                           f"{','.join(map(str, exp.grid))}")
        grid = exp.grid
        path = exp.field_paths[1 if m.phase == 1 else 0]
    elif args.field:
        if grid is None:
            raise BadInput(f"{run.path}: {NO_RUN}: --field needs --grid X,Y,Z")
        path = args.field
    else:
        raise BadInput(f"{run.path}: {NO_RUN}: give --config INI, or --field CSV with "
                       "--grid X,Y,Z")
    foi = fields.read_field(path, grid[0], grid[1])
    return grid, foi, fields.half_widths(m.fov_deg, grid[2]), path


def check(run, m, grid, foi, half, path):
    nx, ny, nz = grid
    n = m.n_drones
    for name in ("start", "final"):
        for i in range(n):
            x, y, z = (getattr(m, f"{name}_{c}")[i] for c in "xyz")
            if not (0 <= x < nx and 0 <= y < ny and 1 <= z < nz):
                raise BadInput(f"{run.path}: episode {m.episode}: drone {i}'s {name} position "
                               f"({x},{y},{z}) is outside the grid {nx}x{ny}x{nz}: "
                               "give the right --grid or --config")
    cells = int(foi.sum())
    if cells != m.foi_cells:
        raise BadInput(f"{path}: {cells} FOI cells, but episode {m.episode} of {run.path} "
                       f"has {m.foi_cells} ({m.foi_name}): wrong field")
    final = list(zip(m.final_x, m.final_y, m.final_z))
    _, cov, ovl = runinfo.look(foi, final, half)
    if (cov, ovl) != (m.coverage, m.overlap):
        raise BadInput(f"{path}: with this field and grid the final state of episode "
                       f"{m.episode} covers {cov} cells with overlap {ovl}, but the log says "
                       f"{m.coverage} and {m.overlap}: wrong field or grid")


def draw(ax, run, m, foi, half, start, drone_colors):
    from matplotlib.patches import Rectangle
    nx, ny = foi.shape
    which = "start" if start else "final"
    drones = list(zip(*(getattr(m, f"{which}_{c}") for c in "xyz")))
    count, cov, ovl = runinfo.look(foi, drones, half)
    # cells: column = y across, row = x down (as the CSV reads)
    for x in range(nx):
        for y in range(ny):
            face = "#9fd89a" if foi[x, y] else "white"
            ax.add_patch(Rectangle((y, x), 1, 1, facecolor=face, edgecolor="#bbbbbb", lw=0.6))
            if foi[x, y] and count[x, y] == 0:
                ax.add_patch(Rectangle((y, x), 1, 1, fill=False, hatch="..",
                                       edgecolor="#1b5e20", lw=0))
    for i, (x, y, z) in enumerate(drones):
        h = half[z]
        x0, x1 = max(0, x - h), min(nx, x + h + 1)
        y0, y1 = max(0, y - h), min(ny, y + h + 1)
        c = drone_colors[i % len(drone_colors)]
        ax.add_patch(Rectangle((y0, x0), y1 - y0, x1 - x0, facecolor=c, alpha=0.22, lw=0))
        ax.add_patch(Rectangle((y0 + 0.04, x0 + 0.04), y1 - y0 - 0.08, x1 - x0 - 0.08,
                               fill=False, edgecolor=c, lw=2.2))
    for x in range(nx):
        for y in range(ny):
            if count[x, y] >= 2:
                ax.add_patch(Rectangle((y, x), 1, 1, facecolor="#e53935", alpha=0.55,
                                       hatch="xx", edgecolor="#b71c1c", lw=0))
    for i, (x, y, z) in enumerate(drones):
        c = drone_colors[i % len(drone_colors)]
        ax.plot(y + 0.5, x + 0.5, marker="o", ms=13, mfc=c, mec="black", mew=1.2, zorder=5)
        ax.text(y + 0.5, x + 0.5, str(i), ha="center", va="center", fontsize=8,
                color="white", fontweight="bold", zorder=6)
        right = y >= ny - 2  # keep the label inside the grid near the right edge
        up = x >= 1
        ax.annotate(f"D{i} ({x},{y}) z={z}", xy=(y + 0.5, x + 0.5),
                    xytext=(-9 if right else 9, 9 if up else -9), textcoords="offset points",
                    ha="right" if right else "left", va="bottom" if up else "top",
                    fontsize=8.5, zorder=7,
                    bbox=dict(boxstyle="round,pad=0.2", fc="white", ec=c, alpha=0.9))
    ax.set_xlim(0, ny)
    ax.set_ylim(nx, 0)
    ax.set_aspect("equal")
    ax.set_xticks(np.arange(ny) + 0.5, [str(v) for v in range(ny)])
    ax.set_yticks(np.arange(nx) + 0.5, [str(v) for v in range(nx)])
    ax.xaxis.tick_top()
    ax.xaxis.set_label_position("top")
    ax.set_xlabel("y")
    ax.set_ylabel("x")
    ax.tick_params(length=0, labelsize=8)
    opt = m.optimal_steps if m.optimal_steps >= 0 else "?"
    if start:
        # the start state is not the outcome: say what the episode then did
        state = "start state"
        outcome = (f"then {m.steps} steps to a success (optimal {opt})" if m.success else
                   f"then cut after {m.steps} steps without success (optimal {opt})")
    else:
        state = "final state"
        outcome = (f"{m.steps} steps (optimal {opt}), success" if m.success else
                   f"{m.steps} steps (optimal {opt}), no success (cut)")
    ax.set_title(f"episode {m.episode}, phase {m.phase}: {m.foi_name}, {m.fov_deg:g}\u00b0 FOV\n"
                 f"{state}: coverage {cov}/{int(foi.sum())}, overlap {ovl}\n"
                 f"{outcome}", fontsize=9.5)


@cli(PROG)
def main(argv=None):
    a = parse(sys.argv[1:] if argv is None else argv)
    if a.grid:
        parse_grid(a.grid)  # a malformed --grid is an error whatever the log
    run = logs.read_log(a.log, need_run=False)
    eps = converged_episodes(run) if a.converged else [parse_episode(s, run) for s in a.episode]
    panels = []
    for e in eps:
        m = run.episodes[e]
        grid, foi, half, path = world_for(a, run, m)
        check(run, m, grid, foi, half, path)
        panels.append((m, foi, half))
    given = [o for o, v in (("--config", a.config), ("--field", a.field), ("--grid", a.grid))
             if v]
    if run.info is not None and given:
        print(f"{PROG}: note: {run.path} describes its run ({CH_RUN}): "
              f"{', '.join(given)} not read", file=sys.stderr)
    a._default_size = (max(1, len(panels)) * 520, a._default_size[1])
    size = figs.size_of(a)
    fig = figs.figure(size)
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch
    colors = ["#1565c0", "#ef6c00", "#6a1b9a", "#00897b", "#c2185b"]
    handles = [Patch(fc="#9fd89a", ec="#bbbbbb", label="field of interest"),
               Patch(fc="white", ec="#1b5e20", hatch="..", label="FOI not seen"),
               Patch(fc="#e53935", alpha=0.55, hatch="xx", ec="#b71c1c", label="overlap")]
    n = max(m.n_drones for m, _, _ in panels)
    for i in range(n):
        c = colors[i % len(colors)]
        handles.append(Line2D([], [], marker="o", ls="", mfc=c, mec="black",
                              label=f"drone {i} and footprint", ms=9))
    ncol = min(len(handles), 3 if size[0] < 900 else 5)
    rows = -(-len(handles) // ncol)
    # fixed pixel layout (layout engines misplace titles above top ticks with
    # equal-aspect axes): suptitle, 3 title lines, top ticks and label, legend
    W, H = size
    top_px, bottom_px, left_px, right_px = 124, 26 + 19 * rows, 40, 12
    col_w = W / len(panels)
    avail_w, avail_h = col_w - left_px - right_px, H - top_px - bottom_px
    if avail_w < 40 or avail_h < 40:
        raise BadInput(f"figure {W}x{H} px is too small for {len(panels)} panel(s)")
    for k, (m, foi, half) in enumerate(panels):
        nx, ny = foi.shape
        cell = min(avail_w / ny, avail_h / nx)
        w, h = cell * ny, cell * nx
        x0 = k * col_w + left_px + (avail_w - w) / 2
        y0 = bottom_px + (avail_h - h)  # top-aligned under the titles
        ax = fig.add_axes((x0 / W, y0 / H, w / W, h / H))
        draw(ax, run, m, foi, half, a.start, colors)
    fig.legend(handles=handles, loc="lower center", bbox_to_anchor=(0.5, 4 / H), ncol=ncol,
               fontsize=8.5, frameon=False)
    fig.suptitle(a.title if a.title is not None else str(run.label), fontsize=11,
                 y=1 - 8 / H, va="top")
    figs.save(fig, a.output)
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""covanim: an animation of episodes, step by step: the field, the drones'
camera footprints and their overlaps, side by side (e.g. before and after
learning).

  covanim LOG -o FILE.gif [--episode N]... [--greedy [--ckpt CKPT] [--config INI]]
          [--max-frames F] [--fps R] [--size WxH] [--title T]

LOG is the recorded log of a multi-process run (covrun DIR: DIR/log.lcm, or
the folder): it holds every state the simulator published (COV_STATE), which
is what is drawn. covtrain's logs hold episode summaries only (start and
final state): covanim says so and names the command that records the steps
(scripts/run.sh, or covrun CONFIG --out DIR).

Without --episode: episode 0 (before learning: epsilon near its maximum)
beside the successful episode with the lowest steps/optimal among the last
50 of the run's last phase (after learning), as covshow --converged picks
it. One frame per step; an episode longer than --max-frames (default 100)
is shown every k-th step (its title says so) and one that ends early stays
on its last state. Each panel is checked against the log: the states of an
episode follow one another from step 0, start and end where its COV_EPISODE
summary says, and the coverage and overlap recomputed from the footprints
(the simulator's half-widths, from the COV_RUN message) equal the ones the
simulator published; else covanim refuses (exit 2).

--greedy adds the trained policy: the greedy (epsilon = 0) rollout of the
run's final theta (DIR/theta.ckpt, or --ckpt) from the same start as the
first panel's episode, in the world of the run's last phase, played by the
C simulator and agent cores through covswarm (tools/covswarm), capped at
the evaluation's max_steps; its configuration is DIR/run.ini (covrun writes
it: every override), or --config. Without --episode, --greedy shows episode
0 beside it: the same start before learning and after.

FILE.gif is written with Pillow; FILE.mp4 needs ffmpeg on the PATH. An
existing FILE is replaced only with --force, and never a log or checkpoint.
"""

import argparse
import os
import shutil
import sys
from pathlib import Path

import numpy as np

from . import evlog, figs, lcmtypes, logs, panel, runinfo, safeio
from .errors import ArgParser, BadInput, cli

PROG = "covanim"
CH_STATE = "COV_STATE"
COLORS = panel.COLORS


def parse(argv):
    ap = ArgParser(prog=PROG, description=__doc__.split("\n\n", 1)[1],
                   formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("log", metavar="LOG", help="a covrun log, or its run folder")
    ap.add_argument("-o", "--output", required=True, metavar="FILE.gif")
    ap.add_argument("--force", action="store_true", help="replace an existing FILE")
    ap.add_argument("--episode", action="append", default=None, metavar="N",
                    help="episode to animate (repeat for panels side by side; default: "
                         "the first and a late near-optimal one)")
    ap.add_argument("--greedy", action="store_true",
                    help="add the greedy rollout of the run's final theta from the same start")
    ap.add_argument("--ckpt", default=None, metavar="CKPT",
                    help="with --greedy: the checkpoint (default: the run folder's theta.ckpt)")
    ap.add_argument("--config", default=None, metavar="INI",
                    help="with --greedy: the run's configuration (default: the run folder's "
                         "run.ini)")
    ap.add_argument("--max-frames", type=int, default=100, metavar="F",
                    help="frames at most (longer episodes are shown every k-th step)")
    ap.add_argument("--fps", type=float, default=4.0, metavar="R", help="frames per second")
    ap.add_argument("--title", default=None)
    figs.add_size_args(ap, None, 420)
    return ap.parse_args(argv)


def read_states(path, run, wanted):
    """{episode: [state_t by step]} for the wanted episodes: the simulator's
    (sender -1) states of the log's run, CRC checked, repeats dropped, over
    every segment of the run's log (logs.segments)."""
    state_t = lcmtypes.load_type("state_t")
    want_run = logs._sibling_run_id(path)
    if want_run is None:
        want_run = run.info.run
    got = {e: {} for e in wanted}
    n = 0
    for seg in getattr(run, "segments", None) or [path]:
        n += _read_states_of(seg, state_t, want_run, got)
    if n == 0:
        raise BadInput(f"{path}: no {CH_STATE} message: a covtrain log holds episode summaries "
                       "only; record the steps with covrun (bash scripts/run.sh, or "
                       "covrun CONFIG --out DIR) and animate DIR/log.lcm")
    return got


def _read_states_of(path, state_t, want_run, got):
    """Adds the states of one log segment to got; the number of COV_STATE events."""
    n = 0
    if path.stat().st_size == 0:
        return 0
    log = evlog.Reader(path)  # on past invalid events, as logs.read_log
    try:
        for ev in log:
            if ev.channel != CH_STATE:
                continue
            n += 1
            if not logs._sealed(ev.data):
                continue
            try:
                m = state_t.decode(ev.data)
            except Exception:
                continue
            if m.sender != -1 or m.run != want_run or m.episode not in got:
                continue
            got[m.episode].setdefault(m.step, m)
    except (OSError, ValueError) as e:
        raise BadInput(f"{path}: cannot read as an LCM event log: {e}") from None
    return n


def check_episode(path, run, e, steps):
    """The episode's states in order, checked against its summary and the
    run's world; BadInput naming what disagrees."""
    m = run.episodes[e]
    if not steps:
        raise BadInput(f"{path}: episode {e}: no {CH_STATE} message of it in the log")
    last = max(steps)
    missing = [t for t in range(last + 1) if t not in steps]
    if missing:
        raise BadInput(f"{path}: episode {e}: states of steps {missing[:5]} missing "
                       f"(of 0..{last}): a log with losses")
    seq = [steps[t] for t in range(last + 1)]
    if last != m.steps:
        raise BadInput(f"{path}: episode {e}: states up to step {last}, but its summary has "
                       f"{m.steps} steps")
    first, end = seq[0], seq[-1]
    if (list(first.x), list(first.y), list(first.z)) != \
            (list(m.start_x), list(m.start_y), list(m.start_z)):
        raise BadInput(f"{path}: episode {e}: the first state is not the summary's start")
    if (list(end.x), list(end.y), list(end.z)) != \
            (list(m.final_x), list(m.final_y), list(m.final_z)):
        raise BadInput(f"{path}: episode {e}: the last state is not the summary's final state")
    ph = run.info.phases[m.phase]
    nx, ny, nz = run.info.grid
    for s in seq:
        drones = list(zip(s.x, s.y, s.z))
        if any(not (0 <= x < nx and 0 <= y < ny and 1 <= z < nz) for x, y, z in drones):
            raise BadInput(f"{path}: episode {e} step {s.step}: a drone outside the grid")
        _, cov, ovl = runinfo.look(ph.foi, drones, ph.half)
        if (cov, ovl) != (s.coverage, s.overlap):
            raise BadInput(f"{path}: episode {e} step {s.step}: coverage {cov} and overlap "
                           f"{ovl} from the footprints, but the simulator published "
                           f"{s.coverage} and {s.overlap}")
    return seq


class _State:
    """A state of a rollout, with the fields the panels read of a state_t."""

    def __init__(self, step, pos, coverage, overlap):
        self.step = step
        self.x, self.y, self.z = ([int(p[i]) for p in pos] for i in range(3))
        self.coverage, self.overlap = coverage, overlap


def greedy_rollout(a, run, start):
    """(summary dict, [states]) of the greedy policy of the run's final
    theta from `start` [(x, y, z)], in the world of its last phase."""
    info = run.info
    d = run.path.parent
    ckpt = Path(a.ckpt) if a.ckpt else d / "theta.ckpt"
    config = Path(a.config) if a.config else d / "run.ini"
    if not ckpt.is_file():
        raise BadInput(f"{ckpt}: no checkpoint for --greedy (give --ckpt)")
    if not config.is_file():
        raise BadInput(f"{config}: no configuration for --greedy (covrun writes DIR/run.ini; "
                       "give --config INI, the run's experiment file with its overrides)")
    try:
        import covswarm
    except Exception as e:
        raise BadInput(f"--greedy needs covswarm (tools/covswarm and its C library): {e}") \
            from None
    last = max(run.episodes)
    try:
        env = covswarm.parallel_env(str(config), seed=info.seed, oracle=True)
        policy = covswarm.ThetaPolicy(str(ckpt), env)
        _, infos = env.reset(options={"episode": last, "start": start})
    except Exception as e:  # the C readers' messages (ConfigError, CheckpointError)
        raise BadInput(f"--greedy: {e}") from None
    if (env.world.nx, env.world.ny, env.world.nz, env.n) != (*info.grid, info.drones):
        raise BadInput(f"{config}: not the configuration of {run.path} (grid or drones differ)")
    rng = covswarm.Pcg32.seeded(info.seed, 3)  # the greedy policy's tie draws
    i0 = next(iter(infos.values()))
    seq = [_State(0, env.positions, i0["coverage"], i0["overlap"])]
    success = False
    # capped as the greedy evaluations are (evaluation.max_steps)
    while env.agents and env.t < info.eval_max_steps:
        _, _, terms, _, infos = env.step(policy.actions(env, 0.0, rng))
        i = next(iter(infos.values()))
        seq.append(_State(env.t, env.positions, i["coverage"], i["overlap"]))
        success = any(terms.values())
    return {"phase": env.phase, "steps": env.t, "optimal": i0["optimal_steps"],
            "success": success, "ckpt": ckpt}, seq


def check_rollout(run, phase, seq):
    """The rollout's coverage and overlap against the run message's world."""
    ph = run.info.phases[phase]
    for s in seq:
        _, cov, ovl = runinfo.look(ph.foi, list(zip(s.x, s.y, s.z)), ph.half)
        if (cov, ovl) != (s.coverage, s.overlap):
            raise BadInput(f"--greedy: step {s.step}: coverage {cov} and overlap {ovl} from "
                           f"the log's footprints, {s.coverage} and {s.overlap} from the "
                           "simulator core: not this run's world")


def default_episodes(run):
    from .show import converged_episodes
    return [min(run.episodes), converged_episodes(run)[-1]]


def wrap_title(fig, head, width_px, fontsize):
    """head with its lines wrapped (measured: at ", " where it can) so that
    none is wider than width_px, the panel's column of the picture."""
    r = fig.canvas.get_renderer()
    probe = fig.text(0, 0, "", fontsize=fontsize)

    def fits(line):
        probe.set_text(line)
        return probe.get_window_extent(r).width <= width_px

    out = []
    for line in head.split("\n"):
        cur = ""
        for piece in line.split(", "):
            cand = piece if not cur else f"{cur}, {piece}"
            if cur and not fits(cand):
                out.append(cur + ",")
                cur = piece
            else:
                cur = cand
        out.append(cur)
    probe.remove()
    return "\n".join(out)


def footprints(ph, drones):
    """Each drone's footprint in phase ph's world (the run message's
    half-widths), in drone order."""
    nx, ny = ph.foi.shape
    return [runinfo.footprint(nx, ny, x, y, z, ph.half) for x, y, z in drones]


def frame_image(foi, drones, half):
    """RGB [nx, ny, 3] of the field with the drones' footprints
    (covtools.panel.frame_image)."""
    nx, ny = foi.shape
    return panel.frame_image(foi, [runinfo.footprint(nx, ny, x, y, z, half)
                                   for x, y, z in drones])


@cli(PROG)
def main(argv=None):
    a = parse(sys.argv[1:] if argv is None else argv)
    out = Path(a.output)
    suffix = out.suffix.lower()
    if suffix not in (".gif", ".mp4"):
        raise BadInput(f"{out}: the output must be a .gif or .mp4 file")
    if suffix == ".mp4" and shutil.which("ffmpeg") is None:
        raise BadInput(f"{out}: an MP4 needs ffmpeg on the PATH (or write a .gif)")
    if a.max_frames < 2 or not (0 < a.fps <= 60):
        raise BadInput("--max-frames must be >= 2 and --fps in (0, 60]")
    safeio.check_target(out, a.force)
    run = logs.read_log(a.log)
    if any(ph.random for ph in run.info.phases):
        raise BadInput(f"{run.path}: a run on random fields (field = random): each episode's "
                       f"field is drawn from the seed and is not in the log (covsim fields "
                       f"writes them), so it cannot be drawn")
    if a.episode:
        eps = []
        for s in a.episode:
            from .show import parse_episode
            eps.append(parse_episode(s, run))
    else:
        eps = [min(run.episodes)] if a.greedy else default_episodes(run)
    if (a.ckpt or a.config) and not a.greedy:
        raise BadInput("--ckpt and --config go with --greedy")
    states = read_states(run.path, run, eps)
    panels = [(e, check_episode(run.path, run, e, states[e])) for e in eps]
    greedy = None
    if a.greedy:
        m0 = run.episodes[eps[0]]
        greedy = greedy_rollout(a, run, list(zip(m0.start_x, m0.start_y, m0.start_z)))
        check_rollout(run, greedy[0]["phase"], greedy[1])
        panels.append(("greedy", greedy[1]))

    n_frames = 0
    views = []
    for e, seq in panels:
        stride = max(1, -(-(len(seq) - 1) // (a.max_frames - 1)))
        shown = list(range(0, len(seq), stride))
        if shown[-1] != len(seq) - 1:
            shown.append(len(seq) - 1)
        views.append((e, seq, shown, stride))
        n_frames = max(n_frames, len(shown))

    a._default_size = (max(1, len(panels)) * 400, a._default_size[1])
    W, H = figs.size_of(a)
    fig = figs.figure((W, H))
    from matplotlib import animation
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch
    info = run.info
    artists = []
    col_w = W / len(views)
    heads = []
    for e, seq, shown, stride in views:
        if e == "greedy":
            g = greedy[0]
            outcome = "success" if g["success"] else f"no success within {g['steps']} steps"
            head = (f"greedy policy of {g['ckpt'].name} (after {max(run.episodes) + 1} "
                    f"episodes),\nsame start: {g['steps']} steps (optimal {g['optimal']}), "
                    f"{outcome}")
        else:
            m = run.episodes[e]
            outcome = "success" if m.success else "cut, no success"
            head = (f"episode {e}: {m.steps} steps (optimal {m.optimal_steps}), {outcome}\n"
                    f"epsilon {m.epsilon:.2f}")
        if stride > 1:
            head += f", 1 step in {stride} shown"
        heads.append(wrap_title(fig, head, col_w - 10, 8.5))
    # room for the suptitle and the longest title (70 px held two lines)
    top, bottom = 70 + 13 * max(0, max(h.count("\n") + 1 for h in heads) - 2), 46
    for k, (e, seq, shown, stride) in enumerate(views):
        if e == "greedy":
            ph = info.phases[greedy[0]["phase"]]
        else:
            m = run.episodes[e]
            ph = info.phases[m.phase]
        nx, ny = ph.foi.shape
        cell = min((col_w - 40) / ny, (H - top - bottom) / nx)
        w, h = cell * ny, cell * nx
        ax = fig.add_axes(((k * col_w + 30 + (col_w - 40 - w) / 2) / W, (bottom + (H - top - bottom - h)) / H,
                           w / W, h / H))
        ax.set_title(heads[k], fontsize=8.5)
        artists.append((ph, seq, shown, panel.FieldPanel(ax, ph.foi, ph.drones or info.drones)))

    def update(f):
        changed = []
        for ph, seq, shown, fp in artists:
            t = shown[min(f, len(shown) - 1)]
            s = seq[t]
            drones = list(zip(s.x, s.y, s.z))
            end = " (end)" if t == len(seq) - 1 else ""
            changed += fp.show(drones, footprints(ph, drones),
                               f"step {t}/{len(seq) - 1}{end}: coverage {s.coverage}/"
                               f"{ph.foi_cells}, overlap {s.overlap}, z "
                               + ",".join(str(z) for _, _, z in drones))
        return changed

    handles = [Patch(fc=panel.FOI_COLOR, label="field of interest"),
               Patch(fc=panel.OVERLAP_COLOR, label="overlap")]
    handles += [Line2D([], [], marker="o", ls="", mfc=panel.color(i), mec="black",
                       label=f"drone {i} and footprint")
                for i in range(max(p.drones or info.drones for p in info.phases))]
    fig.legend(handles=handles, loc="lower center", ncol=len(handles), fontsize=8,
               frameon=False, bbox_to_anchor=(0.5, 0.0))
    from . import groups
    fig.suptitle(a.title if a.title is not None else
                 f"{groups.label(info)}, seed {info.seed}: before and after learning",
                 fontsize=10.5, y=1 - 6 / H, va="top")
    update(0)
    ani = animation.FuncAnimation(fig, update, frames=n_frames + max(2, int(a.fps)),
                                  interval=1000 / a.fps, blit=False)
    tmp = out.with_name(f".{out.stem}.{os.getpid()}.tmp{suffix}")
    try:
        if suffix == ".gif":
            writer = animation.PillowWriter(fps=a.fps)
        else:
            writer = animation.FFMpegWriter(fps=a.fps)
        ani.save(str(tmp), writer=writer, dpi=figs.DPI)
        os.replace(tmp, out)
    except OSError as e:
        raise BadInput(f"{out}: cannot write: {e.strerror or e}") from None
    finally:
        figs.pyplot().close(fig)
        if tmp.exists():
            tmp.unlink()
    print(f"{PROG}: {out}: {n_frames} frames, episodes {', '.join(map(str, eps))}"
          + (f" and the greedy rollout ({greedy[0]['steps']} steps)" if greedy else "") + " "
          f"({out.stat().st_size} bytes)", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())

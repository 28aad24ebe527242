"""Reads the COV_RUN, COV_EPISODE and COV_EVAL messages of an LCM event log.

The file is read with covtools.evlog (not lcm.EventLog, which stops at the
first event that is not well-formed): invalid events inside a log are
skipped with a warning and the rest is read; only a torn tail is cut off.
Every other channel (COV_STATE,
COV_ACTION, COV_TD, COV_HEARTBEAT, COV_THETA, ...) is skipped, so a covtrain
log and the recorded log of a multi-process run (covrun) read the same.

The first COV_RUN message describes the run (covtools.runinfo): the grid,
the fields, the footprints, the configuration. It is checked, then every
episode is checked against it; repeats of COV_RUN are ignored. A log without
one (recorded before COV_RUN existed) is refused unless the caller asks for
the episodes alone (need_run=False).

Messages are keyed by their own `episode` field, not by their place in the
file: events of different processes may interleave. Should an episode (or an
evaluation) appear more than once, the message of the lowest sender wins, and
among those the last one in the file.
"""

import re
import sys
import zlib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import errors, evlog, groups, lcmtypes, runinfo
from .errors import BadInput
from .runinfo import CH_RUN
from .metrics import episode_ratio

PROG_NAME = "covtools"
CH_EPISODE = "COV_EPISODE"
CH_EVAL = "COV_EVAL"
LOG_NAME = "log.lcm"
# the configuration's largest experiment.episodes (host/files/config.c)
EPISODES_MAX = 100_000_000


@dataclass
class Run:
    """One training run, as its log tells it."""

    path: Path
    episodes: dict  # episode index -> cov.episode_t
    evals: dict  # training episodes completed -> cov.eval_t
    other_channels: dict = field(default_factory=dict)  # channel -> event count
    info: object = None  # runinfo.RunInfo from the log's COV_RUN (None: an older log)
    segments: list = field(default_factory=list)  # the files read: log.lcm, log.1.lcm, ...

    def __post_init__(self):
        n = max(self.episodes) + 1
        self.n = n
        self.steps = np.full(n, np.nan)
        self.optimal = np.full(n, -1, dtype=np.int64)
        self.success = np.zeros(n, dtype=bool)
        self.epsilon = np.full(n, np.nan)
        self.phase = np.full(n, -1, dtype=np.int64)
        for e, m in self.episodes.items():
            self.steps[e] = m.steps
            self.optimal[e] = m.optimal_steps
            self.success[e] = bool(m.success)
            self.epsilon[e] = m.epsilon
            self.phase[e] = m.phase
        # ratio = steps / optimal_steps, +inf for an episode that did not
        # reach the goal (no ratio below any threshold), NaN when the optimum
        # is unknown (or the episode is missing), exactly as
        # host/learn/trainer.c computes it
        self.ratio = np.full(n, np.nan)
        for e, m in self.episodes.items():
            self.ratio[e] = episode_ratio(m.steps, m.optimal_steps, m.success)
        if self.info is None:  # an older log: the first episode of phase 1
            ph1 = [e for e, m in self.episodes.items() if m.phase == 1]
            self.change = min(ph1) if ph1 else None
        elif self.info.kind == "train" and self.info.change is not None \
                and self.info.change < n:
            self.change = self.info.change
        else:  # no change within the log, or greedy episodes (covtrain --eval)
            self.change = None

    def phase_lo(self, e):
        """First episode of the phase window episode e belongs to."""
        return self.change if self.change is not None and e >= self.change else 0

    @property
    def label(self):
        p = self.path
        if p.name == LOG_NAME and p.parent.name:
            up = p.parent.parent.name
            return f"{up}/{p.parent.name}" if up else p.parent.name
        return p.stem


def resolve(path):
    """A log file, or a run folder holding log.lcm."""
    p = Path(path)
    if p.is_dir():
        if (p / LOG_NAME).is_file():
            return p / LOG_NAME
        raise BadInput(f"{p}: a folder without {LOG_NAME}")
    if not p.exists():
        raise BadInput(f"{p}: no such file")
    if not p.is_file():
        raise BadInput(f"{p}: not a regular file")
    return p


def segments(p):
    """The files of one run's log: a covrun run folder's log.lcm is followed
    by log.1.lcm, log.2.lcm, ... when the recorder was restarted or the run
    resumed (covrun --resume); the run is all of them. Any other file (a
    segment named by itself included) is read alone."""
    p = Path(p)
    out = [p]
    if p.name != LOG_NAME:
        return out
    k = 1
    while (p.parent / f"log.{k}.lcm").is_file():
        out.append(p.parent / f"log.{k}.lcm")
        k += 1
    return out


def _better(new, old):
    """True when message `new` should replace `old` for the same key."""
    return old is None or new.sender <= old.sender


def check_episodes(p, info, episodes):
    """Every episode message agrees with the run message."""
    nx, ny, nz = info.grid
    phases = {m.phase for m in episodes.values()}
    for e in sorted(episodes):
        m = episodes[e]
        where = f"{p}: episode {e}"
        if info.kind == "train":
            want = info.phase_at(e)
            if m.phase != want:
                raise BadInput(f"{where} has phase {m.phase}, but the {CH_RUN} message puts "
                               f"it in phase {want} (change at {info.change})")
        elif len(phases) != 1 or not 0 <= m.phase < len(info.phases):
            raise BadInput(f"{where}: greedy episodes of phases {sorted(phases)}, but the "
                           f"{CH_RUN} message has {len(info.phases)} phase(s)")
        ph = info.phases[m.phase]
        if m.n_drones != (ph.drones or info.drones):
            raise BadInput(f"{where} has {m.n_drones} drones, the {CH_RUN} message "
                           f"{ph.drones or info.drones} in phase {m.phase}")
        if ph.random:
            # each episode its own field: random- and its cells' CRC-32
            if not (re.fullmatch(r"random-[0-9a-f]{8}", m.foi_name) and
                    1 <= m.foi_cells <= nx * ny and m.fov_deg == ph.fov_deg):
                raise BadInput(f"{where}: field {m.foi_name} ({m.foi_cells} cells) at "
                               f"{m.fov_deg:g} degrees, but the {CH_RUN} message's phase "
                               f"{m.phase} draws random fields (random-CRC, 1 .. {nx * ny} "
                               f"cells) at {ph.fov_deg:g} degrees")
        elif (m.foi_name, m.foi_cells, m.fov_deg) != (ph.name, ph.foi_cells, ph.fov_deg):
            raise BadInput(f"{where}: field {m.foi_name} ({m.foi_cells} cells) at "
                           f"{m.fov_deg:g} degrees, but the {CH_RUN} message's phase "
                           f"{m.phase} is {ph.name} ({ph.foi_cells} cells) at "
                           f"{ph.fov_deg:g} degrees")
        for which in ("start", "final"):
            for i, (x, y, z) in enumerate(zip(*(getattr(m, f"{which}_{c}") for c in "xyz"))):
                if not (0 <= x < nx and 0 <= y < ny and 1 <= z < nz):
                    raise BadInput(f"{where}: drone {i}'s {which} position ({x},{y},{z}) is "
                                   f"outside the grid {nx}x{ny}x{nz} of the {CH_RUN} message")


def _sibling_run_id(p):
    """The id in run.id next to the log (covrun writes it), or None."""
    try:
        return int((Path(p).parent / "run.id").read_text().split()[0])
    except (OSError, ValueError, IndexError):
        return None


def _sealed(data):
    """The summary's last field is a CRC-32 of the bytes before it."""
    return len(data) >= 12 and zlib.crc32(data[:-4]) & 0xFFFFFFFF == int.from_bytes(data[-4:],
                                                                                    "big")


def read_log(path, need_run=True):
    """Reads a log, with every later segment of a covrun run (segments()):
    episodes and evaluations are keyed by their episode over all of them, the
    run message is the first segment's, and a later segment must be of the
    same run. BadInput as _read_one for any segment."""
    p = resolve(path)
    segs = segments(p)
    episodes, evals, other, info = _read_one(segs[0], need_run)
    for q in segs[1:]:
        if q.stat().st_size == 0:
            continue  # a segment the recorder opened and never wrote to
        # a recorder restarted mid-run records no new COV_RUN (it is sent once)
        ep2, ev2, ot2, info2 = _read_one(q, need_run=False)
        if info is not None and info2 is not None and (
                info2.run != info.run or info2.seed != info.seed
                or groups.key(info2)[:3] != groups.key(info)[:3]):
            raise BadInput(f"{q}: not a segment of the run of {p} (its {CH_RUN} message is "
                           f"of run {info2.run}, {groups.label(info2)}, seed {info2.seed}; "
                           f"{p}: run {info.run}, {groups.label(info)}, seed {info.seed})")
        for src, dst in ((ep2, episodes), (ev2, evals)):
            for e, m in src.items():
                if _better(m, dst.get(e)):
                    dst[e] = m
        for ch, k in ot2.items():
            other[ch] = other.get(ch, 0) + k
    if info is not None and len(segs) > 1:
        check_episodes(p, info, episodes)
    return Run(path=p, episodes=episodes, evals=evals, other_channels=other, info=info,
               segments=segs)


def _read_one(p, need_run=True):
    """Reads one log file; BadInput (one line, naming the file) when it is missing,
    not an LCM event log, truncated, has no COV_EPISODE message, or (with
    need_run) no valid COV_RUN message. need_run=False: a log without
    COV_RUN gives a Run with info None (a damaged COV_RUN is still refused)."""
    episode_t, eval_t = lcmtypes.load()
    try:
        size = p.stat().st_size
        log = evlog.Reader(p)
    except OSError as e:
        raise BadInput(f"{p}: cannot open: {e.strerror or e}") from None
    episodes, evals, other = {}, {}, {}
    info = None
    want = _sibling_run_id(p)  # covrun's run.id: that run's messages are the log's
    runs = 0
    foreign = 0  # summaries of other runs, skipped
    damaged = 0  # summaries whose CRC-32 fails, skipped
    nevents = 0
    try:
        for ev in log:
            nevents += 1
            if ev.channel == CH_RUN:
                if info is None:  # the first (of this run); repeats are ignored
                    cand = runinfo.decode(ev.data, f"{p}: event {ev.eventnum} on {CH_RUN}")
                    if want is None or cand.run == want:
                        info = cand
                        runs += 1
            elif ev.channel in (CH_EPISODE, CH_EVAL) and not _sealed(ev.data):
                damaged += 1  # a corrupted copy (its CRC-32 fails): never trusted
                continue
            elif ev.channel == CH_EPISODE:
                try:
                    m = episode_t.decode(ev.data)
                except Exception:
                    raise BadInput(
                        f"{p}: event {ev.eventnum} on {CH_EPISODE} is not a cov.episode_t of "
                        "this version (a log recorded by an older version, before the message "
                        "gained a field such as lp_failures, or of other message types)") from None
                if (m.run != want) if want is not None else \
                        (info is not None and m.run != info.run):
                    foreign += 1  # another run on the network (a replay, a second run)
                    continue
                if m.episode < 0:
                    raise BadInput(f"{p}: event {ev.eventnum}: negative episode {m.episode}")
                # no CRC guards a summary: a bit error in its episode number
                # must not size the run's arrays (an episode takes a step)
                if m.episode >= EPISODES_MAX or m.episode >= m.total_steps:
                    raise BadInput(
                        f"{p}: event {ev.eventnum}: episode {m.episode} after "
                        f"{m.total_steps} env steps: a damaged log")
                if _better(m, episodes.get(m.episode)):
                    episodes[m.episode] = m
            elif ev.channel == CH_EVAL:
                try:
                    m = eval_t.decode(ev.data)
                except Exception:
                    raise BadInput(
                        f"{p}: event {ev.eventnum} on {CH_EVAL} is not a cov.eval_t") from None
                if (m.run != want) if want is not None else \
                        (info is not None and m.run != info.run):
                    foreign += 1
                    continue
                if _better(m, evals.get(m.episode)):
                    evals[m.episode] = m
            else:
                other[ev.channel] = other.get(ev.channel, 0) + 1
    except BadInput:
        raise
    except (OSError, ValueError) as e:  # the file changed or vanished under us
        raise BadInput(f"{p}: cannot read as an LCM event log: {e}") from None
    if size == 0:
        raise BadInput(f"{p}: empty file, not an LCM event log")
    if nevents == 0:
        raise BadInput(f"{p}: not an LCM event log (no event found in {size} bytes)")
    if log.skipped:
        # an invalid event (or damaged bytes) inside the log: skipped, the
        # rest is read (a reader that stopped there lost every later episode)
        at, why = log.first_skip
        errors.warn(f"{p}: {log.skipped} invalid event(s) or damaged stretch(es) inside the "
                    f"log skipped (the first at byte {at}: {why}); the {nevents} well-formed "
                    "events around them are read", once=("skipped", str(p)))
    if log.torn:
        # a torn last event (the recorder killed during a write): cut off, the
        # rest of the log is used
        errors.warn(f"{p}: the last event is torn ({log.torn} bytes after the last "
                    f"complete one, at byte {log.end}): cut off", once=("torn", str(p)))
    # a run's episodes follow one another from its first (or the one it
    # resumed at), with gaps only where a message was lost
    if episodes and max(episodes) - min(episodes) + 1 > 2 * len(episodes) + 1000:
        raise BadInput(
            f"{p}: damaged log: episode numbers {min(episodes)} .. {max(episodes)} for only "
            f"{len(episodes)} episode summaries")
    if not episodes and damaged:
        raise BadInput(f"{p}: {damaged} COV_EPISODE/COV_EVAL messages fail their CRC-32 (not "
                       "a whole cov.episode_t or cov.eval_t) and no valid episode remains")
    if damaged:
        errors.warn(f"{p}: {damaged} damaged summaries (CRC-32) skipped",
                    once=("damaged", str(p)))
    if not episodes:
        chans = ", ".join(sorted(other)) or "none"
        raise BadInput(f"{p}: an LCM log without any {CH_EPISODE} message (channels: {chans})")
    if info is None and need_run:
        raise BadInput(f"{p}: {runinfo.NO_RUN}")
    if info is not None:
        check_episodes(p, info, episodes)
    return episodes, evals, other, info


def warn_incomplete(runs):
    """One warning on stderr per run whose log ends before the episodes its
    run message plans (stopped early, killed, or still going): aggregated
    with complete seeds, its convergence counts only the episodes it has."""
    for r in runs:
        if r.info is not None and r.info.kind == "train" and r.n < r.info.episodes:
            errors.warn(f"{r.path}: episodes 0 .. {r.n - 1} of the {r.info.episodes} its run "
                        "planned (stopped early, or still going): counted as it is",
                        once=("short", str(r.path)))


def seed_logs(folder):
    """The logs of a folder of seed runs: FOLDER/*/log.lcm, sorted by name."""
    d = Path(folder)
    if not d.is_dir():
        raise BadInput(f"{d}: not a folder")
    logs = sorted(q / LOG_NAME for q in d.iterdir() if (q / LOG_NAME).is_file())
    if not logs:
        raise BadInput(f"{d}: no seed folders with {LOG_NAME} (expected {d}/SEED/{LOG_NAME})")
    return logs


def is_seed_folder(path):
    """A folder (not a run folder holding log.lcm itself) of seed runs."""
    p = Path(path)
    return p.is_dir() and not (p / LOG_NAME).is_file()

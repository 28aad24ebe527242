"""Reads the COV_EPISODE and COV_EVAL messages of an LCM event log.

The file is read with lcm.EventLog. Every other channel (COV_STATE,
COV_ACTION, COV_TD, COV_HEARTBEAT, COV_THETA, ...) is skipped, so a covtrain
log and the recorded log of a multi-process run (covrun) read the same. Messages are
keyed by their own `episode` field, not by their place in the file: events of
different processes may interleave. Should an episode (or an evaluation)
appear more than once, the message of the lowest sender wins, and among
those the last one in the file.
"""

from dataclasses import dataclass, field
from pathlib import Path

import lcm
import numpy as np

from . import lcmtypes
from .errors import BadInput
from .metrics import episode_ratio

CH_EPISODE = "COV_EPISODE"
CH_EVAL = "COV_EVAL"
LOG_NAME = "log.lcm"
# magic, event number, timestamp, channel length, data length
EVENT_HEADER_BYTES = 4 + 8 + 8 + 4 + 4


@dataclass
class Run:
    """One training run, as its log tells it."""

    path: Path
    episodes: dict  # episode index -> cov.episode_t
    evals: dict  # training episodes completed -> cov.eval_t
    other_channels: dict = field(default_factory=dict)  # channel -> event count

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
        ph1 = [e for e, m in self.episodes.items() if m.phase == 1]
        self.change = min(ph1) if ph1 else None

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


def _better(new, old):
    """True when message `new` should replace `old` for the same key."""
    return old is None or new.sender <= old.sender


def read_log(path):
    """Reads one log; BadInput (one line, naming the file) when it is missing,
    not an LCM event log, truncated, or has no COV_EPISODE message."""
    episode_t, eval_t = lcmtypes.load()
    p = resolve(path)
    try:
        size = p.stat().st_size
        with open(p, "rb"):
            pass
        log = lcm.EventLog(str(p), "r")
    except OSError as e:
        raise BadInput(f"{p}: cannot open: {e.strerror or e}") from None
    episodes, evals, other = {}, {}, {}
    consumed = 0
    nevents = 0
    try:
        for ev in log:
            nevents += 1
            consumed += EVENT_HEADER_BYTES + len(ev.channel.encode()) + len(ev.data)
            if ev.channel == CH_EPISODE:
                try:
                    m = episode_t.decode(ev.data)
                except Exception:
                    raise BadInput(
                        f"{p}: event {ev.eventnum} on {CH_EPISODE} is not a cov.episode_t "
                        "(a log of other message types? rebuild the types?)") from None
                if m.episode < 0:
                    raise BadInput(f"{p}: event {ev.eventnum}: negative episode {m.episode}")
                if _better(m, episodes.get(m.episode)):
                    episodes[m.episode] = m
            elif ev.channel == CH_EVAL:
                try:
                    m = eval_t.decode(ev.data)
                except Exception:
                    raise BadInput(
                        f"{p}: event {ev.eventnum} on {CH_EVAL} is not a cov.eval_t") from None
                if _better(m, evals.get(m.episode)):
                    evals[m.episode] = m
            else:
                other[ev.channel] = other.get(ev.channel, 0) + 1
    except BadInput:
        raise
    except Exception as e:  # the library's own read errors
        raise BadInput(f"{p}: cannot read as an LCM event log: {e}") from None
    finally:
        log.close()
    if size == 0:
        raise BadInput(f"{p}: empty file, not an LCM event log")
    if nevents == 0:
        raise BadInput(f"{p}: not an LCM event log (no event found in {size} bytes)")
    if consumed != size:
        raise BadInput(
            f"{p}: truncated or damaged LCM log: {nevents} complete events end at byte "
            f"{consumed} of {size}")
    if not episodes:
        chans = ", ".join(sorted(other)) or "none"
        raise BadInput(f"{p}: an LCM log without any {CH_EPISODE} message (channels: {chans})")
    return Run(path=p, episodes=episodes, evals=evals, other_channels=other)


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

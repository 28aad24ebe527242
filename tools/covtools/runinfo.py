"""The run a log describes: its COV_RUN message (cov.run_t), checked.

Every log that covtrain writes, and covrun's recorded log, starts with one
COV_RUN message: the configuration after every override (as INI text, with
the overrides as given), the grid, each phase's field of interest, camera
half-angle and footprint half-widths per altitude (from the simulator core,
never recomputed here), the seed, the programs' version and git commit. The
tools work from it alone: no experiment file, field CSV, summary.txt or git.

A message is checked before it is used: its size, its CRC-32 (before the
decoder sees it), the decoding, then every field against its bounds and
against the INI text. Whatever is wrong is one BadInput naming the log, the
event and the field, never a traceback.
"""

import configparser
import io
import math
import zlib
from dataclasses import dataclass

import numpy as np

from . import lcmtypes
from .errors import BadInput

CH_RUN = "COV_RUN"
FORMAT = 1
MAX_BYTES = 60000   # COV_RUN_MAX_BYTES of host/learn/include/cov/learn.h
MAX_SIDE = 255      # the compiled maxima's ceiling (CMakeLists.txt)
MAX_DRONES = 24     # the compiled maxima's ceiling (CMakeLists.txt: 6^n joint actions in 64 bits)
NO_RUN = f"no {CH_RUN} message (recorded by an older version?)"
RANDOM = "random"   # COV_FIELD_RANDOM: a phase of random fields (field = random)


@dataclass
class Phase:
    """The world of one phase, as the simulator core built it."""

    name: str           # field of interest (file name without .csv)
    path: str           # the CSV it was read from, for reference only
    fov_deg: float      # camera half-angle
    foi: np.ndarray     # bool [nx, ny]
    half: tuple         # footprint half-width in cells at each altitude z (half[0] = 0)
    drones: int = 0     # the phase's team (phase 1: [change] drones of config_ini, else
                        # the message's drones: a log written before the key reads the same)
    random: bool = False  # field = random: a new field every episode (each episode's
                          # summary names its own, random-CRC; foi is then empty)

    @property
    def foi_cells(self):
        return int(self.foi.sum())


@dataclass
class RunInfo:
    """A checked cov.run_t."""

    version: str
    commit: str
    run: int                # the run id: the log's summaries of other runs are skipped
    kind: str               # "train" or "eval"
    checkpoint: str         # resumed from (train) or run greedily (eval), "" none
    first_episode: int
    trained_episodes: int
    eval_episodes: int
    name: str
    config_path: str
    overrides: list
    config_text: str
    config: configparser.ConfigParser
    seed: int               # unsigned 64-bit
    grid: tuple             # (nx, ny, nz)
    drones: int
    max_steps: int
    episodes: int
    change: object          # first episode of phase 1, or None
    reward: str
    shaping: float
    eval_every: int
    eval_starts: int
    eval_max_steps: int
    eval_seed: int
    phases: list            # [Phase] (1, or 2 with a change)

    def phase_at(self, episode):
        return 1 if self.change is not None and episode >= self.change else 0

    def setting(self, section, key):
        """A configuration value as the INI text has it."""
        return self.config.get(section, key)


def _u64(v):
    return v % (1 << 64)


def _plain(where, what, s, lines=False):
    for i, ch in enumerate(s):
        o = ord(ch)
        if (o < 0x20 and not (lines and ch == "\n")) or o == 0x7F:
            raise BadInput(f"{where}: {what} holds a control character (0x{o:02x} at {i})")
    return s


def decode(data, where):
    """RunInfo from the bytes of a COV_RUN event; BadInput naming `where`
    (e.g. "LOG: event 0 on COV_RUN") and what is wrong."""
    run_t = lcmtypes.load_run()
    n = len(data)
    if n < 12 or n > MAX_BYTES:
        raise BadInput(f"{where}: {n} bytes, not a cov.run_t (12 to {MAX_BYTES} bytes)")
    want = int.from_bytes(data[-4:], "big")
    if zlib.crc32(data[:-4]) & 0xFFFFFFFF != want:
        raise BadInput(f"{where}: the cov.run_t fails its CRC-32 check (damaged or truncated)")
    buf = io.BytesIO(data)
    try:
        m = run_t.decode(buf)
    except Exception as e:  # another type's fingerprint, or bytes that do not parse
        raise BadInput(f"{where}: not a cov.run_t ({type(e).__name__}: {e}; a log of other "
                       "message types? rebuild the types?)") from None
    if buf.tell() != n:
        raise BadInput(f"{where}: {n - buf.tell()} bytes after the cov.run_t")
    return _check(m, where)


def _check(m, where):
    def bad(field, why):
        raise BadInput(f"{where}: field {field}: {why}")

    if m.format != FORMAT:
        bad("format", f"{m.format}, this reader knows format {FORMAT} (a newer version?)")
    if m.sender != -1 or m.utime != 0 or m.step != 0 or m.seq != 0:
        bad("sender/utime", "expected sender -1 at utime 0, step 0, seq 0")
    if m.kind not in ("train", "eval"):
        bad("kind", f"'{m.kind}' is not train or eval")
    nx, ny, nz = m.nx, m.ny, m.nz
    if not (1 <= nx <= MAX_SIDE and 1 <= ny <= MAX_SIDE and 2 <= nz <= MAX_SIDE):
        bad("nx/ny/nz", f"grid {nx} x {ny} x {nz} outside 1..{MAX_SIDE} (z: 2..{MAX_SIDE})")
    if not 1 <= m.drones <= min(MAX_DRONES, nx * ny * (nz - 1)):
        bad("drones", f"{m.drones} drones on {nx} x {ny} x {nz}")
    if m.max_steps < 1 or m.episodes < 1:
        bad("max_steps/episodes", f"{m.max_steps} and {m.episodes} must be >= 1")
    if m.n_phases not in (1, 2) or (m.n_phases == 2) != (m.change_episode >= 1) or \
            (m.n_phases == 1 and m.change_episode != -1):
        bad("n_phases", f"{m.n_phases} phases with change episode {m.change_episode}")
    if not 0 <= m.episode <= m.episodes or m.trained_episodes < 0 or m.eval_episodes < 0:
        bad("episode", f"first episode {m.episode} of {m.episodes}")
    if m.reward not in ("global", "shaped"):
        bad("reward", f"'{m.reward}' is not global or shaped")
    if not (math.isfinite(m.shaping) and m.shaping >= 0):
        bad("shaping", f"{m.shaping}")
    if m.eval_every < 0 or m.eval_starts < 1 or m.eval_max_steps < 1:
        bad("eval_every/eval_starts/eval_max_steps",
            f"{m.eval_every}, {m.eval_starts}, {m.eval_max_steps}")
    if m.n_overrides < 0 or len(m.overrides) != m.n_overrides:
        bad("n_overrides", f"{m.n_overrides}")
    for f in ("version", "commit", "kind", "checkpoint", "name", "config_path", "reward"):
        _plain(where, f"field {f}", getattr(m, f))
    for i, o in enumerate(m.overrides):
        _plain(where, f"field overrides[{i}]", o)
    _plain(where, "field config_ini", m.config_ini, lines=True)
    for f in ("field_name", "field_path", "fov_deg", "foi_cells", "field", "half"):
        if len(getattr(m, f)) != m.n_phases:
            bad(f, f"{len(getattr(m, f))} entries for {m.n_phases} phases")
    phases = []
    for p in range(m.n_phases):
        name, path = m.field_name[p], m.field_path[p]
        _plain(where, f"field field_name[{p}]", name)
        _plain(where, f"field field_path[{p}]", path)
        fov = m.fov_deg[p]
        if not (math.isfinite(fov) and 0 < fov < 90):
            bad(f"fov_deg[{p}]", f"{fov} degrees is outside (0, 90)")
        rows = m.field[p]
        if len(rows) != nx or any(len(r) != ny for r in rows):
            bad(f"field[{p}]", f"not {nx} rows of {ny} cells")
        foi = np.array(rows, dtype=np.int64).reshape(nx, ny)
        if not np.isin(foi, (0, 1)).all():
            bad(f"field[{p}]", "a cell that is neither 0 nor 1")
        # field = random: the phase has no field of its own (COV_FIELD_RANDOM)
        is_random = name == RANDOM and m.foi_cells[p] == 0
        if not foi.any() and not is_random:
            bad(f"field[{p}]", "no cell of interest")
        if is_random and foi.any():
            bad(f"field[{p}]", "cells of interest in a random field's phase")
        if m.foi_cells[p] != int(foi.sum()):
            bad(f"foi_cells[{p}]", f"{m.foi_cells[p]}, but the field has {int(foi.sum())} cells")
        half = tuple(int(h) for h in m.half[p])
        if len(half) != nz or half[0] != 0 or min(half) < 0:
            bad(f"half[{p}]", f"{half}: expected {nz} half-widths >= 0, 0 at the ground")
        phases.append(Phase(name, path, float(fov), foi.astype(bool), half, random=is_random))
    cp = configparser.ConfigParser(interpolation=None, comment_prefixes=("#",),
                                   inline_comment_prefixes=None, strict=True)
    try:
        cp.read_string(m.config_ini)
    except configparser.Error as e:
        first = str(e).splitlines()[0] if str(e) else type(e).__name__
        bad("config_ini", f"not INI text: {first}")
    # the INI text and the typed fields tell the same run
    checks = [("world", "size_x", nx), ("world", "size_y", ny), ("world", "size_z", nz),
              ("world", "drones", m.drones), ("world", "max_steps", m.max_steps),
              ("experiment", "episodes", m.episodes),
              ("evaluation", "every", m.eval_every), ("evaluation", "starts", m.eval_starts),
              ("evaluation", "max_steps", m.eval_max_steps),
              ("evaluation", "seed", _u64(m.eval_seed)), ("learning", "reward", m.reward)]
    if m.change_episode >= 0:
        checks.append(("change", "episode", m.change_episode))
    for sec, key, v in checks:
        got = cp.get(sec, key, fallback=None)
        if got != str(v):
            bad("config_ini", f"[{sec}] {key} = {got}, but the message says {v}")
    if (m.change_episode >= 0) != cp.has_section("change"):
        bad("config_ini", "[change] disagrees with the change episode")
    for p, sec in enumerate(["world", "change"][:m.n_phases]):
        try:
            fov = float(cp.get(sec, "fov_deg"))
        except (configparser.Error, ValueError):
            fov = None
        if fov != phases[p].fov_deg:
            bad("config_ini", f"[{sec}] fov_deg disagrees with fov_deg[{p}]")
        phases[p].drones = m.drones
        if p == 1 and cp.has_option("change", "drones"):
            n = cp.get("change", "drones")
            if not n.isdigit() or not 1 <= int(n) <= min(MAX_DRONES, nx * ny * (nz - 1)):
                bad("config_ini", f"[change] drones = {n}: not a team on {nx} x {ny} x {nz}")
            phases[p].drones = int(n)
    return RunInfo(
        version=m.version, commit=m.commit, run=m.run, kind=m.kind, checkpoint=m.checkpoint,
        first_episode=m.episode, trained_episodes=m.trained_episodes,
        eval_episodes=m.eval_episodes, name=m.name, config_path=m.config_path,
        overrides=list(m.overrides), config_text=m.config_ini, config=cp, seed=_u64(m.seed),
        grid=(nx, ny, nz), drones=m.drones, max_steps=m.max_steps, episodes=m.episodes,
        change=m.change_episode if m.change_episode >= 0 else None, reward=m.reward,
        shaping=m.shaping, eval_every=m.eval_every, eval_starts=m.eval_starts,
        eval_max_steps=m.eval_max_steps, eval_seed=_u64(m.eval_seed), phases=phases)


def footprint(nx, ny, x, y, z, half):
    """Cells seen by a drone at (x, y, z): the square of half-width half[z]
    (the simulator core's, from the run message), clipped to the grid."""
    h = half[z]
    m = np.zeros((nx, ny), dtype=bool)
    m[max(0, x - h):min(nx, x + h + 1), max(0, y - h):min(ny, y + h + 1)] = True
    return m


def look(foi, drones, half):
    """(seen-by-count array, coverage, overlap) for drones [(x, y, z), ...]."""
    nx, ny = foi.shape
    count = np.zeros((nx, ny), dtype=np.int64)
    for x, y, z in drones:
        count += footprint(nx, ny, x, y, z, half)
    coverage = int(np.count_nonzero(foi & (count >= 1)))
    overlap = int(np.count_nonzero(count >= 2))
    return count, coverage, overlap

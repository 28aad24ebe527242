"""The coverage world of an experiment file as a PettingZoo ParallelEnv.

One agent per drone ("drone_0" ...), each with the 6 actions of the paper
(0 x-1, 1 x+1, 2 y-1, 3 y+1, 4 down, 5 up). Every agent observes every
drone's cell, an (n, 3) array of x, y, z (drone 0 first); with footprint=True
a dict of that ("positions") and the number of cameras that see each ground
cell ("footprint", (nx, ny)). Rewards are the configuration's (Eq. 1, or
shaped), computed by the C simulator core, which also plays each step (the
social convention: drone 0 moves first, a blocked or off-grid move stays).
All agents terminate on a success state and are truncated at max_steps.

Episodes and seeds are the C simulator's: reset(seed=S) seeds the start
stream (S, stream 1) as covtrain does for experiment.seed = S and begins
episode 0; every later reset() draws the next episode's start from the same
stream, in the world of that episode's phase (the experiment's change takes
effect at its episode). The first reset without a seed uses the
configuration's experiment.seed. So episode k's start equals covtrain's and
covrun's episode k start for the same seed, whatever the actions were.
"""

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv

from . import _lib
from .policy import joint_encode

# keyword -> configuration key, the programs' option names (cov/cli.h)
SHORT_KEYS = {"seed": "experiment.seed", "episodes": "experiment.episodes",
              "field": "world.field", "fov": "world.fov_deg", "drones": "world.drones",
              "reward": "learning.reward", "method": "learning.method",
              "max_steps": "world.max_steps"}


def override_items(overrides=None, **keys):
    """The "section.key=value" overrides of a dict {section.key: value} and
    keywords (seed=7, fov=40, world__size_x=9, learning__shaping=0.5)."""
    items = []
    for k, v in dict(overrides or {}).items():
        items.append(f"{k}={_value(v)}")
    for k, v in keys.items():
        key = SHORT_KEYS.get(k) or k.replace("__", ".", 1)
        if "." not in key:
            raise TypeError(f"unknown keyword '{k}': use section__key (e.g. world__fov_deg) "
                            f"or one of {', '.join(sorted(SHORT_KEYS))}")
        items.append(f"{key}={_value(v)}")
    return items


def _value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    return str(v)


class CoverageEnv(ParallelEnv):
    metadata = {"name": "covswarm_v0", "render_modes": ["ansi", "human"], "is_parallelizable": True}

    def __init__(self, config, overrides=(), footprint=False, render_mode=None, oracle=False):
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode {render_mode!r}: one of "
                             f"{self.metadata['render_modes']} or None")
        self.world = _lib.World(config, overrides, oracle=oracle)
        w = self.world
        self.config = str(config)
        self.render_mode = render_mode
        self.footprint = bool(footprint)
        self.n = w.n
        self.max_steps = w.max_steps
        self.possible_agents = [f"drone_{i}" for i in range(w.n)]
        self.agents = []
        low = np.tile(np.array([0, 0, 1], np.int64), (w.n, 1))
        high = np.tile(np.array([w.nx - 1, w.ny - 1, w.nz - 1], np.int64), (w.n, 1))
        pos = spaces.Box(low, high, (w.n, 3), np.int64)
        if self.footprint:
            obs = spaces.Dict({"positions": pos,
                               "footprint": spaces.Box(0, w.n, (w.nx, w.ny), np.uint8)})
        else:
            obs = pos
        self.state_space = spaces.Box(low.reshape(-1), high.reshape(-1), (3 * w.n,), np.int64)
        self._obs_spaces = {a: obs for a in self.possible_agents}
        self._act_spaces = {a: spaces.Discrete(6) for a in self.possible_agents}
        self._seed = w.info.seed
        self._starts = None       # the start stream (C layout), from the first reset
        self.episode = -1
        self.phase = 0
        self.t = 0
        self.positions = None
        self.start = None
        self.optimal = None

    # ---- the PettingZoo API ----
    def observation_space(self, agent):
        return self._obs_spaces[agent]

    def action_space(self, agent):
        return self._act_spaces[agent]

    def reset(self, seed=None, options=None):
        """seed: begin episode 0 of that seed's start stream. options:
        {"episode": k} begins episode k of the current seed's stream (the
        starts of episodes 0 .. k-1 are drawn and skipped, as a resumed C
        run does); {"start": (n, 3) cells} starts there instead of drawing
        (the stream does not advance). Other keys are ignored."""
        options = dict(options or {})  # other keys are ignored (PettingZoo's convention)
        if "start" in options:
            shape = np.shape(options["start"])
            if np.size(options["start"]) != self.n * 3:
                raise ValueError(f"start of shape {shape}: {self.n} drones need one cell "
                                 f"(x, y, z) each, shape ({self.n}, 3)")
        if seed is not None:
            self._seed = int(seed)
            self._starts = None
        if "episode" in options:
            k = int(options["episode"])
            if k < 0:
                raise ValueError(f"episode {k} < 0")
            self._starts = self.world.starts_after(self._seed, k)
            self.episode = k
        else:
            if self._starts is None:
                self._starts = self.world.starts_after(self._seed, 0)
                self.episode = -1
            self.episode += 1
        self.phase = self.world.phase_at(self.episode)
        if "start" in options:
            s = np.asarray(options["start"], np.int64).reshape(self.n, 3)
            self.world.look(self.phase, s)  # raises on an invalid state
            self.positions = s.copy()
        else:
            self.positions, _ = self.world.reset(self.phase, self._starts)
        self.start = self.positions.copy()
        self.optimal = self.world.optimal(self.phase, self.positions) if self.world.oracle \
            else None
        self.t = 0
        self.agents = self.possible_agents[:]
        obs = self._observe()
        info = self._info(None)
        return obs, {a: dict(info) for a in self.agents}

    def step(self, actions):
        if not self.agents:
            raise RuntimeError("the episode is over (or never began): call reset()")
        missing = [a for a in self.agents if a not in actions]
        if missing:
            raise ValueError(f"no action for {', '.join(missing)}: every drone acts each step")
        unknown = [repr(a) for a in actions if a not in self.possible_agents]
        if unknown:
            raise ValueError(f"action for {', '.join(unknown)}: no such agent (the agents are "
                             f"{', '.join(self.possible_agents)})")
        acts = []
        for a in self.possible_agents:
            v = actions[a]
            if not self._act_spaces[a].contains(v) and not (
                    isinstance(v, (int, np.integer)) and 0 <= int(v) < 6):
                raise ValueError(f"{a}: action {v!r} outside 0 .. 5")
            acts.append(int(v))
        joint = joint_encode(acts)
        s2, r, success, truncated = self.world.step(self.phase, self.positions, joint, self.t)
        self.positions = s2
        self.t += 1
        agents = self.agents
        obs = self._observe()
        info = self._info(joint)
        rewards = {a: float(r[i]) for i, a in enumerate(self.possible_agents)}
        terms = {a: success for a in agents}
        truncs = {a: truncated for a in agents}
        infos = {a: dict(info) for a in agents}
        if success or truncated:
            self.agents = []
        return obs, rewards, terms, truncs, infos

    def state(self):
        return self.positions.reshape(-1).copy()

    def render(self):
        """"ansi": the grid as text; "human": the same, printed."""
        if self.render_mode is None or self.positions is None:
            return None
        if self.render_mode == "human":
            print(self._ansi(), end="", flush=True)
            return None
        return self._ansi()

    def close(self):
        pass

    # ---- helpers ----
    def _observe(self):
        pos = self.positions.copy()
        if self.footprint:
            fp = self.world.footprint(self.phase, self.positions)
            return {a: {"positions": pos.copy(), "footprint": fp.copy()} for a in self.agents}
        return {a: pos.copy() for a in self.agents}

    def _info(self, joint):
        cov, ovl, ok = self.world.look(self.phase, self.positions)
        return {"episode": self.episode, "phase": self.phase, "step": self.t,
                "coverage": cov, "overlap": ovl, "success": ok,
                "foi_cells": int(self.world.info.foi_cells[self.phase]),
                "joint": -1 if joint is None else joint,
                "optimal_steps": -1 if self.optimal is None else self.optimal}

    def field(self, phase=None):
        """The field of interest in force (or of a phase), (nx, ny) 0/1."""
        return self.world.field(self.phase if phase is None else phase)

    def _ansi(self):
        """The ground, row x, column y: '#' a cell of interest, '.' not;
        digits: cells seen by that many cameras; letters a, b, ...: drones
        (their altitude after the letter in the legend)."""
        foi = self.field()
        fp = self.world.footprint(self.phase, self.positions)
        rows = []
        for x in range(self.world.nx):
            row = []
            for y in range(self.world.ny):
                c = ("#" if foi[x, y] else ".") if fp[x, y] == 0 else str(min(fp[x, y], 9))
                for i, p in enumerate(self.positions):
                    if p[0] == x and p[1] == y:
                        c = chr(ord("a") + i)
                row.append(c)
            rows.append("".join(row))
        legend = " ".join(f"{chr(ord('a') + i)}=({p[0]},{p[1]},{p[2]})"
                          for i, p in enumerate(self.positions))
        cov, ovl, ok = self.world.look(self.phase, self.positions)
        rows.append(f"episode {self.episode} step {self.t} phase {self.phase}: {legend}  "
                    f"coverage {cov}/{self.world.info.foi_cells[self.phase]} overlap {ovl}"
                    f"{'  success' if ok else ''}")
        return "\n".join(rows) + "\n"


def parallel_env(config, *, footprint=False, render_mode=None, oracle=False, overrides=None,
                 **keys):
    """The ParallelEnv of an experiment file (experiments/*.ini), with
    configuration overrides checked by the C reader exactly as the
    programs' --set: a dict overrides={"world.max_steps": 200} and/or
    keywords (seed=7, fov=40, drones=3, reward="shaped", field="f.csv",
    world__max_steps=200). footprint: observe the footprint map too.
    oracle: build the exact optimal-length oracle (infos' optimal_steps).
    render_mode: "ansi" (render() returns the grid as text) or "human"
    (render() prints it)."""
    return CoverageEnv(config, override_items(overrides, **keys), footprint=footprint,
                       render_mode=render_mode, oracle=oracle)


def env(config, **kw):
    """The same environment as a PettingZoo AEC environment."""
    from pettingzoo.utils.conversions import parallel_to_aec
    return parallel_to_aec(parallel_env(config, **kw))

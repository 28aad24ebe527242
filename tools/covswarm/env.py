"""The coverage world of an experiment file as a PettingZoo ParallelEnv.

One agent per drone ("drone_0" ...), each with the 6 actions of the paper
(0 x-1, 1 x+1, 2 y-1, 3 y+1, 4 down, 5 up). Every agent observes every
drone's cell, an (n, 3) array of x, y, z (drone 0 first); with footprint=True
a dict of that ("positions") and the number of cameras that see each ground
cell ("footprint", (nx, ny)); with per_agent=True each drone's own dict: its
number ("id"), every drone's cell ("positions") and what its own camera sees
("own_map", (nx, ny): 0 outside its footprint, 1 a seen cell not of
interest, 2 a seen cell of interest), and "footprint" with footprint=True.
Rewards are the configuration's (Eq. 1, or shaped), computed by the C
simulator core, which also plays each step (the social convention: drones
move one at a time, drone 0 first; a move off the grid or the altitudes is
clipped, a drone whose target cell is occupied at its turn stays). All
agents terminate on a success state and are truncated at max_steps.

Action masks (action_mask=True: each observation becomes PettingZoo's dict
{"observation": ..., "action_mask": int8 (6,)}; mask_info=True: the same
mask in infos[agent]["action_mask"]) come from the C core (covpy_action_mask,
built on the simulator's own cov_step). A move is masked (0) when it
certainly leaves the drone where it is: clipped at the grid's edge or the
altitudes 1 .. nz-1, or into a cell held by a drone that is still there at
its turn (a drone after it in the order, or one before it that cannot
leave). A move is allowed (1) when it changes the drone's cell for at least
one choice of moves of the drones before it. So for drone 0, which moves
first, 1 means exactly "this move changes its cell"; a later drone's allowed
move may still be blocked by what the drones before it do in the same step
(drone 1 moving where drone 0 moves). A drone with no move left (every move
a certain stay) gets all six allowed: any of them keeps it in place, and a
masked learner always has an action to pick; infos[agent]["stuck"] says so.

Episodes and seeds are the C simulator's: reset(seed=S) seeds the start
stream (S, stream 1) as covtrain does for experiment.seed = S and begins
episode 0; every later reset() draws the next episode's start from the same
stream, in the world of that episode's phase (the experiment's change takes
effect at its episode). The first reset without a seed uses the
configuration's experiment.seed. So episode k's start equals covtrain's and
covrun's episode k start for the same seed, whatever the actions were.
Seeds are integers 0 .. 2^64-1, as for the C programs; anything else (a
float, a string, a bool, a negative number, 2^64) is refused.

An environment can be copied (copy.deepcopy) and pickled (so SuperSuit's
multi-process vector environments work): the copy opens its own C world from
the same configuration file and overrides, checks that it is the same
configuration, and takes over the state (seed, start stream, episode, step,
positions, agents), so it continues exactly as the original would, mid-
episode. close() frees the C world (and a rendering window); a second
close() does nothing, and a finalizer frees what was not closed.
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
SEED_MAX = 2 ** 64 - 1
RENDER_FPS = 4      # covanim's default frame rate
RENDER_SIZE = (420, 480)


def check_seed(seed, what="seed"):
    """seed as an int, if it is one the C programs take: an integer (int or
    numpy integer, not a bool) in 0 .. 2^64-1. Else TypeError or ValueError
    naming it."""
    if isinstance(seed, (bool, np.bool_)) or not isinstance(seed, (int, np.integer)):
        raise TypeError(f"{what} {seed!r} ({type(seed).__name__}): a seed is an integer "
                        f"0 .. 2^64-1, as for the C programs")
    s = int(seed)
    if not 0 <= s <= SEED_MAX:
        raise ValueError(f"{what} {s}: outside 0 .. 2^64-1 (the C programs' seeds)")
    return s


def _check_episode(k):
    if isinstance(k, (bool, np.bool_)) or not isinstance(k, (int, np.integer)):
        raise TypeError(f"options['episode'] {k!r} ({type(k).__name__}): an integer >= 0")
    k = int(k)
    if not 0 <= k < 2 ** 31:
        raise ValueError(f"options['episode'] {k}: outside 0 .. 2^31-1")
    return k


def override_items(overrides=None, **keys):
    """The "section.key=value" overrides of a dict {section.key: value} and
    keywords (seed=7, fov=40, world__size_x=9, learning__shaping=0.5)."""
    items = []
    for k, v in dict(overrides or {}).items():
        if k == "experiment.seed":
            v = check_seed(v, "experiment.seed")
        items.append(f"{k}={_value(v)}")
    for k, v in keys.items():
        key = SHORT_KEYS.get(k) or k.replace("__", ".", 1)
        if "." not in key:
            raise TypeError(f"unknown keyword '{k}': use section__key (e.g. world__fov_deg) "
                            f"or one of {', '.join(sorted(SHORT_KEYS))}")
        if key == "experiment.seed":
            v = check_seed(v, k)
        items.append(f"{key}={_value(v)}")
    return items


def _value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    return str(v)


class CoverageEnv(ParallelEnv):
    metadata = {"name": "covswarm_v0", "render_modes": ["ansi", "human", "rgb_array"],
                "is_parallelizable": True, "render_fps": RENDER_FPS}

    def __init__(self, config, overrides=(), footprint=False, render_mode=None, oracle=False,
                 action_mask=False, mask_info=False, per_agent=False, render_fps=None,
                 render_size=None):
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode {render_mode!r}: one of "
                             f"{self.metadata['render_modes']} or None")
        fps = RENDER_FPS if render_fps is None else render_fps
        if isinstance(fps, bool) or not isinstance(fps, (int, float, np.number)) \
                or not 0 < float(fps) <= 60:
            raise ValueError(f"render_fps {render_fps!r}: frames per second in (0, 60]")
        size = RENDER_SIZE if render_size is None else tuple(render_size)
        if len(size) != 2 or not all(isinstance(v, (int, np.integer)) and 100 <= v <= 4000
                                     for v in size):
            raise ValueError(f"render_size {render_size!r}: (width, height) in pixels, "
                             f"100 .. 4000 each")
        self.world = _lib.World(config, overrides, oracle=oracle)
        self.config = str(config)
        self.render_mode = render_mode
        self.metadata = dict(self.metadata, render_fps=float(fps))
        self.render_size = (int(size[0]), int(size[1]))
        self.footprint = bool(footprint)
        self.action_mask = bool(action_mask)
        self.mask_info = bool(mask_info)
        self.per_agent = bool(per_agent)
        self._setup()
        self._seed = self.world.info.seed
        self._starts = None       # the start stream (C layout), from the first reset
        self.episode = -1
        self.phase = 0
        self.t = 0
        self.positions = None
        self.start = None
        self.optimal = None
        self.optimal_exact = False
        self.agents = []
        self._renderer = None

    def _setup(self):
        """The agents and spaces (from the world and the options)."""
        w = self.world
        self.n = w.n
        self.max_steps = w.max_steps
        self.possible_agents = [f"drone_{i}" for i in range(w.n)]
        low = np.tile(np.array([0, 0, 1], np.int64), (w.n, 1))
        high = np.tile(np.array([w.nx - 1, w.ny - 1, w.nz - 1], np.int64), (w.n, 1))
        pos = spaces.Box(low, high, (w.n, 3), np.int64)
        fp = spaces.Box(0, w.n, (w.nx, w.ny), np.uint8)
        if self.per_agent:
            d = {"id": spaces.Discrete(w.n), "positions": pos,
                 "own_map": spaces.Box(0, 2, (w.nx, w.ny), np.uint8)}
            if self.footprint:
                d["footprint"] = fp
            obs = spaces.Dict(d)
        elif self.footprint:
            obs = spaces.Dict({"positions": pos, "footprint": fp})
        else:
            obs = pos
        if self.action_mask:
            obs = spaces.Dict({"observation": obs,
                               "action_mask": spaces.Box(0, 1, (6,), np.int8)})
        self.state_space = spaces.Box(low.reshape(-1), high.reshape(-1), (3 * w.n,), np.int64)
        self._obs_spaces = {a: obs for a in self.possible_agents}
        self._act_spaces = {a: spaces.Discrete(6) for a in self.possible_agents}

    # ---- copies and pickles ----
    _STATE = ("config", "render_mode", "metadata", "render_size", "footprint", "action_mask",
              "mask_info", "per_agent", "_seed", "episode", "phase", "t", "positions", "start",
              "optimal", "optimal_exact", "agents")

    def __getstate__(self):
        if self.world.closed:
            raise _lib.CovError("the environment is closed: nothing to copy")
        st = {k: getattr(self, k) for k in self._STATE}
        st["world"] = self.world
        st["_starts"] = None if self._starts is None else (self._starts[0], self._starts[1])
        return st

    def __setstate__(self, st):
        starts = st.pop("_starts")
        self.__dict__.update(st)
        self._starts = None if starts is None else _lib.Rng(*starts)
        self.positions = None if self.positions is None else np.array(self.positions)
        self.start = None if self.start is None else np.array(self.start)
        self.agents = list(self.agents)
        self._renderer = None
        self._setup()

    # ---- the PettingZoo API ----
    def observation_space(self, agent):
        return self._obs_spaces[agent]

    def action_space(self, agent):
        return self._act_spaces[agent]

    def reset(self, seed=None, options=None):
        """seed: begin episode 0 of that seed's start stream (an integer
        0 .. 2^64-1). options: {"episode": k} begins episode k of the current
        seed's stream (the starts of episodes 0 .. k-1 are drawn and skipped,
        as a resumed C run does); {"start": (n, 3) cells} starts there
        instead of drawing (the stream does not advance). Other keys are
        ignored."""
        self._open()
        options = dict(options or {})  # other keys are ignored (PettingZoo's convention)
        if seed is not None:
            seed = check_seed(seed)
        if "start" in options:
            shape = np.shape(options["start"])
            if np.size(options["start"]) != self.n * 3:
                raise ValueError(f"start of shape {shape}: {self.n} drones need one cell "
                                 f"(x, y, z) each, shape ({self.n}, 3)")
        k = _check_episode(options["episode"]) if "episode" in options else None
        if seed is not None:
            self._seed = seed
            self._starts = None
        if k is not None:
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
        self.optimal_exact = bool(self.optimal is not None and
                                  self.world.optimal_exact(self.phase, self.positions))
        self.t = 0
        self.agents = self.possible_agents[:]
        obs, infos = self._observe(None)
        if self.render_mode == "human":
            self._human()
        return obs, infos

    def step(self, actions):
        self._open()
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
                    isinstance(v, (int, np.integer)) and not isinstance(v, (bool, np.bool_))
                    and 0 <= int(v) < 6):
                raise ValueError(f"{a}: action {v!r} outside 0 .. 5")
            acts.append(int(v))
        joint = joint_encode(acts)
        s2, r, success, truncated = self.world.step(self.phase, self.positions, joint, self.t)
        self.positions = s2
        self.t += 1
        agents = self.agents
        obs, infos = self._observe(joint)
        rewards = {a: float(r[i]) for i, a in enumerate(self.possible_agents)}
        terms = {a: success for a in agents}
        truncs = {a: truncated for a in agents}
        if success or truncated:
            self.agents = []
        if self.render_mode == "human":
            self._human()
        return obs, rewards, terms, truncs, infos

    def state(self):
        return self.positions.reshape(-1).copy()

    def masks(self):
        """{agent: int8 (6,)}: every drone's action mask in the current
        state (see the module's documentation), and {agent: stuck}."""
        m, _ = self.world.action_mask(self.phase, self.positions)
        stuck = ~m.any(axis=1)
        m[stuck] = 1
        return ({a: m[i].copy() for i, a in enumerate(self.possible_agents)},
                {a: bool(stuck[i]) for i, a in enumerate(self.possible_agents)})

    def render(self):
        """"ansi": the grid as text; "rgb_array": the picture covanim draws
        of the state (uint8 (H, W, 3)); "human": the same picture in a
        window, at metadata["render_fps"] frames per second at most (it is
        also drawn at every reset and step)."""
        if self.render_mode is None or self.positions is None:
            return None
        self._open()
        if self.render_mode == "ansi":
            return self._ansi()
        if self.render_mode == "rgb_array":
            return self._draw()
        self._human()
        return None

    def close(self):
        """Frees the C world and closes a rendering window; a second call
        does nothing. The environment cannot be used after it."""
        r, self._renderer = getattr(self, "_renderer", None), None
        if r is not None:
            r.close()
        w = getattr(self, "world", None)
        if w is not None:
            w.close()
        self.agents = []

    @property
    def closed(self):
        return self.world.closed

    # ---- helpers ----
    def _open(self):
        if self.world.closed:
            raise RuntimeError("the environment is closed (close() was called)")

    def _observe(self, joint):
        pos = self.positions.copy()
        team = self.world.footprint(self.phase, self.positions) if self.footprint else None
        masks, stuck = self.masks() if (self.action_mask or self.mask_info) else (None, None)
        info = self._info(joint)
        obs, infos = {}, {}
        foi = self.field() if self.per_agent else None
        for i, a in enumerate(self.possible_agents):
            if a not in self.agents:
                continue
            if self.per_agent:
                own = self.world.drone_footprint(self.phase, self.positions, i)
                o = {"id": np.int64(i), "positions": pos.copy(),
                     "own_map": (own * (1 + foi)).astype(np.uint8)}
                if team is not None:
                    o["footprint"] = team.copy()
            elif team is not None:
                o = {"positions": pos.copy(), "footprint": team.copy()}
            else:
                o = pos.copy()
            if self.action_mask:
                o = {"observation": o, "action_mask": masks[a]}
            obs[a] = o
            infos[a] = dict(info)
            if self.mask_info:
                infos[a]["action_mask"] = masks[a].copy()
                infos[a]["stuck"] = stuck[a]
        return obs, infos

    def _info(self, joint):
        cov, ovl, ok = self.world.look(self.phase, self.positions)
        return {"episode": self.episode, "phase": self.phase, "step": self.t,
                "coverage": cov, "overlap": ovl, "success": ok,
                "foi_cells": int(self.world.info.foi_cells[self.phase]),
                "joint": -1 if joint is None else joint,
                "optimal_steps": -1 if self.optimal is None else self.optimal,
                "optimal_exact": self.optimal_exact}

    def field(self, phase=None):
        """The field of interest in force (or of a phase), (nx, ny) 0/1."""
        return self.world.field(self.phase if phase is None else phase)

    def _draw(self):
        from .render import Renderer
        if self._renderer is None:
            self._renderer = Renderer(self)
        return self._renderer.frame()

    def _human(self):
        from .render import Renderer
        if self._renderer is None:
            self._renderer = Renderer(self)
        self._renderer.show()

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
                 action_mask=False, mask_info=False, per_agent=False, render_fps=None,
                 render_size=None, **keys):
    """The ParallelEnv of an experiment file (experiments/*.ini), with
    configuration overrides checked by the C reader exactly as the
    programs' --set: a dict overrides={"world.max_steps": 200} and/or
    keywords (seed=7, fov=40, drones=3, reward="shaped", field="f.csv",
    world__max_steps=200). footprint: observe the footprint map too.
    oracle: build the optimal-length oracle (infos' optimal_steps: exact, or
    an admissible lower bound where infos' optimal_exact is False).
    action_mask: observations {"observation", "action_mask"}; mask_info: the
    mask in infos too. per_agent: each drone observes its id and own map.
    render_mode: "ansi" (render() returns the grid as text), "rgb_array"
    (the picture as an array) or "human" (a window); render_fps (default 4)
    and render_size ((width, height) pixels) for the pictures."""
    return CoverageEnv(config, override_items(overrides, **keys), footprint=footprint,
                       render_mode=render_mode, oracle=oracle, action_mask=action_mask,
                       mask_info=mask_info, per_agent=per_agent, render_fps=render_fps,
                       render_size=render_size)


def env(config, **kw):
    """The same environment as a PettingZoo AEC environment."""
    from pettingzoo.utils.conversions import parallel_to_aec
    return parallel_to_aec(parallel_env(config, **kw))

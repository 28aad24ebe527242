"""The team as one Gymnasium agent: the joint action of every drone at once,
for single-agent learners (DQN, PPO, ...).

    import gymnasium, covswarm
    env = gymnasium.make("covswarm/Coverage-v0", config="experiments/exp1-baseline.ini")

(registered when covswarm is imported; gymnasium.make("covswarm:covswarm/
Coverage-v0", ...) imports it first.) JointActionEnv wraps the ParallelEnv
(covswarm.parallel_env, the same keywords): one step applies every drone's
move through the C core, exactly as the ParallelEnv does.

- action: joint="discrete" (default): Discrete(6^n), the C cores' joint
  index A = sum_i a_i 6^i (drone 0 varies fastest, covswarm.joint_decode);
  joint="multidiscrete": MultiDiscrete([6] * n), one move per drone.
- observation: what every drone observes in the ParallelEnv (the (n, 3)
  positions, or with footprint=True the dict of positions and footprint).
- reward: the sum of the drones' rewards (each drone's is in
  info["rewards"]); terminated on a success state, truncated at max_steps.
- info: the ParallelEnv's info (episode, step, coverage, ...) and, with
  action_mask=True, info["action_mask"]: for "multidiscrete" the drones'
  masks one after the other (6 n entries, sb3-contrib's layout), for
  "discrete" the 6^n joint mask, 1 where every drone's move is allowed by
  its own mask (covswarm.CoverageEnv documents the drones' masks, from the
  C core). action_masks() returns the same (MaskablePPO calls it).
"""

import gymnasium
import numpy as np
from gymnasium import spaces

from .env import check_seed, parallel_env
from .policy import joint_decode, joint_encode

ENV_ID = "covswarm/Coverage-v0"
JOINTS = ("discrete", "multidiscrete")


class JointActionEnv(gymnasium.Env):
    def __init__(self, config, joint="discrete", render_mode=None, action_mask=False, **kw):
        if joint not in JOINTS:
            raise ValueError(f"joint {joint!r}: one of {', '.join(JOINTS)}")
        for bad in ("per_agent", "mask_info"):
            if kw.get(bad):
                raise ValueError(f"{bad}: a ParallelEnv option; the joint environment "
                                 "observes the team's state")
        self.par = parallel_env(config, render_mode=render_mode, **kw)
        self.joint = joint
        self.n = self.par.n
        self.with_mask = bool(action_mask)
        self.render_mode = render_mode
        self.metadata = dict(self.par.metadata)
        self.observation_space = self.par.observation_space(self.par.possible_agents[0])
        self.action_space = (spaces.Discrete(6 ** self.n) if joint == "discrete"
                             else spaces.MultiDiscrete([6] * self.n))
        self._mask = None

    @property
    def world(self):
        return self.par.world

    def _moves(self, action):
        if self.joint == "discrete":
            if isinstance(action, np.ndarray) and action.shape == ():
                action = action.item()
            if isinstance(action, (bool, np.bool_)) or not isinstance(action, (int, np.integer)):
                raise ValueError(f"action {action!r}: a joint action 0 .. {6 ** self.n - 1}")
            a = int(action)
            if not 0 <= a < 6 ** self.n:
                raise ValueError(f"action {a}: a joint action 0 .. {6 ** self.n - 1}")
            return joint_decode(self.n, a)
        a = np.asarray(action)
        if a.shape != (self.n,) or not np.issubdtype(a.dtype, np.integer) \
                or (a < 0).any() or (a > 5).any():
            raise ValueError(f"action {action!r}: {self.n} moves 0 .. 5, one per drone")
        return [int(v) for v in a]

    def action_masks(self):
        """The mask of the current state (see the module's documentation)."""
        masks, _ = self.par.masks()
        m = [masks[a] for a in self.par.possible_agents]
        if self.joint == "multidiscrete":
            return np.concatenate(m).astype(bool)
        out = np.ones(6 ** self.n, bool)
        for A in range(6 ** self.n):
            out[A] = all(m[i][ai] for i, ai in enumerate(joint_decode(self.n, A)))
        return out

    def _info(self, infos):
        info = dict(next(iter(infos.values())))
        if self.with_mask:
            info["action_mask"] = self.action_masks()
        return info

    def _obs(self, obs):
        o = obs[self.par.possible_agents[0]]
        return o

    def reset(self, *, seed=None, options=None):
        if seed is not None:
            seed = check_seed(seed)
        super().reset(seed=seed)
        obs, infos = self.par.reset(seed=seed, options=options)
        return self._obs(obs), self._info(infos)

    def step(self, action):
        moves = self._moves(action)
        acts = {a: moves[i] for i, a in enumerate(self.par.possible_agents)}
        obs, rew, term, trunc, infos = self.par.step(acts)
        a0 = self.par.possible_agents[0]
        info = self._info(infos)
        info["rewards"] = dict(rew)
        info["joint"] = joint_encode(moves)
        return (self._obs(obs), float(sum(rew.values())), bool(term[a0]), bool(trunc[a0]),
                info)

    def render(self):
        return self.par.render()

    def close(self):
        self.par.close()


def register():
    """Registers covswarm/Coverage-v0 with Gymnasium (once)."""
    if ENV_ID not in gymnasium.registry:
        gymnasium.register(id=ENV_ID, entry_point="covswarm.joint:JointActionEnv")

"""Policies from a trained theta: the paper's Q functions as numpy arrays
and the joint action the C agent would take.

ThetaPolicy computes every drone's Q(S, .) from the checkpoint's theta in
numpy, in the C core's real type and summation order (so the values are the
C agent's bit for bit), then decides as cov_agent_decide does: with
probability epsilon a uniform joint action, else the welfare-maximising
pure correlated equilibrium when one exists (ties drawn uniformly from the
same PCG32 stream). Only when no pure one exists does the decision need the
correlated-equilibrium LP; the policy then asks the C agent (the same
checkpoint loaded through the binding) with the stream as it was before the
decision, so the joint action and every later draw are still the C agent's.
For the improved method (a factored Q), Q values and decisions come from the
C agent.
"""

import numpy as np

from . import _lib
from .ckpt import read_checkpoint
from .rng import Pcg32, STREAM_EVAL


def joint_encode(actions):
    """A = sum_i a_i 6^i (drone 0 varies fastest)."""
    j = 0
    for i, a in enumerate(actions):
        j += int(a) * 6 ** i
    return j


def joint_decode(n, joint):
    return [joint // 6 ** i % 6 for i in range(n)]


def pure_equilibria(payoff):
    """For payoff (n, 6^n): a boolean per joint action, True where no drone
    gains by changing its own action alone (cov_ce_pure_ok)."""
    n, nj = payoff.shape
    ok = np.ones(nj, bool)
    for i in range(n):
        # joint index A = sum a_d 6^d: in C order the axes are a_{n-1} .. a_0
        qi = payoff[i].reshape((6,) * n)
        axis = n - 1 - i
        ok &= (qi >= qi.max(axis=axis, keepdims=True)).reshape(nj)
    return ok


class ThetaPolicy:
    """The greedy (or epsilon-greedy) policy of a checkpoint, for an
    environment of the same configuration (a CoverageEnv, or its World)."""

    def __init__(self, checkpoint, env):
        self.ckpt = checkpoint if not isinstance(checkpoint, (str, bytes)) and hasattr(
            checkpoint, "theta") else read_checkpoint(checkpoint)
        self.world = getattr(env, "world", env)
        w, c = self.world, self.ckpt
        if (c.n, c.nx, c.ny, c.nz) != (w.n, w.nx, w.ny, w.nz):
            raise _lib.ConfigError(f"{c.path}: checkpoint is for {c.n} drones on {c.nx} x "
                                   f"{c.ny} x {c.nz}; the configuration {w.info.path.decode()} "
                                   f"has {w.n} drones on {w.nx} x {w.ny} x {w.nz}")
        self.n, self.nj = c.n, 6 ** c.n
        self.method = c.method
        self._agent = None
        self.lp_decisions = 0
        # the C reader's checks of a greedy run (covtrain --eval): the world
        # it was trained in must be this one
        self.agent  # noqa: B018
        if self.method == "paper":
            nf = c.nx + c.ny + c.nz
            self._nf = nf
            # theta_j as blocks per joint action: blk[j][A, d nf + f]
            self._blk = c.theta.reshape(c.n, self.nj, c.n * nf)

    def __getstate__(self):
        # the C agent is made again on first use (an Agent is not copied)
        return dict(self.__dict__, _agent=None)

    @property
    def agent(self):
        """The C agent with this checkpoint loaded (made on first use)."""
        if self._agent is None:
            a = _lib.Agent(self.world)
            a.load(self.ckpt.path, learn=False)
            self._agent = a
        return self._agent

    def features(self, state):
        """Offsets of the 3n active features of a state within a joint
        action's block (agent.c's active_features)."""
        s = np.asarray(state, np.int64).reshape(self.n, 3)
        nx, ny, nf = self.ckpt.nx, self.ckpt.ny, self._nf
        off = []
        for d in range(self.n):
            off += [d * nf + s[d, 0], d * nf + nx + s[d, 1], d * nf + nx + ny + s[d, 2]]
        return off

    def q(self, state):
        """Every drone's Q(state, A) over the joint actions: (n, 6^n), in
        the C core's real type (float32 unless built with double)."""
        if self.method != "paper":
            return np.stack([self.agent.q(j, state) for j in range(self.n)])
        off = self.features(state)
        out = np.zeros((self.n, self.nj), self._blk.dtype)
        for k in off:  # q += blk[off[k]] in order, in cov_real, as q_at()
            out += self._blk[:, :, k]
        return out

    def decide(self, state, eps=0.0, rng=None):
        """(joint action, details) for state; rng: a Pcg32, updated (default
        a fresh evaluation stream of seed 1)."""
        if rng is None:
            rng = Pcg32.seeded(1, STREAM_EVAL)
        if self.method != "paper":
            r = _lib.Rng(*rng.pair())
            d = self.agent.decide(state, eps, r)
            rng.state, rng.inc = r[0], r[1]
            return d["joint"], d
        before = rng.copy()
        if rng.uniform() < eps:
            return rng.below(self.nj), {"explored": True, "used_lp": False, "ties": 0}
        payoff = self.q(state).astype(np.float64)
        welfare = np.zeros(self.nj)
        for j in range(self.n):
            welfare = welfare + payoff[j]
        cand = np.flatnonzero((welfare == welfare.max()) & pure_equilibria(payoff))
        if cand.size:
            k = 0 if cand.size == 1 else rng.below(int(cand.size))
            return int(cand[k]), {"explored": False, "used_lp": False, "ties": int(cand.size)}
        # no pure equilibrium: the C agent's LP, from the stream as it was
        r = _lib.Rng(*before.pair())
        d = self.agent.decide(state, eps, r)
        rng.state, rng.inc = r[0], r[1]
        self.lp_decisions += 1
        return d["joint"], d

    def actions(self, env, eps=0.0, rng=None):
        """The action of every live agent of env (a CoverageEnv) in its
        current state, as a dict for env.step()."""
        joint, _ = self.decide(env.positions, eps, rng)
        acts = joint_decode(self.n, joint)
        return {a: acts[i] for i, a in enumerate(env.possible_agents) if a in env.agents}

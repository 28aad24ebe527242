#!/usr/bin/env python3
"""Runs a random policy, or the greedy policy of a trained theta.ckpt, for a
few episodes of an experiment in the covswarm PettingZoo environment, and
prints each episode's length, success and reward.

    python tools/examples/covswarm_rollout.py experiments/exp1-baseline.ini
    python tools/examples/covswarm_rollout.py experiments/exp1-baseline.ini \\
        --ckpt runs/exp1/theta.ckpt --episodes 5 --render
"""

import argparse
import sys

import numpy as np

import covswarm


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("config", help="experiment file (experiments/*.ini)")
    ap.add_argument("--ckpt", help="theta.ckpt of a run of the same configuration "
                    "(default: a uniformly random policy)")
    ap.add_argument("--episodes", type=int, default=3)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--max-steps", type=int, help="episode cap (world.max_steps; a "
                    "checkpoint needs its own, the configuration's)")
    ap.add_argument("--render", action="store_true", help="print the grid at the end of each")
    a = ap.parse_args(argv)
    try:
        over = {} if a.max_steps is None else {"max_steps": a.max_steps}
        env = covswarm.parallel_env(a.config, seed=a.seed,
                                    render_mode="ansi" if a.render else None, **over)
        policy = covswarm.ThetaPolicy(a.ckpt, env) if a.ckpt else None
    except (covswarm.ConfigError, covswarm.CheckpointError) as e:
        print(f"covswarm_rollout: {e}", file=sys.stderr)
        return 2
    rnd = np.random.default_rng(a.seed)
    rng = covswarm.Pcg32.seeded(a.seed, 3)  # the greedy policy's tie-breaks
    for _ in range(a.episodes):
        obs, infos = env.reset()
        total = 0.0
        success = False
        while env.agents:
            if policy:
                actions = policy.actions(env, 0.0, rng)
            else:
                actions = {ag: int(rnd.integers(6)) for ag in env.agents}
            obs, rewards, terms, truncs, infos = env.step(actions)
            total += sum(rewards.values())
            success = any(terms.values())
        print(f"episode {env.episode}: start {env.start.tolist()} -> "
              f"{env.positions.tolist()} in {env.t} steps, "
              f"{'success' if success else 'cut at max_steps'}, reward {total:g}")
        if a.render:
            print(env.render())
    return 0


if __name__ == "__main__":
    sys.exit(main())

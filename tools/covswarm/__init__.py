"""covswarm: the C simulator and agent cores of the coverage drones in Python.

    import covswarm
    env = covswarm.parallel_env("experiments/exp1-baseline.ini", seed=3)
    obs, infos = env.reset()

parallel_env() is a PettingZoo ParallelEnv over the C simulator core
(libcovswarm_c.so, host/capi); env() the same as an AEC environment;
JointActionEnv (registered with Gymnasium as covswarm/Coverage-v0) the team
as one agent acting jointly; read_checkpoint() reads a theta.ckpt into numpy
arrays; ThetaPolicy rolls a trained theta out as the C agent would.
"""

from ._lib import Agent, CovError, ConfigError, World, library_path, maxima
from .ckpt import Checkpoint, CheckpointError, read_checkpoint, write_checkpoint
from .env import CoverageEnv, check_seed, env, parallel_env
from .joint import ENV_ID, JointActionEnv, register
from .policy import ThetaPolicy, joint_decode, joint_encode, pure_equilibria
from .rng import Pcg32

register()

__all__ = ["Agent", "Checkpoint", "CheckpointError", "ConfigError", "CovError", "CoverageEnv",
           "ENV_ID", "JointActionEnv", "Pcg32", "ThetaPolicy", "World", "check_seed", "env",
           "joint_decode", "joint_encode", "library_path", "maxima", "parallel_env",
           "pure_equilibria", "read_checkpoint", "register", "write_checkpoint"]

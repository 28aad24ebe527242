"""python prefix.py PREFIX SITE CONFIG (run by tests/install/run.cmake):
the Python package pip installed into SITE finds the installed PREFIX
(through $COV_PREFIX, or the covtrain on $PATH) with no build folder:
libcovswarm_c.so and the generated LCM types come from PREFIX, and the
environment steps. Prints one "covswarm prefix: ... ok" line."""

import os
import sys
from pathlib import Path

prefix, site, config = (Path(a).resolve() for a in sys.argv[1:4])
assert "COV_BUILD_DIR" not in os.environ, "COV_BUILD_DIR is set"

import covswarm  # noqa: E402
from covtools import lcmtypes  # noqa: E402


def inside(p, d):
    return Path(p).resolve().is_relative_to(d)


for mod in (covswarm, lcmtypes):
    assert inside(mod.__file__, site), f"{mod.__name__} imported from {mod.__file__}, not {site}"
lib = covswarm.library_path()
assert inside(lib, prefix), f"libcovswarm_c.so from {lib}, not {prefix}"
episode_t, _ = lcmtypes.load()
assert inside(sys.modules[episode_t.__module__].__file__, prefix), \
    f"generated types from {sys.modules[episode_t.__module__].__file__}"

env = covswarm.parallel_env(str(config), seed=3)
obs, infos = env.reset(seed=3)
steps = 0
for _ in range(20):
    if not env.agents:
        break
    actions = {a: env.action_space(a).sample() for a in env.agents}
    obs, rewards, terms, truncs, infos = env.step(actions)
    steps += 1
env.close()
assert steps > 0
print(f"covswarm prefix: {lib.name} from the prefix, {steps} steps of {env.metadata['name']} ok")

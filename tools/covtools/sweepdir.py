"""A sweep's folder, as covplot and covexport read it: one curve (or one set
of rows) per configuration.

A sweep folder is covsweep's OUT (it holds sweep.json) or any folder of
configuration folders of seed folders (DIR/CONFIG/SEED/log.lcm, the layout
covreport reads; reproduce.sh's RUNS_DIR is both). With sweep.json, the
configurations and their runs are the plan's, and only sealed runs count
(covsweep's manifest, its files unchanged): a run still going, failed or cut
off is left out, and one warning says how many. OUT/partial/ (runs moved
aside) is never read.

The grid keys are the sweep's --grid keys (sweep.json records them), else
(an older plan, or a folder without one) the override keys whose values
differ between the configurations; a run's value of each is read from its
own log (its COV_RUN message's overrides).
"""

import json
from pathlib import Path

from . import errors, logs
from .errors import BadInput

PLAN = "sweep.json"
PARTIAL = "partial"


def is_sweep(path):
    """A folder of configuration folders (or covsweep's OUT)."""
    p = Path(path)
    if not p.is_dir() or (p / logs.LOG_NAME).is_file():
        return False
    if (p / PLAN).is_file():
        return True
    if any((q / logs.LOG_NAME).is_file() for q in p.iterdir() if q.is_dir()):
        return False  # a folder of seed folders
    return any((q / s / logs.LOG_NAME).is_file() for q in p.iterdir()
               if q.is_dir() and q.name != PARTIAL for s in _dirs(q))


def _dirs(q):
    try:
        return [s.name for s in q.iterdir() if s.is_dir()]
    except OSError:
        return []


def _plan(p):
    try:
        plan = json.loads((p / PLAN).read_text())
        runs = plan["runs"]
        assert isinstance(runs, list) and all(isinstance(r["dir"], str) for r in runs)
        return plan
    except (OSError, ValueError, KeyError, TypeError, AssertionError) as e:
        raise BadInput(f"{p / PLAN}: not a sweep plan ({e})") from None


def configurations(path):
    """[(name, [log paths])] in the sweep's order: each configuration
    folder's runs (with a plan: its sealed runs only)."""
    from .sweep import complete
    p = Path(path)
    out = {}
    if (p / PLAN).is_file():
        plan = _plan(p)
        left = 0
        for r in plan["runs"]:
            name = r["dir"].split("/")[0]
            out.setdefault(name, [])
            if complete(p / r["dir"]) is not None:
                out[name].append(p / r["dir"] / logs.LOG_NAME)
            else:
                left += 1
        if left:
            errors.warn(f"{p}: {left} of the sweep's {len(plan['runs'])} runs are not complete "
                        "(still going, failed or cut off; no valid manifest.json): left out",
                        once=("sweep-left", str(p)))
        out = {k: v for k, v in out.items() if v}
    else:
        for q in sorted(x for x in p.iterdir() if x.is_dir() and x.name != PARTIAL):
            seeds = sorted(s / logs.LOG_NAME for s in q.iterdir()
                           if (s / logs.LOG_NAME).is_file())
            if seeds:
                out[q.name] = seeds
    if not out:
        raise BadInput(f"{p}: a sweep with no complete run yet")
    return list(out.items())


def _override_map(info):
    out = {}
    for o in info.overrides:
        k, _, v = o.partition("=")
        out[k.strip()] = v.strip()
    return out


def grid_keys(path, runs_by_config):
    """The sweep's grid keys: sweep.json's "grid", else the override keys
    whose value differs between the configurations' first runs."""
    p = Path(path)
    if (p / PLAN).is_file():
        grid = _plan(p).get("grid")
        if isinstance(grid, list) and all(isinstance(g, list) and g for g in grid):
            return [str(g[0]) for g in grid]
    firsts = [_override_map(rs[0].info) for _, rs in runs_by_config if rs and rs[0].info]
    keys = []
    for m in firsts:
        for k in m:
            if k not in keys and k != "experiment.seed" and \
                    len({f.get(k) for f in firsts}) > 1:
                keys.append(k)
    return keys


def grid_values(info, keys):
    """A run's value of each grid key, from its run message ("" when the
    run was not made with that key overridden)."""
    m = _override_map(info)
    return [m.get(k, "") for k in keys]

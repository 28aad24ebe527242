"""Finds the Python message classes that lcm-gen generates at build time.

Generated code is never committed: CMake writes it to <build>/python/cov/
(target cov_lcmtypes_py). Where to look, first match wins:

  1. $COV_LCMTYPES_PY   a folder holding cov/episode_t.py
  2. $COV_BUILD_DIR/python
  3. $COV_PREFIX/share/covswarm/python, an installed prefix (cmake --install
     BUILD --prefix PREFIX installs them there)
  4. <repo>/build/python, <repo> being the checkout this package lives in,
     if it is there, else the installed prefix whose bin/ holds the
     covtrain on $PATH
"""

import importlib
import os
import shutil
import sys
from pathlib import Path

from .errors import BadInput

REPO = Path(__file__).resolve().parents[2]

_types = None


PREFIX_PYTHON = Path("share") / "covswarm" / "python"  # cmake/covswarm_install_host.cmake


def path_prefix():
    """The installed prefix of the covtrain on $PATH (PREFIX/bin/covtrain
    beside PREFIX/share/covswarm/python), else None."""
    exe = shutil.which("covtrain")
    if not exe:
        return None
    prefix = Path(exe).resolve().parent.parent
    return prefix if (prefix / PREFIX_PYTHON / "cov").is_dir() else None


def candidates():
    out = []
    if os.environ.get("COV_LCMTYPES_PY"):
        out.append(Path(os.environ["COV_LCMTYPES_PY"]))
    elif os.environ.get("COV_BUILD_DIR"):
        out.append(Path(os.environ["COV_BUILD_DIR"]) / "python")
    elif os.environ.get("COV_PREFIX"):
        out.append(Path(os.environ["COV_PREFIX"]) / PREFIX_PYTHON)
    else:
        out.append(REPO / "build" / "python")
        if not (out[0] / "cov").is_dir() and path_prefix() is not None:
            out.append(path_prefix() / PREFIX_PYTHON)
    return out


def load():
    """Returns the module pair (episode_t, eval_t) of package cov."""
    global _types
    if _types is not None:
        return _types
    tried = candidates()
    for d in tried:
        if (d / "cov" / "episode_t.py").is_file() and (d / "cov" / "eval_t.py").is_file():
            break
    else:
        where = ", ".join(str(d) for d in tried)
        raise BadInput(
            f"cannot find the generated LCM Python types (cov/episode_t.py) in {where}: "
            "build them (ninja -C build cov_lcmtypes_py) or set COV_BUILD_DIR=<build dir>, "
            "COV_PREFIX=<installed prefix> or COV_LCMTYPES_PY=<folder holding cov/>")
    path = str(d)
    if path not in sys.path:
        sys.path.insert(0, path)
    # a 'cov' imported from elsewhere first would shadow the generated one
    mod = sys.modules.get("cov")
    if mod is not None and not any(
            Path(p).resolve() == (d / "cov").resolve() for p in getattr(mod, "__path__", [])):
        for name in [n for n in sys.modules if n == "cov" or n.startswith("cov.")]:
            del sys.modules[name]
    try:
        episode_t = importlib.import_module("cov.episode_t").episode_t
        eval_t = importlib.import_module("cov.eval_t").eval_t
    except Exception as e:  # a half-written or stale generated file
        raise BadInput(f"{d}/cov: cannot import the generated LCM types: {e}") from None
    _types = (episode_t, eval_t)
    return _types


_run_t = None


def load_run():
    """The class run_t of package cov (the COV_RUN message)."""
    global _run_t
    if _run_t is None:
        load()
        try:
            _run_t = importlib.import_module("cov.run_t").run_t
        except Exception as e:  # a build from before COV_RUN, or a stale file
            raise BadInput(f"cannot import the generated LCM type cov/run_t.py ({e}): "
                           "rebuild the types (ninja -C build cov_lcmtypes_py)") from None
    return _run_t


def load_type(name):
    """Any generated class of package cov by its name (e.g. "state_t")."""
    load()
    try:
        return getattr(importlib.import_module(f"cov.{name}"), name)
    except Exception as e:
        raise BadInput(f"cannot import the generated LCM type cov/{name}.py ({e}): "
                       "rebuild the types (ninja -C build cov_lcmtypes_py)") from None

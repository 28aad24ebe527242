"""Every third-party module the Python tools import is a declared
dependency of the package (tools/pyproject.toml) and pinned in
tools/requirements.txt, so that `pip install covtools` gets it."""

import ast
import re
import sys
import tomllib
from importlib.metadata import packages_distributions

from conftest import REPO

TOOLS = REPO / "tools"
OURS = {"covtools", "covswarm", "cov"}  # cov: the LCM types lcm-gen makes


def imported_top_modules():
    mods = {}
    for f in sorted(TOOLS.glob("cov*/**/*.py")):
        for node in ast.walk(ast.parse(f.read_text(), str(f))):
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                names = [node.module]
            else:
                continue
            for n in names:
                mods.setdefault(n.split(".")[0], f.relative_to(REPO))
    return {m: f for m, f in mods.items()
            if m not in sys.stdlib_module_names and m not in OURS}


def norm(name):
    return re.sub(r"[-_.]+", "-", name).lower()


def test_every_imported_package_is_declared_and_pinned():
    meta = tomllib.loads((TOOLS / "pyproject.toml").read_text())
    declared = {norm(re.split(r"[<>=!~ ;\[]", d, maxsplit=1)[0])
                for d in meta["project"]["dependencies"]}
    pins = {norm(l.split("#")[0].split("==")[0].strip())
            for l in (TOOLS / "requirements.txt").read_text().splitlines()
            if l.split("#")[0].strip()}
    dists = packages_distributions()
    mods = imported_top_modules()
    assert "tqdm" in mods  # covsweep's progress bar
    for mod, where in mods.items():
        names = {norm(d) for d in dists.get(mod, [mod])}
        assert names & declared, f"{where} imports {mod}: not in pyproject's dependencies"
        assert names & pins, f"{where} imports {mod}: not pinned in requirements.txt"

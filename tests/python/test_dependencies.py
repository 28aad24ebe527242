"""Every third-party module the Python tools import is a declared
dependency of the package (tools/pyproject.toml) and pinned in
tools/requirements.txt, so that `pip install covtools` gets it."""

import ast
import re
import sys
import tomllib
from pathlib import Path
from importlib.metadata import packages_distributions

from conftest import REPO

TOOLS = REPO / "tools"
OURS = {"covtools", "covswarm", "cov"}  # cov: the LCM types lcm-gen makes
# built from a pinned source instead of pinned in requirements.txt: the
# module's distribution, and the script that pins and builds it
FROM_SOURCE = {"lcm": REPO / "third_party" / "lcm" / "build.sh"}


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
        if mod in FROM_SOURCE:
            continue  # test_lcm_is_the_patched_build
        assert names & pins, f"{where} imports {mod}: not pinned in requirements.txt"


def test_lcm_is_the_patched_build():
    """The lcm module the tools import is LCM's own, built by
    third_party/lcm/build.sh from the version it pins (not PyPI's lcm, whose
    receive path has the bugs the patch fixes)."""
    from importlib.metadata import version
    pins = (TOOLS / "requirements.txt").read_text()
    assert not re.search(r"^lcm\b", pins, re.M), "lcm must not come from PyPI"
    script = FROM_SOURCE["lcm"].read_text()
    tree = re.search(r'^TREE="lcm-([0-9.]+)"', script, re.M).group(1)
    assert version("lcm") == tree
    venv = Path(sys.prefix)
    assert (venv / ".lcm-python.stamp").is_file(), "lcm was not built by build.sh --python"

"""tools/requirements.txt pins exactly; the package declares its commands."""

import re
import tomllib

from conftest import REPO


def test_requirements_are_exact_pins():
    lines = [l.split("#")[0].strip() for l in (REPO / "tools" / "requirements.txt")
             .read_text().splitlines()]
    pins = dict(l.split("==") for l in lines if l)
    assert all(re.fullmatch(r"[A-Za-z0-9_.-]+==[0-9][0-9A-Za-z.]*", f"{k}=={v}")
               for k, v in pins.items())
    # lcm is built from the pinned, patched LCM source (third_party/lcm), not
    # PyPI's (test_dependencies.test_lcm_is_the_patched_build)
    assert "lcm" not in pins
    assert {"numpy", "matplotlib", "pytest"} <= set(pins)


def test_console_scripts():
    meta = tomllib.loads((REPO / "tools" / "pyproject.toml").read_text())
    assert meta["project"]["scripts"].items() >= {
        "covplot": "covtools.plot:main", "covshow": "covtools.show:main",
        "covreport": "covtools.report:main", "covmonitor": "covtools.monitor:main",
        "covsweep": "covtools.sweep:main", "covexport": "covtools.export:main",
        "covanim": "covtools.anim:main"}.items()
    import importlib
    for target in meta["project"]["scripts"].values():
        mod, _, fn = target.partition(":")
        if mod.startswith("covtools."):
            assert callable(getattr(importlib.import_module(mod), fn)), target


def test_installed_versions_match_the_pins():
    from importlib.metadata import version
    lines = [l.split("#")[0].strip() for l in (REPO / "tools" / "requirements.txt")
             .read_text().splitlines()]
    for k, v in (l.split("==") for l in lines if l):
        assert version(k) == v, k

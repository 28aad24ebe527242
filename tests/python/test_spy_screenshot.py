"""scripts/spy-screenshot.sh photographs lcm-spy on a live run that puts
every channel on the bus lcm-spy listens to (before: covrun's default puts
COV_STATE and COV_ACTION on ports of their own, and the 3,000-episode run
was over before the picture, every rate 0), writes where it is told, never
over an existing file, and leaves no Xvfb or java behind."""

import os
import shutil
import subprocess

import pytest

from conftest import REPO, png_size

SCRIPT = REPO / "scripts" / "spy-screenshot.sh"
NEEDS = [shutil.which(t) for t in ("import", "convert", "Xvfb", "java", "unshare")]
pytestmark = pytest.mark.skipif(
    not all(NEEDS) or os.geteuid() != 0 or not (REPO / "build" / "bin" / "covrun").is_file()
    or not (REPO / ".venv" / "bin" / "python").is_file(),
    reason="needs root, ImageMagick, Xvfb, java and the repository's build/ and .venv "
           "(bash scripts/setup.sh --spy)")


def pids(name):
    r = subprocess.run(["pgrep", "-x", name], capture_output=True, text=True)
    return set(r.stdout.split())


def own_covruns(where):
    """covrun processes whose command line names a path under where (the
    script's run folder is there: TMPDIR); another job's covrun on the same
    machine is not this test's business."""
    r = subprocess.run(["pgrep", "-f", f"covrun .*{where}/"], capture_output=True, text=True)
    return set(r.stdout.split())


def test_spy_screenshot_of_a_live_run(tmp_path):
    before = {n: pids(n) for n in ("Xvfb", "java")}
    out = tmp_path / "spy.png"
    r = subprocess.run(["bash", str(SCRIPT), str(out)], capture_output=True, text=True,
                       timeout=300, cwd=tmp_path, env=dict(os.environ, TMPDIR=str(tmp_path)))
    if r.returncode == 77:
        pytest.skip("no network namespace")
    assert r.returncode == 0, r.stdout + r.stderr
    line = next(l for l in r.stdout.splitlines() if "channels on the bus:" in l)
    for ch in ("COV_STATE=", "COV_ACTION=", "COV_EPISODE="):
        assert ch in line, line
    assert png_size(out) == (800, 600)
    for n, had in before.items():
        assert pids(n) <= had, f"{n} left running"
    assert not own_covruns(tmp_path), "covrun left running"
    # an existing file is never replaced; only a PNG is written
    stamp = out.stat().st_mtime_ns
    r = subprocess.run(["bash", str(SCRIPT), str(out)], capture_output=True, text=True,
                       timeout=60, cwd=tmp_path)
    assert r.returncode == 2 and "exists" in r.stderr and out.stat().st_mtime_ns == stamp
    r = subprocess.run(["bash", str(SCRIPT), str(tmp_path / "x.txt")], capture_output=True,
                       text=True, timeout=60, cwd=tmp_path)
    assert r.returncode == 2 and ".png" in r.stderr and not (tmp_path / "x.txt").exists()

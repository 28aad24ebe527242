"""experiments/reproduce.sh (a covsweep) never deletes a folder it did not
make, and leaves the tracked docs/ alone unless asked to --publish."""

import hashlib
import os
import subprocess
import sys
from pathlib import Path


from conftest import BUILD, REPO

SCRIPT = REPO / "experiments" / "reproduce.sh"


def docs_digest():
    h = hashlib.sha256()
    for p in sorted((REPO / "docs").rglob("*")):
        if p.is_file():
            h.update(str(p.relative_to(REPO)).encode() + b"\0" + p.read_bytes())
    return h.hexdigest()


def reproduce(*args, seeds="1 2", cwd=REPO):
    env = dict(os.environ, COV_BUILD_DIR=str(BUILD), COV_SEEDS=seeds, COV_JOBS="2",
               COV_VENV=str(Path(sys.executable).parent.parent), COV_IMPROVED="0")
    return subprocess.run(["bash", str(SCRIPT), *map(str, args)], capture_output=True,
                          text=True, env=env, timeout=900, cwd=cwd)


def test_refuses_a_folder_of_other_files(tmp_path):
    mine = tmp_path / "results"
    mine.mkdir()
    (mine / "paper-draft.md").write_text("do not lose me\n")
    before = docs_digest()
    r = reproduce(mine)
    assert r.returncode == 2, r.stdout + r.stderr
    assert "not a sweep's" in r.stderr
    assert [p.name for p in mine.iterdir()] == ["paper-draft.md"]
    assert (mine / "paper-draft.md").read_text() == "do not lose me\n"
    assert docs_digest() == before


def test_reproduces_into_its_own_folder_and_continues(tmp_path):
    out = tmp_path / "rep"
    before = docs_digest()
    r = reproduce(out)
    assert r.returncode == 0, r.stdout + r.stderr
    assert docs_digest() == before, "docs/ changed without --publish"
    assert (out / "sweep.json").is_file() and (out / "results.md").is_file()
    assert (out / "report.md").is_file()
    figs = sorted(p.name for p in (out / "figures").iterdir())
    assert "all-linear.png" in figs and "exp5-fov-foi3-field.png" in figs
    for exp in ("exp1-baseline", "exp5-fov-foi3"):
        assert sorted(p.name for p in (out / exp).iterdir()) == ["seed-01", "seed-02"]
    text = (out / "results.md").read_text()
    assert "5 experiments x 2 seeds" in text and "covsweep" in text
    assert "](figures/all-linear.png)" in text or "figures/all-linear.png" in text
    logs = {p: p.stat().st_mtime_ns for p in out.glob("*/seed-*/log.lcm")}
    assert len(logs) == 10
    # the same command again: nothing is trained again
    r = reproduce(out)
    assert r.returncode == 0, r.stdout + r.stderr
    assert {p: p.stat().st_mtime_ns for p in out.glob("*/seed-*/log.lcm")} == logs
    assert docs_digest() == before
    # other seeds into the same folder: another sweep, refused
    r = reproduce(out, seeds="1 2 3")
    assert r.returncode == 2 and "another sweep" in r.stderr, r.stderr


def test_bad_usage():
    r = reproduce("--bogus")
    assert r.returncode == 2 and "unknown option --bogus" in r.stderr
    r = reproduce("a", "b")
    assert r.returncode == 2 and "one RUNS_DIR" in r.stderr


def test_relative_folder_is_the_callers(tmp_path):
    """RUNS_DIR relative to the folder the script is run from (before, the
    script changed into the repository first and the runs landed there)."""
    r = reproduce("rel-out", seeds="1", cwd=tmp_path)
    assert r.returncode == 0, r.stdout + r.stderr
    assert (tmp_path / "rel-out" / "sweep.json").is_file()
    assert (tmp_path / "rel-out" / "results.md").is_file()
    assert not (REPO / "rel-out").exists()

"""experiments/ablation.sh: checks its sets and variants before it writes
anything and writes a table of every variant run into its own folder
unless asked to --publish (docs/ stays untouched); it and the other
scripts that train into a runs folder (experiments/runs-dir.sh) refuse bad
usage and folders they did not make, which are kept as they were."""

import os
import re
import subprocess

import pytest

from conftest import BUILD, REPO

SCRIPT = REPO / "experiments" / "ablation.sh"


def run_script(name, *args, cwd, **env):
    e = dict(os.environ, COV_BUILD_DIR=str(BUILD), **env)
    return subprocess.run(["bash", str(REPO / "experiments" / f"{name}.sh"), *map(str, args)],
                          capture_output=True, text=True, env=e, timeout=300, cwd=cwd)


def ablation(*args, cwd, **env):
    return run_script("ablation", *args, cwd=cwd, **env)


@pytest.mark.parametrize("name", ["ablation", "scale", "fields", "change"])
def test_usage_and_folders(tmp_path, name):
    r = run_script(name, "--bogus", cwd=tmp_path)
    assert r.returncode == 2 and f"{name}: unknown option '--bogus'" in r.stderr
    r = run_script(name, "a", "b", cwd=tmp_path)
    assert r.returncode == 2 and "one RUNS_DIR at most" in r.stderr
    r = run_script(name, "--help", cwd=tmp_path)
    assert r.returncode == 0 and "--publish" in r.stdout and "RUNS_DIR" in r.stdout
    mine = tmp_path / "results"
    mine.mkdir()
    (mine / "notes.txt").write_text("my notes\n")
    r = run_script(name, "results", cwd=tmp_path)
    assert r.returncode == 2 and "did not make" in r.stderr and str(mine) in r.stderr
    assert sorted(p.name for p in mine.iterdir()) == ["notes.txt"]
    assert (mine / "notes.txt").read_text() == "my notes\n"
    f = tmp_path / "file"
    f.write_text("x")
    r = run_script(name, f, cwd=tmp_path)
    assert r.returncode == 2 and "not a folder" in r.stderr and f.read_text() == "x"


def test_bad_sets_and_variants(tmp_path):
    r = ablation("--help", cwd=tmp_path)
    assert r.returncode == 0 and "no-gap" in r.stdout
    for env, said in (({"COV_VARIANTS": "full bogus"}, "unknown variant 'bogus'"),
                      ({"COV_SETS": "nine"}, "unknown set 'nine'"),
                      ({"COV_FIELDS": "0"}, "expected a positive integer"),
                      ({"COV_SEEDS": "1 x"}, "seed 'x'"),
                      ({"COV_SEEDS": " "}, "COV_SEEDS is empty")):
        r = ablation("new", cwd=tmp_path, **env)
        assert r.returncode == 2 and said in r.stderr, (env, r.stderr)
        assert not (tmp_path / "new").exists()


def test_a_small_table(tmp_path):
    docs = REPO / "docs" / "results-ablation.md"
    before = docs.read_bytes() if docs.exists() else None
    # a folder whose path holds a blank: the jobs take it whole, nothing is
    # made outside it
    r = ablation("my abl", cwd=tmp_path, COV_SETS="three", COV_FIELDS="1", COV_SEEDS="1",
                 COV_VARIANTS="full no-gap", COV_JOBS="2")
    assert r.returncode == 0, r.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["my abl"]
    md = (tmp_path / "my abl" / "results-ablation.md").read_text()
    rows = [l for l in md.splitlines() if l.startswith("| three |")]
    assert [l.split("|")[2].strip() for l in rows] == ["full", "no-gap"]
    for l in rows:
        cells = [c.strip() for c in l.split("|")[1:-1]]
        assert cells[2] == "1"  # runs: 1 field x 1 seed
        assert re.fullmatch(r"[01]\.\d{3} \([01]\.\d{3}\)", cells[3]), cells
    # the no-gap runs are trained without the map (improved.view = 0): their
    # checkpoint is refused by the set's own configuration, and taken with
    # the variant's override
    ini = tmp_path / "my abl" / "three-1.ini"
    ck = tmp_path / "my abl" / "no-gap" / "three-1" / "seed-1" / "theta.ckpt"
    ev = lambda *a: subprocess.run([str(BUILD / "bin" / "covtrain"), str(ini), *a, "--eval", "5",
                                    "--ckpt", str(ck)], capture_output=True, text=True, timeout=60)
    r = ev()
    assert r.returncode == 2 and "improved.view" in r.stderr, r.stderr
    r = ev("--set", "improved.view=0")
    assert r.returncode == 0, r.stderr
    # a second call trains nothing again and writes the same table
    r = ablation("my abl", cwd=tmp_path, COV_SETS="three", COV_FIELDS="1", COV_SEEDS="1",
                 COV_VARIANTS="full no-gap")
    assert r.returncode == 0, r.stderr
    md2 = (tmp_path / "my abl" / "results-ablation.md").read_text()
    assert "this call trained none: every run was complete" in md2
    assert "2 runs trained this time, 2 at a time" in md
    strip = lambda t: re.sub(r"; (\d+ s of wall time for the \d+ runs trained this time, \d+ at a time|"
                             r"this call trained none: every run was complete)\)", "", t)
    assert strip(md2) == strip(md)
    assert (docs.read_bytes() if docs.exists() else None) == before

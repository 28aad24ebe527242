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


def test_scale_zero_shot_set(tmp_path):
    """scale.sh's eight set: one team per seed trained on random fields
    (the experiment's own field only by --field random on the command line),
    then every target field evaluated with the same checkpoint; the table's
    rows say zero-shot and docs/ stays untouched."""
    docs = REPO / "docs" / "results-scale.md"
    before = docs.read_bytes()
    env = dict(COV_SETS="eight", COV_SEEDS="1", COV_EPISODES8="2", COV_FIELDS_BIG="2",
               COV_FRESH="4")
    r = run_script("scale", "z", cwd=tmp_path, **env)
    assert r.returncode == 0, r.stderr
    out = tmp_path / "z"
    for k in (1, 2):
        ini = (out / f"eight-{k}.ini").read_text()
        # the file is the target field's experiment (an evaluation of it
        # takes no random-field key), the training's terms are field-free
        assert f"field = fields/eight-{k}.csv" in ini and "[fields]" not in ini, ini
        assert "cells = 0" in ini and "unseen = 1" in ini and "recent = 6" in ini, ini
        assert "trained on random fields of 4 .. 8 parts" in ini
        fixed = (out / f"eight-{k}" / "seed-1" / "fixed.txt").read_text()
        fresh = (out / f"eight-{k}" / "seed-1" / "fresh.txt").read_text()
        assert f"(eight-{k}, 45 deg): 50 greedy episodes" in fixed, fixed
        assert f"(eight-{k}, 45 deg): 4 greedy episodes" in fresh, fresh
    # trained once: field 2 has the training's summary, no run of its own
    s1 = (out / "eight-1" / "seed-1" / "summary.txt").read_text()
    assert (out / "eight-2" / "seed-1" / "summary.txt").read_text() == s1
    assert not (out / "eight-2" / "seed-1" / "theta.ckpt").exists()
    assert re.search(r"^episodes: 2$", s1, re.M), s1
    assert "field: random (every phase; parts 4 .. 8" in s1, s1
    md = (out / "results-scale.md").read_text()
    rows = [l for l in md.splitlines() if l.startswith("| eight |")]
    assert [l.split("|")[5].strip() for l in rows] == [
        f"eight-{k} (zero-shot: trained on random fields of 4 .. 8 parts)" for k in (1, 2)], rows
    assert re.search(r"\*fresh\*: 4 other\s+starts \(`covtrain CONFIG --eval 4 ", md), md
    # a second call trains and evaluates nothing again
    r = run_script("scale", "z", cwd=tmp_path, **env)
    assert r.returncode == 0, r.stderr
    assert "this call trained none" in (out / "results-scale.md").read_text()
    assert (out / "eight-1" / "seed-1" / "summary.txt").read_text() == s1
    assert docs.read_bytes() == before

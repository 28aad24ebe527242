"""experiments/improved.sh never deletes or reuses a folder it did not make,
takes paths as the caller's, and writes its table into its runs folder
unless asked to --publish (docs/ stays untouched)."""

import os
import subprocess

from conftest import BUILD, REPO

SCRIPT = REPO / "experiments" / "improved.sh"


def improved(*args, cwd, **env):
    e = dict(os.environ, COV_BUILD_DIR=str(BUILD), **env)
    return subprocess.run(["bash", str(SCRIPT), *map(str, args)], capture_output=True,
                          text=True, env=e, timeout=300, cwd=cwd)


def test_a_users_folder_is_refused_and_kept(tmp_path):
    mine = tmp_path / "results"
    mine.mkdir()
    (mine / "notes.txt").write_text("my notes\n")
    r = improved("results", cwd=tmp_path)
    assert r.returncode == 2, r.stderr
    assert "did not make" in r.stderr and str(mine) in r.stderr
    assert (mine / "notes.txt").read_text() == "my notes\n"
    assert sorted(p.name for p in mine.iterdir()) == ["notes.txt"]


def test_a_file_in_place_of_the_folder_is_refused(tmp_path):
    f = tmp_path / "out"
    f.write_text("x")
    r = improved(f, cwd=tmp_path)
    assert r.returncode == 2 and "not a folder" in r.stderr
    assert f.read_text() == "x"


def test_bad_usage(tmp_path):
    r = improved("--bogus", cwd=tmp_path)
    assert r.returncode == 2 and "unknown option '--bogus'" in r.stderr
    r = improved("a", "b", cwd=tmp_path)
    assert r.returncode == 2 and "one RUNS_DIR at most" in r.stderr
    r = improved("--help", cwd=tmp_path)
    assert r.returncode == 0 and "--publish" in r.stdout and "RUNS_DIR" in r.stdout


def test_table_goes_into_its_own_folder(tmp_path):
    # a folder of its own (its marker) with the runs' summaries of one cell:
    # the table is written there, docs/results-improved.md is not touched
    out = tmp_path / "imp"
    seed = out / "exp1-baseline-500" / "improved" / "seed-01"
    seed.mkdir(parents=True)
    (out / ".improved-runs").touch()
    r = subprocess.run([str(BUILD / "bin" / "covtrain"), str(REPO / "experiments/exp1-baseline.ini"),
                        "--out", str(seed), "--episodes", "20", "--method", "improved",
                        "--quiet", "--force"], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    docs = REPO / "docs" / "results-improved.md"
    before = docs.read_bytes()
    r = improved("imp", cwd=tmp_path, COV_TABLE_ONLY="1")
    assert docs.read_bytes() == before
    assert r.returncode == 0, r.stderr
    assert (out / "results-improved.md").is_file()
    assert "exp1-baseline-500" in (out / "results-improved.md").read_text()


def test_table_only_without_the_runs_folder(tmp_path):
    r = improved("nothing-here", cwd=tmp_path, COV_TABLE_ONLY="1")
    assert r.returncode == 2, r.stderr
    assert len(r.stderr.splitlines()) == 1 and "Traceback" not in r.stderr, r.stderr
    assert str(tmp_path / "nothing-here") in r.stderr
    assert not (tmp_path / "nothing-here").exists()


def test_targets_without_data_say_so(tmp_path):
    # every seed's summary lacks the greedy evaluation (and, for one, the
    # wall time): the cells show "-", the targets "no data", no traceback
    out = tmp_path / "imp"
    out.mkdir()
    (out / ".improved-runs").touch()
    cells = {"exp1-baseline-500": 500, "exp6-three-drones": 2000, "exp7-four-drones": 5000}
    for run, eps in cells.items():
        for s in (1, 2):
            d = out / run / "improved" / f"seed-{s:02d}"
            d.mkdir(parents=True)
            wall = "" if run == "exp7-four-drones" else "wall_s: 1.5\n"
            (d / "summary.txt").write_text(f"episodes: {eps}\n{wall}lp_failures: 0\n")
    r = improved("imp", cwd=tmp_path, COV_TABLE_ONLY="1")
    assert r.returncode == 0, r.stderr
    assert "Traceback" not in r.stderr
    text = (out / "results-improved.md").read_text()
    assert "| exp1-baseline-500 | improved | 500 | 2 | - | - | n/a | 1.50 (1.50) | 0 |" in text
    targets = [l for l in text.split("## The issue's targets")[1].splitlines()
               if l.startswith("| ") and not l.startswith("| target")]
    assert len(targets) == 6, targets
    judged = "| 3 drones: a run under 30 s with the oracle (slowest seed) | exp6-three-drones " \
        "| 1.5 s | yes |"
    # the 3-drone runs' wall time is known: that target alone is judged
    assert judged in targets, targets
    assert all(l.endswith("| no data |") for l in targets if l != judged), targets
    assert "| exp1-baseline-500 | - at - | no data |" in text
    assert "| exp7-four-drones | - s | no data |" in text
    # no covbench ce figures in the folder: the step target has no data
    assert "| 4 drones: one env step <= 20 us (covbench ce step_us_n4) | exp7-four-drones | - " \
        "| no data |" in text


def test_step_target_from_the_bench_figures(tmp_path):
    # the step cost comes from covbench-ce.txt (three runs' lines): the
    # median against 20 us, met or not; the figures in their own table
    for values, met in (("17.2 25.0 18.1", "yes"), ("19.0 21.5 20.5", "NO")):
        out = tmp_path / f"imp-{met}"
        out.mkdir()
        (out / ".improved-runs").touch()
        lines = "".join(f"step_us_n4: {v}\ndecision_us_n4: 9.5\n" for v in values.split())
        (out / "covbench-ce.txt").write_text(lines + "not a figure\n")
        r = improved(out.name, cwd=tmp_path, COV_TABLE_ONLY="1")
        assert r.returncode == 0, r.stderr
        text = (out / "results-improved.md").read_text()
        med = sorted(float(v) for v in values.split())[1]
        assert (f"| 4 drones: one env step <= 20 us (covbench ce step_us_n4) | exp7-four-drones "
                f"| {med:.2f} us (3 runs) | {met} |") in text, text
        assert f"| `step_us_n4` | {med:.3f} us | " in text, text
        assert "| `decision_us_n4` | 9.500 us | 9.500, 9.500, 9.500 |" in text, text

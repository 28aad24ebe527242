"""covplot and covexport on a sweep's folder (they exited 2, "no seed
folders", where covreport worked): a curve, or rows, per configuration, each
grid key a CSV column of its own; covsweep draws the sweep's figure."""

import csv
import io
import json
import shutil
import subprocess
import sys

import numpy as np
import pytest

from conftest import COVTRAIN, EXPERIMENTS, REPO, png_size, run_tool

CONFIGS = ["exp1-baseline+learning.alpha=0.1", "exp1-baseline+learning.alpha=0.2"]


@pytest.fixture(scope="module")
def grid_sweep(tmp_path_factory):
    out = tmp_path_factory.mktemp("gs") / "s"
    r = subprocess.run([sys.executable, "-m", "covtools.sweep", str(out),
                        str(EXPERIMENTS / "exp1-baseline.ini"), "--seeds", "1-3",
                        "--grid", "learning.alpha=0.1,0.2", "--episodes", "120",
                        "--covtrain", str(COVTRAIN)], capture_output=True, text=True,
                       timeout=300, cwd=REPO)
    assert r.returncode == 0, r.stderr
    assert f"the sweep's figure: {out / 'sweep.png'}" in r.stderr
    return out


def test_covsweep_draws_the_sweeps_figure(grid_sweep):
    assert png_size(grid_sweep / "sweep.png") == (1400, 620)


def test_covplot_draws_a_curve_per_configuration(grid_sweep, tmp_path, monkeypatch):
    from covtools import figs, logs, plot
    got = {}
    monkeypatch.setattr(figs, "save", lambda fig, path: got.setdefault("fig", fig))
    assert plot.main([str(grid_sweep), "-o", str(tmp_path / "f.png")]) == 0
    ax = got["fig"].axes[0]
    curves = {l.get_label(): l for l in ax.get_lines() if "median of" in l.get_label()}
    assert sorted(curves) == [f"exp1-baseline, learning.alpha={a} (median of 3 seeds, IQR)"
                              for a in ("0.1", "0.2")]
    for c in CONFIGS:
        runs = [logs.read_log(p) for p in logs.seed_logs(grid_sweep / c)]
        want = np.median(np.stack([r.steps for r in runs]), axis=0)
        line = curves[f"{c.replace('+', ', ')} (median of 3 seeds, IQR)"]
        assert np.array_equal(line.get_ydata(), want)
    assert ax.get_title().startswith("s: 2 configurations: episode length (median of 3 seeds")
    r = run_tool("covplot", grid_sweep, "-o", tmp_path / "g.png", "--label", "only one")
    assert r.returncode == 2 and "1 --label for 2 curves" in r.stderr


def rows_of(text):
    return list(csv.DictReader(io.StringIO(text)))


def test_covexport_rows_per_configuration_with_grid_columns(grid_sweep):
    r = run_tool("covexport", grid_sweep)
    assert r.returncode == 0, r.stderr
    head = r.stdout.splitlines()[0].split(",")
    assert head[:4] == ["run", "config", "learning.alpha", "seed"]
    rows = rows_of(r.stdout)
    assert len(rows) == 2 * 3 * 120
    for row in rows:
        folder = row["run"].split("/")[-3]
        assert folder == f"exp1-baseline+learning.alpha={row['learning.alpha']}"
    assert {row["learning.alpha"] for row in rows} == {"0.1", "0.2"}
    # evaluations too
    r = run_tool("covexport", grid_sweep, "--evals")
    assert r.returncode == 0 and r.stdout.splitlines()[0].startswith("run,config,learning.alpha,")


def test_incomplete_runs_are_left_out_and_plain_folders_read(grid_sweep, tmp_path):
    d = tmp_path / "s"
    shutil.copytree(grid_sweep, d)
    (d / CONFIGS[1] / "seed-02" / "manifest.json").unlink()  # as if still going
    r = run_tool("covexport", d)
    assert r.returncode == 0, r.stderr
    assert "1 of the sweep's 6 runs are not complete" in r.stderr
    assert len(rows_of(r.stdout)) == 5 * 120
    # a folder of configuration folders without a plan: every run, grid keys
    # from the runs' overrides that differ between the configurations
    plain = tmp_path / "plain"
    plain.mkdir()
    for c in CONFIGS:
        shutil.copytree(grid_sweep / c, plain / c)
    r = run_tool("covexport", plain)
    assert r.returncode == 0, r.stderr
    assert r.stdout.splitlines()[0].startswith("run,config,learning.alpha,seed,")
    assert len(rows_of(r.stdout)) == 6 * 120
    r = run_tool("covplot", plain, "-o", tmp_path / "p.png")
    assert r.returncode == 0, r.stderr
    # a sweep that has no complete run yet
    empty = tmp_path / "e"
    empty.mkdir()
    (empty / "sweep.json").write_text(json.dumps({"tool": "covsweep", "runs": [
        {"dir": "x/seed-01"}]}))
    r = run_tool("covplot", empty, "-o", tmp_path / "q.png")
    assert r.returncode == 2 and "no complete run yet" in r.stderr, r.stderr

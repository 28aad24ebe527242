"""No tool overwrites what it did not create, and unrelated runs are never
aggregated silently (issue 14): covreport -o, covexport -o, figures;
covreport and covplot on folders of runs of different configurations."""

import json
import shutil

import pytest

from conftest import EXPERIMENTS, covtrain, md_has_row, run_tool


def one_line_2(r, *words):
    assert r.returncode == 2, r.stdout + r.stderr
    assert len(r.stderr.splitlines()) == 1 and "Traceback" not in r.stderr, r.stderr
    for w in words:
        assert w in r.stderr, r.stderr
    return r.stderr


def test_covreport_never_writes_over_a_log(runs, tmp_path):
    run = tmp_path / "run"
    shutil.copytree(runs / "exp1-baseline" / "seed-01", run)
    log = run / "log.lcm"
    data = log.read_bytes()
    for force in ([], ["--force"]):
        one_line_2(run_tool("covreport", runs, "-o", log, *force), str(log), "refusing")
    assert log.read_bytes() == data
    # a log by its content, whatever its name; a checkpoint likewise
    disguised = tmp_path / "notes.md"
    disguised.write_bytes(data)
    one_line_2(run_tool("covreport", runs, "-o", disguised, "--force"), "LCM event log")
    assert disguised.read_bytes() == data
    ck = tmp_path / "weights.bin"
    ck.write_bytes((run / "theta.ckpt").read_bytes())
    one_line_2(run_tool("covreport", runs, "-o", ck, "--force"), "checkpoint")
    assert ck.read_bytes() == (run / "theta.ckpt").read_bytes()


def test_covreport_overwrites_only_with_force(runs, tmp_path):
    out = tmp_path / "report.md"
    out.write_text("my notes\n")
    one_line_2(run_tool("covreport", runs, "-o", out), "exists", "--force")
    assert out.read_text() == "my notes\n"
    r = run_tool("covreport", runs, "-o", out, "--force")
    assert r.returncode == 0, r.stderr
    assert out.read_text() == run_tool("covreport", runs).stdout
    new = tmp_path / "new.md"
    assert run_tool("covreport", runs, "-o", new).returncode == 0 and new.is_file()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["new.md", "report.md"]  # no temp


def test_figures_never_replace_what_is_not_a_png(runs, tmp_path):
    out = tmp_path / "fig.png"
    out.write_text("not a picture\n")
    one_line_2(run_tool("covplot", runs / "exp1-baseline", "-o", out), "not a PNG")
    assert out.read_text() == "not a picture\n"
    out.unlink()
    assert run_tool("covplot", runs / "exp1-baseline", "-o", out).returncode == 0
    assert run_tool("covplot", runs / "exp1-baseline", "-o", out, "--log").returncode == 0


@pytest.fixture(scope="module")
def mixed(runs, tmp_path_factory):
    """exp1-baseline seeds 1-3, plus seed 4 with learning.alpha=0.2, in one folder."""
    d = tmp_path_factory.mktemp("mixed") / "exp1-baseline"
    d.mkdir()
    for s in (1, 2, 3):
        (d / f"seed-{s:02d}").symlink_to(runs / "exp1-baseline" / f"seed-{s:02d}")
    covtrain(EXPERIMENTS / "exp1-baseline.ini", d / "seed-04", "--seed", 4,
             "--set", "learning.alpha=0.2")
    return d


def test_covreport_refuses_mixed_configurations(mixed):
    err = one_line_2(run_tool("covreport", mixed), "2 different configurations",
                     "learning.alpha", "--mixed")
    assert "exp1-baseline [learning.alpha=0.2]" in err
    r = run_tool("covreport", mixed, "--split", "--json")
    assert r.returncode == 0, r.stderr
    exps = json.loads(r.stdout)["experiments"]
    assert {k: v["aggregate"]["seeds"] for k, v in exps.items()} == {
        "exp1-baseline": 3, "exp1-baseline [learning.alpha=0.2]": 1}
    r = run_tool("covreport", mixed, "--mixed")
    assert r.returncode == 0, r.stderr
    assert md_has_row(r.stdout, "mixed: exp1-baseline (3 runs); exp1-baseline "
                      "[learning.alpha=0.2] (1 runs)", "4")


def test_a_run_with_overrides_is_named_by_them(mixed, tmp_path):
    d = tmp_path / "exp1-baseline"
    d.mkdir()
    (d / "seed-04").symlink_to(mixed / "seed-04")
    r = run_tool("covreport", d)
    assert r.returncode == 0, r.stderr
    assert md_has_row(r.stdout, "exp1-baseline [learning.alpha=0.2]", "1")
    assert not md_has_row(r.stdout, "exp1-baseline")


def test_covplot_refuses_mixed_configurations(mixed, tmp_path):
    out = tmp_path / "f.png"
    one_line_2(run_tool("covplot", mixed, "-o", out), "different configurations")
    assert not out.exists()
    r = run_tool("covplot", mixed, "-o", out, "--mixed")
    assert r.returncode == 0 and out.is_file(), r.stderr


def test_covexport_refuses_to_overwrite(runs, tmp_path):
    out = tmp_path / "e.csv"
    out.write_text("a,b\n")
    one_line_2(run_tool("covexport", runs / "exp1-baseline", "-o", out), "exists")
    assert out.read_text() == "a,b\n"
    one_line_2(run_tool("covexport", runs / "exp1-baseline", "-o",
                        runs / "exp1-baseline" / "seed-01" / "log.lcm", "--force"), "refusing")


@pytest.mark.parametrize("tool_name, args, words", [
    ("covanim", ["{run}", "-o", "{tmp}/a.jpg"], [".gif or .mp4"]),
    ("covanim", ["{run}", "-o", "{tmp}/a.gif", "--max-frames", "1"], ["--max-frames"]),
    ("covanim", ["{run}", "-o", "{tmp}/a.gif", "--ckpt", "x"], ["--greedy"]),
    ("covanim", ["{tmp}/missing", "-o", "{tmp}/a.gif"], ["no such file"]),
    ("covexport", ["{tmp}/missing"], ["no such file"]),
    ("covexport", ["{run}", "--bogus"], ["--bogus"]),
    ("covplot", ["{run}", "-o", "{tmp}/a.png", "--ratio", "--beside-ratio"], ["--beside-ratio"]),
    ("covreport", ["{runs}", "--split", "--mixed"], ["not allowed"]),
])
def test_new_options_bad_input(runs, tmp_path, tool_name, args, words):
    fill = {"run": runs / "exp1-baseline" / "seed-01", "runs": runs, "tmp": tmp_path}
    one_line_2(run_tool(tool_name, *[a.format(**fill) for a in args]), *words)
    assert not any(tmp_path.iterdir())

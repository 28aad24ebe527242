"""Bad input: one line on stderr naming the culprit, exit status 2, no
traceback, no figure written."""

import os

import lcm
import pytest

from conftest import run_tool


@pytest.fixture(scope="module")
def bad(tmp_path_factory, runs):
    d = tmp_path_factory.mktemp("bad")
    good = (runs / "exp2-foi" / "seed-01" / "log.lcm").read_bytes()
    (d / "truncated.lcm").write_bytes(good[:len(good) // 2 + 7])
    (d / "empty.lcm").write_bytes(b"")
    (d / "random.lcm").write_bytes(os.urandom(3000))
    (d / "text.lcm").write_text("this is not an LCM log\n" * 20)
    log = lcm.EventLog(str(d / "other.lcm"), "w", overwrite=True)
    for i in range(5):
        log.write_event(i, "SOMETHING_ELSE", b"\x00" * 16)
    log.close()
    log = lcm.EventLog(str(d / "garbled.lcm"), "w", overwrite=True)
    log.write_event(0, "COV_EPISODE", b"\x01\x02\x03 not an episode_t")
    log.close()
    (d / "emptydir").mkdir()
    (d / "exp-nologs" / "seed-01").mkdir(parents=True)
    return d


def one_line_exit_2(r, *needles):
    assert r.returncode == 2, (r.returncode, r.stderr)
    assert "Traceback" not in r.stderr and "Traceback" not in r.stdout
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1, r.stderr
    for n in needles:
        assert str(n) in lines[0], (n, lines[0])
    return lines[0]


LOGS = ["missing.lcm", "empty.lcm", "random.lcm", "text.lcm", "other.lcm", "garbled.lcm"]


@pytest.mark.parametrize("name", LOGS)
def test_covplot_bad_log(bad, tmp_path, name):
    out = tmp_path / "f.png"
    one_line_exit_2(run_tool("covplot", bad / name, "-o", out), bad / name)
    assert not out.exists()


@pytest.mark.parametrize("name", LOGS)
def test_covshow_bad_log(bad, tmp_path, name):
    out = tmp_path / "f.png"
    one_line_exit_2(run_tool("covshow", bad / name, "--episode", "3", "-o", out), bad / name)
    assert not out.exists()


@pytest.mark.parametrize("name", ["random.lcm", "other.lcm"])
def test_covreport_bad_log(bad, tmp_path, name):
    d = tmp_path / "exp" / "seed-01"
    d.mkdir(parents=True)
    (d / "log.lcm").write_bytes((bad / name).read_bytes())
    one_line_exit_2(run_tool("covreport", tmp_path), d / "log.lcm")


def test_messages_say_what_is_wrong(bad, tmp_path):
    msg = {n: one_line_exit_2(run_tool("covplot", bad / n, "-o", tmp_path / "f.png"))
           for n in LOGS}
    assert "no such file" in msg["missing.lcm"]
    assert "empty" in msg["empty.lcm"]
    assert "not an LCM event log" in msg["random.lcm"]
    assert "not an LCM event log" in msg["text.lcm"]
    assert "COV_EPISODE" in msg["other.lcm"] and "SOMETHING_ELSE" in msg["other.lcm"]
    assert "cov.episode_t" in msg["garbled.lcm"]


def test_torn_last_event_is_cut_off(bad, tmp_path):
    """A log whose last event is torn (its recorder killed during a write): every
    reader warns, cuts it off and uses the rest."""
    out = tmp_path / "f.png"
    r = run_tool("covplot", bad / "truncated.lcm", "-o", out)
    assert r.returncode == 0, r.stderr
    assert "Traceback" not in r.stderr
    assert "the last event is torn" in r.stderr and "cut off" in r.stderr
    assert out.exists()


def test_empty_folders(bad, tmp_path):
    one_line_exit_2(run_tool("covplot", bad / "emptydir", "-o", tmp_path / "f.png"),
                    bad / "emptydir")
    one_line_exit_2(run_tool("covreport", bad / "emptydir"), bad / "emptydir")
    one_line_exit_2(run_tool("covreport", bad / "missing-dir"), bad / "missing-dir")
    one_line_exit_2(run_tool("covshow", bad / "emptydir", "--episode", "1",
                             "-o", tmp_path / "f.png"), bad / "emptydir")


@pytest.mark.parametrize("episode", ["500", "-1", "abc", "1.5"])
def test_covshow_bad_episode(runs, tmp_path, episode):
    log = runs / "exp2-foi" / "seed-01" / "log.lcm"
    line = one_line_exit_2(run_tool("covshow", log, f"--episode={episode}",
                                    "-o", tmp_path / "f.png"), episode)
    assert not (tmp_path / "f.png").exists()
    if episode in ("500", "-1"):
        assert str(log) in line and "0..499" in line


@pytest.mark.parametrize("tool, args", [
    ("covplot", ["--size", "12"]),
    ("covplot", ["--width", "5"]),
    ("covplot", ["--size", "800x600", "--width", "700"]),
    ("covplot", ["--ratio", "--greedy"]),
    ("covplot", ["--bogus"]),
    ("covplot", ["-o", "fig.jpg"]),
    ("covshow", ["--episode", "3", "--grid", "7,7"]),
    ("covshow", ["--episode", "3", "--config", "/nonexistent.ini"]),
    ("covshow", ["--episode", "3", "--fields", "/nonexistent"]),  # gone: the log has them
    ("covshow", ["--episode", "3", "--field", "/nonexistent.csv", "--grid", "7,7,4"]),
    ("covshow", ["--episode", "3", "--field", "foi.csv"]),  # no guessed grid
    ("covshow", ["--episode", "3"]),  # an older log names its world explicitly
    ("covshow", ["--episode", "3", "--config", "x.ini", "--field", "y.csv"]),
    ("covshow", ["--episode", "3", "--converged"]),
])
def test_bad_options(runs, old_logs, tmp_path, tool, args):
    # covshow's world options are only read for a log without COV_RUN
    log = old_logs["exp2-foi", 1] if tool == "covshow" else runs / "exp2-foi" / "seed-01" / \
        "log.lcm"
    if "-o" not in args:
        args = args + ["-o", tmp_path / "f.png"]
    one_line_exit_2(run_tool(tool, log, *args))
    assert not (tmp_path / "f.png").exists()


def test_covreport_bad_options(runs):
    one_line_exit_2(run_tool("covreport", runs, "--at", "x"))
    one_line_exit_2(run_tool("covreport", runs, "--windows", "50-10"))


def test_missing_generated_types(runs, tmp_path):
    env = {"COV_BUILD_DIR": str(tmp_path / "nobuild")}
    for tool, extra in (("covplot", ["-o", tmp_path / "f.png"]),
                        ("covreport", []), ("covmonitor", ["--once"])):
        args = [] if tool == "covmonitor" else [runs / "exp2-foi"]
        line = one_line_exit_2(run_tool(tool, *args, *extra, env=env))
        assert "cov/episode_t.py" in line and str(tmp_path / "nobuild") in line


def test_covmonitor_bad_url():
    line = one_line_exit_2(run_tool("covmonitor", "--url", "bogus://nowhere", "--timeout", "1"))
    assert "bogus://nowhere" in line

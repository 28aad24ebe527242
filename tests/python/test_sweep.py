"""covsweep: a sweep interrupted with SIGINT and run again completes without
redoing finished runs, moves partial runs aside, and ends with the same
results as an uninterrupted sweep; a folder that is not a sweep's is refused."""

import json
import os
import select
import signal
import subprocess
import sys
import time

import pytest

from conftest import COVTRAIN, EXPERIMENTS, REPO, md_has_row, read_summary

# 2 experiments x 4 seeds; 3000 episodes make a run last a few tenths of a
# second, so that the sweep is still running when it is interrupted
ARGS = [str(EXPERIMENTS / "exp1-baseline.ini"), str(EXPERIMENTS / "exp2-foi.ini"),
        "--seeds", "1-4", "--episodes", "3000", "--covtrain", str(COVTRAIN), "--no-figure"]
RUNS = [f"{e}/seed-{s:02d}" for e in ("exp1-baseline", "exp2-foi") for s in range(1, 5)]
DEADLINE = 120


def sweep_cmd(out, *extra):
    return [sys.executable, "-m", "covtools.sweep", str(out), *ARGS, *extra]


def sweep(out, *extra):
    return subprocess.run(sweep_cmd(out, *extra), capture_output=True, text=True,
                          timeout=DEADLINE, cwd=REPO)


def wait_for(cond, what, deadline=DEADLINE):
    t = time.monotonic() + deadline
    while time.monotonic() < t:
        if cond():
            return
        time.sleep(0.01)
    raise AssertionError(f"timed out waiting for {what}")


def stable(summary):
    """summary.txt without what may differ between two equal runs."""
    return {k: v for k, v in summary.items() if k not in ("wall_s", "log", "checkpoint")}


def manifests(out):
    return [r for r in RUNS if (out / r / "manifest.json").is_file()]


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    out = tmp_path_factory.mktemp("sweep-ref") / "s"
    r = sweep(out, "--jobs", "2")
    assert r.returncode == 0, r.stderr
    return out


def test_interrupted_sweep_resumes_to_the_same_results(reference, tmp_path):
    out = tmp_path / "s"
    p = subprocess.Popen(sweep_cmd(out, "--jobs", "1"), cwd=REPO, stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
    try:
        wait_for(lambda: len(manifests(out)) >= 1 or p.poll() is not None, "a first run")
        p.send_signal(signal.SIGINT)
        _, err = p.communicate(timeout=DEADLINE)
    finally:
        if p.poll() is None:
            p.kill()
    assert p.returncode == 130, err
    first = manifests(out)
    assert 1 <= len(first) < len(RUNS), "interrupted too late: nothing left to resume"
    assert "interrupted" in err
    before = {r: (out / r / "log.lcm").stat() for r in first}
    before_m = {r: (out / r / "manifest.json").read_bytes() for r in first}
    # a partial run: started, never finished (as if killed with the machine)
    left = [r for r in RUNS if r not in first]
    fake = out / left[-1]
    fake.mkdir(parents=True, exist_ok=True)
    (fake / "notes.txt").write_text("a user's note in a cut-off run\n")

    r = sweep(out, "--jobs", "2")
    assert r.returncode == 0, r.stderr
    assert f"{len(first)} complete, {len(RUNS) - len(first)} to run" in r.stderr
    assert sorted(manifests(out)) == sorted(RUNS)
    # finished runs were not redone
    for run in first:
        st = (out / run / "log.lcm").stat()
        assert (st.st_ino, st.st_mtime_ns) == (before[run].st_ino, before[run].st_mtime_ns)
        assert (out / run / "manifest.json").read_bytes() == before_m[run]
    # the partial run was moved aside, not deleted
    kept = list((out / "partial").glob(f"*/{left[-1]}/notes.txt"))
    assert len(kept) == 1 and kept[0].read_text() == "a user's note in a cut-off run\n"
    # the results equal the uninterrupted sweep's, bit for bit
    for run in RUNS:
        assert (out / run / "log.lcm").read_bytes() == \
            (reference / run / "log.lcm").read_bytes(), run
        assert (out / run / "theta.ckpt").read_bytes() == \
            (reference / run / "theta.ckpt").read_bytes(), run
        assert stable(read_summary(out / run)) == stable(read_summary(reference / run))
    # the summary table: every configuration, every run done
    table = (out / "sweep-summary.md").read_text()

    def no_wall(t):  # the last column is the wall time
        return [line.rsplit("|", 2)[0] for line in t.splitlines()]
    assert no_wall(table) == no_wall((reference / "sweep-summary.md").read_text())
    for exp in ("exp1-baseline", "exp2-foi"):
        # made with --episodes 3000: never named as the plain experiment
        assert md_has_row(table, f"{exp} [experiment.episodes=3000]", "4/4")
        assert md_has_row(r.stdout, f"{exp} [experiment.episodes=3000]", "4/4")


def test_rerun_of_a_complete_sweep_runs_nothing(reference):
    stamps = {r: (reference / r / "log.lcm").stat().st_mtime_ns for r in RUNS}
    r = sweep(reference)
    assert r.returncode == 0, r.stderr
    assert f"{len(RUNS)} complete, 0 to run" in r.stderr
    assert {r: (reference / r / "log.lcm").stat().st_mtime_ns for r in RUNS} == stamps


def test_a_damaged_run_is_run_again(reference, tmp_path):
    import shutil
    out = tmp_path / "s"
    shutil.copytree(reference, out)
    run = RUNS[2]
    with open(out / run / "log.lcm", "ab") as f:
        f.write(b"\0")  # no longer what its manifest sealed
    r = sweep(out)
    assert r.returncode == 0, r.stderr
    assert f"{len(RUNS) - 1} complete, 1 to run" in r.stderr
    assert (out / run / "log.lcm").read_bytes() == (reference / run / "log.lcm").read_bytes()
    moved = list((out / "partial").glob(f"*/{run}/log.lcm"))
    assert len(moved) == 1 and moved[0].read_bytes()[-1:] == b"\0"


def test_refuses_a_folder_that_is_not_its_own(reference, tmp_path):
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "thesis.tex").write_text("years of work\n")
    r = sweep(mine)
    assert r.returncode == 2 and "not a sweep's" in r.stderr, r.stderr
    assert [p.name for p in mine.iterdir()] == ["thesis.tex"]
    # the same folder, another sweep: refused too
    r = subprocess.run([sys.executable, "-m", "covtools.sweep", str(reference),
                        str(EXPERIMENTS / "exp1-baseline.ini"), "--seeds", "1-2",
                        "--covtrain", str(COVTRAIN)], capture_output=True, text=True,
                       timeout=DEADLINE, cwd=REPO)
    assert r.returncode == 2 and "another sweep" in r.stderr, r.stderr


def test_grid_runs_are_named_by_their_overrides(tmp_path):
    out = tmp_path / "g"
    r = subprocess.run([sys.executable, "-m", "covtools.sweep", str(out),
                        str(EXPERIMENTS / "exp1-baseline.ini"), "--seeds", "1-2",
                        "--grid", "learning.alpha=0.1,0.2", "--episodes", "100",
                        "--covtrain", str(COVTRAIN)], capture_output=True, text=True,
                       timeout=DEADLINE, cwd=REPO)
    assert r.returncode == 0, r.stderr
    dirs = sorted(p.name for p in out.iterdir() if p.is_dir())
    assert dirs == ["exp1-baseline+learning.alpha=0.1", "exp1-baseline+learning.alpha=0.2"]
    m = json.loads((out / dirs[1] / "seed-02" / "manifest.json").read_text())
    assert m["seed"] == 2 and "learning.alpha=0.2" in m["overrides"]
    assert "--set" in m["command"] and "learning.alpha=0.2" in m["command"]
    # covreport names each configuration by its overrides
    from conftest import run_tool
    rep = run_tool("covreport", out)
    assert rep.returncode == 0, rep.stderr
    assert md_has_row(rep.stdout, "exp1-baseline [experiment.episodes=100 learning.alpha=0.2]",
                      "2")
    table = (out / "sweep-summary.md").read_text()
    assert md_has_row(table, "exp1-baseline+learning.alpha=0.2 [experiment.episodes=100]", "2/2")


@pytest.mark.parametrize("args, msg", [
    (["--seeds", "x"], "--seeds"),
    (["--seeds", "5-1"], "--seeds"),
    (["--grid", "alpha"], "--grid"),
    (["--grid", "learning.alpha=0.1,0.1"], "repeated"),
    (["--set", "experiment.seed=3"], "seeds are --seeds"),
    (["--jobs", "0"], "--jobs"),
])
def test_bad_options(tmp_path, args, msg):
    r = subprocess.run([sys.executable, "-m", "covtools.sweep", str(tmp_path / "x"),
                        str(EXPERIMENTS / "exp1-baseline.ini"), "--covtrain", str(COVTRAIN),
                        *args], capture_output=True, text=True, timeout=DEADLINE, cwd=REPO)
    assert r.returncode == 2 and msg in r.stderr and len(r.stderr.splitlines()) == 1, r.stderr
    assert not (tmp_path / "x").exists()


@pytest.mark.parametrize("columns", [60, 80, 120])
def test_progress_bar_fits_the_terminal(tmp_path, columns):
    """On a terminal (a pty of the given width) the bar is redrawn in place
    and never wider than the terminal; it ends at 100%."""
    import fcntl
    import pty
    import struct
    import termios
    pid, fd = pty.fork()
    if pid == 0:  # the child: the sweep, on the pty
        os.chdir(REPO)
        os.execv(sys.executable, [sys.executable, "-m", "covtools.sweep", str(tmp_path / "s"),
                                  str(EXPERIMENTS / "exp1-baseline.ini"), "--seeds", "1-4",
                                  "--episodes", "100", "--covtrain", str(COVTRAIN)])
    fcntl.ioctl(fd, termios.TIOCSWINSZ, struct.pack("HHHH", 24, columns, 0, 0))
    out = b""
    end = time.monotonic() + DEADLINE
    while time.monotonic() < end:
        r, _, _ = select.select([fd], [], [], 1.0)
        if not r:
            continue
        try:
            data = os.read(fd, 4096)
        except OSError:  # the child is gone
            break
        if not data:
            break
        out += data
    _, status = os.waitpid(pid, 0)
    assert os.waitstatus_to_exitcode(status) == 0, out.decode(errors="replace")
    text = out.decode().replace("\r\n", "\n")
    bars = [seg.split("\n")[0] for seg in text.split("\r") if seg.startswith("covsweep: ")
            and "|" in seg.split("\n")[0]]
    assert bars, text
    assert all(len(b) <= columns for b in bars), max(bars, key=len)
    assert "100%" in bars[-1] and "4/4" in bars[-1]


def test_the_same_experiment_twice_is_refused(tmp_path):
    """The same file twice, or two paths to it: one line, exit 2, nothing made
    (not a FileExistsError traceback at the second run folder)."""
    ini = EXPERIMENTS / "exp1-baseline.ini"
    link = tmp_path / "link"
    link.mkdir()
    (link / "exp1-baseline.ini").symlink_to(ini)
    for twice in ([str(ini), str(ini)], [str(ini), "experiments/exp1-baseline.ini"],
                  [str(ini), str(link / "exp1-baseline.ini")]):
        r = subprocess.run([sys.executable, "-m", "covtools.sweep", str(tmp_path / "x"), *twice,
                            "--seeds", "1", "--episodes", "20", "--covtrain", str(COVTRAIN)],
                           capture_output=True, text=True, timeout=DEADLINE, cwd=REPO)
        assert r.returncode == 2 and "given twice" in r.stderr, r.stderr
        assert len(r.stderr.splitlines()) == 1 and "Traceback" not in r.stderr, r.stderr
        assert not (tmp_path / "x").exists()


FAKE_COVTRAIN = """#!{python}
# seed 1 finishes once seed 2 runs (its pid written: under load its start
# can take seconds; at most 60 s); any other seed runs until it is stopped
import os, sys, time
out = sys.argv[sys.argv.index("--out") + 1]
seed = int(sys.argv[sys.argv.index("--seed") + 1])
if seed == 1:
    other = os.path.join(os.path.dirname(out), "seed-02", "pid")
    end = time.monotonic() + 60
    while not os.path.exists(other) and time.monotonic() < end:
        time.sleep(0.02)
    for f in ("log.lcm", "summary.txt", "theta.ckpt"):
        open(os.path.join(out, f), "w").write("x\\n")
    sys.exit(0)
open(os.path.join(out, "pid"), "w").write(str(os.getpid()))
while True:
    time.sleep(0.05)
"""


def test_any_failure_stops_the_running_covtrains(tmp_path, monkeypatch, capsys):
    """An OSError in the sweep (here: writing a run's manifest, as on a full
    disk) stops every running covtrain and ends with exit 1 and one clear
    line, not a traceback with covtrains left running in their sessions."""
    import errno
    from covtools import sweep as sw
    fake = tmp_path / "covtrain"
    fake.write_text(FAKE_COVTRAIN.format(python=sys.executable))
    fake.chmod(0o755)
    started = []
    real_popen, real_write = sw.subprocess.Popen, sw.write_json

    def popen(*a, **kw):
        p = real_popen(*a, **kw)
        started.append(p)
        return p

    def write_json(p, obj):
        if p.name == sw.MANIFEST:
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(p))
        real_write(p, obj)
    monkeypatch.setattr(sw.subprocess, "Popen", popen)
    monkeypatch.setattr(sw, "write_json", write_json)
    out = tmp_path / "s"
    try:
        rc = sw.main([str(out), str(EXPERIMENTS / "exp1-baseline.ini"), "--seeds", "1-2",
                      "--jobs", "2", "--covtrain", str(fake)])
        err = capsys.readouterr().err
        assert rc == 1, err
        assert "stopped on OSError" in err and "No space left" in err, err
        assert len(started) == 2
        # seed 2 was running (it wrote its pid) and is gone, reaped
        assert (out / "exp1-baseline" / "seed-02" / "pid").is_file()
        assert all(p.returncode is not None for p in started)
    finally:
        for p in started:
            if p.poll() is None:
                p.kill()
                p.wait()


def test_resume_refuses_changed_inputs(tmp_path):
    """A resumed sweep is made from the same experiment file, field file and
    covtrain binary as its first part (their SHA-256 are in sweep.json),
    whatever the working directory; else it is refused naming what changed,
    unless --allow-changed."""
    import shutil
    exp = tmp_path / "exp"
    (exp / "fields").mkdir(parents=True)
    shutil.copy(EXPERIMENTS / "exp1-baseline.ini", exp)
    shutil.copy(EXPERIMENTS / "fields" / "foi-0.csv", exp / "fields")
    ini, field = exp / "exp1-baseline.ini", exp / "fields" / "foi-0.csv"
    out = tmp_path / "s"

    def go(config, cwd, *extra, covtrain=COVTRAIN):
        return subprocess.run([sys.executable, "-m", "covtools.sweep", str(out), str(config),
                               "--seeds", "1", "--episodes", "20", "--covtrain", str(covtrain),
                               *extra], capture_output=True, text=True, timeout=DEADLINE,
                              cwd=cwd, env=dict(os.environ, PYTHONPATH=str(REPO / "tools")))
    r = go(ini, REPO)
    assert r.returncode == 0, r.stderr
    plan = json.loads((out / "sweep.json").read_text())
    import hashlib
    assert plan["inputs"]["files"] == {
        str(ini.resolve()): hashlib.sha256(ini.read_bytes()).hexdigest(),
        str(field.resolve()): hashlib.sha256(field.read_bytes()).hexdigest()}
    assert plan["inputs"]["covtrain"]["sha256"] == \
        hashlib.sha256(COVTRAIN.read_bytes()).hexdigest()
    # the same sweep from another working directory, the file named relatively
    r = go("exp1-baseline.ini", exp)
    assert r.returncode == 0 and "1 complete, 0 to run" in r.stderr, r.stderr
    # the experiment file edited
    text = ini.read_text()
    ini.write_text(text + "# edited\n")
    r = go(ini, REPO)
    assert r.returncode == 2 and len(r.stderr.splitlines()) == 1, r.stderr
    assert f"{ini.resolve()} (contents changed)" in r.stderr and "--allow-changed" in r.stderr
    r = go(ini, REPO, "--allow-changed")
    assert r.returncode == 0 and "changed inputs" in r.stderr, r.stderr
    ini.write_text(text)
    # a field file it names edited
    field.write_text(field.read_text() + "\n")
    r = go(ini, REPO)
    assert r.returncode == 2 and f"{field.resolve()} (contents changed)" in r.stderr, r.stderr
    field.write_text(field.read_text()[:-1])
    assert go(ini, REPO).returncode == 0
    # another covtrain binary
    other = tmp_path / "bin" / "covtrain"
    other.parent.mkdir()
    shutil.copy(COVTRAIN, other)
    with open(other, "ab") as f:
        f.write(b"\0")
    r = go(ini, REPO, covtrain=other)
    assert r.returncode == 2 and f"the covtrain {other}" in r.stderr, r.stderr
    # the same binary elsewhere (another build folder, same bytes) is the same
    shutil.copy(COVTRAIN, other)
    assert go(ini, REPO, covtrain=other).returncode == 0

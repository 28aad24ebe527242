"""covsweep --dask: the same plan on a Dask cluster (a scheduler and two
workers started here, on loopback only) gives runs byte-identical to a
local sweep's, with the same folders, manifests, resume and refusals."""

import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from conftest import COVTRAIN, EXPERIMENTS, REPO, read_summary

ARGS = [str(EXPERIMENTS / "exp1-baseline.ini"), str(EXPERIMENTS / "exp2-foi.ini"),
        "--seeds", "1-3", "--episodes", "300", "--covtrain", str(COVTRAIN),
        "--grid", "learning.alpha=0.1,0.2"]
RUNS = [f"{e}+learning.alpha={a}/seed-{s:02d}" for e in ("exp1-baseline", "exp2-foi")
        for a in ("0.1", "0.2") for s in (1, 2, 3)]
DEADLINE = 180
DASK = Path(sys.executable).parent / "dask"


def wait_for(cond, what, deadline=60):
    t = time.monotonic() + deadline
    while time.monotonic() < t:
        v = cond()
        if v:
            return v
        time.sleep(0.05)
    raise AssertionError(f"timed out waiting for {what}")


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    """A Dask scheduler and two single-thread workers on 127.0.0.1, each in
    its own process group (stopped at the end), as a user would start them."""
    d = tmp_path_factory.mktemp("dask")
    sf = d / "scheduler.json"
    procs = []

    def start(*args, log):
        p = subprocess.Popen([str(DASK), *args], stdout=open(d / log, "wb"),
                             stderr=subprocess.STDOUT, start_new_session=True, cwd=d)
        procs.append(p)
        return p
    try:
        start("scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
              "--scheduler-file", str(sf), log="scheduler.log")
        addr = wait_for(lambda: sf.is_file() and json.loads(sf.read_text() or "{}")
                        .get("address"), "the scheduler file")
        assert addr.startswith("tcp://127.0.0.1:")
        for k in range(2):
            start("worker", addr, "--nthreads", "1", "--nworkers", "1", "--no-dashboard",
                  "--host", "127.0.0.1", "--local-directory", str(d / f"w{k}"),
                  log=f"worker{k}.log")
        from distributed import Client
        with Client(addr, timeout="30s") as c:
            wait_for(lambda: len(c.scheduler_info()["workers"]) == 2, "two workers")
        yield {"address": addr, "file": sf, "dir": d}
    finally:
        for p in reversed(procs):
            if p.poll() is None:
                os.killpg(p.pid, signal.SIGTERM)
        for p in procs:
            try:
                p.wait(timeout=30)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
                p.wait()


def sweep(cwd, *extra, env=None):
    cwd.mkdir(parents=True, exist_ok=True)
    e = dict(os.environ, PYTHONPATH=str(REPO / "tools"), **(env or {}))
    return subprocess.run([sys.executable, "-m", "covtools.sweep", "s", *ARGS, *extra],
                          capture_output=True, text=True, timeout=DEADLINE, cwd=cwd, env=e)


@pytest.fixture(scope="module")
def local(tmp_path_factory):
    """The same sweep run locally (OUT named s, relative, in its own folder)."""
    d = tmp_path_factory.mktemp("local")
    r = sweep(d, "--jobs", "2", "--no-figure")
    assert r.returncode == 0, r.stderr
    return d / "s"


def no_wall(text):
    return "\n".join(l for l in text.splitlines() if not l.startswith("wall_s: "))


def test_dask_runs_equal_a_local_sweeps(cluster, local, tmp_path):
    r = sweep(tmp_path, "--dask", cluster["address"])
    assert r.returncode == 0, r.stderr
    out = tmp_path / "s"
    assert "on the Dask cluster" in r.stderr and "12 to run" in r.stderr
    for run in RUNS:
        for f in ("log.lcm", "theta.ckpt"):
            assert (out / run / f).read_bytes() == (local / run / f).read_bytes(), (run, f)
        # the summary too, but for the wall time: its log and checkpoint lines
        # name the files where they are, as a local covtrain writes them
        assert no_wall((out / run / "summary.txt").read_text()) == \
            no_wall((local / run / "summary.txt").read_text())
        assert read_summary(out / run)["log"] == f"s/{run}/log.lcm"
        m = json.loads((out / run / "manifest.json").read_text())
        ml = json.loads((local / run / "manifest.json").read_text())
        assert m["command"] == ml["command"] and m["exit"] == 0
        assert m["sha256"]["log.lcm"] == ml["sha256"]["log.lcm"]
        assert m["ran_on"]["dask"] == cluster["address"]
        assert "--out" in m["ran_on"]["command"]
    workers = {json.loads((out / run / "manifest.json").read_text())["ran_on"]["worker"]
               for run in RUNS}
    assert len(workers) == 2, workers  # both workers ran some
    assert not (out / "partial").exists()
    # the same plan and summary table; the sweep's figure
    plan, plan_l = (json.loads((p / "sweep.json").read_text()) for p in (out, local))
    assert plan["runs"] == plan_l["runs"] and plan["grid"] == [["learning.alpha", ["0.1", "0.2"]]]
    cut = lambda t: [l.rsplit("|", 2)[0] for l in t.splitlines()]  # noqa: E731
    assert cut((out / "sweep-summary.md").read_text()) == cut((local / "sweep-summary.md")
                                                              .read_text())
    assert (out / "sweep.png").is_file()
    # a complete sweep, run again on the cluster: nothing to do
    r = sweep(tmp_path, "--dask", str(cluster["file"]), "--no-figure")
    assert r.returncode == 0 and "12 complete, 0 to run" in r.stderr, r.stderr


def test_dask_resume_redoes_only_what_is_not_sealed(cluster, local, tmp_path):
    out = tmp_path / "s"
    shutil.copytree(local, out)
    with open(out / RUNS[4] / "log.lcm", "ab") as f:
        f.write(b"\0")  # no longer what its manifest sealed
    shutil.rmtree(out / RUNS[7])
    (out / RUNS[7]).mkdir()
    (out / RUNS[7] / "notes.txt").write_text("cut off\n")
    before = (out / RUNS[0] / "log.lcm").stat().st_mtime_ns
    r = sweep(tmp_path, "--dask", cluster["address"], "--no-figure")
    assert r.returncode == 0, r.stderr
    assert "10 complete, 2 to run" in r.stderr and "2 partial run(s) moved" in r.stderr
    for run in (RUNS[4], RUNS[7]):
        assert (out / run / "log.lcm").read_bytes() == (local / run / "log.lcm").read_bytes()
        assert "ran_on" in json.loads((out / run / "manifest.json").read_text())
    assert (out / RUNS[0] / "log.lcm").stat().st_mtime_ns == before
    assert len(list((out / "partial").glob(f"*/{RUNS[7]}/notes.txt"))) == 1


def test_dask_workers_with_another_covtrain_are_refused(cluster, tmp_path):
    """A worker whose covtrain is not the plan's binary refuses (one line,
    exit 2, no run written); the same binary in an installed prefix runs."""
    other = tmp_path / "other" / "bin" / "covtrain"
    other.parent.mkdir(parents=True)
    shutil.copy(COVTRAIN, other)
    with open(other, "ab") as f:
        f.write(b"\0")
    r = sweep(tmp_path / "a", "--dask", cluster["address"], "--worker-covtrain", str(other))
    assert r.returncode == 2, r.stderr
    err = [l for l in r.stderr.splitlines() if l.startswith("covsweep: ") and "runs in" not in l
           and not re.match(r"covsweep: \d+/\d+ runs", l)]
    assert len(err) == 1 and "is not the binary the sweep was planned with" in err[0], r.stderr
    assert "--allow-changed" in err[0] and "Traceback" not in r.stderr
    assert not any((tmp_path / "a" / "s" / run).exists() for run in RUNS)
    prefix = tmp_path / "prefix"
    (prefix / "bin").mkdir(parents=True)
    shutil.copy(COVTRAIN, prefix / "bin" / "covtrain")
    r = sweep(tmp_path / "b", "--dask", cluster["address"], "--worker-prefix", str(prefix),
              "--no-figure")
    assert r.returncode == 0, r.stderr
    m = json.loads((tmp_path / "b" / "s" / RUNS[0] / "manifest.json").read_text())
    assert m["ran_on"]["command"][0] == str(prefix / "bin" / "covtrain")
    # no such covtrain on the workers: refused, naming the option
    r = sweep(tmp_path / "c", "--dask", cluster["address"], "--worker-prefix",
              str(tmp_path / "nowhere"), "--no-figure")
    assert r.returncode == 2 and "no covtrain at" in r.stderr, r.stderr


def test_dask_bad_addresses(tmp_path):
    for addr, msg in (("tcp://127.0.0.1:1", "cannot reach the Dask scheduler"),
                      (str(tmp_path / "missing.json"), "neither a scheduler address"),
                      ("localhost", "neither a scheduler address")):
        r = sweep(tmp_path / "x", "--dask", addr)
        assert r.returncode == 2 and msg in r.stderr, r.stderr
        assert len(r.stderr.splitlines()) == 1
        assert not (tmp_path / "x" / "s").exists()


def test_dask_sweep_interrupted_and_resumed(cluster, tmp_path):
    """Ctrl-C: the workers' covtrains are stopped, exit 130, nothing half
    written in OUT (a run only lands when complete); the same command
    finishes the sweep."""
    args = [str(EXPERIMENTS / "exp1-baseline.ini"), "--seeds", "1-6", "--episodes", "4000",
            "--covtrain", str(COVTRAIN), "--no-figure", "--dask", cluster["address"]]
    out = tmp_path / "s"
    e = dict(os.environ, PYTHONPATH=str(REPO / "tools"))
    p = subprocess.Popen([sys.executable, "-m", "covtools.sweep", str(out), *args], cwd=tmp_path,
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=e)
    runs = [f"exp1-baseline/seed-{s:02d}" for s in range(1, 7)]
    try:
        wait_for(lambda: any((out / r / "manifest.json").is_file() for r in runs)
                 or p.poll() is not None, "a first run", DEADLINE)
        p.send_signal(signal.SIGINT)
        _, err = p.communicate(timeout=DEADLINE)
    finally:
        if p.poll() is None:
            p.kill()
    assert p.returncode == 130, err
    assert "interrupted" in err

    def workers_covtrains():
        import psutil
        out = []
        for q in psutil.process_iter(["cmdline"]):
            cmd = q.info["cmdline"] or []
            if cmd and cmd[0] == str(COVTRAIN) and any("covsweep-" in c for c in cmd):
                out.append(q.pid)
        return out
    wait_for(lambda: not workers_covtrains(), "the workers' covtrains to stop", 30)
    done = [r for r in runs if (out / r).exists()]
    assert 1 <= len(done) < len(runs), "interrupted too late"
    assert all((out / r / "manifest.json").is_file() for r in done)  # nothing half written
    r = subprocess.run([sys.executable, "-m", "covtools.sweep", str(out), *args], cwd=tmp_path,
                       capture_output=True, text=True, timeout=DEADLINE, env=e)
    assert r.returncode == 0 and f"{len(done)} complete" in r.stderr, r.stderr
    assert all((out / r / "manifest.json").is_file() for r in runs)

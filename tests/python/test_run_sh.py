"""scripts/run.sh --out DIR trains into DIR and draws its figure there (the
main job's: titled with the experiment and seed, optimum and steps/optimal
beside the raw length); its setup step says what it does."""

import os
import subprocess

import pytest

from conftest import REPO, png_size


@pytest.mark.skipif(not (REPO / "build" / "bin" / "covrun").is_file()
                    or not (REPO / ".venv" / "bin" / "covplot").is_file(),
                    reason="needs the repository's build/ and .venv (bash scripts/setup.sh)")
def test_run_sh_out_dir(tmp_path):
    out = tmp_path / "my run"
    r = subprocess.run(["bash", str(REPO / "scripts" / "run.sh"), "--episodes", "30",
                        "--seed", "2", "--quiet", "--out", str(out)], capture_output=True,
                       text=True, timeout=600, cwd=tmp_path,
                       env={k: v for k, v in os.environ.items() if k != "COV_BUILD_DIR"})
    if r.returncode == 77:
        pytest.skip("no multicast route and no network namespace here")
    assert r.returncode == 0, r.stdout + r.stderr
    assert (out / "log.lcm").is_file() and (out / "theta.ckpt").is_file()
    assert png_size(out / "convergence.png") == (1400, 560)
    assert f"run: convergence figure {out}/convergence.png" in r.stdout
    assert "setup: [1/4]" in r.stderr and "setup: [4/4]" in r.stderr
    assert "setup: [2/4] LCM from source" in r.stderr
    # how to watch it, in or out of a network namespace
    assert "covmonitor" in r.stdout
    if "private network namespace" in r.stdout:
        assert "nsenter --net=/proc/" in r.stdout
    assert not (REPO / "runs" / "my run").exists()


@pytest.mark.skipif(not (REPO / "build" / "bin" / "covrun").is_file()
                    or not (REPO / ".venv" / "bin" / "covplot").is_file(),
                    reason="needs the repository's build/ and .venv (bash scripts/setup.sh)")
def test_covmonitor_sees_a_run_in_a_namespace(tmp_path, have_unshare):
    """Without a multicast route run.sh runs covrun in a private network
    namespace and prints the command that watches it; that command works."""
    import re
    import time
    out = tmp_path / "ns-run"
    # a host without a multicast route: a namespace of its own with lo down
    p = subprocess.Popen(["unshare", "-n", "bash", str(REPO / "scripts" / "run.sh"),
                          "--episodes", "3000", "--seed", "3", "--quiet", "--out", str(out)],
                         stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True,
                         cwd=tmp_path, start_new_session=True)
    try:
        cmd = None
        end = time.monotonic() + 300
        lines = []
        while time.monotonic() < end:
            line = p.stdout.readline()
            if not line:
                break
            lines.append(line)
            m = re.search(r"\(as root\): (nsenter --net=/proc/\d+/ns/net \S+covmonitor)", line)
            if m:
                cmd = m.group(1)
                break
        assert cmd, "".join(lines)
        r = subprocess.run(cmd.split() + ["--once", "--timeout", "60"], capture_output=True,
                           text=True, timeout=120, env=dict(os.environ))
        assert r.returncode == 0, r.stdout + r.stderr
        # (the total is the run's 3000, or 500 if the monitor missed COV_RUN)
        assert re.search(r"\] \d+/(3000|500) ", r.stdout), r.stdout
    finally:
        import signal
        os.killpg(p.pid, signal.SIGINT)  # Ctrl-C: covrun stops its children
        try:
            p.wait(timeout=60)
        except subprocess.TimeoutExpired:
            os.killpg(p.pid, signal.SIGKILL)
            p.wait()


@pytest.mark.skipif(not (REPO / "build" / "bin" / "covrun").is_file()
                    or not (REPO / ".venv" / "bin" / "covplot").is_file(),
                    reason="needs the repository's build/ and .venv (bash scripts/setup.sh)")
def test_run_sh_paths_are_the_callers(tmp_path):
    """A user's own experiment file and --out, relative to the folder run.sh
    is called from (before, run.sh changed into the repository first: the
    file was not found there, and a relative --out would have landed in it)."""
    work = tmp_path / "mine"
    work.mkdir()
    (work / "f.csv").write_text("1,1,0,0,0\n1,1,0,0,0\n0,0,0,0,0\n0,0,0,1,1\n0,0,0,1,1\n")
    (work / "my.ini").write_text(
        "[experiment]\nepisodes = 20\n[world]\nsize_x = 5\nsize_y = 5\nsize_z = 3\n"
        "drones = 2\nfov_deg = 30\nfield = f.csv\nmax_steps = 300\n[evaluation]\n"
        "every = 10\nstarts = 5\n")
    r = subprocess.run(["bash", str(REPO / "scripts" / "run.sh"), "my.ini", "--quiet",
                        "--out", "r1"], capture_output=True, text=True, timeout=600, cwd=work,
                       env={k: v for k, v in os.environ.items() if k != "COV_BUILD_DIR"})
    if r.returncode == 77:
        pytest.skip("no multicast route and no network namespace here")
    assert r.returncode == 0, r.stdout + r.stderr
    assert (work / "r1" / "log.lcm").is_file() and (work / "r1" / "theta.ckpt").is_file()
    assert png_size(work / "r1" / "convergence.png") == (1400, 560)
    assert not (REPO / "r1").exists()

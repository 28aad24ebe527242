"""Shared fixtures: small logs made with covtrain, and a way to run the tools.

The C build is found through $COV_BUILD_DIR (default <repo>/build): its
bin/covtrain makes the logs and its python/ folder holds the LCM types that
lcm-gen generated (the tools find them through the same variable).
"""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
BUILD = Path(os.environ.get("COV_BUILD_DIR", REPO / "build")).resolve()
COVTRAIN = BUILD / "bin" / "covtrain"
EXPERIMENTS = REPO / "experiments"
SEEDS = (1, 2, 3)
# experiment -> episodes trained in the test runs (full length: each < 0.2 s)
RUNS = {"exp1-baseline": 500, "exp2-foi": 500, "exp3-fov": 500}

os.environ["COV_BUILD_DIR"] = str(BUILD)  # for the tools, in and out of process
os.environ.pop("COV_LCMTYPES_PY", None)


def pytest_configure(config):
    if not COVTRAIN.is_file() or not (BUILD / "python" / "cov" / "episode_t.py").is_file():
        raise pytest.UsageError(
            f"no covtrain or generated Python LCM types under COV_BUILD_DIR={BUILD}: build "
            f"first (ninja -C {BUILD} covtrain cov_lcmtypes_py)")
    sys.path.insert(0, str(BUILD / "python"))


def covtrain(config, out, *args):
    r = subprocess.run([str(COVTRAIN), str(config), "--out", str(out), "--quiet", "--force",
                        *map(str, args)], cwd=REPO, capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    return out


def read_summary(run_dir):
    from covtools import summary
    return summary.read(Path(run_dir) / "summary.txt")


def md_rows(text, first=None):
    """The rows of a Markdown table (covtools.mdtable.rows), cells stripped."""
    from covtools import mdtable
    return mdtable.rows(text, first)


def md_has_row(text, *cells):
    """Whether some row of a Markdown table in text begins with these cells
    (stripped of the padding that aligns the columns)."""
    for line in text.splitlines():
        s = line.strip()
        if s.startswith("|") and s.endswith("|"):
            row = [c.strip() for c in s[1:-1].split("|")]
            if row[:len(cells)] == list(cells):
                return True
    return False


@pytest.fixture(scope="session")
def runs(tmp_path_factory):
    """DIR/EXPERIMENT/seed-NN/{log.lcm,summary.txt}, the layout covreport reads."""
    root = tmp_path_factory.mktemp("runs")
    for exp, episodes in RUNS.items():
        (root / exp).mkdir()
        for s in SEEDS:
            # the experiment's own length: no --episodes override, so that the
            # runs are the plain experiment (covtools.groups names them so)
            assert f"episodes = {episodes}" in (EXPERIMENTS / f"{exp}.ini").read_text()
            covtrain(EXPERIMENTS / f"{exp}.ini", root / exp / f"seed-{s:02d}", "--seed", s)
    return root


@pytest.fixture(scope="session")
def short_run(tmp_path_factory):
    """One 60-episode run of experiment 2 with the change moved to 30."""
    out = tmp_path_factory.mktemp("short") / "run"
    covtrain(EXPERIMENTS / "exp2-foi.ini", out, "--episodes", 60, "--set", "change.episode=30",
             "--seed", 7)
    return out


def rewrite_log(src, dst, keep=lambda i, channel, data: data):
    """Copies an LCM log event by event; keep(i, channel, data) gives the
    event's new data, or None to leave it out."""
    import lcm
    out = lcm.EventLog(str(dst), "w", overwrite=True)
    for i, ev in enumerate(lcm.EventLog(str(src), "r")):
        data = keep(i, ev.channel, ev.data)
        if data is not None:
            out.write_event(ev.timestamp, ev.channel, data)
    out.close()
    return dst


def strip_run(src, dst):
    """The log as a version before COV_RUN would have written it."""
    return rewrite_log(src, dst, lambda i, ch, d: None if ch == "COV_RUN" else d)


@pytest.fixture(scope="session")
def old_logs(runs, tmp_path_factory):
    """exp2-foi and exp3-fov seed 1 and 3 logs without their COV_RUN:
    {(experiment, seed): path}."""
    d = tmp_path_factory.mktemp("old")
    out = {}
    for exp in ("exp2-foi", "exp3-fov"):
        for s in (1, 3):
            (d / exp / f"seed-{s:02d}").mkdir(parents=True)
            out[exp, s] = strip_run(runs / exp / f"seed-{s:02d}" / "log.lcm",
                                    d / exp / f"seed-{s:02d}" / "log.lcm")
    return out


def tool(name):
    """Command line of a tool: its console script beside this Python (the
    installed entry point), else python -m covtools.<module>."""
    exe = Path(sys.executable).parent / name
    if exe.is_file():
        return [str(exe)]
    mod = {"covplot": "plot", "covshow": "show", "covreport": "report",
           "covmonitor": "monitor", "covsweep": "sweep", "covexport": "export",
           "covanim": "anim"}[name]
    return [sys.executable, "-m", f"covtools.{mod}"]


def run_tool(name, *args, env=None, timeout=120, cwd=None):
    e = dict(os.environ)
    if env:
        e.update(env)
    return subprocess.run(tool(name) + [str(a) for a in args], capture_output=True, text=True,
                          env=e, timeout=timeout, cwd=cwd or REPO)


def png_size(path):
    """(width, height) from a PNG's header; asserts it is a PNG."""
    data = Path(path).read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", f"{path}: not a PNG"
    assert data[12:16] == b"IHDR"
    w = int.from_bytes(data[16:20], "big")
    h = int.from_bytes(data[20:24], "big")
    assert data[-8:-4] == b"IEND", f"{path}: PNG without its IEND chunk"
    return w, h


@pytest.fixture(scope="session")
def have_unshare():
    if shutil.which("unshare") is None or shutil.which("ip") is None:
        pytest.skip("unshare or ip missing")
    r = subprocess.run(["unshare", "-n", "true"], capture_output=True)
    if r.returncode != 0:
        pytest.skip("cannot make a private network namespace here: "
                    + r.stderr.decode(errors="replace").strip())


def read_raw(log):
    """The log's COV_EPISODE and COV_EVAL messages, read here with lcm.EventLog
    and the generated classes (not through covtools): ({episode: msg},
    {episode: msg})."""
    import lcm
    from cov import episode_t, eval_t
    eps, evs = {}, {}
    for ev in lcm.EventLog(str(log), "r"):
        if ev.channel == "COV_EPISODE":
            m = episode_t.decode(ev.data)
            eps[m.episode] = m
        elif ev.channel == "COV_EVAL":
            m = eval_t.decode(ev.data)
            evs[m.episode] = m
    return eps, evs

"""covexport (per-episode scalars as CSV) against the logs read directly, and
covanim (an episode, step by step) on a real covrun log, checked against it."""

import csv
import io
import math
import shutil
import subprocess

import pytest

from conftest import BUILD, EXPERIMENTS, REPO, read_raw, rewrite_log, run_tool

COVRUN = BUILD / "bin" / "covrun"


def test_covexport_episodes_are_the_log(runs):
    d = runs / "exp2-foi"
    r = run_tool("covexport", d)
    assert r.returncode == 0, r.stderr
    rows = list(csv.DictReader(io.StringIO(r.stdout)))
    assert len(rows) == 3 * 500
    for s in (1, 2, 3):
        log = d / f"seed-{s:02d}" / "log.lcm"
        eps, _ = read_raw(log)
        mine = [row for row in rows if row["run"] == str(log)]
        assert [int(row["episode"]) for row in mine] == sorted(eps)
        for row in mine:
            m = eps[int(row["episode"])]
            assert row["config"] == "exp2-foi" and row["seed"] == str(s)
            assert int(row["steps"]) == m.steps and int(row["optimal_steps"]) == m.optimal_steps
            assert row["success"] == ("1" if m.success else "0")
            assert float(row["epsilon"]) == m.epsilon and float(row["reward"]) == m.reward
            assert int(row["phase"]) == m.phase and row["foi_name"] == m.foi_name
            assert int(row["total_steps"]) == m.total_steps
            assert int(row["lp_solves"]) == m.lp_solves
            assert int(row["lp_failures"]) == m.lp_failures <= m.lp_solves
            want = (m.steps / m.optimal_steps if m.success else math.inf)
            assert float(row["steps_per_optimal"]) == want


def test_covexport_evals(runs, tmp_path):
    log = runs / "exp1-baseline" / "seed-02" / "log.lcm"
    out = tmp_path / "ev.csv"
    r = run_tool("covexport", log, "--evals", "-o", out)
    assert r.returncode == 0 and r.stdout == "", r.stderr
    rows = list(csv.DictReader(out.open()))
    _, evs = read_raw(log)
    assert [int(x["episode"]) for x in rows] == sorted(evs)
    for x in rows:
        m = evs[int(x["episode"])]
        assert float(x["success_rate"]) == m.success_rate
        assert int(x["successes"]) == m.successes and int(x["starts"]) == m.starts


@pytest.fixture(scope="module")
def covrun_log(tmp_path_factory, request):
    if not COVRUN.is_file():
        pytest.skip(f"no {COVRUN} in this build")
    request.getfixturevalue("have_unshare")
    d = tmp_path_factory.mktemp("anim") / "run"
    r = subprocess.run(["sh", str(REPO / "scripts" / "netns.sh"), str(COVRUN),
                        str(EXPERIMENTS / "exp1-baseline.ini"), "--episodes", "60", "--seed",
                        "2", "--out", str(d), "--quiet"], capture_output=True, text=True,
                       timeout=240, cwd=REPO)
    if r.returncode == 77:
        pytest.skip("no network namespace")
    assert r.returncode == 0, r.stdout + r.stderr
    return d


def test_covanim_gif(covrun_log, tmp_path):
    from PIL import Image
    out = tmp_path / "a.gif"
    r = run_tool("covanim", covrun_log, "-o", out, "--episode", "0", "--episode", "59",
                 "--max-frames", "30", "--size", "640x360", timeout=600)
    assert r.returncode == 0, r.stderr
    im = Image.open(out)
    assert im.format == "GIF" and im.size == (640, 360)
    from covtools import logs
    run = logs.read_log(covrun_log)
    shown = []
    for e in (0, 59):
        n = run.episodes[e].steps + 1  # states 0 .. steps
        k = max(1, -(-(n - 1) // (30 - 1)))
        shown.append(len(range(0, n, k)) + ((n - 1) % k != 0))
    assert f": {max(shown)} frames, episodes 0, 59" in r.stderr, r.stderr
    # Pillow merges identical frames (the pause on the last state) into one
    assert 2 <= im.n_frames <= max(shown) <= 31
    # refuses to overwrite without --force
    r = run_tool("covanim", covrun_log, "-o", out, "--episode", "59")
    assert r.returncode == 2 and "--force" in r.stderr


def test_covanim_over_log_segments(covrun_log, tmp_path):
    """A run whose recorder went on in log.1.lcm (restarted, or covrun
    --resume): the episodes of the later segment are animated too, the same
    GIF as from the whole log."""
    from cov import state_t
    import lcm
    seg = tmp_path / "run"
    seg.mkdir()
    for f in ("run.id", "run.ini", "theta.ckpt"):
        shutil.copy(covrun_log / f, seg / f)
    src = covrun_log / "log.lcm"
    cut = next(i for i, ev in enumerate(lcm.EventLog(str(src), "r"))
               if ev.channel == "COV_STATE" and state_t.decode(ev.data).episode == 30)
    rewrite_log(src, seg / "log.lcm", lambda i, ch, d: d if i < cut else None)
    rewrite_log(src, seg / "log.1.lcm",
                lambda i, ch, d: d if i >= cut and ch != "COV_RUN" else None)
    outs = []
    for d in (covrun_log, seg):
        outs.append(tmp_path / f"{d.name}-{len(outs)}.gif")
        r = run_tool("covanim", d, "-o", outs[-1], "--episode", "0", "--episode", "59",
                     "--max-frames", "10", "--size", "320x180", timeout=600)
        assert r.returncode == 0, r.stderr
        assert "episodes 0, 59" in r.stderr
    assert outs[0].read_bytes() == outs[1].read_bytes()


def test_covanim_checks_the_states(covrun_log, tmp_path):
    """A state whose coverage disagrees with the footprints (re-sealed, so its
    CRC passes) is refused, naming the episode and step."""
    import zlib
    from covtools import lcmtypes
    state_t = lcmtypes.load_type("state_t")

    def tamper(i, ch, data):
        if ch != "COV_STATE":
            return data
        m = state_t.decode(data)
        if m.episode == 59 and m.step == 1 and m.sender == -1:
            m.coverage += 1
            raw = m.encode()
            m.crc = zlib.crc32(raw[:-4]) - (1 << 32 if zlib.crc32(raw[:-4]) >= 1 << 31 else 0)
            return m.encode()
        return data
    d = tmp_path / "run"
    d.mkdir()
    (d / "run.id").write_bytes((covrun_log / "run.id").read_bytes())
    rewrite_log(covrun_log / "log.lcm", d / "log.lcm", tamper)
    r = run_tool("covanim", d, "-o", tmp_path / "x.gif", "--episode", "59")
    assert r.returncode == 2 and "episode 59 step 1" in r.stderr, r.stderr
    assert not (tmp_path / "x.gif").exists()


def test_covanim_on_a_covtrain_log_says_what_to_do(runs, tmp_path):
    r = run_tool("covanim", runs / "exp1-baseline" / "seed-01", "-o", tmp_path / "x.gif")
    assert r.returncode == 2 and "no COV_STATE" in r.stderr and "covrun" in r.stderr


def test_covanim_greedy_after_learning(covrun_log, tmp_path):
    """--greedy: episode 0 beside the greedy rollout of the run's final theta
    from the same start (covswarm: the C cores), checked against the log's
    world; a wrong configuration or a missing one is refused."""
    from PIL import Image
    out = tmp_path / "g.gif"
    r = run_tool("covanim", covrun_log, "--greedy", "-o", out, "--max-frames", "20",
                 timeout=600)
    assert r.returncode == 0, r.stderr
    import re
    m = re.search(r"episodes 0 and the greedy rollout \((\d+) steps\)", r.stderr)
    assert m and 1 <= int(m.group(1)) <= 100, r.stderr
    assert Image.open(out).n_frames >= 2
    # the rollout's configuration must be the run's
    r = run_tool("covanim", covrun_log, "--greedy", "-o", tmp_path / "x.gif",
                 "--config", EXPERIMENTS / "exp6-three-drones.ini")
    assert r.returncode == 2 and "--greedy" in r.stderr, r.stderr
    d = tmp_path / "bare"
    d.mkdir()
    (d / "log.lcm").symlink_to(covrun_log / "log.lcm")
    (d / "run.id").symlink_to(covrun_log / "run.id")
    (d / "theta.ckpt").symlink_to(covrun_log / "theta.ckpt")
    r = run_tool("covanim", d, "--greedy", "-o", tmp_path / "y.gif")
    assert r.returncode == 2 and "run.ini" in r.stderr, r.stderr
    assert not (tmp_path / "x.gif").exists() and not (tmp_path / "y.gif").exists()


def test_covanim_titles_fit_their_panels(covrun_log, tmp_path, monkeypatch):
    """Every panel's title stays inside the picture (wrapped to its panel):
    the greedy panel's, with '1 step in k shown', ran off the right edge."""
    from covtools import anim, figs
    plt = figs.pyplot()
    real_close, seen = plt.close, []

    def close(fig=None):
        if fig is not None and hasattr(fig, "axes"):
            r = fig.canvas.get_renderer()
            seen.append([(ax.title.get_window_extent(r), ax.get_window_extent(r))
                         for ax in fig.axes] + [fig.bbox.width])
        return real_close(fig)

    monkeypatch.setattr(plt, "close", close)
    for size in ("640x360", "900x420"):
        assert anim.main([str(covrun_log), "--greedy", "--max-frames", "10", "--size", size,
                          "-o", str(tmp_path / f"t{size}.gif")]) == 0
    assert len(seen) == 2
    for *panels, width in seen:
        titles = sorted((t for t, _ in panels), key=lambda t: t.x0)
        for t in titles:
            assert t.x0 >= 0 and t.x1 <= width, (t, width)
        for a, b in zip(titles, titles[1:]):
            assert a.x1 <= b.x0, (a, b)  # neighbours' titles never overlap

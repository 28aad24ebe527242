"""covplot and covshow write valid PNGs of the asked pixel size."""

import numpy as np
import pytest

from conftest import EXPERIMENTS, png_size, read_raw, run_tool


def not_blank(path):
    """The picture has some content: more than a handful of distinct colours."""
    import matplotlib.image as mpimg
    img = mpimg.imread(str(path))
    return len(np.unique(img.reshape(-1, img.shape[-1]), axis=0)) > 20


def ok(r):
    assert r.returncode == 0, r.stderr
    assert "Traceback" not in r.stderr
    return r


@pytest.mark.parametrize("args, size", [
    ([], (1000, 600)),
    (["--log", "--size", "640x480"], (640, 480)),
    (["--ratio", "--log", "--width", "900", "--height", "500"], (900, 500)),
    (["--greedy", "--title", "greedy", "--size", "700x400"], (700, 400)),
    (["--ratio", "--smooth", "10", "--height", "450"], (1000, 450)),
])
def test_covplot_seed_folder(runs, tmp_path, args, size):
    out = tmp_path / "fig.png"
    ok(run_tool("covplot", runs / "exp2-foi", "-o", out, *args))
    assert png_size(out) == size
    assert not_blank(out)


def test_covplot_overlays_logs_and_folders(runs, tmp_path):
    out = tmp_path / "fig.png"
    ok(run_tool("covplot", runs / "exp1-baseline" / "seed-01" / "log.lcm",
                runs / "exp2-foi" / "seed-01", runs / "exp3-fov", "--label", "one",
                "--label", "two", "--label", "three", "--log", "-o", out))
    assert png_size(out) == (1000, 600)


def test_covplot_label_count(runs, tmp_path):
    r = run_tool("covplot", runs / "exp2-foi", "--label", "a", "--label", "b",
                 "-o", tmp_path / "f.png")
    assert r.returncode == 2 and "--label" in r.stderr


def test_covshow_episode_and_start(runs, tmp_path):
    log = runs / "exp2-foi" / "seed-01" / "log.lcm"
    out = tmp_path / "show.png"
    ok(run_tool("covshow", log, "--episode", "249", "-o", out))
    assert png_size(out) == (520, 620)
    assert not_blank(out)
    ok(run_tool("covshow", log, "--episode", "0", "--start", "--size", "600x700", "-o", out))
    assert png_size(out) == (600, 700)


def test_covshow_converged_one_panel_per_phase(runs, tmp_path):
    out = tmp_path / "conv.png"
    ok(run_tool("covshow", runs / "exp2-foi" / "seed-02", "--converged", "-o", out))
    assert png_size(out) == (1040, 620)


def test_covshow_field_sources(runs, old_logs, tmp_path):
    """The log's COV_RUN message gives the same picture as the experiment
    file and field CSVs do for the same log recorded without it (--config,
    or --field with --grid, the explicit fallback for older logs)."""
    log = runs / "exp2-foi" / "seed-03" / "log.lcm"
    old = old_logs["exp2-foi", 3]
    outs = []
    for i, (src, extra) in enumerate([(log, []),
                                      (old, ["--config", EXPERIMENTS / "exp2-foi.ini"]),
                                      (log, ["--config", EXPERIMENTS / "exp2-foi.ini"])]):
        out = tmp_path / f"s{i}.png"
        r = ok(run_tool("covshow", src, "--episode", "100", "--episode", "400", "-o", out,
                        "--title", "t", *extra))
        outs.append(out.read_bytes())
        # with COV_RUN, the options are not read, and covshow says so
        assert ("not read" in r.stderr) == (src == log and bool(extra)), r.stderr
    assert outs[0] == outs[1] == outs[2]
    for i, (src, extra) in enumerate([
            (log, []), (old, ["--field", EXPERIMENTS / "fields" / "foi-1.csv",
                              "--grid", "7,7,4"])]):
        ok(run_tool("covshow", src, "--episode", "400", "-o", tmp_path / f"f{i}.png",
                    "--title", "t", *extra))
    assert (tmp_path / "f0.png").read_bytes() == (tmp_path / "f1.png").read_bytes()
    # a change that is only the FOV: phase 1 keeps [world] field, footprints widen
    ok(run_tool("covshow", runs / "exp3-fov" / "seed-01", "--converged", "-o", tmp_path / "a.png",
                "--title", "t"))
    ok(run_tool("covshow", old_logs["exp3-fov", 1], "--converged", "--config",
                EXPERIMENTS / "exp3-fov.ini", "-o", tmp_path / "b.png", "--title", "t"))
    assert (tmp_path / "a.png").read_bytes() == (tmp_path / "b.png").read_bytes()


def test_covshow_rejects_the_wrong_field(old_logs, tmp_path):
    """An older log drawn with the wrong field or grid is refused."""
    log = old_logs["exp2-foi", 1]
    eps, _ = read_raw(log)
    # an episode after the change ends on foi-1; foi-0 has the same cell count
    e = next(e for e in range(250, 500) if eps[e].success)
    r = run_tool("covshow", log, "--episode", e, "--field",
                 EXPERIMENTS / "fields" / "foi-0.csv", "--grid", "7,7,4", "-o", tmp_path / "x.png")
    assert r.returncode == 2
    assert len(r.stderr.strip().splitlines()) == 1 and "foi-0.csv" in r.stderr
    assert not (tmp_path / "x.png").exists()
    r = run_tool("covshow", log, "--episode", "10", "--field",
                 EXPERIMENTS / "fields" / "foi-0.csv", "--grid", "5,5,3", "-o", tmp_path / "x.png")
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert not (tmp_path / "x.png").exists()

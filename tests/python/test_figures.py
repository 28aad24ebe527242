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


def test_covshow_field_sources(runs, tmp_path):
    """--config (the phase's field from the INI), --field, --fields DIR and
    --grid all give the same picture of a run on foi-0 -> foi-1."""
    log = runs / "exp2-foi" / "seed-03" / "log.lcm"
    outs = []
    for i, extra in enumerate([[], ["--config", EXPERIMENTS / "exp2-foi.ini"],
                               ["--fields", EXPERIMENTS / "fields", "--grid", "7,7,4"]]):
        out = tmp_path / f"s{i}.png"
        ok(run_tool("covshow", log, "--episode", "100", "--episode", "400", "-o", out,
                    "--title", "t", *extra))
        outs.append(out.read_bytes())
    assert outs[0] == outs[1] == outs[2]
    out = tmp_path / "f.png"
    ok(run_tool("covshow", log, "--episode", "400", "--field",
                EXPERIMENTS / "fields" / "foi-1.csv", "-o", out))
    # a field change that is only the FOV: phase 1 keeps [world] field
    ok(run_tool("covshow", runs / "exp3-fov" / "seed-01", "--converged", "--config",
                EXPERIMENTS / "exp3-fov.ini", "-o", out))


def test_covshow_rejects_the_wrong_field(runs, tmp_path):
    log = runs / "exp2-foi" / "seed-01" / "log.lcm"
    eps, _ = read_raw(log)
    # an episode after the change ends on foi-1; foi-0 has the same cell count
    e = next(e for e in range(250, 500) if eps[e].success)
    r = run_tool("covshow", log, "--episode", e, "--field",
                 EXPERIMENTS / "fields" / "foi-0.csv", "-o", tmp_path / "x.png")
    assert r.returncode == 2
    assert len(r.stderr.strip().splitlines()) == 1 and "foi-0.csv" in r.stderr
    assert not (tmp_path / "x.png").exists()
    r = run_tool("covshow", log, "--episode", "10", "--grid", "5,5,3", "-o", tmp_path / "x.png")
    assert r.returncode == 2 and "Traceback" not in r.stderr

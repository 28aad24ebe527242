"""Figures people would rather look at (issue 14): the main job's convergence
figure, one legend entry for identical phase-0 curves, covshow --start,
a field CSV with a byte-order mark."""

import numpy as np
import pytest

from conftest import EXPERIMENTS, png_size


@pytest.fixture
def capture(monkeypatch):
    """Runs a tool's main in process and returns the figure it would save."""
    from covtools import figs
    got = {}

    def save(fig, path):
        got["fig"] = fig
    monkeypatch.setattr(figs, "save", save)

    def run(main, argv):
        rc = main(argv)
        assert rc == 0
        return got.pop("fig")
    return run


def legend(ax):
    return [t.get_text() for t in ax.get_legend().get_texts()]


def test_main_figure_names_run_optimum_and_ratio(runs, capture, tmp_path):
    from covtools import plot
    fig = capture(plot.main, [str(runs / "exp2-foi" / "seed-03"), "--log", "--optimal",
                              "--beside-ratio", "-o", str(tmp_path / "c.png")])
    assert fig._suptitle.get_text() == \
        "exp2-foi, seed 3: episode length and steps / optimal"
    steps, ratio = fig.axes
    assert steps.get_yscale() == "log" and ratio.get_ylabel().startswith("steps / optimal")
    assert "optimum (exact minimum from the start)" in legend(steps)
    assert "optimum (steps = optimal)" in legend(ratio)
    # the optimum drawn is the log's optimal_steps, episode by episode
    from covtools import logs
    run = logs.read_log(runs / "exp2-foi" / "seed-03")
    line = next(l for l in steps.get_lines() if l.get_label().startswith("optimum"))
    assert np.array_equal(line.get_ydata(), run.optimal.astype(float))
    one = next(l for l in ratio.get_lines() if l.get_label().startswith("optimum"))
    assert set(one.get_ydata()) == {1.0}


def test_main_figure_is_written(runs, tmp_path):
    from conftest import run_tool
    out = tmp_path / "c.png"
    r = run_tool("covplot", runs / "exp1-baseline" / "seed-01", "--log", "--optimal",
                 "--beside-ratio", "-o", out, "--size", "1400x560")
    assert r.returncode == 0, r.stderr
    assert png_size(out) == (1400, 560)


def test_identical_phase0_curves_share_one_legend_entry(runs, capture, tmp_path):
    from covtools import plot
    exps = ["exp1-baseline", "exp2-foi", "exp3-fov"]
    args = [str(runs / e) for e in exps]
    for e in exps:
        args += ["--label", e]
    fig = capture(plot.main, args + ["-o", str(tmp_path / "a.png")])
    labels = legend(fig.axes[0])
    shared = [l for l in labels if "identical before episode 250" in l]
    assert shared == ["exp1-baseline, exp2-foi, exp3-fov: identical before episode 250"]
    assert [l for l in labels if l in exps] == exps
    # each experiment's own line starts at the change
    for l in fig.axes[0].get_lines():
        if l.get_label() in exps:
            assert min(l.get_xdata()) == 249
    # curves that differ before the change keep their own entries
    fig = capture(plot.main, [str(runs / "exp2-foi" / "seed-01"),
                              str(runs / "exp3-fov" / "seed-02"), "-o", str(tmp_path / "b.png")])
    assert not any("identical" in l for l in legend(fig.axes[0]))


def test_covshow_start_is_not_labelled_success(runs, capture, tmp_path):
    from covtools import show
    d = runs / "exp1-baseline" / "seed-01"
    fig = capture(show.main, [str(d), "--episode", "499", "--start", "-o",
                              str(tmp_path / "s.png")])
    title = fig.axes[0].get_title().splitlines()
    assert title[1].startswith("start state: ")
    assert title[2].startswith("then ") and not title[2].endswith("success"), title
    fig = capture(show.main, [str(d), "--episode", "499", "-o", str(tmp_path / "f.png")])
    title = fig.axes[0].get_title().splitlines()
    assert title[1].startswith("final state: ")


def test_field_csv_with_a_byte_order_mark(tmp_path):
    from covtools import fields
    from covtools.errors import BadInput
    src = (EXPERIMENTS / "fields" / "foi-0.csv").read_text()
    plain = fields.read_field(EXPERIMENTS / "fields" / "foi-0.csv", 7, 7)
    bom = tmp_path / "bom.csv"
    bom.write_bytes(b"\xef\xbb\xbf" + src.encode())
    assert np.array_equal(fields.read_field(bom, 7, 7), plain)
    # an invisible character elsewhere is named, visibly
    odd = tmp_path / "odd.csv"
    lines = src.splitlines()
    i = next(k for k, l in enumerate(lines) if l and not l.startswith("#"))
    lines[i] = "\u200b" + lines[i]
    odd.write_text("\n".join(lines) + "\n")
    with pytest.raises(BadInput, match=r"\\u200b"):
        fields.read_field(odd, 7, 7)
    # an experiment file saved with a byte-order mark reads too
    ini = tmp_path / "e.ini"
    ini.write_bytes(b"\xef\xbb\xbf" + (EXPERIMENTS / "exp2-foi.ini").read_bytes()
                    .replace(b"fields/", str(EXPERIMENTS / "fields").encode() + b"/"))
    assert fields.Experiment(ini).grid == (7, 7, 4)


def test_long_labels_fit_their_panels(tmp_path, monkeypatch):
    """A run made with overrides is labelled with all of them; its legend
    stays inside its panel (wrapped), and the panels keep their width (a
    legend wider than its panel made tight_layout squeeze it, the legend
    over the curves)."""
    from conftest import covtrain
    from covtools import figs, plot
    d = covtrain(EXPERIMENTS / "exp1-baseline.ini", tmp_path / "run", "--episodes", 60,
                 "--seed", 3, "--set", "learning.alpha=0.2", "--set", "learning.gamma=0.85")
    got = {}
    real_save = figs.save

    def keep(fig, path):
        r = fig.canvas.get_renderer()
        got["axes"] = [(ax.get_window_extent(r).width, ax.get_legend().get_window_extent(r))
                       for ax in fig.axes]
        got["w"] = fig.bbox.width
        real_save(fig, path)

    monkeypatch.setattr(figs, "save", keep)
    for args in (["--beside-ratio"], []):
        assert plot.main([str(d), "--log", "--optimal", *args, "-o",
                          str(tmp_path / "f.png")]) == 0
        for aw, leg in got["axes"]:
            assert leg.width <= aw, (leg.width, aw)
            assert aw >= 0.3 * got["w"]


@pytest.mark.parametrize("k", [2, 3])
def test_drones_sharing_a_cell_are_drawn_side_by_side(k):
    """covanim's panel (and the environment's picture): drones on one ground
    cell at different altitudes are discs side by side within the cell, none
    over another; a drone alone stays at its cell's centre."""
    from covtools import figs, panel
    foi = np.zeros((7, 7), bool)
    foi[2:5, 2:5] = True
    fig = figs.figure((400, 420))
    ax = fig.add_axes((0.1, 0.15, 0.8, 0.8 * 400 / 420))
    p = panel.FieldPanel(ax, foi, k + 1)
    drones = [(3, 4, z) for z in range(1, k + 1)] + [(0, 0, 2)]
    fps = [np.zeros((7, 7), bool) for _ in drones]
    p.show(drones, fps, "status")
    fig.canvas.draw()
    r = fig.canvas.get_renderer()
    boxes = [d.get_window_extent(r) for d in p.dots]
    for i in range(k):
        col, row = p.dots[i].get_xydata()[0]
        assert 4 < col < 5 and 3 < row < 4  # inside cell (x 3, y 4)
        for j in range(i):
            assert not boxes[i].overlaps(boxes[j]), (i, j)
        assert p.labels[i].get_text() == str(i)
    assert tuple(p.dots[k].get_xydata()[0]) == (0.5, 0.5)
    figs.pyplot().close(fig)


def data_points(ax):
    """Every drawn point of the panel's curves, markers and lines, in pixels."""
    out = []
    for line in ax.get_lines():
        xy = np.asarray(line.get_xydata(), float)
        if len(xy):
            xy = line.get_transform().transform(xy)
            out.append((line, xy[np.isfinite(xy).all(axis=1)]))
    return out


def all_ratio(runs, capture, tmp_path, *extra):
    """The figure reproduce.sh draws as all-ratio.png, of the test runs."""
    from covtools import plot
    exps = ["exp1-baseline", "exp2-foi", "exp3-fov"]
    args = [str(runs / e) for e in exps]
    for e in exps:
        args += ["--label", e]
    return capture(plot.main, args + ["--ratio", "--log", "--smooth", "10", "--size", "1000x560",
                                      "-o", str(tmp_path / "r.png"), *extra])


def test_legend_covers_no_curve_marker_or_spike(runs, capture, tmp_path):
    """all-ratio.png's legend covered the change marker and the spike after
    it: no point of any line (curves, the change marks, the optimum) lies in
    the legend's box, nor does the change's label."""
    for extra in ([], ["--size", "700x420"]):
        fig = all_ratio(runs, capture, tmp_path, *extra)
        ax = fig.axes[0]
        r = fig.canvas.get_renderer()
        box = ax.get_legend().get_window_extent(r)
        for line, xy in data_points(ax):
            inside = ((xy[:, 0] > box.x0) & (xy[:, 0] < box.x1) & (xy[:, 1] > box.y0)
                      & (xy[:, 1] < box.y1))
            assert not inside.any(), (line.get_label(), xy[inside][:3])
        for text in ax.texts:
            assert not text.get_window_extent(r).overlaps(box), text.get_text()
        marks = [l for l in ax.get_lines() if l.get_gid() == "change-mark"]
        assert len(marks) == 2  # exp2-foi and exp3-fov, not exp1-baseline


def test_optimum_and_curves_have_their_own_colours(runs, capture, tmp_path):
    """The optimum line and the shared curve were both dark grey: every
    legend entry now differs from every other in colour or line style, and
    no curve is grey or black like the optimum."""
    import matplotlib.colors as mc
    fig = all_ratio(runs, capture, tmp_path)
    ax = fig.axes[0]
    leg = ax.get_legend()
    entries = []
    for h, t in zip(leg.legend_handles, leg.get_texts()):
        c = h.get_color() if h.get_linestyle() not in ("None", "") else h.get_markerfacecolor()
        entries.append((t.get_text(), np.array(mc.to_rgb(c)), h.get_linestyle()))
    opt = [e for e in entries if e[0].startswith("optimum")]
    assert len(opt) == 1
    for name, rgb, ls in entries:
        if name.startswith("optimum") or name.startswith("change"):
            continue
        assert ls != opt[0][2] or np.linalg.norm(rgb - opt[0][1]) > 0.3, name
        assert np.ptp(rgb) > 0.15, f"{name}: a grey curve"
    curves = [e for e in entries if not e[0].startswith(("optimum", "change"))]
    for i in range(len(curves)):
        for j in range(i):
            assert np.linalg.norm(curves[i][1] - curves[j][1]) > 0.15, \
                (curves[i][0], curves[j][0])


def test_change_line_only_where_every_curve_changes(runs, capture, tmp_path):
    from covtools import logs, plot
    fig = capture(plot.main, [str(runs / "exp1-baseline"), str(runs / "exp2-foi"),
                              "-o", str(tmp_path / "m.png")])
    ax = fig.axes[0]
    assert not [l for l in ax.get_lines() if l.get_gid() == "change-line"]
    marks = [l for l in ax.get_lines() if l.get_gid() == "change-mark"]
    assert len(marks) == 1
    x, y = marks[0].get_xydata()[0]
    exp2 = [logs.read_log(p) for p in logs.seed_logs(runs / "exp2-foi")]
    assert x == 250 and y == np.median([r.steps[250] for r in exp2])
    assert "change at episode 250 (exp2-foi)" in legend(ax)
    fig = capture(plot.main, [str(runs / "exp2-foi"), str(runs / "exp3-fov"),
                              "-o", str(tmp_path / "c.png")])
    ax = fig.axes[0]
    lines = [l for l in ax.get_lines() if l.get_gid() == "change-line"]
    assert len(lines) == 1 and set(lines[0].get_xdata()) == {250}
    assert not [l for l in ax.get_lines() if l.get_gid() == "change-mark"]


def test_y_axis_is_logarithmic_when_curves_span_decades(runs, capture, tmp_path):
    """The README's example (logs overlaid, no --log) drew a linear axis that
    squashed every late curve: the axis is now logarithmic when the curves
    span more than a factor of 20; --linear and --log force it."""
    from covtools import plot
    logs_ = [str(runs / "exp1-baseline" / f"seed-0{s}" / "log.lcm") for s in (1, 2)]
    out = str(tmp_path / "f.png")
    assert capture(plot.main, logs_ + ["-o", out]).axes[0].get_yscale() == "log"
    assert capture(plot.main, logs_ + ["--linear", "-o", out]).axes[0].get_yscale() == "linear"
    assert capture(plot.main, logs_ + ["--greedy", "-o", out]).axes[0].get_yscale() == "linear"
    # late episodes only vary little: linear
    fig = capture(plot.main, logs_ + ["--smooth", "50", "--ratio", "-o", out])
    ys = np.concatenate([l.get_ydata() for l in fig.axes[0].get_lines()
                         if l.get_label().startswith("exp1")])
    ys = ys[np.isfinite(ys) & (ys > 0)]
    assert (fig.axes[0].get_yscale() == "log") == (ys.max() / ys.min() > plot.AUTO_LOG)


def test_titles_say_what_and_of_which_runs(runs, capture, tmp_path):
    from covtools import plot
    out = str(tmp_path / "t.png")
    t = capture(plot.main, [str(runs / "exp2-foi"), "-o", out]).axes[0].get_title()
    assert t == "exp2-foi: episode length (median of 3 seeds per episode, interquartile band)"
    t = capture(plot.main, [str(runs / "exp1-baseline"), str(runs / "exp3-fov"), "--ratio",
                            "--smooth", "10", "-o", out]).axes[0].get_title()
    assert t.startswith("exp1-baseline, exp3-fov: steps / optimal (median of 3 seeds")
    assert t.endswith("rolling median of 10)")
    assert "per episode" not in t.split(":")[1].split("(")[0]

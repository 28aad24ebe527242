"""A covrun run folder holds its log in segments: log.lcm, then log.1.lcm,
... after the recorder was restarted or the run resumed (covrun --resume).
The tools read the run as all of them, as covrun's own summary does; before,
they read log.lcm alone and reported the first part of the run as the whole,
without a word."""

import csv
import io
import json
import shutil

from conftest import read_raw, rewrite_log, run_tool


def split_log(src, folder, at_episode, drop_run_in_later=True):
    """src's events into folder/log.lcm (before the first COV_EPISODE of
    at_episode) and folder/log.1.lcm (from it), the second without COV_RUN
    (a recorder restarted mid-run records none: it is sent once)."""
    from cov import episode_t
    import lcm
    folder.mkdir(parents=True)
    cut = None
    for i, ev in enumerate(lcm.EventLog(str(src), "r")):
        if ev.channel == "COV_EPISODE" and episode_t.decode(ev.data).episode == at_episode:
            cut = i
            break
    assert cut is not None
    rewrite_log(src, folder / "log.lcm", lambda i, ch, d: d if i < cut else None)
    rewrite_log(src, folder / "log.1.lcm", lambda i, ch, d: d if i >= cut and not (
        drop_run_in_later and ch == "COV_RUN") else None)
    return folder


def rows_without_run(r):
    assert r.returncode == 0, r.stderr
    rows = list(csv.DictReader(io.StringIO(r.stdout)))
    for row in rows:
        row.pop("run")
    return rows


def test_segmented_run_reads_as_the_whole_run(runs, tmp_path):
    src = runs / "exp2-foi" / "seed-01" / "log.lcm"
    seg = split_log(src, tmp_path / "exp2-foi" / "seed-01", 300)
    eps, _ = read_raw(seg / "log.lcm")
    assert max(eps) < 300  # the first segment alone is not the run
    # covexport: the same rows as the uninterrupted log's
    whole = rows_without_run(run_tool("covexport", src))
    assert len(whole) == 500
    assert rows_without_run(run_tool("covexport", seg)) == whole
    assert rows_without_run(run_tool("covexport", seg / "log.lcm")) == whole
    # a segment named by itself is read alone (this one has no run message)
    r = run_tool("covexport", seg / "log.1.lcm")
    assert r.returncode == 2 and "log.1.lcm: no COV_RUN" in r.stderr, r.stderr
    # covreport: the same convergence as the uninterrupted run
    one = tmp_path / "one" / "exp2-foi" / "seed-01"
    one.mkdir(parents=True)
    shutil.copy(src, one / "log.lcm")
    a = run_tool("covreport", tmp_path / "one", "--json")
    b = run_tool("covreport", tmp_path / "exp2-foi", "--json")
    assert a.returncode == 0 and b.returncode == 0, a.stderr + b.stderr
    ja, jb = json.loads(a.stdout)["experiments"], json.loads(b.stdout)["experiments"]
    assert ja["exp2-foi"]["aggregate"] == jb["exp2-foi"]["aggregate"]
    r = run_tool("covplot", seg, "-o", tmp_path / "f.png", "--beside-ratio")
    assert r.returncode == 0, r.stderr


def test_segment_of_another_run_refused(runs, tmp_path):
    """A later segment with a COV_RUN message of another run is no part of
    this run: refused, naming the segment."""
    a = split_log(runs / "exp2-foi" / "seed-01" / "log.lcm", tmp_path / "a", 300)
    b = split_log(runs / "exp2-foi" / "seed-02" / "log.lcm", tmp_path / "b", 300,
                  drop_run_in_later=False)
    shutil.copy(b / "log.lcm", a / "log.1.lcm")
    (a / "run.id").write_text("0\n")  # covtrain's run id: both runs carry it
    r = run_tool("covexport", a)
    assert r.returncode == 2 and r.stdout == "", r.stdout[:300]
    assert "log.1.lcm: not a segment of the run of" in r.stderr and "seed 2" in r.stderr, r.stderr


def test_short_run_among_seeds_is_named(runs, tmp_path):
    """A run whose log ends before its planned episodes (killed between two
    events: no torn event to warn of) aggregated with complete seeds: covreport
    and covplot say so, once, naming the log and the episodes it has."""
    d = tmp_path / "exp2-foi"
    for s in (1, 2):
        (d / f"seed-0{s}").mkdir(parents=True)
        shutil.copy(runs / "exp2-foi" / f"seed-0{s}" / "log.lcm", d / f"seed-0{s}" / "log.lcm")
    split_log(runs / "exp2-foi" / "seed-03" / "log.lcm", tmp_path / "cut", 120)
    (d / "seed-03").mkdir()
    shutil.copy(tmp_path / "cut" / "log.lcm", d / "seed-03" / "log.lcm")
    want = f"{d / 'seed-03' / 'log.lcm'}: episodes 0 .. 119 of the 500 its run planned"
    r = run_tool("covreport", d)
    assert r.returncode == 0, r.stderr
    assert f"covreport: warning: {want}" in r.stderr, r.stderr
    assert r.stderr.count("warning") == 1
    r = run_tool("covplot", d, "--beside-ratio", "-o", tmp_path / "f.png")
    assert r.returncode == 0, r.stderr
    assert f"covplot: warning: {want}" in r.stderr and r.stderr.count("warning") == 1, r.stderr
    # a torn log: the warning names the command, once, though read twice
    blob = (d / "seed-03" / "log.lcm").read_bytes()
    (d / "seed-03" / "log.lcm").write_bytes(blob[:-5])
    r = run_tool("covplot", d, "--beside-ratio", "-o", tmp_path / "f.png")
    assert r.returncode == 0, r.stderr
    assert r.stderr.count("covplot: warning:") == 2 and "torn" in r.stderr, r.stderr

"""covreport: its table's numbers against numbers computed here from
covtrain's summary.txt files and from the logs read directly."""

import json
import math
import statistics

import lcm
import pytest

from conftest import RUNS, SEEDS, md_has_row, read_raw, read_summary, run_tool


def table(text, first_col):
    """Rows {first cell: [cells]} of the Markdown table whose header starts
    with first_col."""
    lines = text.splitlines()
    want = [c.strip() for c in first_col.split("|")]
    start = next(i for i, l in enumerate(lines) if l.startswith("|") and
                 [c.strip() for c in l.strip("|").split("|")][:len(want)] == want)
    head = [c.strip() for c in lines[start].strip("|").split("|")]
    rows = {}
    for l in lines[start + 2:]:
        if not l.startswith("|"):
            break
        cells = [c.strip() for c in l.strip("|").split("|")]
        rows.setdefault(cells[0], []).append(dict(zip(head, cells)))
    return rows


def med_never(values):
    """Median with 'never' later than any episode."""
    v = sorted(math.inf if x is None else x for x in values)
    m = statistics.median(v)
    return "never" if math.isinf(m) else (f"{m:.0f}" if float(m).is_integer() else f"{m:.1f}")


def expect_cell(values):
    ok = [v for v in values if v is not None]
    worst = "never" if len(ok) < len(values) else str(max(ok))
    return f"{med_never(values)} / {worst} ({len(ok)}/{len(values)})"


def conv(s, key):
    return None if s[key] == "never" else int(s[key])


@pytest.fixture(scope="module")
def report(runs):
    r = run_tool("covreport", runs, "--per-seed", "--details", "--windows", "0-50,250-300")
    assert r.returncode == 0, r.stderr
    assert r.stderr == ""
    return r.stdout


def test_table_matches_summaries(runs, report):
    rows = table(report, "experiment")
    assert set(rows) == set(RUNS)
    for exp in RUNS:
        row = rows[exp][0]
        sums = [read_summary(runs / exp / f"seed-{s:02d}") for s in SEEDS]
        assert row["seeds"] == str(len(SEEDS))
        for t in ("3", "5"):
            assert row[f"conv. T={t}"] == expect_cell([conv(s, f"convergence_{t}") for s in sums])
            if "change_episode" in sums[0]:
                assert row["change"] == sums[0]["change_episode"]
                assert row[f"re-conv. T={t}"] == expect_cell(
                    [conv(s, f"reconvergence_{t}") for s in sums])
            else:
                assert row["change"] == "-" and row[f"re-conv. T={t}"] == "-"
        # the end-of-run evaluation is in every summary
        want = statistics.median(float(s["greedy_success_500"]) for s in sums)
        assert row["greedy success @500"] == f"{want:.2f}"


def test_greedy_columns_match_the_logs(runs, report):
    """Medians over seeds of COV_EVAL at 250 and 500, computed from the logs here."""
    rows = table(report, "experiment")
    for exp in RUNS:
        evs = [read_raw(runs / exp / f"seed-{s:02d}" / "log.lcm")[1] for s in SEEDS]
        for e in (250, 500):
            rate = statistics.median(ev[e].success_rate for ev in evs)
            ratios = [ev[e].mean_ratio for ev in evs if ev[e].mean_ratio >= 0]
            assert rows[exp][0][f"greedy success @{e}"] == f"{rate:.2f}"
            assert rows[exp][0][f"greedy steps/opt @{e}"] == f"{statistics.median(ratios):.2f}"


def test_per_seed_table_is_the_summary(runs, report):
    rows = table(report, "experiment | log")  # header starts with "| experiment | log |"
    for exp in RUNS:
        by_seed = {r["log"]: r for r in rows[exp]}
        assert len(by_seed) == len(SEEDS)
        for s in SEEDS:
            r = by_seed[f"seed-{s:02d}"]
            sm = read_summary(runs / exp / f"seed-{s:02d}")
            assert r["conv T=3"] == sm["convergence_3"]
            assert r["conv T=5"] == sm["convergence_5"]
            assert r["re-conv T=3"] == sm.get("reconvergence_3", "-")
            assert r["re-conv T=5"] == sm.get("reconvergence_5", "-")
            assert r["success @500"] == sm["greedy_success_500"]
            assert r["steps/opt @500"] == sm["greedy_ratio_500"]


def test_windows_and_details(runs, report):
    rows = table(report, "experiment | episodes 0-49")
    for exp in RUNS:
        meds = []
        for s in SEEDS:
            eps, _ = read_raw(runs / exp / f"seed-{s:02d}" / "log.lcm")
            meds.append(statistics.median(eps[e].steps for e in range(250, 300)))
        cell = rows[exp][0]["episodes 250-299"]
        m = statistics.median(meds)
        assert cell.split(" ")[0] == (f"{m:.0f}" if float(m).is_integer() else f"{m:.1f}")
    det = table(report, "experiment | env steps (median)")
    for exp in RUNS:
        steps = [read_raw(runs / exp / f"seed-{s:02d}" / "log.lcm")[0] for s in SEEDS]
        env = statistics.median(max(st.values(), key=lambda m: m.episode).total_steps
                                for st in steps)
        assert det[exp][0]["env steps (median)"] == f"{env:.0f}"


def test_json_and_output_file(runs, tmp_path):
    out = tmp_path / "r.json"
    r = run_tool("covreport", runs, "--json", "-o", out)
    assert r.returncode == 0 and r.stdout == "", r.stderr
    data = json.loads(out.read_text())
    exp = data["experiments"]["exp2-foi"]
    assert exp["aggregate"]["seeds"] == len(SEEDS)
    s = read_summary(runs / "exp2-foi" / "seed-01")
    seed = exp["seeds"][0]
    assert seed["conv"]["5.0"] == conv(s, "convergence_5")
    assert seed["greedy"]["250"]["success_rate"] == pytest.approx(
        float(s["greedy_success_250"]), abs=5e-4)


def test_one_experiment_folder(runs):
    """DIR may also be one experiment's folder of seed folders."""
    r = run_tool("covreport", runs / "exp2-foi")
    assert r.returncode == 0, r.stderr
    assert md_has_row(r.stdout, "exp2-foi", "3", "250")


def test_multiprocess_style_log_reads_the_same(runs, tmp_path):
    """A covrun log recorded by lcm-logger: other channels, events of different
    processes interleaved out of episode order, evaluations repeated by
    another sender. The report must not change."""
    src = runs / "exp2-foi" / "seed-02" / "log.lcm"
    events = [(ev.timestamp, ev.channel, ev.data) for ev in lcm.EventLog(str(src), "r")]
    # swap neighbours pairwise and interleave noise channels
    mixed = []
    for i in range(0, len(events) - 1, 2):
        mixed += [events[i + 1], ("x", "COV_STATE", b"\x01" * 40), events[i],
                  ("x", "COV_HEARTBEAT", b"\x00" * 12)]
    if len(events) % 2:
        mixed.append(events[-1])
    mixed += [("x", "COV_THETA", b"\x02" * 300), ("x", "COV_TD", b"\x03" * 30),
              ("x", "COV_ACTION", b"")]
    # the same evaluation once more, as if from drone 1
    from cov import eval_t
    for ts, ch, data in events:
        if ch == "COV_EVAL":
            m = eval_t.decode(data)
            m.sender = 1
            m.success_rate = 0.0  # must lose against sender 0
            mixed.append((ts, ch, m.encode()))
    d = tmp_path / "exp2-foi" / "seed-02"
    d.mkdir(parents=True)
    log = lcm.EventLog(str(d / "log.lcm"), "w", overwrite=True)
    for i, (ts, ch, data) in enumerate(mixed):
        log.write_event(1000 + i, ch, data)
    log.close()
    a = run_tool("covreport", tmp_path, "--per-seed")
    ref = tmp_path / "ref" / "exp2-foi"
    ref.mkdir(parents=True)
    (ref / "seed-02").symlink_to(src.parent)
    b = run_tool("covreport", tmp_path / "ref", "--per-seed")
    assert a.returncode == 0 and b.returncode == 0, a.stderr + b.stderr
    assert a.stdout == b.stdout


def test_results_page(runs, tmp_path):
    """The report generator embeds covreport's table and writes the comparison."""
    import os
    import subprocess
    import sys
    out = tmp_path / "results.md"
    r = subprocess.run([sys.executable, "-m", "covtools.results", str(runs), "-o", str(out),
                        "--figures", str(tmp_path / "figures"), "--times", "1,2,3,4"],
                       capture_output=True, text=True, env=dict(os.environ), timeout=120)
    assert r.returncode == 0, r.stderr
    text = out.read_text()
    table = run_tool("covreport", runs, "--details", "--windows",
                     "0-50,50-100,100-150,200-250,250-300,300-350,450-500").stdout
    assert table.strip() in text
    for exp in RUNS:
        assert md_has_row(text, exp)
    assert "## Side by side with the paper" in text and "## Where we differ" in text


def test_tables_are_tabulates_and_summaries_configparsers(tmp_path):
    """The Markdown tables come from tabulate (columns padded to one width,
    cells as formatted: 0.240 stays 0.240), summary.txt is read by a parser
    that refuses a malformed or repeated line with the file and line."""
    from covtools import mdtable, summary
    from covtools.errors import BadInput
    text = mdtable.table(["a", "long header"], [["x", "0.240"], ["never", "1e3"]])
    lines = text.splitlines()
    assert len({len(l) for l in lines}) == 1 and lines[1].startswith("|--")
    assert mdtable.rows(text, "a") == [["a", "long header"], ["x", "0.240"], ["never", "1e3"]]
    p = tmp_path / "summary.txt"
    p.write_text("experiment: e\nlog: /a path: with a colon/log.lcm\nwall_s: 0.5\n")
    assert summary.read(p) == {"experiment": "e", "log": "/a path: with a colon/log.lcm",
                               "wall_s": "0.5"}
    for bad, msg in (("seed: 1\nseed: 2\n", "line 2: 'seed' given twice"),
                     ("seed: 1\nno colon\n", "line 2: not 'key: value': 'no colon'")):
        p.write_text(bad)
        with pytest.raises(BadInput, match=msg):
            summary.read(p)
    assert summary.read(tmp_path / "none.txt", missing_ok=True) == {}

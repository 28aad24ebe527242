"""Logs that describe their run: the tools work from a log's COV_RUN message
alone (a log copied by itself draws the same figures), refuse a log without
one or with a damaged one (one line, exit 2), and the reader survives every
truncation and bit flip of the message without a traceback."""

import json
import os
import shutil
import zlib

import lcm
import pytest

from conftest import EXPERIMENTS, REPO, covtrain, rewrite_log, run_tool, strip_run
from covtools import logs, runinfo
from covtools.errors import BadInput

NO_RUN = "no COV_RUN message (recorded by an older version?)"


def run_event(log):
    """(index, data) of the log's first COV_RUN event."""
    for i, ev in enumerate(lcm.EventLog(str(log), "r")):
        if ev.channel == "COV_RUN":
            return i, ev.data
    raise AssertionError(f"{log}: no COV_RUN")


def with_crc(body):
    """A message's bytes before its CRC, completed with it."""
    return body + (zlib.crc32(body) & 0xFFFFFFFF).to_bytes(4, "big")


def recrc(msg):
    """Encodes a cov.run_t with the right CRC-32."""
    msg.crc = 0
    body = msg.encode()[:-4]
    crc = zlib.crc32(body) & 0xFFFFFFFF
    msg.crc = crc - (1 << 32) if crc >= 1 << 31 else crc
    data = msg.encode()
    assert data[:-4] == body
    return data


def replace_run(src, dst, data):
    return rewrite_log(src, dst, lambda i, ch, d: data if ch == "COV_RUN" else d)


def ok(r):
    assert r.returncode == 0, r.stderr
    assert "Traceback" not in r.stderr
    return r


def one_line_exit_2(r, *needles):
    assert r.returncode == 2, (r.returncode, r.stdout, r.stderr)
    assert "Traceback" not in r.stderr and "Traceback" not in r.stdout
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1, r.stderr
    for n in needles:
        assert str(n) in lines[0], (n, lines[0])
    return lines[0]


def test_the_message_describes_the_run(short_run):
    """What covtrain wrote: the resolved configuration and the worlds."""
    run = logs.read_log(short_run / "log.lcm")
    info = run.info
    assert info.kind == "train" and info.first_episode == 0 and info.checkpoint == ""
    assert info.overrides == ["experiment.episodes=60", "change.episode=30",
                              "experiment.seed=7"]
    assert info.config_path.endswith("experiments/exp2-foi.ini")
    assert info.setting("experiment", "seed") == "7"
    assert info.setting("change", "episode") == "30"
    assert info.setting("learning", "alpha") == "0.1"
    assert info.seed == 7 and info.grid == (7, 7, 4) and info.drones == 2
    assert info.episodes == 60 and info.change == 30 == run.change
    assert [p.name for p in info.phases] == ["foi-0", "foi-1"]
    assert [p.half for p in info.phases] == [(0, 0, 1, 1), (0, 0, 1, 1)]  # 30 degrees
    assert info.eval_every == 25 and info.eval_starts == 50 and info.eval_max_steps == 100
    assert info.version and info.commit
    # the fields are the CSVs' (read here only to check the message)
    for p, name in enumerate(["foi-0", "foi-1"]):
        rows = [[c == "1" for c in l.split(",")]
                for l in (EXPERIMENTS / "fields" / f"{name}.csv").read_text().splitlines()
                if l.strip() and not l.startswith("#")]
        assert info.phases[p].foi.tolist() == rows


def test_a_log_alone_draws_the_same(runs, tmp_path):
    """Copied to an empty folder, away from the experiments, a log gives the
    same pictures, plots and report; the paths it names are never opened."""
    src = runs / "exp2-foi" / "seed-02" / "log.lcm"
    alone = tmp_path / "alone" / "exp2-foi" / "seed-02"
    alone.mkdir(parents=True)
    shutil.copy(src, alone / "log.lcm")
    # and a copy whose COV_RUN names paths that exist nowhere
    i, data = run_event(src)
    from cov import run_t
    m = run_t.decode(data)
    m.config_path = "/nonexistent/exp.ini"
    m.field_path = ["/nonexistent/a.csv", "/nonexistent/b.csv"]
    m.config_ini = m.config_ini.replace("experiments/fields/", "/nonexistent/")
    moved = tmp_path / "moved" / "exp2-foi" / "seed-02"
    moved.mkdir(parents=True)
    replace_run(src, moved / "log.lcm", recrc(m))
    here = tmp_path / "here" / "exp2-foi"
    here.mkdir(parents=True)
    (here / "seed-02").symlink_to(src.parent)  # beside its summary.txt and checkpoint
    pictures = {}
    for name, log, cwd in (("here", here / "seed-02" / "log.lcm", REPO),
                           ("alone", alone / "log.lcm", tmp_path),
                           ("moved", moved / "log.lcm", tmp_path)):
        out = tmp_path / f"{name}-show.png"
        ok(run_tool("covshow", log, "--converged", "--title", "t", "-o", out, cwd=cwd))
        ok(run_tool("covshow", log, "--episode", "3", "--episode", "499", "--start",
                    "--title", "t", "-o", tmp_path / f"{name}-start.png", cwd=cwd))
        ok(run_tool("covplot", log.parent.parent, "--ratio", "--smooth", "5", "--label", "x",
                    "-o", tmp_path / f"{name}-plot.png", cwd=cwd))
        r = ok(run_tool("covreport", log.parent.parent.parent, "--per-seed", cwd=cwd))
        pictures[name] = [(tmp_path / f"{name}-{k}.png").read_bytes()
                          for k in ("show", "start", "plot")] + [r.stdout]
    assert pictures["here"] == pictures["alone"] == pictures["moved"]


def test_no_run_message(runs, tmp_path):
    """A log recorded before COV_RUN: one line naming it, exit 2 (covshow
    takes the world only when named: see test_figures)."""
    d = tmp_path / "exp" / "seed-01"
    d.mkdir(parents=True)
    log = strip_run(runs / "exp1-baseline" / "seed-01" / "log.lcm", d / "log.lcm")
    one_line_exit_2(run_tool("covplot", log, "-o", tmp_path / "f.png"), log, NO_RUN)
    one_line_exit_2(run_tool("covshow", log, "--episode", "3", "-o", tmp_path / "f.png"),
                    log, NO_RUN, "--config")
    one_line_exit_2(run_tool("covreport", tmp_path), log, NO_RUN)
    assert not (tmp_path / "f.png").exists()


@pytest.fixture(scope="module")
def good(runs):
    return run_event(runs / "exp2-foi" / "seed-01" / "log.lcm")[1]


def damaged(good):
    """Named damaged versions of a run message: truncations, bit flips,
    garbage, and well-formed messages (valid CRC) that break a bound."""
    from cov import run_t
    out = {"empty": b"", "fingerprint only": good[:8], "random": os.urandom(900),
           "cut by one": good[:-1], "one more byte": good + b"\x00",
           "random with a valid CRC": with_crc(good[:8] + os.urandom(400))}
    for k in (9, 40, len(good) // 2, len(good) - 5):
        out[f"truncated to {k}"] = good[:k]
        out[f"truncated to {k}, CRC redone"] = with_crc(good[:k])
    for pos in (0, 8, 20, 40, 100, len(good) // 2, len(good) - 30, len(good) - 1):
        for bit in (0, 7):
            b = bytearray(good)
            b[pos] ^= 1 << bit
            out[f"bit {bit} of byte {pos}"] = bytes(b)

    def craft(case, **fields):
        m = run_t.decode(good)
        for k, v in fields.items():
            setattr(m, k, v)
        out[case] = recrc(m)

    m0 = run_t.decode(good)
    craft("format 2", format=2)
    craft("kind", kind="bogus")
    craft("sender", sender=3)
    craft("grid 0", nx=0, field=[[], []])
    craft("grid too large", nx=300, field=[[tuple([0] * 7)] * 300] * 2)
    craft("drones", drones=99)
    craft("three phases", n_phases=3, field_name=m0.field_name + ["x"],
          field_path=m0.field_path + ["x"], fov_deg=m0.fov_deg + (30.0,),
          foi_cells=m0.foi_cells + (10,), field=m0.field + [m0.field[0]],
          half=m0.half + [m0.half[0]])
    craft("no change but two phases", change_episode=-1)
    craft("cell 2", field=[[tuple(2 if v else 0 for v in r) for r in p] for p in m0.field])
    craft("empty field", field=[[tuple([0] * 7)] * 7] * 2, foi_cells=(0, 0))
    craft("foi_cells", foi_cells=(11, 10))
    craft("half at the ground", half=[(1, 0, 1, 1), (0, 0, 1, 1)])
    craft("half negative", half=[(0, -1, 1, 1), (0, 0, 1, 1)])
    craft("fov 95", fov_deg=(95.0, 30.0))
    craft("fov nan", fov_deg=(float("nan"), 30.0))
    craft("control character", name="two\nlines")
    craft("overrides count", n_overrides=-1, overrides=[])
    craft("ini not INI", config_ini="this is not [an INI")
    craft("ini disagrees", config_ini=m0.config_ini.replace("size_x = 7", "size_x = 8"))
    craft("ini fov disagrees", config_ini=m0.config_ini.replace("fov_deg = 30", "fov_deg = 31"))
    craft("change disagrees with episodes", change_episode=100,
          config_ini=m0.config_ini.replace("episode = 250", "episode = 100"))
    craft("field disagrees with episodes", field_name=["foi-9", "foi-1"])
    craft("grid disagrees with episodes", nz=2, half=[(0, 0), (0, 0)],
          config_ini=m0.config_ini.replace("size_z = 4", "size_z = 2"))
    return out


def test_reader_refuses_every_damage_without_a_traceback(runs, good, tmp_path):
    src = runs / "exp2-foi" / "seed-01" / "log.lcm"
    cases = damaged(good)
    for name, data in cases.items():
        log = replace_run(src, tmp_path / "bad.lcm", data)
        with pytest.raises(BadInput) as e:
            logs.read_log(log)
        msg = str(e.value)
        assert str(log) in msg, (name, msg)
        assert "COV_RUN" in msg, (name, msg)
    assert len(cases) > 50


def test_every_single_bit_flip_is_caught(good):
    """No flip of any bit of the message gets past the reader."""
    for pos in range(len(good)):
        for bit in range(8):
            b = bytearray(good)
            b[pos] ^= 1 << bit
            with pytest.raises(BadInput):
                runinfo.decode(bytes(b), "LOG")
    # and the message itself is fine
    assert runinfo.decode(good, "LOG").grid == (7, 7, 4)


def test_every_truncation_is_caught(good):
    """Cut anywhere, even with a CRC made to fit: refused, never a crash."""
    for k in range(len(good)):
        with pytest.raises(BadInput):
            runinfo.decode(good[:k], "LOG")
        if k != len(good) - 4:  # that one is the message itself
            with pytest.raises(BadInput):
                runinfo.decode(with_crc(good[:k]), "LOG")
    # nor may bytes follow it
    with pytest.raises(BadInput, match="after"):
        runinfo.decode(with_crc(good[:-4] + b"\x00\x01"), "LOG")


@pytest.mark.parametrize("name", ["cut by one", "bit 0 of byte 100", "random with a valid CRC",
                                  "cell 2", "ini disagrees", "grid disagrees with episodes"])
def test_tools_on_a_damaged_run_message(runs, good, tmp_path, name):
    d = tmp_path / "exp" / "seed-01"
    d.mkdir(parents=True)
    log = replace_run(runs / "exp2-foi" / "seed-01" / "log.lcm", d / "log.lcm",
                      damaged(good)[name])
    out = tmp_path / "f.png"
    one_line_exit_2(run_tool("covplot", log, "-o", out), log, "COV_RUN")
    one_line_exit_2(run_tool("covshow", log, "--converged", "-o", out), log, "COV_RUN")
    one_line_exit_2(run_tool("covreport", tmp_path), log, "COV_RUN")
    assert not out.exists()


def test_repeats_are_ignored(runs, good, tmp_path):
    """Only the first COV_RUN counts: a repeat, even a damaged one, is ignored."""
    src = runs / "exp2-foi" / "seed-01" / "log.lcm"
    out = lcm.EventLog(str(tmp_path / "rep.lcm"), "w", overwrite=True)
    for i, ev in enumerate(lcm.EventLog(str(src), "r")):
        out.write_event(ev.timestamp, ev.channel, ev.data)
        if i in (0, 30):
            out.write_event(ev.timestamp, "COV_RUN", b"garbage" if i else good[:-1])
    out.close()
    a, b = logs.read_log(src), logs.read_log(tmp_path / "rep.lcm")
    assert a.info.config_text == b.info.config_text
    assert b.info.grid == (7, 7, 4) and b.change == 250
    # but a damaged first one is not skipped for a later good one
    out = lcm.EventLog(str(tmp_path / "first.lcm"), "w", overwrite=True)
    out.write_event(0, "COV_RUN", good[:-1])
    for ev in lcm.EventLog(str(src), "r"):
        out.write_event(ev.timestamp, ev.channel, ev.data)
    out.close()
    with pytest.raises(BadInput, match="CRC"):
        logs.read_log(tmp_path / "first.lcm")


def test_resumed_and_greedy_logs(tmp_path):
    cfg = EXPERIMENTS / "exp2-foi.ini"
    part = covtrain(cfg, tmp_path / "part", "--episodes", 270, "--seed", 5)
    rest = covtrain(cfg, tmp_path / "rest", "--seed", 5, "--resume", part / "theta.ckpt")
    run = logs.read_log(rest / "log.lcm")
    assert run.info.kind == "train" and run.info.first_episode == 270
    assert run.info.checkpoint == str(part / "theta.ckpt")
    assert min(run.episodes) == 270 and run.change == 250  # the run's change, not the log's
    covtrain(cfg, rest, "--eval", 30, "--seed", 5)
    ev = logs.read_log(rest / "eval.lcm")
    assert ev.info.kind == "eval" and ev.info.eval_episodes == 30
    assert ev.info.trained_episodes == 500 and ev.change is None
    assert {m.phase for m in ev.episodes.values()} == {1}
    ok(run_tool("covplot", rest / "eval.lcm", "-o", tmp_path / "e.png"))
    ok(run_tool("covshow", rest / "eval.lcm", "--episode", "0", "-o", tmp_path / "s.png"))
    # the first 270 episodes and the resumed rest are not two seeds of one
    # experiment: refused, unless asked to report them apart (or mixed)
    r = run_tool("covreport", tmp_path, "--json", "--at", "500")
    assert r.returncode == 2 and "2 different configurations" in r.stderr, r.stderr
    assert "resumed at episode 270" in r.stderr
    r = ok(run_tool("covreport", tmp_path, "--json", "--at", "500", "--split"))
    exps = json.loads(r.stdout)["experiments"]
    assert sorted(exps) == ["exp2-foi (resumed at episode 270)",
                            "exp2-foi [experiment.episodes=270]"]
    assert all(e["aggregate"]["seeds"] == 1 and e["seeds"][0]["seed"] == 5
               for e in exps.values())
    r = ok(run_tool("covreport", tmp_path, "--json", "--at", "500", "--mixed"))
    [name] = json.loads(r.stdout)["experiments"]
    assert name.startswith("mixed: ")


def test_big_teams_are_read(tmp_path):
    """The tools read a run of any team the build takes (8 and 16 drones on
    32 x 32 x 4 random fields: a reader once stopped at 5 drones)."""
    for n in (8, 16):
        out = covtrain(EXPERIMENTS / "exp1-baseline.ini", tmp_path / f"n{n}", "--method", "improved",
                       "--drones", n, "--field", "random", "--episodes", 2,
                       "--set", "world.size_x=32", "--set", "world.size_y=32",
                       "--set", "world.max_steps=20", "--set", "evaluation.every=0",
                       "--set", "evaluation.starts=1", "--set", "evaluation.max_steps=5")
        info = logs.read_log(out / "log.lcm").info
        assert info.drones == n and info.grid == (32, 32, 4)
        r = ok(run_tool("covexport", out))
        rows = r.stdout.strip().splitlines()
        assert len(rows) == 1 + 2, r.stdout  # the header and the two episodes


def test_random_fields_are_read(tmp_path):
    """A run on random fields (a new field every episode, none of the phase's
    own): the tools read its log, each episode's field named random-CRC;
    covanim refuses it (its fields are not in the log), one line, exit 2."""
    out = covtrain(EXPERIMENTS / "exp1-baseline.ini", tmp_path / "r", "--method", "improved",
                   "--field", "random", "--episodes", 5, "--set", "evaluation.every=0")
    run = logs.read_log(out / "log.lcm")
    assert run.info.phases[0].random and not run.info.phases[0].foi.any()
    names = {m.foi_name for m in run.episodes.values()}
    assert len(run.episodes) == 5 and all(n.startswith("random-") for n in names)
    rows = ok(run_tool("covexport", out)).stdout.strip().splitlines()
    assert len(rows) == 6
    one_line_exit_2(run_tool("covanim", out, "-o", tmp_path / "a.gif"), "random fields")
    # a fixed field's run is not random
    fixed = covtrain(EXPERIMENTS / "exp1-baseline.ini", tmp_path / "f", "--episodes", 2)
    assert not logs.read_log(fixed / "log.lcm").info.phases[0].random

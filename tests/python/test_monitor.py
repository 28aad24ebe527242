"""covmonitor: in process over memq://, and as a program over udpm inside a
private network namespace (ttl=0, never the host's network)."""

import io
import statistics
import subprocess
import sys
import textwrap

import lcm
import pytest

from conftest import BUILD, read_raw, tool
from covtools import monitor


def events(log):
    return [(ev.channel, ev.data) for ev in lcm.EventLog(str(log), "r")]


def expected_line_values(eps, last, window=50):
    """Rolling median steps and steps/optimal at episode `last`, computed here."""
    change = min((e for e, m in eps.items() if m.phase == 1), default=None)
    lo = change if change is not None and last >= change else 0
    ks = range(max(lo, last - window + 1), last + 1)
    med = statistics.median(eps[k].steps for k in ks)
    rat = statistics.median(eps[k].steps / eps[k].optimal_steps for k in ks
                            if eps[k].optimal_steps > 0)
    return f"median steps {med:.0f}", f"steps/opt {rat:.2f}", f"eps {eps[last].epsilon:.3f}"


def test_memq_progress_lines(short_run):
    log = short_run / "log.lcm"
    eps, evs = read_raw(log)
    lc = lcm.LCM("memq://")

    def publish(lc):
        for ch, data in events(log):
            lc.publish(ch, data)
            lc.publish("COV_STATE", b"\x00" * 20)  # foreign channels are ignored
            lc.publish("COV_HEARTBEAT", b"")

    out = io.StringIO()
    rc = monitor.main(["--episodes", "60", "--every", "20", "--timeout", "5"], lc=lc,
                      on_ready=publish, out=out)
    assert rc == 0
    lines = out.getvalue().splitlines()
    # the first episode, every 20th, the last, then the last with the final evaluation
    assert [l.split("]")[1].split()[0] for l in lines] == ["1/60", "20/60", "40/60", "60/60",
                                                           "60/60"]
    assert lines[-2].startswith("[" + "#" * monitor.BAR + "]")
    for line, last in zip(lines, [0, 19, 39, 59]):
        for want in expected_line_values(eps, last):
            assert want in line, (want, line)
    assert "phase 1 foi-1" in lines[-1] and "phase 0 foi-0" in lines[1]
    assert f"greedy {evs[60].success_rate:.2f} @60" in lines[-1]
    assert sorted(evs) == [25, 30, 50, 60]  # every 25, at the change, at the end
    assert f"greedy {evs[30].success_rate:.2f} @30" in lines[2]


def test_memq_once_and_timeout(short_run):
    lc = lcm.LCM("memq://")
    data = events(short_run / "log.lcm")

    def publish(lc):
        for ch, d in data[:10]:
            lc.publish(ch, d)

    out = io.StringIO()
    assert monitor.main(["--once"], lc=lc, on_ready=publish, out=out) == 0
    # the episodes of the run, from its COV_RUN message
    assert out.getvalue().count("\n") == 1 and "1/60" in out.getvalue()
    # without it (started after the run began), --episodes, else 500
    out = io.StringIO()
    assert monitor.main(["--once"], lc=lcm.LCM("memq://"), out=out,
                        on_ready=lambda lc: [lc.publish(ch, d) for ch, d in data[1:10]]) == 0
    assert "1/500" in out.getvalue()
    out = io.StringIO()
    assert monitor.main(["--timeout", "0.3"], lc=lcm.LCM("memq://"), out=out) == 1
    assert out.getvalue() == ""


def test_run_message_sets_the_run(short_run, runs):
    """The first COV_RUN gives the episodes and the change; a repeat is ignored,
    a damaged one counted, another run's starts afresh."""
    data = dict(events(short_run / "log.lcm"))["COV_RUN"]
    other = dict(events(runs / "exp1-baseline" / "seed-01" / "log.lcm"))["COV_RUN"]
    mon = monitor.Monitor(None)
    assert mon.total == 500
    assert mon.on_run(data).episodes == 60 and mon.total == 60 and mon.info.change == 30
    assert mon.on_run(data) is None
    assert mon.on_run(data[:-1]) is None and mon.bad == 1 and mon.total == 60
    assert mon.on_run(other).episodes == 500 and mon.info.change is None
    assert monitor.Monitor(40).total == 40  # --episodes wins


# Publishes the log in step with the monitor, with no fixed delay: after each
# COV_EPISODE it waits (polling, under a deadline) until the monitor printed
# that episode's line (--every 1). The first episode is published again at each
# poll until it shows: until then the monitor may not be listening yet.
PUBLISHER = textwrap.dedent("""
    import sys, time, lcm
    log, url, out, total, types = sys.argv[1:6]
    total = int(total)
    sys.path.insert(0, types)
    from cov import episode_t
    POLL, DEADLINE = 0.02, 60.0  # seconds between two looks; before giving up

    def shown(e):
        with open(out) as f:
            return any(f"] {e + 1}/{total} " in line for line in f)

    lc = lcm.LCM(url)
    for ev in lcm.EventLog(log, "r"):
        lc.publish(ev.channel, ev.data)
        lc.publish("COV_TD", b"\\x00" * 16)
        if ev.channel != "COV_EPISODE":
            continue
        e = episode_t.decode(ev.data).episode
        end = time.monotonic() + DEADLINE
        while not shown(e):
            if time.monotonic() > end:
                sys.exit(f"publisher: covmonitor showed no line for episode {e} "
                         f"within {DEADLINE:g} s")
            time.sleep(POLL)
            if e == 0:
                lc.publish(ev.channel, ev.data)
""")


def test_udpm_in_private_namespace(short_run, tmp_path, have_unshare):
    url = "udpm://239.255.76.67:7667?ttl=0"
    pub = tmp_path / "pub.py"
    pub.write_text(PUBLISHER)
    mon = " ".join(f"'{a}'" for a in tool("covmonitor"))
    # --timeout bounds a hang (no message for that long), it does not pace
    script = (
        "set -e; ip link set lo up; ip link set lo multicast on; "
        "ip route add 224.0.0.0/4 dev lo; "
        f"{mon} --url '{url}' --episodes 60 --every 1 --timeout 60 > '{tmp_path}/out' "
        f"2> '{tmp_path}/err' & m=$!; "
        f"'{sys.executable}' '{pub}' '{short_run}/log.lcm' '{url}' '{tmp_path}/out' 60 "
        f"'{BUILD}/python' || {{ kill $m; exit 1; }}; wait $m")
    r = subprocess.run(["unshare", "-n", "sh", "-c", script], capture_output=True, text=True,
                       timeout=300)
    err = (tmp_path / "err").read_text()
    assert r.returncode == 0, r.stderr + err
    out = (tmp_path / "out").read_text().splitlines()
    eps, _ = read_raw(short_run / "log.lcm")
    # every episode once, in order: nothing was lost over udpm
    assert [l.split("]")[1].split()[0] for l in out[:60]] == [f"{n}/60" for n in range(1, 61)]
    for want in expected_line_values(eps, 59):
        assert want in out[-1]
    assert "Traceback" not in err


def test_terminal_redraws_in_place(short_run):
    class Terminal(io.StringIO):
        def isatty(self):
            return True

    lc = lcm.LCM("memq://")
    data = events(short_run / "log.lcm")

    def publish(lc):
        for ch, d in data:
            lc.publish(ch, d)

    out = Terminal()
    assert monitor.main(["--episodes", "60", "--timeout", "5"], lc=lc, on_ready=publish,
                        out=out) == 0
    text = out.getvalue()
    assert text.startswith("\r[") and text.endswith("\n") and text.count("\n") == 1
    assert "60/60" in text.rsplit("\r", 1)[1]


@pytest.mark.parametrize("columns", [40, 60, 80, 100, 200])
def test_terminal_line_fits_the_terminal(short_run, monkeypatch, columns):
    """On a terminal every redraw fits its width (the old line had 133
    columns and wrapped on 80); the bar and the counts always stay."""
    class Terminal(io.StringIO):
        def isatty(self):
            return True

    monkeypatch.setenv("COLUMNS", str(columns))
    lc = lcm.LCM("memq://")
    data = events(short_run / "log.lcm")

    def publish(lc):
        for ch, d in data:
            lc.publish(ch, d)

    out = Terminal()
    assert monitor.main(["--episodes", "60", "--timeout", "5"], lc=lc, on_ready=publish,
                        out=out) == 0
    draws = [d.replace("\x1b[K", "").rstrip("\n") for d in out.getvalue().split("\r") if d]
    assert draws and all(len(d) <= columns - 1 for d in draws), max(map(len, draws))
    assert all(d.startswith("[") and "/60 " in d for d in draws)
    if columns >= 100:
        assert "median steps" in draws[-1] and "steps/opt" in draws[-1]


def test_worst_line_fits_80_columns(short_run):
    """The longest line the monitor can make (a 6-digit run, greedy shown,
    undecodable messages counted) still fits 79 columns, keeping the most
    important parts; without a width nothing is left out."""
    eps, evs = read_raw(short_run / "log.lcm")
    mon = monitor.Monitor(100000)
    for e in sorted(eps):
        m = eps[e]
        m.episode = e + 99940
        mon.on_episode(m.encode())
    mon.on_eval(evs[60].encode())
    mon.bad = 12345
    full = mon.line()
    assert len(full) > 80 and "greedy" in full and "phase 1" in full
    short = mon.line(79)
    assert len(short) <= 79
    assert short.startswith("[") and "100000/100000" in short and "eps " in short
    assert "(12345 undecodable)" in short

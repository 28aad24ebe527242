"""The tools on a real multi-process run: covrun (simulator node, one agent
process per drone, the recorder) inside a private network namespace, watched
live by covmonitor; then covreport, covplot and covshow on its log, which
also holds COV_STATE, COV_ACTION, COV_TD, COV_HEARTBEAT, COV_THETA, ..."""

import json
import subprocess
import sys

import pytest

from conftest import (BUILD, EXPERIMENTS, REPO, covtrain, png_size, read_summary, run_tool,
                      tool)

COVRUN = BUILD / "bin" / "covrun"


@pytest.fixture(scope="module")
def covrun_dir(tmp_path_factory, request):
    if not COVRUN.is_file():
        pytest.skip(f"no {COVRUN} in this build")
    request.getfixturevalue("have_unshare")
    d = tmp_path_factory.mktemp("covrun")
    mon = " ".join(f"'{a}'" for a in tool("covmonitor"))
    # covrun starts once the monitor listens: it has joined a multicast group
    # on lo (the namespace's only member; covmonitor prints nothing until the
    # first episode). A poll under a deadline that bounds a hang, no delay.
    script = (
        "set -e; ip link set lo up; ip link set lo multicast on; "
        "ip route add 224.0.0.0/4 dev lo; "
        f"{mon} --episodes 40 --every 20 --timeout 30 > '{d}/mon.out' 2> '{d}/mon.err' & m=$!; "
        "POLL=0.02; end=$(($(date +%s) + 60)); "
        "until ip -4 maddr show dev lo | grep -v 224.0.0.1 | grep -q inet; do "
        "  [ $(date +%s) -lt $end ] || { echo 'covmonitor joined no multicast group "
        "within 60 s' >&2; kill $m; exit 1; }; "
        "  sleep \"$POLL\"; "
        "done; "
        f"'{COVRUN}' '{EXPERIMENTS}/exp2-foi.ini' --episodes 40 --set change.episode=20 "
        f"--set evaluation.every=10 --seed 4 --run-id 7 --out '{d}/run' --quiet; wait $m; "
        f"grep Udp: /proc/net/snmp > '{d}/udp.txt'")
    r = subprocess.run(["unshare", "-n", "sh", "-c", script], capture_output=True, text=True,
                       timeout=240, cwd=REPO)
    assert r.returncode == 0, r.stdout + r.stderr + (d / "mon.err").read_text()
    return d


def udp_overflows(d):
    """Datagrams the namespace's UDP sockets dropped for a full receive buffer
    (/proc/net/snmp, RcvbufErrors): why a listener can miss a message."""
    head, values = ((d / "udp.txt").read_text().splitlines() + ["", ""])[:2]
    return dict(zip(head.split()[1:], values.split()[1:])).get("RcvbufErrors")


def test_covmonitor_watched_covrun(covrun_dir):
    out = (covrun_dir / "mon.out").read_text().splitlines()
    assert out and "40/40" in out[-1], (
        out, f"UDP receive-buffer overflows in the namespace: {udp_overflows(covrun_dir)}")
    assert "phase 1 foi-1" in out[-1]
    assert "Traceback" not in (covrun_dir / "mon.err").read_text()


def test_tools_read_the_covrun_log(covrun_dir, tmp_path):
    run = covrun_dir / "run"
    exp = tmp_path / "exp2-foi"
    exp.mkdir()
    (exp / "seed-04").symlink_to(run)
    r = run_tool("covreport", tmp_path, "--json", "--at", "20,40")
    assert r.returncode == 0, r.stderr
    exps = json.loads(r.stdout)["experiments"]
    # named by its overrides (the seed left out), not as the plain experiment
    [name] = exps
    assert name.startswith("exp2-foi [") and "change.episode=20" in name \
        and "experiment.seed" not in name, name
    seed = exps[name]["seeds"][0]
    s = read_summary(run)  # covrun's own summary, computed from its log in C
    never = lambda v: "never" if v is None else str(v)  # noqa: E731
    assert never(seed["conv"]["3.0"]) == s["convergence_3"]
    assert never(seed["conv"]["5.0"]) == s["convergence_5"]
    assert never(seed["reconv"]["3.0"]) == s["reconvergence_3"]
    assert never(seed["reconv"]["5.0"]) == s["reconvergence_5"]
    for e in (20, 40):
        assert f"{seed['greedy'][str(e)]['success_rate']:.3f}" == s[f"greedy_success_{e}"]
    assert seed["episodes"] == 40 and seed["change"] == 20
    for args in (["--log"], ["--greedy"]):
        r = run_tool("covplot", run, "-o", tmp_path / "p.png", *args)
        assert r.returncode == 0, r.stderr
        assert png_size(tmp_path / "p.png") == (1000, 600)
    r = run_tool("covshow", run, "--converged", "-o", tmp_path / "s.png")
    # a 40-episode run may have no successful episode in a phase: then exit 2, one line
    if r.returncode == 2:
        assert "no successful episode" in r.stderr and len(r.stderr.splitlines()) == 1
    else:
        assert r.returncode == 0, r.stderr
        assert png_size(tmp_path / "s.png") == (1040, 620)


def test_covrun_log_describes_the_run_as_covtrain(covrun_dir, tmp_path):
    """covrun's log holds the simulator's COV_RUN, byte for byte covtrain's for
    the same command line and run id, and only one."""
    import lcm
    ref = covtrain(EXPERIMENTS / "exp2-foi.ini", tmp_path / "ref", "--episodes", 40, "--set",
                   "change.episode=20", "--set", "evaluation.every=10", "--seed", 4,
                   "--run-id", 7)

    def runs(log):
        return [ev.data for ev in lcm.EventLog(str(log), "r") if ev.channel == "COV_RUN"]

    mp, tr = runs(covrun_dir / "run" / "log.lcm"), runs(ref / "log.lcm")
    assert len(mp) == 1 and len(tr) == 1
    assert mp[0] == tr[0]


if __name__ == "__main__":
    sys.exit(pytest.main([__file__, "-q"]))

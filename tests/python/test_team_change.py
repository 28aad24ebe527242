"""A team that changes ([change] drones): the tools read a covtrain log whose
episodes have two teams, each phase's team from the run message's
configuration text, and refuse an episode whose team is not its phase's."""

import csv
import io

from conftest import EXPERIMENTS, covtrain, read_raw, rewrite_log, run_tool


def _join_run(tmp_path):
    # experiment 11 shortened: the third drone joins at episode 40 of 80
    return covtrain(EXPERIMENTS / "exp11-join.ini", tmp_path / "join", "--episodes", 80,
                    "--set", "change.episode=40", "--set", "evaluation.every=20")


def test_export_reads_both_teams(tmp_path):
    run = _join_run(tmp_path)
    eps, _ = read_raw(run / "log.lcm")
    assert {m.n_drones for e, m in eps.items() if e < 40} == {2}
    assert {m.n_drones for e, m in eps.items() if e >= 40} == {3}
    r = run_tool("covexport", run)
    assert r.returncode == 0, r.stderr
    rows = list(csv.DictReader(io.StringIO(r.stdout)))
    assert len(rows) == 80
    assert {row["foi_name"] for row in rows if int(row["episode"]) >= 40} == {"foi-l3"}
    from covtools import logs
    info = logs.read_log(run / "log.lcm").info
    assert [p.drones for p in info.phases] == [2, 3]


def test_an_episode_of_the_wrong_team_is_refused(tmp_path):
    run = _join_run(tmp_path)
    import zlib
    from covtools import lcmtypes
    episode_t = lcmtypes.load_type("episode_t")

    def keep(i, ch, data):
        if ch != "COV_EPISODE":
            return data
        m = episode_t.decode(data)
        if m.episode != 45:
            return data
        # drone 2's place dropped: a 2-drone message in the 3-drone phase
        m.n_drones = 2
        for f in ("start_x", "start_y", "start_z", "final_x", "final_y", "final_z"):
            setattr(m, f, getattr(m, f)[:2])
        raw = m.encode()  # re-sealed, so that its CRC passes
        m.crc = zlib.crc32(raw[:-4]) - (1 << 32 if zlib.crc32(raw[:-4]) >= 1 << 31 else 0)
        return m.encode()

    bad = rewrite_log(run / "log.lcm", tmp_path / "bad.lcm", keep)
    r = run_tool("covexport", bad)
    assert r.returncode != 0
    assert "episode 45 has 2 drones" in r.stderr and "3 in phase 1" in r.stderr

"""Invalid events inside a log are skipped with a warning and the rest is
read (covtools.evlog); only a torn tail is cut off.

An older covlog recorded a 9-byte datagram (a short message on the empty
channel name) as an event of channel length 0. lcm.EventLog stops there,
and the tools took everything after it for a torn last event: covexport
wrote 228 of a run's 500 episodes and exited 0. Every kind of invalid event
is put here in the middle of a real log: the tools read all the episodes,
warn once, and say nothing of a torn tail."""

import csv
import io
import struct

import lcm
import pytest

from conftest import run_tool
from covtools import evlog, logs

MAGIC = 0xEDA1DA01


def raw_event(num, channel, data, chlen=None, dlen=None):
    """An event's bytes; chlen / dlen override the header's lengths."""
    return (struct.pack(">Iqqii", MAGIC, num, 1000 + num,
                        len(channel) if chlen is None else chlen,
                        len(data) if dlen is None else dlen) + channel + data)


def episode_offsets(blob):
    """The byte where each event starts, and the episode events' indices."""
    out, at = [], 0
    while at < len(blob):
        _, _, _, cl, dl = struct.unpack_from(">Iqqii", blob, at)
        out.append((at, blob[at + 28:at + 28 + cl]))
        at += 28 + cl + dl
    return out


@pytest.fixture(scope="module")
def clean(runs):
    return (runs / "exp2-foi" / "seed-01" / "log.lcm").read_bytes()


def insert_at_episode(blob, k, junk):
    """blob with junk inserted before the k-th COV_EPISODE event."""
    eps = [at for at, ch in episode_offsets(blob) if ch == b"COV_EPISODE"]
    return blob[:eps[k]] + junk + blob[eps[k]:]


# the bytes, and the words the warning must use for the first one
INVALID = {
    "empty-channel": (raw_event(7, b"", b""), "an empty channel name"),
    "control-char": (raw_event(7, b"COV\x01HEARTBEAT", b"data"), "not printable ASCII"),
    "not-ascii": (raw_event(7, "COV_ÉPISODE".encode(), b"x" * 12), "not printable ASCII"),
    "channel-64": (raw_event(7, b"C" * 64, b"x"), "a channel name of 64 bytes"),
    "negative-size": (raw_event(7, b"COV_STATE", b"", dlen=-5), "a damaged event header"),
    "huge-size": (raw_event(7, b"COV_STATE", b"", dlen=0x7FFFFFFF), "a damaged event header"),
    "garbage": (b"\x00\x13not an event at all\xff" * 3, "bytes that are no event"),
}


@pytest.mark.parametrize("kind", sorted(INVALID))
def test_an_invalid_event_inside_is_skipped(clean, tmp_path, kind):
    junk, why = INVALID[kind]
    p = tmp_path / "log.lcm"
    p.write_bytes(insert_at_episode(clean, 228, junk))
    good = tmp_path / "good" / "log.lcm"
    good.parent.mkdir()
    good.write_bytes(clean)
    want = logs.read_log(good)
    r = logs.read_log(p)
    assert r.n == want.n == 500
    assert sorted(r.episodes) == sorted(want.episodes)
    assert all(r.episodes[e].encode() == want.episodes[e].encode() for e in want.episodes)
    assert r.evals.keys() == want.evals.keys()
    rd = evlog.Reader(p)
    n = sum(1 for _ in rd)
    assert n == sum(1 for _ in evlog.Reader(good))
    assert rd.skipped == 1 and why in rd.first_skip[1], rd.first_skip
    assert rd.torn == 0


def test_covexport_reads_past_the_empty_channel_event(clean, tmp_path):
    """The case of the issue: covexport on a log with the 28-byte event of
    channel length 0 before episode 228 writes all 500 episodes, with one
    warning naming the file and the byte, and no torn-event warning."""
    p = tmp_path / "log.lcm"
    blob = insert_at_episode(clean, 228, raw_event(0, b"", b""))
    p.write_bytes(blob)
    # what lcm.EventLog (LCM 1.3.1's reader) makes of it: it stops there
    assert sum(1 for ev in lcm.EventLog(str(p), "r") if ev.channel == "COV_EPISODE") == 228
    r = run_tool("covexport", p)
    assert r.returncode == 0, r.stderr
    rows = list(csv.DictReader(io.StringIO(r.stdout)))
    assert [int(x["episode"]) for x in rows] == list(range(500))
    assert "Traceback" not in r.stderr
    assert "torn" not in r.stderr, r.stderr
    at = blob.index(raw_event(0, b"", b""))
    assert f"{p}: 1 invalid event(s)" in r.stderr and f"at byte {at}" in r.stderr, r.stderr
    assert "an empty channel name" in r.stderr
    assert r.stderr.count("warning") == 1, r.stderr


def test_several_invalid_events_and_a_torn_tail(clean, tmp_path):
    """Invalid events at three places and a torn last event: every episode
    before the torn one is read, both warnings are given."""
    blob = clean
    for k, (junk, _) in zip((400, 200, 3), INVALID.values()):
        blob = insert_at_episode(blob, k, junk)
    eps = [at for at, ch in episode_offsets(blob) if ch == b"COV_EPISODE"]
    cut = eps[-1] + 40  # inside the last episode's event
    p = tmp_path / "log.lcm"
    p.write_bytes(blob[:cut])
    r = run_tool("covexport", p)
    assert r.returncode == 0, r.stderr
    rows = list(csv.DictReader(io.StringIO(r.stdout)))
    assert [int(x["episode"]) for x in rows] == list(range(499))
    assert "3 invalid event(s)" in r.stderr, r.stderr
    assert "the last event is torn (40 bytes" in r.stderr, r.stderr


def test_the_reader_reads_what_lcm_reads(clean, tmp_path):
    """On a sound log the reader gives LCM's events, field for field, and
    counts nothing skipped or torn."""
    p = tmp_path / "log.lcm"
    p.write_bytes(clean)
    ours = [(e.eventnum, e.timestamp, e.channel, e.data) for e in evlog.Reader(p)]
    theirs = [(e.eventnum, e.timestamp, e.channel, e.data) for e in lcm.EventLog(str(p), "r")]
    assert ours == theirs and len(ours) > 500
    rd = evlog.Reader(p)
    list(rd)
    assert (rd.skipped, rd.torn, rd.end, rd.size) == (0, 0, len(clean), len(clean))


def test_data_holding_the_magic_is_no_boundary(tmp_path):
    """An event whose data contain the magic bytes is still one event."""
    m = struct.pack(">I", MAGIC)
    blob = raw_event(0, b"COV_THETA", b"ab" + m + b"cd" * 10) + raw_event(1, b"COV_RUN", m * 3)
    p = tmp_path / "log.lcm"
    p.write_bytes(blob)
    got = [(e.channel, e.data) for e in evlog.Reader(p)]
    assert got == [("COV_THETA", b"ab" + m + b"cd" * 10), ("COV_RUN", m * 3)]


@pytest.mark.parametrize("channel, data, want", [
    (b"COV_STATE", 10, None),
    (b"a b~", 0, None),
    (b"C" * 63, 1, None),
    (b"", 0, "empty"),
    (b"C" * 64, 0, "64 bytes"),
    (b"COV\tSTATE", 0, "printable"),
    (b"COV_\x7f", 0, "printable"),
    (b"C", -1, "negative"),
    (b"C", (1 << 28) + 1, "largest"),
])
def test_the_rule_is_covlogs(channel, data, want):
    """The same rule as covlog's cov_evlog_event_invalid (tests/host/test_evlog.c)."""
    got = evlog.invalid(channel, data)
    assert (got is None) if want is None else (want in got), got

"""The tools' log reader on damaged logs, by property-based fuzzing
(hypothesis): a real log, truncated, bit-flipped, with a random tail, or
replaced by random bytes. Whatever the bytes, covtools.logs.read_log either
returns a run or raises the tools' own BadInput, one line naming the file:
never another exception (a traceback for the user), never a hang, never
memory out of proportion to the file.

Examples per test: COV_FUZZ_EXAMPLES (default 200; a longer campaign sets
more). The examples are derandomized: every run tries the same ones."""

import os
import resource
import signal
from pathlib import Path

import tempfile

import pytest

# hypothesis keeps a folder of its own: outside the work tree
os.environ.setdefault("HYPOTHESIS_STORAGE_DIRECTORY",
                      os.path.join(tempfile.gettempdir(), "covtools-hypothesis"))
from hypothesis import HealthCheck, example, given, settings, strategies as st  # noqa: E402

from covtools import logs  # noqa: E402
from covtools.errors import BadInput  # noqa: E402

EXAMPLES = int(os.environ.get("COV_FUZZ_EXAMPLES", "200"))
HANG_S = 20
FUZZ = settings(max_examples=EXAMPLES, deadline=None, database=None, derandomize=True,
                suppress_health_check=[HealthCheck.function_scoped_fixture,
                                       HealthCheck.too_slow])


MEM_EXTRA = 1 << 30  # what reading a log of a few KB may take at most


def _vm_bytes():
    """This process's virtual memory now."""
    with open("/proc/self/statm") as f:
        return int(f.read().split()[0]) * os.sysconf("SC_PAGE_SIZE")


class Hang(Exception):
    pass


def _alarm(signum, frame):
    raise Hang(f"read_log took more than {HANG_S} s")


@pytest.fixture(scope="module")
def real_log(short_run):
    """A real log of 60 episodes (covtrain), a few KB."""
    return (Path(short_run) / "log.lcm").read_bytes()


@pytest.fixture(scope="module")
def work(tmp_path_factory):
    return tmp_path_factory.mktemp("logfuzz")


def read(work, data, name="damaged.lcm"):
    """read_log on data: the run, or None after a clean BadInput. Fails on
    any other exception or a hang."""
    p = work / name
    p.write_bytes(data)
    old = signal.signal(signal.SIGALRM, _alarm)
    signal.alarm(HANG_S)
    # memory out of proportion fails as MemoryError here, not the machine
    limit = resource.getrlimit(resource.RLIMIT_AS)
    resource.setrlimit(resource.RLIMIT_AS, (_vm_bytes() + MEM_EXTRA, limit[1]))
    try:
        run = logs.read_log(p)
    except BadInput as e:
        msg = str(e)
        assert str(p) in msg, msg
        assert "\n" not in msg.strip(), msg
        return None
    finally:
        resource.setrlimit(resource.RLIMIT_AS, limit)
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)
    # what it returned is a run the tools can use
    assert run.n == max(run.episodes) + 1 and len(run.ratio) == run.n
    return run


def test_the_real_log_reads(work, real_log):
    run = read(work, real_log, "real.lcm")
    assert run is not None and run.n == 60
    at = episode_high_byte(real_log)
    assert real_log[at - 27:at - 16] == b"COV_EPISODE"  # the first episode's header before it


@FUZZ
@given(data=st.data())
def test_truncated(work, real_log, data):
    cut = data.draw(st.integers(0, len(real_log) - 1), label="cut")
    read(work, real_log[:cut])


# the first COV_EPISODE event's data starts after the channel name; its
# episode field (int32, big-endian) after the fingerprint and utime: that is
# its high byte (-1 in an example stands for it)
EPISODE_HIGH_BYTE = -1


def episode_high_byte(log):
    return log.index(b"COV_EPISODE") + 11 + 8 + 8


@FUZZ
@given(flips=st.lists(st.tuples(st.integers(0, 1 << 16), st.integers(0, 7)), min_size=1,
                      max_size=8))
# found by this test (at 3000 examples): the episode number 2^30 higher made
# read_log allocate arrays for 2^30 episodes, 24 GB before the kernel killed it
@example(flips=[(EPISODE_HIGH_BYTE, 6)])
@example(flips=[(-2, 0)])  # the byte after it
def test_bit_flipped(work, real_log, flips):
    b = bytearray(real_log)
    for at, bit in flips:
        if at < 0:
            at = episode_high_byte(real_log) - 1 - at
        b[at % len(b)] ^= 1 << bit
    read(work, bytes(b))


@FUZZ
@given(data=st.data())
def test_random_tail(work, real_log, data):
    keep = data.draw(st.integers(0, len(real_log)), label="keep")
    tail = data.draw(st.binary(min_size=1, max_size=512), label="tail")
    read(work, real_log[:keep] + tail)


@FUZZ
@given(blob=st.binary(max_size=4096))
def test_random_bytes(work, blob):
    read(work, blob)

"""LCM event logs read here, not with lcm.EventLog: bounded, and on past
anything in a log that is not an event it may hold.

An event is the magic 0xEDA1DA01, its number (int64), timestamp (int64),
channel length and data length (int32), then the channel and the data, all
big-endian. It is well-formed when its channel is 1 .. 63 bytes of
printable ASCII and its data 0 .. 2^28 bytes: the rule covlog records by
(host/files: cov_evlog_event_invalid). LCM's reader (lcm.EventLog) stops at
the first event that is not: an event with a channel of length 0 (recorded
from a 9-byte datagram by an older covlog) ended the log there, and the
tools took the rest for a torn last event.

Here an event that is not well-formed but whose lengths fit the file (and
end where the next event or the file begins, or span no other event's
magic) is skipped as a whole; a
damaged header, or bytes that are no event, are skipped up to the next
magic, as LCM's and the C reader (cov_evlog_next) do. Either way the reader
reads on and counts what it skipped (`skipped`, the first one's place and
reason in `first_skip`). What follows the last event and holds no other is
the torn tail of a log whose recorder was killed during a write (`torn`
bytes, at byte `end`): cut off, not counted as skipped.
"""

import mmap
import struct
from dataclasses import dataclass

MAGIC = b"\xed\xa1\xda\x01"
HEADER = struct.Struct(">Iqqii")  # the magic, number, timestamp, channel length, data length
CHANNEL_MAX = 63  # LCM's LCM_MAX_CHANNEL_NAME_LENGTH
DATA_MAX = 1 << 28  # LCM's LCM_MAX_MESSAGE_SIZE
# the longest header field a damaged event may claim and still be taken
# whole (longer: a damaged header, skipped up to the next magic)
_CHANNEL_FIELD_MAX = 1 << 16


@dataclass
class Event:
    eventnum: int
    timestamp: int
    channel: str
    data: bytes


def invalid(channel, datalen):
    """None for a channel (bytes) and data length a log may hold, else what
    is wrong (the rule of covlog's cov_evlog_event_invalid)."""
    if not channel:
        return "an empty channel name"
    if len(channel) > CHANNEL_MAX:
        return f"a channel name of {len(channel)} bytes (at most {CHANNEL_MAX})"
    if any(c < 0x20 or c > 0x7E for c in channel):
        return f"a channel name that is not printable ASCII ({channel[:CHANNEL_MAX]!r})"
    if datalen < 0:
        return f"a negative data length ({datalen})"
    if datalen > DATA_MAX:
        return f"data of {datalen} bytes (LCM's largest message: {DATA_MAX})"
    return None


class Reader:
    """Iterates over the well-formed events of the log at path (an OSError
    if it cannot be opened). After the iteration: events, skipped (invalid
    events and damaged stretches inside the log), first_skip ((byte,
    reason) or None), end (the byte after the last event), torn (bytes
    after it), size."""

    def __init__(self, path):
        self.path = str(path)
        with open(self.path, "rb") as f:
            self.size = f.seek(0, 2)
        self.events = 0
        self.skipped = 0
        self.first_skip = None
        self.end = 0
        self.torn = 0

    def _skip(self, at, why):
        self.skipped += 1
        if self.first_skip is None:
            self.first_skip = (at, why)

    def __iter__(self):
        if self.size == 0:
            return
        with open(self.path, "rb") as f, \
                mmap.mmap(f.fileno(), 0, access=mmap.ACCESS_READ) as mm:
            yield from self._events(mm)

    def _events(self, mm):
        size = self.size
        pos = 0
        last = 0  # the end of the last event, good or skipped whole
        pending = None  # a damaged stretch since `last`: (byte, reason)
        while True:
            at = mm.find(MAGIC, pos)
            if at < 0 or at + HEADER.size > size:
                break
            if at > pos and pending is None:
                pending = (pos, "bytes that are no event")
            _, num, ts, chlen, dlen = HEADER.unpack_from(mm, at)
            start = at + HEADER.size
            end = start + chlen + dlen
            bounded = (0 <= chlen <= _CHANNEL_FIELD_MAX and 0 <= dlen and end <= size)
            # it ends where the next event (or the file) begins, or no event
            # begins inside it: else a damaged length would swallow the
            # events it spans
            if bounded and not (end == size or mm[end:end + 4] == MAGIC
                                or mm.find(MAGIC, at + 4, end) < 0):
                bounded = False
            if not bounded:
                if pending is None:
                    pending = (at, "a damaged event header")
                pos = at + 4
                continue
            if pending is not None:
                self._skip(*pending)
                pending = None
            channel = bytes(mm[start:start + chlen])
            why = invalid(channel, dlen)
            last = pos = end
            if why:
                self._skip(at, f"an event with {why}")
                continue
            self.events += 1
            yield Event(num, ts, channel.decode("ascii"), bytes(mm[start + chlen:end]))
        # a damaged stretch with no event after it is the torn tail
        self.end = last
        self.torn = size - last

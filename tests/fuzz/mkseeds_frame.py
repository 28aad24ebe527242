#!/usr/bin/env python3
"""Seeds of the frame fuzz target (tests/fuzz/corpus/frame) from a real run's
log: the COV_STATE and COV_HEARTBEAT messages drone 1 receives, as the
serial stream the firmware reads (mode byte 0: COBS frames with a CRC-32,
cov/frame.h) and as the harness's own list (mode byte 1: channel, length,
payload); and both again with the states as the bridge frames them, as
deltas from the previous state (cov/delta.h; in the list, channel bit 0x20:
the harness packs them). The log must be of run id 77 (fuzz_frame.c's
RUN_ID), 2 drones:

  covrun experiments/exp1-baseline.ini --episodes 1 --run-id 77 --out DIR
  python3 tests/fuzz/mkseeds_frame.py DIR/log.lcm tests/fuzz/corpus/frame
"""
import os
import struct
import sys
import zlib

CHANNELS = {"COV_STATE": 1, "COV_HEARTBEAT": 4}


def events(path):
    """(channel, data) of every event of an LCM log (its own simple format)."""
    with open(path, "rb") as f:
        blob = f.read()
    at = 0
    while at + 28 <= len(blob):
        sync, _num, _ut, clen, dlen = struct.unpack_from(">IqqII", blob, at)
        if sync != 0xEDA1DA01:
            break
        at += 28
        ch = blob[at:at + clen].decode()
        at += clen
        yield ch, blob[at:at + dlen]
        at += dlen


def cobs(body):
    out, block = bytearray(), bytearray()
    for b in body:
        if b == 0:
            out += bytes([len(block) + 1]) + block
            block = bytearray()
        else:
            block.append(b)
            if len(block) == 254:
                out += bytes([255]) + block
                block = bytearray()
    out += bytes([len(block) + 1]) + block
    return bytes(out)


def frame(seq, ch, payload):
    body = bytes([seq & 255, ch]) + payload
    body += struct.pack("<I", zlib.crc32(body) & 0xFFFFFFFF)
    return b"\0" + cobs(body) + b"\0"


def delta(base, msg):
    """cov_delta_encode: the base's tag (its last byte), the length, then
    (skip, count, bytes) ops; None if not shorter than the message."""
    out = bytearray([base[-1], len(msg) & 255, len(msg) >> 8])

    def differs(k):
        return k >= len(base) or msg[k] != base[k]

    i = 0
    while i < len(msg):
        s = i
        while s < len(msg) and not differs(s):
            s += 1
        if s == len(msg):
            break
        e = s
        while True:
            while e < len(msg) and differs(e):
                e += 1
            g = e
            while g < len(msg) and g - e < 3 and not differs(g):
                g += 1
            if g < len(msg) and g - e <= 2 and differs(g):
                e = g
                continue
            break
        skip, lit = s - i, msg[s:e]
        while skip > 255:
            out += bytes([255, 0])
            skip -= 255
        while True:
            c = lit[:255]
            out += bytes([skip, len(c)]) + c
            lit, skip = lit[255:], 0
            if not lit:
                break
        i = e
    return bytes(out) if len(out) < len(msg) else None


def delta_serial(part):
    """The serial stream with the states as deltas from the previous one
    (a repeat whole), as covbridge frames them."""
    raw, base, last = bytearray(b"\0"), None, None
    for k, (ch, d) in enumerate(part):
        payload, fch = d, ch
        if ch == 1:
            key = d[16:24]  # episode and step
            dd = delta(base, d) if base and key != last and d != base else None
            if dd is not None:
                payload, fch = dd, ch | 0x40
            base, last = d, key
        raw += frame(k, fch, payload)
    return bytes(raw)


def main():
    log, out = sys.argv[1], sys.argv[2]
    msgs = [(CHANNELS[c], d) for c, d in events(log) if c in CHANNELS]
    os.makedirs(out, exist_ok=True)
    for name, lo, hi in (("start", 0, 40), ("later", 400, 460)):
        part = msgs[lo:hi]
        raw = b"\0" + b"".join(frame(k, ch, d) for k, (ch, d) in enumerate(part))
        with open(os.path.join(out, name + "-serial"), "wb") as f:
            f.write(raw)
        # mode 1: the harness frames them; 0x40 would re-seal (they are sealed already)
        lst = b"\x01" + b"".join(bytes([ch]) + struct.pack("<H", len(d)) + d for ch, d in part)
        with open(os.path.join(out, name + "-list"), "wb") as f:
            f.write(lst)
        write_delta_seeds(out, name, part)
    print(f"{out}: {len(msgs)} messages in the log; 8 seeds")


def write_delta_seeds(out, name, part):
    with open(os.path.join(out, name + "-delta-serial"), "wb") as f:
        f.write(delta_serial(part))
    lst = b"\x01" + b"".join(bytes([ch | (0x20 if ch == 1 else 0)]) + struct.pack("<H", len(d)) + d
                             for ch, d in part)
    with open(os.path.join(out, name + "-delta-list"), "wb") as f:
        f.write(lst)


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""Seeds of the frame fuzz target (tests/fuzz/corpus/frame) from a real run's
log: the COV_STATE and COV_HEARTBEAT messages drone 1 receives, as the
serial stream the firmware reads (mode byte 0: COBS frames with a CRC-32,
cov/frame.h) and as the harness's own list (mode byte 1: channel, length,
payload). The log must be of run id 77 (fuzz_frame.c's RUN_ID), 2 drones:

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
    print(f"{out}: {len(msgs)} messages in the log; 4 seeds")


if __name__ == "__main__":
    main()

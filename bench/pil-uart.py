#!/usr/bin/env python3
"""What the PIL serial line costs under QEMU: covuart-m4 (port/pil/
fw_uartbench.c) on mps2-an386 with -icount shift=6, the UARTs it uses on
unix sockets as covbridge connects UART0. Per case, N frames one after the
other (the next once the answer is in), and the time per byte:

  into the target: frames of LEN bytes, a 1-byte answer each
  out of it:       a 1-byte frame, an answer of LEN bytes
  K UARTs:         a frame of LEN bytes split over K UARTs (1-5) at once

  python3 bench/pil-uart.py [BUILD_DIR] [--cpu N]

(default build/: BUILD_DIR/bin/covuart-m4.elf; --cpu N: QEMU on CPU N, as
covbridge puts it beside a covrun pinned to another). Prints one line per
case and the load average before and after.
"""
import os
import socket
import subprocess
import sys
import tempfile
import time


def run(fw, k, reply, frames, cpu):
    """Times `frames` round trips; frames is a list of per-UART byte strings
    (each ends with a zero); the firmware answers each zero with `reply`
    bytes on that UART. Returns seconds per round trip."""
    d = tempfile.mkdtemp(prefix="cov-pil-uart-")
    lsocks, args = [], []
    for u in range(k):
        p = os.path.join(d, f"u{u}")
        s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        s.bind(p)
        s.listen(1)
        lsocks.append(s)
        args += ["-chardev", f"socket,id=u{u},path={p}", "-serial", f"chardev:u{u}"]
    pre = ["taskset", "-c", str(cpu)] if cpu is not None else []
    q = subprocess.Popen(pre + ["qemu-system-arm", "-M", "mps2-an386", "-nographic",
                                "-monitor", "none", "-semihosting-config",
                                "enable=on,target=native", "-icount", "shift=6"] + args
                         + ["-kernel", fw], stdout=subprocess.DEVNULL)
    try:
        conns = []
        for s in lsocks:
            s.settimeout(20)
            conns.append(s.accept()[0])
        for c in conns:
            c.settimeout(20)
        conns[0].sendall(bytes([k, reply % 255 + 1, reply // 255 + 1, 0]))

        def trip():
            for u, f in enumerate(frames):
                conns[u].sendall(f)
            for u in range(len(frames)):
                want = reply * frames[u].count(0)
                got = 0
                while got < want:
                    got += len(conns[u].recv(65536))

        for _ in range(3):  # warm up
            trip()
        n = 0
        t0 = time.monotonic()
        while n < 50 or time.monotonic() - t0 < 2.0:
            trip()
            n += 1
        t = (time.monotonic() - t0) / n
        conns[0].sendall(b"\xff")
        q.wait(timeout=20)
        return t
    finally:
        if q.poll() is None:
            q.kill()
            q.wait()
        for s in lsocks:
            s.close()
        for u in range(k):
            try:
                os.unlink(os.path.join(d, f"u{u}"))
            except OSError:
                pass
        os.rmdir(d)


def main():
    argv = sys.argv[1:]
    cpu = None
    if "--cpu" in argv:
        i = argv.index("--cpu")
        cpu = int(argv[i + 1])
        del argv[i:i + 2]
    build = argv[0] if argv else os.path.join(os.path.dirname(__file__), "..", "build")
    fw = os.path.join(build, "bin", "covuart-m4.elf")
    if not os.path.exists(fw):
        sys.exit(f"pil-uart: no {fw}: build first")
    with open("/proc/loadavg") as f:
        print("pil-uart: load average", " ".join(f.read().split()[:3]))
    body = lambda n: b"\x55" * (n - 1) + b"\x00"  # n bytes ending in the zero
    for n in (48, 173):
        t = run(fw, 1, 1, [body(n)], cpu)
        print(f"into the target, {n}-byte frames: {t * 1e6 / n:.1f} us per byte "
              f"({t * 1e3:.2f} ms a frame and its 1-byte answer)")
    for n in (44, 1000):
        t = run(fw, 1, n, [b"\x00"], cpu)
        print(f"out of the target, {n}-byte answers: {t * 1e6 / n:.1f} us per byte "
              f"({t * 1e3:.2f} ms a 1-byte frame and the answer)")
    for k in (2, 5):
        n = 180
        t = run(fw, k, 1, [body(n // k)] * k, cpu)
        print(f"into the target over {k} UARTs at once, {n} bytes: {t * 1e6 / n:.1f} us per byte")
    with open("/proc/loadavg") as f:
        print("pil-uart: load average after", " ".join(f.read().split()[:3]))


if __name__ == "__main__":
    main()

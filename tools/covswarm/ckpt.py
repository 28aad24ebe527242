"""Reader of theta.ckpt (host/files/ckpt.c, version 2) into numpy arrays.

Layout (little-endian): magic "COVCKPT\\0", version, header size (184),
sizeof(real) (4: float32, 8: float64), n, nx, ny, nz, theta_len, episodes
done, LP solves (uint32 each); steps, the correlation device (state, inc),
the start stream (state, inc), the seed (uint64 each); gamma, alpha,
epsilon_max, epsilon_min, epsilon_decay, shaping, fov_deg of both phases
(float64 each); reward, max_steps, change_episode, the fields' CRC-32s
(uint32 each); the method (uint32: 0 paper, 1 improved); for method =
improved (a 240-byte header) its six [improved] keys (float64: alpha,
epsilon_min, epsilon_decay_episodes, q_init, lambda, step_cost), a uint32 of
flags (bit 0 improved.share, bit 1 improved.avoid_stay, bit 2 improved.view;
zero in checkpoints written before them) and 4 reserved bytes; then theta_0 .. theta_{n-1} (theta_len reals each); then a
CRC-32 of every byte before it. Pure Python: it needs no build of the C
code, and it makes the same checks as the C reader.
"""

import struct
import zlib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

MAGIC = b"COVCKPT\0"
VERSION = 2
HEADER_BYTES = 184
HEADER_BYTES_IMPROVED = 240
METHODS = ("paper", "improved")


class CheckpointError(ValueError):
    """The file is not a readable checkpoint; the message names it."""


@dataclass
class Checkpoint:
    path: str
    n: int
    nx: int
    ny: int
    nz: int
    theta_len: int
    episodes_done: int
    lp_solves: int
    steps: int
    shared: tuple
    starts: tuple
    seed: int
    gamma: float
    alpha: float
    eps_max: float
    eps_min: float
    eps_decay: float
    shaping: float
    fov_deg: tuple
    reward: int            # 0 global, 1 shaped
    max_steps: int
    change_episode: int
    field_crc: tuple
    theta: np.ndarray = field(repr=False)  # (n, theta_len), float32 or float64
    method: str = "paper"  # the header's: 'paper' or 'improved' (agent/include/cov/agent.h)
    imp: tuple = (0.0,) * 6  # method = improved: its [improved] keys, in the header's order
    imp_flags: int = 0     # method = improved: bit 0 improved.share, 1 .avoid_stay, 2 .view

    def q_tables(self):
        """The paper's Q as arrays: Q[j] of shape (6^n, n, nx + ny + nz),
        theta_j reshaped (theta[(A n + d) (nx + ny + nz) + f])."""
        if self.method != "paper":
            raise CheckpointError(f"{self.path}: theta of {self.theta_len} entries is the "
                                  f"improved method's; q_tables() reads the paper's")
        nf = self.nx + self.ny + self.nz
        return self.theta.reshape(self.n, 6 ** self.n, self.n, nf)


def paper_theta_len(n, nx, ny, nz):
    return (nx + ny + nz) * n * 6 ** n


def read_checkpoint(path):
    """The checkpoint at path (a Checkpoint); CheckpointError naming the
    file and what is wrong with it otherwise."""
    path = str(path)
    try:
        data = Path(path).read_bytes()
    except OSError as e:
        raise CheckpointError(f"{path}: cannot open checkpoint: {e.strerror}") from None
    if len(data) < 16 or data[:8] != MAGIC:
        raise CheckpointError(f"{path}: not a checkpoint of this project (bad magic)")
    version, hbytes = struct.unpack_from("<II", data, 8)
    if version != VERSION:
        raise CheckpointError(f"{path}: checkpoint version {version}, this reader reads "
                              f"version {VERSION}")
    if len(data) < HEADER_BYTES or hbytes not in (HEADER_BYTES, HEADER_BYTES_IMPROVED) or \
            len(data) < hbytes:
        raise CheckpointError(f"{path}: truncated checkpoint header")
    (method,) = struct.unpack_from("<I", data, 180)
    if method != (0 if hbytes == HEADER_BYTES else 1):
        raise CheckpointError(f"{path}: unknown learning method {method} in a {hbytes}-byte "
                              f"header")
    imp = struct.unpack_from("<6d", data, 184) if method else (0.0,) * 6
    (imp_flags,) = struct.unpack_from("<I", data, 232) if method else (0,)
    (rsize, n, nx, ny, nz, tlen, done, lps) = struct.unpack_from("<8I", data, 16)
    steps, sh_s, sh_i, st_s, st_i, seed = struct.unpack_from("<6Q", data, 48)
    dv = struct.unpack_from("<8d", data, 96)
    reward, max_steps, change, crc0, crc1 = struct.unpack_from("<IIiII", data, 160)
    if rsize not in (4, 8):
        raise CheckpointError(f"{path}: theta stored as {rsize}-byte reals (expected 4 or 8)")
    if n < 1 or n > 1000 or tlen < 1 or tlen > 2**31 - 1 or done > 2**31 - 1:
        raise CheckpointError(f"{path}: header field out of range ({n} drones, {tlen} theta "
                              f"entries, {done} episodes done)")
    body = n * tlen * rsize
    total = hbytes + body + 4
    if len(data) != total:
        raise CheckpointError(f"{path}: checkpoint is {len(data)} bytes, expected {total} "
                              f"({'truncated' if len(data) < total else 'trailing data'})")
    (crc,) = struct.unpack_from("<I", data, total - 4)
    if crc != zlib.crc32(data[:total - 4]):
        raise CheckpointError(f"{path}: checkpoint CRC mismatch (corrupted)")
    dtype = np.dtype("<f4" if rsize == 4 else "<f8")
    theta = np.frombuffer(data, dtype, n * tlen, hbytes).reshape(n, tlen)
    theta = theta.astype(dtype.newbyteorder("="))
    bad = np.argwhere(~np.isfinite(theta))
    if bad.size:
        j, k = bad[0]
        raise CheckpointError(f"{path}: theta_{j}[{k}] is not finite ({theta[j, k]}): the run "
                              f"it comes from diverged")
    if max_steps < 1 or steps > done * max_steps:
        raise CheckpointError(f"{path}: {steps} env steps in {done} episodes of at most "
                              f"{max_steps} steps is impossible")
    if not (sh_i & 1 and st_i & 1):
        raise CheckpointError(f"{path}: a random stream's increment is even (PCG32 never "
                              f"makes one)")
    if not all(np.isfinite(dv)) or not all(np.isfinite(imp)):
        raise CheckpointError(f"{path}: a training parameter is not finite")
    if imp_flags & ~7:
        raise CheckpointError(f"{path}: unknown [improved] flags {imp_flags:#x} in the header")
    return Checkpoint(path, n, nx, ny, nz, tlen, done, lps, steps, (sh_s, sh_i), (st_s, st_i),
                      seed, dv[0], dv[1], dv[2], dv[3], dv[4], dv[5], (dv[6], dv[7]), reward,
                      max_steps, change, (crc0, crc1), theta, METHODS[method], tuple(imp),
                      imp_flags)


def write_checkpoint(path, ck, theta=None):
    """Writes Checkpoint ck (with theta, (n, theta_len), in place of
    ck.theta if given) in the C format, CRC included: a file the C programs
    read (covtrain --eval --ckpt, --resume). Refuses to replace a file."""
    th = np.ascontiguousarray(ck.theta if theta is None else theta)
    if th.shape != (ck.n, ck.theta_len) or th.dtype not in (np.float32, np.float64):
        raise CheckpointError(f"{path}: theta must be float32 or float64 of shape "
                              f"({ck.n}, {ck.theta_len}), got {th.dtype} {th.shape}")
    improved = ck.method == "improved"
    hbytes = HEADER_BYTES_IMPROVED if improved else HEADER_BYTES
    hdr = bytearray(hbytes)
    hdr[:8] = MAGIC
    struct.pack_into("<8I", hdr, 8, VERSION, hbytes, th.dtype.itemsize, ck.n, ck.nx,
                     ck.ny, ck.nz, ck.theta_len)
    struct.pack_into("<II", hdr, 40, ck.episodes_done, ck.lp_solves)
    struct.pack_into("<6Q", hdr, 48, ck.steps, *ck.shared, *ck.starts, ck.seed)
    struct.pack_into("<8d", hdr, 96, ck.gamma, ck.alpha, ck.eps_max, ck.eps_min, ck.eps_decay,
                     ck.shaping, *ck.fov_deg)
    struct.pack_into("<IIiII", hdr, 160, ck.reward, ck.max_steps, ck.change_episode,
                     *ck.field_crc)
    if improved:
        struct.pack_into("<I6dI", hdr, 180, 1, *ck.imp, ck.imp_flags)
    body = bytes(hdr) + th.astype(th.dtype.newbyteorder("<")).tobytes()
    with open(path, "xb") as f:
        f.write(body + struct.pack("<I", zlib.crc32(body)))

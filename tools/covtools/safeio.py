"""Writing an output file without destroying a result.

Every tool that writes a text output (covreport -o, covexport -o, the sweep's
tables) goes through write_text: the file is written next to its target and
renamed over it, so a reader never sees half a file, and

- an existing file is replaced only with force=True (the tools' --force);
- a training result is never replaced, not even with force: a file named
  *.lcm or *.ckpt, or one whose first bytes are those of an LCM event log
  (0xEDA1DA01) or of a checkpoint (covtrain's theta.ckpt), or a folder.

Figures (figs.save) may replace a PNG (a figure the tools drew) but nothing
else: a file that is not a PNG image is refused.
"""

import os
from pathlib import Path

from .errors import BadInput

LCM_MAGIC = bytes.fromhex("EDA1DA01")
CKPT_MAGIC = b"COVCKPT\0"  # host/files/ckpt.c
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
PROTECTED_SUFFIXES = (".lcm", ".ckpt")


def _head(p, n=16):
    try:
        with open(p, "rb") as f:
            return f.read(n)
    except OSError:
        return b""


def what_result(p):
    """A short description when p is a training result the tools must never
    replace (a log, a checkpoint), else None."""
    p = Path(p)
    name = p.name.lower()
    if name.endswith(PROTECTED_SUFFIXES) or ".lcm." in name:
        return "a training log or checkpoint (by its name)"
    if p.is_file():
        head = _head(p)
        if head.startswith(LCM_MAGIC):
            return "an LCM event log (a training log)"
        if head.startswith(CKPT_MAGIC):
            return "a checkpoint (theta.ckpt)"
    return None


def check_target(path, force, png=False):
    """Raises BadInput if writing path would destroy something."""
    p = Path(path)
    if p.is_dir():
        raise BadInput(f"{p}: is a folder, not an output file")
    why = what_result(p)
    if why is not None:
        raise BadInput(f"{p}: refusing to write over {why} (name another output file)")
    if not p.exists() and not p.is_symlink():
        parent = p.parent
        if str(parent) and not parent.is_dir():
            raise BadInput(f"{parent}: no such folder for the output")
        return
    if png:
        if _head(p, 8) != PNG_MAGIC:
            raise BadInput(f"{p}: exists and is not a PNG image: refusing to write over it")
        return
    if not force:
        raise BadInput(f"{p}: exists: refusing to overwrite it (give --force to replace it)")


def write_text(path, text, force=False):
    """Writes text to path atomically, after check_target."""
    p = Path(path)
    check_target(p, force)
    tmp = p.with_name(f".{p.name}.{os.getpid()}.tmp")
    try:
        with open(tmp, "w", encoding="utf-8", newline="") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, p)
    except OSError as e:
        raise BadInput(f"{p}: cannot write: {e.strerror or e}") from None
    finally:
        if tmp.exists():
            tmp.unlink()

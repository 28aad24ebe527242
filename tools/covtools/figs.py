"""Matplotlib (Agg backend, no display) and exact pixel sizes."""

import os
import re
from pathlib import Path

from . import safeio
from .errors import BadInput

_plt = None


def pyplot():
    """matplotlib.pyplot on the Agg backend, imported on first use (so that
    bad input is reported before the slow import)."""
    global _plt
    if _plt is None:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        _plt = plt
    return _plt

DPI = 100
MIN_PX, MAX_PX = 100, 10000


def add_size_args(ap, width, height):
    ap.add_argument("--width", type=int, default=None, metavar="PX",
                    help="figure width in pixels (default "
                    + (f"{width})" if width else "520 per panel)"))
    ap.add_argument("--height", type=int, default=None, metavar="PX",
                    help=f"figure height in pixels (default {height})")
    ap.add_argument("--size", default=None, metavar="WxH",
                    help="figure size in pixels, e.g. 1200x700 (instead of --width/--height)")
    ap.set_defaults(_default_size=(width, height))


def size_of(args):
    w, h = args._default_size
    if args.size is not None:
        if args.width is not None or args.height is not None:
            raise BadInput("give --size or --width/--height, not both")
        m = re.fullmatch(r"\s*(\d+)\s*[xX]\s*(\d+)\s*", args.size)
        if not m:
            raise BadInput(f"--size '{args.size}': expected WxH in pixels, e.g. 1200x700")
        w, h = int(m.group(1)), int(m.group(2))
    else:
        w = args.width if args.width is not None else w
        h = args.height if args.height is not None else h
    for name, v in (("width", w), ("height", h)):
        if not MIN_PX <= v <= MAX_PX:
            raise BadInput(f"figure {name} {v} px: must be {MIN_PX} to {MAX_PX}")
    return w, h


def figure(size, **kw):
    w, h = size
    return pyplot().figure(figsize=(w / DPI, h / DPI), dpi=DPI, **kw)


def save(fig, path):
    """Saves a PNG of exactly the figure's pixel size (no tight bbox)."""
    p = Path(path)
    if p.suffix.lower() != ".png":
        raise BadInput(f"{p}: the output must be a .png file")
    if p.parent and not p.parent.is_dir():
        raise BadInput(f"{p.parent}: no such folder for the output")
    safeio.check_target(p, False, png=True)  # a PNG may be redrawn, nothing else
    tmp = p.with_name(f".{p.name}.{os.getpid()}.tmp.png")
    try:
        fig.savefig(tmp, dpi=DPI, format="png")
        os.replace(tmp, p)
    except OSError as e:
        raise BadInput(f"{p}: cannot write: {e.strerror or e}") from None
    finally:
        pyplot().close(fig)
        if tmp.exists():
            tmp.unlink()

"""Fields of interest (CSV) and experiment files (INI), for logs recorded
before the COV_RUN message existed: only covshow's explicit --config /
--field fallback reads them. A log with a COV_RUN message carries its grid,
fields and footprints itself (covtools.runinfo).

A field CSV holds rows of comma-separated 0/1 values; row r, column c is
ground cell x = r, y = c; lines starting with '#' are comments; a field may
be smaller than the grid (the rest is 0). Paths in an experiment file are
relative to the file's folder. The rules are the simulator's
(host/files/field.c, host/files/config.c, sim/core/sim.c).
"""

import configparser
import math
from pathlib import Path

import numpy as np

from .errors import BadInput


def read_field(path, nx, ny):
    """The FOI of a CSV as a bool array [nx, ny]."""
    p = Path(path)
    try:
        # utf-8-sig: a byte-order mark (a spreadsheet's "CSV UTF-8") is not
        # part of the first value
        text = p.read_text(encoding="utf-8-sig")
    except OSError as e:
        raise BadInput(f"{p}: cannot open field file: {e.strerror or e}") from None
    except UnicodeDecodeError:
        raise BadInput(f"{p}: not a text CSV of 0/1 values") from None
    rows = []
    blank = False
    for lineno, line in enumerate(text.splitlines(), 1):
        s = line.strip(" \t\r")
        if s.startswith("#"):
            continue
        if not s:
            blank = True
            continue
        if blank:
            raise BadInput(f"{p}:{lineno}: row after a blank line (rows must be contiguous)")
        vals = [v.strip(" \t") for v in s.split(",")]
        bad = [v for v in vals if v not in ("0", "1")]
        if bad:
            raise BadInput(f"{p}:{lineno}: expected 0 or 1, got {bad[0]!r}")
        if rows and len(vals) != len(rows[0]):
            raise BadInput(f"{p}:{lineno}: ragged row: {len(vals)} values, the first row has "
                           f"{len(rows[0])}")
        rows.append([v == "1" for v in vals])
    if not rows:
        raise BadInput(f"{p}: no rows: expected a CSV of 0/1 values")
    r, c = len(rows), len(rows[0])
    if r > nx or c > ny:
        raise BadInput(f"{p}: field is {r} x {c} (rows x columns), larger than the grid's "
                       f"x = {nx}, y = {ny}")
    foi = np.zeros((nx, ny), dtype=bool)
    foi[:r, :c] = np.array(rows, dtype=bool)
    if not foi.any():
        raise BadInput(f"{p}: the field of interest is empty (no cell is 1)")
    return foi


class Experiment:
    """What covshow needs of an experiment INI: the grid and each phase's field."""

    def __init__(self, path):
        p = Path(path)
        cp = configparser.ConfigParser(inline_comment_prefixes=("#", ";"),
                                       comment_prefixes=("#", ";"), interpolation=None)
        try:
            with open(p, encoding="utf-8-sig") as f:
                cp.read_file(f)
        except OSError as e:
            raise BadInput(f"{p}: cannot open: {e.strerror or e}") from None
        except (configparser.Error, UnicodeDecodeError) as e:
            first = str(e).splitlines()[0] if str(e) else type(e).__name__
            raise BadInput(f"{p}: not an experiment INI file: {first}") from None
        self.path = p

        def get(sec, key, default=None):
            try:
                return cp.get(sec, key)
            except (configparser.NoSectionError, configparser.NoOptionError):
                return default

        try:
            self.grid = tuple(int(get("world", k, "")) for k in ("size_x", "size_y", "size_z"))
        except ValueError:
            raise BadInput(f"{p}: [world] size_x, size_y and size_z must be given as "
                           "integers") from None
        f0 = get("world", "field")
        if not f0:
            raise BadInput(f"{p}: no [world] field")
        f1 = get("change", "field") or f0
        self.field_paths = [p.parent / f0, p.parent / f1]


def half_widths(fov_deg, nz):
    """Footprint half-width in cells at each altitude z < nz, by the simulator's
    rule floor(z tan(fov) + 1e-9): only for an older log without COV_RUN (a
    log with one carries the simulator core's own half-widths)."""
    t = math.tan(fov_deg * math.pi / 180.0)
    return tuple(0 if z == 0 else int(math.floor(z * t + 1e-9)) for z in range(nz))

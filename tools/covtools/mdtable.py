"""Markdown tables (GitHub's pipe tables) with tabulate: every cell as the
caller formatted it (no number parsing), columns padded to one width."""

from tabulate import tabulate


def table(headers, rows):
    """The table's lines, a header row, its rule, then the rows."""
    return tabulate([[str(c) for c in r] for r in rows], headers=[str(h) for h in headers],
                    tablefmt="github", disable_numparse=True)


def rows(text, first=None):
    """The rows (lists of stripped cells) of the first table in text whose
    header's first cell is first (any table when None), header included."""
    out, inside = [], False
    for line in text.splitlines():
        s = line.strip()
        if s.startswith("|") and s.endswith("|"):
            cells = [c.strip() for c in s[1:-1].split("|")]
            if not inside:
                if first is not None and cells[0] != first:
                    continue
                inside = True
            if not all(set(c) <= set("-:") and c for c in cells):
                out.append(cells)
        elif inside:
            break
    return out

"""covmonitor: live progress of a training run from its LCM traffic.

  covmonitor [--url URL] [--episodes N] [--window W] [--every K]
             [--once] [--timeout S]

Subscribes to COV_EPISODE (and COV_EVAL, COV_RUN) and shows a progress bar
with the rolling median episode length and steps/optimal (last W episodes of
the current phase, as the trainer measures them), epsilon, the phase and the
latest greedy success rate. Every other channel is ignored. The LCM URL is
--url, else $LCM_DEFAULT_URL, else the nodes' default URL (udpm multicast on
this host, with a 4 MB receive buffer).

The run's COV_RUN message (published once, when the run starts) gives the
number of episodes and the change episode; a repeat is ignored, a different
one is a new run. Started after it, the monitor counts to --episodes.

On a terminal the line is a tqdm bar redrawn in place, never wider than
the terminal (on a narrow one the bar shrinks and the least important parts
are left out: greedy, then phase, ...); otherwise one whole line (the same,
drawn by tqdm's format_meter) is printed
every K episodes (and for the first and the last). It stops after episode
N - 1 (N = --episodes, else the COV_RUN message's, else 500; 0: never),
after the first message with --once, or when no message came for S seconds
with --timeout. Exit status: 0, 1 when --timeout passed without any
COV_EPISODE message, 2 on bad input.

Replay a log to watch it: lcm-logplayer -s 100 runs/.../log.lcm

covrun's nodes sign every message (README: Authenticated messages): the
monitor holds no key, so it checks no MAC; it takes a message with its
16-byte trailer cut off when that is what makes its CRC-32 hold. It only
shows a run: nothing it reads steers one.
"""

import math
import os
import select
import shutil
import sys
import time
import zlib

from tqdm import tqdm

from . import lcmtypes, metrics, runinfo
from .errors import ArgParser, BadInput, cli
from .logs import CH_EPISODE, CH_EVAL, CH_RUN

PROG = "covmonitor"
# the nodes' default (host/node/include/cov/node.h): this host only, and a
# 4 MB receive buffer so that a burst is not dropped by the kernel
DEFAULT_URL = "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304"
BAR = 24
MIN_BAR = 10
BAR_CHARS = ".#"  # tqdm's bar: '.' to go, '#' done


def parse(argv):
    import argparse
    ap = ArgParser(prog=PROG, description=__doc__.split("\n\n", 2)[2],
                   formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--url", default=None,
                    help="LCM URL (default $LCM_DEFAULT_URL, else the nodes' default, "
                         "this host only)")
    ap.add_argument("--episodes", type=int, default=None, metavar="N",
                    help="episodes of the run, for the bar and to stop (default: the "
                         "COV_RUN message's, else 500; 0: unknown)")
    ap.add_argument("--window", type=int, default=metrics.WINDOW, metavar="W",
                    help=f"rolling median window in episodes (default {metrics.WINDOW})")
    ap.add_argument("--every", type=int, default=25, metavar="K",
                    help="when not on a terminal, print every K episodes (default 25)")
    ap.add_argument("--once", action="store_true", help="stop after the first COV_EPISODE")
    ap.add_argument("--timeout", type=float, default=None, metavar="S",
                    help="stop when no message arrived for S seconds")
    a = ap.parse_args(argv)
    if (a.episodes is not None and a.episodes < 0) or a.window < 1 or a.every < 1:
        raise BadInput("--episodes must be >= 0, --window and --every >= 1")
    if a.timeout is not None and not (a.timeout > 0):
        raise BadInput(f"--timeout {a.timeout}: must be > 0 seconds")
    return a


AUTH_TRAILER = 16  # link, stamp, MAC (common/include/cov/auth.h)


def _sealed(data):
    return len(data) >= 12 and zlib.crc32(data[:-4]) & 0xFFFFFFFF == int.from_bytes(data[-4:], "big")


def unsigned(data):
    """A received message without its authentication trailer, if it has one:
    the bytes whose CRC-32 seal holds (no MAC is checked: no key here)."""
    data = bytes(data)
    if not _sealed(data) and len(data) > AUTH_TRAILER and _sealed(data[:-AUTH_TRAILER]):
        return data[:-AUTH_TRAILER]
    return data


class Monitor:
    """Keeps the episodes seen so far and renders the status line."""

    DEFAULT_TOTAL = 500

    def __init__(self, total, window=metrics.WINDOW):
        self.episode_t, self.eval_t = lcmtypes.load()
        self.asked = total  # --episodes, or None: the run message's
        self.window = window
        self.run_data = None
        self.info = None
        self.reset()
        self.bad = 0

    @property
    def total(self):
        if self.asked is not None:
            return self.asked
        return self.info.episodes if self.info is not None else self.DEFAULT_TOTAL

    def reset(self):
        self.steps, self.ratio, self.phase = {}, {}, {}
        self.change = None
        self.last = None
        self.greedy = None
        self.received = 0

    def on_run(self, data):
        """The run message: a repeat is ignored, another one starts a new run."""
        if data == self.run_data:
            return None
        try:
            info = runinfo.decode(data, CH_RUN)
        except BadInput:
            self.bad += 1
            return None
        if self.run_data is not None:
            self.reset()
        self.run_data, self.info = data, info
        return info

    def on_episode(self, data):
        try:
            m = self.episode_t.decode(data)
        except Exception:
            self.bad += 1
            return None
        if self.last is not None and m.episode == 0 and self.received > 1:
            self.reset()  # a new run started
        self.received += 1
        e = m.episode
        self.steps[e] = m.steps
        self.ratio[e] = metrics.episode_ratio(m.steps, m.optimal_steps, m.success)
        self.phase[e] = m.phase
        if self.info is not None and self.info.kind == "train":
            self.change = self.info.change
        elif m.phase == 1 and (self.change is None or e < self.change):
            self.change = e
        if self.last is None or e >= self.last.episode:
            self.last = m
        return m

    def on_eval(self, data):
        try:
            m = self.eval_t.decode(data)
        except Exception:
            self.bad += 1
            return
        if self.greedy is None or m.episode >= self.greedy.episode:
            self.greedy = m

    def rolling(self, values):
        e = self.last.episode
        lo = self.change if self.change is not None and e >= self.change else 0
        v = [values.get(k, math.nan) for k in range(max(lo, e - self.window + 1), e + 1)]
        return metrics.median([x for x in v if not math.isnan(x)])

    def done(self):
        return self.total > 0 and self.last is not None and self.last.episode >= self.total - 1

    def parts(self):
        """The status after the bar, most important first."""
        m = self.last
        med = self.rolling({k: float(v) for k, v in self.steps.items()})
        rat = self.rolling(self.ratio)
        parts = [f"eps {m.epsilon:.3f}", f"median steps {med:.0f}", f"steps/opt {rat:.2f}",
                 f"phase {m.phase} {m.foi_name} {m.fov_deg:g}deg"]
        if self.greedy is not None:
            parts.append(f"greedy {self.greedy.success_rate:.2f} @{self.greedy.episode}")
        if self.bad:
            parts.insert(0, f"({self.bad} undecodable)")
        return parts

    def counts(self):
        """(episodes seen, the bar's total or None when unknown)."""
        n = self.last.episode + 1
        return n, (max(self.total, n) if self.total > 0 else None)

    @staticmethod
    def bar_format(bar_w, known=True):
        """tqdm's format of the line: the bar, the count and the status."""
        if not known:
            return "episode {n_fmt}{postfix}"
        return "[{bar:%d}] {n_fmt}/{total_fmt} {percentage:3.0f}%%{postfix}" % bar_w

    def render(self, bar_w, k):
        """The line with a bar of bar_w characters and the first k parts
        (drawn by tqdm's format_meter, as the terminal's bar)."""
        n, total = self.counts()
        return tqdm.format_meter(n, total, 0, bar_format=self.bar_format(bar_w, total),
                                 ascii=BAR_CHARS, postfix=", ".join(self.parts()[:k]) or None)

    def fit(self, width):
        """(bar width, parts) of the longest line within width characters:
        the bar shrinks (down to MIN_BAR), then the least important parts go."""
        parts = len(self.parts())
        for k in range(parts, -1, -1):
            for bar_w in range(BAR, MIN_BAR - 1, -1):
                if len(self.render(bar_w, k)) <= width:
                    return bar_w, k
        return MIN_BAR, 0

    def line(self, width=None):
        """The status line; with width, at most width characters."""
        if self.last is None:
            return "waiting for COV_EPISODE ..."[:width]
        if width is None:
            return self.render(BAR, len(self.parts()))
        bar_w, k = self.fit(width)
        return self.render(bar_w, k)[:width]


class TerminalBar:
    """The line on a terminal: a tqdm bar redrawn in place (at most every
    0.1 s, and at the end), as wide as the terminal less one column."""

    def __init__(self, out):
        self.out = out
        self.tq = None

    def draw(self, mon, final=False):
        cols = shutil.get_terminal_size((80, 24)).columns
        width = max(20, cols - 1)
        bar_w, k = mon.fit(width)
        n, total = mon.counts()
        if self.tq is None:
            self.tq = tqdm(total=total, file=self.out, ascii=BAR_CHARS, mininterval=0.1,
                           miniters=1, leave=True, dynamic_ncols=False, smoothing=0,
                           bar_format=mon.bar_format(bar_w, total), ncols=width, delay=0)
        tq = self.tq
        tq.total, tq.ncols = total, width
        tq.bar_format = mon.bar_format(bar_w, total)
        tq.set_postfix_str(", ".join(mon.parts()[:k]), refresh=False)
        if final:
            tq.n = n
            tq.refresh()
        else:
            tq.update(n - tq.n)

    def close(self):
        if self.tq is not None:
            self.tq.close()


def open_lcm(url):
    import lcm
    # liblcm prints its own error on stderr: keep ours the only line
    saved = os.dup(2)
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, 2)
        os.close(devnull)
        try:
            return lcm.LCM(url or os.environ.get("LCM_DEFAULT_URL") or DEFAULT_URL)
        except Exception:
            shown = url or os.environ.get("LCM_DEFAULT_URL") or DEFAULT_URL
            raise BadInput(f"cannot open LCM on {shown} (bad URL, or no multicast route?)") \
                from None
    finally:
        os.dup2(saved, 2)
        os.close(saved)


@cli(PROG)
def main(argv=None, lc=None, on_ready=None, out=None):
    """lc, on_ready(lc) and out are for tests (e.g. an lcm.LCM('memq://'))."""
    a = parse(sys.argv[1:] if argv is None else argv)
    out = out or sys.stdout
    mon = Monitor(a.episodes, a.window)
    if lc is None:
        lc = open_lcm(a.url if a.url else None)
    tty = hasattr(out, "isatty") and out.isatty()
    term = TerminalBar(out) if tty else None
    state = {"printed": -1}

    def show(final=False):
        if mon.last is None:
            return
        n = mon.last.episode + 1
        if term is not None:
            term.draw(mon, final)
        elif final or state["printed"] < 0 or n // a.every > state["printed"] // a.every:
            text = mon.line()
            if final and text == state.get("text"):
                return
            out.write(text + "\n")
            out.flush()
            state["printed"], state["text"] = n, text

    def on_episode(channel, data):
        if mon.on_episode(unsigned(data)) is not None:
            show()

    def on_eval(channel, data):
        mon.on_eval(unsigned(data))

    def on_run(channel, data):
        mon.on_run(unsigned(data))

    subs = [lc.subscribe(CH_EPISODE, on_episode), lc.subscribe(CH_EVAL, on_eval),
            lc.subscribe(CH_RUN, on_run)]
    if on_ready:
        on_ready(lc)
    fd = lc.fileno()
    last_msg = time.monotonic()
    rc = 0
    try:
        while True:
            if a.once and mon.received > 0:
                break
            if mon.done():
                # the final greedy evaluation follows the last episode
                if mon.greedy is not None and mon.greedy.episode >= mon.total:
                    break
                if state.get("t_done") is None:
                    state["t_done"] = time.monotonic()
                elif time.monotonic() - state["t_done"] > 1.0:
                    break
            wait = 0.2
            if a.timeout is not None:
                left = a.timeout - (time.monotonic() - last_msg)
                if left <= 0:
                    if mon.received == 0:
                        shown = a.url or os.environ.get("LCM_DEFAULT_URL") or "the default URL"
                        print(f"{PROG}: no {CH_EPISODE} message on {shown} within "
                              f"{a.timeout:g} s", file=sys.stderr)
                        rc = 1
                    break
                wait = min(wait, left)
            r, _, _ = select.select([fd], [], [], wait)
            if r:
                before = mon.received
                lc.handle()
                if mon.received != before:
                    last_msg = time.monotonic()
    finally:
        show(final=True)
        if term is not None:
            term.close()
        for s in subs:
            lc.unsubscribe(s)
    return rc


if __name__ == "__main__":
    sys.exit(main())

"""covsweep: many covtrain runs (experiments x seeds x --grid values) in
parallel, resumable, with a progress bar and a summary table.

  covsweep OUT CONFIG... [--seeds 1-20] [--grid SEC.KEY=V1,V2,...]...
           [--set SEC.KEY=VAL]... [--episodes N] [--jobs N] [--covtrain PATH]
           [--allow-changed]

Every combination of CONFIG, --grid value and seed is one run of
`covtrain CONFIG --out OUT/NAME/seed-NN --seed N --quiet [--set ...]`, in its
own folder, NAME being the experiment file's name, followed by the run's
grid values when there is a grid (exp1-baseline+learning.alpha=0.2): the
layout covreport and covplot read, one configuration per folder (an
experiment file given twice is refused). --set applies to every run.

The plan (every run's folder, configuration, seed and overrides) goes into
OUT/sweep.json, the sweep's marker. OUT must be new, empty, or a previous
sweep's folder with the same plan: then the sweep continues where it
stopped, from any working directory. The plan records the SHA-256 of every
experiment file (by its resolved path), of every field file it names and of
the covtrain binary; a sweep continued with any of them changed would mix
results and is refused, naming what changed, unless --allow-changed. A run is complete when its folder holds manifest.json, written
(atomically) after covtrain succeeded, with the SHA-256 of log.lcm,
summary.txt and theta.ckpt, and these files still match it. A run folder
without a valid manifest (interrupted, failed) is moved aside into
OUT/partial/TIMESTAMP/NAME/seed-NN and run again: nothing is deleted.

Runs go --jobs at a time (default: the number of cores). Ctrl-C (SIGINT) or
SIGTERM stops the running covtrains, leaves their folders as partial runs,
and exits 130; the same command continues. Any other failure of the sweep
(e.g. a full disk) stops them too, and exits 1. The progress bar (tqdm, as wide
as the terminal) counts runs over the whole sweep; off a terminal a line is
printed every tenth of the sweep. At the end a Markdown table per
configuration (runs done, medians of the runs' summary.txt: convergence,
greedy success and steps/optimal at the end, wall time) goes to stdout and
to OUT/sweep-summary.md.

Exit status: 0 every run complete, 1 a run failed (its covtrain's output is
in its folder's covtrain.out), 2 bad input, 130 interrupted.
"""

import argparse
import datetime
import hashlib
import itertools
import json
import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

from . import mdtable, metrics, safeio, summary
from .errors import ArgParser, BadInput, cli

PROG = "covsweep"
PLAN = "sweep.json"
MANIFEST = "manifest.json"
SUMMARY_MD = "sweep-summary.md"
FIGURE = "sweep.png"
PARTIAL = "partial"
FILES = ("log.lcm", "summary.txt", "theta.ckpt")
FORMAT = 1
KEY_RE = re.compile(r"^[a-z_]+\.[a-z_0-9]+$")


def parse(argv):
    ap = ArgParser(prog=PROG, description=__doc__.split("\n\n", 1)[1],
                   formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out", metavar="OUT", help="the sweep's folder (new, or this sweep's)")
    ap.add_argument("configs", nargs="+", metavar="CONFIG", help="experiment files")
    ap.add_argument("--seeds", default="1-20", metavar="LIST",
                    help="seeds: 1-20, 1,2,5 or 1-5,9 (default 1-20)")
    ap.add_argument("--grid", action="append", default=[], metavar="SEC.KEY=V1,V2",
                    help="a grid axis: every run once per value (repeatable: every combination)")
    ap.add_argument("--set", action="append", default=[], metavar="SEC.KEY=VAL",
                    help="an override for every run (repeatable)")
    ap.add_argument("--episodes", type=int, default=None, metavar="N",
                    help="experiment.episodes for every run")
    ap.add_argument("--jobs", "-j", type=int, default=None, metavar="N",
                    help="runs at a time (default: the number of cores)")
    ap.add_argument("--allow-changed", action="store_true",
                    help="resume even though an experiment file, a field file or the covtrain "
                         "differs from the ones the sweep was started with")
    ap.add_argument("--covtrain", default=None, metavar="PATH",
                    help="the covtrain to run (default $COV_BUILD_DIR/bin/covtrain, else "
                         "$COV_PREFIX/bin/covtrain of an installed prefix, else "
                         "build/bin/covtrain of the repository, else covtrain on $PATH)")
    ap.add_argument("--dask", default=None, metavar="ADDRESS",
                    help="run on a Dask cluster: its scheduler's address (tcp://HOST:8786) "
                         "or scheduler file")
    ap.add_argument("--worker-covtrain", default=None, metavar="PATH",
                    help="with --dask: the covtrain on the workers (default "
                         "$COV_WORKER_COVTRAIN on each worker, else --covtrain's path)")
    ap.add_argument("--worker-prefix", default=None, metavar="PREFIX",
                    help="with --dask: an installed tree on the workers (PREFIX/bin/covtrain; "
                         "default $COV_WORKER_PREFIX on each worker)")
    ap.add_argument("--no-figure", action="store_true",
                    help=f"do not draw OUT/{FIGURE} at the end")
    return ap.parse_args(argv)


def parse_seeds(s):
    out = []
    for part in s.split(","):
        part = part.strip()
        m = re.fullmatch(r"(\d+)(?:-(\d+))?", part)
        if not m:
            raise BadInput(f"--seeds '{s}': expected e.g. 1-20 or 1,2,5")
        lo, hi = int(m.group(1)), int(m.group(2) or m.group(1))
        if hi < lo:
            raise BadInput(f"--seeds '{part}': {hi} < {lo}")
        out += [v for v in range(lo, hi + 1) if v not in out]
    if not out:
        raise BadInput(f"--seeds '{s}': no seed")
    return out


def parse_kv(s, what, many):
    k, eq, v = s.partition("=")
    k = k.strip()
    if not eq or not KEY_RE.match(k) or not v.strip():
        raise BadInput(f"--{what} '{s}': expected SECTION.KEY=" + ("V1,V2,..." if many else "VALUE"))
    if k == "experiment.seed":
        raise BadInput(f"--{what} '{s}': seeds are --seeds")
    if not many:
        return k, v.strip()
    vals = [x.strip() for x in v.split(",")]
    if any(not x for x in vals) or len(set(vals)) != len(vals):
        raise BadInput(f"--{what} '{s}': empty or repeated value")
    return k, vals


def find_covtrain(given):
    if given:
        p = Path(given)
    elif os.environ.get("COV_BUILD_DIR"):
        p = Path(os.environ["COV_BUILD_DIR"]) / "bin" / "covtrain"
    elif os.environ.get("COV_PREFIX"):  # an installed prefix
        p = Path(os.environ["COV_PREFIX"]) / "bin" / "covtrain"
    else:
        p = Path(__file__).resolve().parents[2] / "build" / "bin" / "covtrain"
        if not p.is_file() and shutil.which("covtrain"):  # an installed prefix on $PATH
            p = Path(shutil.which("covtrain"))
    if not (p.is_file() and os.access(p, os.X_OK)):
        raise BadInput(f"{p}: no covtrain there (build it, or give --covtrain / COV_BUILD_DIR / "
                       "COV_PREFIX)")
    return p.resolve()


def make_plan(a):
    seeds = parse_seeds(a.seeds)
    fixed = [parse_kv(s, "set", False) for s in a.set]
    axes = [parse_kv(s, "grid", True) for s in a.grid]
    if len({k for k, _ in axes}) != len(axes):
        raise BadInput("--grid: the same key twice")
    if a.episodes is not None:
        if a.episodes < 1:
            raise BadInput(f"--episodes {a.episodes}: must be >= 1")
        fixed.append(("experiment.episodes", str(a.episodes)))
    names = {}
    runs = []
    for c in a.configs:
        p = Path(c)
        if not p.is_file():
            raise BadInput(f"{p}: no such experiment file")
        if p.stem in names:
            if names[p.stem] == p.resolve():
                raise BadInput(f"{p}: the experiment file {names[p.stem]} is given twice")
            raise BadInput(f"{p}: another experiment file has the name {p.stem}")
        names[p.stem] = p.resolve()
        for combo in itertools.product(*[[(k, v) for v in vals] for k, vals in axes]):
            name = p.stem + "".join(f"+{k}={v}" for k, v in combo)
            if "/" in name or name.startswith("."):
                raise BadInput(f"--grid: value makes the folder name '{name}'")
            over = [f"{k}={v}" for k, v in fixed] + [f"{k}={v}" for k, v in combo]
            for s in seeds:
                runs.append({"dir": f"{name}/seed-{s:02d}", "config": str(p.resolve()), "seed": s,
                             "overrides": over})
    return runs


def command(covtrain, run, out):
    cmd = [str(covtrain), run["config"], "--out", str(out / run["dir"]),
           "--seed", str(run["seed"]), "--quiet"]
    for o in run["overrides"]:
        cmd += ["--set", o]
    return cmd


def sha256(p):
    h = hashlib.sha256()
    with open(p, "rb") as f:
        for b in iter(lambda: f.read(1 << 20), b""):
            h.update(b)
    return h.hexdigest()


def complete(rdir):
    """The run's manifest when its files are there and match it, else None."""
    try:
        m = json.loads((rdir / MANIFEST).read_text())
        if m.get("format") != FORMAT or m.get("exit") != 0:
            return None
        for f in FILES:
            if sha256(rdir / f) != m["sha256"][f]:
                return None
        return m
    except (OSError, ValueError, KeyError, TypeError, AttributeError):
        return None


def write_json(p, obj):
    tmp = p.with_name(f".{p.name}.{os.getpid()}.tmp")
    with open(tmp, "w") as f:
        json.dump(obj, f, indent=1)
        f.write("\n")
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, p)


FIELD_RE = re.compile(r"^\s*field\s*=\s*(.*?)\s*$")


def inputs(plan, covtrain):
    """What the runs are made from, path -> SHA-256: every experiment file,
    every field file it names (relative to its folder), the covtrain."""
    files = {}
    for c in dict.fromkeys(r["config"] for r in plan):
        files[c] = sha256(c)
        with open(c, errors="replace") as f:
            for line in f:
                m = FIELD_RE.match(line.split("#", 1)[0].split(";", 1)[0])
                if m and m.group(1):
                    fp = (Path(c).parent / m.group(1)).resolve()
                    if fp.is_file():
                        files.setdefault(str(fp), sha256(fp))
    return {"files": files, "covtrain": {"path": str(covtrain), "sha256": sha256(covtrain)}}


def changed(have, now):
    """What differs between the recorded inputs and today's, in words."""
    out = []
    hf, nf = have.get("files", {}), now["files"]
    for f, h in nf.items():
        if f not in hf:
            out.append(f"{f} (not recorded)")
        elif hf[f] != h:
            out.append(f"{f} (contents changed)")
    out += [f"{f} (no longer read)" for f in hf if f not in nf]
    hc = have.get("covtrain", {})
    if hc.get("sha256") != now["covtrain"]["sha256"]:
        out.append(f"the covtrain {now['covtrain']['path']} (rebuilt or another one: not the "
                   f"binary the sweep was started with, {hc.get('path', '?')})")
    return out


def _absolute(runs):
    """A plan's runs with their experiment files' paths absolute: plans
    written before the paths were stored resolved hold them as typed."""
    try:
        return [dict(r, config=str(Path(r["config"]).resolve())) for r in runs]
    except (TypeError, KeyError, ValueError):
        return runs


def claim(out, plan, covtrain, allow_changed=False, grid=()):
    """Checks OUT is new, empty, or this sweep's made from the same inputs;
    writes the plan."""
    now = inputs(plan, covtrain)
    want = {"format": FORMAT, "tool": PROG, "runs": plan, "inputs": now}
    if grid:
        want["grid"] = [[k, list(vals)] for k, vals in grid]
    pf = out / PLAN
    if out.exists() and not out.is_dir():
        raise BadInput(f"{out}: exists and is not a folder")
    if out.is_dir() and any(out.iterdir()):
        if not pf.is_file():
            raise BadInput(f"{out}: a folder that is not a sweep's (no {PLAN}) and not empty: "
                           "name a new folder")
        try:
            have = json.loads(pf.read_text())
        except (OSError, ValueError) as e:
            raise BadInput(f"{pf}: not a sweep plan ({e})") from None
        if not isinstance(have, dict) or have.get("tool") != PROG:
            raise BadInput(f"{pf}: not a {PROG} plan")
        if _absolute(have.get("runs")) != plan:
            raise BadInput(f"{out}: holds another sweep (its {PLAN} plans other runs): give "
                           "the same command to continue it, or name a new folder")
        rec = have.get("inputs")
        diff = changed(rec, now) if isinstance(rec, dict) else \
            [f"{PLAN} records no inputs to compare with"]
        if diff:
            what = "; ".join(diff)
            if not allow_changed:
                raise BadInput(f"{out}: its runs were made from other inputs than today's: "
                               f"{what}: resuming would mix results; name a new folder, or "
                               "give --allow-changed to resume anyway")
            print(f"{PROG}: warning: resuming with changed inputs (--allow-changed): {what}",
                  file=sys.stderr)
        return
    out.mkdir(parents=True, exist_ok=True)
    want["created"] = datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")
    want["covtrain"] = str(covtrain)
    write_json(pf, want)


def move_aside(out, rdir, stamp):
    dest = out / PARTIAL / stamp / rdir.relative_to(out)
    dest.parent.mkdir(parents=True, exist_ok=True)
    os.replace(rdir, dest)
    return dest


def read_summary(p):
    """A run's summary.txt (covtools.summary); {} when it is missing."""
    return summary.read(p, missing_ok=True)


class Bar:
    """tqdm on a terminal (as wide as it), plain lines elsewhere."""

    def __init__(self, total, done, stream=sys.stderr):
        self.total, self.n, self.stream = total, done, stream
        self.tty = hasattr(stream, "isatty") and stream.isatty()
        self.failed = 0
        self.tq = None
        if self.tty:
            from tqdm import tqdm
            self.tq = tqdm(total=total, initial=done, unit="run", dynamic_ncols=True,
                           file=stream, desc=PROG, smoothing=0.1)
        self.shown = -1
        self.line()

    def line(self):
        if self.tq is not None:
            return
        tenth = self.n * 10 // max(1, self.total)
        if tenth != self.shown or self.n == self.total:
            self.shown = tenth
            fail = f", {self.failed} failed" if self.failed else ""
            print(f"{PROG}: {self.n}/{self.total} runs{fail}", file=self.stream, flush=True)

    def update(self, running, ok):
        self.n += 1
        self.failed += not ok
        if self.tq is not None:
            self.tq.set_postfix_str(f"{running} running" + (f", {self.failed} failed"
                                                            if self.failed else ""))
            self.tq.update(1)
        else:
            self.line()

    def close(self):
        if self.tq is not None:
            self.tq.close()


def summary_table(out, plan):
    """Markdown: per configuration folder (named with the --set overrides
    its runs were made with), the runs and medians of their summaries."""
    rows = {}
    for r in plan:
        name = r["dir"].split("/")[0]
        rows.setdefault(name, []).append(r)
    head = ["configuration", "runs done", "conv. T=3 (median)", "conv. T=5 (median)",
            "greedy success at end", "greedy steps/opt at end", "wall s (median)"]
    table = []

    def med(vals, conv=False):
        v = [x for x in vals if x is not None]
        if conv:  # "never" is later than any episode
            v = sorted(float("inf") if x == "never" else float(x) for x in vals if x is not None)
            if not v:
                return "-"
            m = metrics.median(v)
            return "never" if m == float("inf") else f"{m:g}"
        if not v:
            return "-"
        return f"{metrics.median([float(x) for x in v]):.3g}"

    for name, rs in rows.items():
        sums = [read_summary(out / r["dir"] / "summary.txt") for r in rs
                if complete(out / r["dir"]) is not None]
        end = [max((int(k.rsplit("_", 1)[1]) for k in s if k.startswith("greedy_success_")),
                   default=None) for s in sums]
        # every override the runs were made with (not only the grid's, which
        # the folder names): runs with --set are never the plain experiment
        fixed = [o for o in rs[0]["overrides"] if f"+{o}" not in name]
        label = name + (f" [{' '.join(fixed)}]" if fixed else "")
        row = [label, f"{len(sums)}/{len(rs)}",
               med([s.get("convergence_3") for s in sums], True),
               med([s.get("convergence_5") for s in sums], True),
               med([s.get(f"greedy_success_{e}") for s, e in zip(sums, end)]),
               med([s.get(f"greedy_ratio_{e}") for s, e in zip(sums, end)]),
               med([s.get("wall_s") for s in sums])]
        table.append(row)
    return mdtable.table(head, table) + "\n"


def _stop(procs):
    """SIGINT to every running covtrain, SIGKILL after 5 s."""
    for p, _ in procs:
        if p.poll() is None:
            p.send_signal(signal.SIGINT)
    deadline = time.monotonic() + 5
    for p, _ in procs:
        try:
            p.wait(timeout=max(0.0, deadline - time.monotonic()))
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait()


def seal(rdir, r, cmd, wall, extra=None):
    """The manifest of a run whose covtrain succeeded."""
    m = {"format": FORMAT, "tool": PROG, "config": r["config"], "seed": r["seed"],
         "overrides": r["overrides"], "command": cmd, "exit": 0, "wall_s": round(wall, 3),
         "sha256": {f: sha256(rdir / f) for f in FILES}}
    if extra:
        m.update(extra)
    write_json(rdir / MANIFEST, m)


class Local:
    """covtrain processes on this machine, --jobs at a time."""

    def __init__(self, covtrain, out, jobs):
        self.covtrain, self.out, self.jobs = covtrain, out, jobs
        self.procs = []

    def room(self):
        return self.jobs - len(self.procs)

    def running(self):
        return len(self.procs)

    def start(self, r):
        rdir = self.out / r["dir"]
        rdir.parent.mkdir(parents=True, exist_ok=True)
        rdir.mkdir()
        cmd = command(self.covtrain, r, self.out)
        with open(rdir / "covtrain.out", "wb") as log:
            # its own session: a terminal's Ctrl-C reaches the sweep, which stops it
            p = subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=log,
                                 stderr=subprocess.STDOUT, start_new_session=True)
        self.procs.append((p, (r, cmd, time.monotonic())))

    def poll(self):
        """[(run, ok, exit status)] of the runs that ended (sealed when ok)."""
        try:
            self.procs[0][0].wait(timeout=0.05)  # poll the running runs
        except subprocess.TimeoutExpired:
            pass
        done, still = [], []
        for p, job in self.procs:
            if p.poll() is None:
                still.append((p, job))
                continue
            r, cmd, t0 = job
            rdir = self.out / r["dir"]
            ok = p.returncode == 0 and all((rdir / f).is_file() for f in FILES)
            if ok:
                try:
                    seal(rdir, r, cmd, time.monotonic() - t0)
                except BaseException:
                    self.procs = still + [q for q in self.procs if q[0] is not p and
                                          q not in still]
                    raise
            done.append((r, ok, p.returncode))
        self.procs = still
        return done

    def stop(self):
        _stop(self.procs)
        n = len(self.procs)
        self.procs = []
        return n


class Refused(Exception):
    """A Dask worker refused a run (another covtrain or inputs)."""

    def __init__(self, kind, why):
        super().__init__(why)
        self.kind = kind


ADDRESS_RE = re.compile(r"(tcp|tls)://(\[[^\]]+\]|[^:/\s]+):(\d+)/?")


def scheduler_address(spec):
    """The scheduler's address of --dask ADDRESS (tcp://HOST:PORT) or of a
    scheduler file (dask scheduler --scheduler-file), checked to answer (a
    TCP connection), else BadInput."""
    addr = spec
    if os.path.isfile(spec):
        try:
            addr = json.loads(Path(spec).read_text())["address"]
        except (OSError, ValueError, KeyError, TypeError) as e:
            raise BadInput(f"--dask {spec}: not a Dask scheduler file ({e})") from None
    m = ADDRESS_RE.fullmatch(str(addr))
    if not m:
        raise BadInput(f"--dask {spec}: neither a scheduler address (tcp://HOST:PORT) nor a "
                       "scheduler file")
    host, port = m.group(2).strip("[]"), int(m.group(3))
    try:
        socket.create_connection((host, port), timeout=10).close()
    except OSError as e:
        raise BadInput(f"--dask {spec}: cannot reach the Dask scheduler at {addr} "
                       f"({e.strerror or e})") from None
    return addr


class Dask:
    """The runs on a Dask cluster: each worker runs covtrain in a scratch
    folder (covtools.remote) and sends the files back; only this process
    writes into OUT."""

    def __init__(self, address, covtrain, out, plan_inputs, a):
        try:
            import cloudpickle
            from distributed import Client
        except ImportError as e:
            raise BadInput(f"--dask needs dask.distributed (tools/requirements.txt): {e}") \
                from None
        from . import remote
        cloudpickle.register_pickle_by_value(remote)  # the workers need no covtools
        self.remote = remote
        self.address, self.out = address, out
        where = scheduler_address(address)
        try:
            self.client = Client(where, timeout="20s", set_as_default=False)
        except (OSError, ValueError, TimeoutError) as e:
            raise BadInput(f"--dask {address}: cannot connect to the Dask scheduler at {where} "
                           f"({type(e).__name__}: {e})") from None
        self.token = f"{socket.gethostname()}-{os.getpid()}-{time.time_ns()}"
        self.jobs = a.jobs
        self.futures = {}
        spec = {"path": a.worker_covtrain, "prefix": a.worker_prefix,
                "default": str(covtrain), "sha256": plan_inputs["covtrain"]["sha256"]}
        self.base = {"covtrain": spec, "files": plan_inputs["files"],
                     "allow_changed": a.allow_changed, "cwd": os.getcwd(), "token": self.token}
        self.covtrain = covtrain

    def workers(self):
        return len(self.client.scheduler_info().get("workers", {}))

    def room(self):
        return (self.jobs or 1 << 30) - len(self.futures)

    def running(self):
        return len(self.futures)

    def start(self, r):
        job = dict(self.base, config=r["config"], seed=r["seed"], overrides=r["overrides"],
                   cwd_needed=any(o.split("=", 1)[0] in ("world.field", "change.field")
                                  and not os.path.isabs(o.split("=", 1)[1])
                                  for o in r["overrides"]))
        f = self.client.submit(self.remote.run, job, pure=False,
                               key=f"covsweep-{r['dir']}-{self.token}")
        self.futures[f] = r

    def poll(self):
        from distributed import wait
        try:
            with self.client.as_current():
                done = wait(list(self.futures), timeout=0.2, return_when="FIRST_COMPLETED").done
        except TimeoutError:
            return []
        out = []
        for f in done:
            r = self.futures.pop(f)
            try:
                res = f.result()
            except Exception as e:  # the worker died (KilledWorker) or the task failed
                rdir = self.out / r["dir"]
                rdir.mkdir(parents=True, exist_ok=True)
                (rdir / "covtrain.out").write_text(f"covsweep: the Dask task failed: "
                                                   f"{type(e).__name__}: {e}\n")
                out.append((r, False, None))
                continue
            if "refused" in res:
                raise Refused(res["refused"], res["why"])
            out.append((r, self.keep(r, res), res["rc"]))
        return out

    def keep(self, r, res):
        """Writes a run's files into OUT (the summary's log and checkpoint
        lines naming where they are, as a local covtrain writes them) and
        seals it; False for a failed run (its output kept)."""
        rdir = self.out / r["dir"]
        if rdir.exists() or rdir.is_symlink():  # not ours: keep it aside
            move_aside(self.out, rdir, _stamp())
        rdir.mkdir(parents=True)
        (rdir / "covtrain.out").write_bytes(res["output"])
        ok = res["rc"] == 0 and all(f in res["files"] for f in FILES)
        if not ok:
            return False
        here = str(self.out / r["dir"])
        files = dict(res["files"])
        text = files["summary.txt"].decode()
        lines = text.split("\n")
        for i, line in enumerate(lines):
            for key, name in (("log", "log.lcm"), ("checkpoint", "theta.ckpt")):
                if line == f"{key}: {res['out']}/{name}":
                    lines[i] = f"{key}: {here}/{name}"
        files["summary.txt"] = "\n".join(lines).encode()
        for name, data in files.items():
            tmp = rdir / f".{name}.{os.getpid()}.tmp"
            with open(tmp, "wb") as f:
                f.write(data)
                f.flush()
                os.fsync(f.fileno())
            os.replace(tmp, rdir / name)
        seal(rdir, r, command(self.covtrain, r, self.out), res["wall_s"],
             {"ran_on": {"dask": self.address, "worker": res.get("worker"),
                         "host": res["host"], "command": res["command"], "cwd": res["cwd"]}})
        return True

    def stop(self):
        n = len(self.futures)
        try:
            self.client.cancel(list(self.futures))
            self.client.run(self.remote.stop, self.token)
        except Exception:  # the cluster is gone: nothing left to stop
            pass
        self.futures = {}
        return n

    def close(self):
        try:
            self.client.close()
        except Exception:
            pass


def _stamp():
    return datetime.datetime.now(datetime.timezone.utc).strftime("%Y%m%dT%H%M%S.%fZ")


def draw_figure(out):
    """OUT/sweep.png: covplot of the sweep (a curve per configuration,
    rolling median of 10 episodes, steps/optimal beside); a warning, not a
    failure, when it cannot be drawn."""
    from . import errors, plot
    target = out / FIGURE
    import contextlib
    import io
    err = io.StringIO()
    with contextlib.redirect_stderr(err):
        rc = plot.main([str(out), "-o", str(target), "--smooth", "10", "--beside-ratio",
                        "--size", "1400x620"])
    errors.PROG = PROG
    if rc != 0:
        msg = " ".join(err.getvalue().split())
        print(f"{PROG}: warning: the sweep's figure was not drawn: {msg}", file=sys.stderr)
        return None
    return target


@cli(PROG)
def main(argv=None):
    a = parse(sys.argv[1:] if argv is None else argv)
    jobs = a.jobs if a.jobs is not None else (None if a.dask else os.cpu_count() or 1)
    if jobs is not None and jobs < 1:
        raise BadInput(f"--jobs {jobs}: must be >= 1")
    if (a.worker_covtrain or a.worker_prefix) and not a.dask:
        raise BadInput("--worker-covtrain and --worker-prefix go with --dask")
    if a.worker_covtrain and a.worker_prefix:
        raise BadInput("give --worker-covtrain or --worker-prefix, not both")
    a.jobs = jobs
    covtrain = find_covtrain(a.covtrain)
    plan = make_plan(a)
    out = Path(a.out)
    grid = [parse_kv(s, "grid", True) for s in a.grid]
    backend = Dask(a.dask, covtrain, out, inputs(plan, covtrain), a) if a.dask else None
    try:
        claim(out, plan, covtrain, a.allow_changed, grid)
        return _sweep(a, out, plan, covtrain, backend or Local(covtrain, out, jobs))
    finally:
        if backend is not None:
            backend.close()


def _sweep(a, out, plan, covtrain, backend):
    stamp = _stamp()
    todo, moved = [], []
    for r in plan:
        rdir = out / r["dir"]
        if complete(rdir) is not None:
            continue
        if rdir.exists() or rdir.is_symlink():
            moved.append(move_aside(out, rdir, stamp))
        todo.append(r)
    done0 = len(plan) - len(todo)
    where = (f"on the Dask cluster {a.dask} ({backend.workers()} workers now)"
             if isinstance(backend, Dask) else
             f"{min(a.jobs, max(1, len(todo)))} at a time")
    print(f"{PROG}: {len(plan)} runs in {out} ({done0} complete, {len(todo)} to run, {where})"
          + (f"; {len(moved)} partial run(s) moved to {out / PARTIAL / stamp}" if moved else ""),
          file=sys.stderr, flush=True)

    # Ctrl-C and SIGTERM only set a flag, which the loop reads: no exception
    # can come between starting a covtrain and recording it
    stop = {}

    def on_signal(signum, frame):
        stop["sig"] = signum
    old = {}
    if threading.current_thread() is threading.main_thread():
        for s in (signal.SIGINT, signal.SIGTERM):
            old[s] = signal.signal(s, on_signal)
    bar = Bar(len(plan), done0)
    failed = []
    queue = list(todo)
    interrupted = False
    try:
        while queue or backend.running():
            if stop:
                break
            while queue and backend.room() > 0 and not stop:
                backend.start(queue.pop(0))
            for r, ok, rc in backend.poll():
                if not ok:
                    failed.append((r, rc))
                bar.update(backend.running(), ok)
        interrupted = bool(stop)
        if interrupted:
            n = backend.stop()
    except KeyboardInterrupt:  # not the main thread: no handler of ours
        interrupted = True
        n = backend.stop()
    except Refused as e:
        n = backend.stop()
        bar.close()
        raise BadInput(f"{e}: {n} run(s) stopped; "
                       + ("resuming would mix results; give --allow-changed to run anyway"
                          if e.kind == "changed" else
                          "give --worker-covtrain PATH or --worker-prefix PREFIX (or set "
                          "$COV_WORKER_COVTRAIN / $COV_WORKER_PREFIX on the workers)")) from None
    except BaseException as e:
        # any other failure (a full disk, ...): no covtrain keeps running
        # in its own session after the sweep is gone
        n = backend.stop()
        print(f"{PROG}: stopped on {type(e).__name__}: {e}: {n} running run(s) "
              "stopped (moved aside as partial on the next start)", file=sys.stderr)
        if isinstance(e, OSError):
            return 1
        raise
    finally:
        bar.close()
        for s, h in old.items():
            signal.signal(s, h)
    if interrupted:
        print(f"{PROG}: interrupted: {n} running run(s) stopped (moved aside as "
              "partial on the next start); the same command continues", file=sys.stderr)
        return 130
    table = summary_table(out, plan)
    safeio.write_text(out / SUMMARY_MD, table, force=True)
    sys.stdout.write(table)
    if not a.no_figure and any(complete(out / r["dir"]) is not None for r in plan):
        fig = draw_figure(out)
        if fig is not None:
            print(f"{PROG}: the sweep's figure: {fig}", file=sys.stderr)
    for r, rc in failed:
        print(f"{PROG}: {r['dir']} failed (exit {rc}): see {out / r['dir'] / 'covtrain.out'}",
              file=sys.stderr)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())

"""What a Dask worker does for `covsweep --dask`: one covtrain run in a
scratch folder of its own, its files sent back to the sweep, which alone
writes into OUT (so a run cut off on a worker never leaves a half-written
folder in OUT, and OUT need not be on a file system the workers share).

Standard library only: covsweep ships these functions to the workers by
value (cloudpickle), so a worker needs Python with dask.distributed, the
covtrain binary and the experiment and field files, not these tools.

Before a run the worker checks that its covtrain and every input file are
the ones the sweep was planned with (their SHA-256, from sweep.json): a
worker with another build, or an edited experiment file, refuses instead of
mixing two versions into one sweep.
"""

import hashlib
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time
import types

FILES = ("log.lcm", "summary.txt", "theta.ckpt")
ENV_COVTRAIN = "COV_WORKER_COVTRAIN"
ENV_PREFIX = "COV_WORKER_PREFIX"

_sha_cache = {}        # (path, size, mtime_ns) -> sha256
REGISTRY = "_covsweep_running"


def _registry():
    """The worker process's running covtrains {sweep token: {Popen}} and its
    lock: kept in sys.modules, as these functions arrive by value with every
    task and so have no module of their own to keep them in."""
    reg = sys.modules.get(REGISTRY)
    if reg is None:
        new = types.ModuleType(REGISTRY)
        new.lock, new.running = threading.Lock(), {}
        reg = sys.modules.setdefault(REGISTRY, new)
    return reg


def sha256(path):
    st = os.stat(path)
    key = (str(path), st.st_size, st.st_mtime_ns)
    if key not in _sha_cache:
        h = hashlib.sha256()
        with open(path, "rb") as f:
            for b in iter(lambda: f.read(1 << 20), b""):
                h.update(b)
        _sha_cache[key] = h.hexdigest()
    return _sha_cache[key]


def find_covtrain(spec):
    """The worker's covtrain: spec's "path" or "prefix" (PREFIX/bin/covtrain,
    an installed tree) as covsweep was told (--worker-covtrain,
    --worker-prefix), else the worker's $COV_WORKER_COVTRAIN or
    $COV_WORKER_PREFIX, else the sweep's own covtrain path."""
    if spec.get("path"):
        return spec["path"], "--worker-covtrain"
    if spec.get("prefix"):
        return os.path.join(spec["prefix"], "bin", "covtrain"), "--worker-prefix"
    if os.environ.get(ENV_COVTRAIN):
        return os.environ[ENV_COVTRAIN], f"${ENV_COVTRAIN}"
    if os.environ.get(ENV_PREFIX):
        return os.path.join(os.environ[ENV_PREFIX], "bin", "covtrain"), f"${ENV_PREFIX}"
    return spec["default"], "the sweep's covtrain path"


def check(job):
    """None when this worker may run the job, else why not (one line)."""
    host = socket.gethostname()
    path, how = find_covtrain(job["covtrain"])
    if not (os.path.isfile(path) and os.access(path, os.X_OK)):
        return "missing", f"worker on {host}: no covtrain at {path} ({how})"
    if sha256(path) != job["covtrain"]["sha256"] and not job["allow_changed"]:
        return "changed", (f"worker on {host}: its covtrain {path} ({how}) is not the binary "
                           f"the sweep was planned with (SHA-256 {sha256(path)[:12]}..., the "
                           f"plan's {job['covtrain']['sha256'][:12]}...)")
    for f, h in job["files"].items():
        if not os.path.isfile(f):
            return "missing", f"worker on {host}: no {f} (the experiment and field files must " \
                              "be at the same paths on every worker)"
        if sha256(f) != h and not job["allow_changed"]:
            return "changed", f"worker on {host}: {f} differs from the sweep's (contents changed)"
    if job["cwd_needed"] and not os.path.isdir(job["cwd"]):
        return "missing", (f"worker on {host}: no folder {job['cwd']} (the sweep's working "
                           "directory, which relative paths in --set are read from)")
    return None


def run(job):
    """Runs one covtrain; returns its exit status, output, files and times."""
    refused = check(job)
    if refused is not None:
        return {"refused": refused[0], "why": refused[1], "host": socket.gethostname()}
    covtrain, _ = find_covtrain(job["covtrain"])
    scratch = tempfile.mkdtemp(prefix="covsweep-")
    out = os.path.join(scratch, "run")
    cmd = [covtrain, job["config"], "--out", out, "--seed", str(job["seed"]), "--quiet"]
    for o in job["overrides"]:
        cmd += ["--set", o]
    cwd = job["cwd"] if os.path.isdir(job["cwd"]) else scratch
    t0 = time.monotonic()
    try:
        os.mkdir(out)
        with open(os.path.join(scratch, "covtrain.out"), "wb") as log:
            p = subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=log,
                                 stderr=subprocess.STDOUT, cwd=cwd, start_new_session=True)
            reg = _registry()
            with reg.lock:
                reg.running.setdefault(job["token"], set()).add(p)
            try:
                rc = p.wait()
            finally:
                with reg.lock:
                    reg.running.get(job["token"], set()).discard(p)
        wall = time.monotonic() - t0
        with open(os.path.join(scratch, "covtrain.out"), "rb") as f:
            output = f.read()
        files = {}
        if rc == 0:
            for name in FILES:
                fp = os.path.join(out, name)
                if os.path.isfile(fp):
                    with open(fp, "rb") as f:
                        files[name] = f.read()
        return {"rc": rc, "output": output, "files": files, "wall_s": wall, "out": out,
                "command": cmd, "host": socket.gethostname(), "cwd": cwd, "worker": _worker()}
    finally:
        shutil.rmtree(scratch, ignore_errors=True)


def _worker():
    """This Dask worker's address (for the run's manifest)."""
    try:
        from distributed import get_worker
        return get_worker().address
    except Exception:  # not inside a worker
        return None


def stop(token):
    """Stops this worker's covtrains of one sweep (SIGINT, SIGKILL after
    5 s): the sweep was interrupted."""
    reg = _registry()
    with reg.lock:
        procs = list(reg.running.get(token, ()))
    for p in procs:
        if p.poll() is None:
            p.send_signal(signal.SIGINT)
    deadline = time.monotonic() + 5
    for p in procs:
        try:
            p.wait(timeout=max(0.0, deadline - time.monotonic()))
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait()
    return len(procs)

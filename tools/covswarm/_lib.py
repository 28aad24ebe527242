"""ctypes binding of libcovswarm_c.so (host/capi/include/cov/capi.h).

The library is found as $COVSWARM_LIB (a file), else
$COV_BUILD_DIR/lib/libcovswarm_c.so, else in an installed prefix
(cmake --install BUILD --prefix PREFIX): $COV_PREFIX/lib/libcovswarm_c.so,
else <repo>/build/lib/libcovswarm_c.so (the build of scripts/setup.sh) if
it is there, else the prefix whose bin/ holds the covtrain on $PATH. Every
function of the C API is declared here with its argument types, so a wrong
call is a Python TypeError, never a crash. The classes World and Agent own their C handles: close() frees a
handle (once; a second close does nothing) and a finalizer frees it when the
object is collected. A World can be copied (copy.deepcopy) and pickled: the
copy opens its own C world from the same configuration file and overrides
and checks that it is the same configuration (same keys after every
override, same fields, footprints and camera). An Agent cannot (save a
checkpoint instead): copying its handle would free it twice.
"""

import ctypes as C
import os
import shutil
import weakref
from pathlib import Path

import numpy as np

ABI = 2
ERR_LEN = 4096
REPO = Path(__file__).resolve().parents[2]


class CovError(Exception):
    """A failed operation of the C core (its message names the file)."""


class ConfigError(CovError, ValueError):
    """Bad input: a configuration, override or checkpoint the C readers
    refused. The message is the C programs' (file, line, key)."""


LIB_NAME = "libcovswarm_c.so"


def prefix_library(prefix):
    """libcovswarm_c.so in an installed prefix: PREFIX/lib, lib64 or a
    multiarch lib/<triplet> (GNUInstallDirs' CMAKE_INSTALL_LIBDIR)."""
    prefix = Path(prefix)
    for d in ("lib", "lib64"):
        if (prefix / d / LIB_NAME).is_file():
            return prefix / d / LIB_NAME
    found = sorted(prefix.glob(f"lib/*/{LIB_NAME}"))
    return found[0] if found else prefix / "lib" / LIB_NAME


def path_prefix():
    """The installed prefix of the covtrain on $PATH (PREFIX/bin/covtrain
    beside PREFIX/lib/libcovswarm_c.so), else None."""
    exe = shutil.which("covtrain")
    if not exe:
        return None
    prefix = Path(exe).resolve().parent.parent
    return prefix if prefix_library(prefix).is_file() else None


def library_path():
    p = os.environ.get("COVSWARM_LIB")
    if p:
        return Path(p)
    if os.environ.get("COV_BUILD_DIR") is None:
        if os.environ.get("COV_PREFIX"):
            return prefix_library(os.environ["COV_PREFIX"])
        own = REPO / "build" / "lib" / LIB_NAME
        if not own.is_file() and path_prefix() is not None:
            return prefix_library(path_prefix())
    build = Path(os.environ.get("COV_BUILD_DIR", REPO / "build"))
    return build / "lib" / "libcovswarm_c.so"


class Info(C.Structure):
    _fields_ = [("size", C.c_uint32)] + [
        (k, C.c_int32) for k in ("nx", "ny", "nz", "drones", "max_steps", "episodes",
                                 "change_episode", "phases", "reward", "method", "eval_every",
                                 "eval_starts", "eval_max_steps")
    ] + [("foi_cells", C.c_int32 * 2), ("joint_count", C.c_int32), ("oracle", C.c_int32),
         ("seed", C.c_uint64), ("eval_seed", C.c_uint64), ("fov_deg", C.c_double * 2)] + [
        (k, C.c_double) for k in ("gamma", "alpha", "eps_max", "eps_min", "eps_decay",
                                  "shaping")
    ] + [("name", C.c_char * 64), ("field_name", (C.c_char * 64) * 2),
         ("path", C.c_char * 1024), ("field_path", (C.c_char * 1024) * 2)]


class CkptInfo(C.Structure):
    _fields_ = [("size", C.c_uint32)] + [
        (k, C.c_int32) for k in ("n", "nx", "ny", "nz", "theta_len", "episodes_done")
    ] + [("lp_solves", C.c_uint32), ("steps", C.c_uint64), ("seed", C.c_uint64),
         ("shared", C.c_uint64 * 2), ("starts", C.c_uint64 * 2)]


Rng = C.c_uint64 * 2
_u8p = C.POINTER(C.c_uint8)
_i32p = C.POINTER(C.c_int32)
_f64p = C.POINTER(C.c_double)
_u64p = C.POINTER(C.c_uint64)
_env = C.c_void_p
_agent = C.c_void_p
_err = C.c_char_p

_SIGS = {
    "covpy_abi": (C.c_int, []),
    "covpy_version": (C.c_char_p, []),
    "covpy_real_size": (C.c_int, []),
    "covpy_maxima": (None, [_i32p]),
    "covpy_info_size": (C.c_size_t, []),
    "covpy_ckpt_info_size": (C.c_size_t, []),
    "covpy_rng_seed": (None, [_u64p, C.c_uint64, C.c_uint64]),
    "covpy_rng_next": (C.c_uint32, [_u64p]),
    "covpy_rng_below": (C.c_uint32, [_u64p, C.c_uint32]),
    "covpy_rng_uniform": (C.c_double, [_u64p]),
    "covpy_env_open": (_env, [C.c_char_p, C.c_int, C.POINTER(C.c_char_p), C.c_int, _err,
                              C.c_size_t, C.POINTER(C.c_int)]),
    "covpy_env_close": (None, [_env]),
    "covpy_env_info": (None, [_env, C.POINTER(Info)]),
    "covpy_env_ini": (C.c_int, [_env, C.c_char_p, C.c_size_t]),
    "covpy_env_field": (None, [_env, C.c_int, _u8p]),
    "covpy_env_half": (None, [_env, C.c_int, _i32p]),
    "covpy_phase_at": (C.c_int, [_env, C.c_int]),
    "covpy_starts_after": (None, [_env, C.c_uint64, C.c_int, _u64p]),
    "covpy_reset": (C.c_int, [_env, C.c_int, _u64p, _u8p]),
    "covpy_step": (C.c_int, [_env, C.c_int, _u8p, C.c_int, C.c_int, _u8p, _f64p, _i32p, _err,
                             C.c_size_t]),
    "covpy_look": (C.c_int, [_env, C.c_int, _u8p, _i32p]),
    "covpy_footprint": (C.c_int, [_env, C.c_int, _u8p, _u8p]),
    "covpy_optimal": (C.c_int, [_env, C.c_int, _u8p]),
    "covpy_optimal_is_bound": (C.c_int, [_env, C.c_int]),
    "covpy_optimal_exact": (C.c_int, [_env, C.c_int, _u8p]),
    "covpy_agent_open": (_agent, [_env, C.c_int, _err, C.c_size_t]),
    "covpy_agent_close": (None, [_agent]),
    "covpy_agent_load": (C.c_int, [_agent, C.c_char_p, C.c_int, C.POINTER(CkptInfo), _err,
                                   C.c_size_t, C.POINTER(C.c_int)]),
    "covpy_agent_save": (C.c_int, [_agent, C.c_char_p, C.c_int, _u64p, C.c_uint64, _err,
                                   C.c_size_t]),
    "covpy_agent_theta_len": (C.c_int, [_agent]),
    "covpy_agent_theta": (None, [_agent, C.c_int, _f64p]),
    "covpy_agent_q": (C.c_int, [_agent, C.c_int, _u8p, _f64p]),
    "covpy_agent_epsilon": (C.c_double, [_agent]),
    "covpy_agent_learning": (None, [_agent, _u64p]),
    "covpy_agent_decide": (C.c_int, [_agent, _u8p, C.c_double, _u64p, _i32p]),
    "covpy_agent_learn": (C.c_int, [_agent, _u8p, C.c_int, _f64p, _u8p, C.c_int, _f64p, _err,
                                    C.c_size_t]),
    "covpy_agent_end_episode": (None, [_agent]),
    "covpy_agent_see": (C.c_int, [_agent, C.c_int, _u8p]),
    "covpy_agent_hold": (C.c_int, [_agent, _u8p, C.c_int]),
}

# Appended to the C API (host/capi's block "Additions for the Python
# environment"): checked by covpy_ext(), not by the ABI number above.
EXT = 1
_SIGS_EXT = {
    "covpy_ext": (C.c_int, []),
    "covpy_action_mask": (C.c_int, [_env, C.c_int, _u8p, _u8p]),
    "covpy_drone_footprint": (C.c_int, [_env, C.c_int, _u8p, C.c_int, _u8p]),
}

_lib = None


def lib():
    """The loaded library (loaded once), its ABI and struct sizes checked."""
    global _lib
    if _lib is not None:
        return _lib
    path = library_path()
    if not path.is_file():
        raise CovError(f"{path}: no libcovswarm_c.so: build it first (cmake --build build "
                       f"--target covswarm_c), or point COV_BUILD_DIR at the build folder, "
                       f"COV_PREFIX at an installed prefix (cmake --install BUILD --prefix "
                       f"PREFIX) or COVSWARM_LIB at the library")
    L = C.CDLL(str(path))
    for name, (res, args) in _SIGS.items():
        f = getattr(L, name)
        f.restype = res
        f.argtypes = args
    for name, (res, args) in _SIGS_EXT.items():
        f = getattr(L, name, None)
        if f is None:
            raise CovError(f"{path}: no {name} (a library older than this package): rebuild "
                           f"it from the same tree (cmake --build build --target covswarm_c)")
        f.restype = res
        f.argtypes = args
    if L.covpy_ext() < EXT:
        raise CovError(f"{path}: C API additions version {L.covpy_ext()}, this package needs "
                       f"{EXT}: rebuild the library from the same tree")
    if L.covpy_abi() != ABI:
        raise CovError(f"{path}: C API version {L.covpy_abi()}, this package speaks {ABI}: "
                       f"rebuild the library from the same tree")
    if L.covpy_info_size() != C.sizeof(Info) or L.covpy_ckpt_info_size() != C.sizeof(CkptInfo):
        raise CovError(f"{path}: struct layouts differ from this package's: rebuild")
    _lib = L
    return L


def _u8(a):
    return a.ctypes.data_as(_u8p)


def _f64(a):
    return a.ctypes.data_as(_f64p)


def _i32(a):
    return a.ctypes.data_as(_i32p)


def rng_seed(seed, stream):
    r = Rng()
    lib().covpy_rng_seed(r, C.c_uint64(seed), C.c_uint64(stream))
    return r


def maxima():
    out = (C.c_int32 * 5)()
    lib().covpy_maxima(out)
    return dict(zip(("x", "y", "z", "drones", "theta"), list(out)))


def real_dtype():
    return np.float32 if lib().covpy_real_size() == 4 else np.float64


PATH_KEYS = ("world.field", "change.field")


def _absolute_paths(overrides):
    """The overrides with a relative field path made absolute (the C reader
    reads it relative to the working directory)."""
    out = []
    for o in overrides:
        k, eq, v = o.partition("=")
        if eq and k.strip() in PATH_KEYS and v.strip() and not os.path.isabs(v.strip()):
            o = f"{k}={os.path.abspath(v.strip())}"
        out.append(o)
    return out


def _reopen(args, fingerprint):
    """A World opened again from (path, overrides, oracle), refused unless
    it is the configuration the original had (fingerprint)."""
    path, overrides, oracle = args
    try:
        w = World(path, overrides, oracle=oracle)
    except CovError as e:
        raise ConfigError(f"{path}: cannot open the copy's world again: {e}") from None
    have = w.fingerprint()
    if have != fingerprint:
        what = "its fields or footprints" if have[0] == fingerprint[0] else "its keys"
        w.close()
        raise ConfigError(f"{path}: the configuration changed since the world was copied "
                          f"({what} differ): the copy would not continue as the original; "
                          "copy it from a world opened now")
    return w


class World:
    """The worlds (one per phase) of an experiment file, as the C programs
    load it: path and overrides ("section.key=value") through the C
    configuration reader."""

    def __init__(self, path, overrides=(), oracle=False):
        L = lib()
        overrides = [str(o) for o in overrides]
        # what a copy re-opens: the file and the overrides' field paths made
        # absolute now (the C reader takes them relative to the working
        # directory, which may differ where the copy is made)
        self._open_args = (os.path.abspath(str(path)), tuple(_absolute_paths(overrides)),
                           bool(oracle))
        over = [o.encode() for o in overrides]
        arr = (C.c_char_p * max(1, len(over)))(*over)
        err = C.create_string_buffer(ERR_LEN)
        bad = C.c_int(0)
        self._h = L.covpy_env_open(str(path).encode(), len(over), arr, int(bool(oracle)), err,
                                   ERR_LEN, C.byref(bad))
        if not self._h:
            msg = err.value.decode(errors="replace")
            raise (ConfigError if bad.value else CovError)(msg)
        self._free = weakref.finalize(self, L.covpy_env_close, self._h)
        info = Info()
        L.covpy_env_info(self._h, C.byref(info))
        self.info = info
        self.nx, self.ny, self.nz, self.n = info.nx, info.ny, info.nz, info.drones
        self.max_steps = info.max_steps
        self.phases = info.phases
        self.change_episode = info.change_episode
        self.joint_count = info.joint_count
        self.oracle = bool(info.oracle)
        self.name = info.name.decode()
        self._buf = np.zeros(3 * self.n, np.uint8)
        self._next = np.zeros(3 * self.n, np.uint8)
        self._r = np.zeros(self.n, np.float64)
        self._flags = np.zeros(2, np.int32)
        self._err = C.create_string_buffer(ERR_LEN)

    def close(self):
        """Frees the C world (once: a second close does nothing). The
        World's functions then raise CovError."""
        free = getattr(self, "_free", None)
        self._h = None
        if free is not None:
            free()

    @property
    def closed(self):
        return not getattr(self, "_h", None)

    @property
    def handle(self):
        if not getattr(self, "_h", None):
            raise CovError("the world is closed")
        return self._h

    # ---- copies: a new C world from the same files, checked equal ----
    def fingerprint(self):
        """What makes two worlds the same configuration: the INI text after
        every override without its paths (the comment and the field lines),
        and each phase's field cells, footprint half-widths and camera."""
        lines = [ln for ln in self.ini().splitlines()
                 if not ln.startswith("#") and not ln.replace(" ", "").startswith("field=")]
        phases = [(self.field(p).tobytes(), self.half(p).tolist(), self.fov_deg(p))
                  for p in range(self.phases)]
        return "\n".join(lines), phases

    def __reduce__(self):
        self.handle  # noqa: B018  (a closed world is not copied)
        return _reopen, (self._open_args, self.fingerprint())

    def __deepcopy__(self, memo):
        return _reopen(self._open_args, self.fingerprint())

    def ini(self):
        """The configuration after every override, as INI text (what the
        run message of a C run records)."""
        n = lib().covpy_env_ini(self.handle, None, 0)
        buf = C.create_string_buffer(n + 1)
        lib().covpy_env_ini(self.handle, buf, n + 1)
        return buf.value.decode()

    def field(self, phase=0):
        cell = np.zeros(self.nx * self.ny, np.uint8)
        lib().covpy_env_field(self.handle, phase, _u8(cell))
        return cell.reshape(self.nx, self.ny)

    def half(self, phase=0):
        h = np.zeros(self.nz, np.int32)
        lib().covpy_env_half(self.handle, phase, _i32(h))
        return h

    def fov_deg(self, phase=0):
        return float(self.info.fov_deg[phase])

    def field_name(self, phase=0):
        return self.info.field_name[phase].value.decode()

    def phase_at(self, episode):
        return int(lib().covpy_phase_at(self.handle, int(episode)))

    def starts_after(self, seed, episodes):
        r = Rng()
        lib().covpy_starts_after(self.handle, C.c_uint64(seed), int(episodes), r)
        return r

    def _state_in(self, state):
        s = np.ascontiguousarray(state, dtype=np.int64).reshape(-1)
        if s.size != 3 * self.n:
            raise ValueError(f"a state of {self.n} drones has {3 * self.n} coordinates, "
                             f"got {s.size}")
        if (s < 0).any() or (s > 255).any():
            raise ValueError(f"coordinates outside 0 .. 255: {s.tolist()}")
        self._buf[:] = s
        return self._buf

    def reset(self, phase, rng):
        """A start drawn from rng (a Rng, updated) in phase's world:
        (state (n, 3), redraws)."""
        out = np.zeros(3 * self.n, np.uint8)
        k = lib().covpy_reset(self.handle, phase, rng, _u8(out))
        if k < 0:
            raise CovError(f"{self.info.path.decode()}: every start is already a success "
                           f"state: nothing to learn")
        return out.reshape(self.n, 3).astype(np.int64), k

    def step(self, phase, state, joint, t):
        """(next state (n, 3), rewards (n,), success, truncated)."""
        s = self._state_in(state)
        rc = lib().covpy_step(self.handle, phase, _u8(s), int(joint), int(t), _u8(self._next),
                              _f64(self._r), _i32(self._flags), self._err, ERR_LEN)
        if rc:
            raise ValueError(self._err.value.decode())
        return (self._next.reshape(self.n, 3).astype(np.int64), self._r.copy(),
                bool(self._flags[0]), bool(self._flags[1]))

    def look(self, phase, state):
        """(coverage, overlap, success) of a state."""
        out = np.zeros(3, np.int32)
        if lib().covpy_look(self.handle, phase, _u8(self._state_in(state)), _i32(out)):
            raise ValueError(f"invalid state {np.asarray(state).tolist()}")
        return int(out[0]), int(out[1]), bool(out[2])

    def footprint(self, phase, state):
        """How many cameras see each ground cell, (nx, ny) uint8."""
        out = np.zeros(self.nx * self.ny, np.uint8)
        if lib().covpy_footprint(self.handle, phase, _u8(self._state_in(state)), _u8(out)):
            raise ValueError(f"invalid state {np.asarray(state).tolist()}")
        return out.reshape(self.nx, self.ny)

    def optimal(self, phase, state):
        """The minimum number of steps to a success state: exact, or an
        admissible lower bound where optimal_exact says so; None without
        oracles."""
        k = lib().covpy_optimal(self.handle, phase, _u8(self._state_in(state)))
        return None if k < 0 else int(k)

    def optimal_is_bound(self, phase):
        """True if the oracle of phase may give lower bounds (a search per
        start or the bound, not a table)."""
        return bool(lib().covpy_optimal_is_bound(self.handle, phase))

    def optimal_exact(self, phase, state):
        """True if optimal(phase, state) is exact, False if it is an
        admissible lower bound; None without oracles or when unknown."""
        k = lib().covpy_optimal_exact(self.handle, phase, _u8(self._state_in(state)))
        return None if k < 0 else bool(k)

    def action_mask(self, phase, state):
        """(mask (n, 6) int8, stuck): the C core's action mask of every
        drone in state (covpy_action_mask: 1 where the move changes the
        drone's cell for some moves of the drones before it, 0 where it
        stays whatever they do) and the number of drones with no move left."""
        out = np.zeros(6 * self.n, np.uint8)
        k = lib().covpy_action_mask(self.handle, phase, _u8(self._state_in(state)), _u8(out))
        if k < 0:
            raise ValueError(f"invalid state {np.asarray(state).tolist()}")
        return out.reshape(self.n, 6).astype(np.int8), int(k)

    def drone_footprint(self, phase, state, drone):
        """The ground cells drone `drone` sees, (nx, ny) uint8 0/1."""
        out = np.zeros(self.nx * self.ny, np.uint8)
        if lib().covpy_drone_footprint(self.handle, phase, _u8(self._state_in(state)),
                                       int(drone), _u8(out)):
            raise ValueError(f"invalid state {np.asarray(state).tolist()} or drone {drone}")
        return out.reshape(self.nx, self.ny)


class Agent:
    """The C agent core of drone `drone` of a World's configuration (it
    holds every drone's theta, as covtrain's drone 0 does)."""

    def __init__(self, world, drone=0):
        err = C.create_string_buffer(ERR_LEN)
        self.world = world  # keeps the configuration alive
        self._h = lib().covpy_agent_open(world.handle, int(drone), err, ERR_LEN)
        if not self._h:
            raise ConfigError(err.value.decode())
        self._free = weakref.finalize(self, lib().covpy_agent_close, self._h)
        self.n = world.n
        self.joint_count = world.joint_count
        self._err = C.create_string_buffer(ERR_LEN)
        self._out = np.zeros(5, np.int32)

    def close(self):
        """Frees the C agent (once: a second close does nothing)."""
        free = getattr(self, "_free", None)
        self._h = None
        if free is not None:
            free()

    @property
    def handle(self):
        if not getattr(self, "_h", None):
            raise CovError("the agent is closed")
        if self.world.closed:  # the C agent reads its world's configuration
            raise CovError("the agent's world is closed")
        return self._h

    def __reduce__(self):
        raise TypeError("a covswarm.Agent cannot be copied or pickled (two copies would free "
                        "one C agent): save a checkpoint (Agent.save) and load it into a new "
                        "Agent (Agent.load)")

    def __deepcopy__(self, memo):
        self.__reduce__()

    def load(self, path, learn=False):
        """Reads a checkpoint into every copy (the C reader and its checks);
        returns what the checkpoint says besides theta."""
        info = CkptInfo()
        bad = C.c_int(0)
        if lib().covpy_agent_load(self.handle, str(path).encode(), int(bool(learn)), C.byref(info),
                                  self._err, ERR_LEN, C.byref(bad)):
            raise (ConfigError if bad.value else CovError)(self._err.value.decode())
        return {"n": info.n, "nx": info.nx, "ny": info.ny, "nz": info.nz,
                "theta_len": info.theta_len, "episodes_done": info.episodes_done,
                "lp_solves": info.lp_solves, "steps": info.steps, "seed": info.seed,
                "shared": tuple(info.shared), "starts": tuple(info.starts)}

    def save(self, path, episodes_done, starts, seed):
        r = Rng(*starts)
        if lib().covpy_agent_save(self.handle, str(path).encode(), int(episodes_done), r,
                                  C.c_uint64(seed), self._err, ERR_LEN):
            raise CovError(self._err.value.decode())

    @property
    def theta_len(self):
        return int(lib().covpy_agent_theta_len(self.handle))

    def theta(self, j):
        out = np.zeros(self.theta_len, np.float64)
        lib().covpy_agent_theta(self.handle, int(j), _f64(out))
        return out

    def q(self, j, state):
        """Q_j(state, A) for every joint action A (the C core's)."""
        out = np.zeros(self.joint_count, np.float64)
        if lib().covpy_agent_q(self.handle, int(j), _u8(self.world._state_in(state)), _f64(out)):
            raise ValueError(f"drone {j} or state {np.asarray(state).tolist()} invalid")
        return out

    def epsilon(self):
        return float(lib().covpy_agent_epsilon(self.handle))

    def learning(self):
        out = (C.c_uint64 * 6)()
        lib().covpy_agent_learning(self.handle, out)
        return {"steps": out[0], "episodes": out[1], "shared": (out[2], out[3]),
                "lp_solves": out[4], "lp_failures": out[5]}

    def decide(self, state, eps, rng=None):
        """The C agent's joint action (cov_agent_decide) with exploration
        eps, drawing from rng (a Rng, updated; None: the agent's own
        correlation device, as in training): dict joint, explored, used_lp,
        lp_status, ties."""
        s = self.world._state_in(state)
        if lib().covpy_agent_decide(self.handle, _u8(s), float(eps), rng, _i32(self._out)):
            raise ValueError(f"invalid state {np.asarray(state).tolist()}")
        o = self._out
        return {"joint": int(o[0]), "explored": bool(o[1]), "used_lp": bool(o[2]),
                "lp_status": int(o[3]), "ties": int(o[4])}

    def learn(self, state, joint, rewards, next_state, terminal):
        """Algorithm 1's update from the team's rewards; every TD error."""
        s = np.ascontiguousarray(self.world._state_in(state)).copy()
        s2 = self.world._state_in(next_state)
        r = np.ascontiguousarray(rewards, dtype=np.float64)
        delta = np.zeros(self.n, np.float64)
        if lib().covpy_agent_learn(self.handle, _u8(s), int(joint), _f64(r), _u8(s2),
                                   int(bool(terminal)), _f64(delta), self._err, ERR_LEN):
            raise CovError(self._err.value.decode())
        return delta

    def end_episode(self):
        lib().covpy_agent_end_episode(self.handle)

    def hold(self, state, joint):
        """method = improved with improved.unseen: the step (state, joint)
        held with the map of its decision, before see() of the state it led
        to (covtrain's order: hold, see, learn). A no-op otherwise."""
        s = self.world._state_in(state)
        if lib().covpy_agent_hold(self.handle, _u8(s), int(joint)):
            raise ValueError(f"invalid state {np.asarray(state).tolist()} or joint {joint}")

    def see(self, state, phase=0):
        """method = improved (view): the cameras' images of state in the
        world of phase, into the agent's map of the field, as covtrain's
        agents take them: at every state before deciding, and at the state a
        step led to before learning from it."""
        s = self.world._state_in(state)
        if lib().covpy_agent_see(self.handle, int(phase), _u8(s)):
            raise ValueError(f"invalid state {np.asarray(state).tolist()} or phase {phase}")

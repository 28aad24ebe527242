"""covswarm, the PettingZoo environment over the C cores: PettingZoo's own
API test, and runs that equal the C programs' (covtrain) bit for bit."""

import struct
import subprocess
import sys
import zlib

import numpy as np
import pytest

from conftest import BUILD, COVTRAIN, EXPERIMENTS, REPO, covtrain, read_raw

import covswarm
from covswarm import _lib
from covswarm.rng import Pcg32, STREAM_EVAL, STREAM_SHARED, STREAM_STARTS

# the default build makes it (target covswarm_c): a missing one is a failure
assert _lib.library_path().is_file(), f"no {_lib.library_path()} (ninja -C {BUILD} covswarm_c)"

EXP = {p.stem: p for p in sorted(EXPERIMENTS.glob("exp*.ini"))}


def names(env):
    return env.possible_agents


def train_in_python(config, episodes, overrides):
    """Algorithm 1 driven from Python: the environment steps the world, the
    C agent core (drone 0's, holding every theta, as covtrain's) decides and
    learns. Returns per-episode (start, final, steps, success, reward) and
    the agent."""
    env = covswarm.parallel_env(config, overrides=overrides, episodes=episodes)
    ag = covswarm.Agent(env.world)
    out = []
    for _ in range(episodes):
        env.reset()
        total, term = 0.0, False
        while env.agents:
            s = env.positions
            ag.see(s, env.phase)
            d = ag.decide(s, ag.epsilon())
            acts = covswarm.joint_decode(env.n, d["joint"])
            _, r, te, _, _ = env.step({a: acts[i] for i, a in enumerate(names(env))})
            rr = [r[a] for a in names(env)]
            total += sum(rr)
            term = te["drone_0"]
            ag.hold(s, d["joint"])  # covtrain's order: hold, see, learn
            ag.see(env.positions, env.phase)
            ag.learn(s, d["joint"], rr, env.positions, term)
            if not env.agents:
                ag.end_episode()
        out.append((env.start.tolist(), env.positions.tolist(), env.t, term, total))
    return out, ag, env


def log_episodes(log):
    eps, _ = read_raw(log)
    out = []
    for k in sorted(eps):
        m = eps[k]
        start = [[m.start_x[i], m.start_y[i], m.start_z[i]] for i in range(m.n_drones)]
        final = [[m.final_x[i], m.final_y[i], m.final_z[i]] for i in range(m.n_drones)]
        out.append((start, final, m.steps, bool(m.success), m.reward, m.phase))
    return out


@pytest.mark.parametrize("exp", ["exp1-baseline", "exp2-foi"])
@pytest.mark.parametrize("footprint", [False, True])
def test_pettingzoo_parallel_api(exp, footprint):
    from pettingzoo.test import parallel_api_test
    env = covswarm.parallel_env(EXP[exp], footprint=footprint, max_steps=40)
    parallel_api_test(env, num_cycles=300)


def test_pettingzoo_parallel_api_three_drones():
    from pettingzoo.test import parallel_api_test
    parallel_api_test(covswarm.parallel_env(EXP["exp6-three-drones"], max_steps=30),
                      num_cycles=100)


def test_pettingzoo_seed_aec_and_render_tests(monkeypatch):
    import functools
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")  # render_mode "human": no display here
    from pettingzoo.test import api_test, parallel_seed_test, render_test, seed_test
    par = functools.partial(covswarm.parallel_env, EXP["exp2-foi"], max_steps=40)
    parallel_seed_test(par, num_cycles=200)
    aec = functools.partial(covswarm.env, EXP["exp1-baseline"], max_steps=40)
    api_test(aec(), num_cycles=200)
    seed_test(aec, num_cycles=100)
    render_test(lambda render_mode=None: aec(render_mode=render_mode))
    text = covswarm.parallel_env(EXP["exp1-baseline"], render_mode="ansi")
    text.reset(seed=1)
    assert text.render().splitlines()[-1].startswith("episode 0 step 0 phase 0: a=(2,3,2)")


def test_pcg32_equals_the_c_streams():
    L = _lib.lib()
    for seed, stream in [(1, STREAM_STARTS), (7, STREAM_SHARED), (2**63 + 5, STREAM_EVAL)]:
        c = _lib.rng_seed(seed, stream)
        p = Pcg32.seeded(seed, stream)
        assert p.pair() == (c[0], c[1])
        for k in range(300):
            bound = [1, 2, 6, 36, 1296, 7, 2**31 + 3][k % 7]
            assert p.below(bound) == L.covpy_rng_below(c, bound)
            assert p.uniform() == L.covpy_rng_uniform(c)
            assert p.next() == L.covpy_rng_next(c)


@pytest.mark.parametrize("exp,episodes,over", [
    ("exp2-foi", 300, {"change.episode": 150}),                        # the field moves
    ("exp3-fov", 120, {"change.episode": 60, "learning.reward": "shaped",
                       "learning.shaping": 0.5}),                        # FOV change, shaped
    ("exp7-four-drones", 12, {"world.max_steps": 100}),                 # improved, 4 drones
    # (exp6's 3 drones: covtrain's oracle table alone takes 7 s of CPU)
])
def test_python_driven_training_equals_covtrain(tmp_path, exp, episodes, over):
    """Every episode's start, final state, length, success and reward, and
    the final theta, equal covtrain's for the same configuration: the
    environment's starts, steps, rewards, terminations and phase changes
    are the C simulator's (a single different step would change the
    learning and every later episode)."""
    sets = [a for k, v in over.items() for a in ("--set", f"{k}={v}")]
    covtrain(EXP[exp], tmp_path, "--episodes", episodes, *sets)
    ref = log_episodes(tmp_path / "log.lcm")
    assert len(ref) == episodes
    got, ag, env = train_in_python(EXP[exp], episodes, over)
    for k, (g, r) in enumerate(zip(got, ref)):
        assert g[:4] == r[:4], f"episode {k}: python {g[:4]} != covtrain {r[:4]}"
        assert g[4] == pytest.approx(r[4], rel=1e-12, abs=1e-12), f"episode {k} reward"
        assert env.world.phase_at(k) == r[5]
    assert {r[5] for r in ref} == ({0, 1} if "change.episode" in over else {0})
    ck = covswarm.read_checkpoint(tmp_path / "theta.ckpt")
    assert ck.episodes_done == episodes and ck.n == env.n
    for j in range(env.n):
        np.testing.assert_array_equal(ck.theta[j].astype(np.float64), ag.theta(j))
    assert ck.steps == ag.learning()["steps"]
    assert ck.shared == ag.learning()["shared"]


def test_seeded_reset_draws_covtrains_starts(tmp_path):
    """reset(seed=S) and the later resets draw covtrain --seed S's starts,
    whatever the actions (here random ones, episodes cut at 5 steps)."""
    covtrain(EXP["exp2-foi"], tmp_path, "--episodes", 40, "--seed", 11, "--set",
             "change.episode=20")
    ref = [r[0] for r in log_episodes(tmp_path / "log.lcm")]
    env = covswarm.parallel_env(EXP["exp2-foi"], max_steps=5, overrides={"change.episode": 20})
    rnd = np.random.default_rng(0)
    starts = []
    for k in range(40):
        obs, infos = env.reset(seed=11 if k == 0 else None)
        assert infos["drone_0"]["phase"] == (k >= 20)
        starts.append(obs["drone_0"].tolist())
        while env.agents:
            env.step({a: int(rnd.integers(6)) for a in env.agents})
    assert starts == ref
    # seeding again starts over; options={"episode": k} jumps to episode k
    obs, _ = env.reset(seed=11)
    assert obs["drone_1"].tolist() == ref[0]
    obs, infos = env.reset(options={"episode": 27})
    assert obs["drone_0"].tolist() == ref[27] and infos["drone_0"]["episode"] == 27


def test_step_is_the_c_world_step():
    """Step by step against the C core through its own API, with a state
    crafted where the social convention matters (two drones that want the
    same cell: drone 0 moves first, drone 1 stays)."""
    env = covswarm.parallel_env(EXP["exp1-baseline"])
    env.reset(options={"start": [[2, 2, 1], [2, 4, 1]]})
    obs, r, te, tr, infos = env.step({"drone_0": 3, "drone_1": 2})  # both to (2, 3)
    assert obs["drone_0"].tolist() == [[2, 3, 1], [2, 4, 1]]
    env.reset(options={"start": [[0, 0, 1], [6, 6, 3]]})
    obs, *_ = env.step({"drone_0": 0, "drone_1": 5})  # off the grid, above the top: stay
    assert obs["drone_0"].tolist() == [[0, 0, 1], [6, 6, 3]]
    assert infos["drone_0"]["joint"] == 3 + 2 * 6


def test_optimal_exact_or_bound():
    """Each optimum says whether it is exact: a table (2 drones), the search
    per start (4 drones on 6x6x3: exact), the lower bound (3 drones on
    16x16x8 with a field one drone covers: a bound), as covtrain counts."""
    field0 = str(EXPERIMENTS / "fields" / "foi-0.csv")
    cases = [("exp1-baseline", {}, False, True),
             ("exp7-four-drones", {}, True, True),
             ("exp6-three-drones", {"world.size_x": 16, "world.size_y": 16, "world.size_z": 8,
                                    "world.field": field0}, True, False)]
    for name, over, may_bound, exact in cases:
        env = covswarm.parallel_env(EXP[name], oracle=True, overrides=over)
        w = env.world
        assert w.optimal_is_bound(0) == may_bound
        rng = _lib.rng_seed(3, STREAM_STARTS)
        for _ in range(20):
            s, _ = w.reset(0, rng)
            assert w.optimal(0, s) >= 1
            assert w.optimal_exact(0, s) == exact
        env.reset()
        _, infos = env.reset()
        assert infos["drone_0"]["optimal_exact"] == exact
        env.close()


def test_success_terminates_and_max_steps_truncates():
    env = covswarm.parallel_env(EXP["exp1-baseline"], max_steps=3, oracle=True)
    # find a start one step from success with the oracle, then take that step
    w = env.world
    rng = _lib.rng_seed(5, STREAM_STARTS)
    for _ in range(2000):
        s, _ = w.reset(0, rng)
        if w.optimal(0, s) == 1:
            break
    else:
        pytest.fail("no start one step from success")
    env.reset(options={"start": s})
    assert env.optimal == 1
    for joint in range(36):
        s2, r, ok, _ = w.step(0, s, joint, 0)
        if ok:
            break
    a = covswarm.joint_decode(2, joint)
    _, rew, te, tr, inf = env.step({"drone_0": a[0], "drone_1": a[1]})
    assert te == {"drone_0": True, "drone_1": True} and tr == {"drone_0": False,
                                                               "drone_1": False}
    assert rew == {"drone_0": 0.1, "drone_1": 0.1} and inf["drone_0"]["success"]
    assert env.agents == []
    with pytest.raises(RuntimeError):
        env.step({"drone_0": 0, "drone_1": 0})
    # a start far from success, stepping in place: cut after max_steps = 3
    env.reset(options={"start": [[0, 0, 1], [6, 6, 1]]})
    for t in range(3):
        _, rew, te, tr, _ = env.step({"drone_0": 4, "drone_1": 4})  # down: stays at z = 1
        assert tr["drone_0"] == (t == 2) and not te["drone_0"]
        assert rew == {"drone_0": 0.0, "drone_1": 0.0}
    assert env.agents == []


def test_every_experiment_loads_as_the_c_reader_does():
    for name, path in EXP.items():
        if "\n[change]" in path.read_text() and "\ndrones = " in path.read_text().split(
                "[change]")[1].split("\n[")[0]:
            # a team that changes: the environment keeps one team, and says so
            with pytest.raises(covswarm.ConfigError, match=r"\[change\] drones"):
                covswarm.parallel_env(path)
            continue
        env = covswarm.parallel_env(path)
        w = env.world
        assert w.name == name
        ini = w.ini()
        assert f"name = {name}" in ini
        for p in range(w.phases):
            fname = w.field_name(p)
            csv = np.loadtxt(EXPERIMENTS / "fields" / f"{fname}.csv", delimiter=",",
                             dtype=np.uint8, ndmin=2)
            grid = np.zeros((w.nx, w.ny), np.uint8)
            grid[:csv.shape[0], :csv.shape[1]] = csv
            np.testing.assert_array_equal(w.field(p), grid, err_msg=f"{name} phase {p}")
            assert w.info.foi_cells[p] == grid.sum()
        obs, _ = env.reset(seed=3)
        assert obs["drone_0"].shape == (w.n, 3)
        assert env.observation_space("drone_0").contains(obs["drone_0"])


def test_bad_input_gives_the_c_programs_message(tmp_path):
    for args, kw in [(["--fov", "95"], {"fov": 95}),
                     (["--set", "world.size_x=99"], {"world__size_x": 99}),
                     (["--set", "learning.nope=1"], {"learning__nope": 1}),
                     (["--reward", "sometimes"], {"reward": "sometimes"})]:
        r = subprocess.run([str(COVTRAIN), str(EXP["exp1-baseline"]), "--out",
                            str(tmp_path / "x"), "--quiet", *args], capture_output=True,
                           text=True, cwd=REPO, timeout=60)
        assert r.returncode == 2, r.stderr
        with pytest.raises(covswarm.ConfigError) as e:
            covswarm.parallel_env(EXP["exp1-baseline"], **kw)
        assert str(e.value) in r.stderr, (str(e.value), r.stderr)
    bad = tmp_path / "bad.ini"
    bad.write_text("[world]\nsize_x = 7\nsize_y = seven\n")
    with pytest.raises(covswarm.ConfigError, match=r"bad\.ini:3.*size_y"):
        covswarm.parallel_env(bad)
    with pytest.raises(TypeError, match="unknown keyword"):
        covswarm.parallel_env(EXP["exp1-baseline"], fovv=40)
    env = covswarm.parallel_env(EXP["exp1-baseline"])
    env.reset()
    with pytest.raises(ValueError, match="outside 0 .. 5"):
        env.step({"drone_0": 6, "drone_1": 0})
    with pytest.raises(ValueError, match="no action for drone_1"):
        env.step({"drone_0": 1})
    # an action for an agent that does not exist is an error, not ignored
    t = env.t
    with pytest.raises(ValueError, match="'drone_2': no such agent"):
        env.step({"drone_0": 1, "drone_1": 0, "drone_2": 3})
    assert env.t == t
    with pytest.raises(ValueError, match=r"2 drones need one cell \(x, y, z\) each"):
        env.reset(options={"start": [1, 2]})
    with pytest.raises(ValueError, match="invalid state"):
        env.reset(options={"start": [[1, 1, 1], [1, 1, 1]]})


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    """exp1-baseline trained 300 episodes by covtrain, and 50 greedy episodes
    of its checkpoint (covtrain --eval 50)."""
    d = tmp_path_factory.mktemp("trained")
    covtrain(EXP["exp1-baseline"], d, "--episodes", 300, "--seed", 4)
    r = subprocess.run([str(COVTRAIN), str(EXP["exp1-baseline"]), "--out", str(d), "--quiet",
                        "--seed", "4", "--episodes", "300", "--eval", "50"],
                       capture_output=True, text=True, cwd=REPO, timeout=120)
    assert r.returncode == 0, r.stderr
    return d


def test_checkpoint_reader_equals_the_c_reader(trained, tmp_path):
    ck = covswarm.read_checkpoint(trained / "theta.ckpt")
    assert (ck.n, ck.nx, ck.ny, ck.nz) == (2, 7, 7, 4)
    assert ck.theta.shape == (2, (7 + 7 + 4) * 2 * 36) and ck.method == "paper"
    assert ck.theta.dtype == _lib.real_dtype()
    assert ck.episodes_done == 300 and ck.seed == 4 and ck.max_steps == 2000
    assert ck.q_tables().shape == (2, 36, 2, 18)
    env = covswarm.parallel_env(EXP["exp1-baseline"], seed=4)
    ag = covswarm.Agent(env.world)
    info = ag.load(trained / "theta.ckpt", learn=True)
    assert info["steps"] == ck.steps and info["shared"] == ck.shared
    assert info["starts"] == ck.starts and info["episodes_done"] == 300
    for j in range(2):
        np.testing.assert_array_equal(ck.theta[j].astype(np.float64), ag.theta(j))
    assert np.abs(ck.theta).max() > 0
    # damaged files: the same refusals as the C reader
    data = (trained / "theta.ckpt").read_bytes()
    cases = {"crc": data[:500] + bytes([data[500] ^ 1]) + data[501:],
             "truncated": data[:-7], "magic": b"X" + data[1:], "trailing": data + b"\0"}
    for what, blob in cases.items():
        p = tmp_path / f"{what}.ckpt"
        p.write_bytes(blob)
        with pytest.raises(covswarm.CheckpointError) as py:
            covswarm.read_checkpoint(p)
        with pytest.raises(covswarm.ConfigError) as c:
            ag.load(p)
        assert str(py.value) == str(c.value), what


def test_checkpoint_method_record(tmp_path):
    """An improved checkpoint (240-byte header) reads with its method and
    [improved] keys, writes back byte for byte, and so does a paper one
    (184 bytes); a header whose method does not fit its size is refused as
    the C reader refuses it."""
    for method, hbytes in (("improved", 240), ("paper", 184)):
        d = tmp_path / method
        d.mkdir()
        covtrain(EXP["exp1-baseline"], d, "--episodes", 3, "--method", method)
        data = (d / "theta.ckpt").read_bytes()
        ck = covswarm.read_checkpoint(d / "theta.ckpt")
        assert ck.method == method and struct.unpack_from("<I", data, 12)[0] == hbytes
        if method == "improved":
            assert ck.imp[:3] == (0.5, 0.05, 100.0)
            assert ck.imp_flags == 7  # improved.share, .avoid_stay and .view, the defaults
        covswarm.write_checkpoint(d / "again.ckpt", ck)
        assert (d / "again.ckpt").read_bytes() == data
        if method == "improved":
            flags = bytearray(data)
            flags[232] = 8  # a flag this version does not know
            body = bytes(flags[:-4])
            (d / "flags.ckpt").write_bytes(body + struct.pack("<I", zlib.crc32(body)))
            with pytest.raises(covswarm.CheckpointError, match="unknown .improved. flags"):
                covswarm.read_checkpoint(d / "flags.ckpt")
        bad = bytearray(data)
        bad[180] ^= 1
        body = bytes(bad[:-4])
        (d / "bad.ckpt").write_bytes(body + struct.pack("<I", zlib.crc32(body)))
        with pytest.raises(covswarm.CheckpointError, match="unknown learning method"):
            covswarm.read_checkpoint(d / "bad.ckpt")


def test_theta_policy_decides_as_the_c_agent(trained):
    """Q values from the numpy theta equal the C agent's bit for bit on every
    start; the Python policy's joint actions and random draws equal
    cov_agent_decide's (greedy and epsilon-greedy)."""
    env = covswarm.parallel_env(EXP["exp1-baseline"], seed=4)
    pol = covswarm.ThetaPolicy(trained / "theta.ckpt", env)
    ag = covswarm.Agent(env.world)
    ag.load(trained / "theta.ckpt")
    rng = _lib.rng_seed(9, STREAM_STARTS)
    states = [env.world.reset(0, rng)[0] for _ in range(400)]
    for eps in (0.0, 0.3):
        py_rng, c_rng = Pcg32.seeded(21, STREAM_EVAL), _lib.rng_seed(21, STREAM_EVAL)
        for s in states:
            q = pol.q(s)
            for j in range(2):
                np.testing.assert_array_equal(q[j].astype(np.float64), ag.q(j, s))
            joint, _ = pol.decide(s, eps, py_rng)
            assert joint == ag.decide(s, eps, c_rng)["joint"]
            assert py_rng.pair() == (c_rng[0], c_rng[1])


def test_greedy_rollout_equals_covtrain_eval(trained):
    """The trained theta rolled out in the Python environment by ThetaPolicy
    plays covtrain --eval's greedy episodes: the same starts (the evaluation
    stream), lengths and final states."""
    ref = log_episodes(trained / "eval.lcm")
    assert len(ref) == 50
    env = covswarm.parallel_env(EXP["exp1-baseline"], seed=4)
    pol = covswarm.ThetaPolicy(trained / "theta.ckpt", env)
    rng = Pcg32.seeded(env.world.info.eval_seed, STREAM_EVAL)
    for k, r in enumerate(ref):
        c = _lib.Rng(*rng.pair())
        start, _ = env.world.reset(0, c)
        rng.state, rng.inc = c[0], c[1]
        env.reset(options={"start": start})
        ok = False
        while env.agents:
            _, _, te, _, _ = env.step(pol.actions(env, 0.0, rng))
            ok = te["drone_0"]
        assert (start.tolist(), env.positions.tolist(), env.t, ok) == r[:4], f"episode {k}"
    assert sum(r[3] for r in ref) > 0


def test_example_script_runs(trained):
    ex = REPO / "tools" / "examples" / "covswarm_rollout.py"
    for args in ([], ["--ckpt", str(trained / "theta.ckpt")]):
        r = subprocess.run([sys.executable, str(ex), str(EXP["exp1-baseline"]), "--episodes",
                            "3", "--seed", "4", *args], capture_output=True, text=True,
                           timeout=120, cwd=REPO)
        assert r.returncode == 0, r.stderr
        lines = [l for l in r.stdout.splitlines() if l.startswith("episode ")]
        assert len(lines) == 3, r.stdout


@pytest.mark.parametrize("kind", ["normal", "ties"])
def test_theta_policy_lp_and_ties_paths(trained, tmp_path, kind):
    """A theta with games that have no pure equilibrium (random normal
    values: the decision needs the LP) or many tied ones (values 0/1): the
    Python policy still decides as the C agent, with the LP and the tie
    draws exercised. The theta goes through write_checkpoint, which the C
    reader accepts."""
    ck = covswarm.read_checkpoint(trained / "theta.ckpt")
    g = np.random.default_rng(5)
    if kind == "normal":
        th = g.normal(size=ck.theta.shape)
    else:
        th = g.integers(0, 2, size=ck.theta.shape) * 0.25
    p = tmp_path / "theta.ckpt"
    covswarm.write_checkpoint(p, ck, th.astype(ck.theta.dtype))
    with pytest.raises(FileExistsError):
        covswarm.write_checkpoint(p, ck)
    env = covswarm.parallel_env(EXP["exp1-baseline"], seed=4)
    pol = covswarm.ThetaPolicy(p, env)
    ag = covswarm.Agent(env.world)
    ag.load(p)
    rng = _lib.rng_seed(3, STREAM_STARTS)
    py_rng, c_rng = Pcg32.seeded(8, STREAM_EVAL), _lib.rng_seed(8, STREAM_EVAL)
    ties = 0
    for _ in range(300):
        s, _ = env.world.reset(0, rng)
        joint, info = pol.decide(s, 0.0, py_rng)
        assert joint == ag.decide(s, 0.0, c_rng)["joint"]
        assert py_rng.pair() == (c_rng[0], c_rng[1])
        ties += info["ties"] > 1
    if kind == "normal":
        assert pol.lp_decisions > 0
    else:
        assert ties > 0


def test_footprint_observation_is_the_c_view():
    """The footprint map agrees with the C core's view of every state of a
    random walk: cells seen twice or more are its overlap, seen cells of
    interest its coverage, and each drone's own square is the half-width of
    its altitude clipped to the grid."""
    env = covswarm.parallel_env(EXP["exp3-fov"], footprint=True, max_steps=60,
                                overrides={"change.episode": 1})
    rnd = np.random.default_rng(2)
    seen_phases = set()
    for _ in range(2):
        obs, infos = env.reset()
        while True:
            o, info = obs["drone_0"], infos["drone_0"]
            fp, pos = o["footprint"], o["positions"]
            assert env.observation_space("drone_0").contains(o)
            foi = env.field()
            assert int((fp >= 2).sum()) == info["overlap"]
            assert int(((fp >= 1) & (foi == 1)).sum()) == info["coverage"]
            half = env.world.half(env.phase)
            want = np.zeros_like(fp)
            for x, y, z in pos:
                h = half[z]
                want[max(0, x - h):x + h + 1, max(0, y - h):y + h + 1] += 1
            np.testing.assert_array_equal(fp, want)
            seen_phases.add(env.phase)
            if not env.agents:
                break
            obs, _, _, _, infos = env.step({a: int(rnd.integers(6)) for a in env.agents})
    assert seen_phases == {0, 1}  # 30 degrees, then 45: other half-widths
    assert list(env.world.half(0)) != list(env.world.half(1))

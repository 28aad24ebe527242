"""covswarm's environment for researchers: copies and pickles that continue
as the original, close() and the finalizer, action masks from the C core,
per-agent observations, pictures (rgb_array, human), Gymnasium's joint-action
environment, SuperSuit's vector environment over processes, and seeds
refused as the C programs refuse them."""

import copy
import functools
import gc
import os
import pickle
import subprocess
import sys
import time

import numpy as np
import pytest

from conftest import EXPERIMENTS, REPO, covtrain, read_raw

import covswarm
from covswarm import _lib

EXP = {p.stem: p for p in sorted(EXPERIMENTS.glob("exp*.ini"))}


def random_play(envs, steps, seed):
    """Drives every env of envs with the same random actions (resetting when
    an episode ends) and returns what each of them gave, step by step."""
    rnd = np.random.default_rng(seed)
    out = [[] for _ in envs]
    for _ in range(steps):
        if not envs[0].agents:
            for k, e in enumerate(envs):
                out[k].append(("reset", e.reset()))
            continue
        acts = {a: int(rnd.integers(6)) for a in envs[0].agents}
        for k, e in enumerate(envs):
            out[k].append(("step", e.step(acts)))
    return out


def same(a, b):
    """Deep equality of what envs return (dicts, tuples, numpy arrays)."""
    if isinstance(a, dict):
        return isinstance(b, dict) and a.keys() == b.keys() and all(same(a[k], b[k]) for k in a)
    if isinstance(a, (list, tuple)):
        return isinstance(b, type(a)) and len(a) == len(b) and all(map(same, a, b))
    if isinstance(a, np.ndarray):
        return isinstance(b, np.ndarray) and a.dtype == b.dtype and np.array_equal(a, b)
    return type(a) is type(b) and a == b


# ---- copies, pickles, close -------------------------------------------------

@pytest.mark.parametrize("how", ["deepcopy", "pickle"])
@pytest.mark.parametrize("kw", [{}, {"action_mask": True, "mask_info": True},
                                {"per_agent": True, "footprint": True, "oracle": True}])
def test_copy_continues_as_the_original(how, kw):
    """Mid-episode (and across episodes and the change of field), a copy
    returns exactly what the original returns, step for step."""
    env = covswarm.parallel_env(EXP["exp2-foi"], max_steps=25, seed=11,
                                overrides={"change.episode": 3}, **kw)
    env.reset()
    random_play([env], 37, seed=1)  # mid-episode of episode 1
    assert env.agents and env.t > 0
    dup = copy.deepcopy(env) if how == "deepcopy" else pickle.loads(pickle.dumps(env))
    assert dup.world is not env.world and dup.world.handle != env.world.handle
    assert (dup.episode, dup.t, dup.agents) == (env.episode, env.t, env.agents)
    a, b = random_play([env, dup], 200, seed=2)
    assert max(e.episode for e in (env, dup)) >= 5 and env.phase == 1  # after the change
    for k, (x, y) in enumerate(zip(a, b)):
        assert same(x, y), f"step {k}: {x} != {y}"
    # the copy's seed and stream are its own from now on
    env.reset(seed=4)
    dup.reset(seed=4)
    assert same(random_play([env], 30, 3), random_play([dup], 30, 3))
    env.close()
    dup.close()


def test_copies_before_reset_and_of_copies():
    env = covswarm.parallel_env(EXP["exp1-baseline"], max_steps=10)
    c1 = pickle.loads(pickle.dumps(env))
    c2 = copy.deepcopy(c1)
    outs = [e.reset(seed=3) for e in (env, c1, c2)]
    assert same(outs[0], outs[1]) and same(outs[0], outs[2])
    r = random_play([env, c1, c2], 50, 7)
    assert same(r[0], r[1]) and same(r[0], r[2])


def test_deleting_a_copy_leaves_the_original_working():
    """copy.deepcopy, then the copy deleted and the original stepped: before,
    both freed one C handle ("double free or corruption"). In a child
    process, so that a crash is a failure, not the end of the test run."""
    code = f"""
import copy, gc, covswarm
env = covswarm.parallel_env({str(EXP['exp1-baseline'])!r}, max_steps=30)
env.reset(seed=1)
for k in range(20):
    dup = copy.deepcopy(env)
    dup.step({{a: 1 for a in dup.agents}}) if dup.agents else dup.reset()
    del dup
    gc.collect()
    if not env.agents:
        env.reset()
    env.step({{a: k % 6 for a in env.agents}})
env.close()
env.close()
print("fine")
"""
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       timeout=120, cwd=REPO, env=dict(os.environ, MALLOC_CHECK_="3"))
    assert r.returncode == 0 and r.stdout.strip() == "fine", (r.returncode, r.stderr)


def test_close_frees_and_may_be_called_twice():
    env = covswarm.parallel_env(EXP["exp1-baseline"])
    env.reset()
    fin = env.world._free
    assert fin.alive
    env.close()
    assert not fin.alive and env.closed
    env.close()  # nothing left to free: no error
    with pytest.raises(RuntimeError, match="closed"):
        env.step({"drone_0": 0, "drone_1": 0})
    with pytest.raises(RuntimeError, match="closed"):
        env.reset()
    with pytest.raises(_lib.CovError, match="closed"):
        copy.deepcopy(env)
    # an agent of a closed world refuses instead of reading freed memory
    w = _lib.World(EXP["exp1-baseline"])
    ag = covswarm.Agent(w)
    w.close()
    with pytest.raises(_lib.CovError, match="world is closed"):
        ag.decide([[0, 0, 1], [1, 1, 1]], 0.0)
    ag.close()
    ag.close()
    # the finalizer frees what was never closed
    e2 = covswarm.parallel_env(EXP["exp1-baseline"])
    fin2 = e2.world._free
    del e2
    gc.collect()
    assert not fin2.alive


def test_agent_copy_is_refused_not_a_double_free():
    ag = covswarm.Agent(_lib.World(EXP["exp1-baseline"]))
    for f in (copy.deepcopy, copy.copy, pickle.dumps):
        with pytest.raises(TypeError, match="cannot be copied or pickled"):
            f(ag)


def test_a_changed_configuration_is_refused_at_unpickling(tmp_path):
    ini = tmp_path / "e.ini"
    text = EXP["exp1-baseline"].read_text().replace(
        "fields/", str(EXPERIMENTS / "fields") + "/")
    ini.write_text(text)
    env = covswarm.parallel_env(ini)
    env.reset()
    blob = pickle.dumps(env)
    ini.write_text(text.replace("max_steps = 2000", "max_steps = 1999"))
    with pytest.raises(covswarm.ConfigError, match="changed since the world was copied"):
        pickle.loads(blob)


def test_relative_paths_survive_another_working_directory(tmp_path, monkeypatch):
    monkeypatch.chdir(REPO)
    env = covswarm.parallel_env("experiments/exp1-baseline.ini",
                                field="experiments/fields/foi-1.csv")
    blob = pickle.dumps(env)
    monkeypatch.chdir(tmp_path)
    dup = pickle.loads(blob)
    assert np.array_equal(dup.field(), env.field())
    assert same(dup.reset(seed=2), env.reset(seed=2))


# ---- seeds ------------------------------------------------------------------

@pytest.mark.parametrize("bad", [2 ** 64, -1, 1.5, "7", True, np.float64(3.0), [1]])
def test_seeds_outside_the_c_programs_are_refused(bad):
    env = covswarm.parallel_env(EXP["exp1-baseline"])
    with pytest.raises((TypeError, ValueError), match=r"0 \.\. 2\^64-1"):
        env.reset(seed=bad)
    with pytest.raises((TypeError, ValueError), match=r"0 \.\. 2\^64-1"):
        covswarm.parallel_env(EXP["exp1-baseline"], seed=bad)
    with pytest.raises((TypeError, ValueError), match=r"0 \.\. 2\^64-1"):
        covswarm.JointActionEnv(EXP["exp1-baseline"]).reset(seed=bad)
    assert env.episode == -1  # nothing was drawn


def test_the_largest_seed_is_covtrains(tmp_path):
    """2^64-1 (and 0) are seeds: their first starts are covtrain's."""
    for seed in (0, 2 ** 64 - 1):
        d = covtrain(EXP["exp1-baseline"], tmp_path / str(seed), "--episodes", 2, "--seed", seed)
        eps, _ = read_raw(d / "log.lcm")
        m = eps[0]
        want = [[m.start_x[i], m.start_y[i], m.start_z[i]] for i in range(m.n_drones)]
        env = covswarm.parallel_env(EXP["exp1-baseline"])
        obs, _ = env.reset(seed=np.uint64(seed))
        assert obs["drone_0"].tolist() == want
        obs, _ = covswarm.parallel_env(EXP["exp1-baseline"], seed=seed).reset()
        assert obs["drone_0"].tolist() == want


def test_bad_episode_option_is_refused():
    env = covswarm.parallel_env(EXP["exp1-baseline"])
    for bad in (1.5, "3", True, -1, 2 ** 31):
        with pytest.raises((TypeError, ValueError), match="options\\['episode'\\]"):
            env.reset(options={"episode": bad})


# ---- action masks -------------------------------------------------------------

def moves_of(world, phase, state, i, a):
    """Whether drone i's move a changes its cell for some joint action with
    it (the other drones' moves all tried), by the C core's step."""
    n = world.n
    for joint in range(6 ** n):
        if covswarm.joint_decode(n, joint)[i] != a:
            continue
        s2, *_ = world.step(phase, state, joint, 0)
        if not np.array_equal(s2[i], np.asarray(state)[i]):
            return True
    return False


@pytest.mark.parametrize("exp,states", [("exp1-baseline", 120), ("exp6-three-drones", 40),
                                        ("exp7-four-drones", 8)])
def test_mask_is_the_c_step_rule(exp, states):
    """Over random states (and drones packed together, where moves block):
    a move is masked exactly when it leaves the drone in place for every
    choice of the other drones' moves in the C core's step."""
    env = covswarm.parallel_env(EXP[exp], action_mask=True, mask_info=True)
    w = env.world
    rng = _lib.rng_seed(5, 1)
    rnd = np.random.default_rng(0)
    tried = blocked_by_order = 0
    for k in range(states):
        if k % 2:
            s, _ = w.reset(0, rng)
        else:  # a packed corner: neighbours everywhere
            cells = [(x, y, z) for x in range(2) for y in range(2) for z in range(1, w.nz)]
            pick = rnd.choice(len(cells), size=w.n, replace=False)
            s = np.array([cells[j] for j in pick], np.int64)
        obs, infos = env.reset(options={"start": s})
        for i, a in enumerate(env.possible_agents):
            m = obs[a]["action_mask"]
            assert m.dtype == np.int8 and m.shape == (6,)
            assert np.array_equal(m, infos[a]["action_mask"])
            for act in range(6):
                want = moves_of(w, 0, s, i, act)
                if infos[a]["stuck"]:
                    assert not want and m[act] == 1
                else:
                    assert m[act] == want, (s.tolist(), i, act)
                tried += 1
                # an allowed move of a later drone that the order can block
                if i > 0 and m[act]:
                    blocked_by_order += any(
                        np.array_equal(w.step(0, s, j, 0)[0][i], s[i])
                        for j in range(6 ** w.n) if covswarm.joint_decode(w.n, j)[i] == act)
    assert tried == states * w.n * 6
    assert blocked_by_order > 0  # the case the documentation warns of occurred


def test_mask_cases_by_hand(tmp_path):
    """Edges and altitudes; drone 0 into drone 1's cell (masked: drone 1 is
    still there at drone 0's turn); drone 1 into drone 0's cell (allowed:
    drone 0 may leave first); a drone boxed in (no move left: all six
    allowed, stuck); a drone before it that cannot leave blocks for sure."""
    env = covswarm.parallel_env(EXP["exp1-baseline"], action_mask=True, mask_info=True)
    obs, inf = env.reset(options={"start": [[0, 0, 1], [6, 6, 3]]})
    assert obs["drone_0"]["action_mask"].tolist() == [0, 1, 0, 1, 0, 1]
    assert obs["drone_1"]["action_mask"].tolist() == [1, 0, 1, 0, 1, 0]
    obs, _ = env.reset(options={"start": [[2, 2, 1], [2, 3, 1]]})
    assert obs["drone_0"]["action_mask"].tolist() == [1, 1, 1, 0, 0, 1]
    assert obs["drone_1"]["action_mask"].tolist() == [1, 1, 1, 1, 0, 1]
    # the step agrees: drone 1 moving into drone 0's cell stays or not by drone 0's move
    _, _, _, _, _ = env.step({"drone_0": 2, "drone_1": 2})
    assert env.positions.tolist() == [[2, 1, 1], [2, 2, 1]]
    # a 3 x 3 x 2 world (z = 1 only), three drones, drone 0 boxed in a corner
    f = tmp_path / "f.csv"
    f.write_text("1,1,1\n0,0,0\n0,0,0\n")
    ini = tmp_path / "box.ini"
    ini.write_text("[experiment]\nname = box\nepisodes = 1\nseed = 1\n[world]\nsize_x = 3\n"
                   "size_y = 3\nsize_z = 2\ndrones = 3\nfov_deg = 30\nfield = f.csv\n"
                   "max_steps = 10\n")
    box = covswarm.parallel_env(ini, action_mask=True, mask_info=True)
    obs, inf = box.reset(options={"start": [[0, 0, 1], [1, 0, 1], [0, 1, 1]]})
    assert inf["drone_0"]["stuck"] and obs["drone_0"]["action_mask"].tolist() == [1] * 6
    assert box.world.action_mask(0, box.positions)[0][0].tolist() == [0] * 6
    assert box.world.action_mask(0, box.positions)[1] == 1  # one drone stuck
    # drone 1 into drone 0's cell: drone 0 cannot leave, so masked
    assert obs["drone_1"]["action_mask"].tolist() == [0, 1, 0, 1, 0, 0]
    assert not inf["drone_1"]["stuck"]


def test_pettingzoo_api_with_masks_and_per_agent_observations():
    from pettingzoo.test import api_test, parallel_api_test
    for kw in ({"action_mask": True}, {"action_mask": True, "footprint": True},
               {"per_agent": True}, {"per_agent": True, "footprint": True, "action_mask": True}):
        parallel_api_test(covswarm.parallel_env(EXP["exp2-foi"], max_steps=40, **kw),
                          num_cycles=200)
    parallel_api_test(covswarm.parallel_env(EXP["exp6-three-drones"], max_steps=30,
                                            action_mask=True), num_cycles=60)
    # the AEC form: PettingZoo's own checks of "action_mask" in observations
    api_test(covswarm.env(EXP["exp1-baseline"], max_steps=40, action_mask=True), num_cycles=100)


def test_per_agent_observation_is_the_drones_own():
    env = covswarm.parallel_env(EXP["exp3-fov"], per_agent=True, footprint=True, max_steps=30)
    obs, _ = env.reset(seed=2)
    rnd = np.random.default_rng(4)
    for _ in range(30):
        foi = env.field()
        half = env.world.half(env.phase)
        for i, a in enumerate(env.agents):
            o = obs[a]
            assert o["id"] == i and env.observation_space(a).contains(o)
            x, y, z = env.positions[i]
            own = np.zeros_like(foi)
            own[max(0, x - half[z]):x + half[z] + 1, max(0, y - half[z]):y + half[z] + 1] = 1
            assert np.array_equal(o["own_map"], own * (1 + foi))
            assert np.array_equal(o["positions"], env.positions)
            assert np.array_equal(o["footprint"], env.world.footprint(env.phase, env.positions))
        if not env.agents:
            break
        obs, *_ = env.step({a: int(rnd.integers(6)) for a in env.agents})
    assert len({obs[a]["own_map"].tobytes() for a in obs}) == len(obs) or not obs


# ---- pictures -----------------------------------------------------------------

def test_rgb_array_is_covanims_panel():
    """The picture is the panel covanim draws: the field image from the C
    core's footprints, a disc per drone on its cell (side by side when two
    share one), the status line; exactly render_size pixels."""
    from covtools import panel
    env = covswarm.parallel_env(EXP["exp1-baseline"], render_mode="rgb_array",
                                render_size=(500, 560))
    env.reset(options={"start": [[3, 3, 1], [3, 3, 3]]})  # one ground cell, two altitudes
    img = env.render()
    assert img.shape == (560, 500, 3) and img.dtype == np.uint8
    r = env._renderer
    fps = [env.world.drone_footprint(0, env.positions, i).astype(bool) for i in range(2)]
    assert np.allclose(r.panel.im.get_array(), panel.frame_image(env.field(), fps))
    centres = [tuple(d.get_xydata()[0]) for d in r.panel.dots]
    assert centres[0] != centres[1]
    rend = r.fig.canvas.get_renderer()
    boxes = [d.get_window_extent(rend) for d in r.panel.dots]
    assert not boxes[0].overlaps(boxes[1]), "two drones drawn on top of each other"
    for c in centres:  # both inside cell (3, 3): column 3..4, row 3..4
        assert 3 < c[0] < 4 and 3 < c[1] < 4
    assert r.panel.status.get_text().startswith("step 0: coverage ")
    env.step({"drone_0": 0, "drone_1": 1})
    img2 = env.render()
    assert not np.array_equal(img, img2)
    assert r.panel.status.get_text().startswith("step 1: ")


def test_human_window_at_render_fps(monkeypatch):
    """render_mode "human": a window (SDL's dummy driver here) showing the
    rgb_array picture, paced to render_fps; drawn at every step too."""
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")
    fps = 20.0
    env = covswarm.parallel_env(EXP["exp1-baseline"], render_mode="human", render_fps=fps,
                                max_steps=50)
    assert env.metadata["render_fps"] == fps
    env.reset(seed=1)
    ref = covswarm.parallel_env(EXP["exp1-baseline"], render_mode="rgb_array", max_steps=50)
    ref.reset(seed=1)
    assert np.array_equal(env._renderer.window_pixels(), ref.render())
    t0 = time.monotonic()
    frames = 10
    for k in range(frames):
        env.step({"drone_0": k % 6, "drone_1": 1})
    elapsed = time.monotonic() - t0
    assert elapsed >= (frames - 1) / fps * 0.95, elapsed
    ref.step({"drone_0": 0, "drone_1": 1})
    assert env.render() is None
    env.close()
    env.close()
    # no display at all: a clear error, not a crash
    for var in ("SDL_VIDEODRIVER", "DISPLAY", "WAYLAND_DISPLAY"):
        monkeypatch.delenv(var, raising=False)
    e2 = covswarm.parallel_env(EXP["exp1-baseline"], render_mode="human")
    with pytest.raises(RuntimeError, match="needs a display"):
        e2.reset()
    monkeypatch.setenv("SDL_VIDEODRIVER", "no-such-driver")
    with pytest.raises(RuntimeError, match="needs a display"):
        e2.reset()


def test_pettingzoo_render_test_every_mode(monkeypatch):
    from pettingzoo.test import render_test
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")
    aec = functools.partial(covswarm.env, EXP["exp1-baseline"], max_steps=20, render_fps=60)
    render_test(lambda render_mode=None: aec(render_mode=render_mode))


@pytest.mark.parametrize("bad", [{"render_fps": 0}, {"render_fps": "4"},
                                 {"render_size": (50, 400)}, {"render_mode": "video"}])
def test_bad_render_options(bad):
    with pytest.raises(ValueError, match="render"):
        covswarm.parallel_env(EXP["exp1-baseline"], **bad)


# ---- Gymnasium: the joint action --------------------------------------------

def test_gymnasium_joint_action_env():
    import gymnasium
    from gymnasium.utils.env_checker import check_env
    for joint in ("discrete", "multidiscrete"):
        g = gymnasium.make(covswarm.ENV_ID, config=str(EXP["exp1-baseline"]), joint=joint,
                           max_steps=30, action_mask=True)
        check_env(g.unwrapped, skip_render_check=True)
        par = covswarm.parallel_env(EXP["exp1-baseline"], max_steps=30)
        o, info = g.reset(seed=6)
        po, _ = par.reset(seed=6)
        assert np.array_equal(o, po["drone_0"])
        rnd = np.random.default_rng(1)
        for _ in range(80):
            moves = [int(v) for v in rnd.integers(6, size=2)]
            act = covswarm.joint_encode(moves) if joint == "discrete" else np.array(moves)
            o, r, te, tr, info = g.step(act)
            po, pr, pte, ptr, _ = par.step({"drone_0": moves[0], "drone_1": moves[1]})
            assert np.array_equal(o, po["drone_0"]) and r == sum(pr.values())
            assert (te, tr) == (pte["drone_0"], ptr["drone_0"]) and info["rewards"] == pr
            masks, _ = par.masks()
            m = info["action_mask"]
            if joint == "multidiscrete":
                assert np.array_equal(m, np.concatenate([masks["drone_0"], masks["drone_1"]]))
            else:
                assert m.shape == (36,) and all(
                    m[A] == (masks["drone_0"][A % 6] and masks["drone_1"][A // 6])
                    for A in range(36))
            if te or tr:
                o, _ = g.reset()
                par.reset()
        with pytest.raises(ValueError, match="action"):
            g.step(36 if joint == "discrete" else np.array([6, 0]))
    # gymnasium's module:id form imports covswarm itself
    g = gymnasium.make("covswarm:" + covswarm.ENV_ID, config=str(EXP["exp1-baseline"]))
    assert g.action_space.n == 36


# ---- SuperSuit: vector environments over processes ----------------------------

def flat(infos):
    """The agents' infos in order: the process version gives them per
    process as (index, info) pairs, the in-process one as a list."""
    out = []
    for x in infos:
        if isinstance(x, list):
            out += [i for _, i in sorted(x, key=lambda p: p[0])]
        else:
            out.append(x)
    return out


def test_supersuit_vector_env_over_two_processes():
    """concat_vec_envs_v1 with 2 processes (the environment pickled into
    each) steps exactly as the same vector environment in this process."""
    import supersuit as ss
    def make():
        env = covswarm.parallel_env(EXP["exp2-foi"], max_steps=20, action_mask=True,
                                    overrides={"change.episode": 2})
        return ss.pettingzoo_env_to_vec_env_v1(env)
    procs = ss.concat_vec_envs_v1(make(), 2, num_cpus=2, base_class="gymnasium")
    local = ss.concat_vec_envs_v1(make(), 2, num_cpus=0, base_class="gymnasium")
    try:
        assert len(procs.procs) == 2 and all(p.is_alive() for p in procs.procs)
        assert all(p.pid != os.getpid() for p in procs.procs)
        a, b = procs.reset(seed=9), local.reset(seed=9)
        assert same(a[0], b[0]) and same(flat(a[1]), flat(b[1]))
        rnd = np.random.default_rng(3)
        ends = 0
        for _ in range(120):
            act = rnd.integers(6, size=procs.num_envs)
            (o1, r1, te1, tr1, i1), (o2, r2, te2, tr2, i2) = procs.step(act), local.step(act)
            assert same(o1, o2)
            assert np.array_equal(r1, np.asarray(r2, np.float32))
            assert np.array_equal(te1.astype(bool), te2) and np.array_equal(tr1.astype(bool), tr2)
            assert same(flat(i1), flat(i2))
            ends += int(np.sum(te2 | tr2))
        assert ends > 0  # episodes ended and restarted inside the processes
    finally:
        procs.close()
        local.close()

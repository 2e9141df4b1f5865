"""Libration-v0 through the Gymnasium API: checkers, seeding, bad inputs, options, rendering,
and agreement with the propagator and the paper."""

import math
import subprocess
import sys
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import gym_libration
from gym_libration import Proportional, ProportionalController, simulate
from gym_libration import observation as ob
from gym_libration.control import law_deflection
from gym_libration.dynamics import equilibrium_pitch
from gym_libration.envs.libration import LibrationEnv
from gym_libration.metrics import damping_time
from gym_libration.orbit import b_fe_ratio
from gym_libration.params import LibrationParams

CASES = [("Libration-v0", {}), ("LibrationCircular-v0", {}), ("Libration-v0", {"randomize": True})]


@pytest.mark.parametrize("env_id, kwargs", CASES)
def test_gymnasium_and_sb3_checkers_pass_without_warnings(env_id, kwargs, monkeypatch):
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")
    monkeypatch.setenv("SDL_AUDIODRIVER", "dummy")
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # any warning fails the test
        # the plain check (every declared render mode, human included): pygame-ce is a
        # regular dependency, so nothing is skipped
        check_env(gym.make(env_id, **kwargs).unwrapped)
        check_env(gym.make(env_id, render_mode="rgb_array", **kwargs).unwrapped)
        sb3_check_env(gym.make(env_id, **kwargs).unwrapped, warn=True)


def test_registration_is_idempotent_and_import_free_make_works():
    gym_libration._register_envs()
    gym_libration._register_envs()
    spec = gym.spec("Libration-v0")
    assert spec.max_episode_steps is None  # the env truncates by orbits, whatever step_deg
    assert spec.vector_entry_point == "gym_libration.envs.vector:LibrationVectorEnv"
    assert gym.spec("LibrationCircular-v0").kwargs == {"e": 0.0}
    code = ("import gymnasium as gym; env = gym.make('gym_libration:Libration-v0'); "
            "o, _ = env.reset(seed=0); print(o.shape)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == f"({ob.OBS_DIM},)"


def _roll(env, seed, n=200):
    obs, _ = env.reset(seed=seed)
    rng = np.random.default_rng(123)
    out = [obs]
    for _ in range(n):
        obs, r, term, trunc, _ = env.step(rng.uniform(-1, 1, 2).astype(np.float32))
        out.append(obs)
        if term:
            break
    return np.array(out)


def test_same_seed_same_trajectory_different_seeds_differ():
    env = gym.make("Libration-v0", randomize=True)
    a, b, c = _roll(env, 7), _roll(env, 7), _roll(env, 8)
    assert np.array_equal(a, b)
    assert a.shape != c.shape or not np.allclose(a, c)
    assert not np.allclose(a[0], c[0])  # parameters and disturbance both redrawn


def test_step_types_info_and_reward_components():
    env = gym.make("Libration-v0")
    env.reset(seed=0)
    obs, r, term, trunc, info = env.step(np.array([0.5, -0.25], np.float32))
    assert obs.dtype == np.float32 and obs.shape == (ob.OBS_DIM,)
    assert type(r) is float and type(term) is bool and type(trunc) is bool
    assert r == pytest.approx(sum(info["rewards"].values()))
    assert set(info["rewards"]) == {"time", "shaping", "action", "tumble"}
    p = env.unwrapped.params.as_array()
    tau = 2.0 * b_fe_ratio(0.0, p)
    assert info["tau_max"] == pytest.approx((tau, tau))
    assert info["torques"] == pytest.approx((0.5 * tau, -0.25 * tau))
    h = math.radians(3)
    assert info["theta"] == pytest.approx(h) and info["orbit"] == pytest.approx(1 / 120)
    assert info["psi_e"] == pytest.approx(equilibrium_pitch(h, p))
    assert obs[0] == pytest.approx(env.unwrapped.state[0] - info["psi_e"], abs=1e-6)
    assert info["tumbled"] is False and info["tumble_axis"] is None


def test_out_of_range_actions_are_clipped():
    env = gym.make("Libration-v0")
    env.reset(seed=1)
    o1 = env.step(np.array([1.0, -1.0], np.float32))[0]
    env.reset(seed=1)
    o2 = env.step(np.array([7.0, -3.0], np.float32))[0]
    assert np.array_equal(o1, o2)


@pytest.mark.parametrize("action, match", [
    (np.array([np.nan, 0.0]), "finite"), (np.array([0.0, np.inf]), "finite"),
    (np.zeros(3), "shape"), (np.zeros((1, 2)), "shape"),
])
def test_bad_actions_raise(action, match):
    env = gym.make("Libration-v0")
    env.reset(seed=0)
    with pytest.raises(ValueError, match=match):
        env.unwrapped.step(action)


@pytest.mark.parametrize("kwargs, exc, match", [
    ({"K": 1.5}, ValueError, "K"), ({"e": -0.1}, ValueError, "e"),
    ({"step_deg": 7.0}, ValueError, "step_deg"), ({"disturbance": -1}, ValueError, "disturbance"),
    ({"randomize": {"Q": (0, 1)}}, ValueError, "randomize"),
    ({"randomize": {"K": (0.9, 0.5)}}, ValueError, "randomize"),
    ({"huber_delta": 0}, ValueError, "huber_delta"), ({"lift_curve": "cubic"}, ValueError, "lift"),
    ({"render_mode": "ascii"}, ValueError, "render_mode"),
    ({"not_a_parameter": 1}, TypeError, "not_a_parameter"),
])
def test_invalid_kwargs_raise(kwargs, exc, match):
    with pytest.raises(exc, match=match):
        if "render_mode" in kwargs:  # gym.make would warn first
            LibrationEnv(**kwargs)
        else:
            gym.make("Libration-v0", **kwargs)


def test_env_keywords_are_explicit_and_mirror_the_config():
    """help() and IDEs show the keywords (no **kwargs), the same as EnvConfig.build's, with the
    same defaults; the vector envs take them too, plus their own."""
    import inspect

    from gym_libration.envs.config import EnvConfig
    from gym_libration.envs.vector import LibrationVectorEnv

    def kw(f):
        ps = inspect.signature(f).parameters.values()
        assert all(p.kind is not p.VAR_KEYWORD for p in ps), f
        return {p.name: p.default for p in ps if p.kind is p.KEYWORD_ONLY}

    build = kw(EnvConfig.build)
    own = {"episode_orbits": 5}
    assert kw(LibrationEnv.__init__) == {**build, **own}
    assert kw(LibrationVectorEnv.__init__) == {**build, **own}
    doc = LibrationEnv.__doc__.split("## Arguments")[1].split("## Info")[0]
    assert all(f"{name}=" in doc for name in {**build, **own})  # the docstring lists each


def test_the_one_defaults_table_is_what_every_signature_and_help_shows():
    """defaults.ENV_KWARGS is the table EnvConfig.build, LibrationEnv and LibrationVectorEnv
    read: same names, same order, same defaults, and help() prints each ``name: T = value``."""
    import inspect
    import pydoc
    import re

    from gym_libration import defaults as D
    from gym_libration.envs.config import EnvConfig
    from gym_libration.envs.vector import LibrationVectorEnv

    assert D.ENV_KWARGS["K"] == 0.9 and D.ENV_KWARGS["tumble_penalty"] == 20.0
    for f, own in ((EnvConfig.build, {}),
                   (LibrationEnv.__init__, {"episode_orbits": D.EPISODE_ORBITS}),
                   (LibrationVectorEnv.__init__, {"episode_orbits": D.EPISODE_ORBITS})):
        ps = [p for p in inspect.signature(f).parameters.values() if p.kind is p.KEYWORD_ONLY]
        assert [p.name for p in ps] == list({**own, **D.ENV_KWARGS}), f
        assert {p.name: p.default for p in ps} == {**own, **D.ENV_KWARGS}, f
        text = pydoc.render_doc(f, renderer=pydoc.plaintext)
        for name, value in {**own, **D.ENV_KWARGS}.items():
            assert re.search(rf"\b{name}: [^=,]+ = {re.escape(repr(value))}[,)]", text), (f, name)


def test_reset_options_set_exact_state_theta_and_params():
    env = gym.make("Libration-v0")
    q = LibrationParams(K=0.6, e=0.08, B_fp=0.3, tau1_max=1.0, tau2_max=1.5)
    obs, info = env.reset(seed=0, options={"state": [0.1, 0.2, -0.3, 0.4], "theta0": 1.0,
                                           "params": q})
    u = env.unwrapped
    assert u.params == q and u.theta == 1.0 and list(u.state) == [0.1, 0.2, -0.3, 0.4]
    assert obs[0] == pytest.approx(0.1 - equilibrium_pitch(1.0, q.as_array()), abs=1e-7)
    assert list(obs[4:12]) == pytest.approx([math.cos(1), math.sin(1), b_fe_ratio(1.0, q.as_array()),
                                           1.0, 1.5, 0.6, 0.08, 0.3], rel=1e-6)
    env.reset(options={"params": {"K": 0.7}})
    assert u.params.K == 0.7 and u.params.e == 0.05
    for bad, match in (({"stat": [0, 0, 0, 0]}, "unknown reset option"),
                       ({"state": [0, 0, 0]}, "state"), ({"state": [2.0, 0, 0, 0]}, "pi/2"),
                       ({"params": 3}, "params"), ({"theta0": "x"}, "theta0")):
        with pytest.raises(ValueError, match=match):
            env.reset(options=bad)


def test_default_start_is_the_paper_impulse_and_randomization_stays_in_range():
    env = gym.make("Libration-v0", randomize=True)
    for seed in range(30):
        env.reset(seed=seed)
        u = env.unwrapped
        p = u.params
        assert 0.5 <= p.K <= 1.0 and 0.0 <= p.e <= 0.1 and 0.05 <= p.B_fp <= 0.5
        x = u.state
        assert u.theta == 0.0 and x[2] == 0.0
        assert x[0] == pytest.approx(equilibrium_pitch(0.0, p.as_array()))
        assert abs(x[1]) <= 1.5 and abs(x[3]) <= 1.5
    env = gym.make("Libration-v0", randomize={"K": (0.6, 0.6)})
    env.reset(seed=0)
    assert env.unwrapped.params.K == 0.6 and env.unwrapped.params.e == 0.05


def test_tumbling_terminates_with_the_penalty_and_time_limit_truncates():
    env = gym.make("LibrationCircular-v0", K=0.5)
    env.reset(seed=0, options={"state": [0.0, 3.0, 0.0, 0.0]})
    for _ in range(600):
        _, r, term, trunc, info = env.step(np.zeros(2, np.float32))
        if term:
            break
    assert term and not trunc and info["tumbled"] and info["tumble_axis"] == "pitch"
    assert info["tumble_sign"] == 1 and info["rewards"]["tumble"] == -20.0
    env.reset(seed=0, options={"state": [0.0, 0.0, 0.0, 0.0]})
    n = 0
    while True:
        n += 1
        _, _, term, trunc, _ = env.step(np.zeros(2, np.float32))
        if term or trunc:
            break
    assert trunc and not term and n == 600


def _env_trajectory(params, x0, orbits, policy):
    env = gym.make("Libration-v0", episode_orbits=orbits)
    obs, _ = env.reset(options={"params": params, "state": x0})
    xs = [env.unwrapped.state]
    for _ in range(orbits * 120):
        obs, _, term, _, _ = env.step(policy(env.unwrapped, obs))
        xs.append(env.unwrapped.state)
        if term:
            break
    return np.array(xs)


def test_proportional_through_the_env_reproduces_simulate():
    p = LibrationParams(K=0.9, e=0.05, B_fp=0.1)
    x0 = [equilibrium_pitch(0.0, p.as_array()), 1.2, 0.0, -0.8]
    ref = simulate(p, x0, 5, controller=Proportional(1.5, 2.0), step_deg=3.0)
    c = Proportional(1.5, 2.0).as_array()

    def exact(u, obs):  # the law on the env's float64 state: the dynamics must agree exactly
        r = b_fe_ratio(u.theta, u.params.as_array())
        return np.array(law_deflection(c, 0.0, u.state[1], u.state[2], u.state[3], 2 * r, 2 * r, 0.0))

    xs = _env_trajectory(p, x0, 5, exact)
    np.testing.assert_allclose(xs, ref.states, rtol=0, atol=1e-12)
    pol = ProportionalController(1.5, 2.0)  # from the float32 observation, as an agent acts
    xs32 = _env_trajectory(p, x0, 5, lambda u, obs: pol.predict(obs)[0])
    np.testing.assert_allclose(xs32, ref.states, rtol=0, atol=1e-4)


def test_proportional_through_the_env_reproduces_the_simulate_cli(tmp_path):
    from gym_libration.cli import main

    csv = tmp_path / "traj.csv"
    assert main(["simulate", "--K", "0.7", "--e", "0.08", "--Bfp", "0.2", "--controller",
                 "proportional", "--mu1", "2.5", "--mu2", "1.5", "--psi0", "equilibrium",
                 "--dpsi0", "1.0", "--dphi0", "1.4", "--orbits", "3", "--step-deg", "3",
                 "--csv", str(csv)]) == 0
    ref = np.loadtxt(csv, delimiter=",", skiprows=1)[:, 1:5]
    p = LibrationParams(K=0.7, e=0.08, B_fp=0.2)
    pol = ProportionalController(2.5, 1.5)
    xs = _env_trajectory(p, [equilibrium_pitch(0.0, p.as_array()), 1.0, 0.0, 1.4], 3,
                         lambda u, obs: pol.predict(obs)[0])
    np.testing.assert_allclose(xs, ref, rtol=0, atol=1e-4)


@pytest.mark.parametrize("K, B_fp", [(1.0, 0.05), (0.9, 0.1), (0.5, 0.3)])
def test_paper_claim_proportional_gain_damps_worst_disturbance_within_three_orbits(K, B_fp):
    # Modi & Shrivastava: tau_max = 2, circular orbit, psi0' = phi0' = 2.0: "limited to three orbits"
    p = LibrationParams(K=K, e=0.0, B_fp=B_fp, tau1_max=2.0, tau2_max=2.0)
    x0 = [equilibrium_pitch(0.0, p.as_array()), 2.0, 0.0, 2.0]
    pol = ProportionalController(2.0, 2.0)
    xs = _env_trajectory(p, x0, 10, lambda u, obs: pol.predict(obs)[0])
    theta = np.arange(len(xs)) * math.radians(3)
    assert len(xs) == 1201  # no tumble
    assert damping_time(theta, xs, p) <= 3.0
    free = _env_trajectory(p, x0, 10, lambda u, obs: np.zeros(2, np.float32))
    assert len(free) < 1201  # without control the same disturbance tumbles


def test_rgb_array_frames_show_the_state_and_human_needs_pygame(monkeypatch):
    env = gym.make("Libration-v0", render_mode="rgb_array")
    env.reset(seed=0, options={"state": [0.0, 0.0, 0.0, 0.0]})
    f0 = env.render()
    assert f0.dtype == np.uint8 and f0.shape == (400, 600, 3)
    env.reset(seed=0, options={"state": [0.8, 0.0, -0.6, 0.0]})
    env.step(np.array([1.0, -1.0], np.float32))
    f1 = env.render()
    assert (f0 != f1).any(axis=2)[:, 300:].sum() > 500  # pitch/roll panels and flap bars moved
    monkeypatch.setitem(sys.modules, "pygame", None)
    human = LibrationEnv(render_mode="human")
    with pytest.raises(gym.error.DependencyNotInstalled, match="run `pip install pygame-ce`"):
        human.reset(seed=0)


def test_rgb_array_frame_labels_its_panels():
    from gym_libration.render import _GLYPHS, PITCH, ROLL, TEXT, _text, render_frame

    p = gym_libration.LibrationParams(K=0.9, e=0.05)
    f = render_frame(1.0, np.array([0.3, 0.0, -0.2, 0.0]), p, 0.01, np.array([0.5, -0.5]))
    is_ = lambda region, c: (region == np.array(c, np.uint8)).all(axis=2).sum()
    assert is_(f[5:40, :200], TEXT) > 50  # ORBIT / THETA at the top left
    assert is_(f[4:20, 300:], PITCH) > 50 and is_(f[204:220, 300:], ROLL) > 50  # panel titles
    g = render_frame(1.0, np.array([0.3, 0.0, -0.2, 0.0]), p, 0.01, np.array([-0.5, -0.5]))
    assert (f[:200, 300:] != g[:200, 300:]).any()  # the A1 label and bar follow the deflection
    img = np.zeros((12, 40, 3), np.uint8)
    _text(img, 0, 0, "A1", (255, 255, 255))
    lit = (img == 255).all(axis=2)
    np.testing.assert_array_equal(lit[:10, :6], np.kron(_GLYPHS["A"], np.ones((2, 2), bool)))


@pytest.mark.parametrize("randomize", [True, "suite", {"K": (0.5, 1.0), "e": (0.0, 0.1)}])
def test_explicit_fields_stay_fixed_while_randomize_draws_the_rest(randomize):
    """0.3.0 ignored K=0.6 with randomize=True (K 0.818, 0.756, 0.631 on seeds 0-2) and with
    "suite"."""
    from gym_libration.envs.vector import LibrationVectorEnv

    env = gym.make("Libration-v0", K=0.6, randomize=randomize)
    venv = LibrationVectorEnv(3, K=0.6, randomize=randomize)
    venv.reset(seed=0)
    drawn = set()
    for seed in range(3):
        env.reset(seed=seed)
        p = env.unwrapped.params
        assert p.K == 0.6 and p.C1 == LibrationParams(K=0.6).C1
        assert venv.params[seed] == p  # member i seeded with seed + i draws the same
        drawn.add((p.e, p.B_fp))
    assert len(drawn) > 1  # the others are still drawn
    free = gym.make("Libration-v0", randomize=randomize)
    assert len({free.reset(seed=s)[0][ob.K] for s in range(3)}) > 1  # K drawn when not given


def test_episode_length_in_orbits_does_not_change_with_the_control_interval():
    """0.3.0 ended gym.make("Libration-v0", step_deg=1.0) after 600 steps: 1.67 orbits."""
    for step_deg, steps in ((1.0, 1800), (3.0, 600), (6.0, 300)):
        env = gym.make("Libration-v0", step_deg=step_deg)
        env.reset(seed=0, options={"state": [0.0, 0.0, 0.0, 0.0]})
        n, trunc, info = 0, False, {}
        while not trunc:
            n += 1
            _, _, term, trunc, info = env.step(np.zeros(2, np.float32))
            assert not term
        assert n == steps and info["orbit"] == pytest.approx(5.0)
        venv = gym.make_vec("Libration-v0", num_envs=2, vectorization_mode="vector_entry_point",
                            step_deg=step_deg)
        assert venv.max_episode_steps == steps  # the vector env agrees
    # max_episode_steps given to gym.make still ends the episode there; episode_orbits sets it
    short = gym.make("Libration-v0", step_deg=1.0, max_episode_steps=7)
    short.reset(seed=0)
    assert [short.step(np.zeros(2, np.float32))[3] for _ in range(7)][-2:] == [False, True]
    assert gym.make("Libration-v0", episode_orbits=2).unwrapped.max_episode_steps == 240

"""The eccentric phase observation (env keyword ``phase_observation="eccentric"``): the phase
entries are ``e cos θ`` and ``e sin θ``, zero in a circular orbit; everything else (dynamics,
reward, episode, score) is the default env's, in the single env, the vector env in both
autoreset modes, the scored eval env and the policy that converts the default observation.
"""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest
import yaml

import gym_libration  # noqa: F401 (registers the envs)
from gym_libration import observation as ob


def _actions(k: int, n: int | None = None) -> np.ndarray:
    rng = np.random.default_rng(k)
    return rng.uniform(-1.0, 1.0, (2,) if n is None else (n, 2)).astype(np.float32)


def test_single_env_observes_e_cos_theta_and_nothing_else_changes():
    """Lock-step with the default env (same seed, same actions, suite scenarios of every
    class): the phase entries are e cos θ, e sin θ of the info's θ, every other entry, reward
    and flag is the same."""
    ecc = gym.make("Libration-v0", randomize="suite", phase_observation="eccentric")
    ang = gym.make("Libration-v0", randomize="suite")
    assert ecc.unwrapped.phase_observation == "eccentric"
    assert ang.unwrapped.phase_observation == "angle"
    o1, i1 = ecc.reset(seed=3)
    o0, _ = ang.reset(seed=3)
    theta, seen_e = i1["theta"], set()
    others = [i for i in range(ob.OBS_DIM) if i not in (ob.COS_TH, ob.SIN_TH)]
    for k in range(1500):
        e = float(o1[ob.E])
        seen_e.add(round(e, 6))
        np.testing.assert_allclose(o1[[ob.COS_TH, ob.SIN_TH]],
                                   [e * math.cos(theta), e * math.sin(theta)], atol=1e-6)
        np.testing.assert_array_equal(o1[others], o0[others])
        o1, r1, t1, tr1, info = ecc.step(_actions(k))
        o0, r0, t0, tr0, _ = ang.step(_actions(k))
        theta = info["theta"]
        assert (r1, t1, tr1) == (r0, t0, tr0)
        if t1 or tr1:
            o1, i1 = ecc.reset(seed=100 + k)
            o0, _ = ang.reset(seed=100 + k)
            theta = i1["theta"]
    assert 0.0 in seen_e and len(seen_e) >= 3  # circular and eccentric scenarios were met


def test_circular_orbit_gives_a_policy_no_phase_to_read():
    env = gym.make("LibrationCircular-v0", phase_observation="eccentric")
    o, _ = env.reset(seed=0)
    for k in range(240):
        assert o[ob.COS_TH] == 0.0 and o[ob.SIN_TH] == 0.0
        o, _, term, _, _ = env.step(_actions(k) * 0.3)
        assert not term


# the vector env's members in each form: tests/test_cycle_observation.py


def test_scored_eval_env_takes_the_keyword_and_scores_alike(tmp_path):
    """``score_suite`` accepts ``phase_observation`` (it sets what the policy sees, not the
    score): lock-step on one-scenario files (every instance replays it), the same actions
    score the same, and the eccentric env's phase entries are the converted ones."""
    import json

    from gym_libration.benchmark.policies import make_policy
    from gym_libration.suites.scenarios import load_scenarios

    law = make_policy("tuned-pd")
    scores = []
    for sc in [s for s in load_scenarios("validation") if s.e > 0][:4]:
        f = tmp_path / f"{sc.name}.json"
        f.write_text(json.dumps([sc.to_dict()]))
        ang = gym.make("Libration-v0", score_suite=str(f))
        ecc = gym.make("Libration-v0", score_suite=str(f), phase_observation="eccentric")
        o0, _ = ang.reset(seed=0)
        o1, _ = ecc.reset(seed=0)
        done, total = False, [0.0, 0.0]
        while not done:
            np.testing.assert_array_equal(o1, ob.convert(o0, "eccentric"))
            a = law.predict(o0[None])[0][0]
            o0, r0, t0, tr0, _ = ang.step(a)
            o1, r1, t1, tr1, _ = ecc.step(a)
            assert (t0, tr0) == (t1, tr1)
            total[0] += r0
            total[1] += r1
            done = t0 or tr0
        assert total[0] == total[1]
        scores.append(total[0])
    assert max(scores) > 0.0


# the keyword's property test (each form or refused): tests/test_cycle_observation.py


def test_layouts_name_the_form_and_a_recorded_one_is_read_back():
    for phase in ob.PHASE_FORMS:
        lay = ob.layout(phase)
        assert lay["names"][ob.COS_TH:ob.SIN_TH + 1] == list(ob.PHASE_FORMS[phase])
        assert ob.layout_phase(lay) == phase and ob.same_layout(lay)
    wrong = ob.layout("eccentric")
    wrong["names"][ob.SIN_TH] = "sin_theta"  # half of each form: neither
    assert ob.layout_phase(wrong) is None


def _tiny_ppo(tmp_path, config: dict):
    from stable_baselines3 import PPO

    from gym_libration.envs.sb3 import LibrationSB3VecEnv

    model = PPO("MlpPolicy", LibrationSB3VecEnv(2, randomize="suite"), n_steps=16, batch_size=16,
                policy_kwargs={"net_arch": [8]}, seed=0, device="cpu")
    d = tmp_path / "m"
    d.mkdir(parents=True)
    model.save(d / "model.zip")
    (d / "config.yml").write_text(yaml.safe_dump(config))
    return d, model


def test_a_policy_trained_eccentric_converts_the_evaluation_s_observation(tmp_path):
    """The evaluation steps the default env; a model whose config records the eccentric form
    (layout or zoo ``env_kwargs``, string form included) acts on the converted observation,
    as plain SB3 acts on the eccentric env's."""
    from gym_libration.benchmark.sb3_models import SB3Policy

    env = gym.make("Libration-v0", randomize="suite")
    batch = []
    o, _ = env.reset(seed=2)
    for k in range(300):
        batch.append(o)
        o, _, term, trunc, _ = env.step(_actions(k))
        if term or trunc or k % 20 == 19:  # many scenarios, circular and eccentric
            o, _ = env.reset(seed=k)
    batch = np.array(batch, np.float32)
    assert np.any(batch[:, ob.E] > 0)
    for i, config in enumerate((
            {"algo": "ppo", "observation": ob.layout("eccentric")},
            {"algo": "ppo", "env_kwargs": {"phase_observation": "eccentric"}},
            {"algo": "ppo", "env_kwargs": "dict(phase_observation='eccentric')"})):
        d, model = _tiny_ppo(tmp_path / str(i), config)
        pol = SB3Policy(d)
        assert pol.phase == "eccentric"
        want, _ = model.predict(ob.convert(batch, "eccentric"), deterministic=True)
        got, _ = pol.predict(batch)
        np.testing.assert_allclose(got, want, atol=1e-6)
        other, _ = model.predict(batch, deterministic=True)
        assert not np.allclose(other, want, atol=1e-4)  # the conversion mattered


def test_a_config_whose_layout_and_keyword_disagree_is_refused(tmp_path):
    from gym_libration.benchmark.sb3_models import SB3Policy

    d, _ = _tiny_ppo(tmp_path, {"algo": "ppo", "observation": ob.layout("angle"),
                                "env_kwargs": {"phase_observation": "eccentric"}})
    with pytest.raises(ValueError, match="form of phase_observation but its env_kwargs phase_observation"):
        SB3Policy(d)
    d, _ = _tiny_ppo(tmp_path / "b", {"algo": "ppo", "env_kwargs": {"phase_observation": "e"}})
    with pytest.raises(ValueError, match="phase_observation='e'; allowed"):
        SB3Policy(d)


# SameObservation and the records' check of each form: tests/test_cycle_observation.py


def test_cloning_refuses_the_eccentric_form_with_a_teacher(tmp_path, capsys):
    """The teachers and the residual's base laws read the default observation: cloning them
    on the eccentric form would train on what they never answered."""
    import numba
    import torch

    import agents.cloning.train as tr

    hp = {"n_envs": 2, "n_timesteps": 64, "policy": "MlpPolicy", "n_steps": 32,
          "batch_size": 32, "env_kwargs": "dict(randomize='suite', phase_observation='eccentric')",
          "residual": None, "bc_teacher": "tuned-tracking-pd", "bc_rounds": 1, "bc_steps": 64,
          "bc_epochs": 1}
    f = tmp_path / "ppo.yml"
    f.write_text(yaml.safe_dump({"Libration-v0": hp}))
    threads = (numba.get_num_threads(), torch.get_num_threads())
    try:  # the trainer sets the process's thread counts before it reads the entry
        rc = tr.main(["--algo", "ppo", "--timesteps", "64", "--out", str(tmp_path / "run"),
                      "--hyperparams", str(f), "--no-progress"])
    finally:
        numba.set_num_threads(threads[0])
        torch.set_num_threads(threads[1])
    assert rc == 2
    assert "phase_observation='eccentric' with bc_teacher" in capsys.readouterr().err

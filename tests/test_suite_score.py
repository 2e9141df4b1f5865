"""``score_suite``: an eval env whose mean episode return is a suite's optimality score, so that
rl_zoo3's EvalCallback and ``-optimize`` select and tune on the validation suite's score."""

from __future__ import annotations

import json

import gymnasium as gym
import numpy as np
import pytest

import gym_libration  # noqa: F401 (registers the envs)
from gym_libration.benchmark.evaluation import evaluate
from gym_libration.observation import DPHI, DPSI
from gym_libration.suites.scenarios import load_scenarios
from gym_libration.suites.score import n_scored


def _damp(obs: np.ndarray) -> np.ndarray:
    """A velocity-proportional law, (N, 18) -> (N, 2)."""
    return np.clip(-0.9 * obs[..., [DPSI, DPHI]], -1.0, 1.0)


@pytest.fixture(scope="module")
def suite_file(tmp_path_factory):
    """Eight validation scenarios of every class, one of them without a best known time."""
    scs = load_scenarios("validation")
    names = ["val-00-nominal", "val-03-nominal", "val-144-hard", "val-150-hard"]
    picked = [s for s in scs if s.name in names] + [s for s in scs if "offset" in s.name][:2] \
        + [s for s in scs if "hard" in s.name and s.name not in names][:2]
    path = tmp_path_factory.mktemp("suite") / "eight.json"
    path.write_text(json.dumps([s.to_dict() for s in picked]))
    return path


def test_mean_return_of_n_instances_is_the_suites_optimality_score(suite_file):
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.evaluation import evaluate_policy

    n = n_scored(str(suite_file))
    assert n == 7  # val-144-hard has no best known time: skipped, as the score skips it
    ref = evaluate(_damp, str(suite_file))["summary"]
    assert ref["n_bounds"] == n and 0.05 < ref["optimality_score"] < 0.95

    class Law:
        def predict(self, obs, state=None, episode_start=None, deterministic=True):
            return _damp(obs), state

    venv = make_vec_env("Libration-v0", n_envs=n, env_kwargs={"score_suite": str(suite_file)})
    returns, lengths = evaluate_policy(Law(), venv, n_eval_episodes=n, return_episode_rewards=True)
    assert np.mean(returns) == pytest.approx(ref["optimality_score"], abs=1e-6)
    assert all(0.0 <= r <= 1.0 for r in returns)
    per = sorted(r["bound_orbits"] is not None and r["tumbled"] for r in
                 evaluate(_damp, str(suite_file))["scenarios"])
    assert sum(length < 1200 for length in lengths) == sum(per)  # tumbles end early


def test_only_the_last_step_pays_and_the_episode_is_the_scenarios_horizon(suite_file):
    env = gym.make("Libration-v0", score_suite=str(suite_file))
    sc = env.unwrapped._suite.scenario
    obs, info = env.reset(seed=3)
    assert info["theta"] == sc.theta0
    np.testing.assert_allclose(env.unwrapped.state, sc.initial_state())
    rewards, done, steps = [], False, 0
    while not done:
        obs, r, term, trunc, _ = env.step(_damp(obs))
        rewards.append(r)
        steps += 1
        done = term or trunc
    assert all(r == 0.0 for r in rewards[:-1]) and 0.0 <= rewards[-1] <= 1.0
    assert term or steps == sc.orbits * 120


def test_score_suite_refuses_randomize_reset_options_and_suites_without_bounds(tmp_path,
                                                                               suite_file):
    with pytest.raises(ValueError, match=r"score_suite=.*\['randomize'\] would be ignored"):
        gym.make("Libration-v0", score_suite="validation", randomize="suite")
    env = gym.make("Libration-v0", score_suite=str(suite_file))
    with pytest.raises(ValueError, match=r"reset options \['state'\] .*score_suite"):
        env.reset(options={"state": [0, 0, 0, 0]})
    f = tmp_path / "new.json"
    f.write_text(json.dumps([{"name": "unsolved", "K": 0.77, "e": 0.033, "dpsi0": 0.3}]))
    with pytest.raises(ValueError, match=r"score_suite='.*new\.json': no scenario has a best "
                                         r"known damping time"):
        gym.make("Libration-v0", score_suite=str(f))
    for kw in ({"step_deg": 1.0}, {"band_tol": 0.05}, {"lift_curve": "sine"}):
        with pytest.raises(ValueError, match=f"score_suite='validation': the bounds were "
                                             f"computed for other settings.*{next(iter(kw))}"):
            gym.make("Libration-v0", score_suite="validation", **kw)
    with pytest.raises(FileNotFoundError, match="missing.json"):
        gym.make("Libration-v0", score_suite=str(tmp_path / "missing.json"))

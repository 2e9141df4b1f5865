"""Inputs are never accepted and ignored: one rule each, the same in the CLI, the env and the
scenario files, with an error naming the field and the allowed range."""

import gymnasium as gym
import numpy as np
import pytest

import gym_libration  # noqa: F401 (registers the envs)
from gym_libration.benchmark.scenarios import parse_scenarios
from gym_libration.params import LibrationParams


@pytest.mark.parametrize("kwargs,fragment", [
    ({"e": 0.1}, "LibrationCircular-v0 is the circular orbit: e must be 0, got e=0.1"),
    ({"randomize": {"e": (0.0, 0.1)}}, "randomize may not draw 'e'"),
])
def test_circular_env_refuses_an_eccentricity(kwargs, fragment):
    with pytest.raises(ValueError, match=fragment):
        gym.make("LibrationCircular-v0", **kwargs)
    with pytest.raises(ValueError, match=fragment):
        gym.make_vec("LibrationCircular-v0", num_envs=2, vectorization_mode="vector_entry_point",
                     **kwargs)


def test_circular_env_randomizes_without_e():
    env = gym.make("LibrationCircular-v0", randomize=True).unwrapped
    assert "e" not in env.config.randomize and env.config.params.e == 0.0
    for seed in range(3):
        env.reset(seed=seed)
        assert env._params.e == 0.0


def test_strings_are_not_numbers_anywhere():
    with pytest.raises(ValueError, match=r"K must be a real number in \(0, 1\], got '0.5'"):
        gym.make("Libration-v0", K="0.5")
    with pytest.raises(ValueError, match="K must be a real number"):
        LibrationParams(K="0.9")
    with pytest.raises(ValueError, match=r"field 'K' must be a real number in \(0, 1\], got '0.9'"):
        parse_scenarios([{"name": "a", "K": "0.9"}])
    with pytest.raises(ValueError, match="step_deg must be a real number"):
        gym.make("Libration-v0", step_deg="3")
    assert LibrationParams(K=np.float32(0.5)).K == 0.5  # numpy numbers are numbers


def test_reset_options_are_checked():
    env = gym.make("Libration-v0").unwrapped
    with pytest.raises(ValueError, match="theta0 must be a real number in"):
        env.reset(seed=0, options={"theta0": "0"})
    with pytest.raises(ValueError, match=r"reset options must be a dict with keys .*got list"):
        env.reset(seed=0, options=[1, 2])
    env.reset(seed=0, options={"theta0": 0.5})


def test_randomize_message_names_the_inverted_range():
    with pytest.raises(ValueError, match=r"randomize\['K'\]: low=1.0 must be <= high=0.5"):
        gym.make("Libration-v0", randomize={"K": (1, 0.5)})
    with pytest.raises(ValueError, match=r"randomize\['e'\] high=0.95 is outside the allowed "
                                         r"range \[0, 0.9\]"):
        gym.make("Libration-v0", randomize={"e": (0.0, 0.95)})

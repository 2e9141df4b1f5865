"""Inputs are never accepted and ignored: one rule each, the same in the CLI, the env and the
scenario files, with an error naming the field and the allowed range."""

import gymnasium as gym
import numpy as np
import pytest

import gym_libration  # noqa: F401 (registers the envs)
from gym_libration.params import LibrationParams
from gym_libration.suites.scenarios import parse_scenarios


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


@pytest.mark.parametrize("state", [["0", "1", "0", "1"], [True, False, False, True],
                                   [0, 1j, 0, 0], "equilibrium", [0, 1, 0]])
def test_reset_state_follows_the_one_number_rule(state):
    """0.3.0 took the strings ["0", "1", "0", "1"] and booleans as numbers; "equilibrium" gave
    an error that did not name the option."""
    env = gym.make("Libration-v0").unwrapped
    with pytest.raises(ValueError, match=r"reset option 'state' must be an array of shape "
                                         r"\(4,\) of finite real numbers"):
        env.reset(seed=0, options={"state": state})


@pytest.mark.parametrize("action", [["0.1", "0.2"], [True, False], np.array([0.1 + 0.5j, 0.2]),
                                    (np.zeros(2), None)])
def test_actions_follow_the_one_number_rule(action):
    """0.3.0 stepped with strings, booleans and complex actions (only a ComplexWarning)."""
    import warnings

    env = gym.make("Libration-v0").unwrapped
    env.reset(seed=0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no ComplexWarning either: an error
        with pytest.raises(ValueError, match=r"action must be an array of shape \(2,\) of "
                                             r"finite real numbers \[a1, a2\]"):
            env.step(action)
    venv = gym.make_vec("Libration-v0", num_envs=1, vectorization_mode="vector_entry_point")
    venv.reset(seed=0)
    with pytest.raises(ValueError, match=r"actions must be an array of shape \(1, 2\)"):
        venv.step([action] if not isinstance(action, tuple) else action)
    env.step(np.float32([0.1, 0.2]))  # numpy reals are numbers
    env.step([0, 1])  # and ints


def test_simulate_follows_the_one_number_rule():
    from gym_libration import simulate

    p = LibrationParams()
    with pytest.raises(ValueError, match="step_deg must be a real number"):
        simulate(p, [0, 1, 0, 0], orbits=1, step_deg="3")
    with pytest.raises(ValueError, match="orbits must be a real number"):
        simulate(p, [0, 1, 0, 0], orbits="1")
    with pytest.raises(ValueError, match="initial_state must be .*real numbers"):
        simulate(p, ["0", "1", "0", "0"], orbits=1)
    with pytest.raises(ValueError, match="initial_state must be .*real numbers"):
        simulate(p, [0, True, 0, 0], orbits=1)
    assert simulate(p, [0, 1, 0, 0], orbits=1, step_deg=np.float32(3)).states.shape[1] == 4


def test_stepping_after_a_tumble_warns_once():
    """0.3.0 kept returning -20 with terminated=True, silently (CartPole warns)."""
    import warnings

    env = gym.make("Libration-v0", tau_max=0.0).unwrapped
    env.reset(seed=0, options={"state": [0.0, 5.0, 0.0, 5.0]})
    term = False
    for _ in range(400):
        _, _, term, _, _ = env.step([0.0, 0.0])
        if term:
            break
    assert term
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        env.step([0.0, 0.0])
        env.step([0.0, 0.0])
    msgs = [str(x.message) for x in w if "already returned terminated = True" in str(x.message)]
    assert len(msgs) == 1, [str(x.message) for x in w]
    env.reset(seed=0)
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        env.step([0.0, 0.0])
    assert not any("terminated = True" in str(x.message) for x in w)


def test_tau_max_is_named_as_given():
    """0.4.0's first cut reported gym.make(tau_max=-1) as 'tau1_max=-1 is outside ...'."""
    with pytest.raises(ValueError, match=r"^tau_max=-1 is outside the allowed range"):
        gym.make("Libration-v0", tau_max=-1)

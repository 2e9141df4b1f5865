"""The native vector env equals N single envs (incl. autoreset) and serves SB3 directly."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

import gym_libration  # noqa: F401 (registers the ids)
from gym_libration.envs.sb3 import LibrationSB3VecEnv
from gym_libration.envs.vector import LibrationVectorEnv
from gym_libration import observation as ob
from gym_libration.params import LibrationParams

N = 6
KW = {"randomize": True, "disturbance": 2.5}  # large disturbances: some members tumble


def _actions(rng, k):
    a = rng.uniform(-1.2, 1.2, (N, 2)).astype(np.float32)
    a[: N // 2] *= 0.2 if k % 2 else 1.0
    return a


def test_make_vec_uses_the_native_vector_env():
    venv = gym.make_vec("Libration-v0", num_envs=3, vectorization_mode="vector_entry_point")
    assert isinstance(venv, LibrationVectorEnv)
    assert venv.max_episode_steps == 600
    assert venv.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    assert venv.observation_space.shape == (3, ob.OBS_DIM) and venv.action_space.shape == (3, 2)
    circ = gym.make_vec("LibrationCircular-v0", num_envs=2, vectorization_mode="vector_entry_point",
                        max_episode_steps=40)
    assert circ.max_episode_steps == 40 and circ.config.params.e == 0.0


def test_vector_env_equals_sync_vector_env_of_single_envs_including_autoreset():
    steps = 40
    native = LibrationVectorEnv(N, max_episode_steps=steps, **KW)
    sync = gym.vector.SyncVectorEnv(
        [lambda: gym.make("Libration-v0", max_episode_steps=steps, **KW) for _ in range(N)])
    o1, _ = native.reset(seed=11)
    o2, _ = sync.reset(seed=11)
    np.testing.assert_array_equal(o1, o2)
    rng = np.random.default_rng(0)
    n_term = n_trunc = 0
    for k in range(3 * steps):
        a = _actions(rng, k)
        r1 = native.step(a)
        r2 = sync.step(a)
        for x, y in zip(r1[:4], r2[:4]):
            np.testing.assert_allclose(x, y, rtol=1e-12, atol=1e-12)
        n_term += r1[2].sum()
        n_trunc += r1[3].sum()
    assert n_term > 0 and n_trunc > 0  # both kinds of autoreset were exercised


def test_same_step_autoreset_returns_final_observation():
    env = LibrationVectorEnv(2, max_episode_steps=5, autoreset_mode="SameStep")
    ref = LibrationVectorEnv(2, max_episode_steps=5)
    env.reset(seed=3)
    ref.reset(seed=3)
    a = np.zeros((2, 2))
    for _ in range(4):
        env.step(a)
        ref.step(a)
    obs, _, _, trunc, info = env.step(a)
    last, _, _, trunc_ref, _ = ref.step(a)
    assert trunc.all() and trunc_ref.all() and info["_final_obs"].all()
    np.testing.assert_array_equal(np.stack(info["final_obs"]), last)
    np.testing.assert_array_equal(obs, ref.step(a)[0])  # the reset observation, same draw


def test_per_member_parameter_sets_and_reset_options():
    ps = [LibrationParams(K=0.6, e=0.0, B_fp=0.2), LibrationParams(K=1.0, e=0.1, B_fp=0.05)]
    env = LibrationVectorEnv(2, params=ps)
    obs, _ = env.reset(seed=0)
    assert env.params == ps
    np.testing.assert_allclose(obs[:, 9:12], [[0.6, 0.0, 0.2], [1.0, 0.1, 0.05]], rtol=1e-6)
    obs, _ = env.reset(options={"state": [[0.1, 0, 0, 0], None], "theta0": [0.0, 2.0]})
    assert env.states[0, 0] == 0.1 and env.theta[1] == 2.0
    with pytest.raises(ValueError, match="params"):
        LibrationVectorEnv(3, params=ps)
    with pytest.raises(ValueError, match="unknown reset option"):
        env.reset(options={"foo": 1})


def test_bad_vector_inputs_raise():
    env = LibrationVectorEnv(2)
    with pytest.raises(RuntimeError, match="reset"):
        env.step(np.zeros((2, 2)))
    env.reset(seed=0)
    with pytest.raises(ValueError, match="shape"):
        env.step(np.zeros((3, 2)))
    with pytest.raises(ValueError, match="finite"):
        env.step(np.array([[0.0, np.nan], [0.0, 0.0]]))
    for bad in ({"num_envs": 0}, {"max_episode_steps": 0}, {"autoreset_mode": "Disabled"},
                {"K": 2.0}):
        with pytest.raises(ValueError):
            LibrationVectorEnv(**{"num_envs": 2, **bad})


def test_sb3_adapter_hands_over_terminal_observations_and_trains():
    from stable_baselines3 import PPO

    venv = LibrationSB3VecEnv(3, max_episode_steps=4)
    ref = LibrationVectorEnv(3, max_episode_steps=4)
    venv.seed(5)
    obs = venv.reset()
    np.testing.assert_array_equal(obs, ref.reset(seed=5)[0])
    a = np.zeros((3, 2), np.float32)
    for _ in range(4):
        obs, rew, done, infos = venv.step(a)
        last = ref.step(a)[0]
    assert done.all() and rew.dtype == np.float32
    for i in range(3):
        np.testing.assert_array_equal(infos[i]["terminal_observation"], last[i])
        assert infos[i]["TimeLimit.truncated"] is True
    model = PPO("MlpPolicy", venv, n_steps=16, batch_size=24, n_epochs=1, device="cpu", seed=0)
    model.learn(48)

"""The native vector env equals N single envs (incl. autoreset) and serves SB3 directly."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

import gym_libration  # noqa: F401 (registers the ids)
from gym_libration import observation as ob
from gym_libration.envs.sb3 import LibrationSB3VecEnv
from gym_libration.envs.vector import LibrationVectorEnv, member_info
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


def _assert_same_info(native, sync, n):
    """The native vector info holds every single env's info, key for key and mask for mask
    (``SyncVectorEnv`` builds ``sync`` from N single envs)."""
    for i in range(n):
        mine = member_info(native, i)
        theirs = _sync_member(sync, i)
        assert set(mine) == set(theirs), (i, set(mine) ^ set(theirs))
        for key, v in theirs.items():
            _assert_value(mine[key], v, key)


def _sync_member(info, i):
    out = {}
    for key, v in info.items():
        if key.startswith("_") or not info["_" + key][i]:
            continue
        out[key] = _sync_member(v, i) if isinstance(v, dict) else v[i]
    return out


def _assert_value(mine, theirs, key):
    if isinstance(theirs, dict):
        assert set(mine) == set(theirs), key
        for k in theirs:
            _assert_value(mine[k], theirs[k], f"{key}.{k}")
    elif theirs is None or isinstance(theirs, (str, bool, np.bool_, LibrationParams)):
        assert mine == theirs, key
    else:
        np.testing.assert_allclose(np.asarray(mine, float), np.asarray(theirs, float),
                                   rtol=1e-12, atol=1e-12, err_msg=key)


@pytest.mark.parametrize("mode", ["NextStep", "SameStep"])
def test_vector_env_equals_sync_vector_env_of_single_envs_including_autoreset(mode):
    steps = 40
    native = LibrationVectorEnv(N, max_episode_steps=steps, autoreset_mode=mode, **KW)
    sync = gym.vector.SyncVectorEnv(
        [lambda: gym.make("Libration-v0", max_episode_steps=steps, **KW) for _ in range(N)],
        autoreset_mode=mode)
    o1, i1 = native.reset(seed=11)
    o2, i2 = sync.reset(seed=11)
    np.testing.assert_array_equal(o1, o2)
    _assert_same_info(i1, i2, N)
    rng = np.random.default_rng(0)
    n_term = n_trunc = n_final = 0
    for k in range(3 * steps):
        a = _actions(rng, k)
        r1 = native.step(a)
        r2 = sync.step(a)
        for x, y in zip(r1[:4], r2[:4]):
            np.testing.assert_allclose(x, y, rtol=1e-12, atol=1e-12)
        _assert_same_info(r1[4], r2[4], N)  # incl. SameStep's final_obs and final_info
        n_final += "final_info" in r1[4]
        n_term += r1[2].sum()
        n_trunc += r1[3].sum()
    assert n_term > 0 and n_trunc > 0  # both kinds of autoreset were exercised
    assert n_final > 0 or mode == "NextStep"


def test_episode_length_follows_the_control_interval():
    assert LibrationVectorEnv(2).max_episode_steps == 600
    assert LibrationVectorEnv(2, step_deg=1.0).max_episode_steps == 5 * 360  # still 5 orbits
    assert LibrationVectorEnv(2, step_deg=6.0, episode_orbits=2).max_episode_steps == 120
    assert LibrationVectorEnv(2, step_deg=1.0, max_episode_steps=7).max_episode_steps == 7
    assert LibrationSB3VecEnv(2, step_deg=1.0).venv.max_episode_steps == 1800
    assert LibrationSB3VecEnv(2, episode_orbits=3).venv.max_episode_steps == 360
    for bad in (0, -1.0, float("nan"), "5", 0.001):
        with pytest.raises(ValueError, match="episode_orbits"):
            LibrationVectorEnv(2, episode_orbits=bad)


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


def test_sb3_adapter_env_method_calls_the_shared_env_once(monkeypatch):
    venv = LibrationSB3VecEnv(4, max_episode_steps=4)
    calls = []
    monkeypatch.setattr(venv.venv, "ping", lambda *a, **k: calls.append((a, k)) or len(calls),
                        raising=False)
    assert venv.env_method("ping", 1, x=2) == [1, 1, 1, 1]
    assert venv.env_method("ping", indices=[1, 3]) == [2, 2]
    assert calls == [((1,), {"x": 2}), ((), {})]
    with pytest.raises(IndexError):
        venv.env_method("ping", indices=[4])


def test_sb3_adapter_set_attr_honours_indices():
    venv = LibrationSB3VecEnv(3, max_episode_steps=4)
    venv.set_attr("max_episode_steps", 9)
    assert venv.get_attr("max_episode_steps") == [9, 9, 9]
    venv.set_attr("max_episode_steps", 8, indices=[2, 0, 1])
    assert venv.venv.max_episode_steps == 8
    with pytest.raises(ValueError, match="share one vector env"):
        venv.set_attr("max_episode_steps", 5, indices=[0])
    assert venv.venv.max_episode_steps == 8  # refused, not applied to all members


def test_sb3_adapter_partial_seeds_keep_the_other_members_generators():
    venv = LibrationSB3VecEnv(3, max_episode_steps=4, **KW)
    ref = LibrationVectorEnv(3, max_episode_steps=4, **KW)
    venv.seed(5)
    np.testing.assert_array_equal(venv.reset(), ref.reset(seed=5)[0])
    venv._seeds = [None, 21, None]  # as SB3 leaves them when only member 1 is reseeded
    state = np.random.get_state()
    obs = venv.reset()
    after = np.random.get_state()
    assert np.array_equal(state[1], after[1]) and state[2:] == after[2:]  # global untouched
    np.testing.assert_array_equal(obs, ref.reset(seed=[None, 21, None])[0])
    np.testing.assert_array_equal(obs[1], LibrationVectorEnv(1, **KW).reset(seed=21)[0][0])


def test_training_vec_env_reads_the_defaults_of_the_registered_id():
    from agents.cloning.experiment import make_vec_env
    from gym_libration.envs.circular import LibrationCircularVectorEnv

    assert gym.spec("LibrationCircular-v0").kwargs == {"e": 0.0}
    venv = make_vec_env("LibrationCircular-v0", 2, 0, {"randomize": True})
    assert isinstance(venv.venv, LibrationCircularVectorEnv) and venv.env_id == "LibrationCircular-v0"
    assert venv.venv.config.params.e == 0.0 and "e" not in venv.venv.config.randomize
    with pytest.raises(ValueError, match="circular"):
        make_vec_env("LibrationCircular-v0", 2, 0, {"e": 0.05})
    plain = make_vec_env("Libration-v0", 2, 0, {"step_deg": 6.0})
    assert type(plain.venv) is LibrationVectorEnv and plain.venv.max_episode_steps == 300

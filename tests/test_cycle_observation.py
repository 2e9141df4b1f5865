"""The observation without the change over the last orbit (env keyword
``cycle_observation="off"``): entries 14–17 are 0, everything else (dynamics, reward, episode,
score, the other entries) is the default env's, in the single env, the vector env, the scored
eval env and the policy that converts the default observation; the entries' jump at one orbit,
which the keyword hides, is the default form's.
"""

from __future__ import annotations

import json

import gymnasium as gym
import numpy as np
import pytest
import yaml
from hypothesis import given
from hypothesis import strategies as st
from test_phase_observation import _tiny_ppo

import gym_libration  # noqa: F401 (registers the envs)
from gym_libration import observation as ob
from gym_libration.checks import InputError
from gym_libration.envs.vector import LibrationVectorEnv
from gym_libration.suites.scenarios import Scenario

CYC = slice(ob.CYC_PSI, ob.OBS_DIM)


def _actions(k: int, n: int | None = None) -> np.ndarray:
    rng = np.random.default_rng(k)
    return rng.uniform(-1.0, 1.0, (2,) if n is None else (n, 2)).astype(np.float32)


def test_single_env_zeroes_the_cycle_entries_and_nothing_else_changes():
    """Lock-step with the default env (same seed, same actions, suite scenarios of every
    class): entries 14–17 are 0, every other entry, the reward and its components and the
    flags are the default env's; the default env's entries are not 0 (the test is not
    vacuous) and the reward's time term is 0 somewhere (a settled interval was met)."""
    off = gym.make("Libration-v0", randomize="suite", cycle_observation="off")
    orbit = gym.make("Libration-v0", randomize="suite")
    assert off.unwrapped.cycle_observation == "off"
    assert orbit.unwrapped.cycle_observation == "orbit"
    from gym_libration.benchmark.policies import make_policy

    law = make_policy("tuned-pd")  # it settles: the reward's settling tests are exercised
    o1, _ = off.reset(seed=5)
    o0, _ = orbit.reset(seed=5)
    seen_cycle, settled = 0.0, 0
    for k in range(1500):
        assert not o1[CYC].any()
        np.testing.assert_array_equal(o1[:ob.CYC_PSI], o0[:ob.CYC_PSI])
        seen_cycle = max(seen_cycle, float(np.abs(o0[CYC]).max()))
        a = law.predict(o0[None])[0][0] if k % 400 > 60 else _actions(k)
        o1, r1, t1, tr1, i1 = off.step(a)
        o0, r0, t0, tr0, i0 = orbit.step(a)
        assert (r1, t1, tr1) == (r0, t0, tr0) and i1["rewards"] == i0["rewards"]
        settled += i0["rewards"]["time"] == 0.0
        if t1 or tr1:
            o1, _ = off.reset(seed=100 + k)
            o0, _ = orbit.reset(seed=100 + k)
    assert seen_cycle > 0.1 and settled > 100


def test_the_default_entries_jump_at_one_orbit_to_the_change_since_the_start():
    """What the keyword hides: in a circular orbit the satellite settles on the equilibrium
    within an orbit under tuned PD, and yet at one orbit the default entries become
    ``x(θ0 + 2π) − x(θ0)``, about the size of the initial motion."""
    from gym_libration.benchmark.policies import make_policy

    law = make_policy("tuned-pd")
    x0 = [0.0, 0.9, 0.0, 0.6]
    for form in ("orbit", "off"):
        env = gym.make("LibrationCircular-v0", cycle_observation=form)
        o, _ = env.reset(seed=0, options={"state": x0})
        per_orbit = env.unwrapped.config.steps_per_orbit
        for _ in range(per_orbit - 1):
            o, *_ = env.step(law.predict(o[None])[0][0])
        before = o.copy()
        o, *_ = env.step(law.predict(o[None])[0][0])
        x = env.unwrapped.state
        assert np.abs(before[[ob.REF_PSI, ob.REF_DPSI, ob.PHI, ob.DPHI]]).max() < 0.02  # settled
        if form == "orbit":
            assert np.abs(before[CYC]).max() < 0.02
            np.testing.assert_allclose(o[CYC], np.asarray(x) - x0, atol=1e-5)
            assert np.abs(o[CYC]).max() > 0.5  # the jump
        else:
            assert not o[CYC].any()


#: Each observation form keyword with a form other than its default: (keyword, form).
OTHER_FORMS = [("phase_observation", "eccentric"), ("cycle_observation", "off")]


@pytest.mark.parametrize("key, form", OTHER_FORMS)
@pytest.mark.parametrize("mode", ["NextStep", "SameStep"])
def test_vector_env_members_are_the_single_env_in_the_form(mode, key, form):
    """Member i seeded s + i equals the single env of the same form seeded s + i, resets
    included (the final observation too, in SameStep mode)."""
    n = 3
    venv = LibrationVectorEnv(n, randomize="suite", autoreset_mode=mode, max_episode_steps=150,
                              **{key: form})
    singles = [gym.make("Libration-v0", randomize="suite", max_episode_steps=150, **{key: form})
               for _ in range(n)]
    obs, _ = venv.reset(seed=20)
    exp = [s.reset(seed=20 + i)[0] for i, s in enumerate(singles)]
    pending = [False] * n
    finals = 0
    for k in range(320):
        np.testing.assert_array_equal(obs, np.array(exp))
        assert key != "cycle_observation" or not obs[:, CYC].any()
        A = _actions(k, n)
        obs, _, _, _, info = venv.step(A)
        for i, s in enumerate(singles):
            if pending[i]:
                exp[i], _ = s.reset()
                pending[i] = False
                continue
            exp[i], _, t, tr, _ = s.step(A[i])
            if t or tr:
                if mode == "SameStep":
                    np.testing.assert_array_equal(info["final_obs"][i], exp[i])
                    finals += 1
                    exp[i], _ = s.reset()
                else:
                    pending[i] = True
    assert finals or mode == "NextStep"


def test_scored_eval_env_takes_the_keyword_and_scores_alike(tmp_path):
    from gym_libration.benchmark.policies import make_policy
    from gym_libration.suites.scenarios import load_scenarios

    law = make_policy("tuned-pd")
    sc = [s for s in load_scenarios("validation") if s.e > 0][0]
    f = tmp_path / "one.json"
    f.write_text(json.dumps([sc.to_dict()]))
    orbit = gym.make("Libration-v0", score_suite=str(f))
    off = gym.make("Libration-v0", score_suite=str(f), cycle_observation="off")
    o0, _ = orbit.reset(seed=0)
    o1, _ = off.reset(seed=0)
    done, total = False, [0.0, 0.0]
    while not done:
        np.testing.assert_array_equal(o1, ob.convert(o0, "angle", "off"))
        a = law.predict(o0[None])[0][0]
        o0, r0, t0, tr0, _ = orbit.step(a)
        o1, r1, t1, tr1, _ = off.step(a)
        total[0] += r0
        total[1] += r1
        done = t0 or tr0
    assert total[0] == total[1] > 0.0


@pytest.mark.parametrize("key", list(ob.OBSERVATION_FORMS))
@given(value=st.one_of(st.text(max_size=12), st.integers(), st.booleans(), st.none(),
                       st.floats(allow_nan=True),
                       st.sampled_from(["Angle", "eccentric ", "e_cos", "angle\n", "Off", "off ",
                                        "orbit\n", "none", "zero"])))
def test_an_observation_form_is_one_of_its_forms_or_refused_naming_them(key, value):
    """``phase_observation`` and ``cycle_observation``: a form of the keyword, or an
    InputError naming the keyword and every form."""
    forms = ob.OBSERVATION_FORMS[key]
    try:
        env = gym.make("Libration-v0", **{key: value}).unwrapped
    except InputError as exc:
        assert key in str(exc) and ", ".join(map(repr, forms)) in str(exc)
        return
    assert value in forms and getattr(env, key) == value


def test_layouts_name_both_forms_and_a_recorded_one_is_read_back():
    for phase in ob.PHASE_FORMS:
        for cycle in ob.CYCLE_FORMS:
            lay = ob.layout(phase, cycle)
            assert lay["names"][CYC] == list(ob.CYCLE_FORMS[cycle])
            assert ob.layout_forms(lay) == {"phase_observation": phase,
                                            "cycle_observation": cycle}
            assert ob.layout_phase(lay) == phase and ob.same_layout(lay)
    assert ob.layout() == {"dim": ob.OBS_DIM, "names": list(ob.NAMES)}  # the 0.2.0 layout
    mixed = ob.layout("angle", "off")
    mixed["names"][ob.CYC_PSI] = "cycle_psi_angle"  # one entry of each form: neither
    assert ob.layout_forms(mixed) is None and not ob.same_layout(mixed)


def test_a_policy_trained_without_the_cycle_entries_converts_the_evaluation_s_observation(
        tmp_path):
    """A model whose config records ``cycle_observation="off"`` (layout, zoo ``env_kwargs``,
    its string form) acts on the default observation with the entries zeroed, as plain SB3
    acts on the env made with the keyword."""
    from gym_libration.benchmark.sb3_models import SB3Policy

    env = gym.make("Libration-v0", randomize="suite")
    batch = []
    o, _ = env.reset(seed=4)
    for k in range(400):
        batch.append(o)
        o, _, term, trunc, _ = env.step(_actions(k))
        if term or trunc:
            o, _ = env.reset(seed=k)
    batch = np.array(batch, np.float32)
    assert np.abs(batch[:, CYC]).max() > 0.1
    for i, config in enumerate((
            {"algo": "ppo", "observation": ob.layout("angle", "off")},
            {"algo": "ppo", "env_kwargs": {"cycle_observation": "off"}},
            {"algo": "ppo", "env_kwargs": "dict(cycle_observation='off')"})):
        d, model = _tiny_ppo(tmp_path / str(i), config)
        pol = SB3Policy(d)
        assert (pol.phase, pol.cycle) == ("angle", "off")
        want, _ = model.predict(ob.convert(batch, "angle", "off"), deterministic=True)
        got, _ = pol.predict(batch)
        np.testing.assert_allclose(got, want, atol=1e-6)
        other, _ = model.predict(batch, deterministic=True)
        assert not np.allclose(other, want, atol=1e-4)  # the conversion mattered


SCS = [Scenario(name="c1", K=0.9, e=0.0, B_fp=0.2, dpsi0=0.5, dphi0=0.3, orbits=2),
       Scenario(name="e1", K=0.8, e=0.1, B_fp=0.1, dpsi0=-0.8, dphi0=0.4, orbits=2)]


def test_an_off_agent_is_evaluated_as_plain_sb3_on_the_off_env_and_another_form_refused(
        tmp_path):
    from gym_libration.benchmark.evaluation import rollout

    d, model = _tiny_ppo(tmp_path, {"algo": "ppo", "observation": ob.layout("angle", "off")})
    plain = rollout(lambda o: model.predict(o, deterministic=True)[0], SCS,
                    cycle_observation="off")
    for kw in ({}, {"cycle_observation": "off"}):
        ro = rollout(f"sb3:{d}", SCS, **kw)
        np.testing.assert_allclose(ro.torques, plain.torques, atol=1e-9, equal_nan=True)
    with pytest.raises(InputError, match=r"cycle_observation='orbit' is not the cycle form "
                                         r"policy SB3Policy\(PPO, .*\) was trained on \('off'"):
        rollout(f"sb3:{d}", SCS, cycle_observation="orbit")
    with pytest.raises(InputError, match=r"cycle_observation='off' is not the cycle form "
                                         r"policy .* was trained on \('orbit'"):
        rollout("sb3:agents/trained/scratch-sac", SCS, cycle_observation="off")


def test_a_config_whose_layout_and_keyword_disagree_is_refused(tmp_path):
    from gym_libration.benchmark.sb3_models import SB3Policy

    d, _ = _tiny_ppo(tmp_path / "a", {"algo": "ppo", "observation": ob.layout("angle", "orbit"),
                                      "env_kwargs": {"cycle_observation": "off"}})
    with pytest.raises(ValueError, match="'orbit' form of cycle_observation but its env_kwargs "
                                         "cycle_observation is 'off'"):
        SB3Policy(d)
    d, _ = _tiny_ppo(tmp_path / "b", {"algo": "ppo", "env_kwargs": {"cycle_observation": 0}})
    with pytest.raises(ValueError, match=r"cycle_observation=0; allowed: \['orbit', 'off'\]"):
        SB3Policy(d)


@pytest.mark.parametrize("key, form", OTHER_FORMS)
@pytest.mark.parametrize("same", [True, False])
def test_same_observation_refuses_an_eval_env_that_observes_otherwise(key, form, same):
    """rl_zoo3 builds the eval env from ``--eval-env-kwargs`` alone: the entry's callback
    refuses the run before it trains when a form differs, naming the item to add."""
    from stable_baselines3 import PPO
    from stable_baselines3.common.callbacks import EvalCallback
    from stable_baselines3.common.env_util import make_vec_env

    from agents.common.callbacks import SameObservation
    from gym_libration.envs.sb3 import LibrationSB3VecEnv

    train = LibrationSB3VecEnv(2, randomize="suite", **{key: form})
    evenv = make_vec_env("Libration-v0", n_envs=1, env_kwargs={
        "score_suite": "validation", **({key: form} if same else {})})
    model = PPO("MlpPolicy", train, n_steps=16, batch_size=16, policy_kwargs={"net_arch": [8]},
                seed=0, device="cpu")
    cbs = [SameObservation(), EvalCallback(evenv, eval_freq=10**6, verbose=0)]
    if same:
        model.learn(32, callback=cbs)
        assert model.num_timesteps >= 32
    else:
        with pytest.raises(InputError, match=f"{key}:\"'{form}'\" to --eval-env-kwargs"):
            model.learn(32, callback=cbs)


@pytest.mark.parametrize("key, form", OTHER_FORMS)
def test_records_refuse_a_zoo_run_scored_on_another_observation(tmp_path, key, form):
    """``agents.zoo.ship`` reads a zoo run's facts; a run that trained on a form and was
    scored on the default one (its curve, its best model) is refused, naming the fix."""
    from agents.zoo.ship import zoo_run

    run = tmp_path / "logs" / "ppo" / "Libration-v0_1"
    (run / "Libration-v0").mkdir(parents=True)
    (run / "best_model.zip").write_bytes(b"")
    np.savez(run / "evaluations.npz", timesteps=np.array([100]), results=np.zeros((1, 2)))
    (run / "Libration-v0" / "config.yml").write_text(yaml.safe_dump(
        {"n_timesteps": 100, "env_kwargs": {"randomize": "suite", key: form}}))
    for kwargs, ok in (({"score_suite": "validation"}, False),
                       ({"score_suite": "validation", key: form}, True)):
        (run / "Libration-v0" / "args.yml").write_text(yaml.safe_dump(
            {"algo": "ppo", "seed": 0, "n_timesteps": -1, "eval_env_kwargs": kwargs}))
        if ok:
            assert zoo_run(run)["env_kwargs"][key] == form
        else:
            with pytest.raises(ValueError, match=f"{key}:\"'{form}'\" to --eval-env-kwargs"):
                zoo_run(run)


def test_cycle_jump_script_changes_only_what_the_policy_reads(tmp_path, capsys):
    """``scripts/cycle_jump.py``: a law that reads no cycle entry scores the same both ways;
    the wrapper hands a policy the first orbit's form (``x − x_ref``) of entries 14–17."""
    import importlib.util

    from gym_libration.suites.scenarios import dump_scenarios, load_scenarios

    spec = importlib.util.spec_from_file_location("cycle_jump", "scripts/cycle_jump.py")
    cj = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(cj)
    f = tmp_path / "four.json"
    dump_scenarios(load_scenarios("validation")[:4], f)
    assert cj.main(["tuned-pd", "--suite", str(f), "--json"]) == 0
    row = json.loads(capsys.readouterr().out)["policies"]["tuned-pd"]
    assert row["as_is"] == row["first_orbit_cycle"]
    assert row["as_is"]["median_damping_time_orbits"] is not None  # it settled

    class Seen:
        obs: list = []

        def predict(self, obs, state=None, episode_start=None, deterministic=True):
            self.obs.append(np.array(obs))
            return np.zeros((len(obs), 2), np.float32), None

    env = gym.make("Libration-v0", e=0.1)
    o, _ = env.reset(seed=0)
    for _ in range(130):
        o, *_ = env.step(np.array([0.5, -0.5], np.float32))
    seen = Seen()
    cj.FirstOrbitCycle(seen).predict(o[None])
    np.testing.assert_array_equal(seen.obs[0][0, CYC], o[cj.FIRST_ORBIT])
    assert not np.allclose(o[CYC], o[cj.FIRST_ORBIT])  # past one orbit the forms differ


def test_a_live_model_observes_as_its_training_env_without_a_config():
    """``SB3Policy.live(model)`` (the distillation's and the tests' evaluation of a model being
    trained) reads the forms from the model's env where no config records them, so a model
    trained on ``cycle_observation="off"`` is not handed the default entries; a config that
    disagrees with the env is refused."""
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecNormalize

    from gym_libration.benchmark.sb3_models import SB3Policy
    from gym_libration.envs.sb3 import LibrationSB3VecEnv

    venv = VecNormalize(LibrationSB3VecEnv(2, randomize="suite", cycle_observation="off"))
    model = PPO("MlpPolicy", venv, n_steps=16, batch_size=16, policy_kwargs={"net_arch": [8]},
                seed=0, device="cpu")
    pol = SB3Policy.live(model, venv)
    assert pol.forms == {"phase_observation": "angle", "cycle_observation": "off"}
    env = gym.make("Libration-v0", e=0.1)
    o, _ = env.reset(seed=0)
    for _ in range(130):
        o, *_ = env.step(np.array([0.4, -0.4], np.float32))
    got, _ = pol.predict(o[None])
    want, _ = model.predict(venv.normalize_obs(ob.convert(o[None], "angle", "off")),
                            deterministic=True)
    np.testing.assert_allclose(got, want, atol=1e-6)
    with pytest.raises(ValueError, match="records cycle_observation='orbit' but its training "
                                         "env observes 'off'"):
        SB3Policy.live(model, venv, {"env_kwargs": {"cycle_observation": "orbit"}})

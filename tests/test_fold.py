"""agents/common/fold.py end to end: ``fold_run`` and ``python -m agents.common.fold`` give a model that acts
as the unfolded one (model + VecNormalize) in the training range and, thanks to the clip box
inside the saved model (gym_libration.sb3_layers.ClippedFlatten), outside it, in plain SB3 as in
the evaluation; an entry constant in training (tau_max = 2) is guarded, not divided by
sqrt(var + 1e-8) ~ 1e-4, also after the many VecNormalize updates whose prior kept its variance
above MIN_STD**2 (0.4.0's first cut and the shipped scratch agents up to this fix multiplied its
weights by 1e4); ``--refold`` repairs a model folded the old way from its record alone."""

import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import yaml

pytest.importorskip("stable_baselines3")

from gym_libration import observation as ob  # noqa: E402
from gym_libration.benchmark.policies import SB3Policy  # noqa: E402
from gym_libration.envs.version import ENV_VERSION  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
CONST = [ob.TAU1_P, ob.TAU2_P]  # constant in training: tau_max = 2


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    """A tiny normalised PPO run whose statistics have constant entries (var 0)."""
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    d = tmp_path_factory.mktemp("run")
    venv = VecNormalize(DummyVecEnv([lambda: gym.make("Libration-v0")]))
    model = PPO("MlpPolicy", venv, n_steps=32, batch_size=32, n_epochs=1, device="cpu", seed=0)
    model.learn(32)
    model.save(d / "model.zip")
    rng = np.random.default_rng(0)
    venv.obs_rms.mean[:] = rng.uniform(-0.5, 0.5, ob.OBS_DIM)
    venv.obs_rms.var[:] = rng.uniform(0.01, 1.0, ob.OBS_DIM)
    venv.obs_rms.mean[CONST] = 2.0
    venv.obs_rms.var[CONST] = 0.0
    venv.save(d / "vecnormalize.pkl")
    (d / "config.yml").write_text(yaml.safe_dump({
        "algo": "ppo", "env_id": "Libration-v0", "env_version": ENV_VERSION,
        "normalize": True, "observation": {"dim": ob.OBS_DIM, "names": list(ob.NAMES)}}))
    return d


def _pre_activations(model, obs):
    """The first policy layer's output on raw ``obs`` (what the folded network computes)."""
    import torch

    from agents.common.fold import first_layers

    lin = first_layers(model)[0]
    with torch.no_grad():
        return lin(torch.as_tensor(obs, dtype=torch.float32)).numpy()


def _observations(norm, rng, n, scale):
    """Observations about the training mean, ``scale`` standard deviations wide, with the
    constant entries at their training value."""
    std = np.sqrt(norm.obs_rms.var)
    x = norm.obs_rms.mean + scale * std * rng.standard_normal((n, ob.OBS_DIM))
    x[:, CONST] = 2.0
    return x.astype(np.float32)


@pytest.mark.parametrize("how", ["function", "module"])
def test_fold_run_acts_as_the_unfolded_model_in_and_out_of_range(run, tmp_path, how):
    from stable_baselines3 import PPO

    from agents.common.fold import fold_run

    out = tmp_path / "folded"
    if how == "function":
        fold_run(run, out)
    else:
        r = subprocess.run([sys.executable, "-m", "agents.common.fold", str(run), "--out", str(out)],
                           cwd=ROOT, capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
    cfg = yaml.safe_load((out / "config.yml").read_text())
    assert cfg["normalize"] is False and not (out / "vecnormalize.pkl").exists()
    box = cfg["normalization_folded"]
    assert box["guarded"] == CONST and box["clip_obs"] == 10.0
    unfolded, folded = SB3Policy(run), SB3Policy(out)
    rng = np.random.default_rng(1)
    for scale in (1.0, 3.0, 30.0):  # in range; and far outside (VecNormalize clips at 10)
        x = _observations(unfolded.normalizer, rng, 64, scale)
        a, _ = unfolded.predict(x)
        b, _ = folded.predict(x)
        np.testing.assert_allclose(b, a, atol=2e-5, err_msg=f"scale {scale}")
        plain, _ = PPO.load(out / "model.zip", device="cpu").predict(x, deterministic=True)
        np.testing.assert_allclose(np.clip(plain, -1, 1), b, atol=1e-6, err_msg=f"scale {scale}")
    # a tau_max the training never saw: no pre-activation near 1e4 (0.4.0's first cut)
    x = _observations(unfolded.normalizer, rng, 8, 1.0)
    x[:, CONST] = 2.5
    from gym_libration.sb3_layers import box_bounds

    assert all(box["obs_low"][i] is None and box["obs_high"][i] is None for i in CONST)
    pre = _pre_activations(folded.model, np.clip(x, *box_bounds(box["obs_low"], box["obs_high"])))
    ref = _pre_activations(folded.model, _observations(unfolded.normalizer, rng, 8, 1.0))
    assert np.abs(pre).max() < 10 * np.abs(ref).max() + 10
    assert np.all(np.isfinite(folded.predict(x)[0]))


def test_fold_normalization_guards_a_zero_std():
    from stable_baselines3 import PPO

    from agents.common.fold import first_layers, fold_normalization

    model = PPO("MlpPolicy", gym.make("Libration-v0"), device="cpu", seed=0)
    w0 = first_layers(model)[0].weight.detach().numpy().copy()
    std = np.ones(ob.OBS_DIM)
    std[CONST] = 0.0
    fold_normalization(model, np.zeros(ob.OBS_DIM), std)
    np.testing.assert_allclose(first_layers(model)[0].weight.detach().numpy(), w0)
    with pytest.raises(ValueError, match="std >= 0"):
        fold_normalization(model, np.zeros(ob.OBS_DIM), -std)


def test_python_m_agents_fold_refuses_a_run_without_normalisation(tmp_path):
    r = subprocess.run([sys.executable, "-m", "agents.common.fold", str(ROOT / "agents/trained/ppo"),
                        "--out", str(tmp_path / "x")], cwd=ROOT, capture_output=True, text=True)
    assert r.returncode == 2 and "fold: error:" in r.stderr
    assert "no observation normalisation to fold" in r.stderr


@pytest.mark.parametrize("algo", ["sac", "td3", "tqc", "crossq"])
def test_fold_normalization_of_the_off_policy_learners_acts_as_the_unfolded_one(algo):
    """SAC, TD3 and TQC read the observation with a linear layer, CrossQ (sb3-contrib) with a
    batch renormalisation first, whose running statistics take the fold: on raw observations
    the folded actor and critics (TD3's target actor too) give what the unfolded ones give on
    ``(obs − mean)/std``."""
    import torch
    from sb3_contrib import TQC, CrossQ
    from stable_baselines3 import SAC, TD3

    from agents.common.fold import first_layers, fold_normalization

    cls = {"sac": SAC, "td3": TD3, "tqc": TQC, "crossq": CrossQ}[algo]
    model = cls("MlpPolicy", gym.make("Libration-v0"), device="cpu", seed=0,
                policy_kwargs={"net_arch": [32, 32]})
    rng = np.random.default_rng(1)
    with torch.no_grad():  # trained-looking running statistics, not the initial 0 and 1
        for layer in first_layers(model):
            if hasattr(layer, "ra_mean"):
                layer.ra_mean.copy_(torch.as_tensor(rng.normal(0, 0.5, layer.ra_mean.shape)))
                layer.ra_var.copy_(torch.as_tensor(rng.uniform(0.2, 3.0, layer.ra_var.shape)))
    model.policy.set_training_mode(False)
    mean = rng.normal(0, 0.3, ob.OBS_DIM)
    std = rng.uniform(0.05, 2.0, ob.OBS_DIM)
    raw = rng.normal(0, 1, (64, ob.OBS_DIM)).astype(np.float32)
    act = rng.uniform(-1, 1, (64, 2)).astype(np.float32)

    def outputs(x):
        with torch.no_grad():
            t = torch.as_tensor(x, dtype=torch.float32)
            if algo == "td3":  # a deterministic actor, and a target actor that reads obs too
                a = torch.cat([model.policy.actor(t), model.policy.actor_target(t)], dim=1)
            else:
                a = model.policy.actor(t, deterministic=True)
            q = model.policy.critic(t, torch.as_tensor(act))
            q = q if isinstance(q, torch.Tensor) else torch.cat(q, dim=1)
        return a.numpy(), q.numpy()

    before = outputs(((raw - mean) / std).astype(np.float32))
    fold_normalization(model, mean, std)
    after = outputs(raw)
    np.testing.assert_allclose(after[0], before[0], atol=1e-4)
    np.testing.assert_allclose(after[1], before[1], rtol=1e-4, atol=1e-3)


def test_the_guard_fires_on_a_constant_entry_after_many_vecnormalize_updates():
    """1.4e7 samples (scratch-ppo's count) with the flap bounds constant at 2: RunningMeanStd's
    prior (var 1, count 1e-4) leaves var ~ 1e-4 * 5 / 1.4e7 in those entries, sqrt ~ 6e-6 above
    MIN_STD, so the old rule (sqrt(var) < MIN_STD) guarded nothing; the data's std, net of the
    prior (data_std), is 0 there and the std of the data elsewhere."""
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    from agents.common.fold import MIN_STD, data_std, folded_record, guarded_entries, vecnormalize_scale

    norm = VecNormalize(DummyVecEnv([lambda: gym.make("Libration-v0")]))
    rng = np.random.default_rng(0)
    loc, scale = rng.uniform(-1, 1, ob.OBS_DIM), rng.uniform(0.05, 2.0, ob.OBS_DIM)
    x = loc + scale * rng.standard_normal((20_000, ob.OBS_DIM))
    x[:, CONST] = 2.0
    for _ in range(700):  # 700 updates of the same 2e4 observations: the data's std is x's
        norm.obs_rms.update(x)
    rms = norm.obs_rms
    assert rms.count == pytest.approx(1.4e7)
    assert np.all(np.sqrt(rms.var[CONST]) > MIN_STD)  # why the old rule never fired
    assert np.flatnonzero(np.sqrt(rms.var) < MIN_STD).tolist() == []  # the old rule
    assert np.flatnonzero(guarded_entries(norm)).tolist() == CONST  # the rule now
    other = np.setdiff1d(np.arange(ob.OBS_DIM), CONST)
    std = data_std(rms.mean, rms.var, rms.count)
    np.testing.assert_allclose(std[CONST], 0.0, atol=1e-8)
    np.testing.assert_allclose(std[other], np.sqrt(rms.var[other]), rtol=1e-9)
    np.testing.assert_allclose(std[other], np.std(x, 0)[other], rtol=1e-6)
    _, s = vecnormalize_scale(norm)
    assert np.all(s[CONST] == 1.0)
    rec = folded_record(norm)
    assert rec["guarded"] == CONST and rec["count"] == pytest.approx(1.4e7)
    assert all(rec["obs_low"][i] is None and rec["obs_high"][i] is None for i in CONST)
    assert all(np.isfinite(rec["obs_low"][i]) for i in other)


ALGOS = ["ppo", "sac", "tqc", "crossq"]


def _plain_and_evaluation(d, algo, env_kwargs, seeds=(0, 1), steps=150):
    """Max |action| difference between plain ``<ALGO>.load(model.zip).predict(raw_obs)`` and the
    evaluation's SB3Policy along the evaluation policy's rollouts in ``Libration-v0(**env_kwargs)``
    (plain SB3 on the env made with the agent's recorded observation forms, as a user makes it,
    in lock-step; the evaluation on the default env)."""
    from sb3_contrib import TQC, CrossQ
    from stable_baselines3 import PPO, SAC

    plain = {"ppo": PPO, "sac": SAC, "tqc": TQC, "crossq": CrossQ}[algo].load(d / "model.zip",
                                                                            device="cpu")
    pol = SB3Policy(d)
    env = gym.make("Libration-v0", **env_kwargs)
    user = gym.make("Libration-v0", **env_kwargs, **pol.forms)
    diff = 0.0
    for seed in seeds:
        o, _ = env.reset(seed=seed)
        u, _ = user.reset(seed=seed)
        for _ in range(steps):
            a = pol.predict(o[None])[0][0]
            p = np.clip(plain.predict(u, deterministic=True)[0], -1, 1)
            diff = max(diff, float(np.abs(p - a).max()))
            o, _, term, trunc, _ = env.step(a)
            u, *_ = user.step(a)
            if term or trunc:
                break
    return diff


@pytest.mark.parametrize("algo", ALGOS)
def test_plain_sb3_load_of_a_shipped_scratch_agent_acts_as_the_evaluation_off_the_training_data(algo):
    """A flap bound the training never saw (tau_max = 1.5; the unguarded fold gave actions up to
    1.9 apart) and disturbances that drive the rates out of the clip box (0.4 apart): plain SB3
    loading equals the project's evaluation, the box being inside the saved model."""
    from gym_libration.sb3_layers import ClippedFlatten

    d = ROOT / "agents" / "trained" / f"scratch-{algo}"
    cfg = yaml.safe_load((d / "config.yml").read_text())
    rec = cfg["normalization_folded"]
    # constant in training: the flap bounds, and the cycle entries where the agent observes
    # them as 0 (cycle_observation "off")
    off = (cfg.get("env_kwargs") or {}).get("cycle_observation") == "off"
    const = CONST + (list(range(ob.CYC_PSI, ob.OBS_DIM)) if off else [])
    assert rec["guarded"] == const
    assert all(rec["obs_low"][i] is None and rec["obs_high"][i] is None for i in const)
    pol = SB3Policy(d)
    extractors = [m for m in pol.model.policy.modules() if isinstance(m, ClippedFlatten)]
    assert extractors
    from gym_libration.sb3_layers import box_bounds

    lo, hi = box_bounds(rec["obs_low"], rec["obs_high"])
    for m in extractors:
        np.testing.assert_array_equal(m.low.numpy(), lo.astype(np.float32))
        np.testing.assert_array_equal(m.high.numpy(), hi.astype(np.float32))
    for kw in ({"tau_max": 1.5}, {"disturbance": 3.0}, {}):
        assert _plain_and_evaluation(d, algo, kw) < 1e-5, kw


def _old_fold(run, dest, count):
    """What the fold wrote before the fix, from ``run``'s statistics as they stand after
    ``count`` samples with the flap bounds constant at 2 (RunningMeanStd's prior left in their
    variance): unguarded, the clip box only in config.yml, the plain flatten extractor. Returns
    the unfolded reference policy (model + those statistics)."""
    from agents.common.fold import RMS_EPSILON, fold_normalization

    ref = SB3Policy(run)
    rms, n = ref.normalizer.obs_rms, count - RMS_EPSILON
    rms.count = count
    rms.mean[CONST] = 2.0 * n / count
    rms.var[CONST] = RMS_EPSILON * (1.0 + 4.0 * n / count) / count  # the prior's residue
    mean, std = rms.mean.astype(float), np.sqrt(rms.var + ref.normalizer.epsilon)
    assert np.all(std >= 1e-4)  # nothing guarded (the old rule)
    pol = SB3Policy(run)
    fold_normalization(pol.model, mean, std)
    dest.mkdir()
    pol.model.save(dest / "model.zip")
    cfg = {**pol.config, "normalize": False, "selected_at_timesteps": int(count) - 1,
           "hyperparams": {"n_envs": "1"},
           "normalization_folded": {"from": "vecnormalize.pkl", "clip_obs": 10.0, "min_std": 1e-6,
                                    "guarded": [], "obs_low": (mean - 10 * std).tolist(),
                                    "obs_high": (mean + 10 * std).tolist()}}
    (dest / "config.yml").write_text(yaml.safe_dump(cfg, sort_keys=False))
    return ref


def test_refold_repairs_an_old_fold_and_leaves_the_standard_suite_actions_unchanged(run, tmp_path):
    """``--refold`` from the record alone: the flap bounds guarded, the box inside the model; on
    standard-suite scenarios (tau_max = 2) the actions are the unfolded model's within 1e-5, in
    plain SB3 too, and off the training data plain SB3 equals the evaluation; a second refold
    changes nothing."""
    from stable_baselines3 import PPO

    from gym_libration.envs.vector import LibrationVectorEnv
    from gym_libration.suites.scenarios import load_scenarios

    d = tmp_path / "old"
    ref = _old_fold(run, d, count=1.4e7 + 1 + 1e-4)
    assert _plain_and_evaluation(d, "ppo", {"tau_max": 1.5}, seeds=(0,), steps=50) > 1e-3
    from agents.common.fold import main, refold

    assert main(["--refold", str(d)]) == 0  # python -m agents.common.fold --refold DIR
    rec = yaml.safe_load((d / "config.yml").read_text())["normalization_folded"]
    assert rec["guarded"] == CONST and rec["count"] == pytest.approx(1.4e7 + 1)
    new, plain = SB3Policy(d), PPO.load(d / "model.zip", device="cpu")
    scs = load_scenarios("standard")[::12]
    env = LibrationVectorEnv(len(scs), params=[s.params() for s in scs])
    obs, _ = env.reset(seed=0, options={"theta0": [s.theta0 for s in scs],
                                        "state": [s.initial_state() for s in scs]})
    for _ in range(60):
        a = ref.predict(obs)[0]
        np.testing.assert_allclose(new.predict(obs)[0], a, atol=1e-5)
        np.testing.assert_allclose(np.clip(plain.predict(obs, deterministic=True)[0], -1, 1), a,
                                   atol=1e-5)
        obs, *_ = env.step(a)
    for kw in ({"tau_max": 1.5}, {"disturbance": 3.0}):
        assert _plain_and_evaluation(d, "ppo", kw, seeds=(0,), steps=50) < 1e-5, kw
    w = [p.detach().clone() for p in new.model.policy.parameters()]
    cfg = (d / "config.yml").read_text()
    assert refold(d)["guarded"] == CONST
    assert (d / "config.yml").read_text() == cfg
    for p, q in zip(SB3Policy(d).model.policy.parameters(), w):
        assert bool((p.detach() == q).all())


def test_zoo_ship_writes_the_guarded_fold_with_the_clip_box_inside_the_model(run, tmp_path):
    """agents.zoo.ship's ``ship`` on an rl_zoo3 layout whose statistics hold the prior's residue
    on the flap bounds (as after a real run): guarded, box inside the saved model; plain SB3
    acts as the evaluation off the training data, and as the unfolded model on it."""
    import shutil

    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    from agents.common.fold import RMS_EPSILON
    from agents.zoo.ship import ship

    zoo = tmp_path / "logs" / "ppo" / "Libration-v0_1"
    (zoo / "Libration-v0").mkdir(parents=True)
    shutil.copy(run / "model.zip", zoo / "best_model.zip")
    norm = VecNormalize.load(str(run / "vecnormalize.pkl"),
                             DummyVecEnv([lambda: gym.make("Libration-v0")]))
    count = 1.4e7 + 1 + RMS_EPSILON
    norm.obs_rms.count = count
    norm.obs_rms.mean[CONST] = 2.0 * (count - RMS_EPSILON) / count
    norm.obs_rms.var[CONST] = RMS_EPSILON * 5.0 / count
    norm.save(zoo / "Libration-v0" / "vecnormalize_best.pkl")
    cfg = yaml.safe_load((run / "config.yml").read_text())
    (zoo / "Libration-v0" / "config.yml").write_text(yaml.safe_dump(cfg))
    (zoo / "Libration-v0" / "args.yml").write_text(yaml.safe_dump({"algo": "ppo", "seed": 0}))
    row = {"run": str(zoo), "algo": "ppo", "seed": 0, "timesteps": 14_000_000, "train_wall_s": 1.0,
           "selected_at_timesteps": 14_000_000, "env_kwargs": {}, "hyperparams": {},
           "validation": {}, "standard": {}}
    dest = ship(row, tmp_path / "shipped")
    rec = yaml.safe_load((dest / "config.yml").read_text())["normalization_folded"]
    assert rec["guarded"] == CONST and rec["obs_low"][CONST[0]] is None
    for kw in ({"tau_max": 1.5}, {"disturbance": 3.0}):
        assert _plain_and_evaluation(dest, "ppo", kw, seeds=(0,), steps=50) < 1e-5, kw
    unfolded, folded = SB3Policy(zoo / "best_model.zip"), SB3Policy(dest)
    x = _observations(unfolded.normalizer, np.random.default_rng(2), 64, 3.0)
    np.testing.assert_allclose(folded.predict(x)[0], unfolded.predict(x)[0], atol=2e-5)

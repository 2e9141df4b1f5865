"""agents/common/fold.py end to end: ``fold_run`` and ``python -m agents.common.fold`` give a model that acts
as the unfolded one (model + VecNormalize) in the training range and, thanks to the recorded
clip box, outside it; an entry constant in training (tau_max = 2) is guarded, not divided by
sqrt(eps) (0.4.0's first cut multiplied its weights by 1e4)."""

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
    # a tau_max the training never saw: no pre-activation near 1e4 (0.4.0's first cut)
    x = _observations(unfolded.normalizer, rng, 8, 1.0)
    x[:, CONST] = 2.5
    pre = _pre_activations(folded.model, np.clip(x, box["obs_low"], box["obs_high"]))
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


@pytest.mark.parametrize("algo", ["sac", "tqc", "crossq"])
def test_fold_normalization_of_the_off_policy_learners_acts_as_the_unfolded_one(algo):
    """SAC and TQC read the observation with a linear layer, CrossQ (sb3-contrib) with a batch
    renormalisation first, whose running statistics take the fold: on raw observations the
    folded actor and critics give what the unfolded ones give on ``(obs − mean)/std``."""
    import torch
    from sb3_contrib import TQC, CrossQ
    from stable_baselines3 import SAC

    from agents.common.fold import first_layers, fold_normalization

    cls = {"sac": SAC, "tqc": TQC, "crossq": CrossQ}[algo]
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
            a = model.policy.actor(t, deterministic=True)
            q = model.policy.critic(t, torch.as_tensor(act))
            q = q if isinstance(q, torch.Tensor) else torch.cat(q, dim=1)
        return a.numpy(), q.numpy()

    before = outputs(((raw - mean) / std).astype(np.float32))
    fold_normalization(model, mean, std)
    after = outputs(raw)
    np.testing.assert_allclose(after[0], before[0], atol=1e-4)
    np.testing.assert_allclose(after[1], before[1], rtol=1e-4, atol=1e-3)

"""``sb3:PATH`` finds the run's normalisation and config (model directory, checkpoint, rl_zoo3
layout) or refuses; loads by the recorded algorithm; one-line errors for corrupt files."""

import shutil
from collections import OrderedDict

import gymnasium as gym
import numpy as np
import pytest
import yaml

from gym_libration import observation as ob
from gym_libration.benchmark.policies import (
    ResidualPolicy,
    SB3Policy,
    make_policy,
    sb3_run_files,
    tuned_gains,
)
from gym_libration.cli import main

LAYOUT = {"dim": ob.OBS_DIM, "names": list(ob.NAMES)}


@pytest.fixture(scope="module")
def saved(tmp_path_factory):
    """One tiny normalised PPO model: ``model.zip`` and ``vecnormalize.pkl``."""
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    d = tmp_path_factory.mktemp("sb3")
    venv = VecNormalize(DummyVecEnv([lambda: gym.make("Libration-v0")]))
    model = PPO("MlpPolicy", venv, n_steps=32, batch_size=32, n_epochs=1, device="cpu", seed=0)
    model.learn(32)
    model.save(d / "model.zip")
    venv.obs_rms.mean[:] = 0.25  # recognisable statistics
    venv.save(d / "vecnormalize.pkl")
    return d


def _config(**extra):
    cfg = {"algo": "ppo", "normalize": {"norm_obs": True}, "observation": LAYOUT,
           "residual": "tuned-pd", "residual_gains": tuned_gains()["pd"], "residual_scale": 0.5,
           "residual_gate": 0.1}
    cfg.update(extra)
    return yaml.safe_dump(cfg)


def _checkpoint_run(saved, tmp_path):
    run = tmp_path / "runs" / "X"
    (run / "checkpoints").mkdir(parents=True)
    (run / "config.yml").write_text(_config())
    shutil.copy(saved / "model.zip", run / "checkpoints" / "rl_model_4096_steps.zip")
    shutil.copy(saved / "vecnormalize.pkl",
                run / "checkpoints" / "rl_model_vecnormalize_4096_steps.pkl")
    return run / "checkpoints" / "rl_model_4096_steps.zip"


def test_checkpoint_finds_the_run_config_and_its_vecnormalize(saved, tmp_path):
    ckpt = _checkpoint_run(saved, tmp_path)
    files = sb3_run_files(ckpt)
    assert files["config"] == ckpt.parent.parent / "config.yml"
    assert files["vecnormalize"].name == "rl_model_vecnormalize_4096_steps.pkl"
    pol = make_policy(f"sb3:{ckpt}")
    assert isinstance(pol, ResidualPolicy)  # the residual base is kept
    assert pol.learned.normalizer is not None
    np.testing.assert_allclose(pol.learned.normalizer.obs_rms.mean, 0.25)


def test_rl_zoo3_layout(saved, tmp_path):
    run = tmp_path / "logs" / "ppo" / "Libration-v0_1"
    (run / "Libration-v0").mkdir(parents=True)
    shutil.copy(saved / "model.zip", run / "Libration-v0.zip")
    shutil.copy(saved / "vecnormalize.pkl", run / "Libration-v0" / "vecnormalize.pkl")
    # rl_zoo3 writes OrderedDicts with yaml.dump (python/object tags) and the algo in args.yml
    (run / "Libration-v0" / "config.yml").write_text(yaml.dump(OrderedDict(
        [("n_envs", 8), ("normalize", "{'norm_obs': True, 'norm_reward': False}"),
         ("policy", "MlpPolicy")])))
    (run / "Libration-v0" / "args.yml").write_text(yaml.dump(OrderedDict(
        [("algo", "ppo"), ("env", "Libration-v0")])))
    for name in ("Libration-v0.zip", "best_model.zip"):
        if name == "best_model.zip":
            shutil.copy(saved / "model.zip", run / name)
        pol = make_policy(f"sb3:{run / name}")
        assert isinstance(pol, SB3Policy) and pol.algo == "ppo"
        np.testing.assert_allclose(pol.normalizer.obs_rms.mean, 0.25)


def test_a_directory_holding_model_zip_works(saved, tmp_path):
    d = tmp_path / "m"
    shutil.copytree(saved, d)
    (d / "config.yml").write_text(_config(residual=None))
    pol = make_policy(f"sb3:{d}")
    assert isinstance(pol, SB3Policy) and pol.normalizer is not None
    a, _ = pol.predict(np.zeros((3, ob.OBS_DIM), np.float32))
    assert a.shape == (3, 2)


def test_missing_config_or_vecnormalize_is_refused_with_how_to_pass_it(saved, tmp_path, capsys):
    bare = tmp_path / "bare"
    bare.mkdir()
    shutil.copy(saved / "model.zip", bare / "model.zip")
    assert main(["evaluate", "--policy", f"sb3:{bare / 'model.zip'}"]) == 2
    err = capsys.readouterr().err
    assert "no config.yml found" in err and "config=FILE,vecnormalize=FILE" in err
    assert len(err.strip().splitlines()) == 1
    (bare / "config.yml").write_text(_config())
    with pytest.raises(ValueError, match="records observation normalisation but no "
                                         "vecnormalize.pkl"):
        make_policy(f"sb3:{bare / 'model.zip'}")
    # named explicitly
    pol = make_policy(f"sb3:{bare / 'model.zip'},vecnormalize={saved / 'vecnormalize.pkl'}")
    np.testing.assert_allclose(pol.learned.normalizer.obs_rms.mean, 0.25)
    # a model trained without either
    pol = make_policy(f"sb3:{saved / 'model.zip'},config=none")
    assert isinstance(pol, SB3Policy) and pol.config == {}
    with pytest.raises(ValueError, match=r"unknown key\(s\) \['normalise'\]; allowed: "
                                         r"\['config', 'vecnormalize', 'algo'\]"):
        make_policy(f"sb3:{bare / 'model.zip'},normalise=yes")
    with pytest.raises(ValueError, match="option config= is given twice"):
        make_policy(f"sb3:{bare / 'model.zip'},config=none,config={saved / 'config.yml'}")


def test_loads_by_the_recorded_algo(saved, tmp_path):
    d = tmp_path / "m"
    shutil.copytree(saved, d)
    (d / "config.yml").write_text(_config(algo="sac", residual=None))
    with pytest.raises(ValueError, match="does not load as SAC"):
        make_policy(f"sb3:{d}")
    (d / "config.yml").write_text(_config(algo="dqn", residual=None))
    with pytest.raises(ValueError, match=r"algo='dqn' is not supported; allowed: "
                                         r"\['ppo', 'sac', 'td3', 'tqc', 'crossq'\]"):
        make_policy(f"sb3:{d}")
    (d / "config.yml").write_text(_config(algo="tqc", residual=None))  # sb3-contrib's, by name
    with pytest.raises(ValueError, match="does not load as TQC"):
        make_policy(f"sb3:{d}")


@pytest.mark.parametrize("algo", ["ppo", "sac", "td3", "tqc", "crossq"])
def test_a_zip_without_its_algo_recorded_loads_by_its_own_attributes(algo, tmp_path):
    """No config and no ``args.yml``: the algorithm is read from the zip's JSON data (TD3's
    target policy noise, TQC's dropped quantiles, CrossQ's policy delay with an entropy
    target, SAC's entropy target, PPO's clip range), and the policy acts as the model does."""
    from sb3_contrib import TQC, CrossQ
    from stable_baselines3 import PPO, SAC, TD3

    cls = {"ppo": PPO, "sac": SAC, "td3": TD3, "tqc": TQC, "crossq": CrossQ}[algo]
    model = cls("MlpPolicy", gym.make("Libration-v0"), device="cpu", seed=0,
                policy_kwargs={"net_arch": [16, 16]})
    model.save(tmp_path / "model.zip")
    pol = make_policy(f"sb3:{tmp_path / 'model.zip'},config=none")
    assert pol.algo == algo and type(pol.model) is cls
    obs = np.stack([gym.make("Libration-v0").reset(seed=s)[0] for s in range(4)])
    np.testing.assert_allclose(pol.predict(obs)[0],
                               np.clip(model.predict(obs, deterministic=True)[0], -1, 1), atol=1e-6)


@pytest.mark.parametrize("name,content,fragment", [
    ("vecnormalize.pkl", b"not a pickle", "does not load as SB3's VecNormalize"),
    ("config.yml", b"algo: [ppo\n", "is not valid YAML"),
    ("config.yml", b"- a\n- b\n", "must hold a mapping"),
])
def test_corrupt_files_get_one_line(saved, tmp_path, capsys, name, content, fragment):
    d = tmp_path / "m"
    shutil.copytree(saved, d)
    (d / "config.yml").write_text(_config(residual=None))
    (d / name).write_bytes(content)
    assert main(["evaluate", "--policy", f"sb3:{d}", "--scenarios", "standard"]) == 2
    err = capsys.readouterr().err
    assert fragment in err and len(err.strip().splitlines()) == 1


def test_layouts_of_earlier_releases_load_through_the_rename_map(saved, tmp_path):
    """0.4.0 renamed cycle_dpsi_angle/_rate (Δψ, not the pitch rate "dpsi") to
    cycle_psi_angle/_rate: a config.yml with the old names, such as the shipped agents' one,
    still loads; an unknown name is still refused."""
    from pathlib import Path

    import agents

    old = [{v: k for k, v in ob.RENAMED.items()}.get(n, n) for n in ob.NAMES]
    assert old != list(ob.NAMES) and "cycle_dpsi_angle" in old
    assert ob.NAMES[ob.CYC_PSI] == "cycle_psi_angle" and ob.NAMES[ob.CYC_DPSI] == "cycle_psi_rate"
    assert ob.same_layout({"dim": ob.OBS_DIM, "names": old}) and ob.same_layout(ob.layout())
    for algo in ("ppo", "sac"):
        shipped = yaml.safe_load((Path(agents.__file__).parent / "trained" / algo
                                  / "config.yml").read_text())["observation"]
        assert ob.same_layout(shipped), algo
    d = tmp_path / "m"
    shutil.copytree(saved, d)
    cfg = yaml.safe_load(_config(residual=None, residual_gains=None))
    cfg["observation"] = {"dim": ob.OBS_DIM, "names": old}
    (d / "config.yml").write_text(yaml.safe_dump(cfg))
    assert isinstance(make_policy(f"sb3:{d}"), SB3Policy)
    cfg["observation"]["names"] = old[:-1] + ["something_else"]
    (d / "config.yml").write_text(yaml.safe_dump(cfg))
    with pytest.raises(ValueError, match="observation layout"):
        make_policy(f"sb3:{d}")


def test_rl_zoo3_python_name_tags_are_read_and_other_python_tags_refused(saved, tmp_path):
    """rl_zoo3 writes ``policy_kwargs`` given on its command line with ``!!python/name:`` tags;
    names under torch.nn and stable_baselines3 are read (as names, never imported), any
    other Python tag is refused with the file, the tag and the rule."""
    import torch

    run = tmp_path / "logs" / "ppo" / "Libration-v0_1"
    (run / "Libration-v0").mkdir(parents=True)
    shutil.copy(saved / "model.zip", run / "Libration-v0.zip")
    shutil.copy(saved / "vecnormalize.pkl", run / "Libration-v0" / "vecnormalize.pkl")
    hp = OrderedDict([("normalize", "{'norm_obs': True, 'norm_reward': False}"),
                      ("policy_kwargs", {"activation_fn": torch.nn.Tanh, "net_arch": [8]})])
    text = yaml.dump(hp)  # what the zoo's yaml.dump writes
    assert "!!python/name:torch.nn.modules.activation.Tanh" in text
    (run / "Libration-v0" / "config.yml").write_text(text)
    (run / "Libration-v0" / "args.yml").write_text(yaml.dump(OrderedDict(
        [("algo", "ppo"), ("env", "Libration-v0"), ("vec_env", "dummy"),
         ("hyperparams", {"policy_kwargs": {"activation_fn": torch.nn.ReLU}})])))
    pol = make_policy(f"sb3:{run / 'Libration-v0.zip'}")
    assert pol.config["policy_kwargs"]["activation_fn"] == "torch.nn.modules.activation.Tanh"
    a, _ = pol.predict(np.zeros((2, ob.OBS_DIM), np.float32))
    assert a.shape == (2, 2)
    for tag in ("!!python/name:os.system ''", "!!python/object/apply:os.system ['true']",
                "!!python/object/new:torch.nn.Tanh {}", "!!python/module:os ''"):
        (run / "Libration-v0" / "config.yml").write_text(f"normalize: false\nx: {tag}\n")
        with pytest.raises(ValueError, match=r"config\.yml .*refusing the tag !!python/.*"
                                             r"torch\.nn"):
            make_policy(f"sb3:{run / 'Libration-v0.zip'}")

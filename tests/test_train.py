"""agents/cloning/train.py: short PPO and SAC runs train, save, reload and evaluate; resume continues a
checkpoint; bad inputs are clear errors."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest
import yaml

from agents.cloning import experiment as ex
from agents.cloning import train as tr
from agents.cloning.residual import ResidualActionVecEnv, tuned_gains
from agents.common.hyperparams import (
    HYPERPARAMS_DIR,
    load_hyperparams,
    parse_expression,
    split_hyperparams,
)
from agents.common.records import REPO
from gym_libration.benchmark.evaluation import evaluate
from gym_libration.benchmark.policies import ResidualPolicy, base_controller
from gym_libration.benchmark.sb3_models import load_sb3_policy
from gym_libration.envs.version import ENV_VERSION
from gym_libration.observation import OBS_DIM
from gym_libration.suites.scenarios import load_scenarios

SMALL = {
    "ppo": {"n_envs": 4, "n_timesteps": 1024, "policy": "MlpPolicy",
            "normalize": "{'norm_obs': True, 'norm_reward': True}", "n_steps": 128,
            "batch_size": 128, "n_epochs": 1,
            "policy_kwargs": "dict(net_arch=dict(pi=[16], vf=[16]))",
            "env_kwargs": "dict(randomize='suite')", "residual": None,
            "bc_teacher": "tuned-tracking-pd", "bc_rounds": 2, "bc_steps": 512, "bc_epochs": 1,
            "actor_freeze_steps": 256, "bc_anchor_steps": 1, "eval_freq": 512},
    "sac": {"n_envs": 4, "n_timesteps": 600, "policy": "MlpPolicy",
            "normalize": "{'norm_obs': True, 'norm_reward': False}", "buffer_size": 2000,
            "batch_size": 64, "learning_starts": 200, "gradient_steps": 1,
            "policy_kwargs": "dict(net_arch=[16])", "env_kwargs": "dict(randomize=True)",
            "residual": None, "bc_teacher": "tuned-tracking-pd", "bc_rounds": 1,
            "bc_steps": 256, "bc_epochs": 1, "actor_freeze_steps": 200, "eval_freq": 300},
    "ppo-residual": {"n_envs": 4, "n_timesteps": 1024, "policy": "MlpPolicy",
                     "normalize": "{'norm_obs': True, 'norm_reward': True}", "n_steps": 128,
                     "batch_size": 128, "n_epochs": 1,
                     "policy_kwargs": "dict(net_arch=dict(pi=[16], vf=[16]))",
                     "env_kwargs": "dict(randomize=True)", "residual": "tuned-pd",
                     "residual_scale": 0.5, "residual_gate": 0.1, "eval_freq": 512},
}
FEW = load_scenarios("standard")[:3]


def _hp_file(tmp_path: Path, variant: str) -> Path:
    f = tmp_path / f"{variant}.yml"
    f.write_text(yaml.safe_dump({"Libration-v0": SMALL[variant]}))
    return f


@pytest.mark.slow
@pytest.mark.parametrize("variant", ["ppo", "sac", "ppo-residual"])
def test_short_run_trains_saves_reloads_and_evaluates(tmp_path: Path, variant: str) -> None:
    """A pure agent (warm-started by behaviour cloning) or the residual variant."""
    algo = variant.split("-")[0]
    out = tmp_path / "run"
    steps = SMALL[variant]["n_timesteps"]
    rc = tr.main(["--algo", algo, "--timesteps", str(steps), "--seed", "3", "--out", str(out),
                  "--hyperparams", str(_hp_file(tmp_path, variant)), "--no-progress"])
    assert rc == 0
    for folder in (out / "best", out / "final"):
        for name in ("model.zip", "config.yml", "args.yml", "versions.yml", "vecnormalize.pkl"):
            assert (folder / name).is_file(), folder / name
    cfg = yaml.safe_load((out / "best" / "config.yml").read_text())
    assert cfg["algo"] == algo and cfg["seed"] == 3 and cfg["observation"]["dim"] == OBS_DIM
    assert cfg["observation"]["names"][14:16] == ["cycle_psi_angle", "cycle_psi_rate"]
    assert cfg["env_version"] == ENV_VERSION
    assert yaml.safe_load((out / "best" / "args.yml").read_text())["seed"] == 3
    assert "stable_baselines3" in yaml.safe_load((out / "final" / "versions.yml").read_text())
    history = (out / "evaluations.csv").read_text().splitlines()
    assert len(history) >= 3  # header, the untrained model, at least one trained evaluation
    assert list((out / "checkpoints").glob("rl_model_*_steps.zip"))
    assert list((out / "tb").rglob("events.out.tfevents.*"))
    assert cfg["pure"] == (SMALL[variant]["residual"] is None)
    if cfg["pure"]:
        assert cfg["warm_start"]["teacher"] == "tuned-tracking-pd" and (out / "bc.json").is_file()
    pol = load_sb3_policy(out / "best")
    assert isinstance(pol, ResidualPolicy) == (SMALL[variant]["residual"] is not None)
    res = evaluate(pol, FEW)
    assert len(res["scenarios"]) == 3
    assert all(math.isfinite(r["control_effort"]) for r in res["scenarios"])


@pytest.mark.slow
def test_resume_continues_from_a_checkpoint(tmp_path: Path) -> None:
    hp = _hp_file(tmp_path, "ppo")
    out = tmp_path / "run"
    ex.train("ppo", "Libration-v0", 512, 0, out, hyperparams=hp, progress_bar=False,
             checkpoint_freq=512)
    ckpt = out / "checkpoints" / "rl_model_512_steps.zip"
    assert ckpt.is_file() and ex.checkpoint_sibling(ckpt, "vecnormalize").is_file()
    ex.train("ppo", "Libration-v0", 1024, 0, out, resume=ckpt, hyperparams=hp,
             progress_bar=False, checkpoint_freq=512)
    from stable_baselines3 import PPO

    assert PPO.load(out / "final" / "model.zip", device="cpu").num_timesteps >= 1024


def test_residual_wrapper_with_a_zero_correction_is_the_base_law() -> None:
    from gym_libration.envs.sb3 import LibrationSB3VecEnv

    gains = tuned_gains("tuned-pd")
    base = base_controller("tuned-pd", gains)
    venv = ResidualActionVecEnv(LibrationSB3VecEnv(2, randomize=True), base, 0.5, 0.1)
    venv.seed(1)
    obs = venv.reset()
    zero = np.zeros((2, 2), np.float32)
    venv.step_async(zero)  # a zero correction is exactly the base law
    ref = LibrationSB3VecEnv(2, randomize=True)
    ref.seed(1)
    ref_obs = ref.reset()
    np.testing.assert_array_equal(obs, ref_obs)
    ref.step_async(base.predict(ref_obs)[0])
    np.testing.assert_allclose(venv.step_wait()[0], ref.step_wait()[0])


def test_hyperparameter_files_are_zoo_format() -> None:
    """The env-id entry holds only what rl_zoo3 consumes itself or passes to the SB3
    constructor (which rejects unknown keywords); the script's keys sit in their section."""
    import inspect

    from stable_baselines3 import PPO, SAC

    from agents.common.hyperparams import SCRIPT_KEYS

    zoo_own = {"n_envs", "n_timesteps", "policy", "normalize", "frame_stack", "env_wrapper",
               "callback", "vec_env_wrapper", "env_kwargs"}
    for algo, cls in (("ppo", PPO), ("sac", SAC)):
        raw = yaml.safe_load((HYPERPARAMS_DIR / f"{algo}.yml").read_text())
        ctor = set(inspect.signature(cls).parameters)
        assert set(raw["Libration-v0"]) - zoo_own <= ctor
        # the zoo entry trains from scratch: no teacher, cloning, residual law or script key
        entry = raw["Libration-v0"]
        assert not set(entry) & (set(SCRIPT_KEYS) - zoo_own), algo
        assert not [k for k in entry if k.startswith("bc_") or "teacher" in k], algo
        assert isinstance(entry["env_kwargs"], dict) and entry["env_kwargs"]["randomize"] == "suite"
        assert "residual" in raw["agents.train"]["Libration-v0"]
        hp = load_hyperparams(algo, "Libration-v0")
        assert {"n_envs", "n_timesteps", "policy", "policy_kwargs", "normalize"} <= set(hp)
        assert isinstance(hp["policy_kwargs"], str)  # an expression string, as the zoo keeps it
        script, kwargs = split_hyperparams(hp)
        assert isinstance(kwargs["policy_kwargs"], dict) and "n_envs" not in kwargs
        assert script["env_kwargs"]["randomize"] == "suite"
        assert script["residual"] is None and script["bc_teacher"] == "tuned-tracking-pd"


@pytest.mark.parametrize("algo", ["ppo", "sac"])
def test_the_effective_settings_of_the_zoo_and_of_agents_train(algo: str) -> None:
    """One file, two readers, each holding what it trains with: rl_zoo3 the entry alone
    (its env keywords: shaping weight 20.0 and the observation without the change over the last
    orbit for PPO, 20.0 and an action cost 32.0 for SAC; its callback and the native vector
    env); agents.cloning.train the entry without the zoo-only
    keys, its section's keys replacing the entry's whole, ``env_kwargs`` included (so the env's
    default shaping weight 0.2 and no action cost)."""
    import inspect

    import gymnasium as gym
    from stable_baselines3 import PPO, SAC

    from agents.common.hyperparams import ZOO_ONLY_KEYS
    from gym_libration.envs.reward import RW_ACTION, RW_SHAPING

    raw = yaml.safe_load((HYPERPARAMS_DIR / f"{algo}.yml").read_text())
    entry, section = raw["Libration-v0"], raw["agents.train"]["Libration-v0"]
    zoo_kwargs = {"ppo": {"randomize": "suite", "shaping_weight": 20.0, "cycle_observation": "off"},
                  "sac": {"randomize": "suite", "shaping_weight": 20.0, "action_cost": 32.0}}[algo]
    assert entry["env_kwargs"] == zoo_kwargs
    assert entry["callback"] and entry["vec_env_wrapper"] == "gym_libration.envs.sb3.native_vec_env"
    script, kwargs = split_hyperparams(load_hyperparams(algo, "Libration-v0"))
    assert script["env_kwargs"] == {"randomize": "suite"}
    zoo_env = gym.make("Libration-v0", **entry["env_kwargs"]).unwrapped
    train_env = gym.make("Libration-v0", **script["env_kwargs"]).unwrapped
    assert zoo_env.config.reward_weights[RW_SHAPING] == zoo_kwargs["shaping_weight"]
    assert zoo_env.config.reward_weights[RW_ACTION] == zoo_kwargs.get("action_cost", 0.0)
    assert train_env.config.reward_weights[RW_SHAPING] == 0.2
    assert train_env.config.reward_weights[RW_ACTION] == 0.0
    assert zoo_env.cycle_observation == zoo_kwargs.get("cycle_observation", "orbit")
    assert train_env.cycle_observation == "orbit"
    assert not set(kwargs) & set(ZOO_ONLY_KEYS)
    assert set(kwargs) <= set(inspect.signature({"ppo": PPO, "sac": SAC}[algo]).parameters)
    for key, value in section.items():  # every key the section states is used as stated
        got = script[key] if key in script else kwargs[key]
        assert got == value or parse_expression(value) == got, key
    for key in set(entry) - set(section) - set(ZOO_ONLY_KEYS) - {"env_kwargs"}:
        got = script[key] if key in script else kwargs[key]
        assert got == entry[key] or parse_expression(entry[key]) == got, key


@pytest.mark.parametrize("argv, match", [
    (["--algo", "dqn"], "algo='dqn' is not supported"),
    (["--algo", "ppo", "--env", "CartPole-v1"], "env='CartPole-v1' is not supported"),
    (["--algo", "ppo", "--timesteps", "0"], "timesteps=0"),
    (["--algo", "ppo", "--eval-freq", "0"], "eval_freq=0 must be a whole number in [1, inf)"),
    (["--algo", "ppo", "--eval-freq", "-5"], "eval_freq=-5 must be a whole number in [1, inf)"),
    (["--algo", "ppo", "--resume", "/no/such/rl_model_1_steps.zip"], "not found"),
])
def test_bad_training_inputs_exit_2(tmp_path: Path, capsys: pytest.CaptureFixture,
                                    argv: list[str], match: str) -> None:
    assert tr.main(argv + ["--out", str(tmp_path / "x"), "--no-progress"]) == 2
    assert match in capsys.readouterr().err


def test_bad_hyperparameter_inputs(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="no entry for env"):
        load_hyperparams("ppo", "Pendulum-v1")
    with pytest.raises(ValueError, match="cannot evaluate"):
        parse_expression("dict(net_arch=[64,")
    with pytest.raises(ValueError, match="cannot evaluate"):
        parse_expression("__import__('os')")
    bad = tmp_path / "ppo.yml"
    bad.write_text(yaml.safe_dump({"Libration-v0": {**SMALL["ppo"], "residual": "lqr"}}))
    with pytest.raises(ValueError, match="residual='lqr'"):
        load_hyperparams("ppo", "Libration-v0", bad)


def test_missing_model_is_a_clear_error(tmp_path: Path) -> None:
    with pytest.raises(FileNotFoundError, match="has no model.zip"):
        load_sb3_policy(tmp_path)
    with pytest.raises(FileNotFoundError, match="not found"):
        load_sb3_policy(tmp_path / "nothing.zip")


def test_run_seeds_draw_disjoint_episode_streams() -> None:
    """Consecutive run seeds must not share env members (SB3's seed + i would)."""
    first = {s: ex.make_vec_env("Libration-v0", 4, s, {"randomize": True}).reset()
             for s in (1, 2)}
    again = ex.make_vec_env("Libration-v0", 4, 1, {"randomize": True}).reset()
    np.testing.assert_array_equal(first[1], again)  # reproducible
    assert not np.isin(first[1][:, 9], first[2][:, 9]).any()  # K of every member differs


def test_model_for_another_observation_layout_is_a_clear_error(tmp_path: Path) -> None:
    import shutil

    shipped = REPO / "agents" / "trained" / "ppo"
    shutil.copytree(shipped, tmp_path / "ppo")
    cfg_file = tmp_path / "ppo" / "config.yml"
    cfg = yaml.safe_load(cfg_file.read_text())
    cfg["observation"] = {"dim": 11, "names": cfg["observation"]["names"][:-1]}
    cfg_file.write_text(yaml.safe_dump(cfg))
    with pytest.raises(ValueError, match="observation layout"):
        load_sb3_policy(tmp_path / "ppo")


def test_model_of_another_env_version_is_refused(tmp_path: Path) -> None:
    import shutil

    shipped = REPO / "agents" / "trained" / "ppo"
    assert yaml.safe_load((shipped / "config.yml").read_text())["env_version"] == ENV_VERSION
    shutil.copytree(shipped, tmp_path / "ppo")
    cfg_file = tmp_path / "ppo" / "config.yml"
    cfg = yaml.safe_load(cfg_file.read_text())
    for other in ("0.1.0", "1.0"):
        cfg["env_version"] = other
        cfg_file.write_text(yaml.safe_dump(cfg))
        with pytest.raises(ValueError, match=f"version '{re.escape(other)}'.*retrain"):
            load_sb3_policy(tmp_path / "ppo")
    del cfg["env_version"]  # not recorded (an rl_zoo3 run): loads
    cfg_file.write_text(yaml.safe_dump(cfg))
    assert load_sb3_policy(tmp_path / "ppo") is not None


def test_residual_gate_scales_the_correction_near_the_equilibrium() -> None:
    from gym_libration import observation as ob
    from gym_libration.benchmark.policies import compose, gate

    obs = np.zeros((4, ob.OBS_DIM))
    obs[0, [ob.DEV_PSI, ob.DPSI]] = 0.03, 0.04  # |x| = 0.05: half the gate radius
    obs[1, [ob.PHI, ob.DPHI]] = 0.3, 0.4  # |x| = 0.5: outside it
    obs[3, ob.K] = 5.0  # entries outside (dev_psi, dpsi, phi, dphi) do not count
    np.testing.assert_allclose(gate(obs, 0.1)[:, 0], [0.5, 1.0, 0.0, 0.0])
    np.testing.assert_allclose(gate(obs, 0.0)[:, 0], 1.0)  # no gate
    assert gate(obs[0], 0.1).shape == (1,)
    a = compose(np.zeros((4, 2)), np.full((4, 2), 0.8), 0.5, gate(obs, 0.1))
    np.testing.assert_allclose(a, [[0.2, 0.2], [0.4, 0.4], [0, 0], [0, 0]], atol=1e-7)


def test_residual_wrapper_gates_a_nonzero_correction() -> None:
    from gym_libration.benchmark.policies import compose, gate
    from gym_libration.envs.sb3 import LibrationSB3VecEnv

    gains = tuned_gains("tuned-pd")
    base = base_controller("tuned-pd", gains)
    kw = {"disturbance": 0.03}  # starts inside the gate radius 0.1: the gate is below 1
    venv = ResidualActionVecEnv(LibrationSB3VecEnv(2, **kw), base, 0.5, 0.1)
    venv.seed(3)
    obs = venv.reset()
    g = gate(obs, 0.1)
    assert np.all(g < 0.9)
    corr = np.array([[1.0, -1.0], [-0.6, 0.4]], np.float32)
    venv.step_async(corr)
    got = venv.step_wait()[0]
    outs = {}
    for name, w in (("gated", g), ("ungated", 1.0)):
        ref = LibrationSB3VecEnv(2, **kw)
        ref.seed(3)
        ref_obs = ref.reset()
        ref.step_async(compose(base.predict(ref_obs)[0], corr, 0.5, w))
        outs[name] = ref.step_wait()[0]
    np.testing.assert_allclose(got, outs["gated"], rtol=1e-6, atol=1e-6)
    assert np.abs(got - outs["ungated"]).max() > 1e-4  # the gate changed the action


def test_train_is_an_experiment_of_named_steps(tmp_path: Path, monkeypatch) -> None:
    """train() is a thin entry point over Experiment (rl-baselines3-zoo's shape): the
    arguments are checked at construction, run() calls the steps in order."""
    with pytest.raises(ValueError, match="timesteps=0"):
        ex.Experiment("ppo", "Libration-v0", 0, 0, tmp_path)
    with pytest.raises(ValueError, match="algo="):
        ex.Experiment("dqn", "Libration-v0", 10, 0, tmp_path)
    with pytest.raises(FileNotFoundError, match="resume checkpoint"):
        ex.Experiment("ppo", "Libration-v0", 10, 0, tmp_path, resume=tmp_path / "no.zip")
    calls = []
    steps = ("setup", "write_config", "create_env", "create_model", "warm_start", "learn")
    for name in steps:
        monkeypatch.setattr(ex.Experiment, name, lambda self, n=name: calls.append(n))
    monkeypatch.setattr(ex.Experiment, "save", lambda self: calls.append("save") or self.out)
    assert ex.train("ppo", "Libration-v0", 10, 0, tmp_path / "run") == tmp_path / "run"
    assert calls == [*steps, "save"]


@pytest.mark.parametrize("mode", ["NextStep", "Disabled", "bogus", 3])
def test_sb3_adapter_refuses_an_autoreset_mode_it_does_not_run(mode) -> None:
    """0.3.0 dropped the keyword silently and ran SameStep anyway."""
    from gymnasium.vector import AutoresetMode

    from gym_libration.envs.sb3 import LibrationSB3VecEnv

    with pytest.raises(ValueError, match="autoreset_mode=.*SameStep"):
        LibrationSB3VecEnv(2, autoreset_mode=mode)
    for ok in ("SameStep", AutoresetMode.SAME_STEP):
        venv = LibrationSB3VecEnv(2, autoreset_mode=ok)
        assert venv.venv.metadata["autoreset_mode"] == AutoresetMode.SAME_STEP

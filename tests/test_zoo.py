"""The README's rl-baselines3-zoo commands train and watch an agent with the project's
hyperparameters (``agents/hyperparams/ppo.yml``), not the zoo's defaults.

The commands are read from the README's zoo block and run as written, in a temporary directory
that links ``agents/``, with a tiny budget appended (2 members, 256 steps, one evaluation on two
validation scenarios; the zoo's last ``-n`` / ``-params`` / ``--eval-*`` win) and a
``policy_kwargs`` override on the command line, which rl_zoo3 saves with ``!!python/name:``
tags. The test then reads the configuration rl_zoo3 saved beside the model, compares it with the
project's YAML entry, and evaluates the zoo's best model as the README says.
"""

from __future__ import annotations

import json
import os
import shlex
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from test_docs import extract_blocks

ROOT = Path(__file__).resolve().parents[1]
#: What the test appends to the documented commands: a budget of seconds, not hours.
TINY = {"train": ["-n", "256", "-params", "n_envs:2", "n_steps:64", "batch_size:64",
                  "policy_kwargs:dict(net_arch=[16], activation_fn=th.nn.ReLU)",
                  "--eval-freq", "128", "--n-eval-envs", "2", "--eval-episodes", "2",
                  "--eval-env-kwargs", "score_suite:'EVAL_FILE'", "FORMS", "--seed", "0"],
        "enjoy": ["-n", "700"]}  # one 5-orbit episode (600 steps) ends
#: Keys the tiny budget overrides (all others must be the project's values).
OVERRIDDEN = {"n_envs", "n_steps", "batch_size", "n_timesteps", "policy_kwargs"}


def documented_commands() -> list[list[str]]:
    """The README's zoo block as argv lists (continuation lines joined)."""
    for _, lang, code, _ in extract_blocks((ROOT / "README.md").read_text()):
        if lang == "bash" and "rl_zoo3.train" in code:
            return [shlex.split(line) for line in code.replace("\\\n", " ").splitlines() if line.strip()]
    raise AssertionError("README.md has no bash block with `python -m rl_zoo3.train`")


def eval_env_kwargs(argv: list[str]) -> list[str]:
    """The ``key:value`` items of a command's ``--eval-env-kwargs``."""
    i = argv.index("--eval-env-kwargs") + 1
    out = []
    while i < len(argv) and not argv[i].startswith("-"):
        out.append(argv[i])
        i += 1
    return out


def form_items(entry: dict) -> list[str]:
    """The ``--eval-env-kwargs`` items that make the eval env observe as the entry's env (one
    per observation form keyword: ``phase_observation``, ``cycle_observation``)."""
    from gym_libration.observation import DEFAULT_FORMS

    kw = entry.get("env_kwargs") or {}
    return [f"{k}:'{kw.get(k, v)}'" for k, v in DEFAULT_FORMS.items()]


def _run(argv: list[str], cwd: Path) -> subprocess.CompletedProcess:
    env = dict(os.environ)
    env["PATH"] = f"{Path(sys.executable).parent}{os.pathsep}{env.get('PATH', '')}"
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(ROOT), env.get("PYTHONPATH")]))
    if argv[0] == "python":
        argv = [sys.executable, *argv[1:]]
    r = subprocess.run(argv, cwd=cwd, env=env, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, f"{shlex.join(argv)}\n{r.stdout[-2000:]}\n{r.stderr[-3000:]}"
    return r


@pytest.mark.slow
def test_documented_zoo_commands_use_the_project_hyperparameters(tmp_path):
    train, enjoy, evaluate = documented_commands()
    assert train[:3] == ["python", "-m", "rl_zoo3.train"] and enjoy[:3] == ["python", "-m", "rl_zoo3.enjoy"]
    project = yaml.safe_load((ROOT / "agents" / "hyperparams" / "ppo.yml").read_text())["Libration-v0"]
    # the eval env scores the validation suite and observes as the training env does
    assert "score_suite:'validation'" in eval_env_kwargs(train)
    for key, item in zip(("phase_observation", "cycle_observation"), form_items(project)):
        if key in (project.get("env_kwargs") or {}):
            assert item in eval_env_kwargs(train)
    (tmp_path / "agents").symlink_to(ROOT / "agents", target_is_directory=True)
    from gym_libration.suites.scenarios import load_scenarios

    eval_file = tmp_path / "two.json"  # two validation scenarios with best known times
    eval_file.write_text(json.dumps([s.to_dict() for s in load_scenarios("validation")[:2]]))
    tiny = [b for a in TINY["train"] for b in (
        form_items(project) if a == "FORMS" else [a.replace("EVAL_FILE", str(eval_file))])]

    out = _run(train + tiny, tmp_path).stdout
    assert "Loading hyperparameters from: agents/hyperparams/ppo.yml" in out
    assert "Using 'default' hyperparameters" not in out
    run = tmp_path / "logs" / "ppo" / "Libration-v0_1"
    text = (run / "Libration-v0" / "config.yml").read_text()
    assert "!!python/name:torch.nn.modules.activation.ReLU" in text  # the zoo's own tag
    saved = yaml.unsafe_load(text)  # written here
    assert set(saved) == set(project)
    for key in set(project) - OVERRIDDEN:
        assert saved[key] == project[key], key
    assert saved["n_envs"] == 2  # the tiny budget reached the zoo, after the project's entry
    args = yaml.unsafe_load((run / "Libration-v0" / "args.yml").read_text())
    assert args["env_kwargs"] is None  # the YAML entry's env_kwargs: from scratch, no teacher
    assert saved["env_kwargs"] == project["env_kwargs"]
    assert (run / "best_model.zip").is_file() and (run / "evaluations.npz").is_file()
    # the best model's own statistics (agents.common.callbacks.BestVecNormalize), read with it
    from gym_libration.benchmark.sb3_models import sb3_run_files

    best_stats = run / "Libration-v0" / "vecnormalize_best.pkl"
    assert best_stats.is_file()
    assert sb3_run_files(run / "best_model.zip")["vecnormalize"] == best_stats
    assert sb3_run_files(run / "Libration-v0.zip")["vecnormalize"].name == "vecnormalize.pkl"

    out = _run(enjoy + TINY["enjoy"], tmp_path).stdout
    assert f"Loading {Path('logs/ppo/Libration-v0_1/best_model.zip')}" in out
    assert "Mean episode length" in out

    assert evaluate[:3] == ["libration", "evaluate", "--policy"]
    assert evaluate[3] == "sb3:logs/ppo/Libration-v0_1/best_model.zip"
    report = json.loads(_run(evaluate + ["--json"], tmp_path).stdout)
    assert report["summary"]["n_scenarios"] == 50
    assert 0.0 <= report["summary"]["optimality_score"] <= 1.0

    from agents.zoo.ship import seed_row

    row = seed_row(run)  # the per-seed record of agents.zoo.ship, from the zoo's files
    assert row["algo"] == "ppo" and row["seed"] == 0 and row["eval_suite"] == str(eval_file)
    assert row["curve"]["timesteps"] == [128, 256] and row["train_wall_s"] is not None
    assert row["standard"]["optimality_score"] == report["summary"]["optimality_score"]


def _train_tiny(tmp_path: Path, folder: str, *extra: str) -> Path:
    """The README's PPO command with a small budget (4 members, 4 rollouts, 2 evaluations on
    two validation scenarios), into ``tmp_path/folder``; the run directory."""
    train = documented_commands()[0]
    eval_file = tmp_path / "two.json"
    if not eval_file.exists():
        from gym_libration.suites.scenarios import load_scenarios

        eval_file.write_text(json.dumps([s.to_dict() for s in load_scenarios("validation")[:2]]))
    if not (tmp_path / "agents").exists():
        (tmp_path / "agents").symlink_to(ROOT / "agents", target_is_directory=True)
    argv = train + ["-n", "1024", "-params", "n_envs:4", "n_steps:64", "batch_size:64", *extra,
                    "--eval-freq", "512", "--n-eval-envs", "2", "--eval-episodes", "2",
                    "--eval-env-kwargs", f"score_suite:'{eval_file}'",
                    *form_items(yaml.safe_load((ROOT / "agents" / "hyperparams" / "ppo.yml")
                                               .read_text())["Libration-v0"]), "--seed", "5",
                    "--log-folder", folder]
    out = _run(argv, tmp_path).stdout
    assert "ep_rew_mean" in out  # episode statistics reach the zoo's logger
    return tmp_path / folder / "ppo" / "Libration-v0_1"


@pytest.mark.slow
def test_native_vec_env_wrapper_gives_the_dummy_vec_env_learning_curve(tmp_path):
    """The entry's ``vec_env_wrapper`` (the native vector env) and the zoo's own DummyVecEnv of
    single envs (``vec_env_wrapper:None``): same seed, same settings, the same curve."""
    import numpy as np
    import torch
    from stable_baselines3 import PPO

    project = yaml.safe_load((ROOT / "agents" / "hyperparams" / "ppo.yml").read_text())
    assert project["Libration-v0"]["vec_env_wrapper"] == "gym_libration.envs.sb3.native_vec_env"
    native = _train_tiny(tmp_path, "native")
    dummy = _train_tiny(tmp_path, "dummy", "vec_env_wrapper:None")
    a, b = np.load(native / "evaluations.npz"), np.load(dummy / "evaluations.npz")
    assert list(a["timesteps"]) == list(b["timesteps"]) == [512, 1024]
    np.testing.assert_array_equal(a["results"], b["results"])
    pa = PPO.load(native / "Libration-v0.zip", device="cpu").policy.state_dict()
    pb = PPO.load(dummy / "Libration-v0.zip", device="cpu").policy.state_dict()
    assert all(torch.equal(pa[k], pb[k]) for k in pa)  # the same learner, step for step
    rows = (native / "0.monitor.csv").read_text().splitlines()
    assert len(rows) > 2 and rows[1] == "r,l,t"  # VecMonitor: one file, finished episodes
    assert [p.name for p in native.glob("*.monitor.csv")] == ["0.monitor.csv"]

"""Training throughput and reset cost, for ``scripts/benchmark.py --training``.

* PPO's whole ``learn`` loop (rollouts through the SB3 adapter of the native vector env, and
  the gradient updates) in env-steps/s, with the shipped configuration (256 members, n_steps
  64, batch 4096, 5 epochs, one torch thread) side by side with the 16-member configuration
  of earlier releases (n_steps 256, batch 512, 10 epochs) in the same run;
* PPO's ``learn`` loop as the README's from-scratch command runs it: the model and env stack
  that rl_zoo3's ``ExperimentManager`` builds from the ``Libration-v0`` entry of
  ``agents/hyperparams/ppo.yml`` (256 members, n_steps 64, batch 4096, 10 epochs, 64×64),
  whose ``vec_env_wrapper`` puts the native vector env under the zoo's ``VecNormalize``;
  side by side with the same entry on the zoo's own ``DummyVecEnv`` of 256 single envs
  (``vec_env_wrapper: None``) and with the reference, the same PPO built directly on
  ``LibrationSB3VecEnv`` under SB3's ``VecNormalize``;
* SAC's ``learn`` loop with the shipped configuration (64 members, 4 gradient steps of 512 per
  vector step) against 16 members with 2 gradient steps;
* the reference motion's cost per reset: a solve (cache cleared) and a cached lookup.

Usage: ``python scripts/bench_training.py [--json]`` (or through ``benchmark.py --training``).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from gym_libration.inputs import parse_once

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))  # the repository's agents/ (not installed)


def ppo_rate(n_envs: int, n_steps: int, batch_size: int, n_epochs: int, updates: int,
             hidden: int = 128) -> dict:
    """Env-steps/s of ``PPO.learn`` over ``updates`` rollouts (after one warm-up rollout), on
    the native vector env's SB3 adapter."""
    import torch
    from stable_baselines3 import PPO

    from gym_libration.envs.sb3 import LibrationSB3VecEnv

    torch.set_num_threads(1)
    venv = LibrationSB3VecEnv(n_envs, randomize=True, shaping_weight=5.0)
    model = PPO("MlpPolicy", venv, n_steps=n_steps, batch_size=batch_size, n_epochs=n_epochs,
                gamma=0.995, device="cpu", seed=0,
                policy_kwargs={"net_arch": {"pi": [hidden, hidden], "vf": [hidden, hidden]}})
    model.learn(n_envs * n_steps)  # warm-up: compile, allocate
    t = time.perf_counter()
    model.learn(updates * n_envs * n_steps, reset_num_timesteps=False)
    wall = time.perf_counter() - t
    return {"algo": "ppo", "env": "native vector env",
            "n_envs": n_envs, "n_steps": n_steps, "batch_size": batch_size,
            "n_epochs": n_epochs, "env_steps": updates * n_envs * n_steps, "wall_s": wall,
            "env_steps_per_s": updates * n_envs * n_steps / wall}


def zoo_ppo_rate(updates: int, wrapper: bool | None) -> dict:
    """Env-steps/s of ``PPO.learn`` over ``updates`` rollouts (after one warm-up rollout) with
    the from-scratch ``Libration-v0`` entry of ``agents/hyperparams/ppo.yml``: the model that
    rl_zoo3's ``ExperimentManager`` builds, with the entry's ``vec_env_wrapper`` (``True``) or
    the zoo's ``DummyVecEnv`` (``False``); ``None``: the reference, the same PPO built without
    the zoo on ``LibrationSB3VecEnv`` under ``VecNormalize``."""
    import torch
    import yaml
    from rl_zoo3.exp_manager import ExperimentManager
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecNormalize

    import gym_libration  # noqa: F401 (registers Libration-v0)
    from agents.common.hyperparams import parse_expression
    from gym_libration.envs.sb3 import LibrationSB3VecEnv

    torch.set_num_threads(1)
    conf = ROOT / "agents" / "hyperparams" / "ppo.yml"
    entry = yaml.safe_load(conf.read_text())["Libration-v0"]
    n = entry["n_envs"] * entry["n_steps"]
    with tempfile.TemporaryDirectory() as log:
        if wrapper is None:
            venv = VecNormalize(LibrationSB3VecEnv(entry["n_envs"], **entry["env_kwargs"]),
                                **parse_expression(entry["normalize"]))
            keys = ("n_steps", "batch_size", "n_epochs", "gamma", "gae_lambda", "learning_rate",
                    "ent_coef", "clip_range", "max_grad_norm", "vf_coef")
            model = PPO("MlpPolicy", venv, device="cpu", seed=0,
                        policy_kwargs=parse_expression(entry["policy_kwargs"]),
                        **{k: entry[k] for k in keys})
            env = "native vector env (reference)"
        else:
            manager = ExperimentManager(
                argparse.Namespace(), "ppo", "Libration-v0", log, n_timesteps=n, eval_freq=-1,
                hyperparams={} if wrapper else {"vec_env_wrapper": None}, config=str(conf),
                seed=0, verbose=0, device="cpu")
            model, _ = manager.setup_experiment()
            env = "zoo, vec_env_wrapper" if wrapper else "zoo, DummyVecEnv"
        model.learn(n)  # warm-up: compile, allocate
        t = time.perf_counter()
        model.learn(updates * n, reset_num_timesteps=False)
        wall = time.perf_counter() - t
    return {"algo": "ppo", "env": env, "n_envs": entry["n_envs"], "n_steps": entry["n_steps"],
            "batch_size": entry["batch_size"], "n_epochs": entry["n_epochs"],
            "env_steps": updates * n, "wall_s": wall, "env_steps_per_s": updates * n / wall}


def sac_rate(n_envs: int, gradient_steps: int, vector_steps: int) -> dict:
    """Env-steps/s of ``SAC.learn`` over ``vector_steps`` vector steps (after a warm-up)."""
    import torch
    from stable_baselines3 import SAC

    from gym_libration.envs.sb3 import LibrationSB3VecEnv

    torch.set_num_threads(1)
    venv = LibrationSB3VecEnv(n_envs, randomize="suite")
    model = SAC("MlpPolicy", venv, batch_size=512, learning_starts=0, train_freq=1,
                gradient_steps=gradient_steps, device="cpu", seed=0,
                policy_kwargs={"net_arch": [128, 128]})
    model.learn(n_envs * 10)
    t = time.perf_counter()
    model.learn(vector_steps * n_envs, reset_num_timesteps=False)
    wall = time.perf_counter() - t
    return {"algo": "sac", "n_envs": n_envs, "gradient_steps": gradient_steps,
            "env_steps": vector_steps * n_envs, "wall_s": wall,
            "env_steps_per_s": vector_steps * n_envs / wall,
            "gradient_steps_per_s": vector_steps * gradient_steps / wall}


def reference_ms(n: int = 200) -> dict:
    """Milliseconds per reference motion: solved (cache cleared) and cached."""
    from gym_libration.params import LibrationParams
    from gym_libration.reference import _cached, reference_grid_cached

    rng = np.random.default_rng(0)
    ps = [LibrationParams(K=float(rng.uniform(0.5, 1)), e=float(rng.uniform(0.01, 0.1)),
                          B_fp=float(rng.uniform(0.05, 0.5))) for _ in range(n)]
    reference_grid_cached(ps[0], 0.0, 3.0)  # compile / load the numba cache
    _cached.cache_clear()
    t = time.perf_counter()
    for p in ps:
        reference_grid_cached(p, 0.0, 3.0)
    solve = (time.perf_counter() - t) / n * 1e3
    t = time.perf_counter()
    for p in ps:
        reference_grid_cached(p, 0.0, 3.0)
    cached = (time.perf_counter() - t) / n * 1e3
    return {"solve_ms": solve, "cached_ms": cached, "n": n}


def rows(quick: bool = False) -> dict:
    """All rows, each new configuration beside its reference, with ratios."""
    u = 2 if quick else 6
    ppo_new = ppo_rate(256, 64, 4096, 5, u)
    ppo_old = ppo_rate(16, 256, 512, 10, u)
    zoo = zoo_ppo_rate(u, wrapper=True)
    dummy = zoo_ppo_rate(u, wrapper=False)
    native = zoo_ppo_rate(u, wrapper=None)
    sac_new = sac_rate(64, 4, 100 if quick else 300)
    sac_old = sac_rate(16, 2, 100 if quick else 300)
    return {"ppo_256": ppo_new, "ppo_16": ppo_old,
            "ppo_ratio": ppo_new["env_steps_per_s"] / ppo_old["env_steps_per_s"],
            "ppo_zoo": zoo, "ppo_zoo_dummy": dummy, "ppo_native": native,
            "zoo_ratio": native["env_steps_per_s"] / zoo["env_steps_per_s"],
            "dummy_ratio": native["env_steps_per_s"] / dummy["env_steps_per_s"],
            "sac_64": sac_new, "sac_16": sac_old,
            "sac_ratio": sac_new["env_steps_per_s"] / sac_old["env_steps_per_s"],
            "reference": reference_ms()}


def table(r: dict) -> list[tuple[str, str, str, str]]:
    """(row, value, target, ratio) lines for the benchmark table."""
    p, q, s, t = r["ppo_256"], r["ppo_16"], r["sac_64"], r["sac_16"]
    ref = r["reference"]
    return [
        ("PPO learn loop, 256 members (shipped)", f"{p['env_steps_per_s']:.3g} env-steps/s",
         "vs 16 members", f"{r['ppo_ratio']:.1f}x"),
        ("PPO learn loop, 16 members (0.1.0 config)", f"{q['env_steps_per_s']:.3g} env-steps/s",
         "", ""),
        ("PPO from scratch, the README's zoo command (vec_env_wrapper)",
         f"{r['ppo_zoo']['env_steps_per_s']:.3g} env-steps/s", "native <= 1.25x zoo",
         f"{r['zoo_ratio']:.2f}x"),
        ("PPO from scratch, the zoo's DummyVecEnv (0.4.0)",
         f"{r['ppo_zoo_dummy']['env_steps_per_s']:.3g} env-steps/s", "native / DummyVecEnv",
         f"{r['dummy_ratio']:.2f}x"),
        ("PPO from scratch, native vector env (reference)",
         f"{r['ppo_native']['env_steps_per_s']:.3g} env-steps/s", "", ""),
        ("SAC learn loop, 64 members, 4 grad steps", f"{s['env_steps_per_s']:.3g} env-steps/s",
         "vs 16 members", f"{r['sac_ratio']:.1f}x"),
        ("SAC learn loop, 16 members, 2 grad steps", f"{t['env_steps_per_s']:.3g} env-steps/s",
         "", ""),
        ("reference motion per reset, solved", f"{ref['solve_ms']:.3f} ms", "<= 1 ms",
         f"{1.0 / ref['solve_ms']:.1f}x under" if ref["solve_ms"] > 0 else ""),
        ("reference motion per reset, cached", f"{ref['cached_ms']:.4f} ms", "<= 1 ms",
         f"{1.0 / max(ref['cached_ms'], 1e-9):.0f}x under"),
    ]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true", help="print the rows as JSON")
    ap.add_argument("--quick", action="store_true", help="fewer updates (noisier)")
    a = parse_once(ap)
    r = rows(a.quick)
    if a.json:
        print(json.dumps(r, allow_nan=False, default=lambda v: None if isinstance(v, float)
                         and not math.isfinite(v) else v))
        return
    for name, value, target, ratio in table(r):
        print(f"{name:45s} {value:>24s} {target:>14s} {ratio:>10s}")


if __name__ == "__main__":
    main()

"""Training throughput and reset cost, for ``scripts/benchmark.py --training``.

* PPO's whole ``learn`` loop (rollouts through the SB3 adapter of the native vector env, and
  the gradient updates) in env-steps/s, with the shipped configuration (256 members, n_steps
  64, batch 4096, 5 epochs, one torch thread) side by side with the 16-member configuration
  of earlier releases (n_steps 256, batch 512, 10 epochs) in the same run;
* PPO's ``learn`` loop as rl_zoo3 runs it (``DummyVecEnv`` of 32 single ``Libration-v0``
  envs, the from-scratch entry's n_steps 512, batch 4096, 10 epochs, 64×64) side by side with
  the same PPO on the native vector env's SB3 adapter, 32 members;
* SAC's ``learn`` loop with the shipped configuration (64 members, 4 gradient steps of 512 per
  vector step) against 16 members with 2 gradient steps;
* the reference motion's cost per reset: a solve (cache cleared) and a cached lookup.

Usage: ``python scripts/bench_training.py [--json]`` (or through ``benchmark.py --training``).
"""

from __future__ import annotations

import argparse
import json
import math
import time

import numpy as np


def ppo_rate(n_envs: int, n_steps: int, batch_size: int, n_epochs: int, updates: int,
             zoo: bool = False, hidden: int = 128) -> dict:
    """Env-steps/s of ``PPO.learn`` over ``updates`` rollouts (after one warm-up rollout), on
    the native vector env's SB3 adapter, or (``zoo``) on the ``DummyVecEnv`` of single envs
    that rl_zoo3 builds (``make_vec_env``)."""
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.env_util import make_vec_env

    import gym_libration  # noqa: F401 (registers Libration-v0)
    from gym_libration.envs.sb3 import LibrationSB3VecEnv

    torch.set_num_threads(1)
    venv = (make_vec_env("Libration-v0", n_envs=n_envs, seed=0,
                         env_kwargs={"randomize": True, "shaping_weight": 5.0}) if zoo
            else LibrationSB3VecEnv(n_envs, randomize=True, shaping_weight=5.0))
    model = PPO("MlpPolicy", venv, n_steps=n_steps, batch_size=batch_size, n_epochs=n_epochs,
                gamma=0.995, device="cpu", seed=0,
                policy_kwargs={"net_arch": {"pi": [hidden, hidden], "vf": [hidden, hidden]}})
    model.learn(n_envs * n_steps)  # warm-up: compile, allocate
    t = time.perf_counter()
    model.learn(updates * n_envs * n_steps, reset_num_timesteps=False)
    wall = time.perf_counter() - t
    return {"algo": "ppo", "env": "zoo DummyVecEnv" if zoo else "native vector env",
            "n_envs": n_envs, "n_steps": n_steps, "batch_size": batch_size,
            "n_epochs": n_epochs, "env_steps": updates * n_envs * n_steps, "wall_s": wall,
            "env_steps_per_s": updates * n_envs * n_steps / wall}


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
    zoo = ppo_rate(32, 512, 4096, 10, u // 2, zoo=True, hidden=64)
    native32 = ppo_rate(32, 512, 4096, 10, u // 2, hidden=64)
    sac_new = sac_rate(64, 4, 100 if quick else 300)
    sac_old = sac_rate(16, 2, 100 if quick else 300)
    return {"ppo_256": ppo_new, "ppo_16": ppo_old,
            "ppo_ratio": ppo_new["env_steps_per_s"] / ppo_old["env_steps_per_s"],
            "ppo_zoo_32": zoo, "ppo_native_32": native32,
            "zoo_ratio": native32["env_steps_per_s"] / zoo["env_steps_per_s"],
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
        ("PPO learn loop, native vector env, 32 members (from-scratch entry)",
         f"{r['ppo_native_32']['env_steps_per_s']:.3g} env-steps/s", "vs the zoo's DummyVecEnv",
         f"{r['zoo_ratio']:.1f}x"),
        ("PPO learn loop under rl_zoo3 (DummyVecEnv of 32 single envs)",
         f"{r['ppo_zoo_32']['env_steps_per_s']:.3g} env-steps/s", "", ""),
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
    a = ap.parse_args()
    r = rows(a.quick)
    if a.json:
        print(json.dumps(r, allow_nan=False, default=lambda v: None if isinstance(v, float)
                         and not math.isfinite(v) else v))
        return
    for name, value, target, ratio in table(r):
        print(f"{name:45s} {value:>24s} {target:>14s} {ratio:>10s}")


if __name__ == "__main__":
    main()

"""Environment throughput, side by side in one run (issue 3's performance rows).

* ``gym.make("Libration-v0")`` steps/s against ``gym.make("Pendulum-v1")`` (same loop, same
  wrappers, random actions drawn up front), as a ratio (target >= 1);
* the native vector env (``gym.make_vec(..., vectorization_mode="vector_entry_point")``) at
  N = 1024: env-steps/s (target >= 2e6 on 2 cores) and its ratio against
  ``gymnasium.vector.SyncVectorEnv`` of N single envs.

Each figure is the best of ``--repeats`` timed runs after a warm-up (numba compilation).
Usage: ``python scripts/bench_env.py [--steps 20000] [--num-envs 1024] [--json]``.
"""

from __future__ import annotations

import argparse
import json
import os
import time

import gymnasium as gym
import numpy as np

import gym_libration  # noqa: F401 (registers Libration-v0)
from gym_libration.inputs import parse_once


def single_steps_per_s(env_id: str, steps: int, repeats: int) -> float:
    env = gym.make(env_id)
    acts = np.random.default_rng(0).uniform(-1, 1, (steps,) + env.action_space.shape).astype(
        np.float32)
    env.reset(seed=0)
    best = 0.0
    for r in range(repeats + 1):
        env.reset(seed=r)
        t = time.perf_counter()
        for a in acts:
            _, _, term, trunc, _ = env.step(a)
            if term or trunc:
                env.reset()
        if r:  # run 0 is the warm-up
            best = max(best, steps / (time.perf_counter() - t))
    return best


def vector_steps_per_s(venv: gym.vector.VectorEnv, n: int, steps: int, repeats: int) -> float:
    acts = np.random.default_rng(0).uniform(-1, 1, (8, n, 2)).astype(np.float32)
    venv.reset(seed=0)
    venv.step(acts[0])
    best = 0.0
    for _ in range(repeats):
        t = time.perf_counter()
        for k in range(steps):
            venv.step(acts[k % 8])
        best = max(best, steps * n / (time.perf_counter() - t))
    return best


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--steps", type=int, default=20000, help="single-env steps per timed run")
    ap.add_argument("--num-envs", type=int, default=1024)
    ap.add_argument("--vec-steps", type=int, default=600, help="vector steps per timed run")
    ap.add_argument("--sync-steps", type=int, default=20, help="SyncVectorEnv steps per run")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--json", action="store_true")
    a = parse_once(ap)
    lib = single_steps_per_s("Libration-v0", a.steps, a.repeats)
    pend = single_steps_per_s("Pendulum-v1", a.steps, a.repeats)
    n = a.num_envs
    native = vector_steps_per_s(
        gym.make_vec("Libration-v0", num_envs=n, vectorization_mode="vector_entry_point"), n,
        a.vec_steps, a.repeats)
    sync = vector_steps_per_s(
        gym.vector.SyncVectorEnv([lambda: gym.make("Libration-v0") for _ in range(n)]), n,
        a.sync_steps, a.repeats)
    out = {
        "libration_v0_steps_per_s": lib, "pendulum_v1_steps_per_s": pend,
        "single_ratio_vs_pendulum": lib / pend,
        "num_envs": n, "native_vector_env_steps_per_s": native,
        "sync_vector_env_steps_per_s": sync, "native_ratio_vs_sync": native / sync,
        "cpu_count": os.cpu_count(), "load_average_1min": os.getloadavg()[0],
    }
    if a.json:
        print(json.dumps(out))
        return
    print(f"Libration-v0   {lib:12,.0f} steps/s")
    print(f"Pendulum-v1    {pend:12,.0f} steps/s   ratio {lib / pend:.2f} (target >= 1)")
    print(f"native vector  {native:12,.0f} env-steps/s at N={n} (target >= 2e6)")
    print(f"SyncVectorEnv  {sync:12,.0f} env-steps/s at N={n}   native/sync {native / sync:.1f}")
    print(f"(cpus {os.cpu_count()}, 1-min load average {os.getloadavg()[0]:.1f})")


if __name__ == "__main__":
    main()

"""Performance figures of gym-libration, each measured side by side with its reference in one run.

Rows (targets from the issues):

* batched propagation: 40,000 initial conditions (a stability map), 20 orbits at 3°, RK4:
  satellite-steps/s (target ≥ 3e7 on 2 cores) and the ratio against a loop of scipy
  ``solve_ivp(RK45)`` on the same right-hand side (timed on a subset, scaled, target ≥ 100×);
* the default batch call ``simulate(params, X, 20)`` (no history: a batch's history is opt-in)
  against the same call with ``store_history=True``, side by side: satellite-steps/s (target
  ≥ 2e7) and peak memory (``tracemalloc``; the history run on at most 10,000 members, its
  memory scaling with N);
* one 20-orbit trajectory through ``simulate`` after warm-up (target < 2 ms), the one-time JIT
  cost with an empty numba cache, and the start-up with the on-disk cache (once per machine);
* ``gym.make("Libration-v0")`` steps/s against ``Pendulum-v1`` (target ratio ≥ 1) and the native
  vector env at N = 1024 (target ≥ 2e6 env-steps/s) against ``SyncVectorEnv`` (from
  ``bench_env.py``);
* optionally (``--stability``) the full Fig. 3 set of stability maps (target < 3 min);
* optionally (``--spin``) the vector env on a busy machine: N = 8, 256, 1024, idle and with 2
  competing busy processes, the default against ``OMP_WAIT_POLICY=PASSIVE`` and 0.3.0's kernel
  path (``bench_spin.py``, about 2 minutes);
* optionally (``--training``) the training throughput, env-steps/s of PPO's and SAC's whole
  ``learn`` loop with the shipped configurations against the 16-member ones, and the
  reference motion's cost per reset (``bench_training.py``).

Usage: ``python scripts/benchmark.py [--json] [--stability] [--spin] [--training] [--quick]``.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import bench_env
import gymnasium as gym

from gym_libration import LibrationParams, simulate
from gym_libration.dynamics import derivatives
from gym_libration.inputs import parse_once

PARAMS = LibrationParams(K=0.9, e=0.05, B_fp=0.1)


def _initial_conditions(n: int) -> np.ndarray:
    rng = np.random.default_rng(0)
    X = np.zeros((n, 4))
    X[:, 1] = rng.uniform(-1.5, 1.5, n)
    X[:, 3] = rng.uniform(-1.5, 1.5, n)
    return X


def batch_rate(n: int, orbits: float, repeats: int) -> dict:
    X = _initial_conditions(n)
    simulate(PARAMS, X[:512], 0.05, store_history=False)  # warm-up (compile or load cache)
    best = np.inf
    for _ in range(repeats):
        t = time.perf_counter()
        traj = simulate(PARAMS, X, orbits, store_history=False)
        best = min(best, time.perf_counter() - t)
    steps = int(np.sum(traj.steps))
    return {"members": n, "orbits": orbits, "wall_s": best, "steps": steps,
            "steps_per_s": steps / best, "tumbled": int(traj.tumbled.sum())}


def default_batch(n: int, orbits: float, repeats: int) -> dict:
    """The default batch call against ``store_history=True``: steps/s and peak memory."""
    import tracemalloc

    X = _initial_conditions(n)
    simulate(PARAMS, X[:512], 0.05)  # warm-up (compile or load cache)
    out = {}
    for key, m, hist in (("default", n, None), ("store_history", min(n, 10000), True)):
        best, peak = np.inf, 0
        for _ in range(repeats):
            tracemalloc.start()
            t = time.perf_counter()
            traj = simulate(PARAMS, X[:m], orbits, store_history=hist)
            best = min(best, time.perf_counter() - t)
            peak = max(peak, tracemalloc.get_traced_memory()[1])
            tracemalloc.stop()
            steps = int(np.sum(traj.steps))
            del traj
        out[key] = {"members": m, "wall_s": best, "steps_per_s": steps / best,
                    "peak_mb": peak / 2**20}
    return out


def solve_ivp_rate(n: int, orbits: float) -> dict:
    from scipy.integrate import solve_ivp

    X = _initial_conditions(n)
    p = PARAMS.as_array()

    def f(t: float, y: np.ndarray) -> tuple:
        return derivatives(t, y[0], y[1], y[2], y[3], p, 0.0, 0.0)

    def tumble(t: float, y: np.ndarray) -> float:
        return np.pi / 2 - max(abs(y[0]), abs(y[2]))

    tumble.terminal = True
    f(0.0, X[0])
    span = (0.0, 2 * np.pi * orbits)
    t = time.perf_counter()
    covered = 0.0
    for x in X:
        sol = solve_ivp(f, span, x, method="RK45", rtol=1e-6, atol=1e-9, events=tumble)
        covered += sol.t[-1] / span[1]
    wall = time.perf_counter() - t
    equiv_steps = covered * orbits * 120  # 3° steps of true anomaly covered
    return {"members": n, "wall_s": wall, "equivalent_steps_per_s": equiv_steps / wall,
            "rtol": 1e-6, "atol": 1e-9}


def single_trajectory_ms(repeats: int) -> float:
    simulate(PARAMS, [0.0, 1.0, 0.0, 1.0], 20)
    t = time.perf_counter()
    for _ in range(repeats):
        simulate(PARAMS, [0.0, 1.0, 0.0, 1.0], 20)
    return (time.perf_counter() - t) / repeats * 1e3


def startup_s(cache_dir: str | None) -> float:
    """Wall time of a fresh interpreter importing the package and running one trajectory."""
    env = dict(os.environ)
    if cache_dir is not None:
        env["NUMBA_CACHE_DIR"] = cache_dir
    code = ("import time; t=time.perf_counter(); import gym_libration as g; "
            "g.simulate(g.LibrationParams(K=0.9, e=0.05, B_fp=0.1), [0, 1, 0, 1], 20); "
            "print(time.perf_counter()-t)")
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                         check=True)
    return float(out.stdout.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true", help="print one JSON object")
    ap.add_argument("--quick", action="store_true", help="smaller sizes (smoke run)")
    ap.add_argument("--stability", action="store_true", help="also time the Fig. 3 set (~1-2 min)")
    ap.add_argument("--spin", action="store_true",
                    help="also the vector env idle and beside 2 busy processes, default against "
                         "OMP_WAIT_POLICY=PASSIVE and 0.3.0's kernel path (bench_spin.py, ~2 min)")
    ap.add_argument("--training", action="store_true",
                    help="also the training throughput (PPO's and SAC's whole learn loop, the "
                         "shipped configurations against 16 members) and the reference motion's "
                         "cost per reset (bench_training.py, ~2 min)")
    a = parse_once(ap)
    from gym_libration.envs.vector import passive_openmp_wait

    passive_openmp_wait()  # as the CLI and training do (before the first parallel region)
    n, sub, reps = (4000, 8, 1) if a.quick else (40000, 40, 3)
    rows: dict = {"cpus": os.cpu_count(), "load_average_1min_start": os.getloadavg()[0]}
    with tempfile.TemporaryDirectory() as cold:
        rows["jit_cold_start_s"] = startup_s(cold)
        rows["warm_cache_start_s"] = startup_s(None)
    rows["batch"] = batch_rate(n, 20.0, reps)
    rows["batch_default"] = default_batch(n, 20.0, reps)
    rows["solve_ivp_rk45"] = solve_ivp_rate(sub, 20.0)
    rows["batch_vs_solve_ivp"] = (rows["batch"]["steps_per_s"]
                                  / rows["solve_ivp_rk45"]["equivalent_steps_per_s"])
    rows["simulate_20_orbits_ms"] = single_trajectory_ms(50 if a.quick else 300)
    steps = 5000 if a.quick else 20000
    lib = bench_env.single_steps_per_s("Libration-v0", steps, reps)
    pend = bench_env.single_steps_per_s("Pendulum-v1", steps, reps)
    rows["env"] = {"libration_v0_steps_per_s": lib, "pendulum_v1_steps_per_s": pend,
                   "ratio": lib / pend}
    nv = 1024
    native = bench_env.vector_steps_per_s(
        gym.make_vec("Libration-v0", num_envs=nv, vectorization_mode="vector_entry_point"), nv,
        100 if a.quick else 600, reps)
    sync = bench_env.vector_steps_per_s(
        gym.vector.SyncVectorEnv([lambda: gym.make("Libration-v0") for _ in range(nv)]), nv,
        5 if a.quick else 20, reps)
    rows["vector_env"] = {"num_envs": nv, "native_env_steps_per_s": native,
                          "sync_env_steps_per_s": sync, "ratio": native / sync}
    if a.stability:
        from gym_libration.analysis.stability import fig3_param_sets, sweep

        sets = fig3_param_sets()
        sweep(sets[:1], backend="serial", orbits=0.1, grid=(5, 3), n_rays=8)
        t = time.perf_counter()
        sweep(sets, backend="process", orbits=20.0, grid=(201, 101))
        rows["fig3_set_s"] = time.perf_counter() - t
    if a.spin:
        import bench_spin

        rows["spin"] = bench_spin.rows()
    if a.training:
        import bench_training

        rows["training"] = bench_training.rows(a.quick)
    rows["load_average_1min_end"] = os.getloadavg()[0]
    if a.json:
        print(json.dumps(rows))
        return
    b, s = rows["batch"], rows["solve_ivp_rk45"]
    d, hist = rows["batch_default"]["default"], rows["batch_default"]["store_history"]
    table = [
        ("batched RK4, %d ICs x 20 orbits" % b["members"], f"{b['steps_per_s']:.3g} steps/s",
         ">= 3e7", f"{b['steps_per_s'] / 3e7:.2f} of target"),
        (f"default batch call, {d['members']} ICs x 20 orbits",
         f"{d['steps_per_s']:.3g} steps/s, {d['peak_mb']:.0f} MB peak", ">= 2e7",
         f"store_history=True ({hist['members']} ICs): {hist['steps_per_s']:.3g} steps/s, "
         f"{hist['peak_mb']:.0f} MB"),
        (f"solve_ivp RK45 loop ({s['members']} ICs, scaled)",
         f"{s['equivalent_steps_per_s']:.3g} steps/s", "reference",
         f"batch is {rows['batch_vs_solve_ivp']:.0f}x (target >= 100x)"),
        ("simulate(), one 20-orbit trajectory", f"{rows['simulate_20_orbits_ms']:.3f} ms", "< 2 ms",
         f"{2.0 / rows['simulate_20_orbits_ms']:.1f}x under"),
        ("JIT compile, empty cache (fresh process)", f"{rows['jit_cold_start_s']:.1f} s", "once",
         "per machine (numba cache=True)"),
        ("start-up with on-disk cache", f"{rows['warm_cache_start_s']:.2f} s", "", ""),
        ("Libration-v0 env.step", f"{lib:,.0f} steps/s", ">= Pendulum-v1",
         f"ratio {lib / pend:.2f} (Pendulum {pend:,.0f})"),
        (f"native vector env N={nv}", f"{native:.3g} env-steps/s", ">= 2e6",
         f"{native / sync:.0f}x SyncVectorEnv ({sync:,.0f})"),
    ]
    if "spin" in rows:
        import bench_spin

        table.extend(bench_spin.table(rows["spin"]))
    if "training" in rows:
        import bench_training

        table.extend(bench_training.table(rows["training"]))
    if "fig3_set_s" in rows:
        table.append(("Fig. 3 set, 20 maps 201x101, 20 orbits", f"{rows['fig3_set_s']:.1f} s",
                      "< 180 s", f"{180 / rows['fig3_set_s']:.1f}x under"))
    w = [max(len(r[i]) for r in table) for i in range(4)]
    for r in table:
        print("  ".join(c.ljust(w[i]) for i, c in enumerate(r)))
    print(f"(cpus {rows['cpus']}, 1-min load average {rows['load_average_1min_start']:.1f} -> "
          f"{rows['load_average_1min_end']:.1f})")


if __name__ == "__main__":
    main()

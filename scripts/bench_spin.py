"""The vector env on a busy machine: spin-waiting threads against passive ones, in one run.

``gym.make_vec("Libration-v0", num_envs=N, vectorization_mode="vector_entry_point")`` with zero
actions, env-steps/s for each N, idle and with ``--busy`` competing processes (a pure-Python
busy loop each), in fresh processes for three settings:

* ``default``: the package as installed, ``OMP_WAIT_POLICY`` unset (one chunk, N <= 256, on
  the calling thread; more chunks shared with the env's own threads, which sleep between steps,
  :mod:`gym_libration.envs.threads`);
* ``PASSIVE``: the same with ``OMP_WAIT_POLICY=PASSIVE`` (it changes nothing for the env's own
  threads; numba's OpenMP workers, where anything uses them, sleep instead of spinning);
* ``0.3.0``: 0.3.0's kernel path, the chunks in a ``prange`` on numba's OpenMP threads for every
  N, ``OMP_WAIT_POLICY`` unset (they spin-wait between steps).

Each setting runs ``--rounds`` times (default 2, alternating the order), the best kept; on a
shared machine the spread between identical runs is large, so read ratios near 1 as equal.

Usage: ``python scripts/bench_spin.py [--busy 2] [--seconds 0.4] [--rounds 2] [--json]``, or
rows of ``python scripts/benchmark.py --spin`` (about 2 minutes).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time

from gym_libration.inputs import parse_once

#: Batch sizes measured: small (one chunk, the threads' worst case) and large.
NS = (8, 256, 1024)
SETTINGS = ("default", "PASSIVE", "0.3.0")


def child(ns: tuple[int, ...], seconds: float) -> dict[str, float]:
    """Best of 3 windows of ``seconds`` of env-steps/s for each N (run in a fresh process)."""
    import gymnasium as gym
    import numpy as np

    import gym_libration  # noqa: F401  (registers the ids)

    if os.environ.get("BENCH_SPIN_KERNEL") == "parallel":
        from numba import njit, prange

        from gym_libration.envs import vector
        from gym_libration.envs.step import step_chunk
        from gym_libration.integrators import CHUNK

        @njit(parallel=True)
        def step_batch(theta0, ks, X, P, A, h, rw, REF, BUF, PHI, skip, OBS, OUT):
            """0.3.0's kernel: the chunks in a ``prange`` on numba's OpenMP threads."""
            n = X.shape[0]
            for j in prange((n + CHUNK - 1) // CHUNK):
                lo = j * CHUNK
                step_chunk(lo, min(n, lo + CHUNK) - lo, theta0, ks, X, P, A, h, rw, REF, BUF,
                           PHI, skip, OBS, OUT)

        vector.step_members = step_batch  # 0.3.0: numba's threads for every N
    out = {}
    for n in ns:
        env = gym.make_vec("Libration-v0", num_envs=n, vectorization_mode="vector_entry_point")
        env.reset(seed=0)
        a = np.zeros((n, 2))
        for _ in range(20):
            env.step(a)
        best = 0.0
        for _ in range(3):
            k, t0 = 0, time.perf_counter()
            while time.perf_counter() - t0 < seconds:
                env.step(a)
                k += 1
            best = max(best, k * n / (time.perf_counter() - t0))
        out[str(n)] = best
    return out


def _run_child(setting: str, seconds: float) -> dict[str, float]:
    env = {k: v for k, v in os.environ.items() if k != "OMP_WAIT_POLICY"}
    if setting == "PASSIVE":
        env["OMP_WAIT_POLICY"] = "PASSIVE"
    if setting == "0.3.0":
        env["BENCH_SPIN_KERNEL"] = "parallel"
    r = subprocess.run([sys.executable, __file__, "--child", "--seconds", str(seconds)],
                       env=env, capture_output=True, text=True, timeout=600, check=True)
    return json.loads(r.stdout.strip().splitlines()[-1])


def rows(busy: int = 2, seconds: float = 0.4, rounds: int = 2) -> dict:
    """``{"idle": {setting: {N: steps/s}}, "busy": {...}, "load_average_1min": [...]}``: the
    best of ``rounds`` runs per setting, the settings in alternating order (so that a drift of
    the machine's load does not favour the one run first)."""
    out: dict = {"busy_processes": busy, "rounds": rounds, "load_average_1min": []}
    for label, n_busy in (("idle", 0), ("busy", busy)):
        procs = [subprocess.Popen([sys.executable, "-c", "while True: pass"])
                 for _ in range(n_busy)]
        try:
            time.sleep(0.5)
            out["load_average_1min"].append(os.getloadavg()[0])
            best: dict = {s: {} for s in SETTINGS}
            for r in range(rounds):
                for s in (SETTINGS if r % 2 == 0 else SETTINGS[::-1]):
                    for n, v in _run_child(s, seconds).items():
                        best[s][n] = max(best[s].get(n, 0.0), v)
            out[label] = best
        finally:
            for p in procs:
                p.kill()
                p.wait()
    return out


def table(r: dict) -> list[tuple[str, str, str, str]]:
    """Rows for :mod:`benchmark`'s table: per load and N, default and PASSIVE and the ratio."""
    lines = []
    for label in ("idle", "busy"):
        load = "idle" if label == "idle" else f"{r['busy_processes']} busy processes"
        for n in map(str, NS):
            d, p, old = (r[label][s][n] for s in SETTINGS)
            lines.append((f"vector env N={n}, {load}, zero actions",
                          f"{d:.3g} env-steps/s", "PASSIVE / default <= 1.2" if label == "busy"
                          else ">= 0.3.0", f"PASSIVE {p:.3g} ({p / d:.2f}x), 0.3.0 path "
                          f"{old:.3g} ({d / old:.2f}x of it)"))
    return lines


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--busy", type=int, default=2, help="competing busy processes (default 2)")
    ap.add_argument("--seconds", type=float, default=0.4, help="length of one timing window")
    ap.add_argument("--rounds", type=int, default=2, help="runs per setting, best kept")
    ap.add_argument("--json", action="store_true", help="print one JSON object")
    ap.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    a = parse_once(ap)
    if a.child:
        print(json.dumps(child(NS, a.seconds)))
        return
    r = rows(a.busy, a.seconds, a.rounds)
    if a.json:
        print(json.dumps(r))
        return
    for line in table(r):
        print("  ".join(line))
    print(f"(1-min load average idle / busy: {r['load_average_1min'][0]:.1f} / "
          f"{r['load_average_1min'][1]:.1f})")


if __name__ == "__main__":
    main()

"""Many scenarios solved by the minimum-time optimizer, in parallel and cached: the machinery of
``libration bounds`` (:mod:`gym_libration.cli.bounds`) and of the distillation's teacher solves
(``agents/distill.py``).

:func:`compute` solves each scenario with :func:`gym_libration.benchmark.optimal.solve_scenario`
(read from / written to the on-disk cache of :mod:`gym_libration.benchmark.optimal`, so an
interrupted run resumes where it stopped) in ``workers`` local processes, or as one Ray task per
scenario (``backend="ray"``, on the cluster of ``RAY_ADDRESS`` or a local one).
"""

from __future__ import annotations

import os
import sys
from collections import Counter
from typing import Any

from gym_libration.suites.scenarios import Scenario

#: Where the solves run: ``"process"`` (local processes) or ``"ray"`` (Ray tasks).
BACKENDS = ("process", "ray")


def _solve(index: int, entry: dict[str, Any], hold: str) -> dict[str, Any]:
    """One scenario (run in a worker): its status and bound, without the sequence."""
    import numpy as np

    from gym_libration.benchmark.optimal import solve_scenario
    from gym_libration.suites.scenarios import scenario_from_dict

    try:
        res = solve_scenario(scenario_from_dict(entry), hold=hold)
    except (ValueError, FloatingPointError, np.linalg.LinAlgError) as exc:
        # one scenario the solver cannot set up must not end a long run: reported, no bound
        return {"index": index, "status": "error", "cached": False, "wall_s": 0.0,
                "bound": None, "source": "optimizer", "message": f"{type(exc).__name__}: {exc}"}
    return {"index": index, "status": res.status, "cached": res.cached, "wall_s": res.wall_s,
            "bound": res.replayed_damping_time_orbits if res.status == "solved" else None,
            "source": res.source}


def pool_size(workers: int, jobs: int) -> int:
    """``min(workers, jobs, CPUs)`` processes (as ``libration stability-map``); a line on
    stderr says so when that is fewer than ``workers`` asked for."""
    cpus = os.cpu_count() or 1
    n = max(1, min(workers, jobs, cpus))
    if n < workers:
        print(f"--workers {workers} capped at {n} (the smallest of "
              f"--workers, {jobs} scenarios and {cpus} CPUs)", file=sys.stderr)
    return n


def compute(scenarios: list[Scenario], hold: str = "best", workers: int = 1,
            backend: str = "process", progress: bool = True) -> list[dict[str, Any]]:
    """Solve every scenario (cached) with ``hold`` (see
    :func:`~gym_libration.benchmark.optimal.solve_scenario`); the per-scenario records in order:
    ``{"index", "status", "cached", "wall_s", "bound", "source"}`` (``bound``: the replayed damping
    time [orbits] when solved, else ``None``; ``"message"`` too when the solver raised).
    ``progress`` shows a tqdm bar on stderr."""
    if workers < 1:
        raise ValueError(f"--workers {workers} must be at least 1")
    if backend not in BACKENDS:
        raise ValueError(f"--backend must be one of {BACKENDS}, got {backend!r}")
    jobs = [(i, s.to_dict(), hold) for i, s in enumerate(scenarios)]
    if backend == "process":
        workers = pool_size(workers, len(jobs))
    out: list[dict[str, Any] | None] = [None] * len(jobs)
    bar = None
    if progress:
        try:
            from tqdm import tqdm
        except ImportError:  # tqdm comes with the optimal extra
            tqdm = None
        if tqdm is not None:
            bar = tqdm(total=len(jobs), desc="bounds", unit="scenario", file=sys.stderr)
    counts: Counter[str] = Counter()

    def done(rec: dict[str, Any]) -> None:
        out[rec["index"]] = rec
        counts[rec["status"]] += 1
        counts["cached"] += bool(rec["cached"])
        if bar is not None:
            bar.set_postfix_str(f"{scenarios[rec['index']].name}: {rec['status']}"
                                f"{' (cached)' if rec['cached'] else ''}")
            bar.update(1)

    try:
        if backend == "ray":
            try:
                import ray
            except ImportError:
                raise ValueError("--backend ray needs ray (pip install 'gym-libration[ray]')") \
                    from None
            if not ray.is_initialized():
                ray.init(address=os.environ.get("RAY_ADDRESS"), log_to_driver=False)
            task = ray.remote(num_cpus=1)(_solve)
            pending = [task.remote(*j) for j in jobs]
            while pending:
                ready, pending = ray.wait(pending, num_returns=1)
                done(ray.get(ready[0]))
        elif workers == 1:
            for j in jobs:
                done(_solve(*j))
        else:
            from concurrent.futures import ProcessPoolExecutor, as_completed

            with ProcessPoolExecutor(max_workers=workers) as pool:
                futs = [pool.submit(_solve, *j) for j in jobs]
                try:
                    for f in as_completed(futs):
                        done(f.result())
                except BaseException:
                    for f in futs:
                        f.cancel()
                    raise
    finally:
        if bar is not None:
            bar.close()
    return [r for r in out if r is not None]

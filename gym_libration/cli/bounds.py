"""``libration bounds``: the minimum-time bound of every scenario of a suite, as a bounds file.

Each scenario is solved by :func:`gym_libration.benchmark.optimal.solve_scenario` (``hold="best"``),
read from / written to the on-disk cache, so an interrupted run resumes where it stopped.
Scenarios run in ``--workers N`` processes, or as Ray tasks (``--backend ray``, on the cluster
of ``RAY_ADDRESS`` or a local one). The file written is a JSON object
``{scenario name: {"bound_orbits": best known time [orbits] or null, "source": "optimizer" or
the law's name, "status": the solver's}}`` (:mod:`gym_libration.benchmark.bounds`), read by
``libration evaluate --bounds FILE``.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from collections import Counter
from typing import Any

from gym_libration.benchmark.scenarios import SUITES, Scenario, load_scenarios

BACKENDS = ("process", "ray")


def add_parser(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    from gym_libration.benchmark.optimal import SCENARIO_HOLDS, cache_dir

    p = sub.add_parser(
        "bounds", help="minimum-time bounds of every scenario of a suite (a bounds file)",
        description="Solve the minimum-time damping problem of every scenario (`libration "
                    "optimal`), in parallel, with a progress bar on stderr, and write the "
                    "bounds file {scenario name: {bound_orbits, source, status}} (the best "
                    "known damping time, from the optimizer or a classical law's own run) for "
                    f"`libration evaluate --bounds`. Solutions are cached in {cache_dir()} "
                    "($GYM_LIBRATION_CACHE/optimal when set): rerunning an interrupted run "
                    "resumes it.")
    p.add_argument("--scenarios", default="standard", metavar="FILE|SUITE",
                   help=f"a scenario JSON file or a shipped suite {list(SUITES)} "
                        f"(default standard)")
    p.add_argument("--out", required=True, metavar="FILE", help="bounds file to write (JSON)")
    p.add_argument("--workers", type=int, default=1, metavar="N",
                   help="solver processes (default 1; the process backend), at most one per "
                        "scenario and per CPU")
    p.add_argument("--backend", choices=BACKENDS, default="process",
                   help="process: --workers local processes; ray: one Ray task per scenario "
                        "(RAY_ADDRESS for a cluster)")
    p.add_argument("--hold", choices=SCENARIO_HOLDS, default="best",
                   help="law after the sequence (see `libration optimal`; default best)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    return p


def _solve(index: int, entry: dict[str, Any], hold: str) -> dict[str, Any]:
    """One scenario (run in a worker): its status and bound, without the sequence."""
    import numpy as np

    from gym_libration.benchmark.optimal import solve_scenario
    from gym_libration.benchmark.scenarios import scenario_from_dict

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
    """``min(workers, jobs, CPUs)`` processes (as ``stability-map``); a line on stderr says
    so when that is fewer than ``--workers`` asked for."""
    cpus = os.cpu_count() or 1
    n = max(1, min(workers, jobs, cpus))
    if n < workers:
        print(f"libration bounds: --workers {workers} capped at {n} (the smallest of "
              f"--workers, {jobs} scenarios and {cpus} CPUs)", file=sys.stderr)
    return n


def compute(scenarios: list[Scenario], hold: str = "best", workers: int = 1,
            backend: str = "process", progress: bool = True) -> list[dict[str, Any]]:
    """Solve every scenario (cached); the per-scenario records of :func:`_solve` in order."""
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


def run(args: argparse.Namespace) -> int:
    from gym_libration.benchmark.bounds import best_known, bounds_json
    from gym_libration.cli import output_file

    scenarios = load_scenarios(args.scenarios)
    out = output_file(args.out, "--out")  # checked before any solve
    t0 = time.perf_counter()
    try:
        recs = compute(scenarios, args.hold, args.workers, args.backend, not args.no_progress)
    except KeyboardInterrupt:
        print("libration bounds: interrupted; the scenarios solved so far are cached, run the "
              "same command again to resume", file=sys.stderr)
        return 130
    bounds = {scenarios[r["index"]].name: best_known(r["bound"], r["source"], r["status"])
              for r in recs}
    for r in recs:
        if r["status"] == "error":
            print(f"libration bounds: {scenarios[r['index']].name}: {r['message']}",
                  file=sys.stderr)
    with open(out, "w") as fh:
        fh.write(bounds_json(bounds))
    counts = Counter(r["status"] for r in recs)
    cached = sum(r["cached"] for r in recs)
    by_policy = Counter(r["source"] for r in recs if r["status"] == "solved"
                        and r["source"] != "optimizer")
    status = ", ".join(f"{k} {v}" for k, v in sorted(counts.items()))
    extra = "".join(f", {v} from the {k} sequence" for k, v in sorted(by_policy.items()))
    print(f"{args.scenarios}: {len(recs)} scenarios: {status} ({cached} from the cache{extra}); "
          f"{time.perf_counter() - t0:.1f} s")
    print(f"wrote {out}")
    return 0

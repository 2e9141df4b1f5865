"""``libration bounds``: the minimum-time bound of every scenario of a suite, as a bounds file.

Each scenario is solved by :func:`gym_libration.benchmark.optimal.solve_scenario` (``hold="best"``),
read from / written to the on-disk cache, so an interrupted run resumes where it stopped.
Scenarios run in ``--workers N`` processes, or as Ray tasks (``--backend ray``, on the cluster
of ``RAY_ADDRESS`` or a local one). The file written is a JSON object
``{scenario name: {"bound_orbits": best known time [orbits] or null, "source": "optimizer" or
the law's name, "status": the solver's}}`` (:mod:`gym_libration.suites.bounds`), read by
``libration evaluate --bounds FILE``.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections import Counter

from gym_libration.benchmark.solves import BACKENDS, compute
from gym_libration.suites.scenarios import SUITES, load_scenarios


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
    p.add_argument("--workers", type=int, default=None, metavar="N",
                   help="solver processes (default 1; the process backend only), at most one "
                        "per scenario and per CPU")
    p.add_argument("--backend", choices=BACKENDS, default="process",
                   help="process: --workers local processes; ray: one Ray task per scenario "
                        "(RAY_ADDRESS for a cluster)")
    p.add_argument("--hold", choices=SCENARIO_HOLDS, default="best",
                   help="law after the sequence (see `libration optimal`; default best)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    return p


def run(args: argparse.Namespace) -> int:
    from gym_libration.cli import CliError, output_file
    from gym_libration.suites.bounds import best_known, bounds_json

    scenarios = load_scenarios(args.scenarios)
    out = output_file(args.out, "--out", reads={"--scenarios": args.scenarios})  # before any solve
    if args.backend != "process" and args.workers is not None:
        raise CliError(f"--workers {args.workers} applies to the process backend; --backend "
                       f"{args.backend} runs one task per scenario: drop --workers")
    t0 = time.perf_counter()
    try:
        recs = compute(scenarios, args.hold, 1 if args.workers is None else args.workers,
                       args.backend, not args.no_progress)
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
        fh.write(bounds_json(bounds, {"hold": args.hold}))  # the settings recorded too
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

"""``libration optimal``: minimum-time damping of one scenario (:mod:`gym_libration.benchmark.optimal`)."""

from __future__ import annotations

import argparse
import sys

from gym_libration.benchmark.optimal import SCENARIO_HOLDS, cache_dir, solve_scenario
from gym_libration.suites.scenarios import SUITES, load_scenarios


def add_parser(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "optimal", help="minimum-time damping of one scenario (the physical limit)",
        description="Find the open-loop flap-deflection sequence (piecewise constant over the "
                    "3 deg control interval, |a| <= 1) that damps one scenario in the fewest "
                    "control intervals, replay it through the propagator and report both "
                    f"damping times [orbits]. Solutions are cached in {cache_dir()} "
                    "($GYM_LIBRATION_CACHE/optimal when set).")
    p.add_argument("--scenario", required=True, metavar="FILE|SUITE",
                   help=f"a scenario JSON file or a shipped suite {list(SUITES)}")
    p.add_argument("--index", type=int, default=0, metavar="I",
                   help="entry of the scenario list (0-based)")
    p.add_argument("--hold", choices=SCENARIO_HOLDS, default="best",
                   help="law after the sequence: none (target: the forced periodic motion), "
                        "pd (target: the tuned PD limit cycle) or best (both for e > 0, the "
                        "faster kept; the default)")
    p.add_argument("--no-cache", action="store_true", help="solve again, do not write")
    p.add_argument("--deflections", action="store_true",
                   help="include the optimal sequence [[a1, a2], ...] in the JSON")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--no-progress", action="store_true",
                   help="no progress line on stderr")
    return p


def run(args: argparse.Namespace) -> int:
    scenarios = load_scenarios(args.scenario)
    if not 0 <= args.index < len(scenarios):
        raise ValueError(f"--index {args.index} is outside the allowed range "
                         f"[0, {len(scenarios) - 1}] of {args.scenario}")
    sc = scenarios[args.index]
    bar = None
    kw = {}
    try:
        from tqdm import tqdm
    except ImportError:  # tqdm comes with the optimal extra: no progress line without it
        tqdm = None
    if not args.no_progress and tqdm is not None:
        bar = tqdm(total=None, desc=f"optimal {sc.name}", unit="search", file=sys.stderr,
                   leave=False)

        def progress(line: str) -> None:
            bar.set_postfix_str(line, refresh=False)
            bar.update(1)

        kw["progress"] = progress
    try:
        res = solve_scenario(sc, hold=args.hold, cache=not args.no_cache, **kw)
    finally:
        if bar is not None:
            bar.close()
    if res.cached and not args.no_progress:
        print(f"libration optimal: {sc.name}: read from the cache (solved in {res.wall_s:.1f} s "
              f"then; --no-cache solves again)", file=sys.stderr)
    out = {"name": sc.name, "status": res.status, "message": res.message,
           "damping_time_orbits": res.damping_time_orbits,
           "replayed_damping_time_orbits": res.replayed_damping_time_orbits,
           "warm_damping_time_orbits": res.warm_damping_time_orbits,
           "entry_step": res.entry_step, "hold": res.hold, "wall_s": res.wall_s,
           "solves": res.solves, "cached": res.cached, "source": res.source}
    if args.deflections:
        out["deflections"] = res.deflections.tolist()
    if args.json:
        from gym_libration.cli import dumps_json

        print(dumps_json(out))
        return 0
    fmt = lambda v: "inf" if v is None else f"{v:.4f}"
    print(f"{sc.name}: {res.status} ({res.message}){' [from the cache]' if res.cached else ''}")
    print(f"optimizer {fmt(res.damping_time_orbits)} orbits, replayed "
          f"{fmt(res.replayed_damping_time_orbits)} orbits, tuned PD "
          f"{fmt(res.warm_damping_time_orbits)} orbits; {res.wall_s:.1f} s, {res.solves} solves")
    return 0

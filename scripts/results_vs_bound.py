"""The results table of docs/RESULTS.md against the minimum-time bound (issue 6's column).

For every policy of the demo (paper, tuned proportional, tuned PD, PPO, SAC) on the standard
suite: the median damping time, the median bound over the same scenarios, and the median of
the per-scenario ratio (policy damping time / bound) where both settle. The bounds come from
the cache of :mod:`gym_libration.optimal` (fill it with ``libration evaluate --policy optimal
--scenarios standard``) and are also written to ``docs/agents/optimal_bounds.json``; with
``--bounds FILE`` that file is read instead of the cache.

    python scripts/results_vs_bound.py [--bounds docs/agents/optimal_bounds.json]
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
from pathlib import Path

from gym_libration.cli.demo import policies
from gym_libration.comparison import TARGET_VS_PD, compare, reachability
from gym_libration.optimal import optimal_bounds
from gym_libration.scenarios import load_scenarios

BEGIN, END = "<!-- bound-table -->", "<!-- /bound-table -->"


def _fmt(v: float | None, spec: str = ".3f") -> str:
    return "—" if v is None or not math.isfinite(v) else format(v, spec)


def table(bounds: list[float | None], result: dict) -> str:
    solved = [b for b in bounds if b is not None]
    rows = ["| policy | median damping [orbits] | median bound, same suite [orbits] | "
            "median ratio policy / bound | max ratio | scenarios (both settle) |",
            "|---|---|---|---|---|---|"]
    for name, entry in result["policies"].items():
        times = [s["damping_time_orbits"] for s in entry["evaluation"]["scenarios"]]
        ratios = [t / b for t, b in zip(times, bounds) if t is not None and b is not None]
        med = entry["evaluation"]["summary"]["median_damping_time_orbits"]
        rows.append(f"| {name} | {_fmt(med)} | {_fmt(statistics.median(solved))} | "
                    f"{_fmt(statistics.median(ratios) if ratios else None, '.2f')} | "
                    f"{_fmt(max(ratios) if ratios else None, '.1f')} | {len(ratios)} |")
    rows.append("")
    rows.append(f"Bounds: {len(solved)} of {len(bounds)} standard scenarios solved "
                f"(`docs/OPTIMAL.md` lists each, and why the others have none).")
    rows += ["", reach_text(bounds, result)]
    return "\n".join(rows)


def reach_text(bounds: list[float | None], result: dict) -> str:
    """The oracle (per scenario, the best of the bound and every policy) against the
    0.9 x tuned-PD target (gym_libration.comparison.reachability)."""
    times = {name: [s["damping_time_orbits"] for s in entry["evaluation"]["scenarios"]]
             for name, entry in result["policies"].items()}
    pd = result["policies"]["tuned-pd"]["aggregate"]["median_damping_time_orbits"]
    r = reachability(bounds, times, TARGET_VS_PD * pd)
    return (f"Reachability of the tuned-PD target: per scenario the best time known (the bound "
            f"or any policy above) has median **{_fmt(r['oracle_median'])}** orbits "
            f"(= {_fmt(r['oracle_median'] / pd, '.3f')} x tuned PD); the target is "
            f"{TARGET_VS_PD} x {pd:.3f} = {r['target']:.3f}, headroom target / oracle = "
            f"{_fmt(r['headroom'], '.3f')}; {r['n_above_target']} of {r['n_scenarios']} "
            f"scenarios have an oracle time above the target.")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bounds", help="JSON {scenario name: bound or null} instead of the cache")
    ap.add_argument("--out", default="docs/RESULTS.md")
    ap.add_argument("--agents", default="agents/trained")
    args = ap.parse_args()
    scs = load_scenarios("standard")
    if args.bounds:
        by_name = json.loads(Path(args.bounds).read_text())
        bounds = [by_name.get(s.name) for s in scs]
    else:
        bounds = optimal_bounds(scs)
        Path("docs/agents").mkdir(parents=True, exist_ok=True)
        Path("docs/agents/optimal_bounds.json").write_text(
            json.dumps({s.name: b for s, b in zip(scs, bounds)}, indent=1) + "\n")
    result, _ = compare(policies(Path(args.agents)), scs)
    out = Path(args.out)
    text = out.read_text()
    if BEGIN not in text:
        text += f"\n## Against the minimum-time bound\n\n{BEGIN}\n{END}\n"
    head, rest = text.split(BEGIN, 1)
    _, tail = rest.split(END, 1)
    out.write_text(f"{head}{BEGIN}\n{table(bounds, result)}\n{END}{tail}")
    print(table(bounds, result))


if __name__ == "__main__":
    main()

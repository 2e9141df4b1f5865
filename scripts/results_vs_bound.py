"""The results table of docs/RESULTS.md against the minimum-time bound.

For every policy (no control, paper, tuned proportional, tuned PD, and the shipped PPO and SAC
agents unless ``--no-agents``) on a suite: the median damping time, the optimality score (mean
over the scenarios with a bound of ``min(1, bound / damping time)``, 0 when unsettled or
tumbled, :mod:`gym_libration.suites.bounds`), the mean damping time capped at the horizon, and the
median of the per-scenario ratio (policy damping time / bound) where both settle. The bounds
are the shipped ones of the suite (``gym_libration/data/bounds_<suite>.json``, written by
``libration bounds``), or ``--bounds FILE``.

    python scripts/results_vs_bound.py [--scenarios standard] [--bounds FILE] [--no-agents]
        [--out docs/RESULTS.md --marker bound-table]

The table is printed; with ``--out FILE`` it also replaces the block between
``<!-- MARKER -->`` and ``<!-- /MARKER -->`` of FILE (no file is written without ``--out``).
"""

from __future__ import annotations

import argparse
import math
import statistics
from pathlib import Path

from gym_libration.benchmark.comparison import TARGET_VS_PD, compare, reachability
from gym_libration.benchmark.optimal import cached_bound
from gym_libration.cli.demo import policies
from gym_libration.inputs import parse_once
from gym_libration.suites.bounds import bounds_for, read_bounds
from gym_libration.suites.scenarios import load_scenarios

BEGIN, END = "<!-- {} -->", "<!-- /{} -->"


def _fmt(v: float | None, spec: str = ".3f") -> str:
    return "—" if v is None or not math.isfinite(v) else format(v, spec)


def table(bounds: list[float | None], result: dict, suite: str) -> str:
    solved = [b for b in bounds if b is not None]
    rows = ["| policy | median damping [orbits] | optimality score | mean damping, capped "
            "[orbits] | median ratio policy / bound | max ratio | scenarios (both settle) |",
            "|---|---|---|---|---|---|---|"]
    for name, entry in result["policies"].items():
        times = [s["damping_time_orbits"] for s in entry["evaluation"]["scenarios"]]
        ratios = [t / b for t, b in zip(times, bounds) if t is not None and b]
        s = entry["evaluation"]["summary"]
        rows.append(f"| {name} | {_fmt(s['median_damping_time_orbits'])} | "
                    f"{_fmt(s['optimality_score'])} | "
                    f"{_fmt(s['mean_damping_time_capped_orbits'])} | "
                    f"{_fmt(statistics.median(ratios) if ratios else None, '.2f')} | "
                    f"{_fmt(max(ratios) if ratios else None, '.1f')} | {len(ratios)} |")
    rows += ["", "Where the score is lost: the optimality score per scenario class "
             "(`suites.scenarios.scenario_class`), tumbles in brackets.", "",
             "| policy | " + " | ".join(f"{c} ({n})" for c, n in _class_sizes(result).items())
             + " |", "|---" * (1 + len(_class_sizes(result))) + "|"]
    for name, entry in result["policies"].items():
        by = entry["evaluation"]["summary"]["by_class"]
        rows.append(f"| {name} | " + " | ".join(
            f"{_fmt(by[c]['optimality_score'])} ({by[c]['tumbles']})" for c in _class_sizes(result))
            + " |")
    rows.append("")
    rows.append(f"Bounds: {len(solved)} of {len(bounds)} {suite} scenarios have one (median "
                f"{_fmt(statistics.median(solved) if solved else None)} orbits; "
                f"`docs/OPTIMAL.md` says why the others have none).")
    if "tuned-pd" in result["policies"]:
        rows += ["", reach_text(bounds, result)]
    return "\n".join(rows)


def _class_sizes(result: dict) -> dict[str, int]:
    """``{class: scenarios}`` of the suite, in the order of ``scenario_class``'s classes."""
    by = next(iter(result["policies"].values()))["evaluation"]["summary"]["by_class"]
    return {c: v["n_scenarios"] for c, v in by.items()}


def reach_text(bounds: list[float | None], result: dict) -> str:
    """The oracle (per scenario, the best of the bound and every policy) against the
    0.9 x tuned-PD target (gym_libration.benchmark.comparison.reachability)."""
    times = {name: [s["damping_time_orbits"] for s in entry["evaluation"]["scenarios"]]
             for name, entry in result["policies"].items()}
    pd = result["policies"]["tuned-pd"]["aggregate"]["median_damping_time_orbits"]
    r = reachability(bounds, times, TARGET_VS_PD * pd)
    return (f"Reachability of the tuned-PD target: per scenario the best time known (the bound "
            f"or any policy above) has median **{_fmt(r['oracle_median'])}** orbits "
            f"(= {_fmt(r['oracle_median'] / pd if r['oracle_median'] else None, '.3f')} x "
            f"tuned PD); the target is {TARGET_VS_PD} x {pd:.3f} = {r['target']:.3f}, headroom "
            f"target / oracle = {_fmt(r['headroom'], '.3f')}; {r['n_above_target']} of "
            f"{r['n_scenarios']} scenarios have an oracle time above the target.")


def render(scenarios: str = "standard", bounds_file: str | None = None,
           agents: Path = Path("agents/trained"), with_agents: bool = True) -> str:
    """The table of ``scenarios`` (a suite or a file) as :func:`main` prints it."""
    scs = load_scenarios(scenarios)
    given = read_bounds(bounds_file, scs) if bounds_file else None
    specs = {"none": "none", **policies(agents, with_agents)}
    result, _ = compare(specs, scs, bounds=given)
    return table(bounds_for(scs, given, cached=cached_bound), result, scenarios)


def block(path: Path, marker: str) -> str:
    """The text between ``<!-- marker -->`` and ``<!-- /marker -->`` of ``path``, stripped."""
    doc = path.read_text()
    return doc.split(BEGIN.format(marker), 1)[1].split(END.format(marker), 1)[0].strip()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenarios", default="standard")
    ap.add_argument("--bounds", help="bounds file {scenario name: bound or null} instead of "
                                     "the shipped / cached bounds")
    ap.add_argument("--out", default=None, metavar="FILE",
                    help="a Markdown file whose --marker block the table replaces (e.g. "
                         "docs/RESULTS.md); without it the table is only printed")
    ap.add_argument("--agents", default=None, help="shipped agents' directory (default "
                                                     "agents/trained)")
    ap.add_argument("--no-agents", action="store_true", help="classical policies only")
    ap.add_argument("--marker", default=None,
                    help="the table replaced in --out lies between <!-- MARKER --> and "
                         "<!-- /MARKER --> (appended when missing; default bound-table)")
    args = parse_once(ap)
    if args.no_agents and args.agents is not None:
        ap.error("--agents names the agents that --no-agents leaves out: give one of them")
    if args.marker is not None and not args.out:
        ap.error("--marker names the table to replace in --out: give --out too")
    if args.out and not Path(args.out).is_file():  # checked before the evaluation
        ap.error(f"--out {args.out!r} is not a file (the Markdown file whose table is replaced)")
    text = render(args.scenarios, args.bounds, Path(args.agents or "agents/trained"),
                  not args.no_agents)
    print(text)
    if not args.out:
        return
    marker = args.marker or "bound-table"
    begin, end = BEGIN.format(marker), END.format(marker)
    out = Path(args.out)
    doc = out.read_text()
    if begin not in doc:
        doc += f"\n## Against the minimum-time bound ({args.scenarios})\n\n{begin}\n{end}\n"
    head, rest = doc.split(begin, 1)
    _, tail = rest.split(end, 1)
    out.write_text(f"{head}{begin}\n{text}\n{end}{tail}")


if __name__ == "__main__":
    main()

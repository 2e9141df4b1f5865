"""The per-scenario table of docs/OPTIMAL.md: the minimum-time bound of every scenario of
a suite next to the tuned baselines, and the ratio of their damping times to it.

    python scripts/optimal_report.py [--scenarios standard] [--solve]
        [--out docs/OPTIMAL.md --marker optimal-table]

The table is printed; with ``--out FILE`` it replaces the marker block of FILE instead (no
file is written without ``--out``).

The bounds are read from the cache of :mod:`gym_libration.benchmark.optimal` (fill it with
``libration evaluate --policy optimal --scenarios standard`` or ``--solve``); the baselines are
evaluated here through :func:`gym_libration.benchmark.evaluation.rollout`. Only the text between the
``<!-- optimal-table -->`` markers of the output file is replaced.
"""

from __future__ import annotations

import argparse
import math
import statistics
from pathlib import Path

from gym_libration.benchmark.evaluation import rollout, summarize
from gym_libration.benchmark.optimal import cached_result, solve_scenario
from gym_libration.inputs import parse_once
from gym_libration.suites.scenarios import load_scenarios

BEGIN, END = "<!-- {} -->", "<!-- /{} -->"
BASELINES = ("tuned-pd", "tuned-proportional")


def _fmt(v: float | None, spec: str = ".3f") -> str:
    return "—" if v is None or not math.isfinite(v) else format(v, spec)


def table(suite: str, solve: bool) -> str:
    """The markdown table and its summary lines."""
    scs = load_scenarios(suite)
    base = {b: [r["damping_time_orbits"] for r in summarize(rollout(b, scs), b)["scenarios"]]
            for b in BASELINES}
    rows = [("| scenario | e | bound [orbits] | optimizer [orbits] | target | tuned PD | "
             "PD / bound | tuned prop. | prop. / bound | status | solve [s], all targets |"),
            "|---|---|---|---|---|---|---|---|---|---|---|"]
    ratios: dict[str, list[float]] = {b: [] for b in BASELINES}
    bounds, times_c, times_e = [], [], []
    for i, sc in enumerate(scs):
        r = solve_scenario(sc) if solve else cached_result(sc)  # hold "best"
        res = None if r is None else r.to_dict()
        if res is None:
            rows.append(f"| {sc.name} | {sc.e:g} | not solved | | | | | | | | |")
            continue
        b = res["replayed_damping_time_orbits"] if res["status"] == "solved" else None
        cells = []
        for name in BASELINES:
            t = base[name][i]
            r = t / b if (b and t is not None) else None
            if r is not None:
                ratios[name].append(r)
            cells += [_fmt(t), _fmt(r, ".2f")]
        if b is not None:
            bounds.append(b)
        parts = [cached_result(sc, h) for h in (("none",) if sc.e == 0.0 else ("none", "pd"))]
        wall = sum(p.wall_s for p in parts if p is not None) if not solve else res["wall_s"]
        (times_c if sc.e == 0.0 else times_e).append(wall)
        target = "equilibrium" if sc.e == 0.0 else {"none": "forced periodic",
                                                     "pd": "PD limit cycle"}[res["hold"]]
        src = res.get("source", "optimizer")
        status = res["status"] if src == "optimizer" else f"{res['status']} ({src} sequence)"
        rows.append(f"| {sc.name} | {sc.e:g} | {_fmt(b)} | {_fmt(res['damping_time_orbits'])} | "
                    f"{target} | " + " | ".join(cells) + f" | {status} | "
                    f"{wall:.1f} |")
    def med(xs: list[float]) -> str:
        return _fmt(statistics.median(xs), ".3f") if xs else "—"

    def ext(f, xs: list[float], spec: str) -> str:
        return _fmt(f(xs) if xs else None, spec)

    lines = ["\n".join(rows), "",
             (f"- scenarios: {len(scs)} ({suite}); solved: {len(bounds)}; median bound "
              f"{med(bounds)} orbits."),
             *[(f"- {name}: median ratio to the bound {med(ratios[name])} (min "
                f"{ext(min, ratios[name], '.2f')}, max {ext(max, ratios[name], '.2f')}, "
                f"{len(ratios[name])} scenarios where both settle).") for name in BASELINES],
             (f"- solve wall time, circular orbits: median {med(times_c)} s, max "
              f"{ext(max, times_c, '.1f')} s; eccentric orbits: median {med(times_e)} s, max "
              f"{ext(max, times_e, '.1f')} s.")]
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenarios", default="standard")
    ap.add_argument("--solve", action="store_true", help="solve scenarios missing in the cache")
    ap.add_argument("--out", default=None, metavar="FILE",
                    help="a Markdown file whose --marker block the table replaces (e.g. "
                         "docs/OPTIMAL.md); without it the table is only printed")
    ap.add_argument("--marker", default=None,
                    help="the table lies between <!-- MARKER --> and <!-- /MARKER --> "
                         "(default optimal-table)")
    args = parse_once(ap)
    if args.marker is not None and args.out is None:
        ap.error("--marker names the table to replace in --out: give --out too")
    if args.out is None:
        print(table(args.scenarios, args.solve))
        return
    out = Path(args.out)
    marker = args.marker or "optimal-table"
    begin, end = BEGIN.format(marker), END.format(marker)
    text = out.read_text() if out.is_file() else f"{begin}\n{end}\n"
    if begin not in text or end not in text:
        raise SystemExit(f"{out} has no {begin} ... {end} markers")
    head, rest = text.split(begin, 1)
    _, tail = rest.split(end, 1)
    out.write_text(f"{head}{begin}\n{table(args.scenarios, args.solve)}\n{end}{tail}")
    print(f"wrote {out}")


if __name__ == "__main__":
    main()

"""Solve time of the minimum-time optimizer on a fixed subset of the standard suite.

    python scripts/bench_optimal.py [--out FILE.json] [--against OLD.json] [--names a,b,...]

Each scenario is solved without the cache (``solve_scenario(..., cache=False)``, hold
``best``: both targets for ``e > 0``) after one tiny warm-up solve (numba compilation). Prints
one row per scenario and the medians over the circular and the eccentric ones; ``--out``
writes them as JSON; ``--against`` a JSON written earlier (e.g. by the solver before a change,
on the same machine) adds the ratio new / old of each median and checks that no replayed bound
got worse by more than one control interval.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from pathlib import Path

from gym_libration.benchmark.optimal import minimum_time, solve_scenario
from gym_libration.inputs import parse_once
from gym_libration.suites.scenarios import Scenario, load_scenarios

#: Two circular and two eccentric standard scenarios (solve times 5–50 s with solver v2).
SUBSET = ("paper-circular-K0.5-B0.3", "std-13-nominal", "std-30-nominal", "std-18-nominal")


def run(names: list[str]) -> dict:
    scs = {s.name: s for s in load_scenarios("standard")}
    missing = [n for n in names if n not in scs]
    if missing:
        raise SystemExit(f"not in the standard suite: {missing}")
    warm = Scenario(name="warm", e=0.0, dpsi0=0.1, orbits=2)
    minimum_time(warm.params(), warm.initial_state(), 0.0, 2, max_nfev=2)
    rows = []
    for n in names:
        t = time.perf_counter()
        r = solve_scenario(scs[n], cache=False)
        rows.append({"name": n, "e": scs[n].e, "wall_s": time.perf_counter() - t,
                     "status": r.status, "bound": r.replayed_damping_time_orbits})
        print(f"{n:28s} e={scs[n].e:<7g} {rows[-1]['wall_s']:7.1f} s  {r.status}  "
              f"bound {r.replayed_damping_time_orbits}", flush=True)
    circ = [r["wall_s"] for r in rows if r["e"] == 0.0]
    ecc = [r["wall_s"] for r in rows if r["e"] > 0.0]
    return {"rows": rows,
            "median_circular_s": statistics.median(circ) if circ else None,
            "median_eccentric_s": statistics.median(ecc) if ecc else None}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--names", default=",".join(SUBSET))
    ap.add_argument("--out", help="write the result as JSON")
    ap.add_argument("--against", help="a JSON of an earlier run: ratio new / old")
    args = parse_once(ap)
    res = run([n.strip() for n in args.names.split(",") if n.strip()])
    print(f"median circular {res['median_circular_s']:.1f} s, eccentric "
          f"{res['median_eccentric_s']:.1f} s")
    if args.against:
        old = json.loads(Path(args.against).read_text())
        for k in ("median_circular_s", "median_eccentric_s"):
            if res[k] and old.get(k):
                print(f"{k}: new / old = {res[k] / old[k]:.3f}")
        ob = {r["name"]: r["bound"] for r in old["rows"]}
        worse = [r["name"] for r in res["rows"] if r["name"] in ob and ob[r["name"]] is not None
                 and (r["bound"] is None or r["bound"] > ob[r["name"]] + 1 / 120 + 1e-9)]
        print(f"bounds worse by more than one control interval: {worse or 'none'}")
    if args.out:
        Path(args.out).write_text(json.dumps(res, indent=1) + "\n")


if __name__ == "__main__":
    main()

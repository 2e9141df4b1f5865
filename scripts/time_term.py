"""The reward's time term against the damping metric, per class of a suite.

With the shaping, the tumble penalty and the action cost off, the return of
``reward="min_time"`` is minus the time the reward counted as unsettled [orbits]: an interval
is settled when its end state is within the band of the reference motion, or (e > 0) of the
state one orbit earlier (:mod:`gym_libration.envs.reward`). The damping metric's time is when
the motion starts to stay periodic within the band (:mod:`gym_libration.metrics`). For a law
that settles onto the reference motion the two agree; a law that settles onto a periodic motion
of its own, away from the reference, is charged until its periodic test can pass, an orbit
after the motion became periodic. For each policy SPEC, per class
(:func:`gym_libration.suites.scenarios.scenario_class`), over the scenarios it settles: the mean
time the reward counted, the mean damping time, and the fraction of scenarios where the
reward counted more than 0.05 orbits past the damping time::

    python scripts/time_term.py tuned-pd tuned-tracking-pd sb3:agents/trained/scratch-ppo
    python scripts/time_term.py tuned-pd --suite standard --json
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from gym_libration.benchmark.evaluation import as_policy, evaluate  # noqa: E402
from gym_libration.inputs import parse_once  # noqa: E402
from gym_libration.suites.scenarios import load_scenarios, scenario_class  # noqa: E402

#: The reward keywords that leave only the time term in the return.
TIME_ONLY = {"shaping_weight": 0.0, "tumble_penalty": 0.0, "action_cost": 0.0}
#: A scenario whose counted time exceeds its damping time by more than this [orbits].
LATE = 0.05


def time_term_row(policy: Any, scenarios: list[Any]) -> dict[str, Any]:
    """Per class, over the scenarios the policy settles: ``n``, ``reward_time`` (the mean time
    the reward counted unsettled), ``damping_time`` (the metric's mean) [orbits], and
    ``late_fraction`` (counted more than :data:`LATE` past the damping time)."""
    res = evaluate(policy, scenarios, **TIME_ONLY)
    out: dict[str, Any] = {}
    for cls in dict.fromkeys(scenario_class(s) for s in scenarios):
        rows = [r for r, s in zip(res["scenarios"], scenarios)
                if scenario_class(s) == cls and r["damping_time_orbits"] is not None]
        counted = np.array([-r["return"] for r in rows])
        t = np.array([r["damping_time_orbits"] for r in rows])
        out[cls] = {"n": len(rows),
                    "reward_time": float(counted.mean()) if rows else None,
                    "damping_time": float(t.mean()) if rows else None,
                    "late_fraction": float(np.mean(counted > t + LATE)) if rows else None}
    return out


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("policies", nargs="+", metavar="SPEC", help="policy SPECs (libration evaluate's)")
    p.add_argument("--suite", default="validation", help="suite name or JSON file (default validation)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    args = parse_once(p, argv)
    try:
        scenarios = load_scenarios(args.suite)
        policies = {spec: as_policy(spec) for spec in args.policies}
    except (ValueError, OSError) as exc:  # a bad SPEC or suite: its message names it
        p.error(str(exc))
    rows = {spec: time_term_row(pol, scenarios) for spec, pol in policies.items()}
    if args.json:
        print(json.dumps({"suite": args.suite, "late_orbits": LATE, "policies": rows},
                         allow_nan=False))
        return 0
    print(f"time the reward counted unsettled / damping time [orbits], late fraction, over the "
          f"scenarios each policy settles ({args.suite})")
    classes = list(next(iter(rows.values())))
    print("| policy | " + " | ".join(classes) + " |")
    print("|---|" + "---|" * len(classes))
    for spec, r in rows.items():
        print(f"| {spec} | " + " | ".join(
            "—" if r[c]["n"] == 0 else
            f"{r[c]['reward_time']:.2f} / {r[c]['damping_time']:.2f}, {r[c]['late_fraction']:.2f}"
            for c in classes) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""What a policy loses to the jump of the observation's change over the last orbit.

The entries 14–17 of the observation are ``x − x_ref`` before one orbit has passed and
``x(θ) − x(θ − 2π)`` after it (:mod:`gym_libration.observation`): at one orbit they jump to
``x − x(θ0)``, the change since the start, which in a circular orbit is about the size of the
initial motion however settled the satellite is by then. For each policy SPEC, the suite is
evaluated as it is and again with those entries held in their first orbit's form throughout
(``x − x_ref``: the test of cause; the satellite's motion is the evaluation's, only what the
policy reads is changed), per class of the suite (``by_class``)::

    python scripts/cycle_jump.py sb3:agents/trained/scratch-ppo sb3:agents/trained/scratch-sac
    python scripts/cycle_jump.py sb3:agents/trained/scratch-ppo --suite standard --json

A policy that answers the jump (a kick out of the band, one orbit after the start) scores
higher without it. An agent trained with ``cycle_observation="off"`` reads no such entry.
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

from gym_libration import observation as ob  # noqa: E402
from gym_libration.benchmark.evaluation import as_policy, evaluate  # noqa: E402
from gym_libration.inputs import parse_once  # noqa: E402

#: The entries 14–17 in their first orbit's form: ψ − ψ_ref, ψ' − ψ'_ref, φ, φ'.
FIRST_ORBIT = [ob.REF_PSI, ob.REF_DPSI, ob.PHI, ob.DPHI]


class FirstOrbitCycle:
    """``policy`` reading the change over the last orbit in its first orbit's form throughout."""

    def __init__(self, policy: Any) -> None:
        self.policy = policy

    def predict(self, obs: np.ndarray, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]:
        o = np.array(obs, dtype=np.float32)
        o[..., ob.CYC_PSI:] = o[..., FIRST_ORBIT]
        return self.policy.predict(o, state=state, episode_start=episode_start,
                                   deterministic=deterministic)


def summary_row(result: dict[str, Any]) -> dict[str, Any]:
    """Score, median [orbits] and tumbles of the suite; score, settled and tumbles of each
    class."""
    s = result["summary"]
    return {"optimality_score": s["optimality_score"],
            "median_damping_time_orbits": s["median_damping_time_orbits"],
            "tumbles": s["tumbles"],
            "by_class": {c: {k: v[k] for k in ("n_scenarios", "optimality_score", "settled",
                                               "tumbles")} for c, v in s["by_class"].items()}}


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("policies", nargs="+", metavar="SPEC", help="policy SPECs (libration evaluate's)")
    p.add_argument("--suite", default="validation", help="suite name or JSON file (default validation)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    args = parse_once(p, argv)
    try:
        policies = {spec: as_policy(spec) for spec in args.policies}
        rows = {spec: {"as_is": summary_row(evaluate(pol, args.suite)),
                       "first_orbit_cycle": summary_row(evaluate(FirstOrbitCycle(pol), args.suite))}
                for spec, pol in policies.items()}
    except (ValueError, FileNotFoundError) as exc:
        p.error(str(exc))
    if args.json:
        print(json.dumps({"suite": args.suite, "policies": rows}, allow_nan=False))
        return 0
    print(f"{args.suite}: score / median [orbits] / tumbles (a class: score / settled / "
          f"tumbles), as it is -> with the change over the last orbit in its first orbit's form "
          f"throughout")
    for spec, r in rows.items():
        a, b = r["as_is"], r["first_orbit_cycle"]

        def cell(x: dict[str, Any]) -> str:
            med = x["median_damping_time_orbits"]
            return (f"{x['optimality_score']:.3f} / {'-' if med is None else f'{med:.2f}'} / "
                    f"{x['tumbles']}")
        def klass(x: dict[str, Any]) -> str:
            return f"{x['optimality_score']:.3f} / {x['settled']} of {x['n_scenarios']} / {x['tumbles']}"
        print(f"{spec}\n  all: {cell(a)} -> {cell(b)}")
        for c in a["by_class"]:
            print(f"  {c}: {klass(a['by_class'][c])} -> {klass(b['by_class'][c])}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

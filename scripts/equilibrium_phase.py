"""What a policy commands at the exact equilibrium of circular orbits, over one orbit.

In a circular orbit (e = 0) the orbital phase θ changes nothing in the dynamics and zero
deflection keeps the satellite at its equilibrium, which is the only state the damping metric
counts as settled there. So whatever a policy commands at that state is a forcing that holds
the satellite out of the band, and if it changes with θ, the policy reads a phase that does
not matter (it matters only through e cos θ, e sin θ in an elliptic orbit). For each policy
and each of the first ``--scenarios`` circular scenarios of the suite: the largest |deflection|
over the orbit, the one at the scenario's θ0, and the mean |deflection|; then the median of
each over the scenarios::

    python scripts/equilibrium_phase.py tuned-pd sb3:agents/trained/scratch-ppo \\
        sb3:agents/trained/scratch-sac --scenarios 10
    python scripts/equilibrium_phase.py sb3:agents/trained/scratch-sac --json

(``agents.zoo.ship`` records the first scenario's largest value as
``circular_equilibrium_action_max``.) With ``--settle``, also the test of cause: every circular
scenario of the suite run by the evaluation as it is, and again with the policy's phase
entries (cos θ, sin θ) held at θ = 0, π/2 and π (the satellite's phase still turns; only what
the policy reads of it is fixed): the fraction that settles and the optimality score. A policy
whose phase-following holds it out of the band settles more with the phase held.

With ``--limit-cycle``, where the closed loop ends instead: each of the first ``--scenarios``
circular scenarios run by the evaluation (its horizon), and over its last orbit the mean
deflection of each flap and its standard deviation (the chatter), the mean offset of pitch from
ψ_e and of roll from 0 [rad] and their peak-to-peak; medians over the scenarios. The damping
band is 0.02 rad: an offset past it is a motion the metric does not count as settled.

With ``--loop``, why the closed loop cannot rest there: the one-interval map of the closed
loop, ``x_{k+1} = F(x_k, π(x_k))`` (the propagator over one control interval h, the policy's
deterministic deflection held over it), linearized at the exact equilibrium by central
differences, at each of the orbit's control intervals from θ0. Zero control gives the free
libration, eigenvalues on the unit circle; a rate feedback of gain k (torque per rad/rad)
moves the rate's eigenvalue to about 1 − h·k, so past k = 2/h (38.2 at 3°) it is below −1 and
the equilibrium is unstable: the deflection flips sign every interval and the motion ends in
the saturated chatter the metric never counts as settled. Per scenario: the spectral radius
at θ0, the most negative real eigenvalue at θ0 and over the orbit's intervals, and the
orbit's spectral radius per interval (the product of the orbit's maps, to the power 1/n);
medians over the scenarios. Below 1 the equilibrium is an attractor of the sampled loop.

With ``--approach``, how fast the closed loop gets there: each of the first ``--scenarios``
circular scenarios run by the evaluation, and its distance from the equilibrium,
``|x − x_e|₂`` with ``x_e = (ψ_e, 0, 0, 0)`` [rad, rad/rad], at each of
:data:`APPROACH_ORBITS` orbits after the start; medians over the scenarios (a tumbled scenario
is skipped). The damping band is 0.02 in each entry: a law that reaches it later than
another, from the same start, loses its score in the approach, not at the equilibrium.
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

from agents.zoo.ship import equilibrium_actions, loop_maps, loop_radius  # noqa: E402
from gym_libration import observation as ob  # noqa: E402
from gym_libration.benchmark.evaluation import as_policy, evaluate, rollout  # noqa: E402
from gym_libration.dynamics import equilibrium_pitch  # noqa: E402
from gym_libration.inputs import parse_once  # noqa: E402
from gym_libration.suites.scenarios import load_scenarios  # noqa: E402


def phase_row(policy: Any, scenarios: list[Any]) -> dict[str, Any]:
    """Per scenario and as medians: max |a| over the orbit, |a| at θ0, mean |a| (both flaps)."""
    per = []
    for sc in scenarios:
        a = np.abs(equilibrium_actions(policy, sc))
        per.append({"scenario": sc.name, "max": float(a.max()), "at_theta0": float(a[0].max()),
                    "mean": float(a.mean())})
    return {"scenarios": per, **{f"median_{k}": float(np.median([r[k] for r in per]))
                                 for k in ("max", "at_theta0", "mean")}}


class PhaseHeld:
    """``policy`` reading the phase entries (cos θ, sin θ) of the observation held at ``theta``."""

    def __init__(self, policy: Any, theta: float) -> None:
        self.policy, self.cos, self.sin = policy, float(np.cos(theta)), float(np.sin(theta))

    def predict(self, obs: np.ndarray, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]:
        o = np.array(obs, dtype=np.float32, copy=True)
        o[:, ob.COS_TH], o[:, ob.SIN_TH] = self.cos, self.sin
        return self.policy.predict(o, state=state, episode_start=episode_start,
                                   deterministic=deterministic)


#: The phases at which --settle holds the policy's phase entries [rad].
HELD = {"0": 0.0, "pi/2": np.pi / 2, "pi": np.pi}


def settle_row(policy: Any, scenarios: list[Any]) -> dict[str, Any]:
    """Settled fraction and optimality score on ``scenarios``, as is and with the phase held."""
    def row(p: Any) -> dict[str, float]:
        sm = evaluate(p, scenarios)["summary"]
        return {"settled_fraction": float(sm["settled_fraction"]),
                "optimality_score": float(sm["optimality_score"])}
    return {"as_is": row(policy), **{f"held_{k}": row(PhaseHeld(policy, th))
                                     for k, th in HELD.items()}}


#: The last-orbit quantities of --limit-cycle (per scenario, then medians).
CYCLE_KEYS = ("pitch_flap_mean", "roll_flap_mean", "pitch_flap_std", "roll_flap_std",
              "pitch_offset", "roll_offset", "pitch_p2p", "roll_p2p")


def limit_cycle_row(policy: Any, scenarios: list[Any]) -> dict[str, Any]:
    """Over the last orbit of each circular scenario's rollout: flap deflections (torque over
    its bound, which is constant at e = 0) mean and std, pitch offset from ψ_e and roll offset
    [rad], their peak-to-peak; medians over the scenarios (a tumbled scenario is skipped)."""
    ro = rollout(policy, scenarios)
    n = int(round(360.0 / ro.step_deg))
    per = []
    for i, sc in enumerate(scenarios):
        if ro.tumbled[i]:
            continue
        _, x, u = ro.member(i)
        p = sc.params()
        a = u[-n:] / np.array([p.tau1_max, p.tau2_max])
        dpsi = x[-n:, 0] - equilibrium_pitch(0.0, p.as_array())
        phi = x[-n:, 2]
        vals = (a[:, 0].mean(), a[:, 1].mean(), a[:, 0].std(), a[:, 1].std(), dpsi.mean(),
                phi.mean(), np.ptp(dpsi), np.ptp(phi))
        per.append({"scenario": sc.name, **{k: float(v) for k, v in zip(CYCLE_KEYS, vals)}})
    return {"scenarios": per, **{f"median_{k}": (float(np.median([r[k] for r in per]))
                                                 if per else None) for k in CYCLE_KEYS}}


#: The quantities of --loop (per scenario, then medians).
LOOP_KEYS = ("radius_theta0", "min_real_theta0", "min_real_orbit", "radius_orbit")


def loop_row(policy: Any, scenarios: list[Any]) -> dict[str, Any]:
    """Per circular scenario, from :func:`loop_maps`: the spectral radius of the map at θ0,
    its most negative real eigenvalue part, that over the orbit's maps, and the orbit's
    spectral radius per interval (of the product of the n maps, to the power 1/n); medians
    over the scenarios."""
    per = []
    for sc in scenarios:
        maps = loop_maps(policy, sc)
        eigs = np.linalg.eigvals(maps)
        eig0 = eigs[0]
        radius = loop_radius(maps)
        per.append({"scenario": sc.name, "radius_theta0": float(np.max(np.abs(eig0))),
                    "min_real_theta0": float(np.min(eig0.real)),
                    "min_real_orbit": float(np.min(eigs.real)), "radius_orbit": radius})
    return {"scenarios": per, **{f"median_{k}": float(np.median([r[k] for r in per]))
                                 for k in LOOP_KEYS}}


#: The times of --approach [orbits after the start].
APPROACH_ORBITS = (0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.75, 1.0)


def approach_row(policy: Any, scenarios: list[Any]) -> dict[str, Any]:
    """Per circular scenario, the distance ``|x − x_e|₂`` from the equilibrium at each of
    :data:`APPROACH_ORBITS` (the interval nearest that time; NaN-free: a tumbled scenario,
    or one whose horizon ends first, is skipped); medians over the scenarios, keyed by the
    time in orbits."""
    ro = rollout(policy, scenarios)
    n = 360.0 / ro.step_deg
    ks = [int(round(t * n)) for t in APPROACH_ORBITS]
    per = []
    for i, sc in enumerate(scenarios):
        _, x, _ = ro.member(i)
        if ro.tumbled[i] or len(x) <= ks[-1]:
            continue
        xe = np.array([equilibrium_pitch(0.0, sc.params().as_array()), 0.0, 0.0, 0.0])
        d = np.linalg.norm(x[ks] - xe, axis=1)
        per.append({"scenario": sc.name, "distance": [float(v) for v in d]})
    med = (np.median([r["distance"] for r in per], axis=0) if per
           else [None] * len(APPROACH_ORBITS))
    return {"orbits": list(APPROACH_ORBITS), "scenarios": per,
            "median_distance": [None if v is None else float(v) for v in med]}


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("policies", nargs="+", metavar="SPEC", help="policy SPECs (libration evaluate's)")
    p.add_argument("--suite", default="validation", help="suite name or JSON file (default validation)")
    p.add_argument("--scenarios", type=int, default=10, metavar="N",
                   help="the first N circular scenarios of the suite, N >= 1 (default 10)")
    p.add_argument("--settle", action="store_true",
                   help="also run every circular scenario as is and with the phase held")
    p.add_argument("--limit-cycle", action="store_true",
                   help="also show where the closed loop ends over the last orbit of the first "
                        "N circular scenarios")
    p.add_argument("--loop", action="store_true",
                   help="also linearize the closed loop's one-interval map at the equilibrium of "
                        "the first N circular scenarios (its eigenvalues)")
    p.add_argument("--approach", action="store_true",
                   help="also show the distance from the equilibrium over the first orbit of the "
                        "first N circular scenarios")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    args = parse_once(p, argv)
    if args.scenarios < 1:
        p.error(f"--scenarios must be >= 1, got {args.scenarios}")
    try:
        every = [s for s in load_scenarios(args.suite) if s.e == 0]
        policies = {spec: as_policy(spec) for spec in args.policies}
    except (ValueError, OSError) as exc:  # a bad SPEC or suite: its message names it
        p.error(str(exc))
    if not every:
        p.error(f"--suite {args.suite!r} has no circular scenario (e = 0)")
    circular = every[:args.scenarios]
    rows = {spec: phase_row(pol, circular) for spec, pol in policies.items()}
    settle = ({spec: settle_row(pol, every) for spec, pol in policies.items()}
              if args.settle else {})
    cycle = ({spec: limit_cycle_row(pol, circular) for spec, pol in policies.items()}
             if args.limit_cycle else {})
    loop = {spec: loop_row(pol, circular) for spec, pol in policies.items()} if args.loop else {}
    approach = ({spec: approach_row(pol, circular) for spec, pol in policies.items()}
                if args.approach else {})
    if args.json:
        print(json.dumps({"suite": args.suite, "n_scenarios": len(circular), "policies": rows,
                          **({"settle": {"n_scenarios": len(every), "policies": settle}}
                             if settle else {}),
                          **({"limit_cycle": cycle} if cycle else {}),
                          **({"loop": loop} if loop else {}),
                          **({"approach": approach} if approach else {})}, allow_nan=False))
        return 0
    print(f"deflection at the circular equilibrium, medians over {len(circular)} scenarios "
          f"of {args.suite}")
    print("| policy | max over the orbit | at θ0 | mean |")
    print("|---|---|---|---|")
    for spec, r in rows.items():
        print(f"| {spec} | {r['median_max']:.3f} | {r['median_at_theta0']:.3f} | "
              f"{r['median_mean']:.3f} |")
    if settle:
        print(f"\ncircular scenarios settled (score), all {len(every)} of {args.suite}, the "
              "policy's phase entries as they are and held")
        print("| policy | as is | " + " | ".join(f"held at θ = {k}" for k in HELD) + " |")
        print("|---|---|" + "---|" * len(HELD))
        for spec, r in settle.items():
            print(f"| {spec} | " + " | ".join(
                f"{v['settled_fraction']:.2f} ({v['optimality_score']:.3f})"
                for v in r.values()) + " |")
    if cycle:
        print(f"\nlast orbit of the closed loop, medians over {len(circular)} circular scenarios "
              f"(deflections [-], offsets and peak-to-peak [rad]; the band is 0.02)")
        print("| policy | " + " | ".join(k.replace("_", " ") for k in CYCLE_KEYS) + " |")
        print("|---|" + "---|" * len(CYCLE_KEYS))
        for spec, r in cycle.items():
            print(f"| {spec} | " + " | ".join(
                "—" if r[f"median_{k}"] is None else f"{r[f'median_{k}']:.3f}"
                for k in CYCLE_KEYS) + " |")
    if loop:
        print(f"\nthe closed loop's one-interval map at the equilibrium, medians over "
              f"{len(circular)} circular scenarios (below 1: the equilibrium attracts)")
        print("| policy | spectral radius at θ0 | most negative real eigenvalue at θ0 | "
              "over the orbit | orbit's spectral radius per interval |")
        print("|---|---|---|---|---|")
        for spec, r in loop.items():
            print(f"| {spec} | " + " | ".join(f"{r[f'median_{k}']:.3f}" for k in LOOP_KEYS) + " |")
    if approach:
        print(f"\ndistance from the equilibrium |x − x_e| [rad, rad/rad], medians over "
              f"{len(circular)} circular scenarios, at t orbits after the start (the band is 0.02)")
        print("| policy | " + " | ".join(f"t = {t:g}" for t in APPROACH_ORBITS) + " |")
        print("|---|" + "---|" * len(APPROACH_ORBITS))
        for spec, r in approach.items():
            print(f"| {spec} | " + " | ".join("—" if v is None else f"{v:.3f}"
                                             for v in r["median_distance"]) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Tune the classical baselines on the validation suite and write
``gym_libration/data/tuned_gains.json``.

Three laws of :mod:`gym_libration.control` are tuned (the rows of
:data:`gym_libration.benchmark.tuned.TUNED_LAWS` with a key of :data:`LAWS`), so that the
learned agents are compared with baselines tuned as well as we can, not strawmen:

* the paper's velocity-proportional law (Eq. 24–25), gains ``(μ1, μ2)``;
* the saturated PD law about the moving equilibrium, gains ``(kp1, kd1, kp2, kd2)``;
* the tracking PD, the same law about the reference motion (:mod:`gym_libration.reference`),
  gains ``(kp1, kd1, kp2, kd2)``.

Every candidate is the benchmark's own policy of that law (:mod:`gym_libration.benchmark.laws`)
run by the benchmark's evaluation (:func:`gym_libration.benchmark.evaluation.evaluate`: the
native vector env, the law applied at the control interval with a zero-order hold, the RK4
step), exactly what ``libration evaluate --policy tuned-pd`` measures afterwards.

Objective (maximised): the optimality score of
:func:`gym_libration.suites.bounds.optimality_score`, the headline metric, against the
minimum-time bounds of the tuning scenarios (the shipped bounds of the validation suite, or
``--bounds FILE``): per scenario ``min(1, b/t)``, a tumble or a motion that never settles
scoring 0 (a failure); ties are broken by ``1e-4 ×`` the mean damping time clipped at the
horizon, relative to the horizon (:func:`objective`). Search: a log-spaced grid, then scipy's
Nelder–Mead from the best grid point (in log-gain coordinates, so gains stay positive).

The scenarios are the *validation* suite by default (or scenario files, with ``--bounds``); the
standard suite, the benchmark, is refused.

The paper's own gain (the ``"paper"`` entry) is not tuned: see :data:`PAPER_GAIN`.

Usage (from the repository root)::

    python -m agents.baselines.tune --scenarios validation \
        --out gym_libration/data/tuned_gains.json
    # re-tune one law, keep the others' entries of the file:
    python -m agents.baselines.tune --laws tracking_pd --out gym_libration/data/tuned_gains.json
"""

from __future__ import annotations

import argparse
import itertools
import json
import math
import sys
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from scipy.optimize import minimize

from gym_libration.benchmark.evaluation import evaluate
from gym_libration.benchmark.optimal import cached_bound
from gym_libration.benchmark.tuned import TUNED_LAWS, TunedLaw
from gym_libration.inputs import parse_once
from gym_libration.suites.bounds import bounds_for, read_bounds
from gym_libration.suites.scenarios import Scenario, load_scenarios, refuse_test_suite

#: Version of the ``tuned_gains.json`` layout.
GAINS_VERSION = 1
#: Default output file (inside the package, read by the evaluation's named baselines).
DEFAULT_OUT = Path(__file__).resolve().parents[2] / "gym_libration" / "data" / "tuned_gains.json"

#: The paper's proportional gain ``μ1 = μ2 = 1``. The OCR of Figs. 9–10 lost their legends, so
#: the value cannot be read off them; the text says the law is *linearly* proportional
#: (Eq. 24) with the flap bound of Eq. 25, ``τ_max = 2`` (Eq. 26), and that the worst
#: disturbance considered is ``ψ0' = φ0' = 2.0``. ``μ = τ_max / 2 = 1`` is the largest gain for
#: which ``|μ q'| ≤ τ_max`` holds over that whole disturbance range, i.e. the law stays the
#: linear one the paper writes; with it the paper's claim (circular orbit, ``τ_max = 2``,
#: ``ψ0' = φ0' = 2`` damped within three orbits) holds in this implementation (tested in
#: ``tests/test_tune.py``).
PAPER_GAIN = {"mu1": 1.0, "mu2": 1.0}

#: Default tuning scenarios: the validation suite (its bounds are shipped).
DEFAULT_SCENARIOS = "validation"
#: Default grids [-]: the proportional gains and the PD gains per axis.
MU_GRID = (0.25, 0.5, 1.0, 2.0, 4.0, 8.0)
KP_GRID = (0.5, 1.5, 4.5)
KD_GRID = (1.0, 2.0, 4.0, 8.0)
#: Weight of the tie-breaking mean damping time (clipped at the horizon, over the horizon) [-].
TIE_WEIGHT = 1e-4


@dataclass(frozen=True)
class TuneResult:
    """Best gains of one law and their objective.

    :ivar gains: gain name → value [-].
    :ivar optimality_score: the optimality score over the tuning scenarios [-] (1: every
        scenario as fast as its bound).
    :ivar median_damping_time: median damping time over the tuning scenarios [orbits] (inf if
        more than half never settle).
    :ivar tumbles: number of tuning scenarios that tumbled.
    :ivar evaluations: number of gain sets evaluated (grid + optimizer).
    """

    gains: dict[str, float]
    optimality_score: float
    median_damping_time: float
    tumbles: int
    evaluations: int


def resolve_scenarios(spec: str) -> list[Scenario]:
    """Tuning scenarios: comma-separated suite names (``"validation"``) or JSON files (their
    union); never ``"standard"``."""
    parts = [p.strip() for p in str(spec).split(",") if p.strip()]
    if not parts:
        raise ValueError("scenarios must name at least one source")
    if "standard" in parts:
        raise ValueError("scenarios='standard' is the benchmark and must not be tuned on; use "
                         "'validation' or a scenario file")
    scs = [s for p in parts for s in load_scenarios(p)]
    refuse_test_suite(scs, f"tuning scenarios {spec!r}")  # its file or a copy, by content
    return scs


def tuning_bounds(scenarios: Sequence[Scenario], bounds_file: str | Path | None = None
                  ) -> dict[str, float | None]:
    """Scenario name → minimum-time bound [orbits] of the tuning scenarios: from
    ``bounds_file`` (``libration bounds``' output), else the shipped bounds
    (:func:`gym_libration.suites.bounds.bounds_for`); ValueError when no scenario has one."""
    b = (read_bounds(bounds_file, scenarios) if bounds_file is not None else None)
    out = dict(zip((s.name for s in scenarios), bounds_for(scenarios, b, cached=cached_bound)))
    if all(v is None for v in out.values()):
        raise ValueError("no minimum-time bound is known for any tuning scenario, so the "
                         "optimality score is undefined: tune on a shipped suite "
                         "('validation') or write the bounds with `libration bounds` and pass "
                         "--bounds FILE")
    return out


def objective(summary: Mapping[str, Any], horizon: float) -> float:
    """``−score + TIE_WEIGHT · capped mean damping time / horizon`` of an evaluation's
    ``summary`` (module docstring); lower is better."""
    score = summary["optimality_score"]
    if score is None:
        raise ValueError("the evaluation has no optimality score (no scenario has a bound)")
    return -float(score) + TIE_WEIGHT * float(summary["mean_damping_time_capped_orbits"]) / horizon


class _Tuner:
    """Evaluates gain vectors of one tuned law on fixed scenarios, remembering every result."""

    def __init__(self, law: TunedLaw, scenarios: Sequence[Scenario],
                 bounds: Mapping[str, float | None]) -> None:
        self.law = law
        self.names = law.gain_names
        self.scenarios = list(scenarios)
        self.bounds = dict(bounds)
        self.horizon = float(max(s.orbits for s in self.scenarios))
        self.cache: dict[tuple[float, ...], tuple[float, dict[str, Any]]] = {}

    def evaluate(self, gain_sets: Sequence[Sequence[float]]) -> list[float]:
        """Objective of each gain set (each a run of the benchmark's evaluation)."""
        todo = [tuple(map(float, g)) for g in gain_sets]
        for g in dict.fromkeys(todo):
            if g not in self.cache:
                policy = self.law.policy(**dict(zip(self.names, g)))
                summary = evaluate(policy, self.scenarios, bounds=self.bounds)["summary"]
                self.cache[g] = (objective(summary, self.horizon), summary)
        return [self.cache[g][0] for g in todo]

    def best(self) -> TuneResult:
        g, (_, sm) = min(self.cache.items(), key=lambda kv: kv[1][0])
        med = sm["median_damping_time_orbits"]
        return TuneResult(gains=dict(zip(self.names, g)),
                          optimality_score=float(sm["optimality_score"]),
                          median_damping_time=math.inf if med is None else float(med),
                          tumbles=int(sm["tumbles"]), evaluations=len(self.cache))


def _tune(tuner: _Tuner, grid: list[tuple[float, ...]], maxiter: int) -> TuneResult:
    tuner.evaluate(grid)
    x0 = np.log(np.maximum(np.array(list(tuner.best().gains.values())), 1e-6))
    if maxiter > 0:
        minimize(lambda z: tuner.evaluate([np.exp(z)])[0], x0, method="Nelder-Mead",
                 options={"maxiter": maxiter, "initial_simplex": _simplex(x0, 0.3),
                          "xatol": 1e-3, "fatol": 1e-6})
    return tuner.best()


def _simplex(x0: np.ndarray, step: float) -> np.ndarray:
    """Initial simplex: ``x0`` and one vertex per coordinate moved by ``step`` (log units)."""
    return np.vstack([x0] + [x0 + step * np.eye(x0.size)[i] for i in range(x0.size)])


def _law(key: str) -> TunedLaw:
    return next(t for t in TUNED_LAWS.values() if t.key == key)


def tune_proportional(scenarios: Sequence[Scenario], bounds: Mapping[str, float | None],
                      grid: Sequence[float] | None = None, maxiter: int = 60) -> TuneResult:
    """Tune ``(μ1, μ2)`` of the velocity-proportional law (Eq. 24–25): grid then Nelder–Mead.

    :param bounds: scenario name → bound [orbits] (:func:`tuning_bounds`).
    :param grid: gains per axis (default :data:`MU_GRID`)."""
    grid = MU_GRID if grid is None else grid
    tuner = _Tuner(_law("proportional"), scenarios, bounds)
    return _tune(tuner, list(itertools.product(grid, grid)), maxiter)


def tune_pd(scenarios: Sequence[Scenario], bounds: Mapping[str, float | None],
            kp_grid: Sequence[float] | None = None, kd_grid: Sequence[float] | None = None,
            maxiter: int = 120, key: str = "pd") -> TuneResult:
    """Tune ``(kp1, kd1, kp2, kd2)`` of the saturated PD law (``key="tracking_pd"``: the
    tracking PD, about the reference motion): grid then Nelder–Mead (default grids
    :data:`KP_GRID`, :data:`KD_GRID`)."""
    kp_grid = KP_GRID if kp_grid is None else kp_grid
    kd_grid = KD_GRID if kd_grid is None else kd_grid
    tuner = _Tuner(_law(key), scenarios, bounds)
    grid = list(itertools.product(kp_grid, kd_grid, kp_grid, kd_grid))
    return _tune(tuner, grid, maxiter)


def tune_tracking_pd(scenarios: Sequence[Scenario], bounds: Mapping[str, float | None],
                     kp_grid: Sequence[float] | None = None,
                     kd_grid: Sequence[float] | None = None, maxiter: int = 120) -> TuneResult:
    """Tune the tracking PD exactly as :func:`tune_pd`."""
    return tune_pd(scenarios, bounds, kp_grid, kd_grid, maxiter, key="tracking_pd")


#: The tuned laws: key in ``tuned_gains.json``, tuner, default Nelder–Mead iterations.
LAWS = {"proportional": (tune_proportional, 60), "pd": (tune_pd, 120),
        "tracking_pd": (tune_tracking_pd, 120)}


def gains_document(results: dict[str, TuneResult], scenarios_spec: str, n_scenarios: int,
                   n_bounds: int, previous: dict | None = None) -> dict:
    """The ``tuned_gains.json`` document (layout version :data:`GAINS_VERSION`); laws not in
    ``results`` keep their entries of ``previous``."""
    prev = previous or {}
    objective = dict(prev.get("objective", {}))
    objective.update({
        "name": "optimality score (gym_libration.suites.bounds.optimality_score, maximised) "
                "against the minimum-time bounds of the tuning scenarios: min(1, bound / damping "
                "time) per scenario with a bound, tumbles and unsettled motions scoring 0 "
                "(gym_libration.metrics.damping_time, tol 0.02 rad, rate_tol 0.02)",
        "tie_break": f"{TIE_WEIGHT:g} x mean damping time clipped at the horizon, over the "
                     f"horizon",
        "scenarios": scenarios_spec,
        "n_scenarios": n_scenarios,
        "n_bounds": n_bounds,
    })
    doc = {"version": GAINS_VERSION}
    for key in LAWS:
        if key in results:
            r = results[key]
            doc[key] = r.gains
            objective[key] = {"optimality_score": r.optimality_score,
                              "median_damping_time_orbits": r.median_damping_time,
                              "tumbles": r.tumbles, "evaluations": r.evaluations}
        elif key in prev:
            doc[key] = prev[key]
    return {
        **doc,
        "paper": dict(PAPER_GAIN),
        "objective": objective,
        "source": "python -m agents.baselines.tune (grid, then scipy Nelder-Mead in log-gain "
                  "coordinates, each candidate run by gym_libration.benchmark.evaluation); "
                  "'paper' is mu1 = mu2 = 1, the largest gain keeping the paper's "
                  "linear law (Eq. 24) unsaturated for its worst disturbance 2.0 at tau_max = 2 "
                  "(Eq. 25); the OCR of Figs. 9-10 lost their legends (see PAPER_GAIN)",
    }


def build_parser() -> argparse.ArgumentParser:
    """Command-line options of ``python -m agents.baselines.tune``."""
    p = argparse.ArgumentParser(prog="python -m agents.baselines.tune", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--scenarios", default=DEFAULT_SCENARIOS,
                   help="comma-separated suite names ('validation') or scenario JSON files "
                        f"(default {DEFAULT_SCENARIOS!r}; never 'standard')")
    p.add_argument("--bounds", type=Path, default=None,
                   help="bounds file of the scenarios (`libration bounds`); default: the "
                        "shipped bounds of the suites")
    p.add_argument("--maxiter", type=int, default=None,
                   help="Nelder-Mead iterations per law (default 60 proportional, 120 PD)")
    p.add_argument("--laws", default=",".join(LAWS),
                   help=f"comma-separated laws to tune, of {list(LAWS)} (default all); the "
                        f"others keep their entries of the existing --out file")
    p.add_argument("--out", type=Path, required=True,
                   help=f"output JSON file (the package's is {DEFAULT_OUT})")
    return p


def main(argv: list[str] | None = None) -> int:
    """Entry point: tune the laws, write the gains file, print a summary."""
    args = parse_once(build_parser(), argv)
    try:
        scenarios = resolve_scenarios(args.scenarios)
        bounds = tuning_bounds(scenarios, args.bounds)
        laws = [k.strip() for k in args.laws.split(",") if k.strip()]
        bad = sorted(set(laws) - set(LAWS)) or ([] if laws else ["(none)"])
        if bad:
            raise ValueError(f"--laws: unknown {bad}; allowed: {list(LAWS)}")
        if args.maxiter is not None and args.maxiter < 0:
            raise ValueError(f"maxiter={args.maxiter} must be a whole number in [0, inf)")
    except (ValueError, FileNotFoundError) as exc:
        print(f"tune_baselines: error: {exc}", file=sys.stderr)
        return 2
    t0 = time.perf_counter()
    results = {}
    for key in laws:
        fn, default_iter = LAWS[key]
        results[key] = fn(scenarios, bounds,
                          maxiter=default_iter if args.maxiter is None else args.maxiter)
        r = results[key]
        print(f"{key} {r.gains}: optimality score {r.optimality_score:.4f}, median "
              f"{r.median_damping_time:.4f} orbits, {r.tumbles} tumbles "
              f"({r.evaluations} evaluations)")
    previous = json.loads(args.out.read_text()) if args.out.is_file() else None
    n_bounds = sum(b is not None for b in bounds.values())
    doc = gains_document(results, args.scenarios, len(scenarios), n_bounds, previous)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(doc, indent=2) + "\n")
    print(f"wrote {args.out} in {time.perf_counter() - t0:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())

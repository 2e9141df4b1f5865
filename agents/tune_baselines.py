"""Tune the classical baselines on the training distribution and write the gains file
(``--out``; the shipped one is ``gym_libration/data/tuned_gains.json``).

Three laws of :mod:`gym_libration.control` are tuned, so that the learned agents are compared
with baselines tuned as well as we can, not strawmen:

* the paper's velocity-proportional law (Eq. 24–25), gains ``(μ1, μ2)``;
* the saturated PD law about the moving equilibrium, gains ``(kp1, kd1, kp2, kd2)``;
* the tracking PD, the same law about the reference motion (:mod:`gym_libration.reference`),
  gains ``(kp1, kd1, kp2, kd2)``. It needs the reference, so its candidates run through the
  native vector env (:func:`env_damping_times`), the other two through the compiled
  propagator; all three apply the law at the control interval with a zero-order hold, the
  same RK4 step.

Objective (minimised): the median damping time [orbits] of
:func:`gym_libration.metrics.damping_time`
over the tuning scenarios, a tumble or a motion that never settles counting as ``inf``; ties are
broken by ``1e-4 ×`` the mean damping time clipped at the horizon, a term below half a control
interval (1/240 orbit) so it never outranks the median. Search: a log-spaced grid, then scipy's
Nelder–Mead from the best grid point (in log-gain coordinates, so gains stay positive).

The scenarios are the *validation* suite and a seeded sample of 100 draws of the training
distribution (the env's randomization ranges and disturbance), by default; the standard suite,
the benchmark, is refused. Every candidate's law is evaluated at the control interval
(zero-order hold), exactly what the environment does with the matching policy.

The paper's own gain (the ``"paper"`` entry) is not tuned: see :data:`PAPER_GAIN`.

Usage (from the repository root)::

    python -m agents.tune_baselines --scenarios validation,sampled:100 --seed 0 \
        --out gym_libration/data/tuned_gains.json
    python -m agents.tune_baselines --laws tracking_pd --out gym_libration/data/tuned_gains.json
        # re-tune one law, keep the others
"""

from __future__ import annotations

import argparse
import itertools
import json
import math
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.optimize import minimize

from gym_libration import defaults as D
from gym_libration.benchmark.scenarios import Scenario, load_scenarios
from gym_libration.control import PD, Proportional, TrackingPD, law_deflection_rows
from gym_libration.integrators import propagate_batch
from gym_libration.metrics import damping_time
from gym_libration.params import N_PARAMS

#: Version of the ``tuned_gains.json`` layout.
GAINS_VERSION = 1

#: The paper's proportional gain ``μ1 = μ2 = 1``. The OCR of Figs. 9–10 lost their legends, so
#: the value cannot be read off them; the text says the law is *linearly* proportional
#: (Eq. 24) with the flap bound of Eq. 25, ``τ_max = 2`` (Eq. 26), and that the worst
#: disturbance considered is ``ψ0' = φ0' = 2.0``. ``μ = τ_max / 2 = 1`` is the largest gain for
#: which ``|μ q'| ≤ τ_max`` holds over that whole disturbance range, i.e. the law stays the
#: linear one the paper writes; with it the paper's claim (circular orbit, ``τ_max = 2``,
#: ``ψ0' = φ0' = 2`` damped within three orbits) holds in this implementation (tested in
#: ``tests/test_tune.py``).
PAPER_GAIN = {"mu1": 1.0, "mu2": 1.0}

#: Default tuning scenarios: the validation suite and a seeded sample of the training distribution.
DEFAULT_SCENARIOS = "validation,sampled:100"
#: Default grids [-]: the proportional gains and the PD gains per axis.
MU_GRID = (0.25, 0.5, 1.0, 2.0, 4.0, 8.0)
KP_GRID = (0.5, 1.5, 4.5)
KD_GRID = (1.0, 2.0, 4.0, 8.0)
#: Weight of the tie-breaking mean damping time (clipped at the horizon) [-].
TIE_WEIGHT = 1e-4
#: Members propagated per compiled call (bounds the memory of the stored histories).
CHUNK = 2048


@dataclass(frozen=True)
class TuneResult:
    """Best gains of one law and their objective.

    :ivar gains: gain name → value [-].
    :ivar median_damping_time: median damping time over the tuning scenarios [orbits] (inf if
        more than half never settle).
    :ivar tumbles: number of tuning scenarios that tumbled.
    :ivar evaluations: number of gain sets evaluated (grid + optimizer).
    """

    gains: dict[str, float]
    median_damping_time: float
    tumbles: int
    evaluations: int


def sample_scenarios(n: int, seed: int, orbits: int = D.EVAL_ORBITS) -> list[Scenario]:
    """``n`` scenarios drawn from the training distribution: ``K, e, B_fp`` uniform over the
    env's randomization ranges, ``ψ0', φ0' ~ U[−d, d]`` with the env's disturbance ``d``, from
    the equilibrium at perigee (the env's default reset)."""
    if n < 1:
        raise ValueError(f"n={n!r} must be a whole number in [1, inf)")
    rng = np.random.default_rng(seed)
    out = []
    for i in range(n):
        kw = {k: float(rng.uniform(lo, hi)) for k, (lo, hi) in D.RANDOMIZE_RANGES.items()}
        d = rng.uniform(-D.DISTURBANCE, D.DISTURBANCE, 2)
        out.append(Scenario(name=f"sample-{i}", dpsi0=float(d[0]), dphi0=float(d[1]),
                            orbits=orbits, **kw))
    return out


def resolve_scenarios(spec: str, seed: int) -> list[Scenario]:
    """Tuning scenarios: comma-separated ``"validation"``, ``"sampled:N"`` or JSON files (their
    union); never ``"standard"``."""
    parts = [p.strip() for p in str(spec).split(",") if p.strip()]
    if not parts:
        raise ValueError("scenarios must name at least one source")
    if len(parts) > 1:
        return [s for p in parts for s in resolve_scenarios(p, seed)]
    if spec == "standard":
        raise ValueError("scenarios='standard' is the benchmark and must not be tuned on; use "
                         "'validation', 'sampled:N' or a scenario file")
    if spec.startswith("sampled:"):
        try:
            n = int(spec.split(":", 1)[1])
        except ValueError:
            raise ValueError(f"scenarios={spec!r}: expected 'sampled:N' with N a whole number") \
                from None
        return sample_scenarios(n, seed)
    return load_scenarios(spec)


def damping_times(laws: Sequence[np.ndarray], scenarios: Sequence[Scenario],
                  step_deg: float = D.STEP_DEG) -> tuple[np.ndarray, np.ndarray]:
    """Damping time [orbits] of every (law, scenario) pair and whether it tumbled, both of
    shape (len(laws), len(scenarios)).

    :param laws: control-law arrays (``law.as_array()`` of :mod:`gym_libration.control`).
    :param scenarios: the scenarios (each with its own horizon and initial state).
    :param step_deg: control interval [deg of true anomaly].
    """
    if not laws or not scenarios:
        raise ValueError("need at least one law and one scenario")
    h = math.radians(step_deg)
    params = [s.params() for s in scenarios]
    P1 = np.array([p.as_array() for p in params]).reshape(len(scenarios), N_PARAMS)
    X1 = np.array([s.initial_state() for s in scenarios])
    th1 = np.array([s.theta0 for s in scenarios], dtype=float)
    C1 = np.array(laws, dtype=float)
    out = np.empty((len(laws), len(scenarios)))
    tumbled = np.zeros((len(laws), len(scenarios)), dtype=bool)
    for orbits in sorted({s.orbits for s in scenarios}):
        cols = np.array([j for j, s in enumerate(scenarios) if s.orbits == orbits])
        nsteps = round(orbits * 360.0 / step_deg)
        pairs = list(itertools.product(range(len(laws)), cols))
        for start in range(0, len(pairs), CHUNK):
            chunk = pairs[start:start + CHUNK]
            li = np.array([a for a, _ in chunk])
            si = np.array([b for _, b in chunk])
            n = len(chunk)
            hist = np.empty((n, nsteps + 1, 4))
            uhist = np.empty((n, nsteps, 2))
            axis = np.empty(n, np.int64)
            propagate_batch(th1[si].copy(), np.ascontiguousarray(X1[si]),
                            np.ascontiguousarray(P1[si]), np.ascontiguousarray(C1[li]), h,
                            nsteps, False, True, hist, uhist, np.empty((n, 4)),
                            np.empty(n, np.int64), axis, np.empty(n, np.int64),
                            np.empty((n, 2)))
            for k in range(n):
                theta = th1[si[k]] + h * np.arange(nsteps + 1)
                tumbled[li[k], si[k]] = axis[k] != 0
                out[li[k], si[k]] = damping_time(theta, hist[k], params[si[k]],
                                                 tumbled=bool(axis[k] != 0))
    return out, tumbled


class _PerMemberLaw:
    """A policy applying law row ``C[i]`` to member ``i`` (observation-based, compiled)."""

    def __init__(self, C: np.ndarray) -> None:
        self.C = np.ascontiguousarray(C, dtype=float)

    def predict(self, observation: np.ndarray, state=None, episode_start=None,
                deterministic: bool = True) -> tuple[np.ndarray, None]:
        obs = np.ascontiguousarray(observation, dtype=np.float64)
        out = np.empty((obs.shape[0], 2))
        law_deflection_rows(self.C, obs, 0.0, out)
        return out, None


def env_damping_times(laws: Sequence[np.ndarray], scenarios: Sequence[Scenario],
                      step_deg: float = D.STEP_DEG) -> tuple[np.ndarray, np.ndarray]:
    """:func:`damping_times` through the native vector env (laws acting on its observation,
    such as :class:`~gym_libration.control.TrackingPD`), in chunks of :data:`CHUNK` members."""
    from gym_libration.benchmark.evaluation import rollout

    if not laws or not scenarios:
        raise ValueError("need at least one law and one scenario")
    out = np.empty((len(laws), len(scenarios)))
    tumbled = np.zeros((len(laws), len(scenarios)), dtype=bool)
    pairs = list(itertools.product(range(len(laws)), range(len(scenarios))))
    for start in range(0, len(pairs), CHUNK):
        chunk = pairs[start:start + CHUNK]
        scs = [scenarios[b] for _, b in chunk]
        ro = rollout(_PerMemberLaw(np.array([laws[a] for a, _ in chunk])), scs, step_deg=step_deg)
        for k, (a, b) in enumerate(chunk):
            th, xs, _ = ro.member(k)
            tumbled[a, b] = bool(ro.tumbled[k])
            out[a, b] = damping_time(th, xs, scs[k].params(), tumbled=tumbled[a, b])
    return out, tumbled


def objective(times: np.ndarray, horizon: np.ndarray) -> float:
    """Median damping time [orbits] plus the tie-breaker (module docstring); lower is better."""
    med = float(np.median(times))
    if not math.isfinite(med):
        return math.inf
    return med + TIE_WEIGHT * float(np.mean(np.minimum(times, horizon)))


class _Tuner:
    """Evaluates gain vectors of one law on fixed scenarios, remembering every result."""

    def __init__(self, names: tuple[str, ...], make_law, scenarios: Sequence[Scenario],
                 times_fn=damping_times) -> None:
        self.names = names
        self.times_fn = times_fn
        self.make_law = make_law
        self.scenarios = list(scenarios)
        self.horizon = np.array([s.orbits for s in scenarios], dtype=float)
        self.cache: dict[tuple[float, ...], tuple[float, np.ndarray, np.ndarray]] = {}

    def evaluate(self, gain_sets: Sequence[Sequence[float]]) -> list[float]:
        """Objective of each gain set (batched in one propagation)."""
        todo = [tuple(map(float, g)) for g in gain_sets]
        new = [g for g in dict.fromkeys(todo) if g not in self.cache]
        if new:
            times, tumbled = self.times_fn([self.make_law(*g).as_array() for g in new],
                                           self.scenarios)
            for g, t, tb in zip(new, times, tumbled):
                self.cache[g] = (objective(t, self.horizon), t, tb)
        return [self.cache[g][0] for g in todo]

    def best(self) -> TuneResult:
        g, (_, t, tb) = min(self.cache.items(), key=lambda kv: kv[1][0])
        return TuneResult(gains=dict(zip(self.names, g)), median_damping_time=float(np.median(t)),
                          tumbles=int(np.sum(tb)), evaluations=len(self.cache))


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


def tune_proportional(scenarios: Sequence[Scenario], grid: Sequence[float] | None = None,
                      maxiter: int = 60) -> TuneResult:
    """Tune ``(μ1, μ2)`` of the velocity-proportional law (Eq. 24–25): grid (default
    :data:`MU_GRID`, read at the call) then Nelder–Mead."""
    grid = MU_GRID if grid is None else grid
    tuner = _Tuner(("mu1", "mu2"), Proportional, scenarios)
    return _tune(tuner, list(itertools.product(grid, grid)), maxiter)


def _pd_grid(kp_grid: Sequence[float] | None, kd_grid: Sequence[float] | None) -> list:
    """The PD candidates: :data:`KP_GRID` × :data:`KD_GRID` per axis unless given (read at
    the call, so that a changed module grid is the one used)."""
    kp = KP_GRID if kp_grid is None else kp_grid
    kd = KD_GRID if kd_grid is None else kd_grid
    return list(itertools.product(kp, kd, kp, kd))


def tune_pd(scenarios: Sequence[Scenario], kp_grid: Sequence[float] | None = None,
            kd_grid: Sequence[float] | None = None, maxiter: int = 120) -> TuneResult:
    """Tune ``(kp1, kd1, kp2, kd2)`` of the saturated PD law: grid then Nelder–Mead."""
    tuner = _Tuner(("kp1", "kd1", "kp2", "kd2"), PD, scenarios)
    return _tune(tuner, _pd_grid(kp_grid, kd_grid), maxiter)


def tune_tracking_pd(scenarios: Sequence[Scenario], kp_grid: Sequence[float] | None = None,
                     kd_grid: Sequence[float] | None = None, maxiter: int = 120) -> TuneResult:
    """Tune the tracking PD (about the reference motion) exactly as :func:`tune_pd`, its
    candidates run through the vector env (:func:`env_damping_times`)."""
    tuner = _Tuner(("kp1", "kd1", "kp2", "kd2"), TrackingPD, scenarios, env_damping_times)
    return _tune(tuner, _pd_grid(kp_grid, kd_grid), maxiter)


#: The tuned laws: key in ``tuned_gains.json``, tuner, default Nelder–Mead iterations.
LAWS = {"proportional": (tune_proportional, 60), "pd": (tune_pd, 120),
        "tracking_pd": (tune_tracking_pd, 120)}


def gains_document(results: dict[str, TuneResult], scenarios_spec: str, n_scenarios: int,
                   seed: int, previous: dict | None = None) -> dict:
    """The ``tuned_gains.json`` document (layout version :data:`GAINS_VERSION`); laws not in
    ``results`` keep their entries of ``previous``."""
    prev = previous or {}
    objective = dict(prev.get("objective", {}))
    objective.update({
        "name": "median damping time [orbits] over the tuning scenarios, tumbles and "
                "unsettled motions counted as inf (gym_libration.metrics.damping_time, "
                "tol 0.02 rad, rate_tol 0.02)",
        "tie_break": f"{TIE_WEIGHT:g} x mean damping time clipped at the horizon",
        "scenarios": scenarios_spec,
        "n_scenarios": n_scenarios,
    })
    doc = {"version": GAINS_VERSION}
    for key in LAWS:
        if key in results:
            doc[key] = results[key].gains
            objective[key] = {"median_damping_time_orbits": results[key].median_damping_time,
                              "tumbles": results[key].tumbles,
                              "evaluations": results[key].evaluations}
        elif key in prev:
            doc[key] = prev[key]
    return {
        **doc,
        "paper": dict(PAPER_GAIN),
        "objective": objective,
        "seed": seed,
        "source": "python -m agents.tune_baselines (grid, then scipy Nelder-Mead in log-gain "
                  "coordinates); 'paper' is mu1 = mu2 = 1, the largest gain keeping the paper's "
                  "linear law (Eq. 24) unsaturated for its worst disturbance 2.0 at tau_max = 2 "
                  "(Eq. 25); the OCR of Figs. 9-10 lost their legends (see PAPER_GAIN)",
    }


def build_parser() -> argparse.ArgumentParser:
    """Command-line options of ``python -m agents.tune_baselines``."""
    p = argparse.ArgumentParser(prog="python -m agents.tune_baselines", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--scenarios", default=DEFAULT_SCENARIOS,
                   help="comma-separated 'validation', 'sampled:N' or scenario JSON files "
                        f"(default {DEFAULT_SCENARIOS!r}; never 'standard')")
    p.add_argument("--seed", type=int, default=0, help="seed of 'sampled:N' scenarios")
    p.add_argument("--maxiter", type=int, default=None,
                   help="Nelder-Mead iterations per law (default 60 proportional, 120 PD)")
    p.add_argument("--laws", default=",".join(LAWS),
                   help=f"comma-separated laws to tune, of {list(LAWS)} (default all); the "
                        f"others keep their entries of the existing --out file")
    p.add_argument("--out", type=Path, required=True,
                   help="output JSON file (the shipped one, read by the evaluation's named "
                        "baselines: gym_libration/data/tuned_gains.json)")
    return p


def main(argv: list[str] | None = None) -> int:
    """Entry point: tune the laws of ``--laws`` (all three by default), write the gains file,
    print a summary."""
    args = build_parser().parse_args(argv)
    try:
        scenarios = resolve_scenarios(args.scenarios, args.seed)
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
        results[key] = fn(scenarios, maxiter=default_iter if args.maxiter is None else args.maxiter)
        r = results[key]
        print(f"{key} {r.gains}: median {r.median_damping_time:.4f} orbits, {r.tumbles} tumbles "
              f"({r.evaluations} evaluations)")
    previous = json.loads(args.out.read_text()) if args.out.is_file() else None
    doc = gains_document(results, args.scenarios, len(scenarios), args.seed, previous)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(doc, indent=2) + "\n")
    print(f"wrote {args.out} in {time.perf_counter() - t0:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())

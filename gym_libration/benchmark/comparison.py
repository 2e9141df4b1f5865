"""Side-by-side comparison of several policies on one suite (``libration demo``).

Every policy goes through :func:`gym_libration.benchmark.evaluation.rollout` (the same vector env,
dynamics, control interval and horizon) and :func:`~gym_libration.benchmark.evaluation.summarize` (the
damping metrics of :mod:`gym_libration.metrics`). :func:`compare` adds per-policy aggregates
and the check of the learned agents against the targets of the agents issue; :func:`plot`
draws damping time per scenario per policy and the responses of one hard scenario overlaid.

Aggregates of one policy over the suite:

* ``median_damping_time_orbits``: median over all scenarios, an unsettled one counting as
  ``inf`` (JSON null when the median itself is infinite);
* ``settled_fraction``, ``tumbles``;
* ``median_residual_psi`` / ``median_residual_phi`` [rad]: medians of the residual amplitudes
  over the scenarios the policy did not tumble in;
* ``median_control_effort`` [-]: median of ``∫(|u1| + |u2|) dθ`` over all scenarios;
* ``optimality_score``: the fraction of the best known time, capped at 1: mean over the
  scenarios with a bound (best known damping time) of ``min(1, bound / damping time)``, 0 when
  unsettled or tumbled (:mod:`gym_libration.suites.bounds`; null without bounds), with
  ``n_bounds`` and ``beats_best_known`` (scenarios settled strictly faster than the bound);
* ``mean_damping_time_capped_orbits``: mean damping time, unsettled or tumbled counting as the
  horizon.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from ..checks import check_number, none_as_inf
from ..suites.scenarios import Scenario
from .evaluation import Rollout, make_policy, rollout, summarize

#: The project's published targets for the learned agents (standard suite, checked by
#: :func:`target_check`). Tier 1, the user's goal, for each pure agent: a higher optimality
#: score and a lower median damping time than the paper's law and tuned proportional, and no
#: more tumbles than the paper's law. Tier 2, the aim, for the best agent: an optimality score
#: of at least ``score_min`` and ``score_margin`` above the best classical law, no more tumbles
#: and no longer median than it, and no slower than the paper's law on ``paper_share`` of the
#: scenarios.
PUBLISHED_TARGETS = {"score_min": 0.78, "score_margin": 0.10, "paper_share": 0.9}
#: The 0.1.0 median target (0.9 × tuned PD), kept for ``scripts/results_vs_bound.py``.
TARGET_VS_PD = 0.9


def _median(values: Sequence[float | None]) -> float | None:
    """Median with ``None`` read as ``inf``; ``None`` when the median is infinite or empty."""
    a = np.array([math.inf if v is None else float(v) for v in values])
    if a.size == 0:
        return None
    m = float(np.median(a))
    return m if math.isfinite(m) else None


def aggregate(result: dict[str, Any]) -> dict[str, Any]:
    """The module's aggregates of one :func:`~gym_libration.benchmark.evaluation.summarize` result."""
    rows = result["scenarios"]
    alive = [r for r in rows if not r["tumbled"]]
    s = result["summary"]
    return {
        "median_damping_time_orbits": s["median_damping_time_orbits"],
        "settled_fraction": s["settled_fraction"],
        "tumbles": s["tumbles"],
        "median_residual_psi": _median([r["residual_psi"] for r in alive]),
        "median_residual_phi": _median([r["residual_phi"] for r in alive]),
        "median_control_effort": _median([r["control_effort"] for r in rows]),
        "optimality_score": s.get("optimality_score"),
        "mean_damping_time_capped_orbits": s.get("mean_damping_time_capped_orbits"),
        "n_bounds": s.get("n_bounds", 0),
        "beats_best_known": s.get("beats_best_known", 0),
        "n_scenarios": s["n_scenarios"],
    }


def _times(result: dict[str, Any], name: str) -> np.ndarray:
    return np.array([none_as_inf(r["damping_time_orbits"])
                     for r in result["policies"][name]["evaluation"]["scenarios"]])


def target_check(result: dict[str, Any], learned: Sequence[str], paper: str,
                 proportional: str, classical: Sequence[str]) -> dict[str, Any]:
    """Each learned policy of a :func:`compare` result against :data:`PUBLISHED_TARGETS`.

    The best classical law is the one of ``classical`` with the highest optimality score (the
    lowest median damping time where no scores exist). A null score counts as 0.
    """
    agg = {k: v["aggregate"] for k, v in result["policies"].items()}

    def score(name: str) -> float:
        v = agg[name].get("optimality_score")
        return 0.0 if v is None else float(v)

    best = max(classical, key=lambda b: (score(b), -none_as_inf(agg[b]["median_damping_time_orbits"])))
    t = PUBLISHED_TARGETS
    paper_t = _times(result, paper)
    out: dict[str, Any] = {"best_classical": best, "targets": dict(t)}
    for name in learned:
        a = agg[name]
        med = none_as_inf(a["median_damping_time_orbits"])
        tier1 = {
            "score_above_paper": score(name) > score(paper),
            "score_above_tuned_proportional": score(name) > score(proportional),
            "median_below_paper": med < none_as_inf(agg[paper]["median_damping_time_orbits"]),
            "median_below_tuned_proportional":
                med < none_as_inf(agg[proportional]["median_damping_time_orbits"]),
            "tumbles_at_most_paper": a["tumbles"] <= agg[paper]["tumbles"],
        }
        share = float(np.mean(_times(result, name) <= paper_t))
        tier2 = {
            "score_at_least_min": score(name) >= t["score_min"],
            "score_margin_over_best_classical": score(name) >= score(best) + t["score_margin"],
            "tumbles_at_most_best_classical": a["tumbles"] <= agg[best]["tumbles"],
            "median_at_most_best_classical":
                med <= none_as_inf(agg[best]["median_damping_time_orbits"]),
            "no_slower_than_paper_share": share >= t["paper_share"],
        }
        out[name] = {"tier1": {k: bool(v) for k, v in tier1.items()},
                     "tier1_met": all(tier1.values()),
                     "tier2": {k: bool(v) for k, v in tier2.items()},
                     "tier2_met": all(tier2.values()),
                     "optimality_score": a.get("optimality_score"),
                     "best_classical_score": agg[best].get("optimality_score"),
                     "share_no_slower_than_paper": share}
    return out


def reachability(bounds: Sequence[float | None], times: dict[str, Sequence[float | None]],
                 target: float) -> dict[str, Any]:
    """How far a median target is from the best damping times known, scenario by scenario.

    The *oracle* time of a scenario is the lowest of its minimum-time bound
    (:mod:`gym_libration.benchmark.optimal`, ``None``: unsolved) and the damping times every policy in
    ``times`` reached there (``None``: unsettled) [orbits]. The bounds are achievable times of
    a local solver, so the oracle is the best *known*, an upper bound on the true minimum; the
    headroom says how close to it a policy's median must come.

    :param bounds: bound per scenario [orbits]. :param times: policy name → damping time per
        scenario, in the order of ``bounds``. :param target: the median to reach [orbits].
    :returns: ``oracle_median`` [orbits] (``None`` if infinite), ``target`` [orbits],
        ``headroom`` = target / oracle median (below 1: out of reach; 1.02: the median must come
        within 2 % of the oracle's), ``n_scenarios``, ``n_above_target`` (scenarios whose
        oracle time exceeds the target: no known control settles them by then) and the oracle
        times themselves.
    """
    n = len(bounds)
    if n == 0:
        raise ValueError("reachability needs at least one scenario")
    for name, t in times.items():
        if len(t) != n:
            raise ValueError(f"times[{name!r}] has {len(t)} entries, bounds has {n}")
    check_number("target", target, 0.0, lo_open=True)
    oracle = [min([none_as_inf(bounds[i])] + [none_as_inf(t[i]) for t in times.values()]) for i in range(n)]
    med = _median(oracle)
    return {"oracle_median": med, "target": target,
            "headroom": None if med is None else target / med, "n_scenarios": n,
            "n_above_target": sum(o > target for o in oracle),
            "oracle": [o if math.isfinite(o) else None for o in oracle]}


def compare(policies: dict[str, Any], scenarios: Sequence[Scenario],
            horizon_orbits: float | None = None,
            bounds: dict[str, float | None] | None = None
            ) -> tuple[dict[str, Any], dict[str, Rollout]]:
    """Evaluate every policy (name → SPEC string or policy object) on ``scenarios``
    (``bounds``: scenario name → minimum-time bound, default the shipped / cached ones, see
    :func:`~gym_libration.benchmark.evaluation.summarize`).

    :returns: ``(result, rollouts)``: ``result = {"policies": {name: {"spec", "aggregate",
        "evaluation"}}}`` (``evaluation`` is the JSON of :func:`summarize`) and the rollouts by
        name (for :func:`plot`).
    """
    if not policies:
        raise ValueError("compare needs at least one policy")
    result: dict[str, Any] = {"policies": {}}
    rollouts: dict[str, Rollout] = {}
    for name, spec in policies.items():
        pol = make_policy(spec) if isinstance(spec, str) else spec
        ro = rollout(pol, scenarios, horizon_orbits)
        ev = summarize(ro, spec if isinstance(spec, str) else repr(pol), horizon_orbits,
                       bounds=bounds)
        rollouts[name] = ro
        result["policies"][name] = {"spec": spec if isinstance(spec, str) else repr(pol),
                                    "aggregate": aggregate(ev), "evaluation": ev}
    return result, rollouts


def hard_scenario(result: dict[str, Any], scenarios: Sequence[Scenario]) -> int:
    """Index of the scenario whose responses :func:`plot` overlays: among the ``hard`` ones
    (all when none is named so), the one most policies settle, ties to the largest median
    damping time over the policies that settle it."""
    evs = [p["evaluation"]["scenarios"] for p in result["policies"].values()]
    idx = [i for i, s in enumerate(scenarios) if "hard" in s.name] or list(range(len(scenarios)))

    def key(i: int) -> tuple[int, float]:
        times = [ev[i]["damping_time_orbits"] for ev in evs]
        done = [t for t in times if t is not None]
        return len(done), float(np.median(done)) if done else 0.0

    return max(idx, key=key)


def table(result: dict[str, Any]) -> str:
    """The one table: a row per policy with the aggregates."""
    w = max([20] + [len(name) for name in result["policies"]])
    head = (f"{'policy':{w}s} {'median damp [orb]':>17s} {'settled':>8s} {'tumbles':>8s} "
            f"{'res psi [rad]':>13s} {'res phi [rad]':>13s} {'effort':>8s} "
            f"{'optimality':>10s} {'capped mean [orb]':>17s}")
    lines = [head, "-" * len(head)]
    # optimality: mean over the scenarios with a minimum-time bound of min(1, bound / time);
    # capped mean: mean damping time, unsettled or tumbled counted as the horizon

    def f(v: float | None, spec: str) -> str:
        return "inf" if v is None else format(v, spec)

    for name, p in result["policies"].items():
        a = p["aggregate"]
        score = "-" if a.get("optimality_score") is None else format(a["optimality_score"], ".3f")
        lines.append(f"{name:{w}s} {f(a['median_damping_time_orbits'], '.3f'):>17s} "
                     f"{100 * a['settled_fraction']:7.0f}% {a['tumbles']:>4d}/{a['n_scenarios']:<3d} "
                     f"{f(a['median_residual_psi'], '.4f'):>13s} "
                     f"{f(a['median_residual_phi'], '.4f'):>13s} "
                     f"{f(a['median_control_effort'], '.2f'):>8s} "
                     f"{score:>10s} "
                     f"{f(a.get('mean_damping_time_capped_orbits'), '.3f'):>17s}")
    return "\n".join(lines)

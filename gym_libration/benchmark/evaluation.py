"""One honest evaluation for every controller: policies from a SPEC string, batched rollouts
through the environment's dynamics, damping metrics (:mod:`gym_libration.metrics`).

Every policy, classical or learned, is run by :func:`rollout` through the native vector env
(:class:`~gym_libration.envs.vector.LibrationVectorEnv`, one member per scenario, one compiled
call per control interval): same dynamics (RK4 over the 3° control interval, deflection held),
same observation, same horizon (the scenario's ``orbits``, default 10). A policy only sees
observations (layout of :mod:`gym_libration.observation`) and returns flap deflections.

The policies and their SPEC strings are those of :mod:`gym_libration.benchmark.policies`; any
callable ``obs -> action`` is one too (:mod:`gym_libration.benchmark.callables`), so a policy
trained elsewhere (CleanRL, RLlib, a hand-written law) is scored by :func:`evaluate` exactly
as the baselines are: damping times, tumbles, the optimality score against the shipped best
known times and ``beats_best_known``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from .. import defaults as D
from ..checks import finite_or_none
from ..envs.vector import LibrationVectorEnv
from ..metrics import damping_metrics
from ..reference import samples_per_orbit
from .callables import CallablePolicy
from .policies import Policy, make_policy
from .scenarios import CLASSES, Scenario, load_scenarios, scenario_class


@dataclass
class Rollout:
    """Trajectories of a suite, sampled at the control interval.

    ``theta`` (N, M+1) [rad], ``states`` (N, M+1, 4), ``torques`` (N, M, 2), ``rewards``
    (N, M); a member's samples past its own horizon ``steps[i]`` or past its tumble are NaN.
    """

    scenarios: list[Scenario]
    theta: np.ndarray
    states: np.ndarray
    torques: np.ndarray
    rewards: np.ndarray
    steps: np.ndarray
    tumbled: np.ndarray
    step_deg: float

    def member(self, i: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(theta, states, torques)`` of member ``i`` cut to its horizon (or its tumble)."""
        m = int(self.steps[i])
        return self.theta[i, :m + 1], self.states[i, :m + 1], self.torques[i, :m]


def as_policy(policy: Policy | str | Callable[[np.ndarray], Any], batched: bool = True) -> Policy:
    """A policy of the rollout: a SPEC string (:func:`make_policy`), an object with SB3's
    ``predict`` as it is, or a callable ``obs -> action`` (:class:`CallablePolicy`, ``batched``
    as there)."""
    if isinstance(policy, str):
        return make_policy(policy)
    if hasattr(policy, "predict"):
        return policy
    return CallablePolicy(policy, batched)


def rollout(policy: Policy | str, scenarios: Sequence[Scenario] | str,
            horizon_orbits: float | None = None,
            progress: Callable[[int, int], None] | None = None, **env_kwargs: Any) -> Rollout:
    """Run ``policy`` on every scenario in one batched vector env.

    :param policy: a policy (``predict``), a SPEC string or a callable ``obs (N, 18) ->
        action (N, 2)`` (:func:`as_policy`).
    :param scenarios: scenarios, or a suite name / JSON path for :func:`load_scenarios`.
    :param horizon_orbits: horizon [orbits] for all scenarios; default each scenario's ``orbits``.
    :param progress: called as ``progress(step, total)`` after every control interval.
    :param env_kwargs: environment keywords (reward weights, ``step_deg``); the parameters and
        initial states come from the scenarios.
    """
    pol = as_policy(policy)
    scs = load_scenarios(scenarios) if isinstance(scenarios, str) else list(scenarios)
    if not scs:
        raise ValueError("no scenarios to evaluate")
    n = len(scs)
    fixed = sorted({"randomize", "params", "autoreset_mode", "max_episode_steps"} & set(env_kwargs))
    if fixed:
        raise ValueError(f"rollout: {fixed} are set by the scenarios, not by keywords")
    step_deg = float(env_kwargs.get("step_deg", D.STEP_DEG))
    per_orbit = samples_per_orbit(step_deg)
    if horizon_orbits is not None:
        h = float(horizon_orbits)
        # the scenario files' rule for 'orbits': the metrics compare the last orbit with the
        # one before, so fewer than 2 orbits cannot settle
        if not (math.isfinite(h) and 2 <= h <= 1000 and h == int(h)):
            raise ValueError(f"horizon_orbits={horizon_orbits!r} must be a whole number in "
                             f"[2, 1000] (the scenario files' rule for 'orbits')")
        horizons = np.full(n, int(round(h * per_orbit)))
    else:
        horizons = np.array([s.orbits * per_orbit for s in scs])
    total = int(horizons.max())
    env = LibrationVectorEnv(n, max_episode_steps=total, params=[s.params() for s in scs],
                             **env_kwargs)
    obs, _ = env.reset(seed=0, options={"theta0": [s.theta0 for s in scs],
                                        "state": [s.initial_state() for s in scs]})
    theta = np.full((n, total + 1), np.nan)
    states = np.full((n, total + 1, 4), np.nan)
    torques = np.full((n, total, 2), np.nan)
    rewards = np.full((n, total), np.nan)
    theta[:, 0] = env.theta
    states[:, 0] = env.states
    live = np.ones(n, dtype=bool)
    tumbled = np.zeros(n, dtype=bool)
    steps = horizons.copy()
    pstate = None
    episode_start = np.ones(n, dtype=bool)
    for k in range(total):
        action, pstate = pol.predict(obs, state=pstate, episode_start=episode_start,
                                     deterministic=True)
        episode_start[:] = False
        obs, r, term, _, info = env.step(np.asarray(action, dtype=np.float64).reshape(n, 2))
        live &= k < horizons
        theta[live, k + 1] = env.theta[live]
        states[live, k + 1] = env.states[live]
        torques[live, k] = info["torques"][live]
        rewards[live, k] = r[live]
        hit = live & term
        tumbled |= hit
        steps[hit] = k + 1
        live &= ~term
        if progress is not None:
            progress(k + 1, total)
        if not live.any():
            break
    return Rollout(scenarios=scs, theta=theta, states=states, torques=torques, rewards=rewards,
                   steps=steps, tumbled=tumbled, step_deg=step_deg)


def evaluate(policy: Policy | str | Callable[[np.ndarray], Any],
             scenarios: Sequence[Scenario] | str = "standard",
             horizon_orbits: float | None = None,
             progress: Callable[[int, int], None] | None = None,
             bounds: Mapping[str, float | None] | None = None, batched: bool = True,
             **env_kwargs: Any) -> dict[str, Any]:
    """Evaluate ``policy`` on ``scenarios`` (:func:`rollout`, then :func:`summarize`).

    The one entry point for a policy of your own: ``policy`` is a SPEC string, an object with
    SB3's ``predict``, or any callable ``obs -> action`` (``batched=True``: ``(N, 18) -> (N, 2)``
    for all scenarios at once; ``batched=False``: ``(18,) -> (2,)``, :mod:`.callables`).

    :param scenarios: scenarios, or a shipped suite's name (default ``"standard"``) or a
        scenario JSON file.
    :param bounds: scenario name → best known damping time [orbits]; default the shipped
        bounds of the suites (:func:`summarize`).
    :returns: :func:`summarize`'s JSON: per scenario ``damping_time_orbits``, ``tumbled``,
        ``bound_orbits``...; ``summary`` with ``median_damping_time_orbits``, ``tumbles``,
        ``optimality_score`` (the fraction of the best known time, capped at 1), ``n_bounds``,
        ``beats_best_known`` and ``mean_damping_time_capped_orbits``.
    """
    pol = as_policy(policy, batched)
    ro = rollout(pol, scenarios, horizon_orbits, progress, **env_kwargs)
    return summarize(ro, policy if isinstance(policy, str) else repr(pol), horizon_orbits,
                     bounds=bounds)


def summarize(ro: Rollout, policy_name: str, horizon_orbits: float | None = None,
              bounds: Mapping[str, float | None] | None = None) -> dict[str, Any]:
    """The JSON-ready result of a rollout.

    ``{"policy", "horizon_orbits", "step_deg", "scenarios": [{"name", "damping_time_orbits"
    (null if infinite), "tumbled", "residual_psi", "residual_phi", "control_effort",
    "return", "bound_orbits"}], "summary": {"median_damping_time_orbits" (inf counted as inf,
    null if the median is infinite), "settled_fraction", "tumbles", "n_scenarios",
    "optimality_score", "mean_damping_time_capped_orbits", "n_bounds", "beats_best_known",
    "by_class"}}``; ``by_class`` gives the score and tumbles per scenario class (:func:`_by_class`).

    ``bound_orbits`` is the scenario's best known damping time (null: none known), from ``bounds``
    (scenario name → bound or None, validated: names outside the suite, negative or
    non-numeric values are a ValueError) or, without it, :func:`gym_libration.benchmark.bounds.
    default_bounds` (shipped suites: their shipped bounds; other scenarios: the cache).
    ``optimality_score`` (:func:`gym_libration.benchmark.bounds.optimality_score`, the fraction of
    the best known time, capped at 1) is null when no scenario has a bound;
    ``beats_best_known`` counts the scenarios settled strictly faster than their best known
    time (:func:`gym_libration.benchmark.bounds.beats_best_known`);
    ``mean_damping_time_capped_orbits`` counts an unsettled or tumbled scenario as its horizon.
    """
    from .bounds import beats_best_known, bounds_for, capped_mean_damping_time, optimality_score

    bound_list = bounds_for(ro.scenarios, bounds)
    rows = []
    damp = []
    for i, sc in enumerate(ro.scenarios):
        th, xs, us = ro.member(i)
        m = damping_metrics(th, xs, us, sc.params(), bool(ro.tumbled[i]))
        damp.append(m.damping_time_orbits)
        d = m.to_dict()
        rows.append({"name": sc.name, "damping_time_orbits": d["damping_time_orbits"],
                     "tumbled": m.tumbled, "residual_psi": d["residual_psi"],
                     "residual_phi": d["residual_phi"], "control_effort": m.control_effort,
                     "return": float(np.nansum(ro.rewards[i])), "bound_orbits": bound_list[i]})
    damp_a = np.array(damp)
    horizons = [horizon_orbits if horizon_orbits is not None else s.orbits for s in ro.scenarios]
    times = [r["damping_time_orbits"] for r in rows]
    tumbled = [bool(k) for k in ro.tumbled]
    orbits = sorted({s.orbits for s in ro.scenarios})
    return {
        "policy": policy_name,
        "horizon_orbits": (horizon_orbits if horizon_orbits is not None
                           else orbits[0] if len(orbits) == 1 else orbits),
        "step_deg": ro.step_deg,
        "scenarios": rows,
        "summary": {"median_damping_time_orbits": finite_or_none(float(np.median(damp_a))),
                    "settled_fraction": float(np.mean(np.isfinite(damp_a))),
                    "tumbles": int(ro.tumbled.sum()),
                    "n_scenarios": len(rows),
                    "optimality_score": optimality_score(times, bound_list, tumbled),
                    "mean_damping_time_capped_orbits": capped_mean_damping_time(times, horizons,
                                                                                tumbled),
                    "n_bounds": sum(b is not None for b in bound_list),
                    "beats_best_known": beats_best_known(times, bound_list, tumbled),
                    "by_class": _by_class(ro.scenarios, times, bound_list, tumbled)},
    }


def _by_class(scenarios: Sequence[Scenario], times: Sequence[float | None],
              bounds: Sequence[float | None], tumbled: Sequence[bool]) -> dict[str, Any]:
    """``{class: {"n_scenarios", "optimality_score", "n_bounds", "tumbles"}}`` over the classes of
    :func:`~gym_libration.benchmark.scenarios.scenario_class` present: where the score is lost."""
    from .bounds import optimality_score

    out: dict[str, Any] = {}
    for c in CLASSES:
        idx = [i for i, s in enumerate(scenarios) if scenario_class(s) == c]
        if idx:
            out[c] = {"n_scenarios": len(idx),
                      "optimality_score": optimality_score([times[i] for i in idx],
                                                           [bounds[i] for i in idx],
                                                           [tumbled[i] for i in idx]),
                      "n_bounds": sum(bounds[i] is not None for i in idx),
                      "tumbles": int(sum(tumbled[i] for i in idx))}
    return out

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

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .. import defaults as D
from ..checks import InputError, check_number, finite_or_none
from ..envs.reward import FORM_KEYWORDS
from ..envs.vector import LibrationVectorEnv
from ..inputs import check_samples
from ..metrics import damping_metrics
from ..reference import samples_per_orbit
from ..suites.inputs import bound_settings_of
from ..suites.scenarios import CLASSES, Scenario, as_scenarios, scenario_class
from .callables import CallablePolicy
from .inputs import evaluate_args
from .laws import LawPolicy
from .policies import Policy, make_policy
from .residual import ResidualPolicy
from .sb3_models import SB3Policy

#: Environment keywords that the scenarios set, with what sets them: a rollout refuses them
#: (write a scenario file instead), rather than run without them.
SET_BY_SCENARIOS = {
    **{k: f"the scenario field {k!r}" for k in ("K", "e", "B_fp", "n", "perigee_alt_km",
                                                  "tau_max")},
    "tau1_max": "the scenario field 'tau_max' (both axes)",
    "tau2_max": "the scenario field 'tau_max' (both axes)",
    "disturbance": "the scenario fields 'psi0', 'dpsi0', 'phi0', 'dphi0' (the initial state)",
    "randomize": "the scenarios' fields (each scenario is one fixed case)",
    "params": "the scenario fields 'K', 'e', 'B_fp', 'n', 'perigee_alt_km', 'tau_max'",
    "episode_orbits": "the scenario field 'orbits' (or horizon_orbits=)",
    "max_episode_steps": "the scenario field 'orbits' (or horizon_orbits=)",
    "autoreset_mode": "the rollout (one episode per scenario)",
}
#: Keywords that change the physics or the metric: applied (``lift_curve`` to every scenario's
#: flaps, ``band_tol``/``band_rate_tol`` to the damping metric as well as the reward) and
#: reported in the result's ``settings``; with values other than the shipped bounds' the
#: result has no optimality score (:func:`gym_libration.suites.bounds.settings_mismatch`).
RUN_KEYWORDS = ("step_deg", "lift_curve", "band_tol", "band_rate_tol")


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
    #: The run's settings (:data:`RUN_KEYWORDS`, ``horizon_orbits``, the reward keywords given).
    settings: dict[str, Any] = field(default_factory=dict)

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
    :param env_kwargs: environment keywords that change the physics or the metric
        (:data:`RUN_KEYWORDS`: ``step_deg``, ``lift_curve``, ``band_tol``, ``band_rate_tol``)
        or the reward (the ``return`` column): applied and recorded in ``settings``. The
        keywords that the scenarios set (:data:`SET_BY_SCENARIOS`: the parameters, the initial
        state, the horizon) are a ValueError naming the scenario field. The policy is fitted
        to them first (:func:`policy_for_run`: a law inverts the run's lift curve; settings
        the policy cannot run at are an InputError).
    """
    args = evaluate_args(horizon_orbits=horizon_orbits, progress=progress)
    horizon_orbits, progress = args.horizon_orbits, args.progress
    settings = run_settings(horizon_orbits, env_kwargs)
    pol, env_kwargs = policy_for_run(as_policy(policy), settings, env_kwargs)
    scs = as_scenarios(scenarios)
    if callable(getattr(pol, "knowing", None)):  # the optimal replay: the run's scenarios first
        pol = pol.knowing(scs)
    n = len(scs)
    step_deg = settings["step_deg"]
    per_orbit = samples_per_orbit(step_deg)
    if horizon_orbits is not None:  # a whole number in [2, 1000] (EvaluateArgs)
        horizons = np.full(n, horizon_orbits * per_orbit)
    else:
        horizons = np.array([s.orbits * per_orbit for s in scs])
    total = int(horizons.max())
    check_samples("rollout: scenarios x control intervals", n, total)
    env = LibrationVectorEnv(n, max_episode_steps=total, params=[
        s.params().replace(lift_curve=settings["lift_curve"]) for s in scs],
        **_env_keywords(env_kwargs))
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
        obs, r, term, _, info = env.step(_actions(action, n, pol))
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
                   steps=steps, tumbled=tumbled, step_deg=step_deg, settings=settings)


def _env_keywords(env_kwargs: Mapping[str, Any]) -> dict[str, Any]:
    """The run's keywords its env takes: ``lift_curve`` is in the members' params, and the
    band (:data:`RUN_KEYWORDS`: the damping metric's) goes to the env only for a reward form
    that reads it (:data:`~gym_libration.envs.reward.FORM_KEYWORDS`; the env refuses it
    otherwise)."""
    form = env_kwargs.get("reward", D.ENV_KWARGS["reward"])
    unread = {k for other, keys in FORM_KEYWORDS.items() if other != form for k in keys}
    return {k: v for k, v in env_kwargs.items() if k != "lift_curve"
            and not (k in ("band_tol", "band_rate_tol") and k in unread)}


def trained_forms(pol: Any) -> dict[str, str] | None:
    """The observation forms (:data:`gym_libration.observation.OBSERVATION_FORMS`: the phase
    and the cycle form) a saved SB3 model was trained on, alone or as a residual's correction
    (it converts the default observation to them itself, :meth:`SB3Policy.predict`); ``None``
    for any other policy."""
    learned = pol.learned if isinstance(pol, ResidualPolicy) else pol
    return dict(learned.forms) if isinstance(learned, SB3Policy) else None


def policy_for_run(pol: Policy, settings: Mapping[str, Any], env_kwargs: Mapping[str, Any]
                   ) -> tuple[Policy, dict[str, Any]]:
    """``pol`` fitted to a run's ``settings`` (:func:`run_settings`) and the keywords of the
    run's env, or InputError for settings the policy cannot run at, naming the setting:

    * a law (:class:`~gym_libration.benchmark.laws.LawPolicy`, a law SPEC) built without a
      lift curve inverts the run's ``lift_curve``, so that it commands the torque it means;
      one built for another lift curve is refused;
    * a policy with ``required_settings`` (a mapping setting → value: the ``optimal`` replay's
      sequences were solved at the default control interval, lift curve and band) is refused
      at any other value, naming the value it requires;
    * a saved SB3 model (:func:`trained_forms`) is evaluated in the observation forms it was
      trained on, converting the default observation itself: its env gives the default forms,
      and a ``phase_observation`` or ``cycle_observation`` other than its own is refused,
      naming both.
    """
    kw = dict(env_kwargs)
    lift = settings["lift_curve"]
    if isinstance(pol, LawPolicy):
        if pol.lift_curve not in (None, lift):
            raise InputError(f"rollout: policy {pol!r} was built for lift_curve="
                             f"{pol.lift_curve!r} but the run's lift_curve is {lift!r}: it would "
                             f"command other torques than it means; build it with "
                             f"lift_curve={lift!r} or without one (it then inverts the run's)")
        pol = pol.for_lift(lift)
    required = getattr(pol, "required_settings", None) or {}
    wrong = [(k, v) for k, v in required.items() if settings.get(k, D.ENV_KWARGS.get(k)) != v]
    if wrong:
        raise InputError("; ".join(f"rollout: policy {pol!r} runs only at {k}={v!r} (the "
                                   f"setting its actions were computed for), got {k}="
                                   f"{settings.get(k, D.ENV_KWARGS.get(k))!r}; drop {k} or pass "
                                   f"{k}={v!r}" for k, v in wrong))
    for key, own in (trained_forms(pol) or {}).items():
        given = kw.pop(key, None)
        if given is not None and given != own:
            raise InputError(f"rollout: {key}={given!r} is not the {key.split('_')[0]} form "
                             f"policy {pol!r} was trained on ({own!r}, recorded in its config): "
                             f"it is evaluated in its own form (it converts the default "
                             f"observation itself), so leave {key} out or pass {own!r}")
    return pol, kw


def _actions(action: Any, n: int, pol: Any) -> np.ndarray:
    """A policy's actions as (n, 2) float64, by the one number rule (a string, boolean or
    complex action is an InputError, as in the env); any other shape is refused, a (2, n)
    batch included."""
    from ..checks import check_array

    a = check_array(f"the actions of policy {pol!r}", action)
    if a.shape != (n, 2) and not (n == 1 and a.shape == (2,)):
        # a (2, N) batch has the right size but would be read column for row: scrambled
        raise InputError(f"the actions of policy {pol!r} must have shape ({n}, 2) (one row "
                         f"[a1, a2] per scenario), got {a.shape}")
    return a.reshape(n, 2)


def run_settings(horizon_orbits: float | None, env_kwargs: Mapping[str, Any]) -> dict[str, Any]:
    """The settings of a run (the result's ``settings``): :data:`RUN_KEYWORDS` (the defaults
    where not given), ``horizon_orbits`` and the other keywords given; ValueError for a
    keyword that the scenarios set (:data:`SET_BY_SCENARIOS`) or that is no env keyword."""
    fixed = [k for k in env_kwargs if k in SET_BY_SCENARIOS]
    if fixed:
        raise InputError("; ".join(f"rollout: keyword {k!r} is set by {SET_BY_SCENARIOS[k]}, "
                                   f"not by a keyword (write a scenario file with it)"
                                   for k in fixed))
    unknown = sorted(set(env_kwargs) - set(D.ENV_KWARGS))
    if unknown:
        raise InputError(f"rollout: unknown keyword(s) {unknown}; the keywords a run takes: "
                         f"{sorted(set(D.ENV_KWARGS) - set(SET_BY_SCENARIOS))}")
    out: dict[str, Any] = {k: D.ENV_KWARGS[k] for k in RUN_KEYWORDS}
    out.update(env_kwargs)
    out["step_deg"] = check_number("step_deg", out["step_deg"], 0.0, 90.0, lo_open=True)
    for k in ("band_tol", "band_rate_tol"):
        out[k] = check_number(k, out[k], 0.0, 1.0, lo_open=True)
    out["horizon_orbits"] = horizon_orbits
    return out


def evaluate(policy: Policy | str | Callable[[np.ndarray], Any],
             scenarios: Sequence[Scenario] | str = "standard",
             horizon_orbits: float | None = None,
             progress: Callable[[int, int], None] | None = None,
             bounds: Mapping[str, float | None] | None = None, batched: bool = True,
             bounds_settings: Mapping[str, Any] | None = None,
             **env_kwargs: Any) -> dict[str, Any]:
    """Evaluate ``policy`` on ``scenarios`` (:func:`rollout`, then :func:`summarize`).

    The one entry point for a policy of your own: ``policy`` is a SPEC string, an object with
    SB3's ``predict``, or any callable ``obs -> action`` (``batched=True``: ``(N, 18) -> (N, 2)``
    for all scenarios at once; ``batched=False``: ``(18,) -> (2,)``, :mod:`.callables`).

    :param scenarios: scenarios, or a shipped suite's name (default ``"standard"``) or a
        scenario JSON file.
    :param bounds: scenario name → best known damping time [orbits]; default the shipped
        bounds of the suites (:func:`summarize`).
    :param bounds_settings: the settings ``bounds`` were computed for
        (:data:`gym_libration.suites.bounds.DEFAULT_SETTINGS` when not given, as every
        shipped bound and ``libration bounds`` file); a run with other settings
        (``step_deg``, ``lift_curve``, ``band_tol``, ``band_rate_tol``, ``horizon_orbits``) gets
        ``optimality_score`` null, with the reason in ``optimality_score_reason``.
    :param env_kwargs: the run's keywords (:func:`rollout`), reported in ``settings``.
    :returns: :func:`summarize`'s JSON: per scenario ``damping_time_orbits``, ``tumbled``,
        ``bound_orbits``...; ``summary`` with ``median_damping_time_orbits``, ``tumbles``,
        ``optimality_score`` (the fraction of the best known time, capped at 1), ``n_bounds``,
        ``beats_best_known`` and ``mean_damping_time_capped_orbits``.
    """
    args = evaluate_args(horizon_orbits=horizon_orbits, progress=progress, bounds=bounds,
                         bounds_settings=bounds_settings, batched=batched)
    settings = _bounds_settings(args.bounds_settings)
    pol = as_policy(policy, args.batched)
    ro = rollout(pol, scenarios, args.horizon_orbits, args.progress, **env_kwargs)
    return summarize(ro, policy if isinstance(policy, str) else repr(pol), args.horizon_orbits,
                     bounds=args.bounds, bounds_settings=settings)


def _bounds_settings(given: Mapping[str, Any] | None) -> dict[str, Any]:
    """The settings of ``evaluate(bounds_settings=given)``: the shipped bounds' settings
    updated with ``given`` (an unknown key or a bad value is an InputError)."""
    from ..suites.bounds import DEFAULT_SETTINGS

    return bound_settings_of(given, DEFAULT_SETTINGS, "evaluate: bounds_settings: ")


def _cached_bound(scenario: Scenario) -> float | None:
    """:func:`gym_libration.benchmark.optimal.cached_bound`, the optimizer imported only when a
    scenario no suite ships needs it (a suite's evaluation does not load the solver)."""
    from .optimal import cached_bound

    return cached_bound(scenario)


def summarize(ro: Rollout, policy_name: str, horizon_orbits: float | None = None,
              bounds: Mapping[str, float | None] | None = None,
              bounds_settings: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """The JSON-ready result of a rollout.

    ``{"policy", "horizon_orbits", "step_deg", "scenarios": [{"name", "damping_time_orbits"
    (null if infinite), "tumbled", "residual_psi", "residual_phi", "control_effort",
    "return", "bound_orbits"}], "summary": {"median_damping_time_orbits" (inf counted as inf,
    null if the median is infinite), "settled_fraction", "tumbles", "n_scenarios",
    "optimality_score", "mean_damping_time_capped_orbits", "n_bounds", "beats_best_known",
    "by_class"}}``; ``by_class`` gives the score and tumbles per scenario class (:func:`_by_class`).

    ``bound_orbits`` is the scenario's best known damping time (null: none known), from ``bounds``
    (scenario name → bound or None, validated: names outside the suite, negative or
    non-numeric values are a ValueError) or, without it,
    :func:`gym_libration.suites.bounds.default_bounds` (shipped suites: their shipped bounds;
    other scenarios: the optimizer's cache, :func:`_cached_bound`).
    ``optimality_score`` (:func:`gym_libration.suites.bounds.optimality_score`, the fraction of
    the best known time, capped at 1) is null when no scenario has a bound;
    ``beats_best_known`` counts the scenarios settled strictly faster than their best known
    time (:func:`gym_libration.suites.bounds.beats_best_known`);
    ``mean_damping_time_capped_orbits`` counts an unsettled or tumbled scenario as its horizon.

    ``settings`` records the run's (:func:`run_settings`). Bounds computed for other settings
    (``bounds_settings``, default :data:`~gym_libration.suites.bounds.DEFAULT_SETTINGS`)
    do not score it: every ``bound_orbits`` and ``optimality_score`` is null (and
    ``beats_best_known`` 0) and ``optimality_score_reason`` says why (null when there is a
    score).
    """
    from ..suites.bounds import (
        beats_best_known,
        bounds_for,
        capped_mean_damping_time,
        optimality_score,
        settings_mismatch,
    )

    settings = dict(ro.settings) or run_settings(horizon_orbits, {"step_deg": ro.step_deg})
    settings["horizon_orbits"] = horizon_orbits
    of_bounds = _bounds_settings(bounds_settings)
    reason = settings_mismatch(settings, of_bounds, ro.scenarios)
    bound_list = ([None] * len(ro.scenarios) if reason is not None
                  else bounds_for(ro.scenarios, bounds, of_bounds, cached=_cached_bound))
    if reason is None and all(b is None for b in bound_list):
        reason = "no optimality score: no scenario has a known bound"
    rows = []
    damp = []
    for i, sc in enumerate(ro.scenarios):
        th, xs, us = ro.member(i)
        m = damping_metrics(th, xs, us, sc.params(), bool(ro.tumbled[i]),
                            tol=settings["band_tol"], rate_tol=settings["band_rate_tol"])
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
        "settings": settings,
        "scenarios": rows,
        "summary": {"median_damping_time_orbits": finite_or_none(float(np.median(damp_a))),
                    "settled_fraction": float(np.mean(np.isfinite(damp_a))),
                    "tumbles": int(ro.tumbled.sum()),
                    "n_scenarios": len(rows),
                    "optimality_score": optimality_score(times, bound_list, tumbled),
                    "optimality_score_reason": reason,
                    "mean_damping_time_capped_orbits": capped_mean_damping_time(times, horizons,
                                                                                tumbled),
                    "n_bounds": sum(b is not None for b in bound_list),
                    "beats_best_known": beats_best_known(times, bound_list, tumbled),
                    "by_class": _by_class(ro.scenarios, times, bound_list, tumbled)},
    }


def _by_class(scenarios: Sequence[Scenario], times: Sequence[float | None],
              bounds: Sequence[float | None], tumbled: Sequence[bool]) -> dict[str, Any]:
    """``{class: {"n_scenarios", "optimality_score", "n_bounds", "tumbles", "settled"}}`` over
    the classes of :func:`~gym_libration.suites.scenarios.scenario_class` present: where the
    score is lost (``settled``: the scenarios with a damping time)."""
    from ..suites.bounds import optimality_score

    out: dict[str, Any] = {}
    for c in CLASSES:
        idx = [i for i, s in enumerate(scenarios) if scenario_class(s) == c]
        if idx:
            out[c] = {"n_scenarios": len(idx),
                      "optimality_score": optimality_score([times[i] for i in idx],
                                                           [bounds[i] for i in idx],
                                                           [tumbled[i] for i in idx]),
                      "n_bounds": sum(bounds[i] is not None for i in idx),
                      "tumbles": int(sum(tumbled[i] for i in idx)),
                      "settled": int(sum(times[i] is not None for i in idx))}
    return out

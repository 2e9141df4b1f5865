"""The optimality score of a suite as the return of ordinary Gymnasium episodes.

``gym.make("Libration-v0", score_suite="validation")`` makes an env that replays one scenario of
the suite per instance and whose only nonzero reward, on the episode's last step, is that
scenario's score (:func:`gym_libration.suites.bounds.scenario_score`: the fraction of its
best known damping time, capped at 1; 0 when it tumbles or does not settle within the
scenario's horizon). The score counts the scenarios that have a best known time (the
optimality score's rule): ``N`` = 187 of the validation suite's 200, 47 of the standard suite's
50 (:func:`n_scored`). Instance ``k`` of a suite in a process (counted from 0 per suite)
replays the ``k mod N``-th of them, so ``N`` instances in a ``DummyVecEnv``, one episode each,
return those scenarios once each and the **mean episode return is the suite's optimality
score**, as :func:`gym_libration.benchmark.evaluation.evaluate` computes it. That is what makes
the score the objective of rl_zoo3's own tools: its ``EvalCallback`` (the run's ``evaluations.npz`` and
``best_model.zip``) and ``-optimize`` (Optuna) read the mean episode return of the eval env::

    python -m rl_zoo3.train ... --eval-env-kwargs score_suite:"'validation'" \\
        --n-eval-envs 187 --eval-episodes 187

The trajectory is the env's own (the same compiled step), sampled at the control interval,
and scored by :func:`gym_libration.metrics.damping_metrics`, the metric of the evaluation.
"""

from __future__ import annotations

import itertools
from collections import defaultdict
from typing import Any

import numpy as np

from ..metrics import damping_metrics
from ..reference import samples_per_orbit
from .bounds import DEFAULT_SETTINGS, bounds_for, scenario_score, settings_mismatch
from .scenarios import load_scenarios

#: Instances made so far per suite (the scenario of the next instance).
_COUNTERS: defaultdict[str, itertools.count] = defaultdict(itertools.count)


def n_scored(suite: str) -> int:
    """How many scenarios of ``suite`` have a best known damping time (the ``N`` above)."""
    return sum(b is not None for b in bounds_for(load_scenarios(suite)))


class SuiteScore:
    """The scenario an env instance replays and the score of its episodes.

    :param suite: a shipped suite's name or a scenario JSON file (scenarios without a best
        known time are skipped, as the optimality score skips them). The best known times are
        the shipped ones (:func:`~gym_libration.suites.bounds.default_bounds`, matched by the
        scenario's definition); this module sits below the benchmark, so the optimizer's cache
        that ``evaluate`` also reads for other scenarios is not consulted here.
    :param settings: the env's ``step_deg``, ``lift_curve``, ``band_tol`` and
        ``band_rate_tol``: they must be those the best known times were computed for
        (:data:`~gym_libration.suites.bounds.DEFAULT_SETTINGS`), else ValueError.
    """

    def __init__(self, suite: str, settings: dict[str, Any]) -> None:
        why = settings_mismatch(settings, DEFAULT_SETTINGS)
        if why is not None:
            raise ValueError(f"score_suite={suite!r}: {why.split(': ', 1)[1]}")
        scenarios = load_scenarios(suite)
        scored = [(s, b) for s, b in zip(scenarios, bounds_for(scenarios)) if b is not None]
        if not scored:
            raise ValueError(f"score_suite={suite!r}: no scenario has a best known damping "
                             f"time, so none can be scored (compute them with `libration "
                             f"bounds`)")
        #: Index of this instance's scenario among the suite's scored scenarios.
        self.index = next(_COUNTERS[str(suite)]) % len(scored)
        self.scenario, bound = scored[self.index]
        self.bound = float(bound)
        #: The episode length: the scenario's horizon, in control intervals.
        self.steps = self.scenario.orbits * samples_per_orbit(settings["step_deg"])
        self._theta: list[float] = []
        self._states: list[np.ndarray] = []
        self._torques: list[tuple[float, float]] = []

    def options(self) -> dict[str, Any]:
        """The ``reset`` options that start the scenario: parameters, θ0 and state."""
        sc = self.scenario
        return {"params": sc.params(), "theta0": sc.theta0, "state": sc.initial_state()}

    def start(self, theta0: float, state: np.ndarray) -> None:
        """Begin an episode at ``(theta0, state)`` [rad; rad, rad/rad]."""
        self._theta = [theta0]
        self._states = [state]
        self._torques = []

    def record(self, theta: float, state: np.ndarray, torques: tuple[float, float],
               tumbled: bool, last: bool) -> float:
        """Add one control interval; the score on the episode's last step (``tumbled`` or
        ``last``), else 0."""
        self._theta.append(theta)
        self._states.append(state)
        self._torques.append(torques)
        if not (tumbled or last):
            return 0.0
        m = damping_metrics(np.array(self._theta), np.array(self._states),
                            np.array(self._torques), self.scenario.params(), tumbled)
        return float(scenario_score(m.damping_time_orbits, self.bound, tumbled))

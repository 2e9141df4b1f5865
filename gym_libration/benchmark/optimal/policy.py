"""The cached minimum-time sequences as a policy (``libration evaluate --policy optimal``,
:mod:`gym_libration.benchmark.optimal`).
"""

from __future__ import annotations

import hashlib
import json
import math
from collections.abc import Iterable
from pathlib import Path
from typing import Any, ClassVar

import numpy as np

from ... import defaults as D
from ...dynamics import equilibrium_pitch
from ...metrics import RATE_TOL, TOL
from ...params import LibrationParams
from ...suites.scenarios import Scenario
from ..inputs import options_once
from .cache import (
    SCENARIO_HOLDS,
    cache_dir,
    solve_scenario,
)
from .reference import default_law
from .solver import (
    OptimalResult,
)


class OptimalPolicy:
    """Open-loop minimum-time sequences replayed through the environment, as a policy for
    :func:`gym_libration.benchmark.evaluation.rollout` (SPEC ``optimal``).

    At an episode start each member is identified from its first observation: it is matched
    (to float32 precision) against the initial observations of the candidate scenarios
    (``scenarios``, the shipped suites and every scenario in the cache); a member matching none
    is rebuilt from its observation with the env defaults for the fields the observation does
    not carry (``n``, perigee altitude, horizon), after checking ``τ_max(θ0)/τ_max,p``. Its
    sequence comes from :func:`solve_scenario` (cached; a progress bar shows the solves). Each
    step returns the next deflection pair; after the sequence (or when the scenario has no
    solution) the hold law acts: zero deflection, or the tuned PD for ``hold="pd"``. The
    returned ``state`` is the per-member step counter (pass it back, as ``rollout`` does).
    Actions are float64 so that the env replays exactly the optimizer's sequence.

    The sequences are solved at the default control interval, lift curve and damping band
    (:attr:`required_settings`): ``rollout`` refuses a run at other settings, where the replay
    would be another, non-optimal sequence.
    """

    #: The run settings the sequences are solved at (:func:`solve_scenario`'s defaults).
    required_settings: ClassVar[dict[str, Any]] = {
        "step_deg": D.STEP_DEG, "lift_curve": D.LIFT_CURVE, "band_tol": TOL,
        "band_rate_tol": RATE_TOL}

    def __init__(self, scenarios: Iterable[Scenario] | None = None, hold: str = "best",
                 directory: str | Path | None = None, progress: bool = True) -> None:
        if hold not in SCENARIO_HOLDS:
            raise ValueError(f"hold must be one of {SCENARIO_HOLDS}, got {hold!r}")
        self.hold = hold
        self.directory = directory
        self.progress = progress
        self.law = default_law()
        self._explicit = list(scenarios or [])
        self._candidates: list[tuple[Scenario, np.ndarray]] | None = None
        self._seq: dict[int, np.ndarray] = {}
        self._hold: dict[int, str] = {}
        self.results: dict[int, OptimalResult] = {}

    def knowing(self, scenarios: Iterable[Scenario]) -> OptimalPolicy:
        """This policy with ``scenarios`` as its first candidates (a fresh copy: no state), so
        that a run's own scenarios are identified as themselves, their horizon and fields
        included, before the suites' and the cache's (``rollout`` gives it the run's)."""
        return OptimalPolicy([*scenarios, *self._explicit], self.hold, self.directory,
                             self.progress)

    def _candidate_list(self) -> list[tuple[Scenario, np.ndarray]]:
        if self._candidates is None:
            from ...suites.scenarios import SUITES, load_scenarios, scenario_from_dict

            scs = list(self._explicit)
            for suite in SUITES:
                scs += load_scenarios(suite)
            d = Path(self.directory if self.directory is not None else cache_dir())
            for f in sorted(d.glob("*.json")) if d.is_dir() else []:
                try:
                    scs.append(scenario_from_dict(json.loads(f.read_text())["scenario"]))
                except (OSError, ValueError, KeyError, TypeError):
                    continue
            self._candidates = [(sc, _initial_observation(sc)) for sc in scs]
        return self._candidates

    def identify(self, obs_row: np.ndarray) -> Scenario:
        """The scenario whose initial observation is ``obs_row`` (see the class docstring)."""
        o = np.asarray(obs_row, dtype=np.float32)
        for sc, o0 in self._candidate_list():
            if np.allclose(o, o0, rtol=1e-6, atol=1e-7):
                return sc
        return _scenario_from_observation(o)

    def predict(self, observation: np.ndarray, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]:
        """Deflections (N, 2) (or (2,) for one observation) and the step counters."""
        from ... import observation as ob
        from ..laws import PDController

        obs = np.asarray(observation, dtype=np.float64)
        single = obs.ndim == 1
        obs2 = np.atleast_2d(obs)
        n = obs2.shape[0]
        if obs2.shape[1] < ob.OBS_DIM:
            raise ValueError(f"observation must have {ob.OBS_DIM} columns, got {obs.shape}")
        counters = (np.zeros(n, dtype=np.int64) if state is None
                    else np.asarray(state, dtype=np.int64).copy())
        starts = (np.ones(n, dtype=bool) if episode_start is None and state is None
                  else np.zeros(n, dtype=bool) if episode_start is None
                  else np.broadcast_to(np.asarray(episode_start, dtype=bool), (n,)))
        todo = np.flatnonzero(starts)
        if todo.size:
            bar = None
            if self.progress and todo.size > 1:
                from tqdm import tqdm

                bar = tqdm(total=int(todo.size), desc="optimal", unit="scenario", leave=False)
            for i in todo:
                res = solve_scenario(self.identify(obs2[i]), self.hold, self.law,
                                     directory=self.directory, refine=False)
                self.results[int(i)] = res
                self._seq[int(i)] = (res.deflections if res.status == "solved"
                                     else np.zeros((0, 2)))
                self._hold[int(i)] = res.hold
                counters[i] = 0
                if bar is not None:
                    bar.update(1)
            if bar is not None:
                bar.close()
        act = np.zeros((n, 2))
        hold_pd = PDController(self.law.kp1, self.law.kd1, self.law.kp2, self.law.kd2)
        for i in range(n):
            seq = self._seq.get(i, np.zeros((0, 2)))
            k = int(counters[i])
            if k < seq.shape[0]:
                act[i] = seq[k]
            elif self._hold.get(i) == "pd":
                act[i] = hold_pd.predict(obs2[i])[0]
        counters += 1
        return (act[0] if single else act), counters

    def __repr__(self) -> str:
        return f"OptimalPolicy(hold={self.hold!r})"


def _initial_observation(sc: Scenario) -> np.ndarray:
    from ...observation import OBS_DIM, observe
    from ...reference import reference_grid_cached

    out = np.empty(OBS_DIM)
    ref, _ = reference_grid_cached(sc.params(), sc.theta0, D.STEP_DEG)
    prev = np.array([ref[0, 0], ref[0, 1], 0.0, 0.0])  # the env's buffer before one orbit
    observe(sc.theta0, sc.initial_state(), sc.params().as_array(), ref[0], prev, out)
    return out.astype(np.float32)


def _scenario_from_observation(o: np.ndarray) -> Scenario:
    """A scenario rebuilt from an initial observation (env defaults for ``n``, perigee
    altitude and horizon); ValueError when the observation contradicts those defaults."""
    from ... import observation as ob

    o = np.asarray(o, dtype=np.float64)
    if abs(o[ob.TAU1_P] - o[ob.TAU2_P]) > 1e-6 * max(1.0, abs(o[ob.TAU1_P])):
        raise ValueError("optimal policy: unequal pitch and roll flap bounds cannot be rebuilt "
                         "as a scenario; pass the scenarios (optimal:scenarios=FILE)")
    theta0 = math.atan2(o[ob.SIN_TH], o[ob.COS_TH])
    params = LibrationParams(K=o[ob.K], e=o[ob.E], B_fp=o[ob.BFP], tau1_max=o[ob.TAU1_P],
                             tau2_max=o[ob.TAU2_P])
    pa = params.as_array()
    from ...orbit import b_fe_ratio

    if abs(b_fe_ratio(theta0, pa) - o[ob.TAU_RATIO]) > 1e-5 * max(1.0, o[ob.TAU_RATIO]):
        raise ValueError("optimal policy: this observation comes from a scenario with a "
                         "non-default density exponent or perigee altitude; pass the "
                         "scenarios (optimal:scenarios=FILE)")
    psi0 = o[ob.DEV_PSI] + equilibrium_pitch(theta0, pa)
    return Scenario(name=f"observed-{hashlib.sha256(o.tobytes()).hexdigest()[:8]}",
                    K=float(o[ob.K]), e=float(o[ob.E]), B_fp=float(o[ob.BFP]),
                    tau_max=float(o[ob.TAU1_P]), theta0=theta0, psi0=float(psi0),
                    dpsi0=float(o[ob.DPSI]), phi0=float(o[ob.PHI]), dphi0=float(o[ob.DPHI]))


def policy_factory(arg: str) -> OptimalPolicy:
    """SPEC ``optimal[:hold=best|none|pd,scenarios=FILE|SUITE]``, each option once (the
    ``optimal`` prefix of :func:`gym_libration.benchmark.policies.make_policy`, which imports
    this module on first use)."""
    from ...suites.scenarios import load_scenarios

    pairs: list[tuple[str, str]] = []
    for item in filter(None, (s.strip() for s in arg.split(","))):
        key, eq, val = item.partition("=")
        if not eq or key.strip() not in ("hold", "scenarios"):
            raise ValueError(f"optimal: expected hold=best|none|pd and/or scenarios=FILE, "
                             f"got {item!r}")
        pairs.append((key.strip(), val.strip()))
    kw = options_once(pairs, f"optimal:{arg}: ")
    scs = load_scenarios(kw["scenarios"]) if "scenarios" in kw else None
    return OptimalPolicy(scenarios=scs, hold=kw.get("hold", "best"))

"""Minimum-time bounds of scenarios (:mod:`gym_libration.benchmark.optimal`): the solve of a
scenario with both holds, the on-disk cache, the bounds of a suite.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
from collections.abc import Iterable
from dataclasses import asdict
from pathlib import Path
from typing import Any

from ... import defaults as D
from ...control import PD
from ...metrics import RATE_TOL, TOL
from ...suites.scenarios import Scenario
from .reference import HOLDS, default_law
from .solver import (
    OptimalResult,
    minimum_time,
    refined,
)

#: Holds a scenario may ask for: ``"best"`` solves both (for ``e > 0``) and keeps the faster.
SCENARIO_HOLDS = ("best", *HOLDS)
#: Bumped whenever a change makes cached solutions stale.
SOLVER_VERSION = 4


def cache_dir() -> Path:
    """Directory of the cached solutions: ``$GYM_LIBRATION_CACHE/optimal`` when that variable is
    set, else ``$XDG_CACHE_HOME/gym_libration/optimal`` (``~/.cache/gym_libration/optimal``)."""
    root = os.environ.get("GYM_LIBRATION_CACHE")
    if root:
        return Path(root) / "optimal"
    xdg = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(xdg) / "gym_libration" / "optimal"


def scenario_key(scenario: Scenario, hold: str = "none", law: PD | None = None,
                 tol: float = TOL, rate_tol: float = RATE_TOL,
                 step_deg: float = D.STEP_DEG) -> str:
    """Cache key: SHA-256 (first 20 hex digits) of the scenario fields, the hold, the warm /
    hold law, the metric tolerances, the control interval and :data:`SOLVER_VERSION`."""
    law = default_law() if law is None else law
    doc = {"scenario": scenario.to_dict(), "hold": hold, "law": law.as_array().tolist(),
           "tol": tol, "rate_tol": rate_tol, "step_deg": step_deg, "version": SOLVER_VERSION}
    return hashlib.sha256(json.dumps(doc, sort_keys=True).encode()).hexdigest()[:20]


def solve_scenario(scenario: Scenario, hold: str = "best", law: PD | None = None,
                   cache: bool = True, directory: str | Path | None = None,
                   **kwargs: Any) -> OptimalResult:
    """:func:`minimum_time` for a scenario (its parameters, initial state, θ0 and horizon),
    read from / written to the cache (``directory``, default :func:`cache_dir`).

    :param hold: ``"none"`` or ``"pd"`` (see the module docstring), or ``"best"``: both
        (for ``e > 0``; each cached) and the one with the shorter replayed damping time, since
        the metric accepts any limit cycle.
    :param law: warm-start and hold PD law; default :func:`default_law`.
    :param cache: read and write the cache. :param kwargs: passed to :func:`minimum_time`
        (``refine=False``: a result that is a policy's sequence is not refined by the
        optimizer, :func:`refine_sequence`; a cached one that was not is refined on reading).
    """
    law = default_law() if law is None else law
    if hold == "best":
        first = solve_scenario(scenario, "none", law, cache, directory, **kwargs)
        if scenario.e == 0.0 or first.hold == "pd":
            return first  # one reference only (the equilibrium, or the PD limit cycle)
        # a policy's sequence is the same for both holds: refine it once, for the one kept
        try:
            other = solve_scenario(scenario, "pd", law, cache, directory,
                                   **{**kwargs, "refine": False})
        except ValueError:  # the PD holds no limit cycle here: the forced periodic one only
            return first
        t1, t2 = (math.inf if r.replayed_damping_time_orbits is None
                  else r.replayed_damping_time_orbits for r in (first, other))
        if t2 < t1 and other.source != "optimizer" and not other.refined \
                and kwargs.get("refine", True):
            other = solve_scenario(scenario, "pd", law, cache, directory, **kwargs)
            t2 = math.inf if other.replayed_damping_time_orbits is None \
                else other.replayed_damping_time_orbits
        return other if t2 < t1 else first
    refine = kwargs.pop("refine", True)
    key = scenario_key(scenario, hold, law, kwargs.get("tol", TOL),
                       kwargs.get("rate_tol", RATE_TOL), kwargs.get("step_deg", D.STEP_DEG))
    path = Path(directory if directory is not None else cache_dir()) / f"{key}.json"
    res = None
    if cache and path.is_file():
        try:
            d = json.loads(path.read_text())["result"]
            d["cached"] = True
            res = OptimalResult.from_dict(d)
        except (ValueError, KeyError, TypeError):
            pass  # unreadable entry: solve again and overwrite it
        if res is not None and not (refine and res.source != "optimizer" and not res.refined
                                    and res.status == "solved"):
            return res
    if res is not None:  # a cached policy's sequence, not yet refined by the optimizer
        res = refined(res, scenario.params(), scenario.initial_state(), scenario.theta0,
                       scenario.orbits, kwargs.get("tol", TOL), kwargs.get("rate_tol", RATE_TOL),
                       kwargs.get("step_deg", D.STEP_DEG), kwargs.get("max_nfev", 200),
                       kwargs.get("progress"))
    else:
        res = minimum_time(scenario.params(), scenario.initial_state(), scenario.theta0,
                           scenario.orbits, hold=hold, hold_law=law, warm_law=law,
                           refine=refine, **kwargs)
    if cache:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(f".tmp{os.getpid()}")
        tmp.write_text(json.dumps({"key": key, "scenario": scenario.to_dict(), "hold": hold,
                                   "law": asdict(law), "result": res.to_dict()}))
        tmp.replace(path)
    return res


def cached_result(scenario: Scenario, hold: str = "best", law: PD | None = None,
                  directory: str | Path | None = None) -> OptimalResult | None:
    """The cached :class:`OptimalResult` of a scenario, ``None`` when not cached; for
    ``hold="best"`` the cached hold with the shorter replayed damping time."""
    law = default_law() if law is None else law
    if hold == "best":
        found = [cached_result(scenario, h, law, directory)
                 for h in (("none",) if scenario.e == 0.0 else HOLDS)]
        found = [r for r in found if r is not None]
        return min(found, key=_replayed_or_inf) if found else None
    path = (Path(directory if directory is not None else cache_dir())
            / f"{scenario_key(scenario, hold, law)}.json")
    try:
        d = json.loads(path.read_text())["result"]
        d["cached"] = True
        return OptimalResult.from_dict(d)
    except (OSError, ValueError, KeyError, TypeError):
        return None


def cached_bound(scenario: Scenario) -> float | None:
    """The bound [orbits] of a scenario from the cache alone (nothing is solved): the replayed
    damping time of its cached ``hold="best"`` solution when solved, else None (also without a
    cache directory). The lookup :func:`gym_libration.suites.bounds.default_bounds` is given
    for the scenarios no suite ships."""
    if not cache_dir().is_dir():
        return None
    r = cached_result(scenario)
    return r.replayed_damping_time_orbits if r is not None and r.status == "solved" else None


def _replayed_or_inf(r: OptimalResult) -> float:
    return math.inf if r.replayed_damping_time_orbits is None else r.replayed_damping_time_orbits


def optimal_bounds(scenarios: Iterable[Scenario], hold: str = "best",
                   directory: str | Path | None = None, solve: bool = False
                   ) -> list[float | None]:
    """The bound (replayed minimum damping time [orbits]) of each scenario from the cache.

    ``None`` where the scenario is not cached (``solve=False``) or has no settled optimum
    (tumbling start, horizon too short, no reference). With ``solve=True`` missing entries
    are solved (and cached) first. ``hold="best"`` (default) takes the better of the two
    targets for ``e > 0`` (see :func:`solve_scenario`).
    """
    out: list[float | None] = []
    law = default_law()
    for sc in scenarios:
        r = (solve_scenario(sc, hold, law, directory=directory) if solve
             else cached_result(sc, hold, law, directory))
        out.append(r.replayed_damping_time_orbits if r is not None and r.status == "solved"
                   else None)
    return out

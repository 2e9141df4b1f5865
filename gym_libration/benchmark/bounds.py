"""Minimum-time bounds per scenario and the optimality score of an evaluation.

A *bounds file* is a JSON object mapping scenario names to the bound of that scenario in
orbits (the replayed minimum damping time of :mod:`gym_libration.benchmark.optimal`), or ``null`` where
no bound is known (tumbling start, no reference, unsolved)::

    {"std-00-nominal": 0.2, "std-33-hard": null, ...}

The shipped suites ship theirs (``gym_libration/data/bounds_<suite>.json``, written by
``libration bounds``). :func:`default_bounds` gives those for the scenarios of a shipped suite
(matched by their full definition, not only the name) and the cached solutions of
:mod:`gym_libration.benchmark.optimal` for any other scenario.

**Optimality score** (:func:`optimality_score`): per scenario with a bound ``b``,
``s = min(1, b / t)`` when the policy settled in ``t`` orbits and ``s = 0`` when it did not
settle or tumbled; the score is the mean of ``s`` over the scenarios that have a bound (``None``
when none has). 1 means every scenario damped as fast as the best known sequence. Like D4RL's
normalised score it weighs every scenario alike, whatever its absolute time scale.

**Capped mean damping time** (:func:`capped_mean_damping_time`): the mean of the damping times,
an unsettled or tumbled scenario counting as its horizon [orbits].
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from functools import lru_cache
from importlib import resources
from pathlib import Path
from typing import Any

from .scenarios import SUITES, Scenario, load_scenarios

#: Package data file of a shipped suite's bounds.
BOUNDS_FILE = "bounds_{suite}.json"

Bounds = Mapping[str, "float | None"]


def parse_bounds(data: Any, scenarios: Sequence[Scenario] | None = None,
                 source: str = "<bounds>") -> dict[str, float | None]:
    """Validate a decoded bounds document (see the module docstring).

    :param scenarios: when given, every name must be one of theirs.
    :raises ValueError: one line naming ``source`` and the offending entry: not an object,
        a name not in the suite, a value that is not a number or null, negative or not finite.
    """
    if not isinstance(data, dict):
        raise ValueError(f"{source}: a bounds file must be a JSON object "
                         f"{{scenario name: bound in orbits or null}}, got {type(data).__name__}")
    names = None if scenarios is None else {s.name for s in scenarios}
    out: dict[str, float | None] = {}
    for name, v in data.items():
        if names is not None and name not in names:
            raise ValueError(f"{source}: entry {name!r} names no scenario of the suite "
                             f"({len(names)} scenarios)")
        if v is None:
            out[name] = None
            continue
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise ValueError(f"{source}: entry {name!r}: the bound must be a number of orbits "
                             f"or null, got {v!r}")
        x = float(v)
        if not math.isfinite(x) or x < 0:
            raise ValueError(f"{source}: entry {name!r}: the bound must be a finite number "
                             f">= 0 orbits or null, got {v!r}")
        out[name] = x
    return out


def read_bounds(path: str | Path, scenarios: Sequence[Scenario] | None = None
                ) -> dict[str, float | None]:
    """Read and validate a bounds file (:func:`parse_bounds`); FileNotFoundError if absent."""
    p = Path(path)
    if not p.is_file():
        raise FileNotFoundError(f"bounds file {str(path)!r} not found")
    try:
        data = json.loads(p.read_text(), parse_constant=_reject_constant)
    except json.JSONDecodeError as exc:
        raise ValueError(f"{path}: invalid JSON: {exc}") from None
    except _NonFinite as exc:
        raise ValueError(f"{path}: the bound {exc} is not a finite number (use null)") from None
    return parse_bounds(data, scenarios, str(path))


class _NonFinite(ValueError):
    pass


def _reject_constant(token: str) -> float:
    raise _NonFinite(token)


def bounds_json(bounds: Mapping[str, float | None]) -> str:
    """A bounds file's text: one entry per line, non-finite values written as null."""
    clean = {k: (float(v) if v is not None and math.isfinite(v) else None)
             for k, v in bounds.items()}
    return json.dumps(clean, indent=1, allow_nan=False) + "\n"


@lru_cache(maxsize=None)
def _shipped(suite: str) -> tuple[tuple[Scenario, float | None], ...]:
    f = resources.files("gym_libration").joinpath("data", BOUNDS_FILE.format(suite=suite))
    if not f.is_file():
        return ()
    scs = load_scenarios(suite)
    b = parse_bounds(json.loads(f.read_text()), scs, f"gym_libration/data/{f.name}")
    return tuple((s, b.get(s.name)) for s in scs)


def shipped_bounds(suite: str) -> dict[str, float | None]:
    """The shipped bounds of suite ``suite`` (``{}`` when none are shipped)."""
    if suite not in SUITES:
        raise ValueError(f"no shipped suite {suite!r}; known: {list(SUITES)}")
    return {s.name: b for s, b in _shipped(suite)}


def default_bounds(scenarios: Sequence[Scenario], cache: bool = True
                   ) -> list[float | None]:
    """The bound of each scenario without a bounds file: the shipped one for a scenario of a
    shipped suite (identical definition), else the cached solution of
    :func:`gym_libration.benchmark.optimal.cached_result` (``cache=True``; nothing is solved), else None.
    """
    known = {s: b for suite in SUITES for s, b in _shipped(suite)}
    out: list[float | None] = []
    missing: list[int] = []
    for i, sc in enumerate(scenarios):
        if sc in known:
            out.append(known[sc])
        else:
            out.append(None)
            missing.append(i)
    if cache and missing:
        from .optimal import cache_dir, cached_result

        if cache_dir().is_dir():
            for i in missing:
                r = cached_result(scenarios[i])
                if r is not None and r.status == "solved":
                    out[i] = r.replayed_damping_time_orbits
    return out


def bounds_for(scenarios: Sequence[Scenario], bounds: Bounds | None = None
               ) -> list[float | None]:
    """Bounds in the order of ``scenarios``: from the mapping ``bounds`` (validated against the
    scenario names; a scenario it does not name has none), or :func:`default_bounds`."""
    if bounds is None:
        return default_bounds(scenarios)
    b = parse_bounds(dict(bounds), scenarios)
    return [b.get(s.name) for s in scenarios]


def scenario_score(time: float | None, bound: float | None, tumbled: bool = False
                   ) -> float | None:
    """``min(1, b / t)``; 0 when unsettled (``time`` None) or tumbled; None without a bound."""
    if bound is None:
        return None
    if tumbled or time is None or not math.isfinite(time):
        return 0.0
    if time <= bound:
        return 1.0
    return bound / time


def optimality_score(times: Sequence[float | None], bounds: Sequence[float | None],
                     tumbled: Sequence[bool] | None = None) -> float | None:
    """Mean of :func:`scenario_score` over the scenarios with a bound; None when none has."""
    if len(times) != len(bounds):
        raise ValueError(f"{len(times)} damping times but {len(bounds)} bounds")
    tumbled = [False] * len(times) if tumbled is None else list(tumbled)
    s = [scenario_score(t, b, k) for t, b, k in zip(times, bounds, tumbled)]
    s = [v for v in s if v is not None]
    return sum(s) / len(s) if s else None


def capped_mean_damping_time(times: Sequence[float | None], horizons: Sequence[float],
                             tumbled: Sequence[bool] | None = None) -> float:
    """Mean damping time [orbits], an unsettled or tumbled scenario counting as its horizon."""
    if len(times) != len(horizons) or not times:
        raise ValueError(f"need as many horizons as damping times (>= 1), got {len(times)} "
                         f"times and {len(horizons)} horizons")
    tumbled = [False] * len(times) if tumbled is None else list(tumbled)
    vals = [float(h) if (k or t is None or not math.isfinite(t)) else min(float(t), float(h))
            for t, h, k in zip(times, horizons, tumbled)]
    return sum(vals) / len(vals)

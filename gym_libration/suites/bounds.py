"""Best known damping times per scenario (the "bounds") and the optimality score.

The bound of a scenario is the **best damping time known** for it [orbits]: the replayed time
of the minimum-time optimizer's sequence (:mod:`gym_libration.benchmark.optimal`) or, where a
classical law's own closed-loop run, replayed open loop, is faster (or the optimizer finds
nothing), that law's time (:func:`gym_libration.benchmark.optimal.solver.minimum_time`), so
that the law scores 1.0 there. It is an upper bound on the true minimum time, not a lower
bound: a policy can beat it (``beats_best_known``).

A *bounds file* is a JSON object mapping scenario names to a record::

    {"std-00-nominal": {"bound_orbits": 0.2, "source": "optimizer", "status": "solved"},
     "std-06-nominal": {"bound_orbits": 0.525, "source": "tuned-proportional", "status": "solved"},
     "std-33-hard": {"bound_orbits": null, "source": null, "status": "tumbling_start"}, ...}

A file may record the settings its bounds were computed for under the reserved key
``"_settings"`` (:data:`SETTINGS_KEY`, :func:`bound_settings`)::

    {"_settings": {"step_deg": 3.0, "lift_curve": "linear", "band_tol": 0.02,
                   "band_rate_tol": 0.02, "horizon_orbits": null, "hold": "best"}, ...}

(``horizon_orbits`` null: each scenario's ``orbits``). A file without it (0.3.0's and 0.4.0's
first files) was computed for :data:`DEFAULT_SETTINGS`, the only settings ``libration
bounds`` solves for. A run with other settings (:func:`settings_mismatch`) gets no optimality
score against them.

``source`` is ``"optimizer"`` (also when the optimizer improved a law's sequence it started
from) or the name of the law whose own time it is; ``status`` is the solver's
(:data:`STATUSES`: ``"solved"`` exactly when there is a bound). The files of 0.3.0, a plain
``{name: bound or null}``, still read (source and status unknown: ``None``).

The shipped suites ship theirs (``gym_libration/data/bounds_<suite>.json``, written by
``libration bounds``). :func:`default_bounds` gives those for the scenarios of a shipped suite
(matched by their full definition, not only the name) and, for any other scenario, what its
caller looks up (the evaluation: the cached solutions of :mod:`gym_libration.benchmark.optimal`,
:func:`~gym_libration.benchmark.optimal.cached_bound`; this module sits below the envs and
the benchmark, and imports neither).

**Optimality score** (:func:`optimality_score`): the fraction of the best known time a policy
achieves, capped at 1. Per scenario with a bound ``b``, ``s = min(1, b / t)`` when the policy
settled in ``t`` orbits and ``s = 0`` when it did not settle or tumbled; the score is the mean
of ``s`` over the scenarios that have a bound (``None`` when none has). 1 means every scenario
damped at least as fast as the best known time. Like D4RL's normalised score it weighs every
scenario alike, whatever its absolute time scale. :func:`beats_best_known` counts the
scenarios where the policy was strictly faster than the best known time (the cap hides them).

**Capped mean damping time** (:func:`capped_mean_damping_time`): the mean of the damping times,
an unsettled or tumbled scenario counting as its horizon [orbits].
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from functools import lru_cache
from importlib import resources
from pathlib import Path
from typing import Any

from ..checks import InputError
from ..inputs import load_json, validate
from .inputs import STATUSES, BoundRecord, BoundSettings, PlainBound
from .scenarios import SUITES, Scenario, load_scenarios

#: Package data file of a shipped suite's bounds.
BOUNDS_FILE = "bounds_{suite}.json"

Bounds = Mapping[str, "float | None"]
#: ``source`` of a bound the optimizer found (any other source names a classical law).
OPTIMIZER = "optimizer"
#: Slack [orbits] below which a damping time equal to the bound does not count as beating it.
BEAT_TOL = 1e-9
#: Reserved key of a bounds file: the settings its bounds were computed for.
SETTINGS_KEY = "_settings"
#: The settings every bound of ``libration bounds`` (and every shipped one) is computed for:
#: the control interval [deg] the deflection is held over, the flaps' lift curve, the damping
#: band [rad, rad/rad] of the metric, the horizon [orbits] (``None``: each scenario's
#: ``orbits``) and the solver's law after the sequence.
DEFAULT_SETTINGS: dict[str, Any] = {"step_deg": 3.0, "lift_curve": "linear", "band_tol": 0.02,
                                    "band_rate_tol": 0.02, "horizon_orbits": None,
                                    "hold": "best"}
#: The settings a run must share with its bounds to be scored against them (``hold`` is how
#: a bound was found, not a setting of the run).
RUN_SETTINGS = ("step_deg", "lift_curve", "band_tol", "band_rate_tol", "horizon_orbits")


@dataclass(frozen=True)
class BestKnown:
    """One scenario's entry of a bounds file.

    :ivar bound_orbits: the best known damping time [orbits], None when none is known.
    :ivar source: ``"optimizer"`` or the law whose own time it is; None when unknown (a file of
        0.3.0) or without a bound.
    :ivar status: one of :data:`STATUSES`; None when unknown (a file of 0.3.0).
    """

    bound_orbits: float | None
    source: str | None = None
    status: str | None = None

    def to_dict(self) -> dict[str, Any]:
        """The JSON record."""
        return {"bound_orbits": self.bound_orbits, "source": self.source, "status": self.status}


def best_known(bound: float | None, source: str | None, status: str) -> BestKnown:
    """The record of a solve: ``source`` kept only with a bound; a source ``"<law>+optimizer"``
    (the optimizer improved the law's sequence) is the optimizer's; a non-finite bound is
    none. ``status`` must be one of :data:`STATUSES`."""
    if status not in STATUSES:
        raise ValueError(f"status={status!r} must be one of {list(STATUSES)}")
    b = float(bound) if bound is not None and math.isfinite(bound) else None
    if b is None:
        return BestKnown(None, None, status)
    src = OPTIMIZER if source is None or source.endswith("+" + OPTIMIZER) else source
    return BestKnown(b, src, status)


def _record(name: str, v: Any, source: str) -> BestKnown:
    """One entry: a record ``{bound_orbits, source, status}``
    (:class:`~gym_libration.suites.inputs.BoundRecord`) or a plain number / null (0.3.0's
    files)."""
    where = f"{source}: entry {name!r}: "
    if not isinstance(v, dict):
        return BestKnown(validate(PlainBound, {"bound_orbits": v}, where=where).bound_orbits)
    r = validate(BoundRecord, v, where=where)
    return BestKnown(r.bound_orbits, r.source, r.status)


def bound_settings(data: Any, source: str = "<bounds>") -> dict[str, Any]:
    """The settings a decoded bounds document records (:data:`SETTINGS_KEY`), validated by
    :class:`~gym_libration.suites.inputs.BoundSettings` (every key, each once);
    :data:`DEFAULT_SETTINGS` for a document without them (what ``libration bounds`` solves
    for). InputError naming ``source`` and the key for a missing, unknown or bad value."""
    if not isinstance(data, dict) or SETTINGS_KEY not in data:
        return dict(DEFAULT_SETTINGS)
    rec = data[SETTINGS_KEY]
    if not isinstance(rec, dict):
        raise InputError(f"{source}: {SETTINGS_KEY!r} must be an object with the keys "
                         f"{sorted(DEFAULT_SETTINGS)}, got {type(rec).__name__}")
    return validate(BoundSettings, rec, label=f"{SETTINGS_KEY}.{{}}",
                    where=f"{source}: ").model_dump()


def settings_mismatch(run: Mapping[str, Any], bounds: Mapping[str, Any],
                      scenarios: Sequence[Scenario] = ()) -> str | None:
    """Why a run with settings ``run`` cannot be scored against bounds computed for
    ``bounds`` (both with the keys of :data:`RUN_SETTINGS`), or ``None`` when it can.
    A ``horizon_orbits`` equal to every scenario's ``orbits`` is the same as ``None``."""
    def horizon(v: Any) -> Any:
        if v is not None and scenarios and all(s.orbits == v for s in scenarios):
            return None
        return v

    diff = []
    for k in RUN_SETTINGS:
        a, b = run.get(k, DEFAULT_SETTINGS[k]), bounds.get(k, DEFAULT_SETTINGS[k])
        if k == "horizon_orbits":
            a, b = horizon(a), horizon(b)
        same = (a == b if isinstance(a, str) or isinstance(b, str) or a is None or b is None
                else math.isclose(float(a), float(b), rel_tol=0, abs_tol=1e-12))
        if not same:
            diff.append(f"{k}={_shown(k, a)} (bounds: {_shown(k, b)})")
    if not diff:
        return None
    return ("no optimality score: the bounds were computed for other settings than this run's: "
            + ", ".join(diff) + "; give bounds computed for these settings (`bounds=` with "
            "`bounds_settings=`, or a bounds file recording them)")


def _shown(key: str, v: Any) -> str:
    return "each scenario's orbits" if v is None and key == "horizon_orbits" else repr(v)


def parse_bound_records(data: Any, scenarios: Sequence[Scenario] | None = None,
                        source: str = "<bounds>") -> dict[str, BestKnown]:
    """Validate a decoded bounds document (see the module docstring) into records.

    :param scenarios: when given, every name must be one of theirs.
    :raises InputError: one line naming ``source`` and the offending entry: not an object,
        a name not in the suite, a bound that is not a number or null, negative, not finite
        or beyond the scenario's horizon (the settings' ``horizon_orbits``, else its
        ``orbits``), a record with other keys, an unknown status, a bound without status
        "solved" or without a source.
    """
    if not isinstance(data, dict):
        raise InputError(f"{source}: a bounds file must be a JSON object "
                         f"{{scenario name: {{bound_orbits, source, status}}}}, got "
                         f"{type(data).__name__}")
    by_name = None if scenarios is None else {s.name: s for s in scenarios}
    out: dict[str, BestKnown] = {}
    horizon = bound_settings(data, source)["horizon_orbits"]
    for name, v in data.items():
        if name == SETTINGS_KEY:
            continue
        if by_name is not None and name not in by_name:
            raise InputError(f"{source}: entry {name!r} names no scenario of the suite "
                             f"({len(by_name)} scenarios)")
        out[name] = r = _record(name, v, source)
        if by_name is not None and r.bound_orbits is not None:
            h = horizon or by_name[name].orbits
            if r.bound_orbits > h:
                raise InputError(f"{source}: entry {name!r}: bound_orbits={r.bound_orbits!r} "
                                 f"is outside the allowed range [0, {h}]: a best known damping "
                                 f"time lies within the scenario's horizon of {h} orbits")
    return out


def parse_bounds(data: Any, scenarios: Sequence[Scenario] | None = None,
                 source: str = "<bounds>") -> dict[str, float | None]:
    """The bounds of a decoded bounds document, ``{name: bound or None}``
    (:func:`parse_bound_records`, which validates it); the mapping of bounds that
    :func:`bounds_for` takes passes through unchanged."""
    return {k: r.bound_orbits for k, r in parse_bound_records(data, scenarios, source).items()}


def read_bound_records(path: str | Path, scenarios: Sequence[Scenario] | None = None
                       ) -> dict[str, BestKnown]:
    """Read and validate a bounds file into records; FileNotFoundError if absent."""
    return parse_bound_records(_read_json(path), scenarios, str(path))


def read_bound_settings(path: str | Path) -> dict[str, Any]:
    """The settings a bounds file records (:func:`bound_settings`)."""
    return bound_settings(_read_json(path), str(path))


def _read_json(path: str | Path) -> Any:
    from .scenarios import read_text_file

    return load_json(read_text_file(path, "bounds file"), str(path))


def read_bounds(path: str | Path, scenarios: Sequence[Scenario] | None = None
                ) -> dict[str, float | None]:
    """The bounds of a bounds file, ``{name: bound or None}`` (:func:`read_bound_records`)."""
    return {k: r.bound_orbits for k, r in read_bound_records(path, scenarios).items()}


def bounds_json(records: Mapping[str, BestKnown], settings: Mapping[str, Any] | None = None
                ) -> str:
    """A bounds file's text: the settings the bounds were computed for (default
    :data:`DEFAULT_SETTINGS`) on the first line, then one record per line."""
    st = bound_settings({SETTINGS_KEY: {**DEFAULT_SETTINGS, **(settings or {})}}, "settings")
    lines = [f" {json.dumps(SETTINGS_KEY)}: {json.dumps(st, allow_nan=False)}"]
    lines += [f" {json.dumps(k)}: {json.dumps(r.to_dict(), allow_nan=False)}"
              for k, r in records.items()]
    return "{\n" + ",\n".join(lines) + "\n}\n"


@lru_cache(maxsize=None)
def _shipped(suite: str) -> tuple[tuple[Scenario, BestKnown], ...]:
    f = resources.files("gym_libration").joinpath("data", BOUNDS_FILE.format(suite=suite))
    if not f.is_file():
        return ()
    scs = load_scenarios(suite)
    data = load_json(f.read_text(), f"gym_libration/data/{f.name}")
    b = parse_bound_records(data, scs, f"gym_libration/data/{f.name}")
    if bound_settings(data) != DEFAULT_SETTINGS:  # default_bounds' promise
        raise ValueError(f"gym_libration/data/{f.name}: the shipped bounds must be computed for "
                         f"{DEFAULT_SETTINGS}, got {bound_settings(data)}")
    return tuple((s, b.get(s.name, BestKnown(None))) for s in scs)


def shipped_records(suite: str) -> dict[str, BestKnown]:
    """The shipped bounds file of suite ``suite`` as records (``{}`` when none is shipped)."""
    if suite not in SUITES:
        raise ValueError(f"no shipped suite {suite!r}; known: {list(SUITES)}")
    return {s.name: r for s, r in _shipped(suite)}


def default_bounds(scenarios: Sequence[Scenario],
                   cached: Callable[[Scenario], float | None] | None = None
                   ) -> list[float | None]:
    """The bound of each scenario without a bounds file: the shipped one for a scenario of a
    shipped suite (identical definition), else ``cached(scenario)`` when given (the benchmark
    passes :func:`gym_libration.benchmark.optimal.cached_bound`, the optimizer's cache;
    nothing is solved), else None."""
    known = {s: r.bound_orbits for suite in SUITES for s, r in _shipped(suite)}
    return [known[sc] if sc in known else cached(sc) if cached is not None else None
            for sc in scenarios]


def bounds_for(scenarios: Sequence[Scenario], bounds: Bounds | None = None,
               settings: Mapping[str, Any] | None = None,
               cached: Callable[[Scenario], float | None] | None = None) -> list[float | None]:
    """Bounds in the order of ``scenarios``: from the mapping ``bounds`` (validated against the
    scenario names and horizons, the ``horizon_orbits`` of ``settings`` when given; a
    scenario it does not name has none), or :func:`default_bounds` (with ``cached``)."""
    if bounds is None:
        return default_bounds(scenarios, cached)
    data = dict(bounds) if settings is None else {**bounds, SETTINGS_KEY: dict(settings)}
    b = parse_bounds(data, scenarios, "bounds")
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


def beats_best_known(times: Sequence[float | None], bounds: Sequence[float | None],
                     tumbled: Sequence[bool] | None = None) -> int:
    """How many scenarios the policy settled strictly faster than their best known time
    (by more than :data:`BEAT_TOL` orbits, not tumbled)."""
    if len(times) != len(bounds):
        raise ValueError(f"{len(times)} damping times but {len(bounds)} bounds")
    tumbled = [False] * len(times) if tumbled is None else list(tumbled)
    return sum(b is not None and t is not None and not k and math.isfinite(t)
               and t < b - BEAT_TOL for t, b, k in zip(times, bounds, tumbled))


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

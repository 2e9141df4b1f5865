"""The typed boundary of a bounds file (:mod:`gym_libration.inputs`' rules): its settings and
its records, one pydantic model each, one rule per field (read by
:mod:`gym_libration.suites.bounds`)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Annotated, Any

from pydantic import BaseModel, Field, model_validator

from ..inputs import STRICT, Name, OneOf, Real, Whole, validate
from ..params import LIFT_CURVES

#: The solver's statuses (:class:`gym_libration.benchmark.optimal.OptimalResult`), and
#: ``"error"`` for a scenario the solver could not set up (``libration bounds``).
STATUSES = ("solved", "tumbling_start", "horizon_too_short", "no_reference", "no_solution",
            "error")


class BoundSettings(BaseModel):
    """The settings a bounds file's bounds were computed for (its ``"_settings"`` record, and
    ``evaluate(bounds_settings=...)``): the control interval [deg], the lift curve, the damping
    band [rad, rad/rad], the horizon [orbits] (None: each scenario's ``orbits``) and the
    solver's law after the sequence."""

    model_config = STRICT

    step_deg: Real(0.0, 90.0, lo_open=True)
    lift_curve: OneOf(*LIFT_CURVES)
    band_tol: Real(0.0, 1.0, lo_open=True)
    band_rate_tol: Real(0.0, 1.0, lo_open=True)
    horizon_orbits: Annotated[Whole(2, 1000) | None,
                              Field(description="a whole number in [2, 1000] or null",
                                    json_schema_extra={"allowed": "[2, 1000]"})]
    hold: Name


class BoundRecord(BaseModel):
    """One scenario's record of a bounds file: a bound goes with status ``"solved"`` and a
    source, and only with them."""

    model_config = STRICT

    bound_orbits: Annotated[Real(0.0) | None,
                            Field(description="a number of orbits in [0, inf) or null",
                                  json_schema_extra={"allowed": "[0, inf)"})]
    source: Annotated[Name | None, Field(description="'optimizer', a law's name or null")]
    status: OneOf(*STATUSES)

    @model_validator(mode="after")
    def _consistent(self) -> BoundRecord:
        b, src, status = self.bound_orbits, self.source, self.status
        if (status == "solved") != (b is not None):
            raise ValueError(f"a bound goes with status 'solved' and only with it, got bound "
                             f"{b!r} and status {status!r}")
        if b is not None and src is None:
            raise ValueError(f"source must be 'optimizer' or the name of a law, got {src!r}")
        if b is None and src is not None:
            raise ValueError(f"an entry without a bound has source null, got {src!r}")
        return self


class PlainBound(BaseModel):
    """A bound of a 0.3.0 file (``{name: bound or null}``) or of ``evaluate(bounds=...)``."""

    model_config = STRICT

    bound_orbits: Annotated[Real(0.0) | None,
                            Field(description="a number of orbits in [0, inf) or null",
                                  json_schema_extra={"allowed": "[0, inf)"})]


def bound_settings_of(given: Mapping[str, Any] | None, defaults: Mapping[str, Any],
                      where: str) -> dict[str, Any]:
    """The settings of ``evaluate(bounds_settings=given)``: ``defaults`` updated with
    ``given`` (InputError for an unknown key or a bad value, naming ``where``)."""
    merged = {**defaults, **(given or {})}
    return validate(BoundSettings, merged, label="{!r}",
                    where=where).model_dump()

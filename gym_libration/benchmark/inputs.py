"""The benchmark's typed boundary (:mod:`gym_libration.inputs`' rules): the arguments of
:func:`~gym_libration.benchmark.evaluation.evaluate` and the options of an ``sb3:`` SPEC, one
pydantic model each, one rule per field (a bounds file's records and settings:
:mod:`gym_libration.suites.inputs`)."""

from __future__ import annotations

import re
from collections.abc import Callable, Mapping
from typing import Annotated, Any

from pydantic import BaseModel, Field, InstanceOf

from ..checks import InputError
from ..inputs import STRICT, Name, Whole, validate


class EvaluateArgs(BaseModel):
    """The arguments of :func:`~gym_libration.benchmark.evaluation.evaluate` (and
    :func:`~gym_libration.benchmark.evaluation.rollout`) besides the policy, the scenarios and
    the env keywords."""

    model_config = STRICT

    horizon_orbits: Annotated[Whole(2, 1000) | None,
                              Field(description="a whole number in [2, 1000] or None (the "
                                                "scenario files' rule for 'orbits')",
                                    json_schema_extra={"allowed": "[2, 1000]"})] = None
    progress: Annotated[Callable[..., Any] | None,
                        Field(description="a callable progress(step, total) or None")] = None
    bounds: Annotated[InstanceOf[Mapping] | None,
                      Field(description="a mapping {scenario name: bound [orbits] or None} "
                                        "or None")] = None
    bounds_settings: Annotated[InstanceOf[Mapping] | None,
                               Field(description="a mapping of the settings of the bounds "
                                                 "(BoundSettings) or None")] = None
    batched: Annotated[bool, Field(description="True or False")] = True


def evaluate_args(**kwargs: Any) -> EvaluateArgs:
    """:class:`EvaluateArgs` of ``kwargs`` (InputError naming the argument)."""
    return validate(EvaluateArgs, kwargs, label="{}", where="evaluate: ")


#: The options of an ``sb3:PATH,KEY=VALUE...`` SPEC.
SB3_OPTIONS = ("config", "vecnormalize", "algo")


class SB3Options(BaseModel):
    """The options of an ``sb3:`` SPEC: each once, each a non-empty value (the files are
    checked when the model loads)."""

    model_config = STRICT

    config: Annotated[Name | None, Field(description="a file or 'none'")] = None
    vecnormalize: Annotated[Name | None, Field(description="a file or 'none'")] = None
    algo: Annotated[Name | None, Field(description="ppo or sac")] = None


def options_once(items: list[tuple[str, str]], where: str) -> dict[str, str]:
    """The options ``[(key, value), ...]`` of a SPEC as a mapping; InputError for a key given
    twice, naming both values (``where`` starts the message: ``"sb3:ARG: "``)."""
    seen: dict[str, str] = {}
    for key, value in items:
        if key in seen:
            raise InputError(f"{where}option {key}= is given twice ({key}={seen[key]} and "
                             f"{key}={value}); give each option once")
        seen[key] = value
    return seen


def sb3_options(items: list[tuple[str, str]], spec: str) -> dict[str, str]:
    """The options ``[(key, value), ...]`` of the SPEC ``sb3:spec``: InputError for a key given
    twice (naming both values, :func:`options_once`), an unknown key or an empty value."""
    seen = options_once(items, f"sb3:{spec}: ")
    opts = validate(SB3Options, seen, label="option {}=", where=f"sb3:{spec}: ")
    return {k: v for k, v in opts.model_dump().items() if v is not None}



#: A number of a SPEC as JSON writes one (ASCII digits, an optional sign, fraction and
#: exponent): what Python's ``float`` reads besides (``1_0``, padding, ``inf``, ``nan``,
#: other scripts' digits) is refused.
SPEC_NUMBER = re.compile(r"-?(0|[1-9][0-9]*)(\.[0-9]+)?([eE][+-]?[0-9]+)?")


def spec_number(text: str, name: str) -> float:
    """The number ``text`` of a SPEC written as JSON writes one (:data:`SPEC_NUMBER`: ``2``,
    ``0.5``, ``1e-3``), as a float; InputError naming ``name`` otherwise (its range is the
    caller's, :func:`~gym_libration.checks.check_number`)."""
    if not SPEC_NUMBER.fullmatch(text):
        raise InputError(f"{name} must be a finite number written as in JSON (e.g. 2, 0.5, 1e-3; no "
                         f"'_', spaces, inf or nan), got {text!r}")
    return float(text)

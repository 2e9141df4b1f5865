"""The typed boundary: every value a user gives is checked once, where it enters, by one
pydantic model with one rule per field (strict types, finite floats, ``extra="forbid"``).

The models here are the physics-level ones (the scenario file entry, the reset options, the
seeds, the resource limits); the benchmark's (bounds files, ``evaluate``'s arguments, SPEC
options) are in :mod:`gym_libration.benchmark.inputs`. A refused value is an
:class:`~gym_libration.checks.InputError` (a ``ValueError``) whose message names the field
and its allowed range or form, in the wording of :func:`~gym_libration.checks.check_number`::

    K must be a real number in (0, 1], got '0.5'        (a string, a bool, an object)
    K=nan must be a finite number in (0, 1]            (NaN, ±inf, an int beyond a float)
    K=2.0 is outside the allowed range (0, 1]
    unknown key(s) ['Kk']; allowed: ['name', 'K', ...]

The rules of the strict mode: a real number is an ``int``, a ``float`` or a numpy real
scalar (not ``bool``, not a string); a whole number may be written ``2`` or ``2.0`` (not
``2.5``, not ``"2"``); a count (``num_envs``, a seed) is an ``int`` or a numpy integer. The
models sit at construction, reset and file reading, never in a step (:mod:`gym_libration.checks`
keeps the step's action check).

:func:`load_json` reads every JSON file of the package (scenario and bounds files): a key
given twice in one object is refused (``json`` would keep the last silently); NaN and
Infinity are refused by the models, naming the field. :func:`parse_once` parses every command
line of the project the same way: an option given twice is refused (argparse would keep the
last silently). The resource limits
(:data:`MIN_STEP_DEG`, :data:`MAX_NUM_ENVS`, :data:`MAX_SAMPLES`) bound what one call may
allocate, with the limit in the message.
"""

from __future__ import annotations

import argparse
import functools
import json
import math
from collections.abc import Callable, Mapping
from typing import Annotated, Any, Literal, TypeVar

import numpy as np
from pydantic import BaseModel, BeforeValidator, ConfigDict, Field, TypeAdapter, ValidationError

from . import defaults as D
from .checks import InputError, interval, shown

#: The smallest control interval or integration step [deg]: 36 000 samples per orbit.
MIN_STEP_DEG = 0.01
#: The most members of one vector env (each holds its last orbit and its reference).
MAX_NUM_ENVS = 100_000
#: The most samples (members × control intervals, or steps of one trajectory) one call may
#: allocate: 5e7 samples are about 3 GB of trajectories.
MAX_SAMPLES = 50_000_000

_HALF_PI = 0.5 * math.pi

#: The configuration of every model: strict types, no NaN or ±inf, no unknown key.
STRICT = ConfigDict(strict=True, extra="forbid", allow_inf_nan=False, frozen=True,
                    arbitrary_types_allowed=True)


# -- field types ---------------------------------------------------------------------------------
#: The inner message of a value that is not a number at all (the field's own message is given).
_NOT_A_NUMBER = "not a real number"


def _real(v: Any) -> Any:
    """Only an ``int``, a ``float`` or a numpy real scalar passes: not ``bool`` or ``np.bool_``
    (strict mode takes ``True`` for 1 elsewhere), and not a 0-d array or any other object with
    ``__float__`` (strict mode's float takes ``np.array('3')`` as 3.0)."""
    if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, float, np.integer, np.floating)):
        raise InputError(_NOT_A_NUMBER)
    return v


def _integer(v: Any) -> Any:
    """A numpy integer as ``int`` (strict mode accepts only ``int``)."""
    _real(v)
    return int(v) if isinstance(v, np.integer) else v


def _whole(v: Any) -> Any:
    """``2.0`` (a float or numpy real that is whole) as ``2``; other values as given."""
    v = _integer(v)
    if isinstance(v, (float, np.floating)) and math.isfinite(v) and float(v).is_integer():
        return int(v)
    return v


def Real(lo: float = -math.inf, hi: float = math.inf, lo_open: bool = False,  # noqa: N802
         hi_open: bool = False) -> Any:
    """A finite real number in the interval: ``Annotated[float, ...]`` with its constraints
    (an infinite end is open)."""
    bounds: dict[str, float] = {}
    if math.isfinite(lo):
        bounds["gt" if lo_open else "ge"] = lo
    if math.isfinite(hi):
        bounds["lt" if hi_open else "le"] = hi
    allowed = interval(lo, hi, lo_open or math.isinf(lo), hi_open or math.isinf(hi))
    return Annotated[float, BeforeValidator(_real),
                     Field(description=f"a real number in {allowed}",
                           json_schema_extra={"allowed": allowed}, **bounds)]


def Whole(lo: int, hi: int) -> Any:  # noqa: N802
    """A whole number in ``[lo, hi]`` (``int``, or a whole ``float`` such as ``2.0``)."""
    allowed = interval(lo, hi)
    return Annotated[int, BeforeValidator(_whole),
                     Field(ge=lo, le=hi, description=f"a whole number in {allowed}",
                           json_schema_extra={"allowed": allowed})]


def Count(lo: int, hi: int) -> Any:  # noqa: N802
    """An integer (``int`` or a numpy integer) in ``[lo, hi]``."""
    allowed = interval(lo, hi)
    return Annotated[int, BeforeValidator(_integer),
                     Field(ge=lo, le=hi, description=f"an integer in {allowed}",
                           json_schema_extra={"allowed": allowed})]


def OneOf(*choices: str) -> Any:  # noqa: N802
    """One of the strings ``choices``."""
    return Annotated[Literal[choices], Field(description=f"one of {list(choices)}")]


#: A non-empty string (not only spaces).
Name = Annotated[str, Field(pattern=r"\S", description="a non-empty string")]


# -- errors ---------------------------------------------------------------------------------------
_TYPE_ERRORS = {"float_type", "int_type", "bool_type", "string_type", "literal_error",
                "int_from_float", "float_parsing", "int_parsing", "value_error", "union_tag_invalid",
                "is_instance_of", "callable_type", "dict_type", "list_type", "tuple_type",
                "string_pattern_mismatch", "mapping_type"}
_RANGE_ERRORS = {"greater_than", "greater_than_equal", "less_than", "less_than_equal"}


def _form(info: Any) -> tuple[str, str | None]:
    """``(form, allowed interval or None)`` of a model field, for the messages."""
    extra = info.json_schema_extra if isinstance(info.json_schema_extra, dict) else {}
    return info.description or "of another form", extra.get("allowed")


def error_message(model: type[BaseModel], exc: ValidationError, label: str = "{}",
                  where: str = "", what: str = "key") -> str:
    """One line for the first error of ``exc``: the field as ``label`` writes it
    (``"field {!r}"``, ``"--{}"``), after ``where`` (``"FILE: entry 3: "``), and the field's
    allowed form and range, in :func:`~gym_libration.checks.check_number`'s wording; an
    unknown or missing key is called a ``what`` (``"key"``, ``"reset option"``)."""
    err = exc.errors(include_url=False)[0]
    loc = [str(x) for x in err["loc"] if not isinstance(x, int) or x]
    key = loc[0] if loc else ""
    fields = model.model_fields
    v = err.get("input")
    if err["type"] == "extra_forbidden":
        unknown = sorted(str(e["loc"][0]) for e in exc.errors() if e["type"] == "extra_forbidden")
        return f"{where}unknown {what}(s) {unknown}; allowed: {list(fields)}"
    if err["type"] == "missing":
        required = [k for k, f in fields.items() if f.is_required()]
        return f"{where}missing required {what} {key!r}; the required {what}s: {required}"
    name = label.format(key)
    info = fields.get(key)
    form, allowed = _form(info) if info is not None else ("valid", None)
    if allowed is not None and isinstance(v, (int, float, np.number)) and not isinstance(
            v, (bool, np.bool_)):
        if err["type"] in _RANGE_ERRORS:
            if form.startswith(("a whole number", "an integer")):  # say which numbers
                return f"{where}{name}={shown(v)} must be {form}"
            return f"{where}{name}={shown(v)} is outside the allowed range {allowed}"
        if err["type"] == "finite_number" or (isinstance(v, int) and err["type"] == "float_type"):
            return f"{where}{name}={shown(v)} must be a finite number in {allowed}"
    if err["type"] == "value_error" and "error" in err.get("ctx", {}):
        inner = str(err["ctx"]["error"])
        if not key:  # a rule of the whole record (a model validator)
            return f"{where}{inner}"
        if inner != _NOT_A_NUMBER:
            return f"{where}{name}: {inner}"
    return f"{where}{name} must be {form}, got {shown(v)}"


M = TypeVar("M", bound=BaseModel)


def validate(model: type[M], data: Mapping[str, Any], label: str = "{}", where: str = "",
             what: str = "key") -> M:
    """``model(**data)``, or :class:`~gym_libration.checks.InputError` naming the field
    (:func:`error_message`)."""
    if not isinstance(data, Mapping):
        raise InputError(f"{where}must be a mapping of {list(model.model_fields)}, got "
                         f"{type(data).__name__}: {shown(data)}")
    try:
        return model.model_validate(dict(data))
    except ValidationError as exc:
        raise InputError(error_message(model, exc, label, where, what)) from None


# -- JSON files -----------------------------------------------------------------------------------
def _pairs(source: str) -> Callable[[list[tuple[str, Any]]], dict[str, Any]]:
    def hook(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
        out: dict[str, Any] = {}
        for k, v in pairs:
            if k in out:
                named = next((val for key, val in pairs if key == "name"), None)
                inside = f" (object {named!r})" if isinstance(named, str) else ""
                raise InputError(f"{source}: key {k!r} is given twice in one object{inside}; "
                                 f"JSON keeps the last silently, so give each key once")
            out[k] = v
        return out
    return hook


def load_json(text: str, source: str) -> Any:
    """Decode a JSON document of the package: InputError naming ``source`` for invalid JSON or
    a key given twice in one object. ``NaN`` and ``Infinity`` decode as floats, for the
    models to refuse naming their field (``allow_inf_nan=False``)."""
    try:
        return json.loads(text, object_pairs_hook=_pairs(source))
    except json.JSONDecodeError as exc:
        raise InputError(f"{source}: invalid JSON: {exc}") from None
    except InputError as exc:
        msg = str(exc)
        raise InputError(msg if msg.startswith(source) else f"{source}: {msg}") from None


# -- command lines --------------------------------------------------------------------------------
#: The namespace attribute that holds the settings given so far in one parse (removed after it).
_GIVEN = "_given_options"
#: The actions that set one value: given twice, the first would be dropped without a word.
_SINGLE_VALUE = (argparse._StoreAction, argparse._StoreConstAction, argparse.BooleanOptionalAction)


@functools.cache
def _once(cls: type) -> type:
    """``cls`` (an argparse action) refusing a second value for its setting in one command
    line (the same option twice, or two options of one setting), instead of argparse's silent
    last-one-wins; a flag repeated is left alone, it sets the same value."""
    def __call__(self, parser, namespace, values, option_string=None):
        given = namespace.__dict__.setdefault(_GIVEN, {})
        first = given.get(self.dest)
        if first == option_string and self.nargs != 0:  # a value twice (a flag twice: no harm)
            parser.error(f"{option_string} is given twice; it takes one value, give it once")
        if first is not None and first != option_string:
            parser.error(f"{first} and {option_string} set the same setting; give one of them")
        given[self.dest] = option_string
        cls.__call__(self, parser, namespace, values, option_string)
    return type(f"Once{cls.__name__}", (cls,), {"__call__": __call__, "_refuses_repeats": True})


def refuse_repeated_options(parser: argparse.ArgumentParser) -> None:
    """Make every single-value option of ``parser`` and of its subcommands an error when given
    twice (appending options such as ``demo --policy`` keep their repeats)."""
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for sub in action.choices.values():
                refuse_repeated_options(sub)
        elif (action.option_strings and isinstance(action, _SINGLE_VALUE)
                and not getattr(type(action), "_refuses_repeats", False)):
            action.__class__ = _once(type(action))


def parse_once(parser: argparse.ArgumentParser, argv: list[str] | None = None
               ) -> argparse.Namespace:
    """``parser.parse_args(argv)`` with an option given twice refused by name
    (:func:`refuse_repeated_options`): how every command line of the project parses."""
    refuse_repeated_options(parser)
    args = parser.parse_args(argv)
    vars(args).pop(_GIVEN, None)
    return args


# -- resource limits ------------------------------------------------------------------------------
def check_samples(what: str, members: int, steps: int, limit: int = MAX_SAMPLES) -> None:
    """InputError when ``members × steps`` samples exceed ``limit`` (:data:`MAX_SAMPLES`),
    naming ``what`` and the limit."""
    if members * steps > limit:
        raise InputError(f"{what}: {members} x {steps} = {members * steps:.3g} samples exceed "
                         f"the limit of {limit:.3g} samples one call may allocate")


# -- the scenario file entry ----------------------------------------------------------------------
class ScenarioFields(BaseModel):
    """One entry of a scenario file (:mod:`gym_libration.suites.scenarios`' table)."""

    model_config = STRICT

    name: Name
    K: Real(0.0, 1.0, lo_open=True) = D.K
    e: Real(0.0, 1.0, hi_open=True) = D.E
    B_fp: Real(0.0, 1e3) = D.B_FP
    n: Real(-20.0, 0.0) = D.N_EXP
    perigee_alt_km: Real(0.0, 1e5, lo_open=True) = D.PERIGEE_ALT_KM
    tau_max: Real(0.0, 1e3) = D.TAU_MAX
    theta0: Real(-2 * math.pi, 2 * math.pi) = 0.0
    psi0: Annotated[Literal["equilibrium"] | Real(-_HALF_PI, _HALF_PI, True, True),
                    Field(description="a number in (-pi/2, pi/2) or 'equilibrium'")
                    ] = "equilibrium"
    dpsi0: Real(-10.0, 10.0) = 0.0
    phi0: Real(-_HALF_PI, _HALF_PI, True, True) = 0.0
    dphi0: Real(-10.0, 10.0) = 0.0
    orbits: Whole(2, 1000) = D.EVAL_ORBITS


# -- seeds ----------------------------------------------------------------------------------------
#: A seed: an integer >= 0 (Gymnasium's rule) or None (fresh entropy).
Seed = Annotated[Count(0, 2**128) | None, Field(description="an integer in [0, 2**128] or None")]
_SEED = TypeAdapter(Seed, config=ConfigDict(strict=True))
_SEEDS = TypeAdapter(list[Seed], config=ConfigDict(strict=True))


def check_seed(seed: Any, name: str = "seed") -> int | None:
    """``seed`` as an ``int`` (or None); InputError for a float, a string, a bool, a negative
    or a huge integer (a float seed would be truncated, a string read digit by digit)."""
    try:
        return _SEED.validate_python(seed)
    except ValidationError:
        raise InputError(f"{name} must be an integer in [0, 2**128] or None, got "
                         f"{type(seed).__name__} {shown(seed)}") from None


def check_seeds(seed: Any, n: int) -> list[int | None]:
    """The seeds of ``n`` vector env members: an int ``s`` (member ``i`` seeded ``s + i``), or
    a list, tuple or integer array of ``n`` seeds (:func:`check_seed`; ``None`` entries keep
    that member's generator)."""
    if seed is None or isinstance(seed, (int, np.integer)) and not isinstance(
            seed, (bool, np.bool_)):
        s = check_seed(seed)
        return [None if s is None else s + i for i in range(n)]
    if isinstance(seed, np.ndarray) and seed.dtype.kind in "iu" and seed.ndim == 1:
        seed = seed.tolist()
    if not isinstance(seed, (list, tuple)):
        raise InputError(f"seed must be an integer in [0, 2**128], None, or a list of {n} of "
                         f"them, got {type(seed).__name__} {shown(seed)}")
    if len(seed) != n:
        raise InputError(f"seed must be an int or a list of {n} seeds (one per member), got "
                         f"{len(seed)}")
    return [check_seed(s, f"seed[{i}]") for i, s in enumerate(seed)]


# -- reset options --------------------------------------------------------------------------------
class ResetOptions(BaseModel):
    """``reset(options=...)`` of an env (one member of a vector env): ``state`` and ``params``
    are checked by their own rules (:func:`~gym_libration.checks.check_array`,
    :class:`~gym_libration.params.LibrationParams`) where they are applied."""

    model_config = STRICT

    state: Annotated[Any, Field(description="[psi, dpsi, phi, dphi]")] = None
    theta0: Annotated[Real(-1e6, 1e6) | None, Field(description="a real number in [-1e+06, 1e+06]",
                                                    json_schema_extra={"allowed": "[-1e+06, 1e+06]"})
                      ] = None
    params: Annotated[Any, Field(description="LibrationParams or a dict of fields")] = None


def reset_options(options: Any) -> ResetOptions:
    """The reset options (None: none), validated (InputError naming the option)."""
    if options is None:
        return ResetOptions()
    if not isinstance(options, Mapping):
        raise InputError(f"reset options must be a dict with keys {list(ResetOptions.model_fields)}, "
                         f"got {type(options).__name__}")
    return validate(ResetOptions, options, label="reset option {}", what="reset option")

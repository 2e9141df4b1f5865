"""``LibrationCircular-v0``: the libration environments with the orbit held circular.

``e`` may only be 0 (a keyword ``e != 0`` is an error, not an elliptic "circular" env),
``randomize=True`` draws K and B_fp only, and a randomization range or a member's parameter
set with ``e`` is refused.
"""

from __future__ import annotations

import numbers
from collections.abc import Mapping
from typing import Any

from .. import defaults as D
from ..checks import InputError
from .libration import LibrationEnv
from .vector import LibrationVectorEnv, per_member

ENV_ID = "LibrationCircular-v0"


def circular_kwargs(kwargs: Mapping[str, Any]) -> dict[str, Any]:
    """The environment keywords with ``e = 0`` enforced (ValueError naming the field)."""
    kw = dict(kwargs)
    e = kw.pop("e", 0.0)
    if isinstance(e, bool) or not isinstance(e, numbers.Real) or float(e) != 0.0:
        raise InputError(f"{ENV_ID} is the circular orbit: e must be 0, got e={e!r} (use "
                         f"Libration-v0 for an elliptic orbit)")
    r = kw.get("randomize", False)
    if r is True:
        kw["randomize"] = {k: v for k, v in D.RANDOMIZE_RANGES.items() if k != "e"}
    elif isinstance(r, str) and r == "suite":
        raise InputError(f"{ENV_ID} is the circular orbit: randomize='suite' draws elliptic "
                         f"scenarios too (use Libration-v0, or randomize=True)")
    elif isinstance(r, Mapping) and "e" in r:
        raise InputError(f"{ENV_ID} is the circular orbit: randomize may not draw 'e' (use "
                         f"Libration-v0 to randomize the eccentricity)")
    params = kw.get("params")
    for q in () if params is None else params:
        if getattr(q, "e", 0.0) != 0.0:
            raise InputError(f"{ENV_ID} is the circular orbit: params[...].e must be 0, got "
                             f"e={q.e!r} (use Libration-v0 for an elliptic orbit)")
    if params is None:  # else the members' sets (checked above) hold e = 0
        kw["e"] = 0.0
    return kw


def check_reset_params(options: Any) -> None:
    """ValueError when ``reset(options={"params": ...})`` would make the orbit elliptic: one
    set, or one per member in every form the vector env splits
    (:func:`~gym_libration.envs.vector.per_member`: a list, a tuple, an array)."""
    if not isinstance(options, Mapping) or options.get("params") is None:
        return
    qs = options["params"]
    for q in (qs if per_member("params", qs) else [qs]):
        e = q.get("e", 0.0) if isinstance(q, Mapping) else getattr(q, "e", 0.0)
        if e != 0.0:
            raise InputError(f"{ENV_ID} is the circular orbit: reset option params e must be "
                             f"0, got e={e!r} (use Libration-v0 for an elliptic orbit)")


class LibrationCircularEnv(LibrationEnv):
    """:class:`~gym_libration.envs.libration.LibrationEnv` with ``e = 0`` (see the module)."""

    def __init__(self, render_mode: str | None = None, **kwargs: Any) -> None:
        super().__init__(render_mode=render_mode, **circular_kwargs(kwargs))

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        check_reset_params(options)
        return super().reset(seed=seed, options=options)


class LibrationCircularVectorEnv(LibrationVectorEnv):
    """:class:`~gym_libration.envs.vector.LibrationVectorEnv` with ``e = 0``."""

    def __init__(self, num_envs: int = 1, **kwargs: Any) -> None:
        super().__init__(num_envs, **circular_kwargs(kwargs))

    def reset(self, *, seed: Any = None, options: dict[str, Any] | None = None):
        check_reset_params(options)
        return super().reset(seed=seed, options=options)

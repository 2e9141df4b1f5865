"""Gymnasium environments of the libration problem.

The submodules (``libration``, ``vector``, ``sb3``, ``circular``, ``config``, ``step``)
load on first attribute access, so ``import gym_libration`` then
``gym_libration.envs.libration.LibrationEnv`` works without importing them by hand.
"""

import importlib

_SUBMODULES = ("circular", "config", "libration", "sb3", "step", "vector")


def __getattr__(name: str):
    if name in _SUBMODULES:
        return importlib.import_module(f".{name}", __name__)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_SUBMODULES))

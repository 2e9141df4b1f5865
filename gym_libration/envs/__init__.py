"""Gymnasium environments of the libration problem.

The submodules (``libration``, ``vector``, ``sb3``, ``circular``, ``config``, ``step``,
``threads``: the vector env's threads, ``version``: the version of the envs' contract)
load on first attribute access, so ``import gym_libration`` then
``gym_libration.envs.libration.LibrationEnv`` works without importing them by hand.
"""

from .._lazy import lazy_submodules

_SUBMODULES = ("circular", "config", "libration", "sb3", "step", "threads", "vector", "version")
__getattr__, __dir__ = lazy_submodules(__name__, _SUBMODULES, globals())

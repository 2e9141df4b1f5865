"""gym-libration: librations of gravity-oriented satellites in elliptic orbits through
atmosphere (Modi & Shrivastava) as a physics library and a Gymnasium environment."""

import os

# numba's OpenMP workers spin-wait between parallel regions by default; the vector env enters
# one region per step, and on a loaded or shared machine (2 cores here) the spinning threads
# starve the working ones (measured 1.2 ms instead of 19.6 ms per N = 1024 step under load).
# libgomp reads this when the first parallel region starts; a user's own setting wins.
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")

from .control import (
    PD,
    FixedDeflection,
    NoControl,
    PDController,
    Proportional,
    ProportionalController,
    ZeroController,
)
from .params import LibrationParams
from .propagate import Trajectory, simulate

__version__ = "0.1.0"


def _register_envs() -> None:
    """Register ``Libration-v0`` and ``LibrationCircular-v0`` with Gymnasium (idempotent)."""
    from gymnasium.envs.registration import register, registry

    from .envs import defaults

    steps = defaults.EPISODE_ORBITS * round(360.0 / defaults.STEP_DEG)
    envs = (("Libration-v0", {}, "libration:LibrationEnv", "vector:LibrationVectorEnv"),
            ("LibrationCircular-v0", {"e": 0.0}, "circular:LibrationCircularEnv",
             "circular:LibrationCircularVectorEnv"))  # e != 0 is an error there
    for env_id, kwargs, single, vector in envs:
        if env_id not in registry:
            register(id=env_id, entry_point=f"gym_libration.envs.{single}",
                     vector_entry_point=f"gym_libration.envs.{vector}",
                     max_episode_steps=steps, kwargs=kwargs)


_register_envs()

__all__ = [
    "PD",
    "FixedDeflection",
    "LibrationParams",
    "NoControl",
    "PDController",
    "Proportional",
    "ProportionalController",
    "Trajectory",
    "ZeroController",
    "__version__",
    "simulate",
]

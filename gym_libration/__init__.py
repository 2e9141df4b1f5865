"""gym-libration: librations of gravity-oriented satellites in elliptic orbits through
atmosphere (Modi & Shrivastava) as a physics library and a Gymnasium environment."""

from .control import PD, FixedDeflection, NoControl, PDController, Proportional, ProportionalController, ZeroController
from .params import LibrationParams
from .propagate import Trajectory, simulate

__version__ = "0.1.0"


def _register_envs() -> None:
    """Register ``Libration-v0`` and ``LibrationCircular-v0`` with Gymnasium (idempotent)."""
    from gymnasium.envs.registration import register, registry

    from .envs import defaults

    steps = defaults.EPISODE_ORBITS * int(round(360.0 / defaults.STEP_DEG))
    for env_id, kwargs in (("Libration-v0", {}), ("LibrationCircular-v0", {"e": 0.0})):
        if env_id not in registry:
            register(id=env_id, entry_point="gym_libration.envs.libration:LibrationEnv",
                     vector_entry_point="gym_libration.envs.vector:LibrationVectorEnv",
                     max_episode_steps=steps, kwargs=kwargs)


_register_envs()

__all__ = [
    "LibrationParams", "simulate", "Trajectory", "Proportional", "PD", "NoControl",
    "FixedDeflection", "ProportionalController", "PDController", "ZeroController", "__version__",
]

"""gym-libration: librations of gravity-oriented satellites in elliptic orbits through
atmosphere (Modi & Shrivastava) as a physics library and a Gymnasium environment."""

from importlib import metadata as _metadata

from . import _moved
from ._lazy import lazy_submodules
from .checks import InputError
from .control import PD, FixedDeflection, NoControl, Proportional, TrackingPD
from .params import LibrationParams
from .propagate import BatchTrajectory, Trajectory, simulate
from .reference import ReferenceMotion, reference_motion

try:  # one place: pyproject.toml's version, as installed
    __version__ = _metadata.version("gym-libration")
except _metadata.PackageNotFoundError:  # a source tree on sys.path, not installed
    __version__ = "0+unknown"


def _register_envs() -> None:
    """Register ``Libration-v0`` and ``LibrationCircular-v0`` with Gymnasium (idempotent)."""
    from gymnasium.envs.registration import register, registry

    ids = (("Libration-v0", {}, "libration:LibrationEnv", "vector:LibrationVectorEnv"),
            ("LibrationCircular-v0", {"e": 0.0}, "circular:LibrationCircularEnv",
             "circular:LibrationCircularVectorEnv"))  # e != 0 is an error there
    for env_id, kwargs, single, vector in ids:
        if env_id not in registry:
            register(id=env_id, entry_point=f"gym_libration.envs.{single}",
                     vector_entry_point=f"gym_libration.envs.{vector}",
                     kwargs=kwargs)  # the env truncates after episode_orbits (5) orbits


_register_envs()
_moved.install()  # `import gym_libration.benchmark.scenarios` (0.4.0) names the new module
#: The subpackages and the laws' controllers (:mod:`gym_libration.benchmark.laws`) load on
#: first access, so that ``import gym_libration`` loads no benchmark.
__getattr__, __dir__ = lazy_submodules(
    __name__, ("analysis", "benchmark", "envs", "suites"), globals(),
    {name: ".benchmark.laws" for name in ("PDController", "ProportionalController",
                                          "TrackingPDController", "ZeroController")})

__all__ = [
    "BatchTrajectory",
    "analysis",
    "benchmark",
    "envs",
    "suites",
    "PD",
    "FixedDeflection",
    "InputError",
    "LibrationParams",
    "NoControl",
    "PDController",
    "Proportional",
    "ProportionalController",
    "ReferenceMotion",
    "TrackingPD",
    "TrackingPDController",
    "Trajectory",
    "ZeroController",
    "__version__",
    "reference_motion",
    "simulate",
]

"""gym-libration: librations of gravity-oriented satellites in elliptic orbits through
atmosphere (Modi & Shrivastava) as a physics library and a Gymnasium environment."""

from .control import PD, FixedDeflection, NoControl, PDController, Proportional, ProportionalController, ZeroController
from .params import LibrationParams
from .propagate import Trajectory, simulate

__version__ = "0.1.0"

__all__ = [
    "LibrationParams", "simulate", "Trajectory", "Proportional", "PD", "NoControl",
    "FixedDeflection", "ProportionalController", "PDController", "ZeroController", "__version__",
]

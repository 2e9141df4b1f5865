"""The damping metrics of the benchmark: :mod:`gym_libration.metrics` (their home since 0.4.0,
below the envs and the analyses), re-exported at the path of 0.3.0."""

from ..metrics import *  # noqa: F403 (the same names)
from ..metrics import __all__  # noqa: F401

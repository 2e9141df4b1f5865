"""Layers that a saved Stable-Baselines3 model of this project may hold (requires
``stable-baselines3``, the ``train`` extra).

:class:`ClippedFlatten` is the features extractor of a model whose observation standardisation
was folded into its first layers (``agents/common/fold.py``): it clips the raw observation to
the box ``VecNormalize`` clipped it to in training (``|z| <= clip_obs``), then flattens. A
saved model stores this class by its module path, so plain ``PPO.load`` / ``SAC.load`` (and
sb3-contrib's ``TQC``, ``CrossQ``) find it here, in the installed package, and clip as the
project's evaluation does.
"""

from __future__ import annotations

from collections.abc import Sequence

import gymnasium as gym
import numpy as np
import torch
from stable_baselines3.common.torch_layers import FlattenExtractor


def box_bounds(low: Sequence[float | None], high: Sequence[float | None]
               ) -> tuple[np.ndarray, np.ndarray]:
    """The float64 arrays of a recorded clip box (``normalization_folded``'s ``obs_low``,
    ``obs_high``): ``None`` (YAML ``null``, written for an entry that is not clipped, e.g. a
    guarded one) reads as ``-inf`` / ``+inf``."""
    lo = np.array([-np.inf if v is None else float(v) for v in low], dtype=np.float64)
    hi = np.array([np.inf if v is None else float(v) for v in high], dtype=np.float64)
    if lo.shape != hi.shape or np.any(np.isnan(lo)) or np.any(np.isnan(hi)) or np.any(lo > hi):
        raise ValueError("a clip box needs low <= high, of one length (null: no bound)")
    return lo, hi


class ClippedFlatten(FlattenExtractor):
    """Clamp the observation to ``[low, high]`` entry by entry, then flatten (SB3's
    :class:`~stable_baselines3.common.torch_layers.FlattenExtractor` after a clip).

    :param observation_space: the model's observation space.
    :param low: lower bounds, one per observation entry; ``None``: no bound.
    :param high: upper bounds, one per entry; ``None``: no bound.

    The bounds are non-persistent buffers: the model's ``state_dict`` is that of an
    ``MlpPolicy`` with the plain flatten extractor, and the box itself is saved with the
    policy's keyword arguments (``features_extractor_kwargs``, finite numbers or ``None``).
    """

    def __init__(self, observation_space: gym.Space, low: Sequence[float | None],
                 high: Sequence[float | None]) -> None:
        super().__init__(observation_space)
        lo, hi = box_bounds(low, high)
        n = int(np.prod(observation_space.shape))
        if lo.shape != (n,):
            raise ValueError(f"ClippedFlatten: {lo.shape[0]} bounds for an observation of {n} entries")
        shape = observation_space.shape
        self.register_buffer("low", torch.as_tensor(lo, dtype=torch.float32).reshape(shape),
                             persistent=False)
        self.register_buffer("high", torch.as_tensor(hi, dtype=torch.float32).reshape(shape),
                             persistent=False)

    def forward(self, observations: torch.Tensor) -> torch.Tensor:
        return self.flatten(torch.clamp(observations, self.low, self.high))

"""Training wrappers of residual agents (:class:`gym_libration.benchmark.policies.ResidualPolicy`):
the VecEnv wrapper that turns the network's output into a correction of a tuned law, and the
frozen base gains.

The base gains are copied from ``gym_libration/data/tuned_gains.json`` into the model's
``config.yml`` at training time, so re-tuning the baselines later never changes a trained agent.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from stable_baselines3.common.vec_env import VecEnv, VecEnvWrapper

from gym_libration.benchmark.residual import BASES, check_scale, compose, gate
from gym_libration.benchmark.tuned import TUNED_LAWS


def tuned_gains(name: str) -> dict[str, float]:
    """Gains of the named residual base (:data:`~gym_libration.benchmark.residual.BASES`),
    from the package's ``data/tuned_gains.json``."""
    if name not in BASES:
        raise ValueError(f"residual base {name!r} must be one of {list(BASES)}")
    return TUNED_LAWS[name].gains()


class ResidualActionVecEnv(VecEnvWrapper):
    """VecEnv whose actions are corrections to a base law:
    ``a_env = clip(base(o) + s · g(o) · clip(a, −1, 1), −1, 1)``
    (:class:`gym_libration.benchmark.policies.ResidualPolicy`).

    Sits directly on the environment (below ``VecNormalize``), so the base law sees the raw
    observation the env returned last (after an autoreset, the first observation of the new
    episode, which is what the next action answers).

    :param venv: the environment. :param base: base law with ``predict``.
    :param scale: residual scale ``s`` [-], ``> 0``. :param r0: gate radius ``r_0`` (0: none).
    """

    def __init__(self, venv: VecEnv, base: Any, scale: float, r0: float = 0.0) -> None:
        super().__init__(venv)
        self.base = base
        self.scale = check_scale(scale)
        self.r0 = check_scale(r0, "residual_gate", positive=False)
        self._obs: np.ndarray | None = None

    def reset(self) -> np.ndarray:
        self._obs = self.venv.reset()
        return self._obs

    def step_async(self, actions: np.ndarray) -> None:
        if self._obs is None:
            raise RuntimeError("reset() must be called before step()")
        base, _ = self.base.predict(self._obs)
        self.venv.step_async(compose(base, actions, self.scale, gate(self._obs, self.r0)))

    def step_wait(self) -> Any:
        obs, rewards, dones, infos = self.venv.step_wait()
        self._obs = obs
        return obs, rewards, dones, infos

"""Trained agents as policies: the live model during training, a saved model directory after.

A model directory (written by :mod:`agents.train`, shipped in ``agents/trained/{ppo,sac}/``)
holds ``model.zip``, ``config.yml`` (algorithm, hyperparameters, seed, observation layout,
residual base and gains), ``args.yml`` (the command line), ``versions.yml`` and, when the
observations were normalised, ``vecnormalize.pkl``. :func:`load_agent` loads it through the
evaluation's ``sb3:PATH`` policy (:class:`gym_libration.evaluation.SB3Policy`, which reads
``vecnormalize.pkl`` and ``config.yml``), so an agent is evaluated the way every baseline is.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from gym_libration import observation as ob
from gym_libration.evaluation import make_policy
from gym_libration.residual import ResidualPolicy

MODEL_FILE = "model.zip"
CONFIG_FILE = "config.yml"
VECNORMALIZE_FILE = "vecnormalize.pkl"


def observation_layout() -> dict[str, Any]:
    """The observation layout this package produces (recorded in every ``config.yml``)."""
    return {"dim": ob.OBS_DIM, "names": list(ob.NAMES)}


class LiveModelPolicy:
    """An SB3 model being trained, with the live ``VecNormalize`` statistics, as a policy.

    :param model: the PPO or SAC model. :param normalizer: the training ``VecNormalize`` or
        ``None``.
    """

    def __init__(self, model: Any, normalizer: Any = None) -> None:
        self.model = model
        self.normalizer = normalizer

    def predict(self, observation: np.ndarray, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]:
        obs = np.asarray(observation, dtype=np.float32)
        if self.normalizer is not None:
            obs = self.normalizer.normalize_obs(obs).astype(np.float32)
        act, state = self.model.predict(obs, state=state, episode_start=episode_start,
                                        deterministic=deterministic)
        return np.asarray(act, dtype=np.float32), state


def live_policy(model: Any, normalizer: Any, config: dict[str, Any]) -> Any:
    """The policy the saved model will be once loaded: the live model, plus the residual base
    when ``config`` names one."""
    pol = LiveModelPolicy(model, normalizer)
    return ResidualPolicy.from_config(pol, config) if config.get("residual") else pol


def load_agent(path: str | Path) -> Any:
    """Load a trained agent from a model directory (or its ``model.zip``) on the CPU.

    Raises FileNotFoundError for a missing model, ValueError for a file that is not a PPO or
    SAC model or a model trained for another observation layout.
    """
    p = Path(path)
    if p.is_dir():
        if not (p / MODEL_FILE).is_file():
            raise FileNotFoundError(f"model directory {str(p)!r} has no {MODEL_FILE}")
        p = p / MODEL_FILE
    return make_policy(f"sb3:{p}")

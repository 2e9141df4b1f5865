"""Trained agents as policies: a saved model directory (the live model during training is
:meth:`gym_libration.benchmark.policies.SB3Policy.live`).

A model directory (written by :mod:`agents.train`, shipped in ``agents/trained/{ppo,sac}/``)
holds ``model.zip``, ``config.yml`` (algorithm, hyperparameters, seed, observation layout,
residual base and gains), ``args.yml`` (the command line), ``versions.yml`` and, when the
observations were normalised, ``vecnormalize.pkl``. :func:`load_agent` loads it through the
``sb3:PATH`` policy (:class:`gym_libration.benchmark.policies.SB3Policy`, which reads
``vecnormalize.pkl`` and ``config.yml``), so an agent is evaluated the way every baseline is.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from gym_libration import observation as ob
from gym_libration.benchmark.policies import make_policy

MODEL_FILE = "model.zip"
CONFIG_FILE = "config.yml"
VECNORMALIZE_FILE = "vecnormalize.pkl"


def observation_layout() -> dict[str, Any]:
    """The observation layout this package produces (recorded in every ``config.yml``)."""
    return {"dim": ob.OBS_DIM, "names": list(ob.NAMES)}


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

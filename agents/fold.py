"""Fold an observation standardisation into an SB3 model's first layers.

A network trained on ``z = (x − μ)/σ`` acts on raw observations ``x`` once every first linear
layer ``W z + b`` becomes ``(W/σ) x + (b − (W/σ) μ)``: the same function, exactly, with no
``VecNormalize`` to carry beside the model. A model saved after folding does under plain
``PPO.load(...).predict(raw_obs)`` what the project's evaluation does with it.

``python -m agents.fold RUN_DIR --out DIR`` converts a saved run (``model.zip`` +
``vecnormalize.pkl``) into a folded one (``VecNormalize``'s ``clip_obs`` clipping of ``|z|``
at 10 is dropped: for observations that far outside the training data the folded model
extrapolates instead of saturating).
"""

from __future__ import annotations

import argparse
import shutil
import sys
from pathlib import Path
from typing import Any

import numpy as np


def first_layers(model: Any) -> list[Any]:
    """The linear layers that read the observation: PPO's policy and value MLPs; SAC's actor
    and its critics and target critics (whose first columns are the observation)."""
    import torch.nn as nn

    pol = model.policy
    nets = ([pol.actor.latent_pi] + list(pol.critic.q_networks) + list(pol.critic_target.q_networks)
            if hasattr(pol, "actor") else [pol.mlp_extractor.policy_net, pol.mlp_extractor.value_net])
    out = []
    for net in nets:
        lin = next((m for m in net.modules() if isinstance(m, nn.Linear)), None)
        if lin is None:
            raise ValueError(f"{type(model).__name__}: a network without a linear layer; only "
                             f"MLP policies can be folded")
        out.append(lin)
    from stable_baselines3.common.torch_layers import BaseFeaturesExtractor, FlattenExtractor

    if any(isinstance(m, BaseFeaturesExtractor) and not isinstance(m, FlattenExtractor)
           for m in pol.modules()):
        raise ValueError("only the flatten features extractor (MlpPolicy) can be folded")
    return out


def fold_normalization(model: Any, mean: np.ndarray, std: np.ndarray) -> None:
    """Make ``model`` act on raw observations as it acted on ``(obs − mean)/std`` (in place).

    :param mean: observation mean, shape (obs_dim,). :param std: its scale (> 0).
    """
    import torch

    mean = np.asarray(mean, dtype=np.float64).reshape(-1)
    std = np.asarray(std, dtype=np.float64).reshape(-1)
    if mean.shape != std.shape or not np.all(np.isfinite(mean)) or not np.all(std > 0):
        raise ValueError("fold_normalization: mean and std must be finite, of one shape, std > 0")
    n = len(mean)
    with torch.no_grad():
        for lin in first_layers(model):
            W = lin.weight.double()
            Wx = W[:, :n] / torch.as_tensor(std)
            lin.bias.copy_((lin.bias.double() - Wx @ torch.as_tensor(mean)).float())
            W[:, :n] = Wx
            lin.weight.copy_(W.float())


def fold_run(run: Path, out: Path) -> Path:
    """Fold a saved run's ``vecnormalize.pkl`` into its ``model.zip``; ``out`` gets the folded
    model and the run's other files, its ``config.yml`` recording ``normalize: false``."""
    import yaml

    from gym_libration.benchmark.policies import SB3Policy

    pol = SB3Policy(run)
    norm = pol.normalizer
    if norm is None:
        raise ValueError(f"{run}: no observation normalisation to fold")
    model = pol.model
    fold_normalization(model, norm.obs_rms.mean, np.sqrt(norm.obs_rms.var + norm.epsilon))
    out.mkdir(parents=True, exist_ok=True)
    model.save(out / "model.zip")
    src = pol.path.parent
    for f in src.iterdir():
        if f.name not in ("model.zip", "vecnormalize.pkl", "config.yml") and f.is_file():
            shutil.copy2(f, out / f.name)
    cfg = dict(pol.config)
    cfg["normalize"] = False
    cfg["normalization_folded"] = {"from": "vecnormalize.pkl", "clip_obs_dropped": float(norm.clip_obs)}
    (out / "config.yml").write_text(yaml.safe_dump(cfg, sort_keys=False))
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m agents.fold", description=__doc__.splitlines()[0])
    ap.add_argument("run", type=Path, help="run directory with model.zip and vecnormalize.pkl")
    ap.add_argument("--out", type=Path, required=True, help="directory for the folded model")
    args = ap.parse_args(argv)
    try:
        print(fold_run(args.run, args.out))
    except (ValueError, FileNotFoundError) as exc:
        print(f"fold: error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

"""Fold an observation standardisation into an SB3 model's first layers.

A network trained on ``z = (x − μ)/σ`` acts on raw observations ``x`` once every first linear
layer ``W z + b`` becomes ``(W/σ) x + (b − (W/σ) μ)``: the same function, exactly, with no
``VecNormalize`` to carry beside the model. A model saved after folding does under plain
``PPO.load(...).predict(raw_obs)`` what the project's evaluation does with it.

``python -m agents.common.fold RUN_DIR --out DIR`` converts a saved run (``model.zip`` +
``vecnormalize.pkl``) into a folded one. Two rules keep it the same function as the
unfolded model's:

* **The guard.** An entry whose standard deviation is below :data:`MIN_STD` (an observation
  that is constant in training: the training distribution has ``τ_max ≡ 2``, so the flap
  bound entries are) is only centred, as the distillation does: ``VecNormalize`` divides it by
  ``√ε = 1e-4``, and folding that multiplies the first layers' weights by 1e4.
* **The clip.** ``VecNormalize`` clips ``|z|`` at ``clip_obs`` (10). The folded run's
  ``config.yml`` records that box on the raw observation (``normalization_folded``:
  ``obs_low``, ``obs_high`` = mean ∓ clip_obs · std), and the project's evaluation
  (:class:`~gym_libration.benchmark.sb3_models.SB3Policy`) clips to it, so an observation
  outside the training data saturates as it did (plain ``PPO.load`` does not clip: the box is
  in ``config.yml``).

The folded model equals the unfolded one on every observation whose guarded entries are at
their training value; where a guarded entry differs (e.g. ``τ_max ≠ 2``) the unfolded model
saw ``z = ±10`` (an artefact of the ε), the folded one sees the centred value.
"""

from __future__ import annotations

import argparse
import shutil
import sys
from pathlib import Path
from typing import Any

import numpy as np

from gym_libration.inputs import parse_once

#: Below this standard deviation an observation entry is only centred (the distillation's rule).
MIN_STD = 1e-6


def _is_renorm(module: Any) -> bool:
    """A batch renormalisation (sb3-contrib's ``BatchRenorm1d``, CrossQ's first layers): in
    evaluation it maps ``x`` to ``(x − ra_mean)/√(ra_var + eps)·scale + bias``."""
    return hasattr(module, "ra_mean") and hasattr(module, "ra_var") and hasattr(module, "eps")


def first_layers(model: Any) -> list[Any]:
    """The layers that read the observation: PPO's policy and value MLPs; SAC's and TQC's actor
    and its critics and target critics (whose first columns are the observation), each its
    first linear layer; CrossQ's actor and critics (no target critics), each its first batch
    renormalisation, which precedes the first linear layer."""
    import torch.nn as nn

    pol = model.policy
    if hasattr(pol, "actor"):
        target = getattr(pol, "critic_target", None)
        nets = [pol.actor.latent_pi] + list(pol.critic.q_networks) + (
            list(target.q_networks) if target is not None else [])
    else:
        nets = [pol.mlp_extractor.policy_net, pol.mlp_extractor.value_net]
    out = []
    for net in nets:
        first = next((m for m in net.modules() if isinstance(m, nn.Linear) or _is_renorm(m)),
                     None)
        if first is None:
            raise ValueError(f"{type(model).__name__}: a network without a linear layer; only "
                             f"MLP policies can be folded")
        out.append(first)
    from stable_baselines3.common.torch_layers import BaseFeaturesExtractor, FlattenExtractor

    if any(isinstance(m, BaseFeaturesExtractor) and not isinstance(m, FlattenExtractor)
           for m in pol.modules()):
        raise ValueError("only the flatten features extractor (MlpPolicy) can be folded")
    return out


def fold_normalization(model: Any, mean: np.ndarray, std: np.ndarray) -> None:
    """Make ``model`` act on raw observations as it acted on ``(obs − mean)/std`` (in place).

    :param mean: observation mean, shape (obs_dim,). :param std: its scale (>= 0); an entry
        below :data:`MIN_STD` is treated as 1 (only centred, :func:`guarded_std`).
    """
    import torch

    mean = np.asarray(mean, dtype=np.float64).reshape(-1)
    std = np.asarray(std, dtype=np.float64).reshape(-1)
    if (mean.shape != std.shape or not np.all(np.isfinite(mean)) or not np.all(np.isfinite(std))
            or not np.all(std >= 0)):
        raise ValueError("fold_normalization: mean and std must be finite, of one shape, std >= 0")
    std = guarded_std(std)
    n = len(mean)
    with torch.no_grad():
        for lin in first_layers(model):
            if _is_renorm(lin):  # (raw − (m + s·μ)) / (s·√(σ² + eps)): its own statistics
                mu, var = lin.ra_mean.double(), lin.ra_var.double()
                s_t, m_t = torch.as_tensor(std), torch.as_tensor(mean)
                mu[:n] = m_t + s_t * mu[:n]
                var[:n] = s_t ** 2 * (var[:n] + lin.eps) - lin.eps
                lin.ra_mean.copy_(mu.float())
                lin.ra_var.copy_(var.float())
                continue
            W = lin.weight.double()
            Wx = W[:, :n] / torch.as_tensor(std)
            lin.bias.copy_((lin.bias.double() - Wx @ torch.as_tensor(mean)).float())
            W[:, :n] = Wx
            lin.weight.copy_(W.float())


def guarded_std(std: np.ndarray) -> np.ndarray:
    """``std`` with every entry below :data:`MIN_STD` replaced by 1."""
    std = np.asarray(std, dtype=np.float64)
    return np.where(std >= MIN_STD, std, 1.0)


def vecnormalize_scale(norm: Any) -> tuple[np.ndarray, np.ndarray]:
    """``(mean, std)`` of a ``VecNormalize``'s observation statistics as the fold uses them:
    ``√(var + ε)`` as ``VecNormalize`` divides by, and 1 where ``√var`` is below
    :data:`MIN_STD` (the guard)."""
    mean = np.asarray(norm.obs_rms.mean, dtype=np.float64)
    var = np.asarray(norm.obs_rms.var, dtype=np.float64)
    return mean, np.where(np.sqrt(var) >= MIN_STD, np.sqrt(var + norm.epsilon), 1.0)


def folded_record(norm: Any) -> dict[str, Any]:
    """What a folded run's ``config.yml`` records as ``normalization_folded``: the clip box on
    the raw observation (mean ∓ clip_obs · std, as the fold scales it) and the guarded entries."""
    mean, std = vecnormalize_scale(norm)
    clip = float(norm.clip_obs)
    return {"from": "vecnormalize.pkl", "clip_obs": clip, "min_std": MIN_STD,
            "guarded": [int(i) for i in np.flatnonzero(np.sqrt(norm.obs_rms.var) < MIN_STD)],
            "obs_low": (mean - clip * std).tolist(), "obs_high": (mean + clip * std).tolist()}


def fold_run(run: Path, out: Path) -> Path:
    """Fold a saved run's ``vecnormalize.pkl`` into its ``model.zip`` (guarded, module
    docstring); ``out`` gets the folded model and the run's other files, its ``config.yml``
    recording ``normalize: false`` and the clip box ``normalization_folded``."""
    import yaml

    from gym_libration.benchmark.policies import SB3Policy

    pol = SB3Policy(run)
    norm = pol.normalizer
    if norm is None:
        raise ValueError(f"{run}: no observation normalisation to fold")
    if out.resolve() == pol.path.parent.resolve():
        raise ValueError(f"--out {str(out)!r} is the run's own directory; give another one")
    model = pol.model
    mean, std = vecnormalize_scale(norm)
    fold_normalization(model, mean, std)
    out.mkdir(parents=True, exist_ok=True)
    model.save(out / "model.zip")
    src = pol.path.parent
    for f in src.iterdir():
        if f.name not in ("model.zip", "vecnormalize.pkl", "config.yml") and f.is_file():
            shutil.copy2(f, out / f.name)
    cfg = dict(pol.config)
    cfg["normalize"] = False
    cfg["normalization_folded"] = folded_record(norm)
    (out / "config.yml").write_text(yaml.safe_dump(cfg, sort_keys=False))
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m agents.common.fold", description=__doc__.splitlines()[0])
    ap.add_argument("run", type=Path, help="run directory with model.zip and vecnormalize.pkl")
    ap.add_argument("--out", type=Path, required=True, help="directory for the folded model")
    args = parse_once(ap, argv)
    try:
        print(fold_run(args.run, args.out))
    except (ValueError, FileNotFoundError) as exc:
        print(f"fold: error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

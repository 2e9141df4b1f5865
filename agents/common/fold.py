"""Fold an observation standardisation into an SB3 model's first layers.

A network trained on ``z = (x − μ)/σ`` acts on raw observations ``x`` once every first linear
layer ``W z + b`` becomes ``(W/σ) x + (b − (W/σ) μ)``: the same function, exactly, with no
``VecNormalize`` to carry beside the model. A model saved after folding does under plain
``PPO.load(...).predict(raw_obs)`` (``SAC``, sb3-contrib's ``TQC``, ``CrossQ``) what the
project's evaluation does with it.

``python -m agents.common.fold RUN_DIR --out DIR`` converts a saved run (``model.zip`` +
``vecnormalize.pkl``) into a folded one. Two rules keep it the same function as the
unfolded model's:

* **The guard.** An entry whose standard deviation *in the data* is below :data:`MIN_STD` (an
  observation that is constant in training: the training distribution has ``τ_max ≡ 2``, so
  the flap bound entries are) is only centred (scale 1), as the distillation does. That is
  the standard deviation net of ``RunningMeanStd``'s prior (mean 0, var 1, count
  ``ε = 1e-4``; :func:`data_std`): the prior stays in the recorded variance (about
  ``ε (1 + μ²)/N`` after ``N`` samples, ``√ ≈ 6e-6`` after 1.4e7), so the recorded variance of
  a constant entry never falls below ``MIN_STD²``. Unguarded, ``VecNormalize`` divides such an
  entry by ``√(var + 1e-8) ≈ 1e-4``, and folding that multiplies the first layers' weights on
  it by 1e4.
* **The clip.** ``VecNormalize`` clips ``|z|`` at ``clip_obs`` (10). The folded run's
  ``config.yml`` records that box on the raw observation (``normalization_folded``:
  ``obs_low``, ``obs_high`` = mean ∓ clip_obs · std; ``null``, no bound, for a guarded entry,
  so that a ``τ_max`` anywhere in the env's range reaches the network centred, not clipped),
  and the saved model holds the same box: its features extractor is
  :class:`gym_libration.sb3_layers.ClippedFlatten` (clip, then flatten). Plain SB3 loading
  therefore clips as the project's evaluation
  (:class:`~gym_libration.benchmark.sb3_models.SB3Policy`, which clips to the recorded box as
  well, the same box) does, and an observation outside the training data saturates as it did.

The folded model equals the unfolded one on every observation whose guarded entries are at
their training value; where a guarded entry differs (e.g. ``τ_max ≠ 2``) the unfolded model
saw ``z = ±10`` (an artefact of the ε), the folded one sees the centred value.

``python -m agents.common.fold --refold DIR`` repairs, in place, a model folded before these
two rules were right (its ``config.yml`` records ``guarded: []`` for the constant entries,
its zip has SB3's plain flatten extractor), from the model and its ``normalization_folded``
record alone (:func:`refold`): no ``vecnormalize.pkl``, no training run.
"""

from __future__ import annotations

import argparse
import shutil
import sys
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from gym_libration.inputs import parse_once

#: Below this standard deviation (of the data) an observation entry is only centred (the
#: distillation's rule).
MIN_STD = 1e-6
#: The prior count of SB3's ``RunningMeanStd`` (it starts at mean 0, var 1, count ``ε``).
RMS_EPSILON = 1e-4
#: ``VecNormalize``'s ``epsilon``: it divides by ``√(var + epsilon)`` (SB3's default).
VECNORMALIZE_EPSILON = 1e-8


def _is_renorm(module: Any) -> bool:
    """A batch renormalisation (sb3-contrib's ``BatchRenorm1d``, CrossQ's first layers): in
    evaluation it maps ``x`` to ``(x − ra_mean)/√(ra_var + eps)·scale + bias``."""
    return hasattr(module, "ra_mean") and hasattr(module, "ra_var") and hasattr(module, "eps")


def first_layers(model: Any) -> list[Any]:
    """The layers that read the observation: PPO's policy and value MLPs; SAC's and TQC's actor
    and its critics and target critics (whose first columns are the observation), TD3's actor,
    target actor, critics and target critics, each its first linear layer; CrossQ's actor and
    critics (no target critics), each its first batch renormalisation, which precedes the
    first linear layer."""
    import torch.nn as nn

    pol = model.policy
    if hasattr(pol, "actor"):
        actors = [a for a in (pol.actor, getattr(pol, "actor_target", None)) if a is not None]
        target = getattr(pol, "critic_target", None)
        nets = [a.latent_pi if hasattr(a, "latent_pi") else a.mu for a in actors] + list(
            pol.critic.q_networks) + (list(target.q_networks) if target is not None else [])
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

    # FlattenExtractor or its subclass ClippedFlatten (gym_libration.sb3_layers): no weights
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


def data_std(mean: Any, var: Any, count: float, epsilon: float = RMS_EPSILON) -> np.ndarray:
    """The standard deviation of the data a ``RunningMeanStd`` has seen, net of its prior.

    SB3's ``RunningMeanStd`` starts at mean 0, var 1, count ``ε`` (``epsilon``) and merges
    every batch by the parallel-variance formula, so after ``N = count − ε`` samples of mean
    ``μ_d`` and sum of squared deviations ``M2_d`` it holds ``mean = μ_d N / count`` and::

        M2_total = var · count = 1 · ε + M2_d + μ_d² · ε · N / count

    whence ``μ_d = mean · count / N`` and ``std_d = √(max(M2_d, 0) / N)`` (0 for a constant
    entry, whose recorded ``var ≈ ε (1 + μ_d²)/N`` is the prior's alone).
    """
    mean = np.asarray(mean, dtype=np.float64)
    var = np.asarray(var, dtype=np.float64)
    n = float(count) - epsilon
    if not n > 0:
        raise ValueError(f"data_std: count {count} holds no data beyond the prior {epsilon}")
    mu = mean * count / n
    m2 = var * count - epsilon - mu ** 2 * epsilon * n / count
    return np.sqrt(np.maximum(m2, 0.0) / n)


def guarded_entries(norm: Any) -> np.ndarray:
    """The entries of a ``VecNormalize``'s observation statistics that the fold only centres:
    whose data standard deviation (:func:`data_std`) is below :data:`MIN_STD` (a bool mask)."""
    rms = norm.obs_rms
    return data_std(rms.mean, rms.var, float(rms.count)) < MIN_STD


def vecnormalize_scale(norm: Any) -> tuple[np.ndarray, np.ndarray]:
    """``(mean, std)`` of a ``VecNormalize``'s observation statistics as the fold uses them:
    ``√(var + epsilon)`` as ``VecNormalize`` divides by, and 1 on the guarded entries
    (:func:`guarded_entries`)."""
    mean = np.asarray(norm.obs_rms.mean, dtype=np.float64)
    var = np.asarray(norm.obs_rms.var, dtype=np.float64)
    return mean, np.where(guarded_entries(norm), 1.0, np.sqrt(var + norm.epsilon))


def _box(mean: np.ndarray, std: np.ndarray, clip: float, guarded: np.ndarray
         ) -> tuple[list[float | None], list[float | None]]:
    """The recorded clip box: mean ∓ clip · std, ``None`` (no bound) on the guarded entries."""
    lo = [None if g else float(v) for g, v in zip(guarded, mean - clip * std)]
    hi = [None if g else float(v) for g, v in zip(guarded, mean + clip * std)]
    return lo, hi


def folded_record(norm: Any) -> dict[str, Any]:
    """What a folded run's ``config.yml`` records as ``normalization_folded``: the clip box on
    the raw observation (mean ∓ clip_obs · std, as the fold scales it; ``null`` on the guarded
    entries, which are not clipped), the guarded entries, and the statistics' sample count
    and ``VecNormalize``'s epsilon (what :func:`refold` needs to judge an entry again)."""
    mean, std = vecnormalize_scale(norm)
    clip = float(norm.clip_obs)
    guarded = guarded_entries(norm)
    lo, hi = _box(mean, std, clip, guarded)
    return {"from": "vecnormalize.pkl", "clip_obs": clip, "min_std": MIN_STD,
            "guarded": [int(i) for i in np.flatnonzero(guarded)],
            "count": float(norm.obs_rms.count), "vecnormalize_epsilon": float(norm.epsilon),
            "obs_low": lo, "obs_high": hi}


def save_clipped(model: Any, path: Path, record: dict[str, Any]) -> Path:
    """Save ``model`` (an ``MlpPolicy`` model) to ``path`` with the recorded clip box inside:
    the same weights under the features extractor
    :class:`gym_libration.sb3_layers.ClippedFlatten` (``policy_kwargs``'
    ``features_extractor_class`` and ``features_extractor_kwargs`` ``low``, ``high``; every
    features extractor of the policy, PPO's shared or not, SAC's / TQC's / CrossQ's actor and
    critics, gets one), so that plain SB3 loading clips as the evaluation does."""
    from gym_libration.sb3_layers import ClippedFlatten

    kwargs = dict(model.policy_kwargs)
    kwargs["features_extractor_class"] = ClippedFlatten
    kwargs["features_extractor_kwargs"] = {"low": list(record["obs_low"]),
                                           "high": list(record["obs_high"])}
    with tempfile.TemporaryDirectory() as tmp:
        f = Path(tmp) / "model.zip"
        model.save(f)
        clipped = type(model).load(f, device="cpu", custom_objects={"policy_kwargs": kwargs})
    clipped.save(path)
    return Path(path)


def rescale_columns(model: Any, mean: np.ndarray, old_std: np.ndarray,
                    new_std: np.ndarray) -> None:
    """Re-fold, in place, the observation columns of a folded model from the scale
    ``old_std`` to ``new_std`` about the centre ``mean`` (float64 arithmetic): a first linear layer
    folded with ``σ_old`` gets ``W_new = W · σ_old/σ_new`` and ``b_new = b + (W − W_new) μ``
    on those columns; a first batch renormalisation (CrossQ) ``ra_mean_new = μ + (ra_mean −
    μ) σ_new/σ_old`` and ``ra_var_new = (σ_new/σ_old)² (ra_var + eps) − eps`` (its variance
    of the standardised input kept ≥ 0). Columns whose scale is unchanged are left as they
    are, bit for bit."""
    import torch

    mean, old_std, new_std = (np.asarray(v, dtype=np.float64).reshape(-1)
                              for v in (mean, old_std, new_std))
    cols = np.flatnonzero(old_std != new_std)
    if len(cols) == 0:
        return
    r = torch.as_tensor(new_std[cols] / old_std[cols])
    m = torch.as_tensor(mean[cols])
    idx = torch.as_tensor(cols)
    with torch.no_grad():
        for lin in first_layers(model):
            if _is_renorm(lin):
                mu, var = lin.ra_mean.double(), lin.ra_var.double()
                mu[idx] = m + (mu[idx] - m) * r
                var[idx] = torch.clamp(r ** 2 * (var[idx] + lin.eps),
                                       min=torch.as_tensor(new_std[cols]) ** 2 * lin.eps) - lin.eps
                lin.ra_mean.copy_(mu.float())
                lin.ra_var.copy_(var.float())
                continue
            W = lin.weight.double()
            w_new = W[:, idx] / r
            lin.bias.copy_((lin.bias.double() + (W[:, idx] - w_new) @ m).float())
            W[:, idx] = w_new
            lin.weight.copy_(W.float())


def _recorded_count(cfg: dict[str, Any]) -> float:
    """The sample count of the statistics a zoo-shipped model was folded with, from its
    ``config.yml`` when ``normalization_folded`` does not record it: ``VecNormalize`` adds
    ``n_envs`` observations at the reset and ``n_envs`` a step, so at the selected model
    (``selected_at_timesteps``, the statistics of that moment) ``count = ε + n_envs +
    selected_at_timesteps`` (exactly so in the zoo runs still at hand)."""
    try:
        steps = float(cfg["selected_at_timesteps"])
        n_envs = float((cfg.get("hyperparams") or {}).get("n_envs", 1))
    except (KeyError, TypeError, ValueError):
        raise ValueError("the record has no sample count and the config no "
                         "selected_at_timesteps; give --count") from None
    return RMS_EPSILON + n_envs + steps


def refold(model_dir: Path, count: float | None = None) -> dict[str, Any]:
    """Repair, in place, a folded model directory (``model.zip`` + ``config.yml`` with a
    ``normalization_folded`` record) to the fold's rules (module docstring), from the model and
    the record alone, and return the new record.

    The fold's mean and scale are recovered exactly from the record: ``μ = (obs_low +
    obs_high)/2``, ``σ = (obs_high − obs_low)/(2 clip_obs)`` (1 on entries it already
    guarded). An entry whose data standard deviation (:func:`data_std` of ``μ``, ``σ² −
    epsilon`` and the sample ``count``: the record's, else ``count``, else
    :func:`_recorded_count`) is below :data:`MIN_STD` is re-scaled to 1
    (:func:`rescale_columns`, about the data's mean ``μ count/(count − ε)``, the constant's
    training value, where the model then acts as before) and recorded as guarded, without
    bounds; the model is saved with the clip box inside (:func:`save_clipped`). Refolding a
    repaired model changes nothing."""
    import yaml

    from gym_libration.benchmark.sb3_models import CONFIG_FILE, SB3Policy, read_run_yaml
    from gym_libration.sb3_layers import box_bounds

    model_dir = Path(model_dir)
    cfg = read_run_yaml(model_dir / CONFIG_FILE, CONFIG_FILE)
    rec = cfg.get("normalization_folded")
    if not isinstance(rec, dict) or "obs_low" not in rec or "clip_obs" not in rec:
        raise ValueError(f"{model_dir}: its config.yml records no normalization_folded box; "
                         f"nothing to refold")
    clip = float(rec["clip_obs"])
    lo, hi = box_bounds(rec["obs_low"], rec["obs_high"])
    was = np.zeros(len(lo), dtype=bool)
    was[[int(i) for i in rec.get("guarded") or []]] = True
    bounded = np.isfinite(lo) & np.isfinite(hi) & ~was
    lo_b, hi_b = np.where(bounded, lo, 0.0), np.where(bounded, hi, 0.0)
    mean = (lo_b + hi_b) / 2.0  # 0 and scale 1 where unbounded (guarded: left as it is)
    old_std = np.where(bounded, (hi_b - lo_b) / (2.0 * clip), 1.0)
    eps = float(rec.get("vecnormalize_epsilon", VECNORMALIZE_EPSILON))
    if count is None:
        count = float(rec["count"]) if rec.get("count") is not None else _recorded_count(cfg)
    new = bounded & (data_std(mean, old_std ** 2 - eps, count) < MIN_STD)
    new_std = np.where(new, 1.0, old_std)
    # about the data's mean (the training value of a constant entry, RunningMeanStd's mean
    # being that less its prior's pull): the model acts there as before, to the last bit
    centre = np.where(new, mean * count / (count - RMS_EPSILON), mean)
    pol = SB3Policy(model_dir)
    model = pol.model
    rescale_columns(model, centre, old_std, new_std)
    guarded = was | new
    low = [None if g else float(v) for g, v in zip(guarded, lo)]
    high = [None if g else float(v) for g, v in zip(guarded, hi)]
    out = {**rec, "min_std": MIN_STD, "guarded": [int(i) for i in np.flatnonzero(guarded)],
           "count": float(count), "vecnormalize_epsilon": eps, "obs_low": low, "obs_high": high}
    if new.any():
        out["refolded"] = (f"entries {[int(i) for i in np.flatnonzero(new)]} re-scaled from "
                           f"the fold's std to 1 (python -m agents.common.fold --refold)")
    save_clipped(model, pol.path, out)
    cfg["normalization_folded"] = out
    (model_dir / CONFIG_FILE).write_text(yaml.safe_dump(cfg, sort_keys=False))
    return out


def fold_run(run: Path, out: Path) -> Path:
    """Fold a saved run's ``vecnormalize.pkl`` into its ``model.zip`` (guarded, with the clip
    box inside the saved model: module docstring); ``out`` gets the folded model and the
    run's other files, its ``config.yml`` recording ``normalize: false`` and the clip box
    ``normalization_folded``."""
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
    record = folded_record(norm)
    out.mkdir(parents=True, exist_ok=True)
    save_clipped(model, out / "model.zip", record)
    src = pol.path.parent
    for f in src.iterdir():
        if f.name not in ("model.zip", "vecnormalize.pkl", "config.yml") and f.is_file():
            shutil.copy2(f, out / f.name)
    cfg = dict(pol.config)
    cfg["normalize"] = False
    cfg["normalization_folded"] = record
    (out / "config.yml").write_text(yaml.safe_dump(cfg, sort_keys=False))
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m agents.common.fold",
                                 description=__doc__.splitlines()[0])
    ap.add_argument("run", type=Path, nargs="?",
                    help="run directory with model.zip and vecnormalize.pkl")
    ap.add_argument("--out", type=Path, help="directory for the folded model")
    ap.add_argument("--refold", type=Path, metavar="MODEL_DIR",
                    help="repair a folded model directory in place (its normalization_folded "
                         "record: the guard of constant entries, the clip box inside the model)")
    ap.add_argument("--count", type=float, default=None,
                    help="with --refold: the statistics' sample count, when neither the record "
                         "nor the config's selected_at_timesteps gives it")
    args = parse_once(ap, argv)
    if (args.refold is None) == (args.run is None):
        ap.error("give either RUN --out DIR or --refold MODEL_DIR")
    if args.run is not None and args.out is None:
        ap.error("RUN needs --out DIR")
    try:
        if args.refold is not None:
            rec = refold(args.refold, count=args.count)
            print(f"{args.refold}: guarded {rec['guarded']}; clip box inside the model")
        else:
            print(fold_run(args.run, args.out))
    except (ValueError, FileNotFoundError) as exc:
        print(f"fold: error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

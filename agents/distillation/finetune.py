"""RL fine-tuning of a distilled actor: augmented random search on the optimality score.

The distilled agents (:mod:`agents.distillation.distill`) imitate the optimizer; this step improves them on
the metric itself. It is ARS (basic random search with the reward-std step scaling, Mania, Guy
& Recht 2018), made low-noise the way issue 18 asks:

- **Parameters.** Only the actor's output layer moves (PPO's ``action_net``, SAC's
  ``actor.mu``): ``2 × (width + 1)`` numbers. The features the distillation learned stay.
- **Common random numbers.** Each iteration draws one batch of ``batch`` training scenarios
  (the distillation's own draws, the same seed and horizon), and every perturbation
  ``w ± ν δ_k`` of that iteration is scored on that same batch.
- **Objective.** The optimality score of the batch: ``min(1, t*/t)`` per scenario, 0 for a
  tumble or no settling, where ``t*`` is the teacher's minimum time (the cached ``hold="none"``
  solve of the scenario start, as in the distillation's round 0). Deterministic rollouts, so
  the only noise is which scenarios are drawn.
- **Step.** ``w ← w + step / (directions · σ_R) · Σ_k (R⁺_k − R⁻_k) δ_k``, ``σ_R`` the standard
  deviation of the ``2 · directions`` returns.
- **Kept only if validation says so.** Every ``eval_every`` iterations the actor is scored on
  the validation suite; the best one, the distilled actor (iteration 0) included, is saved.

The result is still a plain SB3 model: the same network, pure (its output is the deflection),
acting on raw observations under ``PPO.load`` / ``SAC.load``.

``python -m agents.distillation.finetune agents/trained/sac --out runs/finetune/sac`` (settings:
``--config``, default ``agents/hyperparams/finetune.yml``, keyed by env id).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import shutil
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from agents.common.actor import output_layer
from agents.common.hyperparams import HYPERPARAMS_DIR
from agents.common.records import fmt, package_versions, portable_args, portable_path
from agents.distillation.teacher import (
    DistillConfig,
    Job,
    check_selection_suite,
    check_settings,
    settings_entry,
    solve_jobs,
    training_scenarios,
)
from gym_libration import defaults as D
from gym_libration.inputs import parse_once

DEFAULT_CONFIG = HYPERPARAMS_DIR / "finetune.yml"


@dataclass(frozen=True)
class FinetuneConfig:
    """Settings of :func:`finetune` (the ``agents/hyperparams/finetune.yml`` entry).

    :ivar iterations: ARS updates. :ivar directions: random directions per update (each
        scored at ``+ν`` and ``−ν``). :ivar batch: training scenarios per update.
    :ivar noise: ``ν``, the perturbation scale of the output layer's parameters.
    :ivar step: the ARS step size. :ivar eval_every: iterations between validation scores.
    :ivar seed: seed of the batches and directions.
    :ivar validation: suite or scenario file for selection. :ivar validation_bounds: its
        bounds file (``None``: the suite's shipped bounds).
    """

    iterations: int = 60
    directions: int = 8
    batch: int = 128
    noise: float = 0.005
    step: float = 0.003
    eval_every: int = 5
    seed: int = 7
    validation: str = "validation"
    validation_bounds: str | None = None

    def __post_init__(self) -> None:
        check_settings(self, "finetune config", whole=("iterations", "directions", "batch",
                                                       "eval_every"), positive=("noise", "step"))
        if isinstance(self.seed, bool) or not isinstance(self.seed, int):
            raise ValueError(f"finetune config: seed={self.seed!r} must be a whole number")
        check_selection_suite(self.validation, "finetune config: validation")

    @classmethod
    def from_yaml(cls, path: str | Path, env_id: str = "Libration-v0",
                  **overrides: Any) -> FinetuneConfig:
        """The entry ``env_id`` of a YAML file, with ``overrides`` (None values ignored)."""
        return cls(**settings_entry(cls, path, env_id, overrides))


def get_flat(layer: Any) -> np.ndarray:
    """The layer's weights then bias, as one float64 vector."""
    return np.concatenate([layer.weight.detach().numpy().ravel(),
                           layer.bias.detach().numpy().ravel()]).astype(np.float64)


def set_flat(layer: Any, w: np.ndarray) -> None:
    """Inverse of :func:`get_flat` (in place)."""
    import torch

    n = layer.weight.numel()
    with torch.no_grad():
        layer.weight.copy_(torch.as_tensor(w[:n].reshape(layer.weight.shape),
                                           dtype=layer.weight.dtype))
        layer.bias.copy_(torch.as_tensor(w[n:], dtype=layer.bias.dtype))


def actor_features(model: Any, obs: np.ndarray) -> np.ndarray:
    """The actor's last hidden activations for raw observations (N, 18): what
    :func:`agents.common.actor.output_layer` reads (SAC: ``actor.latent_pi``; PPO: the policy MLP)."""
    import torch

    pol = model.policy
    with torch.no_grad():
        x = torch.as_tensor(np.asarray(obs, dtype=np.float32))
        if hasattr(pol, "actor"):
            h = pol.actor.latent_pi(pol.actor.features_extractor(x))
        else:
            h = pol.mlp_extractor.forward_actor(pol.pi_features_extractor(x))
    return h.numpy().astype(np.float64)


def perturbed_actions(model: Any, obs: np.ndarray, params: np.ndarray) -> np.ndarray:
    """Deterministic actions of ``len(params)`` variants of ``model`` that differ in the
    output layer only: row block ``g`` of ``obs`` (G·B, 18) is acted on by variant ``g``
    (flat parameters ``params[g]``, :func:`get_flat`'s layout); SAC squashes by tanh, PPO clips
    to the action box, as ``predict(deterministic=True)`` does."""
    h = actor_features(model, obs)
    g, width = len(params), h.shape[1]
    h = h.reshape(g, -1, width)
    W = params[:, :2 * width].reshape(g, 2, width)
    b = params[:, 2 * width:]
    out = np.einsum("gbh,gah->gba", h, W) + b[:, None, :]
    act = np.tanh(out) if hasattr(model.policy, "actor") else np.clip(out, -1.0, 1.0)
    return act.reshape(-1, 2)


def perturbation_scores(model: Any, scenarios: list[Any], times: dict[str, float],
                        params: np.ndarray) -> np.ndarray:
    """The optimality score on ``scenarios`` (against their teacher ``times``) of each variant
    ``params[g]`` of the output layer: one batched rollout of ``G × B`` members, every variant
    on the same scenarios (common random numbers)."""
    from gym_libration.benchmark.evaluation import evaluate
    from gym_libration.suites.bounds import optimality_score

    reps = [dataclasses.replace(s, name=f"{s.name}~{g}") for g in range(len(params))
            for s in scenarios]
    bounds = {r.name: times[s.name] for r, s in zip(reps, scenarios * len(params))}
    rows = evaluate(lambda obs: perturbed_actions(model, obs, params), reps,
                    bounds=bounds)["scenarios"]
    b = len(scenarios)
    return np.array([optimality_score([r["damping_time_orbits"] for r in rows[g * b:(g + 1) * b]],
                                      [r["bound_orbits"] for r in rows[g * b:(g + 1) * b]],
                                      [r["tumbled"] for r in rows[g * b:(g + 1) * b]]) or 0.0
                     for g in range(len(params))])


def teacher_times(model_dir: Path, workers: int = 1, progress: bool = False
                  ) -> tuple[list[Any], dict[str, float]]:
    """The distillation's training scenarios (from ``config.yml``'s ``training`` entry) that
    the optimizer solved, and their minimum times [orbits] (``hold="none"`` solves of the
    starts; cached, solved here where missing)."""
    import yaml

    config = yaml.safe_load((model_dir / "config.yml").read_text()) or {}
    training = config.get("training") or {}
    if "n_scenarios" not in training:
        raise ValueError(f"{model_dir}/config.yml: no distillation settings under 'training' "
                         f"(fine-tuning starts from an agents.distillation.distill model)")
    fields = {f.name for f in dataclasses.fields(DistillConfig)}
    cfg = DistillConfig(**{k: tuple(v) if k == "hidden" else v
                           for k, v in training.items() if k in fields})
    scs = training_scenarios(cfg)
    results = solve_jobs([Job(i, 0, s) for i, s in enumerate(scs)], workers, "process", progress)
    per_orbit = int(round(360.0 / D.STEP_DEG))
    keep = [(s, r) for s, r in zip(scs, results) if r is not None]
    return [s for s, _ in keep], {s.name: r.entry_step / per_orbit for s, r in keep}


def finetune(model_dir: Path, out: Path, cfg: FinetuneConfig, workers: int = 1,
             progress: bool = True, log: Any = print, args: dict[str, Any] | None = None
             ) -> dict[str, Any]:
    """The procedure of the module docstring on the SB3 model in ``model_dir`` (an
    :mod:`agents.distillation.distill` output); writes ``out/model.zip`` (the selected actor), its
    ``config.yml``, ``args.yml``, ``versions.yml``, ``evaluation.json`` and ``finetune.json``
    (every iteration's batch return, every validation score)."""
    import torch
    import yaml
    from stable_baselines3 import PPO, SAC

    from gym_libration.benchmark.evaluation import evaluate
    from gym_libration.benchmark.policies import SB3Policy
    from gym_libration.suites.bounds import read_bounds
    from gym_libration.suites.scenarios import load_scenarios

    torch.set_num_threads(1)
    t0 = time.perf_counter()
    model_dir = Path(model_dir)
    algo = (yaml.safe_load((model_dir / "config.yml").read_text()) or {}).get("algo")
    if algo not in ("ppo", "sac"):
        raise ValueError(f"{model_dir}/config.yml: algo={algo!r} must be 'ppo' or 'sac'")
    model = {"ppo": PPO, "sac": SAC}[algo].load(model_dir / "model.zip", device="cpu")
    train, times = teacher_times(model_dir, workers, progress)
    layer = output_layer(model)
    w = get_flat(layer)
    rng = np.random.default_rng(cfg.seed)
    val = load_scenarios(cfg.validation)
    val_bounds = read_bounds(cfg.validation_bounds, val) if cfg.validation_bounds else None

    def validate(it: int) -> dict[str, Any]:
        set_flat(layer, w)
        s = evaluate(SB3Policy.live(model), val, bounds=val_bounds)["summary"]
        log(f"  iteration {it}: validation score {fmt(s['optimality_score'])}, median "
            f"{s['median_damping_time_orbits']}, tumbles {s['tumbles']}")
        return {"iteration": it, "validation": s}

    history: list[dict[str, Any]] = []
    checks = [validate(0)]
    best = (checks[0]["validation"]["optimality_score"] or 0.0, w.copy(), checks[0])
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=cfg.iterations, desc="ars", unit="it")
    for it in range(1, cfg.iterations + 1):
        scs = [train[i] for i in rng.choice(len(train), min(cfg.batch, len(train)),
                                             replace=False)]
        deltas = rng.standard_normal((cfg.directions, w.size))
        r = perturbation_scores(model, scs, times, np.concatenate(
            [w + cfg.noise * deltas, w - cfg.noise * deltas])).reshape(2, -1).T
        sigma = float(r.std())
        if sigma > 0:
            w = w + cfg.step / (cfg.directions * sigma) * ((r[:, 0] - r[:, 1]) @ deltas)
        history.append({"iteration": it, "batch_return_mean": float(r.mean()),
                        "batch_return_std": sigma})
        if bar is not None:
            bar.update(1)
            bar.set_postfix(batch=f"{r.mean():.3f}")
        if it % cfg.eval_every == 0 or it == cfg.iterations:
            checks.append(validate(it))
            score = checks[-1]["validation"]["optimality_score"] or 0.0
            if score > best[0]:
                best = (score, w.copy(), checks[-1])
        out.mkdir(parents=True, exist_ok=True)
        (out / "finetune.json").write_text(json.dumps(  # progress so far
            {"config": dataclasses.asdict(cfg), "history": history, "validation": checks},
            indent=1))
    if bar is not None:
        bar.close()
    set_flat(layer, best[1])
    sel = best[2]
    record = {"config": dataclasses.asdict(cfg), "source": portable_path(model_dir),
              "teacher_scenarios": len(train), "history": history, "validation": checks,
              "selected_iteration": sel["iteration"], "wall_s": round(time.perf_counter() - t0, 1)}
    out.mkdir(parents=True, exist_ok=True)
    model.save(out / "model.zip")
    config = yaml.safe_load((model_dir / "config.yml").read_text())
    config["training"]["method"] = (f"{config['training']['method']}, then ARS fine-tuning of "
                                    f"the output layer on the optimality score "
                                    f"(agents.distillation.finetune)")
    config["finetune"] = {**dataclasses.asdict(cfg), "selected_iteration": sel["iteration"]}
    config["selection"] = ("highest optimality score on the validation suite over the "
                           "distillation rounds, then over the fine-tuning iterations")
    (out / "config.yml").write_text(yaml.safe_dump(config, sort_keys=False))
    (out / "args.yml").write_text(yaml.safe_dump(args or {}, sort_keys=False))
    (out / "versions.yml").write_text(yaml.safe_dump(package_versions(), sort_keys=False))
    prior = model_dir / "evaluation.json"
    evaluation = json.loads(prior.read_text()) if prior.is_file() else {}
    evaluation.update({"validation": sel["validation"], "finetune_iteration": sel["iteration"],
                       "distilled_validation": checks[0]["validation"]})
    (out / "evaluation.json").write_text(json.dumps(evaluation, indent=1))
    (out / "finetune.json").write_text(json.dumps(record, indent=1))
    if model_dir.resolve() != out.resolve() and (model_dir / "distill.json").is_file():
        shutil.copy(model_dir / "distill.json", out / "distill.json")
    log(f"selected iteration {sel['iteration']}: validation score "
        f"{fmt(sel['validation']['optimality_score'])} (distilled: "
        f"{fmt(checks[0]['validation']['optimality_score'])}); {record['wall_s']} s")
    return record


def history_table(records: dict[str, dict[str, Any]]) -> str:
    """The Markdown table of ``finetune.json`` records by algorithm name: per validation
    check the score / median / tumbles of each (the selected iterate in bold;
    docs/RESULTS.md)."""
    names = list(records)
    its = sorted({c["iteration"] for r in records.values() for c in r["validation"]})
    head = ["iteration"] + [f"{n.upper()} validation" for n in names]
    rows = ["| " + " | ".join(head) + " |", "|---" * len(head) + "|"]
    for it in its:
        cells = [str(it)]
        for n in names:
            c = next((c for c in records[n]["validation"] if c["iteration"] == it), None)
            if c is None:
                cells.append("")
                continue
            v = c["validation"]
            mark = "**" if records[n].get("selected_iteration") == it else ""
            cells.append(f"{mark}{fmt(v['optimality_score'])}{mark} / "
                         f"{fmt(v['median_damping_time_orbits'])} / {v['tumbles']}")
        rows.append("| " + " | ".join(cells) + " |")
    return "\n".join(rows)


def seeds_table(records: dict[str, list[dict[str, Any]]], updates: int) -> str:
    """The Markdown table of ``finetune.json`` records of other ARS seeds, by algorithm name:
    each seed's best validation score within its first ``updates`` updates (one budget for
    all), and their mean ± std (docs/RESULTS.md)."""
    rows = [f"| algorithm | ARS seeds | best validation score in the first {updates} updates, "
            f"per seed | mean ± std |", "|---|---|---|---|"]
    for name, recs in records.items():
        best = [max(c["validation"]["optimality_score"] for c in r["validation"]
                    if c["iteration"] <= updates) for r in recs]
        rows.append(f"| {name.upper()} | {', '.join(str(r['config']['seed']) for r in recs)} | "
                    f"{', '.join(f'{b:.3f}' for b in best)} | "
                    f"{np.mean(best):.3f} ± {np.std(best):.3f} |")
    return "\n".join(rows)


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="python -m agents.distillation.finetune", description=(
        "ARS fine-tuning (common random numbers) of a distilled agent's output layer on the "
        "optimality score; the best validation iterate, the distilled one included, is saved."))
    ap.add_argument("model", type=Path, help="an agents.distillation.distill model folder (model.zip, "
                                             "config.yml), e.g. agents/trained/sac")
    ap.add_argument("--out", type=Path, required=True, help="output folder")
    ap.add_argument("--config", type=Path, default=DEFAULT_CONFIG, help="finetune YAML")
    ap.add_argument("--env", default="Libration-v0", help="entry of the YAML")
    ap.add_argument("--iterations", type=int, default=None, help="ARS updates (YAML default)")
    ap.add_argument("--batch", type=int, default=None, help="scenarios per update")
    ap.add_argument("--seed", type=int, default=None, help="seed of batches and directions")
    ap.add_argument("--validation", default=None, help="selection suite or scenario file")
    ap.add_argument("--validation-bounds", default=None, help="its bounds file")
    ap.add_argument("--workers", type=int, default=1,
                    help="processes for teacher solves missing from the cache")
    ap.add_argument("--no-progress", action="store_true", help="no progress bar")
    return ap


def main(argv: list[str] | None = None) -> int:
    args = parse_once(build_parser(), argv)
    try:
        cfg = FinetuneConfig.from_yaml(args.config, args.env, iterations=args.iterations,
                                       batch=args.batch, seed=args.seed,
                                       validation=args.validation,
                                       validation_bounds=args.validation_bounds)
        for f in ("model.zip", "config.yml"):
            if not (args.model / f).is_file():
                raise ValueError(f"model: {str(args.model)!r} has no {f} (an agents.distillation.distill "
                                 f"output folder has both)")
        if args.workers < 1:
            raise ValueError(f"--workers={args.workers} must be >= 1")
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    finetune(args.model, args.out, cfg, workers=args.workers, progress=not args.no_progress,
             args=portable_args(vars(args)))
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Distil the minimum-time optimizer into pure PPO and SAC policies (DAgger on optimizer labels).

The teacher is :mod:`gym_libration.benchmark.optimal` (guided policy search in its simplest
form, Levine & Koltun 2013; DAgger, Ross, Gordon & Bagnell 2011):

1. **Scenarios.** ``n_scenarios`` draws of :func:`~gym_libration.suites.scenarios.sample_scenario`
   (the benchmark distribution) from ``seed``, disjoint from the shipped suites' seeds
   (``scripts/make_suites.py``), with a horizon of ``horizon`` orbits.
2. **Teacher solves.** Every scenario start (round 0), and in round ``r > 0`` ``states_per_scenario``
   states the current learner visits in its first ``visit_orbits`` orbits, is solved by
   :func:`~gym_libration.benchmark.optimal.solve_scenario` with ``hold="none"`` (the reference is
   the forced periodic libration the env's observation tracks: one target for every label), in
   parallel and cached on disk through the ``libration bounds`` machinery
   (:func:`gym_libration.benchmark.solves.compute`, processes or Ray), so an interrupted run resumes.
3. **Labels.** Each solve is replayed in the vector env from the scenario start: the learner's
   own actions up to the visited state (so the observation's last-orbit entries are those the
   learner saw), then the optimizer's deflections up to its band entry, then a tracking PD
   (``teacher_hold``: one consistent holding law after entry; the YAML names the gains tuned
   in 0.3.0, so that re-tuning the baselines leaves the labels as they were). The
   (observation, executed action) pairs of the ``label_orbits`` orbits after the visited state
   are the data; each is weighted by the flap authority ``τ_max(θ)/τ_max,p`` (observation
   entry 6): near apogee the flaps cannot act, and the optimizer's deflections there are
   arbitrary.
4. **Fit.** The actor of an SB3 PPO model (Gaussian mean) and of an SB3 SAC model (squashed
   mean), a ``hidden`` tanh MLP, is fitted by weighted mean-squared error on standardised
   observations; the standardisation is then folded into the first layer
   (:func:`agents.common.fold.fold_normalization`), so the saved model acts on raw observations
   under plain ``PPO.load`` / ``SAC.load`` with no ``vecnormalize.pkl``.
5. **Selection.** After every round both models are scored on the validation suite (optimality
   score against its shipped bounds); the best round of each algorithm is kept.

The evaluated action is the network's output alone: no classical law at run time.

``python -m agents.distillation.distill --out runs/distill --workers 2`` (settings: ``--config``,
default ``agents/hyperparams/distill.yml``, keyed by env id).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from agents.common.records import fmt, package_versions, portable_args
from agents.distillation.teacher import (
    ALGOS,
    DEFAULT_CONFIG,
    DistillConfig,
    Job,
    solve_jobs,
    training_scenarios,
)
from gym_libration import defaults as D
from gym_libration import observation as ob
from gym_libration.envs.version import ENV_VERSION
from gym_libration.inputs import parse_once
from gym_libration.suites.scenarios import Scenario

# --------------------------------------------------------------------------------------------
# Rollouts: the learner, and the teacher's replays (one vector-env member per job)
# --------------------------------------------------------------------------------------------

@dataclass
class Play:
    """A batched rollout sampled per control interval: ``obs`` (N, T, 18), ``actions``
    (N, T, 2) executed, ``states`` (N, T, 4) and ``theta`` (N, T) before each step, ``alive``
    (N, T) not yet tumbled."""

    obs: np.ndarray
    actions: np.ndarray
    states: np.ndarray
    theta: np.ndarray
    alive: np.ndarray


def play(scenarios: list[Scenario], policy: Any, steps: int,
         open_loop: np.ndarray | None = None) -> Play:
    """Run ``policy`` (``predict``) on ``scenarios`` for ``steps`` intervals; where
    ``open_loop`` (N, steps, 2) is finite its deflections are applied instead."""
    from gym_libration.envs.vector import LibrationVectorEnv

    n = len(scenarios)
    env = LibrationVectorEnv(n, max_episode_steps=steps + 1, params=[s.params() for s in scenarios])
    obs, _ = env.reset(seed=0, options={"theta0": [s.theta0 for s in scenarios],
                                        "state": [s.initial_state() for s in scenarios]})
    out = Play(obs=np.zeros((n, steps, ob.OBS_DIM), np.float32),
               actions=np.zeros((n, steps, 2), np.float32), states=np.zeros((n, steps, 4)),
               theta=np.zeros((n, steps)), alive=np.zeros((n, steps), bool))
    live = np.ones(n, bool)
    for t in range(steps):
        a = np.asarray(policy.predict(obs, deterministic=True)[0], np.float32).reshape(n, 2)
        if open_loop is not None:
            given = np.isfinite(open_loop[:, t, 0])
            a[given] = open_loop[given, t]
        a = np.clip(a, -1.0, 1.0)
        out.obs[:, t], out.actions[:, t], out.alive[:, t] = obs, a, live
        out.states[:, t], out.theta[:, t] = env.states, env.theta
        obs, _, term, _, _ = env.step(a.astype(np.float64))
        live &= ~term
    env.close()
    return out


def visited_jobs(scs: list[Scenario], learner: Play, cfg: DistillConfig, rnd: int,
                 rng: np.random.Generator) -> list[Job]:
    """``states_per_scenario`` states of each learner rollout in its first ``visit_orbits``
    orbits (alive, rates within the scenario files' ±10), as solve jobs."""
    per_orbit = int(round(360.0 / D.STEP_DEG))
    hi = max(2, int(cfg.visit_orbits * per_orbit))
    jobs = []
    for i, sc in enumerate(scs):
        ok = np.flatnonzero(learner.alive[i, 1:hi]) + 1
        x = learner.states[i]
        ok = ok[(np.abs(x[ok, 1]) <= 10) & (np.abs(x[ok, 3]) <= 10)
                & (np.abs(x[ok, 0]) < 0.5 * math.pi - 0.1) & (np.abs(x[ok, 2]) < 0.5 * math.pi - 0.1)]
        for k in np.sort(rng.choice(ok, size=min(len(ok), cfg.states_per_scenario), replace=False)):
            s = x[k]
            start = dataclasses.replace(sc, name=f"{sc.name}-r{rnd}-k{k}",
                                        theta0=float(np.mod(learner.theta[i, k], 2 * math.pi)),
                                        psi0=float(s[0]), dpsi0=float(s[1]), phi0=float(s[2]),
                                        dphi0=float(s[3]))
            jobs.append(Job(i, int(k), start))
    return jobs


def label(scs: list[Scenario], jobs: list[Job], results: list[Any], prefix: Play | None,
          cfg: DistillConfig) -> dict[str, np.ndarray]:
    """Replay every solved job (learner prefix, optimizer to band entry, holding law) and
    return the labelled pairs ``{"obs", "actions", "weights", "job"}`` of its ``label_orbits``
    orbits after the solved state (see the module docstring)."""
    from gym_libration.benchmark.policies import make_policy

    per_orbit = int(round(360.0 / D.STEP_DEG))
    window = int(round(cfg.label_orbits * per_orbit))
    keep = [(j, r) for j, r in zip(jobs, results) if r is not None]
    if not keep:
        raise ValueError("no teacher solve succeeded: nothing to label")
    steps = max(j.k for j, _ in keep) + window
    n = len(keep)
    U = np.full((n, steps, 2), np.nan, np.float32)
    for m, (j, r) in enumerate(keep):
        if j.k > 0:
            U[m, :j.k] = prefix.actions[j.index, :j.k]
        s = min(int(r.entry_step), len(r.deflections), steps - j.k)
        U[m, j.k:j.k + s] = r.deflections[:s]
    rep = play([scs[j.index] for j, _ in keep], make_policy(cfg.teacher_hold), steps, U)
    X, Y, W, J = [], [], [], []
    for m, (j, _) in enumerate(keep):
        sl = slice(j.k, j.k + window)
        a = rep.alive[m, sl]
        X.append(rep.obs[m, sl][a])
        Y.append(rep.actions[m, sl][a])
        W.append(rep.obs[m, sl, ob.TAU_RATIO][a])
        J.append(np.full(int(a.sum()), m))
    return {"obs": np.concatenate(X), "actions": np.concatenate(Y),
            "weights": np.concatenate(W).astype(np.float32), "job": np.concatenate(J)}


# --------------------------------------------------------------------------------------------
# Fitting the SB3 actors
# --------------------------------------------------------------------------------------------

def new_model(algo: str, hidden: tuple[int, ...], seed: int) -> Any:
    """An untrained SB3 PPO or SAC model for ``Libration-v0`` with a tanh MLP of ``hidden``."""
    import gymnasium as gym
    import torch.nn as nn
    from stable_baselines3 import PPO, SAC
    from stable_baselines3.common.vec_env import DummyVecEnv

    import gym_libration  # noqa: F401 (registers the ids)

    venv = DummyVecEnv([lambda: gym.make("Libration-v0")])
    if algo == "ppo":
        return PPO("MlpPolicy", venv, seed=seed, device="cpu", gamma=0.995,
                   policy_kwargs=dict(activation_fn=nn.Tanh, log_std_init=-2.0,
                                      net_arch=dict(pi=list(hidden), vf=list(hidden))))
    if algo == "sac":
        return SAC("MlpPolicy", venv, seed=seed, device="cpu", gamma=0.995, buffer_size=1,
                   policy_kwargs=dict(activation_fn=nn.Tanh, net_arch=list(hidden)))
    raise ValueError(f"algo={algo!r} must be one of {list(ALGOS)}")


def fit(algo: str, data: dict[str, np.ndarray], cfg: DistillConfig, seed: int,
        log: Any = print) -> tuple[Any, float]:
    """A new ``algo`` model whose deterministic action fits ``data`` (weighted MSE on
    standardised observations, the standardisation folded into the first layers after).

    :returns: the model (acting on raw observations) and the last epoch's weighted MSE.
    """
    import torch

    from agents.common.actor import policy_parameters
    from agents.common.fold import fold_normalization

    torch.manual_seed(seed)
    model = new_model(algo, cfg.hidden, seed)
    X = data["obs"].astype(np.float64)
    mean = X.mean(axis=0)
    std = X.std(axis=0)
    std = np.where(std > 1e-6, std, 1.0)  # constant entries (e.g. tau_max): only centred
    Xn = torch.as_tensor(((X - mean) / std).astype(np.float32))
    Y = torch.as_tensor(data["actions"])
    w = torch.as_tensor(data["weights"] / data["weights"].mean())
    params = policy_parameters(model)
    opt = torch.optim.Adam(params, lr=cfg.learning_rate)
    n_batches = math.ceil(len(Xn) / cfg.batch_size)
    sched = torch.optim.lr_scheduler.CosineAnnealingLR(opt, cfg.epochs * n_batches,
                                                       eta_min=0.05 * cfg.learning_rate)
    gen = torch.Generator().manual_seed(seed)
    for epoch in range(cfg.epochs):
        perm = torch.randperm(len(Xn), generator=gen)
        total = 0.0
        for b in range(n_batches):
            idx = perm[b * cfg.batch_size:(b + 1) * cfg.batch_size]
            pred = model.policy._predict(Xn[idx], deterministic=True)
            loss = torch.mean(w[idx, None] * (pred - Y[idx]) ** 2)
            opt.zero_grad()
            loss.backward()
            opt.step()
            sched.step()
            total += float(loss.detach()) * len(idx)
        if epoch == cfg.epochs - 1 or epoch % 10 == 0:
            log(f"  fit {algo} epoch {epoch}: weighted mse {total / len(Xn):.4g}")
    fold_normalization(model, mean, std)
    return model, total / len(Xn)


# --------------------------------------------------------------------------------------------
# Scoring and the run
# --------------------------------------------------------------------------------------------

def save_model(model: Any, algo: str, out: Path, cfg: DistillConfig, record: dict[str, Any],
               args: dict[str, Any] | None = None) -> None:
    """``out/model.zip`` with ``config.yml`` (no normalisation: folded into the network),
    ``args.yml`` (the command line), ``versions.yml`` and ``evaluation.json`` beside it."""
    import yaml


    out.mkdir(parents=True, exist_ok=True)
    model.save(out / "model.zip")
    config = {"algo": algo, "env_id": "Libration-v0", "env_version": ENV_VERSION, "seed": cfg.seed,
              "normalize": False, "pure": True, "residual": None,
              "observation": {"dim": ob.OBS_DIM, "names": list(ob.NAMES)},
              "training": {"method": "DAgger distillation of the minimum-time optimizer "
                                     "(agents.distillation.distill)", **_plain(dataclasses.asdict(cfg))},
              "selection": "highest optimality score on the validation suite over the rounds"}
    (out / "config.yml").write_text(yaml.safe_dump(config, sort_keys=False))
    (out / "args.yml").write_text(yaml.safe_dump(_plain(args or {}), sort_keys=False))
    (out / "versions.yml").write_text(yaml.safe_dump(package_versions(), sort_keys=False))
    (out / "evaluation.json").write_text(json.dumps(record, indent=1))


def _plain(d: dict[str, Any]) -> dict[str, Any]:
    return {k: list(v) if isinstance(v, tuple) else v for k, v in d.items()}


def resume_settings(cfg: DistillConfig) -> dict[str, Any]:
    """The settings a saved fit depends on: every field of ``cfg`` but ``rounds`` (a rerun with
    more rounds resumes and adds the further rounds), as JSON writes them."""
    return json.loads(json.dumps({k: v for k, v in _plain(dataclasses.asdict(cfg)).items()
                                  if k != "rounds"}))


def _differences(recorded: dict[str, Any], now: dict[str, Any]) -> list[str]:
    return [f"{k}={recorded.get(k, '(not recorded)')!r} (now {now[k]!r})" for k in now
            if recorded.get(k, object()) != now[k]]


def check_resume(out: Path, cfg: DistillConfig) -> None:
    """Refuse to resume into ``out`` when its ``distill.json`` records other settings than
    ``cfg``'s (:func:`resume_settings`): the fits there would be reused, and the result would
    not be the run from scratch that a rerun promises. ValueError naming each setting."""
    rec_file = out / "distill.json"
    if not rec_file.is_file():
        return
    recorded = {k: v for k, v in json.loads(rec_file.read_text()).get("config", {}).items()
                if k != "rounds"}
    diff = _differences(recorded, resume_settings(cfg))
    if diff:
        raise ValueError(f"{out} holds a run with other settings: {', '.join(diff)}; resuming "
                         f"would reuse its fits, so it is refused: give another --out, or "
                         f"delete {out / 'rounds'} to refit")


def _fitted(algo: str, data: dict[str, np.ndarray], cfg: DistillConfig, seed: int, saved: Path,
            log: Any) -> tuple[Any, float]:
    """:func:`fit`, or the model a previous run saved in ``saved`` (a resumed run), which must
    record the same settings (:func:`resume_settings`; ValueError otherwise)."""
    from stable_baselines3 import PPO, SAC

    if (saved / "model.zip").is_file():
        fit_rec = (json.loads((saved / "fit.json").read_text())
                   if (saved / "fit.json").is_file() else {})
        diff = _differences(fit_rec.get("settings", {}), resume_settings(cfg))
        if fit_rec.get("seed") != seed:
            diff.append(f"network seed={fit_rec.get('seed')!r} (now {seed!r})")
        if diff:
            raise ValueError(f"{saved}: the saved fit was made with other settings "
                             f"({', '.join(diff)}); refused rather than reused: give another "
                             f"--out, or delete {saved} to refit")
        log(f"  {algo}: model read from {saved}")
        return ({"ppo": PPO, "sac": SAC}[algo].load(saved / "model.zip", device="cpu"),
                json.loads((saved / "fit.json").read_text())["fit_mse"])
    model, mse = fit(algo, data, cfg, seed, log)
    saved.mkdir(parents=True, exist_ok=True)
    model.save(saved / "model.zip")
    (saved / "fit.json").write_text(json.dumps({"fit_mse": mse, "seed": seed,
                                                "settings": resume_settings(cfg)}))
    return model, mse


def distill(cfg: DistillConfig, out: Path, workers: int = 1, backend: str = "process",
            algos: tuple[str, ...] = ALGOS, progress: bool = True, log: Any = print,
            args: dict[str, Any] | None = None, fit_seeds: int = 1) -> dict[str, Any]:
    """The whole procedure of the module docstring; writes ``out/{algo}/`` (the best round of
    each algorithm), ``out/distill.json`` (the record of every round) and every round's fitted
    models (``out/rounds/r{R}/{algo}``).

    Rerunning with the same ``out`` resumes: the solves come from the cache and the fitted
    rounds from ``out/rounds``, so only what is missing is computed (with more ``rounds``, the
    further rounds), and the result is the one a run from scratch gives. With ``fit_seeds``
    > 1 the selected round's data is fitted again with other network seeds, and the spread of
    their validation scores is recorded (``fit_seeds`` in ``distill.json``); the shipped model
    stays the first seed's."""
    import torch

    from gym_libration.benchmark.evaluation import evaluate
    from gym_libration.benchmark.policies import SB3Policy
    from gym_libration.suites.bounds import read_bounds
    from gym_libration.suites.scenarios import load_scenarios

    torch.set_num_threads(1)
    t0 = time.perf_counter()
    check_resume(out, cfg)  # before any work: a rerun with other settings is refused
    out.mkdir(parents=True, exist_ok=True)
    scs = training_scenarios(cfg)
    val = load_scenarios(cfg.validation)
    val_bounds = (read_bounds(cfg.validation_bounds, val) if cfg.validation_bounds else None)
    rng = np.random.default_rng(cfg.seed)
    steps = cfg.horizon * int(round(360.0 / D.STEP_DEG))
    jobs = [Job(i, 0, sc) for i, sc in enumerate(scs)]
    data: dict[str, list[np.ndarray]] = {"obs": [], "actions": [], "weights": []}
    record: dict[str, Any] = {"config": _plain(dataclasses.asdict(cfg)), "rounds": []}
    best: dict[str, tuple[float, Any, dict]] = {}
    aggs: list[dict[str, np.ndarray]] = []  # the aggregated data after each round
    learner = prefix = None
    for rnd in range(cfg.rounds + 1):
        t_solve = time.perf_counter()
        results = solve_jobs(jobs, workers, backend, progress)
        solve_s = time.perf_counter() - t_solve
        new = label(scs, jobs, results, prefix, cfg)
        for k in data:
            data[k].append(new[k])
        agg = {k: np.concatenate(v) for k, v in data.items()}
        rec: dict[str, Any] = {"round": rnd, "jobs": len(jobs),
                               "solved": sum(r is not None for r in results),
                               "solve_wall_s": round(solve_s, 1), "pairs": int(len(agg["obs"]))}
        log(f"round {rnd}: {rec}")
        aggs.append(agg)
        for algo in algos:
            model, mse = _fitted(algo, agg, cfg, cfg.seed + rnd, out / "rounds" / f"r{rnd}" / algo,
                                 log)
            s = evaluate(SB3Policy.live(model), val, bounds=val_bounds)["summary"]
            rec[algo] = {"fit_mse": mse, "validation": s}
            log(f"  {algo}: validation score {fmt(s['optimality_score'])}, median "
                f"{s['median_damping_time_orbits']}, tumbles {s['tumbles']}")
            if algo not in best or (s["optimality_score"] or 0) > best[algo][0]:
                best[algo] = (s["optimality_score"] or 0, model, {"round": rnd, "validation": s})
        record["rounds"].append(rec)
        (out / "distill.json").write_text(json.dumps(record, indent=1))
        if rnd == cfg.rounds:
            break
        learner = best[algos[0]][1]  # DAgger visits the states of the best learner so far
        prefix = play(scs, SB3Policy.live(learner), steps)
        jobs = visited_jobs(scs, prefix, cfg, rnd + 1, rng)
    for algo, (_, model, sel) in best.items():
        r = sel["round"]
        scores = [sel["validation"]["optimality_score"]]
        for k in range(1, fit_seeds):  # the selected round's data, other network seeds
            m, _ = _fitted(algo, aggs[r], cfg, cfg.seed + r + 1000 * k,
                           out / "rounds" / f"r{r}" / f"{algo}-seed{k}", log)
            scores.append(evaluate(SB3Policy.live(m), val, bounds=val_bounds)["summary"]
                          ["optimality_score"])
        sel["fit_seeds"] = {"validation_scores": scores, "mean": float(np.mean(scores)),
                            "std": float(np.std(scores))}
        record.setdefault("fit_seeds", {})[algo] = sel["fit_seeds"]
        log(f"  {algo}: round {r} over {fit_seeds} network seeds: validation score "
            f"{np.mean(scores):.3f} +- {np.std(scores):.3f}")
        save_model(model, algo, out / algo, cfg, sel, args)
    record["wall_s"] = round(time.perf_counter() - t0, 1)
    record["selected"] = {a: b[2]["round"] for a, b in best.items()}
    (out / "distill.json").write_text(json.dumps(record, indent=1))
    return record


def rounds_table(record: dict[str, Any]) -> str:
    """The Markdown table of a ``distill.json`` record: per round the solves, the labelled
    pairs and each algorithm's validation score / median / tumbles (docs/RESULTS.md)."""
    algos = [a for a in ALGOS if a in record["rounds"][0]]
    head = ["round", "teacher solves (solved)", "pairs"] + [f"{a.upper()} validation" for a in algos]
    rows = ["| " + " | ".join(head) + " |", "|---" * len(head) + "|"]
    for r in record["rounds"]:
        cells = [str(r["round"]), f"{r['jobs']} ({r['solved']})", f"{r['pairs']:,}"]
        for a in algos:
            v = r[a]["validation"]
            mark = "**" if record.get("selected", {}).get(a) == r["round"] else ""
            cells.append(f"{mark}{fmt(v['optimality_score'])}{mark} / "
                         f"{fmt(v['median_damping_time_orbits'])} / {v['tumbles']}")
        rows.append("| " + " | ".join(cells) + " |")
    return "\n".join(rows)


def seeds_table(record: dict[str, Any]) -> str:
    """The Markdown table of a ``distill.json`` record's network seeds (``--fit-seeds``): each
    algorithm's validation score per seed and their mean ± std (docs/RESULTS.md)."""
    rows = ["| algorithm | round | validation score per network seed | mean ± std |",
            "|---|---|---|---|"]
    for a, v in record.get("fit_seeds", {}).items():
        scores = ", ".join(fmt(x) for x in v["validation_scores"])
        rows.append(f"| {a.upper()} | {record['selected'][a]} | {scores} | "
                    f"{v['mean']:.3f} ± {v['std']:.3f} |")
    return "\n".join(rows)


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(
        prog="python -m agents.distillation.distill", description=__doc__.splitlines()[0],
        formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    ap.add_argument("--out", type=Path, required=True, help="run directory (models, distill.json)")
    ap.add_argument("--config", type=Path, default=DEFAULT_CONFIG, help="distill YAML")
    ap.add_argument("--env", default="Libration-v0", help="entry of the YAML")
    ap.add_argument("--rounds", type=int, default=None, help="DAgger rounds after round 0")
    ap.add_argument("--scenarios", type=int, default=None, dest="n_scenarios",
                    help="training scenarios drawn by sample_scenario")
    ap.add_argument("--seed", type=int, default=None, help="seed of draws and networks")
    ap.add_argument("--validation", default=None, help="selection suite or scenario file")
    ap.add_argument("--validation-bounds", default=None, help="bounds file of --validation")
    ap.add_argument("--workers", type=int, default=1, help="solver processes")
    ap.add_argument("--backend", choices=("process", "ray"), default="process")
    ap.add_argument("--algo", choices=ALGOS, action="append", help="default: both")
    ap.add_argument("--fit-seeds", type=int, default=1,
                    help="network seeds fitted on the selected round's data (spread recorded)")
    ap.add_argument("--no-progress", action="store_true")
    return ap


def main(argv: list[str] | None = None) -> int:
    args = parse_once(build_parser(), argv)
    try:
        cfg = DistillConfig.from_yaml(args.config, args.env, rounds=args.rounds,
                                      n_scenarios=args.n_scenarios, seed=args.seed,
                                      validation=args.validation,
                                      validation_bounds=args.validation_bounds)
        if args.fit_seeds < 1:
            raise ValueError(f"--fit-seeds {args.fit_seeds} must be at least 1")
    except (ValueError, TypeError, OSError) as exc:
        print(f"distill: error: {exc}", file=sys.stderr)
        return 2
    from gym_libration.envs.vector import passive_openmp_wait

    passive_openmp_wait()
    rec = distill(cfg, args.out, args.workers, args.backend,
                  tuple(args.algo) if args.algo else ALGOS, not args.no_progress,
                  args=portable_args(vars(args)),
                  fit_seeds=args.fit_seeds)
    print(json.dumps({"selected": rec["selected"], "wall_s": rec["wall_s"]}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

"""From-scratch agents trained by rl-baselines3-zoo: per-seed results on both suites, the
learning curves, mean ± std over seeds, and the model to ship.

Usage (from the repository root, after the README's ``python -m rl_zoo3.train`` commands)::

    python -m agents.zoo.ship logs/ppo/Libration-v0_1 logs/ppo/Libration-v0_2 \\
        logs/ppo/Libration-v0_3 --json docs/agents/scratch/ppo.json \\
        --ship agents/trained/scratch-ppo

Each run is rl_zoo3's layout: ``best_model.zip`` (the zoo's ``EvalCallback`` kept the model
with the highest mean eval return, which with ``--eval-env-kwargs score_suite:"'validation'"``
is the validation suite's optimality score, :mod:`gym_libration.suites.score`),
``evaluations.npz`` (that score at every evaluation: the learning curve), ``Libration-v0/``
(``config.yml``, ``args.yml``, ``vecnormalize.pkl``) and the monitor files (the wall time).
The best model is evaluated by the project's evaluation on the validation and the standard
suites, exactly as ``libration evaluate --policy sb3:RUN/best_model.zip`` does. The shipped
model is the run with the highest *validation* score (never chosen on standard), with its
observation normalisation folded into the network and VecNormalize's clip box inside the saved
model (:mod:`agents.common.fold`), so that plain ``PPO.load`` / ``SAC.load`` (sb3-contrib's
``TQC.load``, ``CrossQ.load``) acts on raw observations as the evaluation does, anywhere in
the env's range (``tau_max``, disturbances outside the training data included).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from agents.common.records import portable_args
from gym_libration import observation as ob
from gym_libration.benchmark.comparison import aggregate
from gym_libration.benchmark.evaluation import evaluate
from gym_libration.benchmark.sb3_models import SB3Policy, read_run_yaml, recorded_forms
from gym_libration.defaults import STEP_DEG
from gym_libration.dynamics import equilibrium_pitch
from gym_libration.envs.vector import LibrationVectorEnv
from gym_libration.envs.version import ENV_VERSION
from gym_libration.inputs import parse_once
from gym_libration.reference import samples_per_orbit

#: The zoo's file names inside a run directory.
BEST_MODEL = "best_model.zip"
CURVE_FILE = "evaluations.npz"
ENV_ID = "Libration-v0"
#: Reference policies of the learning-curve figure (SPEC, label), scored on validation.
REFERENCES = (("paper-proportional", "paper's law"), ("tuned-proportional", "tuned proportional"),
              ("tuned-pd", "tuned PD"), ("tuned-tracking-pd", "best classical (tuned tracking PD)"),
              ("sb3:agents/trained/ppo", "distilled PPO"), ("sb3:agents/trained/sac", "distilled SAC"))


def _finite(v: Any) -> float | None:
    return float(v) if v is not None and math.isfinite(float(v)) else None


def wall_time(run: Path) -> float | None:
    """Training wall time [s]: from the start its monitor files record (``t_start``, written
    when the training envs are made) to the zoo's save of the final model (``Libration-v0.zip``,
    after the last evaluation); None when either is missing."""
    final = Path(run) / f"{ENV_ID}.zip"
    starts = []
    for f in Path(run).glob("*.monitor.csv"):
        head = f.read_text().split("\n", 1)[0]
        if head.startswith("#"):
            starts.append(float(json.loads(head[1:])["t_start"]))
    if not starts or not final.is_file():
        return None
    return round(final.stat().st_mtime - min(starts), 1)


def learning_curve(run: Path) -> dict[str, list]:
    """``{"timesteps", "score"}`` from the run's ``evaluations.npz``: the mean eval return at
    each evaluation, the validation optimality score when the eval env was ``score_suite``."""
    f = Path(run) / CURVE_FILE
    if not f.is_file():
        raise FileNotFoundError(f"{run}: no {CURVE_FILE} (train with --eval-freq and "
                                f"--eval-env-kwargs score_suite:\"'validation'\")")
    d = np.load(f)
    return {"timesteps": [int(t) for t in d["timesteps"]],
            "score": [float(np.mean(r)) for r in d["results"]]}


def zoo_run(run: Path) -> dict[str, Any]:
    """The recorded facts of one zoo run: algorithm, seed, steps, wall time, env keywords,
    the eval env, the curve."""
    run = Path(run)
    params = run / ENV_ID
    for f in (run / BEST_MODEL, params / "args.yml", params / "config.yml"):
        if not f.is_file():
            raise FileNotFoundError(f"{run}: {f.name} not found (an rl_zoo3 run directory "
                                    f"logs/<algo>/{ENV_ID}_N is expected)")
    args = read_run_yaml(params / "args.yml", "args.yml")
    cfg = read_run_yaml(params / "config.yml", "config.yml")
    curve = learning_curve(run)
    eval_kwargs = args.get("eval_env_kwargs") or {}
    if not eval_kwargs.get("score_suite"):
        raise ValueError(f"{run}: its eval env was {eval_kwargs!r}, so its curve and the zoo's "
                         f"best model are not an optimality score; train with --eval-env-kwargs "
                         f"score_suite:\"'validation'\"")
    for key, form in recorded_forms(cfg, str(run)).items():
        seen = eval_kwargs.get(key, ob.DEFAULT_FORMS[key])
        if seen != form:
            raise ValueError(f"{run}: it trained with {key}={form!r} but its eval env observed "
                             f"{seen!r}, so its curve and the zoo's best model scored another "
                             f"observation; add {key}:\"'{form}'\" to --eval-env-kwargs")
    steps = int(args.get("n_timesteps") or -1)
    return {"run": str(run), "algo": str(args["algo"]), "seed": int(args["seed"]),
            "eval_suite": str(eval_kwargs["score_suite"]),
            "timesteps": steps if steps > 0 else int(float(cfg["n_timesteps"])),
            "train_wall_s": wall_time(run), "env_kwargs": cfg.get("env_kwargs"),
            "hyperparams": {k: str(v) for k, v in cfg.items()}, "curve": curve,
            "selected_at_timesteps": curve["timesteps"][int(np.argmax(curve["score"]))]}


def _suite_row(res: dict[str, Any]) -> dict[str, Any]:
    a = aggregate(res)
    return {"optimality_score": a["optimality_score"],
            "median_damping_time_orbits": a["median_damping_time_orbits"],
            "mean_damping_time_capped_orbits": a["mean_damping_time_capped_orbits"],
            "tumbles": a["tumbles"], "settled_fraction": a["settled_fraction"],
            "by_class": res["summary"]["by_class"]}


def circular_equilibrium(scenario: Any) -> np.ndarray:
    """The equilibrium state ``[ψ_e, 0, 0, 0]`` of the circular ``scenario`` (e = 0), a fixed
    state only there: ValueError naming the scenario for e > 0."""
    if scenario.e != 0:
        raise ValueError(f"scenario {scenario.name!r} has e = {scenario.e}: the equilibrium is "
                         "a fixed state only in a circular orbit (e = 0)")
    return np.array([equilibrium_pitch(0.0, scenario.params().as_array()), 0.0, 0.0, 0.0])


def equilibrium_actions(policy: Any, scenario: Any) -> np.ndarray:
    """The deflections ``(steps_per_orbit, 2)`` the policy commands over one orbit while the
    satellite of the circular ``scenario`` (e = 0) sits exactly at its equilibrium, from the
    scenario's θ0, one per control interval. Zero control keeps it there, so the answer is
    the policy's alone: in a circular orbit the orbital phase θ changes nothing in the
    dynamics, and the damping metric counts only the equilibrium as settled, so any
    deflection there is a forcing that keeps the satellite from settling."""
    import gymnasium as gym

    x_eq = circular_equilibrium(scenario)
    env = gym.make(ENV_ID, K=scenario.K, e=0.0, B_fp=scenario.B_fp, n=scenario.n,
                   perigee_alt_km=scenario.perigee_alt_km, tau_max=scenario.tau_max).unwrapped
    o, _ = env.reset(seed=0, options={"state": x_eq, "theta0": scenario.theta0})
    out = np.zeros((env.config.steps_per_orbit, 2))
    for k in range(len(out)):
        out[k] = np.clip(np.asarray(policy.predict(o[None], deterministic=True)[0][0]), -1, 1)
        o, *_ = env.step(np.zeros(2))  # stays at the equilibrium: the policy's answer there
    return out


def equilibrium_action(policy: Any, suite: str = "validation") -> float:
    """max |deflection| over one orbit at the equilibrium of the suite's first circular
    scenario (:func:`equilibrium_actions`)."""
    from gym_libration.suites.scenarios import load_scenarios

    sc = next(s for s in load_scenarios(suite) if s.e == 0)
    return float(np.max(np.abs(equilibrium_actions(policy, sc))))


#: The state entries of the observation: at e = 0 they are the state less the equilibrium.
_STATE = (ob.DEV_PSI, ob.DPSI, ob.PHI, ob.DPHI)
#: Central-difference step of the loop's linearization [rad, rad/rad]: small beside the
#: chatter (0.02 rad/rad), large beside float32 rounding (a shipped model folds its
#: observation normalization into the first layer; at 1e-5 its differences are rounding).
LOOP_EPS = 1e-3


def loop_maps(policy: Any, scenario: Any, eps: float = LOOP_EPS) -> np.ndarray:
    """The closed loop's one-interval maps ``(n, 4, 4)`` (``J[k][i, j] = ∂x_{k+1,i}/∂x_{k,j}``)
    at the exact equilibrium of the circular ``scenario``, at each of the orbit's n control
    intervals from its θ0: the propagator over one interval with the policy's deterministic
    deflection at the perturbed state held over it, by central differences of step ``eps``."""
    x_eq = circular_equilibrium(scenario)
    p = scenario.params()
    dirs = np.vstack([eps * np.eye(4), -eps * np.eye(4)])  # +e_j then -e_j
    n = samples_per_orbit(STEP_DEG)
    h = 2.0 * np.pi / n
    states = np.tile(x_eq + dirs, (n, 1))
    theta0 = np.repeat(scenario.theta0 + h * np.arange(n), len(dirs))
    env = LibrationVectorEnv(len(states), params=[p] * len(states))
    obs, _ = env.reset(seed=0, options={"theta0": theta0, "state": states})
    action = np.clip(np.asarray(policy.predict(obs, deterministic=True)[0], dtype=float), -1, 1)
    nxt, *_ = env.step(action)
    x1 = nxt[:, _STATE].astype(float).reshape(n, 2, 4, 4)  # interval, sign, direction j, entry i
    return np.transpose(x1[:, 0] - x1[:, 1], (0, 2, 1)) / (2.0 * eps)


def loop_radius(maps: np.ndarray) -> float:
    """The spectral radius per interval of an orbit's one-interval maps ``(n, 4, 4)``
    (:func:`loop_maps`): that of their product, to the power 1/n. Below 1 the equilibrium
    attracts the sampled closed loop."""
    orbit = np.eye(4)
    for m in maps:
        orbit = m @ orbit
    return float(np.max(np.abs(np.linalg.eigvals(orbit)))) ** (1.0 / len(maps))


def equilibrium_loop_radius(policy: Any, suite: str = "validation") -> float:
    """:func:`loop_radius` at the equilibrium of the suite's first circular scenario."""
    from gym_libration.suites.scenarios import load_scenarios

    sc = next(s for s in load_scenarios(suite) if s.e == 0)
    return loop_radius(loop_maps(policy, sc))


def seed_row(run: Path, suites: tuple[str, ...] = ("validation", "standard")) -> dict[str, Any]:
    """:func:`zoo_run` and the best model's results on ``suites`` (by default the validation
    and standard suites), with its deflection at the circular equilibrium and the spectral
    radius of its sampled loop there (:func:`equilibrium_loop_radius`)."""
    row = zoo_run(run)
    agent = SB3Policy(Path(run) / BEST_MODEL)
    for suite in suites:
        row[suite] = _suite_row(evaluate(agent, suite))
    row["circular_equilibrium_action_max"] = equilibrium_action(agent)
    row["circular_loop_radius"] = equilibrium_loop_radius(agent)
    return row


def over_seeds(rows: list[dict[str, Any]]) -> dict[str, Any]:
    """Mean ± std (population) over the runs of score, median (an infinite one counts as the
    horizon, 10 orbits), capped mean and tumbles, per suite, plus steps and wall time."""
    out: dict[str, Any] = {}
    for suite in ("validation", "standard"):
        out[suite] = {}
        for key in ("optimality_score", "median_damping_time_orbits",
                    "mean_damping_time_capped_orbits", "tumbles"):
            v = np.array([np.nan if r[suite][key] is None else r[suite][key] for r in rows],
                         float)
            if key == "median_damping_time_orbits":
                v = np.where(np.isnan(v), 10.0, v)
            out[suite][key] = {"mean": _finite(np.mean(v)), "std": _finite(np.std(v)),
                               "min": _finite(np.min(v)), "max": _finite(np.max(v))}
    for key in ("timesteps", "train_wall_s"):
        v = np.array([np.nan if r[key] is None else r[key] for r in rows], float)
        out[key] = {"mean": _finite(np.mean(v)), "std": _finite(np.std(v))}
    return out


def references() -> list[dict[str, Any]]:
    """The validation optimality score of each :data:`REFERENCES` policy (the figure's lines)."""
    out = []
    for spec, label in REFERENCES:
        s = evaluate(spec, "validation")["summary"]
        out.append({"policy": spec, "label": label, "optimality_score": s["optimality_score"],
                    "median_damping_time_orbits": s["median_damping_time_orbits"],
                    "tumbles": s["tumbles"]})
    return out


def ship(row: dict[str, Any], dest: Path) -> Path:
    """Write the run's best model into ``dest`` with its normalisation folded in
    (:func:`agents.common.fold.fold_normalization`, the constant entries guarded) and
    VecNormalize's clip box inside the saved model
    (:func:`agents.common.fold.save_clipped`: plain ``PPO.load`` / ``SAC.load`` clip as the
    evaluation does), and a ``config.yml`` recording ``from_scratch: true``, ``pure: true``,
    the algorithm, steps, seed, wall time and the box (``normalization_folded``)."""
    from agents.common.fold import (
        fold_normalization,
        folded_record,
        save_clipped,
        vecnormalize_scale,
    )

    run = Path(row["run"])
    pol = SB3Policy(run / BEST_MODEL)
    norm = pol.normalizer
    model = pol.model
    folded = None
    dest = Path(dest)
    dest.mkdir(parents=True, exist_ok=True)
    if norm is not None:
        fold_normalization(model, *vecnormalize_scale(norm))
        folded = folded_record(norm)
        save_clipped(model, dest / "model.zip", folded)
    else:
        model.save(dest / "model.zip")
    cfg = {"algo": row["algo"], "env_id": ENV_ID, "env_version": ENV_VERSION,
           "from_scratch": True, "pure": True, "residual": None,
           "trainer": "rl_zoo3 (python -m rl_zoo3.train, the README's command)",
           "seed": row["seed"], "timesteps": row["timesteps"], "train_wall_s": row["train_wall_s"],
           "selected_at_timesteps": row["selected_at_timesteps"],
           "selection": "the zoo's EvalCallback: highest validation optimality score (score_suite "
                        "eval env) within the run; the shipped seed: highest validation score "
                        "of the project's evaluation over the seeds",
           "env_kwargs": row["env_kwargs"], "hyperparams": row["hyperparams"],
           "normalize": False, "normalization_folded": folded,
           "observation": ob.layout(pol.phase, pol.cycle)}
    (dest / "config.yml").write_text(yaml.safe_dump(cfg, sort_keys=False))
    args = read_run_yaml(run / ENV_ID / "args.yml", "args.yml")
    (dest / "args.yml").write_text(yaml.safe_dump(portable_args({k: str(v) if not isinstance(
        v, (int, float, str, bool, type(None))) else v for k, v in args.items()}), sort_keys=False))
    (dest / "evaluation.json").write_text(json.dumps(
        {"suite": "validation", "summary": row["validation"], "standard": row["standard"]},
        indent=1) + "\n")
    return dest


def _pm(stat: dict[str, Any], digits: int) -> str:
    """``mean ± std`` of an :func:`over_seeds` entry."""
    if stat["mean"] is None:
        return "—"
    return f"{stat['mean']:.{digits}f} ± {stat['std']:.{digits}f}"


def results_table(records: list[dict[str, Any]]) -> str:
    """The from-scratch baselines table of docs/RESULTS.md: per algorithm, steps, wall time and
    mean ± std over seeds of score, median and tumbles on both suites."""
    lines = ["| algorithm | seeds | steps | wall [min] | validation score | validation median "
             "[orbits] | validation tumbles | standard score | standard median [orbits] | "
             "standard tumbles |", "|---|---|---|---|---|---|---|---|---|---|"]
    for rec in records:
        o = over_seeds(rec["runs"])
        wall = o["train_wall_s"]
        wall_min = {"mean": None if wall["mean"] is None else wall["mean"] / 60,
                    "std": None if wall["std"] is None else wall["std"] / 60}
        lines.append(f"| {rec['algo'].upper()} | {len(rec['runs'])} | "
                     f"{o['timesteps']['mean']:.3g} | {_pm(wall_min, 1)} | "
                     + " | ".join(_pm(o[suite][k], d) for suite in ("validation", "standard")
                                  for k, d in (("optimality_score", 3),
                                               ("median_damping_time_orbits", 2),
                                               ("tumbles", 1))) + " |")
    return "\n".join(lines)


def seeds_table(records: list[dict[str, Any]]) -> str:
    """Every seed's row: score / median / tumbles on both suites, steps, wall time."""
    def fmt(v: Any, d: int) -> str:
        return "—" if v is None else f"{v:.{d}f}"

    lines = ["| algorithm | seed | validation score / median / tumbles | standard score / "
             "median / tumbles | selected at [steps] | wall [min] | shipped |",
             "|---|---|---|---|---|---|---|"]
    for rec in records:
        for r in rec["runs"]:
            cells = [" / ".join([fmt(r[s]["optimality_score"], 3),
                                 fmt(r[s]["median_damping_time_orbits"], 2),
                                 str(r[s]["tumbles"])]) for s in ("validation", "standard")]
            wall = fmt(None if r["train_wall_s"] is None else r["train_wall_s"] / 60, 1)
            lines.append(f"| {rec['algo'].upper()} | {r['seed']} | {cells[0]} | {cells[1]} | "
                         f"{r['selected_at_timesteps']} | {wall} | "
                         f"{'yes' if r['seed'] == rec['shipped_seed'] else ''} |")
    return "\n".join(lines)


def _run_config(run: dict[str, Any]) -> dict[str, Any]:
    """A recorded run's ``config.yml`` as :func:`changes` reads it (its hyperparameters, the
    env keywords as a mapping)."""
    return {**{k: v for k, v in run["hyperparams"].items() if k != "env_kwargs"},
            "env_kwargs": run["env_kwargs"] or {}}


def entries_table(records: list[dict[str, Any]]) -> str:
    """Seeded entries of one algorithm side by side. Each row is labelled by what its lowest
    seed's config changed against the first record's (:func:`changes`), and the first row by
    its own values of what the second record changed. The cells give the mean ± std over the
    row's seeds of score, median and tumbles on both suites, and per seed the circular
    validation scenarios settled and the spectral radius of the sampled loop at the circular
    equilibrium (:func:`equilibrium_loop_radius`)."""
    first = [_run_config(min(rec["runs"], key=lambda r: r["seed"])) for rec in records]
    labels = ([changes(first[0], first[1]) if len(first) > 1 else "base"]
              + [changes(cfg, first[0]) for cfg in first[1:]])
    lines = ["| entry | seeds | steps | validation score | validation median [orbits] | "
             "validation tumbles | circular settled per seed (validation) | standard score | "
             "standard median [orbits] | standard tumbles | loop radius per seed |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for rec, label in zip(records, labels):
        runs = sorted(rec["runs"], key=lambda r: r["seed"])
        o = over_seeds(runs)
        circ = [r["validation"]["by_class"].get("circular", {}) for r in runs]
        cells = [_pm(o[s][k], d) for s in ("validation", "standard")
                 for k, d in (("optimality_score", 3), ("median_damping_time_orbits", 2),
                              ("tumbles", 1))]
        settled = ", ".join(str(c.get("settled", "—")) for c in circ)
        of = {c.get("n_scenarios") for c in circ}
        radius = ", ".join("—" if r.get("circular_loop_radius") is None
                           else f"{r['circular_loop_radius']:.3f}" for r in runs)
        lines.append(f"| {label} | {', '.join(str(r['seed']) for r in runs)} | "
                     f"{o['timesteps']['mean']:.3g} | {' | '.join(cells[:3])} | {settled} "
                     f"(of {of.pop() if len(of) == 1 else '—'}) | {' | '.join(cells[3:])} | "
                     f"{radius} |")
    return "\n".join(lines)


def standing_rows(records: list[dict[str, Any]]) -> list[str]:
    """The README standing table's from-scratch rows (standard suite, mean ± std over seeds):
    ``| label | score | median | capped mean | tumbles |``."""
    out = []
    for rec in records:
        o = over_seeds(rec["runs"])["standard"]
        out.append(f"| {rec['algo'].upper()} from scratch (pure, rl_zoo3, mean ± std of "
                   f"{len(rec['runs'])} seeds) | {_pm(o['optimality_score'], 3)} | "
                   f"{_pm(o['median_damping_time_orbits'], 3)} | "
                   f"{_pm(o['mean_damping_time_capped_orbits'], 3)} | {_pm(o['tumbles'], 1)} |")
    return out


def learnability_table(record: dict[str, Any]) -> str:
    """The probes of ``docs/agents/scratch/learnability.json``: what changed, the validation
    score, median and tumbles at the peak and at the last evaluation, the circular class."""
    def cell(c: dict[str, Any]) -> str:
        med = c["median_damping_time_orbits"]
        med_s = "—" if med is None else f"{med:.2f}"
        return (f"{c['optimality_score']:.3f} / {med_s} / {c['tumbles']} @ "
                f"{c['timesteps'] / 1e6:.2f}M")

    lines = ["| probe | change | randomize | shaping weight | log std | peak: score / median / "
             "tumbles @ steps | last | circular class (last) |", "|---|---|---|---|---|---|---|---|"]
    for r in record["probes"]:
        circ = (r["by_class_last"] or {}).get("circular")
        circ_s = "—" if circ is None else f"{circ['optimality_score']:.3f}"
        lines.append(f"| {r['probe']} | {r['change']} | {r['randomize']} | {r['shaping_weight']} | "
                     f"{r['log_std_init']} | {cell(r['peak'])} | {cell(r['last'])} | {circ_s} |")
    return "\n".join(lines)


def changes(config: dict[str, Any], base: dict[str, Any]) -> str:
    """What a probe run's ``config.yml`` changed against the base run's (``key value``, the env
    keywords one by one; ``n_timesteps`` left out, a probe's budget is its ``steps``, and
    ``callback``, the zoo's bookkeeping, not a learning setting)."""
    def flat(cfg: dict[str, Any]) -> dict[str, str]:
        out = {k: str(v) for k, v in cfg.items()
               if k not in ("env_kwargs", "n_timesteps", "callback")}
        out.update({f"env {k}": str(v) for k, v in (cfg.get("env_kwargs") or {}).items()})
        return out
    new, old = flat(config), flat(base)
    diff = [f"{k} {new.get(k, '(unset)')}" for k in sorted(set(new) | set(old))
            if new.get(k) != old.get(k)]
    return ", ".join(diff) or "none"


def probe_row(run: Path, base: dict[str, Any]) -> dict[str, Any]:
    """One probe run (a zoo run with ``-params`` overrides): what it changed against ``base``
    (a run's ``config.yml``), its curve, and its best model on the validation suite (the
    suite it was selected on, never standard) with the circular-equilibrium action."""
    config = read_run_yaml(Path(run) / ENV_ID / "config.yml", "config.yml")
    return {**seed_row(run, suites=("validation",)), "change": changes(config, base)}


def probes_table(record: dict[str, Any]) -> str:
    """The probes of a ``--probes`` record: what changed, the seed, the validation curve, the best
    model's validation score / median / tumbles, circular scenarios settled, the deflection
    at the circular equilibrium, and (records from 0.5.4 on) the spectral radius of the
    sampled loop there (:func:`equilibrium_loop_radius`)."""
    every = sorted({f"{np.diff(r['curve']['timesteps']).min():.0e}".replace("e+0", "e")
                    for r in record["runs"]
                    if len(r["curve"]["timesteps"]) > 1})
    loop = all("circular_loop_radius" in r for r in record["runs"])
    lines = [f"| change | seed | steps | validation curve (every {' or '.join(every) or '—'} "
             "steps) | best: score / median / tumbles @ steps | circular settled | action at the "
             "circular equilibrium |" + (" loop's spectral radius there |" if loop else ""),
             "|---|---|---|---|---|---|---|" + ("---|" if loop else "")]
    for r in record["runs"]:
        v = r["validation"]
        med = v["median_damping_time_orbits"]
        circ = v["by_class"].get("circular", {})
        lines.append(
            f"| {r['change']} | {r['seed']} | {r['timesteps']:.1e} | "
            f"{' '.join(f'{x:.2f}' for x in r['curve']['score'])} | "
            f"{v['optimality_score']:.3f} / {'—' if med is None else f'{med:.2f}'} / "
            f"{v['tumbles']} @ {r['selected_at_timesteps']:.2g} | "
            f"{circ.get('settled', '—')} of {circ.get('n_scenarios', '—')} | "
            f"{r['circular_equilibrium_action_max']:.2f} |"
            + (f" {r['circular_loop_radius']:.3f} |" if loop else ""))
    return "\n".join(lines)


def _write(path: Path | None, record: dict[str, Any]) -> None:
    """Write ``record`` as JSON to ``path`` (every number finite), when a path is given."""
    if path is not None:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(record, indent=1, allow_nan=False) + "\n")


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m agents.zoo.ship", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("runs", nargs="+", type=Path, help="rl_zoo3 run directories (one per seed)")
    p.add_argument("--json", type=Path, default=None, help="write the record here")
    p.add_argument("--ship", type=Path, default=None,
                   help="write the run with the best validation score here (folded)")
    p.add_argument("--probes", type=Path, default=None, metavar="BASE_RUN",
                   help="record the runs as probes against the zoo run BASE_RUN (what each "
                        "changed in its config.yml, its validation results; nothing shipped)")
    args = parse_once(p, argv)
    if args.probes is not None and args.ship:
        p.error("--probes records throwaway runs; it ships nothing (drop --ship)")
    try:
        if args.probes is not None:
            base = read_run_yaml(args.probes / ENV_ID / "config.yml", "config.yml")
            record = {"what": "throwaway probes, selected and scored on the validation suite",
                      "base_run": str(args.probes), "from_scratch": True, "pure": True,
                      "runs": [probe_row(r, base) for r in args.runs]}
            print(probes_table(record))
            _write(args.json, record)
            return 0
        rows = [seed_row(r) for r in args.runs]
        algos = {r["algo"] for r in rows}
        if len(algos) != 1:
            raise ValueError(f"the runs mix algorithms {sorted(algos)}; give one algorithm's runs")
        other = [r["run"] for r in rows if r["eval_suite"] != "validation"]
        if other and (args.ship or args.json):
            raise ValueError(f"{other}: selected on score_suite other than 'validation'; only "
                             f"runs selected on the validation suite are recorded or shipped")
        best = max(rows, key=lambda r: (r["validation"]["optimality_score"] or 0.0,
                                        -(r["validation"]["median_damping_time_orbits"] or 1e9)))
        record = {"algo": algos.pop(), "from_scratch": True, "pure": True,
                  "runs": rows, "over_seeds": over_seeds(rows),
                  "shipped_seed": best["seed"] if args.ship else None,  # recorded, not shipped
                  "references_validation": references()}
    except (FileNotFoundError, ValueError) as exc:
        print(f"agents.zoo.ship: error: {exc}", file=sys.stderr)
        return 2
    for r in rows:
        v, s = r["validation"], r["standard"]
        print(f"{r['algo']} seed {r['seed']}: validation score {v['optimality_score']} "
              f"(median {v['median_damping_time_orbits']}, tumbles {v['tumbles']}), standard "
              f"{s['optimality_score']} (median {s['median_damping_time_orbits']}, tumbles "
              f"{s['tumbles']}); {r['timesteps']} steps in {r['train_wall_s']} s")
    _write(args.json, record)
    if args.ship:
        ship(best, args.ship)
        print(f"shipped seed {best['seed']} ({best['run']}) -> {args.ship}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Per-seed results of training runs on a suite, mean ± std over seeds, and the choice of the
model to ship.

Usage (from the repository root)::

    python -m agents.cloning.ship runs/ppo-s0 runs/ppo-s1 runs/ppo-s2 --json docs/agents/ppo_seeds.json \
        [--ship agents/trained/ppo]

Each run's ``best/`` model (selected during training on the validation suite) is evaluated on
the standard suite (:func:`gym_libration.benchmark.evaluation.evaluate`). The model shipped with
``--ship`` is the run with the highest *validation* optimality score (re-evaluated with the
validation suite's shipped bounds, so that all runs are compared on the same ones; ties by the
validation median), never chosen by its standard-suite result, which stays a held-out
benchmark.
"""

from __future__ import annotations

import argparse
import json
import math
import shutil
import sys
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from gym_libration.benchmark.comparison import aggregate
from gym_libration.benchmark.evaluation import evaluate
from gym_libration.benchmark.sb3_models import load_sb3_policy
from gym_libration.checks import none_as_inf
from gym_libration.inputs import parse_once

#: Files copied into a shipped model directory.
SHIPPED_FILES = ("model.zip", "config.yml", "args.yml", "versions.yml", "vecnormalize.pkl",
                 "evaluation.json")


def run_summary(run: Path, suite: str = "standard") -> dict[str, Any]:
    """Seed, validation selection, training time and the ``suite`` aggregates of one run."""
    run = Path(run)
    best = run / "best"
    cfg = yaml.safe_load((best / "config.yml").read_text())
    sel = json.loads((best / "evaluation.json").read_text())
    final_versions = run / "final" / "versions.yml"
    wall = (yaml.safe_load(final_versions.read_text()) or {}).get("train_wall_s") \
        if final_versions.is_file() else None
    agent = load_sb3_policy(best)
    res = evaluate(agent, suite)
    val = evaluate(agent, "validation")["summary"]  # today's validation bounds, every run alike
    return {"run": str(run), "algo": cfg["algo"], "seed": cfg["seed"],
            "timesteps": cfg["timesteps"], "selected_at_timesteps": sel["timesteps"],
            "validation_median_damping_time_orbits": val["median_damping_time_orbits"],
            "validation_optimality_score": val.get("optimality_score"),
            "train_wall_s": wall, "suite": suite, "aggregate": aggregate(res)}


def seeds_summary(runs: list[Path], suite: str = "standard") -> dict[str, Any]:
    """Every run's :func:`run_summary` and the mean ± std (population, ``ddof=0``) over seeds
    of the median damping time, tumbles and settled fraction."""
    rows = [run_summary(r, suite) for r in runs]
    med = np.array([none_as_inf(r["aggregate"]["median_damping_time_orbits"]) for r in rows])
    score = np.array([np.nan if r["aggregate"]["optimality_score"] is None
                      else r["aggregate"]["optimality_score"] for r in rows])
    capped = np.array([r["aggregate"]["mean_damping_time_capped_orbits"] for r in rows], float)
    stats = {}
    for key, values in (("optimality_score", score),
                        ("mean_damping_time_capped_orbits", capped),
                        ("median_damping_time_orbits", med),
                        ("tumbles", np.array([r["aggregate"]["tumbles"] for r in rows], float)),
                        ("settled_fraction",
                         np.array([r["aggregate"]["settled_fraction"] for r in rows]))):
        m, s = float(np.mean(values)), float(np.std(values))
        stats[key] = {"mean": m if math.isfinite(m) else None,
                      "std": s if math.isfinite(s) else None}
    best = min(rows, key=lambda r: (-(r["validation_optimality_score"] or 0.0),
                                    none_as_inf(r["validation_median_damping_time_orbits"])))
    return {"suite": suite, "runs": rows, "over_seeds": stats, "ship": best["run"]}


def ship(run: Path, dest: Path) -> None:
    """Copy ``run/best`` (model, VecNormalize statistics, configs) into ``dest``."""
    dest = Path(dest)
    dest.mkdir(parents=True, exist_ok=True)
    for name in SHIPPED_FILES:
        src = Path(run) / "best" / name
        if src.is_file():
            shutil.copy2(src, dest / name)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m agents.cloning.ship", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("runs", nargs="+", type=Path, help="training output directories")
    p.add_argument("--suite", default="standard")
    p.add_argument("--json", type=Path, default=None, help="write the summary here")
    p.add_argument("--ship", type=Path, default=None,
                   help="copy the run with the best validation result into this directory")
    args = parse_once(p, argv)
    try:
        out = seeds_summary(args.runs, args.suite)
    except (FileNotFoundError, ValueError) as exc:
        print(f"agents.cloning.ship: error: {exc}", file=sys.stderr)
        return 2
    for r in out["runs"]:
        a = r["aggregate"]
        print(f"{r['algo']} seed {r['seed']}: {args.suite} optimality {a['optimality_score']}, "
              f"median damping time {a['median_damping_time_orbits']} orbits, capped mean "
              f"{a['mean_damping_time_capped_orbits']}, tumbles {a['tumbles']}; validation "
              f"optimality {r['validation_optimality_score']} (selected at "
              f"{r['selected_at_timesteps']} steps); trained in {r['train_wall_s']} s")
    for key in ("optimality_score", "median_damping_time_orbits", "tumbles"):
        m = out["over_seeds"][key]
        print(f"over {len(out['runs'])} seeds: {key} {m['mean']} +- {m['std']}")
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(out, indent=1) + "\n")
    if args.ship:
        ship(Path(out["ship"]), args.ship)
        print(f"shipped {out['ship']}/best -> {args.ship}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

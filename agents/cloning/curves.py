"""Training curves of PPO and SAC runs: episode return (the env's reward, from each run's
``monitor.csv``) and the validation optimality score (``evaluations.csv``, the quantity the
model selection uses; runs of 0.1.0 without a score: the validation median damping time)
against env steps, one line per seed.

Usage (from the repository root)::

    python -m agents.cloning.curves runs/ppo-s0 runs/ppo-s1 runs/ppo-s2 runs/sac-s0 ... \
        --out docs/figures/training_curves.png [--reference 0.65]
"""

from __future__ import annotations

import argparse
import csv
import sys
from pathlib import Path

import numpy as np
import yaml

from gym_libration.inputs import parse_once


def monitor_curve(run: Path, window: int = 50) -> tuple[np.ndarray, np.ndarray]:
    """(cumulative env steps, running mean of the episode return over ``window`` episodes)."""
    with (Path(run) / "monitor.csv").open() as fh:
        fh.readline()  # the JSON header line of SB3's Monitor
        rows = list(csv.DictReader(fh))
    if not rows:
        return np.zeros(0), np.zeros(0)
    r = np.array([float(x["r"]) for x in rows])
    steps = np.cumsum([int(x["l"]) for x in rows])
    k = max(1, min(window, r.size // 5))
    smooth = np.convolve(r, np.ones(k) / k, mode="valid")
    return steps[k - 1:], smooth


def validation_curve(run: Path) -> tuple[np.ndarray, np.ndarray, str]:
    """(env steps, validation values, their name): the optimality score where the run logged
    one, else the median damping time [orbits] (inf where unsettled)."""
    with (Path(run) / "evaluations.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    t = np.array([int(x["timesteps"]) for x in rows])
    key = "optimality_score" if rows and rows[0].get("optimality_score") else \
        "median_damping_time_orbits"
    m = np.array([float(x[key]) if x[key] else np.inf for x in rows])
    return t, m, key


def plot(runs: list[Path], out: Path, reference: float | None = None) -> None:
    """Two panels per algorithm found in ``runs``: return and validation damping time."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    by_algo: dict[str, list[tuple[int, Path]]] = {}
    for run in runs:
        cfg = yaml.safe_load((Path(run) / "config.yml").read_text())
        by_algo.setdefault(cfg["algo"], []).append((cfg["seed"], Path(run)))
    fig, axes = plt.subplots(2, len(by_algo), figsize=(6 * len(by_algo), 7), squeeze=False,
                             layout="constrained")
    for j, (algo, items) in enumerate(sorted(by_algo.items())):
        for seed, run in sorted(items):
            s, r = monitor_curve(run)
            axes[0, j].plot(s, r, lw=1, label=f"seed {seed}")
            t, m, key = validation_curve(run)
            top = np.nanmax(np.where(np.isfinite(m), m, np.nan)) if np.isfinite(m).any() else 1
            axes[1, j].plot(t, np.where(np.isfinite(m), m, top * 1.1), marker=".", lw=1,
                            label=f"seed {seed}")
        axes[0, j].set_title(f"{algo.upper()}: episode return (running mean, 50 episodes)")
        axes[0, j].set_ylabel("return")
        score = key == "optimality_score"
        axes[1, j].set_title(f"{algo.upper()}: validation "
                             f"{'optimality score' if score else 'median damping time'}")
        axes[1, j].set_ylabel("score" if score else "orbits")
        axes[1, j].set_xlabel("env steps")
        if reference is not None:
            axes[1, j].axhline(reference, color="k", ls="--", lw=0.8, label="reference law")
        for ax in axes[:, j]:
            ax.legend(fontsize=8)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m agents.cloning.curves", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("runs", nargs="+", type=Path)
    p.add_argument("--out", type=Path, required=True)
    p.add_argument("--reference", type=float, default=None,
                   help="a horizontal reference line on the validation panels (a classical "
                        "law's validation score)")
    args = parse_once(p, argv)
    try:
        plot(args.runs, args.out, args.reference)
    except (FileNotFoundError, KeyError, ValueError) as exc:
        print(f"agents.cloning.curves: error: {exc}", file=sys.stderr)
        return 2
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Learning curves of the from-scratch agents: validation optimality score against env steps,
mean and range over seeds, per algorithm, with the classical laws, the distilled agents and
the limit 1.0 as horizontal lines.

The curves are the runs' own logged evaluations (rl_zoo3's ``evaluations.npz``, whose mean eval
return is the validation optimality score with the ``score_suite`` eval env), as recorded by
``python -m agents.zoo.ship`` in its JSON, or read from the run directories directly::

    python scripts/scratch_curves.py docs/agents/scratch/ppo.json docs/agents/scratch/sac.json \\
        --out docs/agents/scratch_curves.png
    python scripts/scratch_curves.py logs/ppo/Libration-v0_1 logs/ppo/Libration-v0_2 ... \\
        --references docs/agents/scratch/ppo.json --out curves.png
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

import numpy as np

from gym_libration.inputs import parse_once

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


def curves_by_algo(sources: list[Path]) -> tuple[dict[str, list[dict]], list[dict[str, Any]]]:
    """``({algo: [curve, ...]}, references)`` from agents.zoo.ship JSON records or zoo runs."""
    from agents.zoo.ship import zoo_run

    out: dict[str, list[dict]] = {}
    refs: list[dict[str, Any]] = []
    for src in sources:
        if src.is_file():
            rec = json.loads(src.read_text())
            out.setdefault(rec["algo"], []).extend(r["curve"] for r in rec["runs"])
            refs = refs or rec.get("references_validation", [])
        else:
            run = zoo_run(src)
            out.setdefault(run["algo"], []).append(run["curve"])
    return out, refs


def plot(curves: dict[str, list[dict]], refs: list[dict[str, Any]], out: Path) -> None:
    """One panel per algorithm (each has its own step budget): the mean and min–max band over
    the seeds on a common step grid, and the reference lines, named in the legend."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    algos = sorted(curves)
    fig, axes = plt.subplots(1, len(algos), figsize=(6.0 * len(algos), 5.0), squeeze=False)
    colours = {"ppo": "tab:blue", "sac": "tab:orange", "tqc": "tab:green", "crossq": "tab:purple",
               "td3": "darkgoldenrod"}
    styles = [(0, (1, 1)), "--", "-.", ":", (0, (5, 1)), (0, (3, 1, 1, 1))]
    greys = ["tab:red", "tab:brown", "tab:olive", "tab:gray", "tab:cyan", "tab:pink"]
    for ax, algo in zip(axes[0], algos):
        runs = curves[algo]
        grid = np.array(sorted({t for c in runs for t in c["timesteps"]}), float)
        ys = np.array([np.interp(grid, c["timesteps"], c["score"]) for c in runs])
        c = colours.get(algo)
        ax.fill_between(grid, ys.min(0), ys.max(0), color=c, alpha=0.25, lw=0,
                        label=f"range over {len(runs)} seeds")
        ax.plot(grid, ys.mean(0), color=c, lw=2, marker="o", ms=3,
                label=f"{algo.upper()} from scratch, mean")
        for i, r in enumerate(refs):
            if r.get("optimality_score") is not None:
                ax.axhline(r["optimality_score"], color=greys[i % len(greys)], lw=1.1,
                           ls=styles[i % len(styles)],
                           label=f"{r['label']} {r['optimality_score']:.3f}")
        ax.axhline(1.0, color="k", lw=1.2, label="limit 1.0 (best known times)")
        ax.set_xlabel("environment steps")
        ax.set_ylabel("optimality score, validation suite")
        ax.set_ylim(0.0, 1.05)
        ax.set_title(f"{algo.upper()} from scratch on Libration-v0 (rl_zoo3)")
        ax.legend(loc="center right", fontsize=7)
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=120)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python scripts/scratch_curves.py", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("sources", nargs="+", type=Path,
                   help="agents.zoo.ship JSON records or rl_zoo3 run directories")
    p.add_argument("--references", type=Path, default=None,
                   help="an agents.zoo.ship JSON whose reference lines to draw (default: the "
                        "first JSON source's)")
    p.add_argument("--out", type=Path, default=ROOT / "docs" / "agents" / "scratch_curves.png")
    args = parse_once(p, argv)
    try:
        missing = [str(s) for s in args.sources if not s.exists()]
        if missing:
            raise FileNotFoundError(f"not found: {missing}")
        curves, refs = curves_by_algo(args.sources)
        if args.references is not None:
            refs = json.loads(args.references.read_text()).get("references_validation", [])
    except (FileNotFoundError, ValueError, KeyError, json.JSONDecodeError) as exc:
        print(f"scratch_curves: error: {exc}", file=sys.stderr)
        return 2
    plot(curves, refs, args.out)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""The env's speed rows against an earlier commit, side by side in one run, as ratios.

Checks out ``--ref`` (default: the 0.1.0 release commit, before the reference motion and the
min-time reward) into a temporary git worktree, then runs ``scripts/bench_env.py --json``
alternately with that tree and with this one on ``PYTHONPATH`` (``--rounds`` times each, best
of each kept), and prints this tree's figure / the reference's for every row: ``gym.make``
steps/s and the native vector env's env-steps/s at N = 1024 (Pendulum-v1, the same code in
both trees, shows how much the load drifted). A ratio of 0.9 or more keeps the row within
10 % of the reference.

Usage: ``python scripts/bench_vs_ref.py [--ref COMMIT] [--rounds 3] [--json]``.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

from gym_libration.inputs import parse_once

ROOT = Path(__file__).resolve().parents[1]
#: The 0.1.0 release (stop 8's final commit).
DEFAULT_REF = "f187b64"
ROWS = ("libration_v0_steps_per_s", "native_vector_env_steps_per_s", "pendulum_v1_steps_per_s")


def _bench(tree: Path, steps: int) -> dict:
    env = {**os.environ, "PYTHONPATH": str(tree), "OMP_WAIT_POLICY": "PASSIVE"}
    out = subprocess.run([sys.executable, str(tree / "scripts" / "bench_env.py"), "--json",
                          "--steps", str(steps)], capture_output=True, text=True, env=env,
                         cwd=tree, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def _flat(d: dict) -> dict:
    out = {}
    for k, v in d.items():
        if isinstance(v, dict):
            out.update(_flat(v))
        else:
            out[k] = v
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0],
                                 formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    ap.add_argument("--ref", default=DEFAULT_REF, help="git commit to compare with")
    ap.add_argument("--rounds", type=int, default=3, help="alternating runs of each tree")
    ap.add_argument("--steps", type=int, default=20000, help="single-env steps per run")
    ap.add_argument("--json", action="store_true", help="print the figures as JSON")
    a = parse_once(ap, argv)
    if a.rounds < 1 or a.steps < 1:
        print("bench_vs_ref: error: --rounds and --steps must be >= 1", file=sys.stderr)
        return 2
    with tempfile.TemporaryDirectory() as tmp:
        ref_tree = Path(tmp) / "ref"
        subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", str(ref_tree),
                        a.ref], check=True, capture_output=True)
        try:
            best: dict[str, dict[str, float]] = {"ref": {}, "this": {}}
            for _ in range(a.rounds):
                for name, tree in (("ref", ref_tree), ("this", ROOT)):
                    fig = _flat(_bench(tree, a.steps))
                    for k in ROWS:
                        if k in fig:
                            best[name][k] = max(best[name].get(k, 0.0), float(fig[k]))
        finally:
            subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force",
                            str(ref_tree)], capture_output=True)
    ratios = {k: best["this"][k] / best["ref"][k] for k in ROWS
              if k in best["this"] and k in best["ref"]}
    if a.json:
        print(json.dumps({"ref": a.ref, "best": best, "ratio_this_vs_ref": ratios}))
        return 0
    for k in ROWS:
        if k in ratios:
            print(f"{k:28s} this {best['this'][k]:10.4g}   ref {a.ref} {best['ref'][k]:10.4g}   "
                  f"ratio {ratios[k]:.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

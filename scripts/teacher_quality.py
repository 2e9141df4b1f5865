"""How good are the distillation's labels themselves? The teacher of
``agents.distillation.distill``, replayed.

The labels of :func:`agents.distillation.distill.label` are the optimizer's deflections up to
its band entry
(``hold="none"`` solves), then a holding law. A learner can at best imitate that teacher, so
this script scores the teacher as a policy: on the first ``--scenarios`` training draws of
``agents/hyperparams/distill.yml`` (the solver cache, solved where missing), for each holding
law ``--hold`` and each ``--in-band`` (orbits of the optimizer's own in-band deflections kept
after entry before the law takes over; 1 = the whole sequence), against the optimizer's own
times. The classical laws alone are rows for comparison.

    python scripts/teacher_quality.py [--scenarios 200] [--hold SPEC ...] [--in-band 0 0.25 1]
        [--workers 2] [--json FILE] [--out docs/RESULTS.md --marker teacher-quality]

The table is printed; ``--json`` writes its rows, ``--out FILE`` replaces the block between
``<!-- MARKER -->`` and ``<!-- /MARKER -->`` of FILE (nothing is written without them).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

import numpy as np

from gym_libration import defaults as D
from gym_libration.benchmark.evaluation import evaluate
from gym_libration.benchmark.policies import make_policy
from gym_libration.inputs import parse_once

ROOT = Path(__file__).resolve().parents[1]


class Teacher:
    """The optimizer's sequence of member ``i`` for its first ``entry + in_band`` orbits (all
    of it for ``in_band`` 1), then the holding law (SPEC ``hold``); the state is the step
    counter."""

    def __init__(self, results: list[Any], hold: str, in_band: float) -> None:
        per_orbit = int(round(360.0 / D.STEP_DEG))
        self.hold = make_policy(hold)
        self.seq = [r.deflections if in_band >= 1 else  # 1: the whole sequence
                    r.deflections[:int(r.entry_step) + int(round(in_band * per_orbit))]
                    for r in results]

    def predict(self, obs: np.ndarray, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[np.ndarray, int]:
        k = 0 if state is None else int(state)
        a = np.asarray(self.hold.predict(obs, deterministic=True)[0], float).reshape(len(obs), 2)
        for i, seq in enumerate(self.seq):
            if k < len(seq):
                a[i] = seq[k]
        return a, k + 1


def _fmt(v: float | None) -> str:
    return "—" if v is None else f"{v:.3f}"


def markdown(record: dict[str, Any]) -> str:
    """The table of a ``--json`` record."""
    lines = [f"{record['n_scenarios']} training starts solved; each teacher's score against "
             f"the optimizer's own times.", "",
             "| teacher | score | median [orbits] | tumbles | circular | eccentric | offset | hard |",
             "|---|---|---|---|---|---|---|---|"]
    for r in record["rows"]:
        cls = r["by_class"]
        lines.append(f"| {r['teacher']} | {r['optimality_score']:.3f} | "
                     f"{_fmt(r['median_damping_time_orbits'])} | {r['tumbles']} | "
                     + " | ".join(_fmt(cls.get(c))
                                  for c in ("circular", "eccentric", "offset", "hard")) + " |")
    return "\n".join(lines)


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenarios", type=int, default=200, help="first N training draws")
    ap.add_argument("--hold", action="append", default=None,
                    help="holding law SPEC (repeatable; default distill.yml's teacher_hold)")
    ap.add_argument("--in-band", type=float, nargs="+", default=[0.0],
                    help="orbits of the optimizer's in-band deflections kept, in [0, 1]")
    ap.add_argument("--workers", type=int, default=1, help="processes for missing solves")
    ap.add_argument("--json", type=Path, default=None, help="also write the rows as JSON")
    ap.add_argument("--out", type=Path, default=None, help="Markdown file to update")
    ap.add_argument("--marker", default="teacher-quality", help="its block's marker")
    return ap


def main(argv: list[str] | None = None) -> int:
    sys.path.insert(0, str(ROOT))
    from agents.distillation.teacher import (
        DEFAULT_CONFIG,
        DistillConfig,
        Job,
        solve_jobs,
        training_scenarios,
    )

    args = parse_once(build_parser(), argv)
    if args.scenarios < 1 or any(not 0 <= b <= 1 for b in args.in_band):
        print("error: --scenarios must be >= 1 and every --in-band in [0, 1]", file=sys.stderr)
        return 2
    begin, end = f"<!-- {args.marker} -->", f"<!-- /{args.marker} -->"
    if args.out is not None and not (args.out.is_file() and begin in (doc := args.out.read_text())
                                     and end in doc):
        print(f"error: --out {args.out} has no {begin} ... {end} block", file=sys.stderr)
        return 2
    cfg = DistillConfig.from_yaml(DEFAULT_CONFIG)
    scs = training_scenarios(cfg)[:args.scenarios]
    res = solve_jobs([Job(i, 0, s) for i, s in enumerate(scs)], args.workers, "process", False)
    keep = [(s, r) for s, r in zip(scs, res) if r is not None]
    scs, res = [s for s, _ in keep], [r for _, r in keep]
    per_orbit = int(round(360.0 / D.STEP_DEG))
    bounds = {s.name: r.entry_step / per_orbit for s, r in keep}
    rows = []
    policies: list[tuple[str, Any]] = [
        (f"optimizer's whole sequence, then {h}" if b >= 1 else
         f"optimizer to band entry + {b:g} orbit, then {h}", Teacher(res, h, b))
        for h in (args.hold or [cfg.teacher_hold]) for b in args.in_band]
    policies += [(spec, spec) for spec in ("tuned-tracking-pd", "tuned-pd")]
    for name, pol in policies:
        s = evaluate(pol, scs, bounds=bounds)["summary"]
        rows.append({"teacher": name, "optimality_score": s["optimality_score"],
                     "median_damping_time_orbits": s["median_damping_time_orbits"],
                     "tumbles": s["tumbles"],
                     "by_class": {k: v["optimality_score"] for k, v in s["by_class"].items()}})
    record = {"n_scenarios": len(scs), "rows": rows}
    text = markdown(record)
    print(text)
    if args.json is not None:
        args.json.write_text(json.dumps(record, indent=1))
    if args.out is not None:
        head, rest = doc.split(begin, 1)
        args.out.write_text(head + begin + "\n" + text + "\n" + end + rest.split(end, 1)[1])
    return 0


if __name__ == "__main__":
    sys.exit(main())

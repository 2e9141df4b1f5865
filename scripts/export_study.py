"""Write an Optuna study that rl_zoo3's ``-optimize`` ran (``--storage``, ``--study-name``) as a
JSON record: the command the zoo stored, the default hyperparameters, and every trial (number,
state, value = the validation optimality score with the ``score_suite`` eval env, the
intermediate values the median pruner saw, the sampled parameters, the wall time).

    python scripts/export_study.py sqlite:///runs/optuna/ppo.db ppo-scratch \\
        --out docs/agents/scratch/optuna_ppo.json
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path
from typing import Any

from gym_libration.inputs import parse_once


def _num(v: Any) -> Any:
    """JSON-safe: a non-finite float becomes None (a trial stopped before any evaluation)."""
    if isinstance(v, float) and not math.isfinite(v):
        return None
    return v


def study_record(storage: str, name: str) -> dict[str, Any]:
    import optuna

    study = optuna.load_study(study_name=name, storage=storage)
    trials = []
    for t in study.trials:
        wall = (t.datetime_complete - t.datetime_start).total_seconds() \
            if t.datetime_complete and t.datetime_start else None
        trials.append({"number": t.number, "state": t.state.name, "value": _num(t.value),
                       "intermediate": {str(k): _num(v) for k, v in t.intermediate_values.items()},
                       "params": {k: _num(v) for k, v in t.params.items()},
                       "user_attrs": {k: _num(v) for k, v in t.user_attrs.items()},
                       "wall_s": None if wall is None else round(wall, 1)})
    done = [t for t in trials if t["state"] == "COMPLETE" and t["value"] is not None]
    best = max(done, key=lambda t: t["value"]) if done else None
    return {"study": name, "direction": study.direction.name,
            "objective": "mean eval return of the score_suite='validation' eval env: the "
                         "validation suite's optimality score",
            "command": study.user_attrs.get("command"),
            "defaults": {k: v for k, v in study.user_attrs.items() if k != "command"},
            "n_trials": len(trials), "best_trial": None if best is None else best["number"],
            "best_value": None if best is None else best["value"], "trials": trials}


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python scripts/export_study.py", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("storage", help="the study's storage URL, e.g. sqlite:///runs/optuna/ppo.db")
    p.add_argument("study", help="the study name")
    p.add_argument("--out", type=Path, required=True)
    args = parse_once(p, argv)
    try:
        rec = study_record(args.storage, args.study)
    except Exception as exc:  # noqa: BLE001 (optuna's KeyError / storage errors: one line)
        print(f"export_study: error: cannot load study {args.study!r} from {args.storage!r}: "
              f"{exc}", file=sys.stderr)
        return 2
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(rec, indent=1, allow_nan=False) + "\n")
    print(f"{rec['n_trials']} trials, best {rec['best_trial']} ({rec['best_value']}) -> {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

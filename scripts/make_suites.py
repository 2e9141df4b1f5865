"""Generate the shipped scenario suites ``gym_libration/data/{standard,validation}.json``.

Both suites are draws of one distribution (the issue's: circular and elliptic orbits up to
e = 0.1, K in [0.5, 1], B_fp in [0.05, 0.5], impulsive disturbances up to 2 in each rate),
from different seeds, so they are disjoint:

* ``paper``: the paper's worst case (circular, τ_max = 2, ψ0' = φ0' = 2.0) at three (K, B_fp),
  standard suite only;
* then 70 % ``nominal``, 15 % ``offset``, 15 % ``hard``
  (:func:`gym_libration.suites.scenarios.draw_scenario`, the one definition of the distribution).

Usage: ``python scripts/make_suites.py`` compares the generated suites with the shipped files
and writes nothing; ``--write`` rewrites the shipped files, ``--out DIR`` writes the two files
into DIR instead, ``--check`` exits 1 when the shipped files differ (the seeds are below).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from gym_libration.inputs import parse_once
from gym_libration.suites.scenarios import Scenario, draw_scenario, dump_scenarios

#: Recorded seeds of the two suites.
SEEDS = {"standard": 20260101, "validation": 20260202}
SIZES = {"standard": 50, "validation": 200}
DATA = Path(__file__).resolve().parents[1] / "gym_libration" / "data"


def make_suite(suite: str) -> list[Scenario]:
    """The scenarios of ``suite`` (``"standard"`` or ``"validation"``), deterministic."""
    rng = np.random.default_rng(SEEDS[suite])
    out: list[Scenario] = []
    if suite == "standard":
        for K, B in ((1.0, 0.05), (0.9, 0.1), (0.5, 0.3)):
            out.append(Scenario(name=f"paper-circular-K{K:g}-B{B:g}", K=K, e=0.0, B_fp=B,
                                dpsi0=2.0, dphi0=2.0))
    n = SIZES[suite]
    n_hard = round(0.15 * n)
    n_offset = round(0.15 * n)
    kinds = ["hard"] * n_hard + ["offset"] * n_offset
    kinds = ["nominal"] * (n - len(out) - len(kinds)) + kinds
    prefix = "std" if suite == "standard" else "val"
    for i, kind in enumerate(kinds):
        out.append(draw_scenario(kind, rng, f"{prefix}-{i:02d}-{kind}"))
    return out


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0],
                                 formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    what = ap.add_mutually_exclusive_group()
    what.add_argument("--write", action="store_true",
                      help=f"rewrite the shipped files in {DATA}")
    what.add_argument("--out", type=Path, metavar="DIR",
                      help="write standard.json and validation.json into DIR instead")
    ap.add_argument("--check", action="store_true",
                    help="exit 1 when the shipped files differ from the generated suites")
    return ap


def main(argv: list[str] | None = None) -> int:
    args = parse_once(build_parser(), argv)
    if args.out is not None and args.out.exists() and not args.out.is_dir():
        print(f"make_suites: error: --out {str(args.out)!r} is an existing file; a directory "
              f"is wanted", file=sys.stderr)
        return 2
    differ = []
    for suite in SIZES:
        sc = make_suite(suite)
        shipped = DATA / f"{suite}.json"
        same = (shipped.is_file()
                and json.loads(shipped.read_text()) == [s.to_dict() for s in sc])
        if not same:
            differ.append(suite)
        target = shipped if args.write else (args.out / f"{suite}.json" if args.out else None)
        if target is not None:
            target.parent.mkdir(parents=True, exist_ok=True)
            dump_scenarios(sc, target)
            print(f"{suite}: {len(sc)} scenarios (seed {SEEDS[suite]}): wrote {target}")
        else:
            print(f"{suite}: {len(sc)} scenarios (seed {SEEDS[suite]}): shipped {shipped} "
                  f"{'is up to date' if same else 'DIFFERS (--write to rewrite it)'}")
    return 1 if args.check and differ and not args.write else 0


if __name__ == "__main__":
    sys.exit(main())

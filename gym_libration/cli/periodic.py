"""``libration periodic``: the 2π-periodic forced libration continued in ``e``, with its
Floquet multipliers (the dots of Fig. 3)."""

from __future__ import annotations

import argparse

from gym_libration.analysis.periodic import STEP_DEG, continue_in_e
from gym_libration.checks import check_number
from gym_libration.cli import dumps_json
from gym_libration.inputs import MIN_STEP_DEG
from gym_libration.params import VACUUM, LibrationParams


def add_parser(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    p = sub.add_parser("periodic", help="periodic librations in elliptic orbits, Floquet stability",
                       description="Continue the odd 2pi-periodic planar libration from e = 0 to "
                                   "each --e and report its Floquet multipliers.")
    p.add_argument("--K", type=float, default=VACUUM["K"], help="inertia parameter, 0 < K <= 1")
    p.add_argument("--e", type=float, nargs="+", required=True, help="eccentricities")
    p.add_argument("--Bfp", type=float, default=VACUUM["B_fp"], help="aerodynamic coefficient at perigee")
    p.add_argument("--de", type=float, default=0.005, help="largest continuation step in e")
    p.add_argument("--step-deg", type=float, default=STEP_DEG, help="integration step [deg]")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    return p


#: The largest continuation step ``--de`` may be (:func:`continue_in_e`'s ``de_max``).
DE_MAX = 0.1


def _check_flags(args: argparse.Namespace) -> None:
    """``--e``, ``--de`` and ``--step-deg`` checked before any work, by the rules of
    :func:`continue_in_e` and the integrator, InputError naming the flag as typed."""
    for e in args.e:
        check_number("--e", e, 0.0, 1.0, hi_open=True)
    check_number("--de", args.de, 0.0, DE_MAX, lo_open=True)
    check_number("--step-deg", args.step_deg, MIN_STEP_DEG, 90.0)


def run(args: argparse.Namespace) -> int:
    _check_flags(args)
    params = LibrationParams(K=args.K, B_fp=args.Bfp)
    es = sorted(args.e)
    sols = continue_in_e(params, es, de_max=args.de, step_deg=args.step_deg)
    records = [s.to_dict() if s is not None else
               {"e": e, "dpsi0": None, "max_abs_psi_deg": None, "floquet_multipliers": None,
                "stable": False, "exists": False} for e, s in zip(es, sols)]
    for r in records:
        r.setdefault("exists", True)
    if args.json:
        print(dumps_json({"K": args.K, "B_fp": args.Bfp, "solutions": records}))
    else:
        for r in records:
            if not r["exists"]:
                print(f"e={r['e']:g}: no periodic libration on the branch from e = 0")
                continue
            mods = ", ".join(f"{abs(complex(*z)):.6f}" for z in r["floquet_multipliers"])
            print(f"e={r['e']:g}: dpsi0={r['dpsi0']:.6f} max|psi|={r['max_abs_psi_deg']:.2f} deg "
                  f"|multipliers|=[{mods}] {'stable' if r['stable'] else 'unstable'}")
    return 0

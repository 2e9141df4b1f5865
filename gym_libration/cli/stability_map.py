"""``libration stability-map``: allowable impulsive disturbances at perigee (Figs. 3, 7).

One ``(K, e, B_fp)`` runs in this process; several values of ``--K``/``--e``/``--Bfp`` make
a sweep over their product through the executor of ``--backend``.
"""

from __future__ import annotations

import argparse
import sys

import numpy as np

from gym_libration.analysis.stability import (
    BACKENDS,
    DPHI_RANGE,
    DPSI_RANGE,
    GRID,
    StabilityMap,
    expected_work,
    stability_map,
    sweep,
)
from gym_libration.cli import CliError, dumps_json, figure_formats, output_file, report_written
from gym_libration.params import VACUUM, LibrationParams


def add_parser(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "stability-map", help="map of the impulsive disturbances that do not tumble (Figs. 3, 7)",
        description="Impulses (psi0', phi0') [rad/rad] at true anomaly theta0 from psi0 = phi0 = 0 "
                    "that do not tumble over --orbits orbits. Several --K/--e/--Bfp values sweep "
                    "their product.")
    p.add_argument("--K", type=float, nargs="+", default=[VACUUM["K"]], help="inertia parameter(s)")
    p.add_argument("--e", type=float, nargs="+", default=[VACUUM["e"]], help="eccentricity(ies)")
    p.add_argument("--Bfp", type=float, nargs="+", default=[VACUUM["B_fp"]],
                   help="aerodynamic coefficient(s) at perigee")
    p.add_argument("--orbits", type=float, default=20.0, help="horizon [orbits] (default 20)")
    p.add_argument("--grid", type=int, nargs="+", default=list(GRID), metavar="N",
                   help="grid points: N (psi0') [M (phi0'), default (N+1)//2]")
    p.add_argument("--dpsi-range", type=float, nargs=2, default=list(DPSI_RANGE),
                   metavar=("LO", "HI"))
    p.add_argument("--dphi-range", type=float, nargs=2, default=list(DPHI_RANGE),
                   metavar=("LO", "HI"))
    p.add_argument("--rays", type=int, default=360, help="boundary rays (multiple of 4)")
    p.add_argument("--tol", type=float, default=1e-3, help="boundary bisection tolerance")
    p.add_argument("--theta0", type=float, default=0.0, help="true anomaly of the impulse [rad]")
    p.add_argument("--step-deg", type=float, default=3.0)
    p.add_argument("--method", choices=["rk4", "abm4"], default="rk4")
    p.add_argument("--backend", choices=list(BACKENDS), default=None,
                   help="executor of a sweep of several maps (default: local processes)")
    p.add_argument("--workers", type=int, default=None,
                   help="workers of a sweep of several maps, >= 1 (default: one per core)")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.add_argument("--npz", metavar="FILE", help="write the arrays (mask, boundary, ...)")
    p.add_argument("--png", metavar="FILE", help="draw the map(s)")
    p.add_argument("--no-progress", action="store_true", help="hide the progress bar")
    return p


def _grid(values: list[int]) -> tuple[int, int]:
    if len(values) not in (1, 2):
        raise ValueError(f"--grid takes N or N M, got {values}")
    return (values[0], (values[0] + 1) // 2) if len(values) == 1 else (values[0], values[1])


def _save_npz(path: str, maps: list[StabilityMap]) -> None:
    out: dict[str, np.ndarray] = {
        "K": np.array([m.params.K for m in maps]), "e": np.array([m.params.e for m in maps]),
        "B_fp": np.array([m.params.B_fp for m in maps]),
        "area": np.array([m.area for m in maps]),
        "stable_fraction": np.array([m.stable_fraction for m in maps])}
    for key in maps[0].arrays():
        out[key] = np.stack([m.arrays()[key] for m in maps])
    np.savez_compressed(path, **out)


def run(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    grid = _grid(args.grid)
    npz = (output_file(args.npz, "--npz", suffix=".npz", formats={"npz"})
           if args.npz is not None else None)  # "" refused
    png = (output_file(args.png, "--png", suffix=".png", formats=figure_formats())
           if args.png is not None else None)
    sets = [LibrationParams(K=k, e=e, B_fp=b) for k in args.K for e in args.e for b in args.Bfp]
    if args.workers is not None and args.workers < 1:
        raise CliError(f"--workers must be an integer >= 1, got {args.workers}")
    if len(sets) == 1:
        given = [f"--{k} {getattr(args, k)}" for k in ("backend", "workers")
                 if getattr(args, k) is not None]
        if given:  # a single map runs in this process: they would be ignored
            verb = "apply" if len(given) > 1 else "applies"
            raise CliError(f"{' and '.join(given)} {verb} to a sweep of several maps (several "
                           f"values of --K, --e or --Bfp); a single map runs in this process, "
                           f"so drop {' and '.join(g.split()[0] for g in given)}")
    elif args.backend == "serial" and args.workers is not None:  # one map after another, here
        raise CliError(f"--workers {args.workers} applies to the process and ray backends; "
                       f"--backend serial runs the maps one after another in this process, so "
                       f"drop --workers (or choose --backend process or ray)")
    kw = {"orbits": args.orbits, "grid": grid, "dpsi_range": args.dpsi_range,
              "dphi_range": args.dphi_range, "n_rays": args.rays, "tol": args.tol, "theta0": args.theta0,
              "step_deg": args.step_deg, "method": args.method}
    if len(sets) == 1:
        with tqdm(total=expected_work(grid, args.dphi_range, args.rays), unit="traj",
                  disable=args.no_progress, leave=False) as bar:
            maps = [stability_map(sets[0], progress=bar.update, **kw)]
    else:
        with tqdm(total=len(sets), unit="map", disable=args.no_progress, leave=False) as bar:
            maps = sweep(sets, backend=args.backend or "process", workers=args.workers,
                         progress=lambda _m: bar.update(1), **kw)
    if npz:
        _save_npz(npz, maps)
    if png:
        from gym_libration.analysis.figures import plot_stability_maps

        plot_stability_maps(maps, png)
    summaries = [m.summary() for m in maps]
    for s in summaries:
        if s["unresolved_rays"]:
            print(f"libration stability-map: warning: K={s['K']:g} e={s['e']:g} "
                  f"B_fp={s['B_fp']:g}: the grid {grid[0]} x {grid[1]} over the ranges is too "
                  f"coarse to resolve the boundary ({s['unresolved_rays']} of "
                  f"{args.rays // 2 + 1} rays: stable run shorter than 2 cells or boundary more "
                  f"than 2 cells from the grid's); area and max_* are refined by propagation, "
                  f"stable_fraction and area_grid are not: use a larger --grid or smaller "
                  f"--dpsi-range/--dphi-range", file=sys.stderr)
    if args.json:
        print(dumps_json(summaries[0] if len(maps) == 1 else {"maps": summaries}))
    else:
        for s in summaries:
            print(f"K={s['K']:g} e={s['e']:g} B_fp={s['B_fp']:g}: area={s['area']:.4f} "
                  f"stable_fraction={s['stable_fraction']:.4f} max_dpsi_pos={s['max_dpsi_pos']} "
                  f"max_dpsi_neg={s['max_dpsi_neg']} max_dphi={s['max_dphi']}")
    report_written([f for f in (npz, png) if f], to_stderr=args.json)
    return 0

"""Time the full Fig. 3 set of stability maps (issue 4's performance target: < 3 min on 2 cores).

K ∈ {1, 0.75, 0.5, 0.25} × e ∈ {0, 0.05, 0.1, 0.15, 0.2}, no atmosphere, a 201 × 101 grid of
(ψ0', φ0') each, 20 orbits, boundary refined along 360 rays. Prints one JSON object with the
wall time and every map's summary; ``--npz`` also keeps the maps.

    python scripts/bench_stability.py [--backend process|ray|serial] [--workers N] [--npz FILE]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time

import numpy as np

from gym_libration.analysis.stability import BACKENDS, fig3_param_sets, sweep
from gym_libration.inputs import parse_once


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--backend", choices=list(BACKENDS), default="process")
    ap.add_argument("--workers", type=int, default=None)
    ap.add_argument("--orbits", type=float, default=20.0)
    ap.add_argument("--npz", metavar="FILE", help="save the maps' masks and boundaries")
    args = parse_once(ap)
    if args.workers is not None and (args.backend == "serial" or args.workers < 1):
        ap.error(f"--workers {args.workers}: an integer >= 1, for the process and ray backends "
                 f"(--backend serial runs one map after another)")
    sets = fig3_param_sets()
    # Warm the compiled propagator (numba cache) so that the timing measures the maps.
    sweep(sets[:1], backend="serial", orbits=0.1, grid=(5, 3), n_rays=8)
    t0 = time.perf_counter()
    maps = sweep(sets, backend=args.backend, workers=args.workers, orbits=args.orbits,
                 grid=(201, 101))
    wall = time.perf_counter() - t0
    if args.npz:
        np.savez_compressed(
            args.npz, K=[m.params.K for m in maps], e=[m.params.e for m in maps],
            dpsi=maps[0].dpsi, dphi=maps[0].dphi, mask=np.stack([m.mask for m in maps]),
            boundary=np.stack([m.boundary for m in maps]),
            summary=json.dumps([m.summary() for m in maps]))
    print(json.dumps({"wall_s": round(wall, 2), "maps": len(maps), "backend": args.backend,
                      "cpus": os.cpu_count(), "machine": platform.processor() or platform.machine(),
                      "summaries": [m.summary() for m in maps]}))


if __name__ == "__main__":
    main()

"""Generate the shipped scenario suites ``gym_libration/data/{standard,validation}.json``.

Both suites are draws of one distribution (the issue's: circular and elliptic orbits up to
e = 0.1, K in [0.5, 1], B_fp in [0.05, 0.5], impulsive disturbances up to 2 in each rate),
from different seeds, so they are disjoint:

* ``paper``: the paper's worst case (circular, τ_max = 2, ψ0' = φ0' = 2.0) at three (K, B_fp),
  standard suite only;
* 70 % ``nominal``: impulse at perigee from the equilibrium, |rates| ≤ 1.5, 30 % circular;
* 15 % ``offset``: a random true anomaly, pitch and roll offsets up to 0.3 rad, |rates| ≤ 1;
* 15 % ``hard``: |rates| in [1.5, 2], e in [0.05, 0.1], B_fp in [0.2, 0.5], K in [0.5, 0.7].

Usage: ``python scripts/make_suites.py`` (rewrites both files; the seeds are below).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from gym_libration.scenarios import Scenario, dump_scenarios

#: Recorded seeds of the two suites.
SEEDS = {"standard": 20260101, "validation": 20260202}
SIZES = {"standard": 50, "validation": 20}
DATA = Path(__file__).resolve().parents[1] / "gym_libration" / "data"


def _r(x: float) -> float:
    return round(float(x), 4)


def _draw(kind: str, rng: np.random.Generator, name: str) -> Scenario:
    if kind == "nominal":
        e = 0.0 if rng.random() < 0.3 else rng.uniform(0.01, 0.1)
        return Scenario(name=name, K=_r(rng.uniform(0.5, 1.0)), e=_r(e),
                        B_fp=_r(math.exp(rng.uniform(math.log(0.05), math.log(0.5)))),
                        dpsi0=_r(rng.uniform(-1.5, 1.5)), dphi0=_r(rng.uniform(-1.5, 1.5)))
    if kind == "offset":
        return Scenario(name=name, K=_r(rng.uniform(0.5, 1.0)), e=_r(rng.uniform(0.0, 0.1)),
                        B_fp=_r(rng.uniform(0.05, 0.5)), theta0=_r(rng.uniform(0, 2 * math.pi)),
                        psi0=_r(rng.uniform(-0.3, 0.3)), phi0=_r(rng.uniform(-0.3, 0.3)),
                        dpsi0=_r(rng.uniform(-1.0, 1.0)), dphi0=_r(rng.uniform(-1.0, 1.0)))
    sign = rng.choice([-1.0, 1.0], size=2)
    return Scenario(name=name, K=_r(rng.uniform(0.5, 0.7)), e=_r(rng.uniform(0.05, 0.1)),
                    B_fp=_r(rng.uniform(0.2, 0.5)), dpsi0=_r(sign[0] * rng.uniform(1.5, 2.0)),
                    dphi0=_r(sign[1] * rng.uniform(1.5, 2.0)))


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
        out.append(_draw(kind, rng, f"{prefix}-{i:02d}-{kind}"))
    return out


def main() -> None:
    for suite in SIZES:
        sc = make_suite(suite)
        dump_scenarios(sc, DATA / f"{suite}.json")
        print(f"{suite}: {len(sc)} scenarios -> {DATA / f'{suite}.json'} (seed {SEEDS[suite]})")


if __name__ == "__main__":
    main()

"""Compiled ``sin``/``cos`` pair and integer powers for the propagator's inner loop.

The libration right-hand side needs ``sin`` and ``cos`` of ψ and φ at every stage. libm's
calls cannot be vectorised by LLVM here (no SVML); this pair, computed from one Cody–Waite
argument reduction and fdlibm's minimax polynomials, is branch-free, so the batch loop over
satellites compiles to SIMD code (about 10× faster, see ``scripts/benchmark.py``), and is
accurate to ~1 ulp (tested against numpy in ``tests/test_trig.py``). Valid for ``|x| < 1.6e6``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

# Cody–Waite split of π/2 (fdlibm's pio2_1, pio2_2, pio2_2t): k·PIO2_1 is exact for k < 2**20.
_PIO2_1 = 1.57079632673412561417e00
_PIO2_2 = 6.07710050630396597660e-11
_PIO2_2T = 2.02226624879595063154e-21
_INV_PIO2 = 6.36619772367581382433e-01
# fdlibm __kernel_sin / __kernel_cos coefficients on [−π/4, π/4].
_S1, _S2, _S3 = -1.66666666666666324348e-01, 8.33333333332248946124e-03, -1.98412698298579493134e-04
_S4, _S5, _S6 = 2.75573137070700676789e-06, -2.50507602534068634195e-08, 1.58969099521155010221e-10
_C1, _C2, _C3 = 4.16666666666666019037e-02, -1.38888888888741095749e-03, 2.48015872894767294178e-05
_C4, _C5, _C6 = -2.75573143513906633035e-07, 2.08757232129817482790e-09, -1.13596475577881948265e-11


@njit(cache=True, inline="always")
def sincos(x: float) -> tuple[float, float]:
    """``(sin x, cos x)`` [-] for ``x`` [rad], ``|x| < 1.6e6``; NaN in, NaN out.

    Branch-free (quadrant chosen by selects) so that the batch propagator's loop over
    satellites vectorises.
    """
    kf = math.floor(x * _INV_PIO2 + 0.5)
    r = ((x - kf * _PIO2_1) - kf * _PIO2_2) - kf * _PIO2_2T
    z = r * r
    sr = r + r * z * (_S1 + z * (_S2 + z * (_S3 + z * (_S4 + z * (_S5 + z * _S6)))))
    cr = 1.0 - 0.5 * z + z * z * (_C1 + z * (_C2 + z * (_C3 + z * (_C4 + z * (_C5 + z * _C6)))))
    q = np.int64(kf)
    odd = (q & 1) == 1
    s = cr if odd else sr
    c = sr if odd else cr
    s = -s if (q & 2) == 2 else s
    c = -c if ((q + 1) & 2) == 2 else c
    return s, c


@njit(cache=True, inline="always")
def power(x: float, n: float) -> float:
    """``x**n`` [-], by repeated squaring when ``n`` is a small integer (the paper's −5 … −7)."""
    if n == math.floor(n) and abs(n) <= 32.0:
        m = int(abs(n))
        result = 1.0
        base = x
        while m > 0:
            if m & 1:
                result *= base
            base *= base
            m >>= 1
        return 1.0 / result if n < 0 else result
    return x**n

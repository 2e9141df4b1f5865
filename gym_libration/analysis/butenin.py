"""Approximate closed-form solution by Butenin's variation of parameters (Eqs. 6–15).

Without atmosphere, to third degree in ``ψ, φ`` and their rates, the librations obey
(Eqs. 6–7)::

    ψ'' + n1² ψ = 2e sθ + f(ψ, ψ', φ, φ', θ),    n1 = √(3K)
    φ'' + n2² φ = g(ψ, ψ', φ, φ', θ),             n2 = √(1 + 3K)

    f = 2[(e sθ ψ' + K ψ³)/(1 + e cθ) + φ'φ(ψ' + 1) + φ'φ³/3]                (6a)
    g = [2e sθ φ' + Kφ(2φ² + 3ψ²)]/(1 + e cθ) + 2φ³(1 − 2ψ')/3 − ψ'φ(2 + ψ')  (6b)

The solution is sought as ``ψ = a sζ + c sθ``, ``φ = b sη`` with ``ζ = n1θ + β1``,
``η = n2θ + β2`` and ``c = 2e/(n1² − 1)`` (Eq. 9); the slow rates follow from Eq. 12
(``a' = f* cζ/n1``, ``β1' = −f* sζ/(a n1)``, ``b' = g* cη/n2``, ``β2' = −g* sη/(b n2)`` — the
scan prints ``a n2`` in the last one, a slip) averaged over ``ζ``, ``η`` and ``θ`` (Eq. 13).

Three forms of the averaged rates are offered:

* :func:`rates_printed` — Eq. 15 as printed: ``a' = b' = 0``, ``β1' = −n1 a²/4``,
  ``β2' = −{b²[1 + 3K/√(1−e²)] − 3a²K[1 − 1/√(1−e²)] + 4e²/(3K−1)} / (4 n2)``;
* :func:`rates_numerical` — Eq. 13 by quadrature of ``f*``, ``g*`` (Eq. 11) over the three
  angles (trapezoidal rule, spectrally accurate for periodic integrands);
* :func:`rates_corrected` — the exact closed form of those averages (derived here, checked
  against the quadrature in the tests). With ``s = 1/√(1−e²)`` and
  ``w = (1 − √(1−e²))/e²`` (``w → 1/2`` as ``e → 0``)::

      β1' = −n1 [a² s/4 + c² w]
      β2' = −{b²(1 + 3Ks) − 3a²K(1 − s) + c²(6Kw − 1)} / (4 n2)

  The printed ``β2'`` is exact in its ``a²`` and ``b²`` terms; its ``4e²/(3K−1)`` is the
  small-``e`` limit of ``c²(6Kw − 1)``. The printed ``β1'`` drops the factor ``s`` and the
  whole forced-motion term ``−n1 c² w ≈ −2 n1 e²/(3K − 1)²``; at ``K = 1, e = 0.1`` that
  term alone shifts the phase by ≈ 0.55 rad per 10 orbits.

Other notes on the printed equations: expanding Eq. 5b gives ``2φ³(1 + 2ψ')/3`` where
Eq. 6b prints ``(1 − 2ψ')`` (a fourth-degree term with zero average, so no rate changes);
Eq. 6 keeps ``3Kψ`` and ``2e sθ`` without the ``1/(1 + e cθ)`` of Eq. 5 (an ``O(e)``
simplification of the paper, kept here).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..checks import check_number
from ..params import LibrationParams
from ..propagate import simulate
from ..reference import samples_per_orbit

FORMS = ("printed", "corrected", "numerical")


@dataclass(frozen=True)
class Rates:
    """Averaged slow rates [per rad of true anomaly]: ``a'``, ``β1'``, ``b'``, ``β2'``."""

    da: float
    dbeta1: float
    db: float
    dbeta2: float

    def as_array(self) -> np.ndarray:
        return np.array([self.da, self.dbeta1, self.db, self.dbeta2])


def _check(K: float, e: float) -> tuple[float, float, float]:
    """``(n1, n2, c)``; ValueError outside ``0 < K ≤ 1``, ``0 ≤ e < 1`` or at ``3K = 1``."""
    K = check_number("K", K, 0.0, 1.0, lo_open=True)
    e = check_number("e", e, 0.0, 1.0, hi_open=True)
    if abs(3 * K - 1) < 1e-9:
        raise ValueError("K = 1/3 is the resonance n1 = 1: the forced term 2e/(3K-1) is infinite")
    return math.sqrt(3 * K), math.sqrt(1 + 3 * K), 2 * e / (3 * K - 1)


def f_eq6(psi: Any, dpsi: Any, phi: Any, dphi: Any, theta: Any, K: float, e: float) -> Any:
    """Nonlinear pitch term ``f`` of Eq. 6a (forcing ``2e sθ`` excluded) [-]."""
    q = 1 + e * np.cos(theta)
    return 2 * ((e * np.sin(theta) * dpsi + K * psi**3) / q + dphi * phi * (dpsi + 1)
                + dphi * phi**3 / 3)


def g_eq6(psi: Any, dpsi: Any, phi: Any, dphi: Any, theta: Any, K: float, e: float) -> Any:
    """Nonlinear roll term ``g`` of Eq. 6b as printed [-]."""
    q = 1 + e * np.cos(theta)
    return ((2 * e * np.sin(theta) * dphi + K * phi * (2 * phi**2 + 3 * psi**2)) / q
            + 2 * phi**3 * (1 - 2 * dpsi) / 3 - dpsi * phi * (2 + dpsi))


def rates_printed(a: float, b: float, K: float, e: float) -> Rates:
    """Averaged rates of Eq. 15 as printed."""
    n1, n2, _ = _check(K, e)
    s = 1 / math.sqrt(1 - e * e)
    db2 = -(b * b * (1 + 3 * K * s) - 3 * a * a * K * (1 - s) + 4 * e * e / (3 * K - 1)) / (4 * n2)
    return Rates(0.0, -n1 * a * a / 4, 0.0, db2)


def _w(e: float) -> float:
    """``(1 − √(1−e²))/e²`` = ``⟨sin²θ/(1 + e cθ)⟩`` over θ, without cancellation [-]."""
    return 1 / (1 + math.sqrt(1 - e * e))


def rates_corrected(a: float, b: float, K: float, e: float) -> Rates:
    """Exact closed form of the averages of Eq. 13 (see the module docstring)."""
    n1, n2, c = _check(K, e)
    s = 1 / math.sqrt(1 - e * e)
    w = _w(e)
    db1 = -n1 * (a * a * s / 4 + c * c * w)
    db2 = -(b * b * (1 + 3 * K * s) - 3 * a * a * K * (1 - s) + c * c * (6 * K * w - 1)) / (4 * n2)
    return Rates(0.0, db1, 0.0, db2)


def rates_numerical(a: float, b: float, K: float, e: float, n: int = 32) -> Rates:
    """Eq. 13 by quadrature: ``(1/8π³) ∭ f* cζ/n1 dζ dη dθ`` etc. on an ``n³`` periodic grid.

    :param a: pitch amplitude [rad] (> 0). :param b: roll amplitude [rad] (> 0).
    :param n: points per angle (exact for trigonometric polynomials of degree < n).
    """
    n1, n2, c = _check(K, e)
    if a <= 0 or b <= 0:
        raise ValueError(f"amplitudes must be positive (the phase rates divide by them), "
                         f"got a={a!r}, b={b!r}")
    t = 2 * math.pi * np.arange(n) / n
    z, h, th = np.meshgrid(t, t, t, indexing="ij")
    psi = a * np.sin(z) + c * np.sin(th)
    dpsi = a * n1 * np.cos(z) + c * np.cos(th)
    phi = b * np.sin(h)
    dphi = b * n2 * np.cos(h)
    fs = f_eq6(psi, dpsi, phi, dphi, th, K, e)
    gs = g_eq6(psi, dpsi, phi, dphi, th, K, e)
    return Rates(float(np.mean(fs * np.cos(z)) / n1), float(-np.mean(fs * np.sin(z)) / (a * n1)),
                 float(np.mean(gs * np.cos(h)) / n2), float(-np.mean(gs * np.sin(h)) / (b * n2)))


def rates(a: float, b: float, K: float, e: float, form: str = "corrected") -> Rates:
    """Averaged rates in one of :data:`FORMS`."""
    if form == "printed":
        return rates_printed(a, b, K, e)
    if form == "corrected":
        return rates_corrected(a, b, K, e)
    if form == "numerical":
        return rates_numerical(a, b, K, e)
    raise ValueError(f"form must be one of {FORMS}, got {form!r}")


def initial_constants(x0: Sequence[float], K: float, e: float) -> tuple[float, float, float, float]:
    """``(a, β1(0), b, β2(0))`` from ``x0 = [ψ0, ψ0', φ0, φ0']`` at perigee (Eq. 15)::

        a = {ψ0² + [ψ0' − 2e/(3K−1)]²/(3K)}^½,  β1(0) = atan2(√(3K) ψ0, ψ0' − 2e/(3K−1))
        b = [φ0² + φ0'²/(1+3K)]^½,              β2(0) = atan2(√(1+3K) φ0, φ0')
    """
    n1, n2, c = _check(K, e)
    psi0, dpsi0, phi0, dphi0 = (float(v) for v in x0)
    a = math.hypot(psi0, (dpsi0 - c) / n1)
    b = math.hypot(phi0, dphi0 / n2)
    return a, math.atan2(n1 * psi0, dpsi0 - c), b, math.atan2(n2 * phi0, dphi0)


def solution(theta: np.ndarray, x0: Sequence[float], K: float, e: float,
             form: str = "printed") -> np.ndarray:
    """Butenin's approximate solution (Eq. 14) at true anomalies ``theta`` from perigee.

    :returns: states (len(theta), 4) ``[ψ, ψ', φ, φ']`` [rad, rad/rad], with the rates of
        Eq. 9 kept like the homogeneous solution (constraint Eq. 10).
    """
    n1, n2, c = _check(K, e)
    a, b10, b, b20 = initial_constants(x0, K, e)
    r = rates(max(a, 1e-12), max(b, 1e-12), K, e, form)
    th = np.asarray(theta, dtype=float)
    zeta = n1 * th + b10 + r.dbeta1 * th
    eta = n2 * th + b20 + r.dbeta2 * th
    a_t, b_t = a + r.da * th, b + r.db * th
    return np.column_stack([a_t * np.sin(zeta) + c * np.sin(th), a_t * n1 * np.cos(zeta) + c * np.cos(th),
                            b_t * np.sin(eta), b_t * n2 * np.cos(eta)])


def osculating(theta: np.ndarray, states: np.ndarray, K: float, e: float) -> np.ndarray:
    """Osculating ``(a, ζ, b, η)`` of a trajectory (inverse of Eq. 9 with Eq. 10), phases
    unwrapped [rad]."""
    n1, n2, c = _check(K, e)
    th = np.asarray(theta, dtype=float)
    u = states[:, 0] - c * np.sin(th)
    v = (states[:, 1] - c * np.cos(th)) / n1
    p, q = states[:, 2], states[:, 3] / n2
    return np.column_stack([np.hypot(u, v), np.unwrap(np.arctan2(u, v)), np.hypot(p, q),
                            np.unwrap(np.arctan2(p, q))])


def compare_with_numerical(K: float, e: float, dpsi0: float = 0.5, dphi0: float = 0.5,
                           orbits: float = 50.0, step_deg: float = 1.0,
                           forms: Sequence[str] = ("printed", "corrected"),
                           window_orbits: float = 5.0) -> dict[str, Any]:
    """Fig. 2: Butenin's solution against the numerical one (compiled RK4) from an impulse at
    perigee, ``ψ0 = φ0 = 0``.

    For each form: the relative amplitude errors ``(mean osculating a of the numerical
    motion − a)/a`` (same for ``b``), the phase drifts ``ζ_num − ζ`` and ``η_num − η`` at
    the end [rad] (mean over the last orbit of the osculating phases), the ratio
    ``max|ψ|_num / max|ψ|_Butenin`` and the RMS errors of ``ψ`` and ``φ`` over the first
    ``window_orbits`` relative to the numerical peak. A tumbling case reports its tumble.
    """
    p = LibrationParams(K=K, e=e)
    x0 = np.array([0.0, dpsi0, 0.0, dphi0])
    tr = simulate(p, x0, orbits, step_deg=step_deg)
    out: dict[str, Any] = {"K": K, "e": e, "dpsi0": dpsi0, "dphi0": dphi0, "orbits": orbits,
                           "tumbled": tr.tumbled, "tumble_orbit": tr.tumble_orbit}
    if tr.tumbled:
        return out
    th, num = tr.theta, tr.states
    osc = osculating(th, num, K, e)
    per = samples_per_orbit(step_deg)
    last = slice(len(th) - per, len(th))
    win = th <= 2 * math.pi * window_orbits
    a0, b10, b0, b20 = initial_constants(x0, K, e)
    n1, n2, _ = _check(K, e)
    for form in forms:
        bt = solution(th, x0, K, e, form)
        r = rates(max(a0, 1e-12), max(b0, 1e-12), K, e, form)
        zeta = n1 * th + b10 + r.dbeta1 * th
        eta = n2 * th + b20 + r.dbeta2 * th
        out[form] = {
            "amplitude_error_psi": float((osc[:, 0].mean() - a0) / a0),
            "amplitude_error_phi": float((osc[:, 2].mean() - b0) / b0),
            "phase_drift_psi": float(np.mean(osc[last, 1] - zeta[last])),
            "phase_drift_phi": float(np.mean(osc[last, 3] - eta[last])),
            "max_psi_ratio": float(np.max(np.abs(num[:, 0])) / np.max(np.abs(bt[:, 0]))),
            "max_phi_ratio": float(np.max(np.abs(num[:, 2])) / np.max(np.abs(bt[:, 2]))),
            "rms_psi": float(np.sqrt(np.mean((num[win, 0] - bt[win, 0]) ** 2))
                             / np.max(np.abs(num[win, 0]))),
            "rms_phi": float(np.sqrt(np.mean((num[win, 2] - bt[win, 2]) ** 2))
                             / np.max(np.abs(num[win, 2]))),
        }
    return out

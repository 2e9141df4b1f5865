"""Equations of motion of the coupled pitch/roll librations (Eqs. 5, 21, 24–27), written once.

State ``x = [ψ, ψ', φ, φ']``: pitch [rad], pitch rate [rad per rad of true anomaly], roll
[rad], roll rate [rad/rad]. The independent variable is the true anomaly ``θ`` [rad].
Every other part of the package (propagators, environments, stability maps, figures)
calls :func:`derivatives`; scipy's DOP853 reference in :mod:`gym_libration.propagate`
calls it too, so only the integrator differs.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .orbit import b_fe, b_fe_ratio_cos
from .params import P_BFP, P_C1, P_E, P_K
from .trig import sincos


@njit(cache=True, inline="always")
def rhs(st: float, q: float, bfe: float, psi: float, dpsi: float, phi: float, dphi: float,
        K: float, e: float, C1: float, u1: float, u2: float) -> tuple[float, float, float, float]:
    """Right-hand side ``(ψ', ψ'', φ', φ'')`` of Eqs. 21 and 5b with flap torques (Eq. 24).

    Pitch (Eq. 21, control added as ``−(1+e cθ) u_1`` on the left side)::

        ψ''(1+e cθ) = 2e sθ(ψ'+1) + 2φ'(ψ'+1)(1+e cθ) tan φ − 3K sψ cψ
                      − B_fE(θ)(1+e cθ) cψ(|cψ| + C1 sψ)/cφ² + (1+e cθ) u_1

    Roll (Eq. 5b)::

        φ''(1+e cθ) = 2e sθ φ' − [(1+ψ')²(1+e cθ) + 3K cψ²] sφ cφ + (1+e cθ) u_2

    The orbital quantities are passed in so that a propagator can reuse them across
    stages and members: ``st = sin θ``, ``q = 1 + e cos θ``, ``bfe = B_fE(θ)``.

    :param u1: normalised pitch control torque [-] (already saturated).
    :param u2: normalised roll control torque [-] (already saturated).
    """
    spsi, cpsi = sincos(psi)
    sphi, cphi = sincos(phi)
    w = dpsi + 1.0
    aero = bfe * q * cpsi * (abs(cpsi) + C1 * spsi) / (cphi * cphi)
    ddpsi = (2.0 * e * st * w + 2.0 * dphi * w * q * sphi / cphi - 3.0 * K * spsi * cpsi
             - aero) / q + u1
    ddphi = (2.0 * e * st * dphi - (w * w * q + 3.0 * K * cpsi * cpsi) * sphi * cphi) / q + u2
    return dpsi, ddpsi, dphi, ddphi


@njit(cache=True)
def derivatives(theta: float, psi: float, dpsi: float, phi: float, dphi: float,
                p: np.ndarray, u1: float, u2: float) -> tuple[float, float, float, float]:
    """:func:`rhs` at true anomaly ``θ`` [rad] for the packed parameters ``p``."""
    e = p[P_E]
    st, ct = sincos(theta)
    return rhs(st, 1.0 + e * ct, b_fe(theta, p), psi, dpsi, phi, dphi,
               p[P_K], e, p[P_C1], u1, u2)


@njit(cache=True)
def equilibrium_pitch_printed(theta: float, p: np.ndarray) -> float:
    """Moving equilibrium as printed (Eq. 23) [rad]:
    ``ψ_e ≈ atan{[−B_fE(1+e cθ) + 2e sθ] / (3K + B_fE C1)}``."""
    e = p[P_E]
    bf = b_fe(theta, p)
    num = -bf * (1.0 + e * math.cos(theta)) + 2.0 * e * math.sin(theta)
    return math.atan(num / (3.0 * p[P_K] + bf * p[P_C1]))


#: Newton iterations of :func:`equilibrium_pitch` at most, and its step tolerance [rad].
EQ_MAX_ITER = 20
EQ_STEP_TOL = 1e-14


@njit(cache=True, inline="always")
def equilibrium_start(theta: float, p: np.ndarray) -> tuple[float, float, float]:
    """``(ψ, B_fE(1+e cθ), 2e sθ)``: the printed Eq. 23 at ``θ`` [rad] (Newton's start in
    :func:`equilibrium_pitch`, the exact root when ``e = 0``) and the two θ-terms of the
    equilibrium condition [-]."""
    e = p[P_E]
    st, ct = sincos(theta)
    q = 1.0 + e * ct
    bf = p[P_BFP] * b_fe_ratio_cos(ct, p)
    bq = bf * q
    f0 = 2.0 * e * st
    return math.atan((f0 - bq) / (3.0 * p[P_K] + bf * p[P_C1])), bq, f0


@njit(cache=True, inline="always")
def equilibrium_newton_step(psi: float, K: float, C1: float, bq: float, f0: float) -> float:
    """Newton step [rad] on ``3K sψ cψ + bq cψ(cψ + C1 sψ) − f0 = 0`` at ``ψ`` (subtract it);
    ``bq``, ``f0`` from :func:`equilibrium_start`. Branch-free (a batch loop vectorises)."""
    s, c = sincos(psi)
    s2 = 2.0 * s * c
    c2 = c * c - s * s
    f = 1.5 * K * s2 + bq * c * (c + C1 * s) - f0
    df = 3.0 * K * c2 + bq * (C1 * c2 - s2)
    return f / df


@njit(cache=True)
def equilibrium_pitch(theta: float, p: np.ndarray) -> float:
    """Exact quasi-static equilibrium pitch ``ψ_e(θ)`` [rad], the one the package uses.

    Root in ``|ψ| < π/2`` of Eq. 21 with ``ψ'' = ψ' = φ = 0``::

        3K sψ cψ + B_fE(1+e cθ) cψ(cψ + C1 sψ) − 2e sθ = 0

    solved by Newton's method started from the printed Eq. 23 (equal to it when ``e = 0``).
    """
    psi, bq, f0 = equilibrium_start(theta, p)
    if p[P_E] == 0.0:
        return psi
    for _ in range(EQ_MAX_ITER):
        step = equilibrium_newton_step(psi, p[P_K], p[P_C1], bq, f0)
        psi -= step
        if abs(step) < EQ_STEP_TOL:
            break
    return psi


@njit(cache=True)
def jacobi_integral(psi: float, dpsi: float, phi: float, dphi: float, p: np.ndarray) -> float:
    """Jacobi integral ``H`` of the uncontrolled circular-orbit motion (``e = 0``) [-]::

        H = ½(φ'² + ψ'² cφ²) − ½ cφ² + ½K(1 − 3 cψ² cφ²) + ½ B_f [ψ + sψ cψ + C1 sψ²]

    with ``B_f = B_fp`` (Eq. 22 at ``e = 0``), valid for ``|ψ| ≤ π/2``; constant along every
    uncontrolled trajectory of Eqs. 21/5b when ``e = 0``.
    """
    K = p[P_K]
    cphi2 = math.cos(phi) ** 2
    cpsi = math.cos(psi)
    spsi = math.sin(psi)
    return (0.5 * (dphi * dphi + dpsi * dpsi * cphi2) - 0.5 * cphi2
            + 0.5 * K * (1.0 - 3.0 * cpsi * cpsi * cphi2)
            + 0.5 * p[P_BFP] * (psi + spsi * cpsi + p[P_C1] * spsi * spsi))


def equilibrium_pitch_array(theta: np.ndarray, p: np.ndarray, printed: bool = False) -> np.ndarray:
    """``ψ_e(θ)`` over an array of true anomalies [rad]; ``printed=True`` uses Eq. 23 as printed."""
    f = equilibrium_pitch_printed if printed else equilibrium_pitch
    t = np.asarray(theta, dtype=float)
    return np.array([f(float(x), p) for x in t.ravel()]).reshape(t.shape)

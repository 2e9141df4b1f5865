"""Orbit-varying atmosphere: the aerodynamic coefficient ``B_fE(θ)`` and the flap bound ``τ_max(θ)``.

All functions are compiled with numba and read the packed parameter vector ``p``
(see :mod:`gym_libration.params`). ``θ`` is the true anomaly [rad] from perigee.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .params import P_BFP, P_E, P_N, P_RRP, P_TAU1, P_TAU2
from .trig import power


@njit(cache=True)
def b_fe_ratio(theta: float, p: np.ndarray) -> float:
    """``B_fE(θ)/B_fp`` (Eq. 22) [-]; see :func:`b_fe_ratio_cos`."""
    return b_fe_ratio_cos(math.cos(theta), p)


@njit(cache=True)
def b_fe_ratio_cos(c: float, p: np.ndarray) -> float:
    """``B_fE(θ)/B_fp`` (Eq. 22) [-]: density, speed and angular-rate variation along the orbit.

    ``B_fE/B_fp = h(θ)^n (1 + 2e cθ + e²)(1+e)² / (1+e cθ)⁴`` with
    ``h(θ) = [(1+e)/(1+e cθ) − R/r_p] / (1 − R/r_p)`` the altitude ratio ``(r−R)/(r_p−R)``.
    Equal to 1 at perigee and for every θ when ``e = 0``. ``c = cos θ``.
    """
    e = p[P_E]
    if e == 0.0:
        return 1.0
    q = 1.0 + e * c
    rrp = p[P_RRP]
    h = ((1.0 + e) / q - rrp) / (1.0 - rrp)
    q2 = q * q
    return power(h, p[P_N]) * (1.0 + 2.0 * e * c + e * e) * (1.0 + e) ** 2 / (q2 * q2)


@njit(cache=True)
def b_fe(theta: float, p: np.ndarray) -> float:
    """Aerodynamic coefficient along the orbit ``B_fE(θ)`` (Eq. 22) [-]."""
    return p[P_BFP] * b_fe_ratio(theta, p)


@njit(cache=True)
def tau_max(theta: float, p: np.ndarray) -> tuple[float, float]:
    """Flap torque bounds ``(τ_1,max(θ), τ_2,max(θ)) = (τ_i,max)_p · B_fE(θ)/B_fp`` (Eq. 27) [-]."""
    r = b_fe_ratio(theta, p)
    return p[P_TAU1] * r, p[P_TAU2] * r


@njit(cache=True)
def lift(a: float, code: float) -> float:
    """Flap lift curve ``L(a)``: torque fraction for a deflection fraction ``a ∈ [−1, 1]``.

    ``code`` is ``p[P_LIFT]``: 0 linear ``L(a) = a``, 1 sine ``L(a) = sin(πa/2)``.
    """
    if code == 1.0:
        return math.sin(0.5 * math.pi * a)
    return a


@njit(cache=True)
def lift_inverse(y: float, code: float) -> float:
    """Inverse lift curve: the deflection that gives torque fraction ``y ∈ [−1, 1]``."""
    if code == 1.0:
        return 2.0 / math.pi * math.asin(y)
    return y


def b_fe_array(theta: np.ndarray, p: np.ndarray) -> np.ndarray:
    """``B_fE(θ)`` of each entry of an array of true anomalies [-] (a Python loop over the
    compiled :func:`b_fe`; for plots and tests, not hot paths)."""
    return np.array([b_fe(float(t), p) for t in np.ravel(theta)]).reshape(np.shape(theta))

"""Flap control laws (Eqs. 24–27): one compiled law, used by the propagator and by the policies.

A law maps the deviation from the moving equilibrium and the rates to flap *deflections*
``a_i ∈ [−1, 1]``; the torque is then ``u_i = τ_i,max(θ) L(a_i)`` (Eq. 25–27), so the
commanded torque saturates at ``τ_i,max(θ)`` exactly as in the paper:

* none: ``a = 0``;
* velocity-proportional (the paper's, Eq. 24): ``u_i = −sat(μ_i q_i', τ_i,max(θ))``;
* saturated PD: ``u_i = −sat(kp_i (q_i − q_i,e) + kd_i q_i', τ_i,max(θ))`` with
  ``q_1,e = ψ_e(θ)`` and ``q_2,e = 0``;
* fixed: a given deflection pair (the environment's action, held over the interval);
* tracking PD: the saturated PD acting on the deviation from the reference motion
  (:mod:`gym_libration.reference`), ``u_1 = −sat(kp_1 (ψ − ψ_ref) + kd_1 (ψ' − ψ'_ref),
  τ_1,max(θ))``, roll as in the PD. It needs the reference, so it runs on the environment's
  observation (:class:`~gym_libration.benchmark.laws.TrackingPDController`), not inside the propagator.

The laws' policies (``predict`` on the observation, through the same compiled
:func:`law_deflection`) are in :mod:`gym_libration.benchmark.laws`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from . import observation as ob
from .checks import check_number
from .orbit import lift_inverse

CTRL_NONE, CTRL_PROPORTIONAL, CTRL_PD, CTRL_FIXED, CTRL_TRACKING_PD = 0, 1, 2, 3, 4
N_CTRL = 5


@njit(cache=True)
def _deflection(u: float, tau: float, lift_code: float) -> float:
    """Deflection producing the torque ``sat(u, τ)`` for bound ``τ`` [-]."""
    if tau <= 0.0:
        return 0.0
    y = min(1.0, max(-1.0, u / tau))
    return lift_inverse(y, lift_code)


@njit(cache=True)
def law_deflection(c: np.ndarray, dev_psi: float, dpsi: float, phi: float, dphi: float,
                   tau1: float, tau2: float, lift_code: float) -> tuple[float, float]:
    """Flap deflections ``(a_1, a_2)`` of the control law ``c`` (layout: code, gains…).

    :param dev_psi: pitch deviation from the moving equilibrium ``ψ − ψ_e(θ)`` [rad] (tracking
        PD: from the reference motion, ``ψ − ψ_ref(θ)``).
    :param dpsi: pitch rate ``ψ'`` [rad/rad] (tracking PD: ``ψ' − ψ'_ref(θ)``).
    :param phi: roll ``φ`` [rad].
    :param dphi: roll rate ``φ'`` [rad/rad].
    :param tau1: ``τ_1,max(θ)`` [-]. :param tau2: ``τ_2,max(θ)`` [-].
    """
    code = c[0]
    if code == CTRL_PROPORTIONAL:
        return (_deflection(-c[1] * dpsi, tau1, lift_code),
                _deflection(-c[2] * dphi, tau2, lift_code))
    if code == CTRL_PD or code == CTRL_TRACKING_PD:
        return (_deflection(-(c[1] * dev_psi + c[2] * dpsi), tau1, lift_code),
                _deflection(-(c[3] * phi + c[4] * dphi), tau2, lift_code))
    if code == CTRL_FIXED:
        return min(1.0, max(-1.0, c[1])), min(1.0, max(-1.0, c[2]))
    return 0.0, 0.0


@njit(cache=True)
def law_deflection_obs(c: np.ndarray, obs: np.ndarray, lift_code: float, out: np.ndarray) -> None:
    """:func:`law_deflection` for each row of a batch of observations (layout of
    :mod:`gym_libration.observation`), written into ``out`` of shape (N, 2)."""
    for i in range(obs.shape[0]):
        o = obs[i]
        ratio = o[ob.TAU_RATIO]
        if c[0] == CTRL_TRACKING_PD:
            dev, rate = o[ob.REF_PSI], o[ob.REF_DPSI]
        else:
            dev, rate = o[ob.DEV_PSI], o[ob.DPSI]
        a1, a2 = law_deflection(c, dev, rate, o[ob.PHI], o[ob.DPHI],
                                ratio * o[ob.TAU1_P], ratio * o[ob.TAU2_P], lift_code)
        out[i, 0] = a1
        out[i, 1] = a2


def _gain(name: str, v: float) -> None:
    check_number(name, v, 0.0, hi_open=True)


@dataclass(frozen=True)
class NoControl:
    """No flap deflection."""

    def as_array(self) -> np.ndarray:
        return np.array([CTRL_NONE, 0.0, 0.0, 0.0, 0.0])


@dataclass(frozen=True)
class Proportional:
    """The paper's velocity-proportional law (Eq. 24): ``u_i = −sat(μ_i q_i', τ_i,max(θ))``.

    :param mu1: pitch gain ``μ1`` [-]. :param mu2: roll gain ``μ2`` [-].
    """

    mu1: float = 1.0
    mu2: float = 1.0

    def __post_init__(self) -> None:
        _gain("mu1", self.mu1)
        _gain("mu2", self.mu2)

    def as_array(self) -> np.ndarray:
        return np.array([CTRL_PROPORTIONAL, self.mu1, self.mu2, 0.0, 0.0])


@dataclass(frozen=True)
class PD:
    """Saturated PD law about the moving equilibrium:
    ``u_i = −sat(kp_i (q_i − q_i,e) + kd_i q_i', τ_i,max(θ))``.

    :param kp1: pitch stiffness gain [-]. :param kd1: pitch rate gain [-].
    :param kp2: roll stiffness gain [-]. :param kd2: roll rate gain [-].
    """

    kp1: float = 0.0
    kd1: float = 1.0
    kp2: float = 0.0
    kd2: float = 1.0

    def __post_init__(self) -> None:
        for k in ("kp1", "kd1", "kp2", "kd2"):
            _gain(k, getattr(self, k))

    def as_array(self) -> np.ndarray:
        return np.array([CTRL_PD, self.kp1, self.kd1, self.kp2, self.kd2])


@dataclass(frozen=True)
class TrackingPD(PD):
    """Saturated PD law about the reference motion (the forced periodic libration):
    ``u_1 = −sat(kp_1 (ψ − ψ_ref) + kd_1 (ψ' − ψ'_ref), τ_1,max(θ))``,
    ``u_2 = −sat(kp_2 φ + kd_2 φ', τ_2,max(θ))``. Observation-based only
    (:class:`TrackingPDController`); ``simulate`` refuses it.
    """

    def as_array(self) -> np.ndarray:
        return np.array([CTRL_TRACKING_PD, self.kp1, self.kd1, self.kp2, self.kd2])


@dataclass(frozen=True)
class FixedDeflection:
    """Constant deflections ``(a_1, a_2)`` [-], finite, clipped to ``[−1, 1]``."""

    a1: float = 0.0
    a2: float = 0.0

    def __post_init__(self) -> None:
        check_number("a1", self.a1)
        check_number("a2", self.a2)

    def as_array(self) -> np.ndarray:
        return np.array([CTRL_FIXED, self.a1, self.a2, 0.0, 0.0])


ControlLaw = NoControl | Proportional | PD | FixedDeflection

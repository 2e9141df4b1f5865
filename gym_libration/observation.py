"""Observation layout of the libration environments (shared by the env, the vector env and
the policies).

=====  ==================  =========================================================
index  name                meaning [unit]
=====  ==================  =========================================================
0      ``DEV_PSI``         pitch deviation from the moving equilibrium ``ψ − ψ_e(θ)`` [rad]
1      ``DPSI``            pitch rate ``ψ'`` [rad per rad of true anomaly]
2      ``PHI``             roll ``φ`` [rad]
3      ``DPHI``            roll rate ``φ'`` [rad/rad]
4      ``COS_TH``          ``cos θ`` (orbital phase) [-]
5      ``SIN_TH``          ``sin θ`` [-]
6      ``TAU_RATIO``       ``τ_max(θ)/τ_max,p = B_fE(θ)/B_fp`` (Eq. 27) [-]
7      ``TAU1_P``          pitch flap bound at perigee ``(τ_1,max)_p`` [-]
8      ``TAU2_P``          roll flap bound at perigee ``(τ_2,max)_p`` [-]
9      ``K``               inertia parameter [-]
10     ``E``               eccentricity [-]
11     ``BFP``             aerodynamic coefficient at perigee [-]
=====  ==================  =========================================================

The parameters (7–11) are always present, constant within an episode, so that one
layout serves fixed and randomized parameters alike and the state is Markov.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .dynamics import equilibrium_pitch
from .orbit import b_fe_ratio
from .params import P_BFP, P_E, P_K, P_TAU1, P_TAU2

DEV_PSI, DPSI, PHI, DPHI, COS_TH, SIN_TH, TAU_RATIO, TAU1_P, TAU2_P, K, E, BFP = range(12)
OBS_DIM = 12
NAMES = ("psi_minus_psi_e", "dpsi", "phi", "dphi", "cos_theta", "sin_theta", "tau_ratio",
         "tau1_max_p", "tau2_max_p", "K", "e", "B_fp")

@njit(cache=True)
def observe(theta: float, x: np.ndarray, p: np.ndarray, out: np.ndarray) -> float:
    """Fill ``out`` (length ``OBS_DIM``) with the observation; return ``ψ_e(θ)`` [rad]."""
    psi_e = equilibrium_pitch(theta, p)
    out[DEV_PSI] = x[0] - psi_e
    out[DPSI] = x[1]
    out[PHI] = x[2]
    out[DPHI] = x[3]
    out[COS_TH] = math.cos(theta)
    out[SIN_TH] = math.sin(theta)
    out[TAU_RATIO] = b_fe_ratio(theta, p)
    out[TAU1_P] = p[P_TAU1]
    out[TAU2_P] = p[P_TAU2]
    out[K] = p[P_K]
    out[E] = p[P_E]
    out[BFP] = p[P_BFP]
    return psi_e

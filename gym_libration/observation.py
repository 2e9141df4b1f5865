"""Observation layout of the libration environments (shared by the env, the vector env and
the policies).

=====  ==================  =========================================================
index  name                meaning [unit]
=====  ==================  =========================================================
0      ``DEV_PSI``         pitch deviation from the moving equilibrium ``ψ − ψ_e(θ)`` [rad]
1      ``DPSI``            pitch rate ``ψ'`` [rad per rad of true anomaly]
2      ``PHI``             roll ``φ`` [rad]
3      ``DPHI``            roll rate ``φ'`` [rad/rad]
4      ``COS_TH``          ``cos θ`` (orbital phase) [-]; ``e cos θ`` with the eccentric
                           phase observation
5      ``SIN_TH``          ``sin θ`` [-]; ``e sin θ`` with the eccentric phase observation
6      ``TAU_RATIO``       ``τ_max(θ)/τ_max,p = B_fE(θ)/B_fp`` (Eq. 27) [-]
7      ``TAU1_P``          pitch flap bound at perigee ``(τ_1,max)_p`` [-]
8      ``TAU2_P``          roll flap bound at perigee ``(τ_2,max)_p`` [-]
9      ``K``               inertia parameter [-]
10     ``E``               eccentricity [-]
11     ``BFP``             aerodynamic coefficient at perigee [-]
12     ``REF_PSI``         pitch deviation from the reference motion ``ψ − ψ_ref(θ)`` [rad]
13     ``REF_DPSI``        pitch-rate deviation from it ``ψ' − ψ'_ref(θ)`` [rad/rad]
14–17  ``CYC_*``           change of ``(ψ, ψ', φ, φ')`` over the last orbit (names
                           ``cycle_psi_angle``, ``cycle_psi_rate``, ``cycle_phi_*``),
                           ``x(θ) − x(θ − 2π)`` (before one orbit has passed: ``x − x_ref``)
                           [rad, rad/rad]; 0 with ``cycle_observation="off"``
=====  ==================  =========================================================

The reference motion (12–13) is the forced periodic libration of the uncontrolled satellite
(:mod:`gym_libration.reference`), the motion the satellite can reach and keep with zero
deflection. The change over the last orbit (14–17) tells whether the motion has become
2π-periodic, which is what the damping metric calls settled; the default reward is a
function of these.

The phase (4–5) has two forms, an env keyword (``phase_observation``): ``"angle"`` (the
default, ``cos θ``, ``sin θ``) and ``"eccentric"`` (``e cos θ``, ``e sin θ``, names
``e_cos_theta``, ``e_sin_theta``). The phase enters the dynamics only through these products
(Eqs. 5, 21, 22: ``1 + e cos θ`` and ``e sin θ``; ``B_fE(θ)/B_fp`` (6) and ``ψ_e(θ)`` are
functions of ``e cos θ`` too), so in a circular orbit the eccentric form is zero and a policy
reading it cannot answer a phase that changes nothing. Policies see the default form and
convert it to the one they were trained on (:func:`convert`, from the layout their
``config.yml`` records).

The change over the last orbit (14–17) has two forms too (``cycle_observation``): ``"orbit"``
(the default) and ``"off"`` (the four entries 0, names ``off_cycle_*``). At one orbit after
the start the entries jump, from ``x − x_ref`` to ``x − x(θ0)``, the change since the start:
in a circular orbit that is the size of the initial motion however settled the satellite is,
and a policy that reads them answers the jump (the from-scratch PPO of 0.5.7 kicked the
satellite out of the band there). The reward reads the entries before the form is applied,
so its periodic settling test is the same in both forms.

The parameters (7–11) are always present, constant within an episode, so that one layout
serves fixed and randomized parameters alike. Every entry is clipped to the
observation space's finite bounds (angles ±π, roll ±π/2, rates ±``RATE_BOUND``).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .dynamics import equilibrium_pitch
from .orbit import b_fe_ratio
from .params import P_BFP, P_E, P_K, P_TAU1, P_TAU2

(DEV_PSI, DPSI, PHI, DPHI, COS_TH, SIN_TH, TAU_RATIO, TAU1_P, TAU2_P, K, E, BFP, REF_PSI, REF_DPSI,
 CYC_PSI, CYC_DPSI, CYC_PHI, CYC_DPHI) = range(18)
OBS_DIM = 18
NAMES = ("psi_minus_psi_e", "dpsi", "phi", "dphi", "cos_theta", "sin_theta", "tau_ratio",
         "tau1_max_p", "tau2_max_p", "K", "e", "B_fp", "psi_minus_psi_ref", "dpsi_minus_dpsi_ref",
         "cycle_psi_angle", "cycle_psi_rate", "cycle_phi_angle", "cycle_phi_rate")
#: The forms of the phase entries (4, 5), the env keyword ``phase_observation``: their names.
PHASE_FORMS = {"angle": ("cos_theta", "sin_theta"), "eccentric": ("e_cos_theta", "e_sin_theta")}
#: Names of earlier releases → today's (0.4.0: the change of ψ over the last orbit was
#: ``cycle_dpsi_*``, "dpsi" being the pitch *rate* of entry 1); a recorded layout is read
#: through this map (:func:`same_layout`), so models saved before a rename still load.
RENAMED = {"cycle_dpsi_angle": "cycle_psi_angle", "cycle_dpsi_rate": "cycle_psi_rate"}
#: The forms of the change over the last orbit (14–17), the env keyword
#: ``cycle_observation``: their names (``"off"``: the entries are 0).
CYCLE_FORMS = {"orbit": NAMES[CYC_PSI:], "off": tuple(f"off_{n}" for n in NAMES[CYC_PSI:])}
#: The env keywords that choose an observation form, each with its forms (the default
#: first): what a policy trained on a form records and converts the default observation to.
OBSERVATION_FORMS = {"phase_observation": tuple(PHASE_FORMS), "cycle_observation": tuple(CYCLE_FORMS)}
#: The default form of each keyword of :data:`OBSERVATION_FORMS`.
DEFAULT_FORMS = {k: v[0] for k, v in OBSERVATION_FORMS.items()}


def names(phase: str = "angle", cycle: str = "orbit") -> tuple[str, ...]:
    """The entries' names with the phase entries in form ``phase`` (:data:`PHASE_FORMS`) and
    the change over the last orbit in form ``cycle`` (:data:`CYCLE_FORMS`)."""
    return NAMES[:COS_TH] + PHASE_FORMS[phase] + NAMES[SIN_TH + 1:CYC_PSI] + CYCLE_FORMS[cycle]


def layout(phase: str = "angle", cycle: str = "orbit") -> dict:
    """The observation layout, as every saved model's ``config.yml`` records it:
    ``{"dim": OBS_DIM, "names": [...]}`` (the entries in forms ``phase`` and ``cycle``)."""
    return {"dim": OBS_DIM, "names": list(names(phase, cycle))}


def layout_forms(recorded: dict) -> dict[str, str] | None:
    """The forms (``{"phase_observation": …, "cycle_observation": …}``) of a recorded layout
    (``config.yml``'s ``observation``), names of earlier releases (:data:`RENAMED`) read as
    today's; None when it is not one of today's layouts."""
    if recorded.get("dim") != OBS_DIM:
        return None
    got = [RENAMED.get(n, n) for n in recorded.get("names", [])]
    return next(({"phase_observation": phase, "cycle_observation": cycle}
                 for phase in PHASE_FORMS for cycle in CYCLE_FORMS
                 if got == list(names(phase, cycle))), None)


def layout_phase(recorded: dict) -> str | None:
    """The phase form (a key of :data:`PHASE_FORMS`) of a recorded layout (:func:`layout_forms`);
    None when it is not one of today's layouts."""
    forms = layout_forms(recorded)
    return None if forms is None else forms["phase_observation"]


def same_layout(recorded: dict) -> bool:
    """Whether a recorded layout is one of today's (any form)."""
    return layout_forms(recorded) is not None


def scale_phase(obs: np.ndarray) -> None:
    """In place: the phase entries of observations ``obs`` (..., OBS_DIM) multiplied by their
    eccentricity (entry ``E``): the ``"eccentric"`` form from the ``"angle"`` one."""
    obs[..., COS_TH] *= obs[..., E]
    obs[..., SIN_TH] *= obs[..., E]


def zero_cycle(obs: np.ndarray) -> None:
    """In place: the change over the last orbit (14–17) of observations ``obs`` (...,
    OBS_DIM) set to 0: the ``"off"`` cycle form from the ``"orbit"`` one."""
    obs[..., CYC_PSI:] = 0.0


def to_forms(obs: np.ndarray, phase: str, cycle: str) -> None:
    """In place: observations ``obs`` (..., OBS_DIM) of the default forms (``"angle"``,
    ``"orbit"``) in forms ``phase`` and ``cycle`` (the phase entries scaled for
    ``"eccentric"``, the cycle entries 0 for ``"off"``)."""
    if phase == "eccentric":
        scale_phase(obs)
    if cycle == "off":
        zero_cycle(obs)


def convert(obs: np.ndarray, phase: str, cycle: str = "orbit") -> np.ndarray:
    """Observations ``obs`` (..., OBS_DIM) of the default forms in forms ``phase`` and
    ``cycle`` (:func:`to_forms`): ``obs`` itself for the defaults, else a converted copy."""
    if phase == "angle" and cycle == "orbit":
        return obs
    out = np.array(obs, dtype=np.float32)
    to_forms(out, phase, cycle)
    return out


#: Bound of the observed rates and rate deviations [rad/rad] (a faster satellite tumbles).
RATE_BOUND = 20.0
#: Angle-type and rate-type entries (clipped to ±π and ±RATE_BOUND; roll to ±π/2).
ANGLES = (DEV_PSI, REF_PSI, CYC_PSI, CYC_PHI)
RATES = (DPSI, DPHI, REF_DPSI, CYC_DPSI, CYC_DPHI)


@njit(cache=True, inline="always")
def _clip(v: float, b: float) -> float:
    """``v`` clipped to ``[−b, b]``: ±inf to the bound of its sign, NaN to ``+b``."""
    if v != v:  # NaN: a blown-up state (it terminates as tumbled)
        return b
    return min(b, max(-b, v))


@njit(cache=True, inline="always")
def observe_scalars(theta: float, x: np.ndarray, p: np.ndarray, r0: float, r1: float, q0: float,
                    q1: float, q2: float, q3: float, out: np.ndarray) -> float:
    """:func:`observe` with the reference ``(r0, r1)`` and the earlier state ``(q0 … q3)`` as
    scalars (the vector env's kernel: no array views of the shared buffers, whose reference
    counts the threads would otherwise contend for)."""
    psi_e = equilibrium_pitch(theta, p)
    observe_terms(psi_e, math.cos(theta), math.sin(theta), b_fe_ratio(theta, p), x, p, r0, r1,
                  q0, q1, q2, q3, out)
    return psi_e


@njit(cache=True, inline="always")
def observe_terms(psi_e: float, cos_th: float, sin_th: float, ratio: float, x: np.ndarray,
                  p: np.ndarray, r0: float, r1: float, q0: float, q1: float, q2: float,
                  q3: float, out: np.ndarray) -> None:
    """:func:`observe_scalars` given the θ-terms: ``ψ_e(θ)`` [rad], ``cos θ``, ``sin θ`` and
    ``B_fE(θ)/B_fp`` [-] (the vector env's kernel has them from the step)."""
    pi = math.pi
    out[DEV_PSI] = _clip(x[0] - psi_e, pi)
    out[DPSI] = _clip(x[1], RATE_BOUND)
    out[PHI] = _clip(x[2], 0.5 * pi)
    out[DPHI] = _clip(x[3], RATE_BOUND)
    out[COS_TH] = cos_th
    out[SIN_TH] = sin_th
    out[TAU_RATIO] = ratio
    out[TAU1_P] = p[P_TAU1]
    out[TAU2_P] = p[P_TAU2]
    out[K] = p[P_K]
    out[E] = p[P_E]
    out[BFP] = p[P_BFP]
    out[REF_PSI] = _clip(x[0] - r0, pi)
    out[REF_DPSI] = _clip(x[1] - r1, RATE_BOUND)
    out[CYC_PSI] = _clip(x[0] - q0, pi)
    out[CYC_DPSI] = _clip(x[1] - q1, RATE_BOUND)
    out[CYC_PHI] = _clip(x[2] - q2, pi)
    out[CYC_DPHI] = _clip(x[3] - q3, RATE_BOUND)


@njit(cache=True)
def observe(theta: float, x: np.ndarray, p: np.ndarray, ref: np.ndarray, prev: np.ndarray,
            out: np.ndarray) -> float:
    """Fill ``out`` (length ``OBS_DIM``) with the observation of state ``x`` at ``θ``; return
    ``ψ_e(θ)`` [rad].

    :param ref: ``(ψ_ref, ψ'_ref)`` of the reference motion at this phase [rad, rad/rad].
    :param prev: the state one orbit earlier (or the reference before one orbit has passed).
    """
    return observe_scalars(theta, x, p, ref[0], ref[1], prev[0], prev[1], prev[2], prev[3], out)

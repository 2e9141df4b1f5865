"""The reward of the libration envs, in one home: its forms, the checks of its keywords, the
packed weights, its components and their sum.

Both envs read the reward from here the same way: :func:`reward_terms` (compiled, called by
the step kernels of :mod:`gym_libration.envs.step`) writes each component into its slot of
the step output and the reward, the sum of the form's components in the order of
:data:`REWARD_COMPONENTS`, into :data:`O_REWARD`;
:class:`~gym_libration.envs.libration.LibrationEnv` and
:class:`~gym_libration.envs.vector.LibrationVectorEnv` take ``info["rewards"]`` from those
slots by :data:`REWARD_COMPONENTS` and the reward from :data:`O_REWARD`. Adding a term is:
its slot and name here, its line in :func:`reward_terms` and, if it has a weight, its entry of
:data:`REWARD_KEYWORDS` (and the env keyword, in :data:`gym_libration.defaults.ENV_KWARGS`).

Reward of one interval ``[θ, θ + h]``, ``reward="min_time"`` (default; components in
``info["rewards"]``)::

    r_time    = −h/2π   unless the end state x' is settled:
                        |x' − x_ref| ≤ band  (the reference motion), or, for e > 0,
                        |x' − x(θ + h − 2π)| ≤ band  (2π-periodic: any limit cycle)
    r_shaping = γ Φ(x') − Φ(x),   Φ(x) = −w · (√(d² + δ²) − δ),  d = min(|x − x_ref|₂, d_cap)
    r_action  = −(h/2π) · c_a · (a_1² + a_2²)
    r_tumble  = −P   on the interval where |ψ| or |φ| passes π/2, else 0

``band`` is the damping metric's (0.02 rad, 0.02 rad/rad, :mod:`gym_libration.metrics`), so
the undiscounted time term is minus the time spent unsettled, in orbits: the metric's damping
time, which counts any periodic motion (the tuned PD's limit cycle too) as settled. Φ is a
potential (Ng, Harada & Russell 1999): the shaping does not change the optimal policy, and
gives a dense signal toward the reference motion. With the knee δ = 0 (default) Φ is a cone,
−w·d, whose pull toward the reference has the same size however close the state is; δ > 0
rounds its tip (pseudo-Huber: ≈ −w d²/2δ within δ, ≈ −w(d − δ) beyond), so that the pull
fades in the band. Every term is bounded: ``|r_time| ≤ h/2π``, ``|r_shaping| ≤ w·d_cap`` (the
knee only lowers |Φ|), so a tumbling step costs at most ``P + w·d_cap + h/2π (1 + 2c_a)``.

``reward="legacy"`` (the reward of earlier releases, now computed on the clipped observation
so that it stays bounded)::

    r_state  = −(h/2π) · (√(w_a (Δψ² + φ²) + w_r (ψ'² + φ'²) + δ²) − δ),   Δψ = ψ − ψ_e(θ)
    r_action, r_tumble as above
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..checks import check_number
from ..integrators import AXIS_NONE
from ..observation import CYC_DPHI, CYC_DPSI, CYC_PHI, CYC_PSI, DEV_PSI, DPHI, DPSI, PHI, REF_DPSI, REF_PSI
from ..params import P_E

#: Reward forms (``reward=`` keyword of the envs), with their codes in ``rw[RW_FORM]``.
REWARDS = ("min_time", "legacy")
REWARD_MIN_TIME, REWARD_LEGACY = range(2)

#: Reward-weight vector layout: form, angle and rate weights and pseudo-Huber knee (legacy),
#: action cost, tumble penalty, settling band on angles and rates, shaping weight, shaping
#: discount γ, shaping distance cap, shaping knee.
(RW_FORM, RW_ANGLE, RW_RATE, RW_DELTA, RW_ACTION, RW_TUMBLE, RW_TOL, RW_RATE_TOL, RW_SHAPING,
 RW_GAMMA, RW_DCAP, RW_KNEE) = range(12)
N_RW = 12

#: The reward keywords of the envs, each with its slot of the weight vector and its allowed
#: range ``(low, high, low_open)`` (closed at ``high``), in the order :func:`reward_weights`
#: checks them. The units: ``w_angle``, ``w_rate`` [1/rad², 1/(rad/rad)²], ``huber_delta``
#: [rad], ``action_cost`` [-], ``tumble_penalty`` [-], ``shaping_weight`` [1/rad],
#: ``shaping_gamma`` [-], ``shaping_cap`` [rad], ``shaping_knee`` [rad], ``band_tol`` [rad],
#: ``band_rate_tol`` [rad/rad].
REWARD_KEYWORDS: dict[str, tuple[int, float, float, bool]] = {
    "w_angle": (RW_ANGLE, 0.0, 1e6, False),
    "w_rate": (RW_RATE, 0.0, 1e6, False),
    "huber_delta": (RW_DELTA, 0.0, 1e3, True),
    "action_cost": (RW_ACTION, 0.0, 1e3, False),
    "tumble_penalty": (RW_TUMBLE, 0.0, 1e6, False),
    "shaping_weight": (RW_SHAPING, 0.0, 1e3, False),
    "shaping_gamma": (RW_GAMMA, 0.0, 1.0, False),
    "shaping_cap": (RW_DCAP, 0.0, 10.0, True),
    "shaping_knee": (RW_KNEE, 0.0, 10.0, False),
    "band_tol": (RW_TOL, 0.0, 1.0, True),
    "band_rate_tol": (RW_RATE_TOL, 0.0, 1.0, True),
}
#: ``action_cost`` when it is not given (``None``), per form.
DEFAULT_ACTION_COST = {"min_time": 0.0, "legacy": 0.01}
#: The reward keywords that only one form reads, per form (the others, ``action_cost`` and
#: ``tumble_penalty``, weigh the terms both forms have): under the other form they would be
#: ignored, so the envs refuse them (:func:`gym_libration.envs.inputs.check_combinations`).
FORM_KEYWORDS: dict[str, tuple[str, ...]] = {
    "min_time": ("shaping_weight", "shaping_gamma", "shaping_cap", "shaping_knee", "band_tol",
                 "band_rate_tol"),
    "legacy": ("w_angle", "w_rate", "huber_delta"),
}

#: Slots of the reward components at the head of the step output (the rest of the layout is
#: :mod:`gym_libration.envs.step`'s), then the reward itself, their sum.
(O_R_TIME, O_R_SHAPING, O_R_STATE, O_R_ACTION, O_R_TUMBLE, O_REWARD) = range(6)
#: Slots the reward writes: the step output's layout continues from here.
N_REWARD_OUT = 6
#: The components of ``info["rewards"]`` of each form, with their output slots, in the order
#: of the sum.
REWARD_COMPONENTS: dict[str, tuple[tuple[str, int], ...]] = {
    "min_time": (("time", O_R_TIME), ("shaping", O_R_SHAPING), ("action", O_R_ACTION),
                 ("tumble", O_R_TUMBLE)),
    "legacy": (("state", O_R_STATE), ("action", O_R_ACTION), ("tumble", O_R_TUMBLE)),
}
# the summed slots of each form, as compile-time constants of reward_terms
_MIN_TIME_SLOTS = tuple(slot for _, slot in REWARD_COMPONENTS["min_time"])
_LEGACY_SLOTS = tuple(slot for _, slot in REWARD_COMPONENTS["legacy"])

_TWO_PI = 2.0 * math.pi


def check_reward(reward: str) -> int:
    """The code of the reward form ``reward`` (``rw[RW_FORM]``); ValueError unless it is one of
    :data:`REWARDS`."""
    if reward not in REWARDS:
        raise ValueError(f"reward must be one of {list(REWARDS)}, got {reward!r}")
    return REWARDS.index(reward)


def reward_weights(reward: str, **weights: float | None) -> np.ndarray:
    """The packed weight vector (layout ``RW_*``) of the reward form ``reward`` and the reward
    keywords ``weights`` (every key of :data:`REWARD_KEYWORDS`; ``action_cost`` ``None``: the
    form's :data:`DEFAULT_ACTION_COST`). ValueError naming the field and its range for a
    value outside :data:`REWARD_KEYWORDS`, TypeError for a missing or unknown keyword."""
    form = check_reward(reward)
    missing = sorted(set(REWARD_KEYWORDS) - set(weights))
    unknown = sorted(set(weights) - set(REWARD_KEYWORDS))
    if missing or unknown:
        raise TypeError(f"reward_weights: missing {missing}, unknown {unknown} keyword(s)")
    if weights["action_cost"] is None:
        weights = {**weights, "action_cost": DEFAULT_ACTION_COST[reward]}
    rw = np.zeros(N_RW)
    rw[RW_FORM] = form
    for name, (slot, lo, hi, lo_open) in REWARD_KEYWORDS.items():
        rw[slot] = check_number(name, weights[name], lo, hi, lo_open=lo_open)
    return rw


@njit(cache=True, inline="always")
def potential(x0: float, x1: float, x2: float, x3: float, r0: float, r1: float,
              rw: np.ndarray) -> float:
    """Φ(x) = −w · (√(d² + δ²) − δ), d = min(|x − x_ref|₂, d_cap), knee δ ≥ 0 (δ = 0: −w·d;
    0 for the legacy reward) [-], for the state ``(x0 … x3)`` [rad, rad/rad] and the
    reference ``(r0, r1, 0, 0)``."""
    if rw[RW_FORM] != REWARD_MIN_TIME:
        return 0.0
    d0 = x0 - r0
    d1 = x1 - r1
    d = math.sqrt(d0 * d0 + d1 * d1 + x2 * x2 + x3 * x3)
    if not (d < rw[RW_DCAP]):  # also NaN
        d = rw[RW_DCAP]
    knee = rw[RW_KNEE]
    if knee > 0.0:
        d = math.sqrt(d * d + knee * knee) - knee
    return -rw[RW_SHAPING] * d


@njit(cache=True, inline="always")
def reward_terms(axis: int, x: np.ndarray, p: np.ndarray, a1: float, a2: float, h: float,
                 rw: np.ndarray, r0: float, r1: float, phi0: float, obs: np.ndarray,
                 out: np.ndarray) -> float:
    """The reward of one control interval (the module docstring's equations) into ``out``:
    every component's slot (0 where the form has no such term) and :data:`O_REWARD`, the sum
    of the form's components in the order of :data:`REWARD_COMPONENTS`.

    :param axis: tumble axis of the interval (``AXIS_NONE``: none).
    :param x: end state ``[ψ, ψ', φ, φ']`` [rad, rad/rad]. :param p: packed parameters.
    :param a1: clipped pitch flap deflection [-]. :param a2: roll [-].
    :param h: control interval [rad]. :param rw: reward weights (layout ``RW_*``).
    :param r0: reference ψ_ref at the end [rad]. :param r1: ψ'_ref [rad/rad].
    :param phi0: the potential Φ of the start state.
    :param obs: the observation of the end state (layout of :mod:`gym_libration.observation`).
    :returns: the potential Φ of the end state (the next interval's ``phi0``).
    """
    frac = h / _TWO_PI
    phi = 0.0
    out[O_R_ACTION] = -frac * rw[RW_ACTION] * (a1 * a1 + a2 * a2)
    out[O_R_TUMBLE] = -rw[RW_TUMBLE] if axis != AXIS_NONE else 0.0
    total = 0.0
    if rw[RW_FORM] == REWARD_MIN_TIME:
        tol = rw[RW_TOL]
        rtol = rw[RW_RATE_TOL]
        on_ref = (abs(obs[REF_PSI]) <= tol and abs(obs[REF_DPSI]) <= rtol
                  and abs(obs[PHI]) <= tol and abs(obs[DPHI]) <= rtol)
        periodic = (p[P_E] != 0.0 and abs(obs[CYC_PSI]) <= tol and abs(obs[CYC_DPSI]) <= rtol
                    and abs(obs[CYC_PHI]) <= tol and abs(obs[CYC_DPHI]) <= rtol)
        settled = axis == AXIS_NONE and (on_ref or periodic)
        out[O_R_TIME] = 0.0 if settled else -frac
        phi = potential(x[0], x[1], x[2], x[3], r0, r1, rw)
        out[O_R_SHAPING] = rw[RW_GAMMA] * phi - phi0
        out[O_R_STATE] = 0.0
        for slot in _MIN_TIME_SLOTS:
            total += out[slot]
    else:
        dev = obs[DEV_PSI]
        q = (rw[RW_ANGLE] * (dev * dev + obs[PHI] * obs[PHI])
             + rw[RW_RATE] * (obs[DPSI] * obs[DPSI] + obs[DPHI] * obs[DPHI]))
        d = rw[RW_DELTA]
        out[O_R_STATE] = -frac * (math.sqrt(q + d * d) - d)
        out[O_R_TIME] = 0.0
        out[O_R_SHAPING] = 0.0
        for slot in _LEGACY_SLOTS:
            total += out[slot]
    out[O_REWARD] = total
    return phi

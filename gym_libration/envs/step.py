"""The environment's transition, compiled: integrate one control interval, observe, reward.

One call of :func:`step_member` advances one satellite by one control interval ``h`` with the
flap deflections held (RK4, :func:`gym_libration.propagate.rk4_step`, the same step
``simulate`` takes), checks for tumbling (the propagator's criterion), fills the observation
(:func:`gym_libration.observation.observe`) and the reward components. :func:`step_batch` does
it for N satellites in one parallel call (the native vector env). Nothing here restates the
equations of motion.

Reward of one interval ``[θ, θ + h]`` (components in ``info["rewards"]``)::

    r_state  = −(h/2π) · (√(w_a (Δψ² + φ²) + w_r (ψ'² + φ'²) + δ²) − δ)
    r_action = −(h/2π) · c_a · (a_1² + a_2²)
    r_tumble = −P   on the interval where |ψ| or |φ| passes π/2, else 0

with ``Δψ = ψ − ψ_e(θ)`` at the end of the interval (a right Riemann sum of the integral over
true anomaly, in orbits). ``r_state`` is a pseudo-Huber penalty on the weighted distance
from the moving equilibrium: linear (steep) down to the knee ``δ``, so that killing a small
residual still pays, unlike a quadratic whose gradient vanishes in the damping band.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from ..observation import DEV_PSI, DPHI, DPSI, PHI, observe
from ..orbit import b_fe_ratio, lift
from ..params import P_BFP, P_C1, P_E, P_K, P_LIFT, P_TAU1, P_TAU2
from ..propagate import AXIS_NONE, CHUNK, _rk4, orbit_factors, rk4_step, tumble_check

#: Reward-weight vector layout: angle weight, rate weight, pseudo-Huber knee, action cost,
#: tumble penalty.
RW_ANGLE, RW_RATE, RW_DELTA, RW_ACTION, RW_TUMBLE = range(5)
N_RW = 5
#: Output layout of one step: reward components, torques applied over the interval,
#: τ_max at the start of the interval, ψ_e at its end, tumble axis and sign.
O_R_STATE, O_R_ACTION, O_R_TUMBLE, O_U1, O_U2, O_TAU1, O_TAU2, O_PSI_E, O_AXIS, O_SIGN = range(10)
N_OUT = 10

#: Bound of the observed rates [rad/rad] (the observation space's; a faster satellite tumbles).
RATE_BOUND = 20.0

_TWO_PI = 2.0 * math.pi


@njit(cache=True, inline="always")
def _begin(theta: float, p: np.ndarray, a1: float, a2: float, out: np.ndarray) -> tuple:
    """Torques held over the interval (Eq. 25–27) into ``out``; return the clipped deflections
    and ``t_i = (τ_i,max)_p L(a_i)``."""
    a1 = min(1.0, max(-1.0, a1))
    a2 = min(1.0, max(-1.0, a2))
    r = b_fe_ratio(theta, p)
    t1 = p[P_TAU1] * lift(a1, p[P_LIFT])
    t2 = p[P_TAU2] * lift(a2, p[P_LIFT])
    out[O_TAU1] = p[P_TAU1] * r
    out[O_TAU2] = p[P_TAU2] * r
    out[O_U1] = t1 * r
    out[O_U2] = t2 * r
    return a1, a2, t1, t2


@njit(cache=True, inline="always")
def _finish(theta_end: float, x: np.ndarray, p: np.ndarray, a1: float, a2: float, h: float,
            rw: np.ndarray, obs: np.ndarray, out: np.ndarray) -> None:
    """Tumble check, observation and reward of the end state ``x`` at ``θ + h``."""
    axis, sign = tumble_check(x[0], x[2])
    psi_e = observe(theta_end, x, p, obs)
    # A tumbled end state may sit just past the bounds of the observation space.
    obs[DEV_PSI] = min(math.pi, max(-math.pi, obs[DEV_PSI]))
    obs[PHI] = min(0.5 * math.pi, max(-0.5 * math.pi, obs[PHI]))
    obs[DPSI] = min(RATE_BOUND, max(-RATE_BOUND, obs[DPSI]))
    obs[DPHI] = min(RATE_BOUND, max(-RATE_BOUND, obs[DPHI]))
    dev = x[0] - psi_e
    q = rw[RW_ANGLE] * (dev * dev + x[2] * x[2]) + rw[RW_RATE] * (x[1] * x[1] + x[3] * x[3])
    d = rw[RW_DELTA]
    frac = h / _TWO_PI
    out[O_R_STATE] = -frac * (math.sqrt(q + d * d) - d)
    out[O_R_ACTION] = -frac * rw[RW_ACTION] * (a1 * a1 + a2 * a2)
    out[O_R_TUMBLE] = -rw[RW_TUMBLE] if axis != AXIS_NONE else 0.0
    if not math.isfinite(out[O_R_STATE]):
        out[O_R_STATE] = -frac * rw[RW_TUMBLE]
    out[O_PSI_E] = psi_e
    out[O_AXIS] = axis
    out[O_SIGN] = sign


@njit(cache=True)
def step_member(theta: float, x: np.ndarray, p: np.ndarray, a1: float, a2: float, h: float,
                rw: np.ndarray, obs: np.ndarray, out: np.ndarray) -> None:
    """Advance ``x`` (in place) over ``[θ, θ + h]`` with deflections ``a_i`` clipped to [−1, 1].

    :param theta: true anomaly at the start of the interval [rad].
    :param x: state ``[ψ, ψ', φ, φ']`` [rad, rad/rad], overwritten with the end state.
    :param p: packed parameters (:meth:`LibrationParams.as_array`).
    :param h: control interval [rad]. :param rw: reward weights (layout ``RW_*``).
    :param obs: observation of the end state (layout of :mod:`gym_libration.observation`).
    :param out: step outputs (layout ``O_*``).
    """
    a1, a2, _, _ = _begin(theta, p, a1, a2, out)
    rk4_step(theta, x, h, p, a1, a2, x)
    _finish(theta + h, x, p, a1, a2, h, rw, obs, out)


@njit(cache=True, parallel=True)
def step_batch(theta: np.ndarray, X: np.ndarray, P: np.ndarray, A: np.ndarray, h: float,
               rw: np.ndarray, skip: np.ndarray, OBS: np.ndarray, OUT: np.ndarray) -> None:
    """:func:`step_member` for every row ``i`` with ``skip[i]`` false, in parallel chunks.

    ``theta`` (N,), ``X`` (N, 4) updated in place, ``P`` (N, N_PARAMS), ``A`` (N, 2),
    ``OBS`` (N, OBS_DIM) and ``OUT`` (N, N_OUT) written. Within a chunk the RK4 step runs as
    one branch-free loop over members (:func:`gym_libration.propagate._rk4`, SIMD), between a
    scalar pass for the torques and one for the observation and reward; the result equals
    :func:`step_member` bit for bit.
    """
    n = X.shape[0]
    for j in prange((n + CHUNK - 1) // CHUNK):
        lo = j * CHUNK
        m = min(n, lo + CHUNK) - lo
        fac = np.empty((9, m))  # sin θ, q, r at θ, θ + h/2, θ + h
        st = np.empty((4, m))
        pk = np.empty((8, m))  # K, e, C1, B_fp, t1, t2, clipped a1, a2
        scratch = np.empty(N_OUT)
        for k in range(m):
            i = lo + k
            p = P[i]
            out = scratch if skip[i] else OUT[i]
            pk[6, k], pk[7, k], pk[4, k], pk[5, k] = _begin(theta[i], p, A[i, 0], A[i, 1], out)
            fac[0, k], fac[1, k], fac[2, k] = orbit_factors(theta[i], p)
            fac[3, k], fac[4, k], fac[5, k] = orbit_factors(theta[i] + 0.5 * h, p)
            fac[6, k], fac[7, k], fac[8, k] = orbit_factors(theta[i] + h, p)
            pk[0, k], pk[1, k], pk[2, k], pk[3, k] = p[P_K], p[P_E], p[P_C1], p[P_BFP]
            st[0, k], st[1, k], st[2, k], st[3, k] = X[i, 0], X[i, 1], X[i, 2], X[i, 3]
        for k in range(m):  # vectorised RK4
            st[0, k], st[1, k], st[2, k], st[3, k] = _rk4(
                fac[0, k], fac[1, k], fac[2, k], fac[3, k], fac[4, k], fac[5, k], fac[6, k],
                fac[7, k], fac[8, k], st[0, k], st[1, k], st[2, k], st[3, k], h, pk[0, k],
                pk[1, k], pk[2, k], pk[3, k], pk[4, k], pk[5, k])
        for k in range(m):
            i = lo + k
            if not skip[i]:
                X[i, 0], X[i, 1], X[i, 2], X[i, 3] = st[0, k], st[1, k], st[2, k], st[3, k]
                _finish(theta[i] + h, X[i], P[i], pk[6, k], pk[7, k], h, rw, OBS[i], OUT[i])

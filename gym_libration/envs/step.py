"""The environment's transition, compiled: integrate one control interval, observe, reward.

One call of :func:`step_member` advances one satellite by one control interval ``h`` with the
flap deflections held (RK4, :func:`gym_libration.integrators.rk4_step`, the same step
``simulate`` takes), checks for tumbling (the propagator's criterion), fills the observation
(:func:`gym_libration.observation.observe`) and the reward components. :func:`step_chunk` does
it for up to one chunk of satellites in one compiled call without the GIL, :func:`step_chunks`
for several chunks (the native vector env runs them on its threads,
:mod:`gym_libration.envs.threads`). Nothing here restates the
equations of motion.

Each member carries its reference motion ``ref`` (n, 2) on the control grid
(:mod:`gym_libration.reference`, n intervals per orbit) and a ring buffer ``buf`` (n, 4) of its
states over the last orbit (initialised to the reference, with the start state at phase 0).
Step ``k → k+1`` reads phase ``j = (k+1) mod n``: ``ref[j]`` and ``buf[j]`` (the state one
orbit earlier), then stores the new state in ``buf[j]``.

The reward of each interval is :mod:`gym_libration.envs.reward`'s
(:func:`~gym_libration.envs.reward.reward_terms`; its components and their sum head the output
layout ``O_*``).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..dynamics import (
    EQ_MAX_ITER,
    EQ_STEP_TOL,
    equilibrium_newton_step,
    equilibrium_pitch,
    equilibrium_start,
)
from ..integrators import CHUNK, orbit_factors, rk4_scalar, rk4_step, tumble_check
from ..observation import observe_scalars, observe_terms
from ..orbit import b_fe_ratio, lift
from ..params import P_BFP, P_C1, P_E, P_K, P_LIFT, P_TAU1, P_TAU2
from .reward import N_REWARD_OUT, potential, reward_terms

__all__ = ["N_OUT", "start_batch", "start_member", "step_chunk", "step_chunks", "step_member"]

#: Output layout of one step after the reward's slots (the components and ``O_REWARD`` of
#: :mod:`gym_libration.envs.reward`): torques applied over the interval, τ_max at the start
#: of the interval, ψ_e at its end, tumble axis and sign, and, written by :func:`step_chunk`
#: only, θ [rad] and the orbits since the episode start at the end.
(O_U1, O_U2, O_TAU1, O_TAU2, O_PSI_E, O_AXIS, O_SIGN, O_THETA, O_ORBIT) = range(
    N_REWARD_OUT, N_REWARD_OUT + 9)
N_OUT = N_REWARD_OUT + 9

_TWO_PI = 2.0 * math.pi


@njit(cache=True, inline="always")
def _begin(r: float, p: np.ndarray, a1: float, a2: float, out: np.ndarray) -> tuple:
    """Torques held over the interval (Eq. 25–27) into ``out``, ``r = B_fE(θ)/B_fp`` at its
    start; return the clipped deflections and ``t_i = (τ_i,max)_p L(a_i)``."""
    a1 = min(1.0, max(-1.0, a1))
    a2 = min(1.0, max(-1.0, a2))
    t1 = p[P_TAU1] * lift(a1, p[P_LIFT])
    t2 = p[P_TAU2] * lift(a2, p[P_LIFT])
    out[O_TAU1] = p[P_TAU1] * r
    out[O_TAU2] = p[P_TAU2] * r
    out[O_U1] = t1 * r
    out[O_U2] = t2 * r
    return a1, a2, t1, t2


@njit(cache=True, inline="always")
def _finish(theta_end: float, x: np.ndarray, p: np.ndarray, a1: float, a2: float, h: float,
            rw: np.ndarray, r0: float, r1: float, q0: float, q1: float, q2: float, q3: float,
            phi0: float, obs: np.ndarray, out: np.ndarray) -> float:
    """Tumble check, observation and reward of the end state ``x`` at ``θ + h``; ``(r0, r1)``
    is the reference and ``(q0 … q3)`` the state one orbit earlier at that phase, ``phi0``
    the potential of the start state. The caller then stores ``x`` in the buffer. Returns
    the potential of the end state."""
    return _finish_terms(equilibrium_pitch(theta_end, p), math.cos(theta_end),
                         math.sin(theta_end), b_fe_ratio(theta_end, p), x, p, a1, a2, h, rw,
                         r0, r1, q0, q1, q2, q3, phi0, obs, out)


@njit(cache=True, inline="always")
def _finish_terms(psi_e: float, cos_th: float, sin_th: float, ratio: float, x: np.ndarray,
                  p: np.ndarray, a1: float, a2: float, h: float, rw: np.ndarray, r0: float,
                  r1: float, q0: float, q1: float, q2: float, q3: float, phi0: float,
                  obs: np.ndarray, out: np.ndarray) -> float:
    """:func:`_finish` given the θ-terms at the end: ``ψ_e`` [rad], ``cos θ``, ``sin θ`` and
    ``B_fE(θ)/B_fp`` [-] (:func:`gym_libration.observation.observe_terms`)."""
    axis, sign = tumble_check(x[0], x[2])
    observe_terms(psi_e, cos_th, sin_th, ratio, x, p, r0, r1, q0, q1, q2, q3, obs)
    phi = reward_terms(axis, x, p, a1, a2, h, rw, r0, r1, phi0, obs, out)
    out[O_PSI_E] = psi_e
    out[O_AXIS] = axis
    out[O_SIGN] = sign
    return phi


@njit(cache=True)
def step_member(theta: float, k: int, x: np.ndarray, p: np.ndarray, a1: float, a2: float,
                h: float, rw: np.ndarray, ref: np.ndarray, buf: np.ndarray, obs: np.ndarray,
                out: np.ndarray) -> None:
    """Advance ``x`` (in place) over ``[θ, θ + h]`` with deflections ``a_i`` clipped to [−1, 1].

    :param theta: true anomaly at the start of the interval [rad].
    :param k: control intervals since the episode start (the phase on the grid).
    :param x: state ``[ψ, ψ', φ, φ']`` [rad, rad/rad], overwritten with the end state.
    :param p: packed parameters (:meth:`LibrationParams.as_array`).
    :param h: control interval [rad]. :param rw: reward weights (layout ``RW_*``).
    :param ref: (n, 2) reference motion on the grid. :param buf: (n, 4) last orbit's states.
    :param obs: observation of the end state (layout of :mod:`gym_libration.observation`).
    :param out: step outputs (layout ``O_*``).
    """
    n = ref.shape[0]
    i0 = k % n
    phi0 = potential(x[0], x[1], x[2], x[3], ref[i0, 0], ref[i0, 1], rw)
    a1, a2, _, _ = _begin(b_fe_ratio(theta, p), p, a1, a2, out)
    rk4_step(theta, x, h, p, a1, a2, x)
    j = (k + 1) % n
    _finish(theta + h, x, p, a1, a2, h, rw, ref[j, 0], ref[j, 1], buf[j, 0], buf[j, 1],
            buf[j, 2], buf[j, 3], phi0, obs, out)
    buf[j, 0], buf[j, 1], buf[j, 2], buf[j, 3] = x[0], x[1], x[2], x[3]


@njit(cache=True)
def start_member(theta0: float, x: np.ndarray, p: np.ndarray, ref: np.ndarray, buf: np.ndarray,
                 obs: np.ndarray) -> float:
    """Start an episode at ``θ0`` [rad] from state ``x``: fill the last-orbit buffer ``buf``
    (n, 4) with the reference ``ref`` (n, 2) (φ = φ' = 0), observe ``x`` into ``obs`` (the
    change over the last orbit is then ``x − x_ref``), store ``x`` at phase 0; return
    ``ψ_e(θ0)`` [rad]."""
    for k in range(ref.shape[0]):
        buf[k, 0], buf[k, 1], buf[k, 2], buf[k, 3] = ref[k, 0], ref[k, 1], 0.0, 0.0
    psi_e = observe_scalars(theta0, x, p, ref[0, 0], ref[0, 1], ref[0, 0], ref[0, 1], 0.0, 0.0,
                            obs)
    buf[0, 0], buf[0, 1], buf[0, 2], buf[0, 3] = x[0], x[1], x[2], x[3]
    return psi_e


@njit(cache=True)
def start_batch(idx: np.ndarray, theta0: np.ndarray, X: np.ndarray, P: np.ndarray,
                rw: np.ndarray, REF: np.ndarray, BUF: np.ndarray, PHI: np.ndarray,
                OBS: np.ndarray, PSI_E0: np.ndarray) -> None:
    """:func:`start_member` for the rows ``idx`` of :func:`step_chunk`'s arrays (their
    ``theta0``, ``X``, ``P`` and ``REF`` set); ``PSI_E0`` (N,) gets ``ψ_e(θ0)`` [rad] and
    ``PHI`` (N,) the potential of the start state."""
    for i in idx:
        PSI_E0[i] = start_member(theta0[i], X[i], P[i], REF[i], BUF[i], OBS[i])
        PHI[i] = potential(X[i, 0], X[i, 1], X[i, 2], X[i, 3], REF[i, 0, 0], REF[i, 0, 1], rw)


@njit(cache=True, nogil=True)
def step_chunk(lo: int, m: int, theta0: np.ndarray, ks: np.ndarray, X: np.ndarray, P: np.ndarray,
               A: np.ndarray, h: float, rw: np.ndarray, REF: np.ndarray, BUF: np.ndarray,
               PHI: np.ndarray, skip: np.ndarray, OBS: np.ndarray, OUT: np.ndarray) -> None:
    """:func:`step_member` for the rows ``lo .. lo + m - 1`` with ``skip[i]`` false, on the
    calling thread (without the GIL).

    ``theta0`` (N,) episode starts [rad] and ``ks`` (N,) steps since them (member ``i`` steps
    from ``θ = θ0 + k h``), ``X`` (N, 4) updated in place, ``P`` (N, N_PARAMS), ``A`` (N, 2),
    ``REF`` (N, n, 2), ``BUF`` (N, n, 4) and ``PHI`` (N,) (the potential of each state, from
    :func:`start_batch` and the previous step) updated, ``OBS`` (N, OBS_DIM) and ``OUT``
    (N, N_OUT) written; a skipped row of ``OUT`` is all zeros. ``m`` is at most
    :data:`~gym_libration.integrators.CHUNK` (the work arrays fit in L1/L2).

    One pass gathers each member's reference and last-orbit state at the
    phase it reaches (independent loads, so the cache misses overlap), a scalar pass
    computes the torques and the orbit factors, then the RK4 step
    (:func:`gym_libration.integrators.rk4_scalar`) and the Newton iteration of ψ_e at the
    end (:func:`gym_libration.dynamics.equilibrium_newton_step`, stopped per member as
    :func:`~gym_libration.dynamics.equilibrium_pitch` stops) run as branch-free loops over
    members (SIMD), before a scalar pass for the observation and reward; the result equals
    :func:`step_member` bit for bit.
    """
    nph = REF.shape[1]
    fac = np.empty((9, m))  # sin θ, q, r at θ, θ + h/2, θ + h
    st = np.empty((4, m))
    pk = np.empty((8, m))  # K, e, C1, B_fp, t1, t2, clipped a1, a2
    mem = np.empty((6, m))  # reference and state one orbit earlier at the next phase
    eq = np.empty((3, m))  # ψ_e iterate, B_fE(1 + e cos θ), 2e sin θ at θ + h
    newton = np.empty(m, dtype=np.bool_)  # ψ_e's Newton iteration still running
    for k in range(m):
        i = lo + k
        ph = (ks[i] + 1) % nph
        mem[0, k], mem[1, k] = REF[i, ph, 0], REF[i, ph, 1]
        mem[2, k], mem[3, k] = BUF[i, ph, 0], BUF[i, ph, 1]
        mem[4, k], mem[5, k] = BUF[i, ph, 2], BUF[i, ph, 3]
    for k in range(m):
        i = lo + k
        p = P[i]
        theta = theta0[i] + ks[i] * h
        fac[0, k], fac[1, k], fac[2, k] = orbit_factors(theta, p)
        fac[3, k], fac[4, k], fac[5, k] = orbit_factors(theta + 0.5 * h, p)
        fac[6, k], fac[7, k], fac[8, k] = orbit_factors(theta + h, p)
        pk[6, k], pk[7, k], pk[4, k], pk[5, k] = _begin(fac[2, k], p, A[i, 0], A[i, 1],
                                                        OUT[i])
        pk[0, k], pk[1, k], pk[2, k], pk[3, k] = p[P_K], p[P_E], p[P_C1], p[P_BFP]
        st[0, k], st[1, k], st[2, k], st[3, k] = X[i, 0], X[i, 1], X[i, 2], X[i, 3]
        eq[0, k], eq[1, k], eq[2, k] = equilibrium_start(theta + h, p)
        newton[k] = p[P_E] != 0.0 and not skip[i]
    for k in range(m):  # vectorised RK4
        st[0, k], st[1, k], st[2, k], st[3, k] = rk4_scalar(
            fac[0, k], fac[1, k], fac[2, k], fac[3, k], fac[4, k], fac[5, k], fac[6, k],
            fac[7, k], fac[8, k], st[0, k], st[1, k], st[2, k], st[3, k], h, pk[0, k],
            pk[1, k], pk[2, k], pk[3, k], pk[4, k], pk[5, k])
    for _ in range(EQ_MAX_ITER):  # vectorised Newton for ψ_e(θ + h)
        running = 0
        for k in range(m):
            step = equilibrium_newton_step(eq[0, k], pk[0, k], pk[2, k], eq[1, k], eq[2, k])
            go = newton[k]
            eq[0, k] = eq[0, k] - step if go else eq[0, k]
            go = go and not abs(step) < EQ_STEP_TOL
            newton[k] = go
            running += go
        if running == 0:
            break
    for k in range(m):
        i = lo + k
        if skip[i]:
            OUT[i, :] = 0.0
            continue
        X[i, 0], X[i, 1], X[i, 2], X[i, 3] = st[0, k], st[1, k], st[2, k], st[3, k]
        out = OUT[i]
        PHI[i] = _finish_terms(eq[0, k], math.cos(theta0[i] + ks[i] * h + h), fac[6, k],
                               fac[8, k], X[i], P[i], pk[6, k], pk[7, k], h, rw, mem[0, k],
                               mem[1, k], mem[2, k], mem[3, k], mem[4, k], mem[5, k],
                               PHI[i], OBS[i], out)
        out[O_THETA] = theta0[i] + (ks[i] + 1) * h  # the env's θ0 + k h (k counted after)
        out[O_ORBIT] = (ks[i] + 1) * (h / _TWO_PI)
        ph = (ks[i] + 1) % nph
        BUF[i, ph, 0], BUF[i, ph, 1] = st[0, k], st[1, k]
        BUF[i, ph, 2], BUF[i, ph, 3] = st[2, k], st[3, k]


@njit(cache=True, nogil=True)
def step_chunks(c0: int, c1: int, theta0: np.ndarray, ks: np.ndarray, X: np.ndarray,
                P: np.ndarray, A: np.ndarray, h: float, rw: np.ndarray, REF: np.ndarray,
                BUF: np.ndarray, PHI: np.ndarray, skip: np.ndarray, OBS: np.ndarray,
                OUT: np.ndarray) -> None:
    """:func:`step_chunk` for the chunks ``c0 .. c1 - 1`` of
    :data:`~gym_libration.integrators.CHUNK` members (same arrays), without the GIL: the share
    of one thread of :func:`gym_libration.envs.threads.step_members`."""
    n = X.shape[0]
    for j in range(c0, c1):
        lo = j * CHUNK
        step_chunk(lo, min(n, lo + CHUNK) - lo, theta0, ks, X, P, A, h, rw, REF, BUF, PHI, skip,
                   OBS, OUT)

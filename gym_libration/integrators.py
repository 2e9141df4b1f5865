"""The compiled integrators: one RK4 step (scalar and array forms), the fixed-step RK4 / ABM4
propagator of a batch of members, and the tumble check.

Every propagation of the package goes through these kernels: :func:`gym_libration.simulate`
(its front end, :mod:`gym_libration.propagate`), the environments' step
(:mod:`gym_libration.envs.step`), the stability maps, the tuner and the minimum-time
optimizer. The right-hand side is :func:`gym_libration.dynamics.rhs` (Eqs. 21, 5b).

Control is sampled at the start of each integration step and the flap *deflection* is held
over the step (zero-order hold, like the environment's control interval); the torque
``u_i(θ) = τ_i,max(θ) L(a_i)`` follows the dynamic pressure inside the step (Eq. 27).
Tumbling (loss of gravity orientation) is ``|ψ|`` or ``|φ|`` passing ``π/2``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from .control import CTRL_PD, law_deflection
from .dynamics import equilibrium_pitch, rhs
from .orbit import b_fe_ratio_cos, lift
from .params import P_BFP, P_C1, P_E, P_K, P_LIFT, P_N, P_RRP, P_TAU1, P_TAU2

AXIS_NONE, AXIS_PITCH, AXIS_ROLL = 0, 1, 2
AXIS_NAMES = (None, "pitch", "roll")
HALF_PI = 0.5 * math.pi


@njit(cache=True)
def orbit_factors(theta: float, p: np.ndarray) -> tuple[float, float, float]:
    """``(sin θ, 1 + e cos θ, B_fE(θ)/B_fp)`` [-]: the θ-dependent factors of Eqs. 21, 22, 27."""
    st = math.sin(theta)
    ct = math.cos(theta)
    return st, 1.0 + p[P_E] * ct, b_fe_ratio_cos(ct, p)


@njit(cache=True, inline="always")
def _stage(st: float, q: float, r: float, y0: float, y1: float, y2: float, y3: float, K: float,
           e: float, C1: float, bfp: float, t1: float, t2: float) -> tuple[float, float, float, float]:
    """:func:`~gym_libration.dynamics.rhs` with ``B_fE = B_fp r`` and the held flap torques
    ``u_i = (τ_i,max)_p L(a_i) r`` (Eq. 27); ``t_i = (τ_i,max)_p L(a_i)``."""
    return rhs(st, q, bfp * r, y0, y1, y2, y3, K, e, C1, t1 * r, t2 * r)


@njit(cache=True, inline="always")
def rk4_scalar(sa: float, qa: float, ra: float, sb: float, qb: float, rb: float, sc: float, qc: float,
         rc: float, y0: float, y1: float, y2: float, y3: float, h: float, K: float, e: float,
         C1: float, bfp: float, t1: float, t2: float) -> tuple:
    """One classical RK4 step; orbit factors at θ (a), θ+h/2 (b), θ+h (c)."""
    hh = 0.5 * h
    k10, k11, k12, k13 = _stage(sa, qa, ra, y0, y1, y2, y3, K, e, C1, bfp, t1, t2)
    k20, k21, k22, k23 = _stage(sb, qb, rb, y0 + hh * k10, y1 + hh * k11, y2 + hh * k12,
                                y3 + hh * k13, K, e, C1, bfp, t1, t2)
    k30, k31, k32, k33 = _stage(sb, qb, rb, y0 + hh * k20, y1 + hh * k21, y2 + hh * k22,
                                y3 + hh * k23, K, e, C1, bfp, t1, t2)
    k40, k41, k42, k43 = _stage(sc, qc, rc, y0 + h * k30, y1 + h * k31, y2 + h * k32,
                                y3 + h * k33, K, e, C1, bfp, t1, t2)
    s = h / 6.0
    return (y0 + s * (k10 + 2.0 * (k20 + k30) + k40), y1 + s * (k11 + 2.0 * (k21 + k31) + k41),
            y2 + s * (k12 + 2.0 * (k22 + k32) + k42), y3 + s * (k13 + 2.0 * (k23 + k33) + k43))


@njit(cache=True)
def rk4_step(theta: float, x: np.ndarray, h: float, p: np.ndarray, a1: float, a2: float,
             out: np.ndarray) -> None:
    """One RK4 step of size ``h`` [rad] from ``x`` with deflections ``(a1, a2)`` held,
    into ``out`` (may alias ``x``)."""
    sa, qa, ra = orbit_factors(theta, p)
    sb, qb, rb = orbit_factors(theta + 0.5 * h, p)
    sc, qc, rc = orbit_factors(theta + h, p)
    lc = p[P_LIFT]
    n0, n1, n2, n3 = rk4_scalar(sa, qa, ra, sb, qb, rb, sc, qc, rc, x[0], x[1], x[2], x[3],
                          h, p[P_K], p[P_E], p[P_C1], p[P_BFP],
                          p[P_TAU1] * lift(a1, lc), p[P_TAU2] * lift(a2, lc))
    out[0], out[1], out[2], out[3] = n0, n1, n2, n3


@njit(cache=True)
def law_at(theta: float, x0: float, x1: float, x2: float, x3: float, p: np.ndarray, c: np.ndarray,
         r: float) -> tuple[float, float]:
    """Deflections of law ``c`` at ``θ`` for state ``x``; ``r = B_fE(θ)/B_fp``."""
    dev = x0 - equilibrium_pitch(theta, p) if c[0] == CTRL_PD else 0.0
    return law_deflection(c, dev, x1, x2, x3, p[P_TAU1] * r, p[P_TAU2] * r, p[P_LIFT])


@njit(cache=True)
def tumble_check(x0: float, x2: float) -> tuple[int, int]:
    """(axis, sign) of a tumble, axis 0 when none. A non-finite state counts as a tumble."""
    if not (abs(x0) <= HALF_PI):
        return AXIS_PITCH, 1 if x0 > 0 else -1
    if not (abs(x2) <= HALF_PI):
        return AXIS_ROLL, 1 if x2 > 0 else -1
    return AXIS_NONE, 0


@njit(cache=True, inline="always")
def propagate_chunk(theta0: np.ndarray, X0: np.ndarray, P: np.ndarray, C: np.ndarray, h: float,
                    nsteps: int, abm: bool, store: bool, hist: np.ndarray, uhist: np.ndarray,
                    XF: np.ndarray, steps: np.ndarray, axis: np.ndarray, sign: np.ndarray,
                    maxabs: np.ndarray) -> None:
    """Integrate m satellites for ``nsteps`` steps of ``h`` [rad] (the one compiled propagator).

    Inputs: ``theta0`` (m,) [rad], ``X0`` (m, 4), ``P`` (m, N_PARAMS) packed parameters,
    ``C`` (m, N_CTRL) control laws. Outputs: ``XF`` (m, 4) last state (the state where a
    member tumbled), ``steps`` steps done, ``axis``/``sign`` tumble record, ``maxabs``
    (m, 2) max ``|ψ|``, ``|φ|``; with ``store``, ``hist`` (m, nsteps+1, 4) states and
    ``uhist`` (m, nsteps, 2) torques ``(u1, u2)`` over each step, NaN after a tumble.

    Each step: a scalar pass evaluates the orbit factors (shared between consecutive members
    with the same ``θ0, e, n, R/r_p``) and the control law (zero-order hold); then a
    branch-free loop over members advances RK4 or the 4th-order Adams–Bashforth–Moulton
    predictor–corrector (PECE, RK4 starter: the paper's method) and vectorises. A member
    stops when ``|ψ|`` or ``|φ|`` passes π/2.
    """
    m = X0.shape[0]
    x0 = X0[:, 0].copy()
    x1 = X0[:, 1].copy()
    x2 = X0[:, 2].copy()
    x3 = X0[:, 3].copy()
    K = P[:, P_K].copy()
    e = P[:, P_E].copy()
    C1 = P[:, P_C1].copy()
    bfp = P[:, P_BFP].copy()
    alive = np.empty(m)
    done = np.zeros(m, np.int64)
    fac = np.empty((9, m))  # sin θ, q, r at θ_k (0-2), θ_k + h/2 (3-5), θ_k + h (6-8)
    t1 = np.empty(m)
    t2 = np.empty(m)
    fh = np.zeros((4, 4, m))  # ABM derivative ring buffer [step % 4, component, member]
    maxp = np.abs(x0)
    maxf = np.abs(x2)
    n_alive = 0
    for i in range(m):
        alive[i] = 1.0 if (abs(x0[i]) <= HALF_PI and abs(x2[i]) <= HALF_PI) else 0.0
        n_alive += np.int64(alive[i])
        if store:
            hist[i, 0, :] = X0[i]
        fac[6, i], fac[7, i], fac[8, i] = orbit_factors(theta0[i], P[i])
    for k in range(nsteps):
        if n_alive == 0:  # every member tumbled: the rest of the history is NaN
            if store:
                hist[:, k + 1:, :] = np.nan
                uhist[:, k:, :] = np.nan
            break
        last = -1  # last member whose orbit factors were evaluated this step
        for i in range(m):  # scalar pass over the upright members: orbit factors, control law
            if alive[i] == 0.0:
                if store:
                    uhist[i, k, 0] = np.nan
                    uhist[i, k, 1] = np.nan
                continue
            fac[0, i], fac[1, i], fac[2, i] = fac[6, i], fac[7, i], fac[8, i]
            same = (last >= 0 and theta0[i] == theta0[last] and e[i] == e[last]
                    and P[i, P_N] == P[last, P_N] and P[i, P_RRP] == P[last, P_RRP])
            if same:
                for j in range(3, 9):
                    fac[j, i] = fac[j, last]
            else:
                th = theta0[i] + k * h
                fac[3, i], fac[4, i], fac[5, i] = orbit_factors(th + 0.5 * h, P[i])
                fac[6, i], fac[7, i], fac[8, i] = orbit_factors(th + h, P[i])
            last = i
            a1, a2 = law_at(theta0[i] + k * h, x0[i], x1[i], x2[i], x3[i], P[i], C[i], fac[2, i])
            lc = P[i, P_LIFT]
            t1[i] = P[i, P_TAU1] * lift(a1, lc)
            t2[i] = P[i, P_TAU2] * lift(a2, lc)
            if store:
                uhist[i, k, 0] = t1[i] * fac[2, i]
                uhist[i, k, 1] = t2[i] * fac[2, i]
        now, b1, b2, b3 = k % 4, (k + 3) % 4, (k + 2) % 4, (k + 1) % 4  # ring slots k, k-1..k-3
        if abm:  # derivative at the step start, recorded in a loop of its own so that the
            for i in range(m):  # integrator loops below only read the history (and vectorise)
                fh[now, 0, i], fh[now, 1, i], fh[now, 2, i], fh[now, 3, i] = _stage(
                    fac[0, i], fac[1, i], fac[2, i], x0[i], x1[i], x2[i], x3[i], K[i], e[i],
                    C1[i], bfp[i], t1[i], t2[i])
        if abm and k >= 3:
            s24 = h / 24.0
            for i in range(m):  # vectorised ABM4 (PECE)
                f0, f1, f2, f3 = fh[now, 0, i], fh[now, 1, i], fh[now, 2, i], fh[now, 3, i]
                p0 = x0[i] + s24 * (55.0 * f0 - 59.0 * fh[b1, 0, i] + 37.0 * fh[b2, 0, i]
                                    - 9.0 * fh[b3, 0, i])
                p1 = x1[i] + s24 * (55.0 * f1 - 59.0 * fh[b1, 1, i] + 37.0 * fh[b2, 1, i]
                                    - 9.0 * fh[b3, 1, i])
                p2 = x2[i] + s24 * (55.0 * f2 - 59.0 * fh[b1, 2, i] + 37.0 * fh[b2, 2, i]
                                    - 9.0 * fh[b3, 2, i])
                p3 = x3[i] + s24 * (55.0 * f3 - 59.0 * fh[b1, 3, i] + 37.0 * fh[b2, 3, i]
                                    - 9.0 * fh[b3, 3, i])
                g0, g1, g2, g3 = _stage(fac[6, i], fac[7, i], fac[8, i], p0, p1, p2, p3, K[i],
                                        e[i], C1[i], bfp[i], t1[i], t2[i])
                a = alive[i] * s24
                x0[i] += a * (9.0 * g0 + 19.0 * f0 - 5.0 * fh[b1, 0, i] + fh[b2, 0, i])
                x1[i] += a * (9.0 * g1 + 19.0 * f1 - 5.0 * fh[b1, 1, i] + fh[b2, 1, i])
                x2[i] += a * (9.0 * g2 + 19.0 * f2 - 5.0 * fh[b1, 2, i] + fh[b2, 2, i])
                x3[i] += a * (9.0 * g3 + 19.0 * f3 - 5.0 * fh[b1, 3, i] + fh[b2, 3, i])
        else:
            for i in range(m):  # vectorised RK4
                n0, n1, n2, n3 = rk4_scalar(
                    fac[0, i], fac[1, i], fac[2, i], fac[3, i], fac[4, i], fac[5, i], fac[6, i],
                    fac[7, i], fac[8, i], x0[i], x1[i], x2[i], x3[i], h, K[i], e[i], C1[i], bfp[i],
                    t1[i], t2[i])
                a = alive[i]
                x0[i] = n0 if a > 0.0 else x0[i]
                x1[i] = n1 if a > 0.0 else x1[i]
                x2[i] = n2 if a > 0.0 else x2[i]
                x3[i] = n3 if a > 0.0 else x3[i]
        for i in range(m):  # bookkeeping: steps, maxima, tumbles, history
            a = alive[i]
            done[i] += np.int64(a)
            maxp[i] = max(maxp[i], abs(x0[i])) if a > 0.0 else maxp[i]
            maxf[i] = max(maxf[i], abs(x2[i])) if a > 0.0 else maxf[i]
            ok = abs(x0[i]) <= HALF_PI and abs(x2[i]) <= HALF_PI
            alive[i] = a if ok else 0.0
        if store:
            for i in range(m):
                up = done[i] == k + 1  # upright at the start of this step
                hist[i, k + 1, 0] = x0[i] if up else np.nan
                hist[i, k + 1, 1] = x1[i] if up else np.nan
                hist[i, k + 1, 2] = x2[i] if up else np.nan
                hist[i, k + 1, 3] = x3[i] if up else np.nan
        n_alive = 0
        for i in range(m):
            n_alive += np.int64(alive[i])
    for i in range(m):
        maxabs[i, 0] = maxp[i]
        maxabs[i, 1] = maxf[i]
        XF[i, 0], XF[i, 1], XF[i, 2], XF[i, 3] = x0[i], x1[i], x2[i], x3[i]
        steps[i] = done[i]
        axis[i], sign[i] = tumble_check(x0[i], x2[i])


#: Members per task of the parallel batch (fits the SoA work arrays in L1/L2).
CHUNK = 256


@njit(cache=True, parallel=True)
def propagate_batch(theta0: np.ndarray, X0: np.ndarray, P: np.ndarray, C: np.ndarray, h: float,
                    nsteps: int, abm: bool, store: bool, hist: np.ndarray, uhist: np.ndarray,
                    XF: np.ndarray, steps: np.ndarray, axis: np.ndarray, sign: np.ndarray,
                    maxabs: np.ndarray) -> None:
    """:func:`propagate_chunk` over N members split in chunks run on all cores (same arguments
    with N rows; ``hist``/``uhist`` may be dummies when ``store`` is false)."""
    n = X0.shape[0]
    nch = (n + CHUNK - 1) // CHUNK
    for j in prange(nch):
        a = j * CHUNK
        b = min(n, a + CHUNK)
        hs = hist[a:b] if store else hist
        us = uhist[a:b] if store else uhist
        propagate_chunk(theta0[a:b], X0[a:b], P[a:b], C[a:b], h, nsteps, abm, store, hs, us,
                        XF[a:b], steps[a:b], axis[a:b], sign[a:b], maxabs[a:b])

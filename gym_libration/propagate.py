"""Propagators over true anomaly: compiled fixed-step RK4 and ABM4, and scipy's DOP853 reference.

Control is sampled at the start of each integration step and the flap *deflection* is held
over the step (zero-order hold, like the environment's control interval); the torque
``u_i(θ) = τ_i,max(θ) L(a_i)`` follows the dynamic pressure inside the step (Eq. 27).

Tumbling (loss of gravity orientation) is ``|ψ|`` or ``|φ|`` passing ``π/2``: the member
stops and its step, axis and sign are recorded.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numba import njit, prange

from .control import (
    CTRL_PD,
    N_CTRL,
    PD,
    ControlLaw,
    FixedDeflection,
    NoControl,
    Proportional,
    TrackingPD,
    law_deflection,
)
from .dynamics import derivatives, equilibrium_pitch, rhs
from .orbit import b_fe_ratio, b_fe_ratio_cos, lift
from .params import (
    N_PARAMS,
    P_BFP,
    P_C1,
    P_E,
    P_K,
    P_LIFT,
    P_N,
    P_RRP,
    P_TAU1,
    P_TAU2,
    LibrationParams,
)

METHODS = ("rk4", "abm4", "dop853")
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
def _rk4(sa: float, qa: float, ra: float, sb: float, qb: float, rb: float, sc: float, qc: float,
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
    n0, n1, n2, n3 = _rk4(sa, qa, ra, sb, qb, rb, sc, qc, rc, x[0], x[1], x[2], x[3],
                          h, p[P_K], p[P_E], p[P_C1], p[P_BFP],
                          p[P_TAU1] * lift(a1, lc), p[P_TAU2] * lift(a2, lc))
    out[0], out[1], out[2], out[3] = n0, n1, n2, n3


@njit(cache=True)
def _law(theta: float, x0: float, x1: float, x2: float, x3: float, p: np.ndarray, c: np.ndarray,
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
            a1, a2 = _law(theta0[i] + k * h, x0[i], x1[i], x2[i], x3[i], P[i], C[i], fac[2, i])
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
                n0, n1, n2, n3 = _rk4(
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


@dataclass
class Trajectory:
    """Result of :func:`simulate`.

    Single trajectory: ``theta`` (M+1,) [rad], ``states`` (M+1, 4) ``[ψ, ψ', φ, φ']``,
    ``torques`` (M, 2) ``(u1, u2)`` applied over each step [-], scalar tumble record.
    Batch of N: ``states`` (N, M+1, 4) and ``torques`` (N, M, 2) with ``store_history=True``
    (``None`` by default: a batch's history is opt-in), tumble record arrays of length N.
    After a tumble the history is cut (single) or NaN (batch).

    :ivar tumbled: whether the member tumbled (``|ψ|`` or ``|φ|`` passed π/2).
    :ivar tumble_orbit: orbits from ``θ0`` to the end of the step where it tumbled (NaN if not).
    :ivar tumble_axis: ``"pitch"``, ``"roll"`` or ``None``.
    :ivar tumble_sign: +1 or −1 (the paper's "clockwise tumbling" is pitch, −1), 0 if none.
    :ivar steps: integration steps done (up to and including the tumbling step).
    """

    params: LibrationParams | list[LibrationParams]
    theta: np.ndarray
    states: np.ndarray | None
    torques: np.ndarray | None
    final_state: np.ndarray
    tumbled: Any
    tumble_orbit: Any
    tumble_axis: Any
    tumble_sign: Any
    max_abs_psi: Any
    max_abs_phi: Any
    method: str
    step_deg: float
    steps: Any = None

    @property
    def orbits(self) -> np.ndarray:
        """True anomaly from the start in orbits [-]."""
        return (self.theta - self.theta[0]) / (2 * math.pi)


def _law_array(controller: Any) -> np.ndarray:
    if controller is None or controller == "none":
        return NoControl().as_array()
    if isinstance(controller, TrackingPD):
        raise ValueError("controller TrackingPD needs the reference motion of the environment's "
                         "observation; run it in the env (TrackingPDController), not simulate()")
    if isinstance(controller, (NoControl, Proportional, PD, FixedDeflection)):
        return controller.as_array()
    if isinstance(controller, str):
        raise ValueError(  # noqa: TRY004 (a bad value of the right type)
            f"controller must be 'none', a control law (Proportional, PD, "
                         f"NoControl, FixedDeflection) or a callable, got {controller!r}")
    raise TypeError(f"unsupported controller type {type(controller).__name__}")


def _check_state(x: np.ndarray) -> np.ndarray:
    x = np.asarray(x, dtype=np.float64)
    if x.ndim not in (1, 2) or x.shape[-1] != 4:
        raise ValueError(f"initial_state must have shape (4,) or (N, 4) "
                         f"[psi, dpsi, phi, dphi], got {x.shape}")
    bad = ~np.isfinite(x)
    if np.any(bad):
        names = sorted({("psi0", "dpsi0", "phi0", "dphi0")[j] for j in np.flatnonzero(bad) % 4})
        raise ValueError(f"initial_state must be finite: {', '.join(names)} is not "
                         f"(allowed: finite numbers [rad, rad/rad])")
    return x


def simulate(params: LibrationParams | list[LibrationParams], initial_state: Any,
             orbits: float, controller: ControlLaw | Callable | str | None = None,
             theta0: float | np.ndarray = 0.0, step_deg: float = 3.0, method: str = "rk4",
             store_history: bool | None = None, rtol: float = 1e-11, atol: float = 1e-12
             ) -> Trajectory:
    """Propagate the librations over ``orbits`` orbits of true anomaly.

    :param params: one :class:`LibrationParams`, or a list of N (one per batch member).
    :param initial_state: ``[ψ0, ψ0', φ0, φ0']`` [rad, rad/rad] or a batch of shape (N, 4).
    :param orbits: span [orbits]; rounded to a whole number of steps.
    :param controller: ``None``/``"none"``, a law (:class:`~gym_libration.control.Proportional`,
        :class:`~gym_libration.control.PD`, ...) evaluated inside the compiled loop, or a
        Python callable ``f(theta, state, params) -> (a1, a2)`` returning deflections (slow path).
    :param theta0: initial true anomaly [rad] (scalar or one per member).
    :param step_deg: step [deg of true anomaly]; default 3°, the paper's step.
    :param method: ``"rk4"``, ``"abm4"`` (the paper's predictor–corrector; compiled laws only,
        a callable controller with ``"abm4"`` is a ValueError) or ``"dop853"`` (scipy
        reference, adaptive inside each step, not for hot paths).
    :param store_history: keep the full history (``states``, ``torques``). Default ``None``:
        yes for a single state, no for a batch, whose history is opt-in
        (``store_history=True``), since it costs 8·N·(M+1)·6 bytes (about 3 GB for 40 000
        members over 20 orbits at 3°) and several times the run time; a batch without it
        keeps the final states, the tumble record and max ``|ψ|``, ``|φ|``. A single
        trajectory always keeps its history.
    """
    if method not in METHODS:
        raise ValueError(f"method must be one of {METHODS}, got {method!r}")
    step_deg = float(step_deg)
    if not (math.isfinite(step_deg) and 0 < step_deg <= 90):
        raise ValueError(f"step_deg={step_deg!r} is outside the allowed range (0, 90]")
    orbits = float(orbits)
    if not (math.isfinite(orbits) and 0 < orbits <= 1e5):
        raise ValueError(f"orbits={orbits!r} is outside the allowed range (0, 1e5]")
    X0 = _check_state(initial_state)
    single = X0.ndim == 1
    X0 = np.atleast_2d(X0)
    n = X0.shape[0]
    plist = params if isinstance(params, (list, tuple)) else [params] * n
    if len(plist) != n:
        raise ValueError(f"got {len(plist)} parameter sets for {n} initial states")
    for q in plist:
        if not isinstance(q, LibrationParams):
            raise TypeError(f"params must be LibrationParams, got {type(q).__name__}")
    P = np.ascontiguousarray(np.array([q.as_array() for q in plist]).reshape(n, N_PARAMS))
    th0 = np.broadcast_to(np.asarray(theta0, dtype=float), (n,)).copy()
    if not np.all(np.isfinite(th0)):
        raise ValueError("theta0 must be finite")
    h = math.radians(step_deg)
    nsteps = max(1, round(orbits * 360.0 / step_deg))
    store = single or bool(store_history)
    out = _Outputs(n, nsteps, store)
    out.x0 = X0
    laws = (NoControl, Proportional, PD, FixedDeflection)
    if callable(controller) and not isinstance(controller, laws):
        if method == "abm4":  # the multistep history lives in the compiled loop only
            raise ValueError("method='abm4' is not available with a Python callable controller "
                             "(it is sampled step by step through RK4); use method='rk4' or "
                             "'dop853', or a compiled law (Proportional, PD, FixedDeflection) "
                             "for abm4")
        _run_callable(th0, X0, P, plist, h, nsteps, controller, method, rtol, atol, out)
    else:
        C = np.ascontiguousarray(np.tile(_law_array(controller), (n, 1)))
        if method == "dop853":
            for i in range(n):
                _dop853_member(th0[i], X0[i], P[i], lambda t, x, c=C[i], p=P[i]: _law(
                    t, x[0], x[1], x[2], x[3], p, c, b_fe_ratio(t, p)), h, nsteps, rtol, atol,
                    out, i)
        else:
            kernel = propagate_chunk if n == 1 else propagate_batch
            kernel(th0, X0, P, C, h, nsteps, method == "abm4", store, out.hist, out.uhist,
                   out.XF, out.steps, out.axis, out.sign, out.maxabs)
    return out.trajectory(plist, th0, h, nsteps, step_deg, method, single, store)


class _Outputs:
    """Output arrays of the compiled propagator (shared by every method)."""

    x0: np.ndarray | None = None

    def _overflowed(self) -> None:
        """A member whose state overflowed (non-finite after a step; initial rates too large
        for the step, e.g. 1e100) tumbled at its last finite state, the step before: at step
        0 when the first step overflowed. Its axis is the one that overflowed, its sign that of
        the angle or else of the rate; ``max |ψ|``, ``max |φ|`` are unknown (NaN)."""
        bad = ~np.all(np.isfinite(self.XF), axis=1)
        for i in np.flatnonzero(bad):
            xf = self.XF[i]
            axis = AXIS_PITCH if not (np.isfinite(xf[0]) and np.isfinite(xf[1])) else AXIS_ROLL
            j = 0 if axis == AXIS_PITCH else 2
            last = self.x0[i] if self.x0 is not None else np.zeros(4)
            k = max(int(self.steps[i]) - 1, 0)
            if self.hist.shape[0] > i and k > 0:
                last = self.hist[i, k]
            ref = last[j] if last[j] != 0.0 else last[j + 1]
            self.axis[i], self.sign[i] = axis, 1 if ref >= 0 else -1
            self.steps[i] = k
            self.XF[i] = last
            self.maxabs[i] = np.nan
            if self.hist.shape[0] > i:
                self.hist[i, k + 1:] = np.nan
                self.uhist[i, k:] = np.nan

    def __init__(self, n: int, nsteps: int, store: bool) -> None:
        self.hist = np.empty((n, nsteps + 1, 4) if store else (1, 1, 4))
        self.uhist = np.empty((n, nsteps, 2) if store else (1, 1, 2))
        self.XF = np.empty((n, 4))
        self.steps = np.empty(n, np.int64)
        self.axis = np.empty(n, np.int64)
        self.sign = np.empty(n, np.int64)
        self.maxabs = np.empty((n, 2))

    def trajectory(self, plist: list, th0: np.ndarray, h: float, nsteps: int, step_deg: float,
                   method: str, single: bool, store: bool) -> Trajectory:
        self._overflowed()
        tumbled = self.axis != AXIS_NONE
        t_orbit = np.where(tumbled, self.steps * step_deg / 360.0, np.nan)
        theta = th0[0] + h * np.arange(nsteps + 1)
        if single:
            keep = int(self.steps[0]) + 1 if tumbled[0] else nsteps + 1
            return Trajectory(
                params=plist[0], theta=theta[:keep], states=self.hist[0, :keep],
                torques=self.uhist[0, :keep - 1], final_state=self.XF[0],
                tumbled=bool(tumbled[0]), tumble_orbit=float(t_orbit[0]) if tumbled[0] else None,
                tumble_axis=AXIS_NAMES[int(self.axis[0])], tumble_sign=int(self.sign[0]),
                max_abs_psi=float(self.maxabs[0, 0]), max_abs_phi=float(self.maxabs[0, 1]),
                method=method, step_deg=step_deg, steps=int(self.steps[0]))
        return Trajectory(
            params=list(plist), theta=theta, states=self.hist if store else None,
            torques=self.uhist if store else None, final_state=self.XF, tumbled=tumbled,
            tumble_orbit=t_orbit,
            tumble_axis=np.array([AXIS_NAMES[int(a)] for a in self.axis], dtype=object),
            tumble_sign=self.sign.astype(int), max_abs_psi=self.maxabs[:, 0],
            max_abs_phi=self.maxabs[:, 1], method=method, step_deg=step_deg, steps=self.steps)


def _dop853_member(theta0: float, x0: np.ndarray, p: np.ndarray, policy: Callable, h: float,
                   nsteps: int, rtol: float, atol: float, out: _Outputs, i: int) -> None:
    """Independent reference: scipy's adaptive DOP853 over each control interval with the same
    deflection hold, on :func:`~gym_libration.dynamics.derivatives` (slow; tests only)."""
    from scipy.integrate import solve_ivp

    lc = p[P_LIFT]
    x = np.array(x0, dtype=float)
    hist = out.hist[i] if out.hist.shape[0] > i else None
    if hist is not None:
        hist[:] = np.nan
        out.uhist[i] = np.nan
        hist[0] = x
    out.maxabs[i] = abs(x[0]), abs(x[2])
    axis, sign = tumble_check(x[0], x[2])
    done = 0
    for k in range(nsteps if axis == AXIS_NONE else 0):
        theta = theta0 + k * h
        a1, a2 = policy(theta, x.copy())
        l1, l2 = p[P_TAU1] * lift(a1, lc), p[P_TAU2] * lift(a2, lc)

        def f(t: float, y: np.ndarray, l1: float = l1, l2: float = l2) -> tuple:
            r = b_fe_ratio(t, p)
            return derivatives(t, y[0], y[1], y[2], y[3], p, l1 * r, l2 * r)

        sol = solve_ivp(f, (theta, theta + h), x, method="DOP853", rtol=rtol, atol=atol)
        x = sol.y[:, -1].copy()
        done = k + 1
        if hist is not None:
            r0 = b_fe_ratio(theta, p)
            out.uhist[i, k] = l1 * r0, l2 * r0
            hist[k + 1] = x
        out.maxabs[i] = max(out.maxabs[i, 0], abs(x[0])), max(out.maxabs[i, 1], abs(x[2]))
        axis, sign = tumble_check(x[0], x[2])
        if axis != AXIS_NONE:
            break
    out.XF[i], out.steps[i], out.axis[i], out.sign[i] = x, done, axis, sign


def _run_callable(th0: np.ndarray, X0: np.ndarray, P: np.ndarray, plist: list, h: float,
                  nsteps: int, fn: Callable, method: str, rtol: float, atol: float,
                  out: _Outputs) -> None:
    """Slow path: a Python policy ``fn(theta, state, params) -> (a1, a2)`` sampled each step.
    RK4 steps through the compiled propagator (ABM keeps no history across calls)."""
    for i in range(X0.shape[0]):
        def policy(theta: float, x: np.ndarray, q: LibrationParams = plist[i]) -> tuple:
            a = np.asarray(fn(theta, x, q), dtype=float).reshape(2)
            if not np.all(np.isfinite(a)):
                raise ValueError(f"controller returned a non-finite deflection {a} at "
                                 f"theta={theta:.6g}")
            return float(np.clip(a[0], -1, 1)), float(np.clip(a[1], -1, 1))

        if method == "dop853":
            _dop853_member(th0[i], X0[i], P[i], policy, h, nsteps, rtol, atol, out, i)
            continue
        one = _Outputs(1, 1, True)
        x = X0[i].copy()
        store = out.hist.shape[0] > i
        if store:
            out.hist[i] = np.nan
            out.uhist[i] = np.nan
            out.hist[i, 0] = x
        c = FixedDeflection().as_array().reshape(1, N_CTRL)
        done, axis, sign = 0, AXIS_NONE, 0
        mp, mf = abs(x[0]), abs(x[2])
        for k in range(nsteps):
            c[0, 1], c[0, 2] = policy(th0[i] + k * h, x.copy())
            propagate_chunk(th0[i:i + 1] + k * h, x.reshape(1, 4), P[i:i + 1], c, h, 1, False,
                            True, one.hist, one.uhist, one.XF, one.steps, one.axis, one.sign,
                            one.maxabs)
            x = one.XF[0].copy()
            if store:
                out.hist[i, k + 1] = x
                out.uhist[i, k] = one.uhist[0, 0]
            done = k + 1
            mp, mf = max(mp, abs(x[0])), max(mf, abs(x[2]))
            axis, sign = int(one.axis[0]), int(one.sign[0])
            if axis != AXIS_NONE:
                break
        out.XF[i], out.steps[i], out.axis[i], out.sign[i] = x, done, axis, sign
        out.maxabs[i] = mp, mf

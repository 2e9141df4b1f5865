"""Propagators over true anomaly: compiled fixed-step RK4 and ABM4, and scipy's DOP853 reference.

Control is sampled at the start of each integration step and the flap *deflection* is held
over the step (zero-order hold, like the environment's control interval); the torque
``u_i(θ) = τ_i,max(θ) L(a_i)`` follows the dynamic pressure inside the step (Eq. 27).

Tumbling (loss of gravity orientation) is ``|ψ|`` or ``|φ|`` passing ``π/2``: the member
stops and its step, axis and sign are recorded.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np
from numba import njit, prange

from .control import (
    N_CTRL, PD, ControlLaw, FixedDeflection, NoControl, Proportional, law_deflection,
)
from .dynamics import derivatives, equilibrium_pitch, rhs
from .orbit import b_fe_ratio, lift
from .params import N_PARAMS, P_BFP, P_C1, P_E, P_K, P_LIFT, P_TAU1, P_TAU2, LibrationParams

METHODS = ("rk4", "abm4", "dop853")
AXIS_NONE, AXIS_PITCH, AXIS_ROLL = 0, 1, 2
AXIS_NAMES = (None, "pitch", "roll")
HALF_PI = 0.5 * math.pi


@njit(cache=True)
def _stage(theta: float, psi: float, dpsi: float, phi: float, dphi: float, p: np.ndarray,
           a1: float, a2: float) -> tuple[float, float, float, float]:
    """Derivatives with the held deflections turned into torques ``τ_i,max(θ) L(a_i)``."""
    e = p[P_E]
    r = b_fe_ratio(theta, p) if e != 0.0 else 1.0
    lc = p[P_LIFT]
    return rhs(math.sin(theta), 1.0 + e * math.cos(theta), p[P_BFP] * r, psi, dpsi, phi, dphi,
               p[P_K], e, p[P_C1], p[P_TAU1] * r * lift(a1, lc), p[P_TAU2] * r * lift(a2, lc))


@njit(cache=True)
def rk4_step(theta: float, x: np.ndarray, h: float, p: np.ndarray, a1: float, a2: float,
             out: np.ndarray) -> None:
    """One classical RK4 step of size ``h`` [rad] from ``x`` into ``out`` (may alias ``x``)."""
    x0, x1, x2, x3 = x[0], x[1], x[2], x[3]
    hh = 0.5 * h
    k10, k11, k12, k13 = _stage(theta, x0, x1, x2, x3, p, a1, a2)
    k20, k21, k22, k23 = _stage(theta + hh, x0 + hh * k10, x1 + hh * k11, x2 + hh * k12,
                                x3 + hh * k13, p, a1, a2)
    k30, k31, k32, k33 = _stage(theta + hh, x0 + hh * k20, x1 + hh * k21, x2 + hh * k22,
                                x3 + hh * k23, p, a1, a2)
    k40, k41, k42, k43 = _stage(theta + h, x0 + h * k30, x1 + h * k31, x2 + h * k32,
                                x3 + h * k33, p, a1, a2)
    s = h / 6.0
    out[0] = x0 + s * (k10 + 2.0 * (k20 + k30) + k40)
    out[1] = x1 + s * (k11 + 2.0 * (k21 + k31) + k41)
    out[2] = x2 + s * (k12 + 2.0 * (k22 + k32) + k42)
    out[3] = x3 + s * (k13 + 2.0 * (k23 + k33) + k43)


@njit(cache=True)
def _law(theta: float, x: np.ndarray, p: np.ndarray, c: np.ndarray) -> tuple[float, float]:
    code = c[0]
    if code == 0.0 or code == 3.0:  # none / fixed: no state needed
        return law_deflection(c, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, p[P_LIFT])
    r = b_fe_ratio(theta, p)
    dev = x[0] - equilibrium_pitch(theta, p) if code == 2.0 else 0.0
    return law_deflection(c, dev, x[1], x[2], x[3], p[P_TAU1] * r, p[P_TAU2] * r, p[P_LIFT])


@njit(cache=True)
def _tumble_check(x: np.ndarray) -> tuple[int, int]:
    """(axis, sign) of a tumble, axis 0 when none. A non-finite state counts as a tumble."""
    if not (abs(x[0]) <= HALF_PI):
        return AXIS_PITCH, 1 if x[0] > 0 else -1
    if not (abs(x[2]) <= HALF_PI):
        return AXIS_ROLL, 1 if x[2] > 0 else -1
    return AXIS_NONE, 0


@njit(cache=True)
def propagate_member(theta0: float, x0: np.ndarray, p: np.ndarray, c: np.ndarray, h: float,
                     nsteps: int, abm: bool, hist: np.ndarray, uhist: np.ndarray,
                     store: bool, xf: np.ndarray) -> tuple[int, int, int, float, float]:
    """Integrate one satellite for ``nsteps`` steps of ``h`` [rad] from ``θ0``.

    Writes the states into ``hist`` (nsteps+1, 4) and the torques ``(u1, u2)`` applied over
    each step into ``uhist`` (nsteps, 2) when ``store``; the last state into ``xf``.
    Returns ``(steps_done, tumble_axis, tumble_sign, max|ψ|, max|φ|)``; after a tumble the
    stored history is NaN.

    ``abm`` selects the 4th-order Adams–Bashforth–Moulton predictor–corrector (PECE) with an
    RK4 starter (the paper's method) instead of RK4.
    """
    x = x0.copy()
    xp = np.empty(4)
    f = np.zeros((4, 4))  # f[j] = derivative j steps back (ABM history)
    maxpsi = abs(x[0])
    maxphi = abs(x[2])
    if store:
        hist[0, :] = x
    axis, sign = _tumble_check(x)
    done = 0
    if axis == AXIS_NONE:
        for k in range(nsteps):
            theta = theta0 + k * h
            a1, a2 = _law(theta, x, p, c)
            if store:
                lc = p[P_LIFT]
                r = b_fe_ratio(theta, p)
                uhist[k, 0] = p[P_TAU1] * r * lift(a1, lc)
                uhist[k, 1] = p[P_TAU2] * r * lift(a2, lc)
            if abm:
                for j in range(3, 0, -1):
                    f[j, :] = f[j - 1, :]
                d0, d1, d2, d3 = _stage(theta, x[0], x[1], x[2], x[3], p, a1, a2)
                f[0, 0], f[0, 1], f[0, 2], f[0, 3] = d0, d1, d2, d3
            if not abm or k < 3:
                rk4_step(theta, x, h, p, a1, a2, x)
            else:
                s = h / 24.0
                for i in range(4):
                    xp[i] = x[i] + s * (55.0 * f[0, i] - 59.0 * f[1, i] + 37.0 * f[2, i]
                                        - 9.0 * f[3, i])
                g0, g1, g2, g3 = _stage(theta + h, xp[0], xp[1], xp[2], xp[3], p, a1, a2)
                x[0] += s * (9.0 * g0 + 19.0 * f[0, 0] - 5.0 * f[1, 0] + f[2, 0])
                x[1] += s * (9.0 * g1 + 19.0 * f[0, 1] - 5.0 * f[1, 1] + f[2, 1])
                x[2] += s * (9.0 * g2 + 19.0 * f[0, 2] - 5.0 * f[1, 2] + f[2, 2])
                x[3] += s * (9.0 * g3 + 19.0 * f[0, 3] - 5.0 * f[1, 3] + f[2, 3])
            done = k + 1
            maxpsi = max(maxpsi, abs(x[0]))
            maxphi = max(maxphi, abs(x[2]))
            if store:
                hist[k + 1, :] = x
            axis, sign = _tumble_check(x)
            if axis != AXIS_NONE:
                break
    if store and done < nsteps:
        hist[done + 1:, :] = np.nan
        uhist[done:, :] = np.nan
    xf[:] = x
    return done, axis, sign, maxpsi, maxphi


@njit(cache=True, parallel=True)
def propagate_batch(theta0: np.ndarray, X0: np.ndarray, P: np.ndarray, C: np.ndarray, h: float,
                    nsteps: int, abm: bool, store: bool, hist: np.ndarray, uhist: np.ndarray,
                    XF: np.ndarray, steps: np.ndarray, axis: np.ndarray, sign: np.ndarray,
                    maxabs: np.ndarray) -> None:
    """:func:`propagate_member` for N members in parallel (one compiled call).

    ``theta0`` (N,), ``X0`` (N, 4), ``P`` (N, N_PARAMS), ``C`` (N, N_CTRL); outputs
    ``XF`` (N, 4), ``steps``/``axis``/``sign`` (N,), ``maxabs`` (N, 2); with ``store``,
    ``hist`` (N, nsteps+1, 4) and ``uhist`` (N, nsteps, 2).
    """
    n = X0.shape[0]
    dummy_h = np.empty((1, 4))
    dummy_u = np.empty((1, 2))
    for i in prange(n):
        hi = hist[i] if store else dummy_h
        ui = uhist[i] if store else dummy_u
        xf = np.empty(4)
        d, a, s, mp, mf = propagate_member(theta0[i], X0[i], P[i], C[i], h, nsteps, abm, hi, ui,
                                           store, xf)
        XF[i, :] = xf
        steps[i] = d
        axis[i] = a
        sign[i] = s
        maxabs[i, 0] = mp
        maxabs[i, 1] = mf


@dataclass
class Trajectory:
    """Result of :func:`simulate`.

    Single trajectory: ``theta`` (M+1,) [rad], ``states`` (M+1, 4) ``[ψ, ψ', φ, φ']``,
    ``torques`` (M, 2) ``(u1, u2)`` applied over each step [-], scalar tumble record.
    Batch of N: ``states`` (N, M+1, 4) and ``torques`` (N, M, 2) (``None`` when
    ``store_history=False``), tumble record arrays of length N. After a tumble the history
    is cut (single) or NaN (batch).

    :ivar tumbled: whether the member tumbled (``|ψ|`` or ``|φ|`` passed π/2).
    :ivar tumble_orbit: orbits from ``θ0`` to the end of the step where it tumbled (NaN if not).
    :ivar tumble_axis: ``"pitch"``, ``"roll"`` or ``None``.
    :ivar tumble_sign: +1 or −1 (the paper's "clockwise tumbling" is pitch, −1), 0 if none.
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
    extra: dict = field(default_factory=dict)

    @property
    def orbits(self) -> np.ndarray:
        """True anomaly from the start in orbits [-]."""
        return (self.theta - self.theta[0]) / (2 * math.pi)


def _law_array(controller: Any) -> np.ndarray:
    if controller is None or controller == "none":
        return NoControl().as_array()
    if isinstance(controller, (NoControl, Proportional, PD, FixedDeflection)):
        return controller.as_array()
    if isinstance(controller, str):
        raise ValueError(f"controller must be 'none', a control law (Proportional, PD, "
                         f"NoControl, FixedDeflection) or a callable, got {controller!r}")
    raise TypeError(f"unsupported controller type {type(controller).__name__}")


def _check_state(x: np.ndarray) -> np.ndarray:
    x = np.asarray(x, dtype=np.float64)
    if x.ndim not in (1, 2) or x.shape[-1] != 4:
        raise ValueError(f"initial_state must have shape (4,) or (N, 4) "
                         f"[psi, dpsi, phi, dphi], got {x.shape}")
    if not np.all(np.isfinite(x)):
        raise ValueError("initial_state must be finite")
    return x


def simulate(params: LibrationParams | list[LibrationParams], initial_state: Any,
             orbits: float, controller: ControlLaw | Callable | str | None = None,
             theta0: float | np.ndarray = 0.0, step_deg: float = 3.0, method: str = "rk4",
             store_history: bool = True, rtol: float = 1e-11, atol: float = 1e-12) -> Trajectory:
    """Propagate the librations over ``orbits`` orbits of true anomaly.

    :param params: one :class:`LibrationParams`, or a list of N (one per batch member).
    :param initial_state: ``[ψ0, ψ0', φ0, φ0']`` [rad, rad/rad] or a batch of shape (N, 4).
    :param orbits: span [orbits]; rounded to a whole number of steps.
    :param controller: ``None``/``"none"``, a law (:class:`~gym_libration.control.Proportional`,
        :class:`~gym_libration.control.PD`, ...) evaluated inside the compiled loop, or a
        Python callable ``f(theta, state, params) -> (a1, a2)`` returning deflections (slow path).
    :param theta0: initial true anomaly [rad] (scalar or one per member).
    :param step_deg: step [deg of true anomaly]; default 3°, the paper's step.
    :param method: ``"rk4"``, ``"abm4"`` (the paper's predictor–corrector) or ``"dop853"``
        (scipy reference, adaptive inside each step, not for hot paths).
    :param store_history: keep the full history (batch runs may skip it).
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
    nsteps = max(1, int(round(orbits * 360.0 / step_deg)))

    if callable(controller) and not isinstance(controller, (NoControl, Proportional, PD,
                                                            FixedDeflection)):
        res = _simulate_callable(P, plist, X0, th0, h, nsteps, controller, method, rtol, atol)
    elif method == "dop853":
        C = np.tile(_law_array(controller), (n, 1))
        res = [_dop853_member(th0[i], X0[i], P[i], C[i], h, nsteps, None, rtol, atol)
               for i in range(n)]
    else:
        C = np.ascontiguousarray(np.tile(_law_array(controller), (n, 1)))
        res = None
    if res is None:
        store = store_history or single
        hist = np.empty((n, nsteps + 1, 4) if store else (1, 1, 4))
        uhist = np.empty((n, nsteps, 2) if store else (1, 1, 2))
        XF = np.empty((n, 4))
        steps = np.empty(n, np.int64)
        axis = np.empty(n, np.int64)
        sign = np.empty(n, np.int64)
        maxabs = np.empty((n, 2))
        propagate_batch(th0, X0, P, C, h, nsteps, method == "abm4", store, hist, uhist, XF,
                        steps, axis, sign, maxabs)
        if not store:
            hist = uhist = None
    else:
        hist = np.array([r[0] for r in res]) if (store_history or single) else None
        uhist = np.array([r[1] for r in res]) if (store_history or single) else None
        XF = np.array([r[2] for r in res])
        steps = np.array([r[3] for r in res])
        axis = np.array([r[4] for r in res])
        sign = np.array([r[5] for r in res])
        maxabs = np.array([[r[6], r[7]] for r in res])

    tumbled = axis != AXIS_NONE
    t_orbit = np.where(tumbled, steps * step_deg / 360.0, np.nan)
    theta = th0[0] + h * np.arange(nsteps + 1)
    if single:
        d = int(steps[0])
        keep = d + 1 if tumbled[0] else nsteps + 1
        return Trajectory(
            params=plist[0], theta=theta[:keep], states=hist[0, :keep], torques=uhist[0, :keep - 1],
            final_state=XF[0], tumbled=bool(tumbled[0]),
            tumble_orbit=float(t_orbit[0]) if tumbled[0] else None,
            tumble_axis=AXIS_NAMES[int(axis[0])], tumble_sign=int(sign[0]),
            max_abs_psi=float(maxabs[0, 0]), max_abs_phi=float(maxabs[0, 1]),
            method=method, step_deg=step_deg)
    return Trajectory(
        params=list(plist), theta=theta, states=hist, torques=uhist, final_state=XF,
        tumbled=tumbled, tumble_orbit=t_orbit,
        tumble_axis=np.array([AXIS_NAMES[int(a)] for a in axis], dtype=object),
        tumble_sign=sign.astype(int), max_abs_psi=maxabs[:, 0], max_abs_phi=maxabs[:, 1],
        method=method, step_deg=step_deg)


def _dop853_member(theta0: float, x0: np.ndarray, p: np.ndarray, c: np.ndarray | None, h: float,
                   nsteps: int, policy: Callable | None, rtol: float, atol: float) -> tuple:
    """Independent reference: scipy DOP853 over each control interval, same control hold."""
    from scipy.integrate import solve_ivp

    hist = np.full((nsteps + 1, 4), np.nan)
    uhist = np.full((nsteps, 2), np.nan)
    x = np.array(x0, dtype=float)
    hist[0] = x
    lc = p[P_LIFT]
    maxpsi, maxphi = abs(x[0]), abs(x[2])
    axis, sign = _tumble_check(x)
    done = 0
    uncontrolled = policy is None and c[0] == 0.0
    if axis == AXIS_NONE and uncontrolled:
        # One adaptive solve over the whole span with a terminal tumble event.
        def f(t: float, y: np.ndarray) -> tuple:
            return derivatives(t, y[0], y[1], y[2], y[3], p, 0.0, 0.0)

        def ev_psi(t: float, y: np.ndarray) -> float:
            return HALF_PI - max(abs(y[0]), abs(y[2]))

        ev_psi.terminal = True
        t_eval = theta0 + h * np.arange(nsteps + 1)
        sol = solve_ivp(f, (theta0, t_eval[-1]), x, method="DOP853", t_eval=t_eval,
                        rtol=rtol, atol=atol, events=ev_psi)
        m = sol.y.shape[1]
        hist[:m] = sol.y.T
        uhist[: max(m - 1, 0)] = 0.0
        x = sol.y[:, -1]
        done = m - 1
        if sol.status == 1:  # tumbled inside the step after the last sample
            x = sol.y_events[0][0]
            done = m
            if done <= nsteps:
                hist[done] = x
        maxpsi = max(maxpsi, float(np.nanmax(np.abs(hist[:, 0]))))
        maxphi = max(maxphi, float(np.nanmax(np.abs(hist[:, 2]))))
        if sol.status == 1:
            j = 0 if abs(x[0]) >= abs(x[2]) else 2
            axis, sign = (AXIS_PITCH if j == 0 else AXIS_ROLL), (1 if x[j] > 0 else -1)
        return hist, uhist, x, done, axis, sign, maxpsi, maxphi
    for k in range(nsteps if axis == AXIS_NONE else 0):
        theta = theta0 + k * h
        a1, a2 = policy(theta, x.copy()) if policy is not None else _law(theta, x, p, c)

        def f(t: float, y: np.ndarray, a1: float = a1, a2: float = a2) -> tuple:
            return _stage(t, y[0], y[1], y[2], y[3], p, a1, a2)

        r = b_fe_ratio(theta, p)
        uhist[k] = p[P_TAU1] * r * lift(a1, lc), p[P_TAU2] * r * lift(a2, lc)
        sol = solve_ivp(f, (theta, theta + h), x, method="DOP853", rtol=rtol, atol=atol)
        x = sol.y[:, -1].copy()
        hist[k + 1] = x
        done = k + 1
        maxpsi, maxphi = max(maxpsi, abs(x[0])), max(maxphi, abs(x[2]))
        axis, sign = _tumble_check(x)
        if axis != AXIS_NONE:
            break
    return hist, uhist, x, done, axis, sign, maxpsi, maxphi


def _simulate_callable(P: np.ndarray, plist: list, X0: np.ndarray, th0: np.ndarray, h: float,
                       nsteps: int, fn: Callable, method: str, rtol: float, atol: float) -> list:
    """Slow path: a Python policy ``fn(theta, state, params) -> (a1, a2)`` each step."""
    out = []
    for i in range(X0.shape[0]):
        def policy(theta: float, x: np.ndarray, q: LibrationParams = plist[i]) -> tuple:
            a = np.asarray(fn(theta, x, q), dtype=float).reshape(2)
            if not np.all(np.isfinite(a)):
                raise ValueError(f"controller returned a non-finite deflection {a} at "
                                 f"theta={theta:.6g}")
            return float(np.clip(a[0], -1, 1)), float(np.clip(a[1], -1, 1))

        if method == "dop853":
            out.append(_dop853_member(th0[i], X0[i], P[i], None, h, nsteps, policy, rtol, atol))
            continue
        hist = np.full((nsteps + 1, 4), np.nan)
        uhist = np.full((nsteps, 2), np.nan)
        x = X0[i].copy()
        hist[0] = x
        done, axis, sign = 0, 0, 0
        mp, mf = abs(x[0]), abs(x[2])
        xf = np.empty(4)
        c = np.zeros(N_CTRL)
        c[0] = 3.0
        for k in range(nsteps):
            c[1], c[2] = policy(th0[i] + k * h, x.copy())
            # One compiled step with the deflection held; ABM has no history across calls,
            # so the callable path integrates with RK4 steps.
            d, axis, sign, _, _ = propagate_member(th0[i] + k * h, x, P[i], c, h, 1, False,
                                                   hist[k:k + 2], uhist[k:k + 1], True, xf)
            x = xf.copy()
            done = k + 1
            mp, mf = max(mp, abs(x[0])), max(mf, abs(x[2]))
            if axis != AXIS_NONE:
                break
        out.append((hist, uhist, x, done, axis, sign, mp, mf))
    return out

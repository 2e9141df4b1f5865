"""``simulate``: the front end of the compiled propagator (:mod:`gym_libration.integrators`,
fixed-step RK4 and ABM4), and scipy's DOP853 as an independent reference.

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

from .checks import InputError, check_array, check_number
from .control import (
    N_CTRL,
    PD,
    ControlLaw,
    FixedDeflection,
    NoControl,
    Proportional,
    TrackingPD,
)
from .dynamics import derivatives
from .inputs import MIN_STEP_DEG, check_samples
from .integrators import (
    AXIS_NAMES,
    AXIS_NONE,
    AXIS_PITCH,
    AXIS_ROLL,
    law_at,
    propagate_batch,
    propagate_chunk,
    tumble_check,
)
from .orbit import b_fe_ratio, lift
from .params import (
    N_PARAMS,
    P_LIFT,
    P_TAU1,
    P_TAU2,
    LibrationParams,
)

METHODS = ("rk4", "abm4", "dop853")


class _Run:
    """What a single and a batch run share: the grid ``theta`` [rad] on the steps."""

    theta: np.ndarray

    @property
    def orbits(self) -> np.ndarray:
        """True anomaly from the start in orbits [-]."""
        return (self.theta - self.theta[0]) / (2 * math.pi)


@dataclass
class Trajectory(_Run):
    """Result of :func:`simulate` for one initial state.

    ``theta`` (M+1,) [rad], ``states`` (M+1, 4) ``[ψ, ψ', φ, φ']`` [rad, rad/rad],
    ``torques`` (M, 2) ``(u1, u2)`` applied over each step [-], cut at a tumble (a single
    trajectory always keeps its history, whatever ``store_history`` says).

    :ivar tumbled: whether the satellite tumbled (``|ψ|`` or ``|φ|`` passed π/2).
    :ivar tumble_orbit: orbits from ``θ0`` to the end of the step where it tumbled (None if not).
    :ivar tumble_axis: ``"pitch"``, ``"roll"`` or ``None``.
    :ivar tumble_sign: +1 or −1 (the paper's "clockwise tumbling" is pitch, −1), 0 if none.
    :ivar max_abs_psi: max ``|ψ|`` [rad] over the run (NaN after a blow-up), also ``φ``.
    :ivar steps: integration steps done (up to and including the tumbling step).
    """

    params: LibrationParams
    theta: np.ndarray
    states: np.ndarray | None
    torques: np.ndarray | None
    final_state: np.ndarray
    tumbled: bool
    tumble_orbit: float | None
    tumble_axis: str | None
    tumble_sign: int
    max_abs_psi: float
    max_abs_phi: float
    method: str
    step_deg: float
    steps: int


@dataclass
class BatchTrajectory(_Run):
    """Result of :func:`simulate` for a batch of N initial states: the fields of
    :class:`Trajectory` as arrays of length N (``tumble_orbit`` NaN where none tumbled,
    ``tumble_axis`` an object array of ``"pitch"``, ``"roll"``, ``None``), ``final_state``
    (N, 4), and the history ``states`` (N, M+1, 4), ``torques`` (N, M, 2), NaN after a
    tumble, only with ``store_history=True`` (``None`` by default: a batch's history is opt-in).
    """

    params: list[LibrationParams]
    theta: np.ndarray
    states: np.ndarray | None
    torques: np.ndarray | None
    final_state: np.ndarray
    tumbled: np.ndarray
    tumble_orbit: np.ndarray
    tumble_axis: np.ndarray
    tumble_sign: np.ndarray
    max_abs_psi: np.ndarray
    max_abs_phi: np.ndarray
    method: str
    step_deg: float
    steps: np.ndarray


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


def _real_array(name: str, x: Any, finite: bool = True) -> np.ndarray:
    """``x`` as float64, or ValueError naming ``name`` when it holds strings, booleans or
    complex numbers (the one number rule, :func:`gym_libration.checks.check_array`)."""
    return check_array(name, x, finite=finite)


#: The entries of a state, and the magnitudes :func:`simulate` accepts at the start: angles
#: within 2π [rad], rates within 1e4 [rad/rad] (a satellite that fast tumbles in its first
#: step; beyond, the integration's squares of the rates overflow into NaN).
STATE_NAMES = ("psi0", "dpsi0", "phi0", "dphi0")
MAX_ANGLE = 2.0 * math.pi
MAX_RATE = 1e4
#: The initial true anomalies :func:`simulate` accepts [rad]: beyond 1e6 a step of 3°
#: (0.05 rad) is lost to rounding (1e17 + h == 1e17).
MAX_THETA0 = 1e6


def _check_state(x: np.ndarray) -> np.ndarray:
    x = _real_array("initial_state", x, finite=False)
    if x.ndim not in (1, 2) or x.shape[-1] != 4 or (x.ndim == 2 and x.shape[0] == 0):
        raise ValueError(f"initial_state must have shape (4,) or (N, 4) with N >= 1 "
                         f"[psi, dpsi, phi, dphi], got shape {x.shape}")
    bad = ~np.isfinite(x)
    if np.any(bad):
        names = sorted({STATE_NAMES[j] for j in np.flatnonzero(bad) % 4})
        raise InputError(f"initial_state must be finite: {', '.join(names)} is not "
                         f"(allowed: finite numbers [rad, rad/rad])")
    limit = np.array([MAX_ANGLE, MAX_RATE, MAX_ANGLE, MAX_RATE])
    big = np.abs(x) > limit
    if np.any(big):
        k = int(np.flatnonzero(big)[0])
        j = k % 4
        raise InputError(f"initial_state: {STATE_NAMES[j]}={float(x.ravel()[k])!r} is outside "
                         f"the allowed range [{-limit[j]:g}, {limit[j]:g}] "
                         f"(angles within 2 pi, rates within {MAX_RATE:g} rad/rad: beyond, "
                         f"the integration overflows into NaN)")
    return x


def whole_steps(orbits: float, step_deg: float, names: tuple[str, str] = ("orbits", "step_deg")
                ) -> int:
    """The number of steps of ``step_deg`` [deg] in ``orbits`` [orbits]: InputError, naming
    them as ``names`` do, unless ``step_deg`` is in [MIN_STEP_DEG, 90], ``orbits`` in
    (0, 1e5] and a whole number (≥ 1) of steps, so that the span simulated is the span asked
    for (within 1e-9 of a step, for spans written as fractions)."""
    step = check_number(names[1], step_deg, MIN_STEP_DEG, 90.0)  # the resource limit first
    steps = check_number(names[0], orbits, 0.0, 1e5, lo_open=True) * 360.0 / step
    n = round(steps)
    if n < 1 or abs(steps - n) > 1e-9 * max(1.0, steps):
        raise InputError(f"{names[0]}={orbits!r} is not a whole number of steps of "
                         f"{names[1]}={step_deg!r} ({steps:.6g} steps): choose {names[0]} a "
                         f"multiple of {float(step_deg) / 360.0:.6g} orbits, or {names[1]} "
                         f"dividing {float(orbits) * 360.0:.6g} deg")
    return n


def simulate(params: LibrationParams | list[LibrationParams], initial_state: Any,
             orbits: float, controller: ControlLaw | Callable | str | None = None,
             theta0: float | np.ndarray = 0.0, step_deg: float = 3.0, method: str = "rk4",
             store_history: bool | None = None, rtol: float = 1e-11, atol: float = 1e-12
             ) -> Trajectory | BatchTrajectory:
    """Propagate the librations over ``orbits`` orbits of true anomaly.

    :param params: one :class:`LibrationParams`, or a list of N (one per batch member).
    :param initial_state: ``[ψ0, ψ0', φ0, φ0']`` [rad, rad/rad] or a batch of shape (N, 4).
    :param orbits: span [orbits]; a whole number of steps of ``step_deg`` (else ValueError,
        see :func:`whole_steps`).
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
    # "3" refused; the lower limit bounds the steps a call allocates
    step_deg = check_number("step_deg", step_deg, MIN_STEP_DEG, 90.0)
    orbits = check_number("orbits", orbits, 0.0, 1e5, lo_open=True)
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
    th0 = np.broadcast_to(np.asarray(
        check_number("theta0", theta0, -MAX_THETA0, MAX_THETA0))
        if isinstance(theta0, (int, float, np.number)) else _real_array("theta0", theta0),
        (n,)).copy()
    if not np.all(np.abs(th0) <= MAX_THETA0):
        raise InputError(f"theta0 must be finite numbers in [{-MAX_THETA0:g}, {MAX_THETA0:g}] "
                         f"[rad], got {th0}")
    h = math.radians(step_deg)
    nsteps = whole_steps(orbits, step_deg)
    check_samples("simulate: trajectories x steps", n, nsteps)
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
                _dop853_member(th0[i], X0[i], P[i], lambda t, x, c=C[i], p=P[i]: law_at(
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
        the angle or else of the rate; ``max |ψ|``, ``max |φ|`` are unknown (NaN). A batch
        member without history has no earlier state to report: its ``final_state`` is the
        initial state."""
        bad = ~np.all(np.isfinite(self.XF), axis=1)
        for i in np.flatnonzero(bad):
            xf = self.XF[i]
            axis = AXIS_PITCH if not (np.isfinite(xf[0]) and np.isfinite(xf[1])) else AXIS_ROLL
            j = 0 if axis == AXIS_PITCH else 2
            last = self.x0[i] if self.x0 is not None else np.zeros(4)
            k = max(int(self.steps[i]) - 1, 0)
            if self.store and k > 0:
                last = self.hist[i, k]
            ref = last[j] if last[j] != 0.0 else last[j + 1]
            self.axis[i], self.sign[i] = axis, 1 if ref >= 0 else -1
            self.steps[i] = k
            self.XF[i] = last
            self.maxabs[i] = np.nan
            if self.store:
                self.hist[i, k + 1:] = np.nan
                self.uhist[i, k:] = np.nan

    def __init__(self, n: int, nsteps: int, store: bool) -> None:
        self.store = store  # without history, hist/uhist are (1, 1, ·) placeholders
        self.hist = np.empty((n, nsteps + 1, 4) if store else (1, 1, 4))
        self.uhist = np.empty((n, nsteps, 2) if store else (1, 1, 2))
        self.XF = np.empty((n, 4))
        self.steps = np.empty(n, np.int64)
        self.axis = np.empty(n, np.int64)
        self.sign = np.empty(n, np.int64)
        self.maxabs = np.empty((n, 2))

    def trajectory(self, plist: list, th0: np.ndarray, h: float, nsteps: int, step_deg: float,
                   method: str, single: bool, store: bool) -> Trajectory | BatchTrajectory:
        self._overflowed()
        tumbled = self.axis != AXIS_NONE
        t_orbit = np.where(tumbled, self.steps * step_deg / 360.0, np.nan)
        theta = th0[0] + h * np.arange(nsteps + 1)
        if single:
            keep = int(self.steps[0]) + 1 if tumbled[0] else nsteps + 1
            return Trajectory(
                params=plist[0], theta=theta[:keep],
                states=self.hist[0, :keep] if store else None,
                torques=self.uhist[0, :keep - 1] if store else None, final_state=self.XF[0],
                tumbled=bool(tumbled[0]), tumble_orbit=float(t_orbit[0]) if tumbled[0] else None,
                tumble_axis=AXIS_NAMES[int(self.axis[0])], tumble_sign=int(self.sign[0]),
                max_abs_psi=float(self.maxabs[0, 0]), max_abs_phi=float(self.maxabs[0, 1]),
                method=method, step_deg=step_deg, steps=int(self.steps[0]))
        return BatchTrajectory(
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
    hist = out.hist[i] if out.store else None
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
        store = out.store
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

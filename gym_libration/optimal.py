"""Minimum-time damping by trajectory optimization: the physical limit on every scenario.

For one scenario this module finds the open-loop flap-deflection sequence ``a_k ∈ [−1, 1]²``,
piecewise constant over the environment's control interval (3° of true anomaly, torque
``u_i = τ_i,max(θ) L(a_i)``, Eqs. 25–27, exactly as the env applies it), that brings the
satellite into the damping band of :func:`gym_libration.benchmark.metrics.damping_time` in the fewest
control intervals and keeps it there.

Problem (discrete, direct single shooting over the control grid ``θ_k = θ0 + k h``)::

    minimise s  over  a_0 … a_{N−1},   N = s + L   (L = one orbit, 120 intervals)
    subject to  x_{k+1} = F(θ_k, x_k, a_k)              (one RK4 step of Eqs. 21, 5b)
                |x_k − r_k| ≤ 0.9 · band   for s ≤ k < N  (band = tol, rate_tol of the metric)
                |x_N − r_N| ≤ 1e-3 · band                  (on the reference at the end)
                |ψ_k|, |φ_k| ≤ π/2 − 0.1                    (no tumbling on the way)

where ``r_k`` is the reference motion the metric settles on: the equilibrium ``(ψ_e, 0, 0, 0)``
for ``e = 0``; for ``e > 0`` the periodic motion of the *hold* law that runs after the sequence
(``hold="none"``: the forced periodic solution of the uncontrolled satellite; ``hold="pd"``:
the limit cycle of the tuned PD law). Ending on the reference and handing over to the hold law
keeps the satellite there to the horizon, which the replay verifies. For a fixed ``s`` the
constraints form a bounded nonlinear least-squares feasibility problem (hinge residuals);
feasibility is monotone in ``s`` (a sequence feasible for ``s`` followed by one step of the hold
law is feasible for ``s + 1``), so ``s`` is found by bisection between 0 and the tuned PD's
damping time, warm-started from the PD's own deflections and from the last feasible sequence
compressed in time. The local solver can miss a feasible ``s``: the result is an *achievable*
time (an upper bound on the true minimum), never an optimistic one.

Why scipy single shooting and not CasADi + IPOPT: the equations of motion exist once, in the
compiled :func:`gym_libration.dynamics.rhs`. A CasADi model would be a second, symbolic copy,
and a ``casadi.Callback`` around the propagator would still need the Jacobian from us. With four
states and two controls the Jacobian is cheap to build exactly for the discrete map: the
compiled :func:`_shoot` takes the project's :func:`gym_libration.integrators.rk4_step` for each
interval and its 4×6 step Jacobian by central differences of that same step; the residual
gradients are chained backwards (adjoint) in :func:`_residuals`. scipy's bounded
``least_squares`` (trust-region reflective) handles ``|a| ≤ 1`` directly. No casadi needed.

Verify, do not trust: :func:`replay` runs the sequence through :func:`gym_libration.simulate`
(the project's propagator, same 3° zero-order hold), continues with the hold law to the
scenario's horizon, and measures :func:`gym_libration.benchmark.metrics.damping_metrics`. The reported
bound is that replayed damping time.

Solved scenarios are cached as JSON in :func:`cache_dir` (``$GYM_LIBRATION_CACHE/optimal`` or
``~/.cache/gym_libration/optimal``), one file per scenario keyed by a SHA-256 of the scenario
fields, the solver settings and :data:`SOLVER_VERSION`.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import time
from collections.abc import Iterable
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numba import njit
from scipy.optimize import least_squares
from scipy.sparse import csr_matrix

from . import defaults as D
from .benchmark.metrics import RATE_TOL, TOL, damping_metrics
from .benchmark.scenarios import Scenario
from .control import PD, NoControl, law_deflection
from .dynamics import equilibrium_pitch
from .integrators import rk4_step
from .orbit import b_fe_ratio, lift_inverse
from .params import P_LIFT, P_TAU1, P_TAU2, LibrationParams
from .propagate import simulate
from .reference import reference_motion, samples_per_orbit

#: Bumped whenever a change makes cached solutions stale.
SOLVER_VERSION = 3
#: Hold laws that may run after the optimal sequence (see the module docstring).
HOLDS = ("none", "pd")
#: Holds a scenario may ask for: ``"best"`` solves both (for ``e > 0``) and keeps the faster.
SCENARIO_HOLDS = ("best", *HOLDS)
#: Statuses of :class:`OptimalResult`.
STATUSES = ("solved", "tumbling_start", "horizon_too_short", "no_reference", "no_solution")
#: Fraction of the metric band the optimizer aims inside (slack for the replay).
BAND_MARGIN = 0.9
#: Terminal accuracy on the reference, as a fraction of the band.
TERMINAL_TOL = 1e-3
#: The path keeps ``|ψ|, |φ| ≤ π/2 − GUARD`` [rad] (tumbling is ``π/2``).
GUARD = 0.1
#: Default warm-start / hold PD gains until tuned gains are shipped.
DEFAULT_PD = PD(kp1=1.0, kd1=1.5, kp2=1.0, kd2=1.5)
#: Iterations per least-squares solve when refining a policy's sequence (full horizon: costly).
REFINE_NFEV = 50
#: Further PD laws whose trajectories warm-start the local solver (several homotopy classes).
EXTRA_WARM = (DEFAULT_PD, PD(kp1=3.0, kd1=3.0, kp2=3.0, kd2=3.0))


# --------------------------------------------------------------------------------------------
# Compiled shooting and residuals
# --------------------------------------------------------------------------------------------

@njit(cache=True)
def _shoot(theta0: float, x0: np.ndarray, p: np.ndarray, a: np.ndarray, h: float,
           X: np.ndarray, A: np.ndarray, B: np.ndarray, jac: bool, eps: float) -> None:
    """Propagate the deflections ``a`` (N, 2) with one :func:`rk4_step` per interval.

    Writes the states ``X`` (N+1, 4); with ``jac``, the step Jacobians of the discrete map
    ``A[k] = ∂x_{k+1}/∂x_k`` (4, 4) and ``B[k] = ∂x_{k+1}/∂a_k`` (4, 2) by central
    differences of the same step (step ``eps``).
    """
    n = a.shape[0]
    X[0, :] = x0
    xp = np.empty(4)
    xm = np.empty(4)
    op = np.empty(4)
    om = np.empty(4)
    for k in range(n):
        th = theta0 + k * h
        a1 = a[k, 0]
        a2 = a[k, 1]
        rk4_step(th, X[k], h, p, a1, a2, X[k + 1])
        if not jac:
            continue
        for i in range(4):
            xp[:] = X[k]
            xm[:] = X[k]
            xp[i] += eps
            xm[i] -= eps
            rk4_step(th, xp, h, p, a1, a2, op)
            rk4_step(th, xm, h, p, a1, a2, om)
            for r in range(4):
                A[k, r, i] = (op[r] - om[r]) / (2.0 * eps)
        rk4_step(th, X[k], h, p, a1 + eps, a2, op)
        rk4_step(th, X[k], h, p, a1 - eps, a2, om)
        for r in range(4):
            B[k, r, 0] = (op[r] - om[r]) / (2.0 * eps)
        rk4_step(th, X[k], h, p, a1, a2 + eps, op)
        rk4_step(th, X[k], h, p, a1, a2 - eps, om)
        for r in range(4):
            B[k, r, 1] = (op[r] - om[r]) / (2.0 * eps)


@njit(cache=True)
def _backprop(g: np.ndarray, k: int, A: np.ndarray, B: np.ndarray, row: np.ndarray) -> None:
    """``row[2j:2j+2] = gᵀ ∂x_k/∂a_j`` for ``j < k`` (adjoint of the discrete map)."""
    lam = g.copy()
    tmp = np.empty(4)
    for j in range(k - 1, -1, -1):
        row[2 * j] = lam[0] * B[j, 0, 0] + lam[1] * B[j, 1, 0] + lam[2] * B[j, 2, 0] \
            + lam[3] * B[j, 3, 0]
        row[2 * j + 1] = lam[0] * B[j, 0, 1] + lam[1] * B[j, 1, 1] + lam[2] * B[j, 2, 1] \
            + lam[3] * B[j, 3, 1]
        for c in range(4):
            tmp[c] = lam[0] * A[j, 0, c] + lam[1] * A[j, 1, c] + lam[2] * A[j, 2, c] \
                + lam[3] * A[j, 3, c]
        lam[:] = tmp


@njit(cache=True)
def _residuals(X: np.ndarray, A: np.ndarray, B: np.ndarray, ref: np.ndarray, band: np.ndarray,
               s: int, margin: float, term_scale: float, guard: float, jac: bool,
               r: np.ndarray, J: np.ndarray) -> None:
    """Feasibility residuals (all zero iff feasible) and, with ``jac``, their Jacobian.

    ``r[0:4]``: terminal offset ``(x_N − r_N)/(band · term_scale)``; ``r[4 + k]`` for
    ``k = 1 … N``: sum of squared hinges ``max(0, |x_k − r_k|/band − margin)²`` over the four
    components when ``s ≤ k < N``, plus ``max(0, (|ψ_k| − guard)/band_ψ)²`` and the same
    for ``φ`` (tumble guard). ``ref`` (N+1, 4) is the reference at the same samples.
    """
    n = X.shape[0] - 1
    g = np.zeros(4)
    if jac:
        J[:, :] = 0.0
    for i in range(4):
        w = 1.0 / (band[i] * term_scale)
        r[i] = (X[n, i] - ref[n, i]) * w
        if jac:
            g[:] = 0.0
            g[i] = w
            _backprop(g, n, A, B, J[i])
    for k in range(1, n + 1):
        val = 0.0
        g[:] = 0.0
        if s <= k < n:
            for i in range(4):
                d = (X[k, i] - ref[k, i]) / band[i]
                hng = abs(d) - margin
                if hng > 0.0:
                    val += hng * hng
                    g[i] += 2.0 * hng * (1.0 if d > 0 else -1.0) / band[i]
        for i in (0, 2):
            hng = (abs(X[k, i]) - guard) / band[i]
            if hng > 0.0:
                val += hng * hng
                g[i] += 2.0 * hng * (1.0 if X[k, i] > 0 else -1.0) / band[i]
        r[3 + k] = val
        if jac and val > 0.0:
            _backprop(g, k, A, B, J[3 + k])


@njit(cache=True)
def _track(theta0: float, x0: np.ndarray, p: np.ndarray, c: np.ndarray, ref: np.ndarray,
           h: float, a: np.ndarray, X: np.ndarray) -> None:
    """Warm start: the saturated PD law ``c`` (:func:`law_deflection`) applied to the offset
    from the reference ``ref`` (n, 4) (sample ``k`` has phase ``k mod n``), one
    :func:`rk4_step` per interval; deflections into ``a`` (N, 2), states into ``X`` (N+1, 4).
    For ``e = 0`` it is the PD law itself."""
    n = ref.shape[0]
    X[0, :] = x0
    for k in range(a.shape[0]):
        th = theta0 + k * h
        r = ref[k % n]
        x = X[k]
        q = b_fe_ratio(th, p)
        a1, a2 = law_deflection(c, x[0] - r[0], x[1] - r[1], x[2] - r[2], x[3] - r[3],
                                p[P_TAU1] * q, p[P_TAU2] * q, p[P_LIFT])
        a[k, 0] = a1
        a[k, 1] = a2
        rk4_step(th, x, h, p, a1, a2, X[k + 1])


# --------------------------------------------------------------------------------------------
# Reference motion
# --------------------------------------------------------------------------------------------

def reference_orbit(params: LibrationParams, theta0: float, hold: str = "none",
                    hold_law: PD = DEFAULT_PD, step_deg: float = D.STEP_DEG) -> np.ndarray:
    """The periodic motion the damping metric settles on, one orbit sampled at ``θ0 + k h``.

    Returns (n, 4) ``[ψ, ψ', φ, φ']`` for ``k = 0 … n−1`` (n samples per orbit); sample ``k``
    of any trajectory on the control grid has phase ``k mod n``.

    * ``e = 0``: the equilibrium ``(ψ_e, 0, 0, 0)`` (Eq. 23, exact root) for either hold.
    * ``e > 0``, ``hold="none"``: the forced 2π-periodic solution of the uncontrolled
      satellite on the control grid, the env's reference motion
      (:func:`gym_libration.reference.reference_motion`, one definition).
    * ``e > 0``, ``hold="pd"``: the limit cycle of ``hold_law``, the steady state of a long
      closed-loop run from the equilibrium (checked periodic to 1e-10).
    """
    if hold not in HOLDS:
        raise ValueError(f"hold must be one of {HOLDS}, got {hold!r}")
    n = samples_per_orbit(step_deg)
    pa = params.as_array()
    if params.e == 0.0:
        ref = np.zeros((n, 4))
        ref[:, 0] = equilibrium_pitch(theta0, pa)
        return ref
    if hold == "none":
        ref = reference_motion(params, step_deg, theta0)
        if not ref.exists:
            raise ValueError(f"no forced periodic libration found for K={params.K}, "
                             f"e={params.e}, B_fp={params.B_fp} (past the fold of its branch)")
        return ref.states
    x = np.array([equilibrium_pitch(theta0, pa), 0.0, 0.0, 0.0])
    for _ in range(20):  # 10 orbits per round until periodic
        traj = simulate(params, x, 10.0, controller=hold_law, theta0=theta0, step_deg=step_deg)
        if traj.tumbled:
            raise ValueError(f"the hold law {hold_law} does not hold this satellite ({params})")
        last = traj.states[-n - 1:]
        x = traj.final_state.copy()
        if np.max(np.abs(last[-1] - last[0])) < 1e-10:
            return last[:n].copy()
    raise ValueError(f"the hold law {hold_law} has no periodic steady state for {params}")


# --------------------------------------------------------------------------------------------
# Solver
# --------------------------------------------------------------------------------------------

@dataclass
class OptimalResult:
    """Outcome of :func:`minimum_time` for one initial condition.

    :ivar status: ``"solved"``; ``"tumbling_start"`` (already tumbled, or the tuned PD
        tumbles and no sequence found keeps ``|ψ|, |φ|`` below π/2); ``"horizon_too_short"``
        (no sequence found settles and stays settled for one orbit within the horizon);
        ``"no_reference"`` (``e > 0`` and neither a forced periodic libration nor a limit cycle
        of the hold PD exists to settle on); ``"no_solution"`` (the replay of the optimizer's
        sequence did not settle: a solver failure, reported rather than hidden).
    :ivar message: one line saying why.
    :ivar damping_time_orbits: the optimizer's minimum time: first sample of the band
        ``s h / 2π`` [orbits] (``None`` unless solved).
    :ivar replayed_damping_time_orbits: damping time of the replayed sequence with the
        project's metric [orbits]: the reported bound (``None`` when not settled).
    :ivar entry_step: ``s``, first control interval inside the band.
    :ivar deflections: the optimal sequence (N, 2) ``[a1, a2]`` [-] over the control grid.
    :ivar hold: law after the sequence (``"none"`` or ``"pd"``); ``"pd"`` also when ``"none"``
        was asked but the uncontrolled satellite has no forced periodic libration (for
        ``e > 0``), so the PD limit cycle is the target.
    :ivar warm_damping_time_orbits: damping time of the warm-start PD law [orbits].
    :ivar replay: :class:`~gym_libration.benchmark.metrics.DampingMetrics` of the replay, as a dict.
    :ivar wall_s: wall-clock time of the solve [s]. :ivar solves: least-squares solves run.
    :ivar cached: read from the cache (``wall_s`` is then the original solve's).
    :ivar source: ``"optimizer"``, or the classical policy whose own sequence was faster
        (:func:`policy_sequence`), ``"<policy>+optimizer"`` when the optimizer warm-started
        from it (:func:`refine_sequence`) improved it.
    :ivar refined: the policy's sequence went through :func:`refine_sequence`.
    """

    status: str
    message: str
    damping_time_orbits: float | None = None
    replayed_damping_time_orbits: float | None = None
    entry_step: int | None = None
    deflections: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    hold: str = "none"
    warm_damping_time_orbits: float | None = None
    replay: dict | None = None
    wall_s: float = 0.0
    solves: int = 0
    cached: bool = False
    source: str = "optimizer"
    refined: bool = False

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict (the deflections as a list of pairs)."""
        d = asdict(self)
        d["deflections"] = np.asarray(self.deflections).tolist()
        return d

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> OptimalResult:
        """Inverse of :meth:`to_dict`."""
        d = dict(d)
        d["deflections"] = np.asarray(d.get("deflections", []), dtype=float).reshape(-1, 2)
        return cls(**d)


def _finite_or_none(v: float) -> float | None:
    return float(v) if math.isfinite(v) else None


class _Problem:
    """The fixed-``s`` feasibility problem of the module docstring, for one initial state."""

    def __init__(self, params: LibrationParams, x0: np.ndarray, theta0: float, ref: np.ndarray,
                 band: np.ndarray, step_deg: float, tail: int, max_nfev: int) -> None:
        self.pa = params.as_array()
        self.x0 = np.asarray(x0, dtype=float)
        self.theta0 = float(theta0)
        self.ref = ref
        self.band = band
        self.h = math.radians(step_deg)
        self.tail = tail
        self.max_nfev = max_nfev
        self.solves = 0
        self.last = np.zeros((0, 2))  # the last sequence tried by :meth:`search`
        self.progress: Any = None  # called with a short status line before every search
        # refinement of a policy's sequence (:func:`refine_sequence`): a fixed length, no
        # terminal constraint, a narrower margin and the replayed metric as feasibility test
        self.fixed_n: int | None = None
        self.margin = BAND_MARGIN
        self.term_scale = TERMINAL_TOL
        self.check: Any = None

    def states(self, a: np.ndarray) -> np.ndarray:
        """States (N+1, 4) of the deflections ``a`` (N, 2) on the control grid."""
        n = a.shape[0]
        X = np.empty((n + 1, 4))
        dummy = np.empty((1, 4, 4)), np.empty((1, 4, 2))
        _shoot(self.theta0, self.x0, self.pa, np.ascontiguousarray(a), self.h, X, dummy[0],
               dummy[1], False, 1e-6)
        return X

    def ref_at(self, n: int) -> np.ndarray:
        """Reference at samples ``0 … n`` (n+1, 4)."""
        return self.ref[np.arange(n + 1) % self.ref.shape[0]]

    def feasible(self, a: np.ndarray, s: int) -> bool:
        """Whether ``a`` meets every constraint for entry sample ``s`` (with replay slack)."""
        if self.check is not None:
            return bool(self.check(a, s))
        X = self.states(a)
        n = a.shape[0]
        if not np.all(np.isfinite(X)):
            return False
        dev = np.abs(X - self.ref_at(n)) / self.band
        if np.any(dev[n] > TERMINAL_TOL) or np.any(dev[s:n] > BAND_MARGIN + 0.05):
            return False
        return bool(np.all(np.abs(X[1:, [0, 2]]) <= 0.5 * math.pi - GUARD + 1e-3))

    def solve(self, s: int, guess: np.ndarray) -> np.ndarray:
        """Bounded least squares from ``guess`` for entry sample ``s``; the sequence found."""
        n = s + self.tail if self.fixed_n is None else self.fixed_n
        g = np.zeros((n, 2))
        m = min(n, guess.shape[0])
        g[:m] = guess[:m]
        z0 = np.clip(g, -1.0, 1.0).ravel()
        ref = self.ref_at(n)
        X = np.empty((n + 1, 4))
        A = np.empty((n, 4, 4))
        B = np.empty((n, 4, 2))
        r = np.empty(n + 4)
        J = np.empty((n + 4, 2 * n))
        cache: dict[str, Any] = {}

        def evaluate(z: np.ndarray) -> None:
            if cache.get("z") is not None and np.array_equal(cache["z"], z):
                return
            _shoot(self.theta0, self.x0, self.pa, z.reshape(n, 2), self.h, X, A, B, True, 1e-6)
            if not np.all(np.isfinite(X)):
                r[:] = np.inf
                J[:, :] = 0.0
            else:
                _residuals(X, A, B, ref, self.band, s, self.margin, self.term_scale,
                           0.5 * math.pi - GUARD, True, r, J)
            cache["z"] = z.copy()

        def fun(z: np.ndarray) -> np.ndarray:
            evaluate(z)
            return r.copy()

        def jac(z: np.ndarray) -> csr_matrix:
            evaluate(z)
            return csr_matrix(J)  # few rows are active: sparse products keep lsmr cheap

        def stop_when_feasible(intermediate_result: Any) -> None:
            if self.feasible(intermediate_result.x.reshape(n, 2), s):
                raise StopIteration

        self.solves += 1
        evaluate(z0)
        if not np.all(np.isfinite(r)):
            return g
        sol = least_squares(fun, z0, jac=jac, bounds=(-1.0, 1.0), method="trf",
                            tr_solver="lsmr", x_scale=1.0, ftol=1e-12, xtol=1e-12, gtol=1e-12,
                            max_nfev=self.max_nfev, callback=stop_when_feasible)
        return sol.x.reshape(n, 2)

    def search(self, s: int, guesses: Iterable[np.ndarray]) -> np.ndarray | None:
        """The first feasible sequence for entry ``s`` from the guesses in turn, or None."""
        if self.progress is not None:
            self.progress(f"entry {s / (self.ref.shape[0]):.3f} orbits, {self.solves} solves")
        for guess in guesses:
            a = self.solve(s, guess)
            self.last = a
            if self.feasible(a, s):
                return a
        return None


def _compress(a: np.ndarray, s_from: int, s_to: int, tail: int) -> np.ndarray:
    """Warm start for entry ``s_to`` from a sequence for ``s_from``: the approach part resampled
    onto ``s_to`` intervals, then the holding tail."""
    if s_to <= 0:
        return a[s_from:s_from + tail].copy()
    idx = np.minimum((np.arange(s_to) * s_from) // max(s_to, 1), max(s_from - 1, 0))
    return np.vstack([a[idx], a[s_from:s_from + tail]])


def replay(params: LibrationParams, x0: np.ndarray, theta0: float, deflections: np.ndarray,
           orbits: int, hold: str = "none", hold_law: PD = DEFAULT_PD,
           step_deg: float = D.STEP_DEG) -> tuple[np.ndarray, np.ndarray, np.ndarray, bool]:
    """Replay a deflection sequence through :func:`gym_libration.simulate`, then the hold law.

    :returns: ``(theta, states, torques, tumbled)`` over ``orbits`` orbits on the control grid
        (the inputs of :func:`gym_libration.benchmark.metrics.damping_metrics`).
    """
    n_orb = samples_per_orbit(step_deg)
    h = math.radians(step_deg)
    total = int(orbits) * n_orb
    a = np.clip(np.asarray(deflections, dtype=float).reshape(-1, 2), -1.0, 1.0)[:total]
    n = a.shape[0]
    theta = theta0 + h * np.arange(total + 1)
    states = np.full((total + 1, 4), np.nan)
    torques = np.full((total, 2), np.nan)
    states[0] = x0
    x = np.asarray(x0, dtype=float)
    done = 0
    if n > 0:
        def sequence(th: float, state: np.ndarray, q: LibrationParams) -> tuple[float, float]:
            k = min(round((th - theta0) / h), n - 1)
            return float(a[k, 0]), float(a[k, 1])

        seg = simulate(params, x, n / n_orb, controller=sequence, theta0=theta0,
                       step_deg=step_deg)
        m = len(seg.theta)
        states[:m] = seg.states
        torques[:m - 1] = seg.torques
        if seg.tumbled:
            return theta, states, torques, True
        x, done = seg.final_state, n
    if done < total:
        law = NoControl() if hold == "none" else hold_law
        seg = simulate(params, x, (total - done) / n_orb, controller=law,
                       theta0=theta0 + done * h, step_deg=step_deg)
        m = len(seg.theta)
        states[done:done + m] = seg.states
        torques[done:done + m - 1] = seg.torques
        if seg.tumbled:
            return theta, states, torques, True
    return theta, states, torques, False


def fallback_laws() -> list[tuple[str, Any]]:
    """The classical policies whose own sequences bound every solve from above
    (:func:`minimum_time`): tuned PD, tuned proportional and the paper's proportional law
    (``gym_libration/data/tuned_gains.json``); :data:`DEFAULT_PD` without tuned gains."""
    from .benchmark.policies import tuned_gains
    from .control import Proportional

    try:
        g = tuned_gains()
    except (FileNotFoundError, ValueError):
        return [("pd", DEFAULT_PD)]
    out: list[tuple[str, Any]] = []
    for name, key, cls, names in (("tuned-pd", "pd", PD, ("kp1", "kd1", "kp2", "kd2")),
                                  ("tuned-proportional", "proportional", Proportional,
                                   ("mu1", "mu2")),
                                  ("paper-proportional", "paper", Proportional, ("mu1", "mu2"))):
        try:
            out.append((name, cls(**{n: float(g[key][n]) for n in names})))
        except (KeyError, TypeError, ValueError):
            continue
    return out


def _law_sequence(params: LibrationParams, torques: np.ndarray, theta: np.ndarray) -> np.ndarray:
    """The deflections (M, 2) that give ``torques`` (M, 2) on the grid ``theta`` (M+1,)
    (inverse of Eqs. 25–27: ``a = L⁻¹(u / τ_max(θ))``)."""
    pa = params.as_array()
    tau = np.array([params.tau1_max, params.tau2_max])
    ratio = np.array([b_fe_ratio(t, pa) for t in theta[:-1]])[:, None]
    frac = np.clip(torques / np.where(tau * ratio > 0, tau * ratio, 1.0), -1.0, 1.0)
    return np.vectorize(lift_inverse)(frac, pa[P_LIFT])


def policy_sequence(params: LibrationParams, x0: Any, theta0: float, orbits: int,
                    laws: Iterable[tuple[str, Any]] | None = None, tol: float = TOL,
                    rate_tol: float = RATE_TOL, step_deg: float = D.STEP_DEG
                    ) -> tuple[float, str, np.ndarray, dict] | None:
    """The fastest classical policy as an open-loop sequence: each law of ``laws`` (default
    :func:`fallback_laws`) is run over the horizon, its torques are turned back into
    deflections and the sequence is replayed (:func:`replay`) and measured.

    :returns: ``(replayed damping time [orbits], law name, deflections (M, 2), replay
        metrics)`` of the fastest law that settles, or None when none does. Any policy's
        closed-loop run is an achievable open-loop sequence, so this bounds the minimum time
        wherever a classical policy settles.
    """
    x0 = np.asarray(x0, dtype=float).reshape(4)
    n_orb = samples_per_orbit(step_deg)
    total = int(orbits) * n_orb
    wth = theta0 + math.radians(step_deg) * np.arange(total + 1)
    best = None
    for name, law in (fallback_laws() if laws is None else laws):
        tr = simulate(params, x0, float(orbits), controller=law, theta0=theta0,
                      step_deg=step_deg)
        if tr.tumbled or len(tr.theta) != total + 1:
            continue
        a = _law_sequence(params, np.asarray(tr.torques), wth)
        th, st, tq, tumbled = replay(params, x0, theta0, a, orbits, "none", DEFAULT_PD, step_deg)
        m = damping_metrics(th, st, tq, params, tumbled, tol, rate_tol)
        t = _finite_or_none(m.damping_time_orbits)
        if t is not None and (best is None or t < best[0]):
            best = (t, name, a, m.to_dict())
    return best


def refine_sequence(params: LibrationParams, x0: Any, theta0: float, orbits: int,
                    deflections: np.ndarray, tol: float = TOL, rate_tol: float = RATE_TOL,
                    step_deg: float = D.STEP_DEG, max_nfev: int = 200, progress: Any = None
                    ) -> tuple[float, np.ndarray, dict, int] | None:
    """The optimizer warm-started from a policy's own sequence over the whole horizon.

    The reference is the last orbit of the sequence's replay (the motion that policy settles
    on); for a fixed entry sample ``s`` the constraints are ``|x_k − r_k| ≤ 0.45·band`` for
    ``s ≤ k < N`` (so that the new last orbit stays within the band of the old) over the full
    horizon ``N`` without a terminal constraint, and a candidate counts as feasible when its
    replay settles by ``s`` (:func:`gym_libration.benchmark.metrics.damping_metrics`). ``s`` is bisected
    below the policy's entry.

    :returns: ``(replayed damping time [orbits], deflections, replay metrics, solves)`` of the
        fastest sequence found, or None when the replay of ``deflections`` does not settle.
    """
    x0 = np.asarray(x0, dtype=float).reshape(4)
    n_orb = samples_per_orbit(step_deg)
    total = int(orbits) * n_orb
    a0 = np.clip(np.asarray(deflections, dtype=float).reshape(-1, 2), -1.0, 1.0)[:total]
    if a0.shape[0] < total:
        return None

    def measure(a: np.ndarray) -> tuple[float | None, dict, np.ndarray]:
        th, st, tq, tumbled = replay(params, x0, theta0, a, orbits, "none", DEFAULT_PD,
                                     step_deg)
        m = damping_metrics(th, st, tq, params, tumbled, tol, rate_tol)
        return _finite_or_none(m.damping_time_orbits), m.to_dict(), st

    t0, m0, st0 = measure(a0)
    if t0 is None:
        return None
    band = np.array([tol, rate_tol, tol, rate_tol])
    prob = _Problem(params, x0, theta0, st0[total - n_orb:total].copy(), band, step_deg, 0,
                    max_nfev)
    prob.fixed_n, prob.margin, prob.term_scale = total, 0.5 * BAND_MARGIN, 1e12
    prob.progress = progress
    found: list[Any] = [None]  # (sequence, time, metrics) of the last feasible check

    def check(a: np.ndarray, s: int) -> bool:
        t, m, _ = measure(a)
        if t is not None and t * n_orb <= s + 1e-9:
            found[0] = (a, t, m)
            return True
        return False

    prob.check = check
    best, t_best, m_best = a0, t0, m0
    lo, hi = -1, int(round(t0 * n_orb))
    while hi - lo > 1:
        mid = (lo + hi) // 2
        a = prob.search(mid, [best] if best is a0 else [best, a0])
        if a is None:
            lo = mid
            continue
        t, m = found[0][1:] if found[0] is not None and found[0][0] is a else measure(a)[:2]
        best, t_best, m_best = a, t, m
        hi = min(mid, int(round(t * n_orb)))
    return t_best, best, m_best, prob.solves


def minimum_time(params: LibrationParams, x0: Any, theta0: float = 0.0,
                 orbits: int = D.EVAL_ORBITS, hold: str = "none", hold_law: PD | None = None,
                 warm_law: PD | None = None, tol: float = TOL, rate_tol: float = RATE_TOL,
                 step_deg: float = D.STEP_DEG, max_nfev: int = 200,
                 laws: Iterable[tuple[str, Any]] | None = None,
                 progress: Any = None, refine: bool = True) -> OptimalResult:
    """Minimum-time damping sequence for one initial condition (see the module docstring).

    The optimizer's replayed time is compared with the classical policies' own sequences
    (:func:`policy_sequence`, ``laws``: default :func:`fallback_laws`): where a policy settles
    faster, or the optimizer finds nothing (e.g. std-34, where the tuned PD settles only after
    8 orbits), the policy's sequence is the result (``source`` names it), so a bound exists
    wherever some classical policy settles and is never slower than one. With ``refine``, that
    sequence then warm-starts the optimizer (:func:`refine_sequence`). The other parameters
    are those of the optimizer (:func:`_optimize`, below).
    """
    t_start = time.perf_counter()
    res = _optimize(params, x0, theta0, orbits, hold, hold_law, warm_law, tol, rate_tol,
                    step_deg, max_nfev, progress)
    x0 = np.asarray(x0, dtype=float).reshape(4)
    if abs(x0[0]) >= 0.5 * math.pi or abs(x0[2]) >= 0.5 * math.pi or orbits < 2:
        return res
    pol = policy_sequence(params, x0, theta0, orbits, laws, tol, rate_tol, step_deg)
    mine = res.replayed_damping_time_orbits if res.status == "solved" else None
    if pol is None or (mine is not None and mine <= pol[0]):
        return res
    t, name, a, metrics = pol
    was = (f"optimizer {res.status}: {res.message}" if mine is None
           else f"optimizer replayed {mine:.4f} orbits")
    out = OptimalResult(status="solved", message=f"the {name} sequence replayed open loop "
                        f"settles at {t:.4f} orbits ({was})", damping_time_orbits=t,
                        replayed_damping_time_orbits=t,
                        entry_step=int(round(t * samples_per_orbit(step_deg))),
                        deflections=a, hold=res.hold,
                        warm_damping_time_orbits=res.warm_damping_time_orbits, replay=metrics,
                        wall_s=time.perf_counter() - t_start, solves=res.solves, source=name)
    if refine:
        out = _refined(out, params, x0, theta0, orbits, tol, rate_tol, step_deg, max_nfev,
                       progress)
        out.wall_s = time.perf_counter() - t_start
    return out


def _refined(res: OptimalResult, params: LibrationParams, x0: Any, theta0: float, orbits: int,
             tol: float, rate_tol: float, step_deg: float, max_nfev: int = 200,
             progress: Any = None) -> OptimalResult:
    """``res`` (a policy's sequence) after :func:`refine_sequence`, marked ``refined``."""
    t_start = time.perf_counter()
    r = refine_sequence(params, x0, theta0, orbits, res.deflections, tol, rate_tol, step_deg,
                        min(max_nfev, REFINE_NFEV), progress)
    d = res.to_dict()
    d.update(refined=True, cached=False, deflections=res.deflections)
    out = OptimalResult(**d)
    out.wall_s = res.wall_s + time.perf_counter() - t_start
    t0 = res.replayed_damping_time_orbits
    if r is not None:
        out.solves += r[3]
        if t0 is None or r[0] < t0:
            out.damping_time_orbits = out.replayed_damping_time_orbits = r[0]
            out.deflections, out.replay = r[1], r[2]
            out.entry_step = int(round(r[0] * samples_per_orbit(step_deg)))
            out.message += f"; refined by the optimizer from it: {r[0]:.4f} orbits"
            out.source = f"{res.source}+optimizer"
            return out
    out.message += "; the optimizer warm-started from it found nothing faster"
    return out


def _optimize(params: LibrationParams, x0: Any, theta0: float = 0.0,
              orbits: int = D.EVAL_ORBITS, hold: str = "none", hold_law: PD | None = None,
              warm_law: PD | None = None, tol: float = TOL, rate_tol: float = RATE_TOL,
              step_deg: float = D.STEP_DEG, max_nfev: int = 200,
              progress: Any = None) -> OptimalResult:
    """The optimizer alone (see :func:`minimum_time` and the module docstring).

    :param params: satellite and orbit. :param x0: ``[ψ0, ψ0', φ0, φ0']`` [rad, rad/rad].
    :param theta0: initial true anomaly [rad]. :param orbits: evaluation horizon [orbits].
    :param hold: law after the sequence, ``"none"`` (zero deflection) or ``"pd"``
        (``hold_law``); it defines the reference motion for ``e > 0``.
    :param hold_law: the ``hold="pd"`` law; default :func:`default_law` (tuned PD).
    :param warm_law: PD law whose trajectory warm-starts the search and bounds it above;
        default :func:`default_law`; the laws of :data:`EXTRA_WARM` warm-start it too.
    :param tol: angle band [rad]. :param rate_tol: rate band [rad/rad] (the metric's).
    :param step_deg: control interval [deg of true anomaly]. :param max_nfev: iterations per
        least-squares solve. :param progress: called with a one-line status before each
        search step (``libration optimal``'s progress line), or None.
    """
    t_start = time.perf_counter()
    hold_law = default_law() if hold_law is None else hold_law
    warm_law = default_law() if warm_law is None else warm_law
    if hold not in HOLDS:
        raise ValueError(f"hold must be one of {HOLDS}, got {hold!r}")
    x0 = np.asarray(x0, dtype=float).reshape(4)
    if not np.all(np.isfinite(x0)):
        raise ValueError(f"x0 must be finite, got {x0}")
    n_orb = samples_per_orbit(step_deg)
    total = int(orbits) * n_orb
    tail = n_orb  # held in the band for one orbit, then on the reference

    def done(status: str, message: str, **kw: Any) -> OptimalResult:
        return OptimalResult(status=status, message=message, hold=hold,
                             wall_s=time.perf_counter() - t_start, **kw)

    if abs(x0[0]) >= 0.5 * math.pi or abs(x0[2]) >= 0.5 * math.pi:
        return done("tumbling_start", f"the initial state {x0.tolist()} has |psi| or |phi| >= "
                                      f"pi/2: the satellite has already tumbled")
    if orbits < 2:
        return done("horizon_too_short", f"orbits={orbits}: the metric needs at least 2 orbits "
                                         f"(one to settle in, the last one as reference)")
    band = np.array([tol, rate_tol, tol, rate_tol])
    note = ""
    try:
        ref = reference_orbit(params, theta0, hold, hold_law, step_deg)
    except ValueError as exc:  # no forced periodic libration: hold the PD limit cycle instead
        if hold != "none":
            raise
        hold = "pd"
        note = f" (held by the PD law: {exc})"
        try:
            ref = reference_orbit(params, theta0, hold, hold_law, step_deg)
        except ValueError as exc_pd:
            return done("no_reference", f"nothing to settle on: {exc}; and {exc_pd}")
    wth = theta0 + math.radians(step_deg) * np.arange(total + 1)
    tr = simulate(params, x0, float(orbits), controller=warm_law, theta0=theta0,
                  step_deg=step_deg)
    st = np.full((total + 1, 4), np.nan)
    st[:len(tr.theta)] = tr.states
    tq = np.full((total, 2), np.nan)
    tq[:len(tr.theta) - 1] = tr.torques
    warm_t = _finite_or_none(damping_metrics(wth, st, tq, params, tr.tumbled, tol,
                                             rate_tol).damping_time_orbits)
    starts = []  # (first sample of the band for good, deflections) per warm-start law
    pa = params.as_array()
    h = math.radians(step_deg)
    for law in (warm_law, *EXTRA_WARM):
        a_law = np.empty((total, 2))
        X = np.empty((total + 1, 4))
        _track(theta0, x0, pa, law.as_array(), ref, h, a_law, X)
        out = np.any(np.abs(X - ref[np.arange(total + 1) % n_orb]) > BAND_MARGIN * band, axis=1)
        bad = np.flatnonzero(out | ~np.all(np.isfinite(X), axis=1))
        entry = 0 if bad.size == 0 else int(bad[-1]) + 1
        starts.append((entry if entry <= total - tail else None, a_law))
    if hold == "pd" and warm_t is not None and not tr.tumbled:
        # the hold law's own trajectory settles on its limit cycle, the reference here
        tau = np.array([params.tau1_max, params.tau2_max])
        ratio = np.array([b_fe_ratio(t, pa) for t in wth[:-1]])[:, None]
        frac = np.clip(tq / np.where(tau * ratio > 0, tau * ratio, 1.0), -1.0, 1.0)
        a_hold = np.vectorize(lift_inverse)(frac, pa[P_LIFT])
        starts.insert(0, (min(round(warm_t * n_orb), total - tail), a_hold))
    guesses = [a for _, a in starts]

    prob = _Problem(params, x0, theta0, ref, band, step_deg, tail, max_nfev)
    prob.progress = progress
    s_max = total - tail
    best, s_hi = None, s_max
    for s_law, a_law in sorted((t for t in starts if t[0] is not None), key=lambda t: t[0]):
        best = prob.search(s_law, [a_law])
        if best is not None:
            s_hi = s_law
            break
    if best is None:
        best = prob.search(s_max, [*guesses, np.zeros((1, 2))])
    if best is None:
        a = prob.last
        X = prob.states(a)
        kw = {"warm_damping_time_orbits": warm_t, "solves": prob.solves, "deflections": a}
        if tr.tumbled and not np.all(np.abs(X[:, [0, 2]]) < 0.5 * math.pi - GUARD + 1e-3):
            return done("tumbling_start", "no deflection sequence found keeps |psi|, |phi| "
                                          "below pi/2 from this start", **kw)
        return done("horizon_too_short", f"no deflection sequence found settles within the "
                                         f"{orbits}-orbit horizon and stays settled for one "
                                         f"orbit", **kw)
    lo = -1
    while s_hi - lo > 1:  # bisection on the entry sample (feasibility is monotone in s)
        mid = (lo + s_hi) // 2
        found = prob.search(mid, [best, _compress(best, s_hi, mid, tail), *guesses])
        if found is None:
            lo = mid
        else:
            best, s_hi = found, mid
    th, st, tq, tumbled = replay(params, x0, theta0, best, orbits, hold, hold_law, step_deg)
    rm = damping_metrics(th, st, tq, params, tumbled, tol, rate_tol)
    t_opt = s_hi / n_orb
    t_rep = _finite_or_none(rm.damping_time_orbits)
    kw = {"damping_time_orbits": t_opt, "replayed_damping_time_orbits": t_rep, "entry_step": s_hi,
              "deflections": best, "warm_damping_time_orbits": warm_t, "replay": rm.to_dict(),
              "solves": prob.solves}
    if t_rep is None:
        return done("no_solution", f"the replayed optimal sequence did not settle{note}", **kw)
    return done("solved", f"settled at sample {s_hi} ({t_opt:.4f} orbits), replayed "
                          f"{t_rep:.4f} orbits{note}", **kw)


# --------------------------------------------------------------------------------------------
# Scenarios, cache and bounds
# --------------------------------------------------------------------------------------------

def default_law() -> PD:
    """The tuned PD law (``gym_libration/data/tuned_gains.json``, key ``pd``): the warm start
    and the ``hold="pd"`` law; :data:`DEFAULT_PD` when no tuned gains are shipped."""
    from .benchmark.policies import tuned_gains

    try:
        g = tuned_gains()["pd"]
        return PD(kp1=g["kp1"], kd1=g["kd1"], kp2=g["kp2"], kd2=g["kd2"])
    except (FileNotFoundError, KeyError, TypeError, ValueError):
        return DEFAULT_PD


def cache_dir() -> Path:
    """Directory of the cached solutions: ``$GYM_LIBRATION_CACHE/optimal`` when that variable is
    set, else ``$XDG_CACHE_HOME/gym_libration/optimal`` (``~/.cache/gym_libration/optimal``)."""
    root = os.environ.get("GYM_LIBRATION_CACHE")
    if root:
        return Path(root) / "optimal"
    xdg = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(xdg) / "gym_libration" / "optimal"


def scenario_key(scenario: Scenario, hold: str = "none", law: PD | None = None,
                 tol: float = TOL, rate_tol: float = RATE_TOL,
                 step_deg: float = D.STEP_DEG) -> str:
    """Cache key: SHA-256 (first 20 hex digits) of the scenario fields, the hold, the warm /
    hold law, the metric tolerances, the control interval and :data:`SOLVER_VERSION`."""
    law = default_law() if law is None else law
    doc = {"scenario": scenario.to_dict(), "hold": hold, "law": law.as_array().tolist(),
           "tol": tol, "rate_tol": rate_tol, "step_deg": step_deg, "version": SOLVER_VERSION}
    return hashlib.sha256(json.dumps(doc, sort_keys=True).encode()).hexdigest()[:20]


def solve_scenario(scenario: Scenario, hold: str = "best", law: PD | None = None,
                   cache: bool = True, directory: str | Path | None = None,
                   **kwargs: Any) -> OptimalResult:
    """:func:`minimum_time` for a scenario (its parameters, initial state, θ0 and horizon),
    read from / written to the cache (``directory``, default :func:`cache_dir`).

    :param hold: ``"none"`` or ``"pd"`` (see the module docstring), or ``"best"``: both
        (for ``e > 0``; each cached) and the one with the shorter replayed damping time, since
        the metric accepts any limit cycle.
    :param law: warm-start and hold PD law; default :func:`default_law`.
    :param cache: read and write the cache. :param kwargs: passed to :func:`minimum_time`
        (``refine=False``: a result that is a policy's sequence is not refined by the
        optimizer, :func:`refine_sequence`; a cached one that was not is refined on reading).
    """
    law = default_law() if law is None else law
    if hold == "best":
        first = solve_scenario(scenario, "none", law, cache, directory, **kwargs)
        if scenario.e == 0.0 or first.hold == "pd":
            return first  # one reference only (the equilibrium, or the PD limit cycle)
        # a policy's sequence is the same for both holds: refine it once, for the one kept
        try:
            other = solve_scenario(scenario, "pd", law, cache, directory,
                                   **{**kwargs, "refine": False})
        except ValueError:  # the PD holds no limit cycle here: the forced periodic one only
            return first
        t1, t2 = (math.inf if r.replayed_damping_time_orbits is None
                  else r.replayed_damping_time_orbits for r in (first, other))
        if t2 < t1 and other.source != "optimizer" and not other.refined \
                and kwargs.get("refine", True):
            other = solve_scenario(scenario, "pd", law, cache, directory, **kwargs)
            t2 = math.inf if other.replayed_damping_time_orbits is None \
                else other.replayed_damping_time_orbits
        return other if t2 < t1 else first
    refine = kwargs.pop("refine", True)
    key = scenario_key(scenario, hold, law, kwargs.get("tol", TOL),
                       kwargs.get("rate_tol", RATE_TOL), kwargs.get("step_deg", D.STEP_DEG))
    path = Path(directory if directory is not None else cache_dir()) / f"{key}.json"
    res = None
    if cache and path.is_file():
        try:
            d = json.loads(path.read_text())["result"]
            d["cached"] = True
            res = OptimalResult.from_dict(d)
        except (ValueError, KeyError, TypeError):
            pass  # unreadable entry: solve again and overwrite it
        if res is not None and not (refine and res.source != "optimizer" and not res.refined
                                    and res.status == "solved"):
            return res
    if res is not None:  # a cached policy's sequence, not yet refined by the optimizer
        res = _refined(res, scenario.params(), scenario.initial_state(), scenario.theta0,
                       scenario.orbits, kwargs.get("tol", TOL), kwargs.get("rate_tol", RATE_TOL),
                       kwargs.get("step_deg", D.STEP_DEG), kwargs.get("max_nfev", 200),
                       kwargs.get("progress"))
    else:
        res = minimum_time(scenario.params(), scenario.initial_state(), scenario.theta0,
                           scenario.orbits, hold=hold, hold_law=law, warm_law=law,
                           refine=refine, **kwargs)
    if cache:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(f".tmp{os.getpid()}")
        tmp.write_text(json.dumps({"key": key, "scenario": scenario.to_dict(), "hold": hold,
                                   "law": asdict(law), "result": res.to_dict()}))
        tmp.replace(path)
    return res


def cached_result(scenario: Scenario, hold: str = "best", law: PD | None = None,
                  directory: str | Path | None = None) -> OptimalResult | None:
    """The cached :class:`OptimalResult` of a scenario, ``None`` when not cached; for
    ``hold="best"`` the cached hold with the shorter replayed damping time."""
    law = default_law() if law is None else law
    if hold == "best":
        found = [cached_result(scenario, h, law, directory)
                 for h in (("none",) if scenario.e == 0.0 else HOLDS)]
        found = [r for r in found if r is not None]
        return min(found, key=_replayed_or_inf) if found else None
    path = (Path(directory if directory is not None else cache_dir())
            / f"{scenario_key(scenario, hold, law)}.json")
    try:
        d = json.loads(path.read_text())["result"]
        d["cached"] = True
        return OptimalResult.from_dict(d)
    except (OSError, ValueError, KeyError, TypeError):
        return None


def _replayed_or_inf(r: OptimalResult) -> float:
    return math.inf if r.replayed_damping_time_orbits is None else r.replayed_damping_time_orbits


def optimal_bounds(scenarios: Iterable[Scenario], hold: str = "best",
                   directory: str | Path | None = None, solve: bool = False
                   ) -> list[float | None]:
    """The bound (replayed minimum damping time [orbits]) of each scenario from the cache.

    ``None`` where the scenario is not cached (``solve=False``) or has no settled optimum
    (tumbling start, horizon too short, no reference). With ``solve=True`` missing entries
    are solved (and cached) first. ``hold="best"`` (default) takes the better of the two
    targets for ``e > 0`` (see :func:`solve_scenario`).
    """
    out: list[float | None] = []
    law = default_law()
    for sc in scenarios:
        r = (solve_scenario(sc, hold, law, directory=directory) if solve
             else cached_result(sc, hold, law, directory))
        out.append(r.replayed_damping_time_orbits if r is not None and r.status == "solved"
                   else None)
    return out


# --------------------------------------------------------------------------------------------
# The optimal sequences as a policy (``libration evaluate --policy optimal``)
# --------------------------------------------------------------------------------------------

class OptimalPolicy:
    """Open-loop minimum-time sequences replayed through the environment, as a policy for
    :func:`gym_libration.benchmark.evaluation.rollout` (SPEC ``optimal``).

    At an episode start each member is identified from its first observation: it is matched
    (to float32 precision) against the initial observations of the candidate scenarios
    (``scenarios``, the shipped suites and every scenario in the cache); a member matching none
    is rebuilt from its observation with the env defaults for the fields the observation does
    not carry (``n``, perigee altitude, horizon), after checking ``τ_max(θ0)/τ_max,p``. Its
    sequence comes from :func:`solve_scenario` (cached; a progress bar shows the solves). Each
    step returns the next deflection pair; after the sequence (or when the scenario has no
    solution) the hold law acts: zero deflection, or the tuned PD for ``hold="pd"``. The
    returned ``state`` is the per-member step counter (pass it back, as ``rollout`` does).
    Actions are float64 so that the env replays exactly the optimizer's sequence.
    """

    def __init__(self, scenarios: Iterable[Scenario] | None = None, hold: str = "best",
                 directory: str | Path | None = None, progress: bool = True) -> None:
        if hold not in SCENARIO_HOLDS:
            raise ValueError(f"hold must be one of {SCENARIO_HOLDS}, got {hold!r}")
        self.hold = hold
        self.directory = directory
        self.progress = progress
        self.law = default_law()
        self._explicit = list(scenarios or [])
        self._candidates: list[tuple[Scenario, np.ndarray]] | None = None
        self._seq: dict[int, np.ndarray] = {}
        self._hold: dict[int, str] = {}
        self.results: dict[int, OptimalResult] = {}

    def _candidate_list(self) -> list[tuple[Scenario, np.ndarray]]:
        if self._candidates is None:
            from .benchmark.scenarios import SUITES, load_scenarios, scenario_from_dict

            scs = list(self._explicit)
            for suite in SUITES:
                scs += load_scenarios(suite)
            d = Path(self.directory if self.directory is not None else cache_dir())
            for f in sorted(d.glob("*.json")) if d.is_dir() else []:
                try:
                    scs.append(scenario_from_dict(json.loads(f.read_text())["scenario"]))
                except (OSError, ValueError, KeyError, TypeError):
                    continue
            self._candidates = [(sc, _initial_observation(sc)) for sc in scs]
        return self._candidates

    def identify(self, obs_row: np.ndarray) -> Scenario:
        """The scenario whose initial observation is ``obs_row`` (see the class docstring)."""
        o = np.asarray(obs_row, dtype=np.float32)
        for sc, o0 in self._candidate_list():
            if np.allclose(o, o0, rtol=1e-6, atol=1e-7):
                return sc
        return _scenario_from_observation(o)

    def predict(self, observation: np.ndarray, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]:
        """Deflections (N, 2) (or (2,) for one observation) and the step counters."""
        from . import observation as ob
        from .benchmark.policies import PDController

        obs = np.asarray(observation, dtype=np.float64)
        single = obs.ndim == 1
        obs2 = np.atleast_2d(obs)
        n = obs2.shape[0]
        if obs2.shape[1] < ob.OBS_DIM:
            raise ValueError(f"observation must have {ob.OBS_DIM} columns, got {obs.shape}")
        counters = (np.zeros(n, dtype=np.int64) if state is None
                    else np.asarray(state, dtype=np.int64).copy())
        starts = (np.ones(n, dtype=bool) if episode_start is None and state is None
                  else np.zeros(n, dtype=bool) if episode_start is None
                  else np.broadcast_to(np.asarray(episode_start, dtype=bool), (n,)))
        todo = np.flatnonzero(starts)
        if todo.size:
            bar = None
            if self.progress and todo.size > 1:
                from tqdm import tqdm

                bar = tqdm(total=int(todo.size), desc="optimal", unit="scenario", leave=False)
            for i in todo:
                res = solve_scenario(self.identify(obs2[i]), self.hold, self.law,
                                     directory=self.directory, refine=False)
                self.results[int(i)] = res
                self._seq[int(i)] = (res.deflections if res.status == "solved"
                                     else np.zeros((0, 2)))
                self._hold[int(i)] = res.hold
                counters[i] = 0
                if bar is not None:
                    bar.update(1)
            if bar is not None:
                bar.close()
        act = np.zeros((n, 2))
        hold_pd = PDController(self.law.kp1, self.law.kd1, self.law.kp2, self.law.kd2)
        for i in range(n):
            seq = self._seq.get(i, np.zeros((0, 2)))
            k = int(counters[i])
            if k < seq.shape[0]:
                act[i] = seq[k]
            elif self._hold.get(i) == "pd":
                act[i] = hold_pd.predict(obs2[i])[0]
        counters += 1
        return (act[0] if single else act), counters

    def __repr__(self) -> str:
        return f"OptimalPolicy(hold={self.hold!r})"


def _initial_observation(sc: Scenario) -> np.ndarray:
    from .observation import OBS_DIM, observe
    from .reference import reference_grid_cached

    out = np.empty(OBS_DIM)
    ref, _ = reference_grid_cached(sc.params(), sc.theta0, D.STEP_DEG)
    prev = np.array([ref[0, 0], ref[0, 1], 0.0, 0.0])  # the env's buffer before one orbit
    observe(sc.theta0, sc.initial_state(), sc.params().as_array(), ref[0], prev, out)
    return out.astype(np.float32)


def _scenario_from_observation(o: np.ndarray) -> Scenario:
    """A scenario rebuilt from an initial observation (env defaults for ``n``, perigee
    altitude and horizon); ValueError when the observation contradicts those defaults."""
    from . import observation as ob

    o = np.asarray(o, dtype=np.float64)
    if abs(o[ob.TAU1_P] - o[ob.TAU2_P]) > 1e-6 * max(1.0, abs(o[ob.TAU1_P])):
        raise ValueError("optimal policy: unequal pitch and roll flap bounds cannot be rebuilt "
                         "as a scenario; pass the scenarios (optimal:scenarios=FILE)")
    theta0 = math.atan2(o[ob.SIN_TH], o[ob.COS_TH])
    params = LibrationParams(K=o[ob.K], e=o[ob.E], B_fp=o[ob.BFP], tau1_max=o[ob.TAU1_P],
                             tau2_max=o[ob.TAU2_P])
    pa = params.as_array()
    from .orbit import b_fe_ratio

    if abs(b_fe_ratio(theta0, pa) - o[ob.TAU_RATIO]) > 1e-5 * max(1.0, o[ob.TAU_RATIO]):
        raise ValueError("optimal policy: this observation comes from a scenario with a "
                         "non-default density exponent or perigee altitude; pass the "
                         "scenarios (optimal:scenarios=FILE)")
    psi0 = o[ob.DEV_PSI] + equilibrium_pitch(theta0, pa)
    return Scenario(name=f"observed-{hashlib.sha256(o.tobytes()).hexdigest()[:8]}",
                    K=float(o[ob.K]), e=float(o[ob.E]), B_fp=float(o[ob.BFP]),
                    tau_max=float(o[ob.TAU1_P]), theta0=theta0, psi0=float(psi0),
                    dpsi0=float(o[ob.DPSI]), phi0=float(o[ob.PHI]), dphi0=float(o[ob.DPHI]))


def policy_factory(arg: str) -> OptimalPolicy:
    """SPEC ``optimal[:hold=best|none|pd,scenarios=FILE|SUITE]`` (the ``optimal`` prefix of
    :func:`gym_libration.benchmark.policies.make_policy`, which imports this module on first use)."""
    from .benchmark.scenarios import load_scenarios

    kw: dict[str, str] = {}
    for item in filter(None, (s.strip() for s in arg.split(","))):
        key, eq, val = item.partition("=")
        if not eq or key.strip() not in ("hold", "scenarios"):
            raise ValueError(f"optimal: expected hold=best|none|pd and/or scenarios=FILE, "
                             f"got {item!r}")
        kw[key.strip()] = val.strip()
    scs = load_scenarios(kw["scenarios"]) if "scenarios" in kw else None
    return OptimalPolicy(scenarios=scs, hold=kw.get("hold", "best"))

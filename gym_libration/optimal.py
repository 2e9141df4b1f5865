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

Why compiled single shooting and not CasADi + IPOPT: the equations of motion exist once, in
the compiled :func:`gym_libration.dynamics.rhs`. A CasADi model would be a second, symbolic
copy, and a ``casadi.Callback`` around the propagator would still need the Jacobian from us.
With four states and two controls the Jacobian is cheap to build exactly for the discrete map:
the compiled :func:`_shoot` takes the project's :func:`gym_libration.integrators.rk4_step`
for each interval and its 4×6 step Jacobian by central differences of that same step; the
residual gradients are chained through the map (adjoint and forward sweeps, :func:`_adjoint`,
:func:`_forward`, :func:`_gram`), never forming the Jacobian. The local solver
:func:`_lm` is a projected Levenberg–Marquardt method, compiled as a whole: only the few
nonzero residual rows (the terminal offset and the samples outside the band) enter its small
dense minimum-norm system, deflections are kept in ``|a| ≤ 1`` by fixing those a step takes
past a bound, and it stops as soon as the iterate is feasible. No Python runs per iteration
(scipy's trust-region ``least_squares``, used before, spent ~90 % of a solve in its Python
loop and LSMR), and no casadi is needed.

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
SOLVER_VERSION = 4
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
#: Initial Levenberg–Marquardt damping of :func:`_lm`, relative to ``tr(J Jᵀ)/m`` [-].
LM_LAMBDA0 = 1e-3
#: Rounds of :func:`_lm`'s step in which the deflections it takes past a bound are fixed there.
LM_BOX_ROUNDS = 8
#: :func:`_lm` stalls when the merit is above ``LM_STALL_RATIO`` of its value
#: ``LM_STALL_TRIALS`` trial points before (an infeasible probe ends early), or ``λ`` passes
#: ``LM_LAMBDA_MAX``.
LM_STALL_TRIALS = 20
LM_STALL_RATIO = 0.9
LM_LAMBDA_MAX = 1e10
#: Trial points per local solve (:func:`_lm`) when refining a policy's sequence (full horizon).
REFINE_NFEV = 50
#: Further PD laws whose trajectories warm-start the local solver (several homotopy classes).
EXTRA_WARM = (DEFAULT_PD, PD(kp1=3.0, kd1=3.0, kp2=3.0, kd2=3.0))


# --------------------------------------------------------------------------------------------
# Compiled shooting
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
# Compiled local solver: projected Levenberg–Marquardt on the active residual rows
# --------------------------------------------------------------------------------------------

@njit(cache=True)
def _rows(X: np.ndarray, ref: np.ndarray, band: np.ndarray, s: int, margin: float,
          term_scale: float, guard: float, c: np.ndarray, gx: np.ndarray) -> float:
    """Feasibility residuals (all zero iff feasible) and their gradients in the state.

    ``c[0:4]``: terminal offset ``(x_N − r_N)/(band · term_scale)`` (R1). ``c[3 + k]`` for
    ``k = 1 … N``: the Euclidean norm of the hinge vector (R2) with components
    ``max(0, |x_k,i − r_k,i|/band_i − margin)`` for the four states when ``s ≤ k < N``, and
    ``max(0, (|ψ_k| − guard)/band_ψ)``, the same for ``φ`` (tumble guard). ``gx[j]`` (4,) is
    ``∂c_j/∂x_k`` of row ``j`` (zero where ``c_j = 0``). ``ref`` (N+1, 4) is the reference at
    the same samples. Returns the merit ``Σ c_j²``.
    """
    n = X.shape[0] - 1
    phi = 0.0
    for i in range(4):
        w = 1.0 / (band[i] * term_scale)
        c[i] = (X[n, i] - ref[n, i]) * w
        gx[i, :] = 0.0
        gx[i, i] = w
        phi += c[i] * c[i]
    for k in range(1, n + 1):
        j = 3 + k
        val = 0.0
        gx[j, :] = 0.0
        if s <= k < n:
            for i in range(4):
                d = (X[k, i] - ref[k, i]) / band[i]
                hng = abs(d) - margin
                if hng > 0.0:
                    val += hng * hng
                    gx[j, i] += hng * (1.0 if d > 0 else -1.0) / band[i]
        for i in (0, 2):
            hng = (abs(X[k, i]) - guard) / band[i]
            if hng > 0.0:
                val += hng * hng
                gx[j, i] += hng * (1.0 if X[k, i] > 0 else -1.0) / band[i]
        c[j] = math.sqrt(val)
        if val > 0.0:
            for i in range(4):
                gx[j, i] /= c[j]  # ∂‖h‖/∂x = Σ h_i ∂h_i/∂x / ‖h‖
        phi += val
    return phi


@njit(cache=True)
def _feasible(X: np.ndarray, ref: np.ndarray, band: np.ndarray, s: int, band_tol: float,
              term_tol: float, angle_max: float) -> bool:
    """Whether the states ``X`` (N+1, 4) meet every constraint for entry sample ``s``: finite,
    ``|x_N − r_N| ≤ term_tol · band``, ``|x_k − r_k| ≤ band_tol · band`` for ``s ≤ k < N`` and
    ``|ψ_k|, |φ_k| ≤ angle_max`` [rad] for ``k ≥ 1``."""
    n = X.shape[0] - 1
    for k in range(n + 1):
        for i in range(4):
            v = X[k, i]
            if not math.isfinite(v):
                return False
            dev = abs(v - ref[k, i]) / band[i]
            if (k == n and dev > term_tol) or (s <= k < n and dev > band_tol):
                return False
        if k >= 1 and (abs(X[k, 0]) > angle_max or abs(X[k, 2]) > angle_max):
            return False
    return True


@njit(cache=True)
def _chol_solve(G: np.ndarray, b: np.ndarray, m: int) -> bool:
    """Solve ``G[:m, :m] y = b[:m]`` in place (``y`` into ``b``) by Cholesky, ``G`` symmetric
    positive definite (its lower triangle is overwritten); False when a pivot is not positive."""
    for j in range(m):
        sjj = G[j, j]
        for k in range(j):
            sjj -= G[j, k] * G[j, k]
        if not sjj > 0.0:
            return False
        G[j, j] = math.sqrt(sjj)
        for i in range(j + 1, m):
            sij = G[i, j]
            for k in range(j):
                sij -= G[i, k] * G[j, k]
            G[i, j] = sij / G[j, j]
    for i in range(m):
        for k in range(i):
            b[i] -= G[i, k] * b[k]
        b[i] /= G[i, i]
    for i in range(m - 1, -1, -1):
        for k in range(i + 1, m):
            b[i] -= G[k, i] * b[k]
        b[i] /= G[i, i]
    return True


@njit(cache=True)
def _adjoint(A: np.ndarray, B: np.ndarray, gx: np.ndarray, rows: np.ndarray, kr: np.ndarray,
             m: int, y: np.ndarray, free: np.ndarray, out: np.ndarray) -> None:
    """``out = J_fᵀ y`` (2N,) without forming ``J``: one backward (adjoint) sweep of the
    discrete map, ``λ_k = A_kᵀ λ_{k+1} + Σ_{rows i at k} y_i ∂c_i/∂x_k``,
    ``out[2k:2k+2] = B_kᵀ λ_{k+1}`` on the ``free`` deflections (zero on the others).
    ``rows[:m]`` are the active rows (sorted by sample ``kr``)."""
    n = A.shape[0]
    lam = np.zeros(4)
    tmp = np.empty(4)
    i = m - 1
    for k in range(n, 0, -1):
        while i >= 0 and kr[i] == k:
            for r in range(4):
                lam[r] += y[i] * gx[rows[i], r]
            i -= 1
        for col in range(2):
            v = 2 * (k - 1) + col
            acc = 0.0
            if free[v]:
                for r in range(4):
                    acc += lam[r] * B[k - 1, r, col]
            out[v] = acc
        for col in range(4):
            tmp[col] = lam[0] * A[k - 1, 0, col] + lam[1] * A[k - 1, 1, col] \
                + lam[2] * A[k - 1, 2, col] + lam[3] * A[k - 1, 3, col]
        lam[:] = tmp


@njit(cache=True)
def _forward(A: np.ndarray, B: np.ndarray, gx: np.ndarray, rows: np.ndarray, kr: np.ndarray,
             m: int, dz: np.ndarray, out: np.ndarray) -> None:
    """``out = J dz`` (m,) by the linearised map ``δx_{k+1} = A_k δx_k + B_k δa_k``,
    ``out_i = ∂c_i/∂x_k · δx_k`` for row ``i`` at sample ``k = kr[i]``."""
    n = A.shape[0]
    dx = np.zeros(4)
    tmp = np.empty(4)
    i = 0
    for k in range(1, n + 1):
        for r in range(4):
            tmp[r] = A[k - 1, r, 0] * dx[0] + A[k - 1, r, 1] * dx[1] + A[k - 1, r, 2] * dx[2] \
                + A[k - 1, r, 3] * dx[3] + B[k - 1, r, 0] * dz[2 * k - 2] \
                + B[k - 1, r, 1] * dz[2 * k - 1]
        dx[:] = tmp
        while i < m and kr[i] == k:
            out[i] = gx[rows[i], 0] * dx[0] + gx[rows[i], 1] * dx[1] \
                + gx[rows[i], 2] * dx[2] + gx[rows[i], 3] * dx[3]
            i += 1


@njit(cache=True)
def _gram(A: np.ndarray, B: np.ndarray, gx: np.ndarray, rows: np.ndarray, kr: np.ndarray,
          m: int, free: np.ndarray, G: np.ndarray) -> None:
    """Lower triangle of ``G = J_f J_fᵀ`` (m, m) without forming ``J``.

    With ``S_k = ∂x_k/∂a`` on the free deflections, ``P_k = S_k S_kᵀ`` obeys
    ``P_{k+1} = A_k P_k A_kᵀ + B_k,f B_k,fᵀ`` and ``S_i S_qᵀ = Φ(i, q) P_q`` for ``i ≥ q``
    (``Φ`` the product of the ``A_k`` from sample ``q`` to ``i``), so
    ``G_iq = ∂c_i/∂x_i · Φ(i, q) P_q ∂c_q/∂x_qᵀ``: one forward sweep per row, O(m N).
    """
    n = A.shape[0]
    P = np.zeros((n + 1, 4, 4))
    AP = np.empty((4, 4))
    for k in range(n):
        for r in range(4):
            for c in range(4):
                AP[r, c] = A[k, r, 0] * P[k, 0, c] + A[k, r, 1] * P[k, 1, c] \
                    + A[k, r, 2] * P[k, 2, c] + A[k, r, 3] * P[k, 3, c]
        for r in range(4):
            for c in range(4):
                acc = AP[r, 0] * A[k, c, 0] + AP[r, 1] * A[k, c, 1] + AP[r, 2] * A[k, c, 2] \
                    + AP[r, 3] * A[k, c, 3]
                for col in range(2):
                    if free[2 * k + col]:
                        acc += B[k, r, col] * B[k, c, col]
                P[k + 1, r, c] = acc
    w = np.empty(4)
    tmp = np.empty(4)
    for q in range(m):
        k = kr[q]
        gq = gx[rows[q]]
        for r in range(4):
            w[r] = P[k, r, 0] * gq[0] + P[k, r, 1] * gq[1] + P[k, r, 2] * gq[2] \
                + P[k, r, 3] * gq[3]
        for i in range(q, m):
            while k < kr[i]:
                for r in range(4):
                    tmp[r] = A[k, r, 0] * w[0] + A[k, r, 1] * w[1] + A[k, r, 2] * w[2] \
                        + A[k, r, 3] * w[3]
                w[:] = tmp
                k += 1
            gi = gx[rows[i]]
            G[i, q] = gi[0] * w[0] + gi[1] * w[1] + gi[2] * w[2] + gi[3] * w[3]


@njit(cache=True)
def _lm_step(A: np.ndarray, B: np.ndarray, gx: np.ndarray, rows: np.ndarray, kr: np.ndarray,
             m: int, ca: np.ndarray, z: np.ndarray, lam: float, d: np.ndarray) -> float:
    """The box-projected minimum-norm step (LM1) of :func:`_lm` into ``d`` (2N,).

    ``rows[:m]`` are the active rows (sorted by their sample ``kr``), ``ca`` their residuals,
    ``z`` the deflections (2N,). The free deflections are those not on a bound the gradient
    ``Jᵀc`` pushes outward; a deflection the step takes past a bound is fixed on it (its
    move joins the right-hand side, ``c + J δ_fixed``) and the system is solved again, at most
    :data:`LM_BOX_ROUNDS` times. Returns the predicted merit decrease ``‖c‖² − ‖c + J δ‖²``
    (−1 when the factorisation failed).
    """
    nv = z.shape[0]
    free = np.ones(nv, np.bool_)
    g = np.empty(nv)
    _adjoint(A, B, gx, rows, kr, m, ca, free, g)
    for v in range(nv):
        free[v] = not ((z[v] <= -1.0 and g[v] > 0.0) or (z[v] >= 1.0 and g[v] < 0.0))
    G = np.empty((m, m))
    y = np.empty(m)
    lin = np.empty(m)
    df = np.empty(nv)
    d[:] = 0.0
    mu = -1.0
    for _ in range(LM_BOX_ROUNDS):
        _gram(A, B, gx, rows, kr, m, free, G)
        if mu < 0.0:
            mu = 0.0
            for i in range(m):
                mu += G[i, i]
            mu = max(mu / m, 1e-300)
        for i in range(m):
            G[i, i] += lam * mu
        _forward(A, B, gx, rows, kr, m, d, lin)  # the fixed deflections' moves
        for i in range(m):
            y[i] = ca[i] + lin[i]
        if not _chol_solve(G, y, m):
            return -1.0
        _adjoint(A, B, gx, rows, kr, m, y, free, df)
        hit = 0
        for v in range(nv):
            if free[v] and abs(z[v] - df[v]) > 1.0:
                d[v] = (1.0 if z[v] - df[v] > 0.0 else -1.0) - z[v]
                free[v] = False
                hit += 1
        if hit == 0:
            break
    for v in range(nv):
        if free[v]:
            d[v] = -df[v]
        d[v] = min(1.0, max(-1.0, z[v] + d[v])) - z[v]
    _forward(A, B, gx, rows, kr, m, d, lin)
    pred = 0.0
    for i in range(m):
        pred += ca[i] * ca[i] - (ca[i] + lin[i]) ** 2
    return pred


@njit(cache=True)
def _lm(theta0: float, x0: np.ndarray, p: np.ndarray, h: float, ref: np.ndarray,
        band: np.ndarray, s: int, margin: float, term_scale: float, guard: float,
        band_tol: float, term_tol: float, angle_max: float, a: np.ndarray, lam: float,
        max_iter: int, stop_on_accept: bool) -> tuple[int, int, float]:
    """Projected Levenberg–Marquardt on the residuals of :func:`_rows`, in place on ``a`` (N, 2).

    Only the ``m`` nonzero rows (the terminal ones and the violated samples, few) enter a
    step: with ``J`` (m, 2N) their Jacobian restricted to the free deflections (those not on
    a bound ``|a| = 1`` that the gradient ``Jᵀc`` pushes outward), the minimum-norm step (LM1)

        (J Jᵀ + λ μ I) y = c,   δ = −Jᵀ y,   μ = tr(J Jᵀ)/m

    (:func:`_lm_step`; ``J Jᵀ`` by :func:`_gram`, an m×m Cholesky factorisation), kept in
    the box ``[−1, 1]``; accepted when the merit ``Σ c²`` drops, with
    Nielsen's update of ``λ`` from the ratio ρ of actual to predicted (linearised) decrease.
    Stops when :func:`_feasible` holds (``band_tol < 0``: never), after ``max_iter`` trial
    points, on a stall (:data:`LM_STALL_TRIALS`, :data:`LM_STALL_RATIO`,
    :data:`LM_LAMBDA_MAX`), or,
    with ``stop_on_accept``, after each accepted step (for a feasibility test outside, e.g.
    a replay). Returns ``(status, trials, λ)``: 0 feasible, 1 step accepted
    (``stop_on_accept``), 2 ``max_iter`` reached, 3 stalled, 4 the start is not finite.
    """
    n = a.shape[0]
    nv = 2 * n
    X = np.empty((n + 1, 4))
    Xt = np.empty((n + 1, 4))
    A = np.empty((n, 4, 4))
    B = np.empty((n, 4, 2))
    c = np.empty(n + 4)
    gx = np.empty((n + 4, 4))
    ct = np.empty(n + 4)
    gxt = np.empty((n + 4, 4))
    rows = np.empty(n + 4, np.int64)
    kr = np.empty(n + 4, np.int64)
    ca = np.empty(n + 4)
    d = np.empty(nv)
    at = np.empty((n, 2))
    _shoot(theta0, x0, p, a, h, X, A, B, True, 1e-6)
    for k in range(n + 1):
        for i in range(4):
            if not math.isfinite(X[k, i]):
                return 4, 0, lam
    phi = _rows(X, ref, band, s, margin, term_scale, guard, c, gx)
    if band_tol >= 0.0 and _feasible(X, ref, band, s, band_tol, term_tol, angle_max):
        return 0, 0, lam
    stale = True  # the active rows are not those of ``a`` yet
    m = 0
    nu = 2.0
    trials = 0
    phi_ref, trials_ref = phi, 0
    rho = phi_t = 0.0
    while trials < max_iter:
        if stale:  # the active rows, sorted by sample (the terminal ones at N last)
            m = 0
            for j in range(4, n + 8):
                jj = j if j < n + 4 else j - n - 4
                if c[jj] != 0.0:
                    rows[m] = jj
                    kr[m] = jj - 3 if jj >= 4 else n
                    ca[m] = c[jj]
                    m += 1
            stale = False
        if m == 0:
            return 3, trials, lam
        pred = _lm_step(A, B, gx, rows, kr, m, ca, a.ravel(), lam, d)
        zt = at.ravel()
        zc = a.ravel()
        for v in range(nv):
            zt[v] = zc[v] + d[v]
        trials += 1
        ok = False
        if pred > 0.0:
            _shoot(theta0, x0, p, at, h, Xt, A, B, False, 1e-6)
            phi_t = _rows(Xt, ref, band, s, margin, term_scale, guard, ct, gxt)
            if math.isfinite(phi_t) and phi_t < phi:
                rho = (phi - phi_t) / pred
                ok = True
        if ok:
            a[:, :] = at
            X[:, :] = Xt
            c[:] = ct
            gx[:, :] = gxt
            phi = phi_t
            lam *= max(1.0 / 3.0, 1.0 - (2.0 * rho - 1.0) ** 3)
            nu = 2.0
            _shoot(theta0, x0, p, a, h, X, A, B, True, 1e-6)
            stale = True
            if band_tol >= 0.0 and _feasible(X, ref, band, s, band_tol, term_tol, angle_max):
                return 0, trials, lam
            if stop_on_accept:
                return 1, trials, lam
        else:
            lam *= nu
            nu *= 2.0
            if lam > LM_LAMBDA_MAX:
                return 3, trials, lam
        if trials - trials_ref >= LM_STALL_TRIALS:
            if phi > LM_STALL_RATIO * phi_ref:
                return 3, trials, lam
            phi_ref, trials_ref = phi, trials
    return 2, trials, lam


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
    :ivar wall_s: wall-clock time of the solve [s]. :ivar solves: local solves (:func:`_lm`) run.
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
        n = a.shape[0]
        return bool(_feasible(self.states(a), self.ref_at(n), self.band, s, BAND_MARGIN + 0.05,
                              TERMINAL_TOL, 0.5 * math.pi - GUARD + 1e-3))

    def solve(self, s: int, guess: np.ndarray) -> np.ndarray:
        """Projected Levenberg–Marquardt (:func:`_lm`) from ``guess`` for entry sample ``s``,
        at most ``max_nfev`` trial points; the sequence found."""
        n = s + self.tail if self.fixed_n is None else self.fixed_n
        a = np.zeros((n, 2))
        m = min(n, guess.shape[0])
        a[:m] = np.clip(guess[:m], -1.0, 1.0)
        args = (self.theta0, self.x0, self.pa, self.h, self.ref_at(n), self.band, s, self.margin,
                self.term_scale, 0.5 * math.pi - GUARD)
        self.solves += 1
        if self.check is None:  # the compiled feasibility test stops the solver
            _lm(*args, BAND_MARGIN + 0.05, TERMINAL_TOL, 0.5 * math.pi - GUARD + 1e-3, a,
                LM_LAMBDA0, self.max_nfev, False)
            return a
        used, lam = 0, LM_LAMBDA0  # a test outside (a replay): after each accepted step
        while used < self.max_nfev:
            status, trials, lam = _lm(*args, -1.0, 0.0, 0.0, a, lam, self.max_nfev - used, True)
            used += trials
            if status != 1 or self.check(a, s):
                break
        return a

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
    :param step_deg: control interval [deg of true anomaly]. :param max_nfev: trial points per
        local solve (:func:`_lm`). :param progress: called with a one-line status before each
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

"""Compiled shooting of the control grid and the compiled local solver (projected
Levenberg–Marquardt on the active residual rows) of the minimum-time problem
(:mod:`gym_libration.benchmark.optimal`).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ...control import law_deflection
from ...integrators import rk4_step
from ...orbit import b_fe_ratio
from ...params import P_LIFT, P_TAU1, P_TAU2

#: Rounds of :func:`lm_solve`'s step in which the deflections it takes past a bound are fixed there.
LM_BOX_ROUNDS = 8
#: :func:`lm_solve` stalls when the merit is above ``LM_STALL_RATIO`` of its value
#: ``LM_STALL_TRIALS`` trial points before (an infeasible probe ends early), or ``λ`` passes
#: ``LM_LAMBDA_MAX``.
LM_STALL_TRIALS = 20
LM_STALL_RATIO = 0.9
LM_LAMBDA_MAX = 1e10


@njit(cache=True)
def shoot(theta0: float, x0: np.ndarray, p: np.ndarray, a: np.ndarray, h: float,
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
def track_law(theta0: float, x0: np.ndarray, p: np.ndarray, c: np.ndarray, ref: np.ndarray,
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
def feasible_path(X: np.ndarray, ref: np.ndarray, band: np.ndarray, s: int, band_tol: float,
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
    """The box-projected minimum-norm step (LM1) of :func:`lm_solve` into ``d`` (2N,).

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
def lm_solve(theta0: float, x0: np.ndarray, p: np.ndarray, h: float, ref: np.ndarray,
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
    Stops when :func:`feasible_path` holds (``band_tol < 0``: never), after ``max_iter`` trial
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
    shoot(theta0, x0, p, a, h, X, A, B, True, 1e-6)
    for k in range(n + 1):
        for i in range(4):
            if not math.isfinite(X[k, i]):
                return 4, 0, lam
    phi = _rows(X, ref, band, s, margin, term_scale, guard, c, gx)
    if band_tol >= 0.0 and feasible_path(X, ref, band, s, band_tol, term_tol, angle_max):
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
            shoot(theta0, x0, p, at, h, Xt, A, B, False, 1e-6)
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
            shoot(theta0, x0, p, a, h, X, A, B, True, 1e-6)
            stale = True
            if band_tol >= 0.0 and feasible_path(X, ref, band, s, band_tol, term_tol, angle_max):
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

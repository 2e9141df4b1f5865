"""Linear analysis about the equilibrium and gain selection (the companion paper's
"Local Modifications of Damped Linear Systems").

In a circular orbit (``e = 0``) the equilibrium ``(ψ_e, 0, 0, 0)`` is constant (Eq. 23 with
``B_fE = B_f``). Linearised, the librations are ``M x'' + C x' + K x = 0`` with
``x = (ψ − ψ_e, φ)``; the flap controller, unsaturated, adds *local* modifications: the
velocity-proportional law (Eq. 24) is a damper ``ΔC = diag(μ1, μ2)``, the PD law also a
spring ``ΔK = diag(kp1, kp2)``.

The matrices are not written by hand: :func:`linearize` differentiates the compiled
closed-loop vector field (``dynamics.derivatives`` with ``control.law_deflection``) by central
differences.

Eigenvalues of the modified system by the method of local modifications
(:func:`modified_eigen`): with the original system in the 2n-dimensional form of the
companion paper's Eq. 1, ``(λA + B) y = 0``, ``A = [[0, M], [M, C]]``,
``B = [[−M, 0], [0, K]]``, ``y = (λx, x)``, and its eigen-solution ``(λ_j, y_j, w_j)``
normalised ``w_j^T A y_j = 1``, a modification ``E D(μ) E^T`` (``D(μ) = μ ΔC_S + ΔK_S`` on the
``r`` modified coordinates ``S``) has the *modified characteristic equation*

    F(μ) = det[I_r + D(μ) G(μ)] = 0,     G(μ) = Σ_j (E^T y_j)(w_j^T E)/(μ − λ_j),

an ``r × r`` determinant built from the original eigen-solution only. Its roots are found by
Newton–Raphson on ``P(μ) = F(μ) Π_j (μ − λ_j)`` (Maehly deflation of the roots already found),
each started from an original eigenvalue. The eigenvector follows from the null vector ``q``
of ``I + D G``: ``y = −Σ_j y_j (w_j^T E q)/(μ − λ_j)``. The original eigenvalues must be
distinct (the Jordan-form case of the companion paper is not implemented).
:func:`direct_eigenvalues` solves the same problem with ``scipy.linalg.eig``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.linalg
from scipy.optimize import minimize_scalar

from ..control import PD, ControlLaw, NoControl, Proportional, law_deflection
from ..dynamics import derivatives, equilibrium_pitch
from ..orbit import lift
from ..params import P_LIFT, P_TAU1, P_TAU2, LibrationParams

#: Central-difference step of the linearisation [rad, rad/rad].
FD_STEP = 1e-6


@dataclass(frozen=True)
class LinearModel:
    """``M x'' + C x' + K x = 0`` about the equilibrium, ``x = (ψ − ψ_e, φ)``.

    :ivar M: mass matrix (2 × 2) [-]. :ivar C: damping (2 × 2) [-]. :ivar K: stiffness
        (2 × 2) [-]. :ivar psi_e: equilibrium pitch [rad].
    """

    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    psi_e: float


def _closed_loop(x: np.ndarray, p: np.ndarray, c: np.ndarray, psi_e: float) -> np.ndarray:
    """Closed-loop state derivative at ``θ = 0`` (circular orbit: any θ)."""
    a1, a2 = law_deflection(c, x[0] - psi_e, x[1], x[2], x[3], p[P_TAU1], p[P_TAU2], p[P_LIFT])
    u1 = p[P_TAU1] * lift(a1, p[P_LIFT])
    u2 = p[P_TAU2] * lift(a2, p[P_LIFT])
    return np.array(derivatives(0.0, x[0], x[1], x[2], x[3], p, u1, u2))


def linearize(params: LibrationParams, law: ControlLaw | None = None) -> LinearModel:
    """Linearisation about the equilibrium of a circular orbit, with the law unsaturated.

    :param params: parameters with ``e = 0``; the flap bounds only set where the law would
        saturate (the perturbations of the differences stay far inside).
    :param law: ``None``/:class:`NoControl`, :class:`Proportional` or :class:`PD`.
    :raises ValueError: for ``e ≠ 0`` (the equilibrium moves) or another law.
    """
    if params.e != 0.0:
        raise ValueError(f"e={params.e!r}: the linearisation needs a circular orbit (e = 0)")
    law = NoControl() if law is None else law
    if not isinstance(law, (NoControl, Proportional, PD)):
        raise ValueError(f"law must be NoControl, Proportional or PD, got {law!r}")  # noqa: TRY004
    p = params.as_array()
    c = law.as_array()
    psi_e = equilibrium_pitch(0.0, p)
    x_e = np.array([psi_e, 0.0, 0.0, 0.0])
    J = np.empty((4, 4))
    for j in range(4):
        d = np.zeros(4)
        d[j] = FD_STEP
        J[:, j] = (_closed_loop(x_e + d, p, c, psi_e) - _closed_loop(x_e - d, p, c, psi_e)) / (
            2 * FD_STEP)
    acc, pos, vel = [1, 3], [0, 2], [1, 3]
    return LinearModel(M=np.eye(2), C=-J[np.ix_(acc, vel)], K=-J[np.ix_(acc, pos)],
                       psi_e=float(psi_e))


def law_modification(law: ControlLaw) -> tuple[np.ndarray, np.ndarray]:
    """``(ΔC, ΔK)`` of an unsaturated law (2 × 2 each): ``μ`` or ``kd`` dampers, ``kp`` springs."""
    if isinstance(law, Proportional):
        return np.diag([law.mu1, law.mu2]), np.zeros((2, 2))
    if isinstance(law, PD):
        return np.diag([law.kd1, law.kd2]), np.diag([law.kp1, law.kp2])
    if isinstance(law, NoControl):
        return np.zeros((2, 2)), np.zeros((2, 2))
    raise ValueError(f"law must be NoControl, Proportional or PD, got {law!r}")


def _pencil(M: np.ndarray, C: np.ndarray, K: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(A, B)`` of the companion paper's Eq. 1."""
    n = M.shape[0]
    Z = np.zeros((n, n))
    return np.block([[Z, M], [M, C]]), np.block([[-M, Z], [Z, K]])


def _sorted(eig: np.ndarray) -> np.ndarray:
    """Eigenvalues sorted by real part (rounded, so conjugate pairs order alike), then imag."""
    eig = np.asarray(eig, dtype=complex)
    return eig[np.lexsort((eig.imag, np.round(eig.real, 6)))]


def direct_eigenvalues(M: np.ndarray, C: np.ndarray, K: np.ndarray) -> np.ndarray:
    """Eigenvalues of ``M x'' + C x' + K x = 0`` by ``scipy.linalg.eig`` of the first-order
    state matrix, sorted [per rad of true anomaly]."""
    n = M.shape[0]
    Minv = np.linalg.inv(M)
    S = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ K, -Minv @ C]])
    return _sorted(scipy.linalg.eig(S, right=False))


@dataclass(frozen=True)
class ModifiedEigen:
    """Result of :func:`modified_eigen`.

    :ivar eigenvalues: the 2n modified eigenvalues, sorted. :ivar eigenvectors: the
        position parts ``x`` (n × 2n), unit norm. :ivar iterations: Newton iterations per root.
    """

    eigenvalues: np.ndarray
    eigenvectors: np.ndarray
    iterations: np.ndarray


def modified_eigen(M: np.ndarray, C: np.ndarray, K: np.ndarray, dC: np.ndarray,
                   dK: np.ndarray, tol: float = 1e-13, max_iter: int = 100) -> ModifiedEigen:
    """Eigen-solution of ``M x'' + (C + ΔC) x' + (K + ΔK) x = 0`` from that of the original
    system by the modified characteristic equation and Newton–Raphson (module docstring).

    :param M: original mass (n × n). :param C: original damping. :param K: original stiffness.
    :param dC: damping modification (n × n), non-zero only on the modified coordinates.
    :param dK: stiffness modification (n × n).
    :raises ValueError: when the original eigenvalues are not distinct, or Newton fails.
    """
    M, C, K, dC, dK = (np.asarray(m, dtype=float) for m in (M, C, K, dC, dK))
    n = M.shape[0]
    A, B = _pencil(M, C, K)
    lam, W, Y = scipy.linalg.eig(-B, A, left=True, right=True)
    if np.min(np.abs(lam[:, None] - lam[None, :]) + np.eye(2 * n) * 1e300) < 1e-9 * (
            1 + np.max(np.abs(lam))):
        raise ValueError("the original eigenvalues are repeated: the Jordan-form case is not "
                         "implemented")
    W = W / np.sum(W.conj() * (A @ Y), axis=0).conj()[None, :]  # w_j^H A y_j = 1
    Wt = W.conj().T
    S = np.flatnonzero(np.any(dC != 0, axis=0) | np.any(dC != 0, axis=1)
                       | np.any(dK != 0, axis=0) | np.any(dK != 0, axis=1))
    if S.size == 0:
        order = np.lexsort((lam.imag, np.round(lam.real, 6)))
        X = Y[n:, order]
        return ModifiedEigen(lam[order], X / np.linalg.norm(X, axis=0), np.zeros(2 * n, int))
    rows = n + S
    # Modes the modification cannot see (E^T y_j = 0 or w_j^T E = 0) keep their eigenvalue.
    coupling = np.linalg.norm(Y[rows, :], axis=0) * np.linalg.norm(Wt[:, rows], axis=1)
    seen = coupling > 1e-12 * max(1.0, float(coupling.max()))
    kept = lam[~seen]
    lam_s = lam[seen]
    EY = Y[rows][:, seen]      # E^T y_j, (r, m)
    WE = Wt[seen][:, rows]     # w_j^T E, (m, r)
    dCs, dKs = dC[np.ix_(S, S)], dK[np.ix_(S, S)]
    r = S.size

    def G(mu: complex, power: int = 1) -> np.ndarray:
        return (EY / (mu - lam_s) ** power) @ WE

    def log_derivative(mu: complex) -> tuple[complex, np.ndarray]:
        """``P'/P`` at ``mu`` and the matrix ``I + D G``."""
        g = G(mu)
        D = mu * dCs + dKs
        T = np.eye(r) + D @ g
        dT = dCs @ g - D @ G(mu, 2)
        try:
            return np.trace(np.linalg.solve(T, dT)) + np.sum(1.0 / (mu - lam_s)), T
        except np.linalg.LinAlgError:  # T singular: mu is a root
            return complex(np.inf), T

    roots: list[complex] = []
    iters: list[int] = []
    scale = 1.0 + float(np.max(np.abs(lam)))
    for lj in lam_s:
        mu = lj + 1e-3 * scale * (1 + 1j)
        for k in range(max_iter):  # noqa: B007 (k counts the iterations, read below)
            L, _ = log_derivative(mu)
            L -= sum(1.0 / (mu - rk) for rk in roots)
            step = 1.0 / L
            mu = mu - step
            if abs(step) < tol * (1 + abs(mu)):
                break
        else:
            # A (nearly) repeated root converges linearly and only to ~√eps: accept it there.
            if not abs(step) < 1e-6 * (1 + abs(mu)):
                raise ValueError(f"Newton-Raphson did not converge from the eigenvalue {lj}")
        roots.append(complex(mu))
        iters.append(k + 1)
    vecs = []
    for mu in roots:
        _, T = log_derivative(mu)
        q = np.linalg.svd(T)[2].conj()[-1]
        x = -(Y[n:, seen] / (mu - lam_s)) @ (WE @ q)
        vecs.append(x / np.linalg.norm(x))
    for lj in kept:
        x = Y[n:, np.flatnonzero(lam == lj)[0]]
        vecs.append(x / np.linalg.norm(x))
    roots += list(kept)
    iters += [0] * kept.size
    mus = np.array(roots)
    order = np.lexsort((mus.imag, np.round(mus.real, 6)))
    return ModifiedEigen(mus[order], np.array(vecs).T[:, order], np.array(iters)[order])


def closed_loop_eigenvalues(params: LibrationParams, law: ControlLaw,
                            method: str = "modification") -> np.ndarray:
    """Closed-loop eigenvalues about the equilibrium [per rad of true anomaly], by the
    local-modification method (``"modification"``) or directly (``"direct"``)."""
    open_ = linearize(params)
    dC, dK = law_modification(law)
    if method == "modification":
        return modified_eigen(open_.M, open_.C, open_.K, dC, dK).eigenvalues
    if method == "direct":
        return direct_eigenvalues(open_.M, open_.C + dC, open_.K + dK)
    raise ValueError(f"method must be 'modification' or 'direct', got {method!r}")


def axis_decay_rate(params: LibrationParams, law: ControlLaw, axis: int) -> float:
    """Decay rate of one axis (0 pitch, 1 roll): ``−max Re λ`` of its modes [per rad].

    Modes are assigned to the axis by the largest component of their eigenvector (the
    linear system is uncoupled at ``e = 0``, so each mode belongs to one axis).
    """
    open_ = linearize(params)
    dC, dK = law_modification(law)
    me = modified_eigen(open_.M, open_.C, open_.K, dC, dK)
    own = np.argmax(np.abs(me.eigenvectors), axis=0) == axis
    return float(-np.max(me.eigenvalues[own].real))


def best_damping_gains(params: LibrationParams, mu_max: float = 20.0) -> dict[str, Any]:
    """Velocity gains ``μ1, μ2`` (Eq. 24, unsaturated) that maximise each axis' decay rate.

    Each axis is a damped oscillator ``x'' + μ x' + k x = 0`` whose slowest root is fastest
    at critical damping, ``μ* = 2√k`` with decay rate ``√k``; the optimum is found here
    numerically with the local-modification eigenvalues and reported with ``2√k``.

    :returns: ``{"mu1", "mu2", "decay_rate_pitch", "decay_rate_roll", "mu1_critical",
        "mu2_critical", "time_constant_orbits_pitch", "time_constant_orbits_roll"}``.
    """
    open_ = linearize(params)
    out: dict[str, Any] = {}
    for axis, name in ((0, "pitch"), (1, "roll")):
        def neg_rate(mu: float, axis: int = axis) -> float:
            law = Proportional(mu, 0.0) if axis == 0 else Proportional(0.0, mu)
            return -axis_decay_rate(params, law, axis)

        res = minimize_scalar(neg_rate, bounds=(0.0, mu_max), method="bounded",
                              options={"xatol": 1e-6})
        k = open_.K[axis, axis]
        out[f"mu{axis + 1}"] = float(res.x)
        out[f"decay_rate_{name}"] = float(-res.fun)
        out[f"mu{axis + 1}_critical"] = 2 * math.sqrt(k)
        out[f"time_constant_orbits_{name}"] = 1.0 / (2 * math.pi * -res.fun)
    return out


def damping_time_scan(params: LibrationParams, mu_values: Sequence[float],
                      x0: Sequence[float], orbits: float = 6.0, step_deg: float = 3.0
                      ) -> dict[str, Any]:
    """Nonlinear check of the gains: the damping time [orbits]
    (:func:`gym_libration.metrics.damping_time`) of the saturated law ``Proportional(μ, μ)``
    for each ``μ`` (one compiled propagation each), from ``x0``; and the ``μ`` it prefers."""
    from ..metrics import damping_time
    from ..propagate import simulate

    mus = [float(m) for m in mu_values]
    times = []
    for mu in mus:
        tr = simulate(params, np.asarray(x0, dtype=float), orbits,
                      controller=Proportional(mu, mu), step_deg=step_deg)
        times.append(damping_time(tr.theta, tr.states, params, tumbled=tr.tumbled))
    best = int(np.argmin(times))
    return {"mu": mus, "damping_time_orbits": times, "preferred_mu": mus[best],
            "preferred_damping_time": times[best]}

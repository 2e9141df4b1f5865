"""Periodic librations forced by the orbit's eccentricity, their Floquet stability and
continuation in ``e`` (the dots of Fig. 3).

Without atmosphere the planar equation (Eq. 5a with ``φ = 0``)::

    ψ''(1 + e cθ) − 2e sθ(ψ' + 1) + 3K sψ cψ = 0

is invariant under ``(θ, ψ) → (−θ, −ψ)``. An *odd* solution (``ψ(0) = 0``) with
``ψ(π) = 0`` is then 2π-periodic, so the periodic libration is found by shooting on the one
unknown ``ψ0' = ψ'(0)`` over half an orbit. With an atmosphere (``B_fp > 0``) the symmetry
is lost and the shooting solves ``x(2π) = x(0)`` for both ``(ψ0, ψ0')``.

Stability: the Floquet multipliers are the eigenvalues of the monodromy matrix, the
derivative of the one-orbit map of the full state ``(ψ, ψ', φ, φ')`` about the periodic
orbit, by central differences. About a planar orbit it is block diagonal: a pitch pair
(planar stability, the classical criterion and the one ``stable`` reports) and a roll pair
(``stable_3d`` asks both). Without damping each pair has product 1, so the orbit is
(linearly) stable when the pair lies on the unit circle. At ``e = 0`` the solution is
``ψ ≡ 0`` and the multipliers are ``exp(±2πi n1)`` (pitch) and ``exp(±2πi n2)`` (roll) with
``n1 = √(3K)``, ``n2 = √(1+3K)`` (Eq. 8). For ``K = 1``, ``n2 = 2`` sits on a parametric
resonance of the roll, so the roll pair leaves the unit circle (slowly) for every ``e > 0``.

Every trajectory comes from the compiled propagator (:func:`gym_libration.simulate`, RK4,
fine step); nothing here re-implements the equations of motion.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..checks import check_number
from ..params import LibrationParams
from ..propagate import simulate
from ..reference import samples_per_orbit

#: Internal integration step [deg] (the solution is periodic for this discretisation).
STEP_DEG = 0.5
#: Newton tolerance on the shooting residual [rad, rad/rad].
NEWTON_TOL = 1e-11
#: Finite-difference step of the Jacobian and the monodromy matrix [rad, rad/rad].
FD_STEP = 1e-6
#: A multiplier counts as on the unit circle within this tolerance [-].
UNIT_TOL = 1e-5


@dataclass(frozen=True)
class PeriodicSolution:
    """A 2π-periodic libration.

    :ivar params: the parameters (``e`` the eccentricity).
    :ivar psi0: ``ψ(0)`` at perigee [rad] (0 for the odd solution).
    :ivar dpsi0: ``ψ'(0)`` at perigee [rad/rad].
    :ivar max_abs_psi: ``max |ψ|`` over the orbit [rad].
    :ivar floquet_multipliers: eigenvalues of the monodromy matrix (4,), complex [-]: the
        pitch pair, then the roll pair.
    :ivar stable: the pitch (planar) pair on or inside the unit circle (within ``UNIT_TOL``).
    :ivar stable_3d: all four multipliers are.
    :ivar residual: ``|x(2π) − x(0)|_∞`` of the converged orbit [rad, rad/rad].
    """

    params: LibrationParams
    psi0: float
    dpsi0: float
    max_abs_psi: float
    floquet_multipliers: np.ndarray
    stable: bool
    stable_3d: bool
    residual: float

    @property
    def e(self) -> float:
        """Eccentricity [-]."""
        return self.params.e

    def to_dict(self) -> dict[str, Any]:
        """The ``libration periodic --json`` record (multipliers as ``[re, im]`` pairs)."""
        return {"e": self.e, "psi0": self.psi0, "dpsi0": self.dpsi0,
                "max_abs_psi_deg": math.degrees(self.max_abs_psi),
                "floquet_multipliers": [[float(z.real), float(z.imag)]
                                        for z in self.floquet_multipliers],
                "stable": self.stable, "stable_3d": self.stable_3d, "residual": self.residual}


def _final_states(params: LibrationParams, X0: np.ndarray, orbits: float,
                  step_deg: float) -> tuple[np.ndarray, np.ndarray]:
    """End states of a batch and whether each member tumbled (one compiled call)."""
    tr = simulate(params, X0, orbits, step_deg=step_deg, store_history=False)
    return tr.final_state, np.asarray(tr.tumbled, dtype=bool)


def _symmetric(params: LibrationParams) -> bool:
    return params.B_fp == 0.0


def _solve(params: LibrationParams, guess: np.ndarray, step_deg: float,
           max_iter: int = 40) -> np.ndarray | None:
    """Newton shooting for the planar initial state ``(ψ0, ψ0')``; ``None`` if it fails."""
    x = np.array(guess, dtype=float)
    if _symmetric(params):
        x[0] = 0.0
        for _ in range(max_iter):
            v = x[1]
            X0 = np.zeros((3, 4))
            X0[:, 1] = [v, v + FD_STEP, v - FD_STEP]
            xf, tumbled = _final_states(params, X0, 0.5, step_deg)
            if tumbled.any():
                return None
            g = xf[0, 0]  # ψ(π) must vanish
            dg = (xf[1, 0] - xf[2, 0]) / (2 * FD_STEP)
            if abs(g) < NEWTON_TOL:
                return x
            if dg == 0.0 or not math.isfinite(dg):
                return None
            x[1] = v - g / dg
            if abs(x[1]) > 5.0:
                return None
        return None
    for _ in range(max_iter):
        X0 = np.zeros((5, 4))
        X0[:, :2] = x
        X0[1, 0] += FD_STEP
        X0[2, 0] -= FD_STEP
        X0[3, 1] += FD_STEP
        X0[4, 1] -= FD_STEP
        xf, tumbled = _final_states(params, X0, 1.0, step_deg)
        if tumbled.any():
            return None
        F = xf[0, :2] - x
        if np.max(np.abs(F)) < NEWTON_TOL:
            return x
        J = np.column_stack([(xf[1, :2] - xf[2, :2]), (xf[3, :2] - xf[4, :2])]) / (2 * FD_STEP)
        J -= np.eye(2)
        try:
            x = x - np.linalg.solve(J, F)
        except np.linalg.LinAlgError:
            return None
        if not np.all(np.isfinite(x)) or abs(x[0]) > 1.5 or abs(x[1]) > 5.0:
            return None
    return None


def monodromy(params: LibrationParams, x0: Sequence[float], step_deg: float = STEP_DEG
              ) -> np.ndarray:
    """Monodromy matrix (4 × 4): derivative of the one-orbit map at ``x0`` by central
    differences (one batched propagation of 8 members) [-]."""
    base = np.asarray(x0, dtype=float)
    X0 = np.tile(base, (8, 1))
    for j in range(4):
        X0[2 * j, j] += FD_STEP
        X0[2 * j + 1, j] -= FD_STEP
    xf, tumbled = _final_states(params, X0, 1.0, step_deg)
    if tumbled.any():
        raise ValueError("the orbit tumbles within one orbit: no monodromy matrix")
    return np.column_stack([(xf[2 * j] - xf[2 * j + 1]) / (2 * FD_STEP) for j in range(4)])


def periodic_solution(params: LibrationParams, guess: Sequence[float] | None = None,
                      step_deg: float = STEP_DEG) -> PeriodicSolution | None:
    """The 2π-periodic planar libration near ``guess = (ψ0, ψ0')`` at perigee.

    :param params: parameters (odd solution by one-unknown shooting when ``B_fp = 0``).
    :param guess: starting ``(ψ0, ψ0')`` [rad, rad/rad]; default the linear forced solution
        of Eq. 8, ``ψ = 2e sθ/(n1² − 1)``, i.e. ``(0, 2e/(3K − 1))`` (0 at resonance).
    :param step_deg: integration step [deg].
    :returns: the solution, or ``None`` when Newton does not converge (no nearby solution,
        or it tumbles).
    """
    if guess is None:
        d = 3 * params.K - 1
        guess = (0.0, 2 * params.e / d if abs(d) > 1e-3 else 0.0)
    x = _solve(params, np.asarray(guess, dtype=float), step_deg)
    if x is None:
        return None
    x0 = np.array([x[0], x[1], 0.0, 0.0])
    tr = simulate(params, x0, 1.0, step_deg=step_deg)
    if tr.tumbled:
        return None
    M = monodromy(params, x0, step_deg)
    pitch = np.sort_complex(np.linalg.eigvals(M[:2, :2]))
    roll = np.sort_complex(np.linalg.eigvals(M[2:, 2:]))
    return PeriodicSolution(
        params=params, psi0=float(x[0]), dpsi0=float(x[1]),
        max_abs_psi=float(np.max(np.abs(tr.states[:, 0]))),
        floquet_multipliers=np.concatenate([pitch, roll]),
        stable=bool(np.all(np.abs(pitch) <= 1 + UNIT_TOL)),
        stable_3d=bool(np.all(np.abs(np.concatenate([pitch, roll])) <= 1 + UNIT_TOL)),
        residual=float(np.max(np.abs(tr.states[-1] - tr.states[0]))))


def continue_in_e(params: LibrationParams, e_values: Sequence[float], de_max: float = 0.005,
                  step_deg: float = STEP_DEG) -> list[PeriodicSolution | None]:
    """Follow the periodic libration from the trivial one at ``e = 0`` to each of
    ``e_values`` (ascending), with steps of at most ``de_max`` and a linear predictor.

    Returns one entry per requested ``e``: the solution, or ``None`` once the branch has
    ended (Newton fails: a fold, or the libration reaches ``|ψ| = π/2``).
    """
    targets = [float(e) for e in e_values]
    if any(not (0.0 <= e < 1.0) for e in targets):
        raise ValueError(f"e values must lie in [0, 1), got {targets}")
    if targets != sorted(targets):
        raise ValueError("e values must be ascending")
    check_number("de_max", de_max, 0.0, 0.1, lo_open=True)
    out: list[PeriodicSolution | None] = []
    prev: list[tuple[float, np.ndarray]] = [(0.0, np.zeros(2))]
    e_now = 0.0
    alive = True
    for target in targets:
        while alive:
            e_next = min(target, e_now + de_max) if target > e_now else e_now
            if len(prev) >= 2 and prev[-1][0] > prev[-2][0]:
                (e1, x1), (e2, x2) = prev[-2], prev[-1]
                guess = x2 + (x2 - x1) * (e_next - e2) / (e2 - e1)
            else:
                guess = prev[-1][1]
            x = _solve(params.replace(e=e_next), guess, step_deg)
            if x is None:
                alive = False
                break
            if e_next > prev[-1][0]:
                prev.append((e_next, x))
            e_now = e_next
            if e_now >= target:
                break
        out.append(periodic_solution(params.replace(e=target), prev[-1][1], step_deg)
                   if alive else None)
    return out


def max_stable_eccentricity(params: LibrationParams, e_max: float = 0.5, de: float = 0.005,
                            bisections: int = 6, step_deg: float = STEP_DEG,
                            criterion: str = "planar") -> dict[str, Any]:
    """Largest ``e`` with a stable periodic libration on the branch born at ``e = 0``.

    ``criterion="planar"`` asks the pitch multipliers (``stable``), ``"3d"`` all four
    (``stable_3d``). Scans ``e = 0, de, 2de, …`` along the continued branch until it ends (or ``e_max``), then
    refines the last stable→unstable change by bisection in ``e``.

    :returns: ``{"max_stable_e", "first_unstable_e", "branch_end_e", "scan": [...]}`` —
        ``first_unstable_e`` is where stability is first lost (``None`` if never on the
        scan), ``branch_end_e`` the last ``e`` where the branch was found.
    """
    if criterion not in ("planar", "3d"):
        raise ValueError(f"criterion must be 'planar' or '3d', got {criterion!r}")
    attr = "stable" if criterion == "planar" else "stable_3d"
    es = np.round(np.arange(0.0, e_max + 0.5 * de, de), 10)
    sols = continue_in_e(params, es, de_max=de, step_deg=step_deg)
    scan = [(float(e), s) for e, s in zip(es, sols) if s is not None]
    stable_e = [e for e, s in scan if getattr(s, attr)]
    first_bad = next((e for e, s in scan if not getattr(s, attr)), None)

    def refine(e_lo: float, s_lo: PeriodicSolution, e_hi: float) -> float:
        """Bisection between a stable ``e_lo`` and an unstable (or missing) ``e_hi``."""
        for _ in range(bisections):
            mid = 0.5 * (e_lo + e_hi)
            s = periodic_solution(params.replace(e=mid), (s_lo.psi0, s_lo.dpsi0), step_deg)
            if s is not None and getattr(s, attr):
                e_lo, s_lo = mid, s
            else:
                e_hi = mid
        return e_lo

    best = None
    if stable_e:
        e_last = stable_e[-1]
        s_last = dict(scan)[e_last]
        nxt = [e for e, _ in scan if e > e_last]
        best = refine(e_last, s_last, nxt[0] if nxt else e_last + de) if (
            nxt or e_last < es[-1]) else e_last
    first = None
    if first_bad is not None:
        before = [(e, s) for e, s in scan if e < first_bad]
        first = refine(before[-1][0], before[-1][1], first_bad) if before else 0.0
    return {"K": params.K, "B_fp": params.B_fp, "criterion": criterion, "max_stable_e": best,
            "first_unstable_e": first, "branch_end_e": scan[-1][0] if scan else None,
            "scan": [s.to_dict() for _, s in scan]}


def periodic_orbit(params: LibrationParams, step_deg: float = 3.0,
                   solution: PeriodicSolution | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The periodic reference orbit over one orbit from perigee, sampled every ``step_deg``.

    The damping target in eccentric orbits (the motion that needs no control). It is
    computed with an internal step of at most :data:`STEP_DEG` that divides ``step_deg``,
    then sampled.

    :param params: parameters; the solution is continued from ``e = 0`` when not given.
    :param step_deg: sampling step [deg]; must divide 360.
    :returns: ``theta`` (M+1,) [rad] and ``states`` (M+1, 4) ``[ψ, ψ', φ, φ']``.
    :raises ValueError: when no periodic libration is found.
    """
    samples_per_orbit(step_deg)  # ValueError unless it divides 360
    sub = max(1, math.ceil(step_deg / STEP_DEG - 1e-12))
    fine = step_deg / sub
    if solution is None:
        solution = continue_in_e(params, [params.e], step_deg=fine)[0]
    elif abs(solution.params.e - params.e) > 0 or solution.params.K != params.K:
        raise ValueError("solution was computed for other parameters")
    if solution is None:
        raise ValueError(f"no periodic libration found for K={params.K}, e={params.e}, "
                         f"B_fp={params.B_fp}")
    tr = simulate(params, np.array([solution.psi0, solution.dpsi0, 0.0, 0.0]), 1.0,
                  step_deg=fine)
    return tr.theta[::sub], tr.states[::sub]

"""The reference motion: the forced periodic libration the satellite can reach and keep for free.

In an elliptic orbit the uncontrolled satellite is forced by the eccentricity (the
``2e sθ(ψ'+1)`` term of Eq. 21) and by the orbit-varying aerodynamic torque (Eq. 22), so the
moving equilibrium ``ψ_e(θ)`` is *not* a motion it can follow: the motion it can follow with
zero deflection is the 2π-periodic forced libration, planar (``φ = φ' = 0``), which lies
0.04–0.30 rad from ``ψ_e`` on the standard suite. Near apogee the flaps have almost no
authority (Eq. 27: ``τ_max(θ) ∝ B_fE(θ)``), so this — not ``ψ_e`` — is what a controller
should bring the satellite to. For ``e = 0`` it is the equilibrium ``(ψ_e, 0, 0, 0)``
(Eq. 23, exact).

:func:`reference_motion` computes it on the control grid ``θ_k = θ0 + k h`` exactly for the
discrete map the environment steps (one :func:`gym_libration.integrators.rk4_step` of ``h`` per
interval, zero deflection): Newton shooting on the planar one-orbit map
``(ψ0, ψ0') → (ψ(2π), ψ'(2π))`` in compiled code, with the 2×2 Jacobian by central
differences, started from ``(ψ_e(θ0), 0)``; if that fails, by continuation in ``e`` from the
circular orbit. Past the fold of its branch (for example K = 0.52, e = 0.094) no such orbit
exists; the documented fallback is then the moving equilibrium ``(ψ_e(θ_k), 0, 0, 0)``, with
``kind = "equilibrium"`` (the env reports it in ``info["reference"]``).

Results are cached per ``(params, θ0 mod 2π, step)`` (1.5 µs a hit); a solve takes about
0.7 ms (0.69 ms in ``scripts/benchmark.py``), so randomized resets stay cheap.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from numba import njit

from .checks import InputError, check_number
from .dynamics import equilibrium_pitch
from .inputs import MIN_STEP_DEG
from .integrators import rk4_step
from .params import P_E, LibrationParams

#: Newton tolerance on the periodicity residual ``|x(2π) − x(0)|_∞`` [rad, rad/rad].
NEWTON_TOL = 1e-12
#: Central-difference step of the shooting Jacobian [rad, rad/rad].
FD_STEP = 1e-7
#: Kinds of reference motion.
KINDS = ("equilibrium_circular", "periodic", "equilibrium")
KIND_CIRCULAR, KIND_PERIODIC, KIND_FALLBACK = range(3)


@njit(cache=True)
def _orbit_map(theta0: float, psi: float, dpsi: float, p: np.ndarray, h: float, n: int
               ) -> tuple[float, float]:
    """Planar state after ``n`` RK4 steps of ``h`` with zero deflection (tumbled: NaN)."""
    x = np.array([psi, dpsi, 0.0, 0.0])
    for k in range(n):
        rk4_step(theta0 + k * h, x, h, p, 0.0, 0.0, x)
        if not (abs(x[0]) < 0.5 * math.pi):
            return math.nan, math.nan
    return x[0], x[1]


@njit(cache=True)
def _newton(theta0: float, psi: float, dpsi: float, p: np.ndarray, h: float, n: int,
            max_iter: int) -> tuple[float, float, bool]:
    """Newton on ``F(x0) = Φ(x0) − x0`` for the planar one-orbit map ``Φ``."""
    for _ in range(max_iter):
        f0, f1 = _orbit_map(theta0, psi, dpsi, p, h, n)
        r0 = f0 - psi
        r1 = f1 - dpsi
        if not (math.isfinite(r0) and math.isfinite(r1)):
            return psi, dpsi, False
        if max(abs(r0), abs(r1)) < NEWTON_TOL:
            return psi, dpsi, True
        a0, a1 = _orbit_map(theta0, psi + FD_STEP, dpsi, p, h, n)
        b0, b1 = _orbit_map(theta0, psi - FD_STEP, dpsi, p, h, n)
        c0, c1 = _orbit_map(theta0, psi, dpsi + FD_STEP, p, h, n)
        d0, d1 = _orbit_map(theta0, psi, dpsi - FD_STEP, p, h, n)
        j00 = (a0 - b0) / (2.0 * FD_STEP) - 1.0
        j10 = (a1 - b1) / (2.0 * FD_STEP)
        j01 = (c0 - d0) / (2.0 * FD_STEP)
        j11 = (c1 - d1) / (2.0 * FD_STEP) - 1.0
        det = j00 * j11 - j01 * j10
        if not (math.isfinite(det) and det != 0.0):
            return psi, dpsi, False
        psi -= (j11 * r0 - j01 * r1) / det
        dpsi -= (-j10 * r0 + j00 * r1) / det
        if not (abs(psi) < 0.5 * math.pi and abs(dpsi) < 10.0):
            return psi, dpsi, False
    return psi, dpsi, False


@njit(cache=True)
def periodic_start(theta0: float, p: np.ndarray, h: float, n: int) -> tuple[float, float, bool]:
    """``(ψ0, ψ0', found)`` of the forced periodic libration at ``θ0`` on the grid of ``n``
    steps of ``h`` per orbit: direct Newton from ``(ψ_e(θ0), 0)``, then continuation in ``e``
    from the circular orbit in 8, then 32 steps."""
    e = p[P_E]
    psi, dpsi, ok = _newton(theta0, equilibrium_pitch(theta0, p), 0.0, p, h, n, 30)
    if ok:
        return psi, dpsi, True
    q = p.copy()
    for m in (8, 32):
        q[P_E] = 0.0
        psi = equilibrium_pitch(theta0, q)
        dpsi = 0.0
        ok = True
        for j in range(1, m + 1):
            q[P_E] = e * j / m
            psi, dpsi, ok = _newton(theta0, psi, dpsi, q, h, n, 30)
            if not ok:
                break
        if ok:
            return psi, dpsi, True
    return math.nan, math.nan, False


@njit(cache=True)
def reference_grid(theta0: float, p: np.ndarray, h: float, n: int, out: np.ndarray) -> int:
    """Fill ``out`` (n, 2) with ``(ψ_ref, ψ'_ref)`` at ``θ0 + k h``, k = 0 … n−1; return the
    kind (``KIND_*``)."""
    if p[P_E] == 0.0:
        psi_e = equilibrium_pitch(theta0, p)
        for k in range(n):
            out[k, 0] = psi_e
            out[k, 1] = 0.0
        return KIND_CIRCULAR
    psi, dpsi, ok = periodic_start(theta0, p, h, n)
    if not ok:
        for k in range(n):
            out[k, 0] = equilibrium_pitch(theta0 + k * h, p)
            out[k, 1] = 0.0
        return KIND_FALLBACK
    x = np.array([psi, dpsi, 0.0, 0.0])
    for k in range(n):
        out[k, 0] = x[0]
        out[k, 1] = x[1]
        rk4_step(theta0 + k * h, x, h, p, 0.0, 0.0, x)
    return KIND_PERIODIC


@dataclass(frozen=True)
class ReferenceMotion:
    """The reference motion on the control grid.

    :ivar states: (n, 4) ``[ψ, ψ', φ, φ']`` at ``θ0 + k h``, k = 0 … n−1 [rad, rad/rad]
        (planar: ``φ = φ' = 0``); a grid sample ``k`` of any trajectory has phase ``k mod n``.
    :ivar kind: ``"equilibrium_circular"`` (e = 0), ``"periodic"`` (the forced periodic
        libration) or ``"equilibrium"`` (the fallback where no periodic libration exists).
    :ivar theta0: true anomaly of sample 0 [rad]. :ivar step_deg: control interval [deg].
    """

    states: np.ndarray
    kind: str
    theta0: float
    step_deg: float

    @property
    def exists(self) -> bool:
        """Whether the reference is a true motion of the uncontrolled satellite."""
        return self.kind != "equilibrium"


def samples_per_orbit(step_deg: float, rtol: float = 1e-9) -> int:
    """Whole number of control intervals (samples) per orbit of ``step_deg`` [deg]: the one
    steps-per-orbit rule of the package (120 at 3°); InputError unless ``step_deg`` is a real
    number of at least :data:`gym_libration.inputs.MIN_STEP_DEG` (the resource limit: at most
    36 000 samples per orbit) and ``360/step_deg`` a whole number >= 1 within the relative
    tolerance ``rtol``."""
    s = check_number("step_deg", step_deg, 0.0, 360.0, lo_open=True)
    if s < MIN_STEP_DEG:
        raise InputError(f"step_deg={step_deg!r} is below the lower limit {MIN_STEP_DEG:g} deg "
                         f"({round(360 / MIN_STEP_DEG)} control intervals per orbit at most)")
    n = 360.0 / s
    if not (n >= 1 and abs(n - round(n)) < rtol * n):
        raise InputError(f"step_deg={step_deg!r} must divide 360 into a whole number of "
                         f"control intervals (e.g. 1, 2, 3, 4, 5, 6)")
    return round(n)


@lru_cache(maxsize=4096)
def _cached(pkey: bytes, theta0: float, step_deg: float) -> tuple[np.ndarray, int]:
    n = samples_per_orbit(step_deg)
    out = np.empty((n, 2))
    kind = reference_grid(theta0, np.frombuffer(pkey), math.radians(step_deg), n, out)
    out.setflags(write=False)
    return out, kind


def reference_grid_cached(params: LibrationParams | np.ndarray, theta0: float, step_deg: float
                          ) -> tuple[np.ndarray, int]:
    """``(ref (n, 2) read-only, kind code)``: :func:`reference_grid`, cached per parameter set
    (the packed float64 vector, or a :class:`LibrationParams`), ``θ0 mod 2π`` and step (the
    env's reset path)."""
    pa = params.as_array() if isinstance(params, LibrationParams) else params
    key = np.ascontiguousarray(pa, dtype=np.float64).tobytes()
    return _cached(key, float(theta0) % (2.0 * math.pi), float(step_deg))


def reference_motion(params: LibrationParams, step_deg: float = 3.0, theta0: float = 0.0
                     ) -> ReferenceMotion:
    """The reference motion of ``params`` on the grid ``θ0 + k·step_deg`` (module docstring).

    :param params: the satellite and orbit. :param step_deg: control interval [deg].
    :param theta0: true anomaly of the first sample [rad].
    """
    if not isinstance(params, LibrationParams):
        raise ValueError(f"params must be LibrationParams, got {type(params).__name__}")
    if not math.isfinite(float(theta0)):
        raise ValueError(f"theta0 must be finite [rad], got {theta0!r}")
    ref, kind = reference_grid_cached(params, theta0, step_deg)
    states = np.zeros((ref.shape[0], 4))
    states[:, :2] = ref
    return ReferenceMotion(states=states, kind=KINDS[kind], theta0=float(theta0),
                           step_deg=float(step_deg))

"""Damping metrics of a trajectory, used by every comparison of controllers (classical, learned,
optimal), by the reward's band, the optimizer and the paper's analyses (a property of the
trajectory, so it sits with the physics: every layer may import it).

All functions take a trajectory sampled at the control interval: ``theta`` (M+1,) [rad] with a
constant step that divides one orbit (``2π``) into a whole number ``N`` of samples, ``states``
(M+1, 4) ``[ψ, ψ', φ, φ']`` [rad, rad/rad], and, for the effort, ``torques`` (M, 2) the
normalised torques ``(u1, u2)`` held over each interval [-].

* **Damping time** [orbits]: the paper's "time to damp or to attain a limit cycle". The
  reference motion is the last full orbit (samples ``M−N … M``). The trajectory is settled at
  ``θ_s`` if from ``θ_s`` to the end every sample lies within ``tol`` (angles) and
  ``rate_tol`` (rates) of the reference at the same orbital phase; damping time
  ``= (θ_s − θ0)/2π``. It is infinite when the satellite tumbled, when the last orbit is not
  periodic (its end differs from its start by more than the tolerances), or, for ``e = 0``,
  when the reference is not the equilibrium ``(ψ_e, 0, 0, 0)`` within the tolerances (a
  circular orbit has no forcing, so any other "limit cycle" is an undamped oscillation).
* **Residual amplitude** [rad]: ``max |ψ − ψ_e(θ)|`` and ``max |φ|`` over the last orbit
  (the pointing accuracy of the limit cycle; ``ψ_e`` is the exact moving equilibrium).
* **Control effort** [-]: ``∫ (|u1| + |u2|) dθ`` over the horizon.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from .checks import check_number
from .defaults import RATE_TOL, TOL
from .dynamics import equilibrium_pitch_array
from .params import LibrationParams
from .reference import samples_per_orbit

__all__ = ["RATE_TOL", "TOL", "DampingMetrics", "control_effort", "damping_metrics",
           "damping_time", "residual_amplitude"]


def _samples_per_orbit(theta: np.ndarray) -> int:
    """Whole number of samples per orbit of an evenly spaced ``theta``; ValueError otherwise."""
    if theta.ndim != 1 or theta.size < 2:
        raise ValueError(f"theta must be a 1-D array of at least 2 samples, got shape {theta.shape}")
    d = np.diff(theta)
    h = float(d[0])
    if not (math.isfinite(h) and h > 0) or not np.allclose(d, h, rtol=1e-9, atol=1e-12):
        raise ValueError("theta must be evenly spaced and increasing (the control interval)")
    try:
        return samples_per_orbit(math.degrees(h), rtol=1e-6)
    except ValueError:
        raise ValueError(f"the step {math.degrees(h):.6g} deg does not divide one orbit into a "
                         f"whole number of samples") from None


def _check_traj(theta: Any, states: Any, full_orbit: bool = True
                ) -> tuple[np.ndarray, np.ndarray, int]:
    theta = np.asarray(theta, dtype=float)
    states = np.asarray(states, dtype=float)
    n = _samples_per_orbit(theta)
    if states.shape != (theta.size, 4):
        raise ValueError(f"states must have shape (len(theta), 4) = ({theta.size}, 4) "
                         f"[psi, dpsi, phi, dphi], got {states.shape}")
    if full_orbit and theta.size < n + 1:
        raise ValueError(f"the trajectory must span at least one full orbit ({n + 1} samples), "
                         f"got {theta.size}")
    return theta, states, n


def _tolerance_vector(tol: float, rate_tol: float) -> np.ndarray:
    tol = check_number("tol", tol, 0.0, lo_open=True)
    rate_tol = check_number("rate_tol", rate_tol, 0.0, lo_open=True)
    return np.array([tol, rate_tol, tol, rate_tol])


def damping_time(theta: Any, states: Any, params: LibrationParams, tol: float = TOL,
                 rate_tol: float = RATE_TOL, tumbled: bool = False) -> float:
    """Damping time [orbits]: ``(θ_s − θ0)/2π``, or ``math.inf`` when not settled.

    :param theta: true anomaly at the samples (M+1,) [rad], evenly spaced, whole number per orbit.
    :param states: ``[ψ, ψ', φ, φ']`` at the samples (M+1, 4) [rad, rad/rad].
    :param params: the parameters of the trajectory (``e = 0`` needs the equilibrium check).
    :param tol: band on the angles [rad]. :param rate_tol: band on the rates [rad/rad].
    :param tumbled: the satellite tumbled (the damping time is then infinite).
    """
    theta, states, n = _check_traj(theta, states, full_orbit=not tumbled)
    band = _tolerance_vector(tol, rate_tol)
    if tumbled or not np.all(np.isfinite(states)):
        return math.inf
    m = theta.size - 1
    ref = states[m - n:m]  # one orbit of phases j = 0..N-1, sample k has phase (k - (m - n)) % n
    phase = (np.arange(m + 1) - (m - n)) % n
    outside = np.any(np.abs(states - ref[phase]) > band, axis=1)
    if outside[m]:  # the end of the last orbit differs from its start: not periodic
        return math.inf
    if params.e == 0.0:
        psi_e = equilibrium_pitch_array(theta[m - n:], params.as_array())
        dev = states[m - n:] - np.column_stack([psi_e, np.zeros((n + 1, 3))])
        if np.any(np.abs(dev) > band):
            return math.inf
    bad = np.flatnonzero(outside)
    s = 0 if bad.size == 0 else int(bad[-1]) + 1
    return float((theta[s] - theta[0]) / (2.0 * math.pi))


def residual_amplitude(theta: Any, states: Any, params: LibrationParams,
                       tumbled: bool = False) -> tuple[float, float]:
    """``(max |ψ − ψ_e(θ)|, max |φ|)`` over the last orbit [rad]; ``(inf, inf)`` if tumbled."""
    theta, states, n = _check_traj(theta, states, full_orbit=not tumbled)
    if tumbled or not np.all(np.isfinite(states)):
        return math.inf, math.inf
    last = slice(theta.size - 1 - n, theta.size)
    psi_e = equilibrium_pitch_array(theta[last], params.as_array())
    return (float(np.max(np.abs(states[last, 0] - psi_e))),
            float(np.max(np.abs(states[last, 2]))))


def control_effort(theta: Any, torques: Any) -> float:
    """``∫ (|u1| + |u2|) dθ`` [-] with the torques ``(M, 2)`` held over each of the M intervals.

    Intervals after a tumble (NaN torques) contribute nothing.
    """
    theta = np.asarray(theta, dtype=float)
    torques = np.asarray(torques, dtype=float)
    if theta.ndim != 1 or torques.shape != (theta.size - 1, 2):
        raise ValueError(f"torques must have shape (len(theta) - 1, 2) = ({theta.size - 1}, 2), "
                         f"got {torques.shape}")
    return float(np.nansum(np.abs(torques).sum(axis=1) * np.diff(theta)))


@dataclass(frozen=True)
class DampingMetrics:
    """The metrics of one trajectory.

    :ivar damping_time_orbits: damping time [orbits], ``inf`` when not settled.
    :ivar tumbled: the satellite tumbled (``|ψ|`` or ``|φ|`` passed π/2).
    :ivar residual_psi: ``max |ψ − ψ_e|`` over the last orbit [rad].
    :ivar residual_phi: ``max |φ|`` over the last orbit [rad].
    :ivar control_effort: ``∫ (|u1| + |u2|) dθ`` [-].
    """

    damping_time_orbits: float
    tumbled: bool
    residual_psi: float
    residual_phi: float
    control_effort: float

    @property
    def settled(self) -> bool:
        """Whether the damping time is finite."""
        return math.isfinite(self.damping_time_orbits)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict: infinite values become ``None`` (JSON null)."""
        return {k: (None if isinstance(v, float) and not math.isfinite(v) else v)
                for k, v in asdict(self).items()}


def damping_metrics(theta: Any, states: Any, torques: Any, params: LibrationParams,
                    tumbled: bool = False, tol: float = TOL,
                    rate_tol: float = RATE_TOL) -> DampingMetrics:
    """All metrics of one trajectory (see the module docstring)."""
    t = damping_time(theta, states, params, tol, rate_tol, tumbled)
    rp, rf = residual_amplitude(theta, states, params, tumbled)
    return DampingMetrics(damping_time_orbits=t, tumbled=bool(tumbled), residual_psi=rp,
                          residual_phi=rf, control_effort=control_effort(theta, torques))

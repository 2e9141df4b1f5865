"""Paper thresholds of the circular-orbit motion: the planar tumbling bound √(3K) and the
small-amplitude frequencies n1 = √(3K), n2 = √(1+3K) (Eq. 8)."""

import math

import numpy as np
import pytest

from gym_libration import LibrationParams, simulate


def _tumbling_threshold(K: float) -> float:
    """Bisect the impulse ψ0' (from ψ0 = 0) that tumbles within 3 orbits, 24 members a round."""
    lo, hi = 0.5, 2.5
    params = LibrationParams(K=K, C1=0.0)
    for _ in range(4):
        rates = np.linspace(lo, hi, 24)
        X = np.zeros((24, 4))
        X[:, 1] = rates
        t = simulate(params, X, orbits=3, step_deg=0.5, store_history=False).tumbled
        first = int(np.argmax(t))
        lo, hi = rates[first - 1], rates[first]
    return 0.5 * (lo + hi)


@pytest.mark.parametrize("K", [1.0, 0.5, 0.25])
def test_planar_tumbling_threshold_is_sqrt_3K(K):
    assert _tumbling_threshold(K) == pytest.approx(math.sqrt(3 * K), rel=0.01)


def test_tumble_record_pitch_sign():
    traj = simulate(LibrationParams(K=1.0), [0.0, -1.8, 0.0, 0.0], orbits=3)
    assert traj.tumbled and traj.tumble_axis == "pitch" and traj.tumble_sign == -1
    assert 0 < traj.tumble_orbit < 1
    assert abs(traj.states[-1, 0]) > math.pi / 2
    assert len(traj.theta) == len(traj.states) == len(traj.torques) + 1


def test_tumble_record_roll():
    """Near φ = π/2 the (ψ'+1) tan φ coupling makes ψ pass π/2 first in simulations, so the
    roll record is checked on a start already past the roll bound."""
    traj = simulate(LibrationParams(K=0.2), [0.0, 0.0, -1.6, 0.0], orbits=3)
    assert traj.tumbled and traj.tumble_axis == "roll" and traj.tumble_sign == -1
    assert traj.tumble_orbit == 0.0 and len(traj.states) == 1


def _dominant_frequency(signal: np.ndarray, step_rad: float) -> float:
    spec = np.abs(np.fft.rfft(signal * np.hanning(len(signal))))
    freqs = np.fft.rfftfreq(len(signal), d=step_rad) * 2 * math.pi
    k = int(np.argmax(spec[1:])) + 1
    # parabolic interpolation of the peak
    a, b, c = np.log(spec[k - 1:k + 2])
    return float(freqs[k] + 0.5 * (a - c) / (a - 2 * b + c) * (freqs[1] - freqs[0]))


@pytest.mark.parametrize("K", [1.0, 0.6, 0.3])
def test_small_amplitude_frequencies(K):
    step = 2.0
    traj = simulate(LibrationParams(K=K), [0.0, 1e-3, 0.0, 1e-3], orbits=60, step_deg=step)
    h = math.radians(step)
    assert _dominant_frequency(traj.states[:, 0], h) == pytest.approx(math.sqrt(3 * K), rel=2e-3)
    assert _dominant_frequency(traj.states[:, 2], h) == pytest.approx(math.sqrt(1 + 3 * K),
                                                                      rel=2e-3)

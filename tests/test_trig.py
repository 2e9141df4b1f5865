"""The propagator's branch-free sincos and integer power against numpy."""

import numpy as np

from gym_libration.trig import power, sincos


def test_sincos_matches_numpy_to_one_ulp():
    x = np.concatenate([np.linspace(-1e4, 1e4, 200_001), np.linspace(-7, 7, 100_001)])
    s = np.array([sincos(v) for v in x])
    assert np.max(np.abs(s[:, 0] - np.sin(x))) <= 2.3e-16
    assert np.max(np.abs(s[:, 1] - np.cos(x))) <= 2.3e-16


def test_sincos_propagates_nan():
    assert np.all(np.isnan(sincos(float("nan"))))


def test_power_integer_and_fractional():
    for n in (-7.0, -6.0, -5.0, 0.0, 3.0):
        assert power(1.3, n) == np.float64(1.3) ** n or abs(power(1.3, n) / 1.3**n - 1) < 1e-14
    assert abs(power(1.3, -5.5) - 1.3**-5.5) < 1e-15

"""Butenin's approximate solution (Eqs. 6-15): printed form, quadrature of Eq. 13, corrections."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gym_libration.analysis.butenin import (
    compare_with_numerical,
    initial_constants,
    rates_corrected,
    rates_numerical,
    rates_printed,
    solution,
)

CASES = [(0.05, 0.05, 1.0, 0.0), (0.05, 0.04, 1.0, 0.01), (0.2, 0.3, 0.5, 0.05),
         (0.1, 0.1, 0.25, 0.1), (0.3, 0.3, 0.75, 0.15)]


@pytest.mark.parametrize("a,b,K,e", CASES)
def test_corrected_closed_form_equals_quadrature_of_eq13(a: float, b: float, K: float,
                                                         e: float) -> None:
    num = rates_numerical(a, b, K, e).as_array()
    cor = rates_corrected(a, b, K, e).as_array()
    np.testing.assert_allclose(num, cor, rtol=1e-9, atol=1e-15)
    assert abs(num[0]) < 1e-15 and abs(num[2]) < 1e-15  # a' = b' = 0 on average


@pytest.mark.parametrize("K", [1.0, 0.75, 0.5, 0.25])
def test_beta1_rate_is_minus_sqrt3K_a2_over_4_in_the_limit(K: float) -> None:
    for a in (1e-2, 1e-3):
        r = rates_numerical(a, 1e-3, K, 0.0)
        assert r.dbeta1 == pytest.approx(-math.sqrt(3 * K) * a * a / 4, rel=1e-10)
    # Printed Eq. 15 agrees with the averages at e = 0 (both phase rates).
    num = rates_numerical(0.05, 0.07, K, 0.0).as_array()
    np.testing.assert_allclose(rates_printed(0.05, 0.07, K, 0.0).as_array(), num, rtol=1e-10,
                               atol=1e-15)


def test_printed_form_misses_the_forced_term_of_beta1() -> None:
    a, b, K, e = 0.1, 0.1, 0.5, 0.05
    n1, c = math.sqrt(3 * K), 2 * e / (3 * K - 1)
    num = rates_numerical(a, b, K, e)
    prt = rates_printed(a, b, K, e)
    s = 1 / math.sqrt(1 - e * e)
    missing = -n1 * (a * a * (s - 1) / 4 + c * c * (1 - math.sqrt(1 - e * e)) / e**2)
    assert num.dbeta1 - prt.dbeta1 == pytest.approx(missing, rel=1e-9)
    # The printed beta2 rate is right to O(e^4): its e^2 term is the small-e limit.
    assert abs(num.dbeta2 - prt.dbeta2) < 2 * (2 * e / (3 * K - 1)) ** 2 * e**2


def test_solution_starts_at_the_initial_state() -> None:
    x0 = [0.1, 0.3, -0.05, 0.2]
    for form in ("printed", "corrected"):
        np.testing.assert_allclose(solution(np.array([0.0]), x0, 0.75, 0.1, form)[0], x0,
                                   atol=1e-14)
    a, _, b, _ = initial_constants(x0, 0.75, 0.1)
    assert a == pytest.approx(math.hypot(0.1, (0.3 - 0.2 / 1.25) / math.sqrt(2.25)))
    assert b == pytest.approx(math.hypot(0.05, 0.2 / math.sqrt(3.25)))


def test_small_disturbance_agrees_with_numerical_integration() -> None:
    r = compare_with_numerical(1.0, 0.0, dpsi0=0.1, dphi0=0.1, orbits=20, step_deg=2.0)
    c = r["corrected"]
    assert not r["tumbled"]
    assert abs(c["amplitude_error_psi"]) < 0.03 and abs(c["amplitude_error_phi"]) < 0.03
    assert abs(c["phase_drift_psi"]) < 0.2 and abs(c["phase_drift_phi"]) < 0.2
    assert c["rms_psi"] < 0.05 and c["rms_phi"] < 0.05
    # A larger disturbance agrees less well (the averaging is first order in a^2, b^2).
    big = compare_with_numerical(1.0, 0.0, dpsi0=0.5, dphi0=0.5, orbits=20, step_deg=2.0)
    assert big["corrected"]["rms_psi"] > c["rms_psi"]


def test_resonant_K_raises() -> None:
    with pytest.raises(ValueError, match="K = 1/3"):
        rates_printed(0.1, 0.1, 1 / 3, 0.1)
    with pytest.raises(ValueError, match="amplitudes"):
        rates_numerical(0.0, 0.1, 1.0, 0.0)

"""Linear analysis: local-modification eigenvalues equal scipy's, gains of fastest decay."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gym_libration import PD, LibrationParams, Proportional
from gym_libration.analysis.linear import (
    best_damping_gains,
    closed_loop_eigenvalues,
    direct_eigenvalues,
    linearize,
    modified_eigen,
)


def test_linearisation_gives_the_small_motion_frequencies() -> None:
    # e = 0, no atmosphere: n1 = √(3K), n2 = √(1+3K) (Eq. 8); the law adds its gains.
    m = linearize(LibrationParams(K=0.75))
    np.testing.assert_allclose(m.K, np.diag([2.25, 3.25]), atol=1e-8)
    np.testing.assert_allclose(m.C, 0.0, atol=1e-8)
    pd = linearize(LibrationParams(K=0.75), PD(kp1=0.3, kd1=0.7, kp2=0.2, kd2=0.9))
    np.testing.assert_allclose(pd.C, np.diag([0.7, 0.9]), atol=1e-7)
    np.testing.assert_allclose(pd.K, np.diag([2.55, 3.45]), atol=1e-7)
    with pytest.raises(ValueError, match="circular"):
        linearize(LibrationParams(e=0.1))


@pytest.mark.parametrize("law", [Proportional(0.5, 1.5), Proportional(4.0, 0.2),
                                 PD(0.8, 1.1, 0.3, 5.0), Proportional(0.0, 6.0)])
@pytest.mark.parametrize("B_f", [0.0, 0.4])
def test_modification_method_equals_scipy_eig(law, B_f: float) -> None:
    p = LibrationParams(K=1.0, B_fp=B_f)
    a = closed_loop_eigenvalues(p, law, "modification")
    b = closed_loop_eigenvalues(p, law, "direct")
    np.testing.assert_allclose(a, b, rtol=1e-9, atol=1e-10)


def test_critical_damping_double_root() -> None:
    # μ2 = 2 n2 = 4 (K = 1) gives the double root −2: both methods resolve it to ~√eps.
    p = LibrationParams(K=1.0)
    a = closed_loop_eigenvalues(p, Proportional(1.0, 4.0), "modification")
    b = closed_loop_eigenvalues(p, Proportional(1.0, 4.0), "direct")
    np.testing.assert_allclose(a, b, atol=1e-5)
    assert np.sum(np.abs(a + 2.0) < 1e-5) == 2


def test_modification_of_a_coupled_damped_system() -> None:
    # A general 3-DOF damped, coupled, non-symmetric original and a rank-2 local change.
    rng = np.random.default_rng(7)
    M = np.diag([1.0, 2.0, 1.5])
    K = np.array([[4.0, -1.0, 0.0], [-1.0, 3.0, -0.5], [0.0, -0.5, 2.0]])
    C = 0.05 * rng.standard_normal((3, 3)) + 0.1 * np.eye(3)
    dC = np.zeros((3, 3))
    dK = np.zeros((3, 3))
    dC[1, 1], dC[1, 2], dC[2, 1], dC[2, 2] = 0.8, -0.2, -0.2, 0.5
    dK[2, 2] = 1.3
    me = modified_eigen(M, C, K, dC, dK)
    np.testing.assert_allclose(me.eigenvalues, direct_eigenvalues(M, C + dC, K + dK),
                               rtol=1e-9, atol=1e-10)
    for lam, x in zip(me.eigenvalues, me.eigenvectors.T):  # eigenvectors satisfy the problem
        res = (lam * lam * M + lam * (C + dC) + K + dK) @ x
        assert np.linalg.norm(res) < 1e-8


def test_best_gains_are_critical_damping() -> None:
    p = LibrationParams(K=1.0)
    g = best_damping_gains(p)
    assert g["mu1"] == pytest.approx(2 * math.sqrt(3), abs=1e-3)
    assert g["mu2"] == pytest.approx(2 * math.sqrt(4), abs=1e-3)
    assert g["decay_rate_pitch"] == pytest.approx(math.sqrt(3), abs=1e-3)
    assert g["decay_rate_roll"] == pytest.approx(2.0, abs=1e-3)

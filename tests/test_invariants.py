"""Exact invariants of Eqs. 5/21: the Jacobi integral, planarity, the symmetries of Eq. 5."""

import numpy as np
import pytest

from gym_libration import LibrationParams, simulate
from gym_libration.dynamics import derivatives, jacobi_integral


def _drift(params: LibrationParams, traj) -> float:
    p = params.as_array()
    H = np.array([jacobi_integral(*s, p) for s in traj.states])
    return float(np.max(np.abs(H - H[0])))


@pytest.mark.parametrize("B_f", [0.0, 0.1, 0.5])
def test_jacobi_integral_conserved_rk4_1deg(B_f):
    params = LibrationParams(K=0.8, e=0.0, B_fp=B_f)
    traj = simulate(params, [0.0, 0.3, 0.1, 0.3], orbits=20, step_deg=1.0)
    assert not traj.tumbled
    assert _drift(params, traj) < 1e-8


@pytest.mark.parametrize("B_f", [0.0, 0.2])
def test_jacobi_integral_dop853_agrees(B_f):
    params = LibrationParams(K=0.8, e=0.0, B_fp=B_f)
    x0 = [0.0, 0.3, 0.1, 0.3]
    ref = simulate(params, x0, orbits=5, step_deg=3.0, method="dop853", rtol=1e-12, atol=1e-13)
    rk4 = simulate(params, x0, orbits=5, step_deg=1.0)
    assert _drift(params, ref) < 1e-9
    H_ref = jacobi_integral(*ref.states[0], params.as_array())
    H_rk4 = jacobi_integral(*rk4.states[-1], params.as_array())
    assert abs(H_ref - H_rk4) < 1e-8
    np.testing.assert_allclose(rk4.states[::3], ref.states, atol=1e-6)


def test_jacobi_integral_not_conserved_in_elliptic_orbit():
    """The check can fail: with e > 0 the system is nonautonomous and H drifts."""
    params = LibrationParams(K=0.8, e=0.1)
    traj = simulate(params, [0.0, 0.3, 0.1, 0.3], orbits=2, step_deg=1.0)
    assert _drift(params, traj) > 1e-3


@pytest.mark.parametrize("e,B", [(0.0, 0.0), (0.1, 0.0), (0.1, 0.3)])
def test_planar_motion_stays_planar(e, B):
    traj = simulate(LibrationParams(K=0.7, e=e, B_fp=B), [0.1, 0.4, 0.0, 0.0], orbits=10)
    assert np.all(traj.states[:, 2:] == 0.0)
    assert np.max(np.abs(traj.states[:, 0])) > 0.05


def test_roll_reflection_symmetry_of_trajectories():
    """(θ, ψ, φ) → (θ, ψ, −φ) maps solutions onto solutions (also with atmosphere)."""
    params = LibrationParams(K=0.6, e=0.1, B_fp=0.2)
    a = simulate(params, [0.1, 0.4, 0.2, -0.3], orbits=5)
    b = simulate(params, [0.1, 0.4, -0.2, 0.3], orbits=5)
    np.testing.assert_allclose(b.states[:, :2], a.states[:, :2], atol=1e-13)
    np.testing.assert_allclose(b.states[:, 2:], -a.states[:, 2:], atol=1e-13)


def test_time_reversal_symmetries_of_eq5():
    """(θ, ψ, φ) → (−θ, −ψ, ±φ): ψ''(−θ; −ψ, ψ', ±φ, ∓φ') = −ψ''(θ; ψ, ψ', φ, φ') and
    φ''(−θ; …) = ±φ''(θ; …) for the atmosphere-free Eq. 5 (any e)."""
    p = LibrationParams(K=0.7, e=0.2).as_array()
    rng = np.random.default_rng(3)
    for _ in range(200):
        th, psi, dpsi, phi, dphi = rng.uniform(-1.4, 1.4, 5) * [3, 1, 2, 1, 2]
        _, dd_psi, _, dd_phi = derivatives(th, psi, dpsi, phi, dphi, p, 0.0, 0.0)
        for s in (1.0, -1.0):
            _, m_psi, _, m_phi = derivatives(-th, -psi, dpsi, s * phi, -s * dphi, p, 0.0, 0.0)
            assert m_psi == pytest.approx(-dd_psi, abs=1e-12)
            assert m_phi == pytest.approx(s * dd_phi, abs=1e-12)


def test_atmosphere_breaks_pitch_reversal_symmetry():
    """The aerodynamic torque is not odd in ψ, so the reversal check above fails with B_f > 0."""
    p = LibrationParams(K=0.7, e=0.0, B_fp=0.3).as_array()
    _, a, _, _ = derivatives(0.4, 0.2, 0.1, 0.0, 0.0, p, 0.0, 0.0)
    _, b, _, _ = derivatives(-0.4, -0.2, 0.1, 0.0, 0.0, p, 0.0, 0.0)
    assert abs(a + b) > 0.1

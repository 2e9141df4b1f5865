"""Periodic librations in elliptic orbits: shooting residual, symmetry, Floquet limits."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from gym_libration import LibrationParams, simulate
from gym_libration.analysis.periodic import continue_in_e, periodic_orbit, periodic_solution
from gym_libration.cli import main


def test_periodic_solution_closes_after_one_orbit() -> None:
    p = LibrationParams(K=0.75, e=0.1)
    s = periodic_solution(p)
    assert s is not None and s.psi0 == 0.0
    assert s.residual < 1e-9
    # Independent check with scipy's DOP853 reference: the orbit closes and is odd.
    tr = simulate(p, [0.0, s.dpsi0, 0.0, 0.0], 1.0, step_deg=5.0, method="dop853")
    np.testing.assert_allclose(tr.states[-1], tr.states[0], atol=1e-6)
    psi = tr.states[:, 0]
    np.testing.assert_allclose(psi, -psi[::-1], atol=1e-6)  # ψ(2π − θ) = −ψ(θ)
    # Linear forced solution of Eq. 8 at small e: ψ0' ≈ 2e/(3K − 1).
    small = periodic_solution(p.replace(e=0.005))
    assert small.dpsi0 == pytest.approx(2 * 0.005 / (3 * 0.75 - 1), rel=0.02)


@pytest.mark.parametrize("K", [1.0, 0.5, 0.25])
def test_floquet_multipliers_at_e0_come_from_n1_n2(K: float) -> None:
    s = periodic_solution(LibrationParams(K=K, e=0.0))
    assert s.dpsi0 == 0.0 and s.max_abs_psi == 0.0
    n1, n2 = math.sqrt(3 * K), math.sqrt(1 + 3 * K)
    pitch, roll = s.floquet_multipliers[:2], s.floquet_multipliers[2:]
    want_p = np.sort_complex(np.exp(np.array([1j, -1j]) * 2 * math.pi * n1))
    want_r = np.sort_complex(np.exp(np.array([1j, -1j]) * 2 * math.pi * n2))
    np.testing.assert_allclose(pitch, want_p, atol=1e-6)
    np.testing.assert_allclose(roll, want_r, atol=1e-6)
    assert s.stable and s.stable_3d


def test_multiplier_pairs_have_unit_product() -> None:
    # No damping: det of each block of the monodromy matrix is 1 (Liouville, ∮ 2e sθ/(1+e cθ) = 0).
    s = periodic_solution(LibrationParams(K=0.5, e=0.06))
    m = s.floquet_multipliers
    assert abs(m[0] * m[1] - 1) < 1e-6 and abs(m[2] * m[3] - 1) < 1e-6


def test_branch_for_K05_ends_before_e01() -> None:
    # The forced planar motion 2e/(3K-1) = 4e grows until the branch folds near e = 0.08;
    # consistent with the K = 0.5, e = 0.1 stability map, where the undisturbed motion tumbles.
    sols = continue_in_e(LibrationParams(K=0.5), [0.05, 0.1])
    assert sols[0] is not None and sols[0].stable
    assert sols[1] is None


def test_periodic_orbit_is_a_closed_reference() -> None:
    p = LibrationParams(K=1.0, e=0.1)
    theta, states = periodic_orbit(p, step_deg=3.0)
    assert theta.shape == (121,) and states.shape == (121, 4)
    np.testing.assert_allclose(states[-1], states[0], atol=1e-9)
    assert np.all(states[:, 2:] == 0.0)
    with pytest.raises(ValueError, match="step_deg"):
        periodic_orbit(p, step_deg=7.0)


def test_cli_periodic_json(capsys: pytest.CaptureFixture) -> None:
    assert main(["periodic", "--K", "1", "--e", "0", "0.05", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert [r["e"] for r in out["solutions"]] == [0.0, 0.05]
    for r in out["solutions"]:
        assert set(r) >= {"e", "dpsi0", "max_abs_psi_deg", "floquet_multipliers", "stable"}
        assert len(r["floquet_multipliers"]) == 4

"""The paper's statements on responses (Figs. 4, 6, 9, 10) checked numerically."""

from __future__ import annotations

import math

import pytest

from gym_libration.analysis.claims import aerodynamic_reach, damped_responses, instability_examples


@pytest.fixture(scope="module")
def fig6() -> dict:
    return instability_examples(orbits=10.0)


def test_fig6_slender_satellite_survives_unit_impulse(fig6: dict) -> None:
    row = fig6["cases"]["K=1,e=0"]
    assert not row["tumbled"]
    assert row["max_abs_psi"] > 0.5  # "large amplitude stable librations"


@pytest.mark.parametrize("case", ["K=0.5", "e=0.15", "B_f=1"])
def test_fig6_parameter_changes_tumble_in_pitch_with_roll_bounded(fig6: dict, case: str) -> None:
    row = fig6["cases"][case]
    assert row["tumbled"] and row["tumble_orbit"] < 5.0  # "within a short time"
    assert row["tumble_axis"] == "pitch"
    assert row["max_abs_phi"] < 0.9 * math.pi / 2  # the motion across the orbit stays bounded


def test_fig6_aerodynamic_tumble_is_clockwise(fig6: dict) -> None:
    assert fig6["cases"]["B_f=1"]["tumble_sign"] == -1
    assert fig6["cases"]["B_f=1"]["tumbled"] and not fig6["cases"]["K=1,e=0"]["tumbled"]


def test_fig4_aero_torque_negligible_beyond_60deg_from_e_about_0066() -> None:
    r = aerodynamic_reach()
    assert r["ratio"][0.1] < 0.02 and r["ratio"][0.2] < 0.005
    # Not for every e < 0.1: at e = 0.05 a tenth of the perigee value remains at 60 deg.
    assert r["ratio"][0.05] > 0.05
    assert 0.06 < r["e_negligible_from"] < 0.07


def test_fig9_fig10_damping_claims() -> None:
    # The numbers themselves, not the ``agrees`` flags of claims.py (whose thresholds live
    # there): each assertion below fails if the physics or the metric changes.
    r = damped_responses(orbits=6.0)
    circ, ell = r["circular"], r["elliptic"]
    undamped, damped = circ[0], circ[1:]
    assert undamped["mu"] == 0.0 and math.isinf(undamped["damping_time"])
    assert undamped["residual_psi"] > 0.5  # the free libration keeps its amplitude
    times = [c["damping_time"] for c in damped]
    assert len(times) == 9 and all(math.isfinite(t) for t in times)  # every damped one settles
    assert all(c["residual_psi"] < 1e-3 and c["residual_phi"] < 1e-3 for c in damped)
    assert min(times) <= 1.0  # "as small as the orbital period" (mu = 2: 0.65)
    base = [c["damping_time"] for c in damped if c["mu"] == 1.0 and c["dpsi0"] == 1.0]
    assert len(base) == 4 and max(base) - min(base) < 0.1  # unaffected by K and B_f (1.23-1.32)
    worst = [c["damping_time"] for c in damped if c["dpsi0"] == 2.0]
    assert len(worst) == 3 and 1.5 < max(worst) < 2.0  # "less than two orbits" (1.70)
    # Fig. 10: roll damped completely, a pitch limit cycle that grows with e
    ok = [x for x in ell if not x["tumbled"]]
    assert len(ok) == 5 and all(x["residual_phi"] < 1e-3 for x in ok)
    cycle = [x["residual_psi"] for x in ell[:3]]
    assert [x["e"] for x in ell[:3]] == [0.05, 0.1, 0.2]
    assert 0.03 < cycle[0] < cycle[1] < cycle[2] < 0.25
    # Disagreement with the paper: in elliptic orbits the limit cycle takes longer than one
    # orbit to settle to 0.02 rad with (tau_max)_p = 2 and mu = 1-2 (2.7-7.6 orbits here).
    assert min(x["damping_time"] for x in ok) > 2.0

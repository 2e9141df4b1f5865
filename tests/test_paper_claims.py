"""The paper's statements on responses (Figs. 4, 6, 9, 10) checked numerically."""

from __future__ import annotations

import math

import pytest

from gym_libration.claims import aerodynamic_reach, damped_responses, instability_examples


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
    assert all(fig6["agrees"].values())


def test_fig4_aero_torque_negligible_beyond_60deg_from_e_about_0066() -> None:
    r = aerodynamic_reach()
    assert r["ratio"][0.1] < 0.02 and r["ratio"][0.2] < 0.005
    # Not for every e < 0.1: at e = 0.05 a tenth of the perigee value remains at 60 deg.
    assert r["ratio"][0.05] > 0.05
    assert 0.06 < r["e_negligible_from"] < 0.07


def test_fig9_fig10_damping_claims() -> None:
    r = damped_responses(orbits=6.0)
    ag = r["agrees"]
    assert ag["undamped_does_not_settle"] and ag["final_state_is_equilibrium"]
    assert ag["worst_case_within_three_orbits"] and ag["large_motion_within_two_orbits"]
    assert ag["elliptic_roll_damped_completely"] and ag["elliptic_limit_cycle_grows_with_e"]
    # Disagreement with the paper: in elliptic orbits the limit cycle takes longer than one
    # orbit to settle to 0.02 rad with (tau_max)_p = 2 and mu = 1-2.
    assert not ag["elliptic_time_index_below_one_orbit"]

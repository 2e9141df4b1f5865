"""The atmosphere model (Eqs. 16-22, 27), the equilibrium (Eq. 23), parameters (Eqs. 19, 20, 26)."""

import copy
import math
import pickle

import numpy as np
import pytest

from gym_libration import LibrationParams
from gym_libration.checks import InputError
from gym_libration.dynamics import derivatives, equilibrium_pitch, equilibrium_pitch_printed
from gym_libration.orbit import b_fe, tau_max
from gym_libration.params import (
    EARTH_RADIUS_KM,
    PAPER_PERIGEE_ALT_KM,
    b_fp_from_physical,
    c1_from_K,
    tau_max_from_physical,
)


def test_b_fe_is_b_fp_at_perigee_and_in_circular_orbit():
    p = LibrationParams(K=0.5, e=0.1, B_fp=0.3).as_array()
    assert b_fe(0.0, p) == pytest.approx(0.3, rel=1e-14)
    pc = LibrationParams(K=0.5, e=0.0, B_fp=0.3).as_array()
    for th in np.linspace(-3, 3, 13):
        assert b_fe(th, pc) == 0.3


def test_b_fe_matches_density_speed_rate_ratio():
    """B_fE/B_fp = ρ/ρ_p · v²/v_p² · θ̇_p²/θ̇² from Kepler's laws (independent derivation)."""
    params = LibrationParams(K=0.5, e=0.08, B_fp=1.0, n=-5.5, perigee_alt_km=250.0)
    p = params.as_array()
    R = EARTH_RADIUS_KM
    rp = R + 250.0
    a = rp / (1 - 0.08)
    mu = 398600.4418
    for th in np.linspace(-math.pi, math.pi, 9):
        r = a * (1 - 0.08**2) / (1 + 0.08 * math.cos(th))
        rho = ((r - R) / (rp - R)) ** -5.5
        v2 = mu * (2 / r - 1 / a)
        h_ang = math.sqrt(mu * a * (1 - 0.08**2))
        thdot2 = (h_ang / r**2) ** 2
        vp2, thdotp2 = mu * (2 / rp - 1 / a), (h_ang / rp**2) ** 2
        expected = rho * v2 / vp2 * thdotp2 / thdot2
        assert b_fe(th, p) == pytest.approx(expected, rel=1e-10)


def test_tau_max_follows_b_fe():
    p = LibrationParams(K=0.5, e=0.1, B_fp=0.2, tau1_max=2.0, tau2_max=1.5).as_array()
    t1, t2 = tau_max(1.0, p)
    ratio = b_fe(1.0, p) / 0.2
    assert t1 == pytest.approx(2.0 * ratio) and t2 == pytest.approx(1.5 * ratio)


def test_aerodynamic_torque_small_away_from_perigee():
    p = LibrationParams(K=1.0, e=0.1, B_fp=1.0).as_array()
    assert b_fe(math.radians(60), p) < 0.05 * b_fe(0.0, p)


def test_printed_equilibrium_equals_exact_root_in_circular_orbit():
    # The printed Eq. 23 is the root of Eq. 21 when e = 0: check the residual of the equations
    # of motion (the compiled right-hand side, not the formula itself) at the equilibrium.
    for K, B in [(1.0, 0.1), (0.5, 0.5), (0.25, 1.0)]:
        params = LibrationParams(K=K, e=0.0, B_fp=B)
        p = params.as_array()
        for th in (0.0, 1.0, -2.0):
            psi = equilibrium_pitch_printed(th, p)
            assert abs(psi) > 1e-3  # the drag moves it: a zero angle would not be a root
            dpsi, ddpsi, dphi, ddphi = derivatives(th, psi, 0.0, 0.0, 0.0, p, 0.0, 0.0)
            assert abs(ddpsi) < 1e-14 and dpsi == 0.0 and dphi == 0.0 and ddphi == 0.0
            # Eq. 21 at rest, written out: 3K sinψ cosψ + B_f cosψ (cosψ + C1 sinψ) = 0
            res = (3 * K * math.sin(psi) * math.cos(psi)
                   + B * math.cos(psi) * (math.cos(psi) + params.C1 * math.sin(psi)))
            assert abs(res) < 1e-14
            assert equilibrium_pitch(th, p) == pytest.approx(psi, abs=1e-15)
            off = derivatives(th, psi + 1e-3, 0.0, 0.0, 0.0, p, 0.0, 0.0)[1]
            assert abs(off) > 1e-4  # the residual check can fail: a wrong angle is visible


def test_exact_equilibrium_is_the_quasi_static_root():
    params = LibrationParams(K=0.5, e=0.15, B_fp=0.4)
    p = params.as_array()
    for th in np.linspace(-3, 3, 25):
        psi = equilibrium_pitch(th, p)
        res = (3 * 0.5 * math.sin(psi) * math.cos(psi)
               + b_fe(th, p) * (1 + 0.15 * math.cos(th)) * math.cos(psi)
               * (math.cos(psi) + params.C1 * math.sin(psi)) - 2 * 0.15 * math.sin(th))
        assert abs(res) < 1e-13
    assert abs(equilibrium_pitch(1.0, p) - equilibrium_pitch_printed(1.0, p)) > 1e-4


def test_worked_example_tau_max():
    tau = tau_max_from_physical(rho_p=3.0e-13, perigee_alt_km=PAPER_PERIGEE_ALT_KM,
                                flap_area=9.0, n_flaps=2, C_L_max=0.2, arm=5.0, I=600.0,
                                units="imperial")
    assert tau == pytest.approx(2.17, abs=0.01)
    si = tau_max_from_physical(rho_p=3.0e-13 * 14.59390294 / 0.3048**3,
                               perigee_alt_km=PAPER_PERIGEE_ALT_KM, flap_area=9 * 0.3048**2,
                               n_flaps=2, C_L_max=0.2, arm=5 * 0.3048,
                               I=600 * 14.59390294 * 0.3048**2)
    assert si == pytest.approx(tau, rel=1e-12)


def test_b_fp_from_eq19_and_from_physical():
    b = b_fp_from_physical(rho_p=3.0e-13, C_D=2.0, eps=0.5, D0=3.0, L0=10.0, I=600.0,
                           units="imperial")
    r_ft = (EARTH_RADIUS_KM + 321.87) * 1e3 / 0.3048
    assert b == pytest.approx(3.0e-13 * 2.0 * 0.5 * 3.0 * 10.0 * r_ft**2 / 1200.0, rel=1e-9)
    params = LibrationParams.from_physical(K=0.8, e=0.05, rho_p=3.0e-13, C_D=2.0, eps=0.5,
                                           D0=3.0, L0=10.0, I=600.0, flap_area=9.0,
                                           C_L_max=0.2, arm=5.0, units="imperial")
    assert params.B_fp == pytest.approx(b) and params.C1 == pytest.approx(math.pi * 3 / 40)
    assert params.tau1_max == pytest.approx(2.17, abs=0.01)


PHYSICAL = dict(K=0.8, e=0.05, rho_p=3.0e-13, C_D=2.0, eps=0.5, D0=3.0, L0=10.0, I=600.0,
                units="imperial")


@pytest.mark.parametrize(("flaps", "match"), [
    ({"C_L_max": 0.3}, r"flap data \['C_L_max'\] .* only with \['flap_area', 'arm'\]"),
    ({"arm": 5.0, "n_flaps": 3}, r"only with \['flap_area'\]"),
    ({"flap_area": 9.0}, r"only with \['arm'\]"),
    ({"flap_area": 9.0, "arm": 5.0, "tau1_max": 3.0}, r"\['tau1_max'\] and the flap data"),
    ({"flap_area": 9.0, "arm": 5.0, "n_flaps": 2.5}, r"n_flaps=2.5 must be a whole number"),
])
def test_from_physical_refuses_flap_data_it_would_drop_or_override(flaps, match):
    """Flap data without the area or the arm set no bound (0.5.6 dropped them silently, and
    took an arm of 1 ft when only the area was given); a per-axis bound beside flap data was
    kept on its axis only; a fractional flap count scaled Eq. 26."""
    with pytest.raises(InputError, match=match):
        LibrationParams.from_physical(**PHYSICAL, **flaps)
    both = LibrationParams.from_physical(**PHYSICAL, flap_area=9.0, arm=5.0, n_flaps=3)
    assert both.tau1_max == both.tau2_max == pytest.approx(1.5 * 2.174, rel=1e-3)
    assert LibrationParams.from_physical(**PHYSICAL, tau1_max=3.0).tau1_max == 3.0


def test_c1_from_K():
    assert c1_from_K(1.0) == 0.0
    assert c1_from_K(0.5) == pytest.approx(math.pi * math.sqrt(0.5 / 18))
    assert LibrationParams(K=0.5).C1 == pytest.approx(c1_from_K(0.5))
    assert LibrationParams(K=0.5).replace(K=1.0).C1 == 0.0


@pytest.mark.parametrize("path", ["method", "dataclasses.replace", "copy", "init", "to_dict"])
def test_derived_c1_follows_K_on_every_construction_path(path):
    """0.3.0 kept the stale C1 = 0.5236 of K = 0.5 through dataclasses.replace (0.2081 built
    fresh), and the satellite tumbled where the fresh one did not."""
    import dataclasses

    p = LibrationParams(K=0.5, e=0.05, B_fp=0.3)
    q = {"method": lambda: p.replace(K=0.9),
         "dataclasses.replace": lambda: dataclasses.replace(p, K=0.9),
         "copy": lambda: copy.copy(p).replace(K=0.9),
         "init": lambda: LibrationParams(**dict(vars(p), K=0.9)),
         "to_dict": lambda: LibrationParams(**dict(p.to_dict(), K=0.9))}[path]()
    fresh = LibrationParams(K=0.9, e=0.05, B_fp=0.3)
    assert q.C1 == pytest.approx(0.2081, abs=1e-4) and q == fresh
    np.testing.assert_array_equal(q.as_array(), fresh.as_array())
    assert q.replace(K=0.5).C1 == pytest.approx(0.5236, abs=1e-4)  # and back


@pytest.mark.parametrize("clone", [copy.copy, copy.deepcopy, lambda p: pickle.loads(pickle.dumps(p))])
def test_copy_and_pickle_keep_C1_derived_or_given(clone):
    derived = clone(LibrationParams(K=0.5, e=0.05))
    assert derived == LibrationParams(K=0.5, e=0.05)
    assert derived.replace(K=0.9).C1 == LibrationParams(K=0.9).C1  # still derived
    given = clone(LibrationParams(K=0.5, C1=0.1))
    assert given.C1 == 0.1 and given.replace(K=0.9).C1 == 0.1  # a given C1 is kept


def test_a_c1_the_caller_passes_is_kept_even_one_read_from_another_set():
    """0.3.0 gave C1 = 0.5236 (derived from K = 0.5) for the 0.2081 passed in: the value read
    from another parameter set carried its 'derived' marker."""
    import dataclasses

    c1 = LibrationParams(K=0.9).C1
    assert type(c1) is float and c1 == pytest.approx(0.2081, abs=1e-4)
    p = LibrationParams(K=0.5, C1=c1)
    assert p.C1 == c1 and p.to_dict()["C1"] == c1
    assert p.replace(K=0.7).C1 == c1 and dataclasses.replace(p, K=0.7).C1 == c1  # kept
    assert pickle.loads(pickle.dumps(p)).C1 == c1


def test_to_dict_is_plain_and_rebuilds_derived_or_given_c1():
    import json

    import yaml

    derived, given = LibrationParams(K=0.5), LibrationParams(K=0.5, C1=0.1)
    for p in (derived, given):
        d = p.to_dict()
        assert all(type(v) in (float, str, type(None)) for v in d.values()), d
        assert yaml.safe_load(yaml.safe_dump(d)) == d == json.loads(json.dumps(d))
        assert LibrationParams(**d) == p
    assert derived.to_dict()["C1"] is None and given.to_dict()["C1"] == 0.1
    assert LibrationParams(**dict(given.to_dict(), K=0.9)).C1 == 0.1


@pytest.mark.parametrize("field,value,fragment", [
    ("K", 0.0, "K=0.0 is outside the allowed range (0, 1]"),
    ("K", 1.5, "K=1.5 is outside the allowed range (0, 1]"),
    ("e", 1.0, "e=1.0 is outside the allowed range [0, 1)"),
    ("e", -0.1, "e=-0.1"),
    ("B_fp", -1.0, "B_fp=-1.0"),
    ("n", 1.0, "n=1.0"),
    ("perigee_alt_km", 0.0, "perigee_alt_km=0.0"),
    ("tau1_max", -2.0, "tau1_max=-2.0"),
    ("K", float("nan"), "K=nan must be a finite number"),
    ("e", float("inf"), "e=inf must be a finite number"),
    ("K", "abc", "K must be a real number"),
    ("lift_curve", "cubic", "lift_curve must be one of"),
])
def test_parameter_validation_names_field_and_range(field, value, fragment):
    with pytest.raises(ValueError) as err:
        LibrationParams(**{field: value})
    assert fragment in str(err.value)


def test_parameters_are_frozen_and_replace_validates():
    p = LibrationParams(K=0.9)
    with pytest.raises(AttributeError):
        p.K = 0.5
    with pytest.raises(ValueError, match="unknown parameter"):
        p.replace(Q=1)
    with pytest.raises(ValueError, match="e=2.0"):
        p.replace(e=2.0)

"""Damping metrics on constructed signals: decay, limit cycle, never settling, tumbling."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gym_libration.defaults import TOL
from gym_libration.dynamics import equilibrium_pitch_array
from gym_libration.metrics import (
    control_effort,
    damping_metrics,
    damping_time,
    residual_amplitude,
)
from gym_libration.params import LibrationParams

N = 120  # samples per orbit (3 deg)
ELLIPTIC = LibrationParams(K=0.9, e=0.05, B_fp=0.1)
CIRCULAR = LibrationParams(K=0.9, e=0.0, B_fp=0.1)


def _theta(orbits: int) -> np.ndarray:
    return np.arange(orbits * N + 1) * (2 * math.pi / N)


def _states(theta: np.ndarray, params: LibrationParams, dev: np.ndarray) -> np.ndarray:
    """States whose deviation from the equilibrium (ψ_e, 0, 0, 0) is ``dev`` (M+1, 4)."""
    x = dev.copy()
    x[:, 0] += equilibrium_pitch_array(theta, params.as_array())
    return x


def test_exponential_decay_settles_when_the_envelope_enters_the_band():
    th = _theta(10)
    lam = 0.5  # envelope A exp(-lam θ)
    env = 0.8 * np.exp(-lam * th)
    dev = np.column_stack([env * np.cos(3 * th), 0 * th, env * np.sin(2 * th), 0 * th])
    x = _states(th, CIRCULAR, dev)
    t = damping_time(th, x, CIRCULAR)
    # The band is entered for good once |dev| < 0.02 everywhere afterwards; the envelope
    # crosses 0.02 at θ* = ln(0.8/0.02)/λ, the last excursion above the band lies just before.
    theta_star = math.log(0.8 / 0.02) / lam
    assert t <= (theta_star + 2 * math.pi / N) / (2 * math.pi) + 1e-9
    assert t > theta_star / (2 * math.pi) - 0.1
    # rates too: the same decay on the rates is caught by rate_tol
    dev2 = dev.copy()
    dev2[:, 1] = 2.0 * env * np.sin(3 * th)
    assert damping_time(th, _states(th, CIRCULAR, dev2), CIRCULAR) > t


def test_limit_cycle_in_an_elliptic_orbit_is_settled_at_its_onset():
    th = _theta(10)
    cycle = 0.1 * np.sin(th)  # 2π-periodic forced response
    transient = np.where(th < 2 * 2 * math.pi, 0.5 * np.sin(1.7 * th) * (1 - th / (4 * math.pi)), 0)
    dev = np.column_stack([cycle + transient, 0.1 * np.cos(th), 0 * th, 0 * th])
    x = _states(th, ELLIPTIC, dev)
    t = damping_time(th, x, ELLIPTIC)
    assert 1.5 < t <= 2.0 + 1e-9
    rp, rf = residual_amplitude(th, x, ELLIPTIC)
    assert rp == pytest.approx(0.1, abs=1e-3)
    assert rf == 0.0


def test_the_same_limit_cycle_in_a_circular_orbit_is_not_damped():
    th = _theta(10)
    dev = np.column_stack([0.1 * np.sin(th), 0.1 * np.cos(th), 0 * th, 0 * th])
    assert damping_time(th, _states(th, CIRCULAR, dev), CIRCULAR) == math.inf
    small = dev * 0.1  # inside the band: the equilibrium within the tolerances
    assert damping_time(th, _states(th, CIRCULAR, small), CIRCULAR) == 0.0


def test_motion_that_never_settles_is_infinite():
    th = _theta(10)
    quasi = np.column_stack([0.3 * np.sin(math.sqrt(2.7) * th), 0 * th,
                             0.2 * np.sin(math.sqrt(3.7) * th), 0 * th])
    assert damping_time(th, _states(th, ELLIPTIC, quasi), ELLIPTIC) == math.inf
    # 2π-periodic shape, but still decaying by more than tol over the last orbit
    slow = np.column_stack([np.exp(-0.02 * th) * (1 + 0.3 * np.sin(th)), 0 * th, 0 * th, 0 * th])
    assert damping_time(th, _states(th, ELLIPTIC, slow), ELLIPTIC) == math.inf


def test_tumbling_is_infinite_and_has_no_residual():
    th = _theta(3)
    x = _states(th, ELLIPTIC, np.zeros((th.size, 4)))
    assert damping_time(th, x, ELLIPTIC) == 0.0
    assert damping_time(th, x, ELLIPTIC, tumbled=True) == math.inf
    assert residual_amplitude(th, x, ELLIPTIC, tumbled=True) == (math.inf, math.inf)
    # a tumbled trajectory may be shorter than an orbit
    m = damping_metrics(th[:10], x[:10], np.zeros((9, 2)), ELLIPTIC, tumbled=True)
    assert m.tumbled and not m.settled
    assert m.to_dict()["damping_time_orbits"] is None
    # NaN samples (a batch member after its tumble) count as not settled
    x2 = x.copy()
    x2[50:] = np.nan
    assert damping_time(th, x2, ELLIPTIC) == math.inf


def test_control_effort_integrates_absolute_torques_over_true_anomaly():
    th = _theta(2)
    u = np.column_stack([np.full(th.size - 1, -0.5), np.full(th.size - 1, 0.25)])
    assert control_effort(th, u) == pytest.approx(0.75 * 2 * 2 * math.pi)
    u[100:] = np.nan  # after a tumble
    assert control_effort(th, u) == pytest.approx(0.75 * 100 * 2 * math.pi / N)


def test_tolerances_matter():
    th = _theta(10)
    dev = np.column_stack([0.03 * np.exp(-0.2 * th), 0 * th, 0 * th, 0 * th])
    x = _states(th, ELLIPTIC, dev)
    assert damping_time(th, x, ELLIPTIC, tol=0.05) == 0.0
    assert damping_time(th, x, ELLIPTIC, tol=0.001) > damping_time(th, x, ELLIPTIC, tol=0.01)


@pytest.mark.parametrize("theta, states, match", [
    (np.linspace(0, 1, 5), np.zeros((5, 4)), "whole number"),
    (np.array([0.0, 0.1, 0.3]), np.zeros((3, 4)), "evenly spaced"),
    (_theta(2), np.zeros((10, 4)), "shape"),
    (_theta(2)[:50], np.zeros((50, 4)), "one full orbit"),
])
def test_bad_inputs_raise(theta, states, match):
    with pytest.raises(ValueError, match=match):
        damping_time(theta, states, ELLIPTIC)


def test_bad_tolerance_and_torque_shape_raise():
    th = _theta(2)
    with pytest.raises(ValueError, match="tol"):
        damping_time(th, np.zeros((th.size, 4)), ELLIPTIC, tol=0.0)
    with pytest.raises(ValueError, match="torques"):
        control_effort(th, np.zeros((th.size, 2)))


@settings(deadline=None)
@given(seed=st.integers(0, 2**32 - 1), entered=st.integers(0, 4 * N),
       tol=st.floats(1e-3, 0.1), rate_tol=st.floats(1e-3, 0.1), e=st.sampled_from([0.0, 0.05]))
def test_motion_held_within_half_the_band_of_its_reference_is_settled_by_then(
        seed, entered, tol, rate_tol, e):
    """The reward's band at half the metric's (``band_tol`` = tol/2, the 0.5.3 probes'):
    a motion that stays within tol/2 of a 2π-periodic reference from sample ``entered`` on,
    however it moves inside (any sequence, here random), differs by at most tol from itself
    an orbit later, and for e = 0 from the equilibrium, so the metric settles it by then."""
    rng = np.random.default_rng(seed)
    p = LibrationParams(K=0.9, e=e, B_fp=0.1)
    th = _theta(6)
    ref = np.column_stack([0.1 * np.sin(th), 0.1 * np.cos(th), 0 * th, 0 * th]) * (e > 0)
    half = np.array([tol, rate_tol, tol, rate_tol]) / 2
    dev = ref + rng.uniform(-1.0, 1.0, (th.size, 4)) * half
    dev[:entered] = ref[:entered] + 0.5  # outside the band before
    t = damping_time(th, _states(th, p, dev), p, tol=tol, rate_tol=rate_tol)
    assert t <= entered / N + 1e-12


def test_a_chatter_inside_the_band_but_wider_than_it_peak_to_peak_is_not_settled():
    """Why the reward's band is half the metric's: a roll that chatters at ±0.75 tol about
    the circular equilibrium, never 2π-periodic, is inside the band at every sample, yet an
    orbit apart it differs by up to 1.5 tol, so the metric never calls it settled."""
    th = _theta(10)
    chatter = 0.75 * TOL * np.sign(np.sin(math.sqrt(41.0) * th))
    dev = np.column_stack([0 * th, 0 * th, chatter, 0 * th])
    assert np.all(np.abs(dev) <= TOL)
    assert damping_time(th, _states(th, CIRCULAR, dev), CIRCULAR) == math.inf
    assert damping_time(th, _states(th, CIRCULAR, dev / 2), CIRCULAR) < math.inf  # p2p 0.75 tol

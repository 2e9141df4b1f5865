"""simulate(): batch equals single members, per-member parameters, control laws, bad input."""

import numpy as np
import pytest

from gym_libration import PD, FixedDeflection, LibrationParams, Proportional, simulate
from gym_libration.dynamics import equilibrium_pitch


@pytest.mark.parametrize("method", ["rk4", "abm4"])
@pytest.mark.parametrize("law", [None, Proportional(1.5, 0.7), PD(1.0, 2.0, 0.5, 1.0)])
def test_batch_equals_single_member_by_member(method, law):
    params = LibrationParams(K=0.8, e=0.07, B_fp=0.2)
    rng = np.random.default_rng(0)
    X = np.zeros((300, 4))
    X[:, 1], X[:, 3] = rng.uniform(-2, 2, 300), rng.uniform(-2, 2, 300)
    batch = simulate(params, X, orbits=3, controller=law, method=method, store_history=True)
    assert batch.tumbled.any() and not batch.tumbled.all()
    for i in range(0, 300, 29):
        one = simulate(params, X[i], orbits=3, controller=law, method=method)
        n = len(one.states)
        np.testing.assert_array_equal(one.states, batch.states[i, :n])
        np.testing.assert_array_equal(one.torques, batch.torques[i, :n - 1])
        assert one.tumbled == batch.tumbled[i]
        assert one.tumble_axis == batch.tumble_axis[i]
        np.testing.assert_array_equal(one.final_state, batch.final_state[i])
        if one.tumbled:
            assert np.all(np.isnan(batch.states[i, n:]))


def test_batch_of_parameter_sets_and_no_history():
    plist = [LibrationParams(K=k, e=e, B_fp=b) for k, e, b in [(1, 0, 0), (0.5, 0.1, 0.3),
                                                               (0.7, 0.05, 0.0)]]
    X = np.tile([0.0, 0.8, 0.0, 0.5], (3, 1))
    batch = simulate(plist, X, orbits=2, store_history=False, theta0=[0.0, 0.5, 1.0])
    assert batch.states is None and batch.torques is None
    for i, p in enumerate(plist):
        one = simulate(p, X[i], orbits=2, theta0=[0.0, 0.5, 1.0][i])
        np.testing.assert_array_equal(one.final_state, batch.final_state[i])
    # the default: history for a single state, none for a batch (opt-in, store_history=True)
    default = simulate(plist, X, orbits=2, theta0=[0.0, 0.5, 1.0])
    assert default.states is None and default.torques is None
    np.testing.assert_array_equal(default.final_state, batch.final_state)
    assert simulate(plist[0], X[0], orbits=2, store_history=False).states.shape == (241, 4)
    assert simulate(plist, X, orbits=2, store_history=True).states.shape == (3, 241, 4)


def test_proportional_law_torques_saturate_at_tau_max():
    params = LibrationParams(K=1.0, tau1_max=0.5, tau2_max=0.3)
    traj = simulate(params, [0.0, 1.0, 0.0, 1.0], orbits=2, controller=Proportional(2.0, 2.0))
    u = traj.torques
    np.testing.assert_allclose(u[0], [-0.5, -0.3])
    assert np.all(np.abs(u[:, 0]) <= 0.5 + 1e-15) and np.all(np.abs(u[:, 1]) <= 0.3 + 1e-15)
    small = np.abs(traj.states[:-1, 1]) < 0.1
    np.testing.assert_allclose(u[small, 0], -2.0 * traj.states[:-1, 1][small], rtol=1e-12)


def test_proportional_control_damps_and_none_does_not():
    params = LibrationParams(K=1.0)
    x0 = [0.0, 1.0, 0.0, 1.0]
    free = simulate(params, x0, orbits=5)
    damped = simulate(params, x0, orbits=5, controller=Proportional(1.0, 1.0))
    last = slice(-120, None)
    assert np.max(np.abs(free.states[last])) > 0.3
    assert np.max(np.abs(damped.states[last])) < 1e-3


def test_pd_law_acts_about_moving_equilibrium():
    params = LibrationParams(K=0.9, e=0.0, B_fp=0.3)
    psi_e = equilibrium_pitch(0.0, params.as_array())
    traj = simulate(params, [psi_e, 0.0, 0.0, 0.0], orbits=1, controller=PD(5.0, 0.0, 5.0, 0.0))
    assert np.max(np.abs(traj.torques)) < 1e-12


def test_callable_controller_matches_builtin_law():
    params = LibrationParams(K=0.8, e=0.05, B_fp=0.1)
    a = simulate(params, [0.0, 1.0, 0.1, 0.5], orbits=1, controller=FixedDeflection(0.4, -0.3))
    b = simulate(params, [0.0, 1.0, 0.1, 0.5], orbits=1, controller=lambda th, x, p: (0.4, -0.3))
    np.testing.assert_allclose(a.states, b.states, atol=1e-15)
    with pytest.raises(ValueError, match="non-finite deflection"):
        simulate(params, [0.0, 1.0, 0.1, 0.5], orbits=1, controller=lambda th, x, p: (np.nan, 0))


def test_dop853_controlled_agrees_with_rk4():
    params = LibrationParams(K=0.8, e=0.05, B_fp=0.1)
    x0 = [0.0, 1.0, 0.1, 0.5]
    a = simulate(params, x0, orbits=1, controller=Proportional(1.0, 1.0), step_deg=1.0)
    b = simulate(params, x0, orbits=1, controller=Proportional(1.0, 1.0), step_deg=1.0,
                 method="dop853")
    np.testing.assert_allclose(a.states, b.states, atol=1e-7)


@pytest.mark.parametrize("kwargs,fragment", [
    ({"initial_state": [0, 1, 0]}, "initial_state must have shape"),
    ({"initial_state": [0, np.nan, 0, 0]}, "initial_state must be finite: dpsi0 is not"),
    ({"orbits": 0}, "orbits=0 is outside"),
    ({"orbits": np.inf}, "orbits=inf must be a finite number"),
    ({"step_deg": 0}, "step_deg=0 is outside"),
    ({"step_deg": 120}, "step_deg=120 is outside"),
    ({"method": "euler"}, "method must be one of"),
    ({"controller": "pid"}, "controller must be"),
    ({"theta0": np.nan}, "theta0=nan must be a finite number"),
    ({"initial_state": np.zeros((0, 4))}, "with N >= 1 [psi, dpsi, phi, dphi], got shape (0, 4)"),
    ({"orbits": 0.001}, "orbits=0.001 is not a whole number of steps of step_deg=3.0"),
    ({"orbits": 1, "step_deg": 7}, "orbits=1.0 is not a whole number of steps of step_deg=7.0"),
])
def test_simulate_bad_input(kwargs, fragment):
    args = {"params": LibrationParams(), "initial_state": [0, 1, 0, 0], "orbits": 1}
    args.update(kwargs)
    with pytest.raises(ValueError) as err:
        simulate(**args)
    assert fragment in str(err.value)


def test_gain_validation():
    with pytest.raises(ValueError, match="mu1=-1.0"):
        Proportional(-1.0, 1.0)
    with pytest.raises(ValueError, match="kd2=nan"):
        PD(1, 1, 1, float("nan"))


@pytest.mark.parametrize("a1,a2,name", [(float("nan"), 0.0, "a1=nan"), (0.0, float("inf"), "a2=inf"),
                                        (float("-inf"), 0.0, "a1=-inf")])
def test_fixed_deflection_refuses_non_finite(a1, a2, name):
    """0.3.0 accepted FixedDeflection(nan, 0) and applied a full -1 deflection (torque -2)."""
    with pytest.raises(ValueError, match=f"{name} must be a finite number"):
        FixedDeflection(a1, a2)
    tr = simulate(LibrationParams(), [0, 0, 0, 0], orbits=1, controller=FixedDeflection(3.0, -0.5))
    np.testing.assert_allclose(tr.torques[0], [2.0, -1.0])  # finite values are clipped to [-1, 1]


def test_abm4_with_a_python_callable_is_refused_not_run_as_rk4():
    import gym_libration as gl

    def law(theta, x, p):
        return (0.0, 0.0)

    with pytest.raises(ValueError, match="method='abm4' is not available with a Python callable"):
        gl.simulate(gl.LibrationParams(), [0.1, 0.0, 0.0, 0.0], 1, controller=law, method="abm4")
    tr = gl.simulate(gl.LibrationParams(), [0.1, 0.0, 0.0, 0.0], 1, controller=law, method="rk4")
    assert tr.method == "rk4"


@pytest.mark.parametrize("method,law", [
    ("dop853", FixedDeflection(0.3, -0.2)),
    ("rk4", lambda th, x, p: (0.3, -0.2)),
    ("dop853", lambda th, x, p: (0.3, -0.2)),
])
def test_batch_slow_paths_with_and_without_history(method, law):
    """A batch through DOP853 or a Python callable, with and without its history (0.3.0 raised
    IndexError without), equals its members run alone and the compiled RK4 law."""
    params = LibrationParams(K=0.8, e=0.05, B_fp=0.1)
    X = np.array([[0.0, 0.5, 0.0, 0.3], [0.1, 1.0, 0.0, -0.5], [0.0, 0.4, 0.0, 3.0]])
    bare = simulate(params, X, orbits=1, controller=law, method=method)
    full = simulate(params, X, orbits=1, controller=law, method=method, store_history=True)
    assert bare.states is None and full.states.shape == (3, 121, 4)
    np.testing.assert_array_equal(bare.final_state, full.final_state)
    np.testing.assert_array_equal(bare.tumbled, full.tumbled)
    assert bare.tumbled.tolist() == [False, False, True]
    for i in range(3):
        one = simulate(params, X[i], orbits=1, controller=law, method=method)
        np.testing.assert_array_equal(one.final_state, bare.final_state[i])
        assert one.steps == bare.steps[i]
    compiled = simulate(params, X, orbits=1, controller=FixedDeflection(0.3, -0.2), method="rk4")
    tol = 0 if method == "rk4" else 1e-5  # the same RK4 steps; DOP853 converged inside each
    np.testing.assert_allclose(bare.final_state[:2], compiled.final_state[:2], atol=tol)
    np.testing.assert_allclose(bare.final_state[2], compiled.final_state[2], atol=100 * tol)
    np.testing.assert_array_equal(bare.steps, compiled.steps)

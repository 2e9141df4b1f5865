"""RK4 and ABM4 converge at 4th order against scipy's DOP853."""

import numpy as np
import pytest

from gym_libration import LibrationParams, simulate


@pytest.mark.parametrize("method", ["rk4", "abm4"])
@pytest.mark.parametrize("e,B", [(0.0, 0.1), (0.1, 0.2)])
def test_fourth_order_convergence(method, e, B):
    params = LibrationParams(K=0.8, e=e, B_fp=B)
    x0 = [0.0, 0.6, 0.1, 0.5]
    ref = simulate(params, x0, orbits=2, step_deg=4.0, method="dop853", rtol=1e-13, atol=1e-14)
    errors = []
    for step in (4.0, 2.0, 1.0):
        traj = simulate(params, x0, orbits=2, step_deg=step, method=method)
        stride = round(4.0 / step)
        errors.append(np.max(np.abs(traj.states[::stride] - ref.states)))
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(orders > 3.6), (errors, orders)
    assert np.all(orders < 4.6), (errors, orders)


def test_dop853_is_accurate_reference():
    params = LibrationParams(K=0.8, e=0.1, B_fp=0.2)
    x0 = [0.0, 0.6, 0.1, 0.5]
    a = simulate(params, x0, orbits=2, step_deg=8.0, method="dop853", rtol=1e-13, atol=1e-14)
    b = simulate(params, x0, orbits=2, step_deg=8.0, method="dop853", rtol=1e-10, atol=1e-11)
    assert np.max(np.abs(a.states - b.states)) < 1e-8

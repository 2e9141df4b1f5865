"""Minimum-time damping by trajectory optimization: the physical limit on every scenario.

For one scenario this module finds the open-loop flap-deflection sequence ``a_k ∈ [−1, 1]²``,
piecewise constant over the environment's control interval (3° of true anomaly, torque
``u_i = τ_i,max(θ) L(a_i)``, Eqs. 25–27, exactly as the env applies it), that brings the
satellite into the damping band of :func:`gym_libration.metrics.damping_time` in the fewest
control intervals and keeps it there.

Problem (discrete, direct single shooting over the control grid ``θ_k = θ0 + k h``)::

    minimise s  over  a_0 … a_{N−1},   N = s + L   (L = one orbit, 120 intervals)
    subject to  x_{k+1} = F(θ_k, x_k, a_k)              (one RK4 step of Eqs. 21, 5b)
                |x_k − r_k| ≤ 0.9 · band   for s ≤ k < N  (band = tol, rate_tol of the metric)
                |x_N − r_N| ≤ 1e-3 · band                  (on the reference at the end)
                |ψ_k|, |φ_k| ≤ π/2 − 0.1                    (no tumbling on the way)

where ``r_k`` is the reference motion the metric settles on: the equilibrium ``(ψ_e, 0, 0, 0)``
for ``e = 0``; for ``e > 0`` the periodic motion of the *hold* law that runs after the sequence
(``hold="none"``: the forced periodic solution of the uncontrolled satellite; ``hold="pd"``:
the limit cycle of the tuned PD law). Ending on the reference and handing over to the hold law
keeps the satellite there to the horizon, which the replay verifies. For a fixed ``s`` the
constraints form a bounded nonlinear least-squares feasibility problem (hinge residuals);
feasibility is monotone in ``s`` (a sequence feasible for ``s`` followed by one step of the hold
law is feasible for ``s + 1``), so ``s`` is found by bisection between 0 and the tuned PD's
damping time, warm-started from the PD's own deflections and from the last feasible sequence
compressed in time. The local solver can miss a feasible ``s``: the result is an *achievable*
time (an upper bound on the true minimum), never an optimistic one.

Why compiled single shooting and not CasADi + IPOPT: the equations of motion exist once, in
the compiled :func:`gym_libration.dynamics.rhs`. A CasADi model would be a second, symbolic
copy, and a ``casadi.Callback`` around the propagator would still need the Jacobian from us.
With four states and two controls the Jacobian is cheap to build exactly for the discrete map:
the compiled :func:`.shooting.shoot` takes the project's :func:`gym_libration.integrators.rk4_step`
for each interval and its 4×6 step Jacobian by central differences of that same step; the
residual gradients are chained through the map (adjoint and forward sweeps in :mod:`.shooting`),
never forming the Jacobian. The local solver
:func:`.shooting.lm_solve` is a projected Levenberg–Marquardt method, compiled as a whole: only the few
nonzero residual rows (the terminal offset and the samples outside the band) enter its small
dense minimum-norm system, deflections are kept in ``|a| ≤ 1`` by fixing those a step takes
past a bound, and it stops as soon as the iterate is feasible. No Python runs per iteration
(scipy's trust-region ``least_squares``, used before, spent ~90 % of a solve in its Python
loop and LSMR), and no casadi is needed.

Verify, do not trust: :func:`replay` runs the sequence through :func:`gym_libration.simulate`
(the project's propagator, same 3° zero-order hold), continues with the hold law to the
scenario's horizon, and measures :func:`gym_libration.metrics.damping_metrics`. The reported
bound is that replayed damping time.

Solved scenarios are cached as JSON in :func:`cache_dir` (``$GYM_LIBRATION_CACHE/optimal`` or
``~/.cache/gym_libration/optimal``), one file per scenario keyed by a SHA-256 of the scenario
fields, the solver settings and :data:`SOLVER_VERSION`.

The package, along the solver's parts: :mod:`.shooting` (compiled shooting of the control grid
and the compiled projected Levenberg–Marquardt solver), :mod:`.reference` (the motion a
solution settles on), :mod:`.solver` (:func:`minimum_time`: bisection, warm starts, the
classical policies' sequences, replay), :mod:`.cache` (scenarios, the on-disk cache, bounds)
and :mod:`.policy` (the cached sequences as the ``optimal`` SPEC).
"""

from .cache import (
    SCENARIO_HOLDS,
    SOLVER_VERSION,
    cache_dir,
    cached_bound,
    cached_result,
    optimal_bounds,
    scenario_key,
    solve_scenario,
)
from .policy import OptimalPolicy, policy_factory
from .reference import DEFAULT_PD, HOLDS, SOLVER_PD, default_law, reference_orbit
from .solver import (
    BAND_MARGIN,
    EXTRA_WARM,
    GUARD,
    LM_LAMBDA0,
    REFINE_NFEV,
    STATUSES,
    TERMINAL_TOL,
    OptimalResult,
    fallback_laws,
    minimum_time,
    policy_sequence,
    refine_sequence,
    replay,
)

__all__ = [
    "BAND_MARGIN",
    "DEFAULT_PD",
    "EXTRA_WARM",
    "GUARD",
    "HOLDS",
    "LM_LAMBDA0",
    "OptimalPolicy",
    "OptimalResult",
    "REFINE_NFEV",
    "SCENARIO_HOLDS",
    "SOLVER_VERSION",
    "SOLVER_PD",
    "STATUSES",
    "TERMINAL_TOL",
    "cache_dir",
    "cached_bound",
    "cached_result",
    "default_law",
    "fallback_laws",
    "minimum_time",
    "optimal_bounds",
    "policy_factory",
    "policy_sequence",
    "reference_orbit",
    "refine_sequence",
    "replay",
    "scenario_key",
    "solve_scenario",
]

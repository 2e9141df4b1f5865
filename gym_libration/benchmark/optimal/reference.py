"""The motion a minimum-time solution settles on (:mod:`gym_libration.benchmark.optimal`):
the reference motion for ``hold="none"``, the tuned PD's limit cycle for ``hold="pd"``.
"""

from __future__ import annotations

import numpy as np

from ... import defaults as D
from ...control import PD
from ...dynamics import equilibrium_pitch
from ...params import LibrationParams
from ...propagate import simulate
from ...reference import reference_motion, samples_per_orbit

#: Hold laws that may run after the optimal sequence (see the module docstring).
HOLDS = ("none", "pd")
#: A plain PD law (the start of the solver's extra warm starts, :data:`.solver.EXTRA_WARM`).
DEFAULT_PD = PD(kp1=1.0, kd1=1.5, kp2=1.0, kd2=1.5)
#: The solver's PD law: its warm start and its ``hold="pd"`` law. These are the gains of the
#: tuned PD of 0.3.0, frozen with :data:`.cache.SOLVER_VERSION` 4. Re-tuning the baselines
#: (``gym_libration/data/tuned_gains.json``) then changes neither the solver, nor its cache
#: keys, nor the shipped bounds.
SOLVER_PD = PD(kp1=9.034906627017262, kd1=7.332208023141199, kp2=3.4940744710395633,
               kd2=6.6141811651490645)


def default_law() -> PD:
    """The solver's PD law, :data:`SOLVER_PD` (the warm start and the ``hold="pd"`` law)."""
    return SOLVER_PD


def reference_orbit(params: LibrationParams, theta0: float, hold: str = "none",
                    hold_law: PD = DEFAULT_PD, step_deg: float = D.STEP_DEG) -> np.ndarray:
    """The periodic motion the damping metric settles on, one orbit sampled at ``θ0 + k h``.

    Returns (n, 4) ``[ψ, ψ', φ, φ']`` for ``k = 0 … n−1`` (n samples per orbit); sample ``k``
    of any trajectory on the control grid has phase ``k mod n``.

    * ``e = 0``: the equilibrium ``(ψ_e, 0, 0, 0)`` (Eq. 23, exact root) for either hold.
    * ``e > 0``, ``hold="none"``: the forced 2π-periodic solution of the uncontrolled
      satellite on the control grid, the env's reference motion
      (:func:`gym_libration.reference.reference_motion`, one definition).
    * ``e > 0``, ``hold="pd"``: the limit cycle of ``hold_law``, the steady state of a long
      closed-loop run from the equilibrium (checked periodic to 1e-10).
    """
    if hold not in HOLDS:
        raise ValueError(f"hold must be one of {HOLDS}, got {hold!r}")
    n = samples_per_orbit(step_deg)
    pa = params.as_array()
    if params.e == 0.0:
        ref = np.zeros((n, 4))
        ref[:, 0] = equilibrium_pitch(theta0, pa)
        return ref
    if hold == "none":
        ref = reference_motion(params, step_deg, theta0)
        if not ref.exists:
            raise ValueError(f"no forced periodic libration found for K={params.K}, "
                             f"e={params.e}, B_fp={params.B_fp} (past the fold of its branch)")
        return ref.states
    x = np.array([equilibrium_pitch(theta0, pa), 0.0, 0.0, 0.0])
    for _ in range(20):  # 10 orbits per round until periodic
        traj = simulate(params, x, 10.0, controller=hold_law, theta0=theta0, step_deg=step_deg)
        if traj.tumbled:
            raise ValueError(f"the hold law {hold_law} does not hold this satellite ({params})")
        last = traj.states[-n - 1:]
        x = traj.final_state.copy()
        if np.max(np.abs(last[-1] - last[0])) < 1e-10:
            return last[:n].copy()
    raise ValueError(f"the hold law {hold_law} has no periodic steady state for {params}")

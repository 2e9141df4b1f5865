"""Defaults of the libration environments, in one place (the env, the vector env, the scenario
files and the evaluation all read them).

Why these values (the README's "Environment" section repeats them):

* ``K = 0.9``: a slender axisymmetric satellite, the paper's usual case (``K ≤ 1``).
* ``e = 0.05``: a mildly elliptic low orbit, so the moving equilibrium ``ψ_e(θ)`` and the
  orbit-varying flap authority (Eq. 27) matter, while the orbit stays near-Earth.
* ``B_fp = 0.1``: a small aerodynamic coefficient at perigee, within the paper's Fig. 9 range.
* ``n = −6``, perigee 321.87 km (200 miles): the paper's atmosphere and altitude.
* ``τ_max = 2`` at perigee on both axes: the paper's worked example (Eq. 26, "about 2.0").
* control interval 3° of true anomaly: the paper's integration step (120 decisions per orbit).
* 5-orbit episodes: the paper damps within 3 orbits (Fig. 9); 5 leaves room to see settling.
* disturbance ``ψ0', φ0' ~ U[−1.5, 1.5]`` at perigee from the equilibrium: the paper's
  impulsive disturbances reach 2.0; 1.5 keeps most episodes recoverable with ``τ_max = 2``.
"""

from __future__ import annotations

from .params import PAPER_PERIGEE_ALT_KM

#: Physical parameters of ``Libration-v0`` (keyword names of the env).
K = 0.9
E = 0.05
B_FP = 0.1
N_EXP = -6.0
PERIGEE_ALT_KM = PAPER_PERIGEE_ALT_KM
TAU_MAX = 2.0
#: Control interval [deg of true anomaly] (120 decisions per orbit).
STEP_DEG = 3.0
#: Episode length [orbits] (``max_episode_steps = 5 · 120``).
EPISODE_ORBITS = 5
#: Half-width of the uniform impulsive disturbance on ``ψ0'`` and ``φ0'`` [rad/rad].
DISTURBANCE = 1.5
#: Domain randomization ranges (uniform) when ``randomize=True``.
RANDOMIZE_RANGES = {"K": (0.5, 1.0), "e": (0.0, 0.1), "B_fp": (0.05, 0.5)}
#: Evaluation horizon of a scenario [orbits] (the metrics' default).
EVAL_ORBITS = 10
#: Damping band of the damping time (:mod:`gym_libration.benchmark.metrics`) and of the
#: reward's settled test: angle tolerance [rad] and rate tolerance [rad/rad].
TOL = 0.02
RATE_TOL = 0.02
